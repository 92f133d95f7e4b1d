//! The velocity-ramp pull-off protocol (paper Sec. 5) that the spatula ([`crate::spatula::pulloff`])
//! and the seta ([`crate::seta::pulloff`]) share.
//!
//! A structure is held at one node, its rotation fixed and its displacement the velocity ramp
//! `u(t)` (`T_ramp = ramp_distance / v`, [`crate::model::Motion::VelocityRamp`]) along a unit
//! pull direction `d` ([`Ramp::direction`]); the pull displacement is `u . d` and the pull-off
//! force the reaction there along `d`. The paper's pull is normal to the substrate, `d = (0, 1)`:
//! then the horizontal displacement is held fixed ([`Motion::Fixed`]), the pull displacement is
//! the vertical displacement and the force the vertical reaction, exactly. A pull at an angle
//! ([`pull_direction`]) prescribes both components of the node's displacement, each the ramp
//! scaled by its component of `d`.
//! The protocol, in order:
//!
//! 1. [`adhered_start`]: the model of the structure with those constraints, in static equilibrium
//!    (one load step, and where asked pseudo-transient continuation if Newton stalls,
//!    [`crate::solve::statics::equilibrium_after_stall`]), without mass or damping.
//! 2. [`run_ramp`]: the consistent mass, stiffness-proportional Rayleigh damping `c_m = 0`,
//!    `c_s = 2 zeta / omega_1` ([`stiffness_damping_coefficient`]) from the first angular frequency
//!    of the level's modal analysis, time steps capped at `max_displacement_step / v`, output times
//!    at the snapshot displacements, and the time integration to the end displacement, recorded by
//!    the level's [`RampRecord`] (its samples, snapshots and when to stop).
//!
//! What differs between the levels (the structure and its adhesion effect, the modal boundary
//! conditions, what a sample holds, the curve's analysis) stays with the level.

use crate::model::{dof, Constraint, Effect, Model, Motion};
use crate::solve::{
    solve_static, statics::equilibrium_after_stall, Control, DynamicSettings, Dynamics, Observer,
    RunStats, StaticSettings, StepRecord,
};
use crate::Result;
use nalgebra::Vector2;

/// The settings every velocity-ramp pull-off has, borrowed from a level's own settings.
#[derive(Debug, Clone, Copy)]
pub struct Ramp<'a> {
    /// Pull-off velocity v [m/s].
    pub velocity: f64,
    /// Distance over which the velocity ramps up, T_ramp = ramp_distance / v \[m\].
    pub ramp_distance: f64,
    /// Pull displacement at which the run ends \[m\].
    pub end_displacement: f64,
    /// Damping ratio of mode 1.
    pub damping_ratio: f64,
    /// Largest pull displacement per time step \[m\] (sets dt_max = this / v if smaller).
    pub max_displacement_step: f64,
    /// Largest Newton increment of a translation in the time steps \[m\] (`None`: that of
    /// `dynamics`).
    pub max_newton_increment: Option<f64>,
    /// Event location as a pull displacement \[m\]: sets `dynamics.event_time_tol` to this / v
    /// (`None`: that of `dynamics`).
    pub event_displacement_tol: Option<f64>,
    /// Time stepping.
    pub dynamics: &'a DynamicSettings,
    /// Pull displacements at which the deformed shape is recorded \[m\].
    pub snapshots: &'a [f64],
    /// Unit direction `(x, y)` of the pull ([`pull_direction`]); `[0, 1]`: normal to the
    /// substrate (the paper's).
    pub direction: [f64; 2],
}

/// The direction of the pull-off [`NORMAL_PULL`] by default: normal to the substrate.
pub const NORMAL_PULL: [f64; 2] = [0.0, 1.0];

/// The unit pull direction `(-cos theta, sin theta)` for the pull angle `theta` \[rad\] to the
/// substrate, measured on the side of `-x`: for a spatula or seta whose shaft rises from the heel
/// towards `-x` and whose pad lies along `+x`, `theta < pi/2` drags the pad behind the pull (the
/// peel angle of a tape is `theta`: 0 is lap shear) and `theta > pi/2` pulls over the pad.
/// `theta = pi/2` gives [`NORMAL_PULL`] exactly.
pub fn pull_direction(theta: f64) -> [f64; 2] {
    if theta == std::f64::consts::FRAC_PI_2 {
        NORMAL_PULL
    } else {
        [-theta.cos(), theta.sin()]
    }
}

impl Ramp<'_> {
    /// Check the settings; the fields are named `<section>.<field>`.
    pub fn validate(&self, section: &str) -> Result<()> {
        use crate::error::require_positive as pos;
        let field = |name: &str| format!("{section}.{name}");
        pos(&field("velocity"), self.velocity, "m/s")?;
        pos(&field("ramp_distance"), self.ramp_distance, "m")?;
        pos(&field("end_displacement"), self.end_displacement, "m")?;
        pos(
            &field("max_displacement_step"),
            self.max_displacement_step,
            "m",
        )?;
        if let Some(max) = self.max_newton_increment {
            pos(&field("max_newton_increment"), max, "m")?;
        }
        if let Some(tol) = self.event_displacement_tol {
            pos(&field("event_displacement_tol"), tol, "m")?;
        }
        let [dx, dy] = self.direction;
        if !(dx.is_finite() && dy.is_finite() && ((dx * dx + dy * dy) - 1.0).abs() < 1e-12) {
            return Err(crate::Error::invalid(
                field("direction"),
                format!("[{dx}, {dy}]"),
                "must be a unit vector",
            ));
        }
        crate::error::require_ratio_below_one(&field("damping_ratio"), self.damping_ratio)
    }

    /// The velocity ramp of paper Sec. 5 along the pull direction (the pull displacement `u . d`).
    pub fn motion(&self) -> Motion {
        Motion::pull_off_ramp(self.velocity, self.ramp_distance)
    }

    /// The motions of the pulled node's x and y displacements: the ramp scaled by each component
    /// of the direction, [`Motion::Fixed`] for a zero component (so a normal pull holds x fixed
    /// and moves y by [`Ramp::motion`] exactly: `1.0 * v` is `v`).
    pub fn motions(&self) -> [Motion; 2] {
        self.direction.map(|c| {
            if c == 0.0 {
                Motion::Fixed
            } else {
                Motion::VelocityRamp {
                    velocity: c * self.velocity,
                    ramp_time: self.ramp_distance / self.velocity,
                }
            }
        })
    }

    /// The time stepping of the run: `dynamics` with `dt_max` capped at
    /// `max_displacement_step / v`, `dt_initial` at that `dt_max`, and the Newton trust region.
    fn time_stepping(&self) -> DynamicSettings {
        let mut settings = self.dynamics.clone();
        settings.dt_max = settings
            .dt_max
            .min(self.max_displacement_step / self.velocity);
        settings.dt_initial = settings.dt_initial.min(settings.dt_max);
        if let Some(max) = self.max_newton_increment {
            settings.newton.max_increment = Some(max);
        }
        if let Some(tol) = self.event_displacement_tol {
            settings.event_time_tol = Some(tol / self.velocity);
        }
        settings
    }
}

/// The stiffness-proportional Rayleigh coefficient `c_s = 2 zeta / omega_1` \[s\] that gives mode 1
/// (angular frequency `omega1` [rad/s]) the damping ratio `zeta` (with `c_m = 0`).
pub fn stiffness_damping_coefficient(omega1: f64, zeta: f64) -> f64 {
    2.0 * zeta / omega1
}

/// A pull-off model (the pulled node held in rotation, its x and y displacements prescribed) in
/// its initial static equilibrium, without mass or damping.
pub struct Adhered {
    /// The model.
    pub model: Model,
    /// The equilibrium displacements.
    pub u0: Vec<f64>,
    /// Newton iterations of the equilibrium (pseudo-transient iterations if `pseudo_transient`).
    pub initial_iterations: usize,
    /// Whether Newton's method stalled and the equilibrium came from the pseudo-transient
    /// continuation ([`crate::solve::statics::equilibrium_after_stall`]).
    pub pseudo_transient: bool,
}

/// Build the pull-off model of a structure (`nodes`, `effects`) pulled at node `pulled` with
/// `motions` of its x and y displacements ([`Ramp::motions`]; its rotation is held), and solve its
/// static equilibrium with `statics` (from `u = 0`); if the load steps stall and `after_stall` is
/// set, the equilibrium comes from pseudo-transient continuation.
pub fn adhered_start(
    nodes: Vec<Vector2<f64>>,
    effects: Vec<Box<dyn Effect>>,
    pulled: usize,
    motions: [Motion; 2],
    statics: &StaticSettings,
    after_stall: bool,
) -> Result<Adhered> {
    let constraints = vec![
        Constraint {
            dof: dof(pulled, 0),
            motion: motions[0],
        },
        Constraint {
            dof: dof(pulled, 1),
            motion: motions[1],
        },
        Constraint {
            dof: dof(pulled, 2),
            motion: Motion::Fixed,
        },
    ];
    let mut model = Model::new(nodes, effects, constraints)?;
    let (u0, initial_iterations, pseudo_transient) = match solve_static(&mut model, None, statics) {
        Ok(equilibrium) => {
            let last = equilibrium.last();
            (last.u.clone(), last.newton.iterations, false)
        }
        Err(e) if after_stall => {
            let (u, iterations) = equilibrium_after_stall(&mut model, &statics.newton, e)?;
            (u, iterations, true)
        }
        Err(e) => return Err(e),
    };
    Ok(Adhered {
        model,
        u0,
        initial_iterations,
        pseudo_transient,
    })
}

/// Lowest gap \[m\] between `elements` and the flat substrate `y = substrate` in the state `u`: the
/// least `y - (h/2) |cos theta| - substrate` over the elements' nodal sections (their lowest
/// material points). The [`crate::spatula::pulloff::PullOffSample::min_gap`] of a spatula pull-off (over the
/// pad's elements) and of a scene's pull-off (over its adhesive segments), from which
/// [`crate::spatula::pulloff::SpatulaPullOffCurve::analyse`] finds the jump-off.
pub fn lowest_gap(
    model: &Model,
    elements: &[crate::rod::RodElement],
    u: &[f64],
    substrate: f64,
) -> f64 {
    let mut g = f64::INFINITY;
    for e in elements {
        for (k, &n) in e.nodes().iter().enumerate() {
            let y = model.nodes().planar(n).y + u[dof(n, 1)];
            let theta = e.reference_angles()[k] + u[dof(n, 2)];
            let xi = crate::rod::shape::node_coordinates(e.order())[k];
            let h = e.thickness_at(xi);
            g = g.min(y - 0.5 * h * theta.cos().abs() - substrate);
        }
    }
    g
}

/// The deformed node positions `x + u` \[m\] of each segment's nodes (a rod mesh's
/// `segment_nodes`), in order along it: the shape a pull-off's snapshot records.
pub fn deformed_segments(
    model: &Model,
    segment_nodes: &[Vec<usize>],
    u: &[f64],
) -> Vec<Vec<[f64; 2]>> {
    segment_nodes
        .iter()
        .map(|nodes| {
            nodes
                .iter()
                .map(|&n| {
                    let x = model.nodes().planar(n);
                    [x.x + u[dof(n, 0)], x.y + u[dof(n, 1)]]
                })
                .collect()
        })
        .collect()
}

/// A state of a pull-off, as [`run_ramp`] hands it to its [`RampRecord`].
pub struct RampState<'a> {
    /// The accepted step (`None` at the start).
    pub step: Option<&'a StepRecord>,
    /// Pull displacement of the pulled node along the pull direction \[m\].
    pub u_pull: f64,
    /// Pull-off force: the reaction at the pulled node along the pull direction \[N\].
    pub p: f64,
    /// The reaction at the pulled node, `(x, y)` \[N\].
    pub reaction: [f64; 2],
    /// The model.
    pub model: &'a Model,
    /// Displacements.
    pub u: &'a [f64],
    /// Velocities (zero at the start).
    pub v: &'a [f64],
}

/// What a level records of its pull-off: a sample per state, the deformed shape at the snapshot
/// displacements, and whether to go on.
pub trait RampRecord {
    /// One recorded instant.
    type Sample;
    /// One recorded shape.
    type Snapshot;

    /// The sample of the start or of an accepted step.
    fn sample(&mut self, at: &RampState) -> Self::Sample;

    /// The deformed shape in the state `u`, recorded as that at pull displacement `u_pull`.
    fn snapshot(&self, model: &Model, u: &[f64], u_pull: f64) -> Self::Snapshot;

    /// After the sample of an accepted step (`latest`) is recorded: go on or stop the run.
    fn control(&mut self, latest: &Self::Sample, u_pull: f64) -> Control {
        let _ = (latest, u_pull);
        Control::Continue
    }
}

/// A recorded velocity-ramp pull-off.
pub struct RampRun<R: RampRecord> {
    /// First angular frequency of the modal analysis [rad/s].
    pub omega1: f64,
    /// Stiffness-proportional damping coefficient c_s \[s\].
    pub c_s: f64,
    /// Samples, the initial equilibrium first.
    pub samples: Vec<R::Sample>,
    /// Deformed shapes: the initial state, then the snapshot displacements reached.
    pub snapshots: Vec<R::Snapshot>,
    /// Time-stepping statistics.
    pub stats: RunStats,
    /// Iterations of the initial static equilibrium.
    pub initial_iterations: usize,
    /// The record, as the run left it.
    pub record: R,
    /// The model, as the run left it (with mass and damping).
    pub model: Model,
}

/// Run the pull-off from `start`: the pulled node is `pulled` (its displacements follow
/// [`Ramp::motions`], as [`adhered_start`] was given them);
/// `first_frequency` gives omega_1 from the model with its mass (no damping yet) at the
/// equilibrium `u0`; `progress` is called with the fraction of the end displacement reached.
pub fn run_ramp<R: RampRecord>(
    ramp: &Ramp,
    start: Adhered,
    pulled: usize,
    first_frequency: impl FnOnce(&Model, &[f64]) -> Result<f64>,
    record: R,
    progress: &mut dyn FnMut(f64),
) -> Result<RampRun<R>> {
    let Adhered {
        mut model,
        u0,
        initial_iterations,
        ..
    } = start;
    model.add_inertia();
    let omega1 = first_frequency(&model, &u0)?;
    let c_s = stiffness_damping_coefficient(omega1, ramp.damping_ratio);
    model.add_rayleigh_damping(0.0, c_s)?;

    let motion = ramp.motion();
    let t_end = motion
        .time_of_displacement(ramp.end_displacement)
        .expect("a velocity ramp reaches every displacement");
    let mut output_times: Vec<f64> = ramp
        .snapshots
        .iter()
        .filter(|&&s| s > 0.0 && s <= ramp.end_displacement)
        .filter_map(|&s| motion.time_of_displacement(s))
        .collect();
    output_times.sort_by(f64::total_cmp);

    let mut observer = RampObserver {
        record,
        pulled,
        direction: ramp.direction,
        samples: Vec::new(),
        snapshots: Vec::new(),
        targets: ramp.snapshots,
        end: ramp.end_displacement,
        progress,
    };
    let mut dynamics = Dynamics::new(&mut model, u0, ramp.time_stepping())?;
    let stats = dynamics.run(t_end, &output_times, &mut observer)?;
    Ok(RampRun {
        omega1,
        c_s,
        samples: observer.samples,
        snapshots: observer.snapshots,
        stats,
        initial_iterations,
        record: observer.record,
        model,
    })
}

/// The observer of [`run_ramp`]: the level's record, the snapshot displacements and progress.
struct RampObserver<'a, R: RampRecord> {
    record: R,
    pulled: usize,
    direction: [f64; 2],
    samples: Vec<R::Sample>,
    snapshots: Vec<R::Snapshot>,
    targets: &'a [f64],
    end: f64,
    progress: &'a mut dyn FnMut(f64),
}

impl<R: RampRecord> RampObserver<'_, R> {
    /// The pull displacement, the force along the pull and the reaction `(x, y)`. For the normal
    /// pull these are `u_y` and `R_y` to the bit (`0 * a + 1 * b = b` for finite `a`, and
    /// `u_x = 0` under [`Motion::Fixed`]).
    fn pull(&self, u: &[f64], reactions: &[f64]) -> (f64, f64, [f64; 2]) {
        let (ix, iy) = (dof(self.pulled, 0), dof(self.pulled, 1));
        let [dx, dy] = self.direction;
        let reaction = [reactions[ix], reactions[iy]];
        (
            dx * u[ix] + dy * u[iy],
            dx * reaction[0] + dy * reaction[1],
            reaction,
        )
    }
}

impl<R: RampRecord> Observer for RampObserver<'_, R> {
    fn initial(&mut self, model: &Model, u: &[f64], reactions: &[f64]) {
        let zero = vec![0.0; u.len()];
        let (u_pull, p, reaction) = self.pull(u, reactions);
        let sample = self.record.sample(&RampState {
            step: None,
            u_pull,
            p,
            reaction,
            model,
            u,
            v: &zero,
        });
        self.samples.push(sample);
        self.snapshots.push(self.record.snapshot(model, u, 0.0));
    }

    fn step(
        &mut self,
        rec: &StepRecord,
        model: &Model,
        u: &[f64],
        v: &[f64],
        reactions: &[f64],
    ) -> Control {
        let (u_pull, p, reaction) = self.pull(u, reactions);
        let sample = self.record.sample(&RampState {
            step: Some(rec),
            u_pull,
            p,
            reaction,
            model,
            u,
            v,
        });
        self.samples.push(sample);
        let tol = 1e-6 * self.end;
        if let Some(&target) = self.targets.iter().find(|&&t| (t - u_pull).abs() < tol) {
            self.snapshots.push(self.record.snapshot(model, u, target));
        }
        (self.progress)(u_pull / self.end);
        let latest = self.samples.last().expect("a sample was just recorded");
        self.record.control(latest, u_pull)
    }
}
