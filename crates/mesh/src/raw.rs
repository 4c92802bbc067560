//! `RawMesh`: the triangles of a file exactly as read, before validation and repair.

use crate::error::{MeshError, MeshErrorKind, Result};

/// A triangle soup in the file's numbering, as a reader produced it.
///
/// Polygons are already fan-triangulated; `triangle_face[t]` is the file face that triangle `t`
/// came from. Indices are in range and coordinates finite (readers and [`RawMesh::new`] check
/// both); everything else is checked by [`RawMesh::repair`](crate::RawMesh::repair).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RawMesh {
    /// Vertex positions, file numbering.
    pub positions: Vec<[f64; 3]>,
    /// Triangles (vertex indices into `positions`).
    pub triangles: Vec<[u32; 3]>,
    /// For each triangle, the 0-based face of the file it was cut from.
    pub triangle_face: Vec<u32>,
    /// Number of faces (polygons) in the file.
    pub face_count: usize,
    /// Bytes left over after the last element a binary header announces.
    pub trailing_bytes: u64,
}

impl RawMesh {
    /// A raw mesh from positions and triangles, checking indices and coordinates.
    ///
    /// ```
    /// use asmw_mesh::RawMesh;
    /// let raw = RawMesh::new(vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], vec![[0, 1, 2]]).unwrap();
    /// assert_eq!(raw.face_count, 1);
    /// assert!(RawMesh::new(vec![[0.0; 3]], vec![[0, 1, 2]]).is_err());
    /// ```
    pub fn new(positions: Vec<[f64; 3]>, triangles: Vec<[u32; 3]>) -> Result<Self> {
        check_vertex_count(positions.len() as u64)?;
        for (v, p) in positions.iter().enumerate() {
            check_finite(v, p, None)?;
        }
        let n = positions.len();
        for (f, t) in triangles.iter().enumerate() {
            for &i in t {
                if i as usize >= n {
                    return Err(MeshError::new(MeshErrorKind::BadIndex {
                        face: f,
                        index: i as i64,
                        vertex_count: n,
                        location: None,
                    }));
                }
            }
        }
        let face_count = triangles.len();
        Ok(RawMesh {
            positions,
            triangle_face: (0..face_count as u32).collect(),
            triangles,
            face_count,
            trailing_bytes: 0,
        })
    }

    /// Adds polygon `face` with the given 0-based corners, fan-triangulated. The corners must
    /// already be range-checked.
    pub(crate) fn push_polygon(&mut self, face: usize, corners: &[u32]) {
        for k in 1..corners.len().saturating_sub(1) {
            self.triangles
                .push([corners[0], corners[k], corners[k + 1]]);
            self.triangle_face.push(face as u32);
        }
    }
}

/// Largest vertex count the u32 indices address.
pub(crate) const MAX_ELEMENTS: u64 = u32::MAX as u64 - 1;

pub(crate) fn check_vertex_count(n: u64) -> Result<()> {
    if n > MAX_ELEMENTS {
        return Err(MeshError::new(MeshErrorKind::TooMany {
            element: "vertices",
            count: n,
            max: MAX_ELEMENTS,
        }));
    }
    Ok(())
}

pub(crate) fn check_finite(
    vertex: usize,
    p: &[f64; 3],
    location: Option<crate::error::Location>,
) -> Result<()> {
    for &c in p {
        if !c.is_finite() {
            return Err(MeshError::new(MeshErrorKind::NonFinite {
                vertex,
                value: c,
                location,
            }));
        }
    }
    Ok(())
}
