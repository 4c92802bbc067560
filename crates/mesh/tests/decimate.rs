//! Decimation: the coarse mesh is a valid, consistently oriented manifold of the same topology
//! on a subset of the original vertices, and its clusters partition the original mesh into
//! connected regions around their kept vertex.

use asmw_mesh::{primitives, Decimated, TriMesh};
use proptest::prelude::*;

/// Signed volume of a closed mesh (positive when it faces outward).
fn volume(m: &TriMesh) -> f64 {
    let p = m.positions();
    m.triangles()
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| nalgebra::Vector3::from(p[i as usize]));
            a.dot(&b.cross(&c)) / 6.0
        })
        .sum()
}

/// Checks every relation between `d` and the mesh it came from.
fn check(original: &TriMesh, d: &Decimated) {
    let n = original.vertex_count();
    let m = d.mesh.vertex_count();
    assert_eq!(d.kept.len(), m);
    assert_eq!(d.cluster.len(), n);
    assert!(d.kept.windows(2).all(|w| w[0] < w[1]), "kept ascending");
    for (i, &v) in d.kept.iter().enumerate() {
        assert_eq!(d.mesh.positions()[i], original.positions()[v as usize]);
        assert_eq!(
            d.cluster[v as usize], i as u32,
            "a kept vertex is its own cluster"
        );
    }
    assert!(d.cluster.iter().all(|&c| (c as usize) < m));
    // Each cluster is connected on the original mesh: a search from its kept vertex through
    // original edges inside the cluster reaches every member.
    let (start, adj) = original.vertex_adjacency();
    let mut seen = vec![false; n];
    for (i, &v) in d.kept.iter().enumerate() {
        let mut stack = vec![v as usize];
        seen[v as usize] = true;
        while let Some(x) = stack.pop() {
            for &y in &adj[start[x]..start[x + 1]] {
                let y = y as usize;
                if !seen[y] && d.cluster[y] == i as u32 {
                    seen[y] = true;
                    stack.push(y);
                }
            }
        }
    }
    assert!(
        seen.iter().all(|&s| s),
        "every cluster connected to its kept vertex"
    );
    // Every coarse edge joins two clusters adjacent on the original mesh.
    for e in &d.mesh.topology().edges {
        let (a, b) = (e[0], e[1]);
        let touching = (0..n).any(|x| {
            d.cluster[x] == a
                && adj[start[x]..start[x + 1]]
                    .iter()
                    .any(|&y| d.cluster[y as usize] == b)
        });
        assert!(touching, "coarse edge {a}-{b} joins adjacent regions");
    }
    assert_eq!(
        d.mesh.euler_characteristic(),
        original.euler_characteristic()
    );
    assert_eq!(d.mesh.topology().components, original.topology().components);
    assert_eq!(
        d.mesh.topology().boundary_loops,
        original.topology().boundary_loops
    );
}

#[test]
fn sphere_to_a_few_hundred_vertices() {
    let s = primitives::icosphere(4, 1.0).unwrap();
    let d = s.decimate(300).unwrap();
    check(&s, &d);
    let m = d.mesh.vertex_count();
    assert!((250..=300).contains(&m), "{m} vertices");
    // Outward and close to the sphere's area and volume (vertices stay on the sphere).
    let (v0, v1) = (volume(&s), volume(&d.mesh));
    assert!(v1 > 0.0 && (v1 / v0 - 1.0).abs() < 0.05, "{v1} vs {v0}");
    let (a0, a1) = (s.total_area(), d.mesh.total_area());
    assert!((a1 / a0 - 1.0).abs() < 0.05, "{a1} vs {a0}");
    // Shortest edges first keeps the coarse edges even: none more than 4 times the mean.
    let l = d.mesh.edge_lengths();
    let mean = d.mesh.mean_edge_length();
    assert!(l.iter().all(|&x| x < 4.0 * mean));
}

#[test]
fn torus_keeps_its_genus() {
    let t = primitives::torus(2.0, 0.5, 64, 32).unwrap();
    let d = t.decimate(400).unwrap();
    check(&t, &d);
    assert_eq!(d.mesh.euler_characteristic(), 0);
    assert!(d.mesh.vertex_count() <= 400);
}

#[test]
fn boundary_vertices_stay() {
    let g = primitives::grid(30, 30, 1.0, 1.0).unwrap();
    let d = g.decimate(200).unwrap();
    check(&g, &d);
    // All 120 boundary vertices are kept; the interior is collapsed down to the target.
    let on_edge = |p: [f64; 3]| p[0] == 0.0 || p[0] == 1.0 || p[1] == 0.0 || p[1] == 1.0;
    let boundary = g.positions().iter().filter(|p| on_edge(**p)).count();
    assert_eq!(boundary, 120);
    let kept_boundary = d.mesh.positions().iter().filter(|p| on_edge(**p)).count();
    assert_eq!(kept_boundary, boundary);
    assert!(d.mesh.vertex_count() <= 200);
    assert!(
        (d.mesh.total_area() - 1.0).abs() < 1e-9,
        "a planar grid keeps its area"
    );
}

#[test]
fn asking_for_more_vertices_than_there_are_is_the_mesh_itself() {
    let s = primitives::icosphere(2, 1.0).unwrap();
    for target in [s.vertex_count(), s.vertex_count() + 10] {
        let d = s.decimate(target).unwrap();
        assert_eq!(d.mesh, s);
        assert_eq!(d.kept, (0..s.vertex_count() as u32).collect::<Vec<_>>());
        assert_eq!(d.cluster, d.kept);
    }
}

#[test]
fn cannot_collapse_below_a_tetrahedron() {
    let s = primitives::icosphere(1, 1.0).unwrap();
    let d = s.decimate(0).unwrap();
    check(&s, &d);
    assert!(d.mesh.vertex_count() >= 4);
    assert!(volume(&d.mesh) > 0.0);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    /// Any target on a sphere, a stretched ellipsoid or a torus: a valid result of the same
    /// topology, at or below the target unless the collapses ran out.
    #[test]
    fn invariants_hold(target in 20usize..600, shape in 0usize..3) {
        let m = match shape {
            0 => primitives::icosphere(3, 1.0).unwrap(),
            1 => primitives::ellipsoid(3.0, 1.0, 0.5, 3).unwrap(),
            _ => primitives::torus(2.0, 0.7, 40, 20).unwrap(),
        };
        let d = m.decimate(target).unwrap();
        check(&m, &d);
        prop_assert!(d.mesh.vertex_count() <= target.max(60));
    }
}
