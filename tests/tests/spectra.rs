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
    for (a, p) in accurate.values.iter().zip(&plain.values) {
        assert!((a - p).abs() <= 1e-9 * p.abs().max(1e-6), "{a} vs {p}");
    }
}
