//! Mesh crate benchmarks (single thread): OFF loading at 5K vertices, curvature frames at 5K
//! and 100K. Targets (issue 2): load ≤ 10 ms, frames ≤ 30 ms at 5K and ≤ 0.6 s at 100K.

use std::hint::black_box;

use asmw_mesh::{io, primitives, CurvatureFrames, CurvatureOptions, RepairOptions, TriMesh};
use criterion::{criterion_group, criterion_main, Criterion};

/// A 5K-vertex OFF file: FAUST_r's tr_reg_000 when the datasets are present, else a torus.
fn five_k_off() -> (std::path::PathBuf, Option<tempfile::TempDir>) {
    let real = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../shared/datasets/FAUST_r/tr_reg_000.off");
    if real.is_file() {
        return (real, None);
    }
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("torus5k.off");
    io::write_mesh(&p, &primitives::torus(2.0, 0.6, 100, 50).unwrap(), None).unwrap();
    (p, Some(dir))
}

fn torus(n: usize) -> TriMesh {
    // n_major ≈ 2 n_minor, n_major · n_minor ≈ n.
    let minor = ((n / 2) as f64).sqrt().round() as usize;
    primitives::torus(2.0, 0.6, n / minor, minor).unwrap()
}

fn bench(c: &mut Criterion) {
    let (path, _keep) = five_k_off();
    c.bench_function("load_off_5k", |b| {
        b.iter(|| io::read_mesh(black_box(&path), &RepairOptions::default()).unwrap())
    });
    let opts = CurvatureOptions::default();
    let m5 = io::read_mesh(&path, &RepairOptions::default())
        .unwrap()
        .mesh;
    c.bench_function("curvature_frames_5k", |b| {
        b.iter(|| CurvatureFrames::compute(black_box(&m5), &opts))
    });
    let m100 = torus(100_000);
    let mut g = c.benchmark_group("large");
    g.sample_size(10);
    g.bench_function("curvature_frames_100k", |b| {
        b.iter(|| CurvatureFrames::compute(black_box(&m100), &opts))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
