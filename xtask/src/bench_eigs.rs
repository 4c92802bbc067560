//! `cargo xtask bench-eigs`: asmw-eigs against scipy's `eigsh` (ARPACK + SuperLU), same
//! matrices, same machine, same run; one thread and two.

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use std::time::Instant;

use asmw_eigs::{EigenPairs, EigenSolver, EigsConfig, Mass, RefineSolves, Target, Threads};
use asmw_mesh::{
    io, primitives, CurvatureFrames, CurvatureOptions, RepairOptions, TriMesh, VertexAreas,
};
use asmw_operator::{Albo, AlboAssembler, MassMatrix, Stiffness};
use faer::sparse::{SparseColMat, SymbolicSparseColMat};

pub(crate) struct Problem {
    pub(crate) label: String,
    pub(crate) b: Stiffness,
    pub(crate) mass: MassMatrix,
}

pub(crate) fn base_mesh() -> (TriMesh, String) {
    let faust = crate::default_datasets().join("FAUST_r/tr_reg_000.off");
    if let Ok(m) = io::read_mesh(&faust, &RepairOptions::default()) {
        return (m.mesh, "FAUST_r tr_reg_000".into());
    }
    (
        primitives::torus(2.0, 0.6, 100, 50).expect("torus"),
        "torus 100x50".into(),
    )
}

fn problem(mesh: &TriMesh, label: String) -> Problem {
    let frames = CurvatureFrames::compute(mesh, &CurvatureOptions::default());
    let b = AlboAssembler::new(mesh, &frames)
        .expect("assembler")
        .stiffness(&Albo::isotropic());
    Problem {
        label,
        b,
        mass: MassMatrix::new(mesh, VertexAreas::MixedVoronoi),
    }
}

fn write_le<T: Copy>(path: &Path, data: &[T], bytes: impl Fn(T) -> [u8; 8]) -> std::io::Result<()> {
    let mut out = Vec::with_capacity(8 * data.len());
    for &x in data {
        out.extend_from_slice(&bytes(x));
    }
    std::fs::write(path, out)
}

pub(crate) fn export(p: &Problem, dir: &Path) -> std::io::Result<()> {
    let m = p.b.as_faer();
    let s = m.symbolic();
    write_le(&dir.join("indptr.bin"), s.col_ptr(), |x: usize| {
        (x as u64).to_le_bytes()
    })?;
    write_le(&dir.join("indices.bin"), s.row_idx(), |x: usize| {
        (x as u64).to_le_bytes()
    })?;
    write_le(&dir.join("data.bin"), m.val(), f64::to_le_bytes)?;
    write_le(&dir.join("mass.bin"), p.mass.diagonal(), f64::to_le_bytes)?;
    std::fs::write(dir.join("meta.json"), format!("{{\"n\": {}}}", p.b.dim()))
}

fn read_le(path: &Path) -> std::io::Result<Vec<[u8; 8]>> {
    let bytes = std::fs::read(path)?;
    Ok(bytes
        .chunks_exact(8)
        .map(|c| c.try_into().unwrap_or([0; 8]))
        .collect())
}

fn orthogonality(pairs: &EigenPairs, mass: &[f64]) -> f64 {
    let k = pairs.len();
    let v = &pairs.vectors;
    let mut worst: f64 = 0.0;
    for i in 0..k {
        for j in 0..=i {
            let g: f64 = (0..v.nrows())
                .map(|r| v[(r, i)] * mass[r] * v[(r, j)])
                .sum();
            worst = worst.max((g - if i == j { 1.0 } else { 0.0 }).abs());
        }
    }
    worst
}

fn ours(p: &Problem, tuning: &EigsConfig, threads: Threads) -> Result<(f64, EigenPairs), String> {
    let cfg = EigsConfig {
        target: Target::Smallest,
        threads,
        ..tuning.clone()
    };
    let t = Instant::now();
    let pairs = EigenSolver::new(cfg)
        .solve(p.b.as_faer(), Mass::Diagonal(p.mass.diagonal()))
        .map_err(|e| e.to_string())?;
    Ok((t.elapsed().as_secs_f64(), pairs))
}

struct Peer {
    seconds: f64,
    residual: f64,
    orthogonality: f64,
}

fn scipy(dir: &Path, k: usize, threads: usize) -> Result<Peer, String> {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/eigsh_bench.py");
    let t = threads.to_string();
    let out = Command::new("python3")
        .arg(&script)
        .arg(dir)
        .arg(k.to_string())
        .env("OPENBLAS_NUM_THREADS", &t)
        .env("OMP_NUM_THREADS", &t)
        .env("MKL_NUM_THREADS", &t)
        // Older OpenBLAS workarounds slow a current numpy; unset both for a fair timing.
        .env_remove("OPENBLAS_CORETYPE")
        .env_remove("OPENBLAS_L2_SIZE")
        .output()
        .map_err(|e| format!("cannot run python3: {e}"))?;
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr)
            .lines()
            .last()
            .unwrap_or("failed")
            .to_string());
    }
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).map_err(|e| e.to_string())?;
    let get = |key: &str| {
        v[key]
            .as_f64()
            .ok_or_else(|| format!("no {key} in scipy output"))
    };
    Ok(Peer {
        seconds: get("seconds")?,
        residual: get("max_relative_residual")?,
        orthogonality: get("orthogonality")?,
    })
}

/// Whether the scipy peer runs (`peer`: not disabled), with the reason printed when not.
pub(crate) fn peer_status(peer: bool) -> Result<(), String> {
    let status = if peer {
        scipy_available()
    } else {
        Err("peer disabled (--no-peer)".into())
    };
    if let Err(why) = &status {
        eprintln!("note: {why}");
    }
    status
}

fn scipy_available() -> Result<(), String> {
    let ok = Command::new("python3")
        .args(["-c", "import scipy, numpy"])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    if ok {
        Ok(())
    } else {
        Err("python3 with scipy not found (pip install scipy): peer skipped".into())
    }
}

/// Peak resident memory (VmHWM) of a child that loads the exported problem and solves it.
/// (peak bytes, resident bytes before the measured solve, factor bytes) of the child.
fn child_peak_memory(dir: &Path, tuning: &EigsConfig) -> Option<(u64, u64, u64)> {
    let exe = std::env::current_exe().ok()?;
    let out = Command::new(exe)
        .arg("bench-eigs-child")
        .arg(dir)
        .args(tuning_args(tuning))
        .output()
        .ok()?;
    if !out.status.success() {
        return None;
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let v: Vec<u64> = text
        .split_whitespace()
        .filter_map(|x| x.parse().ok())
        .collect();
    (v.len() == 3).then(|| (v[0], v[1], v[2]))
}

/// This process's peak resident set size in bytes (Linux `VmHWM`).
fn own_peak_memory() -> Option<u64> {
    status_bytes("VmHWM:")
}

/// This process's resident set size in bytes (Linux `VmRSS`).
fn own_resident_memory() -> Option<u64> {
    status_bytes("VmRSS:")
}

fn status_bytes(key: &str) -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with(key))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// The child: loads the exported matrices and solves (for the memory measurement).
/// The solver options as the child's arguments: K TOL BLOCK BASIS SLICES (0: default)
/// INTERIOR POLISH (1 or 0) REFINE (auto, always, never).
fn tuning_args(t: &EigsConfig) -> Vec<String> {
    vec![
        t.k.to_string(),
        t.tol.to_string(),
        t.block_size.to_string(),
        t.basis_size.unwrap_or(0).to_string(),
        t.slices.unwrap_or(0).to_string(),
        usize::from(t.interior_shift).to_string(),
        usize::from(t.polish).to_string(),
        refine_name(t.refine).to_string(),
    ]
}

fn refine_name(r: RefineSolves) -> &'static str {
    match r {
        RefineSolves::Auto => "auto",
        RefineSolves::Always => "always",
        RefineSolves::Never => "never",
    }
}

fn parse_refine(s: &str) -> Option<RefineSolves> {
    [
        RefineSolves::Auto,
        RefineSolves::Always,
        RefineSolves::Never,
    ]
    .into_iter()
    .find(|&r| refine_name(r) == s)
}

fn parse_tuning(args: &[String]) -> Option<EigsConfig> {
    let num = |i: usize| args.get(i).and_then(|x| x.parse::<usize>().ok());
    let some = |x: usize| (x > 0).then_some(x);
    Some(EigsConfig {
        k: num(0)?,
        tol: args.get(1)?.parse().ok()?,
        block_size: num(2)?,
        basis_size: some(num(3)?),
        slices: some(num(4)?),
        interior_shift: num(5)? == 1,
        polish: num(6)? == 1,
        refine: parse_refine(args.get(7)?)?,
        ..Default::default()
    })
}

pub fn child(args: &[String]) -> ExitCode {
    let (Some(dir), Some(cfg)) = (args.first(), parse_tuning(args.get(1..).unwrap_or(&[]))) else {
        return ExitCode::from(2);
    };
    let k = cfg.k;
    let dir = PathBuf::from(dir);
    let load = || -> std::io::Result<(SparseColMat<usize, f64>, Vec<f64>)> {
        let cp: Vec<usize> = read_le(&dir.join("indptr.bin"))?
            .into_iter()
            .map(|b| u64::from_le_bytes(b) as usize)
            .collect();
        let ri: Vec<usize> = read_le(&dir.join("indices.bin"))?
            .into_iter()
            .map(|b| u64::from_le_bytes(b) as usize)
            .collect();
        let val: Vec<f64> = read_le(&dir.join("data.bin"))?
            .into_iter()
            .map(f64::from_le_bytes)
            .collect();
        let mass: Vec<f64> = read_le(&dir.join("mass.bin"))?
            .into_iter()
            .map(f64::from_le_bytes)
            .collect();
        let n = mass.len();
        let sym = SymbolicSparseColMat::new_checked(n, n, cp, None, ri);
        Ok((SparseColMat::new(sym, val), mass))
    };
    let Ok((b, mass)) = load() else {
        return ExitCode::from(2);
    };
    // A small warm-up solve faults in the code and faer's per-thread GEMM scratch (a fixed
    // cost, not the solver's working set); then the high-water mark is reset to the current
    // resident size (Linux: `5` into /proc/self/clear_refs).
    let warm = EigsConfig {
        k: k.min(20),
        ..cfg.clone()
    };
    let _ = EigenSolver::new(warm).solve(b.as_ref(), Mass::Diagonal(&mass));
    let _ = std::fs::write("/proc/self/clear_refs", "5");
    let before = own_resident_memory().unwrap_or(0);
    let mut solver = EigenSolver::new(cfg);
    match solver.solve(b.as_ref(), Mass::Diagonal(&mass)) {
        Ok(_) => {
            let factor = solver.symbolic().map_or(0, |s| s.factor_len() * 8);
            println!("{} {} {}", own_peak_memory().unwrap_or(0), before, factor);
            ExitCode::SUCCESS
        }
        Err(_) => ExitCode::from(3),
    }
}

pub fn run(args: &[String]) -> ExitCode {
    // What `asmw spectrum` runs: residuals at the rounding floor, as scipy's (tol = 0) are.
    let mut tuning = EigsConfig::accurate();
    let (mut tol, mut fast) = (None, false);
    let mut sizes = vec!["5k".to_string(), "20k".into(), "80k".into()];
    let (mut mesh_file, mut sizes_given) = (None::<PathBuf>, false);
    let mut peer = true;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = |name: &str| -> Result<String, ExitCode> {
            it.next().cloned().ok_or_else(|| {
                eprintln!("bench-eigs: {name} needs a value");
                ExitCode::from(2)
            })
        };
        let parsed = match a.as_str() {
            "--k" | "--tol" | "--block" | "--basis" | "--slices" | "--refine" => match value(a) {
                Ok(v) => Some(v),
                Err(code) => return code,
            },
            _ => None,
        };
        let bad = |a: &str, v: &str| {
            eprintln!("bench-eigs: {a} {v}: not a valid value");
            ExitCode::from(2)
        };
        if let Some(v) = parsed {
            let ok = match a.as_str() {
                "--k" => v.parse().map(|x| tuning.k = x).is_ok(),
                "--tol" => v.parse().map(|x| tol = Some(x)).is_ok(),
                "--refine" => parse_refine(&v).map(|r| tuning.refine = r).is_some(),
                "--block" => v.parse().map(|x| tuning.block_size = x).is_ok(),
                "--basis" => v.parse().map(|x| tuning.basis_size = Some(x)).is_ok(),
                _ => v.parse().map(|x| tuning.slices = Some(x)).is_ok(),
            };
            if !ok {
                return bad(a, &v);
            }
            continue;
        }
        match a.as_str() {
            "--mesh" => match it.next() {
                Some(f) => mesh_file = Some(PathBuf::from(f)),
                None => {
                    eprintln!("bench-eigs: --mesh needs a file");
                    return ExitCode::from(2);
                }
            },
            "--sizes" => {
                sizes_given = true;
                sizes = it
                    .next()
                    .map(|v| v.split(',').map(String::from).collect())
                    .unwrap_or(sizes)
            }
            "--no-peer" => peer = false,
            "--below-spectrum" => tuning.interior_shift = false,
            "--polish" => tuning.polish = true,
            "--no-polish" => tuning.polish = false,
            "--fast" => fast = true,
            other => {
                eprintln!("bench-eigs: unknown argument {other}");
                return ExitCode::from(2);
            }
        }
    }
    if fast {
        tuning.polish = false;
    }
    tuning.tol = tol.unwrap_or(if fast {
        EigsConfig::default().tol
    } else {
        tuning.tol
    });
    let peer_status = peer_status(peer);
    // --mesh: the user's mesh in place of FAUST_r tr_reg_000 ("5k" is the mesh itself, "20k"
    // and "80k" its midpoint subdivisions), by default the mesh alone.
    let (base, name) = match &mesh_file {
        Some(f) => match io::read_mesh(f, &RepairOptions::default()) {
            Ok(m) => {
                if !sizes_given {
                    sizes = vec!["5k".into()];
                }
                (m.mesh, f.display().to_string())
            }
            Err(e) => {
                eprintln!("bench-eigs: {e}");
                return ExitCode::from(2);
            }
        },
        None => base_mesh(),
    };
    let mut meshes = vec![(base, name)];
    let levels = sizes
        .iter()
        .filter_map(|s| match s.as_str() {
            "5k" => Some(0),
            "20k" => Some(1),
            "80k" => Some(2),
            _ => None,
        })
        .max()
        .unwrap_or(0);
    for l in 1..=levels {
        let prev = &meshes[l - 1];
        let sub = prev.0.subdivide_midpoint().expect("subdivision");
        let label = format!("{} subdivided x{l}", meshes[0].1);
        meshes.push((sub, label));
    }
    let k = tuning.k;
    println!(
        "asmw-eigs vs scipy eigsh, K = {k}, cotangent Laplacian + Voronoi mass; times in seconds"
    );
    println!(
        "ours: tol {:e}, polish {}, refine {}{}",
        tuning.tol,
        if tuning.polish { "on" } else { "off" },
        refine_name(tuning.refine),
        if tuning.interior_shift {
            ""
        } else {
            ", shift below the spectrum"
        }
    );
    println!(
        "{:<8} {:>10} {:>10} {:>7} {:>10} {:>10} {:>7} {:>10} {:>10} {:>10} {:>11}",
        "N",
        "ours 1T",
        "scipy 1T",
        "ratio",
        "ours 2T",
        "scipy 2T",
        "ratio",
        "res ours",
        "res scipy",
        "orth ours",
        "peak MB"
    );
    for s in &sizes {
        let level = match s.as_str() {
            "5k" => 0,
            "20k" => 1,
            "80k" => 2,
            _ => continue,
        };
        let (mesh, label) = &meshes[level];
        let p = problem(mesh, label.clone());
        let dir =
            std::env::temp_dir().join(format!("asmw-bench-eigs-{}-{}", std::process::id(), level));
        if std::fs::create_dir_all(&dir)
            .and_then(|_| export(&p, &dir))
            .is_err()
        {
            eprintln!("cannot write {}", dir.display());
            return ExitCode::FAILURE;
        }
        let one = ours(&p, &tuning, Threads::Sequential);
        let two = ours(&p, &tuning, Threads::Rayon(2));
        let (Ok((t1, pairs)), Ok((t2, _))) = (&one, &two) else {
            eprintln!(
                "{}: our solver failed: {:?} {:?}",
                p.label,
                one.as_ref().err(),
                two.as_ref().err()
            );
            return ExitCode::FAILURE;
        };
        let (s1, s2) = if peer_status.is_ok() {
            (scipy(&dir, k, 1), scipy(&dir, k, 2))
        } else {
            (Err("skipped".into()), Err("skipped".into()))
        };
        let peak = child_peak_memory(&dir, &tuning);
        let fmt_t = |r: &Result<Peer, String>| {
            r.as_ref()
                .map(|x| format!("{:.3}", x.seconds))
                .unwrap_or_else(|_| "-".into())
        };
        let ratio = |ours: f64, r: &Result<Peer, String>| {
            r.as_ref()
                .map(|x| format!("{:.2}x", x.seconds / ours))
                .unwrap_or_else(|_| "-".into())
        };
        println!(
            "{:<8} {:>10.3} {:>10} {:>7} {:>10.3} {:>10} {:>7} {:>10.1e} {:>10} {:>10.1e} {:>11}",
            p.b.dim(),
            t1,
            fmt_t(&s1),
            ratio(*t1, &s1),
            t2,
            fmt_t(&s2),
            ratio(*t2, &s2),
            pairs.max_relative_residual(),
            s1.as_ref()
                .map(|x| format!("{:.1e}", x.residual))
                .unwrap_or_else(|_| "-".into()),
            orthogonality(pairs, p.mass.diagonal()),
            peak.map(|(b, _, _)| format!("{:.0}", b as f64 / 1e6))
                .unwrap_or_else(|| "-".into())
        );
        let budget = 1.5 * (p.b.dim() * 2 * k * 8) as f64;
        let (solve_mb, factor_mb) = peak
            .map(|(b, before, f)| {
                (
                    format!("{:.1}", (b - before.min(b)) as f64 / 1e6),
                    format!("{:.1}", f as f64 / 1e6),
                )
            })
            .unwrap_or_else(|| ("-".into(), "-".into()));
        println!("         ({}; {} solves, {} restarts; solver peak above the loaded input after a warm-up solve {} MB, budget 1.5·N·2K·8 = {:.1} MB + factor {} MB; scipy orth {})",
            p.label, pairs.operator_applications, pairs.restarts, solve_mb, budget / 1e6, factor_mb,
            s1.as_ref().map(|x| format!("{:.1e}", x.orthogonality)).unwrap_or_else(|_| "-".into()));
        if let Err(e) = &s1 {
            if peer_status.is_ok() {
                eprintln!("scipy failed: {e}");
            }
        }
        if std::env::var_os("ASMW_KEEP_BENCH").is_none() {
            let _ = std::fs::remove_dir_all(&dir);
        }
    }
    ExitCode::SUCCESS
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The memory-measuring child must solve with exactly the parent's options.
    #[test]
    fn the_child_reads_back_the_options_it_is_given() {
        for cfg in [
            EigsConfig::accurate(),
            EigsConfig::default(),
            EigsConfig {
                k: 64,
                tol: 3e-13,
                block_size: 4,
                basis_size: Some(140),
                slices: Some(2),
                interior_shift: false,
                polish: true,
                refine: RefineSolves::Never,
                ..EigsConfig::default()
            },
            EigsConfig {
                refine: RefineSolves::Always,
                ..EigsConfig::accurate()
            },
        ] {
            let back = parse_tuning(&tuning_args(&cfg)).expect("parses");
            assert_eq!(back, cfg);
        }
        assert!(parse_tuning(&["200".into(), "1e-12".into()]).is_none());
    }
}
