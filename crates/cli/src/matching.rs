//! `asmw match`: a vertex-to-vertex map between two meshes — nearest neighbours in descriptor
//! space, refined by default through functional maps (`--refine`) — one line per source vertex
//! in the files' numbering.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde_json::json;

use asmw_descriptor::{lbo_basis, DescriptorConfig};
use asmw_match::{
    dense_map, Basis, FitOptions, MapShape, PipelineOptions, Refinement, ZoomOutOptions,
};
use asmw_wavelet::Spectrum;

use crate::options::{describe_failure, load_and_describe, Described, DescriptorOpts};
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
    /// Keep only mutual nearest neighbours (the others are written as NaN; implies
    /// `--refine none`).
    #[arg(long)]
    mutual: bool,
    /// How the map is made: none (nearest neighbours in descriptor space), fmap (a functional
    /// map fitted to the descriptors), zoomout (ZoomOut from the nearest neighbours),
    /// fmap-zoomout (ZoomOut from the fitted map), discrete (the discrete optimisation with
    /// the descriptors in every step), oriented (fmap-zoomout, then the regions it reflects
    /// sent through the target's symmetry and ZoomOut rerun, kept where the unsupervised
    /// score falls), both-ways (oriented in each direction, the map with the lower score
    /// kept; the default: more accurate than oriented on every collection measured, in 2–3
    /// times its time) or best (ZoomOut, the discrete optimisation, oriented both ways and two
    /// more maps from the other direction, the lowest score kept and repaired; the most
    /// accurate, at about twice the time of both-ways) or bcicp (both-ways' map where its score says it
    /// is solved, otherwise BCICP: the pair's maps in both directions refined together, from
    /// the fitted map's and from the nearest neighbours' maps, the lower score kept; for shapes
    /// that are not isometric; meshes of at most 20 000 vertices).
    #[arg(long, default_value = "both-ways", value_parser = parse_refinement)]
    refine: Refinement,
    /// ZoomOut / discrete optimisation: size of the first functional map.
    #[arg(long, default_value_t = 20)]
    k_init: usize,
    /// ZoomOut / discrete optimisation: size of the last functional map.
    #[arg(long, default_value_t = 100)]
    k_final: usize,
    /// ZoomOut / discrete optimisation: basis functions added per iteration.
    #[arg(long, default_value_t = 5)]
    step: usize,
    /// The functional-map fit's size (k × k).
    #[arg(long, default_value_t = asmw_match::fit::FIT_SIZE)]
    k_fit: usize,
    /// `both-ways`: the second opinion's fit size (k × k), fitted the other way when the map
    /// scores as possibly wrong on a near-isometric pair (0: off).
    #[arg(long, default_value_t = asmw_match::SecondFit::default().k)]
    second_fit: usize,
    /// `both-ways`: a forward map scoring below this (and not in doubt) is kept without running
    /// the reverse direction (0: both directions on every pair).
    #[arg(long, default_value_t = PipelineOptions::default().trust)]
    trust: f64,
    /// `both-ways`: no third opinion (ZoomOut from the nearest-neighbour map, in each
    /// direction) for a map in doubt.
    #[arg(long)]
    no_nearest_opinion: bool,
    /// `both-ways`: no fourth opinion (the discrete optimisation) for a map still in doubt
    /// after the third.
    #[arg(long)]
    no_discrete_opinion: bool,
    /// `both-ways`: no joint choice (a map in doubt chosen with the map it implies the other
    /// way, by the product of their scores).
    #[arg(long)]
    no_joint_choice: bool,
    /// `both-ways`: a map scoring above this is in doubt, and asks the second, third and fourth
    /// opinions and the joint choice.
    #[arg(long, default_value_t = PipelineOptions::default().doubt)]
    doubt: f64,
    /// The fit's orientation-term weight, relative to the other terms (0: off).
    #[arg(long, default_value_t = asmw_match::pipeline::ORIENTATION_WEIGHT)]
    orientation_weight: f64,
    /// Farthest-point samples per shape for the intermediate iterations (0: every vertex).
    #[arg(long, default_value_t = 2000)]
    samples: usize,
    /// `bcicp`: BCICP's iterations (each refits both functional maps and repairs both maps).
    #[arg(long, default_value_t = asmw_match::BcicpOptions::default().iterations)]
    bcicp_iterations: usize,
    /// `bcicp`: a map in doubt whose `both-ways` map scores below this is also refined from
    /// `both-ways`' own two maps (0: never).
    #[arg(long, default_value_t = PipelineOptions::default().bcicp_polish_below)]
    bcicp_polish_below: f64,
    /// Coarse-to-fine matching: a shape with more than --coarse-above vertices is decimated to
    /// this many, the pipeline runs on the coarse shapes and its functional map is read off
    /// once at full resolution (0: every shape at full resolution).
    #[arg(long, default_value_t = asmw_match::Coarse::default().vertices)]
    coarse: usize,
    /// Coarse-to-fine matching's threshold in vertices.
    #[arg(long, default_value_t = asmw_match::Coarse::default().above)]
    coarse_above: usize,
    /// Also write every candidate map that `both-ways` or `best` chose from into this folder
    /// (created if missing), one NAME.txt per candidate in --out's format (with --one-based),
    /// to look at with `asmw viz map`; --json gives each its score and file. (Shapes matched
    /// coarse to fine have their candidates lifted from the coarse shapes to every vertex,
    /// while --out is read off at full resolution.)
    #[arg(long)]
    candidates: Option<PathBuf>,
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

/// A borrowed basis of a computed spectrum.
fn view(s: Option<&Spectrum>) -> Result<Option<Basis<'_>>, Failure> {
    s.map(|sp| Basis::new(sp.values(), sp.vectors().as_ref(), sp.mass()))
        .transpose()
        .map_err(|e| Failure::numerical(e.to_string()))
}

fn parse_refinement(s: &str) -> Result<Refinement, String> {
    Refinement::parse(s).ok_or_else(|| format!("unknown refinement {s:?}: {}", Refinement::names()))
}

/// The isotropic eigenbasis the refinements work in (k pairs, the descriptors' mass rule).
fn eigenbasis(
    path: &Path,
    d: &Described,
    k: usize,
    cfg: &DescriptorConfig,
) -> Result<Spectrum, Failure> {
    let n = d.loaded.mesh.vertex_count();
    if k > n {
        return Err(Failure::input(format!(
            "{}: the refinement needs {k} eigenpairs of a mesh with {n} vertices; lower --k-final / --k-fit",
            path.display()
        )));
    }
    lbo_basis(&d.loaded.mesh, k, cfg).map_err(|e| describe_failure(path, e))
}

impl MatchArgs {
    fn pipeline(&self) -> PipelineOptions {
        PipelineOptions {
            refinement: if self.mutual {
                Refinement::None
            } else {
                self.refine
            },
            fit: FitOptions {
                k_from: self.k_fit,
                k_to: self.k_fit,
                orientation_weight: self.orientation_weight,
                ..PipelineOptions::default().fit
            },
            zoomout: ZoomOutOptions {
                k_init: self.k_init,
                step: self.step,
                k_final: self.k_final,
                ..ZoomOutOptions::default()
            },
            second_fit: asmw_match::SecondFit {
                k: self.second_fit,
                ..Default::default()
            },
            trust: self.trust,
            nearest_opinion: !self.no_nearest_opinion,
            discrete_opinion: !self.no_discrete_opinion,
            joint_choice: !self.no_joint_choice,
            doubt: self.doubt,
            samples: (self.samples > 0).then_some(self.samples),
            coarse: asmw_match::Coarse::sized(self.coarse, self.coarse_above),
            bcicp: asmw_match::BcicpOptions {
                iterations: self.bcicp_iterations,
                ..Default::default()
            },
            bcicp_polish_below: self.bcicp_polish_below,
            ..PipelineOptions::default()
        }
    }
}

pub fn run(args: &MatchArgs, ctx: &Ctx) -> Result<(), Failure> {
    let t0 = Instant::now();
    let cfg = args.opts.config()?;
    let pipeline = args.pipeline();
    // Bad refinement options are refused before the descriptors are computed.
    pipeline
        .check()
        .map_err(|e| Failure::input(e.to_string()))?;
    if let Some(dir) = &args.candidates {
        if !matches!(
            pipeline.refinement,
            Refinement::BothWays | Refinement::Best | Refinement::Bcicp
        ) {
            return Err(Failure::input(format!(
                "--candidates: only both-ways, best and bcicp choose among candidate maps, not {}",
                pipeline.refinement.name()
            )));
        }
        std::fs::create_dir_all(dir).map_err(|e| {
            Failure::input(format!("{}: cannot create the folder: {e}", dir.display()))
        })?;
    }
    let resources = args.opts.resources(None)?;
    let src = load_and_describe(&args.source, &cfg, &resources)?;
    let tgt = load_and_describe(&args.target, &cfg, &resources)?;
    let t_basis = Instant::now();
    let bases = if pipeline.refinement.needs_basis() {
        let k = args.k_final.max(args.k_fit);
        Some((
            eigenbasis(&args.source, &src, k, &cfg)?,
            eigenbasis(&args.target, &tgt, k, &cfg)?,
        ))
    } else {
        None
    };
    let basis_time = t_basis.elapsed();
    let t_match = Instant::now();
    let (s_desc, t_desc) = (
        src.descriptor.values.as_ref(),
        tgt.descriptor.values.as_ref(),
    );
    let bad = |e: asmw_match::MatchError| Failure::input(e.to_string());
    let mirror = asmw_descriptor::mirror_columns(&cfg);
    let mut stages = Vec::new();
    let mut candidates = Vec::new();
    let nearest: Vec<Option<usize>> = if args.mutual {
        asmw_match::mutual_nearest(s_desc, t_desc).map_err(bad)?
    } else {
        let dense = dense_map(
            &MapShape {
                mesh: &src.loaded.mesh,
                basis: view(bases.as_ref().map(|b| &b.0))?,
                descriptors: s_desc,
                mirror: Some(&mirror),
                symmetry: None,
            },
            &MapShape {
                mesh: &tgt.loaded.mesh,
                basis: view(bases.as_ref().map(|b| &b.1))?,
                descriptors: t_desc,
                mirror: Some(&mirror),
                symmetry: None,
            },
            &pipeline,
        )
        .map_err(|e| match e {
            asmw_match::MatchError::Numerical(_) => Failure::numerical(e.to_string()),
            _ => Failure::input(e.to_string()),
        })?;
        stages = dense.stages;
        candidates = dense
            .candidates
            .into_iter()
            .map(|c| (c.name, c.score, c.map))
            .collect();
        dense.map.into_iter().map(Some).collect()
    };
    let matching = t_match.elapsed();
    let map = file_map(&src, &tgt, &nearest);
    write_map(&args.out, &map, args.one_based)?;
    // Each candidate's file, where --candidates asks for them.
    let mut files: Vec<Option<String>> = vec![None; candidates.len()];
    if let Some(dir) = &args.candidates {
        for ((name, _, cand), file) in candidates.iter().zip(&mut files) {
            let path = dir.join(format!("{name}.txt"));
            let m: Vec<Option<usize>> = cand.iter().map(|&t| Some(t)).collect();
            write_map(&path, &file_map(&src, &tgt, &m), args.one_based)?;
            *file = Some(path.display().to_string());
        }
    }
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
                "repairs": {"source": src.loaded.report.repairs.iter().map(|r| r.to_string()).collect::<Vec<_>>(),
                            "target": tgt.loaded.report.repairs.iter().map(|r| r.to_string()).collect::<Vec<_>>()},
                "warnings": {"source": src.loaded.report.messages(), "target": tgt.loaded.report.messages()},
                "out": args.out.display().to_string(),
                "descriptor": cfg.kind.name(),
                "refine": pipeline.refinement.name(),
                "candidates": candidates.iter().zip(&files).map(|((name, score, _), file)| json!({"name": name, "score": score, "file": file})).collect::<Vec<_>>(),
                "source_vertices": map.len(),
                "target_vertices": tgt.loaded.report.file_vertex_count,
                "unmatched_source_vertices": removed,
                "target_coverage": coverage,
                "one_based": args.one_based,
                "seconds": {"describe_source": src.descriptor.timings.total.as_secs_f64(),
                            "describe_target": tgt.descriptor.timings.total.as_secs_f64(),
                            "eigenbases": basis_time.as_secs_f64(),
                            "match": matching.as_secs_f64(), "total": t0.elapsed().as_secs_f64(),
                            "stages": stages.iter().map(|(name, d)| json!({"stage": name, "seconds": d.as_secs_f64()})).collect::<Vec<_>>()},
            })
        );
    }
    if !ctx.quiet {
        eprintln!(
            "{} -> {}: {} source vertices matched by {}{} to {} target vertices ({:.0}% of the target hit){}; map in {} ({}-based)",
            args.source.display(),
            args.target.display(),
            map.len() - removed,
            cfg.kind.name(),
            match pipeline.refinement {
                Refinement::None => String::new(),
                r => format!(" + {}", r.name()),
            },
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
        if ctx.verbose && !candidates.is_empty() {
            let scores: Vec<String> = candidates
                .iter()
                .map(|(name, score, _)| format!("{name} {score:.4}"))
                .collect();
            eprintln!(
                "kept {} of the candidates by their map score ({})",
                candidates[0].0,
                scores.join(", ")
            );
        }
        if ctx.verbose {
            let detail: Vec<String> = stages
                .iter()
                .map(|(name, d)| format!("{name} {:.3} s", d.as_secs_f64()))
                .collect();
            eprintln!(
                "time: describe source {:.2} s, target {:.2} s, eigenbases {:.2} s, map {:.3} s ({}), total {:.2} s",
                src.descriptor.timings.total.as_secs_f64(),
                tgt.descriptor.timings.total.as_secs_f64(),
                basis_time.as_secs_f64(),
                matching.as_secs_f64(),
                detail.join(", "),
                t0.elapsed().as_secs_f64()
            );
        }
    }
    Ok(())
}
