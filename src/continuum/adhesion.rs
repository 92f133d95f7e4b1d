//! The two CGCM formulations of paper Sec. 3 between a deformable solid and a rigid neighbour.
//!
//! **Body force** (paper eq. 3, 5). Body k stores the energy `Pi = int_Omega0 T(r(x)) dV` (`T` per
//! reference volume, see [`super::neighbour`]; exact for a rigid neighbour, `J_l = 1`). Its nodal
//! residual (internal minus external, [`crate::model`]) is
//!
//! ```text
//! r_a = dPi/dx_a = int_Omega0 N_a T'(r) n_p dV = -int_Omega0 N_a B(r) n_p dV      (paper eq. 5)
//! K_ab = int_Omega0 N_a N_b [T''(r) n_p n_p + T'(r) grad grad r] dV
//! ```
//!
//! with `B = -T'` the body force of eq. (3). `B` varies on the scale of `r0`, so the elements are
//! integrated with a dense Gauss rule (`gauss x gauss` points, chosen by the caller).
//!
//! **Surface traction** (paper eq. 4, 7). The body force is lumped onto the surface. With the
//! outward normal of body k times the current area element, `nu dxi = n_k da` (in 2-D
//! `nu = m(x) (t_y, -t_x)`, `t = dx/dxi`, `m` = thickness or `2 pi x` with the *current* radius), two
//! surface densities are offered ([`SurfaceDensity`]):
//!
//! ```text
//! Projected (paper eq. 7):  r_a = -int N_a T n_p theta_k dA = int N_a T n_p (n_p . nu) dxi,
//!                           theta_k = -(n_k . n_p) da/dA
//! Full:                     r_a =  int N_a T nu dxi     (the exact density -T n_k of body k)
//! ```
//!
//! `T` carries the curvature factors `f1`, `f2` of eq. (4) when asked (exact for a spherical
//! neighbour). The full density is the variation of `int_Omega T dv` (divergence theorem: exact for
//! the total force on any body, conservative, symmetric tangent); the projected density drops the
//! part of `-T n_k` tangential to `n_p`: it is not a gradient, and its tangent is unsymmetric.
//! Neither surface form sees the through-thickness strain of the interaction layer, which the body
//! force resolves (see [`crate::potential::curvature`] for the accuracy of the projection).
//!
//! **Cutoff**: an element (or edge) is skipped when all its nodes are farther than `cutoff` from
//! the neighbour; quadrature points beyond `cutoff` are skipped too. The neglected energy per area
//! is `W(cutoff)`, relative `(g0 / cutoff)^2` of the work of adhesion. **Failures**: a quadrature
//! point at `r <= 0` (inside the rigid neighbour) or at the sphere's centre returns an error, so
//! that Newton's step is cut back.

use super::neighbour::{energy_density, ProjectionFailure, ProjectionIn, RigidNeighbour};
use super::solid::{lagrange_1d, quad_points, Analysis, QuadPoint, WeightedShape};
use crate::model::{dof, Effect, EnergyKind, MatrixSink, State};
use crate::potential::HamakerLaw;
use crate::rod::shape::gauss_legendre;
use crate::{Error, Result};
use nalgebra::{Matrix2, SMatrix, SVector, Vector2};
use std::sync::atomic::{AtomicUsize, Ordering};

fn gap_error(what: &str, r: f64) -> Error {
    Error::NonFinite {
        what: format!("adhesion gap: {what} (r = {r:.3e} m)"),
        step: 0,
        time: 0.0,
        iteration: 0,
    }
}

fn project(neighbour: &RigidNeighbour, x: &Vector2<f64>) -> Result<super::Projection> {
    let p = neighbour.project(x).map_err(|e| match e {
        ProjectionFailure::AtCentre => gap_error("point at the sphere centre", f64::NAN),
    })?;
    if p.r.is_nan() || p.r <= 0.0 {
        return Err(gap_error("point inside the rigid neighbour", p.r));
    }
    Ok(p)
}

fn dofs_of(conn: &[usize]) -> Vec<usize> {
    node_dofs::<2>(conn)
}

fn current(reference: &[Vector2<f64>], conn: &[usize], u: &[f64]) -> Vec<Vector2<f64>> {
    current_positions(reference, conn, u)
}

fn min_gap(neighbour: &RigidNeighbour, xs: &[Vector2<f64>]) -> f64 {
    xs.iter()
        .map(|x| neighbour.project(x).map_or(f64::NEG_INFINITY, |p| p.r))
        .fold(f64::INFINITY, f64::min)
}

/// Common settings of both formulations.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AdhesionSettings {
    /// The coarse-grained law (A_H, r0).
    pub law: HamakerLaw,
    /// The rigid neighbour.
    pub neighbour: RigidNeighbour,
    /// Gauss points per direction.
    pub gauss: usize,
    /// Cutoff distance \[m\].
    pub cutoff: f64,
    /// Use the curvature factors f1, f2 of a spherical neighbour (eq. 4).
    pub curvature_factors: bool,
}

impl AdhesionSettings {
    fn validate(&self) -> Result<()> {
        self.neighbour.validate()?;
        crate::error::require_positive("adhesion.cutoff", self.cutoff, "m")?;
        if self.gauss == 0 {
            return Err(Error::invalid("adhesion.gauss", 0, "must be at least 1"));
        }
        Ok(())
    }
}

/// The body-force formulation (paper eq. 3, 5) over volume elements against a rigid neighbour
/// in `D` dimensions, with settings `S` and volume quadrature points `Q`: [`BodyForceAdhesion`]
/// in 2-D, [`super::hex_adhesion::HexBodyForce`] in 3-D.
#[derive(Debug)]
pub struct RigidBodyForce<S, Q, const D: usize> {
    settings: S,
    elements: Vec<Vec<usize>>,
    points: Vec<Vec<Q>>,
    reference: Vec<SVector<f64, D>>,
    active: AtomicUsize,
}

/// The body-force formulation (paper eq. 3, 5) over a set of 2-D volume elements.
pub type BodyForceAdhesion = RigidBodyForce<AdhesionSettings, QuadPoint, 2>;

impl<S, Q, const D: usize> RigidBodyForce<S, Q, D> {
    /// The effect on `elements` (node indices into the reference `nodes`) with the quadrature
    /// points of each element.
    pub(crate) fn from_parts(
        settings: S,
        elements: Vec<Vec<usize>>,
        points: Vec<Vec<Q>>,
        nodes: &[SVector<f64, D>],
    ) -> Self {
        RigidBodyForce {
            settings,
            elements,
            points,
            reference: nodes.to_vec(),
            active: AtomicUsize::new(0),
        }
    }
}

impl<S: RigidAdhesion<D>, Q: WeightedShape, const D: usize> RigidBodyForce<S, Q, D> {
    /// Every element with a node within the cutoff gives `out` its dofs, energy, residual and
    /// (when asked) tangent.
    fn evaluate(
        &self,
        s: &State,
        mut out: impl FnMut(&[usize], f64, &[f64], Option<&[f64]>),
        with_k: bool,
    ) -> Result<()> {
        let mut active = 0;
        for (e, conn) in self.elements.iter().enumerate() {
            let xc = current_positions(&self.reference, conn, s.u);
            if self.settings.least_gap(&xc) > self.settings.law_cutoff_curvature().1 {
                continue;
            }
            active += 1;
            let (energy, fe, ke) =
                body_force_element(&self.settings, &xc, &self.points[e], with_k)?;
            out(
                &node_dofs::<D>(conn),
                energy,
                &fe,
                with_k.then_some(&ke[..]),
            );
        }
        self.active.store(active, Ordering::Relaxed);
        Ok(())
    }
}

impl BodyForceAdhesion {
    /// Body force on `elements` (order 1 or 2, node indices into the reference `nodes`).
    pub fn new(
        settings: AdhesionSettings,
        analysis: Analysis,
        order: usize,
        nodes: &[Vector2<f64>],
        elements: Vec<Vec<usize>>,
    ) -> Result<Self> {
        settings.validate()?;
        let points = elements
            .iter()
            .map(|c| {
                let xe: Vec<_> = c.iter().map(|&a| nodes[a]).collect();
                quad_points(order, &xe, settings.gauss, &analysis)
            })
            .collect();
        Ok(RigidBodyForce::from_parts(
            settings, elements, points, nodes,
        ))
    }
}

/// Zeroed element buffers: the force (`nd`) and, when asked, the tangent (`nd x nd`, row-major;
/// empty otherwise).
pub(crate) fn element_buffers(nd: usize, with_tangent: bool) -> (Vec<f64>, Vec<f64>) {
    let k = if with_tangent {
        vec![0.0; nd * nd]
    } else {
        Vec::new()
    };
    (vec![0.0; nd], k)
}

/// What the body-force loop needs of the settings of a CGCM effect against a rigid neighbour in
/// `D` dimensions ([`AdhesionSettings`] in 2-D, [`super::hex_adhesion::HexAdhesionSettings`] in
/// 3-D).
pub trait RigidAdhesion<const D: usize>: std::fmt::Debug + Send + Sync {
    /// The effect name of the body force with these settings.
    const BODY_FORCE_NAME: &'static str;
    /// The coarse-grained law, the cutoff distance \[m\] and whether the curvature factors f1, f2
    /// of a spherical neighbour are used.
    fn law_cutoff_curvature(&self) -> (&HamakerLaw, f64, bool);
    /// The least distance of the points `xc` to the neighbour (`-inf` if one is at the sphere's
    /// centre).
    fn least_gap(&self, xc: &[SVector<f64, D>]) -> f64;
    /// The projection of a quadrature point: an error at the sphere's centre or inside the
    /// neighbour (`r <= 0`), so that Newton's step is cut back.
    fn project_point(&self, x: &SVector<f64, D>) -> Result<ProjectionIn<D>>;
}

impl RigidAdhesion<2> for AdhesionSettings {
    const BODY_FORCE_NAME: &'static str = "adhesion_body_force";
    fn law_cutoff_curvature(&self) -> (&HamakerLaw, f64, bool) {
        (&self.law, self.cutoff, self.curvature_factors)
    }
    fn least_gap(&self, xc: &[Vector2<f64>]) -> f64 {
        min_gap(&self.neighbour, xc)
    }
    fn project_point(&self, x: &Vector2<f64>) -> Result<ProjectionIn<2>> {
        project(&self.neighbour, x)
    }
}

/// The model dofs of the first `D` displacement components of the nodes `conn`, ordered `D a + i`.
pub(crate) fn node_dofs<const D: usize>(conn: &[usize]) -> Vec<usize> {
    conn.iter()
        .flat_map(|&a| (0..D).map(move |i| dof(a, i)))
        .collect()
}

/// Current positions `X_a + u_a` of the nodes `conn` (the first `D` dofs of each node).
pub(crate) fn current_positions<const D: usize>(
    reference: &[SVector<f64, D>],
    conn: &[usize],
    u: &[f64],
) -> Vec<SVector<f64, D>> {
    conn.iter()
        .map(|&a| reference[a] + SVector::<f64, D>::from_fn(|i, _| u[dof(a, i)]))
        .collect()
}

/// Energy, residual `fe` (`D m`, ordered `D a + i`) and, when asked, tangent `ke` (row-major) of
/// the body force on one element of `m` nodes at the current positions `xc`, integrated over
/// `points`. Points beyond the cutoff add nothing.
fn body_force_element<const D: usize>(
    settings: &impl RigidAdhesion<D>,
    xc: &[SVector<f64, D>],
    points: &[impl WeightedShape],
    with_k: bool,
) -> Result<(f64, Vec<f64>, Vec<f64>)> {
    let (law, cutoff, curvature_factors) = settings.law_cutoff_curvature();
    let m = xc.len();
    let nd = D * m;
    let (mut fe, mut ke) = element_buffers(nd, with_k);
    let mut energy = 0.0;
    for q in points {
        let (n, weight) = (q.shape(), q.weight());
        let x: SVector<f64, D> = xc.iter().zip(n).map(|(xa, na)| xa * *na).sum();
        let p = settings.project_point(&x)?;
        if p.r > cutoff {
            continue;
        }
        let [t, t1, t2] = energy_density(law, p.r, p.radius, curvature_factors);
        energy += t * weight;
        let g = p.normal;
        for a in 0..m {
            let wa = n[a] * weight * t1;
            for i in 0..D {
                fe[D * a + i] += wa * g[i];
            }
        }
        if with_k {
            let h: SMatrix<f64, D, D> = t2 * g * g.transpose() + t1 * p.hessian;
            for a in 0..m {
                for b in 0..m {
                    let w = n[a] * n[b] * weight;
                    for i in 0..D {
                        let row = (D * a + i) * nd + D * b;
                        for j in 0..D {
                            ke[row + j] += w * h[(i, j)];
                        }
                    }
                }
            }
        }
    }
    Ok((energy, fe, ke))
}

/// Element contribution `(dofs, energy, fe, ke)` of a CGCM effect that evaluates element by element.
pub(crate) type ElementOut<'o> = dyn FnMut(&[usize], f64, &[f64], Option<&[f64]>) + 'o;

/// `Effect::assemble` of an element-by-element CGCM effect (body force in 2-D, 3-D and against a
/// deformable body): scatter every contribution into the residual and, when asked, the matrix.
pub(crate) fn assemble_elements(
    r: &mut [f64],
    k: Option<&mut MatrixSink>,
    evaluate: impl FnOnce(&mut ElementOut, bool) -> Result<()>,
) -> Result<()> {
    let with_k = k.is_some();
    let mut sink = k;
    let mut out = |dofs: &[usize], _: f64, fe: &[f64], ke: Option<&[f64]>| {
        for (i, &d) in dofs.iter().enumerate() {
            r[d] += fe[i];
        }
        if let (Some(sk), Some(ke)) = (sink.as_deref_mut(), ke) {
            sk.add_block(dofs, ke);
        }
    };
    evaluate(&mut out, with_k)
}

/// `Effect::energy` of an element-by-element CGCM effect: the sum of the element energies.
pub(crate) fn adhesion_energy(
    evaluate: impl FnOnce(&mut ElementOut) -> Result<()>,
) -> Option<(EnergyKind, f64)> {
    let mut w = 0.0;
    evaluate(&mut |_, e, _, _| w += e).ok()?;
    Some((EnergyKind::Adhesion, w))
}

impl<S: RigidAdhesion<D>, Q: WeightedShape, const D: usize> Effect for RigidBodyForce<S, Q, D> {
    fn name(&self) -> &str {
        S::BODY_FORCE_NAME
    }

    fn connectivity(&self, groups: &mut Vec<Vec<usize>>) {
        groups.extend(self.elements.iter().map(|c| node_dofs::<D>(c)));
    }

    fn assemble(&self, s: &State, r: &mut [f64], k: Option<&mut MatrixSink>) -> Result<()> {
        assemble_elements(r, k, |out, with_k| self.evaluate(s, out, with_k))
    }

    fn energy(&self, s: &State) -> Option<(EnergyKind, f64)> {
        adhesion_energy(|out| self.evaluate(s, out, false))
    }

    fn active_count(&self) -> Option<usize> {
        Some(self.active.load(Ordering::Relaxed))
    }
}

/// Which surface density the surface formulation integrates (see module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SurfaceDensity {
    /// Paper eq. (7): `T n_p theta_k`, along the neighbour's normal.
    Projected,
    /// The exact density `-T n_k` (conservative).
    Full,
}

/// The check of a surface formulation's boundary edges: `order + 1` nodes each (the error names
/// the edge as `field[e]`).
pub(crate) fn check_edge_nodes(field: &str, edges: &[Vec<usize>], order: usize) -> Result<()> {
    if let Some((e, c)) = edges.iter().enumerate().find(|(_, c)| c.len() != order + 1) {
        return Err(Error::invalid(
            format!("{field}[{e}]"),
            format!("{c:?}"),
            format!("needs {} nodes", order + 1),
        ));
    }
    Ok(())
}

/// The boundary edges of a 2-D surface formulation ([`SurfaceAdhesion`],
/// [`super::pair_surface::SurfacePairAdhesion`]): the density, the kinematics, `order + 1` nodes
/// per edge, the reference nodes and the Gauss rule along an edge.
#[derive(Debug)]
pub(crate) struct SurfaceEdges {
    pub(crate) density: SurfaceDensity,
    pub(crate) analysis: Analysis,
    pub(crate) order: usize,
    pub(crate) edges: Vec<Vec<usize>>,
    pub(crate) reference: Vec<Vector2<f64>>,
    pub(crate) gauss: (Vec<f64>, Vec<f64>),
}

impl SurfaceEdges {
    /// The edges with a `gauss`-point rule.
    pub(crate) fn new(
        density: SurfaceDensity,
        analysis: Analysis,
        order: usize,
        nodes: &[Vector2<f64>],
        edges: Vec<Vec<usize>>,
        gauss: usize,
    ) -> Self {
        SurfaceEdges {
            density,
            analysis,
            order,
            edges,
            reference: nodes.to_vec(),
            gauss: gauss_legendre(gauss),
        }
    }

    /// Shape values `N_a`, parent derivatives `dN_a/dxi`, position `x` and tangent `t = dx/dxi`
    /// at `xi` of an edge with current nodes `xc`.
    pub(crate) fn point(
        &self,
        xi: f64,
        xc: &[Vector2<f64>],
    ) -> ([f64; 3], [f64; 3], Vector2<f64>, Vector2<f64>) {
        let (mut n, mut dn) = ([0.0; 3], [0.0; 3]);
        lagrange_1d(self.order, xi, &mut n, &mut dn);
        let mut x = Vector2::zeros();
        let mut t = Vector2::zeros();
        for a in 0..self.order + 1 {
            x += n[a] * xc[a];
            t += dn[a] * xc[a];
        }
        (n, dn, x, t)
    }
}

/// The surface-traction formulation (paper eq. 4, 7) over boundary edges.
#[derive(Debug)]
pub struct SurfaceAdhesion {
    settings: AdhesionSettings,
    surface: SurfaceEdges,
    active: AtomicUsize,
}

impl SurfaceAdhesion {
    /// Surface traction on `edges` (`order + 1` nodes each, ascending along the edge, the body on
    /// the left).
    pub fn new(
        settings: AdhesionSettings,
        density: SurfaceDensity,
        analysis: Analysis,
        order: usize,
        nodes: &[Vector2<f64>],
        edges: Vec<Vec<usize>>,
    ) -> Result<Self> {
        settings.validate()?;
        check_edge_nodes("surface.edges", &edges, order)?;
        Ok(SurfaceAdhesion {
            settings,
            surface: SurfaceEdges::new(density, analysis, order, nodes, edges, settings.gauss),
            active: AtomicUsize::new(0),
        })
    }
}

impl Effect for SurfaceAdhesion {
    fn name(&self) -> &str {
        "adhesion_surface"
    }

    fn connectivity(&self, groups: &mut Vec<Vec<usize>>) {
        groups.extend(self.surface.edges.iter().map(|c| dofs_of(c)));
    }

    fn assemble(&self, s: &State, r: &mut [f64], k: Option<&mut MatrixSink>) -> Result<()> {
        let st = &self.settings;
        let with_k = k.is_some();
        let mut sink = k;
        let sf = &self.surface;
        let m = sf.order + 1;
        let nd = 2 * m;
        let rot = Matrix2::new(0.0, 1.0, -1.0, 0.0); // nu = m(x) rot t
        let mut active = 0;
        for conn in &sf.edges {
            let xc = current(&sf.reference, conn, s.u);
            if min_gap(&st.neighbour, &xc) > st.cutoff {
                continue;
            }
            active += 1;
            let (mut fe, mut ke) = element_buffers(nd, with_k);
            for (xi, wg) in sf.gauss.0.iter().zip(&sf.gauss.1) {
                let (n, dn, x, t) = sf.point(*xi, &xc);
                let p = project(&st.neighbour, &x)?;
                if p.r > st.cutoff {
                    continue;
                }
                let [tr, t1, _] = energy_density(&st.law, p.r, p.radius, st.curvature_factors);
                let meas = sf.analysis.measure(x.x);
                let dmeas = sf.analysis.measure_derivative();
                let rt = rot * t;
                let nu = meas * rt;
                let np = p.normal;
                let sproj = np.dot(&nu);
                let v = match sf.density {
                    SurfaceDensity::Full => tr * nu,
                    SurfaceDensity::Projected => tr * sproj * np,
                };
                for a in 0..m {
                    fe[2 * a] += wg * n[a] * v.x;
                    fe[2 * a + 1] += wg * n[a] * v.y;
                }
                if !with_k {
                    continue;
                }
                for b in 0..m {
                    // d nu / d x_b (2x2): meas dN_b rot + rt (dmeas N_b e_x)^T
                    let mut dnu = meas * dn[b] * rot;
                    dnu[(0, 0)] += rt.x * dmeas * n[b];
                    dnu[(1, 0)] += rt.y * dmeas * n[b];
                    let dv: Matrix2<f64> = match sf.density {
                        SurfaceDensity::Full => t1 * n[b] * nu * np.transpose() + tr * dnu,
                        SurfaceDensity::Projected => {
                            let dnp = n[b] * p.hessian;
                            let ds = n[b] * (p.hessian * nu).transpose() + np.transpose() * dnu;
                            t1 * n[b] * sproj * np * np.transpose()
                                + tr * np * ds
                                + tr * sproj * dnp
                        }
                    };
                    for a in 0..m {
                        let w = wg * n[a];
                        for i in 0..2 {
                            for j in 0..2 {
                                ke[(2 * a + i) * nd + 2 * b + j] += w * dv[(i, j)];
                            }
                        }
                    }
                }
            }
            let dofs = dofs_of(conn);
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
