//! Adhesive friction at the seta level (`figures/friction/seta/`): the 3-D seta under a
//! preload-drag-pull protocol after the single-seta experiments of Autumn et al. (Nature 405,
//! 2000, 681: about 200 uN of shear and 40 uN of adhesion per seta; the paper's Sec. 5 quotes the
//! 40 uN and names friction as a likely cause of its lower forces), with and without friction.
//!
//! The chain, every number computed here:
//!
//! 1. **The spatula with friction** (the tape-neck spatula of Fig. 3 with the shifted-Amontons
//!    law of `figures/friction`, mu = [`crate::friction::VARIANT_MU`]):
//!    - pulled normally at Fig. 3's seven velocities: the pull-off curves the seta's **normal tip
//!      law** with friction is fitted to (the same piecewise fit as Fig. 5's law);
//!    - dragged along the substrate (pulled at [`DRAG_ANGLE_DEG`] to it, the shallowest pull the
//!      spatula protocol accepts): the largest tangential reaction before it lets go is the
//!      **shear capacity T** of one spatula, and its secant stiffness to half of T the **stick
//!      stiffness k** of the tip's tangential law ([`cgcm::seta::tip_law::friction`]).
//! 2. **The seta** (the calibrated 3-D reference tree at 60 deg, 16 tips of 32 spatulae) under
//!    [`protocol`]: a preload, a drag along the substrate, a pull away at 0.1 m/s, in three
//!    variants: the paper's model (Fig. 5's law, tips free along the substrate) under the
//!    protocol; friction (the friction-fitted normal law and the tangential law) under the
//!    protocol; friction under the paper's plain pull (no preload, no drag).
//!
//! What is chosen here, not measured: the protocol's preload, drag, leg speed and ramps
//! ([`protocol`]), mu = 0.3 and the penalty of `figures/friction`, and the tip's tangential law's
//! form (constant shear capacity, isotropic, uncoupled from the normal law except that a released
//! tip loses both).

use crate::friction::{Case, VARIANT_MU};
use crate::output::{csv_text, write_atomic, write_svg_atomic};
use crate::svg::{write_svg, Chart, Series};
use cgcm::adhesion::tip_law::PiecewiseSettings;
use cgcm::adhesion::{FitReport, PullOffCurve, SpatulaLaw};
use cgcm::pulloff::{run_pulloff, PullOffResult};
use cgcm::seta::geometry3d::Seta3Geometry;
use cgcm::seta::pulloff3d::{
    run_seta3_protocol, Seta3PullOffResult, Seta3PullOffSettings, SetaProtocol,
};
use cgcm::seta::tip_law::TipFrictionLaw;
use rayon::prelude::*;
use std::path::Path;

/// Pull angle of the spatula's drag \[deg\] (the spatula protocol needs a pull away from the
/// substrate, 0 < theta < 180 deg).
pub const DRAG_ANGLE_DEG: f64 = 5.0;

/// Pull-off velocity of the seta runs [m/s] (Fig. 4's).
pub const VELOCITY: f64 = 0.1;

/// Autumn's single-seta numbers (Nature 405, 2000, 681), as quoted by the issue and the paper
/// (Sec. 5: 40 uN): adhesion \[N\] and shear \[N\].
pub const AUTUMN_ADHESION: f64 = 40e-6;
/// See [`AUTUMN_ADHESION`].
pub const AUTUMN_SHEAR: f64 = 200e-6;

/// The protocol of the seta runs (chosen): a preload of 0.1 um (a small push: the tips'
/// compression stiffness turns it into the force the caption reports), a drag of `drag` along
/// the substrate, both at the pull's 0.1 m/s with 0.05 um ramps.
pub fn protocol(drag: f64) -> SetaProtocol {
    SetaProtocol {
        preload: 0.1e-6,
        drag,
        leg_velocity: VELOCITY,
        leg_ramp: 0.05e-6,
    }
}

/// The drags of the protocol runs \[m\] (chosen; positive along `-x`, the gripping direction,
/// [`SetaProtocol::drag`]): 5 um, the order of the drag in Autumn's experiments, and 0.5 um, short
/// of where the 5 um drag loses its last tip (0.85 um). (A drag the other way, over the tips, was
/// tried: its steps collapsed after about 0.8 um of drag and the run did not finish in 15 min; not
/// pursued.)
pub const DRAGS: [f64; 2] = [5e-6, 0.5e-6];

/// The paper's plain pull as a protocol (no preload, no drag).
pub fn plain_pull() -> SetaProtocol {
    SetaProtocol {
        preload: 0.0,
        drag: 0.0,
        ..protocol(0.0)
    }
}

/// The settings of the normal law's fit: Fig. 5's knots (8 rise, 2 uniform decay intervals) with
/// the peak looked for up to the release (Fig. 5's window of 2.5 r0 before the run's jump-off
/// would lie past the release here, which is within 0.5-15 nm of P_max). Measured
/// (`reproduce/examples/friction_law_probe.rs`): RMS / P_max about 3 % overall (2.98 %, 3.24 % and
/// 3.18 % in three regenerations that differed only in round-off: the friction spatula's stick-slip makes
/// the fitted pulls sensitive to it, and the seta runs move by up to 3 % with them); 12 rise or 3 decay
/// intervals gain 0.2-0.7 % of RMS but move the fitted P_max further (+5-9 %); the largest
/// residual, 10-15 %, is the first slip event of the rise (a 20 % dip at 12 nm that no smooth
/// spline follows).
pub fn law_settings() -> PiecewiseSettings {
    PiecewiseSettings {
        release_window: 0.0,
        ..crate::seta::law_settings()
    }
}

/// The spatula case of the study with friction at pull angle `theta_deg`.
fn spatula_case(theta_deg: f64) -> Case {
    let base = crate::friction::cases()
        .into_iter()
        .find(|c| c.family == "sweep" && c.friction_coefficient == VARIANT_MU)
        .expect("the friction sweep has a case with the variants' coefficient");
    Case {
        pull_angle_deg: theta_deg,
        ..base
    }
}

/// The tip laws measured on the spatula with friction.
#[derive(Debug, Clone, serde::Serialize)]
pub struct TipLaws {
    /// The normal law fitted to the spatula's normal pulls with friction.
    #[serde(skip)]
    pub normal: SpatulaLaw,
    /// Its fit's residuals.
    pub fit: FitReport,
    /// P_max of each normal pull with friction `(v, P_max)` [m/s, N].
    pub normal_p_max: Vec<(f64, f64)>,
    /// [`SpatulaRuns::tail_work`].
    pub tail_work: Vec<(f64, f64)>,
    /// The tangential law.
    pub tangential: TipFrictionLaw,
    /// The drag's normal reaction at its largest tangential one \[N\].
    pub drag_normal_at_capacity: f64,
    /// The drag's pull displacement at its largest tangential reaction \[m\].
    pub drag_u_at_capacity: f64,
}

/// The spatula's drag: the shear capacity (largest tangential reaction `-R_x` up to jump-off),
/// the normal reaction there and the secant stiffness to half of it along the substrate.
pub fn drag_law(r: &PullOffResult) -> anyhow::Result<(TipFrictionLaw, f64, f64)> {
    let theta = DRAG_ANGLE_DEG.to_radians();
    let end = if r.analysis.u_jump.is_finite() {
        r.analysis.u_jump
    } else {
        f64::INFINITY
    };
    let attached: Vec<_> = r.curve.samples.iter().filter(|s| s.u < end).collect();
    let peak = attached
        .iter()
        .max_by(|a, b| (-a.reaction[0]).total_cmp(&-b.reaction[0]))
        .ok_or_else(|| anyhow::anyhow!("the spatula drag recorded no attached sample"))?;
    let capacity = -peak.reaction[0];
    let half = attached
        .iter()
        .find(|s| -s.reaction[0] >= 0.5 * capacity)
        .expect("the peak itself reaches half of it");
    let stiffness = -half.reaction[0] / (half.u * theta.cos());
    Ok((
        TipFrictionLaw {
            capacity,
            stiffness,
        },
        peak.reaction[1],
        peak.u,
    ))
}

/// Run the spatula with friction, the drag and the normal pulls at Fig. 3's velocities (in
/// parallel), and fit the tip laws ([`law_settings`]).
pub fn tip_laws() -> anyhow::Result<TipLaws> {
    let runs = spatula_runs()?;
    fit_tip_laws(&runs, &law_settings())
}

/// The spatula with friction: the drag's result and the normal pulls' curves at Fig. 3's
/// velocities, each up to its jump-off (run in parallel).
pub fn spatula_runs() -> anyhow::Result<SpatulaRuns> {
    let mut jobs: Vec<(f64, f64)> = vec![(DRAG_ANGLE_DEG, VELOCITY)];
    jobs.extend(crate::spatula::VELOCITIES.iter().map(|&v| (90.0, v)));
    let runs: Vec<PullOffResult> = jobs
        .par_iter()
        .map(|&(theta, v)| {
            let case = spatula_case(theta);
            let settings = cgcm::pulloff::PullOffSettings {
                velocity: v,
                ..case.settings()
            };
            run_pulloff(&case.geometry(), &settings, &mut |_| {})
                .map_err(|e| anyhow::anyhow!("spatula with friction at {theta} deg, {v} m/s: {e}"))
        })
        .collect::<anyhow::Result<_>>()?;
    let mut tails = Vec::new();
    let curves: Vec<PullOffCurve> = jobs[1..]
        .iter()
        .zip(&runs[1..])
        .map(|(&(_, v), r)| -> anyhow::Result<PullOffCurve> {
            let a = r.analysis;
            anyhow::ensure!(
                a.u_jump.is_finite(),
                "the normal pull with friction at {v} m/s did not let go"
            );
            // the pad's release: the first sample past P_max below RELEASE_FRACTION of it (the
            // rounded end's drag beyond it is left out; its work is reported)
            let samples = &r.curve.samples;
            let k_peak = samples
                .iter()
                .position(|s| s.u == a.u_at_p_max)
                .expect("P_max is a sample");
            let k_release = (k_peak..samples.len())
                .find(|&k| samples[k].p < RELEASE_FRACTION * a.p_max)
                .ok_or_else(|| anyhow::anyhow!("the normal pull at {v} m/s never released"))?;
            let u_release = samples[k_release].u;
            let mut points: Vec<(f64, f64)> = Vec::new();
            for s in samples.iter().filter(|s| s.u <= u_release) {
                if points.last().is_none_or(|l| s.u > l.0) {
                    points.push((s.u, s.p));
                }
            }
            let work = |lo: f64, hi: f64| -> f64 {
                samples
                    .windows(2)
                    .filter(|w| w[0].u >= lo && w[1].u <= hi)
                    .map(|w| 0.5 * (w[0].p + w[1].p) * (w[1].u - w[0].u))
                    .sum()
            };
            tails.push((v, work(u_release, a.u_jump) / work(0.0, a.u_jump)));
            Ok(PullOffCurve {
                velocity: v,
                points,
                p_max: a.p_max,
                u_jump: u_release,
            })
        })
        .collect::<anyhow::Result<_>>()?;
    let drag = runs.into_iter().next().expect("the drag is the first job");
    Ok(SpatulaRuns {
        drag,
        curves,
        tail_work: tails,
    })
}

/// The spatula runs the tip laws are measured on.
pub struct SpatulaRuns {
    /// The drag along the substrate.
    pub drag: PullOffResult,
    /// The normal pulls' curves, each up to the pad's release.
    pub curves: Vec<PullOffCurve>,
    /// Per normal pull `(v, fraction)`: the work of the rounded end's drag between the pad's
    /// release and the run's jump-off, as a fraction of the whole pull's work (left out of the
    /// curves).
    pub tail_work: Vec<(f64, f64)>,
}

/// The pad has let go where P first falls below this fraction of P_max after it: with friction the
/// normal pull's P(u) drops from P_max to under 1 nN within a few nm (the pad releasing), then the
/// rounded pad end drags along the substrate at under 2 % of P_max until the run's jump-off (its
/// lowest gap beyond 2.5 r0) about twice as far out; the tip law ends at the release.
pub const RELEASE_FRACTION: f64 = 0.02;

/// The tip laws from the spatula's drag and normal curves, the normal one fitted with `settings`.
pub fn fit_tip_laws(runs: &SpatulaRuns, settings: &PiecewiseSettings) -> anyhow::Result<TipLaws> {
    let (tangential, drag_normal_at_capacity, drag_u_at_capacity) = drag_law(&runs.drag)?;
    let curves = &runs.curves;
    let (normal, fit) = SpatulaLaw::fit_piecewise(curves, settings)?;
    Ok(TipLaws {
        normal,
        fit,
        normal_p_max: curves.iter().map(|c| (c.velocity, c.p_max)).collect(),
        tail_work: runs.tail_work.clone(),
        tangential,
        drag_normal_at_capacity,
        drag_u_at_capacity,
    })
}

/// A seta run of the study.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Variant {
    /// Name in the tables and the figure.
    pub name: &'static str,
    /// With the spatula's friction (the friction-fitted normal law and the tangential law);
    /// otherwise Fig. 5's law with tips free along the substrate (the paper's model).
    pub friction: bool,
    /// The protocol.
    pub protocol: SetaProtocol,
}

/// The variants (module docs): the paper's model and friction under the protocol with each drag
/// of [`DRAGS`] (the paper's model with the first only), friction under the plain pull.
pub fn variants() -> Vec<Variant> {
    let mut v = vec![Variant {
        name: "paper model, drag 5 um",
        friction: false,
        protocol: protocol(DRAGS[0]),
    }];
    for (name, drag) in [
        ("friction, drag 5 um", DRAGS[0]),
        ("friction, drag 0.5 um", DRAGS[1]),
    ] {
        v.push(Variant {
            name,
            friction: true,
            protocol: protocol(drag),
        });
    }
    v.push(Variant {
        name: "friction, plain pull",
        friction: true,
        protocol: plain_pull(),
    });
    v
}

/// The seta settings of the study: the 3-D figure's at [`VELOCITY`], no snapshots.
pub fn seta_settings() -> Seta3PullOffSettings {
    Seta3PullOffSettings {
        velocity: VELOCITY,
        ..Seta3PullOffSettings::default()
    }
}

/// The headline numbers of one seta run, per leg of the protocol.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SetaRow {
    /// The variant.
    pub variant: Variant,
    /// The largest push on the stalk top in the preload (the most negative normal force) \[N\].
    pub preload_force_n: f64,
    /// The largest shear force against the drag's direction in the drag \[N\] (0 without a drag).
    pub drag_shear_max_n: f64,
    /// The normal force there \[N\].
    pub drag_normal_at_shear_max_n: f64,
    /// Tips attached at the end of the drag.
    pub attached_end_of_drag: usize,
    /// Attached tips slipping at the end of the drag.
    pub slipping_end_of_drag: usize,
    /// The largest normal force of the pull leg \[N\] (NaN if no tip was attached in it).
    pub pull_normal_max_n: f64,
    /// The pull displacement (height of the top above its start) there \[m\].
    pub pull_u_at_normal_max_m: f64,
    /// The shear force there \[N\].
    pub pull_shear_at_normal_max_n: f64,
    /// The height of the top when the last tip let go \[m\] (NaN if one stayed).
    pub u_last_release_m: f64,
    /// The time the last tip let go \[s\] (NaN if one stayed).
    pub t_last_release_s: f64,
    /// Work dissipated by the tips' slip \[J\].
    pub slip_dissipated_j: f64,
    /// Energy ledger closure |T + U + D + W_eff - W_sup| / |W_sup| at the end.
    pub ledger_closure: f64,
    /// Accepted steps.
    pub steps: usize,
    /// Newton iterations.
    pub newton_iterations: usize,
    /// Wall time of the run \[s\] (one thread).
    pub wall_s: f64,
}

/// The 3-D tree of the friction study: the reference tree at its chosen 60 deg (the planar tree's
/// inclination), its stalk calibrated to omega_1. The friction figure was built and computed on it
/// before the 3-D figure's inclination was identified (38.23 deg, `reproduce::seta3d`); moving the
/// friction study to the identified tree (whose last tip lets go near 28 um, not 11.7 um) is open.
pub fn friction_geometry3() -> anyhow::Result<Seta3Geometry> {
    Ok(crate::seta3d::calibrated(&Seta3Geometry::reference())?.geometry)
}

/// Run one variant on `geometry` (the friction study's 3-D tree, [`friction_geometry3`], built once
/// by the caller).
pub fn run_variant(
    variant: &Variant,
    geometry: &Seta3Geometry,
    laws: &TipLaws,
    paper_law: &SpatulaLaw,
    progress: &mut dyn FnMut(f64),
) -> anyhow::Result<(SetaRow, Seta3PullOffResult)> {
    let (law, friction) = if variant.friction {
        (&laws.normal, Some(laws.tangential))
    } else {
        (paper_law, None)
    };
    let settings = seta_settings();
    let t = std::time::Instant::now();
    let r = run_seta3_protocol(
        geometry,
        law,
        friction,
        &settings,
        &variant.protocol,
        progress,
    )
    .map_err(|e| anyhow::anyhow!("seta variant {:?}: {e}", variant.name))?;
    let mut row = row(variant, &settings, &r)?;
    row.wall_s = t.elapsed().as_secs_f64();
    Ok((row, r))
}

/// The headline numbers of a run (`wall_s` 0: the caller sets it).
pub fn row(
    variant: &Variant,
    settings: &Seta3PullOffSettings,
    r: &Seta3PullOffResult,
) -> anyhow::Result<SetaRow> {
    let ([_, _], [t_preload, t_drag], _) = variant.protocol.motions(settings)?;
    let p = &r.protocol;
    let eps = 1e-9;
    let in_leg = |lo: f64, hi: f64| {
        p.iter()
            .filter(move |s| s.time >= lo * (1.0 - eps) && s.time <= hi * (1.0 + eps))
    };
    // a leg the protocol does not have reports 0 (not the round-off of the state at t = 0)
    let preload_force = if variant.protocol.preload > 0.0 {
        in_leg(0.0, t_preload).map(|s| s.normal).fold(0.0, f64::min)
    } else {
        0.0
    };
    // the shear against the drag's direction (f64::signum(0) is 1: no drag, no sign)
    let drag = variant.protocol.drag;
    let sign = if drag == 0.0 { 0.0 } else { drag.signum() };
    let drag_peak = in_leg(t_preload, t_drag)
        .filter(|_| sign != 0.0)
        .max_by(|a, b| (sign * a.shear).total_cmp(&(sign * b.shear)));
    let end_of_drag = in_leg(0.0, t_drag).next_back().unwrap_or(&p[0]);
    let pull_peak = in_leg(t_drag, f64::INFINITY)
        .filter(|s| s.attached > 0)
        .max_by(|a, b| a.normal.total_cmp(&b.normal));
    let last_release = p.iter().find(|s| s.attached == 0);
    let work = r.ledger.support_work.abs().max(f64::MIN_POSITIVE);
    Ok(SetaRow {
        variant: *variant,
        preload_force_n: preload_force,
        drag_shear_max_n: drag_peak.map_or(0.0, |s| sign * s.shear),
        drag_normal_at_shear_max_n: drag_peak.map_or(0.0, |s| s.normal),
        attached_end_of_drag: end_of_drag.attached,
        slipping_end_of_drag: end_of_drag.slipping,
        pull_normal_max_n: pull_peak.map_or(f64::NAN, |s| s.normal),
        pull_u_at_normal_max_m: pull_peak.map_or(f64::NAN, |s| s.u_y),
        pull_shear_at_normal_max_n: pull_peak.map_or(f64::NAN, |s| s.shear),
        u_last_release_m: last_release.map_or(f64::NAN, |s| s.u_y),
        t_last_release_s: last_release.map_or(f64::NAN, |s| s.time),
        slip_dissipated_j: p.last().map_or(0.0, |s| s.slip_dissipated),
        ledger_closure: r.ledger.balance().abs() / work,
        steps: r.stats.steps,
        newton_iterations: r.stats.iterations,
        wall_s: 0.0,
    })
}

/// Write `figures/friction/seta/`: the tip laws, the runs' table and curves, the plot, the
/// settings and the caption.
pub fn write(
    dir: &Path,
    laws: &TipLaws,
    runs: &[(SetaRow, Seta3PullOffResult)],
) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir)?;
    let mut curve_rows = Vec::new();
    for (k, (_, r)) in runs.iter().enumerate() {
        let mut last: Option<(f64, f64, f64)> = None;
        let n = r.protocol.len();
        for (i, s) in r.protocol.iter().enumerate() {
            // thinned: kept when the top has moved 50 nm or a force changed by 0.1 uN
            if let Some((x, y, f)) = last {
                let moved = (s.u_x - x).abs().max((s.u_y - y).abs());
                let changed = (s.normal - f).abs().max((s.shear - f).abs());
                if i + 1 < n && moved < 50e-9 && changed < 0.1e-6 {
                    continue;
                }
            }
            last = Some((s.u_x, s.u_y, s.normal));
            curve_rows.push(vec![
                k as f64,
                s.time,
                s.u_x,
                s.u_y,
                s.shear,
                s.normal,
                s.attached as f64,
                s.slipping as f64,
                s.slip_dissipated,
            ]);
        }
    }
    write_atomic(
        &dir.join("curves.csv"),
        csv_text(
            &[
                "variant",
                "time_s",
                "u_x_m",
                "u_y_m",
                "shear_n",
                "normal_n",
                "attached",
                "slipping",
                "slip_dissipated_j",
            ],
            &curve_rows,
        )
        .as_bytes(),
    )?;
    #[derive(serde::Serialize)]
    struct Summary<'a> {
        tip_laws: &'a TipLaws,
        runs: Vec<SetaRow>,
        autumn_adhesion_n: f64,
        autumn_shear_n: f64,
    }
    let rows: Vec<SetaRow> = runs.iter().map(|(r, _)| *r).collect();
    write_atomic(
        &dir.join("summary.json"),
        serde_json::to_string_pretty(&Summary {
            tip_laws: laws,
            runs: rows.clone(),
            autumn_adhesion_n: AUTUMN_ADHESION,
            autumn_shear_n: AUTUMN_SHEAR,
        })?
        .as_bytes(),
    )?;
    #[derive(serde::Serialize)]
    struct Resolved {
        seta: Seta3PullOffSettings,
        variants: Vec<Variant>,
        tangential: TipFrictionLaw,
        spatula_drag_angle_deg: f64,
    }
    write_atomic(
        &dir.join("scene.toml"),
        toml::to_string(&Resolved {
            seta: seta_settings(),
            variants: variants(),
            tangential: laws.tangential,
            spatula_drag_angle_deg: DRAG_ANGLE_DEG,
        })?
        .as_bytes(),
    )?;
    let series = |f: &dyn Fn(&cgcm::seta::pulloff3d::ProtocolSample) -> (f64, f64)| {
        runs.iter()
            .map(|(row, r)| Series::line(row.variant.name, r.protocol.iter().map(f).collect()))
            .collect::<Vec<_>>()
    };
    let a = Chart {
        title: "a. shear against the drag (top moved along -x)".into(),
        x_label: "drag -u_x [um]".into(),
        y_label: "shear [uN]".into(),
        series: series(&|s| (-s.u_x * 1e6, s.shear * 1e6)),
        ..Chart::default()
    };
    // up to 14 um of height: past the paper model's last release (11.7 um), before the free ringing
    let b = Chart {
        title: "b. normal force against the height of the top".into(),
        x_label: "height u_y [um]".into(),
        y_label: "normal [uN]".into(),
        series: runs
            .iter()
            .map(|(row, r)| {
                Series::line(
                    row.variant.name,
                    r.protocol
                        .iter()
                        .filter(|s| s.u_y <= 14e-6)
                        .map(|s| (s.u_y * 1e6, s.normal * 1e6))
                        .collect(),
                )
            })
            .collect(),
        ..Chart::default()
    };
    let c = Chart {
        title: "c. force path (shear, normal)".into(),
        x_label: "shear [uN]".into(),
        y_label: "normal [uN]".into(),
        series: series(&|s| (s.shear * 1e6, s.normal * 1e6)),
        ..Chart::default()
    };
    write_svg_atomic(&dir.join("seta_friction.svg"), |p| {
        write_svg(p, &[a, b, c], 520, 420)
    })?;
    let fig3 = crate::friction::fig3_p_max(&dir.join("../../fig3/pmax.csv"));
    write_atomic(
        &dir.join("README.md"),
        caption(laws, &rows, fig3.as_deref()).as_bytes(),
    )?;
    Ok(())
}

/// The caption, every number computed from the runs (and Fig. 3's committed P_max(v), if given).
pub fn caption(laws: &TipLaws, rows: &[SetaRow], fig3: Option<&[(f64, f64)]>) -> String {
    use std::fmt::Write;
    let un = |x: f64| x * 1e6;
    let nn = |x: f64| x * 1e9;
    let mut s = String::new();
    let identified = crate::seta3d::IDENTIFIED_INCLINATION_DEG;
    let _ = write!(
        s,
        "# Adhesive friction at the seta: preload, drag, pull (`reproduce --bin friction_seta`)\n\n\
         Beyond the paper. The 3-D seta of `figures/fig5` at its 60-deg reference inclination (16 tips of 32 \
         spatulae, stalk calibrated to omega_1 = 2.29e5 rad/s; the Fig. 5 tree stands at the identified {identified} deg, \
         and this study has not moved to it) under a protocol after the single-seta experiments of Autumn et al. \
         (Nature 405, 2000, 681): a small push towards the substrate, a drag along it (the stalk top moved \
         along -x, away from the tips, so the stalk's lean flattens), then the paper's pull away at \
         {VELOCITY} m/s. Autumn et al. measured about {:.0} uN of shear and {:.0} uN of adhesion per seta; \
         the paper (Sec. 5) quotes the 40 uN and names the neglect of friction as a likely cause of its \
         lower forces. **No number of this figure was calibrated to Autumn's**: the chain is the identified \
         spatula (figures/identify), its friction law of `figures/friction` (shifted Amontons, mu = {VARIANT_MU}, \
         chosen), the 3-D reference seta geometry (`cgcm::seta::geometry3d`), and the protocol below (chosen). Files: \
         `summary.json` (tip laws and runs), `curves.csv` (per variant: time, top displacement, shear, normal, \
         tips attached and slipping, slip dissipation; thinned to 50 nm or 0.1 uN), `scene.toml` (settings), \
         `seta_friction.svg`.\n\n",
        un(AUTUMN_SHEAR),
        un(AUTUMN_ADHESION),
    );
    let t = laws.tangential;
    let (tw_lo, tw_hi) = laws
        .tail_work
        .iter()
        .fold((f64::INFINITY, 0.0f64), |a, &(_, w)| {
            (a.0.min(w), a.1.max(w))
        });
    let _ = write!(
        s,
        "## The tip laws, measured on the spatula with friction\n\n\
         - **Along the substrate** (`cgcm::seta::tip_law::friction`): each spatula holds its tip by a \
         stick spring of stiffness k = {:.3} N/m up to the shear capacity T = {:.2} nN, then slides at T. \
         Both from the spatula pulled at {DRAG_ANGLE_DEG} deg to the substrate at {VELOCITY} m/s: T is its \
         largest tangential reaction before it lets go (normal reaction there {:.2} nN, at {:.1} nm of pull), \
         k the secant to T/2. Chosen: the capacity does not depend on the tip's normal force (the spatula's \
         own adhesion presses its pad), and a tip that lets go loses both forces.\n\
         - **Along the normal**: the piecewise law of Fig. 5 fitted to the spatula's normal pulls with \
         friction at the seven velocities, each up to the pad's release (P below {:.0} % of P_max after \
         it; the rounded end's drag beyond, {:.1}-{:.1} % of each pull's work, is left out). Fit RMS \
         {:.2} % of P_max, largest residual {:.1} % (the first slip event of the rise), fitted P_max within \
         {:.1} %.\n\n\
         | v [m/s] | spatula P_max with friction [nN] | frictionless (Fig. 3) [nN] | ratio |\n|---|---|---|---|\n",
        t.stiffness,
        nn(t.capacity),
        nn(laws.drag_normal_at_capacity),
        nn(laws.drag_u_at_capacity),
        RELEASE_FRACTION * 100.0,
        tw_lo * 100.0,
        tw_hi * 100.0,
        laws.fit.rms_rel * 100.0,
        laws.fit.max_rel * 100.0,
        laws.fit.p_max_rel * 100.0,
    );
    for &(v, p) in &laws.normal_p_max {
        let f3 = fig3.and_then(|f| f.iter().find(|x| x.0 == v)).map(|x| x.1);
        let _ = writeln!(
            s,
            "| {v} | {:.2} | {} | {} |",
            nn(p),
            f3.map_or("n/a".into(), |x| format!("{:.2}", nn(x))),
            f3.map_or("n/a".into(), |x| format!("{:.2}", p / x)),
        );
    }
    let spatulae = 16.0 * 32.0;
    let p01 = laws
        .normal_p_max
        .iter()
        .find(|x| x.0 == VELOCITY)
        .map_or(f64::NAN, |x| x.1);
    let _ = write!(
        s,
        "\nUpper bounds for {spatulae:.0} spatulae acting together: shear {spatulae:.0} T = {:.1} uN \
         ({:.0} % of Autumn's {:.0} uN), adhesion {spatulae:.0} P_max(0.1 m/s) = {:.1} uN ({:.0} % of {:.0} uN).\n\n",
        un(spatulae * t.capacity),
        100.0 * spatulae * t.capacity / AUTUMN_SHEAR,
        un(AUTUMN_SHEAR),
        un(spatulae * p01),
        100.0 * spatulae * p01 / AUTUMN_ADHESION,
        un(AUTUMN_ADHESION),
    );
    let pr = protocol(DRAGS[0]);
    let _ = write!(
        s,
        "## The seta runs\n\n\
         Protocol (chosen): a push of {:.2} um, a drag of {} um along -x, both at {} m/s with {:.2} um \
         ramps, \
         then the pull at {VELOCITY} m/s (ramped over the paper's 10 um) to 32 um above the start. Tips let go \
         at the normal law's jump-off, located in time (as in `figures/fig5`).\n\n\
         | variant | push [uN] | drag: largest shear [uN] (normal there) | tips attached after the drag (slipping) | pull: largest normal [uN] at height [um] (shear there) | last tip lets go at height [um] | slip dissipation [J] | ledger closure | steps | wall [s] |\n\
         |---|---|---|---|---|---|---|---|---|---|\n",
        un(pr.preload),
        DRAGS
            .iter()
            .map(|d| format!("{}", d * 1e6))
            .collect::<Vec<_>>()
            .join(" or "),
        pr.leg_velocity,
        un(pr.leg_ramp),
    );
    for r in rows {
        let has_drag = r.variant.protocol.drag != 0.0;
        let _ = writeln!(
            s,
            "| {} | {:.3} | {} | {} | {} | {} | {:.2e} | {:.1e} | {} | {:.0} |",
            r.variant.name,
            -un(r.preload_force_n) + 0.0, // + 0.0: a plain 0 without a push, not -0
            if has_drag {
                format!(
                    "{:.3} ({:.3})",
                    un(r.drag_shear_max_n),
                    un(r.drag_normal_at_shear_max_n)
                )
            } else {
                "no drag".into()
            },
            if has_drag {
                format!("{} ({})", r.attached_end_of_drag, r.slipping_end_of_drag)
            } else {
                "-".into()
            },
            if r.pull_normal_max_n.is_finite() {
                format!(
                    "{:.3} at {:.2} ({:.3})",
                    un(r.pull_normal_max_n),
                    un(r.pull_u_at_normal_max_m),
                    un(r.pull_shear_at_normal_max_n)
                )
            } else {
                "every tip let go in the drag".into()
            },
            if r.u_last_release_m.is_finite() {
                format!("{:.2}", un(r.u_last_release_m))
            } else {
                "none".into()
            },
            r.slip_dissipated_j,
            r.ledger_closure,
            r.steps,
            r.wall_s,
        );
    }
    let find = |name: &str| rows.iter().find(|r| r.variant.name == name);
    let _ = write!(s, "\n## What this says\n\n");
    if let (Some(paper), Some(plain)) =
        (find("paper model, drag 5 um"), find("friction, plain pull"))
    {
        let _ = writeln!(
            s,
            "- **Adhesion.** Friction at the tips raises the seta's pull-off force from {:.2} uN (the paper's \
             model, tips free along the substrate) to {:.2} uN under the plain pull, {:.1} times, and \
             {:.0} % of the {spatulae:.0}-spatula bound; that is {:.0} % of Autumn's {:.0} uN, against {:.1} % \
             without friction. Friction closes part of the gap the paper names, not all of it. It does so \
             through the tip law (the spatula's own pull-off force with friction is {:.1} times the \
             frictionless one at 0.1 m/s) and, we read, through stuck tips that cannot slide along the \
             substrate as the seta straightens, so it pulls on them more evenly.",
            un(paper.pull_normal_max_n),
            un(plain.pull_normal_max_n),
            plain.pull_normal_max_n / paper.pull_normal_max_n,
            100.0 * plain.pull_normal_max_n / (spatulae * p01),
            100.0 * plain.pull_normal_max_n / AUTUMN_ADHESION,
            un(AUTUMN_ADHESION),
            100.0 * paper.pull_normal_max_n / AUTUMN_ADHESION,
            fig3.and_then(|f| f.iter().find(|x| x.0 == VELOCITY))
                .map_or(f64::NAN, |x| p01 / x.1),
        );
    }
    let (u_jump_lo, u_jump_hi) = laws
        .normal_p_max
        .iter()
        .map(|&(v, _)| laws.normal.u_jump(v).0)
        .fold((f64::INFINITY, 0.0f64), |a, u| (a.0.min(u), a.1.max(u)));
    let drags: Vec<&SetaRow> = rows
        .iter()
        .filter(|r| r.variant.friction && r.variant.protocol.drag != 0.0)
        .collect();
    if !drags.is_empty() {
        let _ = writeln!(
            s,
            "- **Shear.** Dragged with friction, the seta carries at most {} uN of shear (drags of {} um): \
             {} % of Autumn's {:.0} uN and {} % of the {spatulae:.0}-spatula bound. {} \
             Without friction the shear is only the seta's inertia and damping ({:.3} uN at most).",
            drags
                .iter()
                .map(|r| format!("{:.2}", un(r.drag_shear_max_n)))
                .collect::<Vec<_>>()
                .join(" and "),
            drags
                .iter()
                .map(|r| format!("{}", r.variant.protocol.drag * 1e6))
                .collect::<Vec<_>>()
                .join(" and "),
            drags
                .iter()
                .map(|r| format!("{:.1}", 100.0 * r.drag_shear_max_n / AUTUMN_SHEAR))
                .collect::<Vec<_>>()
                .join(" and "),
            un(AUTUMN_SHEAR),
            drags
                .iter()
                .map(|r| format!("{:.0}", 100.0 * r.drag_shear_max_n / (spatulae * t.capacity)))
                .collect::<Vec<_>>()
                .join(" and "),
            if drags.iter().all(|r| r.slip_dissipated_j == 0.0) {
                format!(
                    "No tip slips: the tips' springs are far stiffer than the seta along the substrate, so \
                     the shear is the seta's own stiffness times the drag, and the bent seta lifts tips past \
                     the normal law's jump-off ({:.0}-{:.0} nm with friction) before any reaches its \
                     capacity ({} of 16 tips attached after the drags).",
                    nn(u_jump_lo),
                    nn(u_jump_hi),
                    drags
                        .iter()
                        .map(|r| r.attached_end_of_drag.to_string())
                        .collect::<Vec<_>>()
                        .join(" and "),
                )
            } else {
                format!(
                    "Tips slip in the drag (dissipating {} J).",
                    drags
                        .iter()
                        .map(|r| format!("{:.2e}", r.slip_dissipated_j))
                        .collect::<Vec<_>>()
                        .join(" and ")
                )
            },
            find("paper model, drag 5 um").map_or(f64::NAN, |r| un(r.drag_shear_max_n)),
        );
    }
    let _ = write!(
        s,
        "- **The push** is a displacement (0.1 um): the normal laws' compression stiffness (their initial \
         slope, continued linearly) turns it into {:.2} uN for the paper's law and {:.2} uN for the \
         friction law.\n\
         - **What the model leaves out.** In Autumn's experiments the drag is what builds the seta's shear; \
         here every spatula is attached from the start and a released tip never re-attaches, so a drag can \
         only load the tips and release them.\n\
         - **Energy ledger** (|T + U + D + W_eff - W_sup| / |W_sup| at the end): {}. Not resolved: the larger \
         values belong to the runs whose tips let go in the pull under large tangential forces. Candidates \
         are the numerical damping of Newmark's gamma = 0.6 (`cgcm::seta::pulloff3d`), which the ledger does not \
         count (5.5 % of a frictionless drag's small work in `tests/seta3d.rs`, 1.4e-4 with gamma = 1/2), \
         and the trapezoid of the tip forces across the releases.\n\n\
         Verification: the tip's return mapping, tangent (finite differences), history, release and \
         errors (`tests/tip_law.rs`); a drag of the coarse 3-D seta in steady sliding carries 16 x 32 T \
         to 1.2e-4, the frictionless drag none, the ledger closes to 4.6e-4 (`tests/seta3d.rs`); a \
         protocol without push and drag is the paper's pull (same steps and releases).\n",
        find("paper model, drag 5 um").map_or(f64::NAN, |r| -un(r.preload_force_n)),
        find("friction, drag 5 um").map_or(f64::NAN, |r| -un(r.preload_force_n)),
        rows.iter()
            .map(|r| format!("{} {:.1e}", r.variant.name, r.ledger_closure))
            .collect::<Vec<_>>()
            .join(", "),
    );
    s
}
