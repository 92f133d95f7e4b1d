//! Quasi-static load stepping: the load factor `lambda` goes from 0 to 1, scaling dead loads and
//! prescribed values, with Newton at each step, cut-back on failure and growth back to the asked
//! step after two easy accepted steps (`grown_increment`). [`load_steps`] reports each accepted
//! step to a [`StaticObserver`], which may stop it; [`solve_static`] keeps them all.

use super::dynamics::Control;
use super::newton::{newton, NewtonReport, NewtonSettings, StepInfo, Workspace};
use crate::model::{Model, State};
use crate::{Error, Result};

/// Load-stepping settings.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StaticSettings {
    /// Number of equal load steps planned.
    pub steps: usize,
    /// Smallest load-factor increment before giving up.
    pub min_increment: f64,
    /// Newton settings.
    pub newton: NewtonSettings,
}

impl Default for StaticSettings {
    fn default() -> Self {
        StaticSettings {
            steps: 10,
            min_increment: 1e-6,
            newton: NewtonSettings::default(),
        }
    }
}

/// One accepted load step.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StaticStep {
    /// Load factor reached.
    pub load_factor: f64,
    /// Newton statistics.
    pub newton: NewtonReport,
    /// Displacements after the step.
    pub u: Vec<f64>,
    /// Residual after the step: reactions on constrained dofs, ~0 on free ones.
    pub reactions: Vec<f64>,
}

/// The whole static path.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StaticPath {
    /// Accepted steps, in order (the state at lambda = 0 is not included).
    pub steps: Vec<StaticStep>,
    /// Rejected (cut back) attempts.
    pub rejected: usize,
}

impl StaticPath {
    /// The final state.
    pub fn last(&self) -> &StaticStep {
        self.steps
            .last()
            .expect("a static path has at least one step")
    }
}

/// Apply the prescribed values at load factor `lambda` to `u`.
pub fn impose_static(model: &Model, u: &mut [f64], lambda: f64) {
    for c in model.constraints() {
        u[c.dof] = c.motion.at_load_factor(lambda);
    }
}

/// The load increment after an accepted step that took `iterations` of at most `max_iterations`
/// Newton iterations: after a cut-back, the increment doubles again (up to the asked
/// `dl0 = 1 / steps`) once two steps in a row were easy (at most half the iterations allowed), so
/// one hard stretch of the path does not leave the rest at its smallest step, while a path that
/// stays hard keeps its step (growing it would only be refused again). `easy` counts the easy
/// steps since the increment last changed.
pub(crate) fn grown_increment(
    dl: f64,
    dl0: f64,
    easy: &mut usize,
    iterations: usize,
    max_iterations: usize,
) -> f64 {
    if 2 * iterations <= max_iterations {
        *easy += 1;
    } else {
        *easy = 0;
    }
    if dl < dl0 && *easy >= 2 {
        *easy = 0;
        (2.0 * dl).min(dl0)
    } else {
        dl
    }
}

/// One accepted load step, as [`load_steps`] reports it to its [`StaticObserver`].
#[derive(Debug, Clone, PartialEq)]
pub struct LoadStep {
    /// Step number, from 1.
    pub step: usize,
    /// Load factor reached.
    pub load_factor: f64,
    /// Newton statistics.
    pub newton: NewtonReport,
    /// Attempts rejected (cut back) before this one was accepted.
    pub rejected: usize,
}

/// Watches load stepping: called after every accepted step, once the state is committed.
pub trait StaticObserver {
    /// The accepted `step` with its displacements `u` and residual `reactions` (the reactions on
    /// constrained dofs, ~0 on free ones). [`Control::Stop`] ends the stepping there unless the
    /// step reached load factor 1.
    fn step(&mut self, step: LoadStep, model: &Model, u: &[f64], reactions: &[f64]) -> Control;
}

/// How [`load_steps`] ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StaticEnd {
    /// The load factor reached 1.
    Complete,
    /// The observer stopped the stepping before load factor 1.
    Observer,
}

/// Follow the load factor from 0 to 1 starting at `u0` (or zero), reporting every accepted step
/// to `observer`: equal steps of `1 / steps`, halved on failure down to `min_increment` (then
/// [`Error::StepTooSmall`]), grown back after easy steps (`grown_increment`), the last landing
/// on 1 exactly.
pub fn load_steps(
    model: &mut Model,
    u0: Option<&[f64]>,
    settings: &StaticSettings,
    observer: &mut dyn StaticObserver,
) -> Result<StaticEnd> {
    if settings.steps == 0 {
        return Err(Error::invalid("analysis.steps", 0, "must be at least 1"));
    }
    let n = model.n_dofs();
    let mut ws = Workspace::new(model)?;
    let mut u = u0.map_or_else(|| vec![0.0; n], <[f64]>::to_vec);
    let mut lambda = 0.0;
    let dl0 = 1.0 / settings.steps as f64;
    let mut dl = dl0;
    let mut easy = 0;
    let (mut step, mut rejected) = (0, 0);
    while lambda < 1.0 - 1e-12 {
        // the last step lands on 1 exactly, not on a sum of increments 1e-16 short of it
        let target = if lambda + dl >= 1.0 - 1e-12 {
            1.0
        } else {
            lambda + dl
        };
        let mut trial = u.clone();
        impose_static(model, &mut trial, target);
        let at = StepInfo {
            step: step + 1,
            time: 0.0,
            load_factor: target,
        };
        match newton(model, &mut ws, &mut trial, None, &settings.newton, at) {
            Ok(report) => {
                step += 1;
                lambda = target;
                u = trial;
                let z = vec![0.0; n];
                model.commit(&State::at_rest(&u, &z, lambda));
                dl = grown_increment(
                    dl,
                    dl0,
                    &mut easy,
                    report.iterations,
                    settings.newton.max_iterations,
                );
                let accepted = LoadStep {
                    step,
                    load_factor: lambda,
                    newton: report,
                    rejected,
                };
                rejected = 0;
                let control = observer.step(accepted, model, &u, &ws.r);
                if control == Control::Stop && lambda < 1.0 - 1e-12 {
                    return Ok(StaticEnd::Observer);
                }
            }
            Err(e) => {
                rejected += 1;
                dl *= 0.5;
                easy = 0;
                if dl < settings.min_increment {
                    let residual = match e {
                        Error::NewtonDiverged { residual, .. } => residual,
                        _ => f64::NAN,
                    };
                    return Err(Error::StepTooSmall {
                        step: step + 1,
                        time: 0.0,
                        load_factor: lambda,
                        dt: dl,
                        dt_min: settings.min_increment,
                        residual,
                        reason: e.to_string(),
                    });
                }
            }
        }
    }
    Ok(StaticEnd::Complete)
}

/// Collects the [`StaticPath`] of [`solve_static`].
impl StaticObserver for StaticPath {
    fn step(&mut self, step: LoadStep, _model: &Model, u: &[f64], reactions: &[f64]) -> Control {
        self.rejected += step.rejected;
        self.steps.push(StaticStep {
            load_factor: step.load_factor,
            newton: step.newton,
            u: u.to_vec(),
            reactions: reactions.to_vec(),
        });
        Control::Continue
    }
}

/// Follow the load factor from 0 to 1 starting at `u0` (or zero) ([`load_steps`]), keeping
/// every accepted step.
pub fn solve_static(
    model: &mut Model,
    u0: Option<&[f64]>,
    settings: &StaticSettings,
) -> Result<StaticPath> {
    let mut path = StaticPath {
        steps: Vec::new(),
        rejected: 0,
    };
    load_steps(model, u0, settings, &mut path)?;
    Ok(path)
}

/// The equilibrium at load factor 1 when load stepping stalled: if `failure` is
/// [`Error::StepTooSmall`], pseudo-transient continuation from `u = 0` (prescribed values at load
/// factor 1) with the Newton settings `newton` ([`super::newton::pseudo_transient`]), the state
/// committed; its displacements and iterations. A thin pad, a pad inclined to the substrate or
/// curved away from it, or a neck next to it zips onto the substrate in the first iterations,
/// where the clipped Newton step stalls (a 2-cycle, then a singular tangent at a local minimum
/// of `|R| > 0`) and the continuation passes; the start of a pull-off (`crate::spatula::pulloff`) and of a
/// scene's modal or dynamic run use it. Any other `failure` is returned as it is; a failure of
/// the continuation too is named beside the first in its `reason`.
pub fn equilibrium_after_stall(
    model: &mut Model,
    newton: &NewtonSettings,
    mut failure: Error,
) -> Result<(Vec<f64>, usize)> {
    if !matches!(failure, Error::StepTooSmall { .. }) {
        return Err(failure);
    }
    let n = model.n_dofs();
    let mut ws = Workspace::new(model)?;
    let mut u = vec![0.0; n];
    impose_static(model, &mut u, 1.0);
    let at = StepInfo {
        step: 1,
        time: 0.0,
        load_factor: 1.0,
    };
    let settings = super::newton::PseudoTransientSettings::default();
    match super::newton::pseudo_transient(model, &mut ws, &mut u, newton, &settings, at) {
        Ok(report) => {
            let z = vec![0.0; n];
            model.commit(&State::at_rest(&u, &z, 1.0));
            Ok((u, report.iterations))
        }
        Err(e) => {
            if let Error::StepTooSmall { reason, .. } = &mut failure {
                reason.push_str(&format!(
                    "; the pseudo-transient continuation from the same start failed too: {e}"
                ));
            }
            Err(failure)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::grown_increment;

    /// Goal: after cut-backs the increment returns to the asked one by doubling after every two
    /// easy steps, is never grown past it, and a hard step (more than half the allowed
    /// iterations) resets the count. Setup: 1200 steps asked (dl0 = 1/1200), cut back three times
    /// to dl0/8, then easy steps of 3 of 30 iterations. Reference: the rule in the doc comment.
    #[test]
    fn increment_grows_back_after_easy_steps_only() {
        let dl0 = 1.0 / 1200.0;
        let mut dl = dl0 / 8.0;
        let mut easy = 0;
        let mut trace = Vec::new();
        for _ in 0..8 {
            dl = grown_increment(dl, dl0, &mut easy, 3, 30);
            trace.push(dl / dl0);
        }
        assert_eq!(trace, [0.125, 0.25, 0.25, 0.5, 0.5, 1.0, 1.0, 1.0]);
        // a hard step (16 of 30 iterations) between two easy ones: no growth yet
        let mut dl = dl0 / 2.0;
        let mut easy = 0;
        dl = grown_increment(dl, dl0, &mut easy, 3, 30);
        dl = grown_increment(dl, dl0, &mut easy, 16, 30);
        dl = grown_increment(dl, dl0, &mut easy, 3, 30);
        assert_eq!(dl, dl0 / 2.0);
        dl = grown_increment(dl, dl0, &mut easy, 3, 30);
        assert_eq!(dl, dl0);
    }
}
