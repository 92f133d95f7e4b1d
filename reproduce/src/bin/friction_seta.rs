//! Adhesive friction at the seta level (`figures/friction/seta/`): the 3-D seta under a
//! preload-drag-pull protocol with and without the spatula's friction (`reproduce::seta_friction`).
use reproduce::{output::figures_dir, seta_friction};

fn main() -> anyhow::Result<()> {
    reproduce::cli::no_options("friction_seta", "Adhesive friction at the seta level: the 3-D seta pushed, dragged and pulled (writes figures/friction/seta)");
    let t = std::time::Instant::now();
    eprintln!("friction_seta: the spatula with friction (drag, 7 normal pulls) ...");
    let laws = seta_friction::tip_laws()?;
    eprintln!(
        "  shear capacity T = {:.3} nN, stick stiffness k = {:.4e} N/m (normal {:.3} nN at T); normal law fit RMS {:.2} % of P_max; {:.1} s",
        laws.tangential.capacity * 1e9,
        laws.tangential.stiffness,
        laws.drag_normal_at_capacity * 1e9,
        laws.fit.rms_rel * 100.0,
        t.elapsed().as_secs_f64()
    );
    for (v, p) in &laws.normal_p_max {
        eprintln!(
            "  normal pull with friction at {v} m/s: P_max = {:.3} nN",
            p * 1e9
        );
    }
    let paper = reproduce::seta3d::figure_law()?;
    let geometry = reproduce::seta_friction::friction_geometry3()?;
    let variants = seta_friction::variants();
    eprintln!(
        "friction_seta: {} seta runs in parallel ...",
        variants.len()
    );
    let runs: Vec<_> = {
        use rayon::prelude::*;
        variants
            .par_iter()
            .map(|v| {
                let r = seta_friction::run_variant(v, &geometry, &laws, &paper, &mut |_| {});
                if let Ok((row, _)) = &r {
                    eprintln!("  {}: done in {:.0} s", v.name, row.wall_s);
                }
                r
            })
            .collect::<anyhow::Result<_>>()?
    };
    for (r, _) in &runs {
        eprintln!("  {r:?}");
    }
    seta_friction::write(&figures_dir().join("friction").join("seta"), &laws, &runs)?;
    eprintln!("friction_seta: {:.1} s", t.elapsed().as_secs_f64());
    Ok(())
}
