//! Midpoint subdivision: every triangle split in four at its edge midpoints (for benchmarks at
//! larger sizes and for convergence tests). Positions are not smoothed.

use crate::error::Result;
use crate::mesh::TriMesh;

impl TriMesh {
    /// The mesh with every triangle split in four; vertex count V + E. The original vertices keep
    /// their numbers; edge `e` of [`Topology::edges`](crate::Topology::edges) becomes vertex
    /// `V + e`.
    ///
    /// ```
    /// let s = asmw_mesh::primitives::icosphere(1, 1.0).unwrap();
    /// let t = s.subdivide_midpoint().unwrap();
    /// assert_eq!(t.vertex_count(), s.vertex_count() + s.edge_count());
    /// assert_eq!(t.face_count(), 4 * s.face_count());
    /// ```
    pub fn subdivide_midpoint(&self) -> Result<TriMesh> {
        let nv = self.vertex_count() as u32;
        let mut p = self.positions.clone();
        p.extend(self.topology.edges.iter().map(|&[a, b]| {
            let (pa, pb) = (self.positions[a as usize], self.positions[b as usize]);
            [
                0.5 * (pa[0] + pb[0]),
                0.5 * (pa[1] + pb[1]),
                0.5 * (pa[2] + pb[2]),
            ]
        }));
        let mut t = Vec::with_capacity(4 * self.face_count());
        for (f, tri) in self.triangles.iter().enumerate() {
            // Midpoint opposite corner k.
            let m = self.topology.face_edges[f].map(|e| nv + e);
            let [a, b, c] = *tri;
            t.push([a, m[2], m[1]]);
            t.push([b, m[0], m[2]]);
            t.push([c, m[1], m[0]]);
            t.push([m[0], m[1], m[2]]);
        }
        TriMesh::new(p, t)
    }
}
