//! `asmw info` end to end: output, JSON keys, exit codes and one-line errors.

use std::path::PathBuf;

use assert_cmd::Command;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(name)
}

fn asmw() -> Command {
    Command::cargo_bin("asmw").unwrap()
}

#[test]
fn info_prints_counts_and_repairs() {
    let out = asmw()
        .arg("info")
        .arg(fixture("needs_repair.off"))
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("vertices              6 (file: 7)"), "{text}");
    assert!(text.contains("euler characteristic  1"), "{text}");
    assert!(text.contains("unreferenced"), "{text}");
}

#[test]
fn info_json_has_the_documented_keys() {
    let out = asmw()
        .args(["info", "--json"])
        .arg(fixture("cube_quads.obj"))
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["vertices"], 8);
    assert_eq!(v["faces"], 12);
    assert_eq!(v["components"], 1);
    assert_eq!(v["boundary_loops"], 0);
    assert_eq!(v["euler_characteristic"], 2);
    assert!((v["area"].as_f64().unwrap() - 6.0).abs() < 1e-12);
    assert_eq!(v["warnings"].as_array().unwrap().len(), 0);
    assert_eq!(v["format"], "obj");
}

#[test]
fn every_broken_fixture_exits_2_with_one_line_naming_the_file() {
    let dir = fixture("");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        if !name.starts_with("broken_") {
            continue;
        }
        // Topological defects are repaired by default: refused only with --strict.
        let topology = [
            "broken_mobius.off",
            "broken_nonmanifold_edge.off",
            "broken_nonmanifold_vertex.off",
        ];
        if topology.contains(&name.as_str()) {
            asmw().arg("info").arg(&path).assert().success();
        }
        let out = asmw()
            .args(["--strict", "info"])
            .arg(&path)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{name}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.lines().count(), 1, "{name}: {err}");
        assert!(
            err.starts_with("asmw: error: ") && err.contains(&name),
            "{name}: {err}"
        );
        n += 1;
    }
    assert!(n >= 15);
}

#[test]
fn allow_non_manifold_turns_the_error_into_a_warning() {
    let f = fixture("broken_nonmanifold_edge.off");
    asmw().args(["--strict", "info"]).arg(&f).assert().code(2);
    let out = asmw()
        .args(["info", "--json", "--allow-non-manifold"])
        .arg(&f)
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["warnings"][0]
        .as_str()
        .unwrap()
        .contains("non-manifold edge"));
}

#[test]
fn missing_file_and_bad_usage() {
    let out = asmw()
        .args(["info", "/nonexistent/x.off"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    asmw().arg("info").assert().code(2);
    asmw().arg("--help").assert().success();
}

#[test]
fn garbage_files_never_panic() {
    let dir = tempfile::tempdir().unwrap();
    let mut state = 12345u64;
    for ext in ["off", "obj", "ply"] {
        for k in 0..20 {
            let mut bytes = match ext {
                "off" => b"OFF\n3 1 0\n".to_vec(),
                "ply" => b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n".to_vec(),
                _ => b"v 0 0 0\n".to_vec(),
            };
            for _ in 0..(k * 7) {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                bytes.push(b"0123456789 -.\nfv#e"[(state >> 59) as usize % 18]);
            }
            let p = dir.path().join(format!("g{k}.{ext}"));
            std::fs::write(&p, &bytes).unwrap();
            let code = asmw().arg("info").arg(&p).output().unwrap().status.code();
            assert!(
                matches!(code, Some(0) | Some(2)),
                "{ext} #{k}: exit {code:?}"
            );
        }
    }
}
