//! Does the time step decide how the spatula's pull-off ends? The identified spatula with a square
//! pad end (its rounded end removed) pulled with fixed steps of 0.25 ... 0.0125 nm of pull, with
//! the error control, at every velocity with steps that resolve its final snap in time, and at
//! 0.1 m/s on to 700 nm; then the figures' spatula (rounded end, error control) at every velocity
//! and with fixed steps. Writes `figures/snap/` (runs.csv, curves.csv, snap.svg, README.md). About
//! 3 min on 2 cores (the slowest run, 0.01 m/s at 0.2 ns, takes 127,500 steps).
use cgcm::geometry::spatula::SpatulaGeometry;
use cgcm::pulloff::{run_pulloff, PullOffResult, PullOffSettings};
use rayon::prelude::*;
use reproduce::output::{csv_text, figures_dir, write_atomic, write_svg_atomic};
use reproduce::spatula::VELOCITIES;
use reproduce::svg::{write_svg, Chart, Series};
use std::fmt::Write as _;

/// The largest time step that resolves the snap \[s\]: at 0.1 m/s the outcome stops changing below
/// 0.25 ns (steps of 0.025 nm of pull), see the step ladder this binary writes.
const RESOLVED_DT: f64 = 0.2e-9;

#[derive(Clone)]
struct Case {
    family: &'static str,
    /// The pad ends in a square end face (the rounded end removed).
    square: bool,
    velocity: f64,
    step_nm: f64,
    tol: Option<f64>,
    end_nm: f64,
}

impl Case {
    fn settings(&self) -> PullOffSettings {
        let mut s = PullOffSettings {
            velocity: self.velocity,
            max_displacement_step: self.step_nm * 1e-9,
            end_displacement: self.end_nm * 1e-9,
            snapshots: vec![self.end_nm * 1e-9],
            ..PullOffSettings::default()
        };
        s.dynamics.displacement_tol = self.tol;
        s
    }
    fn geometry(&self) -> SpatulaGeometry {
        let g = SpatulaGeometry::default();
        if self.square {
            SpatulaGeometry {
                pad_end_length: 0.0,
                ..g
            }
        } else {
            g
        }
    }
    fn end(&self) -> &'static str {
        if self.square {
            "square end"
        } else {
            "rounded end"
        }
    }
    fn label(&self) -> String {
        match self.tol {
            Some(t) => format!("{}, v {} m/s, ZX tol {t:e} m", self.end(), self.velocity),
            None => format!(
                "{}, v {} m/s, step {} nm (dt {:.3} ns)",
                self.end(),
                self.velocity,
                self.step_nm,
                self.step_nm / self.velocity
            ),
        }
    }
}

/// Largest pull displacement per step of the fixed-step square-end runs (`resolved`, `long pull`)
/// \[nm\]: the library's default when the study was designed, kept so that the rows compare with
/// the step ladder (the `error control` and `figures` rows use the library's current defaults).
const FIXED_CAP_NM: f64 = 0.125;

fn cases() -> Vec<Case> {
    let default_nm = PullOffSettings::default().max_displacement_step * 1e9;
    let tol = PullOffSettings::default().dynamics.displacement_tol;
    let case = |family, square, velocity, step_nm, tol, end_nm| Case {
        family,
        square,
        velocity,
        step_nm,
        tol,
        end_nm,
    };
    let mut out = Vec::new();
    for step_nm in [0.25, 0.125, 0.0625, 0.05, 0.04, 0.03, 0.025, 0.02, 0.0125] {
        out.push(case("step ladder", true, 0.1, step_nm, None, 250.0));
    }
    out.push(case("error control", true, 0.1, default_nm, tol, 250.0));
    for v in VELOCITIES {
        let step = FIXED_CAP_NM.min(v * RESOLVED_DT * 1e9);
        out.push(case("resolved", true, v, step, None, 250.0));
    }
    for step_nm in [FIXED_CAP_NM, 0.1 * RESOLVED_DT * 1e9] {
        out.push(case("long pull", true, 0.1, step_nm, None, 700.0));
    }
    for v in VELOCITIES {
        out.push(case("figures", false, v, default_nm, tol, 250.0));
    }
    for step_nm in [0.25, 0.125, 0.025] {
        out.push(case("rounded ladder", false, 0.1, step_nm, None, 250.0));
    }
    out.push(case(
        "rounded resolved",
        false,
        0.01,
        0.01 * RESOLVED_DT * 1e9,
        None,
        250.0,
    ));
    out
}

fn main() -> anyhow::Result<()> {
    reproduce::cli::no_options("snap", "Does the time step decide how the spatula's pull-off ends? Square and rounded pad ends (writes figures/snap)");
    let t0 = std::time::Instant::now();
    let mut cases = cases();
    // The slow, finely stepped runs first so that the two cores stay busy to the end.
    cases.sort_by(|a, b| {
        let w = |c: &Case| c.end_nm / c.step_nm;
        w(b).total_cmp(&w(a))
    });
    eprintln!("snap: {} pull-off runs ...", cases.len());
    let results: Vec<(Case, PullOffResult, f64)> = cases
        .par_iter()
        .map(|c| {
            let t = std::time::Instant::now();
            let r = run_pulloff(&c.geometry(), &c.settings(), &mut |_| {})
                .map_err(|e| anyhow::anyhow!("{}: {e}", c.label()))?;
            let secs = t.elapsed().as_secs_f64();
            eprintln!(
                "  {}: P_max {:.3} nN, u_jump {:.1} nm, {} steps, {secs:.1} s",
                c.label(),
                r.analysis.p_max * 1e9,
                r.analysis.u_jump * 1e9,
                r.stats.steps
            );
            Ok((c.clone(), r, secs))
        })
        .collect::<anyhow::Result<_>>()?;
    let mut results = results;
    let order = |c: &Case| {
        let f = [
            "step ladder",
            "error control",
            "resolved",
            "long pull",
            "figures",
            "rounded ladder",
            "rounded resolved",
        ]
        .iter()
        .position(|f| *f == c.family)
        .unwrap_or(9);
        (f, c.velocity, -c.step_nm)
    };
    results.sort_by(|a, b| {
        let (x, y) = (order(&a.0), order(&b.0));
        x.0.cmp(&y.0)
            .then(x.1.total_cmp(&y.1))
            .then(x.2.total_cmp(&y.2))
    });
    write(&figures_dir().join("snap"), &results)?;
    eprintln!("snap: written in {:.1} s", t0.elapsed().as_secs_f64());
    Ok(())
}

/// The peel peak: the largest P \[N\] (and its u \[m\]) before P first falls below 90 % of its
/// running maximum (the snap at the end of peeling, whether the pad then lets go or not), after
/// twice the velocity ramp (P rings while the pull starts).
fn peel_peak(r: &PullOffResult) -> (f64, f64) {
    r.curve
        .peel_peak(2.0 * PullOffSettings::default().ramp_distance)
}

/// The pad's last node: its lowest point's gap \[m\] and the section angle \[deg\] in a snapshot.
fn tip_state(r: &PullOffResult) -> (f64, f64) {
    let s = r.snapshots.last().expect("the end snapshot");
    let pad = s.segments.len() - 1;
    let (x, th, h) = (
        s.segments[pad].last().unwrap(),
        *s.rotations[pad].last().unwrap(),
        *s.thicknesses[pad].last().unwrap(),
    );
    (x[1] - 0.5 * h * th.cos().abs(), th.to_degrees())
}

fn write(dir: &std::path::Path, results: &[(Case, PullOffResult, f64)]) -> anyhow::Result<()> {
    let mut rows = Vec::new();
    let mut curves = Vec::new();
    for (k, (c, r, secs)) in results.iter().enumerate() {
        let last = r.curve.samples.last().unwrap();
        let (tip_gap, tip_angle) = tip_state(r);
        let (p1, u1) = peel_peak(r);
        rows.push(vec![
            k as f64,
            c.velocity,
            c.step_nm,
            c.tol.unwrap_or(f64::NAN),
            c.end_nm,
            p1,
            u1,
            r.analysis.p_max,
            r.analysis.u_at_p_max,
            r.analysis.u_jump,
            last.p,
            tip_gap,
            tip_angle,
            r.stats.steps as f64,
            *secs,
        ]);
        for s in &r.curve.samples {
            curves.push(vec![k as f64, s.u, s.p, s.min_gap]);
        }
    }
    write_atomic(
        &dir.join("runs.csv"),
        csv_text(
            &[
                "case",
                "v_m_s",
                "step_nm",
                "zx_tol_m",
                "end_nm",
                "p_peel_n",
                "u_peel_m",
                "p_max_n",
                "u_at_p_max_m",
                "u_jump_m",
                "p_end_n",
                "tip_gap_end_m",
                "tip_angle_end_deg",
                "steps",
                "wall_s",
            ],
            &rows,
        )
        .as_bytes(),
    )?;
    write_atomic(
        &dir.join("curves.csv"),
        csv_text(&["case", "u_m", "p_n", "min_gap_m"], &curves).as_bytes(),
    )?;
    // One panel per family: its runs in the table's order (by velocity, then coarse to fine step).
    let chart = |title: &str, family: &str, label: &dyn Fn(&Case) -> String| Chart {
        title: title.into(),
        x_label: "pull displacement u [nm]".into(),
        y_label: "P [nN]".into(),
        series: results
            .iter()
            .filter(|(c, _, _)| c.family == family)
            .map(|(c, r, _)| {
                let points = r.curve.samples.iter().map(|s| (s.u * 1e9, s.p * 1e9));
                Series::line(label(c), points.collect())
            })
            .collect(),
        ..Chart::default()
    };
    let by_velocity = |c: &Case| format!("{} m/s", c.velocity);
    let a = chart(
        "a. square end, 0.1 m/s to 700 nm: a fixed 0.125 nm step vs a resolved step",
        "long pull",
        &|c| c.label(),
    );
    let b = chart(
        "b. square end, every velocity at a resolved step (dt <= 0.2 ns)",
        "resolved",
        &by_velocity,
    );
    let c = chart(
        "c. the figures' spatula (rounded end, error control), every velocity",
        "figures",
        &by_velocity,
    );
    write_svg_atomic(&dir.join("snap.svg"), |p| {
        write_svg(p, &[a, b, c], 560, 420)
    })?;
    write_atomic(&dir.join("README.md"), readme(results).as_bytes())?;
    Ok(())
}

fn readme(results: &[(Case, PullOffResult, f64)]) -> String {
    let mut t = String::from(
        "# Does the time step decide how the spatula's pull-off ends?\n\n\
         `cargo run --release -p reproduce --bin snap` (about 3 min on 2 cores). The figures' \
         spatula (`SpatulaGeometry::default()`, its mesh and the library's settings: error-controlled \
         steps) with its rounded pad end, and the same spatula with a square pad end \
         (`pad_end_length = 0`), pulled with fixed steps of several sizes and with the error \
         control. The peel peak is the largest P before P first falls \
         below 90 % of its running maximum after 20 nm of pull (the snap at the end of peeling, \
         whether the pad then lets go or not); P_max is the library's (the peak before jump-off, \
         leaving out the last 2.5 r0); u_jump is NaN when the pad is still attached at the end; \
         the tip columns are the pad's last section at the end of the pull (its lowest point's \
         gap and its angle to the substrate). Data: `runs.csv`, `curves.csv`; plot: `snap.svg`.\n\n\
         | family | run | peel peak [nN] | at u [nm] | P_max [nN] | at u [nm] | u_jump [nm] | P at end [nN] | tip gap at end [nm] | tip angle at end [deg] | steps | wall [s] |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for (c, r, secs) in results {
        let last = r.curve.samples.last().unwrap();
        let (gap, angle) = tip_state(r);
        let (p1, u1) = peel_peak(r);
        let _ = writeln!(
            t,
            "| {} | {} to {} nm | {:.3} | {:.1} | {:.3} | {:.1} | {:.1} | {:.3} | {:.3} | {:.1} | {} | {:.1} |",
            c.family,
            c.label(),
            c.end_nm,
            p1 * 1e9,
            u1 * 1e9,
            r.analysis.p_max * 1e9,
            r.analysis.u_at_p_max * 1e9,
            r.analysis.u_jump * 1e9,
            last.p * 1e9,
            gap * 1e9,
            angle,
            r.stats.steps,
            secs
        );
    }
    // The end face as a flat punch: the law's peak adhesive traction over the tip section.
    let (law, g) = (PullOffSettings::default().law, SpatulaGeometry::default());
    let area = g.pad_thickness_tip * g.pad_width_tip;
    let punch = law.max_adhesive_traction().abs() * area;
    if let Some((_, r, _)) = results
        .iter()
        .filter(|(c, _, _)| c.family == "long pull")
        .min_by(|a, b| a.0.step_nm.total_cmp(&b.0.step_nm))
    {
        let _ = writeln!(
            t,
            "\nThe pad's end face as a flat punch: peak adhesive traction {:.3e} Pa (the law's \
             `max_adhesive_traction`) times the tip section {:.2} nm x {:.1} nm = {:.1} nN; the \
             resolved long pull lets go at P_max = {:.1} nN ({:.0} % of it).",
            law.max_adhesive_traction().abs(),
            g.pad_thickness_tip * 1e9,
            g.pad_width_tip * 1e9,
            punch * 1e9,
            r.analysis.p_max * 1e9,
            100.0 * r.analysis.p_max / punch
        );
    }
    let fam = |f: &'static str| results.iter().filter(move |(c, _, _)| c.family == f);
    let held: Vec<f64> = fam("step ladder")
        .filter(|(_, r, _)| r.analysis.u_jump.is_nan())
        .map(|(c, _, _)| c.step_nm)
        .collect();
    let released: Vec<f64> = fam("step ladder")
        .filter(|(_, r, _)| r.analysis.u_jump.is_finite())
        .map(|(c, _, _)| c.step_nm)
        .collect();
    let _ = writeln!(
        t,
        "\nSquare end at 0.1 m/s: fixed steps of {:?} nm let the pad go, steps of {:?} nm keep it \
         attached to 250 nm. Resolved (dt <= 0.2 ns), attached at 250 nm: {:?} m/s. Rounded end with \
         fixed steps of {:?} nm at 0.1 m/s: u_jump {:?} nm.",
        released,
        held,
        fam("resolved")
            .filter(|(_, r, _)| r.analysis.u_jump.is_nan())
            .map(|(c, _, _)| c.velocity)
            .collect::<Vec<_>>(),
        fam("rounded ladder").map(|(c, _, _)| c.step_nm).collect::<Vec<_>>(),
        fam("rounded ladder")
            .map(|(_, r, _)| (r.analysis.u_jump * 1e10).round() / 10.0)
            .collect::<Vec<_>>(),
    );
    t.push_str(NOTE);
    t
}

/// What the numbers above show (kept with the code that measures them; written when the table
/// was first produced, the table is regenerated).
const NOTE: &str = "
## What this shows

- **With a square pad end the time step decides how the pull-off ends.** When the peel front
  reaches the pad's tip the rest of the pad snaps off the substrate in well under a nanosecond. A
  fixed step of 0.125 nm of pull is 1.25 ns at 0.1 m/s and 12.5 ns at 0.01 m/s: it does not resolve
  that snap, and the pad leaves the substrate whole (the step ladder's coarse end; the earlier
  figures). Steps that resolve it, and the Zienkiewicz-Xie error control (which cuts the steps at
  the snap at about the cost of the fixed steps), end the snap with the pad's last section turned
  about 90 deg, standing on its end face on the substrate (lowest point below the zero-traction gap
  0.255 nm): the pad hangs as a tether from a flat contact of the tip section, and P rises again.
  Near the threshold the outcome also depends on the step sequence.
- **The end face is a flat punch**: in the rod line load (eq. 10-13) a section parallel to the
  substrate integrates the body force of the section itself, so the square end standing on the flat
  holds like a punch of the tip's thickness and width, and the estimate above matches the force at
  which the resolved long pull lets go. It needs the frictionless slide (the tip follows the pull
  sideways until the pad hangs vertically). The same holds with the consistent moment and for
  thinner tips (`reproduce/examples/branch_probe.rs`).
- **A rounded pad end removes it**: the figures' spatula ends in a short part narrowing to nearly a
  point (chosen), which cannot stand on a face. With it the resolved pull-off jumps off completely
  at every velocity (the `figures` rows), and its outcome no longer depends on the step (the
  `rounded` rows). The geometry's other values were identified again with this end under the error
  control (`figures/identify`).
- A real spatula's pad rounds off in plan view and slides with friction; friction (not in this
  model) would also stop the slide that lets a square end stand.
";
