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

impl SymbolicShiftInvert {
    /// Analyses the pattern of `B − σM` (see [`shifted`]).
    pub fn new(pattern: SymbolicSparseColMatRef<'_, usize>) -> Result<Self, EigsError> {
        let inner = factorize_symbolic_cholesky(
            pattern,
            Side::Lower,
            Default::default(),
            Default::default(),
        )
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

    /// `x ← (B − σM)⁻¹ x` for q right-hand sides stored row-major (`x[i·q + c]` is row i of
    /// column c): each step of the triangular solves then updates one contiguous q-vector,
    /// where a column-major block scatters across q columns (measured on a 5K-vertex mesh: a
    /// heat-method distance field, two such solves per batch of sources, went from 0.34 to
    /// 0.22 ms). Simplicial LLᵀ factors only; others (supernodal, LDLᵀ) go through faer on a
    /// transposed copy.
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
        let simplicial = match (self.kind, self.symbolic.inner.raw()) {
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
        let mut y = vec![0.0; n * q];
        let perm = self.symbolic.inner.perm();
        match perm {
            Some(p) => {
                for (i, &f) in p.arrays().0.iter().enumerate() {
                    y[i * q..(i + 1) * q].copy_from_slice(&x[f * q..(f + 1) * q]);
                }
            }
            None => y.copy_from_slice(x),
        }
        pulp::Arch::new().dispatch(RowSolve {
            col_ptr: l.col_ptr(),
            row_idx: l.row_idx(),
            values: &self.values,
            y: &mut y,
            q,
        });
        match perm {
            Some(p) => {
                for (i, &v) in p.arrays().1.iter().enumerate() {
                    x[i * q..(i + 1) * q].copy_from_slice(&y[v * q..(v + 1) * q]);
                }
            }
            None => x.copy_from_slice(&y),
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
