//! Warm-started eigensolves (`EigenSolver::solve_from`): started from a neighbouring ALBO
//! operator's eigenvectors, a solve finds the cold solve's eigenvalues and eigenspace, on the
//! icosphere and on a FAUST_r scan (skipped, with a message, where the datasets are absent;
//! `ASMW_DATASETS` overrides the folder); bad starts are refused.

use asmw_eigs::{EigenPairs, EigenSolver, EigsConfig, EigsError, Mass};
use asmw_mesh::{io, primitives, CurvatureFrames, CurvatureOptions, RepairOptions, TriMesh};
use asmw_operator::{Albo, AlboAssembler, MassMatrix, Stiffness};
use asmw_tests::datasets_dir;
use faer::Mat;

fn operators(mesh: &TriMesh, alpha: f64, thetas: &[f64]) -> (Vec<Stiffness>, Vec<f64>) {
    let frames = CurvatureFrames::compute(mesh, &CurvatureOptions::default());
    let assembler = AlboAssembler::new(mesh, &frames).unwrap();
    let b = thetas
        .iter()
        .map(|&t| assembler.stiffness(&Albo::new(alpha, t).unwrap()))
        .collect();
    let mass = MassMatrix::new(mesh, asmw_mesh::VertexAreas::MixedVoronoi);
    (b, mass.diagonal().to_vec())
}

/// The k (in `range`) with the widest relative gap λ_{k+1} / λ_k of a cold solve of more
/// pairs: an eigenspace that is well defined, so that two solves can be compared by span.
fn gapped_k(b: &Stiffness, mass: &[f64], range: std::ops::Range<usize>) -> usize {
    let cfg = EigsConfig {
        k: range.end + 1,
        ..EigsConfig::default()
    };
    let v = EigenSolver::new(cfg)
        .solve(b.as_faer(), Mass::Diagonal(mass))
        .unwrap()
        .values;
    range
        .max_by(|&a, &c| (v[a] / v[a - 1]).total_cmp(&(v[c] / v[c - 1])))
        .unwrap()
}

/// `‖φ − Φ Φᵀ M φ‖_M` at most, over the columns φ of `w`, against the M-orthonormal `c`.
fn off_span(c: &Mat<f64>, w: &Mat<f64>, mass: &[f64]) -> f64 {
    let n = c.nrows();
    (0..w.ncols())
        .map(|j| {
            let mut rest: Vec<f64> = (0..n).map(|i| w[(i, j)]).collect();
            for q in 0..c.ncols() {
                let dot: f64 = (0..n).map(|i| c[(i, q)] * mass[i] * w[(i, j)]).sum();
                for (i, r) in rest.iter_mut().enumerate() {
                    *r -= dot * c[(i, q)];
                }
            }
            rest.iter()
                .zip(mass)
                .map(|(r, m)| m * r * r)
                .sum::<f64>()
                .sqrt()
        })
        .fold(0.0, f64::max)
}

/// Cold and warm (from `from`'s vectors) solves of `b` agree: every eigenvalue to 1e-10
/// relative (the null one to 1e-10 of λ_k), every warm vector within 1e-8 of the cold span,
/// the warm residuals within the tolerance's reach.
fn assert_warm_matches_cold(b: &Stiffness, mass: &[f64], from: &EigenPairs, k: usize) {
    let cfg = EigsConfig {
        k,
        ..EigsConfig::default()
    };
    let cold = EigenSolver::new(cfg.clone())
        .solve(b.as_faer(), Mass::Diagonal(mass))
        .unwrap();
    let warm = EigenSolver::new(cfg)
        .solve_from(b.as_faer(), Mass::Diagonal(mass), from.vectors.as_ref())
        .unwrap();
    assert_eq!(warm.len(), k);
    let top = cold.values[k - 1];
    for (j, (c, w)) in cold.values.iter().zip(&warm.values).enumerate() {
        let scale = c.abs().max(1e-6 * top);
        assert!(
            (c - w).abs() <= 1e-10 * scale,
            "eigenvalue {j}: cold {c:e}, warm {w:e}"
        );
    }
    let off = off_span(&cold.vectors, &warm.vectors, mass);
    assert!(off <= 1e-8, "warm vectors {off:.1e} off the cold span");
    let (rc, rw) = (cold.max_relative_residual(), warm.max_relative_residual());
    assert!(rw <= 1e-12, "warm residual {rw:.1e} (cold {rc:.1e})");
    eprintln!(
        "k = {k}: cold {} solves, warm {}; off the span {off:.1e}; residuals {rc:.1e} / {rw:.1e}",
        cold.operator_applications, warm.operator_applications
    );
}

/// θ = π/8 solved cold and warm from θ = 0's eigenvectors, at the widest gap of `range`.
fn check_neighbouring_angles(mesh: &TriMesh, alpha: f64, range: std::ops::Range<usize>) {
    let (b, mass) = operators(mesh, alpha, &[0.0, std::f64::consts::PI / 8.0]);
    let k = gapped_k(&b[1], &mass, range);
    let from = EigenSolver::new(EigsConfig {
        k,
        ..EigsConfig::default()
    })
    .solve(b[0].as_faer(), Mass::Diagonal(&mass))
    .unwrap();
    assert_warm_matches_cold(&b[1], &mass, &from, k);
}

#[test]
fn a_warm_start_from_the_neighbouring_angle_gives_the_cold_spectrum_on_the_icosphere() {
    check_neighbouring_angles(&primitives::icosphere(3, 1.0).unwrap(), 2.0, 30..50);
}

#[test]
fn a_warm_start_from_the_neighbouring_angle_gives_the_cold_spectrum_on_a_scan() {
    let Some(dir) = datasets_dir() else {
        eprintln!("skipped: no datasets folder (set ASMW_DATASETS or provide ../shared/datasets)");
        return;
    };
    let path = dir.join("FAUST_r/tr_reg_000.off");
    let loaded = io::read_mesh(&path, &RepairOptions::default())
        .unwrap_or_else(|e| panic!("the datasets folder exists but {e}"));
    check_neighbouring_angles(&loaded.mesh, 10.0, 50..70);
}

#[test]
fn bad_warm_starts_are_refused() {
    let mesh = primitives::icosphere(2, 1.0).unwrap();
    let (b, mass) = operators(&mesh, 0.0, &[0.0]);
    let n = mass.len();
    let mut solver = EigenSolver::new(EigsConfig {
        k: 10,
        ..EigsConfig::default()
    });
    let solve = |solver: &mut EigenSolver, start: &Mat<f64>| {
        solver.solve_from(b[0].as_faer(), Mass::Diagonal(&mass), start.as_ref())
    };
    for (start, says) in [
        (Mat::<f64>::zeros(n - 1, 3), "dimension"),
        (Mat::<f64>::zeros(n, 0), "at least one column"),
    ] {
        match solve(&mut solver, &start) {
            Err(e @ EigsError::Dimension(_)) => assert!(e.to_string().contains(says), "{e}"),
            other => panic!("expected a refusal naming {says:?}, got {other:?}"),
        }
    }
    let nan = Mat::<f64>::from_fn(n, 3, |i, j| if (i, j) == (7, 2) { f64::NAN } else { 1.0 });
    match solve(&mut solver, &nan) {
        Err(
            e @ EigsError::NonFinite {
                matrix: "the warm start",
                row: 7,
                col: 2,
                ..
            },
        ) => assert!(
            e.to_string().contains("non-finite entry NaN at (7, 2)"),
            "{e}"
        ),
        other => panic!("expected the NaN at (7, 2) refused, got {other:?}"),
    }
    // The solver is still usable, and its next solve is the cold one of a fresh solver.
    let after = solver.solve(b[0].as_faer(), Mass::Diagonal(&mass)).unwrap();
    let fresh = EigenSolver::new(solver.config().clone())
        .solve(b[0].as_faer(), Mass::Diagonal(&mass))
        .unwrap();
    assert_eq!(after.values, fresh.values);
    assert_eq!(after.operator_applications, fresh.operator_applications);
}
