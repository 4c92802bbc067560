//! `cargo xtask bench-warm`: the ALBO operators of one mesh (θ = lπ/L, one α) solved cold, each
//! from a random start block, and warm, each from random combinations of the previous angle's
//! eigenvectors (`EigenSolver::solve_from`); solves and seconds per operator, and how far the
//! warm pairs are from the cold ones.

use std::process::ExitCode;
use std::time::Instant;

use asmw_eigs::{EigenPairs, EigenSolver, EigsConfig, Mass};
use asmw_mesh::{io, CurvatureFrames, CurvatureOptions, RepairOptions, TriMesh, VertexAreas};
use asmw_operator::{Albo, AlboAssembler, MassMatrix, Stiffness};

use crate::bench_maps::number;

struct Args {
    mesh: Option<String>,
    k: usize,
    alpha: f64,
    angles: usize,
    tol: f64,
    rounds: usize,
}

fn parse(args: &[String]) -> Result<Args, String> {
    let mut a = Args {
        mesh: None,
        k: 200,
        alpha: 10.0,
        angles: 8,
        tol: EigsConfig::default().tol,
        rounds: 2,
    };
    let mut it = args.iter();
    while let Some(flag) = it.next() {
        match flag.as_str() {
            "--mesh" => a.mesh = Some(it.next().ok_or("--mesh needs a mesh file")?.clone()),
            "--k" => a.k = number(it.next(), |k| k > 0, "--k needs a positive integer")?,
            "--alpha" => {
                a.alpha = number(
                    it.next(),
                    |x: f64| x.is_finite() && x >= 0.0,
                    "--alpha needs a number >= 0",
                )?
            }
            "--angles" => {
                a.angles = number(it.next(), |l| l >= 2, "--angles needs an integer >= 2")?
            }
            "--tol" => {
                a.tol = number(
                    it.next(),
                    |x: f64| x.is_finite() && x > 0.0,
                    "--tol needs a positive number",
                )?
            }
            "--rounds" => {
                a.rounds = number(it.next(), |r| r > 0, "--rounds needs a positive integer")?
            }
            other => return Err(format!("bench-warm: unknown argument {other}")),
        }
    }
    Ok(a)
}

/// The largest relative eigenvalue difference (the null eigenvalue's relative to 1e-6 λ_k), and
/// the largest residual of the warm vectors' projection onto the cold span,
/// `‖φ − Φ Φᵀ M φ‖_M` (both M-orthonormal).
fn agreement(cold: &EigenPairs, warm: &EigenPairs, mass: &[f64]) -> (f64, f64) {
    let top = cold.values.last().copied().unwrap_or(1.0).abs();
    let values = cold
        .values
        .iter()
        .zip(&warm.values)
        .map(|(c, w)| (c - w).abs() / c.abs().max(1e-6 * top).max(f64::MIN_POSITIVE))
        .fold(0.0, f64::max);
    let (n, k) = (cold.vectors.nrows(), cold.len().min(warm.len()));
    let mut span = 0.0f64;
    for j in 0..k {
        let w = warm.vectors.col(j);
        let mut rest: Vec<f64> = (0..n).map(|i| w[i]).collect();
        for c in 0..k {
            let v = cold.vectors.col(c);
            let dot: f64 = (0..n).map(|i| v[i] * mass[i] * w[i]).sum();
            for (i, r) in rest.iter_mut().enumerate() {
                *r -= dot * v[i];
            }
        }
        let norm: f64 = rest
            .iter()
            .zip(mass)
            .map(|(r, m)| m * r * r)
            .sum::<f64>()
            .sqrt();
        span = span.max(norm);
    }
    (values, span)
}

fn load(path: Option<&str>) -> Result<(TriMesh, String), String> {
    match path {
        Some(p) => io::read_mesh(p, &RepairOptions::default())
            .map(|m| (m.mesh, p.to_string()))
            .map_err(|e| e.to_string()),
        None => Ok(crate::bench_eigs::base_mesh()),
    }
}

pub fn run(args: &[String]) -> ExitCode {
    let a = match parse(args) {
        Ok(a) => a,
        Err(e) => {
            eprintln!("{e}\nusage: cargo xtask bench-warm [--mesh FILE] [--k K] [--alpha A] [--angles L] [--tol T] [--rounds R]");
            return ExitCode::from(2);
        }
    };
    let (mesh, label) = match load(a.mesh.as_deref()) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("bench-warm: {e}");
            return ExitCode::from(2);
        }
    };
    let frames = CurvatureFrames::compute(&mesh, &CurvatureOptions::default());
    let assembler = match AlboAssembler::new(&mesh, &frames) {
        Ok(x) => x,
        Err(e) => {
            eprintln!("bench-warm: {label}: {e}");
            return ExitCode::from(2);
        }
    };
    let thetas: Vec<f64> = (0..a.angles)
        .map(|l| l as f64 * std::f64::consts::PI / a.angles as f64)
        .collect();
    let operators: Vec<Stiffness> = match thetas
        .iter()
        .map(|&t| Albo::new(a.alpha, t).map(|albo| assembler.stiffness(&albo)))
        .collect::<Result<_, _>>()
    {
        Ok(o) => o,
        Err(e) => {
            eprintln!("bench-warm: {e}");
            return ExitCode::from(2);
        }
    };
    let mass = MassMatrix::new(&mesh, VertexAreas::MixedVoronoi);
    let diag = mass.diagonal();
    let cfg = EigsConfig {
        k: a.k,
        tol: a.tol,
        ..EigsConfig::default()
    };
    let (model, simd) = crate::bench_maps::cpu();
    println!(
        "{label}: {} vertices, K = {}, alpha = {}, {} angles, tol {:e}; {model} ({simd}), one thread",
        mesh.vertex_count(),
        a.k,
        a.alpha,
        a.angles,
        a.tol
    );
    // Per operator, over the rounds: (cold seconds, warm seconds), the solves of each.
    let count = operators.len();
    let mut cold_s = vec![f64::INFINITY; count];
    let mut warm_s = vec![f64::INFINITY; count];
    let mut cold_solves = vec![0usize; count];
    let mut warm_solves = vec![0usize; count];
    let mut worst = (0.0f64, 0.0f64);
    for _ in 0..a.rounds {
        // Cold and warm alternate operator by operator, each with its own solver carrying its
        // symbolic analysis and shift hint along the angles, as a describe's thread does.
        let mut cold_solver = EigenSolver::new(cfg.clone());
        let mut warm_solver = EigenSolver::new(cfg.clone());
        let mut previous: Option<EigenPairs> = None;
        for (l, b) in operators.iter().enumerate() {
            let mass = Mass::Diagonal(diag);
            let t = Instant::now();
            let cold = cold_solver.solve(b.as_faer(), mass);
            let cs = t.elapsed().as_secs_f64();
            let t = Instant::now();
            let warm = match &previous {
                Some(p) => warm_solver.solve_from(b.as_faer(), mass, p.vectors.as_ref()),
                None => warm_solver.solve(b.as_faer(), mass),
            };
            let ws = t.elapsed().as_secs_f64();
            let (cold, warm) = match (cold, warm) {
                (Ok(c), Ok(w)) => (c, w),
                (Err(e), _) | (_, Err(e)) => {
                    eprintln!("bench-warm: a solve at theta {}: {e}", thetas[l]);
                    return ExitCode::from(3);
                }
            };
            cold_s[l] = cold_s[l].min(cs);
            cold_solves[l] = cold.operator_applications;
            warm_s[l] = warm_s[l].min(ws);
            warm_solves[l] = warm.operator_applications;
            let (dv, ds) = agreement(&cold, &warm, diag);
            worst = (worst.0.max(dv), worst.1.max(ds));
            previous = Some(warm);
        }
    }
    println!(
        "{:>8} {:>12} {:>12} {:>10} {:>10}",
        "theta", "cold solves", "warm solves", "cold s", "warm s"
    );
    for l in 0..count {
        println!(
            "{:>8.4} {:>12} {:>12} {:>10.3} {:>10.3}",
            thetas[l], cold_solves[l], warm_solves[l], cold_s[l], warm_s[l]
        );
    }
    let (cs, ws): (usize, usize) = (cold_solves[1..].iter().sum(), warm_solves[1..].iter().sum());
    let (ct, wt): (f64, f64) = (cold_s[1..].iter().sum(), warm_s[1..].iter().sum());
    println!(
        "warm-started operators ({}): {cs} solves cold, {ws} warm; {ct:.3} s cold, {wt:.3} s warm (best of {} rounds); \
         warm against cold: eigenvalues within {:.1e} (relative), vectors within {:.1e} of the cold span",
        count - 1,
        a.rounds,
        worst.0,
        worst.1
    );
    ExitCode::SUCCESS
}
