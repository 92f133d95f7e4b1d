//! The scene: what the user asked to simulate, as a serde TOML document, validated.
//!
//! The flow is `TOML -> Scene` ([`Scene::from_toml_str`]: unknown keys and wrong types are errors
//! naming the dotted field path) `-> validated` ([`Scene::validate`]: every rule below, errors name
//! the field, its value and the rule) `-> BuiltScene` ([`Scene::build`]: the mesh, the [`Model`]
//! with exactly the effects asked for, probe and support nodes) `-> History` ([`run`]: the
//! analysis, as data; nothing here writes files or prints).
//!
//! **The scene decides what is simulated.** The elastic rod is always built (a scene is a rod
//! structure). Inertia and Rayleigh damping are built only when `[effects]` asks for them (and only
//! a dynamic analysis may ask); a static or modal scene therefore never builds an [`Inertia`]
//! effect, and a modal analysis takes the consistent mass straight from the rod.
//!
//! A document with a top-level `[continuum]` table is instead a continuum scene (an elastic sphere
//! or cylinder against a rigid flat or an equal body, [`continuum`]); [`SceneDocument`] reads
//! either kind, and refuses rod sections beside `[continuum]`. A document with a top-level
//! `dimension = 3` is a 3-D rod scene ([`rod3d`]: points `[x, y, z]`, oriented sections, six dofs
//! per node).
//!
//! Units are SI throughout: m, rad, N, N m, Pa, kg/m^3, s. The format, field by field, is
//! documented on the types below and in `reproduce/scenes/README.md`.
//!
//! Optional keys: a field of type `Option<_>` may be left out without an attribute (serde's derive
//! reads a missing `Option` field as `None`; the table-driven test in `tests/scene.rs` removes such
//! keys, e.g. `supports[0].at`); any other field that may be left out carries `#[serde(default)]`.
//!
//! [`Model`]: crate::model::Model
//! [`Inertia`]: crate::model::Inertia

mod build;
pub mod continuum;
mod rigid;
pub mod rod3d;
mod run;
mod validate;

pub use build::{BuiltScene, Locator, ReactionColumn, ReleasedLoad};
pub use continuum::{ContinuumScene, SceneDocument};
pub use run::{
    run, run_until, run_with, step_budget, AnalysisKind, Frame, History, HistoryStep, Progress,
    RunFailure, StepBudget,
};

use crate::adhesion::{LineLoadQuadrature, MomentTreatment};
use crate::rod::{Material, SectionProfile, SectionShape};
use crate::solve::{Integrator, NewtonSettings, StaticSettings};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// Default snapping tolerance of probes and point locations, relative to the structure's length
/// scale (bounding-box diagonal of all segment points). Chosen so that a point typed with a few
/// significant digits at a node snaps, while a point between nodes of any reasonable mesh does not.
pub const DEFAULT_SNAP_TOLERANCE: f64 = 1e-6;

/// Default number of equally spaced output frames of a dynamic analysis.
pub const DEFAULT_OUTPUT_COUNT: usize = 50;

/// Default budget of accepted time steps of a dynamic analysis (`analysis.max_steps`), so that a
/// scene whose valid settings would take hours or for ever (an `end_displacement` of 1 m, a tiny
/// `dt_max`, a step that stays cut back near `dt_min`) stops with status `step_budget` instead.
/// The rule: a fixed 100000 steps, about 50 times what the most demanding shipped scene needs
/// (`spatula.toml`: 1258 steps, under 1 ms each, so the budget is under 2 min of spatula steps); a scene
/// that needs more sets `max_steps` (the CLI warns before solving when the end time needs more
/// than the budget at `dt_max`, [`StepBudget`]).
pub const DEFAULT_MAX_STEPS: usize = 100_000;

/// A whole scene (the TOML document's top level).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Short title, non-empty (goes into `summary.json`).
    pub title: String,
    /// Free text: what the scene shows and where its numbers come from.
    #[serde(default)]
    pub description: String,
    /// The rod segments, at least one.
    pub segments: Vec<SegmentSpec>,
    /// Named points of interest, snapped to nodes; their displacements are recorded.
    #[serde(default)]
    pub probes: Vec<ProbeSpec>,
    /// Supports: fixed dofs.
    #[serde(default)]
    pub supports: Vec<SupportSpec>,
    /// Prescribed displacements and rotations (static values or the pull-off velocity ramp).
    #[serde(default)]
    pub prescribed: Vec<PrescribedSpec>,
    /// Dead nodal forces and moments.
    #[serde(default)]
    pub loads: Vec<LoadSpec>,
    /// Which effects beyond the elastic rod are simulated.
    #[serde(default)]
    pub effects: EffectsSpec,
    /// The analysis to run.
    pub analysis: Analysis,
}

/// One rod segment: a polyline meshed into elements (see [`crate::geometry::rod_mesh`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentSpec {
    /// Unique, non-empty name (letters, digits, `_`, `-`).
    pub name: String,
    /// Polyline vertices `[x, y]` \[m\], at least 2, finite, consecutive ones distinct. Segments
    /// whose end points coincide are joined rigidly.
    pub points: Vec<[f64; 2]>,
    /// Number of elements along the whole polyline, at least one per straight piece.
    pub elements: usize,
    /// Element order: 1, 2 or 3 (default 2).
    pub order: Option<usize>,
    /// Isotropic linear-elastic material: `youngs_modulus` \[Pa\] > 0, `poisson_ratio` in (-1, 0.5),
    /// `density` [kg/m^3] > 0.
    pub material: Material,
    /// The cross-section, varying linearly with arc length from `start` to `end`.
    pub section: SectionSpec,
}

/// A cross-section profile.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SectionSpec {
    /// Section at the first point: `{ shape = "rectangle", width, thickness }` or
    /// `{ shape = "circle", diameter }`, dimensions \[m\] > 0 (thickness is in the plane).
    pub start: SectionShape,
    /// Section at the last point, of the same shape kind; default: `start` (uniform).
    pub end: Option<SectionShape>,
}

impl SectionSpec {
    /// The profile, with `end` defaulting to `start`.
    pub fn profile(&self) -> SectionProfile {
        SectionProfile {
            start: self.start,
            end: self.end.unwrap_or(self.start),
        }
    }
}

/// A named point of interest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProbeSpec {
    /// Unique, non-empty name (letters, digits, `_`, `-`); CSV columns are `<name>.u_x` etc.
    pub name: String,
    /// The point `[x, y]` \[m\]; it is snapped to the nearest node.
    pub point: [f64; 2],
    /// Largest allowed distance to the nearest node \[m\] > 0; default
    /// [`DEFAULT_SNAP_TOLERANCE`] times the structure's length scale.
    pub tolerance: Option<f64>,
}

/// A dof of a node.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Component {
    /// Displacement along x \[m\].
    X,
    /// Displacement along y \[m\].
    Y,
    /// Rotation of the cross-section \[rad\].
    Rotation,
}

impl Component {
    /// Offset of the component in a node's dofs.
    pub fn offset(self) -> usize {
        match self {
            Component::X => 0,
            Component::Y => 1,
            Component::Rotation => 2,
        }
    }

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Component::X => "x",
            Component::Y => "y",
            Component::Rotation => "rotation",
        }
    }
}

/// Kinds of support.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SupportKind {
    /// x, y and rotation fixed.
    Clamped,
    /// x and y fixed, rotation free.
    Pinned,
    /// The displacement along `normal` fixed; the other displacement and the rotation free.
    Roller,
}

/// A support: some dofs of one node held at zero.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SupportSpec {
    /// Unique name for the reaction columns (default `support<i>`).
    pub name: Option<String>,
    /// The probe it sits at (give exactly one of `at` and `point`).
    pub at: Option<String>,
    /// The point `[x, y]` \[m\] it sits at, snapped to a node within the default tolerance.
    pub point: Option<[f64; 2]>,
    /// `clamped`, `pinned` or `roller` (give exactly one of `kind` and `fix`).
    pub kind: Option<SupportKind>,
    /// The fixed components, a non-empty list without repeats from `x`, `y`, `rotation`.
    pub fix: Option<Vec<Component>>,
    /// For a roller: the fixed displacement direction, `x` or `y` (default `y`: rolls along x).
    pub normal: Option<Component>,
}

/// A prescribed displacement or rotation of one dof.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PrescribedSpec {
    /// Unique name for the reaction column (default `prescribed<i>`).
    pub name: Option<String>,
    /// The probe it acts at (give exactly one of `at` and `point`).
    pub at: Option<String>,
    /// The point `[x, y]` \[m\] it acts at, snapped to a node within the default tolerance.
    pub point: Option<[f64; 2]>,
    /// Which dof: `x`, `y` or `rotation`.
    pub component: Component,
    /// A static value [m or rad], finite: reached at load factor 1 in statics, applied at once in
    /// dynamics. Give exactly one of `value` and `velocity`.
    pub value: Option<f64>,
    /// The pull-off protocol (paper Sec. 5): the velocity [m/s, or rad/s], finite and non-zero,
    /// reached by a linear ramp; dynamic analyses only.
    pub velocity: Option<f64>,
    /// Ramp duration T_ramp \[s\] >= 0 (with `velocity`; exactly one of `ramp_time`, `ramp_distance`).
    pub ramp_time: Option<f64>,
    /// Ramp distance d \[m\] > 0 giving T_ramp = d / |v| (paper Sec. 5: d = 10 nm for the spatula).
    pub ramp_distance: Option<f64>,
}

/// A dead nodal force and moment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadSpec {
    /// The probe it acts at (give exactly one of `at` and `point`).
    pub at: Option<String>,
    /// The point `[x, y]` \[m\] it acts at, snapped to a node within the default tolerance.
    pub point: Option<[f64; 2]>,
    /// Force `[F_x, F_y]` \[N\], finite (default zero). Statics scale it with the load factor.
    pub force: Option<[f64; 2]>,
    /// Moment [N m], finite (default zero). Force and moment must not both be zero.
    pub moment: Option<f64>,
    /// Dynamic analyses only: the load acts up to this time \[s\] >= 0 and is removed after it
    /// (`until = 0` with a static initial equilibrium releases a pre-loaded structure).
    pub until: Option<f64>,
}

/// The effects beyond the elastic rod.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EffectsSpec {
    /// Inertia with the rod's consistent mass (default false). Required by, and only allowed in, a
    /// dynamic analysis.
    #[serde(default)]
    pub inertia: bool,
    /// Rayleigh damping `C = c_m M + c_s K_el,0` (paper Sec. 4); dynamic analyses with inertia only.
    pub damping: Option<DampingSpec>,
    /// The rod adhesion line load of paper eq. (10-13) against a rigid flat substrate.
    pub adhesion: Option<AdhesionSpec>,
    /// Adhesive friction of the adhesive segments' contact faces against the same substrate
    /// ([`crate::adhesion::friction`]); requires `adhesion`. Not built unless asked for. (Boxed:
    /// it is rarely given, and the scene stays small.)
    pub friction: Option<Box<FrictionSpec>>,
}

/// Adhesive friction on the adhesive segments (those of `effects.adhesion`, against its substrate
/// and with its Hamaker law), see [`crate::adhesion::friction`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionSpec {
    /// The sliding threshold: `{ kind = "shifted_amontons", friction_coefficient }` or
    /// `{ kind = "constant_shear", shear_strength, full_gap, cutoff_gap }`.
    pub threshold: crate::adhesion::friction::SlidingThreshold,
    /// Tangential stick penalty per contact area [Pa/m] > 0.
    pub penalty: f64,
    /// Gauss points per element, 1..=64 (default
    /// [`crate::adhesion::friction::DEFAULT_FRICTION_POINTS`]).
    pub points: Option<usize>,
}

/// Adhesion of some segments to a rigid flat substrate `y = substrate_height` (normal `+e_y`),
/// see [`crate::adhesion`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdhesionSpec {
    /// Names of the adhesive segments, non-empty, without repeats (default: every segment).
    pub segments: Option<Vec<String>>,
    /// Height y_s of the substrate surface \[m\], finite, below every adhesive section.
    pub substrate_height: f64,
    /// Hamaker's constant A_H \[J\] > 0 (default 1e-19 J, paper Sec. 4).
    pub hamaker: Option<f64>,
    /// LJ equilibrium distance r0 \[m\] > 0 (default 0.4 nm, paper Sec. 4).
    pub r0: Option<f64>,
    /// `neglected` (the paper's force-only load, Sec. 4; default) or `consistent` (with the moment
    /// of the energy gradient).
    pub moment: Option<MomentTreatment>,
    /// Elements farther than this from the substrate are skipped \[m\] > 0 (default
    /// [`crate::adhesion::DEFAULT_CUTOFF_R0`] r0).
    pub cutoff: Option<f64>,
    /// `{ gauss = { points } }` or `{ adaptive = { points, gap_ratio, max_subintervals } }`
    /// (default [`crate::adhesion::DEFAULT_QUADRATURE`]).
    pub quadrature: Option<LineLoadQuadrature>,
}

/// Rayleigh damping coefficients, given directly or from a modal damping ratio.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DampingSpec {
    /// Stiffness-proportional coefficient c_s \[s\] >= 0 (with or without `c_m`).
    pub c_s: Option<f64>,
    /// Mass-proportional coefficient c_m [1/s] >= 0 (with or without `c_s`).
    pub c_m: Option<f64>,
    /// Damping ratio zeta in (0, 1) of mode `mode`: c_s = 2 zeta / omega_mode, c_m = 0, with
    /// omega_mode from a modal analysis about the reference state (paper Sec. 5: 5 % of mode 1).
    /// Not together with `c_s`, `c_m`.
    pub ratio: Option<f64>,
    /// The mode (1 = lowest) whose ratio is `ratio`; default 1; only with `ratio`.
    pub mode: Option<usize>,
    /// Leave the adhesion out of that modal analysis (default false): the modes of the structure
    /// alone, as the spatula's declared modal support (`cgcm::spatula::pulloff::ModalSupport::PadFree`);
    /// only with `ratio`.
    pub without_adhesion: Option<bool>,
}

/// The analysis, tagged by `kind`, which must be the table's first key (so that errors inside
/// the table can name their field: the rest of the table is read as the variant's fields).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Analysis {
    /// Quasi-static load stepping of the load factor from 0 to 1: `steps` >= 1 equal steps,
    /// halved on Newton failure down to `min_increment` in (0, 1]; `[analysis.newton]` settings.
    Static(StaticSettings),
    /// Modal analysis.
    Modal(ModalSpec),
    /// Implicit time integration.
    Dynamic(Box<DynamicSpec>),
}

#[derive(Deserialize)]
#[serde(rename_all = "snake_case")]
enum AnalysisTag {
    Static,
    Modal,
    Dynamic,
}

impl<'de> Deserialize<'de> for Analysis {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        d.deserialize_map(AnalysisVisitor)
    }
}

/// Reads `kind` first, then hands the rest of the same map to the variant's own (derived)
/// deserializer: no buffering, so field paths and source spans survive (serde's internally tagged
/// enums buffer the table and lose both).
struct AnalysisVisitor;

impl<'de> serde::de::Visitor<'de> for AnalysisVisitor {
    type Value = Analysis;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a table whose first key is `kind` = \"static\", \"modal\" or \"dynamic\"")
    }

    fn visit_map<A: serde::de::MapAccess<'de>>(
        self,
        mut map: A,
    ) -> std::result::Result<Analysis, A::Error> {
        use serde::de::Error as _;
        let key: Option<String> = map.next_key()?;
        match key.as_deref() {
            Some("kind") => {
                let tag: AnalysisTag = map.next_value()?;
                let rest = serde::de::value::MapAccessDeserializer::new(map);
                Ok(match tag {
                    AnalysisTag::Static => Analysis::Static(StaticSettings::deserialize(rest)?),
                    AnalysisTag::Modal => Analysis::Modal(ModalSpec::deserialize(rest)?),
                    AnalysisTag::Dynamic => {
                        Analysis::Dynamic(Box::new(DynamicSpec::deserialize(rest)?))
                    }
                })
            }
            Some(first) => {
                // `kind` comes later (e.g. a table built programmatically with sorted keys):
                // buffer the table, and carry the inner field path in the message.
                let mut table = toml::Table::new();
                let v: toml::Value = map.next_value()?;
                table.insert(first.to_string(), v);
                while let Some(k) = map.next_key::<String>()? {
                    let v: toml::Value = map.next_value()?;
                    table.insert(k, v);
                }
                let kind = table
                    .remove("kind")
                    .ok_or_else(|| A::Error::missing_field("kind"))?;
                let tag: AnalysisTag = buffered(kind, "kind")?;
                let rest = toml::Value::Table(table);
                Ok(match tag {
                    AnalysisTag::Static => Analysis::Static(buffered(rest, "")?),
                    AnalysisTag::Modal => Analysis::Modal(buffered(rest, "")?),
                    AnalysisTag::Dynamic => Analysis::Dynamic(Box::new(buffered(rest, "")?)),
                })
            }
            None => Err(A::Error::missing_field("kind")),
        }
    }
}

/// Marks a message that carries the field path inside a buffered table: "(at `path`) message".
const AT_PREFIX: &str = "(at `";

fn buffered<T: serde::de::DeserializeOwned, E: serde::de::Error>(
    v: toml::Value,
    prefix: &str,
) -> std::result::Result<T, E> {
    serde_path_to_error::deserialize(v).map_err(|e| {
        let inner = e.path().to_string();
        let path = match (prefix.is_empty(), inner == "." || inner.is_empty()) {
            (true, _) => inner,
            (false, true) => prefix.to_string(),
            (false, false) => format!("{prefix}.{inner}"),
        };
        E::custom(format!(
            "{AT_PREFIX}{path}`) {}",
            e.inner().message().trim()
        ))
    })
}

/// Modal analysis settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModalSpec {
    /// Number of lowest modes, >= 1 (default 5).
    pub modes: Option<usize>,
    /// If given, the modes are about the static equilibrium under the scene's loads and prescribed
    /// values reached with these load-stepping settings; otherwise about the reference state.
    pub equilibrium: Option<StaticSettings>,
}

/// The end of a dynamic run given as a displacement of a driven probe.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EndDisplacement {
    /// A probe at which a `velocity` motion is prescribed (exactly one such motion at its node).
    pub probe: String,
    /// The prescribed displacement at which the run ends \[m\], non-zero, of the velocity's sign.
    pub value: f64,
}

/// Time integration settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DynamicSpec {
    /// `{ kind = "newmark", beta, gamma }` (beta > 0, gamma >= 1/2; default 1/4, 1/2) or
    /// `{ kind = "generalized_alpha", rho_inf }` (rho_inf in [0, 1]).
    pub integrator: Option<Integrator>,
    /// First step size \[s\] > 0.
    pub dt: f64,
    /// Largest step size \[s\] >= `dt` (default `dt`).
    pub dt_max: Option<f64>,
    /// Smallest step size before giving up \[s\], in (0, `dt`] (default `1e-6 dt`).
    pub dt_min: Option<f64>,
    /// Factor >= 1 by which the step grows after a step converged in at most `easy_iterations`
    /// Newton iterations (default 1.5; 1 = constant steps).
    pub growth: Option<f64>,
    /// See `growth` (default 4).
    pub easy_iterations: Option<usize>,
    /// Local error tolerance on displacements \[m\] > 0 (Zienkiewicz-Xie estimate); default none.
    pub displacement_tol: Option<f64>,
    /// Smallest wall clearance (lowest gap / zero-traction gap g0) an accepted step may end at,
    /// in [0, 1) (default 0.5; 0 = only penetration rejects): module docs of
    /// [`crate::solve::dynamics`].
    pub min_wall_clearance: Option<f64>,
    /// Optional energy-creation check, a fraction > 0: a step whose energy balance rises by more
    /// than this fraction of the energy in play is cut back (default none; module docs of
    /// [`crate::solve::dynamics`]).
    pub max_energy_gain: Option<f64>,
    /// Budget of accepted time steps >= 1: the run stops after this many with termination
    /// `step_budget` in the summary (default [`DEFAULT_MAX_STEPS`]).
    pub max_steps: Option<usize>,
    /// End time \[s\] > 0. Give exactly one of `end_time` and `end_displacement`.
    pub end_time: Option<f64>,
    /// End when a driven probe's prescribed displacement reaches a value.
    pub end_displacement: Option<EndDisplacement>,
    /// Number of equally spaced output frames >= 1 (default [`DEFAULT_OUTPUT_COUNT`]); not with
    /// `output_interval`. Steps land exactly on output times.
    pub output_count: Option<usize>,
    /// Time between output frames \[s\] > 0; not with `output_count`.
    pub output_interval: Option<f64>,
    /// Output frames where the `end_displacement` probe's prescribed displacement reaches these
    /// values \[m\] (each finite, non-zero, of the velocity's sign, growing in size, none beyond the
    /// end value); not with `output_count` or `output_interval`. The end is always a frame. The
    /// shipped spatula scene lands on the paper's Fig. 2 displacements, as `figures/fig3` does.
    pub output_displacements: Option<Vec<f64>>,
    /// If given, the run starts from the static equilibrium under the loads and prescribed values
    /// at t = 0, reached with these load-stepping settings; otherwise from the reference state.
    pub equilibrium: Option<StaticSettings>,
    /// Newton settings of each time step.
    #[serde(default)]
    pub newton: NewtonSettings,
}

impl Scene {
    /// Parse a scene. Unknown keys, missing keys and wrong types are [`Error::InvalidInput`] naming
    /// the dotted path of the field (e.g. `segments[0].elements`), the text written there and the
    /// parser's message with the line. Parsing does not validate values: see [`Scene::validate`].
    pub fn from_toml_str(text: &str) -> Result<Scene> {
        parse_toml(text)
    }

    /// The scene with every default filled in explicitly (section ends, orders, tolerances,
    /// support names, integrator and step settings, ...): what was actually run.
    pub fn resolved(&self) -> Scene {
        let mut s = self.clone();
        for seg in &mut s.segments {
            seg.order.get_or_insert(2);
            seg.section.end.get_or_insert(seg.section.start);
        }
        let scale = self.length_scale();
        for p in &mut s.probes {
            p.tolerance.get_or_insert(DEFAULT_SNAP_TOLERANCE * scale);
        }
        for (i, sp) in s.supports.iter_mut().enumerate() {
            sp.name.get_or_insert_with(|| format!("support{i}"));
            if sp.kind == Some(SupportKind::Roller) {
                sp.normal.get_or_insert(Component::Y);
            }
        }
        for (i, p) in s.prescribed.iter_mut().enumerate() {
            p.name.get_or_insert_with(|| format!("prescribed{i}"));
        }
        for l in &mut s.loads {
            l.force.get_or_insert([0.0, 0.0]);
            l.moment.get_or_insert(0.0);
        }
        if let Some(a) = &mut s.effects.adhesion {
            let law = crate::potential::HamakerLaw::PAPER;
            a.segments
                .get_or_insert_with(|| self.segments.iter().map(|s| s.name.clone()).collect());
            a.hamaker.get_or_insert(law.hamaker);
            let r0 = *a.r0.get_or_insert(law.r0);
            a.moment.get_or_insert(MomentTreatment::Neglected);
            a.cutoff
                .get_or_insert(crate::adhesion::DEFAULT_CUTOFF_R0 * r0);
            a.quadrature
                .get_or_insert(crate::adhesion::DEFAULT_QUADRATURE);
        }
        if let Some(d) = &mut s.effects.damping {
            if d.ratio.is_some() {
                d.mode.get_or_insert(1);
            }
        }
        match &mut s.analysis {
            Analysis::Static(_) => {}
            Analysis::Modal(m) => {
                m.modes.get_or_insert(5);
            }
            Analysis::Dynamic(d) => {
                d.integrator.get_or_insert_with(Integrator::default);
                d.dt_max.get_or_insert(d.dt);
                d.dt_min.get_or_insert(1e-6 * d.dt);
                d.growth.get_or_insert(1.5);
                d.easy_iterations.get_or_insert(4);
                d.max_steps.get_or_insert(DEFAULT_MAX_STEPS);
                d.min_wall_clearance
                    .get_or_insert(crate::solve::dynamics::DEFAULT_MIN_WALL_CLEARANCE);
                if d.output_interval.is_none() && d.output_displacements.is_none() {
                    d.output_count.get_or_insert(DEFAULT_OUTPUT_COUNT);
                }
            }
        }
        s
    }

    /// [`Scene::resolved`] as TOML, for figure folders and run directories.
    pub fn resolved_toml(&self) -> Result<String> {
        toml::to_string(&self.resolved())
            .map_err(|e| Error::invalid("(scene)", "(resolved)", format!("cannot serialise: {e}")))
    }

    /// Bounding-box diagonal of all segment points \[m\] (at least 1e-300 so tolerances stay
    /// positive); non-finite points are skipped (validation reports them).
    pub fn length_scale(&self) -> f64 {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in self.segments.iter().flat_map(|s| &s.points) {
            if p[0].is_finite() && p[1].is_finite() {
                for c in 0..2 {
                    lo[c] = lo[c].min(p[c]);
                    hi[c] = hi[c].max(p[c]);
                }
            }
        }
        let d = ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2)).sqrt();
        if d.is_finite() {
            d.max(1e-300)
        } else {
            1e-300
        }
    }

    /// A short name of the analysis kind: `static`, `modal` or `dynamic`.
    pub fn analysis_kind(&self) -> AnalysisKind {
        match self.analysis {
            Analysis::Static(_) => AnalysisKind::Static,
            Analysis::Modal(_) => AnalysisKind::Modal,
            Analysis::Dynamic(_) => AnalysisKind::Dynamic,
        }
    }
}

/// Parse a TOML document into `T` with the error mapping of [`Scene::from_toml_str`] (dotted
/// field path, the text written there, the parser's message with the line).
pub(crate) fn parse_toml<T: serde::de::DeserializeOwned>(text: &str) -> Result<T> {
    let de = toml::Deserializer::new(text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let (value, line) = match inner.span() {
            Some(span) => {
                let written = text.get(span.clone()).unwrap_or("").trim();
                let line = text[..span.start.min(text.len())].matches('\n').count() + 1;
                (written.to_string(), Some(line))
            }
            None => (String::new(), None),
        };
        let mut message = inner.message().trim().to_string();
        let mut path = path;
        if let Some(rest) = message.strip_prefix(AT_PREFIX) {
            if let Some((sub, msg)) = rest.split_once("`) ") {
                if !sub.is_empty() && sub != "." {
                    path = format!("{path}.{sub}");
                }
                message = msg.to_string();
            }
        }
        // Inside a buffered (internally tagged) table the path ends at the table: the
        // message still names an unknown key.
        let unknown = message
            .strip_prefix("unknown field `")
            .and_then(|m| m.split_once('`'))
            .map(|(k, _)| k.to_string());
        let mut value = value;
        if let Some(k) = &unknown {
            if !(path == *k || path.ends_with(&format!(".{k}"))) {
                path = if path == "." || path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
            }
            value = k.clone();
        }
        let top = path == "." || path.is_empty();
        // A missing field is named by the message, not the path (which ends at its table).
        let missing = message
            .strip_prefix("missing field `")
            .and_then(|m| m.strip_suffix('`'))
            .map(str::to_string);
        let field = match (&missing, top) {
            (Some(m), true) => m.clone(),
            (Some(m), false) => format!("{path}.{m}"),
            (None, true) => "(scene)".to_string(),
            (None, false) => path,
        };
        let value = if missing.is_some() {
            String::new()
        } else {
            value
        };
        let rule = match line {
            Some(l) => format!("{message} (line {l})"),
            None => message,
        };
        let value = if value.is_empty() {
            "(missing)".into()
        } else {
            shorten(&value)
        };
        Error::invalid(field, value, rule)
    })
}

fn shorten(s: &str) -> String {
    const MAX: usize = 60;
    if let Some((first, _)) = s.split_once('\n') {
        return format!("{} ...", shorten(first.trim()));
    }
    if s.chars().count() <= MAX {
        s.to_string()
    } else {
        let head: String = s.chars().take(MAX).collect();
        format!("{head}...")
    }
}
