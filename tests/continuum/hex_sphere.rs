//! The small 3-D sphere (quarter-symmetric hexahedra) against its axisymmetric twin
//! (`cgcm::continuum::hex_sphere`).

use cgcm::continuum::hex_sphere::{load_curve, push_pull_targets, LoadCurve, SphereOnFlat3d};
use cgcm::continuum::path::PathSettings;
use cgcm::continuum::NeoHookean;
use cgcm::potential::HamakerLaw;
use cgcm::solve::NewtonSettings;
use std::f64::consts::PI;

const LAW: HamakerLaw = HamakerLaw::PAPER;

/// The DMT-like case of `pulloff.rs` (R = 10 nm, E = 200 GPa, nu = 0.2, D = R/2, psi_max = 1,
/// cutoff 5 nm) with fine elements `h` over 4 nm.
fn scene(h: f64, order: usize) -> SphereOnFlat3d {
    SphereOnFlat3d {
        radius: 10e-9,
        material: NeoHookean::from_young_poisson(200e9, 0.2),
        law: LAW,
        order,
        fine_extent: 4e-9,
        fine_size: h,
        depth: 5e-9,
        psi_max: 1.0,
        growth: 1.25,
        cutoff: 5e-9,
        gauss_plane: 4,
        gauss_depth: 8,
    }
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

#[test]
#[ignore = "exploration"]
fn explore() {
    for h in [1e-9, 0.5e-9] {
        let (c3, c2) = curves(&scene(h, 1));
        for (d, p) in c3.delta.iter().zip(&c3.load) {
            eprintln!(
                "{:.3} {:.5e} {:.5e}",
                d * 1e9,
                p,
                c2.load_at(*d).unwrap_or(f64::NAN)
            );
        }
    }
}
