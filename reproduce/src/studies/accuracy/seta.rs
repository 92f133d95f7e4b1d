//! The seta study: mesh and time step of the planar seta pull-off, against a `together` ladder
//! as for the spatula.

use super::cases::scaled;
use super::family::{add_member, Config, Families, Family, StudyCase};
use super::reference::{ladder_top, richardson, Reference};
use super::report::pct;
use super::timing::{timed, Timed};
use crate::output::{write_atomic, write_svg_atomic};
use crate::plot::{panels, Chart, Series, Style};
use cgcm::adhesion::SpatulaLaw;
use cgcm::geometry::seta::SetaGeometry;
use cgcm::seta_pulloff::{run_seta_pulloff, SetaPullOffResult, SetaPullOffSettings};
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::Path;

// The seta: mesh and time step.

/// Velocities of the seta study [m/s].
pub const SETA_VELOCITIES: [f64; 2] = [0.1, 1.0];

/// The spatula law on the seta's tips: the seta figures' own fit (`crate::seta::fit_law`, its
/// settings `crate::seta::law_settings`) of the committed Fig. 3 spatula curves in `fig3_dir`
/// (`pmax.csv`, `curves.csv`), so the study measures the law the figures use.
pub fn seta_law(fig3_dir: &Path) -> anyhow::Result<SpatulaLaw> {
    Ok(crate::seta::fit_law(&crate::seta::read_spatula_curves(fig3_dir)?)?.0)
}

/// One configuration of the seta study (the calibrated seta with a scaled mesh).
pub type SetaCase = StudyCase<SetaGeometry, SetaPullOffSettings>;

impl Config for SetaCase {
    fn config(&self) -> String {
        format!(
            "stalk{} branch{} o{} step{}nm",
            self.geometry.stalk_elements,
            self.geometry.branch_elements,
            self.geometry.order,
            self.settings.max_displacement_step * 1e9
        )
    }
}

/// The seta cases at `v`: mesh x 1/2 ... 4, step x 4 ... 1/4, and both together (x 2, / 2 per
/// level) from the figures' fidelity (`SetaPullOffSettings::default()`, the calibrated reference
/// geometry's mesh).
pub fn seta_cases(base: &SetaGeometry, v: f64, quick: bool) -> Vec<SetaCase> {
    let s0 = SetaPullOffSettings {
        velocity: v,
        ..SetaPullOffSettings::default()
    };
    let meshed = |f: f64| SetaGeometry {
        stalk_elements: scaled(base.stalk_elements, f),
        branch_elements: scaled(base.branch_elements, f),
        ..base.clone()
    };
    let stepped = |f: f64| SetaPullOffSettings {
        max_displacement_step: s0.max_displacement_step * f,
        ..s0.clone()
    };
    let mut out: Vec<SetaCase> = Vec::new();
    let mut add = |family: Family, p: f64, g: SetaGeometry, s: SetaPullOffSettings| {
        add_member(&mut out, v, (family, p), g, s)
    };
    add(Family::Default, 1.0, base.clone(), s0.clone());
    let mesh_levels: &[f64] = if quick {
        &[0.5, 1.0, 2.0]
    } else {
        &[0.5, 1.0, 2.0, 4.0]
    };
    for &f in mesh_levels {
        add(Family::Mesh, f, meshed(f), s0.clone());
    }
    let step_levels: &[f64] = if quick {
        &[2.0, 1.0, 0.5]
    } else {
        &[4.0, 2.0, 1.0, 0.5, 0.25]
    };
    for &f in step_levels {
        add(
            Family::Step,
            s0.max_displacement_step * f * 1e9,
            base.clone(),
            stepped(f),
        );
    }
    let levels = if quick { 0..=2 } else { 0..=3 };
    for k in levels {
        let f = 2f64.powi(k - 1);
        add(Family::Together, k as f64, meshed(f), stepped(1.0 / f));
    }
    out
}

/// The seta's adhesive peak `(P_max, u_at_P_max)`: the largest reaction before the last tip
/// detached (the whole run if some tip never did), as
/// [`adhesive_peak`](super::cases::adhesive_peak) for the spatula.
pub fn seta_adhesive_peak(result: &SetaPullOffResult) -> (f64, f64) {
    let u_jump = result.analysis.u_jump;
    let (mut p, mut u) = (f64::NEG_INFINITY, f64::NAN);
    for s in &result.curve.samples {
        if u_jump.is_finite() && s.u >= u_jump {
            break;
        }
        if s.p > p {
            (p, u) = (s.p, s.u);
        }
    }
    (p, u)
}

/// What the seta study shows (kept with the code that measured it).
const SETA_NOTE: &str = "
- **Data**: run with the law the seta figures use (`seta::fit_law`: the piecewise fit of the
  committed Fig. 3 of the identified, rounded-end spatula, 8 rise / 2 decay intervals and the 1 nm
  release window).
- **Tip releases are located in time** (the step that passes a tip's jump-off is bisected to
  0.01 nm of pull, `SetaPullOffSettings::event_displacement_tol`), so the release sequence no
  longer moves with the step sequence. Without it the step ladder 80, 40, 20, 10, 5 nm gave
  (with the law of an earlier spatula identification) 0.53256, 0.52396, 0.52704, 0.52628, 0.52812 uN at 0.1 m/s, a 0.3-0.5 % scatter with no order.
- **The step ladder** (default mesh, 80, 40, 20, 10, 5 nm) gives 0.53012, 0.53286, 0.52963,
  0.53023, 0.53050 uN at 0.1 m/s and 1.15638, 1.15216, 1.15069, 1.14982, 1.14938 uN at 1 m/s.
  The last two steps differ by 0.05 % at 0.1 m/s and 0.04 % at 1 m/s. The ladder is not monotone
  because P_max sits in the transient of a release: the reaction overshoots while the releasing
  tip's force falls past its peak towards the jump-off. Steps of 20 nm and more under-resolve that
  transient.
- **The mesh** moves P_max by less than 0.03 % at the finest step (stalk 8 / 32 elements at 5 nm:
  0.53050 / 0.53035 uN at 0.1 m/s, 1.14938 / 1.14919 uN at 1 m/s). At 20 nm, stalk 4 / 8 / 16 /
  32 give 0.53129, 0.52963, 0.53013, 0.53013 uN (0.1 m/s) and 1.15260, 1.15069, 1.15342,
  1.15342 uN (1 m/s).
- **The references**: the together ladder's last two runs differ by 0.002 % (0.1 m/s) and
  0.06 % (1 m/s), the references' estimated errors (not asymptotic: no extrapolation). The
  figures' runs (20 nm, default mesh) lie within 0.14 % and 0.13 % of them.
- **u_jump** (the last tip's release) agrees within 0.08 % over every run at 0.1 m/s (10.68 um)
  and within 0.51 % at 1 m/s (7.21 um). This planar seta lets go well before the paper's
  27-30 um; `figures/fig5` is the 3-D tree (its convergence: the next section).
";
/// One row of `seta_runs.csv`.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct SetaRow {
    /// Velocity [m/s].
    pub v_m_s: f64,
    /// Families with their parameter.
    pub families: Families,
    /// Knob summary.
    pub config: String,
    /// Median CPU time \[s\].
    pub cpu_s: f64,
    /// Median wall time \[s\].
    pub wall_s: f64,
    /// Repetitions.
    pub repeats: usize,
    /// P_max, the adhesive peak (before the last tip detached) \[N\].
    pub p_max_n: f64,
    /// Pull displacement at the adhesive peak \[m\].
    pub u_at_p_max_m: f64,
    /// The largest reaction of the whole run \[N\].
    pub p_max_run_n: f64,
    /// u_jump (last tip detached) \[m\].
    pub u_jump_m: f64,
    /// Accepted steps.
    pub steps: usize,
    /// Newton iterations.
    pub newton_iterations: usize,
    /// |P_max / P_max,ref - 1|.
    pub err_p_max: f64,
    /// |u_jump / u_jump,ref - 1|.
    pub err_u_jump: f64,
}

/// Run the seta study and reduce it to rows (errors against each velocity's `together` reference,
/// as for the spatula) and references.
pub fn seta_study(
    cases: &[SetaCase],
    law: &SpatulaLaw,
    jobs: usize,
) -> anyhow::Result<(Vec<SetaRow>, Vec<Reference>)> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()?;
    type Run = (SetaCase, Timed<SetaPullOffResult>);
    let outcomes: Vec<Option<Run>> = pool.install(|| {
        cases
            .par_iter()
            .map(|c| -> anyhow::Result<_> {
                let what = format!("seta v = {} {}", c.velocity, c.config());
                let run = || {
                    run_seta_pulloff(&c.geometry, law, &c.settings, &mut |_| {})
                        .map_err(|e| anyhow::anyhow!("{what}: FAILED ({e})"))
                };
                // Debug text, so that a NaN (a tip that never detached) equals itself.
                let fingerprint = |r: &SetaPullOffResult| format!("{:?}{:?}", r.analysis, r.stats);
                let t = match timed(&what, run, fingerprint) {
                    Ok(t) => t,
                    Err(e) => {
                        eprintln!("  {e}");
                        return Ok(None);
                    }
                };
                eprintln!(
                    "  {what}: P_max = {:.6} uN, {:.2} s",
                    seta_adhesive_peak(&t.result).0 * 1e6,
                    t.cpu_s
                );
                Ok(Some((c.clone(), t)))
            })
            .collect::<anyhow::Result<Vec<_>>>()
    })?;
    let failed: Vec<String> = cases
        .iter()
        .zip(&outcomes)
        .filter(|(_, o)| o.is_none())
        .map(|(c, _)| format!("v = {} `{}`", c.velocity, c.config()))
        .collect();
    let outcomes: Vec<_> = outcomes.into_iter().flatten().collect();
    let mut velocities: Vec<f64> = cases.iter().map(|c| c.velocity).collect();
    velocities.sort_by(f64::total_cmp);
    velocities.dedup();
    let (mut rows, mut refs) = (Vec::new(), Vec::new());
    for &v in &velocities {
        let at: Vec<_> = outcomes.iter().filter(|o| o.0.velocity == v).collect();
        let top = ladder_top(&at, |o| &o.0.families, &format!("seta v = {v}"))?;
        let q = |f: fn(&SetaPullOffResult) -> f64| {
            richardson(
                f(&top[0].1.result),
                f(&top[1].1.result),
                f(&top[2].1.result),
            )
        };
        let (pm, uj) = (q(|r| seta_adhesive_peak(r).0), q(|r| r.analysis.u_jump));
        refs.push(Reference {
            velocity: v,
            config: top[2].0.config(),
            p_max: pm,
            u_jump: uj,
            curve_error: f64::NAN,
            curve_order: f64::NAN,
        });
        for (c, t) in at {
            let r = &t.result;
            rows.push(SetaRow {
                v_m_s: v,
                families: c.families.clone(),
                config: c.config(),
                cpu_s: t.cpu_s,
                wall_s: t.wall_s,
                repeats: t.repeats,
                p_max_n: seta_adhesive_peak(r).0,
                u_at_p_max_m: seta_adhesive_peak(r).1,
                p_max_run_n: r.analysis.p_max,
                u_jump_m: r.analysis.u_jump,
                steps: r.stats.steps,
                newton_iterations: r.stats.newton_iterations,
                err_p_max: (seta_adhesive_peak(r).0 / pm.value - 1.0).abs(),
                err_u_jump: (r.analysis.u_jump / uj.value - 1.0).abs(),
            });
        }
    }
    for f in failed {
        eprintln!("  seta run failed (left out): {f}");
    }
    Ok((rows, refs))
}

/// Write `seta_runs.csv` and `seta_references.json`.
pub fn write_seta_data(dir: &Path, rows: &[SetaRow], refs: &[Reference]) -> anyhow::Result<()> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r)?;
    }
    write_atomic(&dir.join("seta_runs.csv"), &w.into_inner()?)?;
    write_atomic(
        &dir.join("seta_references.json"),
        serde_json::to_string_pretty(refs)?.as_bytes(),
    )?;
    Ok(())
}

/// Read what [`write_seta_data`] wrote, if it is there.
pub fn read_seta_data(dir: &Path) -> Option<(Vec<SetaRow>, Vec<Reference>)> {
    let mut rdr = csv::Reader::from_path(dir.join("seta_runs.csv")).ok()?;
    let rows = rdr
        .deserialize()
        .collect::<Result<Vec<SetaRow>, _>>()
        .ok()?;
    let refs =
        serde_json::from_str(&std::fs::read_to_string(dir.join("seta_references.json")).ok()?)
            .ok()?;
    Some((rows, refs))
}

/// The seta's work-precision diagram and README section.
pub fn render_seta(dir: &Path, rows: &[SetaRow], refs: &[Reference]) -> anyhow::Result<String> {
    let mut charts = Vec::new();
    for r in refs {
        for (metric, name) in [(0, "P_max"), (1, "u_jump")] {
            let mut chart = Chart {
                title: format!("seta, v = {} m/s: error of {name}", r.velocity),
                x_label: "CPU time of the run [s]".into(),
                y_label: "relative error".into(),
                log_x: true,
                log_y: true,
                ..Chart::default()
            };
            for (i, family) in [Family::Mesh, Family::Step, Family::Together]
                .into_iter()
                .enumerate()
            {
                let mut pts: Vec<(f64, f64)> = rows
                    .iter()
                    .filter(|x| x.v_m_s == r.velocity && x.families.contains(family))
                    .map(|x| (x.cpu_s, [x.err_p_max, x.err_u_jump][metric]))
                    .filter(|p| p.1 > 0.0)
                    .collect();
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                if !pts.is_empty() {
                    let colour = if family == Family::Together { 6 } else { i };
                    chart
                        .series
                        .push(Series::new(family.name(), pts, Style::line_markers(colour)));
                }
            }
            if !chart.series.is_empty() {
                charts.push(chart);
            }
        }
    }
    if !charts.is_empty() {
        write_svg_atomic(&dir.join("work_precision_seta.svg"), |p| {
            panels(p, &charts, 2, (520, 400))
        })?;
    }
    let mut t = String::from("\n## The seta: mesh and time step\n\n");
    t.push_str("`seta_runs.csv`, `seta_references.json`, `work_precision_seta.svg`: the calibrated reference seta \
                (`SetaGeometry::reference()` with the stalk diameter calibrated to omega_1 = 2.29e5 rad/s) with the \
                spatula law fitted to the committed Fig. 3 curves on its tips; families `mesh` (stalk and branch \
                elements scaled), `step` (largest pull displacement per step) and `together`, errors against the \
                together ladder as for the spatula.\n\n");
    t.push_str("| v [m/s] | finest run | P_max,ref [uN] | order | est. error | u_jump,ref [um] | est. error |\n|---|---|---|---|---|---|---|\n");
    for r in refs {
        let _ = writeln!(
            t,
            "| {} | `{}` | {:.5} | {:.2} | {} | {:.4} | {} |",
            r.velocity,
            r.config,
            r.p_max.value * 1e6,
            r.p_max.order,
            pct(r.p_max.error / r.p_max.value),
            r.u_jump.value * 1e6,
            pct(r.u_jump.error / r.u_jump.value)
        );
    }
    t.push_str(
        "\n| v [m/s] | run | CPU time [s] | P_max [uN] | at u [um] | P_max error | u_jump error |\n|---|---|---|---|---|---|---|\n",
    );
    let mut sorted: Vec<&SetaRow> = rows.iter().collect();
    sorted.sort_by(|a, b| {
        a.v_m_s
            .total_cmp(&b.v_m_s)
            .then(a.cpu_s.total_cmp(&b.cpu_s))
    });
    for r in sorted {
        let mark = if r.families.contains(Family::Default) {
            " (figures)"
        } else {
            ""
        };
        let _ = writeln!(
            t,
            "| {} | `{}`{mark} | {:.2} | {:.5} | {:.3} | {} | {} |",
            r.v_m_s,
            r.config,
            r.cpu_s,
            r.p_max_n * 1e6,
            r.u_at_p_max_m * 1e6,
            pct(r.err_p_max),
            pct(r.err_u_jump)
        );
    }
    t.push_str(SETA_NOTE);
    // the 3-D seta's study (`accuracy --seta3d`), when it has been run: its own table, after its
    // title line
    if let Ok(md) = std::fs::read_to_string(dir.join("seta3d_convergence.md")) {
        t.push_str("\n## The 3-D seta (the tree of `figures/fig5`): mesh and time step\n");
        t.push_str(md.split_once('\n').map_or("", |(_, rest)| rest));
    }
    Ok(t)
}
