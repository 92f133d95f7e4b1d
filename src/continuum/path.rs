//! Displacement control of a far face: the load-approach path of an adhering body.
//!
//! A set of constrained dofs (the far face's `u_y`) is moved together to the prescribed values
//! `delta_1, delta_2, ...`; at each value Newton finds the equilibrium of the free dofs, starting
//! from the last one. A failed solve is retried with half the increment; when the increment falls
//! below `min_step` the path has reached a limit point of the displacement-controlled problem (the
//! jump-in or jump-off instability), which is returned as data ([`PathEnd::LimitPoint`]), not as an
//! error. The load is the reaction: the sum of the residual over the driven dofs (positive =
//! the support pushes the body toward +y).

use crate::model::{Model, State};
use crate::solve::{newton, NewtonSettings, StepInfo, Workspace};
use crate::Result;

/// Settings of a displacement-controlled path.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PathSettings {
    /// Newton settings (use a `max_increment` of a fraction of r0 near contact).
    pub newton: NewtonSettings,
    /// Smallest displacement increment before the path is declared at a limit point [m].
    pub min_step: f64,
}

/// One converged state.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PathPoint {
    /// Prescribed displacement [m].
    pub delta: f64,
    /// Reaction on the driven dofs [N].
    pub reaction: f64,
    /// Newton iterations.
    pub iterations: usize,
    /// Displacements.
    #[serde(skip)]
    pub u: Vec<f64>,
}

/// Why the path ended.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub enum PathEnd {
    /// Every prescribed value was reached.
    Completed,
    /// No equilibrium near the last one beyond `delta` (within `min_step`): a limit point.
    LimitPoint {
        /// Last converged displacement [m].
        delta: f64,
    },
}

/// The path followed.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct DisplacementPath {
    /// Converged states (the first at the first target).
    pub points: Vec<PathPoint>,
    /// How it ended.
    pub end: PathEnd,
    /// Rejected (cut back) attempts.
    pub rejected: usize,
    /// Newton iterations in total.
    pub iterations: usize,
}

/// Follow `targets` with the `driven` dofs from `u0` (which must hold the values of every other
/// constrained dof). See module docs.
pub fn follow_displacement(
    model: &Model,
    u0: &[f64],
    driven: &[usize],
    targets: &[f64],
    settings: &PathSettings,
) -> Result<DisplacementPath> {
    let mut ws = Workspace::new(model)?;
    let mut u = u0.to_vec();
    let mut last = driven.first().map_or(0.0, |&d| u0[d]);
    let mut path = DisplacementPath {
        points: Vec::new(),
        end: PathEnd::Completed,
        rejected: 0,
        iterations: 0,
    };
    let mut step = 0;
    'targets: for &target in targets {
        let mut inc = target - last;
        loop {
            let value = if (target - last).abs() <= inc.abs() {
                target
            } else {
                last + inc
            };
            let mut trial = u.clone();
            for &d in driven {
                trial[d] = value;
            }
            step += 1;
            let at = StepInfo {
                step,
                time: 0.0,
                load_factor: 1.0,
            };
            match newton(model, &mut ws, &mut trial, None, &settings.newton, at) {
                Ok(rep) => {
                    path.iterations += rep.iterations;
                    u = trial;
                    last = value;
                    let reaction = driven.iter().map(|&d| ws.r[d]).sum();
                    path.points.push(PathPoint {
                        delta: value,
                        reaction,
                        iterations: rep.iterations,
                        u: u.clone(),
                    });
                    if value == target {
                        continue 'targets;
                    }
                    inc *= 1.5;
                }
                Err(_) => {
                    path.rejected += 1;
                    inc *= 0.5;
                    if inc.abs() < settings.min_step {
                        path.end = PathEnd::LimitPoint { delta: last };
                        break 'targets;
                    }
                }
            }
        }
    }
    Ok(path)
}

/// The state at displacements `u` (statics), for evaluating effects after a path.
pub fn static_state<'a>(u: &'a [f64], zeros: &'a [f64]) -> State<'a> {
    State {
        u,
        v: zeros,
        a: zeros,
        time: 0.0,
        load_factor: 1.0,
        c_v: 0.0,
        c_a: 0.0,
    }
}
