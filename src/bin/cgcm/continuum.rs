//! `cgcm run` and `cgcm validate` of a continuum scene ([`cgcm::scene::continuum`]): the
//! load-vs-approach CSV `curve.csv`, `summary.json` (pull-off and the comparison with contact
//! theory) and `scene.resolved.toml`, each written atomically; the summary last.
//!
//! As a rod run, a continuum run writes into a staging directory ([`Staging`]) that replaces the
//! earlier outputs only when the run ends, so a run that is killed (a continuum run has no stop
//! hook: SIGINT and SIGTERM end it at once) leaves the earlier results whole, and its staging
//! directory is removed by the next run ([`remove_stray`]). A failed run (the library path returns
//! no partial history) ends with `scene.resolved.toml` and a `summary.partial.json` with
//! `"status": "failed"` and the error.

use super::output::{num, remove_stray, write_atomic, Staging};
use anyhow::{Context, Result};
use cgcm::scene::continuum::{ContinuumRun, ContinuumScene, TheoryComparison};
use serde::Serialize;
use std::path::Path;

/// `curve.csv`: one row per converged path point. `delta` is the grip displacement (positive away
/// from the neighbour), `approach = -delta`, `pull` the pull force P (positive tensile) [N] or
/// [N/m] (cylinder), `contact_radius` [m].
pub fn curve_csv(run: &ContinuumRun) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["point", "delta", "approach", "pull", "contact_radius"])?;
    for (i, p) in run.points.iter().enumerate() {
        w.write_record([
            i.to_string(),
            num(p.delta),
            num(0.0 - p.delta),
            num(p.pull),
            num(p.contact_radius),
        ])?;
    }
    Ok(w.into_inner()?)
}

/// `summary.json` of a continuum run.
#[derive(Serialize)]
struct ContinuumSummary<'a> {
    title: &'a str,
    analysis: &'static str,
    status: &'static str,
    shape: String,
    neighbour: String,
    formulation: String,
    dofs: usize,
    points: usize,
    end: &'static str,
    newton_iterations: usize,
    rejected: usize,
    pulloff: f64,
    pulloff_unit: &'static str,
    theory: &'a TheoryComparison,
}

/// `summary.partial.json` of a failed continuum run.
#[derive(Serialize)]
struct FailedSummary<'a> {
    title: &'a str,
    analysis: &'static str,
    status: &'static str,
    error: String,
}

fn name<T: Serialize>(x: &T) -> String {
    serde_json::to_value(x)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}

/// Validate a continuum scene and build its model (meshing included).
pub fn validate(scene: &ContinuumScene) -> Result<()> {
    let sm = scene.build()?;
    let c = &scene.resolved().continuum;
    out!(
        "ok: {} (continuum {} on {}, {} formulation, {} dofs, {} path targets)",
        scene.title,
        name(&c.shape),
        name(&c.neighbour),
        name(&c.formulation),
        sm.model.n_dofs(),
        scene.targets().len()
    );
    Ok(())
}

/// Run a continuum scene into `out`.
pub fn run(path: &Path, scene: &ContinuumScene, out: &Path) -> Result<()> {
    let start = std::time::Instant::now();
    scene
        .validate()
        .with_context(|| format!("scene {}", path.display()))?;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    remove_stray(out)?;
    let staging = Staging::new(out)?;
    let stage = staging.dir.clone();
    write_atomic(
        &stage.join("scene.resolved.toml"),
        scene.resolved_toml()?.as_bytes(),
    )?;
    let result = match scene.run() {
        Ok(r) => r,
        Err(e) => {
            let failure = FailedSummary {
                title: &scene.title,
                analysis: "continuum",
                status: "failed",
                error: e.to_string(),
            };
            return Err(staging.fail(out, &failure, e, path, "no path results"));
        }
    };
    write_atomic(&stage.join("curve.csv"), &curve_csv(&result)?)?;
    let c = &scene.resolved().continuum;
    let summary = ContinuumSummary {
        title: &scene.title,
        analysis: "continuum",
        status: "complete",
        shape: name(&c.shape),
        neighbour: name(&c.neighbour),
        formulation: name(&c.formulation),
        dofs: result.dofs,
        points: result.points.len(),
        end: if result.limit_point {
            "limit_point"
        } else {
            "completed"
        },
        newton_iterations: result.iterations,
        rejected: result.rejected,
        pulloff: result.pulloff,
        pulloff_unit: match c.shape {
            cgcm::scene::continuum::Shape::Sphere => "N",
            cgcm::scene::continuum::Shape::Cylinder => "N/m",
        },
        theory: &result.theory,
    };
    let mut json = serde_json::to_string_pretty(&summary)?;
    json.push('\n');
    // The summary goes last: its presence says every other file of the run is in place.
    write_atomic(&stage.join("summary.json"), json.as_bytes())?;
    staging.commit(out)?;
    let t = &result.theory;
    out!(
        "{}: continuum, {} point(s), {} Newton iteration(s), {} rejected, {}",
        scene.title,
        result.points.len(),
        result.iterations,
        result.rejected,
        summary.end
    );
    out!(
        "  pull-off P = {:.6e} {}, {} = {:.4} (JKR {:.4}{}{}), Tabor {:.3}",
        result.pulloff,
        summary.pulloff_unit,
        t.normalisation,
        t.normalised_pulloff,
        t.jkr,
        t.dmt.map(|d| format!(", DMT {d:.4}")).unwrap_or_default(),
        t.maugis_dugdale
            .map(|m| format!(", MD {m:.4}"))
            .unwrap_or_default(),
        t.tabor
    );
    eprintln!(
        "wrote {} in {:.2} s",
        out.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
