//! `ColumnNormalisation`: one scaling of every descriptor dimension, applied to all descriptors
//! of a comparison.

use faer::Mat;

/// How each descriptor dimension (column) is scaled before matching.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ColumnNormalisation {
    /// Unit area-weighted RMS over the surface, `d ← d / sqrt(Σ a_i d_i² / Σ a_i)`: independent
    /// of the resolution (the default).
    #[default]
    AreaRms,
    /// Unit L2 norm over the vertices (the reference pipeline's choice; grows with √N, so only
    /// for meshes of equal resolution).
    L2,
    /// Raw values.
    None,
}

impl ColumnNormalisation {
    /// Parses `area-rms`, `l2` or `none`, the names the evaluation and the Python package take.
    ///
    /// ```
    /// use asmw_descriptor::ColumnNormalisation;
    /// assert_eq!(ColumnNormalisation::parse("l2"), Some(ColumnNormalisation::L2));
    /// assert_eq!(ColumnNormalisation::parse("max"), None);
    /// ```
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "area-rms" => Some(ColumnNormalisation::AreaRms),
            "l2" => Some(ColumnNormalisation::L2),
            "none" => Some(ColumnNormalisation::None),
            _ => None,
        }
    }
}

/// Scales the columns of `d` in place.
pub fn normalise_columns(d: &mut Mat<f64>, mass: &[f64], how: ColumnNormalisation) {
    let total: f64 = mass.iter().sum();
    for c in 0..d.ncols() {
        let col = d.col_as_slice_mut(c);
        let norm = match how {
            ColumnNormalisation::None => continue,
            ColumnNormalisation::L2 => col.iter().map(|x| x * x).sum::<f64>().sqrt(),
            ColumnNormalisation::AreaRms => {
                (col.iter().zip(mass).map(|(x, a)| a * x * x).sum::<f64>() / total).sqrt()
            }
        };
        if norm > 0.0 && norm.is_finite() {
            col.iter_mut().for_each(|x| *x /= norm);
        }
    }
}
