//! The k smallest about an interior shift: σ placed by the inertia of `B − σM`, moved off
//! nearby eigenvalues, the run checked against the inertia and the tolerance (the caller falls
//! back to a shift below the spectrum when a check fails).

use faer::sparse::SparseColMatRef;
use faer::Par;

use faer::Mat;

use super::pairs::{m_orthonormalised, mass_gram, max_relative_residual, rayleigh_pairs, sorted};
use super::{EigenSolver, Partial, Run};
use crate::error::EigsError;
use crate::factor::ShiftInvert;
use crate::lanczos::{block_orthogonalise_once, RitzOrder};
use crate::nearest;
use crate::operator::Mass;

/// The scales of a problem, computed once per solve.
#[derive(Debug, Clone, Copy)]
pub(super) struct Scale {
    /// `tr B / tr M`.
    pub(super) ratio: f64,
    /// `‖B‖₁`.
    pub(super) b_norm: f64,
}

/// An interior shift nearer an eigenvalue than this many mean eigenvalue spacings is moved
/// (see `EigenSolver::off_eigenvalues`).
pub(super) const MIN_GAP: f64 = 0.25;

/// At most this many moves of an interior shift (each one probe and one factorisation).
pub(super) const MAX_MOVES: usize = 3;

/// At most this many trial factorisations place an interior shift. On a mesh the Weyl guess
/// (or the last accepted shift) lands in one or two; a spectrum far from linear in j (offset
/// from zero, then clustered) needs the bracket's interpolation: 7 of the first 3000 random
/// SPD problems of `tests/eigs.rs` took 7 to 9 (measured; none more), and with six they fell back.
pub(super) const MAX_PROBES: usize = 12;

/// Below this many wanted pairs, [`Target::Smallest`] keeps its shift below the spectrum: the
/// interior shift's inertia checks cost more factorisations than its fewer solves save.
pub(super) const INTERIOR_MIN_K: usize = 24;

/// The interior run's check: exactly `below` (the inertia of `B − σM`) of its values lie below
/// σ, and every relative residual is within `tol` (an unstable LDLᵀ, which does not pivot,
/// shows as residuals beyond what the tolerance allows).
pub(super) fn interior_check(
    run: &Run,
    below: usize,
    b_norm: f64,
    tol: f64,
) -> Result<(), EigsError> {
    let sigma = run.sigma;
    let found = run.values.iter().filter(|&&v| v < sigma).count();
    let accurate = max_relative_residual(&run.residuals, run.vectors.as_ref(), b_norm) <= tol;
    if found == below && accurate {
        return Ok(());
    }
    Err(EigsError::InvalidOption(format!(
        "interior shift {sigma}: {found} of the {below} eigenvalues below it found (accurate: \
         {accurate})"
    )))
}

impl EigenSolver {
    /// The k smallest by shift-invert about an interior σ near λ_{k/2}: the wanted pairs then
    /// sit at both ends of the spectrum of `(B − σM)⁻¹M`, where their relative gaps are about
    /// twice those seen from a σ below the spectrum (measured at K = 200 on FAUST_r's 5K
    /// vertices, with the start block of `lanczos`: 426 solves against 642). σ comes from a Weyl estimate (λ_j grows linearly in
    /// j on a surface), corrected by the inertia of `B − σM` (the exact count of eigenvalues
    /// below σ) until that count lies in [0.45k, 0.65k] (at most [`MAX_PROBES`] trial factorisations).
    /// Eigenvalues below σ the run did not find (its lowest) are completed from a shift below
    /// the spectrum ([`EigenSolver::complete_below`]). The result is checked
    /// ([`interior_check`]): every one of those eigenvalues must be among the k returned, and
    /// every residual within max(10·tol, 10⁻⁹)·‖B‖; otherwise the caller falls back to the
    /// shift below the spectrum.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn interior(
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
        for _ in 0..MAX_PROBES {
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
        let found = run.values.iter().filter(|&&v| v < sigma).count();
        if found < below {
            run = self.complete_below(b, mass, run, sigma0, below - found, p, par)?;
        }
        let tol = (10.0 * self.cfg.tol).max(1e-9);
        if let Err(e) = interior_check(&run, below, scale.b_norm, tol) {
            return Err(Partial::failed(n, sigma, e));
        }
        self.sigma_hint = Some(sigma);
        Ok(run)
    }

    /// The interior run completed with the `missing` eigenvalues below σ it did not find. They
    /// are its lowest: λ far below σ is μ = 1/(λ − σ) near zero, next to the unwanted λ > λ_k,
    /// and the subspace iteration of the start block damps it. That happens when the spectrum's
    /// low end lies much farther below σ than λ_k above it (a spectrum offset from zero, or an
    /// isolated λ₀: 13 of the first 3000 random SPD problems of `tests/eigs.rs`; never seen on
    /// a mesh, whose λ_j grow linearly from 0). The lowest `missing + p` pairs, from the shift
    /// `sigma0` below the spectrum where they are the extreme ones, are M-orthogonalised
    /// against the run's vectors (twice); those that keep at least half their norm are new
    /// (eigenvectors of other eigenvalues are M-orthogonal; a repeat of a found pair keeps
    /// only its error), then made M-orthonormal among themselves. The union, as Rayleigh
    /// quotients, ascending, is cut to the k smallest.
    /// The caller's inertia check then decides as before.
    #[allow(clippy::too_many_arguments)]
    fn complete_below(
        &mut self,
        b: SparseColMatRef<'_, usize, f64>,
        mass: &Mass<'_>,
        run: Run,
        sigma0: f64,
        missing: usize,
        p: usize,
        par: Par,
    ) -> Result<Run, Box<Partial>> {
        let (n, k) = (run.vectors.nrows(), run.values.len());
        let q = missing + p;
        let basis = (2 * q).max(q + 4 * p);
        if basis + 2 * p > n {
            return Ok(run);
        }
        let low = self.krylov(b, mass, sigma0, true, q, p, basis, par)?;
        let mut x = low.vectors;
        for _ in 0..2 {
            block_orthogonalise_once(run.vectors.as_ref(), &mut x, mass, par);
        }
        // Kept: the columns with at least half their M-norm left (the Gram's diagonal), made
        // M-orthonormal among themselves (they were before the projection, which moved them by
        // the error of a repeat at most).
        let gram = mass_gram(x.as_ref(), mass, par);
        let new: Vec<usize> = (0..x.ncols()).filter(|&j| gram[(j, j)] >= 0.25).collect();
        if new.is_empty() {
            return Ok(run);
        }
        let kept = Mat::<f64>::from_fn(n, new.len(), |i, c| x[(i, new[c])]);
        let kept_gram = Mat::<f64>::from_fn(new.len(), new.len(), |i, j| gram[(new[i], new[j])]);
        let Some(fresh) = m_orthonormalised(kept.as_ref(), &kept_gram, par) else {
            return Ok(run);
        };
        let total = k + new.len();
        let mut phi = Mat::<f64>::zeros(n, total);
        phi.as_mut()
            .subcols_mut(0, k)
            .copy_from(run.vectors.as_ref());
        phi.as_mut()
            .subcols_mut(k, new.len())
            .copy_from(fresh.as_ref());
        let (values, res) = rayleigh_pairs(b, mass, phi.as_ref(), par);
        let (mut values, vectors, mut residuals) = sorted(values, phi, res);
        values.truncate(k);
        residuals.truncate(k);
        Ok(Run {
            values,
            vectors: vectors.subcols(0, k).to_owned(),
            residuals,
            restarts: run.restarts + low.restarts,
            applications: run.applications + low.applications,
            sigma: run.sigma,
            refined: run.refined || low.refined,
            polish_steps: 0,
            repaired: 0,
        })
    }

    /// An interior shift `factor.sigma()` nearer an eigenvalue than [`MIN_GAP`] mean spacings
    /// (estimated from the inertia: σ / #below) moved into a gap between the neighbours a
    /// probe finds. Near an eigenvalue the unpivoted LDLᵀ of `B − σM` grows: measured at
    /// K = 200 on FAUST_r's 5K vertices, a shift 0.007 spacings from λ₁₁₅ solved with a
    /// backward error of 1.5e-14 (2.2e-15 at 0.75 spacings) and left a largest residual of
    /// 6.5e-13, 2.2e-13 once moved (2.9e-13 for the usual shift). Returns the new factor and
    /// its count below σ (`None`: the shift stays) and the number of probes made.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn off_eigenvalues(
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
}
