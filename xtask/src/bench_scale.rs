//! `cargo xtask bench-scale`: the default ASMWD of FAUST_r tr_reg_000 (or the embedded torus)
//! midpoint-subdivided 0–4 times (5K to 1.28M vertices), each through `asmw describe` in a
//! fresh process (file to .npy, 2 threads), with its wall time and peak resident memory; a
//! table (`scale.md`), `scale.json` and two plots against N on log axes (`scale_time` and
//! `scale_memory`, the peak beside the plan, each as .png and .svg).

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Stdio};

use asmw_mesh::io;
use asmw_viz::{LineChart, Series};

use crate::bench_describe::asmw_binary;
use crate::bench_eigs::base_mesh;

struct Point {
    vertices: usize,
    seconds: f64,
    eigensolver: f64,
    peak: u64,
    planned: u64,
    concurrent: u64,
    limit: Option<u64>,
}

/// One row: vertices, seconds, of which eigensolves, peak GB, planned GB, solves at once,
/// limit GB.
fn cells(p: &Point) -> [String; 7] {
    [
        p.vertices.to_string(),
        format!("{:.1}", p.seconds),
        format!("{:.1}", p.eigensolver),
        format!("{:.2}", p.peak as f64 / 1e9),
        format!("{:.2}", p.planned as f64 / 1e9),
        p.concurrent.to_string(),
        p.limit
            .map(|l| format!("{:.1}", l as f64 / 1e9))
            .unwrap_or_else(|| "none".into()),
    ]
}

fn usage(msg: &str) -> ExitCode {
    eprintln!(
        "bench-scale: {msg}\nusage: cargo xtask bench-scale [--levels 0,1,2,3,4] [--threads N] \
         [--memory-limit SIZE] [--out DIR]\n  levels: midpoint subdivisions of the base mesh \
         (0: 5K, 1: 20K, 2: 80K, 3: 320K, 4: 1.28M vertices); default 0,1,2"
    );
    ExitCode::from(2)
}

fn describe(
    bin: &Path,
    mesh: &Path,
    out: &Path,
    threads: usize,
    limit: Option<&str>,
) -> Result<Point, String> {
    let mut cmd = Command::new(bin);
    cmd.arg("describe")
        .arg(mesh)
        .arg("--out")
        .arg(out)
        .arg("--json")
        .arg("--threads")
        .arg(threads.to_string());
    if let Some(l) = limit {
        cmd.arg("--memory-limit").arg(l);
    }
    // The child's summary and progress go to our stderr as they come.
    let o = cmd
        .stderr(Stdio::inherit())
        .output()
        .map_err(|e| format!("cannot run asmw: {e}"))?;
    if !o.status.success() {
        return Err(format!("asmw describe {} failed", mesh.display()));
    }
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).map_err(|e| e.to_string())?;
    let ms = |k: &str| v["milliseconds"][k].as_f64().unwrap_or(f64::NAN) / 1e3;
    Ok(Point {
        vertices: v["rows"].as_u64().unwrap_or(0) as usize,
        seconds: ms("total"),
        eigensolver: ms("eigensolver"),
        peak: v["peak_memory_bytes"].as_u64().unwrap_or(0),
        planned: v["planned_memory_bytes"].as_u64().unwrap_or(0),
        concurrent: v["concurrent_solves"].as_u64().unwrap_or(0),
        limit: v["memory_limit_bytes"].as_u64(),
    })
}

fn chart(points: &[Point]) -> Vec<(&'static str, LineChart)> {
    let lx = |p: &Point| (p.vertices as f64).log10();
    let x_range = (
        points.iter().map(lx).fold(f64::INFINITY, f64::min) - 0.1,
        points.iter().map(lx).fold(f64::NEG_INFINITY, f64::max) + 0.1,
    );
    let line = |name: &str, f: &dyn Fn(&Point) -> f64, color| Series {
        name: name.into(),
        // A value not measured (0 or NaN in an older scale.json) is left out.
        points: points
            .iter()
            .map(|p| (lx(p), f(p).log10()))
            .filter(|q| q.1.is_finite())
            .collect(),
        color,
        dashed: false,
    };
    let range = |s: &Series| {
        let lo = s.points.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        let hi = s
            .points
            .iter()
            .map(|p| p.1)
            .fold(f64::NEG_INFINITY, f64::max);
        (lo - 0.2, hi + 0.2)
    };
    let time = line("asmw describe (wall)", &|p| p.seconds, [200, 30, 30]);
    let eig = Series {
        dashed: true,
        ..line("of which eigensolves", &|p| p.eigensolver, [30, 30, 200])
    };
    let memory = line("peak RSS (GB)", &|p| p.peak as f64 / 1e9, [20, 140, 60]);
    // The plan beside the measurement: it must stay above it.
    let planned = Series {
        dashed: true,
        ..line("planned (GB)", &|p| p.planned as f64 / 1e9, [120, 60, 160])
    };
    let (m_lo, m_hi) = {
        let (a, b) = (range(&memory), range(&planned));
        (a.0.min(b.0), a.1.max(b.1))
    };
    let (t_lo, t_hi) = range(&time);
    let (e_lo, _) = range(&eig);
    vec![
        (
            "scale_time",
            LineChart {
                title: "ASMWD describe: time".into(),
                x_label: "log10 vertices".into(),
                y_label: "log10 seconds".into(),
                x_range,
                y_range: (t_lo.min(e_lo), t_hi),
                series: vec![time, eig],
            },
        ),
        (
            "scale_memory",
            LineChart {
                title: "ASMWD describe: memory".into(),
                x_label: "log10 vertices".into(),
                y_label: "log10 GB".into(),
                x_range,
                y_range: (m_lo, m_hi),
                series: vec![memory, planned],
            },
        ),
    ]
}

pub(crate) fn run(args: &[String]) -> ExitCode {
    let mut levels = vec![0usize, 1, 2];
    let mut threads = 2usize;
    let mut limit: Option<String> = None;
    let mut out = PathBuf::from("target/bench-scale");
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--levels" => match it.next().map(|s| {
                s.split(',')
                    .map(|x| x.trim().parse::<usize>())
                    .collect::<Result<Vec<_>, _>>()
            }) {
                Some(Ok(l)) if !l.is_empty() && l.iter().all(|&x| x <= 4) => levels = l,
                _ => return usage("--levels takes a list of 0..4"),
            },
            "--threads" => match it.next().and_then(|s| s.parse().ok()) {
                Some(t) if t > 0 => threads = t,
                _ => return usage("--threads takes a positive number"),
            },
            "--memory-limit" => match it.next() {
                Some(s) => limit = Some(s.clone()),
                None => return usage("--memory-limit takes a size"),
            },
            "--out" => match it.next() {
                Some(s) => out = PathBuf::from(s),
                None => return usage("--out takes a folder"),
            },
            other => return usage(&format!("unknown option {other:?}")),
        }
    }
    levels.sort_unstable();
    levels.dedup();
    if let Err(e) = std::fs::create_dir_all(&out) {
        eprintln!("bench-scale: {}: {e}", out.display());
        return ExitCode::FAILURE;
    }
    let bin = match asmw_binary() {
        Ok(b) => b,
        Err(e) => {
            eprintln!("bench-scale: {e}");
            return ExitCode::FAILURE;
        }
    };
    let (mut mesh, name) = base_mesh();
    let (model, simd) = crate::bench_maps::cpu();
    let cpu = format!("{model}, {simd}");
    println!("default ASMWD of {name} subdivided, `asmw describe` file to .npy, {threads} threads; {cpu}");
    println!(
        "{:>10} {:>10} {:>12} {:>10} {:>11} {:>11} {:>10}",
        "vertices", "seconds", "eigensolves", "peak GB", "planned GB", "at once", "limit GB"
    );
    // Points of earlier runs into the same folder are kept (the large levels take minutes to
    // hours): a size measured again replaces its old point.
    let mut points: Vec<Point> = std::fs::read(out.join("scale.json"))
        .ok()
        .and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok())
        .and_then(|v| v["points"].as_array().cloned())
        .unwrap_or_default()
        .iter()
        .map(|p| Point {
            vertices: p["vertices"].as_u64().unwrap_or(0) as usize,
            seconds: p["seconds"].as_f64().unwrap_or(f64::NAN),
            eigensolver: p["eigensolver_seconds"].as_f64().unwrap_or(f64::NAN),
            peak: p["peak_memory_bytes"].as_u64().unwrap_or(0),
            planned: p["planned_memory_bytes"].as_u64().unwrap_or(0),
            concurrent: p["concurrent_solves"].as_u64().unwrap_or(0),
            limit: p["memory_limit_bytes"].as_u64(),
        })
        .filter(|p| p.vertices > 0)
        .collect();
    let mut level = 0;
    for &want in &levels {
        while level < want {
            mesh = match mesh.subdivide_midpoint() {
                Ok(m) => m,
                Err(e) => {
                    eprintln!("bench-scale: subdivision failed: {e}");
                    return ExitCode::FAILURE;
                }
            };
            level += 1;
        }
        let path = out.join(format!("mesh_{level}.off"));
        if let Err(e) = io::write_mesh(&path, &mesh, None) {
            eprintln!("bench-scale: {}: {e}", path.display());
            return ExitCode::FAILURE;
        }
        let npy = out.join(format!("asmwd_{level}.npy"));
        let p = match describe(&bin, &path, &npy, threads, limit.as_deref()) {
            Ok(p) => p,
            Err(e) => {
                eprintln!("bench-scale: {e}");
                return ExitCode::FAILURE;
            }
        };
        // The mesh and descriptor files are large at 1.28M vertices: not kept.
        let _ = std::fs::remove_file(&path);
        let _ = std::fs::remove_file(&npy);
        let c = cells(&p);
        println!(
            "{:>10} {:>10} {:>12} {:>10} {:>11} {:>11} {:>10}",
            c[0], c[1], c[2], c[3], c[4], c[5], c[6]
        );
        points.retain(|q| q.vertices != p.vertices);
        points.push(p);
    }
    points.sort_by_key(|p| p.vertices);
    let mut md = format!(
        "Default ASMWD of {name} subdivided, `asmw describe` (file to .npy, {threads} threads), \
         {cpu}.\n\n| vertices | seconds | of which eigensolves | peak RSS (GB) | planned (GB) | solves at once | memory limit (GB) |\n|---|---|---|---|---|---|---|\n"
    );
    for p in &points {
        md.push_str(&format!("| {} |\n", cells(p).join(" | ")));
    }
    let json = serde_json::json!({
        "mesh": name, "threads": threads, "cpu": cpu,
        "points": points.iter().map(|p| serde_json::json!({
            "vertices": p.vertices, "seconds": p.seconds, "eigensolver_seconds": p.eigensolver,
            "peak_memory_bytes": p.peak, "planned_memory_bytes": p.planned,
            "concurrent_solves": p.concurrent, "memory_limit_bytes": p.limit,
        })).collect::<Vec<_>>(),
    });
    let written = std::fs::write(out.join("scale.md"), md)
        .and_then(|_| std::fs::write(out.join("scale.json"), json.to_string()));
    if let Err(e) = written {
        eprintln!("bench-scale: {}: {e}", out.display());
        return ExitCode::FAILURE;
    }
    if points.len() >= 2 {
        for (file, c) in chart(&points) {
            let png = out.join(format!("{file}.png"));
            let r = c
                .png(640, 440)
                .and_then(|canvas| canvas.write_png(&png))
                .map_err(|e| e.to_string())
                .and_then(|_| c.svg(640, 440).map_err(|e| e.to_string()))
                .and_then(|svg| {
                    std::fs::write(out.join(format!("{file}.svg")), svg).map_err(|e| e.to_string())
                });
            if let Err(e) = r {
                eprintln!("bench-scale: {file}: {e}");
                return ExitCode::FAILURE;
            }
        }
    }
    println!("wrote {}", out.join("scale.md").display());
    ExitCode::SUCCESS
}
