//! `ScaleSet` (the choice: J, e_low, the λ_max policy) and `Scales` (the resulting t_1..t_J).

use crate::error::WaveletError;
use crate::spectrum::Spectrum;

/// Where the upper end λ_max of the spectrum in use comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LambdaMax {
    /// The largest computed eigenvalue λ_{K−1} (spec §5, the default).
    LargestComputed,
    /// A fixed value (to share scales across shapes).
    Fixed(f64),
}

/// The wavelet scales to use: `J` scales log-equispaced from `t_1 = 2/λ_min` (coarsest) to
/// `t_J = 1/λ_max` (finest), with `λ_min = λ_max / e_low`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScaleSet {
    /// Number of wavelet scales J.
    pub count: usize,
    /// `e_low = λ_max / λ_min` (SGWT's default 20); decides how much coarse information the
    /// scaling function lumps together.
    pub e_low: f64,
    /// The λ_max policy.
    pub lambda_max: LambdaMax,
}

impl Default for ScaleSet {
    fn default() -> Self {
        ScaleSet {
            count: 5,
            e_low: 20.0,
            lambda_max: LambdaMax::LargestComputed,
        }
    }
}

/// Concrete scales for one spectrum.
#[derive(Debug, Clone, PartialEq)]
pub struct Scales {
    /// `t_1 > … > t_J`, coarsest first.
    pub t: Vec<f64>,
    /// λ_min = λ_max / e_low.
    pub lambda_min: f64,
    /// λ_max.
    pub lambda_max: f64,
}

impl ScaleSet {
    /// The scales for `spectrum`.
    ///
    /// ```
    /// use asmw_wavelet::{LambdaMax, ScaleSet, Spectrum};
    /// let s = ScaleSet { count: 5, e_low: 20.0, lambda_max: LambdaMax::Fixed(100.0) };
    /// let spectrum = Spectrum::new(vec![0.0, 1.0], faer::Mat::identity(2, 2), vec![1.0; 2]).unwrap();
    /// let sc = s.resolve(&spectrum).unwrap();
    /// assert!((sc.t[0] - 2.0 / 5.0).abs() < 1e-15 && (sc.t[4] - 0.01).abs() < 1e-15);
    /// ```
    pub fn resolve(&self, spectrum: &Spectrum) -> Result<Scales, WaveletError> {
        if self.count == 0 {
            return Err(WaveletError::Invalid(
                "at least one wavelet scale is needed".into(),
            ));
        }
        if !(self.e_low.is_finite() && self.e_low > 0.0) {
            return Err(WaveletError::Invalid(format!(
                "e_low must be positive, got {}",
                self.e_low
            )));
        }
        let lambda_max = match self.lambda_max {
            LambdaMax::LargestComputed => spectrum.values().last().copied().unwrap_or(0.0),
            LambdaMax::Fixed(v) => v,
        };
        if !(lambda_max.is_finite() && lambda_max > 0.0) {
            return Err(WaveletError::Invalid(format!(
                "lambda_max must be positive, got {lambda_max} (a spectrum of zeros?)"
            )));
        }
        let lambda_min = lambda_max / self.e_low;
        let (t1, tj) = (2.0 / lambda_min, 1.0 / lambda_max);
        let j = self.count;
        let t = (0..j)
            .map(|i| {
                if j == 1 {
                    t1
                } else {
                    let s = i as f64 / (j - 1) as f64;
                    (t1.ln() + s * (tj.ln() - t1.ln())).exp()
                }
            })
            .collect();
        Ok(Scales {
            t,
            lambda_min,
            lambda_max,
        })
    }
}
