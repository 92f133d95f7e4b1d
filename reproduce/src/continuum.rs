//! Continuum validation runs: an elastic sphere (axisymmetric) or cylinder (plane strain) adhering
//! to a rigid flat under displacement control of its far side, in the body-force and surface CGCM
//! formulations, against JKR, DMT and Maugis-Dugdale (`cgcm::continuum::theory`).

use cgcm::continuum::path::{follow_displacement, PathEnd, PathSettings};
use cgcm::continuum::scenario::{Formulation, SphereOnFlat};
use cgcm::continuum::solid::Analysis;
use cgcm::continuum::theory;
use cgcm::continuum::NeoHookean;
use cgcm::potential::HamakerLaw;
use cgcm::solve::NewtonSettings;

/// One validation case.
#[derive(Debug, Clone, Copy, serde::Serialize, serde::Deserialize)]
pub struct Case {
    /// Radius \[m\].
    pub radius: f64,
    /// Young's modulus \[Pa\].
    pub young: f64,
    /// Poisson's ratio.
    pub poisson: f64,
    /// Sphere (axisymmetric) or cylinder (plane strain, per unit length).
    pub cylinder: bool,
    /// Formulation.
    pub formulation: Formulation,
    /// Element order.
    pub order: usize,
    /// Mesh refinement factor (1 = default sizing, 2 = half the element size).
    pub refine: f64,
    /// Cap thickness D / R (the grip is the inner face at depth D).
    pub depth: f64,
}

/// One point of a load-approach curve.
#[derive(Debug, Clone, Copy, serde::Serialize, serde::Deserialize)]
pub struct CurvePoint {
    /// Grip displacement (positive = away from the flat) \[m\].
    pub delta: f64,
    /// Pull force on the grip (positive = tensile, pulling off) \[N, or N/m for the cylinder: the
    /// whole cylinder, twice the reaction of the half model on `x >= 0`\].
    pub pull: f64,
    /// Contact radius \[m\].
    pub contact_radius: f64,
}

/// The result of one case.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct CaseResult {
    /// The case.
    pub case: Case,
    /// Tabor parameter.
    pub tabor: f64,
    /// Maugis lambda.
    pub lambda: f64,
    /// The scene parameters used.
    pub scene: SphereOnFlat,
    /// Loading then unloading path.
    pub curve: Vec<CurvePoint>,
    /// Largest pull force on the path \[N\] (or [N/m]).
    pub pulloff: f64,
    /// Whether the path ended at a limit point (jump-off) rather than separating smoothly.
    pub limit_point: bool,
    /// Degrees of freedom.
    pub dofs: usize,
    /// Newton iterations and rejected steps.
    pub iterations: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Wall time \[s\].
    pub seconds: f64,
}

/// Fractions of the Hamaker constant of the initial-contact continuation
/// ([`SphereOnFlat::initial_contact`]): from the DMT-like 1 % up in steps of at most 1.6x.
pub const CONTINUATION: [f64; 12] = [
    0.01, 0.016, 0.025, 0.04, 0.065, 0.1, 0.16, 0.25, 0.4, 0.6, 0.8, 1.0,
];

/// The paper's law (A_H = 1e-19 J, r0 = 0.4 nm, paper Sec. 4).
pub const LAW: HamakerLaw = HamakerLaw::PAPER;

impl Case {
    /// Contact modulus E* \[Pa\].
    pub fn contact_modulus(&self) -> f64 {
        self.young / (1.0 - self.poisson * self.poisson)
    }

    /// Cohesive-zone length scale `l_c = E* dgamma / sigma0^2` \[m\] (`sigma0` the law's maximum
    /// adhesive traction): the scale of the zone at the contact edge where the adhesive traction
    /// acts, in the JKR regime. A Dugdale zone at a crack tip with stress intensity `K` is
    /// `d = pi K^2 / (8 sigma0^2)` long (small-scale yielding); with the elastic-on-rigid energy
    /// release rate `G = K^2 / (2 E*) = dgamma` this is `d = (pi / 4) l_c`. The elements must be
    /// well below it for the edge to be resolved.
    pub fn cohesive_length(&self) -> f64 {
        let s0 = LAW.max_adhesive_traction();
        self.contact_modulus() * LAW.work_of_adhesion() / (s0 * s0)
    }

    /// The scene: mesh sized from the JKR zero-load contact radius, the interaction range and the
    /// cohesive-zone length (fine elements at most `l_c / 6`, between 0.1 and 1.5 nm, times
    /// `1 / refine`).
    pub fn scene(&self) -> SphereOnFlat {
        let r = self.radius;
        let a0 = self.jkr_contact_radius();
        // the surface within 2 nm of the flat at zero deformation
        let range = (2.0 * r * 2e-9).sqrt();
        let fine_extent = (1.5 * a0).max(range);
        let fine_size = (fine_extent / 80.0)
            .max(0.2e-9)
            .min(self.cohesive_length() / 6.0)
            .clamp(0.1e-9, 1.5e-9)
            / self.refine;
        let analysis = if self.cylinder {
            Analysis::PlaneStrain { thickness: 1.0 }
        } else {
            Analysis::Axisymmetric
        };
        SphereOnFlat {
            radius: r,
            material: NeoHookean::from_young_poisson(self.young, self.poisson),
            law: LAW,
            analysis,
            formulation: self.formulation,
            order: self.order,
            fine_extent,
            fine_size,
            depth: self.depth * r,
            psi_max: 1.0,
            growth: 1.2,
            cutoff: 5e-9,
            gauss: 8,
        }
    }

    /// JKR zero-load contact radius (half-width for the cylinder) \[m\].
    pub fn jkr_contact_radius(&self) -> f64 {
        let w = LAW.work_of_adhesion();
        let (r, es) = (self.radius, self.contact_modulus());
        if self.cylinder {
            // P(a) = 0 in Barquins' line-contact JKR (theory::cylinder_jkr_load)
            (32.0 * r * r * w / (std::f64::consts::PI * es)).cbrt()
        } else {
            (9.0 * std::f64::consts::PI * w * r * r / (2.0 * es)).cbrt()
        }
    }

    /// Run with the default protocol: push to `max(0.3 nm, 0.8 a0^2 / R)` (into the compressive
    /// part of the JKR curve), then pull, 60 equal steps in all, to `max(2 nm, 1.5 a0^2 / R)`.
    pub fn run_default(&self) -> anyhow::Result<CaseResult> {
        let a0 = self.jkr_contact_radius();
        let pull = (1.5 * a0 * a0 / self.radius).max(2e-9);
        let push = (0.8 * a0 * a0 / self.radius).max(0.3e-9);
        self.run(push, (pull + push) / 60.0, pull)
    }

    /// Run: push the grip to `-push` then pull up by steps of `step` until the limit point or
    /// `pull_max`.
    pub fn run(&self, push: f64, step: f64, pull_max: f64) -> anyhow::Result<CaseResult> {
        let t = std::time::Instant::now();
        let scene = self.scene();
        let sm = scene.build()?;
        let n = sm.model.n_dofs();
        let g0 = LAW.zero_traction_gap();
        let mut targets = vec![0.0];
        let np = (push / step).ceil() as usize;
        for k in 1..=np {
            targets.push(-push * k as f64 / np as f64);
        }
        let nu = ((pull_max + push) / step).ceil() as usize;
        for k in 1..=nu {
            targets.push(-push + (pull_max + push) * k as f64 / nu as f64);
        }
        let settings = PathSettings {
            newton: NewtonSettings {
                max_iterations: 30,
                rel_tol: 1e-8,
                // 1e-9 of the pull-off force scale pi R w (per length for the cylinder)
                force_floor: 1e-9 * std::f64::consts::PI * self.radius * LAW.work_of_adhesion(),
                max_increment: Some(0.05e-9),
                ..NewtonSettings::default()
            },
            min_step: 0.02 * step,
        };
        let u0 = scene.initial_contact(&CONTINUATION, &settings)?;
        let path = follow_displacement(&sm.model, &u0, &sm.driven, &targets, &settings)?;
        let curve: Vec<CurvePoint> = path
            .points
            .iter()
            .map(|p| CurvePoint {
                delta: p.delta,
                // the plane-strain mesh is the half x >= 0 (symmetry plane x = 0); the sphere's
                // axisymmetric reaction is already the total over the circumference
                pull: if self.cylinder {
                    2.0 * p.reaction
                } else {
                    p.reaction
                },
                // the contact edge at the gap of the largest adhesive traction (Greenwood 1997,
                // Proc. R. Soc. A 453:1277): inside it the LJ traction is compressive or rising
                // tensile (the JKR contact with its tensile edge), outside it the cohesive zone
                contact_radius: sm.contact_radius(&p.u, LAW.max_adhesive_traction_gap()),
            })
            .collect();
        let pulloff = curve
            .iter()
            .map(|p| p.pull)
            .fold(f64::NEG_INFINITY, f64::max);
        let w = LAW.work_of_adhesion();
        let es = self.contact_modulus();
        Ok(CaseResult {
            case: *self,
            tabor: theory::tabor_parameter(self.radius, w, es, g0),
            lambda: theory::maugis_lambda(self.radius, w, es, -LAW.max_adhesive_traction()),
            scene,
            curve,
            pulloff,
            limit_point: matches!(path.end, PathEnd::LimitPoint { .. }),
            dofs: n,
            iterations: path.iterations,
            rejected: path.rejected,
            seconds: t.elapsed().as_secs_f64(),
        })
    }
}

/// (radius, Young's modulus) of the spheres of the sweep, nu = 0.2: Tabor parameter 0.024, 0.14,
/// 0.47, 1.09, 2.19, 3.18 (the last in the JKR regime; a0 / R <= 0.13). A sphere at mu_T = 4.7
/// (R = 500 nm, E = 0.5 GPa) needs 57k dofs and 500 s per formulation; it is left out of the sweep
/// (run it with `jkr --select` after adding it here).
pub const SPHERES: &[(f64, f64)] = &[
    (10e-9, 200e9),
    (20e-9, 20e9),
    (50e-9, 5e9),
    (100e-9, 2e9),
    (200e-9, 1e9),
    (300e-9, 0.7e9),
];

/// (radius, Young's modulus) of two more spheres at a smaller strain, `a0 / R = 0.045` (E R
/// 8 times that of [`SPHERES`]' last four, at equal Tabor parameter R ~ E^2): mu_T = 2.19 and
/// 3.2. Compared with the `a0 / R = 0.12` spheres they separate the finite-strain part of the
/// offset from small-strain theory.
pub const SPHERES_SMALL_STRAIN: &[(f64, f64)] = &[(1600e-9, 2.83e9), (2340e-9, 1.94e9)];

/// (radius, Young's modulus) of the cylinders of the sweep (plane strain, per metre of length),
/// nu = 0.2: cohesive length / JKR pull-off half-width 0.92 and 0.23 (toward line-contact JKR).
pub const CYLINDERS: &[(f64, f64)] = &[(100e-9, 2e9), (200e-9, 1e9)];

/// The two formulations compared in the sweep: body force (eq. 3, 5) and surface (eq. 4, 7).
pub const FORMULATIONS: [Formulation; 2] = [
    Formulation::BodyForce,
    Formulation::Surface(cgcm::continuum::SurfaceDensity::Projected),
];

/// Every case of the `jkr` sweep: the spheres, then the cylinders, each in both formulations.
pub fn sweep_cases() -> Vec<Case> {
    let mut cases = Vec::new();
    for (cylinder, list) in [
        (false, SPHERES),
        (false, SPHERES_SMALL_STRAIN),
        (true, CYLINDERS),
    ] {
        for &(radius, young) in list {
            for formulation in FORMULATIONS {
                cases.push(Case {
                    radius,
                    young,
                    poisson: 0.2,
                    cylinder,
                    formulation,
                    order: 1,
                    refine: 1.0,
                    depth: 0.5,
                });
            }
        }
    }
    cases
}

/// The formulation study at the finite-element level (as `tests/continuum/formulations.rs`).
pub use cgcm::continuum::scenario::disc_over_sphere_forces;

/// Least-squares slope of `ln y` against `ln x`.
pub fn log_slope(points: &[(f64, f64)]) -> f64 {
    let pts: Vec<(f64, f64)> = points.iter().map(|(x, y)| (x.ln(), y.ln())).collect();
    let n = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
        / pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>()
}
