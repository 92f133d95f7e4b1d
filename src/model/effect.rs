//! The one interface through which physics reaches the numerics.
//!
//! The global residual is `R(u, v, a) = sum over effects of r_e(u, v, a)`, with the sign convention
//! *internal minus external*: an elastic rod adds `f_int(u)`, inertia adds `M a`, damping adds `C v`,
//! adhesion adds `f_c(u)` (paper eq. 9: `M a + f_int + f_c - f_ext = 0`), a dead load adds `-f_ext`.
//! Equilibrium (static or dynamic) is `R = 0` on the free dofs. On a constrained dof, `R_i` is the
//! force the support or actuator applies to the structure to impose its motion: at the pulled end of
//! a spatula it is the pull-off force P of the paper (positive = pulling away from the substrate).
//!
//! Time integrators express `v` and `a` as affine functions of `u` (Newmark: `a = c_a (u - u*)`,
//! `v = v* + c_v (u - u*)`), so each effect returns the *total* tangent
//! `dR/du = dR/du|_{v,a} + c_v dR/dv + c_a dR/da`, with `c_v`, `c_a` in [`State`]. In statics
//! `c_v = c_a = 0` and `v = a = 0`.

use super::MatrixSink;
use crate::Result;

/// What an effect's stored energy counts as, for the energy bookkeeping.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EnergyKind {
    /// Elastic strain energy.
    Strain,
    /// Adhesion (interaction) potential.
    Adhesion,
    /// Kinetic energy.
    Kinetic,
    /// Potential of dead external loads (`-f_ext . u`).
    LoadPotential,
}

/// The state at which effects are evaluated. Slices are global, one entry per dof of the model
/// (`dofs_per_node * n_nodes`, [`super::DofLayout`]).
#[derive(Debug, Clone, Copy)]
pub struct State<'a> {
    /// Displacements and rotation increments, per node in the model's layout (`(u_x, u_y, theta)`
    /// [m, m, rad] for planar rods).
    pub u: &'a [f64],
    /// Velocities [m/s, m/s, rad/s] (zero in statics).
    pub v: &'a [f64],
    /// Accelerations (zero in statics).
    pub a: &'a [f64],
    /// Time \[s\] (0 in statics).
    pub time: f64,
    /// Load factor: scales dead loads in statics; 1 in dynamics.
    pub load_factor: f64,
    /// `dv/du` of the integrator (0 in statics).
    pub c_v: f64,
    /// `da/du` of the integrator (0 in statics).
    pub c_a: f64,
}

impl<'a> State<'a> {
    /// A static state: displacements `u` at load factor `load_factor`, at rest (`zeros`, as long
    /// as `u`, for the velocities and accelerations), time 0.
    pub fn at_rest(u: &'a [f64], zeros: &'a [f64], load_factor: f64) -> Self {
        State {
            u,
            v: zeros,
            a: zeros,
            time: 0.0,
            load_factor,
            c_v: 0.0,
            c_a: 0.0,
        }
    }
}

/// One physical contribution to the discrete equations (elastic rod, inertia, damping, adhesion,
/// tip law, dead load, ...). Assembly and solvers only ever see this trait.
pub trait Effect: Send + Sync + std::fmt::Debug {
    /// Short name, for reports and errors.
    fn name(&self) -> &str;

    /// Push every group of global dofs this effect couples (an element's dofs), for the pattern.
    fn connectivity(&self, groups: &mut Vec<Vec<usize>>);

    /// Add this effect's residual contribution to `r` and, if `k` is given, its total tangent.
    fn assemble(&self, s: &State, r: &mut [f64], k: Option<&mut MatrixSink>) -> Result<()>;

    /// Add this effect's residual contribution to the rows of `r` where `rows` is true, as
    /// [`Effect::assemble`] adds them (the same values to the bit); the other rows may receive
    /// anything ([`Model::assemble_rows`](crate::model::Model::assemble_rows) zeroes them). The
    /// default assembles every row; effects whose elements mostly miss the wanted rows skip them
    /// (the rod, the adhesion line load, inertia, damping), for the reactions at the end of a
    /// time step, which need only the constrained rows. An effect that skips elements also skips
    /// their admissibility checks: callers must know the state admissible (the dynamics' wall
    /// check).
    fn assemble_rows(&self, s: &State, _rows: &[bool], r: &mut [f64]) -> Result<()> {
        self.assemble(s, r, None)
    }

    /// Stored energy at `s` and what kind it is, if the effect has one.
    fn energy(&self, _s: &State) -> Option<(EnergyKind, f64)> {
        None
    }

    /// Power dissipated at `s` \[W\] (damping effects), used for the energy balance.
    fn dissipation_power(&self, _s: &State) -> f64 {
        0.0
    }

    /// Add the (constant) consistent mass matrix of this effect, if it carries mass. Returns
    /// whether it did. Only called when the scene asks for inertia.
    fn add_mass(&self, _m: &mut MatrixSink) -> bool {
        false
    }

    /// True for the elastic effects whose reference tangent forms `K_el,0` of Rayleigh damping.
    fn is_elastic(&self) -> bool {
        false
    }

    /// Called when a step is accepted (history-dependent effects update their state here).
    fn commit(&mut self, _s: &State) {}

    /// The number of discrete events (a tip letting go, ...) that committing the trial state `s`
    /// would trigger: `commit(s)` must change the effect's history exactly when this is nonzero.
    /// The time integrators locate such events in time when asked to
    /// ([`DynamicSettings::event_time_tol`](crate::solve::DynamicSettings::event_time_tol)).
    fn pending_events(&self, _s: &State) -> usize {
        0
    }

    /// A one-line description of the effect's internal state for reports (e.g. "12 tips attached").
    fn status(&self) -> Option<String> {
        None
    }

    /// Number of elements or points actually evaluated in the last `assemble` (cutoff statistics).
    fn active_count(&self) -> Option<usize> {
        None
    }

    /// Wall clearance at displacement `u`: the lowest gap between the body and a repulsive wall
    /// divided by the wall's zero-traction gap (1 at adhesive equilibrium, -> 0 deep in the wall),
    /// for effects with a repulsive wall; the dynamics step control rejects steps that end too deep
    /// in it (module docs of [`crate::solve::dynamics`]).
    fn wall_clearance(&self, _u: &[f64]) -> Option<f64> {
        None
    }
}
