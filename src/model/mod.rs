//! The discrete model: nodes, effects and constraints, assembled into a residual and tangent.
//!
//! A model is generic in its nodes and their dofs: its [`Nodes`] are planar or spatial reference
//! coordinates, and its [`DofLayout`] says how many dofs each node carries and what each measures
//! (global dof `dofs_per_node * node + c`). Planar rod structures carry three dofs per node,
//! `(u_x, u_y, theta)`: the displacement of the centreline node and the rotation increment of its
//! cross-section ([`DofLayout::planar_rod`], the default); planar solids `(u_x, u_y)` in the same
//! three-slot numbering with the third slot unused and constrained ([`DofLayout::planar_solid`]);
//! 3-D solids `(u_x, u_y, u_z)` on spatial nodes ([`DofLayout::solid`]). The solvers ask the
//! layout which dofs are translations (their increment and error norms in metres) instead of
//! guessing from a dof's index. 3-D rods have their own model ([`crate::rod3d::Rod3Model`]):
//! their nodal rotations live on the rotation group and are updated multiplicatively, which a
//! vector of dofs added to does not describe.
//!
//! The model is built from the effects the scene asks for; nothing else is assembled or evaluated.
//! Inertia ([`Inertia`]) and Rayleigh damping ([`RayleighDamping`]) are effects too, built from the
//! mass and reference stiffness of the other effects only when asked for.

pub mod check;
mod constraint;
mod effect;
mod sparse;

pub use check::{check_effect_derivatives, check_model_derivatives, FdOptions, FdReport};
pub use constraint::{Constraint, Motion};
pub use effect::{Effect, EnergyKind, State};
pub use sparse::{BlockPositions, CachedBlocks, MatrixSink, Pattern};

use crate::{Error, Result};
use nalgebra::{Vector2, Vector3};
use std::collections::BTreeMap;
use std::sync::Arc;

/// Dofs per node of the three-slot layouts, the ones every effect of this crate numbers with
/// [`dof`]: `u_x`, `u_y`, `theta` for planar rods, `u_x`, `u_y` and an unused slot for planar
/// solids, `u_x`, `u_y`, `u_z` for 3-D solids. A model of another layout numbers its dofs with
/// [`Model::dof`].
pub const DOFS_PER_NODE: usize = 3;

/// What a dof measures, so that the solvers' increment and error norms compare like with like
/// (metres with metres) instead of guessing from the dof's index.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DofKind {
    /// A displacement \[m\].
    Translation,
    /// A rotation \[rad\].
    Rotation,
    /// A slot the model does not use (constrained; the third dof of a planar solid's node).
    Unused,
}

/// The dofs of one node, component by component: how many a node carries and what each measures.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DofLayout {
    kinds: Vec<DofKind>,
}

impl DofLayout {
    /// A layout of `kinds.len()` dofs per node. Fails if `kinds` is empty.
    pub fn new(kinds: Vec<DofKind>) -> Result<Self> {
        if kinds.is_empty() {
            return Err(Error::invalid(
                "layout.kinds",
                "[]",
                "a node carries at least one dof",
            ));
        }
        Ok(DofLayout { kinds })
    }

    /// The planar rod's layout, the default: `u_x`, `u_y` translations, `theta` a rotation.
    pub fn planar_rod() -> Self {
        use DofKind::*;
        DofLayout {
            kinds: vec![Translation, Translation, Rotation],
        }
    }

    /// A planar solid's layout in the three-slot numbering of [`dof`]: `u_x`, `u_y`, and an
    /// unused third slot (which the model requires constrained).
    pub fn planar_solid() -> Self {
        use DofKind::*;
        DofLayout {
            kinds: vec![Translation, Translation, Unused],
        }
    }

    /// A 3-D solid's layout: `u_x`, `u_y`, `u_z`.
    pub fn solid() -> Self {
        DofLayout {
            kinds: vec![DofKind::Translation; 3],
        }
    }

    /// Dofs per node.
    pub fn dofs_per_node(&self) -> usize {
        self.kinds.len()
    }

    /// What a node's dof `component` measures.
    pub fn kind(&self, component: usize) -> DofKind {
        self.kinds[component]
    }
}

/// Reference coordinates of a model's nodes \[m\], planar or spatial.
#[derive(Debug, Clone, PartialEq)]
pub enum Nodes {
    /// Nodes in the x-y plane.
    Planar(Vec<Vector2<f64>>),
    /// Nodes in space.
    Spatial(Vec<Vector3<f64>>),
}

impl Nodes {
    /// Number of nodes.
    pub fn len(&self) -> usize {
        match self {
            Nodes::Planar(x) => x.len(),
            Nodes::Spatial(x) => x.len(),
        }
    }

    /// Whether there are no nodes.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// 2 or 3.
    pub fn dimension(&self) -> usize {
        match self {
            Nodes::Planar(_) => 2,
            Nodes::Spatial(_) => 3,
        }
    }

    /// Position of node `i` in space (`z = 0` for planar nodes).
    #[inline]
    pub fn position(&self, i: usize) -> Vector3<f64> {
        match self {
            Nodes::Planar(x) => Vector3::new(x[i].x, x[i].y, 0.0),
            Nodes::Spatial(x) => x[i],
        }
    }

    /// The in-plane coordinates `(x, y)` of node `i` (the whole position of a planar node).
    #[inline]
    pub fn planar(&self, i: usize) -> Vector2<f64> {
        match self {
            Nodes::Planar(x) => x[i],
            Nodes::Spatial(x) => x[i].xy(),
        }
    }
}

impl From<Vec<Vector2<f64>>> for Nodes {
    fn from(x: Vec<Vector2<f64>>) -> Self {
        Nodes::Planar(x)
    }
}

impl From<Vec<Vector3<f64>>> for Nodes {
    fn from(x: Vec<Vector3<f64>>) -> Self {
        Nodes::Spatial(x)
    }
}

/// Global dof of `component` at `node` in the three-slot layouts ([`DOFS_PER_NODE`]; for the
/// planar rod 0 = x, 1 = y, 2 = rotation).
#[inline]
pub fn dof(node: usize, component: usize) -> usize {
    DOFS_PER_NODE * node + component
}

/// A discrete model: reference nodes, effects, constraints, and the fixed sparsity pattern.
#[derive(Debug)]
pub struct Model {
    nodes: Nodes,
    layout: DofLayout,
    effects: Vec<Box<dyn Effect>>,
    constraints: Vec<Constraint>,
    constrained: Vec<bool>,
    /// Per dof: is it a translation (the layout's kinds, per dof, for the solvers' norms)?
    translation: Vec<bool>,
    pattern: Arc<Pattern>,
}

impl Model {
    /// Build a model of planar rod nodes ([`DofLayout::planar_rod`]); see [`Self::with_layout`].
    pub fn new(
        nodes: impl Into<Nodes>,
        effects: Vec<Box<dyn Effect>>,
        constraints: Vec<Constraint>,
    ) -> Result<Self> {
        Self::with_layout(DofLayout::planar_rod(), nodes, effects, constraints)
    }

    /// Build a model whose nodes carry the dofs of `layout`. Fails if a constraint names a dof
    /// outside the model or a dof twice, if an effect couples a dof outside the model, or if an
    /// unused dof of the layout is left free (its row of the tangent would be empty).
    pub fn with_layout(
        layout: DofLayout,
        nodes: impl Into<Nodes>,
        effects: Vec<Box<dyn Effect>>,
        constraints: Vec<Constraint>,
    ) -> Result<Self> {
        let nodes = nodes.into();
        let n = layout.dofs_per_node() * nodes.len();
        let mut constrained = vec![false; n];
        for (i, c) in constraints.iter().enumerate() {
            if c.dof >= n {
                return Err(Error::invalid(
                    format!("constraints[{i}].dof"),
                    c.dof,
                    format!("must be below the number of dofs {n}"),
                ));
            }
            if constrained[c.dof] {
                return Err(Error::invalid(
                    format!("constraints[{i}].dof"),
                    c.dof,
                    "is constrained twice",
                ));
            }
            constrained[c.dof] = true;
        }
        let dpn = layout.dofs_per_node();
        if let Some(d) =
            (0..n).find(|&d| layout.kind(d % dpn) == DofKind::Unused && !constrained[d])
        {
            return Err(Error::invalid(
                format!("dof {d} (node {}, component {})", d / dpn, d % dpn),
                "free",
                "an unused dof of the layout must be constrained",
            ));
        }
        let mut groups = Vec::new();
        for (i, e) in effects.iter().enumerate() {
            let first = groups.len();
            e.connectivity(&mut groups);
            if let Some(&d) = groups[first..].iter().flatten().find(|&&d| d >= n) {
                return Err(Error::invalid(
                    format!("effects[{i}] ({}).connectivity", e.name()),
                    d,
                    format!(
                        "must be below the number of dofs {n} ({} nodes, {dpn} dofs each)",
                        nodes.len()
                    ),
                ));
            }
        }
        let pattern = Arc::new(Pattern::from_groups(n, groups.iter().map(Vec::as_slice)));
        let translation = (0..n)
            .map(|d| layout.kind(d % dpn) == DofKind::Translation)
            .collect();
        Ok(Model {
            nodes,
            layout,
            effects,
            constraints,
            constrained,
            translation,
            pattern,
        })
    }

    /// Reference node coordinates \[m\].
    pub fn nodes(&self) -> &Nodes {
        &self.nodes
    }

    /// The dofs each node carries.
    pub fn layout(&self) -> &DofLayout {
        &self.layout
    }

    /// Global dof of `component` at `node` in this model's layout.
    #[inline]
    pub fn dof(&self, node: usize, component: usize) -> usize {
        self.layout.dofs_per_node() * node + component
    }

    /// Number of global dofs.
    pub fn n_dofs(&self) -> usize {
        self.layout.dofs_per_node() * self.nodes.len()
    }

    /// The effects, in assembly order.
    pub fn effects(&self) -> &[Box<dyn Effect>] {
        &self.effects
    }

    /// Mutable access to the effects (for commit).
    pub fn effects_mut(&mut self) -> &mut [Box<dyn Effect>] {
        &mut self.effects
    }

    /// The constraints.
    pub fn constraints(&self) -> &[Constraint] {
        &self.constraints
    }

    /// Per dof: is it constrained?
    pub fn constrained_mask(&self) -> &[bool] {
        &self.constrained
    }

    /// The fixed sparsity pattern.
    pub fn pattern(&self) -> &Arc<Pattern> {
        &self.pattern
    }

    /// A characteristic length: the diagonal of the nodes' bounding box (at least 1e-12 m).
    pub fn length_scale(&self) -> f64 {
        let (mut lo, mut hi) = (
            Vector3::repeat(f64::INFINITY),
            Vector3::repeat(f64::NEG_INFINITY),
        );
        for i in 0..self.nodes.len() {
            let x = self.nodes.position(i);
            lo = lo.inf(&x);
            hi = hi.sup(&x);
        }
        ((hi - lo).norm()).max(1e-12)
    }

    /// What global dof `dof` measures.
    #[inline]
    pub fn dof_kind(&self, dof: usize) -> DofKind {
        self.layout.kind(dof % self.layout.dofs_per_node())
    }

    /// Whether global dof `dof` is a displacement \[m\] (what the increment and error norms in
    /// metres run over).
    #[inline]
    pub fn is_translation(&self, dof: usize) -> bool {
        self.translation[dof]
    }

    /// The largest magnitude over the translation dofs of `v` (a vector over all dofs): the
    /// increment norm in metres that Newton, the continuation and the continuum path test.
    pub fn max_translation(&self, v: &[f64]) -> f64 {
        v.iter()
            .zip(&self.translation)
            .filter(|(_, &t)| t)
            .fold(0.0f64, |m, (v, _)| m.max(v.abs()))
    }

    /// Sum every effect's residual into `r` (zeroed first) and, if `k` is given, the tangent values
    /// on [`Self::pattern`] (zeroed first).
    pub fn assemble(&self, s: &State, r: &mut [f64], k: Option<&mut [f64]>) -> Result<()> {
        r.iter_mut().for_each(|x| *x = 0.0);
        match k {
            Some(kv) => {
                kv.iter_mut().for_each(|x| *x = 0.0);
                let mut sink = MatrixSink::new(&self.pattern, kv, 1.0);
                for e in &self.effects {
                    e.assemble(s, r, Some(&mut sink))?;
                }
            }
            None => {
                for e in &self.effects {
                    e.assemble(s, r, None)?;
                }
            }
        }
        Ok(())
    }

    /// The residual at `s` on the rows where `rows` is true, zero on the others: every effect's
    /// [`Effect::assemble_rows`]. The wanted rows are those of [`Model::assemble`] to the bit. For
    /// the reactions at a time step's end (`rows`: [`Model::constrained_mask`]), where most
    /// elements touch no wanted row; the state must be known admissible (effects skip the
    /// elements, and so the checks, away from the wanted rows).
    pub fn assemble_rows(&self, s: &State, rows: &[bool], r: &mut [f64]) -> Result<()> {
        r.iter_mut().for_each(|x| *x = 0.0);
        for e in &self.effects {
            e.assemble_rows(s, rows, r)?;
        }
        zero_other_rows(rows, r);
        Ok(())
    }

    /// [`Model::assemble`] without the tangent, then the rows where `rows` is false zeroed: what
    /// [`Model::assemble_rows`] gives, with every effect assembling all of its elements (and so
    /// running all of its admissibility checks).
    pub fn assemble_all_keep_rows(&self, s: &State, rows: &[bool], r: &mut [f64]) -> Result<()> {
        self.assemble(s, r, None)?;
        zero_other_rows(rows, r);
        Ok(())
    }

    /// Consistent mass matrix values on the pattern, from every effect that carries mass; `None` if
    /// no effect does.
    pub fn mass_values(&self) -> Option<Vec<f64>> {
        let mut m = vec![0.0; self.pattern.nnz()];
        let mut any = false;
        {
            let mut sink = MatrixSink::new(&self.pattern, &mut m, 1.0);
            for e in &self.effects {
                any |= e.add_mass(&mut sink);
            }
        }
        any.then_some(m)
    }

    /// Tangent of the elastic effects alone at the reference state `u = 0`: `K_el,0` of paper Sec. 4.
    pub fn elastic_reference_tangent(&self) -> Result<Vec<f64>> {
        let n = self.n_dofs();
        let z = vec![0.0; n];
        let s = State {
            u: &z,
            v: &z,
            a: &z,
            time: 0.0,
            load_factor: 0.0,
            c_v: 0.0,
            c_a: 0.0,
        };
        let mut r = vec![0.0; n];
        let mut k = vec![0.0; self.pattern.nnz()];
        let mut sink = MatrixSink::new(&self.pattern, &mut k, 1.0);
        for e in self.effects.iter().filter(|e| e.is_elastic()) {
            e.assemble(&s, &mut r, Some(&mut sink))?;
        }
        Ok(k)
    }

    /// Add inertia (the consistent mass of every effect that carries mass). Returns false, adding
    /// nothing, if no effect carries mass.
    pub fn add_inertia(&mut self) -> bool {
        match self.mass_values() {
            Some(m) => {
                self.effects.push(Box::new(Inertia {
                    pattern: self.pattern.clone(),
                    mass_t: self.pattern.transpose_values(&m),
                    mass: m,
                }));
                true
            }
            None => false,
        }
    }

    /// Add Rayleigh damping `C = c_m M + c_s K_el,0` (paper Sec. 4). `M` is the consistent mass.
    pub fn add_rayleigh_damping(&mut self, c_m: f64, c_s: f64) -> Result<()> {
        crate::error::require_non_negative("damping.c_m", c_m, "1/s")?;
        crate::error::require_non_negative("damping.c_s", c_s, "s")?;
        let k0 = self.elastic_reference_tangent()?;
        let mut c: Vec<f64> = k0.iter().map(|k| c_s * k).collect();
        if c_m != 0.0 {
            let m = self.mass_values().unwrap_or_else(|| vec![0.0; c.len()]);
            c.iter_mut().zip(&m).for_each(|(c, m)| *c += c_m * m);
        }
        self.effects.push(Box::new(RayleighDamping {
            pattern: self.pattern.clone(),
            damping_t: self.pattern.transpose_values(&c),
            damping: c,
            c_m,
            c_s,
        }));
        Ok(())
    }

    /// Stored energies by kind at `s`.
    pub fn energies(&self, s: &State) -> BTreeMap<EnergyKind, f64> {
        let mut out = BTreeMap::new();
        for e in &self.effects {
            if let Some((kind, w)) = e.energy(s) {
                *out.entry(kind).or_insert(0.0) += w;
            }
        }
        out
    }

    /// Power dissipated by all effects at `s` \[W\].
    pub fn dissipation_power(&self, s: &State) -> f64 {
        self.effects.iter().map(|e| e.dissipation_power(s)).sum()
    }

    /// Commit an accepted state to every effect.
    pub fn commit(&mut self, s: &State) {
        for e in &mut self.effects {
            e.commit(s);
        }
    }

    /// The discrete events committing `s` would trigger, summed over the effects
    /// ([`Effect::pending_events`]).
    pub fn pending_events(&self, s: &State) -> usize {
        self.effects.iter().map(|e| e.pending_events(s)).sum()
    }
}

/// Zero the entries of `r` where `rows` is false.
fn zero_other_rows(rows: &[bool], r: &mut [f64]) {
    for (x, &want) in r.iter_mut().zip(rows) {
        if !want {
            *x = 0.0;
        }
    }
}

/// Inertia: adds `M a` with the constant consistent mass `M` (paper Sec. 4, \[23\]).
#[derive(Debug)]
pub struct Inertia {
    pattern: Arc<Pattern>,
    mass: Vec<f64>,
    /// The values of `M^T` (the residual's product, [`Pattern::add_mul_vec_transposed`]).
    mass_t: Vec<f64>,
}

impl Inertia {
    /// Mass values on the pattern.
    pub fn mass(&self) -> &[f64] {
        &self.mass
    }
}

impl Effect for Inertia {
    fn name(&self) -> &str {
        "inertia"
    }
    fn connectivity(&self, _groups: &mut Vec<Vec<usize>>) {}
    fn assemble(&self, s: &State, r: &mut [f64], k: Option<&mut MatrixSink>) -> Result<()> {
        self.pattern.add_mul_vec_transposed(&self.mass_t, s.a, r);
        if let Some(k) = k {
            add_matrix_scaled(&self.pattern, &self.mass, s.c_a, k);
        }
        Ok(())
    }
    fn assemble_rows(&self, s: &State, rows: &[bool], r: &mut [f64]) -> Result<()> {
        self.pattern
            .add_mul_vec_transposed_rows(&self.mass_t, s.a, r, rows);
        Ok(())
    }
    fn energy(&self, s: &State) -> Option<(EnergyKind, f64)> {
        Some((
            EnergyKind::Kinetic,
            0.5 * self.pattern.quadratic_form(&self.mass, s.v),
        ))
    }
}

/// Rayleigh damping: adds `C v` with `C = c_m M + c_s K_el,0` (paper Sec. 4).
#[derive(Debug)]
pub struct RayleighDamping {
    pattern: Arc<Pattern>,
    damping: Vec<f64>,
    /// The values of `C^T` (the residual's product, [`Pattern::add_mul_vec_transposed`]).
    damping_t: Vec<f64>,
    /// Mass-proportional coefficient c_m [1/s].
    pub c_m: f64,
    /// Stiffness-proportional coefficient c_s \[s\].
    pub c_s: f64,
}

impl Effect for RayleighDamping {
    fn name(&self) -> &str {
        "rayleigh_damping"
    }
    fn connectivity(&self, _groups: &mut Vec<Vec<usize>>) {}
    fn assemble(&self, s: &State, r: &mut [f64], k: Option<&mut MatrixSink>) -> Result<()> {
        self.pattern.add_mul_vec_transposed(&self.damping_t, s.v, r);
        if let Some(k) = k {
            add_matrix_scaled(&self.pattern, &self.damping, s.c_v, k);
        }
        Ok(())
    }
    fn assemble_rows(&self, s: &State, rows: &[bool], r: &mut [f64]) -> Result<()> {
        self.pattern
            .add_mul_vec_transposed_rows(&self.damping_t, s.v, r, rows);
        Ok(())
    }
    fn dissipation_power(&self, s: &State) -> f64 {
        self.pattern.quadratic_form(&self.damping, s.v)
    }
}

fn add_matrix_scaled(p: &Pattern, vals: &[f64], c: f64, k: &mut MatrixSink) {
    if c == 0.0 {
        return;
    }
    k.add_pattern_values(p, vals, c);
}

/// Dead nodal forces and moments `f_ext`, scaled by the load factor: adds `-lambda f_ext`.
#[derive(Debug, Clone)]
pub struct DeadLoad {
    /// `(global dof, value)` pairs [N or N m].
    pub loads: Vec<(usize, f64)>,
}

impl Effect for DeadLoad {
    fn name(&self) -> &str {
        "dead_load"
    }
    fn connectivity(&self, _groups: &mut Vec<Vec<usize>>) {}
    fn assemble(&self, s: &State, r: &mut [f64], _k: Option<&mut MatrixSink>) -> Result<()> {
        for &(d, f) in &self.loads {
            r[d] -= s.load_factor * f;
        }
        Ok(())
    }
    fn energy(&self, s: &State) -> Option<(EnergyKind, f64)> {
        let w: f64 = self
            .loads
            .iter()
            .map(|&(d, f)| -s.load_factor * f * s.u[d])
            .sum();
        Some((EnergyKind::LoadPotential, w))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An effect coupling the given dofs, with no force: enough for the model's checks.
    #[derive(Debug)]
    struct Couples(Vec<usize>);

    impl Effect for Couples {
        fn name(&self) -> &str {
            "couples"
        }
        fn connectivity(&self, groups: &mut Vec<Vec<usize>>) {
            groups.push(self.0.clone());
        }
        fn assemble(&self, _s: &State, _r: &mut [f64], _k: Option<&mut MatrixSink>) -> Result<()> {
            Ok(())
        }
    }

    fn fixed(dof: usize) -> Constraint {
        Constraint {
            dof,
            motion: Motion::Fixed,
        }
    }

    #[test]
    fn the_layout_sets_the_dof_count_and_kinds() {
        // two spatial nodes of a 3-D solid: six translations, the z extent in the length scale
        let nodes = vec![Vector3::new(0.0, 0.0, 0.0), Vector3::new(3.0, 0.0, 4.0)];
        let m = Model::with_layout(DofLayout::solid(), nodes, vec![], vec![]).unwrap();
        assert_eq!(m.n_dofs(), 6);
        assert_eq!(m.nodes().dimension(), 3);
        assert!((0..6).all(|d| m.is_translation(d)));
        assert_eq!(m.length_scale(), 5.0);
        // a layout of two dofs per node numbers node 1's y as dof 3
        let two = DofLayout::new(vec![DofKind::Translation; 2]).unwrap();
        let planar = vec![Vector2::new(0.0, 0.0), Vector2::new(1.0, 0.0)];
        let m = Model::with_layout(two, planar.clone(), vec![], vec![]).unwrap();
        assert_eq!((m.n_dofs(), m.dof(1, 1)), (4, 3));
        assert_eq!(m.max_translation(&[1.0, -2.0, 0.5, 0.0]), 2.0);
        // the planar rod's rotations are left out of the increment norm in metres
        let m = Model::new(planar, vec![], vec![]).unwrap();
        assert_eq!(m.max_translation(&[1.0, 0.0, 9.0, 0.0, 0.5, 7.0]), 1.0);
    }

    #[test]
    fn bad_layouts_and_couplings_are_named() {
        assert!(DofLayout::new(vec![]).is_err());
        let planar = || vec![Vector2::new(0.0, 0.0), Vector2::new(1.0, 0.0)];
        // an unused slot left free
        let err = Model::with_layout(DofLayout::planar_solid(), planar(), vec![], vec![fixed(2)])
            .unwrap_err()
            .to_string();
        assert!(err.contains("dof 5 (node 1, component 2)"), "{err}");
        assert!(Model::with_layout(
            DofLayout::planar_solid(),
            planar(),
            vec![],
            vec![fixed(2), fixed(5)]
        )
        .is_ok());
        // an effect coupling a dof beyond the model
        let err = Model::new(planar(), vec![Box::new(Couples(vec![0, 6]))], vec![])
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("`effects[0] (couples).connectivity` = 6:"),
            "{err}"
        );
    }
}
