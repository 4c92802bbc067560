//! What BCICP's pointwise repairs read of a mesh: positions, one-ring neighbours, edges, and
//! nearest-vertex queries in 3-D (Euclidean, where the authors' code reads a geodesic matrix).

use asmw_mesh::{DisjointSets, TriMesh};

use super::kdtree::KdTree;
use crate::error::MatchError;

/// One shape's vertex graph.
pub(crate) struct Graph<'a> {
    pub(crate) positions: &'a [[f64; 3]],
    /// Neighbours of `v`: `adj[start[v]..start[v + 1]]`, ascending.
    start: Vec<usize>,
    adj: Vec<u32>,
    pub(crate) edges: &'a [[u32; 2]],
    /// The longest edge.
    pub(crate) longest_edge: f64,
}

pub(crate) fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

impl<'a> Graph<'a> {
    pub(crate) fn new(mesh: &'a TriMesh) -> Self {
        let (start, mut adj) = mesh.vertex_adjacency();
        for v in 0..mesh.vertex_count() {
            adj[start[v]..start[v + 1]].sort_unstable();
        }
        let positions = mesh.positions();
        let edges = &mesh.topology().edges[..];
        let longest_edge = edges
            .iter()
            .map(|e| distance(positions[e[0] as usize], positions[e[1] as usize]))
            .fold(0.0, f64::max);
        Graph {
            positions,
            start,
            adj,
            edges,
            longest_edge,
        }
    }

    pub(crate) fn len(&self) -> usize {
        self.positions.len()
    }

    pub(crate) fn neighbours(&self, v: usize) -> impl Iterator<Item = usize> + '_ {
        self.adj[self.start[v]..self.start[v + 1]]
            .iter()
            .map(|&u| u as usize)
    }

    pub(crate) fn degree(&self, v: usize) -> usize {
        self.start[v + 1] - self.start[v]
    }

    /// The distance between vertices `a` and `b`.
    pub(crate) fn dist(&self, a: usize, b: usize) -> f64 {
        distance(self.positions[a], self.positions[b])
    }

    /// For every query point, the index (into `candidates`) of the nearest candidate vertex,
    /// ties to the first; `None` when there are no candidates.
    pub(crate) fn nearest_points(
        &self,
        queries: &[[f64; 3]],
        candidates: &[usize],
    ) -> Result<Option<Vec<usize>>, MatchError> {
        if candidates.is_empty() {
            return Ok(None);
        }
        let points: Vec<[f64; 3]> = candidates.iter().map(|&v| self.positions[v]).collect();
        let tree = KdTree::new(&points, (0..points.len()).collect());
        Ok(Some(
            queries
                .iter()
                .map(|&q| tree.nearest(q).map_or(0, |(i, _)| i))
                .collect(),
        ))
    }

    /// [`Graph::nearest_points`] of the vertices `queries`.
    pub(crate) fn nearest_vertices(
        &self,
        queries: &[usize],
        candidates: &[usize],
    ) -> Result<Option<Vec<usize>>, MatchError> {
        let q: Vec<[f64; 3]> = queries.iter().map(|&v| self.positions[v]).collect();
        self.nearest_points(&q, candidates)
    }

    /// Connected components of the graph restricted to the vertices with `keep[v]`, as one
    /// label per vertex (`u32::MAX` for the others), labels in the order of each component's
    /// lowest vertex, with each label's size.
    pub(crate) fn components(&self, keep: &[bool]) -> (Vec<u32>, Vec<usize>) {
        let n = self.len();
        let mut sets = DisjointSets::new(n);
        for e in self.edges {
            let (a, b) = (e[0] as usize, e[1] as usize);
            if keep[a] && keep[b] {
                sets.union(e[0], e[1]);
            }
        }
        let mut label = vec![u32::MAX; n];
        let mut root_label = vec![u32::MAX; n];
        let mut sizes = Vec::new();
        for v in 0..n {
            if !keep[v] {
                continue;
            }
            let r = sets.find(v as u32) as usize;
            if root_label[r] == u32::MAX {
                root_label[r] = sizes.len() as u32;
                sizes.push(0);
            }
            label[v] = root_label[r];
            sizes[root_label[r] as usize] += 1;
        }
        (label, sizes)
    }
}

/// How many domain vertices a map sends to each range vertex.
pub(crate) fn preimage_counts(map: &[usize], range: usize) -> Vec<usize> {
    let mut f = vec![0; range];
    for &t in map {
        f[t] += 1;
    }
    f
}

/// Range vertices no domain vertex is sent to, ascending.
pub(crate) fn uncovered(map: &[usize], range: usize) -> Vec<usize> {
    let f = preimage_counts(map, range);
    (0..range).filter(|&v| f[v] == 0).collect()
}

/// The share of range vertices hit, over the domain's size (the authors' coverage:
/// `|unique(T)| / |T|`).
pub(crate) fn coverage(map: &[usize], range: usize) -> f64 {
    let f = preimage_counts(map, range);
    f.iter().filter(|&&c| c > 0).count() as f64 / map.len().max(1) as f64
}
