//! Curvature factors `f1`, `f2` and the angle factor `theta_k` of the surface formulation
//! (paper eq. 4 and 7).
//!
//! # Curvature factors for a locally spherical neighbour
//!
//! The traction of paper eq. (4) is the interaction energy per volume of body k at the point `x_k`,
//! `T = beta_k Phi_l(x_k)` (see [`super::halfspace`]). When the neighbour l is, near the closest point,
//! a ball of radius `R` and `r` is the distance of `x_k` from its surface (centre distance
//! `s = R + r`), the point-ball integrals of the two LJ terms are exact. Integrating over spherical
//! shells about `x_k` (the part of the shell of radius `d` inside the ball has area
//! `pi d (R^2 - (s - d)^2) / s`, `s - R <= d <= s + R`):
//!
//! ```text
//! int_ball d^-6  dV = 4 pi R^3 / (3 (s^2 - R^2)^3)
//! int_ball d^-12 dV = 4 pi R^3 (5 R^6 + 45 R^4 s^2 + 63 R^2 s^4 + 15 s^6) / (45 (s^2 - R^2)^9)
//! ```
//!
//! The flat half-space gives `pi / (6 r^3)` and `pi / (45 r^9)`. The curvature factors are the ratios,
//! with `s^2 - R^2 = r (2R + r)` and `t = r / R`:
//!
//! ```text
//! f2(r, R) = 8 R^3 / (2R + r)^3                                   = 8 / (2 + t)^3
//! f1(r, R) = 4 R^3 (128 R^6 + 432 R^5 r + 648 R^4 r^2 + 552 R^3 r^3
//!                   + 288 R^2 r^4 + 90 R r^5 + 15 r^6) / (2R + r)^9  = 4 P(t) / (2 + t)^9
//! ```
//!
//! Both are 1 at `t = 0` and `1 - (3/2) t + O(t^2)` (f2), `1 - (9/8) t + O(t^2)` (f1) for small `t`, so
//! the flat law (f1 = f2 = 1) has a relative error of order `r / R`. With `f1`, `f2`, paper eq. (4) is
//! exact for a spherical neighbour (`J_l = 1`). A concave neighbour (`R < 0`) is not covered.
//!
//! # The angle factor theta_k
//!
//! The paper (eq. 7) integrates `T_k theta_k`, with `T_k = T n_p`, over the reference surface of body
//! k and leaves `theta_k` to Sauer and Li (2007). Our derivation: the interaction energy of body k is
//! `Pi_k = int_Bk beta_k Phi_l dv`, so the total force on body k is, by the divergence theorem,
//!
//! ```text
//! F_k = - int_Bk grad(beta_k Phi_l) dv = - int_dBk T n_k da,        T = beta_k Phi_l,
//! ```
//!
//! with `n_k` the outward normal of body k (exact for any shape; `Phi_l` is the exact field). The
//! paper's traction acts along `n_p`; projecting the exact surface density `-T n_k` on `n_p` gives
//!
//! ```text
//! F_k ~= int_dBk T n_p theta_k da,     theta_k = -(n_k . n_p) (da / dA)   (reference area dA)
//! ```
//!
//! The same factor follows from paper eq. (3): a column of body k parallel to `n_p` below a surface
//! element `da` has cross-section `|n_k . n_p| da`, and `int B dr` along it is `T(r_near) - T(r_far)`:
//! the front face (`n_k . n_p < 0`) contributes `+T`, a back face `-T`, which is the signed
//! `theta_k`. For a **flat neighbour** `Phi_l` depends on the height only, the tangential remainder
//! `-T (n_k - (n_k . n_p) n_p)` integrates to zero and the projected form is exact for any body k;
//! for a curved neighbour of radius `R` it is accurate to `O(r / R)`. `da/dA` is the area stretch of
//! body k's surface (1 for a rigid or undeformed body). `theta_k` is negative on faces turned away
//! from the neighbour; over a closed surface they belong to the exact balance (they are usually
//! beyond the cutoff).
//!
//! Measured (`verification/tests/coarse_graining/curvature.rs`, D = r0, R = 10..1000 r0): the projected
//! form is exact (1e-13) for a sphere over a half-space; for a flat body or a sphere facing a sphere of
//! radius R it errs by about 1.0 D/R with the flat law and 2.0 D/R with f1, f2 (rate 1 in both):
//! the projection error is of the same order as the curvature correction, so f1, f2 pay off only with
//! the exact surface density `-T n_k`, which is exact with f1, f2 (1e-13).

use super::HamakerLaw;

/// `f2(r, R) = 8 R^3 / (2R + r)^3` [-]: curvature factor of the attractive `r^-3` term of paper eq. (4)
/// for a point at distance `r` \[m\] from a sphere of radius `R` \[m\].
pub fn attractive_curvature_factor(r: f64, radius: f64) -> f64 {
    let u = 2.0 + r / radius;
    8.0 / (u * u * u)
}

/// `df2/dr` [1/m] of [`attractive_curvature_factor`].
pub fn attractive_curvature_factor_derivative(r: f64, radius: f64) -> f64 {
    let u = 2.0 + r / radius;
    -24.0 / (radius * u.powi(4))
}

fn f1_polynomial(t: f64) -> (f64, f64) {
    // P(t) = 128 + 432 t + 648 t^2 + 552 t^3 + 288 t^4 + 90 t^5 + 15 t^6 and P'(t), by Horner.
    let p = 128.0 + t * (432.0 + t * (648.0 + t * (552.0 + t * (288.0 + t * (90.0 + t * 15.0)))));
    let dp = 432.0 + t * (1296.0 + t * (1656.0 + t * (1152.0 + t * (450.0 + t * 90.0))));
    (p, dp)
}

/// `f1(r, R) = 4 R^3 P / (2R + r)^9` [-]: curvature factor of the repulsive `r^-9` term of paper eq. (4)
/// for a point at distance `r` \[m\] from a sphere of radius `R` \[m\] (`P` in the module docs).
pub fn repulsive_curvature_factor(r: f64, radius: f64) -> f64 {
    let t = r / radius;
    let (p, _) = f1_polynomial(t);
    4.0 * p / (2.0 + t).powi(9)
}

/// `df1/dr` [1/m] of [`repulsive_curvature_factor`].
pub fn repulsive_curvature_factor_derivative(r: f64, radius: f64) -> f64 {
    let t = r / radius;
    let (p, dp) = f1_polynomial(t);
    let u = 2.0 + t;
    4.0 * (dp * u - 9.0 * p) / (radius * u.powi(10))
}

/// `int_ball d^-6 dV = 4 pi R^3 / (3 (s^2 - R^2)^3)` [m^-3]: the inverse sixth power integrated over a
/// ball of radius `R` \[m\] for a point at centre distance `s > R` \[m\] (unit density).
pub fn ball_integral_inverse_sixth(center_distance: f64, radius: f64) -> f64 {
    let (s, r) = (center_distance, radius);
    let q = (s - r) * (s + r);
    4.0 * std::f64::consts::PI * r.powi(3) / (3.0 * q.powi(3))
}

/// `int_ball d^-12 dV = 4 pi R^3 (5R^6 + 45R^4 s^2 + 63R^2 s^4 + 15 s^6) / (45 (s^2 - R^2)^9)` [m^-9]
/// for a point at centre distance `s > R` \[m\] from a ball of radius `R` \[m\] (unit density).
pub fn ball_integral_inverse_twelfth(center_distance: f64, radius: f64) -> f64 {
    let (s, r) = (center_distance, radius);
    let (s2, r2) = (s * s, r * r);
    let q = (s - r) * (s + r);
    let poly = 5.0 * r2 * r2 * r2 + 45.0 * r2 * r2 * s2 + 63.0 * r2 * s2 * s2 + 15.0 * s2 * s2 * s2;
    4.0 * std::f64::consts::PI * r.powi(3) * poly / (45.0 * q.powi(9))
}

/// The angle factor `theta_k = -(n_k . n_p) (da/dA)` [-] of paper eq. (7): `n_k` is the outward unit
/// normal of body k at the surface point, `n_p` the neighbour's outward unit normal at the closest
/// point, `area_stretch = da/dA` the current-to-reference area ratio of body k's surface element.
/// Positive on faces turned towards the neighbour. Derivation in the module docs.
pub fn angle_factor(normal_k: [f64; 3], normal_p: [f64; 3], area_stretch: f64) -> f64 {
    let dot = normal_k[0] * normal_p[0] + normal_k[1] * normal_p[1] + normal_k[2] * normal_p[2];
    -dot * area_stretch
}

impl HamakerLaw {
    /// Traction `T(r)` \[Pa\] of paper eq. (4) at distance `r` \[m\] from a spherical neighbour of radius
    /// `R` \[m\] (`J_l = 1`), with `f1(r, R)`, `f2(r, R)`; exact for a sphere, `-> T(r)` as `R -> inf`.
    pub fn traction_near_sphere(&self, r: f64, radius: f64) -> f64 {
        self.traction_with_factors(
            r,
            repulsive_curvature_factor(r, radius),
            attractive_curvature_factor(r, radius),
            1.0,
        )
    }

    /// `dT/dr` [Pa/m] of [`Self::traction_near_sphere`], including the `r`-dependence of `f1`, `f2`.
    pub fn traction_near_sphere_derivative(&self, r: f64, radius: f64) -> f64 {
        let c = self.traction_scale();
        let x = self.r0 / r;
        let x3 = x * x * x;
        let x9 = x3 * x3 * x3;
        let f1 = repulsive_curvature_factor(r, radius);
        let f2 = attractive_curvature_factor(r, radius);
        let df1 = repulsive_curvature_factor_derivative(r, radius);
        let df2 = attractive_curvature_factor_derivative(r, radius);
        // d/dr (r0/r)^n = -(n/r) (r0/r)^n
        c * (df1 * x9 / 45.0 - f1 * x9 / (5.0 * r) - df2 * x3 / 3.0 + f2 * x3 / r)
    }
}
