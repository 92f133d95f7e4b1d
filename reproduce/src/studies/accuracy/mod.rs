//! Work-precision study of the spatula pull-off: what a digit of accuracy costs.
//!
//! For each studied velocity, every knob of the discretisation is refined on its own from the
//! figures' fidelity (`SpatulaGeometry::default()`, `PullOffSettings::default()`), and all of them
//! together:
//!
//! | family | knob | levels |
//! |---|---|---|
//! | `mesh` | pad, neck and shaft element counts scaled together | x 1/4 ... 4 |
//! | `pad` | pad elements only | 10 ... 160 |
//! | `shaft` | shaft and neck elements only | (4, 3) ... (32, 20) |
//! | `order1`, `order2`, `order3` | the orders other than the default's, the mesh scaled at equal dofs ([`cases::mesh_of_order`]) | lower orders x 1/2 ... 4, higher x 1/4 ... 1 |
//! | `gauss` | plain Gauss-Legendre points per element | 4 ... 16 |
//! | `adaptive_points` | points per sub-interval of the adaptive rule (gap ratio 1) | 3 ... 12 |
//! | `gap_ratio` | gap ratio of the adaptive rule (8 points) | 4 ... 1/4 |
//! | `newmark_dt`, `ga0.9_dt`, `ga0.5_dt` | fixed pull displacement per step, per integrator | 2 ... 1/8 nm |
//! | `tol` | Zienkiewicz-Xie displacement tolerance (the default cap of 0.25 nm a step) | see [`TOLERANCES`] |
//! | `together` | mesh x 2, fixed step / 2 and gap ratio / 2 per level | levels 0-3 |
//!
//! **Fixed and controlled steps.** The figures pull with the Zienkiewicz-Xie error control
//! (`PullOffSettings::default()`: tolerance 1e-11 m, at most 0.25 nm of pull a step), so the
//! `default` case is a member of the `tol` family. The step families and the `together` ladder
//! use fixed steps (`displacement_tol = None`): under the error control the step size is an
//! outcome, not a knob, and a ladder refines a knob by a known ratio. With the rounded pad end
//! the fixed-step pull-off converges in the step (`figures/snap`), so the fixed-step ladder's
//! reference is a reference for the controlled runs too.
//!
//! **P_max is the adhesive peak**: the library's [`SpatulaPullOffCurve::analyse`](cgcm::pulloff::SpatulaPullOffCurve::analyse)
//! value, the largest reaction up to the release window before jump-off (the whole run if the pad
//! never detached), see [`adhesive_peak`]. The released spatula's ringing after jump-off can swing
//! the reaction above the adhesive peak (measured without the wall-clearance check of the dynamics,
//! at 0.1 m/s: `p80n10s16` swung to 37.2 nN at u = 190.91 nm, 0.16 nm after its
//! jump-off at 190.75 nm with the pad 91.6 nm from the wall, while its adhesive peak is 20.8 nN at
//! 125.6 nm). Whether a swing after the release tops the peak depends on the release transient and
//! hence on every knob, so it is not a discretisation error of the pull-off force and the study
//! leaves it out. For the spatula `runs.csv`'s `p_max_run_n` and `u_at_p_max_run_m` hold the same
//! analysis and so equal `p_max_n` and `u_at_p_max_m`; for the seta `p_max_run_n` is the whole-run
//! maximum of [`SetaPullOffCurve::analyse`](cgcm::seta_pulloff::SetaPullOffCurve::analyse).
//!
//! **Errors** are measured against a reference per velocity built from the `together` ladder:
//! with the last three levels `q1, q2, q3` (refinement ratio 2) of a scalar `q` (P_max, u_jump),
//! the observed order is `p = log2(|q1 - q2| / |q2 - q3|)`; if the differences have the same sign
//! and `0.5 <= p <= 8`, the reference is the Richardson extrapolation `q3 + (q3 - q2)/(2^p - 1)` and
//! its own error estimate `|q3 - q2|/(2^p - 1)`; otherwise the reference is `q3` and its error
//! estimate `|q3 - q2|` (no extrapolation where the ladder is not asymptotic). The P(u) curve error
//! is the RMS over a 0.25 nm grid from 0 to the reference's u_jump of `P(u) - P_ref(u)`, relative to
//! the reference P_max, with the finest run's curve as `P_ref` (linear interpolation between
//! recorded steps); its floor is the same RMS between the two finest levels over `2^p - 1`.
//!
//! **Cost** is the CPU time of the thread that ran the case (`/proc/thread-self/schedstat`; the wall
//! time of a single-threaded run on an idle core, but insensitive to other processes competing for
//! the cores), the median of several repetitions for runs below [`REPEAT_BELOW_S`]; the wall time is
//! recorded next to it. Every run is single-threaded; the study runs `jobs` of them at a time.
//!
//! The module's parts: [`family`] (the knobs as typed values), [`mod@cases`] (the spatula's cases),
//! [`timing`] (the repeated, CPU-timed run both studies share), [`mod@reference`] (Richardson
//! references), [`spatula`] (the spatula study's rows), [`report`] (its diagrams and README) and
//! [`seta`] (the seta study).

pub mod cases;
pub mod family;
pub mod reference;
pub mod report;
pub mod seta;
pub mod spatula;
pub mod timing;

pub use cases::{adhesive_peak, cases, mesh, Case, LADDER_STEP};
pub use family::{Config, Families, Family, StudyCase};
pub use reference::{richardson, Extrapolated, Reference, CURVE_GRID};
pub use report::{readme, recommendation, render, BENCHMARKS_FILE};
pub use seta::{
    read_seta_data, render_seta, seta_adhesive_peak, seta_cases, seta_law, seta_study,
    write_seta_data, SetaCase, SetaRow, SETA_VELOCITIES,
};
pub use spatula::{analyse, read_data, run_case, run_cases, write_data, Outcome, Row, Study};
pub use timing::thread_cpu_seconds;

/// Velocities of the full study [m/s].
pub const VELOCITIES: [f64; 2] = [0.1, 1.0];

/// Runs cheaper than this \[s\] are repeated (up to [`MAX_REPEATS`] times) and the median is kept.
pub const REPEAT_BELOW_S: f64 = 2.0;

/// Largest number of timing repetitions of a cheap run.
pub const MAX_REPEATS: usize = 5;

/// Displacement tolerances of the `tol` family \[m\].
pub const TOLERANCES: [f64; 5] = [3e-11, 1e-11, 3e-12, 1e-12, 3e-13];

/// Error targets of the fidelity table (relative error of P_max).
pub const TARGETS: [f64; 3] = [1e-2, 1e-3, 1e-4];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::figures_dir;

    /// `(velocity, families, config)` of every row of a committed study file.
    fn committed(file: &str) -> Vec<(f64, String, String)> {
        let path = figures_dir().join("accuracy").join(file);
        let mut rdr = csv::Reader::from_path(&path).unwrap();
        let head = rdr.headers().unwrap().clone();
        assert_eq!(
            &head.iter().take(3).collect::<Vec<_>>(),
            &["v_m_s", "families", "config"]
        );
        rdr.records()
            .map(|r| {
                let r = r.unwrap();
                (r[0].parse().unwrap(), r[1].to_string(), r[2].to_string())
            })
            .collect()
    }

    fn sorted(mut x: Vec<(f64, String, String)>) -> Vec<(f64, String, String)> {
        x.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.2.cmp(&b.2)));
        x
    }

    // The committed study (`figures/accuracy/runs.csv`, `seta_runs.csv`) ran exactly the cases the
    // code defines now, with the same memberships: the typed families write the file's text.
    #[test]
    fn committed_study_runs_the_current_cases() {
        let mut now = Vec::new();
        for v in VELOCITIES {
            let cs = cases(v, false);
            assert!(cs[0].families.contains(Family::Default), "default first");
            now.extend(
                cs.iter()
                    .map(|c| (c.velocity, c.families.to_string(), c.config())),
            );
        }
        assert_eq!(sorted(now), sorted(committed("runs.csv")));

        let calibrated = crate::seta::calibrated_geometry().unwrap();
        let mut now = Vec::new();
        for v in SETA_VELOCITIES {
            now.extend(
                seta_cases(&calibrated.geometry, v, false)
                    .iter()
                    .map(|c| (c.velocity, c.families.to_string(), c.config())),
            );
        }
        assert_eq!(sorted(now), sorted(committed("seta_runs.csv")));
    }
}
