//! Shared helpers: the paper's law written out, strip meshes, the effects, a random generator.
#![allow(dead_code)]

use cgcm::adhesion::friction::{FrictionLaw, FrictionLineLoad, SlidingThreshold};
use cgcm::adhesion::{AdhesionLineLoad, FlatSubstrate, LineLoadElement, MomentTreatment};
use cgcm::geometry::{mesh_segments, RodMesh, Segment};
use cgcm::model::dof;
use cgcm::potential::HamakerLaw;
use cgcm::rod::shape::{gauss_legendre, lagrange};
use cgcm::rod::{Material, SectionProfile, SectionShape};
use nalgebra::Vector2;

/// The paper's law (Sec. 4): A_H = 1e-19 J, r0 = 0.4 nm.
pub const LAW: HamakerLaw = HamakerLaw::PAPER;
/// One nanometre [m].
pub const NM: f64 = 1e-9;
/// The paper's material (Sec. 4): E = 2 GPa, nu = 0.2, rho = 1000 kg/m^3.
pub const MATERIAL: Material = Material::PAPER;

/// The half-space traction of paper eq. (12), written out here independently of the library:
/// `T(g) = c [(r0/g)^9 / 45 - (r0/g)^3 / 3]`, `c = A_H / (2 pi r0^3)` [Pa].
pub fn traction_eq12(g: f64) -> f64 {
    let c = 1e-19 / (2.0 * std::f64::consts::PI * 0.4e-9f64.powi(3));
    let x3 = (0.4e-9 / g).powi(3);
    c * (x3 * x3 * x3 / 45.0 - x3 / 3.0)
}

/// The gap of the largest tension `5^(-1/6) r0` (docs/physics.md Sec. 2: 0.305890 nm).
pub fn g_max() -> f64 {
    0.4e-9 * 5f64.powf(-1.0 / 6.0)
}

/// The largest tension `T_min = T(g_max)`, docs/physics.md Sec. 2: -123.570 MPa (checked against
/// that number in `block`).
pub fn t_min() -> f64 {
    traction_eq12(g_max())
}

#[path = "../support/rng.rs"]
mod rng;
pub use rng::Rng;

/// A straight strip from `(0, y)` to `(length, y)` (centreline height `y`), `elements` elements of
/// `order`, rectangular section `width` x `thickness`, the paper's material.
pub fn strip_mesh(
    length: f64,
    elements: usize,
    order: usize,
    y: f64,
    width: f64,
    thickness: f64,
) -> RodMesh {
    let seg = Segment::polyline(
        vec![Vector2::new(0.0, y), Vector2::new(length, y)],
        elements,
        order,
        SectionProfile::uniform(SectionShape::Rectangle { width, thickness }),
        MATERIAL,
    );
    mesh_segments(&[seg]).expect("valid strip")
}

/// The mesh's rod elements as adhesive elements (as the scene builder makes them).
pub fn adhesive_elements(mesh: &RodMesh) -> Vec<LineLoadElement> {
    mesh.elements
        .iter()
        .map(|e| {
            LineLoadElement::new(
                e.nodes().to_vec(),
                e.reference_positions().to_vec(),
                e.reference_angles().to_vec(),
                [e.width_at(-1.0), e.width_at(1.0)],
                [e.thickness_at(-1.0), e.thickness_at(1.0)],
            )
            .unwrap()
        })
        .collect()
}

/// The friction effect with `points` Gauss points, substrate y = 0.
pub fn friction(
    elements: Vec<LineLoadElement>,
    threshold: SlidingThreshold,
    penalty: f64,
    points: usize,
) -> FrictionLineLoad {
    FrictionLineLoad::with_points(
        elements,
        FrictionLaw { threshold, penalty },
        LAW,
        FlatSubstrate { height: 0.0 },
        points,
    )
    .unwrap()
}

/// The normal line load, substrate y = 0, default quadrature and cutoff.
pub fn adhesion(elements: Vec<LineLoadElement>, moment: MomentTreatment) -> AdhesionLineLoad {
    AdhesionLineLoad::new(elements, LAW, FlatSubstrate { height: 0.0 }, moment).unwrap()
}

/// Consistent nodal loads `(dof, value)` of a uniform line load `q` [N/m] in direction
/// `component` along all of the mesh's elements (Gauss quadrature of `N_a q dS`, exact for the
/// polynomial shape functions of a straight element).
pub fn uniform_line_load(mesh: &RodMesh, component: usize, q: f64) -> Vec<(usize, f64)> {
    let mut f = vec![0.0; mesh.nodes.len()];
    let (xg, wg) = gauss_legendre(6);
    for e in &mesh.elements {
        let (mut n, mut dn) = ([0.0; 4], [0.0; 4]);
        for (&x, &w) in xg.iter().zip(&wg) {
            lagrange(e.order(), x, &mut n, &mut dn);
            let ds = e.reference_jacobian(x) * w;
            for (a, &node) in e.nodes().iter().enumerate() {
                f[node] += n[a] * q * ds;
            }
        }
    }
    f.iter()
        .enumerate()
        .map(|(node, &v)| (dof(node, component), v))
        .collect()
}

/// Sum of the entries of `r` on the `component` dofs of every node.
pub fn sum_component(r: &[f64], component: usize) -> f64 {
    r.iter().skip(component).step_by(3).sum()
}
