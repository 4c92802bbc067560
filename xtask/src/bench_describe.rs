//! `cargo xtask bench-describe`: the default ASMWD end to end (`asmw describe MESH --out
//! FILE.npy`, a fresh process, file to file) next to scipy's `eigsh` on the same eigenproblems —
//! the distinct ALBO operators of that configuration, exported — in the same run. scipy runs
//! them as a two-core Python pipeline would: two processes, each solving half the operators in
//! turn, one BLAS thread each.

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use std::time::Instant;

use asmw_descriptor::{DescriptorConfig, DescriptorKind};
use asmw_mesh::{io, CurvatureFrames, TriMesh};
use asmw_operator::{Albo, AlboAssembler, MassMatrix};

use crate::bench_eigs::{base_mesh, export, peer_status, Problem};

/// The exact matrices `describe` solves for `cfg`: same frames, mass rule and operators.
fn problems(mesh: &TriMesh, cfg: &DescriptorConfig) -> Result<Vec<Problem>, String> {
    let frames = CurvatureFrames::compute(mesh, &cfg.curvature);
    let assembler = AlboAssembler::new(mesh, &frames).map_err(|e| e.to_string())?;
    let mass = MassMatrix::new(mesh, cfg.vertex_areas);
    cfg.operators()
        .into_iter()
        .map(|(alpha, theta)| {
            let albo = Albo::new(alpha, theta).map_err(|e| e.to_string())?;
            Ok(Problem {
                label: format!("alpha {alpha} theta {theta:.4}"),
                b: assembler.stiffness(&albo),
                mass: mass.clone(),
            })
        })
        .collect()
}

/// Builds the `asmw` binary (release) next to this program and returns its path.
pub(crate) fn asmw_binary() -> Result<PathBuf, String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = Command::new(cargo)
        .args(["build", "--release", "--quiet", "-p", "asmw-cli"])
        .current_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join(".."))
        .status()
        .map_err(|e| format!("cannot run cargo: {e}"))?;
    if !status.success() {
        return Err("cargo build -p asmw-cli failed".into());
    }
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let bin = exe
        .parent()
        .map(|d| d.join(format!("asmw{}", std::env::consts::EXE_SUFFIX)))
        .ok_or("no directory for the asmw binary")?;
    if bin.exists() {
        Ok(bin)
    } else {
        Err(format!("{} not found after the build", bin.display()))
    }
}

/// Wall seconds of `asmw describe mesh --out out` (the default ASMWD), best of `runs`.
fn ours(bin: &Path, mesh: &Path, out: &Path, runs: usize) -> Result<f64, String> {
    let mut best = f64::INFINITY;
    for _ in 0..runs {
        let t = Instant::now();
        let o = Command::new(bin)
            .arg("describe")
            .arg(mesh)
            .arg("--out")
            .arg(out)
            .output()
            .map_err(|e| format!("cannot run asmw: {e}"))?;
        let s = t.elapsed().as_secs_f64();
        if !o.status.success() {
            return Err(format!(
                "asmw describe failed: {}",
                String::from_utf8_lossy(&o.stderr).trim()
            ));
        }
        best = best.min(s);
    }
    Ok(best)
}

/// scipy on the exported problems: two processes, each solving every other problem in turn.
/// Returns (wall seconds of the pair, seconds of each solve).
fn scipy(dirs: &[PathBuf], k: usize) -> Result<(f64, Vec<f64>), String> {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/eigsh_many.py");
    let halves: Vec<Vec<&PathBuf>> = (0..2)
        .map(|h| dirs.iter().skip(h).step_by(2).collect())
        .collect();
    let t = Instant::now();
    let children: Vec<_> = halves
        .iter()
        .filter(|h| !h.is_empty())
        .map(|h| {
            Command::new("python3")
                .arg(&script)
                .arg(k.to_string())
                .args(h.iter().map(|d| d.as_os_str()))
                .env("OPENBLAS_NUM_THREADS", "1")
                .env("OMP_NUM_THREADS", "1")
                .env("MKL_NUM_THREADS", "1")
                .env_remove("OPENBLAS_CORETYPE")
                .stdout(std::process::Stdio::piped())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .map_err(|e| format!("cannot run python3: {e}"))
        })
        .collect::<Result<_, _>>()?;
    let mut each = Vec::new();
    for child in children {
        let o = child.wait_with_output().map_err(|e| e.to_string())?;
        if !o.status.success() {
            return Err(format!(
                "scipy failed: {}",
                String::from_utf8_lossy(&o.stderr).trim()
            ));
        }
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).map_err(|e| e.to_string())?;
        let secs = v["seconds"].as_array().ok_or("no seconds from scipy")?;
        each.extend(secs.iter().filter_map(|x| x.as_f64()));
    }
    Ok((t.elapsed().as_secs_f64(), each))
}

pub(crate) fn run(args: &[String]) -> ExitCode {
    let mut sizes = vec!["5k".to_string()];
    let mut peer = true;
    let mut runs = 2usize;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--sizes" => match it.next() {
                Some(v) => sizes = v.split(',').map(String::from).collect(),
                None => return usage("--sizes needs a value (5k,20k,80k)"),
            },
            "--runs" => match it.next().and_then(|v| v.parse().ok()) {
                Some(r) if r >= 1 => runs = r,
                _ => return usage("--runs needs a positive integer"),
            },
            "--no-peer" => peer = false,
            other => return usage(&format!("unknown argument {other}")),
        }
    }
    let levels: Vec<usize> = sizes
        .iter()
        .map(|s| match s.as_str() {
            "5k" => Some(0),
            "20k" => Some(1),
            "80k" => Some(2),
            _ => None,
        })
        .collect::<Option<_>>()
        .unwrap_or_default();
    if levels.is_empty() {
        return usage("--sizes takes 5k, 20k and 80k");
    }
    let peer_status = peer_status(peer);
    let bin = match asmw_binary() {
        Ok(b) => b,
        Err(e) => {
            eprintln!("bench-describe: {e}");
            return ExitCode::FAILURE;
        }
    };
    let cfg = DescriptorConfig::new(DescriptorKind::Asmwd);
    let k = cfg.k;
    let ops = cfg.operators().len();
    let (base, name) = base_mesh();
    let top = levels.iter().copied().max().unwrap_or(0);
    let mut meshes = vec![base];
    for l in 1..=top {
        match meshes[l - 1].subdivide_midpoint() {
            Ok(m) => meshes.push(m),
            Err(e) => {
                eprintln!("bench-describe: subdivision failed: {e}");
                return ExitCode::FAILURE;
            }
        }
    }
    println!(
        "default ASMWD (K = {k}, {ops} distinct operators, α = {}, J = {}) of {name}: `asmw describe` \
         file to .npy (2 threads, best of {runs}) against scipy eigsh on the same {ops} \
         eigenproblems (2 processes × 1 thread); seconds",
        cfg.alphas[0], cfg.scales.count
    );
    println!(
        "{:<8} {:>12} {:>14} {:>8} {:>16}",
        "N", "asmw wall", "scipy eigsh", "ratio", "scipy per solve"
    );
    for &level in &levels {
        let mesh = &meshes[level];
        let dir = std::env::temp_dir().join(format!(
            "asmw-bench-describe-{}-{level}",
            std::process::id()
        ));
        if let Err(e) = std::fs::create_dir_all(&dir) {
            eprintln!("bench-describe: {}: {e}", dir.display());
            return ExitCode::FAILURE;
        }
        let mesh_path = dir.join("mesh.off");
        if let Err(e) = io::write_mesh(&mesh_path, mesh, None) {
            eprintln!("bench-describe: cannot write {}: {e}", mesh_path.display());
            return ExitCode::FAILURE;
        }
        let t_ours = match ours(&bin, &mesh_path, &dir.join("d.npy"), runs) {
            Ok(t) => t,
            Err(e) => {
                eprintln!("bench-describe: {e}");
                return ExitCode::FAILURE;
            }
        };
        let peer_result = if peer_status.is_ok() {
            problems(mesh, &cfg).and_then(|ps| {
                let dirs: Vec<PathBuf> =
                    (0..ps.len()).map(|i| dir.join(format!("op{i}"))).collect();
                for (p, d) in ps.iter().zip(&dirs) {
                    std::fs::create_dir_all(d)
                        .and_then(|_| export(p, d))
                        .map_err(|e| format!("{}: {e}", p.label))?;
                }
                drop(ps);
                scipy(&dirs, k)
            })
        } else {
            Err("skipped".into())
        };
        let (scipy_wall, scipy_each) = match &peer_result {
            Ok((w, each)) => (
                format!("{w:.2}"),
                format!("{:.2}", each.iter().sum::<f64>() / each.len().max(1) as f64),
            ),
            Err(_) => ("-".into(), "-".into()),
        };
        let ratio = peer_result
            .as_ref()
            .map(|(w, _)| format!("{:.2}x", w / t_ours))
            .unwrap_or_else(|_| "-".into());
        println!(
            "{:<8} {:>12.2} {:>14} {:>8} {:>16}",
            mesh.vertex_count(),
            t_ours,
            scipy_wall,
            ratio,
            scipy_each
        );
        if let Err(e) = &peer_result {
            if e != "skipped" {
                eprintln!("bench-describe: peer failed: {e}");
            }
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
    ExitCode::SUCCESS
}

fn usage(msg: &str) -> ExitCode {
    eprintln!(
        "bench-describe: {msg}\nusage: cargo xtask bench-describe [--sizes 5k,20k,80k] [--runs N] [--no-peer]"
    );
    ExitCode::from(2)
}
