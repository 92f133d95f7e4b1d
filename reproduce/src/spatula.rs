//! Figures 2 and 3 of the paper: the spatula pull-off (compute, then render from the data).

use crate::output::{csv_text, write_atomic, write_svg_atomic};
use crate::rod_drawing::{extent, peel_front, write_frames, Frame, Layout, Section};
use crate::svg::{write_svg, Chart, Series};
use cgcm::geometry::spatula::SpatulaGeometry;
use cgcm::pulloff::{run_pulloff, PullOffResult, PullOffSettings, Snapshot, DETACHED_GAP_R0};
use rayon::prelude::*;
use std::path::Path;

/// The paper's pull-off velocities [m/s] (Sec. 5).
pub const VELOCITIES: [f64; 7] = [0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0];

/// The paper's Fig. 2 pull displacements \[m\].
pub const FIG2_DISPLACEMENTS: [f64; 6] = [0.0, 75e-9, 152e-9, 191e-9, 195e-9, 250e-9];

/// The settings the figures use at velocity `v` (the library defaults: paper parameters and the
/// default fidelity).
pub fn settings(v: f64) -> PullOffSettings {
    PullOffSettings {
        velocity: v,
        snapshots: FIG2_DISPLACEMENTS[1..].to_vec(),
        ..PullOffSettings::default()
    }
}

/// Run the pull-off at every velocity, in parallel across cores (each run is independent and
/// deterministic, so the results equal the serial ones).
pub fn run_all(
    geometry: &SpatulaGeometry,
    velocities: &[f64],
) -> anyhow::Result<Vec<PullOffResult>> {
    velocities
        .par_iter()
        .map(|&v| {
            run_pulloff(geometry, &settings(v), &mut |_| {})
                .map_err(|e| anyhow::anyhow!("pull-off at v = {v} m/s failed: {e}"))
        })
        .collect()
}

/// Least-squares polynomial of `degree` through `(x, y)`: coefficients c0, c1, ...
pub fn polyfit(x: &[f64], y: &[f64], degree: usize) -> Vec<f64> {
    let m = degree + 1;
    let a = nalgebra::DMatrix::from_fn(x.len(), m, |i, j| x[i].powi(j as i32));
    let b = nalgebra::DVector::from_column_slice(y);
    let svd = a.svd(true, true);
    svd.solve(&b, 1e-14)
        .expect("least squares")
        .iter()
        .copied()
        .collect()
}

/// The Fig. 3 headline numbers.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Fig3Summary {
    /// First angular frequency [rad/s] (paper: 1.61e8).
    pub omega1_rad_s: f64,
    /// Stiffness-proportional damping coefficient \[s\] (paper: 0.621 ns).
    pub c_s_s: f64,
    /// Quadratic fit P_max = c0 + c1 v + c2 v^2 [N, N s/m, N s^2/m^2].
    pub fit_coefficients: Vec<f64>,
    /// RMS residual of the fit \[N\].
    pub fit_rms_n: f64,
    /// Per velocity: v, P_max, u at P_max, u_jump, steps, rejected steps, Newton iterations.
    pub runs: Vec<RunRow>,
}

/// One velocity's numbers.
#[derive(Debug, Clone, serde::Serialize)]
pub struct RunRow {
    /// v [m/s]
    pub v_m_s: f64,
    /// P_max \[N\]
    pub p_max_n: f64,
    /// u at P_max \[m\]
    pub u_at_p_max_m: f64,
    /// u_jump \[m\]
    pub u_jump_m: f64,
    /// accepted steps
    pub steps: usize,
    /// rejected steps
    pub rejected: usize,
    /// Newton iterations
    pub newton_iterations: usize,
    /// P midway (in u) between P_max and jump-off: the peeling plateau at slow pulls \[N\]
    pub p_midway_n: f64,
}

/// Reduce the runs to the Fig. 3 summary.
pub fn summarize(results: &[PullOffResult]) -> Fig3Summary {
    let runs: Vec<RunRow> = results
        .iter()
        .map(|r| RunRow {
            v_m_s: velocity_of(r),
            p_max_n: r.analysis.p_max,
            u_at_p_max_m: r.analysis.u_at_p_max,
            u_jump_m: r.analysis.u_jump,
            steps: r.stats.steps,
            rejected: r.stats.rejected,
            newton_iterations: r.stats.newton_iterations,
            p_midway_n: resample(r, &[0.5 * (r.analysis.u_at_p_max + r.analysis.u_jump)])[0],
        })
        .collect();
    let v: Vec<f64> = runs.iter().map(|r| r.v_m_s).collect();
    let p: Vec<f64> = runs.iter().map(|r| r.p_max_n).collect();
    let fit = polyfit(&v, &p, 2);
    let rms = (v
        .iter()
        .zip(&p)
        .map(|(v, p)| (fit[0] + fit[1] * v + fit[2] * v * v - p).powi(2))
        .sum::<f64>()
        / v.len() as f64)
        .sqrt();
    Fig3Summary {
        omega1_rad_s: results[0].omega1,
        c_s_s: results[0].c_s,
        fit_coefficients: fit,
        fit_rms_n: rms,
        runs,
    }
}

fn velocity_of(r: &PullOffResult) -> f64 {
    // v from the end of the ramp: the last two samples move at v.
    let s = &r.curve.samples;
    let (a, b) = (s[s.len() - 2], s[s.len() - 1]);
    let v = (b.u - a.u) / (b.time - a.time);
    // snap to the paper's list (the ramp makes the measured value exact to round-off)
    *VELOCITIES
        .iter()
        .min_by(|x, y| ((*x - v).abs()).total_cmp(&(*y - v).abs()))
        .unwrap()
}

/// P(u) of a run sampled at the pull displacements `at` by linear interpolation; NaN outside the
/// recorded range, except within round-off (1e-12 relative) of its ends, where the end sample is
/// taken (the pull's last step ends at its end displacement up to the round-off of `v t`).
pub fn resample(r: &PullOffResult, at: &[f64]) -> Vec<f64> {
    let s = &r.curve.samples;
    let near = |a: f64, b: f64| (a - b).abs() <= 1e-12 * a.abs().max(b.abs());
    at.iter()
        .map(
            |&u| match s.windows(2).find(|w| w[0].u <= u && u <= w[1].u) {
                Some(w) if w[1].u > w[0].u => {
                    let t = (u - w[0].u) / (w[1].u - w[0].u);
                    w[0].p + t * (w[1].p - w[0].p)
                }
                Some(w) => w[0].p,
                None => match (s.first(), s.last()) {
                    (Some(a), _) if near(u, a.u) => a.p,
                    (_, Some(b)) if near(u, b.u) => b.p,
                    _ => f64::NAN,
                },
            },
        )
        .collect()
}

/// Write the recorded steps of pull-off runs, each with its velocity [m/s], to the CSV `path`:
/// one row `v_m_s, t_s, u_m, p_n, min_gap_m` a step.
pub fn write_pulloff_curves<'a>(
    path: &Path,
    runs: impl IntoIterator<Item = (f64, &'a PullOffResult)>,
) -> anyhow::Result<()> {
    let mut rows = Vec::new();
    for (v, r) in runs {
        for q in &r.curve.samples {
            rows.push(vec![v, q.time, q.u, q.p, q.min_gap]);
        }
    }
    write_atomic(
        path,
        csv_text(&["v_m_s", "t_s", "u_m", "p_n", "min_gap_m"], &rows).as_bytes(),
    )
}

/// Write `figures/fig3/`: data, plot, resolved settings and caption.
pub fn write_fig3(
    dir: &Path,
    geometry: &SpatulaGeometry,
    results: &[PullOffResult],
) -> anyhow::Result<Fig3Summary> {
    let summary = summarize(results);
    let rows: Vec<Vec<f64>> = summary
        .runs
        .iter()
        .map(|r| vec![r.v_m_s, r.p_max_n, r.u_at_p_max_m, r.u_jump_m])
        .collect();
    write_atomic(
        &dir.join("pmax.csv"),
        csv_text(&["v_m_s", "p_max_n", "u_at_p_max_m", "u_jump_m"], &rows).as_bytes(),
    )?;
    write_pulloff_curves(
        &dir.join("curves.csv"),
        results
            .iter()
            .zip(&summary.runs)
            .map(|(r, row)| (row.v_m_s, r)),
    )?;
    write_atomic(
        &dir.join("summary.json"),
        serde_json::to_string_pretty(&summary)?.as_bytes(),
    )?;
    #[derive(serde::Serialize)]
    struct Resolved<'a> {
        geometry: &'a SpatulaGeometry,
        settings: PullOffSettings,
        velocities: &'a [f64],
    }
    let resolved = Resolved {
        geometry,
        settings: settings(0.1),
        velocities: &VELOCITIES,
    };
    write_atomic(
        &dir.join("scene.toml"),
        toml::to_string(&resolved)?.as_bytes(),
    )?;
    // Plot: a) P(u), whole curve at 0.1 m/s, others up to jump-off; b) P_max(v) and the fit.
    let mut a = Chart {
        title: "a. spatula pull-off force P(u)".into(),
        x_label: "pull displacement u [nm]".into(),
        y_label: "P [nN]".into(),
        ..Chart::default()
    };
    for (r, row) in results.iter().zip(&summary.runs) {
        let whole = (row.v_m_s - 0.1).abs() < 1e-12;
        let u_stop = if whole || !row.u_jump_m.is_finite() {
            f64::INFINITY
        } else {
            row.u_jump_m
        };
        let pts = r
            .curve
            .samples
            .iter()
            .filter(|s| s.u <= u_stop)
            .map(|s| (s.u * 1e9, s.p * 1e9))
            .collect();
        a.series
            .push(Series::line(format!("v = {} m/s", row.v_m_s), pts));
    }
    let fit = &summary.fit_coefficients;
    let b = Chart {
        title: "b. maximum pull-off force".into(),
        x_label: "v [m/s]".into(),
        y_label: "P_max [nN]".into(),
        series: vec![
            Series::markers(
                "computed",
                summary
                    .runs
                    .iter()
                    .map(|r| (r.v_m_s, r.p_max_n * 1e9))
                    .collect(),
            ),
            Series::line(
                "quadratic fit",
                (0..=50)
                    .map(|i| {
                        let v = i as f64 / 50.0;
                        (v, (fit[0] + fit[1] * v + fit[2] * v * v) * 1e9)
                    })
                    .collect(),
            ),
        ],
        ..Chart::default()
    };
    write_svg_atomic(&dir.join("fig3.svg"), |p| write_svg(p, &[a, b], 560, 420))?;
    let mut caption = fig3_caption(&summary);
    caption.push_str(&accuracy_note(dir, &summary));
    caption.push_str("\n## The spatula model (provenance of every value)\n\n");
    caption.push_str(&geometry.provenance_table());
    write_atomic(&dir.join("README.md"), caption.as_bytes())?;
    Ok(summary)
}

/// The figure's own P_max error against the work-precision study's references
/// (`figures/accuracy/references.json`, written by `reproduce --bin accuracy`), if present.
fn accuracy_note(dir: &Path, s: &Fig3Summary) -> String {
    let path = dir.join("../accuracy/references.json");
    let Ok(text) = std::fs::read_to_string(&path) else {
        return String::new();
    };
    let Ok(refs) = serde_json::from_str::<serde_json::Value>(&text) else {
        return String::new();
    };
    let mut parts = Vec::new();
    for r in refs.as_array().into_iter().flatten() {
        let (Some(v), Some(p)) = (r["velocity"].as_f64(), r["p_max"]["value"].as_f64()) else {
            continue;
        };
        if let Some(run) = s.runs.iter().find(|x| (x.v_m_s - v).abs() < 1e-12) {
            let extrapolated = r["p_max"]["extrapolated"].as_bool() == Some(true);
            let est = r["p_max"]["error"].as_f64().unwrap_or(f64::NAN);
            parts.push(format!(
                "{:+.2} % at {v} m/s (reference {:.4} nN, {})",
                100.0 * (run.p_max_n / p - 1.0),
                p * 1e9,
                if extrapolated {
                    format!("Richardson, estimated error {:.1e} %", 100.0 * est / p)
                } else {
                    format!(
                        "the finest run, not Richardson: the ladder is not asymptotic, its last \
                         levels differ by {:.1e} %; see figures/accuracy for why",
                        100.0 * est / p
                    )
                }
            ));
        }
    }
    if parts.is_empty() {
        return String::new();
    }
    format!(
        "\nThe figure's own P_max difference to the references of the work-precision study \
         (`figures/accuracy`; re-run `accuracy` after changing the model): {}.\n",
        parts.join("; ")
    )
}

fn fig3_caption(s: &Fig3Summary) -> String {
    let mut t = String::new();
    t.push_str("# Figure 3: spatula pull-off forces\n\n");
    t.push_str("Regenerate: `cargo run --release -p reproduce --bin fig3`. Files: `pmax.csv` (v, P_max, u at P_max, u_jump),\n");
    t.push_str("`curves.csv` (every recorded step of every velocity), `summary.json`, `scene.toml` (the resolved geometry and\n");
    t.push_str("settings), `fig3.svg` (a: P(u), the whole curve at 0.1 m/s and the others up to jump-off; b: P_max(v) with a\n");
    t.push_str("least-squares quadratic).\n\n");
    t.push_str(&format!(
        "Modal analysis (shaft end clamped, pad free, no adhesion): omega_1 = {:.4e} rad/s (paper: 1.61e8, a target of the\nidentification); c_s = 2 (0.05) / omega_1 = {:.4} ns (paper: 0.621 ns).\n\n",
        s.omega1_rad_s,
        s.c_s_s * 1e9
    ));
    t.push_str("P_max is the largest reaction up to 2.5 r0 = 1 nm of pull before jump-off (the peak of the peeling branch,\nwithout the ringing of the pad's final snap; `cgcm::pulloff` module docs give the measured reason). u_jump: the\nfirst pull at which the pad's lowest point is 2.5 r0 from the substrate.\n\n");
    t.push_str("| v [m/s] | P_max [nN] | u at P_max [nm] | u_jump [nm] | steps | rejected | Newton iterations |\n|---|---|---|---|---|---|---|\n");
    for r in &s.runs {
        t.push_str(&format!(
            "| {} | {:.3} | {:.1} | {:.1} | {} | {} | {} |\n",
            r.v_m_s,
            r.p_max_n * 1e9,
            r.u_at_p_max_m * 1e9,
            r.u_jump_m * 1e9,
            r.steps,
            r.rejected,
            r.newton_iterations
        ));
    }
    let c = &s.fit_coefficients;
    t.push_str(&format!(
        "\nQuadratic fit: P_max = {:.4} nN + {:.4} nN/(m/s) v + {:.4} nN/(m/s)^2 v^2 (RMS residual {:.3} nN).\n\n",
        c[0] * 1e9,
        c[1] * 1e9,
        c[2] * 1e9,
        s.fit_rms_n * 1e9
    ));
    let pm: Vec<f64> = s.runs.iter().map(|r| r.p_max_n * 1e9).collect();
    let lo = pm.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = pm.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let at = |v: f64| s.runs.iter().find(|r| (r.v_m_s - v).abs() < 1e-12);
    let (slow, mid, fast) = (at(0.01), at(0.1), at(1.0));
    let p = |r: Option<&RunRow>| r.map_or(f64::NAN, |r| r.p_max_n * 1e9);
    let uj = |r: Option<&RunRow>| r.map_or(f64::NAN, |r| r.u_jump_m * 1e9);
    let shape = s
        .runs
        .iter()
        .map(|r| r.u_at_p_max_m / r.u_jump_m)
        .fold(f64::INFINITY, f64::min);
    let v: Vec<f64> = s.runs.iter().map(|r| r.v_m_s).collect();
    let pn: Vec<f64> = s.runs.iter().map(|r| r.p_max_n).collect();
    let lin = polyfit(&v, &pn, 1);
    let lin_rms = (v
        .iter()
        .zip(&pn)
        .map(|(v, p)| (lin[0] + lin[1] * v - p).powi(2))
        .sum::<f64>()
        / v.len() as f64)
        .sqrt();
    let monotone = pn.windows(2).all(|w| w[1] > w[0]);
    let miss = |ours: f64, paper: f64| 100.0 * (ours / paper - 1.0);
    t.push_str(&format!(
        "## Against the paper: which numbers were targets, which are predictions\n\n\
         The geometry was identified (`figures/identify`) on four declared targets; everything else here is a \
         prediction.\n\n\
         | quantity | role | paper | here | miss |\n|---|---|---|---|---|\n\
         | omega_1 (shaft end clamped, pad free) | target | 1.61e8 rad/s | {w:.4e} rad/s | {mw:+.1} % |\n\
         | u_jump at 0.1 m/s | target | 191-195 nm (193) | {uj1:.1} nm | {mu:+.1} % of 193 |\n\
         | P_max at 0.01 m/s | target | 8 nN (lower end of the range) | {p0:.2} nN | {mp0:+.1} % |\n\
         | P_max at 1 m/s | target | 17 nN (upper end of the range) | {p2:.2} nN | {mp2:+.1} % |\n\
         | c_s | follows from omega_1 | 0.621 ns | {cs:.4} ns | {mcs:+.1} % |\n\
         | P_max(1)/P_max(0.01) | follows from two targets | about 2.1 | {rr:.3} | {mrr:+.1} % |\n\
         | shape: P_max just before jump-off | prediction (u(P_max) >= 0.85 u_jump) | yes | min u(P_max)/u_jump = {shape:.3} over all v | - |\n\
         | P_max over 0.01-1 m/s | prediction | 8-17 nN | {lo:.2}-{hi:.2} nN | - |\n\
         | P_max grows with v | prediction | yes | {mono} | - |\n\
         | P_max(v) \"not quite linear, approximated very well by a quadratic\" | prediction | yes | quadratic RMS {qr:.3} nN, linear RMS {lr:.3} nN | - |\n\
         | P_max at 0.1 m/s | prediction | (Fig. 3b; not stated) | {p1:.2} nN | - |\n\
         | u_jump at 0.01, 1 m/s | prediction | \"similar\" to 0.1 m/s | {uj0:.1}, {uj2:.1} nm | - |\n\n\
         The rate effect is fitted, not predicted: P_max at 0.01 and 1 m/s are both targets, met through the pad's taper\n\
         (its tip thinner than its heel). An earlier identification with a uniform pad and the shape as a target instead\n\
         predicted P_max(1 m/s) = 12.5 nN (-26 %); the damping is the paper's own caveat (Sec. 5: \"the spatula pull-off\n\
         forces depend significantly on the considered damping\"), and `figures/identify` shows how the predictions\n\
         move with the chosen parameters and with the modal boundary conditions behind c_s.\n\
         The largest step is 0.25 nm of pull (the error control takes smaller ones where it must): fixed steps of\n\
         0.125 ... 0.5 nm give P_max within 0.05 % (1 nm: 0.21 %) and u_jump within 0.5 nm of the error-controlled\n\
         runs at 0.1 and 1 m/s (`figures/accuracy`).\n\
         \n\
         **The pad's end and the time step** (`figures/snap`). The steps are error-controlled (Zienkiewicz-Xie,\n\
         1e-11 m), which resolves the pad's final snap at the end of peeling (well under a nanosecond; a fixed\n\
         0.125 nm step is 12.5 ns at 0.01 m/s). With a square pad end the resolved snap leaves the pad's last\n\
         section standing on its end face on the substrate (a flat punch of the tip section, reached by the\n\
         frictionless slide), and the spatula stays attached far beyond 250 nm; only fixed steps too coarse to\n\
         resolve the snap let it go. So the pad ends in a rounded end (narrowing to nearly a point, chosen), with\n\
         which the resolved pull-off jumps off completely, and the geometry was identified with it under the error\n\
         control (at 1e-12 m and 0.125 nm, which give P_max within 1.2e-4 of the figures' 1e-11 m and 0.25 nm at\n\
         0.01, 0.1 and 1 m/s, `reproduce/examples/step_probe.rs`). The paper names Newmark's method but neither its time step nor the shape of the pad's end: a\n\
         jump-off near 193 nm at 0.1 m/s is what unresolved fixed steps give on a square end (0.25 ... 0.03 nm\n\
         released at 193.0-193.2 nm on the previous identification) as well as what resolved steps give on a\n\
         rounded one, so the paper's own jump-off may be a time-step effect, and the u_jump target cannot tell the two\n\
         apart.\n\
         \n\
         Time integration: generalized-alpha with rho_inf = 0.9 (see `cgcm::pulloff`), not plain Newmark: the average\n\
         acceleration rule lets the stiff, overdamped shaft modes ring at the Nyquist frequency and pollutes P.\n\
         The earlier thick-neck spatula and the moment treatment are compared in `figures/spatula_variants`.\n",
        w = s.omega1_rad_s,
        mw = miss(s.omega1_rad_s, 1.61e8),
        uj1 = uj(mid),
        mu = miss(uj(mid), 193.0),
        p0 = p(slow),
        mp0 = miss(p(slow), 8.0),
        cs = s.c_s_s * 1e9,
        mcs = miss(s.c_s_s * 1e9, 0.621),
        p2 = p(fast),
        mp2 = miss(p(fast), 17.0),
        rr = p(fast) / p(slow),
        mrr = miss(p(fast) / p(slow), 17.0 / 8.0),
        mono = if monotone { "yes" } else { "no (see the table)" },
        qr = s.fit_rms_n * 1e9,
        lr = lin_rms * 1e9,
        p1 = p(mid),
        uj0 = uj(slow),
        uj2 = uj(fast),
    ));
    t
}

/// The Fig. 2 frame of a snapshot, in nm: segments as filled outlines, the peel front where the
/// heel-most pad node within `attached_gap` \[m\] of the substrate is.
pub fn fig2_frame(s: &Snapshot, attached_gap: f64) -> Frame {
    let segments: Vec<Vec<Section>> = s
        .segments
        .iter()
        .zip(s.rotations.iter().zip(&s.thicknesses))
        .map(|(pts, (th, h))| {
            pts.iter()
                .zip(th.iter().zip(h))
                .map(|(p, (&theta, &h))| Section {
                    x: [p[0] * 1e9, p[1] * 1e9],
                    theta,
                    thickness: h * 1e9,
                })
                .collect()
        })
        .collect();
    let pad = segments.len() - 1;
    let front = peel_front(&segments[pad], 0.0, attached_gap * 1e9);
    let detached = if front.is_none() { ", detached" } else { "" };
    Frame {
        title: format!("u = {:.0} nm{detached}", s.u * 1e9),
        peel_front: front.map(|i| [segments[pad][i].x[0], 0.0]),
        zoom_segment: pad,
        segments,
    }
}

/// Write `figures/fig2/`: the deformed spatula at the paper's pull displacements (v = 0.1 m/s).
pub fn write_fig2(
    dir: &Path,
    geometry: &SpatulaGeometry,
    result: &PullOffResult,
) -> anyhow::Result<()> {
    let mut rows = Vec::new();
    for s in &result.snapshots {
        for (seg, pts) in s.segments.iter().enumerate() {
            for (i, p) in pts.iter().enumerate() {
                rows.push(vec![
                    s.u,
                    seg as f64,
                    p[0],
                    p[1],
                    s.rotations[seg][i],
                    s.thicknesses[seg][i],
                ]);
            }
        }
    }
    write_atomic(
        &dir.join("shapes.csv"),
        csv_text(
            &["u_m", "segment", "x_m", "y_m", "theta_rad", "thickness_m"],
            &rows,
        )
        .as_bytes(),
    )?;
    #[derive(serde::Serialize)]
    struct Resolved<'a> {
        geometry: &'a SpatulaGeometry,
        settings: PullOffSettings,
    }
    write_atomic(
        &dir.join("scene.toml"),
        toml::to_string(&Resolved {
            geometry,
            settings: settings(0.1),
        })?
        .as_bytes(),
    )?;
    let attached_gap = DETACHED_GAP_R0 * settings(0.1).law.r0;
    let frames: Vec<Frame> = result
        .snapshots
        .iter()
        .map(|s| fig2_frame(s, attached_gap))
        .collect();
    let layout = Layout {
        columns: 3,
        width: 420,
        main_height: 360,
        zoom_height: 250,
        unit: "nm",
    };
    // One scale for both files: the whole-rod panels show the box of all six frames.
    let window = extent(&frames);
    let (top, bottom) = frames.split_at(frames.len().div_ceil(2));
    write_svg_atomic(&dir.join("fig2_top.svg"), |p| {
        write_frames(p, top, window, layout)
    })?;
    write_svg_atomic(&dir.join("fig2_bottom.svg"), |p| {
        write_frames(p, bottom, window, layout)
    })?;
    let a = result.analysis;
    // How far the heel slides towards the shaft on the frictionless substrate before jump-off.
    let heel_x = |s: &Snapshot| s.segments[2][0][0];
    let slide = result
        .snapshots
        .iter()
        .filter(|s| s.u < a.u_jump)
        .map(|s| heel_x(&result.snapshots[0]) - heel_x(s))
        .fold(0.0, f64::max);
    let caption = format!(
        "# Figure 2: pull-off of a gecko spatula, v = 0.1 m/s\n\n\
         Regenerate: `cargo run --release -p reproduce --bin fig2`. `shapes.csv` holds the deformed rod (per node and\n\
         segment, 0 shaft, 1 neck, 2 pad: the centreline point, the section rotation theta_rad and the thickness\n\
         thickness_m; the section's edges are x +- thickness/2 (-sin theta, cos theta)) at u = 0, 75, 152, 191, 195 and\n\
         250 nm, the paper's displacements. `fig2_top.svg` (0, 75, 152 nm) and `fig2_bottom.svg` (191, 195, 250 nm) draw\n\
         the rod as the paper does, as filled outlines of its real thickness at equal scales on both axes, on the hatched\n\
         substrate (y = 0); below each frame, an enlargement of the pad (its window outlined in the frame, also at\n\
         equal scales). The triangle marks the peel front: the heel-most pad node still attached, its gap to the\n\
         substrate below {gap_r0} r0 = {gap_nm:.1} nm (`cgcm::pulloff::DETACHED_GAP_R0`).\n\n\
         Here P_max = {:.2} nN at u = {:.1} nm and the pad jumps off at u = {:.1} nm (paper: between 191 and 195 nm,\n\
         a target of the geometry's identification, `figures/identify`; the frames themselves are predictions). The pad\n\
         peels from its heel towards its tip and, the substrate being frictionless (the paper's model has no friction\n\
         either, Sec. 4), slides towards the shaft as it peels: its heel moves {slide:.1} nm in -x before jump-off. Then the\n\
         spatula snaps free and rings, damped, as in the paper's last two frames. The pad ends in a short rounded end\n\
         (`figures/snap`: with a square end face, steps that resolve the snap leave the pad standing on that face).\n",
        a.p_max * 1e9,
        a.u_at_p_max * 1e9,
        a.u_jump * 1e9,
        slide = slide * 1e9,
        gap_r0 = DETACHED_GAP_R0,
        gap_nm = attached_gap * 1e9,
    );
    write_atomic(&dir.join("README.md"), caption.as_bytes())?;
    Ok(())
}
