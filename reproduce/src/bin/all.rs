//! Regenerate every figure: runs each figure command of this crate in turn, as
//! `cargo run --release -p reproduce --bin NAME` (so each is built and up to date). The
//! work-precision study (`accuracy`, ~2 min for its spatula part and ~1 min for the planar seta's; `--seta3d` adds the
//! 3-D seta's convergence, ~4 min), the geometry identifications (`identify`, ~1.5 min, whose result the
//! library's `TAPE_NECK` holds; `fig5 --identify`, ~2.5 min, whose result
//! `reproduce::seta3d::IDENTIFIED_INCLINATION_DEG` holds) and the snap-resolution study (`snap`,
//! ~2-3 min) are not part of it: run them on their own.
use std::process::Command;

/// The figure commands with their arguments, in order (the planar seta variants before the 3-D
/// Fig. 5, which draws the planar P_max beside its own).
const FIGURES: &[&[&str]] = &[
    &["verify_potential"],
    &["verify_rod"],
    &["fig2"],
    &["fig3"],
    &["spatula_variants"],
    &["fig1"],
    &["fig4", "--planar"],
    &["fig5", "--planar"],
    &["fig4"],
    &["fig5"],
    &["quasistatic"],
    &["sphere3d"],
    &["friction"],
    &["friction_seta"],
];

fn main() -> anyhow::Result<()> {
    reproduce::cli::no_options(
        "all",
        "Regenerate every figure, each figure command in turn through cargo run --release",
    );
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let t = std::time::Instant::now();
    for command in FIGURES {
        let (name, args) = command.split_first().expect("a command name");
        eprintln!("== {}", command.join(" "));
        let status = Command::new(&cargo)
            .args([
                "run",
                "--quiet",
                "--release",
                "-p",
                "reproduce",
                "--bin",
                name,
                "--",
            ])
            .args(args)
            .status()?;
        if !status.success() {
            anyhow::bail!("{} failed with {status}", command.join(" "));
        }
    }
    eprintln!(
        "all figures regenerated in {:.1} s",
        t.elapsed().as_secs_f64()
    );
    Ok(())
}
