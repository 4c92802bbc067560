//! Geometry against closed forms: Voronoi areas on right and obtuse triangles, totals, angles.
#![allow(clippy::needless_range_loop)]

use asmw_mesh::{primitives, TriMesh, VertexAreas};
use nalgebra::Vector3;
use proptest::prelude::*;

fn tri(p: [[f64; 3]; 3]) -> TriMesh {
    TriMesh::new(p.to_vec(), vec![[0, 1, 2]]).unwrap()
}

#[test]
fn voronoi_right_triangle() {
    // Legs 3 and 4 at the origin: the circumcentre is the hypotenuse midpoint, so the right-angle
    // corner gets half the area and each acute corner a quarter.
    let m = tri([[0.0, 0.0, 0.0], [3.0, 0.0, 0.0], [0.0, 4.0, 0.0]]);
    let a = m.vertex_areas(VertexAreas::MixedVoronoi);
    let area = 6.0;
    for (got, want) in a.iter().zip([area / 2.0, area / 4.0, area / 4.0]) {
        assert!((got - want).abs() < 1e-12, "{a:?}");
    }
}

#[test]
fn voronoi_obtuse_triangle() {
    let m = tri([[0.0, 0.0, 0.0], [4.0, 0.0, 0.0], [1.0, 0.5, 0.0]]);
    let a = m.vertex_areas(VertexAreas::MixedVoronoi);
    let area = 1.0;
    // Obtuse at vertex 2.
    for (got, want) in a.iter().zip([area / 4.0, area / 4.0, area / 2.0]) {
        assert!((got - want).abs() < 1e-12, "{a:?}");
    }
}

/// Voronoi region of corner `k` of an acute triangle, from the circumcentre: the quadrilateral
/// (corner, midpoint, circumcentre, midpoint).
fn voronoi_by_circumcentre(p: [Vector3<f64>; 3], k: usize) -> f64 {
    let (a, b, c) = (p[0], p[1], p[2]);
    let ab = b - a;
    let ac = c - a;
    let n = ab.cross(&ac);
    let cc = a
        + (ac.norm_squared() * n.cross(&ab) + ab.norm_squared() * ac.cross(&n))
            / (2.0 * n.norm_squared());
    let o = p[k];
    let m1 = (o + p[(k + 1) % 3]) / 2.0;
    let m2 = (o + p[(k + 2) % 3]) / 2.0;
    0.5 * (m1 - o).cross(&(cc - o)).norm() + 0.5 * (cc - o).cross(&(m2 - o)).norm()
}

proptest! {
    #[test]
    fn voronoi_matches_circumcentre_construction_on_acute_triangles(
        x1 in 0.5f64..2.0, x2 in -1.0f64..1.0, y2 in 0.5f64..2.0, z in -1.0f64..1.0,
    ) {
        let p = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(x1, 0.0, z), Vector3::new(x2, y2, 0.3)];
        let m = tri(p.map(|v| [v.x, v.y, v.z]));
        let angles = m.corner_angles()[0];
        prop_assume!(angles.iter().all(|&t| t < std::f64::consts::FRAC_PI_2 - 1e-3));
        let a = m.vertex_areas(VertexAreas::MixedVoronoi);
        for k in 0..3 {
            prop_assert!((a[k] - voronoi_by_circumcentre(p, k)).abs() < 1e-10);
        }
        prop_assert!((angles.iter().sum::<f64>() - std::f64::consts::PI).abs() < 1e-12);
    }

    #[test]
    fn vertex_areas_sum_to_total_area(seed in 0u64..1000, bary in any::<bool>()) {
        let m = primitives::icosphere(2, 1.0).unwrap();
        // Perturb radially so that there are obtuse triangles too.
        let mut s = seed;
        let moved = m.map_positions(|p| {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1);
            let f = 1.0 + 0.3 * ((s >> 40) as f64 / (1u64 << 24) as f64 - 0.5);
            p.map(|c| c * f)
        }).unwrap();
        let rule = if bary { VertexAreas::Barycentric } else { VertexAreas::MixedVoronoi };
        let a = moved.vertex_areas(rule);
        prop_assert!(a.iter().all(|&x| x > 0.0));
        prop_assert!((a.iter().sum::<f64>() - moved.total_area()).abs() < 1e-12 * moved.total_area());
    }
}

#[test]
fn barycentric_is_a_third() {
    let m = tri([[0.0, 0.0, 0.0], [4.0, 0.0, 0.0], [1.0, 0.5, 0.0]]);
    for a in m.vertex_areas(VertexAreas::Barycentric) {
        assert!((a - 1.0 / 3.0).abs() < 1e-12);
    }
}

#[test]
fn sphere_area_and_normals() {
    let r = 2.0;
    let m = primitives::icosphere(5, r).unwrap();
    let want = 4.0 * std::f64::consts::PI * r * r;
    assert!((m.total_area() - want).abs() < 2e-3 * want);
    for (v, n) in m.vertex_normals().iter().enumerate() {
        let p = Vector3::from(m.positions()[v]) / r;
        assert!((n - p).norm() < 2e-3, "vertex {v}: {}", (n - p).norm());
    }
    let b = m.bounding_box();
    assert!((b.diagonal() - 2.0 * r * 3f64.sqrt()).abs() < 1e-9);
}

#[test]
fn cotangents_and_edges_of_a_right_triangle() {
    let m = tri([[0.0, 0.0, 0.0], [3.0, 0.0, 0.0], [0.0, 4.0, 0.0]]);
    let c = m.corner_cotangents()[0];
    assert!(c[0].abs() < 1e-15);
    assert!((c[1] - 3.0 / 4.0).abs() < 1e-12);
    assert!((c[2] - 4.0 / 3.0).abs() < 1e-12);
    let mut l = m.edge_lengths();
    l.sort_by(|a, b| a.partial_cmp(b).unwrap());
    assert_eq!(l, vec![3.0, 4.0, 5.0]);
    assert!((m.mean_edge_length() - 4.0).abs() < 1e-12);
}

/// The mirror image keeps the metric (every vertex area), reflects the vertex normals (still
/// outward: the enclosed volume keeps its sign) and keeps the vertex numbering.
#[test]
fn the_mirror_image_keeps_the_metric_and_reflects_the_normals() {
    let mesh = primitives::ellipsoid(1.5, 1.0, 0.8, 2)
        .unwrap()
        .map_positions(|p| [p[0] + 0.3 * p[1] * p[1], p[1], p[2] + 0.1 * p[0]])
        .unwrap();
    let m = mesh.mirror_image().unwrap();
    assert_eq!(m.vertex_count(), mesh.vertex_count());
    let (a, b) = (
        mesh.vertex_areas(VertexAreas::MixedVoronoi),
        m.vertex_areas(VertexAreas::MixedVoronoi),
    );
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() <= 1e-12 * x.abs().max(1e-12));
    }
    let volume = |t: &TriMesh| -> f64 {
        (0..t.face_count())
            .map(|f| {
                let [p0, p1, p2] = t.face_points(f);
                p0.dot(&p1.cross(&p2)) / 6.0
            })
            .sum()
    };
    let (v0, v1) = (volume(&mesh), volume(&m));
    assert!(v0 > 0.0 && (v1 - v0).abs() < 1e-12 * v0, "{v0} vs {v1}");
    for (n, r) in mesh.vertex_normals().iter().zip(m.vertex_normals()) {
        let reflected = Vector3::new(-n.x, n.y, n.z);
        assert!((reflected - r).norm() < 1e-12, "{n} vs {r}");
    }
    for (p, q) in mesh.positions().iter().zip(m.positions()) {
        assert_eq!([-p[0], p[1], p[2]], *q);
    }
}
