//! Triangle meshes for spectral shape analysis: OFF/OBJ/PLY I/O, validation and repair, geometry
//! and per-face principal-curvature frames. Knows nothing of operators, spectra or descriptors.
//!
//! # Overview
//!
//! - [`io`] reads a file into a [`RawMesh`] (the file's triangles, in the file's numbering) and
//!   [`RawMesh::repair`] turns it into a [`TriMesh`] with a [`RepairReport`]: out-of-range indices
//!   and non-finite coordinates are errors; repeated-index, zero-area and duplicate faces and
//!   unreferenced vertices are removed (with [`RepairReport::original_vertex`] mapping back to
//!   the file); non-manifold edges and vertices are split and non-orientable components cut
//!   (each fan of faces gets its own copy of a vertex, every copy mapping back to its file
//!   vertex; [`RepairOptions::strict`] refuses them instead); orientation is made consistent per
//!   component and closed components face outward; components and boundary loops are counted.
//! - [`geometry`](crate::geometry) adds face areas and normals, corner angles and cotangents,
//!   vertex normals, edge lengths and lumped vertex areas ([`VertexAreas`]).
//! - [`CurvatureFrames`] gives the per-face frames `(V_M, V_m, n)` the anisotropic operator
//!   rotates.
//! - [`TriMesh::decimate`] makes a coarse copy by shortest-edge collapse onto a subset of the
//!   vertices ([`Decimated`]), for coarse-to-fine work on large meshes.
//! - [`primitives`] makes analytic test shapes.
//!
//! ```
//! use asmw_mesh::{primitives, CurvatureFrames, CurvatureOptions, VertexAreas};
//! let torus = primitives::torus(2.0, 0.5, 64, 32)?;
//! assert_eq!(torus.euler_characteristic(), 0);
//! let mass = torus.vertex_areas(VertexAreas::MixedVoronoi);
//! let frames = CurvatureFrames::compute(&torus, &CurvatureOptions::default());
//! assert_eq!(frames.len(), torus.face_count());
//! # let _ = mass;
//! # Ok::<(), asmw_mesh::MeshError>(())
//! ```

pub mod curvature;
mod decimate;
pub mod disjoint_sets;
pub mod error;
pub mod geometry;
pub mod io;
mod mesh;
pub mod primitives;
mod raw;
pub mod repair;
mod split;
mod subdivision;

pub use curvature::{CurvatureFrames, CurvatureOptions, VertexCurvatures};
pub use decimate::Decimated;
pub use disjoint_sets::DisjointSets;
pub use error::{Location, MeshError, MeshErrorKind, Result};
pub use geometry::{BoundingBox, VertexAreas};
pub use mesh::{Topology, TriMesh, NO_FACE};
pub use raw::RawMesh;
pub use repair::{Repair, RepairOptions, RepairReport, Repaired, Warning};
