//! A deformable neighbour: the body-force CGCM (paper eq. 3, 5) of body k against the current
//! surface of a second deformable body l, with the closest-point projection onto l's surface
//! elements.
//!
//! **Energy.** `Pi = int_Omega0k T(r(x)) dV` as in [`super::adhesion::BodyForceAdhesion`], with `r`
//! now the signed distance from the current point `x` of body k to the current surface of body l,
//! discretised as the polyline of l's surface nodes (straight segments between consecutive nodes:
//! the exact surface for Q4, a chord approximation of a Q9 edge). `T` is the flat law: body l is
//! seen as the half-space tangent at the closest point (`J_l = 1`, paper eq. 3, the approximation
//! of the surface formulation's neighbour); its curvature enters at `O(r / R_l)`. `Pi` depends on
//! both bodies' nodes; its gradient and Hessian are the residual and the (symmetric) consistent
//! tangent, and since `Pi` is invariant under a common translation the forces on k and l are
//! equal and opposite.
//!
//! **Projection onto a segment** `p0 -> p1` (body l on its left, outward normal
//! `n = R t / |t|`, `R t = (t_y, -t_x)`, `t = p1 - p0`): with `d = x - p0`, `xi = d.t / |t|^2`,
//! `s = d.t / |t|` and `r = d.n`:
//!
//! ```text
//! dr/dx = n,   dr/dp0 = -(1 - xi) n,   dr/dp1 = -xi n
//! d2r/dd dt = (R - n t^T) / |t|,   d2r/dt2 = (s (n t^T + t n^T) - r n n^T) / |t|^2
//! ```
//!
//! (with `t^ = t / |t|` in the products; chain rule through `d = x - p0`, `t = p1 - p0`). When the
//! closest point is a node `p` of the polyline (the point lies in the wedge beyond a convex node,
//! or beyond an end node), `r = |x - p|`, `dr/dx = -dr/dp = e = (x - p) / r`, and
//! `d2r/dx2 = (I - e e^T) / r`. The two expressions agree in value and gradient on the wedge
//! boundary, so `Pi` is C1.
//!
//! **Failure cases**: a point on the inner side of l's surface (`r <= 0`: interpenetration) or at a
//! node of l, and a degenerate (zero-length) segment, return an error so that Newton cuts the step
//! back. The sparsity pattern is fixed when the effect is built: element e of k is paired with the
//! segments of l within `pairing_radius` of it in the reference configuration; a projection onto
//! an unpaired segment (the bodies slid further than `pairing_radius`) is an error naming the
//! element. The cutoff skips elements of k whose nodes are all farther than `cutoff` from l and
//! quadrature points beyond it.

use super::solid::{quad_points, Analysis, QuadPoint};
use crate::model::{dof, Effect, EnergyKind, MatrixSink, State};
use crate::potential::HamakerLaw;
use crate::{Error, Result};
use nalgebra::{Matrix2, SMatrix, SVector, Vector2};
use std::sync::atomic::{AtomicUsize, Ordering};

type V6 = SVector<f64, 6>;
type M6 = SMatrix<f64, 6, 6>;

/// The projection of a point onto a polyline: distance and derivatives with respect to
/// `z = (x, p0, p1)` of the closest segment.
#[derive(Debug, Clone, Copy)]
pub struct SegmentProjection {
    /// Index of the closest segment.
    pub segment: usize,
    /// Signed distance `r` (positive outside body l) \[m\].
    pub r: f64,
    /// `dr/dz`.
    pub grad: V6,
    /// `d2r/dz2` [1/m].
    pub hessian: M6,
}

fn failure(what: String) -> Error {
    Error::NonFinite {
        what: format!("deformable-neighbour projection: {what}"),
        step: 0,
        time: 0.0,
        iteration: 0,
    }
}

/// Whether a quadrature point `x`, projected onto its paired segments as `p` (onto segment
/// `segment_nodes` of `segs`), interacts: not if it is beyond `cutoff`; an error from
/// `unpaired(message)` if the closest of all the segments (`all`) is not a paired one (the pairing
/// radius is too small); else yes, with the segment's node dofs in the last four of `dofs` (the
/// element's dofs first).
#[allow(clippy::too_many_arguments)]
pub(crate) fn interacts(
    x: &Vector2<f64>,
    p: &SegmentProjection,
    segs: &[[Vector2<f64>; 2]],
    all: &[usize],
    cutoff: f64,
    segment_nodes: [usize; 2],
    dofs: &mut [usize],
    unpaired: impl FnOnce(String) -> Error,
) -> Result<bool> {
    if p.r > cutoff {
        return Ok(false);
    }
    // the paired set must hold the true closest segment
    let global = project_onto_segments(x, segs, all)?;
    if global.r < p.r * (1.0 - 1e-12) {
        return Err(unpaired(format!(
            "the closest segment {} is not paired (increase pair.pairing_radius)",
            global.segment
        )));
    }
    let first = dofs.len() - 4;
    for (k, &a) in segment_nodes.iter().enumerate() {
        dofs[first + 2 * k] = dof(a, 0);
        dofs[first + 2 * k + 1] = dof(a, 1);
    }
    Ok(true)
}

/// Closest-point projection of `x` onto the polyline `segments` (pairs of current end points,
/// body on the left), searching the candidate segment indices `candidates`. See module docs.
pub fn project_onto_segments(
    x: &Vector2<f64>,
    segments: &[[Vector2<f64>; 2]],
    candidates: &[usize],
) -> Result<SegmentProjection> {
    let mut best: Option<(usize, f64, f64)> = None; // (segment, unsigned distance^2, xi clamped)
    for &s in candidates {
        let [p0, p1] = segments[s];
        let t = p1 - p0;
        let tt = t.norm_squared();
        if tt.is_nan() || tt <= 0.0 {
            return Err(failure(format!("segment {s} has zero length")));
        }
        let xi = ((x - p0).dot(&t) / tt).clamp(0.0, 1.0);
        let dist2 = (x - (p0 + xi * t)).norm_squared();
        if best.is_none_or(|b| dist2 < b.1) {
            best = Some((s, dist2, xi));
        }
    }
    let (s, _, xi) = best.ok_or_else(|| failure("no candidate segment".into()))?;
    let [p0, p1] = segments[s];
    let t = p1 - p0;
    let len = t.norm();
    let th = t / len;
    let rot = Matrix2::new(0.0, 1.0, -1.0, 0.0);
    let n = rot * th;
    let d = x - p0;
    let mut grad = V6::zeros();
    let mut hessian = M6::zeros();
    let r;
    if xi > 0.0 && xi < 1.0 {
        r = d.dot(&n);
        let s_al = d.dot(&th);
        let xi = s_al / len;
        // gradient in (d, t), then chain to z = (x, p0, p1): d = x - p0, t = p1 - p0
        let gd = n;
        let gt = -xi * n;
        let hdt: Matrix2<f64> = (rot - n * th.transpose()) / len;
        let htt: Matrix2<f64> = (s_al * (n * th.transpose() + th * n.transpose())
            - r * n * n.transpose())
            / (len * len);
        // J: (d, t) from z; d = [I, -I, 0] z, t = [0, -I, I] z
        let mut j = SMatrix::<f64, 4, 6>::zeros();
        for i in 0..2 {
            j[(i, i)] = 1.0;
            j[(i, 2 + i)] = -1.0;
            j[(2 + i, 2 + i)] = -1.0;
            j[(2 + i, 4 + i)] = 1.0;
        }
        let g4 = SVector::<f64, 4>::new(gd.x, gd.y, gt.x, gt.y);
        let mut h4 = SMatrix::<f64, 4, 4>::zeros();
        h4.fixed_view_mut::<2, 2>(0, 2).copy_from(&hdt);
        h4.fixed_view_mut::<2, 2>(2, 0).copy_from(&hdt.transpose());
        h4.fixed_view_mut::<2, 2>(2, 2).copy_from(&htt);
        grad = j.transpose() * g4;
        hessian = j.transpose() * h4 * j;
    } else {
        // closest point at a node: p0 (xi = 0) or p1 (xi = 1)
        let (p, off) = if xi <= 0.0 { (p0, 2) } else { (p1, 4) };
        let e = x - p;
        let dist = e.norm();
        if dist.is_nan() || dist <= 0.0 {
            return Err(failure(format!("point at node {off} of segment {s}")));
        }
        let e = e / dist;
        // the side: outward when along the segment's outward normal (for a convex node both
        // adjacent normals agree in sign)
        r = if e.dot(&n) >= 0.0 { dist } else { -dist };
        if r > 0.0 {
            let h: Matrix2<f64> = (Matrix2::identity() - e * e.transpose()) / dist;
            for i in 0..2 {
                grad[i] = e[i];
                grad[off + i] = -e[i];
                for k in 0..2 {
                    hessian[(i, k)] = h[(i, k)];
                    hessian[(off + i, off + k)] = h[(i, k)];
                    hessian[(i, off + k)] = -h[(i, k)];
                    hessian[(off + i, k)] = -h[(i, k)];
                }
            }
        }
    }
    if r.is_nan() || r <= 0.0 {
        return Err(failure(format!(
            "point inside the neighbour body (r = {r:.3e} m, segment {s})"
        )));
    }
    Ok(SegmentProjection {
        segment: s,
        r,
        grad,
        hessian,
    })
}

/// Settings of the deformable-neighbour body force.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PairSettings {
    /// The coarse-grained law (A_H, r0).
    pub law: HamakerLaw,
    /// Gauss points per direction over body k's elements.
    pub gauss: usize,
    /// Cutoff distance \[m\].
    pub cutoff: f64,
    /// Reference distance within which an element of k is paired with a segment of l \[m\]
    /// (at least `cutoff` plus the largest relative tangential slip expected).
    pub pairing_radius: f64,
}

impl PairSettings {
    /// Check the settings (both pair effects call this): positive cutoff and pairing radius, the
    /// pairing radius at least the cutoff, at least one Gauss point.
    pub fn validate(&self) -> Result<()> {
        crate::error::require_positive("pair.cutoff", self.cutoff, "m")?;
        crate::error::require_positive("pair.pairing_radius", self.pairing_radius, "m")?;
        if self.pairing_radius < self.cutoff {
            return Err(Error::invalid(
                "pair.pairing_radius",
                self.pairing_radius,
                "must be at least the cutoff",
            ));
        }
        if self.gauss == 0 {
            return Err(Error::invalid("pair.gauss", 0, "must be at least 1"));
        }
        Ok(())
    }
}

/// Body force (paper eq. 3, 5) of the elements of body k against the current surface of a
/// deformable body l (see module docs).
#[derive(Debug)]
pub struct DeformablePairAdhesion {
    settings: PairSettings,
    elements: Vec<Vec<usize>>,
    points: Vec<Vec<QuadPoint>>,
    segments: Vec<[usize; 2]>,
    pairs: Vec<Vec<usize>>,
    reference: Vec<Vector2<f64>>,
    active: AtomicUsize,
}

pub(crate) fn bbox(xs: impl Iterator<Item = Vector2<f64>>) -> [f64; 4] {
    xs.fold(
        [f64::INFINITY, f64::INFINITY, -f64::INFINITY, -f64::INFINITY],
        |b, x| [b[0].min(x.x), b[1].min(x.y), b[2].max(x.x), b[3].max(x.y)],
    )
}

pub(crate) fn bbox_distance(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    let dx = (a[0] - b[2]).max(b[0] - a[2]).max(0.0);
    let dy = (a[1] - b[3]).max(b[1] - a[3]).max(0.0);
    dx.hypot(dy)
}

impl DeformablePairAdhesion {
    /// Body force on body k's `elements` (order 1 or 2) against body l's surface `surface`
    /// (node indices in order along the surface, body l on the left); indices into the model's
    /// reference `nodes`.
    pub fn new(
        settings: PairSettings,
        analysis: Analysis,
        order: usize,
        nodes: &[Vector2<f64>],
        elements: Vec<Vec<usize>>,
        surface: &[usize],
    ) -> Result<Self> {
        settings.validate()?;
        if surface.len() < 2 {
            return Err(Error::invalid(
                "pair.surface",
                format!("{surface:?}"),
                "needs at least two nodes",
            ));
        }
        let segments: Vec<[usize; 2]> = surface.windows(2).map(|w| [w[0], w[1]]).collect();
        let seg_boxes: Vec<[f64; 4]> = segments
            .iter()
            .map(|s| bbox(s.iter().map(|&a| nodes[a])))
            .collect();
        let mut pairs = Vec::with_capacity(elements.len());
        let mut points = Vec::with_capacity(elements.len());
        for c in &elements {
            let xe: Vec<_> = c.iter().map(|&a| nodes[a]).collect();
            let eb = bbox(xe.iter().copied());
            pairs.push(
                (0..segments.len())
                    .filter(|&s| bbox_distance(&eb, &seg_boxes[s]) <= settings.pairing_radius)
                    .collect(),
            );
            points.push(quad_points(order, &xe, settings.gauss, &analysis));
        }
        Ok(DeformablePairAdhesion {
            settings,
            elements,
            points,
            segments,
            pairs,
            reference: nodes.to_vec(),
            active: AtomicUsize::new(0),
        })
    }

    fn position(&self, a: usize, u: &[f64]) -> Vector2<f64> {
        self.reference[a] + Vector2::new(u[dof(a, 0)], u[dof(a, 1)])
    }

    /// `out(dofs, energy, f, k)` per quadrature point block (element dofs then segment dofs).
    fn evaluate(
        &self,
        s: &State,
        mut out: impl FnMut(&[usize], f64, &[f64], Option<&[f64]>),
        with_k: bool,
    ) -> Result<()> {
        let st = &self.settings;
        let segs: Vec<[Vector2<f64>; 2]> = self
            .segments
            .iter()
            .map(|sg| [self.position(sg[0], s.u), self.position(sg[1], s.u)])
            .collect();
        let all: Vec<usize> = (0..segs.len()).collect();
        let mut active = 0;
        for (e, conn) in self.elements.iter().enumerate() {
            if self.pairs[e].is_empty() {
                continue;
            }
            let xc: Vec<Vector2<f64>> = conn.iter().map(|&a| self.position(a, s.u)).collect();
            // skip when every node is beyond the cutoff from the paired segments (the paired
            // set is checked against the whole surface below for the points that interact)
            let near = xc.iter().any(|x| {
                project_onto_segments(x, &segs, &self.pairs[e]).map_or(true, |p| p.r <= st.cutoff)
            });
            if !near {
                continue;
            }
            active += 1;
            let m = conn.len();
            let nd = 2 * m + 4;
            let mut dofs: Vec<usize> = conn.iter().flat_map(|&a| [dof(a, 0), dof(a, 1)]).collect();
            dofs.extend([0; 4]);
            for q in &self.points[e] {
                let x: Vector2<f64> = xc.iter().zip(&q.n).map(|(xa, na)| xa * *na).sum();
                let p = project_onto_segments(&x, &segs, &self.pairs[e])?;
                let sg = self.segments[p.segment];
                let unpaired = |msg| failure(format!("element {e}: {msg}"));
                if !interacts(&x, &p, &segs, &all, st.cutoff, sg, &mut dofs, unpaired)? {
                    continue;
                }
                let [t, t1, t2] =
                    super::neighbour::energy_density(&st.law, p.r, f64::INFINITY, false);
                // J: z = (x, p0, p1) from (element nodes, p0, p1): x = sum N_a x_a
                let mut grad = vec![0.0; nd];
                let zmap = |zi: usize, f: &mut dyn FnMut(usize, f64)| {
                    if zi < 2 {
                        for a in 0..m {
                            f(2 * a + zi, q.n[a]);
                        }
                    } else {
                        f(2 * m + zi - 2, 1.0);
                    }
                };
                for zi in 0..6 {
                    let g = p.grad[zi];
                    zmap(zi, &mut |y, v| grad[y] += v * g);
                }
                let fe: Vec<f64> = grad.iter().map(|g| q.weight * t1 * g).collect();
                let ke = if with_k {
                    let mut ke = vec![0.0; nd * nd];
                    for i in 0..nd {
                        for j in 0..nd {
                            ke[i * nd + j] = q.weight * t2 * grad[i] * grad[j];
                        }
                    }
                    for zi in 0..6 {
                        for zj in 0..6 {
                            let h = q.weight * t1 * p.hessian[(zi, zj)];
                            if h == 0.0 {
                                continue;
                            }
                            zmap(zi, &mut |yi, vi| {
                                zmap(zj, &mut |yj, vj| ke[yi * nd + yj] += vi * vj * h)
                            });
                        }
                    }
                    Some(ke)
                } else {
                    None
                };
                out(&dofs, q.weight * t, &fe, ke.as_deref());
            }
        }
        self.active.store(active, Ordering::Relaxed);
        Ok(())
    }
}

/// The coupling groups of a pair effect: for each own element (or edge) `conn` and each neighbour
/// segment paired with it, the in-plane dofs of both (the fixed sparsity pattern of the pairing).
pub(crate) fn pair_connectivity<C: AsRef<[usize]>, S: AsRef<[usize]>>(
    own: &[C],
    pairs: &[Vec<usize>],
    segments: &[S],
    groups: &mut Vec<Vec<usize>>,
) {
    for (conn, paired) in own.iter().zip(pairs) {
        let mine: Vec<usize> = conn
            .as_ref()
            .iter()
            .flat_map(|&a| [dof(a, 0), dof(a, 1)])
            .collect();
        for &s in paired {
            let mut g = mine.clone();
            for &a in segments[s].as_ref() {
                g.extend([dof(a, 0), dof(a, 1)]);
            }
            groups.push(g);
        }
    }
}

impl Effect for DeformablePairAdhesion {
    fn name(&self) -> &str {
        "adhesion_deformable_pair"
    }

    fn connectivity(&self, groups: &mut Vec<Vec<usize>>) {
        pair_connectivity(&self.elements, &self.pairs, &self.segments, groups);
    }

    fn assemble(&self, s: &State, r: &mut [f64], k: Option<&mut MatrixSink>) -> Result<()> {
        super::adhesion::assemble_elements(r, k, |out, with_k| self.evaluate(s, out, with_k))
    }

    fn energy(&self, s: &State) -> Option<(EnergyKind, f64)> {
        super::adhesion::adhesion_energy(|out| self.evaluate(s, out, false))
    }

    fn active_count(&self) -> Option<usize> {
        Some(self.active.load(Ordering::Relaxed))
    }
}
