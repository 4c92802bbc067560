//! The user API: `EigsConfig`, `solve`, `EigenSolver` (which reuses the symbolic factorisation
//! across matrices of one pattern) and `EigenPairs`. This file is the driver: input checks,
//! the choice of strategy, factorisation, the Lanczos run, the dense path. Its rooms: `config`
//! (the options), `pairs` (the result, residuals and norms), `interior` (the k smallest about
//! an interior shift), `accuracy` (refinement rule, polish, repair), `sliced` (spectrum
//! slicing).

mod accuracy;
mod config;
mod interior;
mod pairs;
mod sliced;
#[cfg(test)]
pub(crate) mod tests;

use faer::sparse::SparseColMatRef;
use faer::{Mat, MatMut, MatRef, Par};

pub use config::{EigsConfig, RefineSolves, Target, Threads};
pub(crate) use pairs::lower_projections;
pub use pairs::EigenPairs;

use crate::dense::dense_generalized;
use crate::error::EigsError;
use crate::factor::{shifted, ShiftInvert, SymbolicShiftInvert};
use crate::lanczos::{thick_restart_lanczos, LanczosOptions, RitzOrder, START_POWER};
use crate::operator::{LinearOperator, Mass};
use crate::refine::Refinement;
use accuracy::refines;
use interior::{Scale, INTERIOR_MIN_K};
use pairs::{mass_norm, one_norm, rayleigh_pairs, residuals, sorted, trace_ratio};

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
        start: None,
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
    /// The columns a warm start draws its start blocks from ([`EigenSolver::solve_from`]).
    start: Option<Mat<f64>>,
}

impl EigenSolver {
    /// A solver with these options.
    pub fn new(cfg: EigsConfig) -> Self {
        EigenSolver {
            cfg,
            symbolic: None,
            sigma_hint: None,
            start: None,
        }
    }

    /// A solver starting from an existing symbolic factorisation (shared across threads).
    pub fn with_symbolic(cfg: EigsConfig, symbolic: SymbolicShiftInvert) -> Self {
        EigenSolver {
            cfg,
            symbolic: Some(symbolic),
            sigma_hint: None,
            start: None,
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

    /// Solves `B φ = λ M φ` warm-started: every Lanczos start block is a random combination of
    /// the columns of `start` (n × q, e.g. the eigenvectors of a neighbouring operator of the
    /// same mesh) instead of a random block. Everything else is as in [`EigenSolver::solve`]:
    /// the start block's passes through the operator, the convergence test, the checks of the
    /// interior shift and the fallbacks, the polish (a problem small enough to be solved densely
    /// has no start). Refuses a start of the wrong height, with no columns, or with a
    /// non-finite entry.
    ///
    /// Measured at K = 200 on FAUST_r, the seven other angles of α = 10 each from the previous
    /// one's 200 eigenvectors (README, "Warm starts, measured"): 1.7 % fewer solves than cold,
    /// the same pairs to 3.7e-11, so the descriptors solve cold.
    pub fn solve_from(
        &mut self,
        b: SparseColMatRef<'_, usize, f64>,
        mass: Mass<'_>,
        start: MatRef<'_, f64>,
    ) -> Result<EigenPairs, EigsError> {
        let n = b.nrows();
        if start.nrows() != n || start.ncols() == 0 {
            return Err(EigsError::Dimension(format!(
                "a warm start of {} x {} for a problem of dimension {n} (needs {n} rows and at least one column)",
                start.nrows(),
                start.ncols()
            )));
        }
        if let Some((i, j)) = (0..start.ncols())
            .flat_map(|j| (0..n).map(move |i| (i, j)))
            .find(|&(i, j)| !start[(i, j)].is_finite())
        {
            return Err(EigsError::NonFinite {
                matrix: "the warm start",
                row: i,
                col: j,
                value: start[(i, j)],
            });
        }
        self.start = Some(start.to_owned());
        let result = self.solve(b, mass);
        self.start = None;
        result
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
            start: self.start.as_ref().map(|s| s.as_ref()),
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
