//! The figure commands' command lines.
//!
//! Every figure command parses its arguments with clap, so `--help` prints what it computes and
//! writes, and an argument it does not know is an error with the usage: a mistyped flag must not
//! start a run of minutes that rewrites the committed figure.

/// Parse the command line of a command that takes no options (exits with clap's usage error on
/// any argument, with the help text on `--help`).
pub fn no_options(name: &'static str, about: &'static str) {
    clap::Command::new(name).about(about).get_matches();
}
