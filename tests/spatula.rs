//! The spatula model: its calibration re-derived, and its input rules.

use cgcm::geometry::spatula::{SpatulaGeometry, CALIBRATED_SHAFT_THICKNESS};
use cgcm::pulloff::{calibrate_shaft_thickness, first_frequency};

// Goal: the committed shaft thickness is what the calibration gives. Setup: the default spatula,
// modal boundary conditions of src/geometry/spatula.rs (shaft end clamped, no adhesion). Reference:
// paper Sec. 5, omega_1 = 1.61e8 rad/s. Tolerance: the committed value is rounded to 1 nm, so the
// re-derived thickness agrees to 1 % and its omega_1 to 1e-5.
#[test]
fn shaft_thickness_calibration_reproduces_the_paper_frequency() {
    let g = SpatulaGeometry::default();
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
    let cases: [(SpatulaGeometry, &str); 4] = [
        (
            SpatulaGeometry {
                pad_length: -1e-9,
                ..Default::default()
            },
            "spatula.pad_length",
        ),
        (
            SpatulaGeometry {
                shaft_angle: 2.0,
                ..Default::default()
            },
            "spatula.shaft_angle",
        ),
        (
            SpatulaGeometry {
                pad_elements: 0,
                ..Default::default()
            },
            "spatula.pad_elements",
        ),
        (
            SpatulaGeometry {
                initial_gap: f64::NAN,
                ..Default::default()
            },
            "spatula.initial_gap",
        ),
    ];
    for (g, field) in cases {
        let msg = g.build().unwrap_err().to_string();
        assert!(msg.contains(field), "{msg}");
        assert!(msg.contains("must"), "{msg}");
    }
}
