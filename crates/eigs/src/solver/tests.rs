//! Unit tests of the driver, its interior shift and its accuracy rules.

use super::accuracy::polish_again;
use super::*;
use crate::nearest;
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

/// The refinement rule and the polish's repetition rule, on the residuals measured at 5K and 80K.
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

/// The trace ratio reads a sparse M's diagonal from its entries (no dense copy): it equals
/// the diagonal mass's.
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

/// The interior shift on the path graph gives the analytic spectrum at every tolerance; a run
/// whose ranking drops the three smallest (a lower bound placed above them) is completed from
/// below to the same spectrum; and the inertia check refuses a run missing an eigenvalue below
/// σ or one with a residual past the tolerance.
#[test]
fn interior_shift_completes_or_rejects_a_run_that_misses_eigenvalues() {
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
    let done = solver
        .interior(b.as_ref(), &Mass::Identity, scale, floor, k, p, m, Par::Seq)
        .unwrap_or_else(|e| panic!("{:?}", e.error));
    assert_eq!(good_below(&done), good_below(&good));
    for (got, want) in done.values.iter().zip(&exact) {
        assert!((got - want).abs() <= 1e-10, "completed: {got} vs {want}");
    }
    let below = good_below(&good);
    let tol = 1e-9;
    assert!(interior::interior_check(&good, below, scale.b_norm, tol).is_ok());
    let mut short = Run {
        values: good.values[1..].to_vec(),
        vectors: good.vectors.subcols(1, k - 1).to_owned(),
        residuals: good.residuals[1..].to_vec(),
        ..good
    };
    match interior::interior_check(&short, below, scale.b_norm, tol) {
        Err(EigsError::InvalidOption(msg)) => {
            assert!(
                msg.contains(&format!("{} of the {below}", below - 1)),
                "{msg}"
            )
        }
        other => panic!("a run missing λ₀ passed the check: {other:?}"),
    }
    short.values.insert(0, exact[0]);
    short.residuals.insert(0, 0.0);
    short.vectors = done.vectors.clone();
    short.residuals[5] = 1e-6 * scale.b_norm;
    match interior::interior_check(&short, below, scale.b_norm, tol) {
        Err(EigsError::InvalidOption(msg)) => assert!(msg.contains("accurate: false"), "{msg}"),
        other => panic!("a residual of 1e-6 passed the check: {other:?}"),
    }
}
