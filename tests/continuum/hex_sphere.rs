//! The small 3-D sphere (quarter-symmetric hexahedra) against its axisymmetric twin
//! (`cgcm::continuum::hex_sphere`).

use cgcm::continuum::hex::HexBody;
use cgcm::continuum::hex_sphere::{load_curve, push_pull_targets, LoadCurve, SphereOnFlat3d};
use cgcm::continuum::path::{PathEnd, PathSettings};
use cgcm::continuum::scenario::Formulation;
use cgcm::continuum::SurfaceDensity;
use cgcm::model::dof;
use cgcm::potential::HamakerLaw;
use cgcm::solve::NewtonSettings;
use nalgebra::Vector3;
use std::f64::consts::PI;

const LAW: HamakerLaw = HamakerLaw::PAPER;

/// The DMT-like case of `pulloff.rs` (R = 10 nm, E = 200 GPa, nu = 0.2, D = R/2, psi_max = 1,
/// cutoff 5 nm) with fine elements `h` over 4 nm.
fn scene(h: f64, order: usize) -> SphereOnFlat3d {
    SphereOnFlat3d::small_dmt(h, order)
}

fn settings(radius: f64, step: f64) -> PathSettings {
    PathSettings {
        newton: NewtonSettings {
            max_iterations: 30,
            rel_tol: 1e-8,
            force_floor: 1e-9 * PI * radius * LAW.work_of_adhesion(),
            max_increment: Some(0.05e-9),
            ..NewtonSettings::default()
        },
        min_step: 0.02 * step,
    }
}

/// (3-D, twin) load curves of `scene` on a push 0.2 nm, pull 2 nm path in 44 steps.
fn curves(s: &SphereOnFlat3d) -> (LoadCurve, LoadCurve) {
    let targets = push_pull_targets(0.2e-9, 2e-9, 44);
    let set = settings(s.radius, 0.05e-9);
    let t0 = std::time::Instant::now();
    let m3 = s.build().unwrap();
    let c3 = load_curve(&m3.model, &m3.driven, m3.symmetry_factor, &targets, &set).unwrap();
    let t3 = t0.elapsed().as_secs_f64();
    let t0 = std::time::Instant::now();
    let m2 = s.twin().build().unwrap();
    let c2 = load_curve(&m2.model, &m2.driven, 1.0, &targets, &set).unwrap();
    let t2 = t0.elapsed().as_secs_f64();
    let scale = PI * LAW.work_of_adhesion() * s.radius;
    eprintln!(
        "h {:.2} nm order {}: 3-D {} dofs, {} hexahedra, pull-off {:.4} pi R w ({:.1} s, {} it, {} rejected); twin {} dofs, pull-off {:.4} ({:.1} s)",
        s.fine_size * 1e9,
        s.order,
        m3.model.n_dofs(),
        m3.elements.len(),
        c3.pulloff() / scale,
        t3,
        c3.iterations,
        c3.rejected,
        m2.model.n_dofs(),
        c2.pulloff() / scale,
        t2
    );
    (c3, c2)
}

/// (pull-off difference relative to the twin's, largest load difference over the path relative
/// to the twin's largest |load|) of the 3-D curve against the twin's at the same grip
/// displacements (both follow the same targets; a cut-back in either would change the sampled
/// points, which the assertion reports).
fn differences(c3: &LoadCurve, c2: &LoadCurve) -> (f64, f64) {
    assert_eq!(
        c3.delta, c2.delta,
        "the two paths sampled different displacements"
    );
    assert_eq!(c3.end, PathEnd::Completed);
    assert_eq!(c2.end, PathEnd::Completed);
    let pmax = c2.load.iter().fold(0.0f64, |m, p| m.max(p.abs()));
    let curve = c3
        .load
        .iter()
        .zip(&c2.load)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
        / pmax;
    ((c3.pulloff() - c2.pulloff()) / c2.pulloff(), curve)
}

/// Goal: the 3-D sphere (H8, quarter model) reproduces its axisymmetric twin (Q4) on a coarse
/// mesh. Setup: the DMT-like case of `pulloff.rs` (R = 10 nm, E = 200 GPa, nu = 0.2, D = 5 nm,
/// cutoff 5 nm, mu_T = 0.024), fine elements h = 1 nm over 4 nm in both, the 3-D core 2 x 2
/// elements, push 0.2 nm then pull to 2 nm in 0.05 nm steps. Reference: the twin's load curve
/// at the same displacements (`SphereOnFlat3d::twin`, the same breakpoints along the arc and in
/// depth, so the difference is the 3-D discretisation of the azimuth). Measured: pull-off
/// 1.8594 vs 1.9166 pi R w (-2.98 %), largest load difference 8.8 % of the largest |load| (at the
/// deepest push, where the contact radius of ~1.4 nm is spanned by 1.5 elements). Tolerances
/// 3.5 % and 10 %: above the measured values; the release-only refinement test below shows them
/// shrinking.
#[test]
fn sphere3d_h8_coarse_matches_axisymmetric_twin() {
    let (c3, c2) = curves(&scene(1e-9, 1));
    let (dp, dc) = differences(&c3, &c2);
    eprintln!("h = 1 nm: pull-off difference {dp:.2e}, curve difference {dc:.2e}");
    assert!(dp.abs() < 0.035, "pull-off difference {dp}");
    assert!(dc < 0.10, "load curve difference {dc}");
}

/// Goal: the surface formulation (paper eq. 7, projected density) in 3-D reproduces its twin
/// (`SurfaceAdhesion`, projected) on the coarse mesh, as the body force does. Setup: as the
/// coarse body-force test, 4 x 4 Gauss points per face and 4 per twin edge. Measured: pull-off
/// 1.8674 vs 1.9239 pi R w (-2.93 %), curve 8.7 %. Tolerances 3.5 % and 10 %, as for the body
/// force (the same mesh error).
#[test]
fn sphere3d_surface_h8_coarse_matches_axisymmetric_twin() {
    let mut s = scene(1e-9, 1);
    s.formulation = Formulation::Surface(SurfaceDensity::Projected);
    let (c3, c2) = curves(&s);
    let (dp, dc) = differences(&c3, &c2);
    eprintln!("surface h = 1 nm: pull-off difference {dp:.2e}, curve difference {dc:.2e}");
    assert!(dp.abs() < 0.035, "pull-off difference {dp}");
    assert!(dc < 0.10, "load curve difference {dc}");
}

/// Goal: the 3-D vs axisymmetric difference shrinks with mesh refinement (H8 vs Q4), in both
/// formulations. Setup: as the coarse tests at h = 1 nm and 0.5 nm (2862 dofs, 704 hexahedra;
/// ~45 s in release for all four runs). Measured, body force: pull-off -2.98 % -> -0.29 %,
/// load curve 8.8 % -> 2.1 % of the largest |load|; surface (projected): -2.93 % -> -0.29 %,
/// 8.7 % -> 2.2 %. Assertions: the fine level within 0.5 % (pull-off) and 3 % (curve), and
/// both differences at least 5x (pull-off) and 3x (curve) smaller than at the coarse level
/// (measured 10x and 4x: rates h^3.3 and h^2).
#[test]
#[ignore = "release-only: ~45 s in release"]
fn sphere3d_h8_converges_to_axisymmetric_twin() {
    for formulation in [
        Formulation::BodyForce,
        Formulation::Surface(SurfaceDensity::Projected),
    ] {
        let mut s = scene(1e-9, 1);
        s.formulation = formulation;
        let (c3, c2) = curves(&s);
        let (dp1, dc1) = differences(&c3, &c2);
        s.fine_size = 0.5e-9;
        let (c3, c2) = curves(&s);
        let (dp2, dc2) = differences(&c3, &c2);
        eprintln!(
            "{formulation:?}: pull-off differences {dp1:.2e} -> {dp2:.2e}, curve {dc1:.2e} -> {dc2:.2e}"
        );
        assert!(dp2.abs() < 0.005, "fine pull-off difference {dp2}");
        assert!(dc2 < 0.03, "fine curve difference {dc2}");
        assert!(dp2.abs() * 5.0 < dp1.abs(), "pull-off {dp1} -> {dp2}");
        assert!(dc2 * 3.0 < dc1, "curve {dc1} -> {dc2}");
    }
}

/// Goal: with quadratic elements (H27 vs Q9) the 3-D model and its twin agree closely already
/// at h = 1 nm (4389 dofs; 50-75 s in release on the shared cores). Measured: pull-off 1.9250 vs 1.9251 pi R w
/// (-5.9e-5), curve difference 3.6e-4 of the largest |load|; against the converged twin (Q4,
/// h = 0.1 nm: 1.9202) both are 0.25 % high (the shared radial and depth discretisation).
/// Tolerances 0.1 % (pull-off) and 0.5 % (curve): an order of magnitude below the H8 levels.
#[test]
#[ignore = "release-only: 50-75 s in release"]
fn sphere3d_h27_matches_axisymmetric_twin_q9() {
    let (c3, c2) = curves(&scene(1e-9, 2));
    let (dp, dc) = differences(&c3, &c2);
    eprintln!("H27 h = 1 nm: pull-off difference {dp:.2e}, curve difference {dc:.2e}");
    assert!(dp.abs() < 1e-3, "pull-off difference {dp}");
    assert!(dc < 5e-3, "load curve difference {dc}");
}

/// Goal: the mesh fills the quarter cap. Setup: the coarse H8 and H27 meshes. Reference: the
/// volume of the quarter shell sector, `(pi / 2) (1 - cos psi_max) (R^3 - (R - D)^3) / 3`.
/// Tolerances: H8 4 % (measured -3.1 %: the chords of the outer elements, 3.9 nm long on the
/// rim), H27 1e-3 (parabolic faces).
#[test]
fn sphere3d_mesh_fills_the_quarter_cap() {
    let s = scene(1e-9, 1);
    let (r, d) = (s.radius, s.depth);
    let want = 0.5 * PI * (1.0 - s.psi_max.cos()) * (r.powi(3) - (r - d).powi(3)) / 3.0;
    for (order, tol) in [(1, 0.04), (2, 1e-3)] {
        let mut s = scene(1e-9, order);
        s.order = order;
        let m = s.build().unwrap();
        let body = HexBody::new("v", s.material, order, m.nodes(), m.elements.clone()).unwrap();
        let rel = (body.volume() - want) / want;
        eprintln!("order {order}: volume error {rel:.2e}");
        assert!(rel.abs() < tol, "order {order}: volume {rel}");
        // symmetry planes and grip: every node with x = 0 has u_x fixed, z = 0 u_z fixed
        let mask = m.model.constrained_mask();
        for (a, x) in m.nodes().iter().enumerate() {
            if x.x.abs() < 1e-15 {
                assert!(mask[dof(a, 0)]);
            }
            if x.z.abs() < 1e-15 {
                assert!(mask[dof(a, 2)]);
            }
        }
        // the grip is the whole inner face |X - c| = R - D
        let c = Vector3::new(0.0, LAW.zero_traction_gap() + r, 0.0);
        let inner = m
            .nodes()
            .iter()
            .filter(|x| ((*x - c).norm() - (r - d)).abs() < 1e-6 * r)
            .count();
        assert_eq!(m.driven.len(), inner);
    }
}
