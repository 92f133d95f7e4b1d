//! The discrete model: nodes, effects and constraints, assembled into a residual and tangent.
//!
//! Planar rod structures carry three dofs per node, `(u_x, u_y, theta)`: the displacement of the
//! centreline node and the rotation increment of its cross-section (global dof `3 node + c`). The
//! model is built from the effects the scene asks for; nothing else is assembled or evaluated.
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
use nalgebra::Vector2;
use std::collections::BTreeMap;
use std::sync::Arc;

/// Dofs per node of the model: `u_x`, `u_y`, `theta` for planar rods (what each measures is the
/// model's [`DofKind`] layout, [`Model::with_dof_kinds`]).
pub const DOFS_PER_NODE: usize = 3;

/// What a dof measures, so that the solvers' increment and error norms compare like with like
/// (metres with metres) instead of guessing from the dof's index.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DofKind {
    /// A displacement [m].
    Translation,
    /// A rotation [rad].
    Rotation,
    /// A slot the model does not use (constrained; the third dof of a planar solid's node).
    Unused,
}

/// The planar rod's layout, the default: `u_x`, `u_y` translations, `theta` a rotation.
pub const PLANAR_ROD_DOFS: [DofKind; DOFS_PER_NODE] = [
    DofKind::Translation,
    DofKind::Translation,
    DofKind::Rotation,
];

/// Global dof of `component` (0 = x, 1 = y, 2 = rotation) at `node`.
#[inline]
pub fn dof(node: usize, component: usize) -> usize {
    DOFS_PER_NODE * node + component
}

/// A discrete model: reference nodes, effects, constraints, and the fixed sparsity pattern.
#[derive(Debug)]
pub struct Model {
    nodes: Vec<Vector2<f64>>,
    effects: Vec<Box<dyn Effect>>,
    constraints: Vec<Constraint>,
    constrained: Vec<bool>,
    pattern: Arc<Pattern>,
    dof_kinds: [DofKind; DOFS_PER_NODE],
}

impl Model {
    /// Build a model. Fails if a constraint names a dof outside the model or a dof twice.
    pub fn new(
        nodes: Vec<Vector2<f64>>,
        effects: Vec<Box<dyn Effect>>,
        constraints: Vec<Constraint>,
    ) -> Result<Self> {
        let n = DOFS_PER_NODE * nodes.len();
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
        let mut groups = Vec::new();
        for e in &effects {
            e.connectivity(&mut groups);
        }
        let pattern = Arc::new(Pattern::from_groups(n, groups.iter().map(Vec::as_slice)));
        Ok(Model {
            nodes,
            effects,
            constraints,
            constrained,
            pattern,
            dof_kinds: PLANAR_ROD_DOFS,
        })
    }

    /// Reference node positions [m].
    pub fn nodes(&self) -> &[Vector2<f64>] {
        &self.nodes
    }

    /// Number of global dofs.
    pub fn n_dofs(&self) -> usize {
        DOFS_PER_NODE * self.nodes.len()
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
            Vector2::repeat(f64::INFINITY),
            Vector2::repeat(f64::NEG_INFINITY),
        );
        for x in &self.nodes {
            lo = lo.inf(x);
            hi = hi.sup(x);
        }
        ((hi - lo).norm()).max(1e-12)
    }

    /// The model with the dof layout `kinds` (per node, component by component) instead of the
    /// planar rod's [`PLANAR_ROD_DOFS`]: e.g. three translations for a solid's 3-D nodes.
    pub fn with_dof_kinds(mut self, kinds: [DofKind; DOFS_PER_NODE]) -> Self {
        self.dof_kinds = kinds;
        self
    }

    /// What global dof `dof` measures.
    #[inline]
    pub fn dof_kind(&self, dof: usize) -> DofKind {
        self.dof_kinds[dof % DOFS_PER_NODE]
    }

    /// Whether global dof `dof` is a displacement [m] (what the increment and error norms in
    /// metres run over).
    #[inline]
    pub fn is_translation(&self, dof: usize) -> bool {
        self.dof_kind(dof) == DofKind::Translation
    }

    /// The largest magnitude over the translation dofs of `v` (a vector over all dofs): the
    /// increment norm in metres that Newton, the continuation and the continuum path test.
    pub fn max_translation(&self, v: &[f64]) -> f64 {
        v.iter()
            .enumerate()
            .filter(|(i, _)| self.is_translation(*i))
            .fold(0.0f64, |m, (_, v)| m.max(v.abs()))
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

    /// Power dissipated by all effects at `s` [W].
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

/// Inertia: adds `M a` with the constant consistent mass `M` (paper Sec. 4, [23]).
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
    /// Stiffness-proportional coefficient c_s [s].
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
