//! Dynamics and modal analysis of the 3-D rod (`cgcm::rod3d::dynamics`): the dynamic tangent
//! against finite differences, free flight (energy and angular momentum), natural frequencies
//! against closed forms, lateral-torsional buckling, equality with the planar rod's dynamics,
//! and the damping ledger.

mod rod3d_common;
use cgcm::geometry::Cantilever;
use cgcm::model::{dof, Model};
use cgcm::rod::{Material, SectionProfile, SectionShape};
use cgcm::rod3d::dynamics::{modes, momentum, tangent_eigenvalues, Dyn3Settings, Rod3Dynamics};
use cgcm::rod3d::rotation::exp_map;
use cgcm::rod3d::section::torsion_constant;
use cgcm::rod3d::{Load3, Rod3Model, Rod3State, SectionSource, Static3Settings};
use cgcm::solve::{Control, DynamicSettings, Dynamics, NewtonSettings, Observer, StepRecord};
use nalgebra::{UnitQuaternion, Vector2, Vector3};
use rod3d_common::{rod_along, ProfileSpan, Rng};
use std::f64::consts::PI;

/// A straight rod of length `l` along x, `a3` along z.
fn straight(elements: usize, order: usize, l: f64, sections: SectionSource) -> Rod3Model {
    rod_along(
        elements,
        order,
        &|s| Vector3::new(l * s, 0.0, 0.0),
        &|_| Vector3::x(),
        Vector3::z(),
        sections,
        ProfileSpan::EachElement,
    )
}

fn uniform(shape: SectionShape, material: Material) -> SectionSource {
    SectionSource::Profile {
        profile: SectionProfile::uniform(shape),
        material,
        t_range: [0.0, 1.0],
    }
}

fn perturbed(s: &Rod3State, a: usize, h: f64) -> Rod3State {
    let mut d = vec![0.0; 6 * s.x.len()];
    d[a] = h;
    let mut p = s.clone();
    p.update(&d);
    p
}

/// Nodal velocities and angular velocities of the mode shape `phi` (6 per node) scaled by `c`.
fn modal_velocity(phi: &[f64], c: f64) -> (Vec<Vector3<f64>>, Vec<Vector3<f64>>) {
    phi.chunks(6)
        .map(|p| {
            (
                c * Vector3::new(p[0], p[1], p[2]),
                c * Vector3::new(p[3], p[4], p[5]),
            )
        })
        .unzip()
}

/// Observed convergence rate between two errors at a refinement ratio of 2.
fn rate(coarse: f64, fine: f64) -> f64 {
    (coarse / fine).log2()
}

/// Goal: the Newton tangent of a dynamic step is the derivative of the step's residual
/// (internal + inertial + gyroscopic + damping forces with the Simo-Vu-Quoc update of the
/// velocities and accelerations), with the perturbations applied through the multiplicative
/// update.
/// Setup: a free rod of 2 elements of order 1, 2, 3 (L = 1 m, rectangle 0.04 x 0.02 m, so the
/// three rotary inertias differ and the gyroscopic term is not zero), paper material, in a
/// deformed state (nodal displacements up to 0.05 m, rotations up to 0.3 rad) with random nodal
/// velocities (up to 100 m/s) and angular velocities (up to 3000 rad/s: the gyroscopic terms
/// `|w|^2 ~ 0.2 / (beta h^2)` of the inertia block and the convective `hat(w)` ~ 0.45 of `gamma /
/// (beta h)`); step h = 3e-4 s (inertia and stiffness of the same order);
/// a trial end state further displaced by up to 0.02 m and 0.2 rad; without damping and with
/// alpha_m = 300 1/s, beta_k = 1e-4 s.
/// Reference: central differences of the residual, step 1e-6 (m and rad).
/// Tolerance: 1e-6 of the largest entry of each block (uu, u-theta, theta-u, theta-theta), so the
/// small rotation blocks are checked on their own scale: difference error ~h^2 ~ 1e-12 relative,
/// round-off ~eps |r| / (h |K|) ~ 1e-9.
#[test]
fn dynamic_tangent_matches_finite_differences() {
    let mat = Material::PAPER;
    let shape = SectionShape::Rectangle {
        width: 0.04,
        thickness: 0.02,
    };
    for order in 1..=3 {
        for (alpha_m, beta_k) in [(0.0, 0.0), (300.0, 1e-4)] {
            let m = straight(2, order, 1.0, uniform(shape, mat));
            let n = m.n_nodes();
            let mut rng = Rng::new(3 + order as u64);
            let s0 = Rod3State {
                x: m.reference.x.iter().map(|x| x + rng.vec(0.05)).collect(),
                q: m.reference
                    .q
                    .iter()
                    .map(|q| exp_map(&rng.vec(0.3)) * q)
                    .collect(),
            };
            let v0 = (0..n).map(|_| rng.vec(100.0)).collect();
            let w0 = (0..n).map(|_| rng.vec(3000.0)).collect();
            let h = 3e-4;
            let settings = Dyn3Settings {
                dt: h,
                alpha_m,
                beta_k,
                ..Default::default()
            };
            let d = Rod3Dynamics::new(&m, s0.clone(), v0, w0, settings).unwrap();
            let s1 = Rod3State {
                x: s0.x.iter().map(|x| x + rng.vec(0.02)).collect(),
                q: s0.q.iter().map(|q| exp_map(&rng.vec(0.2)) * q).collect(),
            };
            let (_, k, _, _) = d.step_residual(&s1, h, true);
            let k = k.unwrap();
            let nd = 6 * n;
            let eps = 1e-6;
            let mut fd = nalgebra::DMatrix::zeros(nd, nd);
            for b in 0..nd {
                let rp = d.step_residual(&perturbed(&s1, b, eps), h, false).0;
                let rm = d.step_residual(&perturbed(&s1, b, -eps), h, false).0;
                for a in 0..nd {
                    fd[(a, b)] = (rp[a] - rm[a]) / (2.0 * eps);
                }
            }
            let mut worst = 0.0f64;
            let mut asym = 0.0f64;
            for (ra, ca) in [(0, 0), (0, 3), (3, 0), (3, 3)] {
                let (mut kmax, mut err) = (0.0f64, 0.0f64);
                for a in (0..nd).filter(|a| a % 6 >= ra && a % 6 < ra + 3) {
                    for b in (0..nd).filter(|b| b % 6 >= ca && b % 6 < ca + 3) {
                        kmax = kmax.max(k[(a, b)].abs());
                        err = err.max((k[(a, b)] - fd[(a, b)]).abs());
                        asym = asym.max((k[(a, b)] - k[(b, a)]).abs() / k.amax());
                    }
                }
                let rel = err / kmax;
                eprintln!(
                    "order {order} alpha_m {alpha_m} beta_k {beta_k}: block ({ra},{ca}) max {kmax:.3e}, \
                     |K - FD| {rel:.2e}"
                );
                worst = worst.max(rel);
            }
            eprintln!("  skew part {asym:.2e} of the largest entry");
            assert!(worst < 1e-6, "order {order}: tangent error {worst:e}");
            assert!(
                asym > 1e-6,
                "the dynamic tangent should be unsymmetric here"
            );
        }
    }
}

/// Energy and angular momentum (about the mass centre) along a free flight, relative to their
/// initial values: the largest deviations over the run, and the number of revolutions.
fn free_flight(
    m: &Rod3Model,
    s0: Rod3State,
    v0: Vec<Vector3<f64>>,
    w0: Vec<Vector3<f64>>,
    h: f64,
    t_end: f64,
) -> (f64, f64, f64) {
    let settings = Dyn3Settings {
        dt: h,
        rel_tol: 1e-12,
        ..Default::default()
    };
    let mut d = Rod3Dynamics::new(m, s0, v0, w0, settings).unwrap();
    let l_c = |d: &Rod3Dynamics| {
        let (p, l, xc) = momentum(d.model(), &d.state, &d.rates);
        l - xc.cross(&p)
    };
    let e0 = d.ledger().balance();
    let l0 = l_c(&d);
    let (mut de, mut dl) = (0.0f64, 0.0f64);
    let q0 = d.state.q[0];
    let mut turned = 0.0;
    let mut last = q0;
    let stats = d
        .run(t_end, &mut |d| {
            de = de.max((d.ledger().balance() - e0).abs() / e0);
            dl = dl.max((l_c(d) - l0).norm() / l0.norm());
            turned += d.state.q[0].angle_to(&last);
            last = d.state.q[0];
        })
        .unwrap();
    eprintln!(
        "  {} steps, {} Newton iterations, {} rejected",
        stats.steps, stats.iterations, stats.rejected
    );
    assert_eq!(stats.rejected, 0, "a convergence study needs fixed steps");
    (de, dl, turned / (2.0 * PI))
}

/// Goal: free flight of an unsupported rod spinning about an axis through its centre, normal to
/// it: the trapezoidal Simo-Vu-Quoc Newmark conserves energy and angular momentum to second order
/// in the step.
/// Setup: L = 1 m, circle d = 0.05 m, E = 2e7 Pa (soft, so that centrifugal stretching matters),
/// nu = 0.3, rho = 1000 kg/m^3; 8 linear elements; initial rigid spin Omega = 10 rad/s about z
/// through the centre (v = Omega x (x - c), w = Omega) from the stress-free straight state, so the
/// centrifugal load excites axial vibration (first free-free axial frequency 444 rad/s). Run 3
/// revolutions with h = T/100 and T/200, T = 2 pi / Omega (no step may be cut back).
/// Reference: conservation of `T + U` and of `L_c = int (phi - x_c) x rho A v + j w dS`. The
/// trapezoidal Newmark (beta = 1/4, gamma = 1/2) conserves neither exactly, even here: the forces
/// are evaluated at the end of the step, not at its midpoint, which for the nodes' circular
/// motion under the centripetal (internal) forces is not momentum conserving (Simo and Wong 1991
/// show the same for the rotational update); both errors are second order.
/// Tolerance: observed orders of both drifts within 1.8-2.3; the drifts below 2 (Omega h)^2 at the
/// finer step (the scheme's error constant is O(1) in that variable: measured at T/100 over 4
/// revolutions, 1.0 and 0.5 (Omega h)^2).
#[test]
fn spinning_rod_conserves_energy_and_momentum_to_second_order() {
    let mat = Material {
        youngs_modulus: 2e7,
        poisson_ratio: 0.3,
        density: 1000.0,
    };
    let m = straight(
        8,
        1,
        1.0,
        uniform(SectionShape::Circle { diameter: 0.05 }, mat),
    );
    let c = Vector3::new(0.5, 0.0, 0.0);
    let om = Vector3::new(0.0, 0.0, 10.0);
    let v0: Vec<_> = m.reference.x.iter().map(|x| om.cross(&(x - c))).collect();
    let w0 = vec![om; m.n_nodes()];
    let period = 2.0 * PI / om.norm();
    let mut res = Vec::new();
    for div in [100.0, 200.0] {
        let r = free_flight(
            &m,
            m.reference.clone(),
            v0.clone(),
            w0.clone(),
            period / div,
            3.0 * period,
        );
        eprintln!(
            "spin h = T/{div}: energy drift {:.3e}, angular momentum drift {:.3e}, {:.2} revolutions",
            r.0, r.1, r.2
        );
        res.push(r);
    }
    let (pe, pl) = (rate(res[0].0, res[1].0), rate(res[0].1, res[1].1));
    eprintln!("spin: observed orders energy {pe:.2}, angular momentum {pl:.2}");
    let bound = 2.0 * (2.0 * PI / 200.0f64).powi(2);
    assert!((res[1].2 - 3.0).abs() < 0.05, "revolutions {}", res[1].2);
    assert!(res[1].0 < bound && res[1].1 < bound, "{res:?}");
    assert!((1.8..2.3).contains(&pe), "energy order {pe}");
    assert!((1.8..2.3).contains(&pl), "angular momentum order {pl}");
}

/// Goal: the harder free flight: a bent rod spinning about a tilted axis tumbles (the spin axis
/// moves relative to the rod, which vibrates in bending and torsion); the trapezoidal scheme keeps
/// energy and angular momentum to its second order.
/// Setup: the rod of the spinning test (8 linear elements), initially bent into a circular arc of
/// curvature 0.3 rad/m in the x-y plane (stressed: the reference is straight), spinning as a
/// rigid body with Omega = 10 (sin 30deg, 0, cos 30deg) rad/s (a component about the rod's own axis
/// and one normal to it) about the straight rod's mass centre; 3 revolutions with h = T/100 and
/// T/200 (no step may be cut back).
/// Reference: conservation of energy and of the angular momentum about the mass centre. The
/// semi-discrete system conserves both only up to the interpolation of the angular velocity
/// (module docs of `rod3d::dynamics`), a term that does not shrink with the step: an observed
/// order near 2 shows that the time integration dominates it.
/// Tolerance: observed orders between 1.7 and 2.4 for both; drifts below 2 (Omega h)^2 at the finer
/// step, as for the spinning rod (measured: 1.3 and 0.55 (Omega h)^2).
/// (With curvature 1 rad/m the run at T/100 blew up: the energy grew by 2.5e-2 in 20 steps, then
/// Newton failed and the cut-back steps went on gaining energy, 5e4 times E0 by t = 0.2 s. At
/// T/200 and T/400 the same motion stays bounded over 0.3 s (largest |E/E0 - 1| 8.0e-3 and
/// 3.0e-3), and the planar release of that arc, spinning or not, does not blow up at T/100: a
/// step-size-dependent energy instability of the trapezoidal rule in this strongly nonlinear 3-D
/// motion, as known for the trapezoidal rule in nonlinear elastodynamics (Simo and Tarnow 1992)
/// and for the Newmark rotation update of rigid bodies (Simo and Wong 1991); an energy-momentum
/// scheme would remove it. Not part of this test.)
#[test]
fn tumbling_bent_rod_conserves_energy_and_momentum_to_second_order() {
    let mat = Material {
        youngs_modulus: 2e7,
        poisson_ratio: 0.3,
        density: 1000.0,
    };
    let m = straight(
        8,
        1,
        1.0,
        uniform(SectionShape::Circle { diameter: 0.05 }, mat),
    );
    let kappa = 0.3;
    // the arc through the same arc-length positions, frames turned about z by kappa s
    let s0 = Rod3State {
        x: m.reference
            .x
            .iter()
            .map(|x| {
                let s = x.x - 0.5;
                Vector3::new(
                    0.5 + (kappa * s).sin() / kappa,
                    (1.0 - (kappa * s).cos()) / kappa,
                    0.0,
                )
            })
            .collect(),
        q: m.reference
            .x
            .iter()
            .zip(&m.reference.q)
            .map(|(x, q)| {
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), kappa * (x.x - 0.5)) * q
            })
            .collect(),
    };
    let c = Vector3::new(0.5, 0.0, 0.0);
    let tilt = 30f64.to_radians();
    let om = 10.0 * Vector3::new(tilt.sin(), 0.0, tilt.cos());
    let v0: Vec<_> = s0.x.iter().map(|x| om.cross(&(x - c))).collect();
    let w0 = vec![om; m.n_nodes()];
    let period = 2.0 * PI / om.norm();
    let mut res = Vec::new();
    for div in [100.0, 200.0] {
        let r = free_flight(
            &m,
            s0.clone(),
            v0.clone(),
            w0.clone(),
            period / div,
            3.0 * period,
        );
        eprintln!(
            "tumble h = T/{div}: energy drift {:.3e}, angular momentum drift {:.3e}, {:.2} turns of node 0",
            r.0, r.1, r.2
        );
        res.push(r);
    }
    let (pe, pl) = (rate(res[0].0, res[1].0), rate(res[0].1, res[1].1));
    eprintln!("tumble: observed orders energy {pe:.2}, angular momentum {pl:.2}");
    let bound = 2.0 * (2.0 * PI / 200.0f64).powi(2);
    assert!(res[1].0 < bound && res[1].1 < bound, "{res:?}");
    assert!((1.7..2.4).contains(&pe), "energy order {pe}");
    assert!((1.7..2.4).contains(&pl), "angular momentum order {pl}");
}

/// Steel-like material for the frequency and buckling checks.
const STEEL: Material = Material {
    youngs_modulus: 2.1e11,
    poisson_ratio: 0.3,
    density: 7800.0,
};

/// The kind of a mode of a straight rod along x from its shape's largest group: 0 axial (u_x),
/// 1 in-plane bending (u_y, theta_z), 2 out-of-plane bending (u_z, theta_y), 3 torsion (theta_x);
/// with the share of the other groups (0 for a pure mode).
fn mode_kind(phi: &[f64], l: f64) -> (usize, f64) {
    let mut g = [0.0f64; 4];
    for node in phi.chunks(6) {
        g[0] += node[0].powi(2);
        g[1] += node[1].powi(2) + (l * node[5]).powi(2);
        g[2] += node[2].powi(2) + (l * node[4]).powi(2);
        g[3] += (l * node[3]).powi(2);
    }
    let k = (0..4).max_by(|&a, &b| g[a].total_cmp(&g[b])).unwrap();
    let rest: f64 = (0..4).filter(|&i| i != k).map(|i| g[i]).sum();
    (k, rest / g[k])
}

/// The lowest three in-plane, three out-of-plane and two torsional frequencies [rad/s] of the
/// clamped-free rod of the frequency test.
fn cantilever_frequencies(
    elements: usize,
    order: usize,
    l: f64,
    shape: SectionShape,
) -> [Vec<f64>; 3] {
    let mut m = straight(elements, order, l, uniform(shape, STEEL));
    m.clamp(0);
    let md = modes(&m, &m.reference, 0.0, usize::MAX).unwrap();
    let mut out = [Vec::new(), Vec::new(), Vec::new()];
    for (om, phi) in md.omega.iter().zip(&md.shapes) {
        if out.iter().all(|o| o.len() == 3) {
            // the modes above are not used; among them, near-coincident modes of different
            // groups mix by round-off over their small gap (observed 1e-10 at 3.4e6 rad/s)
            break;
        }
        let (k, mix) = mode_kind(phi, l);
        assert!(mix < 1e-10, "mode at {om} rad/s mixes groups: {mix:e}");
        if k >= 1 && out[k - 1].len() < 3 {
            out[k - 1].push(*om);
        }
    }
    out
}

/// Goal: natural frequencies of a straight clamped-free rod (in-plane and out-of-plane bending,
/// torsion) from the modal analysis, with their mesh convergence.
/// Setup: L = 1 m, rectangle 3 mm (along a3 = z) x 2 mm (along a2 = y), steel-like (E = 2.1e11 Pa,
/// nu = 0.3, rho = 7800 kg/m^3): L/h = 500 and 333; clamped at x = 0; linear elements 4, 8, 16,
/// 32 and quadratic 2, 4, 8.
/// Reference: Euler-Bernoulli cantilever `omega_n = (beta_n L)^2 sqrt(EI / (rho A L^4))` with
/// `beta_n L` = 1.875104, 4.694091, 7.854757 (the roots of `cos x cosh x = -1`; e.g. Blevins,
/// Formulas for Natural Frequency and Mode Shape, Table 8-1), EI = E I3 in the plane, E I2 out of
/// it; torsion `omega_n = (2n - 1) pi / (2L) sqrt(G J / (rho I_p))` with the St-Venant J and
/// `I_p = I2 + I3` (the section's polar mass moment, no warping inertia).
/// Tolerance: the rod is a Timoshenko rod, whose frequencies lie below Euler-Bernoulli's by about
/// `1/2 (beta_n r)^2 (1 + E/(kG))` (rotary inertia and shear; r the radius of gyration): 2.4e-6,
/// 1.5e-5, 4.2e-5 in the plane and 5.4e-6, 3.4e-5, 9.5e-5 out of it. Rates: the linear
/// elements' errors of mode 1 (both planes) and of the torsion modes must converge at an observed
/// order within 0.15 of 2, the quadratic torsion at 4 (within 0.3) where above 1e-10. Limit:
/// the order-4 Richardson extrapolation of the quadratic 4- and 8-element frequencies (modes 1-2)
/// must lie within twice the Timoshenko estimate (0 for torsion) plus a tenth of the extrapolation's
/// own correction (what is left of the discretisation error). A first version compared the
/// 8-element mesh itself with a fixed 1e-7 (torsion) and 3e-5 (bending): its discretisation error
/// (1.0e-6 torsion mode 1, 2e-4 and 2e-3 bending modes 2 and 3) is not below those, which the
/// observed order 4 explains, so the limit is now checked by extrapolation.
#[test]
fn cantilever_frequencies_match_closed_forms() {
    let (l, w, h): (f64, f64, f64) = (1.0, 0.003, 0.002);
    let shape = SectionShape::Rectangle {
        width: w,
        thickness: h,
    };
    let (e, g, rho) = (STEEL.youngs_modulus, STEEL.shear_modulus(), STEEL.density);
    let a = w * h;
    let (i3, i2) = (w * h.powi(3) / 12.0, h * w.powi(3) / 12.0);
    let j = torsion_constant(&shape);
    let bl = [1.875104068711961, 4.694091132974175, 7.854757438237613];
    let bend = |i: f64| bl.map(|b| b * b * (e * i / (rho * a * l.powi(4))).sqrt());
    let exact = [
        bend(i3).to_vec(),
        bend(i2).to_vec(),
        (1..=2)
            .map(|n| (2 * n - 1) as f64 * PI / (2.0 * l) * (g * j / (rho * (i2 + i3))).sqrt())
            .collect::<Vec<_>>(),
    ];
    let k = 5.0 / 6.0;
    let corr = |r2: f64| bl.map(|b| 0.5 * b * b * r2 / (l * l) * (1.0 + e / (k * g)));
    let model_err = [corr(h * h / 12.0), corr(w * w / 12.0)];
    let names = ["in-plane", "out-of-plane", "torsion"];
    let err = |f: &[Vec<f64>; 3]| -> [Vec<f64>; 3] {
        std::array::from_fn(|k| {
            f[k].iter()
                .zip(&exact[k])
                .map(|(a, b)| (a - b) / b)
                .collect()
        })
    };
    // linear elements
    let lin: Vec<_> = [4, 8, 16, 32]
        .iter()
        .map(|&n| err(&cantilever_frequencies(n, 1, l, shape)))
        .collect();
    for (k, name) in names.iter().enumerate() {
        for (i, n) in [4, 8, 16, 32].iter().enumerate() {
            eprintln!("linear {n:2} {name}: relative errors {:?}", lin[i][k]);
        }
    }
    for k in 0..3 {
        for mode in 0..(if k == 2 { 2 } else { 1 }) {
            for i in 1..3 {
                let r = rate(lin[i][k][mode].abs(), lin[i + 1][k][mode].abs());
                eprintln!(
                    "linear {}: mode {} order {r:.3} ({} -> {} elements)",
                    names[k],
                    mode + 1,
                    4 << i,
                    8 << i
                );
                assert!(
                    (r - 2.0).abs() < 0.15,
                    "{} mode {}: order {r}",
                    names[k],
                    mode + 1
                );
            }
        }
    }
    // quadratic elements
    let quad: Vec<_> = [2, 4, 8]
        .iter()
        .map(|&n| err(&cantilever_frequencies(n, 2, l, shape)))
        .collect();
    for (k, name) in names.iter().enumerate() {
        for (i, n) in [2, 4, 8].iter().enumerate() {
            eprintln!("quadratic {n} {name}: relative errors {:?}", quad[i][k]);
        }
    }
    for mode in 0..2 {
        for i in 0..2 {
            let (c, f) = (quad[i][2][mode].abs(), quad[i + 1][2][mode].abs());
            if f > 1e-10 {
                let r = rate(c, f);
                eprintln!("quadratic torsion mode {}: order {r:.3}", mode + 1);
                assert!(
                    (r - 4.0).abs() < 0.3,
                    "torsion mode {}: order {r}",
                    mode + 1
                );
            }
        }
    }
    // Richardson extrapolation of the quadratic 4 and 8 meshes (order 4)
    for k in 0..3 {
        for mode in 0..2 {
            let (e4, e8) = (quad[1][k][mode], quad[2][k][mode]);
            let correction = (e8 - e4) / 15.0;
            let extrapolated = e8 + correction;
            let model = if k < 2 { model_err[k][mode] } else { 0.0 };
            let tol = 2.0 * model + 0.1 * correction.abs();
            eprintln!(
                "quadratic {} mode {}: extrapolated error {extrapolated:+.3e} (Timoshenko estimate \
                 -{model:.1e}, tolerance {tol:.1e})",
                names[k],
                mode + 1
            );
            assert!(
                extrapolated.abs() < tol,
                "{} mode {}: {extrapolated:e}",
                names[k],
                mode + 1
            );
        }
    }
}

/// The critical tip load of the lateral-torsional buckling test: the load at which the smallest
/// eigenvalue of the tangent at the in-plane equilibrium crosses zero (regula falsi, Illinois).
fn ltb_critical_load(
    elements: usize,
    order: usize,
    l: f64,
    shape: SectionShape,
    guess: f64,
) -> f64 {
    let mut m = straight(elements, order, l, uniform(shape, STEEL));
    m.clamp(0);
    m.loads.push(Load3::Force {
        node: elements,
        force: Vector3::new(0.0, -1.0, 0.0),
    });
    let settings = Static3Settings {
        steps: 2,
        rel_tol: 1e-12,
        ..Default::default()
    };
    let g = |p: f64| {
        let mut mm = m.clone();
        mm.loads[0] = Load3::Force {
            node: elements,
            force: Vector3::new(0.0, -p, 0.0),
        };
        let s = mm.solve(&settings).unwrap().last().unwrap().state.clone();
        let z = s.x.iter().fold(0.0f64, |a, x| a.max(x.z.abs()));
        assert!(z < 1e-14, "the in-plane path left the plane: {z:e}");
        tangent_eigenvalues(&mm, &s, 1.0)[0]
    };
    let (mut a, mut b) = (0.8 * guess, 1.2 * guess);
    let (mut ga, mut gb) = (g(a), g(b));
    assert!(ga > 0.0 && gb < 0.0, "not bracketed: {ga:e} {gb:e}");
    let mut side = 0;
    for _ in 0..60 {
        let c = (a * gb - b * ga) / (gb - ga);
        let gc = g(c);
        if gc > 0.0 {
            a = c;
            ga = gc;
            if side == 1 {
                gb *= 0.5;
            }
            side = 1;
        } else {
            b = c;
            gb = gc;
            if side == -1 {
                ga *= 0.5;
            }
            side = -1;
        }
        if (b - a).abs() < 1e-11 * guess {
            break;
        }
    }
    0.5 * (a + b)
}

/// Goal: lateral-torsional buckling of a narrow rectangular cantilever under a tip load at the
/// centroid, found as the load where the tangent of the in-plane equilibrium becomes singular.
/// Setup: L = 1 m, strip 100 mm deep (along a2 = y, the load direction) x 2 mm thick (along a3),
/// steel-like; clamped at x = 0; a dead tip force along -y; linear elements 4, 8, 16, 32 and
/// quadratic 2, 4, 8.
/// Reference: Timoshenko and Gere, Theory of Elastic Stability (2nd ed. 1961), Sec. 6.4 (the
/// cantilever of narrow rectangular section, load at the centroid of the end section): `P_cr =
/// 4.013 sqrt(E I_z G J) / L^2`, `I_z = h t^3/12` the weak-axis moment, J the St-Venant constant.
/// Tolerance: Timoshenko and Gere neglect the in-plane (pre-buckling) deflection; its effect is of
/// the order of `EI_weak/EI_strong` and `GJ/EI_strong` (4e-4 and 6e-4 here; the Michell-Prandtl
/// factor `1/sqrt((1 - EI_y/EI_x)(1 - GJ/EI_x))` of the uniform-moment case is 1 + 5e-4), and
/// their coefficient is given to 4 digits (1.2e-4): the converged load must be within 2e-3. The
/// differences between successive meshes must converge at order 2 (linear, within 0.2) and 4
/// (quadratic, within 0.5) where they are above 1e-9.
#[test]
fn lateral_torsional_buckling_of_a_cantilever_strip() {
    let (l, depth, t): (f64, f64, f64) = (1.0, 0.1, 0.002);
    let shape = SectionShape::Rectangle {
        width: t,
        thickness: depth,
    };
    let (e, g) = (STEEL.youngs_modulus, STEEL.shear_modulus());
    let iz = depth * t.powi(3) / 12.0;
    let j = torsion_constant(&shape);
    let p_tg = 4.013 * (e * iz * g * j).sqrt() / (l * l);
    let lin: Vec<f64> = [4, 8, 16, 32]
        .iter()
        .map(|&n| ltb_critical_load(n, 1, l, shape, p_tg))
        .collect();
    let quad: Vec<f64> = [2, 4, 8]
        .iter()
        .map(|&n| ltb_critical_load(n, 2, l, shape, p_tg))
        .collect();
    eprintln!("LTB: Timoshenko-Gere P_cr = {p_tg:.6} N");
    for (n, p) in [4, 8, 16, 32].iter().zip(&lin) {
        eprintln!("  linear {n:2}: P_cr = {p:.8} N ({:+.3e})", p / p_tg - 1.0);
    }
    for (n, p) in [2, 4, 8].iter().zip(&quad) {
        eprintln!("  quadratic {n}: P_cr = {p:.8} N ({:+.3e})", p / p_tg - 1.0);
    }
    for i in 0..2 {
        let r = rate((lin[i] - lin[i + 1]).abs(), (lin[i + 1] - lin[i + 2]).abs());
        eprintln!("  linear order {r:.3}");
        assert!((r - 2.0).abs() < 0.2, "linear order {r}");
    }
    let (d1, d2) = ((quad[0] - quad[1]).abs(), (quad[1] - quad[2]).abs());
    if d2 > 1e-9 * p_tg {
        let r = rate(d1, d2);
        eprintln!("  quadratic order {r:.3}");
        assert!((r - 4.0).abs() < 0.5, "quadratic order {r}");
    }
    let best = quad[2];
    assert!((best / p_tg - 1.0).abs() < 2e-3, "P_cr {best} vs {p_tg}");
    assert!((lin[3] / best - 1.0).abs() < 2e-3);
}

struct Tip {
    node: usize,
    times: Vec<f64>,
    history: Vec<[f64; 3]>,
}

impl Observer for Tip {
    fn step(
        &mut self,
        record: &StepRecord,
        _model: &Model,
        u: &[f64],
        _v: &[f64],
        _reactions: &[f64],
    ) -> Control {
        self.times.push(record.time);
        self.history.push([
            u[dof(self.node, 0)],
            u[dof(self.node, 1)],
            u[dof(self.node, 2)],
        ]);
        Control::Continue
    }
}

/// Goal: a planar motion computed in 3-D equals the planar rod's dynamics (`cgcm::solve::
/// dynamics`, Newmark average acceleration on `(u_x, u_y, theta)`). They are comparable: the
/// Simo-Vu-Quoc update of a rotation about the fixed axis z is the additive Newmark update of
/// the angle (`exp(hat(theta e_z))` leaves `e_z` fixed, so the convection of the angular velocity
/// and acceleration is the identity), the rotary inertia about z is `rho I3` in both, the
/// gyroscopic term `w x j w` vanishes for `w` along a principal axis, both elements use the same
/// interpolation and quadrature (p + 3 Gauss points for the mass), and both start from the
/// acceleration of the equation of motion.
/// Setup: a cantilever like that of the static planar comparison (`tests/rod3d.rs`) but stockier,
/// L = 1 m, rectangle 0.01 (out of plane) x 0.02 m (in plane) tapering to 0.8 of it, paper
/// material, 8 elements of order 2, clamped at x = 0; a dead tip force (0.3 P, -P), P L^2 /
/// EI_root = 4, applied suddenly at t = 0 to the rod at rest (a large swing); 100 fixed steps of
/// 1e-3 s asked of the planar driver (T1 ~ 0.2 s), which cuts its first step back (its Newton
/// fails from the constant-acceleration predictor after the sudden load; with the static test's
/// L/h = 1000 and 2e-2 s steps it cut 45-fold) and then keeps 5e-4 s; the 3-D run takes exactly
/// the planar run's steps.
/// Reference: the planar rod's `Dynamics` (average acceleration), step by step.
/// Tolerance: the tip displacement and rotation histories within 1e-8 of their largest
/// magnitude (both solve to relative residuals 1e-12, and the motion amplifies perturbations
/// over the run); the 3-D out-of-plane motion stays zero (1e-14 m). Also the energy ledgers: the
/// largest balance error `|T + U - W_ext|` (the scheme's energy error in this nonlinear motion,
/// about 3e-3 of W_ext) must be the planar driver's to 1e-6 relative (same scheme, same
/// kinetic and strain energies, the dead load's work f . u both ways).
#[test]
fn planar_dynamics_equals_the_planar_rod() {
    let (l, w, h): (f64, f64, f64) = (1.0, 0.01, 0.02);
    let mat = Material::PAPER;
    let ei = mat.youngs_modulus * w * h.powi(3) / 12.0;
    let p = 4.0 * ei / (l * l);
    let load = [0.3 * p, -p];
    let profile = SectionProfile {
        start: SectionShape::Rectangle {
            width: w,
            thickness: h,
        },
        end: SectionShape::Rectangle {
            width: 0.8 * w,
            thickness: 0.8 * h,
        },
    };
    let (dt, steps) = (1e-3, 100);
    let Cantilever {
        mut model,
        mesh,
        tip,
    } = Cantilever::new(l, 8, 2, profile, mat, [load[0], load[1], 0.0]).unwrap();
    let root = mesh.node_near(Vector2::zeros());
    assert!(model.add_inertia());
    let n = model.n_dofs();
    let settings = DynamicSettings {
        dt_initial: dt,
        dt_max: dt,
        growth: 1.0,
        displacement_tol: None,
        min_wall_clearance: None,
        newton: NewtonSettings {
            rel_tol: 1e-10,
            max_iterations: 100,
            ..Default::default()
        },
        ..Default::default()
    };
    let mut obs = Tip {
        node: tip,
        times: Vec::new(),
        history: Vec::new(),
    };
    let stats;
    {
        let mut d = Dynamics::new(&mut model, vec![0.0; n], settings).unwrap();
        stats = d.run(dt * steps as f64, &[], &mut obs).unwrap();
        eprintln!(
            "planar: {} steps, {} rejected, {} Newton iterations",
            stats.steps, stats.rejected, stats.newton_iterations
        );
        assert!(stats.steps >= steps);
    }
    // the same mesh in 3-D
    let mut m3 = Rod3Model::from_planar_mesh(&mesh).unwrap();
    m3.clamp(root);
    m3.loads.push(Load3::Force {
        node: tip,
        force: Vector3::new(load[0], load[1], 0.0),
    });
    let nn = m3.n_nodes();
    let mut d3 = Rod3Dynamics::new(
        &m3,
        m3.reference.clone(),
        vec![Vector3::zeros(); nn],
        vec![Vector3::zeros(); nn],
        Dyn3Settings {
            dt: 1.0,
            rel_tol: 1e-12,
            ..Default::default()
        },
    )
    .unwrap();
    let mut hist3 = Vec::new();
    let mut zmax = 0.0f64;
    let mut ledger_err = 0.0f64;
    let mut balance3 = 0.0f64;
    // the 3-D run takes the planar run's steps, one by one
    for &t in &obs.times {
        d3.step(t).unwrap();
        let d = &d3;
        let du = d.state.x[tip] - d.model().reference.x[tip];
        let rot = (d.state.q[tip] * d.model().reference.q[tip].inverse()).scaled_axis();
        hist3.push([du.x, du.y, rot.z]);
        zmax = zmax.max(du.z.abs()).max(rot.x.abs()).max(rot.y.abs());
        let lg = d.ledger();
        ledger_err = ledger_err.max(lg.balance().abs() / lg.external_work.abs().max(1e-300));
        balance3 = balance3.max(lg.balance().abs());
    }
    eprintln!(
        "3-D: {} steps, {} rejected, {} Newton iterations",
        d3.stats.steps, d3.stats.rejected, d3.stats.iterations
    );
    assert_eq!(hist3.len(), obs.history.len());
    let (mut umax, mut rmax, mut du, mut dr) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (a, b) in obs.history.iter().zip(&hist3) {
        umax = umax.max(a[0].hypot(a[1]));
        rmax = rmax.max(a[2].abs());
        du = du.max((a[0] - b[0]).hypot(a[1] - b[1]));
        dr = dr.max((a[2] - b[2]).abs());
    }
    eprintln!(
        "planar dynamics: tip |u| up to {umax:.4} m, rotation up to {rmax:.4} rad; 3-D vs planar: \
         {:.2e} (displacement), {:.2e} (rotation), out of plane {zmax:.1e}; ledger error {ledger_err:.2e} of W_ext",
        du / umax,
        dr / rmax
    );
    assert!(rmax > 0.5, "large rotations expected: {rmax}");
    assert!(du < 1e-8 * umax && dr < 1e-8 * rmax, "{du:e} {dr:e}");
    assert!(zmax < 1e-14, "out of plane {zmax:e}");
    let bal = (balance3 - stats.max_balance_error).abs() / stats.max_balance_error;
    eprintln!(
        "ledger: largest |T + U - W_ext| 3-D {balance3:.6e} J, planar {:.6e} J ({bal:.1e})",
        stats.max_balance_error
    );
    assert!(bal < 1e-6, "ledgers differ: {bal:e}");
}

/// Goal: the damping and the energy ledger. Rayleigh damping of the first bending mode gives
/// the modal damping ratio `zeta = alpha_m / (2 omega_1) + beta_k omega_1 / 2`, and the ledger
/// `T + U + D` stays constant.
/// Setup: the clamped-free steel strip of the frequency test (L = 1 m, 3 x 2 mm), 4 quadratic
/// elements, started from the stress-free state with the velocity of its first in-plane mode from
/// the modal analysis (tip amplitude 1e-4 m, linear range); three runs: mass-proportional alone (alpha_m = 2 zeta
/// omega_1), stiffness-proportional alone (beta_k = 2 zeta / omega_1), and both halves,
/// zeta = 0.01; 4 damped periods with h = T_d / 100.
/// Reference: the damped oscillator started from zero displacement with velocity v0 is back at
/// zero displacement after every damped period `T_d = 2 pi / (omega_1 sqrt(1 - zeta^2))`, with
/// velocity `v0 exp(-zeta omega_1 t)`, so its energy there is `E0 exp(-2 zeta omega_1 t)`
/// exactly.
/// Tolerance: the decay exponent within 1 % (the trapezoidal rule's period error at 100 steps a
/// period, (omega h)^2 / 12 = 3e-4, moves the sampling phase, and the other modes are excited only
/// through the geometric nonlinearity at 1e-4 amplitude); the ledger balance `T + U + D` constant
/// to 1e-6 of the dissipated energy: for a linear system the ledger's mean-force work is the
/// scheme's exact discrete energy identity (module docs), and the geometric nonlinearity enters at
/// (A/L)^2 = 1e-8. (A first ledger, the trapezoid of the dissipated power, closed only to 9.9e-4
/// here, the `(omega h)^2 / 4` of the module docs.)
#[test]
fn rayleigh_damping_gives_the_modal_damping_ratio() {
    let (l, w, h): (f64, f64, f64) = (1.0, 0.003, 0.002);
    let shape = SectionShape::Rectangle {
        width: w,
        thickness: h,
    };
    let mut m = straight(4, 2, l, uniform(shape, STEEL));
    m.clamp(0);
    let md = modes(&m, &m.reference, 0.0, 1).unwrap();
    let (om, phi) = (md.omega[0], md.shapes[0].clone());
    let tip = 4;
    let (v0, w0) = modal_velocity(&phi, 1e-4 * om / phi[6 * tip + 1]);
    let zeta: f64 = 0.01;
    let td = 2.0 * PI / (om * (1.0 - zeta * zeta).sqrt());
    for (alpha_m, beta_k) in [
        (2.0 * zeta * om, 0.0),
        (0.0, 2.0 * zeta / om),
        (zeta * om, zeta / om),
    ] {
        let mut d = Rod3Dynamics::new(
            &m,
            m.reference.clone(),
            v0.clone(),
            w0.clone(),
            Dyn3Settings {
                dt: td / 100.0,
                alpha_m,
                beta_k,
                rel_tol: 1e-12,
                ..Default::default()
            },
        )
        .unwrap();
        let e0 = d.ledger().balance();
        let mut worst = 0.0f64;
        d.run(4.0 * td, &mut |d| {
            worst = worst.max((d.ledger().balance() - e0).abs());
        })
        .unwrap();
        let lg = d.ledger();
        let mech = lg.kinetic + lg.strain;
        let exponent = -(mech / e0).ln() / (2.0 * om * 4.0 * td);
        eprintln!(
            "damping alpha_m {alpha_m:.4e} beta_k {beta_k:.4e}: zeta from the decay {exponent:.6} \
             (target {zeta}), dissipated {:.4e} of {e0:.4e} J, ledger error {:.2e} of it",
            lg.dissipated,
            worst / lg.dissipated
        );
        assert!((exponent / zeta - 1.0).abs() < 1e-2, "zeta {exponent}");
        assert!(worst < 1e-6 * lg.dissipated, "ledger {worst:e}");
    }
}

/// Goal: the adaptive step. Started with a step far too large, the error estimate rejects and
/// shrinks it; tightening the tolerance reduces the error as the estimate predicts.
/// Setup: the steel strip cantilever of the frequency test (L = 1 m, 3 x 2 mm), 4 quadratic
/// elements, started from the stress-free state with the velocity of its first in-plane mode (tip
/// amplitude A = 1e-4 m, linear range; a velocity field is exactly the linear mode's, whereas a
/// displaced start through the multiplicative update would put O(A^2) into the stiffest modes,
/// whose accelerations the estimate would then resolve); first step T1/2; local error tolerances `tol = 2e-8` (m for translations, rad for
/// rotations: about (omega h)^3 A / 12 at 50 steps a period), then `tol / 8`; 2 periods.
/// Reference: the modal solution `u_tip(t) = A sin(omega_1 t)` with omega_1 from the modal
/// analysis of the same mesh (so only the time integration errs). The Zienkiewicz-Xie estimate is
/// the local error `O(h^3)`, so steps scale as `tol^(1/3)` and the global (phase) error as `h^2 ~
/// tol^(2/3)`: a factor 8 on the tolerance is a factor 2 on the number of steps and 4 on the error.
/// Tolerance: at least one rejection; the step-count ratio within 1.6-2.5 and the error ratio within
/// 2.5-6.5 (the step sequence adapts discretely, so the ratios are not exact).
#[test]
fn adaptive_steps_follow_the_error_estimate() {
    let (l, w, h): (f64, f64, f64) = (1.0, 0.003, 0.002);
    let shape = SectionShape::Rectangle {
        width: w,
        thickness: h,
    };
    let mut m = straight(4, 2, l, uniform(shape, STEEL));
    m.clamp(0);
    let md = modes(&m, &m.reference, 0.0, 1).unwrap();
    let (om, phi) = (md.omega[0], md.shapes[0].clone());
    let tip = 4;
    let amp = 1e-4;
    let (v0, w0) = modal_velocity(&phi, amp * om / phi[6 * tip + 1]);
    let period = 2.0 * PI / om;
    let mut res = Vec::new();
    for tol in [2e-8, 2e-8 / 8.0] {
        let mut d = Rod3Dynamics::new(
            &m,
            m.reference.clone(),
            v0.clone(),
            w0.clone(),
            Dyn3Settings {
                dt: period / 2.0,
                error_tol: Some((tol, tol)),
                rel_tol: 1e-12,
                ..Default::default()
            },
        )
        .unwrap();
        let mut err = 0.0f64;
        let stats = d
            .run(2.0 * period, &mut |d| {
                let u = d.state.x[tip].y - d.model().reference.x[tip].y;
                err = err.max((u - amp * (om * d.time).sin()).abs() / amp);
            })
            .unwrap();
        eprintln!(
            "adaptive tol {tol:.2e}: {} steps, {} rejected, dt {:.3e}..{:.3e} s (T1 = {period:.3e} s), \
             tip error {err:.3e} of the amplitude",
            stats.steps, stats.rejected, stats.dt_range.0, stats.dt_range.1
        );
        res.push((stats, err));
    }
    assert!(
        res[0].0.rejected > 0,
        "the first step should have been rejected"
    );
    let steps = res[1].0.steps as f64 / res[0].0.steps as f64;
    let ratio = res[0].1 / res[1].1;
    eprintln!("adaptive: step-count ratio {steps:.2}, error ratio {ratio:.2}");
    assert!((1.6..2.5).contains(&steps), "step ratio {steps}");
    assert!((2.5..6.5).contains(&ratio), "error ratio {ratio}");
}
