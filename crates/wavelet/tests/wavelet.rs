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

/// The scales sit where the kernel design puts them: the finest wavelet peaks (g's maximum at
/// x = 1) at λ_max, the coarsest at λ_min / 2, and the scaling function is 1.2/e at 0 and
/// negligible (e^{-39}) from λ_min on. One scale is the coarsest.
#[test]
fn kernel_values_at_the_ends_of_the_scale_range() {
    let spectrum = Spectrum::new(vec![0.0, 60.0], faer::Mat::identity(2, 2), vec![1.0; 2]).unwrap();
    let set = ScaleSet {
        count: 4,
        e_low: 30.0,
        lambda_max: LambdaMax::LargestComputed,
    };
    let s = set.resolve(&spectrum).unwrap();
    let g = |x: f64| MexicanHat.g(x);
    let (j, e) = (s.t.len() - 1, std::f64::consts::E);
    assert!((g(s.t[j] * s.lambda_max) - 1.0 / e).abs() < 1e-15);
    assert!((g(s.t[0] * 0.5 * s.lambda_min) - 1.0 / e).abs() < 1e-15);
    assert!((g(s.t[0] * s.lambda_min) - 2.0 / (e * e)).abs() < 1e-15);
    // g is largest at x = 1: the finest scale's kernel is below its peak on both sides.
    assert!(g(s.t[j] * 0.9 * s.lambda_max) < 1.0 / e && g(s.t[j] * 1.1 * s.lambda_max) < 1.0 / e);
    assert!((MexicanHat.h(0.0, s.lambda_min) - 1.2 / e).abs() < 1e-15);
    assert!(MexicanHat.h(s.lambda_min, s.lambda_min) < 1e-16);
    let one = ScaleSet { count: 1, ..set }.resolve(&spectrum).unwrap();
    assert_eq!(one.t, vec![2.0 / one.lambda_min]);
    // A fixed λ_max overrides the spectrum's.
    let fixed = ScaleSet {
        lambda_max: LambdaMax::Fixed(10.0),
        ..set
    }
    .resolve(&spectrum)
    .unwrap();
    assert_eq!(fixed.lambda_max, 10.0);
    assert!((fixed.t[j] - 0.1).abs() < 1e-15);
}

/// The transform is linear: W(a f + b g) = a W(f) + b W(g), scaling coefficients included,
/// and its inverse too.
#[test]
fn the_transform_is_linear() {
    let mesh = primitives::icosphere(2, 1.0).unwrap();
    let fr = CurvatureFrames::compute(&mesh, &CurvatureOptions::default());
    let s = spectrum(&mesh, &fr, 0.0, 0.0, 30);
    let t = Asmwt::new(&s, MexicanHat, &ScaleSet::default()).unwrap();
    let n = mesh.vertex_count();
    let f: Vec<f64> = mesh
        .positions()
        .iter()
        .map(|p| p[0] + p[1] * p[2])
        .collect();
    let g: Vec<f64> = mesh
        .positions()
        .iter()
        .map(|p| (3.0 * p[1]).sin())
        .collect();
    let (a, b) = (1.7, -0.6);
    let h: Vec<f64> = (0..n).map(|v| a * f[v] + b * g[v]).collect();
    let (cf, cg, ch) = (
        t.forward(&f).unwrap(),
        t.forward(&g).unwrap(),
        t.forward(&h).unwrap(),
    );
    let scale = ch
        .scaling
        .iter()
        .chain(ch.wavelet.iter().flatten())
        .map(|x| x.abs())
        .fold(0.0, f64::max);
    for v in 0..n {
        let d = (ch.scaling[v] - (a * cf.scaling[v] + b * cg.scaling[v])).abs();
        assert!(d < 1e-12 * scale, "vertex {v}: {d:e} of {scale:e}");
        for j in 0..ch.wavelet.len() {
            let want = a * cf.wavelet[j][v] + b * cg.wavelet[j][v];
            assert!(
                (ch.wavelet[j][v] - want).abs() < 1e-12 * scale,
                "scale {j} vertex {v}"
            );
        }
    }
    let (rf, rg, rh) = (
        t.inverse(&cf).unwrap(),
        t.inverse(&cg).unwrap(),
        t.inverse(&ch).unwrap(),
    );
    for v in 0..n {
        assert!((rh[v] - (a * rf[v] + b * rg[v])).abs() < 1e-10);
    }
}
