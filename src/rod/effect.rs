//! The elastic rod as a model [`Effect`]: the sum of its elements' internal forces
//! `f_int = sum_e f_e(u_e)`, their consistent tangents, strain energies and consistent masses
//! (formulation in [`super::element`]).

use super::element::{RodElement, MAX_DOFS};
use crate::model::{BlockPositions, Effect, EnergyKind, MatrixSink, State};
use crate::Result;

/// A set of geometrically exact rod elements acting as one elastic effect.
#[derive(Debug, Clone)]
pub struct ElasticRod {
    /// The elements.
    pub elements: Vec<RodElement>,
    /// Where each element's tangent block goes in the model's tangent values.
    positions: BlockPositions,
}

impl ElasticRod {
    /// An elastic rod from its elements.
    pub fn new(elements: Vec<RodElement>) -> Self {
        ElasticRod {
            elements,
            positions: BlockPositions::default(),
        }
    }

    /// Total strain energy at the global displacements `u` \[J\].
    pub fn strain_energy(&self, u: &[f64]) -> f64 {
        let mut ue = [0.0; MAX_DOFS];
        let mut fe = [0.0; MAX_DOFS];
        self.elements
            .iter()
            .map(|e| {
                e.gather(u, &mut ue);
                e.internal_force(&ue, &mut fe, None)
            })
            .sum()
    }
}

impl Effect for ElasticRod {
    fn name(&self) -> &str {
        "elastic_rod"
    }

    fn connectivity(&self, groups: &mut Vec<Vec<usize>>) {
        groups.extend(self.elements.iter().map(|e| e.dofs().to_vec()));
    }

    fn assemble(&self, s: &State, r: &mut [f64], mut k: Option<&mut MatrixSink>) -> Result<()> {
        let mut ue = [0.0; MAX_DOFS];
        let mut fe = [0.0; MAX_DOFS];
        let mut ke = [0.0; MAX_DOFS * MAX_DOFS];
        let positions = k.as_deref().and_then(|sink| {
            self.positions
                .get(sink, || self.elements.iter().map(|e| e.dofs().to_vec()))
        });
        for (i, e) in self.elements.iter().enumerate() {
            let nd = e.n_dofs();
            e.gather(s.u, &mut ue);
            match k.as_deref_mut() {
                Some(sink) => {
                    e.internal_force(&ue[..nd], &mut fe[..nd], Some(&mut ke[..nd * nd]));
                    match positions.and_then(|p| p.positions(i, e.dofs())) {
                        Some(p) => sink.add_block_at(p, &ke[..nd * nd]),
                        None => sink.add_block(e.dofs(), &ke[..nd * nd]),
                    }
                }
                None => {
                    e.internal_force(&ue[..nd], &mut fe[..nd], None);
                }
            }
            for (a, &d) in e.dofs().iter().enumerate() {
                r[d] += fe[a];
            }
        }
        Ok(())
    }

    fn assemble_rows(&self, s: &State, rows: &[bool], r: &mut [f64]) -> Result<()> {
        let mut ue = [0.0; MAX_DOFS];
        let mut fe = [0.0; MAX_DOFS];
        for e in &self.elements {
            if !e.dofs().iter().any(|&d| rows[d]) {
                continue;
            }
            let nd = e.n_dofs();
            e.gather(s.u, &mut ue);
            e.internal_force(&ue[..nd], &mut fe[..nd], None);
            for (a, &d) in e.dofs().iter().enumerate() {
                r[d] += fe[a];
            }
        }
        Ok(())
    }

    fn energy(&self, s: &State) -> Option<(EnergyKind, f64)> {
        Some((EnergyKind::Strain, self.strain_energy(s.u)))
    }

    fn add_mass(&self, m: &mut MatrixSink) -> bool {
        let mut me = [0.0; MAX_DOFS * MAX_DOFS];
        for e in &self.elements {
            let nd = e.n_dofs();
            e.mass(&mut me[..nd * nd]);
            m.add_block(e.dofs(), &me[..nd * nd]);
        }
        !self.elements.is_empty()
    }

    fn is_elastic(&self) -> bool {
        true
    }

    fn active_count(&self) -> Option<usize> {
        Some(self.elements.len())
    }
}
