//! Shift-invert: a sparse Cholesky (or LDLᵀ) factorisation of `B − σM` with a fill-reducing
//! (AMD) ordering; the symbolic part is reusable for every matrix of the same pattern.

use std::sync::Arc;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, LdltRef, LltRef, SymbolicCholesky, SymbolicCholeskyRaw,
};
use faer::sparse::{SparseColMat, SparseColMatRef, SymbolicSparseColMatRef, Triplet};
use faer::{Conj, MatMut, Par, Side};

use crate::error::EigsError;
use crate::operator::Mass;

/// The symbolic Cholesky factorisation (ordering and elimination structure) of one sparsity
/// pattern. Cheap to clone (shared); build once per mesh and reuse for every θ.
#[derive(Debug, Clone)]
pub struct SymbolicShiftInvert {
    inner: Arc<SymbolicCholesky<usize>>,
    col_ptr: Arc<Vec<usize>>,
    row_idx: Arc<Vec<usize>>,
}

/// How the Cholesky factor is stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FactorLayout {
    /// faer's choice from the flop count (simplicial for small or very sparse factors).
    #[default]
    Auto,
    /// Column by column.
    Simplicial,
    /// Dense blocks of columns with the same structure.
    Supernodal,
}

impl SymbolicShiftInvert {
    /// Analyses the pattern of `B − σM` (see [`shifted`]).
    pub fn new(pattern: SymbolicSparseColMatRef<'_, usize>) -> Result<Self, EigsError> {
        Self::with_layout(pattern, FactorLayout::Auto)
    }

    /// The analysis [`crate::EigenSolver`] makes for itself: a supernodal factor, whose
    /// row-major block solve ([`ShiftInvert::solve_block_in_place`]) is the fastest on the
    /// Lanczos blocks (measured, 6 columns: 0.60 ms against 0.70 ms for faer's simplicial
    /// solve at 5K vertices; 22 ms against 38 ms at 80K). Pass it to
    /// [`crate::EigenSolver::with_symbolic`] when sharing one analysis across solves.
    pub fn for_eigensolver(pattern: SymbolicSparseColMatRef<'_, usize>) -> Result<Self, EigsError> {
        Self::with_layout(pattern, FactorLayout::Supernodal)
    }

    /// [`SymbolicShiftInvert::new`] with the factor's storage chosen by the caller (a request
    /// faer may overrule on trivial patterns: a diagonal stays simplicial).
    ///
    /// ```
    /// use asmw_eigs::{FactorLayout, SymbolicShiftInvert};
    /// use faer::sparse::{SparseColMat, Triplet};
    /// let mut t = vec![];
    /// for i in 0..50 {
    ///     t.push(Triplet::new(i, i, 4.0));
    ///     for j in [(i + 1) % 50, (i + 7) % 50] {
    ///         t.push(Triplet::new(i, j, -1.0));
    ///         t.push(Triplet::new(j, i, -1.0));
    ///     }
    /// }
    /// let a = SparseColMat::<usize, f64>::try_new_from_triplets(50, 50, &t).unwrap();
    /// let s = SymbolicShiftInvert::with_layout(a.symbolic(), FactorLayout::Supernodal).unwrap();
    /// assert_eq!(s.layout(), FactorLayout::Supernodal);
    /// let s = SymbolicShiftInvert::with_layout(a.symbolic(), FactorLayout::Simplicial).unwrap();
    /// assert_eq!(s.layout(), FactorLayout::Simplicial);
    /// ```
    pub fn with_layout(
        pattern: SymbolicSparseColMatRef<'_, usize>,
        layout: FactorLayout,
    ) -> Result<Self, EigsError> {
        use faer::sparse::linalg::cholesky::CholeskySymbolicParams;
        use faer::sparse::linalg::SupernodalThreshold;
        let threshold = match layout {
            FactorLayout::Auto => SupernodalThreshold::AUTO,
            FactorLayout::Simplicial => SupernodalThreshold::FORCE_SIMPLICIAL,
            FactorLayout::Supernodal => SupernodalThreshold::FORCE_SUPERNODAL,
        };
        let params = CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: threshold,
            ..Default::default()
        };
        let inner = factorize_symbolic_cholesky(pattern, Side::Lower, Default::default(), params)
            .map_err(|e| EigsError::Factorization {
            sigma: f64::NAN,
            reason: format!("symbolic analysis failed: {e:?}"),
        })?;
        Ok(SymbolicShiftInvert {
            inner: Arc::new(inner),
            col_ptr: Arc::new(pattern.col_ptr().to_vec()),
            row_idx: Arc::new(pattern.row_idx().to_vec()),
        })
    }

    /// Whether `pattern` is the one this was built for.
    pub fn matches(&self, pattern: SymbolicSparseColMatRef<'_, usize>) -> bool {
        pattern.col_ptr() == self.col_ptr.as_slice() && pattern.row_idx() == self.row_idx.as_slice()
    }

    /// Whether both are the same analysis (shared, not recomputed).
    pub fn shares_analysis(&self, other: &SymbolicShiftInvert) -> bool {
        Arc::ptr_eq(&self.inner, &other.inner)
    }

    /// Number of stored entries of the factor.
    pub fn factor_len(&self) -> usize {
        self.inner.len_val()
    }

    /// How the factor is stored (never [`FactorLayout::Auto`]).
    pub fn layout(&self) -> FactorLayout {
        match self.inner.raw() {
            SymbolicCholeskyRaw::Simplicial(_) => FactorLayout::Simplicial,
            SymbolicCholeskyRaw::Supernodal(_) => FactorLayout::Supernodal,
        }
    }
}

/// `B − σM` as a sparse matrix. With a diagonal (or identity) `M` and a `B` that stores its
/// diagonal, the pattern is exactly `B`'s.
pub fn shifted(
    b: SparseColMatRef<'_, usize, f64>,
    mass: &Mass<'_>,
    sigma: f64,
) -> Result<SparseColMat<usize, f64>, EigsError> {
    let n = b.nrows();
    let sym = b.symbolic();
    let (cp, ri) = (sym.col_ptr(), sym.row_idx());
    let has_diagonal = (0..n).all(|j| ri[cp[j]..cp[j + 1]].binary_search(&j).is_ok());
    let diag = |i: usize| match mass {
        Mass::Identity => 1.0,
        Mass::Diagonal(d) => d[i],
        Mass::Sparse(_) => 0.0,
    };
    if has_diagonal && !matches!(mass, Mass::Sparse(_)) {
        let mut values = b.val().to_vec();
        for j in 0..n {
            let k = cp[j] + ri[cp[j]..cp[j + 1]].binary_search(&j).unwrap_or(0);
            values[k] -= sigma * diag(j);
        }
        return Ok(SparseColMat::new(sym.to_owned().map_err(oom)?, values));
    }
    let mut triplets = Vec::with_capacity(ri.len() + n);
    for j in 0..n {
        for k in cp[j]..cp[j + 1] {
            triplets.push(Triplet::new(ri[k], j, b.val()[k]));
        }
    }
    match mass {
        Mass::Sparse(m) => {
            let ms = m.symbolic();
            for j in 0..n {
                for k in ms.col_ptr()[j]..ms.col_ptr()[j + 1] {
                    triplets.push(Triplet::new(ms.row_idx()[k], j, -sigma * m.val()[k]));
                }
            }
        }
        _ => {
            for j in 0..n {
                triplets.push(Triplet::new(j, j, -sigma * diag(j)));
            }
        }
    }
    SparseColMat::try_new_from_triplets(n, n, &triplets).map_err(|e| EigsError::Factorization {
        sigma,
        reason: format!("cannot build B - sigma*M: {e:?}"),
    })
}

fn oom<E: std::fmt::Debug>(e: E) -> EigsError {
    EigsError::Factorization {
        sigma: f64::NAN,
        reason: format!("out of memory: {e:?}"),
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Llt,
    Ldlt,
}

/// The numeric factorisation of `B − σM`, applying `(B − σM)⁻¹`.
#[derive(Debug)]
pub struct ShiftInvert {
    symbolic: SymbolicShiftInvert,
    values: Vec<f64>,
    kind: Kind,
    sigma: f64,
}

impl ShiftInvert {
    /// Factors `a = B − σM` on `symbolic`. `definite`: `a` is known positive definite (σ below
    /// the spectrum) and a Cholesky LLᵀ is used; otherwise an LDLᵀ without pivoting.
    pub fn new(
        symbolic: &SymbolicShiftInvert,
        a: SparseColMatRef<'_, usize, f64>,
        sigma: f64,
        definite: bool,
        par: Par,
    ) -> Result<Self, EigsError> {
        if !symbolic.matches(a.symbolic()) {
            return Err(EigsError::Dimension(
                "the matrix does not have the pattern of the symbolic factorisation".into(),
            ));
        }
        let inner = &symbolic.inner;
        let mut values = vec![0.0; inner.len_val()];
        let fail = |reason: String| EigsError::Factorization { sigma, reason };
        let kind = if definite { Kind::Llt } else { Kind::Ldlt };
        match kind {
            Kind::Llt => {
                let req = inner.factorize_numeric_llt_scratch::<f64>(par, Default::default());
                let mut buf = MemBuffer::try_new(req).map_err(|e| fail(format!("{e:?}")))?;
                inner
                    .factorize_numeric_llt::<f64>(
                        &mut values,
                        a,
                        Side::Lower,
                        Default::default(),
                        par,
                        MemStack::new(&mut buf),
                        Default::default(),
                    )
                    .map_err(|e| fail(format!("not positive definite ({e:?})")))?;
            }
            Kind::Ldlt => {
                let req = inner.factorize_numeric_ldlt_scratch::<f64>(par, Default::default());
                let mut buf = MemBuffer::try_new(req).map_err(|e| fail(format!("{e:?}")))?;
                inner
                    .factorize_numeric_ldlt::<f64>(
                        &mut values,
                        a,
                        Side::Lower,
                        Default::default(),
                        par,
                        MemStack::new(&mut buf),
                        Default::default(),
                    )
                    .map_err(|e| fail(format!("{e:?}")))?;
                if values.iter().any(|v| !v.is_finite()) {
                    return Err(fail(
                        "the LDLt factor is not finite (sigma is an eigenvalue?)".into(),
                    ));
                }
            }
        }
        Ok(ShiftInvert {
            symbolic: symbolic.clone(),
            values,
            kind,
            sigma,
        })
    }

    /// The shift σ.
    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    /// The number of eigenvalues of `B φ = λ M φ` below σ (M positive definite): by Sylvester's
    /// law of inertia, the number of negative pivots of `B − σM = L D Lᵀ`. 0 for a Cholesky
    /// LLᵀ, which exists only when σ lies below the spectrum.
    ///
    /// ```
    /// use asmw_eigs::{shifted, Mass, ShiftInvert, SymbolicShiftInvert};
    /// use faer::sparse::{SparseColMat, Triplet};
    /// // diag(1, 2, …, 30): eight eigenvalues below 8.5.
    /// let t: Vec<_> = (0..30).map(|i| Triplet::new(i, i, (i + 1) as f64)).collect();
    /// let b = SparseColMat::<usize, f64>::try_new_from_triplets(30, 30, &t).unwrap();
    /// let a = shifted(b.as_ref(), &Mass::Identity, 8.5).unwrap();
    /// let sym = SymbolicShiftInvert::new(a.symbolic()).unwrap();
    /// let f = ShiftInvert::new(&sym, a.as_ref(), 8.5, false, faer::Par::Seq).unwrap();
    /// assert_eq!(f.eigenvalues_below_sigma(), 8);
    /// ```
    pub fn eigenvalues_below_sigma(&self) -> usize {
        if self.kind == Kind::Llt {
            return 0;
        }
        let negative = |d: f64| usize::from(d < 0.0);
        match self.symbolic.inner.raw() {
            SymbolicCholeskyRaw::Simplicial(s) => {
                let col_ptr = s.factor().col_ptr();
                (0..s.nrows())
                    .map(|j| negative(self.values[col_ptr[j]]))
                    .sum()
            }
            SymbolicCholeskyRaw::Supernodal(sn) => {
                let (begin, end, val_ptr) = (
                    sn.supernode_begin(),
                    sn.supernode_end(),
                    sn.col_ptr_for_val(),
                );
                (0..sn.n_supernodes())
                    .map(|s| {
                        let w = end[s] - begin[s];
                        let nr = w + sn.supernode(s).pattern().len();
                        let l = &self.values[val_ptr[s]..val_ptr[s + 1]];
                        (0..w).map(|j| negative(l[j * nr + j])).sum::<usize>()
                    })
                    .sum()
            }
        }
    }

    /// `x ← (B − σM)⁻¹ x` for q right-hand sides stored row-major (`x[i·q + c]` is row i of
    /// column c): each step of the triangular solves then updates one contiguous q-vector,
    /// where a column-major block scatters across q columns (measured on a 5K-vertex mesh: a
    /// heat-method distance field, two such solves per batch of sources, went from 0.34 to
    /// 0.22 ms). LLᵀ factors, simplicial or supernodal, and supernodal LDLᵀ factors; a
    /// simplicial LDLᵀ goes through faer on a transposed copy.
    ///
    /// ```
    /// use asmw_eigs::{shifted, Mass, ShiftInvert, SymbolicShiftInvert};
    /// use faer::sparse::{SparseColMat, Triplet};
    /// let t = [Triplet::new(0, 0, 2.0), Triplet::new(1, 1, 3.0), Triplet::new(0, 1, -1.0),
    ///          Triplet::new(1, 0, -1.0)];
    /// let b = SparseColMat::<usize, f64>::try_new_from_triplets(2, 2, &t).unwrap();
    /// let a = shifted(b.as_ref(), &Mass::Identity, 0.0).unwrap();
    /// let sym = SymbolicShiftInvert::new(a.symbolic()).unwrap();
    /// let f = ShiftInvert::new(&sym, a.as_ref(), 0.0, true, faer::Par::Seq).unwrap();
    /// let mut x = vec![1.0, 0.0, 0.0, 1.0]; // rows of [e₀ e₁]: the inverse, row-major
    /// f.solve_rows_in_place(&mut x, 2);
    /// let want = [0.6, 0.2, 0.2, 0.4];
    /// assert!(x.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-12));
    /// ```
    pub fn solve_rows_in_place(&self, x: &mut [f64], q: usize) {
        let n = self.symbolic.inner.nrows();
        assert_eq!(x.len(), n * q, "row-major right-hand sides: n·q values");
        if q == 0 {
            return;
        }
        let raw = self.symbolic.inner.raw();
        if let SymbolicCholeskyRaw::Supernodal(sn) = raw {
            let mut y = self.permuted_rows(x, q);
            supernodal_row_solve(sn, &self.values, self.kind == Kind::Ldlt, &mut y, q);
            self.unpermute_rows(&y, x, q);
            return;
        }
        let simplicial = match (self.kind, raw) {
            (Kind::Llt, SymbolicCholeskyRaw::Simplicial(s)) => Some(s.factor()),
            _ => None,
        };
        let Some(l) = simplicial else {
            let mut m = faer::Mat::<f64>::from_fn(n, q, |i, c| x[i * q + c]);
            self.solve_in_place(m.as_mut(), Par::Seq);
            for i in 0..n {
                for c in 0..q {
                    x[i * q + c] = m[(i, c)];
                }
            }
            return;
        };
        let mut y = self.permuted_rows(x, q);
        pulp::Arch::new().dispatch(RowSolve {
            col_ptr: l.col_ptr(),
            row_idx: l.row_idx(),
            values: &self.values,
            y: &mut y,
            q,
        });
        self.unpermute_rows(&y, x, q);
    }

    /// The rows of `x` (row-major, q per row) in the factor's elimination order.
    fn permuted_rows(&self, x: &[f64], q: usize) -> Vec<f64> {
        match self.symbolic.inner.perm() {
            Some(p) => {
                let mut y = vec![0.0; x.len()];
                for (i, &f) in p.arrays().0.iter().enumerate() {
                    y[i * q..(i + 1) * q].copy_from_slice(&x[f * q..(f + 1) * q]);
                }
                y
            }
            None => x.to_vec(),
        }
    }

    /// `x ← y` back in the original row order.
    fn unpermute_rows(&self, y: &[f64], x: &mut [f64], q: usize) {
        match self.symbolic.inner.perm() {
            Some(p) => {
                for (i, &v) in p.arrays().1.iter().enumerate() {
                    x[i * q..(i + 1) * q].copy_from_slice(&y[v * q..(v + 1) * q]);
                }
            }
            None => x.copy_from_slice(y),
        }
    }

    /// `rhs ← (B − σM)⁻¹ rhs` for a block of a few columns, the way the Lanczos iteration
    /// calls it: a supernodal factor (LLᵀ or LDLᵀ) goes through the row-major solve (gathered
    /// into `work` in elimination order), which at 80K vertices and 6 columns takes 22 ms
    /// against 38 ms for faer's column-major one; everything else through
    /// [`ShiftInvert::solve_in_place`] (faer's simplicial solve is the faster of the two on
    /// column-major blocks). `work` is scratch, reused across calls.
    ///
    /// ```
    /// use asmw_eigs::{shifted, Mass, ShiftInvert, SymbolicShiftInvert};
    /// use faer::sparse::{SparseColMat, Triplet};
    /// // A path graph Laplacian plus the identity, factored supernodally.
    /// let n = 40;
    /// let mut t = vec![];
    /// for i in 0..n {
    ///     t.push(Triplet::new(i, i, 3.0));
    ///     if i + 1 < n {
    ///         t.push(Triplet::new(i, i + 1, -1.0));
    ///         t.push(Triplet::new(i + 1, i, -1.0));
    ///     }
    /// }
    /// let b = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &t).unwrap();
    /// let a = shifted(b.as_ref(), &Mass::Identity, 0.0).unwrap();
    /// let sym = SymbolicShiftInvert::for_eigensolver(a.symbolic()).unwrap();
    /// assert_eq!(sym.layout(), asmw_eigs::FactorLayout::Supernodal);
    /// let f = ShiftInvert::new(&sym, a.as_ref(), 0.0, true, faer::Par::Seq).unwrap();
    /// let rhs = faer::Mat::<f64>::from_fn(n, 6, |i, j| ((i + j) % 5) as f64);
    /// let mut x = rhs.clone();
    /// f.solve_block_in_place(x.as_mut(), &mut Vec::new());
    /// let back = a.as_ref() * x.as_ref();
    /// assert!((&back - &rhs).norm_max() < 1e-12);
    /// ```
    pub fn solve_block_in_place(&self, mut rhs: MatMut<'_, f64>, work: &mut Vec<f64>) {
        let sn = match self.symbolic.inner.raw() {
            SymbolicCholeskyRaw::Supernodal(sn) => sn,
            _ => return self.solve_in_place(rhs, Par::Seq),
        };
        let (n, q) = (rhs.nrows(), rhs.ncols());
        if q == 0 || (n > 1 && rhs.row_stride() != 1) {
            return self.solve_in_place(rhs, Par::Seq);
        }
        work.clear();
        work.resize(n * q, 0.0);
        let y = &mut work[..];
        let perm = self.symbolic.inner.perm().map(|p| p.arrays());
        {
            let cols: Vec<&[f64]> = (0..q)
                .map(|c| {
                    let col = rhs.as_ref().col(c).try_as_col_major();
                    col.map(|c| c.as_slice()).unwrap_or(&[])
                })
                .collect();
            for (i, row) in y.chunks_exact_mut(q).enumerate() {
                let f = perm.map_or(i, |(fwd, _)| fwd[i]);
                for (slot, col) in row.iter_mut().zip(&cols) {
                    *slot = col[f];
                }
            }
        }
        supernodal_row_solve(sn, &self.values, self.kind == Kind::Ldlt, y, q);
        for c in 0..q {
            let col = rhs.as_mut().col_mut(c).try_as_col_major_mut();
            let Some(col) = col else { continue };
            let col = col.as_slice_mut();
            match perm {
                Some((fwd, _)) => {
                    for (i, &f) in fwd.iter().enumerate() {
                        col[f] = y[i * q + c];
                    }
                }
                None => {
                    for (i, x) in col.iter_mut().enumerate() {
                        *x = y[i * q + c];
                    }
                }
            }
        }
    }

    /// `rhs ← (B − σM)⁻¹ rhs`.
    pub fn solve_in_place(&self, rhs: MatMut<'_, f64>, par: Par) {
        let inner = &self.symbolic.inner;
        let req = inner.solve_in_place_scratch::<f64>(rhs.ncols(), par);
        let mut buf = MemBuffer::new(req);
        let stack = MemStack::new(&mut buf);
        match self.kind {
            Kind::Llt => {
                LltRef::new(inner, &self.values).solve_in_place_with_conj(Conj::No, rhs, par, stack)
            }
            Kind::Ldlt => LdltRef::new(inner, &self.values).solve_in_place_with_conj(
                Conj::No,
                rhs,
                par,
                stack,
            ),
        }
    }
}

/// `L Lᵀ y = y` on row-major right-hand sides: L simplicial, column-stored, its diagonal the
/// first entry of each column.
struct RowSolve<'a> {
    col_ptr: &'a [usize],
    row_idx: &'a [usize],
    values: &'a [f64],
    y: &'a mut [f64],
    q: usize,
}

impl pulp::WithSimd for RowSolve<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        let RowSolve {
            col_ptr,
            row_idx,
            values,
            y,
            q,
        } = self;
        let n = col_ptr.len() - 1;
        let mut yj = vec![0.0; q];
        // Forward: L z = y, column by column.
        for j in 0..n {
            let (start, end) = (col_ptr[j], col_ptr[j + 1]);
            let inv = 1.0 / values[start];
            for (t, v) in yj.iter_mut().zip(&mut y[j * q..(j + 1) * q]) {
                *v *= inv;
                *t = *v;
            }
            for p in start + 1..end {
                let (i, l) = (row_idx[p], values[p]);
                for (v, &t) in y[i * q..(i + 1) * q].iter_mut().zip(&yj) {
                    *v -= l * t;
                }
            }
        }
        // Backward: Lᵀ x = z, row j gathering its column's entries.
        for j in (0..n).rev() {
            let (start, end) = (col_ptr[j], col_ptr[j + 1]);
            yj.copy_from_slice(&y[j * q..(j + 1) * q]);
            for p in start + 1..end {
                let (i, l) = (row_idx[p], values[p]);
                for (t, &v) in yj.iter_mut().zip(&y[i * q..(i + 1) * q]) {
                    *t -= l * v;
                }
            }
            let inv = 1.0 / values[start];
            for (v, &t) in y[j * q..(j + 1) * q].iter_mut().zip(&yj) {
                *v = t * inv;
            }
        }
    }
}

/// `L Lᵀ y = y` (or `L D Lᵀ y = y`) on row-major right-hand sides (q per row) for a
/// supernodal L: each supernode
/// is a dense column-major block, its first `w` rows the diagonal block, the rest the rows of
/// its pattern. Plain loops over the narrow supernodes and faer's dense kernels over those at
/// least [`DENSE_SUPERNODE`] wide: faer's own solve calls a triangular solve and a GEMM per
/// supernode, whose dispatch dominates on the many narrow supernodes of a surface mesh
/// (measured at 80K vertices, 6 right-hand sides: see `solve_block_in_place`).
fn supernodal_row_solve(
    sn: &faer::sparse::linalg::cholesky::supernodal::SymbolicSupernodalCholesky<usize>,
    values: &[f64],
    ldlt: bool,
    y: &mut [f64],
    q: usize,
) {
    if ldlt {
        supernodal_row_solve_kind::<true>(sn, values, y, q)
    } else {
        supernodal_row_solve_kind::<false>(sn, values, y, q)
    }
}

/// [`supernodal_row_solve`] for an LLᵀ (`LDL = false`) or an LDLᵀ factor (`LDL = true`: L has
/// a unit diagonal, and D sits where LLᵀ keeps L's diagonal, as faer stores it).
fn supernodal_row_solve_kind<const LDL: bool>(
    sn: &faer::sparse::linalg::cholesky::supernodal::SymbolicSupernodalCholesky<usize>,
    values: &[f64],
    y: &mut [f64],
    q: usize,
) {
    macro_rules! fixed {
        ($($q:literal)*) => {
            match q {
                $($q => return supernodal_row_solve_fixed::<$q, LDL>(sn, values, y, q, 0),)*
                _ => {}
            }
        };
    }
    fixed!(1 2 3 4 5 6 7 8);
    // Wider: groups of 8 columns, then the rest one by one.
    let mut c0 = 0;
    while c0 + 8 <= q {
        supernodal_row_solve_fixed::<8, LDL>(sn, values, y, q, c0);
        c0 += 8;
    }
    while c0 < q {
        supernodal_row_solve_fixed::<1, LDL>(sn, values, y, q, c0);
        c0 += 1;
    }
}

/// [`supernodal_row_solve_kind`] on the Q columns `c0..c0 + Q` of rows of stride `ld`.
fn supernodal_row_solve_fixed<const Q: usize, const LDL: bool>(
    sn: &faer::sparse::linalg::cholesky::supernodal::SymbolicSupernodalCholesky<usize>,
    values: &[f64],
    y: &mut [f64],
    ld: usize,
    c0: usize,
) {
    let ns = sn.n_supernodes();
    let (begin, end, val_ptr) = (
        sn.supernode_begin(),
        sn.supernode_end(),
        sn.col_ptr_for_val(),
    );
    let widest = (0..ns).map(|s| end[s] - begin[s]).max().unwrap_or(0);
    let mut top = vec![[0.0f64; Q]; widest];
    let mut tmp = faer::Mat::<f64>::zeros(0, 0);
    let row = |y: &[f64], i: usize| -> [f64; Q] {
        let mut r = [0.0; Q];
        r.copy_from_slice(&y[i * ld + c0..i * ld + c0 + Q]);
        r
    };
    // Forward: L z = y.
    for s in 0..ns {
        let (start, w) = (begin[s], end[s] - begin[s]);
        let pattern = sn.supernode(s).pattern();
        let nr = w + pattern.len();
        let l = &values[val_ptr[s]..val_ptr[s + 1]];
        if w >= DENSE_SUPERNODE {
            DenseSupernode::new(l, start, w, pattern).forward::<LDL>(y, ld, c0, Q, &mut tmp);
            continue;
        }
        let top = &mut top[..w];
        for (j, t) in top.iter_mut().enumerate() {
            *t = row(y, start + j);
        }
        for j in 0..w {
            let col = &l[j * nr..(j + 1) * nr];
            let tj = if LDL {
                top[j]
            } else {
                let inv = 1.0 / col[j];
                top[j].map(|v| v * inv)
            };
            top[j] = tj;
            for i in j + 1..w {
                let c = col[i];
                for (t, v) in top[i].iter_mut().zip(tj) {
                    *t -= c * v;
                }
            }
        }
        for (j, t) in top.iter().enumerate() {
            y[(start + j) * ld + c0..(start + j) * ld + c0 + Q].copy_from_slice(t);
        }
        for (idx, &i) in pattern.iter().enumerate() {
            let mut acc = [0.0f64; Q];
            for (j, t) in top.iter().enumerate() {
                let c = l[j * nr + w + idx];
                for (a, v) in acc.iter_mut().zip(t) {
                    *a += c * v;
                }
            }
            for (v, a) in y[i * ld + c0..i * ld + c0 + Q].iter_mut().zip(acc) {
                *v -= a;
            }
        }
    }
    // Backward: Lᵀ x = z.
    for s in (0..ns).rev() {
        let (start, w) = (begin[s], end[s] - begin[s]);
        let pattern = sn.supernode(s).pattern();
        let nr = w + pattern.len();
        let l = &values[val_ptr[s]..val_ptr[s + 1]];
        if LDL {
            // z ← D⁻¹ z on this supernode's rows before its backward step.
            for j in 0..w {
                let inv = 1.0 / l[j * nr + j];
                for v in &mut y[(start + j) * ld + c0..(start + j) * ld + c0 + Q] {
                    *v *= inv;
                }
            }
        }
        if w >= DENSE_SUPERNODE {
            DenseSupernode::new(l, start, w, pattern).backward::<LDL>(y, ld, c0, Q, &mut tmp);
            continue;
        }
        let top = &mut top[..w];
        for (j, t) in top.iter_mut().enumerate() {
            *t = row(y, start + j);
        }
        for (idx, &i) in pattern.iter().enumerate() {
            let g = row(y, i);
            for (j, t) in top.iter_mut().enumerate() {
                let c = l[j * nr + w + idx];
                for (a, v) in t.iter_mut().zip(g) {
                    *a -= c * v;
                }
            }
        }
        for j in (0..w).rev() {
            let col = &l[j * nr..(j + 1) * nr];
            let mut tj = top[j];
            for i in j + 1..w {
                let c = col[i];
                for (a, v) in tj.iter_mut().zip(top[i]) {
                    *a -= c * v;
                }
            }
            top[j] = if LDL {
                tj
            } else {
                let inv = 1.0 / col[j];
                tj.map(|v| v * inv)
            };
        }
        for (j, t) in top.iter().enumerate() {
            y[(start + j) * ld + c0..(start + j) * ld + c0 + Q].copy_from_slice(t);
        }
    }
}

/// Supernodes at least this wide go through faer's dense triangular solve and GEMM; below it
/// plain loops are faster (the call overhead dominates).
const DENSE_SUPERNODE: usize = 16;

/// The rows `start..start + w`, columns `c0..c0 + q`, of row-major `y` (row stride `ld`).
fn rows_view(
    y: &mut [f64],
    start: usize,
    w: usize,
    ld: usize,
    c0: usize,
    q: usize,
) -> MatMut<'_, f64> {
    let from = start * ld + c0;
    let len = (w - 1) * ld + q;
    // Built as the transpose of a column-major view: faer 0.24.4's
    // `from_row_major_slice_with_stride_mut` swaps the two strides.
    MatMut::from_column_major_slice_with_stride_mut(&mut y[from..from + len], q, w, ld)
        .transpose_mut()
}

/// A supernode wide enough for faer's dense kernels: its diagonal block and the rows below.
struct DenseSupernode<'a> {
    l_top: faer::MatRef<'a, f64>,
    l_bot: faer::MatRef<'a, f64>,
    pattern: &'a [usize],
    start: usize,
}

impl<'a> DenseSupernode<'a> {
    fn new(l: &'a [f64], start: usize, w: usize, pattern: &'a [usize]) -> Self {
        let ls = faer::MatRef::from_column_major_slice(l, w + pattern.len(), w);
        let (l_top, l_bot) = ls.split_at_row(w);
        DenseSupernode {
            l_top,
            l_bot,
            pattern,
            start,
        }
    }

    /// Forward step: `y_top ← L_top⁻¹ y_top`, `y_P −= L_bot y_top` on the columns
    /// `c0..c0 + q` of row-major `y` (row stride `ld`).
    fn forward<const UNIT: bool>(
        &self,
        y: &mut [f64],
        ld: usize,
        c0: usize,
        q: usize,
        tmp: &mut faer::Mat<f64>,
    ) {
        use faer::linalg::triangular_solve as trsm;
        let w = self.l_top.nrows();
        let mut top = rows_view(y, self.start, w, ld, c0, q);
        if UNIT {
            trsm::solve_unit_lower_triangular_in_place(self.l_top, top.as_mut(), Par::Seq);
        } else {
            trsm::solve_lower_triangular_in_place(self.l_top, top.as_mut(), Par::Seq);
        }
        if self.pattern.is_empty() {
            return;
        }
        tmp.resize_with(self.pattern.len(), q, |_, _| 0.0);
        faer::linalg::matmul::matmul(
            tmp.as_mut(),
            faer::Accum::Replace,
            self.l_bot,
            top.as_ref(),
            1.0,
            Par::Seq,
        );
        for (idx, &i) in self.pattern.iter().enumerate() {
            for c in 0..q {
                y[i * ld + c0 + c] -= tmp[(idx, c)];
            }
        }
    }

    /// Backward step: `y_top −= L_botᵀ y_P`, `y_top ← L_top⁻ᵀ y_top`.
    fn backward<const UNIT: bool>(
        &self,
        y: &mut [f64],
        ld: usize,
        c0: usize,
        q: usize,
        tmp: &mut faer::Mat<f64>,
    ) {
        use faer::linalg::triangular_solve as trsm;
        let w = self.l_top.nrows();
        if !self.pattern.is_empty() {
            tmp.resize_with(self.pattern.len(), q, |_, _| 0.0);
            for (idx, &i) in self.pattern.iter().enumerate() {
                for c in 0..q {
                    tmp[(idx, c)] = y[i * ld + c0 + c];
                }
            }
        }
        let mut top = rows_view(y, self.start, w, ld, c0, q);
        if !self.pattern.is_empty() {
            faer::linalg::matmul::matmul(
                top.as_mut(),
                faer::Accum::Add,
                self.l_bot.transpose(),
                tmp.as_ref(),
                -1.0,
                Par::Seq,
            );
        }
        if UNIT {
            trsm::solve_unit_upper_triangular_in_place(
                self.l_top.transpose(),
                top.as_mut(),
                Par::Seq,
            );
        } else {
            trsm::solve_upper_triangular_in_place(self.l_top.transpose(), top.as_mut(), Par::Seq);
        }
    }
}
