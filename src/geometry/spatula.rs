//! The gecko spatula as a planar rod: a shaft inclined to the substrate, a tapering neck, and a thin
//! pad lying on the substrate (paper Sec. 4, Fig. 1-2).
//!
//! Coordinates: `x` along the substrate, `y` normal to it (the substrate is the plane `y = 0`, its
//! outward normal `+y`). The pad's lower surface starts at the equilibrium gap `g0 = 15^(-1/6) r0`;
//! the pad runs from its heel at `x = 0` to its tip at `x = pad_length`; the neck and the shaft rise
//! from the heel backwards (towards `-x`) at `shaft_angle` to the substrate, so that pulling the
//! shaft end upwards peels the pad from its heel towards its tip. All sections are rectangles of
//! constant out-of-plane width (the pad width); only the in-plane thickness varies.
//!
//! ## Provenance (paper Sec. 4 and PHYSICS.md Sec. 6: Sauer 2009, CMBBE 12:627, which holds the
//! paper's geometry, is not available, so the geometry is chosen and calibrated here)
//!
//! | parameter | value | provenance |
//! |---|---|---|
//! | E, nu, rho | 2 GPa, 0.2, 1000 kg/m^3 | paper Sec. 4 |
//! | width (out of plane) | 200 nm | literature: spatula pad about 200 nm wide (PHYSICS.md Sec. 6) |
//! | pad length | 200 nm | literature: pad about 200 nm long |
//! | pad thickness | 10 nm at the heel to 5 nm at the tip | literature: 5-15 nm; paper: "a few nm thick" |
//! | neck length | 100 nm, thickness tapering from the shaft's to the pad's | chosen (a smooth transition) |
//! | shaft length | 800 nm (neck + shaft = 0.9 um) | paper: spatulae "around 1 um long" |
//! | shaft angle | 33 deg to the substrate | calibrated: jump-off at 191-195 nm for v = 0.1 m/s (paper Fig. 2), see [`CALIBRATED_SHAFT_ANGLE_DEG`] |
//! | shaft thickness | calibrated: omega_1 = 1.61e8 rad/s | paper Sec. 5, see `cgcm::pulloff::calibrate_shaft_thickness` |
//!
//! The calibration's modal boundary conditions: the shaft end clamped (the pulled end, whose
//! rotation and horizontal displacement are fixed during pull-off and whose vertical motion is
//! prescribed), the rest free and no adhesion — the modes of the spatula structure itself, as a
//! "linear modal analysis" of the spatula suggests. This gives a shaft thickness of 88 nm, close to
//! the paper's "cross-sectional diameter of around 100 nanometers", which the calibration was not
//! asked to match. Every other number of the pull-off (P_max(v), the curve shapes) is a prediction.

use crate::geometry::{mesh_segments, RodMesh, Segment};
use crate::rod::{Material, SectionProfile, SectionShape};
use crate::{Error, Result};
use nalgebra::Vector2;

/// Parameters of the planar spatula model (SI units). See the module docs for their provenance.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpatulaGeometry {
    /// Out-of-plane width of every section [m].
    pub width: f64,
    /// Pad length along the substrate [m].
    pub pad_length: f64,
    /// Pad thickness at the heel (junction with the neck) [m].
    pub pad_thickness_heel: f64,
    /// Pad thickness at the tip [m].
    pub pad_thickness_tip: f64,
    /// Neck length (tapered transition from shaft to pad) [m].
    pub neck_length: f64,
    /// Shaft length [m].
    pub shaft_length: f64,
    /// Shaft thickness [m].
    pub shaft_thickness: f64,
    /// Angle of shaft and neck to the substrate [rad].
    pub shaft_angle: f64,
    /// Initial gap of the pad's lower surface [m] (the equilibrium gap is solved from here).
    pub initial_gap: f64,
    /// Material.
    pub material: Material,
    /// Elements along the pad.
    pub pad_elements: usize,
    /// Elements along the neck.
    pub neck_elements: usize,
    /// Elements along the shaft.
    pub shaft_elements: usize,
    /// Element order (1-3).
    pub order: usize,
}

/// Shaft angle to the substrate [deg], calibrated on one further paper number: the jump-off
/// displacement at v = 0.1 m/s, 191-195 nm (paper Fig. 2). Runs at 30, 33, 36 and 45 deg gave
/// u_jump = 197.7, 193.9, 189.9 and 177.6 nm; 33 deg lies in the paper's interval.
pub const CALIBRATED_SHAFT_ANGLE_DEG: f64 = 33.0;

/// Shaft thickness calibrated so that omega_1 = 1.61e8 rad/s (paper Sec. 5) with the modal
/// boundary conditions of the module docs, at the default mesh; see [`crate::pulloff::calibrate_shaft_thickness`]
/// and the test that re-runs the calibration.
pub const CALIBRATED_SHAFT_THICKNESS: f64 = 88e-9;

impl Default for SpatulaGeometry {
    fn default() -> Self {
        SpatulaGeometry {
            width: 200e-9,
            pad_length: 200e-9,
            pad_thickness_heel: 10e-9,
            pad_thickness_tip: 5e-9,
            neck_length: 100e-9,
            shaft_length: 800e-9,
            shaft_thickness: CALIBRATED_SHAFT_THICKNESS,
            shaft_angle: CALIBRATED_SHAFT_ANGLE_DEG.to_radians(),
            initial_gap: crate::potential::HamakerLaw::PAPER.r0 * 15f64.powf(-1.0 / 6.0),
            material: Material::PAPER,
            pad_elements: 40,
            neck_elements: 10,
            shaft_elements: 16,
            order: 2,
        }
    }
}

/// The meshed spatula and the nodes a pull-off needs.
#[derive(Debug, Clone)]
pub struct SpatulaMesh {
    /// The rod mesh (segments: shaft, neck, pad).
    pub mesh: RodMesh,
    /// The pulled node: the shaft end.
    pub top: usize,
    /// The pad's nodes from heel to tip.
    pub pad_nodes: Vec<usize>,
    /// Indices into `mesh.elements` of the pad's elements.
    pub pad_elements: std::ops::Range<usize>,
}

impl SpatulaGeometry {
    /// Check every parameter.
    pub fn validate(&self) -> Result<()> {
        use crate::error::require_positive as pos;
        pos("spatula.width", self.width, "m")?;
        pos("spatula.pad_length", self.pad_length, "m")?;
        pos("spatula.pad_thickness_heel", self.pad_thickness_heel, "m")?;
        pos("spatula.pad_thickness_tip", self.pad_thickness_tip, "m")?;
        pos("spatula.neck_length", self.neck_length, "m")?;
        pos("spatula.shaft_length", self.shaft_length, "m")?;
        pos("spatula.shaft_thickness", self.shaft_thickness, "m")?;
        pos("spatula.initial_gap", self.initial_gap, "m")?;
        if !(self.shaft_angle > 0.0 && self.shaft_angle <= std::f64::consts::FRAC_PI_2) {
            return Err(Error::invalid(
                "spatula.shaft_angle",
                self.shaft_angle,
                "must lie in (0, pi/2] [rad]",
            ));
        }
        for (name, n) in [
            ("spatula.pad_elements", self.pad_elements),
            ("spatula.neck_elements", self.neck_elements),
            ("spatula.shaft_elements", self.shaft_elements),
        ] {
            if n == 0 {
                return Err(Error::invalid(name, n, "must be at least 1"));
            }
        }
        self.material.validate("spatula.material")
    }

    /// The provenance table of this geometry's values (markdown), for figure captions.
    pub fn provenance_table(&self) -> String {
        let nm = 1e9;
        let rows = [
            (
                "E, nu, rho".to_string(),
                format!(
                    "{} GPa, {}, {} kg/m^3",
                    self.material.youngs_modulus / 1e9,
                    self.material.poisson_ratio,
                    self.material.density
                ),
                "paper Sec. 4",
            ),
            (
                "width (out of plane)".into(),
                format!("{} nm", self.width * nm),
                "literature: pad about 200 nm wide",
            ),
            (
                "pad length".into(),
                format!("{} nm", self.pad_length * nm),
                "literature: pad about 200 nm long",
            ),
            (
                "pad thickness".into(),
                format!(
                    "{} nm (heel) to {} nm (tip)",
                    self.pad_thickness_heel * nm,
                    self.pad_thickness_tip * nm
                ),
                "literature 5-15 nm; paper: a few nm",
            ),
            (
                "neck length".into(),
                format!("{} nm, tapering shaft to pad", self.neck_length * nm),
                "chosen",
            ),
            (
                "shaft length".into(),
                format!("{} nm", self.shaft_length * nm),
                "paper: spatulae about 1 um long",
            ),
            (
                "shaft angle".into(),
                format!("{:.1} deg", self.shaft_angle.to_degrees()),
                "calibrated: jump-off 191-195 nm at 0.1 m/s (paper Fig. 2)",
            ),
            (
                "shaft thickness".into(),
                format!("{} nm", self.shaft_thickness * nm),
                "calibrated: omega_1 = 1.61e8 rad/s (paper Sec. 5)",
            ),
            (
                "initial gap".into(),
                format!("{:.4} nm", self.initial_gap * nm),
                "equilibrium gap 15^(-1/6) r0 (derived)",
            ),
            (
                "mesh".into(),
                format!(
                    "{} + {} + {} elements of order {} (shaft, neck, pad)",
                    self.shaft_elements, self.neck_elements, self.pad_elements, self.order
                ),
                "chosen (see figures/accuracy)",
            ),
        ];
        let mut t = String::from("| parameter | value | provenance |\n|---|---|---|\n");
        for (a, b, c) in rows {
            t.push_str(&format!("| {a} | {b} | {c} |\n"));
        }
        t
    }

    /// Reference position of the pulled shaft end [m].
    pub fn top_point(&self) -> Vector2<f64> {
        let (c, s) = (self.shaft_angle.cos(), self.shaft_angle.sin());
        let heel = Vector2::new(0.0, self.initial_gap + 0.5 * self.pad_thickness_heel);
        heel + (self.neck_length + self.shaft_length) * Vector2::new(-c, s)
    }

    /// Mesh the spatula: shaft (top to neck), neck, pad (heel to tip).
    pub fn build(&self) -> Result<SpatulaMesh> {
        self.validate()?;
        let (c, s) = (self.shaft_angle.cos(), self.shaft_angle.sin());
        let dir = Vector2::new(-c, s); // from the heel up the shaft
        let heel = Vector2::new(0.0, self.initial_gap + 0.5 * self.pad_thickness_heel);
        let neck_top = heel + self.neck_length * dir;
        let top = neck_top + self.shaft_length * dir;
        let rect = |t: f64| SectionShape::Rectangle {
            width: self.width,
            thickness: t,
        };
        // The pad's centreline follows its taper so that its lower surface lies at the initial gap.
        let tip = Vector2::new(
            self.pad_length,
            self.initial_gap + 0.5 * self.pad_thickness_tip,
        );
        let segments = [
            Segment::polyline(
                vec![top, neck_top],
                self.shaft_elements,
                self.order,
                SectionProfile::uniform(rect(self.shaft_thickness)),
                self.material,
            ),
            Segment::polyline(
                vec![neck_top, heel],
                self.neck_elements,
                self.order,
                SectionProfile {
                    start: rect(self.shaft_thickness),
                    end: rect(self.pad_thickness_heel),
                },
                self.material,
            ),
            Segment::polyline(
                vec![heel, tip],
                self.pad_elements,
                self.order,
                SectionProfile {
                    start: rect(self.pad_thickness_heel),
                    end: rect(self.pad_thickness_tip),
                },
                self.material,
            ),
        ];
        let mesh = mesh_segments(&segments)?;
        let top = mesh.segment_nodes[0][0];
        let pad_nodes = mesh.segment_nodes[2].clone();
        let pad_elements = mesh.segment_elements[2].clone();
        Ok(SpatulaMesh {
            mesh,
            top,
            pad_nodes,
            pad_elements,
        })
    }
}
