//! Wavefront OBJ: `v` and `f` records (polygons fan-triangulated, relative indices resolved);
//! normals, texture coordinates, groups and materials are ignored.
//!
//! Parsed here rather than with tobj: tobj renumbers vertices in order of first use (and per
//! group), which loses the file's vertex numbering that every output of asmw is given in.

use super::text::{parse_f64, parse_i64, push_f64, syntax, Lines};
use crate::error::{Location, MeshError, MeshErrorKind, Result};
use crate::mesh::TriMesh;
use crate::raw::{check_finite, check_vertex_count, RawMesh};

pub(super) fn parse(bytes: &[u8]) -> Result<RawMesh> {
    let mut lines = Lines::new(bytes)?;
    let mut raw = RawMesh::default();
    // Polygons are checked once all vertices are known: (corners, line).
    let mut corner_list: Vec<i64> = Vec::new();
    let mut faces: Vec<(usize, usize, usize)> = Vec::new(); // (start, len, line)
    while let Some(l) = lines.next_content() {
        let line = lines.line;
        let mut it = l.split_whitespace();
        match it.next() {
            Some("v") => {
                let v = raw.positions.len();
                let mut p = [0.0; 3];
                for c in &mut p {
                    let tok = it
                        .next()
                        .ok_or_else(|| syntax(line, "a vertex needs three coordinates"))?;
                    *c = parse_f64(tok, line)?;
                }
                check_finite(v, &p, Some(Location::Line(line)))?;
                raw.positions.push(p);
            }
            Some("f") => {
                let start = corner_list.len();
                let known = raw.positions.len() as i64;
                for tok in it {
                    let idx = tok.split('/').next().unwrap_or("");
                    let i = parse_i64(idx, line)?;
                    // 1-based; negative counts back from the last vertex so far; 0 is invalid.
                    let zero_based = match i {
                        0 => i64::MIN,
                        i if i > 0 => i - 1,
                        i => known + i,
                    };
                    corner_list.push(zero_based);
                }
                faces.push((start, corner_list.len() - start, line));
            }
            _ => {}
        }
    }
    check_vertex_count(raw.positions.len() as u64)?;
    let nv = raw.positions.len();
    raw.face_count = faces.len();
    let mut corners = Vec::with_capacity(8);
    for (f, &(start, len, line)) in faces.iter().enumerate() {
        if len < 3 {
            return Err(MeshError::new(MeshErrorKind::ShortFace {
                face: f,
                corners: len,
                location: Some(Location::Line(line)),
            }));
        }
        corners.clear();
        for &i in &corner_list[start..start + len] {
            if i < 0 || i >= nv as i64 {
                return Err(MeshError::new(MeshErrorKind::BadIndex {
                    face: f,
                    index: if i == i64::MIN { -1 } else { i },
                    vertex_count: nv,
                    location: Some(Location::Line(line)),
                }));
            }
            corners.push(i as u32);
        }
        raw.push_polygon(f, &corners);
    }
    Ok(raw)
}

pub(super) fn encode(mesh: &TriMesh) -> Vec<u8> {
    let mut s = String::with_capacity(40 * mesh.vertex_count() + 20 * mesh.face_count());
    s.push_str("# written by asmw\n");
    for p in mesh.positions() {
        s.push_str("v ");
        push_f64(&mut s, p[0]);
        s.push(' ');
        push_f64(&mut s, p[1]);
        s.push(' ');
        push_f64(&mut s, p[2]);
        s.push('\n');
    }
    for t in mesh.triangles() {
        s.push_str(&format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1));
    }
    s.into_bytes()
}
