//! The geometrically exact rod of `cgcm::rod` against scikit-fem's Euler-Bernoulli cantilevers
//! (`verification/data/skfem/`, generator `verification/python/skfem_beams.py`, scikit-fem 12.0.2,
//! `ElementLineHermite`).
//!
//! The beams: L = 1 um, width b = 100 nm, E = 2 GPa, nu = 0.2, rho = 1000 kg/m^3; uniform
//! h = 10 nm, or tapered linearly from h0 = 20 nm at the clamp to h1 = 10 nm at the tip; clamped
//! at x = 0. Tip load P = 1e-12 N or uniform load q = 1e-6 N/m, transverse and dead.
//!
//! How the rod is brought to the Euler-Bernoulli limit:
//! - *small load*: the rod carries `LOAD_SCALE = 1e-4` times the load and its response is divided
//!   by it. The full loads have P L^2/EI = 0.06, whose geometric nonlinearity (~(PL^2/EI)^2 / 10)
//!   would change the deflection by ~4e-4; at 1e-4 of the load it is ~4e-12.
//! - *shear*: at L/h = 100 the rod's shear compliance adds w_s(x) = int_0^x V/(kappa G A) dx
//!   (Timoshenko; 7e-5 of the bending deflection for the uniform tip load). The statics tests add
//!   this closed-form integral to scikit-fem's deflection; the section rotation theta of a
//!   statically determinate Timoshenko cantilever is the Euler-Bernoulli one, int M/EI dx, and is
//!   compared as is.
//! - *rotary inertia and shear in the modes*: frequencies are compared on a geometrically
//!   similar, thinner rod (all thicknesses times `THIN = 0.05`): Euler-Bernoulli frequencies scale
//!   exactly with the thickness (omega ~ h/L^2 sqrt(E/rho) for a fixed taper ratio), the Timoshenko
//!   corrections with its square (3e-3 for mode 5 at L/h = 100, 8e-6 at L/h = 2000).

use cgcm::geometry::{mesh_segments, RodMesh, Segment, Vector2};
use cgcm::model::{dof, Constraint, DeadLoad, Effect, Model, Motion};
use cgcm::rod::shape::{gauss_legendre, lagrange};
use cgcm::rod::{Material, SectionProfile, SectionShape};
use cgcm::solve::{modal_analysis, solve_static, StaticSettings};
use verification::read_table;

const L: f64 = 1e-6;
const B: f64 = 100e-9;
const H_UNIFORM: f64 = 10e-9;
const H0: f64 = 20e-9;
const H1: f64 = 10e-9;
const P: f64 = 1e-12;
const Q: f64 = 1e-6;
const LOAD_SCALE: f64 = 1e-4;
const THIN: f64 = 0.05;
const MAT: Material = Material::PAPER;

#[derive(Clone, Copy, Debug)]
enum Section {
    Uniform,
    Tapered,
}

#[derive(Clone, Copy, Debug)]
enum Load {
    Tip,
    Distributed,
}

impl Section {
    fn name(self) -> &'static str {
        match self {
            Section::Uniform => "uniform",
            Section::Tapered => "tapered",
        }
    }
    fn thickness(self, x: f64) -> f64 {
        match self {
            Section::Uniform => H_UNIFORM,
            Section::Tapered => H0 + (H1 - H0) * x / L,
        }
    }
    fn profile(self, scale: f64) -> SectionProfile {
        let r = |h: f64| SectionShape::Rectangle {
            width: B,
            thickness: scale * h,
        };
        SectionProfile {
            start: r(self.thickness(0.0)),
            end: r(self.thickness(L)),
        }
    }
}

impl Load {
    fn name(self) -> &'static str {
        match self {
            Load::Tip => "tip",
            Load::Distributed => "distributed",
        }
    }
    /// Shear force V(x) of the cantilever [N].
    fn shear(self, x: f64) -> f64 {
        match self {
            Load::Tip => P,
            Load::Distributed => Q * (L - x),
        }
    }
}

/// The Timoshenko shear deflection w_s(x) = int_0^x V/(kappa G A) ds (40-point Gauss).
fn shear_deflection(sec: Section, load: Load, x: f64) -> f64 {
    let (xs, ws) = gauss_legendre(40);
    let kga = |s: f64| 5.0 / 6.0 * MAT.shear_modulus() * B * sec.thickness(s);
    xs.iter()
        .zip(&ws)
        .map(|(&t, &w)| {
            let s = 0.5 * x * (1.0 + t);
            0.5 * x * w * load.shear(s) / kga(s)
        })
        .sum()
}

fn mesh(sec: Section, elements: usize, order: usize, thickness_scale: f64) -> RodMesh {
    mesh_segments(&[Segment::polyline(
        vec![Vector2::zeros(), Vector2::new(L, 0.0)],
        elements,
        order,
        sec.profile(thickness_scale),
        MAT,
    )])
    .expect("valid cantilever")
}

fn clamp(mesh: &RodMesh) -> Vec<Constraint> {
    let root = mesh.node_near(Vector2::zeros());
    (0..3)
        .map(|c| Constraint {
            dof: dof(root, c),
            motion: Motion::Fixed,
        })
        .collect()
}

/// Deflection w (in the load direction, -y) and rotation theta (= dw/dx) of every node, per unit
/// load factor, with the node x coordinates, for `LOAD_SCALE` times the load.
fn static_response(
    sec: Section,
    load: Load,
    elements: usize,
    order: usize,
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let m = mesh(sec, elements, order, 1.0);
    let mut loads = Vec::new();
    match load {
        Load::Tip => loads.push((dof(m.node_near(Vector2::new(L, 0.0)), 1), -LOAD_SCALE * P)),
        Load::Distributed => {
            // consistent nodal forces f_I = int N_I q dS (exact with p + 1 Gauss points)
            for e in &m.elements {
                let (xs, ws) = gauss_legendre(e.order() + 1);
                let mut n = [0.0; 4];
                let mut dn = [0.0; 4];
                for (&xi, &w) in xs.iter().zip(&ws) {
                    lagrange(e.order(), xi, &mut n, &mut dn);
                    let ds = w * e.reference_jacobian(xi);
                    for (i, &node) in e.nodes().iter().enumerate() {
                        loads.push((dof(node, 1), -LOAD_SCALE * Q * n[i] * ds));
                    }
                }
            }
        }
    }
    let effects: Vec<Box<dyn Effect>> =
        vec![Box::new(m.elastic_rod()), Box::new(DeadLoad { loads })];
    let mut model = Model::new(m.nodes.clone(), effects, clamp(&m)).unwrap();
    let path = solve_static(
        &mut model,
        None,
        &StaticSettings {
            steps: 1,
            ..Default::default()
        },
    )
    .expect("linear-limit solve converges");
    let u = &path.last().u;
    let ids = &m.segment_nodes[0];
    (
        ids.iter().map(|&i| m.nodes[i].x).collect(),
        ids.iter().map(|&i| -u[dof(i, 1)] / LOAD_SCALE).collect(),
        ids.iter().map(|&i| -u[dof(i, 2)] / LOAD_SCALE).collect(),
    )
}

fn file(sec: Section, load: Load) -> String {
    format!("skfem/static_{}_{}.csv", sec.name(), load.name())
}

/// Least-squares slope of log(err) against log(h).
fn loglog_slope(h: &[f64], e: &[f64]) -> f64 {
    let x: Vec<f64> = h.iter().map(|v| v.ln()).collect();
    let y: Vec<f64> = e.iter().map(|v| v.ln()).collect();
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(&y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

/// Goal: deflection curves and rotations of the rod in the Euler-Bernoulli limit equal
/// scikit-fem's, for both sections and both loads.
/// Setup: 20 quadratic rod elements (nodes at the 21 stations of the files); loads and limits as in
/// the module docs.
/// Reference: columns `w_m`, `theta_rad` of `skfem/static_*.csv` (scikit-fem, 40 Hermite
/// elements), plus the closed-form shear deflection for `w`.
/// Tolerance: 1e-6 of the largest value, at every station. scikit-fem's own error is < 1e-7
/// (header: agreement with the quadrature/closed-form reference); the rod's discretisation error
/// with 20 quadratic elements is measured at 1e-8 to 4e-7; the omitted nonlinearity is 4e-12.
/// The uncorrected difference (= the shear deflection) must exceed 10 times the tolerance, so
/// the comparison does see the Timoshenko term.
#[test]
fn static_deflection_curves_match_scikit_fem() {
    for sec in [Section::Uniform, Section::Tapered] {
        for load in [Load::Tip, Load::Distributed] {
            let t = read_table(file(sec, load));
            let (x, w, th) = static_response(sec, load, 20, 2);
            let (xr, wr, thr) = (t.col("x_m"), t.col("w_m"), t.col("theta_rad"));
            let (wmax, thmax) = (
                wr.iter().fold(0.0f64, |m, v| m.max(v.abs())),
                thr.iter().fold(0.0f64, |m, v| m.max(v.abs())),
            );
            let (mut ew, mut eth, mut raw) = (0.0f64, 0.0f64, 0.0f64);
            for k in 0..xr.len() {
                let i = x
                    .iter()
                    .position(|&xn| (xn - xr[k]).abs() < 1e-9 * L)
                    .expect("rod node at every station");
                let ws = shear_deflection(sec, load, xr[k]);
                ew = ew.max((w[i] - wr[k] - ws).abs() / wmax);
                raw = raw.max((w[i] - wr[k]).abs() / wmax);
                eth = eth.max((th[i] - thr[k]).abs() / thmax);
            }
            eprintln!(
                "{} {}: max |w - w_skfem - w_s| = {ew:.2e}, |theta - theta_skfem| = {eth:.2e} \
                 (relative to the max); without the shear term {raw:.2e}",
                sec.name(),
                load.name()
            );
            assert!(ew < 1e-6, "{sec:?} {load:?}: deflection error {ew:e}");
            assert!(eth < 1e-6, "{sec:?} {load:?}: rotation error {eth:e}");
            assert!(
                raw > 1e-5,
                "{sec:?} {load:?}: shear term not visible ({raw:e})"
            );
        }
    }
}

/// Goal: mesh convergence rate of the rod element's tip deflection, orders 1-3.
/// Setup: tapered cantilever, tip load (the non-trivial case: EI varies as a cubic in x, so no
/// order is nodally exact), meshes of 2 ... 64 elements (order 1), 2 ... 32 (order 2), and
/// 2, 4, 6, 8, 12 (order 3). Measured slopes 1.98, 3.98, 5.92; finest errors 9.3e-6, 5.9e-8,
/// 2.9e-9.
/// Reference: the converged scikit-fem-generator reference `w_ref_m` (adaptive quadrature of the
/// Euler-Bernoulli integrals, epsrel 1e-13; scikit-fem's own `w_m` agrees to < 1e-7) plus the shear
/// deflection. Errors below 1e-9 (the round-off level of the rod solve, measured 1e-10 for the
/// uniform beam) are left out of the fit.
/// Tolerance: the log-log slope fitted over the three finest meshes at least 2p - 0.3 (reduced
/// integration gives nodal rates of 2p: 2 for the one-point linear element, 4 and 6 for the
/// quadratic and cubic ones), and the finest error below about 3 times the measured value.
#[test]
fn tip_deflection_converges_at_rate_2p() {
    let (sec, load) = (Section::Tapered, Load::Tip);
    let t = read_table(file(sec, load));
    let w_ref = *t.col("w_ref_m").last().unwrap() + shear_deflection(sec, load, L);
    for (order, meshes, finest_bound) in [
        (1, vec![2, 4, 8, 16, 32, 64], 3e-5_f64),
        (2, vec![2, 4, 8, 16, 32], 2e-7),
        (3, vec![2, 4, 6, 8, 12], 1e-8),
    ] {
        let mut hs = Vec::new();
        let mut es = Vec::new();
        let mut finest = f64::NAN;
        for &n in &meshes {
            let (_, w, _) = static_response(sec, load, n, order);
            let e = (w.last().unwrap() - w_ref) / w_ref;
            eprintln!("order {order}, {n:2} elements: tip deflection error {e:+.3e}");
            finest = e.abs();
            if e.abs() > 1e-9 {
                hs.push(L / n as f64);
                es.push(e.abs());
            }
        }
        assert!(
            hs.len() >= 3,
            "order {order}: too few meshes above round-off"
        );
        let k = hs.len() - 3;
        let slope = loglog_slope(&hs[k..], &es[k..]);
        eprintln!("order {order}: fitted slope {slope:.2} (three finest meshes), finest error {finest:.2e}");
        assert!(
            slope >= 2.0 * order as f64 - 0.3,
            "order {order}: slope {slope:.2}"
        );
        assert!(
            finest < finest_bound,
            "order {order}: finest error {finest:e} above {finest_bound:e}"
        );
    }
}

/// Goal: the first five bending frequencies of the uniform and the tapered cantilever equal
/// scikit-fem's (consistent mass) in the slender limit.
/// Setup: the rod with all thicknesses times THIN = 0.05 (L/h = 2000 uniform), 20 cubic elements;
/// its frequencies are divided by THIN (module docs). Modes about the undeformed state.
/// Reference: `omega_*_extrap_rad_s` of `skfem/frequencies.csv` (Richardson-extrapolated
/// scikit-fem, ~1e-8 from the closed form for the uniform beam); `omega_*_rad_s` (40 Hermite
/// elements, up to 1.2e-5 off) is reported alongside.
/// Tolerance: two-sided, from the physics the rod adds. Rotary inertia and shear lower omega_n by
/// about delta_n = (1/2)(beta_n r)^2 (1 + E/(kappa G)) (first-order Timoshenko correction; see
/// `tests/rod/modal.rs`), with (beta_n r)^2 = omega_n r sqrt(rho/E) bounded here with the largest
/// radius of gyration r = h_max/sqrt(12) (the root for the taper): at most 8e-6 (uniform) and
/// 2.4e-5 (tapered) for mode 5. Add 3e-6 for the discretisation and round-off: the eigenproblem of
/// a rod at L/h = 2000 has K condition ~1e12 and mode 1 scatters by ~2e-6 between meshes. So
/// -(delta_n + 3e-6) <= omega_rod/omega_ref - 1 <= 3e-6.
#[test]
fn frequencies_match_scikit_fem() {
    let t = read_table("skfem/frequencies.csv");
    let sqrt_rho_e = (MAT.density / MAT.youngs_modulus).sqrt();
    let shear_factor = 1.0 + MAT.youngs_modulus / (5.0 / 6.0 * MAT.shear_modulus());
    for sec in [Section::Uniform, Section::Tapered] {
        let m = mesh(sec, 20, 3, THIN);
        let effects: Vec<Box<dyn Effect>> = vec![Box::new(m.elastic_rod())];
        let model = Model::new(m.nodes.clone(), effects, clamp(&m)).unwrap();
        let modes = modal_analysis(&model, &vec![0.0; model.n_dofs()], 5).unwrap();
        let reference = t.col(&format!("omega_{}_extrap_rad_s", sec.name()));
        let skfem40 = t.col(&format!("omega_{}_rad_s", sec.name()));
        let r_max = THIN * sec.thickness(0.0) / 12f64.sqrt();
        for k in 0..5 {
            let got = modes.omega[k] / THIN;
            let rel = got / reference[k] - 1.0;
            let delta = 0.5 * modes.omega[k] * r_max * sqrt_rho_e * shear_factor;
            eprintln!(
                "{} mode {}: rod {got:.7e}, skfem-extrapolated {:.7e} ({rel:+.2e}, Timoshenko bound \
                 -{delta:.1e}); skfem 40 el. {:+.2e}",
                sec.name(),
                k + 1,
                reference[k],
                skfem40[k] / reference[k] - 1.0
            );
            assert!(
                rel <= 3e-6 && rel >= -(delta + 3e-6),
                "{sec:?} mode {}: {rel:e} (delta {delta:e})",
                k + 1
            );
        }
    }
}
