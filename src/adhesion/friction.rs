//! Adhesive friction of a rod against the rigid flat substrate: a tangential line load with a
//! sliding threshold coupled to the adhesion, stick by a tangential penalty, slip by return mapping.
//!
//! The effect ([`FrictionLineLoad`]) is separate from the normal line load
//! ([`super::AdhesionLineLoad`]): a model that does not ask for friction never builds nor
//! evaluates it.
//!
//! # Kinematics
//!
//! The substrate is `y = y_s` with normal `n_s = +e_y` and tangent `e_x`. At a quadrature point of
//! an adhesive element (parent coordinate `xi`, Lagrange shape functions `N_a`, width `w`, thickness
//! `h` linear along the element as in [`super::LineLoadElement`]) the centreline point is
//! `x_c = sum N_a (X_a + u_a)` with director angle `theta = sum N_a (theta0_a + u_theta,a)` and
//! cross-section direction `a2 = (-sin theta, cos theta)`. Friction acts on the material point of
//! the face `eta = -h/2` (the face that looks at the substrate in the reference configuration,
//! where `cos theta0 > 0`), at `x_c - (h/2) a2`: its tangential position and its gap are
//!
//! ```text
//! x_f = x_c . e_x + (h/2) sin theta,       g = (x_c . e_y - y_s) - (h/2) cos theta,
//! dx_f/du_x,a = N_a,   dx_f/du_theta,a = (h/2) cos theta N_a,
//! dg/du_y,a   = N_a,   dg/du_theta,a   = (h/2) sin theta N_a,
//! d2x_f/du_theta,a du_theta,b = -(h/2) sin theta N_a N_b.
//! ```
//!
//! `g` is the same height as the lowest section point `r1` of the normal line load (paper eq. 13)
//! whenever `cos theta > 0`. Taking the face point, not the centreline, means that a tangential
//! traction on the face also loads the rotation dof with the moment `(h/2) cos theta` per unit
//! traction, as it does on a real strip.
//!
//! # The law
//!
//! Per unit reference length, the sliding threshold is `t_slide = w tau(g) >= 0` with the
//! threshold per contact area `tau` of [`SlidingThreshold`]:
//!
//! - [`SlidingThreshold::ConstantShear`]: a constant shear strength inside the contact,
//!   `tau = tau_0 phi(g)`, with the contact weight `phi = 1` for `g <= g_full`, `phi = 0` for
//!   `g >= g_cut` and the quintic smoothstep `phi = 1 - (10 t^3 - 15 t^4 + 6 t^5)`,
//!   `t = (g - g_full)/(g_cut - g_full)`, between (`C^2`). This is friction proportional to the
//!   contact area, with the contact given by a gap threshold, in the family of the models of
//!   Mergel, Sahli, Scheibert & Sauer (J. Adhesion 2019); the exact form (the two gaps, the smooth
//!   transition, chosen because a step would make Newton's tangent a Dirac measure) is ours and
//!   was not checked against their equations.
//! - [`SlidingThreshold::ShiftedAmontons`]: Amontons' law on the normal traction of the contact face
//!   *including its adhesive (tensile) part*, shifted by the largest adhesive traction so that the
//!   threshold is never negative: `tau = mu (T(g) - T_min)` for `g < g_max`, `tau = 0` for
//!   `g >= g_max`, where `T` is the half-space law of paper eq. (12) ([`HamakerLaw::traction`]),
//!   `g_max = 5^(-1/6) r0` its gap of largest tension and `T_min = T(g_max) < 0`. The threshold is
//!   `C^1` at `g_max` because `dT/dg = -B = 0` there, and vanishes where the face has passed the
//!   traction peak (beyond it the interface has failed). A rod in equilibrium with no normal
//!   load (`T ~ 0`) slides at `mu |T_min|`; pulling it off lowers the threshold, pressing it raises
//!   it. Mergel et al. (2019) propose sliding thresholds of this family (friction under tensile
//!   normal tractions); this particular form (traction of the face, shift by `T_min`, cut at
//!   `g_max`) is ours and was not checked against their equations. The section's full line load
//!   `w [T(r1) - T(r2)] / cos theta` is not used because a section normal to the substrate makes it
//!   `w h B(r_M)`, unbounded in `h`, so no fixed shift would keep it non-negative; for a flat strip
//!   the two differ by the far face's `w T(g + h)`, i.e. `5e-9 |T_min|` at `h = 200 nm`.
//!
//! The tangential traction on the rod per unit reference length is `-s e_x`; the effect adds
//! `+s` along `dx_f/du` to the residual (sign convention of [`crate::model::Effect`]: internal minus
//! external). Stick is a penalty spring of stiffness `kappa = epsilon_t w` per length
//! (`epsilon_t` [Pa/m], [`FrictionLaw::penalty`]) between the face point and an anchor `a` on the
//! substrate, the history variable of each quadrature point.
//!
//! # Return mapping
//!
//! From the committed anchor `a_n` (never from a trial state), at the current `u`:
//!
//! ```text
//! trial  s* = kappa (x_f - a_n)
//! stick  |s*| <= t_slide, t_slide > 0:   s = s*,                  a = a_n
//! slip   |s*| >  t_slide > 0:            s = t_slide sign(s*),     a = x_f - s / kappa
//! free   t_slide = 0:                    s = 0,                    a = x_f
//! ```
//!
//! the closest-point projection of the elastic predictor onto `|s| <= t_slide` (backward Euler on
//! the slip rule `da/dt = lambda sign(s)`). The anchors and the dissipated work are updated only
//! in [`Effect::commit`], which the solvers call on accepted steps: a rejected step or Newton
//! iterate leaves no trace, and every assembly starts from the committed history.
//!
//! # Consistent tangent
//!
//! `R_i = int s dx_f/du_i dS`, so `K_ij = int [ds/du_j dx_f/du_i + s d2x_f/du_i du_j] dS` with
//!
//! ```text
//! stick  ds/du_j = kappa dx_f/du_j                         (symmetric)
//! slip   ds/du_j = sign(s*) w (dtau/dg) dg/du_j            (unsymmetric: the x rows get y, theta
//!                                                          columns, the y rows nothing)
//! free   ds/du_j = 0
//! ```
//!
//! (`dtau/dg = -mu B(g)` for `ShiftedAmontons`, `tau_0 phi'(g)` for `ConstantShear`). The tangent
//! is exact away from the stick/slip boundary; on it the law has a kink and either one-sided tangent
//! is used.
//!
//! # Energy and dissipation
//!
//! [`crate::model::EnergyKind`] has no friction kind. The stored energy of the tangential
//! springs, `sum int s^2 / (2 kappa) dS` (with `s` the return-mapped force at the state), is an
//! elastic energy and is reported as [`EnergyKind::Strain`] by `energy`, so the energy bookkeeping
//! of the solvers counts it with the rod's strain energy. In stick the residual is its gradient; in
//! slip it is not (friction is not conservative).
//!
//! The dissipated work `int s da` is accumulated in `commit`, step by step, by the trapezoidal
//! rule `sum int (s_n + s)/2 (a - a_n) dS` (the committed force `s_n` is a history variable too)
//! and read with [`FrictionLineLoad::dissipated_work`] or, once the effect is inside a model,
//! through its [`FrictionMeter`]. Why the trapezoid: per point and step, with `x_f - a = s/kappa`
//! at both ends, `(s_n + s)/2 (x_f - x_f,n) = [s^2 - s_n^2]/(2 kappa) + (s_n + s)/2 (a - a_n)`
//! exactly, so the trapezoidal work of the friction force on the rod equals the change of the
//! stored spring energy plus this dissipation, and a static path whose external work is summed
//! by the trapezoidal rule balances to the rule's own error (second order in the step, plus the
//! steps in which a point changes from stick to slip, where the force has a kink). The return
//! mapping's own (backward-Euler) dissipation `sum int s (a - a_n) dS = sum int t_slide (|s*| -
//! t_slide) / kappa dS >= 0` is non-negative step by step but only first-order accurate when the
//! threshold changes along the path; it is kept beside it
//! ([`FrictionRecord::dissipated_backward_euler`]). Both are measured in tests/friction.rs.
//! `dissipation_power` returns the trapezoidal dissipation of the step from the committed
//! history to the state over the time since the last commit (the average power of the step the
//! dynamics driver is about to accept, which multiplies it by that step), and 0 when no time has
//! passed (statics).
//!
//! # Quadrature
//!
//! History lives on fixed points: Gauss-Legendre with [`FrictionLineLoad::points`] points per
//! element (default [`DEFAULT_FRICTION_POINTS`]). The adaptive sub-intervals of the normal line
//! load cannot be used (their number changes with the state, and the history with it).
//!
//! # Verification (tests/friction.rs)
//!
//! - Finite differences (`check_effect_derivatives`, steps 2e-14 m and 1e-6 rad) at random states
//!   of 1- and 3-element strips of orders 1-3 with rotated sections: stick tangent 8.9e-10 and
//!   residual = gradient of the stored energy 1.1e-9; slip tangent 1.5e-7 (shifted Amontons) and
//!   2.1e-8 (constant shear, inside its transition); free points exactly zero; strips partly in
//!   contact 1.9e-6 (tolerance 1e-5). The slip tangent's `x`-`y` block is non-zero and its
//!   `y`-`x` block zero (unsymmetric).
//! - A rigid strip (L = 100 nm, w = 50 nm, h = 200 nm) held by adhesion with a normal dead load
//!   `F_n = 0, +-0.5 w L |T_min|`, sheared by prescribed tangential displacements through the
//!   static solver: stick force `epsilon_t w L U` to 8e-14, sliding force
//!   `mu (w L |T_min| - F_n)` to 1.1e-8 (the far face's `T(g + h)` is 5e-9), constant shear
//!   `tau_0 w L` to 3e-14 whatever `F_n`. An inclined strip, partly beyond the contact: sliding
//!   force = the threshold integrated along it by an independent double-exponential quadrature,
//!   1.5e-7 (Amontons) and 4.4e-9 (constant shear).
//! - A flexible strip pulled along the substrate through stick, partial slip and sliding: external
//!   work = stored energy change + dissipated work to -3.8e-6 ... -6.0e-8 of the work for 24 ... 192
//!   load steps, second order (ratio 3.99 per halving); with the backward-Euler dissipation only
//!   to 3e-5 ... 1.2e-4, without a clean rate.
//! - The same path with load steps cut back by the solver (6 rejected attempts): one commit per
//!   accepted step, balance still -1.8e-6.
//! - Trial assemblies leave the committed history bitwise unchanged; after a commit the strip
//!   unloads elastically and then slips back at the threshold (closed forms); bad input is an
//!   `InvalidInput` naming the field; no shipped scene builds the effect.
//! - Peeling a thin strip (h = 0.5 nm, μ = 0.3) at 30°, 45°, 90°: Kendall's complete equation
//!   holds with the measured dissipation rate on its right (to 1.2e-2 of w Δγ); the friction
//!   dissipates at least the shear-lag energy (F cos θ)²/(2 E w h) at lift-off, so the held strip
//!   peels at the frictionless strip's force plus a face-slip share that shrinks with h, not at
//!   the force of Kendall's stuck equation (tests/friction/kendall.rs).

use super::line_load::{FlatSubstrate, LineLoadElement};
use crate::model::{dof, Effect, EnergyKind, MatrixSink, State};
use crate::potential::HamakerLaw;
use crate::rod::shape::{gauss_legendre, lagrange, MAX_ORDER};
use crate::{Error, Result};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

/// Largest number of nodes of an element.
const MAX_NODES: usize = MAX_ORDER + 1;
/// Largest number of local dofs (3 per node).
const MAX_DOFS: usize = 3 * MAX_NODES;

/// Default Gauss points per element of the friction law.
pub const DEFAULT_FRICTION_POINTS: usize = 8;
/// Largest number of Gauss points per element accepted.
pub const MAX_FRICTION_POINTS: usize = 64;

/// The sliding threshold per contact area `tau(g)` \[Pa\] (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum SlidingThreshold {
    /// `tau = tau_0 phi(g)`: constant shear strength inside the contact, weight `phi` from 1 at
    /// `full_gap` to 0 at `cutoff_gap` (quintic smoothstep).
    ConstantShear {
        /// Shear strength `tau_0` \[Pa\] (>= 0).
        shear_strength: f64,
        /// Gap up to which the full strength acts \[m\] (>= 0).
        full_gap: f64,
        /// Gap beyond which there is no friction \[m\] (> `full_gap`).
        cutoff_gap: f64,
    },
    /// `tau = mu (T(g) - T_min)` for `g < g_max = 5^(-1/6) r0`, 0 beyond: Amontons' law on the
    /// face's normal traction including its adhesive part, shifted by the largest tension.
    ShiftedAmontons {
        /// Friction coefficient `mu` [-] (>= 0).
        friction_coefficient: f64,
    },
}

impl SlidingThreshold {
    /// The threshold per contact area `tau` \[Pa\] and `dtau/dg` [Pa/m] at the face gap `g` \[m\] with
    /// the half-space law `law`. `None` where the law is undefined (`ShiftedAmontons` at `g <= 0`).
    pub fn at_gap(&self, law: &HamakerLaw, g: f64) -> Option<(f64, f64)> {
        match *self {
            SlidingThreshold::ConstantShear {
                shear_strength,
                full_gap,
                cutoff_gap,
            } => {
                if g <= full_gap {
                    Some((shear_strength, 0.0))
                } else if g >= cutoff_gap {
                    Some((0.0, 0.0))
                } else {
                    let d = cutoff_gap - full_gap;
                    let t = (g - full_gap) / d;
                    let t2 = t * t;
                    let phi = 1.0 - t2 * t * (10.0 - 15.0 * t + 6.0 * t2);
                    let dphi = -30.0 * t2 * (1.0 - t) * (1.0 - t) / d;
                    Some((shear_strength * phi, shear_strength * dphi))
                }
            }
            SlidingThreshold::ShiftedAmontons {
                friction_coefficient: mu,
            } => {
                if g.is_nan() || g <= 0.0 {
                    return None;
                }
                if g >= law.max_adhesive_traction_gap() {
                    Some((0.0, 0.0))
                } else {
                    let tau = mu * (law.traction(g) - law.max_adhesive_traction());
                    Some((tau.max(0.0), -mu * law.body_force(g)))
                }
            }
        }
    }

    /// Check the parameters; `field` prefixes the names in errors.
    pub fn validate(&self, field: &str) -> Result<()> {
        match *self {
            SlidingThreshold::ConstantShear {
                shear_strength,
                full_gap,
                cutoff_gap,
            } => {
                crate::error::require_non_negative(
                    &format!("{field}.shear_strength"),
                    shear_strength,
                    "Pa",
                )?;
                crate::error::require_non_negative(&format!("{field}.full_gap"), full_gap, "m")?;
                if !(cutoff_gap.is_finite() && cutoff_gap > full_gap) {
                    return Err(Error::invalid(
                        format!("{field}.cutoff_gap"),
                        cutoff_gap,
                        format!("must be finite and above full_gap = {full_gap:e} m"),
                    ));
                }
                Ok(())
            }
            SlidingThreshold::ShiftedAmontons {
                friction_coefficient,
            } => crate::error::require_non_negative(
                &format!("{field}.friction_coefficient"),
                friction_coefficient,
                "-",
            ),
        }
    }
}

/// The coupled adhesion-friction law: threshold and tangential penalty.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionLaw {
    /// The sliding threshold per contact area.
    pub threshold: SlidingThreshold,
    /// Tangential penalty stiffness per contact area `epsilon_t` [Pa/m] (> 0): the stick spring
    /// per reference length is `epsilon_t w`.
    pub penalty: f64,
}

impl FrictionLaw {
    /// Check the parameters; `field` prefixes the names in errors.
    pub fn validate(&self, field: &str) -> Result<()> {
        self.threshold.validate(&format!("{field}.threshold"))?;
        crate::error::require_positive(&format!("{field}.penalty"), self.penalty, "Pa/m")
    }
}

/// Whether a quadrature point sticks, slips or is out of contact (zero threshold).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SlipState {
    /// `|s*| <= t_slide`: held by the penalty spring.
    Stick,
    /// `|s*| > t_slide > 0`: sliding at the threshold.
    Slip,
    /// `t_slide = 0`: no friction.
    Free,
}

/// The return-mapped state of one quadrature point at a displacement.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct FrictionPoint {
    /// Element index.
    pub element: usize,
    /// Reference position `X` of the centreline point \[m\] (its x coordinate).
    pub x_ref: f64,
    /// Tangential position of the face point `x_f` \[m\].
    pub x_face: f64,
    /// Gap of the face point `g` \[m\].
    pub gap: f64,
    /// Sliding threshold per reference length `t_slide = w tau(g)` [N/m].
    pub threshold: f64,
    /// Friction force per reference length `s` (the traction on the rod is `-s e_x`) [N/m].
    pub force: f64,
    /// The committed anchor `a_n` \[m\].
    pub anchor: f64,
    /// The anchor after the return mapping \[m\] (committed by `commit`).
    pub new_anchor: f64,
    /// Stick, slip or free.
    pub state: SlipState,
    /// Reference length weight `dS` of the point (`|dX/dxi|` times the Gauss weight) \[m\].
    pub weight: f64,
}

/// What the last commit left: the dissipated work and the points' states.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct FrictionRecord {
    /// Work dissipated by slip over all committed steps, `sum int (s_n + s) / 2 (a - a_n) dS`
    /// (trapezoidal rule for `int s da`) \[J\].
    pub dissipated: f64,
    /// The same in the last committed step \[J\].
    pub last_step: f64,
    /// The backward-Euler dissipation `sum int s (a - a_n) dS` over all committed steps (the
    /// return mapping's own, `>= 0` step by step) \[J\].
    pub dissipated_backward_euler: f64,
    /// Points sticking, slipping and free at the last commit.
    pub stick: usize,
    /// See [`FrictionRecord::stick`].
    pub slip: usize,
    /// See [`FrictionRecord::stick`].
    pub free: usize,
    /// Number of commits.
    pub commits: usize,
}

/// A handle on a [`FrictionLineLoad`]'s committed record that stays readable after the effect has
/// been moved into a [`crate::model::Model`] (which holds effects as `dyn Effect`).
#[derive(Debug, Clone, Default)]
pub struct FrictionMeter(Arc<Mutex<FrictionRecord>>);

impl FrictionMeter {
    /// The record as of the last commit.
    pub fn read(&self) -> FrictionRecord {
        *self.0.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn write(&self, r: FrictionRecord) {
        *self.0.lock().unwrap_or_else(|e| e.into_inner()) = r;
    }
}

/// Everything one point contributes, with its derivatives (local dofs `3 a + c`).
struct PointEval {
    p: FrictionPoint,
    /// Shape function values.
    nf: [f64; MAX_NODES],
    /// `(h/2) cos theta`, `(h/2) sin theta`.
    hc: f64,
    hs: f64,
    /// `ds/dx_f`, `ds/dg`.
    ds_dx: f64,
    ds_dg: f64,
    /// Penalty per length.
    kappa: f64,
}

/// The adhesive friction line load on rod elements against a rigid flat substrate.
#[derive(Debug)]
pub struct FrictionLineLoad {
    /// The adhesive elements (the same data as the normal line load's).
    pub elements: Vec<LineLoadElement>,
    /// The friction law.
    pub law: FrictionLaw,
    /// The half-space law whose traction the `ShiftedAmontons` threshold uses.
    pub hamaker: HamakerLaw,
    /// The substrate.
    pub substrate: FlatSubstrate,
    points: usize,
    rule: (Vec<f64>, Vec<f64>),
    /// Committed anchors, `points` per element.
    anchors: Vec<f64>,
    /// Committed friction forces per length `s_n`, `points` per element.
    forces: Vec<f64>,
    /// The committed record (dissipation, point states), shared with [`FrictionMeter`]s.
    meter: FrictionMeter,
    /// Time of the last commit [s].
    committed_time: f64,
    evaluations: AtomicUsize,
}

impl Clone for FrictionLineLoad {
    fn clone(&self) -> Self {
        FrictionLineLoad {
            elements: self.elements.clone(),
            law: self.law,
            hamaker: self.hamaker,
            substrate: self.substrate,
            points: self.points,
            rule: self.rule.clone(),
            anchors: self.anchors.clone(),
            forces: self.forces.clone(),
            meter: FrictionMeter(Arc::new(Mutex::new(self.meter.read()))),
            committed_time: self.committed_time,
            evaluations: AtomicUsize::new(self.evaluations.load(Ordering::Relaxed)),
        }
    }
}

impl FrictionLineLoad {
    /// A friction line load on `elements` with [`DEFAULT_FRICTION_POINTS`] Gauss points per
    /// element, the anchors at the reference face points (no tangential force at `u = 0`).
    pub fn new(
        elements: Vec<LineLoadElement>,
        law: FrictionLaw,
        hamaker: HamakerLaw,
        substrate: FlatSubstrate,
    ) -> Result<Self> {
        Self::with_points(elements, law, hamaker, substrate, DEFAULT_FRICTION_POINTS)
    }

    /// As [`FrictionLineLoad::new`] with `points` Gauss points per element (1..=64).
    pub fn with_points(
        elements: Vec<LineLoadElement>,
        law: FrictionLaw,
        hamaker: HamakerLaw,
        substrate: FlatSubstrate,
        points: usize,
    ) -> Result<Self> {
        if !(1..=MAX_FRICTION_POINTS).contains(&points) {
            return Err(Error::invalid(
                "friction.points",
                points,
                format!("must be in 1..={MAX_FRICTION_POINTS}"),
            ));
        }
        law.validate("friction.law")?;
        crate::error::require_positive("friction.hamaker.hamaker", hamaker.hamaker, "J")?;
        crate::error::require_positive("friction.hamaker.r0", hamaker.r0, "m")?;
        if !substrate.height.is_finite() {
            return Err(Error::invalid(
                "friction.substrate.height",
                substrate.height,
                "must be finite [m]",
            ));
        }
        for (i, e) in elements.iter().enumerate() {
            e.validate(&format!("friction.elements[{i}]"))?;
        }
        let mut s = FrictionLineLoad {
            anchors: vec![0.0; elements.len() * points],
            forces: vec![0.0; elements.len() * points],
            elements,
            law,
            hamaker,
            substrate,
            points,
            rule: gauss_legendre(points),
            meter: FrictionMeter::default(),
            committed_time: 0.0,
            evaluations: AtomicUsize::new(0),
        };
        // Anchors at the reference face points x_f(u = 0).
        let n_dofs = s
            .elements
            .iter()
            .flat_map(|e| e.nodes.iter())
            .map(|&n| dof(n, 2) + 1)
            .max()
            .unwrap_or(0);
        let zero = vec![0.0; n_dofs];
        for e in 0..s.elements.len() {
            for q in 0..s.points {
                let x = s.kinematics(e, q, &zero).x_face;
                s.anchors[e * s.points + q] = x;
            }
        }
        Ok(s)
    }

    /// Gauss points per element.
    pub fn points(&self) -> usize {
        self.points
    }

    /// The committed anchors, `points()` per element, element by element \[m\].
    pub fn anchors(&self) -> &[f64] {
        &self.anchors
    }

    /// Work dissipated by slip over all committed steps \[J\].
    pub fn dissipated_work(&self) -> f64 {
        self.meter.read().dissipated
    }

    /// A handle on the committed record, readable after the effect is moved into a model (a clone
    /// of the effect gets its own record).
    pub fn meter(&self) -> FrictionMeter {
        self.meter.clone()
    }

    /// Number of point evaluations of the law since construction (every `assemble`, `energy`,
    /// `commit` and [`FrictionLineLoad::point_states`] counts).
    pub fn evaluation_count(&self) -> usize {
        self.evaluations.load(Ordering::Relaxed)
    }

    /// The return-mapped state of every quadrature point at `u` from the committed history.
    pub fn point_states(&self, u: &[f64]) -> Result<Vec<FrictionPoint>> {
        let mut out = Vec::with_capacity(self.anchors.len());
        for e in 0..self.elements.len() {
            for q in 0..self.points {
                out.push(self.evaluate(e, q, u, 0.0)?.p);
            }
        }
        Ok(out)
    }

    /// Stored energy of the tangential springs at `u`, `sum int s^2 / (2 kappa) dS` \[J\].
    pub fn stored_energy(&self, u: &[f64]) -> Result<f64> {
        let mut w = 0.0;
        for e in 0..self.elements.len() {
            for q in 0..self.points {
                let pe = self.evaluate(e, q, u, 0.0)?;
                w += 0.5 * pe.p.force * pe.p.force / pe.kappa * pe.p.weight;
            }
        }
        Ok(w)
    }

    /// Total tangential force of the substrate on the rod along `+e_x` at `u`, `-sum int s dS` \[N\].
    pub fn total_tangential_force(&self, u: &[f64]) -> Result<f64> {
        Ok(-self
            .point_states(u)?
            .iter()
            .map(|p| p.force * p.weight)
            .sum::<f64>())
    }

    /// Geometry of point `q` of element `e` at `u` (no law evaluation): the fields of
    /// [`FrictionPoint`] that do not depend on the law, plus the shape functions and section data.
    fn kinematics(&self, e: usize, q: usize, u: &[f64]) -> Kin {
        let el = &self.elements[e];
        let m = el.order + 1;
        let xi = self.rule.0[q];
        let (mut nf, mut dn) = ([0.0; MAX_NODES], [0.0; MAX_NODES]);
        lagrange(el.order, xi, &mut nf, &mut dn);
        let (mut xc, mut yc, mut theta, mut xr) = (0.0, 0.0, 0.0, 0.0);
        let (mut dxx, mut dxy) = (0.0, 0.0);
        for a in 0..m {
            let n = el.nodes[a];
            xr += nf[a] * el.x_ref[a].x;
            xc += nf[a] * (el.x_ref[a].x + u[dof(n, 0)]);
            yc += nf[a] * (el.x_ref[a].y + u[dof(n, 1)]);
            theta += nf[a] * (el.theta0[a] + u[dof(n, 2)]);
            dxx += dn[a] * el.x_ref[a].x;
            dxy += dn[a] * el.x_ref[a].y;
        }
        let t = 0.5 * (1.0 + xi);
        let w = (1.0 - t) * el.width[0] + t * el.width[1];
        let h = (1.0 - t) * el.thickness[0] + t * el.thickness[1];
        let (s, c) = theta.sin_cos();
        Kin {
            nf,
            x_ref: xr,
            x_face: xc + 0.5 * h * s,
            gap: yc - self.substrate.height - 0.5 * h * c,
            hc: 0.5 * h * c,
            hs: 0.5 * h * s,
            width: w,
            weight: (dxx * dxx + dxy * dxy).sqrt() * self.rule.1[q],
        }
    }

    /// The return mapping at point `q` of element `e` from the committed anchor.
    fn evaluate(&self, e: usize, q: usize, u: &[f64], time: f64) -> Result<PointEval> {
        self.evaluations.fetch_add(1, Ordering::Relaxed);
        let k = self.kinematics(e, q, u);
        let Some((tau, dtau)) = self.law.threshold.at_gap(&self.hamaker, k.gap) else {
            return Err(Error::NonFinite {
                what: format!(
                    "friction line load: element {e} penetrates the substrate at Gauss point {q} \
                     (face gap {:.4e} m <= 0); step and iteration unknown here (0)",
                    k.gap
                ),
                step: 0,
                time,
                iteration: 0,
            });
        };
        let kappa = self.law.penalty * k.width;
        let (t_slide, dt_slide) = (k.width * tau, k.width * dtau);
        let anchor = self.anchors[e * self.points + q];
        let trial = kappa * (k.x_face - anchor);
        let (state, force, ds_dx, ds_dg) = if t_slide <= 0.0 {
            (SlipState::Free, 0.0, 0.0, 0.0)
        } else if trial.abs() <= t_slide {
            (SlipState::Stick, trial, kappa, 0.0)
        } else {
            let sign = trial.signum();
            (SlipState::Slip, sign * t_slide, 0.0, sign * dt_slide)
        };
        Ok(PointEval {
            p: FrictionPoint {
                element: e,
                x_ref: k.x_ref,
                x_face: k.x_face,
                gap: k.gap,
                threshold: t_slide,
                force,
                anchor,
                new_anchor: k.x_face - force / kappa,
                state,
                weight: k.weight,
            },
            nf: k.nf,
            hc: k.hc,
            hs: k.hs,
            ds_dx,
            ds_dg,
            kappa,
        })
    }

    /// The dissipation of the step from the committed history to `u` (trapezoidal rule,
    /// `sum int (s_n + s) / 2 (a - a_n) dS`) [J].
    fn step_dissipation(&self, u: &[f64]) -> Result<f64> {
        Ok(self
            .point_states(u)?
            .iter()
            .zip(&self.forces)
            .map(|(p, &s_n)| 0.5 * (s_n + p.force) * (p.new_anchor - p.anchor) * p.weight)
            .sum())
    }
}

/// Geometry of one quadrature point.
struct Kin {
    nf: [f64; MAX_NODES],
    x_ref: f64,
    x_face: f64,
    gap: f64,
    hc: f64,
    hs: f64,
    width: f64,
    weight: f64,
}

impl Effect for FrictionLineLoad {
    fn name(&self) -> &str {
        "friction_line_load"
    }

    fn connectivity(&self, groups: &mut Vec<Vec<usize>>) {
        for el in &self.elements {
            groups.push(
                el.nodes
                    .iter()
                    .flat_map(|&n| [dof(n, 0), dof(n, 1), dof(n, 2)])
                    .collect(),
            );
        }
    }

    fn assemble(&self, s: &State, r: &mut [f64], mut k: Option<&mut MatrixSink>) -> Result<()> {
        for (e, el) in self.elements.iter().enumerate() {
            let m = el.nodes.len();
            let nd = 3 * m;
            let mut re = [0.0; MAX_DOFS];
            let mut ke = [0.0; MAX_DOFS * MAX_DOFS];
            let mut any = false;
            for q in 0..self.points {
                let pe = self.evaluate(e, q, s.u, s.time)?;
                if pe.p.state == SlipState::Free {
                    continue;
                }
                any = true;
                let ds = pe.p.weight;
                // dx_f/du and dg/du on the local dofs
                let (mut dxf, mut dg) = ([0.0; MAX_DOFS], [0.0; MAX_DOFS]);
                for a in 0..m {
                    dxf[3 * a] = pe.nf[a];
                    dxf[3 * a + 2] = pe.hc * pe.nf[a];
                    dg[3 * a + 1] = pe.nf[a];
                    dg[3 * a + 2] = pe.hs * pe.nf[a];
                }
                for i in 0..nd {
                    re[i] += pe.p.force * dxf[i] * ds;
                }
                if k.is_some() {
                    for i in 0..nd {
                        if dxf[i] == 0.0 {
                            continue;
                        }
                        for j in 0..nd {
                            ke[i * nd + j] += (pe.ds_dx * dxf[j] + pe.ds_dg * dg[j]) * dxf[i] * ds;
                        }
                    }
                    for a in 0..m {
                        for b in 0..m {
                            ke[(3 * a + 2) * nd + 3 * b + 2] -=
                                pe.p.force * pe.hs * pe.nf[a] * pe.nf[b] * ds;
                        }
                    }
                }
            }
            if !any {
                continue;
            }
            let mut dofs = [0usize; MAX_DOFS];
            for (a, &n) in el.nodes.iter().enumerate() {
                for c in 0..3 {
                    dofs[3 * a + c] = dof(n, c);
                    r[dof(n, c)] += re[3 * a + c];
                }
            }
            if let Some(k) = k.as_deref_mut() {
                k.add_block(&dofs[..nd], &ke[..nd * nd]);
            }
        }
        Ok(())
    }

    /// The stored energy of the tangential penalty springs at `s` (an elastic energy, hence
    /// [`EnergyKind::Strain`]; see the module docs); `+infinity` where a face penetrates.
    fn energy(&self, s: &State) -> Option<(EnergyKind, f64)> {
        Some((
            EnergyKind::Strain,
            self.stored_energy(s.u).unwrap_or(f64::INFINITY),
        ))
    }

    /// The dissipation of the step from the committed history to `s` over the time since the
    /// last commit; 0 if no time has passed (statics: use [`FrictionLineLoad::dissipated_work`]).
    fn dissipation_power(&self, s: &State) -> f64 {
        let dt = s.time - self.committed_time;
        if dt > 0.0 {
            self.step_dissipation(s.u).unwrap_or(0.0) / dt
        } else {
            0.0
        }
    }

    fn commit(&mut self, s: &State) {
        // A state that was accepted has been assembled, so every point evaluates; a point that
        // would not (a face below the substrate) keeps its anchor.
        let mut counts = [0usize; 3];
        let (mut step, mut step_be) = (0.0, 0.0);
        for e in 0..self.elements.len() {
            for q in 0..self.points {
                if let Ok(pe) = self.evaluate(e, q, s.u, s.time) {
                    let p = pe.p;
                    let i = e * self.points + q;
                    let da = (p.new_anchor - p.anchor) * p.weight;
                    step += 0.5 * (self.forces[i] + p.force) * da;
                    step_be += p.force * da;
                    self.anchors[i] = p.new_anchor;
                    self.forces[i] = p.force;
                    counts[match p.state {
                        SlipState::Stick => 0,
                        SlipState::Slip => 1,
                        SlipState::Free => 2,
                    }] += 1;
                }
            }
        }
        let old = self.meter.read();
        self.meter.write(FrictionRecord {
            dissipated: old.dissipated + step,
            last_step: step,
            dissipated_backward_euler: old.dissipated_backward_euler + step_be,
            stick: counts[0],
            slip: counts[1],
            free: counts[2],
            commits: old.commits + 1,
        });
        self.committed_time = s.time;
    }

    fn status(&self) -> Option<String> {
        let r = self.meter.read();
        Some(format!(
            "friction points at the last commit: {} stick, {} slip, {} free; dissipated {:.4e} J",
            r.stick, r.slip, r.free, r.dissipated
        ))
    }

    fn active_count(&self) -> Option<usize> {
        let r = self.meter.read();
        Some(r.stick + r.slip)
    }
}
