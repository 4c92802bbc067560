//! Correspondence metrics (spec §7): mean geodesic error (asymmetric protocol), the
//! symmetry-tolerant error, the flip rate, CMC, CQC and ROC curves.

/// The per-landmark results of one matched pair.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PairErrors {
    /// Geodesic distance (normalised by √area of the target) from each prediction to the true
    /// target vertex.
    pub direct: Vec<f64>,
    /// The same to the symmetric counterpart of the true target, where the dataset has one.
    pub symmetric: Option<Vec<f64>>,
    /// Rank of the true target among all target vertices by descriptor distance (1 = nearest).
    pub ranks: Vec<usize>,
    /// Descriptor distances of the ground-truth pairs.
    pub positive_distances: Vec<f64>,
    /// Descriptor distances of sampled non-corresponding pairs.
    pub negative_distances: Vec<f64>,
}

impl PairErrors {
    /// Matches strictly nearer the symmetric ground truth than the direct one (the flip rate's
    /// numerator), where the dataset has a symmetric ground truth.
    pub fn flips(&self) -> Option<usize> {
        self.symmetric
            .as_ref()
            .map(|s| self.direct.iter().zip(s).filter(|(d, s)| s < d).count())
    }
}

/// Aggregated metrics over pairs.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Evaluation {
    /// Pairs evaluated.
    pub pairs: usize,
    /// Landmark matches evaluated.
    pub matches: usize,
    /// Mean geodesic error against the direct ground truth (the paper's asymmetric protocol).
    pub mean_geodesic_error: f64,
    /// Mean of `min(direct, symmetric)`.
    pub sym_tolerant_error: f64,
    /// Fraction of matches strictly nearer the symmetric ground truth than the direct one.
    pub flip_rate: f64,
    /// `(r, fraction with rank ≤ r)` for r = 1..=100.
    pub cmc: Vec<(usize, f64)>,
    /// `(ε, fraction with error ≤ ε)` for ε in [0, 0.25].
    pub cqc: Vec<(f64, f64)>,
    /// `(false positive rate, true positive rate)` over descriptor-distance thresholds.
    pub roc: Vec<(f64, f64)>,
}

/// Aggregates the pairs' errors.
///
/// ```
/// use asmw_eval::{metrics::evaluate, PairErrors};
/// let p = PairErrors { direct: vec![0.0, 0.2], symmetric: Some(vec![0.1, 0.1]), ranks: vec![1, 3],
///                      positive_distances: vec![0.1, 0.2], negative_distances: vec![0.5, 0.6] };
/// let e = evaluate(&[p]);
/// assert!((e.mean_geodesic_error - 0.1).abs() < 1e-12 && (e.flip_rate - 0.5).abs() < 1e-12);
/// ```
pub fn evaluate(pairs: &[PairErrors]) -> Evaluation {
    let direct: Vec<f64> = pairs
        .iter()
        .flat_map(|p| p.direct.iter().copied())
        .collect();
    let m = direct.len().max(1) as f64;
    let mut tolerant = Vec::with_capacity(direct.len());
    let mut flips = 0usize;
    for p in pairs {
        match &p.symmetric {
            Some(s) => {
                tolerant.extend(p.direct.iter().zip(s).map(|(d, s)| d.min(*s)));
                flips += p.flips().unwrap_or(0);
            }
            None => tolerant.extend(p.direct.iter().copied()),
        }
    }
    let ranks: Vec<usize> = pairs.iter().flat_map(|p| p.ranks.iter().copied()).collect();
    let cmc = (1..=100)
        .map(|r| {
            (
                r,
                ranks.iter().filter(|&&x| x <= r).count() as f64 / ranks.len().max(1) as f64,
            )
        })
        .collect();
    let cqc = (0..=50)
        .map(|i| {
            let eps = 0.25 * i as f64 / 50.0;
            (eps, direct.iter().filter(|&&d| d <= eps).count() as f64 / m)
        })
        .collect();
    let pos: Vec<f64> = pairs
        .iter()
        .flat_map(|p| p.positive_distances.iter().copied())
        .collect();
    let neg: Vec<f64> = pairs
        .iter()
        .flat_map(|p| p.negative_distances.iter().copied())
        .collect();
    Evaluation {
        pairs: pairs.len(),
        matches: direct.len(),
        mean_geodesic_error: direct.iter().sum::<f64>() / m,
        sym_tolerant_error: tolerant.iter().sum::<f64>() / m,
        flip_rate: flips as f64 / m,
        cmc,
        cqc,
        roc: roc(&pos, &neg),
    }
}

/// ROC points over 101 thresholds spanning the pooled distances.
fn roc(pos: &[f64], neg: &[f64]) -> Vec<(f64, f64)> {
    if pos.is_empty() || neg.is_empty() {
        return vec![];
    }
    let lo = pos.iter().chain(neg).cloned().fold(f64::INFINITY, f64::min);
    let hi = pos
        .iter()
        .chain(neg)
        .cloned()
        .fold(f64::NEG_INFINITY, f64::max);
    (0..=100)
        .map(|i| {
            let th = lo + (hi - lo) * i as f64 / 100.0;
            let tpr = pos.iter().filter(|&&d| d <= th).count() as f64 / pos.len() as f64;
            let fpr = neg.iter().filter(|&&d| d <= th).count() as f64 / neg.len() as f64;
            (fpr, tpr)
        })
        .collect()
}
