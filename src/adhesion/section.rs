//! Exact through-thickness integrals of the half-space law over one rod cross-section.
//!
//! For a cross-section of thickness `h` whose centre is at height `r` above the substrate and whose
//! direction makes `a2 . n_s = c` (`c = cos theta`), the material points are at heights
//! `r + eta c`, `eta in [-h/2, h/2]`, i.e. between `r1 = r - h c / 2` and `r2 = r + h c / 2`. For a
//! function `F` of the height define the divided difference
//!
//! ```text
//! G_F(r, c) = [F(r1) - F(r2)] / c = -int_{-h/2}^{h/2} F'(r + eta c) d eta
//! ```
//!
//! (so `G_F` is even in `c` and smooth at `c = 0`, where `G_F = -h F'(r)`), and its `c`-derivatives
//! `H_F = dG_F/dc`, `K_F = d^2 G_F / dc^2`. Closed forms, with `dr1/dc = -h/2`, `dr2/dc = h/2`:
//!
//! ```text
//! H_F = -(h/2) [F'(r1) + F'(r2)] / c - G_F / c
//! K_F = (h^2/4) G_{F''} - 2 H_F / c
//! ```
//!
//! The half-space law supplies `F = W` (energy per area), `W' = -T`, `W'' = B` (`dT/dr = -B`), so the
//! line-load quantities are [`SectionIntegrals`]: `G_W`, `G_T`, `G_B`, `H_W`, `H_T`, `K_W`; note
//! `dG_F/dr = G_{F'}`, hence `dG_W/dr = -G_T`, `dG_T/dr = -G_B`, `dH_W/dr = -H_T`.
//!
//! **Small `|h c|`.** The closed forms are `0/0` at `c = 0` and lose digits by cancellation when
//! `rho = |h c| / r` is small: `G` loses about `eps / rho`, `H` and `K` about `eps / rho^3` (relative).
//! Below [`SERIES_THRESHOLD`] in `rho` the Taylor series in `d = h c / 2` is used instead,
//!
//! ```text
//! G_F = -h [F' + d^2 F'''/3! + d^4 F^(5)/5! + d^6 F^(7)/7!]
//! H_F = -h [h^2 c/12 F''' + h^4 c^3/480 F^(5) + h^6 c^5/53760 F^(7)]
//! K_F = -h [h^2/12 F''' + h^4 c^2/160 F^(5) + h^6 c^4/10752 F^(7)]
//! ```
//!
//! whose truncation error is of order `rho^8` (`G`) and `rho^6` (`H`, `K`) times factorial-growth
//! constants of the power laws. The threshold is relative to the local height `r`, not to `r0`,
//! because both error terms depend on `h c / r` only: `rho = 1e-2` balances them at about `1e-10`
//! relative (measured by the continuity test in `tests/adhesion.rs`). The high derivatives
//! `W^(k)`, `k <= 9`, come from writing `W = a8 r^-8 + a2 r^-2` (half-space law, see
//! [`crate::potential`]); a unit test checks them against [`HamakerLaw`]'s own `W, T, B, dB/dr`.

use crate::potential::HamakerLaw;

/// Below this value of `|h cos theta| / r_M` the Taylor series replaces the closed forms.
pub const SERIES_THRESHOLD: f64 = 1e-2;

/// Through-thickness integrals of one cross-section (see the module docs). Multiply by the width
/// `w` to get per-reference-length quantities.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SectionIntegrals {
    /// `G_W = [W(r1) - W(r2)] / c` [J/m^2 * m / 1 = J/m]: energy per length per width.
    pub g_w: f64,
    /// `G_T = [T(r1) - T(r2)] / c` [N/m^2 * m]: force per length per width, along `+n_s` (repulsive
    /// positive).
    pub g_t: f64,
    /// `G_B = [B(r1) - B(r2)] / c` `= -dG_T/dr`.
    pub g_b: f64,
    /// `H_W = dG_W/dc`.
    pub h_w: f64,
    /// `H_T = dG_T/dc`.
    pub h_t: f64,
    /// `K_W = d^2 G_W/dc^2`.
    pub k_w: f64,
}

impl SectionIntegrals {
    /// Energy per reference length `w [W(r1) - W(r2)] / cos theta` [J/m].
    pub fn energy_per_length(&self, width: f64) -> f64 {
        width * self.g_w
    }

    /// Force per reference length on the rod along `+n_s`, `w [T(r1) - T(r2)] / cos theta` [N/m]
    /// (paper eq. 10-11; negative = attractive).
    pub fn force_per_length(&self, width: f64) -> f64 {
        width * self.g_t
    }
}

/// Lowest height of the cross-section above the substrate, `r_M - (h/2) |cos theta|` \[m\].
#[inline]
pub fn lowest_height(r_m: f64, cos_theta: f64, thickness: f64) -> f64 {
    r_m - 0.5 * thickness * cos_theta.abs()
}

/// `W^(k)(r)`, `k = 0..=9`, of the half-space energy per area `W = a8 r^-8 + a2 r^-2`.
pub(crate) fn energy_derivatives(law: &HamakerLaw, r: f64) -> [f64; 10] {
    let c = law.traction_scale();
    let r0 = law.r0;
    let terms = [(c * r0.powi(9) / 360.0, 8.0), (-c * r0.powi(3) / 6.0, 2.0)];
    let mut d = [0.0; 10];
    for (a, m) in terms {
        let mut val = a * r.powf(-m);
        d[0] += val;
        for (k, dk) in d.iter_mut().enumerate().skip(1) {
            val *= -(m + k as f64 - 1.0) / r;
            *dk += val;
        }
    }
    d
}

/// The section integrals at centre height `r_m` \[m\], `cos_theta` [-] and thickness `h` \[m\]; `None`
/// if the cross-section touches or crosses the substrate plane (lowest height <= 0), where the law is
/// singular.
pub fn section_integrals(
    law: &HamakerLaw,
    r_m: f64,
    cos_theta: f64,
    h: f64,
) -> Option<SectionIntegrals> {
    let c = cos_theta;
    let lowest = lowest_height(r_m, c, h);
    if lowest.is_nan() || lowest <= 0.0 {
        return None;
    }
    if (h * c).abs() < SERIES_THRESHOLD * r_m {
        let d = energy_derivatives(law, r_m);
        let d2 = 0.25 * h * h * c * c;
        let (h2, h4, h6) = (h * h, h.powi(4), h.powi(6));
        let (c2, c3, c4, c5) = (c * c, c * c * c, c.powi(4), c.powi(5));
        // F = W: F^(k) = W^(k); F = T = -W': F^(k) = -W^(k+1); F = B = W'': F^(k) = W^(k+2).
        let g = |f1: f64, f3: f64, f5: f64, f7: f64| {
            -h * (f1 + d2 * f3 / 6.0 + d2 * d2 * f5 / 120.0 + d2 * d2 * d2 * f7 / 5040.0)
        };
        let hh = |f3: f64, f5: f64, f7: f64| {
            -h * (h2 * c / 12.0 * f3 + h4 * c3 / 480.0 * f5 + h6 * c5 / 53760.0 * f7)
        };
        let kk = |f3: f64, f5: f64, f7: f64| {
            -h * (h2 / 12.0 * f3 + h4 * c2 / 160.0 * f5 + h6 * c4 / 10752.0 * f7)
        };
        Some(SectionIntegrals {
            g_w: g(d[1], d[3], d[5], d[7]),
            g_t: g(-d[2], -d[4], -d[6], -d[8]),
            g_b: g(d[3], d[5], d[7], d[9]),
            h_w: hh(d[3], d[5], d[7]),
            h_t: hh(-d[4], -d[6], -d[8]),
            k_w: kk(d[3], d[5], d[7]),
        })
    } else {
        let r1 = r_m - 0.5 * h * c;
        let r2 = r_m + 0.5 * h * c;
        let (w1, t1, b1) = law.energy_traction_body_force(r1);
        let (w2, t2, b2) = law.energy_traction_body_force(r2);
        let g_w = (w1 - w2) / c;
        let g_t = (t1 - t2) / c;
        let g_b = (b1 - b2) / c;
        // F = W: F' = -T; F = T: F' = -B.
        let h_w = 0.5 * h * (t1 + t2) / c - g_w / c;
        let h_t = 0.5 * h * (b1 + b2) / c - g_t / c;
        let k_w = 0.25 * h * h * g_b - 2.0 * h_w / c;
        Some(SectionIntegrals {
            g_w,
            g_t,
            g_b,
            h_w,
            h_t,
            k_w,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The power-law derivatives used by the series agree with the law's own W, T, B and dB/dr.
    /// Tolerance 1e-13 relative: the same sums in a different order.
    #[test]
    fn energy_derivatives_match_the_law() {
        let law = HamakerLaw::PAPER;
        for &r in &[0.2e-9, 0.27e-9, 0.4e-9, 1.3e-9, 16e-9] {
            let d = energy_derivatives(&law, r);
            let want = [
                law.energy_per_area(r),
                -law.traction(r),
                law.body_force(r),
                law.body_force_derivative(r),
            ];
            for k in 0..4 {
                let scale = want[k].abs().max(1e-300);
                assert!(
                    (d[k] - want[k]).abs() < 1e-13 * scale,
                    "r={r} k={k}: {} vs {}",
                    d[k],
                    want[k]
                );
            }
        }
    }
}
