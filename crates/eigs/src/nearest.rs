//! The eigenvalues of `B φ = λ M φ` nearest a shift σ, estimated by a few steps of subspace
//! iteration with `(B − σM)⁻¹ M` on a small block: where σ lies among its neighbours.

use faer::{Mat, MatRef, Par, Side};

use crate::factor::ShiftInvert;
use crate::lanczos::block_qr;
use crate::operator::Mass;
use crate::random::Normal;

/// Vectors in the block.
pub(crate) const WIDTH: usize = 4;

/// Applications of the operator to the block.
pub(crate) const STEPS: usize = 4;

/// Solves made by one [`nearest_eigenvalues`].
pub(crate) const SOLVES: usize = WIDTH * STEPS;

/// The [`WIDTH`] Ritz values λ of the block after [`STEPS`] applications, nearest σ first, or
/// `None` when the iteration breaks down (a non-finite vector). The block is re-orthonormalised
/// after each step as the Lanczos start block is (`lanczos::block_qr`). The nearest is
/// accurate when it lies much nearer σ than the next (the case that matters here); the others
/// are rougher estimates of the following neighbours.
pub(crate) fn nearest_eigenvalues(
    factor: &ShiftInvert,
    mass: &Mass<'_>,
    n: usize,
    seed: u64,
) -> Option<Vec<f64>> {
    let mut rng = Normal::new(seed ^ 0x4E45_4152);
    let mut q = Mat::<f64>::from_fn(n, WIDTH, |_, _| rng.sample());
    let mut w = Mat::<f64>::zeros(n, WIDTH);
    let mut work = Vec::new();
    let none = MatRef::from_column_major_slice(&[], n, 0);
    block_qr(none, &mut q, mass, &mut rng, Par::Seq);
    for step in 0..STEPS {
        mass.apply(q.as_ref(), w.as_mut(), Par::Seq);
        factor.solve_block_in_place(w.as_mut(), &mut work);
        if step + 1 == STEPS {
            break;
        }
        if !w.as_ref().is_all_finite() {
            return None;
        }
        std::mem::swap(&mut q, &mut w);
        block_qr(none, &mut q, mass, &mut rng, Par::Seq);
    }
    // Rayleigh–Ritz: H = Qᵀ M (Op Q).
    let mut mw = Mat::<f64>::zeros(n, WIDTH);
    mass.apply(w.as_ref(), mw.as_mut(), Par::Seq);
    let h = Mat::<f64>::from_fn(WIDTH, WIDTH, |i, j| {
        0.5 * (dot(q.as_ref(), i, mw.as_ref(), j) + dot(q.as_ref(), j, mw.as_ref(), i))
    });
    if !h.as_ref().is_all_finite() {
        return None;
    }
    let evd = h.self_adjoint_eigen(Side::Lower).ok()?;
    let sigma = factor.sigma();
    let mut mu: Vec<f64> = (0..WIDTH).map(|i| evd.S()[i]).collect();
    mu.sort_by(|a, b| b.abs().total_cmp(&a.abs()));
    let out: Vec<f64> = mu.iter().map(|&m| sigma + 1.0 / m).collect();
    out.iter().all(|v| v.is_finite()).then_some(out)
}

fn dot(x: MatRef<'_, f64>, i: usize, y: MatRef<'_, f64>, j: usize) -> f64 {
    x.col(i)
        .iter()
        .zip(y.col(j).iter())
        .map(|(a, b)| a * b)
        .sum()
}
