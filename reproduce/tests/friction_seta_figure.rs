//! Snapshot tests of `figures/friction/seta/` (the 3-D seta under a preload-drag-pull protocol
//! with and without friction at its tips): they recompute the figure's data through the same code
//! path as `cargo run --release -p reproduce --bin friction_seta`, hold it in insta snapshots
//! (4 significant digits), check that the committed `summary.json` holds the same numbers, and
//! assert the caption's claims.
//!
//! - `seta_tip_laws` (in `cargo test --workspace`, about 20 s): the spatula with friction, dragged
//!   and pulled normally at Fig. 3's seven velocities, and the tip laws measured on it.
//! - `seta_friction_runs` (about half a minute on 2 cores in release, so ignored there and run by
//!   `.ci/run` with `--release -- --ignored`): two of the figure's seta runs, friction under the
//!   plain pull and under the short drag.
//!
//! References: the paper has no friction, so the claims are the caption's own, against the
//! frictionless runs this repository verifies (Fig. 3's spatula, `figures/fig5`'s seta) and
//! Autumn et al. (Nature 405, 2000, 681) as quoted by the paper: adhesion 40 uN, shear 200 uN per
//! seta.

use reproduce::output::{figures_dir, read_numeric_csv, sig};
use reproduce::seta_friction::{self, SetaRow};
use std::fmt::Write;

fn committed() -> serde_json::Value {
    let path = figures_dir().join("friction/seta/summary.json");
    serde_json::from_str(
        &std::fs::read_to_string(&path).expect("figures/friction/seta/summary.json"),
    )
    .unwrap()
}

fn same(stored: &serde_json::Value, value: f64, what: &str) {
    let stored = stored.as_f64().unwrap_or(f64::NAN);
    assert!(
        sig(stored, 4) == sig(value, 4) || (stored.is_nan() && value.is_nan()),
        "figures/friction/seta/summary.json is stale ({what}: {stored:e} committed, {value:e} now): \
         rerun `reproduce --bin friction_seta`"
    );
}

// Goal: the tip laws of the friction seta, measured on the spatula with friction.
// Setup: reproduce::seta_friction::tip_laws (the tape-neck spatula, shifted Amontons mu = 0.3).
// Claims (caption): with friction the spatula's normal pull-off force exceeds twice Fig. 3's
// frictionless one at every velocity (figures/fig3/pmax.csv); the shear capacity exceeds the
// normal pull-off force at 0.1 m/s; the normal law's fit stays within 5 % RMS of P_max.
#[test]
fn seta_tip_laws() {
    let laws = seta_friction::tip_laws().unwrap();
    let fig3 = read_numeric_csv(&figures_dir().join("fig3/pmax.csv"));
    for &(v, p) in &laws.normal_p_max {
        let free = fig3.iter().find(|r| r[0] == v).expect("fig3 velocity")[1];
        assert!(p > 2.0 * free, "v = {v}: {p:e} vs frictionless {free:e}");
    }
    let p01 = laws.normal_p_max.iter().find(|x| x.0 == 0.1).unwrap().1;
    assert!(laws.tangential.capacity > p01);
    assert!(laws.fit.rms_rel < 0.05, "fit RMS {:e}", laws.fit.rms_rel);

    let c = &committed()["tip_laws"];
    same(
        &c["tangential"]["capacity"],
        laws.tangential.capacity,
        "capacity",
    );
    same(
        &c["tangential"]["stiffness"],
        laws.tangential.stiffness,
        "stiffness",
    );
    same(&c["fit"]["rms_rel"], laws.fit.rms_rel, "fit RMS");
    for (k, &(_, p)) in laws.normal_p_max.iter().enumerate() {
        same(&c["normal_p_max"][k][1], p, "normal P_max");
    }

    let mut s = String::new();
    writeln!(
        s,
        "capacity_n={:e} stiffness_n_m={:e} drag_normal_at_capacity_n={:e} fit_rms_rel={:e} fit_p_max_rel={:e}",
        sig(laws.tangential.capacity, 4),
        sig(laws.tangential.stiffness, 4),
        sig(laws.drag_normal_at_capacity, 4),
        sig(laws.fit.rms_rel, 3),
        sig(laws.fit.p_max_rel, 3),
    )
    .unwrap();
    s.push_str("v_m_s,p_max_n,tail_work\n");
    for (&(v, p), &(_, w)) in laws.normal_p_max.iter().zip(&laws.tail_work) {
        writeln!(s, "{v},{:e},{:e}", sig(p, 4), sig(w, 3)).unwrap();
    }
    insta::assert_snapshot!("friction_seta_tip_laws", s);
}

// Goal: two of the figure's seta runs.
// Setup: reproduce::seta_friction::run_variant for "friction, plain pull" and "friction, drag
// 0.5 um", with the laws of `seta_tip_laws` and Fig. 5's law (not used by these two).
// Claims (caption): friction under the plain pull raises the seta's pull-off force above 5 times
// the paper model's at 0.1 m/s (figures/fig5/pmax.csv, the 3-D tree at its identified 38.23 deg;
// the friction study's tree stands at 60 deg), and it stays below Autumn's 40 uN;
// the drag's shear stays below Autumn's 200 uN; every tip lets go before the run ends.
#[test]
#[ignore = "about half a minute on 2 cores in release (minutes in the test profile): run by .ci/run (cargo test --release -p reproduce --test friction_seta_figure -- --ignored)"]
fn seta_friction_runs() {
    let laws = seta_friction::tip_laws().unwrap();
    let paper = reproduce::seta3d::figure_law().unwrap();
    let geometry = reproduce::seta_friction::friction_geometry3().unwrap();
    let names = ["friction, plain pull", "friction, drag 0.5 um"];
    let variants: Vec<_> = seta_friction::variants()
        .into_iter()
        .filter(|v| names.contains(&v.name))
        .collect();
    assert_eq!(variants.len(), 2);
    let rows: Vec<SetaRow> = {
        use rayon::prelude::*;
        variants
            .par_iter()
            .map(|v| {
                seta_friction::run_variant(v, &geometry, &laws, &paper, &mut |_| {})
                    .unwrap()
                    .0
            })
            .collect()
    };
    let seta3d = read_numeric_csv(&figures_dir().join("fig5/pmax.csv"));
    let paper_p_max = seta3d.iter().find(|r| r[0] == 0.1).expect("0.1 m/s")[1];
    let plain = rows
        .iter()
        .find(|r| r.variant.name == "friction, plain pull")
        .unwrap();
    assert!(plain.pull_normal_max_n > 5.0 * paper_p_max);
    assert!(plain.pull_normal_max_n < seta_friction::AUTUMN_ADHESION);
    for r in &rows {
        assert!(r.drag_shear_max_n < seta_friction::AUTUMN_SHEAR);
        assert!(
            r.u_last_release_m.is_finite(),
            "{}: a tip stayed",
            r.variant.name
        );
    }
    let committed = committed();
    let mut s = String::from(
        "variant,preload_force_un,drag_shear_max_un,attached_end_of_drag,pull_normal_max_n,pull_u_at_normal_max_m,u_last_release_m\n",
    );
    for r in &rows {
        let stored = committed["runs"]
            .as_array()
            .unwrap()
            .iter()
            .find(|x| x["variant"]["name"] == r.variant.name)
            .expect("the committed summary has the variant");
        for (name, value) in [
            ("preload_force_n", r.preload_force_n),
            ("drag_shear_max_n", r.drag_shear_max_n),
            ("pull_normal_max_n", r.pull_normal_max_n),
            ("u_last_release_m", r.u_last_release_m),
        ] {
            same(&stored[name], value, name);
        }
        // forces in uN to 3 decimals: a leg's absence is an exact 0, and nothing below 1 pN counts
        let un = |x: f64| (x * 1e9).round() / 1e3 + 0.0;
        writeln!(
            s,
            "{},{:.3},{:.3},{},{:e},{:e},{:e}",
            r.variant.name,
            un(r.preload_force_n),
            un(r.drag_shear_max_n),
            r.attached_end_of_drag,
            sig(r.pull_normal_max_n, 4),
            sig(r.pull_u_at_normal_max_m, 4),
            sig(r.u_last_release_m, 4),
        )
        .unwrap();
    }
    insta::assert_snapshot!("friction_seta_runs", s);
}
