//! `LinearOperator`: anything that multiplies a block of vectors; `Mass`: the right-hand matrix
//! `M` of `B x = λ M x`.

use faer::sparse::linalg::matmul::sparse_dense_matmul;
use faer::sparse::SparseColMatRef;
use faer::{Accum, MatMut, MatRef, Par};

/// A symmetric linear operator applied to blocks of vectors: `y = A x`.
pub trait LinearOperator {
    /// Dimension n of the (square) operator.
    fn dim(&self) -> usize;
    /// `y ← A x` for an n×p block `x`.
    fn apply(&self, x: MatRef<'_, f64>, y: MatMut<'_, f64>, par: Par);
}

impl LinearOperator for SparseColMatRef<'_, usize, f64> {
    fn dim(&self) -> usize {
        self.nrows()
    }
    fn apply(&self, x: MatRef<'_, f64>, y: MatMut<'_, f64>, par: Par) {
        sparse_dense_matmul(y, Accum::Replace, *self, x, 1.0, par);
    }
}

/// The mass matrix `M`: identity (standard problem), diagonal (lumped), or sparse SPD.
#[derive(Debug, Clone, Copy)]
pub enum Mass<'a> {
    /// `M = I`.
    Identity,
    /// `M = diag(m)`, every `m_i > 0`.
    Diagonal(&'a [f64]),
    /// A sparse symmetric positive-definite `M` (both triangles stored).
    Sparse(SparseColMatRef<'a, usize, f64>),
}

impl Mass<'_> {
    /// `y ← M x`.
    pub fn apply(&self, x: MatRef<'_, f64>, mut y: MatMut<'_, f64>, par: Par) {
        match self {
            Mass::Identity => y.copy_from(x),
            Mass::Diagonal(d) => {
                for j in 0..x.ncols() {
                    if let (Some(xs), Some(ys)) = (
                        x.col(j).try_as_col_major(),
                        y.as_mut().col_mut(j).try_as_col_major_mut(),
                    ) {
                        for ((yi, &xi), &di) in ys
                            .as_slice_mut()
                            .iter_mut()
                            .zip(xs.as_slice())
                            .zip(d.iter())
                        {
                            *yi = di * xi;
                        }
                    } else {
                        for (i, &di) in d.iter().enumerate() {
                            y[(i, j)] = di * x[(i, j)];
                        }
                    }
                }
            }
            Mass::Sparse(m) => sparse_dense_matmul(y, Accum::Replace, *m, x, 1.0, par),
        }
    }
}
