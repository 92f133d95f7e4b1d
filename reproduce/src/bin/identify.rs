//! The spatula geometry identified as a declared inverse problem (see `reproduce::identify`):
//! targets, the Nelder-Mead fit, the sensitivity table, the first-order spread of the predictions,
//! and the two modal boundary conditions side by side. Writes `figures/identify/`.
//!
//! `--max-iters N` bounds the Nelder-Mead iterations (default 40), `--step` sizes the initial
//! simplex (default 3 %); `--render` redraws the folder from its `results.json`;
//! `--sensitivity-only` keeps the committed fit (`results.json`) and recomputes the sensitivity
//! table at its identified point (after a knob is added to `identify::knobs`; the whole run, fit and
//! sensitivity, took 73 s on 2 cores on 2026-12-25).
use anyhow::Context;
use cgcm::geometry::spatula::{SpatulaGeometry, TAPE_NECK};
use cgcm::pulloff::ModalSupport;
use clap::Parser;
use reproduce::identify::{self, Features};
use reproduce::output::figures_dir;

#[derive(Parser)]
struct Args {
    /// Bound on the Nelder-Mead iterations.
    #[arg(long, default_value_t = 40)]
    max_iters: u64,
    /// Relative size of the initial simplex around the library's TAPE_NECK.
    #[arg(long, default_value_t = 0.03)]
    step: f64,
    /// Redraw figures/identify from its results.json instead of computing.
    #[arg(long)]
    render: bool,
    /// Keep the committed fit and recompute only the sensitivity table at its identified point.
    #[arg(long, conflicts_with = "render")]
    sensitivity_only: bool,
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let dir = figures_dir().join("identify");
    let committed = || -> anyhow::Result<identify::StudyResults> {
        let text = std::fs::read_to_string(dir.join("results.json"))
            .context("reading figures/identify/results.json (run without --render first)")?;
        Ok(serde_json::from_str(&text)?)
    };
    let results: identify::StudyResults = if args.render {
        committed()?
    } else if args.sensitivity_only {
        // The study's wall time stays the fit's: the rows already there come out bit for bit the same.
        let mut r = committed()?;
        let g = SpatulaGeometry::tape_neck().with_tape(r.identified);
        eprintln!("identify: sensitivity only (central differences, +-5 %) ...");
        r.sensitivity = identify::sensitivity(&g, &r.features, 0.05, &|k| eprintln!("  {k}"))?;
        r.knobs = knob_values(&g);
        r
    } else {
        compute(args.max_iters, args.step)?
    };
    identify::write_study(&dir, &results)?;
    eprintln!("identify: wrote {}", dir.display());
    Ok(())
}

fn compute(max_iters: u64, step: f64) -> anyhow::Result<identify::StudyResults> {
    let t = std::time::Instant::now();
    let base = SpatulaGeometry::tape_neck();
    eprintln!(
        "identify: Nelder-Mead from the library's TAPE_NECK ({max_iters} iterations at most)"
    );
    let id = identify::identify(
        base,
        TAPE_NECK,
        step,
        max_iters,
        Box::new(|e| {
            eprintln!(
                "  h = {:.3} nm, L = {:.2} nm, s = {:.4}, t = {:.4}: cost {:.4e}{}",
                e.params.thickness * 1e9,
                e.params.pad_length * 1e9,
                e.params.width_scale,
                e.params.pad_taper,
                e.cost,
                e.features.map_or(String::new(), |f| format!(
                    " (omega1 {:.4e}, u_jump {:.2} nm, P_max {:.3}/{:.3}/{:.3} nN)",
                    f.omega1,
                    f.u_jump[1] * 1e9,
                    f.p_max[0] * 1e9,
                    f.p_max[1] * 1e9,
                    f.p_max[2] * 1e9
                ))
            )
        }),
    )?;
    let g = base.with_tape(id.params);
    eprintln!("identify: sensitivity (central differences, +-5 %) ...");
    let sens = identify::sensitivity(&g, &id.features, 0.05, &|k| eprintln!("  {k}"))?;
    eprintln!("identify: the adhered modal support for comparison ...");
    let adhered = adhered_comparison(&g)?;
    Ok(identify::StudyResults {
        identified: id.params,
        features: id.features,
        cost: id.cost,
        iterations: id.iterations,
        history: id.history,
        knobs: knob_values(&g),
        feature_names: id
            .features
            .named()
            .iter()
            .map(|(n, _)| n.to_string())
            .collect(),
        sensitivity: sens,
        adhered,
        wall_seconds: t.elapsed().as_secs_f64(),
    })
}

/// Every knob's value in `g`.
fn knob_values(g: &SpatulaGeometry) -> Vec<identify::KnobValue> {
    identify::knobs()
        .iter()
        .map(|k| identify::KnobValue {
            name: k.name.to_string(),
            identified: k.identified,
            value: (k.get)(g),
        })
        .collect()
}

/// omega_1 and P_max at the three velocities when c_s comes from the adhered modal analysis.
fn adhered_comparison(g: &SpatulaGeometry) -> anyhow::Result<Features> {
    identify::evaluate_with(g, ModalSupport::Adhered)
}
