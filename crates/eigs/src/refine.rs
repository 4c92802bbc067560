//! Iterative refinement of the shift-invert solves `(B − σM) x = b`: one correction
//! `x ← x + (B − σM)⁻¹ (b − (B − σM) x)` per solve, switched on when the factor's measured
//! backward error exceeds what the requested tolerance can use.
//!
//! Why: the Krylov basis inherits the solves' backward error. The unpivoted LDLᵀ of an interior
//! `B − σM` grows with the problem: at K = 200 on FAUST_r tr_reg_000 (cotangent Laplacian), its
//! solves' backward error was 2e-15 (largest 5.5e-15) at 5K vertices and 3.5e-14 (largest 1.8e-13)
//! at 80K, and the 80K spectrum at tol 1e-14 kept relative residuals of 1.3e-13 (median 2.7e-14).
//! Refined, they were 1.3e-14 (median 2.2e-16), for 33 % more time.

use faer::sparse::SparseColMatRef;
use faer::{Mat, MatMut, MatRef, Par};

use crate::factor::ShiftInvert;
use crate::operator::{LinearOperator, Mass};

/// Residuals of `(B − σM) x = b`, with the scratch for them.
pub(crate) struct Refinement<'a> {
    b: SparseColMatRef<'a, usize, f64>,
    mass: &'a Mass<'a>,
    sigma: f64,
    /// `‖B − σM‖₁` (bounded by `‖B‖₁ + |σ|·‖M‖₁`).
    a_norm: f64,
    bx: Mat<f64>,
    mx: Mat<f64>,
}

impl<'a> Refinement<'a> {
    /// For `B − σM`, with `b_norm = ‖B‖₁` and `m_norm = ‖M‖₁`.
    pub(crate) fn new(
        b: SparseColMatRef<'a, usize, f64>,
        mass: &'a Mass<'a>,
        sigma: f64,
        b_norm: f64,
        m_norm: f64,
    ) -> Self {
        Refinement {
            b,
            mass,
            sigma,
            a_norm: b_norm + sigma.abs() * m_norm,
            bx: Mat::zeros(0, 0),
            mx: Mat::zeros(0, 0),
        }
    }

    /// `self.bx ← rhs − (B − σM) x`, column by column.
    fn residual(&mut self, rhs: MatRef<'_, f64>, x: MatRef<'_, f64>) {
        let (n, q) = (x.nrows(), x.ncols());
        if self.bx.ncols() != q || self.bx.nrows() != n {
            self.bx = Mat::zeros(n, q);
            self.mx = Mat::zeros(n, q);
        }
        self.b.apply(x, self.bx.as_mut(), Par::Seq);
        self.mass.apply(x, self.mx.as_mut(), Par::Seq);
        let sigma = self.sigma;
        for j in 0..q {
            for i in 0..n {
                self.bx[(i, j)] = rhs[(i, j)] - (self.bx[(i, j)] - sigma * self.mx[(i, j)]);
            }
        }
    }

    /// The largest normwise backward error of the columns of `x` as solutions for `rhs`:
    /// `‖b − (B − σM) x‖₂ / (‖B − σM‖₁ ‖x‖₂ + ‖b‖₂)`.
    pub(crate) fn backward_error(&mut self, rhs: MatRef<'_, f64>, x: MatRef<'_, f64>) -> f64 {
        self.residual(rhs, x);
        let norm = |m: MatRef<'_, f64>, j: usize| m.col(j).norm_l2();
        (0..x.ncols())
            .map(|j| {
                let denominator = self.a_norm * norm(x, j) + norm(rhs, j);
                if denominator > 0.0 {
                    norm(self.bx.as_ref(), j) / denominator
                } else {
                    0.0
                }
            })
            .fold(0.0, f64::max)
    }

    /// One refinement step of `x ≈ (B − σM)⁻¹ rhs` through `factor`.
    pub(crate) fn refine(
        &mut self,
        factor: &ShiftInvert,
        rhs: MatRef<'_, f64>,
        mut x: MatMut<'_, f64>,
        work: &mut Vec<f64>,
    ) {
        self.residual(rhs, x.as_ref());
        factor.solve_block_in_place(self.bx.as_mut(), work);
        for j in 0..x.ncols() {
            for i in 0..x.nrows() {
                x[(i, j)] += self.bx[(i, j)];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::factor::{shifted, SymbolicShiftInvert};
    use crate::random::Normal;
    use crate::solver::tests::path;

    #[test]
    fn refinement_lowers_the_backward_error_of_a_perturbed_solve() {
        let n = 200;
        let b = path(n);
        let mass_values: Vec<f64> = (0..n).map(|i| 1.0 + (i % 3) as f64 * 0.25).collect();
        let mass = Mass::Diagonal(&mass_values);
        // An interior shift (indefinite B − σM: the LDLᵀ path).
        let sigma = 1.3;
        let a = shifted(b.as_ref(), &mass, sigma).unwrap();
        let sym = SymbolicShiftInvert::new(a.symbolic()).unwrap();
        let f = ShiftInvert::new(&sym, a.as_ref(), sigma, false, Par::Seq).unwrap();
        let mut rng = Normal::new(3);
        let rhs = Mat::<f64>::from_fn(n, 4, |_, _| rng.sample());
        let mut x = rhs.clone();
        let mut work = Vec::new();
        f.solve_block_in_place(x.as_mut(), &mut work);
        // Spoil the solution by 1e-6 relative: a badly conditioned factor's error, exaggerated.
        let scale = x.norm_max();
        for j in 0..4 {
            for i in 0..n {
                x[(i, j)] += 1e-6 * scale * rng.sample();
            }
        }
        let m_norm = mass_values.iter().copied().fold(0.0, f64::max);
        let mut r = Refinement::new(b.as_ref(), &mass, sigma, 4.0, m_norm);
        let before = r.backward_error(rhs.as_ref(), x.as_ref());
        assert!(before > 1e-8, "spoilt solve: backward error {before:.2e}");
        r.refine(&f, rhs.as_ref(), x.as_mut(), &mut work);
        let after = r.backward_error(rhs.as_ref(), x.as_ref());
        assert!(
            after < 1e-14,
            "refined: backward error {after:.2e} (from {before:.2e})"
        );
        // Against an independent residual: (B − σM) x − rhs, formed from the assembled A.
        let ax = a.as_ref() * x.as_ref();
        let direct = (&ax - &rhs).norm_max() / rhs.norm_max();
        assert!(direct < 1e-12, "‖Ax − b‖∞/‖b‖∞ = {direct:.2e}");
    }
}
