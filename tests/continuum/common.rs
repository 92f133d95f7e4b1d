//! Shared helpers: a deterministic pseudo-random generator and finite-difference checks.
#![allow(dead_code)]

use cgcm::model::{
    check_effect_derivatives, Constraint, DofLayout, Effect, FdOptions, MatrixSink, Model, Nodes,
    Pattern, State,
};

#[path = "../support/rng.rs"]
mod rng;
pub use rng::Rng;

pub fn state<'a>(u: &'a [f64], z: &'a [f64]) -> State<'a> {
    State {
        u,
        v: z,
        a: z,
        time: 0.0,
        load_factor: 1.0,
        c_v: 0.0,
        c_a: 0.0,
    }
}

/// Residual and dense tangent of one effect at `u`.
pub fn residual_tangent(effect: &dyn Effect, n: usize, u: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let mut groups = Vec::new();
    effect.connectivity(&mut groups);
    let pattern = Pattern::from_groups(n, groups.iter().map(Vec::as_slice));
    let z = vec![0.0; n];
    let mut r = vec![0.0; n];
    let mut k = vec![0.0; pattern.nnz()];
    {
        let mut sink = MatrixSink::new(&pattern, &mut k, 1.0);
        effect
            .assemble(&state(u, &z), &mut r, Some(&mut sink))
            .unwrap();
    }
    (r, pattern.to_dense(&k))
}

pub fn residual(effect: &dyn Effect, n: usize, u: &[f64]) -> Vec<f64> {
    let z = vec![0.0; n];
    let mut r = vec![0.0; n];
    effect.assemble(&state(u, &z), &mut r, None).unwrap();
    r
}

/// Max relative error of the tangent against central differences of the residual over the
/// in-plane dofs (dof 2 of every node unused), relative to the largest tangent entry.
pub fn tangent_fd_error(effect: &dyn Effect, n: usize, u: &[f64], h: f64) -> f64 {
    let o = FdOptions {
        step: &|_| h,
        perturb: &|j| j % 3 != 2,
        gradient: false,
        ..Default::default()
    };
    check_effect_derivatives(effect, n, u, &o)
        .unwrap()
        .tangent_error
}

/// Max relative error of the residual against central differences of the energy over the
/// in-plane dofs, relative to the largest residual entry.
pub fn residual_fd_error(effect: &dyn Effect, n: usize, u: &[f64], h: f64) -> f64 {
    let o = FdOptions {
        step: &|_| h,
        perturb: &|j| j % 3 != 2,
        tangent: false,
        ..Default::default()
    };
    check_effect_derivatives(effect, n, u, &o)
        .unwrap()
        .residual_error
}

/// The model of one solid body on `nodes` with the dof `layout` (constraints `cons`).
pub fn one_body_model(
    layout: DofLayout,
    nodes: impl Into<Nodes>,
    body: impl Effect + 'static,
    cons: Vec<Constraint>,
) -> Model {
    Model::with_layout(layout, nodes, vec![Box::new(body)], cons).unwrap()
}

/// Sum of the residual over the given dofs at `u` for a whole model.
pub fn model_residual(model: &Model, u: &[f64]) -> Vec<f64> {
    let z = vec![0.0; u.len()];
    let mut r = vec![0.0; u.len()];
    model.assemble(&state(u, &z), &mut r, None).unwrap();
    r
}

/// The axisymmetric sphere (Q4, E = `young`, nu = 0.2, the paper's law) on the rigid flat of the
/// deformable-pair tests: fine zone of element size `fine_size` over `fine_extent`, cap depth R / 2.
pub fn pair_test_sphere(
    radius: f64,
    young: f64,
    formulation: cgcm::continuum::scenario::Formulation,
    fine_size: f64,
    fine_extent: f64,
) -> cgcm::continuum::scenario::SphereOnFlat {
    cgcm::continuum::scenario::SphereOnFlat {
        radius,
        material: cgcm::continuum::NeoHookean::from_young_poisson(young, 0.2),
        law: cgcm::potential::HamakerLaw::PAPER,
        analysis: cgcm::continuum::Analysis::Axisymmetric,
        formulation,
        order: 1,
        fine_extent,
        fine_size,
        depth: 0.5 * radius,
        psi_max: 1.0,
        growth: 1.25,
        cutoff: 5e-9,
        gauss: 6,
    }
}

/// Largest pull force on a push (0.2 nm) then pull path of the driven dofs.
pub fn path_pulloff(model: &Model, driven: &[usize], scale: f64, pull: f64) -> f64 {
    use cgcm::continuum::path::{follow_displacement, PathSettings};
    let step = pull / 40.0;
    let mut targets = vec![0.0, -0.1e-9, -0.2e-9];
    targets.extend((1..=44).map(|k| -0.2e-9 + step * k as f64));
    let settings = PathSettings {
        newton: cgcm::solve::NewtonSettings {
            max_iterations: 30,
            rel_tol: 1e-8,
            force_floor: 1e-9 * scale,
            max_increment: Some(0.05e-9),
            ..cgcm::solve::NewtonSettings::default()
        },
        min_step: 0.02 * step,
    };
    let n = model.n_dofs();
    let path = follow_displacement(model, &vec![0.0; n], driven, &targets, &settings).unwrap();
    path.points
        .iter()
        .map(|p| p.reaction)
        .fold(f64::NEG_INFINITY, f64::max)
}
