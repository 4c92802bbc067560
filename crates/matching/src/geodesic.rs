//! Geodesic distances by the heat method (Crane, Weischedel & Wardetzky 2013): heat flow for a
//! short time t from the source, the normalised negative gradient of the heat, and a Poisson
//! solve for the function whose gradient that is. Both systems are factored once per mesh.

use asmw_eigs::{shifted, Mass, ShiftInvert, SymbolicShiftInvert};
use asmw_mesh::{TriMesh, VertexAreas};
use asmw_operator::{Albo, AlboAssembler, MassMatrix};
use faer::{Mat, Par};
use nalgebra::Vector3;

use crate::error::MatchError;

/// Per face: corner indices, `N × e_k / (2A)` for the edge opposite each corner (the gradient
/// of its hat function), and each corner's cotangent.
struct FaceTerms {
    corners: [usize; 3],
    grad: [Vector3<f64>; 3],
    cot: [f64; 3],
    edge_from: [[Vector3<f64>; 2]; 3],
}

/// Prefactored heat-method distances on one mesh.
pub struct HeatGeodesics {
    n: usize,
    heat: ShiftInvert,
    poisson: ShiftInvert,
    faces: Vec<FaceTerms>,
    /// Heat time t = factor · h², h the mean edge length.
    pub time: f64,
}

impl HeatGeodesics {
    /// Prefactors with `t = time_factor · h²` (1 is Crane et al.'s choice).
    pub fn new(mesh: &TriMesh, time_factor: f64) -> Result<Self, MatchError> {
        let h = mesh.mean_edge_length();
        let t = time_factor * h * h;
        let fail = |e: asmw_eigs::EigsError| MatchError::Geodesic(e.to_string());
        let frames = asmw_mesh::CurvatureFrames::compute(
            mesh,
            &asmw_mesh::CurvatureOptions {
                smoothing_rings: 0,
                ..Default::default()
            },
        );
        let b = AlboAssembler::new(mesh, &frames)
            .map_err(|e| MatchError::Geodesic(e.to_string()))?
            .stiffness(&Albo::isotropic());
        let mass = MassMatrix::new(mesh, VertexAreas::MixedVoronoi);
        let m = Mass::Diagonal(mass.diagonal());
        let symbolic = SymbolicShiftInvert::new(b.as_faer().symbolic()).map_err(fail)?;
        // (M + tB) u = δ  ⇔  (B − σM) u = δ / t with σ = −1/t.
        let heat_matrix = shifted(b.as_faer(), &m, -1.0 / t).map_err(fail)?;
        let heat = ShiftInvert::new(&symbolic, heat_matrix.as_ref(), -1.0 / t, true, Par::Seq)
            .map_err(fail)?;
        // B φ = −div X, regularised by a tiny multiple of M (fixes the constant).
        let eps = 1e-10 / t;
        let poisson_matrix = shifted(b.as_faer(), &m, -eps).map_err(fail)?;
        let poisson = ShiftInvert::new(&symbolic, poisson_matrix.as_ref(), -eps, true, Par::Seq)
            .map_err(fail)?;
        let cots = mesh.corner_cotangents();
        let faces = (0..mesh.face_count())
            .map(|f| {
                let p = mesh.face_points(f);
                let cross = (p[1] - p[0]).cross(&(p[2] - p[0]));
                let twice_area = cross.norm();
                let nrm = cross / twice_area;
                let grad = std::array::from_fn(|k| {
                    nrm.cross(&(p[(k + 2) % 3] - p[(k + 1) % 3])) / twice_area
                });
                let edge_from =
                    std::array::from_fn(|k| [p[(k + 1) % 3] - p[k], p[(k + 2) % 3] - p[k]]);
                FaceTerms {
                    corners: mesh.triangles()[f].map(|v| v as usize),
                    grad,
                    cot: cots[f],
                    edge_from,
                }
            })
            .collect();
        Ok(HeatGeodesics {
            n: mesh.vertex_count(),
            heat,
            poisson,
            faces,
            time: t,
        })
    }

    /// Distances from each source to every vertex: one vector per source.
    pub fn distances(&self, sources: &[usize]) -> Result<Vec<Vec<f64>>, MatchError> {
        if let Some(&s) = sources.iter().find(|&&s| s >= self.n) {
            return Err(MatchError::Dimension(format!(
                "source vertex {s} of {}",
                self.n
            )));
        }
        let mut out = Vec::with_capacity(sources.len());
        for chunk in sources.chunks(32) {
            let q = chunk.len();
            let mut u = Mat::<f64>::zeros(self.n, q);
            for (c, &s) in chunk.iter().enumerate() {
                u[(s, c)] = 1.0 / self.time;
            }
            self.heat.solve_in_place(u.as_mut(), Par::Seq);
            // Row-major copies (vertex-major, the chunk's columns contiguous), so the face loop
            // reads and writes three short contiguous rows per face.
            let mut ur = vec![0.0; self.n * q];
            for c in 0..q {
                for (i, &x) in u.col(c).iter().enumerate() {
                    ur[i * q + c] = x;
                }
            }
            let mut dr = vec![0.0; self.n * q];
            for f in &self.faces {
                let [a, b, cc] = f.corners;
                for c in 0..q {
                    let vals = [ur[a * q + c], ur[b * q + c], ur[cc * q + c]];
                    let g: Vector3<f64> = (0..3).map(|k| vals[k] * f.grad[k]).sum();
                    let len = g.norm();
                    if len.is_nan() || len <= 0.0 {
                        continue;
                    }
                    let x = -g / len;
                    for k in 0..3 {
                        // Corner k: edges to k+1 (opposite k+2) and to k+2 (opposite k+1).
                        let [e1, e2] = f.edge_from[k];
                        let d = 0.5
                            * (f.cot[(k + 2) % 3] * e1.dot(&x) + f.cot[(k + 1) % 3] * e2.dot(&x));
                        dr[f.corners[k] * q + c] -= d;
                    }
                }
            }
            let mut div = Mat::<f64>::from_fn(self.n, q, |i, c| dr[i * q + c]);
            self.poisson.solve_in_place(div.as_mut(), Par::Seq);
            for (c, &s) in chunk.iter().enumerate() {
                let base = div[(s, c)];
                out.push((0..self.n).map(|i| (div[(i, c)] - base).max(0.0)).collect());
            }
        }
        Ok(out)
    }
}

/// Shortest paths along the mesh's edges (Dijkstra) from each source: an upper bound of the
/// geodesic distance, independent of the heat method, used to check it on real meshes.
///
/// ```
/// let m = asmw_mesh::primitives::grid(10, 10, 1.0, 1.0).unwrap();
/// let d = asmw_match::geodesic::edge_distances(&m, &[0]).unwrap();
/// assert!(d[0][0] == 0.0 && d[0].iter().all(|x| x.is_finite()));
/// ```
pub fn edge_distances(mesh: &TriMesh, sources: &[usize]) -> Result<Vec<Vec<f64>>, MatchError> {
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;
    let n = mesh.vertex_count();
    if let Some(&s) = sources.iter().find(|&&s| s >= n) {
        return Err(MatchError::Dimension(format!("source vertex {s} of {n}")));
    }
    let (start, adj) = mesh.vertex_adjacency();
    let p = mesh.positions();
    let len = |a: usize, b: usize| {
        (0..3)
            .map(|k| (p[a][k] - p[b][k]).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    Ok(sources
        .iter()
        .map(|&s| {
            let mut d = vec![f64::INFINITY; n];
            d[s] = 0.0;
            // Distances are non-negative, so their bit patterns order like the values.
            let mut heap = BinaryHeap::from([Reverse((0u64, s))]);
            while let Some(Reverse((bits, v))) = heap.pop() {
                let dv = f64::from_bits(bits);
                if dv > d[v] {
                    continue;
                }
                for &u in &adj[start[v]..start[v + 1]] {
                    let u = u as usize;
                    let du = dv + len(v, u);
                    if du < d[u] {
                        d[u] = du;
                        heap.push(Reverse((du.to_bits(), u)));
                    }
                }
            }
            d
        })
        .collect())
}
