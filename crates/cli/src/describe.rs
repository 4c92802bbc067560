//! `asmw describe`: per-vertex descriptors of a mesh to .npy or .csv.

use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use asmw_descriptor::{describe, AngleRange, DescriptorConfig, DescriptorError, DescriptorKind};
use asmw_mesh::io::read_mesh;
use asmw_mesh::RepairOptions;

use crate::{npy, Failure};

#[derive(clap::Args)]
pub struct DescribeArgs {
    /// Mesh file (.off, .obj, .ply).
    mesh: PathBuf,
    /// asmwd, hks, wks, sgws or ahks.
    #[arg(long, default_value = "asmwd")]
    descriptor: String,
    /// Output file: .npy (float64, N×D) or .csv (header of column names).
    #[arg(long)]
    out: PathBuf,
    /// Eigenpairs per operator.
    #[arg(long, default_value_t = 200)]
    k: usize,
    /// Anisotropy α; several as a comma-separated list (ASMWD stacks one block set per α).
    #[arg(long, default_value = "10")]
    alpha: String,
    /// Number of angles L.
    #[arg(long, default_value_t = 8)]
    angles: usize,
    /// Wavelet scales J (ASMWD).
    #[arg(long, default_value_t = 5)]
    scales: usize,
    /// e_low = λ_max / λ_min of the wavelet scales (default: 100 for ASMWD, 20 for SGWS).
    #[arg(long)]
    e_low: Option<f64>,
    /// half: L distinct angles in [0, π); full: the paper's L angles in [0, 2π).
    #[arg(long, default_value = "half")]
    angle_range: String,
    /// Use the paper's a_i delta normalisation instead of the intrinsic one.
    #[arg(long)]
    area_weighted_delta: bool,
    /// Threads for the distinct operators (0: all).
    #[arg(long, default_value_t = 0)]
    threads: usize,
}

pub fn run(args: &DescribeArgs) -> Result<(), Failure> {
    let t0 = Instant::now();
    let kind = DescriptorKind::parse(&args.descriptor).ok_or_else(|| {
        Failure::input(format!(
            "unknown descriptor {:?} (asmwd, hks, wks, sgws, ahks)",
            args.descriptor
        ))
    })?;
    let alphas: Vec<f64> = args
        .alpha
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| Failure::input(format!("--alpha {:?}: expected numbers", args.alpha)))?;
    let angle_range = match args.angle_range.as_str() {
        "half" => AngleRange::Half,
        "full" => AngleRange::Full,
        other => {
            return Err(Failure::input(format!(
                "--angle-range {other:?}: expected half or full"
            )))
        }
    };
    let ext = args
        .out
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    if ext != "npy" && ext != "csv" {
        return Err(Failure::input(format!(
            "{}: --out must end in .npy or .csv",
            args.out.display()
        )));
    }
    let loaded = read_mesh(&args.mesh, &RepairOptions::default()).map_err(Failure::input)?;
    let t_load = t0.elapsed();
    let mut cfg = DescriptorConfig::new(kind);
    cfg.k = args.k;
    cfg.alphas = alphas;
    cfg.angles = args.angles;
    cfg.angle_range = angle_range;
    cfg.scales.count = args.scales;
    if let Some(e) = args.e_low {
        cfg.scales.e_low = e;
    }
    cfg.threads = args.threads;
    if args.area_weighted_delta {
        cfg.delta = asmw_wavelet::DeltaNormalisation::AreaWeighted;
    }
    let d = describe(&loaded.mesh, &cfg).map_err(|e| match e {
        DescriptorError::Config(_) | DescriptorError::Operator(_) | DescriptorError::Wavelet(_) => {
            Failure::input(format!("{}: {e}", args.mesh.display()))
        }
        _ => Failure::numerical(format!("{}: {e}", args.mesh.display())),
    })?;
    let t_write = Instant::now();
    let rows = loaded.report.file_to_mesh();
    let cols = d.values.ncols();
    let value = |r: usize, c: usize| match rows[r] {
        Some(v) => d.values[(v as usize, c)],
        None => f64::NAN,
    };
    let write_err =
        |e: std::io::Error| Failure::input(format!("{}: cannot write: {e}", args.out.display()));
    if ext == "npy" {
        npy::write_f64(&args.out, rows.len(), cols, value).map_err(write_err)?;
    } else {
        let mut out = std::io::BufWriter::new(std::fs::File::create(&args.out).map_err(write_err)?);
        writeln!(out, "{}", d.columns.join(",")).map_err(write_err)?;
        for r in 0..rows.len() {
            let line: Vec<String> = (0..cols).map(|c| format!("{:e}", value(r, c))).collect();
            writeln!(out, "{}", line.join(",")).map_err(write_err)?;
        }
        out.flush().map_err(write_err)?;
    }
    let ms = |t: std::time::Duration| t.as_secs_f64() * 1e3;
    let removed = rows.len() - loaded.mesh.vertex_count();
    eprintln!(
        "{}: {} {} x {} ({} operators solved){}",
        args.mesh.display(),
        kind.name(),
        rows.len(),
        cols,
        d.operators_solved,
        if removed > 0 {
            format!("; {removed} vertices removed by repair have NaN rows")
        } else {
            String::new()
        }
    );
    eprintln!(
        "time: load {:.1} ms, frames {:.1} ms, operators {:.1} ms, eigensolver {:.1} ms, transform {:.1} ms, write {:.1} ms, total {:.1} ms",
        ms(t_load),
        ms(d.timings.frames),
        ms(d.timings.operators),
        ms(d.timings.eigensolver),
        ms(d.timings.transform),
        ms(t_write.elapsed()),
        ms(t0.elapsed())
    );
    Ok(())
}
