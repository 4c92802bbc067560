//! Heat kernel signature (Sun et al. 2009) and wave kernel signature (Aubry et al. 2011) on a
//! spectrum.

use asmw_wavelet::Spectrum;
use faer::Mat;

/// First eigenvalue counted as non-zero: above this fraction of λ_max.
const ZERO: f64 = 1e-8;

/// Column `c` of `out` ← `Σ_k w_k Φ_k(i)² / scale`.
fn weighted_squares(spectrum: &Spectrum, w: &[f64], scale: f64, out: &mut Mat<f64>, c: usize) {
    let phi = spectrum.vectors();
    let col = out.col_as_slice_mut(c);
    for (k, &wk) in w.iter().enumerate() {
        if wk == 0.0 {
            continue;
        }
        for (o, p) in col.iter_mut().zip(phi.col_as_slice(k)) {
            *o += wk * p * p;
        }
    }
    if scale > 0.0 {
        col.iter_mut().for_each(|o| *o /= scale);
    }
}

fn first_nonzero(values: &[f64]) -> Option<usize> {
    let top = values.last().copied().unwrap_or(0.0);
    values.iter().position(|&l| l > ZERO * top)
}

/// HKS at `count` times log-spaced in `[4 ln 10 / λ_max, 4 ln 10 / λ_1]` (λ_1 the first non-zero
/// eigenvalue), each divided by the heat trace `Σ_k e^{−tλ_k}`: `n × count`.
pub fn hks(spectrum: &Spectrum, count: usize) -> Mat<f64> {
    let v = spectrum.values();
    let n = spectrum.vertex_count();
    let mut out = Mat::<f64>::zeros(n, count);
    let (Some(first), Some(&top)) = (first_nonzero(v), v.last()) else {
        return out;
    };
    let (tmin, tmax) = (4.0 * 10f64.ln() / top, 4.0 * 10f64.ln() / v[first]);
    let phi = spectrum.vectors();
    for c in 0..count {
        let s = if count == 1 {
            0.0
        } else {
            c as f64 / (count - 1) as f64
        };
        let t = (tmin.ln() + s * (tmax.ln() - tmin.ln())).exp();
        let w: Vec<f64> = v.iter().map(|&l| (-t * l).exp()).collect();
        let trace: f64 = w.iter().sum();
        for (k, &wk) in w.iter().enumerate() {
            let col = phi.col_as_slice(k);
            for i in 0..n {
                out[(i, c)] += wk * col[i] * col[i];
            }
        }
        for i in 0..n {
            out[(i, c)] /= trace;
        }
    }
    out
}

/// WKS at `count` log-energies evenly spread over `[log λ_1, log λ_max]` shrunk by 2σ at both
/// ends, with `σ = 7 (e_max − e_min) / count` (the usual variance rule), each normalised by
/// `Σ_k` of its weights: `n × count`.
pub fn wks(spectrum: &Spectrum, count: usize) -> Mat<f64> {
    let v = spectrum.values();
    let n = spectrum.vertex_count();
    let mut out = Mat::<f64>::zeros(n, count);
    let (Some(first), Some(&top)) = (first_nonzero(v), v.last()) else {
        return out;
    };
    let (mut emin, mut emax) = (v[first].ln(), top.ln());
    let sigma = 7.0 * (emax - emin) / count as f64;
    emin += 2.0 * sigma;
    emax -= 2.0 * sigma;
    for c in 0..count {
        let s = if count == 1 {
            0.5
        } else {
            c as f64 / (count - 1) as f64
        };
        let e = emin + s * (emax - emin);
        let w: Vec<f64> = v
            .iter()
            .enumerate()
            .map(|(k, &l)| {
                if k < first {
                    0.0
                } else {
                    (-(e - l.ln()).powi(2) / (2.0 * sigma * sigma)).exp()
                }
            })
            .collect();
        let total: f64 = w.iter().sum();
        weighted_squares(spectrum, &w, total, &mut out, c);
    }
    out
}
