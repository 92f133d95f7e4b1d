//! The fitted spatula law P(u, u_dot) of paper eq. (15) (`cgcm::adhesion::tip_law`): the
//! least-squares fit on synthetic data, the tangent against finite differences, irreversibility,
//! the jump-off rule and the group scaling.
//!
//! The synthetic laws are polynomials inside the fit's own class, so an exact fit must reproduce
//! them to round-off; their magnitudes are the spatula's (u ~ 100-200 nm, P ~ 10 nN, paper Sec. 5).

use cgcm::adhesion::tip_law::*;
use cgcm::model::{Effect, MatrixSink, Pattern, State};

const U0: f64 = 100e-9; // length scale of the synthetic laws [m]
const P0: f64 = 10e-9; // force scale [N] (paper Sec. 5: P_max 8-17 nN)
const VELOCITIES: [f64; 7] = [0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0]; // paper Sec. 5

/// Synthetic law on the linear axis: P = P0 sum a_ij xi^i v^j (not separable in u and v).
fn p_linear(u: f64, v: f64) -> f64 {
    let x = u / U0;
    P0 * ((2.2 + 0.6 * v) * x
        + (-1.4 + 0.3 * v + 0.2 * v * v) * x * x
        + (0.3 - 0.1 * v) * x.powi(3)
        + 0.05 * v * v * x.powi(4))
}

fn u_jump_linear(v: f64) -> f64 {
    U0 * (1.8 + 0.3 * v - 0.1 * v * v)
}

/// Synthetic law on the log axis, s = log10 v.
fn p_log(u: f64, v: f64) -> f64 {
    let (x, s) = (u / U0, v.log10());
    P0 * ((2.0 - 0.3 * s) * x + (-1.0 - 0.2 * s + 0.05 * s * s) * x * x + 0.2 * x.powi(3))
}

fn u_jump_log(v: f64) -> f64 {
    U0 * (2.0 + 0.15 * v.log10())
}

/// Curves at the paper's velocities, 41 points each, clustered toward the jump (u ~ k^(2/3)) as a
/// dynamic run with shrinking steps would record them, optionally with Gaussian noise of std sigma.
fn curves(p: fn(f64, f64) -> f64, uj: fn(f64) -> f64, sigma: f64) -> Vec<PullOffCurve> {
    let mut rng = XorShift(0x9E3779B97F4A7C15);
    VELOCITIES
        .iter()
        .map(|&v| {
            let j = uj(v);
            let points: Vec<(f64, f64)> = (0..=40)
                .map(|k| {
                    let u = j * (k as f64 / 40.0).powf(2.0 / 3.0);
                    (u, p(u, v) + sigma * rng.gauss())
                })
                .collect();
            let p_max = (0..=4000)
                .map(|k| p(j * k as f64 / 4000.0, v))
                .fold(0.0, f64::max);
            PullOffCurve {
                velocity: v,
                points,
                p_max,
                u_jump: j,
            }
        })
        .collect()
}

struct XorShift(u64);
impl XorShift {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn gauss(&mut self) -> f64 {
        let (a, b) = (self.uniform().max(1e-300), self.uniform());
        (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
    }
}

fn linear_settings() -> FitSettings {
    FitSettings {
        degree_u: 4,
        degree_v: 2,
        jump_degree: 2,
        velocity_axis: VelocityAxis::Linear,
    }
}

fn exact_linear_law() -> SpatulaLaw {
    SpatulaLaw::fit(&curves(p_linear, u_jump_linear, 0.0), &linear_settings())
        .unwrap()
        .0
}

/// Largest |P_fit - P_true| over a grid of rates (data and in-between) and displacements below
/// the true jump-off.
fn max_error(law: &SpatulaLaw, p: fn(f64, f64) -> f64, uj: fn(f64) -> f64) -> f64 {
    let mut e = 0.0f64;
    for v in [0.01, 0.015, 0.05, 0.1, 0.3, 0.5, 0.75, 1.0] {
        for k in 0..100 {
            let u = uj(v) * k as f64 / 100.0;
            e = e.max((law.eval(u, v).p - p(u, v)).abs());
        }
    }
    e
}

/// Goal: the fit reproduces a law of its own class exactly. Setup: 7 curves x 41 points of the
/// synthetic laws, degrees (4, 2, 2) on the linear and (3, 2, 1) on the log axis. Reference: the
/// synthetic law. Tolerance: 1e-10 P0 pointwise and 1e-11 relative residuals: round-off of an SVD
/// solve whose design has condition number ~1e3-1e4 (12 coefficients).
#[test]
fn fit_recovers_synthetic_polynomial_exactly() {
    let (law, rep) =
        SpatulaLaw::fit(&curves(p_linear, u_jump_linear, 0.0), &linear_settings()).unwrap();
    assert!(rep.max_rel < 1e-11 && rep.rms_rel < 1e-11, "{rep:?}");
    assert!(max_error(&law, p_linear, u_jump_linear) < 1e-10 * P0);
    for &v in &VELOCITIES {
        assert!((law.u_jump(v).0 / u_jump_linear(v) - 1.0).abs() < 1e-12);
    }
    // P_max by 4001-point sampling on both sides: agree to the sampling resolution
    assert!(rep.p_max_rel < 1e-6, "{}", rep.p_max_rel);
    assert!(rep.u_jump_rel < 1e-12, "{}", rep.u_jump_rel);

    let log = FitSettings {
        degree_u: 3,
        degree_v: 2,
        jump_degree: 1,
        velocity_axis: VelocityAxis::Log10,
    };
    let (law, rep) = SpatulaLaw::fit(&curves(p_log, u_jump_log, 0.0), &log).unwrap();
    assert!(rep.max_rel < 1e-11, "{rep:?}");
    assert!(max_error(&law, p_log, u_jump_log) < 1e-10 * P0);
    assert!(rep.u_jump_rel < 1e-12);
    // the log axis holds the slowest data rate below it
    assert_eq!(law.rate_range(), (0.01, 1.0));
}

/// Goal: with noise the fit stays within the noise. Setup: the linear synthetic law plus Gaussian
/// noise of sigma = 1 % of P0 (deterministic xorshift seed), same degrees. Checks: the RMS residual
/// is sigma within 20 % (287 points, 12 coefficients: the sample RMS of 287 Gaussians scatters by
/// ~4 %, the fitted coefficients absorb ~2 %), and the fitted law deviates from the true one by less
/// than sigma everywhere on the grid (its standard error is ~sigma sqrt(12/287) ~ 0.2 sigma).
#[test]
fn noisy_fit_stays_within_the_noise() {
    let sigma = 0.01 * P0;
    let (law, rep) =
        SpatulaLaw::fit(&curves(p_linear, u_jump_linear, sigma), &linear_settings()).unwrap();
    assert!((rep.rms / sigma - 1.0).abs() < 0.2, "rms {:e}", rep.rms);
    let e = max_error(&law, p_linear, u_jump_linear);
    assert!(e < sigma, "max deviation {e:e} vs sigma {sigma:e}");
    insta::assert_json_snapshot!(
        "noisy_fit_residuals",
        serde_json::json!({
            "rms_over_sigma": format!("{:.3}", rep.rms / sigma),
            "max_abs_over_sigma": format!("{:.3}", rep.max_abs / sigma),
            "max_rel_to_p_max": format!("{:.3e}", rep.max_rel),
            "rms_rel_to_p_max": format!("{:.3e}", rep.rms_rel),
            "max_deviation_from_truth_over_sigma": format!("{:.3}", e / sigma),
        })
    );
}

/// Goal: the inputs are checked, naming the field.
#[test]
fn fit_validation() {
    let good = curves(p_linear, u_jump_linear, 0.0);
    let s = linear_settings();
    let mut c = good.clone();
    c[2].points.swap(3, 4);
    let e = SpatulaLaw::fit(&c, &s).unwrap_err().to_string();
    assert!(
        e.contains("`curves[2].points[4]`") && e.contains("increasing"),
        "{e}"
    );
    let mut c = good.clone();
    c[1].points.last_mut().unwrap().0 *= 1.01;
    let e = SpatulaLaw::fit(&c, &s).unwrap_err().to_string();
    assert!(
        e.contains("`curves[1].points[40]`") && e.contains("u_jump"),
        "{e}"
    );
    let e = SpatulaLaw::fit(&good[..2], &s).unwrap_err().to_string();
    assert!(e.contains("`curves`") && e.contains("at least 3"), "{e}");
    let mut c = good.clone();
    c[0].velocity = 0.0;
    let log = FitSettings {
        velocity_axis: VelocityAxis::Log10,
        ..s
    };
    let e = SpatulaLaw::fit(&c, &log).unwrap_err().to_string();
    assert!(e.contains("`curves[0].velocity`"), "{e}");
    // more coefficients than independent data: 3 points per curve, degree 8 in u
    let mut c = good.clone();
    for cv in &mut c {
        cv.points = vec![cv.points[0], cv.points[20], cv.points[40]];
    }
    let e = SpatulaLaw::fit(&c, &FitSettings { degree_u: 8, ..s })
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`fit.degree_u`") && e.contains("rank deficient"),
        "{e}"
    );
}

/// Three tips on the y dofs of nodes 0, 1, 2 (dofs 1, 4, 7) of a 9-dof system.
fn three_tips(law: SpatulaLaw, n: f64) -> SpatulaTipLaw {
    let tips = (0..3)
        .map(|i| TipNode {
            node: i,
            normal_dof: 3 * i + 1,
            u0: 0.0,
        })
        .collect();
    SpatulaTipLaw::new(tips, law, n).unwrap()
}

fn state<'a>(u: &'a [f64], v: &'a [f64], c_v: f64, time: f64) -> State<'a> {
    State {
        u,
        v,
        a: v,
        time,
        load_factor: 1.0,
        c_v,
        c_a: 0.0,
    }
}

/// Residual and dense tangent (row-major 9 x 9).
fn assemble(e: &SpatulaTipLaw, u: &[f64], v: &[f64], c_v: f64) -> (Vec<f64>, Vec<f64>) {
    let mut groups = Vec::new();
    e.connectivity(&mut groups);
    let pat = Pattern::from_groups(9, groups.iter().map(Vec::as_slice));
    let mut r = vec![0.0; 9];
    let mut k = vec![0.0; pat.nnz()];
    {
        let mut sink = MatrixSink::new(&pat, &mut k, 1.0);
        e.assemble(&state(u, v, c_v, 0.0), &mut r, Some(&mut sink))
            .unwrap();
    }
    (r, pat.to_dense(&k))
}

/// Goal: the consistent tangent N (dP/du + c_v dP/du_dot) matches central differences, in both
/// parts. Setup: 3 tips, N = 7, states inside the law (u = 0.3, 0.9, 1.5 U0 at rates 0.05, 0.3,
/// 0.7 m/s) and in the compression branch (u = -0.2 U0). FD steps 1e-6 of the scales (U0, 1 m/s).
/// Tolerance 1e-7 relative to the largest entry of each part: central-difference truncation
/// h^2 ~ 1e-12 plus round-off 1e-16 / 1e-6, and (rate part, recovered as (K(c_v) - K(0)) / c_v)
/// cancellation ~1e-16 K / (c_v dP/du_dot) ~ 1e-12.
#[test]
fn tangent_matches_finite_differences() {
    let e = three_tips(exact_linear_law(), 7.0);
    let c_v = 3.0e6; // a Newmark-like dv/du [1/s]
    for (us, vs) in [
        ([0.3, 0.9, 1.5], [0.05, 0.3, 0.7]),
        ([-0.2, 0.6, 1.1], [0.5, 0.02, 0.9]),
    ] {
        let mut u = vec![0.0; 9];
        let mut v = vec![0.0; 9];
        for i in 0..3 {
            u[3 * i + 1] = us[i] * U0;
            v[3 * i + 1] = vs[i];
        }
        let (_, k_u) = assemble(&e, &u, &v, 0.0);
        let (_, k_tot) = assemble(&e, &u, &v, c_v);
        let scale = k_u.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        let scale_v = k_tot
            .iter()
            .zip(&k_u)
            .fold(0.0f64, |a, (t, u)| a.max(((t - u) / c_v).abs()));
        assert!(scale_v > 0.0, "the rate part is missing");
        let (hu, hv) = (1e-6 * U0, 1e-6);
        for j in 0..9 {
            let fd = |du: f64, dv: f64| {
                let (mut up, mut vp, mut um, mut vm) = (u.clone(), v.clone(), u.clone(), v.clone());
                up[j] += du;
                vp[j] += dv;
                um[j] -= du;
                vm[j] -= dv;
                let rp = assemble(&e, &up, &vp, 0.0).0;
                let rm = assemble(&e, &um, &vm, 0.0).0;
                (0..9).map(|i| (rp[i] - rm[i]) / 2.0).collect::<Vec<_>>()
            };
            let d_u = fd(hu, 0.0);
            let d_v = fd(0.0, hv);
            for i in 0..9 {
                let ku_fd = d_u[i] / hu;
                let kv_fd = d_v[i] / hv; // dR/du_dot [N s/m]
                assert!(
                    (k_u[i * 9 + j] - ku_fd).abs() < 1e-7 * scale,
                    "u part ({i},{j})"
                );
                let kv = (k_tot[i * 9 + j] - k_u[i * 9 + j]) / c_v;
                assert!(
                    (kv - kv_fd).abs() < 1e-7 * scale_v,
                    "v part ({i},{j}): {kv:e} vs {kv_fd:e}"
                );
            }
        }
    }
}

/// Goal: sign and equilibrium conventions. The residual at a pulled tip is +N P (the force on the
/// structure, -N P n_s, points to the substrate); at u = 0 it vanishes for every rate (the
/// undeformed state is an equilibrium); compression is the linear C1 continuation P = k0 u; the rate
/// is clamped to [0, v_max] on the linear axis.
#[test]
fn sign_equilibrium_compression_and_clamp() {
    let law = exact_linear_law();
    for v in [0.0, 0.01, 0.4, 1.0, 3.0] {
        assert_eq!(law.eval(0.0, v).p, 0.0);
    }
    let e = three_tips(law.clone(), 5.0);
    let mut u = vec![0.0; 9];
    let v = vec![0.1; 9];
    let (r, _) = assemble(&e, &u, &v, 0.0);
    assert!(r.iter().all(|&x| x == 0.0));
    u[4] = 0.8 * U0;
    let (r, _) = assemble(&e, &u, &v, 0.0);
    assert!((r[4] - 5.0 * p_linear(0.8 * U0, 0.1)).abs() < 1e-10 * P0);
    assert!(r[4] > 0.0);
    // compression: linear with the initial slope, C1 at 0
    let h = 1e-6 * U0;
    let k0 = law.eval(h, 0.3).dp_du;
    let c = law.eval(-0.1 * U0, 0.3);
    assert!((c.dp_du / k0 - 1.0).abs() < 1e-5);
    assert!((c.p - c.dp_du * (-0.1 * U0)).abs() < 1e-15 * P0);
    assert!(c.p < 0.0);
    // rate clamp: above v_max as at v_max, below 0 as at 0, no rate derivative outside
    let (a, b) = (law.eval(U0, 2.5), law.eval(U0, 1.0));
    assert_eq!((a.p, a.dp_dv), (b.p, 0.0));
    let (a, b) = (law.eval(U0, -0.3), law.eval(U0, 0.0));
    assert_eq!((a.p, a.dp_dv), (b.p, 0.0));
    // the law's power is reported as dissipation: sum N P u_dot
    let s = state(&u, &v, 0.0, 0.0);
    assert!((e.dissipation_power(&s) - 5.0 * p_linear(0.8 * U0, 0.1) * 0.1).abs() < 1e-10 * P0);
    assert!(e.energy(&s).is_none());
}

/// Goal: jump-off rule. The law is P > 0 just below u_jump(u_dot) and 0 at and beyond it; u_jump
/// depends on the rate (here it grows with it), so at one u a slow tip is off and a fast one on;
/// commit detaches exactly the tips past their own rate's u_jump.
#[test]
fn jump_off_rule() {
    let law = exact_linear_law();
    for v in [0.01, 0.3, 1.0] {
        let uj = law.u_jump(v).0;
        assert!((uj / u_jump_linear(v) - 1.0).abs() < 1e-12);
        assert!(law.eval(uj * (1.0 - 1e-9), v).p > 0.0);
        assert_eq!(law.eval(uj, v).p, 0.0);
        assert_eq!(law.eval(1.3 * uj, v).dp_du, 0.0);
    }
    let u_mid = 0.5 * (u_jump_linear(0.01) + u_jump_linear(1.0));
    assert_eq!(law.eval(u_mid, 0.01).p, 0.0);
    assert!(law.eval(u_mid, 1.0).p > 0.0);
    let mut e = three_tips(law, 1.0);
    let mut u = vec![0.0; 9];
    let mut v = vec![0.0; 9];
    (u[1], v[1]) = (u_mid, 0.01); // past its jump-off
    (u[4], v[4]) = (u_mid, 1.0); // not yet (faster, later jump-off)
    (u[7], v[7]) = (0.5 * U0, 0.01);
    e.commit(&state(&u, &v, 0.0, 2e-6));
    assert_eq!(e.attached(), &[false, true, true]);
    assert_eq!(e.detached_at(), &[Some(2e-6), None, None]);
    assert_eq!(e.status().unwrap(), "2 of 3 tips attached");
    assert_eq!(e.active_count(), Some(2));
}

/// Goal: irreversibility. assemble never changes the state (a trial state past jump-off gives no
/// force, but going back restores it); only commit detaches; a detached tip carries no force and no
/// stiffness even back at small u.
#[test]
fn detached_tips_stay_detached() {
    let law = exact_linear_law();
    let uj = law.u_jump(0.1).0;
    let mut e = three_tips(law, 3.0);
    let v = vec![0.1; 9];
    let mut u = vec![0.0; 9];
    u[1] = 0.5 * uj;
    let (r_before, _) = assemble(&e, &u, &v, 0.0);
    assert!(r_before[1] > 0.0);
    u[1] = 1.05 * uj;
    let (r, _) = assemble(&e, &u, &v, 0.0);
    assert_eq!(r[1], 0.0);
    assert_eq!(e.attached_count(), 3, "assemble must not change state");
    u[1] = 0.5 * uj;
    assert_eq!(assemble(&e, &u, &v, 0.0).0, r_before);
    e.commit(&state(&u, &v, 0.0, 1e-6));
    assert_eq!(e.attached_count(), 3);
    u[1] = 1.05 * uj;
    e.commit(&state(&u, &v, 0.0, 2e-6));
    assert_eq!(e.attached(), &[false, true, true]);
    // back below u_jump, even at u = 0.5 uj or in compression: nothing
    for back in [0.5 * uj, 0.0, -0.1 * uj] {
        u[1] = back;
        let (r, k) = assemble(&e, &u, &v, 1e6);
        assert_eq!((r[1], k[9 + 1]), (0.0, 0.0));
        e.commit(&state(&u, &v, 0.0, 3e-6));
    }
    assert_eq!(e.detached_at()[0], Some(2e-6));
    assert_eq!(e.status().unwrap(), "2 of 3 tips attached");
}

/// Goal: a tip standing for N spatulae carries N times the force and stiffness of one.
/// Tolerance: 1e-15 relative (one multiplication).
#[test]
fn group_scaling() {
    let law = exact_linear_law();
    let (one, many) = (three_tips(law.clone(), 1.0), three_tips(law, 37.0));
    let mut u = vec![0.0; 9];
    let mut v = vec![0.0; 9];
    for i in 0..3 {
        u[3 * i + 1] = (0.4 + 0.5 * i as f64) * U0;
        v[3 * i + 1] = 0.2 + 0.3 * i as f64;
    }
    let (r1, k1) = assemble(&one, &u, &v, 2e6);
    let (rn, kn) = assemble(&many, &u, &v, 2e6);
    for i in 0..9 {
        assert!((rn[i] - 37.0 * r1[i]).abs() <= 1e-15 * rn[i].abs());
    }
    for i in 0..81 {
        assert!((kn[i] - 37.0 * k1[i]).abs() <= 1e-15 * kn[i].abs());
    }
    let e = SpatulaTipLaw::new(vec![], exact_linear_law(), 1.0).unwrap_err();
    assert!(e.to_string().contains("`tip_law.tips`"));
    let tip = TipNode {
        node: 0,
        normal_dof: 1,
        u0: 0.0,
    };
    let e = SpatulaTipLaw::new(vec![tip], exact_linear_law(), 0.0).unwrap_err();
    assert!(e.to_string().contains("`tip_law.group_size`"));
    let e = SpatulaTipLaw::new(vec![tip, tip], exact_linear_law(), 1.0).unwrap_err();
    assert!(e.to_string().contains("`tip_law.tips[1].normal_dof`"));
}

// ---------------------------------------------------------------------------------------------
// Friction at the tips (`cgcm::seta::tip_law::friction`)
// ---------------------------------------------------------------------------------------------

/// Shear capacity and stick stiffness of one spatula of the friction tests (the magnitudes of
/// `figures/friction/seta`: ~90 nN and ~3 N/m).
const T_S: f64 = 90e-9;
const K_S: f64 = 3.0;

/// The three tips of [`three_tips`] with tangential dofs 0 and 2 of each node (a 3-D tip's two
/// tangential directions, here on a 9-dof system) and `N` spatulae each.
fn rubbing_tips(n: f64) -> SpatulaTipLaw {
    three_tips(exact_linear_law(), n)
        .with_friction(
            TipFrictionLaw {
                capacity: T_S,
                stiffness: K_S,
            },
            (0..3).map(|i| vec![3 * i, 3 * i + 2]).collect(),
        )
        .unwrap()
}

/// Goal: the return mapping is the closed form of the module docs. Setup: one spatula, anchor at
/// the origin; a trial inside the disc |f| <= T (stick: f = k x, the anchor stays), one outside
/// at an oblique direction (slip: |f| = T along the trial, anchor at x - f/k), a one-component
/// slip (tangent 0). Tolerance: 1e-15 relative (a few flops).
#[test]
fn tip_friction_return_mapping_closed_forms() {
    let law = TipFrictionLaw {
        capacity: T_S,
        stiffness: K_S,
    };
    let x = [0.3 * T_S / K_S, -0.4 * T_S / K_S]; // |k x| = 0.5 T
    let s = law.map(x, [0.0; 2], 2);
    assert!(!s.slipping);
    assert_eq!(s.force, [K_S * x[0], K_S * x[1]]);
    assert_eq!(s.anchor, [0.0; 2]);
    assert_eq!(s.tangent, [[K_S, 0.0], [0.0, K_S]]);
    let x = [3.0 * T_S / K_S, -4.0 * T_S / K_S]; // |k x| = 5 T
    let s = law.map(x, [0.0; 2], 2);
    assert!(s.slipping);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-15 * b.abs().max(T_S);
    assert!(close(s.force[0], 0.6 * T_S) && close(s.force[1], -0.8 * T_S));
    assert!(close(s.anchor[0] * K_S, 2.4 * T_S) && close(s.anchor[1] * K_S, -3.2 * T_S));
    // tangent T/|f*| k (I - e e^T) with e = (0.6, -0.8), T / |f*| = 1/5
    let e = [0.6, -0.8];
    for c in 0..2 {
        for d in 0..2 {
            let want = 0.2 * K_S * (f64::from(u8::from(c == d)) - e[c] * e[d]);
            assert!((s.tangent[c][d] - want).abs() <= 1e-15 * K_S, "({c},{d})");
        }
    }
    let s = law.map([-2.0 * T_S / K_S, 0.0], [0.0; 2], 1);
    assert!(s.slipping && s.force == [-T_S, 0.0] && s.tangent == [[0.0; 2]; 2]);
}

/// Goal: the tip law's tangent with friction matches central differences of its residual, in
/// stick and in slip (the slip block is the projection, off-diagonal and symmetric). Setup: 3
/// tips, N = 5, anchors committed at an earlier state, tips 0 and 2 slipping (|f*| = 2.5 T and
/// 1.7 T), tip 1 sticking (0.6 T); normal dofs inside the law. FD step 1e-7 T / k (the slip
/// tangent varies over T / k). Tolerance 1e-6 of k N: truncation h^2 / (T/k)^2 ~ 1e-14 times the
/// curvature, round-off 1e-16 T / h ~ 1e-9 k.
#[test]
fn tip_friction_tangent_matches_finite_differences() {
    let mut e = rubbing_tips(5.0);
    let v = vec![0.0; 9];
    let mut u0 = vec![0.0; 9];
    for i in 0..3 {
        u0[3 * i + 1] = 0.3 * U0;
        u0[3 * i] = 0.2 * T_S / K_S * i as f64;
    }
    e.commit(&state(&u0, &v, 0.0, 1e-6));
    let a = T_S / K_S;
    let mut u = u0.clone();
    u[0] += 1.5 * a;
    u[2] += 2.0 * a; // tip 0: |(1.5, 2.0)| a = 2.5 a
    u[3] += 0.6 * a; // tip 1: 0.6 a
    u[6] -= 0.8 * a;
    u[8] += 1.5 * a; // tip 2: |(-0.8, 1.5)| a = 1.7 a
    let (_, k) = assemble(&e, &u, &v, 0.0);
    let h = 1e-7 * a;
    let mut off_diagonal = 0.0f64;
    for j in [0, 2, 3, 5, 6, 8] {
        let (mut up, mut um) = (u.clone(), u.clone());
        up[j] += h;
        um[j] -= h;
        let (rp, rm) = (assemble(&e, &up, &v, 0.0).0, assemble(&e, &um, &v, 0.0).0);
        for i in [0, 2, 3, 5, 6, 8] {
            let fd = (rp[i] - rm[i]) / (2.0 * h);
            assert!(
                (k[i * 9 + j] - fd).abs() < 1e-6 * 5.0 * K_S,
                "({i},{j}): {:e} vs {fd:e}",
                k[i * 9 + j]
            );
            if i != j && i / 3 == j / 3 {
                off_diagonal = off_diagonal.max(k[i * 9 + j].abs());
                assert_eq!(k[i * 9 + j], k[j * 9 + i], "symmetric");
            }
        }
    }
    assert!(
        off_diagonal > 0.1 * K_S,
        "the slip block must couple x and z"
    );
    assert_eq!(e.slipping_count(), 0, "assemble leaves the history");
}

/// Goal: friction history. Assembly leaves the anchors; a monotone drag committed in steps
/// slips at N T and dissipates N T (X - T/k) (closed form of a spring-slider dragged by X); the
/// reverse drag unloads elastically over 2 T / k and then slips at -N T; a released tip carries
/// no tangential force; bad input names its field; a tip law built without friction has none.
/// Tolerance: 1e-12 relative (sums of a few hundred exact increments).
#[test]
fn tip_friction_history_release_and_validation() {
    let n = 4.0;
    let mut e = rubbing_tips(n);
    let v = vec![0.0; 9];
    let mut u = vec![0.0; 9];
    for i in 0..3 {
        u[3 * i + 1] = 0.3 * U0;
    }
    let a = T_S / K_S;
    let steps = 200;
    let x_end = 5.0 * a;
    for s in 1..=steps {
        u[0] = x_end * s as f64 / steps as f64;
        let before = e.tangential_forces(&state(&u, &v, 0.0, 0.0));
        let _ = assemble(&e, &u, &v, 0.0);
        assert_eq!(before, e.tangential_forces(&state(&u, &v, 0.0, 0.0)));
        e.commit(&state(&u, &v, 0.0, s as f64 * 1e-9));
    }
    let f = e.tangential_forces(&state(&u, &v, 0.0, 0.0));
    assert!((f[0][0] - n * T_S).abs() < 1e-12 * n * T_S, "{:e}", f[0][0]);
    assert_eq!(f[1], [0.0; 2], "an undragged tip carries nothing");
    assert_eq!(e.slipping_count(), 1);
    let want = n * T_S * (x_end - a);
    assert!(
        (e.friction_dissipated() - want).abs() < 1e-12 * want,
        "{:e} vs {want:e}",
        e.friction_dissipated()
    );
    let meter = e.friction_meter().unwrap().read();
    assert_eq!((meter.slipping, meter.commits), (1, steps));
    // back by 1.5 a: elastic, f = N (T - k 1.5 a) = -0.5 N T; back by 3 a: slipping at -N T
    u[0] = x_end - 1.5 * a;
    let f = e.tangential_forces(&state(&u, &v, 0.0, 0.0))[0][0];
    assert!((f + 0.5 * n * T_S).abs() < 1e-12 * n * T_S, "{f:e}");
    u[0] = x_end - 3.0 * a;
    let f = e.tangential_forces(&state(&u, &v, 0.0, 0.0))[0][0];
    assert!((f + n * T_S).abs() < 1e-12 * n * T_S, "{f:e}");
    // tip 0 released: its tangential force goes with its normal one
    u[1] = 1.05 * e.law().u_jump(0.0).0;
    e.commit(&state(&u, &v, 0.0, 1.0));
    assert_eq!(e.attached(), &[false, true, true]);
    assert_eq!(e.tangential_forces(&state(&u, &v, 0.0, 0.0))[0], [0.0; 2]);
    assert_eq!(assemble(&e, &u, &v, 0.0).0[0], 0.0);
    // without friction: nothing built
    let plain = three_tips(exact_linear_law(), n);
    assert!(plain.friction_law().is_none() && plain.friction_meter().is_none());
    let mut groups = Vec::new();
    plain.connectivity(&mut groups);
    assert_eq!(groups, vec![vec![1], vec![4], vec![7]]);
    // bad input
    let bad = |law: TipFrictionLaw, dofs: Vec<Vec<usize>>| {
        three_tips(exact_linear_law(), n)
            .with_friction(law, dofs)
            .unwrap_err()
            .to_string()
    };
    let good = TipFrictionLaw {
        capacity: T_S,
        stiffness: K_S,
    };
    let dofs = || (0..3).map(|i| vec![3 * i]).collect::<Vec<_>>();
    let e = bad(
        TipFrictionLaw {
            capacity: -1.0,
            ..good
        },
        dofs(),
    );
    assert!(e.contains("`tip_law.friction.capacity`"), "{e}");
    let e = bad(
        TipFrictionLaw {
            stiffness: 0.0,
            ..good
        },
        dofs(),
    );
    assert!(e.contains("`tip_law.friction.stiffness`"), "{e}");
    let e = bad(good, vec![vec![0], vec![3]]);
    assert!(e.contains("`tip_law.friction.dofs`"), "{e}");
    let e = bad(good, vec![vec![0], vec![4], vec![6]]);
    assert!(e.contains("`tip_law.friction.dofs[1]`"), "{e}");
    let e = bad(good, vec![vec![0], vec![0, 3], vec![6]]);
    assert!(e.contains("`tip_law.friction.dofs[1]`"), "{e}");
    let e = bad(good, vec![vec![0], vec![], vec![6]]);
    assert!(e.contains("`tip_law.friction.dofs[1]`"), "{e}");
}

/// Goal: the piecewise form checks its data as the polynomial form does (naming the field), needs
/// two velocities and positive ones, and the law's JSON says which form it holds and reads back as
/// the same law. Setup: the log-axis synthetic curves (they rise up to the jump-off, so the peak
/// is looked for up to 40 nm before it, `release_window`), 4 rise and 2 decay intervals (the
/// curves' ~10 points past that peak carry no more). Reference: the fitted law itself. Tolerance: exact (the JSON
/// round trip of f64 is exact).
#[test]
fn piecewise_fit_validation_and_tagged_json() {
    let good = curves(p_log, u_jump_log, 0.0);
    let s = PiecewiseSettings {
        release_window: 40e-9,
        decay_intervals: 2,
        ..PiecewiseSettings::default()
    };
    let e = SpatulaLaw::fit_piecewise(&good[..1], &s)
        .unwrap_err()
        .to_string();
    assert!(e.contains("`curves`") && e.contains("at least 2"), "{e}");
    let mut c = good.clone();
    c[0].velocity = 0.0;
    let e = SpatulaLaw::fit_piecewise(&c, &s).unwrap_err().to_string();
    assert!(
        e.contains("`curves[0].velocity`") && e.contains("> 0"),
        "{e}"
    );
    let mut c = good.clone();
    c[2].points.swap(3, 4);
    let e = SpatulaLaw::fit_piecewise(&c, &s).unwrap_err().to_string();
    assert!(e.contains("`curves[2].points[4]`"), "{e}");

    let (law, _) = SpatulaLaw::fit_piecewise(&good, &s).unwrap();
    assert!(matches!(law, SpatulaLaw::Piecewise(_)));
    assert!(law.peak_knots().is_some());
    let json = serde_json::to_value(&law).unwrap();
    assert!(json.get("piecewise").is_some(), "{json}");
    let back: SpatulaLaw = serde_json::from_value(json).unwrap();
    assert_eq!(back, law);

    let poly = exact_linear_law();
    assert!(poly.peak_knots().is_none());
    let json = serde_json::to_value(&poly).unwrap();
    assert!(json.get("polynomial").is_some(), "{json}");
    assert_eq!(serde_json::from_value::<SpatulaLaw>(json).unwrap(), poly);
}
