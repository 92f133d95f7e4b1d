//! Deformable continua and the general finite-element CGCM (paper Sec. 3, eq. 1-8).
//!
//! - [`material`]: compressible neo-Hookean law (linear isotropic E, nu in the small-strain limit).
//! - [`solid`]: nonlinear Q4 / Q9 quadrilaterals, plane strain and axisymmetric, as an `Effect`.
//! - [`mesh`]: structured meshes of a rectangle and a sphere cap, graded toward the contact zone.
//! - [`neighbour`]: rigid neighbours (flat, sphere), the closest-point projection and the
//!   coarse-grained energy density `T(r)` with optional curvature factors.
//! - [`adhesion`]: the two CGCM formulations, body force (paper eq. 3, 5) and surface traction
//!   (paper eq. 4, 7), with consistent tangents and the cutoff.
//! - [`hex`], [`hex_adhesion`], [`hex_sphere`]: 3-D hexahedra (H8, H27, neo-Hookean), the body-force
//!   CGCM against a rigid flat or sphere in 3-D, and the quarter-symmetric 3-D sphere on a flat
//!   (the twin of the axisymmetric scene); dof 2 of a 3-D node is `u_z`.
//! - [`pair`]: a deformable neighbour: the body force of one solid against the current surface of
//!   another (closest-point projection onto its surface segments), and [`scenario::SpherePair`].
//! - [`pair_surface`]: the surface-traction twin of [`pair`] (paper eq. 4, 7), the reaction lumped
//!   onto the other body's closest segment.
//! - [`path`]: displacement control of a far face with step cut-back, ending at the limit point.
//!
//! The 2-D solids use dofs 0 and 1 of the model's three dofs per node; dof 2 is fixed.

pub mod adhesion;
pub mod hex;
pub mod hex_adhesion;
pub mod hex_sphere;
pub mod material;
pub mod mesh;
pub mod neighbour;
pub mod pair;
pub mod pair_surface;
pub mod path;
pub mod scenario;
pub mod solid;
pub mod theory;

pub use adhesion::{BodyForceAdhesion, SurfaceAdhesion, SurfaceDensity};
pub use material::NeoHookean;
pub use mesh::QuadMesh;
pub use neighbour::{Projection, RigidNeighbour};
pub use solid::{Analysis, SolidBody};
