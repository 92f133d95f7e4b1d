//! Closed-form interactions of whole rigid bodies: the references for the surface formulation.
//!
//! All functions take the half-space law (`A_H`, `r0`) of [`HamakerLaw`], radii `R` \[m\] and the
//! surface-to-surface gap `D` \[m\]; energies `U` are in J, forces `F = -dU/dD` in N, positive =
//! repulsive. The pair potential is paper eq. (2), `eps (r0/r)^12 - 2 eps (r0/r)^6`, so the attractive
//! coefficient is `C6 = 2 eps r0^6` (`A_H = pi^2 beta1 beta2 C6`) and the repulsive one
//! `C12 = eps r0^12` (`pi^2 beta1 beta2 C12 = A_H r0^6 / 2`).
//!
//! **Sphere - half-space** (Hamaker 1937 for the attraction; repulsion by the same volume integral of
//! the `r^-12` term, as in LAMMPS `fix wall/colloid`):
//!
//! ```text
//! U_A = -(A_H/6) [ R/D + R/(D + 2R) + ln(D / (D + 2R)) ],   F_A = -(2/3) A_H R^3 / (D^2 (D + 2R)^2)
//! U_R = (A_H r0^6 / 15120) [ (6R - D)/D^7 + (D + 8R)/(D + 2R)^7 ]
//! ```
//!
//! **Sphere - sphere** (radii `R1`, `R2`, `S = R1 + R2`, centre distance `d = S + D`). Attraction:
//! Hamaker (1937), Physica 4, 1058:
//!
//! ```text
//! U_A = -(A_H/6) [ 2R1R2/(d^2 - S^2) + 2R1R2/(d^2 - (R1-R2)^2) + ln((d^2 - S^2)/(d^2 - (R1-R2)^2)) ]
//! ```
//!
//! Repulsion: the exact `r^-12` volume integral of Everaers and Ejtehadi (2003), Phys. Rev. E 67,
//! 041710, eq. (6), as used by LAMMPS `pair_style colloid`, rescaled from its `A sigma^6 = pi^2 beta^2
//! 4 eps sigma^12` to our `pi^2 beta1 beta2 C12 = A_H r0^6 / 2`:
//!
//! ```text
//! U_R = (A_H r0^6 / 75600) (1/d) [ N1/D^7 + N2/(2S + D)^7 - N3/(2R1 + D)^7 - N4/(2R2 + D)^7 ]
//! N1 = D^2 - 5 S D + 30 R1 R2,          N2 = D^2 + 9 S D + 14 S^2 + 30 R1 R2,
//! N3 = D^2 + (9R1 - 5R2) D + 14 R1^2 - 40 R1 R2,   N4 = the same with R1 <-> R2.
//! ```
//!
//! (the numerators are the published `r^2 -+ 7 r (a1 +- a2) + 6 (a1^2 +- 7 a1 a2 + a2^2)` rewritten in
//! the gap `D`, which avoids cancellation for `D << R`; for `R2 -> inf` they reduce to the
//! sphere - half-space law). Both closed forms are checked against direct quadrature in
//! `verification/tests/coarse_graining`.
//!
//! **Derjaguin approximation** (`D << R`): `F(D) = 2 pi R_eff W(D)` and
//! `U(D) = 2 pi R_eff int_D^inf W = 2 pi R_eff c r0^2 [ (r0/D)^7 / 2520 - (r0/D) / 6 ]`, with
//! `R_eff = R1 R2 / (R1 + R2)` (`R_eff = R` against a half-space) and `W` of [`HamakerLaw`].

use super::HamakerLaw;

/// Effective radius `R_eff = R1 R2 / (R1 + R2)` \[m\] of two spheres (use `R` for a sphere against a
/// half-space).
pub fn effective_radius(radius1: f64, radius2: f64) -> f64 {
    radius1 * radius2 / (radius1 + radius2)
}

/// Attractive sphere - half-space energy `U_A` \[J\] (Hamaker 1937) at gap `D` \[m\], radius `R` \[m\].
pub fn sphere_halfspace_attraction_energy(law: &HamakerLaw, radius: f64, gap: f64) -> f64 {
    let (r, d) = (radius, gap);
    -law.hamaker / 6.0 * (r / d + r / (d + 2.0 * r) + (d / (d + 2.0 * r)).ln())
}

/// Repulsive sphere - half-space energy `U_R` \[J\] from the `r^-12` term, at gap `D` \[m\], radius `R` \[m\].
pub fn sphere_halfspace_repulsion_energy(law: &HamakerLaw, radius: f64, gap: f64) -> f64 {
    let (r, d) = (radius, gap);
    law.hamaker * law.r0.powi(6) / 15120.0
        * ((6.0 * r - d) / d.powi(7) + (d + 8.0 * r) / (d + 2.0 * r).powi(7))
}

/// Sphere - half-space LJ energy `U = U_A + U_R` \[J\] at gap `D` \[m\] for radius `R` \[m\].
pub fn sphere_halfspace_energy(law: &HamakerLaw, radius: f64, gap: f64) -> f64 {
    sphere_halfspace_attraction_energy(law, radius, gap)
        + sphere_halfspace_repulsion_energy(law, radius, gap)
}

/// Attractive sphere - half-space force `F_A = -dU_A/dD = -(2/3) A_H R^3 / (D^2 (D+2R)^2)` \[N\].
pub fn sphere_halfspace_attraction_force(law: &HamakerLaw, radius: f64, gap: f64) -> f64 {
    let (r, d) = (radius, gap);
    let q = d * (d + 2.0 * r);
    -2.0 / 3.0 * law.hamaker * r.powi(3) / (q * q)
}

/// Repulsive sphere - half-space force `F_R = -dU_R/dD` \[N\].
pub fn sphere_halfspace_repulsion_force(law: &HamakerLaw, radius: f64, gap: f64) -> f64 {
    let (r, d) = (radius, gap);
    let e = d + 2.0 * r;
    let du = -1.0 / d.powi(7) - 7.0 * (6.0 * r - d) / d.powi(8) + 1.0 / e.powi(7)
        - 7.0 * (d + 8.0 * r) / e.powi(8);
    -law.hamaker * law.r0.powi(6) / 15120.0 * du
}

/// Sphere - half-space LJ force `F = -dU/dD` \[N\] (positive = repulsive) at gap `D` \[m\], radius `R` \[m\].
pub fn sphere_halfspace_force(law: &HamakerLaw, radius: f64, gap: f64) -> f64 {
    sphere_halfspace_attraction_force(law, radius, gap)
        + sphere_halfspace_repulsion_force(law, radius, gap)
}

/// Attractive sphere - sphere energy `U_A` \[J\] (Hamaker 1937) at surface gap `D` \[m\].
pub fn sphere_sphere_attraction_energy(
    law: &HamakerLaw,
    radius1: f64,
    radius2: f64,
    gap: f64,
) -> f64 {
    let (r1, r2, d) = (radius1, radius2, gap);
    let s = r1 + r2;
    let q1 = d * (2.0 * s + d); // d_c^2 - S^2
    let q2 = (2.0 * r1 + d) * (2.0 * r2 + d); // d_c^2 - (R1 - R2)^2
    -law.hamaker / 6.0 * (2.0 * r1 * r2 / q1 + 2.0 * r1 * r2 / q2 + (q1 / q2).ln())
}

/// Attractive sphere - sphere force `F_A = -dU_A/dD` \[N\].
pub fn sphere_sphere_attraction_force(
    law: &HamakerLaw,
    radius1: f64,
    radius2: f64,
    gap: f64,
) -> f64 {
    let (r1, r2, d) = (radius1, radius2, gap);
    let s = r1 + r2;
    let q1 = d * (2.0 * s + d);
    let q2 = (2.0 * r1 + d) * (2.0 * r2 + d);
    let dq = 2.0 * s + 2.0 * d; // dq1/dD = dq2/dD
    let du = -2.0 * r1 * r2 * dq / (q1 * q1) - 2.0 * r1 * r2 * dq / (q2 * q2)
        + 1.0 / d
        + 1.0 / (2.0 * s + d)
        - 1.0 / (2.0 * r1 + d)
        - 1.0 / (2.0 * r2 + d);
    law.hamaker / 6.0 * du
}

/// The four `(sign, numerator, dnumerator/dD, base)` terms of the Everaers-Ejtehadi repulsion.
fn repulsion_terms(r1: f64, r2: f64, d: f64) -> [(f64, f64, f64, f64); 4] {
    let s = r1 + r2;
    [
        (
            1.0,
            d * d - 5.0 * s * d + 30.0 * r1 * r2,
            2.0 * d - 5.0 * s,
            d,
        ),
        (
            1.0,
            d * d + 9.0 * s * d + 14.0 * s * s + 30.0 * r1 * r2,
            2.0 * d + 9.0 * s,
            2.0 * s + d,
        ),
        (
            -1.0,
            d * d + (9.0 * r1 - 5.0 * r2) * d + 14.0 * r1 * r1 - 40.0 * r1 * r2,
            2.0 * d + 9.0 * r1 - 5.0 * r2,
            2.0 * r1 + d,
        ),
        (
            -1.0,
            d * d + (9.0 * r2 - 5.0 * r1) * d + 14.0 * r2 * r2 - 40.0 * r1 * r2,
            2.0 * d + 9.0 * r2 - 5.0 * r1,
            2.0 * r2 + d,
        ),
    ]
}

/// Repulsive sphere - sphere energy `U_R` \[J\] (Everaers and Ejtehadi 2003) at surface gap `D` \[m\].
pub fn sphere_sphere_repulsion_energy(
    law: &HamakerLaw,
    radius1: f64,
    radius2: f64,
    gap: f64,
) -> f64 {
    let k = law.hamaker * law.r0.powi(6) / 75600.0;
    let dc = radius1 + radius2 + gap;
    let sum: f64 = repulsion_terms(radius1, radius2, gap)
        .iter()
        .map(|&(sign, n, _, q)| sign * n / q.powi(7))
        .sum();
    k * sum / dc
}

/// Repulsive sphere - sphere force `F_R = -dU_R/dD` \[N\].
pub fn sphere_sphere_repulsion_force(
    law: &HamakerLaw,
    radius1: f64,
    radius2: f64,
    gap: f64,
) -> f64 {
    let k = law.hamaker * law.r0.powi(6) / 75600.0;
    let dc = radius1 + radius2 + gap;
    let terms = repulsion_terms(radius1, radius2, gap);
    let sum: f64 = terms.iter().map(|&(sg, n, _, q)| sg * n / q.powi(7)).sum();
    let dsum: f64 = terms
        .iter()
        .map(|&(sg, n, dn, q)| sg * (dn / q.powi(7) - 7.0 * n / q.powi(8)))
        .sum();
    -k * (dsum / dc - sum / (dc * dc))
}

/// Sphere - sphere LJ energy `U = U_A + U_R` \[J\] at surface gap `D` \[m\].
pub fn sphere_sphere_energy(law: &HamakerLaw, radius1: f64, radius2: f64, gap: f64) -> f64 {
    sphere_sphere_attraction_energy(law, radius1, radius2, gap)
        + sphere_sphere_repulsion_energy(law, radius1, radius2, gap)
}

/// Sphere - sphere LJ force `F = -dU/dD` \[N\] (positive = repulsive) at surface gap `D` \[m\].
pub fn sphere_sphere_force(law: &HamakerLaw, radius1: f64, radius2: f64, gap: f64) -> f64 {
    sphere_sphere_attraction_force(law, radius1, radius2, gap)
        + sphere_sphere_repulsion_force(law, radius1, radius2, gap)
}

/// Derjaguin force `F = 2 pi R_eff W(D)` \[N\] for effective radius `R_eff` \[m\] at gap `D` \[m\].
pub fn derjaguin_force(law: &HamakerLaw, effective_radius: f64, gap: f64) -> f64 {
    2.0 * std::f64::consts::PI * effective_radius * law.energy_per_area(gap)
}

/// Derjaguin energy `U = 2 pi R_eff int_D^inf W(D') dD'` \[J\]; `F = -dU/dD` is [`derjaguin_force`].
pub fn derjaguin_energy(law: &HamakerLaw, effective_radius: f64, gap: f64) -> f64 {
    let x = law.r0 / gap;
    2.0 * std::f64::consts::PI
        * effective_radius
        * law.traction_scale()
        * law.r0
        * law.r0
        * (x.powi(7) / 2520.0 - x / 6.0)
}
