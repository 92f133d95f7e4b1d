//! Material and cross-section of a planar rod, with dimensions that vary linearly along a segment.
//!
//! A section has an in-plane height `h` ("thickness", the dimension along the director `a2`, which
//! the adhesion law of paper eq. (10)-(13) integrates across) and an out-of-plane width `w`. For a
//! circle both are the diameter `d`. From them:
//!
//! | quantity | rectangle `w x h` | circle `d` | unit |
//! |---|---|---|---|
//! | area `A` | `w h` | `pi d^2 / 4` | m^2 |
//! | second moment `I` (bending in the plane) | `w h^3 / 12` | `pi d^4 / 64` | m^4 |
//! | shear coefficient `kappa` | `5/6` | `6 (1 + nu) / (7 + 6 nu)` | - |
//!
//! The rectangle's `kappa = 5/6` is the classical energy-consistent value (Reissner); the circle's is
//! Cowper's (G. R. Cowper, "The shear coefficient in Timoshenko's beam theory", J. Appl. Mech. 33,
//! 335-340, 1966, Table 1). The shear modulus is `G = E / (2 (1 + nu))` (isotropic, linear elastic,
//! paper Sec. 4). Resultant stiffnesses are `EA`, `kappa G A`, `EI`; the inertias per unit reference
//! length are `rho A` [kg/m] and `rho I` [kg m].
//!
//! A [`SectionProfile`] interpolates each dimension linearly in the arc-length fraction
//! `t in [0, 1]` of its segment between `start` (t = 0) and `end` (t = 1). Both ends must be of the
//! same shape kind. `A` and `I` are therefore polynomials in `t` (up to degree 2 and 4).

use crate::error::require_positive;
use crate::{Error, Result};

/// Isotropic linear-elastic material.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Young's modulus E \[Pa\] (paper Sec. 4: 2 GPa).
    pub youngs_modulus: f64,
    /// Poisson's ratio nu [-] (paper Sec. 4: 0.2).
    pub poisson_ratio: f64,
    /// Mass density rho [kg/m^3] (paper Sec. 4: 1000 kg/m^3).
    pub density: f64,
}

impl Material {
    /// The paper's material: E = 2 GPa, nu = 0.2, rho = 1000 kg/m^3 (paper Sec. 4).
    pub const PAPER: Material = Material {
        youngs_modulus: 2e9,
        poisson_ratio: 0.2,
        density: 1000.0,
    };

    /// Shear modulus G = E / (2 (1 + nu)) \[Pa\].
    pub fn shear_modulus(&self) -> f64 {
        self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))
    }

    /// Check E > 0, -1 < nu < 0.5, rho > 0; `field` is the dotted path of the material.
    pub fn validate(&self, field: &str) -> Result<()> {
        require_positive(
            &format!("{field}.youngs_modulus"),
            self.youngs_modulus,
            "Pa",
        )?;
        let nu = self.poisson_ratio;
        if !(nu.is_finite() && nu > -1.0 && nu < 0.5) {
            return Err(Error::invalid(
                format!("{field}.poisson_ratio"),
                nu,
                "must lie in (-1, 0.5) for an isotropic elastic solid",
            ));
        }
        require_positive(&format!("{field}.density"), self.density, "kg/m^3")
    }
}

/// The shape and dimensions of a cross-section.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum SectionShape {
    /// Rectangle: `width` out of plane, `thickness` in plane (the height h of the adhesion law).
    Rectangle {
        /// Out-of-plane width w \[m\].
        width: f64,
        /// In-plane thickness h \[m\].
        thickness: f64,
    },
    /// Solid circle.
    Circle {
        /// Diameter d \[m\].
        diameter: f64,
    },
}

impl SectionShape {
    /// Out-of-plane width w \[m\] (the diameter of a circle).
    pub fn width(&self) -> f64 {
        match *self {
            SectionShape::Rectangle { width, .. } => width,
            SectionShape::Circle { diameter } => diameter,
        }
    }

    /// In-plane thickness h \[m\] (the diameter of a circle).
    pub fn thickness(&self) -> f64 {
        match *self {
            SectionShape::Rectangle { thickness, .. } => thickness,
            SectionShape::Circle { diameter } => diameter,
        }
    }

    /// Area A [m^2].
    pub fn area(&self) -> f64 {
        match *self {
            SectionShape::Rectangle { width, thickness } => width * thickness,
            SectionShape::Circle { diameter } => std::f64::consts::PI * diameter * diameter / 4.0,
        }
    }

    /// Second moment of area for bending in the plane, I [m^4].
    pub fn second_moment(&self) -> f64 {
        match *self {
            SectionShape::Rectangle { width, thickness } => width * thickness.powi(3) / 12.0,
            SectionShape::Circle { diameter } => std::f64::consts::PI * diameter.powi(4) / 64.0,
        }
    }

    /// Shear coefficient kappa: 5/6 for a rectangle, 6(1+nu)/(7+6nu) for a circle (Cowper 1966).
    pub fn shear_coefficient(&self, nu: f64) -> f64 {
        match self {
            SectionShape::Rectangle { .. } => 5.0 / 6.0,
            SectionShape::Circle { .. } => 6.0 * (1.0 + nu) / (7.0 + 6.0 * nu),
        }
    }

    fn kind(&self) -> &'static str {
        match self {
            SectionShape::Rectangle { .. } => "rectangle",
            SectionShape::Circle { .. } => "circle",
        }
    }

    /// Check the dimensions are positive.
    pub fn validate(&self, field: &str) -> Result<()> {
        match *self {
            SectionShape::Rectangle { width, thickness } => {
                require_positive(&format!("{field}.width"), width, "m")?;
                require_positive(&format!("{field}.thickness"), thickness, "m")
            }
            SectionShape::Circle { diameter } => {
                require_positive(&format!("{field}.diameter"), diameter, "m")
            }
        }
    }

    /// Linear interpolation `(1 - t) self + t other` of the dimensions (same kind assumed).
    fn lerp(&self, other: &SectionShape, t: f64) -> SectionShape {
        let l = |a: f64, b: f64| a + t * (b - a);
        match (*self, *other) {
            (
                SectionShape::Rectangle {
                    width: w0,
                    thickness: h0,
                },
                SectionShape::Rectangle {
                    width: w1,
                    thickness: h1,
                },
            ) => SectionShape::Rectangle {
                width: l(w0, w1),
                thickness: l(h0, h1),
            },
            (SectionShape::Circle { diameter: d0 }, SectionShape::Circle { diameter: d1 }) => {
                SectionShape::Circle {
                    diameter: l(d0, d1),
                }
            }
            _ => panic!("section profile mixes shape kinds; validate() rejects this"),
        }
    }
}

/// Resultant stiffnesses and inertias of a section, per unit reference length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SectionProps {
    /// Axial stiffness EA \[N\].
    pub ea: f64,
    /// Shear stiffness kappa G A \[N\].
    pub gas: f64,
    /// Bending stiffness EI [N m^2].
    pub ei: f64,
    /// Mass per length rho A [kg/m].
    pub rho_a: f64,
    /// Rotary inertia per length rho I [kg m].
    pub rho_i: f64,
}

/// A section whose dimensions vary linearly with arc length from `start` to `end`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SectionProfile {
    /// Section at the segment start (arc-length fraction t = 0).
    pub start: SectionShape,
    /// Section at the segment end (t = 1).
    pub end: SectionShape,
}

impl SectionProfile {
    /// A constant section.
    pub fn uniform(shape: SectionShape) -> Self {
        SectionProfile {
            start: shape,
            end: shape,
        }
    }

    /// Check both ends and that they are of the same shape kind.
    pub fn validate(&self, field: &str) -> Result<()> {
        self.start.validate(&format!("{field}.start"))?;
        self.end.validate(&format!("{field}.end"))?;
        if self.start.kind() != self.end.kind() {
            return Err(Error::invalid(
                format!("{field}.end.shape"),
                self.end.kind(),
                format!(
                    "must be the same shape as `{field}.start.shape` = {}",
                    self.start.kind()
                ),
            ));
        }
        Ok(())
    }

    /// The section at arc-length fraction `t` (0 = start, 1 = end).
    pub fn shape_at(&self, t: f64) -> SectionShape {
        self.start.lerp(&self.end, t)
    }

    /// In-plane thickness h(t) \[m\].
    pub fn thickness_at(&self, t: f64) -> f64 {
        self.shape_at(t).thickness()
    }

    /// Out-of-plane width w(t) \[m\].
    pub fn width_at(&self, t: f64) -> f64 {
        self.shape_at(t).width()
    }

    /// Resultant stiffnesses and inertias at `t` for `material`.
    pub fn props_at(&self, t: f64, material: &Material) -> SectionProps {
        let s = self.shape_at(t);
        let (a, i) = (s.area(), s.second_moment());
        let e = material.youngs_modulus;
        SectionProps {
            ea: e * a,
            gas: s.shear_coefficient(material.poisson_ratio) * material.shear_modulus() * a,
            ei: e * i,
            rho_a: material.density * a,
            rho_i: material.density * i,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rectangle_and_circle_properties() {
        let m = Material::PAPER;
        let p = SectionProfile::uniform(SectionShape::Rectangle {
            width: 2.0,
            thickness: 3.0,
        })
        .props_at(0.5, &m);
        assert!((p.ea - 2e9 * 6.0).abs() < 1e-3);
        assert!((p.ei - 2e9 * 2.0 * 27.0 / 12.0).abs() < 1e-3);
        assert!((p.gas - 5.0 / 6.0 * 2e9 / 2.4 * 6.0).abs() < 1e-3);
        let c = SectionProfile {
            start: SectionShape::Circle { diameter: 1.0 },
            end: SectionShape::Circle { diameter: 3.0 },
        };
        assert!((c.thickness_at(0.25) - 1.5).abs() < 1e-15);
        assert!((c.width_at(0.25) - 1.5).abs() < 1e-15);
        let bad = SectionProfile {
            start: SectionShape::Circle { diameter: 1.0 },
            end: SectionShape::Rectangle {
                width: 1.0,
                thickness: 1.0,
            },
        };
        let e = bad.validate("segments[0].profile").unwrap_err().to_string();
        assert!(e.contains("segments[0].profile.end.shape"), "{e}");
    }
}
