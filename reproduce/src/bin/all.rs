//! Regenerate every figure: runs each figure command of this crate in turn, as
//! `cargo run --release -p reproduce --bin NAME` (so each is built and up to date). The
//! work-precision study (`accuracy`, ~8 min for its spatula part) and the geometry identification
//! (`identify`, ~8 min, whose result the library's `TAPE_NECK` holds) and the snap-resolution
//! study (`snap`, ~5 min) are not part of it: run them on their own.
use std::process::Command;

/// The figure commands, in order.
const FIGURES: &[&str] = &[
    "verify_potential",
    "verify_rod",
    "fig2",
    "fig3",
    "spatula_variants",
    "fig1",
    "fig4",
    "fig5",
    "seta3d",
    "quasistatic",
    "sphere3d",
    "friction",
    "friction_seta",
];

fn main() -> anyhow::Result<()> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let t = std::time::Instant::now();
    for name in FIGURES {
        eprintln!("== {name}");
        let status = Command::new(&cargo)
            .args([
                "run",
                "--quiet",
                "--release",
                "-p",
                "reproduce",
                "--bin",
                name,
            ])
            .status()?;
        if !status.success() {
            anyhow::bail!("{name} failed with {status}");
        }
    }
    eprintln!(
        "all figures regenerated in {:.1} s",
        t.elapsed().as_secs_f64()
    );
    Ok(())
}
