//! Resultant stiffnesses and inertias of a 3-D rod section.
//!
//! The section is spanned by the directors `a2` (the thickness direction, the planar rod's
//! in-plane height `h`) and `a3` (the width direction, the planar rod's out-of-plane width `w`);
//! `a1` is the (reference) tangent. The constitutive law is linear and diagonal in the material
//! frame (Simo and Vu-Quoc 1986):
//!
//! ```text
//! (N1, N2, N3) = diag(EA, kGA, kGA) Gamma      (M1, M2, M3) = diag(GJ, EI2, EI3) K
//! ```
//!
//! with, for a rectangle `w x h` (w along `a3`, h along `a2`) and a circle of diameter `d`:
//!
//! | quantity | rectangle | circle |
//! |---|---|---|
//! | `A` | `w h` | `pi d^2/4` |
//! | `I2 = int x3^2 dA` (bending about `a2`) | `h w^3/12` | `pi d^4/64` |
//! | `I3 = int x2^2 dA` (bending about `a3`, the planar rod's in-plane bending) | `w h^3/12` | `pi d^4/64` |
//! | `J` (St-Venant torsion) | series below | `pi d^4/32` |
//! | `k` (shear coefficient, both directions) | `5/6` | Cowper `6(1+nu)/(7+6nu)` |
//!
//! The shear coefficients are those of the planar section
//! ([`crate::rod::SectionShape::shear_coefficient`]). The torsion constant of a rectangle with
//! long side `b` and short side `t` is the series of the St-Venant solution (Timoshenko and
//! Goodier, Theory of Elasticity, 3rd ed. 1970, torsion of rectangular bars):
//!
//! ```text
//! J = (b t^3 / 3) [1 - (192 / pi^5) (t / b) sum_{n = 1, 3, 5, ...} tanh(n pi b / (2 t)) / n^5]
//! ```
//!
//! summed until the terms fall below 1e-17 (for a square, J = 0.140577 t^4, Roark's 0.1406 t^4).
//! The inertias per unit reference length are `rho A` and the section's rotary inertia tensor
//! `rho diag(I2 + I3, I2, I3)` in the material frame.

use crate::rod::{Material, SectionProfile, SectionShape};

/// Resultant stiffnesses [N, N m^2] and inertias of a 3-D section.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Section3 {
    /// Axial stiffness EA \[N\].
    pub ea: f64,
    /// Shear stiffness along `a2`, k G A \[N\].
    pub ga2: f64,
    /// Shear stiffness along `a3`, k G A \[N\].
    pub ga3: f64,
    /// Torsional stiffness G J [N m^2].
    pub gj: f64,
    /// Bending stiffness about `a2`, E I2 [N m^2].
    pub ei2: f64,
    /// Bending stiffness about `a3`, E I3 [N m^2].
    pub ei3: f64,
    /// Mass per length rho A [kg/m].
    pub rho_a: f64,
    /// Rotary inertia per length about `a2`, rho I2 [kg m].
    pub rho_i2: f64,
    /// Rotary inertia per length about `a3`, rho I3 [kg m].
    pub rho_i3: f64,
}

impl Section3 {
    /// The section of `shape` in `material` (module docs).
    pub fn from_shape(shape: &SectionShape, material: &Material) -> Self {
        let (e, g, rho) = (
            material.youngs_modulus,
            material.shear_modulus(),
            material.density,
        );
        let a = shape.area();
        let k = shape.shear_coefficient(material.poisson_ratio);
        let (i2, i3) = match *shape {
            SectionShape::Rectangle { width, thickness } => (
                thickness * width.powi(3) / 12.0,
                width * thickness.powi(3) / 12.0,
            ),
            SectionShape::Circle { .. } => {
                let i = shape.second_moment();
                (i, i)
            }
        };
        Section3 {
            ea: e * a,
            ga2: k * g * a,
            ga3: k * g * a,
            gj: g * torsion_constant(shape),
            ei2: e * i2,
            ei3: e * i3,
            rho_a: rho * a,
            rho_i2: rho * i2,
            rho_i3: rho * i3,
        }
    }

    /// The section at arc-length fraction `t` of `profile`.
    pub fn from_profile(profile: &SectionProfile, t: f64, material: &Material) -> Self {
        Self::from_shape(&profile.shape_at(t), material)
    }

    /// `diag(EA, kGA2, kGA3)`.
    pub fn force_stiffness(&self) -> [f64; 3] {
        [self.ea, self.ga2, self.ga3]
    }

    /// `diag(GJ, EI2, EI3)`.
    pub fn moment_stiffness(&self) -> [f64; 3] {
        [self.gj, self.ei2, self.ei3]
    }
}

/// St-Venant torsion constant J [m^4] (module docs).
pub fn torsion_constant(shape: &SectionShape) -> f64 {
    match *shape {
        SectionShape::Circle { diameter } => std::f64::consts::PI * diameter.powi(4) / 32.0,
        SectionShape::Rectangle { width, thickness } => {
            let (b, t) = if width >= thickness {
                (width, thickness)
            } else {
                (thickness, width)
            };
            let mut sum = 0.0;
            let mut n = 1.0f64;
            loop {
                let term = (n * std::f64::consts::PI * b / (2.0 * t)).tanh() / n.powi(5);
                sum += term;
                if term < 1e-17 {
                    break;
                }
                n += 2.0;
            }
            b * t.powi(3) / 3.0 * (1.0 - 192.0 / std::f64::consts::PI.powi(5) * (t / b) * sum)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Square: J / t^4 = 0.1406 (Roark's Formulas for Stress and Strain, torsion of a square of
    /// side 2a: K = 2.25 a^4 = 0.1406 t^4; 4 digits, tolerance 5e-5); thin strip b/t = 100:
    /// J -> (b t^3/3)(1 - 0.630 t/b) (Timoshenko and Goodier, the limit for b >> t, whose
    /// 0.630 is rounded: tolerance 1e-5 relative, the rounding contributes 3e-6); circle: the polar
    /// moment.
    #[test]
    fn torsion_constants() {
        let sq = torsion_constant(&SectionShape::Rectangle {
            width: 1.0,
            thickness: 1.0,
        });
        assert!((sq - 0.1406).abs() < 5e-5, "square J = {sq}");
        let strip = torsion_constant(&SectionShape::Rectangle {
            width: 1e-4,
            thickness: 1e-2,
        });
        let thin = 1e-2 * 1e-12 / 3.0 * (1.0 - 0.630 * 1e-2);
        assert!((strip / thin - 1.0).abs() < 1e-5, "{strip:e} vs {thin:e}");
        let d = 0.3;
        let c = torsion_constant(&SectionShape::Circle { diameter: d });
        assert!((c - std::f64::consts::PI * d.powi(4) / 32.0).abs() < 1e-18);
    }

    /// The in-plane quantities equal the planar section's (EA, kGA, EI = EI3).
    #[test]
    fn planar_quantities_match_the_planar_section() {
        let m = Material::PAPER;
        let shape = SectionShape::Rectangle {
            width: 2e-3,
            thickness: 5e-4,
        };
        let p = SectionProfile::uniform(shape).props_at(0.0, &m);
        let s = Section3::from_shape(&shape, &m);
        assert_eq!(s.ea, p.ea);
        assert_eq!(s.ga2, p.gas);
        assert_eq!(s.ei3, p.ei);
        assert_eq!(s.rho_i3, p.rho_i);
        assert!((s.ei2 / s.ei3 - 16.0).abs() < 1e-12);
    }
}
