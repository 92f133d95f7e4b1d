//! Shared helpers: a deterministic random generator, element builders, model assembly.

use cgcm::adhesion::{AdhesionLineLoad, FlatSubstrate, LineLoadElement, MomentTreatment};
use cgcm::model::{Effect, EnergyKind, Model, State};
use cgcm::potential::HamakerLaw;
use cgcm::rod::shape::node_coordinates;
use nalgebra::Vector2;

/// The paper's law (Sec. 4): A_H = 1e-19 J, r0 = 0.4 nm.
pub const LAW: HamakerLaw = HamakerLaw::PAPER;
/// One nanometre [m].
pub const NM: f64 = 1e-9;

#[path = "../support/rng.rs"]
mod rng;
pub use rng::Rng;

/// A straight chain of `n_el` elements of `order` along the x axis from x = 0 to `length`, at
/// reference height `y`, director `theta0 = 0`. Returns (model-wide node positions, elements).
pub fn straight_mesh(
    n_el: usize,
    order: usize,
    length: f64,
    y: f64,
    width: f64,
    thickness: f64,
) -> (Vec<Vector2<f64>>, Vec<LineLoadElement>) {
    let n_nodes = n_el * order + 1;
    let dx = length / (n_nodes - 1) as f64;
    let positions: Vec<Vector2<f64>> = (0..n_nodes)
        .map(|i| Vector2::new(i as f64 * dx, y))
        .collect();
    let theta0 = vec![0.0; n_nodes];
    let xi = node_coordinates(order);
    let elements = (0..n_el)
        .map(|e| {
            // node ids of element e in end, end, interior order from the parent coordinates
            let nodes: Vec<usize> = xi
                .iter()
                .map(|&x| e * order + ((x + 1.0) * 0.5 * order as f64).round() as usize)
                .collect();
            LineLoadElement::from_mesh(&nodes, &positions, &theta0, [width; 2], [thickness; 2])
                .unwrap()
        })
        .collect();
    (positions, elements)
}

/// The effect with the given moment treatment, default quadrature and cutoff, substrate at y = 0.
pub fn effect(elements: Vec<LineLoadElement>, moment: MomentTreatment) -> AdhesionLineLoad {
    AdhesionLineLoad::new(elements, LAW, FlatSubstrate { height: 0.0 }, moment).unwrap()
}

/// A static state at displacement `u`.
pub fn state(u: &[f64]) -> State<'_> {
    State {
        u,
        v: u, // unused by the line load
        a: u,
        time: 0.0,
        load_factor: 1.0,
        c_v: 0.0,
        c_a: 0.0,
    }
}

/// Residual and dense (row-major) tangent of `model` at `u`.
pub fn assemble_dense(model: &Model, u: &[f64]) -> cgcm::Result<(Vec<f64>, Vec<f64>)> {
    let n = model.n_dofs();
    let mut r = vec![0.0; n];
    let mut k = vec![0.0; model.pattern().nnz()];
    model.assemble(&state(u), &mut r, Some(&mut k))?;
    Ok((r, model.pattern().to_dense(&k)))
}

/// Adhesion energy of `model` at `u` [J].
pub fn energy(model: &Model, u: &[f64]) -> f64 {
    model.energies(&state(u))[&EnergyKind::Adhesion]
}

/// A model with the nodes and the single effect, no constraints.
pub fn model(positions: Vec<Vector2<f64>>, effect: impl Effect + 'static) -> Model {
    Model::new(positions, vec![Box::new(effect)], vec![]).unwrap()
}
