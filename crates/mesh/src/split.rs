//! Making a triangle soup manifold and orientable by splitting vertices: each fan of faces
//! around a vertex gets its own copy of the vertex, where fans are joined only across edges
//! that two faces share consistently.
//!
//! - An edge with more than two faces joins its first two (in file order); the others are not
//!   joined across it, so they end up on their own copies of its vertices.
//! - A component that cannot be oriented is cut along the edges where a breadth-first
//!   orientation meets a contradiction: those edges join nothing, so the vertices along the cut
//!   are duplicated and the component becomes orientable.
//! - Where that is not enough (a fan that closes on itself around a vertex through other
//!   edges), later rounds detach the offending face's corners on the edge onto fresh copies.
//!
//! Every copy is used by at least one face (a copy is a non-empty fan), so nothing leaves a
//! zero-mass vertex behind; faces are not changed, so nothing leaves a zero-area face either.

use std::collections::VecDeque;

use crate::disjoint_sets::DisjointSets;
use crate::error::{MeshError, MeshErrorKind, Result};
use crate::repair::build_edges;

/// What the splitting did.
#[derive(Debug, Default, Clone, PartialEq, Eq)]
pub(crate) struct Split {
    /// Edges found with more than two faces.
    pub non_manifold_edges: usize,
    /// The first such edge (mesh numbering, before splitting).
    pub first_edge: Option<[u32; 2]>,
    /// Vertices whose faces formed several fans before any cut (bow-ties, and the ends of
    /// non-manifold edges).
    pub non_manifold_vertices: usize,
    /// Vertices split, for either reason, over all rounds.
    pub split_vertices: usize,
    /// The first non-manifold vertex, else the first vertex split along a cut (numbering of
    /// the input to the splitting).
    pub first_vertex: Option<u32>,
    /// Edges cut to make a component orientable.
    pub cut_edges: usize,
    /// A face next to the first cut (mesh numbering).
    pub first_cut_face: Option<u32>,
    /// Vertex copies added.
    pub copies: usize,
}

/// Orientation conflicts of one round: the edges (indices into the round's edge table) where a
/// breadth-first orientation over the joining edges contradicts itself.
fn orientation_cuts(
    triangles: &[[u32; 3]],
    edges: &[[u32; 2]],
    edge_faces: &[[u32; 2]],
    counts: &[u32],
    face_edges: &[[u32; 3]],
) -> Vec<usize> {
    let nf = triangles.len();
    let mut seen = vec![false; nf];
    let mut flip = vec![false; nf];
    let mut cut = vec![false; edges.len()];
    let mut queue = VecDeque::new();
    let forward = |f: usize, a: u32, b: u32| -> bool {
        let t = triangles[f];
        (0..3).any(|k| t[k] == a && t[(k + 1) % 3] == b)
    };
    for seed in 0..nf {
        if seen[seed] {
            continue;
        }
        seen[seed] = true;
        queue.push_back(seed);
        while let Some(f) = queue.pop_front() {
            for &e in &face_edges[f] {
                let e = e as usize;
                if counts[e] < 2 || cut[e] {
                    continue;
                }
                let [f0, f1] = edge_faces[e].map(|x| x as usize);
                // Only the edge's two joined faces cross it (a third face on it does not).
                let g = match (f0 == f, f1 == f) {
                    (true, false) => f1,
                    (false, true) => f0,
                    _ => continue,
                };
                let [a, b] = edges[e];
                // f (as oriented) runs a → b; g must run b → a.
                let f_runs = forward(f, a, b) ^ flip[f];
                let want = forward(g, a, b) == f_runs;
                if !seen[g] {
                    seen[g] = true;
                    flip[g] = want;
                    queue.push_back(g);
                } else if flip[g] != want {
                    cut[e] = true;
                }
            }
        }
    }
    (0..edges.len()).filter(|&e| cut[e]).collect()
}

/// The corner `3f + k` of face `f` at vertex `v`.
fn corner(triangles: &[[u32; 3]], f: usize, v: u32) -> usize {
    let t = triangles[f];
    3 * f + (0..3).find(|&k| t[k] == v).unwrap_or(0)
}

/// Corners joined into fans across every two-face (or first-two-faces) edge not in `skip`,
/// leaving `detached` corners (if any) joined to nothing.
fn join_fans(
    triangles: &[[u32; 3]],
    edges: &[[u32; 2]],
    edge_faces: &[[u32; 2]],
    counts: &[u32],
    skip: &[bool],
    detached: Option<&[bool]>,
) -> DisjointSets {
    let mut fans = DisjointSets::new(3 * triangles.len());
    for e in 0..edges.len() {
        if counts[e] < 2 || skip[e] {
            continue;
        }
        let [f, g] = edge_faces[e].map(|f| f as usize);
        for v in edges[e] {
            let (cf, cg) = (corner(triangles, f, v), corner(triangles, g, v));
            if detached.is_none_or(|d| !d[cf] && !d[cg]) {
                fans.union(cf as u32, cg as u32);
            }
        }
    }
    fans
}

/// Splits vertices until every edge has at most two faces, every vertex one fan and every
/// component is orientable. `triangles` are rewritten; `copy_of` gets, for each vertex added
/// (numbered from `vertex_count` on), the original vertex (below `vertex_count`) it copies.
pub(crate) fn split_defects(
    triangles: &mut [[u32; 3]],
    vertex_count: usize,
    copy_of: &mut Vec<u32>,
) -> Result<Split> {
    let mut report = Split::default();
    let nf = triangles.len();
    let mut nv = vertex_count;
    // Corners detached in later rounds: joined to nothing around their vertex.
    let mut detached = vec![false; 3 * nf];
    for round in 0..64 {
        let (edges, edge_faces, counts, face_edges) = build_edges(triangles);
        let crowded: Vec<usize> = (0..edges.len()).filter(|&e| counts[e] > 2).collect();
        let cuts = orientation_cuts(triangles, &edges, &edge_faces, &counts, &face_edges);
        if round == 0 {
            report.non_manifold_edges = crowded.len();
            report.first_edge = crowded.first().map(|&e| edges[e]);
        }
        report.cut_edges += cuts.len();
        if report.first_cut_face.is_none() {
            report.first_cut_face = cuts.first().map(|&e| edge_faces[e][1]);
        }
        let mut is_cut = vec![false; edges.len()];
        for &e in &cuts {
            is_cut[e] = true;
        }
        if round > 0 && !(crowded.is_empty() && cuts.is_empty()) {
            // The same defects again: detach the later faces' corners on them.
            let mut faces_of: Vec<Vec<usize>> = vec![Vec::new(); edges.len()];
            let mut wanted = vec![false; edges.len()];
            for &e in crowded.iter().chain(&cuts) {
                wanted[e] = true;
            }
            for (f, fe) in face_edges.iter().enumerate() {
                for &e in fe {
                    if wanted[e as usize] {
                        faces_of[e as usize].push(f);
                    }
                }
            }
            for &e in crowded.iter().chain(&cuts) {
                let [a, b] = edges[e];
                for &f in faces_of[e].iter().skip(if is_cut[e] { 1 } else { 2 }) {
                    detached[corner(triangles, f, a)] = true;
                    detached[corner(triangles, f, b)] = true;
                }
            }
        }
        if round == 0 {
            // Before any cut: the vertices whose faces form several fans.
            let none = vec![false; edges.len()];
            let mut all = join_fans(triangles, &edges, &edge_faces, &counts, &none, None);
            let mut roots = vec![0u32; nv];
            for c in 0..3 * nf {
                if all.find(c as u32) == c as u32 {
                    roots[triangles[c / 3][c % 3] as usize] += 1;
                }
            }
            report.non_manifold_vertices = roots.iter().filter(|&&k| k > 1).count();
            report.first_vertex = roots.iter().position(|&k| k > 1).map(|v| v as u32);
        }
        let mut fans = join_fans(
            triangles,
            &edges,
            &edge_faces,
            &counts,
            &is_cut,
            Some(&detached),
        );
        // Fans per vertex: (vertex, root) → corners.
        let mut by_vertex: Vec<Vec<(u32, u32)>> = vec![Vec::new(); nv];
        for c in 0..3 * nf {
            let v = triangles[c / 3][c % 3];
            let r = fans.find(c as u32);
            by_vertex[v as usize].push((r, c as u32));
        }
        let mut changed = false;
        for (v, corners) in by_vertex.iter_mut().enumerate() {
            corners.sort_unstable();
            let mut groups: Vec<&[(u32, u32)]> = corners.chunk_by(|a, b| a.0 == b.0).collect();
            if groups.len() < 2 {
                continue;
            }
            // The largest fan keeps the vertex (ties: the one with the first corner).
            groups.sort_by_key(|g| (std::cmp::Reverse(g.len()), g[0].1));
            let original = if v < vertex_count {
                v as u32
            } else {
                copy_of[v - vertex_count]
            };
            if report.first_vertex.is_none() {
                report.first_vertex = Some(original);
            }
            report.split_vertices += 1;
            for g in &groups[1..] {
                let copy = nv as u32;
                nv += 1;
                copy_of.push(original);
                report.copies += 1;
                for &(_, c) in *g {
                    let c = c as usize;
                    triangles[c / 3][c % 3] = copy;
                }
            }
            changed = true;
        }
        if !changed && crowded.is_empty() && cuts.is_empty() {
            return Ok(report);
        }
        // Otherwise another round: it checks what this one split, and detaches where the same
        // defects are still there.
    }
    Err(MeshError::new(MeshErrorKind::NeedsRepair(
        "splitting non-manifold or non-orientable parts did not converge".into(),
    )))
}
