//! Newton's method on the model's residual, shared by statics and every time integrator.
//!
//! The unknowns are all dofs `u`; constrained dofs are set to their prescribed values before the
//! iteration and never change in it. Convergence: `||R_free||_inf <= rel_tol * f_scale` with
//! `f_scale = max(||R_constrained||_inf, ||R_free||_inf at iteration 0, force_floor)`, or an
//! increment `||du||_inf <= increment_tol * L` (round-off level, `L` the model's length scale).

use super::LinearSolver;
use crate::model::{Model, State};
use crate::{Error, Result};

/// Newton settings.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NewtonSettings {
    /// Maximum iterations per solve.
    pub max_iterations: usize,
    /// Relative residual tolerance (see module docs).
    pub rel_tol: f64,
    /// Absolute force floor of the residual scale \[N\].
    pub force_floor: f64,
    /// Increment tolerance relative to the model's length scale.
    pub increment_tol: f64,
    /// Largest allowed `||du||_inf` over the translational dofs in one iteration \[m\]; longer
    /// increments are scaled down (a trust region against overshooting into the steep LJ
    /// repulsion). `None`: no limit.
    pub max_increment: Option<f64>,
}

impl Default for NewtonSettings {
    fn default() -> Self {
        NewtonSettings {
            max_iterations: 30,
            rel_tol: 1e-9,
            force_floor: 1e-30,
            increment_tol: 1e-13,
            max_increment: None,
        }
    }
}

/// What one Newton solve did.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct NewtonReport {
    /// Iterations (tangent solves) done.
    pub iterations: usize,
    /// `||R_free||_inf` before each iteration and at the end \[N\].
    pub residuals: Vec<f64>,
    /// The residual scale `f_scale` used \[N\].
    pub force_scale: f64,
}

/// The time-integration context of a solve: `v` and `a` as affine functions of `u`,
/// `v = v0 + c_v (u - u0)` and `a = a0 + c_a (u - u0)`. Statics: all zero.
#[derive(Debug, Clone)]
pub struct Kinematics<'a> {
    /// `u` at which `v = v0`, `a = a0`.
    pub u0: &'a [f64],
    /// Velocity at `u0`.
    pub v0: &'a [f64],
    /// Acceleration at `u0`.
    pub a0: &'a [f64],
    /// `dv/du`.
    pub c_v: f64,
    /// `da/du`.
    pub c_a: f64,
}

/// Buffers reused across Newton solves.
#[derive(Debug)]
pub struct Workspace {
    /// Residual.
    pub r: Vec<f64>,
    /// Tangent values on the pattern: after [`newton`], those of the last iterate whose
    /// tangent was assembled (the converged state's own tangent is skipped when its convergence
    /// was predicted).
    pub k: Vec<f64>,
    /// Velocity buffer.
    pub v: Vec<f64>,
    /// Acceleration buffer.
    pub a: Vec<f64>,
    du: Vec<f64>,
    /// The linear solver (symbolic factorisation reused).
    pub linear: LinearSolver,
    /// `r1 / r0` of the last converged solve (residual after the first correction over the
    /// initial one): how the next solve's first correction is predicted to contract.
    first_contraction: Option<f64>,
    /// Assemblies that skipped the tangent on a predicted convergence that did not come, so that
    /// the tangent was assembled again at the same state (a work counter: the results do not
    /// depend on it).
    pub tangent_misses: usize,
    /// Assemblies that skipped the tangent on a predicted convergence that came (work counter).
    pub tangents_skipped: usize,
}

impl Workspace {
    /// Buffers for `model`.
    pub fn new(model: &Model) -> Result<Self> {
        let n = model.n_dofs();
        let linear =
            LinearSolver::new(model.pattern(), model.constrained_mask()).map_err(|detail| {
                Error::SingularTangent {
                    step: 0,
                    time: 0.0,
                    iteration: 0,
                    detail,
                }
            })?;
        Ok(Workspace {
            r: vec![0.0; n],
            k: vec![0.0; model.pattern().nnz()],
            v: vec![0.0; n],
            a: vec![0.0; n],
            du: vec![0.0; n],
            linear,
            first_contraction: None,
            tangent_misses: 0,
            tangents_skipped: 0,
        })
    }

    /// Fill `v`, `a` from `u` and the kinematics.
    pub fn update_rates(&mut self, u: &[f64], kin: Option<&Kinematics>) {
        match kin {
            None => {
                self.v.iter_mut().for_each(|x| *x = 0.0);
                self.a.iter_mut().for_each(|x| *x = 0.0);
            }
            Some(k) => {
                for i in 0..u.len() {
                    let d = u[i] - k.u0[i];
                    self.v[i] = k.v0[i] + k.c_v * d;
                    self.a[i] = k.a0[i] + k.c_a * d;
                }
            }
        }
    }
}

/// Where a solve happens, for error reports.
#[derive(Debug, Clone, Copy)]
pub struct StepInfo {
    /// Step number.
    pub step: usize,
    /// Time \[s\].
    pub time: f64,
    /// Load factor.
    pub load_factor: f64,
}

impl StepInfo {
    /// The error of a solve at this step that did not reach `tolerance` in `iterations`.
    fn diverged(&self, residual: f64, tolerance: f64, iterations: usize) -> Error {
        Error::NewtonDiverged {
            step: self.step,
            time: self.time,
            load_factor: self.load_factor,
            residual,
            tolerance,
            iterations,
        }
    }
}

fn norm_inf_masked(x: &[f64], mask: &[bool], want: bool) -> f64 {
    x.iter()
        .zip(mask)
        .filter(|(_, &m)| m == want)
        .fold(0.0f64, |m, (v, _)| m.max(v.abs()))
}

/// The Newton increment `ws.du = -K^-1 ws.r` with the tangent `k` (`None`: `ws.k`); returns its
/// largest translation (rotation increments are in radians, not metres).
fn increment(
    model: &Model,
    ws: &mut Workspace,
    k: Option<&[f64]>,
    at: StepInfo,
    iteration: usize,
) -> Result<f64> {
    for (d, r) in ws.du.iter_mut().zip(&ws.r) {
        *d = -r;
    }
    let k: &[f64] = k.unwrap_or(&ws.k);
    ws.linear
        .solve(k, &mut ws.du)
        .map_err(|detail| Error::SingularTangent {
            step: at.step,
            time: at.time,
            iteration,
            detail,
        })?;
    Ok(model.max_translation(&ws.du))
}

/// Whether the state after the increment about to be taken is predicted to meet `tol`, from the
/// residuals so far: Newton's quadratic contraction `r_{k+1} ~ r_k^3 / r_{k-1}^2` once two are
/// known, before that the last solve's first contraction; with a safety factor of 10. A correct
/// prediction lets that state's assembly skip the tangent it would not use; the iterates and the
/// converged state are the same either way.
fn converges_next(residuals: &[f64], tol: f64, first_contraction: Option<f64>) -> bool {
    let predicted = match residuals {
        [.., r_prev, r] if *r_prev > 0.0 => r * (r / r_prev) * (r / r_prev),
        [r] => match first_contraction {
            Some(c) => r * c,
            None => return false,
        },
        _ => return false,
    };
    predicted <= 0.1 * tol
}

/// Solve `R(u) = 0` for the free dofs of `u` (constrained dofs already hold their values). On
/// success `ws.r` holds the converged residual (reactions on constrained dofs) and `ws.v`, `ws.a`
/// the rates.
pub fn newton(
    model: &Model,
    ws: &mut Workspace,
    u: &mut [f64],
    kin: Option<&Kinematics>,
    settings: &NewtonSettings,
    at: StepInfo,
) -> Result<NewtonReport> {
    let mask = model.constrained_mask();
    let (c_v, c_a) = kin.map_or((0.0, 0.0), |k| (k.c_v, k.c_a));
    let length = model.length_scale();
    let mut report = NewtonReport::default();
    // Whether this iteration's state is predicted to converge, so that its assembly skips the
    // tangent (the residual is the same either way; a wrong prediction costs one more assembly).
    let mut predicted = false;
    for it in 0..=settings.max_iterations {
        ws.update_rates(u, kin);
        let s = State {
            u,
            v: &ws.v,
            a: &ws.a,
            time: at.time,
            load_factor: at.load_factor,
            c_v,
            c_a,
        };
        model.assemble(&s, &mut ws.r, (!predicted).then_some(&mut ws.k))?;
        let r_free = norm_inf_masked(&ws.r, mask, false);
        if !r_free.is_finite() || ws.r.iter().any(|x| !x.is_finite()) {
            return Err(Error::NonFinite {
                what: "residual".into(),
                step: at.step,
                time: at.time,
                iteration: it,
            });
        }
        if it == 0 {
            report.force_scale = norm_inf_masked(&ws.r, mask, true)
                .max(r_free)
                .max(settings.force_floor);
        } else {
            report.force_scale = report.force_scale.max(norm_inf_masked(&ws.r, mask, true));
        }
        report.residuals.push(r_free);
        let tol = settings.rel_tol * report.force_scale;
        if r_free <= tol {
            if predicted {
                ws.tangents_skipped += 1;
            }
            if let [r0, r1, ..] = report.residuals[..] {
                ws.first_contraction = Some(r1 / r0);
            }
            return Ok(report);
        }
        if it == settings.max_iterations {
            return Err(at.diverged(r_free, tol, it));
        }
        if predicted {
            // The prediction failed: the tangent at this state (the residual it recomputes is
            // the one just checked, to the bit).
            model.assemble(&s, &mut ws.r, Some(&mut ws.k))?;
            ws.tangent_misses += 1;
        }
        predicted = converges_next(&report.residuals, tol, ws.first_contraction);
        let mut du_max = increment(model, ws, None, at, it)?;
        if let Some(max) = settings.max_increment {
            if du_max > max {
                let f = max / du_max;
                ws.du.iter_mut().for_each(|d| *d *= f);
                du_max = max;
            }
        }
        for (x, d) in u.iter_mut().zip(&ws.du) {
            *x += d;
        }
        report.iterations = it + 1;
        if du_max <= settings.increment_tol * length {
            // Round-off level update: evaluate once more so that r, v, a match u.
            ws.update_rates(u, kin);
            let s = State {
                u,
                v: &ws.v,
                a: &ws.a,
                time: at.time,
                load_factor: at.load_factor,
                c_v,
                c_a,
            };
            model.assemble(&s, &mut ws.r, None)?;
            report.residuals.push(norm_inf_masked(&ws.r, mask, false));
            return Ok(report);
        }
    }
    unreachable!("the loop returns")
}

/// Settings of [`pseudo_transient`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PseudoTransientSettings {
    /// Initial pseudo-time step `tau_0` (dimensionless: the shift is `D / tau`, `D` the diagonal
    /// of the elastic reference tangent).
    pub tau_initial: f64,
    /// Largest pseudo-time step (beyond it the iteration is Newton's to round-off).
    pub tau_max: f64,
    /// Most iterations.
    pub max_iterations: usize,
}

impl Default for PseudoTransientSettings {
    fn default() -> Self {
        PseudoTransientSettings {
            tau_initial: 0.1,
            tau_max: 1e12,
            max_iterations: 2000,
        }
    }
}

/// What [`pseudo_transient`] did.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct PseudoTransientReport {
    /// Iterations (shifted tangent solves) done.
    pub iterations: usize,
    /// Shifted solves refused and repeated with a shorter pseudo-time step: the model refused
    /// the state (a section inside the substrate), or the increment was longer than the trust
    /// region `max_increment`.
    pub refused: usize,
    /// `||R_free||_inf` at the end \[N\].
    pub residual: f64,
    /// The pseudo-time step at the end.
    pub tau: f64,
}

/// Static equilibrium `R(u) = 0` by pseudo-transient continuation (Kelley and Keyes, SIAM J.
/// Numer. Anal. 35, 1998; "Psi-tc"), for starts where Newton's method stalls: each iteration
/// solves `(K + D / tau) du = -R` with `D` the diagonal of the elastic reference tangent (so that
/// translations and rotations are shifted in their own units), and the pseudo-time step grows by
/// switched evolution relaxation, `tau_(k+1) = tau_k ||R_(k-1)|| / ||R_k||`, at least doubled
/// while the residual falls (at most 10x per iteration, at least `tau_k / 4`), up to `tau_max`.
/// For small `tau` the iteration follows the relaxation flow `D du/dtau = -R(u)` towards a stable
/// equilibrium, through the region where the tangent is singular or indefinite (a thin pad or a
/// neck zipping onto the substrate), instead of stopping at a local minimum of `||R||` as a
/// trust-region Newton iteration may; as `tau` grows it becomes Newton's method and converges
/// quadratically. No mass, damping or physical time is involved: the result is a static equilibrium
/// to the Newton tolerance of `newton` (`rel_tol` of the force scale at the start). The trust
/// region `max_increment` bounds every increment by shortening the pseudo-time step (never by
/// clipping the increment), and a state the model refuses (a section inside the substrate) is
/// retried from the last one with `tau / 4`.
pub fn pseudo_transient(
    model: &Model,
    ws: &mut Workspace,
    u: &mut [f64],
    newton: &NewtonSettings,
    settings: &PseudoTransientSettings,
    at: StepInfo,
) -> Result<PseudoTransientReport> {
    let mask = model.constrained_mask();
    let pattern = model.pattern();
    let k_el = model.elastic_reference_tangent()?;
    let diag: Vec<(usize, f64)> = (0..model.n_dofs())
        .filter(|&i| !mask[i])
        .map(|i| {
            let p = pattern
                .position(i, i)
                .expect("every dof has a diagonal entry in the pattern");
            (p, k_el[p].abs())
        })
        .collect();
    let mut report = PseudoTransientReport::default();
    let mut tau = settings.tau_initial;
    let mut k_shift = vec![0.0; pattern.nnz()];
    let mut u_old = u.to_vec();
    let mut force_scale = 0.0f64;
    let mut r_prev = f64::NAN;
    let zero = vec![0.0; model.n_dofs()];
    for it in 0..=settings.max_iterations {
        let s = State::at_rest(u, &zero, at.load_factor);
        if let Err(e) = model.assemble(&s, &mut ws.r, Some(&mut ws.k)) {
            // The last increment put the model where it refuses to be: back, and a shorter
            // pseudo-time step (the first state is the caller's and must assemble).
            if it == 0 || tau < 1e-12 * settings.tau_initial {
                return Err(e);
            }
            u.copy_from_slice(&u_old);
            tau *= 0.25;
            report.refused += 1;
            continue;
        }
        let r_free = norm_inf_masked(&ws.r, mask, false);
        if !r_free.is_finite() {
            return Err(Error::NonFinite {
                what: "residual".into(),
                step: at.step,
                time: at.time,
                iteration: it,
            });
        }
        force_scale = force_scale
            .max(norm_inf_masked(&ws.r, mask, true))
            .max(if it == 0 { r_free } else { 0.0 })
            .max(newton.force_floor);
        report.residual = r_free;
        report.tau = tau;
        let tol = newton.rel_tol * force_scale;
        if r_free <= tol {
            return Ok(report);
        }
        if it == settings.max_iterations {
            return Err(at.diverged(r_free, tol, it));
        }
        if r_prev.is_finite() {
            let ratio = r_prev / r_free;
            let growth = if ratio > 1.0 {
                ratio.max(2.0)
            } else {
                ratio.max(0.25)
            };
            tau = (tau * growth.min(10.0)).min(settings.tau_max);
        }
        r_prev = r_free;
        // The shifted solve; an increment longer than the trust region shortens the pseudo-time
        // step instead of being clipped (a clipped increment is no longer the continuation's and
        // can cycle, as the clipped Newton step does).
        for attempt in 0.. {
            k_shift.copy_from_slice(&ws.k);
            for &(p, d) in &diag {
                k_shift[p] += d / tau;
            }
            let du_max = increment(model, ws, Some(&k_shift), at, it)?;
            match newton.max_increment {
                Some(max) if du_max > max && attempt < 60 => {
                    tau *= (0.5 * max / du_max).max(1e-3);
                    report.refused += 1;
                }
                _ => break,
            }
        }
        u_old.copy_from_slice(u);
        for (x, d) in u.iter_mut().zip(&ws.du) {
            *x += d;
        }
        report.iterations = it + 1;
    }
    unreachable!("the loop returns")
}

#[cfg(test)]
mod tests {
    use super::converges_next;

    #[test]
    fn convergence_prediction() {
        let tol = 1e-9;
        // Nothing known yet: no prediction.
        assert!(!converges_next(&[1.0], tol, None));
        // The last solve's first contraction, with the safety factor 10.
        assert!(converges_next(&[1e-3], tol, Some(1e-8)));
        assert!(!converges_next(&[1e-3], tol, Some(1e-6)));
        // Quadratic contraction r^3 / r_prev^2: 1e-4^3 / 1e-2^2 = 1e-8 > 1e-10; 1e-5 -> 1e-11.
        assert!(!converges_next(&[1.0, 1e-2, 1e-4], tol, None));
        assert!(converges_next(&[1.0, 1e-2, 1e-5], tol, None));
    }
}
