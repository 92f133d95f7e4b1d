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
//! The discrete energy `Pi_h(du, dpsi) = Pi(x_I + du_I, exp(dpsi_I) Lambda_I)` is evaluated once
//! with second-order forward differentiation ([`super::jet`]), which gives its exact gradient
//! `g` and Hessian `H` at `du = dpsi = 0`. The internal force is `f = g` (for a node's rotation
//! dofs it is the spatial moment conjugate to `dpsi`). The tangent of `f` under the
//! multiplicative update is not `H`: since `exp(eta) exp(dpsi) = exp(eta + dpsi + 1/2 eta x dpsi
//! + ...)`,
//!
//! ```text
//! K = d f(exp(dpsi) Lambda) / d dpsi = H - 1/2 hat(f_I^psi)     on each node's rotation block
//! ```
//!
//! so `K` is unsymmetric away from equilibrium; assembled, the skew part is `-1/2 hat` of the
//! nodal moment residual, which vanishes at equilibrium for nodes without an applied moment
//! (a node loaded by a dead moment keeps it: a dead moment is not conservative in 3-D). `K`
//! is checked against central differences of `f` with the perturbation applied through the
//! multiplicative update, and `f` against differences of the energy (`tests/rod3d.rs`).
//!
//! **Only the rotations are seeded.** The positions enter the energy only through
//! `phi' = sum N_I' (x_I + du_I)`, linearly, and only in `Gamma = Lambda^T phi' - Gamma_0`. So
//! the jets carry the `3 (p + 1)` rotation increments alone (the positions are constants in
//! them), and the position derivatives are written in closed form at each point, with the
//! spatial force `n = Lambda C_N Gamma` (its rotation derivatives from the same jets, first
//! order):
//!
//! ```text
//! d Pi / d du_I          = int N_I' n dS
//! d2 Pi / d du_I d du_J  = int N_I' N_J' Lambda C_N Lambda^T dS
//! d2 Pi / d du_I d dpsi  = int N_I' (d n / d dpsi) dS        (and its transpose)
//! ```
//!
//! The rotation entries of `g` and `H` are then the jets' of the all-dofs evaluation exactly (the
//! same operations on the same values; the position seeds only added exact zeros to them), and
//! the position entries agree with it to round-off (`tests/rod3d.rs`;
//! [`Rod3Element::internal_force_all_dofs`] keeps the all-dofs evaluation as the reference). A
//! Hessian over `3 (p + 1)` instead of `6 (p + 1)` variables has a quarter of the entries, and
//! the element's jets were where a 3-D time step's time went.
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

use super::jet::{Dual, Jet, Scalar, Seeded};
use super::rotation::{axpy, exp_quat, log_quat, tangent_apply, Quat};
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

    /// Reference rotation and the nodal rotation vectors relative to it.
    fn local_rotations<S: Scalar>(
        &self,
        q: &[Quat<S>; MAX_NODES],
    ) -> (Quat<S>, [[S; 3]; MAX_NODES]) {
        let (i, j) = reference_pair(self.order());
        let qr = if i == j {
            q[i]
        } else {
            let half = log_quat(&q[i].conj().mul(&q[j]));
            q[i].mul(&exp_quat(&[
                half[0].scale(0.5),
                half[1].scale(0.5),
                half[2].scale(0.5),
            ]))
        };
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
            dphi = axpy(&dphi, S::cst(p.dn[k]), &x[k]);
            ps = axpy(&ps, S::cst(p.n[k]), &psi[k]);
            dps = axpy(&dps, S::cst(p.dn[k]), &psi[k]);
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
            pos = axpy(&pos, S::cst(n[k]), &x[k]);
            ps = axpy(&ps, S::cst(n[k]), &psi[k]);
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
            2 => self.differentiate_rotations::<6>(x, q, fe, ke),
            3 => self.differentiate_rotations::<9>(x, q, fe, ke),
            _ => self.differentiate_rotations::<12>(x, q, fe, ke),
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

    /// The energy's derivatives with only the nodal rotations seeded (`R = 3 (p + 1)`
    /// variables, node `i`'s `dpsi` as variables `3 i .. 3 i + 3`) and the positions' in closed
    /// form (module docs): the energy over `S`, and per node `k` the force `f_u,k`, its
    /// derivatives in the rotations and the position-position blocks `K_uu,kl`.
    fn rotation_seeded<S: Seeded<R>, const R: usize>(
        &self,
        x: &[Vector3<f64>],
        q: &[UnitQuaternion<f64>],
    ) -> RotationSeeded<S, R> {
        let m = self.nodes.len();
        debug_assert_eq!(R, 3 * m);
        let zero = S::cst(0.0);
        let mut qs = [Quat {
            w: S::cst(1.0),
            v: [zero; 3],
        }; MAX_NODES];
        for i in 0..m {
            let dpsi: [S; 3] = std::array::from_fn(|c| S::var(0.0, 3 * i + c));
            qs[i] = exp_quat(&dpsi).mul(&Quat::from_unit(&q[i]));
        }
        let (qr, psi) = self.local_rotations(&qs);
        let mut out = RotationSeeded {
            energy: zero,
            fu: [[0.0; 3]; MAX_NODES],
            fu_psi: [[[0.0; R]; 3]; MAX_NODES],
            kuu: [[nalgebra::Matrix3::zeros(); MAX_NODES]; MAX_NODES],
        };
        for p in &self.points {
            let (mut dphi, mut ps, mut dps) = ([0.0; 3], [zero; 3], [zero; 3]);
            for k in 0..m {
                dphi = axpy(&dphi, p.dn[k], &[x[k].x, x[k].y, x[k].z]);
                ps = axpy(&ps, S::cst(p.n[k]), &psi[k]);
                dps = axpy(&dps, S::cst(p.dn[k]), &psi[k]);
            }
            let lam = qr.mul(&exp_quat(&ps));
            let g = lam.rotate_inv(&dphi.map(S::cst));
            let kap = tangent_apply(&ps, &dps);
            let cn = p.section.force_stiffness();
            let cm = p.section.moment_stiffness();
            let mut sn = [Dual::<R>::cst(0.0); 3];
            for c in 0..3 {
                let gc = g[c] - S::cst(p.gamma0[c]);
                let kc = kap[c] - S::cst(p.kappa0[c]);
                out.energy = out.energy
                    + (gc * gc).scale(0.5 * cn[c] * p.ds)
                    + (kc * kc).scale(0.5 * cm[c] * p.ds);
                sn[c] = gc.to_dual().scale(cn[c] * p.ds);
            }
            // d e / d phi' = Lambda C_N (Gamma - Gamma_0) dS: the spatial force, with its
            // derivatives in the rotations
            let ld = Quat {
                w: lam.w.to_dual(),
                v: lam.v.map(|c| c.to_dual()),
            };
            let n = ld.rotate(&sn);
            let lv = quat_val(&lam);
            let cols: [[f64; 3]; 3] = std::array::from_fn(|c| {
                let mut e = [0.0; 3];
                e[c] = 1.0;
                lv.rotate(&e)
            });
            let mut a = nalgebra::Matrix3::zeros();
            for c in 0..3 {
                let col = Vector3::from(cols[c]);
                a += (cn[c] * p.ds) * col * col.transpose();
            }
            for k in 0..m {
                for c in 0..3 {
                    out.fu[k][c] += p.dn[k] * n[c].v;
                    for r in 0..R {
                        out.fu_psi[k][c][r] += p.dn[k] * n[c].g[r];
                    }
                }
                for l in 0..m {
                    out.kuu[k][l] += (p.dn[k] * p.dn[l]) * a;
                }
            }
        }
        out
    }

    /// The internal force and tangent from [`Self::rotation_seeded`] (module docs).
    fn differentiate_rotations<const R: usize>(
        &self,
        x: &[Vector3<f64>],
        q: &[UnitQuaternion<f64>],
        fe: &mut [f64],
        ke: Option<&mut [f64]>,
    ) -> f64 {
        let m = self.nodes.len();
        let nd = NODE_DOFS * m;
        let Some(k) = ke else {
            let t = self.rotation_seeded::<Dual<R>, R>(x, q);
            t.force_into(m, fe);
            return t.energy.v;
        };
        let t = self.rotation_seeded::<Jet<R>, R>(x, q);
        t.force_into(m, fe);
        for i in 0..m {
            for j in 0..m {
                for a in 0..3 {
                    for b in 0..3 {
                        let (ua, ra) = (NODE_DOFS * i + a, NODE_DOFS * i + 3 + a);
                        let (ub, rb) = (NODE_DOFS * j + b, NODE_DOFS * j + 3 + b);
                        k[ua * nd + ub] = t.kuu[i][j][(a, b)];
                        k[ua * nd + rb] = t.fu_psi[i][a][3 * j + b];
                        k[rb * nd + ua] = t.fu_psi[i][a][3 * j + b];
                        k[ra * nd + rb] = t.energy.hessian(3 * i + a, 3 * j + b);
                    }
                }
            }
        }
        multiplicative_correction(fe, m, k);
        t.energy.v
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
                    ps = axpy(&ps, S::cst(p.n[k]), &psi[k]);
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

/// The derivatives of [`Rod3Element::rotation_seeded`]: the energy over the rotation-seeded
/// scalar, and per node the position force, its rotation derivatives and the position blocks.
struct RotationSeeded<S, const R: usize> {
    energy: S,
    fu: [[f64; 3]; MAX_NODES],
    fu_psi: [[[f64; R]; 3]; MAX_NODES],
    kuu: [[nalgebra::Matrix3<f64>; MAX_NODES]; MAX_NODES],
}

impl<S: Seeded<R>, const R: usize> RotationSeeded<S, R> {
    /// The internal force of the element's `m` nodes into `fe` (element dof order).
    fn force_into(&self, m: usize, fe: &mut [f64]) {
        for i in 0..m {
            for c in 0..3 {
                fe[NODE_DOFS * i + c] = self.fu[i][c];
                fe[NODE_DOFS * i + 3 + c] = self.energy.grad()[3 * i + c];
            }
        }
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
