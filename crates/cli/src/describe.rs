//! `asmw describe`: per-vertex descriptors of a mesh, or of every mesh of a folder (`--batch`,
//! shardable across machines, resumable), to .npy or .csv in the file's vertex numbering.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use serde_json::json;

use crate::options::{load_and_describe, peak_memory, Described, DescriptorOpts};
use crate::progress::Progress;
use crate::{npy, Ctx, Failure};

#[derive(clap::Args, Debug)]
pub struct DescribeArgs {
    /// Mesh file (.off, .obj, .ply); not with --batch.
    #[arg(required_unless_present = "batch")]
    mesh: Option<PathBuf>,
    #[command(flatten)]
    opts: DescriptorOpts,
    /// Output file (.npy: float64 N×D; .csv: a header of column names), or with --batch the
    /// output folder.
    #[arg(long)]
    out: PathBuf,
    /// Describe every .off/.obj/.ply file of this folder into --out as NAME.npy (or .csv).
    #[arg(long, conflicts_with = "mesh")]
    batch: Option<PathBuf>,
    /// With --batch: this run's share I/N (0 ≤ I < N) of the files in name order, those whose
    /// index is I mod N (e.g. --shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT).
    #[arg(long, requires = "batch")]
    shard: Option<String>,
    /// With --batch: meshes described at once (each on one thread when > 1).
    #[arg(long, default_value_t = 1, requires = "batch")]
    jobs: usize,
    /// With --batch: output format, npy or csv.
    #[arg(long, default_value = "npy", requires = "batch")]
    format: String,
    /// Print a machine-readable summary on stdout.
    #[arg(long)]
    json: bool,
}

/// Writes a descriptor in the file's numbering (NaN rows for vertices removed by repair).
fn write_descriptor(path: &Path, d: &Described, csv: bool) -> Result<(), Failure> {
    let rows = d.loaded.report.file_to_mesh();
    let values = &d.descriptor.values;
    let cols = values.ncols();
    let value = |r: usize, c: usize| match rows[r] {
        Some(v) => values[(v as usize, c)],
        None => f64::NAN,
    };
    let write_err =
        |e: std::io::Error| Failure::input(format!("{}: cannot write: {e}", path.display()));
    if csv {
        let mut out = std::io::BufWriter::new(std::fs::File::create(path).map_err(write_err)?);
        writeln!(out, "{}", d.descriptor.columns.join(",")).map_err(write_err)?;
        for r in 0..rows.len() {
            let line: Vec<String> = (0..cols).map(|c| format!("{:e}", value(r, c))).collect();
            writeln!(out, "{}", line.join(",")).map_err(write_err)?;
        }
        out.flush().map_err(write_err)
    } else {
        npy::write_f64(path, rows.len(), cols, value).map_err(write_err)
    }
}

fn output_kind(out: &Path) -> Result<bool, Failure> {
    match out
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("npy") => Ok(false),
        Some("csv") => Ok(true),
        _ => Err(Failure::input(format!(
            "{}: --out must end in .npy or .csv",
            out.display()
        ))),
    }
}

pub fn run(args: &DescribeArgs, ctx: &Ctx) -> Result<(), Failure> {
    if let Some(dir) = &args.batch {
        return batch(args, dir, ctx);
    }
    let t0 = Instant::now();
    let mesh = args
        .mesh
        .as_ref()
        .ok_or_else(|| Failure::input("a mesh file or --batch DIR is needed"))?;
    let csv = output_kind(&args.out)?;
    let cfg = args.opts.config()?;
    // A bar on a terminal; plain lines only with --verbose.
    let lines = ctx.verbose || std::io::stderr().is_terminal();
    let solving = Arc::new(Progress::new(
        "operators",
        cfg.operators().len() as u64,
        ctx.quiet || !lines,
    ));
    let report = {
        let solving = solving.clone();
        move |done: usize, total: usize| solving.step(&format!("{done} of {total} solved"))
    };
    let resources = args.opts.resources(Some(Arc::new(report)))?;
    let d = load_and_describe(mesh, &cfg, &resources);
    solving.finish();
    let d = d?;
    let t_write = Instant::now();
    write_descriptor(&args.out, &d, csv)?;
    let write = t_write.elapsed();
    let n_file = d.loaded.report.file_vertex_count;
    let removed = d.loaded.report.removed_vertex_count();
    let t = &d.descriptor.timings;
    let ms = |t: std::time::Duration| t.as_secs_f64() * 1e3;
    if args.json {
        println!(
            "{}",
            json!({
                "file": mesh.display().to_string(),
                "out": args.out.display().to_string(),
                "repairs": d.loaded.report.repairs.iter().map(|r| r.to_string()).collect::<Vec<_>>(),
                "warnings": d.loaded.report.messages(),
                "descriptor": cfg.kind.name(),
                "rows": n_file,
                "columns": d.descriptor.values.ncols(),
                "operators_solved": d.descriptor.operators_solved,
                "removed_vertices": removed,
                "peak_memory_bytes": peak_memory(),
                "planned_memory_bytes": d.descriptor.memory.peak(d.descriptor.concurrent_solves),
                "concurrent_solves": d.descriptor.concurrent_solves,
                "memory_limit_bytes": resources.memory_limit,
                "milliseconds": {
                    "load": ms(d.load_time), "frames": ms(t.frames), "operators": ms(t.operators),
                    "eigensolver": ms(t.eigensolver), "transform": ms(t.transform),
                    "write": ms(write), "total": ms(t0.elapsed()),
                },
            })
        );
    }
    if !ctx.quiet {
        eprintln!(
            "{}: {} {} x {} ({} operators solved){}",
            mesh.display(),
            cfg.kind.name(),
            n_file,
            d.descriptor.values.ncols(),
            d.descriptor.operators_solved,
            if removed > 0 {
                format!("; {removed} vertices removed by repair have NaN rows")
            } else {
                String::new()
            }
        );
        eprintln!(
            "time: load {:.1} ms, frames {:.1} ms, operators {:.1} ms, eigensolver {:.1} ms, transform {:.1} ms, write {:.1} ms, total {:.1} ms{}",
            ms(d.load_time),
            ms(t.frames),
            ms(t.operators),
            ms(t.eigensolver),
            ms(t.transform),
            ms(write),
            ms(t0.elapsed()),
            peak_memory()
                .map(|b| format!("; peak memory {}", asmw_descriptor::memory::human(b)))
                .unwrap_or_default()
        );
    }
    Ok(())
}

/// Parses `I/N` with 0 ≤ I < N.
fn parse_shard(s: &str) -> Result<(usize, usize), Failure> {
    let bad = || Failure::input(format!("--shard {s:?}: expected I/N with 0 <= I < N"));
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if n == 0 || i >= n {
        return Err(bad());
    }
    Ok((i, n))
}

fn batch(args: &DescribeArgs, dir: &Path, ctx: &Ctx) -> Result<(), Failure> {
    let t0 = Instant::now();
    let csv = match args.format.as_str() {
        "npy" => false,
        "csv" => true,
        other => {
            return Err(Failure::input(format!(
                "--format {other:?}: expected npy or csv"
            )))
        }
    };
    let (shard, shards) = match &args.shard {
        Some(s) => parse_shard(s)?,
        None => (0, 1),
    };
    if args.jobs == 0 {
        return Err(Failure::input("--jobs must be at least 1"));
    }
    let mut cfg = args.opts.config()?;
    if args.jobs > 1 && cfg.threads == 0 {
        cfg.threads = 1;
    }
    let entries =
        std::fs::read_dir(dir).map_err(|e| Failure::input(format!("{}: {e}", dir.display())))?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.is_file()
                && p.extension().and_then(|e| e.to_str()).is_some_and(|e| {
                    matches!(e.to_ascii_lowercase().as_str(), "off" | "obj" | "ply")
                })
        })
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(Failure::input(format!(
            "{}: no .off, .obj or .ply files",
            dir.display()
        )));
    }
    std::fs::create_dir_all(&args.out)
        .map_err(|e| Failure::input(format!("{}: {e}", args.out.display())))?;
    let ext = if csv { "csv" } else { "npy" };
    let mine: Vec<(PathBuf, PathBuf)> = files
        .iter()
        .enumerate()
        .filter(|(i, _)| i % shards == shard)
        .map(|(_, f)| {
            let stem = f
                .file_stem()
                .map(|s| s.to_string_lossy().to_string())
                .unwrap_or_default();
            (f.clone(), args.out.join(format!("{stem}.{ext}")))
        })
        .collect();
    let (todo, skipped): (Vec<_>, Vec<_>) = mine.into_iter().partition(|(_, out)| !out.exists());
    let progress = Progress::new("describe", todo.len() as u64, ctx.quiet);
    let resources = args.opts.resources(None)?;
    let failures: Mutex<Vec<(PathBuf, Failure)>> = Mutex::new(Vec::new());
    let done = AtomicUsize::new(0);
    let one = |(file, out): &(PathBuf, PathBuf)| {
        let t = Instant::now();
        let result = load_and_describe(file, &cfg, &resources).and_then(|d| {
            // Written under a temporary name and renamed, so an interrupted run never leaves a
            // partial file that a rerun would take as finished.
            let tmp = out.with_extension(format!("{ext}.part"));
            write_descriptor(&tmp, &d, csv)?;
            std::fs::rename(&tmp, out)
                .map_err(|e| Failure::input(format!("{}: {e}", out.display())))
        });
        match result {
            Ok(()) => {
                done.fetch_add(1, Ordering::Relaxed);
                progress.step(&format!(
                    "{} ({:.1} s)",
                    file.display(),
                    t.elapsed().as_secs_f64()
                ));
            }
            Err(f) => {
                progress.step(&format!("{}: FAILED: {}", file.display(), f.message));
                failures
                    .lock()
                    .unwrap_or_else(|p| p.into_inner())
                    .push((file.clone(), f));
            }
        }
    };
    if args.jobs > 1 {
        use rayon::prelude::*;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(args.jobs)
            .build()
            .map_err(|e| Failure::input(format!("thread pool: {e}")))?;
        pool.install(|| todo.par_iter().for_each(one));
    } else {
        todo.iter().for_each(one);
    }
    progress.finish();
    let failures = failures.into_inner().unwrap_or_else(|p| p.into_inner());
    let done = done.into_inner();
    if args.json {
        println!(
            "{}",
            json!({
                "folder": dir.display().to_string(),
                "out": args.out.display().to_string(),
                "shard": format!("{shard}/{shards}"),
                "described": done,
                "skipped_existing": skipped.len(),
                "failed": failures.iter().map(|(f, e)| json!({"file": f.display().to_string(), "error": e.message})).collect::<Vec<_>>(),
                "seconds": t0.elapsed().as_secs_f64(),
            })
        );
    }
    if !ctx.quiet {
        eprintln!(
            "{}: shard {shard}/{shards}: {done} described, {} already done, {} failed, into {} ({:.1} s)",
            dir.display(),
            skipped.len(),
            failures.len(),
            args.out.display(),
            t0.elapsed().as_secs_f64()
        );
    }
    match failures.iter().map(|(_, f)| f.code).max() {
        None => Ok(()),
        Some(code) => Err(Failure {
            code,
            message: format!(
                "{} of {} meshes failed, first: {}: {}",
                failures.len(),
                todo.len(),
                failures[0].0.display(),
                failures[0].1.message
            ),
        }),
    }
}
