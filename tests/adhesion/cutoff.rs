//! The cutoff: elements beyond it are not evaluated, and the truncation error is within the bound
//! stated in `cgcm::adhesion` (per area of skipped material |T(g)| / cos theta).
//!
//! Setup: a straight chain of 60 linear elements, 2 nm thick, 50 nm wide, rising from gap 0.3 nm at
//! 20 deg over 120 nm (to ~41 nm), director along the chain; a second chain entirely beyond the
//! cutoff. Default cutoff 40 r0 = 16 nm (module docs of `cgcm::adhesion`).
//! Reference: the same chain with the cutoff disabled (infinity); the expected active set is
//! computed here from the geometry.

use super::common::*;
use cgcm::adhesion::{
    AdhesionLineLoad, FlatSubstrate, LineLoadElement, MomentTreatment, DEFAULT_CUTOFF_R0,
};
use nalgebra::Vector2;

const H: f64 = 2.0 * NM;
const WIDTH: f64 = 50.0 * NM;

fn chain(y_start_gap: f64) -> (Vec<Vector2<f64>>, Vec<LineLoadElement>) {
    let beta = 20f64.to_radians();
    let (s, c) = beta.sin_cos();
    let n_el = 60;
    let len = 120.0 * NM;
    let y0 = y_start_gap + 0.5 * H * c;
    let pos: Vec<Vector2<f64>> = (0..=n_el)
        .map(|i| {
            let t = len * i as f64 / n_el as f64;
            Vector2::new(t * c, y0 + t * s)
        })
        .collect();
    let theta0 = vec![beta; pos.len()];
    let els = (0..n_el)
        .map(|e| {
            LineLoadElement::from_mesh(&[e, e + 1], &pos, &theta0, [WIDTH; 2], [H; 2]).unwrap()
        })
        .collect();
    (pos, els)
}

fn line_load(els: Vec<LineLoadElement>, cutoff: Option<f64>) -> AdhesionLineLoad {
    let e = AdhesionLineLoad::new(
        els,
        LAW,
        FlatSubstrate { height: 0.0 },
        MomentTreatment::Consistent,
    )
    .unwrap();
    match cutoff {
        Some(c) => e.with_cutoff(c).unwrap(),
        None => e,
    }
}

#[test]
fn elements_beyond_the_cutoff_are_skipped_and_the_truncation_is_bounded() {
    let (pos, els) = chain(0.3 * NM);
    let u = vec![0.0; 3 * pos.len()];
    let cutoff = DEFAULT_CUTOFF_R0 * LAW.r0;
    // expected: elements whose lowest nodal centre height minus h/2 is within the cutoff
    let gap_of = |e: usize| pos[e].y.min(pos[e + 1].y) - 0.5 * H;
    let expected = (0..els.len()).filter(|&e| gap_of(e) <= cutoff).count();
    assert!(
        expected > 5 && expected < els.len() - 5,
        "test geometry: {expected}"
    );
    let truncated = line_load(els.clone(), None);
    let full = line_load(els.clone(), Some(f64::INFINITY));
    let m = model(pos.clone(), truncated.clone());
    let (r, _) = assemble_dense(&m, &u).unwrap();
    assert_eq!(m.effects()[0].active_count(), Some(expected));
    // no skipped element received anything: rows of nodes beyond the active set are zero
    let last_active_node = expected; // elements 0..expected touch nodes 0..=expected
    assert!(r[3 * (last_active_node + 1)..].iter().all(|&v| v == 0.0));
    let m_full = model(pos.clone(), full.clone());
    assemble_dense(&m_full, &u).unwrap();
    assert_eq!(m_full.effects()[0].active_count(), Some(els.len()));

    // truncation error against the bound sum over skipped elements of w L_e |T(g_e)| / cos theta
    let f_cut = truncated.total_normal_force(&u).unwrap();
    let f_all = full.total_normal_force(&u).unwrap();
    let le = (pos[1] - pos[0]).norm();
    let bound: f64 = (expected..els.len())
        .map(|e| WIDTH * le * LAW.traction(gap_of(e)).abs() / 20f64.to_radians().cos())
        .sum();
    let err = (f_cut - f_all).abs();
    eprintln!(
        "cutoff {cutoff:e} m: {expected}/{} elements active, force error {err:.3e} N (bound \
         {bound:.3e} N, relative to the total {:.2e})",
        els.len(),
        err / f_all.abs()
    );
    assert!(
        err > 0.0 && err <= bound,
        "truncation {err:e} vs bound {bound:e}"
    );
    // the stated per-area bound at the cutoff: |T(cutoff)| <= 1.05e-5 |T_min|
    let ratio = LAW.traction(cutoff).abs() / LAW.max_adhesive_traction().abs();
    assert!(ratio < 1.05e-5 && ratio > 1.0e-5, "{ratio:e}");
}

#[test]
fn a_chain_entirely_beyond_the_cutoff_evaluates_nothing() {
    let (pos, els) = chain(17.0 * NM);
    let u = vec![0.0; 3 * pos.len()];
    let eff = line_load(els, None);
    let m = model(pos, eff);
    let (r, k) = assemble_dense(&m, &u).unwrap();
    assert_eq!(m.effects()[0].active_count(), Some(0));
    assert!(r.iter().chain(&k).all(|&v| v == 0.0));
    assert_eq!(energy(&m, &u), 0.0);
    // moving it down by 1.01 nm brings the first element within 16 nm
    let mut u2 = u.clone();
    for n in 0..u.len() / 3 {
        u2[3 * n + 1] = -1.01 * NM;
    }
    assemble_dense(&m, &u2).unwrap();
    assert_eq!(m.effects()[0].active_count(), Some(1));
}
