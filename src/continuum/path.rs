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
    /// Smallest displacement increment before the path is declared at a limit point \[m\].
    pub min_step: f64,
}

/// One converged state.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PathPoint {
    /// Prescribed displacement \[m\].
    pub delta: f64,
    /// Reaction on the driven dofs \[N\].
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
        /// Last converged displacement \[m\].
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
    let mut relax_blocks = 0;
    let mut relaxed = Vec::new();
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
                Err(_) if path.points.is_empty() && relax_blocks < 40 => {
                    // the first state (the snap into contact): 25 damped iterations from the
                    // last trial, then Newton again
                    relax_blocks += 1;
                    let mut trial = if relax_blocks == 1 {
                        u.clone()
                    } else {
                        relaxed.clone()
                    };
                    for &d in driven {
                        trial[d] = value;
                    }
                    path.iterations += relax(model, &mut ws, &mut trial, settings, 25)?;
                    relaxed = trial.clone();
                    u = trial;
                    path.rejected += 1;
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

/// Damped (Levenberg-Marquardt, pseudo-transient) iterations `u <- u - (K + alpha diag|K|)^-1 R`
/// with the trust region of `settings.newton`, `alpha` halved after a residual decrease and
/// quadrupled after an increase: a viscous relaxation that passes through the snap into contact,
/// where plain Newton stalls on the indefinite tangent. Stops when the free residual falls below
/// `1e-3` of its starting value (Newton then converges from there) or after `max_iterations`.
pub fn relax(
    model: &Model,
    ws: &mut Workspace,
    u: &mut [f64],
    settings: &PathSettings,
    max_iterations: usize,
) -> Result<usize> {
    let n = model.n_dofs();
    let mask = model.constrained_mask().to_vec();
    let pattern = model.pattern().clone();
    let diag: Vec<usize> = (0..n)
        .map(|i| {
            pattern
                .position(i, i)
                .expect("the pattern holds the diagonal")
        })
        .collect();
    let zeros = vec![0.0; n];
    let norm = |r: &[f64]| {
        r.iter()
            .zip(&mask)
            .filter(|(_, &c)| !c)
            .fold(0.0f64, |m, (v, _)| m.max(v.abs()))
    };
    let mut alpha = 1.0;
    let mut du = vec![0.0; n];
    model.assemble(&static_state(u, &zeros), &mut ws.r, Some(&mut ws.k))?;
    let r0 = norm(&ws.r);
    let mut last = r0;
    for it in 0..max_iterations {
        if last <= 1e-3 * r0 {
            return Ok(it);
        }
        for &p in &diag {
            ws.k[p] += alpha * ws.k[p].abs();
        }
        for (d, r) in du.iter_mut().zip(&ws.r) {
            *d = -r;
        }
        ws.linear
            .solve(&ws.k, &mut du)
            .map_err(|detail| crate::Error::SingularTangent {
                step: 0,
                time: 0.0,
                iteration: it,
                detail,
            })?;
        let dmax = model.max_translation(&du);
        let f = settings
            .newton
            .max_increment
            .map_or(1.0, |m| if dmax > m { m / dmax } else { 1.0 });
        let old: Vec<f64> = u.to_vec();
        for (x, d) in u.iter_mut().zip(&du) {
            *x += f * d;
        }
        match model.assemble(&static_state(u, &zeros), &mut ws.r, Some(&mut ws.k)) {
            Ok(()) if norm(&ws.r) < last => {
                last = norm(&ws.r);
                alpha *= 0.5;
            }
            _ => {
                u.copy_from_slice(&old);
                model.assemble(&static_state(u, &zeros), &mut ws.r, Some(&mut ws.k))?;
                alpha *= 4.0;
            }
        }
    }
    Ok(max_iterations)
}

/// The state at displacements `u` (statics), for evaluating effects after a path.
pub fn static_state<'a>(u: &'a [f64], zeros: &'a [f64]) -> State<'a> {
    State::at_rest(u, zeros, 1.0)
}
