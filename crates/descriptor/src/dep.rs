//! The discrete time evolution process descriptor DEP (Melzi et al. 2018), reconstructed in
//! baselines-spec §3: per scale δ, the sum over paths of every length of a thresholded
//! biharmonic affinity. O(n²) by nature; the n × n distances are held as `f32` only within a
//! memory budget, and larger meshes are refused.

use asmw_wavelet::Spectrum;
use faer::Mat;
use rayon::prelude::*;

use crate::error::DescriptorError;

/// DEP's choices. The 48-D recipe (48 scales) is ours; the authors used 2 for landmarks.
#[derive(Debug, Clone, PartialEq)]
pub struct DepOptions {
    /// Thresholds δ_q on the min–max normalised biharmonic distance, ascending. Default: 48
    /// values evenly spaced in [0.04, 1].
    pub deltas: Vec<f64>,
    /// The contraction `c` of `r_q = c / ρ(P_q)`, in (0, 1). Default 0.1.
    pub c: f64,
    /// Bytes the n × n distances may take (4 n² as `f32`); larger meshes are refused. Default
    /// 2 GiB: up to 23,170 vertices.
    pub memory_budget: usize,
}

impl Default for DepOptions {
    fn default() -> Self {
        DepOptions {
            deltas: (0..48)
                .map(|q| 0.04 + (1.0 - 0.04) * q as f64 / 47.0)
                .collect(),
            c: 0.1,
            memory_budget: 2 << 30,
        }
    }
}

impl DepOptions {
    /// The largest vertex count the budget allows.
    ///
    /// ```
    /// assert_eq!(asmw_descriptor::DepOptions::default().max_vertices(), 23_170);
    /// ```
    pub fn max_vertices(&self) -> usize {
        ((self.memory_budget / 4) as f64).sqrt().floor() as usize
    }

    /// Refuses a mesh of `n` vertices whose distances would not fit the budget.
    pub(crate) fn fits(&self, n: usize) -> Result<(), DescriptorError> {
        if n <= self.max_vertices() {
            return Ok(());
        }
        let gib = |b: f64| b / (1u64 << 30) as f64;
        Err(DescriptorError::Config(format!(
            "DEP on {n} vertices would hold {n} × {n} biharmonic distances ({:.1} GiB as f32), \
             above its memory budget of {:.1} GiB (at most {} vertices; \
             DepOptions::memory_budget): DEP is O(n²) by nature, simplify the mesh first",
            gib(4.0 * (n as f64).powi(2)),
            gib(self.memory_budget as f64),
            self.max_vertices()
        )))
    }

    pub(crate) fn check(&self) -> Result<(), DescriptorError> {
        let ok = !self.deltas.is_empty()
            && self.deltas.iter().all(|d| d.is_finite() && *d >= 0.0)
            && self.deltas.windows(2).all(|w| w[0] <= w[1]);
        if !ok {
            return Err(DescriptorError::Config(format!(
                "DEP deltas must be finite, >= 0 and ascending: {:?}",
                self.deltas
            )));
        }
        if !(self.c > 0.0 && self.c < 1.0) {
            return Err(DescriptorError::Config(format!(
                "DEP c = {} must be in (0, 1)",
                self.c
            )));
        }
        Ok(())
    }
}

/// The process on one mesh: the normalised biharmonic distances, held whole.
pub struct DepProcess {
    n: usize,
    /// Row-major n × n, min–max normalised to [0, 1].
    distances: Vec<f32>,
    mass: Vec<f64>,
    deltas: Vec<f64>,
    /// The largest δ: pairs farther apart take part in no scale.
    last: f64,
}

/// At most this many Lanczos steps for the Perron roots.
const LANCZOS_STEPS: usize = 300;

impl DepProcess {
    /// The biharmonic distances `D(i, j) = ‖e_i − e_j‖`, `e = (φ_l / λ_l)_{l ≥ 2}` (unit-area
    /// units; eigenvalues ≤ 1e-8 λ_max, the kernel, are left out), min–max normalised.
    pub fn new(iso: &Spectrum, opts: &DepOptions) -> Result<Self, DescriptorError> {
        opts.check()?;
        let n = iso.vertex_count();
        opts.fits(n)?;
        let area: f64 = iso.mass().iter().sum();
        let values = iso.values();
        let top = values.last().copied().unwrap_or(0.0);
        let keep: Vec<usize> = (0..values.len())
            .filter(|&l| values[l] > 1e-8 * top)
            .collect();
        let phi = iso.vectors();
        // The embedding e_i (unit area: φ √A / (λ A)), n × d.
        let d = keep.len();
        let scale: Vec<f64> = keep
            .iter()
            .map(|&l| area.sqrt() / (values[l] * area))
            .collect();
        let emb = Mat::<f64>::from_fn(n, d, |i, c| phi[(i, keep[c])] * scale[c]);
        let norms: Vec<f64> = (0..n)
            .map(|i| (0..d).map(|c| emb[(i, c)] * emb[(i, c)]).sum())
            .collect();
        // D² = |e_i|² + |e_j|² − 2 e_i·e_j, the Gram matrix by GEMM in blocks of rows.
        let mut distances = vec![0.0f32; n * n];
        const BLOCK: usize = 512;
        for (b, chunk) in distances.chunks_mut(BLOCK * n.max(1)).enumerate() {
            let i0 = b * BLOCK;
            let rows = chunk.len() / n;
            let mut gram = Mat::<f64>::zeros(rows, n);
            faer::linalg::matmul::matmul(
                gram.as_mut(),
                faer::Accum::Replace,
                emb.as_ref().subrows(i0, rows),
                emb.transpose(),
                1.0,
                faer::Par::rayon(0),
            );
            chunk.par_chunks_mut(n).enumerate().for_each(|(r, row)| {
                let i = i0 + r;
                for (j, out) in row.iter_mut().enumerate() {
                    *out = (norms[i] + norms[j] - 2.0 * gram[(r, j)]).max(0.0).sqrt() as f32;
                }
                row[i] = 0.0;
            });
        }
        let (lo, hi) = distances
            .par_iter()
            .fold(
                || (f32::MAX, f32::MIN),
                |(lo, hi), &x| (lo.min(x), hi.max(x)),
            )
            .reduce(|| (f32::MAX, f32::MIN), |a, b| (a.0.min(b.0), a.1.max(b.1)));
        let span = hi - lo;
        distances.par_iter_mut().for_each(|x| {
            *x = if span > 0.0 { (*x - lo) / span } else { 0.0 };
        });
        Ok(DepProcess {
            n,
            distances,
            mass: iso.mass().to_vec(),
            deltas: opts.deltas.clone(),
            last: opts.deltas.last().copied().unwrap_or(0.0),
        })
    }

    /// The normalised distance between vertices `i` and `j`.
    pub fn distance(&self, i: usize, j: usize) -> f64 {
        self.distances[i * self.n + j] as f64
    }

    /// `Y[:, q] = W_q X[:, q]` for every scale at once (X, Y n × Q row-major), where
    /// `W_q(i, j) = 1 − D(i, j)` if `D(i, j) ≤ δ_q`, else 0.
    fn apply(&self, x: &[f64], y: &mut [f64]) {
        let (n, nq) = (self.n, self.deltas.len());
        let arch = pulp::Arch::new();
        y.par_chunks_mut(nq).enumerate().for_each(|(i, acc)| {
            arch.dispatch(Row {
                distances: &self.distances[i * n..(i + 1) * n],
                deltas: &self.deltas,
                last: self.last,
                x,
                acc,
            })
        });
    }

    /// The Perron roots ρ(W_q Ω) of every scale: the largest eigenvalue of the symmetric
    /// `Ω^{1/2} W_q Ω^{1/2}` (same spectrum), by Lanczos from `Ω^{1/2} 1` for all scales at
    /// once, until the top Ritz value moves less than a relative 1e-12 (power iteration needs
    /// hundreds of passes on the small scales, where the gap is small).
    pub fn perron_roots(&self) -> Vec<f64> {
        self.perron_roots_until(&|| false)
    }

    /// [`Self::perron_roots`], giving up (with the estimates so far) once `stop()` says so.
    fn perron_roots_until(&self, stop: &dyn Fn() -> bool) -> Vec<f64> {
        let (n, nq) = (self.n, self.deltas.len());
        let sq: Vec<f64> = self.mass.iter().map(|m| m.sqrt()).collect();
        let mut v = vec![0.0; n * nq];
        for i in 0..n {
            v[i * nq..(i + 1) * nq].fill(sq[i]);
        }
        normalise_columns(&mut v, nq);
        let mut previous = vec![0.0; n * nq];
        let mut w = vec![0.0; n * nq];
        let mut alphas: Vec<Vec<f64>> = vec![Vec::new(); nq];
        let mut betas: Vec<Vec<f64>> = vec![Vec::new(); nq];
        let mut rho = vec![0.0f64; nq];
        let mut active = vec![true; nq];
        for _ in 0..LANCZOS_STEPS {
            if stop() {
                break;
            }
            let z: Vec<f64> = (0..n * nq).map(|t| v[t] * sq[t / nq]).collect();
            self.apply(&z, &mut w);
            for t in 0..n * nq {
                w[t] *= sq[t / nq];
            }
            let mut norms = vec![0.0f64; nq];
            for q in 0..nq {
                if !active[q] {
                    continue;
                }
                let beta = betas[q].last().copied().unwrap_or(0.0);
                let alpha: f64 = (0..n).map(|i| w[i * nq + q] * v[i * nq + q]).sum();
                for i in 0..n {
                    let t = i * nq + q;
                    w[t] -= alpha * v[t] + beta * previous[t];
                }
                norms[q] = (0..n).map(|i| w[i * nq + q].powi(2)).sum::<f64>().sqrt();
                alphas[q].push(alpha);
                let top = tridiagonal_top(&alphas[q], &betas[q]);
                let converged = (top - rho[q]).abs() <= 1e-12 * top.abs();
                rho[q] = top;
                // Converged, or an invariant subspace reached (then the Ritz value is exact).
                if converged || norms[q] <= 1e-14 * top.abs() {
                    active[q] = false;
                } else {
                    betas[q].push(norms[q]);
                }
            }
            if !active.iter().any(|&a| a) {
                break;
            }
            for t in 0..n * nq {
                let q = t % nq;
                if active[q] {
                    previous[t] = v[t];
                    v[t] = w[t] / norms[q];
                }
            }
        }
        rho
    }

    /// `u_q = Σ_{l ≥ 0} r_q^l P_q^l 1 = (I − r_q P_q)⁻¹ 1`, `P_q = W_q Ω`, by the fixed point
    /// `u ← 1 + r W (Ω u)` (rate `r ρ`), to a relative 1e-15: n × Q, column q for `r[q]`.
    pub fn evolution(&self, r: &[f64]) -> Mat<f64> {
        self.evolution_until(r, &|| false)
    }

    /// [`Self::evolution`], giving up (with the iterate so far) once `stop()` says so.
    fn evolution_until(&self, r: &[f64], stop: &dyn Fn() -> bool) -> Mat<f64> {
        let (n, nq) = (self.n, self.deltas.len());
        let mut u = vec![1.0; n * nq];
        let mut y = vec![0.0; n * nq];
        for _ in 0..200 {
            if stop() {
                break;
            }
            let z: Vec<f64> = (0..n * nq).map(|t| u[t] * self.mass[t / nq]).collect();
            self.apply(&z, &mut y);
            let mut change = 0.0f64;
            let mut size = 0.0f64;
            for t in 0..n * nq {
                let next = 1.0 + r[t % nq] * y[t];
                change = change.max((next - u[t]).abs());
                size = size.max(next.abs());
                u[t] = next;
            }
            if change <= 1e-15 * size {
                break;
            }
        }
        Mat::from_fn(n, nq, |i, q| u[i * nq + q])
    }

    /// The descriptor: each scale's `u_q` min–max normalised (a constant column stays 0).
    pub fn descriptor(&self, c: f64) -> Mat<f64> {
        self.descriptor_until(c, &|| false)
    }

    /// [`Self::descriptor`], cut short once `stop()` says so (the caller then discards it).
    pub(crate) fn descriptor_until(&self, c: f64, stop: &dyn Fn() -> bool) -> Mat<f64> {
        let r: Vec<f64> = self
            .perron_roots_until(stop)
            .iter()
            .map(|&rho| if rho > 0.0 { c / rho } else { 0.0 })
            .collect();
        let mut u = self.evolution_until(&r, stop);
        for q in 0..u.ncols() {
            let col = u.col_as_slice_mut(q);
            let lo = col.iter().copied().fold(f64::MAX, f64::min);
            let hi = col.iter().copied().fold(f64::MIN, f64::max);
            let span = hi - lo;
            col.iter_mut()
                .for_each(|x| *x = if span > 0.0 { (*x - lo) / span } else { 0.0 });
        }
        u
    }
}

/// One row of `W_q X` for every scale: `acc[q] = Σ_j [D_ij ≤ δ_q] (1 − D_ij) X[j, q]`,
/// branch-free over the scales (a select per lane) and compiled for the machine's SIMD by pulp:
/// the baseline build's per-pair loops were several times slower.
struct Row<'a> {
    distances: &'a [f32],
    deltas: &'a [f64],
    last: f64,
    x: &'a [f64],
    acc: &'a mut [f64],
}

impl pulp::WithSimd for Row<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        let nq = self.deltas.len();
        self.acc.iter_mut().for_each(|a| *a = 0.0);
        for (j, &dij) in self.distances.iter().enumerate() {
            let dij = dij as f64;
            if dij > self.last {
                continue;
            }
            let w = 1.0 - dij;
            let xj = &self.x[j * nq..(j + 1) * nq];
            for ((a, xv), &dq) in self.acc.iter_mut().zip(xj).zip(self.deltas) {
                *a += if dij <= dq { w * xv } else { 0.0 };
            }
        }
    }
}

fn normalise_columns(x: &mut [f64], nq: usize) {
    let mut norms = vec![0.0f64; nq];
    for (t, v) in x.iter().enumerate() {
        norms[t % nq] += v * v;
    }
    for (t, v) in x.iter_mut().enumerate() {
        let s = norms[t % nq].sqrt();
        if s > 0.0 {
            *v /= s;
        }
    }
}

/// The largest eigenvalue of the symmetric tridiagonal matrix with diagonal `a` and
/// off-diagonal `b` (`b.len() ≥ a.len() − 1`), by Sturm-sequence bisection to rounding.
fn tridiagonal_top(a: &[f64], b: &[f64]) -> f64 {
    let m = a.len();
    // Gershgorin bounds.
    let (mut lo, mut hi) = (f64::MAX, f64::MIN);
    for i in 0..m {
        let r = if i > 0 { b[i - 1].abs() } else { 0.0 } + if i + 1 < m { b[i].abs() } else { 0.0 };
        lo = lo.min(a[i] - r);
        hi = hi.max(a[i] + r);
    }
    // Eigenvalues strictly greater than x: sign changes of the Sturm sequence.
    let above = |x: f64| {
        let mut count = 0;
        let mut d = 1.0f64;
        for i in 0..m {
            let off = if i > 0 { b[i - 1] * b[i - 1] } else { 0.0 };
            d = a[i] - x - if i > 0 { off / d } else { 0.0 };
            if d == 0.0 {
                d = -f64::EPSILON * (x.abs() + 1.0);
            }
            if d > 0.0 {
                count += 1;
            }
        }
        count
    };
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if above(mid) >= 1 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}
