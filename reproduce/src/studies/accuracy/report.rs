//! The spatula study's work-precision diagrams and README, from its data.

use super::family::Family;
use super::reference::Reference;
use super::seta::{read_seta_data, render_seta};
use super::spatula::{Row, Study};
use super::TARGETS;
use crate::output::{write_atomic, write_svg_atomic};
use crate::plot::{panels, Chart, Series, Style};
use cgcm::geometry::spatula::SpatulaGeometry;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// Rows of one family at one velocity, sorted by cost.
fn family_rows(study: &Study, v: f64, family: Family) -> Vec<&Row> {
    let mut rows: Vec<&Row> = study
        .rows
        .iter()
        .filter(|r| r.v_m_s == v && r.families.contains(family))
        .collect();
    rows.sort_by(|a, b| a.cpu_s.total_cmp(&b.cpu_s));
    rows
}

/// The plotted groups of families (one row of panels each).
const GROUPS: [(&str, &[Family]); 3] = {
    use Family::*;
    [
        (
            "mesh and order",
            &[Mesh, Pad, Shaft, Order1, Order2, Order3, Together],
        ),
        (
            "adhesion quadrature",
            &[Gauss, AdaptivePoints, GapRatio, Together],
        ),
        ("time stepping", &[NewmarkDt, Ga09Dt, Ga05Dt, Tol, Together]),
    ]
};

/// Draw the work-precision diagrams (one SVG per velocity: rows = groups of knobs, columns =
/// error of P_max, of u_jump and of the curve) from the study data.
pub fn render(dir: &Path, study: &Study) -> anyhow::Result<()> {
    let mut velocities: Vec<f64> = study.rows.iter().map(|r| r.v_m_s).collect();
    velocities.sort_by(f64::total_cmp);
    velocities.dedup();
    for &v in &velocities {
        let mut charts = Vec::new();
        for (group, families) in GROUPS {
            for (metric, name) in [(0, "P_max"), (1, "u_jump"), (2, "P(u) curve (RMS / P_max)")] {
                let mut chart = Chart {
                    title: format!("v = {v} m/s, {group}: error of {name}"),
                    x_label: "CPU time of the run [s]".into(),
                    y_label: "relative error".into(),
                    log_x: true,
                    log_y: true,
                    ..Chart::default()
                };
                for (i, family) in families.iter().enumerate() {
                    let pts: Vec<(f64, f64)> = family_rows(study, v, *family)
                        .iter()
                        .map(|r| {
                            let e = [r.err_p_max, r.err_u_jump, r.err_curve][metric];
                            (r.cpu_s, e)
                        })
                        .filter(|p| p.1 > 0.0)
                        .collect();
                    if pts.is_empty() {
                        continue;
                    }
                    let colour = if *family == Family::Together { 6 } else { i };
                    chart.series.push(Series::new(
                        family.to_string(),
                        pts,
                        Style::line_markers(colour),
                    ));
                }
                if let Some(d) = study
                    .rows
                    .iter()
                    .find(|r| r.v_m_s == v && r.families.contains(Family::Default))
                {
                    let e = [d.err_p_max, d.err_u_jump, d.err_curve][metric];
                    if e > 0.0 {
                        chart.series.push(Series::new(
                            "default (figures)",
                            vec![(d.cpu_s, e)],
                            Style {
                                width: 1,
                                ..Style::markers(7)
                            },
                        ));
                    }
                }
                charts.push(chart);
            }
        }
        let name = format!("work_precision_v{v}.svg");
        write_svg_atomic(&dir.join(&name), |p| panels(p, &charts, 3, (520, 400)))?;
    }
    let mut text = readme(study);
    if let Some((rows, refs)) = read_seta_data(dir) {
        text.push_str(&render_seta(dir, &rows, &refs)?);
    }
    // Measured by hand (`cargo bench`), not by this command: the report stays in its own file,
    // with the revisions and times it was measured at, and the README points to it.
    if dir.join(BENCHMARKS_FILE).exists() {
        text.push_str(&format!(
            "\n## Benchmarks\n\nMeasured by hand with `cargo bench` (`benches/solver.rs`, \
             `reproduce/benches/figures.rs`), not by this command: see \
             [{BENCHMARKS_FILE}]({BENCHMARKS_FILE}).\n"
        ));
    }
    write_atomic(&dir.join("README.md"), text.as_bytes())?;
    Ok(())
}

/// The benchmark report the README points to (written by hand from `cargo bench` reports).
pub const BENCHMARKS_FILE: &str = "benchmarks.md";

/// The P_max error of `r` plus the estimated error of its velocity's reference: what the study
/// can certify (a target counts as reached only if this bound is below it).
fn certified(study: &Study, r: &Row) -> f64 {
    let e = study
        .references
        .iter()
        .find(|x| x.velocity == r.v_m_s)
        .map_or(f64::NAN, |x| x.p_max.error / x.p_max.value);
    r.err_p_max + e
}

/// The cheapest row (by CPU time) of `rows` whose certified P_max error is at most `target`.
fn cheapest<'a>(
    study: &Study,
    rows: impl Iterator<Item = &'a Row>,
    target: f64,
) -> Option<&'a Row> {
    rows.filter(|r| certified(study, r) <= target)
        .min_by(|a, b| a.cpu_s.total_cmp(&b.cpu_s))
}

pub(crate) fn pct(x: f64) -> String {
    if !x.is_finite() {
        "-".into()
    } else if x >= 1e-3 {
        format!("{:.3} %", 100.0 * x)
    } else {
        format!("{:.2e} %", 100.0 * x)
    }
}

/// Configurations run at every velocity: `config -> rows` (one per velocity), without the
/// references' finest runs (their error is the reference's own estimate by construction).
fn by_config(study: &Study) -> BTreeMap<String, Vec<&Row>> {
    let mut m: BTreeMap<String, Vec<&Row>> = BTreeMap::new();
    for r in &study.rows {
        m.entry(r.config.clone()).or_default().push(r);
    }
    let nv = study.references.len();
    m.retain(|cfg, rows| rows.len() == nv && study.references.iter().all(|r| &r.config != cfg));
    m
}

/// The README of `figures/accuracy/`, from the data.
pub fn readme(study: &Study) -> String {
    let mut t = String::new();
    t.push_str("# Work-precision study of the spatula pull-off\n\n");
    t.push_str(
        "Regenerate: `cargo run --release -p reproduce --bin accuracy` (add `--quick` for a smaller \
         ladder, `--render` to redraw from the committed data). Files: `runs.csv` (one row per run: \
         velocity, the families it belongs to with their parameter, the knobs, CPU and wall time, P_max, \
         u_jump, step and Newton counts, and the three errors), `references.json`, \
         `work_precision_v*.svg` (rows: mesh and order, adhesion quadrature, time stepping; columns: \
         error of P_max, of u_jump, of the P(u) curve; x: CPU time of the run). The knobs, the \
         reference and the cost measure are described in `reproduce/src/studies/accuracy/`.\n\n",
    );
    t.push_str("## References\n\nThe finest level of the `together` ladder (mesh x2, step /2, gap ratio /2 per level), with Richardson \
         extrapolation from its last three levels where the ladder is asymptotic:\n\n");
    t.push_str("| v [m/s] | finest run | P_max,ref [nN] | order | est. error | u_jump,ref [nm] | order | est. error | curve floor |\n|---|---|---|---|---|---|---|---|---|\n");
    for r in &study.references {
        let _ = writeln!(
            t,
            "| {} | `{}` | {:.5} | {:.2} | {} | {:.3} | {:.2} | {} | {} |",
            r.velocity,
            r.config,
            r.p_max.value * 1e9,
            r.p_max.order,
            pct(r.p_max.error / r.p_max.value),
            r.u_jump.value * 1e9,
            r.u_jump.order,
            pct(r.u_jump.error / r.u_jump.value),
            pct(r.curve_error),
        );
    }
    t.push_str("\nErrors smaller than the estimated error of the reference are not resolved by this study.\n\n");

    t.push_str("## Cheapest settings per error target on P_max\n\n");
    t.push_str("Per velocity: the cheapest run (CPU time) among all runs of the study, the reference's finest run excepted, whose P_max error **plus the reference's estimated error** is at most the target (so a target below the reference's own error is never claimed). A coarse run can reach a target by a cancellation of errors (e.g. a coarse shaft against the coarse pad); the single-setting table below, which must hold at every velocity, is the safer choice.\n\n");
    t.push_str("| v [m/s] | target | settings | CPU time [s] | P_max error | u_jump error | curve error |\n|---|---|---|---|---|---|---|\n");
    for r in &study.references {
        for &target in &TARGETS {
            // The reference's finest run is left out: its error is the reference's estimate by
            // construction.
            let rows = study
                .rows
                .iter()
                .filter(|x| x.v_m_s == r.velocity && x.config != r.config);
            match cheapest(study, rows, target) {
                Some(c) => {
                    let _ = writeln!(
                        t,
                        "| {} | {} | `{}` | {:.2} | {} | {} | {} |",
                        r.velocity,
                        pct(target),
                        c.config,
                        c.cpu_s,
                        pct(c.err_p_max),
                        pct(c.err_u_jump),
                        pct(c.err_curve)
                    );
                }
                None => {
                    let ref_err = r.p_max.error / r.p_max.value;
                    let best = study
                        .rows
                        .iter()
                        .filter(|x| x.v_m_s == r.velocity && x.config != r.config)
                        .min_by(|a, b| a.err_p_max.total_cmp(&b.err_p_max));
                    let why = if ref_err >= target {
                        format!(
                            "not resolved: the reference's own estimated error is {}",
                            pct(ref_err)
                        )
                    } else {
                        format!("not reached (reference's estimated error {})", pct(ref_err))
                    };
                    let _ = writeln!(
                        t,
                        "| {} | {} | {why}; smallest measured error: `{}` | {} | {} | | |",
                        r.velocity,
                        pct(target),
                        best.map_or("-", |b| b.config.as_str()),
                        best.map_or("-".into(), |b| format!("{:.2}", b.cpu_s)),
                        best.map_or("-".into(), |b| pct(b.err_p_max)),
                    );
                }
            }
        }
    }
    let configs = by_config(study);
    t.push_str("\nOne setting for all studied velocities (what a figure that sweeps v needs): the cheapest configuration \
                whose P_max error is at most the target at every studied velocity; time = the sum over the velocities.\n\n");
    t.push_str("| target | settings | CPU time [s] | worst P_max error | worst u_jump error | worst curve error |\n|---|---|---|---|---|---|\n");
    for &target in &TARGETS {
        let best = configs
            .iter()
            .filter(|(_, rows)| rows.iter().all(|r| certified(study, r) <= target))
            .min_by(|a, b| {
                let ta: f64 = a.1.iter().map(|r| r.cpu_s).sum();
                let tb: f64 = b.1.iter().map(|r| r.cpu_s).sum();
                ta.total_cmp(&tb)
            });
        match best {
            Some((cfg, rows)) => {
                let worst = |f: fn(&Row) -> f64| rows.iter().map(|r| f(r)).fold(0.0, f64::max);
                let _ = writeln!(
                    t,
                    "| {} | `{}` | {:.2} | {} | {} | {} |",
                    pct(target),
                    cfg,
                    rows.iter().map(|r| r.cpu_s).sum::<f64>(),
                    pct(worst(|r| r.err_p_max)),
                    pct(worst(|r| r.err_u_jump)),
                    pct(worst(|r| r.err_curve))
                );
            }
            None => {
                let _ = writeln!(
                    t,
                    "| {} | not reached by any configuration | | | | |",
                    pct(target)
                );
            }
        }
    }

    t.push_str("\n## The figures' fidelity\n\n");
    t.push_str("The paper figures (fig2, fig3) use `SpatulaGeometry::default()` and `PullOffSettings::default()`; \
                measured here:\n\n");
    t.push_str("| v [m/s] | settings | CPU time [s] | P_max error | u_jump error | curve error |\n|---|---|---|---|---|---|\n");
    for r in study
        .rows
        .iter()
        .filter(|r| r.families.contains(Family::Default))
    {
        let _ = writeln!(
            t,
            "| {} | `{}` | {:.2} | {} | {} | {} |",
            r.v_m_s,
            r.config,
            r.cpu_s,
            pct(r.err_p_max),
            pct(r.err_u_jump),
            pct(r.err_curve)
        );
    }
    t.push_str("\n### Per knob at the default fidelity\n\nThe error left by each knob alone at its default value is estimated by the \
                error change when only that knob is refined once (largest over the velocities):\n\n");
    t.push_str(
        "| knob | refined to | P_max error change | u_jump error change |\n|---|---|---|---|\n",
    );
    for (family, default_param, finer) in knob_steps() {
        let mut dp: f64 = 0.0;
        let mut du: f64 = 0.0;
        let mut found = false;
        for r in &study.references {
            let v = r.velocity;
            let rows = family_rows(study, v, family);
            let get = |p: f64| {
                rows.iter().find(|x| {
                    x.families
                        .value(family)
                        .is_some_and(|q| (q - p).abs() < 1e-12 * p.abs().max(1.0))
                })
            };
            if let (Some(a), Some(b)) = (get(default_param), get(finer)) {
                found = true;
                dp = dp.max((a.p_max_n / b.p_max_n - 1.0).abs());
                du = du.max((a.u_jump_m / b.u_jump_m - 1.0).abs());
            }
        }
        if found {
            let _ = writeln!(t, "| {family} | {finer} | {} | {} |", pct(dp), pct(du));
        }
    }
    t.push_str(&recommendation(study));
    t
}

/// `(family, default parameter, one refinement)` for the per-knob table; the element counts are
/// the default geometry's and twice them (the pad and shaft families scale from it).
/// The time-step knob is the default integrator's (`ga0.9_dt`): the `newmark_dt` family does not
/// contain the default configuration, so its first refinement measures Newmark against itself.
fn knob_steps() -> [(Family, f64, f64); 6] {
    let g = SpatulaGeometry::default();
    let (pad, shaft) = (g.pad_elements as f64, g.shaft_elements as f64);
    [
        (Family::Pad, pad, 2.0 * pad),
        (Family::Shaft, shaft, 2.0 * shaft),
        (Family::Mesh, 1.0, 2.0),
        (Family::GapRatio, 1.0, 0.5),
        (Family::Ga09Dt, 0.5, 0.25),
        (Family::AdaptivePoints, 8.0, 12.0),
    ]
}

/// The fidelity recommendation for the paper figures, from the data: the defaults' worst errors
/// over the studied velocities with the reference's own error estimate added (the guaranteed
/// bound at these velocities), and the cheapest single setting that reaches 0.1 % on P_max.
pub fn recommendation(study: &Study) -> String {
    let mut t = String::from("\n## Recommendation for the figures\n\n");
    let defaults: Vec<&Row> = study
        .rows
        .iter()
        .filter(|r| r.families.contains(Family::Default))
        .collect();
    let ref_of = |v: f64| study.references.iter().find(|r| r.velocity == v);
    let bound = |f: fn(&Row) -> f64, g: fn(&Reference) -> f64| {
        defaults
            .iter()
            .map(|r| f(r) + ref_of(r.v_m_s).map_or(f64::NAN, g))
            .fold(0.0, f64::max)
    };
    let b_p = bound(|r| r.err_p_max, |x| x.p_max.error / x.p_max.value);
    let b_u = bound(|r| r.err_u_jump, |x| x.u_jump.error / x.u_jump.value);
    let b_c = bound(|r| r.err_curve, |x| x.curve_error);
    let t_def: f64 = defaults.iter().map(|r| r.cpu_s).sum();
    let _ = writeln!(
        t,
        "At the figures' fidelity (`{}`), over the studied velocities and including the reference's \
         own estimated error: **P_max within {}, u_jump within {}, P(u) within {} RMS of P_max**, for \
         {:.2} s of CPU time (sum over the studied velocities).",
        defaults.first().map_or("-", |r| r.config.as_str()),
        pct(b_p),
        pct(b_u),
        pct(b_c),
        t_def
    );
    let configs = by_config(study);
    for &target in &TARGETS[1..] {
        let best = configs
            .iter()
            .filter(|(_, rows)| rows.iter().all(|r| r.err_p_max <= target))
            .min_by(|a, b| {
                let ta: f64 = a.1.iter().map(|r| r.cpu_s).sum();
                let tb: f64 = b.1.iter().map(|r| r.cpu_s).sum();
                ta.total_cmp(&tb)
            });
        if let Some((cfg, rows)) = best {
            let tb: f64 = rows.iter().map(|r| r.cpu_s).sum();
            let _ = writeln!(
                t,
                "\nThe cheapest single setting whose measured P_max error (against the reference value, without \
                 the reference's own error estimate) is within {} at every studied velocity is `{cfg}` \
                 ({:.2} s, {:.2}x the default's time; worst u_jump error {}, worst curve error {}).",
                pct(target),
                tb,
                tb / t_def,
                pct(rows.iter().map(|r| r.err_u_jump).fold(0.0, f64::max)),
                pct(rows.iter().map(|r| r.err_curve).fold(0.0, f64::max)),
            );
        }
    }
    t.push_str(RECOMMENDATION_NOTE);
    t
}

/// The judgment on top of the numbers (kept with the code that measured them).
const RECOMMENDATION_NOTE: &str = "

**What this run shows** (the identified tape-neck spatula with its rounded pad end, identified at
the figures' mesh `p30e3n5s8 o3`, under the library's error-controlled steps; numbers from
`runs.csv`):

- **Order 3 is the figures' element.** The figures ran at `p60e5n10s16 o2` until 2026-12-25 and
  were 0.25 % (0.1 m/s) and 0.20 % (1 m/s) high: the pad's rounded end (20 nm, narrowing from the
  tip's 291 nm width to 5 nm) was under-resolved by its 5 quadratic elements. Cubic elements at
  half the element counts resolve it: the default `p30e3n5s8 o3` is within 0.033 % and 0.021 %,
  for 0.59 s of CPU for both velocities against the old default's 0.79 s (previous study). At the default's dofs (about 420) order 2
  (`p45e5n8s12`) is 0.30 % and 0.093 % off, order 1 (`p90e9n15s24`) 0.98 % and 0.29 %.
- **Three orders, one limit**: at 1659 dofs orders 1, 2 and 3 give 9.35070, 9.35083, 9.35087 nN
  (0.1 m/s) and 17.00892, 17.00828, 17.00840 nN (1 m/s), within 2e-5 and 4e-5 relative of each
  other; the reference below comes from the order-3 ladder and is an independent check on them.
- **The step does not decide how the pull ends.** With the rounded pad end every run of the
  time-step families (fixed steps of 0.125 ... 2 nm with rho_inf = 0.9 or 0.5 or Newmark, and
  the Zienkiewicz-Xie tolerances 3e-11 ... 3e-13 m) jumps off completely, at 192.8-193.0 nm
  (0.1 m/s) and 234.4-235.4 nm (1 m/s). Generalized-alpha steps up to 0.5 nm move P_max by less
  than 0.05 % from the default's, 1 and 2 nm by up to 0.21 % and 0.69 % (1 m/s; at 0.1 m/s 1 and
  2 nm give the same run, the dynamics' largest time step capping both).
- **Fixed 0.5 nm steps with rho_inf = 0.5 meet 0.1 % for 0.67x the default's time**, but the
  figures keep the error control: fixed steps do not resolve the pad's final snap at the slow
  pulls (`figures/snap`), and the identification and the 0.01 m/s curve need it.
- **The error control costs what fixed steps cost.** The tolerance family moves P_max by at most
  5e-5 relative. At the default 1e-11 m the controlled run costs what fixed 0.25 nm steps cost;
  1e-12 m costs about 1.3x at 0.1 m/s (3404 Newton iterations against 2551) for P_max within
  3.5e-5 of it.
- **The rest is converged at the default**: shafts of 4 to 16 elements (necks of 3 to 10) move
  P_max by less than 2e-6 relative, 2 (and a 1-element neck) by 0.08 %; 6- to 16-point Gauss,
  6- to 12-point adaptive rules and gap ratios 1/4 to 4 agree within 5e-5 relative, while
  4-point Gauss and 3- and 4-point adaptive rules move it by up to 0.24, 1.9 and 0.09 %.
- **Newmark's average acceleration does not converge in P_max at 1 m/s** (37.97, 18.92, 23.40,
  19.93, 25.17 nN at 2, 1, 0.5, 0.25, 0.125 nm against 17.00 nN): its undamped high modes ring in
  the reaction; generalized-alpha (the default) is the right integrator.
- **The references**: the `together` ladder (fixed steps; pad, end, neck and shaft refined
  together, order 3) gives P_max = 9.59844, 9.35321, 9.35078, 9.35058 nN at 0.1 m/s and
  17.02147, 17.00194, 17.00623, 17.00662 nN at 1 m/s; Richardson from the last three (observed
  orders 3.6 and 3.5) estimates their own errors at 2e-4 %.
";
