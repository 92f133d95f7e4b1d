//! Probe: one 3-D seta pull-off of the figure (`reproduce::seta3d`) at a velocity, for timing
//! and work counts.
//!
//! `cargo run --release -p reproduce --example seta3d_probe -- [v_m_s] [step_nm] [end_um]
//! [mesh_factor]` (defaults: 1 m/s, the figure's pull per step, end displacement and mesh) prints
//! the wall time, P_max, u_jump and the run's statistics (steps, rejections, Newton iterations
//! and, where the build counts them, the skipped and missed tangents).

use reproduce::seta3d::{calibrated_geometry3, figure_law, settings3};

fn main() -> anyhow::Result<()> {
    let v: f64 = match std::env::args().nth(1) {
        Some(a) => a
            .parse()
            .map_err(|e| anyhow::anyhow!("velocity `{a}` [m/s]: {e}"))?,
        None => 1.0,
    };
    let mut settings = settings3(v);
    if let Some(a) = std::env::args().nth(2) {
        settings.max_displacement_step = 1e-9
            * a.parse::<f64>()
                .map_err(|e| anyhow::anyhow!("step `{a}` [nm]: {e}"))?;
    }
    if let Some(a) = std::env::args().nth(3) {
        settings.end_displacement = 1e-6
            * a.parse::<f64>()
                .map_err(|e| anyhow::anyhow!("end `{a}` [um]: {e}"))?;
    }
    let mut geometry = calibrated_geometry3()?.geometry;
    if let Some(a) = std::env::args().nth(4) {
        let f: usize = a
            .parse()
            .map_err(|e| anyhow::anyhow!("mesh factor `{a}`: {e}"))?;
        geometry.tree.stalk_elements *= f;
        geometry.tree.branch_elements *= f;
    }
    let law = figure_law()?;
    let t = std::time::Instant::now();
    let r = cgcm::seta::pulloff3d::run_seta3_pulloff(&geometry, &law, &settings, &mut |_| {})?;
    println!(
        "v = {v} m/s: {:.2} s wall, P_max = {:.6e} N, u_jump = {:.6e} m",
        t.elapsed().as_secs_f64(),
        r.analysis.p_max,
        r.analysis.u_jump
    );
    println!("{:?}", r.analysis);
    println!("{:?}", r.stats);
    Ok(())
}
