//! The two skinny products of block classical Gram–Schmidt, `C = Vᵀ X` and `W ← W − V C`,
//! where `V` is the tall Krylov basis (n × e) and `X`, `W` are one block (n × p, p ≈ 6).
//!
//! A general GEMM packs all of `V` for these shapes and then runs its microkernel at a small
//! fraction of peak (measured here: 10 GFLOP/s through faer for n = 5000, e = 300, p = 6). These
//! kernels stream `V` once, a chunk of rows at a time, with the block's chunk in L1 and two
//! basis columns per step in registers, dispatched at run time to the widest SIMD the CPU has
//! (pulp, the dispatcher faer itself uses). Columns that are not contiguous fall back to faer.

use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};
use pulp::{Simd, WithSimd};

/// Rows per chunk: a chunk of four block columns is 8 KiB, well inside L1.
const CHUNK: usize = 1024;
/// Block columns handled together (accumulators in registers).
const GROUP: usize = 6;
/// Block columns per step of the update (its register budget: four basis columns × three).
const UPDATE_GROUP: usize = 3;
/// Rows per chunk of the update: every block column's chunk (8 KiB each) stays in L1–L2, and
/// each basis column is read in 8 KiB runs the hardware prefetcher follows (measured against
/// 256 rows: 1.50 → 1.36 ms at n = 5000, e = 300, p = 6; 23.9 → 22.5 ms at n = 80000).
const UPDATE_CHUNK: usize = 1024;
/// Basis columns applied to every group before moving on (1024 rows × 32 columns: 256 KiB, L2).
const SLAB: usize = 32;

fn contiguous_column(m: MatRef<'_, f64>, j: usize) -> Option<&[f64]> {
    m.col(j).try_as_col_major().map(|c| c.as_slice())
}

fn all_contiguous(m: MatRef<'_, f64>) -> bool {
    m.nrows() <= 1 || m.row_stride() == 1
}

/// `coef ← Vᵀ X` (coef: e × p).
pub(crate) fn project(v: MatRef<'_, f64>, x: MatRef<'_, f64>, mut coef: MatMut<'_, f64>) {
    debug_assert_eq!(v.nrows(), x.nrows());
    debug_assert_eq!((coef.nrows(), coef.ncols()), (v.ncols(), x.ncols()));
    if !(all_contiguous(v) && all_contiguous(x)) || v.ncols() == 0 {
        matmul(coef, Accum::Replace, v.transpose(), x, 1.0, Par::Seq);
        return;
    }
    coef.fill(0.0);
    pulp::Arch::new().dispatch(Project { v, x, coef });
}

/// `W ← W − V C` (C: e × p).
pub(crate) fn subtract_combination(v: MatRef<'_, f64>, c: MatRef<'_, f64>, w: MatMut<'_, f64>) {
    debug_assert_eq!(v.nrows(), w.nrows());
    debug_assert_eq!((c.nrows(), c.ncols()), (v.ncols(), w.ncols()));
    if !all_contiguous(v) || v.ncols() == 0 {
        matmul(w, Accum::Add, v, c, -1.0, Par::Seq);
        return;
    }
    pulp::Arch::new().dispatch(Subtract { v, c, w });
}

struct Project<'a> {
    v: MatRef<'a, f64>,
    x: MatRef<'a, f64>,
    coef: MatMut<'a, f64>,
}

impl WithSimd for Project<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        let Project { v, x, mut coef } = self;
        let (n, p) = (v.nrows(), x.ncols());
        let mut r0 = 0;
        while r0 < n {
            let r1 = (r0 + CHUNK).min(n);
            let mut c = 0;
            while c < p {
                let g = GROUP.min(p - c);
                match g {
                    6 => project_group::<S, 6>(simd, v, x, coef.as_mut(), r0, r1, c),
                    5 => project_group::<S, 5>(simd, v, x, coef.as_mut(), r0, r1, c),
                    4 => project_group::<S, 4>(simd, v, x, coef.as_mut(), r0, r1, c),
                    3 => project_group::<S, 3>(simd, v, x, coef.as_mut(), r0, r1, c),
                    2 => project_group::<S, 2>(simd, v, x, coef.as_mut(), r0, r1, c),
                    _ => project_group::<S, 1>(simd, v, x, coef.as_mut(), r0, r1, c),
                }
                c += g;
            }
            r0 = r1;
        }
    }
}

/// `coef[j, c + g] += V[r0..r1, j] · X[r0..r1, c + g]` for all j and g < G.
#[inline(always)]
fn project_group<S: Simd, const G: usize>(
    simd: S,
    v: MatRef<'_, f64>,
    x: MatRef<'_, f64>,
    mut coef: MatMut<'_, f64>,
    r0: usize,
    r1: usize,
    c: usize,
) {
    let xs: [&[f64]; G] = std::array::from_fn(|g| match contiguous_column(x, c + g) {
        Some(col) => &col[r0..r1],
        None => &[],
    });
    let len = r1 - r0;
    let heads: [&[S::f64s]; G] = std::array::from_fn(|g| S::as_simd_f64s(xs[g]).0);
    let tails: [&[f64]; G] = std::array::from_fn(|g| S::as_simd_f64s(xs[g]).1);
    let lanes = heads[0].len();
    let zero = simd.splat_f64s(0.0);
    let e = v.ncols();
    let mut j = 0;
    while j < e {
        let pair = j + 1 < e;
        let a = &contiguous_column(v, j).unwrap_or(&[])[r0..r1];
        let b = if pair {
            &contiguous_column(v, j + 1).unwrap_or(&[])[r0..r1]
        } else {
            a
        };
        debug_assert_eq!(a.len(), len);
        let (ah, at) = S::as_simd_f64s(a);
        let (bh, bt) = S::as_simd_f64s(b);
        let (ah, bh) = (&ah[..lanes], &bh[..lanes]);
        let mut acc_a = [zero; G];
        let mut acc_b = [zero; G];
        for i in 0..lanes {
            let (va, vb) = (ah[i], bh[i]);
            for g in 0..G {
                let xv = heads[g][i];
                acc_a[g] = simd.mul_add_f64s(va, xv, acc_a[g]);
                acc_b[g] = simd.mul_add_f64s(vb, xv, acc_b[g]);
            }
        }
        for g in 0..G {
            let (mut sa, mut sb) = (
                simd.reduce_sum_f64s(acc_a[g]),
                simd.reduce_sum_f64s(acc_b[g]),
            );
            for ((&xa, &va), &vb) in tails[g].iter().zip(at).zip(bt) {
                sa += va * xa;
                sb += vb * xa;
            }
            coef[(j, c + g)] += sa;
            if pair {
                coef[(j + 1, c + g)] += sb;
            }
        }
        j += 2;
    }
}

struct Subtract<'a> {
    v: MatRef<'a, f64>,
    c: MatRef<'a, f64>,
    w: MatMut<'a, f64>,
}

impl WithSimd for Subtract<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        let Subtract { v, c, mut w } = self;
        let (n, p, e) = (v.nrows(), w.ncols(), v.ncols());
        // The chunk of every block column stays in L1 while a slab of basis columns (in L2)
        // is applied to each group in turn: the basis is read from memory once.
        let mut buf = vec![[0.0f64; UPDATE_CHUNK]; p];
        let mut r0 = 0;
        while r0 < n {
            let r1 = (r0 + UPDATE_CHUNK).min(n);
            for (k, b) in buf.iter_mut().enumerate() {
                for (i, slot) in b[..r1 - r0].iter_mut().enumerate() {
                    *slot = w[(r0 + i, k)];
                }
            }
            let mut j0 = 0;
            while j0 < e {
                let jb = SLAB.min(e - j0);
                let (vs, cs) = (v.subcols(j0, jb), c.subrows(j0, jb));
                let mut col = 0;
                while col < p {
                    let g = UPDATE_GROUP.min(p - col);
                    let bufs = &mut buf[col..col + g];
                    match g {
                        3 => subtract_group::<S, 3, 4>(simd, vs, cs, bufs, r0, r1, col),
                        2 => subtract_group::<S, 2, 4>(simd, vs, cs, bufs, r0, r1, col),
                        _ => subtract_group::<S, 1, 4>(simd, vs, cs, bufs, r0, r1, col),
                    }
                    col += g;
                }
                j0 += jb;
            }
            for (k, b) in buf.iter().enumerate() {
                for (i, &x) in b[..r1 - r0].iter().enumerate() {
                    w[(r0 + i, k)] = x;
                }
            }
            r0 = r1;
        }
    }
}

/// `buf[g][..] −= Σ_j V[r0..r1, j] · C[j, col + g]` for g < G: four basis columns per step,
/// the block's rows loaded and stored once per step.
#[inline(always)]
fn subtract_group<S: Simd, const G: usize, const J: usize>(
    simd: S,
    v: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    buf: &mut [[f64; UPDATE_CHUNK]],
    r0: usize,
    r1: usize,
    col: usize,
) {
    let len = r1 - r0;
    let mut it = buf.iter_mut();
    let mut outs: [&mut [f64]; G] = std::array::from_fn(|_| match it.next() {
        Some(b) => &mut b[..len],
        None => &mut [],
    });
    let e = v.ncols();
    let mut j = 0;
    while j < e {
        let width = J.min(e - j);
        // Missing columns of the last step repeat column j with coefficient 0.
        let cols: [&[f64]; J] = std::array::from_fn(|t| {
            let jj = if t < width { j + t } else { j };
            &contiguous_column(v, jj).unwrap_or(&[])[r0..r1]
        });
        let coef: [[f64; G]; J] = std::array::from_fn(|t| {
            std::array::from_fn(|g| if t < width { -c[(j + t, col + g)] } else { 0.0 })
        });
        let splat: [[S::f64s; G]; J] =
            std::array::from_fn(|t| std::array::from_fn(|g| simd.splat_f64s(coef[t][g])));
        let heads: [&[S::f64s]; J] = std::array::from_fn(|t| S::as_simd_f64s(cols[t]).0);
        let lanes = heads[0].len();
        let heads: [&[S::f64s]; J] = std::array::from_fn(|t| &heads[t][..lanes]);
        {
            let mut oh: [&mut [S::f64s]; G] = std::array::from_fn(|_| &mut [][..]);
            for (g, out) in outs.iter_mut().enumerate() {
                let (h, _) = S::as_mut_simd_f64s(out);
                oh[g] = &mut h[..lanes];
            }
            for i in 0..lanes {
                let x: [S::f64s; J] = std::array::from_fn(|t| heads[t][i]);
                for g in 0..G {
                    let mut o = oh[g][i];
                    for t in 0..J {
                        o = simd.mul_add_f64s(x[t], splat[t][g], o);
                    }
                    oh[g][i] = o;
                }
            }
        }
        let done = lanes * S::F64_LANES;
        for (g, out) in outs.iter_mut().enumerate() {
            for i in done..len {
                let mut o = out[i];
                for t in 0..J {
                    o += cols[t][i] * coef[t][g];
                }
                out[i] = o;
            }
        }
        j += width;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::Mat;

    fn pseudo(i: usize, j: usize, s: f64) -> f64 {
        ((i * 7919 + j * 104729) as f64 * s).sin()
    }

    #[test]
    fn kernels_match_matmul_for_every_shape() {
        for &(n, e, p) in &[
            (1, 1, 1),
            (5, 3, 2),
            (257, 7, 6),
            (600, 13, 5),
            (1030, 40, 9),
        ] {
            let v = Mat::<f64>::from_fn(n, e, |i, j| pseudo(i, j, 0.37));
            let x = Mat::<f64>::from_fn(n, p, |i, j| pseudo(i, j, 1.91));
            let mut want = Mat::<f64>::zeros(e, p);
            matmul(
                want.as_mut(),
                Accum::Replace,
                v.transpose(),
                x.as_ref(),
                1.0,
                Par::Seq,
            );
            let mut got = Mat::<f64>::from_fn(e, p, |_, _| 99.0);
            project(v.as_ref(), x.as_ref(), got.as_mut());
            let scale = n as f64;
            assert!(
                (&got - &want).norm_max() <= 1e-13 * scale,
                "project {n} {e} {p}"
            );

            let mut w_want = x.clone();
            matmul(
                w_want.as_mut(),
                Accum::Add,
                v.as_ref(),
                want.as_ref(),
                -1.0,
                Par::Seq,
            );
            let mut w_got = x.clone();
            subtract_combination(v.as_ref(), want.as_ref(), w_got.as_mut());
            assert!(
                (&w_got - &w_want).norm_max() <= 1e-12 * scale,
                "subtract {n} {e} {p}"
            );
        }
    }

    #[test]
    fn strided_views_fall_back_to_matmul() {
        let v = Mat::<f64>::from_fn(40, 6, |i, j| pseudo(i, j, 0.5));
        let x = Mat::<f64>::from_fn(40, 3, |i, j| pseudo(i, j, 0.9));
        let vt = v.transpose().to_owned();
        let strided = vt.as_ref().transpose(); // row stride ≠ 1
        let mut a = Mat::<f64>::zeros(6, 3);
        let mut b = Mat::<f64>::zeros(6, 3);
        project(v.as_ref(), x.as_ref(), a.as_mut());
        project(strided, x.as_ref(), b.as_mut());
        assert!((&a - &b).norm_max() < 1e-13);
    }
}
