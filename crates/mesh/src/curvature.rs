//! `CurvatureFrames`: per-face orthonormal frames (V_M, V_m, n) from principal curvature
//! directions (spec §2).
//!
//! Method. Per face, the second fundamental form is fitted to the change of the vertex normals
//! along the three edges (Rusinkiewicz 2004); each face tensor, written as an ambient 3×3
//! symmetric matrix, is projected onto the tangent planes of its corners and averaged with the
//! mixed Voronoi corner areas. The vertex tensors are then smoothed over `smoothing_rings`
//! one-ring passes (area-weighted, each neighbour's tensor projected onto the vertex's tangent
//! plane), which widens the neighbourhood to about that many rings. At each vertex the
//! eigenvector of the larger (signed, convex-positive) principal curvature is the direction of
//! maximum curvature.
//!
//! Per face, the three corner directions are combined as a line field — the sum of `d dᵀ`
//! weighted by each corner's anisotropy `κ_max − κ_min`, which needs no sign alignment and gives
//! no weight to umbilic corners — projected onto the face plane; its principal eigenvector is
//! `V_M`, and `V_m = n × V_M`. Where the combined field has no preferred direction (flat or
//! umbilic regions: anisotropy × mean edge length below [`CurvatureOptions::isotropy_tolerance`]),
//! the face falls back to the direction of its longest edge: deterministic, intrinsic to the
//! mesh (so rigid-motion invariant) and never NaN.

use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};

use crate::geometry::VertexAreas;
use crate::mesh::TriMesh;

/// Parameters of the curvature estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurvatureOptions {
    /// Number of one-ring smoothing passes over the vertex curvature tensors: the neighbourhood
    /// size in rings. `0` is the plain per-vertex estimate. Default 2.
    pub smoothing_rings: usize,
    /// A face's line field counts as isotropic, and takes the fallback direction, when its
    /// anisotropy (in curvature units) times the mean edge length is below this. Default 1e-6.
    pub isotropy_tolerance: f64,
}

impl Default for CurvatureOptions {
    fn default() -> Self {
        CurvatureOptions {
            smoothing_rings: 2,
            isotropy_tolerance: 1e-6,
        }
    }
}

/// Principal curvatures and directions at the vertices.
#[derive(Debug, Clone, PartialEq)]
pub struct VertexCurvatures {
    /// Larger principal curvature (positive on convex parts of outward-oriented surfaces).
    pub k_max: Vec<f64>,
    /// Smaller principal curvature.
    pub k_min: Vec<f64>,
    /// Unit direction of `k_max`, tangent to the vertex normal (sign arbitrary).
    pub dir_max: Vec<Vector3<f64>>,
    /// Unit vertex normals used.
    pub normal: Vec<Vector3<f64>>,
}

/// Per-face orthonormal right-handed frames `U = [V_M, V_m, n]`.
///
/// ```
/// use asmw_mesh::{primitives, CurvatureFrames, CurvatureOptions};
/// let cyl = primitives::cylinder(1.0, 2.0, 64, 16).unwrap();
/// let frames = CurvatureFrames::compute(&cyl, &CurvatureOptions::default());
/// // V_M runs around the cylinder: perpendicular to its axis (z).
/// assert!(frames.max_direction[100].z.abs() < 0.1);
/// let u = frames.frame(100);
/// assert!((u.determinant() - 1.0).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct CurvatureFrames {
    /// `V_M`: unit direction of maximum curvature in the face plane.
    pub max_direction: Vec<Vector3<f64>>,
    /// `V_m = n × V_M`.
    pub min_direction: Vec<Vector3<f64>>,
    /// Unit face normal `n`.
    pub normal: Vec<Vector3<f64>>,
    /// Faces whose direction is the deterministic fallback (longest edge).
    pub fallback: Vec<bool>,
}

impl CurvatureFrames {
    /// Estimates the frames of every face.
    pub fn compute(mesh: &TriMesh, opts: &CurvatureOptions) -> Self {
        let vc = vertex_curvatures(mesh, opts);
        Self::from_vertex_curvatures(mesh, &vc, opts)
    }

    /// Frames from already computed vertex curvatures.
    pub fn from_vertex_curvatures(
        mesh: &TriMesh,
        vc: &VertexCurvatures,
        opts: &CurvatureOptions,
    ) -> Self {
        let nf = mesh.face_count();
        let h = mesh.mean_edge_length();
        let mut max_direction = Vec::with_capacity(nf);
        let mut min_direction = Vec::with_capacity(nf);
        let mut normal = Vec::with_capacity(nf);
        let mut fallback = Vec::with_capacity(nf);
        for f in 0..nf {
            let t = mesh.triangles[f];
            let p = mesh.face_points(f);
            let n = (p[1] - p[0]).cross(&(p[2] - p[0])).normalize();
            let u = (p[1] - p[0]).normalize();
            let v = n.cross(&u);
            let mut m = Matrix2::zeros();
            for &c in &t {
                let c = c as usize;
                let w = vc.k_max[c] - vc.k_min[c];
                let d = Vector2::new(vc.dir_max[c].dot(&u), vc.dir_max[c].dot(&v));
                m += w * d * d.transpose();
            }
            let (angle, strength) = principal_angle(m[(0, 0)], m[(0, 1)], m[(1, 1)]);
            let defined = strength * h >= opts.isotropy_tolerance && angle.is_finite();
            let isotropic = !defined;
            let vm = if isotropic {
                longest_edge_direction(&p)
            } else {
                angle.cos() * u + angle.sin() * v
            };
            max_direction.push(vm);
            min_direction.push(n.cross(&vm));
            normal.push(n);
            fallback.push(isotropic);
        }
        CurvatureFrames {
            max_direction,
            min_direction,
            normal,
            fallback,
        }
    }

    /// The frame of face `f` as a rotation matrix with columns `V_M, V_m, n`.
    pub fn frame(&self, f: usize) -> Matrix3<f64> {
        Matrix3::from_columns(&[self.max_direction[f], self.min_direction[f], self.normal[f]])
    }

    /// Number of faces.
    pub fn len(&self) -> usize {
        self.normal.len()
    }

    /// Whether there are no faces.
    pub fn is_empty(&self) -> bool {
        self.normal.is_empty()
    }
}

/// Angle of the principal eigenvector of the symmetric 2×2 `[[a, b], [b, c]]`, and half the gap
/// between its eigenvalues.
fn principal_angle(a: f64, b: f64, c: f64) -> (f64, f64) {
    let half_diff = 0.5 * (a - c);
    (0.5 * (2.0 * b).atan2(a - c), half_diff.hypot(b))
}

fn longest_edge_direction(p: &[Vector3<f64>; 3]) -> Vector3<f64> {
    let mut best = p[1] - p[0];
    for e in [p[2] - p[1], p[0] - p[2]] {
        if e.norm_squared() > best.norm_squared() {
            best = e;
        }
    }
    best.normalize()
}

/// A unit vector perpendicular to `n` (any, deterministic).
fn tangent_basis(n: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let axis = if n.x.abs() <= n.y.abs() && n.x.abs() <= n.z.abs() {
        Vector3::x()
    } else if n.y.abs() <= n.z.abs() {
        Vector3::y()
    } else {
        Vector3::z()
    };
    let b1 = n.cross(&axis).normalize();
    (b1, n.cross(&b1))
}

fn project(t: &Matrix3<f64>, n: &Vector3<f64>) -> Matrix3<f64> {
    let p = Matrix3::identity() - n * n.transpose();
    p * t * p
}

/// Principal curvatures and directions at every vertex.
pub fn vertex_curvatures(mesh: &TriMesh, opts: &CurvatureOptions) -> VertexCurvatures {
    let nv = mesh.vertex_count();
    let normals = mesh.vertex_normals();
    let corner_areas = mesh.corner_areas(VertexAreas::MixedVoronoi);
    let mut tensor = vec![Matrix3::zeros(); nv];
    let mut weight = vec![0.0; nv];
    for (f, t) in mesh.triangles.iter().enumerate() {
        let p = mesh.face_points(f);
        let nrm = t.map(|v| normals[v as usize]);
        let face_n = (p[1] - p[0]).cross(&(p[2] - p[0])).normalize();
        let u = (p[1] - p[0]).normalize();
        let v = face_n.cross(&u);
        // Least squares for II = [[a, b], [b, c]] with II·e = dn on the three edges.
        let mut ata = Matrix3::zeros();
        let mut atb = Vector3::zeros();
        for k in 0..3 {
            let e = p[(k + 2) % 3] - p[(k + 1) % 3];
            let dn = nrm[(k + 2) % 3] - nrm[(k + 1) % 3];
            let (eu, ev) = (e.dot(&u), e.dot(&v));
            let r1 = Vector3::new(eu, ev, 0.0);
            let r2 = Vector3::new(0.0, eu, ev);
            ata += r1 * r1.transpose() + r2 * r2.transpose();
            atb += r1 * dn.dot(&u) + r2 * dn.dot(&v);
        }
        let Some(abc) = ata.cholesky().map(|c| c.solve(&atb)) else {
            continue;
        };
        let face_tensor = abc[0] * u * u.transpose()
            + abc[1] * (u * v.transpose() + v * u.transpose())
            + abc[2] * v * v.transpose();
        for k in 0..3 {
            let c = t[k] as usize;
            let w = corner_areas[f][k];
            tensor[c] += w * project(&face_tensor, &normals[c]);
            weight[c] += w;
        }
    }
    for (t, w) in tensor.iter_mut().zip(&weight) {
        if *w > 0.0 {
            *t /= *w;
        }
    }
    if opts.smoothing_rings > 0 {
        let (start, adj) = mesh.vertex_adjacency();
        for _ in 0..opts.smoothing_rings {
            let next: Vec<Matrix3<f64>> = (0..nv)
                .map(|v| {
                    let n = &normals[v];
                    let mut acc = weight[v] * tensor[v];
                    let mut wsum = weight[v];
                    for &j in &adj[start[v]..start[v + 1]] {
                        let j = j as usize;
                        acc += weight[j] * project(&tensor[j], n);
                        wsum += weight[j];
                    }
                    if wsum > 0.0 {
                        acc / wsum
                    } else {
                        acc
                    }
                })
                .collect();
            tensor = next;
        }
    }
    let mut k_max = Vec::with_capacity(nv);
    let mut k_min = Vec::with_capacity(nv);
    let mut dir_max = Vec::with_capacity(nv);
    for v in 0..nv {
        let n = if normals[v].norm_squared() > 0.5 {
            normals[v]
        } else {
            Vector3::z()
        };
        let (b1, b2) = tangent_basis(&n);
        let t = &tensor[v];
        let (s11, s12, s22) = (b1.dot(&(t * b1)), b1.dot(&(t * b2)), b2.dot(&(t * b2)));
        let (angle, half_gap) = principal_angle(s11, s12, s22);
        let mean = 0.5 * (s11 + s22);
        if angle.is_finite() && half_gap.is_finite() && mean.is_finite() {
            k_max.push(mean + half_gap);
            k_min.push(mean - half_gap);
            dir_max.push(angle.cos() * b1 + angle.sin() * b2);
        } else {
            k_max.push(0.0);
            k_min.push(0.0);
            dir_max.push(b1);
        }
    }
    VertexCurvatures {
        k_max,
        k_min,
        dir_max,
        normal: normals,
    }
}
