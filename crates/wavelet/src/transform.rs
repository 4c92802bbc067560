//! `Asmwt`: the forward and inverse spectral manifold wavelet transform of any signal, the
//! wavelet centred at a vertex, and the delta coefficients every descriptor is made of.
//!
//! With `f̂(k) = Σ_n a_n f(n) Φ_k(n)`:
//! `S_f(m) = a_m Σ_k h(λ_k) f̂(k) Φ_k(m)` and `W_f(t, m) = a_m Σ_k g(t λ_k) f̂(k) Φ_k(m)`
//! (spec §5). On the span of the K eigenvectors the J wavelets and the scaling function form a
//! frame; the inverse is its pseudo-inverse, per eigenvalue `1 / (h(λ)² + Σ_j g(t_j λ)²)`.

use faer::Mat;

use crate::error::WaveletError;
use crate::kernel::WaveletKernel;
use crate::scales::{ScaleSet, Scales};
use crate::spectrum::Spectrum;

/// How the coefficients of a delta at its own vertex are normalised (spec §6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DeltaNormalisation {
    /// `Σ_k g(tλ_k) Φ_k(i)²`: free of the local sampling density (measured better on remeshed
    /// shapes, see anchors.md).
    #[default]
    Intrinsic,
    /// `a_i Σ_k g(tλ_k) Φ_k(i)²`: the paper's literal form with the unit-mass delta.
    AreaWeighted,
}

/// Scaling and wavelet coefficients of a signal at every vertex.
#[derive(Debug, Clone, PartialEq)]
pub struct Coefficients {
    /// `S_f(m)`.
    pub scaling: Vec<f64>,
    /// `W_f(t_j, m)`, one vector per scale, coarsest first.
    pub wavelet: Vec<Vec<f64>>,
}

/// The transform on one spectrum with one kernel and scale set.
#[derive(Debug, Clone)]
pub struct Asmwt<'s, K: WaveletKernel> {
    spectrum: &'s Spectrum,
    kernel: K,
    scales: Scales,
    /// `h(λ_k)`.
    h: Vec<f64>,
    /// `g(t_j λ_k)`, J rows of K.
    g: Vec<Vec<f64>>,
}

impl<'s, K: WaveletKernel> Asmwt<'s, K> {
    /// Prepares the kernels on `spectrum` at the scales `set` resolves to.
    pub fn new(spectrum: &'s Spectrum, kernel: K, set: &ScaleSet) -> Result<Self, WaveletError> {
        let scales = set.resolve(spectrum)?;
        let h = spectrum
            .values()
            .iter()
            .map(|&l| kernel.h(l, scales.lambda_min))
            .collect();
        let g = scales
            .t
            .iter()
            .map(|&t| spectrum.values().iter().map(|&l| kernel.g(t * l)).collect())
            .collect();
        Ok(Asmwt {
            spectrum,
            kernel,
            scales,
            h,
            g,
        })
    }

    /// The scales in use.
    pub fn scales(&self) -> &Scales {
        &self.scales
    }

    /// The kernel.
    pub fn kernel(&self) -> &K {
        &self.kernel
    }

    /// Number of wavelet scales J.
    pub fn scale_count(&self) -> usize {
        self.g.len()
    }

    fn filtered(&self, fhat: &[f64], kernel: &[f64]) -> Vec<f64> {
        let c: Vec<f64> = fhat.iter().zip(kernel).map(|(f, k)| f * k).collect();
        let mut out = self.spectrum.synthesise(&c);
        for (o, a) in out.iter_mut().zip(self.spectrum.mass()) {
            *o *= a;
        }
        out
    }

    /// Scaling and wavelet coefficients of `f` at every vertex.
    pub fn forward(&self, f: &[f64]) -> Result<Coefficients, WaveletError> {
        let fhat = self.spectrum.analyse(f)?;
        Ok(Coefficients {
            scaling: self.filtered(&fhat, &self.h),
            wavelet: self.g.iter().map(|g| self.filtered(&fhat, g)).collect(),
        })
    }

    /// The signal (in the span of the eigenvectors) whose coefficients are nearest `c`: the
    /// frame pseudo-inverse. Exact for coefficients of a band-limited signal.
    pub fn inverse(&self, c: &Coefficients) -> Result<Vec<f64>, WaveletError> {
        let n = self.spectrum.vertex_count();
        if c.scaling.len() != n
            || c.wavelet.len() != self.g.len()
            || c.wavelet.iter().any(|w| w.len() != n)
        {
            return Err(WaveletError::Dimension(format!(
                "coefficients do not match {} vertices and {} scales",
                n,
                self.g.len()
            )));
        }
        let unweight = |v: &[f64]| -> Vec<f64> {
            v.iter()
                .zip(self.spectrum.mass())
                .map(|(x, a)| x / a)
                .collect()
        };
        let s_hat = self.spectrum.analyse(&unweight(&c.scaling))?;
        let w_hat: Vec<Vec<f64>> = c
            .wavelet
            .iter()
            .map(|w| self.spectrum.analyse(&unweight(w)))
            .collect::<Result<_, _>>()?;
        let fhat: Vec<f64> = (0..self.spectrum.len())
            .map(|k| {
                let mut num = self.h[k] * s_hat[k];
                let mut den = self.h[k] * self.h[k];
                for (g, wh) in self.g.iter().zip(&w_hat) {
                    num += g[k] * wh[k];
                    den += g[k] * g[k];
                }
                if den > 0.0 {
                    num / den
                } else {
                    0.0
                }
            })
            .collect();
        Ok(self.spectrum.synthesise(&fhat))
    }

    /// The wavelet `Ψ_{t_j, m}(x) = Σ_k g(t_j λ_k) Φ_k(m) Φ_k(x)` centred at vertex `m` as a
    /// function on the vertices (`scale = None`: the scaling function, with h).
    pub fn wavelet_at(&self, scale: Option<usize>, m: usize) -> Result<Vec<f64>, WaveletError> {
        if m >= self.spectrum.vertex_count() {
            return Err(WaveletError::Dimension(format!("vertex {m} out of range")));
        }
        let kernel = match scale {
            None => &self.h,
            Some(j) => self
                .g
                .get(j)
                .ok_or_else(|| WaveletError::Dimension(format!("scale {j} of {}", self.g.len())))?,
        };
        let phi = self.spectrum.vectors();
        let c: Vec<f64> = (0..self.spectrum.len())
            .map(|k| kernel[k] * phi[(m, k)])
            .collect();
        Ok(self.spectrum.synthesise(&c))
    }

    /// For every vertex i, the coefficients of the delta at i evaluated at i:
    /// columns `[S, W_1, …, W_J]` (n × (J + 1)), with `Σ_k kernel(λ_k) Φ_k(i)²` times 1 or a_i.
    ///
    /// With the unit-mass delta `δ_i` (`<δ_i, f>_A = f(i)`), `forward(δ_i)` at i equals the
    /// `AreaWeighted` row.
    pub fn delta_diagonal(&self, norm: DeltaNormalisation) -> Mat<f64> {
        let n = self.spectrum.vertex_count();
        let k = self.spectrum.len();
        let phi = self.spectrum.vectors();
        let j = self.g.len();
        let mut out = Mat::<f64>::zeros(n, j + 1);
        for kk in 0..k {
            let col = phi.col_as_slice(kk);
            let hk = self.h[kk];
            for (i, &p) in col.iter().enumerate() {
                out[(i, 0)] += hk * p * p;
            }
            for (s, g) in self.g.iter().enumerate() {
                let gk = g[kk];
                for (i, &p) in col.iter().enumerate() {
                    out[(i, s + 1)] += gk * p * p;
                }
            }
        }
        if norm == DeltaNormalisation::AreaWeighted {
            for (i, &a) in self.spectrum.mass().iter().enumerate() {
                for c in 0..=j {
                    out[(i, c)] *= a;
                }
            }
        }
        out
    }
}
