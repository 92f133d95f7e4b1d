//! Adhesive friction at the spatula level: the spatula of Fig. 3 pulled at an angle, with and
//! without the coupled adhesion-friction law ([`cgcm::adhesion::friction`]), `figures/friction/`.
//!
//! The study (all at v = 0.1 m/s, the tape-neck spatula, the figures' default fidelity):
//!
//! - **pull-angle sweep**: the shaft end moved along the pull angle `theta` to the substrate
//!   ([`cgcm::protocol::pull_direction`]: below 90 deg the pull drags the pad behind it, above it
//!   pulls over the pad), for `theta` in [`PULL_ANGLES_DEG`], frictionless (the paper's model) and
//!   with the shifted-Amontons threshold at each coefficient of [`FRICTION_COEFFICIENTS`];
//! - **shaft-angle and pad-thickness variants** ([`SHAFT_ANGLES_DEG`], [`THICKNESS_SCALES`]) at
//!   [`VARIANT_PULL_ANGLES_DEG`] with `mu = 0.3`: whether the angle at which the pad lets go
//!   depends on the pull angle (Gouravaraju, Sauer & Gautam, J. Adhesion 97 (2021) 1234: for thin
//!   pads a critical detachment angle independent of pull and shaft angle);
//! - **penalty check** ([`PENALTY_CHECK`]): the stick penalty ten times softer and stiffer than
//!   [`PENALTY`], at two pull angles.
//!
//! Each run's numbers: P_max along the pull and the reaction's normal and tangential components
//! there, the angle of the reaction, the pad's angle ([`cgcm::pulloff::PullOffSample::pad_angle`])
//! at P_max and at release (the last attached sample), the friction's dissipated work and the
//! energy ledger's closure.

use crate::output::{csv_text, read_numeric_csv, write_atomic, write_svg_atomic};
use crate::svg::{write_svg, Chart, Series};
use cgcm::adhesion::friction::{FrictionLaw, SlidingThreshold};
use cgcm::adhesion::MomentTreatment;
use cgcm::geometry::spatula::SpatulaGeometry;
use cgcm::pulloff::{run_pulloff, PullOffResult, PullOffSettings};
use rayon::prelude::*;
use std::path::Path;

/// Pull-off velocity of the study [m/s] (Fig. 2's; the rate effect is Fig. 3's subject).
pub const VELOCITY: f64 = 0.1;

/// Pull angles of the sweep \[deg\].
pub const PULL_ANGLES_DEG: [f64; 10] = [
    15.0, 30.0, 45.0, 60.0, 75.0, 90.0, 105.0, 120.0, 135.0, 150.0,
];

/// Friction coefficients of the shifted-Amontons threshold (chosen; the paper gives none, and no
/// measured value for the spatula's keratin is used here: 0.3 is the value of the Kendall peel
/// check, `tests/friction/kendall.rs`, and 0.1 shows the sensitivity).
pub const FRICTION_COEFFICIENTS: [f64; 2] = [0.1, 0.3];

/// The coefficient of the variants and the penalty check.
pub const VARIANT_MU: f64 = 0.3;

/// Pull angles of the shaft-angle and thickness variants \[deg\].
pub const VARIANT_PULL_ANGLES_DEG: [f64; 4] = [30.0, 60.0, 90.0, 120.0];

/// Shaft angles of the variants \[deg\] (the identified spatula's is 33 deg; at 20 deg the neck's
/// lower corner starts inside the substrate, so the initial equilibrium cannot be solved).
pub const SHAFT_ANGLES_DEG: [f64; 2] = [45.0, 60.0];

/// Scales of the tape thickness (neck and pad) of the variants.
pub const THICKNESS_SCALES: [f64; 3] = [0.25, 0.5, 2.0];

/// A family of the study that changes one field of the spatula, at [`VARIANT_PULL_ANGLES_DEG`]
/// with [`VARIANT_MU`].
pub struct Variant {
    /// The family's name ([`Case::family`]).
    pub family: &'static str,
    /// The values the field takes.
    pub values: &'static [f64],
    /// The field of a case.
    pub get: fn(&Case) -> f64,
    /// Set the field.
    pub set: fn(&mut Case, f64),
    /// The legend of one value in the figure.
    pub legend: fn(f64) -> String,
}

/// The shaft-angle and pad-thickness variants.
pub const VARIANTS: [Variant; 2] = [
    Variant {
        family: "shaft",
        values: &SHAFT_ANGLES_DEG,
        get: shaft_angle_of,
        set: set_shaft_angle,
        legend: shaft_legend,
    },
    Variant {
        family: "thickness",
        values: &THICKNESS_SCALES,
        get: thickness_of,
        set: set_thickness,
        legend: thickness_legend,
    },
];

fn shaft_angle_of(c: &Case) -> f64 {
    c.shaft_angle_deg
}
fn set_shaft_angle(c: &mut Case, v: f64) {
    c.shaft_angle_deg = v;
}
fn shaft_legend(v: f64) -> String {
    format!("shaft {v} deg")
}
fn thickness_of(c: &Case) -> f64 {
    c.thickness_scale
}
fn set_thickness(c: &mut Case, v: f64) {
    c.thickness_scale = v;
}
fn thickness_legend(v: f64) -> String {
    format!("h x {v}")
}

/// Tangential stick penalty per contact area [Pa/m]. Measured (`PENALTY_CHECK`, and probes at
/// 1e17): P_max at 45 and 90 deg changes by 5-7 % from 1e17 to 1e18 and by 0.5-0.9 % from 1e18 to
/// 1e19; the figure's value 1e19 is within 0.06-0.12 % of 1e20, which costs 2.0-2.3 times the
/// Newton iterations.
pub const PENALTY: f64 = 1e19;

/// The penalty check: `(pull angle [deg], penalty [Pa/m])` with [`VARIANT_MU`].
pub const PENALTY_CHECK: [(f64, f64); 4] = [(45.0, 1e18), (45.0, 1e20), (90.0, 1e18), (90.0, 1e20)];

/// Pull angles of the energy-ledger check \[deg\] (frictionless and [`VARIANT_MU`], the line load
/// with its consistent moment).
pub const LEDGER_PULL_ANGLES_DEG: [f64; 2] = [30.0, 90.0];

/// Pull angles of the refinement check \[deg\] (with [`VARIANT_MU`]: the pad, pad-end and neck
/// meshes twice as fine, and the largest pull per step halved).
pub const REFINEMENT_PULL_ANGLES_DEG: [f64; 2] = [45.0, 90.0];

/// One run of the study.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Case {
    /// Which part of the study: `sweep`, `shaft`, `thickness`, `penalty`, `ledger` or
    /// `refinement`.
    pub family: &'static str,
    /// Pull angle to the substrate \[deg\].
    pub pull_angle_deg: f64,
    /// Friction coefficient (0: frictionless, no friction effect built).
    pub friction_coefficient: f64,
    /// Shaft angle \[deg\].
    pub shaft_angle_deg: f64,
    /// Scale of the tape thickness.
    pub thickness_scale: f64,
    /// Stick penalty [Pa/m].
    pub penalty: f64,
    /// The line load with its consistent moment (conservative) instead of the paper's
    /// (moment neglected, not conservative): the `ledger` family, whose energy ledger can close.
    pub consistent_moment: bool,
    /// Factor on the pad's, its rounded end's and the neck's element counts (the `refinement`
    /// family: 2).
    pub mesh_factor: usize,
    /// Factor on the largest pull per time step, 0.25 nm (the `refinement` family: 0.5).
    pub step_factor: f64,
}

impl Case {
    /// The spatula: the tape-neck spatula with this case's shaft angle and tape thickness.
    pub fn geometry(&self) -> SpatulaGeometry {
        let mut g = SpatulaGeometry::tape_neck();
        g.shaft_angle = self.shaft_angle_deg.to_radians();
        g.pad_thickness_heel *= self.thickness_scale;
        g.pad_thickness_tip *= self.thickness_scale;
        g.neck_thickness_top *= self.thickness_scale;
        g.pad_elements *= self.mesh_factor;
        g.pad_end_elements *= self.mesh_factor;
        g.neck_elements *= self.mesh_factor;
        g
    }

    /// The pull-off settings: the figures' defaults at [`VELOCITY`], the pull angle, the friction
    /// law if any, and a stop 10 nm after jump-off (low pull angles move far before the pad lets go).
    pub fn settings(&self) -> PullOffSettings {
        let defaults = PullOffSettings::default();
        PullOffSettings {
            velocity: VELOCITY,
            max_displacement_step: defaults.max_displacement_step * self.step_factor,
            pull_angle: self.pull_angle_deg.to_radians(),
            end_displacement: 3000e-9,
            stop_at_jump_off: true,
            friction: (self.friction_coefficient > 0.0).then_some(FrictionLaw {
                threshold: SlidingThreshold::ShiftedAmontons {
                    friction_coefficient: self.friction_coefficient,
                },
                penalty: self.penalty,
            }),
            moment: if self.consistent_moment {
                MomentTreatment::Consistent
            } else {
                MomentTreatment::Neglected
            },
            ..defaults
        }
    }
}

/// Every case of the study, in the order of the tables.
pub fn cases() -> Vec<Case> {
    let base = Case {
        family: "sweep",
        pull_angle_deg: 90.0,
        friction_coefficient: 0.0,
        shaft_angle_deg: cgcm::geometry::spatula::SpatulaGeometry::tape_neck()
            .shaft_angle
            .to_degrees()
            .round(),
        thickness_scale: 1.0,
        penalty: PENALTY,
        consistent_moment: false,
        mesh_factor: 1,
        step_factor: 1.0,
    };
    let mut out = Vec::new();
    for mu in std::iter::once(0.0).chain(FRICTION_COEFFICIENTS) {
        for theta in PULL_ANGLES_DEG {
            out.push(Case {
                pull_angle_deg: theta,
                friction_coefficient: mu,
                ..base
            });
        }
    }
    for variant in &VARIANTS {
        for &value in variant.values {
            for theta in VARIANT_PULL_ANGLES_DEG {
                let mut case = Case {
                    family: variant.family,
                    pull_angle_deg: theta,
                    friction_coefficient: VARIANT_MU,
                    ..base
                };
                (variant.set)(&mut case, value);
                out.push(case);
            }
        }
    }
    for (theta, penalty) in PENALTY_CHECK {
        out.push(Case {
            family: "penalty",
            pull_angle_deg: theta,
            friction_coefficient: VARIANT_MU,
            penalty,
            ..base
        });
    }
    for theta in REFINEMENT_PULL_ANGLES_DEG {
        for (mesh_factor, step_factor) in [(2, 1.0), (1, 0.5)] {
            out.push(Case {
                family: "refinement",
                pull_angle_deg: theta,
                friction_coefficient: VARIANT_MU,
                mesh_factor,
                step_factor,
                ..base
            });
        }
    }
    for mu in [0.0, VARIANT_MU] {
        for theta in LEDGER_PULL_ANGLES_DEG {
            out.push(Case {
                family: "ledger",
                pull_angle_deg: theta,
                friction_coefficient: mu,
                consistent_moment: true,
                ..base
            });
        }
    }
    out
}

/// The headline numbers of one run.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Row {
    /// The case.
    #[serde(flatten)]
    pub case: Case,
    /// P_max: the largest force along the pull before jump-off \[N\].
    pub p_max_n: f64,
    /// The reaction's component normal to the substrate at P_max \[N\].
    pub p_normal_n: f64,
    /// The reaction's component along the substrate at P_max, positive towards `-x` (the side
    /// the pull angle is measured from) \[N\].
    pub p_tangential_n: f64,
    /// Angle of the reaction to the substrate at P_max, measured as the pull angle \[deg\].
    pub force_angle_at_p_max_deg: f64,
    /// Pull displacement at P_max \[m\].
    pub u_at_p_max_m: f64,
    /// Jump-off displacement (the pad's lowest gap beyond 2.5 r0) \[m\].
    pub u_jump_m: f64,
    /// The pad's angle at P_max \[deg\] (NaN while the heel is attached).
    pub pad_angle_at_p_max_deg: f64,
    /// The pad's angle in the last attached sample \[deg\].
    pub pad_angle_at_release_deg: f64,
    /// Work dissipated by friction up to the end of the run \[J\].
    pub friction_dissipated_j: f64,
    /// Energy ledger closure: the largest change of `kinetic + strain + adhesion + dissipated
    /// (damping and friction) - external work` over the run (the integrator's
    /// `max_balance_error`), relative to the largest external work.
    pub ledger_closure: f64,
    /// The same up to P_max, from the state after the first step.
    pub ledger_closure_to_p_max: f64,
    /// The largest external work of the run \[J\].
    pub external_work_j: f64,
    /// Accepted time steps.
    pub steps: usize,
    /// Newton iterations.
    pub newton_iterations: usize,
}

/// Run one case.
pub fn run_case(case: &Case) -> anyhow::Result<(Row, PullOffResult)> {
    let r = run_pulloff(&case.geometry(), &case.settings(), &mut |_| {}).map_err(|e| {
        anyhow::anyhow!(
            "{} case at pull angle {} deg, mu = {}: {e}",
            case.family,
            case.pull_angle_deg,
            case.friction_coefficient
        )
    })?;
    let a = r.analysis;
    let s = &r.curve.samples;
    let at = s
        .iter()
        .find(|x| x.u == a.u_at_p_max)
        .expect("P_max is a sample");
    let release = s.iter().take_while(|x| x.u < a.u_jump).last().unwrap_or(at);
    let work = s
        .iter()
        .map(|x| x.energies.external_work.abs())
        .fold(0.0, f64::max);
    let closure = r.stats.max_balance_error / work;
    let b1 = s[1].energies.balance();
    let closure_to_peak = s
        .iter()
        .skip(1)
        .filter(|x| x.u <= a.u_at_p_max)
        .map(|x| (x.energies.balance() - b1).abs())
        .fold(0.0, f64::max)
        / work;
    let [rx, ry] = at.reaction;
    let row = Row {
        case: *case,
        p_max_n: a.p_max,
        p_normal_n: ry,
        p_tangential_n: -rx,
        force_angle_at_p_max_deg: ry.atan2(-rx).to_degrees(),
        u_at_p_max_m: a.u_at_p_max,
        u_jump_m: a.u_jump,
        pad_angle_at_p_max_deg: at.pad_angle.to_degrees(),
        pad_angle_at_release_deg: release.pad_angle.to_degrees(),
        friction_dissipated_j: r.friction.map_or(0.0, |f| f.dissipated),
        ledger_closure: closure,
        ledger_closure_to_p_max: closure_to_peak,
        external_work_j: work,
        steps: r.stats.steps,
        newton_iterations: r.stats.newton_iterations,
    };
    Ok((row, r))
}

/// Run every case in parallel (each run is independent and deterministic).
pub fn run_all(cases: &[Case]) -> anyhow::Result<Vec<(Row, PullOffResult)>> {
    cases.par_iter().map(run_case).collect()
}

/// The CSV columns of [`Row`] (the family as its index in [`FAMILIES`]).
pub const COLUMNS: [&str; 24] = [
    "family",
    "consistent_moment",
    "mesh_factor",
    "step_factor",
    "pull_angle_deg",
    "friction_coefficient",
    "shaft_angle_deg",
    "thickness_scale",
    "penalty_pa_m",
    "p_max_n",
    "p_normal_n",
    "p_tangential_n",
    "force_angle_at_p_max_deg",
    "u_at_p_max_m",
    "u_jump_m",
    "pad_angle_at_p_max_deg",
    "pad_angle_at_release_deg",
    "friction_dissipated_j",
    "ledger_closure",
    "ledger_closure_to_p_max",
    "external_work_j",
    "steps",
    "newton_iterations",
    "p_max_ratio_to_frictionless",
];

/// The families in the order of the CSV's `family` column.
pub const FAMILIES: [&str; 6] = [
    "sweep",
    "shaft",
    "thickness",
    "penalty",
    "ledger",
    "refinement",
];

/// The frictionless sweep's P_max at the same pull angle (NaN if none).
fn frictionless_p_max(rows: &[Row], theta: f64) -> f64 {
    find(rows, "sweep", 0.0, theta).map_or(f64::NAN, |r| r.p_max_n)
}

/// The table rows of `rows` as CSV numbers ([`COLUMNS`]).
pub fn table(rows: &[Row]) -> Vec<Vec<f64>> {
    rows.iter()
        .map(|r| {
            let c = r.case;
            let family = FAMILIES.iter().position(|f| *f == c.family).unwrap_or(9) as f64;
            let ratio = if c.family == "sweep" {
                r.p_max_n / frictionless_p_max(rows, c.pull_angle_deg)
            } else {
                f64::NAN
            };
            vec![
                family,
                f64::from(u8::from(c.consistent_moment)),
                c.mesh_factor as f64,
                c.step_factor,
                c.pull_angle_deg,
                c.friction_coefficient,
                c.shaft_angle_deg,
                c.thickness_scale,
                c.penalty,
                r.p_max_n,
                r.p_normal_n,
                r.p_tangential_n,
                r.force_angle_at_p_max_deg,
                r.u_at_p_max_m,
                r.u_jump_m,
                r.pad_angle_at_p_max_deg,
                r.pad_angle_at_release_deg,
                r.friction_dissipated_j,
                r.ledger_closure,
                r.ledger_closure_to_p_max,
                r.external_work_j,
                r.steps as f64,
                r.newton_iterations as f64,
                ratio,
            ]
        })
        .collect()
}

/// Pull angles whose P(u) the figure's curves panel and `curves.csv` hold \[deg\].
pub const CURVE_ANGLES_DEG: [f64; 3] = [30.0, 90.0, 120.0];

/// Write `figures/friction/`: the table, the curves, the plot, the settings and the caption.
pub fn write(dir: &Path, runs: &[(Row, PullOffResult)]) -> anyhow::Result<()> {
    let rows: Vec<Row> = runs.iter().map(|(r, _)| *r).collect();
    write_atomic(
        &dir.join("angle_sweep.csv"),
        csv_text(&COLUMNS, &table(&rows)).as_bytes(),
    )?;
    let curve_runs: Vec<&(Row, PullOffResult)> = runs
        .iter()
        .filter(|(r, _)| {
            r.case.family == "sweep"
                && (r.case.friction_coefficient == 0.0 || r.case.friction_coefficient == VARIANT_MU)
                && CURVE_ANGLES_DEG.contains(&r.case.pull_angle_deg)
        })
        .collect();
    let mut curve_rows = Vec::new();
    for (row, r) in &curve_runs {
        let scale = r
            .curve
            .samples
            .iter()
            .map(|q| q.p.abs())
            .fold(0.0, f64::max);
        let mut last: Option<(f64, f64)> = None;
        let n = r.curve.samples.len();
        for (k, q) in r.curve.samples.iter().enumerate() {
            // Thinned for size: a sample is kept when the pull has moved 0.2 nm or P has
            // changed by 1 % of its largest value since the last kept one (and the last).
            if let Some((u, p)) = last {
                if k + 1 < n && (q.u - u).abs() < 0.2e-9 && (q.p - p).abs() < 0.01 * scale {
                    continue;
                }
            }
            last = Some((q.u, q.p));
            curve_rows.push(vec![
                row.case.pull_angle_deg,
                row.case.friction_coefficient,
                q.u,
                q.p,
                q.reaction[0],
                q.reaction[1],
                q.min_gap,
                q.pad_angle.to_degrees(),
                q.friction_dissipated,
            ]);
        }
    }
    write_atomic(
        &dir.join("curves.csv"),
        csv_text(
            &[
                "pull_angle_deg",
                "friction_coefficient",
                "u_m",
                "p_n",
                "reaction_x_n",
                "reaction_y_n",
                "min_gap_m",
                "pad_angle_deg",
                "friction_dissipated_j",
            ],
            &curve_rows,
        )
        .as_bytes(),
    )?;
    write_atomic(
        &dir.join("summary.json"),
        serde_json::to_string_pretty(&rows)?.as_bytes(),
    )?;
    #[derive(serde::Serialize)]
    struct Resolved {
        geometry: SpatulaGeometry,
        settings_at_45_deg_with_friction: PullOffSettings,
        cases: Vec<Case>,
    }
    let example = rows
        .iter()
        .find(|r| r.case.family == "sweep" && r.case.friction_coefficient == VARIANT_MU)
        .map(|r| r.case)
        .unwrap_or(rows[0].case);
    let resolved = Resolved {
        geometry: SpatulaGeometry::tape_neck(),
        settings_at_45_deg_with_friction: Case {
            pull_angle_deg: 45.0,
            ..example
        }
        .settings(),
        cases: rows.iter().map(|r| r.case).collect(),
    };
    write_atomic(
        &dir.join("scene.toml"),
        toml::to_string(&resolved)?.as_bytes(),
    )?;

    let sweep = |mu: f64, f: &dyn Fn(&Row) -> f64| -> Vec<(f64, f64)> {
        rows.iter()
            .filter(|r| r.case.family == "sweep" && r.case.friction_coefficient == mu)
            .map(|r| (r.case.pull_angle_deg, f(r)))
            .filter(|p| p.1.is_finite())
            .collect()
    };
    let label = |mu: f64| {
        if mu == 0.0 {
            "frictionless".to_string()
        } else {
            format!("mu = {mu}")
        }
    };
    let mut a = Chart {
        title: "a. P_max along the pull".into(),
        x_label: "pull angle [deg]".into(),
        y_label: "P_max [nN]".into(),
        ..Chart::default()
    };
    for mu in std::iter::once(0.0).chain(FRICTION_COEFFICIENTS) {
        a.series
            .push(Series::line(label(mu), sweep(mu, &|r| r.p_max_n * 1e9)));
    }
    // The frictionless closed form, sin(theta) P_max,normal(v sin(theta)), with Fig. 3's committed
    // P_max(v) interpolated linearly in v (where fig3 has been generated).
    let fig3 = fig3_rows(&dir.join("../fig3/pmax.csv"));
    if let Some(normal) = fig3.as_deref().map(p_max_points) {
        let pts = PULL_ANGLES_DEG
            .iter()
            .filter_map(|&t| {
                let s = t.to_radians().sin();
                interpolate(&normal, VELOCITY * s).map(|p| (t, s * p * 1e9))
            })
            .collect();
        a.series
            .push(Series::markers("sin(theta) P_max,fig3(v sin(theta))", pts));
    }
    let mut b = Chart {
        title: "b. pad angle at release".into(),
        x_label: "pull angle [deg]".into(),
        y_label: "pad angle [deg]".into(),
        ..Chart::default()
    };
    for mu in [0.0, VARIANT_MU] {
        b.series.push(Series::line(
            label(mu),
            sweep(mu, &|r| r.pad_angle_at_release_deg),
        ));
    }
    for variant in &VARIANTS {
        for &value in variant.values {
            let pts = rows
                .iter()
                .filter(|r| r.case.family == variant.family && (variant.get)(&r.case) == value)
                .map(|r| (r.case.pull_angle_deg, r.pad_angle_at_release_deg))
                .filter(|p| p.1.is_finite())
                .collect();
            b.series.push(Series::markers(
                format!("mu = {VARIANT_MU}, {}", (variant.legend)(value)),
                pts,
            ));
        }
    }
    let mut c = Chart {
        title: "c. P(u) along the pull".into(),
        x_label: "pull displacement u [nm]".into(),
        y_label: "P [nN]".into(),
        ..Chart::default()
    };
    for (row, r) in &curve_runs {
        let end = if row.u_jump_m.is_finite() {
            row.u_jump_m
        } else {
            f64::INFINITY
        };
        c.series.push(Series::line(
            format!(
                "{} deg, {}",
                row.case.pull_angle_deg,
                label(row.case.friction_coefficient)
            ),
            r.curve
                .samples
                .iter()
                .filter(|q| q.u <= end)
                .map(|q| (q.u * 1e9, q.p * 1e9))
                .collect(),
        ));
    }
    write_svg_atomic(&dir.join("friction.svg"), |p| {
        write_svg(p, &[a, b, c], 520, 420)
    })?;
    write_atomic(
        &dir.join("README.md"),
        caption(&rows, fig3.as_deref()).as_bytes(),
    )?;
    Ok(())
}

/// Fig. 3's committed `(v, P_max)` rows, if the file is there.
pub fn fig3_p_max(path: &Path) -> Option<Vec<(f64, f64)>> {
    fig3_rows(path).as_deref().map(p_max_points)
}

/// The `(v, P_max)` points of Fig. 3's `[v, P_max, u_jump]` rows.
fn p_max_points(rows: &[[f64; 3]]) -> Vec<(f64, f64)> {
    rows.iter().map(|r| (r[0], r[1])).collect()
}

/// Fig. 3's committed `[v, P_max, u_jump]` rows, if the file is there.
pub fn fig3_rows(path: &Path) -> Option<Vec<[f64; 3]>> {
    path.exists().then(|| {
        read_numeric_csv(path)
            .iter()
            .map(|r| [r[0], r[1], r[3]])
            .collect()
    })
}

/// Linear interpolation in `x` of sorted `(x, y)` points (None outside them).
fn interpolate(points: &[(f64, f64)], x: f64) -> Option<f64> {
    points.windows(2).find_map(|w| {
        let ((x0, y0), (x1, y1)) = (w[0], w[1]);
        (x0 <= x && x <= x1).then(|| y0 + (y1 - y0) * (x - x0) / (x1 - x0))
    })
}

/// The run of `family` with friction coefficient `mu` at pull angle `theta` (the first, for
/// families with more runs there).
fn find<'a>(rows: &'a [Row], family: &str, mu: f64, theta: f64) -> Option<&'a Row> {
    rows.iter().find(|r| {
        r.case.family == family
            && r.case.friction_coefficient == mu
            && r.case.pull_angle_deg == theta
    })
}

/// The range `min-max` of `values` with `digits` decimals.
fn range(values: impl Iterator<Item = f64>, digits: usize) -> String {
    let v: Vec<f64> = values.filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return "n/a".into();
    }
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    format!("{lo:.digits$}-{hi:.digits$}")
}

/// The range `min-max` of `values` in scientific notation.
fn range_e(values: impl Iterator<Item = f64>) -> String {
    let v: Vec<f64> = values.filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return "n/a".into();
    }
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    format!("{lo:.1e} to {hi:.1e}")
}

/// The figure's caption, every number computed from `rows` (and Fig. 3's committed
/// `[v, P_max, u_jump]`, if given).
pub fn caption(rows: &[Row], fig3: Option<&[[f64; 3]]>) -> String {
    let mut s = String::new();
    let sweep = |mu: f64| -> Vec<&Row> {
        rows.iter()
            .filter(|r| r.case.family == "sweep" && r.case.friction_coefficient == mu)
            .collect()
    };
    s.push_str(
        "# Adhesive friction: the spatula pulled at an angle\n\n\
         `cargo run --release -p reproduce --bin friction` regenerates this folder: \
         `angle_sweep.csv` (one row per run; `family` 0 = pull-angle sweep, 1 = shaft angle, \
         2 = pad thickness, 3 = penalty check, 4 = energy ledger with the consistent moment, \
         5 = mesh and step refinement; `p_max_ratio_to_frictionless` for the sweep), \
         `curves.csv` (P(u) and the reaction at 30, 90 and 120 deg, frictionless and mu = 0.3, \
         thinned to a sample per 0.2 nm of pull or 1 % change of P), `summary.json`, \
         `scene.toml` (the resolved settings), `friction.svg`.\n\n\
         The identified tape-neck spatula of Fig. 3 at v = 0.1 m/s. Its shaft end is moved at the \
         pull angle theta to the substrate, measured on the shaft's side: theta < 90 deg drags the \
         pad behind the pull, theta > 90 deg pulls over the pad; 90 deg is the paper's pull. \
         Friction is the shifted-Amontons law of `cgcm::adhesion::friction` (threshold \
         mu (T(g) - T_min) on the contact face, tensile part included; stick penalty \
         1e19 Pa/m). **Nothing here was calibrated**: the spatula is Fig. 3's, and mu, the \
         penalty and the variants are chosen. The paper has no friction (Sec. 4: \"will be \
         included in future modeling\"), so there is no paper value to set beside these numbers; \
         the references are a closed form (frictionless pull) and the qualitative claims of \
         Gouravaraju, Sauer & Gautam (J. Adhesion 97, 2021, 1234-1254; and their 2019 preprint \
         arXiv:1901.11505), whose numbers are not reproduced.\n\n",
    );
    // a. Frictionless: the pull at an angle is the normal pull at v sin(theta), translated.
    let free = sweep(0.0);
    s.push_str("## a. Frictionless: the pull at an angle is the normal pull, translated\n\n");
    s.push_str(
        "Without friction nothing holds the pad along the substrate, so the spatula follows the \
         shaft end's tangential motion as a rigid translation (which neither the strain, the \
         stiffness-proportional damping nor the gap-dependent adhesion sees) and only the \
         normal component of the pull, at v sin(theta), peels it: \
         P_max(theta) = sin(theta) P_max,normal(v sin(theta)) and u_jump = \
         u_jump,normal(v sin(theta)) / sin(theta). The tangential reaction at P_max is ",
    );
    s.push_str(&format!(
        "at most {:.3} nN in magnitude ({:.2} % of that run's P_max).",
        free.iter()
            .map(|r| r.p_tangential_n.abs() * 1e9)
            .fold(0.0, f64::max),
        free.iter()
            .map(|r| 100.0 * r.p_tangential_n.abs() / r.p_max_n)
            .fold(0.0, f64::max)
    ));
    if let Some(r30) = free.iter().find(|r| r.case.pull_angle_deg == 30.0) {
        s.push_str(&format!(
            " At 30 deg (v sin(theta) = 0.05 m/s): P_max / sin(theta) = {:.4} nN and \
             u_jump sin(theta) = {:.2} nm",
            r30.p_max_n / 0.5 * 1e9,
            r30.u_jump_m * 0.5 * 1e9
        ));
        if let Some(n) = fig3.and_then(|f| f.iter().find(|r| r[0] == 0.5 * VELOCITY)) {
            s.push_str(&format!(
                ", against Fig. 3's normal pull at 0.05 m/s, {:.4} nN and {:.2} nm \
                 (`figures/fig3/pmax.csv`)",
                n[1] * 1e9,
                n[2] * 1e9
            ));
        }
        s.push_str(
            "; `tests/friction/angle.rs` checks the relation at 30 deg and 0.2 m/s against the \
             normal pull at 0.1 m/s.",
        );
    }
    if let Some(fig3) = fig3 {
        let normal = p_max_points(fig3);
        let misses: Vec<f64> = free
            .iter()
            .filter_map(|r| {
                let sn = r.case.pull_angle_deg.to_radians().sin();
                interpolate(&normal, VELOCITY * sn).map(|p| r.p_max_n / (sn * p) - 1.0)
            })
            .collect();
        s.push_str(&format!(
            " At every pull angle of the sweep, against sin(theta) times Fig. 3's P_max \
             interpolated linearly in v (panel a's markers; the interpolation's own error \
             included): within {:.2} %.",
            100.0 * misses.iter().map(|m| m.abs()).fold(0.0, f64::max)
        ));
    }
    s.push_str(&format!(
        " The pad's angle at release is {} deg at every pull angle: with the pad free to slide, \
         the detachment angle is set by the spatula, not by the pull.\n\n",
        range(free.iter().map(|r| r.pad_angle_at_release_deg), 1)
    ));
    // Table of the sweep.
    s.push_str("## b. The pull-angle sweep\n\n");
    s.push_str(
        "| theta [deg] | P_max, frictionless [nN] | P_max, mu = 0.1 [nN] | P_max, mu = 0.3 [nN] | \
         ratio (0.3 / frictionless) | mu = 0.3: normal / tangential at P_max [nN] | reaction angle [deg] | \
         pad angle at P_max / at release [deg] | u at P_max / u_jump [nm] |\n\
         |---|---|---|---|---|---|---|---|---|\n",
    );
    for theta in PULL_ANGLES_DEG {
        let p = |mu: f64| find(rows, "sweep", mu, theta).map(|r| r.p_max_n * 1e9);
        let f = find(rows, "sweep", VARIANT_MU, theta);
        let fmt = |x: Option<f64>| x.map_or("-".into(), |v| format!("{v:.2}"));
        if let Some(f) = f {
            s.push_str(&format!(
                "| {theta} | {} | {} | {} | {:.2} | {:.2} / {:.2} | {:.1} | {:.1} / {:.1} | {:.1} / {:.1} |\n",
                fmt(p(0.0)),
                fmt(p(0.1)),
                fmt(p(0.3)),
                f.p_max_n * 1e9 / p(0.0).unwrap_or(f64::NAN),
                f.p_normal_n * 1e9,
                f.p_tangential_n * 1e9,
                f.force_angle_at_p_max_deg,
                f.pad_angle_at_p_max_deg,
                f.pad_angle_at_release_deg,
                f.u_at_p_max_m * 1e9,
                f.u_jump_m * 1e9
            ));
        }
    }
    let held = sweep(VARIANT_MU);
    let low: Vec<&&Row> = held
        .iter()
        .filter(|r| r.case.pull_angle_deg <= 90.0)
        .collect();
    s.push_str(&format!(
        "\nWith friction the pad is held where it adheres and the spatula is stretched and bent \
         between the shaft end and the peel front (what Gouravaraju et al. call tangentially \
         constrained peeling, whose high forces they explain by partial sliding near the front \
         stretching the spatula). P_max grows as the pull angle falls, to {:.1}x the frictionless force \
         at {} deg, and at 90 deg (the paper's pull) friction alone raises it {:.1}x. Up to 90 deg \
         the reaction at P_max points at {} deg to the substrate whatever the pull angle, and the \
         pad's angle at P_max is {} deg: the peel angle at the peak is set by the spatula, not by \
         the pull. Over the pad the gain falls: {:.2}x at 105 deg, {} from 120 deg on.\n\n",
        held.iter()
            .map(|r| r.p_max_n / frictionless_p_max(rows, r.case.pull_angle_deg))
            .fold(f64::NEG_INFINITY, f64::max),
        PULL_ANGLES_DEG[0],
        find(rows, "sweep", VARIANT_MU, 90.0)
            .map_or(f64::NAN, |r| r.p_max_n / frictionless_p_max(rows, 90.0)),
        range(low.iter().map(|r| r.force_angle_at_p_max_deg), 1),
        range(low.iter().map(|r| r.pad_angle_at_p_max_deg), 1),
        find(rows, "sweep", VARIANT_MU, 105.0)
            .map_or(f64::NAN, |r| r.p_max_n / frictionless_p_max(rows, 105.0)),
        range(
            held.iter()
                .filter(|r| r.case.pull_angle_deg >= 120.0)
                .map(|r| r.p_max_n / frictionless_p_max(rows, r.case.pull_angle_deg)),
            2
        ) + "x",
    ));
    s.push_str(
        "After P_max, up to 105 deg, the force falls in a series of drops as the held contact \
         shrinks, and the last contact is the pad's narrow rounded end \
         (`cgcm::spatula::geometry`), which drags along the substrate at under 1 nN until it \
         lets go (`curves.csv`). So there u_jump marks the end of that drag, tens to hundreds of \
         nm after the spatula has in effect let go; P_max and u at P_max are the numbers to \
         read. From 120 deg on the pad lets go within a few nm of P_max, as without friction.\n\n",
    );
    // c. Critical detachment angle.
    s.push_str("## c. Is there a critical detachment angle?\n\n");
    s.push_str(
        "Gouravaraju et al. (2021) report that for sufficiently thin pads the spatula detaches at \
         a constant angle irrespective of the pull and shaft angles, and that the pad's sliding \
         is essential for it. The pad's angle at release (the chord from the heel to the last \
         contact, in the last attached sample), with mu = 0.3:\n\n\
         | variant | theta = 30 / 60 / 90 / 120 deg: pad angle at release [deg] | spread [deg] |\n|---|---|---|\n",
    );
    let mut variant_line = |name: String, sel: &dyn Fn(&Row) -> bool| {
        let v: Vec<f64> = VARIANT_PULL_ANGLES_DEG
            .iter()
            .map(|&t| {
                rows.iter()
                    .find(|r| sel(r) && r.case.pull_angle_deg == t)
                    .map_or(f64::NAN, |r| r.pad_angle_at_release_deg)
            })
            .collect();
        let finite: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
        let spread = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            - finite.iter().copied().fold(f64::INFINITY, f64::min);
        s.push_str(&format!(
            "| {name} | {} | {spread:.1} |\n",
            v.iter()
                .map(|x| format!("{x:.1}"))
                .collect::<Vec<_>>()
                .join(" / ")
        ));
    };
    variant_line("frictionless, shaft 33 deg, h x 1".into(), &|r| {
        r.case.family == "sweep" && r.case.friction_coefficient == 0.0
    });
    variant_line(format!("mu = {VARIANT_MU}, shaft 33 deg, h x 1"), &|r| {
        r.case.family == "sweep" && r.case.friction_coefficient == VARIANT_MU
    });
    for variant in &VARIANTS {
        for &value in variant.values {
            let mut case = rows[0].case;
            (variant.set)(&mut case, value);
            variant_line(
                format!(
                    "mu = {VARIANT_MU}, shaft {} deg, h x {}",
                    case.shaft_angle_deg, case.thickness_scale
                ),
                &|r| r.case.family == variant.family && (variant.get)(&r.case) == value,
            );
        }
    }
    s.push_str(&format!(
        "\nWhere cgcm agrees: without friction (free sliding) the release angle changes by \
         under half a degree with the pull angle, and with friction it changes by a few degrees while the pull \
         angle changes by 90 (spreads above), also across shaft angles; pulled further over the \
         pad it follows the pull ({} deg at 135 and 150 deg). Where it does not: the \
         reported trend is with thin pads, but here the thickest pad (h x 2) is the most nearly \
         invariant and the thinner ones are not more so; and with friction the release angle is \
         that of the rounded end's drag, so it measures the pad's end design as much as the \
         interface. An end design that does not leave a narrow last contact would be needed to \
         separate the two.\n\n",
        [135.0, 150.0]
            .iter()
            .map(|&t| find(rows, "sweep", VARIANT_MU, t)
                .map_or("-".into(), |r| format!("{:.1}", r.pad_angle_at_release_deg)))
            .collect::<Vec<_>>()
            .join(" and "),
    ));
    // d. The seta's gap, bounded.
    let n = cgcm::seta::geometry::SetaGeometry::reference().spatula_count();
    let normal90 = find(rows, "sweep", VARIANT_MU, 90.0).map_or(f64::NAN, |r| r.p_max_n);
    let free90 = frictionless_p_max(rows, 90.0);
    let best_normal = held
        .iter()
        .map(|r| r.p_normal_n)
        .fold(f64::NEG_INFINITY, f64::max);
    let best_shear = held
        .iter()
        .map(|r| r.p_tangential_n)
        .fold(f64::NEG_INFINITY, f64::max);
    s.push_str("## d. What this bounds at the seta (not a seta computation)\n\n");
    s.push_str(&format!(
        "The paper's seta stays below the 40 µN adhesion that Autumn et al. (Nature 405, 2000, \
         681) measured for single setae (with about 200 µN of shear), \"partly due to the \
         negligence of friction\" (Sec. 5). The seta model stands for {n} spatulae \
         (`cgcm::seta::geometry`). If every one of them held at once at its own peak (an upper \
         bound: in the seta runs the tips let go one by one), they would carry {:.1} µN normal \
         to the substrate without friction and {:.1} µN with it (normal pull, mu = {VARIANT_MU}); \
         the largest normal and tangential components at P_max anywhere in the sweep give \
         {:.1} µN and {:.1} µN. So in this model friction raises the spatula's share several \
         times, but even the all-at-once bound stays below Autumn's 40 µN and 200 µN: friction \
         alone does not close the gap at the spatula's identified size; the seta's own run \
         with tip friction under Autumn's protocol (preload, drag, pull) is not built yet.\n\n",
        n * free90 * 1e6,
        n * normal90 * 1e6,
        n * best_normal * 1e6,
        n * best_shear * 1e6,
    ));
    // e. Numerics.
    s.push_str("## e. Numerics\n\n");
    let pen = |theta: f64, penalty: f64| {
        rows.iter()
            .find(|r| {
                r.case.pull_angle_deg == theta
                    && r.case.friction_coefficient == VARIANT_MU
                    && r.case.penalty == penalty
                    && r.case.shaft_angle_deg == rows[0].case.shaft_angle_deg
                    && r.case.thickness_scale == 1.0
            })
            .map_or(f64::NAN, |r| r.p_max_n * 1e9)
    };
    for theta in [45.0, 90.0] {
        s.push_str(&format!(
            "- Stick penalty at {theta} deg: P_max = {:.3}, {:.3}, {:.3} nN for 1e18, 1e19 \
             (the figure's), 1e20 Pa/m.\n",
            pen(theta, 1e18),
            pen(theta, 1e19),
            pen(theta, 1e20)
        ));
    }
    let refined = |theta: f64, mesh: usize, step: f64| {
        rows.iter()
            .find(|r| {
                r.case.family == "refinement"
                    && r.case.pull_angle_deg == theta
                    && r.case.mesh_factor == mesh
                    && r.case.step_factor == step
            })
            .map_or(f64::NAN, |r| r.p_max_n)
    };
    for theta in REFINEMENT_PULL_ANGLES_DEG {
        let base = find(rows, "sweep", VARIANT_MU, theta).map_or(f64::NAN, |r| r.p_max_n);
        s.push_str(&format!(
            "- Refinement at {theta} deg (mu = {VARIANT_MU}): P_max = {:.3} nN; pad, pad-end and \
             neck meshes twice as fine: {:+.2} %; the largest pull per step halved \
             (0.125 nm): {:+.2} %.\n",
            base * 1e9,
            100.0 * (refined(theta, 2, 1.0) / base - 1.0),
            100.0 * (refined(theta, 1, 0.5) / base - 1.0),
        ));
    }
    let closure = |family: &str, friction: bool, f: &dyn Fn(&Row) -> f64| {
        range_e(
            rows.iter()
                .filter(|r| {
                    r.case.family == family && (r.case.friction_coefficient > 0.0) == friction
                })
                .map(f),
        )
    };
    s.push_str(&format!(
        "- Energy ledger (kinetic + strain + adhesion + damping and friction dissipation - \
         external work), its largest drift relative to the largest external work. With the \
         paper's line load (moment neglected, not conservative) it does not close, with or \
         without friction: up to P_max {} frictionless and {} with friction of the sweep. With \
         the line load's consistent moment (`ledger` rows, 30 and 90 deg) it closes: up to P_max \
         {} frictionless and {} with friction, over the whole run {} and {}. The friction's \
         dissipation (trapezoidal, module docs of `cgcm::adhesion::friction`) is {} of the \
         external work in those runs, so a ledger without it would miss by that much.\n",
        closure("sweep", false, &|r| r.ledger_closure_to_p_max),
        closure("sweep", true, &|r| r.ledger_closure_to_p_max),
        closure("ledger", false, &|r| r.ledger_closure_to_p_max),
        closure("ledger", true, &|r| r.ledger_closure_to_p_max),
        closure("ledger", false, &|r| r.ledger_closure),
        closure("ledger", true, &|r| r.ledger_closure),
        closure("ledger", true, &|r| r.friction_dissipated_j
            / r.external_work_j),
    ));
    s.push_str(&format!(
        "- Cost: {} accepted steps and {} Newton iterations per run.\n",
        range(rows.iter().map(|r| r.steps as f64), 0),
        range(rows.iter().map(|r| r.newton_iterations as f64), 0)
    ));
    s
}
