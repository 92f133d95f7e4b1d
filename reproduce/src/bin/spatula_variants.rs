//! The two spatula shapes side by side, and the line-load moment treated both ways: the
//! identified tape-neck spatula (the figures') against the thick-neck variant at 0.1 m/s
//! with Kendall's 90 deg peel force of their pad widths, and P_max(v) of the tape-neck spatula with
//! the paper's neglected moment against the consistent (conservative) one. Writes
//! `figures/spatula_variants/`.
use cgcm::adhesion::MomentTreatment;
use cgcm::geometry::spatula::SpatulaGeometry;
use cgcm::pulloff::{run_pulloff, PullOffResult, PullOffSettings};
use rayon::prelude::*;
use reproduce::output::{csv_text, figures_dir, write_atomic, write_svg_atomic};
use reproduce::spatula::VELOCITIES;
use reproduce::svg::{write_svg, Chart, Series};

fn main() -> anyhow::Result<()> {
    reproduce::cli::no_options("spatula_variants", "The two spatula shapes and the two line-load moment treatments side by side (writes figures/spatula_variants)");
    let t = std::time::Instant::now();
    let dir = figures_dir().join("spatula_variants");
    let tape = SpatulaGeometry::tape_neck();
    let thick = SpatulaGeometry::thick_neck();
    let settings = |v: f64, moment| PullOffSettings {
        velocity: v,
        moment,
        ..PullOffSettings::default()
    };
    // (label, geometry, moment, v)
    // The tape-neck spatula with a pad of constant width (its heel's, its tip's): what the
    // widening does.
    let narrow = SpatulaGeometry {
        pad_width_tip: tape.pad_width_heel,
        ..tape
    };
    let wide = SpatulaGeometry {
        pad_width_heel: tape.pad_width_tip,
        neck_width_top: tape.neck_width_top.max(tape.pad_width_tip),
        ..tape
    };
    let mut jobs: Vec<(&str, SpatulaGeometry, MomentTreatment, f64)> = vec![
        ("thick neck", thick, MomentTreatment::Neglected, 0.1),
        (
            "tape neck, constant heel width",
            narrow,
            MomentTreatment::Neglected,
            0.1,
        ),
        (
            "tape neck, constant tip width",
            wide,
            MomentTreatment::Neglected,
            0.1,
        ),
    ];
    for &v in &VELOCITIES {
        jobs.push(("tape neck", tape, MomentTreatment::Neglected, v));
        jobs.push((
            "tape neck, consistent moment",
            tape,
            MomentTreatment::Consistent,
            v,
        ));
    }
    eprintln!(
        "spatula_variants: {} pull-off runs in parallel ...",
        jobs.len()
    );
    let runs: Vec<PullOffResult> = jobs
        .par_iter()
        .map(|(name, g, m, v)| {
            run_pulloff(g, &settings(*v, *m), &mut |_| {})
                .map_err(|e| anyhow::anyhow!("{name} at {v} m/s: {e}"))
        })
        .collect::<anyhow::Result<_>>()?;
    let find = |name: &str, v: f64| {
        jobs.iter()
            .position(|j| j.0 == name && (j.3 - v).abs() < 1e-12)
            .map(|i| &runs[i])
            .expect("job")
    };
    // Curves at 0.1 m/s.
    let names = ["tape neck", "thick neck", "tape neck, consistent moment"];
    let mut rows = Vec::new();
    for (k, name) in names.iter().enumerate() {
        for s in &find(name, 0.1).curve.samples {
            rows.push(vec![k as f64, s.u, s.p, s.min_gap]);
        }
    }
    write_atomic(
        &dir.join("curves_v0.1.csv"),
        csv_text(&["variant", "u_m", "p_n", "min_gap_m"], &rows).as_bytes(),
    )?;
    let pm: Vec<Vec<f64>> = VELOCITIES
        .iter()
        .map(|&v| {
            let (a, b) = (
                find("tape neck", v),
                find("tape neck, consistent moment", v),
            );
            vec![
                v,
                a.analysis.p_max,
                a.analysis.u_jump,
                b.analysis.p_max,
                b.analysis.u_jump,
            ]
        })
        .collect();
    write_atomic(
        &dir.join("pmax_moment.csv"),
        csv_text(
            &[
                "v_m_s",
                "p_max_neglected_n",
                "u_jump_neglected_m",
                "p_max_consistent_n",
                "u_jump_consistent_m",
            ],
            &pm,
        )
        .as_bytes(),
    )?;
    // Kendall's 90 deg peel force of an inextensible strip of width w: F = w dgamma (paper ref. 7),
    // dgamma the work of adhesion of the paper's law.
    let dgamma = PullOffSettings::default().law.work_of_adhesion();
    let kendall = |w: f64| w * dgamma;
    let u_end = 250.0;
    let hline = |label: String, f: f64| Series::line(label, vec![(0.0, f * 1e9), (u_end, f * 1e9)]);
    let mut a = Chart {
        title: "a. P(u) at 0.1 m/s: the two spatula shapes".into(),
        x_label: "pull displacement u [nm]".into(),
        y_label: "P [nN]".into(),
        ..Chart::default()
    };
    for name in names {
        a.series.push(Series::line(
            name,
            find(name, 0.1)
                .curve
                .samples
                .iter()
                .map(|s| (s.u * 1e9, s.p * 1e9))
                .collect(),
        ));
    }
    a.series.push(hline(
        format!(
            "Kendall 90 deg, w = {:.0} nm (thick neck)",
            thick.pad_width_tip * 1e9
        ),
        kendall(thick.pad_width_tip),
    ));
    a.series.push(hline(
        format!(
            "Kendall 90 deg, w = {:.0} nm (tape heel)",
            tape.pad_width_heel * 1e9
        ),
        kendall(tape.pad_width_heel),
    ));
    a.series.push(hline(
        format!(
            "Kendall 90 deg, w = {:.0} nm (tape tip)",
            tape.pad_width_tip * 1e9
        ),
        kendall(tape.pad_width_tip),
    ));
    let b = Chart {
        title: "b. P_max(v), tape neck: moment neglected vs consistent".into(),
        x_label: "v [m/s]".into(),
        y_label: "P_max [nN]".into(),
        series: vec![
            Series::markers(
                "moment neglected (paper, figures)",
                pm.iter().map(|r| (r[0], r[1] * 1e9)).collect(),
            ),
            Series::markers(
                "consistent moment",
                pm.iter().map(|r| (r[0], r[3] * 1e9)).collect(),
            ),
        ],
        ..Chart::default()
    };
    write_svg_atomic(&dir.join("variants.svg"), |p| {
        write_svg(p, &[a, b], 560, 420)
    })?;
    // Caption.
    let an = |name: &str| find(name, 0.1).analysis;
    let (ta, tk, tc) = (
        an("tape neck"),
        an("thick neck"),
        an("tape neck, consistent moment"),
    );
    let mut c = String::from("# The two spatula shapes, and the line-load moment\n\n");
    c.push_str("Regenerate: `cargo run --release -p reproduce --bin spatula_variants`. Files: `curves_v0.1.csv` (variant 0 tape neck,\n1 thick neck, 2 tape neck with the consistent moment; every recorded step at 0.1 m/s), `pmax_moment.csv`, `variants.svg`.\n\n");
    c.push_str(&format!(
        "**Shape.** At 0.1 m/s the thick-neck spatula (`SpatulaGeometry::thick_neck()`, 200 nm wide throughout, its neck\n\
         tapering from the 88 nm shaft to the 10 nm heel) reaches P_max = {:.2} nN at u = {:.1} nm, {:.0} % of the way to its\n\
         jump-off at {:.1} nm: the force peaks when the heel starts to peel, because the thick neck holds the heel flat and\n\
         the pad must be pried off there, then falls to a peeling plateau near Kendall's 90 deg force of its width\n\
         (w dgamma = {:.2} nN). The tape-neck spatula (`SpatulaGeometry::tape_neck()`, the figures') bends in its thin neck\n\
         instead, so the pad peels from the start like a tape and P follows the 90 deg peel force of the local width, which\n\
         grows from {:.2} nN at the heel ({:.0} nm) to {:.2} nN at the tip ({:.0} nm): P rises to P_max = {:.2} nN at\n\
         u = {:.1} nm, {:.0} % of the way to its jump-off at {:.1} nm, as in the paper's Fig. 3a. P lies above the local\n\
         Kendall force: bending, the finite peel angle and the damping add to it. What makes the difference: the neck\n\
         (a thick one moves the peak to the peel onset) and the pad's widening: the same tape-neck spatula with a pad of\n\
         constant width peaks at {:.0} % of the way to its jump-off (P_max = {:.2} nN, heel width throughout) or at {:.0} %\n\
         ({:.2} nN, tip width throughout).\n\n",
        tk.p_max * 1e9, tk.u_at_p_max * 1e9, 100.0 * tk.u_at_p_max / tk.u_jump, tk.u_jump * 1e9,
        kendall(thick.pad_width_tip) * 1e9,
        kendall(tape.pad_width_heel) * 1e9, tape.pad_width_heel * 1e9,
        kendall(tape.pad_width_tip) * 1e9, tape.pad_width_tip * 1e9,
        ta.p_max * 1e9, ta.u_at_p_max * 1e9, 100.0 * ta.u_at_p_max / ta.u_jump, ta.u_jump * 1e9,
        100.0 * an("tape neck, constant heel width").u_at_p_max / an("tape neck, constant heel width").u_jump,
        an("tape neck, constant heel width").p_max * 1e9,
        100.0 * an("tape neck, constant tip width").u_at_p_max / an("tape neck, constant tip width").u_jump,
        an("tape neck, constant tip width").p_max * 1e9,
    ));
    c.push_str("**Moment.** The paper's line load acts on the translations only (Sec. 4), which is not the gradient of an energy;\nthe consistent treatment adds the moment dPi/dtheta and is conservative. The figures use the paper's (neglected).\n\n| v [m/s] | P_max neglected [nN] | P_max consistent [nN] | change | u_jump neglected [nm] | u_jump consistent [nm] |\n|---|---|---|---|---|---|\n");
    for r in &pm {
        c.push_str(&format!(
            "| {} | {:.3} | {:.3} | {:+.1} % | {:.1} | {:.1} |\n",
            r[0],
            r[1] * 1e9,
            r[3] * 1e9,
            100.0 * (r[3] / r[1] - 1.0),
            r[2] * 1e9,
            r[4] * 1e9
        ));
    }
    c.push_str(&format!(
        "\nAt 0.1 m/s: P_max {:.3} nN (neglected) vs {:.3} nN (consistent).\n\nWall time of this command: {:.0} s.\n",
        ta.p_max * 1e9, tc.p_max * 1e9, t.elapsed().as_secs_f64()
    ));
    write_atomic(&dir.join("README.md"), c.as_bytes())?;
    eprintln!(
        "spatula_variants: wrote {} in {:.1} s",
        dir.display(),
        t.elapsed().as_secs_f64()
    );
    Ok(())
}
