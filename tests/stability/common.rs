//! Shared helpers of the stability suite: the spatula model as `run_pulloff` builds it, traced
//! quasi-statically by arc-length continuation, with energies at every point.
use cgcm::adhesion::MomentTreatment;
use cgcm::geometry::spatula::{SpatulaGeometry, SpatulaMesh};
use cgcm::model::{dof, EnergyKind, Model, Motion, State};
use cgcm::potential::HamakerLaw;
use cgcm::pulloff::{held_equilibrium, lowest_gap, PullOffSettings};
use cgcm::solve::{continuation, ContinuationPath, ContinuationSettings, Control, NewtonSettings};

/// The library's pull-off settings with fixed steps (no error control). The suite's cases test the
/// fixed-step integrator under hard conditions, and the numbers in their headers were measured so.
/// The library's default adds the Zienkiewicz-Xie control, which resolves the pad's final snap;
/// with it this suite's square-ended thick-neck pad comes to stand on its end face at slow pulls
/// and does not jump off (`figures/snap`, `tests/spatula.rs`), which is not what these cases test.
pub fn fixed_steps() -> PullOffSettings {
    let mut s = PullOffSettings::default();
    s.dynamics.displacement_tol = None;
    s
}

/// The cheap spatula mesh (20 pad, 5 neck, 8 shaft quadratic elements; as tests/energy.rs).
pub fn coarse() -> SpatulaGeometry {
    SpatulaGeometry {
        pad_elements: 20,
        shaft_elements: 8,
        neck_elements: 5,
        ..SpatulaGeometry::thick_neck()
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
        ..fixed_steps()
    };
    static_spatula_with(g, &settings)
}

/// As [`static_spatula`] with the law, moment and Newton trust region (`max_newton_increment`)
/// of `settings`.
pub fn static_spatula_with(
    g: &SpatulaGeometry,
    settings: &PullOffSettings,
) -> cgcm::Result<StaticSpatula> {
    let mesh = g.build()?;
    let start = held_equilibrium(&mesh, settings, [Motion::Fixed; 2], false)?;
    Ok(StaticSpatula {
        mesh,
        model: start.model,
        u0: start.u0,
    })
}

/// Lowest gap of the pad's nodal sections [m].
pub fn pad_min_gap(m: &StaticSpatula, u: &[f64]) -> f64 {
    let pad = &m.mesh.mesh.elements[m.mesh.pad_elements.clone()];
    lowest_gap(&m.model, pad, u, 0.0)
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

/// A dynamic pull-off (`cgcm::pulloff::run_pulloff`) of `g` with `settings`; an `Err` fails the
/// calling test with its structured message, prefixed by `name`.
pub fn pulloff(
    name: &str,
    g: &SpatulaGeometry,
    settings: &PullOffSettings,
) -> cgcm::pulloff::PullOffResult {
    let t = std::time::Instant::now();
    let r = cgcm::pulloff::run_pulloff(g, settings, &mut |_| {})
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    let a = r.analysis;
    let b0 = initial_balance(g, settings);
    let w = r
        .curve
        .samples
        .iter()
        .map(|s| s.energies.external_work.abs())
        .fold(0.0, f64::max);
    if let Some(s) = r
        .curve
        .samples
        .iter()
        .skip(1)
        .find(|s| (s.energies.balance() - b0).abs() > 0.05 * w)
    {
        eprintln!(
            "{name}: balance error first above 5 % of the work at t = {:.4e} s, u = {:.2} nm, \
             gap {:.3} nm, dt {:.2e}, K = {:.3e} J, W = {:.3e} J",
            s.time,
            s.u * 1e9,
            s.min_gap * 1e9,
            s.dt,
            s.energies.kinetic,
            s.energies.external_work
        );
    }
    eprintln!(
        "{name}: P_max = {:.4} nN at u = {:.1} nm, u_jump = {:.1} nm, {} steps, {} rejected, \
         dt in [{:.2e}, {:.2e}] s, balance error {:.2e} of the work ({:.2e} to u_jump), final gap {:.2} nm, {:.1} s",
        a.p_max * 1e9,
        a.u_at_p_max * 1e9,
        a.u_jump * 1e9,
        r.stats.steps,
        r.stats.rejected,
        r.stats.dt_range.0,
        r.stats.dt_range.1,
        relative_balance_error(&r),
        relative_balance_error_until(&r, initial_balance(g, settings), a.u_jump),
        r.curve.samples.last().unwrap().min_gap * 1e9,
        t.elapsed().as_secs_f64()
    );
    r
}

/// Largest |balance - initial| over the run relative to the largest |external work| (as
/// tests/energy.rs).
pub fn relative_balance_error(r: &cgcm::pulloff::PullOffResult) -> f64 {
    let w = r
        .curve
        .samples
        .iter()
        .map(|s| s.energies.external_work.abs())
        .fold(0.0, f64::max);
    r.stats.max_balance_error / w
}

/// The energy balance of the initial state of a pull-off of `g` (static equilibrium: strain +
/// adhesion, no kinetic energy or work) [J]; the recorded initial sample carries no energies.
pub fn initial_balance(g: &SpatulaGeometry, settings: &PullOffSettings) -> f64 {
    let m = static_spatula_with(g, settings).expect("initial equilibrium");
    stored_energy(&m.model, &m.u0)
}

/// Largest |balance - b0| over the samples up to pull displacement `u_end`, relative to the
/// largest |external work| of the whole run; `b0` from [`initial_balance`].
pub fn relative_balance_error_until(r: &cgcm::pulloff::PullOffResult, b0: f64, u_end: f64) -> f64 {
    let w = r
        .curve
        .samples
        .iter()
        .map(|s| s.energies.external_work.abs())
        .fold(0.0, f64::max);
    r.curve
        .samples
        .iter()
        .skip(1)
        .filter(|s| s.u <= u_end)
        .map(|s| (s.energies.balance() - b0).abs())
        .fold(0.0, f64::max)
        / w
}

/// Every recorded sample finite (time, pull, force, gap, energies) and the pad never through the
/// substrate (gap > 0).
pub fn assert_finite_run(name: &str, r: &cgcm::pulloff::PullOffResult) {
    for s in &r.curve.samples {
        let e = s.energies;
        assert!(
            [
                s.time,
                s.u,
                s.p,
                s.min_gap,
                e.kinetic,
                e.strain,
                e.adhesion,
                e.external_work
            ]
            .iter()
            .all(|x| x.is_finite()),
            "{name}: non-finite sample at t = {:e}",
            s.time
        );
        assert!(
            s.min_gap > 0.0,
            "{name}: the pad penetrates at u = {:e}",
            s.u
        );
    }
}
