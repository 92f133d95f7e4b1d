//! The gecko spatula as a planar rod: a shaft inclined to the substrate, a neck, and a thin pad
//! lying on the substrate (paper Sec. 4, Fig. 1-2).
//!
//! Coordinates: `x` along the substrate, `y` normal to it (the substrate is the plane `y = 0`, its
//! outward normal `+y`). The pad's lower surface starts at the equilibrium gap `g0 = 15^(-1/6) r0`;
//! the pad runs from its heel at `x = 0` to its tip at `x = pad_length`; the neck and the shaft rise
//! from the heel backwards (towards `-x`) at `shaft_angle` to the substrate, so that pulling the
//! shaft end upwards peels the pad from its heel towards its tip. Every section is a rectangle whose
//! out-of-plane width and in-plane thickness vary linearly along each part (shaft, neck, pad): both
//! are piecewise linear in arc length along the spatula, with jumps allowed where the shaft meets the
//! neck. The neck ends in the pad's heel section (so no corner of it starts inside the substrate).
//!
//! ## Two named variants
//!
//! - [`SpatulaGeometry::tape_neck`] (the default, the figures'): a thin, tape-like neck of the pad's
//!   heel thickness joins a 100 nm shaft to a pad that widens 4.6 times and thins (by the identified
//!   taper) from heel to tip. Its P(u) rises until just before jump-off, as in the paper's Fig. 3a,
//!   because the pad peels like a tape whose peel force follows its local width; the thinner tip
//!   makes the rate effect of the stiffness-proportional damping larger.
//! - [`SpatulaGeometry::thick_neck`] (the alternative): a neck tapering from the 88 nm shaft to
//!   the 10 nm heel, 200 nm wide throughout. Its P(u) peaks when the heel starts to peel and falls to
//!   a peeling plateau (`figures/spatula_variants` compares the two).
//!
//! ## Provenance of the tape-neck spatula (Sauer 2009, CMBBE 12:627, which holds the paper's
//! geometry, is not available; the geometry is identified as a declared inverse problem,
//! `reproduce --bin identify`, `figures/identify`)
//!
//! | parameter | value | provenance |
//! |---|---|---|
//! | E, nu, rho | 2 GPa, 0.2, 1000 kg/m^3 | paper Sec. 4 |
//! | tape thickness h (neck, pad heel) | [`TAPE_NECK`] | identified: omega_1 = 1.61e8 rad/s with the shaft end clamped, pad free, no adhesion (paper Sec. 5) |
//! | pad taper (tip / heel thickness) | [`TAPE_NECK`] | identified: P_max(1 m/s) = 17 nN (paper Sec. 5: the upper end of 8-17 nN) |
//! | pad length | [`TAPE_NECK`] | identified: u_jump(0.1 m/s) = 193 nm (paper Fig. 2: 191-195 nm) |
//! | pad width | heel `width_scale` x 50 nm, tip [`TAPE_PAD_WIDTH_RATIO`] times wider | scale identified: P_max(0.01 m/s) = 8 nN (paper Sec. 5: 8-17 nN); ratio chosen (literature: pad tip about 200 nm wide) |
//! | neck | 100 nm long, 100 nm wide at the shaft narrowing to the heel, thickness h | chosen ("tape-like", like the pad) |
//! | pad end | [`TAPE_PAD_END_LENGTH`] beyond the tip, narrowing to [`TAPE_PAD_END_WIDTH`], the tip's thickness | chosen (a pad rounding off in plan view; why below) |
//! | shaft | 800 nm long, 100 x 100 nm, at 33 deg | paper: spatulae about 1 um long, about 100 nm in cross-section; angle chosen |
//!
//! Every other number of the pull-off is a prediction: the shape (P_max reached just before
//! jump-off), P_max at the five other velocities and its quadratic character, u_jump at the other
//! velocities, the Fig. 2 sequence; `figures/identify` gives the sensitivity of each to every
//! parameter. (Identified with the pad's thickness held uniform and the shape required instead of
//! P_max(1 m/s), the spatula predicted P_max(1 m/s) = 12.5 nN, 26 % below the paper, because with a
//! uniform tape the other targets pin the rate ratio near 1.55; the pad's taper is what moves it.)
//!
//! ## Why the pad has a rounded end
//!
//! After the peel front reaches the pad's tip, the rest of the pad snaps off in well under a
//! nanosecond. Resolved in time (error-controlled steps, [`crate::spatula::pulloff::RESOLVED_DISPLACEMENT_TOL`]),
//! a pad with a square end slides under the pull (the substrate is frictionless), hangs vertically
//! and stands on its end face: in the rod line load (eq. 10-13) a section parallel to the substrate
//! is a flat punch of the section, whose strength (the law's peak adhesive traction times the tip
//! section, about 197 nN) holds the spatula far beyond the paper's jump-off (measured: to 469 nm
//! and 186 nN at 0.1 m/s; `figures/snap`). Only time steps too coarse to resolve the snap let such
//! a pad go. A pad end that narrows to nearly a point (`pad_end_length`, `pad_end_width`) cannot
//! stand on a face, and the resolved pull-off jumps off completely; the tape-neck spatula has one,
//! and its other values were identified with it.
//!
//! The modal analysis whose first mode sets the damping ([`crate::spatula::pulloff::ModalSupport`]): the
//! shaft end clamped (the pulled end, whose rotation and horizontal displacement are fixed during
//! pull-off and whose vertical motion is prescribed), the rest free and no adhesion, the modes of
//! the spatula structure itself. For the tape-neck spatula mode 1 is the neck and pad flapping
//! (omega ~ h), for the thick-neck one the shaft bending (thickness 88 nm calibrated on it).

use crate::geometry::{mesh_segments, RodMesh, Segment};
use crate::rod::{Material, SectionProfile, SectionShape};
use crate::{Error, Result};
use nalgebra::Vector2;

/// Parameters of the planar spatula model (SI units): three straight parts (shaft, neck, pad) and
/// optionally the pad's rounded end beyond its tip, each with a rectangular section whose
/// out-of-plane width and in-plane thickness vary linearly along the part, so that width and thickness are piecewise linear in arc length along the whole
/// spatula (with a jump allowed where two parts meet). See the module docs for the two named
/// variants and the provenance of every value.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpatulaGeometry {
    /// Pad length along the substrate \[m\].
    pub pad_length: f64,
    /// Pad thickness at the heel (junction with the neck) \[m\].
    pub pad_thickness_heel: f64,
    /// Pad thickness at the tip \[m\].
    pub pad_thickness_tip: f64,
    /// Pad out-of-plane width at the heel \[m\].
    pub pad_width_heel: f64,
    /// Pad out-of-plane width at the tip \[m\].
    pub pad_width_tip: f64,
    /// Neck length (the part between the shaft and the pad's heel) \[m\].
    pub neck_length: f64,
    /// Neck thickness where it meets the shaft \[m\]; it varies linearly to the pad's heel
    /// thickness (the neck ends in the pad's heel section, so no corner of it starts inside the
    /// substrate).
    pub neck_thickness_top: f64,
    /// Neck out-of-plane width where it meets the shaft \[m\]; it varies linearly to the pad's heel
    /// width.
    pub neck_width_top: f64,
    /// Shaft length \[m\].
    pub shaft_length: f64,
    /// Shaft thickness (in plane) \[m\].
    pub shaft_thickness: f64,
    /// Shaft out-of-plane width \[m\].
    pub shaft_width: f64,
    /// Angle of shaft and neck to the substrate \[rad\].
    pub shaft_angle: f64,
    /// Initial gap of the pad's lower surface \[m\] (the equilibrium gap is solved from here).
    pub initial_gap: f64,
    /// Length of the pad's rounded end \[m\]: a part beyond the pad's tip, of the tip's thickness
    /// (its lower surface flat), whose width narrows linearly from the tip's to
    /// [`pad_end_width`](Self::pad_end_width), as a spatula's pad rounds off in plan view; 0 (the
    /// default): none, the pad ends in a square end face. Module docs: why it matters.
    #[serde(default)]
    pub pad_end_length: f64,
    /// Width of the rounded end at its last section \[m\] (only with `pad_end_length > 0`).
    #[serde(default)]
    pub pad_end_width: f64,
    /// Elements along the rounded end (only with `pad_end_length > 0`).
    #[serde(default)]
    pub pad_end_elements: usize,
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

/// Shaft angle to the substrate \[deg\] of the thick-neck variant, calibrated on the jump-off
/// displacement at v = 0.1 m/s, 191-195 nm (paper Fig. 2). Runs at 30, 33, 36 and 45 deg gave
/// u_jump = 197.7, 193.9, 189.9 and 177.6 nm; 33 deg lies in the paper's interval.
pub const CALIBRATED_SHAFT_ANGLE_DEG: f64 = 33.0;

/// Shaft thickness of the thick-neck variant, calibrated so that omega_1 = 1.61e8 rad/s (paper
/// Sec. 5) with the shaft end clamped and the pad free (no adhesion), at the default mesh; see
/// [`crate::spatula::calibration::calibrate_shaft_thickness`] and the test that re-runs the calibration.
pub const CALIBRATED_SHAFT_THICKNESS: f64 = 88e-9;

/// The equilibrium gap of the paper's law, 15^(-1/6) r0 (derived: the zero of eq. 12).
fn equilibrium_gap() -> f64 {
    crate::potential::HamakerLaw::PAPER.r0 * 15f64.powf(-1.0 / 6.0)
}

impl Default for SpatulaGeometry {
    /// The identified tape-neck spatula ([`SpatulaGeometry::tape_neck`]).
    fn default() -> Self {
        SpatulaGeometry::tape_neck()
    }
}

impl SpatulaGeometry {
    /// The thick-neck spatula: a 200 nm wide rod throughout, a neck tapering
    /// from the 88 nm shaft to the 10 nm pad heel, a 200 nm pad tapering 10 -> 5 nm. Its P(u) peaks
    /// when the heel starts to peel and falls to a peeling plateau, unlike the paper's Fig. 3; it
    /// is kept as the named comparison variant (`figures/spatula_variants`).
    pub fn thick_neck() -> Self {
        SpatulaGeometry {
            pad_length: 200e-9,
            pad_thickness_heel: 10e-9,
            pad_thickness_tip: 5e-9,
            pad_width_heel: 200e-9,
            pad_width_tip: 200e-9,
            neck_length: 100e-9,
            neck_thickness_top: CALIBRATED_SHAFT_THICKNESS,
            neck_width_top: 200e-9,
            shaft_length: 800e-9,
            shaft_thickness: CALIBRATED_SHAFT_THICKNESS,
            shaft_width: 200e-9,
            shaft_angle: CALIBRATED_SHAFT_ANGLE_DEG.to_radians(),
            initial_gap: equilibrium_gap(),
            pad_end_length: 0.0,
            pad_end_width: 0.0,
            pad_end_elements: 0,
            material: Material::PAPER,
            pad_elements: 40,
            neck_elements: 10,
            shaft_elements: 16,
            order: 2,
        }
    }

    /// The tape-neck spatula: a thin neck of the pad's heel thickness joins the shaft to a pad
    /// that widens and thins towards its tip. The values are those identified by
    /// `reproduce --bin identify` (see the module docs for which were identified and which chosen).
    ///
    /// The mesh (chosen): 8 shaft, 5 neck, 30 pad and 3 pad-end elements of order 3, the cheapest
    /// setting of the work-precision study within 0.1 % of its references in P_max at 0.1 and
    /// 1 m/s (0.033 % and 0.021 %, `figures/accuracy`). The earlier quadratic mesh (16, 10, 60, 5)
    /// was 0.25 % high: 5 quadratic elements under-resolve the rounded end, which narrows from the
    /// tip's 291 nm to 5 nm in 20 nm. The identification ran at this mesh, so changing it calls for
    /// `identify` again.
    pub fn tape_neck() -> Self {
        SpatulaGeometry {
            pad_length: TAPE_NECK.pad_length,
            pad_thickness_heel: TAPE_NECK.thickness,
            pad_thickness_tip: TAPE_NECK.thickness * TAPE_NECK.pad_taper,
            pad_width_heel: TAPE_NECK.width_scale * TAPE_PAD_WIDTH_HEEL,
            pad_width_tip: TAPE_NECK.width_scale * TAPE_PAD_WIDTH_HEEL * TAPE_PAD_WIDTH_RATIO,
            neck_length: 100e-9,
            neck_thickness_top: TAPE_NECK.thickness,
            neck_width_top: 100e-9,
            shaft_length: 800e-9,
            shaft_thickness: 100e-9,
            shaft_width: 100e-9,
            shaft_angle: 33f64.to_radians(),
            initial_gap: equilibrium_gap(),
            pad_end_length: TAPE_PAD_END_LENGTH,
            pad_end_width: TAPE_PAD_END_WIDTH,
            pad_end_elements: 3,
            material: Material::PAPER,
            pad_elements: 30,
            neck_elements: 5,
            shaft_elements: 8,
            order: 3,
        }
    }

    /// This geometry with the tape-neck parameters of `p` (tape thickness of neck and pad heel,
    /// pad length, pad width scale, pad taper; the width ratio tip/heel kept).
    pub fn with_tape(mut self, p: IdentifiedSpatula) -> Self {
        let ratio = self.pad_width_tip / self.pad_width_heel;
        self.pad_thickness_heel = p.thickness;
        self.pad_thickness_tip = p.thickness * p.pad_taper;
        self.neck_thickness_top = p.thickness;
        self.pad_length = p.pad_length;
        self.pad_width_heel = p.width_scale * TAPE_PAD_WIDTH_HEEL;
        self.pad_width_tip = self.pad_width_heel * ratio;
        self
    }
}

/// The identified parameters of the tape-neck spatula: the four that `reproduce --bin identify`
/// fits to the four declared targets (`figures/identify`). Each is named after the target that
/// moves it most, but all four targets depend on all four parameters (the study's sensitivity
/// table).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct IdentifiedSpatula {
    /// Thickness of the tape-like neck and of the pad at its heel \[m\] (identified on omega_1).
    pub thickness: f64,
    /// Pad length \[m\] (identified on u_jump at 0.1 m/s).
    pub pad_length: f64,
    /// Pad width scale: the heel is `width_scale` x 50 nm wide (identified on P_max at 0.01 m/s).
    pub width_scale: f64,
    /// Pad thickness at the tip over that at the heel (linear in between; identified on P_max at
    /// 1 m/s: a thinner tip peels with a shorter, faster-deforming peel zone, where the
    /// stiffness-proportional damping raises the peel force more).
    pub pad_taper: f64,
}

/// Length of the tape-neck spatula's rounded pad end \[m\] (chosen: about a sixth of the pad, the
/// part over which a spatula's pad rounds off in plan view; 5 and 20 nm both release the pad,
/// `figures/snap`).
pub const TAPE_PAD_END_LENGTH: f64 = 20e-9;

/// Width of the tape-neck spatula's pad at the last section of its rounded end \[m\] (chosen: nearly
/// a point; 5 and 20 nm both release the pad, `figures/snap`).
pub const TAPE_PAD_END_WIDTH: f64 = 5e-9;

/// Pad width at the heel of the tape-neck spatula at `width_scale` = 1 \[m\] (chosen).
pub const TAPE_PAD_WIDTH_HEEL: f64 = 50e-9;

/// Ratio of the pad's width at its tip to that at its heel in the tape-neck spatula (chosen: the
/// spatula pad widens from its stalk to a tip of about 200 nm, literature; its sensitivity is in
/// `figures/identify`).
pub const TAPE_PAD_WIDTH_RATIO: f64 = 4.6;

/// The tape-neck spatula's identified values (`figures/identify/results.json`, its `identified`
/// entry; a test holds the two equal).
pub const TAPE_NECK: IdentifiedSpatula = IdentifiedSpatula {
    thickness: 7.667928804638328e-9,
    pad_length: 1.0550877997760661e-7,
    width_scale: 1.2668990364976662,
    pad_taper: 0.7076466193269269,
};

/// The meshed spatula and the nodes a pull-off needs.
#[derive(Debug, Clone)]
pub struct SpatulaMesh {
    /// The rod mesh (segments: shaft, neck, pad, and the pad's rounded end if it has one).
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
        for (name, v) in [
            ("spatula.pad_length", self.pad_length),
            ("spatula.pad_thickness_heel", self.pad_thickness_heel),
            ("spatula.pad_thickness_tip", self.pad_thickness_tip),
            ("spatula.pad_width_heel", self.pad_width_heel),
            ("spatula.pad_width_tip", self.pad_width_tip),
            ("spatula.neck_length", self.neck_length),
            ("spatula.neck_thickness_top", self.neck_thickness_top),
            ("spatula.neck_width_top", self.neck_width_top),
            ("spatula.shaft_length", self.shaft_length),
            ("spatula.shaft_thickness", self.shaft_thickness),
            ("spatula.shaft_width", self.shaft_width),
            ("spatula.initial_gap", self.initial_gap),
        ] {
            pos(name, v, "m")?;
        }
        if !(self.shaft_angle > 0.0 && self.shaft_angle <= std::f64::consts::FRAC_PI_2) {
            return Err(Error::invalid(
                "spatula.shaft_angle",
                self.shaft_angle,
                "must lie in (0, pi/2] [rad]",
            ));
        }
        if !(self.pad_end_length.is_finite() && self.pad_end_length >= 0.0) {
            return Err(Error::invalid(
                "spatula.pad_end_length",
                self.pad_end_length,
                "must be finite and >= 0 [m] (0: no rounded end)",
            ));
        }
        if self.pad_end_length > 0.0 {
            pos("spatula.pad_end_width", self.pad_end_width, "m")?;
            if self.pad_end_elements == 0 {
                return Err(Error::invalid(
                    "spatula.pad_end_elements",
                    0,
                    "must be at least 1 with a rounded end (pad_end_length > 0)",
                ));
            }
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

    /// The number of rod elements: shaft, neck, pad and the pad's rounded end.
    pub fn element_count(&self) -> usize {
        self.shaft_elements + self.neck_elements + self.pad_elements + self.pad_end_elements
    }

    /// Whether the identified values of [`TAPE_NECK`] are this geometry's.
    fn is_identified_tape_neck(&self) -> bool {
        let t = SpatulaGeometry::tape_neck();
        self.pad_length == t.pad_length
            && self.pad_width_heel == t.pad_width_heel
            && self.pad_width_tip == t.pad_width_tip
            && self.pad_thickness_heel == t.pad_thickness_heel
            && self.pad_thickness_tip == t.pad_thickness_tip
            && self.neck_thickness_top == t.neck_thickness_top
            && self.pad_end_length == t.pad_end_length
            && self.pad_end_width == t.pad_end_width
    }

    /// The provenance table of this geometry's values (markdown), for figure captions.
    pub fn provenance_table(&self) -> String {
        let nm = 1e9;
        let id = self.is_identified_tape_neck();
        let fitted = |what: &str| {
            if id {
                format!("identified: {what} (figures/identify)")
            } else {
                "chosen (not the identified spatula)".to_string()
            }
        };
        let rows = [
            (
                "E, nu, rho".to_string(),
                format!(
                    "{} GPa, {}, {} kg/m^3",
                    self.material.youngs_modulus / 1e9,
                    self.material.poisson_ratio,
                    self.material.density
                ),
                "paper Sec. 4".to_string(),
            ),
            (
                "pad length".into(),
                format!("{:.1} nm", self.pad_length * nm),
                fitted("u_jump(0.1 m/s) = 193 nm"),
            ),
            (
                "pad width".into(),
                format!(
                    "{:.1} nm (heel) to {:.1} nm (tip)",
                    self.pad_width_heel * nm,
                    self.pad_width_tip * nm
                ),
                fitted("P_max(0.01 m/s) = 8 nN; the tip/heel ratio is chosen"),
            ),
            (
                "pad and neck thickness".into(),
                format!(
                    "pad {:.2} nm (heel) to {:.2} nm (tip), neck {:.2} nm at the shaft",
                    self.pad_thickness_heel * nm,
                    self.pad_thickness_tip * nm,
                    self.neck_thickness_top * nm
                ),
                fitted(
                    "heel and neck: omega_1 = 1.61e8 rad/s, shaft end clamped, pad free; \
                     tip/heel taper: P_max(1 m/s) = 17 nN",
                ),
            ),
            (
                "neck".into(),
                format!(
                    "{} nm long, {:.1} -> {:.1} nm wide (shaft to heel)",
                    self.neck_length * nm,
                    self.neck_width_top * nm,
                    self.pad_width_heel * nm
                ),
                "chosen".into(),
            ),
            (
                "shaft length".into(),
                format!("{} nm", self.shaft_length * nm),
                "paper: spatulae about 1 um long (shaft + neck)".into(),
            ),
            (
                "shaft section".into(),
                format!(
                    "{:.1} nm thick, {:.1} nm wide",
                    self.shaft_thickness * nm,
                    self.shaft_width * nm
                ),
                if id {
                    "paper: cross-section about 100 nm".into()
                } else {
                    "thickness calibrated: omega_1 = 1.61e8 rad/s with the pad free (paper Sec. 5)"
                        .into()
                },
            ),
            (
                "shaft angle".into(),
                format!("{:.1} deg", self.shaft_angle.to_degrees()),
                if id {
                    "chosen (its sensitivity: figures/identify)".into()
                } else {
                    "calibrated: jump-off 191-195 nm at 0.1 m/s (paper Fig. 2)".into()
                },
            ),
            (
                "pad end".into(),
                if self.pad_end_length > 0.0 {
                    format!(
                        "{:.1} nm long, {:.1} -> {:.1} nm wide, {:.2} nm thick ({} elements)",
                        self.pad_end_length * nm,
                        self.pad_width_tip * nm,
                        self.pad_end_width * nm,
                        self.pad_thickness_tip * nm,
                        self.pad_end_elements
                    )
                } else {
                    "none (a square end face)".into()
                },
                "chosen".into(),
            ),
            (
                "initial gap".into(),
                format!("{:.4} nm", self.initial_gap * nm),
                "equilibrium gap 15^(-1/6) r0 (derived)".into(),
            ),
            (
                "mesh".into(),
                format!(
                    "{} + {} + {} + {} elements of order {} (shaft, neck, pad, pad end)",
                    self.shaft_elements,
                    self.neck_elements,
                    self.pad_elements,
                    self.pad_end_elements,
                    self.order
                ),
                "chosen: the cheapest under 0.1 % P_max error (figures/accuracy)".into(),
            ),
        ];
        let mut t = String::from("| parameter | value | provenance |\n|---|---|---|\n");
        for (a, b, c) in rows {
            t.push_str(&format!("| {a} | {b} | {c} |\n"));
        }
        t
    }

    /// Centre of the pad's heel section [m]: its lower surface at the initial gap.
    fn heel_point(&self) -> Vector2<f64> {
        Vector2::new(0.0, self.initial_gap + 0.5 * self.pad_thickness_heel)
    }

    /// Reference position of the pulled shaft end \[m\].
    pub fn top_point(&self) -> Vector2<f64> {
        let (c, s) = (self.shaft_angle.cos(), self.shaft_angle.sin());
        self.heel_point() + (self.neck_length + self.shaft_length) * Vector2::new(-c, s)
    }

    /// The parts as rod segments: shaft (top to neck), neck, pad (heel to tip), and the pad's
    /// rounded end if it has one.
    pub fn segments(&self) -> Vec<Segment> {
        let (c, s) = (self.shaft_angle.cos(), self.shaft_angle.sin());
        let dir = Vector2::new(-c, s); // from the heel up the shaft
        let heel = self.heel_point();
        let neck_top = heel + self.neck_length * dir;
        let top = neck_top + self.shaft_length * dir;
        let rect = |width: f64, thickness: f64| SectionShape::Rectangle { width, thickness };
        // The pad's centreline follows its taper so that its lower surface lies at the initial gap.
        let tip = Vector2::new(
            self.pad_length,
            self.initial_gap + 0.5 * self.pad_thickness_tip,
        );
        let mut parts = vec![
            Segment::polyline(
                vec![top, neck_top],
                self.shaft_elements,
                self.order,
                SectionProfile::uniform(rect(self.shaft_width, self.shaft_thickness)),
                self.material,
            ),
            Segment::polyline(
                vec![neck_top, heel],
                self.neck_elements,
                self.order,
                SectionProfile {
                    start: rect(self.neck_width_top, self.neck_thickness_top),
                    end: rect(self.pad_width_heel, self.pad_thickness_heel),
                },
                self.material,
            ),
            Segment::polyline(
                vec![heel, tip],
                self.pad_elements,
                self.order,
                SectionProfile {
                    start: rect(self.pad_width_heel, self.pad_thickness_heel),
                    end: rect(self.pad_width_tip, self.pad_thickness_tip),
                },
                self.material,
            ),
        ];
        if self.pad_end_length > 0.0 {
            parts.push(Segment::polyline(
                vec![tip, tip + Vector2::new(self.pad_end_length, 0.0)],
                self.pad_end_elements,
                self.order,
                SectionProfile {
                    start: rect(self.pad_width_tip, self.pad_thickness_tip),
                    end: rect(self.pad_end_width, self.pad_thickness_tip),
                },
                self.material,
            ));
        }
        parts
    }

    /// Mesh the spatula: shaft (top to neck), neck, pad (heel to tip).
    pub fn build(&self) -> Result<SpatulaMesh> {
        self.validate()?;
        let mesh = mesh_segments(&self.segments())?;
        let top = mesh.segment_nodes[0][0];
        // The pad and its rounded end, if any, are one pad from heel to end (the end's first node
        // is the pad's tip node; its elements follow the pad's).
        let mut pad_nodes = mesh.segment_nodes[2].clone();
        let mut pad_elements = mesh.segment_elements[2].clone();
        if let (Some(nodes), Some(elements)) =
            (mesh.segment_nodes.get(3), mesh.segment_elements.get(3))
        {
            pad_nodes.extend_from_slice(&nodes[1..]);
            pad_elements = pad_elements.start..elements.end;
        }
        Ok(SpatulaMesh {
            mesh,
            top,
            pad_nodes,
            pad_elements,
        })
    }
}
