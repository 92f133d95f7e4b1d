//! The spatula study: run the cases, reduce them to rows with errors against each velocity's
//! `together` reference, and store them (`runs.csv`, `references.json`).

use super::cases::{adhesive_peak, Case};
use super::family::{Config, Families};
use super::reference::{curve_grid, ladder_top, richardson, rms_diff, Reference};
use super::timing::{timed, Timed};
use crate::output::write_atomic;
use cgcm::pulloff::{run_pulloff, PullOffResult};
use rayon::prelude::*;
use std::path::Path;

/// One case's outcome.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The case.
    pub case: Case,
    /// The run (the same in every repetition).
    pub result: PullOffResult,
    /// Median CPU time \[s\].
    pub cpu_s: f64,
    /// Median wall time \[s\].
    pub wall_s: f64,
    /// Repetitions timed.
    pub repeats: usize,
}

/// Run one case, repeated while cheap; fails if a repetition differs (runs must be deterministic).
pub fn run_case(case: &Case) -> anyhow::Result<Outcome> {
    let what = format!("{} at v = {} m/s", case.config(), case.velocity);
    let Timed {
        result,
        cpu_s,
        wall_s,
        repeats,
    } = timed(
        &what,
        || {
            run_pulloff(&case.geometry, &case.settings, &mut |_| {})
                .map_err(|e| anyhow::anyhow!("{what} failed: {e}"))
        },
        // Debug text, so that a NaN (a pad that never detached) equals itself.
        |r: &PullOffResult| format!("{:?}{:?}", r.analysis, r.stats),
    )?;
    Ok(Outcome {
        case: case.clone(),
        result,
        cpu_s,
        wall_s,
        repeats,
    })
}

/// Run `cases` with `jobs` runs at a time, reporting each as it finishes.
pub fn run_cases(cases: &[Case], jobs: usize) -> anyhow::Result<Vec<Outcome>> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.max(1))
        .build()?;
    let done = std::sync::atomic::AtomicUsize::new(0);
    pool.install(|| {
        // One case per task, so that a slow case does not hold back the ones queued behind it.
        cases
            .par_iter()
            .with_max_len(1)
            .map(|c| {
                let o = run_case(c)?;
                let k = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                eprintln!(
                    "  [{k}/{}] v = {} {}: P_max = {:.6} nN, {:.2} s x{}",
                    cases.len(),
                    c.velocity,
                    c.config(),
                    adhesive_peak(&o.result).0 * 1e9,
                    o.cpu_s,
                    o.repeats
                );
                Ok(o)
            })
            .collect()
    })
}

/// One row of `runs.csv`.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Row {
    /// Velocity [m/s].
    pub v_m_s: f64,
    /// Families with their parameter, `family=param;...` in the file.
    pub families: Families,
    /// Knob summary.
    pub config: String,
    /// Pad elements.
    pub pad: usize,
    /// Neck elements.
    pub neck: usize,
    /// Shaft elements.
    pub shaft: usize,
    /// Order.
    pub order: usize,
    /// Degrees of freedom.
    pub dofs: usize,
    /// Median CPU time \[s\].
    pub cpu_s: f64,
    /// Median wall time \[s\].
    pub wall_s: f64,
    /// Repetitions.
    pub repeats: usize,
    /// P_max, the adhesive peak (before jump-off) \[N\].
    pub p_max_n: f64,
    /// Pull displacement at the adhesive peak \[m\].
    pub u_at_p_max_m: f64,
    /// P_max of the library's [`SpatulaPullOffCurve::analyse`](cgcm::pulloff::SpatulaPullOffCurve::analyse),
    /// the same value as `p_max_n` \[N\].
    pub p_max_run_n: f64,
    /// Pull displacement at `p_max_run_n`, the same as `u_at_p_max_m` \[m\].
    pub u_at_p_max_run_m: f64,
    /// u_jump \[m\].
    pub u_jump_m: f64,
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Newton iterations.
    pub newton_iterations: usize,
    /// |P_max / P_max,ref - 1|.
    pub err_p_max: f64,
    /// |u_jump / u_jump,ref - 1|.
    pub err_u_jump: f64,
    /// RMS of P - P_ref over [0, u_jump,ref] relative to P_max,ref.
    pub err_curve: f64,
}

/// The study's outcome: rows and references.
#[derive(Debug, Clone)]
pub struct Study {
    /// One row per run.
    pub rows: Vec<Row>,
    /// One reference per velocity.
    pub references: Vec<Reference>,
}

/// Reduce the outcomes of one or more velocities to rows with errors against each velocity's
/// `together` reference.
pub fn analyse(outcomes: &[Outcome]) -> anyhow::Result<Study> {
    let mut velocities: Vec<f64> = outcomes.iter().map(|o| o.case.velocity).collect();
    velocities.sort_by(f64::total_cmp);
    velocities.dedup();
    let (mut rows, mut references) = (Vec::new(), Vec::new());
    for &v in &velocities {
        let at: Vec<&Outcome> = outcomes.iter().filter(|o| o.case.velocity == v).collect();
        let [o1, o2, o3] = ladder_top(&at, |o| &o.case.families, &format!("v = {v}"))?;
        let pm = richardson(
            adhesive_peak(&o1.result).0,
            adhesive_peak(&o2.result).0,
            adhesive_peak(&o3.result).0,
        );
        let uj = richardson(
            o1.result.analysis.u_jump,
            o2.result.analysis.u_jump,
            o3.result.analysis.u_jump,
        );
        let grid = curve_grid(uj.value);
        let c: Vec<Vec<f64>> = [o1, o2, o3]
            .iter()
            .map(|o| crate::spatula::resample(&o.result, &grid))
            .collect();
        let (n12, n23) = (rms_diff(&c[0], &c[1]), rms_diff(&c[1], &c[2]));
        let p_c = (n12 / n23).log2();
        let curve_error = if (0.5..=8.0).contains(&p_c) {
            n23 / (2f64.powf(p_c) - 1.0)
        } else {
            n23
        } / pm.value;
        references.push(Reference {
            velocity: v,
            config: o3.case.config(),
            p_max: pm,
            u_jump: uj,
            curve_error,
            curve_order: p_c,
        });
        for o in at {
            let a = o.result.analysis;
            let (p_max, u_at_p_max) = adhesive_peak(&o.result);
            let curve = crate::spatula::resample(&o.result, &grid);
            let g = &o.case.geometry;
            rows.push(Row {
                v_m_s: v,
                families: o.case.families.clone(),
                config: o.case.config(),
                pad: g.pad_elements,
                neck: g.neck_elements,
                shaft: g.shaft_elements,
                order: g.order,
                dofs: 3 * (g.element_count() * g.order + 1),
                cpu_s: o.cpu_s,
                wall_s: o.wall_s,
                repeats: o.repeats,
                p_max_n: p_max,
                u_at_p_max_m: u_at_p_max,
                p_max_run_n: a.p_max,
                u_at_p_max_run_m: a.u_at_p_max,
                u_jump_m: a.u_jump,
                steps: o.result.stats.steps,
                rejected: o.result.stats.rejected,
                newton_iterations: o.result.stats.newton_iterations,
                err_p_max: (p_max / pm.value - 1.0).abs(),
                err_u_jump: (a.u_jump / uj.value - 1.0).abs(),
                err_curve: rms_diff(&curve, &c[2]) / pm.value,
            });
        }
    }
    Ok(Study { rows, references })
}

/// Write `runs.csv` and `references.json` into `dir`.
pub fn write_data(dir: &Path, study: &Study) -> anyhow::Result<()> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in &study.rows {
        w.serialize(r)?;
    }
    write_atomic(&dir.join("runs.csv"), &w.into_inner()?)?;
    write_atomic(
        &dir.join("references.json"),
        serde_json::to_string_pretty(&study.references)?.as_bytes(),
    )?;
    Ok(())
}

/// Read what [`write_data`] wrote.
pub fn read_data(dir: &Path) -> anyhow::Result<Study> {
    let mut rdr = csv::Reader::from_path(dir.join("runs.csv"))?;
    let rows = rdr.deserialize().collect::<Result<Vec<Row>, _>>()?;
    let references = serde_json::from_str(&std::fs::read_to_string(dir.join("references.json"))?)?;
    Ok(Study { rows, references })
}
