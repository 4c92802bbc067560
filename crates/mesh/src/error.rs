//! Typed errors of the mesh crate: what went wrong and where (file, line, vertex, face).

use std::fmt;
use std::path::PathBuf;

/// Where in a source file a problem sits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Location {
    /// 1-based line of a text file.
    Line(usize),
    /// 0-based byte offset of a binary file.
    Byte(u64),
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Location::Line(l) => write!(f, "line {l}"),
            Location::Byte(b) => write!(f, "byte {b}"),
        }
    }
}

/// Formats an optional location as `" (line 7)"` or nothing.
struct At(Option<Location>);

impl fmt::Display for At {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Some(loc) => write!(f, " ({loc})"),
            None => Ok(()),
        }
    }
}

struct Found(Option<u64>);

impl fmt::Display for Found {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Some(n) => write!(f, "{n}"),
            None => write!(f, "fewer"),
        }
    }
}

/// What is wrong with a mesh or a mesh file. Vertex and face numbers are the file's, 0-based.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MeshErrorKind {
    /// The file could not be opened or read.
    #[error("cannot read: {0}")]
    Io(String),
    /// The file extension names no supported format.
    #[error("unsupported format {0:?} (expected .off, .obj or .ply)")]
    UnsupportedFormat(String),
    /// The file does not follow its format's grammar.
    #[error("syntax error{}: {message}", At(*.location))]
    Syntax {
        /// Where the error was found.
        location: Option<Location>,
        /// What was expected or found.
        message: String,
    },
    /// The file ended before all elements its header announced.
    #[error("file ends early{}: header announces {expected} {element}, found {}", At(*.location), Found(*.found))]
    Truncated {
        /// `"vertices"` or `"faces"`.
        element: &'static str,
        /// Count announced by the header.
        expected: u64,
        /// Count actually present, where known.
        found: Option<u64>,
        /// Where the file ended.
        location: Option<Location>,
    },
    /// A header claims more elements than the file could possibly hold (checked before allocating).
    #[error("header claims {claimed} {element}, but the {available_bytes} bytes after the header can hold at most {max_possible}")]
    CountTooLarge {
        /// `"vertices"` or `"faces"`.
        element: &'static str,
        /// Count claimed by the header.
        claimed: u64,
        /// Upper bound given the file's size.
        max_possible: u64,
        /// Bytes left after the header.
        available_bytes: u64,
    },
    /// More vertices than the mesh's u32 indices can address.
    #[error("{count} {element} exceed the supported maximum of {max}")]
    TooMany {
        /// `"vertices"` or `"faces"`.
        element: &'static str,
        /// Count found.
        count: u64,
        /// Supported maximum.
        max: u64,
    },
    /// A face refers to a vertex that does not exist (negative or ≥ vertex count).
    #[error("face {face} refers to vertex {index}, but there are {vertex_count} vertices{}", At(*.location))]
    BadIndex {
        /// Face number in the file (0-based, before triangulation).
        face: usize,
        /// The offending index, 0-based (negative if it was negative).
        index: i64,
        /// Number of vertices in the file.
        vertex_count: usize,
        /// Where the face is.
        location: Option<Location>,
    },
    /// A face with fewer than three vertices.
    #[error("face {face} has {corners} corner(s); a face needs at least 3{}", At(*.location))]
    ShortFace {
        /// Face number in the file.
        face: usize,
        /// Its corner count.
        corners: usize,
        /// Where the face is.
        location: Option<Location>,
    },
    /// A vertex coordinate is NaN or infinite.
    #[error("vertex {vertex} has a non-finite coordinate {value}{}", At(*.location))]
    NonFinite {
        /// Vertex number in the file.
        vertex: usize,
        /// The offending value.
        value: f64,
        /// Where the vertex is.
        location: Option<Location>,
    },
    /// Nothing left: no vertices or no usable faces.
    #[error("mesh is empty: {0}")]
    Empty(String),
    /// An edge shared by more than two faces.
    #[error("non-manifold edge ({v0}, {v1}) shared by {faces} faces (refused by --strict / RepairOptions::strict(); without it the edge's faces are split onto their own vertex copies)")]
    NonManifoldEdge {
        /// First vertex (file numbering).
        v0: u32,
        /// Second vertex (file numbering).
        v1: u32,
        /// Number of faces on the edge.
        faces: usize,
    },
    /// A vertex whose incident faces form more than one fan.
    #[error("non-manifold vertex {vertex}: its faces form {fans} separate fans (refused by --strict / RepairOptions::strict(); without it each fan gets its own copy of the vertex)")]
    NonManifoldVertex {
        /// Vertex (file numbering).
        vertex: u32,
        /// Number of fans.
        fans: usize,
    },
    /// A connected component that cannot be oriented consistently (Möbius strip, Klein bottle).
    #[error("component {component} (containing face {face}) is not orientable (refused by --strict / RepairOptions::strict(); without it the component is cut where orientation cannot be made consistent)")]
    NonOrientable {
        /// Component number.
        component: usize,
        /// A face of it (file numbering, after triangulation).
        face: usize,
    },
    /// Strict construction found something that needs repair.
    #[error("mesh needs repair: {0}")]
    NeedsRepair(String),
    /// An invalid parameter (primitive generators, options).
    #[error("invalid parameter: {0}")]
    InvalidParameter(String),
}

/// A mesh error with the file it came from, if any.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshError {
    /// The file the error is about, when the mesh came from a file.
    pub file: Option<PathBuf>,
    /// What went wrong.
    pub kind: MeshErrorKind,
}

impl MeshError {
    /// An error not (yet) tied to a file.
    pub fn new(kind: MeshErrorKind) -> Self {
        MeshError { file: None, kind }
    }

    /// Attaches the file name (keeps an existing one).
    pub fn in_file(mut self, path: impl Into<PathBuf>) -> Self {
        if self.file.is_none() {
            self.file = Some(path.into());
        }
        self
    }
}

impl From<MeshErrorKind> for MeshError {
    fn from(kind: MeshErrorKind) -> Self {
        MeshError::new(kind)
    }
}

impl fmt::Display for MeshError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.file {
            Some(p) => write!(f, "{}: {}", p.display(), self.kind),
            None => write!(f, "{}", self.kind),
        }
    }
}

impl std::error::Error for MeshError {}

/// Result alias of the mesh crate.
pub type Result<T, E = MeshError> = std::result::Result<T, E>;
