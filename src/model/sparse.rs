//! The global sparsity pattern and the sink that effects assemble their tangents into.
//!
//! The pattern is built once from the dof groups (element connectivities) of every effect in the
//! model, in compressed sparse column form with sorted row indices. It never changes during a run,
//! so the symbolic factorisation of the tangent is computed once and reused for every Newton
//! iteration and step (see [`crate::solve::linear`]).

use faer::sparse::SymbolicSparseColMat;

/// Fixed sparsity pattern of an `n x n` system (CSC, sorted rows, structurally symmetric).
#[derive(Debug, Clone)]
pub struct Pattern {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
}

impl Pattern {
    /// Pattern of an `n x n` matrix coupling every dof within each group, plus the full diagonal.
    pub fn from_groups<'a>(n: usize, groups: impl IntoIterator<Item = &'a [usize]>) -> Self {
        let mut cols: Vec<Vec<usize>> = (0..n).map(|i| vec![i]).collect();
        for g in groups {
            for &j in g {
                assert!(j < n, "dof {j} outside the system of {n} dofs");
                cols[j].extend_from_slice(g);
            }
        }
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::new();
        col_ptr.push(0);
        for mut c in cols {
            c.sort_unstable();
            c.dedup();
            row_idx.extend_from_slice(&c);
            col_ptr.push(row_idx.len());
        }
        Pattern {
            n,
            col_ptr,
            row_idx,
        }
    }

    /// System size.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    /// Position of entry `(i, j)` in the value array, if it is in the pattern.
    #[inline]
    pub fn position(&self, i: usize, j: usize) -> Option<usize> {
        let (a, b) = (self.col_ptr[j], self.col_ptr[j + 1]);
        self.row_idx[a..b].binary_search(&i).ok().map(|k| a + k)
    }

    /// Column pointers (length n + 1).
    pub fn col_ptr(&self) -> &[usize] {
        &self.col_ptr
    }

    /// Row indices of the stored entries, column by column.
    pub fn row_idx(&self) -> &[usize] {
        &self.row_idx
    }

    /// The pattern as a faer symbolic matrix.
    pub fn to_faer(&self) -> SymbolicSparseColMat<usize> {
        SymbolicSparseColMat::new_checked(
            self.n,
            self.n,
            self.col_ptr.clone(),
            None,
            self.row_idx.clone(),
        )
    }

    /// Matrix-vector product `y = A x` for values `vals` on this pattern.
    pub fn mul_vec(&self, vals: &[f64], x: &[f64], y: &mut [f64]) {
        y.iter_mut().for_each(|v| *v = 0.0);
        for j in 0..self.n {
            let xj = x[j];
            if xj == 0.0 {
                continue;
            }
            for k in self.col_ptr[j]..self.col_ptr[j + 1] {
                y[self.row_idx[k]] += vals[k] * xj;
            }
        }
    }

    /// Quadratic form `x^T A x` for values `vals` on this pattern.
    pub fn quadratic_form(&self, vals: &[f64], x: &[f64]) -> f64 {
        let mut s = 0.0;
        for j in 0..self.n {
            for k in self.col_ptr[j]..self.col_ptr[j + 1] {
                s += x[self.row_idx[k]] * vals[k] * x[j];
            }
        }
        s
    }

    /// Dense copy (row-major `n x n`) of values on this pattern; for small systems and tests.
    pub fn to_dense(&self, vals: &[f64]) -> Vec<f64> {
        let mut d = vec![0.0; self.n * self.n];
        for j in 0..self.n {
            for k in self.col_ptr[j]..self.col_ptr[j + 1] {
                d[self.row_idx[k] * self.n + j] += vals[k];
            }
        }
        d
    }
}

/// Largest element block assembled by the merge in [`MatrixSink::add_block`].
const MAX_MERGED_BLOCK: usize = 64;

/// Where effects add their tangent (or mass) entries: values on a fixed [`Pattern`], scaled by a
/// factor set by the caller (e.g. the Newmark coefficient `1/(beta dt^2)` for the mass).
pub struct MatrixSink<'a> {
    pattern: &'a Pattern,
    values: &'a mut [f64],
    scale: f64,
}

impl<'a> MatrixSink<'a> {
    /// A sink adding `scale *` entries into `values` (length `pattern.nnz()`).
    pub fn new(pattern: &'a Pattern, values: &'a mut [f64], scale: f64) -> Self {
        assert_eq!(values.len(), pattern.nnz());
        MatrixSink {
            pattern,
            values,
            scale,
        }
    }

    /// The factor applied to every entry added.
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// Add `scale * v` at `(i, j)`. Panics if the entry is not in the pattern: an effect must
    /// declare every coupling in its connectivity.
    #[inline]
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        match self.pattern.position(i, j) {
            Some(k) => self.values[k] += self.scale * v,
            None => panic!("entry ({i}, {j}) is not in the sparsity pattern: an effect's connectivity is incomplete"),
        }
    }

    /// Add a dense element block `ke` (row-major, `dofs.len()` squared) at the global `dofs`.
    ///
    /// The rows of each column are found by one merge of the sorted block dofs with the column's
    /// sorted row indices (no search per entry); every entry still receives exactly one
    /// `+= scale * v`, so the result is the same to the bit as entry-by-entry addition.
    #[inline]
    pub fn add_block(&mut self, dofs: &[usize], ke: &[f64]) {
        let m = dofs.len();
        debug_assert_eq!(ke.len(), m * m);
        if m > MAX_MERGED_BLOCK {
            return self.add_block_searched(dofs, ke);
        }
        // Local indices in increasing global dof (insertion sort: m is small).
        let mut order = [0usize; MAX_MERGED_BLOCK];
        for a in 0..m {
            let mut p = a;
            while p > 0 && dofs[order[p - 1]] > dofs[a] {
                order[p] = order[p - 1];
                p -= 1;
            }
            order[p] = a;
        }
        for (b, &j) in dofs.iter().enumerate() {
            let (c0, c1) = (self.pattern.col_ptr[j], self.pattern.col_ptr[j + 1]);
            let rows = &self.pattern.row_idx[c0..c1];
            let mut p = 0;
            for &a in &order[..m] {
                let i = dofs[a];
                while p < rows.len() && rows[p] < i {
                    p += 1;
                }
                if p == rows.len() || rows[p] != i {
                    panic!("entry ({i}, {j}) is not in the sparsity pattern");
                }
                let v = ke[a * m + b];
                if v != 0.0 {
                    self.values[c0 + p] += self.scale * v;
                }
            }
        }
    }

    /// [`Self::add_block`] by a binary search per entry (blocks larger than the merge buffer).
    fn add_block_searched(&mut self, dofs: &[usize], ke: &[f64]) {
        let m = dofs.len();
        for (b, &j) in dofs.iter().enumerate() {
            let (c0, c1) = (self.pattern.col_ptr[j], self.pattern.col_ptr[j + 1]);
            let rows = &self.pattern.row_idx[c0..c1];
            for (a, &i) in dofs.iter().enumerate() {
                let v = ke[a * m + b];
                if v != 0.0 {
                    let k = rows.binary_search(&i).unwrap_or_else(|_| {
                        panic!("entry ({i}, {j}) is not in the sparsity pattern")
                    });
                    self.values[c0 + k] += self.scale * v;
                }
            }
        }
    }

    /// Add `factor * vals`, values stored on `pattern`. When `pattern` is this sink's own pattern
    /// (the model's matrices: mass, damping) the values are added position by position, without
    /// a search; otherwise entry by entry through [`Self::add`]. Either way each entry receives
    /// `+= scale * (factor * v)`.
    pub fn add_pattern_values(&mut self, pattern: &Pattern, vals: &[f64], factor: f64) {
        debug_assert_eq!(vals.len(), pattern.nnz());
        if std::ptr::eq(pattern, self.pattern) {
            for (x, &v) in self.values.iter_mut().zip(vals) {
                *x += self.scale * (factor * v);
            }
        } else {
            let (cp, ri) = (pattern.col_ptr(), pattern.row_idx());
            for j in 0..pattern.n() {
                for kk in cp[j]..cp[j + 1] {
                    self.add(ri[kk], j, factor * vals[kk]);
                }
            }
        }
    }
}
