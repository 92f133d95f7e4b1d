//! Shared by the scene tests (`tests/scene.rs`, `tests/scene_fuzz.rs`, `tests/cli.rs`, each with
//! `mod support;`): the pieces the small base scenes are written from, the failing arch scene and
//! the path of a shipped scene.
//!
//! The pieces are macros expanding to string literals, so that a test file writes a whole scene as
//! one `concat!` constant (its text is what a user would type: the tests that count lines or
//! mutate literals see exactly that text). Every piece starts with the blank line that separates it
//! from the one before and ends with a newline; the keys that differ between scenes (title, element
//! count, order, names) are written by the test file between the pieces.
//!
//! Each test file uses a part of this module, hence the `allow`s.
#![allow(dead_code, unused_macros, unused_imports)]

/// `[[segments]]` "beam": the straight 1 m beam from the origin along x, with the given element
/// lines (`elements`, optionally `order`) followed by its material (E = 1 GPa, nu = 0.3,
/// rho = 1000 kg/m^3) and 10 mm square section.
macro_rules! beam {
    ($elements:literal) => {
        concat!(
            r#"
[[segments]]
name = "beam"
points = [[0.0, 0.0], [1.0, 0.0]]
"#,
            $elements,
            $crate::support::beam_material!(),
        )
    };
}
pub(crate) use beam;

/// The material and section lines of [`beam!`] (also those of [`FAILING_ARCH`]).
macro_rules! beam_material {
    () => {
        r#"material = { youngs_modulus = 1e9, poisson_ratio = 0.3, density = 1000.0 }
section.start = { shape = "rectangle", width = 0.01, thickness = 0.01 }
"#
    };
}
pub(crate) use beam_material;

/// The probe "root" at the beam's clamped end.
macro_rules! root_probe {
    () => {
        r#"
[[probes]]
name = "root"
point = [0.0, 0.0]
"#
    };
}
pub(crate) use root_probe;

/// The probes "root" and "tip" at the beam's ends.
macro_rules! root_and_tip {
    () => {
        concat!(
            $crate::support::root_probe!(),
            r#"
[[probes]]
name = "tip"
point = [1.0, 0.0]
"#
        )
    };
}
pub(crate) use root_and_tip;

/// An unnamed clamped support at the probe "root".
macro_rules! clamped_root {
    () => {
        r#"
[[supports]]
at = "root"
kind = "clamped"
"#
    };
}
pub(crate) use clamped_root;

/// The dead load 1 N down at the probe "tip".
macro_rules! tip_load_down {
    () => {
        r#"
[[loads]]
at = "tip"
force = [0.0, -1.0]
"#
    };
}
pub(crate) use tip_load_down;

/// A static analysis in two load steps.
macro_rules! static_two_steps {
    () => {
        r#"
[analysis]
kind = "static"
steps = 2
"#
    };
}
pub(crate) use static_two_steps;

/// The keys of a `[[prescribed]]` pull of the tip in y at 0.1 m/s, ramped over 10 mm (the table
/// header, and any name, precede it).
macro_rules! tip_pull {
    () => {
        r#"at = "tip"
component = "y"
velocity = 0.1
ramp_distance = 0.01
"#
    };
}
pub(crate) use tip_pull;

/// Inertia with stiffness-proportional damping c_s = 1e-4 s, and the head of a dynamic analysis
/// (dt = 1 ms); the end of the run follows.
macro_rules! dynamic_1ms {
    () => {
        r#"
[effects]
inertia = true
damping = { c_s = 1e-4 }

[analysis]
kind = "dynamic"
dt = 1e-3
"#
    };
}
pub(crate) use dynamic_1ms;

/// The end of a dynamic analysis when the pulled tip has moved 10 mm.
macro_rules! end_at_tip_10mm {
    () => {
        r#"end_displacement = { probe = "tip", value = 0.01 }
"#
    };
}
pub(crate) use end_at_tip_10mm;

/// A shallow pinned arch under an apex load with Newton limited to 3 iterations per step: the
/// stiff early steps converge in 3, the softening ones near the limit load need more, and the
/// cut-back stops at `min_increment` (measured: 10 steps accepted, failure at load factor 0.8).
pub const FAILING_ARCH: &str = concat!(
    r#"
title = "arch that runs out of Newton iterations"

[[segments]]
name = "arch"
points = [[0.0, 0.0], [0.5, 0.05], [1.0, 0.0]]
elements = 8
order = 2
"#,
    beam_material!(),
    r#"
[[probes]]
name = "left"
point = [0.0, 0.0]

[[probes]]
name = "right"
point = [1.0, 0.0]

[[probes]]
name = "apex"
point = [0.5, 0.05]

[[supports]]
at = "left"
kind = "pinned"

[[supports]]
at = "right"
kind = "pinned"

[[loads]]
at = "apex"
force = [0.0, -10.0]

[analysis]
kind = "static"
steps = 10
min_increment = 0.05
newton = { max_iterations = 3 }
"#
);

/// The path of the shipped scene `reproduce/scenes/<name>`.
pub fn shipped_path(name: &str) -> String {
    format!("{}/reproduce/scenes/{name}", env!("CARGO_MANIFEST_DIR"))
}
