//! Validation and repair of a [`RawMesh`] into a [`TriMesh`], with a report of every change.

use std::collections::VecDeque;
use std::fmt;

use crate::disjoint_sets::DisjointSets;
use crate::error::{MeshError, MeshErrorKind, Result};
use crate::geometry::{cross, dot, sub};
use crate::mesh::{Topology, TriMesh, NO_FACE};
use crate::raw::RawMesh;

/// What validation may do.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RepairOptions {
    /// Split non-manifold edges and vertices (each fan of faces gets its own copy of the vertex;
    /// faces beyond the second on an edge go to their own copies) and cut non-orientable
    /// components along the edges where orientation cannot be made consistent (the vertices
    /// there duplicated). Every copy maps back to its file vertex. Default: `true`; `false`
    /// ([`RepairOptions::strict`]) refuses such meshes.
    pub split_topology: bool,
    /// With `split_topology` off: go on (with a warning, the mesh left non-manifold) when an
    /// edge has more than two faces or a vertex more than one fan, instead of refusing.
    pub allow_non_manifold: bool,
    /// Flip closed components whose signed volume is negative. Default: `true`.
    pub orient_outward: bool,
}

impl Default for RepairOptions {
    fn default() -> Self {
        RepairOptions {
            split_topology: true,
            allow_non_manifold: false,
            orient_outward: true,
        }
    }
}

impl RepairOptions {
    /// Check, do not change the topology: non-manifold and non-orientable meshes are refused
    /// (the CLI's `--strict`). Degenerate, duplicate and unreferenced elements are still removed
    /// and orientation still made consistent.
    pub fn strict() -> Self {
        RepairOptions {
            split_topology: false,
            ..Default::default()
        }
    }
}

/// A change made to the input. Face and vertex numbers are the file's (0-based).
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub enum Repair {
    /// Faces naming one vertex twice, removed.
    RepeatedIndexFaces {
        /// How many triangles.
        count: usize,
        /// The first such face.
        first_face: u32,
    },
    /// Faces of (numerically) zero area, removed.
    ZeroAreaFaces {
        /// How many triangles.
        count: usize,
        /// The first such face.
        first_face: u32,
    },
    /// Non-manifold edges and vertices split: each fan of faces got its own copy of a vertex.
    SplitNonManifold {
        /// Edges that had more than two faces.
        edges: usize,
        /// Vertices split (bow-ties and the ends of those edges).
        vertices: usize,
        /// Vertex copies added.
        copies: usize,
        /// The first vertex split (file numbering).
        first_vertex: u32,
    },
    /// Non-orientable components cut along edges where orientation could not be made
    /// consistent, the vertices there duplicated.
    CutNonOrientable {
        /// Edges cut.
        edges: usize,
        /// A face next to the first cut (file numbering).
        first_face: u32,
    },
    /// Faces with the same three vertices as an earlier face, removed.
    DuplicateFaces {
        /// How many triangles.
        count: usize,
        /// The first such face.
        first_face: u32,
    },
    /// Vertices used by no face, removed (outputs give them no value).
    UnreferencedVertices {
        /// How many vertices.
        count: usize,
        /// The first such vertex.
        first_vertex: u32,
    },
    /// Faces flipped to agree with their neighbours.
    InconsistentOrientation {
        /// Component number in the repaired mesh.
        component: usize,
        /// How many faces were flipped.
        faces: usize,
    },
    /// A closed component facing inward (negative volume), flipped whole.
    ReorientedOutward {
        /// Component number in the repaired mesh.
        component: usize,
        /// Its face count.
        faces: usize,
    },
}

impl fmt::Display for Repair {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Repair::RepeatedIndexFaces { count, first_face } => write!(
                f,
                "removed {count} triangle(s) with a repeated vertex index (first: face {first_face})"
            ),
            Repair::ZeroAreaFaces { count, first_face } => write!(
                f,
                "removed {count} zero-area triangle(s) (first: face {first_face})"
            ),
            Repair::DuplicateFaces { count, first_face } => write!(
                f,
                "removed {count} duplicate triangle(s) (first: face {first_face})"
            ),
            Repair::SplitNonManifold {
                edges,
                vertices,
                copies,
                first_vertex,
            } => write!(
                f,
                "split {vertices} non-manifold vertex/vertices ({edges} edge(s) with more than two faces), {copies} vertex copies added in all, one per extra fan of faces (first: vertex {first_vertex}; outputs keep the file's numbering, the copy in the largest fan speaking for the file vertex)"
            ),
            Repair::CutNonOrientable { edges, first_face } => write!(
                f,
                "cut a non-orientable component along {edges} edge(s) where orientation could not be made consistent, duplicating the vertices there (first: next to face {first_face})"
            ),
            Repair::UnreferencedVertices {
                count,
                first_vertex,
            } => write!(
                f,
                "removed {count} unreferenced vertex/vertices (first: vertex {first_vertex})"
            ),
            Repair::InconsistentOrientation { component, faces } => write!(
                f,
                "flipped {faces} face(s) of component {component} to a consistent orientation"
            ),
            Repair::ReorientedOutward { component, faces } => write!(
                f,
                "closed component {component} faced inward: flipped all its {faces} faces"
            ),
        }
    }
}

/// Something suspicious that was left as it is.
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub enum Warning {
    /// Edges with more than two faces (only with `allow_non_manifold`).
    NonManifoldEdges {
        /// How many.
        count: usize,
        /// The first one, file numbering.
        first: [u32; 2],
    },
    /// Vertices whose faces form several fans (only with `allow_non_manifold`).
    NonManifoldVertices {
        /// How many.
        count: usize,
        /// The first one, file numbering.
        first: u32,
    },
    /// A binary file holds more bytes than its header accounts for.
    TrailingBytes {
        /// How many bytes were left unread.
        bytes: u64,
    },
    /// Distinct vertices at exactly the same position (seams, unwelded exports).
    CoincidentVertices {
        /// Number of vertices that repeat an earlier position.
        count: usize,
        /// The first pair, file numbering.
        first: [u32; 2],
    },
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Warning::NonManifoldEdges { count, first } => write!(
                f,
                "{count} non-manifold edge(s) (first: ({}, {}))",
                first[0], first[1]
            ),
            Warning::NonManifoldVertices { count, first } => {
                write!(f, "{count} non-manifold vertex/vertices (first: {first})")
            }
            Warning::TrailingBytes { bytes } => write!(
                f,
                "{bytes} byte(s) after the last element the header announces were ignored"
            ),
            Warning::CoincidentVertices { count, first } => write!(
                f,
                "{count} vertex/vertices at the position of another (first: {} and {}); they are not welded",
                first[0], first[1]
            ),
        }
    }
}

/// Every change and warning, and the maps back to the file's numbering.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RepairReport {
    /// Changes made, in the order made.
    pub repairs: Vec<Repair>,
    /// Problems noticed and left.
    pub warnings: Vec<Warning>,
    /// For each mesh vertex, its number in the file.
    pub original_vertex: Vec<u32>,
    /// For each mesh triangle, the file face it came from.
    pub original_face: Vec<u32>,
    /// Vertex count of the file.
    pub file_vertex_count: usize,
    /// Face (polygon) count of the file.
    pub file_face_count: usize,
}

impl RepairReport {
    /// For each file vertex, its mesh vertex, or `None` if it was removed. A file vertex split
    /// into copies (non-manifold or along a non-orientable cut) is represented by the copy in
    /// its largest fan of faces, which is always its first copy in mesh order.
    pub fn file_to_mesh(&self) -> Vec<Option<u32>> {
        let mut map = vec![None; self.file_vertex_count];
        for (m, &f) in self.original_vertex.iter().enumerate() {
            map[f as usize].get_or_insert(m as u32);
        }
        map
    }

    /// File vertices with no mesh vertex (removed as unreferenced). Copies made by splitting
    /// add mesh vertices, so this is not the difference of the two counts.
    pub fn removed_vertex_count(&self) -> usize {
        self.file_to_mesh().iter().filter(|m| m.is_none()).count()
    }

    /// All repairs and warnings as sentences.
    pub fn messages(&self) -> Vec<String> {
        self.repairs
            .iter()
            .map(|r| r.to_string())
            .chain(self.warnings.iter().map(|w| format!("warning: {w}")))
            .collect()
    }
}

/// A repaired mesh and what was done to it.
#[derive(Debug, Clone, PartialEq)]
pub struct Repaired {
    /// The mesh.
    pub mesh: TriMesh,
    /// What was changed.
    pub report: RepairReport,
}

/// Twice the area below `1e-12` × (longest edge)² counts as zero: the triangle is a needle or a
/// point, with aspect ratio beyond 10¹².
const ZERO_AREA_RATIO: f64 = 1e-12;

fn is_zero_area(p: [f64; 3], q: [f64; 3], r: [f64; 3]) -> bool {
    let u = sub(q, p);
    let v = sub(r, p);
    let w = sub(r, q);
    let c = cross(u, v);
    let twice_area = dot(c, c).sqrt();
    let longest = dot(u, u).max(dot(v, v)).max(dot(w, w));
    // NaN counts as zero.
    twice_area.partial_cmp(&(ZERO_AREA_RATIO * longest)) != Some(std::cmp::Ordering::Greater)
}

struct Counter {
    count: usize,
    first: u32,
}

impl Counter {
    fn new() -> Self {
        Counter { count: 0, first: 0 }
    }
    fn hit(&mut self, id: u32) {
        if self.count == 0 {
            self.first = id;
        }
        self.count += 1;
    }
}

impl RawMesh {
    /// Validates and repairs this soup into a [`TriMesh`]: see the crate docs for the steps.
    ///
    /// ```
    /// use asmw_mesh::{RawMesh, RepairOptions, Repair};
    /// // Two triangles of a square, the second one flipped, plus an unused vertex.
    /// let raw = RawMesh::new(
    ///     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0], [5.0, 5.0, 5.0]],
    ///     vec![[0, 1, 2], [0, 3, 2]],
    /// ).unwrap();
    /// let fixed = raw.repair(&RepairOptions::default()).unwrap();
    /// assert_eq!(fixed.mesh.vertex_count(), 4);
    /// assert_eq!(fixed.report.repairs.len(), 2);
    /// ```
    pub fn repair(&self, opts: &RepairOptions) -> Result<Repaired> {
        let nv = self.positions.len();
        if nv == 0 {
            return Err(MeshError::new(MeshErrorKind::Empty("no vertices".into())));
        }
        let mut repairs = Vec::new();
        let mut warnings = Vec::new();
        if self.trailing_bytes > 0 {
            warnings.push(Warning::TrailingBytes {
                bytes: self.trailing_bytes,
            });
        }

        // 1. Faces: repeated indices, zero area, duplicates.
        let mut repeated = Counter::new();
        let mut zero = Counter::new();
        let mut duplicate = Counter::new();
        let mut candidates: Vec<([u32; 3], u32)> = Vec::with_capacity(self.triangles.len());
        for (t, tri) in self.triangles.iter().enumerate() {
            let face = self.triangle_face.get(t).copied().unwrap_or(t as u32);
            let [a, b, c] = *tri;
            if a == b || b == c || a == c {
                repeated.hit(face);
                continue;
            }
            let p = &self.positions;
            if is_zero_area(p[a as usize], p[b as usize], p[c as usize]) {
                zero.hit(face);
                continue;
            }
            let mut key = *tri;
            key.sort_unstable();
            candidates.push((key, t as u32));
        }
        // Duplicates: equal sorted corner sets; the first in file order is kept.
        candidates.sort_unstable();
        let mut keep = Vec::with_capacity(candidates.len());
        let mut dup_faces = Vec::new();
        for (i, &(key, t)) in candidates.iter().enumerate() {
            if i > 0 && candidates[i - 1].0 == key {
                dup_faces.push(self.triangle_face.get(t as usize).copied().unwrap_or(t));
            } else {
                keep.push(t as usize);
            }
        }
        drop(candidates);
        keep.sort_unstable();
        if let Some(&first) = dup_faces.iter().min() {
            duplicate.count = dup_faces.len();
            duplicate.first = first;
        }
        for (c, make) in [(&repeated, 0u8), (&zero, 1), (&duplicate, 2)] {
            if c.count > 0 {
                repairs.push(match make {
                    0 => Repair::RepeatedIndexFaces {
                        count: c.count,
                        first_face: c.first,
                    },
                    1 => Repair::ZeroAreaFaces {
                        count: c.count,
                        first_face: c.first,
                    },
                    _ => Repair::DuplicateFaces {
                        count: c.count,
                        first_face: c.first,
                    },
                });
            }
        }
        if keep.is_empty() {
            return Err(MeshError::new(MeshErrorKind::Empty(format!(
                "none of the {} triangle(s) is usable (degenerate or duplicate)",
                self.triangles.len()
            ))));
        }

        // 2. Unreferenced vertices; the kept ones stay in file order.
        let mut new_id = vec![u32::MAX; nv];
        for &t in &keep {
            for &v in &self.triangles[t] {
                new_id[v as usize] = 0;
            }
        }
        let mut original_vertex = Vec::with_capacity(nv);
        let mut unreferenced = Counter::new();
        for (v, id) in new_id.iter_mut().enumerate() {
            if *id == 0 {
                *id = original_vertex.len() as u32;
                original_vertex.push(v as u32);
            } else {
                unreferenced.hit(v as u32);
            }
        }
        if unreferenced.count > 0 {
            repairs.push(Repair::UnreferencedVertices {
                count: unreferenced.count,
                first_vertex: unreferenced.first,
            });
        }
        let positions: Vec<[f64; 3]> = original_vertex
            .iter()
            .map(|&v| self.positions[v as usize])
            .collect();
        let mut triangles: Vec<[u32; 3]> = keep
            .iter()
            .map(|&t| self.triangles[t].map(|v| new_id[v as usize]))
            .collect();
        let original_face: Vec<u32> = keep
            .iter()
            .map(|&t| self.triangle_face.get(t).copied().unwrap_or(t as u32))
            .collect();
        drop(keep);
        let nf = triangles.len();
        let mut positions = positions;

        // 2b. Non-manifold and non-orientable parts: split into copies of their vertices.
        if opts.split_topology {
            let mut copy_of = Vec::new();
            let split = crate::split::split_defects(&mut triangles, positions.len(), &mut copy_of)?;
            for &c in &copy_of {
                positions.push(positions[c as usize]);
                original_vertex.push(original_vertex[c as usize]);
            }
            let file = |v: Option<u32>| v.map_or(0, |v| original_vertex[v as usize]);
            if split.non_manifold_vertices > 0 || split.non_manifold_edges > 0 {
                repairs.push(Repair::SplitNonManifold {
                    edges: split.non_manifold_edges,
                    vertices: split.non_manifold_vertices,
                    copies: split.copies,
                    first_vertex: file(split.first_vertex),
                });
            }
            if split.cut_edges > 0 {
                repairs.push(Repair::CutNonOrientable {
                    edges: split.cut_edges,
                    first_face: split
                        .first_cut_face
                        .map_or(0, |f| original_face[f as usize]),
                });
            }
        }

        // 3. Edges.
        let (edges, edge_faces, edge_face_count, mut face_edges) = build_edges(&triangles);
        let nonmanifold: Vec<usize> = (0..edges.len())
            .filter(|&e| edge_face_count[e] > 2)
            .collect();
        if let Some(&e) = nonmanifold.first() {
            let [a, b] = edges[e].map(|v| original_vertex[v as usize]);
            if !opts.allow_non_manifold {
                return Err(MeshError::new(MeshErrorKind::NonManifoldEdge {
                    v0: a,
                    v1: b,
                    faces: edge_face_count[e] as usize,
                }));
            }
            warnings.push(Warning::NonManifoldEdges {
                count: nonmanifold.len(),
                first: [a, b],
            });
        }
        let manifold_pair = |e: usize| edge_face_count[e] == 2;

        // 4. Non-manifold vertices: corners around a vertex joined across manifold edges.
        {
            let mut fans = DisjointSets::new(3 * nf);
            let corner = |f: u32, v: u32, tris: &[[u32; 3]]| -> u32 {
                let t = tris[f as usize];
                let k = if t[0] == v {
                    0
                } else if t[1] == v {
                    1
                } else {
                    2
                };
                3 * f + k
            };
            for e in 0..edges.len() {
                if !manifold_pair(e) {
                    continue;
                }
                let [f, g] = edge_faces[e];
                for v in edges[e] {
                    fans.union(corner(f, v, &triangles), corner(g, v, &triangles));
                }
            }
            // Every fan has exactly one root corner: count the roots per vertex.
            let mut fan_count = vec![0u32; positions.len()];
            for c in 0..3 * nf as u32 {
                if fans.find(c) == c {
                    fan_count[triangles[(c / 3) as usize][(c % 3) as usize] as usize] += 1;
                }
            }
            let mut bad = Counter::new();
            let mut first_fans = 0;
            for (v, &k) in fan_count.iter().enumerate() {
                if k > 1 {
                    if bad.count == 0 {
                        first_fans = k as usize;
                    }
                    bad.hit(original_vertex[v]);
                }
            }
            if bad.count > 0 {
                if !opts.allow_non_manifold {
                    return Err(MeshError::new(MeshErrorKind::NonManifoldVertex {
                        vertex: bad.first,
                        fans: first_fans,
                    }));
                }
                warnings.push(Warning::NonManifoldVertices {
                    count: bad.count,
                    first: bad.first,
                });
            }
        }

        // 5. Consistent orientation per component (breadth-first over manifold edges).
        let mut face_component = vec![u32::MAX; nf];
        let mut flip = vec![false; nf];
        let mut components = 0usize;
        let mut component_faces: Vec<Vec<u32>> = Vec::new();
        let mut queue = VecDeque::new();
        // Direction of edge e in face f as stored: true if it runs edges[e][0] -> edges[e][1].
        let runs_forward =
            |f: usize, k: usize, tris: &[[u32; 3]], a: u32| -> bool { tris[f][(k + 1) % 3] == a };
        for seed in 0..nf {
            if face_component[seed] != u32::MAX {
                continue;
            }
            let comp = components;
            components += 1;
            face_component[seed] = comp as u32;
            let mut members = vec![seed as u32];
            queue.push_back(seed);
            while let Some(f) = queue.pop_front() {
                for k in 0..3 {
                    let e = face_edges[f][k] as usize;
                    if !manifold_pair(e) {
                        continue;
                    }
                    let [f0, f1] = edge_faces[e];
                    let g = if f0 as usize == f { f1 } else { f0 } as usize;
                    let kg = (0..3)
                        .find(|&j| face_edges[g][j] as usize == e)
                        .unwrap_or(0);
                    let a = edges[e][0];
                    let df = runs_forward(f, k, &triangles, a) ^ flip[f];
                    // g must run the edge the other way.
                    let want_flip_g = runs_forward(g, kg, &triangles, a) == df;
                    if face_component[g] == u32::MAX {
                        face_component[g] = comp as u32;
                        flip[g] = want_flip_g;
                        members.push(g as u32);
                        queue.push_back(g);
                    } else if flip[g] != want_flip_g {
                        return Err(MeshError::new(MeshErrorKind::NonOrientable {
                            component: comp,
                            face: original_face[g] as usize,
                        }));
                    }
                }
            }
            let flipped = members.iter().filter(|&&f| flip[f as usize]).count();
            if 2 * flipped > members.len() {
                for &f in &members {
                    flip[f as usize] = !flip[f as usize];
                }
            }
            let flipped = flipped.min(members.len() - flipped);
            if flipped > 0 {
                repairs.push(Repair::InconsistentOrientation {
                    component: comp,
                    faces: flipped,
                });
            }
            component_faces.push(members);
        }

        // 6. Closed components face outward.
        let mut component_closed = vec![true; components];
        for e in 0..edges.len() {
            if edge_face_count[e] < 2 {
                component_closed[face_component[edge_faces[e][0] as usize] as usize] = false;
            }
        }
        for (comp, members) in component_faces.iter().enumerate() {
            if !(opts.orient_outward && component_closed[comp]) {
                continue;
            }
            let o = positions[triangles[members[0] as usize][0] as usize];
            let mut volume = 0.0;
            for &f in members {
                let t = triangles[f as usize];
                let (mut p1, mut p2) = (t[1], t[2]);
                if flip[f as usize] {
                    std::mem::swap(&mut p1, &mut p2);
                }
                let a = sub(positions[t[0] as usize], o);
                let b = sub(positions[p1 as usize], o);
                let c = sub(positions[p2 as usize], o);
                volume += dot(a, cross(b, c));
            }
            if volume < 0.0 {
                for &f in members {
                    flip[f as usize] = !flip[f as usize];
                }
                repairs.push(Repair::ReorientedOutward {
                    component: comp,
                    faces: members.len(),
                });
            }
        }
        for f in 0..nf {
            if flip[f] {
                triangles[f].swap(1, 2);
                face_edges[f].swap(1, 2);
            }
        }

        // 7. Boundary loops.
        let mut loops = DisjointSets::new(positions.len());
        let mut on_boundary = vec![false; positions.len()];
        for e in 0..edges.len() {
            if edge_face_count[e] == 1 {
                let [a, b] = edges[e];
                loops.union(a, b);
                on_boundary[a as usize] = true;
                on_boundary[b as usize] = true;
            }
        }
        let boundary_loops = (0..positions.len() as u32)
            .filter(|&v| on_boundary[v as usize] && loops.find(v) == v)
            .count();

        // 8. Coincident vertices.
        let mut keyed: Vec<([u64; 3], u32)> = positions
            .iter()
            .enumerate()
            // +0.0 and -0.0 are one position.
            .map(|(v, p)| (p.map(|c| (c + 0.0).to_bits()), v as u32))
            .collect();
        keyed.sort_unstable();
        let mut coincident = Counter::new();
        let mut coincident_first = [0u32; 2];
        let mut run_start = 0;
        for i in 1..keyed.len() {
            // Copies made by splitting share their vertex's position by construction.
            let copies = original_vertex[keyed[i].1 as usize]
                == original_vertex[keyed[run_start].1 as usize];
            if keyed[i].0 == keyed[run_start].0 && copies {
                continue;
            }
            if keyed[i].0 == keyed[run_start].0 {
                if coincident.count == 0 {
                    coincident_first = [
                        original_vertex[keyed[run_start].1 as usize],
                        original_vertex[keyed[i].1 as usize],
                    ];
                }
                coincident.hit(keyed[i].1);
            } else {
                run_start = i;
            }
        }
        if coincident.count > 0 {
            warnings.push(Warning::CoincidentVertices {
                count: coincident.count,
                first: coincident_first,
            });
        }

        let topology = Topology {
            edges,
            edge_faces,
            face_edges,
            face_component,
            components,
            boundary_loops,
            component_closed,
        };
        Ok(Repaired {
            mesh: TriMesh {
                positions,
                triangles,
                topology,
            },
            report: RepairReport {
                repairs,
                warnings,
                original_vertex,
                original_face,
                file_vertex_count: nv,
                file_face_count: self.face_count,
            },
        })
    }
}

pub(crate) type EdgeTables = (Vec<[u32; 2]>, Vec<[u32; 2]>, Vec<u32>, Vec<[u32; 3]>);

/// Unique edges, their first two faces, their face counts, and each face's edges.
///
/// Half-edges are bucketed by their smaller vertex (a counting sort), then each small bucket is
/// sorted by the larger vertex: linear time in practice.
pub(crate) fn build_edges(triangles: &[[u32; 3]]) -> EdgeTables {
    let nf = triangles.len();
    let nv = triangles
        .iter()
        .flat_map(|t| t.iter())
        .max()
        .map_or(0, |&m| m as usize + 1);
    let mut start = vec![0u32; nv + 1];
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[(k + 1) % 3], t[(k + 2) % 3]);
            start[a.min(b) as usize + 1] += 1;
        }
    }
    for v in 0..nv {
        start[v + 1] += start[v];
    }
    let mut fill = start.clone();
    // (larger vertex, corner id 3f + k)
    let mut half = vec![(0u32, 0u32); 3 * nf];
    for (f, t) in triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (t[(k + 1) % 3], t[(k + 2) % 3]);
            let slot = &mut fill[a.min(b) as usize];
            half[*slot as usize] = (a.max(b), (3 * f + k) as u32);
            *slot += 1;
        }
    }
    let mut edges = Vec::with_capacity(3 * nf / 2 + 1);
    let mut edge_faces = Vec::with_capacity(3 * nf / 2 + 1);
    let mut counts = Vec::with_capacity(3 * nf / 2 + 1);
    let mut face_edges = vec![[0u32; 3]; nf];
    for a in 0..nv {
        let bucket = &mut half[start[a] as usize..start[a + 1] as usize];
        bucket.sort_unstable();
        let mut i = 0;
        while i < bucket.len() {
            let b = bucket[i].0;
            let e = edges.len() as u32;
            edges.push([a as u32, b]);
            let mut faces = [NO_FACE; 2];
            let mut n = 0u32;
            while i < bucket.len() && bucket[i].0 == b {
                let c = bucket[i].1;
                let f = c / 3;
                face_edges[f as usize][(c % 3) as usize] = e;
                if (n as usize) < 2 {
                    faces[n as usize] = f;
                }
                n += 1;
                i += 1;
            }
            edge_faces.push(faces);
            counts.push(n);
        }
    }
    (edges, edge_faces, counts, face_edges)
}
