//! Paper Fig. 3: spatula P(u) at the seven pull-off velocities and P_max(v) with a quadratic fit.
use cgcm::geometry::spatula::SpatulaGeometry;
use reproduce::{output::figures_dir, spatula};

fn main() -> anyhow::Result<()> {
    reproduce::cli::no_options("fig3", "Paper Fig. 3: spatula P(u) at seven velocities and P_max(v) with a quadratic fit (writes figures/fig3)");
    let t = std::time::Instant::now();
    let geometry = SpatulaGeometry::default();
    eprintln!(
        "fig3: {} pull-off runs in parallel ...",
        spatula::VELOCITIES.len()
    );
    let results = spatula::run_all(&geometry, &spatula::VELOCITIES)?;
    let s = spatula::write_fig3(&figures_dir().join("fig3"), &geometry, &results)?;
    for r in &s.runs {
        eprintln!(
            "  v = {:>5} m/s: P_max = {:.3} nN at u = {:.1} nm, u_jump = {:.1} nm ({} steps)",
            r.v_m_s,
            r.p_max_n * 1e9,
            r.u_at_p_max_m * 1e9,
            r.u_jump_m * 1e9,
            r.steps
        );
    }
    eprintln!(
        "fig3: omega1 = {:.4e} rad/s, c_s = {:.4} ns; {:.1} s",
        s.omega1_rad_s,
        s.c_s_s * 1e9,
        t.elapsed().as_secs_f64()
    );
    Ok(())
}
