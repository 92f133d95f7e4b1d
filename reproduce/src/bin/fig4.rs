//! Paper Fig. 4: the deformed seta at u = 0, 16, 22, 25, 27 and 30 um for v = 0.1 m/s, on the tree
//! branching in 3-D (`figures/fig4`: side and front views, the tip region enlarged at 27 um).
//! `--planar` instead draws the planar tree variant (`figures/fig4/planar`).
use cgcm::seta_pulloff::run_seta_pulloff;
use clap::Parser;
use reproduce::{output::figures_dir, seta, seta3d};

#[derive(Parser)]
#[command(
    name = "fig4",
    about = "Paper Fig. 4: the deformed seta at the paper's six displacements, v = 0.1 m/s (writes figures/fig4)"
)]
struct Args {
    /// Draw the planar tree variant instead (figures/fig4/planar).
    #[arg(long)]
    planar: bool,
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let t = std::time::Instant::now();
    let bar = indicatif::ProgressBar::new(1000);
    if args.planar {
        let curves = seta::read_spatula_curves(&figures_dir().join("fig3"))?;
        let (law, _) = seta::fit_law(&curves)?;
        let calibration = seta::calibrated_geometry()?;
        let result = run_seta_pulloff(
            &calibration.geometry,
            &law,
            &seta::settings(0.1),
            &mut |f| bar.set_position((f * 1000.0) as u64),
        )?;
        bar.finish_and_clear();
        let dir = figures_dir().join("fig4/planar");
        std::fs::create_dir_all(&dir)?;
        seta::write_fig4(&dir, &calibration, &result)?;
        eprintln!(
            "fig4 --planar: u_jump = {:.2} um; {:.1} s",
            result.analysis.u_jump * 1e6,
            t.elapsed().as_secs_f64()
        );
        return Ok(());
    }
    let dir = figures_dir().join("fig4");
    std::fs::create_dir_all(&dir)?;
    let r = seta3d::regenerate_fig4(&dir, &mut |f| bar.set_position((f * 1000.0) as u64))?;
    bar.finish_and_clear();
    eprintln!(
        "fig4: 3-D seta at 0.1 m/s, u_jump = {:.2} um; {:.1} s",
        r.analysis.u_jump * 1e6,
        t.elapsed().as_secs_f64()
    );
    Ok(())
}
