//! `WaveletKernel`: the band-pass wavelet kernel g and the low-pass scaling kernel h.

/// A spectral wavelet design: `g` (band-pass, `g(0) = 0`) evaluated at `t·λ`, and `h`
/// (low-pass) evaluated at λ given the low end `λ_min` of the scale range. Implement it to use
/// another design.
pub trait WaveletKernel: Send + Sync {
    /// The wavelet kernel at `x = t λ`.
    fn g(&self, x: f64) -> f64;
    /// The scaling kernel at λ.
    fn h(&self, lambda: f64, lambda_min: f64) -> f64;
}

/// The SGWT "Mexican hat" design of the paper (spec §5):
/// `g(x) = x e^{−x}`, `h(λ) = 1.2 e^{−1} exp(−(λ / (0.4 λ_min))⁴)`.
///
/// ```
/// use asmw_wavelet::{MexicanHat, WaveletKernel};
/// assert!((MexicanHat.g(1.0) - (-1.0f64).exp()).abs() < 1e-15); // the maximum of g
/// assert!((MexicanHat.h(0.0, 5.0) - 1.2 / std::f64::consts::E).abs() < 1e-15);
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MexicanHat;

impl WaveletKernel for MexicanHat {
    fn g(&self, x: f64) -> f64 {
        x * (-x).exp()
    }

    fn h(&self, lambda: f64, lambda_min: f64) -> f64 {
        let r = lambda / (0.4 * lambda_min);
        1.2 * (-1.0f64).exp() * (-(r * r * r * r)).exp()
    }
}
