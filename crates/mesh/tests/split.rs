//! Non-manifold and non-orientable meshes: split and cut by default (every copy mapping back to
//! its file vertex, the result a clean `TriMesh`), refused by `RepairOptions::strict()`.

use std::collections::HashMap;

use asmw_mesh::{MeshErrorKind, RawMesh, Repair, RepairOptions, Repaired, TriMesh};
use proptest::prelude::*;

/// A fan of `n` triangles around vertex 0 (its apex) in the plane z = `z`, open (a disc sector).
fn fan(apex: [f64; 3], n: usize, r: f64, first: u32) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let mut p = vec![apex];
    for i in 0..=n {
        let a = i as f64 * 2.0 / n as f64;
        p.push([apex[0] + r * a.cos(), apex[1] + r * a.sin(), apex[2]]);
    }
    let t = (0..n as u32)
        .map(|i| [first, first + 1 + i, first + 2 + i])
        .collect();
    (p, t)
}

/// Two fans touching at one vertex (file vertex 0): a bow-tie.
fn bow_tie() -> RawMesh {
    let (mut p, mut t) = fan([0.0; 3], 4, 1.0, 0);
    let (q, _) = fan([0.0; 3], 4, 1.0, 0);
    let base = p.len() as u32;
    // The second fan below the plane, sharing vertex 0.
    p.extend(q[1..].iter().map(|v| [v[0], -v[1], -0.5 - v[2]]));
    for i in 0..4u32 {
        t.push([0, base + i + 1, base + i]);
    }
    RawMesh::new(p, t).unwrap()
}

/// Three triangles on the edge (0, 1): a book of three pages.
fn triple_edge() -> RawMesh {
    RawMesh::new(
        vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.5, 1.0, 0.0],
            [0.5, -1.0, 0.0],
            [0.5, 0.0, 1.0],
        ],
        vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]],
    )
    .unwrap()
}

/// A Möbius strip of `n` quads (2n triangles), consistently numbered but with a half twist.
fn moebius(n: usize) -> RawMesh {
    let mut p = Vec::new();
    for i in 0..n {
        let u = i as f64 / n as f64 * std::f64::consts::TAU;
        for s in [-0.3, 0.3] {
            let w = s * (u / 2.0).cos();
            let h = s * (u / 2.0).sin();
            p.push([(1.0 + w) * u.cos(), (1.0 + w) * u.sin(), h]);
        }
    }
    let mut t = Vec::new();
    for i in 0..n as u32 {
        let (a, b) = (2 * i, 2 * i + 1);
        // The last quad closes the strip onto its start reversed (the half twist).
        let (c, d) = if i + 1 == n as u32 {
            (1, 0)
        } else {
            (2 * i + 2, 2 * i + 3)
        };
        t.push([a, c, b]);
        t.push([b, c, d]);
    }
    RawMesh::new(p, t).unwrap()
}

/// The repaired mesh is a clean `TriMesh` (nothing left to repair), every vertex copy maps back
/// to a file vertex at the same position, and the file vertices' representatives are valid.
fn check_clean(raw: &RawMesh, r: &Repaired) {
    let m = &r.mesh;
    let again = TriMesh::new(m.positions().to_vec(), m.triangles().to_vec());
    assert!(again.is_ok(), "{:?}", again.err());
    for (v, &f) in r.report.original_vertex.iter().enumerate() {
        assert_eq!(m.positions()[v], raw.positions[f as usize]);
    }
    let map = r.report.file_to_mesh();
    for (f, m) in map.iter().enumerate() {
        if let Some(m) = m {
            assert_eq!(r.report.original_vertex[*m as usize] as usize, f);
        }
    }
    // Every vertex has mass: used by a face.
    let mut used = vec![false; m.vertex_count()];
    for t in m.triangles() {
        for &v in t {
            used[v as usize] = true;
        }
    }
    assert!(used.iter().all(|&u| u));
    assert!(m.face_areas().iter().all(|&a| a > 0.0 && a.is_finite()));
}

#[test]
fn a_triple_edge_keeps_two_faces_and_moves_the_third_to_its_own_copies() {
    let raw = triple_edge();
    let r = raw.repair(&RepairOptions::default()).unwrap();
    check_clean(&raw, &r);
    assert_eq!(r.mesh.vertex_count(), 7, "vertices 0 and 1 copied once");
    assert!(r.report.repairs.iter().any(|x| matches!(
        x,
        Repair::SplitNonManifold {
            edges: 1,
            vertices: 2,
            copies: 2,
            ..
        }
    )));
    // The first two faces (in file order) still share the edge; the third is on its own.
    let t = r.mesh.triangles();
    let shares = |a: [u32; 3], b: [u32; 3]| a.iter().filter(|v| b.contains(v)).count();
    assert_eq!(shares(t[0], t[1]), 2);
    assert_eq!(shares(t[0], t[2]), 0);
    assert_eq!(r.mesh.topology().components, 2);
    // The representative of file vertex 0 is in the larger fan (faces 0 and 1).
    let v0 = r.report.file_to_mesh()[0].unwrap();
    assert!(t[0].contains(&v0) && t[1].contains(&v0));
    let message = r.report.messages().join("\n");
    assert!(message.contains("split 2 non-manifold"), "{message}");
    let e = raw.repair(&RepairOptions::strict()).unwrap_err();
    assert!(matches!(e.kind, MeshErrorKind::NonManifoldEdge { .. }));
    assert!(e.to_string().contains("--strict"), "{e}");
}

#[test]
fn a_bow_tie_vertex_gets_one_copy_per_fan() {
    let raw = bow_tie();
    let r = raw.repair(&RepairOptions::default()).unwrap();
    check_clean(&raw, &r);
    assert_eq!(r.mesh.vertex_count(), raw.positions.len() + 1);
    assert_eq!(r.mesh.topology().components, 2);
    assert_eq!(r.report.original_vertex.last(), Some(&0));
    let e = raw.repair(&RepairOptions::strict()).unwrap_err();
    assert!(matches!(
        e.kind,
        MeshErrorKind::NonManifoldVertex { vertex: 0, fans: 2 }
    ));
}

#[test]
fn a_duplicated_reversed_triangle_is_removed() {
    let raw = RawMesh::new(
        vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.0],
        ],
        vec![[0, 1, 2], [2, 1, 3], [2, 1, 0]],
    )
    .unwrap();
    for opts in [RepairOptions::default(), RepairOptions::strict()] {
        let r = raw.repair(&opts).unwrap();
        check_clean(&raw, &r);
        assert_eq!(r.mesh.face_count(), 2);
        assert!(r
            .report
            .repairs
            .iter()
            .any(|x| matches!(x, Repair::DuplicateFaces { count: 1, .. })));
    }
}

#[test]
fn a_moebius_strip_is_cut_into_an_orientable_strip() {
    let raw = moebius(12);
    let e = raw.repair(&RepairOptions::strict()).unwrap_err();
    assert!(matches!(e.kind, MeshErrorKind::NonOrientable { .. }), "{e}");
    assert!(e.to_string().contains("--strict"), "{e}");
    let r = raw.repair(&RepairOptions::default()).unwrap();
    check_clean(&raw, &r);
    assert!(r
        .report
        .repairs
        .iter()
        .any(|x| matches!(x, Repair::CutNonOrientable { .. })));
    // Cut across the strip once: one boundary loop becomes one loop of a rectangle (still one
    // loop), and the two vertices of the cut edge are duplicated.
    assert_eq!(r.mesh.face_count(), 24);
    assert_eq!(r.mesh.vertex_count(), 26);
    assert_eq!(r.mesh.topology().components, 1);
    assert_eq!(r.mesh.topology().boundary_loops, 1);
    assert_eq!(r.mesh.euler_characteristic(), 1, "a disc");
}

#[test]
fn a_mesh_with_both_defects_is_repaired() {
    let strip = moebius(10);
    let tie = bow_tie();
    let off = strip.positions.len() as u32;
    let mut p = strip.positions.clone();
    p.extend(tie.positions.iter().map(|v| [v[0] + 5.0, v[1], v[2]]));
    let mut t = strip.triangles.clone();
    t.extend(tie.triangles.iter().map(|f| f.map(|v| v + off)));
    let raw = RawMesh::new(p, t).unwrap();
    let r = raw.repair(&RepairOptions::default()).unwrap();
    check_clean(&raw, &r);
    let kinds: Vec<&Repair> = r.report.repairs.iter().collect();
    assert!(kinds
        .iter()
        .any(|x| matches!(x, Repair::SplitNonManifold { .. })));
    assert!(kinds
        .iter()
        .any(|x| matches!(x, Repair::CutNonOrientable { .. })));
    assert_eq!(r.mesh.topology().components, 3);
    assert!(raw.repair(&RepairOptions::strict()).is_err());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    /// Any soup of triangles over a few points in general position: the default repair gives a
    /// clean TriMesh (or refuses only when no face is usable), never anything in between.
    #[test]
    fn any_soup_repairs_into_a_clean_mesh(
        faces in prop::collection::vec((0u32..9, 0u32..9, 0u32..9), 1..30),
        seed in 0u64..1000,
    ) {
        let mut state = seed.wrapping_add(7);
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let p: Vec<[f64; 3]> = (0..9).map(|_| [next(), next(), next()]).collect();
        let t: Vec<[u32; 3]> = faces.iter().map(|&(a, b, c)| [a, b, c]).collect();
        let raw = RawMesh::new(p, t).unwrap();
        match raw.repair(&RepairOptions::default()) {
            Ok(r) => check_clean(&raw, &r),
            Err(e) => prop_assert!(matches!(e.kind, MeshErrorKind::Empty(_)), "{}", e),
        }
    }
}

#[test]
fn outputs_stay_in_file_numbering_for_split_vertices() {
    // Every file vertex has a representative, and copies of one file vertex are distinct mesh
    // vertices with the same file number.
    let raw = bow_tie();
    let r = raw.repair(&RepairOptions::default()).unwrap();
    let map = r.report.file_to_mesh();
    assert!(map.iter().all(|m| m.is_some()));
    let mut copies: HashMap<u32, usize> = HashMap::new();
    for &f in &r.report.original_vertex {
        *copies.entry(f).or_default() += 1;
    }
    assert_eq!(copies[&0], 2);
    assert_eq!(copies.values().filter(|&&c| c > 1).count(), 1);
}
