//! The paper's Fig. 4 and Fig. 5 (`figures/fig4`, `figures/fig5`) on the seta branching in 3-D:
//! the reference tree (`cgcm::seta::geometry3d`) at the identified stalk inclination, its stalk
//! calibrated to the paper's omega_1, pulled off at the seven velocities with the spatula law
//! fitted to Fig. 3, beside the planar tree variant (`figures/fig5/planar`, [`crate::seta`]).
//! Also the identification of the inclination (`figures/fig5/identify.md`) and the 3-D seta's
//! convergence study (`figures/accuracy/seta3d_convergence.md`).

use crate::output::{csv_text, read_numeric_csv, write_atomic, write_svg_atomic};
use crate::seta::{
    law_caption, p_u_chart, quadratic_series, run_rows, tip_region, tree_polyline,
    write_run_tables, FigureLaw, LawFitSummary, SetaRunRow, CALIBRATION_TOL, FIG4_DISPLACEMENTS,
    VELOCITIES,
};
use crate::svg::{write_svg, Chart, Series};
use cgcm::adhesion::SpatulaLaw;
use cgcm::seta::geometry::{TipSupport, OMEGA1_PAPER};
use cgcm::seta::geometry3d::{calibrate_stalk_diameter3, Calibration3, Seta3Geometry};
use cgcm::seta::pulloff3d::{run_seta3_pulloff, Seta3PullOffResult, Seta3PullOffSettings};
use rayon::prelude::*;
use std::fmt::Write;
use std::path::Path;

/// The relative precision to which the 3-D figure resolves P_max at the slow pulls: 0.5 %.
///
/// Measured: a change of the code at round-off level (the element's position derivatives summed
/// in closed form instead of by the jets, and faer's supernodal sparse LU instead of its
/// simplicial one; forces and tangents equal to 1e-15 relative, `tests/rod3d.rs`) moved P_max by
/// +0.40 % at 0.01 m/s, -0.02 % at 0.02 m/s and +0.17 % at 0.05 m/s, and by less than 1e-9 at
/// 0.1-1 m/s. At 0.01-0.05 m/s P_max is the force of the last group of tips just before it lets
/// go, and which mirror pair of that group releases first, and how the others follow, is decided
/// by round-off. A P_max difference smaller than this between two slow velocities is therefore not
/// a result of the model; the figure's test asserts growth with v to this resolution.
pub const PMAX_RESOLUTION: f64 = 5e-3;

/// The figure's 3-D seta: the reference tree at the identified stalk inclination
/// ([`IDENTIFIED_INCLINATION_DEG`]), its stalk diameter calibrated to omega_1 = 2.29e5 rad/s
/// (paper Sec. 5), stalk top clamped and tips free (the planar calibration's conditions).
pub fn calibrated_geometry3() -> anyhow::Result<Calibration3> {
    calibrated_at(IDENTIFIED_INCLINATION_DEG)
}

/// Pull displacement at which the figure's runs end \[m\]: past the last release at every
/// velocity (the slowest pulls let go last).
pub const FIGURE_END: f64 = 50e-6;

/// The figure's settings at velocity `v` (the library defaults, Fig. 4's displacements, the
/// runs to [`FIGURE_END`]).
pub fn settings3(v: f64) -> Seta3PullOffSettings {
    Seta3PullOffSettings {
        velocity: v,
        snapshots: FIG4_DISPLACEMENTS[1..].to_vec(),
        end_displacement: FIGURE_END,
        ..Seta3PullOffSettings::default()
    }
}

/// The spatula law of the seta figures with its fit: fitted to the committed Fig. 3 curves.
pub fn figure_law_fit() -> anyhow::Result<FigureLaw> {
    FigureLaw::fit(&crate::output::figures_dir().join("fig3"))
}

/// The spatula law of the seta figures ([`figure_law_fit`]'s law, without the polynomial fit
/// that only the captions use).
pub fn figure_law() -> anyhow::Result<SpatulaLaw> {
    crate::studies::accuracy::seta_law(&crate::output::figures_dir().join("fig3"))
}

/// Run the 3-D pull-off at every velocity, in parallel; `progress(i, fraction)` reports run `i`.
pub fn run_all3(
    geometry: &Seta3Geometry,
    law: &SpatulaLaw,
    velocities: &[f64],
    progress: &(dyn Fn(usize, f64) + Sync),
) -> anyhow::Result<Vec<Seta3PullOffResult>> {
    // the slow runs first, so the two cores finish together
    let mut order: Vec<usize> = (0..velocities.len()).collect();
    order.sort_by(|&a, &b| velocities[a].total_cmp(&velocities[b]));
    let mut out: Vec<(usize, Seta3PullOffResult)> = order
        .par_iter()
        .map(|&i| {
            let v = velocities[i];
            run_seta3_pulloff(geometry, law, &settings3(v), &mut |f| progress(i, f))
                .map(|r| (i, r))
                .map_err(|e| anyhow::anyhow!("3-D seta pull-off at v = {v} m/s failed: {e}"))
        })
        .collect::<anyhow::Result<_>>()?;
    out.sort_by_key(|(i, _)| *i);
    Ok(out.into_iter().map(|(_, r)| r).collect())
}

/// The headline numbers of the 3-D seta figure.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Seta3Summary {
    /// omega_1 (stalk top clamped, tips free) [rad/s] (calibration target 2.29e5).
    pub omega1_rad_s: f64,
    /// c_s = 2 zeta / omega_1 \[s\].
    pub c_s_s: f64,
    /// Calibrated stalk diameter \[m\].
    pub stalk_diameter_m: f64,
    /// Model tips and spatulae per tip.
    pub tips: usize,
    /// Spatulae per tip.
    pub group_size: f64,
    /// Lateral and in-plane extent of the tip patch \[m\].
    pub patch_m: [f64; 2],
    /// Quadratic least-squares fit of P_max(v) [N, N s/m, N s^2/m^2].
    pub p_max_quadratic: Vec<f64>,
    /// Per velocity (the planar figure's row type).
    pub runs: Vec<SetaRunRow>,
    /// The energy ledger's closure per velocity, |T + U + D + W_eff - W_sup| / W_sup.
    pub ledger_closure: Vec<f64>,
    /// The spatula law on the tips and its fit.
    #[serde(flatten)]
    pub fit: LawFitSummary,
}

/// Reduce the runs (made with `law`'s law).
pub fn summarize3(
    calibration: &Calibration3,
    law: &FigureLaw,
    velocities: &[f64],
    results: &[Seta3PullOffResult],
) -> anyhow::Result<Seta3Summary> {
    let runs = run_rows(
        velocities,
        0.5 * settings3(velocities[0]).ramp_distance,
        results.iter().map(|r| {
            let work = (r.stats.steps, r.stats.rejected, r.stats.iterations);
            (&r.curve, &r.analysis, work)
        }),
    );
    let v: Vec<f64> = runs.iter().map(|r| r.v_m_s).collect();
    let p: Vec<f64> = runs.iter().map(|r| r.p_max_n).collect();
    let seta = calibration.geometry.build()?;
    let tips: Vec<_> = seta
        .tip_nodes
        .iter()
        .map(|&i| seta.model.reference.x[i])
        .collect();
    let extent = |c: usize| {
        let (lo, hi) = tips.iter().fold((f64::MAX, f64::MIN), |(lo, hi), x| {
            (lo.min(x[c]), hi.max(x[c]))
        });
        hi - lo
    };
    let r0 = &results[0];
    Ok(Seta3Summary {
        omega1_rad_s: r0.omega1,
        c_s_s: r0.c_s,
        stalk_diameter_m: calibration.geometry.tree.stalk_diameter,
        tips: r0.tips,
        group_size: r0.group_size,
        patch_m: [extent(2), extent(0)],
        p_max_quadratic: crate::spatula::polyfit(&v, &p, 2),
        runs,
        ledger_closure: results
            .iter()
            .map(|r| r.ledger.balance().abs() / r.ledger.support_work)
            .collect(),
        fit: law.summary(),
    })
}

#[derive(serde::Serialize)]
struct Resolved3<'a> {
    geometry: &'a Seta3Geometry,
    calibration_target_rad_s: f64,
    calibration_history: &'a [(f64, f64)],
    law_data: &'a str,
    settings: Seta3PullOffSettings,
    velocities: &'a [f64],
}

/// Write `figures/fig5/`: P_max table, curves, detachments, summary, resolved settings, the law's
/// files, the plot and the caption. `planar` is the planar variant's `pmax.csv` (v, P_max, u at
/// P_max, u_jump), drawn beside; the caption's Fig. 4 numbers come from the run at 0.1 m/s.
pub fn write_fig5_3d(
    dir: &Path,
    calibration: &Calibration3,
    velocities: &[f64],
    results: &[Seta3PullOffResult],
    planar: &[Vec<f64>],
    law: &FigureLaw,
) -> anyhow::Result<Seta3Summary> {
    let s = summarize3(calibration, law, velocities, results)?;
    let curves: Vec<_> = results.iter().map(|r| &r.curve).collect();
    let curve_rows = write_run_tables(dir, &s.runs, velocities, &curves)?;
    let r01 = run_at(velocities, results, 0.1)?;
    write_atomic(
        &dir.join("summary.json"),
        serde_json::to_string_pretty(&s)?.as_bytes(),
    )?;
    write_scene(dir, calibration, velocities)?;
    law.write(dir, &s.fit)?;
    render_p(&dir.join("fig5.svg"), &s, &curve_rows, planar)?;
    let spatula_peak = law.law.peak(0.1, 4000).0;
    write_atomic(
        &dir.join("README.md"),
        caption(&s, r01, planar, spatula_peak).as_bytes(),
    )?;
    Ok(s)
}

/// The run at velocity `v` of `results` (one per velocity).
fn run_at<'a>(
    velocities: &[f64],
    results: &'a [Seta3PullOffResult],
    v: f64,
) -> anyhow::Result<&'a Seta3PullOffResult> {
    velocities
        .iter()
        .position(|&x| x == v)
        .map(|i| &results[i])
        .ok_or_else(|| anyhow::anyhow!("the figure needs the run at {v} m/s"))
}

/// `scene.toml`: the resolved geometry, calibration, law data and settings of the runs.
fn write_scene(dir: &Path, calibration: &Calibration3, velocities: &[f64]) -> anyhow::Result<()> {
    write_atomic(
        &dir.join("scene.toml"),
        toml::to_string(&Resolved3 {
            geometry: &calibration.geometry,
            calibration_target_rad_s: calibration.target,
            calibration_history: &calibration.history,
            law_data: "figures/fig3/curves.csv, figures/fig3/pmax.csv (the fitted spatula law)",
            settings: settings3(0.1),
            velocities,
        })?
        .as_bytes(),
    )
}

/// Write `figures/fig4/` from the run at 0.1 m/s (`r01`, [`settings3`]): `shapes.csv` (node
/// positions per branch at Fig. 4's displacements), `attached.csv`, `scene.toml`, `fig4.svg` (side
/// and front view of each frame), `fig4_zoom.svg` (the tip region at 27 um) and the caption.
pub fn write_fig4_3d(
    dir: &Path,
    calibration: &Calibration3,
    r01: &Seta3PullOffResult,
) -> anyhow::Result<()> {
    let mut shape_rows = Vec::new();
    for snap in &r01.snapshots {
        for (b, pts) in snap.segments.iter().enumerate() {
            for p in pts {
                shape_rows.push(vec![snap.u, b as f64, p[0], p[1], p[2]]);
            }
        }
    }
    write_atomic(
        &dir.join("shapes.csv"),
        csv_text(&["u_m", "branch", "x_m", "y_m", "z_m"], &shape_rows).as_bytes(),
    )?;
    let att: Vec<Vec<f64>> = r01
        .snapshots
        .iter()
        .map(|x| {
            std::iter::once(x.u)
                .chain(x.attached.iter().map(|&a| if a { 1.0 } else { 0.0 }))
                .collect()
        })
        .collect();
    let header: Vec<String> = std::iter::once("u_m".to_string())
        .chain((0..r01.tips).map(|i| format!("tip{i}_attached")))
        .collect();
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    write_atomic(
        &dir.join("attached.csv"),
        csv_text(&header, &att).as_bytes(),
    )?;
    write_scene(dir, calibration, &[0.1])?;
    let seta = calibration.geometry.build()?;
    let parent: Vec<Option<usize>> = seta.branches.iter().map(|b| b.parent).collect();
    render_shapes(dir, r01, &parent)?;
    write_atomic(&dir.join("README.md"), fig4_caption(r01).as_bytes())?;
    Ok(())
}

/// Tips attached per Fig. 4 frame of run `r`: "0 um: 16, 16 um: 8, ...".
fn attached_per_frame(r: &Seta3PullOffResult) -> String {
    r.snapshots
        .iter()
        .map(|x| {
            format!(
                "{:.0} um: {}",
                x.u * 1e6,
                x.attached.iter().filter(|&&a| a).count()
            )
        })
        .collect::<Vec<_>>()
        .join(", ")
}

fn fig4_caption(r: &Seta3PullOffResult) -> String {
    let a = &r.analysis;
    format!(
        "# Figure 4: pull-off of a gecko seta, v = 0.1 m/s (the tree branching in 3-D)\n\n\
         Regenerate: `cargo run --release -p reproduce --bin fig4` (after `fig3`; about 1 min). The run at 0.1 m/s of\n\
         `figures/fig5` (the same tree, law and settings; its caption gives the geometry, the two declared targets and\n\
         the predictions). `shapes.csv` holds the deformed centreline (node positions x, y, z per branch; branch 0 is the\n\
         stalk) at u = 0, 16, 22, 25, 27 and 30 um, the paper's displacements; `attached.csv` which tips still adhere in\n\
         each frame. `fig4.svg` draws each frame in two projections: the side view (x, y), the plane of the stalk, and\n\
         the front view (z, y), across it; the substrate is the line y = 0. `fig4_zoom.svg` enlarges the tip region at\n\
         27 um in both views, as the paper does. The planar tree's frames are the variant `figures/fig4/planar`.\n\n\
         Here the first tip lets go at u = {:.2} um, P_max = {:.3} uN at u = {:.2} um, and the last tip at u = {:.2} um\n\
         (the declared target of the stalk inclination: {:.1} um within {:.1} um, `figures/fig5/identify.md`). The\n\
         paper's seta is still attached at 27 um and off in the 30 um frame. Tips attached per frame (a prediction;\n\
         weak evidence, since the last release is the target): {}.\n",
        a.u_first_detach * 1e6,
        a.p_max * 1e6,
        a.u_at_p_max * 1e6,
        a.u_jump * 1e6,
        U_JUMP_TARGET * 1e6,
        U_JUMP_TOL * 1e6,
        attached_per_frame(r)
    )
}

/// a) P(u) per velocity, b) P_max(v) of the 3-D and the planar tree with the 3-D quadratic fit.
fn render_p(
    path: &Path,
    s: &Seta3Summary,
    curve_rows: &[Vec<f64>],
    planar: &[Vec<f64>],
) -> anyhow::Result<()> {
    let a = p_u_chart("a. 3-D seta pull-off force P(u)", &s.runs, curve_rows);
    let b = Chart {
        title: "b. maximum pull-off force".into(),
        x_label: "v [m/s]".into(),
        y_label: "P_max [uN]".into(),
        series: vec![
            Series::markers(
                "3-D tree",
                s.runs.iter().map(|r| (r.v_m_s, r.p_max_n * 1e6)).collect(),
            ),
            quadratic_series("3-D quadratic fit", &s.p_max_quadratic),
            Series::markers(
                "planar tree (fig5/planar)",
                planar.iter().map(|r| (r[0], r[1] * 1e6)).collect(),
            ),
        ],
        ..Chart::default()
    };
    write_svg_atomic(path, |p| write_svg(p, &[a, b], 620, 440))
}

/// Fig. 4 in 3-D: per displacement, the side view (x, y) and the front view (z, y)
/// (`fig4.svg`), and the tip region at 27 um in both views (`fig4_zoom.svg`).
fn render_shapes(
    dir: &Path,
    r: &Seta3PullOffResult,
    parent: &[Option<usize>],
) -> anyhow::Result<()> {
    let ground = |x0: f64, x1: f64| Series::line("", vec![(x0, 0.0), (x1, 0.0)]);
    let mut panels = Vec::new();
    let mut zoom = Vec::new();
    for snap in &r.snapshots {
        let side: Vec<Vec<[f64; 2]>> = snap
            .segments
            .iter()
            .map(|b| b.iter().map(|p| [p[0], p[1]]).collect())
            .collect();
        let front: Vec<Vec<[f64; 2]>> = snap
            .segments
            .iter()
            .map(|b| b.iter().map(|p| [p[2], p[1]]).collect())
            .collect();
        let attached = snap.attached.iter().filter(|&&a| a).count();
        if (snap.u - 27e-6).abs() < 1e-9 {
            for (view, pts, x) in [("side", &side, "x"), ("front", &front, "z")] {
                let (points, x0, x1) = tip_region(&tree_polyline(pts, parent, 1e6));
                zoom.push(Chart {
                    title: format!(
                        "u = {:.0} um, {view}, tip region enlarged ({attached} tips on)",
                        snap.u * 1e6
                    ),
                    x_label: format!("{x} [um]"),
                    y_label: "y [um]".into(),
                    series: vec![Series::markers("nodes", points), ground(x0, x1)],
                    equal_aspect: true,
                });
            }
        }
        panels.push(Chart {
            title: format!("u = {:.0} um, side ({attached} tips on)", snap.u * 1e6),
            x_label: "x [um]".into(),
            y_label: "y [um]".into(),
            series: vec![
                Series::line("", tree_polyline(&side, parent, 1e6)),
                ground(-5.0, 75.0),
            ],
            equal_aspect: true,
        });
        panels.push(Chart {
            title: format!("u = {:.0} um, front", snap.u * 1e6),
            x_label: "z [um]".into(),
            y_label: "y [um]".into(),
            series: vec![
                Series::line("", tree_polyline(&front, parent, 1e6)),
                ground(-10.0, 10.0),
            ],
            equal_aspect: true,
        });
    }
    write_svg_atomic(&dir.join("fig4.svg"), |p| write_svg(p, &panels, 380, 420))?;
    if !zoom.is_empty() {
        write_svg_atomic(&dir.join("fig4_zoom.svg"), |p| {
            write_svg(p, &zoom, 520, 420)
        })?;
    }
    Ok(())
}

fn caption(
    s: &Seta3Summary,
    r01: &Seta3PullOffResult,
    planar: &[Vec<f64>],
    spatula_peak: f64,
) -> String {
    let mut t = String::new();
    t.push_str("# Figure 5: seta pull-off forces (the tree branching in 3-D)\n\n");
    t.push_str(
        "Regenerate: `cargo run --release -p reproduce --bin fig5` (after `fig3`, whose curves give the spatula\n\
         law; about 1.5 min on 2 cores; `-- --identify` reruns the identification of the stalk inclination,\n\
         `identify.md`, about 3 min; `-- --planar` the planar tree variant, `planar/`). Files: `pmax.csv` (v,\n\
         P_max, u at P_max, u_jump = pull displacement when the last tip lets go), `curves.csv` (every step: v, t,\n\
         u, P, sum of the tip forces, tips attached), `detachments.csv` (each tip's release: v, tip, node, t, u, the\n\
         tip's normal displacement and rate), `summary.json` (with the law), `scene.toml` (resolved geometry,\n\
         calibration and settings), `fig5.svg` (a: P(u) per velocity; b: P_max(v) with the planar tree's beside).\n\
         The spatula law: `law_fit.csv` (residuals per velocity, with the global polynomial's beside),\n\
         `law_curves.csv` (data, law and polynomial on a 1 nm grid), `law_fit.svg` (a: data, b: law, c: law minus\n\
         data). Fig. 4 (the frames of the run at 0.1 m/s) is `figures/fig4`.\n\n",
    );
    let _ = write!(
        t,
        "## The seta\n\n\
         The planar variant's tree (`planar/`: the same lengths, diameter ratio, fan half-angles, 16 tips of {:.0} spatulae)\n\
         at the identified stalk inclination of {} deg (the planar tree's: 60 deg, chosen), with its fans alternating\n\
         in plane and sideways (`cgcm::seta::geometry3d`), so the tips stand on a\n\
         {:.1} um x {:.1} um patch (across x along the stalk's plane); 3-D geometrically exact rods\n\
         (`cgcm::rod3d`), the paper's Rayleigh damping C = c_s K_el,0, Newmark with gamma = 0.6 (module docs of\n\
         `cgcm::seta::pulloff3d`). The same pull-off protocol, law and tip rule as the planar variant.\n\n",
        s.group_size,
        IDENTIFIED_INCLINATION_DEG,
        s.patch_m[0] * 1e6,
        s.patch_m[1] * 1e6
    );
    let _ = writeln!(
        t,
        "**Declared targets** (two, `docs/physics.md` Sec. 6): omega_1 = {:.5e} rad/s with the stalk top clamped and\n\
         the tips free (paper: 2.29e5 rad/s), met by the stalk diameter d_0 = {:.4} um; c_s = 2 (0.05) / omega_1 =\n\
         {:.4} us (paper: 0.437 us); and u_jump(0.1 m/s) = {:.1} um (the middle of the paper's Fig. 4, attached at\n\
         27 um and off at 30 um), met to {:.1} um by the stalk inclination ({} deg, searched in {:?} deg, `identify.md`).\n\
         Everything else below is a **prediction**: P_max and its growth with v, u_jump at the other six velocities,\n\
         the first release, the ramp hump, the tips attached per Fig. 4 frame.\n",
        s.omega1_rad_s,
        s.stalk_diameter_m * 1e6,
        s.c_s_s * 1e6,
        U_JUMP_TARGET * 1e6,
        U_JUMP_TOL * 1e6,
        IDENTIFIED_INCLINATION_DEG,
        INCLINATION_BRACKET_DEG,
    );
    t.push_str(
        "| v [m/s] | P_max 3-D [uN] | P_max planar [uN] | u at P_max 3-D [um] | first tip off [um] | u_jump 3-D [um] | u_jump planar [um] | ramp hump [uN] | steps | Newton |\n\
         |---|---|---|---|---|---|---|---|---|---|\n",
    );
    for (i, r) in s.runs.iter().enumerate() {
        let p = planar.get(i);
        let _ = writeln!(
            t,
            "| {} | {:.3} | {} | {:.2} | {:.2} | {:.2} | {} | {:.3} | {} | {} |",
            r.v_m_s,
            r.p_max_n * 1e6,
            p.map_or("-".into(), |p| format!("{:.3}", p[1] * 1e6)),
            r.u_at_p_max_m * 1e6,
            r.u_first_detach_m * 1e6,
            r.u_jump_m * 1e6,
            p.map_or("-".into(), |p| format!("{:.2}", p[3] * 1e6)),
            r.ramp_excess_n * 1e6,
            r.steps,
            r.newton_iterations
        );
    }
    let q = &s.p_max_quadratic;
    let a = &r01.analysis;
    let peak_sample = r01
        .curve
        .samples
        .iter()
        .max_by(|x, y| x.p.total_cmp(&y.p))
        .expect("samples");
    let at_peak = peak_sample.attached;
    // secant compliance [m/N] with every tip attached (the last sample before the first release)
    // and the all-spatulae capacity [N]
    let before_first = r01
        .curve
        .samples
        .iter()
        .take_while(|x| x.attached == s.tips)
        .last()
        .expect("samples");
    let compliance = before_first.u / before_first.p;
    let capacity = s.group_size * s.tips as f64 * spatula_peak;
    let miss = |u: f64| {
        if u < 27e-6 {
            format!(
                "{:.1} um ({:.0} %) short of the paper's 27 um",
                (27e-6 - u) * 1e6,
                100.0 * (27e-6 - u) / 27e-6
            )
        } else if u > 30e-6 {
            format!("{:.1} um past the paper's 30 um", (u - 30e-6) * 1e6)
        } else {
            "within the paper's 27-30 um".into()
        }
    };
    // where P_max does not grow, by how much (against the figure's resolution)
    let dips: Vec<String> = s
        .runs
        .windows(2)
        .filter(|w| w[1].p_max_n <= w[0].p_max_n)
        .map(|w| {
            format!(
                "from {} to {} m/s ({:+.3} %)",
                w[0].v_m_s,
                w[1].v_m_s,
                100.0 * (w[1].p_max_n / w[0].p_max_n - 1.0)
            )
        })
        .collect();
    let growth = if dips.is_empty() {
        "increasing with v".to_string()
    } else {
        format!(
            "increasing with v except {}: a fall within the {:.1} % to which the slow pulls' P_max is \
             resolved (round-off decides which tips of the last group let go first; \
             `reproduce::seta3d::PMAX_RESOLUTION` gives the measurement), so flat there, not falling",
            dips.join(", "),
            100.0 * PMAX_RESOLUTION
        )
    };
    let _ = write!(
        t,
        "\nQuadratic fit: P_max = {:.4} uN + {:.4} uN/(m/s) v + {:.4} uN/(m/s)^2 v^2. Energy ledger closure\n\
         |T + U + D + W_eff - W_sup| / W_sup per velocity: {}.\n\n\
         ## Against the paper (predictions)\n\n\
         - Jump-off at 0.1 m/s (the target): the last tip lets go at u = {:.2} um, {}; the planar tree's at {:.2} um.\n\
           Tips attached per Fig. 4 frame (prediction; the paper's frames show the seta attached at 27 um and off at\n\
           30 um): {}.\n\
         - P_max: {:.3}-{:.3} uN over 0.01-1 m/s, {}, below the 40 uN of Autumn et al. (2000) as in the paper.\n\
         - Load sharing at 0.1 m/s: the first tip lets go at u = {:.2} um; all {:.0} spatulae at their peak at once\n\
           (the law's {:.2} nN at 0.1 m/s) would carry {:.2} uN, and P_max reaches {:.0} % of that.\n\
         - Compliance and load sharing, in numbers: at P_max {} of 16 tips adhere. Just before the first release, with\n\
           every tip attached, the tree's secant compliance is u / P = {:.2} um/uN (the same 3-D tree at the planar\n\
           tree's 60 deg, in that figure's caption at commit 639a434: 4.85 um/uN, the last tip off at\n\
           11.7 um; the flatter stalk bends more under the vertical pull at the same omega_1); all spatulae peaking together ({:.2} uN) would, at that compliance, hold to about {:.1} um. The\n\
           tips let go in groups (each lateral pair of branches and its mirror image load alike, `detachments.csv`),\n\
           and each release unloads the tree, so the remaining tips carry the pull further. The geometry (Sauer 2009)\n\
           is the open input: the branching planes and fan angles are chosen, the inclination identified (provenance\n\
           in `cgcm::seta::geometry3d`, `cgcm::seta::geometry` and `identify.md`).\n\
         - Tip releases are located in time to 0.01 nm of pull (the step that passes a tip's jump-off is\n\
           bisected), so each tip lets go at the law's u_jump (`detachments.csv`); the convergence study at\n\
           0.1 m/s (`figures/accuracy/seta3d_convergence.md`, `accuracy -- --seta3d`) measures how far the figure's\n\
           20 nm steps and mesh are from converged.\n",
        q[0] * 1e6,
        q[1] * 1e6,
        q[2] * 1e6,
        s.ledger_closure
            .iter()
            .map(|c| format!("{c:.1e}"))
            .collect::<Vec<_>>()
            .join(", "),
        a.u_jump * 1e6,
        miss(a.u_jump),
        planar.get(3).map_or(f64::NAN, |p| p[3] * 1e6),
        attached_per_frame(r01),
        s.runs.first().map_or(f64::NAN, |r| r.p_max_n * 1e6),
        s.runs.last().map_or(f64::NAN, |r| r.p_max_n * 1e6),
        growth,
        a.u_first_detach * 1e6,
        s.group_size * s.tips as f64,
        spatula_peak * 1e9,
        s.group_size * s.tips as f64 * spatula_peak * 1e6,
        100.0 * a.p_max / (s.group_size * s.tips as f64 * spatula_peak),
        at_peak,
        compliance, // m/N is um/uN
        capacity * 1e6,
        compliance * capacity * 1e6,
    );
    t.push('\n');
    t.push_str(&law_caption(&s.fit));
    t
}

/// The planar variant's committed P_max table (`figures/fig5/planar/pmax.csv`).
pub fn planar_pmax() -> Vec<Vec<f64>> {
    read_numeric_csv(&crate::output::figures_dir().join("fig5/planar/pmax.csv"))
}

/// Fig. 5: run every velocity (the slow first), write `dir` (`figures/fig5`) and return the
/// summary.
pub fn regenerate_fig5(
    dir: &Path,
    progress: &(dyn Fn(usize, f64) + Sync),
) -> anyhow::Result<Seta3Summary> {
    // the planar variant's table first: the comparison panel needs it, and a missing file should
    // stop the command before its runs, not after
    let planar_path = crate::output::figures_dir().join("fig5/planar/pmax.csv");
    anyhow::ensure!(
        planar_path.is_file(),
        "{} is missing: run `cargo run --release -p reproduce --bin fig5 -- --planar` first \
         (the comparison panel draws the planar variant's P_max)",
        planar_path.display()
    );
    let planar = planar_pmax();
    let law = figure_law_fit()?;
    let calibration = calibrated_geometry3()?;
    let results = run_all3(&calibration.geometry, &law.law, &VELOCITIES, progress)?;
    write_fig5_3d(dir, &calibration, &VELOCITIES, &results, &planar, &law)
}

/// Fig. 4: the run at 0.1 m/s, written to `dir` (`figures/fig4`); returns it.
pub fn regenerate_fig4(
    dir: &Path,
    progress: &mut dyn FnMut(f64),
) -> anyhow::Result<Seta3PullOffResult> {
    let law = figure_law()?;
    let calibration = calibrated_geometry3()?;
    let r = run_seta3_pulloff(&calibration.geometry, &law, &settings3(0.1), progress)
        .map_err(|e| anyhow::anyhow!("3-D seta pull-off at 0.1 m/s failed: {e}"))?;
    write_fig4_3d(dir, &calibration, &r)?;
    Ok(r)
}

/// Pull displacement at which the convergence study's runs end \[m\]: past the last release at
/// 0.1 m/s (28.3 um), short of the figure's 50 um of ringing, which does not enter P_max or
/// u_jump.
pub const STUDY_END: f64 = 32e-6;

/// The convergence study's runs at 0.1 m/s: (mesh factor, pull step \[nm\]). The figure's run
/// (mesh x 1, 20 nm), the step halved twice, and the mesh doubled (stalk and branch elements x 2)
/// at 20 and 10 nm; the reference is the finest mesh at its finest step (mesh x 2, 10 nm). The
/// run at mesh x 2 and 5 nm was left out: on 2026-12-24 it had not finished after 30 min on one
/// core, where the four runs at mesh x 1 and mesh x 2 at 10 nm took about 11 min together.
pub const CONVERGENCE_CASES: [(usize, f64); 5] =
    [(1, 20.0), (1, 10.0), (1, 5.0), (2, 20.0), (2, 10.0)];

/// One run of the convergence study.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct ConvergenceRow {
    /// Stalk and branch elements relative to the figure's mesh.
    pub mesh_factor: usize,
    /// Pull displacement per step \[nm\].
    pub step_nm: f64,
    /// omega_1 of this mesh (the figure's stalk diameter kept) \[rad/s\].
    pub omega1_rad_s: f64,
    /// P_max \[N\].
    pub p_max_n: f64,
    /// Pull displacement at P_max \[m\].
    pub u_at_p_max_m: f64,
    /// First tip off \[m\].
    pub u_first_detach_m: f64,
    /// Last tip off \[m\].
    pub u_jump_m: f64,
    /// Accepted steps.
    pub steps: usize,
    /// Attempts rejected while locating releases.
    pub event_rejected: usize,
    /// Newton iterations.
    pub newton_iterations: usize,
    /// Wall time of the run \[s\] (the runs share the cores).
    pub wall_s: f64,
}

/// The convergence study of the 3-D seta (`accuracy -- --seta3d`): the figure's calibrated tree
/// (its stalk diameter kept when the mesh is refined), law and settings ([`settings3`], whose Fig. 4
/// snapshots also end steps) at velocity `v`, run to [`STUDY_END`] for each (mesh factor, step)
/// of `cases`, the costliest first, in parallel. The figure's own run (mesh x 1, 20 nm) is the
/// same run to that point.
pub fn convergence_study(v: f64, cases: &[(usize, f64)]) -> anyhow::Result<Vec<ConvergenceRow>> {
    let law = figure_law()?;
    let calibration = calibrated_geometry3()?;
    let mut order: Vec<usize> = (0..cases.len()).collect();
    order.sort_by(|&a, &b| {
        let cost = |(m, step): (usize, f64)| m as f64 / step;
        cost(cases[b]).total_cmp(&cost(cases[a]))
    });
    let mut rows: Vec<(usize, ConvergenceRow)> = order
        .par_iter()
        .map(|&i| {
            let (mesh, step) = cases[i];
            let mut geometry = calibration.geometry.clone();
            geometry.tree.stalk_elements *= mesh;
            geometry.tree.branch_elements *= mesh;
            // the figure's settings (its Fig. 4 snapshots end steps too), to the study's end
            let settings = Seta3PullOffSettings {
                end_displacement: STUDY_END,
                max_displacement_step: step * 1e-9,
                ..settings3(v)
            };
            let t = std::time::Instant::now();
            let r = run_seta3_pulloff(&geometry, &law, &settings, &mut |_| {}).map_err(|e| {
                anyhow::anyhow!("3-D seta at {v} m/s, mesh x {mesh}, step {step} nm failed: {e}")
            })?;
            eprintln!(
                "  mesh x {mesh}, {step} nm: P_max = {:.5} uN, u_jump = {:.4} um ({} steps, {:.0} s)",
                r.analysis.p_max * 1e6,
                r.analysis.u_jump * 1e6,
                r.stats.steps,
                t.elapsed().as_secs_f64()
            );
            Ok((
                i,
                ConvergenceRow {
                    mesh_factor: mesh,
                    step_nm: step,
                    omega1_rad_s: r.omega1,
                    p_max_n: r.analysis.p_max,
                    u_at_p_max_m: r.analysis.u_at_p_max,
                    u_first_detach_m: r.analysis.u_first_detach,
                    u_jump_m: r.analysis.u_jump,
                    steps: r.stats.steps,
                    event_rejected: r.stats.event_rejected,
                    newton_iterations: r.stats.iterations,
                    wall_s: t.elapsed().as_secs_f64(),
                },
            ))
        })
        .collect::<anyhow::Result<_>>()?;
    rows.sort_by_key(|(i, _)| *i);
    Ok(rows.into_iter().map(|(_, r)| r).collect())
}

/// The reference of the convergence study: the finest mesh, then the finest step.
pub fn convergence_reference(rows: &[ConvergenceRow]) -> Option<&ConvergenceRow> {
    rows.iter().max_by(|a, b| {
        a.mesh_factor
            .cmp(&b.mesh_factor)
            .then(b.step_nm.total_cmp(&a.step_nm))
    })
}

/// Write the convergence study at `v` into `dir` (`figures/accuracy`): `seta3d_convergence.csv`
/// and `seta3d_convergence.md` (differences against [`convergence_reference`]).
pub fn write_convergence(dir: &Path, v: f64, rows: &[ConvergenceRow]) -> anyhow::Result<()> {
    let mut csv = csv::Writer::from_writer(Vec::new());
    for r in rows {
        csv.serialize(r)?;
    }
    write_atomic(&dir.join("seta3d_convergence.csv"), &csv.into_inner()?)?;
    let reference = convergence_reference(rows).ok_or_else(|| anyhow::anyhow!("no runs"))?;
    let spread = |f: &dyn Fn(&ConvergenceRow) -> f64| {
        let (lo, hi) = rows.iter().fold((f64::MAX, f64::MIN), |(lo, hi), r| {
            (lo.min(f(r)), hi.max(f(r)))
        });
        hi / lo - 1.0
    };
    let mut md = String::new();
    writeln!(
        md,
        "# 3-D seta: convergence of P_max and u_jump in mesh and time step at {v} m/s\n\n\
         `cargo run --release -p reproduce --bin accuracy -- --seta3d --no-spatula --no-seta` (data: \
         `seta3d_convergence.csv`; about 4 min on 2 cores). The tree, law and settings of `figures/fig5` \
         (the figure's run is mesh x 1 at 20 nm), runs to {:.0} um (past the last release); the \
         refined meshes keep the figure's stalk diameter, so their omega_1 moves with the mesh (column). \
         Tip releases are located to 0.01 nm of pull. Differences against the reference, the finest \
         mesh at the finest step (mesh x {}, {} nm).\n",
        STUDY_END * 1e6,
        reference.mesh_factor,
        reference.step_nm
    )?;
    writeln!(
        md,
        "| mesh | step [nm] | omega_1 [rad/s] | P_max [uN] | at u [um] | P_max diff | first tip off [um] | u_jump [um] | u_jump diff | steps | bisection attempts | Newton | wall [s] |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    )?;
    for r in rows {
        writeln!(
            md,
            "| x {} | {} | {:.5e} | {:.5} | {:.3} | {:.2e} | {:.3} | {:.4} | {:.2e} | {} | {} | {} | {:.0} |",
            r.mesh_factor,
            r.step_nm,
            r.omega1_rad_s,
            r.p_max_n * 1e6,
            r.u_at_p_max_m * 1e6,
            (r.p_max_n / reference.p_max_n - 1.0).abs(),
            r.u_first_detach_m * 1e6,
            r.u_jump_m * 1e6,
            (r.u_jump_m / reference.u_jump_m - 1.0).abs(),
            r.steps,
            r.event_rejected,
            r.newton_iterations,
            r.wall_s
        )?;
    }
    writeln!(
        md,
        "\nOver all {} runs P_max spreads by {:.3} % and u_jump by {:.3} % (largest over smallest, minus \
         one); the issue's bar for the seta's P_max at 0.1 m/s is 0.5 %. The differences need not fall \
         monotonically: P_max is the force just before a group of tips lets go, and which tip of a mirror \
         pair goes first is decided by round-off (`reproduce::seta3d::PMAX_RESOLUTION`), so this is a \
         spread, not a convergence rate.",
        rows.len(),
        100.0 * spread(&|r| r.p_max_n),
        100.0 * spread(&|r| r.u_jump_m)
    )?;
    write_atomic(&dir.join("seta3d_convergence.md"), md.as_bytes())?;
    Ok(())
}

/// The 3-D seta's second declared target (`docs/physics.md` Sec. 6): the pull displacement at
/// which the last tip lets go at 0.1 m/s, 28.5 um, the middle of the paper's Fig. 4 ("attached at
/// 27 um", the enlargement, and off in the 30 um frame).
pub const U_JUMP_TARGET: f64 = 28.5e-6;

/// Tolerance of the identification on u_jump \[m\]: 0.3 um (about 1 %).
pub const U_JUMP_TOL: f64 = 0.3e-6;

/// The bracket searched for the stalk inclination \[deg\]: the lower half of the literature's
/// 30-60 deg (`docs/physics.md` Sec. 6); at 45 deg the last tip let go at 22.5 um, at 60 deg (the
/// planar reference) at 11.7 um, so the target lies below 45 deg.
pub const INCLINATION_BRACKET_DEG: [f64; 2] = [30.0, 45.0];

/// The stalk inclination identified by [`identify_inclination`] (`fig5 -- --identify`,
/// `figures/fig5/identify.md`) \[deg\]: the figure's geometry.
pub const IDENTIFIED_INCLINATION_DEG: f64 = 38.23;

/// One trial of the identification: the reference tree at `inclination_deg`, its stalk
/// recalibrated to omega_1, pulled at 0.1 m/s.
#[derive(Debug, Clone, serde::Serialize)]
pub struct InclinationTrial {
    /// Stalk inclination to the substrate \[deg\].
    pub inclination_deg: f64,
    /// Stalk diameter calibrated to omega_1 \[m\].
    pub stalk_diameter_m: f64,
    /// P_max at 0.1 m/s \[N\].
    pub p_max_n: f64,
    /// First tip off \[m\].
    pub u_first_detach_m: f64,
    /// Last tip off \[m\] (NaN if a tip was still attached at the run's end).
    pub u_jump_m: f64,
    /// Tips off by the run's end.
    pub detached: usize,
    /// Wall time \[s\] (two trials share the cores).
    pub wall_s: f64,
}

/// The reference 3-D tree at stalk inclination `inclination_deg`, its stalk diameter calibrated
/// to omega_1 = 2.29e5 rad/s (stalk top clamped, tips free).
pub fn calibrated_at(inclination_deg: f64) -> anyhow::Result<Calibration3> {
    let mut g = Seta3Geometry::reference();
    g.tree.inclination = inclination_deg.to_radians();
    calibrated(&g)
}

/// `geometry` with its stalk diameter calibrated to omega_1 = 2.29e5 rad/s (stalk top clamped,
/// tips free) to [`CALIBRATION_TOL`].
pub fn calibrated(geometry: &Seta3Geometry) -> anyhow::Result<Calibration3> {
    Ok(calibrate_stalk_diameter3(
        geometry,
        OMEGA1_PAPER,
        TipSupport::Free,
        CALIBRATION_TOL,
    )?)
}

fn inclination_trial(law: &SpatulaLaw, inclination_deg: f64) -> anyhow::Result<InclinationTrial> {
    let t = std::time::Instant::now();
    let cal = calibrated_at(inclination_deg)?;
    let r = run_seta3_pulloff(&cal.geometry, law, &settings3(0.1), &mut |_| {})
        .map_err(|e| anyhow::anyhow!("3-D seta at {inclination_deg} deg failed: {e}"))?;
    Ok(InclinationTrial {
        inclination_deg,
        stalk_diameter_m: cal.geometry.tree.stalk_diameter,
        p_max_n: r.analysis.p_max,
        u_first_detach_m: r.analysis.u_first_detach,
        u_jump_m: r.analysis.u_jump,
        detached: r.analysis.detached,
        wall_s: t.elapsed().as_secs_f64(),
    })
}

/// Identify the stalk inclination (the 3-D seta's one free input besides the calibrated stalk
/// diameter) so that u_jump(0.1 m/s) = [`U_JUMP_TARGET`] within [`U_JUMP_TOL`]: a bracketed search
/// on [`INCLINATION_BRACKET_DEG`] that evaluates two inclinations per round on the two cores (the
/// regula-falsi point and the bracket's midpoint, each rounded to 0.01 deg) and keeps the tightest
/// bracket. u_jump falls as the stalk steepens (a steeper stalk is stiffer against the vertical
/// pull); a tip still attached at the run's end counts as above the target. Returns every trial in
/// order and the index of the best.
pub fn identify_inclination(law: &SpatulaLaw) -> anyhow::Result<(Vec<InclinationTrial>, usize)> {
    let miss = |t: &InclinationTrial| {
        if t.u_jump_m.is_finite() {
            t.u_jump_m - U_JUMP_TARGET
        } else {
            f64::INFINITY
        }
    };
    let round = |x: f64| (x * 100.0).round() / 100.0;
    let mut trials: Vec<InclinationTrial> = INCLINATION_BRACKET_DEG
        .par_iter()
        .map(|&p| inclination_trial(law, p))
        .collect::<anyhow::Result<_>>()?;
    let (mut lo, mut hi) = (trials[0].clone(), trials[1].clone());
    if !(miss(&lo) > 0.0 && miss(&hi) < 0.0) {
        anyhow::bail!(
            "the target u_jump = {:.1} um is not bracketed by {:?} deg: u_jump = {:.2} and {:.2} um",
            U_JUMP_TARGET * 1e6,
            INCLINATION_BRACKET_DEG,
            lo.u_jump_m * 1e6,
            hi.u_jump_m * 1e6
        );
    }
    for _ in 0..8 {
        let best = trials
            .iter()
            .map(|t| miss(t).abs())
            .fold(f64::INFINITY, f64::min);
        if best < U_JUMP_TOL || hi.inclination_deg - lo.inclination_deg < 0.03 {
            break;
        }
        let mid = round(0.5 * (lo.inclination_deg + hi.inclination_deg));
        let (fl, fh) = (miss(&lo), miss(&hi));
        let secant = if fl.is_finite() {
            round(hi.inclination_deg - fh * (hi.inclination_deg - lo.inclination_deg) / (fh - fl))
        } else {
            round(0.5 * (mid + hi.inclination_deg))
        };
        let mut points = vec![mid];
        if (secant - mid).abs() >= 0.01
            && secant > lo.inclination_deg
            && secant < hi.inclination_deg
        {
            points.push(secant);
        }
        let new: Vec<InclinationTrial> = points
            .par_iter()
            .map(|&p| inclination_trial(law, p))
            .collect::<anyhow::Result<_>>()?;
        for t in new {
            if t.inclination_deg > lo.inclination_deg && t.inclination_deg < hi.inclination_deg {
                if miss(&t) > 0.0 {
                    lo = t.clone();
                } else {
                    hi = t.clone();
                }
            }
            trials.push(t);
        }
    }
    let best = (0..trials.len())
        .min_by(|&a, &b| miss(&trials[a]).abs().total_cmp(&miss(&trials[b]).abs()))
        .expect("trials");
    Ok((trials, best))
}

/// Run [`identify_inclination`] and write `identify.csv` and `identify.md` into `dir`.
pub fn write_identification(dir: &Path) -> anyhow::Result<InclinationTrial> {
    let law = figure_law()?;
    let (trials, best) = identify_inclination(&law)?;
    let mut csv = csv::Writer::from_writer(Vec::new());
    for t in &trials {
        csv.serialize(t)?;
    }
    write_atomic(&dir.join("identify.csv"), &csv.into_inner()?)?;
    let mut md = String::new();
    writeln!(
        md,
        "# 3-D seta: the stalk inclination identified from u_jump(0.1 m/s)\n\n\
         `cargo run --release -p reproduce --bin fig5 -- --identify` (data: `identify.csv`).\n\n\
         **Declared targets** (`docs/physics.md` Sec. 6, at most two for the seta): omega_1 = 2.29e5 \
         rad/s (paper Sec. 5), met by the stalk diameter at every trial; u_jump(0.1 m/s) = {:.1} um \
         (the middle of the paper's Fig. 4: attached at 27 um, off at 30 um), met by the stalk \
         inclination, searched in {:?} deg (the literature gives 30-60 deg), to {:.1} um. Every \
         other input is the reference tree's (`cgcm::seta::geometry3d`), and every other number of \
         the figure is a prediction.\n",
        U_JUMP_TARGET * 1e6,
        INCLINATION_BRACKET_DEG,
        U_JUMP_TOL * 1e6
    )?;
    writeln!(
        md,
        "| trial | inclination [deg] | d_0 [um] | P_max [uN] | first tip off [um] | u_jump [um] | tips off | wall [s] |\n|---|---|---|---|---|---|---|---|"
    )?;
    for (i, t) in trials.iter().enumerate() {
        writeln!(
            md,
            "| {}{} | {} | {:.4} | {:.4} | {:.2} | {:.2} | {} | {:.0} |",
            i + 1,
            if i == best { " (identified)" } else { "" },
            t.inclination_deg,
            t.stalk_diameter_m * 1e6,
            t.p_max_n * 1e6,
            t.u_first_detach_m * 1e6,
            t.u_jump_m * 1e6,
            t.detached,
            t.wall_s
        )?;
    }
    write_atomic(&dir.join("identify.md"), md.as_bytes())?;
    Ok(trials[best].clone())
}
