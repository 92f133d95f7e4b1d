//! Velocity-controlled pull-off of a spatula (paper Sec. 5, Fig. 2-3).
//!
//! The protocol: the spatula starts in static equilibrium with its pad adhering to the rigid flat
//! substrate ([`adhered_equilibrium`]: Newton from the reference state, and where Newton stalls,
//! as it does for thin pads and for pads that start inclined or curved and must zip down,
//! pseudo-transient continuation to the same static equations,
//! [`crate::solve::statics::equilibrium_after_stall`]); its shaft end is then moved vertically
//! with the velocity ramp of paper Sec. 5 (`T_ramp = 10 nm / v`, see
//! [`crate::model::Motion::VelocityRamp`]) while its rotation and horizontal displacement stay
//! fixed. The time steps are error-controlled ([`RESOLVED_DISPLACEMENT_TOL`], capped at
//! `max_displacement_step` of pull), so that the pad's final snap, well under a nanosecond, is
//! resolved: with fixed steps at slow pulls its outcome depends on the step (`figures/snap`,
//! [`crate::spatula::geometry`] on the pad's rounded end). The pull-off force `P` is the vertical reaction at the shaft
//! end. Damping is stiffness-proportional Rayleigh damping, `c_m = 0` and `c_s = 2 zeta / omega_1`
//! with `zeta = 5 %` of the first mode from a modal analysis (paper Sec. 5). The run continues past
//! jump-off to the end displacement (Fig. 3a shows the curve to 250 nm).
//!
//! Jump-off is data: [`SpatulaPullOffCurve::analyse`] finds `P_max`, the displacement where it occurs and
//! the jump-off displacement `u_jump`, defined as the first pull displacement at which the lowest
//! point of the pad is farther than [`DETACHED_GAP_R0`] `r0` from the substrate (the traction there
//! is below 5 % of its maximum), i.e. the last adhering point has let go. `P_max` is the largest
//! reaction up to [`RELEASE_WINDOW_R0`] `r0` of pull before `u_jump`: the peak of the peeling
//! branch, without the release transient. When the last part of a pad lets go, its tip is levered
//! into the wall and snaps off within a few tenths of a nm of pull, and the reaction rings through
//! that snap; at slow pulls a crest of that ringing can exceed the peel peak, by an amount that is
//! not smooth in the mesh or the parameters (tape-neck spatula, 0.01 m/s: the peel peak 8.42, 8.37,
//! 8.37 nN with 40, 80, 160 pad elements, a crest of the snap 8.61 nN with 160). The window does not
//! move a peak that lies earlier (the thick-neck spatula's peel-onset peak, the tape-neck spatula's
//! peak at 1 m/s, 3.5 nm before jump-off).
//!
//! Beyond the paper: [`PullOffSettings::pull_angle`] moves the shaft end at an angle to the
//! substrate ([`crate::protocol::pull_direction`]; `P` is then the reaction along the pull), and
//! [`PullOffSettings::friction`] adds the adhesive friction of [`crate::adhesion::friction`] on the
//! rod's contact face (`figures/friction`, `reproduce/src/friction.rs`). Their defaults (normal pull,
//! no friction) are the paper's model, and leave every run unchanged.

pub use super::calibration::{
    calibrate_shaft_thickness, calibrate_shaft_thickness_with, first_frequency,
    first_frequency_with,
};
use super::geometry::{SpatulaGeometry, SpatulaMesh};
use crate::adhesion::friction::{FrictionLaw, FrictionLineLoad, FrictionMeter, FrictionRecord};
use crate::adhesion::{
    AdhesionLineLoad, FlatSubstrate, LineLoadElement, LineLoadQuadrature, MomentTreatment,
};
use crate::model::{dof, Effect, Model, Motion};
use crate::potential::HamakerLaw;
use crate::protocol::{
    adhered_start, deformed_segments, pull_direction, run_ramp, Adhered, Ramp, RampRecord,
    RampState,
};
use crate::solve::{
    modal_analysis, Control, DynamicSettings, Energies, Integrator, NewtonSettings, RunStats,
    StaticSettings,
};
use crate::Result;
use nalgebra::Vector2;

/// Gap (in units of r0) beyond which a pad point counts as detached.
pub const DETACHED_GAP_R0: f64 = 2.5;

/// Pull (in units of r0) before `u_jump` that the P_max search leaves out: the release transient
/// (module docs). The same 2.5 r0 = 1 nm as the detachment gap.
pub const RELEASE_WINDOW_R0: f64 = 2.5;

/// Settings of a spatula pull-off run.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PullOffSettings {
    /// Pull-off velocity v [m/s] (paper Sec. 5: 0.01 ... 1 m/s).
    pub velocity: f64,
    /// Distance over which the velocity ramps up, T_ramp = ramp_distance / v \[m\] (paper: 10 nm).
    pub ramp_distance: f64,
    /// Pull displacement at which the run ends \[m\] (paper Fig. 3a: 250 nm).
    pub end_displacement: f64,
    /// Damping ratio of mode 1 (paper Sec. 5: 5 %).
    pub damping_ratio: f64,
    /// The adhesion law (paper Sec. 4: A_H = 1e-19 J, r0 = 0.4 nm).
    pub law: HamakerLaw,
    /// Moment treatment of the line load (paper: neglected).
    pub moment: MomentTreatment,
    /// Quadrature of the line load.
    pub quadrature: LineLoadQuadrature,
    /// Largest pull displacement per time step \[m\] (sets dt_max = this / v; the error control
    /// takes smaller steps where it must). Default 0.25 nm: under the default error control the
    /// caps 0.125, 0.25 and 0.5 nm give P_max within 4.2e-4 of each other at 0.01, 0.1 and
    /// 1 m/s, and 0.25 nm needs 0.62x (0.1 m/s) and 0.71x (1 m/s) the Newton iterations of
    /// 0.125 nm; at 0.01 m/s the error control, not the cap, sets the steps
    /// (`reproduce/examples/step_probe.rs`; `figures/accuracy`).
    pub max_displacement_step: f64,
    /// Largest Newton increment of a translation \[m\] (trust region near the LJ wall).
    pub max_newton_increment: f64,
    /// Time stepping (dt_max is overridden by `max_displacement_step / v` if smaller).
    pub dynamics: DynamicSettings,
    /// Pull displacements at which the deformed shape is recorded \[m\] (paper Fig. 2).
    pub snapshots: Vec<f64>,
    /// Boundary conditions of the modal analysis whose first mode sets `c_s = 2 zeta / omega_1`.
    #[serde(default)]
    pub modal_support: ModalSupport,
    /// End the run once the pad has detached and the pull has gone on by `ramp_distance` more
    /// (for studies that need only P_max and u_jump; the figures run to `end_displacement`).
    #[serde(default)]
    pub stop_at_jump_off: bool,
    /// Angle of the pull to the substrate \[rad\], measured on the shaft's side
    /// ([`crate::protocol::pull_direction`]): `pi/2` (the default, the paper's) pulls normal to
    /// the substrate with the shaft end's horizontal displacement held; below `pi/2` the pull
    /// drags the pad behind it, above it pulls over the pad.
    #[serde(default = "normal_pull_angle")]
    pub pull_angle: f64,
    /// Adhesive friction between the rod's contact face and the substrate
    /// ([`crate::adhesion::friction`]); `None` (the default, the paper's): frictionless, and no
    /// friction effect is built.
    #[serde(default)]
    pub friction: Option<FrictionLaw>,
}

fn normal_pull_angle() -> f64 {
    std::f64::consts::FRAC_PI_2
}

/// The boundary conditions of the "linear modal analysis" (paper Sec. 5) whose first mode sets the
/// damping. The paper does not say which it used; the choice is declared with the geometry
/// (`figures/identify`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ModalSupport {
    /// Shaft end clamped, the rest free, no adhesion: the modes of the spatula structure alone.
    #[default]
    PadFree,
    /// Shaft end clamped and the model linearised about the adhered initial equilibrium, so the
    /// adhesion's stiffness holds the pad: the modes of the spatula as it is when the pull starts.
    Adhered,
}

/// The default local error tolerance of a pull-off's time steps \[m\] (Zienkiewicz-Xie estimate on
/// the displacements): 1e-11 m. The accuracy study's error-controlled runs at 3e-11 ... 3e-13 m
/// agree in P_max (`figures/accuracy`, the `tol` family); 1e-11 m still resolves the pad's final
/// snap (with the square pad end the spatula stays attached at 0.01 and 0.1 m/s, as under every
/// resolved step, `figures/snap`), and at 0.01 m/s it needs 6201 Newton iterations where 1e-12 m
/// needs 13609 for the same P_max to 1e-5 (`reproduce/examples/step_probe.rs`).
pub const RESOLVED_DISPLACEMENT_TOL: f64 = 1e-11;

impl Default for PullOffSettings {
    fn default() -> Self {
        PullOffSettings {
            velocity: 0.1,
            ramp_distance: 10e-9,
            end_displacement: 250e-9,
            damping_ratio: 0.05,
            law: HamakerLaw::PAPER,
            moment: MomentTreatment::Neglected,
            quadrature: LineLoadQuadrature::default(),
            max_displacement_step: 0.25e-9,
            max_newton_increment: 0.1e-9,
            dynamics: DynamicSettings {
                // Generalized-alpha with rho_inf = 0.9 rather than Newmark's average acceleration:
                // the trapezoidal rule is not L-stable, so the shaft's stiff, heavily overdamped
                // axial modes (zeta = c_s omega / 2 >> 1) ring at the Nyquist frequency instead of
                // decaying, and the reaction P carries that ringing (measured: +-25 nN at 1 m/s,
                // and a jump-off that depends on the step sequence at 0.1 m/s). rho_inf = 0.9
                // damps only what the time step cannot resolve; P_max at 0.1 m/s moves by 1 %.
                integrator: Integrator::GeneralizedAlpha { rho_inf: 0.9 },
                dt_initial: 1e-10,
                dt_max: 1e-8,
                dt_min: 1e-17,
                easy_iterations: 5,
                growth: 1.5,
                newton: NewtonSettings {
                    max_iterations: 40,
                    rel_tol: 1e-8,
                    ..NewtonSettings::default()
                },
                // The Zienkiewicz-Xie error control: it cuts the steps where the pad's final snap
                // happens (well under a nanosecond), which a fixed step of 0.125 nm of pull does
                // not resolve at slow pulls (12.5 ns at 0.01 m/s): unresolved, the snap's outcome
                // depends on the step (figures/snap). Elsewhere it takes the cap.
                displacement_tol: Some(RESOLVED_DISPLACEMENT_TOL),
                ..DynamicSettings::default()
            },
            snapshots: vec![],
            modal_support: ModalSupport::default(),
            stop_at_jump_off: false,
            pull_angle: normal_pull_angle(),
            friction: None,
        }
    }
}

impl PullOffSettings {
    /// Check the settings.
    pub fn validate(&self) -> Result<()> {
        let a = self.pull_angle;
        if !(a.is_finite() && a > 0.0 && a < std::f64::consts::PI) {
            return Err(crate::Error::invalid(
                "pulloff.pull_angle",
                a,
                "must lie strictly between 0 and pi [rad] (a pull away from the substrate)",
            ));
        }
        if let Some(friction) = &self.friction {
            friction.validate("pulloff.friction")?;
        }
        self.ramp().validate("pulloff")
    }

    /// The velocity ramp of paper Sec. 5 (along the pull direction).
    pub fn motion(&self) -> Motion {
        self.ramp().motion()
    }

    /// The protocol settings of the run ([`crate::protocol::Ramp`]).
    pub fn ramp(&self) -> Ramp<'_> {
        Ramp {
            velocity: self.velocity,
            ramp_distance: self.ramp_distance,
            end_displacement: self.end_displacement,
            damping_ratio: self.damping_ratio,
            max_displacement_step: self.max_displacement_step,
            max_newton_increment: Some(self.max_newton_increment),
            event_displacement_tol: None, // the spatula has no discrete events
            dynamics: &self.dynamics,
            snapshots: &self.snapshots,
            direction: pull_direction(self.pull_angle),
        }
    }
}

/// One recorded instant of a pull-off.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PullOffSample {
    /// Time \[s\].
    pub time: f64,
    /// Pull displacement of the shaft end along the pull direction \[m\].
    pub u: f64,
    /// Pull-off force P: the reaction at the shaft end along the pull direction (the vertical
    /// reaction for the paper's normal pull) \[N\].
    pub p: f64,
    /// The reaction at the shaft end, `(x, y)` \[N\].
    pub reaction: [f64; 2],
    /// Lowest gap between the pad and the substrate \[m\].
    pub min_gap: f64,
    /// Angle of the peeled pad to the substrate \[rad\]: that of the chord from the pad's heel node
    /// to its contact front, the first node of the first pad element (from the heel) whose lowest
    /// gap is at most [`DETACHED_GAP_R0`] r0 (NaN while the first pad element is attached and
    /// once the whole pad has let go).
    pub pad_angle: f64,
    /// Work dissipated by friction so far \[J\] (0 without friction).
    pub friction_dissipated: f64,
    /// Energies \[J\].
    pub energies: Energies,
    /// Newton iterations of the step.
    pub iterations: usize,
    /// Step size \[s\].
    pub dt: f64,
}

/// The deformed centreline at one pull displacement.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Snapshot {
    /// Pull displacement \[m\].
    pub u: f64,
    /// Node positions \[m\], per segment in order along it (shaft, neck, pad).
    pub segments: Vec<Vec<[f64; 2]>>,
    /// Section rotation theta \[rad\] at each node of `segments` (reference angle plus the rotation
    /// dof): the thickness direction is a2 = (-sin theta, cos theta).
    pub rotations: Vec<Vec<f64>>,
    /// Section thickness h \[m\] at each node of `segments` (the section edges are x +- h/2 a2).
    pub thicknesses: Vec<Vec<f64>>,
}

/// A recorded pull-off curve and its analysis.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SpatulaPullOffCurve {
    /// Samples, the initial equilibrium first.
    pub samples: Vec<PullOffSample>,
}

/// Headline numbers of a pull-off curve.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PullOffAnalysis {
    /// Maximum pull-off force \[N\]: the largest reaction up to [`RELEASE_WINDOW_R0`] r0 of pull
    /// before jump-off (over the whole run if the pad never detached; module docs). The free spatula's ringing after release can swing the reaction higher
    /// (measured: 37.2 nN 0.16 nm after release against an adhesive peak of 20.8 nN with a finer
    /// pad mesh), which is not adhesion.
    pub p_max: f64,
    /// Pull displacement at P_max \[m\].
    pub u_at_p_max: f64,
    /// Jump-off displacement \[m\] (NaN if the pad never detached).
    pub u_jump: f64,
}

impl SpatulaPullOffCurve {
    /// The peel peak: the largest P \[N\] (and its u \[m\]) among the samples from `after` \[m\] of
    /// pull on, up to where P first falls below 90 % of that running maximum (the snap at the end
    /// of peeling, whether the pad then lets go or not). Unlike [`Self::analyse`]'s P_max it does
    /// not depend on the pad letting go, and it stops before the snap's own transients.
    pub fn peel_peak(&self, after: f64) -> (f64, f64) {
        let mut best = (f64::NEG_INFINITY, f64::NAN);
        for s in self.samples.iter().filter(|s| s.u >= after) {
            if s.p > best.0 {
                best = (s.p, s.u);
            } else if s.p < 0.9 * best.0 {
                break;
            }
        }
        best
    }

    /// P_max, where it is, and the jump-off displacement (see the module docs).
    pub fn analyse(&self, law: &HamakerLaw) -> PullOffAnalysis {
        let jump = self
            .samples
            .iter()
            .position(|s| s.min_gap > DETACHED_GAP_R0 * law.r0);
        let u_jump = jump.map_or(f64::NAN, |i| self.samples[i].u);
        let attached = match jump {
            Some(i) if i > 0 => {
                let before = &self.samples[..i];
                let peel_end = u_jump - RELEASE_WINDOW_R0 * law.r0;
                let n = before.iter().take_while(|s| s.u <= peel_end).count();
                if n > 0 {
                    &before[..n]
                } else {
                    before
                }
            }
            _ => &self.samples[..],
        };
        let (mut p_max, mut u_at) = (f64::NEG_INFINITY, f64::NAN);
        for s in attached {
            if s.p > p_max {
                p_max = s.p;
                u_at = s.u;
            }
        }
        PullOffAnalysis {
            p_max,
            u_at_p_max: u_at,
            u_jump,
        }
    }
}

/// Everything a pull-off run produces.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PullOffResult {
    /// First angular frequency of the spatula (shaft end clamped, no adhesion) [rad/s].
    pub omega1: f64,
    /// Stiffness-proportional damping coefficient c_s \[s\].
    pub c_s: f64,
    /// The recorded curve.
    pub curve: SpatulaPullOffCurve,
    /// Its analysis.
    pub analysis: PullOffAnalysis,
    /// Deformed shapes at the requested displacements (and the initial state first).
    pub snapshots: Vec<Snapshot>,
    /// Time-stepping statistics.
    pub stats: RunStats,
    /// Newton iterations of the initial static equilibrium.
    pub initial_iterations: usize,
    /// The friction effect's record at the end of the run (`None` without friction).
    pub friction: Option<FrictionRecord>,
}

/// The adhesive friction on every element of a mesh (the threshold is zero beyond the contact),
/// with `law` and the line load's adhesion law.
pub fn friction_for(
    mesh: &SpatulaMesh,
    settings: &PullOffSettings,
    law: FrictionLaw,
) -> Result<FrictionLineLoad> {
    FrictionLineLoad::new(
        line_load_elements(mesh)?,
        law,
        settings.law,
        FlatSubstrate { height: 0.0 },
    )
}

/// The line-load elements of every rod element of a mesh (width and thickness at the ends).
fn line_load_elements(mesh: &SpatulaMesh) -> Result<Vec<LineLoadElement>> {
    mesh.mesh
        .elements
        .iter()
        .map(|e| {
            LineLoadElement::new(
                e.nodes().to_vec(),
                e.reference_positions().to_vec(),
                e.reference_angles().to_vec(),
                [e.width_at(-1.0), e.width_at(1.0)],
                [e.thickness_at(-1.0), e.thickness_at(1.0)],
            )
        })
        .collect()
}

/// The adhesion line load over every element of a mesh (the cutoff skips the far ones).
pub fn line_load_for(mesh: &SpatulaMesh, settings: &PullOffSettings) -> Result<AdhesionLineLoad> {
    AdhesionLineLoad::new(
        line_load_elements(mesh)?,
        settings.law,
        FlatSubstrate { height: 0.0 },
        settings.moment,
    )?
    .with_quadrature(settings.quadrature)
}

/// Lowest gap \[m\] between rod elements and a flat substrate (that of the protocol).
pub use crate::protocol::lowest_gap;

/// What a spatula pull-off records ([`crate::protocol::RampRecord`]): the curve with the pad's
/// lowest gap, the deformed centreline, and the stop after jump-off.
struct Recorder<'a> {
    mesh: &'a SpatulaMesh,
    substrate: f64,
    /// Stop this far past the first detached sample (None: run to the end).
    stop_after_jump: Option<f64>,
    detached_gap: f64,
    u_detached: Option<f64>,
    /// The friction effect's record, if the model has one.
    friction: Option<FrictionMeter>,
}

impl Recorder<'_> {
    /// The pad's lowest gap ([`PullOffSample::min_gap`]) and its angle
    /// ([`PullOffSample::pad_angle`]: the chord from the heel node to the first node of the first
    /// pad element, from the heel, that is attached), from one pass over the pad's elements.
    fn gap_and_angle(&self, model: &Model, u: &[f64]) -> (f64, f64) {
        let elements = &self.mesh.mesh.elements[self.mesh.pad_elements.clone()];
        let gaps: Vec<f64> = elements
            .iter()
            .map(|e| lowest_gap(model, std::slice::from_ref(e), u, self.substrate))
            .collect();
        let min_gap = gaps.iter().copied().fold(f64::INFINITY, f64::min);
        let position =
            |n: usize| model.nodes().planar(n) + Vector2::new(u[dof(n, 0)], u[dof(n, 1)]);
        let angle = match gaps.iter().position(|&g| g <= self.detached_gap) {
            Some(k) if k > 0 => {
                let heel = position(self.mesh.pad_nodes[0]);
                let front = position(elements[k].nodes()[0]);
                (heel.y - front.y).atan2(front.x - heel.x)
            }
            _ => f64::NAN,
        };
        (min_gap, angle)
    }
}

impl RampRecord for Recorder<'_> {
    type Sample = PullOffSample;
    type Snapshot = Snapshot;

    fn sample(&mut self, at: &RampState) -> PullOffSample {
        let step = at.step;
        let (min_gap, pad_angle) = self.gap_and_angle(at.model, at.u);
        PullOffSample {
            time: step.map_or(0.0, |r| r.time),
            u: at.u_pull,
            p: at.p,
            reaction: at.reaction,
            min_gap,
            pad_angle,
            friction_dissipated: self.friction.as_ref().map_or(0.0, |m| m.read().dissipated),
            energies: step.map_or_else(Energies::default, |r| r.energies),
            iterations: step.map_or(0, |r| r.iterations),
            dt: step.map_or(0.0, |r| r.dt),
        }
    }

    fn snapshot(&self, model: &Model, u: &[f64], u_pull: f64) -> Snapshot {
        let segments = deformed_segments(model, &self.mesh.mesh.segment_nodes, u);
        // Rotation and thickness per node, from the first element of its segment that holds it
        // (as in `min_gap`); a node shared by two segments takes each segment's own section.
        let (mut rotations, mut thicknesses) = (Vec::new(), Vec::new());
        for (nodes, range) in self
            .mesh
            .mesh
            .segment_nodes
            .iter()
            .zip(&self.mesh.mesh.segment_elements)
        {
            let elements = &self.mesh.mesh.elements[range.clone()];
            let section = |n: usize| {
                elements.iter().find_map(|e| {
                    let k = e.nodes().iter().position(|&m| m == n)?;
                    let xi = crate::rod::shape::node_coordinates(e.order())[k];
                    Some((e.reference_angles()[k] + u[dof(n, 2)], e.thickness_at(xi)))
                })
            };
            let (th, h): (Vec<f64>, Vec<f64>) = nodes
                .iter()
                .map(|&n| section(n).unwrap_or((f64::NAN, f64::NAN)))
                .unzip();
            rotations.push(th);
            thicknesses.push(h);
        }
        Snapshot {
            u: u_pull,
            segments,
            rotations,
            thicknesses,
        }
    }

    fn control(&mut self, latest: &PullOffSample, u_pull: f64) -> Control {
        if self.u_detached.is_none() && latest.min_gap > self.detached_gap {
            self.u_detached = Some(u_pull);
        }
        match (self.stop_after_jump, self.u_detached) {
            (Some(d), Some(u0)) if u_pull >= u0 + d => Control::Stop,
            _ => Control::Continue,
        }
    }
}

/// The spatula model of a pull-off (rod, line load and, if asked, friction; shaft end held in
/// rotation, its displacement the velocity ramp along the pull) in its initial static
/// equilibrium, without mass or damping.
pub type AdheredSpatula = Adhered;

/// Build the pull-off model of `mesh` and solve its initial equilibrium: the pad adhering, the
/// shaft end in place ([`held_equilibrium`] with the velocity ramp and the stall fallback).
pub fn adhered_equilibrium(
    mesh: &SpatulaMesh,
    settings: &PullOffSettings,
) -> Result<AdheredSpatula> {
    held_equilibrium(mesh, settings, settings.ramp().motions(), true)
}

/// The spatula of `mesh` (rod, the line load of `settings` and its friction if it has one) with
/// its shaft end fixed in rotation and held by `motions` in x and y (the velocity ramp of a
/// pull-off, [`Ramp::motions`], or [`Motion::Fixed`] for a quasi-static study that drives it
/// otherwise), in static equilibrium: one load step of Newton
/// from the reference state with the trust region `max_newton_increment` and up to 100
/// iterations; where it stalls (a thin pad or a neck near the heel zipping onto the substrate)
/// and `after_stall` is set, the same static equations by pseudo-transient continuation.
pub fn held_equilibrium(
    mesh: &SpatulaMesh,
    settings: &PullOffSettings,
    motions: [Motion; 2],
    after_stall: bool,
) -> Result<AdheredSpatula> {
    Ok(equilibrium_and_meter(mesh, settings, motions, after_stall)?.0)
}

/// [`held_equilibrium`] with a handle on the friction effect's record (if it has one).
fn equilibrium_and_meter(
    mesh: &SpatulaMesh,
    settings: &PullOffSettings,
    motions: [Motion; 2],
    after_stall: bool,
) -> Result<(AdheredSpatula, Option<FrictionMeter>)> {
    let mut meter = None;
    let mut effects: Vec<Box<dyn Effect>> = vec![
        Box::new(mesh.mesh.elastic_rod()),
        Box::new(line_load_for(mesh, settings)?),
    ];
    if let Some(law) = settings.friction {
        let friction = friction_for(mesh, settings, law)?;
        meter = Some(friction.meter());
        effects.push(Box::new(friction));
    }
    let mut statics = StaticSettings {
        steps: 1,
        ..StaticSettings::default()
    };
    statics.newton.max_increment = Some(settings.max_newton_increment);
    statics.newton.max_iterations = 100;
    let start = adhered_start(
        mesh.mesh.nodes.clone(),
        effects,
        mesh.top,
        motions,
        &statics,
        after_stall,
    )?;
    Ok((start, meter))
}

/// Run a pull-off. `progress` is called with the fraction of the end displacement reached.
pub fn run_pulloff(
    geometry: &SpatulaGeometry,
    settings: &PullOffSettings,
    progress: &mut dyn FnMut(f64),
) -> Result<PullOffResult> {
    settings.validate()?;
    let mesh = geometry.build()?;
    let (start, friction) =
        equilibrium_and_meter(&mesh, settings, settings.ramp().motions(), true)?;
    let modal_frequency = |model: &Model, u0: &[f64]| match settings.modal_support {
        ModalSupport::PadFree => first_frequency(geometry),
        ModalSupport::Adhered => Ok(modal_analysis(model, u0, 1)?.omega[0]),
    };
    let recorder = Recorder {
        mesh: &mesh,
        substrate: 0.0,
        stop_after_jump: settings.stop_at_jump_off.then_some(settings.ramp_distance),
        detached_gap: DETACHED_GAP_R0 * settings.law.r0,
        u_detached: None,
        friction: friction.clone(),
    };
    let run = run_ramp(
        &settings.ramp(),
        start,
        mesh.top,
        modal_frequency,
        recorder,
        progress,
    )?;
    let curve = SpatulaPullOffCurve {
        samples: run.samples,
    };
    let analysis = curve.analyse(&settings.law);
    Ok(PullOffResult {
        omega1: run.omega1,
        c_s: run.c_s,
        curve,
        analysis,
        snapshots: run.snapshots,
        stats: run.stats,
        initial_iterations: run.initial_iterations,
        friction: friction.map(|m| m.read()),
    })
}
