//! Static equilibrium of 3-D rods: nodal state, supports, nodal loads and a Newton solver.
//!
//! # State and update
//! [`Rod3State`] holds each node's position `x_I` and rotation `Lambda_I` (unit quaternion).
//! Newton's increment `(du_I, dpsi_I)` (6 per node, global dof `6 I + c`) updates them as
//! `x_I <- x_I + du_I`, `Lambda_I <- exp(hat(dpsi_I)) Lambda_I` (spatial form, the element's
//! convention, [`super::element`]).
//!
//! # Loads and supports
//! Nodal loads scale with the load factor `lambda`:
//! - [`Load3::Force`]: a dead force (fixed spatial vector) \[N\];
//! - [`Load3::Moment`]: a dead moment (fixed spatial vector) [N m]; its virtual work is
//!   `dpsi . M`, so it adds nothing to the tangent (it is not conservative in 3-D, which shows as
//!   the skew part of the tangent at the loaded node);
//! - [`Load3::FollowerMoment`]: a moment with fixed *material* components `M0`, spatial
//!   `Lambda_I M0`; its load stiffness `-d(Lambda M0)/d dpsi = hat(Lambda M0)` is included.
//!
//! Adhesion ([`Adhesion3`], optional): the line load of [`super::adhesion`] on the listed
//! elements, an internal force like the elastic one (not scaled by the load factor), its tangent
//! assembled with the elements'. A section that touches the substrate makes the residual
//! non-finite and Newton's error names the element.
//!
//! Supports fix individual dofs at their current value (a clamp fixes all six of a node; a node
//! with none is free).
//!
//! # Newton's method
//! Residual `R = f_int - lambda f_ext`, tangent `K = sum K_e + K_load`, solved on the free dofs
//! with a dense LU (`nalgebra`; the systems here have at most a few hundred dofs). A load step
//! converges when `||R_free||_inf <= rel_tol * f_scale` with `f_scale` the largest of
//! `||lambda f_ext||_inf`, the reactions and the initial residual, or when the increment falls
//! below `increment_tol` (times the model's size for translations, radians for rotations).
//! Load steps are equal; a step that fails is halved up to `max_cutbacks` times.

use super::adhesion::{AdhesiveSection, LineLoad3};
use super::element::{Rod3Element, MAX_DOFS, NODE_DOFS};
use super::rotation::{exp_map, skew};
use crate::model::{BlockPositions, CachedBlocks, MatrixSink};
use crate::{Error, Result};
use nalgebra::{DMatrix, DVector, UnitQuaternion, Vector3};

/// Where the 3-D assembly adds its tangent: a dense matrix (the small verification models, the
/// modal analysis) or the values of a sparse pattern ([`MatrixSink`], the seta's dynamics).
pub trait Tangent3 {
    /// Add `v` at `(i, j)`.
    fn add(&mut self, i: usize, j: usize, v: f64);
    /// Add the dense block `ke` (row-major, `dofs.len()` squared) at the global `dofs`.
    fn add_block(&mut self, dofs: &[usize], ke: &[f64]);
    /// The identity of the sparse pattern the target stores its values on ([`crate::model::Pattern::id`];
    /// `None`: dense), for callers that cache value positions on it.
    fn pattern_id(&self) -> Option<u64> {
        None
    }
    /// Add `v` at value position `k` of the target's pattern (only for a target whose
    /// [`Self::pattern_id`] is the pattern the position was found on).
    fn add_at(&mut self, _k: usize, _v: f64) {
        unreachable!("value positions on a dense tangent")
    }
    /// The element blocks `blocks()` lists, with their value positions on the target's sparse
    /// pattern, from `cache` ([`BlockPositions::get`]; `None`: dense, or the cache holds another
    /// pattern's).
    fn cached_blocks<'c>(
        &self,
        _cache: &'c BlockPositions,
        _blocks: &dyn Fn() -> Vec<Vec<usize>>,
    ) -> Option<CachedBlocks<'c>> {
        None
    }
    /// Add the dense block `ke` (row-major) at value positions `positions` of the target's
    /// pattern (as [`Self::add_at`]).
    fn add_block_at(&mut self, _positions: &[usize], _ke: &[f64]) {
        unreachable!("value positions on a dense tangent")
    }
}

impl Tangent3 for DMatrix<f64> {
    fn add(&mut self, i: usize, j: usize, v: f64) {
        self[(i, j)] += v;
    }
    fn add_block(&mut self, dofs: &[usize], ke: &[f64]) {
        let n = dofs.len();
        for (a, &da) in dofs.iter().enumerate() {
            for (b, &db) in dofs.iter().enumerate() {
                self[(da, db)] += ke[a * n + b];
            }
        }
    }
}

impl Tangent3 for MatrixSink<'_> {
    fn add(&mut self, i: usize, j: usize, v: f64) {
        MatrixSink::add(self, i, j, v);
    }
    fn add_block(&mut self, dofs: &[usize], ke: &[f64]) {
        MatrixSink::add_block(self, dofs, ke);
    }
    fn pattern_id(&self) -> Option<u64> {
        Some(MatrixSink::pattern_id(self))
    }
    fn add_at(&mut self, k: usize, v: f64) {
        MatrixSink::add_at(self, k, v);
    }
    fn cached_blocks<'c>(
        &self,
        cache: &'c BlockPositions,
        blocks: &dyn Fn() -> Vec<Vec<usize>>,
    ) -> Option<CachedBlocks<'c>> {
        cache.get(self, blocks)
    }
    fn add_block_at(&mut self, positions: &[usize], ke: &[f64]) {
        MatrixSink::add_block_at(self, positions, ke);
    }
}

/// The global dofs of an element, node by node.
pub(crate) fn element_dofs(e: &Rod3Element) -> Vec<usize> {
    e.nodes()
        .iter()
        .flat_map(|&i| (0..NODE_DOFS).map(move |c| NODE_DOFS * i + c))
        .collect()
}

/// A nodal load, proportional to the load factor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Load3 {
    /// Dead force \[N\] at `node`.
    Force {
        /// Node id.
        node: usize,
        /// Spatial force vector \[N\].
        force: Vector3<f64>,
    },
    /// Dead moment [N m] at `node`.
    Moment {
        /// Node id.
        node: usize,
        /// Spatial moment vector [N m].
        moment: Vector3<f64>,
    },
    /// Follower moment at `node`: material components `moment`, spatial `Lambda_node moment`.
    FollowerMoment {
        /// Node id.
        node: usize,
        /// Material components [N m].
        moment: Vector3<f64>,
    },
}

/// Nodal positions and rotations of a 3-D rod model.
#[derive(Debug, Clone, PartialEq)]
pub struct Rod3State {
    /// Positions \[m\].
    pub x: Vec<Vector3<f64>>,
    /// Rotations (columns of the rotation matrix: the directors `a1, a2, a3`).
    pub q: Vec<UnitQuaternion<f64>>,
}

impl Rod3State {
    /// Apply an increment `d` (6 per node): `x += du`, `q <- exp(dpsi) q`.
    pub fn update(&mut self, d: &[f64]) {
        for i in 0..self.x.len() {
            let b = NODE_DOFS * i;
            self.x[i] += Vector3::new(d[b], d[b + 1], d[b + 2]);
            let dpsi = Vector3::new(d[b + 3], d[b + 4], d[b + 5]);
            if dpsi != Vector3::zeros() {
                self.q[i] = exp_map(&dpsi) * self.q[i];
            }
        }
    }

    /// The state rigidly rotated by `r` about the origin.
    pub fn rotated(&self, r: &UnitQuaternion<f64>) -> Self {
        Rod3State {
            x: self.x.iter().map(|x| r * x).collect(),
            q: self.q.iter().map(|q| r * q).collect(),
        }
    }
}

/// Elements, reference configuration, supports and loads of a 3-D rod.
#[derive(Debug, Clone)]
pub struct Rod3Model {
    /// Reference state (stress free).
    pub reference: Rod3State,
    /// The elements.
    pub elements: Vec<Rod3Element>,
    /// `fixed[6 I + c]`: dof c of node I is held at its current value.
    pub fixed: Vec<bool>,
    /// Nodal loads at load factor 1.
    pub loads: Vec<Load3>,
    /// Adhesion of some elements to a rigid flat, if any.
    pub adhesion: Option<Adhesion3>,
    /// The element blocks' value positions on the sparse pattern of the first sparse tangent
    /// they were assembled into: they scatter without a search ([`Rod3Model::assemble`]).
    block_positions: BlockPositions,
}

/// The adhesion line load on some elements of a [`Rod3Model`].
#[derive(Debug, Clone)]
pub struct Adhesion3 {
    /// Law, substrate and quadrature.
    pub load: LineLoad3,
    /// The adhesive elements: index into [`Rod3Model::elements`] and the element's sections.
    pub elements: Vec<(usize, AdhesiveSection)>,
}

/// Settings of [`Rod3Model::solve`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Static3Settings {
    /// Number of equal load steps to lambda = 1.
    pub steps: usize,
    /// Newton iterations per step before a cut-back.
    pub max_iterations: usize,
    /// Relative residual tolerance.
    pub rel_tol: f64,
    /// Increment tolerance (relative to the model size for translations; radians).
    pub increment_tol: f64,
    /// Halvings of a failing step before giving up.
    pub max_cutbacks: usize,
}

impl Default for Static3Settings {
    fn default() -> Self {
        Static3Settings {
            steps: 10,
            max_iterations: 30,
            rel_tol: 1e-11,
            increment_tol: 1e-13,
            max_cutbacks: 8,
        }
    }
}

/// One converged load step.
#[derive(Debug, Clone, PartialEq)]
pub struct Static3Step {
    /// Load factor.
    pub load_factor: f64,
    /// Newton iterations.
    pub iterations: usize,
    /// Final `||R_free||_inf` [N or N m].
    pub residual: f64,
    /// The state.
    pub state: Rod3State,
}

impl Rod3Model {
    /// A model with no supports and no loads. Each element keeps its own reference rotations: at
    /// a node whose rotation in `reference` differs (a joint of branches with different
    /// directions), the element is fitted with a constant offset
    /// (`Rod3Element::fit_node_rotations`), so one node rotation serves every element there.
    pub fn new(reference: Rod3State, mut elements: Vec<Rod3Element>) -> Result<Self> {
        let n = reference.x.len();
        if reference.q.len() != n {
            return Err(Error::invalid(
                "rod3d.reference.q",
                reference.q.len(),
                format!("needs one rotation per node ({n})"),
            ));
        }
        for e in &elements {
            if let Some(&bad) = e.nodes().iter().find(|&&i| i >= n) {
                return Err(Error::invalid(
                    "rod3d.elements.nodes",
                    bad,
                    format!("node ids must be below the node count {n}"),
                ));
            }
        }
        for e in &mut elements {
            let q: Vec<_> = e.nodes().iter().map(|&i| reference.q[i]).collect();
            e.fit_node_rotations(&q);
        }
        Ok(Rod3Model {
            reference,
            elements,
            fixed: vec![false; NODE_DOFS * n],
            loads: Vec::new(),
            adhesion: None,
            block_positions: BlockPositions::default(),
        })
    }

    /// The planar mesh `mesh` embedded in the plane z = 0: nodes at `(x, y, 0)`, each element's
    /// sections turned about z by its planar reference director angles (so `a2`, the thickness,
    /// lies in the plane and `a3`, the width, along z), the same elements with the same section
    /// profiles. A node's rotation is that of the first element through it; at a joint of
    /// branches the others see it through a constant offset ([`Rod3Model::new`]). A planar
    /// problem solved on it equals the planar rod's (`tests/rod3d.rs`,
    /// `tests/rod3d_dynamics.rs`, and the branched seta in `tests/seta3d.rs`). No supports and
    /// no loads.
    pub fn from_planar_mesh(mesh: &crate::geometry::RodMesh) -> Result<Self> {
        let n = mesh.nodes.len();
        let mut theta0 = vec![None; n];
        for e in &mesh.elements {
            for (k, &i) in e.nodes().iter().enumerate() {
                theta0[i].get_or_insert(e.reference_angles()[k]);
            }
        }
        let x: Vec<Vector3<f64>> = mesh
            .nodes
            .iter()
            .map(|v| Vector3::new(v.x, v.y, 0.0))
            .collect();
        let mut q = Vec::with_capacity(n);
        for (i, t) in theta0.iter().enumerate() {
            let t = t.ok_or_else(|| {
                Error::invalid("mesh.nodes", i, "every node must belong to an element")
            })?;
            q.push(UnitQuaternion::from_axis_angle(&Vector3::z_axis(), t));
        }
        let elements = mesh
            .elements
            .iter()
            .map(|e| {
                Rod3Element::new(
                    e.nodes().to_vec(),
                    e.nodes().iter().map(|&i| x[i]).collect(),
                    e.reference_angles()
                        .iter()
                        .map(|&t| UnitQuaternion::from_axis_angle(&Vector3::z_axis(), t))
                        .collect(),
                    super::element::SectionSource::Profile {
                        profile: *e.profile(),
                        material: *e.material(),
                        t_range: e.t_range(),
                    },
                )
            })
            .collect::<Result<Vec<_>>>()?;
        Rod3Model::new(Rod3State { x, q }, elements)
    }

    /// The model with the adhesion `adhesion` (its element indices checked).
    pub fn with_adhesion(mut self, adhesion: Adhesion3) -> Result<Self> {
        for (k, (e, sec)) in adhesion.elements.iter().enumerate() {
            if *e >= self.elements.len() {
                return Err(Error::invalid(
                    format!("rod3d.adhesion.elements[{k}]"),
                    e,
                    format!("must be below the element count {}", self.elements.len()),
                ));
            }
            for (name, v) in [("width", sec.width), ("thickness", sec.thickness)] {
                if !v.iter().all(|x| x.is_finite() && *x > 0.0) {
                    return Err(Error::invalid(
                        format!("rod3d.adhesion.elements[{k}].{name}"),
                        format!("{v:?}"),
                        "must be positive and finite [m]",
                    ));
                }
            }
        }
        self.adhesion = Some(adhesion);
        Ok(self)
    }

    /// Total adhesion energy \[J\] (0 without adhesion).
    pub fn adhesion_energy(&self, s: &Rod3State) -> Result<f64> {
        let Some(a) = &self.adhesion else {
            return Ok(0.0);
        };
        let mut total = 0.0;
        for (e, sec) in &a.elements {
            let el = &self.elements[*e];
            let (x, q) = gather(el, s);
            total += a.load.energy(el, sec, &x, &q)?;
        }
        Ok(total)
    }

    /// Add the adhesion's force (and tangent) to `r` (and `k`).
    fn add_adhesion(
        &self,
        s: &Rod3State,
        r: &mut [f64],
        mut k: Option<&mut (dyn Tangent3 + '_)>,
    ) -> Result<()> {
        let Some(a) = &self.adhesion else {
            return Ok(());
        };
        let mut fe = [0.0; MAX_DOFS];
        let mut ke = vec![0.0; MAX_DOFS * MAX_DOFS];
        for (e, sec) in &a.elements {
            let el = &self.elements[*e];
            let (x, q) = gather(el, s);
            let n = el.n_dofs();
            a.load
                .element(
                    el,
                    sec,
                    &x,
                    &q,
                    &mut fe[..n],
                    k.as_ref().map(|_| &mut ke[..n * n]),
                )
                .map_err(|err| match err {
                    Error::NonFinite { what, .. } => Error::NonFinite {
                        what: format!("element {e}: {what}"),
                        step: 0,
                        time: 0.0,
                        iteration: 0,
                    },
                    other => other,
                })?;
            scatter(
                el,
                &fe[..n],
                k.as_deref_mut().map(|kk| (kk, &ke[..n * n])),
                r,
            );
        }
        Ok(())
    }

    /// Number of nodes.
    pub fn n_nodes(&self) -> usize {
        self.reference.x.len()
    }

    /// Fix all six dofs of `node`.
    pub fn clamp(&mut self, node: usize) {
        for c in 0..NODE_DOFS {
            self.fixed[NODE_DOFS * node + c] = true;
        }
    }

    /// Total strain energy \[J\].
    pub fn strain_energy(&self, s: &Rod3State) -> f64 {
        self.elements
            .iter()
            .map(|e| {
                let (x, q) = gather(e, s);
                e.energy(&x, &q)
            })
            .sum()
    }

    /// The external load vector at `lambda` (6 per node, added to `f`) and its tangent
    /// contribution (the follower moments'), if `k` is given.
    pub(crate) fn external(
        &self,
        s: &Rod3State,
        lambda: f64,
        f: &mut [f64],
        k: Option<&mut (dyn Tangent3 + '_)>,
    ) {
        let mut k = k;
        for l in &self.loads {
            match *l {
                Load3::Force { node, force } => {
                    for c in 0..3 {
                        f[NODE_DOFS * node + c] += lambda * force[c];
                    }
                }
                Load3::Moment { node, moment } => {
                    for c in 0..3 {
                        f[NODE_DOFS * node + 3 + c] += lambda * moment[c];
                    }
                }
                Load3::FollowerMoment { node, moment } => {
                    let m = lambda * (s.q[node] * moment);
                    let b = NODE_DOFS * node + 3;
                    for c in 0..3 {
                        f[b + c] += m[c];
                    }
                    if let Some(kk) = k.as_deref_mut() {
                        // R = f_int - Lambda M0: dR/d dpsi = +hat(Lambda M0)
                        let h = skew(&m);
                        for a in 0..3 {
                            for c in 0..3 {
                                kk.add(b + a, b + c, h[(a, c)]);
                            }
                        }
                    }
                }
            }
        }
    }

    /// Residual `f_int - lambda f_ext` (all dofs) and, if asked, the tangent.
    pub fn residual(
        &self,
        s: &Rod3State,
        lambda: f64,
        want_k: bool,
    ) -> (Vec<f64>, Option<DMatrix<f64>>) {
        let nd = NODE_DOFS * self.n_nodes();
        let mut r = vec![0.0; nd];
        let mut k = want_k.then(|| DMatrix::zeros(nd, nd));
        self.assemble(
            s,
            lambda,
            &mut r,
            k.as_mut().map(|k| k as &mut dyn Tangent3),
        );
        (r, k)
    }

    /// Add the residual `f_int - lambda f_ext` (all dofs) to `r` and, if given, its tangent to
    /// `k`. A section touching the substrate makes the residual non-finite (Newton reports it).
    pub fn assemble(
        &self,
        s: &Rod3State,
        lambda: f64,
        r: &mut [f64],
        mut k: Option<&mut (dyn Tangent3 + '_)>,
    ) {
        let mut fe = [0.0; MAX_DOFS];
        let mut ke = vec![0.0; MAX_DOFS * MAX_DOFS];
        // the element blocks' value positions on a sparse target's pattern (the same single
        // `+=` per entry as `add_block`'s merge, so the same values to the bit)
        let cached = k.as_deref().and_then(|kk| {
            kk.cached_blocks(&self.block_positions, &|| {
                self.elements.iter().map(element_dofs).collect()
            })
        });
        for (ie, e) in self.elements.iter().enumerate() {
            let (x, q) = gather(e, s);
            let n = e.n_dofs();
            e.internal_force(&x, &q, &mut fe[..n], k.as_ref().map(|_| &mut ke[..n * n]));
            let dofs = element_dofs(e);
            match (
                cached.and_then(|c| c.positions(ie, &dofs)),
                k.as_deref_mut(),
            ) {
                (Some(pos), Some(kk)) => {
                    for (a, &da) in dofs.iter().enumerate() {
                        r[da] += fe[a];
                    }
                    kk.add_block_at(pos, &ke[..n * n]);
                }
                (_, kk) => scatter(e, &fe[..n], kk.map(|kk| (kk, &ke[..n * n])), r),
            }
        }
        if self.add_adhesion(s, r, k.as_deref_mut()).is_err() {
            // the section touches the substrate: Newton reports it (`equilibrate`)
            r.iter_mut().for_each(|v| *v = f64::NAN);
        }
        let mut f = vec![0.0; r.len()];
        self.external(s, lambda, &mut f, k);
        for (ri, fi) in r.iter_mut().zip(&f) {
            *ri -= fi;
        }
    }

    fn size(&self) -> f64 {
        let x = &self.reference.x;
        let mut d: f64 = 0.0;
        for a in x {
            for b in x {
                d = d.max((a - b).norm());
            }
        }
        d.max(f64::MIN_POSITIVE)
    }

    /// Newton's method at fixed `lambda` from `s` (changed in place); returns the iterations and
    /// final residual.
    pub fn equilibrate(
        &self,
        s: &mut Rod3State,
        lambda: f64,
        settings: &Static3Settings,
    ) -> Result<(usize, f64)> {
        let free: Vec<usize> = (0..self.fixed.len()).filter(|&d| !self.fixed[d]).collect();
        let nd = self.fixed.len();
        let mut fext = vec![0.0; nd];
        self.external(s, lambda, &mut fext, None);
        let load_scale = fext.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let size = self.size();
        let mut scale0 = 0.0f64;
        let mut last = f64::NAN;
        for it in 0..=settings.max_iterations {
            let (r, k) = self.residual(s, lambda, true);
            let k = k.expect("tangent requested");
            let rfree = free.iter().fold(0.0f64, |m, &d| m.max(r[d].abs()));
            let reactions = (0..nd)
                .filter(|&d| self.fixed[d])
                .fold(0.0f64, |m, d| m.max(r[d].abs()));
            if !rfree.is_finite() {
                self.add_adhesion(s, &mut vec![0.0; nd], None)?;
                return Err(Error::NonFinite {
                    what: "rod3d residual".into(),
                    step: 0,
                    time: 0.0,
                    iteration: it,
                });
            }
            if it == 0 {
                scale0 = rfree;
            }
            let scale = load_scale.max(reactions).max(scale0).max(1e-300);
            last = rfree;
            if rfree <= settings.rel_tol * scale && it > 0 {
                return Ok((it, rfree));
            }
            if it == settings.max_iterations {
                break;
            }
            let (d, dx, dr) =
                newton_increment(&k, &r, &free).ok_or_else(|| Error::SingularTangent {
                    step: 0,
                    time: 0.0,
                    iteration: it,
                    detail: "dense LU of the 3-D rod tangent failed".into(),
                })?;
            s.update(&d);
            if dx <= settings.increment_tol * size && dr <= settings.increment_tol {
                let (r, _) = self.residual(s, lambda, false);
                let rfree = free.iter().fold(0.0f64, |m, &d| m.max(r[d].abs()));
                return Ok((it + 1, rfree));
            }
        }
        Err(Error::NewtonDiverged {
            step: 0,
            time: 0.0,
            load_factor: lambda,
            residual: last,
            tolerance: settings.rel_tol * load_scale.max(scale0),
            iterations: settings.max_iterations,
        })
    }

    /// Load stepping from the reference state to lambda = 1 in `settings.steps` equal steps
    /// (halved on failure); returns every converged step.
    pub fn solve(&self, settings: &Static3Settings) -> Result<Vec<Static3Step>> {
        self.solve_from(self.reference.clone(), 0.0, 1.0, settings)
    }

    /// Load stepping from `start` at `lambda0` to `lambda1`.
    pub fn solve_from(
        &self,
        start: Rod3State,
        lambda0: f64,
        lambda1: f64,
        settings: &Static3Settings,
    ) -> Result<Vec<Static3Step>> {
        let mut steps = Vec::new();
        let mut s = start;
        let mut lam = lambda0;
        let full = (lambda1 - lambda0) / settings.steps.max(1) as f64;
        let mut dl = full;
        let mut cuts = 0;
        while (lambda1 - lam).abs() > 1e-14 * full.abs().max(1e-300) {
            let target = if (lambda1 - lam).abs() <= dl.abs() * (1.0 + 1e-12) {
                lambda1
            } else {
                lam + dl
            };
            let mut trial = s.clone();
            match self.equilibrate(&mut trial, target, settings) {
                Ok((iterations, residual)) => {
                    s = trial;
                    lam = target;
                    steps.push(Static3Step {
                        load_factor: lam,
                        iterations,
                        residual,
                        state: s.clone(),
                    });
                }
                Err(e) => {
                    cuts += 1;
                    if cuts > settings.max_cutbacks {
                        return Err(e);
                    }
                    dl *= 0.5;
                }
            }
        }
        Ok(steps)
    }
}

/// Newton's increment on the free dofs, `K_ff d_f = -R_f` (dense LU; zero on the fixed dofs),
/// with its largest translation and rotation components; `None` if the LU fails.
pub(crate) fn newton_increment(
    k: &DMatrix<f64>,
    r: &[f64],
    free: &[usize],
) -> Option<(Vec<f64>, f64, f64)> {
    let nf = free.len();
    let kf = DMatrix::from_fn(nf, nf, |a, b| k[(free[a], free[b])]);
    let rf = DVector::from_fn(nf, |a, _| -r[free[a]]);
    let sol = kf.lu().solve(&rf)?;
    let mut d = vec![0.0; r.len()];
    let (mut dx, mut dr) = (0.0f64, 0.0f64);
    for (a, &g) in free.iter().enumerate() {
        d[g] = sol[a];
        if g % NODE_DOFS < 3 {
            dx = dx.max(sol[a].abs());
        } else {
            dr = dr.max(sol[a].abs());
        }
    }
    Some((d, dx, dr))
}

/// Add an element's force `fe` to `r` and, if given, its tangent `ke` to `k`.
fn scatter(
    e: &Rod3Element,
    fe: &[f64],
    k: Option<(&mut (dyn Tangent3 + '_), &[f64])>,
    r: &mut [f64],
) {
    let dofs = element_dofs(e);
    for (a, &da) in dofs.iter().enumerate() {
        r[da] += fe[a];
    }
    if let Some((kk, ke)) = k {
        kk.add_block(&dofs, ke);
    }
}

/// The element's node positions and section rotations from the state (the nodal rotations with
/// the element's constant offsets, [`Rod3Element::node_rotations`]).
pub fn gather(e: &Rod3Element, s: &Rod3State) -> (Vec<Vector3<f64>>, Vec<UnitQuaternion<f64>>) {
    let q: Vec<_> = e.nodes().iter().map(|&i| s.q[i]).collect();
    (
        e.nodes().iter().map(|&i| s.x[i]).collect(),
        e.node_rotations(&q),
    )
}
