//! The 3-D seta's Fig. 4 and Fig. 5 (`figures/seta3d`): the reference tree branching in 3-D
//! (`cgcm::seta::geometry3d`), its stalk calibrated to the paper's omega_1, pulled off at the
//! seven velocities with the spatula law fitted to Fig. 3 (the law of `figures/fig5`), beside the
//! planar tree of `figures/fig5`.

use crate::output::{csv_text, read_numeric_csv, write_atomic, write_svg_atomic};
use crate::seta::{
    fit_law, p_u_chart, quadratic_series, read_spatula_curves, run_rows, tree_polyline,
    write_run_tables, SetaRunRow, CALIBRATION_TOL, FIG4_DISPLACEMENTS, VELOCITIES,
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

/// The spatula law of the seta figures: fitted to the committed Fig. 3 curves (as `fig5` does).
pub fn figure_law() -> anyhow::Result<SpatulaLaw> {
    let curves = read_spatula_curves(&crate::output::figures_dir().join("fig3"))?;
    Ok(fit_law(&curves)?.0)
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
}

/// Reduce the runs.
pub fn summarize3(
    calibration: &Calibration3,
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

/// Write `figures/seta3d/`: P_max table, curves, detachments, shapes at Fig. 4's displacements
/// (v = 0.1 m/s), summary, resolved settings, the plots and the caption. `planar` is the planar
/// figure's `pmax.csv` (v, P_max, u at P_max, u_jump), drawn beside.
pub fn write_seta3d(
    dir: &Path,
    calibration: &Calibration3,
    velocities: &[f64],
    results: &[Seta3PullOffResult],
    planar: &[Vec<f64>],
    law: &SpatulaLaw,
) -> anyhow::Result<Seta3Summary> {
    let s = summarize3(calibration, velocities, results)?;
    let curves: Vec<_> = results.iter().map(|r| &r.curve).collect();
    let curve_rows = write_run_tables(dir, &s.runs, velocities, &curves)?;
    // Fig. 4: the run at 0.1 m/s
    let i01 = velocities
        .iter()
        .position(|&v| v == 0.1)
        .ok_or_else(|| anyhow::anyhow!("Fig. 4 needs the run at 0.1 m/s"))?;
    let r01 = &results[i01];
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
    write_atomic(
        &dir.join("summary.json"),
        serde_json::to_string_pretty(&s)?.as_bytes(),
    )?;
    write_atomic(
        &dir.join("scene.toml"),
        toml::to_string(&Resolved3 {
            geometry: &calibration.geometry,
            calibration_target_rad_s: calibration.target,
            calibration_history: &calibration.history,
            law_data: "figures/fig3/curves.csv, figures/fig3/pmax.csv (the fig5 law)",
            settings: settings3(0.1),
            velocities,
        })?
        .as_bytes(),
    )?;
    render_p(&dir.join("fig5_3d.svg"), &s, &curve_rows, planar)?;
    let seta = calibration.geometry.build()?;
    let parent: Vec<Option<usize>> = seta.branches.iter().map(|b| b.parent).collect();
    render_shapes(&dir.join("fig4_3d.svg"), r01, &parent)?;
    let spatula_peak = law.peak(0.1, 4000).0;
    write_atomic(
        &dir.join("README.md"),
        caption(&s, r01, planar, spatula_peak).as_bytes(),
    )?;
    Ok(s)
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
                "planar tree (fig5)",
                planar.iter().map(|r| (r[0], r[1] * 1e6)).collect(),
            ),
        ],
        ..Chart::default()
    };
    write_svg_atomic(path, |p| write_svg(p, &[a, b], 620, 440))
}

/// Fig. 4 in 3-D: per displacement, the side view (x, y) and the front view (z, y).
fn render_shapes(
    path: &Path,
    r: &Seta3PullOffResult,
    parent: &[Option<usize>],
) -> anyhow::Result<()> {
    let ground = |x0: f64, x1: f64| Series::line("", vec![(x0, 0.0), (x1, 0.0)]);
    let mut panels = Vec::new();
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
    write_svg_atomic(path, |p| write_svg(p, &panels, 380, 420))
}

fn caption(
    s: &Seta3Summary,
    r01: &Seta3PullOffResult,
    planar: &[Vec<f64>],
    spatula_peak: f64,
) -> String {
    let mut t = String::new();
    t.push_str("# The 3-D seta: Fig. 4 and Fig. 5 with the tree branching in 3-D\n\n");
    t.push_str(
        "Regenerate: `cargo run --release -p reproduce --bin seta3d` (after `fig3`, whose curves give the spatula\n\
         law; about 5 min on 2 cores; `--identify` reruns the identification of the stalk inclination,\n\
         `identify.md`, about 3 min). Files: `pmax.csv` (v, P_max, u at P_max, u_jump = pull displacement when the\n\
         last tip lets go), `curves.csv` (every step: v, t, u, P, sum of the tip forces, tips attached),\n\
         `detachments.csv`, `shapes.csv` (node positions per branch at u = 0, 16, 22, 25, 27, 30 um for 0.1 m/s),\n\
         `summary.json`, `scene.toml` (resolved geometry, calibration and settings), `fig5_3d.svg` (a: P(u) per\n\
         velocity; b: P_max(v) with the planar tree's beside), `fig4_3d.svg` (side and front views of each frame).\n\n",
    );
    let _ = write!(
        t,
        "The tree of `figures/fig5` (the same lengths, diameter ratio, fan half-angles, 16 tips of {:.0} spatulae)\n\
         at the identified stalk inclination of {} deg (the planar tree's: 60 deg, chosen), with its fans alternating\n\
         in plane and sideways (`cgcm::seta::geometry3d`), so the tips stand on a\n\
         {:.1} um x {:.1} um patch (across x along the stalk's plane); 3-D geometrically exact rods\n\
         (`cgcm::rod3d`), the paper's Rayleigh damping C = c_s K_el,0, Newmark with gamma = 0.6 (module docs of\n\
         `cgcm::seta::pulloff3d`). The same pull-off protocol, law and tip rule as the planar figure.\n\n",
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
    let paper_frames: Vec<String> = r01
        .snapshots
        .iter()
        .map(|x| {
            format!(
                "{:.0} um: {}",
                x.u * 1e6,
                x.attached.iter().filter(|&&a| a).count()
            )
        })
        .collect();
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
           every tip attached, the tree's secant compliance is u / P = {:.2} um/uN (at the planar tree's 60 deg 4.85\n\
           um/uN, and the last tip let go at 11.7 um: the flatter stalk bends more under the vertical pull at the same\n\
           omega_1); all spatulae peaking together ({:.2} uN) would, at that compliance, hold to about {:.1} um. The\n\
           tips let go in groups (each lateral pair of branches and its mirror image load alike, `detachments.csv`),\n\
           and each release unloads the tree, so the remaining tips carry the pull further. The geometry (Sauer 2009)\n\
           is the open input: the branching planes and fan angles are chosen, the inclination identified (provenance\n\
           in `cgcm::seta::geometry3d`, `cgcm::seta::geometry` and `identify.md`).\n\
         - Tip releases are located in time to 0.01 nm of pull (the step that passes a tip's jump-off is\n\
           bisected), so each tip lets go at the law's u_jump (`detachments.csv`); the time-step study at\n\
           0.1 m/s (`step_study.md`, `seta3d --step-study`) measures how far the figure's 20 nm steps are\n\
           from converged.\n",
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
        paper_frames.join(", "),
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
    t
}

/// The planar figure's committed P_max table (`figures/fig5/pmax.csv`).
pub fn planar_pmax() -> Vec<Vec<f64>> {
    read_numeric_csv(&crate::output::figures_dir().join("fig5/pmax.csv"))
}

/// Run every velocity (the slow first), write the folder and return the summary.
pub fn regenerate(
    dir: &Path,
    progress: &(dyn Fn(usize, f64) + Sync),
) -> anyhow::Result<Seta3Summary> {
    let law = figure_law()?;
    let calibration = calibrated_geometry3()?;
    let results = run_all3(&calibration.geometry, &law, &VELOCITIES, progress)?;
    write_seta3d(
        dir,
        &calibration,
        &VELOCITIES,
        &results,
        &planar_pmax(),
        &law,
    )
}

/// Pull displacement at which the step study's runs end \[m\]: past the last release at 0.1 m/s
/// (28.3 um), short of the figure's 50 um of ringing, which does not enter P_max or u_jump.
pub const STEP_STUDY_END: f64 = 32e-6;

/// One run of the step study.
#[derive(Debug, Clone, serde::Serialize)]
pub struct StepStudyRow {
    /// Pull displacement per step \[nm\].
    pub step_nm: f64,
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

/// The time-step study of the 3-D seta (`seta3d --step-study`): the figure's calibrated tree and
/// law at velocity `v`, run to [`STEP_STUDY_END`] with each pull step of `steps_nm` (in parallel);
/// writes `step_study.csv` and `step_study.md` (differences against the finest step) into `dir`.
pub fn step_study(dir: &Path, v: f64, steps_nm: &[f64]) -> anyhow::Result<Vec<StepStudyRow>> {
    let law = figure_law()?;
    let calibration = calibrated_geometry3()?;
    let rows: Vec<StepStudyRow> = steps_nm
        .par_iter()
        .map(|&step| {
            let settings = Seta3PullOffSettings {
                velocity: v,
                end_displacement: STEP_STUDY_END,
                max_displacement_step: step * 1e-9,
                ..Seta3PullOffSettings::default()
            };
            let t = std::time::Instant::now();
            let r = run_seta3_pulloff(&calibration.geometry, &law, &settings, &mut |_| {})
                .map_err(|e| anyhow::anyhow!("3-D seta at {v} m/s, step {step} nm failed: {e}"))?;
            Ok(StepStudyRow {
                step_nm: step,
                p_max_n: r.analysis.p_max,
                u_at_p_max_m: r.analysis.u_at_p_max,
                u_first_detach_m: r.analysis.u_first_detach,
                u_jump_m: r.analysis.u_jump,
                steps: r.stats.steps,
                event_rejected: r.stats.event_rejected,
                newton_iterations: r.stats.iterations,
                wall_s: t.elapsed().as_secs_f64(),
            })
        })
        .collect::<anyhow::Result<_>>()?;
    let mut csv = csv::Writer::from_writer(Vec::new());
    for r in &rows {
        csv.serialize(r)?;
    }
    write_atomic(&dir.join("step_study.csv"), &csv.into_inner()?)?;
    let finest = rows
        .iter()
        .min_by(|a, b| a.step_nm.total_cmp(&b.step_nm))
        .expect("at least one step");
    let mut md = String::new();
    writeln!(
        md,
        "# 3-D seta: time-step study at {v} m/s\n\n`cargo run --release -p reproduce --bin seta3d -- \
         --step-study` (data: `step_study.csv`). The figure's calibrated tree and fitted law, \
         runs to {:.0} um (past the last release), tip releases located to 0.01 nm of pull; \
         differences against the finest step ({} nm).\n",
        STEP_STUDY_END * 1e6,
        finest.step_nm
    )?;
    writeln!(
        md,
        "| step [nm] | P_max [uN] | at u [um] | P_max diff | first tip off [um] | u_jump [um] | u_jump diff | steps | bisection attempts | Newton | wall [s] |\n|---|---|---|---|---|---|---|---|---|---|---|"
    )?;
    for r in &rows {
        writeln!(
            md,
            "| {} | {:.5} | {:.3} | {:.2e} | {:.3} | {:.4} | {:.2e} | {} | {} | {} | {:.0} |",
            r.step_nm,
            r.p_max_n * 1e6,
            r.u_at_p_max_m * 1e6,
            (r.p_max_n / finest.p_max_n - 1.0).abs(),
            r.u_first_detach_m * 1e6,
            r.u_jump_m * 1e6,
            (r.u_jump_m / finest.u_jump_m - 1.0).abs(),
            r.steps,
            r.event_rejected,
            r.newton_iterations,
            r.wall_s
        )?;
    }
    write_atomic(&dir.join("step_study.md"), md.as_bytes())?;
    Ok(rows)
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

/// The stalk inclination identified by [`identify_inclination`] (`seta3d --identify`,
/// `figures/seta3d/identify.md`) \[deg\]: the figure's geometry.
pub const IDENTIFIED_INCLINATION_DEG: f64 = 38.19;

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
    Ok(calibrate_stalk_diameter3(
        &g,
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
         `cargo run --release -p reproduce --bin seta3d -- --identify` (data: `identify.csv`).\n\n\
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
