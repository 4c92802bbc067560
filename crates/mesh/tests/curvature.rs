//! Curvature frames against analytic principal directions.
#![allow(clippy::needless_range_loop)]

use asmw_mesh::{primitives, CurvatureFrames, CurvatureOptions, TriMesh};
use nalgebra::{Matrix3, Rotation3, Vector3};

/// Angle in degrees between the line of `a` and `b` projected onto the plane of `n`.
fn line_angle_deg(a: &Vector3<f64>, b: &Vector3<f64>, n: &Vector3<f64>) -> f64 {
    let bp = (b - n * n.dot(b)).normalize();
    a.dot(&bp).abs().min(1.0).acos().to_degrees()
}

fn centroid(mesh: &TriMesh, f: usize) -> Vector3<f64> {
    let p = mesh.face_points(f);
    (p[0] + p[1] + p[2]) / 3.0
}

/// Mean angular error over the faces `select` keeps, against `truth(centroid)`.
fn mean_error(
    mesh: &TriMesh,
    frames: &CurvatureFrames,
    truth: impl Fn(&Vector3<f64>) -> Option<Vector3<f64>>,
) -> (f64, usize) {
    let mut sum = 0.0;
    let mut n = 0;
    for f in 0..mesh.face_count() {
        if let Some(d) = truth(&centroid(mesh, f)) {
            sum += line_angle_deg(&frames.max_direction[f], &d, &frames.normal[f]);
            n += 1;
        }
    }
    (sum / n as f64, n)
}

#[test]
fn cylinder_max_direction_is_circumferential() {
    let (r, h) = (1.0, 4.0);
    let mesh = primitives::cylinder(r, h, 200, 60).unwrap();
    assert!(mesh.vertex_count() >= 10_000);
    let frames = CurvatureFrames::compute(&mesh, &CurvatureOptions::default());
    let margin = 6.0 * h / 60.0;
    let (err, n) = mean_error(&mesh, &frames, |c| {
        (c.z.abs() < h / 2.0 - margin).then(|| Vector3::new(-c.y, c.x, 0.0))
    });
    assert!(n > 10_000);
    assert!(err < 5.0, "mean angular error {err}°");
}

#[test]
fn cylinder_principal_curvatures() {
    let r = 2.0;
    let mesh = primitives::cylinder(r, 8.0, 160, 60).unwrap();
    let vc = asmw_mesh::curvature::vertex_curvatures(&mesh, &CurvatureOptions::default());
    for v in 0..mesh.vertex_count() {
        if mesh.positions()[v][2].abs() < 3.0 {
            assert!(
                (vc.k_max[v] - 1.0 / r).abs() < 0.02 / r,
                "k_max {}",
                vc.k_max[v]
            );
            assert!(vc.k_min[v].abs() < 0.02 / r, "k_min {}", vc.k_min[v]);
        }
    }
}

#[test]
fn sphere_curvatures_are_one_over_radius_and_finite() {
    let r = 3.0;
    let mesh = primitives::icosphere(4, r).unwrap();
    let vc = asmw_mesh::curvature::vertex_curvatures(&mesh, &CurvatureOptions::default());
    for v in 0..mesh.vertex_count() {
        assert!((vc.k_max[v] - 1.0 / r).abs() < 0.02 / r);
        assert!((vc.k_min[v] - 1.0 / r).abs() < 0.02 / r);
    }
    let frames = CurvatureFrames::compute(&mesh, &CurvatureOptions::default());
    assert_frames_valid(&frames);
}

#[test]
fn torus_max_direction_is_poloidal() {
    let (big, small) = (2.0, 0.7);
    let mesh = primitives::torus(big, small, 160, 80).unwrap();
    assert!(mesh.vertex_count() >= 10_000);
    let frames = CurvatureFrames::compute(&mesh, &CurvatureOptions::default());
    let (err, _) = mean_error(&mesh, &frames, |c| {
        let u = c.y.atan2(c.x);
        let rho = c.x.hypot(c.y);
        let v = c.z.atan2(rho - big);
        Some(Vector3::new(
            -v.sin() * u.cos(),
            -v.sin() * u.sin(),
            v.cos(),
        ))
    });
    assert!(err < 5.0, "mean angular error {err}°");
}

/// Principal direction of maximum curvature of `x²/a² + y²/b² + z²/c² = 1` near `p`, from the
/// shape operator of the implicit surface; `None` near the umbilics.
fn ellipsoid_direction(p: &Vector3<f64>, abc: [f64; 3]) -> Option<Vector3<f64>> {
    let inv2 = Vector3::new(
        1.0 / abc[0].powi(2),
        1.0 / abc[1].powi(2),
        1.0 / abc[2].powi(2),
    );
    let s = (p.component_mul(p).dot(&inv2)).sqrt();
    let q = p / s;
    let g = q.component_mul(&inv2);
    let n = g.normalize();
    let proj = Matrix3::identity() - n * n.transpose();
    let shape = proj * Matrix3::from_diagonal(&inv2) * proj / g.norm();
    let eig = shape.symmetric_eigen();
    // Two tangent eigenpairs (the normal one has eigenvalue 0).
    let mut pairs: Vec<(f64, Vector3<f64>)> = (0..3)
        .map(|i| (eig.eigenvalues[i], eig.eigenvectors.column(i).into_owned()))
        .filter(|(_, v)| v.dot(&n).abs() < 0.5)
        .collect();
    pairs.sort_by(|a, b| b.0.partial_cmp(&a.0).unwrap());
    let (k1, k2) = (pairs[0].0, pairs[1].0);
    ((k1 - k2) > 0.15 * (k1 + k2) / 2.0).then_some(pairs[0].1)
}

#[test]
fn ellipsoid_max_direction_away_from_umbilics() {
    let abc = [3.0, 2.0, 1.0];
    let mesh = primitives::ellipsoid(abc[0], abc[1], abc[2], 5).unwrap();
    assert!(mesh.vertex_count() >= 10_000);
    let frames = CurvatureFrames::compute(&mesh, &CurvatureOptions::default());
    let (err, n) = mean_error(&mesh, &frames, |c| ellipsoid_direction(c, abc));
    assert!(
        n > mesh.face_count() / 2,
        "only {n} faces away from umbilics"
    );
    assert!(err < 5.0, "mean angular error {err}°");
}

fn assert_frames_valid(frames: &CurvatureFrames) {
    for f in 0..frames.len() {
        let u = frames.frame(f);
        assert!(
            u.iter().all(|x| x.is_finite()),
            "face {f} has a non-finite frame"
        );
        assert!((u.transpose() * u - Matrix3::identity()).norm() < 1e-10);
        assert!((u.determinant() - 1.0).abs() < 1e-10);
    }
}

#[test]
fn flat_grid_frames_are_finite_and_fall_back() {
    let mesh = primitives::grid(30, 20, 3.0, 2.0).unwrap();
    let frames = CurvatureFrames::compute(&mesh, &CurvatureOptions::default());
    assert_frames_valid(&frames);
    assert!(frames.fallback.iter().all(|&b| b));
    // The fallback is the longest edge: the diagonal of each grid cell.
    let d = Vector3::new(3.0 / 30.0, 2.0 / 20.0, 0.0).normalize();
    for f in 0..frames.len() {
        assert!(frames.max_direction[f].dot(&d).abs() > 1.0 - 1e-12);
        assert!((frames.normal[f] - Vector3::z()).norm() < 1e-12);
    }
}

#[test]
fn frames_are_orthonormal_right_handed_on_every_primitive() {
    for mesh in [
        primitives::torus(2.0, 0.5, 40, 20).unwrap(),
        primitives::closed_cylinder(1.0, 2.0, 32, 8).unwrap(),
        primitives::uv_sphere(12, 24, 1.0).unwrap(),
        primitives::ellipsoid(2.0, 1.0, 1.0, 3).unwrap(),
    ] {
        let frames = CurvatureFrames::compute(&mesh, &CurvatureOptions::default());
        assert_frames_valid(&frames);
    }
}

#[test]
fn neighbourhood_size_is_a_parameter() {
    let mesh = primitives::torus(2.0, 0.7, 60, 30).unwrap();
    let a = CurvatureFrames::compute(
        &mesh,
        &CurvatureOptions {
            smoothing_rings: 0,
            ..Default::default()
        },
    );
    let b = CurvatureFrames::compute(
        &mesh,
        &CurvatureOptions {
            smoothing_rings: 4,
            ..Default::default()
        },
    );
    assert_ne!(a, b);
}

mod rigid_motion {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(16))]
        #[test]
        fn frames_rotate_with_the_mesh(
            ax in -1.0f64..1.0, ay in -1.0f64..1.0, az in 0.1f64..1.0,
            angle in 0.0f64..std::f64::consts::TAU, t in prop::array::uniform3(-10.0f64..10.0),
        ) {
            let mesh = primitives::ellipsoid(2.0, 1.5, 1.0, 3).unwrap();
            let rot = Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(Vector3::new(ax, ay, az)), angle);
            let moved = mesh.map_positions(|p| {
                let q = rot * Vector3::from(p) + Vector3::from(t);
                [q.x, q.y, q.z]
            }).unwrap();
            let opts = CurvatureOptions::default();
            let f0 = CurvatureFrames::compute(&mesh, &opts);
            let f1 = CurvatureFrames::compute(&moved, &opts);
            for f in 0..f0.len() {
                let want = rot * f0.max_direction[f];
                // Same line (sign free), same normal.
                prop_assert!(want.dot(&f1.max_direction[f]).abs() > 1.0 - 1e-6, "face {}", f);
                prop_assert!((rot * f0.normal[f] - f1.normal[f]).norm() < 1e-9);
            }
        }
    }
}
