//! Eigensolver benchmarks: K = 200 smallest eigenpairs of the cotangent Laplacian with Voronoi
//! mass at 5K, 20K and 80K vertices (a torus and its midpoint subdivisions), single thread,
//! with the library's defaults (`5k`, …) and with `EigsConfig::accurate()` (`5k_accurate`, …:
//! what `asmw spectrum` runs).
//! The side-by-side comparison with scipy is `cargo xtask bench-eigs`.

use std::hint::black_box;

use asmw_eigs::{EigenSolver, EigsConfig, Mass};
use asmw_mesh::{primitives, CurvatureFrames, CurvatureOptions, TriMesh, VertexAreas};
use asmw_operator::{Albo, AlboAssembler, MassMatrix, Stiffness};
use criterion::{criterion_group, criterion_main, Criterion};

fn problem(mesh: &TriMesh) -> (Stiffness, MassMatrix) {
    let frames = CurvatureFrames::compute(mesh, &CurvatureOptions::default());
    let b = AlboAssembler::new(mesh, &frames)
        .unwrap()
        .stiffness(&Albo::isotropic());
    (b, MassMatrix::new(mesh, VertexAreas::MixedVoronoi))
}

fn bench(c: &mut Criterion) {
    let mut mesh = primitives::torus(2.0, 0.6, 100, 50).unwrap();
    let mut g = c.benchmark_group("eigs_k200");
    g.sample_size(10);
    for label in ["5k", "20k", "80k"] {
        let (b, m) = problem(&mesh);
        for (name, cfg) in [
            (label.to_string(), EigsConfig::default()),
            (format!("{label}_accurate"), EigsConfig::accurate()),
        ] {
            g.bench_function(name, |bch| {
                bch.iter(|| {
                    EigenSolver::new(cfg.clone())
                        .solve(black_box(b.as_faer()), Mass::Diagonal(m.diagonal()))
                        .unwrap()
                })
            });
        }
        mesh = mesh.subdivide_midpoint().unwrap();
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
