//! The planar fractal seta: a hierarchically branching tree of circular rods whose tips stand on the
//! substrate (paper Sec. 4, Fig. 1 and 4), and the calibration of its first mode (paper Sec. 5).
//!
//! # What is built
//! A **planar** tree (all branches in the x-y plane, bending in that plane only): the real seta
//! branches in 3-D, so the model is a projection, and each model tip carries a *group* of
//! `group_size` = N spatulae. The seta has `levels` branching levels below the stalk (level 0):
//! every branch of level k-1 splits at its end into `branching[k-1]` children of level k, so the
//! number of model tips is `n_tips = prod branching` and the seta stands for
//! `n_spatulae = N * n_tips` spatulae. The tip law of paper eq. (15) acting on a tip is therefore
//! `N P(u, u_dot)` ([`crate::seta::tip_law`]), which assumes the N spatulae of a group share
//! the tip's motion (parallel springs).
//!
//! Coordinates: the substrate is the plane `y = 0` with outward normal `+y`; the stalk top (where
//! the seta is pulled, paper Sec. 5) is at `(0, H)`. The stalk descends from the top towards `+x`,
//! meeting the substrate at the `inclination` angle `phi` (direction angle `-phi`). The children of
//! a branch with direction angle `theta` fan *symmetrically* about it: child `i` of `b` has angle
//! `theta + alpha_k (2 i / (b - 1) - 1)` (a single child continues straight), with the level's
//! half-angle `alpha_k`. Level k has nominal length `L_k = L_0 lambda^k` and diameter
//! `d_k = d_0 delta^k` (uniform along the branch).
//!
//! **Tips on the substrate: equal level heights.** Branches of different direction descend at
//! different rates, so with fixed lengths the tips would end at different heights. Instead every
//! level occupies a horizontal band of the nominal height `L_k sin(phi)`: a level-k branch of
//! direction `theta` has length `l = L_k sin(phi) / sin(-theta)` (exactly `L_k` along the stalk
//! direction, longer for flatter branches). All branch points of a level then lie at one height,
//! the tips lie exactly on `y = 0`, and the top is at `H = sum_k L_k sin(phi)`. Spreading the length
//! change over all levels keeps every branch near its nominal length (between 0.87 and 1.51 times nominal for
//! the reference tree); [`SetaGeometry::build`] rejects a tree that would need a factor outside
//! `[0.5, 2]` (a fan too wide for the inclination, or a branch that does not descend). The stalk is
//! exactly `L_0` long.
//!
//! **Symmetric, not asymmetric.** The fan is symmetric about each parent; no measurement fixes an
//! asymmetry, and the inclined stalk already makes the tree asymmetric with respect to the substrate
//! normal: the tips differ in path length and stiffness, so they load and detach one after another.
//!
//! Joints are rigid (shared node and rotation dof, [`crate::geometry::rod_mesh`]).
//!
//! # Provenance of the reference geometry ([`SetaGeometry::reference`])
//!
//! | quantity | value | provenance |
//! |---|---|---|
//! | E, nu, rho | 2 GPa, 0.2, 1000 kg/m^3 | paper Sec. 4 |
//! | stalk length L_0 | 65 um | chosen: total path stalk-to-tip 65 (1 + 0.4 + ... + 0.4^4) = 107 um, literature seta length ~100-110 um (docs/physics.md Sec. 6) |
//! | levels, branching | 4, [2, 2, 2, 2] -> 16 tips | chosen (a binary fractal tree; the paper's is "fractal", Sec. 4) |
//! | length ratio lambda | 0.4 | chosen (branched zone ~40 % of the seta, slender terminal branches) |
//! | diameter ratio delta | 1/sqrt(2) | chosen: area-preserving branching (da Vinci's rule, `b d_k^2 = d_(k-1)^2` for b = 2) |
//! | stalk diameter d_0 | 4.2 um nominal, **calibrated** to 2.204 um | literature 4.2 um (docs/physics.md Sec. 6); calibrated so omega_1 = 2.29e5 rad/s (paper Sec. 5), see below |
//! | inclination phi | 60 deg | chosen within the literature 30-60 deg of stalk to substrate |
//! | half-angles alpha_k | [10, 7, 5, 3] deg | chosen: narrowing fans keep every branch descending and the terminal cuts within [0.5, 2] L_n |
//! | group size N | 32 spatulae per tip -> 512 per seta | chosen within the literature 100-1000 spatulae per seta (docs/physics.md Sec. 6) |
//! | mesh | stalk 8, branches 2 elements of order 2 | chosen (omega_1 changes by 5e-7 relative from 8/2 to 32/8 elements) |
//!
//! # Calibration of omega_1 (paper Sec. 5: omega_1 = 0.229 MHz, taken as 2.29e5 rad/s)
//! Boundary conditions of the modal analysis: stalk top clamped (the pulled end, whose rotation and
//! horizontal displacement are fixed in the paper and whose vertical motion is prescribed), tips
//! **free** ([`TipSupport::Free`]). Free tips are chosen because they are the only condition
//! consistent with the literature size: the free tree with d_0 = 4.2 um already has omega_1 of the
//! right order (4.36e5 rad/s, 1.9 times the target), while holding the tips stiffens the tree
//! several-fold (calibrated tree: 1.24e6 rad/s with the tips held normal to the substrate, 3.08e6
//! rad/s pinned) and would require a stalk of about 0.4 um, an order below the literature.
//! [`first_frequency`] reports all three conditions. The calibrated parameter is the stalk diameter
//! d_0 (every branch diameter follows by delta): with E fixed by the paper, d_0 is the *effective*
//! bending diameter of a fibrous, tapered, 3-D structure, the least certain input; and omega_1 is
//! nearly proportional to d_0 (EI / rho A ~ d^2; only shear deformation breaks the proportionality),
//! so the secant iteration of [`calibrate_stalk_diameter`] converges in two or three modal analyses.
//! The stiffness-proportional Rayleigh coefficient for a damping ratio zeta of mode 1 is then
//! `c_s = 2 zeta / omega_1` ([`stiffness_damping_coefficient`]): 0.437 us for 5 % (paper Sec. 4-5).
//!
//! Units: SI (m, rad, kg, s).

use crate::geometry::{mesh_segments, RodMesh, Segment};
use crate::model::{dof, Constraint, Effect, Model, Motion};
use crate::rod::{Material, SectionProfile, SectionShape};
use crate::{Error, Result};
use nalgebra::Vector2;

/// First angular eigenfrequency of the paper's seta model [rad/s] (paper Sec. 5: 0.229 MHz).
pub const OMEGA1_PAPER: f64 = 2.29e5;

/// Damping ratio of mode 1 used by the paper (paper Sec. 4-5: 5 %).
pub const DAMPING_RATIO_PAPER: f64 = 0.05;

/// Inputs of the planar fractal seta tree (see the module docs for the construction).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SetaGeometry {
    /// Stalk length L_0 \[m\].
    pub stalk_length: f64,
    /// Stalk diameter d_0 \[m\] (circular section).
    pub stalk_diameter: f64,
    /// Angle phi between the stalk and the substrate \[rad\], in (0, pi/2].
    pub inclination: f64,
    /// Branching factor of each level below the stalk; `levels = branching.len() >= 1`.
    pub branching: Vec<usize>,
    /// Length ratio lambda between consecutive levels, `L_k = L_0 lambda^k`, in (0, 1].
    pub length_ratio: f64,
    /// Diameter ratio delta between consecutive levels, `d_k = d_0 delta^k`, in (0, 1].
    pub diameter_ratio: f64,
    /// Fan half-angle alpha_k of each level \[rad\] (one per level), in [0, pi/2).
    pub half_angles: Vec<f64>,
    /// Number N of spatulae one model tip stands for (> 0; the tip law is scaled by N).
    pub group_size: f64,
    /// Elements along the stalk.
    pub stalk_elements: usize,
    /// Elements along every branch.
    pub branch_elements: usize,
    /// Element order (1, 2 or 3).
    pub order: usize,
    /// Material.
    pub material: Material,
}

impl SetaGeometry {
    /// The reference geometry of the module docs' provenance table, with the *nominal* literature
    /// stalk diameter 4.2 um (before calibration).
    pub fn reference() -> Self {
        SetaGeometry {
            stalk_length: 65e-6, // chosen: total ~107 um (docs/physics.md Sec. 6: ~100-110 um)
            stalk_diameter: 4.2e-6, // literature (docs/physics.md Sec. 6); calibrated later
            inclination: 60f64.to_radians(), // chosen within 30-60 deg (literature)
            branching: vec![2, 2, 2, 2], // chosen: 16 tips
            length_ratio: 0.4,   // chosen
            diameter_ratio: std::f64::consts::FRAC_1_SQRT_2, // area-preserving branching
            half_angles: [10.0f64, 7.0, 5.0, 3.0]
                .iter()
                .map(|a| a.to_radians())
                .collect(), // chosen
            group_size: 32.0,    // chosen: 512 spatulae (docs/physics.md Sec. 6: 100-1000)
            stalk_elements: 8,
            branch_elements: 2,
            order: 2,
            material: Material::PAPER, // paper Sec. 4
        }
    }

    /// Number of branching levels below the stalk.
    pub fn levels(&self) -> usize {
        self.branching.len()
    }

    /// Number of model tips, `prod branching`.
    pub fn tip_count(&self) -> usize {
        self.branching.iter().product()
    }

    /// Number of spatulae the seta stands for, `group_size * tip_count`.
    pub fn spatula_count(&self) -> f64 {
        self.group_size * self.tip_count() as f64
    }

    /// Nominal length of a level-k branch, `L_0 lambda^k` \[m\].
    pub fn nominal_length(&self, level: usize) -> f64 {
        self.stalk_length * self.length_ratio.powi(level as i32)
    }

    /// Diameter of a level-k branch, `d_0 delta^k` \[m\].
    pub fn diameter(&self, level: usize) -> f64 {
        self.stalk_diameter * self.diameter_ratio.powi(level as i32)
    }

    /// Check every input; errors name the field, its value and the rule.
    pub fn validate(&self) -> Result<()> {
        use crate::error::require_positive;
        require_positive("seta.stalk_length", self.stalk_length, "m")?;
        require_positive("seta.stalk_diameter", self.stalk_diameter, "m")?;
        let phi = self.inclination;
        if !(phi.is_finite() && phi > 0.0 && phi <= std::f64::consts::FRAC_PI_2) {
            return Err(Error::invalid(
                "seta.inclination",
                phi,
                "must lie in (0, pi/2] [rad] (the stalk descends onto the substrate)",
            ));
        }
        if self.branching.is_empty() {
            return Err(Error::invalid(
                "seta.branching",
                "[]",
                "needs at least one level (the tips are the ends of the last level)",
            ));
        }
        for (k, &b) in self.branching.iter().enumerate() {
            if b == 0 {
                return Err(Error::invalid(
                    format!("seta.branching[{k}]"),
                    b,
                    "must be at least 1 (a branch has at least one child)",
                ));
            }
        }
        for (name, r) in [
            ("seta.length_ratio", self.length_ratio),
            ("seta.diameter_ratio", self.diameter_ratio),
        ] {
            if !(r.is_finite() && r > 0.0 && r <= 1.0) {
                return Err(Error::invalid(name, r, "must lie in (0, 1]"));
            }
        }
        if self.half_angles.len() != self.branching.len() {
            return Err(Error::invalid(
                "seta.half_angles",
                format!("{} values", self.half_angles.len()),
                format!(
                    "needs one half-angle per level ({} levels)",
                    self.branching.len()
                ),
            ));
        }
        for (k, &a) in self.half_angles.iter().enumerate() {
            if !(a.is_finite() && (0.0..std::f64::consts::FRAC_PI_2).contains(&a)) {
                return Err(Error::invalid(
                    format!("seta.half_angles[{k}]"),
                    a,
                    "must lie in [0, pi/2) [rad]",
                ));
            }
        }
        require_positive("seta.group_size", self.group_size, "spatulae per tip")?;
        for (name, n) in [
            ("seta.stalk_elements", self.stalk_elements),
            ("seta.branch_elements", self.branch_elements),
        ] {
            if n == 0 {
                return Err(Error::invalid(name, n, "must be at least 1"));
            }
        }
        if !(1..=crate::rod::shape::MAX_ORDER).contains(&self.order) {
            return Err(Error::invalid(
                "seta.order",
                self.order,
                "element order must be 1, 2 or 3",
            ));
        }
        self.material.validate("seta.material")
    }

    /// Build the tree: validate, lay out the branches, cut the terminal branches onto `y = 0`, and
    /// mesh it.
    pub fn build(&self) -> Result<Seta> {
        self.validate()?;
        let n = self.levels();
        let sin_phi = self.inclination.sin();
        let height: f64 = (0..=n).map(|k| self.nominal_length(k) * sin_phi).sum();
        let top = Vector2::new(0.0, height);
        let mut branches: Vec<Branch> = Vec::new();
        let mut level_start = 0;
        for k in 0..=n {
            // (parent, direction angle) of every branch of level k
            let dirs: Vec<(Option<usize>, f64)> = if k == 0 {
                vec![(None, -self.inclination)]
            } else {
                let (b, alpha) = (self.branching[k - 1], self.half_angles[k - 1]);
                let parents = level_start..branches.len();
                level_start = branches.len();
                parents
                    .flat_map(|p| {
                        let theta = branches[p].angle;
                        (0..b).map(move |i| {
                            let off = if b == 1 {
                                0.0
                            } else {
                                alpha * (2.0 * i as f64 / (b - 1) as f64 - 1.0)
                            };
                            (Some(p), theta + off)
                        })
                    })
                    .collect()
            };
            for (parent, theta) in dirs {
                let idx = branches.len();
                let sigma = -theta.sin();
                // every level drops by its nominal height L_k sin(phi): length factor sin(phi)/sigma
                let factor = sin_phi / sigma;
                if !(sigma > 0.0 && (0.5..=2.0).contains(&factor)) {
                    return Err(Error::invalid(
                        "seta.half_angles",
                        format!("{:?}", self.half_angles),
                        format!(
                            "branch {idx} (level {k}, direction {:.1} deg) would need {factor:.3} \
                             x its nominal length to keep its level's height, outside [0.5, 2]: \
                             reduce the half-angles or raise the inclination",
                            theta.to_degrees()
                        ),
                    ));
                }
                let start = match parent {
                    None => top,
                    Some(p) => branches[p].end,
                };
                let length = self.nominal_length(k) * factor;
                let mut end = start + length * dir(theta);
                if k == n {
                    end.y = 0.0; // exactly on the substrate (removes round-off)
                }
                branches.push(Branch {
                    level: k,
                    parent,
                    start,
                    end,
                    length,
                    diameter: self.diameter(k),
                    angle: theta,
                });
            }
        }
        let terminal: Vec<usize> = (level_start..branches.len()).collect();
        let segments: Vec<Segment> = branches
            .iter()
            .map(|b| {
                Segment::polyline(
                    vec![b.start, b.end],
                    if b.level == 0 {
                        self.stalk_elements
                    } else {
                        self.branch_elements
                    },
                    self.order,
                    SectionProfile::uniform(SectionShape::Circle {
                        diameter: b.diameter,
                    }),
                    self.material,
                )
            })
            .collect();
        let mesh = mesh_segments(&segments)?;
        let top_node = mesh.segment_nodes[0][0];
        let tip_nodes = terminal
            .iter()
            .map(|&t| *mesh.segment_nodes[t].last().expect("segment has nodes"))
            .collect();
        Ok(Seta {
            mesh,
            top_node,
            tip_nodes,
            branches,
            height,
            group_size: self.group_size,
        })
    }
}

fn dir(theta: f64) -> Vector2<f64> {
    Vector2::new(theta.cos(), theta.sin())
}

/// One branch of the tree (segment `i` of the mesh is branch `i`).
#[derive(Debug, Clone, PartialEq)]
pub struct Branch {
    /// Level (0 = stalk).
    pub level: usize,
    /// Index of the parent branch (None for the stalk).
    pub parent: Option<usize>,
    /// Start point \[m\].
    pub start: Vector2<f64>,
    /// End point \[m\] (on `y = 0` for a terminal branch).
    pub end: Vector2<f64>,
    /// Length \[m\].
    pub length: f64,
    /// Diameter \[m\].
    pub diameter: f64,
    /// Direction angle from +x \[rad\] (negative: descending).
    pub angle: f64,
}

/// A built seta: the mesh, the stalk-top node, the tip nodes and the branch table.
#[derive(Debug, Clone)]
pub struct Seta {
    /// The meshed tree.
    pub mesh: RodMesh,
    /// The node at the top of the stalk (pulled in the pull-off runs) at `(0, height)`.
    pub top_node: usize,
    /// The tip nodes on the substrate `y = 0`, in branch order (left to right in the fan order).
    pub tip_nodes: Vec<usize>,
    /// Every branch, stalk first, level by level (index = mesh segment).
    pub branches: Vec<Branch>,
    /// Height H of the stalk top above the substrate \[m\].
    pub height: f64,
    /// Spatulae per tip N.
    pub group_size: f64,
}

impl Seta {
    /// Number of spatulae the seta stands for.
    pub fn spatula_count(&self) -> f64 {
        self.group_size * self.tip_nodes.len() as f64
    }

    /// The global dofs normal to the substrate (`u_y`) of the tips.
    pub fn tip_normal_dofs(&self) -> Vec<usize> {
        self.tip_nodes.iter().map(|&n| dof(n, 1)).collect()
    }

    /// The constraints clamping the stalk top (`u_x`, `u_y`, `theta` fixed).
    pub fn clamped_top(&self) -> Vec<Constraint> {
        (0..3)
            .map(|c| Constraint {
                dof: dof(self.top_node, c),
                motion: Motion::Fixed,
            })
            .collect()
    }
}

/// How the tips are held in a modal analysis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TipSupport {
    /// Tips free (the calibration condition, see the module docs).
    Free,
    /// Tip displacement normal to the substrate (`u_y`) fixed, tangential free: frictionless
    /// adhering tips with infinitely stiff spatulae.
    Normal,
    /// Both tip displacements fixed (pinned, rotation free).
    Pinned,
}

/// The elastic model of the seta (consistent mass included) with the stalk top clamped and the tips
/// held as `support` says.
pub fn modal_model(seta: &Seta, support: TipSupport) -> Result<Model> {
    let mut cons = seta.clamped_top();
    for &t in &seta.tip_nodes {
        let comps: &[usize] = match support {
            TipSupport::Free => &[],
            TipSupport::Normal => &[1],
            TipSupport::Pinned => &[0, 1],
        };
        cons.extend(comps.iter().map(|&c| Constraint {
            dof: dof(t, c),
            motion: Motion::Fixed,
        }));
    }
    let effects: Vec<Box<dyn Effect>> = vec![Box::new(seta.mesh.elastic_rod())];
    Model::new(seta.mesh.nodes.clone(), effects, cons)
}

/// The first angular eigenfrequency omega_1 [rad/s] of the undeformed seta, stalk top clamped, tips
/// held as `support` says.
pub fn first_frequency(seta: &Seta, support: TipSupport) -> Result<f64> {
    let model = modal_model(seta, support)?;
    let u = vec![0.0; model.n_dofs()];
    let modes = crate::solve::modal_analysis(&model, &u, 1)?;
    Ok(modes.omega[0])
}

/// The stiffness-proportional Rayleigh coefficient `c_s = 2 zeta / omega_1` (paper Sec. 4), that
/// of the pull-off protocol.
pub use crate::protocol::stiffness_damping_coefficient;

/// Result of [`calibrate_stalk_diameter`] (and, with `G` the 3-D geometry, of
/// [`super::geometry3d::calibrate_stalk_diameter3`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Calibration<G = SetaGeometry> {
    /// The geometry with the calibrated stalk diameter.
    pub geometry: G,
    /// omega_1 of the calibrated geometry [rad/s].
    pub omega1: f64,
    /// The target omega_1 [rad/s].
    pub target: f64,
    /// Every modal analysis done: `(stalk diameter [m], omega_1 [rad/s])`, in order.
    pub history: Vec<(f64, f64)>,
}

/// Find the stalk diameter d_0 (all branch diameters follow by `diameter_ratio`) for which the first
/// angular frequency with tips held as `support` equals `target` within the relative tolerance
/// `rel_tol`. Secant iteration on `omega_1(d_0) - target`, started from the input d_0 and the
/// proportional guess `d_0 target / omega_1(d_0)` (omega_1 is nearly proportional to d_0); at most
/// 20 modal analyses.
pub fn calibrate_stalk_diameter(
    geometry: &SetaGeometry,
    target: f64,
    support: TipSupport,
    rel_tol: f64,
) -> Result<Calibration> {
    calibrate_diameter(
        geometry,
        |g| &mut g.stalk_diameter,
        |g| first_frequency(&g.build()?, support),
        target,
        rel_tol,
    )
}

/// [`secant_calibration`] of the diameter that `diameter` selects in a copy of `geometry`, with
/// `omega_1` computed by `omega`.
pub(crate) fn calibrate_diameter<G: Clone>(
    geometry: &G,
    diameter: impl Fn(&mut G) -> &mut f64,
    omega: impl Fn(&G) -> Result<f64>,
    target: f64,
    rel_tol: f64,
) -> Result<Calibration<G>> {
    let with = |d: f64| {
        let mut g = geometry.clone();
        *diameter(&mut g) = d;
        g
    };
    let mut start = geometry.clone();
    let d_start = *diameter(&mut start);
    let (d, omega1, history) = secant_calibration(d_start, target, rel_tol, |d| omega(&with(d)))?;
    Ok(Calibration {
        geometry: with(d),
        omega1,
        target,
        history,
    })
}

/// A secant calibration's result: the diameter, its omega_1, every `(d, omega_1)` evaluated.
pub(crate) type Secant = (f64, f64, Vec<(f64, f64)>);

/// The secant iteration of [`calibrate_stalk_diameter`] on `omega_at(d) - target`, from `d0` and
/// the proportional guess; returns the diameter, its omega_1 and every `(d, omega_1)` evaluated.
pub(crate) fn secant_calibration(
    d_start: f64,
    target: f64,
    rel_tol: f64,
    omega_at: impl Fn(f64) -> Result<f64>,
) -> Result<Secant> {
    crate::error::require_positive("calibration.target", target, "rad/s")?;
    crate::error::require_positive("calibration.rel_tol", rel_tol, "-")?;
    let mut history = Vec::new();
    let (mut d0, mut w0) = (d_start, omega_at(d_start)?);
    history.push((d0, w0));
    let mut d1 = d0 * target / w0;
    let mut w1 = omega_at(d1)?;
    history.push((d1, w1));
    while (w1 - target).abs() > rel_tol * target {
        if history.len() >= 20 {
            return Err(Error::invalid(
                "calibration.target",
                target,
                format!(
                    "no stalk diameter found within {rel_tol:e} after {} modal analyses \
                     (last d_0 = {d1:.6e} m, omega_1 = {w1:.6e} rad/s)",
                    history.len()
                ),
            ));
        }
        let slope = (w1 - w0) / (d1 - d0);
        let mut d2 = d1 - (w1 - target) / slope;
        if !(d2.is_finite() && d2 > 0.0) {
            d2 = d1 * target / w1; // fall back on the proportional step
        }
        (d0, w0) = (d1, w1);
        d1 = d2;
        w1 = omega_at(d1)?;
        history.push((d1, w1));
    }
    Ok((d1, w1, history))
}
