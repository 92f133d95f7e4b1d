//! A small 3-D elastic sphere on a rigid flat (body-force or surface CGCM), the twin of the
//! axisymmetric [`super::scenario::SphereOnFlat`].
//!
//! **Geometry** (as the twin, rotated about the vertical axis y): a cap of a ball of radius `R`,
//! lowest point `(0, g0, 0)` above the flat `y = 0`, polar angles `psi` in `0..psi_max` from the
//! lowest point, depth `0..D` below the surface. Only the quarter `x >= 0, z >= 0` is meshed; the
//! planes `x = 0` and `z = 0` are symmetry planes (`u_x = 0`, `u_z = 0` there) and the load of the
//! whole sphere is 4 times the quarter's.
//!
//! **Mesh.** The surface is parameterised by a planar vector `q` (arc-length coordinates): the
//! node at `q` and depth `d` is
//!
//! ```text
//! X = c + (R - d) (sin(psi) q_x / |q|, -cos(psi), sin(psi) q_z / |q|),   psi = |q| / R,
//! c = (0, g0 + R, 0)
//! ```
//!
//! (smooth at `q = 0`; in the plane `z = 0` it is the twin's map of
//! [`super::mesh::QuadMesh::sphere_cap`]). The quarter disk `|q| <= R psi_max` is an O-grid of
//! three blocks: a square core `[0, a]^2` with uniform elements of the twin's fine size `h`
//! (`a` = half the fine zone, rounded to elements), and two outer blocks from the core's edges
//! `q_x = a` and `q_z = a` to the two halves of the arc `|q| = R psi_max`, points blended linearly
//! along rays, `q = (1 - t) (a, v) + t R psi_max (cos theta, sin theta)`, `theta = pi v / (4 a)`
//! (and mirrored). The ray parameters `t` are chosen so that along the symmetry planes the nodes sit
//! at the twin's polar breakpoints (uniform `h` up to the fine extent, growing by `growth`
//! beyond); the depth breakpoints are the twin's (four layers of `h`, then growing). Hexahedra
//! have the parent axes (core: `q_x`, `q_z`, depth; outer blocks: along the edge, along the ray,
//! depth), so the third axis is always the depth, as [`super::hex_adhesion`] expects. Order 2
//! (H27) puts middle nodes at parameter midpoints.
//!
//! **Supports**: the inner face `|X - c| = R - D` is the grip (`u_x = u_z = 0`, `u_y = delta`);
//! the symmetry planes as above. The body force acts on the element layers whose top lies within
//! the cutoff, the surface traction on the bottom faces of the first layer, as in the twin.
//!
//! **Solver note**: Newton's trust region (`NewtonSettings::max_increment`), its increment test and
//! the damped relaxation of [`super::path::relax`] measure only dofs 0 and 1 (dof 2 is a rotation
//! for rods). Here dof 2 is the lateral `u_z`; it is scaled together with the others, and since
//! the approach is along y the limit still acts on the normal motion that matters.

use super::hex::HexBody;
use super::hex_adhesion::{HexAdhesionSettings, HexBodyForce, HexSurfaceAdhesion, RigidNeighbour3};
use super::mesh::two_zone;
use super::scenario::{Formulation, SphereOnFlat};
use super::solid::Analysis;
use super::NeoHookean;
use crate::model::{dof, Constraint, DofLayout, Effect, Model, Motion, Nodes};
use crate::potential::HamakerLaw;
use crate::Result;
use nalgebra::Vector3;
use std::collections::HashMap;
use std::f64::consts::{FRAC_1_SQRT_2, FRAC_PI_4};

/// Parameters of the 3-D sphere on a flat (the same meaning as in [`SphereOnFlat`]).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SphereOnFlat3d {
    /// Radius R \[m\].
    pub radius: f64,
    /// Material.
    pub material: NeoHookean,
    /// The coarse-grained law.
    pub law: HamakerLaw,
    /// Formulation (body force, or surface traction on the bottom faces of the first layer).
    pub formulation: Formulation,
    /// Element order (1 = H8, 2 = H27).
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
    /// Adhesion Gauss points along the surface (per direction).
    pub gauss_plane: usize,
    /// Adhesion Gauss points across the layer (depth).
    pub gauss_depth: usize,
}

/// The built 3-D model.
#[derive(Debug)]
pub struct SphereModel3d {
    /// The model, on the spatial reference nodes ([`Self::nodes`]).
    pub model: Model,
    /// Hexahedra.
    pub elements: Vec<Vec<usize>>,
    /// The grip's `u_y` dofs.
    pub driven: Vec<usize>,
    /// Factor from the quarter's reaction to the whole sphere's load (4).
    pub symmetry_factor: f64,
}

/// Node parameters of an order-`p` subdivision of the breakpoints (middle nodes at midpoints,
/// breakpoints kept exactly so that blocks share nodes bit for bit).
fn node_params(breaks: &[f64], order: usize) -> Vec<f64> {
    let mut out = vec![breaks[0]];
    for w in breaks.windows(2) {
        for k in 1..order {
            out.push(w[0] + (w[1] - w[0]) * k as f64 / order as f64);
        }
        out.push(w[1]);
    }
    out
}

/// Planar position of block X (next to the plane z = 0) at edge parameter `v` and ray parameter
/// `t` (see module docs); block Z is its mirror `(q_z, q_x)`.
fn outer_point(a: f64, rho: f64, v: f64, t: f64) -> [f64; 2] {
    let (c, s) = if v == a {
        (FRAC_1_SQRT_2, FRAC_1_SQRT_2) // exactly symmetric on the diagonal
    } else {
        let th = FRAC_PI_4 * v / a;
        (th.cos(), th.sin())
    };
    [(1.0 - t) * a + t * rho * c, (1.0 - t) * v + t * rho * s]
}

/// The face `zeta = -1` (the contact surface of a first-layer element) of hexahedron `conn`,
/// ordered so that `dx/dxi x dx/deta` points out of the element (the parent grid is transposed
/// if the element's axes give the inward normal).
fn bottom_face(conn: &[usize], nodes: &[Vector3<f64>], order: usize) -> Vec<usize> {
    let m = order + 1;
    let face: Vec<usize> = conn[..m * m].to_vec();
    let mut n = vec![0.0; m * m];
    let mut dn = vec![[0.0; 2]; m * m];
    super::solid::quad_shape(order, 0.0, 0.0, &mut n, &mut dn);
    let (mut t1, mut t2, mut xf) = (Vector3::zeros(), Vector3::zeros(), Vector3::zeros());
    for (a, &g) in face.iter().enumerate() {
        t1 += dn[a][0] * nodes[g];
        t2 += dn[a][1] * nodes[g];
        xf += n[a] * nodes[g];
    }
    let centre: Vector3<f64> =
        conn.iter().map(|&g| nodes[g]).sum::<Vector3<f64>>() / conn.len() as f64;
    if t1.cross(&t2).dot(&(xf - centre)) >= 0.0 {
        face
    } else {
        (0..m * m).map(|q| face[(q % m) * m + q / m]).collect()
    }
}

fn map_point(radius: f64, g0: f64, q: [f64; 2], d: f64) -> Vector3<f64> {
    let len = (q[0] * q[0] + q[1] * q[1]).sqrt();
    let psi = len / radius;
    let sinc = if len == 0.0 {
        1.0 / radius
    } else {
        psi.sin() / len
    };
    let rho = radius - d;
    Vector3::new(
        rho * sinc * q[0],
        g0 + radius - rho * psi.cos(),
        rho * sinc * q[1],
    )
}

impl SphereOnFlat3d {
    /// The small DMT-like sphere of the 3-D figure and its tests (R = 10 nm, E = 200 GPa,
    /// nu = 0.2, the paper's law; mu_T = 0.024): body force of `order`, fine elements of size
    /// `fine_size` over 4 nm, cap depth R / 2, psi_max 1, growth 1.25, cutoff 5 nm, 4 Gauss
    /// points along the surface and 8 across the layer.
    pub fn small_dmt(fine_size: f64, order: usize) -> Self {
        SphereOnFlat3d {
            radius: 10e-9,
            material: NeoHookean::from_young_poisson(200e9, 0.2),
            law: HamakerLaw::PAPER,
            formulation: Formulation::BodyForce,
            order,
            fine_extent: 4e-9,
            fine_size,
            depth: 5e-9,
            psi_max: 1.0,
            growth: 1.25,
            cutoff: 5e-9,
            gauss_plane: 4,
            gauss_depth: 8,
        }
    }

    /// The axisymmetric twin: the same radius, material, law, formulation, mesh parameters,
    /// cutoff; `gauss_depth` Gauss points per direction (body force) or along the edge
    /// (surface: `gauss_plane`).
    pub fn twin(&self) -> SphereOnFlat {
        SphereOnFlat {
            radius: self.radius,
            material: self.material,
            law: self.law,
            analysis: Analysis::Axisymmetric,
            formulation: self.formulation,
            order: self.order,
            fine_extent: self.fine_extent,
            fine_size: self.fine_size,
            depth: self.depth,
            psi_max: self.psi_max,
            growth: self.growth,
            cutoff: self.cutoff,
            gauss: match self.formulation {
                Formulation::BodyForce => self.gauss_depth,
                Formulation::Surface(_) => self.gauss_plane,
            },
        }
    }

    /// Build the quarter model (see module docs).
    pub fn build(&self) -> Result<SphereModel3d> {
        let r = self.radius;
        crate::error::require_positive("sphere3d.radius", r, "m")?;
        crate::error::require_positive("sphere3d.fine_size", self.fine_size, "m")?;
        crate::error::require_positive("sphere3d.fine_extent", self.fine_extent, "m")?;
        crate::error::require_positive("sphere3d.depth", self.depth, "m")?;
        if self.depth.is_nan() || self.depth >= r {
            return Err(crate::Error::invalid(
                "sphere3d.depth",
                self.depth,
                format!("must be below the radius {r}"),
            ));
        }
        if !(self.psi_max > 0.0 && self.psi_max < std::f64::consts::FRAC_PI_2) {
            return Err(crate::Error::invalid(
                "sphere3d.psi_max",
                self.psi_max,
                "must lie in (0, pi/2)",
            ));
        }
        if self.growth.is_nan() || self.growth < 1.0 {
            return Err(crate::Error::invalid(
                "sphere3d.growth",
                self.growth,
                "must be at least 1",
            ));
        }
        let h = self.fine_size;
        let n_fine = (self.fine_extent / h).ceil().max(1.0) as usize;
        // the twin's breakpoints, as arc lengths
        let arcs: Vec<f64> = two_zone(n_fine as f64 * h / r, n_fine, self.psi_max, self.growth)
            .iter()
            .map(|p| p * r)
            .collect();
        if arcs.len() < 3 {
            return Err(crate::Error::invalid(
                "sphere3d.fine_extent",
                self.fine_extent,
                "must leave at least two elements along the arc",
            ));
        }
        let depths = two_zone(4.0 * h, 4, self.depth, self.growth);
        let n_core = (n_fine / 2).clamp(1, arcs.len() - 2);
        let a = arcs[n_core];
        let rho = *arcs.last().expect("breakpoints");
        let ts: Vec<f64> = arcs[n_core..].iter().map(|b| (b - a) / (rho - a)).collect();
        let p = self.order;
        let core = node_params(&arcs[..=n_core], p);
        let tpar = node_params(&ts, p);
        let dpar = node_params(&depths, p);
        let g0 = self.law.zero_traction_gap();

        // blocks: planar node grids (first index along the first parent axis)
        let mut grids: Vec<Vec<Vec<[f64; 2]>>> = Vec::new();
        grids.push(
            core.iter()
                .map(|&u| core.iter().map(|&v| [u, v]).collect())
                .collect(),
        );
        let block_x: Vec<Vec<[f64; 2]>> = core
            .iter()
            .map(|&v| tpar.iter().map(|&t| outer_point(a, rho, v, t)).collect())
            .collect();
        let block_z = block_x
            .iter()
            .map(|row| row.iter().map(|q| [q[1], q[0]]).collect())
            .collect();
        grids.push(block_x);
        grids.push(block_z);

        let mut ids: HashMap<(u64, u64, usize), usize> = HashMap::new();
        let mut nodes: Vec<Vector3<f64>> = Vec::new();
        let mut id = |q: [f64; 2], k: usize, nodes: &mut Vec<Vector3<f64>>| -> usize {
            *ids.entry((q[0].to_bits(), q[1].to_bits(), k))
                .or_insert_with(|| {
                    nodes.push(map_point(r, g0, q, dpar[k]));
                    nodes.len() - 1
                })
        };
        let m = p + 1;
        let n_layers = depths.len() - 1;
        let mut elements = Vec::new();
        let mut layer_of = Vec::new();
        for grid in &grids {
            let (ni, nj) = ((grid.len() - 1) / p, (grid[0].len() - 1) / p);
            for c in 0..n_layers {
                for bj in 0..nj {
                    for bi in 0..ni {
                        let mut conn = Vec::with_capacity(m * m * m);
                        for kk in 0..m {
                            for jj in 0..m {
                                for ii in 0..m {
                                    let q = grid[p * bi + ii][p * bj + jj];
                                    conn.push(id(q, p * c + kk, &mut nodes));
                                }
                            }
                        }
                        elements.push(conn);
                        layer_of.push(c);
                    }
                }
            }
        }
        let k_grip = dpar.len() - 1;
        let grip: Vec<usize> = ids
            .iter()
            .filter(|(key, _)| key.2 == k_grip)
            .map(|(_, &n)| n)
            .collect();
        let mut grip_sorted = grip;
        grip_sorted.sort_unstable();
        let mut is_grip = vec![false; nodes.len()];
        grip_sorted.iter().for_each(|&n| is_grip[n] = true);

        let solid = HexBody::new("solid_3d", self.material, p, &nodes, elements.clone())?;
        let layers = depths.iter().filter(|&&d| d < self.cutoff).count();
        let contact: Vec<Vec<usize>> = elements
            .iter()
            .zip(&layer_of)
            .filter(|(_, &l)| l < layers)
            .map(|(c, _)| c.clone())
            .collect();
        let settings = HexAdhesionSettings {
            law: self.law,
            neighbour: RigidNeighbour3::Flat { height: 0.0 },
            gauss_plane: self.gauss_plane,
            gauss_depth: self.gauss_depth,
            cutoff: self.cutoff,
            curvature_factors: false,
        };
        let adhesion: Box<dyn Effect> = match self.formulation {
            Formulation::BodyForce => Box::new(HexBodyForce::new(settings, p, &nodes, contact)?),
            Formulation::Surface(density) => {
                let faces = elements
                    .iter()
                    .zip(&layer_of)
                    .filter(|(_, &l)| l == 0)
                    .map(|(c, _)| bottom_face(c, &nodes, p))
                    .collect();
                Box::new(HexSurfaceAdhesion::new(
                    settings, density, p, &nodes, faces,
                )?)
            }
        };
        let fixed = |d| Constraint {
            dof: d,
            motion: Motion::Fixed,
        };
        let mut cons = Vec::new();
        let mut driven = Vec::new();
        for (n, x) in nodes.iter().enumerate() {
            if is_grip[n] {
                cons.extend([fixed(dof(n, 0)), fixed(dof(n, 1)), fixed(dof(n, 2))]);
                driven.push(dof(n, 1));
                continue;
            }
            // the symmetry planes are exact zeros of the map (module docs)
            if x.x == 0.0 {
                cons.push(fixed(dof(n, 0)));
            }
            if x.z == 0.0 {
                cons.push(fixed(dof(n, 2)));
            }
        }
        let model = Model::with_layout(
            DofLayout::solid(),
            nodes,
            vec![Box::new(solid), adhesion],
            cons,
        )?;
        Ok(SphereModel3d {
            model,
            elements,
            driven,
            symmetry_factor: 4.0,
        })
    }
}

impl SphereModel3d {
    /// Reference node positions \[m\] (the model's).
    pub fn nodes(&self) -> &[Vector3<f64>] {
        match self.model.nodes() {
            Nodes::Spatial(x) => x,
            Nodes::Planar(_) => unreachable!("the 3-D sphere's model is built on spatial nodes"),
        }
    }
}

/// Grip displacements of a push-then-pull path: `0, -push/2, -push`, then `steps` equal steps of
/// `(push + pull) / steps` up to `+pull` (positive = away from the flat).
pub fn push_pull_targets(push: f64, pull: f64, steps: usize) -> Vec<f64> {
    let step = (push + pull) / steps as f64;
    let mut t = vec![0.0, -0.5 * push, -push];
    t.extend((1..=steps).map(|k| -push + step * k as f64));
    t
}

/// Load against approach of a displacement-controlled path: grip displacement `delta` \[m\] and the
/// whole body's load `P` \[N\] (the reaction times the symmetry factor; positive = pulling).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LoadCurve {
    /// Grip displacements \[m\].
    pub delta: Vec<f64>,
    /// Loads \[N\].
    pub load: Vec<f64>,
    /// How the path ended.
    pub end: super::path::PathEnd,
    /// Newton iterations in total.
    pub iterations: usize,
    /// Rejected (cut back) attempts.
    pub rejected: usize,
}

impl LoadCurve {
    /// The pull-off force: the largest load on the path \[N\].
    pub fn pulloff(&self) -> f64 {
        self.load.iter().copied().fold(f64::NEG_INFINITY, f64::max)
    }

    /// Load at grip displacement `delta` (linear interpolation; `None` outside the path).
    pub fn load_at(&self, delta: f64) -> Option<f64> {
        self.delta
            .windows(2)
            .zip(self.load.windows(2))
            .find_map(|(d, p)| {
                let (lo, hi) = (d[0].min(d[1]), d[0].max(d[1]));
                (delta >= lo && delta <= hi && hi > lo)
                    .then(|| p[0] + (p[1] - p[0]) * (delta - d[0]) / (d[1] - d[0]))
            })
    }
}

/// Follow `targets` with the grip of `model` from rest ([`super::path::follow_displacement`]) and
/// return the load curve, the reactions scaled by `factor` (4 for the quarter model, 1 for the
/// axisymmetric twin, whose forces are totals over the circumference).
pub fn load_curve(
    model: &Model,
    driven: &[usize],
    factor: f64,
    targets: &[f64],
    settings: &super::path::PathSettings,
) -> Result<LoadCurve> {
    let u0 = vec![0.0; model.n_dofs()];
    let path = super::path::follow_displacement(model, &u0, driven, targets, settings)?;
    Ok(LoadCurve {
        delta: path.points.iter().map(|p| p.delta).collect(),
        load: path.points.iter().map(|p| factor * p.reaction).collect(),
        end: path.end,
        iterations: path.iterations,
        rejected: path.rejected,
    })
}
