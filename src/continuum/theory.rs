//! Adhesive contact theories for a sphere (and a cylinder) on a flat: the references of the
//! continuum validation.
//!
//! Notation: radius `R`, work of adhesion `w = Delta gamma`, contact modulus
//! `E* = E / (1 - nu^2)` (rigid flat), `K = 4 E* / 3`, equilibrium separation `z0` (here the
//! zero-traction gap `g0` of the coarse-grained law, [`crate::potential::HamakerLaw::zero_traction_gap`]).
//!
//! - JKR (Johnson, Kendall, Roberts 1971, Proc. R. Soc. A 324:301): `P(a) = K a^3 / R -
//!   sqrt(6 pi w K a^3)`; pull-off under load control `1.5 pi w R`.
//! - DMT (Derjaguin, Muller, Toporov 1975, J. Colloid Interface Sci. 53:314): `P(a) = K a^3 / R -
//!   2 pi w R`; pull-off `2 pi w R`.
//! - Tabor (1977, J. Colloid Interface Sci. 58:2) parameter `mu_T = (R w^2 / (E*^2 z0^3))^(1/3)`.
//! - Maugis-Dugdale (Maugis 1992, J. Colloid Interface Sci. 150:243, eq. 6.17-6.18 in Maugis'
//!   *Contact, Adhesion and Rupture of Elastic Solids*, 2000): with `A = a / (pi w R^2 / K)^(1/3)`,
//!   `Pbar = P / (pi w R)`, `m = c / a` (c: edge of the Dugdale zone of stress `sigma0`) and
//!   `lambda = 2 sigma0 (R / (pi w K^2))^(1/3) = sigma0 (9 R / (2 pi w E*^2))^(1/3)`:
//!
//!   ```text
//!   lambda A^2 / 2 [sqrt(m^2-1) + (m^2-2) atan sqrt(m^2-1)]
//!     + 4 lambda^2 A / 3 [sqrt(m^2-1) atan sqrt(m^2-1) - m + 1] = 1
//!   Pbar = A^3 - lambda A^2 [sqrt(m^2-1) + m^2 atan sqrt(m^2-1)]
//!   ```
//!
//!   solved here numerically (bisection in m, golden-section minimum of `Pbar(A)` for the pull-off
//!   under load control). With `sigma0` the maximum adhesive traction of the LJ law and
//!   `h0 = w / sigma0`, `lambda = 1.157 mu_T` (Johnson and Greenwood 1997, J. Colloid Interface
//!   Sci. 192:326: lambda = 1.16 mu).
//! - Cylinder of radius R and length L in plane strain (Barquins 1988, J. Adhesion 26:1; Chaudhury
//!   et al. 1996, J. Appl. Phys. 80:30): `P(a) / L = pi E* a^2 / (4 R) - sqrt(2 pi E* w a)`, pull-off
//!   under load control `(3/4) (4 pi E* R w^2)^(1/3)` per length (at `a^3 = 2 R^2 w / (pi E*)`;
//!   zero-load half-width `a^3 = 32 R^2 w / (pi E*)`). Derivation: Hertz line contact
//!   `P_H = pi E* a^2 / (4 R)` plus a flat punch of half-width `a` whose edge singularity
//!   `K = P_1 / sqrt(pi a)` releases `G = K^2 / (2 E*)` (elastic on rigid); `G = w` gives
//!   `P_1 = sqrt(2 pi E* w a)`, and `dP/da = 0` the pull-off. It holds when the cohesive zone
//!   (`~ E* w / sigma0^2`) is small against `a`; the cohesive-zone (Maugis-Dugdale) analysis of the
//!   cylinder (Baney and Hui 1997, J. Adhesion Sci. Technol. 11:393) is not implemented here.

use std::f64::consts::PI;

/// Tabor parameter `mu_T = (R w^2 / (E*^2 z0^3))^(1/3)`.
pub fn tabor_parameter(radius: f64, work: f64, contact_modulus: f64, z0: f64) -> f64 {
    (radius * work * work / (contact_modulus * contact_modulus * z0.powi(3))).cbrt()
}

/// Maugis' `lambda = sigma0 (9 R / (2 pi w E*^2))^(1/3)`.
pub fn maugis_lambda(radius: f64, work: f64, contact_modulus: f64, sigma0: f64) -> f64 {
    sigma0 * (9.0 * radius / (2.0 * PI * work * contact_modulus * contact_modulus)).cbrt()
}

/// JKR pull-off force of a sphere, `1.5 pi w R` \[N\].
pub fn jkr_pulloff(radius: f64, work: f64) -> f64 {
    1.5 * PI * work * radius
}

/// DMT pull-off force of a sphere, `2 pi w R` \[N\].
pub fn dmt_pulloff(radius: f64, work: f64) -> f64 {
    2.0 * PI * work * radius
}

/// JKR load at contact radius `a` (positive compressive) \[N\].
pub fn jkr_load(a: f64, radius: f64, work: f64, contact_modulus: f64) -> f64 {
    let k = 4.0 * contact_modulus / 3.0;
    k * a.powi(3) / radius - (6.0 * PI * work * k * a.powi(3)).sqrt()
}

/// DMT load at contact radius `a` \[N\].
pub fn dmt_load(a: f64, radius: f64, work: f64, contact_modulus: f64) -> f64 {
    4.0 * contact_modulus / 3.0 * a.powi(3) / radius - 2.0 * PI * work * radius
}

fn md_m(lambda: f64, a: f64) -> f64 {
    let g = |m: f64| {
        let s = (m * m - 1.0).sqrt();
        let at = s.atan();
        lambda * a * a / 2.0 * (s + (m * m - 2.0) * at)
            + 4.0 * lambda * lambda * a / 3.0 * (s * at - m + 1.0)
            - 1.0
    };
    let (mut lo, mut hi) = (1.0, 2.0);
    while g(hi) < 0.0 {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Maugis-Dugdale load `Pbar = P / (pi w R)` at the nondimensional contact radius `A`.
pub fn maugis_load(lambda: f64, a: f64) -> f64 {
    let m = md_m(lambda, a);
    let s = (m * m - 1.0).sqrt();
    a.powi(3) - lambda * a * a * (s + m * m * s.atan())
}

/// Maugis-Dugdale pull-off under load control, `-min_A Pbar(A)` (magnitude, 1.5 for JKR, 2 for
/// DMT), by a logarithmic scan and golden-section refinement.
pub fn maugis_pulloff(lambda: f64) -> f64 {
    let f = |la: f64| maugis_load(lambda, la.exp());
    let (n, lo, hi) = (200, (1e-4f64).ln(), (10.0f64).ln());
    let mut best = (0, f64::INFINITY);
    for k in 0..=n {
        let x = lo + (hi - lo) * k as f64 / n as f64;
        let v = f(x);
        if v < best.1 {
            best = (k, v);
        }
    }
    let dx = (hi - lo) / n as f64;
    let (mut a, mut b) = (
        lo + dx * (best.0 as f64 - 1.0),
        lo + dx * (best.0 as f64 + 1.0),
    );
    let gr = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..100 {
        let c = b - gr * (b - a);
        let d = a + gr * (b - a);
        if f(c) < f(d) {
            b = d;
        } else {
            a = c;
        }
    }
    -f(0.5 * (a + b))
}

/// JKR pull-off force per length of a cylinder in plane strain (load control) [N/m].
pub fn cylinder_jkr_pulloff(radius: f64, work: f64, contact_modulus: f64) -> f64 {
    0.75 * (4.0 * PI * contact_modulus * radius * work * work).cbrt()
}

/// JKR load per length of a cylinder at half-width `a` [N/m].
pub fn cylinder_jkr_load(a: f64, radius: f64, work: f64, contact_modulus: f64) -> f64 {
    PI * contact_modulus * a * a / (4.0 * radius) - (2.0 * PI * contact_modulus * work * a).sqrt()
}
