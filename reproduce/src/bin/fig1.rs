//! Paper Fig. 1: the multiscale model (seta, spatula, molecular law) drawn from the real geometries
//! and the law.
use reproduce::{output::figures_dir, seta};

fn main() -> anyhow::Result<()> {
    reproduce::cli::no_options("fig1", "Paper Fig. 1: the multiscale model drawn from the real geometries and the law (writes figures/fig1)");
    let calibration = seta::calibrated_geometry()?;
    seta::write_fig1(&figures_dir().join("fig1"), &calibration)?;
    eprintln!("fig1: written");
    Ok(())
}
