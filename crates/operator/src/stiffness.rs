//! `Stiffness`: the values of one operator on a shared `StiffnessPattern`.

use std::sync::Arc;

use faer::sparse::SparseColMatRef;
use faer::Mat;

use crate::pattern::StiffnessPattern;

/// A symmetric sparse matrix on a shared pattern (both triangles stored).
#[derive(Debug, Clone)]
pub struct Stiffness {
    pub(crate) pattern: Arc<StiffnessPattern>,
    pub(crate) values: Vec<f64>,
}

impl Stiffness {
    /// The shared pattern.
    pub fn pattern(&self) -> &Arc<StiffnessPattern> {
        &self.pattern
    }

    /// Stored values, in the pattern's compressed-column order.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Matrix size N.
    pub fn dim(&self) -> usize {
        self.pattern.dim()
    }

    /// A faer view, for faer's sparse solvers and products.
    pub fn as_faer(&self) -> SparseColMatRef<'_, usize, f64> {
        SparseColMatRef::new(self.pattern.symbolic.as_ref(), &self.values)
    }

    /// Entry `(i, j)` (zero outside the pattern).
    pub fn get(&self, i: usize, j: usize) -> f64 {
        let s = &self.pattern.symbolic;
        let (cp, ri) = (s.col_ptr(), s.row_idx());
        if j >= self.dim() || i >= self.dim() {
            return 0.0;
        }
        match ri[cp[j]..cp[j + 1]].binary_search(&i) {
            Ok(k) => self.values[cp[j] + k],
            Err(_) => 0.0,
        }
    }

    /// `y = B x`.
    pub fn apply(&self, x: &[f64], y: &mut [f64]) {
        let s = &self.pattern.symbolic;
        let (cp, ri) = (s.col_ptr(), s.row_idx());
        y.iter_mut().for_each(|v| *v = 0.0);
        // Symmetric: column j times x_j, accumulated into rows.
        for j in 0..self.dim() {
            let xj = x[j];
            for k in cp[j]..cp[j + 1] {
                y[ri[k]] += self.values[k] * xj;
            }
        }
    }

    /// Largest absolute entry.
    pub fn max_abs(&self) -> f64 {
        self.values.iter().fold(0.0, |m, v| m.max(v.abs()))
    }

    /// Dense copy (for tests and small meshes).
    pub fn to_dense(&self) -> Mat<f64> {
        let n = self.dim();
        let s = &self.pattern.symbolic;
        let (cp, ri) = (s.col_ptr(), s.row_idx());
        let mut m = Mat::zeros(n, n);
        for j in 0..n {
            for k in cp[j]..cp[j + 1] {
                m[(ri[k], j)] = self.values[k];
            }
        }
        m
    }
}
