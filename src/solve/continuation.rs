//! Arc-length continuation of a displacement-controlled static path through its limit points.
//!
//! **Problem.** One constrained dof `c` (the *control*, e.g. the prescribed vertical displacement of
//! a spatula's shaft end) is treated as an unknown `lambda` \[m\]; the free dofs `u_f` and `lambda`
//! must satisfy the `n_f` equilibrium equations `R_f(u_f, lambda) = 0`. The reaction on the control
//! dof, `P = R_c`, is the force the actuator applies (the pull-off force of a spatula). Plain
//! displacement control (stepping `lambda`) follows `P(lambda)` through load maxima but fails where
//! the path turns back in `lambda` (a *snap-back*, `d lambda / ds = 0`): that is the quasi-static
//! jump-off of paper Sec. 5, which the paper could not follow. The other constrained dofs keep the
//! value of their motion at load factor 1 ([`crate::model::Motion::at_load_factor`]).
//!
//! **Arc length.** The path is parameterised by its length `s` in the metric
//! `ds^2 = sum_translations du_i^2 + psi^2 d lambda^2` (rotation dofs are left out of the metric: they
//! are radians, not metres, as in Newton's trust region; `psi` = [`ContinuationSettings::control_weight`]).
//!
//! **Step** (Riks 1979, Int. J. Solids Struct. 15:529, with the normal-plane corrector of Ramm 1981;
//! Crisfield 1991, *Nonlinear FE analysis of solids and structures* Vol. 1, Sec. 9.3):
//! 1. tangent at the converged point `x_n`: solve `K_ff t_f = -K_fc` (`K_fc = dR_f / d lambda`, the
//!    control's column of the tangent), `t = (t_f, 1) / |(t_f, 1)|`, oriented so that
//!    `t . t_{n-1} > 0` (the path does not reverse; the first step goes towards increasing
//!    `lambda`, or decreasing if [`ContinuationSettings::initial_direction`] is negative);
//! 2. predictor `x = x_n + Delta s t`;
//! 3. corrector: Newton on `R_f = 0` together with the hyperplane `t . W (x - x_pred) = 0` normal to the
//!    tangent, by the bordered solve `du = a + d lambda b`, `K_ff a = -R_f`, `K_ff b = -K_fc`,
//!    `d lambda = -(t_f . W a) / (t_f . W b + psi^2 t_lambda)`. The constraint is linear and holds at
//!    the predictor, so every corrector increment keeps it; a translational trust region (as in
//!    [`fn@super::newton`], [`crate::solve::NewtonSettings::max_increment`]) scales the whole increment,
//!    which also keeps it;
//! 4. step control: a step that converged in at most `easy_iterations` lets `Delta s` grow by
//!    `growth` (up to `max_arc_length`); a failed corrector halves `Delta s`, and below
//!    `min_arc_length` the run ends with [`Error::StepTooSmall`] (its `dt` fields hold arc lengths).
//!
//! Convergence of the corrector is Newton's test of [`mod@super::newton`]:
//! `||R_f||_inf <= rel_tol * max(|P|, ||R_f||_inf at iteration 0, force_floor)`, or a translational
//! increment below `increment_tol` times the model's length scale (round-off level: near `P = 0`
//! the residual of the adhesive spatula stalls at ~3e-19 N, above `rel_tol` times its scale).
//!
//! **Limit points** are data: between consecutive points, a sign change of `t_lambda`
//! ([`LimitKind::ControlTurningPoint`], a snap-back) or of `dP/ds` ([`LimitKind::ReactionExtremum`],
//! e.g. `P_max`) is recorded with its bracketing point indices and located by interpolation (see
//! [`LimitPoint`]), so its accuracy does not rest on the arc-length step alone.

use super::newton::NewtonSettings;
use super::statics::impose_static;
use super::LinearSolver;
use crate::model::{Model, State};
use crate::solve::Control;
use crate::{Error, Result};

/// Continuation settings.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContinuationSettings {
    /// First arc-length increment \[m\].
    pub initial_arc_length: f64,
    /// Smallest arc-length increment before giving up \[m\].
    pub min_arc_length: f64,
    /// Largest arc-length increment \[m\].
    pub max_arc_length: f64,
    /// Weight `psi` of the control displacement in the arc length (1: like any node's translation).
    pub control_weight: f64,
    /// The run ends after this many accepted steps.
    pub max_steps: usize,
    /// A step that converged in at most this many iterations lets the next one grow.
    pub easy_iterations: usize,
    /// Growth factor of the arc length after an easy step (>= 1).
    pub growth: f64,
    /// Sign of the first step's control increment (+1: increasing `lambda`).
    pub initial_direction: f64,
    /// Corrector settings (`max_iterations`, `rel_tol`, `force_floor`, `max_increment`, and
    /// `increment_tol`: an increment below `increment_tol` times the model's length scale also
    /// counts as converged, as in [`fn@super::newton`]).
    pub newton: NewtonSettings,
}

impl Default for ContinuationSettings {
    fn default() -> Self {
        ContinuationSettings {
            initial_arc_length: 1e-9,
            min_arc_length: 1e-15,
            max_arc_length: 1e-8,
            control_weight: 1.0,
            max_steps: 10_000,
            easy_iterations: 4,
            growth: 1.5,
            initial_direction: 1.0,
            newton: NewtonSettings::default(),
        }
    }
}

impl ContinuationSettings {
    /// Check every field; errors name it.
    pub fn validate(&self) -> Result<()> {
        use crate::error::require_positive as pos;
        pos(
            "continuation.initial_arc_length",
            self.initial_arc_length,
            "m",
        )?;
        pos("continuation.min_arc_length", self.min_arc_length, "m")?;
        pos("continuation.max_arc_length", self.max_arc_length, "m")?;
        pos("continuation.control_weight", self.control_weight, "1")?;
        if self.min_arc_length > self.max_arc_length {
            return Err(Error::invalid(
                "continuation.min_arc_length",
                self.min_arc_length,
                format!("must not exceed max_arc_length = {}", self.max_arc_length),
            ));
        }
        if self.growth.is_nan() || self.growth < 1.0 {
            return Err(Error::invalid(
                "continuation.growth",
                self.growth,
                "must be >= 1",
            ));
        }
        if !(self.initial_direction.is_finite() && self.initial_direction != 0.0) {
            return Err(Error::invalid(
                "continuation.initial_direction",
                self.initial_direction,
                "must be a finite non-zero sign",
            ));
        }
        if self.newton.max_iterations == 0 {
            return Err(Error::invalid(
                "continuation.newton.max_iterations",
                0,
                "must be at least 1",
            ));
        }
        pos("continuation.newton.rel_tol", self.newton.rel_tol, "1")?;
        if let Some(m) = self.newton.max_increment {
            pos("continuation.newton.max_increment", m, "m")?;
        }
        Ok(())
    }
}

/// One converged point of the path.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ContinuationPoint {
    /// The control displacement `lambda` \[m\].
    pub control: f64,
    /// The reaction on the control dof, `P = R_c` \[N\].
    pub reaction: f64,
    /// Arc length from the start \[m\].
    pub arc_length: f64,
    /// Control component of the unit tangent, `d lambda / ds` (negative on a snap-back branch).
    pub tangent_control: f64,
    /// Corrector iterations.
    pub iterations: usize,
    /// All dofs at this point.
    pub u: Vec<f64>,
}

/// What kind of limit point lies between two consecutive path points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LimitKind {
    /// `d lambda / ds` changes sign: the path turns back in the control (a snap-back).
    ControlTurningPoint,
    /// `dP/ds` changes sign: a maximum or minimum of the reaction.
    ReactionExtremum,
}

/// A limit point located between path points `before` and `before + 1` (turning point) or
/// `before` and `before + 2` (reaction extremum), refined by interpolation.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LimitPoint {
    /// Its kind.
    pub kind: LimitKind,
    /// Index of the first bracketing path point.
    pub before: usize,
    /// Arc length at the limit point (interpolated) \[m\].
    pub arc_length: f64,
    /// The control there \[m\]: for a turning point the extremum of the cubic Hermite interpolant of
    /// `lambda(s)` through the two bracketing points and their tangents (error `O(ds^4)`); for a
    /// reaction extremum linear in `s`.
    pub control: f64,
    /// The reaction there \[N\]: for a reaction extremum the vertex of the parabola through three
    /// consecutive points (error `O(ds^3)`); for a turning point linear in `s`.
    pub reaction: f64,
}

/// Extremum of the cubic Hermite interpolant on `[0, h]` with values `y0, y1` and slopes `d0, d1`
/// (`d0 d1 < 0`): `(tau, y(tau))`.
fn hermite_extremum(h: f64, y0: f64, y1: f64, d0: f64, d1: f64) -> (f64, f64) {
    // y(tau) = y0 + d0 tau + c2 tau^2 + c3 tau^3.
    let c2 = (3.0 * (y1 - y0) / h - 2.0 * d0 - d1) / h;
    let c3 = (d0 + d1 - 2.0 * (y1 - y0) / h) / (h * h);
    let y = |t: f64| y0 + t * (d0 + t * (c2 + t * c3));
    // y'(tau) = d0 + 2 c2 tau + 3 c3 tau^2 = 0, the root in [0, h].
    let roots = if c3.abs() * h < 1e-12 * c2.abs().max(f64::MIN_POSITIVE) {
        vec![-d0 / (2.0 * c2)]
    } else {
        let disc = (c2 * c2 - 3.0 * c3 * d0).max(0.0).sqrt();
        vec![(-c2 + disc) / (3.0 * c3), (-c2 - disc) / (3.0 * c3)]
    };
    let tau = roots
        .into_iter()
        .find(|t| t.is_finite() && (0.0..=h).contains(t))
        // Round-off: fall back to the linear root of the slope.
        .unwrap_or(h * d0 / (d0 - d1));
    (tau, y(tau))
}

/// Vertex of the parabola through `(s_i, y_i)`, `i = 0, 1, 2`: `(s, y)`.
fn parabola_vertex(s: [f64; 3], y: [f64; 3]) -> (f64, f64) {
    let (h0, h1) = (s[1] - s[0], s[2] - s[1]);
    let (d0, d1) = ((y[1] - y[0]) / h0, (y[2] - y[1]) / h1);
    let a = (d1 - d0) / (h0 + h1); // y = y1 + b (x - s1) + a (x - s1)^2
    let b = d0 + a * h0;
    if a == 0.0 {
        return (s[1], y[1]);
    }
    let x = -b / (2.0 * a);
    (s[1] + x, y[1] + b * x + a * x * x)
}

/// Why a continuation ended (data, not an error).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ContinuationEnd {
    /// `max_steps` accepted steps were done.
    MaxSteps,
    /// The observer stopped the run.
    Observer,
}

/// The traced path.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ContinuationPath {
    /// Converged points, the starting point first.
    pub points: Vec<ContinuationPoint>,
    /// Limit points in path order.
    pub limit_points: Vec<LimitPoint>,
    /// Rejected (cut-back) attempts.
    pub rejected: usize,
    /// Linear solves done (two per corrector iteration, one per tangent).
    pub linear_solves: usize,
    /// Why the run ended.
    pub end: ContinuationEnd,
}

impl ContinuationPath {
    /// The point of largest reaction.
    pub fn max_reaction(&self) -> &ContinuationPoint {
        self.points
            .iter()
            .max_by(|a, b| a.reaction.total_cmp(&b.reaction))
            .expect("a path has its starting point")
    }
}

/// The arc-length state machine over one model.
struct Tracer<'m> {
    model: &'m Model,
    control: usize,
    linear: LinearSolver,
    free: Vec<bool>,
    /// Metric weight per dof: 1 on free translations, 0 elsewhere.
    weight: Vec<f64>,
    psi2: f64,
    r: Vec<f64>,
    k: Vec<f64>,
    solves: usize,
    length: f64,
}

impl Tracer<'_> {
    fn assemble(&mut self, u: &[f64], want_k: bool, iteration: usize) -> Result<()> {
        let z = vec![0.0; u.len()];
        let s = State {
            u,
            v: &z,
            a: &z,
            time: 0.0,
            load_factor: 1.0,
            c_v: 0.0,
            c_a: 0.0,
        };
        let k = want_k.then_some(&mut self.k[..]);
        self.model.assemble(&s, &mut self.r, k)?;
        if self.r.iter().any(|x| !x.is_finite()) {
            return Err(Error::NonFinite {
                what: "continuation residual".into(),
                step: 0,
                time: 0.0,
                iteration,
            });
        }
        Ok(())
    }

    /// Solve `K_ff x = rhs_f` (constrained components zero).
    fn solve(&mut self, rhs: &mut [f64], iteration: usize) -> Result<()> {
        self.solves += 1;
        self.linear
            .solve(&self.k, rhs)
            .map_err(|detail| Error::SingularTangent {
                step: 0,
                time: 0.0,
                iteration,
                detail,
            })
    }

    /// `-K_fc`: minus the control's column of the tangent on the free rows.
    fn minus_control_column(&self) -> Vec<f64> {
        let p = self.model.pattern();
        let (cp, ri) = (p.col_ptr(), p.row_idx());
        let mut b = vec![0.0; self.r.len()];
        for kk in cp[self.control]..cp[self.control + 1] {
            let i = ri[kk];
            if self.free[i] {
                b[i] = -self.k[kk];
            }
        }
        b
    }

    fn dot_w(&self, a: &[f64], b: &[f64]) -> f64 {
        a.iter()
            .zip(b)
            .zip(&self.weight)
            .map(|((x, y), w)| w * x * y)
            .sum()
    }

    fn residual_norm(&self) -> f64 {
        self.r
            .iter()
            .zip(&self.free)
            .filter(|(_, &f)| f)
            .fold(0.0f64, |m, (x, _)| m.max(x.abs()))
    }

    /// Unit tangent `(t_f, t_lambda)` at the converged `u` (K assembled there by the caller).
    fn tangent(&mut self, orient: Option<(&[f64], f64)>, sign0: f64) -> Result<(Vec<f64>, f64)> {
        let mut tf = self.minus_control_column();
        self.solve(&mut tf, 0)?;
        let norm = (self.dot_w(&tf, &tf) + self.psi2).sqrt();
        let mut tl = 1.0 / norm;
        tf.iter_mut().for_each(|x| *x /= norm);
        let flip = match orient {
            Some((pf, pl)) => self.dot_w(&tf, pf) + self.psi2 * tl * pl < 0.0,
            None => tl * sign0 < 0.0,
        };
        if flip {
            tf.iter_mut().for_each(|x| *x = -*x);
            tl = -tl;
        }
        Ok((tf, tl))
    }

    /// One predictor-corrector step of arc length `ds` from the converged `u` with tangent `t`.
    /// Returns the converged `u` (control included) and the iterations.
    fn corrector(
        &mut self,
        u: &[f64],
        t: (&[f64], f64),
        ds: f64,
        settings: &NewtonSettings,
    ) -> Result<(Vec<f64>, usize)> {
        let (tf, tl) = t;
        let c = self.control;
        let mut x: Vec<f64> = u.iter().zip(tf).map(|(a, b)| a + ds * b).collect();
        x[c] = u[c] + ds * tl;
        let mut scale = 0.0f64;
        for it in 0..=settings.max_iterations {
            self.assemble(&x, true, it)?;
            let rf = self.residual_norm();
            scale = scale
                .max(self.r[c].abs())
                .max(if it == 0 { rf } else { 0.0 })
                .max(settings.force_floor);
            if rf <= settings.rel_tol * scale {
                return Ok((x, it));
            }
            if it == settings.max_iterations {
                return Err(Error::NewtonDiverged {
                    step: 0,
                    time: 0.0,
                    load_factor: x[c],
                    residual: rf,
                    tolerance: settings.rel_tol * scale,
                    iterations: it,
                });
            }
            let mut a: Vec<f64> = self.r.iter().map(|v| -v).collect();
            self.solve(&mut a, it)?;
            let mut b = self.minus_control_column();
            self.solve(&mut b, it)?;
            let den = self.dot_w(tf, &b) + self.psi2 * tl;
            let dl = -self.dot_w(tf, &a) / den;
            let mut du: Vec<f64> = a.iter().zip(&b).map(|(a, b)| a + dl * b).collect();
            du[c] = dl;
            if !dl.is_finite() || du.iter().any(|v| !v.is_finite()) {
                return Err(Error::NonFinite {
                    what: "continuation increment".into(),
                    step: 0,
                    time: 0.0,
                    iteration: it,
                });
            }
            let mut m = self.model.max_translation(&du);
            if let Some(max) = settings.max_increment {
                if m > max {
                    du.iter_mut().for_each(|v| *v *= max / m);
                    m = max;
                }
            }
            x.iter_mut().zip(&du).for_each(|(x, d)| *x += d);
            if m <= settings.increment_tol * self.length {
                // Round-off level update (the residual of a large adhesive model cannot reach
                // rel_tol when P is near zero): evaluate once more so that r and K match x.
                self.assemble(&x, true, it + 1)?;
                return Ok((x, it + 1));
            }
        }
        unreachable!("the loop returns")
    }
}

/// Trace the equilibrium path of `model` with `control_dof` (a constrained dof) as the unknown
/// control, starting from the equilibrium `u0` (its control value is `u0[control_dof]`). `observer`
/// sees every converged point (the first included) and may stop the run. See the module docs.
pub fn continuation(
    model: &Model,
    control_dof: usize,
    u0: &[f64],
    settings: &ContinuationSettings,
    observer: &mut dyn FnMut(&ContinuationPoint, &Model) -> Control,
) -> Result<ContinuationPath> {
    settings.validate()?;
    let n = model.n_dofs();
    if u0.len() != n {
        return Err(Error::invalid(
            "continuation.u0",
            u0.len(),
            format!("must have {n} dofs"),
        ));
    }
    let mask = model.constrained_mask().to_vec();
    if control_dof >= n || !mask[control_dof] {
        return Err(Error::invalid(
            "continuation.control_dof",
            control_dof,
            "must be a constrained dof of the model",
        ));
    }
    let linear =
        LinearSolver::new(model.pattern(), &mask).map_err(|detail| Error::SingularTangent {
            step: 0,
            time: 0.0,
            iteration: 0,
            detail,
        })?;
    let free: Vec<bool> = mask.iter().map(|c| !c).collect();
    let weight = (0..n)
        .map(|i| {
            if free[i] && model.is_translation(i) {
                1.0
            } else {
                0.0
            }
        })
        .collect();
    let mut tr = Tracer {
        model,
        control: control_dof,
        linear,
        free,
        weight,
        psi2: settings.control_weight.powi(2),
        r: vec![0.0; n],
        k: vec![0.0; model.pattern().nnz()],
        solves: 0,
        length: model.length_scale(),
    };

    let mut u = u0.to_vec();
    let lambda0 = u[control_dof];
    impose_static(tr.model, &mut u, 1.0);
    u[control_dof] = lambda0;
    // The start is taken as given (an equilibrium, e.g. from `solve_static`): only its tangent
    // is computed.
    tr.assemble(&u, true, 0)?;
    let (mut t, mut tl) = tr.tangent(None, settings.initial_direction)?;
    let mut points = vec![ContinuationPoint {
        control: u[control_dof],
        reaction: tr.r[control_dof],
        arc_length: 0.0,
        tangent_control: tl,
        iterations: 0,
        u: u.clone(),
    }];
    let mut path = ContinuationPath {
        points: Vec::new(),
        limit_points: Vec::new(),
        rejected: 0,
        linear_solves: 0,
        end: ContinuationEnd::MaxSteps,
    };
    if observer(&points[0], tr.model) == Control::Stop {
        path.points = points;
        path.end = ContinuationEnd::Observer;
        path.linear_solves = tr.solves;
        return Ok(path);
    }
    let mut ds = settings.initial_arc_length.min(settings.max_arc_length);
    let mut s = 0.0;
    let mut step = 0;
    while step < settings.max_steps {
        match tr.corrector(&u, (&t, tl), ds, &settings.newton) {
            Ok((x, iterations)) => {
                step += 1;
                s += ds;
                u = x;
                // K is assembled at the converged point by the last corrector iteration.
                let (t1, tl1) = tr.tangent(Some((&t, tl)), settings.initial_direction)?;
                let p = ContinuationPoint {
                    control: u[control_dof],
                    reaction: tr.r[control_dof],
                    arc_length: s,
                    tangent_control: tl1,
                    iterations,
                    u: u.clone(),
                };
                let i = points.len() - 1;
                let prev = &points[i];
                if prev.tangent_control * tl1 < 0.0 {
                    let (tau, control) =
                        hermite_extremum(ds, prev.control, p.control, prev.tangent_control, tl1);
                    let f = tau / ds;
                    path.limit_points.push(LimitPoint {
                        kind: LimitKind::ControlTurningPoint,
                        before: i,
                        arc_length: prev.arc_length + tau,
                        control,
                        reaction: prev.reaction + f * (p.reaction - prev.reaction),
                    });
                }
                if i >= 1 {
                    let q = &points[i - 1];
                    let d0 = prev.reaction - q.reaction;
                    let d1 = p.reaction - prev.reaction;
                    if d0 * d1 < 0.0 {
                        let (sv, reaction) = parabola_vertex(
                            [q.arc_length, prev.arc_length, p.arc_length],
                            [q.reaction, prev.reaction, p.reaction],
                        );
                        let (a, b) = if sv <= prev.arc_length {
                            (q, prev)
                        } else {
                            (prev, &p)
                        };
                        let f = (sv - a.arc_length) / (b.arc_length - a.arc_length);
                        path.limit_points.push(LimitPoint {
                            kind: LimitKind::ReactionExtremum,
                            before: i - 1,
                            arc_length: sv,
                            control: a.control + f * (b.control - a.control),
                            reaction,
                        });
                    }
                }
                t = t1;
                tl = tl1;
                let stop = observer(&p, tr.model) == Control::Stop;
                points.push(p);
                if stop {
                    path.end = ContinuationEnd::Observer;
                    break;
                }
                if iterations <= settings.easy_iterations {
                    ds = (ds * settings.growth).min(settings.max_arc_length);
                }
            }
            Err(e) => match e {
                Error::NewtonDiverged { .. }
                | Error::NonFinite { .. }
                | Error::SingularTangent { .. } => {
                    path.rejected += 1;
                    let residual = match e {
                        Error::NewtonDiverged { residual, .. } => residual,
                        _ => f64::NAN,
                    };
                    ds *= 0.5;
                    if ds < settings.min_arc_length {
                        return Err(Error::StepTooSmall {
                            step: step + 1,
                            time: s,
                            load_factor: u[control_dof],
                            dt: ds,
                            dt_min: settings.min_arc_length,
                            residual,
                            reason: e.to_string(),
                        });
                    }
                }
                other => return Err(other),
            },
        }
    }
    path.points = points;
    path.linear_solves = tr.solves;
    Ok(path)
}
