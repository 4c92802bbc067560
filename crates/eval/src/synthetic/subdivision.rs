//! Closed quad meshes carrying per-vertex attributes, and Catmull–Clark subdivision of them.
//!
//! Attributes are subdivided with the same (connectivity-only) stencils as positions, so bone
//! weights stay convex combinations and two meshes of one connectivity stay of one connectivity.

use std::collections::HashMap;

/// A closed quad mesh whose vertices carry `dim` attributes (positions first, then any others).
#[derive(Debug, Clone)]
pub(crate) struct QuadMesh {
    /// Attributes per vertex, `dim` consecutive values each.
    pub attrs: Vec<f64>,
    /// Attributes per vertex.
    pub dim: usize,
    /// Quads, counter-clockwise seen from outside.
    pub quads: Vec<[usize; 4]>,
}

impl QuadMesh {
    pub fn vertex_count(&self) -> usize {
        self.attrs.len() / self.dim
    }

    pub fn attr(&self, v: usize) -> &[f64] {
        &self.attrs[v * self.dim..(v + 1) * self.dim]
    }

    pub fn position(&self, v: usize) -> [f64; 3] {
        let a = self.attr(v);
        [a[0], a[1], a[2]]
    }

    /// One Catmull–Clark step (the mesh must be closed: every edge in two quads).
    pub fn catmull_clark(&self) -> QuadMesh {
        let (nv, d) = (self.vertex_count(), self.dim);
        let mut edge_of: HashMap<(usize, usize), usize> = HashMap::new();
        let mut edges: Vec<(usize, usize)> = Vec::new();
        let mut edge_faces: Vec<Vec<usize>> = Vec::new();
        for (f, q) in self.quads.iter().enumerate() {
            for i in 0..4 {
                let (a, b) = (q[i], q[(i + 1) % 4]);
                let key = (a.min(b), a.max(b));
                let e = *edge_of.entry(key).or_insert_with(|| {
                    edges.push(key);
                    edge_faces.push(Vec::new());
                    edges.len() - 1
                });
                edge_faces[e].push(f);
            }
        }
        let (ne, nf) = (edges.len(), self.quads.len());
        let mut out = vec![0.0; (nv + ne + nf) * d];
        // Face points.
        for (f, q) in self.quads.iter().enumerate() {
            let dst = (nv + ne + f) * d;
            for &v in q {
                for c in 0..d {
                    out[dst + c] += 0.25 * self.attrs[v * d + c];
                }
            }
        }
        // Edge points: the mean of the edge's ends and its two face points.
        let mut valence = vec![0usize; nv];
        let mut edge_mid_sum = vec![0.0; nv * d];
        let mut face_sum = vec![0.0; nv * d];
        let mut faces_at = vec![0usize; nv];
        for (e, &(a, b)) in edges.iter().enumerate() {
            let dst = (nv + e) * d;
            for c in 0..d {
                let (xa, xb) = (self.attrs[a * d + c], self.attrs[b * d + c]);
                let fp: f64 = edge_faces[e]
                    .iter()
                    .map(|&f| out[(nv + ne + f) * d + c])
                    .sum();
                out[dst + c] = (xa + xb + fp) / (2 + edge_faces[e].len()) as f64;
                edge_mid_sum[a * d + c] += 0.5 * (xa + xb);
                edge_mid_sum[b * d + c] += 0.5 * (xa + xb);
            }
            valence[a] += 1;
            valence[b] += 1;
        }
        for (f, q) in self.quads.iter().enumerate() {
            for &v in q {
                faces_at[v] += 1;
                for c in 0..d {
                    face_sum[v * d + c] += out[(nv + ne + f) * d + c];
                }
            }
        }
        // Vertex points: (F + 2R + (n − 3) P) / n.
        for v in 0..nv {
            let n = valence[v] as f64;
            for c in 0..d {
                let f = face_sum[v * d + c] / faces_at[v] as f64;
                let r = edge_mid_sum[v * d + c] / n;
                out[v * d + c] = (f + 2.0 * r + (n - 3.0) * self.attrs[v * d + c]) / n;
            }
        }
        let mut quads = Vec::with_capacity(4 * nf);
        for (f, q) in self.quads.iter().enumerate() {
            let e = |i: usize| {
                let (a, b) = (q[i % 4], q[(i + 1) % 4]);
                nv + edge_of[&(a.min(b), a.max(b))]
            };
            let fp = nv + ne + f;
            for (i, &v) in q.iter().enumerate() {
                quads.push([v, e(i), fp, e(i + 3)]);
            }
        }
        QuadMesh {
            attrs: out,
            dim: d,
            quads,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube() -> QuadMesh {
        let mut attrs = Vec::new();
        for i in 0..8 {
            attrs.extend([
                (i & 1) as f64 * 2.0 - 1.0,
                ((i >> 1) & 1) as f64 * 2.0 - 1.0,
                ((i >> 2) & 1) as f64 * 2.0 - 1.0,
                1.0,
            ]);
        }
        // Outward, counter-clockwise: −x, +x, −y, +y, −z, +z.
        let quads = vec![
            [0, 4, 6, 2],
            [1, 3, 7, 5],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 2, 3, 1],
            [4, 5, 7, 6],
        ];
        QuadMesh {
            attrs,
            dim: 4,
            quads,
        }
    }

    #[test]
    fn cube_step_has_the_textbook_counts_and_vertex_point() {
        let s = cube().catmull_clark();
        assert_eq!(s.vertex_count(), 8 + 12 + 6);
        assert_eq!(s.quads.len(), 24);
        // The corner (1,1,1) has valence 3: face points average F = (1/3,1/3,1/3), edge
        // midpoints average R = (2/3,2/3,2/3), so (F + 2R)/3 = 5/9 on every axis.
        let p = s.position(7);
        for x in p {
            assert!((x - 5.0 / 9.0).abs() < 1e-15, "{p:?}");
        }
        // A constant attribute stays constant (affine stencils).
        for v in 0..s.vertex_count() {
            assert!((s.attr(v)[3] - 1.0).abs() < 1e-15);
        }
        // Closed, two quads per edge, Euler characteristic 2.
        let mut count: HashMap<(usize, usize), usize> = HashMap::new();
        for q in &s.quads {
            for i in 0..4 {
                let (a, b) = (q[i], q[(i + 1) % 4]);
                *count.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
        assert!(count.values().all(|&c| c == 2));
        let chi = s.vertex_count() as i64 - count.len() as i64 + s.quads.len() as i64;
        assert_eq!(chi, 2);
    }
}
