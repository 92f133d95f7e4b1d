//! The spatula law on the tip nodes of a seta model: [`SpatulaTipLaw`], an [`Effect`] (module
//! docs of [`super`]: irreversibility, residual, tangent, energy).

use super::friction::{TipFriction, TipFrictionLaw, TipFrictionMeter, TipFrictionRecord};
use super::law::{LawValue, SpatulaLaw};
use crate::model::{Effect, MatrixSink, State};
use crate::{Error, Result};

/// A seta tip node the law acts on.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TipNode {
    /// Mesh node.
    pub node: usize,
    /// Global dof along the substrate normal n_s (its positive direction points away from the
    /// substrate), e.g. `dof(node, 1)` for a substrate `y = const` below the seta.
    pub normal_dof: usize,
    /// Value of the normal dof at which the spatulae are unloaded (`u = 0` of the law) \[m\]; 0 for a
    /// seta that starts undeformed on the substrate.
    pub u0: f64,
}

/// Which rate a tip's jump-off `u_jump(u_dot)` is evaluated at (the force `P(u, u_dot)` always
/// takes the current rate).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JumpOffRate {
    /// The current rate `u_dot` (default).
    Current,
    /// The rate of the last accepted state, held during a step, so the jump-off sits at a fixed
    /// `u` within a Newton solve. With the current rate, `u_dot = v* + c_v (u - u*)` with
    /// `c_v = gamma / (beta dt)` makes `u_jump(u_dot)` sweep the data's spread of u_jump while `u`
    /// changes by `(rate range) / c_v`, so at small steps Newton cannot settle a tip hovering at
    /// its jump-off (measured on the seta at 0.01 m/s: steps shrinking to 1e-11 s without end).
    /// Lagging the whole rate argument instead makes the law's rate part an explicit damper, which
    /// is unstable above `dt ~ 2 m_tip / (N dP/du_dot)` (measured: steps stalling at 0.1 m/s); so
    /// only the jump-off lags, by one step. Between the current and the lagged jump-off the force
    /// is held at its value at the current rate's jump-off.
    Committed,
    /// The current rate, decided on converged states only: within a step an attached tip's force
    /// is the law continued past its jump-off (held at its value at the jump-off, as between the
    /// two jump-offs of `Committed`), so Newton never meets the jump, and a tip lets go when an
    /// accepted state has `u >= u_jump(u_dot)`. Meant for runs that locate releases in time
    /// ([`crate::solve::DynamicSettings::event_time_tol`]: the step in which a tip passes its
    /// jump-off is bisected until it is within the tolerance), where the continued force acts
    /// for at most the tolerance; without location it acts to the end of the step. Unlike the
    /// lagged jump-off of `Committed`, whose event time moves with the step that sees it (a tip
    /// whose rate rises as it nears its jump-off keeps its lagged jump-off one step ahead, so a
    /// bisection never closes on it: measured on the seta at 0.1 m/s, the first release took
    /// 240 attempts), this criterion is a function of the state alone.
    Located,
}

/// The spatula law on the tips of a seta model (see the module docs): an [`Effect`].
#[derive(Debug, Clone)]
pub struct SpatulaTipLaw {
    tips: Vec<TipNode>,
    law: SpatulaLaw,
    group_size: f64,
    attached: Vec<bool>,
    detached_at: Vec<Option<f64>>,
    jump_rate: JumpOffRate,
    /// Per tip: the rate of the last accepted state (0 at the start: the seta starts at rest).
    committed_rate: Vec<f64>,
    /// Tangential stick and slip of the attached tips ([`super::friction`]), if asked for.
    friction: Option<TipFriction>,
}

impl SpatulaTipLaw {
    /// The law acting on `tips`, each standing for `group_size` = N spatulae (N > 0). All tips
    /// start attached. Fails on a non-positive N, no tips, or a normal dof used twice.
    pub fn new(tips: Vec<TipNode>, law: SpatulaLaw, group_size: f64) -> Result<Self> {
        crate::error::require_positive("tip_law.group_size", group_size, "spatulae per tip")?;
        if tips.is_empty() {
            return Err(Error::invalid(
                "tip_law.tips",
                "[]",
                "needs at least one tip",
            ));
        }
        for (i, t) in tips.iter().enumerate() {
            if tips[..i].iter().any(|s| s.normal_dof == t.normal_dof) {
                return Err(Error::invalid(
                    format!("tip_law.tips[{i}].normal_dof"),
                    t.normal_dof,
                    "each tip needs its own normal dof",
                ));
            }
            if !t.u0.is_finite() {
                return Err(Error::invalid(
                    format!("tip_law.tips[{i}].u0"),
                    t.u0,
                    "must be finite [m]",
                ));
            }
        }
        let n = tips.len();
        Ok(SpatulaTipLaw {
            tips,
            law,
            group_size,
            attached: vec![true; n],
            detached_at: vec![None; n],
            jump_rate: JumpOffRate::Current,
            committed_rate: vec![0.0; n],
            friction: None,
        })
    }

    /// The same law with friction along the substrate ([`super::friction`]): `tangential_dofs[i]` are
    /// tip `i`'s 1 (planar) or 2 (3-D) tangential dofs. Fails on a bad law (naming
    /// `tip_law.friction.capacity` or `.stiffness`) or dofs that are missing, shared or normal.
    pub fn with_friction(
        mut self,
        law: TipFrictionLaw,
        tangential_dofs: Vec<Vec<usize>>,
    ) -> Result<Self> {
        let normal: Vec<usize> = self.tips.iter().map(|t| t.normal_dof).collect();
        self.friction = Some(TipFriction::new(law, tangential_dofs, &normal)?);
        Ok(self)
    }

    /// The tangential law, if any.
    pub fn friction_law(&self) -> Option<TipFrictionLaw> {
        self.friction.as_ref().map(|f| f.law)
    }

    /// Per tip: the tangential force `N f` \[N\] at `s` (zero for a detached tip, or without
    /// friction); the structure feels its negative.
    pub fn tangential_forces(&self, s: &State) -> Vec<[f64; 2]> {
        (0..self.tips.len())
            .map(|i| match &self.friction {
                Some(f) if self.attached[i] => {
                    let fv = f.value(i, s.u);
                    [self.group_size * fv.force[0], self.group_size * fv.force[1]]
                }
                _ => [0.0; 2],
            })
            .collect()
    }

    /// Number of attached tips that slipped in the last committed step (0 without friction).
    pub fn slipping_count(&self) -> usize {
        self.friction.as_ref().map_or(0, |f| {
            f.slipping
                .iter()
                .zip(&self.attached)
                .filter(|(&s, &a)| s && a)
                .count()
        })
    }

    /// A handle on the tip friction's record of its last commit (None without friction).
    pub fn friction_meter(&self) -> Option<TipFrictionMeter> {
        self.friction.as_ref().map(|f| f.meter.clone())
    }

    /// Work dissipated by the tips' slip over the committed steps \[J\] (0 without friction).
    pub fn friction_dissipated(&self) -> f64 {
        self.friction.as_ref().map_or(0.0, |f| f.dissipated)
    }

    /// The same law with the jump-off evaluated at `rate` ([`JumpOffRate`]).
    pub fn with_jump_off_rate(mut self, rate: JumpOffRate) -> Self {
        self.jump_rate = rate;
        self
    }

    /// The jump-off rate in use.
    pub fn jump_off_rate(&self) -> JumpOffRate {
        self.jump_rate
    }

    /// The law of tip `i` (its own attached state not checked) at `s`.
    fn tip_value(&self, i: usize, s: &State) -> LawValue {
        let t = &self.tips[i];
        let (u, v) = (s.u[t.normal_dof] - t.u0, s.v[t.normal_dof]);
        match self.jump_rate {
            JumpOffRate::Current => self.law.eval(u, v),
            JumpOffRate::Committed => {
                let uj = self.law.u_jump(self.committed_rate[i]).0;
                self.law.eval_with_jump_at(u, v, uj)
            }
            JumpOffRate::Located => self.law.eval_with_jump_at(u, v, f64::INFINITY),
        }
    }

    /// Would tip `i` let go if `s` were committed? (Attached, and at or beyond its jump-off: the
    /// one the step was solved with, or for [`JumpOffRate::Located`] the one at the rate of `s`.)
    fn releases(&self, i: usize, s: &State) -> bool {
        if !self.attached[i] {
            return false;
        }
        let t = &self.tips[i];
        let u = s.u[t.normal_dof] - t.u0;
        let u_jump = match self.jump_rate {
            JumpOffRate::Located => self.law.u_jump(s.v[t.normal_dof]).0,
            _ => self.tip_value(i, s).u_jump,
        };
        u >= u_jump
    }

    /// The tips.
    pub fn tips(&self) -> &[TipNode] {
        &self.tips
    }

    /// The law of one spatula.
    pub fn law(&self) -> &SpatulaLaw {
        &self.law
    }

    /// Spatulae per tip N.
    pub fn group_size(&self) -> f64 {
        self.group_size
    }

    /// Per tip: still attached?
    pub fn attached(&self) -> &[bool] {
        &self.attached
    }

    /// Number of attached tips.
    pub fn attached_count(&self) -> usize {
        self.attached.iter().filter(|&&a| a).count()
    }

    /// Per tip: the time of the committed state at which it detached \[s\].
    pub fn detached_at(&self) -> &[Option<f64>] {
        &self.detached_at
    }

    /// The adhesion force magnitude `N P` \[N\] of every tip at `s` (0 for a detached tip); the force
    /// on the structure is `-N P n_s`.
    pub fn tip_forces(&self, s: &State) -> Vec<f64> {
        self.tips
            .iter()
            .zip(&self.attached)
            .enumerate()
            .map(|(i, (_, &a))| {
                if a {
                    self.group_size * self.tip_value(i, s).p
                } else {
                    0.0
                }
            })
            .collect()
    }
}

impl Effect for SpatulaTipLaw {
    fn name(&self) -> &str {
        "spatula_tip_law"
    }

    fn connectivity(&self, groups: &mut Vec<Vec<usize>>) {
        groups.extend(self.tips.iter().map(|t| vec![t.normal_dof]));
        if let Some(f) = &self.friction {
            groups.extend(f.dofs.iter().cloned());
        }
    }

    fn assemble(&self, s: &State, r: &mut [f64], mut k: Option<&mut MatrixSink>) -> Result<()> {
        for (i, (t, &a)) in self.tips.iter().zip(&self.attached).enumerate() {
            if !a {
                continue;
            }
            let d = t.normal_dof;
            let lv = self.tip_value(i, s);
            r[d] += self.group_size * lv.p;
            if let Some(k) = k.as_deref_mut() {
                k.add(d, d, self.group_size * (lv.dp_du + s.c_v * lv.dp_dv));
            }
            if let Some(f) = &self.friction {
                let fv = f.value(i, s.u);
                let dofs = &f.dofs[i];
                for (c, &g) in dofs.iter().enumerate() {
                    r[g] += self.group_size * fv.force[c];
                    if let Some(k) = k.as_deref_mut() {
                        for (e, &h) in dofs.iter().enumerate() {
                            k.add(g, h, self.group_size * fv.tangent[c][e]);
                        }
                    }
                }
            }
        }
        Ok(())
    }

    fn dissipation_power(&self, s: &State) -> f64 {
        let normal: f64 = self
            .tips
            .iter()
            .zip(self.tip_forces(s))
            .map(|(t, f)| f * s.v[t.normal_dof])
            .sum();
        let tangential: f64 = match &self.friction {
            Some(f) => self
                .tangential_forces(s)
                .iter()
                .zip(&f.dofs)
                .map(|(force, dofs)| {
                    dofs.iter()
                        .enumerate()
                        .map(|(c, &g)| force[c] * s.v[g])
                        .sum::<f64>()
                })
                .sum(),
            None => 0.0,
        };
        normal + tangential
    }

    fn commit(&mut self, s: &State) {
        if let Some(f) = self.friction.as_mut() {
            for i in 0..self.tips.len() {
                if !self.attached[i] {
                    continue;
                }
                let fv = f.value(i, s.u);
                let da = [
                    fv.anchor[0] - f.anchors[i][0],
                    fv.anchor[1] - f.anchors[i][1],
                ];
                f.dissipated += self.group_size * (fv.force[0] * da[0] + fv.force[1] * da[1]);
                f.anchors[i] = fv.anchor;
                f.slipping[i] = fv.slipping;
            }
            let slipping = (0..self.tips.len())
                .filter(|&i| self.attached[i] && f.slipping[i])
                .count();
            let old = f.meter.read();
            f.meter.write(TipFrictionRecord {
                slipping,
                dissipated: f.dissipated,
                commits: old.commits + 1,
            });
        }
        for i in 0..self.tips.len() {
            if self.releases(i, s) {
                self.attached[i] = false;
                self.detached_at[i] = Some(s.time);
            }
            self.committed_rate[i] = s.v[self.tips[i].normal_dof];
        }
    }

    fn pending_events(&self, s: &State) -> usize {
        (0..self.tips.len())
            .filter(|&i| self.releases(i, s))
            .count()
    }

    fn status(&self) -> Option<String> {
        let sliding = match &self.friction {
            Some(f) => format!(
                ", {} slipping; slip dissipated {:.4e} J",
                self.slipping_count(),
                f.dissipated
            ),
            None => String::new(),
        };
        Some(format!(
            "{} of {} tips attached{sliding}",
            self.attached_count(),
            self.tips.len()
        ))
    }

    fn active_count(&self) -> Option<usize> {
        Some(self.attached_count())
    }
}
