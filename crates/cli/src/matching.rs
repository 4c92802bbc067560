//! `asmw match`: a vertex-to-vertex map between two meshes by nearest neighbours in descriptor
//! space, one line per source vertex in the files' numbering.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde_json::json;

use crate::options::{load_and_describe, Described, DescriptorOpts};
use crate::{Ctx, Failure};

#[derive(clap::Args, Debug)]
pub struct MatchArgs {
    /// Source mesh (.off, .obj, .ply).
    source: PathBuf,
    /// Target mesh.
    target: PathBuf,
    /// Output map: line v is the target vertex matched to source vertex v ("NaN" for a source
    /// vertex removed by repair).
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    opts: DescriptorOpts,
    /// Write 1-based vertex numbers (MATLAB, the BCICP maps) instead of 0-based.
    #[arg(long)]
    one_based: bool,
    /// Keep only mutual nearest neighbours (the others are written as NaN).
    #[arg(long)]
    mutual: bool,
    /// Print a machine-readable summary on stdout.
    #[arg(long)]
    json: bool,
}

/// The map in file numbering: for each source file vertex, the target file vertex (None where
/// repair removed the source vertex).
pub fn file_map(src: &Described, tgt: &Described, nearest: &[Option<usize>]) -> Vec<Option<usize>> {
    src.loaded
        .report
        .file_to_mesh()
        .iter()
        .map(|m| {
            m.and_then(|m| nearest[m as usize])
                .map(|t| tgt.file_vertex(t))
        })
        .collect()
}

/// Writes a map, one line per source vertex.
pub fn write_map(path: &Path, map: &[Option<usize>], one_based: bool) -> Result<(), Failure> {
    let err = |e: std::io::Error| Failure::input(format!("{}: cannot write: {e}", path.display()));
    let mut out = std::io::BufWriter::new(std::fs::File::create(path).map_err(err)?);
    for m in map {
        match m {
            Some(t) => writeln!(out, "{}", t + usize::from(one_based)),
            None => writeln!(out, "NaN"),
        }
        .map_err(err)?;
    }
    out.flush().map_err(err)
}

pub fn run(args: &MatchArgs, ctx: &Ctx) -> Result<(), Failure> {
    let t0 = Instant::now();
    let cfg = args.opts.config()?;
    let src = load_and_describe(&args.source, &cfg)?;
    let tgt = load_and_describe(&args.target, &cfg)?;
    let t_match = Instant::now();
    let (s_desc, t_desc) = (
        src.descriptor.values.as_ref(),
        tgt.descriptor.values.as_ref(),
    );
    let nearest: Vec<Option<usize>> = if args.mutual {
        asmw_match::mutual_nearest(s_desc, t_desc)
    } else {
        asmw_match::nearest_neighbours(s_desc, t_desc).map(|v| v.into_iter().map(Some).collect())
    }
    .map_err(|e| Failure::input(e.to_string()))?;
    let matching = t_match.elapsed();
    let map = file_map(&src, &tgt, &nearest);
    write_map(&args.out, &map, args.one_based)?;
    let mut hit = vec![false; tgt.loaded.mesh.vertex_count()];
    for &t in nearest.iter().flatten() {
        hit[t] = true;
    }
    let coverage = hit.iter().filter(|&&h| h).count() as f64 / hit.len() as f64;
    let removed = map.iter().filter(|m| m.is_none()).count();
    let filtered = nearest.iter().filter(|m| m.is_none()).count();
    if args.json {
        println!(
            "{}",
            json!({
                "source": args.source.display().to_string(),
                "target": args.target.display().to_string(),
                "out": args.out.display().to_string(),
                "descriptor": cfg.kind.name(),
                "source_vertices": map.len(),
                "target_vertices": tgt.loaded.report.file_vertex_count,
                "unmatched_source_vertices": removed,
                "target_coverage": coverage,
                "one_based": args.one_based,
                "seconds": {"describe_source": src.descriptor.timings.total.as_secs_f64(),
                            "describe_target": tgt.descriptor.timings.total.as_secs_f64(),
                            "match": matching.as_secs_f64(), "total": t0.elapsed().as_secs_f64()},
            })
        );
    }
    if !ctx.quiet {
        eprintln!(
            "{} -> {}: {} source vertices matched by {} to {} target vertices ({:.0}% of the target hit){}; map in {} ({}-based)",
            args.source.display(),
            args.target.display(),
            map.len() - removed,
            cfg.kind.name(),
            tgt.loaded.report.file_vertex_count,
            100.0 * coverage,
            if removed > 0 {
                format!(
                    ", {} written as NaN ({filtered} not mutual, {} removed by repair)",
                    removed,
                    removed - filtered
                )
            } else {
                String::new()
            },
            args.out.display(),
            if args.one_based { 1 } else { 0 }
        );
        if ctx.verbose {
            eprintln!(
                "time: describe source {:.2} s, target {:.2} s, nearest neighbours {:.3} s, total {:.2} s",
                src.descriptor.timings.total.as_secs_f64(),
                tgt.descriptor.timings.total.as_secs_f64(),
                matching.as_secs_f64(),
                t0.elapsed().as_secs_f64()
            );
        }
    }
    Ok(())
}
