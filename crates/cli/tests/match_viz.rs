//! `asmw match`, `asmw viz distance`, `asmw viz map`, `--config`, `--quiet` end to end.

mod common;

use assert_cmd::Command;

fn asmw() -> Command {
    Command::cargo_bin("asmw").unwrap()
}

const FAST: [&str; 2] = ["--k", "40"];

/// How far (in mean edge lengths) the default map between the two test bodies may land from
/// the truth.
const ACCURACY_EDGES: f64 = 0.5;

fn lines(path: &std::path::Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(str::to_string)
        .collect()
}

#[test]
fn match_writes_one_line_per_source_vertex_in_file_numbering() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = common::bodies(dir.path());
    let n = asmw_mesh::io::read_mesh(&a, &Default::default())
        .unwrap()
        .mesh
        .vertex_count();
    let map = dir.path().join("map.txt");
    let out = asmw()
        .arg("match")
        .arg(&a)
        .arg(&b)
        .args(FAST)
        .arg("--out")
        .arg(&map)
        .arg("--json")
        .output()
        .unwrap();
    common::assert_ok(&out);
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(summary["source_vertices"], n);
    assert_eq!(summary["descriptor"], "ASMWD");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("source vertices matched by ASMWD"), "{err}");
    let zero: Vec<usize> = lines(&map).iter().map(|l| l.parse().unwrap()).collect();
    assert_eq!(zero.len(), n);
    assert!(zero.iter().all(|&t| t < n));
    // The two bodies share one connectivity, so the truth is the identity: the default map
    // lands within half an edge length of it (0.09 measured on 2026-12-17).
    let target = asmw_mesh::io::read_mesh(&b, &Default::default())
        .unwrap()
        .mesh;
    let edges = mean_error(&zero, &target) / target.mean_edge_length();
    eprintln!("default map: mean error {edges:.3} edge lengths");
    assert!(
        edges < ACCURACY_EDGES,
        "{edges:.2} edge lengths from the truth"
    );
    // Matching a shape to itself is the identity; 1-based output is the same map plus one.
    let one = dir.path().join("one.txt");
    let out = asmw()
        .arg("match")
        .arg(&a)
        .arg(&a)
        .args(FAST)
        .arg("--out")
        .arg(&one)
        .arg("--one-based")
        .output()
        .unwrap();
    assert!(out.status.success());
    let one: Vec<usize> = lines(&one).iter().map(|l| l.parse().unwrap()).collect();
    let identity = one.iter().enumerate().filter(|(v, &t)| t == v + 1).count();
    assert_eq!(identity, n, "self-match must be the identity");
    // A vertex removed by repair (unreferenced) gets NaN.
    let mesh = asmw_mesh::io::read_mesh(&a, &Default::default())
        .unwrap()
        .mesh;
    let extra = common::off_with_unused_vertex(&mesh, dir.path(), "extra.off");
    let out = asmw()
        .arg("match")
        .arg(&extra)
        .arg(&b)
        .args(FAST)
        .arg("--out")
        .arg(&map)
        .output()
        .unwrap();
    assert!(out.status.success());
    let l = lines(&map);
    assert_eq!(l.len(), n + 1);
    assert_eq!(l[n], "NaN");
    assert!(String::from_utf8_lossy(&out.stderr).contains("1 removed by repair"));
}

#[test]
fn match_errors_are_one_line_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let (a, _) = common::bodies(dir.path());
    let map = dir.path().join("map.txt");
    for args in [
        vec![
            "match",
            a.to_str().unwrap(),
            "/nonexistent.off",
            "--out",
            map.to_str().unwrap(),
        ],
        vec![
            "match",
            a.to_str().unwrap(),
            a.to_str().unwrap(),
            "--descriptor",
            "nope",
            "--out",
            map.to_str().unwrap(),
        ],
        vec![
            "match",
            a.to_str().unwrap(),
            a.to_str().unwrap(),
            "--k",
            "40",
            "--out",
            "/nonexistent/dir/map.txt",
        ],
        vec!["match", a.to_str().unwrap()],
    ] {
        let out = asmw().args(&args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("asmw: error:"), "{err}");
    }
}

fn distance_png(
    dir: &std::path::Path,
    mesh: &std::path::Path,
    vertex: usize,
    extra: &[&str],
) -> (u32, u32, Vec<u8>) {
    let png = dir.join(format!("d{vertex}.png"));
    let out = asmw()
        .args(["viz", "distance"])
        .arg(mesh)
        .args([
            "--vertex",
            &vertex.to_string(),
            "--width",
            "640",
            "--height",
            "300",
        ])
        .args(FAST)
        .args(extra)
        .arg("--out")
        .arg(&png)
        .output()
        .unwrap();
    common::assert_ok(&out);
    common::decode_png(&png)
}

#[test]
fn viz_distance_png_has_the_size_and_depends_on_the_vertex() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = common::bodies(dir.path());
    let (w, h, p1) = distance_png(dir.path(), &a, 10, &[]);
    assert_eq!((w, h), (640, 300));
    let (_, _, p2) = distance_png(dir.path(), &a, 900, &[]);
    let differing = p1
        .chunks(3)
        .zip(p2.chunks(3))
        .filter(|(x, y)| x != y)
        .count();
    assert!(differing > 2000, "only {differing} pixels differ");
    // Colours: not a grey picture.
    assert!(
        p1.chunks(3).any(|c| c[2] > 150 && c[0] < 60),
        "no cold colour"
    );
    assert!(
        p1.chunks(3).any(|c| c[0] > 150 && c[2] < 60),
        "no hot colour"
    );
    // With a target: the nearest vertex in magenta on the right half.
    let (w, _, p3) = distance_png(dir.path(), &a, 10, &["--target", b.to_str().unwrap()]);
    let magenta_right = p3
        .chunks(3)
        .enumerate()
        .filter(|(i, c)| (i % w as usize) >= w as usize / 2 && c == &[255, 0, 255])
        .count();
    assert!(magenta_right > 5, "{magenta_right}");
    // PLY with per-vertex colours, and the target beside it.
    let ply = dir.path().join("d.ply");
    let out = asmw()
        .args(["viz", "distance"])
        .arg(&a)
        .args(["--vertex", "10"])
        .args(FAST)
        .args(["--target", b.to_str().unwrap(), "--out"])
        .arg(&ply)
        .output()
        .unwrap();
    common::assert_ok(&out);
    let head = std::fs::read(&ply).unwrap();
    assert!(String::from_utf8_lossy(&head[..300]).contains("property uchar red"));
    assert!(dir.path().join("d.target.ply").is_file());
}

#[test]
fn viz_errors_are_one_line_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = common::bodies(dir.path());
    let png = dir.path().join("x.png");
    let bad_map = dir.path().join("bad.txt");
    std::fs::write(&bad_map, "0\n1\n").unwrap();
    let far_map = dir.path().join("far.txt");
    let n = asmw_mesh::io::read_mesh(&a, &Default::default())
        .unwrap()
        .mesh
        .vertex_count();
    std::fs::write(&far_map, format!("{}\n", 10 * n).repeat(n)).unwrap();
    let (a, b, png) = (
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        png.to_str().unwrap(),
    );
    for (args, needle) in [
        (
            vec![
                "viz", "distance", a, "--vertex", "999999", "--k", "40", "--out", png,
            ],
            "out of range",
        ),
        (
            vec!["viz", "distance", a, "--vertex", "1", "--out", "x.jpg"],
            ".png or .ply",
        ),
        (
            vec![
                "viz", "distance", a, "--vertex", "1", "--k", "40", "--width", "3", "--out", png,
            ],
            "--width",
        ),
        (
            vec!["viz", "map", a, b, bad_map.to_str().unwrap(), "--out", png],
            "2 lines",
        ),
        (
            vec!["viz", "map", a, b, far_map.to_str().unwrap(), "--out", png],
            "line 1",
        ),
        (
            vec!["viz", "map", a, b, "/nonexistent.txt", "--out", png],
            "nonexistent",
        ),
    ] {
        let out = asmw().args(&args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

#[test]
fn viz_map_colours_the_target_through_the_map() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = common::bodies(dir.path());
    let map = dir.path().join("map.txt");
    assert!(asmw()
        .arg("match")
        .arg(&a)
        .arg(&b)
        .args(FAST)
        .arg("--out")
        .arg(&map)
        .output()
        .unwrap()
        .status
        .success());
    let png = dir.path().join("map.png");
    let out = asmw()
        .args(["viz", "map"])
        .arg(&a)
        .arg(&b)
        .arg(&map)
        .args([
            "--width", "800", "--height", "400", "--views", "1", "--json", "--out",
        ])
        .arg(&png)
        .output()
        .unwrap();
    common::assert_ok(&out);
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(summary["mapped_source_vertices"].as_u64().unwrap() > 1000);
    let (w, h, pixels) = common::decode_png(&png);
    assert_eq!((w, h), (800, 400));
    // Both halves show a coloured body (no grey fill: every target vertex got a colour).
    for half in 0..2 {
        let coloured = pixels
            .chunks(3)
            .enumerate()
            .filter(|(i, c)| {
                (i % w as usize) / (w as usize / 2) == half
                    && c != &[255, 255, 255]
                    && !(c[0] == c[1] && c[1] == c[2])
            })
            .count();
        assert!(coloured > 3000, "half {half}: {coloured}");
    }
}

#[test]
fn config_file_options_and_flags_that_win_and_quiet() {
    let dir = tempfile::tempdir().unwrap();
    let (a, _) = common::bodies(dir.path());
    let cfg = dir.path().join("asmw.toml");
    std::fs::write(&cfg, "[describe]\ndescriptor = \"hks\"\nk = 40\n").unwrap();
    let npy = dir.path().join("a.npy");
    let run = |extra: &[&str]| {
        asmw()
            .arg("--config")
            .arg(&cfg)
            .arg("describe")
            .arg(&a)
            .args(extra)
            .arg("--json")
            .arg("--out")
            .arg(&npy)
            .output()
            .unwrap()
    };
    let out = run(&[]);
    common::assert_ok(&out);
    let s: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(s["descriptor"], "HKS");
    let out = run(&["--descriptor", "wks"]);
    let s: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(s["descriptor"], "WKS", "the command line wins");
    let out = run(&["--quiet"]);
    assert!(out.status.success());
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::write(&cfg, "[describe]\nnot_an_option = 1\n").unwrap();
    let out = run(&[]);
    assert_eq!(out.status.code(), Some(2));
    std::fs::write(&cfg, "[describe\n").unwrap();
    let out = run(&[]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("asmw.toml"));
}

#[test]
fn viz_wavelet_single_and_grid() {
    let dir = tempfile::tempdir().unwrap();
    let (a, _) = common::bodies(dir.path());
    let one = dir.path().join("w.png");
    let out = asmw()
        .args(["viz", "wavelet"])
        .arg(&a)
        .args([
            "--vertex", "700", "--k", "40", "--scale", "2", "--width", "300", "--height", "200",
            "--views", "1", "--out",
        ])
        .arg(&one)
        .output()
        .unwrap();
    common::assert_ok(&out);
    let (w, h, px) = common::decode_png(&one);
    assert_eq!((w, h), (300, 200));
    // Signed colours: both red (positive) and blue (negative) lobes appear.
    assert!(
        px.chunks(3).any(|c| c[0] > 150 && c[2] < 120),
        "no positive lobe"
    );
    assert!(
        px.chunks(3).any(|c| c[2] > 150 && c[0] < 120),
        "no negative lobe"
    );
    let grid = dir.path().join("g.png");
    let out = asmw()
        .args(["viz", "wavelet"])
        .arg(&a)
        .args([
            "--vertex", "700", "--k", "40", "--grid", "--width", "900", "--height", "300", "--out",
        ])
        .arg(&grid)
        .output()
        .unwrap();
    common::assert_ok(&out);
    assert_eq!(common::decode_png(&grid).0, 900);
    for (args, needle) in [
        (
            vec!["--vertex", "700", "--scale", "9", "--out", "x.png"],
            "--scale 9",
        ),
        (vec!["--vertex", "700", "--grid", "--out", "x.ply"], ".png"),
        (
            vec!["--vertex", "99999", "--k", "40", "--out", "x.png"],
            "out of range",
        ),
    ] {
        let out = asmw()
            .args(["viz", "wavelet"])
            .arg(&a)
            .args(&args)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(
            String::from_utf8_lossy(&out.stderr).contains(needle),
            "{args:?}"
        );
    }
}

#[test]
fn viz_curves_png_and_svg() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = common::bodies(dir.path());
    let (a, b) = (a.to_str().unwrap(), b.to_str().unwrap());
    let svg = dir.path().join("c.svg");
    let out = asmw()
        .args([
            "viz", "curves", a, "10", b, "10", a, "900", b, "900", "--k", "40", "--json", "--out",
        ])
        .arg(&svg)
        .output()
        .unwrap();
    common::assert_ok(&out);
    let doc = std::fs::read_to_string(&svg).unwrap();
    assert!(doc.starts_with("<svg") && doc.contains("stroke-dasharray") && doc.contains("a:900"));
    let s: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(s["points"].as_array().unwrap().len(), 4);
    assert_eq!(s["points"][0]["values"].as_array().unwrap().len(), 48);
    let png = dir.path().join("c.png");
    let out = asmw()
        .args([
            "viz", "curves", a, "10", b, "10", "--k", "40", "--width", "500", "--height", "300",
            "--out",
        ])
        .arg(&png)
        .output()
        .unwrap();
    assert!(out.status.success());
    assert_eq!(common::decode_png(&png).0, 500);
    for args in [
        vec![a, "10", b],
        vec![a, "x", b, "1"],
        vec![a, "10", b, "999999"],
    ] {
        let out = asmw()
            .args(["viz", "curves"])
            .args(&args)
            .args(["--k", "40", "--out"])
            .arg(&png)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
    }
}

#[test]
fn mutual_filter_writes_nan_for_one_sided_matches() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = common::bodies(dir.path());
    let map = dir.path().join("m.txt");
    let out = asmw()
        .arg("match")
        .arg(&a)
        .arg(&b)
        .args(FAST)
        .args(["--mutual", "--json", "--out"])
        .arg(&map)
        .output()
        .unwrap();
    common::assert_ok(&out);
    let l = lines(&map);
    let nan = l.iter().filter(|x| *x == "NaN").count();
    assert!(nan > 0 && nan < l.len(), "{nan} of {}", l.len());
    let s: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(s["unmatched_source_vertices"], nan);
    // A shape matched to itself: every match is mutual.
    let out = asmw()
        .arg("match")
        .arg(&a)
        .arg(&a)
        .args(FAST)
        .args(["--mutual", "--out"])
        .arg(&map)
        .output()
        .unwrap();
    assert!(out.status.success());
    assert!(lines(&map).iter().all(|x| x != "NaN"));
}

/// Mean distance (in space, on the target) from each mapped vertex to its truth, here the
/// identity (both bodies share one connectivity).
fn mean_error(map: &[usize], target: &asmw_mesh::TriMesh) -> f64 {
    let p = target.positions();
    map.iter()
        .enumerate()
        .map(|(v, &t)| {
            (0..3)
                .map(|c| (p[v][c] - p[t][c]).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .sum::<f64>()
        / map.len() as f64
}

#[test]
fn refined_maps_beat_nearest_neighbours_and_report_their_stages() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = common::bodies(dir.path());
    let target = asmw_mesh::io::read_mesh(&b, &Default::default())
        .unwrap()
        .mesh;
    let edge = target.mean_edge_length();
    let mut errors = Vec::new();
    for refine in [
        "none",
        "fmap",
        "zoomout",
        "fmap-zoomout",
        "discrete",
        "oriented",
        "both-ways",
        "bcicp",
    ] {
        let map = dir.path().join(format!("{refine}.txt"));
        let out = asmw()
            .arg("match")
            .arg(&a)
            .arg(&b)
            .args(["--refine", refine, "--samples", "800", "--json", "--out"])
            .arg(&map)
            .output()
            .unwrap();
        common::assert_ok(&out);
        let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(summary["refine"], refine);
        // Only the pipelines that choose among maps name candidates.
        let candidates = summary["candidates"].as_array().unwrap().len();
        if refine == "both-ways" || refine == "bcicp" {
            // both-ways: one when the forward map is trusted (--trust), two otherwise; bcicp:
            // both-ways' map where it scores as solved, BCICP's two otherwise.
            assert!((1..=2).contains(&candidates), "{candidates}");
        } else {
            assert_eq!(candidates, 0);
        }
        let stages = summary["seconds"]["stages"].as_array().unwrap();
        assert!(!stages.is_empty() && stages.iter().all(|s| s["seconds"].as_f64().unwrap() >= 0.0));
        let m: Vec<usize> = lines(&map).iter().map(|l| l.parse().unwrap()).collect();
        assert_eq!(m.len(), target.vertex_count());
        errors.push((refine, mean_error(&m, &target) / edge));
    }
    eprintln!("mean error in edge lengths: {errors:?}");
    let raw = errors[0].1;
    for &(refine, e) in &errors[2..] {
        // Every ZoomOut-based map is well below the raw one ...
        assert!(e < 0.8 * raw, "{refine}: {e:.2} edges (raw {raw:.2})");
    }
    // ... and the discrete optimisation lands within a fraction of an edge of the truth.
    assert!(errors[4].1 < 0.5, "discrete: {:.2} edges", errors[4].1);
    // The default is the both-ways pipeline: fmap-zoomout and the flip repair, both ways
    // (with --trust 0: every map, trusted or not, goes both ways).
    let map = dir.path().join("default.txt");
    let out = asmw()
        .arg("match")
        .arg(&a)
        .arg(&b)
        .args(["--samples", "800", "--trust", "0", "--json", "--out"])
        .arg(&map)
        .output()
        .unwrap();
    common::assert_ok(&out);
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(summary["refine"], "both-ways");
    // Both directions' maps, the kept one (the lower map score) first.
    let candidates = summary["candidates"].as_array().unwrap();
    let mut names: Vec<&str> = candidates
        .iter()
        .map(|c| c["name"].as_str().unwrap())
        .collect();
    let scores: Vec<f64> = candidates
        .iter()
        .map(|c| c["score"].as_f64().unwrap())
        .collect();
    assert!(scores.len() == 2 && scores[0] <= scores[1], "{scores:?}");
    names.sort();
    assert_eq!(names, ["oriented", "reverse-oriented"]);
    let stages: Vec<&str> = summary["seconds"]["stages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["stage"].as_str().unwrap())
        .collect();
    assert!(
        stages.contains(&"zoomout")
            && stages.contains(&"flip repair")
            && stages.contains(&"reverse flip repair"),
        "{stages:?}"
    );
    let m: Vec<usize> = lines(&map).iter().map(|l| l.parse().unwrap()).collect();
    let e = mean_error(&m, &target) / edge;
    assert!(
        e <= errors[3].1 + 0.05,
        "oriented {e:.2} edges, fmap-zoomout {:.2}",
        errors[3].1
    );
}

#[test]
fn bad_refinement_options_are_one_line_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = common::bodies(dir.path());
    let map = dir.path().join("m.txt");
    let run = |target: &std::path::Path, extra: &[&str]| {
        let out = asmw()
            .arg("match")
            .arg(&a)
            .arg(target)
            .args(FAST)
            .args(extra)
            .arg("--out")
            .arg(&map)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{extra:?}");
        let err = String::from_utf8_lossy(&out.stderr).to_string();
        assert_eq!(err.trim_end().lines().count(), 1, "{extra:?}: {err}");
        assert!(err.starts_with("asmw: error:"), "{err}");
        err
    };
    for extra in [
        vec!["--refine", "sideways"],
        vec!["--k-final", "5000"],
        vec!["--k-init", "0"],
        vec!["--step", "0"],
        vec!["--trust=-1"],
        vec!["--trust", "NaN"],
    ] {
        run(&b, &extra);
    }
    // Options are checked before any mesh is read or described: with a target that does not
    // exist, the message is still about the schedule.
    let missing = dir.path().join("missing.off");
    for extra in [
        vec!["--k-init", "0"],
        vec!["--step", "0"],
        vec!["--orientation-weight=-1"],
    ] {
        let err = run(&missing, &extra);
        assert!(
            !err.contains("missing.off") && (err.contains("schedule") || err.contains("weight")),
            "{extra:?}: {err}"
        );
    }
}

#[test]
fn candidates_are_written_beside_the_map_the_kept_one_first() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = common::bodies(dir.path());
    let map = dir.path().join("map.txt");
    let folder = dir.path().join("candidates");
    let out = asmw()
        .arg("match")
        .arg(&a)
        .arg(&b)
        .args(FAST)
        .args(["--trust", "0", "--one-based", "--json", "--out"])
        .arg(&map)
        .arg("--candidates")
        .arg(&folder)
        .output()
        .unwrap();
    common::assert_ok(&out);
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let candidates = summary["candidates"].as_array().unwrap();
    // Both directions' maps at least (--trust 0), each in its own file, in --out's format.
    assert!(candidates.len() >= 2, "{candidates:?}");
    let kept = lines(&map);
    let mut names = Vec::new();
    for (i, c) in candidates.iter().enumerate() {
        let name = c["name"].as_str().unwrap();
        let file = std::path::PathBuf::from(c["file"].as_str().unwrap());
        assert_eq!(file, folder.join(format!("{name}.txt")));
        let written = lines(&file);
        assert_eq!(written.len(), kept.len(), "{name}");
        // 1-based, as --one-based asks.
        assert!(written
            .iter()
            .all(|l| (1..=kept.len()).contains(&l.parse::<usize>().unwrap())));
        if i == 0 {
            assert_eq!(
                written, kept,
                "the kept candidate is the map written to --out"
            );
        }
        names.push(name.to_string());
    }
    names.sort();
    names.dedup();
    assert_eq!(names.len(), candidates.len(), "one file per candidate");
    // Only the pipelines that choose among maps have candidates to write.
    let out = asmw()
        .arg("match")
        .arg(&a)
        .arg(&b)
        .args(FAST)
        .args(["--refine", "zoomout", "--out"])
        .arg(&map)
        .arg("--candidates")
        .arg(&folder)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("--candidates"), "{err}");
}
