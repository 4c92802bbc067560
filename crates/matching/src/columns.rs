//! Descriptor columns scaled under a shape's mass: the one normalisation the fit, the discrete
//! optimisation and the map score share.

use faer::{Mat, MatRef};

/// `‖f_c‖_M = √(Σ_i M_i f_ic²)` of every column.
pub(crate) fn mass_norms(f: MatRef<'_, f64>, mass: &[f64]) -> Vec<f64> {
    (0..f.ncols())
        .map(|c| {
            (0..f.nrows())
                .map(|i| mass[i] * f[(i, c)].powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .collect()
}

/// The columns scaled to unit root-mean-square `‖f‖_M / √area` (zero columns stay zero): a
/// normalisation invariant to a global scaling of the shape.
pub(crate) fn unit_rms(f: MatRef<'_, f64>, mass: &[f64]) -> Mat<f64> {
    let root_area = mass.iter().sum::<f64>().sqrt();
    let scale: Vec<f64> = mass_norms(f, mass)
        .into_iter()
        .map(|n| if n > 0.0 { root_area / n } else { 0.0 })
        .collect();
    Mat::from_fn(f.nrows(), f.ncols(), |i, c| f[(i, c)] * scale[c])
}
