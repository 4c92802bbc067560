//! Criterion benchmarks; run `cargo bench -p asmw-benches`.
