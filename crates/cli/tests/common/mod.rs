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

/// Two synthetic bodies (one subject, the standard pose and a random one) of 1634 vertices, as
/// OFF files `a.off` (asymmetric pose) and `b.off` (another pose of the same subject).
pub fn bodies(dir: &Path) -> (PathBuf, PathBuf) {
    use asmw_eval::synthetic::{SyntheticCollection, SyntheticOptions};
    let c = SyntheticCollection::generate(&SyntheticOptions {
        subjects: 1,
        poses: 3,
        levels: 2,
        ..Default::default()
    })
    .unwrap();
    let (a, b) = (dir.join("a.off"), dir.join("b.off"));
    asmw_mesh::io::write_mesh(&a, &c.shapes[1].mesh, None).unwrap();
    asmw_mesh::io::write_mesh(&b, &c.shapes[2].mesh, None).unwrap();
    (a, b)
}

/// Decodes a PNG: (width, height, RGB bytes).
pub fn decode_png(path: &Path) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// Asserts that a command succeeded, showing its stderr otherwise.
pub fn assert_ok(out: &std::process::Output) {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
