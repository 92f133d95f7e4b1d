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
    /// Identity of the pattern for [`BlockPositions`]: unique per [`Pattern::from_groups`] call
    /// (a clone keeps it, having the same entries).
    id: u64,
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
        static NEXT_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        Pattern {
            n,
            col_ptr,
            row_idx,
            id: NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
        }
    }

    /// Positions in the value array of the dense block at `dofs`, row-major (`dofs.len()` squared
    /// entries, entry `(a, b)` at `a * m + b`). Panics if an entry is not in the pattern.
    pub fn block_positions(&self, dofs: &[usize]) -> Vec<usize> {
        let m = dofs.len();
        let mut pos = vec![0; m * m];
        for (b, &j) in dofs.iter().enumerate() {
            for (a, &i) in dofs.iter().enumerate() {
                pos[a * m + b] = self
                    .position(i, j)
                    .unwrap_or_else(|| panic!("entry ({i}, {j}) is not in the sparsity pattern"));
            }
        }
        pos
    }

    /// System size.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    /// A number unique to this pattern in the process (caches of value positions check it).
    pub fn id(&self) -> u64 {
        self.id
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

    /// The values of the transpose `A^T` on this (structurally symmetric) pattern, for values
    /// `vals` of `A`: entry `(i, j)` of the result is `A_ji`.
    pub fn transpose_values(&self, vals: &[f64]) -> Vec<f64> {
        let mut t = vec![0.0; vals.len()];
        for j in 0..self.n {
            for k in self.col_ptr[j]..self.col_ptr[j + 1] {
                let i = self.row_idx[k];
                let kt = self
                    .position(j, i)
                    .expect("the pattern is structurally symmetric");
                t[kt] = vals[k];
            }
        }
        t
    }

    /// Add `A x` to `y`, given the values `vals_t` of `A^T` on this pattern
    /// ([`Self::transpose_values`]): each `y_i` is one dot product over column `i` of `A^T`, a
    /// gather instead of the scatter of [`Self::mul_vec`].
    pub fn add_mul_vec_transposed(&self, vals_t: &[f64], x: &[f64], y: &mut [f64]) {
        for (i, yi) in y.iter_mut().enumerate().take(self.n) {
            *yi += self.column_dot(i, vals_t, x);
        }
    }

    /// [`Pattern::add_mul_vec_transposed`] on the rows where `rows` is true only (the same
    /// values to the bit there; the other rows untouched).
    pub fn add_mul_vec_transposed_rows(
        &self,
        vals_t: &[f64],
        x: &[f64],
        y: &mut [f64],
        rows: &[bool],
    ) {
        for (i, yi) in y.iter_mut().enumerate().take(self.n) {
            if rows[i] {
                *yi += self.column_dot(i, vals_t, x);
            }
        }
    }

    /// The dot product of column `i` of the values `vals` with `x`.
    fn column_dot(&self, i: usize, vals: &[f64], x: &[f64]) -> f64 {
        let (a, b) = (self.col_ptr[i], self.col_ptr[i + 1]);
        vals[a..b]
            .iter()
            .zip(&self.row_idx[a..b])
            .map(|(v, &j)| v * x[j])
            .sum()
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

/// The value positions of an effect's element blocks on the pattern it is assembled into,
/// computed on the first assembly and reused, so that scattering a block is one indexed addition
/// per entry ([`MatrixSink::add_block_at`]) instead of a merge with the pattern's columns.
///
/// The cache belongs to one pattern and one list of blocks: assembled into a sink of another
/// pattern (an effect moved to a second model), [`Self::get`] returns `None`, and a block whose
/// dofs differ from the cached ones (elements edited after the first assembly) has no cached
/// positions ([`CachedBlocks::positions`]); the caller then scatters by [`MatrixSink::add_block`].
/// A clone starts empty.
#[derive(Debug, Default)]
pub struct BlockPositions {
    /// The pattern's id and, per block, its dofs and their value positions.
    cache: std::sync::OnceLock<(u64, Vec<CachedBlock>)>,
}

/// One block of a [`BlockPositions`] cache: its dofs and their value positions (row-major).
type CachedBlock = (Vec<usize>, Vec<usize>);

impl Clone for BlockPositions {
    fn clone(&self) -> Self {
        BlockPositions::default()
    }
}

impl BlockPositions {
    /// The cached blocks on `sink`'s pattern, `blocks()` listing each block's dofs (called once,
    /// on first use); `None` if the cache was filled for another pattern.
    pub fn get<'a, I>(
        &'a self,
        sink: &MatrixSink,
        blocks: impl FnOnce() -> I,
    ) -> Option<CachedBlocks<'a>>
    where
        I: IntoIterator<Item = Vec<usize>>,
    {
        let (id, blocks) = self.cache.get_or_init(|| {
            let p = sink.pattern;
            let b = blocks()
                .into_iter()
                .map(|d| {
                    let pos = p.block_positions(&d);
                    (d, pos)
                })
                .collect();
            (p.id, b)
        });
        (*id == sink.pattern.id).then_some(CachedBlocks(blocks))
    }
}

/// The blocks of a [`BlockPositions`] cache on the sink's pattern.
#[derive(Debug, Clone, Copy)]
pub struct CachedBlocks<'a>(&'a [CachedBlock]);

impl<'a> CachedBlocks<'a> {
    /// The value positions of block `i` if its dofs are still `dofs`.
    #[inline]
    pub fn positions(&self, i: usize, dofs: &[usize]) -> Option<&'a [usize]> {
        self.0
            .get(i)
            .filter(|(d, _)| d.as_slice() == dofs)
            .map(|(_, p)| p.as_slice())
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

    /// Add `scale * v` at value position `k` of the pattern ([`Pattern::position`]): the same
    /// single `+=` as [`Self::add`] at that entry, without its search.
    #[inline]
    pub fn add_at(&mut self, k: usize, v: f64) {
        self.values[k] += self.scale * v;
    }

    /// The identity of the sink's pattern ([`Pattern::id`]).
    pub fn pattern_id(&self) -> u64 {
        self.pattern.id
    }

    /// Add a dense element block `ke` (row-major) at value positions `positions` from
    /// [`BlockPositions`] (or [`Pattern::block_positions`] of this sink's pattern). Every entry
    /// receives the same single `+= scale * v` as in [`Self::add_block`], so the two give the same
    /// result to the bit.
    #[inline]
    pub fn add_block_at(&mut self, positions: &[usize], ke: &[f64]) {
        debug_assert_eq!(positions.len(), ke.len());
        for (&k, &v) in positions.iter().zip(ke) {
            if v != 0.0 {
                self.values[k] += self.scale * v;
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A small pattern of three overlapping blocks and blocks of awkward values.
    fn setup() -> (Pattern, Vec<Vec<usize>>, Vec<Vec<f64>>) {
        let blocks = vec![vec![0, 1, 2], vec![2, 5, 3], vec![7, 3, 6]];
        let p = Pattern::from_groups(8, blocks.iter().map(Vec::as_slice));
        let ke = (0..3)
            .map(|b| {
                (0..9)
                    .map(|k| ((b * 9 + k) as f64 * 0.37).sin() / 3.0)
                    .collect()
            })
            .collect();
        (p, blocks, ke)
    }

    #[test]
    fn cached_positions_scatter_as_the_merge_to_the_bit() {
        let (p, blocks, ke) = setup();
        let (mut a, mut b) = (vec![0.0; p.nnz()], vec![0.0; p.nnz()]);
        let cache = BlockPositions::default();
        for _ in 0..2 {
            let mut sa = MatrixSink::new(&p, &mut a, 0.7);
            for (d, k) in blocks.iter().zip(&ke) {
                sa.add_block(d, k);
            }
            let mut sb = MatrixSink::new(&p, &mut b, 0.7);
            let cached = cache.get(&sb, || blocks.clone()).expect("same pattern");
            for (i, (d, k)) in blocks.iter().zip(&ke).enumerate() {
                sb.add_block_at(cached.positions(i, d).expect("same dofs"), k);
            }
        }
        assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
        assert!(a.iter().any(|&x| x != 0.0));
    }

    #[test]
    fn cache_refuses_another_pattern_and_edited_blocks() {
        let (p, blocks, _) = setup();
        let q = Pattern::from_groups(8, blocks.iter().map(Vec::as_slice));
        let cache = BlockPositions::default();
        let mut a = vec![0.0; p.nnz()];
        let mut b = vec![0.0; q.nnz()];
        let cached = cache
            .get(&MatrixSink::new(&p, &mut a, 1.0), || blocks.clone())
            .expect("first pattern fills the cache");
        assert!(cached.positions(1, &[2, 5, 4]).is_none(), "edited dofs");
        assert!(
            cached.positions(3, &[0, 1, 2]).is_none(),
            "a block beyond the list"
        );
        assert!(cache
            .get(&MatrixSink::new(&q, &mut b, 1.0), || blocks.clone())
            .is_none());
        // A clone starts empty, so it serves the other pattern.
        assert!(cache
            .clone()
            .get(&MatrixSink::new(&q, &mut b, 1.0), || blocks.clone())
            .is_some());
    }

    #[test]
    fn transposed_product_is_the_product() {
        let (p, blocks, ke) = setup();
        let mut vals = vec![0.0; p.nnz()];
        let mut s = MatrixSink::new(&p, &mut vals, 1.0);
        for (d, k) in blocks.iter().zip(&ke) {
            s.add_block(d, k);
        }
        let x: Vec<f64> = (0..8).map(|i| (i as f64 * 1.3).cos()).collect();
        let mut want = vec![0.0; 8];
        p.mul_vec(&vals, &x, &mut want);
        let t = p.transpose_values(&vals);
        let mut got = vec![1.0; 8];
        p.add_mul_vec_transposed(&t, &x, &mut got);
        for (g, w) in got.iter().zip(&want) {
            assert!((g - 1.0 - w).abs() < 1e-15, "{g} vs 1 + {w}");
        }
        // The transpose of the transpose is the matrix.
        assert_eq!(p.transpose_values(&t), vals);
    }
}
