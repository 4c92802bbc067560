//! Descriptors: invariances, symmetry disambiguation, distinct-operator bookkeeping.
#![allow(clippy::needless_range_loop)]

use std::collections::HashMap;

mod common;

use asmw_descriptor::{describe, AngleRange, Descriptor, DescriptorConfig, DescriptorKind};
use asmw_mesh::{primitives, TriMesh, VertexAreas};
use nalgebra::{Rotation3, Unit, Vector3};

fn cfg(kind: DescriptorKind) -> DescriptorConfig {
    DescriptorConfig {
        k: 60,
        ..DescriptorConfig::new(kind)
    }
}

fn row(d: &Descriptor, i: usize) -> Vec<f64> {
    (0..d.values.ncols()).map(|c| d.values[(i, c)]).collect()
}

fn dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

fn generic_shape() -> TriMesh {
    common::generic_shape(4)
}

#[test]
fn dimensions_labels_and_column_scaling() {
    let mesh = generic_shape();
    let a = primitives::icosphere(1, 1.0).unwrap();
    let _ = a;
    for kind in DescriptorKind::ALL {
        let d = describe(&mesh, &cfg(kind)).unwrap();
        assert_eq!(
            (d.values.nrows(), d.values.ncols()),
            (mesh.vertex_count(), 48),
            "{kind:?}"
        );
        assert_eq!(d.columns.len(), 48);
        // The labels name every column, once each, in the documented layout.
        let distinct: std::collections::BTreeSet<&String> = d.columns.iter().collect();
        assert_eq!(distinct.len(), 48, "{kind:?}: {:?}", d.columns);
        let expected: Vec<String> = match kind {
            // 8 angles θ_l = lπ/8 × (scaling function, 5 wavelets), α = 10.
            DescriptorKind::Asmwd => (0..48)
                .map(|c| {
                    let theta = (c / 6) as f64 * std::f64::consts::PI / 8.0;
                    let what = match c % 6 {
                        0 => "S".to_string(),
                        j => format!("W{j}"),
                    };
                    format!("a10_t{theta:.4}_{what}")
                })
                .collect(),
            DescriptorKind::Ahks => (0..48)
                .map(|c| {
                    let theta = (c / 6) as f64 * std::f64::consts::PI / 8.0;
                    format!("AHKS_t{theta:.4}_{}", c % 6)
                })
                .collect(),
            DescriptorKind::Hks => (0..48).map(|c| format!("HKS_{c}")).collect(),
            DescriptorKind::Wks => (0..48).map(|c| format!("WKS_{c}")).collect(),
            DescriptorKind::Sgws => (0..48)
                .map(|c| match c {
                    0 => "SGWS_S".to_string(),
                    c => format!("SGWS_W{c}"),
                })
                .collect(),
            // 8 functions × 6 windows log-spaced in [0.001, 0.1], functions outer.
            DescriptorKind::Wft => {
                let f = [
                    "geovec1", "geovec3", "geovec4", "geovec5", "geovec6", "const", "fiedler", "si",
                ];
                (0..48)
                    .map(|c| {
                        let tau = 0.001 * 100f64.powf((c % 6) as f64 / 5.0);
                        format!("WFT_{}_tau{tau:.3e}", f[c / 6])
                    })
                    .collect()
            }
            // α ∈ {100, 300} × θ ∈ {0, π/4, π/2, 3π/4} × 3 functions × τ ∈ {0.002, 0.05}.
            DescriptorKind::Awft => (0..48)
                .map(|c| {
                    let alpha = [100, 300][c / 24];
                    let theta = ((c / 6) % 4) as f64 * std::f64::consts::FRAC_PI_4;
                    let f = ["geovec3", "si", "fiedler"][(c / 2) % 3];
                    let tau = [0.002f64, 0.05][c % 2];
                    format!("AWFT_a{alpha}_t{theta:.4}_{f}_tau{tau:.3e}")
                })
                .collect(),
            DescriptorKind::Dep => (0..48)
                .map(|c| format!("DEP_d{:.4}", 0.04 + 0.96 * c as f64 / 47.0))
                .collect(),
        };
        assert_eq!(d.columns, expected, "{kind:?}");
        assert!(d.values.col_iter().all(|c| c.iter().all(|x| x.is_finite())));
        // Unit area-weighted RMS per column.
        let mass = mesh.vertex_areas(VertexAreas::MixedVoronoi);
        let total: f64 = mass.iter().sum();
        for c in 0..48 {
            let rms = ((0..mesh.vertex_count())
                .map(|i| mass[i] * d.values[(i, c)].powi(2))
                .sum::<f64>()
                / total)
                .sqrt();
            assert!((rms - 1.0).abs() < 1e-12, "{kind:?} column {c}: {rms}");
        }
        let expected_ops = match kind {
            DescriptorKind::Asmwd | DescriptorKind::Ahks => 8,
            // The isotropic basis for the input functions and 2 α × 4 angles.
            DescriptorKind::Awft => 9,
            _ => 1,
        };
        assert_eq!(d.operators_solved, expected_ops, "{kind:?}");
    }
}

#[test]
fn full_angle_range_solves_four_operators_and_repeats_blocks() {
    let mesh = generic_shape();
    let d = describe(
        &mesh,
        &DescriptorConfig {
            angle_range: AngleRange::Full,
            ..cfg(DescriptorKind::Asmwd)
        },
    )
    .unwrap();
    assert_eq!(d.operators_solved, 4);
    assert_eq!(d.values.ncols(), 48);
    for l in 0..4 {
        for c in 0..6 {
            for i in (0..mesh.vertex_count()).step_by(97) {
                assert_eq!(d.values[(i, 6 * l + c)], d.values[(i, 6 * (l + 4) + c)]);
            }
        }
    }
    // The half range's angle π/4 (block 2) is the full range's block 1 (2π/8 = π/4).
    let half = describe(&mesh, &cfg(DescriptorKind::Asmwd)).unwrap();
    for i in (0..mesh.vertex_count()).step_by(97) {
        for c in 0..6 {
            let (a, b) = (half.values[(i, 12 + c)], d.values[(i, 6 + c)]);
            assert!(
                (a - b).abs() <= 1e-6 * a.abs().max(1e-3),
                "vertex {i}: {a} vs {b}"
            );
        }
    }
}

#[test]
fn rigid_motion_and_uniform_scaling_leave_descriptors_unchanged() {
    let mesh = generic_shape();
    let rot = Rotation3::from_axis_angle(&Unit::new_normalize(Vector3::new(0.3, -1.0, 0.5)), 1.1);
    let moved = mesh
        .map_positions(|p| {
            let q = 2.5 * (rot * Vector3::from(p)) + Vector3::new(4.0, -1.0, 2.0);
            [q.x, q.y, q.z]
        })
        .unwrap();
    for kind in DescriptorKind::ALL {
        let a = describe(&mesh, &cfg(kind)).unwrap();
        let b = describe(&moved, &cfg(kind)).unwrap();
        let mut worst: f64 = 0.0;
        for i in 0..mesh.vertex_count() {
            worst = worst
                .max(dist(&row(&a, i), &row(&b, i)) / dist(&row(&a, i), &vec![0.0; 48]).max(1e-12));
        }
        assert!(worst < 1e-5, "{kind:?}: relative change {worst}");
    }
}

/// A mirror-symmetric (x → −x) shape with no other symmetry, and the mirror map of its vertices.
fn symmetric_shape(bend: f64) -> (TriMesh, Vec<usize>) {
    let base = primitives::icosphere(4, 1.0).unwrap();
    let mesh = base
        .map_positions(|p| {
            let (x, y, z) = (p[0], p[1], p[2]);
            [
                x * (1.0 + 0.3 * y),
                1.6 * y + 0.3 * z * z,
                0.9 * z + 0.25 * y * y + 0.2 * x * x + bend * y * y * y,
            ]
        })
        .unwrap();
    let key = |p: [f64; 3]| p.map(|c| (c + 0.0).to_bits());
    let index: HashMap<[u64; 3], usize> = base
        .positions()
        .iter()
        .enumerate()
        .map(|(i, &p)| (key(p), i))
        .collect();
    let mirror = base
        .positions()
        .iter()
        .map(|&p| index[&key([-p[0], p[1], p[2]])])
        .collect();
    (mesh, mirror)
}

#[test]
fn anisotropy_tells_left_from_right() {
    let (a, mirror) = symmetric_shape(0.0);
    let (posed, _) = symmetric_shape(0.15);
    let kinds = [DescriptorKind::Hks, DescriptorKind::Asmwd];
    let da: Vec<Descriptor> = kinds
        .iter()
        .map(|&k| describe(&a, &cfg(k)).unwrap())
        .collect();
    let db: Vec<Descriptor> = kinds
        .iter()
        .map(|&k| describe(&posed, &cfg(k)).unwrap())
        .collect();
    let off_plane: Vec<usize> = (0..a.vertex_count())
        .filter(|&v| a.positions()[v][0].abs() > 0.3)
        .collect();
    assert!(off_plane.len() > 500);
    // On one shape: HKS coincides at mirror vertices, ASMWD differs clearly.
    let rel = |d: &Descriptor, v: usize, w: usize| {
        dist(&row(d, v), &row(d, w)) / dist(&row(d, v), &vec![0.0; 48])
    };
    let hks_mirror = off_plane
        .iter()
        .map(|&v| rel(&da[0], v, mirror[v]))
        .fold(0.0, f64::max);
    let asmwd_mirror = off_plane
        .iter()
        .map(|&v| rel(&da[1], v, mirror[v]))
        .sum::<f64>()
        / off_plane.len() as f64;
    assert!(
        hks_mirror < 1e-6,
        "HKS differs at mirror vertices: {hks_mirror}"
    );
    assert!(
        asmwd_mirror > 0.05,
        "ASMWD barely differs at mirror vertices: {asmwd_mirror}"
    );
    // Against a posed copy: ASMWD is nearer the true counterpart than the mirror vertex.
    let nearer = |d: &(Descriptor, Descriptor)| {
        off_plane
            .iter()
            .filter(|&&v| {
                dist(&row(&d.0, v), &row(&d.1, v)) < dist(&row(&d.0, v), &row(&d.1, mirror[v]))
            })
            .count() as f64
            / off_plane.len() as f64
    };
    let asmwd = nearer(&(da[1].clone(), db[1].clone()));
    let hks = nearer(&(da[0].clone(), db[0].clone()));
    eprintln!("mirror: HKS max rel diff {hks_mirror:.1e}, ASMWD mean rel diff {asmwd_mirror:.3}; nearer counterpart than mirror: ASMWD {asmwd:.3}, HKS {hks:.3}");
    assert!(
        asmwd > 0.9,
        "ASMWD nearer its counterpart for only {asmwd} of the vertices"
    );
}

#[test]
fn describe_all_shares_operators_and_agrees_with_describe() {
    let mesh = generic_shape();
    let kinds = [
        DescriptorKind::Asmwd,
        DescriptorKind::Ahks,
        DescriptorKind::Hks,
        DescriptorKind::Sgws,
    ];
    let cfgs: Vec<DescriptorConfig> = kinds.iter().map(|&k| cfg(k)).collect();
    let all = asmw_descriptor::describe_all(&mesh, &cfgs).unwrap();
    // The eigensolver time is split among the descriptors without loss; ASMWD and AHKS share
    // their ALBO operators, HKS and SGWS the isotropic one.
    let total = all[0].timings.eigensolver.as_secs_f64();
    let shares: Vec<f64> = all
        .iter()
        .map(|d| d.timings.eigensolver_share.as_secs_f64())
        .collect();
    assert!(
        (shares.iter().sum::<f64>() - total).abs() <= 1e-6 * total + 1e-9,
        "{shares:?} vs {total}"
    );
    assert!((shares[0] - shares[1]).abs() <= 1e-6 * total + 1e-9);
    assert!((shares[2] - shares[3]).abs() <= 1e-6 * total + 1e-9);
    for (d, c) in all.iter().zip(&cfgs) {
        let one = describe(&mesh, c).unwrap();
        assert_eq!(d.columns, one.columns);
        for i in (0..mesh.vertex_count()).step_by(53) {
            assert!(dist(&row(d, i), &row(&one, i)) <= 1e-8 * dist(&row(&one, i), &vec![0.0; 48]));
        }
    }
    let mut bad = cfgs.clone();
    bad[1].k = 50;
    assert!(asmw_descriptor::describe_all(&mesh, &bad).is_err());
}

#[test]
fn isotropic_wavelet_on_a_sphere_is_rotationally_symmetric_about_its_centre() {
    use asmw_wavelet::{Asmwt, MexicanHat, ScaleSet, Spectrum};
    // Latitude–longitude sphere: rotations by 2π/40 about z map the mesh to itself, so a
    // wavelet centred at the pole must take one value per ring.
    let (rings, segments) = (24, 40);
    let mesh = primitives::uv_sphere(rings, segments, 1.0).unwrap();
    let mut c = cfg(DescriptorKind::Asmwd);
    c.k = 61;
    let s = &asmw_descriptor::albo_spectra(&mesh, &[(0.0, 0.0)], &c).unwrap()[0];
    // Keep whole eigenspaces: cut at the last gap.
    let v = s.values();
    let k = (1..v.len())
        .rev()
        .find(|&i| v[i] - v[i - 1] > 1e-6 * v[i])
        .unwrap();
    assert!(k > 30, "{k}");
    let phi = s.vectors();
    let sub = Spectrum::new(
        v[..k].to_vec(),
        faer::Mat::from_fn(phi.nrows(), k, |i, j| phi[(i, j)]),
        s.mass().to_vec(),
    )
    .unwrap();
    let t = Asmwt::new(&sub, MexicanHat, &ScaleSet::default()).unwrap();
    for scale in [None, Some(0), Some(2), Some(4)] {
        let w = t.wavelet_at(scale, 0).unwrap();
        let max = w.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        for r in 0..rings - 1 {
            let ring: Vec<f64> = (0..segments).map(|j| w[1 + r * segments + j]).collect();
            let spread = ring.iter().fold(f64::NEG_INFINITY, |a, &x| a.max(x))
                - ring.iter().fold(f64::INFINITY, |a, &x| a.min(x));
            assert!(
                spread <= 1e-6 * max,
                "scale {scale:?} ring {r}: spread {spread} of {max}"
            );
        }
        // And it is centred: largest in magnitude at the pole's ring side, not the antipode.
        assert!(w[0].abs() > w[mesh.vertex_count() - 1].abs());
    }
}

/// Every descriptor of the mirror image of a shape without symmetries is the shape's own with
/// its columns permuted by `mirror_columns` (the angle blocks l and L − l swapped), for both
/// angle ranges; the permutation is not the identity where the descriptor is anisotropic, and
/// there the unpermuted columns differ.
#[test]
fn a_reflection_permutes_the_descriptor_columns() {
    let mesh = common::generic_shape(3);
    let mirror = mesh.mirror_image().unwrap();
    let full = DescriptorConfig {
        angle_range: AngleRange::Full,
        angles: 6,
        ..cfg(DescriptorKind::Asmwd)
    };
    let two_alphas = DescriptorConfig {
        alphas: vec![3.0, 30.0],
        angles: 4,
        ..cfg(DescriptorKind::Asmwd)
    };
    let mut cfgs: Vec<DescriptorConfig> = DescriptorKind::ALL.into_iter().map(cfg).collect();
    cfgs.extend([full, two_alphas]);
    let a = asmw_descriptor::describe_all(&mesh, &cfgs).unwrap();
    let b = asmw_descriptor::describe_all(&mirror, &cfgs).unwrap();
    for ((c, a), b) in cfgs.iter().zip(&a).zip(&b) {
        let p = asmw_descriptor::mirror_columns(c);
        assert_eq!(p.len(), a.values.ncols(), "{:?}", c.kind);
        let (mut diff, mut plain, mut norm) = (0.0f64, 0.0f64, 0.0f64);
        for i in 0..a.values.nrows() {
            for (col, &m) in p.iter().enumerate() {
                diff += (b.values[(i, col)] - a.values[(i, m)]).powi(2);
                plain += (b.values[(i, col)] - a.values[(i, col)]).powi(2);
                norm += a.values[(i, col)].powi(2);
            }
        }
        let (diff, plain) = ((diff / norm).sqrt(), (plain / norm).sqrt());
        assert!(diff < 1e-6, "{:?}: mirror image off by {diff:e}", c.kind);
        let moved = p.iter().enumerate().any(|(i, &j)| i != j);
        let anisotropic = matches!(
            c.kind,
            DescriptorKind::Asmwd | DescriptorKind::Ahks | DescriptorKind::Awft
        );
        assert_eq!(moved, anisotropic, "{:?}", c.kind);
        if anisotropic {
            assert!(
                plain > 1e-3,
                "{:?}: unpermuted columns agree ({plain:e})",
                c.kind
            );
        }
    }
}
