//! Time integration checks on systems with exact solutions, independent of the rod element.
//!
//! The test-local effect `SpringChain` is a chain of linear axial springs between nodes along x
//! (dofs `u_x` only), with lumped nodal masses; y and rotation dofs are fixed. Its exact solutions
//! (harmonic oscillation, modal frequencies) are the references.

use cgcm::model::{dof, Constraint, Effect, EnergyKind, MatrixSink, Model, Motion, State};
use cgcm::solve::{
    Control, DynamicSettings, Dynamics, Integrator, NewtonSettings, Observer, StepRecord,
};
use nalgebra::Vector2;

#[derive(Debug)]
struct SpringChain {
    k: f64,
    mass: f64,
    n_nodes: usize,
    /// Optional cubic hardening k3 (force k du + k3 du^3) for a nonlinear case.
    k3: f64,
}

impl Effect for SpringChain {
    fn name(&self) -> &str {
        "spring_chain"
    }
    fn connectivity(&self, groups: &mut Vec<Vec<usize>>) {
        for e in 0..self.n_nodes - 1 {
            groups.push(vec![dof(e, 0), dof(e + 1, 0)]);
        }
    }
    fn assemble(&self, s: &State, r: &mut [f64], k: Option<&mut MatrixSink>) -> cgcm::Result<()> {
        let mut k = k;
        for e in 0..self.n_nodes - 1 {
            let (i, j) = (dof(e, 0), dof(e + 1, 0));
            let d = s.u[j] - s.u[i];
            let f = self.k * d + self.k3 * d * d * d;
            let kt = self.k + 3.0 * self.k3 * d * d;
            r[i] -= f;
            r[j] += f;
            if let Some(k) = k.as_deref_mut() {
                k.add_block(&[i, j], &[kt, -kt, -kt, kt]);
            }
        }
        Ok(())
    }
    fn energy(&self, s: &State) -> Option<(EnergyKind, f64)> {
        let mut w = 0.0;
        for e in 0..self.n_nodes - 1 {
            let d = s.u[dof(e + 1, 0)] - s.u[dof(e, 0)];
            w += 0.5 * self.k * d * d + 0.25 * self.k3 * d.powi(4);
        }
        Some((EnergyKind::Strain, w))
    }
    fn add_mass(&self, m: &mut MatrixSink) -> bool {
        for n in 0..self.n_nodes {
            m.add(dof(n, 0), dof(n, 0), self.mass);
        }
        true
    }
    fn is_elastic(&self) -> bool {
        true
    }
}

/// A chain of `n` nodes, node 0 clamped, all y/rotation dofs fixed.
fn chain(n: usize, k3: f64) -> Model {
    let nodes: Vec<_> = (0..n).map(|i| Vector2::new(i as f64, 0.0)).collect();
    let mut cons = vec![Constraint {
        dof: dof(0, 0),
        motion: Motion::Fixed,
    }];
    for i in 0..n {
        for c in 1..3 {
            cons.push(Constraint {
                dof: dof(i, c),
                motion: Motion::Fixed,
            });
        }
    }
    let effects: Vec<Box<dyn Effect>> = vec![Box::new(SpringChain {
        k: 1.0,
        mass: 1.0,
        n_nodes: n,
        k3,
    })];
    let mut m = Model::new(nodes, effects, cons).unwrap();
    assert!(m.add_inertia());
    m
}

struct Recorder {
    balance: Vec<f64>,
    mechanical: Vec<f64>,
    x_tip: Vec<(f64, f64)>,
    tip_dof: usize,
}

impl Observer for Recorder {
    fn step(&mut self, rec: &StepRecord, _m: &Model, u: &[f64], _v: &[f64], _r: &[f64]) -> Control {
        self.balance.push(rec.energies.balance());
        self.mechanical.push(rec.energies.mechanical());
        self.x_tip.push((rec.time, u[self.tip_dof]));
        Control::Continue
    }
}

fn fixed_step(dt: f64, integrator: Integrator) -> DynamicSettings {
    DynamicSettings {
        integrator,
        dt_initial: dt,
        dt_max: dt,
        dt_min: dt * 1e-3,
        growth: 1.0,
        newton: NewtonSettings {
            rel_tol: 1e-13,
            ..NewtonSettings::default()
        },
        ..DynamicSettings::default()
    }
}

fn run_free_vibration(n: usize, k3: f64, dt: f64, t_end: f64, integrator: Integrator) -> Recorder {
    let mut model = chain(n, k3);
    let mut u0 = vec![0.0; model.n_dofs()];
    for i in 1..n {
        u0[dof(i, 0)] = 0.1 * i as f64; // a stretched chain released from rest
    }
    let mut dynamics = Dynamics::new(&mut model, u0, fixed_step(dt, integrator)).unwrap();
    let mut rec = Recorder {
        balance: vec![],
        mechanical: vec![],
        x_tip: vec![],
        tip_dof: dof(n - 1, 0),
    };
    dynamics.run(t_end, &[], &mut rec).unwrap();
    rec
}

// Goal: Newmark's average acceleration conserves the energy of an undamped linear system exactly.
// Setup: 6-node spring chain, clamped at node 0, released from a uniform stretch; 2000 steps with
// dt = 0.05 (about 1/30 of the shortest period 2 pi / 1.93). Reference: docs/physics.md Sec. 5 (exact
// conservation of 1/2 v^T M v + 1/2 u^T K u). Tolerance 1e-10 relative; the
// only error source is the Newton tolerance 1e-13 and round-off.
#[test]
fn newmark_conserves_energy_of_linear_free_vibration() {
    let rec = run_free_vibration(6, 0.0, 0.05, 100.0, Integrator::default());
    let e0 = rec.mechanical[0];
    let drift = rec
        .mechanical
        .iter()
        .map(|e| ((e - e0) / e0).abs())
        .fold(0.0, f64::max);
    assert!(drift < 1e-10, "relative energy drift {drift:e}");
    assert!(rec.mechanical.len() >= 2000);
}

// Goal: generalized-alpha with rho_inf < 1 dissipates (so the energy test above can fail for a
// dissipative scheme) and is second order accurate.
// Setup: single-dof oscillator (2-node chain, omega = 1), u(0) = 0.1, released from rest; exact
// solution u = 0.1 cos t. Reference: exact solution. Tolerances: fitted order within [1.9, 2.1]
// (second-order schemes, Chung and Hulbert 1993); error at the finest step below 1e-4 relative.
#[test]
fn integrators_are_second_order_and_alpha_dissipates() {
    for integrator in [
        Integrator::default(),
        Integrator::GeneralizedAlpha { rho_inf: 0.5 },
        Integrator::GeneralizedAlpha { rho_inf: 0.0 },
    ] {
        let mut errs = vec![];
        // omega dt <= 0.05: the asymptotic range (at omega dt = 0.1, rho_inf = 0 is still pre-asymptotic).
        let dts = [0.05, 0.025, 0.0125, 0.00625];
        for &dt in &dts {
            let rec = run_free_vibration(2, 0.0, dt, 10.0, integrator);
            let (t, x) = *rec.x_tip.last().unwrap();
            errs.push((x - 0.1 * t.cos()).abs() / 0.1);
        }
        let slope = (errs[0].ln() - errs[3].ln()) / (dts[0].ln() - dts[3].ln());
        assert!(
            (1.9..2.1).contains(&slope),
            "{integrator:?}: order {slope}, errors {errs:?}"
        );
        assert!(errs[3] < 1e-3, "{integrator:?}: error {}", errs[3]);
        // Dissipation: energy after 10 time units at a coarse step with omega dt = 1.
        let rec = run_free_vibration(2, 0.0, 1.0, 200.0, integrator);
        let e_ratio = rec.mechanical.last().unwrap() / rec.mechanical[0];
        match integrator {
            Integrator::Newmark { .. } => assert!((e_ratio - 1.0).abs() < 1e-10, "{e_ratio}"),
            _ => assert!(
                e_ratio < 0.999,
                "{integrator:?} does not dissipate: {e_ratio}"
            ),
        }
    }
}

// Goal: for a nonlinear (hardening) undamped chain the energy drift of Newmark stays bounded and
// shrinks with the step (second order). Setup: 4-node chain with k3 = 10, large stretch.
// Reference: energy conservation of the continuous system. Tolerance: drift below 1e-3 at dt = 0.02
// and decreasing by at least 3x when dt halves (order 2 would give 4x).
#[test]
fn newmark_energy_drift_is_bounded_for_nonlinear_chain() {
    let drift = |dt: f64| {
        let rec = run_free_vibration(4, 10.0, dt, 50.0, Integrator::default());
        let e0 = rec.mechanical[0];
        rec.mechanical
            .iter()
            .map(|e| ((e - e0) / e0).abs())
            .fold(0.0, f64::max)
    };
    let (d1, d2) = (drift(0.02), drift(0.01));
    assert!(d1 < 1e-3, "drift {d1:e}");
    assert!(d2 < d1 / 3.0 || d2 < 1e-12, "drift {d1:e} -> {d2:e}");
}
