//! Paper Fig. 5: the spatula law fitted to Fig. 3's data, then the seta pull-off at the paper's
//! seven velocities (in parallel, the slow runs first): P(u) per velocity and P_max(v), on the
//! tree branching in 3-D (`figures/fig5`), with the planar variant's P_max beside.
//!
//! `--planar` runs the planar tree variant (`figures/fig5/planar`; the 3-D figure reads its
//! `pmax.csv`, so run it first on a fresh tree); `--identify` the identification of the 3-D stalk
//! inclination from u_jump(0.1 m/s) (`figures/fig5/identify.md`).
use clap::Parser;
use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use reproduce::{output::figures_dir, seta, seta3d};

#[derive(Parser)]
#[command(
    name = "fig5",
    about = "Paper Fig. 5: the spatula law fitted to Fig. 3, then the seta pull-off at seven velocities (writes figures/fig5)"
)]
struct Args {
    /// Run the planar tree variant instead (figures/fig5/planar; the 3-D figure reads its pmax.csv).
    #[arg(long)]
    planar: bool,
    /// Identify the 3-D stalk inclination from u_jump(0.1 m/s) instead (figures/fig5/identify.md).
    #[arg(long, conflicts_with = "planar")]
    identify: bool,
}

fn bars(multi: &MultiProgress) -> anyhow::Result<Vec<ProgressBar>> {
    let style = ProgressStyle::with_template("{prefix:>10} {bar:40} {percent:>3}% {elapsed}")?;
    Ok(seta::VELOCITIES
        .iter()
        .map(|v| {
            let b = multi.add(ProgressBar::new(1000));
            b.set_style(style.clone());
            b.set_prefix(format!("{v} m/s"));
            b
        })
        .collect())
}

fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let t = std::time::Instant::now();
    let dir = figures_dir().join("fig5");
    std::fs::create_dir_all(&dir)?;
    if args.identify {
        eprintln!(
            "fig5 --identify: inclination in {:?} deg for u_jump(0.1 m/s) = {:.1} um ...",
            seta3d::INCLINATION_BRACKET_DEG,
            seta3d::U_JUMP_TARGET * 1e6
        );
        let best = seta3d::write_identification(&dir)?;
        eprintln!(
            "fig5 --identify: {} deg, u_jump = {:.2} um ({:.1} s); set \
             reproduce::seta3d::IDENTIFIED_INCLINATION_DEG to it",
            best.inclination_deg,
            best.u_jump_m * 1e6,
            t.elapsed().as_secs_f64()
        );
        return Ok(());
    }
    if !args.planar {
        let multi = MultiProgress::new();
        let bars = bars(&multi)?;
        let s = seta3d::regenerate_fig5(&dir, &|i, f| bars[i].set_position((f * 1000.0) as u64))?;
        bars.iter().for_each(ProgressBar::finish_and_clear);
        for r in &s.runs {
            eprintln!(
                "  v = {:>5} m/s: P_max = {:.3} uN at u = {:.2} um, u_jump = {:.2} um ({} steps, {} Newton)",
                r.v_m_s,
                r.p_max_n * 1e6,
                r.u_at_p_max_m * 1e6,
                r.u_jump_m * 1e6,
                r.steps,
                r.newton_iterations
            );
        }
        eprintln!(
            "fig5 (3-D seta): omega1 = {:.5e} rad/s, d_0 = {:.4} um; {:.1} s",
            s.omega1_rad_s,
            s.stalk_diameter_m * 1e6,
            t.elapsed().as_secs_f64()
        );
        return Ok(());
    }
    let dir = dir.join("planar");
    std::fs::create_dir_all(&dir)?;
    let law = seta::FigureLaw::fit(&figures_dir().join("fig3"))?;
    eprintln!(
        "fig5 --planar: spatula law fitted to {} curves: RMS {:.2} % of P_max (global polynomial: {:.1} %)",
        law.curves.len(),
        100.0 * law.report.rms_rel,
        100.0 * law.polynomial_report.rms_rel
    );
    let calibration = seta::calibrated_geometry()?;
    eprintln!(
        "fig5 --planar: stalk diameter {:.4} um -> omega_1 = {:.5e} rad/s; {} seta pull-off runs in parallel ...",
        calibration.geometry.stalk_diameter * 1e6,
        calibration.omega1,
        seta::VELOCITIES.len()
    );
    let multi = MultiProgress::new();
    let bars = bars(&multi)?;
    let results = seta::run_all(
        &calibration.geometry,
        &law.law,
        &seta::VELOCITIES,
        &|i, f| bars[i].set_position((f * 1000.0) as u64),
    )?;
    bars.iter().for_each(ProgressBar::finish_and_clear);
    let s = seta::write_fig5(&dir, &calibration, &law, &seta::VELOCITIES, &results)?;
    for r in &s.runs {
        eprintln!(
            "  v = {:>5} m/s: P_max = {:.3} uN at u = {:.2} um, u_jump = {:.2} um ({} steps)",
            r.v_m_s,
            r.p_max_n * 1e6,
            r.u_at_p_max_m * 1e6,
            r.u_jump_m * 1e6,
            r.steps
        );
    }
    eprintln!(
        "fig5 --planar: omega1 = {:.4e} rad/s, c_s = {:.4} us; {:.1} s",
        s.omega1_rad_s,
        s.c_s_s * 1e6,
        t.elapsed().as_secs_f64()
    );
    Ok(())
}
