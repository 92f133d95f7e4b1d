//! Sparse linear solves on the model's fixed pattern, analysed once and reused for every numeric
//! factorisation.
//!
//! Two backends, chosen from the pattern when the solver is built ([`LinearBackend::Auto`]):
//!
//! - **Banded LU with threshold partial pivoting** (LAPACK's `gbtf2`/`gbtrs` algorithm) when the
//!   pattern has a small bandwidth in its own numbering or after a reverse Cuthill-McKee
//!   renumbering: a rod chain (the spatula: nodes numbered along the segments) has half-bandwidth
//!   `3 (order + 1) - 1`, and the band factorisation costs `O(n kl (kl + ku))` with no symbolic
//!   overhead, several times less than a general sparse LU on such small systems (profiled with
//!   faer's sparse LU, the numeric factorisation took 42 % of a spatula pull-off).
//!
//!   **Equilibration and threshold pivoting.** A rod's rows mix forces per metre with moments per
//!   radian, 1e-8 to 1e-9 apart for the spatula, so plain partial pivoting compared units, not
//!   sizes: it swapped rows in 87 % of the columns of the spatula's tangents, and every swap widens
//!   U from `ku` to up to `kl + ku` super-diagonals. The backend factors `D K D` with
//!   `D = diag(|K_ii|^(-1/2))` instead (`K x = b` as `(D K D) y = D b`, `x = D y`), and keeps the
//!   diagonal pivot unless it is more than `1 / PIVOT_THRESHOLD = 10` times smaller than the
//!   column's largest entry (the threshold rule of sparse direct solvers; element growth stays
//!   bounded by `1 + 1 / PIVOT_THRESHOLD` per step). Measured on the spatula pull-offs (counted
//!   every 2000 factorisations): no swap in the first 2000 factorisations at 0.1 m/s, 678 swaps
//!   in the first 6000 at 0.01 m/s (2.6 million columns), against 87 % before; the back
//!   substitution then runs over the U's own bandwidth (`gbtf2` returns it). Newton needs the
//!   same iterations as before (2438 against 2434 at 0.1 m/s, 6172 against 6190 at 0.01 m/s:
//!   the iterates differ by round-off), and the test
//!   `equilibrated_band_solves_badly_scaled_rod_units_without_swaps` checks a matrix in rod units
//!   (no swap, the solution to 1e-12; without the equilibration, 95 swaps).
//! - **faer's sparse LU** (symbolic factorisation computed once) otherwise, e.g. for the branched
//!   seta tree, whose band after renumbering is wide while its elimination tree has no fill.
//!
//! Constrained dofs are eliminated by replacing their rows and columns with those of the identity
//! (the increments of constrained dofs are zero in every Newton iteration: the prescribed values are
//! imposed before the iteration starts). This keeps the pattern fixed.
//!
//! **Bit-identical across thread counts.** faer's high-level solvers (`Lu::try_new_with_symbolic`,
//! `solve_in_place`, dense `llt` and `self_adjoint_eigen`) take their parallelism from faer's
//! global setting, by default rayon with as many threads as rayon's pool (`RAYON_NUM_THREADS`), so
//! the last bits of a factorisation or eigensolve, and so of a whole pull-off, depended on the
//! thread count (53 of 56 output files of the spatula scene differed between 1 and 2 threads).
//! The library calls faer's lower-level kernels instead, with the fixed parallelism
//! `fixed_par`: the same degree whatever the pool (and a library never reads or changes a
//! process-wide setting). Callers parallelise across independent runs instead (the figure sweeps).

use crate::model::Pattern;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::sparse::linalg::lu::{factorize_symbolic_lu, LuSymbolicParams, NumericLu, SymbolicLu};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Conj, MatMut, Par};

/// The backend of [`LinearSolver::new`] (every Newton solve of the library): `Auto`, so rod
/// chains (the spatula, the scenes' rods) get the banded LU and branched trees (the seta) faer's
/// sparse LU. The banded LU solves the same systems to round-off (test
/// `banded_matches_sparse_on_chain_and_tree`); its different rounding moves step and Newton counts
/// by a few (a borderline convergence test), which is why the figure snapshots hold physics, not
/// work counts. The measured speed-up is in `figures/accuracy/benchmarks.md`.
pub const DEFAULT_BACKEND: LinearBackend = LinearBackend::Auto;

/// The parallelism the library gives faer's kernels: a fixed degree of two, so that results do
/// not depend on the thread count (module docs). faer splits its blocked kernels by the degree, not
/// by the threads that happen to run them, so any pool (one thread included) gives the same bits.
/// Two, not one: the committed figure data and work counts were computed with faer's default on a
/// 2-core machine, which resolved to a degree of two.
pub(crate) fn fixed_par() -> Par {
    Par::rayon(2)
}

/// The parallelism of the sparse LU: [`fixed_par`] for faer's own choice of factorisation (the
/// committed figures were computed with it), sequential for the forced supernodal one, whose
/// dense kernels on supernodes of a few dozen columns lost more to handing work between two
/// threads than they gained (a fifth of the 3-D seta's pull-off went to the scheduler). Either
/// is a fixed degree, so neither depends on the thread count.
fn sparse_par(supernodal: bool) -> Par {
    if supernodal {
        Par::Seq
    } else {
        fixed_par()
    }
}

/// Largest half-bandwidth for which [`LinearBackend::Auto`] picks the banded LU.
pub const MAX_AUTO_BANDWIDTH: usize = 32;

/// Which factorisation a [`LinearSolver`] uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinearBackend {
    /// Banded if the half-bandwidth (natural or RCM numbering) is at most [`MAX_AUTO_BANDWIDTH`],
    /// sparse otherwise.
    Auto,
    /// faer's sparse LU (faer picks its simplicial or supernodal factorisation by the estimated
    /// flop count; for the systems here it picks the simplicial one).
    Sparse,
    /// faer's sparse LU with the supernodal factorisation forced: dense kernels on the columns
    /// that share a structure, run sequentially. For models whose nodes carry six coupled dofs
    /// (the 3-D rods) the node blocks make supernodes of their own: the 3-D seta's pull-off went
    /// from 60.6 s with the simplicial factorisation to 32.9 s (0.54x; 41.1 s with faer's
    /// parallel supernodal kernels; `figures/accuracy/benchmarks.md`).
    Supernodal,
    /// Banded as [`LinearBackend::Auto`] where the band is narrow, else [`LinearBackend::Supernodal`]
    /// (the 3-D rods' choice): the pattern is analysed once, for the backend it ends with.
    AutoSupernodal,
    /// Banded LU with partial pivoting (in the better of the natural and the RCM numbering).
    Banded,
}

#[derive(Debug)]
enum Backend {
    Sparse {
        symbolic_matrix: SymbolicSparseColMat<usize>,
        symbolic_lu: SymbolicLu<usize>,
        supernodal: bool,
        /// The numeric factors and the scratch space, kept between solves (no allocation per
        /// factorisation once they have grown to size).
        numeric: Box<NumericLu<usize, f64>>,
        buffer: Scratch,
    },
    Banded(Band),
}

/// faer's scratch space for the sparse LU (a newtype for its `Debug`).
struct Scratch(MemBuffer);

impl std::fmt::Debug for Scratch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Scratch")
    }
}

/// A banded matrix in LAPACK's `gb` storage with room for the fill of partial pivoting: entry
/// `(i, j)` (renumbered) at `ab[j * ld + kl + ku + i - j]`, `ld = 2 kl + ku + 1`.
#[derive(Debug)]
struct Band {
    n: usize,
    kl: usize,
    ku: usize,
    /// New index of each original dof.
    perm: Vec<usize>,
    /// Per stored pattern entry: its position in `ab`.
    pos: Vec<usize>,
    /// Per stored pattern entry: its row and its column (original numbering).
    entry_rc: Vec<(usize, usize)>,
    /// Per dof: the stored position of its diagonal entry, if the pattern has one.
    diag: Vec<Option<usize>>,
    /// The symmetric scaling of the last factorisation, `d_i = |K_ii|^(-1/2)` (module docs).
    scale: Vec<f64>,
    ab: Vec<f64>,
    ipiv: Vec<usize>,
    /// The upper bandwidth of the last factorisation's U ([`gbtf2`]).
    uw: usize,
    /// The row swaps of the last factorisation.
    swaps: usize,
    rhs: Vec<f64>,
}

impl Band {
    fn new(pattern: &Pattern, perm: Vec<usize>, half_bandwidth: usize) -> Self {
        let n = pattern.n();
        let (kl, ku) = (half_bandwidth, half_bandwidth);
        let ld = 2 * kl + ku + 1;
        let (cp, ri) = (pattern.col_ptr(), pattern.row_idx());
        let mut pos = vec![0; pattern.nnz()];
        let mut entry_rc = vec![(0, 0); pattern.nnz()];
        let mut diag = vec![None; n];
        for j in 0..n {
            for k in cp[j]..cp[j + 1] {
                let (i, jj) = (perm[ri[k]], perm[j]);
                pos[k] = jj * ld + kl + ku + i - jj;
                entry_rc[k] = (ri[k], j);
                if ri[k] == j {
                    diag[j] = Some(k);
                }
            }
        }
        Band {
            n,
            kl,
            ku,
            perm,
            pos,
            entry_rc,
            diag,
            scale: vec![1.0; n],
            uw: kl + ku,
            swaps: 0,
            ab: vec![0.0; ld * n],
            ipiv: vec![0; n],
            rhs: vec![0.0; n],
        }
    }

    /// The band of `D K D` from the tangent values `kvals` (constraints already eliminated), with
    /// `D = diag(|K_ii|^(-1/2))` (1 where the diagonal is zero or missing): the equilibration of
    /// the module docs.
    fn load_scaled(&mut self, kvals: &[f64]) {
        for (d, k) in self.scale.iter_mut().zip(&self.diag) {
            let a = k.map_or(0.0, |k| kvals[k].abs());
            *d = if a > 0.0 && a.is_finite() {
                1.0 / a.sqrt()
            } else {
                1.0
            };
        }
        self.ab.iter_mut().for_each(|x| *x = 0.0);
        for ((&p, &(i, j)), &v) in self.pos.iter().zip(&self.entry_rc).zip(kvals) {
            self.ab[p] += self.scale[i] * v * self.scale[j];
        }
    }

    /// LU with threshold partial pivoting in place ([`gbtf2`]).
    fn factor(&mut self) -> Result<(), String> {
        (self.uw, self.swaps) = gbtf2(self.n, self.kl, self.ku, &mut self.ab, &mut self.ipiv)?;
        Ok(())
    }

    /// Solve with the factors (LAPACK `dgbtrs`, no transpose) on `self.rhs`.
    fn solve_factored(&mut self) {
        gbtrs(
            self.n,
            self.kl,
            self.ku,
            self.uw,
            &self.ab,
            &self.ipiv,
            &mut self.rhs,
        );
    }
}

/// A square band matrix in LAPACK's `gb` storage with room for the fill of partial pivoting:
/// entry `(i, j)` at `ab[j * ld + kl + ku + i - j]`, `ld = 2 kl + ku + 1` (LAPACK's `AB` with
/// `LDAB = 2 KL + KU + 1`, column-major). [`LinearSolver::band_matrix`] gives the banded backend's.
#[derive(Debug, Clone)]
pub struct BandMatrix {
    /// Order.
    pub n: usize,
    /// Sub-diagonals.
    pub kl: usize,
    /// Super-diagonals.
    pub ku: usize,
    /// The entries, `(2 kl + ku + 1) n` of them.
    pub ab: Vec<f64>,
    /// The equilibration `D` (renumbered, as `ab`): the matrix is `D K D`, and the backend solves
    /// `K x = b` as `(D K D) y = D b`, `x = D y`.
    pub scale: Vec<f64>,
}

impl BandMatrix {
    /// Leading dimension of [`BandMatrix::ab`].
    pub fn ld(&self) -> usize {
        2 * self.kl + self.ku + 1
    }

    /// Factor in place and solve `A x = b` (`b` overwritten with `x`) with the banded backend's
    /// own kernels (`dgbtf2`, `dgbtrs`); `ipiv` holds `n` pivot rows.
    pub fn factor_solve(&mut self, ipiv: &mut [usize], b: &mut [f64]) -> Result<(), String> {
        let (uw, _) = gbtf2(self.n, self.kl, self.ku, &mut self.ab, ipiv)?;
        gbtrs(self.n, self.kl, self.ku, uw, &self.ab, ipiv, b);
        Ok(())
    }
}

/// LU with threshold partial pivoting ([`PIVOT_THRESHOLD`]) in place of the `n`-by-`n` band
/// matrix `ab` (LAPACK `gb` storage with fill room, `ld = 2 kl + ku + 1`): LAPACK's `dgbtf2`, the
/// unblocked algorithm, which is also what LAPACK's `dgbtrf` runs for `ku <= 64` (its `ilaenv`
/// block size is 1 there), but for the threshold. Returns the upper bandwidth of U (`ku` plus the
/// swaps' fill) and the number of row swaps.
/// The threshold of [`gbtf2`]'s pivoting: the diagonal stays the pivot while it is at least this
/// fraction of the column's largest entry (module docs).
const PIVOT_THRESHOLD: f64 = 0.1;
fn gbtf2(
    n: usize,
    kl: usize,
    ku: usize,
    ab: &mut [f64],
    ipiv: &mut [usize],
) -> Result<(usize, usize), String> {
    let ld = 2 * kl + ku + 1;
    let kv = kl + ku;
    let mut ju = 0;
    // The upper bandwidth of U: ku plus the fill of the row swaps (at most kl more).
    let mut uw = ku;
    let mut swaps = 0;
    for j in 0..n {
        let km = kl.min(n - 1 - j);
        let col = j * ld + kv;
        let (mut jp, mut amax) = (0, ab[col].abs());
        for r in 1..=km {
            let a = ab[col + r].abs();
            if a > amax {
                amax = a;
                jp = r;
            }
        }
        // Threshold partial pivoting (module docs): keep the diagonal unless it is more than
        // 1 / PIVOT_THRESHOLD times smaller than the column's largest entry.
        if jp != 0 && ab[col].abs() >= PIVOT_THRESHOLD * amax {
            jp = 0;
        }
        ipiv[j] = j + jp;
        if amax == 0.0 || !amax.is_finite() {
            return Err(format!(
                "zero or non-finite pivot in column {j} of the banded LU (singular tangent)"
            ));
        }
        ju = ju.max((j + ku + jp).min(n - 1));
        uw = uw.max(ju - j);
        if jp != 0 {
            swaps += 1;
            for c in j..=ju {
                let a = c * ld + kv + j - c;
                ab.swap(a, a + jp);
            }
        }
        if km > 0 {
            let piv = ab[col];
            for x in &mut ab[col + 1..=col + km] {
                *x /= piv;
            }
            // Column c's entries below row j start (c - j)(ld - 1) >= km past column j's
            // multipliers, so the two slices never overlap: split them so that the update
            // loop runs without bounds checks (the same operations in the same order).
            for c in j + 1..=ju {
                let base = c * ld + kv + j - c;
                let (lo, hi) = ab.split_at_mut(base);
                let ujc = hi[0];
                if ujc != 0.0 {
                    let l = &lo[col + 1..=col + km];
                    for (x, &m) in hi[1..=km].iter_mut().zip(l) {
                        *x -= m * ujc;
                    }
                }
            }
        }
    }
    Ok((uw, swaps))
}

/// Solve with the factors of [`gbtf2`] on `b` (LAPACK `dgbtrs`, no transpose); `uw` is the upper
/// bandwidth of U that [`gbtf2`] returned (`kl + ku` at most: the entries above it are zero).
fn gbtrs(n: usize, kl: usize, ku: usize, uw: usize, ab: &[f64], ipiv: &[usize], b: &mut [f64]) {
    let ld = 2 * kl + ku + 1;
    let kv = kl + ku;
    for j in 0..n {
        let km = kl.min(n - 1 - j);
        let l = ipiv[j];
        if l != j {
            b.swap(l, j);
        }
        let bj = b[j];
        if bj != 0.0 {
            let col = j * ld + kv;
            for (x, &m) in b[j + 1..=j + km].iter_mut().zip(&ab[col + 1..=col + km]) {
                *x -= m * bj;
            }
        }
    }
    for j in (0..n).rev() {
        let col = j * ld + kv;
        b[j] /= ab[col];
        let bj = b[j];
        if bj != 0.0 {
            let i0 = j.saturating_sub(uw);
            for (x, &u) in b[i0..j].iter_mut().zip(&ab[col + i0 - j..col]) {
                *x -= u * bj;
            }
        }
    }
}

/// Half-bandwidth of `pattern` under the renumbering `perm` (new index of each dof).
fn bandwidth(pattern: &Pattern, perm: &[usize]) -> usize {
    let (cp, ri) = (pattern.col_ptr(), pattern.row_idx());
    let mut b = 0;
    for j in 0..pattern.n() {
        for &i in &ri[cp[j]..cp[j + 1]] {
            b = b.max(perm[i].abs_diff(perm[j]));
        }
    }
    b
}

/// Reverse Cuthill-McKee renumbering of the (structurally symmetric) pattern's graph: the new
/// index of each dof. Each connected component starts from a pseudo-peripheral vertex of least
/// degree; neighbours are visited by increasing degree.
fn reverse_cuthill_mckee(pattern: &Pattern) -> Vec<usize> {
    let n = pattern.n();
    let (cp, ri) = (pattern.col_ptr(), pattern.row_idx());
    let degree = |v: usize| cp[v + 1] - cp[v];
    let bfs = |start: usize, visited: &mut [bool], order: &mut Vec<usize>| {
        let first = order.len();
        visited[start] = true;
        order.push(start);
        let mut head = first;
        let mut nbrs = Vec::new();
        while head < order.len() {
            let v = order[head];
            head += 1;
            nbrs.clear();
            nbrs.extend(
                ri[cp[v]..cp[v + 1]]
                    .iter()
                    .copied()
                    .filter(|&w| !visited[w]),
            );
            nbrs.sort_by_key(|&w| (degree(w), w));
            for &w in &nbrs {
                visited[w] = true;
                order.push(w);
            }
        }
        first
    };
    let mut order = Vec::with_capacity(n);
    let mut visited = vec![false; n];
    for seed in 0..n {
        if visited[seed] {
            continue;
        }
        // Pseudo-peripheral start: repeat BFS from the last vertex reached while it gets deeper.
        let mut start = seed;
        let mut depth = 0;
        for _ in 0..8 {
            let mut vis = visited.clone();
            let mut ord = Vec::new();
            bfs(start, &mut vis, &mut ord);
            let last = *ord.last().expect("the start vertex");
            let d = ord.len();
            if d <= depth && start != seed {
                break;
            }
            depth = d;
            if last == start {
                break;
            }
            start = last;
        }
        bfs(start, &mut visited, &mut order);
    }
    let mut perm = vec![0; n];
    for (new, &old) in order.iter().rev().enumerate() {
        perm[old] = new;
    }
    perm
}

/// Reusable linear solver for one pattern and one set of constrained dofs.
#[derive(Debug)]
pub struct LinearSolver {
    backend: Backend,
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
    /// Analyse the pattern once, with the [`DEFAULT_BACKEND`].
    pub fn new(pattern: &Pattern, constrained: &[bool]) -> Result<Self, String> {
        Self::with_backend(pattern, constrained, DEFAULT_BACKEND)
    }

    /// Analyse the pattern once with the given backend.
    pub fn with_backend(
        pattern: &Pattern,
        constrained: &[bool],
        backend: LinearBackend,
    ) -> Result<Self, String> {
        let n = pattern.n();
        let banded = || {
            let natural: Vec<usize> = (0..n).collect();
            let rcm = reverse_cuthill_mckee(pattern);
            let (bn, br) = (bandwidth(pattern, &natural), bandwidth(pattern, &rcm));
            if bn <= br {
                (natural, bn)
            } else {
                (rcm, br)
            }
        };
        let supernodal = matches!(
            backend,
            LinearBackend::Supernodal | LinearBackend::AutoSupernodal
        );
        let backend = match backend {
            LinearBackend::Sparse | LinearBackend::Supernodal => None,
            LinearBackend::Banded => Some(banded()),
            LinearBackend::Auto | LinearBackend::AutoSupernodal => {
                Some(banded()).filter(|(_, b)| *b <= MAX_AUTO_BANDWIDTH)
            }
        };
        let backend = match backend {
            Some((perm, b)) => Backend::Banded(Band::new(pattern, perm, b)),
            None => {
                let symbolic_matrix = pattern.to_faer();
                let mut params = LuSymbolicParams::default();
                if supernodal {
                    params.supernodal_flop_ratio_threshold = SupernodalThreshold::FORCE_SUPERNODAL;
                }
                let symbolic_lu = factorize_symbolic_lu(symbolic_matrix.as_ref(), params)
                    .map_err(|e| format!("{e:?}"))?;
                let par = sparse_par(supernodal);
                let buffer = MemBuffer::try_new(StackReq::any_of(&[
                    symbolic_lu.factorize_numeric_lu_scratch::<f64>(par, Default::default()),
                    symbolic_lu.solve_in_place_scratch::<f64>(1, par),
                ]))
                .map_err(|e| format!("{e:?}"))?;
                Backend::Sparse {
                    symbolic_matrix,
                    symbolic_lu,
                    supernodal,
                    numeric: Box::new(NumericLu::new()),
                    buffer: Scratch(buffer),
                }
            }
        };
        let (cp, ri) = (pattern.col_ptr(), pattern.row_idx());
        let mut keep = vec![true; pattern.nnz()];
        let mut constrained_diag = Vec::new();
        for j in 0..n {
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
            backend,
            keep,
            constrained_diag,
            constrained: constrained.to_vec(),
            work: vec![0.0; pattern.nnz()],
            factorizations: 0,
        })
    }

    /// The row swaps of the banded backend's last factorisation (`None` for the sparse backend):
    /// after the equilibration, with threshold pivoting, the rod tangents need almost none (module
    /// docs).
    pub fn row_swaps(&self) -> Option<usize> {
        match &self.backend {
            Backend::Banded(band) => Some(band.swaps),
            Backend::Sparse { .. } => None,
        }
    }

    /// The backend in use.
    pub fn backend(&self) -> LinearBackend {
        match self.backend {
            Backend::Sparse {
                supernodal: true, ..
            } => LinearBackend::Supernodal,
            Backend::Sparse { .. } => LinearBackend::Sparse,
            Backend::Banded(_) => LinearBackend::Banded,
        }
    }

    /// The tangent values with constrained rows and columns replaced by a scaled identity, into
    /// `self.work`.
    fn eliminate_constraints(&mut self, kvals: &[f64]) {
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
    }

    /// The matrix that the banded backend factors for the tangent values `kvals` (renumbered,
    /// constrained rows and columns replaced by the identity, equilibrated), or `None` for the
    /// sparse backend: for benchmarks of the bare factorisation against LAPACK's `dgbtrf` on the
    /// same matrix.
    pub fn band_matrix(&mut self, kvals: &[f64]) -> Option<BandMatrix> {
        self.eliminate_constraints(kvals);
        match &mut self.backend {
            Backend::Sparse { .. } => None,
            Backend::Banded(band) => {
                band.load_scaled(&self.work);
                let mut scale = vec![0.0; band.n];
                for (old, &new) in band.perm.iter().enumerate() {
                    scale[new] = band.scale[old];
                }
                Some(BandMatrix {
                    n: band.n,
                    kl: band.kl,
                    ku: band.ku,
                    ab: band.ab.clone(),
                    scale,
                })
            }
        }
    }

    /// Solve `K x = b` on the free dofs (constrained components of `b` are set to zero, so are those
    /// of `x`). `b` is overwritten with `x`. `kvals` are the tangent values on the pattern.
    pub fn solve(&mut self, kvals: &[f64], b: &mut [f64]) -> Result<(), String> {
        self.eliminate_constraints(kvals);
        for (bi, &c) in b.iter_mut().zip(&self.constrained) {
            if c {
                *bi = 0.0;
            }
        }
        match &mut self.backend {
            Backend::Sparse {
                symbolic_matrix,
                symbolic_lu,
                numeric,
                buffer,
                supernodal,
            } => {
                let mat = SparseColMatRef::new(symbolic_matrix.as_ref(), &self.work);
                // A fixed degree on purpose: see the module docs.
                let par = sparse_par(*supernodal);
                let stack = MemStack::new(&mut buffer.0);
                let lu = symbolic_lu
                    .factorize_numeric_lu(numeric, mat, par, stack, Default::default())
                    .map_err(|e| format!("{e:?}"))?;
                let n = b.len();
                lu.solve_in_place_with_conj(
                    Conj::No,
                    MatMut::from_column_major_slice_mut(b, n, 1),
                    par,
                    stack,
                );
            }
            Backend::Banded(band) => {
                // (D K D) y = D b, x = D y.
                band.load_scaled(&self.work);
                band.factor()?;
                for (old, &new) in band.perm.iter().enumerate() {
                    band.rhs[new] = band.scale[old] * b[old];
                }
                band.solve_factored();
                for (old, &new) in band.perm.iter().enumerate() {
                    b[old] = band.scale[old] * band.rhs[new];
                }
            }
        }
        self.factorizations += 1;
        if b.iter().any(|x| !x.is_finite()) {
            return Err("solution is not finite (singular tangent)".into());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic pseudo-random number in [-1, 1).
    fn rnd(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    /// Dof groups of a chain of `ne` 3-node elements (3 dofs per node) on the nodes
    /// `offset + 1 ..= offset + 2 ne`, the first element starting at node `first`.
    fn chain(ne: usize, offset: usize, first: usize) -> Vec<Vec<usize>> {
        (0..ne)
            .map(|e| {
                let nodes = [
                    if e == 0 { first } else { offset + 2 * e },
                    offset + 2 * e + 1,
                    offset + 2 * e + 2,
                ];
                nodes
                    .iter()
                    .flat_map(|&n| (0..3).map(move |c| 3 * n + c))
                    .collect()
            })
            .collect()
    }

    fn check(groups: &[Vec<usize>], n: usize, constrained: &[bool]) -> f64 {
        let p = Pattern::from_groups(n, groups.iter().map(Vec::as_slice));
        let mut s = 7u64;
        // Non-symmetric values with a dominant but not overwhelming diagonal (pivoting happens).
        let mut k: Vec<f64> = (0..p.nnz()).map(|_| rnd(&mut s)).collect();
        for j in 0..n {
            if let Some(d) = p.position(j, j) {
                k[d] += 0.5 * rnd(&mut s);
            }
        }
        let b0: Vec<f64> = (0..n).map(|_| rnd(&mut s)).collect();
        let mut xs = b0.clone();
        let mut xb = b0.clone();
        let mut sparse =
            LinearSolver::with_backend(&p, constrained, LinearBackend::Sparse).unwrap();
        let mut band = LinearSolver::with_backend(&p, constrained, LinearBackend::Banded).unwrap();
        let mut sn =
            LinearSolver::with_backend(&p, constrained, LinearBackend::Supernodal).unwrap();
        assert_eq!(sn.backend(), LinearBackend::Supernodal);
        sparse.solve(&k, &mut xs).unwrap();
        band.solve(&k, &mut xb).unwrap();
        let mut xn = b0.clone();
        sn.solve(&k, &mut xn).unwrap();
        let dn = xs
            .iter()
            .zip(&xn)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
            / xs.iter().map(|a| a.abs()).fold(0.0, f64::max);
        assert!(dn < 1e-10, "supernodal against simplicial: {dn:e}");
        // Residual of the banded solution on the free rows.
        let mut r = vec![0.0; n];
        let mut kf = k.clone();
        let (cp, ri) = (p.col_ptr(), p.row_idx());
        for j in 0..n {
            for q in cp[j]..cp[j + 1] {
                if constrained[ri[q]] || constrained[j] {
                    kf[q] = 0.0;
                }
            }
        }
        p.mul_vec(&kf, &xb, &mut r);
        let res = (0..n)
            .filter(|&i| !constrained[i])
            .map(|i| (r[i] - b0[i]).abs())
            .fold(0.0, f64::max);
        assert!(res < 1e-10, "banded residual {res:e}");
        xs.iter()
            .zip(&xb)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
            / xs.iter().map(|a| a.abs()).fold(0.0, f64::max)
    }

    // Goal: the banded LU and the forced supernodal LU solve what faer's sparse LU solves, with
    // the constrained-dof elimination.
    // Setup: random non-symmetric values (pivoting needed) on a chain pattern (natural numbering
    // is best) and on a branched pattern numbered badly (RCM needed), two constrained dofs.
    // Reference: faer's sparse LU on the same matrix; the banded residual on the free rows.
    // Tolerance: 1e-10 (both are backward stable; these matrices have condition numbers < 1e4).
    /// `band_matrix` is the matrix the banded backend factors: its own kernels on it (natural
    /// numbering, which a chain keeps) give the backend's solution bit for bit.
    #[test]
    fn band_matrix_is_what_the_banded_backend_factors() {
        let groups = chain(6, 0, 0);
        let n = 3 * 13;
        let p = Pattern::from_groups(n, groups.iter().map(Vec::as_slice));
        let mut st = 11;
        let mut k: Vec<f64> = (0..p.nnz()).map(|_| rnd(&mut st)).collect();
        // Diagonally dominant, so that both pivot the same way for the same reason.
        let (cp, ri) = (p.col_ptr(), p.row_idx());
        for j in 0..n {
            for q in cp[j]..cp[j + 1] {
                if ri[q] == j {
                    k[q] += 20.0;
                }
            }
        }
        let mut constrained = vec![false; n];
        constrained[0] = true;
        constrained[1] = true;
        let b0: Vec<f64> = (0..n).map(|_| rnd(&mut st)).collect();
        let mut s = LinearSolver::with_backend(&p, &constrained, LinearBackend::Banded).unwrap();
        let mut x = b0.clone();
        s.solve(&k, &mut x).unwrap();
        let mut m = s.band_matrix(&k).unwrap();
        assert_eq!((m.n, m.ab.len()), (n, m.ld() * n));
        let mut y: Vec<f64> = b0.iter().zip(&m.scale).map(|(b, d)| d * b).collect();
        y[0] = 0.0;
        y[1] = 0.0;
        let mut ipiv = vec![0; n];
        m.factor_solve(&mut ipiv, &mut y).unwrap();
        let y: Vec<f64> = y.iter().zip(&m.scale).map(|(y, d)| d * y).collect();
        assert_eq!(x, y);
        let mut sparse =
            LinearSolver::with_backend(&p, &constrained, LinearBackend::Sparse).unwrap();
        assert!(sparse.band_matrix(&k).is_none());
    }

    #[test]
    fn banded_matches_sparse_on_chain_and_tree() {
        let n_chain = 3 * 41;
        let mut constrained = vec![false; n_chain];
        constrained[0] = true;
        constrained[4] = true;
        let e = check(&chain(20, 0, 0), n_chain, &constrained);
        assert!(e < 1e-10, "chain: {e:e}");

        // Two branches of 10 elements from node 0: nodes 1..=20 and 21..=40, elements interleaved.
        let mut tree = chain(10, 0, 0);
        tree.extend(chain(10, 20, 0));
        let n_tree = 3 * 41;
        let e = check(&tree, n_tree, &vec![false; n_tree]);
        assert!(e < 1e-10, "tree: {e:e}");
    }

    // Goal: Auto picks the band for a chain and keeps faer for a wide band, AutoSupernodal the band
    // and faer's supernodal LU; RCM narrows a badly numbered chain. Reference: the chain's half-bandwidth 3 (order + 1) - 1 = 8 for 3-node elements.
    #[test]
    fn auto_backend_and_rcm_bandwidth() {
        let n = 3 * 41;
        let p = Pattern::from_groups(n, chain(20, 0, 0).iter().map(Vec::as_slice));
        let natural: Vec<usize> = (0..n).collect();
        assert_eq!(bandwidth(&p, &natural), 8);
        for auto in [LinearBackend::Auto, LinearBackend::AutoSupernodal] {
            let s = LinearSolver::with_backend(&p, &vec![false; n], auto).unwrap();
            assert_eq!(s.backend(), LinearBackend::Banded, "{auto:?}");
        }
        // Scramble the numbering node-wise: RCM recovers a narrow band.
        let scramble: Vec<usize> = (0..41).map(|k| (k * 17) % 41).collect();
        let groups: Vec<Vec<usize>> = chain(20, 0, 0)
            .iter()
            .map(|g| g.iter().map(|&d| 3 * scramble[d / 3] + d % 3).collect())
            .collect();
        let q = Pattern::from_groups(n, groups.iter().map(Vec::as_slice));
        assert!(bandwidth(&q, &natural) > 32);
        let rcm = reverse_cuthill_mckee(&q);
        assert!(bandwidth(&q, &rcm) <= 8, "rcm {}", bandwidth(&q, &rcm));
        // A dense coupling of 60 dofs: half-bandwidth 59 > 32, so faer.
        let dense: Vec<usize> = (0..60).collect();
        let d = Pattern::from_groups(60, [dense.as_slice()]);
        assert_eq!(
            LinearSolver::with_backend(&d, &[false; 60], LinearBackend::Auto)
                .unwrap()
                .backend(),
            LinearBackend::Sparse
        );
        assert_eq!(
            LinearSolver::with_backend(&d, &[false; 60], LinearBackend::AutoSupernodal)
                .unwrap()
                .backend(),
            LinearBackend::Supernodal
        );
    }

    // Goal: the equilibration makes the banded LU independent of the dofs' units. Setup: a
    // symmetric, diagonally dominant matrix on a chain of 3-node elements, its rotation rows and
    // columns scaled by 1e-8 (a moment per radian against a force per metre, as in the rod), and
    // a known solution of order one in the matrix's units (`x_i unit_i`, radians 1e8 times the
    // metres, as a rod's rotations against its nanometre displacements). Reference: that
    // solution, and faer's sparse LU.
    // Expectation: no row swap (threshold pivoting keeps every diagonal of the equilibrated
    // matrix: its off-diagonals are below 1/20 of the unit diagonal), the solution to 1e-12
    // (the equilibrated matrix has a condition number below 10; unscaled, partial pivoting
    // would compare forces with moments and swap the rotation rows away).
    #[test]
    fn equilibrated_band_solves_badly_scaled_rod_units_without_swaps() {
        let n = 3 * 41;
        let p = Pattern::from_groups(n, chain(20, 0, 0).iter().map(Vec::as_slice));
        let (cp, ri) = (p.col_ptr(), p.row_idx());
        let unit = |i: usize| if i % 3 == 2 { 1e-8 } else { 1.0 };
        let mut st = 5u64;
        // Symmetric values: (i, j) and (j, i) from one draw.
        let mut sym = std::collections::BTreeMap::new();
        let mut k = vec![0.0; p.nnz()];
        for j in 0..n {
            for q in cp[j]..cp[j + 1] {
                let i = ri[q];
                let v = *sym
                    .entry((i.min(j), i.max(j)))
                    .or_insert_with(|| rnd(&mut st));
                k[q] = (if i == j { 20.0 } else { v }) * unit(i) * unit(j);
            }
        }
        let x0: Vec<f64> = (0..n).map(|i| rnd(&mut st) / unit(i)).collect();
        let mut b = vec![0.0; n];
        p.mul_vec(&k, &x0, &mut b);
        let none = vec![false; n];
        let mut band = LinearSolver::with_backend(&p, &none, LinearBackend::Banded).unwrap();
        let mut x = b.clone();
        band.solve(&k, &mut x).unwrap();
        assert_eq!(band.row_swaps(), Some(0));
        // Errors in the matrix's own units (x_i unit(i)), where the solution is of order one.
        let err = (0..n)
            .map(|i| ((x[i] - x0[i]) * unit(i)).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-12, "banded: {err:e}");
        let mut sparse = LinearSolver::with_backend(&p, &none, LinearBackend::Sparse).unwrap();
        let mut xs = b.clone();
        sparse.solve(&k, &mut xs).unwrap();
        assert_eq!(sparse.row_swaps(), None);
        let d = (0..n)
            .map(|i| ((x[i] - xs[i]) * unit(i)).abs())
            .fold(0.0, f64::max);
        // faer's LU is not equilibrated: on these units it loses three more digits (7e-12).
        assert!(d < 1e-10, "banded against sparse: {d:e}");
    }

    // Goal: a singular matrix is reported as an error, not a wrong solution.
    #[test]
    fn banded_reports_singular() {
        let n = 3 * 5;
        let p = Pattern::from_groups(n, chain(2, 0, 0).iter().map(Vec::as_slice));
        let k = vec![0.0; p.nnz()];
        let mut s = LinearSolver::with_backend(&p, &vec![false; n], LinearBackend::Banded).unwrap();
        let mut b = vec![1.0; n];
        assert!(s.solve(&k, &mut b).is_err());
    }
}
