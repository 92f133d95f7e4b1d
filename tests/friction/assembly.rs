//! A model that does not ask for friction never builds it, so never evaluates it; one that asks
//! for it (`[effects] friction = { ... }`) builds it once.
//!
//! Setup: every shipped rod scene (`reproduce/scenes/*.toml`; the spatula scene with adhesion),
//! built by the scene builder, and the spatula scene with a friction field added. Reference: the
//! builder's contract ("exactly the effects the scene asks for"); no shipped scene asks for
//! friction. The friction effect's name must not be among the built model's effects, while the
//! normal line load is (in the adhesive scenes), so the check sees the effects list it means to.

use cgcm::scene::continuum::SceneDocument;

#[test]
fn shipped_scenes_never_assemble_friction() {
    let root = env!("CARGO_MANIFEST_DIR");
    let mut paths: Vec<std::path::PathBuf> = std::fs::read_dir(format!("{root}/reproduce/scenes"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    paths.sort();
    let (mut rod, mut adhesive) = (0, 0);
    for p in &paths {
        let text = std::fs::read_to_string(p).unwrap();
        let SceneDocument::Rod(scene) =
            SceneDocument::from_toml_str(&text).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
        else {
            continue;
        };
        let built = scene
            .build()
            .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        let names: Vec<&str> = built.model.effects().iter().map(|e| e.name()).collect();
        assert!(
            !names.iter().any(|n| n.contains("friction")),
            "{}: {names:?}",
            p.display()
        );
        rod += 1;
        adhesive += usize::from(names.contains(&"adhesion_line_load"));
    }
    println!("{rod} rod scenes built, {adhesive} with adhesion, none with friction");
    assert!(
        rod >= 5 && adhesive >= 1,
        "{rod} rod scenes, {adhesive} adhesive"
    );
}

const FRICTION: &str =
    "friction = { threshold = { kind = \"shifted_amontons\", friction_coefficient = 0.3 }, penalty = 1e19 }";

fn spatula_scene_with(line: &str, drop_adhesion: bool) -> String {
    let root = env!("CARGO_MANIFEST_DIR");
    let text = std::fs::read_to_string(format!("{root}/reproduce/scenes/spatula.toml")).unwrap();
    let adhesion = "adhesion = { substrate_height = 0.0 }";
    assert!(
        text.contains(adhesion),
        "the spatula scene's adhesion line changed"
    );
    let replacement = if drop_adhesion {
        line.to_string()
    } else {
        format!("{adhesion}\n{line}")
    };
    text.replace(adhesion, &replacement)
}

#[test]
fn a_scene_that_asks_for_friction_builds_it_once() {
    let text = spatula_scene_with(FRICTION, false);
    let SceneDocument::Rod(scene) = SceneDocument::from_toml_str(&text).unwrap() else {
        panic!("the spatula scene is a rod scene");
    };
    let built = scene.build().unwrap();
    let names: Vec<&str> = built.model.effects().iter().map(|e| e.name()).collect();
    assert_eq!(
        names.iter().filter(|n| **n == "friction_line_load").count(),
        1,
        "{names:?}"
    );
    assert!(names.contains(&"adhesion_line_load"), "{names:?}");
}

#[test]
fn scene_friction_errors_name_the_field() {
    let cases = [
        (spatula_scene_with(FRICTION, true), "effects.friction"),
        (
            spatula_scene_with(&FRICTION.replace("penalty = 1e19", "penalty = -1.0"), false),
            "effects.friction.penalty",
        ),
        (
            spatula_scene_with(
                &FRICTION.replace("friction_coefficient = 0.3", "friction_coefficient = -0.3"),
                false,
            ),
            "effects.friction.threshold.friction_coefficient",
        ),
        (
            spatula_scene_with(
                &FRICTION.replace("penalty = 1e19", "penalty = 1e19, points = 0"),
                false,
            ),
            "effects.friction.points",
        ),
    ];
    for (text, field) in cases {
        let SceneDocument::Rod(scene) = SceneDocument::from_toml_str(&text).unwrap() else {
            panic!("a rod scene");
        };
        let e = match scene.build() {
            Ok(_) => panic!("{field}: must be refused"),
            Err(e) => e.to_string(),
        };
        assert!(e.contains(field), "expected {field} in: {e}");
    }
}

/// The spatula scene with friction, through the `cgcm` command, is the library's pull-off with the
/// same friction law: the same peak of the pulling reaction and the same jump-off (tolerance 1e-9
/// relative; the same arithmetic step for step, as `tests/cli.rs` checks for the frictionless
/// scene against `figures/fig3`), run to 120 nm.
#[test]
fn scene_with_friction_is_the_library_pull_off_with_friction() {
    let text = spatula_scene_with(FRICTION, false)
        .replace(
            "end_displacement = { probe = \"top\", value = 250e-9 }",
            "end_displacement = { probe = \"top\", value = 120e-9 }",
        )
        .replace(
            "output_displacements = [75e-9, 152e-9, 191e-9, 195e-9, 250e-9]",
            "output_displacements = [120e-9]",
        );
    assert!(text.contains("value = 120e-9") && text.contains("[120e-9]"));
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("spatula_friction.toml");
    std::fs::write(&scene, text).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_cgcm"))
        .args(["run", scene.to_str().unwrap(), "--quiet", "--out"])
        .arg(dir.path().join("out"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("out/summary.json")).unwrap())
            .unwrap();
    let peak = &summary["peak_reactions"]["pull.R_y"];
    let (p, u_jump) = (
        peak["value"].as_f64().unwrap(),
        peak["u_jump"].as_f64().unwrap(),
    );

    use cgcm::adhesion::friction::{FrictionLaw, SlidingThreshold};
    let settings = cgcm::pulloff::PullOffSettings {
        end_displacement: 120e-9,
        friction: Some(FrictionLaw {
            threshold: SlidingThreshold::ShiftedAmontons {
                friction_coefficient: 0.3,
            },
            penalty: 1e19,
        }),
        ..cgcm::pulloff::PullOffSettings::default()
    };
    let r = cgcm::pulloff::run_pulloff(
        &cgcm::spatula::geometry::SpatulaGeometry::default(),
        &settings,
        &mut |_| {},
    )
    .unwrap();
    let p_lib = r
        .curve
        .samples
        .iter()
        .map(|s| s.p)
        .fold(f64::NEG_INFINITY, f64::max);
    println!(
        "scene: peak {p:e} N, u_jump {u_jump:e} m; library: peak {p_lib:e} N, u_jump {:e} m",
        r.analysis.u_jump
    );
    assert!((p / p_lib - 1.0).abs() < 1e-9, "{p:e} vs {p_lib:e}");
    assert!(
        (u_jump / r.analysis.u_jump - 1.0).abs() < 1e-9,
        "{u_jump:e} vs {:e}",
        r.analysis.u_jump
    );
}
