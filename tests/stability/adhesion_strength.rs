//! Strong (10 A_H) and weak (0.1 A_H) adhesion with the dynamic pull-off (generalized-alpha
//! default, 5 % damping, v = 0.1 m/s, consistent moment, cheap mesh, the dynamics' energy-creation
//! check on: `max_energy_gain = 1e-3`, meaningful because the consistent line load is conservative
//! and the damping's loss is booked). Replaces the continuation
//! version, which wandered on the re-adhering branch past jump-off (StepTooSmall after 14008 steps).
use super::common::*;
use cgcm::adhesion::MomentTreatment;
use cgcm::potential::HamakerLaw;
use cgcm::pulloff::PullOffSettings;

fn run(name: &str, factor: f64, end: f64) -> (f64, f64) {
    let law = HamakerLaw {
        hamaker: factor * HamakerLaw::PAPER.hamaker,
        ..HamakerLaw::PAPER
    };
    let mut s = PullOffSettings {
        velocity: 0.1,
        law,
        end_displacement: end,
        moment: MomentTreatment::Consistent,
        ..fixed_steps()
    };
    s.dynamics.max_energy_gain = Some(1e-3);
    let r = pulloff(name, &coarse(), &s);
    assert_finite_run(name, &r);
    assert!(
        r.analysis.u_jump.is_finite(),
        "{name}: no jump-off by {end:e}"
    );
    let gap = r.curve.samples.last().unwrap().min_gap;
    assert!(gap > 10.0 * law.r0, "{name}: final gap {gap:e}");
    let bal = relative_balance_error_until(&r, initial_balance(&coarse(), &s), r.analysis.u_jump);
    (r.analysis.p_max, bal)
}

// Goal: the pull-off stays stable from weak to strong adhesion, and P_max scales with A_H as
// peeling theory says. Setup: A_H x 10, x 1, x 0.1 (r0 fixed, so Delta gamma ∝ A_H); end
// displacement 1.5 um for 10 A_H (it jumps off near 0.5 um), 400 nm otherwise. Asserted: finite,
// no penetration, detached (gap > 10 r0 at the end), the balance up to jump-off within 5 % of the
// work (as tests/stability/velocities.rs; measured 1.23, 1.21, 1.19 % for 10, 1, 0.1 A_H; without
// the energy check 0.1 A_H gave 6.6 %: at jump-off one 2.5 ns step ended with a pad point at
// 0.19 nm = 0.76 g0, above the wall check's 0.5 g0, and created energy against only 2e-16 J of
// work; 10 A_H gave 3.3 % and needed 28 s instead of 6.5 s in release), and the scaling: Kendall's peel of an inextensible tape,
// P = w Delta gamma / (1 - cos theta), gives P ∝ A_H (exponent 1, a factor 10 per decade); a peel
// governed by the pad's bending stiffness gives P ∝ sqrt(EI Delta gamma) (exponent 1/2, 3.16 per
// decade). Strong adhesion deforms the spatula into the tension-dominated Kendall regime, weak
// adhesion leaves it bending-dominated, so the band per decade is: 10 A_H / A_H in [5, 12]
// (exponent 0.70 ... 1.08) and A_H / 0.1 A_H in [2.5, 6] (0.40 ... 0.78). Measured: 230.6, 23.74,
// 6.28 nN, i.e. x9.71 (exponent 0.99, Kendall) above and x3.78 (exponent 0.58, bending) below.
#[test]
fn strong_and_weak_adhesion_dynamic() {
    let (ps, bs) = run("A_H x 10", 10.0, 1.5e-6);
    let (p1, b1) = run("A_H x 1", 1.0, 400e-9);
    let (pw, bw) = run("A_H x 0.1", 0.1, 400e-9);
    let (up, down) = (ps / p1, p1 / pw);
    eprintln!(
        "P_max {:.3} / {:.3} / {:.3} nN: per decade x{up:.2} (exponent {:.2}) above A_H, \
         x{down:.2} (exponent {:.2}) below",
        ps * 1e9,
        p1 * 1e9,
        pw * 1e9,
        up.log10(),
        down.log10()
    );
    for (name, b, bound) in [
        ("10 A_H", bs, 0.05),
        ("A_H", b1, 0.05),
        ("0.1 A_H", bw, 0.05),
    ] {
        assert!(b < bound, "{name}: balance error {b:e} of the work");
    }
    assert!((5.0..12.0).contains(&up), "10 A_H / A_H = {up}");
    assert!((2.5..6.0).contains(&down), "A_H / 0.1 A_H = {down}");
}
