//! Shared builders for the rod tests.

use cgcm::rod::SectionShape;

#[path = "../support/rng.rs"]
mod rng;
pub use rng::Rng;

/// A rectangular strip section.
pub fn rectangle(width: f64, thickness: f64) -> SectionShape {
    SectionShape::Rectangle { width, thickness }
}

/// Largest absolute entry.
pub fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}
