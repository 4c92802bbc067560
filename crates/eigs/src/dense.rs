//! Dense generalized eigensolver for small problems (and as the reference in tests):
//! `C = L⁻¹ B L⁻ᵀ` with `M = L Lᵀ`, full eigendecomposition, `φ = L⁻ᵀ ψ`.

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
    let bd = b.to_dense();
    let md = match mass {
        Mass::Identity => Mat::<f64>::identity(n, n),
        Mass::Diagonal(d) => Mat::<f64>::from_fn(n, n, |i, j| if i == j { d[i] } else { 0.0 }),
        Mass::Sparse(m) => m.to_dense(),
    };
    let llt = md
        .llt(Side::Lower)
        .map_err(|e| EigsError::MassNotPositive(format!("dense Cholesky failed: {e:?}")))?;
    let l = llt.L().to_owned();
    // C = L⁻¹ B L⁻ᵀ.
    let mut c = bd;
    solve_lower_triangular_in_place(l.as_ref(), c.as_mut(), par);
    let mut ct = c.transpose().to_owned();
    solve_lower_triangular_in_place(l.as_ref(), ct.as_mut(), par);
    let c = Mat::<f64>::from_fn(n, n, |i, j| 0.5 * (ct[(i, j)] + ct[(j, i)]));
    let evd = c
        .self_adjoint_eigen(Side::Lower)
        .map_err(|e| EigsError::Factorization {
            sigma: f64::NAN,
            reason: format!("dense eigendecomposition failed: {e:?}"),
        })?;
    let values: Vec<f64> = (0..n).map(|i| evd.S()[i]).collect();
    let mut phi = evd.U().to_owned();
    solve_upper_triangular_in_place(l.transpose(), phi.as_mut(), par);
    Ok((values, phi))
}
