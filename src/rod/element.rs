//! The planar geometrically exact rod element (Reissner 1972; Simo and Vu-Quoc 1986).
//!
//! # Kinematics
//! The centreline `phi(S) = X(S) + u(S)` and the section angle `theta(S) = theta0(S) + dtheta(S)`
//! are interpolated with the Lagrange functions `N_I(xi)` of order p = 1, 2, 3 ([`super::shape`],
//! nodes ordered end, end, interior): `phi = sum N_I (X_I + u_I)`, `theta = sum N_I (theta0_I +
//! dtheta_I)`. The element dofs are `(u_x, u_y, dtheta)` per node, in element node order, so the
//! rotation dof is the *increment* from the reference director angle `theta0_I`. The reference
//! arc length is that of the interpolated reference curve, `dS = |X_xi| dxi`, and `(.)' = d/dS`.
//!
//! Directors `a1 = (cos theta, sin theta)`, `a2 = (-sin theta, cos theta)`; `Lambda(theta) =
//! [a1 a2]`. Strains (docs/physics.md Sec. 4, measured from the reference state so an initially curved
//! or inclined element is stress free):
//!
//! ```text
//! (Gamma1, Gamma2) = Lambda(theta)^T phi' - Lambda(theta0)^T X'     axial, shear   [-]
//! K                = theta' - theta0'                               curvature      [1/m]
//! ```
//!
//! # Resultants, energy, internal force, tangent
//! `N = EA Gamma1`, `Q = kappa G A Gamma2`, `M = EI K` (section at the point, [`super::section`]);
//! strain energy `Pi = 1/2 int (N Gamma1 + Q Gamma2 + M K) dS` \[J\]. With `p1 = phi'.a1`,
//! `p2 = phi'.a2` the first variation gives
//!
//! ```text
//! f_I^phi   = int N_I' (N a1 + Q a2) dS
//! f_I^theta = int [ N_I (N p2 - Q p1) + N_I' M ] dS
//! ```
//!
//! and the consistent tangent is `int B^T D B dS + K_geo`, with the rows of `B` for node I
//! `dGamma1 = [N_I' a1^T, N_I p2]`, `dGamma2 = [N_I' a2^T, -N_I p1]`, `dK = [0, 0, N_I']`,
//! `D = diag(EA, kappa G A, EI)` and the geometric (initial-stress) part
//!
//! ```text
//! K_geo[phi_I, theta_J]   = int N_I' N_J (N a2 - Q a1) dS      (and its transpose)
//! K_geo[theta_I, theta_J] = -int N_I N_J (N p1 + Q p2) dS
//! ```
//!
//! It is symmetric (hyperelastic rod), checked against finite differences in `tests/rod.rs`.
//! Sign convention: `f_int` is the force the element exerts *on the nodes' equilibrium equations*,
//! internal minus external as in [`crate::model::Effect`]; `N > 0` is tension, `M > 0` bends the rod
//! counter-clockwise along its length.
//!
//! # Integration
//! The internal force, energy and tangent use *reduced* Gauss integration with p points for order
//! p, which removes shear (and membrane) locking of the equal-order interpolation of `phi` and
//! `theta` (Simo and Vu-Quoc 1986, Sec. 5): the shear strain is then only sampled where the
//! interpolated `phi'` and `theta` are consistent. Each element still has the correct rank (3 rigid
//! modes only) for p = 1, 2, 3. The consistent mass `M = int N^T diag(rho A, rho A, rho I) N dS` is
//! constant in 2-D and is integrated with p + 3 points: exact for a straight element whose `rho I`
//! is a quartic in S (a tapered rectangle or circle).
//!
//! # Sections
//! The element covers the arc-length fraction range `[t0, t1]` of its segment's
//! [`SectionProfile`]; inside the element the fraction is taken linear in `xi`,
//! `t = t0 + (t1 - t0)(1 + xi)/2`, which is exact arc-length interpolation for the equally spaced
//! nodes of a straight element (the mesh builder's), and of the order of the node spacing error for
//! an arc.
//!
//! Units: SI (m, rad, N, N m, J, kg). No allocation happens in the kernels: callers provide the
//! element-sized slices (at most [`MAX_DOFS`] = 12 entries, 144 for a matrix).

use super::section::{Material, SectionProfile, SectionProps};
use super::shape::{
    gauss_legendre, lagrange, reference_shape, stiffness_and_mass_points, ReferenceShape, MAX_ORDER,
};
use crate::{Error, Result};
use nalgebra::Vector2;

/// Largest number of nodes of an element (order 3).
pub const MAX_NODES: usize = MAX_ORDER + 1;
/// Largest number of dofs of an element (order 3): 12.
pub const MAX_DOFS: usize = 3 * MAX_NODES;

/// Precomputed reference data at one quadrature point.
#[derive(Debug, Clone, Copy)]
struct QuadPoint {
    /// Shape function values.
    n: [f64; MAX_NODES],
    /// Shape function derivatives with respect to the reference arc length S [1/m].
    dn: [f64; MAX_NODES],
    /// Weight times `dS/dxi` [m].
    ds: f64,
    /// Section resultant stiffnesses and inertias.
    props: SectionProps,
    /// Reference strains `Lambda(theta0)^T X'`.
    gamma0: [f64; 2],
    /// Reference curvature `theta0'` [1/m].
    kappa0: f64,
}

/// One planar geometrically exact rod element of order 1, 2 or 3.
#[derive(Debug, Clone)]
pub struct RodElement {
    nodes: Vec<usize>,
    dofs: Vec<usize>,
    x_ref: Vec<Vector2<f64>>,
    theta0: Vec<f64>,
    profile: SectionProfile,
    t_range: [f64; 2],
    material: Material,
    stiffness_points: Vec<QuadPoint>,
    mass_points: Vec<QuadPoint>,
}

/// The checks of a rod element's reference data, planar or 3-D (fields under `prefix`): 2 to
/// [`MAX_NODES`] nodes, one reference position and one `orientation` (angle, rotation) per node,
/// all finite (`orientations_finite` says whether the orientations are).
pub(crate) fn check_reference_nodes<const D: usize>(
    prefix: &str,
    nodes: usize,
    x_ref: &[nalgebra::SVector<f64, D>],
    orientations: usize,
    orientations_finite: bool,
    orientation: &str,
) -> Result<()> {
    let m = nodes;
    if !(2..=MAX_NODES).contains(&m) {
        return Err(Error::invalid(
            format!("{prefix}.nodes"),
            m,
            format!("an element needs 2 to {MAX_NODES} nodes (order 1 to {MAX_ORDER})"),
        ));
    }
    if x_ref.len() != m || orientations != m {
        return Err(Error::invalid(
            format!("{prefix}.x_ref"),
            x_ref.len(),
            format!("needs one reference position and {orientation} per node ({m})"),
        ));
    }
    if x_ref.iter().any(|x| !x.iter().all(|c| c.is_finite())) || !orientations_finite {
        return Err(Error::invalid(
            format!("{prefix}.x_ref"),
            format!("{x_ref:?}"),
            format!("reference positions and {orientation}s must be finite"),
        ));
    }
    Ok(())
}

/// The checks of the part `[t0, t1]` of a section profile that a rod element covers (fields
/// under `prefix`): fractions in `[0, 1]`, a valid profile and material.
pub(crate) fn check_profile_span(
    prefix: &str,
    [t0, t1]: [f64; 2],
    profile: &SectionProfile,
    material: &Material,
) -> Result<()> {
    if !(0.0..=1.0).contains(&t0) || !(0.0..=1.0).contains(&t1) {
        return Err(Error::invalid(
            format!("{prefix}.t_range"),
            format!("[{t0}, {t1}]"),
            "arc-length fractions must lie in [0, 1]",
        ));
    }
    profile.validate(&format!("{prefix}.profile"))?;
    material.validate(&format!("{prefix}.material"))
}

impl RodElement {
    /// An element through the global `nodes` (order = `nodes.len() - 1`, ordered end, end,
    /// interior as in [`super::shape`]) with reference positions `x_ref` \[m\], reference director
    /// angles `theta0` \[rad\] per node, covering the fraction range `t_range` of `profile`.
    pub fn new(
        nodes: Vec<usize>,
        x_ref: Vec<Vector2<f64>>,
        theta0: Vec<f64>,
        profile: SectionProfile,
        t_range: [f64; 2],
        material: Material,
    ) -> Result<Self> {
        check_reference_nodes(
            "element",
            nodes.len(),
            &x_ref,
            theta0.len(),
            theta0.iter().all(|t| t.is_finite()),
            "angle",
        )?;
        check_profile_span("element", t_range, &profile, &material)?;
        let mut e = RodElement {
            dofs: nodes
                .iter()
                .flat_map(|&n| (0..3).map(move |c| crate::model::dof(n, c)))
                .collect(),
            nodes,
            x_ref,
            theta0,
            profile,
            t_range,
            material,
            stiffness_points: Vec::new(),
            mass_points: Vec::new(),
        };
        (e.stiffness_points, e.mass_points) =
            stiffness_and_mass_points(e.order(), |x, w| e.reference_point(x, w))?;
        Ok(e)
    }

    fn reference_point(&self, xi: f64, w: f64) -> Result<QuadPoint> {
        let ReferenceShape {
            n,
            dn,
            dn_ds,
            dx,
            j,
        } = reference_shape(self.order(), xi, &self.x_ref, "element.x_ref")?;
        let (mut th, mut dth) = (0.0, 0.0);
        for i in 0..self.nodes.len() {
            th += n[i] * self.theta0[i];
            dth += dn[i] * self.theta0[i];
        }
        let (c, s) = (th.cos(), th.sin());
        let t = dx / j;
        Ok(QuadPoint {
            n,
            dn: dn_ds,
            ds: w * j,
            props: self.profile.props_at(self.fraction_at(xi), &self.material),
            gamma0: [c * t.x + s * t.y, -s * t.x + c * t.y],
            kappa0: dth / j,
        })
    }

    /// Element order p (1, 2 or 3).
    pub fn order(&self) -> usize {
        self.nodes.len() - 1
    }

    /// Global node ids, end, end, interior.
    pub fn nodes(&self) -> &[usize] {
        &self.nodes
    }

    /// Global dofs `3 node + c`, node by node in element order (length `3 (p + 1)`).
    pub fn dofs(&self) -> &[usize] {
        &self.dofs
    }

    /// Number of element dofs.
    pub fn n_dofs(&self) -> usize {
        self.dofs.len()
    }

    /// Reference node positions X_I \[m\].
    pub fn reference_positions(&self) -> &[Vector2<f64>] {
        &self.x_ref
    }

    /// Reference director angles theta0_I \[rad\].
    pub fn reference_angles(&self) -> &[f64] {
        &self.theta0
    }

    /// The section profile of the element's segment.
    pub fn profile(&self) -> &SectionProfile {
        &self.profile
    }

    /// Arc-length fraction range `[t0, t1]` of the segment covered by the element.
    pub fn t_range(&self) -> [f64; 2] {
        self.t_range
    }

    /// The material.
    pub fn material(&self) -> &Material {
        &self.material
    }

    /// Arc-length fraction of the segment profile at parent coordinate `xi`.
    pub fn fraction_at(&self, xi: f64) -> f64 {
        let [t0, t1] = self.t_range;
        t0 + (t1 - t0) * 0.5 * (1.0 + xi)
    }

    /// In-plane thickness h \[m\] at `xi` (the height of the adhesion law).
    pub fn thickness_at(&self, xi: f64) -> f64 {
        self.profile.thickness_at(self.fraction_at(xi))
    }

    /// Out-of-plane width w \[m\] at `xi`.
    pub fn width_at(&self, xi: f64) -> f64 {
        self.profile.width_at(self.fraction_at(xi))
    }

    /// Section properties at `xi`.
    pub fn props_at(&self, xi: f64) -> SectionProps {
        self.profile.props_at(self.fraction_at(xi), &self.material)
    }

    /// `dS/dxi` of the reference curve at `xi` \[m\].
    pub fn reference_jacobian(&self, xi: f64) -> f64 {
        let mut n = [0.0; MAX_NODES];
        let mut dn = [0.0; MAX_NODES];
        lagrange(self.order(), xi, &mut n, &mut dn);
        let dx: Vector2<f64> = self.x_ref.iter().zip(&dn).map(|(x, d)| x * *d).sum();
        dx.norm()
    }

    /// Reference length of the element (Gauss integral of `dS/dxi`, 8 points) \[m\].
    pub fn reference_length(&self) -> f64 {
        let (x, w) = gauss_legendre(8);
        x.iter()
            .zip(&w)
            .map(|(&x, &w)| w * self.reference_jacobian(x))
            .sum()
    }

    /// Internal force `fe` (overwritten, length `3 (p + 1)`) and, if given, the consistent tangent
    /// `ke` (overwritten, row-major `(3 (p + 1))^2`) at the element dofs `ue`; returns the strain
    /// energy \[J\].
    pub fn internal_force(&self, ue: &[f64], fe: &mut [f64], mut ke: Option<&mut [f64]>) -> f64 {
        let m = self.nodes.len();
        let nd = 3 * m;
        debug_assert!(ue.len() >= nd && fe.len() >= nd);
        fe[..nd].iter_mut().for_each(|x| *x = 0.0);
        if let Some(k) = ke.as_deref_mut() {
            debug_assert!(k.len() >= nd * nd);
            k[..nd * nd].iter_mut().for_each(|x| *x = 0.0);
        }
        let mut energy = 0.0;
        // B matrix rows (Gamma1, Gamma2, K) for the element dofs
        let mut b1 = [0.0; MAX_DOFS];
        let mut b2 = [0.0; MAX_DOFS];
        let mut b3 = [0.0; MAX_DOFS];
        for q in &self.stiffness_points {
            let (dphi, theta, dtheta) = self.interpolate(q, ue);
            let (c, s) = (theta.cos(), theta.sin());
            let a1 = [c, s];
            let a2 = [-s, c];
            let p1 = dphi[0] * c + dphi[1] * s;
            let p2 = -dphi[0] * s + dphi[1] * c;
            let g1 = p1 - q.gamma0[0];
            let g2 = p2 - q.gamma0[1];
            let k = dtheta - q.kappa0;
            let pr = &q.props;
            let (nn, qq, mm) = (pr.ea * g1, pr.gas * g2, pr.ei * k);
            energy += 0.5 * (nn * g1 + qq * g2 + mm * k) * q.ds;
            for i in 0..m {
                let (ni, dni) = (q.n[i], q.dn[i]);
                b1[3 * i] = dni * a1[0];
                b1[3 * i + 1] = dni * a1[1];
                b1[3 * i + 2] = ni * p2;
                b2[3 * i] = dni * a2[0];
                b2[3 * i + 1] = dni * a2[1];
                b2[3 * i + 2] = -ni * p1;
                b3[3 * i] = 0.0;
                b3[3 * i + 1] = 0.0;
                b3[3 * i + 2] = dni;
            }
            for a in 0..nd {
                fe[a] += q.ds * (nn * b1[a] + qq * b2[a] + mm * b3[a]);
            }
            if let Some(kk) = ke.as_deref_mut() {
                // The material part B^T D B ds is symmetric: its upper triangle here, mirrored
                // below once all points are summed.
                let (ea, gas, ei) = (pr.ea * q.ds, pr.gas * q.ds, pr.ei * q.ds);
                for a in 0..nd {
                    let row = &mut kk[a * nd..(a + 1) * nd];
                    let (x1, x2, x3) = (ea * b1[a], gas * b2[a], ei * b3[a]);
                    for b in a..nd {
                        row[b] += x1 * b1[b] + x2 * b2[b] + x3 * b3[b];
                    }
                }
                // geometric stiffness (symmetric too: the upper triangle)
                let v = [nn * a2[0] - qq * a1[0], nn * a2[1] - qq * a1[1]];
                let tt = -(nn * p1 + qq * p2);
                for i in 0..m {
                    for j in 0..m {
                        let ti = 3 * i + 2;
                        let tj = 3 * j + 2;
                        let w = q.ds * q.dn[i] * q.n[j];
                        for cc in 0..2 {
                            // the pair (3i + cc, tj) and (tj, 3i + cc): one is in the upper triangle
                            let (r, c) = ((3 * i + cc).min(tj), (3 * i + cc).max(tj));
                            kk[r * nd + c] += w * v[cc];
                        }
                        if ti <= tj {
                            kk[ti * nd + tj] += q.ds * q.n[i] * q.n[j] * tt;
                        }
                    }
                }
            }
        }
        if let Some(kk) = ke {
            for a in 0..nd {
                for b in 0..a {
                    kk[a * nd + b] = kk[b * nd + a];
                }
            }
        }
        energy
    }

    /// `phi'`, `theta`, `theta'` at a quadrature point.
    #[inline]
    fn interpolate(&self, q: &QuadPoint, ue: &[f64]) -> ([f64; 2], f64, f64) {
        let mut dphi = [0.0; 2];
        let (mut th, mut dth) = (0.0, 0.0);
        for i in 0..self.nodes.len() {
            let x = [self.x_ref[i].x + ue[3 * i], self.x_ref[i].y + ue[3 * i + 1]];
            dphi[0] += q.dn[i] * x[0];
            dphi[1] += q.dn[i] * x[1];
            let t = self.theta0[i] + ue[3 * i + 2];
            th += q.n[i] * t;
            dth += q.dn[i] * t;
        }
        (dphi, th, dth)
    }

    /// The consistent mass matrix (row-major, `(3 (p + 1))^2`), written into `me`.
    pub fn mass(&self, me: &mut [f64]) {
        let m = self.nodes.len();
        let nd = 3 * m;
        me[..nd * nd].iter_mut().for_each(|x| *x = 0.0);
        for q in &self.mass_points {
            for i in 0..m {
                for j in i..m {
                    let w = q.ds * q.n[i] * q.n[j];
                    me[(3 * i) * nd + 3 * j] += w * q.props.rho_a;
                    me[(3 * i + 1) * nd + 3 * j + 1] += w * q.props.rho_a;
                    me[(3 * i + 2) * nd + 3 * j + 2] += w * q.props.rho_i;
                }
            }
        }
        // mirror the upper triangle: exactly symmetric
        for a in 0..nd {
            for b in 0..a {
                me[a * nd + b] = me[b * nd + a];
            }
        }
    }

    /// Stress resultants `(N, Q, M)` [N, N, N m] at parent coordinate `xi`. The strains converge
    /// fastest at the reduced Gauss points ([`Self::stiffness_points`]); elsewhere they are the
    /// interpolated fields' strains.
    pub fn resultants(&self, ue: &[f64], xi: f64) -> (f64, f64, f64) {
        let q = self
            .reference_point(xi, 0.0)
            .expect("reference curve validated at construction");
        let (dphi, theta, dtheta) = self.interpolate(&q, ue);
        let (c, s) = (theta.cos(), theta.sin());
        let g1 = dphi[0] * c + dphi[1] * s - q.gamma0[0];
        let g2 = -dphi[0] * s + dphi[1] * c - q.gamma0[1];
        let k = dtheta - q.kappa0;
        (q.props.ea * g1, q.props.gas * g2, q.props.ei * k)
    }

    /// Parent coordinates of the reduced Gauss points (p points for order p).
    pub fn stiffness_points(&self) -> Vec<f64> {
        gauss_legendre(self.order()).0
    }

    /// Current centreline position \[m\] and total section angle `theta0 + dtheta` \[rad\] at `xi`.
    pub fn position(&self, ue: &[f64], xi: f64) -> (Vector2<f64>, f64) {
        let mut n = [0.0; MAX_NODES];
        let mut dn = [0.0; MAX_NODES];
        lagrange(self.order(), xi, &mut n, &mut dn);
        let mut x = Vector2::zeros();
        let mut th = 0.0;
        for i in 0..self.nodes.len() {
            x += n[i] * (self.x_ref[i] + Vector2::new(ue[3 * i], ue[3 * i + 1]));
            th += n[i] * (self.theta0[i] + ue[3 * i + 2]);
        }
        (x, th)
    }

    /// Copy the element dofs out of a global vector into `ue`.
    #[inline]
    pub fn gather(&self, u: &[f64], ue: &mut [f64]) {
        for (a, &d) in self.dofs.iter().enumerate() {
            ue[a] = u[d];
        }
    }
}
