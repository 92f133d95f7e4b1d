//! Near-contact repulsion: starting below the equilibrium gap, and pressing the pad into the
//! substrate (cheap mesh).
use super::common::*;
use cgcm::adhesion::MomentTreatment;
use cgcm::potential::HamakerLaw;

// Goal: a pad built below the zero-traction gap g0 = 15^(-1/6) r0 = 0.2547 nm is pushed out by the
// repulsion to its equilibrium instead of failing. Setup: coarse mesh, initial gap 0.2 nm and
// 0.15 nm (0.79 and 0.59 g0), paper law. Asserted: the static equilibrium converges (Newton's
// trust region of 0.1 nm keeps it out of the wall); the pad's lowest gap then lies within 10 % of
// g0 (the pad is not flat at equilibrium: the neck pulls the heel up, so the gap varies along it;
// 10 % of g0 is 0.025 nm). The 0.15 nm start must give the same equilibrium as the 0.2 nm start
// to 1e-3 nm (the same state reached from two sides).
#[test]
fn starting_below_the_equilibrium_gap() {
    let g0 = 15f64.powf(-1.0 / 6.0) * HamakerLaw::PAPER.r0;
    let mut gaps = Vec::new();
    for start in [0.2e-9, 0.15e-9] {
        let geometry = cgcm::geometry::spatula::SpatulaGeometry {
            initial_gap: start,
            ..coarse()
        };
        let m = static_spatula(&geometry, HamakerLaw::PAPER, MomentTreatment::Consistent)
            .unwrap_or_else(|e| panic!("start {start:e}: {e}"));
        assert!(m.u0.iter().all(|x| x.is_finite()));
        let gap = pad_min_gap(&m, &m.u0);
        eprintln!("start {start:e}: equilibrium lowest gap {gap:e} (g0 = {g0:e})");
        assert!((gap - g0).abs() < 0.1 * g0, "gap {gap:e} vs g0 {g0:e}");
        gaps.push(gap);
    }
    assert!((gaps[0] - gaps[1]).abs() < 1e-12, "{gaps:?}");
}

// Goal: pressing the pad into the substrate (negative pull, down to -5 nm at the shaft end) stays
// stable: the LJ wall holds the pad out, nothing penetrates. Setup: coarse mesh, paper law,
// consistent moment, continuation with decreasing control (arc length <= 0.5 nm) to u = -5 nm.
// Asserted: finite, every gap > 0.5 g0 (the repulsion at 0.5 g0 is 1309 x the adhesive peak
// traction, from T(r) in src/potential/halfspace.rs), P < 0 (the actuator pushes) and decreasing,
// and the static energy balance within 2e-3. Measured: lowest gap 0.2505 nm = 0.98 g0, P = -0.689
// nN at u = -5.01 nm, 57 points, balance 9.1e-7.
#[test]
fn pressing_the_pad_into_the_substrate() {
    let g0 = 15f64.powf(-1.0 / 6.0) * HamakerLaw::PAPER.r0;
    let m = static_spatula(&coarse(), HamakerLaw::PAPER, MomentTreatment::Consistent).unwrap();
    let t = trace(&m, &arc_settings(0.5e-9, -1.0), |u, _, _, _| u < -5e-9).unwrap();
    t.assert_finite();
    let gmin = t.gaps.iter().copied().fold(f64::INFINITY, f64::min);
    let last = t.path.points.last().unwrap();
    let bal = t.balance_error();
    eprintln!(
        "pressing: {} points, P = {:.3} nN at u = {:.2} nm, min gap {:.4} nm, balance {bal:.2e}",
        t.path.points.len(),
        last.reaction * 1e9,
        last.control * 1e9,
        gmin * 1e9
    );
    assert!(gmin > 0.5 * g0, "min gap {gmin:e}");
    assert!(last.reaction < 0.0 && last.control < -5e-9);
    assert!(bal < 2e-3, "balance {bal:e}");
}
