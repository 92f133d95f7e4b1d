//! The figure commands' command lines (`reproduce::cli`).
use std::process::Command;

/// Every command of this crate, with the path cargo built it at.
const COMMANDS: [(&str, &str); 17] = [
    ("accuracy", env!("CARGO_BIN_EXE_accuracy")),
    ("all", env!("CARGO_BIN_EXE_all")),
    ("fig1", env!("CARGO_BIN_EXE_fig1")),
    ("fig2", env!("CARGO_BIN_EXE_fig2")),
    ("fig3", env!("CARGO_BIN_EXE_fig3")),
    ("fig4", env!("CARGO_BIN_EXE_fig4")),
    ("fig5", env!("CARGO_BIN_EXE_fig5")),
    ("friction", env!("CARGO_BIN_EXE_friction")),
    ("friction_seta", env!("CARGO_BIN_EXE_friction_seta")),
    ("identify", env!("CARGO_BIN_EXE_identify")),
    ("jkr", env!("CARGO_BIN_EXE_jkr")),
    ("quasistatic", env!("CARGO_BIN_EXE_quasistatic")),
    ("snap", env!("CARGO_BIN_EXE_snap")),
    ("spatula_variants", env!("CARGO_BIN_EXE_spatula_variants")),
    ("sphere3d", env!("CARGO_BIN_EXE_sphere3d")),
    ("verify_potential", env!("CARGO_BIN_EXE_verify_potential")),
    ("verify_rod", env!("CARGO_BIN_EXE_verify_rod")),
];

// Goal: a command given an option it does not know stops with a usage error before it computes or
// writes anything (a mistyped flag must not start a run of minutes that rewrites a committed
// figure), and `--help` describes the command and exits successfully.
// Setup: every command of the crate, with `--no-such-option` and with `--help`. Reference: clap's
// behaviour (exit status 2 and "unexpected argument" on stderr; status 0 and "Usage:" on stdout).
// A command that ignored its arguments would run its figure and exit 0, failing the first check.
#[test]
fn every_command_rejects_unknown_options_and_answers_help() {
    for (name, path) in COMMANDS {
        let out = Command::new(path).arg("--no-such-option").output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains("unexpected argument"), "{name}: {err}");
        let out = Command::new(path).arg("--help").output().unwrap();
        let help = String::from_utf8_lossy(&out.stdout);
        assert!(out.status.success(), "{name} --help failed");
        assert!(help.contains("Usage:"), "{name}: {help}");
    }
}

// Goal: the list above is every command of the crate, so a new command cannot skip the test above.
// Setup: the files of `reproduce/src/bin`. Reference: their names. Tolerance: exact.
#[test]
fn the_command_list_is_every_binary() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src/bin");
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "rs"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    files.sort();
    let listed: Vec<&str> = COMMANDS.iter().map(|(name, _)| *name).collect();
    assert_eq!(files, listed, "reproduce/tests/cli_args.rs: COMMANDS");
}

// Goal: fig5's two modes exclude each other. Setup: `fig5 --planar --identify`. Reference: clap's
// conflict error (status 2).
#[test]
fn fig5_planar_and_identify_conflict() {
    let out = Command::new(env!("CARGO_BIN_EXE_fig5"))
        .args(["--planar", "--identify"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot be used with"));
}
