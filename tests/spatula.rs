//! The spatula model: its calibration and identification re-derived, and its input rules.

use cgcm::geometry::spatula::{SpatulaGeometry, CALIBRATED_SHAFT_THICKNESS, TAPE_NECK};
use cgcm::pulloff::{calibrate_shaft_thickness, first_frequency};

// Goal: the thick-neck variant's committed shaft thickness is what the calibration gives. Setup:
// SpatulaGeometry::thick_neck(), shaft end clamped, no adhesion. Reference: paper Sec. 5,
// omega_1 = 1.61e8 rad/s. Tolerance: the committed value is rounded to 1 nm, so the re-derived
// thickness agrees to 1 % and its omega_1 to 1e-5.
#[test]
fn shaft_thickness_calibration_reproduces_the_paper_frequency() {
    let g = SpatulaGeometry::thick_neck();
    let h = calibrate_shaft_thickness(&g, 1.61e8).unwrap();
    assert!(
        (h / CALIBRATED_SHAFT_THICKNESS - 1.0).abs() < 0.01,
        "calibrated h = {h:e}"
    );
    let omega = first_frequency(&SpatulaGeometry {
        shaft_thickness: h,
        ..g
    })
    .unwrap();
    assert!((omega / 1.61e8 - 1.0).abs() < 1e-5, "omega_1 = {omega:e}");
    let omega_default = first_frequency(&g).unwrap();
    assert!(
        (omega_default / 1.61e8 - 1.0).abs() < 0.01,
        "default omega_1 = {omega_default:e}"
    );
}

// Goal: bad geometry input names the field, its value and the rule.
#[test]
fn invalid_geometry_names_field_value_and_rule() {
    // (the field, an edit of the default geometry that breaks its rule)
    type Edit = fn(&mut SpatulaGeometry);
    let cases: [(&str, Edit); 7] = [
        ("spatula.pad_end_length", |g| g.pad_end_length = -1e-9),
        ("spatula.pad_end_width", |g| g.pad_end_width = 0.0),
        ("spatula.pad_end_elements", |g| g.pad_end_elements = 0),
        ("spatula.pad_length", |g| g.pad_length = -1e-9),
        ("spatula.shaft_angle", |g| g.shaft_angle = 2.0),
        ("spatula.pad_elements", |g| g.pad_elements = 0),
        ("spatula.initial_gap", |g| g.initial_gap = f64::NAN),
    ];
    for (field, edit) in cases {
        let mut g = SpatulaGeometry::default();
        edit(&mut g);
        let msg = g.build().unwrap_err().to_string();
        assert!(msg.contains(field), "{msg}");
        assert!(msg.contains("must"), "{msg}");
    }
}

// Goal: the library's identified tape-neck constants are what `reproduce --bin identify` found.
// Setup: figures/identify/results.json, written by that command. Reference: its `identified`
// entry. Tolerance: 1e-12 relative (the constants are copied from it at full precision).
#[test]
fn tape_neck_constants_are_the_identified_ones() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("figures/identify/results.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    let id = &json["identified"];
    for (name, ours) in [
        ("thickness", TAPE_NECK.thickness),
        ("pad_length", TAPE_NECK.pad_length),
        ("width_scale", TAPE_NECK.width_scale),
        ("pad_taper", TAPE_NECK.pad_taper),
    ] {
        let theirs = id[name]
            .as_f64()
            .unwrap_or_else(|| panic!("results.json: no identified.{name}"));
        assert!(
            (ours / theirs - 1.0).abs() < 1e-12,
            "{name}: library {ours:e}, identify {theirs:e}"
        );
    }
}

// Goal: the figures' spatula meets the frequency target of the identification. Setup: the default
// (tape-neck) spatula, shaft end clamped, pad free, no adhesion (the declared modal support).
// Reference: paper Sec. 5, omega_1 = 1.61e8 rad/s. Tolerance: 1 %, the reproduction's acceptance band
// (the identification weighs omega_1 against the other targets, figures/identify).
#[test]
fn default_spatula_has_the_paper_first_frequency() {
    let omega = first_frequency(&SpatulaGeometry::default()).unwrap();
    assert!((omega / 1.61e8 - 1.0).abs() < 0.01, "omega_1 = {omega:e}");
}

// Goal: the tape-neck pad widens towards its tip, then its rounded end narrows to the end width,
// the pad's elements and nodes run on through the end, and the neck ends in the pad's heel section.
// Setup: the default mesh. Reference: the geometry's definition. Tolerance: exact up to round-off.
#[test]
fn tape_neck_pad_widens_and_neck_meets_the_heel() {
    let g = SpatulaGeometry::default();
    let m = g.build().unwrap();
    let pad = &m.mesh.elements[m.pad_elements.clone()];
    assert_eq!(pad.len(), g.pad_elements + g.pad_end_elements);
    let (first, tip, last) = (&pad[0], &pad[g.pad_elements - 1], &pad[pad.len() - 1]);
    assert!(tip.width_at(1.0) > 4.0 * first.width_at(-1.0));
    assert!((tip.width_at(1.0) - g.pad_width_tip).abs() < 1e-18);
    assert!((last.width_at(1.0) - g.pad_end_width).abs() < 1e-18);
    assert!((last.thickness_at(1.0) - g.pad_thickness_tip).abs() < 1e-18);
    assert_eq!(
        m.pad_nodes.len(),
        m.mesh.segment_nodes[2].len() + m.mesh.segment_nodes[3].len() - 1
    );
    let neck_last = &m.mesh.elements[m.mesh.segment_elements[1].end - 1];
    assert!((neck_last.thickness_at(1.0) - g.pad_thickness_heel).abs() < 1e-18);
    assert!((neck_last.width_at(1.0) - g.pad_width_heel).abs() < 1e-18);
}

/// Largest translational difference between two displacement vectors [m].
fn max_translation_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .enumerate()
        .filter(|(i, _)| i % 3 != 2)
        .fold(0.0f64, |m, (_, (x, y))| m.max((x - y).abs()))
}

// Goal: a hard start converges without a dynamic snap. Setup: the thick-neck spatula with a 2 nm
// pad (heel and tip), the pull-off's initial equilibrium (`adhered_equilibrium`) at the default
// 0.1 nm trust region: Newton stalls there (measured: a 2-cycle of the clipped step at residual
// 1.64e-9 N, then a local minimum of |R| at 1.51e-9 N where the tangent is singular; the neck next
// to the heel zips onto the substrate), so the equilibrium must come from the pseudo-transient
// continuation. Reference: the same equilibrium reached by plain Newton with a 1 nm trust region
// (an independent path: it jumps over the zipping in 20 iterations). Tolerance: 1e-15 m, against
// the largest displacement of 1.34e-9 m (measured difference 5e-18 m); both are static equilibria
// to Newton's relative tolerance 1e-9.
#[test]
fn thin_pad_start_converges_by_pseudo_transient_continuation() {
    use cgcm::pulloff::{adhered_equilibrium, PullOffSettings};
    let mut g = SpatulaGeometry::thick_neck();
    g.pad_thickness_heel = 2e-9;
    g.pad_thickness_tip = 2e-9;
    let mesh = g.build().unwrap();
    let default = adhered_equilibrium(&mesh, &PullOffSettings::default()).unwrap();
    assert!(
        default.pseudo_transient,
        "Newton converged at the 0.1 nm trust region: this start is no longer a hard one"
    );
    let wide = PullOffSettings {
        max_newton_increment: 1e-9,
        ..PullOffSettings::default()
    };
    let newton = adhered_equilibrium(&mesh, &wide).unwrap();
    assert!(!newton.pseudo_transient);
    let d = max_translation_difference(&default.u0, &newton.u0);
    assert!(d < 1e-15, "the two equilibria differ by {d:e} m");
}

// Goal: the other thin starts of the identified family converge directly. Setup: the tape-neck
// spatula with its neck and pad 2 nm thick (pad taper kept), and with only its pad 2 nm thick,
// default settings. Reference: a static equilibrium (Newton's tolerance), reached by Newton
// itself (measured: 8 and 6 iterations). Tolerance: exact flags.
#[test]
fn thin_tape_starts_converge_by_newton() {
    use cgcm::geometry::spatula::IdentifiedSpatula;
    use cgcm::pulloff::{adhered_equilibrium, PullOffSettings};
    let thin_tape = SpatulaGeometry::tape_neck().with_tape(IdentifiedSpatula {
        thickness: 2e-9,
        ..TAPE_NECK
    });
    let mut thin_pad = SpatulaGeometry::tape_neck();
    thin_pad.pad_thickness_heel = 2e-9;
    thin_pad.pad_thickness_tip = 2e-9;
    for (name, g) in [("2 nm tape", thin_tape), ("2 nm pad", thin_pad)] {
        let a = adhered_equilibrium(&g.build().unwrap(), &PullOffSettings::default())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(!a.pseudo_transient, "{name}: Newton stalled");
        assert!(a.u0.iter().all(|x| x.is_finite()), "{name}");
    }
}

/// Goal: pin down why the figures' spatula has a rounded pad end and error-controlled steps
/// (figures/snap). With a square pad end, at 0.1 m/s a fixed step of the default 0.25 nm (2.5 ns) lets the pad
/// go whole after the peel peak, while the error-controlled steps, which resolve the
/// sub-nanosecond snap, leave the pad's last section turned about 90 deg and standing on its end
/// face on the substrate, attached at the end of the pull; with the rounded end the error-controlled
/// run lets go. Setup: `SpatulaGeometry::default()` with `pad_end_length = 0` (square end), the
/// library's settings at 0.1 m/s (error control, tolerance 1e-11 m) and the same with fixed steps
/// (`displacement_tol = None`); then the default geometry with the library's settings.
/// Reference: figures/snap (square end at 0.1 m/s resolved with fixed 0.2 ns steps: still attached
/// at 250 nm, tip angle -89.0 deg, tip gap 0.226 nm; rounded end: u_jump 193.0 nm).
/// Tolerance: the peel peaks (figures/snap's definition) equal to 1e-3 (the same peeling, differently stepped); the resolved
/// tip within 10 deg of normal to the substrate and below the zero-traction gap; the fixed step and
/// the rounded end detached. If a change makes the square-ended pad let go under the error control,
/// this test fails on purpose: update figures/snap and the captions that state the reason.
#[test]
fn resolved_snap_leaves_the_pad_standing_on_its_end_face() {
    use cgcm::pulloff::{run_pulloff, PullOffSettings};
    let rounded = SpatulaGeometry::default();
    assert!(rounded.pad_end_length > 0.0);
    let g = SpatulaGeometry {
        pad_end_length: 0.0,
        ..rounded
    };
    let resolved = PullOffSettings {
        velocity: 0.1,
        snapshots: vec![250e-9],
        ..PullOffSettings::default()
    };
    assert!(resolved.dynamics.displacement_tol.is_some());
    let mut fixed = resolved.clone();
    fixed.dynamics.displacement_tol = None;
    let a = run_pulloff(&g, &fixed, &mut |_| {}).unwrap();
    let b = run_pulloff(&g, &resolved, &mut |_| {}).unwrap();
    let c = run_pulloff(&rounded, &resolved, &mut |_| {}).unwrap();
    assert!(
        (180e-9..210e-9).contains(&c.analysis.u_jump),
        "rounded end u_jump {:e}",
        c.analysis.u_jump
    );
    // The peel peak as figures/snap takes it (after twice the 10 nm velocity ramp). A plain
    // maximum below 191 nm would also catch the snap itself: the fixed-step run's snap has a
    // one-sample transient of 9.39 nN at 182.9 nm, above its peel peak of 8.98 nN at 180.7 nm.
    let peel = |r: &cgcm::pulloff::PullOffResult| r.curve.peel_peak(20e-9).0;
    assert!(
        (peel(&a) / peel(&b) - 1.0).abs() < 1e-3,
        "peel peaks {:e} vs {:e}",
        peel(&a),
        peel(&b)
    );
    assert!(
        (180e-9..210e-9).contains(&a.analysis.u_jump),
        "fixed step u_jump {:e}",
        a.analysis.u_jump
    );
    assert!(
        b.analysis.u_jump.is_nan(),
        "resolved u_jump {:e}",
        b.analysis.u_jump
    );
    let end = b.snapshots.last().unwrap();
    let pad = end.segments.len() - 1;
    let (x, th, h) = (
        end.segments[pad].last().unwrap(),
        *end.rotations[pad].last().unwrap(),
        *end.thicknesses[pad].last().unwrap(),
    );
    let gap = x[1] - 0.5 * h * th.cos().abs();
    let g0 = fixed.law.zero_traction_gap();
    assert!(
        (th.abs() - std::f64::consts::FRAC_PI_2).abs() < 10f64.to_radians(),
        "tip angle {} deg",
        th.to_degrees()
    );
    assert!(gap > 0.0 && gap < g0, "tip gap {gap:e} vs g0 {g0:e}");
    let p_end = b.curve.samples.last().unwrap().p;
    assert!(p_end > peel(&b), "P at the end {p_end:e}");
}

/// The end-of-step reactions assemble only the elements at the wanted rows
/// (`Model::assemble_rows`): on the spatula with inertia and damping, at a state with the pad
/// pressed into the adhesive range and nonzero rates, the wanted rows must be those of the full
/// assembly to the bit and the others zero; for the constrained rows (the reactions) and for rows
/// spread over the pad, where the line load acts.
#[test]
fn assemble_rows_gives_the_full_residual_on_the_wanted_rows() {
    use cgcm::model::State;
    use cgcm::pulloff::{adhered_equilibrium, PullOffSettings};
    let settings = PullOffSettings::default();
    let mesh = SpatulaGeometry::default().build().unwrap();
    let mut start = adhered_equilibrium(&mesh, &settings).unwrap();
    start.model.add_inertia();
    start.model.add_rayleigh_damping(0.0, 6e-10).unwrap();
    let model = &start.model;
    let n = model.n_dofs();
    // A deformed state near the adhered one, with velocities and accelerations on every dof.
    let wave = |i: usize, f: f64| (f * i as f64).sin();
    let u: Vec<f64> = (0..n)
        .map(|i| start.u0[i] + 2e-11 * wave(i, 0.37))
        .collect();
    let v: Vec<f64> = (0..n).map(|i| 0.3 * wave(i, 1.1)).collect();
    let a: Vec<f64> = (0..n).map(|i| 1e7 * wave(i, 2.3)).collect();
    let s = State {
        u: &u,
        v: &v,
        a: &a,
        time: 1e-8,
        load_factor: 1.0,
        c_v: 0.0,
        c_a: 0.0,
    };
    let mut full = vec![0.0; n];
    model.assemble(&s, &mut full, None).unwrap();
    let pad_rows: Vec<bool> = (0..n).map(|i| i % 7 == 3).collect();
    for rows in [model.constrained_mask().to_vec(), pad_rows] {
        assert!(rows.iter().any(|&w| w));
        let mut r = vec![f64::NAN; n];
        model.assemble_rows(&s, &rows, &mut r).unwrap();
        for i in 0..n {
            let want = if rows[i] { full[i] } else { 0.0 };
            assert_eq!(
                r[i].to_bits(),
                want.to_bits(),
                "row {i}: {} vs {want}",
                r[i]
            );
        }
    }
    // The spread rows include rows where the line load contributes (the test sees the adhesion).
    let line_load = model
        .effects()
        .iter()
        .find(|e| e.name() == "adhesion_line_load")
        .unwrap();
    let mut adhesion = vec![0.0; n];
    line_load.assemble(&s, &mut adhesion, None).unwrap();
    assert!((0..n).any(|i| i % 7 == 3 && adhesion[i] != 0.0));
}
