//! A small 3-D sphere against its axisymmetric twin (`figures/sphere3d/`): the quarter-symmetric
//! hexahedral cap of `cgcm::continuum::hex_sphere` and `SphereOnFlat` with the same radius,
//! material, law, breakpoints and cutoff, body-force CGCM, on the same push-then-pull path; load
//! against approach and the pull-off force at two H8 mesh levels and one H27 level, and the
//! surface formulation (paper eq. 7, projected density) at the two H8 levels.
use cgcm::continuum::hex_sphere::{load_curve, push_pull_targets, LoadCurve, SphereOnFlat3d};
use cgcm::continuum::path::PathSettings;
use cgcm::continuum::scenario::Formulation;
use cgcm::continuum::SurfaceDensity;
use cgcm::potential::HamakerLaw;
use cgcm::solve::NewtonSettings;
use rayon::prelude::*;
use reproduce::output::{csv_text, figures_dir, write_atomic, write_svg_atomic};
use reproduce::svg::{write_svg, Chart, Series};
use std::f64::consts::PI;
use std::time::Instant;

const LAW: HamakerLaw = HamakerLaw::PAPER;

/// The DMT-like case of the jkr sweep (R = 10 nm, E = 200 GPa, nu = 0.2; mu_T = 0.024).
fn scene(h: f64, order: usize) -> SphereOnFlat3d {
    SphereOnFlat3d::small_dmt(h, order)
}

fn settings() -> PathSettings {
    PathSettings {
        newton: NewtonSettings {
            max_iterations: 30,
            rel_tol: 1e-8,
            force_floor: 1e-9 * PI * 10e-9 * LAW.work_of_adhesion(),
            max_increment: Some(0.05e-9),
            ..NewtonSettings::default()
        },
        min_step: 0.02 * 0.05e-9,
    }
}

struct Run {
    scene: SphereOnFlat3d,
    three_d: LoadCurve,
    twin: LoadCurve,
    dofs_3d: usize,
    dofs_twin: usize,
    seconds_3d: f64,
    seconds_twin: f64,
}

fn run(s: SphereOnFlat3d, targets: &[f64]) -> anyhow::Result<Run> {
    let t0 = Instant::now();
    let m3 = s.build()?;
    let three_d = load_curve(
        &m3.model,
        &m3.driven,
        m3.symmetry_factor,
        targets,
        &settings(),
    )?;
    let seconds_3d = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let m2 = s.twin().build()?;
    let twin = load_curve(&m2.model, &m2.driven, 1.0, targets, &settings())?;
    let seconds_twin = t0.elapsed().as_secs_f64();
    Ok(Run {
        scene: s,
        three_d,
        twin,
        dofs_3d: m3.model.n_dofs(),
        dofs_twin: m2.model.n_dofs(),
        seconds_3d,
        seconds_twin,
    })
}

fn main() -> anyhow::Result<()> {
    reproduce::cli::no_options(
        "sphere3d",
        "A 3-D sphere on a flat against its axisymmetric twin (writes figures/sphere3d)",
    );
    let t0 = Instant::now();
    let dir = figures_dir().join("sphere3d");
    let targets = push_pull_targets(0.2e-9, 2e-9, 44);
    let surface = Formulation::Surface(SurfaceDensity::Projected);
    let levels = [
        (1e-9, 1, Formulation::BodyForce),
        (0.5e-9, 1, Formulation::BodyForce),
        (1e-9, 2, Formulation::BodyForce),
        (1e-9, 1, surface),
        (0.5e-9, 1, surface),
    ];
    let runs: Vec<Run> = levels
        .par_iter()
        .map(|&(h, order, formulation)| {
            let mut s = scene(h, order);
            s.formulation = formulation;
            let r = run(s, &targets)?;
            eprintln!(
                "h {:.2} nm order {order} {formulation:?}: 3-D {} dofs {:.1} s, twin {} dofs {:.1} s",
                h * 1e9,
                r.dofs_3d,
                r.seconds_3d,
                r.dofs_twin,
                r.seconds_twin
            );
            Ok(r)
        })
        .collect::<anyhow::Result<_>>()?;
    // the converged twin: Q4 with 0.1 nm elements
    let converged = |formulation| -> anyhow::Result<LoadCurve> {
        let mut s = scene(0.1e-9, 1);
        s.formulation = formulation;
        let m2 = s.twin().build()?;
        Ok(load_curve(
            &m2.model,
            &m2.driven,
            1.0,
            &targets,
            &settings(),
        )?)
    };
    let reference = converged(Formulation::BodyForce)?;
    let reference_surface = converged(surface)?;
    let is_surface = |r: &Run| matches!(r.scene.formulation, Formulation::Surface(_));
    let norm = PI * LAW.work_of_adhesion() * 10e-9;

    let mut rows = Vec::new();
    for (i, r) in runs.iter().enumerate() {
        for (c, label) in [(&r.three_d, 0.0), (&r.twin, 1.0)] {
            for (d, p) in c.delta.iter().zip(&c.load) {
                rows.push(vec![
                    i as f64,
                    f64::from(u8::from(is_surface(r))),
                    r.scene.order as f64,
                    r.scene.fine_size,
                    label,
                    *d,
                    *p,
                ]);
            }
        }
    }
    for (k, c) in [&reference, &reference_surface].into_iter().enumerate() {
        for (d, p) in c.delta.iter().zip(&c.load) {
            rows.push(vec![-1.0, k as f64, 1.0, 0.1e-9, 1.0, *d, *p]);
        }
    }
    write_atomic(
        &dir.join("curves.csv"),
        csv_text(
            &[
                "run",
                "surface",
                "order",
                "fine_size_m",
                "twin",
                "delta_m",
                "load_n",
            ],
            &rows,
        )
        .as_bytes(),
    )?;

    let mut table = Vec::new();
    let mut summary = String::from(
        "| formulation | elements | h [nm] | 3-D dofs | P_c 3-D / (pi R w) | P_c twin | difference | \
         largest load difference / max abs(P) | 3-D vs converged twin | 3-D run [s] | twin run [s] |\n\
         |---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in &runs {
        let (p3, p2) = (r.three_d.pulloff(), r.twin.pulloff());
        let same = r.three_d.delta == r.twin.delta;
        let pmax = r.twin.load.iter().fold(0.0f64, |m, p| m.max(p.abs()));
        let curve = if same {
            r.three_d
                .load
                .iter()
                .zip(&r.twin.load)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
                / pmax
        } else {
            f64::NAN
        };
        let rp = if is_surface(r) {
            reference_surface.pulloff()
        } else {
            reference.pulloff()
        };
        let conv = (p3 - rp) / rp;
        table.push(vec![
            f64::from(u8::from(is_surface(r))),
            r.scene.order as f64,
            r.scene.fine_size,
            r.dofs_3d as f64,
            r.dofs_twin as f64,
            p3,
            p2,
            (p3 - p2) / p2,
            curve,
            conv,
            r.three_d.iterations as f64,
            r.three_d.rejected as f64,
            r.seconds_3d,
            r.seconds_twin,
        ]);
        summary.push_str(&format!(
            "| {} | {} | {:.1} | {} | {:.4} | {:.4} | {:+.2e} | {:.2e} | {:+.2e} | {:.1} | {:.2} |\n",
            if is_surface(r) {
                "surface (eq. 7)"
            } else {
                "body force"
            },
            if r.scene.order == 1 {
                "H8 / Q4"
            } else {
                "H27 / Q9"
            },
            r.scene.fine_size * 1e9,
            r.dofs_3d,
            p3 / norm,
            p2 / norm,
            (p3 - p2) / p2,
            curve,
            conv,
            r.seconds_3d,
            r.seconds_twin
        ));
    }
    summary.push_str(&format!(
        "\nConverged twin (Q4, h = 0.1 nm): P_c = {:.4} pi R w (body force), {:.4} (surface).\n",
        reference.pulloff() / norm,
        reference_surface.pulloff() / norm
    ));
    write_atomic(
        &dir.join("pulloff.csv"),
        csv_text(
            &[
                "surface",
                "order",
                "fine_size_m",
                "dofs_3d",
                "dofs_twin",
                "pulloff_3d_n",
                "pulloff_twin_n",
                "pulloff_difference",
                "curve_difference",
                "difference_to_converged_twin",
                "iterations_3d",
                "rejected_3d",
                "seconds_3d",
                "seconds_twin",
            ],
            &table,
        )
        .as_bytes(),
    )?;
    write_atomic(&dir.join("summary.md"), summary.as_bytes())?;
    let scenes: Vec<SphereOnFlat3d> = runs.iter().map(|r| r.scene).collect();
    write_atomic(
        &dir.join("scenes.json"),
        serde_json::to_string_pretty(&scenes)?.as_bytes(),
    )?;

    // charts: load vs approach (3-D markers, twin lines) and the 3-D minus twin difference
    let mut load_series = vec![Series::line(
        "twin Q4 h = 0.1 nm (converged)",
        reference
            .delta
            .iter()
            .zip(&reference.load)
            .map(|(d, p)| (d * 1e9, p / norm))
            .collect(),
    )];
    let mut diff_series = Vec::new();
    for r in &runs {
        let tag = format!(
            "{}{} h = {:.1} nm",
            if r.scene.order == 1 { "H8" } else { "H27" },
            if is_surface(r) { " surface" } else { "" },
            r.scene.fine_size * 1e9
        );
        if !is_surface(r) {
            load_series.push(Series::markers(
                format!("3-D {tag}"),
                r.three_d
                    .delta
                    .iter()
                    .zip(&r.three_d.load)
                    .map(|(d, p)| (d * 1e9, p / norm))
                    .collect(),
            ));
        }
        if r.three_d.delta == r.twin.delta {
            diff_series.push(Series::line(
                format!("{tag} minus twin"),
                r.three_d
                    .delta
                    .iter()
                    .zip(r.three_d.load.iter().zip(&r.twin.load))
                    .map(|(d, (a, b))| (d * 1e9, (a - b) / norm))
                    .collect(),
            ));
        }
    }
    // the pull branch near the pull-off force, enlarged
    let zoom: Vec<Series> = load_series
        .iter()
        .map(|s| Series {
            points: s
                .points
                .iter()
                .copied()
                .filter(|&(d, p)| d >= -0.03 && p > 0.0)
                .collect(),
            ..s.clone()
        })
        .collect();
    let charts = [
        Chart {
            title: "3-D sphere (quarter, hexahedra) vs axisymmetric twin: load vs approach (body force)".into(),
            x_label: "grip displacement [nm] (> 0 away from the flat)".into(),
            y_label: "P / (pi R dgamma) (> 0 pulling)".into(),
            series: load_series,
            equal_aspect: false,
        },
        Chart {
            title: "Pull branch near the pull-off force (enlarged)".into(),
            x_label: "grip displacement [nm]".into(),
            y_label: "P / (pi R dgamma)".into(),
            series: zoom,
            equal_aspect: false,
        },
        Chart {
            title: "3-D minus twin (same mesh level)".into(),
            x_label: "grip displacement [nm]".into(),
            y_label: "(P_3D - P_twin) / (pi R dgamma)".into(),
            series: diff_series,
            equal_aspect: false,
        },
    ];
    write_svg_atomic(&dir.join("sphere3d.svg"), |p| {
        write_svg(p, &charts, 640, 460)
    })?;
    eprintln!("sphere3d: {:.1} s wall", t0.elapsed().as_secs_f64());
    Ok(())
}
