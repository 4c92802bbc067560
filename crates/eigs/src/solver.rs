//! The user API: `EigsConfig`, `solve`, `EigenSolver` (which reuses the symbolic factorisation
//! across matrices of one pattern) and `EigenPairs`.

use faer::linalg::matmul::matmul;
use faer::sparse::SparseColMatRef;
use faer::{Accum, Mat, MatMut, MatRef, Par};

use crate::dense::dense_generalized;
use crate::error::EigsError;
use crate::factor::{shifted, ShiftInvert, SymbolicShiftInvert};
use crate::lanczos::{thick_restart_lanczos, LanczosOptions, RitzOrder, START_POWER};
use crate::nearest;
use crate::operator::{LinearOperator, Mass};
use crate::polish::polish;
use crate::refine::Refinement;
use crate::repair::repair;

/// Which eigenvalues.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Target {
    /// The k smallest, for positive semi-definite `B` (Laplacians). For k ≥ 24 (and
    /// [`EigsConfig::interior_shift`]), shift-invert about an interior σ with about 0.55k
    /// eigenvalues below it, an LDLᵀ whose inertia proves that none of those is missed (σ is
    /// moved into a gap when it lands within a quarter spacing of an eigenvalue); if no
    /// such σ is found or a check fails, and for smaller k, about a σ below 0 scaled to the
    /// problem, `σ = −10⁻⁴ · tr B / tr M` (a far smaller |σ| makes `B − σM` so nearly singular
    /// that rounding in the solves limits the residuals).
    Smallest,
    /// The k nearest σ (shift-invert about σ; an LDLᵀ if σ may be inside the spectrum).
    Nearest(f64),
}

/// How many threads faer and rayon may use for one solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Threads {
    /// One thread (the plan when solving several problems in parallel, one per thread).
    Sequential,
    /// rayon's global pool with this many threads (0: all).
    Rayon(usize),
}

impl Threads {
    pub(crate) fn par(self) -> Par {
        match self {
            Threads::Sequential => Par::Seq,
            Threads::Rayon(1) => Par::Seq,
            Threads::Rayon(t) => Par::rayon(t),
        }
    }
}

/// Whether the Lanczos iteration's shift-invert solves get one step of iterative refinement
/// (`x ← x + (B − σM)⁻¹ (b − (B − σM) x)`: one more solve and one product with B and M each).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RefineSolves {
    /// When the backward error measured on the start block's solves exceeds the tolerance:
    /// the unpivoted LDLᵀ of an interior shift loses accuracy on large meshes (measured at
    /// K = 200 on FAUST_r tr_reg_000: 2e-15 at 5K and 20K vertices, 4e-14 at 80K), and what
    /// the solves lose the eigenvectors keep.
    Auto,
    /// Every solve after the start block.
    Always,
    /// None.
    Never,
}

/// Options of a solve.
#[derive(Debug, Clone, PartialEq)]
pub struct EigsConfig {
    /// Number of eigenpairs.
    pub k: usize,
    /// Which ones.
    pub target: Target,
    /// Convergence: Ritz residual ≤ `tol` × |μ| in the shift-inverted problem.
    pub tol: f64,
    /// Most thick restarts before giving up with [`EigsError::NotConverged`].
    pub max_restarts: usize,
    /// Vectors per Lanczos block (solves per block; GEMM width of the reorthogonalisation).
    pub block_size: usize,
    /// Krylov basis size; `None`: `max(3k/2, k + 4·block)` (measured at K = 200: 300 columns are
    /// as fast as 400 at 5K–80K vertices, with locking keeping the extra restarts cheap).
    pub basis_size: Option<usize>,
    /// Seed of the random start block.
    pub seed: u64,
    /// Threads.
    pub threads: Threads,
    /// Problems of at most this dimension are solved densely.
    pub dense_below: usize,
    /// Spectrum slices for [`Target::Smallest`]: the wanted range is cut into this many
    /// intervals, each solved by shift-invert about its own centre (LDLᵀ), so that every Krylov
    /// basis stays small. `None` or `Some(1)`: one slice — measured faster for K = 200 at 5K
    /// and 20K vertices (interior slices need more solves per wanted pair than they save in
    /// reorthogonalisation), so slicing is opt-in.
    pub slices: Option<usize>,
    /// For [`Target::Smallest`] with k ≥ 24: shift-invert about an interior σ near λ_{k/2},
    /// found from the inertia of `B − σM` and checked against it (see [`Target::Smallest`];
    /// measured at K = 200: 442 solves, 16 of them the probe that keeps σ off an eigenvalue,
    /// against 642); `false` keeps the shift below the spectrum.
    pub interior_shift: bool,
    /// For [`Target::Smallest`]: after convergence, Rayleigh–Ritz steps of the pencil (B, M)
    /// itself on `(B − σ₀M)⁻¹ M Φ`, with a Cholesky below the spectrum (per step k more solves
    /// and three n × k × k products, one more factorisation in all). Each step is kept only
    /// when it lowers the largest residual, and repeated (at most 3) while the largest still
    /// exceeds 8× the median and the step at least halved it. It damps what the shift-inverted
    /// convergence test leaves in `‖Bφ − λMφ‖` (mostly modes far above the wanted range).
    /// Pairs still above 6× the median (and above 1e-15 relative) are then repaired: a
    /// Rayleigh–Ritz step on `[Φ, W]`, `W` their image under an LDLᵀ at their mean eigenvalue
    /// (refined solves) outside span Φ, which removes the modes just above them that a step
    /// from below the spectrum barely damps (kept only if it lowers the largest residual).
    /// Measured at K = 200 on FAUST_r and its subdivisions (cotangent Laplacian, largest
    /// relative residual): at tol 1e-12, 5.2e-14 → 7.4e-15 at 5K; with tol 1e-14 see
    /// [`EigsConfig::accurate`]. Off by default.
    pub polish: bool,
    /// Iterative refinement of the Lanczos solves ([`RefineSolves::Auto`] by default).
    pub refine: RefineSolves,
}

impl Default for EigsConfig {
    fn default() -> Self {
        EigsConfig {
            k: 200,
            target: Target::Smallest,
            tol: 1e-12,
            max_restarts: 200,
            block_size: 6,
            basis_size: None,
            seed: 0x5EED,
            threads: Threads::Sequential,
            dense_below: 64,
            slices: None,
            interior_shift: true,
            polish: false,
            refine: RefineSolves::Auto,
        }
    }
}

impl EigsConfig {
    /// Residuals at the rounding floor, as scipy's `eigsh` (tol = 0) gives them: tolerance
    /// 1e-14 and [`EigsConfig::polish`], with the defaults otherwise. Measured at K = 200 on
    /// FAUST_r tr_reg_000 and its subdivisions (cotangent Laplacian, scipy in the same run):
    /// largest relative residual 1.2e-15 at 5K vertices (scipy 1.4–2.4e-15), 3.8e-16 at 20K
    /// (1.3e-15), 7.0e-16 at 80K (0.8–1.7e-15), at 5.4–5.8×, 3.7× and 3.7–4.0× scipy's speed
    /// (the defaults: 7–8×, with residuals of 5e-14 to 1.3e-13).
    ///
    /// ```
    /// let cfg = asmw_eigs::EigsConfig { k: 50, ..asmw_eigs::EigsConfig::accurate() };
    /// assert!(cfg.polish && cfg.tol <= 1e-14);
    /// ```
    pub fn accurate() -> Self {
        EigsConfig {
            tol: 1e-14,
            polish: true,
            ..EigsConfig::default()
        }
    }
}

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
fn max_relative_residual(residuals: &[f64], vectors: MatRef<'_, f64>, b_norm: f64) -> f64 {
    relative_residuals(residuals, vectors, b_norm)
        .into_iter()
        .fold(0.0, f64::max)
}

/// `residuals[i] / (b_norm ‖vectors[:, i]‖₂)` of each pair.
fn relative_residuals(residuals: &[f64], vectors: MatRef<'_, f64>, b_norm: f64) -> Vec<f64> {
    residuals
        .iter()
        .enumerate()
        .map(|(i, &r)| {
            let nrm = vectors.col(i).iter().map(|x| x * x).sum::<f64>().sqrt();
            r / (b_norm * nrm).max(f64::MIN_POSITIVE)
        })
        .collect()
}

fn check_inputs(
    b: SparseColMatRef<'_, usize, f64>,
    mass: &Mass<'_>,
    k: usize,
) -> Result<(), EigsError> {
    let n = b.nrows();
    if b.ncols() != n {
        return Err(EigsError::Dimension(format!("B is {}x{}", n, b.ncols())));
    }
    if k == 0 || k > n {
        return Err(EigsError::TooMany {
            requested: k,
            dim: n,
        });
    }
    let sym = b.symbolic();
    for j in 0..n {
        for p in sym.col_ptr()[j]..sym.col_ptr()[j + 1] {
            let x = b.val()[p];
            if !x.is_finite() {
                return Err(EigsError::NonFinite {
                    matrix: "B",
                    row: sym.row_idx()[p],
                    col: j,
                    value: x,
                });
            }
        }
    }
    match mass {
        Mass::Identity => {}
        Mass::Diagonal(d) => {
            if d.len() != n {
                return Err(EigsError::Dimension(format!(
                    "M has {} entries for n = {n}",
                    d.len()
                )));
            }
            for (i, &x) in d.iter().enumerate() {
                if !x.is_finite() {
                    return Err(EigsError::NonFinite {
                        matrix: "M",
                        row: i,
                        col: i,
                        value: x,
                    });
                }
                if x <= 0.0 {
                    return Err(EigsError::MassNotPositive(format!("M[{i}] = {x}")));
                }
            }
        }
        Mass::Sparse(m) => {
            if m.nrows() != n || m.ncols() != n {
                return Err(EigsError::Dimension(format!(
                    "M is {}x{} for n = {n}",
                    m.nrows(),
                    m.ncols()
                )));
            }
            let s = m.symbolic();
            for j in 0..n {
                for p in s.col_ptr()[j]..s.col_ptr()[j + 1] {
                    let x = m.val()[p];
                    if !x.is_finite() {
                        return Err(EigsError::NonFinite {
                            matrix: "M",
                            row: s.row_idx()[p],
                            col: j,
                            value: x,
                        });
                    }
                }
            }
            // Positive definiteness: a sparse Cholesky of M must succeed.
            let sym = SymbolicShiftInvert::new(m.symbolic())?;
            ShiftInvert::new(&sym, *m, 0.0, true, Par::Seq).map_err(|_| {
                EigsError::MassNotPositive("its Cholesky factorisation failed".into())
            })?;
        }
    }
    Ok(())
}

fn one_norm(b: SparseColMatRef<'_, usize, f64>) -> f64 {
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
fn mass_norm(mass: &Mass<'_>) -> f64 {
    match mass {
        Mass::Identity => 1.0,
        Mass::Diagonal(d) => d.iter().fold(0.0, |a, &x| a.max(x.abs())),
        Mass::Sparse(m) => one_norm(*m),
    }
}

/// `Σ |a_jj|` of a sparse matrix, read from its stored entries (rows sorted per column).
fn diagonal_abs_sum(a: SparseColMatRef<'_, usize, f64>) -> f64 {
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
fn trace_ratio(b: SparseColMatRef<'_, usize, f64>, mass: &Mass<'_>) -> f64 {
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
fn rayleigh_pairs(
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
fn residual_norm(bphi: &[f64], mphi: &[f64], lam: f64) -> f64 {
    bphi.iter()
        .zip(mphi)
        .map(|(&b, &m)| (b - lam * m).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// Column j as a slice (borrowed when contiguous).
fn column<'a>(m: MatRef<'a, f64>, j: usize) -> std::borrow::Cow<'a, [f64]> {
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

/// Residuals `‖B φ_i − λ_i M φ_i‖₂`.
fn residuals(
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
fn sorted(values: Vec<f64>, vectors: Mat<f64>, res: Vec<f64>) -> (Vec<f64>, Mat<f64>, Vec<f64>) {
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

/// A finished Krylov run.
struct Run {
    values: Vec<f64>,
    vectors: Mat<f64>,
    /// `‖Bφ − λMφ‖₂` of each pair.
    residuals: Vec<f64>,
    restarts: usize,
    applications: usize,
    sigma: f64,
    /// Whether the solves were refined.
    refined: bool,
    /// Polish steps kept.
    polish_steps: usize,
    /// Pairs repaired after the polish (0: no repair kept).
    repaired: usize,
}

/// What a failed run still has, and why it failed (`None`: not converged).
struct Partial {
    values: Vec<f64>,
    vectors: Mat<f64>,
    restarts: usize,
    applications: usize,
    sigma: f64,
    error: Option<EigsError>,
}

impl Partial {
    /// A run that failed before it had any pairs.
    fn failed(n: usize, sigma: f64, error: EigsError) -> Box<Partial> {
        Box::new(Partial {
            values: vec![],
            vectors: Mat::zeros(n, 0),
            restarts: 0,
            applications: 0,
            sigma,
            error: Some(error),
        })
    }
}

/// The scales of a problem, computed once per solve.
#[derive(Debug, Clone, Copy)]
struct Scale {
    /// `tr B / tr M`.
    ratio: f64,
    /// `‖B‖₁`.
    b_norm: f64,
}

/// An interior shift nearer an eigenvalue than this many mean eigenvalue spacings is moved
/// (see `EigenSolver::off_eigenvalues`).
const MIN_GAP: f64 = 0.25;

/// At most this many moves of an interior shift (each one probe and one factorisation).
const MAX_MOVES: usize = 3;

/// At most this many polish steps (see [`EigenSolver::polished`]).
const MAX_POLISH_STEPS: usize = 3;

/// A polish step is repeated while the largest relative residual exceeds this many times the
/// median (outliers that the step is still damping: it halved the largest) — measured at K = 200
/// on FAUST_r's 80K vertices, refined solves at tol 1e-14: 1.3e-14 → 1.4e-15 (median 9e-17)
/// → 7e-16. At 5K one step leaves 1.2e-15 with the median at 3e-16, and stops.
const POLISH_OUTLIER: f64 = 8.0;

/// Whether the solves after the start block are refined, the start block's solves having
/// shown the backward error `measured`.
fn refines(mode: RefineSolves, measured: f64, tol: f64) -> bool {
    match mode {
        RefineSolves::Auto => measured > tol,
        RefineSolves::Always => true,
        RefineSolves::Never => false,
    }
}

/// Replaces the run's pairs by those of `better` (n × k, column-major: Rayleigh quotients,
/// sorted ascending) if that lowers the largest relative residual. Returns the largest before,
/// the largest and the median after, or `None` (and the run unchanged).
fn adopt_if_better(
    b: SparseColMatRef<'_, usize, f64>,
    mass: &Mass<'_>,
    run: &mut Run,
    better: Vec<f64>,
    par: Par,
) -> Option<(f64, f64, f64)> {
    let (n, k) = (run.vectors.nrows(), run.values.len());
    let view = MatRef::from_column_major_slice(&better, n, k);
    let (values, res) = rayleigh_pairs(b, mass, view, par);
    let before = max_relative_residual(&run.residuals, run.vectors.as_ref(), 1.0);
    let mut after = relative_residuals(&res, view, 1.0);
    let largest = after.iter().copied().fold(0.0, f64::max);
    if largest.partial_cmp(&before) != Some(std::cmp::Ordering::Less) {
        return None;
    }
    // The old basis goes first: with it, the new one and their sorted copy, three n × k
    // matrices would be alive at once.
    run.vectors = Mat::zeros(0, 0);
    let mut order: Vec<usize> = (0..k).collect();
    order.sort_by(|&a, &c| values[a].total_cmp(&values[c]));
    run.vectors = Mat::from_fn(n, k, |i, j| better[order[j] * n + i]);
    run.values = order.iter().map(|&i| values[i]).collect();
    run.residuals = order.iter().map(|&i| res[i]).collect();
    after.sort_by(f64::total_cmp);
    Some((before, largest, after[k / 2]))
}

/// Whether a polish step that took the largest relative residual from `before` to `largest`
/// (the median now `median`) is worth repeating: it at least halved the largest, which still
/// stands out of the rest by more than [`POLISH_OUTLIER`].
fn polish_again(before: f64, largest: f64, median: f64) -> bool {
    largest < 0.5 * before && largest > POLISH_OUTLIER * median
}

/// After the polish, pairs whose relative residual exceeds this many times the median are
/// repaired (see `EigenSolver::repaired`). Measured at K = 200 on FAUST_r's 5K vertices, with
/// a start shift 5 % below the usual one: 4 pairs, 5.8e-15 → 9e-16 (median 2e-16). The usual
/// run ends at 1.2e-15 with a median of 3.2e-16 (3.9×) and is left alone.
const REPAIR_OUTLIER: f64 = 6.0;

/// Nor are pairs whose relative residual is already below this (about 4.5ε, scipy's level):
/// at 80K vertices the polish leaves 7e-16, and repairing one pair to 4.4e-16 cost 1.4 s (15 %).
const REPAIR_FLOOR: f64 = 1e-15;

/// At most this many pairs are repaired (the worst).
const MAX_REPAIRED: usize = 16;

/// Below this many wanted pairs, [`Target::Smallest`] keeps its shift below the spectrum: the
/// interior shift's inertia checks cost more factorisations than its fewer solves save.
const INTERIOR_MIN_K: usize = 24;

/// Index `c` in `from..=to` maximising `v[c + 1] − v[c]`.
fn widest_gap(v: &[f64], from: usize, to: usize) -> usize {
    let to = to.min(v.len().saturating_sub(2));
    let from = from.min(to);
    (from..=to)
        .max_by(|&a, &b| (v[a + 1] - v[a]).total_cmp(&(v[b + 1] - v[b])))
        .unwrap_or(from)
}

fn columns(n: usize, cols: &[Vec<f64>]) -> Mat<f64> {
    Mat::<f64>::from_fn(n, cols.len(), |i, j| cols[j][i])
}

/// Solves `B φ = λ M φ` for the pairs `cfg` asks for.
///
/// ```
/// use asmw_eigs::{solve, EigsConfig, Mass, Target};
/// use faer::sparse::{SparseColMat, Triplet};
/// // 1-D Neumann Laplacian of a path with 300 vertices.
/// let n = 300;
/// let mut t = vec![];
/// for i in 0..n - 1 {
///     t.extend([Triplet::new(i, i, 1.0), Triplet::new(i + 1, i + 1, 1.0),
///               Triplet::new(i, i + 1, -1.0), Triplet::new(i + 1, i, -1.0)]);
/// }
/// let b = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &t).unwrap();
/// let cfg = EigsConfig { k: 5, target: Target::Smallest, ..Default::default() };
/// let pairs = solve(b.as_ref(), Mass::Identity, &cfg).unwrap();
/// let want = 2.0 - 2.0 * (std::f64::consts::PI / n as f64).cos();
/// assert!(pairs.values[0].abs() < 1e-10 && (pairs.values[1] - want).abs() < 1e-10);
/// ```
pub fn solve(
    b: SparseColMatRef<'_, usize, f64>,
    mass: Mass<'_>,
    cfg: &EigsConfig,
) -> Result<EigenPairs, EigsError> {
    EigenSolver::new(cfg.clone()).solve(b, mass)
}

/// The k eigenpairs of largest magnitude of a symmetric linear operator (standard problem,
/// `M = I`), by the same block thick-restart Lanczos: for matrix-free operators or a
/// user-supplied inverse. Values ascending; `residuals` are `‖A φ − μ φ‖`.
///
/// ```
/// use asmw_eigs::{solve_operator, EigsConfig, LinearOperator};
/// use faer::{MatMut, MatRef, Par};
/// struct Diagonal(Vec<f64>);
/// impl LinearOperator for Diagonal {
///     fn dim(&self) -> usize { self.0.len() }
///     fn apply(&self, x: MatRef<'_, f64>, mut y: MatMut<'_, f64>, _par: Par) {
///         for j in 0..x.ncols() { for i in 0..x.nrows() { y[(i, j)] = self.0[i] * x[(i, j)]; } }
///     }
/// }
/// let op = Diagonal((1..=300).map(|i| i as f64).collect());
/// let pairs = solve_operator(&op, &EigsConfig { k: 3, ..Default::default() }).unwrap();
/// assert!((pairs.values[2] - 300.0).abs() < 1e-9 && (pairs.values[0] - 298.0).abs() < 1e-9);
/// ```
pub fn solve_operator(op: &dyn LinearOperator, cfg: &EigsConfig) -> Result<EigenPairs, EigsError> {
    let n = op.dim();
    let k = cfg.k;
    if k == 0 || k > n {
        return Err(EigsError::TooMany {
            requested: k,
            dim: n,
        });
    }
    let p = cfg.block_size.max(1).min(k);
    let m = cfg.basis_size.unwrap_or((3 * k / 2).max(k + 4 * p));
    if m + 2 * p > n {
        return Err(EigsError::InvalidOption(format!(
            "the Krylov basis ({m} + 2·{p}) does not fit in dimension {n}: lower k or basis_size"
        )));
    }
    let par = cfg.threads.par();
    let opts = LanczosOptions {
        block: p,
        basis: m,
        tol: cfg.tol,
        max_restarts: cfg.max_restarts,
        seed: cfg.seed,
        par,
        order: RitzOrder::Magnitude,
        early_checks: true,
    };
    let mut apply = |x: MatRef<'_, f64>, y: MatMut<'_, f64>| op.apply(x, y, par);
    let ritz = thick_restart_lanczos(n, k, &mut apply, &Mass::Identity, &opts);
    let count = ritz.mu.len();
    let mut order: Vec<usize> = (0..count).collect();
    order.sort_by(|&a, &c| ritz.mu[a].total_cmp(&ritz.mu[c]));
    let vectors = Mat::<f64>::from_fn(n, count, |i, j| ritz.vectors[order[j] * n + i]);
    let values: Vec<f64> = order.iter().map(|&i| ritz.mu[i]).collect();
    let mut ax = Mat::<f64>::zeros(n, count);
    op.apply(vectors.as_ref(), ax.as_mut(), par);
    let residuals = (0..count)
        .map(|j| {
            (0..n)
                .map(|i| (ax[(i, j)] - values[j] * vectors[(i, j)]).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .collect();
    let pairs = EigenPairs {
        values,
        vectors,
        residuals,
        restarts: ritz.restarts,
        operator_applications: ritz.applications,
        refined: false,
        polish_steps: 0,
        repaired_pairs: 0,
        sigma: 0.0,
        b_norm: 1.0,
    };
    if ritz.converged < k {
        return Err(EigsError::NotConverged {
            requested: k,
            converged: ritz.converged,
            restarts: ritz.restarts,
            partial: Box::new(pairs),
        });
    }
    Ok(pairs)
}

/// A solver that keeps the symbolic factorisation of the last pattern it saw, so that the
/// operators of one mesh (every θ) share one ordering and elimination tree.
#[derive(Debug, Clone)]
pub struct EigenSolver {
    cfg: EigsConfig,
    symbolic: Option<SymbolicShiftInvert>,
    /// The last interior shift that passed its checks: the first guess for the next matrix
    /// (the operators of one mesh have similar spectra).
    sigma_hint: Option<f64>,
}

impl EigenSolver {
    /// A solver with these options.
    pub fn new(cfg: EigsConfig) -> Self {
        EigenSolver {
            cfg,
            symbolic: None,
            sigma_hint: None,
        }
    }

    /// A solver starting from an existing symbolic factorisation (shared across threads).
    pub fn with_symbolic(cfg: EigsConfig, symbolic: SymbolicShiftInvert) -> Self {
        EigenSolver {
            cfg,
            symbolic: Some(symbolic),
            sigma_hint: None,
        }
    }

    /// The options.
    pub fn config(&self) -> &EigsConfig {
        &self.cfg
    }

    /// The symbolic factorisation in use, if any.
    pub fn symbolic(&self) -> Option<&SymbolicShiftInvert> {
        self.symbolic.as_ref()
    }

    /// Solves `B φ = λ M φ`.
    pub fn solve(
        &mut self,
        b: SparseColMatRef<'_, usize, f64>,
        mass: Mass<'_>,
    ) -> Result<EigenPairs, EigsError> {
        let cfg = self.cfg.clone();
        let k = cfg.k;
        check_inputs(b, &mass, k)?;
        if !(cfg.tol > 0.0 && cfg.tol.is_finite()) || cfg.block_size == 0 {
            return Err(EigsError::InvalidOption(format!(
                "tol must be positive and block_size at least 1 (tol {}, block {})",
                cfg.tol, cfg.block_size
            )));
        }
        let n = b.nrows();
        let par = cfg.threads.par();
        let b_norm = one_norm(b);
        let p = cfg.block_size.min(k.max(1));
        let m = cfg.basis_size.unwrap_or((3 * k / 2).max(k + 4 * p));
        if n <= cfg.dense_below || m + 2 * p > n {
            return self.solve_dense(b, &mass, b_norm, par);
        }
        let result = match cfg.target {
            Target::Smallest => {
                let ratio = trace_ratio(b, &mass);
                let sigma = -1e-4 * ratio;
                let slices = cfg.slices.unwrap_or(1).clamp(1, 16);
                if slices > 1 {
                    match self.sliced(b, &mass, sigma, slices, p, par) {
                        Ok(r) => Ok(r),
                        // Slicing failed (an interior factorisation was unusable): one slice.
                        Err(_) => self.krylov(b, &mass, sigma, true, k, p, m, par),
                    }
                } else if cfg.interior_shift && k >= INTERIOR_MIN_K {
                    let scale = Scale { ratio, b_norm };
                    match self.interior(b, &mass, scale, sigma, k, p, m, par) {
                        Ok(r) => Ok(r),
                        // No usable interior shift, or its result failed a check.
                        Err(_) => self.krylov(b, &mass, sigma, true, k, p, m, par),
                    }
                } else {
                    self.krylov(b, &mass, sigma, true, k, p, m, par)
                }
            }
            Target::Nearest(s) => {
                if !s.is_finite() {
                    return Err(EigsError::InvalidOption(format!("sigma = {s}")));
                }
                self.krylov(b, &mass, s, false, k, p, m, par)
            }
        };
        let run = match result {
            Ok(run) => run,
            Err(partial) => {
                let Partial {
                    values,
                    vectors,
                    restarts,
                    applications,
                    sigma,
                    error,
                } = *partial;
                let res = residuals(b, &mass, &values, vectors.as_ref(), par);
                let pairs = EigenPairs {
                    values,
                    vectors,
                    residuals: res,
                    restarts,
                    operator_applications: applications,
                    refined: false,
                    polish_steps: 0,
                    repaired_pairs: 0,
                    sigma,
                    b_norm,
                };
                return Err(match error {
                    Some(e) => e,
                    None => EigsError::NotConverged {
                        requested: k,
                        converged: pairs.len(),
                        restarts,
                        partial: Box::new(pairs),
                    },
                });
            }
        };
        let run = if cfg.polish && cfg.target == Target::Smallest {
            let sigma0 = -1e-4 * trace_ratio(b, &mass);
            self.polished(b, &mass, run, sigma0, par)
        } else {
            run
        };
        Ok(EigenPairs {
            values: run.values,
            vectors: run.vectors,
            residuals: run.residuals,
            restarts: run.restarts,
            operator_applications: run.applications,
            refined: run.refined,
            polish_steps: run.polish_steps,
            repaired_pairs: run.repaired,
            sigma: run.sigma,
            b_norm,
        })
    }

    /// [`EigsConfig::polish`] of a finished run, with an LLᵀ at `sigma` (below the spectrum:
    /// the Cholesky solves are backward stable to ~ε, the interior LDLᵀ's measured ~30ε, and
    /// the polish cannot remove more than its solves leave). The run comes back unchanged when
    /// the factorisation or the polish fails, or when it would not lower the largest residual.
    fn polished(
        &mut self,
        b: SparseColMatRef<'_, usize, f64>,
        mass: &Mass<'_>,
        mut run: Run,
        sigma: f64,
        par: Par,
    ) -> Run {
        let Ok(factor) = self.factor_at(b, mass, sigma, true, par) else {
            return run;
        };
        let k = run.values.len();
        for _ in 0..MAX_POLISH_STEPS {
            let Some(better) = polish(&factor, b, mass, run.vectors.as_ref(), par) else {
                break;
            };
            run.applications += k;
            let Some((before, largest, median)) = adopt_if_better(b, mass, &mut run, better, par)
            else {
                break;
            };
            run.polish_steps += 1;
            if !polish_again(before, largest, median) {
                break;
            }
        }
        drop(factor);
        self.repaired(b, mass, run, par)
    }

    /// The repair of a polished run (see `repair.rs`): the pairs whose relative residual
    /// exceeds [`REPAIR_OUTLIER`] times the median (at most [`MAX_REPAIRED`], the worst) are
    /// solved against with an LDLᵀ at their mean eigenvalue, moved to the middle of the gap
    /// it falls in, and the Rayleigh–Ritz projection on `[Φ, W]` is kept if it lowers the
    /// largest residual.
    fn repaired(
        &mut self,
        b: SparseColMatRef<'_, usize, f64>,
        mass: &Mass<'_>,
        mut run: Run,
        par: Par,
    ) -> Run {
        let k = run.values.len();
        if k < 2 {
            return run;
        }
        let rel = relative_residuals(&run.residuals, run.vectors.as_ref(), 1.0);
        let mut ranked = rel.clone();
        ranked.sort_by(f64::total_cmp);
        let median = ranked[k / 2];
        // Relative to ‖B‖₁ ‖φ‖: the residuals as they are reported.
        let floor = REPAIR_FLOOR * one_norm(b);
        let mut outliers: Vec<usize> = (0..k)
            .filter(|&i| rel[i] > (REPAIR_OUTLIER * median).max(floor))
            .collect();
        if outliers.is_empty() {
            return run;
        }
        outliers.sort_by(|&a, &c| rel[c].total_cmp(&rel[a]));
        outliers.truncate(MAX_REPAIRED);
        outliers.sort_unstable();
        let v = &run.values;
        let mean = outliers.iter().map(|&i| v[i]).sum::<f64>() / outliers.len() as f64;
        // The middle of the gap (between computed eigenvalues, ascending) that holds the mean.
        let above = v.partition_point(|&x| x <= mean).clamp(1, k - 1);
        let sigma = 0.5 * (v[above - 1] + v[above]);
        let Ok(factor) = self.factor_at(b, mass, sigma, false, par) else {
            return run;
        };
        let found = repair(
            &factor,
            (one_norm(b), mass_norm(mass)),
            b,
            mass,
            run.vectors.as_ref(),
            &outliers,
            par,
        );
        drop(factor);
        let Some(fix) = found else {
            return run;
        };
        run.applications += 2 * outliers.len();
        // Applied in place (no second n × k basis), kept only if the largest residual falls,
        // undone otherwise.
        let before = max_relative_residual(&run.residuals, run.vectors.as_ref(), 1.0);
        fix.apply_in_place(run.vectors.as_mut(), par);
        let (values, res) = rayleigh_pairs(b, mass, run.vectors.as_ref(), par);
        let largest = max_relative_residual(&res, run.vectors.as_ref(), 1.0);
        let better = largest.partial_cmp(&before) == Some(std::cmp::Ordering::Less);
        // The undo needs the Φ block of the rotation to be invertible; it is within rounding
        // of orthogonal (W only adds small parts). Were it not, the repaired pairs would stand:
        // still Rayleigh–Ritz pairs with their own quotients and residuals.
        if !better && fix.undo_in_place(run.vectors.as_mut(), par).is_some() {
            // The restored vectors equal the discarded-repair's input to rounding only: report
            // their own quotients and residuals, never the figures of vectors no longer there.
            let (values, res) = rayleigh_pairs(b, mass, run.vectors.as_ref(), par);
            let vectors = std::mem::replace(&mut run.vectors, Mat::zeros(0, 0));
            (run.values, run.vectors, run.residuals) = sorted(values, vectors, res);
            return run;
        }
        // Ascending already (Rayleigh–Ritz order); a rounding-level swap of near-equal values
        // is put right.
        let vectors = std::mem::replace(&mut run.vectors, Mat::zeros(0, 0));
        (run.values, run.vectors, run.residuals) = sorted(values, vectors, res);
        if better {
            run.repaired = outliers.len();
        }
        run
    }

    /// Factors `B − σM` on the cached symbolic analysis (made on first use): an LLᵀ when
    /// `definite` (falling back to LDLᵀ if it fails), else an LDLᵀ.
    fn factor_at(
        &mut self,
        b: SparseColMatRef<'_, usize, f64>,
        mass: &Mass<'_>,
        sigma: f64,
        definite: bool,
        par: Par,
    ) -> Result<ShiftInvert, EigsError> {
        let a = shifted(b, mass, sigma)?;
        let reuse = self
            .symbolic
            .as_ref()
            .is_some_and(|s| s.matches(a.symbolic()));
        if !reuse {
            self.symbolic = Some(SymbolicShiftInvert::for_eigensolver(a.symbolic())?);
        }
        let symbolic = match self.symbolic.as_ref() {
            Some(s) => s,
            None => return Err(EigsError::Dimension("no symbolic factor".into())),
        };
        match ShiftInvert::new(symbolic, a.as_ref(), sigma, definite, par) {
            Ok(f) => Ok(f),
            // Not definite after all (B indefinite): try LDLᵀ.
            Err(_) if definite => ShiftInvert::new(symbolic, a.as_ref(), sigma, false, par),
            Err(e) => Err(e),
        }
    }

    /// Factors `B − σM` (reusing the symbolic analysis) and runs the Lanczos iteration for the
    /// `q` eigenpairs nearest σ. Returns them ascending.
    #[allow(clippy::too_many_arguments)]
    fn krylov(
        &mut self,
        b: SparseColMatRef<'_, usize, f64>,
        mass: &Mass<'_>,
        sigma: f64,
        definite: bool,
        q: usize,
        p: usize,
        m: usize,
        par: Par,
    ) -> Result<Run, Box<Partial>> {
        let factor = self
            .factor_at(b, mass, sigma, definite, par)
            .map_err(|e| Partial::failed(b.nrows(), sigma, e))?;
        self.lanczos(&factor, b, mass, q, p, m, par, RitzOrder::Magnitude)
    }

    /// The k smallest by shift-invert about an interior σ near λ_{k/2}: the wanted pairs then
    /// sit at both ends of the spectrum of `(B − σM)⁻¹M`, where their relative gaps are about
    /// twice those seen from a σ below the spectrum (measured at K = 200 on FAUST_r's 5K
    /// vertices, with the start block of `lanczos`: 426 solves against 642). σ comes from a Weyl estimate (λ_j grows linearly in
    /// j on a surface), corrected by the inertia of `B − σM` (the exact count of eigenvalues
    /// below σ) until that count lies in [0.45k, 0.65k] (at most six trial factorisations).
    /// The result is checked: every one of those eigenvalues must be among the k returned, and
    /// every residual within max(10·tol, 10⁻⁹)·‖B‖; otherwise the caller falls back to the
    /// shift below the spectrum.
    #[allow(clippy::too_many_arguments)]
    fn interior(
        &mut self,
        b: SparseColMatRef<'_, usize, f64>,
        mass: &Mass<'_>,
        scale: Scale,
        sigma0: f64,
        k: usize,
        p: usize,
        m: usize,
        par: Par,
    ) -> Result<Run, Box<Partial>> {
        let n = b.nrows();
        let kf = k as f64;
        let (lo, hi) = ((0.45 * kf).ceil() as usize, (0.65 * kf).floor() as usize);
        let aim = 0.55 * kf;
        let weyl = aim * 2.0 / n as f64 * scale.ratio;
        // The last accepted shift, if it is of this problem's scale.
        let mut sigma = match self.sigma_hint {
            Some(h) if h > weyl / 16.0 && h < weyl * 16.0 => h,
            _ => weyl,
        };
        let mut chosen = None;
        // The nearest shifts tried with too few (lower) and too many (upper) below them.
        let mut lower: Option<(f64, usize)> = None;
        let mut upper: Option<(f64, usize)> = None;
        for _ in 0..6 {
            if !(sigma.is_finite() && sigma > sigma0) {
                break;
            }
            let below = match self.factor_at(b, mass, sigma, false, par) {
                Ok(f) => {
                    let below = f.eigenvalues_below_sigma();
                    if (lo..=hi).contains(&below) {
                        chosen = Some((f, below));
                        break;
                    }
                    below
                }
                // σ on an eigenvalue (a zero pivot): move it a little.
                Err(_) => {
                    sigma *= 1.0 + 1e-3;
                    continue;
                }
            };
            if below < lo {
                lower = Some((sigma, below));
            } else {
                upper = Some((sigma, below));
            }
            sigma = match (lower, upper) {
                // Bracketed: interpolate the count linearly, kept off the ends.
                (Some((s0, c0)), Some((s1, c1))) => {
                    let t = ((aim - c0 as f64) / (c1 - c0) as f64).clamp(0.1, 0.9);
                    s0 + t * (s1 - s0)
                }
                // One side only: λ_j ∝ j (Weyl), at most fourfold per step.
                _ => sigma * (aim / below.max(1) as f64).clamp(0.25, 4.0),
            };
        }
        let Some((factor, below)) = chosen else {
            return Err(Partial::failed(
                n,
                sigma,
                EigsError::InvalidOption("no interior shift found".into()),
            ));
        };
        let (factor, below, probes) =
            match self.off_eigenvalues(b, mass, &factor, below, lo..=hi, par) {
                (Some((f, c)), probes) => (f, c, probes),
                (None, probes) => (factor, below, probes),
            };
        let sigma = factor.sigma();
        let order = RitzOrder::Ascending {
            floor: sigma0 - sigma,
        };
        let mut run = self.lanczos(&factor, b, mass, k, p, m, par, order)?;
        run.applications += probes * nearest::SOLVES;
        let found_below = run.values.iter().filter(|&&v| v < sigma).count();
        // An unstable LDLᵀ (no pivoting) shows as residuals beyond what the tolerance allows.
        let accurate = max_relative_residual(&run.residuals, run.vectors.as_ref(), scale.b_norm)
            <= (10.0 * self.cfg.tol).max(1e-9);
        if found_below != below || !accurate {
            return Err(Partial::failed(
                n,
                sigma,
                EigsError::InvalidOption(format!(
                    "interior shift {sigma}: {found_below} of the {below} eigenvalues below it \
                     found (accurate: {accurate})"
                )),
            ));
        }
        self.sigma_hint = Some(sigma);
        Ok(run)
    }

    /// An interior shift `factor.sigma()` nearer an eigenvalue than [`MIN_GAP`] mean spacings
    /// (estimated from the inertia: σ / #below) moved into a gap between the neighbours a
    /// probe finds. Near an eigenvalue the unpivoted LDLᵀ of `B − σM` grows: measured at
    /// K = 200 on FAUST_r's 5K vertices, a shift 0.007 spacings from λ₁₁₅ solved with a
    /// backward error of 1.5e-14 (2.2e-15 at 0.75 spacings) and left a largest residual of
    /// 6.5e-13, 2.2e-13 once moved (2.9e-13 for the usual shift). Returns the new factor and
    /// its count below σ (`None`: the shift stays) and the number of probes made.
    #[allow(clippy::too_many_arguments)]
    fn off_eigenvalues(
        &mut self,
        b: SparseColMatRef<'_, usize, f64>,
        mass: &Mass<'_>,
        factor: &ShiftInvert,
        below: usize,
        window: std::ops::RangeInclusive<usize>,
        par: Par,
    ) -> (Option<(ShiftInvert, usize)>, usize) {
        let spacing = factor.sigma() / below.max(1) as f64;
        let mut moved: Option<(ShiftInvert, usize)> = None;
        let mut probes = 0;
        for _ in 0..MAX_MOVES {
            let current = moved.as_ref().map_or(factor, |(f, _)| f);
            let sigma = current.sigma();
            probes += 1;
            let Some(near) = nearest::nearest_eigenvalues(current, mass, b.nrows(), self.cfg.seed)
            else {
                break;
            };
            let distance = |x: f64| {
                near.iter()
                    .fold(f64::INFINITY, |d, &l| d.min((l - x).abs()))
            };
            if distance(sigma) >= MIN_GAP * spacing {
                break;
            }
            // Candidates: the midpoints of the gaps between the neighbours found, and half a
            // spacing beyond the outermost; the one farthest from every neighbour, within two
            // spacings of σ and above 0 (inside the spectrum of a semi-definite B).
            let mut sorted = near.clone();
            sorted.sort_by(f64::total_cmp);
            let mut candidates: Vec<f64> = sorted.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
            candidates.push(sorted[0] - 0.5 * spacing);
            candidates.push(sorted[sorted.len() - 1] + 0.5 * spacing);
            let Some(target) = candidates
                .into_iter()
                .filter(|&c| (c - sigma).abs() <= 2.0 * spacing && c > 0.0)
                .max_by(|&a, &c| distance(a).total_cmp(&distance(c)))
            else {
                break;
            };
            let Ok(f) = self.factor_at(b, mass, target, false, par) else {
                break;
            };
            let count = f.eigenvalues_below_sigma();
            if !window.contains(&count) {
                break;
            }
            moved = Some((f, count));
        }
        (moved, probes)
    }

    /// The Lanczos iteration on an existing factor: the `q` wanted pairs in `order`, ascending.
    #[allow(clippy::too_many_arguments)]
    fn lanczos(
        &self,
        factor: &ShiftInvert,
        b: SparseColMatRef<'_, usize, f64>,
        mass: &Mass<'_>,
        q: usize,
        p: usize,
        m: usize,
        par: Par,
        order: RitzOrder,
    ) -> Result<Run, Box<Partial>> {
        let n = b.nrows();
        let sigma = factor.sigma();
        let p = p.min(q);
        let m = m.max(q + p);
        if m + 2 * p > n {
            return Err(Partial::failed(
                n,
                sigma,
                EigsError::TooMany {
                    requested: q,
                    dim: n,
                },
            ));
        }
        let opts = LanczosOptions {
            block: p,
            basis: m,
            tol: self.cfg.tol,
            max_restarts: self.cfg.max_restarts,
            seed: self.cfg.seed ^ sigma.to_bits(),
            par,
            order,
            early_checks: true,
        };
        let mut mx = Mat::<f64>::zeros(n, p);
        let mut work = Vec::new();
        let mut refinement = Refinement::new(b, mass, sigma, one_norm(b), mass_norm(mass));
        // The start block's solves (harmless if inexact: any start block is valid) measure
        // the factor's backward error; past the tolerance, every later solve is refined.
        let (mut calls, mut measured, mut refined) = (0usize, 0.0f64, false);
        let mut extra = 0usize;
        let (tol, mode) = (self.cfg.tol, self.cfg.refine);
        let mut apply = |x: MatRef<'_, f64>, mut y: MatMut<'_, f64>| {
            if mx.ncols() != x.ncols() {
                mx = Mat::zeros(n, x.ncols());
            }
            mass.apply(x, mx.as_mut(), par);
            y.copy_from(mx.as_ref());
            // The supernodal triangular solves on a few right-hand sides run slower in parallel
            // (measured 2× slower with two threads at 80K): always sequential.
            factor.solve_block_in_place(y.as_mut(), &mut work);
            if calls < START_POWER {
                if mode == RefineSolves::Auto {
                    let error = refinement.backward_error(mx.as_ref(), y.as_ref());
                    measured = measured.max(error);
                }
                calls += 1;
                refined = calls == START_POWER && refines(mode, measured, tol);
            } else if refined {
                refinement.refine(factor, mx.as_ref(), y.as_mut(), &mut work);
                extra += x.ncols();
            }
        };
        let ritz = thick_restart_lanczos(n, q, &mut apply, mass, &opts);
        let count = ritz.mu.len();
        let basis = MatRef::from_column_major_slice(&ritz.vectors, n, count);
        let (values, res) = rayleigh_pairs(b, mass, basis, par);
        let mut order: Vec<usize> = (0..count).collect();
        order.sort_by(|&a, &c| values[a].total_cmp(&values[c]));
        let vectors = Mat::<f64>::from_fn(n, count, |i, j| ritz.vectors[order[j] * n + i]);
        let values: Vec<f64> = order.iter().map(|&i| values[i]).collect();
        let residuals: Vec<f64> = order.iter().map(|&i| res[i]).collect();
        drop(ritz.vectors);
        if ritz.converged < q || values.iter().any(|v| !v.is_finite()) {
            return Err(Box::new(Partial {
                values,
                vectors,
                restarts: ritz.restarts,
                applications: ritz.applications + extra,
                sigma,
                error: None,
            }));
        }
        Ok(Run {
            values,
            vectors,
            residuals,
            restarts: ritz.restarts,
            applications: ritz.applications + extra,
            sigma,
            refined,
            polish_steps: 0,
            repaired: 0,
        })
    }

    /// Spectrum slicing for the k smallest: slice 0 about `sigma0` (below the spectrum), then
    /// slices about interior shifts, each owning the eigenvalues of an interval whose ends lie
    /// in gaps of the computed spectrum, well inside the range the slice's Lanczos covers.
    /// The union is made exactly M-orthonormal (Cholesky of its Gram matrix) and the values
    /// recomputed as Rayleigh quotients.
    fn sliced(
        &mut self,
        b: SparseColMatRef<'_, usize, f64>,
        mass: &Mass<'_>,
        sigma0: f64,
        slices: usize,
        p: usize,
        par: Par,
    ) -> Result<Run, Box<Partial>> {
        let k = self.cfg.k;
        let n = b.nrows();
        let per = k.div_ceil(slices);
        let margin = p.max(per / 4);
        let basis = |q: usize| (2 * q).max(q + 4 * p);
        let mut owned_values: Vec<f64> = Vec::with_capacity(k + margin);
        let mut owned_cols: Vec<Vec<f64>> = Vec::with_capacity(k + margin);
        let (mut restarts, mut applications) = (0, 0);

        // Slice 0: the smallest per + margin; own up to the widest gap among the top margin.
        let q0 = (per + margin).min(k);
        let run = self.krylov(b, mass, sigma0, true, q0, p, basis(q0), par)?;
        restarts += run.restarts;
        applications += run.applications;
        let mut refined = run.refined;
        let v = &run.values;
        if q0 >= k {
            return Ok(run);
        }
        let cut = widest_gap(v, per.saturating_sub(1).min(v.len() - 2), v.len() - 2);
        for c in 0..=cut {
            owned_values.push(v[c]);
            owned_cols.push(run.vectors.col_as_slice(c).to_vec());
        }
        let mut lower = 0.5 * (v[cut] + v[cut + 1]);
        let mut spacing = (v[cut] - v[0]).max(f64::MIN_POSITIVE) / cut.max(1) as f64;

        while owned_values.len() < k {
            let need = per.min(k - owned_values.len());
            let mut q = need + 2 * margin;
            let mut attempt = 0;
            loop {
                let lo = lower - margin as f64 * spacing;
                let hi = lower + (need + margin) as f64 * spacing;
                let sigma = 0.5 * (lo + hi);
                let run = self.krylov(b, mass, sigma, false, q, p, basis(q), par)?;
                restarts += run.restarts;
                applications += run.applications;
                refined |= run.refined;
                let v = &run.values;
                let radius = v.iter().map(|x| (x - sigma).abs()).fold(0.0, f64::max);
                // Coverage must reach below `lower` (with room) and hold values above it.
                let covered_low = sigma - radius < lower - 0.5 * spacing;
                let first = v.iter().position(|&x| x >= lower);
                let top = v.iter().rposition(|&x| x < sigma + radius - 0.25 * spacing);
                match (covered_low, first, top) {
                    (true, Some(f), Some(t)) if t > f => {
                        let last_needed = k - owned_values.len();
                        let end = if t - f + 1 >= last_needed {
                            f + last_needed - 1
                        } else {
                            // Own up to the widest gap in the upper part of the safe range.
                            let from = (f + (t - f) / 2).max(f);
                            widest_gap(v, from, t - 1)
                        };
                        for c in f..=end {
                            owned_values.push(v[c]);
                            owned_cols.push(run.vectors.col_as_slice(c).to_vec());
                        }
                        if end + 1 < v.len() {
                            lower = 0.5 * (v[end] + v[end + 1]);
                        }
                        if end > f {
                            spacing = (v[end] - v[f]) / (end - f) as f64;
                        }
                        break;
                    }
                    _ => {
                        attempt += 1;
                        if attempt > 4 {
                            return Err(Box::new(Partial {
                                values: owned_values,
                                vectors: columns(n, &owned_cols),
                                restarts,
                                applications,
                                sigma: sigma0,
                                error: None,
                            }));
                        }
                        q = q * 3 / 2 + p;
                        spacing *= 1.5;
                    }
                }
            }
        }
        owned_values.truncate(k);
        owned_cols.truncate(k);
        let mut phi = columns(n, &owned_cols);
        // Exact M-orthonormality across slices, then Rayleigh quotients.
        let mut mphi = Mat::<f64>::zeros(n, k);
        mass.apply(phi.as_ref(), mphi.as_mut(), par);
        let mut gram = Mat::<f64>::zeros(k, k);
        faer::linalg::matmul::matmul(
            gram.as_mut(),
            faer::Accum::Replace,
            phi.as_ref().transpose(),
            mphi.as_ref(),
            1.0,
            par,
        );
        let gram = Mat::<f64>::from_fn(k, k, |i, j| 0.5 * (gram[(i, j)] + gram[(j, i)]));
        if let Ok(llt) = gram.llt(faer::Side::Lower) {
            let mut t = phi.as_ref().transpose().to_owned();
            faer::linalg::triangular_solve::solve_lower_triangular_in_place(
                llt.L(),
                t.as_mut(),
                par,
            );
            phi = t.transpose().to_owned();
        }
        let (values, res) = rayleigh_pairs(b, mass, phi.as_ref(), par);
        let (values, vectors, residuals) = sorted(values, phi, res);
        Ok(Run {
            values,
            vectors,
            residuals,
            restarts,
            applications,
            sigma: sigma0,
            refined,
            polish_steps: 0,
            repaired: 0,
        })
    }

    fn solve_dense(
        &self,
        b: SparseColMatRef<'_, usize, f64>,
        mass: &Mass<'_>,
        b_norm: f64,
        par: Par,
    ) -> Result<EigenPairs, EigsError> {
        let k = self.cfg.k;
        let (all, phi) = dense_generalized(b, mass, par)?;
        let mut idx: Vec<usize> = (0..all.len()).collect();
        let sigma = match self.cfg.target {
            Target::Smallest => f64::NEG_INFINITY,
            Target::Nearest(s) => s,
        };
        if let Target::Nearest(s) = self.cfg.target {
            idx.sort_by(|&a, &c| (all[a] - s).abs().total_cmp(&(all[c] - s).abs()));
        }
        idx.truncate(k);
        let values: Vec<f64> = idx.iter().map(|&i| all[i]).collect();
        let vectors = Mat::<f64>::from_fn(phi.nrows(), k, |r, c| phi[(r, idx[c])]);
        let res = residuals(b, mass, &values, vectors.as_ref(), par);
        let (values, vectors, res) = sorted(values, vectors, res);
        Ok(EigenPairs {
            values,
            vectors,
            residuals: res,
            restarts: 0,
            operator_applications: 0,
            refined: false,
            polish_steps: 0,
            repaired_pairs: 0,
            sigma,
            b_norm,
        })
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use faer::sparse::{SparseColMat, Triplet};

    /// The path graph's Laplacian: eigenvalues 2 − 2cos(πj/n), j = 0, …, n − 1.
    pub(crate) fn path(n: usize) -> SparseColMat<usize, f64> {
        let mut t = Vec::new();
        for i in 0..n {
            let deg = if i == 0 || i + 1 == n { 1.0 } else { 2.0 };
            t.push(Triplet::new(i, i, deg));
            if i + 1 < n {
                t.push(Triplet::new(i, i + 1, -1.0));
                t.push(Triplet::new(i + 1, i, -1.0));
            }
        }
        SparseColMat::try_new_from_triplets(n, n, &t).unwrap()
    }

    /// The trace ratio reads a sparse M's diagonal from its entries (no dense copy): it equals
    /// the diagonal mass's.
    #[test]
    fn refinement_and_polish_repetition_follow_their_rules() {
        // Auto: only past the tolerance (the 80K factor's 4e-14 at tol 1e-14; 5K's 2e-15 not).
        assert!(refines(RefineSolves::Auto, 4.2e-14, 1e-14));
        assert!(!refines(RefineSolves::Auto, 2.4e-15, 1e-14));
        assert!(!refines(RefineSolves::Auto, 4.2e-14, 1e-12));
        assert!(refines(RefineSolves::Always, 0.0, 1e-12));
        assert!(!refines(RefineSolves::Never, 1.0, 1e-12));
        // Polish: again while an outlier stands out and the last step at least halved it.
        assert!(polish_again(1.3e-14, 1.4e-15, 9e-17)); // 80K, first step
        assert!(!polish_again(6.2e-15, 1.2e-15, 3e-16)); // 5K: no outlier left
        assert!(!polish_again(1.4e-15, 1.0e-15, 1e-17)); // the step no longer halves it
        assert!(!polish_again(f64::NAN, 1e-15, 1e-17));
    }

    #[test]
    fn trace_ratio_of_a_sparse_mass_matches_the_diagonal_one() {
        let n = 50;
        let b = path(n);
        let d: Vec<f64> = (0..n).map(|i| 0.5 + i as f64 / n as f64).collect();
        let t: Vec<_> = (0..n).map(|i| Triplet::new(i, i, d[i])).collect();
        let m = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &t).unwrap();
        let sparse = trace_ratio(b.as_ref(), &Mass::Sparse(m.as_ref()));
        let diagonal = trace_ratio(b.as_ref(), &Mass::Diagonal(&d));
        let want = (2.0 * n as f64 - 2.0) / d.iter().sum::<f64>();
        assert!((sparse - want).abs() < 1e-14 && (diagonal - want).abs() < 1e-14);
    }

    /// An interior shift that lands on an eigenvalue is moved into a gap: with the last shift
    /// (the hint) placed 10⁻³ from λ = 55 of diag(1, …, 300), the solve uses a σ at least a
    /// quarter spacing from every eigenvalue, and its pairs are still exact.
    #[test]
    fn an_interior_shift_on_an_eigenvalue_moves_into_a_gap() {
        let n = 300;
        let t: Vec<_> = (0..n).map(|i| Triplet::new(i, i, (i + 1) as f64)).collect();
        let b = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &t).unwrap();
        let k = 100;
        let mut solver = EigenSolver::new(EigsConfig {
            k,
            ..Default::default()
        });
        solver.sigma_hint = Some(55.001);
        let pairs = solver.solve(b.as_ref(), Mass::Identity).unwrap();
        let off = (pairs.sigma - pairs.sigma.round()).abs();
        assert!(
            off >= 0.25,
            "σ = {} is {off} from an eigenvalue",
            pairs.sigma
        );
        assert!(
            pairs.sigma > 45.0 && pairs.sigma < 66.0,
            "σ = {}",
            pairs.sigma
        );
        for (i, v) in pairs.values.iter().enumerate() {
            assert!(
                (v - (i + 1) as f64).abs() < 1e-10 * (i + 1) as f64,
                "λ_{i} = {v}"
            );
        }
        // The probe itself: the nearest eigenvalue of a shift 10⁻³ from 55.
        let a = shifted(b.as_ref(), &Mass::Identity, 55.001).unwrap();
        let sym = SymbolicShiftInvert::new(a.symbolic()).unwrap();
        let f = ShiftInvert::new(&sym, a.as_ref(), 55.001, false, Par::Seq).unwrap();
        let near = nearest::nearest_eigenvalues(&f, &Mass::Identity, n, 1).unwrap();
        assert!((near[0] - 55.0).abs() < 1e-9, "{near:?}");
    }

    fn good_below(run: &Run) -> usize {
        run.values.iter().filter(|&&v| v < run.sigma).count()
    }

    /// The inertia check refuses a run that misses eigenvalues below σ: here a lower bound
    /// placed above the three smallest makes the ranking drop them.
    #[test]
    fn interior_shift_rejects_a_run_that_misses_eigenvalues() {
        let (n, k) = (400, 40);
        let b = path(n);
        let exact: Vec<f64> = (0..k)
            .map(|j| 2.0 - 2.0 * (std::f64::consts::PI * j as f64 / n as f64).cos())
            .collect();
        let cfg = EigsConfig {
            k,
            ..Default::default()
        };
        let (p, m) = (cfg.block_size, (3 * k / 2).max(k + 4 * cfg.block_size));
        let mut solver = EigenSolver::new(cfg);
        let scale = Scale {
            ratio: trace_ratio(b.as_ref(), &Mass::Identity),
            b_norm: one_norm(b.as_ref()),
        };
        let good = solver
            .interior(b.as_ref(), &Mass::Identity, scale, -1e-4, k, p, m, Par::Seq)
            .unwrap_or_else(|e| panic!("{:?}", e.error));
        assert!(good.sigma > exact[k / 4] && good.sigma < exact[3 * k / 4]);
        for (got, want) in good.values.iter().zip(&exact) {
            assert!((got - want).abs() <= 1e-10, "{got} vs {want}");
        }
        // A loose tolerance loosens the residual check with it (no fallback).
        for tol in [1e-6, 1e-8, 1e-12] {
            let pairs = EigenSolver::new(EigsConfig {
                k,
                tol,
                ..Default::default()
            })
            .solve(b.as_ref(), Mass::Identity)
            .unwrap();
            assert!(pairs.sigma > exact[k / 4], "tol {tol}: σ {}", pairs.sigma);
        }
        let floor = 0.5 * (exact[2] + exact[3]);
        match solver.interior(b.as_ref(), &Mass::Identity, scale, floor, k, p, m, Par::Seq) {
            Ok(_) => panic!("a run missing three eigenvalues passed the check"),
            Err(e) => match e.error {
                Some(EigsError::InvalidOption(msg)) => {
                    let want = format!("{} of the {}", good_below(&good) - 3, good_below(&good));
                    assert!(msg.contains(&want), "{msg}");
                }
                other => panic!("failed otherwise: {other:?}"),
            },
        }
    }
}
