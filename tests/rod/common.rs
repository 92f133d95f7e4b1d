//! Shared builders for the rod tests.

use cgcm::geometry::{mesh_segments, RodMesh, Segment};
use cgcm::model::{dof, Constraint, DeadLoad, Effect, Model, Motion};
use cgcm::rod::{Material, SectionProfile, SectionShape};
use nalgebra::Vector2;

/// A small deterministic generator (xorshift64*), so the random states are reproducible.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    /// Uniform in [-1, 1).
    pub fn sym(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11;
        2.0 * (x as f64 / (1u64 << 53) as f64) - 1.0
    }
}

/// A rectangular strip section.
pub fn rectangle(width: f64, thickness: f64) -> SectionShape {
    SectionShape::Rectangle { width, thickness }
}

/// A straight cantilever along +x from the origin, clamped at x = 0, with dead tip loads
/// `(f_x, f_y, moment)` applied at the free end.
pub struct Cantilever {
    pub model: Model,
    pub mesh: RodMesh,
    pub tip: usize,
}

pub fn cantilever(
    length: f64,
    elements: usize,
    order: usize,
    profile: SectionProfile,
    material: Material,
    tip_load: [f64; 3],
) -> Cantilever {
    let seg = Segment::polyline(
        vec![Vector2::zeros(), Vector2::new(length, 0.0)],
        elements,
        order,
        profile,
        material,
    );
    let mesh = mesh_segments(&[seg]).expect("valid cantilever");
    let tip = mesh.node_near(Vector2::new(length, 0.0));
    let root = mesh.node_near(Vector2::zeros());
    let mut effects: Vec<Box<dyn Effect>> = vec![Box::new(mesh.elastic_rod())];
    let loads: Vec<(usize, f64)> = (0..3)
        .filter(|&c| tip_load[c] != 0.0)
        .map(|c| (dof(tip, c), tip_load[c]))
        .collect();
    if !loads.is_empty() {
        effects.push(Box::new(DeadLoad { loads }));
    }
    let constraints = (0..3)
        .map(|c| Constraint {
            dof: dof(root, c),
            motion: Motion::Fixed,
        })
        .collect();
    let model = Model::new(mesh.nodes.clone(), effects, constraints).expect("valid model");
    Cantilever { model, mesh, tip }
}

/// Largest absolute entry.
pub fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}
