//! Implicit time integration: Newmark and generalized-alpha, with Newton, adaptive steps and energy
//! bookkeeping. One driver loops; an [`Observer`] listens to every accepted step.
//!
//! **Newmark** (paper Sec. 5, \[23\]): `u1 = u0 + dt v0 + dt^2 [(1/2 - beta) a0 + beta a1]`,
//! `v1 = v0 + dt [(1 - gamma) a0 + gamma a1]`; `beta = 1/4, gamma = 1/2` (average acceleration) is
//! second order and conserves energy exactly for linear undamped systems.
//!
//! **Generalized-alpha** (Chung and Hulbert 1993, J. Appl. Mech. 60:371): the equation of motion is
//! enforced at `t_{n+1-alpha}`, with inertia at `a_{n+1-alpha_m}` and every other effect at
//! `u, v_{n+1-alpha_f}`; for a spectral radius at infinity `rho_inf`:
//! `alpha_m = (2 rho - 1)/(rho + 1)`, `alpha_f = rho/(rho + 1)`, `gamma = 1/2 - alpha_m + alpha_f`,
//! `beta = (1 - alpha_m + alpha_f)^2 / 4`. Newton's unknown is `w = u_{n+1-alpha_f}`; `v` and `a` at
//! the alpha levels are affine in `w`, which is what [`Kinematics`] expresses, so every effect is
//! evaluated through the same [`Effect::assemble`](crate::model::Effect::assemble). `rho_inf = 1` is
//! Newmark's average acceleration.
//!
//! **Step control**: a step whose Newton fails is cut back (halved); a step that converged in few
//! iterations lets the next one grow. Optionally the local error estimate of Zienkiewicz and Xie
//! (1991), `e = dt^2 (beta - 1/6)(a_{n+1} - a_n)`, is held below a displacement tolerance.
//! Requested output times are hit exactly.
//!
//! **Event location** ([`DynamicSettings::event_time_tol`]): effects with discrete events (a seta
//! tip that lets go when its displacement reaches the jump-off, [`crate::seta::tip_law`]) report
//! the events a trial end state would trigger ([`Effect::pending_events`]). A step that would
//! trigger one and is longer than the tolerance is rejected; its end becomes the bound of the
//! event, and the next attempts take half the remaining bracket (an attempt without the event is
//! accepted and moves the bracket's start), until the attempt that triggers it is at most the
//! tolerance long. A bracket can close without the event (the long attempt's integration error put
//! the event earlier than the short steps find it, when the event function approaches zero
//! slowly): the steps then double from the last one until the event is bracketed again or the step
//! size is back. So the last state committed before an event lies within the tolerance of it,
//! whatever the step size, and the force that drops at the event acts for at most the tolerance
//! beyond it; without location it acts to the end of the step in which the event happens, which
//! couples a result such as the seta's `P_max` to the step sequence. Bisection, not a secant on
//! the event function: the trial state that triggers the event is solved with the event's
//! consequence (a released tip carries no force), so the event function is discontinuous there.
//! The cost is about `2 log2(dt / tol)` attempts per event.
//!
//! [`Effect::pending_events`]: crate::model::Effect::pending_events
//!
//! **Wall check** ([`DynamicSettings::min_wall_clearance`], default 0.5): an effect with a repulsive
//! wall (the adhesion line load's Lennard-Jones law) reports the *wall clearance* of a state, its
//! lowest gap at the quadrature points over the zero-traction gap `g0 = 15^(-1/6) r0`
//! ([`Effect::wall_clearance`](crate::model::Effect::wall_clearance)). A converged step whose end
//! state has a clearance below `min(c_min, c_n / 2)` (`c_n` the clearance at the step's start) is
//! rejected and cut back (halved) like a failed solve. Why: Newton converges at the alpha level
//! `w = u_{n+1-alpha_f}`, and the end state `u_{n+1} = (w - alpha_f u_n) / (1 - alpha_f)` is an
//! extrapolation (a factor 1.9 at rho_inf = 0.9); when a peeling pad point swings toward the
//! substrate within one step, that extrapolation can put it deep inside the wall although nothing
//! pushed it there (measured on the spatula: end gaps of 0.026 g0 and 0.22 g0, with repulsive
//! energies of 3e7 and 2 times the work done so far, which the energy balance then shows as error
//! and the next steps turn into kinetic energy). No quasi-static or resolved state of these models
//! is that deep: at `g = g0/2` the half-space repulsion `T = A_H/(2 pi r0^3) [(r0/g)^9/45 -
//! (r0/g)^3/3]` is 1309 times the adhesive peak traction (28 times at 0.75 g0), far above any
//! pressure the pull-off or pressing loads produce (the pressing case of
//! tests/stability/near_contact.rs keeps its lowest gap at 0.98 g0 at 5 nm of indentation). A state that does
//! start below `c_min` (built or pressed there) may still go deeper, by at most half its clearance
//! per step, so the check limits the rate into the wall instead of forbidding it, and resolving
//! the wall's stiffness (which grows like `g^-10`) is left to the cut-back. Steps that stay above
//! `c_min` are untouched, so runs that never approach the wall are bit-for-bit unchanged. A step
//! halved below `dt_min` by the check ends the run with [`Error::StepTooSmall`] and residual 0 (the
//! solve converged; the wall refused it). `None` (scene: 0) switches the check off except for
//! penetration, which the line load always refuses.
//!
//! **Energy**: kinetic `1/2 v^T M v`, strain, adhesion and load potentials from the effects; the work
//! of the imposed motions `W_ext = sum R_i du_i` and the dissipated energy `D = sum dt vbar^T C vbar`
//! accumulate with the trapezoidal rule (exact for Newmark's average acceleration on linear systems).

use super::newton::{newton, Kinematics, NewtonSettings, StepInfo, Workspace};
use crate::model::{EnergyKind, Model, State};
use crate::{Error, Result};

/// The time integrator.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Integrator {
    /// Newmark with parameters beta and gamma (default 1/4, 1/2).
    Newmark {
        /// beta
        beta: f64,
        /// gamma
        gamma: f64,
    },
    /// Generalized-alpha with spectral radius at infinity rho_inf in [0, 1].
    GeneralizedAlpha {
        /// rho_inf
        rho_inf: f64,
    },
}

impl Default for Integrator {
    fn default() -> Self {
        Integrator::Newmark {
            beta: 0.25,
            gamma: 0.5,
        }
    }
}

/// The integrator's coefficients.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coefficients {
    /// beta
    pub beta: f64,
    /// gamma
    pub gamma: f64,
    /// alpha_m
    pub alpha_m: f64,
    /// alpha_f
    pub alpha_f: f64,
}

impl Integrator {
    /// Coefficients (validated).
    pub fn coefficients(&self) -> Result<Coefficients> {
        match *self {
            Integrator::Newmark { beta, gamma } => {
                if !(beta > 0.0 && beta.is_finite()) {
                    return Err(Error::invalid(
                        "integrator.beta",
                        beta,
                        "must be positive (implicit Newmark)",
                    ));
                }
                if !(gamma >= 0.5 && gamma.is_finite()) {
                    return Err(Error::invalid(
                        "integrator.gamma",
                        gamma,
                        "must be >= 1/2 (stability)",
                    ));
                }
                Ok(Coefficients {
                    beta,
                    gamma,
                    alpha_m: 0.0,
                    alpha_f: 0.0,
                })
            }
            Integrator::GeneralizedAlpha { rho_inf } => {
                if !(0.0..=1.0).contains(&rho_inf) {
                    return Err(Error::invalid(
                        "integrator.rho_inf",
                        rho_inf,
                        "must lie in [0, 1]",
                    ));
                }
                let alpha_m = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0);
                let alpha_f = rho_inf / (rho_inf + 1.0);
                let gamma = 0.5 - alpha_m + alpha_f;
                let beta = 0.25 * (1.0 - alpha_m + alpha_f).powi(2);
                Ok(Coefficients {
                    beta,
                    gamma,
                    alpha_m,
                    alpha_f,
                })
            }
        }
    }
}

/// Default [`DynamicSettings::min_wall_clearance`]: half the zero-traction gap (module docs).
pub const DEFAULT_MIN_WALL_CLEARANCE: f64 = 0.5;

/// The state of the event location of the module docs, shared by the planar and the 3-D rod's
/// integrators: the bracket's end while an event is being located, or the restart step after a
/// bracket closed without it.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct EventLocator {
    /// While an event is being located: the earliest step end known to trigger it [s].
    bound: Option<f64>,
    /// After a bracket closed without the event: the largest next step, doubling [s].
    restart: Option<f64>,
}

impl EventLocator {
    /// The step to attempt from `time`, at most `dt`, with tolerance `tol`: half the bracket, or
    /// all of it once within `tol`; the restart step after a bracket closed without the event.
    pub(crate) fn limit(&self, time: f64, dt: f64, tol: f64) -> f64 {
        if let Some(bound) = self.bound {
            let gap = bound - time;
            dt.min(if gap <= tol * (1.0 + 1e-9) {
                gap
            } else {
                0.5 * gap
            })
        } else if let Some(restart) = self.restart {
            dt.min(restart)
        } else {
            dt
        }
    }

    /// Should an attempt of size `dt` ending at `t_end` with `events` pending be rejected? If so,
    /// its end becomes the bracket's.
    pub(crate) fn reject(&mut self, events: usize, dt: f64, t_end: f64, tol: f64) -> bool {
        let reject = events > 0 && dt > tol * (1.0 + 1e-9);
        if reject {
            self.bound = Some(t_end);
        }
        reject
    }

    /// After an accepted step of size `dt` ending at `time` that triggered `events`; `nominal`
    /// is the integrator's own next step, where the restart ends.
    pub(crate) fn accepted(&mut self, events: usize, time: f64, dt: f64, nominal: f64) {
        if events > 0 {
            *self = EventLocator::default();
        } else if let Some(bound) = self.bound {
            if time >= bound {
                // The bracket closed without the event: the long attempt that triggered it ran
                // ahead of the short steps' solution. Approach it again with steps doubling
                // from this one.
                self.bound = None;
                self.restart = Some(2.0 * dt);
            }
        } else if let Some(restart) = self.restart {
            if dt >= restart * (1.0 - 1e-9) {
                self.restart = Some(2.0 * restart).filter(|&r| r < nominal);
            }
        }
    }
}

/// Time-stepping settings.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DynamicSettings {
    /// The integrator.
    pub integrator: Integrator,
    /// First step size \[s\].
    pub dt_initial: f64,
    /// Largest step size \[s\].
    pub dt_max: f64,
    /// Smallest step size before giving up \[s\].
    pub dt_min: f64,
    /// A step that converged in at most this many iterations lets the next one grow.
    pub easy_iterations: usize,
    /// Growth factor of the step size after an easy step.
    pub growth: f64,
    /// Optional local error tolerance on displacements \[m\] (Zienkiewicz-Xie estimate).
    pub displacement_tol: Option<f64>,
    /// Smallest wall clearance an accepted step may end at (lowest gap over the zero-traction gap
    /// g0, [`Effect::wall_clearance`](crate::model::Effect::wall_clearance)); a step starting
    /// below it may at most halve the clearance. `None` switches the check off. Default 0.5.
    pub min_wall_clearance: Option<f64>,
    /// Optional energy-creation check: a step whose energy balance rises by more than this
    /// fraction of the energy in play is rejected and cut back (module docs). Only meaningful when
    /// every effect is conservative or accounted (not with the neglected moment or a rate-dependent
    /// tip law), so off by default.
    pub max_energy_gain: Option<f64>,
    /// Optional event location in time \[s\]: a step whose end state would trigger a discrete event
    /// ([`Effect::pending_events`](crate::model::Effect::pending_events), e.g. a seta tip letting
    /// go) is retried, bisecting the interval between the step's start and the earliest end known
    /// to trigger it, until the step that triggers it is at most this long; the state committed
    /// before that step then lies within this time of the event (module docs). `None` (default):
    /// events happen wherever a step ends.
    #[serde(default)]
    pub event_time_tol: Option<f64>,
    /// Optional budget of accepted steps: [`Dynamics::run`] stops after this many with
    /// [`Termination::StepBudget`] (a bound on the cost of a run whose valid settings would make
    /// it endless, e.g. a tiny constant step). Default none.
    pub max_steps: Option<usize>,
    /// Newton settings.
    pub newton: NewtonSettings,
}

impl Default for DynamicSettings {
    fn default() -> Self {
        DynamicSettings {
            integrator: Integrator::default(),
            dt_initial: 1e-10,
            dt_max: 1e-9,
            dt_min: 1e-16,
            easy_iterations: 4,
            growth: 1.5,
            displacement_tol: None,
            min_wall_clearance: Some(DEFAULT_MIN_WALL_CLEARANCE),
            max_energy_gain: None,
            event_time_tol: None,
            max_steps: None,
            newton: NewtonSettings::default(),
        }
    }
}

/// Energies at one instant \[J\].
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct Energies {
    /// Kinetic energy.
    pub kinetic: f64,
    /// Elastic strain energy.
    pub strain: f64,
    /// Adhesion potential.
    pub adhesion: f64,
    /// Potential of dead loads.
    pub load_potential: f64,
    /// Energy dissipated by damping since the start.
    pub dissipated: f64,
    /// Work done by the imposed motions since the start.
    pub external_work: f64,
}

impl Energies {
    /// `kinetic + strain + adhesion + load_potential + dissipated - external_work`: constant in an
    /// exact integration (its change is the balance error).
    pub fn balance(&self) -> f64 {
        self.kinetic + self.strain + self.adhesion + self.load_potential + self.dissipated
            - self.external_work
    }

    /// The mechanical energy `kinetic + strain + adhesion + load_potential`.
    pub fn mechanical(&self) -> f64 {
        self.kinetic + self.strain + self.adhesion + self.load_potential
    }
}

/// One accepted time step, as the observer sees it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StepRecord {
    /// Step number (1-based).
    pub step: usize,
    /// Time at the end of the step \[s\].
    pub time: f64,
    /// Step size \[s\].
    pub dt: f64,
    /// Newton iterations of the accepted attempt.
    pub iterations: usize,
    /// Attempts rejected before this one was accepted.
    pub rejected: usize,
    /// Energies at the end of the step.
    pub energies: Energies,
}

/// What the observer wants after a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Control {
    /// Go on.
    Continue,
    /// Stop the run here (a normal end, recorded as such).
    Stop,
}

/// Listens to the driver: called with the initial state and after every accepted step.
pub trait Observer {
    /// Called once with the initial state (step 0).
    fn initial(&mut self, _model: &Model, _u: &[f64], _reactions: &[f64]) {}
    /// Called after each accepted step with the state and the reactions at its end (the
    /// residual on the constrained dofs, zero on the free ones).
    fn step(
        &mut self,
        record: &StepRecord,
        model: &Model,
        u: &[f64],
        v: &[f64],
        reactions: &[f64],
    ) -> Control;
}

/// Why a run ended (data, not an error).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Termination {
    /// Reached the end time.
    EndTime,
    /// The observer stopped the run.
    Observer,
    /// The budget of accepted steps ([`DynamicSettings::max_steps`]) ran out before the end time.
    StepBudget,
}

/// Statistics of a run.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RunStats {
    /// Why it ended.
    pub termination: Termination,
    /// Accepted steps.
    pub steps: usize,
    /// Rejected attempts.
    pub rejected: usize,
    /// Of the rejected attempts, those whose converged end state lay too deep in a repulsive wall
    /// ([`DynamicSettings::min_wall_clearance`]).
    pub wall_rejected: usize,
    /// Of the rejected attempts, those that created too much energy
    /// ([`DynamicSettings::max_energy_gain`]).
    pub energy_rejected: usize,
    /// Of the rejected attempts, those that would have triggered a discrete event in a step
    /// longer than [`DynamicSettings::event_time_tol`] (the bisection of the event's time).
    pub event_rejected: usize,
    /// Discrete events triggered by accepted steps (with `event_time_tol`: each located in time).
    pub events: usize,
    /// Newton iterations in accepted steps.
    pub newton_iterations: usize,
    /// Newton iterations spent in rejected attempts.
    pub wasted_iterations: usize,
    /// Assemblies repeated because a Newton iteration's predicted convergence did not come
    /// ([`Workspace::tangent_misses`]: work only, results do not depend on it).
    pub tangent_misses: usize,
    /// Assemblies that skipped the tangent on a predicted convergence that came
    /// ([`Workspace::tangents_skipped`]).
    pub tangents_skipped: usize,
    /// Smallest and largest accepted step \[s\].
    pub dt_range: (f64, f64),
    /// Energies at the end.
    pub energies: Energies,
    /// Largest |balance - initial balance| seen \[J\].
    pub max_balance_error: f64,
    /// Final time \[s\].
    pub time: f64,
}

/// Buffers of one step, allocated once per run (no allocation per attempt or accepted step).
#[derive(Debug, Default)]
struct StepBuffers {
    /// Predictor values at `w0 = u_n`: `a*`, `v*`, and their alpha-level blends `a0`, `v0`.
    a_star: Vec<f64>,
    v_star: Vec<f64>,
    a0: Vec<f64>,
    v0: Vec<f64>,
    /// Newton's unknown `w = u_{n+1-alpha_f}`.
    w: Vec<f64>,
    /// The converged but not yet accepted end-of-step state.
    u1: Vec<f64>,
    v1: Vec<f64>,
    a1: Vec<f64>,
    /// Reactions at the end of the step.
    r1: Vec<f64>,
    /// Mean velocity of the step.
    vbar: Vec<f64>,
    /// All zeros.
    zero: Vec<f64>,
}

impl StepBuffers {
    fn new(n: usize) -> Self {
        let z = || vec![0.0; n];
        StepBuffers {
            a_star: z(),
            v_star: z(),
            a0: z(),
            v0: z(),
            w: z(),
            u1: z(),
            v1: z(),
            a1: z(),
            r1: z(),
            vbar: z(),
            zero: z(),
        }
    }
}

/// The state of a dynamic run, advanced step by step.
pub struct Dynamics<'m> {
    model: &'m mut Model,
    settings: DynamicSettings,
    coef: Coefficients,
    ws: Workspace,
    buf: StepBuffers,
    /// Displacements at the current time.
    pub u: Vec<f64>,
    /// Velocities.
    pub v: Vec<f64>,
    /// Accelerations.
    pub a: Vec<f64>,
    /// Reactions at the current time: the residual on the constrained dofs, zero on the free ones.
    pub reactions: Vec<f64>,
    /// Current time \[s\].
    pub time: f64,
    dt: f64,
    /// Wall clearance of the current state (`+infinity` without a wall).
    clearance: f64,
    /// The energy in play so far: the largest `K + U + |W_adh| + |V| ` and `|W_ext|` [J].
    energy_scale: f64,
    energies: Energies,
    initial_balance: f64,
    /// Event location (module docs).
    events: EventLocator,
    stats: RunStats,
}

impl<'m> Dynamics<'m> {
    /// Start from `u0` (e.g. a static equilibrium) at rest at `t = 0`. The initial acceleration is
    /// solved from the equation of motion with the imposed accelerations.
    pub fn new(model: &'m mut Model, u0: Vec<f64>, settings: DynamicSettings) -> Result<Self> {
        let coef = settings.integrator.coefficients()?;
        crate::error::require_positive("dynamics.dt_initial", settings.dt_initial, "s")?;
        crate::error::require_positive("dynamics.dt_max", settings.dt_max, "s")?;
        crate::error::require_positive("dynamics.dt_min", settings.dt_min, "s")?;
        if let Some(c) = settings.min_wall_clearance {
            if !(c.is_finite() && (0.0..1.0).contains(&c)) {
                return Err(Error::invalid(
                    "dynamics.min_wall_clearance",
                    c,
                    "must lie in [0, 1) (a fraction of the zero-traction gap)",
                ));
            }
        }
        if let Some(g) = settings.max_energy_gain {
            crate::error::require_positive("dynamics.max_energy_gain", g, "-")?;
        }
        if let Some(tol) = settings.event_time_tol {
            crate::error::require_positive("dynamics.event_time_tol", tol, "s")?;
        }
        if settings.growth.is_nan() || settings.growth < 1.0 {
            return Err(Error::invalid(
                "dynamics.growth",
                settings.growth,
                "must be >= 1",
            ));
        }
        let n = model.n_dofs();
        if u0.len() != n {
            return Err(Error::invalid(
                "initial state",
                u0.len(),
                format!("must have {n} dofs"),
            ));
        }
        let ws = Workspace::new(model)?;
        let mut d = Dynamics {
            coef,
            ws,
            buf: StepBuffers::new(n),
            u: u0,
            v: vec![0.0; n],
            a: vec![0.0; n],
            reactions: vec![0.0; n],
            time: 0.0,
            dt: settings.dt_initial.min(settings.dt_max),
            clearance: f64::INFINITY,
            energy_scale: 0.0,
            events: EventLocator::default(),
            settings,
            energies: Energies::default(),
            initial_balance: 0.0,
            stats: RunStats {
                termination: Termination::EndTime,
                steps: 0,
                rejected: 0,
                wall_rejected: 0,
                energy_rejected: 0,
                event_rejected: 0,
                events: 0,
                newton_iterations: 0,
                wasted_iterations: 0,
                tangent_misses: 0,
                tangents_skipped: 0,
                dt_range: (f64::INFINITY, 0.0),
                energies: Energies::default(),
                max_balance_error: 0.0,
                time: 0.0,
            },
            model,
        };
        d.impose(0.0);
        for c in d.model.constraints() {
            let (_, v, a) = c.motion.at_time(0.0);
            d.v[c.dof] = v;
            d.a[c.dof] = a;
        }
        d.initial_acceleration()?;
        d.clearance = wall_clearance(d.model, &d.u);
        d.energies = d.stored_energies(&d.u, &d.v);
        d.initial_balance = d.energies.balance();
        d.energy_scale = energy_in_play(&d.energies);
        Ok(d)
    }

    fn impose(&mut self, t: f64) {
        for c in self.model.constraints() {
            self.u[c.dof] = c.motion.at_time(t).0;
        }
    }

    /// Solve `M a0 = -R(u0, v0, a=0)` on the free dofs (linear in `a`): one Newton step in `a`.
    fn initial_acceleration(&mut self) -> Result<()> {
        let n = self.model.n_dofs();
        let zero = vec![0.0; n];
        let mut a = self.a.clone();
        // Residual with a = imposed accelerations on constrained dofs only.
        for (i, &c) in self.model.constrained_mask().iter().enumerate() {
            if !c {
                a[i] = 0.0;
            }
        }
        let s = State {
            u: &self.u,
            v: &self.v,
            a: &a,
            time: 0.0,
            load_factor: 1.0,
            c_v: 0.0,
            c_a: 0.0,
        };
        let mut r = vec![0.0; n];
        self.model.assemble(&s, &mut r, None)?;
        if let Some(m) = self.model.mass_values() {
            let mut rhs: Vec<f64> = r.iter().map(|x| -x).collect();
            self.ws
                .linear
                .solve(&m, &mut rhs)
                .map_err(|detail| Error::SingularTangent {
                    step: 0,
                    time: 0.0,
                    iteration: 0,
                    detail,
                })?;
            for (i, &c) in self.model.constrained_mask().iter().enumerate() {
                if !c {
                    a[i] = rhs[i];
                }
            }
        }
        self.a = a;
        let s = State {
            u: &self.u,
            v: &self.v,
            a: &self.a,
            time: 0.0,
            load_factor: 1.0,
            c_v: 0.0,
            c_a: 0.0,
        };
        let mask = self.model.constrained_mask();
        self.model
            .assemble_all_keep_rows(&s, mask, &mut self.reactions)?;
        let _ = zero;
        Ok(())
    }

    fn stored_energies(&self, u: &[f64], v: &[f64]) -> Energies {
        let s = State {
            u,
            v,
            a: &self.buf.zero,
            time: self.time,
            load_factor: 1.0,
            c_v: 0.0,
            c_a: 0.0,
        };
        let e = self.model.energies(&s);
        let get = |k| e.get(&k).copied().unwrap_or(0.0);
        Energies {
            kinetic: get(EnergyKind::Kinetic),
            strain: get(EnergyKind::Strain),
            adhesion: get(EnergyKind::Adhesion),
            load_potential: get(EnergyKind::LoadPotential),
            dissipated: self.energies.dissipated,
            external_work: self.energies.external_work,
        }
    }

    /// The model being integrated.
    pub fn model(&self) -> &Model {
        self.model
    }

    /// The energies now.
    pub fn energies(&self) -> Energies {
        self.energies
    }

    /// The step size the next step will try.
    pub fn next_dt(&self) -> f64 {
        self.dt
    }

    /// Attempt one step of size `dt` from the current state; on success the new state is in
    /// `buf.u1, buf.v1, buf.a1` (not committed) and the Newton iterations are returned, with the end
    /// state's wall clearance if it is too deep in the wall (the step must then be cut back).
    fn attempt(&mut self, dt: f64, step: usize) -> Result<(usize, Option<f64>)> {
        let Coefficients {
            beta,
            gamma,
            alpha_m,
            alpha_f,
        } = self.coef;
        let n = self.u.len();
        let t1 = self.time + dt;
        let b = &mut self.buf;
        // Values at w0 = u_n (i.e. u_{n+1} = u_n).
        for i in 0..n {
            b.a_star[i] = (-dt * self.v[i] - dt * dt * (0.5 - beta) * self.a[i]) / (beta * dt * dt);
            b.v_star[i] = self.v[i] + dt * ((1.0 - gamma) * self.a[i] + gamma * b.a_star[i]);
            b.a0[i] = (1.0 - alpha_m) * b.a_star[i] + alpha_m * self.a[i];
            b.v0[i] = (1.0 - alpha_f) * b.v_star[i] + alpha_f * self.v[i];
        }
        let c_a = (1.0 - alpha_m) / ((1.0 - alpha_f) * beta * dt * dt);
        let c_v = gamma / (beta * dt);
        // Predictor: constant-acceleration guess for u_{n+1}, then w = (1-af) u1 + af un.
        for i in 0..n {
            let u1 = self.u[i] + dt * self.v[i] + 0.5 * dt * dt * self.a[i];
            b.w[i] = (1.0 - alpha_f) * u1 + alpha_f * self.u[i];
        }
        for c in self.model.constraints() {
            let u1 = c.motion.at_time(t1).0;
            b.w[c.dof] = (1.0 - alpha_f) * u1 + alpha_f * self.u[c.dof];
        }
        let prescribed_rates = self.settings.event_time_tol.is_some();
        if prescribed_rates {
            // With event location the step size changes by orders of magnitude within a few
            // steps, and the Newmark recursion of a prescribed dof's rates amplifies the
            // difference between v_n and the motion's velocity by 1/(beta dt) at each change
            // (measured on the seta at 1 m/s: the reaction, which carries M a of the pulled dofs,
            // rang at +-60 N after the releases). So prescribed dofs take their motion's own
            // velocity, and the acceleration that Newmark's velocity update gives from it,
            // a1 = (v1 - v0 - dt (1 - gamma) a0) / (gamma dt): bounded by the motion's mean
            // acceleration over the step, with errors in a0 decaying by -(1 - gamma)/gamma. (The
            // motion's exact acceleration instead steps where the velocity ramp ends, and that
            // step rang in the reaction at the Nyquist frequency, measured at 1 m/s, 80 nm steps.)
            // Newton sees them through v0, a0 of its kinematics at the fixed w. Runs without
            // event location keep the recursion, which their reviewed results were computed with
            // (at smoothly varying steps the two agree to the scheme's order).
            for c in self.model.constraints() {
                let i = c.dof;
                let v1 = c.motion.at_time(t1).1;
                let a1 = (v1 - self.v[i] - dt * (1.0 - gamma) * self.a[i]) / (gamma * dt);
                let d = b.w[i] - self.u[i];
                b.v0[i] = (1.0 - alpha_f) * v1 + alpha_f * self.v[i] - c_v * d;
                b.a0[i] = (1.0 - alpha_m) * a1 + alpha_m * self.a[i] - c_a * d;
            }
        }
        let kin = Kinematics {
            u0: &self.u,
            v0: &b.v0,
            a0: &b.a0,
            c_v,
            c_a,
        };
        let at = StepInfo {
            step,
            time: t1 - alpha_f * dt,
            load_factor: 1.0,
        };
        let report = newton(
            self.model,
            &mut self.ws,
            &mut b.w,
            Some(&kin),
            &self.settings.newton,
            at,
        )?;
        for i in 0..n {
            b.u1[i] = (b.w[i] - alpha_f * self.u[i]) / (1.0 - alpha_f);
            b.a1[i] = (b.u1[i] - self.u[i] - dt * self.v[i] - dt * dt * (0.5 - beta) * self.a[i])
                / (beta * dt * dt);
            b.v1[i] = self.v[i] + dt * ((1.0 - gamma) * self.a[i] + gamma * b.a1[i]);
        }
        if prescribed_rates {
            // the prescribed rates Newton was given (above)
            for c in self.model.constraints() {
                let (i, v1) = (c.dof, c.motion.at_time(t1).1);
                b.v1[i] = v1;
                b.a1[i] = (v1 - self.v[i] - dt * (1.0 - gamma) * self.a[i]) / (gamma * dt);
            }
        }
        if b.u1
            .iter()
            .chain(&b.v1)
            .chain(&b.a1)
            .any(|x| !x.is_finite())
        {
            return Err(Error::NonFinite {
                what: "state".into(),
                step,
                time: t1,
                iteration: report.iterations,
            });
        }
        // The wall check (module docs): the end state is extrapolated from the alpha level and
        // can land deep in the repulsive wall although the alpha-level solve converged.
        if let Some(c_min) = self.settings.min_wall_clearance {
            let c1 = wall_clearance(self.model, &b.u1);
            if c1 < c_min.min(0.5 * self.clearance) {
                return Ok((report.iterations, Some(c1)));
            }
        }
        // Reactions at t_{n+1} from the end-of-step state: the residual's constrained rows (the
        // free rows are zero). With alpha_f > 0 that state is extrapolated from the converged
        // alpha-level state and can be inadmissible (a pad point through the substrate) although
        // the solve converged: the attempt is then rejected and the step cut back like a failed
        // solve. The wall check above has refused such states when it is on, so only the elements
        // at constrained dofs are assembled (`Model::assemble_rows`); without it, all of them, for
        // the effects' own admissibility checks.
        let s = State {
            u: &b.u1,
            v: &b.v1,
            a: &b.a1,
            time: t1,
            load_factor: 1.0,
            c_v: 0.0,
            c_a: 0.0,
        };
        let mask = self.model.constrained_mask();
        if self.settings.min_wall_clearance.is_some() {
            self.model.assemble_rows(&s, mask, &mut b.r1)?;
        } else {
            self.model.assemble_all_keep_rows(&s, mask, &mut b.r1)?;
        }
        Ok((report.iterations, None))
    }

    /// Advance by one accepted step, not beyond `t_limit`. Returns the record.
    pub fn step(&mut self, t_limit: f64) -> Result<StepRecord> {
        let step = self.stats.steps + 1;
        let mut rejected = 0;
        loop {
            let mut dt = self.dt.min(self.settings.dt_max);
            let remaining = t_limit - self.time;
            if remaining <= dt * (1.0 + 1e-9) {
                dt = remaining;
            } else if remaining < 2.0 * dt {
                dt = 0.5 * remaining; // avoid a sliver step before the limit
            }
            if let Some(tol) = self.settings.event_time_tol {
                dt = self.events.limit(self.time, dt, tol);
            }
            match self.attempt(dt, step) {
                Ok((iterations, Some(_too_deep))) => {
                    rejected += 1;
                    self.stats.rejected += 1;
                    self.stats.wall_rejected += 1;
                    self.stats.wasted_iterations += iterations;
                    let new_dt = 0.5 * dt;
                    if new_dt < self.settings.dt_min {
                        return Err(Error::StepTooSmall {
                            step,
                            time: self.time,
                            load_factor: 1.0,
                            dt: new_dt,
                            dt_min: self.settings.dt_min,
                            residual: 0.0,
                            reason: "its converged state lay deeper in the repulsive wall than \
                                     min_wall_clearance allows"
                                .into(),
                        });
                    }
                    self.dt = new_dt;
                }
                Ok((iterations, None)) => {
                    // Optional accuracy control.
                    let mut factor = if iterations <= self.settings.easy_iterations {
                        self.settings.growth
                    } else {
                        1.0
                    };
                    if let Some(tol) = self.settings.displacement_tol {
                        let c = dt * dt * (self.coef.beta - 1.0 / 6.0).abs();
                        let mask = self.model.constrained_mask();
                        let a1 = &self.buf.a1;
                        let e = (0..a1.len())
                            .filter(|&i| !mask[i] && self.model.is_translation(i))
                            .fold(0.0f64, |m, i| m.max(c * (a1[i] - self.a[i]).abs()));
                        let eta = e / tol;
                        if eta > 1.0 && dt > self.settings.dt_min * 2.0 {
                            self.dt = (dt * (0.9 / eta.cbrt()).max(0.2)).max(self.settings.dt_min);
                            rejected += 1;
                            self.stats.rejected += 1;
                            self.stats.wasted_iterations += iterations;
                            continue;
                        }
                        factor = factor.min((0.9 / eta.max(1e-12).cbrt()).max(1.0));
                    }
                    if let Some(tol) = self.settings.max_energy_gain {
                        let (w_ext, dissipated) = self.increments(dt);
                        let mut e = self.stored_energies(&self.buf.u1, &self.buf.v1);
                        e.external_work += w_ext;
                        e.dissipated += dissipated;
                        let gain = e.balance() - self.energies.balance();
                        let scale = self.energy_scale.max(energy_in_play(&e));
                        if gain > tol * scale && dt > 2.0 * self.settings.dt_min {
                            rejected += 1;
                            self.stats.rejected += 1;
                            self.stats.energy_rejected += 1;
                            self.stats.wasted_iterations += iterations;
                            self.dt = 0.5 * dt;
                            continue;
                        }
                    }
                    // Event location (module docs): a step that would trigger an event is
                    // retried shorter until it is at most event_time_tol long.
                    let events = self.model.pending_events(&State {
                        u: &self.buf.u1,
                        v: &self.buf.v1,
                        a: &self.buf.a1,
                        time: self.time + dt,
                        load_factor: 1.0,
                        c_v: 0.0,
                        c_a: 0.0,
                    });
                    if let Some(tol) = self.settings.event_time_tol {
                        if self.events.reject(events, dt, self.time + dt, tol) {
                            rejected += 1;
                            self.stats.rejected += 1;
                            self.stats.event_rejected += 1;
                            self.stats.wasted_iterations += iterations;
                            continue;
                        }
                    }
                    self.accept(dt)?;
                    self.stats.events += events;
                    self.events.accepted(events, self.time, dt, self.dt);
                    self.stats.steps = step;
                    self.stats.newton_iterations += iterations;
                    self.stats.tangent_misses = self.ws.tangent_misses;
                    self.stats.tangents_skipped = self.ws.tangents_skipped;
                    self.stats.dt_range.0 = self.stats.dt_range.0.min(dt);
                    self.stats.dt_range.1 = self.stats.dt_range.1.max(dt);
                    // Only grow from a full-size step (not from a step clipped to an output time).
                    if dt >= self.dt * (1.0 - 1e-9) {
                        self.dt = (self.dt * factor).min(self.settings.dt_max);
                    }
                    return Ok(StepRecord {
                        step,
                        time: self.time,
                        dt,
                        iterations,
                        rejected,
                        energies: self.energies,
                    });
                }
                Err(e) => {
                    let failed_iterations = match &e {
                        Error::NewtonDiverged { iterations, .. } => *iterations,
                        _ => 0,
                    };
                    match e {
                        Error::NewtonDiverged { .. }
                        | Error::NonFinite { .. }
                        | Error::SingularTangent { .. } => {}
                        other => return Err(other),
                    }
                    rejected += 1;
                    self.stats.rejected += 1;
                    self.stats.wasted_iterations += failed_iterations;
                    let residual = match &e {
                        Error::NewtonDiverged { residual, .. } => *residual,
                        _ => f64::NAN,
                    };
                    let new_dt = 0.5 * dt;
                    if new_dt < self.settings.dt_min {
                        return Err(Error::StepTooSmall {
                            step,
                            time: self.time,
                            load_factor: 1.0,
                            dt: new_dt,
                            dt_min: self.settings.dt_min,
                            residual,
                            reason: e.to_string(),
                        });
                    }
                    self.dt = new_dt;
                }
            }
        }
    }

    /// The external work of the imposed motions (trapezoid) and the energy dissipated at the mean
    /// velocity over the attempted step of size `dt` [J].
    fn increments(&mut self, dt: f64) -> (f64, f64) {
        // The reactions at t_{n+1} are in `buf.r1` (computed by `attempt`).
        let t1 = self.time + dt;
        let b = &mut self.buf;
        // External work of imposed motions (trapezoid) and dissipation at the mean velocity.
        let mut w_ext = 0.0;
        for c in self.model.constraints() {
            let du = b.u1[c.dof] - self.u[c.dof];
            w_ext += 0.5 * (self.reactions[c.dof] + b.r1[c.dof]) * du;
        }
        for ((m, a), b1) in b.vbar.iter_mut().zip(&self.v).zip(&b.v1) {
            *m = 0.5 * (a + b1);
        }
        let dissipated = {
            let s = State {
                u: &b.u1,
                v: &b.vbar,
                a: &b.zero,
                time: t1,
                load_factor: 1.0,
                c_v: 0.0,
                c_a: 0.0,
            };
            dt * self.model.dissipation_power(&s)
        };
        (w_ext, dissipated)
    }

    /// Commit the attempted state in `buf.u1, buf.v1, buf.a1`.
    fn accept(&mut self, dt: f64) -> Result<()> {
        let t1 = self.time + dt;
        let (w_ext, dissipated) = self.increments(dt);
        let b = &mut self.buf;
        self.energies.external_work += w_ext;
        self.energies.dissipated += dissipated;
        self.time = t1;
        std::mem::swap(&mut self.u, &mut b.u1);
        std::mem::swap(&mut self.v, &mut b.v1);
        std::mem::swap(&mut self.a, &mut b.a1);
        std::mem::swap(&mut self.reactions, &mut b.r1);
        let s = State {
            u: &self.u,
            v: &self.v,
            a: &self.a,
            time: self.time,
            load_factor: 1.0,
            c_v: 0.0,
            c_a: 0.0,
        };
        self.model.commit(&s);
        if self.settings.min_wall_clearance.is_some() {
            self.clearance = wall_clearance(self.model, &self.u);
        }
        let e = self.stored_energies(&self.u, &self.v);
        self.energies = e;
        self.energy_scale = self.energy_scale.max(energy_in_play(&e));
        let err = (e.balance() - self.initial_balance).abs();
        self.stats.max_balance_error = self.stats.max_balance_error.max(err);
        Ok(())
    }

    /// Run until `t_end`, landing exactly on every time in `output_times` (sorted), calling the
    /// observer after every accepted step. Returns the statistics.
    pub fn run(
        &mut self,
        t_end: f64,
        output_times: &[f64],
        observer: &mut dyn Observer,
    ) -> Result<RunStats> {
        observer.initial(self.model, &self.u, &self.reactions);
        let t0 = self.time;
        let mut next_output = output_times
            .iter()
            .copied()
            .filter(move |&t| t > t0)
            .peekable();
        let mut termination = Termination::EndTime;
        while self.time < t_end * (1.0 - 1e-12) {
            while next_output
                .peek()
                .is_some_and(|&t| t <= self.time * (1.0 + 1e-12))
            {
                next_output.next();
            }
            let limit = next_output.peek().copied().unwrap_or(t_end).min(t_end);
            let record = self.step(limit)?;
            if observer.step(&record, self.model, &self.u, &self.v, &self.reactions)
                == Control::Stop
            {
                termination = Termination::Observer;
                break;
            }
            if self
                .settings
                .max_steps
                .is_some_and(|m| self.stats.steps >= m)
                && self.time < t_end * (1.0 - 1e-12)
            {
                termination = Termination::StepBudget;
                break;
            }
        }
        self.stats.termination = termination;
        self.stats.energies = self.energies;
        self.stats.time = self.time;
        Ok(self.stats.clone())
    }

    /// Statistics so far.
    pub fn stats(&self) -> &RunStats {
        &self.stats
    }
}

/// The lowest [`Effect::wall_clearance`](crate::model::Effect::wall_clearance) of the model's
/// effects at `u` (`+infinity` if none has a wall).
fn wall_clearance(model: &Model, u: &[f64]) -> f64 {
    model
        .effects()
        .iter()
        .filter_map(|e| e.wall_clearance(u))
        .fold(f64::INFINITY, f64::min)
}

/// The energy in play at one instant: `max(K + U + |W_adh| + |V|, |W_ext|)` [J], the scale of
/// [`DynamicSettings::max_energy_gain`].
fn energy_in_play(e: &Energies) -> f64 {
    (e.kinetic + e.strain.abs() + e.adhesion.abs() + e.load_potential.abs())
        .max(e.external_work.abs())
}
