//! Structured quadrilateral meshes with grading toward the contact zone.
//!
//! A mesh is a logical `ni x nj` grid of nodes (`node = i + ni j`) mapped to the plane. Row `j = 0`
//! is the contact surface; it is traversed with increasing `i` and the body lies on its left, so the
//! outward normal of an edge with tangent `t` is `(t_y, -t_x) / |t|`. Two maps:
//!
//! - [`QuadMesh::rectangle`]: `x = x0 + s_i`, `y = y0 + d_j` (plane-strain block, flat punch);
//! - [`QuadMesh::sphere_cap`]: the cap of a ball of radius `R` whose lowest point is `(0, y0)`,
//!   `x = (R - d_j) sin(psi_i)`, `y = y0 + R - (R - d_j) cos(psi_i)` with polar angle `psi` from the
//!   lowest point and depth `d` below the surface. Row `i = 0` lies on the axis `x = 0` (the
//!   axisymmetric axis, or the symmetry plane of a plane-strain cylinder); the last row `j` is the
//!   concentric inner face `|x - c| = R - D`, where the far-side displacement is imposed.
//!
//! Breakpoints (element boundaries) along each direction come from [`graded`] (geometric sizes) or
//! [`two_zone`] (uniform in a zone of interest, geometric beyond); quadratic meshes put the middle
//! node at the parameter midpoint.

use crate::model::{dof, Constraint, Motion};
use nalgebra::Vector2;

/// Breakpoints `0 = b_0 < ... < b_n = length` of `n` elements whose sizes grow by `ratio`.
pub fn graded(length: f64, n: usize, ratio: f64) -> Vec<f64> {
    let sizes: Vec<f64> = (0..n).map(|k| ratio.powi(k as i32)).collect();
    let total: f64 = sizes.iter().sum();
    let mut b = vec![0.0];
    let mut acc = 0.0;
    for s in sizes {
        acc += s;
        b.push(length * acc / total);
    }
    b
}

/// Breakpoints: `n_fine` uniform elements over `[0, fine]`, then elements growing geometrically
/// from the fine size by `ratio` until `length` is reached (the last one is stretched to fit).
pub fn two_zone(fine: f64, n_fine: usize, length: f64, ratio: f64) -> Vec<f64> {
    let h = fine / n_fine as f64;
    let mut b: Vec<f64> = (0..=n_fine).map(|k| h * k as f64).collect();
    let mut size = h;
    let mut x = fine;
    while x < length - 1e-9 * length {
        size *= ratio;
        let next = x + size;
        if next + 0.5 * size * ratio >= length {
            b.push(length);
            break;
        }
        b.push(next);
        x = next;
    }
    b
}

/// Node parameters of an order-`p` subdivision of the breakpoints (middle nodes at midpoints).
fn node_params(breaks: &[f64], order: usize) -> Vec<f64> {
    let mut out = vec![breaks[0]];
    for w in breaks.windows(2) {
        for k in 1..=order {
            out.push(w[0] + (w[1] - w[0]) * k as f64 / order as f64);
        }
    }
    out
}

/// A structured quad mesh (see module docs for the node numbering and orientation).
#[derive(Debug, Clone)]
pub struct QuadMesh {
    /// Reference node positions \[m\].
    pub nodes: Vec<Vector2<f64>>,
    /// Element connectivities (lexicographic local order, see [`super::solid`]).
    pub elements: Vec<Vec<usize>>,
    /// Element order (1 = Q4, 2 = Q9).
    pub order: usize,
    /// Nodes per grid row (along i) and column (along j).
    pub ni: usize,
    /// Nodes along j.
    pub nj: usize,
}

impl QuadMesh {
    fn build(
        s_breaks: &[f64],
        d_breaks: &[f64],
        order: usize,
        map: impl Fn(f64, f64) -> Vector2<f64>,
    ) -> Self {
        let s = node_params(s_breaks, order);
        let d = node_params(d_breaks, order);
        let (ni, nj) = (s.len(), d.len());
        let mut nodes = Vec::with_capacity(ni * nj);
        for dj in &d {
            for si in &s {
                nodes.push(map(*si, *dj));
            }
        }
        let (ei, ej) = (s_breaks.len() - 1, d_breaks.len() - 1);
        let mut elements = Vec::with_capacity(ei * ej);
        for b in 0..ej {
            for a in 0..ei {
                let mut conn = Vec::with_capacity((order + 1) * (order + 1));
                for jj in 0..=order {
                    for ii in 0..=order {
                        conn.push(order * a + ii + ni * (order * b + jj));
                    }
                }
                elements.push(conn);
            }
        }
        QuadMesh {
            nodes,
            elements,
            order,
            ni,
            nj,
        }
    }

    /// Rectangle with lower-left corner `(x0, y0)`, breakpoints `xs` along x and `ys` along y
    /// (each starting at 0); row `j = 0` is the bottom face `y = y0`.
    pub fn rectangle(x0: f64, y0: f64, xs: &[f64], ys: &[f64], order: usize) -> Self {
        Self::build(xs, ys, order, |s, d| Vector2::new(x0 + s, y0 + d))
    }

    /// Cap of a ball of `radius` with lowest point `(0, y0)`: polar-angle breakpoints `psis` \[rad\]
    /// from 0 and depth breakpoints `depths` \[m\] from 0 (see module docs).
    pub fn sphere_cap(radius: f64, y0: f64, psis: &[f64], depths: &[f64], order: usize) -> Self {
        Self::build(psis, depths, order, |psi, d| {
            let rho = radius - d;
            Vector2::new(rho * psi.sin(), y0 + radius - rho * psi.cos())
        })
    }

    /// Node at grid position `(i, j)`.
    pub fn node(&self, i: usize, j: usize) -> usize {
        i + self.ni * j
    }

    /// Nodes of grid row `j` (all i).
    pub fn row(&self, j: usize) -> Vec<usize> {
        (0..self.ni).map(|i| self.node(i, j)).collect()
    }

    /// Nodes of grid column `i` (all j).
    pub fn column(&self, i: usize) -> Vec<usize> {
        (0..self.nj).map(|j| self.node(i, j)).collect()
    }

    /// Boundary edges of row `j = 0` (the contact surface), `order + 1` nodes each, ascending `i`.
    pub fn contact_edges(&self) -> Vec<Vec<usize>> {
        let p = self.order;
        (0..(self.ni - 1) / p)
            .map(|e| (0..=p).map(|k| self.node(p * e + k, 0)).collect())
            .collect()
    }

    /// Elements of the first `layers` element rows below the contact surface.
    pub fn contact_layer_elements(&self, layers: usize) -> Vec<Vec<usize>> {
        let per_row = (self.ni - 1) / self.order;
        self.elements
            .iter()
            .take(per_row * layers)
            .cloned()
            .collect()
    }

    /// Constraints fixing dof 2 (the rod rotation, unused by solids) of every node.
    pub fn fix_rotations(&self) -> Vec<Constraint> {
        (0..self.nodes.len())
            .map(|a| Constraint {
                dof: dof(a, 2),
                motion: Motion::Fixed,
            })
            .collect()
    }
}
