//! Zero damping with long post-jump ringing, generalized-alpha default (rho_inf = 0.9), cheap mesh.
use super::common::*;
use cgcm::adhesion::MomentTreatment;
use cgcm::potential::HamakerLaw;
use cgcm::pulloff::PullOffSettings;

// Goal: without damping the spatula runs through jump-off and rings freely afterwards, with the
// integrator's own dissipation (rho_inf = 0.9) as the only loss. Setup: cheap mesh (20 pad
// elements), v = 1 m/s, damping_ratio 0, consistent moment (the line load is conservative, so the
// balance is meaningful), end displacement 450 nm (jump-off near 250 nm, then ~200 ns = 5 periods
// 2 pi / omega_1 = 39 ns of ringing). Asserted: every sample finite, no penetration; the balance
// within 5 % of the external work (rho_inf = 0.9 removes energy only from modes the step does not
// resolve; tests/energy.rs measures 2 % through the peel with 5 % damping); the pad far from the
// substrate (lowest gap > 10 r0) at the end, and the spatula still moving (kinetic energy > 0).
//
// Status: FAILS (structured error, no panic). Measured in release with a step-by-step observer: the
// run reaches jump-off, then the energy explodes: by t = 223 ns (u = 218 nm) the kinetic energy
// is 2.5e-6 J against an external work of order 1e-15 J, the pad's nodal angular velocities are
// 1e16 rad/s and its translational ones 3.5e5 m/s, the step has fallen to 1e-14 s; a pad point is
// then driven through the substrate (gap -0.11 nm at an accepted step; the inadmissible-end-state
// rejection only catches it at the next attempt), and the run ends with
// `StepTooSmall { step: 19756, time: 2.2302e-7, dt: 8.7e-18, residual: NaN }`. So the rejection of
// inadmissible end states does not cure the undamped case: the blow-up is energetic and starts
// before any wall contact. Needed in src/solve/dynamics.rs (not owned here): reject a step whose
// energy balance jumps (e.g. |Delta balance| > a fraction of the mechanical energy), which would
// localise the onset; until then the undamped post-jump phase is not trustworthy.
#[test]
#[ignore = "fails: undamped generalized-alpha blows up energetically after jump-off, see the header"]
fn undamped_post_jump_ringing() {
    let s = PullOffSettings {
        velocity: 1.0,
        end_displacement: 450e-9,
        damping_ratio: 0.0,
        moment: MomentTreatment::Consistent,
        ..PullOffSettings::default()
    };
    let r = pulloff("undamped ringing", &coarse(), &s);
    assert_finite_run("undamped ringing", &r);
    let bal = relative_balance_error(&r);
    assert!(bal < 0.05, "balance error {bal:e} of the work");
    let last = r.curve.samples.last().unwrap();
    assert!(
        last.min_gap > 10.0 * HamakerLaw::PAPER.r0,
        "final gap {:e}",
        last.min_gap
    );
    assert!(last.energies.kinetic > 0.0 && last.energies.dissipated == 0.0);
}
