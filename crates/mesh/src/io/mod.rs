//! Reading and writing OFF, OBJ and PLY files; the format is chosen by extension.
//!
//! Readers parse into a [`RawMesh`] in the file's numbering and check what only they can see
//! (syntax, counts against the file's size, index ranges, finite coordinates), naming the line
//! or byte at fault; [`read_mesh`] then repairs it into a [`TriMesh`].

mod obj;
mod off;
mod ply;
mod text;

use std::path::Path;

use crate::error::{MeshError, MeshErrorKind, Result};
use crate::mesh::TriMesh;
use crate::raw::RawMesh;
use crate::repair::{RepairOptions, RepairReport};

pub use ply::PlyEncoding;

/// A supported mesh file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Object File Format (`.off`), including COFF/NOFF/CNOFF headers.
    Off,
    /// Wavefront OBJ (`.obj`).
    Obj,
    /// Stanford PLY (`.ply`), ASCII or binary.
    Ply,
}

impl Format {
    /// The format named by a path's extension (case-insensitive).
    ///
    /// ```
    /// use asmw_mesh::io::Format;
    /// assert_eq!(Format::from_path("scan.PLY".as_ref()).unwrap(), Format::Ply);
    /// assert!(Format::from_path("scan.stl".as_ref()).is_err());
    /// ```
    pub fn from_path(path: &Path) -> Result<Format> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        match ext.as_str() {
            "off" => Ok(Format::Off),
            "obj" => Ok(Format::Obj),
            "ply" => Ok(Format::Ply),
            _ => Err(MeshError::new(MeshErrorKind::UnsupportedFormat(ext)).in_file(path)),
        }
    }

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Format::Off => "off",
            Format::Obj => "obj",
            Format::Ply => "ply",
        }
    }
}

/// A mesh read from a file, repaired, with the report and the maps to the file's numbering.
#[derive(Debug, Clone)]
pub struct LoadedMesh {
    /// Format of the file.
    pub format: Format,
    /// The repaired mesh.
    pub mesh: TriMesh,
    /// What was repaired or noticed.
    pub report: RepairReport,
}

/// Parses file contents into a raw mesh.
pub fn parse(bytes: &[u8], format: Format) -> Result<RawMesh> {
    match format {
        Format::Off => off::parse(bytes),
        Format::Obj => obj::parse(bytes),
        Format::Ply => ply::parse(bytes),
    }
}

/// Reads a file into a raw mesh (no repair).
pub fn read_raw(path: impl AsRef<Path>) -> Result<(Format, RawMesh)> {
    let path = path.as_ref();
    let format = Format::from_path(path)?;
    let bytes = std::fs::read(path)
        .map_err(|e| MeshError::new(MeshErrorKind::Io(e.to_string())).in_file(path))?;
    let raw = parse(&bytes, format).map_err(|e| e.in_file(path))?;
    Ok((format, raw))
}

/// Reads and repairs a mesh file.
///
/// ```no_run
/// use asmw_mesh::{io::read_mesh, RepairOptions};
/// let loaded = read_mesh("tr_reg_000.off", &RepairOptions::default())?;
/// println!("{} vertices, repairs: {:?}", loaded.mesh.vertex_count(), loaded.report.messages());
/// # Ok::<(), asmw_mesh::MeshError>(())
/// ```
pub fn read_mesh(path: impl AsRef<Path>, opts: &RepairOptions) -> Result<LoadedMesh> {
    let path = path.as_ref();
    let (format, raw) = read_raw(path)?;
    let repaired = raw.repair(opts).map_err(|e| e.in_file(path))?;
    Ok(LoadedMesh {
        format,
        mesh: repaired.mesh,
        report: repaired.report,
    })
}

/// Serialises a mesh. `colors` (one RGB per vertex) are written by PLY only.
pub fn encode(mesh: &TriMesh, format: Format, colors: Option<&[[u8; 3]]>) -> Result<Vec<u8>> {
    if let Some(c) = colors {
        if c.len() != mesh.vertex_count() {
            return Err(MeshError::new(MeshErrorKind::InvalidParameter(format!(
                "{} colours for {} vertices",
                c.len(),
                mesh.vertex_count()
            ))));
        }
    }
    Ok(match format {
        Format::Off => off::encode(mesh),
        Format::Obj => obj::encode(mesh),
        Format::Ply => ply::encode(mesh, colors, PlyEncoding::BinaryLittleEndian),
    })
}

/// Writes a mesh, the format chosen by extension (PLY: binary little endian).
pub fn write_mesh(
    path: impl AsRef<Path>,
    mesh: &TriMesh,
    colors: Option<&[[u8; 3]]>,
) -> Result<()> {
    let path = path.as_ref();
    let format = Format::from_path(path)?;
    let bytes = encode(mesh, format, colors).map_err(|e| e.in_file(path))?;
    std::fs::write(path, bytes)
        .map_err(|e| MeshError::new(MeshErrorKind::Io(e.to_string())).in_file(path))
}

/// Writes a PLY file with the chosen encoding and optional per-vertex colours.
pub fn write_ply(
    path: impl AsRef<Path>,
    mesh: &TriMesh,
    colors: Option<&[[u8; 3]]>,
    encoding: PlyEncoding,
) -> Result<()> {
    let path = path.as_ref();
    if let Some(c) = colors {
        if c.len() != mesh.vertex_count() {
            return Err(MeshError::new(MeshErrorKind::InvalidParameter(format!(
                "{} colours for {} vertices",
                c.len(),
                mesh.vertex_count()
            )))
            .in_file(path));
        }
    }
    std::fs::write(path, ply::encode(mesh, colors, encoding))
        .map_err(|e| MeshError::new(MeshErrorKind::Io(e.to_string())).in_file(path))
}
