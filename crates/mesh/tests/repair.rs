//! Validation and repair: every repair reported, file numbering kept, orientation fixed.
#![allow(clippy::needless_range_loop)]

use asmw_mesh::{primitives, MeshErrorKind, RawMesh, Repair, RepairOptions, TriMesh};
use proptest::prelude::*;

fn fixture(name: &str) -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(name)
}

#[test]
fn every_repair_is_reported_and_numbering_kept() {
    let m =
        asmw_mesh::io::read_mesh(fixture("needs_repair.off"), &RepairOptions::default()).unwrap();
    let r = &m.report;
    assert!(r.repairs.contains(&Repair::RepeatedIndexFaces {
        count: 1,
        first_face: 4
    }));
    assert!(r.repairs.contains(&Repair::ZeroAreaFaces {
        count: 1,
        first_face: 5
    }));
    assert!(r.repairs.contains(&Repair::DuplicateFaces {
        count: 1,
        first_face: 6
    }));
    assert!(r.repairs.contains(&Repair::UnreferencedVertices {
        count: 1,
        first_vertex: 5
    }));
    assert!(r.repairs.contains(&Repair::InconsistentOrientation {
        component: 0,
        faces: 1
    }));
    assert_eq!(r.repairs.len(), 5, "{:?}", r.repairs);
    assert_eq!(r.original_vertex, vec![0, 1, 2, 3, 4, 6]);
    assert_eq!(r.original_face, vec![0, 1, 2, 3]);
    let back = r.file_to_mesh();
    assert_eq!(back[5], None);
    assert_eq!(back[6], Some(5));
    // All four faces now face +z.
    for n in m.mesh.face_normals() {
        assert!(n.z > 0.99);
    }
    assert_eq!(m.mesh.topology().boundary_loops, 1);
    assert_eq!(m.mesh.euler_characteristic(), 1);
}

#[test]
fn inward_closed_mesh_is_turned_outward() {
    let m =
        asmw_mesh::io::read_mesh(fixture("tetra_inward.off"), &RepairOptions::default()).unwrap();
    assert_eq!(
        m.report.repairs,
        vec![Repair::ReorientedOutward {
            component: 0,
            faces: 4
        }]
    );
    let opts = RepairOptions {
        orient_outward: false,
        ..Default::default()
    };
    let kept = asmw_mesh::io::read_mesh(fixture("tetra_inward.off"), &opts).unwrap();
    assert!(kept.report.repairs.is_empty());
}

#[test]
fn strict_constructor_refuses_what_needs_repair() {
    let err = TriMesh::new(
        vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [7.0, 7.0, 7.0]],
        vec![[0, 1, 2]],
    )
    .unwrap_err();
    assert!(matches!(err.kind, MeshErrorKind::NeedsRepair(ref s) if s.contains("unreferenced")));
}

#[test]
fn empty_and_degenerate_meshes_are_errors() {
    let none = RawMesh::new(vec![], vec![]).unwrap();
    assert!(matches!(
        none.repair(&RepairOptions::default()).unwrap_err().kind,
        MeshErrorKind::Empty(_)
    ));
    let flat = RawMesh::new(
        vec![[0.0; 3], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]],
        vec![[0, 1, 2], [0, 0, 1]],
    )
    .unwrap();
    assert!(matches!(
        flat.repair(&RepairOptions::default()).unwrap_err().kind,
        MeshErrorKind::Empty(_)
    ));
}

#[test]
fn topology_counts_of_primitives() {
    let cases: Vec<(TriMesh, usize, usize, i64)> = vec![
        (primitives::icosphere(3, 1.0).unwrap(), 1, 0, 2),
        (primitives::uv_sphere(10, 16, 1.0).unwrap(), 1, 0, 2),
        (primitives::torus(2.0, 0.5, 20, 10).unwrap(), 1, 0, 0),
        (primitives::cylinder(1.0, 1.0, 16, 4).unwrap(), 1, 2, 0),
        (
            primitives::closed_cylinder(1.0, 1.0, 16, 4).unwrap(),
            1,
            0,
            2,
        ),
        (primitives::grid(5, 7, 1.0, 1.0).unwrap(), 1, 1, 1),
    ];
    for (m, comps, loops, chi) in cases {
        let t = m.topology();
        assert_eq!(
            (t.components, t.boundary_loops, m.euler_characteristic()),
            (comps, loops, chi)
        );
    }
}

#[test]
fn several_components_are_counted() {
    let a = primitives::icosphere(1, 1.0).unwrap();
    let n = a.vertex_count() as u32;
    let mut p = a.positions().to_vec();
    p.extend(a.positions().iter().map(|q| [q[0] + 5.0, q[1], q[2]]));
    let mut t = a.triangles().to_vec();
    t.extend(a.triangles().iter().map(|f| f.map(|v| v + n)));
    let m = TriMesh::new(p, t).unwrap();
    assert_eq!(m.topology().components, 2);
    assert_eq!(m.euler_characteristic(), 4);
    assert!(m.topology().component_closed.iter().all(|&c| c));
}

#[test]
fn primitives_face_outward() {
    for m in [
        primitives::icosphere(2, 1.0).unwrap(),
        primitives::uv_sphere(8, 12, 1.0).unwrap(),
        primitives::closed_cylinder(1.0, 2.0, 12, 3).unwrap(),
        primitives::ellipsoid(3.0, 2.0, 1.0, 2).unwrap(),
        primitives::cylinder(1.0, 2.0, 12, 3).unwrap(),
        primitives::torus(2.0, 0.5, 16, 8).unwrap(),
    ] {
        let c = {
            let b = m.bounding_box();
            [
                0.5 * (b.min[0] + b.max[0]),
                0.5 * (b.min[1] + b.max[1]),
                0.5 * (b.min[2] + b.max[2]),
            ]
        };
        let normals = m.face_normals();
        for f in 0..m.face_count() {
            let p = m.face_points(f);
            let mid = (p[0] + p[1] + p[2]) / 3.0;
            // Away from the centre (for the torus: away from the tube's core circle).
            let mut out = mid - nalgebra::Vector3::from(c);
            if m.euler_characteristic() == 0 && m.topology().boundary_loops == 0 {
                let rho = mid.x.hypot(mid.y);
                out = mid - nalgebra::Vector3::new(mid.x / rho * 2.0, mid.y / rho * 2.0, 0.0);
            } else if m.topology().boundary_loops == 2 {
                out.z = 0.0;
            }
            assert!(normals[f].dot(&out) > 0.0, "face {f} points inward");
        }
    }
}

#[test]
fn bad_parameters_are_errors() {
    assert!(primitives::icosphere(2, -1.0).is_err());
    assert!(primitives::torus(1.0, 2.0, 8, 8).is_err());
    assert!(primitives::grid(0, 3, 1.0, 1.0).is_err());
    assert!(primitives::cylinder(1.0, f64::NAN, 8, 2).is_err());
}

fn seeded_flips(len: usize, seed: u64) -> Vec<bool> {
    let mut s = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (0..len)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 33) & 1 == 1
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Randomly flipped faces of a closed mesh come back exactly as generated (outward).
    #[test]
    fn orientation_repair_restores_closed_meshes(seed in any::<u64>(), which in 0usize..3) {
        let m = match which {
            0 => primitives::icosphere(2, 1.0).unwrap(),
            1 => primitives::torus(2.0, 0.6, 12, 8).unwrap(),
            _ => primitives::closed_cylinder(1.0, 1.0, 10, 3).unwrap(),
        };
        let flips = seeded_flips(m.face_count(), seed);
        let t: Vec<[u32; 3]> = m.triangles().iter().zip(&flips)
            .map(|(f, &x)| if x { [f[0], f[2], f[1]] } else { *f }).collect();
        let raw = RawMesh::new(m.positions().to_vec(), t).unwrap();
        let fixed = raw.repair(&RepairOptions::default()).unwrap();
        let normals_ok = fixed.mesh.face_normals().iter().zip(m.face_normals())
            .all(|(a, b)| a.dot(&b) > 0.999);
        prop_assert!(normals_ok);
    }

    /// Vertex removal keeps the file numbering: original_vertex maps back exactly.
    #[test]
    fn unreferenced_vertices_keep_file_numbering(extra in prop::collection::vec(0usize..200, 0..20)) {
        let m = primitives::icosphere(2, 1.0).unwrap();
        let mut p = m.positions().to_vec();
        let mut ids: Vec<u32> = (0..p.len() as u32).collect();
        for (k, &at) in extra.iter().enumerate() {
            let at = at.min(p.len());
            p.insert(at, [10.0 + k as f64, 0.0, 0.0]);
            ids.insert(at, u32::MAX);
        }
        // ids[file] = mesh vertex (or MAX for an inserted one)
        let mut inv = vec![0u32; m.vertex_count()];
        for (file, &v) in ids.iter().enumerate() { if v != u32::MAX { inv[v as usize] = file as u32; } }
        let t: Vec<[u32; 3]> = m.triangles().iter().map(|f| f.map(|v| inv[v as usize])).collect();
        let fixed = RawMesh::new(p.clone(), t).unwrap().repair(&RepairOptions::default()).unwrap();
        prop_assert_eq!(fixed.mesh.vertex_count(), m.vertex_count());
        for (v, &file) in fixed.report.original_vertex.iter().enumerate() {
            prop_assert_eq!(fixed.mesh.positions()[v], p[file as usize]);
        }
    }
}

#[test]
fn unwelded_seams_warn_and_a_single_triangle_is_a_mesh() {
    use asmw_mesh::{RawMesh, RepairOptions, Warning};
    // Two triangles of a square exported without welding: vertices 3 and 4 repeat 0 and 2.
    let raw = RawMesh::new(
        vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ],
        vec![[0, 1, 2], [3, 4, 5]],
    )
    .unwrap();
    let r = raw.repair(&RepairOptions::default()).unwrap();
    let w: Vec<&Warning> = r
        .report
        .warnings
        .iter()
        .filter(|w| matches!(w, Warning::CoincidentVertices { .. }))
        .collect();
    assert_eq!(w.len(), 1, "{:?}", r.report.warnings);
    assert_eq!(
        *w[0],
        Warning::CoincidentVertices {
            count: 2,
            first: [0, 3]
        }
    );
    assert_eq!(
        r.mesh.topology().components,
        2,
        "not welded: two components"
    );
    // One triangle: a valid open mesh with one boundary loop.
    let one = RawMesh::new(
        vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        vec![[0, 1, 2]],
    )
    .unwrap()
    .repair(&RepairOptions::default())
    .unwrap();
    assert_eq!((one.mesh.vertex_count(), one.mesh.face_count()), (3, 1));
    assert_eq!(one.mesh.topology().boundary_loops, 1);
    assert!(one.report.repairs.is_empty() && one.report.warnings.is_empty());
}
