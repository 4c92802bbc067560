//! PLY through ply-rs-bw: ASCII and binary little/big endian; `vertex` x, y, z of any scalar type;
//! `face` `vertex_indices` or `vertex_index` lists of any integer type; other elements and
//! properties are ignored.

use std::io::Cursor;

use ply_rs_bw::parser::{Parser, Reader};
use ply_rs_bw::ply::{
    ElementDef, Encoding, Header, Property, PropertyAccess, PropertyAccessResult, PropertyType,
    ScalarType,
};

use crate::error::{Location, MeshError, MeshErrorKind, Result};
use crate::mesh::TriMesh;
use crate::raw::{check_finite, check_vertex_count, RawMesh, MAX_ELEMENTS};

/// How a PLY payload is encoded when writing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PlyEncoding {
    /// Human-readable text.
    Ascii,
    /// Binary, little endian (the common choice).
    #[default]
    BinaryLittleEndian,
    /// Binary, big endian.
    BinaryBigEndian,
}

/// One element of either kind: ply-rs-bw parses every element into the same type.
#[derive(Default)]
struct Record {
    xyz: [f64; 3],
    has: u8,
    indices: Vec<i64>,
    has_indices: bool,
}

fn scalar(p: &Property) -> Option<f64> {
    Some(match *p {
        Property::Char(v) => v as f64,
        Property::UChar(v) => v as f64,
        Property::Short(v) => v as f64,
        Property::UShort(v) => v as f64,
        Property::Int(v) => v as f64,
        Property::UInt(v) => v as f64,
        Property::Float(v) => v as f64,
        Property::Double(v) => v,
        _ => return None,
    })
}

fn int_list(p: Property) -> Option<Vec<i64>> {
    Some(match p {
        Property::ListChar(v) => v.into_iter().map(i64::from).collect(),
        Property::ListUChar(v) => v.into_iter().map(i64::from).collect(),
        Property::ListShort(v) => v.into_iter().map(i64::from).collect(),
        Property::ListUShort(v) => v.into_iter().map(i64::from).collect(),
        Property::ListInt(v) => v.into_iter().map(i64::from).collect(),
        Property::ListUInt(v) => v.into_iter().map(i64::from).collect(),
        _ => return None,
    })
}

impl PropertyAccess for Record {
    fn new() -> Self {
        Record::default()
    }

    fn set_property(&mut self, name: &str, p: Property) -> PropertyAccessResult {
        match name {
            "x" | "y" | "z" => {
                let k = (name.as_bytes()[0] - b'x') as usize;
                match scalar(&p) {
                    Some(v) => {
                        self.xyz[k] = v;
                        self.has |= 1 << k;
                        PropertyAccessResult::Set
                    }
                    None => PropertyAccessResult::UnsupportedType,
                }
            }
            "vertex_indices" | "vertex_index" => match int_list(p) {
                Some(v) => {
                    self.indices = v;
                    self.has_indices = true;
                    PropertyAccessResult::Set
                }
                None => PropertyAccessResult::UnsupportedType,
            },
            _ => PropertyAccessResult::Ignored,
        }
    }
}

fn scalar_size(t: &ScalarType) -> u64 {
    match t {
        ScalarType::Char | ScalarType::UChar => 1,
        ScalarType::Short | ScalarType::UShort => 2,
        ScalarType::Int | ScalarType::UInt | ScalarType::Float => 4,
        ScalarType::Double => 8,
    }
}

/// Fewest bytes one element of this definition can occupy.
fn min_element_bytes(def: &ElementDef, encoding: Encoding) -> u64 {
    match encoding {
        // At least one character per property, separated or ended by one more.
        Encoding::Ascii => 2 * def.properties.len().max(1) as u64,
        _ => def
            .properties
            .values()
            .map(|p| match &p.data_type {
                PropertyType::Scalar(t) => scalar_size(t),
                PropertyType::List(count, _) => scalar_size(count),
            })
            .sum::<u64>()
            .max(1),
    }
}

fn element_word(name: &str) -> &'static str {
    match name {
        "vertex" => "vertices",
        "face" => "faces",
        _ => "elements",
    }
}

fn syntax(location: Option<Location>, message: impl Into<String>) -> MeshError {
    MeshError::new(MeshErrorKind::Syntax {
        location,
        message: message.into(),
    })
}

pub(super) fn parse(bytes: &[u8]) -> Result<RawMesh> {
    let parser = Parser::<Record>::new();
    let mut reader = Reader::new(Cursor::new(bytes));
    let header: Header = parser
        .read_header(&mut reader)
        .map_err(|e| syntax(Some(Location::Line(reader.line().max(1))), e.to_string()))?;
    let header_end = reader.get_ref().position();
    let available = bytes.len() as u64 - header_end;

    // Guard before allocating: the payload must be able to hold what the header claims.
    let mut need = 0u64;
    for (name, def) in &header.elements {
        let per = min_element_bytes(def, header.encoding);
        let claimed = def.count as u64;
        let left = available.saturating_sub(need);
        if claimed.saturating_mul(per) > left {
            return Err(MeshError::new(MeshErrorKind::CountTooLarge {
                element: element_word(name),
                claimed,
                max_possible: left / per,
                available_bytes: available,
            }));
        }
        need += claimed * per;
    }
    let vdef = header
        .elements
        .get("vertex")
        .ok_or_else(|| syntax(None, "no `vertex` element in the header"))?;
    for axis in ["x", "y", "z"] {
        match vdef.properties.get(axis).map(|p| &p.data_type) {
            Some(PropertyType::Scalar(_)) => {}
            _ => {
                return Err(syntax(
                    None,
                    format!("the `vertex` element has no scalar property `{axis}`"),
                ))
            }
        }
    }
    let fdef = header
        .elements
        .get("face")
        .ok_or_else(|| syntax(None, "no `face` element in the header (a point cloud?)"))?;
    if !["vertex_indices", "vertex_index"].iter().any(|n| {
        matches!(
            fdef.properties.get(*n).map(|p| &p.data_type),
            Some(PropertyType::List(_, t)) if !matches!(t, ScalarType::Float | ScalarType::Double)
        )
    }) {
        return Err(syntax(
            None,
            "the `face` element has no integer list `vertex_indices` or `vertex_index`",
        ));
    }
    check_vertex_count(vdef.count as u64)?;
    if fdef.count as u64 > MAX_ELEMENTS {
        return Err(MeshError::new(MeshErrorKind::TooMany {
            element: "faces",
            count: fdef.count as u64,
            max: MAX_ELEMENTS,
        }));
    }

    let binary = header.encoding != Encoding::Ascii;
    let mut raw = RawMesh::default();
    let mut vertices_seen = false;
    for (name, def) in &header.elements {
        let start = reader.get_ref().position();
        let records = parser
            .read_payload_for_element(&mut reader, def, &header)
            .map_err(|e| {
                let location = if binary {
                    Some(Location::Byte(start))
                } else {
                    Some(Location::Line(reader.line().max(1)))
                };
                if e.kind() == std::io::ErrorKind::UnexpectedEof {
                    MeshError::new(MeshErrorKind::Truncated {
                        element: element_word(name),
                        expected: def.count as u64,
                        found: None,
                        location,
                    })
                } else {
                    syntax(location, e.to_string())
                }
            })?;
        match name.as_str() {
            "vertex" => {
                raw.positions = Vec::with_capacity(records.len());
                for (v, r) in records.iter().enumerate() {
                    check_finite(v, &r.xyz, None)?;
                    raw.positions.push(r.xyz);
                }
                vertices_seen = true;
            }
            "face" => {
                if !vertices_seen {
                    return Err(syntax(None, "the `face` element comes before `vertex`"));
                }
                let nv = raw.positions.len();
                raw.face_count = records.len();
                let mut corners = Vec::with_capacity(8);
                for (f, r) in records.iter().enumerate() {
                    if r.indices.len() < 3 {
                        return Err(MeshError::new(MeshErrorKind::ShortFace {
                            face: f,
                            corners: r.indices.len(),
                            location: None,
                        }));
                    }
                    corners.clear();
                    for &i in &r.indices {
                        if i < 0 || i >= nv as i64 {
                            return Err(MeshError::new(MeshErrorKind::BadIndex {
                                face: f,
                                index: i,
                                vertex_count: nv,
                                location: None,
                            }));
                        }
                        corners.push(i as u32);
                    }
                    raw.push_polygon(f, &corners);
                }
            }
            _ => {}
        }
    }
    if binary {
        let end = reader.get_ref().position();
        if end < bytes.len() as u64 {
            raw.trailing_bytes = bytes.len() as u64 - end;
        }
    }
    Ok(raw)
}

pub(super) fn encode(mesh: &TriMesh, colors: Option<&[[u8; 3]]>, enc: PlyEncoding) -> Vec<u8> {
    let format = match enc {
        PlyEncoding::Ascii => "ascii",
        PlyEncoding::BinaryLittleEndian => "binary_little_endian",
        PlyEncoding::BinaryBigEndian => "binary_big_endian",
    };
    let mut out = Vec::with_capacity(64 + 30 * mesh.vertex_count() + 13 * mesh.face_count());
    let mut header = format!(
        "ply\nformat {format} 1.0\ncomment written by asmw\nelement vertex {}\n\
         property double x\nproperty double y\nproperty double z\n",
        mesh.vertex_count()
    );
    if colors.is_some() {
        header.push_str("property uchar red\nproperty uchar green\nproperty uchar blue\n");
    }
    header.push_str(&format!(
        "element face {}\nproperty list uchar int vertex_indices\nend_header\n",
        mesh.face_count()
    ));
    out.extend_from_slice(header.as_bytes());
    let big = enc == PlyEncoding::BinaryBigEndian;
    let f64b = |x: f64| {
        if big {
            x.to_be_bytes()
        } else {
            x.to_le_bytes()
        }
    };
    let i32b = |x: i32| {
        if big {
            x.to_be_bytes()
        } else {
            x.to_le_bytes()
        }
    };
    for (v, p) in mesh.positions().iter().enumerate() {
        if enc == PlyEncoding::Ascii {
            let mut line = format!("{:?} {:?} {:?}", p[0], p[1], p[2]);
            if let Some(c) = colors {
                line.push_str(&format!(" {} {} {}", c[v][0], c[v][1], c[v][2]));
            }
            line.push('\n');
            out.extend_from_slice(line.as_bytes());
        } else {
            for &c in p {
                out.extend_from_slice(&f64b(c));
            }
            if let Some(c) = colors {
                out.extend_from_slice(&c[v]);
            }
        }
    }
    for t in mesh.triangles() {
        if enc == PlyEncoding::Ascii {
            out.extend_from_slice(format!("3 {} {} {}\n", t[0], t[1], t[2]).as_bytes());
        } else {
            out.push(3);
            for &i in t {
                out.extend_from_slice(&i32b(i as i32));
            }
        }
    }
    out
}
