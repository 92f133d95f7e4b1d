//! Paper Fig. 5: the spatula law fitted to Fig. 3's data, then the seta pull-off at the paper's
//! seven velocities (in parallel): P(u) per velocity and P_max(v).
use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use reproduce::{output::figures_dir, seta};

fn main() -> anyhow::Result<()> {
    let t = std::time::Instant::now();
    let curves = seta::read_spatula_curves(&figures_dir().join("fig3"))?;
    let (law, report) = seta::fit_law(&curves)?;
    let (poly, poly_report) = seta::fit_polynomial(&curves)?;
    eprintln!(
        "fig5: spatula law fitted to {} curves: RMS {:.2} % of P_max (global polynomial: {:.1} %)",
        curves.len(),
        100.0 * report.rms_rel,
        100.0 * poly_report.rms_rel
    );
    let calibration = seta::calibrated_geometry()?;
    eprintln!(
        "fig5: stalk diameter {:.4} um -> omega_1 = {:.5e} rad/s; {} seta pull-off runs in parallel ...",
        calibration.geometry.stalk_diameter * 1e6,
        calibration.omega1,
        seta::VELOCITIES.len()
    );
    let multi = MultiProgress::new();
    let style = ProgressStyle::with_template("{prefix:>10} {bar:40} {percent:>3}% {elapsed}")?;
    let bars: Vec<ProgressBar> = seta::VELOCITIES
        .iter()
        .map(|v| {
            let b = multi.add(ProgressBar::new(1000));
            b.set_style(style.clone());
            b.set_prefix(format!("{v} m/s"));
            b
        })
        .collect();
    let results = seta::run_all(&calibration.geometry, &law, &seta::VELOCITIES, &|i, f| {
        bars[i].set_position((f * 1000.0) as u64)
    })?;
    bars.iter().for_each(ProgressBar::finish_and_clear);
    let s = seta::write_fig5(
        &figures_dir().join("fig5"),
        &curves,
        &calibration,
        &law,
        &report,
        (&poly, &poly_report),
        &seta::VELOCITIES,
        &results,
    )?;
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
        "fig5: omega1 = {:.4e} rad/s, c_s = {:.4} us; {:.1} s",
        s.omega1_rad_s,
        s.c_s_s * 1e6,
        t.elapsed().as_secs_f64()
    );
    Ok(())
}
