//! `TriMesh`: a validated, consistently oriented triangle mesh and its edge topology.

use crate::error::{MeshError, MeshErrorKind, Result};
use crate::raw::RawMesh;
use crate::repair::RepairOptions;

/// Marks "no face" in [`Topology::edge_faces`] (the far side of a boundary edge).
pub const NO_FACE: u32 = u32::MAX;

/// Edges and connectivity of a [`TriMesh`].
#[derive(Debug, Clone, PartialEq)]
pub struct Topology {
    /// Unique undirected edges, each as `[a, b]` with `a < b`, sorted.
    pub edges: Vec<[u32; 2]>,
    /// The (at most two) faces on each edge; [`NO_FACE`] marks a missing one. With
    /// non-manifold edges allowed, only the first two faces are listed.
    pub edge_faces: Vec<[u32; 2]>,
    /// For face `f`, `face_edges[f][k]` is the edge opposite corner `k`, i.e. between corners
    /// `k+1` and `k+2` (mod 3).
    pub face_edges: Vec<[u32; 3]>,
    /// Connected component of each face.
    pub face_component: Vec<u32>,
    /// Number of connected components.
    pub components: usize,
    /// Number of boundary loops.
    pub boundary_loops: usize,
    /// Whether each component is closed (no boundary edge).
    pub component_closed: Vec<bool>,
}

impl Topology {
    /// Whether edge `e` lies on the boundary (one face).
    pub fn is_boundary_edge(&self, e: usize) -> bool {
        self.edge_faces[e][1] == NO_FACE
    }
}

/// A triangle mesh that passed validation: finite coordinates, in-range indices, no degenerate,
/// duplicate or unreferenced elements, consistently oriented per component and outward on closed
/// components. Build one with [`TriMesh::new`] (strict) or through [`RawMesh::repair`] /
/// [`crate::io::read_mesh`] (repairing, with a report).
///
/// ```
/// use asmw_mesh::TriMesh;
/// let tet = TriMesh::new(
///     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
///     vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
/// ).unwrap();
/// assert_eq!(tet.euler_characteristic(), 2);
/// assert_eq!(tet.topology().components, 1);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct TriMesh {
    pub(crate) positions: Vec<[f64; 3]>,
    pub(crate) triangles: Vec<[u32; 3]>,
    pub(crate) topology: Topology,
}

impl TriMesh {
    /// Strict constructor: the input must already be a clean mesh. Anything that would need a
    /// repair (degenerate faces, unreferenced vertices, flipped faces, …) is an error
    /// ([`MeshErrorKind::NeedsRepair`]); use [`RawMesh::repair`] to repair instead.
    pub fn new(positions: Vec<[f64; 3]>, triangles: Vec<[u32; 3]>) -> Result<Self> {
        let raw = RawMesh::new(positions, triangles)?;
        let repaired = raw.repair(&RepairOptions::default())?;
        if !repaired.report.repairs.is_empty() {
            let what: Vec<String> = repaired
                .report
                .repairs
                .iter()
                .map(|r| r.to_string())
                .collect();
            return Err(MeshError::new(MeshErrorKind::NeedsRepair(what.join("; "))));
        }
        Ok(repaired.mesh)
    }

    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Number of triangles.
    pub fn face_count(&self) -> usize {
        self.triangles.len()
    }

    /// Vertex positions.
    pub fn positions(&self) -> &[[f64; 3]] {
        &self.positions
    }

    /// Triangles, counter-clockwise seen from outside.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// Edges and components.
    pub fn topology(&self) -> &Topology {
        &self.topology
    }

    /// Number of unique edges.
    pub fn edge_count(&self) -> usize {
        self.topology.edges.len()
    }

    /// Euler characteristic V − E + F.
    pub fn euler_characteristic(&self) -> i64 {
        self.vertex_count() as i64 - self.edge_count() as i64 + self.face_count() as i64
    }

    /// The same connectivity with new positions (a rigid motion, a deformation, noise).
    ///
    /// Fails if the count differs or a coordinate is not finite. Orientation is kept as is: a
    /// reflection turns outward normals inward.
    pub fn with_positions(&self, positions: Vec<[f64; 3]>) -> Result<TriMesh> {
        if positions.len() != self.positions.len() {
            return Err(MeshError::new(MeshErrorKind::InvalidParameter(format!(
                "{} positions given for a mesh of {} vertices",
                positions.len(),
                self.positions.len()
            ))));
        }
        for (v, p) in positions.iter().enumerate() {
            crate::raw::check_finite(v, p, None)?;
        }
        Ok(TriMesh {
            positions,
            triangles: self.triangles.clone(),
            topology: self.topology.clone(),
        })
    }

    /// The mirror image through the plane x = 0: x → −x with every face's winding reversed, so
    /// that outward normals stay outward; the vertex numbering is kept. It has the mesh's metric
    /// (edge lengths, areas, the Laplacian) and the opposite sense of rotation in its tangent
    /// planes.
    pub fn mirror_image(&self) -> Result<TriMesh> {
        let positions = self.positions.iter().map(|p| [-p[0], p[1], p[2]]).collect();
        let triangles = self.triangles.iter().map(|t| [t[0], t[2], t[1]]).collect();
        TriMesh::new(positions, triangles)
    }

    /// Applies `f` to every position (see [`TriMesh::with_positions`]).
    pub fn map_positions(&self, mut f: impl FnMut([f64; 3]) -> [f64; 3]) -> Result<TriMesh> {
        self.with_positions(self.positions.iter().map(|&p| f(p)).collect())
    }

    /// For every vertex, its neighbours (one ring), as a compressed list: neighbours of `v` are
    /// `adj[start[v]..start[v + 1]]`.
    pub fn vertex_adjacency(&self) -> (Vec<usize>, Vec<u32>) {
        let n = self.vertex_count();
        let mut deg = vec![0usize; n + 1];
        for e in &self.topology.edges {
            deg[e[0] as usize] += 1;
            deg[e[1] as usize] += 1;
        }
        let mut start = vec![0usize; n + 1];
        for v in 0..n {
            start[v + 1] = start[v] + deg[v];
        }
        let mut fill = start.clone();
        let mut adj = vec![0u32; start[n]];
        for e in &self.topology.edges {
            adj[fill[e[0] as usize]] = e[1];
            fill[e[0] as usize] += 1;
            adj[fill[e[1] as usize]] = e[0];
            fill[e[1] as usize] += 1;
        }
        (start, adj)
    }
}
