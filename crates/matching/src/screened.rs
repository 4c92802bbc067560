//! Exact nearest neighbours, and the ranks of given targets, at single-precision speed: the
//! distances are screened by an f32 GEMM (twice the throughput of f64, half the memory traffic),
//! every target that a rounding bound cannot rule out is kept, and the kept few are compared in
//! f64 directly, Σ (q − p)² (divided by the largest entry when the squares overflow).
//!
//! Why it is exact. For a query q and target p_j the GEMM computes s_j = ‖p_j‖² − 2 q·p_j (the
//! query's own ‖q‖² does not change the order), as one dot product of length k + 1 of the
//! augmented rows `[p_j, ‖p_j‖²]` and `[−2q, 1]`. After both sides are divided by their largest
//! entry (which changes no order and keeps every square in range), the f32 value s̃_j differs from
//! the real s_j by at most
//!
//! ```text
//! B = (γ_{k+1} + 3u) (2 ‖q‖ P + P²),   u = 2⁻²⁴,  γ_m = m u / (1 − m u),  P = max_j ‖p_j‖
//! ```
//!
//! (γ_{k+1} bounds any order of summation of the length-(k+1) dot product, with or without FMA;
//! 3u covers the rounding of q, p and ‖p‖² to f32). So the true nearest target has s̃ ≤ min s̃ + 2B
//! and every target above that threshold is farther than it: those at or below are the
//! candidates, and the f64 comparison among them decides, ties to the lower index. A rank counts
//! the same way: targets more than 2B below the true target's score are nearer, those more than
//! 2B above are not, and the f64 comparison decides the rest.

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatMut, MatRef, Par};
use rayon::prelude::*;

use crate::error::MatchError;

/// Query rows per GEMM block: the block's scores (targets × BLOCK f32) stay near the core's L2.
const BLOCK: usize = 64;
/// Score buffers up to this many f32 stay with their thread for the next block or call.
const KEEP: usize = 4 << 20;

thread_local! {
    static SCORES: std::cell::RefCell<Vec<f32>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// f32 lanes per vectorised pass.
const LANES: usize = 16;

/// `[x / scale, …, extra]` rows as an f32 matrix with one more column (`extra` per row), built
/// a column at a time (each column of `m` read once, in order).
fn augmented(
    m: MatRef<'_, f64>,
    scale: f64,
    factor: f64,
    extra: impl Fn(usize) -> f32,
) -> Mat<f32> {
    let (n, k) = m.shape();
    let mut out = Mat::<f32>::zeros(n, k + 1);
    for c in 0..k {
        for (o, &x) in out.col_mut(c).iter_mut().zip(m.col(c).iter()) {
            *o = (factor * x / scale) as f32;
        }
    }
    for (i, o) in out.col_mut(k).iter_mut().enumerate() {
        *o = extra(i);
    }
    out
}

/// Σ_c (m_ic / scale)² for every row i, summed over the columns in order (as a row's own sum
/// would be), a column at a time.
fn row_norms2(m: MatRef<'_, f64>, scale: f64) -> Vec<f64> {
    let mut out = vec![0.0; m.nrows()];
    for c in 0..m.ncols() {
        for (o, &x) in out.iter_mut().zip(m.col(c).iter()) {
            *o += (x / scale).powi(2);
        }
    }
    out
}

/// The largest |entry| among `x`'s finite entries (0 when there is none), in lanes.
struct LargestFinite<'a>(&'a [f64]);

impl pulp::WithSimd for LargestFinite<'_> {
    type Output = f64;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> f64 {
        const L: usize = 8;
        let mut m = [0.0f64; L];
        let mut chunks = self.0.chunks_exact(L);
        for ch in &mut chunks {
            for l in 0..L {
                let a = ch[l].abs();
                // NaN and ±∞ fail the test and leave the lane as it was.
                m[l] = if a < f64::INFINITY && a > m[l] {
                    a
                } else {
                    m[l]
                };
            }
        }
        let mut big = 0.0f64;
        for &x in chunks.remainder().iter().chain(m.iter()) {
            let a = x.abs();
            if a < f64::INFINITY && a > big {
                big = a;
            }
        }
        big
    }
}

/// The largest finite |entry| of both matrices (1 when there is none).
fn largest(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> f64 {
    let arch = pulp::Arch::new();
    let mut big = 0.0f64;
    for m in [a, b] {
        for c in 0..m.ncols() {
            let col = m.col(c);
            let here = match col.try_as_col_major() {
                Some(x) => arch.dispatch(LargestFinite(x.as_slice())),
                None => col
                    .iter()
                    .map(|x| x.abs())
                    .filter(|a| *a < f64::INFINITY)
                    .fold(0.0, f64::max),
            };
            big = big.max(here);
        }
    }
    if big > 0.0 && big.is_finite() {
        big
    } else {
        1.0
    }
}

/// Scores per span: the nearest neighbour's candidates lie in the spans whose minimum is
/// within the threshold, usually one or two of them, so only those are read a second time.
const SPAN: usize = 64;

/// The minimum of a column of scores (NaN never the minimum; +∞ when all are NaN), and in
/// `mins` the minimum of each [`SPAN`] of it.
struct SpanMins<'a> {
    scores: &'a [f32],
    mins: &'a mut Vec<f32>,
}

impl pulp::WithSimd for SpanMins<'_> {
    type Output = f32;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> f32 {
        self.mins.clear();
        let mut best = f32::INFINITY;
        for span in self.scores.chunks(SPAN) {
            let mut m = [f32::INFINITY; LANES];
            let mut chunks = span.chunks_exact(LANES);
            for ch in &mut chunks {
                for l in 0..LANES {
                    m[l] = m[l].min(ch[l]);
                }
            }
            let mut here = chunks
                .remainder()
                .iter()
                .fold(f32::INFINITY, |a, &x| a.min(x));
            for x in m {
                here = here.min(x);
            }
            self.mins.push(here);
            best = best.min(here);
        }
        best
    }
}

/// Counts the scores below `lower` and calls `between(j)` for every j with
/// `lower ≤ scores[j] ≤ upper`, in order (chunks tested branch-free; NaN in neither): the
/// ambiguous targets of a rank.
struct Between<'a, F: FnMut(usize)> {
    scores: &'a [f32],
    lower: f32,
    upper: f32,
    between: F,
}

impl<F: FnMut(usize)> pulp::WithSimd for Between<'_, F> {
    type Output = usize;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(mut self, _simd: S) -> usize {
        let (lo, hi) = (self.lower, self.upper);
        let mut below = [0u32; LANES];
        let mut chunks = self.scores.chunks_exact(LANES);
        let mut base = 0;
        for ch in &mut chunks {
            let mut any = false;
            for (l, &x) in ch.iter().enumerate() {
                below[l] += u32::from(x < lo);
                any |= x >= lo && x <= hi;
            }
            if any {
                for (l, &x) in ch.iter().enumerate() {
                    if x >= lo && x <= hi {
                        (self.between)(base + l);
                    }
                }
            }
            base += LANES;
        }
        let mut count: usize = below.iter().map(|&c| c as usize).sum();
        for (l, &x) in chunks.remainder().iter().enumerate() {
            count += usize::from(x < lo);
            if x >= lo && x <= hi {
                (self.between)(base + l);
            }
        }
        count
    }
}

/// `x` rounded to an f32 never below it (a margin of 4 ulp and the smallest normal).
fn up(x: f64) -> f32 {
    (x + x.abs() * 4.0 * f64::from(f32::EPSILON) + f64::from(f32::MIN_POSITIVE)) as f32
}

/// `x` rounded to an f32 never above it.
fn down(x: f64) -> f32 {
    -up(-x)
}

/// Σ ((a_c − b_c) / scale)² in f64 over rows `i` of `a` and `j` of `b` (`scale` 1 unless the
/// squares overflow).
fn distance(a: MatRef<'_, f64>, i: usize, b: MatRef<'_, f64>, j: usize, scale: f64) -> f64 {
    (0..a.ncols())
        .map(|c| ((a[(i, c)] - b[(j, c)]) / scale).powi(2))
        .sum()
}

/// For every source row, the index of the nearest target row (Euclidean; ties to the lower
/// index; rows with NaN never win; 0 when every distance is NaN). Exact: see the module docs.
pub(crate) fn nearest(
    source: MatRef<'_, f64>,
    target: MatRef<'_, f64>,
) -> Result<Vec<usize>, MatchError> {
    Ok(screen(source, target, None)?.0)
}

/// [`nearest`], and for source row i the rank (1-based) of target row `truth[i]`: one more than
/// the number of target rows strictly nearer than it, by the same exact comparison (a true
/// target at a NaN distance ranks last). The ranks come from the same f32 scores: rows below
/// the true row's score by more than 2B are nearer, rows above by more than 2B are not, and
/// the few between are compared in f64.
pub(crate) fn nearest_and_ranks(
    source: MatRef<'_, f64>,
    target: MatRef<'_, f64>,
    truth: &[usize],
) -> Result<(Vec<usize>, Vec<usize>), MatchError> {
    // The caller (`nearest_and_true_ranks`) has checked the pairs (`check_truth`).
    debug_assert!(truth.len() == source.nrows() && truth.iter().all(|&t| t < target.nrows()));
    let (nearest, ranks) = screen(source, target, Some(truth))?;
    Ok((nearest, ranks.unwrap_or_default()))
}

/// [`nearest`] and, with `truth`, the ranks of [`nearest_and_ranks`].
fn screen(
    source: MatRef<'_, f64>,
    target: MatRef<'_, f64>,
    truth: Option<&[usize]>,
) -> Result<(Vec<usize>, Option<Vec<usize>>), MatchError> {
    crate::nearest::same_columns(source, target)?;
    if source.nrows() == 0 {
        return Ok((Vec::new(), truth.map(|_| Vec::new())));
    }
    if target.nrows() == 0 {
        return Err(MatchError::Dimension(
            "nearest neighbours among 0 target rows".into(),
        ));
    }
    let k = source.ncols();
    let scale = largest(source, target);
    let tn = row_norms2(target, scale);
    let sn = row_norms2(source, scale);
    let big_p = tn
        .iter()
        .copied()
        .filter(|x| x.is_finite())
        .fold(0.0f64, f64::max)
        .sqrt();
    let t32 = augmented(target, scale, 1.0, |j| tn[j] as f32);
    let s32 = augmented(source, scale, -2.0, |_| 1.0);
    let u = f64::from(f32::EPSILON) / 2.0;
    let m = (k + 1) as f64;
    let gamma = m * u / (1.0 - m * u);
    // 1 % over the bound for the arithmetic of the bound itself, and an absolute floor for
    // entries that underflow f32.
    let factor = (gamma + 3.0 * u) * 1.01;
    let floor = 1e-30;
    let arch = pulp::Arch::new();
    let starts: Vec<usize> = (0..source.nrows()).step_by(BLOCK).collect();
    let nt = target.nrows();
    // The rank of target `t` for source row `i` from its scores, ambiguous rows in f64.
    let rank = |i: usize, t: usize, scores: &[f32], bound: f64| -> usize {
        let exact = |j: usize, scale: f64| distance(source, i, target, j, scale);
        // The f64 comparison's scale: 1, unless the true distance's square overflows.
        let (scale_t, dt) = match exact(t, 1.0) {
            d if d.is_finite() || scale <= 1.0 => (1.0, d),
            _ => (scale, exact(t, scale)),
        };
        if dt.is_nan() {
            return nt;
        }
        let st = scores[t];
        if !st.is_finite() {
            // The screen says nothing (a NaN or infinite entry): every row in f64.
            return 1 + (0..nt).filter(|&j| exact(j, scale_t) < dt).count();
        }
        let (lower, upper) = (
            down(f64::from(st) - 2.0 * bound),
            up(f64::from(st) + 2.0 * bound),
        );
        let mut ambiguous = 0;
        let below = arch.dispatch(Between {
            scores,
            lower,
            upper,
            between: |j| {
                if j != t && exact(j, scale_t) < dt {
                    ambiguous += 1;
                }
            },
        });
        1 + below + ambiguous
    };
    let block = |r0: usize, buf: &mut [f32]| -> Vec<(usize, usize)> {
        let rows = BLOCK.min(source.nrows() - r0);
        let mut kept = Vec::new();
        let mut mins = Vec::with_capacity(nt.div_ceil(SPAN));
        let mut g = MatMut::from_column_major_slice_mut(&mut buf[..nt * rows], nt, rows);
        matmul(
            g.as_mut(),
            Accum::Replace,
            t32.as_ref(),
            s32.subrows(r0, rows).transpose(),
            1.0f32,
            Par::Seq,
        );
        (0..rows)
            .map(|c| {
                let i = r0 + c;
                let col = g.as_ref().col(c).try_as_col_major().map(|c| c.as_slice());
                let scores: &[f32] = match col {
                    Some(s) => s,
                    None => unreachable!("a column-major buffer's column is contiguous"),
                };
                let min = arch.dispatch(SpanMins {
                    scores,
                    mins: &mut mins,
                });
                let rank = |bound: f64| truth.map_or(0, |t| rank(i, t[i], scores, bound));
                if min == f32::INFINITY {
                    // Every score NaN (a NaN query): no target wins.
                    return (0, rank(0.0));
                }
                let q = sn[i].sqrt();
                let bound = factor * (2.0 * q * big_p + big_p * big_p) + floor;
                let threshold = up(f64::from(min) + 2.0 * bound);
                kept.clear();
                for (b, _) in mins.iter().enumerate().filter(|(_, &m)| m <= threshold) {
                    let span = b * SPAN..((b + 1) * SPAN).min(nt);
                    kept.extend(span.filter(|&j| scores[j] <= threshold));
                }
                let closest = |scale: f64| {
                    let mut best = (f64::INFINITY, usize::MAX);
                    for &j in kept.iter() {
                        let d = distance(source, i, target, j, scale);
                        if d < best.0 {
                            best = (d, j);
                        }
                    }
                    best
                };
                let mut best = closest(1.0);
                if best.1 == usize::MAX && scale > 1.0 {
                    // Every candidate's square overflowed (entries near 1e154 and above):
                    // compare them divided by the largest entry instead.
                    best = closest(scale);
                }
                let nearest = if best.1 == usize::MAX {
                    kept.first().copied().unwrap_or(0)
                } else {
                    best.1
                };
                (nearest, rank(bound))
            })
            .collect()
    };

    // Runs of blocks, a few per thread, each with one score buffer: a per-thread buffer kept
    // between calls when it is small (no zeroing, no page faults), else one allocation per run.
    let runs = starts.len().min(4 * rayon::current_num_threads()).max(1);
    let per = starts.len().div_ceil(runs);
    let parts: Vec<Vec<(usize, usize)>> = starts
        .par_chunks(per)
        .map(|run| {
            let mut buf = SCORES.with_borrow_mut(std::mem::take);
            if buf.len() < nt * BLOCK {
                buf = vec![0.0; nt * BLOCK];
            }
            let mut out = Vec::with_capacity(run.len() * BLOCK);
            for &r0 in run {
                out.extend(block(r0, &mut buf));
            }
            if buf.len() <= KEEP {
                SCORES.with_borrow_mut(|b| *b = buf);
            }
            out
        })
        .collect();
    let (nearest, ranks): (Vec<usize>, Vec<usize>) = parts.into_iter().flatten().unzip();
    Ok((nearest, truth.map(|_| ranks)))
}
