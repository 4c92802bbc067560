//! Every reader path on the fixtures, the exact error kind of every broken fixture, and
//! write/read round trips.

use std::path::PathBuf;

use asmw_mesh::io::{self, Format, PlyEncoding};
use asmw_mesh::{primitives, Location, MeshErrorKind, RepairOptions, TriMesh, Warning};

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(name)
}

fn load(name: &str) -> io::LoadedMesh {
    io::read_mesh(fixture(name), &RepairOptions::default())
        .unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The error `name` gives under `RepairOptions::strict()` (topology checked, not changed).
fn error_kind(name: &str) -> MeshErrorKind {
    let err = io::read_mesh(fixture(name), &RepairOptions::strict())
        .expect_err(&format!("{name} should not load"));
    assert_eq!(
        err.file.as_deref(),
        Some(fixture(name).as_path()),
        "error names the file"
    );
    err.kind
}

#[test]
fn off_with_comments_and_quads() {
    let m = load("cube_quads_comments.off");
    assert_eq!(m.format, Format::Off);
    assert_eq!((m.mesh.vertex_count(), m.mesh.face_count()), (8, 12));
    assert_eq!(m.report.file_face_count, 6);
    assert!(m.report.repairs.is_empty(), "{:?}", m.report.repairs);
    assert_eq!(m.mesh.euler_characteristic(), 2);
    assert!((m.mesh.total_area() - 6.0).abs() < 1e-12);
}

#[test]
fn coff_and_noff_headers() {
    for name in ["tetra_coff.off", "tetra_noff.off"] {
        let m = load(name);
        assert_eq!(
            (m.mesh.vertex_count(), m.mesh.face_count()),
            (4, 4),
            "{name}"
        );
        assert!(
            m.report.repairs.is_empty(),
            "{name}: {:?}",
            m.report.repairs
        );
    }
}

#[test]
fn obj_with_quads_slashes_and_relative_indices() {
    let m = load("cube_quads.obj");
    assert_eq!(m.format, Format::Obj);
    assert_eq!((m.mesh.vertex_count(), m.mesh.face_count()), (8, 12));
    assert!(m.report.repairs.is_empty(), "{:?}", m.report.repairs);
    // Vertex numbering is the file's.
    let off = load("cube_quads_comments.off");
    assert_eq!(m.mesh.positions(), off.mesh.positions());
}

#[test]
fn ply_ascii_and_binary_both_endians() {
    let ascii = load("tetra_ascii.ply");
    for name in ["tetra_le.ply", "tetra_be.ply", "tetra_be_ushort.ply"] {
        let m = load(name);
        assert_eq!(m.format, Format::Ply);
        assert_eq!(m.mesh.positions(), ascii.mesh.positions(), "{name}");
        assert_eq!(m.mesh.triangles(), ascii.mesh.triangles(), "{name}");
        assert!(
            m.report.repairs.is_empty() && m.report.warnings.is_empty(),
            "{name}"
        );
    }
}

#[test]
fn extension_is_case_insensitive() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("TETRA.PLY");
    std::fs::copy(fixture("tetra_le.ply"), &p).unwrap();
    assert_eq!(
        io::read_mesh(&p, &RepairOptions::default()).unwrap().format,
        Format::Ply
    );
}

#[test]
fn broken_files_give_the_exact_error() {
    assert!(matches!(
        error_kind("broken_truncated.off"),
        MeshErrorKind::Truncated {
            element: "faces",
            expected: 6,
            found: Some(2),
            ..
        }
    ));
    assert!(matches!(
        error_kind("broken_lying_counts.off"),
        MeshErrorKind::Truncated {
            element: "vertices",
            expected: 5,
            found: Some(4),
            ..
        }
    ));
    assert_eq!(
        error_kind("broken_bad_index.off"),
        MeshErrorKind::BadIndex {
            face: 3,
            index: 7,
            vertex_count: 4,
            location: Some(Location::Line(10))
        }
    );
    assert!(matches!(
        error_kind("broken_negative_index.obj"),
        MeshErrorKind::BadIndex {
            face: 0,
            index: -2,
            vertex_count: 3,
            location: Some(Location::Line(4))
        }
    ));
    assert!(matches!(
        error_kind("broken_zero_index.obj"),
        MeshErrorKind::BadIndex {
            face: 0,
            location: Some(Location::Line(4)),
            ..
        }
    ));
    assert!(matches!(
        error_kind("broken_nan.off"),
        MeshErrorKind::NonFinite {
            vertex: 2,
            location: Some(Location::Line(5)),
            ..
        }
    ));
    assert!(matches!(
        error_kind("broken_inf.obj"),
        MeshErrorKind::NonFinite { vertex: 1, value, .. } if value == f64::INFINITY
    ));
    assert!(matches!(
        error_kind("broken_huge_counts.off"),
        MeshErrorKind::CountTooLarge {
            element: "vertices",
            claimed: 1_000_000_000_000,
            ..
        }
    ));
    assert!(matches!(
        error_kind("broken_huge_counts.ply"),
        MeshErrorKind::CountTooLarge {
            element: "vertices",
            claimed: 1_000_000_000_000,
            ..
        }
    ));
    assert!(matches!(
        error_kind("broken_truncated_le.ply"),
        MeshErrorKind::Truncated {
            element: "faces",
            expected: 4,
            location: Some(Location::Byte(_)),
            ..
        }
    ));
    assert!(matches!(
        error_kind("broken_short_face.off"),
        MeshErrorKind::ShortFace {
            face: 3,
            corners: 2,
            ..
        }
    ));
    assert!(matches!(
        error_kind("broken_syntax.off"),
        MeshErrorKind::Syntax {
            location: Some(Location::Line(4)),
            ..
        }
    ));
    assert_eq!(
        error_kind("broken_nonmanifold_edge.off"),
        MeshErrorKind::NonManifoldEdge {
            v0: 0,
            v1: 1,
            faces: 3
        }
    );
    assert_eq!(
        error_kind("broken_nonmanifold_vertex.off"),
        MeshErrorKind::NonManifoldVertex { vertex: 0, fans: 2 }
    );
    assert!(matches!(
        error_kind("broken_mobius.off"),
        MeshErrorKind::NonOrientable { .. }
    ));
    assert!(
        matches!(error_kind("broken_not_a_mesh.stl"), MeshErrorKind::UnsupportedFormat(e) if e == "stl")
    );
    assert!(matches!(
        error_kind("does_not_exist.off"),
        MeshErrorKind::Io(_)
    ));
}

#[test]
fn error_messages_name_file_and_line() {
    let err =
        io::read_mesh(fixture("broken_bad_index.off"), &RepairOptions::default()).unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.contains("broken_bad_index.off") && msg.contains("line 10"),
        "{msg}"
    );
    assert!(msg.contains("vertex 7"), "{msg}");
}

#[test]
fn non_manifold_allowed_goes_on_with_a_warning() {
    let opts = RepairOptions {
        allow_non_manifold: true,
        ..RepairOptions::strict()
    };
    let m = io::read_mesh(fixture("broken_nonmanifold_edge.off"), &opts).unwrap();
    assert!(m
        .report
        .warnings
        .iter()
        .any(|w| matches!(w, Warning::NonManifoldEdges { count: 1, .. })));
    let m = io::read_mesh(fixture("broken_nonmanifold_vertex.off"), &opts).unwrap();
    assert!(m
        .report
        .warnings
        .iter()
        .any(|w| matches!(w, Warning::NonManifoldVertices { count: 1, first: 0 })));
    assert_eq!(m.mesh.topology().components, 2);
}

#[test]
fn trailing_bytes_in_binary_ply_are_reported() {
    let mut bytes = std::fs::read(fixture("tetra_le.ply")).unwrap();
    bytes.extend_from_slice(&[0u8; 5]);
    let raw = io::parse(&bytes, Format::Ply).unwrap();
    let r = raw.repair(&RepairOptions::default()).unwrap();
    assert!(r
        .report
        .warnings
        .contains(&Warning::TrailingBytes { bytes: 5 }));
}

#[test]
fn huge_claims_fail_fast_for_every_element_and_format() {
    let mut binary = b"ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 4294967295\nproperty list uchar int vertex_indices\nend_header\n".to_vec();
    binary.extend_from_slice(&[0u8; 36 + 13]);
    let cases: [(&[u8], Format); 3] = [
        (b"OFF\n3 1000000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", Format::Off),
        (b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1000000000000\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", Format::Ply),
        (&binary, Format::Ply),
    ];
    for (bytes, format) in cases {
        let err = io::parse(bytes, format).unwrap_err();
        assert!(
            matches!(
                err.kind,
                MeshErrorKind::CountTooLarge {
                    element: "faces",
                    ..
                }
            ),
            "{err}"
        );
    }
}

fn round_trip(mesh: &TriMesh, name: &str, write: impl Fn(&std::path::Path)) {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join(name);
    write(&p);
    let back = io::read_mesh(&p, &RepairOptions::default()).unwrap();
    assert_eq!(back.mesh.positions(), mesh.positions(), "{name}: positions");
    assert_eq!(back.mesh.triangles(), mesh.triangles(), "{name}: triangles");
    assert!(back.report.repairs.is_empty(), "{name}");
}

#[test]
fn round_trip_every_format_exactly() {
    // Irrational coordinates: the text formats must write enough digits.
    let mesh = primitives::torus(2.0, 0.7, 24, 12).unwrap();
    for name in ["t.off", "t.obj", "t.ply"] {
        round_trip(&mesh, name, |p| io::write_mesh(p, &mesh, None).unwrap());
    }
    let colors: Vec<[u8; 3]> = (0..mesh.vertex_count())
        .map(|v| [v as u8, 7, 200])
        .collect();
    for enc in [
        PlyEncoding::Ascii,
        PlyEncoding::BinaryLittleEndian,
        PlyEncoding::BinaryBigEndian,
    ] {
        round_trip(&mesh, "c.ply", |p| {
            io::write_ply(p, &mesh, Some(&colors), enc).unwrap()
        });
    }
}

#[test]
fn ply_colours_are_written() {
    let mesh = primitives::icosphere(1, 1.0).unwrap();
    let colors: Vec<[u8; 3]> = (0..mesh.vertex_count())
        .map(|v| [v as u8, (7 * v) as u8, (13 * v + 5) as u8])
        .collect();
    let bytes = io::encode(&mesh, Format::Ply, Some(&colors)).unwrap();
    // Read the colours back with a reader of our own: the header's vertex properties, then
    // the binary little-endian vertex records.
    let end = bytes
        .windows(11)
        .position(|w| w == b"end_header\n")
        .unwrap()
        + 11;
    let header = String::from_utf8_lossy(&bytes[..end]).to_string();
    let mut props: Vec<(String, usize)> = Vec::new();
    let mut in_vertex = false;
    let mut count = 0;
    for line in header.lines() {
        let t: Vec<&str> = line.split_whitespace().collect();
        match t.as_slice() {
            ["element", "vertex", n] => {
                in_vertex = true;
                count = n.parse().unwrap();
            }
            ["element", ..] => in_vertex = false,
            ["property", ty, name] if in_vertex => {
                let size = match *ty {
                    "double" | "float64" => 8,
                    "float" | "float32" | "int" | "uint" => 4,
                    "uchar" | "uint8" | "char" => 1,
                    other => panic!("type {other}"),
                };
                props.push((name.to_string(), size));
            }
            _ => {}
        }
    }
    assert_eq!(count, mesh.vertex_count());
    let record: usize = props.iter().map(|p| p.1).sum();
    let offset = |name: &str| {
        let i = props.iter().position(|p| p.0 == name).unwrap();
        props[..i].iter().map(|p| p.1).sum::<usize>()
    };
    let (r, g, b) = (offset("red"), offset("green"), offset("blue"));
    for (v, c) in colors.iter().enumerate() {
        let at = end + v * record;
        assert_eq!(
            [bytes[at + r], bytes[at + g], bytes[at + b]],
            *c,
            "vertex {v}"
        );
    }
    // And the geometry reads back through the crate's own reader.
    let raw = io::parse(&bytes, Format::Ply).unwrap();
    assert_eq!(raw.positions, mesh.positions());
    assert!(io::encode(&mesh, Format::Ply, Some(&colors[1..])).is_err());
}

#[test]
fn generated_default_shape_loads_clean() {
    // fixtures/bumpy_torus.off is written by `cargo xtask fixtures` (the README's default).
    let m = load("bumpy_torus.off");
    assert_eq!(m.mesh.vertex_count(), 2520);
    assert_eq!(m.mesh.euler_characteristic(), 0);
    assert!(m.report.repairs.is_empty() && m.report.warnings.is_empty());
}
