//! The ALBO stiffness against its defining properties and an independent FEM assembly.
#![allow(clippy::needless_range_loop)]

use std::f64::consts::{PI, TAU};

use asmw_mesh::{primitives, CurvatureFrames, CurvatureOptions, TriMesh, VertexAreas};
use std::sync::Arc;

use asmw_operator::{Albo, AlboAssembler, MassMatrix, OperatorError, Stiffness, StiffnessPattern};
use nalgebra::{DMatrix, Matrix3, Rotation3, Unit, Vector3};
use proptest::prelude::*;

fn dense(b: &Stiffness) -> DMatrix<f64> {
    let m = b.to_dense();
    DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
}

/// A valid mesh with its vertices moved by up to `amount` × mean edge length (deterministic).
fn perturbed(mesh: &TriMesh, amount: f64, seed: u64) -> TriMesh {
    let h = mesh.mean_edge_length();
    let mut s = seed.wrapping_add(0x9E3779B97F4A7C15);
    let mut next = move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    mesh.map_positions(|p| {
        [
            p[0] + amount * h * next(),
            p[1] + amount * h * next(),
            p[2] + amount * h * next(),
        ]
    })
    .unwrap()
}

fn shape(which: usize, seed: u64) -> TriMesh {
    let base = match which {
        0 => primitives::icosphere(2, 1.0).unwrap(),
        1 => primitives::torus(2.0, 0.7, 14, 8).unwrap(),
        _ => primitives::grid(9, 8, 1.0, 1.3).unwrap(),
    };
    perturbed(&base, 0.2, seed)
}

fn frames(mesh: &TriMesh) -> CurvatureFrames {
    CurvatureFrames::compute(mesh, &CurvatureOptions::default())
}

fn stiffness(mesh: &TriMesh, fr: &CurvatureFrames, alpha: f64, theta: f64) -> Stiffness {
    AlboAssembler::new(mesh, fr)
        .unwrap()
        .stiffness(&Albo::new(alpha, theta).unwrap())
}

/// Independent construction: linear FEM `∫ <T ∇φ_i, ∇φ_j>` with `T = J H_θ Jᵀ`, `J` the 90°
/// rotation about n, and `H_θ = R_θ U D_α Uᵀ R_θᵀ` built from full matrices.
fn fem_assembly(mesh: &TriMesh, fr: &CurvatureFrames, alpha: f64, theta: f64) -> DMatrix<f64> {
    let n = mesh.vertex_count();
    let mut k = DMatrix::zeros(n, n);
    for f in 0..mesh.face_count() {
        let t = mesh.triangles()[f];
        let p = mesh.face_points(f);
        let nrm = fr.normal[f];
        let u = Matrix3::from_columns(&[fr.max_direction[f], fr.min_direction[f], nrm]);
        let d = Matrix3::from_diagonal(&Vector3::new(1.0 / (1.0 + alpha), 1.0, 1.0));
        let r = Rotation3::from_axis_angle(&Unit::new_normalize(nrm), theta).into_inner();
        let h = r * u * d * u.transpose() * r.transpose();
        let j = nrm.cross_matrix();
        let tensor = j * h * j.transpose();
        let area = 0.5 * (p[1] - p[0]).cross(&(p[2] - p[0])).norm();
        let grad: Vec<Vector3<f64>> = (0..3)
            .map(|c| nrm.cross(&(p[(c + 2) % 3] - p[(c + 1) % 3])) / (2.0 * area))
            .collect();
        for a in 0..3 {
            for b in 0..3 {
                k[(t[a] as usize, t[b] as usize)] += area * grad[a].dot(&(tensor * grad[b]));
            }
        }
    }
    k
}

/// The cotangent Laplacian from the mesh's corner cotangents.
fn cotangent_laplacian(mesh: &TriMesh) -> DMatrix<f64> {
    let n = mesh.vertex_count();
    let mut l = DMatrix::zeros(n, n);
    for (t, cot) in mesh.triangles().iter().zip(mesh.corner_cotangents()) {
        for k in 0..3 {
            let (i, j) = (t[(k + 1) % 3] as usize, t[(k + 2) % 3] as usize);
            l[(i, j)] -= 0.5 * cot[k];
            l[(j, i)] -= 0.5 * cot[k];
            l[(i, i)] += 0.5 * cot[k];
            l[(j, j)] += 0.5 * cot[k];
        }
    }
    l
}

fn max_abs(m: &DMatrix<f64>) -> f64 {
    m.iter().fold(0.0, |a, &b| a.max(b.abs()))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn symmetric_zero_row_sums_and_psd(which in 0usize..3, seed in any::<u64>(), alpha in 0.0f64..100.0, theta in 0.0f64..TAU) {
        let mesh = shape(which, seed);
        let fr = frames(&mesh);
        let b = dense(&stiffness(&mesh, &fr, alpha, theta));
        let scale = max_abs(&b);
        prop_assert!(max_abs(&(&b - b.transpose())) <= 1e-12 * scale);
        for i in 0..b.nrows() {
            prop_assert!(b.row(i).sum().abs() <= 1e-12 * scale, "row {} sums to {}", i, b.row(i).sum());
        }
        let smallest = b.clone().symmetric_eigen().eigenvalues.min();
        prop_assert!(smallest >= -1e-10 * b.norm(), "smallest eigenvalue {}", smallest);
    }

    #[test]
    fn equals_independent_fem_assembly(which in 0usize..3, seed in any::<u64>(), alpha in 0.0f64..100.0, theta in 0.0f64..TAU) {
        let mesh = shape(which, seed);
        let fr = frames(&mesh);
        let b = dense(&stiffness(&mesh, &fr, alpha, theta));
        let k = fem_assembly(&mesh, &fr, alpha, theta);
        prop_assert!(max_abs(&(&b - &k)) <= 1e-10 * max_abs(&k), "differ by {}", max_abs(&(&b - &k)));
    }

    #[test]
    fn alpha_zero_is_the_cotangent_laplacian(which in 0usize..3, seed in any::<u64>(), theta in 0.0f64..TAU) {
        let mesh = shape(which, seed);
        let fr = frames(&mesh);
        let b = dense(&stiffness(&mesh, &fr, 0.0, theta));
        let l = cotangent_laplacian(&mesh);
        prop_assert!(max_abs(&(&b - &l)) <= 1e-12 * max_abs(&l));
    }

    #[test]
    fn theta_plus_pi_is_the_same_operator(which in 0usize..3, seed in any::<u64>(), alpha in 0.0f64..100.0, theta in 0.0f64..PI) {
        let mesh = shape(which, seed);
        let fr = frames(&mesh);
        let asm = AlboAssembler::new(&mesh, &fr).unwrap();
        let a = asm.stiffness(&Albo::new(alpha, theta).unwrap());
        let b = asm.stiffness(&Albo::new(alpha, theta + PI).unwrap());
        let scale = a.max_abs();
        for (x, y) in a.values().iter().zip(b.values()) {
            // θ + π is itself rounded, so equality holds to rounding of the angle.
            prop_assert!((x - y).abs() <= 1e-14 * scale);
        }
    }

    #[test]
    fn rigid_motion_keeps_b_and_scaling_scales_a(
        which in 0usize..3, seed in any::<u64>(), alpha in 0.0f64..100.0, theta in 0.0f64..TAU,
        axis in prop::array::uniform3(-1.0f64..1.0), angle in 0.0f64..TAU, shift in prop::array::uniform3(-5.0f64..5.0),
        s in 0.1f64..10.0,
    ) {
        prop_assume!(Vector3::from(axis).norm() > 0.1);
        let mesh = shape(which, seed);
        let fr = frames(&mesh);
        let rot = Rotation3::from_axis_angle(&Unit::new_normalize(Vector3::from(axis)), angle);
        let moved = mesh.map_positions(|p| {
            let q = s * (rot * Vector3::from(p)) + Vector3::from(shift);
            [q.x, q.y, q.z]
        }).unwrap();
        // The frames move with the mesh (their own invariance is tested in asmw-mesh).
        let moved_frames = CurvatureFrames {
            max_direction: fr.max_direction.iter().map(|v| rot * v).collect(),
            min_direction: fr.min_direction.iter().map(|v| rot * v).collect(),
            normal: fr.normal.iter().map(|v| rot * v).collect(),
            fallback: fr.fallback.clone(),
        };
        let b0 = stiffness(&mesh, &fr, alpha, theta);
        let b1 = stiffness(&moved, &moved_frames, alpha, theta);
        let scale = b0.max_abs();
        for (x, y) in b0.values().iter().zip(b1.values()) {
            prop_assert!((x - y).abs() <= 1e-10 * scale);
        }
        let a0 = MassMatrix::new(&mesh, VertexAreas::MixedVoronoi);
        let a1 = MassMatrix::new(&moved, VertexAreas::MixedVoronoi);
        for (x, y) in a0.diagonal().iter().zip(a1.diagonal()) {
            prop_assert!((y - s * s * x).abs() <= 1e-10 * s * s * x);
        }
    }
}

#[test]
fn flat_grid_directional_conductivities() {
    // Frames along the grid axes: V_M = x, V_m = y. With θ = 0 and α = 10, H damps x by 1/11,
    // and the edge form's T = J H Jᵀ damps y: B applied to x² gives −2·a_i, to y² −2/11·a_i.
    let (nx, ny) = (20, 16);
    let mesh = primitives::grid(nx, ny, 2.0, 1.6).unwrap();
    let nf = mesh.face_count();
    let fr = CurvatureFrames {
        max_direction: vec![Vector3::x(); nf],
        min_direction: vec![Vector3::y(); nf],
        normal: vec![Vector3::z(); nf],
        fallback: vec![false; nf],
    };
    let alpha = 10.0;
    let mass = MassMatrix::new(&mesh, VertexAreas::MixedVoronoi);
    let interior = |v: usize| {
        let (i, j) = (v % (nx + 1), v / (nx + 1));
        i > 0 && i < nx && j > 0 && j < ny
    };
    for (theta, kx, ky) in [
        (0.0, 1.0, 1.0 / (1.0 + alpha)),
        (PI / 2.0, 1.0 / (1.0 + alpha), 1.0),
    ] {
        let b = stiffness(&mesh, &fr, alpha, theta);
        for (coord, k) in [(0usize, kx), (1, ky)] {
            let f: Vec<f64> = mesh
                .positions()
                .iter()
                .map(|p| p[coord] * p[coord])
                .collect();
            let mut y = vec![0.0; f.len()];
            b.apply(&f, &mut y);
            for v in (0..f.len()).filter(|&v| interior(v)) {
                let got = y[v] / mass.diagonal()[v];
                assert!(
                    (got + 2.0 * k).abs() < 1e-9,
                    "θ={theta} axis {coord} vertex {v}: {got} vs {}",
                    -2.0 * k
                );
            }
        }
    }
}

#[test]
fn alpha_zero_ignores_theta_and_frames() {
    let mesh = shape(1, 7);
    let fr = frames(&mesh);
    let a = stiffness(&mesh, &fr, 0.0, 0.0);
    let nf = mesh.face_count();
    let other = CurvatureFrames {
        max_direction: fr.min_direction.clone(),
        min_direction: fr.max_direction.iter().map(|v| -v).collect(),
        normal: fr.normal.clone(),
        fallback: vec![false; nf],
    };
    let b = stiffness(&mesh, &other, 0.0, 1.234);
    for (x, y) in a.values().iter().zip(b.values()) {
        assert!((x - y).abs() <= 1e-13 * a.max_abs());
    }
}

#[test]
fn refill_matches_fresh_assembly_and_checks_the_pattern() {
    let mesh = shape(0, 3);
    let fr = frames(&mesh);
    let asm = AlboAssembler::new(&mesh, &fr).unwrap();
    let mut b = asm.stiffness(&Albo::new(5.0, 0.3).unwrap());
    asm.refill(&Albo::new(20.0, 2.0).unwrap(), &mut b).unwrap();
    let fresh = asm.stiffness(&Albo::new(20.0, 2.0).unwrap());
    assert_eq!(b.values(), fresh.values());
    let other = AlboAssembler::new(&mesh, &fr).unwrap();
    assert_eq!(
        other.refill(&Albo::isotropic(), &mut b),
        Err(OperatorError::PatternMismatch)
    );
    assert!(matches!(
        Albo::new(f64::NAN, 0.0),
        Err(OperatorError::InvalidAlpha(_))
    ));
    assert!(matches!(
        Albo::new(1.0, f64::INFINITY),
        Err(OperatorError::InvalidTheta(_))
    ));
    let wrong = CurvatureFrames {
        max_direction: vec![],
        min_direction: vec![],
        normal: vec![],
        fallback: vec![],
    };
    assert!(matches!(
        AlboAssembler::new(&mesh, &wrong),
        Err(OperatorError::FramesMismatch { .. })
    ));
}

#[test]
fn needle_triangles_stay_finite_and_psd() {
    // A grid whose middle row is squashed to a height of 1e-10: needles with 2A/ℓ² ≈ 1e-10,
    // below the 1e-8 floor.
    let mesh = primitives::grid(6, 4, 1.0, 1.0).unwrap();
    let squashed = mesh
        .map_positions(|p| {
            let y = if (p[1] - 0.5).abs() < 1e-9 {
                0.25 + 1e-10
            } else {
                p[1]
            };
            [p[0], y, p[2]]
        })
        .unwrap();
    let fr = frames(&squashed);
    for alpha in [0.0, 10.0, 100.0] {
        let b = stiffness(&squashed, &fr, alpha, 0.7);
        assert!(b.values().iter().all(|v| v.is_finite()));
        // Weights are bounded by the floor: |b_ij| ≲ 1/(4·1e-8) · (ℓ_max² / ℓ_max²).
        assert!(b.max_abs() < 1e9, "max weight {}", b.max_abs());
        let d = dense(&b);
        let smallest = d.clone().symmetric_eigen().eigenvalues.min();
        assert!(smallest >= -1e-10 * d.norm());
        for i in 0..d.nrows() {
            assert!(d.row(i).sum().abs() <= 1e-12 * max_abs(&d));
        }
    }
    // Without the floor the needle weights are ~1e10: the floor is what bounds them.
    let raw = AlboAssembler::with_min_area_ratio(&squashed, &fr, 0.0)
        .unwrap()
        .stiffness(&Albo::isotropic());
    assert!(raw.max_abs() > 1e9);
}

#[test]
fn mass_matrix_rules_and_faer_form() {
    let mesh = primitives::icosphere(3, 2.0).unwrap();
    let v = MassMatrix::new(&mesh, VertexAreas::MixedVoronoi);
    let b = MassMatrix::new(&mesh, VertexAreas::Barycentric);
    assert!((v.total() - mesh.total_area()).abs() < 1e-10);
    assert!((b.total() - mesh.total_area()).abs() < 1e-10);
    let m = v.to_faer();
    assert_eq!(m.compute_nnz(), mesh.vertex_count());
    let fr = frames(&mesh);
    let s = stiffness(&mesh, &fr, 10.0, 0.0);
    assert_eq!(
        s.as_faer().compute_nnz(),
        mesh.vertex_count() + 2 * mesh.edge_count()
    );
    // `get` against the independent FEM assembly, every entry (zeros outside the pattern
    // included), and zero outside the matrix.
    let reference = fem_assembly(&mesh, &fr, 10.0, 0.0);
    let n = mesh.vertex_count();
    let scale = reference.amax();
    for j in 0..n {
        for i in 0..n {
            let (got, want) = (s.get(i, j), reference[(i, j)]);
            assert!(
                (got - want).abs() <= 1e-10 * scale,
                "get({i}, {j}) = {got}, FEM {want}"
            );
        }
    }
    assert_eq!((s.get(n, 0), s.get(0, n)), (0.0, 0.0));
}

#[test]
fn a_given_pattern_is_checked_against_the_mesh_and_gives_the_same_operator() {
    let mesh = shape(0, 5);
    let fr = frames(&mesh);
    let albo = Albo::new(8.0, 0.7).unwrap();
    let pattern = Arc::new(StiffnessPattern::new(&mesh));
    let given = AlboAssembler::with_pattern(&mesh, &fr, Arc::clone(&pattern)).unwrap();
    assert!(Arc::ptr_eq(given.pattern(), &pattern));
    let built = AlboAssembler::new(&mesh, &fr).unwrap();
    assert_eq!(
        given.stiffness(&albo).values(),
        built.stiffness(&albo).values()
    );

    // The same sphere with its vertices renumbered: the same counts of everything, so only the
    // slot-by-slot check can tell that the pattern is not this mesh's.
    let n = mesh.vertex_count();
    let renumber = |v: u32| ((v as usize * 7 + 3) % n) as u32;
    assert!(n % 7 != 0, "7 must be invertible mod n for a permutation");
    let mut positions = vec![[0.0; 3]; n];
    for (v, p) in mesh.positions().iter().enumerate() {
        positions[renumber(v as u32) as usize] = *p;
    }
    let triangles = mesh.triangles().iter().map(|t| t.map(renumber)).collect();
    let renumbered = TriMesh::new(positions, triangles).unwrap();
    assert_eq!(renumbered.edge_count(), mesh.edge_count());
    let fr2 = frames(&renumbered);
    assert_eq!(
        pattern.check(&renumbered),
        Err(OperatorError::PatternMismatch)
    );
    assert!(matches!(
        AlboAssembler::with_pattern(&renumbered, &fr2, Arc::clone(&pattern)),
        Err(OperatorError::PatternMismatch)
    ));
    assert_eq!(
        StiffnessPattern::new(&renumbered).check(&renumbered),
        Ok(())
    );

    // Another mesh altogether.
    let torus = shape(1, 5);
    assert_eq!(pattern.check(&torus), Err(OperatorError::PatternMismatch));
}
