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
// Status: FAILS (structured error, no panic). Measured in release with a step-by-step observer:
// the blow-up starts BEFORE jump-off, during the undamped peel. Step 1071 (t = 155.04 ns,
// u = 150.04 nm, P = 49.7 nN, dt = 4.6 ps, 37 Newton iterations) is accepted with a pad point at a
// gap of 0.0065 nm = 0.026 g0, deep in the Lennard-Jones wall: the balance error jumps from 1e-16 J
// to 5.1e-8 J (the wall's repulsive energy there). The next step (7 rejections, dt = 36 fs) ejects
// the pad with a kinetic energy of 7.8e-14 J, 45x the external work (1.76e-15 J); the spatula then
// flies (gap up to 330 nm, P +-900 nN), a second explosion follows at t = 222.8 ns (K = 2.5e-6 J,
// nodal angular velocities 1e16 rad/s, dt 1e-14 s), a pad point is driven to gap -0.11 nm, and the
// run ends with `StepTooSmall { step: 19756, time: 2.2302e-7, dt: 8.7e-18, residual: NaN }`.
// Cause: `attempt()` rejects an end state only if it is inadmissible (gap <= 0); an end state
// extrapolated from the alpha level (u1 = (w - alpha_f u_n) / (1 - alpha_f), a factor 1.9 at
// rho_inf = 0.9) can land a hair above the substrate and is accepted. Needed in
// src/solve/dynamics.rs (not owned here): also reject a step whose balance error jumps by more
// than a fraction of the mechanical energy, or whose end gap is below ~g0/2; the same spike, milder,
// is behind `velocities::balance_through_jump_off_at_0_5_m_per_s` (gap 0.057 nm) and the 6.6 %
// balance of 0.1 A_H in adhesion_strength.rs (gap 0.19 nm).
#[test]
#[ignore = "fails: undamped generalized-alpha accepts a step ending 0.0065 nm from the wall (balance +5e-8 J), see the header"]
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
