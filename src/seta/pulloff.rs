//! The velocity-controlled pull-off of a seta (paper Sec. 5, Fig. 4 and 5).
//!
//! The seta ([`crate::seta::geometry`]) stands on the substrate `y = 0` with every tip attached:
//! each tip carries `N` spatulae acting through the fitted spatula law `N P(u, u_dot)` along the
//! substrate normal (paper eq. 15, [`crate::seta::tip_law`]), with `u` the tip's normal
//! displacement and `u_dot` its rate. The tips are otherwise free (no friction: the paper neglects
//! it, Sec. 4). Since `P(0, v) = 0` the undeformed seta is a static equilibrium; it is solved as
//! such (one Newton solve, a check) before the dynamics start.
//!
//! The top of the stalk is moved vertically, `u(t)` with the velocity ramped from 0 to `v` over
//! `T_ramp = 10 um / v` (paper Sec. 5, [`crate::model::Motion::VelocityRamp`]), while its rotation
//! and horizontal displacement stay fixed. The pull-off force `P` is the vertical reaction there.
//! Damping is stiffness-proportional Rayleigh damping, `c_m = 0` and `c_s = 2 zeta / omega_1` with
//! `zeta = 5 %` of the first mode; `omega_1` comes from a modal analysis with the boundary
//! conditions of the calibration in [`crate::seta::geometry`] (stalk top clamped, tips free), so a
//! calibrated geometry gives the paper's 2.29e5 rad/s and `c_s = 0.437 us`. The motion is
//! integrated with the consistent mass (paper Sec. 4-5) by generalized-alpha with
//! `rho_inf = 0.5` instead of the paper's Newmark (see [`SetaPullOffSettings::default`]).
//!
//! Tips detach one by one: a tip whose normal displacement reaches the law's `u_jump(u_dot)` in an
//! accepted step lets go for good ([`SpatulaTipLaw`] commits it); the step control locates each
//! release in time to [`SetaPullOffSettings::event_displacement_tol`] of pull displacement (see
//! *Event location* in [`crate::solve::dynamics`]), so the releases do not move with the step
//! sequence. With location the release is decided at the tip's current rate on converged states
//! only ([`JumpOffRate::Located`]); without it the jump-off is evaluated at the tip's rate of the
//! last accepted state ([`JumpOffRate::Committed`]; the force takes the current rate), because
//! with the current rate inside a solve the jump-off moves with the Newton iterate at small steps
//! and a tip hovering at its jump-off stalls the run (see [`JumpOffRate`]). The run continues past
//! the last
//! detachment to `end_displacement` (paper Fig. 4 shows the seta to u = 30 um), so the free seta's
//! damped ringing is part of the record. Jump-off is data: [`SetaPullOffCurve::analyse`] gives
//! `P_max`, where it occurs, the detach events and `u_jump`, the pull displacement at which the last
//! tip detached.
//!
//! Units: SI (m, N, s).

use super::geometry::{first_frequency, Seta, SetaGeometry, TipSupport};
use super::tip_law::{JumpOffRate, SpatulaLaw, SpatulaTipLaw, TipNode};
use crate::model::{dof, Effect, Model, Motion};
use crate::protocol::{adhered_start, deformed_segments, run_ramp, Ramp, RampRecord, RampState};
use crate::solve::{DynamicSettings, Integrator, NewtonSettings, RunStats, StaticSettings};
use crate::{Error, Result};

/// Default location of a tip release in time, as a pull displacement \[m\]: 0.01 nm, 1/2000 of the
/// default 20 nm step (about 11 bisections per release). A release located to `tol` lets the
/// tip's force act for at most `tol / v` beyond it, an impulse `N P_jump tol / v`: at this value
/// 5e-4 of what a delay of one default step gives, so the release sequence no longer moves with
/// the step sequence (the step ladders of `figures/accuracy`, and its `seta3d_convergence.md`).
pub const EVENT_DISPLACEMENT_TOL: f64 = 1e-11;

/// Settings of a seta pull-off run.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SetaPullOffSettings {
    /// Pull-off velocity v [m/s] (paper Sec. 5: 0.01 ... 1 m/s).
    pub velocity: f64,
    /// Distance over which the velocity ramps up, T_ramp = ramp_distance / v \[m\] (paper Sec. 5:
    /// 10 um for the seta).
    pub ramp_distance: f64,
    /// Pull displacement at which the run ends \[m\] (paper Fig. 4: 30 um).
    pub end_displacement: f64,
    /// Damping ratio of mode 1 (paper Sec. 5: 5 %).
    pub damping_ratio: f64,
    /// Largest pull displacement per time step \[m\] (sets dt_max = this / v).
    pub max_displacement_step: f64,
    /// Tip releases are located in time to this pull displacement \[m\]
    /// (`dynamics.event_time_tol = this / v`; default [`EVENT_DISPLACEMENT_TOL`]; `None`: a tip
    /// lets go at the end of the step in which it passes its jump-off).
    #[serde(default)]
    pub event_displacement_tol: Option<f64>,
    /// Time stepping (dt_max is overridden by `max_displacement_step / v` if smaller).
    pub dynamics: DynamicSettings,
    /// Pull displacements at which the deformed shape is recorded \[m\] (paper Fig. 4).
    pub snapshots: Vec<f64>,
}

impl Default for SetaPullOffSettings {
    fn default() -> Self {
        SetaPullOffSettings {
            velocity: 0.1,
            ramp_distance: 10e-6,    // paper Sec. 5
            end_displacement: 32e-6, // past the paper's last frame, 30 um
            damping_ratio: crate::seta::geometry::DAMPING_RATIO_PAPER,
            max_displacement_step: 20e-9,
            event_displacement_tol: Some(EVENT_DISPLACEMENT_TOL),
            dynamics: DynamicSettings {
                // Generalized-alpha with rho_inf = 0.5 rather than Newmark's average acceleration
                // (the spatula, src/spatula/pulloff.rs, uses 0.9 for the same reason): the trapezoidal
                // rule is not L-stable, so the stiff, heavily overdamped modes (zeta = c_s omega
                // / 2 >> 1) and the tips' snap modes that a tip release excites ring at the
                // Nyquist frequency instead of decaying, and the reaction P carries that ringing
                // (measured with Newmark: P alternating between 0 and 1.5 uN step by step after a
                // detachment at 0.1 m/s, then a blow-up; with rho_inf = 0.9 the ringing after a
                // snap at 0.01 m/s, dt = 1 us, stalled the step control at 13.3 um). The seta's
                // resolved motion (omega_1 dt <= 0.23) loses little to rho_inf = 0.5.
                integrator: Integrator::GeneralizedAlpha { rho_inf: 0.5 },
                dt_initial: 1e-9,
                dt_max: 1e-6,
                dt_min: 1e-16,
                easy_iterations: 5,
                growth: 1.5,
                newton: NewtonSettings {
                    max_iterations: 30,
                    rel_tol: 1e-9,
                    ..NewtonSettings::default()
                },
                ..DynamicSettings::default()
            },
            snapshots: vec![],
        }
    }
}

impl SetaPullOffSettings {
    /// Check the settings.
    pub fn validate(&self) -> Result<()> {
        self.ramp().validate("seta_pulloff")
    }

    /// The velocity ramp of paper Sec. 5.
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
            max_newton_increment: None,
            event_displacement_tol: self.event_displacement_tol,
            dynamics: &self.dynamics,
            snapshots: &self.snapshots,
            direction: crate::protocol::NORMAL_PULL,
        }
    }
}

/// One recorded instant of a seta pull-off.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SetaSample {
    /// Time \[s\].
    pub time: f64,
    /// Pull displacement of the stalk top \[m\].
    pub u: f64,
    /// Pull-off force P: the vertical reaction at the stalk top \[N\].
    pub p: f64,
    /// Sum of the tip adhesion forces `sum N P_tip` \[N\] (P less inertia and damping).
    pub tip_force: f64,
    /// Tips still attached.
    pub attached: usize,
    /// Largest normal displacement of an attached tip \[m\] (0 when none is attached).
    pub max_tip_u: f64,
    /// Newton iterations of the step.
    pub iterations: usize,
    /// Step size \[s\].
    pub dt: f64,
}

/// A tip letting go.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct DetachEvent {
    /// Index of the tip in [`Seta::tip_nodes`].
    pub tip: usize,
    /// Its mesh node.
    pub node: usize,
    /// Time of the accepted step at which it detached \[s\].
    pub time: f64,
    /// Pull displacement of the stalk top then \[m\].
    pub u: f64,
    /// The tip's normal displacement then \[m\].
    pub tip_u: f64,
    /// The tip's normal rate then [m/s].
    pub tip_rate: f64,
}

/// The deformed seta at one pull displacement; `P` is a node position, `[x, y]` in the plane
/// (the 3-D seta's `[x, y, z]` in [`super::pulloff3d::Seta3Snapshot`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SetaSnapshot<P = [f64; 2]> {
    /// Pull displacement \[m\].
    pub u: f64,
    /// Node positions \[m\] per branch (mesh segment), in order along it.
    pub segments: Vec<Vec<P>>,
    /// Per tip: still attached?
    pub attached: Vec<bool>,
}

/// A recorded seta pull-off curve.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SetaPullOffCurve {
    /// Samples, the initial equilibrium first.
    pub samples: Vec<SetaSample>,
    /// Detach events in order.
    pub detachments: Vec<DetachEvent>,
    /// Number of tips.
    pub tips: usize,
}

/// Headline numbers of a seta pull-off curve.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SetaPullOffAnalysis {
    /// Maximum pull-off force \[N\].
    pub p_max: f64,
    /// Pull displacement at P_max \[m\].
    pub u_at_p_max: f64,
    /// Pull displacement at which the first tip detached \[m\] (NaN if none did).
    pub u_first_detach: f64,
    /// Pull displacement at which the last tip detached \[m\] (NaN if some never did).
    pub u_jump: f64,
    /// Tips detached by the end of the run.
    pub detached: usize,
}

impl SetaPullOffCurve {
    /// P_max, where it is, and the first and last detachments.
    pub fn analyse(&self) -> SetaPullOffAnalysis {
        let (mut p_max, mut u_at) = (f64::NEG_INFINITY, f64::NAN);
        for s in &self.samples {
            if s.p > p_max {
                p_max = s.p;
                u_at = s.u;
            }
        }
        let detached = self.detachments.len();
        SetaPullOffAnalysis {
            p_max,
            u_at_p_max: u_at,
            u_first_detach: self.detachments.first().map_or(f64::NAN, |d| d.u),
            u_jump: if detached == self.tips {
                self.detachments.last().map_or(f64::NAN, |d| d.u)
            } else {
                f64::NAN
            },
            detached,
        }
    }
}

/// Everything a seta pull-off run produces.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SetaPullOffResult {
    /// First angular frequency (stalk top clamped, tips free) [rad/s].
    pub omega1: f64,
    /// Stiffness-proportional damping coefficient c_s \[s\].
    pub c_s: f64,
    /// Number of tips and of spatulae the seta stands for.
    pub tips: usize,
    /// Spatulae per tip N.
    pub group_size: f64,
    /// The recorded curve.
    pub curve: SetaPullOffCurve,
    /// Its analysis.
    pub analysis: SetaPullOffAnalysis,
    /// Deformed shapes: the initial state, then the requested displacements.
    pub snapshots: Vec<SetaSnapshot>,
    /// Time-stepping statistics.
    pub stats: RunStats,
    /// Newton iterations of the initial static equilibrium.
    pub initial_iterations: usize,
}

/// The tips' state as a pull-off records it, mirroring the commit rule of [`SpatulaTipLaw`] on
/// the same accepted states (a tip lets go when its normal displacement reaches `u_jump` at the
/// rate of the last accepted state): the sum of the tip forces, the largest attached tip
/// displacement and the detach events. Shared by the planar and the 3-D seta.
pub(crate) struct TipTracker<'a> {
    /// The tips' mesh nodes.
    pub nodes: Vec<usize>,
    /// Spatulae per tip N.
    pub group_size: f64,
    /// The spatula law.
    pub law: &'a SpatulaLaw,
    /// Per tip: still attached?
    pub attached: Vec<bool>,
    /// Per tip: the rate of the last accepted state (the law's rate argument).
    pub rate: Vec<f64>,
    /// The detach events so far.
    pub detachments: Vec<DetachEvent>,
}

impl<'a> TipTracker<'a> {
    /// Every tip attached, at rest.
    pub fn new(nodes: Vec<usize>, group_size: f64, law: &'a SpatulaLaw) -> Self {
        let n = nodes.len();
        TipTracker {
            nodes,
            group_size,
            law,
            attached: vec![true; n],
            rate: vec![0.0; n],
            detachments: Vec::new(),
        }
    }

    /// `(sum N P, largest attached tip displacement)` for the tips' normal displacements `u` and
    /// rates `v`.
    pub fn state(&self, u: &[f64], v: &[f64]) -> (f64, f64) {
        let (mut force, mut max_u) = (0.0, 0.0f64);
        for (i, &a) in self.attached.iter().enumerate() {
            if a {
                let uj = self.law.u_jump(self.rate[i]).0;
                force += self.group_size * self.law.eval_with_jump_at(u[i], v[i], uj).p;
                max_u = max_u.max(u[i]);
            }
        }
        (force, max_u)
    }

    /// Record the accepted state at `time` and pull displacement `u_pull` (tip displacements `u`,
    /// rates `v`): the tip state before the release check (the tip law's commit ran on the
    /// same state), then the releases, then the committed rates. Returns `(sum N P, largest
    /// attached tip displacement, tips attached)`.
    pub fn accept(&mut self, time: f64, u_pull: f64, u: &[f64], v: &[f64]) -> (f64, f64, usize) {
        let (tip_force, max_tip_u) = self.state(u, v);
        for (i, &n) in self.nodes.iter().enumerate() {
            if self.attached[i] && u[i] >= self.law.u_jump(self.rate[i]).0 {
                self.attached[i] = false;
                self.detachments.push(DetachEvent {
                    tip: i,
                    node: n,
                    time,
                    u: u_pull,
                    tip_u: u[i],
                    tip_rate: v[i],
                });
            }
        }
        self.rate.copy_from_slice(v);
        let attached = self.attached.iter().filter(|&&a| a).count();
        (tip_force, max_tip_u, attached)
    }
}

/// What a seta pull-off records ([`crate::protocol::RampRecord`]): the curve with the tips'
/// state, the detach events, and the deformed seta.
struct Recorder<'a> {
    seta: &'a Seta,
    tips: TipTracker<'a>,
}

impl Recorder<'_> {
    /// The tips' normal displacements and rates.
    fn tip_values(&self, u: &[f64], v: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let dofs: Vec<usize> = self.seta.tip_nodes.iter().map(|&n| dof(n, 1)).collect();
        (
            dofs.iter().map(|&d| u[d]).collect(),
            dofs.iter().map(|&d| v[d]).collect(),
        )
    }
}

impl RampRecord for Recorder<'_> {
    type Sample = SetaSample;
    type Snapshot = SetaSnapshot;

    fn sample(&mut self, at: &RampState) -> SetaSample {
        let (u_pull, p) = (at.u_pull, at.p);
        let (tu, tv) = self.tip_values(at.u, at.v);
        let Some(rec) = at.step else {
            let (tip_force, max_tip_u) = self.tips.state(&tu, &tv);
            return SetaSample {
                time: 0.0,
                u: u_pull,
                p,
                tip_force,
                attached: self.tips.attached.len(),
                max_tip_u,
                iterations: 0,
                dt: 0.0,
            };
        };
        let (tip_force, max_tip_u, attached) = self.tips.accept(rec.time, u_pull, &tu, &tv);
        SetaSample {
            time: rec.time,
            u: u_pull,
            p,
            tip_force,
            attached,
            max_tip_u,
            iterations: rec.iterations,
            dt: rec.dt,
        }
    }

    fn snapshot(&self, model: &Model, u: &[f64], u_pull: f64) -> SetaSnapshot {
        SetaSnapshot {
            u: u_pull,
            segments: deformed_segments(model, &self.seta.mesh.segment_nodes, u),
            attached: self.tips.attached.clone(),
        }
    }
}

/// Run a seta pull-off with the spatula `law` on every tip. `progress` is called with the fraction
/// of the end displacement reached.
pub fn run_seta_pulloff(
    geometry: &SetaGeometry,
    law: &SpatulaLaw,
    settings: &SetaPullOffSettings,
    progress: &mut dyn FnMut(f64),
) -> Result<SetaPullOffResult> {
    settings.validate()?;
    let seta = geometry.build()?;
    let tips: Vec<TipNode> = seta
        .tip_nodes
        .iter()
        .map(|&n| TipNode {
            node: n,
            normal_dof: dof(n, 1),
            u0: 0.0, // the seta starts undeformed on the substrate
        })
        .collect();
    let tip_law = SpatulaTipLaw::new(tips, law.clone(), seta.group_size)?.with_jump_off_rate(
        if settings.event_displacement_tol.is_some() {
            JumpOffRate::Located
        } else {
            JumpOffRate::Committed
        },
    );
    let effects: Vec<Box<dyn Effect>> = vec![Box::new(seta.mesh.elastic_rod()), Box::new(tip_law)];
    // The initial state: static equilibrium with all tips attached and the top in place (P = 0 at
    // u = 0, so it is the undeformed seta; solved as a check).
    let statics = StaticSettings {
        steps: 1,
        ..StaticSettings::default()
    };
    let start = adhered_start(
        seta.mesh.nodes.clone(),
        effects,
        seta.top_node,
        settings.ramp().motions(),
        &statics,
        false,
    )?;
    // The modal boundary conditions of the calibration: stalk top clamped, tips free.
    let first_frequency = |_: &Model, _: &[f64]| first_frequency(&seta, TipSupport::Free);
    let recorder = Recorder {
        seta: &seta,
        tips: TipTracker::new(seta.tip_nodes.clone(), seta.group_size, law),
    };
    let run = run_ramp(
        &settings.ramp(),
        start,
        seta.top_node,
        first_frequency,
        recorder,
        progress,
    )?;
    // The recorder's detachments must be the tip law's own (same rule, same accepted states).
    let law_count = run
        .model
        .effects()
        .iter()
        .find(|e| e.name() == "spatula_tip_law")
        .and_then(|e| e.active_count());
    let recorded = run.record.tips.attached.iter().filter(|&&a| a).count();
    if law_count != Some(recorded) {
        return Err(Error::invalid(
            "seta_pulloff",
            format!("{law_count:?} attached in the law, {recorded} recorded"),
            "the recorded detachments must match the tip law's state",
        ));
    }
    let curve = SetaPullOffCurve {
        samples: run.samples,
        detachments: run.record.tips.detachments,
        tips: seta.tip_nodes.len(),
    };
    let analysis = curve.analyse();
    Ok(SetaPullOffResult {
        omega1: run.omega1,
        c_s: run.c_s,
        tips: seta.tip_nodes.len(),
        group_size: seta.group_size,
        curve,
        analysis,
        snapshots: run.snapshots,
        stats: run.stats,
        initial_iterations: run.initial_iterations,
    })
}
