//! DEP's Krylov spaces: per scale, Lanczos on the symmetric `S_q = Ω^{1/2} W_q Ω^{1/2}` from
//! `b = Ω^{1/2} 1`. Its top Ritz value is the Perron root ρ(W_q Ω); and since the evolution
//! `u_q = (I − r W_q Ω)⁻¹ 1` is `Ω^{-1/2} y` with `(I − r S_q) y = b`, the same basis gives u_q
//! by a Galerkin (CG) solve, instead of a fixed point that would apply W_q once more per digit.

use super::kernel::Scales;
use super::DepProcess;

/// At most this many Lanczos steps for the Perron roots.
const LANCZOS_STEPS: usize = 300;

/// Lanczos vectors kept for the evolution's solve. `I − r S_q` has its spectrum in
/// `[1 − c, 1 + c]`, so CG gains at least a factor `(√κ − 1)/(√κ + 1)` ≈ 0.05 per step at
/// c = 0.1 (14 steps for 1e-16), and faster since S_q's spectrum clusters at 0. A scale that
/// needs more (c near 1) leaves the rest to [`DepProcess::fixed_point`].
pub(super) const KEPT: usize = 24;

/// The evolution's Galerkin residual, relative to ‖b‖, below which its scale stops iterating.
const SOLVE_TOLERANCE: f64 = 1e-15;

/// What the Krylov spaces give.
pub(super) struct Krylov {
    /// ρ(W_q Ω) per scale.
    pub rho: Vec<f64>,
    /// `Ω u_q` per scale (n × Q row-major) for `r_q = c / ρ_q`, from the Galerkin solve; None
    /// when only the roots were asked for.
    pub mass_u: Option<Vec<f64>>,
}

impl DepProcess {
    /// Lanczos for every scale at once, each scale until its top Ritz value moves less than a
    /// relative 1e-12 (power iteration needs hundreds of passes on the small scales, where the
    /// gap is small) and, with `c`, until the Galerkin residual of `(I − (c/ρ) S_q) y = b` is
    /// below [`SOLVE_TOLERANCE`] (or [`KEPT`] steps are taken). Each step applies only the
    /// range of scales still iterating. Gives up (with the estimates so far) once `stop()`
    /// says so.
    pub(super) fn krylov(&self, c: Option<f64>, stop: &dyn Fn() -> bool) -> Krylov {
        let (n, nq) = (self.n, self.deltas.len());
        let sq: Vec<f64> = self.mass.iter().map(|m| m.sqrt()).collect();
        let b_norm = sq.iter().map(|s| s * s).sum::<f64>().sqrt();
        let mut v = vec![0.0; n * nq];
        for i in 0..n {
            v[i * nq..(i + 1) * nq].fill(sq[i]);
        }
        normalise_columns(&mut v, nq);
        let mut previous = vec![0.0; n * nq];
        let mut w = vec![0.0; n * nq];
        let mut z = vec![0.0; n * nq];
        let mut basis: Vec<Vec<f64>> = Vec::new();
        let mut alphas: Vec<Vec<f64>> = vec![Vec::new(); nq];
        let mut betas: Vec<Vec<f64>> = vec![Vec::new(); nq];
        let mut rho = vec![0.0f64; nq];
        let mut root_done = vec![false; nq];
        let mut solve_done = vec![c.is_none(); nq];
        let mut active = vec![true; nq];
        for _ in 0..LANCZOS_STEPS {
            if stop() {
                break;
            }
            let Some(range) = Scales::covering(&active) else {
                break;
            };
            if c.is_some() && basis.len() < KEPT {
                basis.push(v.clone());
            }
            for (t, zt) in z.iter_mut().enumerate() {
                *zt = v[t] * sq[t / nq];
            }
            self.apply(&z, &mut w, range);
            for q in range.lo..range.hi {
                if !active[q] {
                    continue;
                }
                let beta = betas[q].last().copied().unwrap_or(0.0);
                let mut alpha = 0.0;
                for (i, s) in sq.iter().enumerate() {
                    let t = i * nq + q;
                    w[t] *= s;
                    alpha += w[t] * v[t];
                }
                let mut norm = 0.0;
                for i in 0..n {
                    let t = i * nq + q;
                    w[t] -= alpha * v[t] + beta * previous[t];
                    norm += w[t] * w[t];
                }
                let norm = norm.sqrt();
                alphas[q].push(alpha);
                let top = tridiagonal_top(&alphas[q], &betas[q]);
                let converged = (top - rho[q]).abs() <= 1e-12 * top.abs();
                rho[q] = top;
                // An invariant subspace reached: the Ritz value and the solve are exact.
                let invariant = norm <= 1e-14 * top.abs();
                root_done[q] |= converged || invariant;
                if let (Some(c), false) = (c, solve_done[q]) {
                    let m = alphas[q].len();
                    let y = galerkin(&alphas[q], &betas[q], ratio(c, top), b_norm);
                    let residual = ratio(c, top) * norm * y[m - 1].abs() / b_norm;
                    solve_done[q] = invariant || residual <= SOLVE_TOLERANCE || m >= KEPT;
                }
                if root_done[q] && solve_done[q] {
                    active[q] = false;
                } else {
                    betas[q].push(norm);
                }
            }
            for t in 0..n * nq {
                let q = t % nq;
                if active[q] {
                    previous[t] = v[t];
                    v[t] = w[t] / betas[q][betas[q].len() - 1];
                }
            }
        }
        let mass_u = c.map(|c| {
            // y_q = ‖b‖ V_m (I − r T_m)⁻¹ e₁ from the first m ≤ KEPT vectors; Ω u = Ω^{1/2} y.
            let mut out = vec![0.0; n * nq];
            for q in 0..nq {
                let m = alphas[q].len().min(basis.len());
                if m == 0 {
                    continue;
                }
                let coef = galerkin(&alphas[q][..m], &betas[q], ratio(c, rho[q]), b_norm);
                for (j, vj) in basis.iter().take(m).enumerate() {
                    for i in 0..n {
                        out[i * nq + q] += coef[j] * vj[i * nq + q];
                    }
                }
            }
            for (t, x) in out.iter_mut().enumerate() {
                *x *= sq[t / nq];
            }
            out
        });
        Krylov { rho, mass_u }
    }
}

/// `r = c / ρ` (0 for a root that is not positive: then `u = 1`).
pub(super) fn ratio(c: f64, rho: f64) -> f64 {
    if rho > 0.0 {
        c / rho
    } else {
        0.0
    }
}

/// The Galerkin coefficients `z = (I − r T) ⁻¹ (β₀ e₁)` for the Lanczos tridiagonal T with
/// diagonal `a` and off-diagonal `b[..a.len() − 1]`: Thomas' elimination, stable here since
/// `I − r T` is symmetric positive definite (its spectrum within `[1 − c, 1 + c]`).
fn galerkin(a: &[f64], b: &[f64], r: f64, b0: f64) -> Vec<f64> {
    let m = a.len();
    let diag = |i: usize| 1.0 - r * a[i];
    let off = |i: usize| -r * b[i];
    // Forward elimination: upper factors `c'` and right-hand side `d'`.
    let mut cp = vec![0.0; m];
    let mut dp = vec![0.0; m];
    let mut pivot = diag(0);
    dp[0] = b0 / pivot;
    for i in 1..m {
        cp[i - 1] = off(i - 1) / pivot;
        pivot = diag(i) - off(i - 1) * cp[i - 1];
        dp[i] = -off(i - 1) * dp[i - 1] / pivot;
    }
    for i in (0..m.saturating_sub(1)).rev() {
        dp[i] -= cp[i] * dp[i + 1];
    }
    dp
}

pub(super) fn normalise_columns(x: &mut [f64], nq: usize) {
    let mut norms = vec![0.0f64; nq];
    for (t, v) in x.iter().enumerate() {
        norms[t % nq] += v * v;
    }
    for (t, v) in x.iter_mut().enumerate() {
        let s = norms[t % nq].sqrt();
        if s > 0.0 {
            *v /= s;
        }
    }
}

/// The largest eigenvalue of the symmetric tridiagonal matrix with diagonal `a` and
/// off-diagonal `b` (`b.len() ≥ a.len() − 1`), by Sturm-sequence bisection to rounding.
fn tridiagonal_top(a: &[f64], b: &[f64]) -> f64 {
    let m = a.len();
    // Gershgorin bounds.
    let (mut lo, mut hi) = (f64::MAX, f64::MIN);
    for i in 0..m {
        let r = if i > 0 { b[i - 1].abs() } else { 0.0 } + if i + 1 < m { b[i].abs() } else { 0.0 };
        lo = lo.min(a[i] - r);
        hi = hi.max(a[i] + r);
    }
    // Eigenvalues strictly greater than x: sign changes of the Sturm sequence.
    let above = |x: f64| {
        let mut count = 0;
        let mut d = 1.0f64;
        for i in 0..m {
            let off = if i > 0 { b[i - 1] * b[i - 1] } else { 0.0 };
            d = a[i] - x - if i > 0 { off / d } else { 0.0 };
            if d == 0.0 {
                d = -f64::EPSILON * (x.abs() + 1.0);
            }
            if d > 0.0 {
                count += 1;
            }
        }
        count
    };
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if above(mid) >= 1 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Thomas solve against a dense solve of the same tridiagonal system.
    #[test]
    fn galerkin_solves_the_tridiagonal_system() {
        let a = [0.9, -0.3, 0.5, 0.1, 0.7];
        let b = [0.4, 0.2, -0.6, 0.3];
        let (r, b0) = (0.1, 2.5);
        let z = galerkin(&a, &b, r, b0);
        let m = a.len();
        let t = nalgebra::DMatrix::from_fn(m, m, |i, j| {
            let x = if i == j {
                a[i]
            } else if i + 1 == j {
                b[i]
            } else if j + 1 == i {
                b[j]
            } else {
                0.0
            };
            f64::from(i == j) - r * x
        });
        let mut rhs = nalgebra::DVector::zeros(m);
        rhs[0] = b0;
        let want = t.lu().solve(&rhs).unwrap();
        for i in 0..m {
            assert!(
                (z[i] - want[i]).abs() < 1e-14,
                "{i}: {} vs {}",
                z[i],
                want[i]
            );
        }
        assert_eq!(galerkin(&a[..1], &[], r, b0), vec![b0 / (1.0 - r * a[0])]);
    }

    #[test]
    fn the_top_of_a_tridiagonal_matrix() {
        // [[2, 1], [1, 2]]: eigenvalues 1 and 3.
        assert!((tridiagonal_top(&[2.0, 2.0], &[1.0]) - 3.0).abs() < 1e-14);
        assert!((tridiagonal_top(&[-4.0], &[]) + 4.0).abs() < 1e-14);
    }
}
