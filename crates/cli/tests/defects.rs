//! Meshes with topological defects (fixtures/defect_*.off, written by fixtures/make_fixtures.py):
//! every command repairs them by default (split, cut, reported) and refuses them with --strict.

use std::path::PathBuf;
use std::process::Command;

fn asmw() -> Command {
    Command::new(env!("CARGO_BIN_EXE_asmw"))
}

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(name)
}

/// (fixture, a phrase its repair report contains, whether --strict refuses it)
const DEFECTS: [(&str, &str, bool); 5] = [
    (
        "defect_triple_edge.off",
        "1 edge(s) with more than two faces",
        true,
    ),
    ("defect_bowtie.off", "split 1 non-manifold vertex", true),
    (
        "defect_reversed_duplicate.off",
        "removed 1 duplicate triangle",
        false,
    ),
    ("defect_moebius.off", "cut a non-orientable component", true),
    ("defect_both.off", "cut a non-orientable component", true),
];

fn file_vertices(path: &PathBuf) -> usize {
    let text = std::fs::read_to_string(path).unwrap();
    let counts = text.lines().nth(1).unwrap();
    counts.split_whitespace().next().unwrap().parse().unwrap()
}

#[test]
fn every_command_repairs_defects_by_default_and_refuses_them_with_strict() {
    let dir = tempfile::tempdir().unwrap();
    for (name, phrase, refused) in DEFECTS {
        let mesh = fixture(name);
        let n = file_vertices(&mesh);
        let out = |ext: &str| dir.path().join(format!("{name}.{ext}"));
        let runs: Vec<(Vec<String>, PathBuf)> = vec![
            (vec!["info".into(), "--json".into()], out("json")),
            (
                vec![
                    "spectrum".into(),
                    "--k".into(),
                    "10".into(),
                    "--values".into(),
                ],
                out("values"),
            ),
            (
                vec!["describe".into(), "--k".into(), "40".into(), "--out".into()],
                out("csv"),
            ),
            (
                vec![
                    "viz".into(),
                    "distance".into(),
                    "--vertex".into(),
                    "3".into(),
                    "--k".into(),
                    "40".into(),
                    "--out".into(),
                ],
                out("png"),
            ),
            (
                vec![
                    "viz".into(),
                    "wavelet".into(),
                    "--vertex".into(),
                    "3".into(),
                    "--k".into(),
                    "40".into(),
                    "--out".into(),
                ],
                out("wavelet.png"),
            ),
        ];
        // `asmw [--strict] COMMAND [SUBCOMMAND] MESH ARGS… [OUT]`.
        let command = |args: &[String], strict: bool, target: Option<&PathBuf>| {
            let mut cmd = asmw();
            if strict {
                cmd.arg("--strict");
            }
            cmd.arg(&args[0]);
            if args[0] == "viz" {
                cmd.arg(&args[1]).arg(&mesh).args(&args[2..]);
            } else {
                cmd.arg(&mesh).args(&args[1..]);
            }
            if let Some(t) = target {
                cmd.arg(t);
            }
            cmd
        };
        for (args, target) in &runs {
            let info = args[0] == "info";
            let o = command(args, false, (!info).then_some(target))
                .output()
                .unwrap();
            let err = String::from_utf8_lossy(&o.stderr);
            assert!(o.status.success(), "{name} {args:?}: {err}");
            if info {
                let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
                let repairs = v["repairs"].to_string();
                assert!(repairs.contains(phrase), "{name}: {repairs}");
            } else {
                assert!(target.exists(), "{name} {args:?}");
            }
            // The same command with --strict.
            let ext = target.extension().unwrap().to_string_lossy().to_string();
            let strict_out = dir.path().join(format!("strict.{ext}"));
            let mut strict = command(args, true, (!info).then_some(&strict_out));
            let o = strict.output().unwrap();
            let err = String::from_utf8_lossy(&o.stderr);
            if refused {
                assert_eq!(o.status.code(), Some(2), "{name} --strict {args:?}");
                assert_eq!(err.trim_end().lines().count(), 1, "{err}");
                assert!(err.contains(name) && err.contains("--strict"), "{err}");
            } else {
                assert!(o.status.success(), "{name} --strict {args:?}: {err}");
            }
        }
        // The repair is reported: a sentence on stderr, and in --json.
        let o = asmw()
            .arg("describe")
            .arg(&mesh)
            .args(["--k", "40", "--json", "--out"])
            .arg(out("npy"))
            .output()
            .unwrap();
        assert!(o.status.success());
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(phrase), "{name}: {err}");
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert!(v["repairs"].to_string().contains(phrase), "{name}: {v}");
        // Outputs in the file's numbering: one descriptor row and one spectrum row per file
        // vertex, every value finite (no vertex lost or left without mass by the split).
        let csv = std::fs::read_to_string(out("csv")).unwrap();
        let rows: Vec<&str> = csv.lines().skip(1).filter(|l| !l.is_empty()).collect();
        assert_eq!(rows.len(), n, "{name}");
        assert!(
            rows.iter()
                .flat_map(|r| r.split(','))
                .all(|x| x.parse::<f64>().is_ok_and(f64::is_finite)),
            "{name}"
        );
        // A shape matched onto itself by nearest neighbours, in file numbering: every vertex
        // onto one with the same descriptor (itself, or its image under the shape's symmetry).
        let desc: Vec<Vec<f64>> = rows
            .iter()
            .map(|r| r.split(',').map(|x| x.parse().unwrap()).collect())
            .collect();
        let map = out("map");
        // The shape onto itself with `extra` options: the map's lines, one per file vertex.
        let self_match = |extra: &[&str]| -> Vec<usize> {
            let o = asmw()
                .arg("match")
                .arg(&mesh)
                .arg(&mesh)
                .args(["--k", "40"])
                .args(extra)
                .arg("--out")
                .arg(&map)
                .output()
                .unwrap();
            assert!(
                o.status.success(),
                "{name} {extra:?}: {}",
                String::from_utf8_lossy(&o.stderr)
            );
            let lines: Vec<usize> = std::fs::read_to_string(&map)
                .unwrap()
                .lines()
                .map(|l| l.trim().parse().unwrap())
                .collect();
            assert_eq!(lines.len(), n, "{name} {extra:?}");
            lines
        };
        for (i, &j) in self_match(&["--refine", "none"]).iter().enumerate() {
            let d: f64 = desc[i]
                .iter()
                .zip(&desc[j])
                .map(|(a, b)| (a - b).powi(2))
                .sum();
            let norm: f64 = desc[i].iter().map(|a| a * a).sum();
            assert!(d <= 1e-12 * norm.max(1e-300), "{name}: {i} -> {j}");
        }
        // The default dense map runs on the repaired meshes too.
        self_match(&["--k-final", "30", "--k-fit", "10", "--k-init", "10"]);
        // And the map is shown as any other.
        let o = asmw()
            .args(["viz", "map"])
            .arg(&mesh)
            .arg(&mesh)
            .arg(&map)
            .arg("--out")
            .arg(out("map.png"))
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let o = asmw()
            .args(["--strict", "viz", "map"])
            .arg(&mesh)
            .arg(&mesh)
            .arg(&map)
            .arg("--out")
            .arg(out("strict.map.png"))
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(if refused { 2 } else { 0 }), "{name}");
    }
}
