//! Three-dimensional geometrically exact rods (Simo 1985; Simo and Vu-Quoc 1986) with the
//! objective, path-independent interpolation of rotations of Crisfield and Jelenic (1999).
//!
//! - [`rotation`]: exponential and logarithmic maps, the tangent operator and its inverse;
//! - [`jet`]: forward differentiation: first-order duals for the element's tangent and
//!   second-order jets for the reference derivatives of its energy;
//! - [`section`]: the six resultant stiffnesses (EA, kGA2, kGA3, GJ, EI2, EI3) and the inertias of
//!   rectangular and circular sections, with the St-Venant torsion constant;
//! - [`element`]: the element of order 1-3 (formulation in its docs);
//! - [`adhesion`]: the adhesion line load (paper eq. 10-13) against a rigid flat substrate, the
//!   planar line load applied section by section (formulation and checks in its docs);
//! - [`statics`]: nodal state with multiplicative rotation update, supports, dead and follower
//!   nodal loads, and a load-stepping Newton solver;
//! - [`dynamics`]: the Simo-Vu-Quoc (1988) Newmark scheme on the rotation group with consistent
//!   rotary inertia and the gyroscopic term, objective Rayleigh-type damping, an energy ledger,
//!   adaptive steps, and the linear modal analysis (formulation and derivations in its docs).
//!
//! Verified in `tests/rod3d.rs`: finite-difference checks of the internal force and tangent
//! (orders 1-3), a stress-free curved and twisted reference, objectivity, a load cycle (path
//! independence), equality with the planar rod of [`crate::rod`] (1e-15), the roll-up by an end
//! moment about a skew axis and the helix under moment plus torque (closed forms, convergence
//! rates 2p), the Bathe-Bolourchi 45-degree bend (published tip positions), and the mass
//! matrix's total mass and rotary inertia. The dynamics and modal analysis are verified in
//! `tests/rod3d_dynamics.rs`, the adhesion line load in `tests/rod3d_adhesion.rs`.
//!
//! # Cost
//! The element's internal force is written in closed form and its tangent taken by first-order
//! dual numbers over the `3 (p + 1)` rotation increments ([`element`] module docs); the
//! second-order forward differentiation of the energy ([`jet`]) is kept as the reference it is
//! tested against. On the 3-D seta (68 quadratic elements, 822 dofs) one pull-off at 0.1 m/s
//! took 58 s with the second-order jets before 2026-12-25 and takes 13-15 s since
//! (`figures/accuracy/benchmarks.md`, "The 3-D seta").

pub mod adhesion;
pub mod dynamics;
pub mod element;
pub mod jet;
pub mod rotation;
pub mod section;
pub mod statics;

pub use adhesion::{AdhesiveSection, LineLoad3, Plane};
pub use dynamics::Rod3Dynamics;
pub use element::{Rod3Element, SectionSource};
pub use section::Section3;
pub use statics::{Adhesion3, Load3, Rod3Model, Rod3State, Static3Settings};
