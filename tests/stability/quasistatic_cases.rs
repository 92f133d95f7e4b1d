//! Quasi-static hard cases, traced by arc-length continuation through jump-off
//! (`cgcm::solve::continuation`) on the cheap mesh (20 pad elements; the continuation's P_max on it
//! differs from the default mesh's by a few per cent, which these tests do not depend on).
//!
//! Common assertions, each case: every point finite and the pad never penetrating (gap > 0);
//! convergence (an `Err` fails the test with its structured message); the static energy balance
//! `int P du = Delta(strain + adhesion)` with the conservative line load (`MomentTreatment::Consistent`)
//! within 2e-3 of the largest stored-energy change (trapezoidal work on arc steps <= 2 nm, error
//! O(ds^2); the adhesion cutoff's energy jump is below 3.4e-4 Delta gamma per area); and P_max and the
//! quasi-static jump-off displacement agree within 2 % between arc lengths of 2 nm and 1 nm (the
//! limit points are interpolated; 2 % allows the mesh-scale snap-backs to be resolved differently).
use super::common::*;
use cgcm::adhesion::MomentTreatment;
use cgcm::geometry::spatula::SpatulaGeometry;
use cgcm::potential::HamakerLaw;
use cgcm::pulloff::PullOffSettings;

/// Trace to detachment (gap > 10 r0) at arc lengths 2 and 1 nm; check the common assertions.
/// Returns (P_max, u_jump) of the finer run.
fn traced_case(name: &str, g: &SpatulaGeometry, law: HamakerLaw) -> (f64, f64) {
    let m = static_spatula(g, law, MomentTreatment::Consistent).expect("initial equilibrium");
    let stop = 10.0 * law.r0;
    let mut out = Vec::new();
    for ds in [2e-9, 1e-9] {
        let p_max = std::cell::Cell::new(0.0f64);
        let t = trace(&m, &arc_settings(ds, 1.0), |u, gap, p, du_ds| {
            p_max.set(p_max.get().max(p));
            gap > stop || u > 2e-6 || (du_ds < 0.0 && p < 0.05 * p_max.get())
        })
        .unwrap_or_else(|e| panic!("{name}, ds = {ds:e}: {e}"));
        t.assert_finite();
        let bal = t.balance_error();
        let (p, uj) = (t.p_max(), t.u_jump());
        eprintln!(
            "{name} ds = {ds:e}: {} points, {} rejected, P_max = {:.3} nN, u_jump = {:.1} nm, \
             balance {bal:.2e}, last gap {:.2} nm",
            t.path.points.len(),
            t.path.rejected,
            p * 1e9,
            uj * 1e9,
            t.gaps.last().unwrap() * 1e9
        );
        assert!(bal < 2e-3, "{name}: static energy balance {bal:e}");
        let last = t.path.points.last().unwrap();
        assert!(
            *t.gaps.last().unwrap() > stop || last.reaction < 0.05 * p,
            "{name}: the path did not pass jump-off"
        );
        assert!(p > 0.0 && uj.is_finite(), "{name}: no jump-off found");
        out.push((p, uj));
    }
    let (c, f) = (out[0], out[1]);
    assert!(
        (c.0 - f.0).abs() < 0.02 * f.0,
        "{name}: P_max {} vs {}",
        c.0,
        f.0
    );
    assert!(
        (c.1 - f.1).abs() < 0.02 * f.1,
        "{name}: u_jump {} vs {}",
        c.1,
        f.1
    );
    f
}

// Goal: the paper's spatula (cheap mesh) traced through jump-off, the reference for the others.
// Setup: coarse mesh, A_H = 1e-19 J, r0 = 0.4 nm, consistent moment. Asserted: the common ones.
#[test]
fn paper_spatula_through_jump_off() {
    let (p, uj) = traced_case("paper", &coarse(), HamakerLaw::PAPER);
    assert!(p > 5e-9 && p < 50e-9, "P_max {p:e}");
    assert!(uj > 50e-9 && uj < 400e-9, "u_jump {uj:e}");
}

// Goal: a very thin pad (2 nm, heel and tip) stays stable: the line load's thickness quotient and the
// stiff-in-adhesion, soft-in-bending pad. Setup: coarse mesh, paper law, consistent moment, Newton
// trust region 1 nm (not the default 0.1 nm: with 0.1 nm the initial static equilibrium fails with
// StepTooSmall at load factor 0, residual 4.8e-10 N, for any iteration limit up to 2000 and for
// initial gaps 0.24 ... 0.30 nm; with 1 nm it converges in 10 iterations, lowest gap 0.2478 nm,
// largest displacement 1.87 nm. Two src findings: the scaled-down Newton increments stall on the
// soft pad, and `solve_static`'s cut-back cannot help because the line load does not scale with
// the load factor; the pull-off's `adhered_equilibrium` now falls back on pseudo-transient
// continuation there, tests/spatula.rs). Traced to u = 200 nm (past P_max at ~150 nm; the thin pad then peels through
// hundreds of element-scale snap-backs, so the path to detachment takes > 20000 arc steps).
// Asserted: finite, no penetration, the static balance within 2e-3, and P_max within 2 % between
// arc lengths 2 and 1 nm (measured over the whole peel: 27.853 and 27.854 nN). The quasi-static
// jump-off displacement is not compared: which of the many snap-back turning points is the last
// one depends on the arc length (measured 327 vs 234 nm).
#[test]
#[ignore = "release-only: run by .ci/run with --release -- --ignored"]
fn thin_pad_2nm() {
    let g = SpatulaGeometry {
        pad_thickness_heel: 2e-9,
        pad_thickness_tip: 2e-9,
        ..coarse()
    };
    let s = PullOffSettings {
        moment: MomentTreatment::Consistent,
        max_newton_increment: 1e-9,
        ..fixed_steps()
    };
    let m = static_spatula_with(&g, &s).expect("initial equilibrium, 1 nm trust region");
    let mut p = Vec::new();
    for ds in [2e-9, 1e-9] {
        let t = trace(&m, &arc_settings(ds, 1.0), |u, _, _, _| u > 200e-9)
            .unwrap_or_else(|e| panic!("thin 2 nm, ds = {ds:e}: {e}"));
        t.assert_finite();
        let bal = t.balance_error();
        eprintln!(
            "thin 2 nm ds = {ds:e}: {} points, P_max = {:.3} nN, balance {bal:.2e}",
            t.path.points.len(),
            t.p_max() * 1e9
        );
        assert!(bal < 2e-3, "thin 2 nm: static energy balance {bal:e}");
        p.push(t.p_max());
    }
    assert!((p[0] - p[1]).abs() < 0.02 * p[1], "thin 2 nm: P_max {p:?}");
}

// Goal: a thick pad (20 nm heel, 15 nm tip): a stiff pad peels in one snap.
#[test]
fn thick_pad_20nm() {
    let g = SpatulaGeometry {
        pad_thickness_heel: 20e-9,
        pad_thickness_tip: 15e-9,
        ..coarse()
    };
    traced_case("thick 20 nm", &g, HamakerLaw::PAPER);
}

// Strong and weak adhesion: tests/stability/adhesion_strength.rs, with the dynamic pull-off (the
// continuation version ended in StepTooSmall after 14008 steps, wandering past jump-off on the
// re-adhering branch).
