//! Descriptors on a repaired non-manifold mesh equal those of the clean mesh it stands for: two
//! spheres touching at one vertex (fixtures/defect_bowtie.off), split by the default repair,
//! against the same two spheres written apart (the shared vertex given to each sphere).

use asmw_descriptor::{describe, DescriptorConfig, DescriptorKind};
use asmw_mesh::{io, RawMesh, RepairOptions};

#[test]
fn a_repaired_bow_tie_has_the_descriptors_of_the_two_spheres_apart() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/defect_bowtie.off");
    let (_, raw) = io::read_raw(&path).unwrap();
    let repaired = raw.repair(&RepairOptions::default()).unwrap();
    // The clean mesh: the shared vertex duplicated, the second sphere's faces on the copy.
    let shared = 181u32;
    let n = raw.positions.len() as u32;
    let mut positions = raw.positions.clone();
    positions.push(raw.positions[shared as usize]);
    let half = raw.triangles.len() / 2;
    let triangles: Vec<[u32; 3]> = raw
        .triangles
        .iter()
        .enumerate()
        .map(|(f, t)| {
            if f >= half {
                t.map(|v| if v == shared { n } else { v })
            } else {
                *t
            }
        })
        .collect();
    let clean = RawMesh::new(positions, triangles)
        .unwrap()
        .repair(&RepairOptions::strict())
        .unwrap();
    assert!(
        clean.report.repairs.is_empty(),
        "{:?}",
        clean.report.repairs
    );
    assert_eq!(clean.mesh.vertex_count(), repaired.mesh.vertex_count());
    let cfg = DescriptorConfig {
        k: 40,
        ..DescriptorConfig::new(DescriptorKind::Asmwd)
    };
    let (a, b) = (
        describe(&repaired.mesh, &cfg).unwrap().values,
        describe(&clean.mesh, &cfg).unwrap().values,
    );
    // Mesh vertex v of the repaired bow-tie is file vertex original_vertex[v]; its copy is the
    // clean mesh's vertex n. Compare every vertex, the split one included.
    let mut worst = 0.0f64;
    let mut scale = 0.0f64;
    for v in 0..a.nrows() {
        let f = repaired.report.original_vertex[v] as usize;
        let w = if v as u32 >= n { n as usize } else { f };
        for c in 0..a.ncols() {
            worst = worst.max((a[(v, c)] - b[(w, c)]).abs());
            scale = scale.max(b[(w, c)].abs());
        }
    }
    assert!(
        worst <= 1e-6 * scale,
        "worst difference {worst:.3e} of {scale:.3e}"
    );
}
