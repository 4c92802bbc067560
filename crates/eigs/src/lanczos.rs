//! Block thick-restart Lanczos in the M-inner product, for the wanted eigenvalues of an
//! M-self-adjoint operator `Op` (in shift-invert, `Op = (B − σM)⁻¹ M`): those of largest
//! magnitude, or those whose λ = σ + 1/μ is smallest ([`RitzOrder`]).
//!
//! The start block is a random block after a few steps of subspace iteration through `Op`. The
//! basis `V` (n × m, M-orthonormal) grows by blocks of p vectors: `W = Op V_last`, then
//! block classical Gram–Schmidt against the last two blocks and one sweep against all of `V`
//! (repeated when it removed a large part: DGKS), with the skinny kernels of
//! [`crate::gram_schmidt`], then an M-orthonormal QR of `W` (with random replacement of
//! deflated columns). The projected matrix `H = Vᵀ M Op V` is kept dense. When m columns are
//! expanded, the Rayleigh–Ritz step diagonalises the active part of `H`; the Ritz residual of
//! pair i is `‖H[m.., ..m] yᵢ‖`. If the k wanted pairs have not converged, the basis restarts
//! thickly from the best `k + (m − k)/2` Ritz vectors plus the residual block (Wu & Simon 2000;
//! block form as in Zhou & Saad 2008). Converged wanted pairs are locked at a restart: they stay
//! in the leading columns of `V` (every new block is still orthogonalised against them), but
//! leave the Rayleigh–Ritz problem and the rotations, which then shrink to the active window.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{self_adjoint_evd, self_adjoint_evd_scratch, ComputeEigenvectors};
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatMut, MatRef, Par};

use crate::gram_schmidt;
use crate::operator::Mass;

use crate::random::Normal;

/// Tuning of the iteration.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LanczosOptions<'a> {
    /// Columns whose span the start block is drawn from (random combinations of them, n × q;
    /// e.g. a neighbouring operator's eigenvectors); `None`: a random block.
    pub start: Option<MatRef<'a, f64>>,
    pub block: usize,
    pub basis: usize,
    pub tol: f64,
    pub max_restarts: usize,
    pub seed: u64,
    pub par: Par,
    pub order: RitzOrder,
    /// Check convergence before the basis is full in a cycle expected to be the last
    /// ([`EARLY_CHECK_BELOW`]); off only to measure what it saves.
    pub early_checks: bool,
}

/// Which Ritz values of `Op = (B − σM)⁻¹ M` are wanted first.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum RitzOrder {
    /// Largest |μ| first: the eigenvalues λ = σ + 1/μ nearest σ.
    Magnitude,
    /// Smallest λ = σ + 1/μ first, for a shift σ inside the spectrum: every λ < σ (μ < 0),
    /// then the λ > σ nearest it. `floor` is `λ_lower − σ` for a known lower bound of the
    /// spectrum: a Ritz value whose λ lies below it is spurious and ranks last.
    Ascending { floor: f64 },
}

impl RitzOrder {
    /// Sort key, smaller is wanted first.
    fn key(self, mu: f64) -> f64 {
        match self {
            RitzOrder::Magnitude => -mu.abs(),
            RitzOrder::Ascending { floor } => {
                let inv = 1.0 / mu;
                if mu == 0.0 || inv.is_nan() || inv < floor {
                    f64::INFINITY
                } else {
                    inv
                }
            }
        }
    }
}

/// Ritz pairs of `Op`, in the wanted order.
pub(crate) struct Ritz {
    pub mu: Vec<f64>,
    /// The Ritz vectors, n × `mu.len()`, column-major (the basis storage, reused).
    pub vectors: Vec<f64>,
    pub converged: usize,
    pub restarts: usize,
    pub applications: usize,
}

fn view(v: &[f64], n: usize, c0: usize, c1: usize) -> MatRef<'_, f64> {
    MatRef::from_column_major_slice(&v[n * c0..n * c1], n, c1 - c0)
}

fn view_mut(v: &mut [f64], n: usize, c0: usize, c1: usize) -> MatMut<'_, f64> {
    MatMut::from_column_major_slice_mut(&mut v[n * c0..n * c1], n, c1 - c0)
}

/// `V[:, ..c] ← V[:, ..e] · Y` (Y: e × c, c ≤ e) in place, a block of rows at a time, so that
/// no second n × c matrix is needed.
pub(crate) fn rotate_in_place(v: &mut [f64], n: usize, e: usize, y: MatRef<'_, f64>, par: Par) {
    let c = y.ncols();
    let chunk = 256;
    let mut tmp = Mat::<f64>::zeros(chunk.min(n), c);
    let mut r0 = 0;
    while r0 < n {
        let rows = chunk.min(n - r0);
        {
            let len = (e - 1) * n + rows;
            let src = MatRef::from_column_major_slice_with_stride(&v[r0..r0 + len], rows, e, n);
            matmul(
                tmp.as_mut().subrows_mut(0, rows),
                Accum::Replace,
                src,
                y,
                1.0,
                par,
            );
        }
        let len = (c - 1) * n + rows;
        let mut dst =
            MatMut::from_column_major_slice_with_stride_mut(&mut v[r0..r0 + len], rows, c, n);
        dst.copy_from(tmp.as_ref().subrows(0, rows));
        r0 += rows;
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += alpha * xi;
    }
}

/// Orthogonalises the columns of `w` (n × q) against the M-orthonormal `basis` (n × c), twice,
/// and returns the accumulated coefficients (c × q).
fn block_orthogonalise(
    basis: MatRef<'_, f64>,
    w: &mut Mat<f64>,
    mass: &Mass<'_>,
    par: Par,
) -> Mat<f64> {
    let mut total = block_orthogonalise_once(basis, w, mass, par);
    total += &block_orthogonalise_once(basis, w, mass, par);
    total
}

/// Orthogonalises the new block `w = Op V[:, e..e+p]` against `V[:, ..e+p]`: first against the
/// last two blocks (the three-term recurrence, which removes almost everything), then one
/// classical Gram–Schmidt sweep over the whole basis, repeated only if it still removed a
/// large part (the DGKS test). Returns the coefficients ((e + p) × p).
fn lanczos_orthogonalise(
    v: &[f64],
    n: usize,
    e: usize,
    p: usize,
    w: &mut Mat<f64>,
    mass: &Mass<'_>,
    par: Par,
) -> Mat<f64> {
    let local_start = e.saturating_sub(p);
    let mut total = Mat::<f64>::zeros(e + p, p);
    let local = block_orthogonalise_once(view(v, n, local_start, e + p), w, mass, par);
    total
        .as_mut()
        .submatrix_mut(local_start, 0, e + p - local_start, p)
        .copy_from(local.as_ref());
    let norm_before = frobenius_m(w, mass, par);
    let full = block_orthogonalise_once(view(v, n, 0, e + p), w, mass, par);
    total += &full;
    let norm_after = frobenius_m(w, mass, par);
    if norm_after < 0.7 * norm_before {
        let again = block_orthogonalise_once(view(v, n, 0, e + p), w, mass, par);
        total += &again;
    }
    total
}

/// `‖W‖_M = (Σ_j w_jᵀ M w_j)^½`, without a temporary for identity and diagonal `M`.
fn frobenius_m(w: &Mat<f64>, mass: &Mass<'_>, par: Par) -> f64 {
    let total: f64 = match mass {
        Mass::Identity => (0..w.ncols())
            .map(|j| dot(w.col_as_slice(j), w.col_as_slice(j)))
            .sum(),
        Mass::Diagonal(d) => (0..w.ncols())
            .map(|j| {
                w.col_as_slice(j)
                    .iter()
                    .zip(d.iter())
                    .map(|(x, m)| m * x * x)
                    .sum::<f64>()
            })
            .sum(),
        Mass::Sparse(_) => {
            let mut mw = Mat::<f64>::zeros(w.nrows(), w.ncols());
            mass.apply(w.as_ref(), mw.as_mut(), par);
            (0..w.ncols())
                .map(|j| dot(w.col_as_slice(j), mw.col_as_slice(j)))
                .sum()
        }
    };
    total.max(0.0).sqrt()
}

/// One classical Gram–Schmidt sweep of `w` against the M-orthonormal `basis`.
pub(crate) fn block_orthogonalise_once(
    basis: MatRef<'_, f64>,
    w: &mut Mat<f64>,
    mass: &Mass<'_>,
    par: Par,
) -> Mat<f64> {
    let (n, q) = (w.nrows(), w.ncols());
    let mut mw = Mat::<f64>::zeros(n, q);
    let mut coef = Mat::<f64>::zeros(basis.ncols(), q);
    if basis.ncols() == 0 {
        return coef;
    }
    mass.apply(w.as_ref(), mw.as_mut(), par);
    if par == Par::Seq {
        gram_schmidt::project(basis, mw.as_ref(), coef.as_mut());
        gram_schmidt::subtract_combination(basis, coef.as_ref(), w.as_mut());
    } else {
        matmul(
            coef.as_mut(),
            Accum::Replace,
            basis.transpose(),
            mw.as_ref(),
            1.0,
            par,
        );
        matmul(w.as_mut(), Accum::Add, basis, coef.as_ref(), -1.0, par);
    }
    coef
}

/// Cholesky QR in the M-inner product, twice (CholQR2): `w ← Q`, returns `R`, or `None` when
/// the Gram matrix is too ill-conditioned (a column nearly vanished).
fn cholesky_qr2(w: &mut Mat<f64>, mass: &Mass<'_>, par: Par) -> Option<Mat<f64>> {
    let (n, q) = (w.nrows(), w.ncols());
    let mut r_total = Mat::<f64>::identity(q, q);
    let mut mw = Mat::<f64>::zeros(n, q);
    let mut gram = Mat::<f64>::zeros(q, q);
    for _ in 0..2 {
        mass.apply(w.as_ref(), mw.as_mut(), par);
        gram_schmidt::project(w.as_ref(), mw.as_ref(), gram.as_mut());
        let sym = Mat::<f64>::from_fn(q, q, |i, j| 0.5 * (gram[(i, j)] + gram[(j, i)]));
        let llt = sym.llt(faer::Side::Lower).ok()?;
        let l = llt.L();
        let (dmin, dmax) = (0..q).fold((f64::INFINITY, 0.0f64), |(a, b), i| {
            (a.min(l[(i, i)]), b.max(l[(i, i)]))
        });
        if dmin.is_nan() || dmin <= 1e-7 * dmax {
            return None;
        }
        // R = Lᵀ; W ← W R⁻¹ = W L⁻ᵀ, column j = Σ_{i ≤ j} (L⁻¹)[j, i] W[:, i]: in place from
        // the last column down (columns left of j are still the originals).
        let mut linv = Mat::<f64>::identity(q, q);
        faer::linalg::triangular_solve::solve_lower_triangular_in_place(l, linv.as_mut(), Par::Seq);
        for j in (0..q).rev() {
            let (left, right) = w.as_mut().split_at_col_mut(j);
            let col = right.col_mut(0).try_as_col_major_mut()?;
            let out = col.as_slice_mut();
            let diag = linv[(j, j)];
            out.iter_mut().for_each(|x| *x *= diag);
            for i in 0..j {
                let c = linv[(j, i)];
                let src = left.as_ref().col(i).try_as_col_major()?;
                axpy(c, src.as_slice(), out);
            }
        }
        let r = l.transpose().to_owned();
        let mut next = Mat::<f64>::zeros(q, q);
        matmul(
            next.as_mut(),
            Accum::Replace,
            r.as_ref(),
            r_total.as_ref(),
            1.0,
            par,
        );
        r_total = next;
    }
    Some(r_total)
}

/// M-orthonormal QR of `w` (already orthogonal to `basis`): `w ← Q`, returns `R` (q × q upper).
/// CholQR2 when well conditioned; otherwise modified Gram–Schmidt, where a column that
/// vanishes (the Krylov space closed up) gets `R[c, c] = 0` and is replaced by a random vector
/// orthogonal to everything so far.
pub(crate) fn block_qr(
    basis: MatRef<'_, f64>,
    w: &mut Mat<f64>,
    mass: &Mass<'_>,
    rng: &mut Normal,
    par: Par,
) -> Mat<f64> {
    let saved = w.clone();
    if let Some(r) = cholesky_qr2(w, mass, par) {
        return r;
    }
    w.as_mut().copy_from(saved.as_ref());
    mgs_qr(basis, w, mass, rng, par)
}

fn mgs_qr(
    basis: MatRef<'_, f64>,
    w: &mut Mat<f64>,
    mass: &Mass<'_>,
    rng: &mut Normal,
    par: Par,
) -> Mat<f64> {
    let (n, q) = (w.nrows(), w.ncols());
    let mut r = Mat::<f64>::zeros(q, q);
    let mut mw = Mat::<f64>::zeros(n, q);
    mass.apply(w.as_ref(), mw.as_mut(), par);
    let norms0: Vec<f64> = (0..q)
        .map(|j| dot(w.col_as_slice(j), mw.col_as_slice(j)).max(0.0).sqrt())
        .collect();
    let scale = norms0.iter().cloned().fold(0.0, f64::max);
    for j in 0..q {
        for _ in 0..2 {
            for i in 0..j {
                let h = dot(w.col_as_slice(i), mw.col_as_slice(j));
                r[(i, j)] += h;
                let (qi, mqi) = (w.col_as_slice(i).to_vec(), mw.col_as_slice(i).to_vec());
                axpy(-h, &qi, w.col_as_slice_mut(j));
                axpy(-h, &mqi, mw.col_as_slice_mut(j));
            }
        }
        let nrm = dot(w.col_as_slice(j), mw.col_as_slice(j)).max(0.0).sqrt();
        let tiny = 1e-10 * norms0[j].max(scale * 1e-6).max(f64::MIN_POSITIVE);
        let mut len = nrm;
        if nrm.is_nan() || nrm <= tiny {
            // Deflation: a fresh random direction orthogonal to the basis and to this block.
            r[(j, j)] = 0.0;
            for i in 0..n {
                w[(i, j)] = rng.sample();
            }
            let mut z = w.as_ref().subcols(j, 1).to_owned();
            block_orthogonalise(basis, &mut z, mass, par);
            let prev = w.as_ref().subcols(0, j).to_owned();
            block_orthogonalise(prev.as_ref(), &mut z, mass, par);
            w.as_mut().subcols_mut(j, 1).copy_from(z.as_ref());
            let mut mz = Mat::<f64>::zeros(n, 1);
            mass.apply(z.as_ref(), mz.as_mut(), par);
            mw.as_mut().subcols_mut(j, 1).copy_from(mz.as_ref());
            len = dot(w.col_as_slice(j), mw.col_as_slice(j)).max(0.0).sqrt();
        } else {
            r[(j, j)] = nrm;
        }
        let inv = if len > 0.0 { 1.0 / len } else { 0.0 };
        w.col_as_slice_mut(j).iter_mut().for_each(|x| *x *= inv);
        mw.col_as_slice_mut(j).iter_mut().for_each(|x| *x *= inv);
    }
    r
}

/// Applications of `Op` to the random start block. Measured for K = 200 on FAUST_r
/// tr_reg_000 and its subdivisions (cotangent Laplacian, interior shift): 0 or 1 give 462–468
/// solves and 3 restarts at 5K, 20K and 80K; 3 give 426 (18 of them on the start block) and 2
/// restarts at all three (80K: 6.19 → 5.5 s), and the largest residual drops from 5e-13 to
/// 1.3e-13 there.
pub(crate) const START_POWER: usize = 3;

/// A wanted pair is locked (frozen) at a restart once its residual estimate is below this
/// fraction of the tolerance, not at the tolerance itself: the estimate measures the Krylov
/// relation, not the rounding a frozen vector keeps, and a locked vector is never improved
/// again. Measured for K = 200 on FAUST_r's 5K vertices (interior shift): the same 442 solves
/// and 2 restarts at tol 1e-8, 1e-10 and 1e-12, with largest relative residuals 1.5e-9,
/// 1.1e-11, 2.9e-13 locking at the tolerance and 2.3e-10, 2.5e-12, 5.2e-14 at a tenth of it.
/// Smaller margins gain nothing more (1e-2 … 1e-3: 5.3e-14) and, asked for a tolerance near
/// the rounding floor, keep pairs from ever locking (tol 1e-15 below the spectrum with 1e-2:
/// 85 restarts).
const LOCK_MARGIN: f64 = 0.1;

/// A restart that leaves every wanted pair still active within this factor of the tolerance
/// starts a cycle that is checked every [`EARLY_CHECK_BLOCKS`] blocks, not only once the basis
/// is full: the estimates fall by orders of magnitude over a cycle, and the last cycle would
/// otherwise run far past convergence. Measured at K = 200 on FAUST_r's 5K vertices, tol 1e-14:
/// the last cycle's first check (12 solves after the restart) left 3 pairs at 1.9e-14, the
/// second converged them (2.4e-13 → 9.6e-16), 466 solves instead of 496.
const EARLY_CHECK_BELOW: f64 = 1e3;

/// Blocks between the checks of a cycle expected to be the last.
const EARLY_CHECK_BLOCKS: usize = 2;

/// Runs the iteration. `apply(x, y)` sets `y ← Op x` for an n×p block. Requires
/// `basis + 2·block ≤ n`.
pub(crate) fn thick_restart_lanczos(
    n: usize,
    k: usize,
    apply: &mut dyn FnMut(MatRef<'_, f64>, MatMut<'_, f64>),
    mass: &Mass<'_>,
    opts: &LanczosOptions<'_>,
) -> Ritz {
    let p = opts.block.max(1);
    let m = opts.basis.max(k + p);
    let cap = m + 2 * p;
    debug_assert!(cap <= n);
    let par = opts.par;
    // Skinny block operations (n × p against n × e) are memory-bound: threads only contend
    // (measured: no gain at 80K vertices). Threads go to the Rayleigh–Ritz and the restarts.
    let skinny = Par::Seq;
    let mut rng = Normal::new(opts.seed);
    let mut v = vec![0.0; n * cap];
    let mut h = Mat::<f64>::zeros(cap, cap);

    // Start block: random (or random combinations of `opts.start`), mapped through Op
    // START_POWER times (into Op's range, as ARPACK does once for shift-invert), M-orthonormal.
    // A raw random block carries every high-frequency mode at full strength; the Ritz vectors
    // inherit what the Krylov polynomials do not cancel, and convergence waits for it.
    {
        let mut w = match opts.start {
            Some(s) if s.nrows() == n && s.ncols() > 0 => {
                let g = Mat::<f64>::from_fn(s.ncols(), p, |_, _| rng.sample());
                let mut w = Mat::<f64>::zeros(n, p);
                matmul(w.as_mut(), Accum::Replace, s, g.as_ref(), 1.0, par);
                w
            }
            _ => Mat::<f64>::from_fn(n, p, |_, _| rng.sample()),
        };
        block_qr(view(&v, n, 0, 0), &mut w, mass, &mut rng, par);
        let mut next = Mat::<f64>::zeros(n, p);
        for _ in 0..START_POWER {
            // Re-orthonormalised after every application (subspace iteration), so the block
            // stays well conditioned when one eigenvalue lies very near σ.
            apply(w.as_ref(), next.as_mut());
            if !(0..p).all(|j| next.col_as_slice(j).iter().all(|x| x.is_finite())) {
                break;
            }
            std::mem::swap(&mut w, &mut next);
            block_qr(view(&v, n, 0, 0), &mut w, mass, &mut rng, par);
        }
        view_mut(&mut v, n, 0, p).copy_from(w.as_ref());
    }
    let mut e = 0usize; // expanded columns; the block [e, e + p) is the next to expand
    let mut restarts = 0usize;
    let mut applications = START_POWER * p;
    let mut w = Mat::<f64>::zeros(n, p);
    // Leading columns of V that hold converged Ritz vectors, frozen, with their values.
    let mut locked = 0usize;
    let mut locked_mu: Vec<f64> = Vec::new();
    // Where the next Rayleigh–Ritz step is made: at m, or earlier in a cycle that is expected
    // to finish the iteration (see EARLY_CHECK_BELOW).
    let mut check_at = m;
    loop {
        while e < check_at {
            apply(view(&v, n, e, e + p), w.as_mut());
            applications += p;
            let coef = lanczos_orthogonalise(&v, n, e, p, &mut w, mass, skinny);
            h.as_mut()
                .submatrix_mut(0, e, e + p, p)
                .copy_from(coef.as_ref());
            let r = block_qr(view(&v, n, 0, e + p), &mut w, mass, &mut rng, skinny);
            view_mut(&mut v, n, e + p, e + 2 * p).copy_from(w.as_ref());
            h.as_mut()
                .submatrix_mut(e + p, e, p, p)
                .copy_from(r.as_ref());
            e += p;
        }

        // Rayleigh–Ritz on the active part: the lower triangle of H[locked..e, locked..e].
        let a = e - locked;
        let mut hs = Mat::<f64>::zeros(a, a);
        for j in 0..a {
            for i in j..a {
                let x = h[(locked + i, locked + j)];
                hs[(i, j)] = x;
                hs[(j, i)] = x;
            }
        }
        let mut s = faer::diag::Diag::<f64>::zeros(a);
        let mut u = Mat::<f64>::zeros(a, a);
        {
            let req = self_adjoint_evd_scratch::<f64>(
                a,
                ComputeEigenvectors::Yes,
                par,
                Default::default(),
            );
            let mut buf = MemBuffer::new(req);
            if self_adjoint_evd(
                hs.as_ref(),
                s.as_mut(),
                Some(u.as_mut()),
                par,
                MemStack::new(&mut buf),
                Default::default(),
            )
            .is_err()
            {
                // Cannot diagonalise (NaN from the operator): report nothing converged.
                return Ritz {
                    mu: vec![],
                    vectors: vec![],
                    converged: 0,
                    restarts,
                    applications,
                };
            }
        }
        drop(hs);
        let sv: Vec<f64> = (0..a).map(|i| s[i]).collect();
        // Ritz residuals of the active pairs: ‖H[e..e+p, locked..e] u_i‖.
        let coupling = h.as_ref().submatrix(e, locked, p, a).to_owned();
        let mut cu = Mat::<f64>::zeros(p, a);
        matmul(
            cu.as_mut(),
            Accum::Replace,
            coupling.as_ref(),
            u.as_ref(),
            1.0,
            par,
        );
        let est: Vec<f64> = (0..a)
            .map(|i| {
                let r = (0..p).map(|r| cu[(r, i)] * cu[(r, i)]).sum::<f64>().sqrt();
                r / sv[i].abs().max(f64::MIN_POSITIVE)
            })
            .collect();
        // Every candidate, locked or active, largest |μ| first.
        let mut order: Vec<Candidate> = (0..locked)
            .map(Candidate::Locked)
            .chain((0..a).map(Candidate::Active))
            .collect();
        let rank_key = |c: &Candidate| match *c {
            Candidate::Locked(i) => opts.order.key(locked_mu[i]),
            Candidate::Active(i) => opts.order.key(sv[i]),
        };
        let is_converged = |c: &Candidate| match *c {
            Candidate::Locked(_) => true,
            Candidate::Active(i) => est[i] <= opts.tol,
        };
        order.sort_by(|x, y| rank_key(x).total_cmp(&rank_key(y)));
        let converged = order.iter().take(k).take_while(|c| is_converged(c)).count();
        let done = converged >= k || restarts >= opts.max_restarts;
        if done {
            let count = if converged >= k { k } else { converged };
            let chosen = &order[..count];
            let active_sel: Vec<usize> = chosen
                .iter()
                .filter_map(|c| match *c {
                    Candidate::Active(i) => Some(i),
                    Candidate::Locked(_) => None,
                })
                .collect();
            if !active_sel.is_empty() {
                let y = Mat::<f64>::from_fn(a, active_sel.len(), |i, j| u[(i, active_sel[j])]);
                rotate_in_place(&mut v[n * locked..], n, a, y.as_ref(), par);
            }
            // Columns: locked at 0..locked, chosen active at locked..; keep the chosen ones in
            // order of position (moves only go left).
            let mut columns: Vec<(usize, f64)> = Vec::with_capacity(count);
            let mut next_active = locked;
            for c in chosen {
                match *c {
                    Candidate::Locked(i) => columns.push((i, locked_mu[i])),
                    Candidate::Active(i) => {
                        columns.push((next_active, sv[i]));
                        next_active += 1;
                    }
                }
            }
            columns.sort_by_key(|&(col, _)| col);
            for (dst, &(src, _)) in columns.iter().enumerate() {
                if dst != src {
                    v.copy_within(n * src..n * (src + 1), n * dst);
                }
            }
            v.truncate(n * count);
            v.shrink_to_fit();
            return Ritz {
                mu: columns.iter().map(|&(_, mu)| mu).collect(),
                vectors: v,
                converged,
                restarts,
                applications,
            };
        }

        if e < m {
            // An early check that did not finish: expand further, no restart.
            check_at = (e + EARLY_CHECK_BLOCKS * p).min(m);
            continue;
        }
        // The largest estimate among the wanted pairs still active.
        let worst = order
            .iter()
            .take(k)
            .filter_map(|c| match *c {
                Candidate::Active(i) => Some(est[i]),
                Candidate::Locked(_) => None,
            })
            .fold(0.0f64, f64::max);

        // Thick restart: lock the converged wanted pairs, keep the best of the rest.
        restarts += 1;
        let keep = (k + (m - k) / 2).min(e - p).max(k);
        let mut newly: Vec<usize> = Vec::new();
        let mut rest: Vec<usize> = Vec::new();
        for (rank, c) in order.iter().enumerate() {
            if let Candidate::Active(i) = *c {
                if rank < k && est[i] <= LOCK_MARGIN * opts.tol {
                    newly.push(i);
                } else {
                    rest.push(i);
                }
            }
        }
        let keep_active = (keep - locked).max(newly.len()).min(a);
        let sel: Vec<usize> = newly
            .iter()
            .chain(rest.iter())
            .copied()
            .take(keep_active)
            .collect();
        let keep = locked + sel.len();
        let y = Mat::<f64>::from_fn(a, sel.len(), |i, j| u[(i, sel[j])]);
        drop(u);
        rotate_in_place(&mut v[n * locked..], n, a, y.as_ref(), par);
        // Move the residual block from [e, e + p) to [keep, keep + p) (disjoint: keep ≤ e − p).
        let (head, tail) = v.split_at_mut(n * e);
        head[n * keep..n * (keep + p)].copy_from_slice(&tail[..n * p]);
        let mut sblock = Mat::<f64>::zeros(p, sel.len());
        matmul(
            sblock.as_mut(),
            Accum::Replace,
            coupling.as_ref(),
            y.as_ref(),
            1.0,
            par,
        );
        locked_mu.extend(newly.iter().map(|&i| sv[i]));
        let new_locked = locked + newly.len();
        h.fill(0.0);
        for (j, &i) in sel.iter().enumerate() {
            h[(locked + j, locked + j)] = sv[i];
        }
        // The locked pairs' couplings (≤ LOCK_MARGIN·tol·|μ|) are dropped: they leave the
        // Krylov relation.
        let free = keep - new_locked;
        h.as_mut()
            .submatrix_mut(keep, new_locked, p, free)
            .copy_from(sblock.as_ref().subcols(newly.len(), free));
        locked = new_locked;
        e = keep;
        check_at = if opts.early_checks && worst <= EARLY_CHECK_BELOW * opts.tol {
            (e + EARLY_CHECK_BLOCKS * p).min(m)
        } else {
            m
        };
    }
}

/// A Ritz pair in the ranking: locked (converged, frozen) or still in the active window.
#[derive(Debug, Clone, Copy)]
enum Candidate {
    Locked(usize),
    Active(usize),
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Op = diag(1/(i + 1)) with M = I: the wanted μ are 1, 1/2, …, 1/k, eigenvectors e_i.
    fn run_diagonal(early_checks: bool) -> (Ritz, usize) {
        let (n, k) = (400, 20);
        let mu: Vec<f64> = (0..n).map(|i| 1.0 / (i + 1) as f64).collect();
        let mut apply = |x: MatRef<'_, f64>, mut y: MatMut<'_, f64>| {
            for j in 0..x.ncols() {
                for i in 0..n {
                    y[(i, j)] = mu[i] * x[(i, j)];
                }
            }
        };
        let opts = LanczosOptions {
            start: None,
            block: 2,
            basis: 40,
            tol: 1e-14,
            max_restarts: 100,
            seed: 11,
            par: Par::Seq,
            order: RitzOrder::Magnitude,
            early_checks,
        };
        (
            thick_restart_lanczos(n, k, &mut apply, &Mass::Identity, &opts),
            n,
        )
    }

    #[test]
    fn early_checks_end_the_last_cycle_sooner_with_the_same_pairs() {
        let (early, n) = run_diagonal(true);
        let (full, _) = run_diagonal(false);
        assert_eq!((early.converged, full.converged), (20, 20));
        assert!(
            early.applications < full.applications,
            "early {} vs full {} solves",
            early.applications,
            full.applications
        );
        // Every returned pair is an eigenpair of Op to the tolerance: μ exact, the residual
        // ‖Op x − μ x‖ measured directly.
        for ritz in [&early, &full] {
            let mut mu: Vec<f64> = ritz.mu.clone();
            mu.sort_by(|a, b| b.total_cmp(a));
            for (i, &m) in mu.iter().enumerate() {
                assert!((m - 1.0 / (i + 1) as f64).abs() < 1e-13, "mu_{i} = {m}");
            }
            for (j, &m) in ritz.mu.iter().enumerate() {
                let x = &ritz.vectors[j * n..(j + 1) * n];
                let r: f64 = x
                    .iter()
                    .enumerate()
                    .map(|(i, &xi)| ((1.0 / (i + 1) as f64 - m) * xi).powi(2))
                    .sum::<f64>()
                    .sqrt();
                assert!(r <= 1e-12 * m, "pair {j}: residual {r:.2e}, mu {m}");
            }
        }
    }
}
