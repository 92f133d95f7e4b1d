//! `cgcm`: run, check and analyse scenes from the command line.
//!
//! - `cgcm run SCENE --out DIR` runs the scene's analysis and writes `probes.csv`, `nodes.csv`,
//!   `summary.json`, `scene.resolved.toml`, and `modes.csv` (modal) or `frames/*.vtk` with the
//!   ParaView series `frames.pvd` (dynamic). A failed run writes what it had as `*.partial.*`.
//!   The files are written into a staging directory and moved into DIR when the run ends, so the
//!   results of an earlier run stay in place until then. SIGINT or SIGTERM stops the run after its
//!   current step: it writes the history so far as `*.partial.*` with `"status": "interrupted"`
//!   and exits with 130 (SIGINT) or 143 (SIGTERM); a second signal exits at once.
//! - `cgcm modal SCENE [--modes N] [--out DIR]` prints the angular frequencies.
//! - `cgcm validate SCENE` checks the scene only.
//!
//! A continuum scene (a `[continuum]` table, [`cgcm::scene::continuum`]) is run and validated the
//! same way; its run writes `curve.csv` (load vs approach), `summary.json` and
//! `scene.resolved.toml` through the same staging directory ([`continuum`]); `modal` refuses it.
//!
//! A 3-D rod scene (`dimension = 3`, [`cgcm::scene::rod3d`]) is run and validated the same way;
//! its run writes `probes.csv`, `nodes.csv`, `summary.json`, `scene.resolved.toml`, `modes.csv`
//! (modal) and the ParaView frames of the rod drawn by its cross-sections ([`rod3d`]); `modal`
//! refuses it (a 3-D modal analysis is its `analysis.kind = "modal"`).
//!
//! Every error exits with status 1 and a message naming what failed (for bad input: the field,
//! its value and the rule).

/// `println!` that ends the process like other Unix tools when stdout is a closed pipe
/// (`cgcm modal X | head`): by SIGPIPE's default action, silently, instead of a panic.
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::print_line(format_args!($($arg)*))
    };
}

#[path = "cgcm/continuum.rs"]
mod continuum;
#[path = "cgcm/output.rs"]
mod output;
#[path = "cgcm/rod3d.rs"]
mod rod3d;

use anyhow::{Context, Result};
use cgcm::scene::{
    run_until, run_with, step_budget, AnalysisKind, BuiltScene, History, Progress, Scene,
    SceneDocument, StepBudget,
};
use cgcm::solve::{Control, Termination};
use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use output::{write_atomic, Failure, RunEnd, Staging, Summary};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Parser)]
#[command(
    name = "cgcm",
    version,
    about = "Coarse-grained contact model (Sauer 2010): rod and continuum scenes"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the scene's analysis and write its results into DIR.
    Run {
        /// The scene file (TOML).
        scene: PathBuf,
        /// Output directory (created if missing; earlier cgcm outputs in it are replaced when
        /// the run ends).
        #[arg(long)]
        out: PathBuf,
        /// Do not draw a progress bar (it is never drawn when stderr is not a terminal).
        #[arg(long)]
        quiet: bool,
    },
    /// Modal analysis about the reference state (or the scene's own modal settings): print the
    /// angular frequencies.
    Modal {
        /// The scene file (TOML).
        scene: PathBuf,
        /// Number of modes (default: the scene's `analysis.modes`, else 5).
        #[arg(long)]
        modes: Option<usize>,
        /// Also write `modes.csv` into this directory.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Check the scene (parse, every validation rule, meshing and probe snapping); run nothing.
    Validate {
        /// The scene file (TOML).
        scene: PathBuf,
    },
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run { scene, out, quiet } => cmd_run(&scene, &out, quiet),
        Command::Modal { scene, modes, out } => cmd_modal(&scene, modes, out.as_deref()),
        Command::Validate { scene } => cmd_validate(&scene),
    };
    if let Err(e) = result {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

/// SIGINT / SIGTERM: the first one asks the run to stop after its current step, a second one
/// exits at once (status 1).
mod signals {
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
    use std::sync::Arc;

    pub struct Signals {
        received: Arc<AtomicUsize>,
    }

    impl Signals {
        #[cfg(unix)]
        pub fn install() -> anyhow::Result<Self> {
            use signal_hook::consts::{SIGINT, SIGTERM};
            let received = Arc::new(AtomicUsize::new(0));
            let stop = Arc::new(AtomicBool::new(false));
            for sig in [SIGINT, SIGTERM] {
                // registered first, so it sees `stop` as the previous signal left it
                signal_hook::flag::register_conditional_shutdown(sig, 1, Arc::clone(&stop))?;
                signal_hook::flag::register(sig, Arc::clone(&stop))?;
                signal_hook::flag::register_usize(sig, Arc::clone(&received), sig as usize)?;
            }
            Ok(Signals { received })
        }

        #[cfg(not(unix))]
        pub fn install() -> anyhow::Result<Self> {
            Ok(Signals {
                received: Arc::new(AtomicUsize::new(0)),
            })
        }

        /// The signal received, if any.
        pub fn received(&self) -> Option<i32> {
            match self.received.load(Ordering::Relaxed) {
                0 => None,
                s => Some(s as i32),
            }
        }
    }

    /// The signal's name.
    pub fn name(sig: i32) -> &'static str {
        match sig {
            2 => "SIGINT",
            15 => "SIGTERM",
            _ => "a signal",
        }
    }
}

/// Write one line to stdout (see [`out!`]).
fn print_line(args: std::fmt::Arguments) {
    use std::io::Write as _;
    if let Err(e) = writeln!(std::io::stdout().lock(), "{args}") {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            #[cfg(unix)]
            {
                let _ =
                    signal_hook::low_level::emulate_default_handler(signal_hook::consts::SIGPIPE);
            }
            std::process::exit(141);
        }
        eprintln!("error: writing to stdout: {e}");
        std::process::exit(1);
    }
}

fn load_document(path: &Path) -> Result<SceneDocument> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("reading scene {}", path.display()))?;
    SceneDocument::from_toml_str(&text).with_context(|| format!("scene {}", path.display()))
}

fn load(path: &Path) -> Result<Scene> {
    match load_document(path)? {
        SceneDocument::Rod(s) => Ok(s),
        SceneDocument::Continuum(_) => anyhow::bail!(
            "scene {}: a continuum scene has no modal analysis (use `cgcm run`)",
            path.display()
        ),
        SceneDocument::Rod3d(_) => anyhow::bail!(
            "scene {}: `cgcm modal` takes planar scenes; run a 3-D scene with \
             `analysis.kind = \"modal\"` through `cgcm run`",
            path.display()
        ),
    }
}

fn load_built(path: &Path) -> Result<BuiltScene> {
    let scene = load(path)?;
    scene
        .build()
        .with_context(|| format!("scene {}", path.display()))
}

fn cmd_validate(path: &Path) -> Result<()> {
    let scene = match load_document(path)? {
        SceneDocument::Rod(s) => s,
        SceneDocument::Continuum(c) => {
            return continuum::validate(&c).with_context(|| format!("scene {}", path.display()))
        }
        SceneDocument::Rod3d(r) => {
            return rod3d::validate(&r).with_context(|| format!("scene {}", path.display()))
        }
    };
    scene
        .validate()
        .with_context(|| format!("scene {}", path.display()))?;
    out!(
        "ok: {} ({} analysis, {} segment(s), {} probe(s))",
        scene.title,
        scene.analysis_kind().name(),
        scene.segments.len(),
        scene.probes.len()
    );
    Ok(())
}

fn cmd_modal(path: &Path, modes: Option<usize>, out: Option<&Path>) -> Result<()> {
    let mut built = load_built(path)?;
    let omega = match (&built.scene.analysis, modes) {
        (cgcm::scene::Analysis::Modal(_), None) => {
            let history = run_with(&mut built, &mut |_| {})
                .map_err(|f| anyhow::anyhow!("{f}"))
                .context("modal analysis")?;
            history.omega
        }
        (analysis, n) => {
            let n = n
                .or(match analysis {
                    cgcm::scene::Analysis::Modal(m) => m.modes,
                    _ => None,
                })
                .unwrap_or(5);
            anyhow::ensure!(n >= 1, "--modes must be at least 1");
            let free = built
                .model
                .constrained_mask()
                .iter()
                .filter(|&&c| !c)
                .count();
            anyhow::ensure!(
                n <= free,
                "--modes {n}: the model has {free} free dofs, so at most {free} modes"
            );
            let zero = vec![0.0; built.model.n_dofs()];
            cgcm::solve::modal_analysis(&built.model, &zero, n)
                .context("modal analysis about the reference state")?
                .omega
        }
    };
    // The file first: a reader that closes stdout early (`| head`) must not cost it.
    if let Some(dir) = out {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        write_atomic(&dir.join("modes.csv"), &output::modes_csv(&omega)?)?;
    }
    out!("{:>4}  {:>16}  {:>16}", "mode", "omega [rad/s]", "f [Hz]");
    for (i, w) in omega.iter().enumerate() {
        out!(
            "{:>4}  {:>16.9e}  {:>16.9e}",
            i + 1,
            w,
            w / (2.0 * std::f64::consts::PI)
        );
    }
    Ok(())
}

fn cmd_run(path: &Path, out: &Path, quiet: bool) -> Result<()> {
    let start = Instant::now();
    let scene = match load_document(path)? {
        SceneDocument::Rod(s) => s,
        SceneDocument::Continuum(c) => return continuum::run(path, &c, out),
        SceneDocument::Rod3d(r) => return rod3d::run(path, &r, out),
    };
    let mut built = scene
        .build()
        .with_context(|| format!("scene {}", path.display()))?;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    output::remove_stray(out)?;
    let signals = signals::Signals::install().context("installing the signal handlers")?;
    let staging = Staging::new(out)?;
    let stage = staging.dir.clone();
    let resolved = built.scene.resolved_toml()?;
    write_atomic(&stage.join("scene.resolved.toml"), resolved.as_bytes())?;

    let kind = built.scene.analysis_kind();
    // (a scene whose end cannot be scheduled fails in the run itself, with its partial results)
    if let Ok(Some(b)) = step_budget(&built) {
        if !b.suffices() {
            eprintln!(
                "warning: the end time needs at least {:e} steps of dt_max, more than the step \
                 budget of {} steps ({}): the run will stop with status step_budget before its \
                 end; set analysis.max_steps to go further",
                b.min_steps,
                b.max_steps,
                budget_source(&b)
            );
        }
    }
    let bar = (kind == AnalysisKind::Dynamic && !quiet).then(|| {
        let bar = ProgressBar::new(1000);
        bar.set_style(
            ProgressStyle::with_template(
                "{bar:40.cyan/blue} {percent:>3}% {msg} [{elapsed_precise} < {eta_precise}]",
            )
            .expect("a valid template"),
        );
        bar
    });
    let on_step = |p: &Progress| {
        if let Some(bar) = &bar {
            if p.end_time > 0.0 {
                bar.set_position((1000.0 * p.time / p.end_time).round() as u64);
            }
            bar.set_message(format!("step {} t = {:.4e} s", p.step, p.time));
        }
    };
    let result = run_until(&mut built, &mut |p| {
        on_step(p);
        if signals.received().is_some() {
            Control::Stop
        } else {
            Control::Continue
        }
    });
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    let solve_time = start.elapsed();
    let how_far = |h: &History, error: String| {
        let last = h.last();
        Failure {
            error,
            last_step: last.map(|s| s.step),
            last_time: last.map(|s| s.time),
            last_load_factor: last.map(|s| s.load_factor),
        }
    };
    match result {
        Ok(history) if history.termination == Some(Termination::Observer) => {
            let sig = signals.received().unwrap_or(2);
            let name = signals::name(sig);
            let info = how_far(&history, format!("interrupted by {name}"));
            let (step, time) = (info.last_step, info.last_time);
            write_results(&stage, &built, &history, RunEnd::Interrupted(info))
                .context("writing the partial results of the interrupted run")?;
            staging.commit(out)?;
            eprintln!(
                "interrupted by {name} after step {} (t = {:e} s); the history so far is in {}",
                step.unwrap_or(0),
                time.unwrap_or(0.0),
                out.join("probes.partial.csv").display()
            );
            std::process::exit(128 + sig);
        }
        Ok(history) => {
            write_results(&stage, &built, &history, RunEnd::Finished)?;
            staging.commit(out)?;
            report(&built, &history);
            eprintln!(
                "wrote {} in {:.2} s (build and solve {:.2} s)",
                out.display(),
                start.elapsed().as_secs_f64(),
                solve_time.as_secs_f64()
            );
            Ok(())
        }
        Err(failure) => {
            let h = &failure.history;
            let info = how_far(h, failure.error.to_string());
            write_results(&stage, &built, h, RunEnd::Failed(info))
                .context("writing the partial results of the failed run")?;
            staging.commit(out)?;
            Err(anyhow::anyhow!("{failure}")).with_context(|| {
                format!(
                    "run of {} failed; the history up to the last accepted step is in {}",
                    path.display(),
                    out.join("probes.partial.csv").display()
                )
            })
        }
    }
}

/// Write the results; of a failed or interrupted run, under the `.partial` names.
fn write_results(out: &Path, built: &BuiltScene, history: &History, end: RunEnd) -> Result<()> {
    let partial = end.partial();
    let name = |stem: &str, ext: &str| {
        if partial {
            out.join(format!("{stem}.partial.{ext}"))
        } else {
            out.join(format!("{stem}.{ext}"))
        }
    };
    if !history.steps.is_empty() {
        write_atomic(&name("probes", "csv"), &output::probes_csv(history)?)?;
        write_atomic(
            &name("nodes", "csv"),
            &output::nodes_csv(built, &history.u)?,
        )?;
    }
    if !history.omega.is_empty() {
        write_atomic(&out.join("modes.csv"), &output::modes_csv(&history.omega)?)?;
    }
    if !history.frames.is_empty() {
        let pvd = if partial {
            "frames.partial.pvd"
        } else {
            "frames.pvd"
        };
        output::write_frames(out, built, &history.frames, pvd)?;
    }
    // The summary goes last: its presence says every other file of the run is in place.
    let summary = Summary::new(built, history, end);
    write_atomic(&name("summary", "json"), &summary.to_json()?)?;
    Ok(())
}

/// Where a step budget comes from, for messages.
fn budget_source(b: &StepBudget) -> String {
    if b.default {
        format!(
            "the default budget cgcm::scene::DEFAULT_MAX_STEPS = {}: analysis.max_steps not given",
            cgcm::scene::DEFAULT_MAX_STEPS
        )
    } else {
        format!("analysis.max_steps = {}", b.max_steps)
    }
}

fn report(built: &BuiltScene, history: &History) {
    if history.termination == Some(Termination::StepBudget) {
        let last = history.last();
        let (max_steps, source) = history
            .step_budget
            .map_or((0, String::new()), |b| (b.max_steps, budget_source(&b)));
        eprintln!(
            "warning: the run stopped at its step budget of {max_steps} accepted steps ({source}) \
             at t = {:e} s, before its end time {:e} s; summary.json says \"status\": \
             \"step_budget\"; set analysis.max_steps to go further",
            last.map_or(0.0, |s| s.time),
            history.end_time.unwrap_or(f64::NAN)
        );
    }
    out!(
        "{}: {} analysis, {} step(s), {} Newton iteration(s), {} rejected",
        built.scene.title,
        history.kind.name(),
        history.steps.len().saturating_sub(1),
        history.newton_iterations(),
        history.rejected()
    );
    if let Some(last) = history.last() {
        for (name, p) in history.probe_names.iter().zip(&last.probes) {
            out!(
                "  {name}: u_x = {:.6e} m, u_y = {:.6e} m, rotation = {:.6e} rad",
                p[0],
                p[1],
                p[2]
            );
        }
        for (c, r) in history.reaction_columns.iter().zip(&last.reactions) {
            out!("  {c} = {r:.6e}");
        }
    }
    for (i, w) in history.omega.iter().enumerate() {
        out!("  mode {}: omega = {w:.9e} rad/s", i + 1);
    }
    for (column, peak) in output::peaks(built, history) {
        out!(
            "  peak {column} = {:.6e} at displacement {:.6e} (t = {:.6e} s, step {})",
            peak.value,
            peak.displacement,
            peak.time,
            peak.step
        );
        match peak.u_jump {
            Some(u) => out!("  jump-off of {column}: u_jump = {u:.6e}"),
            None if built.scene.effects.adhesion.is_some() => out!(
                "  no jump-off of {column}: the adhesive segments never got farther than {} r0 \
                 from the substrate (still attached at the end)",
                cgcm::spatula::pulloff::DETACHED_GAP_R0
            ),
            None => {}
        }
        if peak.at_last_step {
            eprintln!(
                "warning: the peak of {column} is its last recorded value: the run ended while it \
                 was still rising (still attached?), so the true peak may lie beyond the end"
            );
        }
    }
    if let Some(t) = history.termination {
        let why = match t {
            Termination::EndTime => "its end time",
            Termination::StepBudget => "its step budget (analysis.max_steps, before its end time)",
            Termination::Observer => "a stop request",
        };
        out!("  ended at {why}");
    }
}
