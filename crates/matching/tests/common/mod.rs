//! Shapes shared by the matching tests.
#![allow(dead_code)]

use asmw_eval::synthetic::{SyntheticCollection, SyntheticOptions};
use asmw_mesh::TriMesh;

/// Subject 0 of the synthetic collection at 1634 vertices in poses 0..3 (pose 0 symmetric),
/// and its symmetry map.
pub fn bodies() -> (Vec<TriMesh>, Vec<usize>) {
    let c = SyntheticCollection::generate(&SyntheticOptions {
        subjects: 1,
        poses: 3,
        levels: 2,
        ..Default::default()
    })
    .unwrap();
    (c.shapes.into_iter().map(|s| s.mesh).collect(), c.symmetry)
}
