//! 3-D rod scenes: rods with points `[x, y, z]`, an oriented cross-section, supports and loads on
//! the six dofs of a node, solved with the 3-D geometrically exact rod of [`crate::rod3d`].
//!
//! A 3-D rod scene is a document with the top-level key `dimension = 3` ([`super::SceneDocument`] reads
//! it; a planar scene leaves `dimension` out, any other value is an error naming `dimension`).
//! Beside `title` and `description` it has the sections of a planar scene, with 3-D fields:
//! `[[segments]]`, `[[probes]]`, `[[supports]]`, `[[loads]]` and `[analysis]` (documented field
//! by field on the types below and in `reproduce/scenes/README.md`, "3-D rod scenes"). Units are
//! SI: m, rad, N, N m, Pa, kg/m^3.
//!
//! # Geometry and section orientation
//! A segment is a polyline (`points`) or a circular arc (`arc`). A polyline's elements are shared
//! among its straight pieces in proportion to their lengths (the planar mesher's rule,
//! [`crate::geometry`]), every vertex is an element end and a rigid kink; an arc's elements are
//! equally spaced in angle, their nodes on the arc and their tangents the arc's. Segments whose
//! end points coincide (within 1e-9 of the length scale) share the node: a rigid joint (each
//! element keeps its own reference section frame through a constant offset,
//! [`Rod3Model::new`]).
//!
//! At every node of an element the section frame `[a1 a2 a3]` (the columns of the node's
//! reference rotation, the library's convention, [`crate::rod3d::section`]) is built from the
//! reference tangent `t` and the segment's `width_direction` `w` (default `[0, 0, 1]`):
//! `a1 = t`, `a2 = (w x t) / |w x t|` (the thickness direction, the planar rod's in-plane height),
//! `a3 = a1 x a2` (the width direction: `w` with its component along `t` removed). A planar scene
//! in the x-y plane is therefore the 3-D scene with `width_direction = [0, 0, 1]`. `w` must not be
//! parallel to the tangent (checked at every node and three points between neighbouring nodes:
//! `|w x t| >= 1e-3 |w|`, an angle of at least 0.057 degrees).
//!
//! # Dofs
//! Six per node: the displacements `x`, `y`, `z` and the components `rx`, `ry`, `rz` of the
//! *spatial* incremental rotation (the library's multiplicative update,
//! `Lambda <- exp(hat(dpsi)) Lambda`). A support fixes dofs at their reference value; fixing
//! `rx` holds the node's rotation increments about the spatial x axis at zero.
//!
//! # Analyses
//! - `static`: load stepping to load factor 1 ([`Rod3Model::solve`], Newton with a dense LU),
//!   every converged step recorded;
//! - `modal`: the lowest modes about the reference state ([`crate::rod3d::dynamics::modes`]).
//!
//! Left out (not supported by 3-D scenes yet): dynamic analyses, prescribed motions, adhesion and
//! damping. A scene asking for them fails to parse with the unknown key named.
//!
//! # Results
//! [`Rod3History`]: per recorded step the state, each probe's displacement and rotation vector
//! (`log(Lambda Lambda_0^T)`, spatial, \[rad\]), the reactions at the supports' fixed dofs and the
//! strain energy; for a modal analysis the angular frequencies and the mass-normalised shapes.
//! [`section_surface`] gives the deformed rod as a surface made of the cross-sections (a tube for
//! circles, a box for rectangles), which `cgcm run` writes as VTK frames.

use super::validate::check_name;
use crate::error::require_positive;
use crate::rod::shape::node_coordinates;
use crate::rod::{Material, SectionProfile, SectionShape};
use crate::rod3d::dynamics::modes;
use crate::rod3d::element::NODE_DOFS;
use crate::rod3d::statics::gather;
use crate::rod3d::{
    Load3, Rod3Element, Rod3Model, Rod3State, Section3, SectionSource, Static3Settings,
};
use crate::{Error, Result};
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;

/// Largest number of elements of a 3-D scene (all segments together): the static solver and the
/// modal analysis use dense matrices of `6 n_nodes` squared (at 300 order-3 elements, ~5400 dofs
/// and ~230 MB).
pub const MAX_ELEMENTS: usize = 300;

/// Vertices of the polygon that draws a circular section in [`section_surface`].
pub const CIRCLE_VERTICES: usize = 16;

/// The dof names of a node, in the library's order (offset 0..6).
pub const DOF_NAMES: [&str; 6] = ["x", "y", "z", "rx", "ry", "rz"];

/// A 3-D rod scene (the TOML document's top level).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rod3Scene {
    /// Must be 3: selects this document kind.
    pub dimension: u8,
    /// Short title, non-empty.
    pub title: String,
    /// Free text: what the scene shows and where its numbers come from.
    #[serde(default)]
    pub description: String,
    /// The rod segments, at least one.
    pub segments: Vec<Segment3Spec>,
    /// Named points of interest, snapped to nodes.
    #[serde(default)]
    pub probes: Vec<Probe3Spec>,
    /// Supports: fixed dofs.
    #[serde(default)]
    pub supports: Vec<Support3Spec>,
    /// Nodal loads, proportional to the load factor.
    #[serde(default)]
    pub loads: Vec<Load3Spec>,
    /// The analysis to run.
    pub analysis: Analysis3Spec,
}

/// A circular arc: from `start` about the axis through `center` along `axis` by `angle`
/// (right-handed about `axis`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Arc3Spec {
    /// A point of the arc's axis \[m\], finite.
    pub center: [f64; 3],
    /// The arc's first point \[m\], finite, at a distance > 0 from the axis.
    pub start: [f64; 3],
    /// The axis direction, finite and non-zero, perpendicular to `start - center` (within 1e-9
    /// of the radius).
    pub axis: [f64; 3],
    /// The angle swept \[rad\], finite, non-zero, at most 2 pi in size.
    pub angle: f64,
}

/// One rod segment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Segment3Spec {
    /// Unique, non-empty name (letters, digits, `_`, `-`).
    pub name: String,
    /// Polyline vertices `[x, y, z]` \[m\], at least 2, finite, consecutive ones distinct. Give
    /// exactly one of `points` and `arc`.
    pub points: Option<Vec<[f64; 3]>>,
    /// A circular arc (give exactly one of `points` and `arc`).
    pub arc: Option<Arc3Spec>,
    /// Number of elements, at least one per straight piece of a polyline.
    pub elements: usize,
    /// Element order: 1, 2 or 3 (default 2).
    pub order: Option<usize>,
    /// Isotropic linear-elastic material (as in planar scenes); required with `section.start`,
    /// not allowed with `section.resultants`.
    pub material: Option<Material>,
    /// The cross-section.
    pub section: Section3Spec,
    /// The direction the section's width (`a3`) points to, finite and non-zero, not parallel to
    /// the tangent (module docs; default `[0, 0, 1]`).
    pub width_direction: Option<[f64; 3]>,
}

/// A cross-section: a shape varying linearly with arc length from `start` to `end` (with the
/// segment's `material`), or given resultant stiffnesses.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Section3Spec {
    /// Section at the first point: `{ shape = "rectangle", width, thickness }` (width along
    /// `a3`, thickness along `a2`) or `{ shape = "circle", diameter }`, dimensions \[m\] > 0.
    pub start: Option<SectionShape>,
    /// Section at the last point, of the same shape kind; default: `start` (uniform).
    pub end: Option<SectionShape>,
    /// Uniform resultant stiffnesses and inertias instead of a shape (for benchmarks that
    /// prescribe them). Give exactly one of `start` and `resultants`.
    pub resultants: Option<Resultants>,
}

/// Resultant stiffnesses and inertias of a uniform section ([`Section3`]); all finite and > 0.
/// Drawn in the frames as the rectangle with the same radii of gyration: thickness
/// `sqrt(12 ei3 / ea)` along `a2`, width `sqrt(12 ei2 / ea)` along `a3`.
pub type Resultants = Section3;

/// The resultants with their scene field names and units, for validation.
fn resultant_fields(r: &Resultants) -> [(&'static str, f64, &'static str); 9] {
    [
        ("ea", r.ea, "N"),
        ("ga2", r.ga2, "N"),
        ("ga3", r.ga3, "N"),
        ("gj", r.gj, "N m^2"),
        ("ei2", r.ei2, "N m^2"),
        ("ei3", r.ei3, "N m^2"),
        ("rho_a", r.rho_a, "kg/m"),
        ("rho_i2", r.rho_i2, "kg m"),
        ("rho_i3", r.rho_i3, "kg m"),
    ]
}

/// A named point of interest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Probe3Spec {
    /// Unique, non-empty name (letters, digits, `_`, `-`); CSV columns `<name>.u_x` etc.
    pub name: String,
    /// The point `[x, y, z]` \[m\], snapped to the nearest node.
    pub point: [f64; 3],
    /// Largest allowed distance to the nearest node \[m\] > 0; default
    /// [`super::DEFAULT_SNAP_TOLERANCE`] times the structure's length scale.
    pub tolerance: Option<f64>,
}

/// A dof of a node (module docs, "Dofs").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Dof3 {
    /// Displacement along x \[m\].
    X,
    /// Displacement along y \[m\].
    Y,
    /// Displacement along z \[m\].
    Z,
    /// Rotation about the spatial x axis \[rad\].
    Rx,
    /// Rotation about the spatial y axis \[rad\].
    Ry,
    /// Rotation about the spatial z axis \[rad\].
    Rz,
}

impl Dof3 {
    /// Offset in a node's six dofs.
    pub fn offset(self) -> usize {
        self as usize
    }
}

/// Kinds of support.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Support3Kind {
    /// All six dofs fixed.
    Clamped,
    /// The three displacements fixed, the rotations free.
    Pinned,
}

/// A support: some dofs of one node held at their reference values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Support3Spec {
    /// Unique name for the reaction columns (default `support<i>`).
    pub name: Option<String>,
    /// The probe it sits at (give exactly one of `at` and `point`).
    pub at: Option<String>,
    /// The point `[x, y, z]` \[m\] it sits at, snapped to a node within the default tolerance.
    pub point: Option<[f64; 3]>,
    /// `clamped` or `pinned` (give exactly one of `kind` and `fix`).
    pub kind: Option<Support3Kind>,
    /// The fixed dofs, a non-empty list without repeats from `x`, `y`, `z`, `rx`, `ry`, `rz`.
    pub fix: Option<Vec<Dof3>>,
}

/// A nodal load, proportional to the load factor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Load3Spec {
    /// The probe it acts at (give exactly one of `at` and `point`).
    pub at: Option<String>,
    /// The point `[x, y, z]` \[m\] it acts at, snapped to a node within the default tolerance.
    pub point: Option<[f64; 3]>,
    /// Dead force `[F_x, F_y, F_z]` \[N\], finite.
    pub force: Option<[f64; 3]>,
    /// Dead moment `[M_x, M_y, M_z]` [N m] (fixed spatial vector), finite.
    pub moment: Option<[f64; 3]>,
    /// Follower moment [N m]: fixed components in the node's section frame `(a1, a2, a3)`, finite.
    /// At least one of `force`, `moment`, `follower_moment` is given and non-zero.
    pub follower_moment: Option<[f64; 3]>,
}

/// Kinds of analysis of a 3-D scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Analysis3Kind {
    /// Load stepping to load factor 1.
    Static,
    /// Lowest modes about the reference state.
    Modal,
}

impl Analysis3Kind {
    /// `static` or `modal`.
    pub fn name(self) -> &'static str {
        match self {
            Analysis3Kind::Static => "static",
            Analysis3Kind::Modal => "modal",
        }
    }
}

/// The analysis. The static keys are not allowed in a modal analysis and `modes` not in a static
/// one.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Analysis3Spec {
    /// `static` or `modal`.
    pub kind: Analysis3Kind,
    /// Static: number of equal load steps to load factor 1, >= 1 (default 10).
    pub steps: Option<usize>,
    /// Static: Newton iterations per step before a cut-back, >= 1 (default 30).
    pub max_iterations: Option<usize>,
    /// Static: relative residual tolerance > 0 (default 1e-11).
    pub rel_tol: Option<f64>,
    /// Static: increment tolerance >= 0 (relative to the model size for translations; rad;
    /// default 1e-13).
    pub increment_tol: Option<f64>,
    /// Static: halvings of a failing step before giving up (default 8).
    pub max_cutbacks: Option<usize>,
    /// Modal: number of lowest modes >= 1, at most the free dofs (default 5); a modal scene has no
    /// loads.
    pub modes: Option<usize>,
}

impl Analysis3Spec {
    /// The load-stepping settings with the defaults of [`Static3Settings`].
    pub fn static_settings(&self) -> Static3Settings {
        let d = Static3Settings::default();
        Static3Settings {
            steps: self.steps.unwrap_or(d.steps),
            max_iterations: self.max_iterations.unwrap_or(d.max_iterations),
            rel_tol: self.rel_tol.unwrap_or(d.rel_tol),
            increment_tol: self.increment_tol.unwrap_or(d.increment_tol),
            max_cutbacks: self.max_cutbacks.unwrap_or(d.max_cutbacks),
        }
    }
}

fn v3(p: [f64; 3]) -> Vector3<f64> {
    Vector3::new(p[0], p[1], p[2])
}

fn fmt3(p: [f64; 3]) -> String {
    format!("[{}, {}, {}]", p[0], p[1], p[2])
}

fn check_vec(field: &str, p: [f64; 3]) -> Result<()> {
    if p.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(Error::invalid(field, fmt3(p), "must be finite"))
    }
}

/// The section frame from tangent `t` and width direction `w` (module docs), `None` if they are
/// (nearly) parallel.
pub fn section_frame(t: &Vector3<f64>, w: &Vector3<f64>) -> Option<UnitQuaternion<f64>> {
    let a1 = t.normalize();
    let c = w.cross(&a1);
    if c.norm() < 1e-3 * w.norm() {
        return None;
    }
    let a2 = c.normalize();
    let a3 = a1.cross(&a2);
    Some(UnitQuaternion::from_rotation_matrix(
        &Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[a1, a2, a3])),
    ))
}

/// One meshed node-sample along a segment: position, tangent, arc-length fraction.
struct Sample {
    x: Vector3<f64>,
    t: Vector3<f64>,
    frac: f64,
}

impl Segment3Spec {
    fn order(&self) -> usize {
        self.order.unwrap_or(2)
    }

    fn width(&self) -> Vector3<f64> {
        v3(self.width_direction.unwrap_or([0.0, 0.0, 1.0]))
    }

    fn profile(&self) -> Option<SectionProfile> {
        self.section.start.map(|s| SectionProfile {
            start: s,
            end: self.section.end.unwrap_or(s),
        })
    }

    /// The elements' node samples, element by element, in the element's node order (end, end,
    /// interior), with the parent coordinates `xi` mapped to the geometry; `sub` extra points per
    /// element (equally spaced in xi) for the orientation check when `sub > 0`.
    fn element_samples(&self, xis: &[f64]) -> Vec<Vec<Sample>> {
        let ne = self.elements;
        if let Some(arc) = &self.arc {
            let c = v3(arc.center);
            let axis = v3(arc.axis).normalize();
            let r0 = v3(arc.start) - c;
            let r0 = r0 - axis * axis.dot(&r0);
            let base = v3(arc.start) - r0;
            let sign = arc.angle.signum();
            return (0..ne)
                .map(|e| {
                    xis.iter()
                        .map(|&xi| {
                            let s = (e as f64 + 0.5 * (1.0 + xi)) / ne as f64;
                            let rot = UnitQuaternion::from_scaled_axis(axis * (arc.angle * s));
                            let r = rot * r0;
                            Sample {
                                x: base + r,
                                t: sign * axis.cross(&r).normalize(),
                                frac: s,
                            }
                        })
                        .collect()
                })
                .collect();
        }
        let pts: Vec<Vector3<f64>> = self
            .points
            .as_deref()
            .unwrap_or(&[])
            .iter()
            .map(|&p| v3(p))
            .collect();
        let lens: Vec<f64> = pts.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
        let total: f64 = lens.iter().sum();
        let counts = crate::geometry::rod_mesh::allocate(&lens, ne);
        let mut out = Vec::new();
        let mut s0 = 0.0;
        for (k, w) in pts.windows(2).enumerate() {
            let t = (w[1] - w[0]) / lens[k];
            for e in 0..counts[k] {
                out.push(
                    xis.iter()
                        .map(|&xi| {
                            let f = (e as f64 + 0.5 * (1.0 + xi)) / counts[k] as f64;
                            Sample {
                                x: w[0] + (w[1] - w[0]) * f,
                                t,
                                frac: (s0 + lens[k] * f) / total,
                            }
                        })
                        .collect(),
                );
            }
            s0 += lens[k];
        }
        out
    }

    /// The polyline's vertices, or the arc's two ends (no meshing: used before validation).
    fn end_points(&self) -> Vec<Vector3<f64>> {
        match (&self.points, &self.arc) {
            (Some(p), _) => p.iter().map(|&p| v3(p)).collect(),
            (None, Some(a)) => {
                let c = v3(a.center);
                let r = v3(a.start) - c;
                let end =
                    c + UnitQuaternion::from_scaled_axis(v3(a.axis).normalize() * a.angle) * r;
                vec![v3(a.start), end]
            }
            (None, None) => Vec::new(),
        }
    }
}

/// Where a probe, support or load sits.
fn locate(
    f: &str,
    at: &Option<String>,
    point: &Option<[f64; 3]>,
    probes: &BTreeSet<String>,
) -> Result<()> {
    match (at, point) {
        (Some(a), Some(_)) => Err(Error::invalid(
            format!("{f}.point"),
            format!("(with at = {a:?})"),
            "give either `at` (a probe name) or `point`, not both",
        )),
        (None, None) => Err(Error::invalid(
            format!("{f}.at"),
            "(missing)",
            "give `at` (a probe name) or `point` [m]",
        )),
        (Some(a), None) if !probes.contains(a) => Err(Error::invalid(
            format!("{f}.at"),
            format!("{a:?}"),
            "must name a probe",
        )),
        (Some(_), None) => Ok(()),
        (None, Some(p)) => check_vec(&format!("{f}.point"), *p),
    }
}

/// A built 3-D scene: the model, its probe and support nodes.
#[derive(Debug, Clone)]
pub struct BuiltRod3 {
    /// The scene, resolved ([`Rod3Scene::resolved`]).
    pub scene: Rod3Scene,
    /// The model with its supports and loads.
    pub model: Rod3Model,
    /// Probe nodes, in the order of `scene.probes`.
    pub probe_nodes: Vec<usize>,
    /// Per element: its segment's index.
    pub element_segment: Vec<usize>,
    /// Per element: the arc-length fractions of its nodes along its segment (element node
    /// order), for the section dimensions in [`section_surface`].
    pub element_fractions: Vec<Vec<f64>>,
    /// Reaction columns: name (`<support>.<dof>`) and global dof.
    pub reactions: Vec<(String, usize)>,
}

/// One recorded step.
#[derive(Debug, Clone, PartialEq)]
pub struct Rod3Step {
    /// Step number (0: the reference state).
    pub step: usize,
    /// Load factor.
    pub load_factor: f64,
    /// Newton iterations of the step.
    pub iterations: usize,
    /// Final `||R_free||_inf` [N or N m].
    pub residual: f64,
    /// Per probe: `[u_x, u_y, u_z, r_x, r_y, r_z]`, displacement \[m\] and spatial rotation vector
    /// `log(Lambda Lambda_0^T)` \[rad\].
    pub probes: Vec<[f64; 6]>,
    /// Reactions at the reaction columns' dofs [N or N m].
    pub reactions: Vec<f64>,
    /// Strain energy \[J\].
    pub strain_energy: f64,
    /// The state.
    pub state: Rod3State,
}

/// The results of a 3-D scene's analysis, as data.
#[derive(Debug, Clone, PartialEq)]
pub struct Rod3History {
    /// The analysis kind.
    pub kind: Analysis3Kind,
    /// Probe names.
    pub probe_names: Vec<String>,
    /// Reaction column names.
    pub reaction_columns: Vec<String>,
    /// Recorded steps (static: the reference state and every converged load step; modal: the
    /// reference state).
    pub steps: Vec<Rod3Step>,
    /// Modal: angular frequencies [rad/s], ascending.
    pub omega: Vec<f64>,
    /// Modal: mass-normalised shapes (6 per node, zero on supported dofs).
    pub shapes: Vec<Vec<f64>>,
}

impl Rod3Scene {
    /// Parse a 3-D scene (field paths in errors as [`super::Scene::from_toml_str`]).
    pub fn from_toml_str(text: &str) -> Result<Rod3Scene> {
        super::parse_toml(text)
    }

    /// The scene with every default filled in: what was actually run.
    pub fn resolved(&self) -> Rod3Scene {
        let mut s = self.clone();
        let scale = self.length_scale();
        for seg in &mut s.segments {
            seg.order.get_or_insert(2);
            seg.width_direction.get_or_insert([0.0, 0.0, 1.0]);
            if let Some(st) = seg.section.start {
                seg.section.end.get_or_insert(st);
            }
        }
        for p in &mut s.probes {
            p.tolerance
                .get_or_insert(super::DEFAULT_SNAP_TOLERANCE * scale);
        }
        for (i, sp) in s.supports.iter_mut().enumerate() {
            sp.name.get_or_insert_with(|| format!("support{i}"));
        }
        if s.analysis.kind == Analysis3Kind::Static {
            let st = s.analysis.static_settings();
            s.analysis.steps = Some(st.steps);
            s.analysis.max_iterations = Some(st.max_iterations);
            s.analysis.rel_tol = Some(st.rel_tol);
            s.analysis.increment_tol = Some(st.increment_tol);
            s.analysis.max_cutbacks = Some(st.max_cutbacks);
        } else {
            s.analysis.modes.get_or_insert(5);
        }
        s
    }

    /// [`Rod3Scene::resolved`] as TOML.
    pub fn resolved_toml(&self) -> Result<String> {
        toml::to_string(&self.resolved())
            .map_err(|e| Error::invalid("(scene)", "(resolved)", format!("cannot serialise: {e}")))
    }

    /// Bounding-box diagonal of all segment points (polyline vertices, arc ends) \[m\], at least
    /// 1e-300.
    pub fn length_scale(&self) -> f64 {
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for s in &self.segments {
            let mut pts = s.end_points();
            if let Some(a) = &s.arc {
                pts.push(v3(a.center));
            }
            for p in pts.iter().filter(|p| p.iter().all(|x| x.is_finite())) {
                for c in 0..3 {
                    lo[c] = lo[c].min(p[c]);
                    hi[c] = hi[c].max(p[c]);
                }
            }
        }
        let d = (0..3).map(|c| (hi[c] - lo[c]).powi(2)).sum::<f64>().sqrt();
        if d.is_finite() {
            d.max(1e-300)
        } else {
            1e-300
        }
    }

    /// Check every rule of the format and build the model (snapping included). Runs no analysis.
    pub fn validate(&self) -> Result<()> {
        self.build().map(|_| ())
    }

    fn check_fields(&self) -> Result<BTreeSet<String>> {
        if self.dimension != 3 {
            return Err(Error::invalid(
                "dimension",
                self.dimension,
                "must be 3 (a planar scene leaves `dimension` out)",
            ));
        }
        if self.title.trim().is_empty() {
            return Err(Error::invalid("title", "\"\"", "must not be empty"));
        }
        if self.segments.is_empty() {
            return Err(Error::invalid(
                "segments",
                "[]",
                "a scene needs at least one segment",
            ));
        }
        let mut names = BTreeSet::new();
        let mut total = 0;
        for (i, s) in self.segments.iter().enumerate() {
            let f = format!("segments[{i}]");
            check_name(&format!("{f}.name"), &s.name, &mut names)?;
            self.check_geometry(&f, s)?;
            if let Some(order) = s.order {
                if !(1..=crate::rod::shape::MAX_ORDER).contains(&order) {
                    return Err(Error::invalid(
                        format!("{f}.order"),
                        order,
                        "element order must be 1, 2 or 3",
                    ));
                }
            }
            total += s.elements;
            if total > MAX_ELEMENTS {
                return Err(Error::invalid(
                    format!("{f}.elements"),
                    s.elements,
                    format!(
                        "a 3-D scene has at most {MAX_ELEMENTS} elements in all (dense solver)"
                    ),
                ));
            }
            match (&s.section.start, &s.section.resultants) {
                (Some(_), Some(_)) => {
                    return Err(Error::invalid(
                        format!("{f}.section.resultants"),
                        "(given)",
                        "give either `start` (a shape) or `resultants`, not both",
                    ))
                }
                (None, None) => {
                    return Err(Error::invalid(
                        format!("{f}.section.start"),
                        "(missing)",
                        "give `start` (a shape, with `material`) or `resultants`",
                    ))
                }
                (Some(_), None) => {
                    let m = s.material.as_ref().ok_or_else(|| {
                        Error::invalid(
                            format!("{f}.material"),
                            "(missing)",
                            "a section given by its shape needs the material",
                        )
                    })?;
                    m.validate(&format!("{f}.material"))?;
                    s.profile()
                        .expect("start given")
                        .validate(&format!("{f}.section"))?;
                }
                (None, Some(r)) => {
                    if s.material.is_some() {
                        return Err(Error::invalid(
                            format!("{f}.material"),
                            "(given)",
                            "a section given by its resultants takes no material",
                        ));
                    }
                    if s.section.end.is_some() {
                        return Err(Error::invalid(
                            format!("{f}.section.end"),
                            "(given)",
                            "resultants are uniform: no `end`",
                        ));
                    }
                    for (k, v, unit) in resultant_fields(r) {
                        require_positive(&format!("{f}.section.resultants.{k}"), v, unit)?;
                    }
                }
            }
            let w = s.width();
            let wf = format!("{f}.width_direction");
            check_vec(&wf, s.width_direction.unwrap_or([0.0, 0.0, 1.0]))?;
            if w.norm() == 0.0 {
                return Err(Error::invalid(&wf, fmt3([0.0; 3]), "must be non-zero"));
            }
            // nodes of the mesh and three points between neighbours
            let p = s.order();
            let xis: Vec<f64> = (0..=4 * p)
                .map(|k| -1.0 + k as f64 / (2 * p) as f64)
                .collect();
            for e in s.element_samples(&xis) {
                for smp in e {
                    if section_frame(&smp.t, &w).is_none() {
                        let t = smp.t;
                        return Err(Error::invalid(
                            wf,
                            fmt3(s.width_direction.unwrap_or([0.0, 0.0, 1.0])),
                            format!(
                                "must not be parallel to the segment's tangent: it is (within \
                                 |w x t| < 1e-3 |w|) at [{:.6}, {:.6}, {:.6}], tangent \
                                 [{:.6}, {:.6}, {:.6}]",
                                smp.x.x, smp.x.y, smp.x.z, t.x, t.y, t.z
                            ),
                        ));
                    }
                }
            }
        }
        let mut probes = BTreeSet::new();
        for (i, p) in self.probes.iter().enumerate() {
            let f = format!("probes[{i}]");
            check_name(&format!("{f}.name"), &p.name, &mut probes)?;
            check_vec(&format!("{f}.point"), p.point)?;
            if let Some(t) = p.tolerance {
                require_positive(&format!("{f}.tolerance"), t, "m")?;
            }
        }
        let mut snames = BTreeSet::new();
        for (i, s) in self.supports.iter().enumerate() {
            let f = format!("supports[{i}]");
            let name = s.name.clone().unwrap_or_else(|| format!("support{i}"));
            check_name(&format!("{f}.name"), &name, &mut snames)?;
            locate(&f, &s.at, &s.point, &probes)?;
            match (&s.kind, &s.fix) {
                (Some(_), Some(_)) => {
                    return Err(Error::invalid(
                        format!("{f}.fix"),
                        "(given)",
                        "give either `kind` or `fix`, not both",
                    ))
                }
                (None, None) => {
                    return Err(Error::invalid(
                        format!("{f}.kind"),
                        "(missing)",
                        "give `kind` (clamped, pinned) or `fix` (a list of x, y, z, rx, ry, rz)",
                    ))
                }
                (None, Some(fix)) => {
                    let set: BTreeSet<_> = fix.iter().collect();
                    if fix.is_empty() || set.len() != fix.len() {
                        return Err(Error::invalid(
                            format!("{f}.fix"),
                            format!("{fix:?}").to_lowercase(),
                            "must be a non-empty list without repeats",
                        ));
                    }
                }
                (Some(_), None) => {}
            }
        }
        for (i, l) in self.loads.iter().enumerate() {
            let f = format!("loads[{i}]");
            locate(&f, &l.at, &l.point, &probes)?;
            let mut any = false;
            for (k, v) in [
                ("force", l.force),
                ("moment", l.moment),
                ("follower_moment", l.follower_moment),
            ] {
                if let Some(v) = v {
                    check_vec(&format!("{f}.{k}"), v)?;
                    any |= v.iter().any(|&x| x != 0.0);
                }
            }
            if !any {
                return Err(Error::invalid(
                    format!("{f}.force"),
                    "(zero or missing)",
                    "a load needs a non-zero `force`, `moment` or `follower_moment`",
                ));
            }
        }
        let a = &self.analysis;
        let static_keys = [
            ("steps", a.steps.is_some()),
            ("max_iterations", a.max_iterations.is_some()),
            ("rel_tol", a.rel_tol.is_some()),
            ("increment_tol", a.increment_tol.is_some()),
            ("max_cutbacks", a.max_cutbacks.is_some()),
        ];
        match a.kind {
            Analysis3Kind::Static => {
                if a.modes.is_some() {
                    return Err(Error::invalid(
                        "analysis.modes",
                        a.modes.unwrap_or(0),
                        "only a modal analysis takes `modes`",
                    ));
                }
                let st = a.static_settings();
                for (k, v) in [("steps", st.steps), ("max_iterations", st.max_iterations)] {
                    if v == 0 {
                        return Err(Error::invalid(
                            format!("analysis.{k}"),
                            0,
                            "must be at least 1",
                        ));
                    }
                }
                require_positive("analysis.rel_tol", st.rel_tol, "-")?;
                crate::error::require_non_negative(
                    "analysis.increment_tol",
                    st.increment_tol,
                    "-",
                )?;
            }
            Analysis3Kind::Modal => {
                if let Some((k, _)) = static_keys.iter().find(|(_, g)| *g) {
                    return Err(Error::invalid(
                        format!("analysis.{k}"),
                        "(given)",
                        "only a static analysis takes load-stepping settings",
                    ));
                }
                if a.modes == Some(0) {
                    return Err(Error::invalid("analysis.modes", 0, "must be at least 1"));
                }
                if !self.loads.is_empty() {
                    return Err(Error::invalid(
                        "loads",
                        format!("{} load(s)", self.loads.len()),
                        "a modal analysis of a 3-D scene is about the reference state and takes no \
                         loads (modes about a loaded equilibrium are not supported yet)",
                    ));
                }
            }
        }
        Ok(probes)
    }

    fn check_geometry(&self, f: &str, s: &Segment3Spec) -> Result<()> {
        if s.elements == 0 {
            return Err(Error::invalid(
                format!("{f}.elements"),
                0,
                "must be at least 1",
            ));
        }
        match (&s.points, &s.arc) {
            (Some(_), Some(_)) => Err(Error::invalid(
                format!("{f}.arc"),
                "(given)",
                "give either `points` or `arc`, not both",
            )),
            (None, None) => Err(Error::invalid(
                format!("{f}.points"),
                "(missing)",
                "give `points` (a polyline) or `arc`",
            )),
            (Some(pts), None) => {
                if pts.len() < 2 {
                    return Err(Error::invalid(
                        format!("{f}.points"),
                        format!("{} point(s)", pts.len()),
                        "a segment needs at least 2 points",
                    ));
                }
                for (k, p) in pts.iter().enumerate() {
                    check_vec(&format!("{f}.points[{k}]"), *p)?;
                }
                let scale = self.length_scale();
                for (k, w) in pts.windows(2).enumerate() {
                    if (v3(w[1]) - v3(w[0])).norm() <= 1e-12 * scale {
                        return Err(Error::invalid(
                            format!("{f}.points[{}]", k + 1),
                            fmt3(w[1]),
                            "must differ from the previous point",
                        ));
                    }
                }
                let pieces = pts.len() - 1;
                if s.elements < pieces {
                    return Err(Error::invalid(
                        format!("{f}.elements"),
                        s.elements,
                        format!("needs at least one element per straight piece ({pieces})"),
                    ));
                }
                Ok(())
            }
            (None, Some(a)) => {
                let af = format!("{f}.arc");
                check_vec(&format!("{af}.center"), a.center)?;
                check_vec(&format!("{af}.start"), a.start)?;
                check_vec(&format!("{af}.axis"), a.axis)?;
                let axis = v3(a.axis);
                if axis.norm() == 0.0 {
                    return Err(Error::invalid(
                        format!("{af}.axis"),
                        fmt3(a.axis),
                        "must be non-zero",
                    ));
                }
                let r = v3(a.start) - v3(a.center);
                let along = axis.normalize().dot(&r);
                let radius = (r - axis.normalize() * along).norm();
                if radius.is_nan() || radius <= 0.0 {
                    return Err(Error::invalid(
                        format!("{af}.start"),
                        fmt3(a.start),
                        "must lie off the axis (radius > 0)",
                    ));
                }
                if along.abs() > 1e-9 * radius {
                    return Err(Error::invalid(
                        format!("{af}.axis"),
                        fmt3(a.axis),
                        format!(
                            "must be perpendicular to start - center (its component along the \
                             axis is {along:e} m, radius {radius:e} m)"
                        ),
                    ));
                }
                let ang = a.angle;
                if !(ang.is_finite() && ang != 0.0 && ang.abs() <= 2.0 * std::f64::consts::PI) {
                    return Err(Error::invalid(
                        format!("{af}.angle"),
                        ang,
                        "must be finite, non-zero and at most 2 pi in size [rad]",
                    ));
                }
                Ok(())
            }
        }
    }

    /// Validate and build the model: nodes, elements, supports, loads, probe nodes.
    pub fn build(&self) -> Result<BuiltRod3> {
        self.check_fields()?;
        let scene = self.resolved();
        let scale = self.length_scale();
        let merge = 1e-9 * scale;
        let mut x: Vec<Vector3<f64>> = Vec::new();
        let mut q: Vec<Option<UnitQuaternion<f64>>> = Vec::new();
        // element-end nodes that joints may merge with
        let mut ends: Vec<usize> = Vec::new();
        let mut elements = Vec::new();
        let mut element_segment = Vec::new();
        let mut element_fractions = Vec::new();
        for (si, s) in scene.segments.iter().enumerate() {
            let p = s.order();
            let xis = node_coordinates(p);
            let w = s.width();
            let samples = s.element_samples(xis);
            let ne = samples.len();
            let mut prev_end: Option<usize> = None;
            for (k, e) in samples.iter().enumerate() {
                let mut node_ids = Vec::with_capacity(p + 1);
                for (j, smp) in e.iter().enumerate() {
                    let id = match j {
                        0 if prev_end.is_some() => prev_end.expect("checked"),
                        0 | 1 => {
                            // a segment's first or last node joins a coincident end node;
                            // the vertices inside a segment are its own
                            let segment_end = (j == 0 && k == 0) || (j == 1 && k + 1 == ne);
                            let found = segment_end
                                .then(|| {
                                    ends.iter()
                                        .copied()
                                        .find(|&n| (x[n] - smp.x).norm() <= merge)
                                })
                                .flatten();
                            match found {
                                Some(n) => n,
                                None => {
                                    x.push(smp.x);
                                    q.push(None);
                                    if segment_end {
                                        ends.push(x.len() - 1);
                                    }
                                    x.len() - 1
                                }
                            }
                        }
                        _ => {
                            x.push(smp.x);
                            q.push(None);
                            x.len() - 1
                        }
                    };
                    node_ids.push(id);
                }
                prev_end = Some(node_ids[1]);
                let qs: Vec<UnitQuaternion<f64>> = e
                    .iter()
                    .map(|smp| section_frame(&smp.t, &w).expect("orientation validated"))
                    .collect();
                for (&id, qq) in node_ids.iter().zip(&qs) {
                    q[id].get_or_insert(*qq);
                }
                let fr: Vec<f64> = e.iter().map(|smp| smp.frac).collect();
                let source = match (s.profile(), &s.section.resultants) {
                    (Some(profile), _) => SectionSource::Profile {
                        profile,
                        material: s.material.expect("validated"),
                        t_range: [fr[0], fr[1]],
                    },
                    (None, Some(r)) => SectionSource::Uniform(*r),
                    (None, None) => unreachable!("validated"),
                };
                let xr: Vec<Vector3<f64>> = node_ids.iter().map(|&i| x[i]).collect();
                // the element's own reference positions: a merged joint node keeps the first
                // segment's position, within the merge tolerance of this one's
                elements.push(Rod3Element::new(node_ids, xr, qs, source)?);
                element_segment.push(si);
                element_fractions.push(fr);
            }
        }
        let reference = Rod3State {
            x: x.clone(),
            q: q.into_iter()
                .map(|q| q.expect("every node is in an element"))
                .collect(),
        };
        let mut model = Rod3Model::new(reference, elements)?;
        let snap = |f: &str, p: [f64; 3], tol: f64| -> Result<usize> {
            let pv = v3(p);
            let (best, d) = x
                .iter()
                .enumerate()
                .map(|(i, xi)| (i, (xi - pv).norm()))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .expect("at least one node");
            if d > tol {
                return Err(Error::invalid(
                    f,
                    fmt3(p),
                    format!(
                        "is {d:e} m from the nearest node (node {best} at [{}, {}, {}]), more \
                         than the tolerance {tol:e} m",
                        x[best].x, x[best].y, x[best].z
                    ),
                ));
            }
            Ok(best)
        };
        let mut probe_nodes = Vec::new();
        for (i, p) in scene.probes.iter().enumerate() {
            probe_nodes.push(snap(
                &format!("probes[{i}].point"),
                p.point,
                p.tolerance.expect("resolved"),
            )?);
        }
        let default_tol = super::DEFAULT_SNAP_TOLERANCE * scale;
        let node_of = |f: &str, at: &Option<String>, point: &Option<[f64; 3]>| -> Result<usize> {
            match (at, point) {
                (Some(a), _) => Ok(probe_nodes[scene
                    .probes
                    .iter()
                    .position(|p| &p.name == a)
                    .expect("validated")]),
                (None, Some(p)) => snap(&format!("{f}.point"), *p, default_tol),
                (None, None) => unreachable!("validated"),
            }
        };
        let mut reactions = Vec::new();
        for (i, s) in scene.supports.iter().enumerate() {
            let f = format!("supports[{i}]");
            let node = node_of(&f, &s.at, &s.point)?;
            let dofs: Vec<usize> = match (s.kind, &s.fix) {
                (Some(Support3Kind::Clamped), _) => (0..6).collect(),
                (Some(Support3Kind::Pinned), _) => (0..3).collect(),
                (None, Some(fix)) => fix.iter().map(|d| d.offset()).collect(),
                (None, None) => unreachable!("validated"),
            };
            let name = s.name.clone().expect("resolved");
            for c in dofs {
                let d = NODE_DOFS * node + c;
                if model.fixed[d] {
                    let other = reactions
                        .iter()
                        .find(|(_, dd)| *dd == d)
                        .map(|(n, _): &(String, usize)| n.clone())
                        .unwrap_or_default();
                    return Err(Error::invalid(
                        format!("{f}.{}", if s.fix.is_some() { "fix" } else { "kind" }),
                        DOF_NAMES[c],
                        format!(
                            "dof {} of node {node} is already fixed by {other}",
                            DOF_NAMES[c]
                        ),
                    ));
                }
                model.fixed[d] = true;
                reactions.push((format!("{name}.{}", DOF_NAMES[c]), d));
            }
        }
        for (i, l) in scene.loads.iter().enumerate() {
            let node = node_of(&format!("loads[{i}]"), &l.at, &l.point)?;
            if let Some(fv) = l.force {
                model.loads.push(Load3::Force {
                    node,
                    force: v3(fv),
                });
            }
            if let Some(m) = l.moment {
                model.loads.push(Load3::Moment {
                    node,
                    moment: v3(m),
                });
            }
            if let Some(m) = l.follower_moment {
                model.loads.push(Load3::FollowerMoment {
                    node,
                    moment: v3(m),
                });
            }
        }
        if scene.analysis.kind == Analysis3Kind::Modal {
            let free = model.fixed.iter().filter(|&&f| !f).count();
            let n = scene.analysis.modes.expect("resolved");
            if n > free {
                return Err(Error::invalid(
                    "analysis.modes",
                    n,
                    format!("the model has {free} free dofs, so at most {free} modes"),
                ));
            }
        }
        Ok(BuiltRod3 {
            scene,
            model,
            probe_nodes,
            element_segment,
            element_fractions,
            reactions,
        })
    }
}

impl BuiltRod3 {
    /// A recorded step at state `s` and load factor `lambda`.
    pub fn record(
        &self,
        step: usize,
        lambda: f64,
        iterations: usize,
        residual: f64,
        s: &Rod3State,
    ) -> Rod3Step {
        let r0 = &self.model.reference;
        let probes = self
            .probe_nodes
            .iter()
            .map(|&n| {
                let u = s.x[n] - r0.x[n];
                let r = (s.q[n] * r0.q[n].inverse()).scaled_axis();
                [u.x, u.y, u.z, r.x, r.y, r.z]
            })
            .collect();
        let (res, _) = self.model.residual(s, lambda, false);
        let reactions = self.reactions.iter().map(|&(_, d)| res[d]).collect();
        Rod3Step {
            step,
            load_factor: lambda,
            iterations,
            residual,
            probes,
            reactions,
            strain_energy: self.model.strain_energy(s),
            state: s.clone(),
        }
    }

    /// Run the analysis.
    pub fn run(&self) -> Result<Rod3History> {
        let a = &self.scene.analysis;
        let mut h = Rod3History {
            kind: a.kind,
            probe_names: self.scene.probes.iter().map(|p| p.name.clone()).collect(),
            reaction_columns: self.reactions.iter().map(|(n, _)| n.clone()).collect(),
            steps: vec![self.record(0, 0.0, 0, 0.0, &self.model.reference)],
            omega: Vec::new(),
            shapes: Vec::new(),
        };
        match a.kind {
            Analysis3Kind::Static => {
                let path = self.model.solve(&a.static_settings())?;
                for (k, st) in path.iter().enumerate() {
                    h.steps.push(self.record(
                        k + 1,
                        st.load_factor,
                        st.iterations,
                        st.residual,
                        &st.state,
                    ));
                }
            }
            Analysis3Kind::Modal => {
                let m = modes(
                    &self.model,
                    &self.model.reference,
                    0.0,
                    a.modes.expect("resolved"),
                )?;
                h.omega = m.omega;
                h.shapes = m.shapes;
            }
        }
        Ok(h)
    }

    /// The section dimensions (thickness along `a2`, width along `a3`, or the diameter) of
    /// element `e` at its node `j` (element node order), for drawing.
    fn drawn_shape(&self, e: usize, j: usize) -> SectionShape {
        let seg = &self.scene.segments[self.element_segment[e]];
        match (seg.profile(), &seg.section.resultants) {
            (Some(p), _) => p.shape_at(self.element_fractions[e][j]),
            (None, Some(r)) => SectionShape::Rectangle {
                width: (12.0 * r.ei2 / r.ea).sqrt(),
                thickness: (12.0 * r.ei3 / r.ea).sqrt(),
            },
            (None, None) => unreachable!("validated"),
        }
    }
}

/// The deformed rod at state `s` drawn by its cross-sections: for every element, the section
/// polygon at each of its nodes (along the element: first end, interior nodes, last end) in the
/// element's current section frame (`a2`, `a3` at the node, [`crate::rod3d::Rod3Element::node_rotations`]),
/// consecutive polygons joined by quadrilaterals, and the two end polygons as caps: a closed tube
/// (circle, [`CIRCLE_VERTICES`] vertices) or box (rectangle) per element.
#[derive(Debug, Clone, PartialEq)]
pub struct SectionSurface {
    /// Surface vertices \[m\].
    pub points: Vec<Vector3<f64>>,
    /// Per vertex: the node it belongs to.
    pub node: Vec<usize>,
    /// Polygons (quadrilaterals and caps) as vertex indices, counter-clockwise about the
    /// outward normal for the side faces.
    pub polygons: Vec<Vec<usize>>,
    /// Per element: its nodes in order along it (the centreline polyline).
    pub centrelines: Vec<Vec<usize>>,
}

/// The section surface of `built` at state `s` ([`SectionSurface`]).
pub fn section_surface(built: &BuiltRod3, s: &Rod3State) -> SectionSurface {
    let mut out = SectionSurface {
        points: Vec::new(),
        node: Vec::new(),
        polygons: Vec::new(),
        centrelines: Vec::new(),
    };
    for (ei, e) in built.model.elements.iter().enumerate() {
        let (xs, qs) = gather(e, s);
        let nn = e.nodes().len();
        // along the element: end 0, interior nodes, end 1
        let along: Vec<usize> = std::iter::once(0)
            .chain(2..nn)
            .chain(std::iter::once(1))
            .collect();
        let mut rings: Vec<Vec<usize>> = Vec::new();
        for &j in &along {
            let r = qs[j].to_rotation_matrix();
            let (a2, a3) = (
                r.matrix().column(1).into_owned(),
                r.matrix().column(2).into_owned(),
            );
            let local: Vec<(f64, f64)> = match built.drawn_shape(ei, j) {
                SectionShape::Rectangle { width, thickness } => {
                    let (h, w) = (0.5 * thickness, 0.5 * width);
                    vec![(-h, -w), (h, -w), (h, w), (-h, w)]
                }
                SectionShape::Circle { diameter } => (0..CIRCLE_VERTICES)
                    .map(|k| {
                        let phi = 2.0 * std::f64::consts::PI * k as f64 / CIRCLE_VERTICES as f64;
                        (0.5 * diameter * phi.cos(), 0.5 * diameter * phi.sin())
                    })
                    .collect(),
            };
            let ring = local
                .iter()
                .map(|&(c2, c3)| {
                    out.points.push(xs[j] + a2 * c2 + a3 * c3);
                    out.node.push(e.nodes()[j]);
                    out.points.len() - 1
                })
                .collect();
            rings.push(ring);
        }
        for w in rings.windows(2) {
            let m = w[0].len();
            for k in 0..m {
                let k1 = (k + 1) % m;
                out.polygons
                    .push(vec![w[0][k], w[0][k1], w[1][k1], w[1][k]]);
            }
        }
        let mut first = rings[0].clone();
        first.reverse();
        out.polygons.push(first);
        out.polygons.push(rings[rings.len() - 1].clone());
        out.centrelines
            .push(along.iter().map(|&j| e.nodes()[j]).collect());
    }
    out
}
