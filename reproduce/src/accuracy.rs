//! Work-precision study of the spatula pull-off: what a digit of accuracy costs.
//!
//! For each studied velocity, every knob of the discretisation is refined on its own from the
//! figures' fidelity (`SpatulaGeometry::default()`, `PullOffSettings::default()`), and all of them
//! together:
//!
//! | family | knob | levels |
//! |---|---|---|
//! | `mesh` | pad, neck and shaft element counts scaled together | x 1/4 ... 4 |
//! | `pad` | pad elements only | 10 ... 160 |
//! | `shaft` | shaft and neck elements only | (4, 3) ... (32, 20) |
//! | `order1`, `order3` | Lagrange order 1 or 3 with the mesh scaled | x 1 ... 4, x 1/4 ... 1 |
//! | `gauss` | plain Gauss-Legendre points per element | 4 ... 16 |
//! | `adaptive_points` | points per sub-interval of the adaptive rule (gap ratio 1) | 3 ... 12 |
//! | `gap_ratio` | gap ratio of the adaptive rule (8 points) | 4 ... 1/4 |
//! | `newmark_dt`, `ga0.9_dt`, `ga0.5_dt` | fixed pull displacement per step, per integrator | 2 ... 1/8 nm |
//! | `tol` | Zienkiewicz-Xie displacement tolerance (the default cap of 0.25 nm a step) | see [`TOLERANCES`] |
//! | `together` | mesh x 2, fixed step / 2 and gap ratio / 2 per level | levels 0-3 |
//!
//! **Fixed and controlled steps.** The figures pull with the Zienkiewicz-Xie error control
//! (`PullOffSettings::default()`: tolerance 1e-11 m, at most 0.25 nm of pull a step), so the
//! `default` case is a member of the `tol` family. The step families and the `together` ladder
//! use fixed steps (`displacement_tol = None`): under the error control the step size is an
//! outcome, not a knob, and a ladder refines a knob by a known ratio. With the rounded pad end
//! the fixed-step pull-off converges in the step (`figures/snap`), so the fixed-step ladder's
//! reference is a reference for the controlled runs too.
//!
//! **P_max is the adhesive peak**: the library's [`SpatulaPullOffCurve::analyse`](cgcm::pulloff::SpatulaPullOffCurve::analyse)
//! value, the largest reaction up to the release window before jump-off (the whole run if the pad
//! never detached), see [`adhesive_peak`]. The released spatula's ringing after jump-off can swing
//! the reaction above the adhesive peak (measured without the wall-clearance check of the dynamics,
//! at 0.1 m/s: `p80n10s16` swung to 37.2 nN at u = 190.91 nm, 0.16 nm after its
//! jump-off at 190.75 nm with the pad 91.6 nm from the wall, while its adhesive peak is 20.8 nN at
//! 125.6 nm). Whether a swing after the release tops the peak depends on the release transient and
//! hence on every knob, so it is not a discretisation error of the pull-off force and the study
//! leaves it out. For the spatula `runs.csv`'s `p_max_run_n` and `u_at_p_max_run_m` hold the same
//! analysis and so equal `p_max_n` and `u_at_p_max_m`; for the seta `p_max_run_n` is the whole-run
//! maximum of [`SetaPullOffCurve::analyse`](cgcm::seta_pulloff::SetaPullOffCurve::analyse).
//!
//! **Errors** are measured against a reference per velocity built from the `together` ladder:
//! with the last three levels `q1, q2, q3` (refinement ratio 2) of a scalar `q` (P_max, u_jump),
//! the observed order is `p = log2(|q1 - q2| / |q2 - q3|)`; if the differences have the same sign
//! and `0.5 <= p <= 8`, the reference is the Richardson extrapolation `q3 + (q3 - q2)/(2^p - 1)` and
//! its own error estimate `|q3 - q2|/(2^p - 1)`; otherwise the reference is `q3` and its error
//! estimate `|q3 - q2|` (no extrapolation where the ladder is not asymptotic). The P(u) curve error
//! is the RMS over a 0.25 nm grid from 0 to the reference's u_jump of `P(u) - P_ref(u)`, relative to
//! the reference P_max, with the finest run's curve as `P_ref` (linear interpolation between
//! recorded steps); its floor is the same RMS between the two finest levels over `2^p - 1`.
//!
//! **Cost** is the CPU time of the thread that ran the case (`/proc/thread-self/schedstat`; the wall
//! time of a single-threaded run on an idle core, but insensitive to other processes competing for
//! the cores), the median of several repetitions for runs below [`REPEAT_BELOW_S`]; the wall time is
//! recorded next to it. Every run is single-threaded; the study runs `jobs` of them at a time.

use crate::output::{write_atomic, write_svg_atomic};
use crate::plot::{panels, Chart, Series, Style};
use cgcm::adhesion::{LineLoadQuadrature, SpatulaLaw};
use cgcm::geometry::seta::SetaGeometry;
use cgcm::geometry::spatula::SpatulaGeometry;
use cgcm::pulloff::{run_pulloff, PullOffResult, PullOffSettings};
use cgcm::seta_pulloff::{run_seta_pulloff, SetaPullOffResult, SetaPullOffSettings};
use cgcm::solve::Integrator;
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

/// Velocities of the full study [m/s].
pub const VELOCITIES: [f64; 2] = [0.1, 1.0];

/// Runs cheaper than this [s] are repeated (up to [`MAX_REPEATS`] times) and the median is kept.
pub const REPEAT_BELOW_S: f64 = 2.0;

/// Largest number of timing repetitions of a cheap run.
pub const MAX_REPEATS: usize = 5;

/// Displacement tolerances of the `tol` family [m].
pub const TOLERANCES: [f64; 5] = [3e-11, 1e-11, 3e-12, 1e-12, 3e-13];

/// Error targets of the fidelity table (relative error of P_max).
pub const TARGETS: [f64; 3] = [1e-2, 1e-3, 1e-4];

/// One configuration to run.
#[derive(Debug, Clone)]
pub struct Case {
    /// Velocity [m/s].
    pub velocity: f64,
    /// The family (knob) it belongs to; a configuration can belong to several.
    pub families: Vec<(String, f64)>,
    /// Geometry (mesh).
    pub geometry: SpatulaGeometry,
    /// Settings.
    pub settings: PullOffSettings,
}

impl Case {
    /// A short description of the knobs, the same at every velocity.
    pub fn config(&self) -> String {
        let g = &self.geometry;
        let s = &self.settings;
        let quad = match s.quadrature {
            LineLoadQuadrature::Gauss { points } => format!("gauss{points}"),
            LineLoadQuadrature::Adaptive {
                points, gap_ratio, ..
            } => format!("adaptive{points}/{gap_ratio}"),
        };
        let integ = match s.dynamics.integrator {
            Integrator::Newmark { .. } => "newmark".to_string(),
            Integrator::GeneralizedAlpha { rho_inf } => format!("ga{rho_inf}"),
        };
        let tol = s
            .dynamics
            .displacement_tol
            .map_or(String::new(), |t| format!(" tol{t:e}"));
        format!(
            "p{}n{}s{} o{} {} step{}nm {}{}",
            g.pad_elements,
            g.neck_elements,
            g.shaft_elements,
            g.order,
            quad,
            s.max_displacement_step * 1e9,
            integ,
            tol
        )
    }
}

fn scaled(n: usize, f: f64) -> usize {
    ((n as f64 * f).round() as usize).max(1)
}

/// The default mesh with every element count scaled by `f` and order `order`.
pub fn mesh(f: f64, order: usize) -> SpatulaGeometry {
    let d = SpatulaGeometry::default();
    SpatulaGeometry {
        pad_elements: scaled(d.pad_elements, f),
        neck_elements: scaled(d.neck_elements, f),
        shaft_elements: scaled(d.shaft_elements, f),
        order,
        ..d
    }
}

fn adaptive(points: usize, gap_ratio: f64) -> LineLoadQuadrature {
    LineLoadQuadrature::Adaptive {
        points,
        gap_ratio,
        max_subintervals: 64,
    }
}

/// Fixed step of the `together` ladder's level 1 [m].
pub const LADDER_STEP: f64 = 0.125e-9;

/// Level `k` of the `together` ladder (level 1 is the default mesh and quadrature with fixed
/// [`LADDER_STEP`] steps).
fn together(v: f64, k: i32) -> (SpatulaGeometry, PullOffSettings) {
    let f = 2f64.powi(k - 1);
    let d = PullOffSettings::default();
    (
        mesh(f, SpatulaGeometry::default().order),
        fixed_steps(PullOffSettings {
            velocity: v,
            max_displacement_step: LADDER_STEP / f,
            quadrature: adaptive(8, 1.0 / f),
            ..d
        }),
    )
}

/// `s` with fixed steps (no error control): every step pulls `s.max_displacement_step`.
fn fixed_steps(mut s: PullOffSettings) -> PullOffSettings {
    s.dynamics.displacement_tol = None;
    s
}

/// Every case of the study at velocity `v` (duplicates merged, the default first).
pub fn cases(v: f64, quick: bool) -> Vec<Case> {
    let base = PullOffSettings {
        velocity: v,
        ..PullOffSettings::default()
    };
    let g0 = SpatulaGeometry::default();
    let pick = |full: &[f64], q: &[f64]| if quick { q.to_vec() } else { full.to_vec() };
    let mut out: Vec<Case> = Vec::new();
    let mut add =
        |family: &str, param: f64, geometry: SpatulaGeometry, settings: PullOffSettings| {
            let c = Case {
                velocity: v,
                families: vec![(family.to_string(), param)],
                geometry,
                settings,
            };
            let key = c.config();
            match out.iter_mut().find(|o| o.config() == key) {
                Some(o) => o.families.push((family.to_string(), param)),
                None => out.push(c),
            }
        };
    add("default", 1.0, g0, base.clone());
    for f in pick(&[0.25, 0.5, 1.0, 2.0, 4.0], &[0.5, 1.0, 2.0]) {
        add("mesh", f, mesh(f, g0.order), base.clone());
    }
    for n in pick(&[10.0, 20.0, 40.0, 80.0, 160.0], &[20.0, 40.0, 80.0]) {
        let g = SpatulaGeometry {
            pad_elements: n as usize,
            ..g0
        };
        add("pad", n, g, base.clone());
    }
    for f in pick(&[0.25, 0.5, 1.0, 2.0], &[0.5, 1.0, 2.0]) {
        let g = SpatulaGeometry {
            neck_elements: scaled(g0.neck_elements, f),
            shaft_elements: scaled(g0.shaft_elements, f),
            ..g0
        };
        add(
            "shaft",
            scaled(g0.shaft_elements, f) as f64,
            g,
            base.clone(),
        );
    }
    for f in pick(&[1.0, 2.0, 4.0], &[1.0, 2.0]) {
        add("order1", f, mesh(f, 1), base.clone());
    }
    for f in pick(&[0.25, 0.5, 1.0], &[0.5, 1.0]) {
        add("order3", f, mesh(f, 3), base.clone());
    }
    for p in pick(&[4.0, 6.0, 8.0, 12.0, 16.0], &[4.0, 8.0, 16.0]) {
        let s = PullOffSettings {
            quadrature: LineLoadQuadrature::Gauss { points: p as usize },
            ..base.clone()
        };
        add("gauss", p, g0, s);
    }
    // 2 points per sub-interval is left out: on the tape-neck spatula its run at 0.1 m/s does not
    // finish within 35 min (the step control grinds at the thin pad), where every other case takes
    // seconds.
    for p in pick(&[3.0, 4.0, 6.0, 8.0, 12.0], &[3.0, 8.0]) {
        let s = PullOffSettings {
            quadrature: adaptive(p as usize, 1.0),
            ..base.clone()
        };
        add("adaptive_points", p, g0, s);
    }
    for r in pick(&[4.0, 2.0, 1.0, 0.5, 0.25], &[2.0, 1.0, 0.5]) {
        let s = PullOffSettings {
            quadrature: adaptive(8, r),
            ..base.clone()
        };
        add("gap_ratio", r, g0, s);
    }
    let integrators = [
        ("newmark_dt", Integrator::default()),
        ("ga0.9_dt", Integrator::GeneralizedAlpha { rho_inf: 0.9 }),
        ("ga0.5_dt", Integrator::GeneralizedAlpha { rho_inf: 0.5 }),
    ];
    for (family, integrator) in integrators {
        for step_nm in pick(&[2.0, 1.0, 0.5, 0.25, 0.125], &[1.0, 0.5, 0.25]) {
            let mut s = fixed_steps(PullOffSettings {
                max_displacement_step: step_nm * 1e-9,
                ..base.clone()
            });
            s.dynamics.integrator = integrator;
            add(family, step_nm, g0, s);
        }
    }
    let tols: &[f64] = if quick { &TOLERANCES[..2] } else { &TOLERANCES };
    for &tol in tols {
        let mut s = base.clone();
        s.dynamics.displacement_tol = Some(tol);
        add("tol", tol, g0, s);
    }
    let levels = if quick { 0..=2 } else { 0..=3 };
    for k in levels {
        let (g, s) = together(v, k);
        add("together", k as f64, g, s);
    }
    out
}

/// `family=parameter` for `runs.csv`, small parameters (the tolerances) in exponent form.
fn family_label(family: &str, p: f64) -> String {
    if p != 0.0 && p.abs() < 1e-3 {
        format!("{family}={p:e}")
    } else {
        format!("{family}={p}")
    }
}

/// The adhesive peak of a run, `(P_max, u_at_P_max)`: the library's analysis
/// ([`cgcm::pulloff::SpatulaPullOffCurve::analyse`]: the largest reaction up to the release window before
/// jump-off, the whole run if the pad never detached), so the study measures the figures' P_max.
pub fn adhesive_peak(result: &PullOffResult) -> (f64, f64) {
    (result.analysis.p_max, result.analysis.u_at_p_max)
}

/// CPU time of the calling thread [s], if the platform tells it.
pub fn thread_cpu_seconds() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = text.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

/// One case's outcome.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The case.
    pub case: Case,
    /// The run (the same in every repetition).
    pub result: PullOffResult,
    /// Median CPU time [s].
    pub cpu_s: f64,
    /// Median wall time [s].
    pub wall_s: f64,
    /// Repetitions timed.
    pub repeats: usize,
}

fn median(mut x: Vec<f64>) -> f64 {
    x.sort_by(f64::total_cmp);
    let n = x.len();
    if n % 2 == 1 {
        x[n / 2]
    } else {
        0.5 * (x[n / 2 - 1] + x[n / 2])
    }
}

/// Run one case, repeated while cheap; fails if a repetition differs (runs must be deterministic).
pub fn run_case(case: &Case) -> anyhow::Result<Outcome> {
    let (mut cpu, mut wall) = (Vec::new(), Vec::new());
    let mut first: Option<PullOffResult> = None;
    loop {
        let c0 = thread_cpu_seconds();
        let t0 = Instant::now();
        let r = run_pulloff(&case.geometry, &case.settings, &mut |_| {}).map_err(|e| {
            anyhow::anyhow!("{} at v = {} m/s failed: {e}", case.config(), case.velocity)
        })?;
        let w = t0.elapsed().as_secs_f64();
        wall.push(w);
        cpu.push(match (c0, thread_cpu_seconds()) {
            (Some(a), Some(b)) => b - a,
            _ => w,
        });
        match &first {
            None => first = Some(r),
            // Debug text, so that a NaN (a pad that never detached) equals itself.
            Some(f) => anyhow::ensure!(
                format!("{:?}{:?}", f.analysis, f.stats)
                    == format!("{:?}{:?}", r.analysis, r.stats),
                "{} at v = {}: a repetition differs (non-deterministic run)",
                case.config(),
                case.velocity
            ),
        }
        if cpu.len() >= MAX_REPEATS || cpu.iter().sum::<f64>() >= REPEAT_BELOW_S {
            break;
        }
    }
    Ok(Outcome {
        case: case.clone(),
        result: first.expect("at least one run"),
        repeats: cpu.len(),
        cpu_s: median(cpu),
        wall_s: median(wall),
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

/// A scalar's reference from the last three levels of a ladder (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Extrapolated {
    /// The reference value.
    #[serde(deserialize_with = "nan_from_null")]
    pub value: f64,
    /// The finest level's value.
    #[serde(deserialize_with = "nan_from_null")]
    pub finest: f64,
    /// Observed order (NaN if not asymptotic).
    #[serde(deserialize_with = "nan_from_null")]
    pub order: f64,
    /// Estimated error of the reference value (absolute).
    #[serde(deserialize_with = "nan_from_null")]
    pub error: f64,
    /// Whether the Richardson extrapolation was applied.
    pub extrapolated: bool,
}

/// Richardson extrapolation from `q1, q2, q3` (refinement ratio 2), guarded as in the module docs.
pub fn richardson(q1: f64, q2: f64, q3: f64) -> Extrapolated {
    let (d1, d2) = (q1 - q2, q2 - q3);
    let p = (d1.abs() / d2.abs()).log2();
    if d1 * d2 > 0.0 && (0.5..=8.0).contains(&p) {
        let e = d2 / (2f64.powf(p) - 1.0);
        Extrapolated {
            value: q3 - e,
            finest: q3,
            order: p,
            error: e.abs(),
            extrapolated: true,
        }
    } else {
        Extrapolated {
            value: q3,
            finest: q3,
            order: f64::NAN,
            error: d2.abs(),
            extrapolated: false,
        }
    }
}

/// JSON has no NaN: serde_json writes it as `null`; read `null` back as NaN.
fn nan_from_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    use serde::Deserialize;
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// The reference of one velocity.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Reference {
    /// Velocity [m/s].
    #[serde(deserialize_with = "nan_from_null")]
    pub velocity: f64,
    /// The finest configuration.
    pub config: String,
    /// P_max [N].
    pub p_max: Extrapolated,
    /// u_jump [m].
    pub u_jump: Extrapolated,
    /// Estimated RMS error of the finest curve relative to P_max.
    #[serde(deserialize_with = "nan_from_null")]
    pub curve_error: f64,
    /// Observed order of the curve norm.
    #[serde(deserialize_with = "nan_from_null")]
    pub curve_order: f64,
}

/// Spacing of the curve-error grid [m].
pub const CURVE_GRID: f64 = 0.25e-9;

fn curve_grid(u_end: f64) -> Vec<f64> {
    let n = (u_end / CURVE_GRID).floor() as usize;
    (0..=n).map(|i| i as f64 * CURVE_GRID).collect()
}

fn rms_diff(a: &[f64], b: &[f64]) -> f64 {
    (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / a.len() as f64).sqrt()
}

/// One row of `runs.csv`.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Row {
    /// Velocity [m/s].
    pub v_m_s: f64,
    /// Families with their parameter, `family=param;...`.
    pub families: String,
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
    /// Median CPU time [s].
    pub cpu_s: f64,
    /// Median wall time [s].
    pub wall_s: f64,
    /// Repetitions.
    pub repeats: usize,
    /// P_max, the adhesive peak (before jump-off) [N].
    pub p_max_n: f64,
    /// Pull displacement at the adhesive peak [m].
    pub u_at_p_max_m: f64,
    /// P_max of the library's [`SpatulaPullOffCurve::analyse`](cgcm::pulloff::SpatulaPullOffCurve::analyse),
    /// the same value as `p_max_n` [N].
    pub p_max_run_n: f64,
    /// Pull displacement at `p_max_run_n`, the same as `u_at_p_max_m` [m].
    pub u_at_p_max_run_m: f64,
    /// u_jump [m].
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

fn family_param(o: &Outcome, family: &str) -> Option<f64> {
    o.case
        .families
        .iter()
        .find(|(f, _)| f == family)
        .map(|&(_, p)| p)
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
        let mut ladder: Vec<(f64, &Outcome)> = at
            .iter()
            .filter_map(|o| family_param(o, "together").map(|k| (k, *o)))
            .collect();
        ladder.sort_by(|a, b| a.0.total_cmp(&b.0));
        anyhow::ensure!(
            ladder.len() >= 3,
            "v = {v}: the together ladder needs 3 levels"
        );
        let n = ladder.len();
        let (o1, o2, o3) = (ladder[n - 3].1, ladder[n - 2].1, ladder[n - 1].1);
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
                families: o
                    .case
                    .families
                    .iter()
                    .map(|(f, p)| family_label(f, *p))
                    .collect::<Vec<_>>()
                    .join(";"),
                config: o.case.config(),
                pad: g.pad_elements,
                neck: g.neck_elements,
                shaft: g.shaft_elements,
                order: g.order,
                dofs: 3 * ((g.pad_elements + g.neck_elements + g.shaft_elements) * g.order + 1),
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

fn families_of(r: &Row) -> Vec<(String, f64)> {
    r.families
        .split(';')
        .filter_map(|s| {
            let (f, p) = s.split_once('=')?;
            Some((f.to_string(), p.parse().ok()?))
        })
        .collect()
}

/// Rows of one family at one velocity, sorted by cost.
fn family_rows<'a>(study: &'a Study, v: f64, family: &str) -> Vec<&'a Row> {
    let mut rows: Vec<&Row> = study
        .rows
        .iter()
        .filter(|r| r.v_m_s == v && families_of(r).iter().any(|(f, _)| f == family))
        .collect();
    rows.sort_by(|a, b| a.cpu_s.total_cmp(&b.cpu_s));
    rows
}

/// The plotted groups of families (one row of panels each).
const GROUPS: [(&str, &[&str]); 3] = [
    (
        "mesh and order",
        &["mesh", "pad", "shaft", "order1", "order3", "together"],
    ),
    (
        "adhesion quadrature",
        &["gauss", "adaptive_points", "gap_ratio", "together"],
    ),
    (
        "time stepping",
        &["newmark_dt", "ga0.9_dt", "ga0.5_dt", "tol", "together"],
    ),
];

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
                    let pts: Vec<(f64, f64)> = family_rows(study, v, family)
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
                    let colour = if *family == "together" { 6 } else { i };
                    chart.series.push(Series::new(
                        family.to_string(),
                        pts,
                        Style::line_markers(colour),
                    ));
                }
                if let Some(d) = study
                    .rows
                    .iter()
                    .find(|r| r.v_m_s == v && r.families.contains("default="))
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

fn pct(x: f64) -> String {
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
         reference and the cost measure are described in `reproduce/src/accuracy.rs`.\n\n",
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
        .filter(|r| r.families.contains("default="))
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
    for (family, default_param, finer) in KNOB_STEPS {
        let mut dp: f64 = 0.0;
        let mut du: f64 = 0.0;
        let mut found = false;
        for r in &study.references {
            let v = r.velocity;
            let rows = family_rows(study, v, family);
            let get = |p: f64| {
                rows.iter().find(|x| {
                    families_of(x)
                        .iter()
                        .any(|(f, q)| f == family && (q - p).abs() < 1e-12 * p.abs().max(1.0))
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

/// `(family, default parameter, one refinement)` for the per-knob table.
/// The time-step knob is the default integrator's (`ga0.9_dt`): the `newmark_dt` family does not
/// contain the default configuration, so its first refinement measures Newmark against itself.
const KNOB_STEPS: [(&str, f64, f64); 6] = [
    ("pad", 40.0, 80.0),
    ("shaft", 16.0, 32.0),
    ("mesh", 1.0, 2.0),
    ("gap_ratio", 1.0, 0.5),
    ("ga0.9_dt", 0.5, 0.25),
    ("adaptive_points", 8.0, 12.0),
];

/// The fidelity recommendation for the paper figures, from the data: the defaults' worst errors
/// over the studied velocities with the reference's own error estimate added (the guaranteed
/// bound at these velocities), and the cheapest single setting that reaches 0.1 % on P_max.
pub fn recommendation(study: &Study) -> String {
    let mut t = String::from("\n## Recommendation for the figures\n\n");
    let defaults: Vec<&Row> = study
        .rows
        .iter()
        .filter(|r| r.families.contains("default="))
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

**What this run shows** (the identified tape-neck spatula with its rounded pad end, under the
library's error-controlled steps; numbers from `runs.csv`):

- **The step no longer decides how the pull ends.** With the rounded pad end every run of the
  time-step families (fixed steps of 0.125 ... 2 nm with rho_inf = 0.9 or 0.5, and the
  Zienkiewicz-Xie tolerances 3e-11 ... 3e-13 m) jumps off completely, at 192.8-193.1 nm (0.1 m/s)
  and 234.4-235.0 nm (1 m/s), with P_max within 0.15 % of the reference for steps up to 1 nm (0.6 %
  at 2 nm and 1 m/s; at 0.1 m/s 1 and 2 nm give the same run, the dynamics' largest time step
  capping both).
- **The error control costs what fixed steps cost.** The tolerance family moves P_max by at most
  1.0e-4 relative. At the default 1e-11 m the controlled run takes 0.68 s at 0.1 m/s and 0.61 s at
  1 m/s, against 0.70 s and 0.62 s for fixed 0.25 nm steps; 1e-12 m costs 2.1x at 0.1 m/s (1.43 s,
  5263 Newton iterations against 2437, 364 rejected attempts) for P_max within 1e-4 of it.
- **The pad mesh sets the figures' error**: 40 -> 80 pad elements moves P_max by 0.05 % (0.1 m/s)
  and 0.24 % (1 m/s), to within 0.008 % and 0.013 % of the references. The shaft (4 ... 32
  elements) moves it by less than 0.003 %; 6- to 16-point Gauss, 6- to 12-point adaptive rules and
  gap ratios 1/4 to 4 agree within 2e-6 relative, while 4-point Gauss and 3- and 4-point adaptive
  rules move it by up to 0.017, 0.034 and 0.008 %.
- **For 0.1 % use 80 pad elements** (`p80n10s16`, 2.17 s for both velocities against the default's
  1.29 s: worst 0.013 %). The cheapest single setting under 0.1 % (fixed 1 nm steps) gets there by
  a cancellation of its step error against the mesh error at 1 m/s (17.025 against 16.999 nN at
  the default step, reference 17.041 nN); its P(u) curve error is 0.9 %.
- **Element order**: order 1 with up to 4x the elements is 24-31 % high at 0.1 m/s (the thin,
  tapering pad peels too late); order 3 with half the elements (`o3` x 1/2) is within 0.11 % and
  0.75 %.
- **Newmark's average acceleration does not converge in P_max at 1 m/s** (42.5, 18.9, 23.4, 19.9,
  24.7 nN at 2, 1, 0.5, 0.25, 0.125 nm against 17.04 nN): its undamped high modes ring in the
  reaction; generalized-alpha (the default) is the right integrator.
- **The references**: the `together` ladder (fixed steps) gives P_max = 9.85845, 9.34284,
  9.33758, 9.33787 nN at 0.1 m/s, not asymptotic beyond level 2 (reference = the finest run,
  estimated error 3.1e-3 %), and 16.96569, 16.99823, 17.03719, 17.04098 nN at 1 m/s (order 3.4,
  Richardson, estimated error 2.4e-3 %).

The earlier spatulas' studies (the thick neck; the square-ended tape neck under fixed steps) are
in this folder's git history; their lessons that still hold are above: the pad mesh sets the
error, generalized-alpha and not Newmark, the quadrature is converged at the default.
";

// ---------------------------------------------------------------------------------------------
// The seta: mesh and time step.

/// Velocities of the seta study [m/s].
pub const SETA_VELOCITIES: [f64; 2] = [0.1, 1.0];

/// The spatula law on the seta's tips: the seta figures' own fit (`crate::seta::fit_law`, its
/// settings `crate::seta::law_settings`) of the committed Fig. 3 spatula curves in `fig3_dir`
/// (`pmax.csv`, `curves.csv`), so the study measures the law the figures use.
pub fn seta_law(fig3_dir: &Path) -> anyhow::Result<SpatulaLaw> {
    Ok(crate::seta::fit_law(&crate::seta::read_spatula_curves(fig3_dir)?)?.0)
}

/// One seta run of the study.
#[derive(Debug, Clone)]
pub struct SetaCase {
    /// Velocity [m/s].
    pub velocity: f64,
    /// Families with their parameter.
    pub families: Vec<(String, f64)>,
    /// Geometry (the calibrated seta with a scaled mesh).
    pub geometry: SetaGeometry,
    /// Settings.
    pub settings: SetaPullOffSettings,
}

impl SetaCase {
    /// Knob summary.
    pub fn config(&self) -> String {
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
    let mut add = |family: &str, p: f64, geometry: SetaGeometry, settings: SetaPullOffSettings| {
        let c = SetaCase {
            velocity: v,
            families: vec![(family.to_string(), p)],
            geometry,
            settings,
        };
        match out.iter_mut().find(|o| o.config() == c.config()) {
            Some(o) => o.families.push((family.to_string(), p)),
            None => out.push(c),
        }
    };
    add("default", 1.0, base.clone(), s0.clone());
    let mesh_levels: &[f64] = if quick {
        &[0.5, 1.0, 2.0]
    } else {
        &[0.5, 1.0, 2.0, 4.0]
    };
    for &f in mesh_levels {
        add("mesh", f, meshed(f), s0.clone());
    }
    let step_levels: &[f64] = if quick {
        &[2.0, 1.0, 0.5]
    } else {
        &[4.0, 2.0, 1.0, 0.5, 0.25]
    };
    for &f in step_levels {
        add(
            "step",
            s0.max_displacement_step * f * 1e9,
            base.clone(),
            stepped(f),
        );
    }
    let levels = if quick { 0..=2 } else { 0..=3 };
    for k in levels {
        let f = 2f64.powi(k - 1);
        add("together", k as f64, meshed(f), stepped(1.0 / f));
    }
    out
}

/// The seta's adhesive peak `(P_max, u_at_P_max)`: the largest reaction before the last tip
/// detached (the whole run if some tip never did), as [`adhesive_peak`] for the spatula.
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
  0.53256, 0.52396, 0.52704, 0.52628, 0.52812 uN at 0.1 m/s, a 0.3-0.5 % scatter with no order.
- **The step ladder** (default mesh) now gives 0.52805, 0.52787, 0.52634, 0.52963, 0.52960 uN at
  0.1 m/s and 1.15179, 1.14779, 1.14919, 1.14574, 1.14485 uN at 1 m/s. The last two steps agree to
  6e-5 at 0.1 m/s, and at 1 m/s they differ by 0.08 %. The ladder is not monotone because P_max
  sits in the transient of a release: the reaction overshoots while the releasing tip's force
  falls past its peak towards the jump-off. Steps of 20 nm and more under-resolve that transient.
- **The mesh** moves P_max by up to 0.15 % at the finest step (stalk 8 / 32 elements at 5 nm:
  0.52960 / 0.52879 uN at 0.1 m/s). At 20 nm, stalk 4 / 8 / 16 / 32 give 0.52757, 0.52634,
  0.52634, 0.52716 uN (0.1 m/s) and 1.14823, 1.14919, 1.14908, 1.14908 uN (1 m/s).
- **The references**: the together ladder's last two runs agree to 0.04 % (0.1 m/s) and 0.03 %
  (1 m/s), which is their estimated error. The figures' runs (20 nm, default mesh) lie within
  0.46 % and 0.42 % of them.
- **u_jump** (the last tip's release) agrees within 0.07 % over every run at 0.1 m/s (10.66 um)
  and within 0.37 % at 1 m/s (7.20 um). This planar seta lets go well before the paper's
  27-30 um; `figures/seta3d` has the 3-D tree.
";
/// One row of `seta_runs.csv`.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct SetaRow {
    /// Velocity [m/s].
    pub v_m_s: f64,
    /// Families with their parameter.
    pub families: String,
    /// Knob summary.
    pub config: String,
    /// Median CPU time [s].
    pub cpu_s: f64,
    /// Median wall time [s].
    pub wall_s: f64,
    /// Repetitions.
    pub repeats: usize,
    /// P_max, the adhesive peak (before the last tip detached) [N].
    pub p_max_n: f64,
    /// Pull displacement at the adhesive peak [m].
    pub u_at_p_max_m: f64,
    /// The largest reaction of the whole run [N].
    pub p_max_run_n: f64,
    /// u_jump (last tip detached) [m].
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
    type Run = (SetaCase, SetaPullOffResult, f64, f64, usize);
    let outcomes: Vec<Option<Run>> = pool.install(|| {
        cases
            .par_iter()
            .map(|c| -> anyhow::Result<_> {
                let (mut cpu, mut wall, mut first) = (Vec::new(), Vec::new(), None);
                loop {
                    let c0 = thread_cpu_seconds();
                    let t0 = Instant::now();
                    let r = match run_seta_pulloff(&c.geometry, law, &c.settings, &mut |_| {}) {
                        Ok(r) => r,
                        Err(e) => {
                            eprintln!("  seta v = {} {}: FAILED ({e})", c.velocity, c.config());
                            return Ok(None);
                        }
                    };
                    let w = t0.elapsed().as_secs_f64();
                    wall.push(w);
                    cpu.push(match (c0, thread_cpu_seconds()) {
                        (Some(a), Some(b)) => b - a,
                        _ => w,
                    });
                    if first.is_none() {
                        first = Some(r);
                    }
                    if cpu.len() >= MAX_REPEATS || cpu.iter().sum::<f64>() >= REPEAT_BELOW_S {
                        break;
                    }
                }
                let r = first.expect("one run");
                eprintln!(
                    "  seta v = {} {}: P_max = {:.6} uN, {:.2} s",
                    c.velocity,
                    c.config(),
                    seta_adhesive_peak(&r).0 * 1e6,
                    median(cpu.clone())
                );
                let n = cpu.len();
                Ok(Some((c.clone(), r, median(cpu), median(wall), n)))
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
        let mut ladder: Vec<(f64, _)> = at
            .iter()
            .filter_map(|o| {
                o.0.families
                    .iter()
                    .find(|(f, _)| f == "together")
                    .map(|&(_, k)| (k, *o))
            })
            .collect();
        ladder.sort_by(|a, b| a.0.total_cmp(&b.0));
        anyhow::ensure!(ladder.len() >= 3, "seta v = {v}: the ladder needs 3 levels");
        let n = ladder.len();
        let q = |f: fn(&SetaPullOffResult) -> f64| {
            richardson(
                f(&ladder[n - 3].1 .1),
                f(&ladder[n - 2].1 .1),
                f(&ladder[n - 1].1 .1),
            )
        };
        let (pm, uj) = (q(|r| seta_adhesive_peak(r).0), q(|r| r.analysis.u_jump));
        refs.push(Reference {
            velocity: v,
            config: ladder[n - 1].1 .0.config(),
            p_max: pm,
            u_jump: uj,
            curve_error: f64::NAN,
            curve_order: f64::NAN,
        });
        for (c, r, cpu, wall, reps) in at {
            rows.push(SetaRow {
                v_m_s: v,
                families: c
                    .families
                    .iter()
                    .map(|(f, p)| family_label(f, *p))
                    .collect::<Vec<_>>()
                    .join(";"),
                config: c.config(),
                cpu_s: *cpu,
                wall_s: *wall,
                repeats: *reps,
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
            for (i, family) in ["mesh", "step", "together"].iter().enumerate() {
                let mut pts: Vec<(f64, f64)> = rows
                    .iter()
                    .filter(|x| x.v_m_s == r.velocity && x.families.contains(&format!("{family}=")))
                    .map(|x| (x.cpu_s, [x.err_p_max, x.err_u_jump][metric]))
                    .filter(|p| p.1 > 0.0)
                    .collect();
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                if !pts.is_empty() {
                    let colour = if *family == "together" { 6 } else { i };
                    chart
                        .series
                        .push(Series::new(*family, pts, Style::line_markers(colour)));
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
        let mark = if r.families.contains("default=") {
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
    Ok(t)
}
