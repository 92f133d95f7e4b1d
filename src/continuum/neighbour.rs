//! Rigid neighbours of a deformable body, the closest-point projection (paper eq. 3-4) and the
//! coarse-grained energy density.
//!
//! For a point `x` of body k, the projection gives the distance `r = |x - x_p|` to the closest
//! point `x_p` of the neighbour's surface, the neighbour's outward normal there `n_p = grad r`, and
//! the Hessian `grad grad r` (zero for a flat; `(I - n_p n_p) / |x - c|` for a sphere of centre `c`).
//!
//! The energy density of body k per reference volume at distance `r` is `T(r)` (see
//! [`crate::potential::halfspace`]: `T = beta_k Phi_l`, `J_l = 1` for a rigid neighbour): the flat
//! law `T = c [x^9/45 - x^3/3]` (`x = r0 / r`), or, with curvature factors for a spherical neighbour
//! of radius `R`, `T = c [f1(r, R) x^9/45 - f2(r, R) x^3/3]`, which is the exact point-ball
//! integral (see [`crate::potential::curvature`]). Its first and second `r`-derivatives are given
//! in closed form for the consistent tangents: with `t = r / R`, `f2 = 8 (2 + t)^-3`,
//! `f1 = 4 P(t) (2 + t)^-9`, `P = 128 + 432 t + 648 t^2 + 552 t^3 + 288 t^4 + 90 t^5 + 15 t^6`.
//!
//! Failure cases of the projection: a point at the sphere's centre has no unique closest point
//! ([`ProjectionFailure::AtCentre`]); a point inside the neighbour (`r <= 0`, penetration) is
//! reported by the adhesion effects as an error so that the solver cuts the step back.

use crate::potential::HamakerLaw;
use crate::{Error, Result};
use nalgebra::{Matrix2, SMatrix, SVector, Vector2};

/// A rigid neighbour body.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum RigidNeighbour {
    /// The half-space `y < height` (outward normal `+y`).
    Flat {
        /// Height y_s of the surface \[m\].
        height: f64,
    },
    /// A ball (axisymmetry: centre on the axis) or, in plane strain, a circular cylinder.
    Sphere {
        /// Centre \[m\].
        centre: [f64; 2],
        /// Radius \[m\].
        radius: f64,
    },
}

/// Result of a closest-point projection in `D` dimensions ([`Projection`] in 2-D,
/// [`super::hex_adhesion::Projection3`] in 3-D).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProjectionIn<const D: usize> {
    /// Distance `r` to the surface (negative inside) \[m\].
    pub r: f64,
    /// Outward normal of the neighbour at the closest point, `n_p = grad r`.
    pub normal: SVector<f64, D>,
    /// `grad grad r` [1/m]: zero (flat), `(I - n_p n_p^T) / |x - c|` (sphere).
    pub hessian: SMatrix<f64, D, D>,
    /// Curvature radius of the neighbour at the closest point (infinite for a flat) \[m\].
    pub radius: f64,
}

/// Result of a closest-point projection in 2-D.
pub type Projection = ProjectionIn<2>;

/// Why a projection failed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ProjectionFailure {
    /// The point is at the sphere's centre: every surface point is closest.
    AtCentre,
}

/// The check of a flat rigid neighbour, 2-D or 3-D: a finite height.
pub(crate) fn validate_flat(height: f64) -> Result<()> {
    if height.is_finite() {
        Ok(())
    } else {
        Err(Error::invalid("neighbour.height", height, "must be finite"))
    }
}

/// The check of a spherical rigid neighbour, 2-D or 3-D: a positive radius, a finite centre.
pub(crate) fn validate_sphere(centre: &[f64], radius: f64) -> Result<()> {
    crate::error::require_positive("neighbour.radius", radius, "m")?;
    if centre.iter().all(|c| c.is_finite()) {
        Ok(())
    } else {
        Err(Error::invalid(
            "neighbour.centre",
            format!("{centre:?}"),
            "must be finite",
        ))
    }
}

impl RigidNeighbour {
    /// Check the parameters (positive radius; finite values).
    pub fn validate(&self) -> Result<()> {
        match *self {
            RigidNeighbour::Flat { height } => validate_flat(height),
            RigidNeighbour::Sphere { centre, radius } => validate_sphere(&centre, radius),
        }
    }

    /// Closest-point projection of `x` onto the neighbour's surface.
    pub fn project(&self, x: &Vector2<f64>) -> Result<Projection, ProjectionFailure> {
        match *self {
            RigidNeighbour::Flat { height } => Ok(Projection {
                r: x.y - height,
                normal: Vector2::new(0.0, 1.0),
                hessian: Matrix2::zeros(),
                radius: f64::INFINITY,
            }),
            RigidNeighbour::Sphere { centre, radius } => {
                let d = x - Vector2::new(centre[0], centre[1]);
                let s = d.norm();
                if s <= 1e-12 * radius {
                    return Err(ProjectionFailure::AtCentre);
                }
                let n = d / s;
                Ok(Projection {
                    r: s - radius,
                    normal: n,
                    hessian: (Matrix2::identity() - n * n.transpose()) / s,
                    radius,
                })
            }
        }
    }
}

/// `(f, df/dr, d2f/dr2)` of the attractive curvature factor `f2(r, R) = 8 (2 + r/R)^-3`.
pub fn f2_with_derivatives(r: f64, radius: f64) -> (f64, f64, f64) {
    let u = 2.0 + r / radius;
    let u3 = u * u * u;
    (
        8.0 / u3,
        -24.0 / (u3 * u * radius),
        96.0 / (u3 * u * u * radius * radius),
    )
}

/// `(f, df/dr, d2f/dr2)` of the repulsive curvature factor `f1(r, R) = 4 P(t) (2 + t)^-9`.
pub fn f1_with_derivatives(r: f64, radius: f64) -> (f64, f64, f64) {
    let t = r / radius;
    let p = 128.0 + t * (432.0 + t * (648.0 + t * (552.0 + t * (288.0 + t * (90.0 + 15.0 * t)))));
    let dp = 432.0 + t * (1296.0 + t * (1656.0 + t * (1152.0 + t * (450.0 + 90.0 * t))));
    let ddp = 1296.0 + t * (3312.0 + t * (3456.0 + t * (1800.0 + 450.0 * t)));
    let u = 2.0 + t;
    let u9 = u.powi(9);
    let f = 4.0 * p / u9;
    let df = 4.0 * (dp / u9 - 9.0 * p / (u9 * u));
    let ddf = 4.0 * (ddp / u9 - 18.0 * dp / (u9 * u) + 90.0 * p / (u9 * u * u));
    (f, df / radius, ddf / (radius * radius))
}

/// The coarse-grained energy density `T(r)` of body k and its first two `r`-derivatives
/// `(T, T', T'')` [Pa, Pa/m, Pa/m^2] at distance `r` from a neighbour of curvature radius `radius`
/// (infinite: the flat law). With `curvature_factors` false the flat law is used for any radius
/// (paper eq. 3, 4 with `f1 = f2 = 1`).
pub fn energy_density(law: &HamakerLaw, r: f64, radius: f64, curvature_factors: bool) -> [f64; 3] {
    let c = law.traction_scale();
    let x = law.r0 / r;
    let x3 = x * x * x;
    let x9 = x3 * x3 * x3;
    let (f1, d1, dd1, f2, d2, dd2) = if curvature_factors && radius.is_finite() {
        let a = f1_with_derivatives(r, radius);
        let b = f2_with_derivatives(r, radius);
        (a.0, a.1, a.2, b.0, b.1, b.2)
    } else {
        (1.0, 0.0, 0.0, 1.0, 0.0, 0.0)
    };
    let t = c * (f1 * x9 / 45.0 - f2 * x3 / 3.0);
    let t1 = c * (d1 * x9 / 45.0 - f1 * x9 / (5.0 * r) - d2 * x3 / 3.0 + f2 * x3 / r);
    let t2 = c
        * (dd1 * x9 / 45.0 - 2.0 * d1 * x9 / (5.0 * r) + 2.0 * f1 * x9 / (r * r) - dd2 * x3 / 3.0
            + 2.0 * d2 * x3 / r
            - 4.0 * f2 * x3 / (r * r));
    [t, t1, t2]
}
