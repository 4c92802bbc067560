//! OFF: `[ST][C][N]OFF` header, counts, vertex lines, polygon lines; `#` comments anywhere.

use super::text::{parse_f64, parse_i64, push_f64, syntax, Lines};
use crate::error::{Location, MeshError, MeshErrorKind, Result};
use crate::mesh::TriMesh;
use crate::raw::{check_finite, check_vertex_count, RawMesh, MAX_ELEMENTS};

/// Fewest bytes a vertex line can take (`0 0 0\n`) and a face line that can be parsed at all
/// (`0\n`, which is then reported as too short).
const MIN_VERTEX_BYTES: u64 = 6;
const MIN_FACE_BYTES: u64 = 2;

pub(super) fn parse(bytes: &[u8]) -> Result<RawMesh> {
    let mut lines = Lines::new(bytes)?;
    let first = lines
        .next_content()
        .ok_or_else(|| MeshError::new(MeshErrorKind::Empty("the file has no content".into())))?;
    let mut tokens: Vec<&str> = first.split_whitespace().collect();
    let head = tokens[0];
    if let Some(prefix) = head.strip_suffix("OFF") {
        if prefix.contains('4') || prefix.contains('n') {
            return Err(syntax(
                lines.line,
                format!("{head}: only 3-D OFF files are supported"),
            ));
        }
        if !prefix.chars().all(|c| matches!(c, 'S' | 'T' | 'C' | 'N')) {
            return Err(syntax(lines.line, format!("unknown OFF header {head:?}")));
        }
        if tokens
            .get(1)
            .is_some_and(|t| t.eq_ignore_ascii_case("BINARY"))
        {
            return Err(syntax(lines.line, "binary OFF is not supported"));
        }
        tokens.remove(0);
    } else if head.parse::<u64>().is_err() {
        return Err(syntax(
            lines.line,
            format!("expected the OFF header, found {head:?}"),
        ));
    }
    // Counts may share the header line or follow on the next.
    if tokens.is_empty() {
        let l = lines.next_content().ok_or_else(|| {
            syntax(
                lines.line,
                "the file ends before the vertex and face counts",
            )
        })?;
        tokens = l.split_whitespace().collect();
    }
    if tokens.len() < 2 {
        return Err(syntax(
            lines.line,
            "expected vertex, face and edge counts after the header",
        ));
    }
    let count = |t: &str| -> Result<u64> {
        t.parse::<u64>()
            .map_err(|_| syntax(lines.line, format!("expected a count, found {t:?}")))
    };
    let nv = count(tokens[0])?;
    let nf = count(tokens[1])?;
    let counts_line = lines.line;

    // Guard before allocating: every element needs a few bytes of the file.
    let consumed = byte_offset_after_line(bytes, counts_line);
    // +1: the last line may lack its newline.
    let available = bytes.len() as u64 - consumed.min(bytes.len() as u64) + 1;
    if nv.saturating_mul(MIN_VERTEX_BYTES) > available {
        return Err(MeshError::new(MeshErrorKind::CountTooLarge {
            element: "vertices",
            claimed: nv,
            max_possible: available / MIN_VERTEX_BYTES,
            available_bytes: available,
        }));
    }
    let rest = available - nv * MIN_VERTEX_BYTES;
    if nf.saturating_mul(MIN_FACE_BYTES) > rest {
        return Err(MeshError::new(MeshErrorKind::CountTooLarge {
            element: "faces",
            claimed: nf,
            max_possible: rest / MIN_FACE_BYTES,
            available_bytes: available,
        }));
    }
    check_vertex_count(nv)?;
    if nf > MAX_ELEMENTS {
        return Err(MeshError::new(MeshErrorKind::TooMany {
            element: "faces",
            count: nf,
            max: MAX_ELEMENTS,
        }));
    }
    let (nv, nf) = (nv as usize, nf as usize);

    let mut raw = RawMesh {
        positions: Vec::with_capacity(nv),
        triangles: Vec::with_capacity(nf.min(rest as usize / 8)),
        triangle_face: Vec::with_capacity(nf.min(rest as usize / 8)),
        face_count: nf,
        trailing_bytes: 0,
    };
    for v in 0..nv {
        let l = lines.next_content().ok_or_else(|| {
            MeshError::new(MeshErrorKind::Truncated {
                element: "vertices",
                expected: nv as u64,
                found: Some(v as u64),
                location: Some(Location::Line(lines.line)),
            })
        })?;
        let mut it = l.split_whitespace();
        let mut p = [0.0; 3];
        for c in &mut p {
            let tok = it
                .next()
                .ok_or_else(|| syntax(lines.line, format!("vertex {v} needs three coordinates")))?;
            *c = parse_f64(tok, lines.line)?;
        }
        check_finite(v, &p, Some(Location::Line(lines.line)))?;
        raw.positions.push(p);
    }
    let mut corners: Vec<u32> = Vec::with_capacity(8);
    for f in 0..nf {
        let l = lines.next_content().ok_or_else(|| {
            MeshError::new(MeshErrorKind::Truncated {
                element: "faces",
                expected: nf as u64,
                found: Some(f as u64),
                location: Some(Location::Line(lines.line)),
            })
        })?;
        let line = lines.line;
        let mut it = l.split_whitespace();
        let n = it
            .next()
            .map(|t| parse_i64(t, line))
            .transpose()?
            .unwrap_or(0);
        if n < 3 {
            return Err(MeshError::new(MeshErrorKind::ShortFace {
                face: f,
                corners: n.max(0) as usize,
                location: Some(Location::Line(line)),
            }));
        }
        corners.clear();
        for _ in 0..n {
            let tok = it.next().ok_or_else(|| {
                syntax(
                    line,
                    format!("face {f} announces {n} corners but lists fewer"),
                )
            })?;
            let i = parse_i64(tok, line)?;
            if i < 0 || i as u64 >= nv as u64 {
                return Err(MeshError::new(MeshErrorKind::BadIndex {
                    face: f,
                    index: i,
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

/// Byte offset just past the end of 1-based line `line`.
fn byte_offset_after_line(bytes: &[u8], line: usize) -> u64 {
    let mut seen = 0;
    for (i, &b) in bytes.iter().enumerate() {
        if b == b'\n' {
            seen += 1;
            if seen == line {
                return i as u64 + 1;
            }
        }
    }
    bytes.len() as u64
}

pub(super) fn encode(mesh: &TriMesh) -> Vec<u8> {
    let mut s = String::with_capacity(40 * mesh.vertex_count() + 20 * mesh.face_count());
    s.push_str(&format!(
        "OFF\n{} {} {}\n",
        mesh.vertex_count(),
        mesh.face_count(),
        mesh.edge_count()
    ));
    for p in mesh.positions() {
        push_f64(&mut s, p[0]);
        s.push(' ');
        push_f64(&mut s, p[1]);
        s.push(' ');
        push_f64(&mut s, p[2]);
        s.push('\n');
    }
    for t in mesh.triangles() {
        s.push_str(&format!("3 {} {} {}\n", t[0], t[1], t[2]));
    }
    s.into_bytes()
}
