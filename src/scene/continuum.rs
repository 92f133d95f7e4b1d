//! Continuum scenes: an elastic sphere (axisymmetric) or cylinder (plane strain, per metre of
//! length) against a rigid flat or an equal deformable body, pushed then pulled under displacement
//! control of its far side: the TOML form of [`crate::continuum::scenario::SphereOnFlat`] and
//! [`crate::continuum::scenario::SpherePair`].
//!
//! A continuum scene is a document with `title`, `description` and a `[continuum]` table; the rod
//! sections (`segments`, `probes`, `supports`, `prescribed`, `loads`, `effects`, `analysis`) are
//! not allowed beside it ([`SceneDocument::from_toml_str`] says so). Fields, units and defaults are
//! documented on [`ContinuumSpec`] and in `reproduce/scenes/README.md`.
//!
//! The run ([`ContinuumScene::run`]) is the protocol of the `jkr` command
//! (`reproduce/src/continuum.rs`): the initial contact at zero grip displacement by continuation
//! in the Hamaker constant ([`SphereOnFlat::initial_contact`]; for the pair the same loop on the
//! pair model), then [`follow_displacement`] through the targets `0, -push/np, ..., -push`, then
//! up by `step` to `pull`, ending early at a limit point (the jump off contact). Newton settings:
//! 30 iterations, relative tolerance 1e-8, force floor 1e-9 of `pi R w`, largest increment
//! `r0 / 8` (0.05 nm at the paper's r0, as the jkr command); smallest path step `step / 50`.
//!
//! Reported load: the pull force `P` on the grip, positive tensile (pulling the body off). The
//! plane-strain mesh is the half `x >= 0`, so the cylinder's `P` is twice the half model's reaction
//! (per metre of length); the axisymmetric reaction is already the total. The contact radius is
//! the surface position where the gap crosses the gap of the largest adhesive traction (Greenwood
//! 1997, as the jkr command); for the pair the gap of the upper surface to the symmetry plane is
//! half the distance between the bodies, so the crossing is at half that gap.
//!
//! Theory (the summary): for the pair, small-strain contact theory replaces the two equal bodies by
//! one of radius `R / 2` and contact modulus `E* / 2` on a rigid flat (`1/R = 1/R1 + 1/R2`,
//! `1/E* = 1/E1* + 1/E2*`); the sphere's pull-off is compared as `P / (pi R_eff w)` with JKR
//! (1.5), DMT (2) and Maugis-Dugdale at `lambda` ([`theory::maugis_pulloff`]); the cylinder's is
//! divided by Barquins' line-contact JKR pull-off per length ([`theory::cylinder_jkr_pulloff`]; no
//! DMT or Maugis-Dugdale cylinder is implemented in [`theory`]).

use crate::continuum::path::{follow_displacement, PathEnd, PathSettings};
use crate::continuum::scenario::{Formulation, SphereModel, SphereOnFlat, SpherePair};
use crate::continuum::solid::Analysis;
use crate::continuum::{theory, NeoHookean, SurfaceDensity};
use crate::error::{require_non_negative, require_positive};
use crate::potential::HamakerLaw;
use crate::solve::NewtonSettings;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// The keys of a rod scene that a continuum scene may not have.
pub const ROD_SECTIONS: &[&str] = &[
    "segments",
    "probes",
    "supports",
    "prescribed",
    "loads",
    "effects",
    "analysis",
];

/// Default fractions of the Hamaker constant of the initial-contact continuation (the jkr
/// command's: from the DMT-like 1 % up in steps of at most 1.6x).
pub const DEFAULT_CONTINUATION: [f64; 12] = [
    0.01, 0.016, 0.025, 0.04, 0.065, 0.1, 0.16, 0.25, 0.4, 0.6, 0.8, 1.0,
];

/// Default adhesion cutoff in units of r0: 12.5 r0 = 5 nm at the paper's r0 (the jkr command's).
pub const DEFAULT_CUTOFF_R0: f64 = 12.5;

/// Largest mesh a continuum scene may ask for (elements of the body, estimated by
/// [`estimated_elements`]): a guard against a typo building a mesh that does not fit in memory.
pub const MAX_ELEMENTS: f64 = 2e5;

/// Largest number of path targets (push plus pull) of a continuum scene.
pub const MAX_PATH_STEPS: f64 = 1e5;

/// Elements of the cap mesh, estimated from the fine elements `n_fine = fine_extent / h`, the arc
/// `psi_max R / h` and the depth `D / h` in units of the fine size `h`: along each direction the
/// uniform part plus the geometric part with ratio `g`, whose count for a length `L` (in units of
/// `h`) is `ln(1 + L (g - 1)) / ln g` (`L` when `g = 1`).
pub fn estimated_elements(n_fine: f64, arc: f64, depth: f64, growth: f64) -> f64 {
    let graded = |l: f64| {
        let l = l.max(0.0);
        if growth > 1.0 + 1e-12 {
            (1.0 + l * (growth - 1.0)).ln() / growth.ln()
        } else {
            l
        }
    };
    (n_fine.ceil() + graded(arc - n_fine.ceil()) + 1.0) * (4.0 + graded(depth - 4.0) + 1.0)
}

/// A scene file: a rod scene or a continuum scene.
#[derive(Debug, Clone, PartialEq)]
pub enum SceneDocument {
    /// Rod structures (`[[segments]]` ...).
    Rod(super::Scene),
    /// A continuum body (`[continuum]`).
    Continuum(ContinuumScene),
    /// 3-D rods (`dimension = 3`, [`super::rod3d`]).
    Rod3d(super::rod3d::Rod3Scene),
}

impl SceneDocument {
    /// Parse any kind: a document with a top-level `dimension` key is a 3-D rod scene
    /// ([`super::rod3d::Rod3Scene`], which checks `dimension = 3`); one with a top-level
    /// `continuum` key is a continuum scene (and may not have any of [`ROD_SECTIONS`]); any other
    /// is a planar rod scene ([`super::Scene`]).
    pub fn from_toml_str(text: &str) -> Result<SceneDocument> {
        // A document that is not TOML at all: the rod parser reports it with its line.
        let Ok(table) = toml::from_str::<toml::Table>(text) else {
            return super::Scene::from_toml_str(text).map(SceneDocument::Rod);
        };
        if table.contains_key("dimension") {
            if table.contains_key("continuum") {
                return Err(Error::invalid(
                    "continuum",
                    "(given)",
                    "a 3-D rod scene (with `dimension`) has no [continuum] table",
                ));
            }
            return super::rod3d::Rod3Scene::from_toml_str(text).map(SceneDocument::Rod3d);
        }
        if !table.contains_key("continuum") {
            return super::Scene::from_toml_str(text).map(SceneDocument::Rod);
        }
        if let Some(k) = ROD_SECTIONS.iter().find(|k| table.contains_key(**k)) {
            return Err(Error::invalid(
                *k,
                "(given)",
                "a scene with a [continuum] table has no rod sections (segments, probes, \
                 supports, prescribed, loads, effects, analysis): they are mutually exclusive",
            ));
        }
        super::parse_toml::<ContinuumScene>(text).map(SceneDocument::Continuum)
    }

    /// Title of either kind.
    pub fn title(&self) -> &str {
        match self {
            SceneDocument::Rod(s) => &s.title,
            SceneDocument::Continuum(c) => &c.title,
            SceneDocument::Rod3d(r) => &r.title,
        }
    }
}

/// A continuum scene (the TOML document's top level).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContinuumScene {
    /// Short title, non-empty.
    pub title: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// The body, its neighbour, the law and the path.
    pub continuum: ContinuumSpec,
}

/// Sphere (axisymmetric analysis) or cylinder (plane strain, per metre of length).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Shape {
    /// Axisymmetric about the y axis.
    Sphere,
    /// Plane strain, unit out-of-plane length.
    Cylinder,
}

/// What the body adheres to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Neighbour {
    /// A rigid flat `y = 0`.
    RigidFlat,
    /// A second, equal deformable body (mirror image), body-force adhesion against its current
    /// surface ([`SpherePair`]).
    EqualBody,
}

/// The CGCM formulation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FormulationKind {
    /// Body force over the contact layers (paper eq. 3, 5).
    BodyForce,
    /// Surface traction (paper eq. 4, 7) with `density`.
    Surface,
}

/// The `[continuum]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContinuumSpec {
    /// `sphere` (axisymmetric) or `cylinder` (plane strain, per metre).
    pub shape: Shape,
    /// Radius R \[m\] > 0.
    pub radius: f64,
    /// Young's modulus \[Pa\] > 0 (neo-Hookean with the small-strain E, nu).
    pub young: f64,
    /// Poisson's ratio in (-1, 0.5).
    pub poisson: f64,
    /// Element order: 1 (Q4, default) or 2 (Q9).
    pub order: Option<usize>,
    /// Element size h in the fine contact zone \[m\] > 0.
    pub mesh_size: f64,
    /// Arc length of the fine zone \[m\], >= mesh_size, below `psi_max R` (default: the jkr
    /// command's `max(1.5 a0, sqrt(4 R nm))`, `a0` the JKR zero-load contact radius).
    pub fine_extent: Option<f64>,
    /// Cap thickness D \[m\]: > 4 mesh_size (four fine layers), < R.
    pub depth: f64,
    /// Polar extent of the cap \[rad\] in (0, pi/2] (default 1).
    pub psi_max: Option<f64>,
    /// Growth ratio of the element sizes outside the fine zone, in [1, 3] (default 1.2).
    pub growth: Option<f64>,
    /// `rigid_flat` (default) or `equal_body`.
    pub neighbour: Option<Neighbour>,
    /// `body_force` (default) or `surface`; `equal_body` takes `body_force` only.
    pub formulation: Option<FormulationKind>,
    /// Surface density `projected` (default) or `full`; only with `surface`.
    pub density: Option<SurfaceDensity>,
    /// Hamaker's constant A_H \[J\] > 0 (default 1e-19 J, paper Sec. 4).
    pub hamaker: Option<f64>,
    /// LJ equilibrium distance r0 \[m\] > 0 (default 0.4 nm, paper Sec. 4).
    pub r0: Option<f64>,
    /// Adhesion cutoff \[m\], above the zero-traction gap (default 12.5 r0).
    pub cutoff: Option<f64>,
    /// Gauss points per direction of the adhesion quadrature, 1..=64 (default 8).
    pub gauss: Option<usize>,
    /// Reference pairing distance of the pair's projection search \[m\] >= cutoff; only with
    /// `equal_body` (default: the cutoff).
    pub pairing_radius: Option<f64>,
    /// Fractions of A_H of the initial-contact continuation: positive, ascending, ending at 1
    /// (default [`DEFAULT_CONTINUATION`]).
    pub continuation: Option<Vec<f64>>,
    /// The displacement path.
    pub path: PathSpec,
}

/// The displacement path of the grip.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathSpec {
    /// How far the grip is pushed toward the neighbour first \[m\] >= 0.
    pub push: f64,
    /// Where the pull ends (grip displacement away from the neighbour) \[m\] > 0.
    pub pull: f64,
    /// Displacement step \[m\] > 0, at most push + pull.
    pub step: f64,
}

/// One converged point of the path.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ContinuumPoint {
    /// Grip displacement, positive away from the neighbour \[m\].
    pub delta: f64,
    /// Pull force P on the grip, positive tensile \[N\] (sphere) or [N/m] (cylinder).
    pub pull: f64,
    /// Contact radius (half-width for the cylinder) \[m\].
    pub contact_radius: f64,
}

/// The theory the pull-off is compared with.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TheoryComparison {
    /// Radius of the equivalent body on a rigid flat \[m\] (R, or R/2 for the pair).
    pub effective_radius: f64,
    /// Its contact modulus \[Pa\] (E*, or E*/2 for the pair).
    pub effective_modulus: f64,
    /// Work of adhesion w of the law [J/m^2].
    pub work_of_adhesion: f64,
    /// Tabor parameter.
    pub tabor: f64,
    /// Maugis lambda.
    pub lambda: f64,
    /// What the pull-off is divided by: `pi R_eff w` (sphere) or Barquins' line-contact JKR
    /// pull-off per length (cylinder).
    pub normalisation: &'static str,
    /// Measured pull-off over the normalisation.
    pub normalised_pulloff: f64,
    /// JKR in the same normalisation: 1.5 (sphere), 1 (cylinder).
    pub jkr: f64,
    /// DMT 2 (sphere only).
    pub dmt: Option<f64>,
    /// Maugis-Dugdale at lambda (sphere only).
    pub maugis_dugdale: Option<f64>,
}

/// The result of a continuum run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContinuumRun {
    /// The path, loading then unloading.
    pub points: Vec<ContinuumPoint>,
    /// Largest pull force on the path \[N\] or [N/m].
    pub pulloff: f64,
    /// Whether the path ended at a limit point (jump-off) rather than at `path.pull`.
    pub limit_point: bool,
    /// Degrees of freedom.
    pub dofs: usize,
    /// Newton iterations of the path (after the initial contact).
    pub iterations: usize,
    /// Rejected path steps.
    pub rejected: usize,
    /// The comparison with contact theory.
    pub theory: TheoryComparison,
}

impl ContinuumSpec {
    fn law(&self) -> HamakerLaw {
        HamakerLaw {
            hamaker: self.hamaker.unwrap_or(HamakerLaw::PAPER.hamaker),
            r0: self.r0.unwrap_or(HamakerLaw::PAPER.r0),
        }
    }

    fn contact_modulus(&self) -> f64 {
        self.young / (1.0 - self.poisson * self.poisson)
    }

    /// JKR zero-load contact radius (half-width for the cylinder) of the body on a rigid flat [m].
    fn jkr_contact_radius(&self) -> f64 {
        let w = self.law().work_of_adhesion();
        let (r, es) = (self.radius, self.contact_modulus());
        match self.shape {
            Shape::Cylinder => (32.0 * r * r * w / (std::f64::consts::PI * es)).cbrt(),
            Shape::Sphere => (9.0 * std::f64::consts::PI * w * r * r / (2.0 * es)).cbrt(),
        }
    }
}

impl ContinuumScene {
    /// The scene with every default filled in.
    pub fn resolved(&self) -> ContinuumScene {
        let mut s = self.clone();
        let c = &mut s.continuum;
        let law = self.continuum.law();
        c.order.get_or_insert(1);
        let fe = (1.5 * self.continuum.jkr_contact_radius()).max((4e-9 * c.radius).sqrt());
        c.fine_extent.get_or_insert(fe);
        c.psi_max.get_or_insert(1.0);
        c.growth.get_or_insert(1.2);
        let nb = *c.neighbour.get_or_insert(Neighbour::RigidFlat);
        let f = *c.formulation.get_or_insert(FormulationKind::BodyForce);
        if f == FormulationKind::Surface {
            c.density.get_or_insert(SurfaceDensity::Projected);
        }
        c.hamaker.get_or_insert(law.hamaker);
        c.r0.get_or_insert(law.r0);
        let cutoff = *c.cutoff.get_or_insert(DEFAULT_CUTOFF_R0 * law.r0);
        c.gauss.get_or_insert(8);
        if nb == Neighbour::EqualBody {
            c.pairing_radius.get_or_insert(cutoff);
        }
        c.continuation
            .get_or_insert_with(|| DEFAULT_CONTINUATION.to_vec());
        s
    }

    /// [`ContinuumScene::resolved`] as TOML.
    pub fn resolved_toml(&self) -> Result<String> {
        toml::to_string(&self.resolved())
            .map_err(|e| Error::invalid("(scene)", "(resolved)", format!("cannot serialise: {e}")))
    }

    /// Check every field: errors name the field, its value and the rule.
    pub fn validate(&self) -> Result<()> {
        if self.title.trim().is_empty() {
            return Err(Error::invalid(
                "title",
                format!("{:?}", self.title.trim()),
                "must not be empty",
            ));
        }
        let c = &self.continuum;
        let f = |k: &str| format!("continuum.{k}");
        require_positive(&f("radius"), c.radius, "m")?;
        require_positive(&f("young"), c.young, "Pa")?;
        if !(c.poisson.is_finite() && c.poisson > -1.0 && c.poisson < 0.5) {
            return Err(Error::invalid(
                f("poisson"),
                c.poisson,
                "must lie in (-1, 0.5)",
            ));
        }
        if let Some(o) = c.order {
            if o != 1 && o != 2 {
                return Err(Error::invalid(f("order"), o, "must be 1 (Q4) or 2 (Q9)"));
            }
        }
        if let Some(a) = c.hamaker {
            require_positive(&f("hamaker"), a, "J")?;
        }
        if let Some(r0) = c.r0 {
            require_positive(&f("r0"), r0, "m")?;
        }
        require_positive(&f("mesh_size"), c.mesh_size, "m")?;
        if let Some(p) = c.psi_max {
            if !(p.is_finite() && p > 0.0 && p <= std::f64::consts::FRAC_PI_2) {
                return Err(Error::invalid(
                    f("psi_max"),
                    p,
                    "must lie in (0, pi/2] [rad]",
                ));
            }
        }
        let r = self.resolved();
        let rc = &r.continuum;
        let psi_max = rc.psi_max.expect("resolved");
        if let Some(fe) = c.fine_extent {
            require_positive(&f("fine_extent"), fe, "m")?;
        }
        let fe = rc.fine_extent.expect("resolved");
        // a default fine extent (computed from R, E*, w) that breaks a rule says so
        let default = if c.fine_extent.is_none() {
            " (this is the default max(1.5 a0, sqrt(4 R nm)); give fine_extent)"
        } else {
            ""
        };
        if fe < c.mesh_size {
            return Err(Error::invalid(
                f("fine_extent"),
                fe,
                format!("must be at least mesh_size ({:e} m){default}", c.mesh_size),
            ));
        }
        if fe >= psi_max * c.radius {
            return Err(Error::invalid(
                f("fine_extent"),
                fe,
                format!(
                    "must be below the cap's arc psi_max R ({:e} m){default}",
                    psi_max * c.radius
                ),
            ));
        }
        require_positive(&f("depth"), c.depth, "m")?;
        if c.depth <= 4.0 * c.mesh_size || c.depth >= c.radius {
            return Err(Error::invalid(
                f("depth"),
                c.depth,
                format!(
                    "must exceed 4 mesh_size ({:e} m: four fine layers) and be below the radius \
                     ({:e} m)",
                    4.0 * c.mesh_size,
                    c.radius
                ),
            ));
        }
        if let Some(g) = c.growth {
            if !(g.is_finite() && (1.0..=3.0).contains(&g)) {
                return Err(Error::invalid(f("growth"), g, "must lie in [1, 3]"));
            }
        }
        let growth = rc.growth.expect("resolved");
        let elements = estimated_elements(
            fe / c.mesh_size,
            psi_max * c.radius / c.mesh_size,
            c.depth / c.mesh_size,
            growth,
        );
        if elements > MAX_ELEMENTS {
            return Err(Error::invalid(
                f("mesh_size"),
                c.mesh_size,
                format!(
                    "the mesh would have about {elements:.3e} elements; at most {MAX_ELEMENTS:e} \
                     (coarsen the mesh, shorten fine_extent, or raise growth)"
                ),
            ));
        }
        let nb = rc.neighbour.expect("resolved");
        let form = rc.formulation.expect("resolved");
        if let Some(d) = c.density {
            if form != FormulationKind::Surface {
                return Err(Error::invalid(
                    f("density"),
                    format!("{d:?}").to_lowercase(),
                    "only the `surface` formulation has a density",
                ));
            }
        }
        if nb == Neighbour::EqualBody && form != FormulationKind::BodyForce {
            return Err(Error::invalid(
                f("formulation"),
                "surface",
                "the `equal_body` neighbour takes `body_force` only (the pair's adhesion is \
                 the body force against the other body's current surface)",
            ));
        }
        let law = c.law();
        let cutoff = rc.cutoff.expect("resolved");
        if let Some(co) = c.cutoff {
            require_positive(&f("cutoff"), co, "m")?;
            let g0 = law.zero_traction_gap();
            if co <= g0 {
                return Err(Error::invalid(
                    f("cutoff"),
                    co,
                    format!("must exceed the zero-traction gap g0 = {g0:e} m of the law"),
                ));
            }
        }
        if let Some(g) = c.gauss {
            if !(1..=64).contains(&g) {
                return Err(Error::invalid(f("gauss"), g, "must be in 1..=64"));
            }
        }
        if let Some(pr) = c.pairing_radius {
            if nb != Neighbour::EqualBody {
                return Err(Error::invalid(
                    f("pairing_radius"),
                    pr,
                    "only the `equal_body` neighbour has a pairing radius",
                ));
            }
            if !(pr.is_finite() && pr >= cutoff) {
                return Err(Error::invalid(
                    f("pairing_radius"),
                    pr,
                    format!("must be finite and at least the cutoff ({cutoff:e} m)"),
                ));
            }
        }
        if let Some(fr) = &c.continuation {
            for (k, &x) in fr.iter().enumerate() {
                require_positive(&format!("continuum.continuation[{k}]"), x, "")?;
            }
            if fr.last() != Some(&1.0) || fr.windows(2).any(|w| w[1] <= w[0]) {
                return Err(Error::invalid(
                    f("continuation"),
                    format!("{fr:?}"),
                    "must ascend and end at 1",
                ));
            }
        }
        let p = &c.path;
        require_non_negative("continuum.path.push", p.push, "m")?;
        require_positive("continuum.path.pull", p.pull, "m")?;
        require_positive("continuum.path.step", p.step, "m")?;
        let steps = (p.push + p.pull) / p.step;
        if steps > MAX_PATH_STEPS {
            return Err(Error::invalid(
                "continuum.path.step",
                p.step,
                format!("gives {steps:.3e} path steps; at most {MAX_PATH_STEPS:e}"),
            ));
        }
        if p.step > p.push + p.pull {
            return Err(Error::invalid(
                "continuum.path.step",
                p.step,
                format!("must be at most push + pull ({:e} m)", p.push + p.pull),
            ));
        }
        Ok(())
    }

    /// The library scene of the body (validates first). For the `equal_body` neighbour this is
    /// each body's parameters ([`SpherePair::sphere`]).
    pub fn sphere_on_flat(&self) -> Result<SphereOnFlat> {
        self.validate()?;
        let r = self.resolved();
        let c = &r.continuum;
        let analysis = match c.shape {
            Shape::Sphere => Analysis::Axisymmetric,
            Shape::Cylinder => Analysis::PlaneStrain { thickness: 1.0 },
        };
        let formulation = match c.formulation.expect("resolved") {
            FormulationKind::BodyForce => Formulation::BodyForce,
            FormulationKind::Surface => Formulation::Surface(c.density.expect("resolved")),
        };
        Ok(SphereOnFlat {
            radius: c.radius,
            material: NeoHookean::from_young_poisson(c.young, c.poisson),
            law: c.law(),
            analysis,
            formulation,
            order: c.order.expect("resolved"),
            fine_extent: c.fine_extent.expect("resolved"),
            fine_size: c.mesh_size,
            depth: c.depth,
            psi_max: c.psi_max.expect("resolved"),
            growth: c.growth.expect("resolved"),
            cutoff: c.cutoff.expect("resolved"),
            gauss: c.gauss.expect("resolved"),
        })
    }

    fn neighbour(&self) -> Neighbour {
        self.continuum.neighbour.unwrap_or(Neighbour::RigidFlat)
    }

    /// Build the model (validates first): the body on the flat or the pair.
    pub fn build(&self) -> Result<SphereModel> {
        let sp = self.sphere_on_flat()?;
        self.build_with(&sp)
    }

    fn build_with(&self, sp: &SphereOnFlat) -> Result<SphereModel> {
        match self.neighbour() {
            Neighbour::RigidFlat => sp.build(),
            Neighbour::EqualBody => SpherePair {
                sphere: *sp,
                pairing_radius: self.resolved().continuum.pairing_radius.expect("resolved"),
            }
            .build(),
        }
    }

    /// The path settings of the run (module docs).
    pub fn path_settings(&self) -> Result<PathSettings> {
        let sp = self.sphere_on_flat()?;
        Ok(PathSettings {
            newton: NewtonSettings {
                max_iterations: 30,
                rel_tol: 1e-8,
                force_floor: 1e-9 * std::f64::consts::PI * sp.radius * sp.law.work_of_adhesion(),
                max_increment: Some(0.125 * sp.law.r0),
                ..NewtonSettings::default()
            },
            min_step: 0.02 * self.continuum.path.step,
        })
    }

    /// The grip targets: 0, the push in equal steps of at most `step`, the pull likewise.
    pub fn targets(&self) -> Vec<f64> {
        let p = &self.continuum.path;
        let mut targets = vec![0.0];
        let np = (p.push / p.step).ceil() as usize;
        for k in 1..=np {
            targets.push(-p.push * k as f64 / np as f64);
        }
        let nu = ((p.pull + p.push) / p.step).ceil() as usize;
        for k in 1..=nu {
            targets.push(-p.push + (p.pull + p.push) * k as f64 / nu as f64);
        }
        targets
    }

    /// Run the scene (module docs).
    pub fn run(&self) -> Result<ContinuumRun> {
        let sp = self.sphere_on_flat()?;
        let settings = self.path_settings()?;
        let fractions = self.resolved().continuum.continuation.expect("resolved");
        let sm = self.build_with(&sp)?;
        let u0 = match self.neighbour() {
            Neighbour::RigidFlat => sp.initial_contact(&fractions, &settings)?,
            Neighbour::EqualBody => {
                // the loop of SphereOnFlat::initial_contact on the pair model
                let mut u: Option<Vec<f64>> = None;
                for &fr in &fractions {
                    let mut s = sp;
                    s.law.hamaker *= fr;
                    let m = self.build_with(&s)?;
                    let start = u.take().unwrap_or_else(|| vec![0.0; m.model.n_dofs()]);
                    let path = follow_displacement(&m.model, &start, &m.driven, &[0.0], &settings)?;
                    match (path.end, path.points.last()) {
                        (PathEnd::Completed, Some(p)) => u = Some(p.u.clone()),
                        _ => {
                            return Err(Error::invalid(
                                "continuum.continuation",
                                fr,
                                "no equilibrium at zero grip displacement at this adhesion \
                                 fraction (refine the fractions)",
                            ))
                        }
                    }
                }
                u.expect("fractions end at 1")
            }
        };
        let path = follow_displacement(&sm.model, &u0, &sm.driven, &self.targets(), &settings)?;
        let law = sp.law;
        let pair = self.neighbour() == Neighbour::EqualBody;
        let edge_gap = if pair { 0.5 } else { 1.0 } * law.max_adhesive_traction_gap();
        let factor = match self.continuum.shape {
            Shape::Cylinder => 2.0,
            Shape::Sphere => 1.0,
        };
        let points: Vec<ContinuumPoint> = path
            .points
            .iter()
            .map(|p| ContinuumPoint {
                delta: p.delta,
                pull: factor * p.reaction,
                contact_radius: sm.contact_radius(&p.u, edge_gap),
            })
            .collect();
        let pulloff = points
            .iter()
            .map(|p| p.pull)
            .fold(f64::NEG_INFINITY, f64::max);
        let w = law.work_of_adhesion();
        let scale = if pair { 0.5 } else { 1.0 };
        let (re, es) = (scale * sp.radius, scale * self.continuum.contact_modulus());
        let lambda = theory::maugis_lambda(re, w, es, -law.max_adhesive_traction());
        // the sphere's pull-off scale pi R w [N]; the cylinder's per-length JKR pull-off [N/m]
        let (norm, normalisation, jkr, dmt, md) = match self.continuum.shape {
            Shape::Sphere => (
                std::f64::consts::PI * w * re,
                "P / (pi R_eff w)",
                1.5,
                Some(2.0),
                Some(theory::maugis_pulloff(lambda)),
            ),
            Shape::Cylinder => (
                theory::cylinder_jkr_pulloff(re, w, es),
                "P / P_JKR,line = P / ((3/4) (4 pi E*_eff R_eff w^2)^(1/3))",
                1.0,
                None,
                None,
            ),
        };
        Ok(ContinuumRun {
            pulloff,
            limit_point: matches!(path.end, PathEnd::LimitPoint { .. }),
            dofs: sm.model.n_dofs(),
            iterations: path.iterations,
            rejected: path.rejected,
            theory: TheoryComparison {
                effective_radius: re,
                effective_modulus: es,
                work_of_adhesion: w,
                tabor: theory::tabor_parameter(re, w, es, law.zero_traction_gap()),
                lambda,
                normalisation,
                normalised_pulloff: pulloff / norm,
                jkr,
                dmt,
                maugis_dugdale: md,
            },
            points,
        })
    }
}
