//! Everything the CLI writes: atomic files, the probe CSV, nodal results, the summary, VTK frames.
//!
//! Every file is written to a temporary file in its target directory and renamed into place, so a
//! file with the final name is always complete. No timestamps or timings go into files: two
//! identical runs give identical bytes.
//!
//! A run writes into a fresh staging directory inside its output directory ([`Staging`]) and
//! moves its files into place only when it ends (completed, failed or interrupted), so the results
//! of an earlier run stay in place until then. Temporaries and staging directories that a killed
//! run left behind are removed by the next run ([`remove_stray`]).

use anyhow::{Context, Result};
use cgcm::scene::{AnalysisKind, BuiltScene, Frame, History};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// Write `bytes` to `path` atomically: a temporary file in the same directory, flushed to disk,
/// then renamed over `path`.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .with_context(|| format!("{} has no file name", path.display()))?
        .to_string_lossy();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.with_context(|| format!("writing {}", path.display()))
}

/// The names of everything `cgcm run` may write into its output directory.
pub const OUTPUTS: &[&str] = &[
    "probes.csv",
    "probes.partial.csv",
    "nodes.csv",
    "nodes.partial.csv",
    "summary.json",
    "summary.partial.json",
    "modes.csv",
    "frames.pvd",
    "frames.partial.pvd",
    "scene.resolved.toml",
    "curve.csv",
];

/// Prefix of the staging directory of a run (followed by its process id).
pub const STAGING_PREFIX: &str = ".cgcm-run.tmp-";

/// A run's staging directory `out/.cgcm-run.tmp-<pid>`: the run writes here; [`Staging::commit`]
/// moves the files into `out`.
pub struct Staging {
    /// The staging directory.
    pub dir: PathBuf,
}

impl Staging {
    /// Create an empty staging directory in `out`.
    pub fn new(out: &Path) -> Result<Self> {
        let dir = out.join(format!("{STAGING_PREFIX}{}", std::process::id()));
        if dir.exists() {
            std::fs::remove_dir_all(&dir).with_context(|| format!("removing {}", dir.display()))?;
        }
        std::fs::create_dir(&dir).with_context(|| format!("creating {}", dir.display()))?;
        Ok(Staging { dir })
    }

    /// End a run whose solve failed with `error`, which left nothing of its path: stage
    /// `failure` as `summary.partial.json`, commit, and return the error with the run's scene
    /// `path` and where the report went (`what` says what is missing).
    pub fn fail(
        self,
        out: &Path,
        failure: &impl Serialize,
        error: cgcm::Error,
        path: &Path,
        what: &str,
    ) -> anyhow::Error {
        let staged = (|| -> Result<()> {
            let mut json = serde_json::to_string_pretty(failure)?;
            json.push('\n');
            write_atomic(&self.dir.join("summary.partial.json"), json.as_bytes())?;
            self.commit(out)
        })();
        let report = out.join("summary.partial.json");
        match staged {
            Ok(()) => anyhow::Error::new(error).context(format!(
                "run of {} failed ({what}; the error is in {})",
                path.display(),
                report.display()
            )),
            Err(e) => e.context(format!(
                "run of {} failed ({error}), and its failure report could not be written",
                path.display()
            )),
        }
    }

    /// Replace the earlier outputs in `out` by the staged files: stale outputs are removed, the
    /// frames moved first, then the other files, the summary last (its presence says every other
    /// file is in place); the staging directory is removed.
    pub fn commit(self, out: &Path) -> Result<()> {
        remove_stale(out)?;
        let staged_frames = self.dir.join("frames");
        if staged_frames.is_dir() {
            let frames = out.join("frames");
            std::fs::create_dir_all(&frames)
                .with_context(|| format!("creating {}", frames.display()))?;
            for entry in std::fs::read_dir(&staged_frames)? {
                let p = entry?.path();
                let name = p.file_name().expect("a directory entry has a name");
                rename(&p, &frames.join(name))?;
            }
        }
        let mut files: Vec<PathBuf> = std::fs::read_dir(&self.dir)?
            .map(|e| e.map(|e| e.path()))
            .collect::<std::io::Result<_>>()?;
        files.retain(|p| p.is_file());
        // summaries last
        files.sort_by_key(|p| {
            let summary = p
                .file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with("summary."));
            (summary, p.clone())
        });
        for p in files {
            let name = p.file_name().expect("a directory entry has a name");
            rename(&p, &out.join(name))?;
        }
        std::fs::remove_dir_all(&self.dir)
            .with_context(|| format!("removing {}", self.dir.display()))
    }
}

fn rename(from: &Path, to: &Path) -> Result<()> {
    std::fs::rename(from, to)
        .with_context(|| format!("moving {} to {}", from.display(), to.display()))
}

/// Is the process `pid` running? Where that cannot be told (no `/proc`), assume it is, so that
/// nothing of a live run is removed.
fn alive(pid: u32) -> bool {
    let proc = Path::new("/proc");
    !proc.join("self").exists() || proc.join(pid.to_string()).exists()
}

/// The process id at the end of a temporary's name (`.<name>.tmp-<pid>` or
/// `.cgcm-run.tmp-<pid>`), if it has that form.
fn temporary_pid(name: &str) -> Option<u32> {
    let (head, pid) = name.rsplit_once(".tmp-")?;
    (name.starts_with('.') && !head.is_empty())
        .then(|| pid.parse().ok())
        .flatten()
}

/// Remove what runs that were killed left in `out`: staging directories and `.*.tmp-<pid>` files
/// (in `out` and `out/frames`) of processes that no longer run.
pub fn remove_stray(out: &Path) -> Result<()> {
    for dir in [out.to_path_buf(), out.join("frames")] {
        if !dir.is_dir() {
            continue;
        }
        for entry in std::fs::read_dir(&dir)? {
            let p = entry?.path();
            let name = p.file_name().map(|n| n.to_string_lossy().into_owned());
            let Some(pid) = name.as_deref().and_then(temporary_pid) else {
                continue;
            };
            if pid == std::process::id() || alive(pid) {
                continue;
            }
            let staging = name.is_some_and(|n| n.starts_with(STAGING_PREFIX));
            if staging && p.is_dir() {
                std::fs::remove_dir_all(&p)
            } else if p.is_file() {
                std::fs::remove_file(&p)
            } else {
                Ok(())
            }
            .with_context(|| format!("removing the stray temporary {}", p.display()))?;
        }
    }
    Ok(())
}

/// Remove the outputs of an earlier run in `dir` (only the files `cgcm run` writes), so that a
/// failed run cannot leave an older complete-looking file beside its partial ones.
pub fn remove_stale(dir: &Path) -> Result<()> {
    for name in OUTPUTS {
        let p = dir.join(name);
        if p.exists() {
            std::fs::remove_file(&p).with_context(|| format!("removing {}", p.display()))?;
        }
    }
    let frames = dir.join("frames");
    if frames.is_dir() {
        for entry in std::fs::read_dir(&frames)? {
            let p = entry?.path();
            let n = p.file_name().map(|n| n.to_string_lossy().into_owned());
            if n.is_some_and(|n| n.starts_with("frame_") && n.ends_with(".vtk")) {
                std::fs::remove_file(&p).with_context(|| format!("removing {}", p.display()))?;
            }
        }
    }
    Ok(())
}

/// The probe history as CSV: one row per recorded step.
pub fn probes_csv(history: &History) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut head = vec![
        "step".to_string(),
        match history.kind {
            AnalysisKind::Dynamic => "time".to_string(),
            _ => "load_factor".to_string(),
        },
        "iterations".into(),
        "rejected".into(),
    ];
    for p in &history.probe_names {
        head.extend([
            format!("{p}.u_x"),
            format!("{p}.u_y"),
            format!("{p}.rotation"),
        ]);
    }
    head.extend(history.reaction_columns.iter().cloned());
    head.extend(
        [
            "kinetic",
            "strain",
            "adhesion",
            "load_potential",
            "dissipated",
            "external_work",
        ]
        .map(String::from),
    );
    w.write_record(&head)?;
    for s in &history.steps {
        let mut row = vec![
            s.step.to_string(),
            match history.kind {
                AnalysisKind::Dynamic => num(s.time),
                _ => num(s.load_factor),
            },
            s.iterations.to_string(),
            s.rejected.to_string(),
        ];
        for p in &s.probes {
            row.extend(p.iter().map(|&x| num(x)));
        }
        row.extend(s.reactions.iter().map(|&x| num(x)));
        let e = &s.energies;
        row.extend(
            [
                e.kinetic,
                e.strain,
                e.adhesion,
                e.load_potential,
                e.dissipated,
                e.external_work,
            ]
            .map(num),
        );
        w.write_record(&row)?;
    }
    Ok(w.into_inner()?)
}

/// Nodal results: reference position, displacement, rotation and current position per node.
pub fn nodes_csv(built: &BuiltScene, u: &[f64]) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["node", "x_ref", "y_ref", "u_x", "u_y", "rotation", "x", "y"])?;
    for (i, x) in built.mesh.nodes.iter().enumerate() {
        let (ux, uy, th) = (u[3 * i], u[3 * i + 1], u[3 * i + 2]);
        w.write_record([
            i.to_string(),
            num(x.x),
            num(x.y),
            num(ux),
            num(uy),
            num(th),
            num(x.x + ux),
            num(x.y + uy),
        ])?;
    }
    Ok(w.into_inner()?)
}

/// Angular frequencies as CSV.
pub fn modes_csv(omega: &[f64]) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["mode", "omega_rad_s", "frequency_hz"])?;
    for (i, &o) in omega.iter().enumerate() {
        w.write_record([
            (i + 1).to_string(),
            num(o),
            num(o / (2.0 * std::f64::consts::PI)),
        ])?;
    }
    Ok(w.into_inner()?)
}

/// Shortest round-trip decimal form of a number (deterministic).
pub fn num(x: f64) -> String {
    format!("{x:?}")
}

/// A probe's final values.
#[derive(Serialize)]
pub struct ProbeValues {
    u_x: f64,
    u_y: f64,
    rotation: f64,
}

/// How a run ended, for the summary's `status`.
pub enum RunEnd {
    /// It ran to its end (`"complete"`), or stopped at its step budget (`"step_budget"`).
    Finished,
    /// It failed (`"failed"`).
    Failed(Failure),
    /// A signal stopped it (`"interrupted"`).
    Interrupted(Failure),
}

impl RunEnd {
    /// Are its results partial (written under the `.partial` names)?
    pub fn partial(&self) -> bool {
        !matches!(self, RunEnd::Finished)
    }
}

/// How far a failed or interrupted run got.
#[derive(Serialize)]
pub struct Failure {
    /// The error message.
    pub error: String,
    /// The last accepted step.
    pub last_step: Option<usize>,
    /// Its time [s].
    pub last_time: Option<f64>,
    /// Its load factor.
    pub last_load_factor: Option<f64>,
}

/// `summary.json`.
#[derive(Serialize)]
pub struct Summary {
    title: String,
    analysis: &'static str,
    status: &'static str,
    nodes: usize,
    elements: usize,
    dofs: usize,
    effects: Vec<String>,
    steps: usize,
    equilibrium_steps: usize,
    /// Iterations of the pseudo-transient continuation behind the equilibrium, if Newton's load
    /// steps stalled.
    #[serde(skip_serializing_if = "Option::is_none")]
    equilibrium_pseudo_transient: Option<usize>,
    newton_iterations: usize,
    rejected: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    end_time: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    final_time: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    termination: Option<cgcm::solve::Termination>,
    #[serde(skip_serializing_if = "Option::is_none")]
    max_balance_error_j: Option<f64>,
    /// Dynamics: the budget of accepted steps (`max_steps`, whether it is the default, and the
    /// fewest steps the end time needs at `dt_max`).
    #[serde(skip_serializing_if = "Option::is_none")]
    step_budget: Option<cgcm::scene::StepBudget>,
    #[serde(skip_serializing_if = "Option::is_none")]
    damping: Option<BTreeMap<&'static str, f64>>,
    final_probes: BTreeMap<String, ProbeValues>,
    final_reactions: BTreeMap<String, f64>,
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    peak_reactions: BTreeMap<String, Peak>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    omega_rad_s: Vec<f64>,
    frames: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    failure: Option<Failure>,
}

impl Summary {
    /// The summary of a run.
    pub fn new(built: &BuiltScene, history: &History, end: RunEnd) -> Self {
        let last = history.last();
        let final_probes = history
            .probe_names
            .iter()
            .enumerate()
            .filter_map(|(i, n)| {
                last.map(|s| {
                    let [u_x, u_y, rotation] = s.probes[i];
                    (n.clone(), ProbeValues { u_x, u_y, rotation })
                })
            })
            .collect();
        let final_reactions = history
            .reaction_columns
            .iter()
            .enumerate()
            .filter_map(|(i, c)| last.map(|s| (c.clone(), s.reactions[i])))
            .collect();
        let damping = built.damping.map(|(c_m, c_s)| {
            let mut m = BTreeMap::from([("c_m_per_s", c_m), ("c_s_s", c_s)]);
            if let Some(w) = built.damping_omega {
                m.insert("omega_rad_s", w);
            }
            m
        });
        Summary {
            title: built.scene.title.clone(),
            analysis: history.kind.name(),
            status: status(history, &end),
            nodes: built.mesh.nodes.len(),
            elements: built.mesh.elements.len(),
            dofs: built.model.n_dofs(),
            effects: built.effect_names.clone(),
            steps: history.steps.len().saturating_sub(1),
            equilibrium_steps: history.equilibrium_steps,
            equilibrium_pseudo_transient: history.equilibrium_pseudo_transient,
            newton_iterations: history.newton_iterations(),
            rejected: history.rejected(),
            end_time: history.end_time,
            final_time: (history.kind == AnalysisKind::Dynamic)
                .then(|| last.map(|s| s.time))
                .flatten(),
            termination: history.termination,
            max_balance_error_j: history.max_balance_error,
            step_budget: history.step_budget,
            damping,
            final_probes,
            final_reactions,
            peak_reactions: peaks(built, history),
            omega_rad_s: history.omega.clone(),
            frames: history.frames.len(),
            failure: match end {
                RunEnd::Finished => None,
                RunEnd::Failed(f) | RunEnd::Interrupted(f) => Some(f),
            },
        }
    }

    /// Pretty JSON with a final newline.
    pub fn to_json(&self) -> Result<Vec<u8>> {
        let mut s = serde_json::to_string_pretty(self)?;
        s.push('\n');
        Ok(s.into_bytes())
    }
}

/// The peak of the reaction of a velocity-driven motion: a pull-off's P_max.
#[derive(Serialize)]
pub struct Peak {
    /// Largest reaction in the direction of the motion (sign of its velocity) [N or N m]: the
    /// force the support needs to pull; for a pull-off, P_max.
    pub value: f64,
    /// The motion's displacement there [m or rad].
    pub displacement: f64,
    /// Its time [s].
    pub time: f64,
    /// Its step.
    pub step: usize,
    /// The peak is the last recorded step: the run ended while the reaction was still rising, so
    /// the true peak (and a jump-off) may lie beyond the end.
    pub at_last_step: bool,
    /// With adhesion: the jump-off displacement u_jump of the motion [m or rad], as the library's
    /// pull-off analysis defines it ([`cgcm::spatula::pulloff::SpatulaPullOffCurve::analyse`]: the first recorded
    /// displacement at which the lowest point of the adhesive segments is farther than
    /// [`cgcm::spatula::pulloff::DETACHED_GAP_R0`] r0 from the substrate); `null` if it never got that far
    /// (still attached at the end) or there is no adhesion.
    pub u_jump: Option<f64>,
}

/// The peak reaction of every velocity-driven motion of a dynamic run, by reaction column.
pub fn peaks(built: &BuiltScene, history: &History) -> BTreeMap<String, Peak> {
    let mut out = BTreeMap::new();
    if history.kind != AnalysisKind::Dynamic || history.steps.len() < 2 {
        return out;
    }
    for (j, r) in built.reactions.iter().enumerate() {
        let Some(motion) = built
            .model
            .constraints()
            .iter()
            .find(|c| c.dof == r.dof)
            .map(|c| c.motion)
        else {
            continue;
        };
        let cgcm::model::Motion::VelocityRamp { velocity, .. } = motion else {
            continue;
        };
        let sign = velocity.signum();
        let (k, step) = history
            .steps
            .iter()
            .enumerate()
            .fold(
                None,
                |best: Option<(usize, &cgcm::scene::HistoryStep)>, (k, s)| match best {
                    Some((_, b)) if sign * b.reactions[j] >= sign * s.reactions[j] => best,
                    _ => Some((k, s)),
                },
            )
            .expect("at least two steps");
        out.insert(
            r.column(),
            Peak {
                value: sign * step.reactions[j],
                displacement: motion.at_time(step.time).0,
                time: step.time,
                step: step.step,
                at_last_step: k + 1 == history.steps.len(),
                u_jump: u_jump(built, history, j, motion),
            },
        );
    }
    out
}

/// The jump-off displacement of the motion of reaction column `j` (see [`Peak::u_jump`]): the
/// history as a [`cgcm::spatula::pulloff::SpatulaPullOffCurve`] (displacement, reaction in the direction of the
/// motion, lowest adhesive gap per step), analysed by the library with the scene's r0.
fn u_jump(
    built: &BuiltScene,
    history: &History,
    j: usize,
    motion: cgcm::model::Motion,
) -> Option<f64> {
    let adhesion = built.scene.effects.adhesion.as_ref()?;
    let law = cgcm::potential::HamakerLaw {
        hamaker: adhesion
            .hamaker
            .unwrap_or(cgcm::potential::HamakerLaw::PAPER.hamaker),
        r0: adhesion.r0.unwrap_or(cgcm::potential::HamakerLaw::PAPER.r0),
    };
    let sign = match motion {
        cgcm::model::Motion::VelocityRamp { velocity, .. } => velocity.signum(),
        _ => 1.0,
    };
    let samples = history
        .steps
        .iter()
        .map(|s| {
            Some(cgcm::spatula::pulloff::PullOffSample {
                time: s.time,
                u: motion.at_time(s.time).0,
                p: sign * s.reactions[j],
                // Only u, p and min_gap enter the jump-off analysis; the rest is not recorded.
                reaction: [f64::NAN; 2],
                min_gap: s.lowest_gap?,
                pad_angle: f64::NAN,
                friction_dissipated: 0.0,
                energies: s.energies,
                iterations: s.iterations,
                dt: 0.0,
            })
        })
        .collect::<Option<Vec<_>>>()?;
    let u = cgcm::spatula::pulloff::SpatulaPullOffCurve { samples }
        .analyse(&law)
        .u_jump;
    u.is_finite().then_some(u)
}

/// The summary's `status`: `complete`, `step_budget` (a dynamic run whose budget of steps ran out
/// before its end time), `failed` or `interrupted`.
pub fn status(history: &History, end: &RunEnd) -> &'static str {
    match end {
        RunEnd::Failed(_) => "failed",
        RunEnd::Interrupted(_) => "interrupted",
        RunEnd::Finished => match history.termination {
            Some(cgcm::solve::Termination::StepBudget) => "step_budget",
            _ => "complete",
        },
    }
}

/// One frame as legacy VTK polydata: the deformed centreline of each segment as a polyline, with
/// the displacement vectors and rotations as point data.
pub fn vtk_frame(built: &BuiltScene, frame: &Frame) -> String {
    let nodes = &built.mesh.nodes;
    let u = &frame.u;
    let mut s = String::new();
    let title: String = built
        .scene
        .title
        .chars()
        .filter(|c| !c.is_control())
        .take(180)
        .collect();
    let _ = writeln!(s, "# vtk DataFile Version 3.0");
    let _ = writeln!(s, "cgcm: {title}; t = {:?} s", frame.time);
    let _ = writeln!(s, "ASCII\nDATASET POLYDATA");
    let _ = writeln!(s, "POINTS {} double", nodes.len());
    for (i, x) in nodes.iter().enumerate() {
        let _ = writeln!(s, "{:?} {:?} 0", x.x + u[3 * i], x.y + u[3 * i + 1]);
    }
    let lines = &built.mesh.segment_nodes;
    let size: usize = lines.iter().map(|l| l.len() + 1).sum();
    let _ = writeln!(s, "LINES {} {size}", lines.len());
    for l in lines {
        let ids: Vec<String> = l.iter().map(usize::to_string).collect();
        let _ = writeln!(s, "{} {}", l.len(), ids.join(" "));
    }
    let _ = writeln!(s, "POINT_DATA {}", nodes.len());
    let _ = writeln!(s, "VECTORS displacement double");
    for i in 0..nodes.len() {
        let _ = writeln!(s, "{:?} {:?} 0", u[3 * i], u[3 * i + 1]);
    }
    let _ = writeln!(s, "SCALARS rotation double 1\nLOOKUP_TABLE default");
    for i in 0..nodes.len() {
        let _ = writeln!(s, "{:?}", u[3 * i + 2]);
    }
    s
}

/// Write every frame into `dir/frames/` and the ParaView series `dir/<pvd_name>` (last, so an
/// existing `.pvd` only ever lists complete frames). Returns the frame paths.
pub fn write_frames(
    dir: &Path,
    built: &BuiltScene,
    frames: &[Frame],
    pvd_name: &str,
) -> Result<Vec<PathBuf>> {
    let fdir = dir.join("frames");
    std::fs::create_dir_all(&fdir).with_context(|| format!("creating {}", fdir.display()))?;
    let mut pvd = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n",
    );
    let mut paths = Vec::with_capacity(frames.len());
    for (k, f) in frames.iter().enumerate() {
        let name = format!("frame_{k:05}.vtk");
        let p = fdir.join(&name);
        write_atomic(&p, vtk_frame(built, f).as_bytes())?;
        let _ = writeln!(
            pvd,
            "    <DataSet timestep=\"{:?}\" part=\"0\" file=\"frames/{name}\"/>",
            f.time
        );
        paths.push(p);
    }
    pvd.push_str("  </Collection>\n</VTKFile>\n");
    write_atomic(&dir.join(pvd_name), pvd.as_bytes())?;
    Ok(paths)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Goal: a failed solve's report lands in the output directory through the staging
    /// directory, replacing the earlier run's summary, and the returned error names the scene,
    /// the library's error and where the report is. Tolerance: exact (files and text).
    #[test]
    fn failed_run_commits_its_report_and_names_it() {
        let out = tempfile::tempdir().unwrap();
        write_atomic(&out.path().join("summary.json"), b"{}\n").unwrap();
        let staging = Staging::new(out.path()).unwrap();
        let staged = staging.dir.clone();
        let failure = BTreeMap::from([("status", "failed")]);
        let err = staging.fail(
            out.path(),
            &failure,
            cgcm::Error::Modal("no modes".into()),
            Path::new("scene.toml"),
            "no path results",
        );
        let report = out.path().join("summary.partial.json");
        let text = std::fs::read_to_string(&report).unwrap();
        assert_eq!(text, "{\n  \"status\": \"failed\"\n}\n");
        assert!(
            !out.path().join("summary.json").exists(),
            "stale summary left"
        );
        assert!(!staged.exists(), "staging directory left");
        let message = format!("{err:#}");
        assert!(
            message.starts_with(&format!(
                "run of scene.toml failed (no path results; the error is in {})",
                report.display()
            )) && message.contains("no modes"),
            "{message}"
        );
    }
}
