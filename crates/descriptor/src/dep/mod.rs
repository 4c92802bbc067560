//! The discrete time evolution process descriptor DEP (Melzi et al. 2018), reconstructed in
//! baselines-spec §3: per scale δ, the sum over paths of every length of a thresholded
//! biharmonic affinity. O(n²) by nature; the n × n distances are held as `f32` only within a
//! memory budget, and larger meshes are refused.

use asmw_wavelet::Spectrum;
use faer::Mat;
use rayon::prelude::*;

use crate::error::DescriptorError;

mod kernel;
mod krylov;

use kernel::Scales;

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

    /// Bytes DEP holds on `n` vertices besides its distances: the iteration's vectors (one
    /// column per scale) and the Lanczos vectors kept for the evolution's solve.
    pub(crate) fn workspace_bytes(&self, n: usize) -> usize {
        (krylov::KEPT + 5) * n * self.deltas.len() * 8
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
}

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
        })
    }

    /// The normalised distance between vertices `i` and `j`.
    pub fn distance(&self, i: usize, j: usize) -> f64 {
        self.distances[i * self.n + j] as f64
    }

    /// The Perron roots ρ(W_q Ω) of every scale: the largest eigenvalue of the symmetric
    /// `Ω^{1/2} W_q Ω^{1/2}` (same spectrum), by Lanczos from `Ω^{1/2} 1` for all scales at
    /// once, until the top Ritz value moves less than a relative 1e-12.
    pub fn perron_roots(&self) -> Vec<f64> {
        self.krylov(None, &|| false).rho
    }

    /// `u_q = Σ_{l ≥ 0} r_q^l P_q^l 1 = (I − r_q P_q)⁻¹ 1`, `P_q = W_q Ω`, by the fixed point
    /// `u ← 1 + r W (Ω u)` from `u = 1` (rate `r ρ`), to a relative 1e-15: n × Q, column q for
    /// `r[q]`. The descriptor itself starts the fixed point from the Krylov solve instead.
    pub fn evolution(&self, r: &[f64]) -> Mat<f64> {
        let nq = self.deltas.len();
        let u = vec![1.0; self.n * nq];
        let mass_u = (0..self.n * nq).map(|t| self.mass[t / nq]).collect();
        let u = self.fixed_point(r, u, mass_u, true, &|| false);
        Mat::from_fn(self.n, nq, |i, q| u[i * nq + q])
    }

    /// The fixed point `u ← 1 + r W (Ω u)` from `Ω u = mass_u` (and `u`, when `check_first`
    /// says it is the iterate that `mass_u` came from), each scale until its iterate moves less
    /// than a relative 1e-15 in the max norm; only the scales still moving are applied.
    fn fixed_point(
        &self,
        r: &[f64],
        mut u: Vec<f64>,
        mut mass_u: Vec<f64>,
        check_first: bool,
        stop: &dyn Fn() -> bool,
    ) -> Vec<f64> {
        let (n, nq) = (self.n, self.deltas.len());
        let mut y = vec![0.0; n * nq];
        let mut moving = vec![true; nq];
        for pass in 0..200 {
            if stop() {
                break;
            }
            let Some(range) = Scales::covering(&moving) else {
                break;
            };
            self.apply(&mass_u, &mut y, range);
            let mut change = vec![0.0f64; nq];
            let mut size = vec![0.0f64; nq];
            for i in 0..n {
                for q in range.lo..range.hi {
                    if !moving[q] {
                        continue;
                    }
                    let t = i * nq + q;
                    let next = 1.0 + r[q] * y[t];
                    change[q] = change[q].max((next - u[t]).abs());
                    size[q] = size[q].max(next.abs());
                    u[t] = next;
                    mass_u[t] = next * self.mass[i];
                }
            }
            if pass > 0 || check_first {
                for q in range.lo..range.hi {
                    moving[q] &= change[q] > 1e-15 * size[q];
                }
            }
        }
        u
    }

    /// The descriptor: each scale's `u_q` min–max normalised (a constant column stays 0).
    pub fn descriptor(&self, c: f64) -> Mat<f64> {
        self.descriptor_until(c, &|| false)
    }

    /// [`Self::descriptor`], cut short once `stop()` says so (the caller then discards it).
    /// The Perron roots and a Galerkin solve for u come from one Krylov space per scale; the
    /// fixed point then confirms u (one pass when the solve converged and every mass is
    /// positive, else two).
    pub(crate) fn descriptor_until(&self, c: f64, stop: &dyn Fn() -> bool) -> Mat<f64> {
        let (n, nq) = (self.n, self.deltas.len());
        let k = self.krylov(Some(c), stop);
        let r: Vec<f64> = k.rho.iter().map(|&rho| krylov::ratio(c, rho)).collect();
        let mass_u = k.mass_u.unwrap_or_else(|| vec![0.0; n * nq]);
        // The solve's own u = Ω⁻¹ (Ω u), when every mass is positive: then the first pass can
        // already confirm it; otherwise the second pass does.
        let positive = self.mass.iter().all(|&m| m > 0.0 && m.is_finite());
        let u0 = if positive {
            (0..n * nq).map(|t| mass_u[t] / self.mass[t / nq]).collect()
        } else {
            vec![0.0; n * nq]
        };
        let u = self.fixed_point(&r, u0, mass_u, positive, stop);
        let mut u = Mat::from_fn(n, nq, |i, q| u[i * nq + q]);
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
