//! Dense generalized eigensolvers: for small problems (and as the reference in tests), and for
//! projected pencils: `C = L⁻¹ B L⁻ᵀ` with `M = L Lᵀ`, full eigendecomposition, `φ = L⁻ᵀ ψ`.

use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::sparse::SparseColMatRef;
use faer::{Mat, Par, Side};

use crate::error::EigsError;
use crate::operator::Mass;

/// All eigenpairs of `B x = λ M x` (ascending), `Φᵀ M Φ = I`.
pub fn dense_generalized(
    b: SparseColMatRef<'_, usize, f64>,
    mass: &Mass<'_>,
    par: Par,
) -> Result<(Vec<f64>, Mat<f64>), EigsError> {
    let n = b.nrows();
    let md = match mass {
        Mass::Identity => Mat::<f64>::identity(n, n),
        Mass::Diagonal(d) => Mat::<f64>::from_fn(n, n, |i, j| if i == j { d[i] } else { 0.0 }),
        Mass::Sparse(m) => m.to_dense(),
    };
    dense_pencil(b.to_dense(), &md, 0.0, par).map_err(|e| match e {
        PencilError::NotDefinite(why) => {
            EigsError::MassNotPositive(format!("dense Cholesky failed: {why}"))
        }
        PencilError::Eigen(why) => EigsError::Factorization {
            sigma: f64::NAN,
            reason: format!("dense eigendecomposition failed: {why}"),
        },
    })
}

/// Why [`dense_pencil`] failed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum PencilError {
    /// `G` is not positive definite, or its Cholesky pivots spread by more than allowed.
    NotDefinite(String),
    /// The eigendecomposition did not converge (non-finite input).
    Eigen(String),
}

/// All eigenpairs of the dense symmetric pencil `H y = θ G y` (G's lower triangle read, all of
/// H), ascending, with `Yᵀ G Y = I`. `min_pivot`: the smallest Cholesky pivot of `G` allowed,
/// relative to the largest (0: positive definite is enough).
pub(crate) fn dense_pencil(
    h: Mat<f64>,
    g: &Mat<f64>,
    min_pivot: f64,
    par: Par,
) -> Result<(Vec<f64>, Mat<f64>), PencilError> {
    let n = h.nrows();
    let llt = g
        .llt(Side::Lower)
        .map_err(|e| PencilError::NotDefinite(format!("{e:?}")))?;
    let l = llt.L();
    let (dmin, dmax) = (0..n).fold((f64::INFINITY, 0.0f64), |(a, z), i| {
        (a.min(l[(i, i)]), z.max(l[(i, i)]))
    });
    if n > 0 && (dmin.is_nan() || dmin <= min_pivot * dmax) {
        return Err(PencilError::NotDefinite(format!(
            "pivots {dmin:.3e} .. {dmax:.3e}"
        )));
    }
    let mut c = h;
    solve_lower_triangular_in_place(l, c.as_mut(), par);
    let mut ct = c.transpose().to_owned();
    solve_lower_triangular_in_place(l, ct.as_mut(), par);
    let c = Mat::<f64>::from_fn(n, n, |i, j| 0.5 * (ct[(i, j)] + ct[(j, i)]));
    let evd = c
        .self_adjoint_eigen(Side::Lower)
        .map_err(|e| PencilError::Eigen(format!("{e:?}")))?;
    let values: Vec<f64> = (0..n).map(|i| evd.S()[i]).collect();
    let mut y = evd.U().to_owned();
    solve_upper_triangular_in_place(l.transpose(), y.as_mut(), par);
    Ok((values, y))
}

/// [`dense_pencil`] of `H` and `G` given by their lower triangles (the upper ones are not
/// read): the projected matrices of a Rayleigh–Ritz step, filled a block of columns at a time.
pub(crate) fn dense_pencil_lower(
    h: &Mat<f64>,
    g: &Mat<f64>,
    min_pivot: f64,
    par: Par,
) -> Result<(Vec<f64>, Mat<f64>), PencilError> {
    let m = h.nrows();
    let h = Mat::<f64>::from_fn(m, m, |i, j| h[(i.max(j), i.min(j))]);
    dense_pencil(h, g, min_pivot, par)
}
