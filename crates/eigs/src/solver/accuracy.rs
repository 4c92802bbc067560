//! The accuracy steps after a converged run: whether the solves are refined, the polish
//! (Rayleigh–Ritz steps of the pencil itself, repeated while an outlier is damped) and the
//! repair of the pairs that still stand out.

use faer::sparse::SparseColMatRef;
use faer::{Mat, MatRef, Par};

use super::config::RefineSolves;
use super::pairs::{
    mass_norm, max_relative_residual, one_norm, rayleigh_pairs, relative_residuals, sorted,
};
use super::{EigenSolver, Run};
use crate::operator::Mass;
use crate::polish::polish;
use crate::repair::repair;

/// At most this many polish steps (see [`EigenSolver::polished`]).
pub(super) const MAX_POLISH_STEPS: usize = 3;

/// A polish step is repeated while the largest relative residual exceeds this many times the
/// median (outliers that the step is still damping: it halved the largest) — measured at K = 200
/// on FAUST_r's 80K vertices, refined solves at tol 1e-14: 1.3e-14 → 1.4e-15 (median 9e-17)
/// → 7e-16. At 5K one step leaves 1.2e-15 with the median at 3e-16, and stops.
pub(super) const POLISH_OUTLIER: f64 = 8.0;

/// Whether the solves after the start block are refined, the start block's solves having
/// shown the backward error `measured`.
pub(super) fn refines(mode: RefineSolves, measured: f64, tol: f64) -> bool {
    match mode {
        RefineSolves::Auto => measured > tol,
        RefineSolves::Always => true,
        RefineSolves::Never => false,
    }
}

/// Replaces the run's pairs by those of `better` (n × k, column-major: Rayleigh quotients,
/// sorted ascending) if that lowers the largest relative residual. Returns the largest before,
/// the largest and the median after, or `None` (and the run unchanged).
pub(super) fn adopt_if_better(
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
pub(super) fn polish_again(before: f64, largest: f64, median: f64) -> bool {
    largest < 0.5 * before && largest > POLISH_OUTLIER * median
}

/// After the polish, pairs whose relative residual exceeds this many times the median are
/// repaired (see `EigenSolver::repaired`). Measured at K = 200 on FAUST_r's 5K vertices, with
/// a start shift 5 % below the usual one: 4 pairs, 5.8e-15 → 9e-16 (median 2e-16). The usual
/// run ends at 1.2e-15 with a median of 3.2e-16 (3.9×) and is left alone.
pub(super) const REPAIR_OUTLIER: f64 = 6.0;

/// Nor are pairs whose relative residual is already below this (about 4.5ε, scipy's level):
/// at 80K vertices the polish leaves 7e-16, and repairing one pair to 4.4e-16 cost 1.4 s (15 %).
pub(super) const REPAIR_FLOOR: f64 = 1e-15;

/// At most this many pairs are repaired (the worst).
pub(super) const MAX_REPAIRED: usize = 16;

impl EigenSolver {
    /// [`EigsConfig::polish`] of a finished run, with an LLᵀ at `sigma` (below the spectrum:
    /// the Cholesky solves are backward stable to ~ε, the interior LDLᵀ's measured ~30ε, and
    /// the polish cannot remove more than its solves leave). The run comes back unchanged when
    /// the factorisation or the polish fails, or when it would not lower the largest residual.
    pub(super) fn polished(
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
    pub(super) fn repaired(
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
}
