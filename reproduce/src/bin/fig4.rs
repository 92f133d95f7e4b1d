//! Paper Fig. 4: the deformed seta at u = 0, 16, 22, 25, 27 and 30 um for v = 0.1 m/s.
use cgcm::seta_pulloff::run_seta_pulloff;
use reproduce::{output::figures_dir, seta};

fn main() -> anyhow::Result<()> {
    let t = std::time::Instant::now();
    let curves = seta::read_spatula_curves(&figures_dir().join("fig3"))?;
    let (law, _) = seta::fit_law(&curves)?;
    let calibration = seta::calibrated_geometry()?;
    let bar = indicatif::ProgressBar::new(1000);
    let result = run_seta_pulloff(
        &calibration.geometry,
        &law,
        &seta::settings(0.1),
        &mut |f| bar.set_position((f * 1000.0) as u64),
    )?;
    bar.finish_and_clear();
    seta::write_fig4(&figures_dir().join("fig4"), &calibration, &result)?;
    eprintln!(
        "fig4: u_jump = {:.2} um; {:.1} s",
        result.analysis.u_jump * 1e6,
        t.elapsed().as_secs_f64()
    );
    Ok(())
}
