//! The velocity-controlled pull-off of the 3-D seta (paper Sec. 5, Fig. 4 and 5) on the 3-D rod.
//!
//! The protocol is the planar seta's ([`super::pulloff`]): every tip starts attached on `y = 0`
//! and carries `N P(u, u_dot)` along the substrate normal through the same tip effect
//! ([`SpatulaTipLaw`], releases located in time as in the planar seta), acting on the tips' `u_y`
//! dofs through
//! [`crate::rod3d::dynamics::Extras3::effects`]; the tips are otherwise free (no friction). The
//! stalk top is clamped (all six dofs) and moved along `+y` with the velocity ramped from 0 to `v`
//! over `T_ramp = 10 um / v`; the pull-off force P is the vertical reaction there (inertia and
//! damping included). Damping: the paper's `C = c_s K_el,0` (Sec. 4, the planar seta's form;
//! [`StiffnessDamping::ReferenceTangent`]) with `c_s = 2 zeta / omega_1`, `omega_1` from the modal
//! analysis of the calibration (stalk top clamped, tips free). The undeformed seta is an equilibrium (`P(0, v)
//! = 0`), so the run starts from it at rest.
//!
//! **Time integration.** The Simo-Vu-Quoc Newmark scheme of [`crate::rod3d::dynamics`] with `gamma
//! = 0.6`, `beta = (gamma + 1/2)^2 / 4 = 0.3025` ([`Seta3PullOffSettings::default`]): the planar
//! seta needs numerical dissipation of the stiff modes a tip release excites (its generalized-alpha,
//! `rho_inf = 0.5`; with the trapezoidal rule the reaction rings step by step after a release), and
//! the 3-D rod has no generalized-alpha. Newmark with `gamma > 1/2` damps the unresolved modes
//! (amplification `-(1 - gamma)/gamma = -2/3` per step for a stiff, overdamped mode) at the price
//! of first-order accuracy: it adds a damping ratio of about `(gamma - 1/2) omega h / 2` to a
//! resolved mode, 0.23 % for mode 1 at the default steps at 0.1 m/s (`omega_1 h = 0.046`), beside
//! the physical 5 %. Fixed steps of `max_displacement_step / v` (the planar seta's `dt_max`, which its
//! runs take almost throughout), halved when Newton fails and doubled back after, and bisected
//! where a tip lets go until the release is located to `event_displacement_tol`.
//!
//! **Beyond the paper** ([`run_seta3_protocol`]): a [`SetaProtocol`] pushes the stalk top towards
//! the substrate and drags it along before the pull, and the tips may carry friction along the
//! substrate ([`crate::seta::tip_law::friction`]); the steps of a protocol run end at every kink of
//! its prescribed motions, and every accepted state records both force components
//! ([`ProtocolSample`]). Without a protocol the run is the paper's, step for step.
//!
//! Units: SI (m, N, s).

use super::geometry::{stiffness_damping_coefficient, TipSupport};
use super::geometry3d::{Seta3, Seta3Geometry};
use super::pulloff::{SetaPullOffAnalysis, SetaPullOffCurve, SetaSample, TipTracker};
use super::tip_law::{JumpOffRate, SpatulaLaw, SpatulaTipLaw, TipFrictionLaw, TipNode};
use crate::model::{Effect, Motion};
use crate::rod3d::dynamics::{
    Dyn3Settings, Dyn3Stats, Extras3, Ledger3, Prescribed3, Rates3, Rod3Dynamics, StiffnessDamping,
};
use crate::rod3d::element::NODE_DOFS;
use crate::{Error, Result};
use nalgebra::Vector3;

/// Settings of a 3-D seta pull-off.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Seta3PullOffSettings {
    /// Pull-off velocity v [m/s] (paper Sec. 5: 0.01 ... 1 m/s).
    pub velocity: f64,
    /// Distance over which the velocity ramps up, T_ramp = ramp_distance / v \[m\] (paper: 10 um).
    pub ramp_distance: f64,
    /// Pull displacement at which the run ends \[m\].
    pub end_displacement: f64,
    /// Damping ratio of mode 1 (paper Sec. 5: 5 %).
    pub damping_ratio: f64,
    /// Pull displacement per time step \[m\] (the step is this / v).
    pub max_displacement_step: f64,
    /// Newmark gamma (beta = (gamma + 1/2)^2 / 4), in [1/2, 1].
    pub gamma: f64,
    /// Smallest step before the run fails \[s\].
    pub dt_min: f64,
    /// Newton iterations per attempt.
    pub max_iterations: usize,
    /// Relative residual tolerance of Newton.
    pub rel_tol: f64,
    /// Tip releases are located in time to this pull displacement \[m\], as in the planar seta
    /// ([`super::pulloff::SetaPullOffSettings::event_displacement_tol`]; default
    /// [`super::pulloff::EVENT_DISPLACEMENT_TOL`]); `None`: a tip lets go at the end of the step in
    /// which it passes its jump-off (lagged by the committed rate).
    #[serde(default)]
    pub event_displacement_tol: Option<f64>,
    /// Pull displacements at which the deformed seta is recorded \[m\] (paper Fig. 4).
    pub snapshots: Vec<f64>,
}

impl Default for Seta3PullOffSettings {
    fn default() -> Self {
        Seta3PullOffSettings {
            velocity: 0.1,
            ramp_distance: 10e-6,    // paper Sec. 5
            end_displacement: 32e-6, // past the paper's last frame, 30 um
            damping_ratio: super::geometry::DAMPING_RATIO_PAPER,
            max_displacement_step: 20e-9, // the planar seta's
            gamma: 0.6,                   // module docs
            dt_min: 1e-16,
            max_iterations: 30,
            rel_tol: 1e-9,
            event_displacement_tol: Some(super::pulloff::EVENT_DISPLACEMENT_TOL),
            snapshots: vec![],
        }
    }
}

impl Seta3PullOffSettings {
    /// Check the settings; errors name the field, its value and the rule.
    pub fn validate(&self) -> Result<()> {
        use crate::error::require_positive;
        require_positive("seta3_pulloff.velocity", self.velocity, "m/s")?;
        require_positive("seta3_pulloff.ramp_distance", self.ramp_distance, "m")?;
        require_positive("seta3_pulloff.end_displacement", self.end_displacement, "m")?;
        require_positive(
            "seta3_pulloff.max_displacement_step",
            self.max_displacement_step,
            "m",
        )?;
        require_positive("seta3_pulloff.dt_min", self.dt_min, "s")?;
        if !(self.damping_ratio.is_finite() && self.damping_ratio >= 0.0) {
            return Err(Error::invalid(
                "seta3_pulloff.damping_ratio",
                self.damping_ratio,
                "must be finite and >= 0",
            ));
        }
        if !(0.5..=1.0).contains(&self.gamma) {
            return Err(Error::invalid(
                "seta3_pulloff.gamma",
                self.gamma,
                "Newmark gamma must lie in [1/2, 1]",
            ));
        }
        if self.max_iterations == 0 {
            return Err(Error::invalid(
                "seta3_pulloff.max_iterations",
                0,
                "must be at least 1",
            ));
        }
        if let Some(tol) = self.event_displacement_tol {
            require_positive("seta3_pulloff.event_displacement_tol", tol, "m")?;
        }
        require_positive("seta3_pulloff.rel_tol", self.rel_tol, "-")
    }

    /// The velocity ramp (paper Sec. 5).
    pub fn motion(&self) -> Motion {
        Motion::pull_off_ramp(self.velocity, self.ramp_distance)
    }
}

/// A loading protocol before the pull (beyond the paper, after the single-seta experiments of
/// Autumn et al., Nature 2000): the stalk top is pushed towards the substrate by `preload`, then
/// dragged along it by `drag` (positive: along `-x`, away from the tips, which lie at `+x`, so
/// the stalk's lean flattens and the tips trail, the direction in which a seta grips; negative:
/// along `+x`, over the tips), then pulled away as in the paper's
/// protocol (velocity ramped from 0 to `v` over `ramp_distance`) until the pull displacement, the
/// top's height above its start, reaches `end_displacement`. Each leg's speed ramps linearly up
/// and down over `leg_ramp`, so the velocity of the top is continuous throughout
/// ([`Motion::VelocityPath`]).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SetaProtocol {
    /// Normal displacement of the stalk top towards the substrate before the drag \[m\] (>= 0).
    pub preload: f64,
    /// Displacement of the stalk top along `-x` before the pull \[m\] (negative: along `+x`).
    pub drag: f64,
    /// Speed of the preload and drag legs [m/s].
    pub leg_velocity: f64,
    /// Distance over which each leg's speed ramps up, and again down \[m\].
    pub leg_ramp: f64,
}

impl SetaProtocol {
    /// Check the protocol; errors name `seta_protocol.<field>`, its value and the rule.
    pub fn validate(&self) -> Result<()> {
        use crate::error::{require_non_negative, require_positive};
        require_non_negative("seta_protocol.preload", self.preload, "m")?;
        if !self.drag.is_finite() {
            return Err(Error::invalid(
                "seta_protocol.drag",
                self.drag,
                "must be finite [m]",
            ));
        }
        require_positive("seta_protocol.leg_velocity", self.leg_velocity, "m/s")?;
        require_positive("seta_protocol.leg_ramp", self.leg_ramp, "m")?;
        for (field, d) in [("preload", self.preload), ("drag", self.drag)] {
            if d != 0.0 && d.abs() < self.leg_ramp {
                return Err(Error::invalid(
                    format!("seta_protocol.{field}"),
                    d,
                    format!(
                        "a leg must be at least its ramp, leg_ramp = {:e} m, long (or 0)",
                        self.leg_ramp
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The motions of the stalk top's `x` and `y` dofs for a pull at `settings`, the times at
    /// which the legs end (preload, drag), and the time at which the pull displacement reaches
    /// `settings.end_displacement`.
    pub fn motions(&self, settings: &Seta3PullOffSettings) -> Result<([Motion; 2], [f64; 2], f64)> {
        self.validate()?;
        let (vl, tr) = (self.leg_velocity, self.leg_ramp / self.leg_velocity);
        // a leg of distance d at speed vl with ramps tr: d = vl (T - tr)
        let leg = |d: f64| if d != 0.0 { d.abs() / vl + tr } else { 0.0 };
        let t1 = leg(self.preload);
        let t2 = t1 + leg(self.drag);
        let vd = -vl * self.drag.signum();
        let (v, t_ramp) = (
            settings.velocity,
            settings.ramp_distance / settings.velocity,
        );
        let mut y = vec![(0.0, 0.0)];
        if self.preload > 0.0 {
            y.extend([(tr, -vl), (t1 - tr, -vl), (t1, 0.0)]);
        }
        if t2 > t1 {
            y.push((t2, 0.0));
        }
        y.push((t2 + t_ramp, v));
        let x = if self.drag != 0.0 {
            let mut x = vec![(0.0, 0.0)];
            if t1 > 0.0 {
                x.push((t1, 0.0));
            }
            x.extend([(t1 + tr, vd), (t2 - tr, vd), (t2, 0.0)]);
            Motion::velocity_path(&x)?
        } else {
            Motion::Fixed
        };
        // after the pull's ramp the height is -preload + v t_ramp / 2 + v (t - t2 - t_ramp)
        let rise = settings.end_displacement + self.preload;
        let t_end = if rise >= 0.5 * v * t_ramp {
            t2 + t_ramp + (rise - 0.5 * v * t_ramp) / v
        } else {
            t2 + (2.0 * t_ramp * rise / v).sqrt()
        };
        Ok(([x, Motion::velocity_path(&y)?], [t1, t2], t_end))
    }
}

/// One accepted state of a 3-D seta run under a [`SetaProtocol`] (or the plain pull).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ProtocolSample {
    /// Time \[s\].
    pub time: f64,
    /// Stalk top's displacement along `x` \[m\] (negative in the drag).
    pub u_x: f64,
    /// Stalk top's displacement along `y` \[m\] (negative in the preload).
    pub u_y: f64,
    /// Shear force: the support's force on the stalk top along `+x`, negated \[N\]; positive when
    /// the seta resists a drag along `-x`.
    pub shear: f64,
    /// Normal force: the support's force along `+y` \[N\]; positive when pulling away, negative
    /// under the preload.
    pub normal: f64,
    /// Tips attached.
    pub attached: usize,
    /// Attached tips slipping along the substrate.
    pub slipping: usize,
    /// Work dissipated by the tips' slip so far \[J\].
    pub slip_dissipated: f64,
}

/// The deformed 3-D seta at one pull displacement.
pub type Seta3Snapshot = super::pulloff::SetaSnapshot<[f64; 3]>;

/// Everything a 3-D seta pull-off produces.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Seta3PullOffResult {
    /// First angular frequency (stalk top clamped, tips free) [rad/s].
    pub omega1: f64,
    /// Stiffness-proportional damping coefficient c_s \[s\].
    pub c_s: f64,
    /// Number of tips.
    pub tips: usize,
    /// Spatulae per tip N.
    pub group_size: f64,
    /// The recorded curve (the planar seta's types).
    pub curve: SetaPullOffCurve,
    /// Its analysis.
    pub analysis: SetaPullOffAnalysis,
    /// Deformed shapes: the initial state, then the requested displacements.
    pub snapshots: Vec<Seta3Snapshot>,
    /// Every accepted state with both force components at the stalk top.
    #[serde(skip)]
    pub protocol: Vec<ProtocolSample>,
    /// Accepted steps, rejections, Newton iterations, step range.
    #[serde(skip)]
    pub stats: Dyn3Stats,
    /// The energy ledger at the end.
    #[serde(skip)]
    pub ledger: Ledger3,
}

fn snapshot(seta: &Seta3, x: &[Vector3<f64>], u: f64, attached: &[bool]) -> Seta3Snapshot {
    Seta3Snapshot {
        u,
        segments: seta
            .branch_nodes
            .iter()
            .map(|b| b.iter().map(|&i| [x[i].x, x[i].y, x[i].z]).collect())
            .collect(),
        attached: attached.to_vec(),
    }
}

/// Run a 3-D seta pull-off with the spatula `law` on every tip. `progress` is called with the
/// fraction of the end displacement reached.
pub fn run_seta3_pulloff(
    geometry: &Seta3Geometry,
    law: &SpatulaLaw,
    settings: &Seta3PullOffSettings,
    progress: &mut dyn FnMut(f64),
) -> Result<Seta3PullOffResult> {
    run_seta3(geometry, law, None, settings, None, progress)
}

/// Run the 3-D seta under `protocol` (preload, drag, pull; [`SetaProtocol`]) with the spatula
/// `law` on every tip along the normal and, if given, `friction` along the substrate
/// ([`crate::seta::tip_law::friction`]; without it the tips slide freely, as in the paper).
/// `progress` is called with the fraction of the run's time reached.
pub fn run_seta3_protocol(
    geometry: &Seta3Geometry,
    law: &SpatulaLaw,
    friction: Option<TipFrictionLaw>,
    settings: &Seta3PullOffSettings,
    protocol: &SetaProtocol,
    progress: &mut dyn FnMut(f64),
) -> Result<Seta3PullOffResult> {
    run_seta3(geometry, law, friction, settings, Some(protocol), progress)
}

fn run_seta3(
    geometry: &Seta3Geometry,
    law: &SpatulaLaw,
    friction: Option<TipFrictionLaw>,
    settings: &Seta3PullOffSettings,
    protocol: Option<&SetaProtocol>,
    progress: &mut dyn FnMut(f64),
) -> Result<Seta3PullOffResult> {
    settings.validate()?;
    let seta = geometry.build()?;
    let omega1 = seta.frequencies(TipSupport::Free, 1)?[0];
    let c_s = stiffness_damping_coefficient(omega1, settings.damping_ratio);
    let tip_dofs = seta.tip_normal_dofs();
    let tips: Vec<TipNode> = seta
        .tip_nodes
        .iter()
        .zip(&tip_dofs)
        .map(|(&node, &normal_dof)| TipNode {
            node,
            normal_dof,
            u0: 0.0, // the seta starts undeformed on the substrate
        })
        .collect();
    let mut tip_law = SpatulaTipLaw::new(tips, law.clone(), seta.group_size)?.with_jump_off_rate(
        if settings.event_displacement_tol.is_some() {
            JumpOffRate::Located
        } else {
            JumpOffRate::Committed
        },
    );
    if let Some(f) = friction {
        let dofs = seta
            .tip_nodes
            .iter()
            .map(|&n| vec![NODE_DOFS * n, NODE_DOFS * n + 2])
            .collect();
        tip_law = tip_law.with_friction(f, dofs)?;
    }
    let meter = tip_law.friction_meter();
    let mut model = seta.model.clone();
    model.clamp(seta.top_node);
    let dragged = NODE_DOFS * seta.top_node;
    let pulled = dragged + 1;
    // a protocol's steps end where a leg ends and wherever the prescribed acceleration jumps
    // (the plain pull keeps the paper's steps, through its ramp's end)
    let (motion, drag_motion, pull_start, mut kinks, t_end) = match protocol {
        None => {
            let motion = settings.motion();
            let t_end = motion
                .time_of_displacement(settings.end_displacement)
                .expect("a velocity ramp reaches every displacement");
            (motion, None, 0.0, vec![], t_end)
        }
        Some(p) => {
            let ([x, y], [_, t_drag], t_end) = p.motions(settings)?;
            let mut kinks = x.kinks();
            kinks.extend(y.kinks());
            (y, (x != Motion::Fixed).then_some(x), t_drag, kinks, t_end)
        }
    };
    kinks.sort_by(f64::total_cmp);
    kinks.dedup();
    let dt = settings.max_displacement_step / settings.velocity;
    let gamma = settings.gamma;
    let dyn_settings = Dyn3Settings {
        beta: 0.25 * (gamma + 0.5) * (gamma + 0.5),
        gamma,
        dt,
        dt_min: settings.dt_min,
        dt_max: dt,
        error_tol: None,
        alpha_m: 0.0,
        beta_k: c_s,
        stiffness_damping: StiffnessDamping::ReferenceTangent,
        max_iterations: settings.max_iterations,
        rel_tol: settings.rel_tol,
        // the tips' force scale, the most all tips can carry: once every tip has let go, the
        // forces of the ringing seta fall towards the residual's round-off and a purely relative
        // test cannot pass. One tip's peak (the floor until 2026-12-25) put the tolerance at
        // 5.5e-16 N, below that round-off (6-9e-16 N measured at 0.5 m/s after the last
        // release), where 524 attempts ran all their iterations and failed: 12,318 iterations
        // beside 16,467 in accepted steps, 67 s. With all 16 tips' peak (8.8e-15 N): 1336 beside
        // 4286, 17 s, P_max and u_jump the same to 2e-9 (measured with 10 tips' peak).
        force_floor: seta.tip_nodes.len() as f64 * seta.group_size * law.peak(1.0, 200).0,
        event_time_tol: settings
            .event_displacement_tol
            .map(|tol| tol / settings.velocity),
        ..Dyn3Settings::default()
    };
    let n = model.n_nodes();
    let extras = Extras3 {
        prescribed: std::iter::once(Prescribed3 {
            dof: pulled,
            motion,
        })
        .chain(drag_motion.map(|motion| Prescribed3 {
            dof: dragged,
            motion,
        }))
        .collect(),
        effects: vec![Box::new(tip_law) as Box<dyn Effect>],
        sparse: true,
        ..Extras3::default()
    };
    let mut dynamics = Rod3Dynamics::with_extras(
        &model,
        model.reference.clone(),
        vec![Vector3::zeros(); n],
        vec![Vector3::zeros(); n],
        dyn_settings,
        extras,
    )?;
    // snapshot times: where the pull reaches each displacement (for a protocol, on its last leg)
    let pull_from = protocol.map_or(0.0, |p| -p.preload);
    let mut pending: std::collections::VecDeque<(f64, f64)> = settings
        .snapshots
        .iter()
        .copied()
        .filter(|&s| s > 0.0 && s <= settings.end_displacement)
        .filter_map(|s| {
            settings
                .motion()
                .time_of_displacement(s - pull_from)
                .map(|t| (pull_start + t, s))
        })
        .collect();
    pending
        .make_contiguous()
        .sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut stops: std::collections::VecDeque<f64> = kinks.into_iter().collect();

    let mut tracker = TipTracker::new(seta.tip_nodes.clone(), seta.group_size, law);
    let y0 = seta.model.reference.x[seta.top_node].y;
    let tip_values = |x: &[Vector3<f64>], r: &Rates3| -> (Vec<f64>, Vec<f64>) {
        seta.tip_nodes
            .iter()
            .map(|&i| (x[i].y - seta.model.reference.x[i].y, r.v[i].y))
            .unzip()
    };
    let (tu, tv) = tip_values(&dynamics.state.x, &dynamics.rates);
    let (tip_force, max_tip_u) = tracker.state(&tu, &tv);
    let mut samples = vec![SetaSample {
        time: 0.0,
        u: 0.0,
        p: dynamics.reaction(pulled),
        tip_force,
        attached: seta.tip_nodes.len(),
        max_tip_u,
        iterations: 0,
        dt: 0.0,
    }];
    let mut snapshots = vec![snapshot(&seta, &dynamics.state.x, 0.0, &tracker.attached)];
    let x0 = seta.model.reference.x[seta.top_node].x;
    let protocol_sample = |d: &Rod3Dynamics, attached: usize| {
        let record = meter.as_ref().map(|m| m.read()).unwrap_or_default();
        ProtocolSample {
            time: d.time,
            u_x: d.state.x[seta.top_node].x - x0,
            u_y: d.state.x[seta.top_node].y - y0,
            shear: -d.reaction(dragged),
            normal: d.reaction(pulled),
            attached,
            slipping: record.slipping,
            slip_dissipated: record.dissipated,
        }
    };
    let mut protocol_samples = vec![protocol_sample(&dynamics, seta.tip_nodes.len())];
    let mut last_iterations = 0;
    while dynamics.time < t_end * (1.0 - 1e-12) {
        while stops
            .front()
            .is_some_and(|&t| dynamics.time >= t * (1.0 - 1e-12))
        {
            stops.pop_front();
        }
        let limit = pending
            .front()
            .map(|&(t, _)| t)
            .into_iter()
            .chain(stops.front().copied())
            .fold(t_end, f64::min);
        let h = dynamics.step(limit)?;
        let iterations = dynamics.stats.iterations - last_iterations;
        last_iterations = dynamics.stats.iterations;
        let u_pull = dynamics.state.x[seta.top_node].y - y0;
        let (tu, tv) = tip_values(&dynamics.state.x, &dynamics.rates);
        let (tip_force, max_tip_u, attached) = tracker.accept(dynamics.time, u_pull, &tu, &tv);
        samples.push(SetaSample {
            time: dynamics.time,
            u: u_pull,
            p: dynamics.reaction(pulled),
            tip_force,
            attached,
            max_tip_u,
            iterations,
            dt: h,
        });
        protocol_samples.push(protocol_sample(&dynamics, attached));
        if let Some(&(t, s)) = pending.front() {
            if dynamics.time >= t * (1.0 - 1e-12) {
                snapshots.push(snapshot(&seta, &dynamics.state.x, s, &tracker.attached));
                pending.pop_front();
            }
        }
        progress((dynamics.time / t_end).clamp(0.0, 1.0));
    }
    // the tracker's detachments must be the tip law's own (same rule, same accepted states)
    let law_count = dynamics
        .effects()
        .iter()
        .find(|e| e.name() == "spatula_tip_law")
        .and_then(|e| e.active_count());
    let recorded = tracker.attached.iter().filter(|&&a| a).count();
    if law_count != Some(recorded) {
        return Err(Error::invalid(
            "seta3_pulloff",
            format!("{law_count:?} attached in the law, {recorded} recorded"),
            "the recorded detachments must match the tip law's state",
        ));
    }
    let curve = SetaPullOffCurve {
        samples,
        detachments: tracker.detachments,
        tips: seta.tip_nodes.len(),
    };
    let analysis = curve.analyse();
    Ok(Seta3PullOffResult {
        omega1,
        c_s,
        tips: seta.tip_nodes.len(),
        group_size: seta.group_size,
        curve,
        analysis,
        snapshots,
        protocol: protocol_samples,
        stats: dynamics.stats,
        ledger: dynamics.ledger(),
    })
}
