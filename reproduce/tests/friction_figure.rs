//! Snapshot test of `figures/friction/` (the spatula pulled at an angle, with and without
//! adhesive friction): it recomputes part of the figure's data through the same code path as
//! `cargo run --release -p reproduce --bin friction` (the sweep's runs at 30, 90 and 120 deg,
//! frictionless and mu = 0.3; the whole study takes about a minute on 2 cores), holds them in an
//! insta snapshot (4 significant digits), checks that the committed table holds the same numbers,
//! and asserts the figure's claims.
//!
//! References: the frictionless relation P_max(theta, v) = sin(theta) P_max,normal(v sin(theta))
//! (derived in the caption; at 30 deg v sin(theta) = 0.05 m/s, a velocity of Fig. 3, whose
//! committed `figures/fig3/pmax.csv` gives the normal pull; tolerance 2e-3, measured 6e-4: the two
//! runs' step sequences differ). The friction's claims are the caption's (no published value:
//! the paper has no friction): it raises P_max at every pull angle up to 90 deg by more than 2x,
//! and the reaction at P_max points within 10 deg of the same angle at 30 and 90 deg.

use reproduce::friction::{self, Case, Row};
use reproduce::output::{figures_dir, read_numeric_csv, sig};
use std::fmt::Write;

fn subset() -> Vec<Case> {
    friction::cases()
        .into_iter()
        .filter(|c| {
            c.family == "sweep"
                && (c.friction_coefficient == 0.0 || c.friction_coefficient == friction::VARIANT_MU)
                && friction::CURVE_ANGLES_DEG.contains(&c.pull_angle_deg)
        })
        .collect()
}

#[test]
fn friction_angle_sweep() {
    let cases = subset();
    assert_eq!(cases.len(), 6);
    let runs = friction::run_all(&cases).unwrap();
    let rows: Vec<Row> = runs.iter().map(|(r, _)| *r).collect();
    let get = |mu: f64, theta: f64| {
        rows.iter()
            .find(|r| r.case.friction_coefficient == mu && r.case.pull_angle_deg == theta)
            .unwrap()
    };

    // Frictionless at 30 deg against Fig. 3's normal pull at 0.05 m/s.
    let fig3 = read_numeric_csv(&figures_dir().join("fig3/pmax.csv"));
    let normal = fig3
        .iter()
        .find(|r| r[0] == 0.05)
        .expect("fig3 has 0.05 m/s");
    let r30 = get(0.0, 30.0);
    let s30 = 30f64.to_radians().sin();
    let dp = r30.p_max_n / s30 / normal[1] - 1.0;
    let du = r30.u_jump_m * s30 / normal[3] - 1.0;
    assert!(
        dp.abs() < 2e-3 && du.abs() < 2e-3,
        "P {dp:e}, u_jump {du:e}"
    );

    // Friction's claims.
    for theta in [30.0, 90.0] {
        let (free, held) = (get(0.0, theta), get(friction::VARIANT_MU, theta));
        assert!(
            held.p_max_n > 2.0 * free.p_max_n,
            "theta {theta}: {} vs {}",
            held.p_max_n,
            free.p_max_n
        );
        assert!(held.friction_dissipated_j > 0.0 && free.friction_dissipated_j == 0.0);
    }
    let a30 = get(friction::VARIANT_MU, 30.0).force_angle_at_p_max_deg;
    let a90 = get(friction::VARIANT_MU, 90.0).force_angle_at_p_max_deg;
    assert!((a30 - a90).abs() < 10.0, "{a30} vs {a90}");

    // The committed table holds these runs (4 significant digits).
    let committed = read_numeric_csv(&figures_dir().join("friction/angle_sweep.csv"));
    let regenerated = friction::table(&rows);
    let col = |name: &str| friction::COLUMNS.iter().position(|c| *c == name).unwrap();
    let key = [
        col("family"),
        col("pull_angle_deg"),
        col("friction_coefficient"),
    ];
    for row in &regenerated {
        let stored = committed
            .iter()
            .find(|c| key.iter().all(|&k| c[k] == row[k]) && c[col("consistent_moment")] == 0.0)
            .expect("the committed table has the case");
        for name in [
            "p_max_n",
            "u_at_p_max_m",
            "u_jump_m",
            "pad_angle_at_release_deg",
        ] {
            assert_eq!(
                sig(stored[col(name)], 4),
                sig(row[col(name)], 4),
                "figures/friction/angle_sweep.csv is stale ({name}): rerun `reproduce --bin friction`"
            );
        }
    }

    let mut table = String::from(
        "pull_angle_deg,mu,p_max_n,p_normal_n,p_tangential_nn,u_at_p_max_m,u_jump_m,\
         pad_angle_at_p_max_deg,pad_angle_at_release_deg\n",
    );
    for r in &rows {
        writeln!(
            table,
            "{},{},{:e},{:e},{:.2},{:e},{:e},{},{}",
            r.case.pull_angle_deg,
            r.case.friction_coefficient,
            sig(r.p_max_n, 4),
            sig(r.p_normal_n, 4),
            // nN to two decimals (+0.0 makes -0 plain 0): the frictionless runs' ~1e-11 N is noise
            // that significant digits would keep.
            (r.p_tangential_n * 1e11).round() / 100.0 + 0.0,
            sig(r.u_at_p_max_m, 4),
            sig(r.u_jump_m, 4),
            sig(r.pad_angle_at_p_max_deg, 3),
            sig(r.pad_angle_at_release_deg, 3)
        )
        .unwrap();
    }
    insta::assert_snapshot!("friction_angle_sweep", table);
}
