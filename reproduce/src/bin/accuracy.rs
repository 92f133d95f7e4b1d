//! Work-precision study of the spatula pull-off: `figures/accuracy/`.
//!
//! `accuracy` runs the full study (both velocities, every knob) and renders it; `--quick` runs a
//! smaller ladder (three levels per knob); `--render` redraws the plots and README from the
//! committed `runs.csv` and `references.json` without running anything; `--seta3d` adds the 3-D
//! seta's convergence in mesh and step at 0.1 m/s (`seta3d_convergence.md`, about 10 min).
use clap::Parser;
use reproduce::output::figures_dir;
use reproduce::studies::accuracy::{self, Family};

#[derive(Parser)]
#[command(about = "Work-precision study of the spatula pull-off")]
struct Args {
    /// A smaller study (three levels per knob, reference = together level 2).
    #[arg(long)]
    quick: bool,
    /// Only redraw the figure and README from the data in the output folder.
    #[arg(long)]
    render: bool,
    /// Runs at a time (each run is single-threaded).
    #[arg(long, default_value_t = 2)]
    jobs: usize,
    /// Velocities [m/s].
    #[arg(long, value_delimiter = ',', default_values_t = accuracy::VELOCITIES)]
    velocities: Vec<f64>,
    /// Only run the cases of these families (exploration; the `together` ladder is always run).
    #[arg(long, value_delimiter = ',')]
    families: Vec<Family>,
    /// Output folder (default: figures/accuracy).
    #[arg(long)]
    out: Option<std::path::PathBuf>,
    /// Skip the spatula study (keep its committed data).
    #[arg(long)]
    no_spatula: bool,
    /// Skip the seta study (keep its committed data, if any).
    #[arg(long)]
    no_seta: bool,
    /// Also run the 3-D seta's convergence study (the tree of figures/fig5, mesh and step at
    /// 0.1 m/s; about 10 min on 2 cores).
    #[arg(long)]
    seta3d: bool,
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let dir = args.out.unwrap_or_else(|| figures_dir().join("accuracy"));
    let t = std::time::Instant::now();
    if !args.render && !args.no_seta {
        let law = accuracy::seta_law(&figures_dir().join("fig3"))?;
        let calibrated = reproduce::seta::calibrated_geometry()?;
        let mut cases = Vec::new();
        for &v in &accuracy::SETA_VELOCITIES {
            cases.extend(accuracy::seta_cases(&calibrated.geometry, v, args.quick));
        }
        eprintln!("accuracy: {} seta runs ...", cases.len());
        let (rows, refs) = accuracy::seta_study(&cases, &law, args.jobs)?;
        accuracy::write_seta_data(&dir, &rows, &refs)?;
    }
    if !args.render && args.seta3d {
        let cases = reproduce::seta3d::CONVERGENCE_CASES;
        eprintln!(
            "accuracy: {} runs of the 3-D seta at 0.1 m/s ...",
            cases.len()
        );
        let rows = reproduce::seta3d::convergence_study(0.1, &cases)?;
        std::fs::create_dir_all(&dir)?;
        reproduce::seta3d::write_convergence(&dir, 0.1, &rows)?;
    }
    if !args.render && !args.no_spatula {
        let mut cases = Vec::new();
        for &v in &args.velocities {
            cases.extend(accuracy::cases(v, args.quick));
        }
        if !args.families.is_empty() {
            cases.retain(|c| {
                c.families
                    .0
                    .iter()
                    .any(|(f, _)| *f == Family::Together || args.families.contains(f))
            });
        }
        // The most expensive first, so that the pool is not left waiting on one long run.
        cases.sort_by_key(|c| {
            std::cmp::Reverse(
                c.geometry.element_count()
                    * c.geometry.order
                    * (1e-9 / c.settings.max_displacement_step).ceil() as usize,
            )
        });
        eprintln!(
            "accuracy: {} runs, {} at a time ({} logical cores) ...",
            cases.len(),
            args.jobs,
            std::thread::available_parallelism().map_or(1, |n| n.get())
        );
        let outcomes = accuracy::run_cases(&cases, args.jobs)?;
        let study = accuracy::analyse(&outcomes)?;
        accuracy::write_data(&dir, &study)?;
    }
    let study = accuracy::read_data(&dir)?;
    accuracy::render(&dir, &study)?;
    for r in &study.references {
        eprintln!(
            "  v = {} m/s: P_max,ref = {:.5} nN (order {:.2}, est. error {:.1e}), u_jump,ref = {:.3} nm",
            r.velocity,
            r.p_max.value * 1e9,
            r.p_max.order,
            r.p_max.error / r.p_max.value,
            r.u_jump.value * 1e9
        );
    }
    eprintln!(
        "accuracy: written to {} in {:.1} s",
        dir.display(),
        t.elapsed().as_secs_f64()
    );
    Ok(())
}
