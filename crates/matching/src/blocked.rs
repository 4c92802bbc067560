//! Many small operators at once: `O_q = Σ_r L[r, :]ᵀ R_q[r, :]` (k_l × k_r each) for q = 1…p,
//! summed over the rows r of a mesh (vertices or faces) in blocks that stay in cache. Each block's
//! rows are written by the caller, `[R_1 … R_p]` side by side, so one GEMM per block serves
//! every q; runs of blocks go to a fixed number of parallel tasks, each summing into its own
//! accumulator, and the tasks' sums are added in order (so the bits do not depend on the threads).

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatMut, Par};
use rayon::prelude::*;

/// Rows per block: a block's `[R_1 … R_p]` (rows × k_r·p f64) is about L2-sized for k_r·p ≈ 1,500.
const ROWS: usize = 64;
/// Tasks the blocks are split into (whatever the thread count).
const TASKS: usize = 8;

/// `[O_1, …, O_p]` for `rows` rows. `fill(r0, left, right)` writes rows `r0 .. r0 + left.nrows()`
/// of L (`left`, rows × k_l) and of every R_q (`right`, rows × k_r·p, R_q in columns
/// `q·k_r .. (q+1)·k_r`); both arrive zeroed.
pub(crate) fn operators(
    rows: usize,
    k_l: usize,
    k_r: usize,
    p: usize,
    fill: impl Fn(usize, MatMut<'_, f64>, MatMut<'_, f64>) + Sync,
) -> Vec<Mat<f64>> {
    let width = k_r * p;
    let blocks = rows.div_ceil(ROWS);
    // A fixed number of tasks, each with its own buffers and accumulator over a contiguous run
    // of blocks, summed in order: the result does not depend on the number of threads.
    let per = blocks.div_ceil(TASKS).max(1);
    let parts: Vec<Mat<f64>> = (0..blocks.div_ceil(per))
        .into_par_iter()
        .map(|t| {
            let mut acc = Mat::<f64>::zeros(k_l, width);
            let mut left = Mat::<f64>::zeros(ROWS, k_l);
            let mut right = Mat::<f64>::zeros(ROWS, width);
            for b in t * per..((t + 1) * per).min(blocks) {
                let r0 = b * ROWS;
                let nb = ROWS.min(rows - r0);
                left.fill(0.0);
                right.fill(0.0);
                fill(
                    r0,
                    left.as_mut().subrows_mut(0, nb),
                    right.as_mut().subrows_mut(0, nb),
                );
                matmul(
                    acc.as_mut(),
                    Accum::Add,
                    left.as_ref().subrows(0, nb).transpose(),
                    right.as_ref().subrows(0, nb),
                    1.0,
                    Par::Seq,
                );
            }
            acc
        })
        .collect();
    let mut total = Mat::<f64>::zeros(k_l, width);
    for part in &parts {
        total += part;
    }
    (0..p)
        .map(|q| total.subcols(q * k_r, k_r).to_owned())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equals_the_products_of_whole_matrices() {
        let (n, kl, kr, p) = (203, 4, 3, 5);
        let l = Mat::from_fn(n, kl, |i, c| ((i * 3 + c * 7) as f64 * 0.11).sin());
        let r: Vec<Mat<f64>> = (0..p)
            .map(|q| Mat::from_fn(n, kr, |i, c| ((i + 5 * c + 11 * q) as f64 * 0.23).cos()))
            .collect();
        let ops = operators(n, kl, kr, p, |r0, mut left, mut right| {
            for i in 0..left.nrows() {
                for c in 0..kl {
                    left[(i, c)] = l[(r0 + i, c)];
                }
                for q in 0..p {
                    for c in 0..kr {
                        right[(i, q * kr + c)] = r[q][(r0 + i, c)];
                    }
                }
            }
        });
        assert_eq!(ops.len(), p);
        for q in 0..p {
            let expect = l.transpose() * &r[q];
            assert!((&ops[q] - &expect).norm_max() < 1e-12 * expect.norm_max().max(1.0));
        }
    }
}
