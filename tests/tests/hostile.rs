//! Hostile meshes through the whole pipeline (issue 8): each gives a clear error or a correct
//! result, never a panic, never NaN.

use asmw_descriptor::{describe, DescriptorConfig, DescriptorError, DescriptorKind};
use asmw_mesh::{primitives, RawMesh, RepairOptions, TriMesh};

fn small(kind: DescriptorKind) -> DescriptorConfig {
    DescriptorConfig {
        k: 30,
        ..DescriptorConfig::new(kind)
    }
}

fn all_finite(m: &faer::Mat<f64>) -> bool {
    (0..m.ncols()).all(|c| (0..m.nrows()).all(|r| m[(r, c)].is_finite()))
}

#[test]
fn a_single_triangle_or_fewer_vertices_than_k_is_a_clear_error() {
    let tri = TriMesh::new(
        vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        vec![[0, 1, 2]],
    )
    .unwrap();
    for kind in [DescriptorKind::Asmwd, DescriptorKind::Hks] {
        let e = describe(&tri, &DescriptorConfig::new(kind)).unwrap_err();
        assert!(matches!(e, DescriptorError::Config(_)), "{e}");
        assert!(
            e.to_string().contains("200") && e.to_string().contains('3'),
            "{e}"
        );
    }
    let sphere = primitives::icosphere(1, 1.0).unwrap(); // 42 vertices
    let e = describe(&sphere, &DescriptorConfig::new(DescriptorKind::Asmwd)).unwrap_err();
    assert!(e.to_string().contains("42"), "{e}");
}

#[test]
fn extreme_coordinate_magnitudes_give_the_same_descriptor() {
    let base = primitives::ellipsoid(1.3, 1.0, 0.8, 3).unwrap();
    let d0 = describe(&base, &small(DescriptorKind::Asmwd))
        .unwrap()
        .values;
    for scale in [1e30, 1e-30] {
        let m = base.map_positions(|p| p.map(|x| x * scale)).unwrap();
        for kind in [
            DescriptorKind::Asmwd,
            DescriptorKind::Hks,
            DescriptorKind::Wks,
        ] {
            let d =
                describe(&m, &small(kind)).unwrap_or_else(|e| panic!("{scale:e} {kind:?}: {e}"));
            assert!(all_finite(&d.values), "{scale:e} {kind:?}");
        }
        let d = describe(&m, &small(DescriptorKind::Asmwd)).unwrap().values;
        let diff = (0..d.nrows())
            .map(|r| {
                (0..d.ncols())
                    .map(|c| (d[(r, c)] - d0[(r, c)]).abs())
                    .fold(0.0, f64::max)
            })
            .fold(0.0, f64::max);
        assert!(diff < 1e-6, "scale {scale:e}: descriptors differ by {diff}");
    }
}

#[test]
fn several_components_and_tiny_islands_give_finite_descriptors() {
    let a = primitives::icosphere(3, 1.0).unwrap();
    let b = primitives::torus(2.0, 0.5, 24, 12).unwrap();
    let mut positions = a.positions().to_vec();
    let mut triangles = a.triangles().to_vec();
    let off = positions.len() as u32;
    positions.extend(b.positions().iter().map(|p| [p[0] + 6.0, p[1], p[2]]));
    triangles.extend(b.triangles().iter().map(|t| t.map(|v| v + off)));
    // A tiny island: one triangle far away, 1e-6 across.
    let off = positions.len() as u32;
    positions.extend([[20.0, 0.0, 0.0], [20.0 + 1e-6, 0.0, 0.0], [20.0, 1e-6, 0.0]]);
    triangles.push([off, off + 1, off + 2]);
    let repaired = RawMesh::new(positions, triangles)
        .unwrap()
        .repair(&RepairOptions::default())
        .unwrap();
    let mesh = repaired.mesh;
    assert_eq!(mesh.topology().components, 3);
    for kind in DescriptorKind::ALL {
        let d = describe(&mesh, &small(kind)).unwrap_or_else(|e| panic!("{kind:?}: {e}"));
        assert!(all_finite(&d.values), "{kind:?}");
    }
}
