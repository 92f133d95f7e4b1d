//! Quadrature convergence of the element force for pad elements near contact, to justify the
//! default quadrature.
//!
//! Setup: one quadratic pad element, length 2, 5, 10 nm, inclined 2-60 deg (director along the
//! element), lowest face at gap 0.3 nm at its left end, thickness 5 nm, width 200 nm; Consistent.
//! Reference: the adaptive composite rule made very fine (24 points per sub-interval, gap ratio
//! 0.05, up to 2000 sub-intervals), itself checked against a second fine rule (20 points, 0.03) to
//! 1e-13 relative.
//! Checks: (a) the adaptive default (8 points, gap ratio 1) is within 1e-8 relative everywhere
//! (measured worst 2.1e-9); (b) its error falls exponentially with the points per sub-interval at
//! the rate 2 ln(3 + sqrt 8) = 3.53 per point predicted by the Bernstein ellipse of a pole one
//! sub-interval away (fitted on n = 4..10; accepted above 0.75 of it); (c) plain Gauss converges too
//! (fitted semi-log rate > 0) but needs far more points on inclined elements: with 12 points its
//! error exceeds 1e-3 on the 10 nm / 30 deg element (measured 8.4e-3) while being below 1e-13 on
//! the 2 nm / 2 deg one, which is why it is not the default.

use super::common::*;
use cgcm::adhesion::{
    AdhesionLineLoad, FlatSubstrate, LineLoadElement, LineLoadQuadrature, MomentTreatment,
};
use nalgebra::Vector2;

/// One quadratic pad element of length `le`, inclined by `beta`, lowest face at gap `g` at its
/// left end, thickness 5 nm, width 200 nm, director along the element.
fn pad(le: f64, beta: f64, g: f64) -> (Vec<LineLoadElement>, Vec<f64>) {
    let h = 5.0 * NM;
    let (s, c) = beta.sin_cos();
    let y0 = g + 0.5 * h * c;
    let x = |t: f64| Vector2::new(t * le * c, y0 + t * le * s);
    let el = LineLoadElement::new(
        vec![0, 1, 2],
        vec![x(0.0), x(1.0), x(0.5)],
        vec![beta; 3],
        [200.0 * NM; 2],
        [h; 2],
    )
    .unwrap();
    (vec![el], vec![0.0; 9])
}

fn force(els: &[LineLoadElement], u: &[f64], q: LineLoadQuadrature) -> f64 {
    AdhesionLineLoad::new(
        els.to_vec(),
        LAW,
        FlatSubstrate { height: 0.0 },
        MomentTreatment::Consistent,
    )
    .unwrap()
    .with_quadrature(q)
    .unwrap()
    .total_normal_force(u)
    .unwrap()
}

fn reference(els: &[LineLoadElement], u: &[f64]) -> f64 {
    let fine = |points, gap_ratio| {
        force(
            els,
            u,
            LineLoadQuadrature::Adaptive {
                points,
                gap_ratio,
                max_subintervals: 2000,
            },
        )
    };
    let (a, b) = (fine(24, 0.05), fine(20, 0.03));
    assert!((a - b).abs() < 1e-13 * a.abs(), "reference not converged");
    a
}

/// Least-squares slope of ln(err) against n (errors floored at 1e-15, the rounding level).
fn semilog_rate(ns: &[usize], errs: &[f64]) -> f64 {
    let xs: Vec<f64> = ns.iter().map(|&n| n as f64).collect();
    let ys: Vec<f64> = errs.iter().map(|e| e.max(1e-15).ln()).collect();
    let (mx, my) = (
        xs.iter().sum::<f64>() / xs.len() as f64,
        ys.iter().sum::<f64>() / ys.len() as f64,
    );
    let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx) * (x - mx)).sum();
    -sxy / sxx
}

#[test]
fn adaptive_default_is_accurate_and_converges_at_the_predicted_rate() {
    let predicted = 2.0 * (3.0 + 8f64.sqrt()).ln();
    let mut worst_default = 0.0f64;
    for &le in &[2.0, 5.0, 10.0] {
        for &deg in &[2.0f64, 10.0, 30.0, 60.0] {
            let (els, u) = pad(le * NM, deg.to_radians(), 0.3 * NM);
            let want = reference(&els, &u);
            let rel = |q| (force(&els, &u, q) - want).abs() / want.abs();
            let e_default = rel(LineLoadQuadrature::default());
            worst_default = worst_default.max(e_default);
            assert!(
                e_default < 1e-8,
                "le={le} deg={deg}: default error {e_default:.2e}"
            );
            let ns = [4, 6, 8, 10];
            let errs: Vec<f64> = ns
                .iter()
                .map(|&points| {
                    rel(LineLoadQuadrature::Adaptive {
                        points,
                        gap_ratio: 1.0,
                        max_subintervals: 64,
                    })
                })
                .collect();
            // cases that reach rounding already at n = 6 have no measurable rate
            if errs[1] > 1e-12 {
                let rate = semilog_rate(&ns, &errs);
                eprintln!("le={le} deg={deg}: adaptive errors {errs:?}, rate {rate:.2}");
                assert!(
                    rate > 0.75 * predicted,
                    "le={le} deg={deg}: rate {rate:.2} vs predicted {predicted:.2}"
                );
            }
        }
    }
    eprintln!("adaptive default: worst relative element-force error {worst_default:.2e}");
}

#[test]
fn plain_gauss_converges_but_needs_many_points_on_inclined_elements() {
    let gauss = |points| LineLoadQuadrature::Gauss { points };
    // a steep 10 nm element: slow
    let (els, u) = pad(10.0 * NM, 30f64.to_radians(), 0.3 * NM);
    let want = reference(&els, &u);
    let ns = [8, 12, 16, 20, 24];
    let errs: Vec<f64> = ns
        .iter()
        .map(|&n| (force(&els, &u, gauss(n)) - want).abs() / want.abs())
        .collect();
    let rate = semilog_rate(&ns, &errs);
    eprintln!("Gauss on 10 nm / 30 deg: errors {errs:?}, rate {rate:.2} per point");
    assert!(rate > 0.2, "Gauss rate {rate}");
    assert!(
        errs[1] > 1e-3,
        "12-point Gauss unexpectedly accurate: {:.1e}",
        errs[1]
    );
    // a short, nearly flat element: Gauss 12 is at rounding level
    let (els, u) = pad(2.0 * NM, 2f64.to_radians(), 0.3 * NM);
    let want = reference(&els, &u);
    let e = (force(&els, &u, gauss(12)) - want).abs() / want.abs();
    assert!(e < 1e-13, "2 nm / 2 deg: {e:.1e}");
}
