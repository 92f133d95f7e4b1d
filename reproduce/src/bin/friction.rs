//! Adhesive friction at the spatula level (`figures/friction/`): the spatula pulled at an angle,
//! with and without the coupled adhesion-friction law (`reproduce::friction`).
use reproduce::{friction, output::figures_dir};

fn main() -> anyhow::Result<()> {
    reproduce::cli::no_options("friction", "Adhesive friction at the spatula level: pull-angle sweep and normal pulls with friction (writes figures/friction)");
    let t = std::time::Instant::now();
    let cases = friction::cases();
    eprintln!(
        "friction: {} spatula pull-off runs in parallel ...",
        cases.len()
    );
    let runs = friction::run_all(&cases)?;
    for (r, _) in &runs {
        eprintln!(
            "  {:>10} theta = {:>5} deg, mu = {:.1}, shaft {:.0} deg, h x {}, penalty {:.0e}, mesh x {}, step x {}: P_max = {:.3} nN at u = {:.1} nm, u_jump = {:.1} nm",
            r.case.family,
            r.case.pull_angle_deg,
            r.case.friction_coefficient,
            r.case.shaft_angle_deg,
            r.case.thickness_scale,
            r.case.penalty,
            r.case.mesh_factor,
            r.case.step_factor,
            r.p_max_n * 1e9,
            r.u_at_p_max_m * 1e9,
            r.u_jump_m * 1e9
        );
    }
    friction::write(&figures_dir().join("friction"), &runs)?;
    eprintln!("friction: {:.1} s", t.elapsed().as_secs_f64());
    Ok(())
}
