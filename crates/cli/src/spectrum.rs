//! `asmw spectrum`: the ALBO eigenpairs of a mesh.

use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use asmw_eigs::{EigenSolver, EigsConfig, Mass, RefineSolves, Target, Threads};
use asmw_mesh::{CurvatureFrames, CurvatureOptions, VertexAreas};
use asmw_operator::{Albo, AlboAssembler, MassMatrix};

use crate::{npy, Failure};

#[derive(clap::Args)]
pub struct SpectrumArgs {
    /// Mesh file (.off, .obj, .ply).
    mesh: PathBuf,
    /// Number of eigenpairs (the smallest).
    #[arg(long, default_value_t = 200)]
    k: usize,
    /// Anisotropy α ≥ 0 (0: the cotangent Laplacian).
    #[arg(long, default_value_t = 0.0)]
    alpha: f64,
    /// Angle θ in radians.
    #[arg(long, default_value_t = 0.0)]
    theta: f64,
    /// Write the eigenvalues here (one per line, ascending) instead of to stdout.
    #[arg(long)]
    values: Option<PathBuf>,
    /// Write the eigenvectors here as an N×K float64 .npy (A-orthonormal; rows in the file's
    /// vertex numbering, NaN for vertices removed by repair).
    #[arg(long)]
    vectors: Option<PathBuf>,
    /// Convergence tolerance of the eigensolver (with the polish: residuals at the rounding
    /// floor, as scipy's eigsh gives them; 1e-12 without it is ~20 % faster at K = 200, with
    /// residuals ~50× larger).
    #[arg(long, default_value_t = 1e-14)]
    tol: f64,
    /// Finish with Rayleigh–Ritz steps of (B, A) on (B − σ₀A)⁻¹AΦ (a Cholesky below the
    /// spectrum; on by default, this flag is kept for older scripts).
    #[arg(long, overrides_with = "no_polish")]
    polish: bool,
    /// Skip the polish: residuals of ~1e-13 instead of ~1e-15, 20–30 % faster at K = 200.
    #[arg(long, overrides_with = "polish")]
    no_polish: bool,
    /// Iterative refinement of the eigensolver's solves: `auto` when their measured backward
    /// error exceeds --tol (large meshes), `always`, or `never`.
    #[arg(long, value_enum, default_value_t = Refine::Auto)]
    refine: Refine,
    /// Threads (1: sequential).
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Barycentric instead of mixed Voronoi vertex areas.
    #[arg(long)]
    barycentric: bool,
}

/// `--refine`.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum Refine {
    Auto,
    Always,
    Never,
}

pub fn run(args: &SpectrumArgs) -> Result<(), Failure> {
    let t0 = Instant::now();
    let loaded = crate::load_mesh(&args.mesh)?;
    let mesh = &loaded.mesh;
    let t_load = t0.elapsed();
    let albo = Albo::new(args.alpha, args.theta).map_err(Failure::input)?;
    if args.k == 0 || args.k > mesh.vertex_count() {
        return Err(Failure::input(format!(
            "{}: --k {} must be between 1 and the vertex count {}",
            args.mesh.display(),
            args.k,
            mesh.vertex_count()
        )));
    }
    let t1 = Instant::now();
    let frames = CurvatureFrames::compute(mesh, &CurvatureOptions::default());
    let t_frames = t1.elapsed();
    let t2 = Instant::now();
    let rule = if args.barycentric {
        VertexAreas::Barycentric
    } else {
        VertexAreas::MixedVoronoi
    };
    let mass = MassMatrix::new(mesh, rule);
    let b = AlboAssembler::new(mesh, &frames)
        .map_err(Failure::input)?
        .stiffness(&albo);
    let t_operator = t2.elapsed();
    let t3 = Instant::now();
    let cfg = EigsConfig {
        k: args.k,
        target: Target::Smallest,
        tol: args.tol,
        polish: !args.no_polish,
        refine: match args.refine {
            Refine::Auto => RefineSolves::Auto,
            Refine::Always => RefineSolves::Always,
            Refine::Never => RefineSolves::Never,
        },
        threads: if args.threads <= 1 {
            Threads::Sequential
        } else {
            Threads::Rayon(args.threads)
        },
        ..Default::default()
    };
    // Inputs were checked above: what the solver refuses now is numerical.
    let pairs = EigenSolver::new(cfg)
        .solve(b.as_faer(), Mass::Diagonal(mass.diagonal()))
        .map_err(|e| Failure::numerical(format!("{}: {e}", args.mesh.display())))?;
    let t_eigs = t3.elapsed();
    let t4 = Instant::now();
    let mut text = String::with_capacity(24 * pairs.len());
    for v in &pairs.values {
        text.push_str(&format!("{v:.17e}\n"));
    }
    match &args.values {
        Some(p) => std::fs::write(p, text)
            .map_err(|e| Failure::input(format!("{}: cannot write: {e}", p.display())))?,
        None => {
            let mut out = std::io::stdout().lock();
            let _ = out.write_all(text.as_bytes());
        }
    }
    if let Some(p) = &args.vectors {
        let file_rows = loaded.report.file_to_mesh();
        npy::write_f64(p, file_rows.len(), pairs.len(), |r, c| match file_rows[r] {
            Some(v) => pairs.vectors[(v as usize, c)],
            None => f64::NAN,
        })
        .map_err(|e| Failure::input(format!("{}: cannot write: {e}", p.display())))?;
    }
    let t_write = t4.elapsed();
    let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
    eprintln!(
        "{}: {} vertices, k = {}, alpha = {}, theta = {}",
        args.mesh.display(),
        mesh.vertex_count(),
        args.k,
        albo.alpha(),
        albo.theta()
    );
    eprintln!(
        "time: load {:.1} ms, frames {:.1} ms, operator {:.1} ms, eigensolver {:.1} ms ({} solves{}, {} restarts, polish steps {}, repaired {}, shift {:.6e} with {} of the values below it), write {:.1} ms, total {:.1} ms",
        ms(t_load),
        ms(t_frames),
        ms(t_operator),
        ms(t_eigs),
        pairs.operator_applications,
        if pairs.refined { " (refined)" } else { "" },
        pairs.restarts,
        pairs.polish_steps,
        pairs.repaired_pairs,
        pairs.sigma,
        pairs.values.iter().filter(|&&v| v < pairs.sigma).count(),
        ms(t_write),
        ms(t0.elapsed())
    );
    eprintln!(
        "largest relative residual |B phi - lambda A phi| / (|B|_1 |phi|): {:.2e}",
        pairs.max_relative_residual()
    );
    let removed = loaded.report.removed_vertex_count();
    if removed > 0 {
        eprintln!("note: {removed} vertices removed by repair have NaN rows");
    }
    Ok(())
}
