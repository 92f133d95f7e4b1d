//! Continuum validation (`figures/jkr/`): an elastic sphere (axisymmetric) and a cylinder (plane
//! strain) adhering to a rigid flat under displacement control, in the body-force and surface CGCM
//! formulations, against JKR, DMT and Maugis-Dugdale across the Tabor parameter.
use cgcm::continuum::scenario::Formulation;
use cgcm::continuum::theory;
use cgcm::continuum::SurfaceDensity;
use rayon::prelude::*;
use reproduce::continuum::{Case, CaseResult, LAW};
use reproduce::output::{csv_text, figures_dir, write_atomic, write_svg_atomic};
use reproduce::svg::{write_svg, Chart, Series};
use std::f64::consts::PI;

/// (radius, Young's modulus): Tabor parameter from about 0.02 to 5 (nu = 0.2, paper Sec. 4).
const SPHERES: &[(f64, f64)] = &[
    (10e-9, 200e9),
    (20e-9, 20e9),
    (50e-9, 5e9),
    (100e-9, 2e9),
    (200e-9, 1e9),
    (500e-9, 0.5e9),
];

fn main() -> anyhow::Result<()> {
    let t0 = std::time::Instant::now();
    let dir = figures_dir().join("jkr");
    let mut cases = Vec::new();
    for &(radius, young) in SPHERES {
        for formulation in [
            Formulation::BodyForce,
            Formulation::Surface(SurfaceDensity::Projected),
        ] {
            cases.push(Case {
                radius,
                young,
                poisson: 0.2,
                cylinder: false,
                formulation,
                order: 1,
                refine: 1.0,
            });
        }
    }
    // the cylinder (plane strain, per metre of length) in the JKR-like regime
    for formulation in [
        Formulation::BodyForce,
        Formulation::Surface(SurfaceDensity::Projected),
    ] {
        cases.push(Case {
            radius: 100e-9,
            young: 2e9,
            poisson: 0.2,
            cylinder: true,
            formulation,
            order: 1,
            refine: 1.0,
        });
    }
    let results: Vec<CaseResult> = cases
        .par_iter()
        .map(|c| {
            let r = c.run_default();
            if let Ok(r) = &r {
                eprintln!(
                    "R {:.0} nm E {:.1} GPa cyl {} {:?}: mu {:.3} pull-off {:.4e} limit {} ({:.1} s)",
                    c.radius * 1e9,
                    c.young * 1e-9,
                    c.cylinder,
                    c.formulation,
                    r.tabor,
                    r.pulloff,
                    r.limit_point,
                    r.seconds
                );
            }
            r
        })
        .collect::<anyhow::Result<_>>()?;
    let w = LAW.work_of_adhesion();
    let label = |f: &Formulation| match f {
        Formulation::BodyForce => "body_force",
        Formulation::Surface(_) => "surface",
    };
    // curves
    let mut rows = Vec::new();
    for (i, r) in results.iter().enumerate() {
        for p in &r.curve {
            rows.push(vec![
                i as f64,
                r.case.radius,
                r.case.young,
                f64::from(u8::from(r.case.cylinder)),
                f64::from(u8::from(matches!(
                    r.case.formulation,
                    Formulation::Surface(_)
                ))),
                p.delta,
                p.pull,
                p.contact_radius,
            ]);
        }
    }
    write_atomic(
        &dir.join("curves.csv"),
        csv_text(
            &[
                "case",
                "radius_m",
                "young_pa",
                "cylinder",
                "surface",
                "delta_m",
                "pull_n",
                "contact_radius_m",
            ],
            &rows,
        )
        .as_bytes(),
    )?;
    // pull-off table
    let mut table = Vec::new();
    let mut summary = String::new();
    for r in &results {
        let norm = if r.case.cylinder {
            theory::cylinder_jkr_pulloff(r.case.radius, w, r.case.contact_modulus())
        } else {
            PI * w * r.case.radius
        };
        let md = theory::maugis_pulloff(r.lambda);
        table.push(vec![
            r.case.radius,
            r.case.young,
            f64::from(u8::from(r.case.cylinder)),
            f64::from(u8::from(matches!(
                r.case.formulation,
                Formulation::Surface(_)
            ))),
            r.tabor,
            r.lambda,
            r.pulloff,
            r.pulloff / norm,
            md,
            f64::from(u8::from(r.limit_point)),
            r.dofs as f64,
            r.iterations as f64,
            r.seconds,
        ]);
        summary.push_str(&format!(
            "| {} | {:.0} | {:.1} | {} | {:.3} | {:.3} | {:.4} | {} | {} | {:.1} |\n",
            if r.case.cylinder {
                "cylinder"
            } else {
                "sphere"
            },
            r.case.radius * 1e9,
            r.case.young * 1e-9,
            label(&r.case.formulation),
            r.tabor,
            r.lambda,
            r.pulloff / norm,
            if r.case.cylinder {
                "1 (2-D JKR)".to_string()
            } else {
                format!("{md:.4}")
            },
            r.dofs,
            r.seconds
        ));
    }
    write_atomic(
        &dir.join("pulloff.csv"),
        csv_text(
            &[
                "radius_m",
                "young_pa",
                "cylinder",
                "surface",
                "tabor",
                "maugis_lambda",
                "pulloff_n",
                "pulloff_normalised",
                "maugis_dugdale",
                "limit_point",
                "dofs",
                "iterations",
                "seconds",
            ],
            &table,
        )
        .as_bytes(),
    )?;
    write_atomic(&dir.join("summary.md"), summary.as_bytes())?;
    // charts
    let spheres: Vec<&CaseResult> = results.iter().filter(|r| !r.case.cylinder).collect();
    let pts = |surface: bool| -> Vec<(f64, f64)> {
        spheres
            .iter()
            .filter(|r| matches!(r.case.formulation, Formulation::Surface(_)) == surface)
            .map(|r| (r.tabor.log10(), r.pulloff / (PI * w * r.case.radius)))
            .collect()
    };
    let md_curve: Vec<(f64, f64)> = (0..=60)
        .map(|k| {
            let lmu = -2.0 + 3.0 * k as f64 / 60.0;
            let mu = 10f64.powf(lmu);
            (lmu, theory::maugis_pulloff(1.157 * mu))
        })
        .collect();
    let pulloff_chart = Chart {
        title: "Pull-off force / (pi R dgamma) vs Tabor parameter (sphere on flat)".into(),
        x_label: "log10 mu_T".into(),
        y_label: "P_c / (pi R dgamma)".into(),
        series: vec![
            Series::line("Maugis-Dugdale (solved)", md_curve),
            Series::line("JKR 1.5", vec![(-2.0, 1.5), (1.0, 1.5)]),
            Series::line("DMT 2", vec![(-2.0, 2.0), (1.0, 2.0)]),
            Series::markers("CGCM body force", pts(false)),
            Series::markers("CGCM surface (eq. 7)", pts(true)),
        ],
        equal_aspect: false,
    };
    let mut load_series = Vec::new();
    let mut radius_series = Vec::new();
    for r in spheres
        .iter()
        .filter(|r| matches!(r.case.formulation, Formulation::BodyForce))
    {
        let s = PI * w * r.case.radius;
        let a0 = r.case.jkr_contact_radius();
        load_series.push(Series::line(
            format!("mu_T = {:.2}", r.tabor),
            r.curve
                .iter()
                .map(|p| (p.delta / r.case.radius * 1e3, -p.pull / s))
                .collect(),
        ));
        radius_series.push(Series::markers(
            format!("mu_T = {:.2}", r.tabor),
            r.curve
                .iter()
                .map(|p| (-p.pull / s, p.contact_radius / a0))
                .collect(),
        ));
    }
    // JKR and DMT contact radius vs load in the same normalisation (a0 of JKR at P = 0)
    let jkr: Vec<(f64, f64)> = (1..=100)
        .map(|k| {
            let x = 1.2 * k as f64 / 100.0; // a / a0
                                            // P / (pi w R) = (4/3 E* a^3 / R - sqrt(8 pi w E* a^3)) / (pi w R); with a0^3 =
                                            // 9 pi w R^2 / (2 E*): = 6 x^3 - 6 x^(3/2)
            (6.0 * x.powi(3) - 6.0 * x.powf(1.5), x)
        })
        .collect();
    radius_series.push(Series::line("JKR", jkr));
    let load_chart = Chart {
        title: "Load vs approach (body force; P > 0 compressive)".into(),
        x_label: "grip displacement / R x 1e3".into(),
        y_label: "P / (pi R dgamma)".into(),
        series: load_series,
        equal_aspect: false,
    };
    let radius_chart = Chart {
        title: "Contact radius vs load".into(),
        x_label: "P / (pi R dgamma)".into(),
        y_label: "a / a0(JKR)".into(),
        series: radius_series,
        equal_aspect: false,
    };
    let svg = dir.join("jkr.svg");
    write_svg_atomic(&svg, |p| {
        write_svg(p, &[pulloff_chart, load_chart, radius_chart], 1500, 480)
    })?;
    write_atomic(
        &dir.join("results.json"),
        serde_json::to_string_pretty(&results)?.as_bytes(),
    )?;
    eprintln!(
        "jkr: {} cases in {:.1} s",
        results.len(),
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}
