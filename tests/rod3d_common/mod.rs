//! Shared by the 3-D rod tests (`tests/rod3d.rs`, `tests/rod3d_dynamics.rs`,
//! `tests/rod3d_adhesion.rs`, each with `mod rod3d_common;`): a deterministic generator, section
//! frames from a tangent, the largest magnitude of a slice, a rod along a curve, and the planar
//! rod's clamped static solve that the 3-D rod is compared with.
#![allow(dead_code)]

use cgcm::geometry::RodMesh;
use cgcm::model::{dof, Constraint, Effect, Model, Motion};
use cgcm::rod::shape::node_coordinates;
use cgcm::rod3d::{Rod3Element, Rod3Model, Rod3State, SectionSource};
use cgcm::solve::{solve_static, NewtonSettings, StaticSettings};
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

#[path = "../support/rng.rs"]
mod rng;
pub use rng::Rng;

impl Rng {
    /// A vector with components uniform in [-a, a).
    pub fn vec(&mut self, a: f64) -> Vector3<f64> {
        Vector3::new(a * self.sym(), a * self.sym(), a * self.sym())
    }
}

/// The rotation whose columns are `a1 = t`, `a2`, `a3` (right-handed, orthonormalised from `t`
/// and an approximate `a3`).
pub fn frame(t: Vector3<f64>, a3_hint: Vector3<f64>) -> UnitQuaternion<f64> {
    let a1 = t.normalize();
    let a2 = a3_hint.cross(&a1).normalize();
    let a3 = a1.cross(&a2);
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(Matrix3::from_columns(
        &[a1, a2, a3],
    )))
}

/// Largest magnitude of the entries.
pub fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

/// How a [`SectionSource::Profile`] is laid over the elements of [`rod_along`].
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum ProfileSpan {
    /// The profile runs once along the whole rod: element `k` of `n` takes the arc-length
    /// fractions `[k / n, (k + 1) / n]` of it.
    WholeRod,
    /// Every element takes the section source as given (its `t_range` unchanged).
    EachElement,
}

/// A rod of `elements` elements of `order` along `curve(s)`, s in [0, 1] (tangent `dcurve`),
/// section frames from `frame(tangent, a3_hint)`, no supports. Nodes: element ends first along
/// the rod (node `elements` is the end at s = 1), then each element's interior nodes.
pub fn rod_along(
    elements: usize,
    order: usize,
    curve: &dyn Fn(f64) -> Vector3<f64>,
    dcurve: &dyn Fn(f64) -> Vector3<f64>,
    a3_hint: Vector3<f64>,
    sections: SectionSource,
    span: ProfileSpan,
) -> Rod3Model {
    let n_end = elements + 1;
    let ne = elements as f64;
    let xi = node_coordinates(order);
    let mut x = Vec::new();
    let mut q = Vec::new();
    let mut push = |s: f64| {
        x.push(curve(s));
        q.push(frame(dcurve(s), a3_hint));
    };
    for i in 0..n_end {
        push(i as f64 / elements as f64);
    }
    let mut elems = Vec::new();
    for e in 0..elements {
        let mut nodes = vec![e, e + 1];
        for &p in &xi[2..] {
            nodes.push(n_end + e * (order - 1) + nodes.len() - 2);
            push((e as f64 + 0.5 * (1.0 + p)) / elements as f64);
        }
        elems.push(nodes);
    }
    let elements: Vec<Rod3Element> = elems
        .into_iter()
        .enumerate()
        .map(|(k, nodes)| {
            let src = match (span, sections) {
                (
                    ProfileSpan::WholeRod,
                    SectionSource::Profile {
                        profile, material, ..
                    },
                ) => SectionSource::Profile {
                    profile,
                    material,
                    t_range: [k as f64 / ne, (k + 1) as f64 / ne],
                },
                (_, u) => u,
            };
            Rod3Element::new(
                nodes.clone(),
                nodes.iter().map(|&i| x[i]).collect(),
                nodes.iter().map(|&i| q[i]).collect(),
                src,
            )
            .unwrap()
        })
        .collect();
    Rod3Model::new(Rod3State { x, q }, elements).unwrap()
}

/// The planar rod `mesh` with `effects`, clamped (all three dofs) at node `root`, solved
/// statically in 10 load steps to a relative tolerance of 1e-12: the displacement
/// `(u_x, u_y, theta)` of node `tip`.
pub fn planar_clamped_solve(
    mesh: &RodMesh,
    effects: Vec<Box<dyn Effect>>,
    root: usize,
    tip: usize,
) -> [f64; 3] {
    let constraints = (0..3)
        .map(|c| Constraint {
            dof: dof(root, c),
            motion: Motion::Fixed,
        })
        .collect();
    let mut model = Model::new(mesh.nodes.clone(), effects, constraints).unwrap();
    let settings = StaticSettings {
        steps: 10,
        newton: NewtonSettings {
            rel_tol: 1e-12,
            ..Default::default()
        },
        ..Default::default()
    };
    let path = solve_static(&mut model, None, &settings).expect("planar solve");
    let u = &path.last().u;
    [u[dof(tip, 0)], u[dof(tip, 1)], u[dof(tip, 2)]]
}
