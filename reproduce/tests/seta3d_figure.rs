//! Snapshot test of the 3-D seta figure (`figures/seta3d`): it recomputes the figure through the
//! same code path as `cargo run --release -p reproduce --bin seta3d`, asserts the headline numbers,
//! checks that the committed `figures/seta3d/pmax.csv` is the regenerated one, and holds the data
//! in insta snapshots rounded to significant digits. About 10 min on 2 cores in release, so it is
//! ignored in `cargo test --workspace` and run by `.ci/run` with `--release -- --ignored`.

use reproduce::output::sig;
use reproduce::{seta, seta3d};
use std::fmt::Write;

// Goal: the 3-D seta's Fig. 5 (seven velocities) and Fig. 4 frames.
// Setup: the law fitted to the committed Fig. 3 curves (reproduce::seta3d::figure_law), the 3-D
// reference tree calibrated to omega_1 (reproduce::seta3d::calibrated_geometry3), the figure
// settings (reproduce::seta3d::settings3).
// References: paper Sec. 5: omega_1 = 2.29e5 rad/s (the calibration target), c_s = 0.437 us
// (derived); P_max grows with v (Fig. 5b) and stays below 40 uN (Sec. 5, Autumn et al. 2000);
// every tip lets go before the run ends (the paper's jump-off).
// Tolerances: 1 % on omega_1 and c_s (the reproduction's acceptance band); 4 significant digits
// between the committed and the regenerated P_max table; the energy ledger closes to 1e-2 of the
// support's work at every velocity (the trapezoid of the tip forces is first order across each of
// the 16 releases, where a tip's force drops to zero within a step: tests/seta3d.rs measures 6.3e-4
// for 6 releases on the planar tree).
#[test]
#[ignore = "about 10 min in release: run by .ci/run (cargo test --release -p reproduce --test seta3d_figure -- --ignored)"]
fn seta3d_figure() {
    let law = seta3d::figure_law().unwrap();
    let calibration = seta3d::calibrated_geometry3().unwrap();
    let results =
        seta3d::run_all3(&calibration.geometry, &law, &seta::VELOCITIES, &|_, _| {}).unwrap();
    let s = seta3d::summarize3(&calibration, &seta::VELOCITIES, &results).unwrap();
    seta::check_seta_calibration(s.omega1_rad_s, s.c_s_s);
    seta::check_seta_runs(&s.runs, s.tips);
    for (r, c) in s.runs.iter().zip(&s.ledger_closure) {
        assert!(*c < 1e-2, "v = {}: ledger closure {c:e}", r.v_m_s);
    }
    seta::check_committed_pmax("seta3d", &s.runs);
    let mut table = seta::pmax_snapshot_rows(&s.runs);
    writeln!(
        table,
        "omega1_rad_s={:e} c_s_s={:e} stalk_diameter_m={:e} tips={}",
        sig(s.omega1_rad_s, 4),
        sig(s.c_s_s, 4),
        sig(s.stalk_diameter_m, 4),
        s.tips,
    )
    .unwrap();
    insta::assert_snapshot!("seta3d_pmax", table);

    let i01 = seta::VELOCITIES.iter().position(|&v| v == 0.1).unwrap();
    let r01 = &results[i01];
    insta::assert_snapshot!(
        "seta3d_detachments_v0.1",
        seta::detachments_snapshot(&r01.curve)
    );

    assert_eq!(r01.snapshots.len(), seta::FIG4_DISPLACEMENTS.len());
    let mut shapes = String::from("u_um,branch,x_um,y_um,z_um,attached\n");
    for snap in &r01.snapshots {
        let attached = snap.attached.iter().filter(|&&a| a).count();
        for (b, pts) in snap.segments.iter().enumerate() {
            let p = pts.last().unwrap();
            writeln!(
                shapes,
                "{},{b},{:e},{:e},{:e},{attached}",
                (snap.u * 1e6).round(),
                sig(p[0] * 1e6, 3),
                sig(p[1] * 1e6, 3),
                sig(p[2] * 1e6, 3)
            )
            .unwrap();
        }
    }
    insta::assert_snapshot!("seta3d_shapes", shapes);
}
