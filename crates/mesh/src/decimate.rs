//! Decimation by shortest-edge collapse onto a subset of the vertices: a coarse copy of a mesh
//! whose vertices are some of the original ones (not moved), with, for every original vertex,
//! the coarse vertex its region was collapsed into. What a coarse-to-fine pipeline needs to
//! carry functions sampled on the fine mesh to the coarse one and maps back.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use crate::error::Result;
use crate::geometry::{cross, dot, sub};
use crate::mesh::TriMesh;

/// A decimated mesh and how it relates to the original.
#[derive(Debug, Clone, PartialEq)]
pub struct Decimated {
    /// The coarse mesh (consistently oriented like the original; closed components still face
    /// outward).
    pub mesh: TriMesh,
    /// For every coarse vertex, the original vertex it is (same position), ascending.
    pub kept: Vec<u32>,
    /// For every original vertex, the coarse vertex it was collapsed into (a kept vertex: its own
    /// coarse number). Each coarse vertex's region is connected on the original mesh.
    pub cluster: Vec<u32>,
}

/// An edge offered for collapse, shortest first.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Offer {
    length: f64,
    a: u32,
    b: u32,
}

impl Eq for Offer {}

impl Ord for Offer {
    fn cmp(&self, other: &Self) -> Ordering {
        // BinaryHeap is a max-heap: the shortest edge must compare greatest.
        other
            .length
            .total_cmp(&self.length)
            .then_with(|| (other.a, other.b).cmp(&(self.a, self.b)))
    }
}

impl PartialOrd for Offer {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// The collapse state: faces (with alive flags), each vertex's faces, cluster sizes.
struct Collapser<'m> {
    p: &'m [[f64; 3]],
    faces: Vec<[u32; 3]>,
    face_alive: Vec<bool>,
    vertex_faces: Vec<Vec<u32>>,
    alive: Vec<bool>,
    boundary: Vec<bool>,
    parent: Vec<u32>,
    size: Vec<u32>,
}

/// The distance between two points.
fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = sub(a, b);
    dot(d, d).sqrt()
}

impl Collapser<'_> {
    fn normal(&self, t: [u32; 3]) -> [f64; 3] {
        let [a, b, c] = t.map(|i| self.p[i as usize]);
        cross(sub(b, a), sub(c, a))
    }

    /// The distinct neighbours of `v`.
    fn neighbours(&self, v: u32) -> Vec<u32> {
        let mut n: Vec<u32> = self.vertex_faces[v as usize]
            .iter()
            .flat_map(|&f| self.faces[f as usize])
            .filter(|&w| w != v)
            .collect();
        n.sort_unstable();
        n.dedup();
        n
    }

    /// Whether `b` can be collapsed into its neighbour `a`: neither on the boundary, the link
    /// condition (their common neighbours are exactly the two vertices opposite the edge, so
    /// the result stays a manifold), every vertex keeps at least three neighbours, and no face around
    /// `b` turns over or degenerates when `b` moves to `a`.
    fn can_collapse(&self, b: u32, a: u32) -> bool {
        if self.boundary[a as usize] || self.boundary[b as usize] {
            return false;
        }
        let (na, nb) = (self.neighbours(a), self.neighbours(b));
        if na.binary_search(&b).is_err() {
            return false;
        }
        let common: Vec<u32> = na
            .iter()
            .copied()
            .filter(|w| nb.binary_search(w).is_ok())
            .collect();
        let shared = self.vertex_faces[b as usize]
            .iter()
            .filter(|&&f| self.faces[f as usize].contains(&a))
            .count();
        // After the collapse `a` has |na| + |nb| - 4 neighbours and each vertex opposite the
        // edge one fewer: both must keep at least three.
        if shared != 2
            || common.len() != 2
            || na.len() + nb.len() < 4 + 3
            || common.iter().any(|&w| self.neighbours(w).len() <= 3)
        {
            return false;
        }
        for &f in &self.vertex_faces[b as usize] {
            let t = self.faces[f as usize];
            if t.contains(&a) {
                continue;
            }
            let old = self.normal(t);
            let new = self.normal(t.map(|x| if x == b { a } else { x }));
            let (lo, ln) = (dot(old, old).sqrt(), dot(new, new).sqrt());
            // Kept only if turned by less than about 78 degrees and not shrunk to a sliver
            // (written so that a NaN refuses the collapse).
            let upright = dot(old, new) > 0.2 * lo * ln && ln > 1e-3 * lo;
            if !upright {
                return false;
            }
        }
        true
    }

    /// Collapses `b` into `a`; the new edges around `a` are offered to `heap`.
    fn collapse(&mut self, b: u32, a: u32, heap: &mut BinaryHeap<Offer>) {
        let faces_b = std::mem::take(&mut self.vertex_faces[b as usize]);
        for f in faces_b {
            let t = &mut self.faces[f as usize];
            if t.contains(&a) {
                self.face_alive[f as usize] = false;
                for x in *t {
                    if x != b {
                        self.vertex_faces[x as usize].retain(|&g| g != f);
                    }
                }
            } else {
                for x in t.iter_mut() {
                    if *x == b {
                        *x = a;
                    }
                }
                self.vertex_faces[a as usize].push(f);
            }
        }
        self.alive[b as usize] = false;
        self.parent[b as usize] = a;
        self.size[a as usize] += self.size[b as usize];
        for w in self.neighbours(a) {
            heap.push(Offer {
                length: distance(self.p[a as usize], self.p[w as usize]),
                a: a.min(w),
                b: a.max(w),
            });
        }
    }

    fn root(&self, mut v: u32) -> u32 {
        while self.parent[v as usize] != v {
            v = self.parent[v as usize];
        }
        v
    }
}

impl TriMesh {
    /// A copy with at most about `vertices` vertices, by collapsing the shortest edges first,
    /// each onto one of its ends (the end whose region holds more original vertices stays):
    /// the coarse vertices are original vertices at their original positions. A collapse is
    /// made only where the mesh stays a consistently oriented manifold (the link condition, no
    /// face turned over or degenerate) and never at a boundary vertex, so the result can keep
    /// more vertices than asked (a mesh with boundaries keeps all its boundary vertices).
    /// `vertices` at or above the vertex count gives the mesh itself.
    ///
    /// ```
    /// let s = asmw_mesh::primitives::icosphere(3, 1.0).unwrap();
    /// let d = s.decimate(100).unwrap();
    /// assert!(d.mesh.vertex_count() <= 100);
    /// assert_eq!(d.mesh.euler_characteristic(), 2);
    /// assert_eq!(d.cluster.len(), s.vertex_count());
    /// ```
    pub fn decimate(&self, vertices: usize) -> Result<Decimated> {
        let n = self.vertex_count();
        let p = &self.positions;
        let mut boundary = vec![false; n];
        for (e, &[a, b]) in self.topology.edges.iter().enumerate() {
            if self.topology.is_boundary_edge(e) {
                boundary[a as usize] = true;
                boundary[b as usize] = true;
            }
        }
        let mut vertex_faces = vec![Vec::new(); n];
        for (f, t) in self.triangles.iter().enumerate() {
            for &x in t {
                vertex_faces[x as usize].push(f as u32);
            }
        }
        let mut c = Collapser {
            p,
            faces: self.triangles.clone(),
            face_alive: vec![true; self.face_count()],
            vertex_faces,
            alive: vec![true; n],
            boundary,
            parent: (0..n as u32).collect(),
            size: vec![1; n],
        };
        let mut heap: BinaryHeap<Offer> = self
            .topology
            .edges
            .iter()
            .map(|&[a, b]| Offer {
                length: distance(p[a as usize], p[b as usize]),
                a,
                b,
            })
            .collect();
        let mut count = n;
        while count > vertices {
            let Some(Offer { a, b, .. }) = heap.pop() else {
                break;
            };
            if !(c.alive[a as usize] && c.alive[b as usize]) {
                continue;
            }
            // The smaller region goes into the larger.
            let (from, onto) = if c.size[b as usize] <= c.size[a as usize] {
                (b, a)
            } else {
                (a, b)
            };
            if c.can_collapse(from, onto) {
                c.collapse(from, onto, &mut heap);
                count -= 1;
            } else if c.can_collapse(onto, from) {
                c.collapse(onto, from, &mut heap);
                count -= 1;
            }
        }
        let mut index = vec![u32::MAX; n];
        let mut kept = Vec::with_capacity(count);
        for (v, _) in c.alive.iter().enumerate().filter(|(_, &a)| a) {
            index[v] = kept.len() as u32;
            kept.push(v as u32);
        }
        let cluster = (0..n as u32).map(|v| index[c.root(v) as usize]).collect();
        let positions = kept.iter().map(|&v| p[v as usize]).collect();
        let triangles = c
            .faces
            .iter()
            .zip(&c.face_alive)
            .filter(|(_, &alive)| alive)
            .map(|(t, _)| t.map(|x| index[x as usize]))
            .collect();
        Ok(Decimated {
            mesh: TriMesh::new(positions, triangles)?,
            kept,
            cluster,
        })
    }
}
