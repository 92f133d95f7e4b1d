//! Friction at a seta tip: the tangential stick and slip of a tip's spatulae on the substrate
//! (the tip version of [`crate::adhesion::friction`], beyond the paper, whose tips are free along
//! the substrate).
//!
//! # The law
//! Each spatula of a tip's group holds the tip to an anchor `a` on the substrate by a tangential
//! spring of stiffness `k` [N/m] until its force reaches the shear capacity `T` \[N\], then slides
//! at `T` (a constant-shear-strength law: the capacity does not depend on the tip's normal force,
//! because the spatula's own adhesive traction, not the tip's load, presses its pad on the
//! substrate). With the tip's tangential displacement `x` (one component for a planar seta, two
//! for a 3-D one) and the committed anchor `a_n`, per spatula:
//!
//! ```text
//! trial  f* = k (x - a_n)
//! stick  |f*| <= T:  f = f*,               a = a_n
//! slip   |f*| >  T:  f = T f* / |f*|,      a = x - f / k
//! ```
//!
//! the closest-point projection of the trial force onto the disc `|f| <= T` (backward Euler of
//! the slip rule, isotropic in the tangent plane). The group of N spatulae shares the tip's motion,
//! so the tip carries `N f` and `N df/dx`. The force on the structure is `-N f` (it pulls the tip
//! back towards its anchor), so the effect adds `+N f` to the residual of the tangential dofs.
//!
//! # Tangent
//! `df/dx = k I` in stick and `(T / |f*|) k (I - e e^T)`, `e = f* / |f*|`, in slip: symmetric,
//! because the capacity does not depend on the state (`0` for a single tangential component in
//! slip). Checked by finite differences in `tests/tip_law.rs` (with the closed forms of the mapping, the
//! drag's dissipation, the history and the release).
//!
//! # History and release
//! The anchors change only in `commit` (accepted states), so rejected steps and Newton iterates
//! leave no trace. A tip that lets go (the normal law's jump-off) loses its tangential force with
//! its normal one: friction acts only on attached tips, and the spring's stored energy goes with
//! the spatulae, as their adhesive energy does at jump-off.
//!
//! # Energy
//! Like the normal law, the tangential law reports no stored energy: its power `N f . x_dot`, the
//! rate at which the structure works on the spatulae (stored in their springs, dissipated by slip
//! or lost at release), is added to the tip law's `dissipation_power`. The slip's own dissipation
//! `sum N T |a - a_n|` (backward Euler) is accumulated in `commit` and reported on its own.
//!
//! Where the numbers come from: `reproduce::seta_friction` measures `T` and `k` on the spatula
//! dragged along the substrate with the pad's friction law (`crate::adhesion::friction`), so the
//! tip law is a coarse graining of the spatula's friction, as the normal law is of its adhesion.

use crate::{Error, Result};
use std::sync::{Arc, Mutex};

/// What the last commit of a tip friction left: read through a [`TipFrictionMeter`] while the
/// effect is inside a model.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct TipFrictionRecord {
    /// Attached tips slipping at the last commit.
    pub slipping: usize,
    /// Slip dissipation over the committed steps, `sum N T |a - a_n|` \[J\].
    pub dissipated: f64,
    /// Committed steps.
    pub commits: usize,
}

/// A shared handle on a tip friction's [`TipFrictionRecord`].
#[derive(Debug, Clone, Default)]
pub struct TipFrictionMeter(Arc<Mutex<TipFrictionRecord>>);

impl TipFrictionMeter {
    /// The record of the last commit.
    pub fn read(&self) -> TipFrictionRecord {
        *self.0.lock().unwrap_or_else(|e| e.into_inner())
    }

    pub(super) fn write(&self, r: TipFrictionRecord) {
        *self.0.lock().unwrap_or_else(|e| e.into_inner()) = r;
    }
}

/// The tangential law of one spatula at a tip (module docs).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TipFrictionLaw {
    /// Shear capacity T of one spatula \[N\].
    pub capacity: f64,
    /// Tangential stick stiffness k of one spatula [N/m].
    pub stiffness: f64,
}

impl TipFrictionLaw {
    /// Check the law; errors name `field.capacity` or `field.stiffness`.
    pub fn validate(&self, field: &str) -> Result<()> {
        crate::error::require_positive(&format!("{field}.capacity"), self.capacity, "N")?;
        crate::error::require_positive(&format!("{field}.stiffness"), self.stiffness, "N/m")
    }

    /// The return mapping of one spatula at tangential displacement `x` from the anchor `a`:
    /// force, tangent `df/dx`, new anchor, and whether it slips (module docs). Components beyond
    /// `dim` are zero.
    pub fn map(&self, x: [f64; 2], a: [f64; 2], dim: usize) -> TipFrictionValue {
        let (k, t) = (self.stiffness, self.capacity);
        let mut trial = [0.0; 2];
        for c in 0..dim {
            trial[c] = k * (x[c] - a[c]);
        }
        let norm = (trial[0] * trial[0] + trial[1] * trial[1]).sqrt();
        if norm <= t {
            let mut tangent = [[0.0; 2]; 2];
            for (c, row) in tangent.iter_mut().enumerate().take(dim) {
                row[c] = k;
            }
            return TipFrictionValue {
                force: trial,
                tangent,
                anchor: a,
                slipping: false,
            };
        }
        let e = [trial[0] / norm, trial[1] / norm];
        let s = t / norm * k;
        let mut tangent = [[0.0; 2]; 2];
        let mut force = [0.0; 2];
        let mut anchor = [0.0; 2];
        for c in 0..dim {
            force[c] = t * e[c];
            anchor[c] = x[c] - force[c] / k;
            for d in 0..dim {
                let delta = if c == d { 1.0 } else { 0.0 };
                tangent[c][d] = s * (delta - e[c] * e[d]);
            }
        }
        TipFrictionValue {
            force,
            tangent,
            anchor,
            slipping: true,
        }
    }
}

/// One spatula's return-mapped tangential state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TipFrictionValue {
    /// Force f \[N\] (the structure feels -f).
    pub force: [f64; 2],
    /// df/dx [N/m].
    pub tangent: [[f64; 2]; 2],
    /// The anchor after the mapping \[m\].
    pub anchor: [f64; 2],
    /// Beyond the capacity?
    pub slipping: bool,
}

/// The tangential part of a [`super::SpatulaTipLaw`]: the law, each tip's tangential dofs, and
/// the committed history.
#[derive(Debug, Clone)]
pub struct TipFriction {
    pub(super) law: TipFrictionLaw,
    /// Per tip: its 1 or 2 tangential global dofs.
    pub(super) dofs: Vec<Vec<usize>>,
    /// Per tip: the committed anchor [m] (displacement coordinates).
    pub(super) anchors: Vec<[f64; 2]>,
    /// Per tip: slipping at the last commit?
    pub(super) slipping: Vec<bool>,
    /// Slip dissipation over the committed steps [J].
    pub(super) dissipated: f64,
    /// The record of the last commit, shared.
    pub(super) meter: TipFrictionMeter,
}

impl TipFriction {
    /// The tangential law on tips whose tangential dofs are `dofs` (one list per tip, 1 or 2
    /// dofs each, none of them a normal dof in `normal`); anchors start at zero displacement.
    pub(super) fn new(
        law: TipFrictionLaw,
        dofs: Vec<Vec<usize>>,
        normal: &[usize],
    ) -> Result<Self> {
        law.validate("tip_law.friction")?;
        if dofs.len() != normal.len() {
            return Err(Error::invalid(
                "tip_law.friction.dofs",
                dofs.len(),
                format!("needs one list per tip ({} tips)", normal.len()),
            ));
        }
        for (i, d) in dofs.iter().enumerate() {
            if d.is_empty() || d.len() > 2 {
                return Err(Error::invalid(
                    format!("tip_law.friction.dofs[{i}]"),
                    format!("{d:?}"),
                    "a tip has 1 (planar) or 2 (3-D) tangential dofs",
                ));
            }
            let clash = d.iter().any(|x| normal.contains(x))
                || dofs[..i].iter().flatten().any(|x| d.contains(x))
                || (d.len() == 2 && d[0] == d[1]);
            if clash {
                return Err(Error::invalid(
                    format!("tip_law.friction.dofs[{i}]"),
                    format!("{d:?}"),
                    "each tip needs its own tangential dofs, apart from every normal dof",
                ));
            }
        }
        let n = dofs.len();
        Ok(TipFriction {
            law,
            dofs,
            anchors: vec![[0.0; 2]; n],
            slipping: vec![false; n],
            dissipated: 0.0,
            meter: TipFrictionMeter::default(),
        })
    }

    /// Tip `i`'s return-mapped state at displacements `u`, per spatula.
    pub(super) fn value(&self, i: usize, u: &[f64]) -> TipFrictionValue {
        let d = &self.dofs[i];
        let mut x = [0.0; 2];
        for (c, &g) in d.iter().enumerate() {
            x[c] = u[g];
        }
        self.law.map(x, self.anchors[i], d.len())
    }
}
