//! Project automation, run as `cargo xtask <task>`.
//!
//! - `datasets [DIR]`: loads every mesh of every collection under DIR (default
//!   ../shared/datasets), checks it against its header, and prints per-stage timings
//!   (parse, repair, curvature frames) and every repair or warning.
//! - `eval [--dataset synthetic|DIR] [--pairs N] [--descriptors asmwd,hks,wks,sgws,ahks,wft,awft,dep]
//!   [--out DIR] …` (`--help` lists all): the CAESAR-style evaluation on the embedded synthetic
//!   collection (default) or a BCICP-layout folder: results.json, report.md, CMC/ROC/CQC plots.
//! - `perturb [--dataset synthetic|DIR] [--shapes N] [--out DIR] …`: matching under perturbation
//!   (other poses, noise, spikes, holes, local and global scaling), table, plots and a Fig. 4
//!   rendering.
//! - `synthetic [--out DIR] [--subjects S] [--poses P] [--seed N] [--noise F] [--levels L]`: writes
//!   the synthetic collection alone (BCICP layout).
//! - `fixtures`: regenerates the generated fixture `fixtures/bumpy_torus.off` (the embedded
//!   default shape of the README's main command).
//! - `bench-describe [--sizes 5k,20k,80k] [--runs N] [--no-peer]`: the default ASMWD end to end
//!   (`asmw describe`, file to .npy) against scipy's eigsh on the same eigenproblems.
//! - `bench-maps [--dataset DIR] [--pairs N] [--out DIR] [--both-directions] [--subdivide N] [--decimate N] [--coarse N] [--no-peer]`: dense
//!   maps of the default pipeline against pyFM's (its WKS functional map + ZoomOut, and its
//!   ZoomOut from our ASMWD nearest-neighbour map) on the same pairs, writing `OUT/bench.json`.
//! - `bench-scale [--levels 0,1,2,3,4] [--threads N] [--memory-limit SIZE] [--out DIR]`: the
//!   default ASMWD of the base mesh midpoint-subdivided (5K to 1.28M vertices) through `asmw
//!   describe`, wall time and peak memory per size, a table and log-log plots.
//! - `bench-eigs [--k K] [--sizes 5k,20k,80k] [--mesh FILE] [--no-peer] [--fast] [--tol T] [--no-polish]
//!   [--refine auto|always|never] [--block P] [--basis M] [--slices S] [--below-spectrum]`: our
//!   eigensolver against scipy's `eigsh` on the same matrices, one thread and two, with ratios,
//!   residuals and peak memory. Ours runs `EigsConfig::accurate()` (what `asmw spectrum` runs:
//!   residuals at scipy's level); `--fast` runs the library's defaults (tol 1e-12, no polish).
//!   `--mesh FILE` benchmarks another mesh (`--sizes`: it, and its midpoint subdivisions).

#[path = "../../crates/cli/src/allocator.rs"]
mod allocator;
mod bench_describe;
mod bench_eigs;
mod bench_maps;
mod bench_scale;
mod bench_warm;
mod eval;
mod perturb;

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use asmw_mesh::{io, CurvatureFrames, CurvatureOptions, RepairOptions};

/// A task's failure: its exit code (2 bad input, 3 numerical, 1 other) and one line.
pub(crate) type Failure = (u8, String);

/// Runs a clap-parsed task: help and usage errors exit 0 / 2, a failure prints one line.
pub(crate) fn task<T: clap::Parser>(
    name: &str,
    args: &[String],
    body: impl FnOnce(&T) -> Result<(), Failure>,
) -> ExitCode {
    let parsed = T::try_parse_from(std::iter::once(name.to_string()).chain(args.iter().cloned()));
    let a = match parsed {
        Ok(a) => a,
        Err(e) if e.use_stderr() => {
            // A usage error is one line, as every failure.
            let text = e.to_string();
            let first = text.lines().next().unwrap_or("invalid arguments");
            let first = first.strip_prefix("error: ").unwrap_or(first);
            eprintln!("{name}: {first} (see --help)");
            return ExitCode::from(2);
        }
        Err(e) => {
            // --help and --version.
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
    };
    match body(&a) {
        Ok(()) => ExitCode::SUCCESS,
        Err((code, msg)) => {
            eprintln!("{name}: {msg}");
            ExitCode::from(code)
        }
    }
}

fn main() -> ExitCode {
    allocator::retain_freed_memory();
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("datasets") => datasets(args.get(1).map(PathBuf::from)),
        Some("bench-eigs") => bench_eigs::run(&args[1..]),
        Some("bench-describe") => bench_describe::run(&args[1..]),
        Some("bench-maps") => bench_maps::run(&args[1..]),
        Some("bench-scale") => bench_scale::run(&args[1..]),
        Some("bench-warm") => bench_warm::run(&args[1..]),
        Some("fixtures") => fixtures(),
        Some("eval") => eval::run(&args[1..]),
        Some("synthetic") => eval::synthetic(&args[1..]),
        Some("perturb") => perturb::run(&args[1..]),
        Some("bench-eigs-child") => bench_eigs::child(&args[1..]),
        _ => {
            eprintln!("usage: cargo xtask datasets [DIR]\n       cargo xtask fixtures\n       cargo xtask eval [--dataset synthetic|DIR] [--pairs N] [--descriptors LIST] [--out DIR] (--help for all)\n       cargo xtask perturb [--dataset synthetic|DIR] [--shapes N] [--out DIR] (--help for all)\n       cargo xtask synthetic [--out DIR] [--subjects S] [--poses P] [--seed N] [--noise F] [--levels L]\n       cargo xtask bench-eigs [--k K] [--sizes 5k,20k,80k] [--mesh FILE] [--no-peer] [--fast] [--tol T] [--no-polish] [--refine auto|always|never] [--block P] [--basis M] [--slices S] [--below-spectrum]\n       cargo xtask bench-describe [--sizes 5k,20k,80k] [--runs N] [--no-peer]\n       cargo xtask bench-maps [--dataset DIR] [--pairs N] [--out DIR] [--both-directions] [--subdivide N] [--decimate N] [--coarse N] [--no-peer]\n       cargo xtask bench-scale [--levels 0,1,2,3,4] [--threads N] [--memory-limit SIZE] [--out DIR]\n       cargo xtask bench-warm [--mesh FILE] [--k K] [--alpha A] [--angles L] [--tol T] [--rounds R]");
            ExitCode::from(2)
        }
    }
}

pub(crate) fn default_datasets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/datasets")
}

fn datasets(dir: Option<PathBuf>) -> ExitCode {
    let dir = dir.unwrap_or_else(default_datasets);
    let Ok(entries) = std::fs::read_dir(&dir) else {
        eprintln!("no datasets at {}: nothing to check", dir.display());
        return ExitCode::SUCCESS;
    };
    let mut collections: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir())
        .collect();
    collections.sort();
    let mut failures = 0;
    println!(
        "{:<16} {:>6} {:>9} {:>9} {:>10} {:>10} {:>12}",
        "collection", "meshes", "vertices", "faces", "parse ms", "repair ms", "frames ms"
    );
    for c in collections {
        let mut files: Vec<PathBuf> = std::fs::read_dir(&c)
            .map(|r| r.filter_map(|e| e.ok().map(|e| e.path())).collect())
            .unwrap_or_default();
        files.retain(|p| io::Format::from_path(p).is_ok());
        files.sort();
        let (mut n, mut nv, mut nf) = (0usize, 0usize, 0usize);
        let (mut t_parse, mut t_repair, mut t_frames) = (0.0, 0.0, 0.0);
        for f in &files {
            let t0 = Instant::now();
            let raw = match io::read_raw(f) {
                Ok((_, raw)) => raw,
                Err(e) => {
                    eprintln!("FAIL {e}");
                    failures += 1;
                    continue;
                }
            };
            let t1 = Instant::now();
            let repaired = match raw.repair(&RepairOptions::default()) {
                Ok(r) => r,
                Err(e) => {
                    eprintln!("FAIL {}", e.in_file(f));
                    failures += 1;
                    continue;
                }
            };
            let t2 = Instant::now();
            let frames = CurvatureFrames::compute(&repaired.mesh, &CurvatureOptions::default());
            let t3 = Instant::now();
            for msg in repaired.report.messages() {
                println!("  {}: {msg}", f.display());
            }
            let fallback = frames.fallback.iter().filter(|&&b| b).count();
            if fallback * 10 > frames.len() {
                println!(
                    "  {}: {fallback} faces use the fallback direction",
                    f.display()
                );
            }
            n += 1;
            nv += repaired.mesh.vertex_count();
            nf += repaired.mesh.face_count();
            t_parse += (t1 - t0).as_secs_f64() * 1e3;
            t_repair += (t2 - t1).as_secs_f64() * 1e3;
            t_frames += (t3 - t2).as_secs_f64() * 1e3;
        }
        let k = n.max(1) as f64;
        println!(
            "{:<16} {:>6} {:>9.0} {:>9.0} {:>10.2} {:>10.2} {:>12.2}",
            c.file_name().unwrap_or_default().to_string_lossy(),
            n,
            nv as f64 / k,
            nf as f64 / k,
            t_parse / k,
            t_repair / k,
            t_frames / k
        );
    }
    if failures > 0 {
        eprintln!("{failures} mesh(es) failed to load");
        return ExitCode::FAILURE;
    }
    ExitCode::SUCCESS
}

/// A torus with smooth bumps (no symmetry), about 2.5K vertices.
fn bumpy_torus() -> Result<asmw_mesh::TriMesh, asmw_mesh::MeshError> {
    let torus = asmw_mesh::primitives::torus(2.0, 0.7, 70, 36)?;
    torus.map_positions(|p| {
        let (x, y, z) = (p[0], p[1], p[2]);
        let u = y.atan2(x);
        let bump = 1.0 + 0.15 * (3.0 * u).sin() + 0.08 * (5.0 * u + 1.0).cos();
        [
            x * bump,
            y * (1.0 + 0.1 * (2.0 * u).cos()),
            z * (1.0 + 0.25 * (u + 0.5).sin()),
        ]
    })
}

fn fixtures() -> ExitCode {
    let out = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/bumpy_torus.off");
    match bumpy_torus().and_then(|m| io::write_mesh(&out, &m, None).map(|_| m)) {
        Ok(m) => {
            println!("wrote {} ({} vertices)", out.display(), m.vertex_count());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}
