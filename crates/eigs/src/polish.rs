//! Rayleigh–Ritz polish of a converged eigenbasis Φ: one application of `(B − σM)⁻¹M`, then
//! the Rayleigh–Ritz projection of the pencil (B, M) itself onto the image.
//!
//! The Lanczos iteration measures convergence in the shift-inverted problem: what is left in a
//! Ritz vector is mostly high-frequency content (eigenvectors with λ far above σ) at about the
//! tolerance, which `B` amplifies in `‖Bφ − λMφ‖`. One more application of the operator damps
//! each such component by `(λ − σ)/(λ_j − σ)`; projecting `B` and `M` (applied exactly, not
//! through the factor) onto the image then separates the wanted pairs again, including those
//! that the operator step mixed (nearer σ, their components grow).

use faer::sparse::SparseColMatRef;
use faer::{Mat, MatMut, MatRef, Par};

use crate::dense::dense_pencil_lower;
use crate::factor::ShiftInvert;
use crate::lanczos::rotate_in_place;
use crate::operator::Mass;
use crate::solver::lower_projections;

/// Columns per block of solves and sparse products.
const BLOCK: usize = 16;

/// The polished basis of `x` (n × k, column-major, M-orthonormal), or `None` when the image
/// is numerically rank-deficient or not finite. Ritz values are left to the caller (the
/// Rayleigh quotients of the returned columns, which come in ascending order of λ).
pub(crate) fn polish(
    factor: &ShiftInvert,
    b: SparseColMatRef<'_, usize, f64>,
    mass: &Mass<'_>,
    x: MatRef<'_, f64>,
    par: Par,
) -> Option<Vec<f64>> {
    let (n, k) = (x.nrows(), x.ncols());
    if k == 0 {
        return Some(Vec::new());
    }
    // W = (B − σM)⁻¹ M X, each column scaled to unit M-norm.
    let mut w = vec![0.0; n * k];
    let mut work = Vec::new();
    let mut c0 = 0;
    while c0 < k {
        let bw = BLOCK.min(k - c0);
        let mut block = MatMut::from_column_major_slice_mut(&mut w[n * c0..n * (c0 + bw)], n, bw);
        mass.apply(x.subcols(c0, bw), block.as_mut(), par);
        factor.solve_block_in_place(block, &mut work);
        c0 += bw;
    }
    let mut one = Mat::<f64>::zeros(n, 1);
    for j in 0..k {
        let col = &mut w[n * j..n * (j + 1)];
        mass.apply(
            MatRef::from_column_major_slice(col, n, 1),
            one.as_mut(),
            par,
        );
        let norm2: f64 = col.iter().zip(one.col(0).iter()).map(|(a, b)| a * b).sum();
        if !(norm2.is_finite() && norm2 > 0.0) {
            return None;
        }
        let inv = norm2.sqrt().recip();
        col.iter_mut().for_each(|v| *v *= inv);
    }
    // Lower triangles of G = Wᵀ M W and H = Wᵀ B W.
    let wv = MatRef::from_column_major_slice(&w, n, k);
    let (g, h) = lower_projections(b, mass, &[wv], par);
    // H y = θ G y; a G whose Cholesky pivots spread by 10⁶ means W lost rank.
    let (_, y) = dense_pencil_lower(&h, &g, 1e-6, par).ok()?;
    rotate_in_place(&mut w, n, k, y.as_ref(), par);
    w.iter().all(|v| v.is_finite()).then_some(w)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::factor::{shifted, SymbolicShiftInvert};
    use crate::random::Normal;
    use faer::sparse::{SparseColMat, Triplet};

    /// B = diag(1, 2, …, n), M = diag(m): the eigenvectors are the unit vectors scaled by
    /// m^(−1/2), with λ_i = (i + 1)/m_i.
    fn diagonal(n: usize, mass: &[f64]) -> (SparseColMat<usize, f64>, Vec<f64>) {
        let t: Vec<_> = (0..n).map(|i| Triplet::new(i, i, (i + 1) as f64)).collect();
        let b = SparseColMat::try_new_from_triplets(n, n, &t).unwrap();
        let lam = (0..n).map(|i| (i + 1) as f64 / mass[i]).collect();
        (b, lam)
    }

    #[test]
    fn polish_removes_high_modes_and_unmixes_the_wanted_ones() {
        let (n, k) = (400, 20);
        // Slowly growing mass: λ_i = (i + 1)/m_i still increases with i.
        let mass: Vec<f64> = (0..n).map(|i| 1.0 + 0.1 * i as f64 / n as f64).collect();
        let (b, lam) = diagonal(n, &mass);
        // Exact basis, then every column mixed with the other wanted ones (1e-4) and with
        // modes 200.. (1e-6): what a converged Krylov basis looks like, much exaggerated.
        let mut rng = Normal::new(7);
        let x = Mat::<f64>::from_fn(n, k, |i, j| {
            let exact = if i == j { mass[i].powf(-0.5) } else { 0.0 };
            let noise = if i < k && i != j {
                1e-4
            } else if i >= 200 {
                1e-6
            } else {
                0.0
            };
            exact + noise * rng.sample()
        });
        let mv = Mass::Diagonal(&mass);
        let a = shifted(b.as_ref(), &mv, -0.5).unwrap();
        let sym = SymbolicShiftInvert::new(a.symbolic()).unwrap();
        let f = ShiftInvert::new(&sym, a.as_ref(), -0.5, true, Par::Seq).unwrap();
        let high = |j: usize| (200..n).map(|r| x[(r, j)].abs()).fold(0.0, f64::max);
        let out = polish(&f, b.as_ref(), &mv, x.as_ref(), Par::Seq).unwrap();
        let y = MatRef::from_column_major_slice(&out, n, k);
        // M-orthonormal, ascending, and each column the exact eigenvector up to sign: the
        // wanted mixing is undone (Rayleigh–Ritz), the high modes damped by
        // (λ_i + ½)/(λ_j + ½) in one step.
        for i in 0..k {
            for j in 0..k {
                let g: f64 = (0..n).map(|r| y[(r, i)] * mass[r] * y[(r, j)]).sum();
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((g - want).abs() < 1e-12, "gram ({i}, {j}) = {g}");
            }
            let sign = y[(i, i)].signum();
            let err: f64 = (0..n)
                .map(|r| {
                    let exact = if r == i { mass[r].powf(-0.5) } else { 0.0 };
                    (sign * y[(r, i)] - exact).abs()
                })
                .fold(0.0, f64::max);
            let bound = 1.5 * (lam[i] + 0.5) / (lam[200] + 0.5) * high(i);
            assert!(
                err < bound,
                "column {i} off the eigenvector by {err} (bound {bound})"
            );
            let rq: f64 = (0..n).map(|r| y[(r, i)] * y[(r, i)] * (r + 1) as f64).sum();
            assert!(
                (rq - lam[i]).abs() < 1e-9 * lam[i],
                "value {i}: {rq} vs {}",
                lam[i]
            );
        }
    }

    #[test]
    fn a_rank_deficient_basis_is_refused() {
        let n = 60;
        let mass = vec![1.0; n];
        let (b, _) = diagonal(n, &mass);
        let x = Mat::<f64>::from_fn(n, 3, |i, _| if i == 0 { 1.0 } else { 0.0 });
        let mv = Mass::Diagonal(&mass);
        let a = shifted(b.as_ref(), &mv, -0.5).unwrap();
        let sym = SymbolicShiftInvert::new(a.symbolic()).unwrap();
        let f = ShiftInvert::new(&sym, a.as_ref(), -0.5, true, Par::Seq).unwrap();
        assert!(polish(&f, b.as_ref(), &mv, x.as_ref(), Par::Seq).is_none());
    }
}
