//! The validation scenes: an elastic sphere (axisymmetric) or cylinder (plane strain) above a rigid
//! flat, held at its far side, in either CGCM formulation ([`SphereOnFlat`]), and two equal
//! deformable spheres or cylinders ([`SpherePair`], body force or surface traction against the
//! other body's current surface).
//!
//! Geometry: a cap of a ball (or cylinder) of radius `R`, lowest point at height `g0` (the
//! zero-traction gap: the apex starts in contact, without load) above the flat `y = 0`; polar
//! angles `0..psi_max`, depth `0..D` below the surface ([`super::mesh::QuadMesh::sphere_cap`]).
//! Mesh: uniform elements of size `h` over the arc `fine_extent` of the contact zone, growing by
//! `growth` beyond; in depth four layers of size `h`, then growing by `growth`.
//! Supports: the inner face `|x - c| = R - D` is the rigid grip (`u_x = 0`, `u_y = delta`); the axis
//! (or symmetry plane) `x = 0` has `u_x = 0`. The load `P` is the grip's reaction (positive =
//! pulling the body off the flat).

use super::adhesion::{AdhesionSettings, BodyForceAdhesion, SurfaceAdhesion, SurfaceDensity};
use super::mesh::{two_zone, QuadMesh};
use super::neighbour::RigidNeighbour;
use super::pair::{DeformablePairAdhesion, PairSettings};
use super::pair_surface::SurfacePairAdhesion;
use super::path::{follow_displacement, PathEnd, PathSettings};
use super::solid::{Analysis, SolidBody};
use super::NeoHookean;
use crate::model::{dof, Constraint, DofLayout, Effect, Model, Motion};
use crate::potential::HamakerLaw;
use crate::Result;

/// Which CGCM formulation carries the adhesion.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Formulation {
    /// Body force over the volume elements within the cutoff (paper eq. 3, 5).
    BodyForce,
    /// Surface traction over the contact edges (paper eq. 4, 7) with the given density.
    Surface(SurfaceDensity),
}

/// Parameters of the sphere (cylinder) on a flat.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SphereOnFlat {
    /// Radius R \[m\].
    pub radius: f64,
    /// Material.
    pub material: NeoHookean,
    /// The coarse-grained law.
    pub law: HamakerLaw,
    /// Axisymmetric (sphere) or plane strain (cylinder).
    pub analysis: Analysis,
    /// Formulation.
    pub formulation: Formulation,
    /// Element order (1 = Q4, 2 = Q9).
    pub order: usize,
    /// Arc length of the fine contact zone \[m\].
    pub fine_extent: f64,
    /// Element size in the fine zone \[m\].
    pub fine_size: f64,
    /// Cap thickness D \[m\].
    pub depth: f64,
    /// Polar extent of the cap \[rad\].
    pub psi_max: f64,
    /// Growth ratio of element sizes outside the fine zone.
    pub growth: f64,
    /// Adhesion cutoff \[m\].
    pub cutoff: f64,
    /// Gauss points per direction of the adhesion quadrature.
    pub gauss: usize,
}

/// The built model and what the drivers need.
#[derive(Debug)]
pub struct SphereModel {
    /// The model.
    pub model: Model,
    /// The mesh.
    pub mesh: QuadMesh,
    /// The grip's `u_y` dofs.
    pub driven: Vec<usize>,
    /// Surface nodes (row 0, ascending polar angle).
    pub surface: Vec<usize>,
}

impl SphereOnFlat {
    /// Build the model (see module docs).
    pub fn build(&self) -> Result<SphereModel> {
        crate::error::require_positive("sphere.radius", self.radius, "m")?;
        crate::error::require_positive("sphere.fine_size", self.fine_size, "m")?;
        let r = self.radius;
        let n_fine = (self.fine_extent / self.fine_size).ceil().max(1.0) as usize;
        let psis = two_zone(
            n_fine as f64 * self.fine_size / r,
            n_fine,
            self.psi_max,
            self.growth,
        );
        let depths = two_zone(4.0 * self.fine_size, 4, self.depth, self.growth);
        let g0 = self.law.zero_traction_gap();
        let mesh = QuadMesh::sphere_cap(r, g0, &psis, &depths, self.order);
        let solid = SolidBody::new(
            "solid",
            self.material,
            self.analysis,
            self.order,
            &mesh.nodes,
            mesh.elements.clone(),
        )?;
        let settings = AdhesionSettings {
            law: self.law,
            neighbour: RigidNeighbour::Flat { height: 0.0 },
            gauss: self.gauss,
            cutoff: self.cutoff,
            curvature_factors: false,
        };
        let adhesion: Box<dyn Effect> = match self.formulation {
            Formulation::BodyForce => {
                let layers = depths.iter().filter(|&&d| d < self.cutoff).count();
                Box::new(BodyForceAdhesion::new(
                    settings,
                    self.analysis,
                    self.order,
                    &mesh.nodes,
                    mesh.contact_layer_elements(layers),
                )?)
            }
            Formulation::Surface(density) => Box::new(SurfaceAdhesion::new(
                settings,
                density,
                self.analysis,
                self.order,
                &mesh.nodes,
                mesh.contact_edges(),
            )?),
        };
        let mut cons = mesh.fix_rotations();
        let grip = mesh.row(mesh.nj - 1);
        let mut driven = Vec::new();
        for &a in &grip {
            cons.push(Constraint {
                dof: dof(a, 0),
                motion: Motion::Fixed,
            });
            cons.push(Constraint {
                dof: dof(a, 1),
                motion: Motion::Fixed,
            });
            driven.push(dof(a, 1));
        }
        for a in mesh.column(0) {
            if !grip.contains(&a) {
                cons.push(Constraint {
                    dof: dof(a, 0),
                    motion: Motion::Fixed,
                });
            }
        }
        let surface = mesh.row(0);
        let model = Model::with_layout(
            DofLayout::planar_solid(),
            mesh.nodes.clone(),
            vec![Box::new(solid), adhesion],
            cons,
        )?;
        Ok(SphereModel {
            model,
            mesh,
            driven,
            surface,
        })
    }
}

impl SphereOnFlat {
    /// The equilibrium in contact at zero grip displacement (apex started at `g0`), reached by
    /// continuation in the adhesion strength: the scene is solved with the Hamaker constant scaled
    /// by each of `fractions` in turn (ascending, ending at 1), each from the last equilibrium.
    /// `r0`, hence `g0`, is unchanged, so the start stays at zero traction; at a small fraction the
    /// body is in the DMT regime (`mu_T ~ fraction^(2/3)`) and barely deforms, and the contact then
    /// grows continuously (`a ~ dgamma^(1/3)` at fixed grips in JKR theory). This replaces the
    /// snap into contact from the undeformed state, which in the JKR regime is a jump of several
    /// nm (`a0^2 / R`) that neither Newton nor [`super::path::relax`] crosses in the JKR regime.
    /// Returns the displacements of the full-strength model (the same node and dof numbering).
    pub fn initial_contact(&self, fractions: &[f64], settings: &PathSettings) -> Result<Vec<f64>> {
        if fractions.last() != Some(&1.0) || fractions.windows(2).any(|w| w[1] <= w[0]) {
            return Err(crate::Error::invalid(
                "initial_contact.fractions",
                format!("{fractions:?}"),
                "must ascend and end at 1",
            ));
        }
        let mut u: Option<Vec<f64>> = None;
        for &f in fractions {
            crate::error::require_positive("initial_contact.fractions[k]", f, "")?;
            let mut scene = *self;
            scene.law.hamaker *= f;
            let sm = scene.build()?;
            let u0 = u.take().unwrap_or_else(|| vec![0.0; sm.model.n_dofs()]);
            let path = follow_displacement(&sm.model, &u0, &sm.driven, &[0.0], settings)?;
            match (path.end, path.points.last()) {
                (PathEnd::Completed, Some(p)) => u = Some(p.u.clone()),
                _ => {
                    return Err(crate::Error::invalid(
                        "initial_contact.fractions",
                        f,
                        "no equilibrium at zero grip displacement at this adhesion fraction \
                         (refine the fractions)",
                    ))
                }
            }
        }
        Ok(u.expect("fractions end at 1"))
    }
}

impl SphereModel {
    /// Contact radius at displacements `u`: the outermost surface position (reference-order
    /// interpolated in the current x) where the gap crosses `g0` (the repulsive zone, `T > 0`);
    /// 0 if no surface point is closer than `g0`.
    pub fn contact_radius(&self, u: &[f64], g0: f64) -> f64 {
        let nodes = self.model.nodes();
        let cur: Vec<(f64, f64)> = self
            .surface
            .iter()
            .map(|&a| {
                let x = nodes.planar(a);
                (x.x + u[dof(a, 0)], x.y + u[dof(a, 1)])
            })
            .collect();
        let mut a = 0.0;
        for w in cur.windows(2) {
            let ((x0, y0), (x1, y1)) = (w[0], w[1]);
            if y0 <= g0 && y1 > g0 {
                a = x0 + (x1 - x0) * (g0 - y0) / (y1 - y0);
            }
        }
        a
    }

    /// Smallest gap over the surface nodes at `u` \[m\].
    pub fn min_gap(&self, u: &[f64]) -> f64 {
        let nodes = self.model.nodes();
        self.surface
            .iter()
            .map(|&a| nodes.planar(a).y + u[dof(a, 1)])
            .fold(f64::INFINITY, f64::min)
    }
}

/// Two identical elastic spheres (axisymmetric) or cylinders (plane strain), apexes `g0` apart on
/// the axis, symmetric about `y = 0`: the upper body is the cap of [`SphereOnFlat`] with its
/// lowest point at `g0 / 2`, the lower body its mirror image. The adhesion ([`Self::build`]) is the
/// body force of the upper body's contact layers against the lower body's current surface
/// ([`super::pair::DeformablePairAdhesion`]; the `formulation` of `sphere` is not used), or, with
/// [`Self::build_formulation`], either formulation: the surface traction of the upper body's
/// contact edges against that surface ([`super::pair_surface::SurfacePairAdhesion`]). The upper
/// grip is driven (`driven`), the lower grip is fixed; both axes have `u_x = 0`. In small-strain
/// contact theory this pair is one sphere of radius `R / 2` and contact modulus `E* / 2` on a
/// rigid flat (`1 / R = 1 / R1 + 1 / R2`, `1 / E* = 1 / E1* + 1 / E2*`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SpherePair {
    /// Each body's parameters (the radius, material, mesh, law, cutoff and Gauss points).
    pub sphere: SphereOnFlat,
    /// Reference pairing distance of the projection search \[m\] (at least the cutoff).
    pub pairing_radius: f64,
}

impl SpherePair {
    /// Build the model with the body force. `surface` of the result is the upper body's surface
    /// (row 0).
    pub fn build(&self) -> Result<SphereModel> {
        self.build_formulation(Formulation::BodyForce)
    }

    /// Build the model with the given formulation of the upper body against the lower body's
    /// current surface (`sphere.formulation` is not used; `sphere.gauss` is the Gauss points per
    /// direction of an element or per edge).
    pub fn build_formulation(&self, formulation: Formulation) -> Result<SphereModel> {
        let sp = &self.sphere;
        crate::error::require_positive("pair.sphere.radius", sp.radius, "m")?;
        crate::error::require_positive("pair.sphere.fine_size", sp.fine_size, "m")?;
        let r = sp.radius;
        let n_fine = (sp.fine_extent / sp.fine_size).ceil().max(1.0) as usize;
        let psis = two_zone(
            n_fine as f64 * sp.fine_size / r,
            n_fine,
            sp.psi_max,
            sp.growth,
        );
        let depths = two_zone(4.0 * sp.fine_size, 4, sp.depth, sp.growth);
        let g0 = sp.law.zero_traction_gap();
        let upper = QuadMesh::sphere_cap(r, 0.5 * g0, &psis, &depths, sp.order);
        let off = upper.nodes.len();
        let p = sp.order;
        let mut nodes = upper.nodes.clone();
        nodes.extend(
            upper
                .nodes
                .iter()
                .map(|x| nalgebra::Vector2::new(x.x, -x.y)),
        );
        // the mirror reverses the orientation: reverse the local xi order to keep det J > 0
        let lower_elements: Vec<Vec<usize>> = upper
            .elements
            .iter()
            .map(|c| {
                (0..c.len())
                    .map(|k| {
                        let (ii, jj) = (k % (p + 1), k / (p + 1));
                        c[(p - ii) + (p + 1) * jj] + off
                    })
                    .collect()
            })
            .collect();
        let solid_u = SolidBody::new(
            "solid_upper",
            sp.material,
            sp.analysis,
            p,
            &nodes,
            upper.elements.clone(),
        )?;
        let solid_l = SolidBody::new(
            "solid_lower",
            sp.material,
            sp.analysis,
            p,
            &nodes,
            lower_elements,
        )?;
        let layers = depths.iter().filter(|&&d| d < sp.cutoff).count();
        // the lower surface traversed toward the axis, so that the lower body is on its left
        let lower_surface: Vec<usize> = upper.row(0).iter().rev().map(|&a| a + off).collect();
        let settings = PairSettings {
            law: sp.law,
            gauss: sp.gauss,
            cutoff: sp.cutoff,
            pairing_radius: self.pairing_radius,
        };
        let adhesion: Box<dyn Effect> = match formulation {
            Formulation::BodyForce => Box::new(DeformablePairAdhesion::new(
                settings,
                sp.analysis,
                p,
                &nodes,
                upper.contact_layer_elements(layers),
                &lower_surface,
            )?),
            Formulation::Surface(density) => Box::new(SurfacePairAdhesion::new(
                settings,
                density,
                sp.analysis,
                p,
                &nodes,
                upper.contact_edges(),
                &lower_surface,
            )?),
        };
        let mut cons: Vec<Constraint> = (0..nodes.len())
            .map(|a| Constraint {
                dof: dof(a, 2),
                motion: Motion::Fixed,
            })
            .collect();
        let grip = upper.row(upper.nj - 1);
        let mut driven = Vec::new();
        for &a in &grip {
            for (node, c) in [(a, 0), (a, 1), (a + off, 0), (a + off, 1)] {
                cons.push(Constraint {
                    dof: dof(node, c),
                    motion: Motion::Fixed,
                });
            }
            driven.push(dof(a, 1));
        }
        for a in upper.column(0) {
            if !grip.contains(&a) {
                for node in [a, a + off] {
                    cons.push(Constraint {
                        dof: dof(node, 0),
                        motion: Motion::Fixed,
                    });
                }
            }
        }
        let surface = upper.row(0);
        let model = Model::with_layout(
            DofLayout::planar_solid(),
            nodes,
            vec![Box::new(solid_u), Box::new(solid_l), adhesion],
            cons,
        )?;
        Ok(SphereModel {
            model,
            mesh: upper,
            driven,
            surface,
        })
    }
}

/// The formulation study at the finite-element level: total adhesion force \[N\] on a rigid
/// flat-ended disc (radius 24 nm, 6 nm thick, axisymmetric Q9, the paper's law, cutoff 5 nm,
/// 8 x 8 Gauss points) whose face is `gap` above the top of a rigid sphere of `radius`:
/// `[body force (flat law, eq. 3), surface (eq. 4 + 7 with f1, f2), body force with f1, f2 (the
/// exact point-ball field)]`. The disc is not deformed: the difference between the formulations
/// is the projection's.
pub fn disc_over_sphere_forces(radius: f64, gap: f64) -> Result<[f64; 3]> {
    let xs = two_zone(24e-9, 120, 24e-9, 1.2);
    let ys = two_zone(1e-9, 5, 6e-9, 1.3);
    let mesh = QuadMesh::rectangle(0.0, gap, &xs, &ys, 2);
    let n = 3 * mesh.nodes.len();
    let nb = RigidNeighbour::Sphere {
        centre: [0.0, -radius],
        radius,
    };
    let s = |f| AdhesionSettings {
        law: HamakerLaw::PAPER,
        neighbour: nb,
        gauss: 8,
        cutoff: 5e-9,
        curvature_factors: f,
    };
    let an = Analysis::Axisymmetric;
    let z = vec![0.0; n];
    let fy = |e: &dyn Effect| -> Result<f64> {
        let mut r = vec![0.0; n];
        e.assemble(&super::path::static_state(&z, &z), &mut r, None)?;
        Ok(-(0..mesh.nodes.len()).map(|a| r[3 * a + 1]).sum::<f64>())
    };
    let bf = BodyForceAdhesion::new(s(false), an, 2, &mesh.nodes, mesh.elements.clone())?;
    let sf = SurfaceAdhesion::new(
        s(true),
        SurfaceDensity::Projected,
        an,
        2,
        &mesh.nodes,
        mesh.contact_edges(),
    )?;
    let ex = BodyForceAdhesion::new(s(true), an, 2, &mesh.nodes, mesh.elements.clone())?;
    Ok([fy(&bf)?, fy(&sf)?, fy(&ex)?])
}
