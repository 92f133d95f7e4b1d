//! The molecular level and its coarse graining (paper eq. 1-4, 12).
//!
//! Sign convention: a positive traction or body force is repulsive (pushes the body away from its
//! neighbour along the neighbour's outward normal `n_p`). Distances `r` are in metres, energies in joules.

mod halfspace;

pub use halfspace::HamakerLaw;
