//! Running a built scene's analysis and recording what happened, as data.
//!
//! The [`History`] holds, per accepted step (step 0 is the starting state): the time or load
//! factor, every probe's `(u_x, u_y, rotation)` [m, m, rad], every reaction column's force [N] or
//! moment [N m] (the force the support applies to the structure), the energies [J] and the Newton
//! iterations. Dynamic runs also keep the full displacement vector at each output time (frames).
//! A failed run returns the history up to the last accepted step with the structured error
//! ([`RunFailure`]), so nothing computed is lost. A run driven by [`run_until`] can be stopped
//! after any accepted step (e.g. on a signal); it then ends normally with
//! [`Termination::Observer`] and the history so far.

use super::{Analysis, BuiltScene, DynamicSpec};
use crate::model::{EnergyKind, Model, State};
use crate::solve::statics::{load_steps, LoadStep, StaticEnd, StaticObserver};
use crate::solve::{
    modal_analysis, Control, DynamicSettings, Dynamics, Energies, Observer, StaticSettings,
    StepRecord, Termination,
};
use crate::{Error, Result};
use serde::Serialize;

/// The kind of analysis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AnalysisKind {
    /// Quasi-static load stepping.
    Static,
    /// Modal analysis.
    Modal,
    /// Time integration.
    Dynamic,
}

impl AnalysisKind {
    /// `static`, `modal` or `dynamic`.
    pub fn name(self) -> &'static str {
        match self {
            AnalysisKind::Static => "static",
            AnalysisKind::Modal => "modal",
            AnalysisKind::Dynamic => "dynamic",
        }
    }
}

/// One recorded step.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HistoryStep {
    /// Step number; 0 is the starting state.
    pub step: usize,
    /// Time \[s\] (0 in statics).
    pub time: f64,
    /// Load factor (1 in dynamics).
    pub load_factor: f64,
    /// Newton iterations of the accepted attempt.
    pub iterations: usize,
    /// Attempts rejected (cut back) before it was accepted.
    pub rejected: usize,
    /// Per probe (in [`History::probe_names`] order): `[u_x, u_y, rotation]` [m, m, rad].
    pub probes: Vec<[f64; 3]>,
    /// Per reaction column (in [`History::reaction_columns`] order) [N or N m].
    pub reactions: Vec<f64>,
    /// Energies \[J\]; `dissipated` and `external_work` are accumulated in dynamics only.
    pub energies: Energies,
    /// With adhesion: the lowest gap \[m\] between the adhesive segments and the substrate
    /// ([`crate::protocol::lowest_gap`]), from which a pull-off's jump-off is found.
    pub lowest_gap: Option<f64>,
}

/// The displacement field at one output time (dynamics) or the final state.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Frame {
    /// Time \[s\].
    pub time: f64,
    /// Global displacements `(u_x, u_y, theta)` per node.
    pub u: Vec<f64>,
}

/// What a run recorded.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct History {
    /// The analysis kind.
    pub kind: AnalysisKind,
    /// Probe names (column order of [`HistoryStep::probes`]).
    pub probe_names: Vec<String>,
    /// Reaction column names (`<name>.R_x`, `<name>.R_y`, `<name>.M`).
    pub reaction_columns: Vec<String>,
    /// Recorded steps: the static path, or every accepted time step (step 0 = start).
    pub steps: Vec<HistoryStep>,
    /// Dynamics: the state at t = 0 and at every output time reached.
    pub frames: Vec<Frame>,
    /// The last accepted displacement vector.
    pub u: Vec<f64>,
    /// Modal analysis: angular frequencies [rad/s], ascending.
    pub omega: Vec<f64>,
    /// Modal analysis: mass-normalised mode shapes (global dof vectors).
    pub mode_shapes: Vec<Vec<f64>>,
    /// Load steps of the static equilibrium a modal or dynamic analysis started from (0 if none).
    pub equilibrium_steps: usize,
    /// Iterations of the pseudo-transient continuation that gave that equilibrium, if the load
    /// steps stalled (`equilibrium_fallback`); `None` if it was not needed.
    pub equilibrium_pseudo_transient: Option<usize>,
    /// Planned end time \[s\] of a dynamic run.
    pub end_time: Option<f64>,
    /// Why a dynamic run ended; for a static or modal run stopped by the [`run_until`] callback,
    /// [`Termination::Observer`] (`None` if it ran to its end).
    pub termination: Option<Termination>,
    /// Dynamics: the largest |energy balance - initial balance| seen \[J\].
    pub max_balance_error: Option<f64>,
    /// Dynamics: the budget of accepted steps in effect ([`step_budget`]).
    pub step_budget: Option<StepBudget>,
}

/// The budget of accepted steps of a dynamic run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StepBudget {
    /// The budget: `analysis.max_steps`, else [`super::DEFAULT_MAX_STEPS`].
    pub max_steps: usize,
    /// Is it the default budget [`super::DEFAULT_MAX_STEPS`] (`analysis.max_steps` not given, or
    /// given as that value; the built scene is the resolved one, which fills the default in)?
    pub default: bool,
    /// The fewest steps the run needs: its end time over `dt_max` (not counting the steps that
    /// land on output times or are cut back), rounded up. Above `max_steps`, the run cannot reach
    /// its end.
    pub min_steps: f64,
}

impl StepBudget {
    /// Can the run reach its end time within the budget at all?
    pub fn suffices(&self) -> bool {
        self.min_steps <= self.max_steps as f64
    }
}

/// The step budget of a dynamic scene (`None` for a static or modal one); an error if its end
/// cannot be scheduled (as the run would fail on it).
pub fn step_budget(built: &BuiltScene) -> Result<Option<StepBudget>> {
    match &built.scene.analysis {
        Analysis::Dynamic(d) => {
            let (t_end, _) = schedule(built, d)?;
            Ok(Some(budget_of(d, t_end)))
        }
        _ => Ok(None),
    }
}

fn budget_of(d: &DynamicSpec, t_end: f64) -> StepBudget {
    StepBudget {
        max_steps: d.max_steps.unwrap_or(super::DEFAULT_MAX_STEPS),
        default: d.max_steps.is_none_or(|m| m == super::DEFAULT_MAX_STEPS),
        min_steps: (t_end / d.dt_max.unwrap_or(d.dt) * (1.0 - 1e-12)).ceil(),
    }
}

impl History {
    /// Total Newton iterations of the recorded steps.
    pub fn newton_iterations(&self) -> usize {
        self.steps.iter().map(|s| s.iterations).sum()
    }

    /// Total rejected attempts of the recorded steps.
    pub fn rejected(&self) -> usize {
        self.steps.iter().map(|s| s.rejected).sum()
    }

    /// The last recorded step.
    pub fn last(&self) -> Option<&HistoryStep> {
        self.steps.last()
    }

    /// The final value of probe `name`, `[u_x, u_y, rotation]`.
    pub fn final_probe(&self, name: &str) -> Option<[f64; 3]> {
        let i = self.probe_names.iter().position(|p| p == name)?;
        self.last().map(|s| s.probes[i])
    }
}

/// A failed run: the structured error and the history up to the last accepted step.
#[derive(Debug, Clone, PartialEq)]
pub struct RunFailure {
    /// What went wrong (with step, time, residual).
    pub error: Error,
    /// Everything recorded before it (boxed: a history is large).
    pub history: Box<History>,
}

impl std::fmt::Display for RunFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.history.last() {
            Some(s) if self.history.kind == AnalysisKind::Dynamic => write!(
                f,
                "{} (last accepted: step {}, t = {:e} s)",
                self.error, s.step, s.time
            ),
            Some(s) => write!(
                f,
                "{} (last accepted: step {}, load factor {})",
                self.error, s.step, s.load_factor
            ),
            None => write!(f, "{}", self.error),
        }
    }
}

impl std::error::Error for RunFailure {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.error)
    }
}

/// Where a run is, for a progress display.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// The kind of analysis.
    pub kind: AnalysisKind,
    /// Steps accepted so far.
    pub step: usize,
    /// Time reached \[s\].
    pub time: f64,
    /// Planned end time \[s\] (dynamics; 0 otherwise).
    pub end_time: f64,
    /// Load factor reached.
    pub load_factor: f64,
}

/// Run the scene's analysis. See [`run_with`].
pub fn run(built: &mut BuiltScene) -> std::result::Result<History, RunFailure> {
    run_with(built, &mut |_| {})
}

/// Run the scene's analysis, calling `progress` after every accepted step.
pub fn run_with(
    built: &mut BuiltScene,
    progress: &mut dyn FnMut(&Progress),
) -> std::result::Result<History, RunFailure> {
    run_until(built, &mut |p| {
        progress(p);
        Control::Continue
    })
}

/// Run the scene's analysis, calling `progress` after every accepted step; a
/// [`Control::Stop`] ends the run there, with the history so far and
/// `termination = Some(Termination::Observer)` (a modal analysis stopped during its static
/// equilibrium computes no modes). The static equilibrium that a dynamic run starts from is not
/// interrupted.
pub fn run_until(
    built: &mut BuiltScene,
    progress: &mut dyn FnMut(&Progress) -> Control,
) -> std::result::Result<History, RunFailure> {
    let kind = built.scene.analysis_kind();
    let mut history = History {
        kind,
        probe_names: built.probe_names.clone(),
        reaction_columns: built.reactions.iter().map(|r| r.column()).collect(),
        steps: Vec::new(),
        frames: Vec::new(),
        u: vec![0.0; built.model.n_dofs()],
        omega: Vec::new(),
        mode_shapes: Vec::new(),
        equilibrium_steps: 0,
        equilibrium_pseudo_transient: None,
        end_time: None,
        termination: None,
        max_balance_error: None,
        step_budget: None,
    };
    let result = match built.scene.analysis.clone() {
        Analysis::Static(s) => {
            let rec = Recorder::new(built);
            static_path(&mut built.model, &s, &rec, &mut history, true, progress)
        }
        Analysis::Modal(m) => {
            let rec = Recorder::new(built);
            (|| -> Result<()> {
                let u0 = match &m.equilibrium {
                    Some(s) => {
                        let path =
                            static_path(&mut built.model, s, &rec, &mut history, true, progress);
                        if let Some(u) = equilibrium_fallback(&mut built.model, s, path)? {
                            history.equilibrium_pseudo_transient = Some(u.1);
                            history.u = u.0;
                        }
                        history.equilibrium_steps = history.steps.len().saturating_sub(1);
                        if history.termination == Some(Termination::Observer) {
                            return Ok(());
                        }
                        history.u.clone()
                    }
                    None => vec![0.0; built.model.n_dofs()],
                };
                let modes = modal_analysis(&built.model, &u0, m.modes.unwrap_or(5))?;
                history.omega = modes.omega;
                history.mode_shapes = modes.shapes;
                Ok(())
            })()
        }
        Analysis::Dynamic(d) => dynamic(built, &d, &mut history, progress),
    };
    match result {
        Ok(()) => Ok(history),
        Err(error) => Err(RunFailure {
            error,
            history: Box::new(history),
        }),
    }
}

/// Reads probes, reactions, energies and the lowest adhesive gap off a state.
struct Recorder {
    probe_nodes: Vec<usize>,
    reaction_dofs: Vec<usize>,
    /// The adhesive segments' elements and the substrate height, if there is adhesion.
    adhesive: Option<(Vec<crate::rod::RodElement>, f64)>,
}

impl Recorder {
    fn new(built: &BuiltScene) -> Self {
        let adhesive = built.scene.effects.adhesion.as_ref().map(|a| {
            let elements = built
                .scene
                .segments
                .iter()
                .enumerate()
                .filter(|(_, seg)| a.segments.as_ref().is_none_or(|l| l.contains(&seg.name)))
                .flat_map(|(si, _)| {
                    built.mesh.elements[built.mesh.segment_elements[si].clone()]
                        .iter()
                        .cloned()
                })
                .collect();
            (elements, a.substrate_height)
        });
        Recorder {
            probe_nodes: built.probe_names.iter().map(|n| built.probes[n]).collect(),
            reaction_dofs: built.reactions.iter().map(|r| r.dof).collect(),
            adhesive,
        }
    }

    fn lowest_gap(&self, model: &Model, u: &[f64]) -> Option<f64> {
        self.adhesive.as_ref().map(|(elements, substrate)| {
            crate::protocol::lowest_gap(model, elements, u, *substrate)
        })
    }

    fn probes(&self, u: &[f64]) -> Vec<[f64; 3]> {
        self.probe_nodes
            .iter()
            .map(|&n| [u[3 * n], u[3 * n + 1], u[3 * n + 2]])
            .collect()
    }

    fn reactions(&self, r: &[f64]) -> Vec<f64> {
        self.reaction_dofs.iter().map(|&d| r[d]).collect()
    }
}

fn stored_energies(model: &Model, s: &State) -> Energies {
    let e = model.energies(s);
    let get = |k| e.get(&k).copied().unwrap_or(0.0);
    Energies {
        kinetic: get(EnergyKind::Kinetic),
        strain: get(EnergyKind::Strain),
        adhesion: get(EnergyKind::Adhesion),
        load_potential: get(EnergyKind::LoadPotential),
        dissipated: 0.0,
        external_work: 0.0,
    }
}

/// The start of a modal or dynamic analysis: `None` if its load steps (`path`) succeeded, else
/// the equilibrium by pseudo-transient continuation if they stalled
/// ([`crate::solve::statics::equilibrium_after_stall`], as `cgcm::pulloff` does), with its
/// iterations; any other failure is the error.
fn equilibrium_fallback(
    model: &mut Model,
    settings: &StaticSettings,
    path: Result<()>,
) -> Result<Option<(Vec<f64>, usize)>> {
    match path {
        Ok(()) => Ok(None),
        Err(e) => {
            crate::solve::statics::equilibrium_after_stall(model, &settings.newton, e).map(Some)
        }
    }
}

/// Quasi-static load stepping from `u = 0` ([`load_steps`]), recording every accepted step (and
/// the start if `record_start`) into `history`, so that a failure keeps the path recorded so far.
fn static_path(
    model: &mut Model,
    settings: &StaticSettings,
    rec: &Recorder,
    history: &mut History,
    record_start: bool,
    progress: &mut dyn FnMut(&Progress) -> Control,
) -> Result<()> {
    if record_start {
        let n = model.n_dofs();
        let (u, zero, mut r) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let s = state(&u, &zero, 0.0);
        model.assemble(&s, &mut r, None)?;
        history.steps.push(HistoryStep {
            step: 0,
            time: 0.0,
            load_factor: 0.0,
            iterations: 0,
            rejected: 0,
            probes: rec.probes(&u),
            reactions: rec.reactions(&r),
            energies: stored_energies(model, &s),
            lowest_gap: rec.lowest_gap(model, &u),
        });
    }
    let mut observer = StaticObserverOf {
        rec,
        history,
        progress,
    };
    if load_steps(model, None, settings, &mut observer)? == StaticEnd::Observer {
        history.termination = Some(Termination::Observer);
    }
    Ok(())
}

/// Records a static path's accepted steps into the history and reports progress.
struct StaticObserverOf<'a> {
    rec: &'a Recorder,
    history: &'a mut History,
    progress: &'a mut dyn FnMut(&Progress) -> Control,
}

impl StaticObserver for StaticObserverOf<'_> {
    fn step(&mut self, step: LoadStep, model: &Model, u: &[f64], reactions: &[f64]) -> Control {
        let zero = vec![0.0; u.len()];
        let s = state(u, &zero, step.load_factor);
        self.history.steps.push(HistoryStep {
            step: step.step,
            time: 0.0,
            load_factor: step.load_factor,
            iterations: step.newton.iterations,
            rejected: step.rejected,
            probes: self.rec.probes(u),
            reactions: self.rec.reactions(reactions),
            energies: stored_energies(model, &s),
            lowest_gap: self.rec.lowest_gap(model, u),
        });
        self.history.u.clear();
        self.history.u.extend_from_slice(u);
        (self.progress)(&Progress {
            kind: self.history.kind,
            step: step.step,
            time: 0.0,
            end_time: 0.0,
            load_factor: step.load_factor,
        })
    }
}

fn state<'a>(u: &'a [f64], zero: &'a [f64], load_factor: f64) -> State<'a> {
    State {
        u,
        v: zero,
        a: zero,
        time: 0.0,
        load_factor,
        c_v: 0.0,
        c_a: 0.0,
    }
}

/// The planned end time and the output times of a dynamic analysis.
fn schedule(built: &BuiltScene, d: &DynamicSpec) -> Result<(f64, Vec<f64>)> {
    let motion = match &d.end_displacement {
        Some(e) => Some(driven_motion(built, &e.probe)?),
        None => None,
    };
    let time_of = |field: &str, u: f64| {
        motion
            .and_then(|m| m.time_of_displacement(u))
            .ok_or_else(|| Error::invalid(field, u, "is never reached by the prescribed motion"))
    };
    let t_end = match (&d.end_time, &d.end_displacement) {
        (Some(t), _) => *t,
        (None, Some(e)) => time_of("analysis.end_displacement.value", e.value)?,
        (None, None) => {
            return Err(Error::invalid(
                "analysis.end_time",
                "(missing)",
                "a dynamic analysis needs `end_time` or `end_displacement`",
            ))
        }
    };
    let mut outputs = match (&d.output_displacements, d.output_interval) {
        (Some(us), _) => us
            .iter()
            .enumerate()
            .map(|(k, &u)| time_of(&format!("analysis.output_displacements[{k}]"), u))
            .collect::<Result<Vec<f64>>>()?,
        (None, Some(dt)) => {
            let n = (t_end / dt * (1.0 + 1e-12)).floor() as usize;
            (1..=n).map(|k| k as f64 * dt).collect()
        }
        (None, None) => {
            let n = d.output_count.unwrap_or(super::DEFAULT_OUTPUT_COUNT);
            (1..=n).map(|k| t_end * k as f64 / n as f64).collect()
        }
    };
    if outputs.last().is_none_or(|&l| l < t_end * (1.0 - 1e-12)) {
        outputs.push(t_end);
    }
    Ok((t_end, outputs))
}

/// The velocity motion prescribed at `probe` (validation guarantees there is exactly one).
fn driven_motion(built: &BuiltScene, probe: &str) -> Result<crate::model::Motion> {
    let node = built.probes[probe];
    built
        .model
        .constraints()
        .iter()
        .find(|c| {
            c.dof / 3 == node && matches!(c.motion, crate::model::Motion::VelocityRamp { .. })
        })
        .map(|c| c.motion)
        .ok_or_else(|| {
            Error::invalid(
                "analysis.end_displacement.probe",
                probe,
                "has no velocity motion",
            )
        })
}

fn dynamic(
    built: &mut BuiltScene,
    d: &DynamicSpec,
    history: &mut History,
    progress: &mut dyn FnMut(&Progress) -> Control,
) -> Result<()> {
    let (t_end, outputs) = schedule(built, d)?;
    history.end_time = Some(t_end);
    let budget = budget_of(d, t_end);
    history.step_budget = Some(budget);
    let rec = Recorder::new(built);
    let u0 = match &d.equilibrium {
        Some(s) => {
            let mut eq = History {
                steps: Vec::new(),
                ..history.clone()
            };
            let path = static_path(&mut built.model, s, &rec, &mut eq, false, &mut |_| {
                Control::Continue
            });
            history.equilibrium_steps = eq.steps.len();
            match equilibrium_fallback(&mut built.model, s, path)? {
                Some((u, iterations)) => {
                    history.equilibrium_pseudo_transient = Some(iterations);
                    u
                }
                None => eq.u,
            }
        }
        None => vec![0.0; built.model.n_dofs()],
    };
    let settings = DynamicSettings {
        integrator: d.integrator.unwrap_or_default(),
        dt_initial: d.dt,
        dt_max: d.dt_max.unwrap_or(d.dt),
        dt_min: d.dt_min.unwrap_or(1e-6 * d.dt),
        easy_iterations: d.easy_iterations.unwrap_or(4),
        growth: d.growth.unwrap_or(1.5),
        displacement_tol: d.displacement_tol,
        min_wall_clearance: Some(
            d.min_wall_clearance
                .unwrap_or(crate::solve::dynamics::DEFAULT_MIN_WALL_CLEARANCE),
        ),
        max_energy_gain: d.max_energy_gain,
        // scenes build no effect with discrete events
        event_time_tol: None,
        max_steps: Some(budget.max_steps),
        newton: d.newton,
    };
    let mut dynamics = Dynamics::new(&mut built.model, u0, settings)?;
    let mut obs = DynamicObserver {
        rec: &rec,
        history,
        outputs: &outputs,
        next_output: 0,
        t_end,
        progress,
    };
    let stats = dynamics.run(t_end, &outputs, &mut obs)?;
    history.termination = Some(stats.termination);
    history.max_balance_error = Some(stats.max_balance_error);
    Ok(())
}

struct DynamicObserver<'a> {
    rec: &'a Recorder,
    history: &'a mut History,
    outputs: &'a [f64],
    next_output: usize,
    t_end: f64,
    progress: &'a mut dyn FnMut(&Progress) -> Control,
}

impl Observer for DynamicObserver<'_> {
    fn initial(&mut self, model: &Model, u: &[f64], reactions: &[f64]) {
        let zero = vec![0.0; u.len()];
        let s = State {
            u,
            v: &zero,
            a: &zero,
            time: 0.0,
            load_factor: 1.0,
            c_v: 0.0,
            c_a: 0.0,
        };
        self.history.steps.push(HistoryStep {
            step: 0,
            time: 0.0,
            load_factor: 1.0,
            iterations: 0,
            rejected: 0,
            probes: self.rec.probes(u),
            reactions: self.rec.reactions(reactions),
            energies: stored_energies(model, &s),
            lowest_gap: self.rec.lowest_gap(model, u),
        });
        self.history.frames.push(Frame {
            time: 0.0,
            u: u.to_vec(),
        });
        self.history.u = u.to_vec();
    }

    fn step(
        &mut self,
        record: &StepRecord,
        model: &Model,
        u: &[f64],
        _v: &[f64],
        reactions: &[f64],
    ) -> Control {
        self.history.steps.push(HistoryStep {
            step: record.step,
            time: record.time,
            load_factor: 1.0,
            iterations: record.iterations,
            rejected: record.rejected,
            probes: self.rec.probes(u),
            reactions: self.rec.reactions(reactions),
            energies: record.energies,
            lowest_gap: self.rec.lowest_gap(model, u),
        });
        self.history.u.clear();
        self.history.u.extend_from_slice(u);
        let passed = self.outputs[self.next_output..]
            .iter()
            .take_while(|&&t| record.time >= t * (1.0 - 1e-12))
            .count();
        if passed > 0 {
            self.history.frames.push(Frame {
                time: record.time,
                u: u.to_vec(),
            });
            self.next_output += passed;
        }
        (self.progress)(&Progress {
            kind: AnalysisKind::Dynamic,
            step: record.step,
            time: record.time,
            end_time: self.t_end,
            load_factor: 1.0,
        })
    }
}
