//! The transform against closed forms: reconstruction, delta coefficients, kernel and scale
//! values, and the (an)isotropy of wavelets on a sphere.
#![allow(clippy::needless_range_loop)]

use asmw_eigs::{solve, EigsConfig, Mass};
use asmw_mesh::{primitives, CurvatureFrames, CurvatureOptions, TriMesh, VertexAreas};
use asmw_operator::{Albo, AlboAssembler, MassMatrix};
use asmw_wavelet::{
    Asmwt, DeltaNormalisation, LambdaMax, MexicanHat, ScaleSet, Spectrum, WaveletKernel,
};
use nalgebra::Vector3;

fn spectrum(
    mesh: &TriMesh,
    frames: &CurvatureFrames,
    alpha: f64,
    theta: f64,
    k: usize,
) -> Spectrum {
    let b = AlboAssembler::new(mesh, frames)
        .unwrap()
        .stiffness(&Albo::new(alpha, theta).unwrap());
    let m = MassMatrix::new(mesh, VertexAreas::MixedVoronoi);
    let pairs = solve(
        b.as_faer(),
        Mass::Diagonal(m.diagonal()),
        &EigsConfig {
            k,
            ..Default::default()
        },
    )
    .unwrap();
    Spectrum::from_pairs(pairs, m.diagonal().to_vec()).unwrap()
}

fn sphere_spectrum(alpha: f64, k: usize) -> (TriMesh, Spectrum) {
    let mesh = primitives::icosphere(4, 1.0).unwrap();
    // A smooth direction field on the sphere: V_M along the parallels (n × z), which rotates
    // with the sphere about z; the poles fall back to x.
    let nf = mesh.face_count();
    let mut fr = CurvatureFrames::compute(&mesh, &CurvatureOptions::default());
    for f in 0..nf {
        let n = fr.normal[f];
        let mut d = n.cross(&Vector3::z());
        if d.norm() < 1e-3 {
            d = n.cross(&Vector3::x());
        }
        let d = d.normalize();
        fr.max_direction[f] = d;
        fr.min_direction[f] = n.cross(&d);
    }
    let s = spectrum(&mesh, &fr, alpha, 0.0, k);
    (mesh, s)
}

#[test]
fn kernel_and_scale_values_match_the_spec() {
    let k = MexicanHat;
    for x in [0.0, 0.5, 1.0, 3.0] {
        assert!((k.g(x) - x * (-x).exp()).abs() < 1e-15);
    }
    let lmin = 7.0;
    assert!((k.h(0.4 * lmin, lmin) - 1.2 * (-2.0f64).exp()).abs() < 1e-15);
    let spectrum = Spectrum::new(vec![0.0, 40.0], faer::Mat::identity(2, 2), vec![1.0; 2]).unwrap();
    let s = ScaleSet {
        count: 5,
        e_low: 20.0,
        lambda_max: LambdaMax::LargestComputed,
    }
    .resolve(&spectrum)
    .unwrap();
    assert_eq!(s.lambda_max, 40.0);
    assert_eq!(s.lambda_min, 2.0);
    assert!((s.t[0] - 1.0).abs() < 1e-15 && (s.t[4] - 1.0 / 40.0).abs() < 1e-15);
    let ratios: Vec<f64> = s.t.windows(2).map(|w| w[0] / w[1]).collect();
    assert!(
        ratios.iter().all(|r| (r - ratios[0]).abs() < 1e-12),
        "log-equispaced: {ratios:?}"
    );
    assert!(ScaleSet {
        count: 0,
        ..Default::default()
    }
    .resolve(&spectrum)
    .is_err());
    assert!(ScaleSet {
        e_low: -1.0,
        ..Default::default()
    }
    .resolve(&spectrum)
    .is_err());
}

#[test]
fn band_limited_signals_are_reconstructed() {
    let mesh = primitives::torus(2.0, 0.7, 40, 20).unwrap();
    let fr = CurvatureFrames::compute(&mesh, &CurvatureOptions::default());
    for (alpha, theta) in [(0.0, 0.0), (10.0, 0.7)] {
        let s = spectrum(&mesh, &fr, alpha, theta, 60);
        // A random combination of the eigenvectors.
        let mut state = 99u64;
        let c: Vec<f64> = (0..s.len())
            .map(|_| {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            })
            .collect();
        let f = s.synthesise(&c);
        for e_low in [20.0, 100.0] {
            let t = Asmwt::new(
                &s,
                MexicanHat,
                &ScaleSet {
                    e_low,
                    ..Default::default()
                },
            )
            .unwrap();
            let back = t.inverse(&t.forward(&f).unwrap()).unwrap();
            let err = f
                .iter()
                .zip(&back)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            let scale = f.iter().map(|a| a.abs()).fold(0.0, f64::max);
            assert!(
                err <= 1e-10 * scale,
                "alpha {alpha}, e_low {e_low}: error {err}"
            );
        }
    }
}

#[test]
fn delta_coefficients_equal_the_closed_form() {
    let (_, s) = sphere_spectrum(0.0, 36);
    let t = Asmwt::new(&s, MexicanHat, &ScaleSet::default()).unwrap();
    let paper = t.delta_diagonal(DeltaNormalisation::AreaWeighted);
    let intrinsic = t.delta_diagonal(DeltaNormalisation::Intrinsic);
    let n = s.vertex_count();
    for i in [0usize, 17, 400, n - 1] {
        let mut delta = vec![0.0; n];
        delta[i] = 1.0 / s.mass()[i]; // unit mass: <δ_i, f>_A = f(i)
        let c = t.forward(&delta).unwrap();
        assert!((c.scaling[i] - paper[(i, 0)]).abs() <= 1e-12 * paper[(i, 0)].abs());
        for j in 0..t.scale_count() {
            assert!(
                (c.wavelet[j][i] - paper[(i, j + 1)]).abs()
                    <= 1e-12 * paper[(i, j + 1)].abs().max(1e-300)
            );
            // Closed form, computed directly.
            let want: f64 = (0..s.len())
                .map(|k| {
                    MexicanHat.g(t.scales().t[j] * s.values()[k]) * s.vectors()[(i, k)].powi(2)
                })
                .sum();
            assert!((intrinsic[(i, j + 1)] - want).abs() <= 1e-12 * want.abs());
            assert!(
                (paper[(i, j + 1)] - s.mass()[i] * want).abs() <= 1e-12 * want.abs() * s.mass()[i]
            );
        }
    }
}

/// Spread of a wavelet centred at `m` within rings of equal angular distance from `m`,
/// relative to its overall spread.
fn ring_spread(mesh: &TriMesh, w: &[f64], m: usize) -> f64 {
    let c = Vector3::from(mesh.positions()[m]).normalize();
    let bins = 60;
    let mut sums = vec![(0.0, 0.0, 0usize); bins];
    for (v, &x) in w.iter().enumerate() {
        let p = Vector3::from(mesh.positions()[v]).normalize();
        let angle = p.dot(&c).clamp(-1.0, 1.0).acos();
        let b = ((angle / std::f64::consts::PI) * bins as f64).min(bins as f64 - 1.0) as usize;
        sums[b].0 += x;
        sums[b].1 += x * x;
        sums[b].2 += 1;
    }
    let within: f64 = sums
        .iter()
        .filter(|s| s.2 > 1)
        .map(|s| s.1 - s.0 * s.0 / s.2 as f64)
        .sum();
    let mean = w.iter().sum::<f64>() / w.len() as f64;
    let total: f64 = w.iter().map(|x| (x - mean).powi(2)).sum();
    (within / total).sqrt()
}

#[test]
fn sphere_wavelets_are_isotropic_only_for_alpha_zero() {
    let (mesh, iso) = sphere_spectrum(0.0, 100);
    let (_, aniso) = sphere_spectrum(10.0, 100);
    // A vertex on the equator (where the direction field is smooth).
    let m = (0..mesh.vertex_count())
        .min_by(|&a, &b| {
            mesh.positions()[a][2]
                .abs()
                .total_cmp(&mesh.positions()[b][2].abs())
        })
        .unwrap();
    let set = ScaleSet::default();
    let ti = Asmwt::new(&iso, MexicanHat, &set).unwrap();
    let ta = Asmwt::new(&aniso, MexicanHat, &set).unwrap();
    for j in [1usize, 2] {
        let si = ring_spread(&mesh, &ti.wavelet_at(Some(j), m).unwrap(), m);
        let sa = ring_spread(&mesh, &ta.wavelet_at(Some(j), m).unwrap(), m);
        assert!(
            si < 0.1,
            "isotropic wavelet at scale {j} varies within rings: {si}"
        );
        assert!(
            sa > 3.0 * si && sa > 0.15,
            "anisotropic wavelet at scale {j}: {sa} vs {si}"
        );
    }
}

#[test]
fn bad_inputs_are_errors() {
    assert!(Spectrum::new(vec![1.0, 0.0], faer::Mat::identity(2, 2), vec![1.0; 2]).is_err());
    assert!(Spectrum::new(vec![0.0, 1.0], faer::Mat::identity(2, 2), vec![1.0, 0.0]).is_err());
    assert!(Spectrum::new(vec![0.0], faer::Mat::identity(2, 2), vec![1.0; 2]).is_err());
    let s = Spectrum::new(vec![0.0, 1.0], faer::Mat::identity(2, 2), vec![1.0; 2]).unwrap();
    let t = Asmwt::new(&s, MexicanHat, &ScaleSet::default()).unwrap();
    assert!(t.forward(&[1.0]).is_err());
    assert!(t.wavelet_at(Some(9), 0).is_err());
    assert!(t.wavelet_at(None, 5).is_err());
}
