//! The orientation operators of Ren et al. 2018 (spec §1): for a function f, the operator
//! `g ↦ ⟨n × ∇f, ∇g⟩` written in an eigenbasis, `O_f = Φᵀ M ⟨n × ∇f, ∇ ·⟩ Φ`. A reflection of
//! the shape reverses n relative to the surface and so changes the sign of every `O_f`; the fit's
//! orientation term `‖C O_from − O_to C‖²` therefore prefers orientation-preserving maps.

use asmw_mesh::TriMesh;
use faer::{Mat, MatRef};

use crate::basis::Basis;
use crate::error::MatchError;
use crate::fmap::at_b;

/// `O_f` in the first `k` eigenvectors of `basis` (k × k), for a per-vertex function `f` on
/// `mesh` (the basis' vertices). Piecewise-linear gradients per face; the per-face value
/// `⟨n × ∇f, ∇g⟩` is lumped to the face's three vertices with a third of its area each. The
/// result is multiplied by the total area, which makes it invariant to a global scaling of the
/// shape (it scales as 1/area otherwise, like the eigenvalues).
pub fn orientation_operator(
    mesh: &TriMesh,
    basis: &Basis<'_>,
    f: &[f64],
    k: usize,
) -> Result<Mat<f64>, MatchError> {
    basis.require(k, "the orientation operator")?;
    let n = mesh.vertex_count();
    if basis.vertex_count() != n || f.len() != n {
        return Err(MatchError::Dimension(format!(
            "orientation operator on a mesh of {n} vertices with a basis of {} and a function of {}",
            basis.vertex_count(),
            f.len()
        )));
    }
    let phi = basis.leading(k);
    // Φ row-major, so a face reads three contiguous rows.
    let mut rows = vec![0.0; n * k];
    for c in 0..k {
        for v in 0..n {
            rows[v * k + c] = phi[(v, c)];
        }
    }
    let mut w_phi = vec![0.0; n * k];
    let mut acc = vec![0.0; k];
    for (fi, tri) in mesh.triangles().iter().enumerate() {
        let [p0, p1, p2] = mesh.face_points(fi);
        let cross = mesh.face_cross(fi);
        let twice_area = cross.norm();
        if twice_area <= 0.0 {
            continue;
        }
        let normal = cross / twice_area;
        let edges = [p2 - p1, p0 - p2, p1 - p0];
        // ∇φ_j = n × e_j / (2A)
        let grads = edges.map(|e| normal.cross(&e) / twice_area);
        let grad_f = grads[0] * f[tri[0] as usize]
            + grads[1] * f[tri[1] as usize]
            + grads[2] * f[tri[2] as usize];
        let r = normal.cross(&grad_f);
        // (A/3) ⟨r, ∇φ_j⟩ for the three corners.
        let weights = grads.map(|g| twice_area / 6.0 * r.dot(&g));
        acc.iter_mut().for_each(|a| *a = 0.0);
        for (j, &v) in tri.iter().enumerate() {
            let row = &rows[v as usize * k..(v as usize + 1) * k];
            for (a, x) in acc.iter_mut().zip(row) {
                *a += weights[j] * x;
            }
        }
        for &v in tri {
            for (o, a) in w_phi[v as usize * k..(v as usize + 1) * k]
                .iter_mut()
                .zip(&acc)
            {
                *o += a;
            }
        }
    }
    // Row-major n × k is column-major k × n, transposed.
    let w_phi = MatRef::from_column_major_slice(&w_phi, k, n).transpose();
    let mut o = at_b(phi, w_phi);
    let area = basis.area();
    for j in 0..k {
        for i in 0..k {
            o[(i, j)] *= area;
        }
    }
    Ok(o)
}
