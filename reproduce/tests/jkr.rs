//! Tests of the `jkr` figure data (`figures/jkr/`): a snapshot of its cheap part (the DMT-limit
//! sphere in both formulations, recomputed through `reproduce::continuum::Case::run_default` as in
//! `cargo run -p reproduce --bin jkr`, and the solved Maugis-Dugdale curve), the committed
//! pull-off table checked against it, and release-only assertions of the JKR-regime sphere and
//! the line-contact cylinder against theory (`cargo test --release -p reproduce --test jkr --
//! --ignored`: 407 s wall for the two tests in parallel on the shared cores, the sphere test
//! the longer).

use cgcm::continuum::scenario::Formulation;
use cgcm::continuum::theory;
use reproduce::continuum::{sweep_cases, Case, CaseResult, LAW};
use reproduce::output::{figures_dir, read_numeric_csv, sig};
use std::f64::consts::PI;
use std::fmt::Write;

fn case(radius: f64, young: f64, cylinder: bool, surface: bool) -> Case {
    *sweep_cases()
        .iter()
        .find(|c| {
            c.radius == radius
                && c.young == young
                && c.cylinder == cylinder
                && matches!(c.formulation, Formulation::Surface(_)) == surface
        })
        .expect("a case of the sweep")
}

fn normalised(r: &CaseResult) -> f64 {
    r.pulloff / (PI * LAW.work_of_adhesion() * r.case.radius)
}

/// The committed pulloff.csv row of a case (radius, young, cylinder, surface in columns 0-3).
fn committed_row(c: &Case) -> Vec<f64> {
    read_numeric_csv(&figures_dir().join("jkr/pulloff.csv"))
        .into_iter()
        .find(|row| {
            row[0] == c.radius
                && row[1] == c.young
                && (row[2] == 1.0) == c.cylinder
                && (row[3] == 1.0) == matches!(c.formulation, Formulation::Surface(_))
        })
        .expect("the case in figures/jkr/pulloff.csv")
}

// Goal: the cheap part of the jkr figure, held by snapshots: the DMT-limit sphere (R = 10 nm,
// E = 200 GPa, mu_T = 0.024) in both formulations and the Maugis-Dugdale pull-off curve.
// References: DMT 2 pi R dgamma; the rigid Hamaker sphere (1.92 at R = 10 nm, the finite-radius
// correction, tests/continuum/pulloff.rs). Tolerances: 5 % of DMT (that correction is -4 %); the
// two formulations within 1 % of each other (measured 0.5 %); the committed table equal to 4
// significant digits. Snapshots: 4 significant digits of the pull-off, 3 of the curve.
#[test]
fn jkr_dmt_limit_snapshot() {
    let mut text = String::new();
    let mut values = Vec::new();
    for surface in [false, true] {
        let c = case(10e-9, 200e9, false, surface);
        let r = c.run_default().unwrap();
        let p = normalised(&r);
        assert!((p - 2.0).abs() < 0.1, "pull-off {p} vs DMT 2");
        let row = committed_row(&c);
        assert_eq!(
            sig(row[9], 4),
            sig(p, 4),
            "committed pulloff.csv vs regenerated"
        );
        writeln!(
            text,
            "surface={surface} mu_T={} pulloff_over_pi_w_r={} points={}",
            sig(r.tabor, 4),
            sig(p, 4),
            r.curve.len()
        )
        .unwrap();
        for pt in r.curve.iter().step_by(5) {
            writeln!(
                text,
                "  delta_nm={} pull_nn={} a_nm={}",
                sig(pt.delta * 1e9, 3),
                sig(pt.pull * 1e9, 3),
                sig(pt.contact_radius * 1e9, 3)
            )
            .unwrap();
        }
        values.push(p);
    }
    assert!(
        (values[0] / values[1] - 1.0).abs() < 0.01,
        "body force {} vs surface {}",
        values[0],
        values[1]
    );
    for mu in [0.01, 0.1, 0.3, 1.0, 3.0, 10.0] {
        writeln!(
            text,
            "maugis_dugdale mu_T={mu} pulloff={}",
            sig(theory::maugis_pulloff(1.157 * mu), 4)
        )
        .unwrap();
    }
    insta::assert_snapshot!("jkr_dmt_limit", text);
}

/// JKR contact radius at load `p` (positive compressive) [m]:
/// `a^3 = R / K (P + 3 pi w R + sqrt(6 pi w R P + (3 pi w R)^2))`, `K = 4 E* / 3`.
fn jkr_radius(p: f64, radius: f64, es: f64) -> f64 {
    let w = LAW.work_of_adhesion();
    let k = 4.0 * es / 3.0;
    let q = 3.0 * PI * w * radius;
    (radius / k * (p + q + (2.0 * q * p + q * q).sqrt())).cbrt()
}

// Goal: the JKR regime. Setup: the sweep's sphere R = 2340 nm, E = 1.94 GPa, nu = 0.2
// (mu_T = 3.2, Maugis lambda = 3.7, a0 / R = 0.045; fine elements l_c / 6 = 0.68 nm), both
// formulations, through Case::run_default. References: Maugis-Dugdale at this lambda (1.511; JKR
// 1.5) for the pull-off; the JKR a(P) for the contact radius on the compressive branch.
// Tolerances: pull-off within TOL_MD of Maugis-Dugdale and TOL_JKR of JKR; contact radius within
// TOL_A of JKR's for P > 0.5 pi w R (see the constants for the measured values and why).
#[test]
#[ignore = "release-only: two 2340 nm spheres, 407 s in release"]
fn jkr_regime_sphere_pulloff_and_contact_radius() {
    for surface in [false, true] {
        let c = case(2340e-9, 1.94e9, false, surface);
        let r = c.run_default().unwrap();
        let p = normalised(&r);
        let md = theory::maugis_pulloff(r.lambda);
        assert!(r.tabor > 3.0, "Tabor {}", r.tabor);
        assert!((p / md - 1.0).abs() < TOL_MD, "pull-off {p} vs MD {md}");
        assert!((p / 1.5 - 1.0).abs() < TOL_JKR, "pull-off {p} vs JKR 1.5");
        let es = c.contact_modulus();
        let scale = PI * LAW.work_of_adhesion() * c.radius;
        let mut n = 0;
        for pt in r.curve.iter().filter(|pt| -pt.pull > 0.5 * scale) {
            let a = jkr_radius(-pt.pull, c.radius, es);
            assert!(
                (pt.contact_radius / a - 1.0).abs() < TOL_A,
                "surface {surface}: a {} vs JKR {a} at P = {}",
                pt.contact_radius,
                -pt.pull / scale
            );
            n += 1;
        }
        assert!(n >= 3, "only {n} compressive points");
    }
}

// Goal: a cylinder (plane strain) adhering to a rigid flat against line-contact JKR (Barquins
// 1988; theory::cylinder_jkr_pulloff). Setup: the sweep's cylinder R = 200 nm, E = 1 GPa,
// nu = 0.2 (l_c / a_c = 0.23), both formulations. Reference: P_c / L = (3/4) (4 pi E* R w^2)^(1/3).
// Tolerance TOL_CYL (see the constant).
#[test]
#[ignore = "release-only: two plane-strain cylinders, under 4 min in release"]
fn cylinder_pulloff_matches_line_contact_jkr() {
    for surface in [false, true] {
        let c = case(200e-9, 1e9, true, surface);
        let r = c.run_default().unwrap();
        let pc =
            theory::cylinder_jkr_pulloff(c.radius, LAW.work_of_adhesion(), c.contact_modulus());
        assert!(
            (r.pulloff / pc - 1.0).abs() < TOL_CYL,
            "surface {surface}: {} vs {pc} N/m",
            r.pulloff
        );
    }
}

/// Pull-off tolerance against Maugis-Dugdale in the JKR regime (measured +2.0 % body force,
/// +3.9 % surface at mu_T = 3.2). The offset is the LJ law against Dugdale's plus a finite-strain
/// part that shrinks with a0 / R: at mu_T = 2.19 the body force is +4.6 % at a0 / R = 0.128
/// (R = 200 nm) and +2.7 % at 0.045 (R = 1600 nm) (figures/jkr/summary.md); mesh-converged to
/// 0.4 % (R = 200 nm, h halved: 1.5932 -> 1.5989).
const TOL_MD: f64 = 0.05;
/// Pull-off tolerance against JKR 1.5 (measured +2.7 % body force, +4.7 % surface; MD itself is
/// +0.75 % at this lambda).
const TOL_JKR: f64 = 0.06;
/// Contact-radius tolerance against JKR a(P) on the compressive branch (measured -1.0 to -1.4 %
/// body force, -0.8 to -1.0 % surface): the edge is taken at the max-traction gap inside the
/// cohesive zone, whose width (pi / 4) l_c = 3.2 nm is 3 % of a there.
const TOL_A: f64 = 0.03;
/// Cylinder pull-off tolerance against line-contact JKR (measured +0.3 % body force, +1.7 %
/// surface at l_c / a_c = 0.23; at l_c / a_c = 0.92, R = 100 nm, the pull-off is 4 % below).
const TOL_CYL: f64 = 0.03;
