//! The eigensolver against the dense solver, analytic spectra and its own contracts.
#![allow(clippy::needless_range_loop)]

use std::f64::consts::PI;

use asmw_eigs::{
    dense_generalized, shifted, solve, EigenPairs, EigenSolver, EigsConfig, EigsError,
    FactorLayout, LinearOperator, Mass, RefineSolves, ShiftInvert, SymbolicShiftInvert, Target,
};
use asmw_mesh::{primitives, CurvatureFrames, CurvatureOptions, TriMesh, VertexAreas};
use asmw_operator::{Albo, AlboAssembler, MassMatrix};
use faer::sparse::{SparseColMat, Triplet};
use faer::{Mat, Par};
use proptest::prelude::*;

struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A random sparse SPD matrix: a random sparse symmetric part plus a dominant diagonal.
fn random_spd(n: usize, seed: u64) -> SparseColMat<usize, f64> {
    let mut r = Lcg(seed);
    let mut t = Vec::new();
    let mut diag = vec![0.0; n];
    for i in 0..n {
        for _ in 0..3 {
            let j = (r.next() * n as f64) as usize % n;
            if j != i {
                let v = r.next() - 0.5;
                t.push(Triplet::new(i, j, v));
                t.push(Triplet::new(j, i, v));
                diag[i] += v.abs();
                diag[j] += v.abs();
            }
        }
    }
    for i in 0..n {
        t.push(Triplet::new(i, i, diag[i] + 0.1 + 5.0 * r.next()));
    }
    SparseColMat::try_new_from_triplets(n, n, &t).unwrap()
}

/// `B − c·M` for the c that puts the smallest eigenvalue at a twentieth of the spread of the
/// k smallest: a spectrum that starts near zero, as a surface's does (the interior shift's
/// Weyl estimate assumes it; `random_spd`'s start far from zero).
fn from_zero(
    b: faer::sparse::SparseColMatRef<'_, usize, f64>,
    m: &[f64],
    k: usize,
) -> SparseColMat<usize, f64> {
    let (all, _) = dense_generalized(b, &Mass::Diagonal(m), Par::Seq).unwrap();
    let c = all[0] - 0.05 * (all[k - 1] - all[0]);
    let mut t = Vec::new();
    for j in 0..b.ncols() {
        for (i, v) in b.row_idx_of_col(j).zip(b.val_of_col(j)) {
            t.push(Triplet::new(i, j, if i == j { v - c * m[i] } else { *v }));
        }
    }
    SparseColMat::try_new_from_triplets(b.nrows(), b.ncols(), &t).unwrap()
}

fn laplacian(mesh: &TriMesh) -> (asmw_operator::Stiffness, MassMatrix) {
    let fr = CurvatureFrames::compute(mesh, &CurvatureOptions::default());
    let b = AlboAssembler::new(mesh, &fr)
        .unwrap()
        .stiffness(&Albo::isotropic());
    (b, MassMatrix::new(mesh, VertexAreas::MixedVoronoi))
}

fn krylov(k: usize, target: Target) -> EigsConfig {
    EigsConfig {
        k,
        target,
        dense_below: 0,
        ..Default::default()
    }
}

/// ‖ΦᵀMΦ − I‖_max and the largest ‖Bφ − λMφ‖ / (‖B‖ ‖φ‖) with ‖B‖ ≥ max |b_ii| (a lower
/// bound of the 2-norm, so the check is at least as strict as asked).
fn contracts(
    b: faer::sparse::SparseColMatRef<'_, usize, f64>,
    mass: &Mass<'_>,
    pairs: &EigenPairs,
) -> (f64, f64) {
    let (n, k) = (pairs.vectors.nrows(), pairs.len());
    let mut mphi = Mat::<f64>::zeros(n, k);
    mass.apply(pairs.vectors.as_ref(), mphi.as_mut(), Par::Seq);
    let g = pairs.vectors.as_ref().transpose() * mphi.as_ref();
    let mut orth: f64 = 0.0;
    for i in 0..k {
        for j in 0..k {
            orth = orth.max((g[(i, j)] - if i == j { 1.0 } else { 0.0 }).abs());
        }
    }
    let dense_diag = (0..n)
        .map(|i| b.get(i, i).copied().unwrap_or(0.0).abs())
        .fold(0.0, f64::max);
    let bphi = b * pairs.vectors.as_ref();
    let mut worst: f64 = 0.0;
    for j in 0..k {
        let mut r2 = 0.0;
        let mut p2 = 0.0;
        for i in 0..n {
            r2 += (bphi[(i, j)] - pairs.values[j] * mphi[(i, j)]).powi(2);
            p2 += pairs.vectors[(i, j)].powi(2);
        }
        worst = worst.max(r2.sqrt() / (dense_diag * p2.sqrt()));
        // The reported residual is the residual of the returned vector: equal to a few percent
        // of itself, or to the rounding floor of the recomputation (‖B‖ ‖φ‖ ε · 100).
        let floor = 100.0 * f64::EPSILON * dense_diag * p2.sqrt();
        assert!(
            (r2.sqrt() - pairs.residuals[j]).abs() <= 0.05 * pairs.residuals[j] + floor,
            "pair {j}: recomputed {:.3e}, reported {:.3e}",
            r2.sqrt(),
            pairs.residuals[j]
        );
    }
    (orth, worst)
}

/// The pairs against the dense solver: values to 1e-9 relative, vectors up to sign or, in a
/// cluster, up to its span (the projection onto the dense cluster space has norm 1). Returns
/// the dense eigenvalues, or what differs.
fn matches_dense(
    b: faer::sparse::SparseColMatRef<'_, usize, f64>,
    mass: &Mass<'_>,
    pairs: &EigenPairs,
) -> Result<Vec<f64>, String> {
    let (n, k) = (b.nrows(), pairs.len());
    let (all, phi) = dense_generalized(b, mass, Par::Seq).unwrap();
    let mut mv = Mat::<f64>::zeros(n, k);
    mass.apply(pairs.vectors.as_ref(), mv.as_mut(), Par::Seq);
    for i in 0..k {
        if (pairs.values[i] - all[i]).abs() > 1e-9 * all[i].abs() {
            return Err(format!("value {i}: {} vs {}", pairs.values[i], all[i]));
        }
        let cluster = (0..n).filter(|&j| (all[j] - all[i]).abs() <= 1e-6 * all[i].abs());
        let proj2: f64 = cluster
            .map(|j| {
                (0..n)
                    .map(|r| phi[(r, j)] * mv[(r, i)])
                    .sum::<f64>()
                    .powi(2)
            })
            .sum();
        if (proj2 - 1.0).abs() >= 1e-8 {
            return Err(format!("vector {i} projects {proj2}"));
        }
    }
    Ok(all)
}

/// The polish of the same solve keeps every value of `pairs`, does not raise the largest
/// residual, and keeps the vectors M-orthonormal.
fn polish_keeps(
    b: faer::sparse::SparseColMatRef<'_, usize, f64>,
    mass: Mass<'_>,
    k: usize,
    pairs: &EigenPairs,
) -> Result<(), TestCaseError> {
    let cfg = EigsConfig {
        polish: true,
        ..krylov(k, Target::Smallest)
    };
    let polished = solve(b, mass, &cfg).unwrap();
    for i in 0..k {
        let (got, want) = (polished.values[i], pairs.values[i]);
        prop_assert!(
            (got - want).abs() <= 1e-9 * want.abs().max(1e-3),
            "{i}: {got} vs {want}"
        );
    }
    let (after, before) = (
        polished.max_relative_residual(),
        pairs.max_relative_residual(),
    );
    prop_assert!(
        after <= before,
        "polish raised the residual: {after} > {before}"
    );
    let (orth, _) = contracts(b, &mass, &polished);
    prop_assert!(orth <= 1e-10, "orth {orth}");
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(8))]

    #[test]
    fn matches_the_dense_solver_on_random_spd(seed in any::<u64>(), n in 200usize..500, k in 5usize..30, diag_mass in any::<bool>()) {
        let b = random_spd(n, seed);
        let mut r = Lcg(seed ^ 7);
        let m: Vec<f64> = (0..n).map(|_| 0.5 + r.next()).collect();
        let mass = if diag_mass { Mass::Diagonal(&m) } else { Mass::Identity };
        let pairs = solve(b.as_ref(), mass, &krylov(k, Target::Smallest)).unwrap();
        let all = matches_dense(b.as_ref(), &mass, &pairs);
        prop_assert!(all.is_ok(), "{}", all.unwrap_err());
        let (orth, rel) = contracts(b.as_ref(), &mass, &pairs);
        prop_assert!(orth <= 1e-10 && rel <= 1e-8, "orth {} res {}", orth, rel);
        polish_keeps(b.as_ref(), mass, k, &pairs)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(6))]

    /// A basis barely larger than k forces many thick restarts, so most pairs are found by
    /// locking: the values, vectors and contracts must not change.
    #[test]
    fn many_restarts_with_locking_match_the_dense_solver(seed in any::<u64>(), n in 200usize..400, k in 10usize..40, p in 1usize..5) {
        let b = random_spd(n, seed);
        let mut r = Lcg(seed ^ 11);
        let m: Vec<f64> = (0..n).map(|_| 0.5 + r.next()).collect();
        let mass = Mass::Diagonal(&m);
        let cfg = EigsConfig { block_size: p, basis_size: Some(k + 4 * p + 6), ..krylov(k, Target::Smallest) };
        let pairs = solve(b.as_ref(), mass, &cfg).unwrap();
        prop_assert!(pairs.restarts >= 2, "only {} restarts", pairs.restarts);
        let (all, _) = dense_generalized(b.as_ref(), &mass, Par::Seq).unwrap();
        for i in 0..k {
            prop_assert!((pairs.values[i] - all[i]).abs() <= 1e-9 * all[i].abs(), "{}: {} vs {}", i, pairs.values[i], all[i]);
        }
        let (orth, rel) = contracts(b.as_ref(), &mass, &pairs);
        prop_assert!(orth <= 1e-10 && rel <= 1e-8, "orth {} res {}", orth, rel);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(6))]

    /// k ≥ 24 takes the interior shift (σ with about k/2 eigenvalues below it): the same
    /// values and vectors as the dense solver and as the shift below the spectrum.
    #[test]
    fn interior_shift_matches_the_dense_solver(seed in any::<u64>(), n in 300usize..600, k in 24usize..70) {
        let b = random_spd(n, seed);
        let mut r = Lcg(seed ^ 13);
        let m: Vec<f64> = (0..n).map(|_| 0.5 + r.next()).collect();
        let mass = Mass::Diagonal(&m);
        let pairs = solve(b.as_ref(), mass, &krylov(k, Target::Smallest)).unwrap();
        let below = solve(b.as_ref(), mass, &EigsConfig { interior_shift: false, ..krylov(k, Target::Smallest) }).unwrap();
        prop_assert!(pairs.sigma > pairs.values[k / 4] && pairs.sigma < pairs.values[3 * k / 4],
            "σ {} is not interior: {} .. {}", pairs.sigma, pairs.values[0], pairs.values[k - 1]);
        prop_assert!(below.sigma < pairs.values[0]);
        let all = matches_dense(b.as_ref(), &mass, &pairs);
        prop_assert!(all.is_ok(), "{}", all.clone().unwrap_err());
        let all = all.unwrap();
        for i in 0..k {
            prop_assert!((pairs.values[i] - below.values[i]).abs() <= 1e-9 * all[i].abs());
        }
        let (orth, rel) = contracts(b.as_ref(), &mass, &pairs);
        prop_assert!(orth <= 1e-10 && rel <= 1e-8, "orth {} res {}", orth, rel);
        polish_keeps(b.as_ref(), mass, k, &pairs)?;
    }
}

/// Problems where the interior shift needed more than six trial factorisations (the first) or
/// its run missed the lowest eigenvalue, far below σ (the second; completed from a shift below
/// the spectrum): both fell back to the shift below the spectrum before, and now keep σ inside.
#[test]
fn hard_interior_shifts_stay_interior_and_match_the_dense_solver() {
    for (seed, n, k) in [
        (14286622397609136421u64, 595, 27),
        (74227151866643088, 499, 46),
    ] {
        let b = random_spd(n, seed);
        let mut r = Lcg(seed ^ 13);
        let m: Vec<f64> = (0..n).map(|_| 0.5 + r.next()).collect();
        let mass = Mass::Diagonal(&m);
        let pairs = solve(b.as_ref(), mass, &krylov(k, Target::Smallest)).unwrap();
        assert!(
            pairs.sigma > pairs.values[k / 4] && pairs.sigma < pairs.values[3 * k / 4],
            "seed {seed}: σ {} outside {} .. {}",
            pairs.sigma,
            pairs.values[0],
            pairs.values[k - 1]
        );
        matches_dense(b.as_ref(), &mass, &pairs).unwrap();
        let (orth, rel) = contracts(b.as_ref(), &mass, &pairs);
        assert!(orth <= 1e-10 && rel <= 1e-8, "orth {orth} res {rel}");
    }
}

/// An isolated λ₀ near zero: the interior run stalls (a spurious Ritz value below the
/// unconverged λ₀ never converges and ranks first), gives up after `max_restarts`, and the
/// shift below the spectrum answers, with the dense solver's pairs. (Measured on 3000 such
/// problems: 18 stall; the problems `random_spd` makes, with λ₀ far from zero, never do.)
#[test]
fn a_stalled_interior_run_falls_back_to_the_dense_answer() {
    let (seed, n, k) = (982810623060473344u64, 472, 34);
    let mut r = Lcg(seed ^ 13);
    let m: Vec<f64> = (0..n).map(|_| 0.5 + r.next()).collect();
    let b = from_zero(random_spd(n, seed).as_ref(), &m, k);
    let mass = Mass::Diagonal(&m);
    let pairs = solve(b.as_ref(), mass, &krylov(k, Target::Smallest)).unwrap();
    assert!(pairs.sigma < pairs.values[0], "σ {}", pairs.sigma);
    matches_dense(b.as_ref(), &mass, &pairs).unwrap();
    let (orth, rel) = contracts(b.as_ref(), &mass, &pairs);
    assert!(orth <= 1e-10 && rel <= 1e-8, "orth {orth} res {rel}");
}

/// Locking with multiple eigenvalues: a tight basis on the icosphere locks some vectors of a
/// group while its other vectors are still active; every group must still be found whole.
#[test]
fn locking_keeps_every_vector_of_multiple_eigenvalues() {
    let mesh = primitives::icosphere(3, 1.0).unwrap();
    let (b, a) = laplacian(&mesh);
    let mass = Mass::Diagonal(a.diagonal());
    let k = 49;
    let cfg = EigsConfig {
        block_size: 3,
        basis_size: Some(61),
        ..krylov(k, Target::Smallest)
    };
    let pairs = solve(b.as_faer(), mass, &cfg).unwrap();
    assert!(pairs.restarts >= 2, "only {} restarts", pairs.restarts);
    let sizes: Vec<usize> = clusters(&pairs.values, 0.05)
        .iter()
        .map(|g| g.len())
        .collect();
    assert_eq!(sizes, vec![1, 3, 5, 7, 9, 11, 13], "{:?}", pairs.values);
    let (all, _) = dense_generalized(b.as_faer(), &mass, Par::Seq).unwrap();
    for i in 0..k {
        assert!(
            (pairs.values[i] - all[i]).abs() <= 1e-9 * all[i].abs().max(1.0),
            "{i}: {} vs {}",
            pairs.values[i],
            all[i]
        );
    }
    let (orth, rel) = contracts(b.as_faer(), &mass, &pairs);
    assert!(orth <= 1e-10 && rel <= 1e-8, "orth {orth} res {rel}");
}

/// The row-major solve equals faer's column-major one, for the Cholesky (simplicial at these
/// sizes) and the LDLᵀ (fallback) factors.
#[test]
fn row_major_solves_match_column_major_ones() {
    for (n, q, definite) in [(400usize, 16usize, true), (300, 3, true), (250, 5, false)] {
        let b = random_spd(n, n as u64);
        let sigma = if definite { -0.1 } else { 0.37 };
        let a = shifted(b.as_ref(), &Mass::Identity, sigma).unwrap();
        let sym = SymbolicShiftInvert::new(a.symbolic()).unwrap();
        let f = ShiftInvert::new(&sym, a.as_ref(), sigma, definite, Par::Seq).unwrap();
        let mut r = Lcg(q as u64);
        let mut cols = Mat::<f64>::from_fn(n, q, |_, _| r.next() - 0.5);
        let mut rows: Vec<f64> = (0..n * q).map(|k| cols[(k / q, k % q)]).collect();
        f.solve_in_place(cols.as_mut(), Par::Seq);
        f.solve_rows_in_place(&mut rows, q);
        let scale = cols.norm_max();
        for i in 0..n {
            for c in 0..q {
                assert!(
                    (rows[i * q + c] - cols[(i, c)]).abs() <= 1e-12 * scale,
                    "n {n} q {q}: ({i}, {c}) {} vs {}",
                    rows[i * q + c],
                    cols[(i, c)]
                );
            }
        }
    }
}

/// The row-major and block solves against faer's column-major one, for every factor layout:
/// random sparse matrices (wide supernodes at the top, through the dense path) and a torus
/// Laplacian (mostly narrow ones), block widths that hit each fixed-width kernel and the
/// wider-than-8 split.
#[test]
fn supernodal_row_solves_match_faer() {
    let (torus_b, torus_m) = laplacian(&primitives::torus(2.0, 0.6, 40, 20).unwrap());
    let torus_mass = Mass::Diagonal(torus_m.diagonal());
    let (r400, r90) = (random_spd(400, 5), random_spd(90, 6));
    // (B, M, σ, definite): LLᵀ below the spectrum, LDLᵀ inside it.
    let cases = [
        (r400.as_ref(), Mass::Identity, -0.1, true),
        (r90.as_ref(), Mass::Identity, -0.5, true),
        (torus_b.as_faer(), torus_mass, -1.0, true),
        (r400.as_ref(), Mass::Identity, 4.3, false),
        (torus_b.as_faer(), torus_mass, 7.7, false),
    ];
    for (b, mass, sigma, definite) in &cases {
        let n = b.nrows();
        let a = shifted(*b, mass, *sigma).unwrap();
        let below = if *definite {
            0
        } else {
            let (all, _) = dense_generalized(*b, mass, Par::Seq).unwrap();
            let below = all.iter().filter(|&&l| l < *sigma).count();
            assert!(
                below > 0 && below < n,
                "σ {sigma} is not inside the spectrum"
            );
            below
        };
        for layout in [
            FactorLayout::Auto,
            FactorLayout::Simplicial,
            FactorLayout::Supernodal,
        ] {
            let sym = SymbolicShiftInvert::with_layout(a.symbolic(), layout).unwrap();
            if layout != FactorLayout::Auto {
                assert_eq!(sym.layout(), layout);
            }
            let f = ShiftInvert::new(&sym, a.as_ref(), *sigma, *definite, Par::Seq).unwrap();
            assert_eq!(
                f.eigenvalues_below_sigma(),
                below,
                "{layout:?} n {n} σ {sigma}"
            );
            for q in [1usize, 2, 3, 4, 5, 6, 7, 8, 11, 17] {
                let mut r = Lcg(q as u64 + n as u64);
                let x = Mat::<f64>::from_fn(n, q, |_, _| r.next() - 0.5);
                let mut want = x.clone();
                f.solve_in_place(want.as_mut(), Par::Seq);
                let mut rows: Vec<f64> = (0..n * q).map(|k| x[(k / q, k % q)]).collect();
                f.solve_rows_in_place(&mut rows, q);
                let mut block = x.clone();
                f.solve_block_in_place(block.as_mut(), &mut Vec::new());
                let scale = want.norm_max();
                for i in 0..n {
                    for c in 0..q {
                        let w = want[(i, c)];
                        assert!(
                            (rows[i * q + c] - w).abs() <= 1e-12 * scale
                                && (block[(i, c)] - w).abs() <= 1e-12 * scale,
                            "{layout:?} n {n} σ {sigma} q {q} ({i}, {c}): rows {} block {} faer {w}",
                            rows[i * q + c],
                            block[(i, c)],
                        );
                    }
                }
                // And the solve is a solve: (B − σM) x = rhs.
                let back = a.as_ref() * block.as_ref();
                let err = (&back - &x).norm_max();
                assert!(
                    err <= 1e-9 * x.norm_max(),
                    "{layout:?} n {n} σ {sigma} q {q}: residual {err}"
                );
            }
        }
    }
}

/// `LinearOperator::apply` of a sparse matrix (vertex-major on one thread for 2–64 columns)
/// against faer's product, on a rectangular, non-symmetric matrix with empty columns.
#[test]
fn sparse_block_products_match_faer() {
    let (nr, nc) = (70usize, 45usize);
    let mut r = Lcg(3);
    let mut t = Vec::new();
    for j in 0..nc {
        if j % 7 == 3 {
            continue; // an empty column
        }
        for _ in 0..4 {
            let i = (r.next() * nr as f64) as usize % nr;
            t.push(Triplet::new(i, j, r.next() - 0.5));
        }
    }
    let a = SparseColMat::<usize, f64>::try_new_from_triplets(nr, nc, &t).unwrap();
    for w in [1usize, 2, 5, 16, 64, 65] {
        let x = Mat::<f64>::from_fn(nc, w, |_, _| r.next() - 0.5);
        let mut got = Mat::<f64>::from_fn(nr, w, |_, _| f64::NAN);
        a.as_ref().apply(x.as_ref(), got.as_mut(), Par::Seq);
        let want = a.as_ref() * x.as_ref();
        assert!((&got - &want).norm_max() <= 1e-14, "w {w}");
    }
}

#[test]
fn nearest_sigma_and_sparse_mass() {
    let n = 400;
    let b = random_spd(n, 11);
    // Sparse SPD mass: tridiagonal, diagonally dominant.
    let mut t = Vec::new();
    for i in 0..n {
        t.push(Triplet::new(i, i, 1.0));
        if i + 1 < n {
            t.push(Triplet::new(i, i + 1, 0.2));
            t.push(Triplet::new(i + 1, i, 0.2));
        }
    }
    let m = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &t).unwrap();
    let mass = Mass::Sparse(m.as_ref());
    let (all, _) = dense_generalized(b.as_ref(), &mass, Par::Seq).unwrap();
    let sigma = 0.5 * (all[150] + all[151]);
    let pairs = solve(b.as_ref(), mass, &krylov(12, Target::Nearest(sigma))).unwrap();
    let mut want: Vec<f64> = all.clone();
    want.sort_by(|a, c| (a - sigma).abs().total_cmp(&(c - sigma).abs()));
    want.truncate(12);
    want.sort_by(f64::total_cmp);
    for (g, w) in pairs.values.iter().zip(&want) {
        assert!((g - w).abs() <= 1e-9 * w.abs(), "{g} vs {w}");
    }
    let (orth, rel) = contracts(b.as_ref(), &mass, &pairs);
    assert!(orth <= 1e-10 && rel <= 1e-8, "orth {orth} res {rel}");
}

/// Clusters of sorted values whose relative spread is below `tol`.
fn clusters(values: &[f64], tol: f64) -> Vec<Vec<usize>> {
    let mut out: Vec<Vec<usize>> = vec![vec![0]];
    for i in 1..values.len() {
        let last = out.last_mut().unwrap();
        let base = values[last[0]];
        if (values[i] - base).abs() <= tol * base.abs().max(1.0) {
            last.push(i);
        } else {
            out.push(vec![i]);
        }
    }
    out
}

#[test]
fn icosphere_spectrum_groups_and_converges_to_spherical_harmonics() {
    let r = 1.5;
    let k = 49; // l = 0..6
    let mut errors = vec![];
    for sub in [3, 4] {
        let mesh = primitives::icosphere(sub, r).unwrap();
        let (b, a) = laplacian(&mesh);
        let mass = Mass::Diagonal(a.diagonal());
        let pairs = solve(b.as_faer(), mass, &krylov(k, Target::Smallest)).unwrap();
        let groups = clusters(&pairs.values, 0.05);
        let sizes: Vec<usize> = groups.iter().map(|g| g.len()).collect();
        assert_eq!(
            sizes,
            vec![1, 3, 5, 7, 9, 11, 13],
            "subdivision {sub}: {:?}",
            pairs.values
        );
        let mut worst: f64 = 0.0;
        for (l, g) in groups.iter().enumerate().skip(1) {
            let want = (l * (l + 1)) as f64 / (r * r);
            for &i in g {
                worst = worst.max((pairs.values[i] - want).abs() / want);
            }
        }
        errors.push(worst);
        if sub == 3 {
            // Every vector of each (near-)multiple eigenvalue: the span of a group equals the
            // dense solver's span for the same group.
            let (all, phi) = dense_generalized(b.as_faer(), &mass, Par::Seq).unwrap();
            let n = mesh.vertex_count();
            let mut mv = Mat::<f64>::zeros(n, k);
            mass.apply(pairs.vectors.as_ref(), mv.as_mut(), Par::Seq);
            for g in &groups {
                for &i in g {
                    let proj2: f64 = g
                        .iter()
                        .map(|&j| {
                            (0..n)
                                .map(|r| phi[(r, j)] * mv[(r, i)])
                                .sum::<f64>()
                                .powi(2)
                        })
                        .sum();
                    assert!(
                        (proj2 - 1.0).abs() < 1e-8,
                        "vector {i} leaves its group's span: {proj2}"
                    );
                }
                let _ = &all;
            }
        }
    }
    assert!(
        errors[1] < errors[0] && errors[1] < 0.02,
        "relative errors {errors:?}"
    );
}

#[test]
fn flat_square_neumann_spectrum() {
    let mesh = primitives::grid(48, 48, 1.0, 1.0).unwrap();
    let (b, a) = laplacian(&mesh);
    let pairs = solve(
        b.as_faer(),
        Mass::Diagonal(a.diagonal()),
        &krylov(12, Target::Smallest),
    )
    .unwrap();
    let mut want: Vec<f64> = (0..6)
        .flat_map(|m| (0..6).map(move |q| PI * PI * ((m * m + q * q) as f64)))
        .collect();
    want.sort_by(f64::total_cmp);
    assert!(pairs.values[0].abs() < 1e-8);
    for i in 1..12 {
        assert!(
            (pairs.values[i] - want[i]).abs() / want[i] < 0.02,
            "{i}: {} vs {}",
            pairs.values[i],
            want[i]
        );
    }
}

#[test]
fn one_zero_eigenvalue_per_component() {
    let s = primitives::icosphere(2, 1.0).unwrap();
    let t = primitives::torus(2.0, 0.5, 20, 10).unwrap();
    let mut p = s.positions().to_vec();
    let off = p.len() as u32;
    p.extend(t.positions().iter().map(|q| [q[0] + 10.0, q[1], q[2]]));
    let mut tri = s.triangles().to_vec();
    tri.extend(t.triangles().iter().map(|f| f.map(|v| v + off)));
    let mesh = TriMesh::new(p, tri).unwrap();
    let (b, a) = laplacian(&mesh);
    let pairs = solve(
        b.as_faer(),
        Mass::Diagonal(a.diagonal()),
        &krylov(6, Target::Smallest),
    )
    .unwrap();
    assert!(
        pairs.values[0].abs() < 1e-9 && pairs.values[1].abs() < 1e-9,
        "{:?}",
        pairs.values
    );
    assert!(pairs.values[2] > 0.1);
}

/// K = 200 at 5K vertices, every way of placing the shifts: the interior shift (the
/// default), the shift below the spectrum and four spectrum slices agree on every value, and
/// each keeps the contracts.
#[test]
fn every_shift_strategy_agrees_at_k_200() {
    let mesh = primitives::torus(2.0, 0.7, 100, 50).unwrap();
    let (b, a) = laplacian(&mesh);
    let mass = Mass::Diagonal(a.diagonal());
    let run = |cfg: EigsConfig| {
        let pairs = solve(b.as_faer(), mass, &EigsConfig { k: 200, ..cfg }).unwrap();
        assert!(pairs.values.windows(2).all(|w| w[0] <= w[1]));
        let (orth, rel) = contracts(b.as_faer(), &mass, &pairs);
        assert!(orth <= 1e-10 && rel <= 1e-8, "orth {orth} res {rel}");
        pairs
    };
    let interior = run(EigsConfig::default());
    assert!(interior.sigma > interior.values[60] && interior.sigma < interior.values[140]);
    let below = run(EigsConfig {
        interior_shift: false,
        ..Default::default()
    });
    assert!(below.sigma < 0.0);
    assert!(
        interior.operator_applications < below.operator_applications,
        "interior {} solves, below {}",
        interior.operator_applications,
        below.operator_applications
    );
    let sliced = run(EigsConfig {
        slices: Some(4),
        ..Default::default()
    });
    for other in [&below, &sliced] {
        for i in 0..200 {
            assert!(
                (interior.values[i] - other.values[i]).abs()
                    <= 1e-9 * other.values[i].abs().max(1.0),
                "{i}: {:?} vs {:?}",
                &interior.values[i.saturating_sub(4)..(i + 4).min(200)],
                &other.values[i.saturating_sub(4)..(i + 4).min(200)]
            );
        }
    }
}

#[test]
fn deterministic_and_reuses_the_symbolic_factorisation() {
    let mesh = primitives::torus(2.0, 0.7, 40, 20).unwrap();
    let fr = CurvatureFrames::compute(&mesh, &CurvatureOptions::default());
    let asm = AlboAssembler::new(&mesh, &fr).unwrap();
    let a = MassMatrix::new(&mesh, VertexAreas::MixedVoronoi);
    let mass = Mass::Diagonal(a.diagonal());
    let mut solver = EigenSolver::new(EigsConfig {
        k: 20,
        ..Default::default()
    });
    let b0 = asm.stiffness(&Albo::new(10.0, 0.0).unwrap());
    let first = solver.solve(b0.as_faer(), mass).unwrap();
    let sym = solver.symbolic().unwrap().clone();
    let b1 = asm.stiffness(&Albo::new(10.0, 1.0).unwrap());
    solver.solve(b1.as_faer(), mass).unwrap();
    assert!(solver.symbolic().unwrap().shares_analysis(&sym));
    let again = solver.solve(b0.as_faer(), mass).unwrap();
    assert_eq!(first.values, again.values);
}

#[test]
fn bad_input_and_non_convergence_are_errors() {
    let b = random_spd(300, 3);
    let good = vec![1.0; 300];
    let mut bad = good.clone();
    bad[17] = 0.0;
    assert!(matches!(
        solve(
            b.as_ref(),
            Mass::Diagonal(&bad),
            &krylov(5, Target::Smallest)
        ),
        Err(EigsError::MassNotPositive(_))
    ));
    bad[17] = f64::NAN;
    assert!(matches!(
        solve(
            b.as_ref(),
            Mass::Diagonal(&bad),
            &krylov(5, Target::Smallest)
        ),
        Err(EigsError::NonFinite {
            matrix: "M",
            row: 17,
            ..
        })
    ));
    assert!(matches!(
        solve(b.as_ref(), Mass::Identity, &krylov(301, Target::Smallest)),
        Err(EigsError::TooMany { .. })
    ));
    let mut nan = b.clone();
    nan.val_mut()[5] = f64::INFINITY;
    assert!(matches!(
        solve(nan.as_ref(), Mass::Identity, &krylov(5, Target::Smallest)),
        Err(EigsError::NonFinite { matrix: "B", .. })
    ));
    let cfg = EigsConfig {
        k: 40,
        max_restarts: 0,
        basis_size: Some(44),
        block_size: 2,
        dense_below: 0,
        tol: 1e-14,
        ..Default::default()
    };
    match solve(b.as_ref(), Mass::Identity, &cfg) {
        Err(EigsError::NotConverged {
            requested: 40,
            converged,
            partial,
            ..
        }) => {
            assert!(converged < 40);
            assert_eq!(partial.len(), converged);
        }
        other => panic!("expected non-convergence, got {:?}", other.map(|p| p.len())),
    }
}

/// The polish on a mesh: same spectrum (multiplicities 1, 3, 5, … on the icosphere), and a
/// largest residual at least halved.
#[test]
fn polish_lowers_the_residuals_of_a_sphere_spectrum() {
    let mesh = primitives::icosphere(3, 1.0).unwrap();
    let (b, a) = laplacian(&mesh);
    let mass = Mass::Diagonal(a.diagonal());
    let k = 49;
    let plain = solve(b.as_faer(), mass, &krylov(k, Target::Smallest)).unwrap();
    let cfg = EigsConfig {
        polish: true,
        ..krylov(k, Target::Smallest)
    };
    let polished = solve(b.as_faer(), mass, &cfg).unwrap();
    for i in 0..k {
        assert!((polished.values[i] - plain.values[i]).abs() <= 1e-10 * plain.values[i].max(1.0));
    }
    let sizes: Vec<usize> = clusters(&polished.values, 0.05)
        .iter()
        .map(|g| g.len())
        .collect();
    assert_eq!(sizes, vec![1, 3, 5, 7, 9, 11, 13]);
    let (orth, _) = contracts(b.as_faer(), &mass, &polished);
    assert!(orth <= 1e-12, "orth {orth}");
    let (r0, r1) = (
        plain.max_relative_residual(),
        polished.max_relative_residual(),
    );
    eprintln!("sphere residual {r0:.2e} -> {r1:.2e}");
    // Locking at a tenth of the tolerance (1.4e-13 here; 3.8e-13 locking at the tolerance).
    assert!(r0 <= 2e-13, "unpolished residual {r0:.2e}");
    assert!(r1 <= 0.5 * r0, "polish: {r0:.2e} -> {r1:.2e}");
    assert!(polished.polish_steps >= 1 && plain.polish_steps == 0);
    // k solves per polish step, then two per pair tried by the repair (counted even when the
    // repair is not kept).
    let extra = polished.operator_applications - plain.operator_applications;
    let repair = extra - k * polished.polish_steps;
    assert!(
        repair == 2 * polished.repaired_pairs
            || (polished.repaired_pairs == 0 && repair % 2 == 0 && repair <= 64),
        "{extra} extra solves, {} steps, {} repaired",
        polished.polish_steps,
        polished.repaired_pairs
    );
}

/// Refined solves give the same pairs for one more solve each after the start block, and
/// `Auto` refines when the factor needs it: on the icosphere (642 vertices, k = 40) the
/// interior LDLᵀ's solves show a backward error of 1.3e-12, above the tolerance 1e-12, and
/// refined the largest residual falls from 2.1e-12 to 2.2e-13.
#[test]
fn refined_solves_agree_and_are_counted() {
    let mesh = primitives::icosphere(3, 1.0).unwrap();
    let (b, a) = laplacian(&mesh);
    let mass = Mass::Diagonal(a.diagonal());
    let k = 40;
    let with = |refine: RefineSolves| {
        let cfg = EigsConfig {
            refine,
            ..krylov(k, Target::Smallest)
        };
        solve(b.as_faer(), mass, &cfg).unwrap()
    };
    let (auto, never, always) = (
        with(RefineSolves::Auto),
        with(RefineSolves::Never),
        with(RefineSolves::Always),
    );
    assert!(auto.refined && always.refined && !never.refined);
    assert_eq!(auto.operator_applications, always.operator_applications);
    assert!(always.operator_applications > never.operator_applications);
    let (r_never, r_always) = (
        never.max_relative_residual(),
        always.max_relative_residual(),
    );
    assert!(
        r_always <= 0.25 * r_never,
        "refined {r_always:.2e}, plain {r_never:.2e}"
    );
    for i in 0..k {
        let scale = never.values[i].abs().max(1.0);
        assert!((always.values[i] - never.values[i]).abs() <= 1e-10 * scale);
    }
    for pairs in [&never, &always] {
        let (orth, _) = contracts(b.as_faer(), &mass, pairs);
        assert!(orth <= 1e-10, "orth {orth}");
        assert!(pairs.max_relative_residual() <= 1e-11);
    }
}

/// The accurate preset reaches the rounding floor on a sphere.
#[test]
fn the_accurate_preset_reaches_the_rounding_floor() {
    let mesh = primitives::icosphere(3, 1.0).unwrap();
    let (b, a) = laplacian(&mesh);
    let mass = Mass::Diagonal(a.diagonal());
    let cfg = EigsConfig {
        k: 49,
        dense_below: 0,
        ..EigsConfig::accurate()
    };
    let pairs = solve(b.as_faer(), mass, &cfg).unwrap();
    let r = pairs.max_relative_residual();
    assert!(r <= 1e-14, "largest relative residual {r:.2e}");
    assert!(pairs.polish_steps >= 1);
}
