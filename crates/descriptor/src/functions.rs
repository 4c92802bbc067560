//! The input functions of WFT and AWFT (baselines-spec §1): geovec bumps along the isotropic
//! spectrum, the constant, the Fiedler vector and the shape index.

use asmw_mesh::VertexCurvatures;
use asmw_wavelet::Spectrum;

/// One function on the vertices that the windowed Fourier transforms analyse.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InputFunction {
    /// `g_m(x) = Σ_l φ̃_l(x)² exp(−(λ̃_l − μ_m)² / (2σ²))`, `μ_m = (m − 1)σ`, `σ = λ̃_k / 149`,
    /// in unit-area units (λ̃ = λ·A, φ̃ = φ·√A): a Gaussian bump along the spectrum, m ≥ 1.
    Geovec(usize),
    /// `f = 1`.
    Constant,
    /// The Fiedler vector φ_2 (sign as the solver returned it: WFT is quadratic in f).
    Fiedler,
    /// `−(2/π) atan((κ_M + κ_m) / (κ_M − κ_m))`, 0 where both curvatures vanish.
    ShapeIndex,
}

impl InputFunction {
    /// A short label (`"geovec3"`, `"const"`, `"fiedler"`, `"si"`).
    pub fn label(self) -> String {
        match self {
            InputFunction::Geovec(m) => format!("geovec{m}"),
            InputFunction::Constant => "const".into(),
            InputFunction::Fiedler => "fiedler".into(),
            InputFunction::ShapeIndex => "si".into(),
        }
    }

    /// Parses a label as [`Self::label`] writes it (case-insensitive; `"shape-index"` and
    /// `"constant"` also accepted), geovec numbered from 1.
    ///
    /// ```
    /// use asmw_descriptor::InputFunction;
    /// assert_eq!(InputFunction::parse("geovec3"), Some(InputFunction::Geovec(3)));
    /// assert_eq!(InputFunction::parse("geovec0"), None);
    /// ```
    pub fn parse(s: &str) -> Option<Self> {
        let s = s.to_ascii_lowercase();
        Some(match s.as_str() {
            "const" | "constant" => InputFunction::Constant,
            "fiedler" => InputFunction::Fiedler,
            "si" | "shape-index" => InputFunction::ShapeIndex,
            _ => match s.strip_prefix("geovec")?.parse::<usize>().ok()? {
                0 => return None,
                m => InputFunction::Geovec(m),
            },
        })
    }

    /// Whether it needs the principal curvatures.
    pub fn needs_curvature(self) -> bool {
        self == InputFunction::ShapeIndex
    }
}

/// The shape index of each vertex from its principal curvatures (in [−1, 1], scale-invariant).
///
/// ```
/// use asmw_descriptor::functions::shape_index;
/// use asmw_mesh::{curvature::vertex_curvatures, primitives, CurvatureOptions};
/// let opts = CurvatureOptions::default();
/// // Umbilic and convex (outward normals): −1, up to the discrete curvature's anisotropy.
/// let sphere = primitives::icosphere(3, 2.0)?;
/// assert!(shape_index(&vertex_curvatures(&sphere, &opts)).iter().all(|s| (s + 1.0).abs() < 0.02));
/// // A cylinder (κ_m = 0): −(2/π) atan(1) = −1/2 away from the rims.
/// let cyl = primitives::cylinder(1.0, 4.0, 64, 32)?;
/// let si = shape_index(&vertex_curvatures(&cyl, &opts));
/// assert!((si[16 * 64] + 0.5).abs() < 0.02, "{}", si[16 * 64]);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn shape_index(vc: &VertexCurvatures) -> Vec<f64> {
    vc.k_max
        .iter()
        .zip(&vc.k_min)
        .map(|(&a, &b)| {
            let (hi, lo) = if a >= b { (a, b) } else { (b, a) };
            let s = -std::f64::consts::FRAC_2_PI * (hi + lo).atan2(hi - lo);
            if s.is_finite() {
                s
            } else {
                0.0
            }
        })
        .collect()
}

/// The values of `f` on the vertices: `iso` is the isotropic spectrum, `shape_index` is needed
/// only for [`InputFunction::ShapeIndex`].
pub fn evaluate(f: InputFunction, iso: &Spectrum, shape_index: Option<&[f64]>) -> Vec<f64> {
    let n = iso.vertex_count();
    match f {
        InputFunction::Constant => vec![1.0; n],
        InputFunction::Fiedler => iso
            .vectors()
            .col_as_slice(1.min(iso.len().saturating_sub(1)))
            .to_vec(),
        InputFunction::ShapeIndex => shape_index.map_or_else(|| vec![0.0; n], <[f64]>::to_vec),
        InputFunction::Geovec(m) => {
            let area: f64 = iso.mass().iter().sum();
            let values = iso.values();
            let sigma = values.last().copied().unwrap_or(0.0) * area / 149.0;
            let mu = m.saturating_sub(1) as f64 * sigma;
            let mut out = vec![0.0; n];
            if sigma.is_nan() || sigma <= 0.0 {
                return out;
            }
            for (l, &lam) in values.iter().enumerate() {
                let w = (-(lam * area - mu).powi(2) / (2.0 * sigma * sigma)).exp() * area;
                if w < 1e-300 {
                    continue;
                }
                for (o, p) in out.iter_mut().zip(iso.vectors().col_as_slice(l)) {
                    *o += w * p * p;
                }
            }
            out
        }
    }
}

#[cfg(test)]
mod tests {
    use super::InputFunction;

    #[test]
    fn every_label_parses_back() {
        use InputFunction::*;
        for f in [Geovec(1), Geovec(12), Constant, Fiedler, ShapeIndex] {
            assert_eq!(InputFunction::parse(&f.label()), Some(f));
            assert_eq!(InputFunction::parse(&f.label().to_uppercase()), Some(f));
        }
        for bad in [
            "", "geovec", "geovec0", "geovec-1", "geovecx", "si2", "fiedler ",
        ] {
            assert_eq!(InputFunction::parse(bad), None, "{bad:?}");
        }
    }
}
