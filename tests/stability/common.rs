//! Shared helpers of the stability suite: the spatula model as `run_pulloff` builds it, traced
//! quasi-statically by arc-length continuation, with energies at every point.
use cgcm::adhesion::MomentTreatment;
use cgcm::geometry::spatula::{SpatulaGeometry, SpatulaMesh};
use cgcm::model::{dof, Constraint, Effect, EnergyKind, Model, Motion, State};
use cgcm::potential::HamakerLaw;
use cgcm::pulloff::{line_load_for, PullOffSettings};
use cgcm::solve::{
    continuation, solve_static, ContinuationPath, ContinuationSettings, Control, NewtonSettings,
    StaticSettings,
};

/// The cheap spatula mesh (20 pad, 5 neck, 8 shaft quadratic elements; as tests/energy.rs).
pub fn coarse() -> SpatulaGeometry {
    SpatulaGeometry {
        pad_elements: 20,
        shaft_elements: 8,
        neck_elements: 5,
        ..SpatulaGeometry::default()
    }
}

/// The static spatula model (rod + line load, shaft end clamped) and its initial equilibrium.
pub struct StaticSpatula {
    pub mesh: SpatulaMesh,
    pub model: Model,
    pub u0: Vec<f64>,
}

/// Build the static model and solve the initial equilibrium as `run_pulloff` does.
pub fn static_spatula(
    g: &SpatulaGeometry,
    law: HamakerLaw,
    moment: MomentTreatment,
) -> cgcm::Result<StaticSpatula> {
    let settings = PullOffSettings {
        law,
        moment,
        ..PullOffSettings::default()
    };
    let mesh = g.build()?;
    let constraints = (0..3)
        .map(|c| Constraint {
            dof: dof(mesh.top, c),
            motion: Motion::Fixed,
        })
        .collect();
    let effects: Vec<Box<dyn Effect>> = vec![
        Box::new(mesh.mesh.elastic_rod()),
        Box::new(line_load_for(&mesh, &settings)?),
    ];
    let mut model = Model::new(mesh.mesh.nodes.clone(), effects, constraints)?;
    let mut st = StaticSettings {
        steps: 1,
        ..StaticSettings::default()
    };
    st.newton.max_increment = Some(settings.max_newton_increment);
    st.newton.max_iterations = 100;
    let u0 = solve_static(&mut model, None, &st)?.last().u.clone();
    Ok(StaticSpatula { mesh, model, u0 })
}

/// Lowest gap of the pad's nodal sections [m].
pub fn pad_min_gap(m: &StaticSpatula, u: &[f64]) -> f64 {
    let mut g = f64::INFINITY;
    for e in &m.mesh.mesh.elements[m.mesh.pad_elements.clone()] {
        for (k, &n) in e.nodes().iter().enumerate() {
            let y = m.model.nodes()[n].y + u[dof(n, 1)];
            let theta = e.reference_angles()[k] + u[dof(n, 2)];
            let xi = cgcm::rod::shape::node_coordinates(e.order())[k];
            g = g.min(y - 0.5 * e.thickness_at(xi) * theta.cos().abs());
        }
    }
    g
}

/// Stored energy (strain + adhesion) at `u` [J].
pub fn stored_energy(model: &Model, u: &[f64]) -> f64 {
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
    let e = model.energies(&s);
    e.get(&EnergyKind::Strain).copied().unwrap_or(0.0)
        + e.get(&EnergyKind::Adhesion).copied().unwrap_or(0.0)
}

/// Continuation settings of the suite with the largest arc length `ds_max` [m].
pub fn arc_settings(ds_max: f64, direction: f64) -> ContinuationSettings {
    ContinuationSettings {
        initial_arc_length: 0.5 * ds_max,
        max_arc_length: ds_max,
        min_arc_length: 1e-16,
        max_steps: 20_000,
        initial_direction: direction,
        newton: NewtonSettings {
            max_iterations: 30,
            rel_tol: 1e-8,
            max_increment: Some(0.1e-9),
            ..NewtonSettings::default()
        },
        ..ContinuationSettings::default()
    }
}

/// A traced static path with gaps and stored energies per point.
pub struct Traced {
    pub path: ContinuationPath,
    pub gaps: Vec<f64>,
    pub energy: Vec<f64>,
}

/// Trace from the initial equilibrium until `stop(control, gap, P, du/ds)` is true.
pub fn trace(
    m: &StaticSpatula,
    settings: &ContinuationSettings,
    stop: impl Fn(f64, f64, f64, f64) -> bool,
) -> cgcm::Result<Traced> {
    let top_y = dof(m.mesh.top, 1);
    let (mut gaps, mut energy) = (Vec::new(), Vec::new());
    let path = continuation(&m.model, top_y, &m.u0, settings, &mut |p, model| {
        let g = pad_min_gap(m, &p.u);
        gaps.push(g);
        energy.push(stored_energy(model, &p.u));
        if stop(p.control, g, p.reaction, p.tangent_control) {
            Control::Stop
        } else {
            Control::Continue
        }
    })?;
    Ok(Traced { path, gaps, energy })
}

impl Traced {
    /// Largest |W - (Pi - Pi_0)| along the path, with the work `W = int P du` by the trapezoidal
    /// rule, relative to the largest |Pi - Pi_0|: the static energy balance.
    pub fn balance_error(&self) -> f64 {
        let p = &self.path.points;
        let (mut w, mut worst, mut scale) = (0.0, 0.0f64, 0.0f64);
        for i in 1..p.len() {
            w += 0.5 * (p[i].reaction + p[i - 1].reaction) * (p[i].control - p[i - 1].control);
            let d = self.energy[i] - self.energy[0];
            worst = worst.max((w - d).abs());
            scale = scale.max(d.abs());
        }
        worst / scale
    }

    /// Every point finite, every gap positive.
    pub fn assert_finite(&self) {
        for (p, g) in self.path.points.iter().zip(&self.gaps) {
            assert!(
                p.reaction.is_finite() && p.control.is_finite(),
                "non-finite point"
            );
            assert!(p.u.iter().all(|x| x.is_finite()));
            assert!(
                *g > 0.0,
                "the pad penetrates: gap {g:e} at u = {:e}",
                p.control
            );
        }
    }

    /// Interpolated P_max (largest reaction extremum, or the largest point).
    pub fn p_max(&self) -> f64 {
        self.path
            .limit_points
            .iter()
            .map(|l| l.reaction)
            .fold(self.path.max_reaction().reaction, f64::max)
    }

    /// The quasi-static jump-off: the largest control at a turning point [m].
    pub fn u_jump(&self) -> f64 {
        self.path
            .limit_points
            .iter()
            .filter(|l| l.kind == cgcm::solve::LimitKind::ControlTurningPoint)
            .map(|l| l.control)
            .fold(f64::NAN, f64::max)
    }
}
