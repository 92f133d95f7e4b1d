//! The spatula geometry as a declared inverse problem (`cargo run --release -p reproduce --bin
//! identify`, writes `figures/identify/`).
//!
//! The paper's spatula geometry (Sauer 2009) is not available, so the tape-neck family of
//! [`cgcm::geometry::spatula`] is fitted to a few of the paper's numbers and every other number the
//! paper states is a prediction, printed beside the paper's value.
//!
//! **Declared targets** (at most four paper numbers):
//! 1. omega_1 = 1.61e8 rad/s (paper Sec. 5), under the declared modal boundary conditions: shaft
//!    end clamped, pad free, no adhesion ([`ModalSupport::PadFree`]); so c_s = 2 zeta / omega_1 =
//!    0.621 ns follows;
//! 2. u_jump(0.1 m/s) = 193 nm, the middle of the paper's 191-195 nm (Fig. 2);
//! 3. P_max(0.01 m/s) = 8 nN, the lower end of the paper's "between 8 and 17 nN" (Sec. 5);
//! 4. P_max(1 m/s) = 17 nN, the upper end of that range.
//!
//! **Identified parameters**: the tape thickness h of neck and pad heel, the pad length L, the pad
//! width scale s (heel s x 50 nm, tip 4.6 times wider) and the pad taper t (tip thickness t h).
//! Everything else is chosen (module docs of the geometry) and its influence measured by the
//! sensitivity table. omega_1 is met exactly: for every (L, s, t) the thickness h is solved from it
//! by a secant iteration (the pad-free first mode is the neck and pad flapping, omega_1 ~ h), and
//! Nelder-Mead moves (L, s, t) only.
//!
//! **Why these four.** A variant of this study with the pad's thickness held uniform and the
//! shape (below) as its fourth target instead of P_max(1 m/s) met its targets and predicted
//! P_max(1 m/s) = 12.5 nN, 26 % below the paper, with a rate ratio of 1.55 that the three other
//! targets pinned (a uniform tape). Trial runs with omega_1 held
//! (`reproduce/examples/rate_probe.rs`) showed that the pad's taper moves the ratio (1.55, 2.01,
//! 2.33 for tip/heel 1, 0.7, 0.5) while the shape, the angle and the neck barely do; so the taper
//! is identified, on the rate effect, and the shape is left as a prediction that can fail.
//!
//! **Objective**: the sum of squared residuals, each divided by its tolerance (omega_1: 0.25 %,
//! met by construction; u_jump: 0.5 nm; P_max: 0.1 nN at each velocity), minimised by argmin's
//! Nelder-Mead in (L / 100 nm, s, t), started from the library's `TAPE_NECK` with a simplex of
//! `step` (relative) in each coordinate.
//!
//! **Held-out predictions**: the shape, P_max reached at u >= 0.85 u_jump at 0.01, 0.1 and 1 m/s
//! ("increases up to maximum value Pmax and then drops sharply, due to the jump-off"), P_max at
//! 0.1 m/s, u_jump at 0.01 and 1 m/s; the full seven-velocity curve, its quadratic fit and the
//! Fig. 2 sequence are in `figures/fig3`, `figures/fig2`.
//!
//! **Spread**: the chosen parameters are moved one at a time and the four identified ones re-fitted
//! (to first order, from the sensitivity matrix: dp = -J_tp^-1 J_tc dc), which gives how far each
//! prediction moves across geometries that meet the targets equally well.

use cgcm::geometry::spatula::{IdentifiedSpatula, SpatulaGeometry, TAPE_PAD_WIDTH_HEEL};
use cgcm::pulloff::{first_frequency_with, run_pulloff, ModalSupport, PullOffSettings};
use rayon::prelude::*;
use std::sync::Mutex;

/// Paper Sec. 5: the first angular frequency of the spatula [rad/s].
pub const OMEGA1_TARGET: f64 = 1.61e8;
/// Paper Fig. 2: jump-off between 191 and 195 nm at 0.1 m/s; the target is the middle \[m\].
pub const U_JUMP_TARGET: f64 = 193e-9;
/// Paper Sec. 5: P_max between 8 and 17 nN over 0.01 ... 1 m/s; the lower end is the target at
/// 0.01 m/s \[N\].
pub const P_MAX_SLOW_TARGET: f64 = 8e-9;
/// Paper Sec. 5: the upper end of the range, the target at 1 m/s \[N\].
pub const P_MAX_FAST_TARGET: f64 = 17e-9;
/// Tolerances of the targets in the objective (module docs): omega_1 relative, u_jump \[m\],
/// P_max \[N\].
pub const TOL_OMEGA1: f64 = 0.0025;
/// See [`TOL_OMEGA1`].
pub const TOL_U_JUMP: f64 = 0.5e-9;
/// See [`TOL_OMEGA1`].
pub const TOL_P_MAX: f64 = 0.1e-9;
/// The shape rule (a prediction): P_max at u >= this fraction of u_jump.
pub const SHAPE_FRACTION: f64 = 0.85;
/// The velocities the study runs [m/s].
pub const VELOCITIES: [f64; 3] = [0.01, 0.1, 1.0];

/// What one geometry gives.
#[derive(Debug, Clone, Copy, serde::Serialize, serde::Deserialize)]
pub struct Features {
    /// omega_1 under the declared modal support [rad/s].
    pub omega1: f64,
    /// P_max at [`VELOCITIES`] \[N\].
    pub p_max: [f64; 3],
    /// u at P_max \[m\].
    pub u_at_p_max: [f64; 3],
    /// u_jump \[m\] (NaN: never detached by the end of the run; JSON writes it as null).
    #[serde(deserialize_with = "three_with_nan")]
    pub u_jump: [f64; 3],
}

/// Read three numbers in which serde_json wrote NaN as null.
fn three_with_nan<'de, D: serde::Deserializer<'de>>(d: D) -> Result<[f64; 3], D::Error> {
    let v: [Option<f64>; 3] = serde::Deserialize::deserialize(d)?;
    Ok(v.map(|x| x.unwrap_or(f64::NAN)))
}

impl Features {
    /// Residuals of the targets, each divided by its tolerance (module docs).
    pub fn residuals(&self) -> [f64; 4] {
        let uj = if self.u_jump[1].is_finite() {
            (self.u_jump[1] - U_JUMP_TARGET) / TOL_U_JUMP
        } else {
            // never detached: as far off as 300 nm
            200.0
        };
        [
            (self.omega1 / OMEGA1_TARGET - 1.0) / TOL_OMEGA1,
            uj,
            (self.p_max[0] - P_MAX_SLOW_TARGET) / TOL_P_MAX,
            (self.p_max[2] - P_MAX_FAST_TARGET) / TOL_P_MAX,
        ]
    }

    /// The objective: the sum of squared residuals.
    pub fn cost(&self) -> f64 {
        self.residuals().iter().map(|r| r * r).sum()
    }

    /// The rate ratio P_max(1 m/s) / P_max(0.01 m/s).
    pub fn rate_ratio(&self) -> f64 {
        self.p_max[2] / self.p_max[0]
    }

    /// The named scalar features, for tables: (name, value in display units).
    pub fn named(&self) -> Vec<(&'static str, f64)> {
        vec![
            ("omega_1 [1e8 rad/s]", self.omega1 / 1e8),
            ("u_jump(0.1) [nm]", self.u_jump[1] * 1e9),
            ("P_max(0.01) [nN]", self.p_max[0] * 1e9),
            ("P_max(0.1) [nN]", self.p_max[1] * 1e9),
            ("P_max(1) [nN]", self.p_max[2] * 1e9),
            ("P_max(1)/P_max(0.01)", self.rate_ratio()),
            ("u_jump(0.01) [nm]", self.u_jump[0] * 1e9),
            ("u_jump(1) [nm]", self.u_jump[2] * 1e9),
            (
                "min u(P_max)/u_jump",
                (0..3)
                    .map(|i| self.u_at_p_max[i] / self.u_jump[i])
                    .fold(f64::INFINITY, f64::min),
            ),
        ]
    }
}

/// Error-control tolerance of the study's runs \[m\]: the library's default when the committed
/// identification ran, kept so that it re-runs its settings (to round-off: the assembly's
/// summation order has changed since, which moves the adaptive steps and P_max at the 1e-6
/// level). The figures' default since (1e-11 m,
/// at most 0.25 nm a step, [`cgcm::pulloff::RESOLVED_DISPLACEMENT_TOL`]) gives P_max within
/// 1.2e-4 of these settings at 0.01, 0.1 and 1 m/s (`reproduce/examples/step_probe.rs`).
pub const STUDY_DISPLACEMENT_TOL: f64 = 1e-12;

/// Largest pull displacement per step of the study's runs \[m\] (see [`STUDY_DISPLACEMENT_TOL`]).
pub const STUDY_MAX_DISPLACEMENT_STEP: f64 = 0.125e-9;

/// The settings of the study's runs at velocity `v`: the figures' settings with the study's error
/// control ([`STUDY_DISPLACEMENT_TOL`]), ended once the pad has let go (P_max and u_jump do not
/// depend on what follows).
pub fn settings(v: f64) -> PullOffSettings {
    settings_with(v, ModalSupport::PadFree)
}

/// [`settings`] with the modal support behind c_s chosen.
pub fn settings_with(v: f64, modal_support: ModalSupport) -> PullOffSettings {
    let mut s = PullOffSettings {
        velocity: v,
        modal_support,
        stop_at_jump_off: true,
        max_displacement_step: STUDY_MAX_DISPLACEMENT_STEP,
        ..PullOffSettings::default()
    };
    s.dynamics.displacement_tol = Some(STUDY_DISPLACEMENT_TOL);
    s
}

/// Run the three velocities (in parallel) and the modal analysis of one geometry, c_s from the
/// declared (pad-free) modal support.
pub fn evaluate(g: &SpatulaGeometry) -> anyhow::Result<Features> {
    evaluate_with(g, ModalSupport::PadFree)
}

/// [`evaluate`] with c_s from the modal support `support`.
pub fn evaluate_with(g: &SpatulaGeometry, support: ModalSupport) -> anyhow::Result<Features> {
    let omega1 = first_frequency_with(g, &settings_with(0.1, support))?;
    let runs: Vec<_> = VELOCITIES
        .par_iter()
        .map(|&v| run_pulloff(g, &settings_with(v, support), &mut |_| {}))
        .collect::<Result<_, _>>()?;
    let pick = |f: &dyn Fn(&cgcm::pulloff::PullOffAnalysis) -> f64| {
        [0, 1, 2].map(|i| f(&runs[i].analysis))
    };
    Ok(Features {
        omega1,
        p_max: pick(&|a| a.p_max),
        u_at_p_max: pick(&|a| a.u_at_p_max),
        u_jump: pick(&|a| a.u_jump),
    })
}

/// Normalised coordinates of the parameters Nelder-Mead moves: (L / 100 nm, s, t). The
/// thickness is not among them: it is solved from the omega_1 target for each (L, s, t)
/// ([`thickness_for`]).
pub fn to_x(p: &IdentifiedSpatula) -> Vec<f64> {
    vec![p.pad_length / 100e-9, p.width_scale, p.pad_taper]
}

/// The parameters at normalised coordinates `x` ([`to_x`]'s inverse) with the tape thickness
/// `thickness`.
pub fn from_x(x: &[f64], thickness: f64) -> IdentifiedSpatula {
    IdentifiedSpatula {
        thickness,
        pad_length: x[0] * 100e-9,
        width_scale: x[1],
        pad_taper: x[2],
    }
}

/// The tape thickness h that gives `base` with pad length, width scale and taper of `p` the target
/// omega_1 (pad free): a secant iteration from `p.thickness` (omega_1 ~ h for the neck and pad
/// flapping mode), to a relative frequency error of 1e-7.
pub fn thickness_for(base: &SpatulaGeometry, p: IdentifiedSpatula) -> anyhow::Result<f64> {
    let s = settings(0.1);
    let omega = |h: f64| -> anyhow::Result<f64> {
        Ok(first_frequency_with(
            &base.with_tape(IdentifiedSpatula { thickness: h, ..p }),
            &s,
        )?)
    };
    let (mut h0, mut h1) = (p.thickness, 1.02 * p.thickness);
    let (mut f0, mut f1) = (
        omega(h0)? / OMEGA1_TARGET - 1.0,
        omega(h1)? / OMEGA1_TARGET - 1.0,
    );
    for _ in 0..30 {
        if f1.abs() < 1e-7 {
            return Ok(h1);
        }
        let h2 = (h1 - f1 * (h1 - h0) / (f1 - f0)).clamp(0.5 * h1, 2.0 * h1);
        (h0, f0) = (h1, f1);
        h1 = h2;
        f1 = omega(h1)? / OMEGA1_TARGET - 1.0;
    }
    anyhow::bail!("the tape thickness for omega_1 = {OMEGA1_TARGET:e} rad/s did not converge (last h = {h1:e} m)")
}

/// One evaluation of the objective, as recorded.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Evaluation {
    /// Identified parameters.
    pub params: IdentifiedSpatula,
    /// Features (None: the run failed; cost 1e12).
    pub features: Option<Features>,
    /// Objective.
    pub cost: f64,
}

/// The argmin problem: a base geometry whose tape parameters are the unknowns.
pub struct Problem {
    /// The geometry the tape parameters are put into.
    pub base: SpatulaGeometry,
    /// Every evaluation, in order.
    pub history: Mutex<Vec<Evaluation>>,
    /// The thickness the last evaluation solved for (the next secant starts there).
    pub last_thickness: Mutex<f64>,
    /// Called after each evaluation.
    pub progress: Box<dyn Fn(&Evaluation) + Sync + Send>,
}

impl Problem {
    /// The parameters at normalised coordinates `x`, the thickness solved from omega_1.
    pub fn params(&self, x: &[f64]) -> anyhow::Result<IdentifiedSpatula> {
        let mut p = from_x(x, *self.last_thickness.lock().expect("lock"));
        p.thickness = thickness_for(&self.base, p)?;
        *self.last_thickness.lock().expect("lock") = p.thickness;
        Ok(p)
    }
}

impl argmin::core::CostFunction for Problem {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, x: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        let valid = x[0] > 0.2 && x[1] > 0.05 && x[2] > 0.1 && x[2] <= 2.0;
        let guess = from_x(x, *self.last_thickness.lock().expect("lock"));
        let params = if valid { self.params(x).ok() } else { None };
        let features = params.and_then(|p| evaluate(&self.base.with_tape(p)).ok());
        let params = params.unwrap_or(guess);
        let cost = features.map_or(1e12, |f| f.cost());
        let e = Evaluation {
            params,
            features,
            cost,
        };
        (self.progress)(&e);
        self.history.lock().expect("history lock").push(e);
        Ok(cost)
    }
}

/// Result of one identification.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Identification {
    /// The best parameters.
    pub params: IdentifiedSpatula,
    /// Their features.
    pub features: Features,
    /// The objective there.
    pub cost: f64,
    /// Nelder-Mead iterations.
    pub iterations: u64,
    /// Every evaluation.
    pub history: Vec<Evaluation>,
}

/// Identify the tape parameters of `base` from the start `start` with argmin's Nelder-Mead.
pub fn identify(
    base: SpatulaGeometry,
    start: IdentifiedSpatula,
    step: f64,
    max_iters: u64,
    progress: Box<dyn Fn(&Evaluation) + Sync + Send>,
) -> anyhow::Result<Identification> {
    use argmin::core::{Executor, State};
    use argmin::solver::neldermead::NelderMead;
    let x0 = to_x(&start);
    // The initial simplex: the start and a relative `step` in each coordinate.
    let mut simplex = vec![x0.clone()];
    for i in 0..x0.len() {
        let mut x = x0.clone();
        x[i] *= 1.0 + step;
        simplex.push(x);
    }
    let problem = Problem {
        base,
        history: Mutex::new(Vec::new()),
        last_thickness: Mutex::new(start.thickness),
        progress,
    };
    let solver = NelderMead::new(simplex)
        .with_sd_tolerance(0.01)
        .map_err(|e| anyhow::anyhow!("Nelder-Mead set-up: {e}"))?;
    let res = Executor::new(problem, solver)
        .configure(|state| state.max_iters(max_iters))
        .run()
        .map_err(|e| anyhow::anyhow!("Nelder-Mead: {e}"))?;
    let iterations = res.state().get_iter();
    let history = res.problem.problem.as_ref().map_or_else(Vec::new, |p| {
        p.history.lock().expect("history lock").clone()
    });
    let best = history
        .iter()
        .filter(|e| e.features.is_some())
        .min_by(|a, b| a.cost.total_cmp(&b.cost))
        .ok_or_else(|| anyhow::anyhow!("no evaluation of the identification succeeded"))?
        .clone();
    Ok(Identification {
        params: best.params,
        features: best.features.expect("filtered"),
        cost: best.cost,
        iterations,
        history,
    })
}

/// A parameter of the sensitivity study: its name, its value in `g`, and `g` with it set.
pub struct Knob {
    /// Name.
    pub name: &'static str,
    /// Whether the identification fits it (else chosen).
    pub identified: bool,
    /// Read it.
    pub get: fn(&SpatulaGeometry) -> f64,
    /// Set it.
    pub set: fn(&mut SpatulaGeometry, f64),
}

/// A chosen knob that is one field of the geometry.
macro_rules! chosen {
    ($name:expr, $field:ident) => {
        Knob {
            name: $name,
            identified: false,
            get: |g| g.$field,
            set: |g, v| g.$field = v,
        }
    };
}

/// The knobs: the four identified ones first, then the chosen ones.
pub fn knobs() -> Vec<Knob> {
    vec![
        Knob {
            name: "tape thickness h",
            identified: true,
            get: |g| g.pad_thickness_heel,
            set: |g, v| {
                let taper = g.pad_thickness_tip / g.pad_thickness_heel;
                g.pad_thickness_heel = v;
                g.pad_thickness_tip = taper * v;
                g.neck_thickness_top = v;
            },
        },
        Knob {
            name: "pad length L",
            identified: true,
            get: |g| g.pad_length,
            set: |g, v| g.pad_length = v,
        },
        Knob {
            name: "pad width scale s",
            identified: true,
            get: |g| g.pad_width_heel / TAPE_PAD_WIDTH_HEEL,
            set: |g, v| {
                let ratio = g.pad_width_tip / g.pad_width_heel;
                g.pad_width_heel = v * TAPE_PAD_WIDTH_HEEL;
                g.pad_width_tip = ratio * g.pad_width_heel;
            },
        },
        Knob {
            name: "pad taper t (tip/heel thickness)",
            identified: true,
            get: |g| g.pad_thickness_tip / g.pad_thickness_heel,
            set: |g, v| g.pad_thickness_tip = v * g.pad_thickness_heel,
        },
        Knob {
            name: "pad width ratio tip/heel",
            identified: false,
            get: |g| g.pad_width_tip / g.pad_width_heel,
            set: |g, v| g.pad_width_tip = v * g.pad_width_heel,
        },
        chosen!("neck length", neck_length),
        chosen!("neck width at the shaft", neck_width_top),
        chosen!("shaft angle", shaft_angle),
        chosen!("shaft thickness", shaft_thickness),
        chosen!("shaft length", shaft_length),
        chosen!("pad end length", pad_end_length),
        chosen!("pad end width", pad_end_width),
    ]
}

/// Normalised sensitivities (p / F) dF / dp by central differences with a relative step `rel`,
/// one row per knob, one column per [`Features::named`] entry.
pub fn sensitivity(
    g: &SpatulaGeometry,
    at: &Features,
    rel: f64,
    progress: &(dyn Fn(&str) + Sync),
) -> anyhow::Result<Vec<Vec<f64>>> {
    let base = at.named();
    let mut rows = Vec::new();
    for k in knobs() {
        progress(k.name);
        let p0 = (k.get)(g);
        let mut f = Vec::new();
        for sgn in [1.0, -1.0] {
            let mut gg = *g;
            (k.set)(&mut gg, p0 * (1.0 + sgn * rel));
            f.push(evaluate(&gg)?.named());
        }
        rows.push(
            (0..base.len())
                .map(|j| (f[0][j].1 - f[1][j].1) / (2.0 * rel) / base[j].1)
                .collect(),
        );
    }
    Ok(rows)
}

/// A knob's value at the identified geometry.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct KnobValue {
    /// Name.
    pub name: String,
    /// Identified (else chosen).
    pub identified: bool,
    /// Value (SI, radians for the angle).
    pub value: f64,
}

/// Everything the study computes (`figures/identify/results.json`).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct StudyResults {
    /// The identified parameters.
    pub identified: IdentifiedSpatula,
    /// Their features.
    pub features: Features,
    /// The objective there.
    pub cost: f64,
    /// Nelder-Mead iterations.
    pub iterations: u64,
    /// Every evaluation.
    pub history: Vec<Evaluation>,
    /// The knobs at the identified geometry.
    pub knobs: Vec<KnobValue>,
    /// Column names of `sensitivity`.
    pub feature_names: Vec<String>,
    /// Normalised sensitivities, one row per knob (NaN where a feature is undefined, e.g. a
    /// jump-off that does not happen in one of the perturbed runs; JSON writes it as null).
    #[serde(deserialize_with = "rows_with_nan")]
    pub sensitivity: Vec<Vec<f64>>,
    /// The identified geometry with c_s from the adhered modal analysis instead.
    pub adhered: Features,
    /// Wall time of the study \[s\].
    pub wall_seconds: f64,
}

/// Read rows of numbers in which serde_json wrote NaN as null.
fn rows_with_nan<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<Vec<f64>>, D::Error> {
    let rows: Vec<Vec<Option<f64>>> = serde::Deserialize::deserialize(d)?;
    Ok(rows
        .into_iter()
        .map(|r| r.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect())
        .collect())
}

/// Column indices in [`Features::named`] of the four targets (omega_1, u_jump(0.1), P_max(0.01),
/// P_max(1)).
const TARGET_COLUMNS: [usize; 4] = [0, 1, 2, 4];
/// Number of identified parameters (the first rows of the sensitivity table).
const N_ID: usize = 4;

/// How far a chosen parameter is moved in the first-order spread (relative).
pub const SPREAD: f64 = 0.05;

/// First-order re-identification: moving chosen knob `c` by the relative amount `dc`, the four
/// identified knobs move by `dp` (relative) so that the targets stay, and every feature moves by
/// the returned relative amounts.
pub fn refit_shift(sens: &[Vec<f64>], c: usize, dc: f64) -> Option<Vec<f64>> {
    let j = nalgebra::Matrix4::from_fn(|t, k| sens[k][TARGET_COLUMNS[t]]);
    let rhs = nalgebra::Vector4::from_fn(|t, _| -sens[c][TARGET_COLUMNS[t]] * dc);
    let dp = j.lu().solve(&rhs)?;
    Some(
        (0..sens[c].len())
            .map(|f| sens[c][f] * dc + (0..N_ID).map(|k| sens[k][f] * dp[k]).sum::<f64>())
            .collect(),
    )
}

fn fmt(x: f64) -> String {
    if !x.is_finite() {
        "-".into()
    } else if x.abs() >= 100.0 {
        format!("{x:.1}")
    } else {
        format!("{x:.3}")
    }
}

/// Write `figures/identify/` from the study's results.
pub fn write_study(dir: &std::path::Path, r: &StudyResults) -> anyhow::Result<()> {
    use crate::output::{csv_text, write_atomic};
    let json = serde_json::to_string_pretty(r)?;
    // The history is kept in history.csv; results.json keeps it too for --render of the plot.
    write_atomic(&dir.join("results.json"), json.as_bytes())?;
    if !r.history.is_empty() {
        let rows: Vec<Vec<f64>> = r
            .history
            .iter()
            .enumerate()
            .map(|(i, e)| {
                let f = e.features;
                vec![
                    i as f64,
                    e.params.thickness,
                    e.params.pad_length,
                    e.params.width_scale,
                    e.params.pad_taper,
                    e.cost,
                    f.map_or(f64::NAN, |f| f.omega1),
                    f.map_or(f64::NAN, |f| f.u_jump[1]),
                    f.map_or(f64::NAN, |f| f.p_max[0]),
                    f.map_or(f64::NAN, |f| f.p_max[2]),
                ]
            })
            .collect();
        write_atomic(
            &dir.join("history.csv"),
            csv_text(
                &[
                    "evaluation",
                    "thickness_m",
                    "pad_length_m",
                    "width_scale",
                    "pad_taper",
                    "cost",
                    "omega1_rad_s",
                    "u_jump_v0.1_m",
                    "p_max_v0.01_n",
                    "p_max_v1_n",
                ],
                &rows,
            )
            .as_bytes(),
        )?;
        let pts: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r[5] < 1e11)
            .map(|r| (r[0], r[5].max(1e-6).log10()))
            .collect();
        crate::svg::write_svg(
            &dir.join("history.svg"),
            &[crate::svg::Chart {
                title: "Nelder-Mead: objective per evaluation".into(),
                x_label: "evaluation".into(),
                y_label: "log10 objective".into(),
                series: vec![crate::svg::Series::markers("objective", pts)],
                equal_aspect: false,
            }],
            640,
            420,
        )?;
    }
    // Sensitivity table.
    let mut sens_csv = String::from("knob,identified,value");
    for n in &r.feature_names {
        sens_csv.push_str(&format!(",\"{n}\""));
    }
    sens_csv.push('\n');
    for (k, row) in r.knobs.iter().zip(&r.sensitivity) {
        sens_csv.push_str(&format!(
            "{},{},{}",
            k.name,
            k.identified,
            crate::output::number(k.value)
        ));
        for &v in row {
            sens_csv.push(',');
            sens_csv.push_str(&crate::output::number(v));
        }
        sens_csv.push('\n');
    }
    write_atomic(&dir.join("sensitivity.csv"), sens_csv.as_bytes())?;
    write_atomic(&dir.join("README.md"), caption(r).as_bytes())?;
    Ok(())
}

fn caption(r: &StudyResults) -> String {
    let f = &r.features;
    let named = f.named();
    let mut s = String::from(
        "# Identification of the spatula geometry (a declared inverse problem)\n\n\
         Regenerate: `cargo run --release -p reproduce --bin identify` (`--render` redraws from \
         `results.json`). The method, the targets and the objective are in the module docs of \
         `reproduce/src/identify.rs`; the geometry family in `src/geometry/spatula.rs`.\n\n",
    );
    let p = r.identified;
    s.push_str(&format!(
        "Identified (argmin Nelder-Mead, {} iterations, {} evaluations, objective {:.3e}, {:.0} s wall): \
         tape thickness h = {:.3} nm, pad length L = {:.2} nm, pad width scale s = {:.4} \
         (heel {:.1} nm, tip {:.1} nm wide), pad taper t = {:.4} (tip {:.3} nm thick).\n\n",
        r.iterations,
        r.history.len(),
        r.cost,
        r.wall_seconds,
        p.thickness * 1e9,
        p.pad_length * 1e9,
        p.width_scale,
        r.knobs.iter().find(|k| k.name == "pad width scale s").map_or(f64::NAN, |k| k.value) * TAPE_PAD_WIDTH_HEEL * 1e9,
        r.knobs.iter().find(|k| k.name == "pad width scale s").map_or(f64::NAN, |k| k.value)
            * TAPE_PAD_WIDTH_HEEL
            * r.knobs.iter().find(|k| k.name == "pad width ratio tip/heel").map_or(f64::NAN, |k| k.value)
            * 1e9,
        p.pad_taper,
        p.pad_taper * p.thickness * 1e9,
    ));
    s.push_str(
        "Every evaluation runs with error-controlled steps (Zienkiewicz-Xie, 1e-12 m, at most 0.125 nm \
         of pull a step; the figures' default 1e-11 m and 0.25 nm gives P_max within 1.2e-4 of them), \
         which resolve the pad's final snap, on the spatula with its rounded pad end (chosen; with a square end the resolved snap \
         leaves the pad standing on its end face and attached, `figures/snap`).\n\n",
    );
    s.push_str("## Targets (fitted) and predictions (held out)\n\n| quantity | role | paper | cgcm | miss |\n|---|---|---|---|---|\n");
    let row = |s: &mut String, q: &str, role: &str, paper: f64, ours: f64| {
        s.push_str(&format!(
            "| {q} | {role} | {} | {} | {:+.1} % |\n",
            fmt(paper),
            fmt(ours),
            (ours / paper - 1.0) * 100.0
        ));
    };
    row(
        &mut s,
        "omega_1 [1e8 rad/s] (pad free)",
        "target",
        1.61,
        f.omega1 / 1e8,
    );
    row(
        &mut s,
        "u_jump(0.1 m/s) [nm]",
        "target (191-195)",
        193.0,
        f.u_jump[1] * 1e9,
    );
    row(
        &mut s,
        "P_max(0.01 m/s) [nN]",
        "target (lower end of 8-17)",
        8.0,
        f.p_max[0] * 1e9,
    );
    row(
        &mut s,
        "P_max(1 m/s) [nN]",
        "target (upper end of 8-17)",
        17.0,
        f.p_max[2] * 1e9,
    );
    row(
        &mut s,
        "c_s [ns]",
        "follows from omega_1",
        0.621,
        0.1 / f.omega1 * 1e9,
    );
    row(
        &mut s,
        "P_max(1)/P_max(0.01)",
        "follows from two targets",
        17.0 / 8.0,
        f.rate_ratio(),
    );
    s.push_str(&format!(
        "| min u(P_max)/u_jump | prediction: >= {SHAPE_FRACTION} | rises to P_max just before jump-off | {:.3} | {} |\n",
        named[8].1,
        if named[8].1 >= SHAPE_FRACTION { "holds" } else { "fails" }
    ));
    s.push_str(&format!(
        "| P_max(0.1 m/s) [nN] | prediction | within 8-17 | {} | - |\n| u_jump(0.01), u_jump(1) [nm] | prediction | \"similar\" to 0.1 m/s | {}, {} | - |\n\n",
        fmt(f.p_max[1] * 1e9),
        fmt(f.u_jump[0] * 1e9),
        fmt(f.u_jump[2] * 1e9)
    ));
    s.push_str(
        "The seven-velocity P_max(v), its quadratic fit and the Fig. 2 sequence are held-out \
         predictions too: `figures/fig3`, `figures/fig2` (their captions give the numbers).\n\n",
    );
    // Noise: the evaluations near the best point.
    let near: Vec<&Features> = r
        .history
        .iter()
        .filter(|e| {
            (e.params.pad_length / p.pad_length - 1.0).abs() < 0.01
                && (e.params.width_scale / p.width_scale - 1.0).abs() < 0.01
                && (e.params.pad_taper / p.pad_taper - 1.0).abs() < 0.01
        })
        .filter_map(|e| e.features.as_ref())
        .collect();
    if near.len() > 1 {
        let range = |f: &dyn Fn(&Features) -> f64| {
            near.iter()
                .map(|x| f(x))
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(v), b.max(v))
                })
        };
        let (p0a, p0b) = range(&|x| x.p_max[0] * 1e9);
        let (p1a, p1b) = range(&|x| x.p_max[1] * 1e9);
        let (p2a, p2b) = range(&|x| x.p_max[2] * 1e9);
        let (ua, ub) = range(&|x| x.u_jump[1] * 1e9);
        s.push_str(&format!(
            "**Noise of the features.** Among the {} evaluations whose L, s and t lie within 1 % of the \
             best, P_max ranges {p0a:.2}-{p0b:.2} nN (0.01 m/s), {p1a:.2}-{p1b:.2} nN (0.1 m/s), \
             {p2a:.2}-{p2b:.2} nN (1 m/s) and u_jump(0.1) {ua:.2}-{ub:.2} nm. The peak just before \
             jump-off is set by the last elements of the widest part of the pad letting go, and at \
             the figures' mesh and step it is not smooth in the parameters: this scatter, not the \
             optimiser, limits how closely the targets can be met, and it is the error bar of \
             every P_max prediction below (the sensitivities of P_max are differences of such \
             values and carry it too).\n\n",
            near.len()
        ));
    }
    // Sensitivity.
    s.push_str("## Sensitivity: (p / F) dF/dp at the identified geometry (central differences, +-5 %)\n\n| knob | role | value |");
    for n in &r.feature_names {
        s.push_str(&format!(" {n} |"));
    }
    s.push_str("\n|---|---|---|");
    for _ in &r.feature_names {
        s.push_str("---|");
    }
    s.push('\n');
    for (k, row) in r.knobs.iter().zip(&r.sensitivity) {
        let v = if k.name == "shaft angle" {
            format!("{:.1} deg", k.value.to_degrees())
        } else if k.value < 1e-3 {
            format!("{:.2} nm", k.value * 1e9)
        } else {
            format!("{:.3}", k.value)
        };
        s.push_str(&format!(
            "| {} | {} | {} |",
            k.name,
            if k.identified { "identified" } else { "chosen" },
            v
        ));
        for x in row {
            s.push_str(&format!(" {x:+.2} |"));
        }
        s.push('\n');
    }
    // Identifiability.
    let j = nalgebra::Matrix4::from_fn(|t, k| r.sensitivity[k][TARGET_COLUMNS[t]]);
    let svd = j.svd(false, true);
    let sv = svd.singular_values;
    let (imin, imax) = (sv.imin(), sv.imax());
    let vt = svd.v_t.expect("v_t requested");
    let null: Vec<f64> = (0..N_ID).map(|k| vt[(imin, k)]).collect();
    let mut sorted: Vec<f64> = sv.iter().copied().collect();
    sorted.sort_by(|a, b| b.total_cmp(a));
    s.push_str(&format!(
        "\n**Identifiability.** The 4 x 4 block of the four targets (omega_1, u_jump(0.1), \
         P_max(0.01), P_max(1)) against the four identified knobs has singular values {:.3}, {:.3}, \
         {:.3}, {:.3} (condition number {:.0}). ",
        sorted[0],
        sorted[1],
        sorted[2],
        sorted[3],
        sv[imax] / sv[imin]
    ));
    // How far along the weakest direction the parameters may move while the targets move by
    // less than their tolerances (relative: omega_1 0.25 %, u_jump 0.5 nm, P_max 0.1 nN).
    let tol = [
        TOL_OMEGA1,
        TOL_U_JUMP / U_JUMP_TARGET,
        TOL_P_MAX / P_MAX_SLOW_TARGET,
        TOL_P_MAX / P_MAX_FAST_TARGET,
    ];
    let dt: Vec<f64> = (0..TARGET_COLUMNS.len())
        .map(|t| {
            (0..N_ID)
                .map(|k| r.sensitivity[k][TARGET_COLUMNS[t]] * null[k])
                .sum::<f64>()
        })
        .collect();
    let step = (0..TARGET_COLUMNS.len())
        .map(|t| tol[t] / dt[t].abs().max(1e-12))
        .fold(f64::INFINITY, f64::min);
    let along = |f: usize| {
        (0..N_ID)
            .map(|k| r.sensitivity[k][f] * null[k])
            .sum::<f64>()
    };
    if sv[imin] < 0.1 * sv[imax] {
        s.push_str(&format!(
            "The smallest is weak: the combination dh/h : dL/L : ds/s : dt/t = {:+.2} : {:+.2} : \
             {:+.2} : {:+.2} moves the targets by only {:.3} per unit, so the targets fix three \
             combinations of (h, L, s, t) well and this one poorly. Moving along it by +-{:.1} % \
             keeps every target within its tolerance (to first order), and moves P_max(0.1 m/s) \
             by +-{:.1} %, u_jump(1 m/s) by +-{:.1} %, the shape measure by +-{:.1} %: that is the \
             spread of the predictions over the geometries of this family that meet the targets \
             equally well.\n\n",
            null[0],
            null[1],
            null[2],
            null[3],
            sv[imin],
            100.0 * step,
            100.0 * (along(3) * step).abs(),
            100.0 * (along(7) * step).abs(),
            100.0 * (along(8) * step).abs(),
        ));
    } else {
        s.push_str(&format!(
            "The targets fix the four parameters: the weakest combination, dh/h : dL/L : ds/s : \
             dt/t = {:+.2} : {:+.2} : {:+.2} : {:+.2}, still moves them by {:.3} per unit.\n\n",
            null[0], null[1], null[2], null[3], sv[imin]
        ));
    }
    s.push_str(
        "omega_1 (the pad-free first mode is the neck and pad flapping) is raised by the tape \
         thickness and lowered by the pad length; u_jump grows with the pad length; P_max with \
         the width; the rate ratio P_max(1)/P_max(0.01) falls as the taper t grows (see the \
         table).\n\n",
    );
    // Spread.
    s.push_str(&format!(
        "## Spread of the predictions over geometries that meet the targets equally well\n\n\
         Each chosen knob moved by +-{:.0} % with the four identified ones re-fitted to first \
         order (dp = -J_tp^-1 J_tc dc from the sensitivity table), so the targets stay: the \
         resulting predictions.\n\n| chosen knob moved | P_max(0.1) [nN] | u_jump(0.01) [nm] | u_jump(1) [nm] | min u(P_max)/u_jump |\n|---|---|---|---|---|\n",
        SPREAD * 100.0
    ));
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for (c, k) in r.knobs.iter().enumerate().filter(|(_, k)| !k.identified) {
        for dc in [-SPREAD, SPREAD] {
            if let Some(d) = refit_shift(&r.sensitivity, c, dc) {
                let p01 = named[3].1 * (1.0 + d[3]);
                let shape = named[8].1 * (1.0 + d[8]);
                lo[0] = lo[0].min(p01);
                hi[0] = hi[0].max(p01);
                lo[1] = lo[1].min(shape);
                hi[1] = hi[1].max(shape);
                s.push_str(&format!(
                    "| {} {:+.0} % | {:.2} | {:.1} | {:.1} | {:.3} |\n",
                    k.name,
                    dc * 100.0,
                    p01,
                    named[6].1 * (1.0 + d[6]),
                    named[7].1 * (1.0 + d[7]),
                    shape
                ));
            }
        }
    }
    s.push_str(&format!(
        "\nSo P_max(0.1 m/s) = {:.2} nN with a first-order band {:.2}-{:.2} nN over these moves, \
         the shape measure {:.3} within {:.3}-{:.3} (the paper's shape needs >= {SHAPE_FRACTION}). \
         First order only: a linearisation about the identified point with noisy sensitivities \
         (above), not a re-run.\n\n",
        named[3].1, lo[0], hi[0], named[8].1, lo[1], hi[1]
    ));
    // Modal choice.
    let a = &r.adhered;
    s.push_str(&format!(
        "## Which modal analysis drives c_s\n\n\
         The figures use the pad-free first mode (shaft end clamped, no adhesion): omega_1 = {:.4e} \
         rad/s, c_s = 2 zeta / omega_1 = {:.4} ns (paper: 1.61e8 rad/s and 0.621 ns, both). \
         Linearised about the adhered equilibrium instead (the adhesion stiffness holding the pad), \
         the same geometry has omega_1 = {:.4e} rad/s and c_s = {:.4} ns, and P_max = {:.2}, {:.2}, \
         {:.2} nN at 0.01, 0.1, 1 m/s (rate ratio {:.3}) against {:.2}, {:.2}, {:.2} nN (ratio \
         {:.3}) with the pad-free c_s: the damping sets most of the rate effect.\n",
        f.omega1,
        0.1 / f.omega1 * 1e9,
        a.omega1,
        0.1 / a.omega1 * 1e9,
        a.p_max[0] * 1e9,
        a.p_max[1] * 1e9,
        a.p_max[2] * 1e9,
        a.rate_ratio(),
        f.p_max[0] * 1e9,
        f.p_max[1] * 1e9,
        f.p_max[2] * 1e9,
        f.rate_ratio()
    ));
    s
}
