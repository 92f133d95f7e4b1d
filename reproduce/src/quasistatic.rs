//! The quasi-static limit of the spatula pull-off past jump-off (paper Sec. 5 could not
//! follow it): arc-length continuation of the static path P(u) through its limit points, compared
//! with the dynamic pull-off as v -> 0.

use crate::output::{csv_text, write_atomic, write_svg_atomic};
use crate::svg::{write_svg, Chart, Series};
use cgcm::geometry::spatula::{SpatulaGeometry, SpatulaMesh};
use cgcm::model::{dof, Model, Motion};
use cgcm::pulloff::{
    held_equilibrium, lowest_gap, run_pulloff, AdheredSpatula, PullOffResult, PullOffSettings,
};
use cgcm::solve::{
    continuation, ContinuationPath, ContinuationSettings, Control, LimitKind, NewtonSettings,
};
use rayon::prelude::*;
use std::path::Path;

/// The slow pull-off velocities compared with the static path [m/s].
pub const SLOW_VELOCITIES: [f64; 2] = [0.01, 0.001];

/// The continuation stops once the pad's lowest point is this many r0 from the substrate (well past
/// the detachment criterion [`cgcm::pulloff::DETACHED_GAP_R0`]).
pub const STOP_GAP_R0: f64 = 10.0;

/// ... or once P on a branch running back in u falls below this fraction of the path's P_max.
pub const STOP_FORCE_FRACTION: f64 = 0.05;

/// Continuation settings for the spatula: arc lengths 0.5-2 nm (the pad elements are 5 nm long), the
/// corrector tolerance and trust region of the dynamic runs (1e-8, 0.1 nm).
pub fn continuation_settings() -> ContinuationSettings {
    ContinuationSettings {
        initial_arc_length: 0.5e-9,
        max_arc_length: 2e-9,
        min_arc_length: 1e-16,
        max_steps: 20_000,
        newton: NewtonSettings {
            max_iterations: 30,
            rel_tol: 1e-8,
            max_increment: Some(0.1e-9),
            ..NewtonSettings::default()
        },
        ..ContinuationSettings::default()
    }
}

/// Lowest gap between the pad's lower surface and the substrate at `u` \[m\] (nodal sections).
pub fn pad_min_gap(mesh: &SpatulaMesh, model: &Model, u: &[f64]) -> f64 {
    let pad = &mesh.mesh.elements[mesh.pad_elements.clone()];
    lowest_gap(model, pad, u, 0.0)
}

/// The traced static path with the gap at each point.
pub struct StaticPath {
    /// The continuation result.
    pub path: ContinuationPath,
    /// Lowest pad gap at each point \[m\].
    pub min_gap: Vec<f64>,
}

/// Trace the static P(u) of the spatula from its adhering equilibrium until the pad has let go
/// ([`STOP_GAP_R0`]).
pub fn trace_static(geometry: &SpatulaGeometry) -> anyhow::Result<StaticPath> {
    let settings = PullOffSettings::default();
    let mesh = geometry.build()?;
    // The initial equilibrium exactly as run_pulloff computes it, the shaft end fixed (the
    // continuation drives it).
    let AdheredSpatula { model, u0, .. } =
        held_equilibrium(&mesh, &settings, [Motion::Fixed; 2], false)?;
    let stop = STOP_GAP_R0 * settings.law.r0;
    let mut min_gap = Vec::new();
    let mut p_max = 0.0f64;
    let path = continuation(
        &model,
        dof(mesh.top, 1),
        &u0,
        &continuation_settings(),
        &mut |p, m| {
            let g = pad_min_gap(&mesh, m, &p.u);
            min_gap.push(g);
            p_max = p_max.max(p.reaction);
            // Stop once the pad has let go, or once the unstable branch after jump-off (running
            // back in u) has brought P below 5 % of its maximum: beyond, the connected static
            // path re-adheres a remnant of the pad and never reaches the detached state.
            if g > stop || (p.tangent_control < 0.0 && p.reaction < STOP_FORCE_FRACTION * p_max) {
                Control::Stop
            } else {
                Control::Continue
            }
        },
    )?;
    Ok(StaticPath { path, min_gap })
}

/// Headline numbers of the quasi-static figure.
#[derive(Debug, Clone, serde::Serialize)]
pub struct QuasistaticSummary {
    /// Largest static pull-off force (the first interpolated reaction maximum that is the global
    /// one) \[N\].
    pub static_p_max_n: f64,
    /// Pull displacement at it \[m\].
    pub static_u_at_p_max_m: f64,
    /// Largest pull displacement reached on the static path before the final snap-back: the
    /// quasi-static jump-off displacement \[m\].
    pub static_u_jump_m: f64,
    /// Reaction there \[N\].
    pub static_p_at_jump_n: f64,
    /// Smallest control on the unstable branch after the final turning point \[m\].
    pub unstable_branch_min_u_m: f64,
    /// Number of turning points of the control (snap-backs) on the path.
    pub turning_points: usize,
    /// Path points, rejected attempts, linear solves.
    pub points: usize,
    /// Rejected attempts.
    pub rejected: usize,
    /// Linear solves.
    pub linear_solves: usize,
    /// Per slow velocity: v, P_max, u at P_max, u_jump.
    pub dynamic: Vec<[f64; 4]>,
}

/// Reduce the static path and the dynamic runs to the summary.
pub fn summarize(s: &StaticPath, dynamic: &[(f64, PullOffResult)]) -> QuasistaticSummary {
    let p = &s.path;
    let (mut p_max, mut u_at) = (f64::NEG_INFINITY, f64::NAN);
    for l in &p.limit_points {
        if l.kind == LimitKind::ReactionExtremum && l.reaction > p_max {
            p_max = l.reaction;
            u_at = l.control;
        }
    }
    let best = p.max_reaction();
    if best.reaction > p_max {
        p_max = best.reaction;
        u_at = best.control;
    }
    let turns: Vec<_> = p
        .limit_points
        .iter()
        .filter(|l| l.kind == LimitKind::ControlTurningPoint)
        .collect();
    // The quasi-static jump-off: the turning point of largest control.
    let jump = turns
        .iter()
        .max_by(|a, b| a.control.total_cmp(&b.control))
        .copied();
    let (u_jump, p_jump, after) = jump.map_or((f64::NAN, f64::NAN, p.points.len()), |l| {
        (l.control, l.reaction, l.before)
    });
    let unstable_min = p.points[after.min(p.points.len() - 1)..]
        .iter()
        .map(|q| q.control)
        .fold(f64::INFINITY, f64::min);
    QuasistaticSummary {
        static_p_max_n: p_max,
        static_u_at_p_max_m: u_at,
        static_u_jump_m: u_jump,
        static_p_at_jump_n: p_jump,
        unstable_branch_min_u_m: unstable_min,
        turning_points: turns.len(),
        points: p.points.len(),
        rejected: p.rejected,
        linear_solves: p.linear_solves,
        dynamic: dynamic
            .iter()
            .map(|(v, r)| {
                [
                    *v,
                    r.analysis.p_max,
                    r.analysis.u_at_p_max,
                    r.analysis.u_jump,
                ]
            })
            .collect(),
    }
}

/// The slow dynamic pull-offs at the figure settings of Fig. 3, in parallel.
pub fn run_slow(geometry: &SpatulaGeometry) -> anyhow::Result<Vec<(f64, PullOffResult)>> {
    SLOW_VELOCITIES
        .par_iter()
        .map(|&v| {
            run_pulloff(geometry, &crate::spatula::settings(v), &mut |_| {})
                .map(|r| (v, r))
                .map_err(|e| anyhow::anyhow!("pull-off at v = {v} m/s failed: {e}"))
        })
        .collect()
}

/// Write `figures/quasistatic/`: data, plot, resolved settings, caption.
pub fn write_figure(
    dir: &Path,
    geometry: &SpatulaGeometry,
    s: &StaticPath,
    dynamic: &[(f64, PullOffResult)],
) -> anyhow::Result<QuasistaticSummary> {
    let summary = summarize(s, dynamic);
    let rows: Vec<Vec<f64>> = s
        .path
        .points
        .iter()
        .zip(&s.min_gap)
        .map(|(p, g)| {
            vec![
                p.arc_length,
                p.control,
                p.reaction,
                p.tangent_control,
                *g,
                p.iterations as f64,
            ]
        })
        .collect();
    write_atomic(
        &dir.join("static_path.csv"),
        csv_text(
            &[
                "arc_length_m",
                "u_m",
                "p_n",
                "du_ds",
                "min_gap_m",
                "iterations",
            ],
            &rows,
        )
        .as_bytes(),
    )?;
    let limits: Vec<Vec<f64>> = s
        .path
        .limit_points
        .iter()
        .map(|l| {
            vec![
                match l.kind {
                    LimitKind::ControlTurningPoint => 0.0,
                    LimitKind::ReactionExtremum => 1.0,
                },
                l.arc_length,
                l.control,
                l.reaction,
            ]
        })
        .collect();
    write_atomic(
        &dir.join("limit_points.csv"),
        csv_text(
            &["kind_0turn_1extremum", "arc_length_m", "u_m", "p_n"],
            &limits,
        )
        .as_bytes(),
    )?;
    crate::spatula::write_pulloff_curves(
        &dir.join("dynamic_curves.csv"),
        dynamic.iter().map(|(v, r)| (*v, r)),
    )?;
    write_atomic(
        &dir.join("summary.json"),
        serde_json::to_string_pretty(&summary)?.as_bytes(),
    )?;
    #[derive(serde::Serialize)]
    struct Resolved<'a> {
        geometry: &'a SpatulaGeometry,
        continuation: ContinuationSettings,
        stop_gap_r0: f64,
        dynamic_settings: PullOffSettings,
        slow_velocities: &'a [f64],
    }
    write_atomic(
        &dir.join("scene.toml"),
        toml::to_string(&Resolved {
            geometry,
            continuation: continuation_settings(),
            stop_gap_r0: STOP_GAP_R0,
            dynamic_settings: crate::spatula::settings(0.01),
            slow_velocities: &SLOW_VELOCITIES,
        })?
        .as_bytes(),
    )?;
    let mut a = Chart {
        title: "a. static path (arc length) and slow pull-offs".into(),
        x_label: "pull displacement u [nm]".into(),
        y_label: "P [nN]".into(),
        ..Chart::default()
    };
    a.series.push(Series::line(
        "static (continuation)",
        s.path
            .points
            .iter()
            .map(|p| (p.control * 1e9, p.reaction * 1e9))
            .collect(),
    ));
    for (v, r) in dynamic {
        a.series.push(Series::line(
            format!("dynamic v = {v} m/s"),
            r.curve
                .samples
                .iter()
                .map(|q| (q.u * 1e9, q.p * 1e9))
                .collect(),
        ));
    }
    let b = Chart {
        title: "b. static path against arc length".into(),
        x_label: "arc length s [nm]".into(),
        y_label: "u [nm] (line), P x 10 [nN] (markers: turning points)".into(),
        series: vec![
            Series::line(
                "u(s)",
                s.path
                    .points
                    .iter()
                    .map(|p| (p.arc_length * 1e9, p.control * 1e9))
                    .collect(),
            ),
            Series::line(
                "10 P(s)",
                s.path
                    .points
                    .iter()
                    .map(|p| (p.arc_length * 1e9, p.reaction * 1e10))
                    .collect(),
            ),
            Series::markers(
                "turning points of u",
                s.path
                    .limit_points
                    .iter()
                    .filter(|l| l.kind == LimitKind::ControlTurningPoint)
                    .map(|l| (l.arc_length * 1e9, l.control * 1e9))
                    .collect(),
            ),
        ],
        ..Chart::default()
    };
    write_svg_atomic(&dir.join("quasistatic.svg"), |p| {
        write_svg(p, &[a, b], 560, 420)
    })?;
    write_atomic(&dir.join("README.md"), caption(&summary).as_bytes())?;
    Ok(summary)
}

fn caption(s: &QuasistaticSummary) -> String {
    let mut t = String::new();
    t.push_str("# The quasi-static pull-off past jump-off\n\n");
    t.push_str("Regenerate: `cargo run --release -p reproduce --bin quasistatic`. Files: `static_path.csv` (every\n");
    t.push_str("converged point of the arc-length continuation: arc length, pull displacement u, P, du/ds, lowest pad\n");
    t.push_str("gap, corrector iterations), `limit_points.csv` (turning points of u and extrema of P, interpolated),\n");
    t.push_str("`dynamic_curves.csv` (the pull-offs at 0.01 and 0.001 m/s with the Fig. 3 settings), `summary.json`,\n");
    t.push_str("`scene.toml`, `quasistatic.svg` (a: static P(u) with the slow dynamic curves; b: u and P along the arc).\n\n");
    t.push_str("The static path is traced by `cgcm::solve::continuation` (Riks arc length in (u_free, u_pull), the pull\n");
    t.push_str("displacement of the shaft end as unknown) from the adhering equilibrium until the pad's lowest point is\n");
    t.push_str(&format!(
        "{STOP_GAP_R0} r0 from the substrate or, on the branch running back in u after jump-off, P has fallen below\n{STOP_FORCE_FRACTION} P_max (followed further, the connected static path re-adheres a remnant of the pad and P grows\nagain without bound: the fully detached state, P = 0, is not on it); the thick-neck spatula (`SpatulaGeometry::thick_neck()`, see `figures/spatula_variants`) at the default mesh, the line load of Fig. 3.\n\n"
    ));
    t.push_str("| | P_max [nN] | u at P_max [nm] | u_jump [nm] |\n|---|---|---|---|\n");
    t.push_str(&format!(
        "| static (continuation) | {:.3} | {:.1} | {:.1} (last turning point of u) |\n",
        s.static_p_max_n * 1e9,
        s.static_u_at_p_max_m * 1e9,
        s.static_u_jump_m * 1e9
    ));
    for d in &s.dynamic {
        t.push_str(&format!(
            "| dynamic v = {} m/s | {:.3} | {:.1} | {:.1} |\n",
            d[0],
            d[1] * 1e9,
            d[2] * 1e9,
            d[3] * 1e9
        ));
    }
    t.push_str(&format!(
        "\nThe path has {} turning points of u ({} points, {} rejected attempts, {} linear solves). Past the\n",
        s.turning_points, s.points, s.rejected, s.linear_solves
    ));
    t.push_str("heel's peak the peel front advances in snap-backs, one per few pad elements (a mesh-scale stick-slip of\n");
    t.push_str("the discretised pad: each short unstable branch is where the dynamic run would jump). The last turning\n");
    t.push_str(&format!(
        "point, at u = {:.1} nm with P = {:.2} nN, is the quasi-static jump-off: beyond it the static path runs back\n",
        s.static_u_jump_m * 1e9,
        s.static_p_at_jump_n * 1e9
    ));
    t.push_str(&format!(
        "to u = {:.1} nm on the unstable branch (the last adhering patch shrinks while P falls) before the pad lets\n",
        s.unstable_branch_min_u_m * 1e9
    ));
    t.push_str("go. A displacement-controlled quasi-static run (the paper's v = 0) stops at the first turning point;\n");
    t.push_str("the dynamic runs jump across each unstable branch instead. As v -> 0 the dynamic P_max approaches the\n");
    t.push_str("static P_max from above (inertia and damping only add to the force).\n\n");
    t.push_str("The dynamic runs use the library's error-controlled steps, which resolve the pad's final snap. This\n");
    t.push_str("spatula's pad ends in a square end face, and resolved, the slow pulls do not jump off by 250 nm\n");
    t.push_str("(u_jump NaN above): the pad's last section comes to stand on its end face on the substrate\n");
    t.push_str("(`figures/snap`). The static path shows the same state: followed past the jump-off it re-adheres a\n");
    t.push_str("remnant of the pad and P grows again without bound.\n");
    t
}
