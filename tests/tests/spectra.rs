//! The accurate eigensolver preset on real scans of ../shared/datasets: residuals at the
//! rounding floor, including where the polish leaves outliers that the repair must fix.
//! Skips (with a message) where the datasets are absent. `ASMW_DATASETS` overrides the folder.

use asmw_eigs::{EigenSolver, EigsConfig, Mass};
use asmw_mesh::{io, CurvatureFrames, CurvatureOptions, RepairOptions, VertexAreas};
use asmw_operator::{Albo, AlboAssembler, MassMatrix};
use asmw_tests::datasets_dir;

/// TOSCA_r centaur4 (5K vertices, cotangent Laplacian, K = 200): one polish step leaves 7
/// pairs above 6× the median residual (4.2e-15 at most); the repair takes the largest to
/// 1.3e-15. Both solves must agree on the values.
#[test]
fn the_accurate_preset_repairs_the_outliers_of_a_tosca_spectrum() {
    let Some(dir) = datasets_dir() else {
        eprintln!("skipped: no datasets folder (set ASMW_DATASETS or provide ../shared/datasets)");
        return;
    };
    let path = dir.join("TOSCA_r_iso/centaur4.off");
    // The folder is there: a missing or unreadable file is a failure, not a skip.
    let loaded = io::read_mesh(&path, &RepairOptions::default())
        .unwrap_or_else(|e| panic!("the datasets folder exists but {e}"));
    let mesh = &loaded.mesh;
    let frames = CurvatureFrames::compute(mesh, &CurvatureOptions::default());
    let b = AlboAssembler::new(mesh, &frames)
        .unwrap()
        .stiffness(&Albo::isotropic());
    let mass = MassMatrix::new(mesh, VertexAreas::MixedVoronoi);
    let solve = |cfg: EigsConfig| {
        EigenSolver::new(cfg)
            .solve(b.as_faer(), Mass::Diagonal(mass.diagonal()))
            .unwrap()
    };
    let accurate = solve(EigsConfig::accurate());
    let plain = solve(EigsConfig::default());
    let r = accurate.max_relative_residual();
    eprintln!(
        "centaur4: residual {r:.2e} ({} polish steps, {} pairs repaired; default {:.2e})",
        accurate.polish_steps,
        accurate.repaired_pairs,
        plain.max_relative_residual()
    );
    assert!(accurate.repaired_pairs >= 1, "no repair");
    assert!(r <= 2e-15, "largest relative residual {r:.2e}");
    // The same claim recomputed independently of the solver's own figures: ‖Bφ − λMφ‖₂ /
    // (‖B‖₁ ‖φ‖₂) from the stiffness matrix, the masses and the returned pairs.
    let sparse = b.as_faer();
    let (cp, vals) = (sparse.symbolic().col_ptr(), sparse.val());
    let b_norm = (0..b.dim())
        .map(|j| vals[cp[j]..cp[j + 1]].iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let n = b.dim();
    let mut worst = 0.0f64;
    for (i, &lambda) in accurate.values.iter().enumerate() {
        let phi: Vec<f64> = (0..n).map(|v| accurate.vectors[(v, i)]).collect();
        let mut y = vec![0.0; n];
        b.apply(&phi, &mut y);
        let res = (0..n)
            .map(|v| (y[v] - lambda * mass.diagonal()[v] * phi[v]).powi(2))
            .sum::<f64>()
            .sqrt();
        let norm = phi.iter().map(|x| x * x).sum::<f64>().sqrt();
        worst = worst.max(res / (b_norm * norm));
    }
    eprintln!("centaur4: independently recomputed residual {worst:.2e}");
    assert!(
        worst <= 2e-15,
        "recomputed largest relative residual {worst:.2e}"
    );
    for (a, p) in accurate.values.iter().zip(&plain.values) {
        assert!((a - p).abs() <= 1e-9 * p.abs().max(1e-6), "{a} vs {p}");
    }
}
