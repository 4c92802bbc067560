//! What a solve returns (`EigenPairs`) and how its accuracy is measured: residuals, relative
//! residuals, Rayleigh quotients, the projected pencil of a Rayleigh–Ritz step, and the norms
//! and scales of the matrices.

use faer::linalg::matmul::matmul;
use faer::sparse::SparseColMatRef;
use faer::{Accum, Mat, MatRef, Par};

use crate::operator::{LinearOperator, Mass};

/// Eigenpairs of `B φ = λ M φ`, ascending.
#[derive(Debug, Clone)]
pub struct EigenPairs {
    /// Eigenvalues λ, ascending.
    pub values: Vec<f64>,
    /// Eigenvectors as columns (n × k), M-orthonormal.
    pub vectors: Mat<f64>,
    /// `‖B φ_i − λ_i M φ_i‖₂` of each pair.
    pub residuals: Vec<f64>,
    /// Thick restarts made (0 for the dense path).
    pub restarts: usize,
    /// Applications of the shift-inverted operator (linear solves, refinement steps included).
    pub operator_applications: usize,
    /// Whether the Lanczos solves were refined (one correction step each; see
    /// [`RefineSolves`]).
    pub refined: bool,
    /// Polish steps kept (see [`EigsConfig::polish`]).
    pub polish_steps: usize,
    /// Pairs repaired after the polish (see [`EigsConfig::polish`]; 0 when none was needed or
    /// the repair was not kept).
    pub repaired_pairs: usize,
    /// The shift used.
    pub sigma: f64,
    /// `‖B‖₁`, an upper bound of `‖B‖₂`, for relative residuals.
    pub b_norm: f64,
}

impl EigenPairs {
    /// Number of pairs.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Largest `‖B φ − λ M φ‖ / (‖B‖₁ ‖φ‖)`.
    pub fn max_relative_residual(&self) -> f64 {
        max_relative_residual(&self.residuals, self.vectors.as_ref(), self.b_norm)
    }
}

/// Largest `residuals[i] / (b_norm ‖vectors[:, i]‖₂)`.
pub(super) fn max_relative_residual(
    residuals: &[f64],
    vectors: MatRef<'_, f64>,
    b_norm: f64,
) -> f64 {
    relative_residuals(residuals, vectors, b_norm)
        .into_iter()
        .fold(0.0, f64::max)
}

/// `residuals[i] / (b_norm ‖vectors[:, i]‖₂)` of each pair.
pub(super) fn relative_residuals(
    residuals: &[f64],
    vectors: MatRef<'_, f64>,
    b_norm: f64,
) -> Vec<f64> {
    residuals
        .iter()
        .enumerate()
        .map(|(i, &r)| {
            let nrm = vectors.col(i).iter().map(|x| x * x).sum::<f64>().sqrt();
            r / (b_norm * nrm).max(f64::MIN_POSITIVE)
        })
        .collect()
}

pub(super) fn one_norm(b: SparseColMatRef<'_, usize, f64>) -> f64 {
    let s = b.symbolic();
    (0..b.ncols())
        .map(|j| {
            b.val()[s.col_ptr()[j]..s.col_ptr()[j + 1]]
                .iter()
                .map(|x| x.abs())
                .sum::<f64>()
        })
        .fold(0.0, f64::max)
}

/// `‖M‖₁`.
pub(super) fn mass_norm(mass: &Mass<'_>) -> f64 {
    match mass {
        Mass::Identity => 1.0,
        Mass::Diagonal(d) => d.iter().fold(0.0, |a, &x| a.max(x.abs())),
        Mass::Sparse(m) => one_norm(*m),
    }
}

/// `Σ |a_jj|` of a sparse matrix, read from its stored entries (rows sorted per column).
pub(super) fn diagonal_abs_sum(a: SparseColMatRef<'_, usize, f64>) -> f64 {
    let s = a.symbolic();
    (0..a.ncols().min(a.nrows()))
        .map(|j| {
            let (start, end) = (s.col_ptr()[j], s.col_ptr()[j + 1]);
            match s.row_idx()[start..end].binary_search(&j) {
                Ok(p) => a.val()[start + p].abs(),
                Err(_) => 0.0,
            }
        })
        .sum()
}

/// `tr B / tr M`, the scale of the spectrum (1 when either trace vanishes).
pub(super) fn trace_ratio(b: SparseColMatRef<'_, usize, f64>, mass: &Mass<'_>) -> f64 {
    let tb = diagonal_abs_sum(b);
    let tm: f64 = match mass {
        Mass::Identity => b.nrows() as f64,
        Mass::Diagonal(d) => d.iter().sum(),
        Mass::Sparse(m) => diagonal_abs_sum(*m),
    };
    if tb > 0.0 && tm > 0.0 {
        tb / tm
    } else {
        1.0
    }
}

/// `φᵀBφ / φᵀMφ` of each column — second-order accurate eigenvalues from the vectors, free of
/// the error the shift-inverted operator carries near a nearly singular `B − σM` — and the
/// residual `‖Bφ − λMφ‖₂` at that value, from one product with B.
pub(super) fn rayleigh_pairs(
    b: SparseColMatRef<'_, usize, f64>,
    mass: &Mass<'_>,
    phi: MatRef<'_, f64>,
    par: Par,
) -> (Vec<f64>, Vec<f64>) {
    let mut values = Vec::with_capacity(phi.ncols());
    let mut res = Vec::with_capacity(phi.ncols());
    for_column_blocks(b, mass, phi, par, |x, bx, mx, _| {
        for j in 0..x.ncols() {
            let (xs, bs, ms) = (column(x, j), column(bx, j), column(mx, j));
            let (mut num, mut den) = (0.0, 0.0);
            for ((&xi, &bi), &mi) in xs.iter().zip(bs.iter()).zip(ms.iter()) {
                num += xi * bi;
                den += xi * mi;
            }
            let lam = num / den;
            values.push(lam);
            res.push(residual_norm(&bs, &ms, lam));
        }
    });
    (values, res)
}

/// `‖Bφ − λMφ‖₂` from the columns `Bφ` and `Mφ`.
pub(super) fn residual_norm(bphi: &[f64], mphi: &[f64], lam: f64) -> f64 {
    bphi.iter()
        .zip(mphi)
        .map(|(&b, &m)| (b - lam * m).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// Column j as a slice (borrowed when contiguous).
pub(super) fn column<'a>(m: MatRef<'a, f64>, j: usize) -> std::borrow::Cow<'a, [f64]> {
    match m.col(j).try_as_col_major() {
        Some(c) => std::borrow::Cow::Borrowed(c.as_slice()),
        None => std::borrow::Cow::Owned(m.col(j).iter().copied().collect()),
    }
}

/// Calls `f(x, Bx, Mx, first column)` for blocks of 16 columns of `phi` (small temporaries).
pub(crate) fn for_column_blocks(
    b: SparseColMatRef<'_, usize, f64>,
    mass: &Mass<'_>,
    phi: MatRef<'_, f64>,
    par: Par,
    mut f: impl FnMut(MatRef<'_, f64>, MatRef<'_, f64>, MatRef<'_, f64>, usize),
) {
    let (n, k) = (phi.nrows(), phi.ncols());
    let width = 16.min(k.max(1));
    let mut bx = Mat::<f64>::zeros(n, width);
    let mut mx = Mat::<f64>::zeros(n, width);
    let mut c0 = 0;
    while c0 < k {
        let w = width.min(k - c0);
        let x = phi.subcols(c0, w);
        b.apply(x, bx.as_mut().subcols_mut(0, w), par);
        mass.apply(x, mx.as_mut().subcols_mut(0, w), par);
        f(x, bx.as_ref().subcols(0, w), mx.as_ref().subcols(0, w), c0);
        c0 += w;
    }
}

/// Lower triangles of `Zᵀ M Z` and `Zᵀ B Z` for `Z = [parts…]` side by side (never copied into
/// one matrix), a block of 16 columns at a time: the projected pencil of a Rayleigh–Ritz step.
pub(crate) fn lower_projections(
    b: SparseColMatRef<'_, usize, f64>,
    mass: &Mass<'_>,
    parts: &[MatRef<'_, f64>],
    par: Par,
) -> (Mat<f64>, Mat<f64>) {
    let m: usize = parts.iter().map(|p| p.ncols()).sum();
    let mut g = Mat::<f64>::zeros(m, m);
    let mut h = Mat::<f64>::zeros(m, m);
    let mut offset = 0;
    for (pi, part) in parts.iter().enumerate() {
        for_column_blocks(b, mass, *part, par, |cols, bx, mx, c0| {
            let (col, bw) = (offset + c0, cols.ncols());
            // Rows col.. of Z: the rest of this part, then every later part.
            let mut row_offset = offset;
            for q in &parts[pi..] {
                let from = col.max(row_offset) - row_offset;
                let rows = q.ncols() - from;
                for (out, prod) in [(&mut g, mx), (&mut h, bx)] {
                    matmul(
                        out.as_mut().submatrix_mut(row_offset + from, col, rows, bw),
                        Accum::Replace,
                        q.subcols(from, rows).transpose(),
                        prod,
                        1.0,
                        par,
                    );
                }
                row_offset += q.ncols();
            }
        });
        offset += part.ncols();
    }
    (g, h)
}

/// `XᵀMX`, symmetrised: the M-Gram matrix of X's columns.
pub(super) fn mass_gram(x: MatRef<'_, f64>, mass: &Mass<'_>, par: Par) -> Mat<f64> {
    let (n, c) = (x.nrows(), x.ncols());
    let mut mx = Mat::<f64>::zeros(n, c);
    mass.apply(x, mx.as_mut(), par);
    let mut gram = Mat::<f64>::zeros(c, c);
    matmul(
        gram.as_mut(),
        Accum::Replace,
        x.transpose(),
        mx.as_ref(),
        1.0,
        par,
    );
    Mat::<f64>::from_fn(c, c, |i, j| 0.5 * (gram[(i, j)] + gram[(j, i)]))
}

/// `X L⁻ᵀ` for `gram = XᵀMX = LLᵀ` ([`mass_gram`]): X's columns made exactly M-orthonormal,
/// spanning what they spanned. `None` when the Gram matrix is not positive definite.
pub(super) fn m_orthonormalised(x: MatRef<'_, f64>, gram: &Mat<f64>, par: Par) -> Option<Mat<f64>> {
    let llt = gram.llt(faer::Side::Lower).ok()?;
    let mut t = x.transpose().to_owned();
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(llt.L(), t.as_mut(), par);
    Some(t.transpose().to_owned())
}

/// Residuals `‖B φ_i − λ_i M φ_i‖₂`.
pub(super) fn residuals(
    b: SparseColMatRef<'_, usize, f64>,
    mass: &Mass<'_>,
    values: &[f64],
    vectors: MatRef<'_, f64>,
    par: Par,
) -> Vec<f64> {
    let mut out = Vec::with_capacity(vectors.ncols());
    for_column_blocks(b, mass, vectors, par, |x, bx, mx, c0| {
        for j in 0..x.ncols() {
            out.push(residual_norm(
                &column(bx, j),
                &column(mx, j),
                values[c0 + j],
            ));
        }
    });
    out
}

/// Values ascending, with their vectors and residuals in the same order.
pub(super) fn sorted(
    values: Vec<f64>,
    vectors: Mat<f64>,
    res: Vec<f64>,
) -> (Vec<f64>, Mat<f64>, Vec<f64>) {
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
    // Already ascending (the usual case): no second n × k copy.
    if order.iter().enumerate().all(|(i, &o)| i == o) {
        return (values, vectors, res);
    }
    let v = order.iter().map(|&i| values[i]).collect();
    let x = Mat::<f64>::from_fn(vectors.nrows(), order.len(), |r, c| vectors[(r, order[c])]);
    let r = order.iter().map(|&i| res[i]).collect();
    (v, x, r)
}
