//! The molecular level and its coarse graining (paper eq. 1-4, 7, 12).
//!
//! - [`lj`]: the Lennard-Jones pair potential `phi` (paper eq. 2), its sigma form and Hamaker's constant.
//! - [`halfspace`]: [`HamakerLaw`], the coarse-grained half-space laws: point energy `Phi`, body force
//!   `B` (eq. 3), traction `T` (eq. 4, 12), energy per area `W`, and the derived constants.
//! - [`curvature`]: the curvature factors `f1`, `f2` of eq. (4) for a spherical neighbour and the angle
//!   factor `theta_k` of eq. (7), with their derivations.
//! - [`bodies`]: closed-form sphere - half-space and sphere - sphere interactions and the Derjaguin
//!   limits, the references for the surface formulation.
//!
//! Sign convention: a positive traction, body force or force is repulsive (pushes body k away from its
//! neighbour, along the neighbour's outward normal `n_p`). SI units throughout: distances in m,
//! energies in J, tractions in Pa, body forces in N/m^3, densities in 1/m^3.

pub mod bodies;
pub mod curvature;
pub mod halfspace;
pub mod lj;

pub use curvature::{angle_factor, attractive_curvature_factor, repulsive_curvature_factor};
pub use halfspace::HamakerLaw;
pub use lj::{epsilon_from_hamaker, hamaker_constant, LennardJones};
