//! `asmw describe --batch`: every mesh of a folder, shards, resumption, failures.

mod common;

use assert_cmd::Command;

fn asmw() -> Command {
    Command::cargo_bin("asmw").unwrap()
}

fn folder() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for (i, r) in [1.0, 1.3, 0.8, 1.1].iter().enumerate() {
        let m = asmw_mesh::primitives::ellipsoid(*r, 1.0, 0.7, 2).unwrap();
        asmw_mesh::io::write_mesh(dir.path().join(format!("m{i}.off")), &m, None).unwrap();
    }
    std::fs::write(dir.path().join("notes.txt"), "not a mesh").unwrap();
    dir
}

fn batch(dir: &std::path::Path, out: &std::path::Path, extra: &[&str]) -> std::process::Output {
    asmw()
        .args(["describe", "--batch"])
        .arg(dir)
        .arg("--out")
        .arg(out)
        .args(["--k", "30", "--descriptor", "hks"])
        .args(extra)
        .output()
        .unwrap()
}

#[test]
fn batch_describes_every_mesh_and_skips_finished_ones() {
    let dir = folder();
    let out = dir.path().join("out");
    let o = batch(dir.path(), &out, &["--jobs", "2", "--json"]);
    common::assert_ok(&o);
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(s["described"], 4);
    for i in 0..4 {
        let bytes = std::fs::read(out.join(format!("m{i}.npy"))).unwrap();
        assert_eq!(&bytes[..6], b"\x93NUMPY");
    }
    let o = batch(dir.path(), &out, &["--json"]);
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        (s["described"].as_u64(), s["skipped_existing"].as_u64()),
        (Some(0), Some(4))
    );
}

#[test]
fn shards_partition_the_folder() {
    let dir = folder();
    let mut seen = Vec::new();
    for shard in ["0/3", "1/3", "2/3"] {
        let out = dir.path().join(format!("out{}", &shard[..1]));
        let o = batch(dir.path(), &out, &["--shard", shard, "--format", "csv"]);
        common::assert_ok(&o);
        let mut names: Vec<String> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
            .collect();
        names.sort();
        seen.extend(names);
    }
    seen.sort();
    assert_eq!(seen, vec!["m0.csv", "m1.csv", "m2.csv", "m3.csv"]);
    for bad in ["3/3", "1", "a/b", "0/0"] {
        let o = batch(dir.path(), &dir.path().join("x"), &["--shard", bad]);
        assert_eq!(o.status.code(), Some(2), "{bad}");
    }
}

#[test]
fn a_broken_mesh_fails_alone() {
    let dir = folder();
    std::fs::write(
        dir.path().join("broken.off"),
        "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n",
    )
    .unwrap();
    let out = dir.path().join("out");
    let o = batch(dir.path(), &out, &[]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("1 of 5 meshes failed") && err.contains("broken.off"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_dir(&out).unwrap().count(),
        4,
        "the good ones are written"
    );
    let o = asmw()
        .args(["describe", "--batch", "/nonexistent", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}
