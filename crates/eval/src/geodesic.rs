//! Geodesic distances by the heat method (Crane, Weischedel & Wardetzky 2013): heat flow for a
//! short time t from the source, the normalised negative gradient of the heat, and a Poisson
//! solve for the function whose gradient that is. Both systems are factored once per mesh.

use asmw_eigs::{shifted, Mass, ShiftInvert, SymbolicShiftInvert};
use asmw_mesh::{TriMesh, VertexAreas};
use asmw_operator::{Albo, AlboAssembler, MassMatrix};
use faer::Par;
use nalgebra::Vector3;

use crate::error::EvalError;

/// Per face: corner indices, `N × e_k / (2A)` for the edge opposite each corner (the gradient
/// of its hat function), and each corner's divergence weight `½ (cot θ₂ e₁ + cot θ₁ e₂)` over
/// its two edges, so that corner k receives `−w_k · X` from the face's unit field X.
struct FaceTerms {
    corners: [usize; 3],
    grad: [[f64; 3]; 3],
    div: [[f64; 3]; 3],
}

/// Sources per batch (measured at 5K vertices: 0.39, 0.25, 0.22 and 0.22 ms per field for
/// batches of 8, 16, 32 and 64).
const BATCH: usize = 32;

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
    pub fn new(mesh: &TriMesh, time_factor: f64) -> Result<Self, EvalError> {
        let h = mesh.mean_edge_length();
        let t = time_factor * h * h;
        let fail = |e: asmw_eigs::EigsError| EvalError::Geodesic(e.to_string());
        let frames = asmw_mesh::CurvatureFrames::compute(
            mesh,
            &asmw_mesh::CurvatureOptions {
                smoothing_rings: 0,
                ..Default::default()
            },
        );
        let b = AlboAssembler::new(mesh, &frames)
            .map_err(|e| EvalError::Geodesic(e.to_string()))?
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
                let cot = cots[f];
                let div = std::array::from_fn(|k| {
                    // Corner k: edges to k+1 (opposite k+2) and to k+2 (opposite k+1).
                    let e1: Vector3<f64> = p[(k + 1) % 3] - p[k];
                    let e2: Vector3<f64> = p[(k + 2) % 3] - p[k];
                    let w = 0.5 * (cot[(k + 2) % 3] * e1 + cot[(k + 1) % 3] * e2);
                    [w.x, w.y, w.z]
                });
                FaceTerms {
                    corners: mesh.triangles()[f].map(|v| v as usize),
                    grad: grad.map(|g: Vector3<f64>| [g.x, g.y, g.z]),
                    div,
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
    pub fn distances(&self, sources: &[usize]) -> Result<Vec<Vec<f64>>, EvalError> {
        if let Some(&s) = sources.iter().find(|&&s| s >= self.n) {
            return Err(EvalError::Dimension(format!(
                "source vertex {s} of {}",
                self.n
            )));
        }
        let mut out = Vec::with_capacity(sources.len());
        for chunk in sources.chunks(BATCH) {
            let q = chunk.len();
            // Vertex-major storage (a vertex's q columns contiguous) throughout: the row-major
            // triangular solves and the face loop both update short contiguous rows.
            let mut ur = vec![0.0; self.n * q];
            for (c, &s) in chunk.iter().enumerate() {
                ur[s * q + c] = 1.0 / self.time;
            }
            self.heat.solve_rows_in_place(&mut ur, q);
            let mut dr = vec![0.0; self.n * q];
            pulp::Arch::new().dispatch(Divergence {
                faces: &self.faces,
                ur: &ur,
                dr: &mut dr,
                q,
            });
            self.poisson.solve_rows_in_place(&mut dr, q);
            for (c, &s) in chunk.iter().enumerate() {
                let base = dr[s * q + c];
                out.push(
                    (0..self.n)
                        .map(|i| (dr[i * q + c] - base).max(0.0))
                        .collect(),
                );
            }
        }
        Ok(out)
    }
}

/// `dr[v] += Σ_faces w_k · ∇u / |∇u|` for every corner v = corners[k] and every column: the
/// (negated) integrated divergence of the normalised heat gradient. A face whose gradient
/// vanishes (or is not finite) contributes nothing. Dispatched to the CPU's widest SIMD, the
/// columns vectorised.
struct Divergence<'a> {
    faces: &'a [FaceTerms],
    ur: &'a [f64],
    dr: &'a mut [f64],
    q: usize,
}

impl pulp::WithSimd for Divergence<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        divergence_of_unit_gradients(self.faces, self.ur, self.dr, self.q);
    }
}

#[inline(always)]
fn divergence_of_unit_gradients(faces: &[FaceTerms], ur: &[f64], dr: &mut [f64], q: usize) {
    let mut contrib = [[0.0f64; BATCH]; 3];
    for f in faces {
        let rows = f.corners.map(|v| &ur[v * q..v * q + q]);
        let [g0, g1, g2] = f.grad;
        for c in 0..q {
            let (x0, x1, x2) = (rows[0][c], rows[1][c], rows[2][c]);
            let gx = x0 * g0[0] + x1 * g1[0] + x2 * g2[0];
            let gy = x0 * g0[1] + x1 * g1[1] + x2 * g2[1];
            let gz = x0 * g0[2] + x1 * g1[2] + x2 * g2[2];
            let len2 = gx * gx + gy * gy + gz * gz;
            let inv = if len2 > 0.0 && len2.is_finite() {
                1.0 / len2.sqrt()
            } else {
                0.0
            };
            for (out, w) in contrib.iter_mut().zip(&f.div) {
                out[c] = (w[0] * gx + w[1] * gy + w[2] * gz) * inv;
            }
        }
        for (&v, add) in f.corners.iter().zip(&contrib) {
            for (d, &x) in dr[v * q..v * q + q].iter_mut().zip(&add[..q]) {
                *d += x;
            }
        }
    }
}

/// Shortest paths along the mesh's edges (Dijkstra) from each source: an upper bound of the
/// geodesic distance, independent of the heat method, used to check it on real meshes.
///
/// ```
/// let m = asmw_mesh::primitives::grid(10, 10, 1.0, 1.0).unwrap();
/// let d = asmw_eval::geodesic::edge_distances(&m, &[0]).unwrap();
/// assert!(d[0][0] == 0.0 && d[0].iter().all(|x| x.is_finite()));
/// ```
pub fn edge_distances(mesh: &TriMesh, sources: &[usize]) -> Result<Vec<Vec<f64>>, EvalError> {
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;
    let n = mesh.vertex_count();
    if let Some(&s) = sources.iter().find(|&&s| s >= n) {
        return Err(EvalError::Dimension(format!("source vertex {s} of {n}")));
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
