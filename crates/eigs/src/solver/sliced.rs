//! Spectrum slicing for the k smallest (`EigsConfig::slices`): one slice below the spectrum,
//! then slices about interior shifts, each owning the eigenvalues between two gaps.

use faer::sparse::SparseColMatRef;
use faer::{Mat, Par};

use super::pairs::{m_orthonormalised, mass_gram, rayleigh_pairs, sorted};
use super::{EigenSolver, Partial, Run};
use crate::operator::Mass;

/// Index `c` in `from..=to` maximising `v[c + 1] − v[c]`.
pub(super) fn widest_gap(v: &[f64], from: usize, to: usize) -> usize {
    let to = to.min(v.len().saturating_sub(2));
    let from = from.min(to);
    (from..=to)
        .max_by(|&a, &b| (v[a + 1] - v[a]).total_cmp(&(v[b + 1] - v[b])))
        .unwrap_or(from)
}

pub(super) fn columns(n: usize, cols: &[Vec<f64>]) -> Mat<f64> {
    Mat::<f64>::from_fn(n, cols.len(), |i, j| cols[j][i])
}

impl EigenSolver {
    /// Spectrum slicing for the k smallest: slice 0 about `sigma0` (below the spectrum), then
    /// slices about interior shifts, each owning the eigenvalues of an interval whose ends lie
    /// in gaps of the computed spectrum, well inside the range the slice's Lanczos covers.
    /// The union is made exactly M-orthonormal (Cholesky of its Gram matrix) and the values
    /// recomputed as Rayleigh quotients.
    pub(super) fn sliced(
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
        let gram = mass_gram(phi.as_ref(), mass, par);
        if let Some(q) = m_orthonormalised(phi.as_ref(), &gram, par) {
            phi = q;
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
}
