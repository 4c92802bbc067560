//! The metrics on hand-built cases with known answers: a 4-vertex path matched with known
//! errors, ranks and descriptor distances.

use asmw_eval::metrics::evaluate;
use asmw_eval::PairErrors;

/// A path of 4 vertices at x = 0, 1, 2, 3 (scale 20: errors are distances / 20), the truth
/// v → v, its mirror v → 3 − v, and the prediction [0, 2, 2, 0].
fn path_pair() -> PairErrors {
    let truth = [0.0f64, 1.0, 2.0, 3.0];
    let predicted = [0.0f64, 2.0, 2.0, 0.0];
    let scale = 20.0;
    PairErrors {
        direct: (0..4)
            .map(|v| (predicted[v] - truth[v]).abs() / scale)
            .collect(),
        symmetric: Some(
            (0..4)
                .map(|v| (predicted[v] - (3.0 - truth[v])).abs() / scale)
                .collect(),
        ),
        ranks: vec![1, 3, 3, 10],
        positive_distances: vec![0.1, 0.2],
        negative_distances: vec![0.16, 0.3],
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

#[test]
fn mean_symmetry_tolerant_error_and_flip_rate() {
    let e = evaluate(&[path_pair()]);
    assert_eq!((e.pairs, e.matches), (1, 4));
    // direct [0, 1, 0, 3] / 20, symmetric [3, 0, 1, 0] / 20.
    assert!(close(e.mean_geodesic_error, 4.0 / 20.0 / 4.0));
    assert!(close(e.sym_tolerant_error, 0.0));
    // Vertices 1 and 3 are strictly nearer the mirror; vertex 0 (3 vs 0) and 2 are not.
    assert!(close(e.flip_rate, 0.5));
    // A tie is not a flip.
    let tie = PairErrors {
        direct: vec![0.1],
        symmetric: Some(vec![0.1]),
        ..Default::default()
    };
    assert!(close(evaluate(&[tie]).flip_rate, 0.0));
    // Without symmetric ground truth the tolerant error is the direct one.
    let plain = PairErrors {
        symmetric: None,
        ..path_pair()
    };
    let e = evaluate(&[plain]);
    assert!(close(e.sym_tolerant_error, e.mean_geodesic_error) && e.flip_rate == 0.0);
}

#[test]
fn cqc_counts_errors_up_to_each_threshold() {
    let e = evaluate(&[path_pair()]);
    assert_eq!(e.cqc.len(), 51);
    let at = |eps: f64| {
        e.cqc
            .iter()
            .find(|(x, _)| close(*x, eps))
            .map(|&(_, y)| y)
            .unwrap()
    };
    // errors 0, 0.05, 0, 0.15
    assert!(close(at(0.0), 0.5));
    assert!(close(at(0.045), 0.5));
    assert!(close(at(0.05), 0.75));
    assert!(close(at(0.145), 0.75));
    assert!(close(at(0.15), 1.0));
    assert!(close(at(0.25), 1.0));
    assert!(e.cqc.windows(2).all(|w| w[0].1 <= w[1].1));
}

#[test]
fn cmc_is_the_fraction_of_true_targets_within_each_rank() {
    let e = evaluate(&[path_pair()]);
    assert_eq!(e.cmc.len(), 100);
    let at = |r: usize| e.cmc[r - 1].1;
    assert_eq!(e.cmc[0].0, 1);
    assert!(close(at(1), 0.25));
    assert!(close(at(2), 0.25));
    assert!(close(at(3), 0.75));
    assert!(close(at(9), 0.75));
    assert!(close(at(10), 1.0));
    assert!(close(at(100), 1.0));
}

#[test]
fn roc_runs_from_the_smallest_to_the_largest_distance() {
    let e = evaluate(&[path_pair()]);
    assert_eq!(e.roc.len(), 101);
    // Thresholds 0.1 + 0.2 i / 100: positives 0.1, 0.2; negatives 0.16, 0.3.
    assert_eq!(e.roc[0], (0.0, 0.5));
    assert_eq!(e.roc[20], (0.0, 0.5)); // 0.14
    assert_eq!(e.roc[40], (0.5, 0.5)); // 0.18
    assert_eq!(e.roc[60], (0.5, 1.0)); // 0.22
    assert_eq!(e.roc[100], (1.0, 1.0));
    assert!(e
        .roc
        .windows(2)
        .all(|w| w[0].0 <= w[1].0 && w[0].1 <= w[1].1));
    // No negatives, no curve.
    let none = PairErrors {
        negative_distances: vec![],
        ..path_pair()
    };
    assert!(evaluate(&[none]).roc.is_empty());
}

#[test]
fn pairs_are_pooled_by_match_not_averaged_by_pair() {
    // One pair with 4 matches (mean 0.05) and one with a single match of error 0.25: the pooled
    // mean is (0.2 + 0.25) / 5 = 0.09, not the mean of the pair means (0.15).
    let one = PairErrors {
        direct: vec![0.25],
        symmetric: Some(vec![0.0]),
        ranks: vec![100],
        ..Default::default()
    };
    let e = evaluate(&[path_pair(), one]);
    assert_eq!((e.pairs, e.matches), (2, 5));
    assert!(close(e.mean_geodesic_error, 0.09));
    assert!(close(e.flip_rate, 3.0 / 5.0));
    assert!(close(e.cmc[99].1, 1.0) && close(e.cmc[9].1, 0.8));
}
