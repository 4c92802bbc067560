//! Operator benchmarks (single thread): ALBO value refill for one θ and pattern build, at 5K and
//! 100K vertices. Targets (issue 3): refill ≤ 5 ms at 5K, ≤ 100 ms at 100K; pattern ≤ 3× that.

use std::hint::black_box;

use asmw_mesh::{primitives, CurvatureFrames, CurvatureOptions, TriMesh};
use asmw_operator::{Albo, AlboAssembler};
use criterion::{criterion_group, criterion_main, Criterion};

fn torus(n: usize) -> TriMesh {
    let minor = ((n / 2) as f64).sqrt().round() as usize;
    primitives::torus(2.0, 0.6, n / minor, minor).unwrap()
}

fn bench(c: &mut Criterion) {
    for (label, n) in [("5k", 5_000), ("100k", 100_000)] {
        let mesh = torus(n);
        let frames = CurvatureFrames::compute(&mesh, &CurvatureOptions::default());
        let asm = AlboAssembler::new(&mesh, &frames).unwrap();
        let mut b = asm.stiffness(&Albo::new(10.0, 0.0).unwrap());
        let albo = Albo::new(10.0, 0.7).unwrap();
        let mut g = c.benchmark_group(format!("albo_{label}"));
        if n > 10_000 {
            g.sample_size(10);
        }
        g.bench_function("refill", |bch| {
            bch.iter(|| asm.refill(black_box(&albo), &mut b).unwrap())
        });
        g.bench_function("pattern_and_geometry", |bch| {
            bch.iter(|| AlboAssembler::new(black_box(&mesh), &frames).unwrap())
        });
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
