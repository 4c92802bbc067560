//! `Albo` (the parameters α, θ and the per-face tensor `H_θ`) and `AlboAssembler` (the stiffness
//! `B_αθ` of one mesh, refilled per (α, θ) on a pattern computed once).
//!
//! For a face with frame `U = [V_M, V_m, n]`, `D_α = diag(1/(1+α), 1, 1)` in `U` and `R_θ` the
//! rotation by θ about `n`, `H_θ = R_θ U D_α Uᵀ R_θᵀ = I − (α/(1+α)) v vᵀ` with
//! `v = cos θ V_M + sin θ V_m`. For the edge `(i, j)` opposite corner `k` of a face, the face adds
//! `−½ <ê_kj, ê_ki>_H / sin β = −½ e_kjᵀ H e_ki / (2·area)` to `b_ij` (spec §3, with the paper's
//! misprint fixed: the two terms of an interior edge come from its two faces, one for a boundary
//! edge), and `b_ii = −Σ_j b_ij`.
//!
//! Degenerate faces. `TriMesh` already refuses faces with `2·area ≤ 10⁻¹² ℓ²` (ℓ the longest
//! edge). Near-degenerate faces are handled by flooring the area: a face whose `2·area` is below
//! `min_area_ratio · ℓ²` contributes as if it were exactly that. This scales the face's local
//! matrix by a positive factor, so `B` stays symmetric, positive semi-definite and zero-row-sum,
//! and no weight exceeds about `1/min_area_ratio`; faces above the floor are untouched.

use std::f64::consts::PI;
use std::sync::Arc;

use asmw_mesh::{CurvatureFrames, TriMesh};
use nalgebra::{Matrix3, Vector3};

use crate::error::OperatorError;
use crate::pattern::StiffnessPattern;
use crate::stiffness::Stiffness;

/// Default floor of `2·area / ℓ²` (see the module docs): angles below about 10⁻⁸ rad.
pub const DEFAULT_MIN_ANGLE_SINE: f64 = 1e-8;

/// The anisotropy α ≥ 0 and angle θ of one ALBO.
///
/// θ enters only through `v vᵀ`, so θ and θ + π give the same operator; θ is stored reduced
/// to `[0, π)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Albo {
    alpha: f64,
    theta: f64,
}

impl Albo {
    /// An operator with anisotropy `alpha` (≥ 0, finite) at angle `theta` (radians, finite).
    ///
    /// ```
    /// use asmw_operator::Albo;
    /// assert!(Albo::new(-1.0, 0.0).is_err());
    /// let a = Albo::new(10.0, 0.25).unwrap();
    /// let b = Albo::new(10.0, 0.25 + 2.0 * std::f64::consts::PI).unwrap();
    /// assert!((a.theta() - b.theta()).abs() < 1e-14);
    /// ```
    pub fn new(alpha: f64, theta: f64) -> Result<Self, OperatorError> {
        if !(alpha.is_finite() && alpha >= 0.0) {
            return Err(OperatorError::InvalidAlpha(alpha));
        }
        if !theta.is_finite() {
            return Err(OperatorError::InvalidTheta(theta));
        }
        let mut t = theta.rem_euclid(PI);
        if t >= PI {
            t = 0.0;
        }
        Ok(Albo { alpha, theta: t })
    }

    /// The isotropic operator (α = 0): the cotangent Laplacian.
    pub fn isotropic() -> Self {
        Albo {
            alpha: 0.0,
            theta: 0.0,
        }
    }

    /// Anisotropy α.
    pub fn alpha(&self) -> f64 {
        self.alpha
    }

    /// Angle θ, reduced to `[0, π)`.
    pub fn theta(&self) -> f64 {
        self.theta
    }

    /// `α / (1 + α)`: how much conductivity is removed along the rotated direction.
    fn damping(&self) -> f64 {
        self.alpha / (1.0 + self.alpha)
    }

    /// The tensor `H_θ = I − (α/(1+α)) v vᵀ` of a face with frame `(V_M, V_m)`.
    pub fn conductivity(&self, max_dir: &Vector3<f64>, min_dir: &Vector3<f64>) -> Matrix3<f64> {
        let v = self.theta.cos() * max_dir + self.theta.sin() * min_dir;
        Matrix3::identity() - self.damping() * v * v.transpose()
    }
}

/// Per face, per edge `k` (opposite corner k): `e_kj` and `e_ki` in the face's `(V_M, V_m)`
/// coordinates, and `−1 / (2·2·area)`.
#[derive(Debug, Clone, Copy)]
struct FaceTerms {
    a: [[f64; 2]; 3],
    b: [[f64; 2]; 3],
    scale: f64,
}

/// Assembles `B_αθ` for one mesh: geometry and pattern are prepared once, values are refilled
/// for each `Albo`.
#[derive(Debug, Clone)]
pub struct AlboAssembler {
    pattern: Arc<StiffnessPattern>,
    faces: Vec<FaceTerms>,
    face_edges: Vec<[u32; 3]>,
}

impl AlboAssembler {
    /// Prepares the assembly on `mesh` with its curvature `frames`.
    pub fn new(mesh: &TriMesh, frames: &CurvatureFrames) -> Result<Self, OperatorError> {
        Self::with_min_area_ratio(mesh, frames, DEFAULT_MIN_ANGLE_SINE)
    }

    /// As [`AlboAssembler::new`], on a pattern the caller has already built for `mesh` (e.g.
    /// to plan memory from its symbolic analysis first), checked against the mesh
    /// ([`StiffnessPattern::check`]) instead of built again.
    pub fn with_pattern(
        mesh: &TriMesh,
        frames: &CurvatureFrames,
        pattern: Arc<StiffnessPattern>,
    ) -> Result<Self, OperatorError> {
        pattern.check(mesh)?;
        Self::assemble(mesh, frames, DEFAULT_MIN_ANGLE_SINE, Some(pattern))
    }

    /// As [`AlboAssembler::new`], with the floor of `2·area / ℓ²` chosen by the caller.
    pub fn with_min_area_ratio(
        mesh: &TriMesh,
        frames: &CurvatureFrames,
        min_area_ratio: f64,
    ) -> Result<Self, OperatorError> {
        Self::assemble(mesh, frames, min_area_ratio, None)
    }

    fn assemble(
        mesh: &TriMesh,
        frames: &CurvatureFrames,
        min_area_ratio: f64,
        pattern: Option<Arc<StiffnessPattern>>,
    ) -> Result<Self, OperatorError> {
        if frames.len() != mesh.face_count() {
            return Err(OperatorError::FramesMismatch {
                frames: frames.len(),
                faces: mesh.face_count(),
            });
        }
        let faces = (0..mesh.face_count())
            .map(|f| {
                let p = mesh.face_points(f);
                let (vm, vn) = (frames.max_direction[f], frames.min_direction[f]);
                let twice_area = (p[1] - p[0]).cross(&(p[2] - p[0])).norm();
                let longest = (0..3)
                    .map(|k| (p[(k + 1) % 3] - p[k]).norm_squared())
                    .fold(0.0, f64::max);
                let floor = min_area_ratio * longest;
                let scale = -0.5 / twice_area.max(floor);
                let mut a = [[0.0; 2]; 3];
                let mut b = [[0.0; 2]; 3];
                for k in 0..3 {
                    let (i, j) = ((k + 1) % 3, (k + 2) % 3);
                    let ekj = p[j] - p[k];
                    let eki = p[i] - p[k];
                    a[k] = [ekj.dot(&vm), ekj.dot(&vn)];
                    b[k] = [eki.dot(&vm), eki.dot(&vn)];
                }
                FaceTerms { a, b, scale }
            })
            .collect();
        Ok(AlboAssembler {
            pattern: pattern.unwrap_or_else(|| Arc::new(StiffnessPattern::new(mesh))),
            faces,
            face_edges: mesh.topology().face_edges.clone(),
        })
    }

    /// The shared pattern.
    pub fn pattern(&self) -> &Arc<StiffnessPattern> {
        &self.pattern
    }

    /// A new stiffness matrix for `albo`.
    pub fn stiffness(&self, albo: &Albo) -> Stiffness {
        let mut s = Stiffness {
            pattern: Arc::clone(&self.pattern),
            values: vec![0.0; self.pattern.nnz()],
        };
        self.fill(albo, &mut s.values);
        s
    }

    /// Overwrites the values of `stiffness` (built by this assembler) with those of `albo`.
    pub fn refill(&self, albo: &Albo, stiffness: &mut Stiffness) -> Result<(), OperatorError> {
        if !Arc::ptr_eq(&self.pattern, &stiffness.pattern) {
            return Err(OperatorError::PatternMismatch);
        }
        self.fill(albo, &mut stiffness.values);
        Ok(())
    }

    fn fill(&self, albo: &Albo, values: &mut [f64]) {
        values.iter_mut().for_each(|v| *v = 0.0);
        let c = albo.damping();
        let (s, co) = albo.theta.sin_cos();
        for (t, edges) in self.faces.iter().zip(&self.face_edges) {
            for (k, &edge) in edges.iter().enumerate() {
                let (a, b) = (t.a[k], t.b[k]);
                let av = a[0] * co + a[1] * s;
                let bv = b[0] * co + b[1] * s;
                let w = t.scale * (a[0] * b[0] + a[1] * b[1] - c * av * bv);
                let [ij, ji] = self.pattern.edge_slots[edge as usize];
                values[ij] += w;
                values[ji] += w;
            }
        }
        // b_ii = −Σ_{j≠i} b_ij (the column sum, by symmetry the row sum).
        let sym = &self.pattern.symbolic;
        let cp = sym.col_ptr();
        for (j, &d) in self.pattern.diagonal_slot.iter().enumerate() {
            let mut sum = 0.0;
            for (slot, v) in values.iter().enumerate().take(cp[j + 1]).skip(cp[j]) {
                if slot != d {
                    sum += v;
                }
            }
            values[d] = -sum;
        }
    }
}
