//! Paper Fig. 2: the deformed spatula at u = 0, 75, 152, 191, 195 and 250 nm for v = 0.1 m/s.
use cgcm::geometry::spatula::SpatulaGeometry;
use cgcm::pulloff::run_pulloff;
use reproduce::{output::figures_dir, spatula};

fn main() -> anyhow::Result<()> {
    reproduce::cli::no_options("fig2", "Paper Fig. 2: the deformed spatula at the paper's six displacements, v = 0.1 m/s (writes figures/fig2)");
    let t = std::time::Instant::now();
    let geometry = SpatulaGeometry::default();
    let bar = indicatif::ProgressBar::new(1000);
    let result = run_pulloff(&geometry, &spatula::settings(0.1), &mut |f| {
        bar.set_position((f * 1000.0) as u64)
    })?;
    bar.finish_and_clear();
    spatula::write_fig2(&figures_dir().join("fig2"), &geometry, &result)?;
    eprintln!(
        "fig2: u_jump = {:.1} nm; {:.1} s",
        result.analysis.u_jump * 1e9,
        t.elapsed().as_secs_f64()
    );
    Ok(())
}
