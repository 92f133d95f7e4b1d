//! 3-D rod scenes (`cgcm::scene::rod3d`, `dimension = 3`): the shipped bend against the library
//! and the published tips, a planar problem in 3-D against the planar scene (static and modal),
//! errors that name the field, and the `cgcm run` outputs (VTK frames parsed back).

use cgcm::rod3d::{Load3, Section3, SectionSource, Static3Settings};
use cgcm::scene::rod3d::{section_surface, Rod3Scene};
use cgcm::scene::{Scene, SceneDocument};
use nalgebra::Vector3;
use std::f64::consts::PI;
use std::path::Path;
use std::process::Command;

mod rod3d_common;
mod support;

use rod3d_common::{rod_along, ProfileSpan};
use support::shipped_path;

fn shipped(name: &str) -> String {
    std::fs::read_to_string(shipped_path(name)).unwrap()
}

fn rod3(text: &str) -> Rod3Scene {
    match SceneDocument::from_toml_str(text).unwrap() {
        SceneDocument::Rod3d(r) => r,
        _ => panic!("a 3-D scene"),
    }
}

/// The Bathe-Bolourchi stiffnesses (as `tests/rod3d.rs`, `bathe_bolourchi_bend`).
const BEND_SECTION: Section3 = Section3 {
    ea: 1e7,
    ga2: 5e6,
    ga3: 5e6,
    gj: 5e6 / 6.0,
    ei2: 1e7 / 12.0,
    ei3: 1e7 / 12.0,
    rho_a: 1.0,
    rho_i2: 1.0 / 12.0,
    rho_i3: 1.0 / 12.0,
};

/// Goal: the shipped `bend45.toml` runs the library's Bathe-Bolourchi bend and reaches the
/// published tip positions.
/// Setup: the scene (45-degree arc of radius 100, 8 quadratic elements, the Simo-Vu-Quoc
/// resultants, clamped, dead tip force 600 along +z in 6 steps); the library model of
/// `tests/rod3d.rs`'s `bend` built with `rod_along` on the same arc (nodes from the closed-form
/// arc, frames from `frame(t, z)`), 8 quadratic elements, the same settings.
/// Reference: (1) the library run, step by step; (2) the published tips (22.33, 58.84, 40.08) at
/// P = 300 and (15.79, 47.23, 53.37) at P = 600 (Simo and Vu-Quoc 1986, as cited and sourced in
/// `tests/rod3d.rs`, `bathe_bolourchi_bend`).
/// Tolerance: (1) 1e-9 of the radius (both Newton-converged to rel_tol 1e-11; the node positions
/// differ by round-off, the scene rotates the start point about the axis, the library evaluates
/// cos/sin; measured: printed); (2) 1 % of |x_tip| per coordinate, the library test's tolerance
/// (the scatter between published solutions).
#[test]
fn bend45_scene_equals_the_library_and_the_published_tips() {
    let t0 = std::time::Instant::now();
    let scene = rod3(&shipped("bend45.toml"));
    let built = scene.build().unwrap();
    let h = built.run().unwrap();
    let tip = scene.probes.iter().position(|p| p.name == "tip").unwrap();
    let tip_node = built.probe_nodes[tip];
    let x_tip0 = built.model.reference.x[tip_node];

    let (r, arc) = (100.0, PI / 4.0);
    let mut lib = rod_along(
        8,
        2,
        &|s| Vector3::new(r * (1.0 - (arc * s).cos()), r * (arc * s).sin(), 0.0),
        &|s| Vector3::new((arc * s).sin(), (arc * s).cos(), 0.0),
        Vector3::z(),
        SectionSource::Uniform(BEND_SECTION),
        ProfileSpan::WholeRod,
    );
    lib.clamp(0);
    lib.loads.push(Load3::Force {
        node: 8,
        force: Vector3::new(0.0, 0.0, 600.0),
    });
    let path = lib
        .solve(&Static3Settings {
            steps: 6,
            ..Default::default()
        })
        .unwrap();
    assert_eq!(h.steps.len(), path.len() + 1, "reference plus every step");
    let mut worst: f64 = 0.0;
    for (st, lst) in h.steps[1..].iter().zip(&path) {
        assert!((st.load_factor - lst.load_factor).abs() < 1e-15);
        let p = st.probes[tip];
        let x = x_tip0 + Vector3::new(p[0], p[1], p[2]);
        worst = worst.max((x - lst.state.x[8]).amax() / r);
        // the rotation vector against the library's nodal rotation
        let rv = (lst.state.q[8] * lib.reference.q[8].inverse()).scaled_axis();
        worst = worst.max((Vector3::new(p[3], p[4], p[5]) - rv).amax());
    }
    eprintln!("bend45 scene vs library: worst {worst:.2e} (of R, rad)");
    assert!(worst < 1e-9, "scene vs library {worst:e}");

    let refs = [
        (0.5, Vector3::new(22.33, 58.84, 40.08)),
        (1.0, Vector3::new(15.79, 47.23, 53.37)),
    ];
    for (lf, want) in refs {
        let st = h
            .steps
            .iter()
            .find(|s| (s.load_factor - lf).abs() < 1e-12)
            .unwrap();
        let p = st.probes[tip];
        let got = x_tip0 + Vector3::new(p[0], p[1], p[2]);
        let err = (got - want).amax() / want.norm();
        eprintln!(
            "bend45 scene, P = {}: tip ({:.3}, {:.3}, {:.3}) vs ({}, {}, {}): {err:.2e} of |x|",
            600.0 * lf,
            got.x,
            got.y,
            got.z,
            want.x,
            want.y,
            want.z
        );
        assert!(err < 1e-2, "P = {}: {got:?} vs {want:?}", 600.0 * lf);
    }
    // the clamp's reactions balance the tip force (z) and its moment about the clamp
    let last = h.steps.last().unwrap();
    let col = |n: &str| {
        let k = h.reaction_columns.iter().position(|c| c == n).unwrap();
        last.reactions[k]
    };
    assert!((col("clamp.z") + 600.0).abs() < 1e-6, "{}", col("clamp.z"));
    eprintln!("bend45 scene test: {:.2} s", t0.elapsed().as_secs_f64());
}

const PLANAR: &str = r#"
title = "planar cantilever"
[[segments]]
name = "beam"
points = [[0.0, 0.0], [1.0, 0.0], [1.5, 0.4]]
elements = 10
order = 2
material = { youngs_modulus = 1e9, poisson_ratio = 0.3, density = 1000.0 }
section.start = { shape = "rectangle", width = 0.03, thickness = 0.02 }
section.end = { shape = "rectangle", width = 0.02, thickness = 0.01 }
[[probes]]
name = "root"
point = [0.0, 0.0]
[[probes]]
name = "tip"
point = [1.5, 0.4]
[[supports]]
at = "root"
kind = "clamped"
[[loads]]
at = "tip"
force = [-3.0, -20.0]
moment = 1.5
[analysis]
kind = "static"
steps = 5
newton = { rel_tol = 1e-12 }
"#;

const SPATIAL: &str = r#"
dimension = 3
title = "the planar cantilever in 3-D"
[[segments]]
name = "beam"
points = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.5, 0.4, 0.0]]
elements = 10
order = 2
material = { youngs_modulus = 1e9, poisson_ratio = 0.3, density = 1000.0 }
section.start = { shape = "rectangle", width = 0.03, thickness = 0.02 }
section.end = { shape = "rectangle", width = 0.02, thickness = 0.01 }
width_direction = [0.0, 0.0, 1.0]
[[probes]]
name = "root"
point = [0.0, 0.0, 0.0]
[[probes]]
name = "tip"
point = [1.5, 0.4, 0.0]
[[supports]]
at = "root"
kind = "clamped"
[[loads]]
at = "tip"
force = [-3.0, -20.0, 0.0]
moment = [0.0, 0.0, 1.5]
[analysis]
kind = "static"
steps = 5
rel_tol = 1e-12
"#;

/// Goal: a planar problem written as a 3-D scene gives the planar scene's answer: the polyline
/// mesher with a rigid kink, tapered sections oriented by `width_direction`, supports and loads
/// on six dofs.
/// Setup: a kinked, tapered cantilever in the x-y plane (rectangle, width out of plane), clamped,
/// tip force and moment giving tip rotations ~0.3 rad; the planar scene and the 3-D scene with
/// `width_direction = z`, both 5 steps to relative tolerance 1e-12.
/// Reference: the planar scene (`cgcm::scene::run`); the 3-D rod equals the planar rod for planar
/// problems (`tests/rod3d.rs`, 1e-15 at equal equilibria).
/// Tolerance: 1e-9 of the length (m) and 1e-9 rad: the two Newton solvers stop at different
/// residuals below 1e-12 of the force scale (measured: printed). The out-of-plane dofs stay zero
/// to 1e-12.
#[test]
fn planar_problem_in_3d_equals_the_planar_scene() {
    let planar = Scene::from_toml_str(PLANAR).unwrap();
    let mut pb = planar.build().unwrap();
    let ph = cgcm::scene::run(&mut pb).unwrap();
    let pt = ph.last().unwrap().probes[1];
    let spatial = rod3(SPATIAL);
    let h = spatial.build().unwrap().run().unwrap();
    let st = h.steps.last().unwrap().probes[1];
    let err = [
        (st[0] - pt[0]).abs(),
        (st[1] - pt[1]).abs(),
        (st[5] - pt[2]).abs(),
    ];
    let off = [st[2], st[3], st[4]]
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    eprintln!(
        "planar in 3-D: tip ({:.6e}, {:.6e}, {:.6e}) vs planar ({:.6e}, {:.6e}, {:.6e}): \
         errors {err:?}, out of plane {off:.1e}",
        st[0], st[1], st[5], pt[0], pt[1], pt[2]
    );
    assert!(pt[2].abs() > 0.1, "a large rotation: {}", pt[2]);
    assert!(err.iter().all(|&e| e < 1e-9), "{err:?}");
    assert!(off < 1e-12, "out of plane {off:e}");
}

/// Goal: the 3-D modal analysis of a planar structure contains the planar scene's modes.
/// Setup: the kinked cantilever of `planar_problem_in_3d_equals_the_planar_scene` without loads,
/// 6 planar modes and 12 modes in 3-D (in-plane and out-of-plane, torsion).
/// Reference: the planar scene's modal analysis (the 3-D consistent mass and tangent reduce to
/// the planar ones in the plane, `tests/rod3d_dynamics.rs`).
/// Tolerance: each planar omega has a 3-D omega within 1e-9 relative (both dense symmetric
/// eigensolvers; round-off).
#[test]
fn modal_3d_contains_the_planar_modes() {
    let planar_modal = PLANAR.split("[[loads]]").next().unwrap().to_string()
        + "[analysis]\nkind = \"modal\"\nmodes = 6\n";
    let spatial_modal = SPATIAL.split("[[loads]]").next().unwrap().to_string()
        + "[analysis]\nkind = \"modal\"\nmodes = 12\n";
    let mut pb = Scene::from_toml_str(&planar_modal)
        .unwrap()
        .build()
        .unwrap();
    let pw = cgcm::scene::run(&mut pb).unwrap().omega;
    let h = rod3(&spatial_modal).build().unwrap().run().unwrap();
    assert_eq!(h.omega.len(), 12);
    for w in &pw {
        let best = h
            .omega
            .iter()
            .map(|o| (o / w - 1.0).abs())
            .fold(f64::INFINITY, f64::min);
        eprintln!("planar omega {w:.9e}: nearest 3-D relative {best:.1e}");
        assert!(best < 1e-9, "planar omega {w} not among {:?}", h.omega);
    }
    assert!(h.omega.len() > pw.len() && h.omega.windows(2).all(|w| w[0] <= w[1]));
}

/// `base` with the line starting with `key =` (the first) replaced by `key = value`, or removed
/// when `value` is `None`; a `value` starting with `+` appends the line instead.
fn edited(base: &str, key: &str, value: Option<&str>) -> String {
    if let Some(v) = value.and_then(|v| v.strip_prefix('+')) {
        return format!("{base}\n{v}\n");
    }
    let mut done = false;
    base.lines()
        .filter_map(|l| {
            if !done && l.trim_start().starts_with(&format!("{key} =")) {
                done = true;
                value.map(|v| format!("{key} = {v}"))
            } else {
                Some(l.to_string())
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Goal: every rule of the 3-D format is reported with the field path, the value and the rule.
/// Setup: the 3-D cantilever above, one edit per case.
/// Reference: the rule texts of `cgcm::scene::rod3d`.
/// Tolerance: substrings of the message.
#[test]
fn bad_3d_input_names_the_field() {
    let cases: &[(&str, Option<&str>, &str, &str)] = &[
        ("dimension", Some("2"), "`dimension` = 2", "must be 3"),
        (
            "points",
            Some("[[0.0, 0.0, 0.0]]"),
            "`segments[0].points`",
            "at least 2",
        ),
        (
            "points",
            Some("[[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]"),
            "`segments[0].points[1]`",
            "must differ",
        ),
        (
            "points",
            Some("[[0.0, 0.0], [1.0, 0.0]]"),
            "segments[0].points",
            "invalid length 2",
        ),
        (
            "width_direction",
            Some("[1.0, 0.0, 0.0]"),
            "`segments[0].width_direction` = [1, 0, 0]",
            "must not be parallel to the segment's tangent",
        ),
        (
            "width_direction",
            Some("[0.0, 0.0, 0.0]"),
            "`segments[0].width_direction`",
            "non-zero",
        ),
        (
            "elements",
            Some("0"),
            "`segments[0].elements` = 0",
            "at least 1",
        ),
        ("order", Some("4"), "`segments[0].order` = 4", "1, 2 or 3"),
        (
            "elements",
            Some("1"),
            "`segments[0].elements` = 1",
            "per straight piece (2)",
        ),
        (
            "material",
            None,
            "`segments[0].material`",
            "needs the material",
        ),
        (
            "section.start",
            Some("{ shape = \"rectangle\", width = -0.03, thickness = 0.02 }"),
            "`segments[0].section.start.width` = -0.03",
            "finite positive",
        ),
        (
            "point",
            Some("[0.5, 0.1, 0.0]"),
            "`probes[0].point` = [0.5, 0.1, 0]",
            "from the nearest node",
        ),
        (
            "at",
            Some("\"nowhere\""),
            "`supports[0].at` = \"nowhere\"",
            "must name a probe",
        ),
        (
            "kind",
            Some("\"roller\""),
            "supports[0].kind",
            "unknown variant",
        ),
        ("kind", None, "`supports[0].kind`", "give `kind`"),
        ("steps", Some("0"), "`analysis.steps` = 0", "at least 1"),
        (
            "rel_tol",
            Some("-1.0"),
            "`analysis.rel_tol` = -1",
            "finite positive",
        ),
        (
            "velocity",
            Some("+[[prescribed]]"),
            "prescribed",
            "unknown field",
        ),
        (
            "moment",
            Some("[0.0, 0.0, nan]"),
            "`loads[0].moment`",
            "must be finite",
        ),
    ];
    rod3(SPATIAL).build().unwrap();
    for (key, value, field, rule) in cases {
        let text = edited(SPATIAL, key, *value);
        let msg = match SceneDocument::from_toml_str(&text) {
            Ok(SceneDocument::Rod3d(r)) => match r.build() {
                Ok(_) => panic!("{key} = {value:?}: accepted"),
                Err(e) => e.to_string(),
            },
            Ok(_) => panic!("{key}: not a 3-D scene"),
            Err(e) => e.to_string(),
        };
        eprintln!("{key} = {value:?}: {msg}");
        assert!(
            msg.contains(field) && msg.contains(rule),
            "{key} = {value:?}: {msg}"
        );
    }
    // a load of zeros
    let zero = SPATIAL
        .replace("force = [-3.0, -20.0, 0.0]", "force = [0.0, 0.0, 0.0]")
        .replace(
            "moment = [0.0, 0.0, 1.5]",
            "follower_moment = [0.0, 0.0, 0.0]",
        );
    let e = rod3(&zero).build().unwrap_err().to_string();
    assert!(
        e.contains("loads[0].force") && e.contains("needs a non-zero"),
        "{e}"
    );
    // supports on the same dof twice
    let twice = format!("{SPATIAL}\n[[supports]]\nat = \"root\"\nfix = [\"ry\"]\n");
    let e = rod3(&twice).build().unwrap_err().to_string();
    assert!(
        e.contains("supports[1].fix") && e.contains("already fixed"),
        "{e}"
    );
    // the modal analysis takes no load-stepping keys
    let modal = SPATIAL.replace("kind = \"static\"", "kind = \"modal\"");
    let e = rod3(&modal).build().unwrap_err().to_string();
    assert!(
        e.contains("analysis.steps") && e.contains("only a static"),
        "{e}"
    );
    let modal = modal.replace("steps = 5\nrel_tol = 1e-12\n", "");
    let e = rod3(&modal).build().unwrap_err().to_string();
    assert!(
        e.contains("`loads` = 1 load(s)") && e.contains("reference state"),
        "{e}"
    );
    // an arc whose axis is not perpendicular to the radius
    let arc = shipped("bend45.toml").replace("axis = [0.0, 0.0, -1.0]", "axis = [1.0, 0.0, -1.0]");
    let e = rod3(&arc).build().unwrap_err().to_string();
    assert!(
        e.contains("segments[0].arc.axis") && e.contains("perpendicular"),
        "{e}"
    );
}

/// A legacy VTK polydata file, parsed back: points, lines, polygons, point-data vector names.
struct Vtk {
    points: Vec<Vector3<f64>>,
    lines: Vec<Vec<usize>>,
    polygons: Vec<Vec<usize>>,
    vectors: Vec<(String, Vec<Vector3<f64>>)>,
}

fn parse_vtk(text: &str) -> Vtk {
    let mut it = text.lines();
    assert_eq!(it.next(), Some("# vtk DataFile Version 3.0"));
    it.next().unwrap();
    assert_eq!(it.next(), Some("ASCII"));
    assert_eq!(it.next(), Some("DATASET POLYDATA"));
    let head = |l: Option<&str>, key: &str| -> Vec<usize> {
        let l = l.unwrap();
        let mut w = l.split_whitespace();
        assert_eq!(w.next(), Some(key), "{l}");
        w.filter_map(|x| x.parse().ok()).collect()
    };
    let vec3 = |l: &str| {
        let v: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
        assert_eq!(v.len(), 3, "{l}");
        Vector3::new(v[0], v[1], v[2])
    };
    let n = head(it.next(), "POINTS")[0];
    let points: Vec<_> = (0..n).map(|_| vec3(it.next().unwrap())).collect();
    let mut cells = |key: &str| -> Vec<Vec<usize>> {
        let h = head(it.next(), key);
        let cells: Vec<Vec<usize>> = (0..h[0])
            .map(|_| {
                let ids: Vec<usize> = it
                    .next()
                    .unwrap()
                    .split_whitespace()
                    .map(|x| x.parse().unwrap())
                    .collect();
                assert_eq!(ids[0], ids.len() - 1);
                assert!(ids[1..].iter().all(|&i| i < n), "index beyond {n}");
                ids[1..].to_vec()
            })
            .collect();
        assert_eq!(cells.iter().map(|c| c.len() + 1).sum::<usize>(), h[1]);
        cells
    };
    let lines = cells("LINES");
    let polygons = cells("POLYGONS");
    assert_eq!(head(it.next(), "POINT_DATA")[0], n);
    let mut vectors = Vec::new();
    while let Some(l) = it.next() {
        let mut w = l.split_whitespace();
        assert_eq!(w.next(), Some("VECTORS"), "{l}");
        let name = w.next().unwrap().to_string();
        assert_eq!(w.next(), Some("double"));
        vectors.push((name, (0..n).map(|_| vec3(it.next().unwrap())).collect()));
    }
    Vtk {
        points,
        lines,
        polygons,
        vectors,
    }
}

/// Goal: `cgcm run` on the shipped 3-D scene writes the probe CSV, nodes, summary and ParaView
/// frames that show the sections.
/// Setup: `reproduce/scenes/bend45.toml` into a temporary directory.
/// Reference: (1) the library scene run (`BuiltRod3::run`): the summary's and the CSV's tip
/// values are its values (round-trip decimal form: exactly); (2) the frames: one per recorded
/// step (reference + 6), each a well-formed legacy VTK file (counts, indices in range, point data
/// for every point) whose points are the nodes and, per element, 3 squares of the drawn section
/// (8 elements x 3 nodes x 4 corners), 8 quads and 2 caps per quadratic element, the corners at
/// sqrt(2)/2 from their node (the drawn 1 x 1 section) in the plane spanned by the node's
/// current directors a2, a3 (normal to a1 of the state's rotation); the `.pvd` lists the frames
/// with the load factors as timesteps.
/// Tolerance: exact for counts and CSV values; 1e-9 m for the corners (round-off of the decimal
/// output and the rotation; measured: printed).
#[test]
fn cli_runs_the_3d_scene_and_writes_section_frames() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_cgcm"))
        .args([
            "run",
            &shipped_path("bend45.toml"),
            "--out",
            dir.path().to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let d = dir.path();
    for f in [
        "probes.csv",
        "nodes.csv",
        "summary.json",
        "scene.resolved.toml",
        "frames.pvd",
    ] {
        assert!(d.join(f).is_file(), "{f} missing");
    }
    let scene = rod3(&shipped("bend45.toml"));
    let built = scene.build().unwrap();
    let h = built.run().unwrap();
    let last = h.steps.last().unwrap();
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], "complete");
    assert_eq!(summary["dimension"], 3);
    let n_steps = h.steps.len() - 1;
    assert!(n_steps >= 6, "at least the 6 asked-for steps: {n_steps}");
    assert_eq!(summary["steps"], n_steps);
    for (k, c) in ["u_x", "u_y", "u_z", "r_x", "r_y", "r_z"]
        .iter()
        .enumerate()
    {
        assert_eq!(
            summary["probes"]["tip"][c].as_f64().unwrap(),
            last.probes[1][k]
        );
    }
    // the resolved scene reads back as what was run
    let resolved = std::fs::read_to_string(d.join("scene.resolved.toml")).unwrap();
    assert_eq!(rod3(&resolved), scene.resolved());
    let mut csv = csv::Reader::from_path(d.join("probes.csv")).unwrap();
    let head = csv.headers().unwrap().clone();
    let col = head.iter().position(|c| c == "tip.u_z").unwrap();
    let rows: Vec<csv::StringRecord> = csv.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), n_steps + 1);
    let uz: f64 = rows[n_steps][col].parse().unwrap();
    assert_eq!(uz, last.probes[1][2]);

    let pvd = std::fs::read_to_string(d.join("frames.pvd")).unwrap();
    let sets: Vec<&str> = pvd.lines().filter(|l| l.contains("<DataSet")).collect();
    assert_eq!(sets.len(), n_steps + 1);
    let n_nodes = built.model.n_nodes();
    let mut worst: f64 = 0.0;
    for (k, (set, st)) in sets.iter().zip(&h.steps).enumerate() {
        assert!(
            set.contains(&format!("timestep=\"{:?}\"", st.load_factor)),
            "{set}"
        );
        let name = format!("frames/frame_{k:05}.vtk");
        assert!(set.contains(&name), "{set}");
        let vtk = parse_vtk(&std::fs::read_to_string(d.join(&name)).unwrap());
        assert_eq!(vtk.points.len(), n_nodes + 8 * 3 * 4);
        assert_eq!(vtk.lines.len(), 8);
        assert_eq!(vtk.polygons.len(), 8 * (2 * 4 + 2));
        assert_eq!(
            vtk.vectors.iter().map(|v| v.0.as_str()).collect::<Vec<_>>(),
            ["displacement", "rotation"]
        );
        for (i, x) in st.state.x.iter().enumerate() {
            assert!((vtk.points[i] - x).norm() < 1e-12 * 100.0);
        }
        // the corners: in the plane of the node's current section directors (a2, a3), at
        // sqrt(2)/2 from the node (the drawn 1 x 1 square); the arc's elements share their
        // nodes' frames (no offsets), so the node's rotation is the section's
        let surf = section_surface(&built, &st.state);
        assert_eq!(surf.points.len(), vtk.points.len() - n_nodes);
        for (k, &node) in surf.node.iter().enumerate() {
            let p = vtk.points[n_nodes + k] - st.state.x[node];
            let a1 = st.state.q[node] * Vector3::x();
            worst = worst
                .max((p.norm() - 0.5f64.sqrt()).abs())
                .max(p.dot(&a1).abs());
        }
    }
    eprintln!("section corners: worst distance / out-of-section-plane error {worst:.1e} m");
    assert!(worst < 1e-9, "{worst:e}");
}

/// Goal: planar scenes still parse as planar scenes next to the 3-D kind.
/// Setup: every shipped scene.
/// Reference: the file's kind (`dimension = 3`: 3-D; `[continuum]`: continuum; else planar).
/// Tolerance: exact.
#[test]
fn shipped_scenes_keep_their_kind() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("reproduce/scenes");
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_none_or(|x| x != "toml") {
            continue;
        }
        let text = std::fs::read_to_string(&p).unwrap();
        let doc = SceneDocument::from_toml_str(&text).unwrap();
        let want = if text.contains("dimension = 3") {
            "rod3d"
        } else if text.contains("[continuum]") {
            "continuum"
        } else {
            "rod"
        };
        let got = match doc {
            SceneDocument::Rod(_) => "rod",
            SceneDocument::Continuum(_) => "continuum",
            SceneDocument::Rod3d(_) => "rod3d",
        };
        assert_eq!(got, want, "{}", p.display());
    }
}

/// Goal: the shipped `rollup3d.toml` rolls a cantilever into a full circle about a skew axis:
/// large rotations out of every coordinate plane through a polyline segment with a circular
/// section oriented by `width_direction`.
/// Setup: the scene (L = 1 m along t = (1, 2, 2)/3, circle d = 10 mm, paper material, 8 quadratic
/// elements, dead end moment M n, n = (2, 1, -2)/3, M = 2 pi EI / L, 16 steps).
/// Reference: the closed form (scene description; `tests/rod3d.rs`,
/// `end_moment_about_a_skew_axis_rolls_a_full_circle`).
/// Tolerance: as the library test for this mesh: the tip rotation exp(r) against exp(phi n) to
/// 1e-9 rad (constant curvature is in the interpolation space); the tip back at the clamp at
/// lambda = 1 to 1e-12 L; along the path the tip position to 2e-5 L (the library measured
/// 8.5e-6 L for 8 quadratic elements: the polynomial interpolation of the arc).
#[test]
fn rollup3d_scene_closes_the_circle() {
    use nalgebra::UnitQuaternion;
    let scene = rod3(&shipped("rollup3d.toml"));
    let built = scene.build().unwrap();
    let h = built.run().unwrap();
    let t = Vector3::new(1.0, 2.0, 2.0) / 3.0;
    let n = Vector3::new(2.0, 1.0, -2.0) / 3.0;
    let sec = Section3::from_shape(
        &cgcm::rod::SectionShape::Circle { diameter: 0.01 },
        &cgcm::rod::Material::PAPER,
    );
    let m_end = 2.0 * PI * sec.ei3;
    let (mut worst, mut rot): (f64, f64) = (0.0, 0.0);
    for st in &h.steps[1..] {
        let phi = st.load_factor * m_end / sec.ei3;
        let r = sec.ei3 / (st.load_factor * m_end);
        let want = r * phi.sin() * t + r * (1.0 - phi.cos()) * n.cross(&t);
        let p = st.probes[1];
        let x = t + Vector3::new(p[0], p[1], p[2]);
        worst = worst.max((x - want).norm());
        let got = UnitQuaternion::from_scaled_axis(Vector3::new(p[3], p[4], p[5]));
        rot = rot.max(got.angle_to(&UnitQuaternion::from_scaled_axis(phi * n)));
    }
    let p = h.steps.last().unwrap().probes[1];
    let closure = (t + Vector3::new(p[0], p[1], p[2])).norm();
    eprintln!(
        "rollup3d: {} steps, tip to clamp {closure:.1e} L, worst along the path {worst:.1e} L, \
         rotation {rot:.1e} rad",
        h.steps.len() - 1
    );
    assert!((h.steps.last().unwrap().load_factor - 1.0).abs() < 1e-15);
    assert!(closure < 1e-12, "{closure:e}");
    assert!(worst < 2e-5, "{worst:e}");
    assert!(rot < 1e-9, "{rot:e}");
    // the circle is drawn as a 16-gon of radius d/2 about each node
    let last = &h.steps.last().unwrap().state;
    let surf = section_surface(&built, last);
    assert_eq!(surf.points.len(), 8 * 3 * 16);
    assert_eq!(surf.polygons.len(), 8 * (2 * 16 + 2));
    for (p, &node) in surf.points.iter().zip(&surf.node) {
        assert!(((p - last.x[node]).norm() - 0.005).abs() < 1e-15);
    }
}

/// Goal: a modal 3-D scene through `cgcm run` writes `modes.csv` and a reference frame carrying
/// the mode shapes.
/// Setup: the planar-problem cantilever of `planar_problem_in_3d_equals_the_planar_scene` as a
/// modal 3-D scene with 4 modes, written to a temporary file.
/// Reference: the library scene run (`BuiltRod3::run`): the CSV's omegas are its omegas
/// (round-trip decimal form: exactly); the frame has the point vectors `displacement`,
/// `rotation`, `mode_1` ... `mode_4`.
/// Tolerance: exact.
#[test]
fn cli_writes_modes_of_a_modal_3d_scene() {
    let text = SPATIAL.split("[[loads]]").next().unwrap().to_string()
        + "[analysis]\nkind = \"modal\"\nmodes = 4\n";
    let dir = tempfile::tempdir().unwrap();
    let scene_path = dir.path().join("modal3d.toml");
    std::fs::write(&scene_path, &text).unwrap();
    let out_dir = dir.path().join("out");
    let out = Command::new(env!("CARGO_BIN_EXE_cgcm"))
        .args([
            "run",
            scene_path.to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let h = rod3(&text).build().unwrap().run().unwrap();
    let mut csv = csv::Reader::from_path(out_dir.join("modes.csv")).unwrap();
    let omega: Vec<f64> = csv
        .records()
        .map(|r| r.unwrap()[1].parse().unwrap())
        .collect();
    assert_eq!(omega, h.omega);
    let vtk = parse_vtk(&std::fs::read_to_string(out_dir.join("frames/frame_00000.vtk")).unwrap());
    let names: Vec<&str> = vtk.vectors.iter().map(|v| v.0.as_str()).collect();
    assert_eq!(
        names,
        [
            "displacement",
            "rotation",
            "mode_1",
            "mode_2",
            "mode_3",
            "mode_4"
        ]
    );
    // at the nodes (the first points), mode_1 is the shape's translation
    for (i, v) in vtk.vectors[2]
        .1
        .iter()
        .take(h.shapes[0].len() / 6)
        .enumerate()
    {
        let s = &h.shapes[0][6 * i..6 * i + 3];
        assert_eq!([v.x, v.y, v.z], [s[0], s[1], s[2]]);
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["analysis"], "modal");
    assert_eq!(summary["omega"].as_array().unwrap().len(), 4);
}

/// Goal: `cgcm validate` accepts the shipped 3-D scenes and `cgcm run` refuses a bad one with the
/// field, value and rule, exit status 1, writing nothing.
/// Setup: `bend45.toml`, `rollup3d.toml`; `bend45.toml` with its arc angle set to 0.
/// Reference: the rule text of `Rod3Scene::build` (`segments[0].arc.angle`).
/// Tolerance: substrings, exact exit status.
#[test]
fn cli_validates_3d_scenes_and_names_bad_fields() {
    for name in ["bend45.toml", "rollup3d.toml"] {
        let out = Command::new(env!("CARGO_BIN_EXE_cgcm"))
            .args(["validate", &shipped_path(name)])
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            stdout.starts_with("ok: ") && stdout.contains("3-D rod"),
            "{stdout}"
        );
    }
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(
        &bad,
        shipped("bend45.toml").replace("angle = 0.7853981633974483", "angle = 0.0"),
    )
    .unwrap();
    let out_dir = dir.path().join("out");
    let out = Command::new(env!("CARGO_BIN_EXE_cgcm"))
        .args([
            "run",
            bad.to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("`segments[0].arc.angle` = 0") && stderr.contains("non-zero"),
        "{stderr}"
    );
    assert!(
        !out_dir.exists(),
        "nothing written for a scene that does not build"
    );
}
