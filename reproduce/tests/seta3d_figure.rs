//! Snapshot tests of the paper's Fig. 4 and Fig. 5 on the seta branching in 3-D (`figures/fig4`,
//! `figures/fig5`), through the same code path as `cargo run --release -p reproduce --bin fig5`
//! (and `fig4`).
//!
//! - `seta3d_figure` (about 1.5 min on 2 cores in release, run by `.ci/run` with
//!   `--release -- --ignored`): recomputes the calibration and all seven velocities, asserts that
//!   they equal the committed `figures/fig5/summary.json` rows, and holds the committed table,
//!   the 0.1 m/s release sequence and the Fig. 4 frames in insta snapshots rounded to significant
//!   digits. Regenerating the figure rewrites `summary.json`, so `cargo insta review` shows any
//!   change in any velocity's row. (It recomputed two of the seven, 0.1 and 1 m/s, while a 3-D
//!   pull-off cost a few minutes; the faster element made all seven cheaper than those two were.)

use reproduce::output::sig;
use reproduce::output::{figures_dir, read_numeric_csv};
use reproduce::seta::SetaRunRow;
use reproduce::{seta, seta3d};
use std::fmt::Write;

/// The committed figure's rows (`figures/fig5/summary.json`), one per velocity.
fn committed_runs() -> Vec<SetaRunRow> {
    let path = figures_dir().join("fig5/summary.json");
    let text = std::fs::read_to_string(&path).expect("figures/fig5/summary.json");
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    serde_json::from_value(json["runs"].clone()).expect("summary.json runs")
}

/// Assert that each recomputed row equals the committed row of its velocity to the snapshot's
/// digits (4 significant digits, 2 for the ramp excess).
fn assert_committed(committed: &[SetaRunRow], runs: &[SetaRunRow]) {
    for r in runs {
        let c = committed
            .iter()
            .find(|c| c.v_m_s == r.v_m_s)
            .unwrap_or_else(|| panic!("v = {}: no committed row", r.v_m_s));
        assert_eq!(
            seta::pmax_snapshot_rows(std::slice::from_ref(c)),
            seta::pmax_snapshot_rows(std::slice::from_ref(r)),
            "figures/fig5/summary.json is stale at v = {} m/s: rerun `reproduce --bin fig5`",
            r.v_m_s
        );
        assert_eq!(c.detached, r.detached, "v = {}", r.v_m_s);
    }
}

// Goal: the 3-D seta's Fig. 5 (every velocity recomputed and held) and Fig. 4 frames.
// Setup: the law fitted to the committed Fig. 3 curves (reproduce::seta3d::figure_law), the 3-D
// reference tree at the identified stalk inclination, calibrated to omega_1
// (reproduce::seta3d::calibrated_geometry3), the figure settings (reproduce::seta3d::settings3).
// The identification's target, u_jump(0.1 m/s) = 28.5 um within 0.3 um, must hold for the
// figure's run, and the figure's inclination must be the best trial of identify.csv.
// References: paper Sec. 5: omega_1 = 2.29e5 rad/s (the calibration target), c_s = 0.437 us
// (derived); P_max grows with v (Fig. 5b; asserted to the figure's resolution,
// reproduce::seta3d::PMAX_RESOLUTION, whose docs give the measurement) and stays below 40 uN
// (Sec. 5, Autumn et al. 2000);
// every tip lets go before the run ends (the paper's jump-off). The committed Fig. 4 frames
// (figures/fig4/attached.csv) are the recomputed run's at 0.1 m/s, and the committed convergence
// study (figures/accuracy/seta3d_convergence.csv) has the figure's run as its mesh x 1, 20 nm row
// and P_max within 0.5 % (the bar) of its reference.
// Tolerances: 1 % on omega_1 and c_s (the reproduction's acceptance band); 4 significant digits
// between the committed and the regenerated rows; the energy ledger closes to 1e-2 of the
// support's work at every velocity (the trapezoid of the tip forces is first order across each of
// the 16 releases, where a tip's force drops to zero within a step: tests/seta3d.rs measures 6.3e-4
// for 6 releases on the planar tree).
#[test]
#[ignore = "about 1.5-2 min on 2 cores in release: run by .ci/run (cargo test --release -p reproduce --test seta3d_figure -- --ignored)"]
fn seta3d_figure() {
    let law = seta3d::figure_law_fit().unwrap();
    let calibration = seta3d::calibrated_geometry3().unwrap();
    let velocities = seta::VELOCITIES;
    let results =
        seta3d::run_all3(&calibration.geometry, &law.law, &velocities, &|_, _| {}).unwrap();
    let s = seta3d::summarize3(&calibration, &law, &velocities, &results).unwrap();
    seta::check_seta_calibration(s.omega1_rad_s, s.c_s_s);
    for (r, c) in s.runs.iter().zip(&s.ledger_closure) {
        assert!(*c < 1e-2, "v = {}: ledger closure {c:e}", r.v_m_s);
    }
    let committed = committed_runs();
    assert_committed(&committed, &s.runs);

    // the identification's target is met by the figure's geometry, which is the identified one
    let r01_row = s.runs.iter().find(|r| r.v_m_s == 0.1).unwrap();
    assert!(
        (r01_row.u_jump_m - seta3d::U_JUMP_TARGET).abs() < seta3d::U_JUMP_TOL,
        "u_jump(0.1 m/s) = {:e}: the identified inclination misses its target",
        r01_row.u_jump_m
    );
    let trials = read_numeric_csv(&figures_dir().join("fig5/identify.csv"));
    let best = trials
        .iter()
        .min_by(|a, b| {
            let miss = |t: &Vec<f64>| (t[4] - seta3d::U_JUMP_TARGET).abs();
            miss(a).total_cmp(&miss(b))
        })
        .expect("identify.csv");
    assert_eq!(best[0], seta3d::IDENTIFIED_INCLINATION_DEG, "identify.csv");

    // the committed table of all seven velocities: the figure's claims, and the snapshot
    let vs: Vec<f64> = committed.iter().map(|r| r.v_m_s).collect();
    assert_eq!(vs, seta::VELOCITIES);
    seta::check_seta_runs(
        &committed,
        s.tips,
        seta3d::PMAX_RESOLUTION,
        seta3d::FIGURE_END,
    );
    seta::check_committed_pmax("fig5", &committed);
    let mut table = seta::pmax_snapshot_rows(&committed);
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

    let r01 = &results[velocities.iter().position(|&v| v == 0.1).unwrap()];
    // Fig. 4's committed frames are this run's: tips attached per frame
    let frames = read_numeric_csv(&figures_dir().join("fig4/attached.csv"));
    assert_eq!(
        frames.len(),
        r01.snapshots.len(),
        "figures/fig4/attached.csv"
    );
    for (row, snap) in frames.iter().zip(&r01.snapshots) {
        let on: Vec<f64> = snap
            .attached
            .iter()
            .map(|&a| if a { 1.0 } else { 0.0 })
            .collect();
        assert_eq!(
            row[0], snap.u,
            "figures/fig4/attached.csv is stale: rerun fig4"
        );
        assert_eq!(
            row[1..],
            on[..],
            "figures/fig4/attached.csv is stale: rerun fig4"
        );
    }
    // the committed convergence study holds the figure's run and bounds its P_max error
    let conv: Vec<seta3d::ConvergenceRow> =
        csv::Reader::from_path(figures_dir().join("accuracy/seta3d_convergence.csv"))
            .expect("figures/accuracy/seta3d_convergence.csv")
            .deserialize()
            .collect::<Result<_, _>>()
            .unwrap();
    let reference = seta3d::convergence_reference(&conv).expect("runs");
    let figure_run = conv
        .iter()
        .find(|r| r.mesh_factor == 1 && r.step_nm == 20.0)
        .expect("the figure's run (mesh x 1, 20 nm)");
    assert_eq!(
        sig(figure_run.p_max_n, 4),
        sig(r01.analysis.p_max, 4),
        "the convergence study's figure run is the figure's: rerun accuracy --seta3d"
    );
    for r in &conv {
        assert!(
            (r.p_max_n / reference.p_max_n - 1.0).abs() <= 5e-3,
            "mesh x {}, {} nm: P_max {:e} against {:e}",
            r.mesh_factor,
            r.step_nm,
            r.p_max_n,
            reference.p_max_n
        );
    }
    insta::assert_snapshot!(
        "seta3d_detachments_v0.1",
        seta::detachments_snapshot(&r01.curve)
    );

    assert_eq!(r01.snapshots.len(), seta::FIG4_DISPLACEMENTS.len());
    // Tip positions in um to 3 significant digits, and below 0.5 nm as 0: a coordinate that is
    // zero by symmetry (the in-plane branches' z) is round-off of 1e-16 m whose sign and digits
    // move with any change in the order of floating-point operations.
    let um = |x: f64| {
        if x.abs() < 0.5e-9 {
            0.0
        } else {
            sig(x * 1e6, 3)
        }
    };
    let mut shapes = String::from("u_um,branch,x_um,y_um,z_um,attached\n");
    for snap in &r01.snapshots {
        let attached = snap.attached.iter().filter(|&&a| a).count();
        for (b, pts) in snap.segments.iter().enumerate() {
            let p = pts.last().unwrap();
            writeln!(
                shapes,
                "{},{b},{:e},{:e},{:e},{attached}",
                (snap.u * 1e6).round(),
                um(p[0]),
                um(p[1]),
                um(p[2])
            )
            .unwrap();
        }
    }
    insta::assert_snapshot!("seta3d_shapes", shapes);
}
