//! `cargo xtask eval` end to end on a small synthetic subset (what CI runs): outputs, plots,
//! the descriptor cache, the left/right benchmark, and bad input.

use std::process::Command;

fn xtask() -> Command {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
}

fn small(out: &std::path::Path) -> std::process::Output {
    xtask()
        .args([
            "eval",
            "--subjects",
            "2",
            "--poses",
            "2",
            "--levels",
            "2",
            "--pairs",
            "2",
        ])
        .args([
            "--k",
            "60",
            "--descriptors",
            "asmwd,hks",
            "--landmarks",
            "0",
            "--out",
        ])
        .arg(out)
        .output()
        .unwrap()
}

#[test]
fn synthetic_subset_end_to_end() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let first = small(&out);
    let log = String::from_utf8_lossy(&first.stderr);
    assert!(first.status.success(), "{log}");
    assert!(log.contains("2 computed, 0 cached"), "{log}");
    let results: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("results.json")).unwrap()).unwrap();
    assert_eq!(results["dataset"], "synthetic");
    assert_eq!(results["pairs"], 2);
    assert_eq!(results["directed_pairs"], 4);
    assert_eq!(results["direction"], "both");
    for name in ["ASMWD", "HKS"] {
        let d = &results["descriptors"][name];
        for field in [
            "mean_geodesic_error",
            "sym_tolerant_error",
            "flip_rate",
            "seconds_per_shape",
        ] {
            assert!(
                d[field].as_f64().is_some_and(f64::is_finite),
                "{name}.{field}: {d}"
            );
        }
        for curve in ["cmc", "roc", "cqc"] {
            assert!(
                d[curve].as_array().is_some_and(|c| c.len() > 10),
                "{name}.{curve}"
            );
        }
        // Every vertex is a landmark: 4 directed matches of 1634 vertices.
        assert_eq!(d["matches"], 4 * 1634);
    }
    // The benchmark's point: on mirror-symmetric bodies the isotropic HKS confuses left and
    // right about half the time; the anisotropic ASMWD does so much less.
    let flip = |n: &str| results["descriptors"][n]["flip_rate"].as_f64().unwrap();
    assert!(flip("HKS") > 0.35, "HKS flip rate {}", flip("HKS"));
    assert!(
        flip("ASMWD") < flip("HKS") - 0.1,
        "ASMWD {} vs HKS {}",
        flip("ASMWD"),
        flip("HKS")
    );
    for plot in ["cmc", "roc", "cqc"] {
        let png = std::fs::read(out.join(format!("{plot}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        let svg = std::fs::read_to_string(out.join(format!("{plot}.svg"))).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.contains("ASMWD") && svg.contains("stroke-dasharray")
        );
    }
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("| ASMWD |") && md.contains("cqc.png"));
    // A rerun takes every descriptor from the cache and gives the same numbers.
    let second = small(&out);
    let log = String::from_utf8_lossy(&second.stderr);
    assert!(second.status.success(), "{log}");
    assert!(
        log.contains("0 computed, 2 cached") && !log.contains("1 computed"),
        "{log}"
    );
    let again: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("results.json")).unwrap()).unwrap();
    assert_eq!(
        again["descriptors"]["ASMWD"]["mean_geodesic_error"],
        results["descriptors"]["ASMWD"]["mean_geodesic_error"]
    );
}

#[test]
fn bad_input_is_one_line_and_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    for args in [
        vec!["eval", "--dataset", "/nonexistent/collection"],
        vec!["eval", "--descriptors", "nope"],
        vec!["eval", "--subjects", "0"],
        vec!["eval", "--pairs", "many"],
    ] {
        let o = xtask()
            .args(&args)
            .arg("--out")
            .arg(dir.path())
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    }
}

#[test]
fn perturbation_study_small() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("p");
    let o = xtask()
        .args([
            "perturb",
            "--levels",
            "2",
            "--shapes",
            "1",
            "--k",
            "40",
            "--landmarks",
            "200",
        ])
        .args(["--kinds", "global-scale,holes,pose", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let log = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{log}");
    let r: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("results.json")).unwrap()).unwrap();
    let rows = r["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 3 + 3 + 2);
    for row in rows {
        let errs = row["mean_geodesic_error"].as_object().unwrap();
        assert_eq!(errs.len(), 5);
        for (name, e) in errs {
            let e = e.as_f64().unwrap();
            assert!(e.is_finite() && e >= 0.0, "{row}");
            // Every descriptor is scale-invariant (heat-trace times, area-RMS columns): a
            // globally scaled copy matches exactly.
            if row["perturbation"] == "global-scale" {
                assert!(e < 1e-3, "{name} under global scaling: {e}");
            }
        }
    }
    for f in [
        "report.md",
        "fig4.png",
        "perturb-holes.png",
        "perturb-holes.svg",
        "perturb-pose.png",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let o = xtask()
        .args(["perturb", "--kinds", "melt"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}

/// `--strict` refuses a collection with a non-manifold mesh (one line, exit 2, naming the file
/// and the flag); by default the mesh is split and its repair reported.
#[test]
fn strict_refuses_a_non_manifold_collection() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("bowties");
    std::fs::create_dir_all(&data).unwrap();
    let fixture =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/defect_bowtie.off");
    for name in ["a.off", "b.off"] {
        std::fs::copy(&fixture, data.join(name)).unwrap();
    }
    let o = xtask()
        .args([
            "eval",
            "--strict",
            "--descriptors",
            "hks",
            "--k",
            "30",
            "--dataset",
        ])
        .arg(&data)
        .arg("--out")
        .arg(dir.path().join("out"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    let last = err.trim_end().lines().last().unwrap_or("");
    assert!(last.contains("a.off") && last.contains("--strict"), "{err}");
    let o = xtask()
        .args(["eval", "--descriptors", "hks", "--k", "30", "--dataset"])
        .arg(&data)
        .arg("--out")
        .arg(dir.path().join("out2"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("split 1 non-manifold vertex"), "{err}");
}
