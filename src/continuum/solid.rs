//! Nonlinear solid quadrilaterals (Q4, Q9) for plane strain and axisymmetry, as an [`Effect`].
//!
//! Total Lagrangian: nodal forces `f_a = int_Omega0 P : dF/dx_a dV` and the consistent tangent
//! `K_ab = int_Omega0 dF/dx_a : A : dF/dx_b dV` with the neo-Hookean `P`, `A` of
//! [`super::material`]. The in-plane deformation gradient is `F_iJ = sum_a x_ai dN_a/dX_J`
//! (i, J in {x, y}); the out-of-plane stretch is `F_33 = 1` (plane strain) or `F_33 = x / X`
//! (axisymmetry: x is the radius, y the axis, `dV = 2 pi X dA`, forces are totals over the
//! circumference). Plane strain forces are per `thickness` (pass 1 m for forces per length).
//!
//! Nodes use dofs 0 and 1 (`u_x`, `u_y`) of the model's three dofs per node; dof 2 must be fixed by
//! the caller (see [`super::mesh::QuadMesh::fix_rotations`]). Element nodes are ordered
//! lexicographically on the tensor grid of the parent square: local node `i + (p+1) j` sits at
//! `(xi_i, eta_j)` with `xi = -1, 1` (p = 1) or `-1, 0, 1` (p = 2).

use super::material::NeoHookean;
use crate::model::{dof, Effect, EnergyKind, MatrixSink, State};
use crate::rod::shape::gauss_legendre;
use crate::{Error, Result};
use nalgebra::{Matrix3, Vector2};

/// Two-dimensional kinematic assumption.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Analysis {
    /// Plane strain with out-of-plane `thickness` \[m\] (forces in N for that thickness).
    PlaneStrain {
        /// Out-of-plane thickness \[m\].
        thickness: f64,
    },
    /// Axisymmetry about the y axis (x = radius >= 0); forces are totals over 2 pi.
    Axisymmetric,
}

impl Analysis {
    /// Measure factor: `thickness` or `2 pi x` at radius `x`.
    #[inline]
    pub fn measure(&self, x: f64) -> f64 {
        match *self {
            Analysis::PlaneStrain { thickness } => thickness,
            Analysis::Axisymmetric => 2.0 * std::f64::consts::PI * x,
        }
    }

    /// `d measure / dx`.
    #[inline]
    pub fn measure_derivative(&self) -> f64 {
        match *self {
            Analysis::PlaneStrain { .. } => 0.0,
            Analysis::Axisymmetric => 2.0 * std::f64::consts::PI,
        }
    }
}

/// Lagrange values and derivatives on the equally spaced ascending nodes of order 1 or 2: the
/// rod's functions ([`crate::rod::shape::lagrange`], which numbers the end nodes first),
/// reordered.
pub fn lagrange_1d(order: usize, xi: f64, n: &mut [f64], dn: &mut [f64]) {
    assert!(
        order == 1 || order == 2,
        "quadrilateral order {order} not supported (1 or 2)"
    );
    crate::rod::shape::lagrange(order, xi, n, dn);
    if order == 2 {
        n.swap(1, 2);
        dn.swap(1, 2);
    }
}

/// Tensor-product shape functions of a quad of `order` at `(xi, eta)`: values and parent
/// derivatives `[dN/dxi, dN/deta]`, `(order + 1)^2` of each.
pub fn quad_shape(order: usize, xi: f64, eta: f64, n: &mut [f64], dn: &mut [[f64; 2]]) {
    let m = order + 1;
    let (mut a, mut da, mut b, mut db) = ([0.0; 3], [0.0; 3], [0.0; 3], [0.0; 3]);
    lagrange_1d(order, xi, &mut a, &mut da);
    lagrange_1d(order, eta, &mut b, &mut db);
    for j in 0..m {
        for i in 0..m {
            n[i + m * j] = a[i] * b[j];
            dn[i + m * j] = [da[i] * b[j], a[i] * db[j]];
        }
    }
}

/// Quadrature point of a reference quad: shape values, reference gradients `dN/dX`, and the
/// reference measure `w det(J0) * (thickness or 2 pi X)`.
#[derive(Debug, Clone)]
pub struct QuadPoint {
    /// Shape function values.
    pub n: Vec<f64>,
    /// Reference gradients `[dN/dX, dN/dY]`.
    pub dn: Vec<[f64; 2]>,
    /// Reference position X.
    pub x0: Vector2<f64>,
    /// `dV` weight (includes the Gauss weight and the thickness or `2 pi X`).
    pub weight: f64,
}

/// A volume quadrature point as the body-force adhesion sees it, 2-D ([`QuadPoint`]) or 3-D
/// ([`super::hex::HexPoint`]): shape values and `dV` weight.
pub trait WeightedShape: std::fmt::Debug + Send + Sync {
    /// `N_a` at the point.
    fn shape(&self) -> &[f64];
    /// The `dV` weight.
    fn weight(&self) -> f64;
}

impl WeightedShape for QuadPoint {
    fn shape(&self) -> &[f64] {
        &self.n
    }
    fn weight(&self) -> f64 {
        self.weight
    }
}

/// Quadrature points of a quad with reference nodes `xe`, `count x count` Gauss points.
pub fn quad_points(
    order: usize,
    xe: &[Vector2<f64>],
    count: usize,
    analysis: &Analysis,
) -> Vec<QuadPoint> {
    let (g, w) = gauss_legendre(count);
    let m = (order + 1) * (order + 1);
    let mut out = Vec::with_capacity(count * count);
    let mut n = vec![0.0; m];
    let mut dn = vec![[0.0; 2]; m];
    for (gj, wj) in g.iter().zip(&w) {
        for (gi, wi) in g.iter().zip(&w) {
            quad_shape(order, *gi, *gj, &mut n, &mut dn);
            let mut jac = [[0.0; 2]; 2]; // jac[i][k] = dX_i / dxi_k
            let mut x0 = Vector2::zeros();
            for a in 0..m {
                x0 += n[a] * xe[a];
                for i in 0..2 {
                    for k in 0..2 {
                        jac[i][k] += xe[a][i] * dn[a][k];
                    }
                }
            }
            let det = jac[0][0] * jac[1][1] - jac[0][1] * jac[1][0];
            let inv = [
                [jac[1][1] / det, -jac[0][1] / det],
                [-jac[1][0] / det, jac[0][0] / det],
            ]; // inv[k][i] = dxi_k / dX_i
            let grads = dn
                .iter()
                .map(|d| {
                    [
                        d[0] * inv[0][0] + d[1] * inv[1][0],
                        d[0] * inv[0][1] + d[1] * inv[1][1],
                    ]
                })
                .collect();
            out.push(QuadPoint {
                n: n.clone(),
                dn: grads,
                x0,
                weight: wi * wj * det.abs() * analysis.measure(x0.x),
            });
        }
    }
    out
}

/// Energy, internal force (`2 nen`, ordered `(a, c)` -> `2 a + c`) and tangent (row-major) of one
/// element at current nodal positions `xc`; `None` if the material inverts at a quadrature point.
pub fn element_response(
    material: &NeoHookean,
    analysis: &Analysis,
    points: &[QuadPoint],
    xc: &[Vector2<f64>],
    with_tangent: bool,
) -> Option<(f64, Vec<f64>, Vec<f64>)> {
    let m = xc.len();
    let nd = 2 * m;
    let (mut f, mut k) = super::adhesion::element_buffers(nd, with_tangent);
    let mut energy = 0.0;
    let axi = matches!(analysis, Analysis::Axisymmetric);
    // dF/dx_(a,c) as up to three (flat index, value) entries
    let mut bmat: Vec<[(usize, f64); 3]> = vec![[(0, 0.0); 3]; nd];
    for q in points {
        let mut fg = Matrix3::zeros();
        let mut xr = 0.0;
        for a in 0..m {
            for i in 0..2 {
                for jj in 0..2 {
                    fg[(i, jj)] += xc[a][i] * q.dn[a][jj];
                }
            }
            xr += q.n[a] * xc[a].x;
        }
        fg[(2, 2)] = if axi { xr / q.x0.x } else { 1.0 };
        let st = material.evaluate(&fg)?;
        energy += st.energy * q.weight;
        for a in 0..m {
            for c in 0..2 {
                let hoop = if axi && c == 0 { q.n[a] / q.x0.x } else { 0.0 };
                bmat[2 * a + c] = [(3 * c, q.dn[a][0]), (3 * c + 1, q.dn[a][1]), (8, hoop)];
            }
        }
        for (p, bp) in bmat.iter().enumerate() {
            let mut s = 0.0;
            for &(ij, v) in bp {
                s += st.stress[(ij / 3, ij % 3)] * v;
            }
            f[p] += s * q.weight;
        }
        if with_tangent {
            for (p, bp) in bmat.iter().enumerate() {
                // row of A contracted with bp
                let mut row = [0.0; 9];
                for &(ij, v) in bp {
                    if v != 0.0 {
                        for (kl, r) in row.iter_mut().enumerate() {
                            *r += v * st.tangent[ij][kl];
                        }
                    }
                }
                for (qq, bq) in bmat.iter().enumerate() {
                    let mut s = 0.0;
                    for &(kl, v) in bq {
                        s += row[kl] * v;
                    }
                    k[p * nd + qq] += s * q.weight;
                }
            }
        }
    }
    Some((energy, f, k))
}

/// A deformable solid meshed with quadrilaterals: the elastic effect `f_int`, `K_T`.
#[derive(Debug, Clone)]
pub struct SolidBody {
    name: String,
    material: NeoHookean,
    analysis: Analysis,
    order: usize,
    elements: Vec<Vec<usize>>,
    points: Vec<Vec<QuadPoint>>,
    reference: Vec<Vector2<f64>>,
}

impl SolidBody {
    /// A solid over `elements` (global node indices into `nodes`, the model's reference nodes) of
    /// `order` 1 (Q4, 2x2 Gauss) or 2 (Q9, 3x3 Gauss).
    pub fn new(
        name: impl Into<String>,
        material: NeoHookean,
        analysis: Analysis,
        order: usize,
        nodes: &[Vector2<f64>],
        elements: Vec<Vec<usize>>,
    ) -> Result<Self> {
        if !(1..=2).contains(&order) {
            return Err(Error::invalid(
                "solid.order",
                order,
                "must be 1 (Q4) or 2 (Q9)",
            ));
        }
        crate::error::require_positive("solid.material.mu", material.mu, "Pa")?;
        crate::error::require_non_negative("solid.material.lambda", material.lambda, "Pa")?;
        let m = (order + 1) * (order + 1);
        let mut points = Vec::with_capacity(elements.len());
        for (e, conn) in elements.iter().enumerate() {
            if conn.len() != m || conn.iter().any(|&a| a >= nodes.len()) {
                return Err(Error::invalid(
                    format!("solid.elements[{e}]"),
                    format!("{conn:?}"),
                    format!("needs {m} node indices below {}", nodes.len()),
                ));
            }
            let xe: Vec<_> = conn.iter().map(|&a| nodes[a]).collect();
            points.push(quad_points(order, &xe, order + 1, &analysis));
        }
        Ok(SolidBody {
            name: name.into(),
            material,
            analysis,
            order,
            elements,
            points,
            reference: nodes.to_vec(),
        })
    }

    /// Element order (1 = Q4, 2 = Q9).
    pub fn order(&self) -> usize {
        self.order
    }

    /// The material.
    pub fn material(&self) -> &NeoHookean {
        &self.material
    }

    fn current(&self, conn: &[usize], u: &[f64]) -> Vec<Vector2<f64>> {
        conn.iter()
            .map(|&a| self.reference[a] + Vector2::new(u[dof(a, 0)], u[dof(a, 1)]))
            .collect()
    }
}

fn element_dofs(conn: &[usize]) -> Vec<usize> {
    conn.iter().flat_map(|&a| [dof(a, 0), dof(a, 1)]).collect()
}

fn inverted(e: usize) -> Error {
    Error::NonFinite {
        what: format!("deformation gradient (element {e} inverted, det F <= 0)"),
        step: 0,
        time: 0.0,
        iteration: 0,
    }
}

/// The assembly of a body of solid elements (the 2-D [`SolidBody`], the 3-D
/// [`super::hex::HexBody`]): `element(e, with_k)` gives element `e`'s dofs, internal force and
/// tangent (row-major, empty without `with_k`), which are added to `r` and the sink.
pub(crate) fn assemble_elements(
    n_elements: usize,
    r: &mut [f64],
    k: Option<&mut MatrixSink>,
    mut element: impl FnMut(usize, bool) -> Result<(Vec<usize>, Vec<f64>, Vec<f64>)>,
) -> Result<()> {
    let with_k = k.is_some();
    let mut sink = k;
    for e in 0..n_elements {
        let (dofs, fe, ke) = element(e, with_k)?;
        for (i, &d) in dofs.iter().enumerate() {
            r[d] += fe[i];
        }
        if let Some(sk) = sink.as_deref_mut() {
            sk.add_block(&dofs, &ke);
        }
    }
    Ok(())
}

/// The strain energy of a body of solid elements: the sum of `element(e)` over its elements, in
/// order (`None` if an element is inverted).
pub(crate) fn strain_energy(
    n_elements: usize,
    element: impl FnMut(usize) -> Option<f64>,
) -> Option<(EnergyKind, f64)> {
    let mut w = 0.0;
    for energy in (0..n_elements).map(element) {
        w += energy?;
    }
    Some((EnergyKind::Strain, w))
}

impl Effect for SolidBody {
    fn name(&self) -> &str {
        &self.name
    }

    fn connectivity(&self, groups: &mut Vec<Vec<usize>>) {
        groups.extend(self.elements.iter().map(|c| element_dofs(c)));
    }

    fn assemble(&self, s: &State, r: &mut [f64], k: Option<&mut MatrixSink>) -> Result<()> {
        assemble_elements(self.elements.len(), r, k, |e, with_k| {
            let conn = &self.elements[e];
            let xc = self.current(conn, s.u);
            let (_, fe, ke) =
                element_response(&self.material, &self.analysis, &self.points[e], &xc, with_k)
                    .ok_or_else(|| inverted(e))?;
            Ok((element_dofs(conn), fe, ke))
        })
    }

    fn energy(&self, s: &State) -> Option<(EnergyKind, f64)> {
        strain_energy(self.elements.len(), |e| {
            let xc = self.current(&self.elements[e], s.u);
            Some(element_response(&self.material, &self.analysis, &self.points[e], &xc, false)?.0)
        })
    }

    fn is_elastic(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::lagrange_1d;

    /// The 1-D functions of the quads interpolate at their ascending nodes (N_i(xi_j) = delta_ij)
    /// and their derivatives sum to zero (partition of unity). Tolerance: exact arithmetic at the
    /// nodes, 1e-15 off them.
    #[test]
    fn lagrange_1d_is_nodal_on_ascending_nodes() {
        for (order, nodes) in [(1, vec![-1.0, 1.0]), (2, vec![-1.0, 0.0, 1.0])] {
            let (mut n, mut dn) = ([0.0; 3], [0.0; 3]);
            for (j, &x) in nodes.iter().enumerate() {
                lagrange_1d(order, x, &mut n, &mut dn);
                for i in 0..=order {
                    assert_eq!(n[i], if i == j { 1.0 } else { 0.0 }, "order {order}");
                }
            }
            lagrange_1d(order, 0.3, &mut n, &mut dn);
            assert!((n[..=order].iter().sum::<f64>() - 1.0).abs() < 1e-15);
            assert!(dn[..=order].iter().sum::<f64>().abs() < 1e-15);
        }
    }
}
