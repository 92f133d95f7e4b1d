//! Planar geometrically exact rods (Reissner; Simo and Vu-Quoc): sections, elements, mass.
//!
//! - [`section`]: material, cross-section shapes and linearly varying profiles (EA, kGA, EI, rho A,
//!   rho I);
//! - [`element`]: the element of order 1-3 with reduced integration, internal force, consistent
//!   tangent and consistent mass;
//! - [`effect`]: the elements as one [`crate::model::Effect`];
//! - [`shape`]: Lagrange functions and Gauss rules shared with the adhesion line load.

pub mod effect;
pub mod element;
pub mod section;
pub mod shape;

pub use effect::ElasticRod;
pub use element::RodElement;
pub use section::{Material, SectionProfile, SectionProps, SectionShape};
