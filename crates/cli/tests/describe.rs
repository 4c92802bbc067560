//! `asmw describe` end to end: .npy and .csv outputs in the file's numbering, options, errors.

mod common;

use assert_cmd::Command;

fn asmw() -> Command {
    Command::cargo_bin("asmw").unwrap()
}

/// An ellipsoid OFF file with one unreferenced vertex appended (file vertex `n`).
fn shape_file(dir: &std::path::Path) -> (std::path::PathBuf, usize) {
    let mesh = asmw_mesh::primitives::ellipsoid(1.5, 1.0, 0.8, 3).unwrap();
    (
        common::off_with_unused_vertex(&mesh, dir, "shape.off"),
        mesh.vertex_count(),
    )
}

#[test]
fn npy_and_csv_in_file_numbering() {
    let dir = tempfile::tempdir().unwrap();
    let (mesh, n) = shape_file(dir.path());
    let npy = dir.path().join("d.npy");
    let out = asmw()
        .arg("describe")
        .arg(&mesh)
        .args(["--k", "30", "--out"])
        .arg(&npy)
        .output()
        .unwrap();
    common::assert_ok(&out);
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("ASMWD") && err.contains("8 operators") && err.contains("NaN rows"),
        "{err}"
    );
    let bytes = std::fs::read(&npy).unwrap();
    let hlen = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let header = std::str::from_utf8(&bytes[10..10 + hlen]).unwrap();
    assert!(
        header.contains(&format!("'shape': ({}, 48)", n + 1)),
        "{header}"
    );
    let data: Vec<f64> = bytes[10 + hlen..]
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect();
    assert!(data[n * 48..].iter().all(|x| x.is_nan()));
    assert!(data[..n * 48].iter().all(|x| x.is_finite()));

    let csv = dir.path().join("h.csv");
    let out = asmw()
        .arg("describe")
        .arg(&mesh)
        .args(["--k", "30", "--descriptor", "hks", "--out"])
        .arg(&csv)
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), n + 2);
    assert_eq!(lines[0].split(',').count(), 48);
    assert!(lines[0].starts_with("HKS_0"));
}

#[test]
fn full_range_solves_four_operators() {
    let dir = tempfile::tempdir().unwrap();
    let (mesh, _) = shape_file(dir.path());
    let out = asmw()
        .arg("describe")
        .arg(&mesh)
        .args(["--k", "30", "--angle-range", "full", "--out"])
        .arg(dir.path().join("f.npy"))
        .output()
        .unwrap();
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("4 operators"));
}

#[test]
fn bad_options_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let (mesh, n) = shape_file(dir.path());
    let o = dir.path().join("x.npy");
    let cases: Vec<Vec<String>> = vec![
        vec!["--descriptor".into(), "sift".into()],
        vec!["--alpha".into(), "ten".into()],
        vec!["--angle-range".into(), "quarter".into()],
        vec!["--k".into(), format!("{}", n + 10)],
    ];
    for args in cases {
        let out = asmw()
            .arg("describe")
            .arg(&mesh)
            .args(&args)
            .arg("--out")
            .arg(&o)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert_eq!(
            String::from_utf8(out.stderr).unwrap().lines().count(),
            1,
            "{args:?}"
        );
    }
    let out = asmw()
        .arg("describe")
        .arg(&mesh)
        .arg("--out")
        .arg(dir.path().join("x.txt"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

/// The paper's other competitors from the CLI: 48 finite columns each; DEP on a mesh above its
/// memory budget is refused in one line before any eigensolve.
#[test]
fn wft_awft_and_dep_from_the_cli() {
    let dir = tempfile::tempdir().unwrap();
    let (mesh, n) = shape_file(dir.path());
    for d in ["wft", "awft", "dep"] {
        let o = dir.path().join(format!("{d}.csv"));
        let out = asmw()
            .args(["describe", "--descriptor", d, "--k", "40", "-q"])
            .arg(&mesh)
            .arg("--out")
            .arg(&o)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{d}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = std::fs::read_to_string(&o).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next().unwrap().split(',').count(), 48, "{d}");
        let rows: Vec<&str> = lines.collect();
        assert_eq!(rows.len(), n + 1, "{d}");
        // Every row but the unreferenced vertex's (NaN) is finite.
        for r in &rows[..n] {
            assert!(
                r.split(',').all(|v| v.parse::<f64>().unwrap().is_finite()),
                "{d}: {r}"
            );
        }
    }
    let big = asmw_mesh::primitives::icosphere(6, 1.0).unwrap();
    assert!(big.vertex_count() > asmw_descriptor::DepOptions::default().max_vertices());
    let path = dir.path().join("big.off");
    asmw_mesh::io::write_mesh(&path, &big, None).unwrap();
    let t = std::time::Instant::now();
    let out = asmw()
        .args(["describe", "--descriptor", "dep"])
        .arg(&path)
        .arg("--out")
        .arg(dir.path().join("big.npy"))
        .output()
        .unwrap();
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("40962 vertices") && err.contains("memory budget"),
        "{err}"
    );
    eprintln!("refused in {:.2} s: {err}", t.elapsed().as_secs_f64());
}

/// `--memory-limit`: below one eigensolve's plan the command exits 2 with one line naming the
/// memory it needs, before any eigensolve and without writing the output; a generous limit and
/// `none` describe; a bad size is refused; `--json` reports the plan and the peak.
#[test]
fn the_memory_limit_is_planned_and_refuses_what_does_not_fit() {
    let dir = tempfile::tempdir().unwrap();
    let (mesh, _) = shape_file(dir.path());
    let o = dir.path().join("d.npy");
    let run = |limit: &str| {
        asmw()
            .args([
                "describe",
                "--k",
                "40",
                "--json",
                "-q",
                "--memory-limit",
                limit,
            ])
            .arg(&mesh)
            .arg("--out")
            .arg(&o)
            .output()
            .unwrap()
    };
    let out = run("100K");
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("for one eigensolve") && err.contains("memory limit of 0.1 MiB"),
        "{err}"
    );
    assert!(!o.exists());
    for ok in ["4G", "none", "auto"] {
        let out = run(ok);
        assert!(
            out.status.success(),
            "{ok}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let planned = v["planned_memory_bytes"].as_u64().unwrap();
        assert!(planned > 0 && v["concurrent_solves"].as_u64().unwrap() >= 1);
        if ok == "4G" {
            assert_eq!(v["memory_limit_bytes"].as_u64(), Some(4 << 30));
        }
        if ok == "none" {
            assert!(v["memory_limit_bytes"].is_null());
        }
    }
    let out = run("lots");
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--memory-limit \"lots\""));
}
