//! Helpers shared by the CLI tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

/// Writes `mesh` as an OFF file with one extra unreferenced vertex appended (file vertex
/// `mesh.vertex_count()`), to test the file-numbered outputs' NaN rows.
pub fn off_with_unused_vertex(mesh: &asmw_mesh::TriMesh, dir: &Path, name: &str) -> PathBuf {
    let n = mesh.vertex_count();
    let mut text = format!("OFF\n{} {} 0\n", n + 1, mesh.face_count());
    for p in mesh.positions() {
        text.push_str(&format!("{:?} {:?} {:?}\n", p[0], p[1], p[2]));
    }
    text.push_str("9 9 9\n");
    for t in mesh.triangles() {
        text.push_str(&format!("3 {} {} {}\n", t[0], t[1], t[2]));
    }
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}
