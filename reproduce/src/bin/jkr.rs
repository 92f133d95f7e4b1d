//! Continuum validation (`figures/jkr/`): an elastic sphere (axisymmetric) and a cylinder (plane
//! strain) adhering to a rigid flat under displacement control, in the body-force and surface CGCM
//! formulations, against JKR, DMT and Maugis-Dugdale across the Tabor parameter
//! (`reproduce::continuum::sweep_cases`).
//!
//! `jkr` runs the whole sweep (two cases at a time) and writes the figure data; `jkr --replot`
//! rewrites the figures from the committed `results.json`; `jkr --list` prints the cases,
//! `jkr --select 3,5` runs only those cases and prints their results (nothing written; with
//! `--refine`, `--depth`, `--radius`, `--young` overriding the selected cases).
use cgcm::continuum::scenario::Formulation;
use cgcm::continuum::theory;
use clap::Parser;
use rayon::prelude::*;
use reproduce::continuum::{
    disc_over_sphere_forces, log_slope, sweep_cases, Case, CaseResult, LAW,
};
use reproduce::output::{csv_text, figures_dir, write_atomic, write_svg_atomic};
use reproduce::svg::{write_svg, Chart, Series};
use std::f64::consts::PI;
use std::sync::atomic::{AtomicUsize, Ordering};

#[derive(Parser)]
#[command(about = "sphere and cylinder on a rigid flat vs JKR / DMT / Maugis-Dugdale")]
struct Args {
    /// Rewrite the figures from the committed `results.json` (no case is rerun; the formulation
    /// rate study is recomputed).
    #[arg(long)]
    replot: bool,
    /// Print the cases with their indices and exit.
    #[arg(long)]
    list: bool,
    /// Run only these case indices (comma separated) and print the results; nothing is written.
    #[arg(long, value_delimiter = ',')]
    select: Vec<usize>,
    /// Mesh refinement factor for the selected cases (the fine element size divided by it).
    #[arg(long, default_value_t = 1.0)]
    refine: f64,
    /// Cap thickness D / R for the selected cases.
    #[arg(long, default_value_t = 0.5)]
    depth: f64,
    /// Override the radius \[m\] of the selected cases.
    #[arg(long)]
    radius: Option<f64>,
    /// Override Young's modulus \[Pa\] of the selected cases.
    #[arg(long)]
    young: Option<f64>,
}

fn label(f: &Formulation) -> &'static str {
    match f {
        Formulation::BodyForce => "body_force",
        Formulation::Surface(_) => "surface",
    }
}

fn describe(c: &Case) -> String {
    format!(
        "{} R {:.0} nm E {:.2} GPa {} (l_c {:.2} nm, h {:.3} nm)",
        if c.cylinder { "cylinder" } else { "sphere" },
        c.radius * 1e9,
        c.young * 1e-9,
        label(&c.formulation),
        c.cohesive_length() * 1e9,
        c.scene().fine_size * 1e9,
    )
}

/// The pull-off normalisation: `pi R dgamma` (sphere) or the line-contact JKR value (cylinder).
fn norm(c: &Case) -> f64 {
    let w = LAW.work_of_adhesion();
    if c.cylinder {
        theory::cylinder_jkr_pulloff(c.radius, w, c.contact_modulus())
    } else {
        PI * w * c.radius
    }
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let all = sweep_cases();
    if args.list {
        for (i, c) in all.iter().enumerate() {
            println!("{i}: {}", describe(c));
        }
        return Ok(());
    }
    if args.replot {
        let text = std::fs::read_to_string(figures_dir().join("jkr/results.json"))?;
        let results: Vec<CaseResult> = serde_json::from_str(&text)?;
        return write_figures(&results);
    }
    let t0 = std::time::Instant::now();
    let chosen: Vec<(usize, Case)> = if args.select.is_empty() {
        all.iter().copied().enumerate().collect()
    } else {
        args.select
            .iter()
            .map(|&i| {
                let mut c = all[i];
                c.refine = args.refine;
                c.depth = args.depth;
                c.radius = args.radius.unwrap_or(c.radius);
                c.young = args.young.unwrap_or(c.young);
                (i, c)
            })
            .collect()
    };
    let done = AtomicUsize::new(0);
    let total = chosen.len();
    // one task per case, so that the idle thread steals the heavy cases at the end of the list
    let results: Vec<CaseResult> = chosen
        .par_iter()
        .with_max_len(1)
        .map(|(i, c)| {
            eprintln!("[start] case {i}: {}", describe(c));
            let r = c.run_default()?;
            let k = done.fetch_add(1, Ordering::Relaxed) + 1;
            eprintln!(
                "[{k}/{total}] case {i}: {}: mu {:.3} pull-off/norm {:.4} limit {} dofs {} ({:.1} s, {:.0} s elapsed)",
                describe(c),
                r.tabor,
                r.pulloff / norm(c),
                r.limit_point,
                r.dofs,
                r.seconds,
                t0.elapsed().as_secs_f64()
            );
            Ok(r)
        })
        .collect::<anyhow::Result<_>>()?;
    if !args.select.is_empty() {
        return Ok(());
    }
    write_figures(&results)?;
    eprintln!(
        "jkr: {} cases in {:.1} s wall",
        results.len(),
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}

fn write_figures(results: &[CaseResult]) -> anyhow::Result<()> {
    let dir = figures_dir().join("jkr");
    let w = LAW.work_of_adhesion();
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
    let mut summary = String::from(
        "| body | R [nm] | E [GPa] | formulation | mu_T | lambda | l_c / a_c | h [nm] | P_c / norm | \
         Maugis-Dugdale | dofs | run time [s] |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in results {
        let c = &r.case;
        let md = theory::maugis_pulloff(r.lambda);
        let es = c.contact_modulus();
        // the load-controlled JKR pull-off radius (half-width): the contact edge the cohesive
        // zone must be small against
        let a_c = if c.cylinder {
            (2.0 * c.radius * c.radius * w / (PI * es)).cbrt()
        } else {
            (9.0 * PI * w * c.radius * c.radius / (8.0 * es)).cbrt()
        };
        table.push(vec![
            c.radius,
            c.young,
            f64::from(u8::from(c.cylinder)),
            f64::from(u8::from(matches!(c.formulation, Formulation::Surface(_)))),
            r.tabor,
            r.lambda,
            c.cohesive_length() / a_c,
            r.scene.fine_size,
            r.pulloff,
            r.pulloff / norm(c),
            if c.cylinder { f64::NAN } else { md },
            f64::from(u8::from(r.limit_point)),
            r.dofs as f64,
            r.iterations as f64,
            r.seconds,
        ]);
        summary.push_str(&format!(
            "| {} | {:.0} | {:.2} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.4} | {} | {} | {:.1} |\n",
            if c.cylinder { "cylinder" } else { "sphere" },
            c.radius * 1e9,
            c.young * 1e-9,
            label(&c.formulation),
            r.tabor,
            r.lambda,
            c.cohesive_length() / a_c,
            r.scene.fine_size * 1e9,
            r.pulloff / norm(c),
            if c.cylinder {
                "1 (line JKR)".to_string()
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
                "cohesive_over_contact",
                "fine_size_m",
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
    // a0 / R: the spheres of SPHERES_SMALL_STRAIN have 0.045, the others 0.12-0.13 (or DMT)
    let small = |r: &CaseResult| r.case.jkr_contact_radius() / r.case.radius < 0.08;
    let pts = |surface: bool, small_strain: bool| -> Vec<(f64, f64)> {
        spheres
            .iter()
            .filter(|r| matches!(r.case.formulation, Formulation::Surface(_)) == surface)
            .filter(|r| small(r) == small_strain)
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
            Series::markers("CGCM body force", pts(false, false)),
            Series::markers("CGCM surface (eq. 7)", pts(true, false)),
            Series::markers("body force, a0/R = 0.045", pts(false, true)),
            Series::markers("surface, a0/R = 0.045", pts(true, true)),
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
        // approach in units of the JKR scale a0^2 / R (the DMT-limit spheres, whose range is
        // set by r0 rather than a0, are left out)
        if r.tabor > 0.3 {
            let d = a0 * a0 / r.case.radius;
            load_series.push(Series::line(
                format!("mu_T = {:.2}, a0/R = {:.3}", r.tabor, a0 / r.case.radius),
                r.curve.iter().map(|p| (p.delta / d, -p.pull / s)).collect(),
            ));
        }
        if r.tabor > 1.0 {
            radius_series.push(Series::markers(
                format!("mu_T = {:.2}", r.tabor),
                r.curve
                    .iter()
                    .filter(|p| p.contact_radius > 0.0)
                    .map(|p| (-p.pull / s, p.contact_radius / a0))
                    .collect(),
            ));
        }
    }
    // JKR contact radius vs load in the same normalisation (a0 of JKR at P = 0): with
    // a0^3 = 9 pi w R^2 / (2 E*), P / (pi w R) = 6 x^3 - 6 x^(3/2), x = a / a0
    let jkr: Vec<(f64, f64)> = (1..=100)
        .map(|k| {
            let x = 1.2 * k as f64 / 100.0;
            (6.0 * x.powi(3) - 6.0 * x.powf(1.5), x)
        })
        .collect();
    radius_series.push(Series::line("JKR", jkr));
    let load_chart = Chart {
        title: "Load vs grip displacement (body force, mu_T > 0.3; P > 0 compressive)".into(),
        x_label: "grip displacement / (a0^2 / R)".into(),
        y_label: "P / (pi R dgamma)".into(),
        series: load_series,
        equal_aspect: false,
    };
    let radius_chart = Chart {
        title: "Contact radius vs load (mu_T > 1, body force)".into(),
        x_label: "P / (pi R dgamma)".into(),
        y_label: "a / a0(JKR)".into(),
        series: radius_series,
        equal_aspect: false,
    };
    write_svg_atomic(&dir.join("jkr.svg"), |p| {
        write_svg(p, &[pulloff_chart, load_chart, radius_chart], 1500, 480)
    })?;
    // cylinders: half-width vs load per length against line-contact JKR (Barquins 1988)
    let mut cyl_series = Vec::new();
    for r in results.iter().filter(|r| r.case.cylinder) {
        let pc = norm(&r.case);
        let ac = (2.0 * r.case.radius * r.case.radius * w / (PI * r.case.contact_modulus())).cbrt();
        cyl_series.push(Series::markers(
            format!(
                "R {:.0} nm {} (l_c/a_c {:.2})",
                r.case.radius * 1e9,
                label(&r.case.formulation),
                r.case.cohesive_length() / ac
            ),
            r.curve
                .iter()
                .filter(|p| p.contact_radius > 0.0)
                .map(|p| (-p.pull / pc, p.contact_radius / ac))
                .collect(),
        ));
    }
    // P / P_c = (4/3) (x^2 / 4 ... ) in units of the pull-off half-width a_c: with
    // a_c^3 = 2 R^2 w / (pi E*) and P_c = (3/4) sqrt(2 pi E* w a_c):
    // P / P_c = (x^2 - 4 sqrt(x)) / 3
    let line_jkr: Vec<(f64, f64)> = (1..=120)
        .map(|k| {
            let x = 3.0 * k as f64 / 120.0;
            ((x * x - 4.0 * x.sqrt()) / 3.0, x)
        })
        .collect();
    cyl_series.push(Series::line("line-contact JKR", line_jkr));
    let cyl_chart = Chart {
        title: "Cylinder (plane strain): half-width vs load per length".into(),
        x_label: "P / P_c(JKR) (P > 0 compressive)".into(),
        y_label: "a / a_c(JKR)".into(),
        series: cyl_series,
        equal_aspect: false,
    };
    write_svg_atomic(&dir.join("cylinder.svg"), |p| {
        write_svg(p, &[cyl_chart], 700, 480)
    })?;
    // the formulation difference vs the neighbour's curvature radius (rigid disc over a rigid
    // sphere at 0.3 nm: the f1/f2 convergence at the finite-element level)
    let mut rate_rows = Vec::new();
    let mut diff_pts = Vec::new();
    for k in 0..5 {
        let radius = 10e-9 * 2f64.powi(k);
        let [bf, sf, ex] = disc_over_sphere_forces(radius, 0.3e-9)?;
        let d = ((bf - sf) / sf).abs();
        diff_pts.push((radius, d));
        rate_rows.push(vec![
            radius,
            bf,
            sf,
            ex,
            d,
            ((bf - ex) / ex).abs(),
            ((sf - ex) / ex).abs(),
        ]);
    }
    let slope = log_slope(&diff_pts);
    write_atomic(
        &dir.join("formulation_rate.csv"),
        csv_text(
            &[
                "sphere_radius_m",
                "force_body_force_n",
                "force_surface_n",
                "force_exact_n",
                "rel_diff_bf_surface",
                "rel_err_bf",
                "rel_err_surface",
            ],
            &rate_rows,
        )
        .as_bytes(),
    )?;
    let mut summary = std::fs::read_to_string(dir.join("summary.md"))?;
    summary.push_str(&format!(
        "\nBody force vs surface (disc 0.3 nm over a rigid sphere, R = 10-160 nm): relative \
         difference {}; fitted log-log slope {slope:.3}\n",
        diff_pts
            .iter()
            .map(|(r, d)| format!("{:.0} nm {:.2} %", r * 1e9, 100.0 * d))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    write_atomic(&dir.join("summary.md"), summary.as_bytes())?;
    write_atomic(
        &dir.join("results.json"),
        serde_json::to_string_pretty(&results)?.as_bytes(),
    )?;
    Ok(())
}
