//! Meshing rod structures made of segments into nodes and [`RodElement`]s.
//!
//! A [`Segment`] is a polyline (or a circular arc) with a number of elements, an element order, a
//! section profile along its whole arc length and a material. The polyline's elements are shared
//! among its straight pieces in proportion to their lengths (at least one per piece; largest
//! remainder rounding), so every vertex is an element end; within a piece the nodes are equally
//! spaced and the reference director angle `theta0` is the piece's direction. A vertex of a polyline
//! is therefore a rigid kink: both elements share the node and its rotation dof, each with its own
//! `theta0`. An arc has equally spaced nodes in angle and `theta0` tangent to the arc.
//!
//! Nodes of different segments (or a segment's end and its own start) that coincide within
//! `1e-9` times the structure's length scale (bounding-box diagonal of all points) are merged into
//! one node: a rigid joint. This holds for interior nodes too: two segments that cross where both
//! have a node are joined there rigidly; where they cross between nodes they are not joined (and
//! pass through each other). The coincidence search hashes nodes into a grid of cells of that
//! tolerance, so meshing costs `O(n)` in the number of nodes (expected), and a structure may have at
//! most [`MAX_ROD_ELEMENTS`] elements in all (a guard against a typo building a mesh that does not
//! fit in memory, as continuum scenes have).
//!
//! Each element's section fraction range `[t0, t1]` is its arc-length range along the segment
//! divided by the segment length, so a [`SectionProfile`] tapers linearly along the whole segment.

use crate::rod::{Material, RodElement, SectionProfile};
use crate::{Error, Result};
use nalgebra::Vector2;
use std::cmp::{Ordering, Reverse};
use std::collections::{BinaryHeap, HashMap};
use std::f64::consts::FRAC_PI_2;

/// Largest number of elements of a meshed rod structure (all segments together). The default
/// spatula has 66 and the seta tree some thousands; at this size the mesh alone takes some hundred
/// MB and each Newton iteration seconds.
pub const MAX_ROD_ELEMENTS: usize = 200_000;

/// A circular arc from `start_angle` to `end_angle` (polar angles of the points about `center`,
/// counter-clockwise if `end_angle > start_angle`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CircularArc {
    /// Centre \[m\].
    pub center: Vector2<f64>,
    /// Radius \[m\].
    pub radius: f64,
    /// Polar angle of the start point \[rad\].
    pub start_angle: f64,
    /// Polar angle of the end point \[rad\].
    pub end_angle: f64,
}

impl CircularArc {
    /// The point at polar angle `a`.
    pub fn point(&self, a: f64) -> Vector2<f64> {
        self.center + self.radius * Vector2::new(a.cos(), a.sin())
    }

    /// Arc length \[m\].
    pub fn length(&self) -> f64 {
        self.radius * (self.end_angle - self.start_angle).abs()
    }
}

/// One segment of a rod structure.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// The polyline's vertices, in order along the segment \[m\]. For an arc: its two end points
    /// (as filled in by [`Segment::arc`]).
    pub points: Vec<Vector2<f64>>,
    /// If set, the segment is this arc (and `points` holds its end points).
    pub arc: Option<CircularArc>,
    /// Number of elements along the whole segment.
    pub elements: usize,
    /// Element order (1, 2 or 3).
    pub order: usize,
    /// Section along the segment arc length (t = 0 at the first point).
    pub profile: SectionProfile,
    /// Material.
    pub material: Material,
}

impl Segment {
    /// A straight or polyline segment.
    pub fn polyline(
        points: Vec<Vector2<f64>>,
        elements: usize,
        order: usize,
        profile: SectionProfile,
        material: Material,
    ) -> Self {
        Segment {
            points,
            arc: None,
            elements,
            order,
            profile,
            material,
        }
    }

    /// A circular-arc segment.
    pub fn arc(
        arc: CircularArc,
        elements: usize,
        order: usize,
        profile: SectionProfile,
        material: Material,
    ) -> Self {
        Segment {
            points: vec![arc.point(arc.start_angle), arc.point(arc.end_angle)],
            arc: Some(arc),
            elements,
            order,
            profile,
            material,
        }
    }

    /// Arc length of the segment \[m\].
    pub fn length(&self) -> f64 {
        match &self.arc {
            Some(a) => a.length(),
            None => self.points.windows(2).map(|w| (w[1] - w[0]).norm()).sum(),
        }
    }

    /// Check the segment's inputs; `field` is its dotted path (e.g. `segments[2]`).
    pub fn validate(&self, field: &str) -> Result<()> {
        if self.points.len() < 2 {
            return Err(Error::invalid(
                format!("{field}.points"),
                self.points.len(),
                "a segment needs at least 2 points",
            ));
        }
        for (i, p) in self.points.iter().enumerate() {
            if !(p.x.is_finite() && p.y.is_finite()) {
                return Err(Error::invalid(
                    format!("{field}.points[{i}]"),
                    format!("({}, {})", p.x, p.y),
                    "must be finite [m]",
                ));
            }
        }
        if !(1..=crate::rod::shape::MAX_ORDER).contains(&self.order) {
            return Err(Error::invalid(
                format!("{field}.order"),
                self.order,
                "element order must be 1, 2 or 3",
            ));
        }
        if self.elements == 0 {
            return Err(Error::invalid(
                format!("{field}.elements"),
                0,
                "must be at least 1",
            ));
        }
        if self.elements > MAX_ROD_ELEMENTS {
            return Err(Error::invalid(
                format!("{field}.elements"),
                self.elements,
                format!("a rod structure may have at most {MAX_ROD_ELEMENTS} elements"),
            ));
        }
        self.profile.validate(&format!("{field}.profile"))?;
        self.material.validate(&format!("{field}.material"))?;
        let length = self.length();
        match &self.arc {
            Some(a) => {
                crate::error::require_positive(&format!("{field}.arc.radius"), a.radius, "m")?;
                if !(a.start_angle.is_finite() && a.end_angle.is_finite())
                    || a.start_angle == a.end_angle
                {
                    return Err(Error::invalid(
                        format!("{field}.arc.end_angle"),
                        a.end_angle,
                        "must be finite and differ from start_angle",
                    ));
                }
                if self.points.len() != 2
                    || (self.points[0] - a.point(a.start_angle)).norm() > 1e-9 * length
                    || (self.points[1] - a.point(a.end_angle)).norm() > 1e-9 * length
                {
                    return Err(Error::invalid(
                        format!("{field}.points"),
                        format!("{:?}", self.points),
                        "an arc segment's points must be the arc's two end points",
                    ));
                }
            }
            None => {
                for (i, w) in self.points.windows(2).enumerate() {
                    if (w[1] - w[0]).norm() <= 1e-12 * length.max(f64::MIN_POSITIVE) {
                        return Err(Error::invalid(
                            format!("{field}.points[{}]", i + 1),
                            format!("({}, {})", w[1].x, w[1].y),
                            "consecutive points must differ",
                        ));
                    }
                }
                let pieces = self.points.len() - 1;
                if self.elements < pieces {
                    return Err(Error::invalid(
                        format!("{field}.elements"),
                        self.elements,
                        format!("needs at least one element per polyline piece ({pieces})"),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Node positions along the segment (`elements * order + 1`), the reference director angle on
    /// each element's side of every node, and the arc length at each node.
    /// Returns `(positions, arc_lengths, theta0 per element per element-local along-order node)`.
    fn sample(&self) -> (Vec<Vector2<f64>>, Vec<f64>, Vec<Vec<f64>>) {
        let p = self.order;
        let mut pos = Vec::with_capacity(self.elements * p + 1);
        let mut arc_len = Vec::with_capacity(self.elements * p + 1);
        let mut theta = Vec::with_capacity(self.elements);
        match &self.arc {
            Some(a) => {
                let n = self.elements * p;
                let sign = (a.end_angle - a.start_angle).signum();
                for k in 0..=n {
                    let ang = a.start_angle + (a.end_angle - a.start_angle) * k as f64 / n as f64;
                    pos.push(a.point(ang));
                    arc_len.push(a.length() * k as f64 / n as f64);
                }
                for e in 0..self.elements {
                    theta.push(
                        (0..=p)
                            .map(|j| {
                                let k = e * p + j;
                                let ang = a.start_angle
                                    + (a.end_angle - a.start_angle) * k as f64 / n as f64;
                                ang + sign * FRAC_PI_2
                            })
                            .collect(),
                    );
                }
            }
            None => {
                let lens: Vec<f64> = self
                    .points
                    .windows(2)
                    .map(|w| (w[1] - w[0]).norm())
                    .collect();
                let counts = allocate(&lens, self.elements);
                pos.push(self.points[0]);
                arc_len.push(0.0);
                let mut s0 = 0.0;
                for (piece, (&len, &ne)) in lens.iter().zip(&counts).enumerate() {
                    let (a, b) = (self.points[piece], self.points[piece + 1]);
                    let d = b - a;
                    let ang = d.y.atan2(d.x);
                    let n = ne * p;
                    for k in 1..=n {
                        let f = k as f64 / n as f64;
                        pos.push(a + f * d);
                        arc_len.push(s0 + f * len);
                    }
                    for _ in 0..ne {
                        theta.push(vec![ang; p + 1]);
                    }
                    s0 += len;
                }
            }
        }
        (pos, arc_len, theta)
    }
}

/// Share `total` elements among pieces of the given lengths: proportional to length (largest
/// remainder), at least 1 each. Requires `total >= lens.len()`.
///
/// Starting from `max(floor(ideal), 1)`, elements are added one at a time to the piece of largest
/// deficit `ideal - count` (ties: the earlier piece), or taken one at a time from the piece of
/// smallest deficit that has more than one (ties: the earlier piece). Heaps keyed on (deficit,
/// reversed index) make each pick `O(log n)`.
pub(crate) fn allocate(lens: &[f64], total: usize) -> Vec<usize> {
    /// Deficit with a total order (deficits are finite: lengths are validated positive).
    #[derive(PartialEq)]
    struct Deficit(f64);
    impl Eq for Deficit {}
    impl PartialOrd for Deficit {
        fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
            Some(self.cmp(other))
        }
    }
    impl Ord for Deficit {
        fn cmp(&self, other: &Self) -> Ordering {
            self.0.total_cmp(&other.0)
        }
    }
    let sum: f64 = lens.iter().sum();
    let ideal: Vec<f64> = lens.iter().map(|l| total as f64 * l / sum).collect();
    let mut counts: Vec<usize> = ideal.iter().map(|x| (x.floor() as usize).max(1)).collect();
    let deficit = |counts: &[usize], i: usize| Deficit(ideal[i] - counts[i] as f64);
    let mut assigned: usize = counts.iter().sum();
    if assigned < total {
        // max-heap on deficit, then on the smaller index
        let mut heap: BinaryHeap<(Deficit, Reverse<usize>)> = (0..counts.len())
            .map(|i| (deficit(&counts, i), Reverse(i)))
            .collect();
        while assigned < total {
            let (_, Reverse(i)) = heap.pop().expect("at least one piece");
            counts[i] += 1;
            assigned += 1;
            heap.push((deficit(&counts, i), Reverse(i)));
        }
    } else if assigned > total {
        // min-heap on deficit, then on the smaller index, over pieces with more than one element
        let mut heap: BinaryHeap<Reverse<(Deficit, usize)>> = (0..counts.len())
            .filter(|&i| counts[i] > 1)
            .map(|i| Reverse((deficit(&counts, i), i)))
            .collect();
        while assigned > total {
            let Reverse((_, i)) = heap.pop().expect("total >= number of pieces");
            counts[i] -= 1;
            assigned -= 1;
            if counts[i] > 1 {
                heap.push(Reverse((deficit(&counts, i), i)));
            }
        }
    }
    counts
}

/// Coincident-node search: a hash grid of cells of twice the merge tolerance. A point within `tol`
/// of a node lies in the node's cell or in one of its eight neighbours.
struct NodeGrid {
    origin: Vector2<f64>,
    cell: f64,
    tol: f64,
    cells: HashMap<(i64, i64), Vec<usize>>,
}

impl NodeGrid {
    fn new(origin: Vector2<f64>, tol: f64) -> Self {
        NodeGrid {
            origin,
            // twice the tolerance: points within it differ by at most half a cell, robustly one
            // cell apart at most whatever the rounding of the cell index
            cell: (2.0 * tol).max(f64::MIN_POSITIVE),
            tol,
            cells: HashMap::new(),
        }
    }

    fn key(&self, x: &Vector2<f64>) -> (i64, i64) {
        let k = (x - self.origin) / self.cell;
        (k.x.floor() as i64, k.y.floor() as i64)
    }

    /// The lowest-id node within `tol` of `x`, or a new node at `x`.
    fn find_or_insert(&mut self, nodes: &mut Vec<Vector2<f64>>, x: &Vector2<f64>) -> usize {
        let (kx, ky) = self.key(x);
        let mut found: Option<usize> = None;
        for dx in -1..=1 {
            for dy in -1..=1 {
                if let Some(ids) = self.cells.get(&(kx + dx, ky + dy)) {
                    for &id in ids {
                        if (x - nodes[id]).norm() <= self.tol && found.is_none_or(|f| id < f) {
                            found = Some(id);
                        }
                    }
                }
            }
        }
        found.unwrap_or_else(|| {
            nodes.push(*x);
            let id = nodes.len() - 1;
            self.cells.entry((kx, ky)).or_default().push(id);
            id
        })
    }
}

/// A meshed rod structure.
#[derive(Debug, Clone)]
pub struct RodMesh {
    /// Reference node positions \[m\]; node `i` carries dofs `3 i + (0, 1, 2)`.
    pub nodes: Vec<Vector2<f64>>,
    /// All elements, segment by segment, in order along each segment.
    pub elements: Vec<RodElement>,
    /// Node ids of each segment, in order along it (`elements * order + 1` per segment).
    pub segment_nodes: Vec<Vec<usize>>,
    /// Range of indices into `elements` of each segment.
    pub segment_elements: Vec<std::ops::Range<usize>>,
}

impl RodMesh {
    /// The node nearest to `point` (ties: the lowest id). Panics on an empty mesh.
    pub fn node_near(&self, point: Vector2<f64>) -> usize {
        self.nodes
            .iter()
            .enumerate()
            .map(|(i, x)| (i, (x - point).norm_squared()))
            .fold(None, |best: Option<(usize, f64)>, (i, d)| match best {
                Some((_, bd)) if bd <= d => best,
                _ => Some((i, d)),
            })
            .expect("mesh has no nodes")
            .0
    }

    /// Number of global dofs (3 per node).
    pub fn n_dofs(&self) -> usize {
        crate::model::DOFS_PER_NODE * self.nodes.len()
    }

    /// The elements as one elastic effect.
    pub fn elastic_rod(&self) -> crate::rod::ElasticRod {
        crate::rod::ElasticRod::new(self.elements.clone())
    }
}

/// A straight cantilever along +x from the origin, clamped (all three dofs) at x = 0, with dead
/// tip loads `(f_x, f_y, moment)` at the free end (a zero component is not applied).
pub struct Cantilever {
    /// The elastic rod, the tip loads and the clamp.
    pub model: crate::model::Model,
    /// The mesh of the one segment.
    pub mesh: RodMesh,
    /// The node at the free end.
    pub tip: usize,
}

impl Cantilever {
    /// A cantilever of `length` \[m\] meshed into `elements` elements of `order`.
    pub fn new(
        length: f64,
        elements: usize,
        order: usize,
        profile: SectionProfile,
        material: Material,
        tip_load: [f64; 3],
    ) -> Result<Self> {
        use crate::model::{dof, Constraint, DeadLoad, Effect, Model, Motion};
        let seg = Segment::polyline(
            vec![Vector2::zeros(), Vector2::new(length, 0.0)],
            elements,
            order,
            profile,
            material,
        );
        let mesh = mesh_segments(&[seg])?;
        let tip = mesh.node_near(Vector2::new(length, 0.0));
        let root = mesh.node_near(Vector2::zeros());
        let mut effects: Vec<Box<dyn Effect>> = vec![Box::new(mesh.elastic_rod())];
        let loads: Vec<(usize, f64)> = (0..3)
            .filter(|&c| tip_load[c] != 0.0)
            .map(|c| (dof(tip, c), tip_load[c]))
            .collect();
        if !loads.is_empty() {
            effects.push(Box::new(DeadLoad { loads }));
        }
        let constraints = (0..3)
            .map(|c| Constraint {
                dof: dof(root, c),
                motion: Motion::Fixed,
            })
            .collect();
        let model = Model::new(mesh.nodes.clone(), effects, constraints)?;
        Ok(Cantilever { model, mesh, tip })
    }
}

/// Mesh `segments` into nodes and elements, merging coincident nodes (see the module docs).
pub fn mesh_segments(segments: &[Segment]) -> Result<RodMesh> {
    if segments.is_empty() {
        return Err(Error::invalid("segments", 0, "needs at least one segment"));
    }
    let mut total_elements = 0usize;
    for (i, s) in segments.iter().enumerate() {
        s.validate(&format!("segments[{i}]"))?;
        total_elements += s.elements;
        if total_elements > MAX_ROD_ELEMENTS {
            return Err(Error::invalid(
                format!("segments[{i}].elements"),
                s.elements,
                format!(
                    "brings the structure to {total_elements} elements; a rod structure may have \
                     at most {MAX_ROD_ELEMENTS}"
                ),
            ));
        }
    }
    let samples: Vec<_> = segments.iter().map(Segment::sample).collect();
    let (mut lo, mut hi) = (
        Vector2::repeat(f64::INFINITY),
        Vector2::repeat(f64::NEG_INFINITY),
    );
    for (pos, _, _) in &samples {
        for x in pos {
            lo = lo.inf(x);
            hi = hi.sup(x);
        }
    }
    let tol = 1e-9 * (hi - lo).norm();
    let mut mesh = RodMesh {
        nodes: Vec::new(),
        elements: Vec::new(),
        segment_nodes: Vec::with_capacity(segments.len()),
        segment_elements: Vec::with_capacity(segments.len()),
    };
    let mut grid = NodeGrid::new(lo, tol);
    for (si, (seg, (pos, arc_len, theta))) in segments.iter().zip(&samples).enumerate() {
        let ids: Vec<usize> = pos
            .iter()
            .map(|x| grid.find_or_insert(&mut mesh.nodes, x))
            .collect();
        let total = *arc_len.last().expect("at least two nodes");
        let p = seg.order;
        let first = mesh.elements.len();
        for (e, th) in theta.iter().enumerate() {
            // along-order local nodes k = 0..=p -> element order end, end, interior
            let along: Vec<usize> = (0..=p).map(|j| e * p + j).collect();
            let mut local = vec![along[0], along[p]];
            local.extend_from_slice(&along[1..p]);
            let elem_th: Vec<f64> = {
                let mut v = vec![th[0], th[p]];
                v.extend_from_slice(&th[1..p]);
                v
            };
            let t_range = [
                (arc_len[along[0]] / total).clamp(0.0, 1.0),
                (arc_len[along[p]] / total).clamp(0.0, 1.0),
            ];
            let el = RodElement::new(
                local.iter().map(|&k| ids[k]).collect(),
                local.iter().map(|&k| pos[k]).collect(),
                elem_th,
                seg.profile,
                t_range,
                seg.material,
            )
            .map_err(|err| match err {
                Error::InvalidInput { value, rule, .. } => {
                    Error::invalid(format!("segments[{si}].elements[{e}]"), value, rule)
                }
                other => other,
            })?;
            mesh.elements.push(el);
        }
        mesh.segment_elements.push(first..mesh.elements.len());
        mesh.segment_nodes.push(ids);
    }
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rod::SectionShape;

    fn rect() -> SectionProfile {
        SectionProfile::uniform(SectionShape::Rectangle {
            width: 1.0,
            thickness: 0.1,
        })
    }

    #[test]
    fn kinked_polyline_and_joined_segments_share_nodes() {
        let m = Material::PAPER;
        let a = Segment::polyline(
            vec![
                Vector2::new(0.0, 0.0),
                Vector2::new(1.0, 0.0),
                Vector2::new(1.0, 3.0),
            ],
            8,
            2,
            rect(),
            m,
        );
        let b = Segment::polyline(
            vec![Vector2::new(1.0, 3.0), Vector2::new(2.0, 3.0)],
            2,
            1,
            rect(),
            m,
        );
        let mesh = mesh_segments(&[a, b]).unwrap();
        assert_eq!(mesh.elements.len(), 10);
        // 8 elements shared 2 : 6 by length 1 : 3
        assert_eq!(mesh.segment_nodes[0].len(), 17);
        assert_eq!(mesh.nodes.len(), 17 + 2);
        assert_eq!(
            mesh.segment_nodes[1][0],
            *mesh.segment_nodes[0].last().unwrap()
        );
        assert_eq!(
            mesh.node_near(Vector2::new(1.01, 0.0)),
            mesh.segment_nodes[0][4]
        );
        let e1 = &mesh.elements[1];
        let e2 = &mesh.elements[2];
        assert_eq!(e1.nodes()[1], e2.nodes()[0]);
        assert!((e2.reference_angles()[0] - FRAC_PI_2).abs() < 1e-15);
        assert!(e1.reference_angles()[1].abs() < 1e-15);
    }

    /// The allocation by linear scans that `allocate` replaced (quadratic in the number of pieces).
    fn allocate_by_scans(lens: &[f64], total: usize) -> Vec<usize> {
        let sum: f64 = lens.iter().sum();
        let ideal: Vec<f64> = lens.iter().map(|l| total as f64 * l / sum).collect();
        let mut counts: Vec<usize> = ideal.iter().map(|x| (x.floor() as usize).max(1)).collect();
        let pick = |counts: &[usize], want_max: bool| -> usize {
            let mut best = usize::MAX;
            for i in 0..counts.len() {
                if !want_max && counts[i] <= 1 {
                    continue;
                }
                let d = ideal[i] - counts[i] as f64;
                let better = match best {
                    usize::MAX => true,
                    b => {
                        let db = ideal[b] - counts[b] as f64;
                        if want_max {
                            d > db
                        } else {
                            d < db
                        }
                    }
                };
                if better {
                    best = i;
                }
            }
            best
        };
        while counts.iter().sum::<usize>() < total {
            let i = pick(&counts, true);
            counts[i] += 1;
        }
        while counts.iter().sum::<usize>() > total {
            let i = pick(&counts, false);
            counts[i] -= 1;
        }
        counts
    }

    /// Goal: the heap allocation shares elements exactly as the linear scans did (same counts,
    /// same tie-breaking), on polylines with short pieces (clamped to one element), equal pieces
    /// (ties) and long ones. Setup: lengths from a fixed linear congruential sequence.
    #[test]
    fn allocate_matches_the_linear_scans() {
        let mut state = 12345u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for case in 0..300 {
            let pieces = 1 + case % 23;
            let lens: Vec<f64> = (0..pieces)
                .map(|i| match case % 3 {
                    0 => 1.0,                             // all equal: ties everywhere
                    1 => 1e-3 + next() * next() * 10.0,   // some much shorter than others
                    _ => (1 + (i * 7) % 5) as f64 * 0.25, // repeated lengths
                })
                .collect();
            for total in [pieces, pieces + 1, 2 * pieces + 3, 10 * pieces + 7] {
                assert_eq!(
                    allocate(&lens, total),
                    allocate_by_scans(&lens, total),
                    "lens {lens:?}, total {total}"
                );
            }
        }
    }

    /// Goal: coincident nodes are found by the grid as by the linear search: the end of one
    /// segment, the start of another and a point within the tolerance share a node; points just
    /// beyond it do not. Setup: three segments meeting at (1, 0), one ending 0.5e-9 L away (merged)
    /// and one starting 2e-9 L away (not merged; L = bounding-box diagonal).
    #[test]
    fn grid_merges_within_the_tolerance_only() {
        let m = Material::PAPER;
        let seg = |a: (f64, f64), b: (f64, f64)| {
            Segment::polyline(
                vec![Vector2::new(a.0, a.1), Vector2::new(b.0, b.1)],
                3,
                1,
                rect(),
                m,
            )
        };
        let diag = (1.0f64 + 1.0).sqrt(); // bounding box [0, 1] x [0, 1]
        let mesh = mesh_segments(&[
            seg((0.0, 0.0), (1.0, 0.0)),
            seg((1.0, 0.0), (1.0, 1.0)),
            seg((0.0, 1.0), (1.0 + 0.5e-9 * diag, 0.0)),
            seg((1.0, 2e-9 * diag), (0.5, 1.0)),
        ])
        .unwrap();
        let end = *mesh.segment_nodes[0].last().unwrap();
        assert_eq!(mesh.segment_nodes[1][0], end);
        assert_eq!(*mesh.segment_nodes[2].last().unwrap(), end);
        assert_ne!(mesh.segment_nodes[3][0], end);
        assert_eq!(mesh.nodes.len(), 4 * 4 - 2);
    }

    #[test]
    fn invalid_inputs_name_the_field() {
        let s = Segment::polyline(vec![Vector2::new(0.0, 0.0)], 2, 1, rect(), Material::PAPER);
        let e = mesh_segments(&[s]).unwrap_err().to_string();
        assert!(e.contains("segments[0].points"), "{e}");
        let s = Segment::polyline(
            vec![Vector2::new(0.0, 0.0), Vector2::new(1.0, 0.0)],
            2,
            4,
            rect(),
            Material::PAPER,
        );
        let e = mesh_segments(&[s]).unwrap_err().to_string();
        assert!(e.contains("segments[0].order"), "{e}");
    }
}
