//! Sparse linear solves on the model's fixed pattern with faer's LU, the symbolic factorisation
//! computed once and reused for every numeric factorisation.
//!
//! Constrained dofs are eliminated by replacing their rows and columns with those of the identity
//! (the increments of constrained dofs are zero in every Newton iteration: the prescribed values are
//! imposed before the iteration starts). This keeps the pattern fixed.

use crate::model::Pattern;
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::MatMut;

/// Reusable sparse LU solver for one pattern and one set of constrained dofs.
#[derive(Debug)]
pub struct LinearSolver {
    symbolic_matrix: SymbolicSparseColMat<usize>,
    symbolic_lu: SymbolicLu<usize>,
    /// Per stored entry: does it survive the elimination of constrained rows/columns?
    keep: Vec<bool>,
    /// Stored positions of the diagonal entries of constrained dofs.
    constrained_diag: Vec<usize>,
    constrained: Vec<bool>,
    work: Vec<f64>,
    /// Number of numeric factorisations done (for statistics).
    pub factorizations: usize,
}

impl LinearSolver {
    /// Analyse the pattern once.
    pub fn new(pattern: &Pattern, constrained: &[bool]) -> Result<Self, String> {
        let symbolic_matrix = pattern.to_faer();
        let symbolic_lu =
            SymbolicLu::try_new(symbolic_matrix.as_ref()).map_err(|e| format!("{e:?}"))?;
        let (cp, ri) = (pattern.col_ptr(), pattern.row_idx());
        let mut keep = vec![true; pattern.nnz()];
        let mut constrained_diag = Vec::new();
        for j in 0..pattern.n() {
            for k in cp[j]..cp[j + 1] {
                let i = ri[k];
                if constrained[i] || constrained[j] {
                    keep[k] = false;
                    if i == j {
                        constrained_diag.push(k);
                    }
                }
            }
        }
        Ok(LinearSolver {
            symbolic_matrix,
            symbolic_lu,
            keep,
            constrained_diag,
            constrained: constrained.to_vec(),
            work: vec![0.0; pattern.nnz()],
            factorizations: 0,
        })
    }

    /// Solve `K x = b` on the free dofs (constrained components of `b` are set to zero, so are those
    /// of `x`). `b` is overwritten with `x`. `kvals` are the tangent values on the pattern.
    pub fn solve(&mut self, kvals: &[f64], b: &mut [f64]) -> Result<(), String> {
        for (k, (&v, &keep)) in kvals.iter().zip(&self.keep).enumerate() {
            self.work[k] = if keep { v } else { 0.0 };
        }
        // Scale the identity rows to the matrix's magnitude to keep pivots balanced.
        let scale = kvals
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()))
            .max(f64::MIN_POSITIVE);
        for &k in &self.constrained_diag {
            self.work[k] = scale;
        }
        for (bi, &c) in b.iter_mut().zip(&self.constrained) {
            if c {
                *bi = 0.0;
            }
        }
        let mat = SparseColMatRef::new(self.symbolic_matrix.as_ref(), &self.work);
        let lu = Lu::try_new_with_symbolic(self.symbolic_lu.clone(), mat)
            .map_err(|e| format!("{e:?}"))?;
        self.factorizations += 1;
        let n = b.len();
        lu.solve_in_place(MatMut::from_column_major_slice_mut(b, n, 1));
        if b.iter().any(|x| !x.is_finite()) {
            return Err("solution is not finite (singular tangent)".into());
        }
        Ok(())
    }
}
