//! Repair of the pairs that the polish leaves standing out: the Rayleigh–Ritz projection of the
//! pencil (B, M) onto `[Φ, W]`, where `W` is `(B − σ_S M)⁻¹ M Φ_S` for the outliers `S`
//! (σ_S their mean eigenvalue, refined solves), with its part in span Φ removed.
//!
//! Why: a polish step through `(B − σ₀M)⁻¹M` with σ₀ below the spectrum damps a mode λ_j in
//! φ_i only by `(λ_i − σ₀)/(λ_j − σ₀)`; what is left in the outliers are modes 1.5–3 times
//! their own λ (measured on FAUST_r's 5K vertices), which it barely touches. Shifted to the
//! outliers, the same solve amplifies each outlier's own eigenvector over those modes by
//! hundreds; projected out of span Φ, the image keeps just the directions Φ lacks.

use faer::linalg::matmul::matmul;
use faer::linalg::solvers::DenseSolveCore;
use faer::sparse::SparseColMatRef;
use faer::{Accum, Mat, MatMut, MatRef, Par};

use crate::dense::dense_pencil_lower;
use crate::factor::ShiftInvert;
use crate::lanczos::block_qr;
use crate::operator::Mass;
use crate::random::Normal;
use crate::refine::Refinement;
use crate::solver::lower_projections;

/// A repair found by [`repair`]: the complement `w` (n × s, M-orthonormal and M-orthogonal
/// to Φ) and the Rayleigh–Ritz rotation `y` ((k + s) × k) of `[Φ, w]`, ascending. The
/// repaired basis is `Φ·y[..k] + w·y[k..]`; it is never stored beside Φ as a whole.
pub(crate) struct Repair {
    w: Mat<f64>,
    y: Mat<f64>,
}

/// Rows per block of the in-place update.
const ROWS: usize = 256;

impl Repair {
    /// `x ← x·y[..k] + w·y[k..]`, a block of rows at a time (no second n × k matrix).
    pub(crate) fn apply_in_place(&self, x: MatMut<'_, f64>, par: Par) {
        let (k, s) = (x.ncols(), self.w.ncols());
        let top = self.y.as_ref().subrows(0, k).to_owned();
        let bottom = self.y.as_ref().subrows(k, s).to_owned();
        self.rows_in_place(x, top.as_ref(), bottom.as_ref(), par);
    }

    /// Undoes [`Repair::apply_in_place`]: `x ← (x − w·y[k..])·y[..k]⁻¹` (y[..k] is within
    /// rounding of orthogonal: the repair adds only small parts of w). `None` when y[..k] is
    /// numerically singular.
    pub(crate) fn undo_in_place(&self, x: MatMut<'_, f64>, par: Par) -> Option<()> {
        let (k, s) = (x.ncols(), self.w.ncols());
        let top = self.y.as_ref().subrows(0, k).to_owned();
        let inverse = top.partial_piv_lu().inverse();
        if !(0..k).all(|j| inverse.col(j).iter().all(|v| v.is_finite())) {
            return None;
        }
        // (x − w·y_bot)·T⁻¹ = x·T⁻¹ + w·(−y_bot·T⁻¹).
        let mut bottom = Mat::<f64>::zeros(s, k);
        let y_bot = self.y.as_ref().subrows(k, s);
        matmul(
            bottom.as_mut(),
            Accum::Replace,
            y_bot,
            inverse.as_ref(),
            -1.0,
            par,
        );
        self.rows_in_place(x, inverse.as_ref(), bottom.as_ref(), par);
        Some(())
    }

    /// `x ← x·top + w·bottom`, a block of rows at a time.
    fn rows_in_place(
        &self,
        mut x: MatMut<'_, f64>,
        top: MatRef<'_, f64>,
        bottom: MatRef<'_, f64>,
        par: Par,
    ) {
        let (n, k) = (x.nrows(), x.ncols());
        let mut tmp = Mat::<f64>::zeros(ROWS.min(n), k);
        let mut r0 = 0;
        while r0 < n {
            let rows = ROWS.min(n - r0);
            let mut t = tmp.as_mut().subrows_mut(0, rows);
            let block = x.as_ref().subrows(r0, rows);
            matmul(t.as_mut(), Accum::Replace, block, top, 1.0, par);
            let w = self.w.as_ref().subrows(r0, rows);
            matmul(t.as_mut(), Accum::Add, w, bottom, 1.0, par);
            x.as_mut().subrows_mut(r0, rows).copy_from(t.as_ref());
            r0 += rows;
        }
    }
}

/// The Rayleigh–Ritz repair of `x` (n × k, M-orthonormal) for the pairs `outliers`, or `None`
/// when the enlarged basis is numerically rank-deficient or not finite. `factor` is the
/// factorisation of `B − σ_S M`; `norms` are `‖B‖₁` and `‖M‖₁` (for the refinement). Besides
/// `x`, about n × 4|S| values are alive at once.
pub(crate) fn repair(
    factor: &ShiftInvert,
    norms: (f64, f64),
    b: SparseColMatRef<'_, usize, f64>,
    mass: &Mass<'_>,
    x: MatRef<'_, f64>,
    outliers: &[usize],
    par: Par,
) -> Option<Repair> {
    let (n, k, s) = (x.nrows(), x.ncols(), outliers.len());
    if s == 0 || k == 0 {
        return None;
    }
    let mut w = {
        // W = (B − σ_S M)⁻¹ M Φ_S, refined; the temporaries end with this block.
        let xs = Mat::<f64>::from_fn(n, s, |i, j| x[(i, outliers[j])]);
        let mut rhs = Mat::<f64>::zeros(n, s);
        mass.apply(xs.as_ref(), rhs.as_mut(), par);
        drop(xs);
        let mut w = rhs.clone();
        let mut work = Vec::new();
        factor.solve_block_in_place(w.as_mut(), &mut work);
        let mut refinement = Refinement::new(b, mass, factor.sigma(), norms.0, norms.1);
        refinement.refine(factor, rhs.as_ref(), w.as_mut(), &mut work);
        // Its part outside span Φ (twice: what is left is ~1e-13 of it).
        let mut c = Mat::<f64>::zeros(k, s);
        for _ in 0..2 {
            mass.apply(w.as_ref(), rhs.as_mut(), par);
            matmul(
                c.as_mut(),
                Accum::Replace,
                x.transpose(),
                rhs.as_ref(),
                1.0,
                par,
            );
            matmul(w.as_mut(), Accum::Add, x, c.as_ref(), -1.0, par);
        }
        w
    };
    let scale = w.norm_max();
    if !(scale.is_finite() && scale > 0.0) {
        return None;
    }
    let mut rng = Normal::new(0x5EED ^ s as u64);
    block_qr(x, &mut w, mass, &mut rng, par);
    // Lower triangles of Zᵀ M Z and Zᵀ B Z for Z = [Φ, W].
    let (g, h) = lower_projections(b, mass, &[x, w.as_ref()], par);
    let (_, y) = dense_pencil_lower(&h, &g, 1e-6, par).ok()?;
    let y = y.as_ref().subcols(0, k).to_owned();
    let finite = (0..k).all(|j| y.col(j).iter().all(|v| v.is_finite()));
    finite.then_some(Repair { w, y })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::factor::{shifted, SymbolicShiftInvert};
    use faer::sparse::{SparseColMat, Triplet};

    /// B = diag(1, 2, …, n), M = I. A basis of the first k unit vectors with outlier column
    /// `bad` mixed 1e-6 with modes just above the wanted range (k + 5 … k + 25): the kind of
    /// error a step through (B − σ₀M)⁻¹M below the spectrum barely damps. The repair with σ_S
    /// near λ_bad must cut its residual a hundredfold and keep the basis orthonormal and the
    /// values exact.
    #[test]
    fn repair_removes_near_modes_from_an_outlier() {
        let (n, k, bad) = (300, 40, 31);
        let t: Vec<_> = (0..n).map(|i| Triplet::new(i, i, (i + 1) as f64)).collect();
        let b = SparseColMat::try_new_from_triplets(n, n, &t).unwrap();
        let mut x = Mat::<f64>::from_fn(n, k, |i, j| if i == j { 1.0 } else { 0.0 });
        for r in k + 5..k + 25 {
            x[(r, bad)] = 1e-6 * (1.0 + (r % 7) as f64 / 7.0);
        }
        let norm = x.col(bad).norm_l2();
        for r in 0..n {
            x[(r, bad)] /= norm;
        }
        let mass = Mass::Identity;
        let sigma = bad as f64 + 1.0 + 0.3;
        let a = shifted(b.as_ref(), &mass, sigma).unwrap();
        let sym = SymbolicShiftInvert::new(a.symbolic()).unwrap();
        let f = ShiftInvert::new(&sym, a.as_ref(), sigma, false, Par::Seq).unwrap();
        let fix = repair(
            &f,
            (n as f64, 1.0),
            b.as_ref(),
            &mass,
            x.as_ref(),
            &[bad],
            Par::Seq,
        )
        .unwrap();
        // Applied in place, and undone to the original within rounding.
        let mut y = x.clone();
        fix.apply_in_place(y.as_mut(), Par::Seq);
        let mut back = y.clone();
        fix.undo_in_place(back.as_mut(), Par::Seq).unwrap();
        let undo_error = (&back - &x).norm_max();
        assert!(undo_error < 1e-12, "undo: {undo_error:.2e}");
        let y = y.as_ref();
        // ‖Bφ − λφ‖ of each column (M = I), before and after.
        let residual = |v: MatRef<'_, f64>, j: usize| {
            let lam: f64 = (0..n).map(|r| (r + 1) as f64 * v[(r, j)] * v[(r, j)]).sum();
            (0..n)
                .map(|r| (((r + 1) as f64 - lam) * v[(r, j)]).powi(2))
                .sum::<f64>()
                .sqrt()
        };
        let before = residual(x.as_ref(), bad);
        let after = (0..k).map(|j| residual(y, j)).fold(0.0, f64::max);
        // Measured 1.6e-4 → 5.0e-7. One polish step from below the spectrum would divide it
        // by (λ_j + ½)/(λ_bad + ½) ≈ 1.4–2 only.
        assert!(after < 1e-2 * before, "{before:.2e} -> {after:.2e}");
        // Still M-orthonormal, and the values ascend (the wanted pairs, in order).
        for i in 0..k {
            for j in 0..k {
                let d: f64 = (0..n).map(|r| y[(r, i)] * y[(r, j)]).sum();
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((d - want).abs() < 1e-12, "gram ({i}, {j}) = {d}");
            }
            let lam: f64 = (0..n).map(|r| (r + 1) as f64 * y[(r, i)].powi(2)).sum();
            assert!((lam - (i + 1) as f64).abs() < 1e-9, "λ_{i} = {lam}");
        }
    }
}
