//! Exact nearest neighbours in descriptor space (blocked GEMM distances, parallel over blocks of
//! source rows) and the rank of a given target for CMC curves.

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par};
use rayon::prelude::*;

use crate::error::MatchError;

const BLOCK: usize = 64;

fn squared_norms(m: MatRef<'_, f64>) -> Vec<f64> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|c| m[(i, c)] * m[(i, c)]).sum())
        .collect()
}

/// Source and target rows of the same dimension, or the error naming both.
pub(crate) fn same_columns(
    source: MatRef<'_, f64>,
    target: MatRef<'_, f64>,
) -> Result<(), MatchError> {
    if source.ncols() != target.ncols() {
        return Err(MatchError::Dimension(format!(
            "descriptors of {} and {} dimensions",
            source.ncols(),
            target.ncols()
        )));
    }
    Ok(())
}

/// The source rows of the ground-truth pairs, in their order.
fn truth_rows(source: MatRef<'_, f64>, truth: &[(usize, usize)]) -> Mat<f64> {
    Mat::from_fn(truth.len(), source.ncols(), |i, c| source[(truth[i].0, c)])
}

/// Calls `f(source_row, distances²)` for every source row, with the squared distances to all
/// target rows in one contiguous slice; results in source order. The distances come from one
/// GEMM per block of source rows, `T Sᵀ` (column-major, so a source's column is contiguous),
/// plus the squared norms, and are never stored for more than one block.
fn for_each_row<R: Send>(
    source: MatRef<'_, f64>,
    target: MatRef<'_, f64>,
    f: impl Fn(usize, &[f64]) -> R + Sync,
) -> Result<Vec<R>, MatchError> {
    same_columns(source, target)?;
    let tn = squared_norms(target);
    let starts: Vec<usize> = (0..source.nrows()).step_by(BLOCK).collect();
    // One GEMM output per worker, reused block after block (no zeroing per block).
    let scratch = || {
        (
            Mat::<f64>::zeros(target.nrows(), BLOCK),
            vec![0.0; target.nrows()],
        )
    };
    let parts: Vec<Vec<R>> = starts
        .par_iter()
        .map_init(scratch, |(buf, d), &r0| {
            let rows = BLOCK.min(source.nrows() - r0);
            let s = source.subrows(r0, rows);
            let sn = squared_norms(s);
            let mut g = buf.as_mut().subcols_mut(0, rows);
            matmul(
                g.as_mut(),
                Accum::Replace,
                target,
                s.transpose(),
                -2.0,
                Par::Seq,
            );
            (0..rows)
                .map(|c| {
                    let col = g.as_ref().col(c);
                    for (j, x) in d.iter_mut().enumerate() {
                        *x = col[j] + sn[c] + tn[j];
                    }
                    f(r0 + c, d)
                })
                .collect()
        })
        .collect();
    Ok(parts.into_iter().flatten().collect())
}

fn check_truth(
    source: MatRef<'_, f64>,
    target: MatRef<'_, f64>,
    truth: &[(usize, usize)],
) -> Result<(), MatchError> {
    match truth
        .iter()
        .find(|&&(s, t)| s >= source.nrows() || t >= target.nrows())
    {
        Some(&(s, t)) => Err(MatchError::Dimension(format!(
            "ground-truth pair ({s}, {t}) outside {} source and {} target rows",
            source.nrows(),
            target.nrows()
        ))),
        None => Ok(()),
    }
}

/// For every source row, the index of the nearest target row (Euclidean; ties to the lower
/// index; rows with NaN never win). Exact, at f32 GEMM speed: distances are screened in single
/// precision with a rounding bound, and the few targets the bound cannot rule out are compared
/// in f64 (see `screened.rs`). An empty target set is an error.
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
    crate::screened::nearest(source, target)
}

/// For each `(source row, true target row)`, the rank (1-based) of the true target among all
/// target rows ordered by descriptor distance to the source row: one more than the number of
/// rows strictly nearer (a true target at a NaN distance ranks last). Exact, from the same
/// screened f32 scores as [`nearest_neighbours`].
pub fn true_ranks(
    source: MatRef<'_, f64>,
    target: MatRef<'_, f64>,
    truth: &[(usize, usize)],
) -> Result<Vec<usize>, MatchError> {
    Ok(nearest_and_true_ranks(source, target, truth)?.1)
}

/// For each `(source row, true target row)`: the nearest target row and the rank (1-based) of
/// the true one — what an evaluation needs for its map and its CMC curve at once, from one
/// screened f32 GEMM: [`nearest_neighbours`] on those rows and [`true_ranks`].
///
/// ```
/// use faer::Mat;
/// let s = Mat::<f64>::from_fn(2, 1, |i, _| i as f64);
/// let t = Mat::<f64>::from_fn(3, 1, |i, _| 1.0 - 0.4 * i as f64);
/// let (nearest, ranks) =
///     asmw_match::nearest_and_true_ranks(s.as_ref(), t.as_ref(), &[(0, 0), (1, 1)]).unwrap();
/// assert_eq!((nearest, ranks), (vec![2, 0], vec![3, 2]));
/// ```
pub fn nearest_and_true_ranks(
    source: MatRef<'_, f64>,
    target: MatRef<'_, f64>,
    truth: &[(usize, usize)],
) -> Result<(Vec<usize>, Vec<usize>), MatchError> {
    check_truth(source, target, truth)?;
    let sub = truth_rows(source, truth);
    let targets: Vec<usize> = truth.iter().map(|&(_, t)| t).collect();
    crate::screened::nearest_and_ranks(sub.as_ref(), target, &targets)
}

/// For every source row, its `r` nearest target rows, nearest first (ties to the lower index).
///
/// ```
/// use faer::Mat;
/// let s = Mat::<f64>::from_fn(1, 1, |_, _| 0.0);
/// let t = Mat::<f64>::from_fn(4, 1, |i, _| [3.0, -1.0, 0.5, 2.0][i]);
/// assert_eq!(asmw_match::top_r(s.as_ref(), t.as_ref(), 3).unwrap(), vec![vec![2, 1, 3]]);
/// ```
pub fn top_r(
    source: MatRef<'_, f64>,
    target: MatRef<'_, f64>,
    r: usize,
) -> Result<Vec<Vec<usize>>, MatchError> {
    let r = r.min(target.nrows());
    for_each_row(source, target, |_, d| {
        let mut idx: Vec<usize> = (0..d.len()).collect();
        let key = |&j: &usize| (if d[j].is_nan() { f64::INFINITY } else { d[j] }, j);
        if r < idx.len() {
            idx.select_nth_unstable_by(r, |a, b| {
                key(a)
                    .partial_cmp(&key(b))
                    .unwrap_or(std::cmp::Ordering::Equal)
            });
            idx.truncate(r);
        }
        idx.sort_by(|a, b| {
            key(a)
                .partial_cmp(&key(b))
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        idx
    })
}

/// Nearest neighbours kept only where they are mutual: `Some(t)` when `t` is the nearest target
/// row of source row `s` and `s` the nearest source row of `t`, else `None`.
///
/// ```
/// use faer::Mat;
/// let s = Mat::<f64>::from_fn(3, 1, |i, _| [0.0, 0.1, 5.0][i]);
/// let t = Mat::<f64>::from_fn(2, 1, |i, _| [0.0, 4.0][i]);
/// assert_eq!(asmw_match::mutual_nearest(s.as_ref(), t.as_ref()).unwrap(), vec![Some(0), None, Some(1)]);
/// ```
pub fn mutual_nearest(
    source: MatRef<'_, f64>,
    target: MatRef<'_, f64>,
) -> Result<Vec<Option<usize>>, MatchError> {
    let forward = nearest_neighbours(source, target)?;
    let backward = nearest_neighbours(target, source)?;
    Ok(forward
        .iter()
        .enumerate()
        .map(|(s, &t)| (backward[t] == s).then_some(t))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn combined_pass_equals_the_two_separate_ones() {
        let mut state = 7u64;
        let mut rnd = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1);
            (state >> 40) as f64 / (1u64 << 24) as f64
        };
        let s = Mat::<f64>::from_fn(600, 5, |_, _| rnd());
        let t = Mat::<f64>::from_fn(700, 5, |_, _| rnd());
        let truth: Vec<(usize, usize)> = (0..600).step_by(3).map(|i| (i, (i * 7) % 700)).collect();
        let (nearest, ranks) = nearest_and_true_ranks(s.as_ref(), t.as_ref(), &truth).unwrap();
        let rows = Mat::<f64>::from_fn(truth.len(), 5, |i, c| s[(truth[i].0, c)]);
        assert_eq!(
            nearest,
            nearest_neighbours(rows.as_ref(), t.as_ref()).unwrap()
        );
        assert_eq!(ranks, true_ranks(s.as_ref(), t.as_ref(), &truth).unwrap());
        assert!(nearest_and_true_ranks(s.as_ref(), t.as_ref(), &[(600, 0)]).is_err());
        assert!(true_ranks(s.as_ref(), t.as_ref(), &[(0, 700)]).is_err());
        // top_r agrees with the ranks: the true target is in the top r exactly when its rank ≤ r.
        let rows5 = Mat::<f64>::from_fn(truth.len(), 5, |i, c| s[(truth[i].0, c)]);
        let top = top_r(rows5.as_ref(), t.as_ref(), 10).unwrap();
        for (k, &(_, j)) in truth.iter().enumerate() {
            assert_eq!(top[k][0], nearest[k]);
            assert_eq!(top[k].contains(&j), ranks[k] <= 10);
        }
        // Against a direct computation.
        let d = |i: usize, j: usize| (0..5).map(|c| (s[(i, c)] - t[(j, c)]).powi(2)).sum::<f64>();
        for (k, &(i, j)) in truth.iter().enumerate().step_by(17) {
            let best = (0..700)
                .min_by(|&a, &b| d(i, a).total_cmp(&d(i, b)))
                .unwrap();
            assert_eq!(nearest[k], best);
            assert_eq!(
                ranks[k],
                1 + (0..700).filter(|&x| d(i, x) < d(i, j)).count()
            );
        }
    }
}
