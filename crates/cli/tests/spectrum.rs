//! `asmw spectrum` end to end: values, .npy vectors in the file's numbering, timings, errors.

mod common;

use assert_cmd::Command;

fn asmw() -> Command {
    Command::cargo_bin("asmw").unwrap()
}

/// An icosphere OFF file with one extra unreferenced vertex appended (file vertex `n`).
fn sphere_file(dir: &std::path::Path) -> (std::path::PathBuf, usize) {
    let mesh = asmw_mesh::primitives::icosphere(3, 1.0).unwrap();
    (
        common::off_with_unused_vertex(&mesh, dir, "sphere.off"),
        mesh.vertex_count(),
    )
}

/// Reads a little-endian float64 C-order .npy: (rows, cols, data).
fn read_npy(path: &std::path::Path) -> (usize, usize, Vec<f64>) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00");
    let hlen = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let header = std::str::from_utf8(&bytes[10..10 + hlen]).unwrap();
    assert!(header.contains("'descr': '<f8'") && header.contains("'fortran_order': False"));
    assert_eq!((10 + hlen) % 64, 0);
    let shape = &header[header.find("'shape': (").unwrap() + 10..];
    let shape: Vec<usize> = shape[..shape.find(')').unwrap()]
        .split(',')
        .filter_map(|s| s.trim().parse().ok())
        .collect();
    let data: Vec<f64> = bytes[10 + hlen..]
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect();
    assert_eq!(data.len(), shape[0] * shape[1]);
    (shape[0], shape[1], data)
}

#[test]
fn values_vectors_and_timings() {
    let dir = tempfile::tempdir().unwrap();
    let (mesh, n) = sphere_file(dir.path());
    let values = dir.path().join("v.txt");
    let vectors = dir.path().join("v.npy");
    let out = asmw()
        .arg("spectrum")
        .arg(&mesh)
        .args(["--k", "16", "--values"])
        .arg(&values)
        .arg("--vectors")
        .arg(&vectors)
        .output()
        .unwrap();
    common::assert_ok(&out);
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("eigensolver") && err.contains("largest relative residual"),
        "{err}"
    );
    let v: Vec<f64> = std::fs::read_to_string(&values)
        .unwrap()
        .lines()
        .map(|l| l.parse().unwrap())
        .collect();
    assert_eq!(v.len(), 16);
    assert!(v.windows(2).all(|w| w[0] <= w[1]));
    assert!(v[0].abs() < 1e-8);
    // l = 1, 2, 3 of the unit sphere: 2, 6, 12 (to discretisation error).
    // Multiplicities 2l + 1: indices 1..4, 4..9 and 9..16.
    for (l, range) in [(1.0, 1..4), (2.0, 4..9), (3.0, 9..16)] {
        let exact: f64 = l * (l + 1.0);
        assert!(
            v[range].iter().all(|x| (x - exact).abs() < 0.025 * exact),
            "l = {l}: {v:?}"
        );
    }
    let (rows, cols, data) = read_npy(&vectors);
    assert_eq!((rows, cols), (n + 1, 16));
    // The unreferenced file vertex n has a NaN row; the others are finite.
    assert!((0..16).all(|c| data[n * 16 + c].is_nan()));
    assert!(data[..n * 16].iter().all(|x| x.is_finite()));
    // First eigenvector: constant 1/sqrt(area).
    let c0 = data[0];
    assert!((0..n).all(|r| (data[r * 16] - c0).abs() < 1e-8));
    assert!((c0.abs() - 1.0 / (4.0 * std::f64::consts::PI).sqrt()).abs() < 0.01);
}

#[test]
fn values_to_stdout_and_anisotropy() {
    let dir = tempfile::tempdir().unwrap();
    let (mesh, _) = sphere_file(dir.path());
    let iso = asmw()
        .arg("spectrum")
        .arg(&mesh)
        .args(["--k", "8"])
        .output()
        .unwrap();
    let aniso = asmw()
        .arg("spectrum")
        .arg(&mesh)
        .args(["--k", "8", "--alpha", "10", "--theta", "0.5"])
        .output()
        .unwrap();
    assert!(iso.status.success() && aniso.status.success());
    let parse = |o: &[u8]| -> Vec<f64> {
        String::from_utf8_lossy(o)
            .lines()
            .map(|l| l.parse().unwrap())
            .collect()
    };
    let (a, b) = (parse(&iso.stdout), parse(&aniso.stdout));
    assert_eq!(a.len(), 8);
    assert!(a
        .iter()
        .zip(&b)
        .skip(1)
        .any(|(x, y)| (x - y).abs() > 1e-3 * x));
}

#[test]
fn bad_requests_exit_2_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let (mesh, n) = sphere_file(dir.path());
    for args in [
        vec!["--k", "0"],
        vec!["--k", &format!("{}", n + 5)],
        vec!["--alpha", "-1"],
    ] {
        let out = asmw()
            .arg("spectrum")
            .arg(&mesh)
            .args(&args)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert_eq!(String::from_utf8(out.stderr).unwrap().lines().count(), 1);
    }
    let out = asmw()
        .args(["spectrum", "/nonexistent.off"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

/// The largest relative residual that `asmw spectrum` prints on stderr.
fn printed_residual(stderr: &str) -> f64 {
    let line = stderr
        .lines()
        .find(|l| l.starts_with("largest relative residual"))
        .unwrap_or_else(|| panic!("no residual line in {stderr}"));
    line.rsplit(' ').next().unwrap().parse().unwrap()
}

#[test]
fn polish_is_on_by_default_and_refinement_can_be_forced() {
    let dir = tempfile::tempdir().unwrap();
    let (mesh, _) = sphere_file(dir.path());
    let run = |extra: &[&str]| {
        let out = asmw()
            .arg("spectrum")
            .arg(&mesh)
            .args(["--k", "30"])
            .args(extra)
            .output()
            .unwrap();
        common::assert_ok(&out);
        let err = String::from_utf8(out.stderr).unwrap();
        let values: Vec<f64> = String::from_utf8(out.stdout)
            .unwrap()
            .lines()
            .map(|l| l.parse().unwrap())
            .collect();
        (err, values)
    };
    let (default, v_default) = run(&[]);
    let (plain, v_plain) = run(&["--no-polish", "--tol", "1e-10"]);
    let (refined, v_refined) = run(&["--refine", "always", "--no-polish"]);
    let (unrefined, _) = run(&["--refine", "never", "--no-polish"]);
    assert!(plain.contains("polish steps 0"), "{plain}");
    // The last of --polish / --no-polish wins.
    let (last_on, _) = run(&["--no-polish", "--polish"]);
    assert!(!last_on.contains("polish steps 0"), "{last_on}");
    assert!(!default.contains("polish steps 0"), "{default}");
    assert!(refined.contains("(refined)") && !unrefined.contains("(refined)"));
    // The polished residuals are never worse (a step is kept only if it lowers the largest).
    assert!(printed_residual(&default) <= printed_residual(&plain));
    assert!(printed_residual(&default) < 1e-13, "{default}");
    for (a, b) in v_default
        .iter()
        .zip(&v_plain)
        .chain(v_default.iter().zip(&v_refined))
    {
        assert!((a - b).abs() <= 1e-8 * b.abs().max(1.0), "{a} vs {b}");
    }
}

/// The residual `asmw spectrum` prints, and its claim (< 1e-13 with the default polish),
/// recomputed independently from the written values and vectors: ‖Bφ − λMφ‖₂ / (‖B‖₁ ‖φ‖₂)
/// with the stiffness and masses assembled here.
#[test]
fn the_printed_residual_is_recomputed_from_the_written_pairs() {
    use asmw_mesh::{CurvatureFrames, CurvatureOptions, VertexAreas};
    use asmw_operator::{Albo, AlboAssembler, MassMatrix};
    let dir = tempfile::tempdir().unwrap();
    let (mesh_file, n) = sphere_file(dir.path());
    let (values, vectors) = (dir.path().join("v.txt"), dir.path().join("v.npy"));
    let out = asmw()
        .arg("spectrum")
        .arg(&mesh_file)
        .args(["--k", "30", "--values"])
        .arg(&values)
        .arg("--vectors")
        .arg(&vectors)
        .output()
        .unwrap();
    common::assert_ok(&out);
    let printed = printed_residual(&String::from_utf8(out.stderr).unwrap());
    let lambda: Vec<f64> = std::fs::read_to_string(&values)
        .unwrap()
        .lines()
        .map(|l| l.parse().unwrap())
        .collect();
    let (rows, k, data) = read_npy(&vectors);
    assert_eq!((rows, k), (n + 1, 30));
    // The file's first n vertices are the icosphere's, in its order.
    let mesh = asmw_mesh::primitives::icosphere(3, 1.0).unwrap();
    let frames = CurvatureFrames::compute(&mesh, &CurvatureOptions::default());
    let b = AlboAssembler::new(&mesh, &frames)
        .unwrap()
        .stiffness(&Albo::isotropic());
    let mass = MassMatrix::new(&mesh, VertexAreas::MixedVoronoi);
    let sparse = b.as_faer();
    let (cp, vals) = (sparse.symbolic().col_ptr(), sparse.val());
    let b_norm = (0..n)
        .map(|j| vals[cp[j]..cp[j + 1]].iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let mut worst = 0.0f64;
    for (i, &l) in lambda.iter().enumerate() {
        let phi: Vec<f64> = (0..n).map(|v| data[v * k + i]).collect();
        let mut y = vec![0.0; n];
        b.apply(&phi, &mut y);
        let res = (0..n)
            .map(|v| (y[v] - l * mass.diagonal()[v] * phi[v]).powi(2))
            .sum::<f64>()
            .sqrt();
        let norm = phi.iter().map(|x| x * x).sum::<f64>().sqrt();
        worst = worst.max(res / (b_norm * norm));
    }
    eprintln!("printed {printed:.2e}, recomputed {worst:.2e}");
    assert!(worst < 1e-13, "recomputed residual {worst:.2e}");
    // The printed figure is the residual of the pairs written (to its printed precision, and
    // the values' 17 digits).
    assert!(
        (worst - printed).abs() <= 0.1 * printed.max(1e-16),
        "printed {printed:.2e}, recomputed {worst:.2e}"
    );
}
