//! `cargo xtask bench-maps` end to end on a small synthetic collection without the peer: the
//! refined maps beat nearest neighbours, bench.json carries what the README reports, and bad
//! input is exit 2.

use std::process::Command;

fn xtask() -> Command {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
}

#[test]
fn bench_maps_without_the_peer_on_a_synthetic_collection() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("synthetic");
    let o = xtask()
        .args([
            "synthetic",
            "--subjects",
            "1",
            "--poses",
            "3",
            "--levels",
            "2",
            "--out",
        ])
        .arg(&data)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = dir.path().join("bench");
    let o = xtask()
        .args([
            "bench-maps",
            "--pairs",
            "2",
            "--both-directions",
            "--no-peer",
            "--dataset",
        ])
        .arg(&data)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("peer disabled"), "{err}");
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(table.contains("ours: ASMWD both-ways"), "{table}");
    let bench: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("bench.json")).unwrap()).unwrap();
    assert_eq!(bench["pairs"], 2);
    assert_eq!(bench["directed_pairs"], 4);
    assert!(bench["pyfm_wks"].is_null() && bench["pyfm_asmwd"].is_null());
    assert!(!bench["cpu"].as_str().unwrap().is_empty());
    let ours = bench["ours"]["mean_geodesic_error"].as_f64().unwrap();
    let nn = bench["nearest_neighbours"]["mean_geodesic_error"]
        .as_f64()
        .unwrap();
    assert!(ours.is_finite() && ours < nn, "ours {ours}, nearest {nn}");
    assert_eq!(bench["ours"]["errors"].as_array().unwrap().len(), 4);
    assert!(bench["ours"]["seconds_per_pair"].as_f64().unwrap() > 0.0);
    // Our ZoomOut from the same nearest-neighbour map (pyFM's like-for-like pipeline), and the
    // default pipeline's stages.
    let zoomout = bench["ours_zoomout"]["mean_geodesic_error"]
        .as_f64()
        .unwrap();
    assert!(
        zoomout.is_finite() && zoomout < nn,
        "zoomout {zoomout}, nearest {nn}"
    );
    assert!(table.contains("ours: ZoomOut from ASMWD NN map"), "{table}");
    let stages = bench["ours_stage_seconds_per_pair"].as_object().unwrap();
    assert!(stages.contains_key("functional map fit") && stages.contains_key("zoomout"));
    assert_eq!(bench["subdivisions"], 0);
    assert_eq!(bench["samples"], 2000);
    let coarse = bench["vertices_per_shape"].as_f64().unwrap();

    // --subdivide: the same landmarks on meshes of about four times the vertices.
    let fine = dir.path().join("fine");
    let o = xtask()
        .args([
            "bench-maps",
            "--pairs",
            "1",
            "--subdivide",
            "1",
            "--samples",
            "600",
            "--refine",
            "oriented",
            "--no-peer",
            "--dataset",
        ])
        .arg(&data)
        .arg("--out")
        .arg(&fine)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let bench: serde_json::Value =
        serde_json::from_slice(&std::fs::read(fine.join("bench.json")).unwrap()).unwrap();
    assert_eq!(bench["subdivisions"], 1);
    assert_eq!(bench["samples"], 600);
    assert_eq!(bench["pipeline"], "oriented");
    let stages = bench["ours_stage_seconds_per_pair"].as_object().unwrap();
    // The target's symmetry is made only for a map with a flipped region.
    assert!(stages.contains_key("flip repair"), "{stages:?}");
    let v = bench["vertices_per_shape"].as_f64().unwrap();
    assert!(v > 3.5 * coarse && v < 4.5 * coarse, "{coarse} -> {v}");
    let err = bench["ours"]["mean_geodesic_error"].as_f64().unwrap();
    assert!(err.is_finite() && err < 0.2, "{err}");

    for args in [
        vec!["bench-maps", "--dataset", "/nonexistent/collection"],
        vec!["bench-maps", "--pairs", "0"],
        vec!["bench-maps", "--frobnicate"],
        vec!["bench-maps", "--subdivide", "9"],
        vec!["bench-maps", "--samples", "many"],
        vec!["bench-maps", "--refine", "none"],
        vec!["bench-maps", "--refine", "sideways"],
    ] {
        let o = xtask().args(&args).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}
