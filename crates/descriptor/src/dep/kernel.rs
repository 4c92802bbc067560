//! DEP's one expensive step: the thresholded affinities `W_q` applied to one vector per scale,
//! for a contiguous range of the scales (those still iterating), O(n²) per range.

use rayon::prelude::*;

use super::DepProcess;

/// The scales `[lo, hi)` of a product: the others are neither read nor written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Scales {
    pub lo: usize,
    pub hi: usize,
}

impl Scales {
    /// The smallest range holding every `true` of `active` (None when there is none).
    pub fn covering(active: &[bool]) -> Option<Scales> {
        let lo = active.iter().position(|&a| a)?;
        let hi = active.iter().rposition(|&a| a)? + 1;
        Some(Scales { lo, hi })
    }
}

impl DepProcess {
    /// `Y[:, q] = W_q X[:, q]` for the scales `s` (X, Y n × Q row-major), where
    /// `W_q(i, j) = 1 − D(i, j)` if `D(i, j) ≤ δ_q`, else 0. Pairs farther apart than the
    /// range's largest δ are skipped whole, so the small scales, which iterate longest, cost
    /// only the pairs they reach.
    pub(super) fn apply(&self, x: &[f64], y: &mut [f64], s: Scales) {
        let (n, nq) = (self.n, self.deltas.len());
        debug_assert!(s.lo < s.hi && s.hi <= nq);
        let arch = pulp::Arch::new();
        let deltas = &self.deltas[s.lo..s.hi];
        y.par_chunks_mut(nq)
            .for_each(|row| row[s.lo..s.hi].iter_mut().for_each(|a| *a = 0.0));
        // Column blocks whose rows of X stay in the core's cache while every row passes.
        let block = (COLUMN_BLOCK_BYTES / (8 * (s.hi - s.lo))).max(16);
        for j0 in (0..n).step_by(block) {
            let j1 = (j0 + block).min(n);
            y.par_chunks_mut(nq).enumerate().for_each(|(i, row)| {
                arch.dispatch(Row {
                    distances: &self.distances[i * n + j0..i * n + j1],
                    deltas,
                    x: &x[j0 * nq..],
                    stride: nq,
                    offset: s.lo,
                    acc: &mut row[s.lo..s.hi],
                })
            });
        }
    }
}

/// The bytes of X one column block spans (within a core's L2).
const COLUMN_BLOCK_BYTES: usize = 256 << 10;

/// One row of `W_q X` for the range's scales over a block of columns: `acc[q] += Σ_j
/// [D_ij ≤ δ_q] (1 − D_ij) X[j, q]`, branch-free over the scales (a select per lane) and
/// compiled for the machine's SIMD by pulp. The scales go in groups of four SIMD registers
/// whose sums stay in registers for the whole block (a load and a store of every sum per pair,
/// which the compiler made of the generic loop, was the old kernel's limit); the last, narrower
/// group takes the generic loop.
struct Row<'a> {
    distances: &'a [f32],
    /// Ascending: pairs farther apart than the last take part in no scale of the range.
    deltas: &'a [f64],
    /// n × stride, row-major; this range is columns `offset..offset + deltas.len()`.
    x: &'a [f64],
    stride: usize,
    offset: usize,
    acc: &'a mut [f64],
}

impl pulp::WithSimd for Row<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) {
        // Four registers of sums per pass, with the group's thresholds beside them.
        let group = 4 * (core::mem::size_of::<S::f64s>() / core::mem::size_of::<f64>());
        let width = self.deltas.len();
        let zero = simd.splat_f64s(0.0);
        let mut g0 = 0;
        while g0 + group <= width {
            let (t, _) = S::as_simd_f64s(&self.deltas[g0..g0 + group]);
            let (t0, t1, t2, t3) = (t[0], t[1], t[2], t[3]);
            let (mut s0, mut s1, mut s2, mut s3) = (zero, zero, zero, zero);
            let last = self.deltas[g0 + group - 1];
            for (j, &dij) in self.distances.iter().enumerate() {
                let dij = dij as f64;
                if dij > last {
                    continue;
                }
                let (d, w) = (simd.splat_f64s(dij), simd.splat_f64s(1.0 - dij));
                let start = j * self.stride + self.offset + g0;
                let (x, _) = S::as_simd_f64s(&self.x[start..start + group]);
                let weight = |t| simd.select_f64s(simd.less_than_or_equal_f64s(d, t), w, zero);
                s0 = simd.mul_add_f64s(weight(t0), x[0], s0);
                s1 = simd.mul_add_f64s(weight(t1), x[1], s1);
                s2 = simd.mul_add_f64s(weight(t2), x[2], s2);
                s3 = simd.mul_add_f64s(weight(t3), x[3], s3);
            }
            let (a, _) = S::as_mut_simd_f64s(&mut self.acc[g0..g0 + group]);
            for (a, s) in a.iter_mut().zip([s0, s1, s2, s3]) {
                *a = simd.add_f64s(*a, s);
            }
            g0 += group;
        }
        if g0 == width {
            return;
        }
        let deltas = &self.deltas[g0..];
        let last = deltas[deltas.len() - 1];
        let acc = &mut self.acc[g0..];
        let rest = width - g0;
        for (j, &dij) in self.distances.iter().enumerate() {
            let dij = dij as f64;
            if dij > last {
                continue;
            }
            let w = 1.0 - dij;
            let start = j * self.stride + self.offset + g0;
            let xj = &self.x[start..start + rest];
            for ((a, xv), &dq) in acc.iter_mut().zip(xj).zip(deltas) {
                *a += if dij <= dq { w * xv } else { 0.0 };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The blocked, grouped product against its definition, summed pair by pair: over every
    /// scale (two SIMD groups and a tail), over ranges that start and end inside a group, with
    /// more rows than one column block holds and distances on both sides of every threshold.
    #[test]
    fn the_product_is_the_thresholded_sum() {
        let (n, nq) = (1100, 40);
        let hash = |a: usize, b: usize| {
            let h = (a as u64 ^ 0x9e37_79b9_7f4a_7c15).wrapping_mul(0xbf58_476d_1ce4_e5b9)
                ^ (b as u64).wrapping_mul(0x94d0_49bb_1331_11eb);
            (h >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut distances = vec![0.0f32; n * n];
        for i in 0..n {
            for j in 0..i {
                let d = hash(i, j) as f32;
                distances[i * n + j] = d;
                distances[j * n + i] = d;
            }
        }
        let deltas: Vec<f64> = (0..nq).map(|q| 0.02 + 0.9 * q as f64 / nq as f64).collect();
        let process = DepProcess {
            n,
            distances,
            mass: vec![1.0; n],
            deltas: deltas.clone(),
        };
        let x: Vec<f64> = (0..n * nq).map(|t| hash(t, 7) - 0.5).collect();
        for (lo, hi) in [(0, nq), (3, 37), (0, 9), (17, 18), (20, nq)] {
            let mut y = vec![f64::NAN; n * nq];
            process.apply(&x, &mut y, Scales { lo, hi });
            for i in (0..n).step_by(37) {
                for q in lo..hi {
                    let mut want = 0.0;
                    for j in 0..n {
                        let d = process.distances[i * n + j] as f64;
                        if d <= deltas[q] {
                            want += (1.0 - d) * x[j * nq + q];
                        }
                    }
                    let got = y[i * nq + q];
                    assert!(
                        (got - want).abs() <= 1e-12 * (1.0 + want.abs()),
                        "range {lo}..{hi}, row {i}, scale {q}: {got} vs {want}"
                    );
                }
                if lo > 0 {
                    assert!(
                        y[i * nq + lo - 1].is_nan(),
                        "a scale below the range written"
                    );
                }
                if hi < nq {
                    assert!(y[i * nq + hi].is_nan(), "a scale above the range written");
                }
            }
        }
    }

    #[test]
    fn the_range_covers_every_active_scale() {
        assert_eq!(Scales::covering(&[false, false]), None);
        assert_eq!(
            Scales::covering(&[false, true, false, true, false]),
            Some(Scales { lo: 1, hi: 4 })
        );
        assert_eq!(Scales::covering(&[true]), Some(Scales { lo: 0, hi: 1 }));
    }
}
