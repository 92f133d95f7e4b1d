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
//! Units: SI (m, N, s).

use super::geometry::{stiffness_damping_coefficient, TipSupport};
use super::geometry3d::{Seta3, Seta3Geometry};
use super::pulloff::{SetaPullOffAnalysis, SetaPullOffCurve, SetaSample, TipTracker};
use super::tip_law::{JumpOffRate, SpatulaLaw, SpatulaTipLaw, TipNode};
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
    /// Distance over which the velocity ramps up, T_ramp = ramp_distance / v [m] (paper: 10 um).
    pub ramp_distance: f64,
    /// Pull displacement at which the run ends [m].
    pub end_displacement: f64,
    /// Damping ratio of mode 1 (paper Sec. 5: 5 %).
    pub damping_ratio: f64,
    /// Pull displacement per time step [m] (the step is this / v).
    pub max_displacement_step: f64,
    /// Newmark gamma (beta = (gamma + 1/2)^2 / 4), in [1/2, 1].
    pub gamma: f64,
    /// Smallest step before the run fails [s].
    pub dt_min: f64,
    /// Newton iterations per attempt.
    pub max_iterations: usize,
    /// Relative residual tolerance of Newton.
    pub rel_tol: f64,
    /// Tip releases are located in time to this pull displacement [m], as in the planar seta
    /// ([`super::pulloff::SetaPullOffSettings::event_displacement_tol`]; default
    /// [`super::pulloff::EVENT_DISPLACEMENT_TOL`]); `None`: a tip lets go at the end of the step in
    /// which it passes its jump-off (lagged by the committed rate).
    #[serde(default)]
    pub event_displacement_tol: Option<f64>,
    /// Pull displacements at which the deformed seta is recorded [m] (paper Fig. 4).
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

/// The deformed 3-D seta at one pull displacement.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Seta3Snapshot {
    /// Pull displacement [m].
    pub u: f64,
    /// Node positions [m] per branch, in order along it.
    pub branches: Vec<Vec<[f64; 3]>>,
    /// Per tip: still attached?
    pub attached: Vec<bool>,
}

/// Everything a 3-D seta pull-off produces.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Seta3PullOffResult {
    /// First angular frequency (stalk top clamped, tips free) [rad/s].
    pub omega1: f64,
    /// Stiffness-proportional damping coefficient c_s [s].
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
        branches: seta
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
    let tip_law = SpatulaTipLaw::new(tips, law.clone(), seta.group_size)?.with_jump_off_rate(
        if settings.event_displacement_tol.is_some() {
            JumpOffRate::Located
        } else {
            JumpOffRate::Committed
        },
    );
    let mut model = seta.model.clone();
    model.clamp(seta.top_node);
    let pulled = NODE_DOFS * seta.top_node + 1;
    let motion = settings.motion();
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
        // the tips' force scale: once every tip has let go, the forces of the ringing seta fall
        // towards the residual's round-off (1e-16 N) and a purely relative test cannot pass
        force_floor: seta.group_size * law.peak(1.0, 200).0,
        event_time_tol: settings
            .event_displacement_tol
            .map(|tol| tol / settings.velocity),
        ..Dyn3Settings::default()
    };
    let n = model.n_nodes();
    let extras = Extras3 {
        prescribed: vec![Prescribed3 {
            dof: pulled,
            motion,
        }],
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
    let t_end = motion
        .time_of_displacement(settings.end_displacement)
        .expect("a velocity ramp reaches every displacement");
    let mut targets: Vec<f64> = settings
        .snapshots
        .iter()
        .copied()
        .filter(|&s| s > 0.0 && s <= settings.end_displacement)
        .collect();
    targets.sort_by(f64::total_cmp);
    let mut pending: std::collections::VecDeque<(f64, f64)> = targets
        .iter()
        .filter_map(|&s| motion.time_of_displacement(s).map(|t| (t, s)))
        .collect();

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
    let mut last_iterations = 0;
    while dynamics.time < t_end * (1.0 - 1e-12) {
        let limit = pending.front().map_or(t_end, |&(t, _)| t.min(t_end));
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
        if let Some(&(t, s)) = pending.front() {
            if dynamics.time >= t * (1.0 - 1e-12) {
                snapshots.push(snapshot(&seta, &dynamics.state.x, s, &tracker.attached));
                pending.pop_front();
            }
        }
        progress((u_pull / settings.end_displacement).clamp(0.0, 1.0));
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
        stats: dynamics.stats,
        ledger: dynamics.ledger(),
    })
}
