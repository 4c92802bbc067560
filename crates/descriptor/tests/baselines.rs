//! WFT, AWFT and DEP (baselines-spec): closed forms, reductions, the dense reference of the
//! evolution process, invariances, and DEP's memory bound.
#![allow(clippy::needless_range_loop)]

mod common;

use asmw_descriptor::wft::windowed_fourier_power;
use asmw_descriptor::{
    describe, describe_all, AwftOptions, DepOptions, DepProcess, DescriptorConfig, DescriptorKind,
    InputFunction, WftOptions,
};
use asmw_mesh::{primitives, CurvatureFrames, CurvatureOptions, TriMesh, VertexAreas};
use asmw_operator::{Albo, AlboAssembler, MassMatrix};
use asmw_wavelet::Spectrum;
use faer::Mat;
use nalgebra::{DMatrix, DVector, Rotation3, Unit, Vector3};
use proptest::prelude::*;

use common::generic_shape as small_shape;

/// The whole spectrum (k = n) of the cotangent Laplacian with mixed Voronoi masses, by a dense
/// symmetric eigensolve of M^{-1/2} B M^{-1/2}: independent of the product's eigensolver.
fn dense_spectrum(mesh: &TriMesh) -> Spectrum {
    let frames = CurvatureFrames::compute(mesh, &CurvatureOptions::default());
    let b = AlboAssembler::new(mesh, &frames)
        .unwrap()
        .stiffness(&Albo::new(0.0, 0.0).unwrap())
        .to_dense();
    let m = MassMatrix::new(mesh, VertexAreas::MixedVoronoi)
        .diagonal()
        .to_vec();
    let n = m.len();
    let s = DMatrix::from_fn(n, n, |i, j| b[(i, j)] / (m[i] * m[j]).sqrt());
    let eig = s.symmetric_eigen();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let values: Vec<f64> = order.iter().map(|&l| eig.eigenvalues[l].max(0.0)).collect();
    let vectors = Mat::from_fn(n, n, |i, c| eig.eigenvectors[(i, order[c])] / m[i].sqrt());
    Spectrum::new(values, vectors, m).unwrap()
}

fn close(a: &Mat<f64>, b: &Mat<f64>, rel: f64) -> f64 {
    assert_eq!((a.nrows(), a.ncols()), (b.nrows(), b.ncols()));
    let mut worst = 0.0f64;
    for c in 0..a.ncols() {
        let scale = (0..a.nrows())
            .map(|i| b[(i, c)].abs())
            .fold(0.0, f64::max)
            .max(1e-300);
        for i in 0..a.nrows() {
            worst = worst.max((a[(i, c)] - b[(i, c)]).abs() / scale);
        }
    }
    assert!(worst <= rel, "relative difference {worst:.2e} > {rel:.0e}");
    worst
}

/// With a window of τ = 0 every ĝ_l is 1, and with the whole basis (k = n) the projection of
/// f·φ_j is f·φ_j itself, so S(x, j) = √A f(x) φ_j(x) / √(Σ_l φ_l(x)²), and Σ_l φ_l(x)² = 1/m_x
/// (Φ Φᵀ = M⁻¹). Hence d(x) = A m_x f(x)² Σ_j (λ_j² / Σ λ²) φ_j(x)².
#[test]
fn wft_with_a_vanishing_window_has_a_closed_form() {
    let mesh = primitives::icosphere(1, 1.0)
        .unwrap()
        .map_positions(|p| [1.3 * p[0] + 0.2 * p[1] * p[1], p[1], 0.8 * p[2]])
        .unwrap();
    let s = dense_spectrum(&mesh);
    let n = s.vertex_count();
    let m = s.mass();
    let area: f64 = m.iter().sum();
    let f: Vec<f64> = (0..n)
        .map(|i| 1.0 + mesh.positions()[i][0] - 0.5 * mesh.positions()[i][2].powi(2))
        .collect();
    let got = windowed_fourier_power(&s, std::slice::from_ref(&f), &[0.0], area);
    let lam = s.values();
    let total: f64 = lam.iter().map(|l| l * l).sum();
    let phi = s.vectors();
    let want = Mat::from_fn(n, 1, |x, _| {
        area * m[x]
            * f[x].powi(2)
            * (0..n)
                .map(|j| lam[j].powi(2) / total * phi[(x, j)].powi(2))
                .sum::<f64>()
    });
    close(&got, &want, 1e-10);
    // With k < n and f = 1, Q = I: d(x) = A Σ_j w_j φ_j(x)² / Σ_l φ_l(x)² over the first k.
    let k = 20;
    let part = Spectrum::new(
        lam[..k].to_vec(),
        Mat::from_fn(n, k, |i, c| phi[(i, c)]),
        m.to_vec(),
    )
    .unwrap();
    let total_k: f64 = lam[..k].iter().map(|l| l * l).sum();
    let got = windowed_fourier_power(&part, &[vec![1.0; n]], &[0.0], area);
    let want = Mat::from_fn(n, 1, |x, _| {
        let num: f64 = (0..k)
            .map(|j| lam[j].powi(2) / total_k * phi[(x, j)].powi(2))
            .sum();
        let den: f64 = (0..k).map(|l| phi[(x, l)].powi(2)).sum();
        area * num / den
    });
    close(&got, &want, 1e-10);
}

/// Q_f and the window built by hand for one vertex, one function and τ > 0, against the
/// library's O(n k²) form.
#[test]
fn wft_matches_its_definition_term_by_term() {
    let mesh = small_shape(2);
    let s = dense_spectrum(&mesh);
    let (n, k) = (s.vertex_count(), 30);
    let phi = s.vectors();
    let lam = &s.values()[..k];
    let m = s.mass();
    let area: f64 = m.iter().sum();
    let part = Spectrum::new(
        lam.to_vec(),
        Mat::from_fn(n, k, |i, c| phi[(i, c)]),
        m.to_vec(),
    )
    .unwrap();
    let f: Vec<f64> = (0..n).map(|i| mesh.positions()[i][1].sin()).collect();
    // A wide window, and one so narrow that most of its coefficients are below 1e-20 (which
    // the library leaves out of its sums; the definition below keeps every term).
    let narrow = 200.0 / (area * (lam[k - 1] - lam[0]));
    let reached = lam
        .iter()
        .filter(|&&l| (-narrow * area * (l - lam[0])).exp() >= 1e-20)
        .count();
    assert!(
        reached < k / 2,
        "the narrow window reaches {reached} of {k}"
    );
    for tau in [0.01, narrow] {
        check_wft_term_by_term(&part, &f, tau);
    }
}

/// One vertex's power at window `tau`, built term by term from Q_f and the window.
fn check_wft_term_by_term(part: &Spectrum, f: &[f64], tau: f64) {
    let (n, k) = (part.vertex_count(), part.len());
    let phi = part.vectors();
    let lam = part.values();
    let m = part.mass();
    let area: f64 = m.iter().sum();
    let got = windowed_fourier_power(part, &[f.to_vec()], &[tau], area);
    let total: f64 = lam.iter().map(|l| l * l).sum();
    for x in [0, n / 3, n - 1] {
        let g: Vec<f64> = lam
            .iter()
            .map(|l| (-tau * area * (l - lam[0]).abs()).exp())
            .collect();
        let norm = (0..k)
            .map(|l| (g[l] * phi[(x, l)]).powi(2))
            .sum::<f64>()
            .sqrt();
        let mut d = 0.0;
        for j in 0..k {
            let mut sxj = 0.0;
            for l in 0..k {
                let q: f64 = (0..n)
                    .map(|y| m[y] * f[y] * phi[(y, j)] * phi[(y, l)])
                    .sum();
                sxj += q * g[l] * phi[(x, l)] / norm;
            }
            d += lam[j].powi(2) / total * (area.sqrt() * sxj).powi(2);
        }
        assert!(
            (got[(x, 0)] - d).abs() <= 1e-10 * d.abs(),
            "τ = {tau}, vertex {x}: {} vs {d}",
            got[(x, 0)]
        );
    }
}

#[test]
fn awft_at_zero_anisotropy_is_wft() {
    let mesh = small_shape(3);
    let functions = vec![
        InputFunction::Geovec(3),
        InputFunction::ShapeIndex,
        InputFunction::Fiedler,
    ];
    let taus = vec![0.002, 0.05];
    let wft = DescriptorConfig {
        k: 40,
        wft: WftOptions {
            taus: taus.clone(),
            functions: functions.clone(),
        },
        ..DescriptorConfig::new(DescriptorKind::Wft)
    };
    let awft = DescriptorConfig {
        k: 40,
        awft: AwftOptions {
            taus,
            functions,
            alphas: vec![0.0],
            angles: 2,
            ..AwftOptions::default()
        },
        ..DescriptorConfig::new(DescriptorKind::Awft)
    };
    let all = describe_all(&mesh, &[wft, awft]).unwrap();
    let (w, a) = (&all[0].values, &all[1].values);
    assert_eq!((w.ncols(), a.ncols()), (6, 12));
    // θ = 0 and θ = π/2 at α = 0 are both the cotangent Laplacian (the second solved anew).
    for block in 0..2 {
        let part = Mat::from_fn(a.nrows(), 6, |i, c| a[(i, 6 * block + c)]);
        close(&part, w, 1e-6);
    }
}

/// The dense reference: W_q, P = W Ω, ρ(P) from a dense symmetric eigensolve, u = (I − rP)⁻¹ 1
/// by LU, on a small mesh; and the descriptor, u normalised.
#[test]
fn dep_matches_the_dense_process() {
    let mesh = small_shape(2);
    let s = dense_spectrum(&mesh);
    let n = s.vertex_count();
    // 20 scales: SIMD groups of scales and a narrower tail.
    let opts = DepOptions {
        deltas: (0..20).map(|q| 0.04 + 0.96 * q as f64 / 19.0).collect(),
        ..DepOptions::default()
    };
    let process = DepProcess::new(&s, &opts).unwrap();
    // D from its definition (unit area, all l ≥ 2), min–max normalised.
    let area: f64 = s.mass().iter().sum();
    let e = |i: usize| -> Vec<f64> {
        (1..n)
            .map(|l| s.vectors()[(i, l)] * area.sqrt() / (s.values()[l] * area))
            .collect()
    };
    let raw = DMatrix::from_fn(n, n, |i, j| {
        let (a, b) = (e(i), e(j));
        a.iter()
            .zip(&b)
            .map(|(x, y)| (x - y).powi(2))
            .sum::<f64>()
            .sqrt()
    });
    let (lo, hi) = (raw.min(), raw.max());
    for (i, j) in [(0, 1), (3, n - 1), (n / 2, n / 3)] {
        let want = (raw[(i, j)] - lo) / (hi - lo);
        assert!((process.distance(i, j) - want).abs() < 1e-6, "D({i}, {j})");
    }
    let rho = process.perron_roots();
    let mut r = Vec::new();
    let sq: Vec<f64> = s.mass().iter().map(|m| m.sqrt()).collect();
    for (q, &delta) in opts.deltas.iter().enumerate() {
        let w = DMatrix::from_fn(n, n, |i, j| {
            let d = process.distance(i, j);
            if d <= delta {
                1.0 - d
            } else {
                0.0
            }
        });
        let sym = DMatrix::from_fn(n, n, |i, j| sq[i] * w[(i, j)] * sq[j]);
        let top = sym.symmetric_eigen().eigenvalues.max();
        assert!(
            (rho[q] - top).abs() <= 1e-10 * top,
            "δ {delta}: ρ {} vs {top}",
            rho[q]
        );
        r.push(opts.c / top);
    }
    let u = process.evolution(&r);
    let descriptor = process.descriptor(opts.c);
    for (q, &delta) in opts.deltas.iter().enumerate() {
        let p = DMatrix::from_fn(n, n, |i, j| {
            let d = process.distance(i, j);
            let w = if d <= delta { 1.0 - d } else { 0.0 };
            w * s.mass()[j]
        });
        let a = DMatrix::identity(n, n) - p * r[q];
        let want = a.lu().solve(&DVector::from_element(n, 1.0)).unwrap();
        for i in 0..n {
            assert!(
                (u[(i, q)] - want[i]).abs() <= 1e-10 * want[i].abs(),
                "δ {delta}, vertex {i}: {} vs {}",
                u[(i, q)],
                want[i]
            );
        }
        // The descriptor (Perron roots and u from one Krylov space per scale, confirmed by
        // the fixed point) against the dense u, min–max normalised.
        let (lo, hi) = (want.min(), want.max());
        for i in 0..n {
            let w = (want[i] - lo) / (hi - lo);
            assert!(
                (descriptor[(i, q)] - w).abs() <= 1e-8,
                "δ {delta}, vertex {i}: descriptor {} vs {w}",
                descriptor[(i, q)]
            );
        }
    }
}

#[test]
fn dep_refuses_a_mesh_above_its_memory_budget() {
    let mesh = small_shape(3);
    let cfg = DescriptorConfig {
        k: 30,
        dep: DepOptions {
            memory_budget: 4 * 500 * 500,
            ..DepOptions::default()
        },
        ..DescriptorConfig::new(DescriptorKind::Dep)
    };
    let err = describe(&mesh, &cfg).unwrap_err().to_string();
    assert!(
        err.contains(&format!("DEP on {} vertices", mesh.vertex_count()))
            && err.contains("at most 500 vertices")
            && err.contains("memory budget"),
        "{err}"
    );
    let mut bad = DescriptorConfig::new(DescriptorKind::Dep);
    bad.dep.c = 1.5;
    assert!(describe(&mesh, &bad)
        .unwrap_err()
        .to_string()
        .contains("(0, 1)"));
    let mut bad = DescriptorConfig::new(DescriptorKind::Wft);
    bad.wft.functions = vec![InputFunction::Geovec(0)];
    assert!(describe(&mesh, &bad).is_err());
}

/// Peak resident memory of a child describing a 2,562-vertex mesh with DEP: the distances take
/// 4 n² = 26 MB; the whole process must stay within that plus the eigenbasis and a fixed margin
/// (it would take 53 MB more if the distances were held as f64, and 5 × that as n × n × Q).
#[test]
fn dep_memory_stays_within_its_bound() {
    if std::env::var_os("ASMW_DEP_CHILD").is_some() {
        let mesh = small_shape(4);
        let cfg = DescriptorConfig {
            k: 60,
            threads: 1,
            ..DescriptorConfig::new(DescriptorKind::Dep)
        };
        let d = describe(&mesh, &cfg).unwrap();
        assert_eq!(d.values.ncols(), 48);
        let status = std::fs::read_to_string("/proc/self/status").unwrap();
        let hwm = status
            .lines()
            .find(|l| l.starts_with("VmHWM:"))
            .and_then(|l| l.split_whitespace().nth(1))
            .unwrap();
        println!("PEAK_KB {hwm} N {}", mesh.vertex_count());
        return;
    }
    if !std::path::Path::new("/proc/self/status").exists() {
        eprintln!("skipped: no /proc (peak memory is read from /proc/self/status)");
        return;
    }
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "dep_memory_stays_within_its_bound",
            "--exact",
            "--nocapture",
        ])
        .env("ASMW_DEP_CHILD", "1")
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let line = text
        .lines()
        .find(|l| l.starts_with("PEAK_KB"))
        .expect("child report");
    let parts: Vec<&str> = line.split_whitespace().collect();
    let (peak_kb, n): (f64, f64) = (parts[1].parse().unwrap(), parts[3].parse().unwrap());
    let distances_kb = 4.0 * n * n / 1024.0;
    // The eigenbasis, the embedding, the descriptor and the iteration vectors: O(n·(k + Q)).
    let vectors_kb = 8.0 * n * (60.0 + 8.0 * 48.0) / 1024.0;
    let bound_kb = distances_kb + vectors_kb + 40_000.0;
    eprintln!("DEP peak {peak_kb:.0} KB, bound {bound_kb:.0} KB (distances {distances_kb:.0} KB)");
    assert!(peak_kb <= bound_kb, "peak {peak_kb} KB > {bound_kb} KB");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3, ..ProptestConfig::default() })]

    /// WFT, AWFT and DEP do not change under rigid motions and uniform scaling.
    #[test]
    fn baselines_are_invariant_to_rigid_motion_and_scale(
        ax in -1.0f64..1.0, ay in -1.0f64..1.0, angle in 0.1f64..3.0,
        scale in 0.2f64..5.0, shift in -3.0f64..3.0,
    ) {
        let mesh = small_shape(3);
        let rot = Rotation3::from_axis_angle(&Unit::new_normalize(Vector3::new(ax, ay, 0.7)), angle);
        let moved = mesh
            .map_positions(|p| {
                let q = scale * (rot * Vector3::from(p)) + Vector3::new(shift, -shift, 1.0);
                [q.x, q.y, q.z]
            })
            .unwrap();
        let cfgs: Vec<DescriptorConfig> = [DescriptorKind::Wft, DescriptorKind::Awft, DescriptorKind::Dep]
            .iter()
            .map(|&k| DescriptorConfig { k: 40, ..DescriptorConfig::new(k) })
            .collect();
        let a = describe_all(&mesh, &cfgs).unwrap();
        let b = describe_all(&moved, &cfgs).unwrap();
        for (x, y) in a.iter().zip(&b) {
            prop_assert_eq!(x.values.ncols(), 48);
            prop_assert!(x.values.col_iter().all(|c| c.iter().all(|v| v.is_finite())));
            close(&y.values, &x.values, 1e-5);
        }
    }
}
