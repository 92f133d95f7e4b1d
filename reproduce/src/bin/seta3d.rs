//! The 3-D seta's Fig. 4 and Fig. 5 (`figures/seta3d`): the reference tree branching in 3-D,
//! calibrated to the paper's omega_1, pulled off at the seven velocities (in parallel, the slow
//! runs first) with the spatula law fitted to Fig. 3. `--step-study` instead runs the time-step
//! study at 0.1 m/s (`figures/seta3d/step_study.md`); `--identify` the identification of the stalk
//! inclination from u_jump(0.1 m/s) (`figures/seta3d/identify.md`).
use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use reproduce::{output::figures_dir, seta, seta3d};

fn main() -> anyhow::Result<()> {
    let t = std::time::Instant::now();
    if std::env::args().any(|a| a == "--identify") {
        // the stalk inclination from u_jump(0.1 m/s) (figures/seta3d/identify.*)
        let dir = figures_dir().join("seta3d");
        std::fs::create_dir_all(&dir)?;
        eprintln!(
            "seta3d --identify: inclination in {:?} deg for u_jump(0.1 m/s) = {:.1} um ...",
            seta3d::INCLINATION_BRACKET_DEG,
            seta3d::U_JUMP_TARGET * 1e6
        );
        let best = seta3d::write_identification(&dir)?;
        eprintln!(
            "seta3d --identify: {} deg, u_jump = {:.2} um ({:.1} s); set \
             reproduce::seta3d::IDENTIFIED_INCLINATION_DEG to it",
            best.inclination_deg,
            best.u_jump_m * 1e6,
            t.elapsed().as_secs_f64()
        );
        return Ok(());
    }
    if std::env::args().any(|a| a == "--step-study") {
        // the time-step study at 0.1 m/s (figures/seta3d/step_study.*)
        let dir = figures_dir().join("seta3d");
        std::fs::create_dir_all(&dir)?;
        eprintln!("seta3d --step-study: 0.1 m/s at 20, 10 and 5 nm per step ...");
        for r in seta3d::step_study(&dir, 0.1, &[20.0, 10.0, 5.0])? {
            eprintln!(
                "  {} nm: P_max = {:.5} uN, u_jump = {:.4} um ({} steps, {:.0} s)",
                r.step_nm,
                r.p_max_n * 1e6,
                r.u_jump_m * 1e6,
                r.steps,
                r.wall_s
            );
        }
        eprintln!("seta3d --step-study: {:.1} s", t.elapsed().as_secs_f64());
        return Ok(());
    }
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
    let dir = figures_dir().join("seta3d");
    std::fs::create_dir_all(&dir)?;
    let s = seta3d::regenerate(&dir, &|i, f| bars[i].set_position((f * 1000.0) as u64))?;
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
        "seta3d: omega1 = {:.5e} rad/s, d_0 = {:.4} um; {:.1} s",
        s.omega1_rad_s,
        s.stalk_diameter_m * 1e6,
        t.elapsed().as_secs_f64()
    );
    Ok(())
}
