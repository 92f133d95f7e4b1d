//! The through-thickness integral (paper eq. 10-13): the closed forms of
//! `cgcm::adhesion::section_integrals` against direct numerical integration through the thickness.
//!
//! Setup: one cross-section of thickness h at centre height r_M and director angle theta above the
//! flat substrate; heights r(eta) = r_M + eta cos theta, eta in [-h/2, h/2].
//! Reference: double-exponential quadrature (`quadrature` 0.1.2) of
//! G_W = int T, G_T = int B, G_B = -int B', H_W = -int eta B, H_T = int eta B', K_W = -int eta^2 B'
//! (d eta), on sub-intervals where the height doubles (the integrands peak at the lower face).
//! Parameters: h = 0.5, 2, 10, 100 nm; theta = 0 ... 90 deg including the 0/0 limit; lowest gap
//! 0.22, 0.4, 1, 3 nm.
//! Tolerance: 5e-10 relative to int |integrand|: DE reaches ~1e-14, and the closed forms of the
//! c-derivatives H, K lose ~0.5 eps / rho^3 by cancellation, rho = |h c| / r_M, which is 1.1e-10 at
//! the series threshold rho = 1e-2 (worst measured 1.2e-10; the margin covers rounding that differs
//! between platforms).

use super::common::*;
use cgcm::adhesion::section::lowest_height;
use cgcm::adhesion::{section_integrals, SectionIntegrals, SERIES_THRESHOLD};

/// Reference values and the scales int |integrand| for the six integrals.
fn reference(r_m: f64, c: f64, h: f64) -> ([f64; 6], [f64; 6]) {
    let lowest = lowest_height(r_m, c, h);
    // eta of the lower face and the direction towards the upper face
    let (eta0, dir) = if c >= 0.0 {
        (-0.5 * h, 1.0)
    } else {
        (0.5 * h, -1.0)
    };
    // break points: heights lowest * 2^k (only if c != 0), then the far face
    let mut breaks = vec![0.0];
    if c.abs() * h > 0.0 {
        let mut d = lowest;
        while d < h * c.abs() {
            breaks.push(d / c.abs());
            d *= 2.0;
        }
    }
    breaks.push(h);
    let bf0 = LAW.body_force_scale();
    let db0 = bf0 / LAW.r0;
    // integrands in units of the law's scales, with eta measured in units of h
    let fns: [&dyn Fn(f64, f64) -> f64; 6] = [
        &|_e, r| LAW.traction(r) / LAW.traction_scale(),
        &|_e, r| LAW.body_force(r) / bf0,
        &|_e, r| -LAW.body_force_derivative(r) / db0,
        &|e, r| -e * LAW.body_force(r) / bf0,
        &|e, r| e * LAW.body_force_derivative(r) / db0,
        &|e, r| -e * e * LAW.body_force_derivative(r) / db0,
    ];
    // back to physical units: scale * (h for d eta) * (h^k for the eta^k weight)
    let units = [
        LAW.traction_scale() * h,
        bf0 * h,
        db0 * h,
        bf0 * h * h,
        db0 * h * h,
        db0 * h * h * h,
    ];
    let (mut val, mut scale) = ([0.0; 6], [0.0; 6]);
    for q in 0..6 {
        for w in breaks.windows(2) {
            // t in [w0/h, w1/h]: distance from the lower face along the section, in units of h
            let f = |t: f64| {
                let eta = eta0 + dir * t * h;
                fns[q](eta / h, r_m + eta * c)
            };
            let (a, b) = (w[0] / h, w[1] / h);
            val[q] += quadrature::double_exponential::integrate(f, a, b, 1e-15).integral;
            scale[q] +=
                quadrature::double_exponential::integrate(|t| f(t).abs(), a, b, 1e-15).integral;
        }
        val[q] *= units[q];
        scale[q] *= units[q];
    }
    (val, scale)
}

fn as_array(s: &SectionIntegrals) -> [f64; 6] {
    [s.g_w, s.g_t, s.g_b, s.h_w, s.h_t, s.k_w]
}

const NAMES: [&str; 6] = ["G_W", "G_T", "G_B", "H_W", "H_T", "K_W"];

#[test]
fn closed_forms_match_numerical_integration_through_the_thickness() {
    let mut worst = 0.0f64;
    for &h in &[0.5, 2.0, 10.0, 100.0] {
        for &deg in &[0.0, 30.0, 60.0, 85.0, 89.9, 90.0, 120.0] {
            for &gap in &[0.22, 0.4, 1.0, 3.0] {
                let (h, gap) = (h * NM, gap * NM);
                let c = f64::to_radians(deg).cos();
                let r_m = gap + 0.5 * h * c.abs();
                let got = as_array(&section_integrals(&LAW, r_m, c, h).unwrap());
                let (want, scale) = reference(r_m, c, h);
                for q in 0..6 {
                    let e = (got[q] - want[q]).abs() / scale[q];
                    worst = worst.max(e);
                    assert!(
                        e < 5e-10,
                        "{} h={h:e} theta={deg} gap={gap:e}: {:e} vs {:e} (rel {e:.2e})",
                        NAMES[q],
                        got[q],
                        want[q]
                    );
                }
            }
        }
    }
    eprintln!("through-thickness closed forms: worst rel error {worst:.2e}");
}

/// Goal: the Taylor branch (|h c| < SERIES_THRESHOLD r_M) and the closed forms join continuously.
/// Setup: evaluate just below and just above the threshold (factor 1 -+ 1e-9) at several heights.
/// Reference: the other branch, and the DE integral. Tolerance 2e-9 relative to int |integrand|:
/// the predicted branch errors at the threshold are ~1e-10 (module docs of `adhesion::section`).
#[test]
fn series_and_closed_form_join_continuously_at_the_threshold() {
    let mut worst = 0.0f64;
    for &h in &[0.5, 10.0, 100.0] {
        for &gap in &[0.22, 0.4, 3.0, 15.0] {
            let (h, gap) = (h * NM, gap * NM);
            // solve |h c| = T r_M with r_M = gap + h |c| / 2  =>  |c| = T gap / (h (1 - T/2))
            let c_star = SERIES_THRESHOLD * gap / (h * (1.0 - 0.5 * SERIES_THRESHOLD));
            let r_m = gap + 0.5 * h * c_star;
            let below = as_array(&section_integrals(&LAW, r_m, c_star * (1.0 - 1e-9), h).unwrap());
            let above = as_array(&section_integrals(&LAW, r_m, c_star * (1.0 + 1e-9), h).unwrap());
            let (want, scale) = reference(r_m, c_star, h);
            for q in 0..6 {
                let jump = (below[q] - above[q]).abs() / scale[q];
                let e_b = (below[q] - want[q]).abs() / scale[q];
                let e_a = (above[q] - want[q]).abs() / scale[q];
                worst = worst.max(jump).max(e_a).max(e_b);
                assert!(
                    jump < 2e-9 && e_a < 2e-9 && e_b < 2e-9,
                    "{} h={h:e} gap={gap:e}: jump {jump:.2e}, series err {e_b:.2e}, closed err {e_a:.2e}",
                    NAMES[q]
                );
            }
            // the limit cos theta = 0: force h B(r_M) w, energy h T(r_M) w (paper eq. 10-13, 0/0)
            let lim = section_integrals(&LAW, gap, 0.0, h).unwrap();
            let b = LAW.body_force(gap) * h;
            assert!((lim.g_t - b).abs() <= 1e-14 * b.abs());
            let t = LAW.traction(gap) * h;
            assert!((lim.g_w - t).abs() <= 1e-14 * t.abs());
        }
    }
    eprintln!("series/closed-form threshold: worst jump or error {worst:.2e}");
}

/// Goal: a section touching or crossing the substrate plane gives no value (the effect turns it into
/// an error), never NaN.
#[test]
fn penetrating_section_is_refused() {
    let h = 2.0 * NM;
    assert!(section_integrals(&LAW, 0.5 * h, 1.0, h).is_none());
    assert!(section_integrals(&LAW, 0.4 * h, -1.0, h).is_none());
    assert!(section_integrals(&LAW, -NM, 0.0, h).is_none());
    let s = section_integrals(&LAW, 0.5 * h + 1e-3 * LAW.r0, 1.0, h).unwrap();
    assert!(as_array(&s).iter().all(|v| v.is_finite()));
}
