//! A very thin pad (2 nm, heel and tip) pulled off dynamically (generalized-alpha default, 5 %
//! damping, v = 0.1 m/s, consistent moment, cheap mesh); the quasi-static trace is
//! `quasistatic_cases::thin_pad_2nm` (release-only).
use super::common::*;
use cgcm::adhesion::MomentTreatment;
use cgcm::geometry::spatula::SpatulaGeometry;
use cgcm::pulloff::PullOffSettings;

// Goal: the soft thin pad runs through its long peel and detaches. Setup: as the module, Newton
// trust region (max_newton_increment) 1 nm instead of 0.1 nm (with 0.1 and 0.5 nm Newton stalls at
// the start, see quasistatic_cases::thin_pad_2nm, and the start comes from the pseudo-transient
// fallback, tests/spatula.rs; the pull itself is run here as measured with 1 nm), 0.5 nm pull
// per step, end displacement 500 nm (it detaches near 315 nm). Asserted: finite, no penetration,
// detached (lowest gap > 10 r0 at the end); the balance up to jump-off within 10 % of the work
// (measured 7.0 %, first above 5 % at u = 262 nm with no pad point in the wall, lowest gap
// 0.252 nm: it accumulates over the hundreds of element-scale snaps of the peel, where
// generalized-alpha's dissipation of unresolved modes counts as error);
// P_max within 3 % of the quasi-static P_max 27.85 nN of the continuation (measured 28.32 nN,
// +1.7 %: at 0.1 m/s the rate effect is 1 ... 3 % on this mesh, velocities.rs). Not asserted, and
// unstable: with 1 nm per step the run detaches too but P_max is 31.12 nN (+12 %) and the balance
// error 2030x the work (first above 5 % at u = 211 nm, lowest recorded gap 0.239 nm; the spike's
// step was not isolated).
#[test]
fn thin_pad_2nm_dynamic_pull_off() {
    let g = SpatulaGeometry {
        pad_thickness_heel: 2e-9,
        pad_thickness_tip: 2e-9,
        ..coarse()
    };
    let s = PullOffSettings {
        velocity: 0.1,
        end_displacement: 500e-9,
        moment: MomentTreatment::Consistent,
        max_newton_increment: 1e-9,
        ..fixed_steps()
    };
    let r = pulloff("thin 2 nm", &g, &s);
    assert_finite_run("thin 2 nm", &r);
    assert!(r.analysis.u_jump.is_finite(), "thin 2 nm: no jump-off");
    let gap = r.curve.samples.last().unwrap().min_gap;
    assert!(gap > 10.0 * s.law.r0, "thin 2 nm: final gap {gap:e}");
    let bal = relative_balance_error_until(&r, initial_balance(&g, &s), r.analysis.u_jump);
    assert!(bal < 0.10, "thin 2 nm: balance error {bal:e} of the work");
    let p = r.analysis.p_max;
    assert!(
        (p - 27.85e-9).abs() < 0.03 * 27.85e-9,
        "thin 2 nm: P_max {p:e}"
    );
}
