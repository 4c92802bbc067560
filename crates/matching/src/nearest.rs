//! Exact nearest neighbours in descriptor space (blocked GEMM distances, parallel over blocks of
//! source rows) and the rank of a given target for CMC curves.

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par};
use rayon::prelude::*;

use crate::error::MatchError;

const BLOCK: usize = 256;

fn squared_norms(m: MatRef<'_, f64>) -> Vec<f64> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|c| m[(i, c)] * m[(i, c)]).sum())
        .collect()
}

/// Calls `f(first_row, distances²)` for blocks of source rows: distances² is rows × N_target.
fn for_distance_blocks(
    source: MatRef<'_, f64>,
    target: MatRef<'_, f64>,
    f: impl Fn(usize, &Mat<f64>) -> Vec<usize> + Sync,
) -> Result<Vec<usize>, MatchError> {
    if source.ncols() != target.ncols() {
        return Err(MatchError::Dimension(format!(
            "descriptors of {} and {} dimensions",
            source.ncols(),
            target.ncols()
        )));
    }
    let tn = squared_norms(target);
    let starts: Vec<usize> = (0..source.nrows()).step_by(BLOCK).collect();
    let parts: Vec<Vec<usize>> = starts
        .par_iter()
        .map(|&r0| {
            let rows = BLOCK.min(source.nrows() - r0);
            let s = source.subrows(r0, rows);
            let sn = squared_norms(s);
            let mut d = Mat::<f64>::zeros(rows, target.nrows());
            matmul(
                d.as_mut(),
                Accum::Replace,
                s,
                target.transpose(),
                -2.0,
                Par::Seq,
            );
            for i in 0..rows {
                for j in 0..target.nrows() {
                    d[(i, j)] += sn[i] + tn[j];
                }
            }
            f(r0, &d)
        })
        .collect();
    Ok(parts.into_iter().flatten().collect())
}

/// For every source row, the index of the nearest target row (Euclidean; ties to the lower
/// index; rows with NaN never win).
///
/// ```
/// use faer::Mat;
/// let s = Mat::<f64>::from_fn(2, 1, |i, _| i as f64);
/// let t = Mat::<f64>::from_fn(3, 1, |i, _| 1.0 - 0.4 * i as f64);
/// assert_eq!(asmw_match::nearest_neighbours(s.as_ref(), t.as_ref()).unwrap(), vec![2, 0]);
/// ```
pub fn nearest_neighbours(
    source: MatRef<'_, f64>,
    target: MatRef<'_, f64>,
) -> Result<Vec<usize>, MatchError> {
    for_distance_blocks(source, target, |_, d| {
        (0..d.nrows())
            .map(|i| {
                let mut best = (f64::INFINITY, 0usize);
                for j in 0..d.ncols() {
                    let x = d[(i, j)];
                    if x < best.0 {
                        best = (x, j);
                    }
                }
                best.1
            })
            .collect()
    })
}

/// For each `(source row, true target row)`, the rank (1-based) of the true target among all
/// target rows ordered by descriptor distance to the source row.
pub fn true_ranks(
    source: MatRef<'_, f64>,
    target: MatRef<'_, f64>,
    truth: &[(usize, usize)],
) -> Result<Vec<usize>, MatchError> {
    // Rows of the source that appear in the truth, in order.
    let rows: Vec<usize> = truth.iter().map(|&(s, _)| s).collect();
    let sub = Mat::<f64>::from_fn(rows.len(), source.ncols(), |i, c| source[(rows[i], c)]);
    for_distance_blocks(sub.as_ref(), target, |r0, d| {
        (0..d.nrows())
            .map(|i| {
                let t = truth[r0 + i].1;
                let dt = d[(i, t)];
                1 + (0..d.ncols()).filter(|&j| d[(i, j)] < dt).count()
            })
            .collect()
    })
}
