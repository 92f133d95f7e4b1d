//! The quasi-static spatula pull-off past jump-off (arc-length continuation) against the slow
//! dynamic pull-offs of the thick-neck spatula: figures/quasistatic/.
use cgcm::geometry::spatula::SpatulaGeometry;
use reproduce::{output::figures_dir, quasistatic};

fn main() -> anyhow::Result<()> {
    reproduce::cli::no_options("quasistatic", "The quasi-static spatula pull-off past jump-off against the slow dynamic runs (writes figures/quasistatic)");
    let t = std::time::Instant::now();
    // The thick-neck variant: for the tape-neck spatula of the figures the continuation from the
    // adhering state follows a branch on which P keeps growing (277.8 nN at u = 530.7 nm, measured)
    // instead of the peel that the slow dynamic pulls show; that branch is not yet understood.
    let geometry = SpatulaGeometry::thick_neck();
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
