//! The 3-D geometrically exact rod element (Simo 1985; Simo and Vu-Quoc 1986) with the
//! objective interpolation of rotations of Crisfield and Jelenic (1999).
//!
//! # Configuration and dofs
//! Each node `I` carries a position `x_I` and a rotation `Lambda_I = [a1 a2 a3]` (unit quaternion
//! `q_I`, the section's directors). The element dofs are, node by node in element order (end,
//! end, interior, [`crate::rod::shape`]), `(du_x, du_y, du_z, dpsi_x, dpsi_y, dpsi_z)`: an
//! additive increment of the position and a *spatial* incremental rotation vector, applied
//! multiplicatively, `x_I <- x_I + du_I`, `Lambda_I <- exp(hat(dpsi_I)) Lambda_I`. The internal
//! force and the tangent are the first and second variations at the current state with respect
//! to these increments (at `du = dpsi = 0`), so the state is the set of nodal positions and
//! rotations ([`super::statics::Rod3State`]), not a dof vector.
//!
//! # Interpolation (Crisfield and Jelenic 1999; Jelenic and Crisfield 1999)
//! A reference rotation is built from two nodes `(i, j)` of the element, the two middle ones
//! (Crisfield and Jelenic 1999's choice `I = floor((n + 1)/2)`, `J = floor((n + 2)/2)` for `n`
//! nodes numbered along the element): in this element's node order (end, end, interior) `(0, 1)`
//! for order 1, `(2, 2)` for order 2 (the midside node), `(2, 3)` for order 3:
//!
//! ```text
//! Lambda_r = Lambda_i exp(1/2 log(Lambda_i^T Lambda_j))
//! psi_I    = log(Lambda_r^T Lambda_I)              nodal rotations relative to Lambda_r
//! psi(S)   = sum N_I(S) psi_I                       Lagrange interpolation of the local vectors
//! Lambda(S) = Lambda_r exp(hat(psi(S)))
//! phi(S)   = sum N_I(S) x_I
//! ```
//!
//! The local vectors `psi_I` do not change when all nodal rotations are multiplied from the left
//! by a constant rotation (a rigid rotation of the rod), so the strains below are objective, and
//! they depend only on the current nodal rotations, not on the history of increments, so the
//! element is path independent (`tests/rod3d.rs`). Interpolating the total or incremental
//! rotation vectors instead loses both (Crisfield and Jelenic 1999).
//!
//! # Strains, energy
//! Material strains (Simo 1985; Simo and Vu-Quoc 1986), measured from the
//! reference state so an initially curved or twisted rod is stress free:
//!
//! ```text
//! Gamma = Lambda^T phi' - Gamma_0                  axial (1) and shear (2, 3)     [-]
//! K     = axial(Lambda^T Lambda') - K_0 = T(psi) psi' - K_0   torsion (1), bending (2, 3)  [1/m]
//! ```
//!
//! with `T` the tangent operator of [`super::rotation`] (`Lambda_r` is constant on the element)
//! and `Gamma_0`, `K_0` the same expressions in the reference configuration. `(.)' = d/dS` with
//! `dS = |X_xi| dxi` along the interpolated reference curve. The strain energy is
//! `Pi = 1/2 int (Gamma . C_N Gamma + K . C_M K) dS`, `C_N = diag(EA, kGA2, kGA3)`,
//! `C_M = diag(GJ, EI2, EI3)` ([`super::section`]), integrated with *reduced* Gauss integration,
//! p points for order p, as the planar element (removes shear and membrane locking).
//!
//! # Internal force and consistent tangent
//! The internal force `f` is the gradient of the discrete energy `Pi_h(du, dpsi) = Pi(x_I +
//! du_I, exp(dpsi_I) Lambda_I)` at `du = dpsi = 0` (for a node's rotation dofs, the spatial
//! moment conjugate to `dpsi`). Its tangent under the multiplicative update is not the energy's
//! Hessian `H`: since `exp(eta) exp(dpsi) = exp(eta + dpsi + 1/2 eta x dpsi + ...)`,
//!
//! ```text
//! K = d f(exp(dpsi) Lambda) / d dpsi = H - 1/2 hat(f_I^psi)     on each node's rotation block
//! ```
//!
//! so `K` is unsymmetric away from equilibrium; assembled, the skew part is `-1/2 hat` of the
//! nodal moment residual, which vanishes at equilibrium for nodes without an applied moment
//! (a node loaded by a dead moment keeps it: a dead moment is not conservative in 3-D).
//!
//! **The internal force in closed form** ([`Rod3Element::internal_force`]; derived here, checked
//! below). At a quadrature point, with `Lambda = Lambda_r exp(psi_h)`, `psi_h = sum N_I psi_I`,
//! `psi_h' = sum N_I' psi_I`, the raw strains `g = Lambda^T phi'` and `k = T(psi_h) psi_h'`, and
//! the material resultants times the weight, `N = C_N (g - Gamma_0) dS`, `M = C_M (k - K_0)
//! dS`: perturb the section by a spatial spin `theta_r` of the reference rotation and by `dpsi_h`
//! of the interpolated vector, `Lambda -> exp(theta_r) Lambda exp(W)`, `W = T(psi_h) dpsi_h`
//! (material, [`super::rotation`]). Then
//!
//! ```text
//! d Gamma = Lambda^T d phi' + g x (W + Lambda^T theta_r)
//! d K     = W' + k x W,   W' = T(psi_h) dpsi_h' + D T(psi_h)[psi_h'] dpsi_h
//! d Pi_p  = n . d phi' + P . dpsi_h + Q . dpsi_h' + (Lambda (N x g)) . theta_r
//! n = Lambda N,  P = T^T (N x g + M x k) + (D T(psi_h)[psi_h'])^T M,  Q = T^T M
//! ```
//!
//! (`k` does not change with `theta_r`: the curvature is objective). The local vectors vary as
//! `dpsi_I = T(psi_I)^-T Lambda_r^T (dpsi_spatial,I - theta_r)` (a spin of `exp(psi_I)` from
//! the left), so the force on node `I` is `Lambda_r T(psi_I)^-1 G_I` with
//! `G_I = sum_p (N_I P + N_I' Q)`, and `theta_r` collects
//! `sum_p Lambda (N x g) - sum_I Lambda_r T(psi_I)^-1 G_I`, which goes to the reference pair: all
//! to node `i` when `Lambda_r = Lambda_i` (order 2), else `theta_r = dpsi_i + B (dpsi_j - dpsi_i)`
//! with `B = 1/2 Lambda_r T(phi/2) T(phi)^-T Lambda_i^T`, `phi = log(Lambda_i^T Lambda_j)`, so
//! node `j` takes `B^T` of it and node `i` the rest. The positions' part is `int N_I' n dS`. The derivative of the tangent operator,
//! `(D T[d])^T m`, is [`super::rotation::tangent_derivative_apply`] (closed form there).
//!
//! **Its tangent from first-order duals.** The closed form is written over a generic scalar and
//! evaluated once over [`Dual`] numbers in the `3 (p + 1)` rotation increments, applied as
//! `exp(dpsi_I) Lambda_I`: so its gradient is `K`'s rotation columns under the multiplicative
//! update directly (no correction term), the position force's gradient gives the
//! position-rotation blocks (the rotation-position ones are their transposes: `H` is
//! symmetric there and the correction touches only the rotation blocks), and the
//! position-position blocks are closed form, `int N_I' N_J' Lambda C_N Lambda^T dS`. Each
//! reference rotation and local vector is evaluated over the increments it depends on alone
//! and embedded ([`super::jet::Embed`]). The force alone is the closed form over `f64`; it agrees
//! with the tangent evaluation's force to round-off (observed ~1e-16 relative; the duals'
//! quotient is a product with the reciprocal).
//!
//! **Checks** (`tests/rod3d.rs`): `f` against central differences of the energy and `K` against
//! central differences of `f` through the multiplicative update (orders 1-3, a deformed helical
//! element); both against the all-dofs second-order differentiation of the energy
//! ([`Rod3Element::internal_force_all_dofs`], jets over every dof, with the correction above),
//! observed to agree within 6e-16 of the largest entry. History: until 2026-12-25 the element's
//! force and tangent came from that second-order differentiation (over the rotations only, the
//! positions in closed form); the closed form with duals made a 3-D seta pull-off at 0.1 m/s
//! run in 15 s instead of 28 s (benchmarks in `figures/accuracy/benchmarks.md`).
//!
//! # Mass
//! [`Rod3Element::mass`] is the mass matrix at the current configuration (Simo and Vu-Quoc
//! 1988, their linearised inertia without the gyroscopic terms):
//!
//! ```text
//! M[u_I, u_J]     = int rho A N_I N_J dS I3
//! M[psi_I, psi_J] = int N_I N_J Lambda J_rho Lambda^T dS,   J_rho = rho diag(I2 + I3, I2, I3)
//! ```
//!
//! with the spatial spin of the section interpolated as `sum N_I dpsi_I`, which is the
//! Crisfield-Jelenic variation of the rotation to first order in the element's relative nodal
//! rotations (exact for a rigid rotation of the element, and the consistent mass at a straight
//! reference state). It is integrated with p + 3 Gauss points (exact for the tapered sections'
//! quartic `rho I` on a straight element) and is symmetric.
//!
//! Units: SI. The kernels allocate only the element-sized outputs the caller provides
//! (`6 (p + 1)` entries, `(6 (p + 1))^2` for the tangent).

use super::jet::{Dual, Embed, Jet, Scalar, Seeded};
use super::rotation::{
    axpy, axpy_c, cross, exp_quat, log_quat, tangent_apply, tangent_derivative_apply,
    tangent_inv_apply, tangent_t_apply, Quat,
};
use super::section::Section3;
use crate::rod::element::{check_profile_span, check_reference_nodes};
use crate::rod::shape::{
    gauss_legendre, lagrange, reference_shape, stiffness_and_mass_points, ReferenceShape, MAX_ORDER,
};
use crate::rod::{Material, SectionProfile};
use crate::Result;
use nalgebra::{UnitQuaternion, Vector3};

/// Largest number of nodes of an element (order 3).
pub const MAX_NODES: usize = MAX_ORDER + 1;
/// Dofs per node: three displacements, three incremental rotations.
pub const NODE_DOFS: usize = 6;
/// Largest number of element dofs (order 3): 24.
pub const MAX_DOFS: usize = NODE_DOFS * MAX_NODES;

/// How the element's section varies along it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SectionSource {
    /// The sections of a linearly varying profile over the fraction range `[t0, t1]` (linear in
    /// the parent coordinate, as the planar element).
    Profile {
        /// Section profile of the segment.
        profile: SectionProfile,
        /// Material.
        material: Material,
        /// Arc-length fraction range covered by the element.
        t_range: [f64; 2],
    },
    /// One section with given stiffnesses (for benchmarks that prescribe them).
    Uniform(Section3),
}

impl SectionSource {
    fn at(&self, xi: f64) -> Section3 {
        match self {
            SectionSource::Profile {
                profile,
                material,
                t_range: [t0, t1],
            } => Section3::from_profile(profile, t0 + (t1 - t0) * 0.5 * (1.0 + xi), material),
            SectionSource::Uniform(s) => *s,
        }
    }
}

/// Reference data at one quadrature point.
#[derive(Debug, Clone, Copy)]
struct Point {
    n: [f64; MAX_NODES],
    /// d N / d S [1/m].
    dn: [f64; MAX_NODES],
    /// Weight times dS/dxi [m].
    ds: f64,
    section: Section3,
    gamma0: [f64; 3],
    kappa0: [f64; 3],
}

/// One 3-D geometrically exact rod element of order 1, 2 or 3.
#[derive(Debug, Clone)]
pub struct Rod3Element {
    nodes: Vec<usize>,
    x_ref: Vec<Vector3<f64>>,
    q_ref: Vec<UnitQuaternion<f64>>,
    sections: SectionSource,
    points: Vec<Point>,
    mass_points: Vec<Point>,
    /// Per node: the constant material rotation `R_I` from the node's rotation to this element's
    /// section at the node, `Lambda_e,I = Lambda_I R_I` (`None`: all identity). See
    /// [`Rod3Element::node_rotations`].
    offsets: Option<Vec<UnitQuaternion<f64>>>,
}

/// The tangent of a nodal force `f` (the gradient of an energy in the element's increments)
/// under the multiplicative rotation update, from the energy's Hessian `k` (row-major, `6 m`
/// square, overwritten): `K = H - 1/2 hat(f_psi)` on each node's rotation block (module docs).
pub(crate) fn multiplicative_correction(f: &[f64], m: usize, k: &mut [f64]) {
    let nd = NODE_DOFS * m;
    for i in 0..m {
        let r = NODE_DOFS * i + 3;
        let f = [f[r], f[r + 1], f[r + 2]];
        let hat = [[0.0, -f[2], f[1]], [f[2], 0.0, -f[0]], [-f[1], f[0], 0.0]];
        for a in 0..3 {
            for b in 0..3 {
                k[(r + a) * nd + r + b] -= 0.5 * hat[a][b];
            }
        }
    }
}

/// The two nodes whose mean rotation is the element's reference rotation.
fn reference_pair(order: usize) -> (usize, usize) {
    match order {
        1 => (0, 1),
        2 => (2, 2),
        _ => (2, 3),
    }
}

impl Rod3Element {
    /// An element through the global `nodes` (order `nodes.len() - 1`, ordered end, end,
    /// interior) with reference positions `x_ref` \[m\] and reference rotations `q_ref` (columns:
    /// tangent-ish `a1`, thickness direction `a2`, width direction `a3`).
    pub fn new(
        nodes: Vec<usize>,
        x_ref: Vec<Vector3<f64>>,
        q_ref: Vec<UnitQuaternion<f64>>,
        sections: SectionSource,
    ) -> Result<Self> {
        check_reference_nodes(
            "rod3d.element",
            nodes.len(),
            &x_ref,
            q_ref.len(),
            q_ref.iter().all(|q| q.coords.iter().all(|c| c.is_finite())),
            "rotation",
        )?;
        if let SectionSource::Profile {
            profile,
            material,
            t_range,
        } = &sections
        {
            check_profile_span("rod3d.element", *t_range, profile, material)?;
        }
        let mut e = Rod3Element {
            nodes,
            x_ref,
            q_ref,
            sections,
            points: Vec::new(),
            mass_points: Vec::new(),
            offsets: None,
        };
        (e.points, e.mass_points) =
            stiffness_and_mass_points(e.order(), |x, w| e.reference_point(x, w))?;
        Ok(e)
    }

    fn reference_point(&self, xi: f64, w: f64) -> Result<Point> {
        let ReferenceShape { n, dn_ds, j, .. } =
            reference_shape(self.order(), xi, &self.x_ref, "rod3d.element.x_ref")?;
        let mut p = Point {
            n,
            dn: dn_ds,
            ds: w * j,
            section: self.sections.at(xi),
            gamma0: [0.0; 3],
            kappa0: [0.0; 3],
        };
        let (x, q) = self.nodal::<f64>(&self.x_ref, &self.q_ref);
        let (qr, psi) = self.local_rotations(&q);
        let (g, k) = self.raw_strains(&p, &x, &qr, &psi);
        p.gamma0 = g;
        p.kappa0 = k;
        Ok(p)
    }

    /// Fit the element to the nodal reference rotations `q_nodes` (one per element node) of a
    /// model: where a node's rotation differs from the element's own reference rotation there
    /// (a joint shared by branches of different directions), the element keeps the constant
    /// material offset `R_I = q_nodes[I]^-1 q_ref[I]` and sees the node as `Lambda_I R_I`
    /// ([`Self::node_rotations`]). Since the Newton increments are spatial, `exp(hat(dpsi))
    /// Lambda_I R_I = (exp(hat(dpsi)) Lambda_I) R_I`: the element's forces, tangents and mass in
    /// the node's increments are those it computes for its own section rotations, unchanged.
    pub(crate) fn fit_node_rotations(&mut self, q_nodes: &[UnitQuaternion<f64>]) {
        if q_nodes.iter().zip(&self.q_ref).all(|(a, b)| a == b) {
            self.offsets = None;
        } else {
            self.offsets = Some(
                q_nodes
                    .iter()
                    .zip(&self.q_ref)
                    .map(|(a, b)| a.inverse() * b)
                    .collect(),
            );
        }
    }

    /// The element's section rotations at its nodes for the nodal rotations `q_nodes` of the
    /// model's state: `Lambda_I R_I` with the offsets of `Self::fit_node_rotations` (the nodal
    /// rotations themselves where there are none).
    pub fn node_rotations(&self, q_nodes: &[UnitQuaternion<f64>]) -> Vec<UnitQuaternion<f64>> {
        match &self.offsets {
            None => q_nodes.to_vec(),
            Some(r) => q_nodes.iter().zip(r).map(|(q, r)| q * r).collect(),
        }
    }

    /// Element order p (1, 2 or 3).
    pub fn order(&self) -> usize {
        self.nodes.len() - 1
    }

    /// Global node ids, end, end, interior.
    pub fn nodes(&self) -> &[usize] {
        &self.nodes
    }

    /// Number of element dofs, `6 (p + 1)`.
    pub fn n_dofs(&self) -> usize {
        NODE_DOFS * self.nodes.len()
    }

    /// Reference node positions \[m\].
    pub fn reference_positions(&self) -> &[Vector3<f64>] {
        &self.x_ref
    }

    /// Reference node rotations.
    pub fn reference_rotations(&self) -> &[UnitQuaternion<f64>] {
        &self.q_ref
    }

    /// The section at parent coordinate `xi`.
    pub fn section_at(&self, xi: f64) -> Section3 {
        self.sections.at(xi)
    }

    /// Parent coordinates of the reduced Gauss points.
    pub fn stiffness_points(&self) -> Vec<f64> {
        gauss_legendre(self.order()).0
    }

    fn nodal<S: Scalar>(
        &self,
        x: &[Vector3<f64>],
        q: &[UnitQuaternion<f64>],
    ) -> ([[S; 3]; MAX_NODES], [Quat<S>; MAX_NODES]) {
        let zero = S::cst(0.0);
        let mut xs = [[zero; 3]; MAX_NODES];
        let mut qs = [Quat {
            w: S::cst(1.0),
            v: [zero; 3],
        }; MAX_NODES];
        for i in 0..self.nodes.len() {
            xs[i] = [S::cst(x[i].x), S::cst(x[i].y), S::cst(x[i].z)];
            qs[i] = Quat::from_unit(&q[i]);
        }
        (xs, qs)
    }

    /// The reference rotation `Lambda_r` of the nodal rotations `q` (module docs).
    fn reference_rotation<S: Scalar>(&self, q: &[Quat<S>; MAX_NODES]) -> Quat<S> {
        let (i, j) = reference_pair(self.order());
        if i == j {
            q[i]
        } else {
            let half = log_quat(&q[i].conj().mul(&q[j]));
            q[i].mul(&exp_quat(&[
                half[0].scale(0.5),
                half[1].scale(0.5),
                half[2].scale(0.5),
            ]))
        }
    }

    /// [`Self::local_rotations`] of the nodal rotations `q` perturbed by the seeded spatial
    /// increments (node `i`'s `dpsi` as variables `3 i .. 3 i + 3` of `S`), each result evaluated
    /// over the increments it depends on alone and embedded ([`Embed`]): the reference rotation
    /// over its pair's, node `k`'s vector over its own and the pair's. The same numbers to the
    /// bit as seeding all nodes at once (for order 1 every result depends on every node, and
    /// they are), for a fraction of the work at orders 2 and 3.
    fn seeded_local_rotations<S, const R: usize>(
        &self,
        q: &[UnitQuaternion<f64>],
    ) -> (Quat<S>, [[S; 3]; MAX_NODES])
    where
        S: Embed<3, R> + Embed<6, R> + Embed<9, R>,
    {
        let m = self.nodes.len();
        let zero = S::cst(0.0);
        let mut psi = [[zero; 3]; MAX_NODES];
        match self.order() {
            1 => {
                let mut qs = [Quat {
                    w: S::cst(1.0),
                    v: [zero; 3],
                }; MAX_NODES];
                for i in 0..m {
                    qs[i] = seed_node::<S, R>(&q[i], i);
                }
                self.local_rotations(&qs)
            }
            2 => {
                // Lambda_r = Lambda_2 (the midside node): node 2 alone; psi_2 = 0
                let q2 = seed_node::<<S as Embed<3, R>>::Small, 3>(&q[2], 0);
                let qr = embed_quat::<S, 3, R>(&q2, &[6, 7, 8]);
                for k in 0..2 {
                    let mut qs = [Quat::from_unit(&q[0]); MAX_NODES];
                    qs[k] = seed_node::<<S as Embed<6, R>>::Small, 6>(&q[k], 0);
                    qs[2] = seed_node(&q[2], 1);
                    let p = log_quat(&qs[2].conj().mul(&qs[k]));
                    psi[k] = embed_vec::<S, 6, R>(&p, &node_map([k, 2]));
                }
                (qr, psi)
            }
            _ => {
                // Lambda_r from nodes 2 and 3; psi_2, psi_3 over those, psi_0, psi_1 over
                // their own node as well
                let mut qs = [Quat::from_unit(&q[0]); MAX_NODES];
                qs[2] = seed_node::<<S as Embed<6, R>>::Small, 6>(&q[2], 0);
                qs[3] = seed_node(&q[3], 1);
                let qr6 = self.reference_rotation(&qs);
                let pair = node_map([2, 3]);
                let qrc = qr6.conj();
                for k in 2..4 {
                    psi[k] = embed_vec::<S, 6, R>(&log_quat(&qrc.mul(&qs[k])), &pair);
                }
                for k in 0..2 {
                    let mut qs = [Quat::from_unit(&q[0]); MAX_NODES];
                    qs[k] = seed_node::<<S as Embed<9, R>>::Small, 9>(&q[k], 0);
                    qs[2] = seed_node(&q[2], 1);
                    qs[3] = seed_node(&q[3], 2);
                    let qr = self.reference_rotation(&qs);
                    let p = log_quat(&qr.conj().mul(&qs[k]));
                    psi[k] = embed_vec::<S, 9, R>(&p, &node_map([k, 2, 3]));
                }
                (embed_quat::<S, 6, R>(&qr6, &pair), psi)
            }
        }
    }

    /// Reference rotation and the nodal rotation vectors relative to it.
    fn local_rotations<S: Scalar>(
        &self,
        q: &[Quat<S>; MAX_NODES],
    ) -> (Quat<S>, [[S; 3]; MAX_NODES]) {
        let (i, j) = reference_pair(self.order());
        let qr = self.reference_rotation(q);
        let zero = S::cst(0.0);
        let mut psi = [[zero; 3]; MAX_NODES];
        let qrc = qr.conj();
        for k in 0..self.nodes.len() {
            psi[k] = if k == i && i == j {
                [zero; 3]
            } else {
                log_quat(&qrc.mul(&q[k]))
            };
        }
        (qr, psi)
    }

    /// `Lambda^T phi'` and `T(psi) psi'` at a point (reference strains not subtracted).
    fn raw_strains<S: Scalar>(
        &self,
        p: &Point,
        x: &[[S; 3]; MAX_NODES],
        qr: &Quat<S>,
        psi: &[[S; 3]; MAX_NODES],
    ) -> ([S; 3], [S; 3]) {
        let zero = S::cst(0.0);
        let (mut dphi, mut ps, mut dps) = ([zero; 3], [zero; 3], [zero; 3]);
        for k in 0..self.nodes.len() {
            dphi = axpy_c(&dphi, p.dn[k], &x[k]);
            ps = axpy_c(&ps, p.n[k], &psi[k]);
            dps = axpy_c(&dps, p.dn[k], &psi[k]);
        }
        let lam = qr.mul(&exp_quat(&ps));
        (lam.rotate_inv(&dphi), tangent_apply(&ps, &dps))
    }

    /// Nodal positions and rotations as jets seeded with the element's dofs (module docs): node
    /// `i`'s `du` are variables `6 i .. 6 i + 3`, its spatial `dpsi` variables `6 i + 3 .. 6 i + 6`,
    /// applied as `x + du`, `exp(dpsi) Lambda`, all at zero.
    pub(crate) fn seeded<S: Seeded<N>, const N: usize>(
        &self,
        x: &[Vector3<f64>],
        q: &[UnitQuaternion<f64>],
    ) -> ([[S; 3]; MAX_NODES], [Quat<S>; MAX_NODES]) {
        debug_assert_eq!(N, NODE_DOFS * self.nodes.len());
        let (mut xs, mut qs) = self.nodal::<S>(x, q);
        for i in 0..self.nodes.len() {
            for c in 0..3 {
                xs[i][c] = xs[i][c] + S::var(0.0, NODE_DOFS * i + c);
            }
            let dpsi: [S; 3] = std::array::from_fn(|c| S::var(0.0, NODE_DOFS * i + 3 + c));
            qs[i] = exp_quat(&dpsi).mul(&qs[i]);
        }
        (xs, qs)
    }

    /// Centreline position and section rotation `Lambda_r exp(sum N_I psi_I)` (module docs) at the
    /// shape-function values `n`, over a generic scalar.
    pub(crate) fn frame<S: Scalar>(
        &self,
        x: &[[S; 3]; MAX_NODES],
        q: &[Quat<S>; MAX_NODES],
        n: &[f64; MAX_NODES],
    ) -> ([S; 3], Quat<S>) {
        let (qr, psi) = self.local_rotations(q);
        let zero = S::cst(0.0);
        let (mut pos, mut ps) = ([zero; 3], [zero; 3]);
        for k in 0..self.nodes.len() {
            pos = axpy_c(&pos, n[k], &x[k]);
            ps = axpy_c(&ps, n[k], &psi[k]);
        }
        (pos, qr.mul(&exp_quat(&ps)))
    }

    /// Strain energy of the element at node positions `x` and rotations `q` (element order).
    fn energy_generic<S: Scalar>(&self, x: &[[S; 3]; MAX_NODES], q: &[Quat<S>; MAX_NODES]) -> S {
        let (qr, psi) = self.local_rotations(q);
        let mut e = S::cst(0.0);
        for p in &self.points {
            let (g, k) = self.raw_strains(p, x, &qr, &psi);
            let cn = p.section.force_stiffness();
            let cm = p.section.moment_stiffness();
            for c in 0..3 {
                let gc = g[c] - S::cst(p.gamma0[c]);
                let kc = k[c] - S::cst(p.kappa0[c]);
                e = e + (gc * gc).scale(0.5 * cn[c] * p.ds) + (kc * kc).scale(0.5 * cm[c] * p.ds);
            }
        }
        e
    }

    /// Strain energy \[J\] at node positions `x` \[m\] and rotations `q` (element order).
    pub fn energy(&self, x: &[Vector3<f64>], q: &[UnitQuaternion<f64>]) -> f64 {
        let (xs, qs) = self.nodal::<f64>(x, q);
        self.energy_generic(&xs, &qs)
    }

    /// Material strains `(Gamma, K)` (reference subtracted) at the reduced Gauss points.
    pub fn strains(
        &self,
        x: &[Vector3<f64>],
        q: &[UnitQuaternion<f64>],
    ) -> Vec<(Vector3<f64>, Vector3<f64>)> {
        let (xs, qs) = self.nodal::<f64>(x, q);
        let (qr, psi) = self.local_rotations(&qs);
        self.points
            .iter()
            .map(|p| {
                let (g, k) = self.raw_strains(p, &xs, &qr, &psi);
                (
                    Vector3::new(g[0], g[1], g[2]) - Vector3::from(p.gamma0),
                    Vector3::new(k[0], k[1], k[2]) - Vector3::from(p.kappa0),
                )
            })
            .collect()
    }

    /// Internal force `fe` (overwritten, `6 (p + 1)` entries) and, if given, the consistent
    /// tangent `ke` (overwritten, row-major `(6 (p + 1))^2`) at node positions `x` and rotations
    /// `q`; returns the strain energy \[J\].
    pub fn internal_force(
        &self,
        x: &[Vector3<f64>],
        q: &[UnitQuaternion<f64>],
        fe: &mut [f64],
        ke: Option<&mut [f64]>,
    ) -> f64 {
        match self.nodes.len() {
            2 => self.differentiate_closed::<6>(x, q, fe, ke),
            3 => self.differentiate_closed::<9>(x, q, fe, ke),
            _ => self.differentiate_closed::<12>(x, q, fe, ke),
        }
    }

    /// [`Self::internal_force`] differentiated over all `6 (p + 1)` element dofs at once, the
    /// positions seeded as well: the same force and tangent to round-off, about four times the
    /// work (module docs); the reference the rotations-only differentiation is tested against.
    pub fn internal_force_all_dofs(
        &self,
        x: &[Vector3<f64>],
        q: &[UnitQuaternion<f64>],
        fe: &mut [f64],
        ke: Option<&mut [f64]>,
    ) -> f64 {
        match self.nodes.len() {
            2 => self.differentiate::<12>(x, q, fe, ke),
            3 => self.differentiate::<18>(x, q, fe, ke),
            _ => self.differentiate::<24>(x, q, fe, ke),
        }
    }

    /// The internal force in closed form (module docs, "The internal force in closed form") at
    /// the element's reference rotation `qr`, local rotation vectors `psi` and the nodal
    /// rotations `q` (element order), over a generic scalar; the positions `x` are constants.
    /// Returns the force's position and rotation parts per node, the strain energy and the
    /// position-position tangent blocks `K_uu,kl`.
    #[allow(clippy::type_complexity)]
    fn closed_form<S: Scalar>(
        &self,
        x: &[Vector3<f64>],
        qr: &Quat<S>,
        psi: &[[S; 3]; MAX_NODES],
        q: &[Quat<S>; MAX_NODES],
    ) -> ClosedForm<S> {
        let m = self.nodes.len();
        let zero = S::cst(0.0);
        let mut out = ClosedForm {
            fu: [[zero; 3]; MAX_NODES],
            fr: [[zero; 3]; MAX_NODES],
            energy: 0.0,
            kuu: [[nalgebra::Matrix3::zeros(); MAX_NODES]; MAX_NODES],
        };
        // per node, the force conjugate to the variation of psi_k; and to the spatial variation
        // of the reference rotation
        let mut gk = [[zero; 3]; MAX_NODES];
        let mut g_ref = [zero; 3];
        for p in &self.points {
            let (mut dphi, mut ps, mut dps) = ([0.0; 3], [zero; 3], [zero; 3]);
            for k in 0..m {
                dphi = axpy(&dphi, p.dn[k], &[x[k].x, x[k].y, x[k].z]);
                ps = axpy_c(&ps, p.n[k], &psi[k]);
                dps = axpy_c(&dps, p.dn[k], &psi[k]);
            }
            let lam = qr.mul(&exp_quat(&ps));
            let g = lam.rotate_inv_c(&dphi);
            let kap = tangent_apply(&ps, &dps);
            let cn = p.section.force_stiffness();
            let cm = p.section.moment_stiffness();
            let mut nm = [zero; 3];
            let mut mm = [zero; 3];
            for c in 0..3 {
                let gc = g[c] - S::cst(p.gamma0[c]);
                let kc = kap[c] - S::cst(p.kappa0[c]);
                out.energy +=
                    0.5 * p.ds * (cn[c] * gc.val() * gc.val() + cm[c] * kc.val() * kc.val());
                nm[c] = gc.scale(cn[c] * p.ds);
                mm[c] = kc.scale(cm[c] * p.ds);
            }
            // n . d phi'
            let n = lam.rotate(&nm);
            for k in 0..m {
                out.fu[k] = axpy_c(&out.fu[k], p.dn[k], &n);
            }
            let lv = quat_val(&lam);
            let mut a = nalgebra::Matrix3::zeros();
            for c in 0..3 {
                let mut e = [0.0; 3];
                e[c] = 1.0;
                let col = Vector3::from(lv.rotate(&e));
                a += (cn[c] * p.ds) * col * col.transpose();
            }
            for k in 0..m {
                for l in 0..m {
                    out.kuu[k][l] += (p.dn[k] * p.dn[l]) * a;
                }
            }
            // W = T(ps) d ps: (N x g + M x k) . W + M . W'; the reference rotation's spin
            // through Lambda (N x g)
            let ng = cross(&nm, &g);
            let mk = cross(&mm, &kap);
            let c = [ng[0] + mk[0], ng[1] + mk[1], ng[2] + mk[2]];
            let tc = tangent_t_apply(&ps, &c);
            let y = tangent_derivative_apply(&ps, &dps, &mm);
            let pp = [tc[0] + y[0], tc[1] + y[1], tc[2] + y[2]];
            let qq = tangent_t_apply(&ps, &mm);
            for k in 0..m {
                gk[k] = axpy_c(&gk[k], p.n[k], &pp);
                gk[k] = axpy_c(&gk[k], p.dn[k], &qq);
            }
            let lng = lam.rotate(&ng);
            g_ref = [g_ref[0] + lng[0], g_ref[1] + lng[1], g_ref[2] + lng[2]];
        }
        // d psi_k = T(psi_k)^-T Lambda_r^T (eta_k - theta_r)
        for k in 0..m {
            let h = qr.rotate(&tangent_inv_apply(&psi[k], &gk[k]));
            out.fr[k] = h;
            g_ref = [g_ref[0] - h[0], g_ref[1] - h[1], g_ref[2] - h[2]];
        }
        // theta_r = eta_i + B (eta_j - eta_i), B = 1/2 Lambda_r T(phi/2) T(phi)^-T Lambda_i^T,
        // phi = log(Lambda_i^T Lambda_j) (theta_r = eta_i for i = j)
        let (i, j) = reference_pair(self.order());
        if i == j {
            out.fr[i] = [
                out.fr[i][0] + g_ref[0],
                out.fr[i][1] + g_ref[1],
                out.fr[i][2] + g_ref[2],
            ];
        } else {
            let phi = log_quat(&q[i].conj().mul(&q[j]));
            let half = [phi[0].scale(0.5), phi[1].scale(0.5), phi[2].scale(0.5)];
            let w = tangent_t_apply(&half, &qr.rotate_inv(&g_ref));
            let w = tangent_inv_apply(&phi, &[w[0].scale(0.5), w[1].scale(0.5), w[2].scale(0.5)]);
            let bt = q[i].rotate(&w);
            for c in 0..3 {
                out.fr[i][c] = out.fr[i][c] + g_ref[c] - bt[c];
                out.fr[j][c] = out.fr[j][c] + bt[c];
            }
        }
        out
    }

    /// The internal force of [`Self::closed_form`] and, if asked, its tangent: the force over
    /// first-order duals in the `3 (p + 1)` rotation increments, applied multiplicatively (so
    /// the rotation blocks are the tangent under the multiplicative update directly), with the
    /// position-rotation blocks from the position force's duals and their transposes and the
    /// position-position blocks in closed form (module docs).
    fn differentiate_closed<const R: usize>(
        &self,
        x: &[Vector3<f64>],
        q: &[UnitQuaternion<f64>],
        fe: &mut [f64],
        ke: Option<&mut [f64]>,
    ) -> f64 {
        let m = self.nodes.len();
        let nd = NODE_DOFS * m;
        let Some(k) = ke else {
            let (_, qs) = self.nodal::<f64>(x, q);
            let (qr, psi) = self.local_rotations(&qs);
            let c = self.closed_form::<f64>(x, &qr, &psi, &qs);
            for i in 0..m {
                for a in 0..3 {
                    fe[NODE_DOFS * i + a] = c.fu[i][a];
                    fe[NODE_DOFS * i + 3 + a] = c.fr[i][a];
                }
            }
            return c.energy;
        };
        let (qr, psi) = self.seeded_local_rotations::<Dual<R>, R>(q);
        let mut qs = [Quat {
            w: Dual::<R>::cst(1.0),
            v: [Dual::cst(0.0); 3],
        }; MAX_NODES];
        let (pi, pj) = reference_pair(self.order());
        if pi != pj {
            qs[pi] = seed_node::<Dual<R>, R>(&q[pi], pi);
            qs[pj] = seed_node::<Dual<R>, R>(&q[pj], pj);
        }
        let c = self.closed_form::<Dual<R>>(x, &qr, &psi, &qs);
        for i in 0..m {
            for a in 0..3 {
                fe[NODE_DOFS * i + a] = c.fu[i][a].v;
                fe[NODE_DOFS * i + 3 + a] = c.fr[i][a].v;
            }
            for j in 0..m {
                for a in 0..3 {
                    for b in 0..3 {
                        let (ua, ra) = (NODE_DOFS * i + a, NODE_DOFS * i + 3 + a);
                        let (ub, rb) = (NODE_DOFS * j + b, NODE_DOFS * j + 3 + b);
                        k[ua * nd + ub] = c.kuu[i][j][(a, b)];
                        k[ua * nd + rb] = c.fu[i][a].g[3 * j + b];
                        k[rb * nd + ua] = c.fu[i][a].g[3 * j + b];
                        k[ra * nd + rb] = c.fr[i][a].g[3 * j + b];
                    }
                }
            }
        }
        c.energy
    }

    fn differentiate<const N: usize>(
        &self,
        x: &[Vector3<f64>],
        q: &[UnitQuaternion<f64>],
        fe: &mut [f64],
        ke: Option<&mut [f64]>,
    ) -> f64 {
        let m = self.nodes.len();
        let Some(k) = ke else {
            // the force only: the same gradient without the Hessian's work (module `jet`)
            let (xs, qs) = self.seeded::<Dual<N>, N>(x, q);
            let e = self.energy_generic(&xs, &qs);
            fe[..N].copy_from_slice(&e.g);
            return e.v;
        };
        let (xs, qs) = self.seeded::<Jet<N>, N>(x, q);
        let e = self.energy_generic(&xs, &qs);
        fe[..N].copy_from_slice(&e.g);
        for a in 0..N {
            for b in 0..N {
                k[a * N + b] = e.hessian(a, b);
            }
        }
        multiplicative_correction(&e.g, m, k);
        e.v
    }

    /// The mass matrix (row-major, `(6 (p + 1))^2`, overwritten) at node positions `x` and
    /// rotations `q` (module docs).
    pub fn mass(&self, x: &[Vector3<f64>], q: &[UnitQuaternion<f64>], me: &mut [f64]) {
        let m = self.nodes.len();
        let nd = NODE_DOFS * m;
        me[..nd * nd].iter_mut().for_each(|v| *v = 0.0);
        let (_, qs) = self.nodal::<f64>(x, q);
        let (qr, psi) = self.local_rotations(&qs);
        for p in &self.mass_points {
            let mut ps = [0.0; 3];
            for k in 0..m {
                ps = axpy(&ps, p.n[k], &psi[k]);
            }
            let l = qr.mul(&exp_quat(&ps));
            let lam = UnitQuaternion::new_normalize(nalgebra::Quaternion::new(
                l.w, l.v[0], l.v[1], l.v[2],
            ))
            .to_rotation_matrix()
            .into_inner();
            let s = &p.section;
            let jr = nalgebra::Matrix3::from_diagonal(&Vector3::new(
                s.rho_i2 + s.rho_i3,
                s.rho_i2,
                s.rho_i3,
            ));
            let js = lam * jr * lam.transpose();
            for i in 0..m {
                for j in 0..m {
                    let w = p.ds * p.n[i] * p.n[j];
                    for a in 0..3 {
                        me[(NODE_DOFS * i + a) * nd + NODE_DOFS * j + a] += w * s.rho_a;
                        for b in 0..3 {
                            me[(NODE_DOFS * i + 3 + a) * nd + NODE_DOFS * j + 3 + b] +=
                                w * js[(a, b)];
                        }
                    }
                }
            }
        }
        // exactly symmetric
        for a in 0..nd {
            for b in 0..a {
                let v = 0.5 * (me[a * nd + b] + me[b * nd + a]);
                me[a * nd + b] = v;
                me[b * nd + a] = v;
            }
        }
    }

    /// The section rotation at every mass point as a quaternion over `S` (nodal rotations in
    /// element order).
    fn mass_point_rotations<S: Scalar>(&self, q: &[Quat<S>; MAX_NODES]) -> Vec<Quat<S>> {
        let m = self.nodes.len();
        let (qr, psi) = self.local_rotations(q);
        self.mass_points
            .iter()
            .map(|p| {
                let mut ps = [S::cst(0.0); 3];
                for k in 0..m {
                    ps = axpy_c(&ps, p.n[k], &psi[k]);
                }
                qr.mul(&exp_quat(&ps))
            })
            .collect()
    }

    /// Kinetic energy \[J\] at nodal rotations `q` with nodal velocities `v` [m/s] and spatial
    /// angular velocities `w` [rad/s] ([`super::dynamics`]: `1/2 int (rho A |v_h|^2 + w_h . j
    /// w_h) dS` with `v_h`, `w_h` interpolated from the nodes and `j = Lambda J_rho Lambda^T` at
    /// the interpolated rotation).
    pub fn kinetic_energy(
        &self,
        q: &[UnitQuaternion<f64>],
        v: &[Vector3<f64>],
        w: &[Vector3<f64>],
    ) -> f64 {
        let (_, qs) = self.nodal::<f64>(&self.x_ref, q);
        let rots = self.mass_point_rotations(&qs);
        let mut t = 0.0;
        for (p, l) in self.mass_points.iter().zip(&rots) {
            let (vh, wh) = self.interpolate_nodal(p, v, w);
            let jw = spatial_inertia(l, &p.section, &wh);
            t += 0.5 * p.ds * (p.section.rho_a * vh.norm_squared() + wh.dot(&jw));
        }
        t
    }

    /// Linear momentum [kg m/s] and angular momentum about the origin [kg m^2/s] of the element:
    /// `int rho A v_h dS` and `int (phi_h x rho A v_h + j w_h) dS`.
    pub fn momentum(
        &self,
        x: &[Vector3<f64>],
        q: &[UnitQuaternion<f64>],
        v: &[Vector3<f64>],
        w: &[Vector3<f64>],
    ) -> (Vector3<f64>, Vector3<f64>) {
        let (_, qs) = self.nodal::<f64>(&self.x_ref, q);
        let rots = self.mass_point_rotations(&qs);
        let (mut lin, mut ang) = (Vector3::zeros(), Vector3::zeros());
        for (p, l) in self.mass_points.iter().zip(&rots) {
            let (vh, wh) = self.interpolate_nodal(p, v, w);
            let xh: Vector3<f64> = (0..self.nodes.len()).map(|k| p.n[k] * x[k]).sum();
            let pl = p.ds * p.section.rho_a * vh;
            lin += pl;
            ang += xh.cross(&pl) + p.ds * spatial_inertia(l, &p.section, &wh);
        }
        (lin, ang)
    }

    fn interpolate_nodal(
        &self,
        p: &Point,
        v: &[Vector3<f64>],
        w: &[Vector3<f64>],
    ) -> (Vector3<f64>, Vector3<f64>) {
        let (mut vh, mut wh) = (Vector3::zeros(), Vector3::zeros());
        for k in 0..self.nodes.len() {
            vh += p.n[k] * v[k];
            wh += p.n[k] * w[k];
        }
        (vh, wh)
    }

    /// Inertial force (overwritten, `6 (p + 1)` entries, spatial components) with mass-
    /// proportional damping `alpha_m`, and, if `lin` is given, its tangent with respect to the
    /// Newton increments `(du, dtheta)` (overwritten in `ke`, row-major):
    ///
    /// ```text
    /// f_u,I = int N_I rho A (xdd_h + alpha_m v_h) dS
    /// f_t,I = int N_I [ j (a_h + alpha_m w_h) + w_h x j w_h ] dS,    j = Lambda J_rho Lambda^T
    /// ```
    ///
    /// with the nodal velocities `v`, accelerations `xdd`, spatial angular velocities `w` and
    /// accelerations `a` interpolated with `N_I` ([`super::dynamics`] derives the tangent).
    #[allow(clippy::too_many_arguments)]
    pub fn inertial_force(
        &self,
        q: &[UnitQuaternion<f64>],
        v: &[Vector3<f64>],
        xdd: &[Vector3<f64>],
        w: &[Vector3<f64>],
        a: &[Vector3<f64>],
        alpha_m: f64,
        fe: &mut [f64],
        ke: Option<(&mut [f64], &InertiaLinearisation)>,
    ) {
        match self.nodes.len() {
            2 => self.inertia_generic::<6>(q, v, xdd, w, a, alpha_m, fe, ke),
            3 => self.inertia_generic::<9>(q, v, xdd, w, a, alpha_m, fe, ke),
            _ => self.inertia_generic::<12>(q, v, xdd, w, a, alpha_m, fe, ke),
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn inertia_generic<const R: usize>(
        &self,
        q: &[UnitQuaternion<f64>],
        v: &[Vector3<f64>],
        xdd: &[Vector3<f64>],
        w: &[Vector3<f64>],
        a: &[Vector3<f64>],
        alpha_m: f64,
        fe: &mut [f64],
        ke: Option<(&mut [f64], &InertiaLinearisation)>,
    ) {
        let m = self.nodes.len();
        let nd = NODE_DOFS * m;
        debug_assert_eq!(R, 3 * m);
        fe[..nd].iter_mut().for_each(|f| *f = 0.0);
        let want_k = ke.is_some();
        let mut kk = ke;
        if let Some((k, _)) = kk.as_mut() {
            k[..nd * nd].iter_mut().for_each(|x| *x = 0.0);
        }
        // rotations at the mass points as functions of the nodal spatial increments
        let (_, mut qs) = self.nodal::<Dual<R>>(&self.x_ref, q);
        if want_k {
            for (i, qi) in qs.iter_mut().enumerate().take(m) {
                let d: [Dual<R>; 3] = std::array::from_fn(|c| Dual::var(0.0, 3 * i + c));
                *qi = exp_quat(&d).mul(qi);
            }
        }
        let rots = self.mass_point_rotations(&qs);
        for (p, l) in self.mass_points.iter().zip(&rots) {
            let (vh, wh) = self.interpolate_nodal(p, v, w);
            let (ah, bh) = self.interpolate_nodal(p, xdd, a);
            let s = &p.section;
            // y = j (a + alpha w) + w x j w, with j depending on the nodal rotations
            let b = bh + alpha_m * wh;
            let cst = |u: &Vector3<f64>| [Dual::<R>::cst(u.x), Dual::cst(u.y), Dual::cst(u.z)];
            let jb = spatial_inertia_generic(l, s, &cst(&b));
            let jw = spatial_inertia_generic(l, s, &cst(&wh));
            let gyro = crate::rod3d::rotation::cross(&cst(&wh), &jw);
            let y: [Dual<R>; 3] = std::array::from_fn(|c| jb[c] + gyro[c]);
            let ut = ah + alpha_m * vh;
            for i in 0..m {
                let wi = p.ds * p.n[i];
                for c in 0..3 {
                    fe[NODE_DOFS * i + c] += wi * s.rho_a * ut[c];
                    fe[NODE_DOFS * i + 3 + c] += wi * y[c].v;
                }
            }
            if let Some((k, lin)) = kk.as_mut() {
                let jm = spatial_inertia_matrix(&quat_val(l), s);
                let jwv = Vector3::new(jw[0].v, jw[1].v, jw[2].v);
                // d y / d w (at fixed rotations) = j alpha + hat(w) j - hat(j w)
                let dydw = alpha_m * jm + skew3(&wh) * jm - skew3(&jwv);
                for i in 0..m {
                    let wi = p.ds * p.n[i];
                    for jn in 0..m {
                        let nj = p.n[jn];
                        // translations: (c_a + alpha c_v) rho A N_I N_J
                        let ct = wi * nj * s.rho_a * (lin.c_a + alpha_m * lin.c_v);
                        for c in 0..3 {
                            k[(NODE_DOFS * i + c) * nd + NODE_DOFS * jn + c] += ct;
                        }
                        // rotations: the velocity and acceleration dependence ...
                        let blk = nj * (jm * lin.d_a[jn] + dydw * lin.d_w[jn]);
                        for r in 0..3 {
                            for c in 0..3 {
                                // ... and that of j on the nodal rotations
                                let conf = y[r].g[3 * jn + c];
                                k[(NODE_DOFS * i + 3 + r) * nd + NODE_DOFS * jn + 3 + c] +=
                                    wi * (blk[(r, c)] + conf);
                            }
                        }
                    }
                }
            }
        }
    }

    /// Stiffness-proportional (Kelvin-Voigt) damping: the force `beta_k int B^T C B qdot dS`
    /// (overwritten in `fe`) of the strain rates `B qdot` at the stiffness points, and, if `lin`
    /// is given, its tangent (overwritten in `ke`); returns the dissipated power `beta_k int
    /// eps_dot . C eps_dot dS` \[W\]. `qdot` are the nodal velocities `v` and spatial angular
    /// velocities `w` ([`super::dynamics`]).
    #[allow(clippy::too_many_arguments)]
    pub fn strain_rate_damping(
        &self,
        x: &[Vector3<f64>],
        q: &[UnitQuaternion<f64>],
        v: &[Vector3<f64>],
        w: &[Vector3<f64>],
        beta_k: f64,
        fe: &mut [f64],
        ke: Option<(&mut [f64], &InertiaLinearisation)>,
    ) -> f64 {
        match self.nodes.len() {
            2 => self.damping_generic::<12>(x, q, v, w, beta_k, fe, ke),
            3 => self.damping_generic::<18>(x, q, v, w, beta_k, fe, ke),
            _ => self.damping_generic::<24>(x, q, v, w, beta_k, fe, ke),
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn damping_generic<const N: usize>(
        &self,
        x: &[Vector3<f64>],
        q: &[UnitQuaternion<f64>],
        v: &[Vector3<f64>],
        w: &[Vector3<f64>],
        beta_k: f64,
        fe: &mut [f64],
        ke: Option<(&mut [f64], &InertiaLinearisation)>,
    ) -> f64 {
        let m = self.nodes.len();
        debug_assert_eq!(N, NODE_DOFS * m);
        fe[..N].iter_mut().for_each(|f| *f = 0.0);
        let mut kk = ke;
        if let Some((k, _)) = kk.as_mut() {
            k[..N * N].iter_mut().for_each(|x| *x = 0.0);
        }
        let mut qd = [0.0; N];
        for i in 0..m {
            for c in 0..3 {
                qd[NODE_DOFS * i + c] = v[i][c];
                qd[NODE_DOFS * i + 3 + c] = w[i][c];
            }
        }
        let (mut xs, mut qs) = self.nodal::<Jet<N>>(x, q);
        for i in 0..m {
            for c in 0..3 {
                xs[i][c] = xs[i][c] + Jet::var(0.0, NODE_DOFS * i + c);
            }
            let d: [Jet<N>; 3] = std::array::from_fn(|c| Jet::var(0.0, NODE_DOFS * i + 3 + c));
            qs[i] = exp_quat(&d).mul(&qs[i]);
        }
        let (qr, psi) = self.local_rotations(&qs);
        let mut power = 0.0;
        for p in &self.points {
            let (g, kap) = self.raw_strains(p, &xs, &qr, &psi);
            let cn = p.section.force_stiffness();
            let cm = p.section.moment_stiffness();
            for (e, ck) in g.iter().chain(kap.iter()).zip(cn.iter().chain(cm.iter())) {
                let rate: f64 = (0..N).map(|b| e.g[b] * qd[b]).sum();
                let s = beta_k * p.ds * ck * rate;
                power += s * rate;
                for a in 0..N {
                    fe[a] += s * e.g[a];
                }
                if let Some((k, lin)) = kk.as_mut() {
                    // d B_b / d eta_c = H_bc - 1/2 hat(B_I)_bc on each node's rotation block
                    let mut dg = [[0.0; N]; N];
                    for b in 0..N {
                        for c in 0..N {
                            dg[b][c] = e.hessian(b, c);
                        }
                    }
                    for i in 0..m {
                        let r = NODE_DOFS * i + 3;
                        let bi = [e.g[r], e.g[r + 1], e.g[r + 2]];
                        let hat = [
                            [0.0, -bi[2], bi[1]],
                            [bi[2], 0.0, -bi[0]],
                            [-bi[1], bi[0], 0.0],
                        ];
                        for a2 in 0..3 {
                            for c2 in 0..3 {
                                dg[r + a2][r + c2] -= 0.5 * hat[a2][c2];
                            }
                        }
                    }
                    // d rate / d eta_c = sum_b dg[b][c] qd_b + B_b d qd_b / d eta_c
                    let mut drate = [0.0; N];
                    for c in 0..N {
                        drate[c] = (0..N).map(|b| dg[b][c] * qd[b]).sum();
                    }
                    for i in 0..m {
                        for c in 0..3 {
                            drate[NODE_DOFS * i + c] += e.g[NODE_DOFS * i + c] * lin.c_v;
                        }
                        let r = NODE_DOFS * i + 3;
                        for c in 0..3 {
                            let mut acc = 0.0;
                            for b in 0..3 {
                                acc += e.g[r + b] * lin.d_w[i][(b, c)];
                            }
                            drate[r + c] += acc;
                        }
                    }
                    let f = beta_k * p.ds * ck;
                    for a in 0..N {
                        for c in 0..N {
                            k[a * N + c] += f * (dg[a][c] * rate + e.g[a] * drate[c]);
                        }
                    }
                }
            }
        }
        power
    }

    /// Current centreline position and section rotation at parent coordinate `xi`.
    pub fn position(
        &self,
        x: &[Vector3<f64>],
        q: &[UnitQuaternion<f64>],
        xi: f64,
    ) -> (Vector3<f64>, UnitQuaternion<f64>) {
        let mut n = [0.0; MAX_NODES];
        let mut dn = [0.0; MAX_NODES];
        lagrange(self.order(), xi, &mut n, &mut dn);
        let (_, qs) = self.nodal::<f64>(x, q);
        let (qr, psi) = self.local_rotations(&qs);
        let mut ps = [0.0; 3];
        let mut pos = Vector3::zeros();
        for k in 0..self.nodes.len() {
            ps = axpy(&ps, n[k], &psi[k]);
            pos += n[k] * x[k];
        }
        let l = qr.mul(&exp_quat(&ps));
        let uq =
            UnitQuaternion::new_normalize(nalgebra::Quaternion::new(l.w, l.v[0], l.v[1], l.v[2]));
        (pos, uq)
    }
}

/// [`Rod3Element::closed_form`]'s result.
struct ClosedForm<S> {
    fu: [[S; 3]; MAX_NODES],
    fr: [[S; 3]; MAX_NODES],
    energy: f64,
    kuu: [[nalgebra::Matrix3<f64>; MAX_NODES]; MAX_NODES],
}

/// The rotation `exp(hat(dpsi)) q` of a node whose spatial increment `dpsi` is seeded as the
/// variables `3 slot .. 3 slot + 3` of `T`.
fn seed_node<T: Seeded<M>, const M: usize>(q: &UnitQuaternion<f64>, slot: usize) -> Quat<T> {
    let dpsi: [T; 3] = std::array::from_fn(|c| T::var(0.0, 3 * slot + c));
    exp_quat(&dpsi).mul(&Quat::from_unit(q))
}

/// The variables of nodes `nodes` (three each, in turn) among an element's rotation variables.
fn node_map<const K: usize, const M: usize>(nodes: [usize; K]) -> [usize; M] {
    debug_assert_eq!(M, 3 * K);
    std::array::from_fn(|a| 3 * nodes[a / 3] + a % 3)
}

fn embed_vec<S: Embed<M, R>, const M: usize, const R: usize>(
    v: &[S::Small; 3],
    map: &[usize; M],
) -> [S; 3] {
    std::array::from_fn(|c| S::embed(&v[c], map))
}

fn embed_quat<S: Embed<M, R>, const M: usize, const R: usize>(
    q: &Quat<S::Small>,
    map: &[usize; M],
) -> Quat<S> {
    Quat {
        w: S::embed(&q.w, map),
        v: embed_vec::<S, M, R>(&q.v, map),
    }
}

/// The linearisation of the nodal velocities and accelerations in the Newton increments of a
/// time step ([`super::dynamics`]): `d xdd_J = c_a du_J`, `d v_J = c_v du_J`, `d a_J = d_a[J]
/// dtheta_J`, `d w_J = d_w[J] dtheta_J` (spatial, element node order).
#[derive(Debug, Clone, Copy)]
pub struct InertiaLinearisation {
    /// `d xdd / d u` [1/s^2].
    pub c_a: f64,
    /// `d v / d u` [1/s].
    pub c_v: f64,
    /// `d a_J / d theta_J` [1/s^2].
    pub d_a: [nalgebra::Matrix3<f64>; MAX_NODES],
    /// `d w_J / d theta_J` [1/s].
    pub d_w: [nalgebra::Matrix3<f64>; MAX_NODES],
}

fn skew3(a: &Vector3<f64>) -> nalgebra::Matrix3<f64> {
    super::rotation::skew(a)
}

/// `Lambda J_rho Lambda^T u` over a generic scalar.
fn spatial_inertia_generic<S: Scalar>(l: &Quat<S>, s: &Section3, u: &[S; 3]) -> [S; 3] {
    let m = l.rotate_inv(u);
    let jm = [
        m[0].scale(s.rho_i2 + s.rho_i3),
        m[1].scale(s.rho_i2),
        m[2].scale(s.rho_i3),
    ];
    l.rotate(&jm)
}

/// `Lambda J_rho Lambda^T u`.
fn spatial_inertia(l: &Quat<f64>, s: &Section3, u: &Vector3<f64>) -> Vector3<f64> {
    let r = spatial_inertia_generic(l, s, &[u.x, u.y, u.z]);
    Vector3::new(r[0], r[1], r[2])
}

/// `Lambda J_rho Lambda^T`.
fn spatial_inertia_matrix(l: &Quat<f64>, s: &Section3) -> nalgebra::Matrix3<f64> {
    let mut j = nalgebra::Matrix3::zeros();
    for c in 0..3 {
        let mut e = Vector3::zeros();
        e[c] = 1.0;
        j.set_column(c, &spatial_inertia(l, s, &e));
    }
    j
}

/// The value of a quaternion over a generic scalar.
fn quat_val<S: Scalar>(q: &Quat<S>) -> Quat<f64> {
    Quat {
        w: q.w.val(),
        v: [q.v[0].val(), q.v[1].val(), q.v[2].val()],
    }
}
