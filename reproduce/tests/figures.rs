//! Snapshot tests of the paper's figures: they recompute the figure data through the same code path
//! as `cargo run -p reproduce --bin figN` and hold it in insta snapshots (rounded to significant
//! digits, so that round-off does not flap them), so `cargo insta review` shows any change in a
//! regenerated curve. They also assert each figure's headline numbers and that the committed figure
//! data in `figures/` are the regenerated ones.

use reproduce::output::{figures_dir, read_numeric_csv as read_csv, sig};
use reproduce::spatula;
use std::fmt::Write;

// Goal: Fig. 2 and Fig. 3 of the paper (spatula pull-off at the seven velocities).
// Setup: the default spatula (src/spatula/geometry.rs) and settings (reproduce::spatula::settings).
// References: paper Sec. 5 (omega_1 = 1.61e8 rad/s, c_s = 0.621 ns, jump-off at 191-195 nm for
// v = 0.1 m/s: targets of the identification, figures/identify); P(u) rising to P_max just before
// jump-off and P_max growing with v (paper Sec. 5, Fig. 3: predictions).
// Tolerances: 1 % on omega_1 and c_s (the reproduction's acceptance band); the jump-off interval is
// the paper's; the shape rule (P_max at u >= 0.85 u_jump at every velocity) is the reproduction's
// reading of "rises to P_max shortly before jump-off".
// The snapshots hold P_max to 4 significant digits and the curves to 3.
#[test]
fn fig2_fig3_spatula_pulloff() {
    let geometry = cgcm::geometry::spatula::SpatulaGeometry::default();
    let results = spatula::run_all(&geometry, &spatula::VELOCITIES).unwrap();
    let s = spatula::summarize(&results);

    assert!(
        (s.omega1_rad_s / 1.61e8 - 1.0).abs() < 0.01,
        "omega1 = {:e}",
        s.omega1_rad_s
    );
    assert!(
        (s.c_s_s / 0.621e-9 - 1.0).abs() < 0.01,
        "c_s = {:e}",
        s.c_s_s
    );
    let at01 = s.runs.iter().find(|r| r.v_m_s == 0.1).unwrap();
    assert!(
        (191e-9..=195e-9).contains(&at01.u_jump_m),
        "u_jump(0.1 m/s) = {:e}",
        at01.u_jump_m
    );
    for w in s.runs.windows(2) {
        assert!(
            w[1].p_max_n > w[0].p_max_n,
            "P_max must grow with v: {:?}",
            s.runs
        );
    }
    for r in &s.runs {
        assert!(
            r.u_jump_m.is_finite(),
            "v = {}: the pad never detached",
            r.v_m_s
        );
        assert!(
            r.u_at_p_max_m >= 0.85 * r.u_jump_m,
            "v = {}: P_max at u = {:e}, not within the last 15 % before u_jump = {:e}",
            r.v_m_s,
            r.u_at_p_max_m,
            r.u_jump_m
        );
    }

    // The committed figure data are the regenerated ones (4 significant digits).
    let committed = read_csv(&figures_dir().join("fig3/pmax.csv"));
    assert_eq!(committed.len(), s.runs.len());
    for (row, r) in committed.iter().zip(&s.runs) {
        for (a, b) in row
            .iter()
            .zip([r.v_m_s, r.p_max_n, r.u_at_p_max_m, r.u_jump_m])
        {
            assert_eq!(
                sig(*a, 4),
                sig(b, 4),
                "figures/fig3/pmax.csv is stale: rerun fig3"
            );
        }
    }

    let mut table = String::from("v_m_s,p_max_n,u_at_p_max_m,u_jump_m\n");
    // Physics only: the step, rejection and Newton counts are work, not results (they are in
    // figures/fig3/summary.json and the benchmark report), so a faster solver that moves nothing
    // physical does not rewrite this snapshot.
    for r in &s.runs {
        writeln!(
            table,
            "{},{:e},{:e},{:e}",
            r.v_m_s,
            sig(r.p_max_n, 4),
            sig(r.u_at_p_max_m, 4),
            sig(r.u_jump_m, 4),
        )
        .unwrap();
    }
    let c = &s.fit_coefficients;
    writeln!(
        table,
        "fit: c0={:e} c1={:e} c2={:e}",
        sig(c[0], 3),
        sig(c[1], 3),
        sig(c[2], 3)
    )
    .unwrap();
    writeln!(
        table,
        "omega1_rad_s={:e} c_s_s={:e}",
        sig(s.omega1_rad_s, 4),
        sig(s.c_s_s, 4)
    )
    .unwrap();
    insta::assert_snapshot!("fig3_pmax", table);

    // Fig. 3a: every curve resampled every 5 nm (3 significant digits; values below 1e-14 N, a
    // millionth of P_max, as 0: the released pad's decayed ringing is round-off there, and the
    // sparse and banded LU differ in it at 1e-18 N). After a run's jump-off the force is the
    // released spatula's ringing, whose phase at a given u follows the step sequence (a change of
    // round-off that moves one step moves it by 10 % of its amplitude): a sample there below 5 %
    // of that run's P_max is written `rel`, a larger one with its 3 digits (so a ringing that
    // grows past 5 % still shows in the snapshot).
    let at: Vec<f64> = (0..=50).map(|i| i as f64 * 5e-9).collect();
    let mut curves = String::from(
        "# after u_jump, `rel`: |P| < 0.05 P_max (the released spatula's ringing)\nu_nm",
    );
    for r in &s.runs {
        write!(curves, ",p_n(v={})", r.v_m_s).unwrap();
    }
    curves.push('\n');
    let sampled: Vec<Vec<f64>> = results.iter().map(|r| spatula::resample(r, &at)).collect();
    for (i, u) in at.iter().enumerate() {
        write!(curves, "{}", (u * 1e9).round()).unwrap();
        for (c, r) in sampled.iter().zip(&s.runs) {
            if *u > r.u_jump_m && c[i].abs() < 0.05 * r.p_max_n {
                curves.push_str(",rel");
                continue;
            }
            let p = if c[i].abs() < 1e-14 {
                0.0
            } else {
                sig(c[i], 3)
            };
            write!(curves, ",{p:e}").unwrap();
        }
        curves.push('\n');
    }
    insta::assert_snapshot!("fig3_curves", curves);

    // Fig. 2: the deformed shapes at v = 0.1 m/s, every fourth node (3 significant digits, nm).
    let r01 = results
        .iter()
        .zip(&s.runs)
        .find(|(_, r)| r.v_m_s == 0.1)
        .unwrap()
        .0;
    assert_eq!(r01.snapshots.len(), spatula::FIG2_DISPLACEMENTS.len());
    let mut shapes = String::from("u_nm,segment,x_nm,y_nm\n");
    for snap in &r01.snapshots {
        for (seg, pts) in snap.segments.iter().enumerate() {
            for p in pts.iter().step_by(4) {
                writeln!(
                    shapes,
                    "{},{seg},{:e},{:e}",
                    (snap.u * 1e9).round(),
                    sig(p[0] * 1e9, 3),
                    sig(p[1] * 1e9, 3)
                )
                .unwrap();
            }
        }
    }
    insta::assert_snapshot!("fig2_shapes", shapes);
}
