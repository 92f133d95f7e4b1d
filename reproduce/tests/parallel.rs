//! The velocity sweeps of the figures run in parallel (rayon) and must give exactly the serial
//! results, in the order of the velocities.

use cgcm::geometry::spatula::SpatulaGeometry;
use cgcm::pulloff::run_pulloff;
use reproduce::spatula;

// Goal: `spatula::run_all` (the fig2/fig3 path, rayon-parallel over velocities) returns, bit for
// bit and in order, what one serial `run_pulloff` per velocity returns.
// Setup: a coarse spatula (pad 10, neck 3, shaft 4 elements, the default's end and order) at 1 and 0.5 m/s with the
// figures' settings (`spatula::settings`), so that the test takes about a second.
// Reference: the serial runs. Tolerance: none (runs share no state, so any difference, including a
// permutation of the results, is a bug). The Debug text is compared so that a NaN (a pad that never
// detached) compares equal to itself; every f64 prints in round-trip form.
#[test]
fn parallel_sweep_equals_serial_runs() {
    let geometry = SpatulaGeometry {
        pad_elements: 10,
        neck_elements: 3,
        shaft_elements: 4,
        ..SpatulaGeometry::default()
    };
    let velocities = [1.0, 0.5];
    let parallel = spatula::run_all(&geometry, &velocities).unwrap();
    let serial: Vec<_> = velocities
        .iter()
        .map(|&v| run_pulloff(&geometry, &spatula::settings(v), &mut |_| {}).unwrap())
        .collect();
    assert_eq!(parallel.len(), velocities.len());
    for (i, (p, s)) in parallel.iter().zip(&serial).enumerate() {
        assert_eq!(
            format!("{p:?}"),
            format!("{s:?}"),
            "v = {} m/s: the parallel run differs from the serial one",
            velocities[i]
        );
    }
    // The two velocities give different curves, so a swapped order would have been caught.
    assert_ne!(serial[0].analysis.p_max, serial[1].analysis.p_max);
    assert!(serial.iter().all(|r| r.analysis.p_max.is_finite()));
}
