//! The CGCM between a 3-D body of hexahedra and a rigid neighbour: the body force (paper eq. 3, 5,
//! [`HexBodyForce`]) and the surface traction (paper eq. 4, 7, [`HexSurfaceAdhesion`], documented
//! on the type).
//!
//! The 3-D form of [`super::adhesion::BodyForceAdhesion`]. Body k stores the energy
//! `Pi = int_Omega0 T(r(x)) dV` with the coarse-grained density `T` per reference volume of body k
//! ([`super::neighbour::energy_density`]; the neighbour is rigid, so its `J_l = 1` and the
//! integral over it is done in closed form inside `T`; the body's own `J` enters through
//! `beta_k dv = beta_k0 dV`, i.e. integrating over the reference volume). With `n_p = grad r` and
//! `H = grad grad r` of the closest-point projection [`RigidNeighbour3::project`]:
//!
//! ```text
//! r_a  = dPi/dx_a = int_Omega0 N_a T'(r) n_p dV = -int_Omega0 N_a B(r) n_p dV     (paper eq. 5)
//! K_ab = int_Omega0 N_a N_b [T''(r) n_p n_p^T + T'(r) H] dV                       (3x3 blocks)
//! ```
//!
//! `B = -T'` varies on the scale of `r0`, which is much shorter across the contact layer than
//! along it, so the quadrature count is anisotropic: `gauss_plane` points along the first two
//! parent axes and `gauss_depth` along the third (the meshes of [`super::hex_sphere`] put the
//! depth on the third axis). **Cutoff**: an element is skipped when all its nodes are farther than
//! `cutoff` from the neighbour, and a quadrature point beyond `cutoff` is skipped. **Failures**: a
//! quadrature point at `r <= 0` (inside the rigid neighbour) or at the sphere's centre returns an
//! error, so that Newton's step is cut back.

use super::hex::{check_hex_elements, hex_current, hex_dofs, hex_points, HexPoint};
use super::neighbour::{energy_density, validate_flat, validate_sphere};
use crate::model::{Effect, MatrixSink, State};
use crate::potential::HamakerLaw;
use crate::{Error, Result};
use nalgebra::{Matrix3, Vector3};
use std::sync::atomic::{AtomicUsize, Ordering};

/// A rigid neighbour of a 3-D body.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum RigidNeighbour3 {
    /// The half-space `y < height` (outward normal `+y`).
    Flat {
        /// Height y_s of the surface \[m\].
        height: f64,
    },
    /// A ball of centre `centre` and `radius`.
    Sphere {
        /// Centre \[m\].
        centre: [f64; 3],
        /// Radius \[m\].
        radius: f64,
    },
}

/// Closest-point projection onto a 3-D neighbour.
pub type Projection3 = super::neighbour::ProjectionIn<3>;

impl RigidNeighbour3 {
    /// Check the parameters (finite; positive radius).
    pub fn validate(&self) -> Result<()> {
        match *self {
            RigidNeighbour3::Flat { height } => validate_flat(height),
            RigidNeighbour3::Sphere { centre, radius } => validate_sphere(&centre, radius),
        }
    }

    /// Projection of `x`; `None` at the sphere's centre (no unique closest point).
    pub fn project(&self, x: &Vector3<f64>) -> Option<Projection3> {
        match *self {
            RigidNeighbour3::Flat { height } => Some(Projection3 {
                r: x.y - height,
                normal: Vector3::y(),
                hessian: Matrix3::zeros(),
                radius: f64::INFINITY,
            }),
            RigidNeighbour3::Sphere { centre, radius } => {
                let d = x - Vector3::from(centre);
                let s = d.norm();
                if s <= 1e-12 * radius {
                    return None;
                }
                let n = d / s;
                Some(Projection3 {
                    r: s - radius,
                    normal: n,
                    hessian: (Matrix3::identity() - n * n.transpose()) / s,
                    radius,
                })
            }
        }
    }

    /// The projection of a quadrature point `x`: an error (so that Newton's step is cut back) at
    /// the sphere's centre or inside the neighbour (`r <= 0`).
    fn project_outside(&self, x: &Vector3<f64>) -> Result<Projection3> {
        let p = self
            .project(x)
            .ok_or_else(|| gap_error("point at the sphere centre", f64::NAN))?;
        if p.r.is_nan() || p.r <= 0.0 {
            return Err(gap_error("point inside the rigid neighbour", p.r));
        }
        Ok(p)
    }

    /// The least distance of the points `xc` to the neighbour (`-inf` if one is at the sphere's
    /// centre): an element or face whose nodes are all beyond the cutoff is skipped.
    fn least_gap(&self, xc: &[Vector3<f64>]) -> f64 {
        xc.iter()
            .map(|x| self.project(x).map_or(f64::NEG_INFINITY, |p| p.r))
            .fold(f64::INFINITY, f64::min)
    }
}

/// Settings of the 3-D body-force adhesion.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HexAdhesionSettings {
    /// The coarse-grained law (A_H, r0).
    pub law: HamakerLaw,
    /// The rigid neighbour.
    pub neighbour: RigidNeighbour3,
    /// Gauss points along the first two parent axes.
    pub gauss_plane: usize,
    /// Gauss points along the third parent axis (across the contact layer).
    pub gauss_depth: usize,
    /// Cutoff distance \[m\].
    pub cutoff: f64,
    /// Use the curvature factors f1, f2 of a spherical neighbour (paper eq. 4).
    pub curvature_factors: bool,
}

impl super::adhesion::RigidAdhesion<3> for HexAdhesionSettings {
    const BODY_FORCE_NAME: &'static str = "adhesion_body_force_3d";
    fn law_cutoff_curvature(&self) -> (&HamakerLaw, f64, bool) {
        (&self.law, self.cutoff, self.curvature_factors)
    }
    fn least_gap(&self, xc: &[Vector3<f64>]) -> f64 {
        self.neighbour.least_gap(xc)
    }
    fn project_point(&self, x: &Vector3<f64>) -> Result<Projection3> {
        self.neighbour.project_outside(x)
    }
}

fn gap_error(what: &str, r: f64) -> Error {
    Error::NonFinite {
        what: format!("adhesion gap: {what} (r = {r:.3e} m)"),
        step: 0,
        time: 0.0,
        iteration: 0,
    }
}

/// The body-force formulation (paper eq. 3, 5) over hexahedra (module docs).
pub type HexBodyForce = super::adhesion::RigidBodyForce<HexAdhesionSettings, HexPoint, 3>;

impl HexBodyForce {
    /// Body force on `elements` (order 1 or 2, node indices into the reference `nodes`).
    pub fn new(
        settings: HexAdhesionSettings,
        order: usize,
        nodes: &[Vector3<f64>],
        elements: Vec<Vec<usize>>,
    ) -> Result<Self> {
        settings.neighbour.validate()?;
        crate::error::require_positive("adhesion.cutoff", settings.cutoff, "m")?;
        for (field, g) in [
            ("adhesion.gauss_plane", settings.gauss_plane),
            ("adhesion.gauss_depth", settings.gauss_depth),
        ] {
            if g == 0 {
                return Err(Error::invalid(field, g, "must be at least 1"));
            }
        }
        check_hex_elements("adhesion", order, nodes.len(), &elements)?;
        let counts = [
            settings.gauss_plane,
            settings.gauss_plane,
            settings.gauss_depth,
        ];
        let mut points = Vec::with_capacity(elements.len());
        for (e, conn) in elements.iter().enumerate() {
            let xe: Vec<_> = conn.iter().map(|&a| nodes[a]).collect();
            points.push(hex_points(order, &xe, counts).ok_or_else(|| {
                Error::invalid(
                    format!("adhesion.elements[{e}]"),
                    format!("{conn:?}"),
                    "must not be degenerate",
                )
            })?);
        }
        Ok(HexBodyForce::from_parts(settings, elements, points, nodes))
    }
}

/// `[a]_x`, the matrix of `b -> a x b`.
fn cross_matrix(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// The surface-traction formulation (paper eq. 4, 7) over boundary faces of hexahedra.
///
/// A face has `(p + 1)^2` nodes, lexicographic on its parent square `(xi, eta)`, oriented so that
/// `nu = dx/dxi x dx/deta` (the current area element times the outward normal of body k,
/// `nu dxi deta = n_k da`) points out of the body. The densities are those of the 2-D
/// [`super::adhesion::SurfaceAdhesion`]:
///
/// ```text
/// Projected (paper eq. 7):  r_a = int N_a T (n_p . nu) n_p dxi deta
/// Full:                     r_a = int N_a T nu dxi deta
/// ```
///
/// with tangents from `d nu / d x_b = dN_b/deta [t_xi]_x - dN_b/dxi [t_eta]_x` (`[a]_x b = a x b`),
/// `d n_p / d x_b = N_b H`, `dT / d x_b = T' N_b n_p^T`. `gauss_plane^2` points per face
/// (`gauss_depth` is unused). The cutoff and the failures are as for the body force.
#[derive(Debug)]
pub struct HexSurfaceAdhesion {
    settings: HexAdhesionSettings,
    density: super::adhesion::SurfaceDensity,
    order: usize,
    faces: Vec<Vec<usize>>,
    reference: Vec<Vector3<f64>>,
    /// Per Gauss point: weight, shape values, parent derivatives.
    rule: Vec<(f64, Vec<f64>, Vec<[f64; 2]>)>,
    active: AtomicUsize,
}

impl HexSurfaceAdhesion {
    /// Surface traction on `faces` (see the type's docs for the node order and orientation).
    pub fn new(
        settings: HexAdhesionSettings,
        density: super::adhesion::SurfaceDensity,
        order: usize,
        nodes: &[Vector3<f64>],
        faces: Vec<Vec<usize>>,
    ) -> Result<Self> {
        settings.neighbour.validate()?;
        crate::error::require_positive("adhesion.cutoff", settings.cutoff, "m")?;
        if settings.gauss_plane == 0 {
            return Err(Error::invalid(
                "adhesion.gauss_plane",
                0,
                "must be at least 1",
            ));
        }
        if !(1..=2).contains(&order) {
            return Err(Error::invalid("adhesion.order", order, "must be 1 or 2"));
        }
        let m = (order + 1) * (order + 1);
        for (e, c) in faces.iter().enumerate() {
            if c.len() != m || c.iter().any(|&a| a >= nodes.len()) {
                return Err(Error::invalid(
                    format!("surface.faces[{e}]"),
                    format!("{c:?}"),
                    format!("needs {m} node indices below {}", nodes.len()),
                ));
            }
        }
        let (g, w) = crate::rod::shape::gauss_legendre(settings.gauss_plane);
        let mut rule = Vec::new();
        for (gj, wj) in g.iter().zip(&w) {
            for (gi, wi) in g.iter().zip(&w) {
                let mut n = vec![0.0; m];
                let mut dn = vec![[0.0; 2]; m];
                super::solid::quad_shape(order, *gi, *gj, &mut n, &mut dn);
                rule.push((wi * wj, n, dn));
            }
        }
        Ok(HexSurfaceAdhesion {
            settings,
            density,
            order,
            faces,
            reference: nodes.to_vec(),
            rule,
            active: AtomicUsize::new(0),
        })
    }

    /// Element order of the faces.
    pub fn order(&self) -> usize {
        self.order
    }
}

impl Effect for HexSurfaceAdhesion {
    fn name(&self) -> &str {
        "adhesion_surface_3d"
    }

    fn connectivity(&self, groups: &mut Vec<Vec<usize>>) {
        groups.extend(self.faces.iter().map(|c| hex_dofs(c)));
    }

    fn assemble(&self, s: &State, r: &mut [f64], k: Option<&mut MatrixSink>) -> Result<()> {
        use super::adhesion::SurfaceDensity;
        let st = &self.settings;
        let with_k = k.is_some();
        let mut sink = k;
        let mut active = 0;
        for conn in &self.faces {
            let xc = hex_current(&self.reference, conn, s.u);
            if st.neighbour.least_gap(&xc) > st.cutoff {
                continue;
            }
            active += 1;
            let m = conn.len();
            let nd = 3 * m;
            let (mut fe, mut ke) = super::adhesion::element_buffers(nd, with_k);
            for (wg, n, dn) in &self.rule {
                let mut x = Vector3::zeros();
                let (mut t1, mut t2) = (Vector3::zeros(), Vector3::zeros());
                for a in 0..m {
                    x += n[a] * xc[a];
                    t1 += dn[a][0] * xc[a];
                    t2 += dn[a][1] * xc[a];
                }
                let p = st.neighbour.project_outside(&x)?;
                if p.r > st.cutoff {
                    continue;
                }
                let [tr, tp, _] = energy_density(&st.law, p.r, p.radius, st.curvature_factors);
                let nu = t1.cross(&t2);
                let np = p.normal;
                let sproj = np.dot(&nu);
                let v = match self.density {
                    SurfaceDensity::Full => tr * nu,
                    SurfaceDensity::Projected => tr * sproj * np,
                };
                for a in 0..m {
                    for i in 0..3 {
                        fe[3 * a + i] += wg * n[a] * v[i];
                    }
                }
                if !with_k {
                    continue;
                }
                let (c1, c2) = (cross_matrix(&t1), cross_matrix(&t2));
                for b in 0..m {
                    let dnu = dn[b][1] * c1 - dn[b][0] * c2;
                    let dv: Matrix3<f64> = match self.density {
                        SurfaceDensity::Full => tp * n[b] * nu * np.transpose() + tr * dnu,
                        SurfaceDensity::Projected => {
                            let ds = n[b] * (p.hessian * nu).transpose() + np.transpose() * dnu;
                            tp * n[b] * sproj * np * np.transpose()
                                + tr * np * ds
                                + tr * sproj * n[b] * p.hessian
                        }
                    };
                    for a in 0..m {
                        let w = wg * n[a];
                        for i in 0..3 {
                            let row = (3 * a + i) * nd + 3 * b;
                            for j in 0..3 {
                                ke[row + j] += w * dv[(i, j)];
                            }
                        }
                    }
                }
            }
            let dofs = hex_dofs(conn);
            for (i, &d) in dofs.iter().enumerate() {
                r[d] += fe[i];
            }
            if let Some(sk) = sink.as_deref_mut() {
                sk.add_block(&dofs, &ke);
            }
        }
        self.active.store(active, Ordering::Relaxed);
        Ok(())
    }

    fn active_count(&self) -> Option<usize> {
        Some(self.active.load(Ordering::Relaxed))
    }
}
