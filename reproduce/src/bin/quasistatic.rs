//! The quasi-static spatula pull-off past jump-off (arc-length continuation) against the slow
//! dynamic pull-offs: figures/quasistatic/.
use cgcm::geometry::spatula::SpatulaGeometry;
use reproduce::{output::figures_dir, quasistatic};

fn main() -> anyhow::Result<()> {
    let t = std::time::Instant::now();
    let geometry = SpatulaGeometry::default();
    let s = quasistatic::trace_static(&geometry)?;
    eprintln!(
        "quasistatic: static path {} points in {:.1} s; slow dynamic runs {:?} m/s ...",
        s.path.points.len(),
        t.elapsed().as_secs_f64(),
        quasistatic::SLOW_VELOCITIES
    );
    let dynamic = quasistatic::run_slow(&geometry)?;
    let summary =
        quasistatic::write_figure(&figures_dir().join("quasistatic"), &geometry, &s, &dynamic)?;
    eprintln!(
        "quasistatic: static P_max = {:.3} nN at u = {:.1} nm, jump-off at u = {:.1} nm; dynamic {:?}; {:.1} s",
        summary.static_p_max_n * 1e9,
        summary.static_u_at_p_max_m * 1e9,
        summary.static_u_jump_m * 1e9,
        summary.dynamic,
        t.elapsed().as_secs_f64()
    );
    Ok(())
}
