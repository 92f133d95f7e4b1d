//! Dynamics of 3-D rods on the rotation group: the spatial Newmark scheme of Simo and Vu-Quoc
//! (1988), Rayleigh-type damping, an energy ledger, adaptive steps, and the linear modal analysis.
//!
//! # Why Simo-Vu-Quoc Newmark and not Lie-group generalized-alpha
//! The element ([`super::element`]) is written in the spatial incremental rotation
//! `Lambda <- exp(hat(theta)) Lambda`, and Simo and Vu-Quoc's (1988) scheme is the Newmark scheme
//! in exactly that parametrisation, so the Newton unknowns, the internal force and its tangent are
//! those of the statics. With `beta = 1/4, gamma = 1/2` it is the trapezoidal rule on the
//! rotation group, second order, without numerical dissipation, and (Simo and Wong 1991;
//! Ibrahimbegovic and Mikdad 1998) it conserves neither energy nor angular momentum exactly: the
//! free-flight tests measure both drifts and their order. The Lie-group generalized-alpha scheme
//! of Bruls and Cardona (2010) would add controllable high-frequency dissipation, which the free
//! flight and the frequency checks do not want; it is not implemented.
//!
//! # The update (Simo and Vu-Quoc 1988, spatial form)
//! Per node, with step `h`, translations `x`, velocities `v`, accelerations `xdd` and the
//! *spatial* angular velocity `w` (`dLambda/dt = hat(w) Lambda`) and acceleration `a`:
//!
//! ```text
//! x_{n+1}   = x_n + u,                     Lambda_{n+1} = exp(hat(theta)) Lambda_n
//! xdd_{n+1} = (u - h v_n - h^2 (1/2 - beta) xdd_n) / (beta h^2)
//! v_{n+1}   = v_n + h [(1 - gamma) xdd_n + gamma xdd_{n+1}]
//! a~        = (theta - h w_n - h^2 (1/2 - beta) a_n) / (beta h^2)
//! w~        = w_n + h [(1 - gamma) a_n + gamma a~]
//! a_{n+1}   = exp(hat(theta)) a~,          w_{n+1} = exp(hat(theta)) w~
//! ```
//!
//! The spatial vectors of step `n` are convected by the incremental rotation before they are
//! combined with those of step `n+1`. Writing `Theta = Lambda_n^T theta`, `W = Lambda^T w`,
//! `A = Lambda^T a` shows that this is the Newmark scheme on the *material* vectors,
//! `Lambda_{n+1} = Lambda_n exp(hat(Theta))`, `Theta = h W_n + h^2 [(1/2 - beta) A_n + beta
//! A_{n+1}]`, `W_{n+1} = W_n + h [(1 - gamma) A_n + gamma A_{n+1}]`, the material form discussed
//! by Simo and Wong (1991) and Ibrahimbegovic and Mikdad (1998): the two forms are one scheme. `theta` is
//! recovered in each Newton iteration as `log(Lambda_{n+1} Lambda_n^T)` (so a step must turn a
//! node by less than pi).
//!
//! # Inertia (consistent, with the gyroscopic term)
//! The kinetic energy is `T = 1/2 int (rho A |v_h|^2 + w_h . j w_h) dS` with `v_h = sum N_I v_I`,
//! `w_h = sum N_I w_I` and `j = Lambda J_rho Lambda^T` at the section rotation `Lambda` of the
//! Crisfield-Jelenic interpolation ([`super::element`]), `J_rho = diag(rho (I2 + I3), rho I2,
//! rho I3)`. The inertial force conjugate to the nodal increments `(u_I, theta_I)` is that of
//! Simo and Vu-Quoc (1988), who interpolate the nodal spatial angular velocities and accelerations
//! with the shape functions, here combined with the section rotation of the objective
//! interpolation (Jelenic and Crisfield 1999 treat the dynamics of that element; their inertia
//! terms are not reproduced here)
//!
//! ```text
//! f_u,I = int N_I rho A xdd_h dS,     f_t,I = int N_I [ j a_h + w_h x (j w_h) ] dS
//! ```
//!
//! `w x (j w)` is the gyroscopic term (`d(j w)/dt = j a + w x j w` for a section turning with
//! `w`, since `dj/dt = hat(w) j - j hat(w)`).
//!
//! **A property not in the texts**: the spin of the interpolated section rotation `omega_h`
//! (`dLambda/dt = hat(omega_h) Lambda`) equals `w_h` only to first order in the element's relative
//! nodal rotations (exactly for a rigid rotation of the element). With `T` as above,
//! `dT/dt - sum_I (f_u,I . v_I + f_t,I . w_I) = int w_h . ((omega_h - w_h) x j w_h) dS`, and
//! `d/dt int (phi_h x rho A v_h + j w_h) dS - sum_I (x_I x f_u,I + f_t,I) = int [(omega_h - w_h)
//! x j w_h - j ((omega_h - w_h) x w_h)] dS`: the semi-discrete system conserves energy and angular
//! momentum exactly only where `omega_h = w_h`, so in a rigid or uniformly spinning motion, and
//! otherwise up to terms of the size of the relative rotations within an element times `|w|^2`,
//! which converge to zero with the mesh. The tumbling test measures what this leaves.
//!
//! # Linearisation (derived here)
//! A Newton correction `(du, dtheta)` acts as `x_{n+1} += du`, `Lambda_{n+1} <- exp(hat(dtheta))
//! Lambda_{n+1}`. From `exp(hat(theta + d theta)) = exp(hat(dtheta)) exp(hat(theta))` and the
//! tangent operator of [`super::rotation`], `d theta = T(theta)^-T dtheta`; with `exp(hat(theta))
//! T(theta)^-T = T(theta)^-1` (T and exp commute, `T^T = exp(hat(theta)) T`):
//!
//! ```text
//! d xdd = du / (beta h^2),                    d v = gamma / (beta h) du
//! d a   = [T(theta)^-1 / (beta h^2) - hat(a_{n+1})] dtheta
//! d w   = [gamma / (beta h) T(theta)^-1 - hat(w_{n+1})] dtheta
//! ```
//!
//! (the `hat` terms are the convection by the perturbed incremental rotation). The tangent of
//! `f_t` adds, with `b_h = a_h (+ alpha_m w_h)`, `d(j b + w x j w) = j d b + [hat(w) j - hat(j w)]
//! d w + (d j) b + w x (d j) w`, where `d j` is the change of `j` with all nodal rotations through
//! the Crisfield-Jelenic interpolation, which is taken exactly by forward differentiation
//! ([`super::jet`]); the tangent is unsymmetric (the gyroscopic and convective terms). It is
//! checked against central differences in `tests/rod3d_dynamics.rs`.
//!
//! # Damping ("Rayleigh", objective form)
//! `C = alpha_m M + beta_k K` applied to the spatial velocities as a constant matrix would damp
//! rigid rotations of a deformed rod. Instead:
//! - mass-proportional: `alpha_m` times the momentum density, `f_u,I += alpha_m int N_I rho A v_h`,
//!   `f_t,I += alpha_m int N_I j w_h` (i.e. `alpha_m M(Lambda) (v, w)`), power `2 alpha_m T`;
//! - stiffness-proportional: a Kelvin-Voigt law on the material strain rates, `f = beta_k int
//!   B^T C B qdot dS` with `B` the derivative of the strains `(Gamma, K)` along the nodal
//!   increments and `qdot = (v_I, w_I)`, power `beta_k int eps_dot . C eps_dot dS >= 0`. At the
//!   reference state `int B^T C B = K_0`, so this is `beta_k K_0 qdot` there; it vanishes for every
//!   rigid motion. Its tangent includes `dB`, from the strains' second derivatives with the
//!   multiplicative-update correction `-1/2 hat(B_I)` on each node's rotation block (as for the
//!   internal force, [`super::element`]).
//!
//! The damped modal ratio of mode `n` is then `zeta_n = alpha_m / (2 omega_n) + beta_k omega_n /
//! 2` for small vibrations about the reference state (Rayleigh).
//!
//! # Energy ledger
//! `E = T + U + D - W_ext` is constant in an exact solution: `T` kinetic (above, translational and
//! rotational), `U` strain energy, `D` the dissipated energy and `W_ext` the work of the nodal
//! loads, both accumulated as the work of the mean of the step's end forces on the step's
//! increments,
//!
//! ```text
//! W_ext += 1/2 (f_n + f_{n+1}) . u + 1/2 (m_n + m_{n+1}) . theta
//! D     += 1/2 (d_n + d_{n+1}) . (u, theta),     d = damping forces (both parts)
//! ```
//!
//! For a linear system the trapezoidal Newmark satisfies exactly `Delta(T + U) = -1/2 (d_n +
//! d_{n+1}) . h vbar + W` (its discrete energy identity, `h vbar = u`), so there the ledger closes
//! to round-off; the dissipated power's trapezoid `h/2 (P_n + P_{n+1})` would not (it differs by
//! `h/4 Delta v . C Delta v`, relative `(omega h)^2 / 4`). For dead forces `W_ext` is exact;
//! otherwise, and for the nonlinear rod, the ledger is second order. Any change of `E` is the
//! scheme's error.
//!
//! # Step control
//! Newton starts from the constant-velocity predictor `u = h v_n`, `theta = h w_n` (the
//! constant-acceleration one, `+ h^2/2 a_n`, failed in the spinning-rod test at 50 steps a
//! revolution: the accelerations of the axial modes that such a step does not resolve alternate in
//! sign under the trapezoidal rule, and extrapolating with them put Newton 1e3 times the converged
//! force scale away, where it wandered into a spurious root and the energy jumped by 3e3).
//! Fixed steps (a step whose Newton iteration fails is halved, and the step doubles back to the
//! set size after each success), or adaptive: a failure halves the step (down to `dt_min`); with
//! [`Dyn3Settings::error_tol`] the local error estimate of Zienkiewicz and Xie (1991), `e = h^2
//! |beta - 1/6| |xdd_{n+1} - xdd_n|` for translations and the same in the *material* angular
//! accelerations `A = Lambda^T a` for rotations, is held below `(tol_x, tol_theta)`, with the step
//! changed by `0.9 (tol / e)^(1/3)` (at most 1.5 up, 0.2 down), as the planar
//! [`crate::solve::dynamics`].
//!
//! # Newton iteration
//! - **The residual before the tangent.** Every iteration after the first evaluates the residual
//!   alone (the element's closed-form force over `f64`, the residual the full evaluation gives
//!   to round-off, [`super::element`]) and builds the tangent only if that residual has not
//!   converged: the last evaluation of a step, which only confirms convergence, builds none.
//!   Predicting convergence from the contraction instead, as the planar integrator does, does
//!   not pay here: measured on the 3-D seta at 1 m/s, 1656 of 1857 predictions missed
//!   (the 3-D iteration contracts more slowly than quadratically, 2.8 iterations a step), each
//!   miss assembling the tangent once more; a residual-only evaluation costs a fraction of a
//!   tangent's. Measured on the seta's first 8 um at 0.1 m/s (650 steps, 1061 iterations, the
//!   same states to the bit; the element's force and tangent then both from its jets): 6.5 s
//!   before, 5.3 s after.
//! - **A stalled iteration is given up** ([`Dyn3Settings::stall_iterations`], default 3): once
//!   the residual has not reached a new minimum for three iterations, from the fourth on (the
//!   predictor's residual not counted), while that minimum is still above 100 tolerances, the
//!   attempt fails at once and the step is halved, as after `max_iterations`. Why: a seta tip
//!   near its jump-off sits on a kink of its law (the force held past the jump-off, [`crate::seta::tip_law::JumpOffRate::Located`]), where Newton
//!   cycles at about 1e-5 of the force scale without converging. Measured on the 3-D seta at
//!   0.1 m/s with `max_iterations = 30` and no stall test: 220 attempts ran all 30 iterations
//!   before the step was halved, 6743 iterations in all against the 4940 of the accepted steps.
//!   Of the 3048 attempts that converged, one went more than three iterations without a new
//!   minimum (it converged at its 17th); the test stops all 220 failing ones, on average at
//!   their 7th iteration. With it the same run spends 1706 iterations in rejected attempts
//!   (P_max 0.05 % and u_jump 0.002 % away, within the run-to-run spread of which tip of a
//!   mirror pair lets go first) and takes 38 s instead of 58 s; at 1 m/s, 1433 instead of 3646
//!   and 53 s instead of 67 s (run side by side). The floor of 100 tolerances: on the tree
//!   meshed twice as finely at 10 nm steps the residual's round-off floor lies at 1-1.6
//!   tolerances, and iterations that wander there converge by luck or by their increment; the
//!   test without the floor gave up on them, and that run took 7971 steps instead of 4165. The
//!   cycling at a release lies 1e4-1e8 tolerances up.
//!
//! # Prescribed motions, extra effects, reactions ([`Extras3`])
//! A prescribed dof (a fixed translational dof, [`Prescribed3`]) takes its initial value plus
//! the motion's value at the step's end time in the predictor and keeps it through Newton; its
//! velocity and acceleration follow from the Newmark update like every other dof's (they start
//! at the motion's values). The residual of the converged step on a fixed dof is the force its
//! support applies to the structure, inertia and damping included ([`Rod3Dynamics::reaction`]);
//! the pulled end's vertical reaction is a seta's pull-off force.
//!
//! **Effects on translational dofs.** Any [`crate::model::Effect`] of the planar library that
//! couples only translational dofs (`6 I + c`, `c < 3`, checked) can act on a 3-D rod: it is
//! evaluated on a [`crate::model::State`] whose translational entries are the additive
//! displacements `u = x - X`, velocities and accelerations, with the integrator's `c_v = gamma /
//! (beta h)`, `c_a = 1 / (beta h^2)`, which are exact for translations (`x` is updated
//! additively, so the Newton increment is `du`). Rotations have no additive displacement (the
//! rotational entries of `u` are zero; `v`, `a` hold the spatial `w`, `a`), so effects that
//! would read them are refused. The effects' forces enter the residual and their tangent the
//! Newton matrix; their `commit` runs on every accepted step (a tip law's detachments), so a
//! rejected step leaves their history untouched. The ledger books the work the structure does
//! against them (`effect_work`) and the supports' work on the prescribed dofs
//! (`support_work`), by the trapezoid of the step's end forces on its increments as for the loads.
//!
//! **Linear solver.** The dense LU suits the small verification models; a seta of several
//! hundred dofs uses [`crate::solve::LinearSolver`] (banded after reverse Cuthill-McKee when the
//! band is narrow, else faer's sparse LU with its supernodal factorisation forced,
//! [`crate::solve::LinearBackend::AutoSupernodal`]: a node's six dofs are coupled in every element
//! block, so the columns group into dense supernodes; on the 3-D seta's 822 dofs the pull-off
//! took 0.54x the time of faer's own choice, the simplicial LU, with the supernodal LU run
//! sequentially) on the pattern of the elements and effects ([`Extras3::sparse`]).
//!
//! # Modal analysis
//! [`modes`]: `K phi = omega^2 M phi` with `K` the symmetric part of the static tangent and `M`
//! the element mass ([`Rod3Element::mass`]) at a given state (stress free or in equilibrium),
//! supported dofs removed; reduced with the Cholesky factor of `K` when it is positive definite
//! (the lowest modes are then the largest eigenvalues of `L^-1 M L^-T`, accurate to round-off
//! relative to themselves), else with that of `M`; nalgebra's symmetric eigensolver.
//!
//! Sources: J. C. Simo and L. Vu-Quoc, On the dynamics in space of rods undergoing large motions
//! -- a geometrically exact approach, Comput. Methods Appl. Mech. Engrg. 66 (1988) 125-161;
//! J. C. Simo and K. K. Wong, Unconditionally stable algorithms for rigid body dynamics that
//! exactly preserve energy and momentum, Int. J. Numer. Meth. Engng 31 (1991) 19-52;
//! A. Ibrahimbegovic and M. Al Mikdad, Finite rotations in dynamics of beams and implicit
//! time-stepping schemes, Int. J. Numer. Meth. Engng 41 (1998) 781-814; O. Bruls and A. Cardona,
//! On the use of Lie group time integrators in multibody dynamics, J. Comput. Nonlinear Dynam. 5
//! (2010) 031002; G. Jelenic and M. A. Crisfield, Geometrically exact 3D beam theory:
//! implementation of a strain-invariant finite element for statics and dynamics, Comput. Methods
//! Appl. Mech. Engrg. 171 (1999) 141-171; O. C. Zienkiewicz and Y. M. Xie, A simple error
//! estimator and adaptive time stepping procedure for dynamic analysis, Earthquake Engng Struct.
//! Dyn. 20 (1991) 871-887.

use super::element::{InertiaLinearisation, Rod3Element, MAX_DOFS, MAX_NODES, NODE_DOFS};
use super::rotation::{exp_map, log_map, skew, tangent_inv};
use super::statics::{element_dofs, gather, newton_increment, Rod3Model, Rod3State, Tangent3};
use crate::model::{Effect, MatrixSink, Motion, Pattern, State};
use crate::solve::dynamics::EventLocator;
use crate::solve::{LinearBackend, LinearSolver};
use crate::{Error, Result};
use nalgebra::{DMatrix, DVector, Matrix3, UnitQuaternion, Vector3};
use std::cell::RefCell;

/// The stall test of [`Dyn3Settings::stall_iterations`] applies while the smallest residual of
/// the attempt is above this many tolerances: an iteration that stagnates at its round-off floor
/// near the tolerance keeps trying (module docs, "Newton iteration").
const STALL_ABOVE_TOLERANCE: f64 = 100.0;

/// Settings of [`Rod3Dynamics`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dyn3Settings {
    /// Newmark beta (1/4: trapezoidal).
    pub beta: f64,
    /// Newmark gamma (1/2: no numerical dissipation).
    pub gamma: f64,
    /// First (or fixed) step \[s\].
    pub dt: f64,
    /// Smallest step before giving up \[s\].
    pub dt_min: f64,
    /// Largest step \[s\].
    pub dt_max: f64,
    /// Local error tolerances `(translation [m], rotation [rad])`; `None`: fixed steps (halved
    /// only when Newton fails).
    pub error_tol: Option<(f64, f64)>,
    /// Mass-proportional damping `alpha_m` [1/s].
    pub alpha_m: f64,
    /// Stiffness-proportional damping `beta_k` \[s\].
    pub beta_k: f64,
    /// The form of the stiffness-proportional damping.
    pub stiffness_damping: StiffnessDamping,
    /// Newton iterations per attempt.
    pub max_iterations: usize,
    /// Give an attempt up (and halve the step, as after `max_iterations`) once its residual has
    /// not reached a new minimum for this many iterations, from the fourth iteration on (the
    /// predictor's residual, iteration 0, not counted), while that minimum is still above 100
    /// tolerances; `None`: only `max_iterations` ends an attempt. Default 3 (module docs,
    /// "Newton iteration").
    pub stall_iterations: Option<usize>,
    /// Relative residual tolerance (of the largest of the internal, inertial and external forces
    /// and [`Self::force_floor`]).
    pub rel_tol: f64,
    /// A force scale below which the residual's scale is not taken \[N\] (default 0): a model
    /// whose forces all but vanish (a released seta ringing down) would otherwise ask Newton for
    /// a residual below its round-off.
    pub force_floor: f64,
    /// Increment tolerance (times the model size for translations; radians).
    pub increment_tol: f64,
    /// Optional event location in time \[s\], as
    /// [`DynamicSettings::event_time_tol`](crate::solve::DynamicSettings::event_time_tol) of the
    /// planar integrator (same bisection, same restart; there the module docs): events are those
    /// of the extra effects ([`Extras3::effects`]). With it, prescribed dofs take their motion's
    /// velocity and the acceleration Newmark's velocity update gives from it.
    pub event_time_tol: Option<f64>,
}

impl Default for Dyn3Settings {
    fn default() -> Self {
        Dyn3Settings {
            beta: 0.25,
            gamma: 0.5,
            dt: 1e-3,
            dt_min: 1e-12,
            dt_max: f64::INFINITY,
            error_tol: None,
            alpha_m: 0.0,
            beta_k: 0.0,
            stiffness_damping: StiffnessDamping::StrainRate,
            max_iterations: 25,
            stall_iterations: Some(3),
            rel_tol: 1e-11,
            force_floor: 0.0,
            increment_tol: 1e-14,
            event_time_tol: None,
        }
    }
}

/// The form of the stiffness-proportional damping (module docs, "Damping").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum StiffnessDamping {
    /// Kelvin-Voigt on the material strain rates: objective (no force in a rigid motion).
    #[default]
    StrainRate,
    /// The paper's Rayleigh form `C = beta_k K_el,0` (Sec. 4) with `K_el,0` the elastic tangent
    /// of the reference state, applied to the nodal velocities and spatial angular velocities:
    /// a constant matrix, as the planar rod's, and not objective (it resists rigid rotations), which
    /// suits a structure held at a clamp such as the seta and costs a matrix-vector product.
    ReferenceTangent,
}

/// The energy ledger \[J\] (module docs).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Ledger3 {
    /// Kinetic energy (translational + rotational).
    pub kinetic: f64,
    /// Rotational part of the kinetic energy.
    pub kinetic_rotational: f64,
    /// Strain energy.
    pub strain: f64,
    /// Work of the nodal loads since the start.
    pub external_work: f64,
    /// Energy dissipated by damping since the start.
    pub dissipated: f64,
    /// Work of the supports' reactions on the prescribed dofs since the start
    /// ([`Extras3::prescribed`]).
    pub support_work: f64,
    /// Work the structure has done against the extra effects' forces since the start
    /// ([`Extras3::effects`]: e.g. the energy taken up by a tip law's spatulae).
    pub effect_work: f64,
}

impl Ledger3 {
    /// `T + U + D + W_eff - W_ext - W_sup` (constant in an exact solution).
    pub fn balance(&self) -> f64 {
        self.kinetic + self.strain + self.dissipated + self.effect_work
            - self.external_work
            - self.support_work
    }
}

/// A translational dof moved as prescribed: its value is its initial value plus `motion` at the
/// time ([`Motion::at_time`]); the dof must be fixed in the model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prescribed3 {
    /// Global dof `6 I + c`, `c < 3`.
    pub dof: usize,
    /// The motion relative to the initial value.
    pub motion: Motion,
}

/// What a [`Rod3Dynamics`] run adds to its model (all optional).
#[derive(Default)]
pub struct Extras3<'m> {
    /// The load factor of the model's loads as a function of time (`None`: 1).
    pub load_factor: Option<Box<dyn Fn(f64) -> f64 + 'm>>,
    /// Prescribed motions of fixed translational dofs (e.g. the pulled end of a seta).
    pub prescribed: Vec<Prescribed3>,
    /// Extra effects on *translational* dofs only, evaluated on the translational view of the
    /// state (module docs, "Effects on translational dofs"): e.g. the spatula tip law of a seta.
    pub effects: Vec<Box<dyn Effect>>,
    /// Solve Newton's systems with the sparse (or banded) LU of [`LinearSolver`] on the
    /// assembled pattern instead of the dense LU (for models of more than a few hundred dofs).
    pub sparse: bool,
}

/// Nodal velocities and accelerations (spatial) of a 3-D rod.
#[derive(Debug, Clone, PartialEq)]
pub struct Rates3 {
    /// Velocities [m/s].
    pub v: Vec<Vector3<f64>>,
    /// Accelerations [m/s^2].
    pub xdd: Vec<Vector3<f64>>,
    /// Spatial angular velocities [rad/s].
    pub w: Vec<Vector3<f64>>,
    /// Spatial angular accelerations [rad/s^2].
    pub a: Vec<Vector3<f64>>,
}

impl Rates3 {
    /// All zero for `n` nodes.
    pub fn zeros(n: usize) -> Self {
        let z = vec![Vector3::zeros(); n];
        Rates3 {
            v: z.clone(),
            xdd: z.clone(),
            w: z.clone(),
            a: z,
        }
    }
}

/// `(d a / d theta, d w / d theta)` of one node (module docs, "Linearisation").
pub type NodeLinearisation = (Matrix3<f64>, Matrix3<f64>);

/// The end-of-step kinematics of the Newmark update from `(s0, r0)` to the configuration `s1`
/// (module docs), and the per-node linearisation matrices.
pub fn newmark_rates(
    s0: &Rod3State,
    r0: &Rates3,
    s1: &Rod3State,
    h: f64,
    beta: f64,
    gamma: f64,
) -> (Rates3, Vec<NodeLinearisation>) {
    let n = s0.x.len();
    let mut r = Rates3::zeros(n);
    let mut lin = Vec::with_capacity(n);
    let bh2 = beta * h * h;
    for i in 0..n {
        let u = s1.x[i] - s0.x[i];
        r.xdd[i] = (u - h * r0.v[i] - h * h * (0.5 - beta) * r0.xdd[i]) / bh2;
        r.v[i] = r0.v[i] + h * ((1.0 - gamma) * r0.xdd[i] + gamma * r.xdd[i]);
        let inc = s1.q[i] * s0.q[i].inverse();
        let theta = log_map(&inc);
        let at = (theta - h * r0.w[i] - h * h * (0.5 - beta) * r0.a[i]) / bh2;
        let wt = r0.w[i] + h * ((1.0 - gamma) * r0.a[i] + gamma * at);
        r.a[i] = inc * at;
        r.w[i] = inc * wt;
        let ti = tangent_inv(&theta);
        let da = ti / bh2 - skew(&r.a[i]);
        let dw = ti * (gamma / (beta * h)) - skew(&r.w[i]);
        lin.push((da, dw));
    }
    (r, lin)
}

/// Dynamic forces of a model: inertia, damping and their tangent, assembled (6 per node).
pub struct DynamicForces {
    /// Inertial force (with mass-proportional damping).
    pub inertia: Vec<f64>,
    /// Stiffness-proportional damping force.
    pub damping: Vec<f64>,
    /// All damping forces (mass- and stiffness-proportional), for the ledger.
    pub dissipative: Vec<f64>,
    /// Dissipated power at the state \[W\].
    pub power: f64,
    /// Tangent of inertia + damping (if asked).
    pub tangent: Option<DMatrix<f64>>,
}

fn pick(e: &Rod3Element, v: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
    e.nodes().iter().map(|&i| v[i]).collect()
}

/// The inertial and damping forces at state `s` with rates `r`, and, with `lin = Some((c_a,
/// c_v, per-node (d_a, d_w)))`, their tangent in the Newton increments.
pub fn dynamic_forces(
    model: &Rod3Model,
    s: &Rod3State,
    r: &Rates3,
    alpha_m: f64,
    beta_k: f64,
    lin: Option<(f64, f64, &[NodeLinearisation])>,
) -> DynamicForces {
    let nd = NODE_DOFS * model.n_nodes();
    let mut k = lin.map(|_| DMatrix::zeros(nd, nd));
    let mut out = dynamic_forces_into(
        model,
        s,
        r,
        alpha_m,
        beta_k,
        lin.zip(k.as_mut().map(|k| k as &mut dyn Tangent3)),
    );
    out.tangent = k;
    out
}

/// [`dynamic_forces`] with the tangent (for the linearisation `lin`) added to `target`
/// (`DynamicForces::tangent` is `None`).
#[allow(clippy::type_complexity)]
pub fn dynamic_forces_into(
    model: &Rod3Model,
    s: &Rod3State,
    r: &Rates3,
    alpha_m: f64,
    beta_k: f64,
    lin: Option<((f64, f64, &[NodeLinearisation]), &mut (dyn Tangent3 + '_))>,
) -> DynamicForces {
    let nd = NODE_DOFS * model.n_nodes();
    let (lin, mut target) = match lin {
        Some((l, t)) => (Some(l), Some(t)),
        None => (None, None),
    };
    let mut out = DynamicForces {
        inertia: vec![0.0; nd],
        damping: vec![0.0; nd],
        dissipative: vec![0.0; nd],
        power: 0.0,
        tangent: None,
    };
    let mut fe = [0.0; MAX_DOFS];
    let mut ke = vec![0.0; MAX_DOFS * MAX_DOFS];
    for e in &model.elements {
        let n = e.n_dofs();
        let dofs = element_dofs(e);
        let (x, q) = gather(e, s);
        let (v, xdd, w, a) = (pick(e, &r.v), pick(e, &r.xdd), pick(e, &r.w), pick(e, &r.a));
        let el = lin.map(|(c_a, c_v, m)| {
            let mut d_a = [Matrix3::zeros(); MAX_NODES];
            let mut d_w = [Matrix3::zeros(); MAX_NODES];
            for (k, &i) in e.nodes().iter().enumerate() {
                d_a[k] = m[i].0;
                d_w[k] = m[i].1;
            }
            InertiaLinearisation { c_a, c_v, d_a, d_w }
        });
        e.inertial_force(
            &q,
            &v,
            &xdd,
            &w,
            &a,
            alpha_m,
            &mut fe[..n],
            el.as_ref().map(|l| (&mut ke[..n * n], l)),
        );
        for (k, &d) in dofs.iter().enumerate() {
            out.inertia[d] += fe[k];
        }
        if let Some(t) = target.as_deref_mut() {
            t.add_block(&dofs, &ke[..n * n]);
        }
        if alpha_m != 0.0 {
            out.power += 2.0 * alpha_m * e.kinetic_energy(&q, &v, &w);
            // alpha_m (int N rho A v_h, int N j w_h): the inertial force of the accelerations
            // alpha_m (v, w) without angular velocity
            let av: Vec<_> = v.iter().map(|x| alpha_m * x).collect();
            let aw: Vec<_> = w.iter().map(|x| alpha_m * x).collect();
            let zero = vec![Vector3::zeros(); v.len()];
            e.inertial_force(&q, &zero, &av, &zero, &aw, 0.0, &mut fe[..n], None);
            for (k, &d) in dofs.iter().enumerate() {
                out.dissipative[d] += fe[k];
            }
        }
        if beta_k != 0.0 {
            out.power += e.strain_rate_damping(
                &x,
                &q,
                &v,
                &w,
                beta_k,
                &mut fe[..n],
                el.as_ref().map(|l| (&mut ke[..n * n], l)),
            );
            for (k, &d) in dofs.iter().enumerate() {
                out.damping[d] += fe[k];
                out.dissipative[d] += fe[k];
            }
            if let Some(t) = target.as_deref_mut() {
                t.add_block(&dofs, &ke[..n * n]);
            }
        }
    }
    out
}

/// Kinetic energy `(total, rotational)` \[J\] of the model at `s` with rates `r`.
pub fn kinetic_energy(model: &Rod3Model, s: &Rod3State, r: &Rates3) -> (f64, f64) {
    let z = vec![Vector3::zeros(); model.n_nodes()];
    let (mut t, mut tr) = (0.0, 0.0);
    for e in &model.elements {
        let (_, q) = gather(e, s);
        let (v, w) = (pick(e, &r.v), pick(e, &r.w));
        t += e.kinetic_energy(&q, &v, &w);
        tr += e.kinetic_energy(&q, &pick(e, &z), &w);
    }
    (t, tr)
}

/// Linear momentum, angular momentum about the origin, and the mass centre of the model.
pub fn momentum(
    model: &Rod3Model,
    s: &Rod3State,
    r: &Rates3,
) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let z = vec![Vector3::zeros(); model.n_nodes()];
    let (mut p, mut l, mut xc, mut mass) =
        (Vector3::zeros(), Vector3::zeros(), Vector3::zeros(), 0.0);
    // mass and first moment S = int rho A phi from the momenta of unit velocity fields:
    // int phi x rho A e_x = S x e_x = (0, S_z, -S_y), S x e_y = (-S_z, 0, S_x)
    let ex = vec![Vector3::new(1.0, 0.0, 0.0); model.n_nodes()];
    let ey = vec![Vector3::new(0.0, 1.0, 0.0); model.n_nodes()];
    for e in &model.elements {
        let (x, q) = gather(e, s);
        let (pe, le) = e.momentum(&x, &q, &pick(e, &r.v), &pick(e, &r.w));
        p += pe;
        l += le;
        let (m1, lx) = e.momentum(&x, &q, &pick(e, &ex), &pick(e, &z));
        let (_, ly) = e.momentum(&x, &q, &pick(e, &ey), &pick(e, &z));
        mass += m1.x;
        xc += Vector3::new(ly.z, -lx.z, lx.y);
    }
    (p, l, xc / mass)
}

/// The external nodal loads at load factor `lambda` (6 per node, spatial): the statics' own
/// load assembly ([`Rod3Model`]), without its tangent.
fn external(model: &Rod3Model, s: &Rod3State, lambda: f64) -> Vec<f64> {
    let mut f = vec![0.0; NODE_DOFS * model.n_nodes()];
    model.external(s, lambda, &mut f, None);
    f
}

/// A Newton matrix: dense, or values on the sparse solver's pattern.
enum System3 {
    Dense(DMatrix<f64>),
    Sparse(Vec<f64>),
}

/// Statistics of a run.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Dyn3Stats {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected attempts (Newton failure or error estimate).
    pub rejected: usize,
    /// Newton iterations in accepted steps.
    pub iterations: usize,
    /// Smallest and largest accepted step \[s\].
    pub dt_range: (f64, f64),
    /// Of the rejected attempts, those that would have triggered an event in a step longer
    /// than [`Dyn3Settings::event_time_tol`].
    pub event_rejected: usize,
    /// Events triggered by accepted steps.
    pub events: usize,
    /// Of the rejected attempts, those whose Newton iteration failed (diverged, a non-finite
    /// residual or a singular tangent).
    pub newton_failures: usize,
    /// Newton iterations spent in rejected attempts (not in [`Self::iterations`]).
    pub rejected_iterations: usize,
}

/// A dynamic run of a [`Rod3Model`] (module docs).
pub struct Rod3Dynamics<'m> {
    model: &'m Rod3Model,
    /// Settings.
    pub settings: Dyn3Settings,
    /// The load factor of the model's loads as a function of time (default 1).
    pub load_factor: Box<dyn Fn(f64) -> f64 + 'm>,
    /// Configuration at the current time.
    pub state: Rod3State,
    /// Rates at the current time.
    pub rates: Rates3,
    /// Current time \[s\].
    pub time: f64,
    dt: f64,
    ledger: Ledger3,
    fdamp: Vec<f64>,
    fext: Vec<f64>,
    /// Run statistics.
    pub stats: Dyn3Stats,
    prescribed: Vec<Prescribed3>,
    /// Initial positions (the prescribed motions are relative to them).
    x_start: Vec<Vector3<f64>>,
    effects: Vec<Box<dyn Effect>>,
    /// The pattern of the effects' couplings (for their [`MatrixSink`]).
    effect_pattern: Pattern,
    /// The extra effects' forces at the current state (for the ledger).
    feff: Vec<f64>,
    /// The full residual (6 per node) at the current state: on fixed dofs, the reactions.
    residual: Vec<f64>,
    /// The sparse solver and its pattern ([`Extras3::sparse`]).
    solver: Option<(Pattern, RefCell<LinearSolver>)>,
    /// `beta_k K_el,0` as `(i, j, value)` for [`StiffnessDamping::ReferenceTangent`] (else empty).
    c0: Vec<(usize, usize, f64)>,
    /// The value positions on the sparse solver's pattern of the damping tangent's entries, in
    /// the order [`Self::forces`] adds them (empty without a sparse solver).
    c0_positions: Vec<usize>,
    /// Event location (as in the planar integrator).
    events: EventLocator,
}

impl<'m> Rod3Dynamics<'m> {
    /// Start at `t = 0` from configuration `state` with velocities `v` and spatial angular
    /// velocities `w` (supported dofs must be at rest); the initial accelerations are solved from
    /// the equation of motion.
    pub fn new(
        model: &'m Rod3Model,
        state: Rod3State,
        v: Vec<Vector3<f64>>,
        w: Vec<Vector3<f64>>,
        settings: Dyn3Settings,
    ) -> Result<Self> {
        Self::with_load_factor(model, state, v, w, settings, Box::new(|_| 1.0))
    }

    /// As [`Self::new`] with a load factor `lambda(t)` of the model's loads.
    pub fn with_load_factor(
        model: &'m Rod3Model,
        state: Rod3State,
        v: Vec<Vector3<f64>>,
        w: Vec<Vector3<f64>>,
        settings: Dyn3Settings,
        load_factor: Box<dyn Fn(f64) -> f64 + 'm>,
    ) -> Result<Self> {
        let extras = Extras3 {
            load_factor: Some(load_factor),
            ..Extras3::default()
        };
        Self::with_extras(model, state, v, w, settings, extras)
    }

    /// As [`Self::new`] with the additions of `extras` (prescribed motions, extra effects, the
    /// sparse solver). The velocities and accelerations of prescribed dofs start at their
    /// motion's values at `t = 0`.
    pub fn with_extras(
        model: &'m Rod3Model,
        state: Rod3State,
        v: Vec<Vector3<f64>>,
        w: Vec<Vector3<f64>>,
        settings: Dyn3Settings,
        extras: Extras3<'m>,
    ) -> Result<Self> {
        let n = model.n_nodes();
        let nd = NODE_DOFS * n;
        for (k, p) in extras.prescribed.iter().enumerate() {
            if p.dof >= nd || p.dof % NODE_DOFS >= 3 || !model.fixed[p.dof] {
                return Err(Error::invalid(
                    format!("rod3d.dynamics.prescribed[{k}].dof"),
                    p.dof,
                    format!(
                        "must be a fixed translational dof 6 I + c (c < 3) of the model's {nd} dofs"
                    ),
                ));
            }
            p.motion
                .validate(&format!("rod3d.dynamics.prescribed[{k}].motion"))?;
        }
        let mut groups = Vec::new();
        for e in &extras.effects {
            e.connectivity(&mut groups);
        }
        for (k, g) in groups.iter().enumerate() {
            if let Some(&bad) = g.iter().find(|&&d| d >= nd || d % NODE_DOFS >= 3) {
                return Err(Error::invalid(
                    format!("rod3d.dynamics.effects.connectivity[{k}]"),
                    bad,
                    format!(
                        "extra effects may couple only translational dofs 6 I + c (c < 3) of \
                         the model's {nd} dofs"
                    ),
                ));
            }
        }
        let effect_pattern = Pattern::from_groups(nd, groups.iter().map(|g| g.as_slice()));
        let solver = if extras.sparse {
            let mut all: Vec<Vec<usize>> = model.elements.iter().map(element_dofs).collect();
            all.extend(groups.iter().cloned());
            for l in &model.loads {
                if let super::statics::Load3::FollowerMoment { node, .. } = *l {
                    all.push((0..NODE_DOFS).map(|c| NODE_DOFS * node + c).collect());
                }
            }
            let pattern = Pattern::from_groups(nd, all.iter().map(|g| g.as_slice()));
            let analyse = |backend| {
                LinearSolver::with_backend(&pattern, &model.fixed, backend).map_err(|e| {
                    Error::invalid(
                        "rod3d.dynamics.sparse",
                        e,
                        "the pattern could not be analysed",
                    )
                })
            };
            // the band where it is narrow; else the supernodal LU, whose dense kernels suit the
            // six coupled dofs of every node (module docs)
            let solver = analyse(LinearBackend::AutoSupernodal)?;
            Some((pattern, RefCell::new(solver)))
        } else {
            None
        };
        let load_factor = extras.load_factor.unwrap_or_else(|| Box::new(|_| 1.0));
        if state.x.len() != n || v.len() != n || w.len() != n {
            return Err(Error::invalid(
                "rod3d.dynamics.initial",
                v.len(),
                format!("needs a state, velocities and angular velocities for {n} nodes"),
            ));
        }
        if !(settings.beta > 0.0 && settings.gamma >= 0.5) {
            return Err(Error::invalid(
                "rod3d.dynamics.beta",
                settings.beta,
                "needs beta > 0 and gamma >= 1/2",
            ));
        }
        crate::error::require_positive("rod3d.dynamics.dt", settings.dt, "s")?;
        let mut rates = Rates3::zeros(n);
        rates.v = v;
        rates.w = w;
        for p in &extras.prescribed {
            let (_, v0, a0) = p.motion.at_time(0.0);
            let (node, c) = (p.dof / NODE_DOFS, p.dof % NODE_DOFS);
            rates.v[node][c] = v0;
            rates.xdd[node][c] = a0;
        }
        let x_start = state.x.clone();
        let mut d = Rod3Dynamics {
            model,
            settings,
            load_factor,
            state,
            rates,
            time: 0.0,
            dt: settings.dt,
            ledger: Ledger3::default(),
            fdamp: Vec::new(),
            fext: Vec::new(),
            stats: Dyn3Stats {
                dt_range: (f64::INFINITY, 0.0),
                ..Default::default()
            },
            prescribed: extras.prescribed,
            x_start,
            effects: extras.effects,
            effect_pattern,
            feff: vec![0.0; nd],
            residual: vec![0.0; nd],
            solver,
            c0: Vec::new(),
            c0_positions: Vec::new(),
            events: EventLocator::default(),
        };
        if settings.stiffness_damping == StiffnessDamping::ReferenceTangent
            && settings.beta_k != 0.0
        {
            let (_, k0) = model.residual(&model.reference, 0.0, true);
            let k0 = k0.expect("tangent requested");
            for j in 0..nd {
                for i in 0..nd {
                    let v = k0[(i, j)];
                    if v != 0.0 {
                        d.c0.push((i, j, settings.beta_k * v));
                    }
                }
            }
            if let Some((pattern, _)) = &d.solver {
                let at = |i, j| {
                    pattern
                        .position(i, j)
                        .expect("the damping tangent's entries are the elements' couplings")
                };
                for &(i, j, _) in &d.c0 {
                    let (node, cj) = (j / NODE_DOFS, j % NODE_DOFS);
                    if cj < 3 {
                        d.c0_positions.push(at(i, j));
                    } else {
                        for b in 0..3 {
                            d.c0_positions.push(at(i, NODE_DOFS * node + 3 + b));
                        }
                    }
                }
            }
        }
        d.initial_acceleration()?;
        let (t, tr) = kinetic_energy(model, &d.state, &d.rates);
        d.ledger.kinetic = t;
        d.ledger.kinetic_rotational = tr;
        d.ledger.strain = model.strain_energy(&d.state);
        d.fext = external(model, &d.state, (d.load_factor)(0.0));
        d.fdamp = d.forces(&d.state, &d.rates, None).dissipative;
        let (feff, _) = d.effect_forces(&d.state, &d.rates, 0.0, 0.0, 0.0, false)?;
        d.feff = feff;
        Ok(d)
    }

    /// The extra effects' forces (6 per node) at `s` with rates `r` at time `t`, and with
    /// `want_k` their tangent in the Newton increments for the integrator's `c_v = dv/du`, `c_a =
    /// da/du` (module docs, "Effects on translational dofs").
    #[allow(clippy::type_complexity)]
    fn effect_forces(
        &self,
        s: &Rod3State,
        r: &Rates3,
        t: f64,
        c_v: f64,
        c_a: f64,
        want_k: bool,
    ) -> Result<(Vec<f64>, Option<Vec<(usize, usize, f64)>>)> {
        let n = self.model.n_nodes();
        let nd = NODE_DOFS * n;
        let mut f = vec![0.0; nd];
        if self.effects.is_empty() {
            return Ok((f, want_k.then(Vec::new)));
        }
        let (u, v, a) = translational_view(self.model, s, r);
        let state = State {
            u: &u,
            v: &v,
            a: &a,
            time: t,
            load_factor: (self.load_factor)(t),
            c_v,
            c_a,
        };
        let p = &self.effect_pattern;
        let mut vals = vec![0.0; p.nnz()];
        for e in &self.effects {
            let mut sink = MatrixSink::new(p, &mut vals, 1.0);
            e.assemble(&state, &mut f, want_k.then_some(&mut sink))?;
        }
        let k = want_k.then(|| {
            let (cp, ri) = (p.col_ptr(), p.row_idx());
            let mut k = Vec::new();
            for j in 0..nd {
                for q in cp[j]..cp[j + 1] {
                    if vals[q] != 0.0 {
                        k.push((ri[q], j, vals[q]));
                    }
                }
            }
            k
        });
        Ok((f, k))
    }

    /// The inertial and damping forces at `s` with rates `r` ([`dynamic_forces_into`]) in the
    /// damping form of the settings, the tangent added to `lin`'s target.
    #[allow(clippy::type_complexity)]
    fn forces(
        &self,
        s: &Rod3State,
        r: &Rates3,
        lin: Option<((f64, f64, &[NodeLinearisation]), &mut (dyn Tangent3 + '_))>,
    ) -> DynamicForces {
        let st = &self.settings;
        if st.stiffness_damping == StiffnessDamping::StrainRate {
            return dynamic_forces_into(self.model, s, r, st.alpha_m, st.beta_k, lin);
        }
        let (lin, mut target) = match lin {
            Some((l, t)) => (Some(l), Some(t)),
            None => (None, None),
        };
        let mut f = dynamic_forces_into(
            self.model,
            s,
            r,
            st.alpha_m,
            0.0,
            lin.zip(target.as_deref_mut()),
        );
        // f_d = beta_k K_el,0 qdot, qdot = (v_I, w_I); d qdot = (c_v du, d_w dtheta) per node
        let qdot = |d: usize| {
            let (node, c) = (d / NODE_DOFS, d % NODE_DOFS);
            if c < 3 {
                r.v[node][c]
            } else {
                r.w[node][c - 3]
            }
        };
        for &(i, j, c) in &self.c0 {
            let fd = c * qdot(j);
            f.damping[i] += fd;
            f.dissipative[i] += fd;
            f.power += qdot(i) * fd;
        }
        if let (Some((_, c_v, nl)), Some(t)) = (lin, target) {
            let cached = match (&self.solver, t.pattern_id()) {
                (Some((p, _)), Some(id)) => p.id() == id && !self.c0_positions.is_empty(),
                _ => false,
            };
            if cached {
                // the same additions in the same order as below, at the cached positions
                let mut pos = self.c0_positions.iter();
                for &(_, j, c) in &self.c0 {
                    let (node, cj) = (j / NODE_DOFS, j % NODE_DOFS);
                    if cj < 3 {
                        t.add_at(*pos.next().expect("a position per entry"), c * c_v);
                    } else {
                        let dw = &nl[node].1;
                        for b in 0..3 {
                            let k = *pos.next().expect("a position per entry");
                            t.add_at(k, c * dw[(cj - 3, b)]);
                        }
                    }
                }
                return f;
            }
            for &(i, j, c) in &self.c0 {
                let (node, cj) = (j / NODE_DOFS, j % NODE_DOFS);
                if cj < 3 {
                    t.add(i, j, c * c_v);
                } else {
                    let dw = &nl[node].1;
                    for b in 0..3 {
                        t.add(i, NODE_DOFS * node + 3 + b, c * dw[(cj - 3, b)]);
                    }
                }
            }
        }
        f
    }

    /// The extra effects (e.g. to read a tip law's state).
    pub fn effects(&self) -> &[Box<dyn Effect>] {
        &self.effects
    }

    /// The residual at the current state on dof `dof`: on a fixed dof, the force its support
    /// applies to the structure (the reaction, inertia and damping included) [N or N m].
    pub fn reaction(&self, dof: usize) -> f64 {
        self.residual[dof]
    }

    /// `M a0 = -(f_int + gyroscopic + damping + effects - f_ext)` on the free dofs.
    fn initial_acceleration(&mut self) -> Result<()> {
        let m = self.model;
        let nd = NODE_DOFS * m.n_nodes();
        let (mut r, _) = m.residual(&self.state, (self.load_factor)(0.0), false);
        let (fe, _) = self.effect_forces(&self.state, &self.rates, 0.0, 0.0, 0.0, false)?;
        for (ri, f) in r.iter_mut().zip(&fe) {
            *ri += f;
        }
        let f = self.forces(&self.state, &self.rates, None);
        let mass = mass_matrix(m, &self.state);
        let free: Vec<usize> = (0..nd).filter(|&d| !m.fixed[d]).collect();
        let mf = DMatrix::from_fn(free.len(), free.len(), |a, b| mass[(free[a], free[b])]);
        let rhs = DVector::from_fn(free.len(), |a, _| {
            -(r[free[a]] + f.inertia[free[a]] + f.damping[free[a]])
        });
        let sol = mf.lu().solve(&rhs).ok_or_else(|| Error::SingularTangent {
            step: 0,
            time: 0.0,
            iteration: 0,
            detail: "mass matrix of the 3-D rod is singular".into(),
        })?;
        for (k, &d) in free.iter().enumerate() {
            let (node, c) = (d / NODE_DOFS, d % NODE_DOFS);
            if c < 3 {
                self.rates.xdd[node][c] = sol[k];
            } else {
                self.rates.a[node][c - 3] = sol[k];
            }
        }
        // The full residual at the start (the reactions on the fixed dofs): `f.inertia` holds the
        // gyroscopic part and the prescribed accelerations' inertia; the free accelerations just
        // solved add `M a_free` (the inertial force is linear in the accelerations).
        let mut acc = vec![0.0; nd];
        for (k, &d) in free.iter().enumerate() {
            acc[d] = sol[k];
        }
        let ma = &mass * DVector::from_vec(acc);
        for d in 0..nd {
            self.residual[d] = r[d] + f.inertia[d] + f.damping[d] + ma[d];
        }
        Ok(())
    }

    /// The model.
    pub fn model(&self) -> &Rod3Model {
        self.model
    }

    /// The energy ledger now.
    pub fn ledger(&self) -> Ledger3 {
        self.ledger
    }

    /// The step the next attempt will try \[s\].
    pub fn next_dt(&self) -> f64 {
        self.dt
    }

    /// The residual `f_int + f_inertia + f_damping + f_effects - f_ext` (6 per node) of a trial
    /// end state `s1` of a step of size `h` from the current state, and, if asked, its tangent
    /// in the Newton increments (dense).
    pub fn step_residual(
        &self,
        s1: &Rod3State,
        h: f64,
        want_k: bool,
    ) -> (Vec<f64>, Option<DMatrix<f64>>, Rates3, f64) {
        let nd = NODE_DOFS * self.model.n_nodes();
        let mut k = want_k.then(|| DMatrix::zeros(nd, nd));
        let (r, r1, scale) = self.step_system(s1, h, k.as_mut().map(|k| k as &mut dyn Tangent3));
        (r, k, r1, scale)
    }

    /// [`Self::step_residual`] with the tangent added to `target`: the residual, the end rates
    /// and the force scale of the convergence test.
    fn step_system(
        &self,
        s1: &Rod3State,
        h: f64,
        mut target: Option<&mut (dyn Tangent3 + '_)>,
    ) -> (Vec<f64>, Rates3, f64) {
        let st = &self.settings;
        let want_k = target.is_some();
        let (mut r1, lin) = newmark_rates(&self.state, &self.rates, s1, h, st.beta, st.gamma);
        if st.event_time_tol.is_some() {
            // prescribed dofs: the motion's velocity (planar integrator's module docs)
            for p in &self.prescribed {
                let (node, c) = (p.dof / NODE_DOFS, p.dof % NODE_DOFS);
                let v = p.motion.at_time(self.time + h).1;
                r1.v[node][c] = v;
                r1.xdd[node][c] =
                    (v - self.rates.v[node][c] - h * (1.0 - st.gamma) * self.rates.xdd[node][c])
                        / (st.gamma * h);
            }
        }
        let lambda = (self.load_factor)(self.time + h);
        let mut r = vec![0.0; NODE_DOFS * self.model.n_nodes()];
        self.model
            .assemble(s1, lambda, &mut r, target.as_deref_mut());
        let c_a = 1.0 / (st.beta * h * h);
        let c_v = st.gamma / (st.beta * h);
        let f = self.forces(
            s1,
            &r1,
            target.as_deref_mut().map(|t| ((c_a, c_v, &lin[..]), t)),
        );
        let mut scale = 0.0f64;
        for (i, ri) in r.iter_mut().enumerate() {
            scale = scale.max(f.inertia[i].abs()).max((*ri).abs());
            *ri += f.inertia[i] + f.damping[i];
        }
        match self.effect_forces(s1, &r1, self.time + h, c_v, c_a, want_k) {
            Ok((fe, ke)) => {
                for (ri, f) in r.iter_mut().zip(&fe) {
                    scale = scale.max(f.abs());
                    *ri += f;
                }
                if let (Some(t), Some(ke)) = (target, ke) {
                    for (i, j, v) in ke {
                        t.add(i, j, v);
                    }
                }
            }
            // an effect that cannot be evaluated there: Newton reports a non-finite residual
            Err(_) => r.iter_mut().for_each(|v| *v = f64::NAN),
        }
        (r, r1, scale)
    }

    /// One Newton iteration's system at `s1`: the residual, the end rates, the force scale and
    /// the tangent, on the sparse solver's pattern if the run has one ([`Extras3::sparse`]).
    fn newton_system(&self, s1: &Rod3State, h: f64) -> (Vec<f64>, Rates3, f64, System3) {
        match &self.solver {
            None => {
                let (r, k, r1, scale) = self.step_residual(s1, h, true);
                (r, r1, scale, System3::Dense(k.expect("tangent requested")))
            }
            Some((pattern, _)) => {
                let mut vals = vec![0.0; pattern.nnz()];
                let mut sink = MatrixSink::new(pattern, &mut vals, 1.0);
                let (r, r1, scale) = self.step_system(s1, h, Some(&mut sink));
                (r, r1, scale, System3::Sparse(vals))
            }
        }
    }

    /// Newton's increment `K_ff d_f = -R_f` (zero on the fixed dofs) with its largest translation
    /// and rotation components; `None` if the LU fails.
    fn solve_system(&self, k: System3, r: &[f64], free: &[usize]) -> Option<(Vec<f64>, f64, f64)> {
        let vals = match k {
            System3::Dense(k) => return newton_increment(&k, r, free),
            System3::Sparse(vals) => vals,
        };
        let (_, solver) = self
            .solver
            .as_ref()
            .expect("sparse system without a solver");
        let mut d: Vec<f64> = r.iter().map(|v| -v).collect();
        solver.borrow_mut().solve(&vals, &mut d).ok()?;
        if !d.iter().all(|v| v.is_finite()) {
            return None;
        }
        let (mut dx, mut dr) = (0.0f64, 0.0f64);
        for &g in free {
            if g % NODE_DOFS < 3 {
                dx = dx.max(d[g].abs());
            } else {
                dr = dr.max(d[g].abs());
            }
        }
        Some((d, dx, dr))
    }

    /// Attempt a step of size `h`: the converged end state, rates, Newton iterations and the
    /// residual there (all dofs).
    fn attempt(&self, h: f64, step: usize) -> Result<(Rod3State, Rates3, usize, Vec<f64>)> {
        let m = self.model;
        let nd = NODE_DOFS * m.n_nodes();
        let free: Vec<usize> = (0..nd).filter(|&d| !m.fixed[d]).collect();
        // predictor: constant velocity (the accelerations of modes the step does not resolve
        // alternate in sign under the trapezoidal rule, so extrapolating with them misleads)
        let mut d0 = vec![0.0; nd];
        for i in 0..m.n_nodes() {
            let u = h * self.rates.v[i];
            let th = h * self.rates.w[i];
            for c in 0..3 {
                d0[NODE_DOFS * i + c] = u[c];
                d0[NODE_DOFS * i + 3 + c] = th[c];
            }
        }
        for (k, f) in m.fixed.iter().enumerate() {
            if *f {
                d0[k] = 0.0;
            }
        }
        let t1 = self.time + h;
        for p in &self.prescribed {
            let (node, c) = (p.dof / NODE_DOFS, p.dof % NODE_DOFS);
            d0[p.dof] = self.x_start[node][c] + p.motion.at_time(t1).0 - self.state.x[node][c];
        }
        let mut s1 = self.state.clone();
        s1.update(&d0);
        let size = model_size(m);
        let fscale = self
            .fext
            .iter()
            .fold(0.0f64, |a, v| a.max(v.abs()))
            .max(self.settings.force_floor)
            .max(1e-300);
        let mut last = f64::NAN;
        // the smallest residual since iteration 1 and the iterations since it fell
        let (mut best, mut since) = (f64::INFINITY, 0usize);
        let non_finite = |it| Error::NonFinite {
            what: "rod3d dynamic residual".into(),
            step,
            time: t1,
            iteration: it,
        };
        for it in 0..=self.settings.max_iterations {
            if it > 0 {
                // converged? The residual alone first: the test needs no tangent (the
                // residual-only evaluation is the full one's to round-off, module docs), so a
                // step's last evaluation, which only confirms convergence, builds none
                let (r, _, rates, scale) = self.step_residual(&s1, h, false);
                let rfree = free.iter().fold(0.0f64, |a, &d| a.max(r[d].abs()));
                if !rfree.is_finite() {
                    return Err(non_finite(it));
                }
                let tol = self.settings.rel_tol * scale.max(fscale);
                if rfree <= tol {
                    return Ok((s1, rates, it, r));
                }
                if rfree < best {
                    (best, since) = (rfree, 0);
                } else {
                    since += 1;
                }
                let stalled = self
                    .settings
                    .stall_iterations
                    .is_some_and(|k| it >= 4 && since >= k && best > STALL_ABOVE_TOLERANCE * tol);
                if it == self.settings.max_iterations || stalled {
                    return Err(Error::NewtonDiverged {
                        step,
                        time: t1,
                        load_factor: (self.load_factor)(t1),
                        residual: rfree,
                        tolerance: tol,
                        iterations: it,
                    });
                }
            }
            let (r, _, _, k) = self.newton_system(&s1, h);
            let rfree = free.iter().fold(0.0f64, |a, &d| a.max(r[d].abs()));
            if !rfree.is_finite() {
                return Err(non_finite(it));
            }
            last = rfree;
            if it == self.settings.max_iterations {
                break; // max_iterations = 0
            }
            let (d, dx, dr) =
                self.solve_system(k, &r, &free)
                    .ok_or_else(|| Error::SingularTangent {
                        step,
                        time: t1,
                        iteration: it,
                        detail: "LU of the 3-D rod's dynamic tangent failed".into(),
                    })?;
            s1.update(&d);
            if dx <= self.settings.increment_tol * size && dr <= self.settings.increment_tol {
                let (r, _, rates, _) = self.step_residual(&s1, h, false);
                return Ok((s1, rates, it + 1, r));
            }
        }
        Err(Error::NewtonDiverged {
            step,
            time: t1,
            load_factor: (self.load_factor)(t1),
            residual: last,
            tolerance: self.settings.rel_tol * fscale,
            iterations: self.settings.max_iterations,
        })
    }

    /// Advance by one accepted step, not beyond `t_limit`; returns the step taken \[s\].
    pub fn step(&mut self, t_limit: f64) -> Result<f64> {
        let step = self.stats.steps + 1;
        loop {
            let mut h = self.dt.min(self.settings.dt_max);
            let remaining = t_limit - self.time;
            if remaining <= h * (1.0 + 1e-9) {
                h = remaining;
            } else if remaining < 2.0 * h {
                h = 0.5 * remaining;
            }
            if let Some(tol) = self.settings.event_time_tol {
                h = self.events.limit(self.time, h, tol);
            }
            match self.attempt(h, step) {
                Ok((s1, r1, iterations, residual)) => {
                    let mut factor = 1.0;
                    if let Some((tol_x, tol_t)) = self.settings.error_tol {
                        let c = h * h * (self.settings.beta - 1.0 / 6.0).abs();
                        let mut eta = 0.0f64;
                        for i in 0..s1.x.len() {
                            let ex = c * (r1.xdd[i] - self.rates.xdd[i]).amax();
                            let a1 = s1.q[i].inverse() * r1.a[i];
                            let a0 = self.state.q[i].inverse() * self.rates.a[i];
                            let et = c * (a1 - a0).amax();
                            eta = eta.max(ex / tol_x).max(et / tol_t);
                        }
                        if eta > 1.0 && h > 2.0 * self.settings.dt_min {
                            self.stats.rejected += 1;
                            self.stats.rejected_iterations += iterations;
                            self.dt = (h * (0.9 / eta.cbrt()).max(0.2)).max(self.settings.dt_min);
                            continue;
                        }
                        factor = (0.9 / eta.max(1e-12).cbrt()).clamp(1.0, 1.5);
                    }
                    let events = self.pending_events(&s1, &r1, self.time + h);
                    if let Some(tol) = self.settings.event_time_tol {
                        if self.events.reject(events, h, self.time + h, tol) {
                            self.stats.rejected += 1;
                            self.stats.rejected_iterations += iterations;
                            self.stats.event_rejected += 1;
                            continue;
                        }
                    }
                    self.accept(s1, r1, h, residual);
                    self.stats.events += events;
                    self.events.accepted(events, self.time, h, self.dt);
                    self.stats.steps = step;
                    self.stats.iterations += iterations;
                    self.stats.dt_range.0 = self.stats.dt_range.0.min(h);
                    self.stats.dt_range.1 = self.stats.dt_range.1.max(h);
                    if self.settings.error_tol.is_none() {
                        // fixed steps: recover from a cut-back, doubling up to the set step
                        if h >= self.dt * (1.0 - 1e-9) && self.dt < self.settings.dt {
                            self.dt = (2.0 * self.dt).min(self.settings.dt);
                        }
                    } else if h >= self.dt * (1.0 - 1e-9) {
                        self.dt = (self.dt * factor).min(self.settings.dt_max);
                    }
                    return Ok(h);
                }
                Err(e) => {
                    let spent = match e {
                        Error::NewtonDiverged { iterations, .. } => iterations,
                        Error::NonFinite { iteration, .. }
                        | Error::SingularTangent { iteration, .. } => iteration,
                        other => return Err(other),
                    };
                    self.stats.rejected += 1;
                    self.stats.newton_failures += 1;
                    self.stats.rejected_iterations += spent;
                    let new = 0.5 * h;
                    if new < self.settings.dt_min {
                        return Err(Error::StepTooSmall {
                            step,
                            time: self.time,
                            load_factor: (self.load_factor)(self.time),
                            dt: new,
                            dt_min: self.settings.dt_min,
                            residual: f64::NAN,
                            reason: e.to_string(),
                        });
                    }
                    self.dt = new;
                }
            }
        }
    }

    /// The events the extra effects would trigger if `(s1, r1)` at `t1` were committed.
    fn pending_events(&self, s1: &Rod3State, r1: &Rates3, t1: f64) -> usize {
        if self.effects.is_empty() {
            return 0;
        }
        let (u, v, a) = translational_view(self.model, s1, r1);
        let state = State {
            u: &u,
            v: &v,
            a: &a,
            time: t1,
            load_factor: (self.load_factor)(t1),
            c_v: 0.0,
            c_a: 0.0,
        };
        self.effects.iter().map(|e| e.pending_events(&state)).sum()
    }

    fn accept(&mut self, s1: Rod3State, r1: Rates3, h: f64, residual: Vec<f64>) {
        let m = self.model;
        let t1 = self.time + h;
        let f1 = external(m, &s1, (self.load_factor)(t1));
        let feff1 = self
            .effect_forces(&s1, &r1, t1, 0.0, 0.0, false)
            .map(|(f, _)| f)
            .unwrap_or_else(|_| vec![f64::NAN; residual.len()]);
        let fd1 = self.forces(&s1, &r1, None).dissipative;
        let (mut w, mut dissipated, mut w_eff, mut w_sup) = (0.0, 0.0, 0.0, 0.0);
        for i in 0..m.n_nodes() {
            let u = s1.x[i] - self.state.x[i];
            let th = log_map(&(s1.q[i] * self.state.q[i].inverse()));
            for c in 0..3 {
                let b = NODE_DOFS * i;
                w += 0.5 * (self.fext[b + c] + f1[b + c]) * u[c];
                w += 0.5 * (self.fext[b + 3 + c] + f1[b + 3 + c]) * th[c];
                dissipated += 0.5 * (self.fdamp[b + c] + fd1[b + c]) * u[c];
                dissipated += 0.5 * (self.fdamp[b + 3 + c] + fd1[b + 3 + c]) * th[c];
                w_eff += 0.5 * (self.feff[b + c] + feff1[b + c]) * u[c];
            }
        }
        for p in &self.prescribed {
            let (node, c) = (p.dof / NODE_DOFS, p.dof % NODE_DOFS);
            let u = s1.x[node][c] - self.state.x[node][c];
            w_sup += 0.5 * (self.residual[p.dof] + residual[p.dof]) * u;
        }
        self.ledger.external_work += w;
        self.ledger.dissipated += dissipated;
        self.ledger.effect_work += w_eff;
        self.ledger.support_work += w_sup;
        self.fdamp = fd1;
        self.fext = f1;
        self.feff = feff1;
        self.residual = residual;
        if !self.effects.is_empty() {
            let (u, v, a) = translational_view(m, &s1, &r1);
            let state = State {
                u: &u,
                v: &v,
                a: &a,
                time: t1,
                load_factor: (self.load_factor)(t1),
                c_v: 0.0,
                c_a: 0.0,
            };
            for e in &mut self.effects {
                e.commit(&state);
            }
        }
        self.state = s1;
        self.rates = r1;
        self.time = t1;
        let (t, tr) = kinetic_energy(m, &self.state, &self.rates);
        self.ledger.kinetic = t;
        self.ledger.kinetic_rotational = tr;
        self.ledger.strain = m.strain_energy(&self.state);
    }

    /// Run to `t_end`, calling `observer` after every accepted step.
    pub fn run(
        &mut self,
        t_end: f64,
        observer: &mut dyn FnMut(&Rod3Dynamics),
    ) -> Result<Dyn3Stats> {
        while self.time < t_end * (1.0 - 1e-12) {
            self.step(t_end)?;
            observer(self);
        }
        Ok(self.stats)
    }
}

/// The state as the extra effects see it (module docs, "Effects on translational dofs"): per
/// node `u = x - X` on the translational dofs (0 on the rotational ones, where no additive
/// displacement exists), `v`, `xdd` there and the spatial `w`, `a` on the rotational ones.
fn translational_view(m: &Rod3Model, s: &Rod3State, r: &Rates3) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let nd = NODE_DOFS * m.n_nodes();
    let (mut u, mut v, mut a) = (vec![0.0; nd], vec![0.0; nd], vec![0.0; nd]);
    for i in 0..m.n_nodes() {
        let b = NODE_DOFS * i;
        for c in 0..3 {
            u[b + c] = s.x[i][c] - m.reference.x[i][c];
            v[b + c] = r.v[i][c];
            a[b + c] = r.xdd[i][c];
            v[b + 3 + c] = r.w[i][c];
            a[b + 3 + c] = r.a[i][c];
        }
    }
    (u, v, a)
}

fn model_size(m: &Rod3Model) -> f64 {
    let x = &m.reference.x;
    let mut d: f64 = 0.0;
    for a in x {
        for b in x {
            d = d.max((a - b).norm());
        }
    }
    d.max(f64::MIN_POSITIVE)
}

/// The assembled mass matrix at `s` (6 per node, [`Rod3Element::mass`]).
pub fn mass_matrix(model: &Rod3Model, s: &Rod3State) -> DMatrix<f64> {
    let nd = NODE_DOFS * model.n_nodes();
    let mut mm = DMatrix::zeros(nd, nd);
    let mut me = vec![0.0; MAX_DOFS * MAX_DOFS];
    for e in &model.elements {
        let n = e.n_dofs();
        let (x, q) = gather(e, s);
        e.mass(&x, &q, &mut me);
        let dofs = element_dofs(e);
        for (a, &da) in dofs.iter().enumerate() {
            for (b, &db) in dofs.iter().enumerate() {
                mm[(da, db)] += me[a * n + b];
            }
        }
    }
    mm
}

/// Modes of the linearised rod.
#[derive(Debug, Clone, PartialEq)]
pub struct Modes3 {
    /// Angular frequencies [rad/s], ascending.
    pub omega: Vec<f64>,
    /// Mass-normalised shapes (6 per node, zero on supported dofs).
    pub shapes: Vec<Vec<f64>>,
}

/// The free dofs' symmetric tangent `(K + K^T)/2` and mass at `s` and load factor `lambda`.
fn free_matrices(
    model: &Rod3Model,
    s: &Rod3State,
    lambda: f64,
) -> (Vec<usize>, DMatrix<f64>, DMatrix<f64>) {
    let nd = NODE_DOFS * model.n_nodes();
    let free: Vec<usize> = (0..nd).filter(|&d| !model.fixed[d]).collect();
    let (_, k) = model.residual(s, lambda, true);
    let k = k.expect("tangent requested");
    let mm = mass_matrix(model, s);
    let nf = free.len();
    let kf = DMatrix::from_fn(nf, nf, |a, b| {
        0.5 * (k[(free[a], free[b])] + k[(free[b], free[a])])
    });
    let mf = DMatrix::from_fn(nf, nf, |a, b| mm[(free[a], free[b])]);
    (free, kf, mf)
}

/// The eigenvalues (ascending) of the symmetric part of the free dofs' static tangent at `s`
/// and load factor `lambda` (a stability check: the lowest crosses zero at a bifurcation).
pub fn tangent_eigenvalues(model: &Rod3Model, s: &Rod3State, lambda: f64) -> Vec<f64> {
    let (_, kf, _) = free_matrices(model, s, lambda);
    let mut e: Vec<f64> = kf.symmetric_eigenvalues().iter().copied().collect();
    e.sort_by(f64::total_cmp);
    e
}

/// The lowest `count` modes `K phi = omega^2 M phi` about `s` at load factor `lambda` (module
/// docs).
pub fn modes(model: &Rod3Model, s: &Rod3State, lambda: f64, count: usize) -> Result<Modes3> {
    let (free, kf, mf) = free_matrices(model, s, lambda);
    let nf = free.len();
    let nd = NODE_DOFS * model.n_nodes();
    let count = count.min(nf);
    let scatter = |phi: DVector<f64>| {
        let mut g = vec![0.0; nd];
        for (a, &d) in free.iter().enumerate() {
            g[d] = phi[a];
        }
        g
    };
    let mut out = Modes3 {
        omega: Vec::with_capacity(count),
        shapes: Vec::with_capacity(count),
    };
    if let Some(ck) = kf.clone().cholesky() {
        // L^-1 M L^-T z = mu z, mu = 1 / omega^2; phi = L^-T z / sqrt(mu)
        let l = ck.l();
        let eig = cholesky_reduced_eigen(&l, &mf)?;
        let mut idx: Vec<usize> = (0..nf).collect();
        idx.sort_by(|&i, &j| eig.eigenvalues[j].total_cmp(&eig.eigenvalues[i]));
        for &j in idx.iter().take(count) {
            let mu = eig.eigenvalues[j];
            if mu <= 0.0 {
                return Err(Error::Modal(format!(
                    "non-positive eigenvalue {mu:e} of K^-1 M"
                )));
            }
            out.omega.push(1.0 / mu.sqrt());
            let phi = cholesky_back(&l, eig.eigenvectors.column(j).into_owned())? / mu.sqrt();
            out.shapes.push(scatter(phi));
        }
    } else {
        // L^-1 K L^-T z = omega^2 z with M = L L^T; phi = L^-T z
        let cm = mf
            .cholesky()
            .ok_or_else(|| Error::Modal("mass matrix is not positive definite".into()))?;
        let l = cm.l();
        let eig = cholesky_reduced_eigen(&l, &kf)?;
        let mut idx: Vec<usize> = (0..nf).collect();
        idx.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
        for &j in idx.iter().take(count) {
            out.omega.push(eig.eigenvalues[j].max(0.0).sqrt());
            let phi = cholesky_back(&l, eig.eigenvectors.column(j).into_owned())?;
            out.shapes.push(scatter(phi));
        }
    }
    Ok(out)
}

fn triangular_failed() -> Error {
    Error::Modal("triangular solve failed".into())
}

/// The eigenpairs of `L^-1 X L^-T` (symmetrised against round-off), `L` a lower Cholesky factor.
fn cholesky_reduced_eigen(
    l: &DMatrix<f64>,
    x: &DMatrix<f64>,
) -> Result<nalgebra::SymmetricEigen<f64, nalgebra::Dyn>> {
    let li_x = l.solve_lower_triangular(x).ok_or_else(triangular_failed)?;
    let b = l
        .solve_lower_triangular(&li_x.transpose())
        .ok_or_else(triangular_failed)?;
    Ok((0.5 * (&b + b.transpose())).symmetric_eigen())
}

/// `L^-T z`, `L` a lower Cholesky factor.
fn cholesky_back(l: &DMatrix<f64>, z: DVector<f64>) -> Result<DVector<f64>> {
    l.transpose()
        .solve_upper_triangular(&z)
        .ok_or_else(triangular_failed)
}

/// A rigid rotation `exp(hat(psi))` of every node of `s` about `centre` (for initial
/// conditions).
pub fn rotate_about(s: &Rod3State, centre: &Vector3<f64>, psi: &Vector3<f64>) -> Rod3State {
    let r: UnitQuaternion<f64> = exp_map(psi);
    Rod3State {
        x: s.x.iter().map(|x| centre + r * (x - centre)).collect(),
        q: s.q.iter().map(|q| r * q).collect(),
    }
}
