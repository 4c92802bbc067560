//! The spectral windowed Fourier transform descriptors WFT (Boscaini et al. 2015) and AWFT
//! (Melzi et al. 2016), as reconstructed in baselines-spec §1–2, in O(n·k²) per function and
//! window: no n × n matrix is formed.

use asmw_wavelet::Spectrum;
use faer::{Mat, Par};

use crate::functions::InputFunction;

/// WFT's choices (baselines-spec §1). The 48-D recipe is ours: the authors used 10 functions ×
/// 5 windows; the seed paper's 48-D cut is not published.
#[derive(Debug, Clone, PartialEq)]
pub struct WftOptions {
    /// Window scales τ (unit-area units). Default: 6 log-spaced in [0.001, 0.1].
    pub taus: Vec<f64>,
    /// Input functions. Default: geovec 1, 3, 4, 5, 6, constant, Fiedler, shape index.
    pub functions: Vec<InputFunction>,
}

impl Default for WftOptions {
    fn default() -> Self {
        use InputFunction::*;
        WftOptions {
            taus: log_spaced(0.001, 0.1, 6),
            functions: vec![
                Geovec(1),
                Geovec(3),
                Geovec(4),
                Geovec(5),
                Geovec(6),
                Constant,
                Fiedler,
                ShapeIndex,
            ],
        }
    }
}

/// How AWFT puts the ALBO eigenvalues on the LBO's scale before the window `exp(−τ A λ)`.
///
/// The authors' code divides by the conductivity ratio 1 + α. In our convention
/// (`D_α = diag(1/(1+α), 1, 1)`: the conductivity across one direction is lowered, not raised)
/// the ALBO's eigenvalues already lie at or below the LBO's, and dividing them again flattens
/// the windows: on the first 10 pairs (both directions) AWFT's mean geodesic error was 0.333
/// with the division and 0.227 without on FAUST_r, 0.395 and 0.323 on the synthetic collection
/// (`cargo xtask eval [--dataset DIR] --pairs 10 --descriptors awft --awft-scaling ratio|none`).
/// So the default is [`EigenvalueScaling::None`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EigenvalueScaling {
    /// `λ / (1 + α)`, the conductivity ratio, as the authors' code does.
    ConductivityRatio,
    /// The ALBO's eigenvalues as they are (the default).
    #[default]
    None,
}

impl EigenvalueScaling {
    /// Parses `ratio` (the authors' division by 1 + α) or `none`.
    pub fn parse(s: &str) -> Option<Self> {
        match s.to_ascii_lowercase().as_str() {
            "ratio" => Some(EigenvalueScaling::ConductivityRatio),
            "none" => Some(EigenvalueScaling::None),
            _ => None,
        }
    }
}

/// AWFT's choices (baselines-spec §2). The 48-D recipe is ours: 2 windows × 4 angles × 2 α × 3
/// functions; the authors' 100 columns repeat entries.
#[derive(Debug, Clone, PartialEq)]
pub struct AwftOptions {
    /// Window scales τ. Default 0.002 and 0.05.
    pub taus: Vec<f64>,
    /// Anisotropies (extra ALBO solves). Default 100 and 300.
    pub alphas: Vec<f64>,
    /// Angles, evenly spaced in [0, π). Default 4 (0, π/4, π/2, 3π/4).
    pub angles: usize,
    /// Input functions (isotropic). Default geovec 3, shape index, Fiedler.
    pub functions: Vec<InputFunction>,
    /// Eigenvalue scale of the window.
    pub scaling: EigenvalueScaling,
}

impl Default for AwftOptions {
    fn default() -> Self {
        use InputFunction::*;
        AwftOptions {
            taus: vec![0.002, 0.05],
            alphas: vec![100.0, 300.0],
            angles: 4,
            functions: vec![Geovec(3), ShapeIndex, Fiedler],
            scaling: EigenvalueScaling::None,
        }
    }
}

/// `count` values log-spaced over `[lo, hi]`.
pub(crate) fn log_spaced(lo: f64, hi: f64, count: usize) -> Vec<f64> {
    if count == 1 {
        return vec![lo];
    }
    (0..count)
        .map(|i| (lo.ln() + (hi.ln() - lo.ln()) * i as f64 / (count - 1) as f64).exp())
        .collect()
}

/// The windowed Fourier power of each function in `functions` (values on the vertices) for each
/// window `tau`, on `spectrum` with eigenvalues multiplied by `eigen_scale` in the window:
/// column `f · taus.len() + t` is
///
/// ```text
/// d(x) = Σ_j (λ_j² / Σ_i λ_i²) · (√A Σ_l Q_f(j, l) c_l(x))²,
/// Q_f = Φᵀ diag(m f) Φ,   c_l(x) = ĝ_l φ_l(x) / √(Σ_l' ĝ_l'² φ_l'(x)²),   ĝ_l = exp(−τ s |λ_l − λ_1|)
/// ```
///
/// with `s = eigen_scale` (A for WFT; A / (1 + α) for AWFT by default). The eigenpairs past the
/// window's support (ĝ below 1e-20 of its peak: most of them for the large τ) are left out of
/// the sums over `l`, which gives the same power to rounding at a fraction of the work.
pub fn windowed_fourier_power(
    spectrum: &Spectrum,
    functions: &[Vec<f64>],
    taus: &[f64],
    eigen_scale: f64,
) -> Mat<f64> {
    let n = spectrum.vertex_count();
    let k = spectrum.len();
    let phi = spectrum.vectors();
    let mass = spectrum.mass();
    let area: f64 = mass.iter().sum();
    let lambda = spectrum.values();
    let l1 = lambda.first().copied().unwrap_or(0.0);
    let total: f64 = lambda.iter().map(|l| l * l).sum();
    let weights: Vec<f64> = lambda
        .iter()
        .map(|l| if total > 0.0 { l * l / total } else { 0.0 })
        .collect();
    let par = Par::rayon(0);
    // Q_f = Φᵀ diag(m f) Φ, one k × k matrix per function.
    let qs: Vec<Mat<f64>> = functions
        .iter()
        .map(|f| {
            let mf = Mat::<f64>::from_fn(n, k, |i, l| mass[i] * f[i] * phi[(i, l)]);
            let mut q = Mat::<f64>::zeros(k, k);
            faer::linalg::matmul::matmul(
                q.as_mut(),
                faer::Accum::Replace,
                phi.transpose(),
                mf.as_ref(),
                1.0,
                par,
            );
            q
        })
        .collect();
    let mut out = Mat::<f64>::zeros(n, functions.len() * taus.len());
    for (t, &tau) in taus.iter().enumerate() {
        let g: Vec<f64> = lambda
            .iter()
            .map(|&l| (-tau * eigen_scale * (l - l1).abs()).exp())
            .collect();
        let kept = window_support(&g);
        // C = Φ diag(ĝ), rows scaled to unit norm (a vertex where the window vanishes keeps 0),
        // on the window's support only.
        let mut c = Mat::<f64>::from_fn(n, kept, |i, l| g[l] * phi[(i, l)]);
        for i in 0..n {
            let norm = (0..kept).map(|l| c[(i, l)].powi(2)).sum::<f64>().sqrt();
            let inv = if norm > 0.0 { area.sqrt() / norm } else { 0.0 };
            for l in 0..kept {
                c[(i, l)] *= inv;
            }
        }
        for (fi, q) in qs.iter().enumerate() {
            // S = C Qᵀ (Q is symmetric), then the weighted power along each row.
            let mut s = Mat::<f64>::zeros(n, k);
            faer::linalg::matmul::matmul(
                s.as_mut(),
                faer::Accum::Replace,
                c.as_ref(),
                q.as_ref().subcols(0, kept).transpose(),
                1.0,
                par,
            );
            let col = fi * taus.len() + t;
            for (j, &w) in weights.iter().enumerate() {
                if w == 0.0 {
                    continue;
                }
                let sj = s.col_as_slice(j);
                for i in 0..n {
                    out[(i, col)] += w * sj[i] * sj[i];
                }
            }
        }
    }
    out
}

/// A window coefficient below this (relative to the largest, `ĝ_1 = 1`) is dropped: its terms
/// change `c_l(x)`, whose row norm is at least `ĝ_1 |φ_1(x)|`, by far less than a rounding
/// error, so the power is the same to rounding.
const WINDOW_CUTOFF: f64 = 1e-20;

/// How many leading eigenpairs the window `ĝ` reaches: the eigenvalues ascend, so `ĝ` falls
/// along them, and the pairs past the first coefficient below [`WINDOW_CUTOFF`] · max ĝ (with
/// a narrow window at large τ, most of them) are left out of the GEMMs (at least one is kept).
fn window_support(g: &[f64]) -> usize {
    let top = g.iter().copied().fold(0.0f64, f64::max);
    match g
        .iter()
        .position(|&x| x.is_nan() || x < WINDOW_CUTOFF * top)
    {
        Some(p) => p.max(1),
        None => g.len(),
    }
}

#[cfg(test)]
mod tests {
    use super::{window_support, EigenvalueScaling};

    #[test]
    fn the_window_support_is_its_leading_run_above_the_cutoff() {
        assert_eq!(window_support(&[1.0, 0.5, 1e-10]), 3);
        assert_eq!(window_support(&[1.0, 1e-19, 1e-21, 1e-30]), 2);
        assert_eq!(window_support(&[1.0, 1e-25, 1e-30]), 1);
        assert_eq!(window_support(&[0.0, 0.0]), 2);
        assert_eq!(window_support(&[]), 0);
    }

    #[test]
    fn scaling_names() {
        assert_eq!(
            EigenvalueScaling::parse("RATIO"),
            Some(EigenvalueScaling::ConductivityRatio)
        );
        assert_eq!(
            EigenvalueScaling::parse("none"),
            Some(EigenvalueScaling::None)
        );
        assert_eq!(EigenvalueScaling::parse("half"), None);
    }
}
