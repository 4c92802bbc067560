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
    /// One thread and a block of contiguous columns: the block goes vertex-major, so that each
    /// stored entry updates one contiguous row (faer's column-major product scatters every
    /// entry across the block's columns; the 200 Rayleigh quotients and residuals at 80K took
    /// 0.46 s that way, 0.28 s this way).
    fn apply(&self, x: MatRef<'_, f64>, y: MatMut<'_, f64>, par: Par) {
        let w = x.ncols();
        let contiguous = |rows: usize, stride: isize| rows <= 1 || stride == 1;
        if par != Par::Seq
            || !(2..=64).contains(&w)
            || !contiguous(x.nrows(), x.row_stride())
            || !contiguous(y.nrows(), y.row_stride())
        {
            sparse_dense_matmul(y, Accum::Replace, *self, x, 1.0, par);
            return;
        }
        row_major_product(*self, x, y);
    }
}

/// `y ← A x` through vertex-major copies of `x` and `y` (both with contiguous columns).
fn row_major_product(
    a: SparseColMatRef<'_, usize, f64>,
    x: MatRef<'_, f64>,
    mut y: MatMut<'_, f64>,
) {
    let (nr, nc, w) = (a.nrows(), a.ncols(), x.ncols());
    // Row by row, reading the w columns side by side (one pass over each array).
    let xcols: Vec<&[f64]> = (0..w)
        .map(|c| {
            x.col(c)
                .try_as_col_major()
                .map_or(&[][..], |c| c.as_slice())
        })
        .collect();
    let mut xr = vec![0.0; nc * w];
    for (j, row) in xr.chunks_exact_mut(w).enumerate() {
        for (t, col) in row.iter_mut().zip(&xcols) {
            *t = col[j];
        }
    }
    let mut yr = vec![0.0; nr * w];
    let (sym, val) = (a.symbolic(), a.val());
    let rows = sym.row_idx();
    for j in 0..nc {
        let xj = &xr[j * w..(j + 1) * w];
        for p in sym.col_range(j) {
            let (i, v) = (rows[p], val[p]);
            for (t, &s) in yr[i * w..(i + 1) * w].iter_mut().zip(xj) {
                *t += v * s;
            }
        }
    }
    let mut ycols: Vec<&mut [f64]> = Vec::with_capacity(w);
    let mut rest = y.as_mut();
    for _ in 0..w {
        let (first, tail) = rest.split_at_col_mut(1);
        rest = tail;
        let col = first.col_mut(0).try_as_col_major_mut();
        ycols.push(col.map_or(&mut [][..], |c| c.as_slice_mut()));
    }
    for (i, row) in yr.chunks_exact(w).enumerate() {
        for (&t, col) in row.iter().zip(ycols.iter_mut()) {
            col[i] = t;
        }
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
