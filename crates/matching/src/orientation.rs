//! The orientation operators of Ren et al. 2018 (spec §1): for a function f, the operator
//! `g ↦ ⟨n × ∇f, ∇g⟩` written in an eigenbasis, `O_f = Φᵀ M ⟨n × ∇f, ∇ ·⟩ Φ`. A reflection of
//! the shape reverses n relative to the surface and so changes the sign of every `O_f`; the fit's
//! orientation term `‖C O_from − O_to C‖²` therefore prefers orientation-preserving maps.

use asmw_mesh::TriMesh;
use faer::{Mat, MatRef};
use nalgebra::Vector3;

use crate::basis::Basis;
use crate::blocked;
use crate::error::MatchError;
use crate::fmap::a_b;
/// Per face: its unit normal, the gradients of its three hat functions and a third of its area
/// (all zero on a degenerate face, which then contributes nothing).
type FaceGeometry = (Vector3<f64>, [Vector3<f64>; 3], f64);

fn face_geometry(mesh: &TriMesh) -> Vec<FaceGeometry> {
    (0..mesh.triangles().len())
        .map(|fi| {
            let [p0, p1, p2] = mesh.face_points(fi);
            let cross = mesh.face_cross(fi);
            let twice_area = cross.norm();
            if twice_area <= 0.0 || !twice_area.is_finite() {
                return (Vector3::zeros(), [Vector3::zeros(); 3], 0.0);
            }
            let normal = cross / twice_area;
            // ∇φ_j = n × e_j / (2A), e_j the edge opposite corner j.
            let grads = [p2 - p1, p0 - p2, p1 - p0].map(|e| normal.cross(&e) / twice_area);
            (normal, grads, twice_area / 6.0)
        })
        .collect()
}

/// Basis function `c` on a face: `(A/3) Σ_{v∈F} φ_c(v)` (its weight in S) and its gradient.
fn basis_on_face(
    face: &FaceGeometry,
    tri: [usize; 3],
    phi: MatRef<'_, f64>,
    c: usize,
) -> (f64, Vector3<f64>) {
    let (_, g, third) = face;
    let corner = tri.map(|v| phi[(v, c)]);
    (
        third * (corner[0] + corner[1] + corner[2]),
        g[0] * corner[0] + g[1] * corner[1] + g[2] * corner[2],
    )
}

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
    let column = MatRef::from_column_major_slice(f, f.len(), 1);
    Ok(orientation_operators(mesh, basis, column, k)?.swap_remove(0))
}

/// [`orientation_operator`] of every column of `functions` (n × p) at once. The per-face work
/// that does not depend on the function (face geometry, the basis' gradients) is done once per face,
/// and the operators are `O_f = area · Sᵀ H_f` with `S[F, i] = (A_F/3) Σ_{v∈F} φ_i(v)`
/// and `H_f[F, c] = ⟨n × ∇f, ∇φ_c⟩(F)`, summed over blocks of faces for all functions at once
/// (see `blocked.rs`).
pub fn orientation_operators(
    mesh: &TriMesh,
    basis: &Basis<'_>,
    functions: MatRef<'_, f64>,
    k: usize,
) -> Result<Vec<Mat<f64>>, MatchError> {
    basis.require(k, "the orientation operator")?;
    let n = mesh.vertex_count();
    if basis.vertex_count() != n || functions.nrows() != n {
        return Err(MatchError::Dimension(format!(
            "orientation operator on a mesh of {n} vertices with a basis of {} and functions of {}",
            basis.vertex_count(),
            functions.nrows()
        )));
    }
    let phi = basis.leading(k);
    let tris = mesh.triangles();
    let geometry = face_geometry(mesh);
    let p = functions.ncols();
    // The functions row by row, so that a face reads its three corners' values contiguously.
    let mut by_vertex = vec![0.0; n * p];
    for q in 0..p {
        for (v, &x) in functions.col(q).iter().enumerate() {
            by_vertex[v * p + q] = x;
        }
    }
    let area = basis.area();
    Ok(blocked::operators(
        tris.len(),
        k,
        k,
        p,
        |f0, mut left, mut right| {
            let nb = left.nrows();
            // Coordinates apart, face index fastest, so that every column below is one
            // vectorised pass: ∇φ_c (3 × k × nb) and n × ∇f_q (3 × p × nb) on the block's faces.
            let mut grad_phi = vec![0.0; 3 * k * nb];
            let mut rotated = vec![0.0; 3 * p * nb];
            for i in 0..nb {
                let (normal, g, _) = &geometry[f0 + i];
                let tri = tris[f0 + i].map(|v| v as usize);
                for c in 0..k {
                    let (weight, gc) = basis_on_face(&geometry[f0 + i], tri, phi, c);
                    left[(i, c)] = weight;
                    for d in 0..3 {
                        grad_phi[(d * k + c) * nb + i] = gc[d];
                    }
                }
                let values = tri.map(|v| &by_vertex[v * p..(v + 1) * p]);
                for q in 0..p {
                    let grad_f = g[0] * values[0][q] + g[1] * values[1][q] + g[2] * values[2][q];
                    let r = normal.cross(&grad_f) * area;
                    for d in 0..3 {
                        rotated[(d * p + q) * nb + i] = r[d];
                    }
                }
            }
            for q in 0..p {
                let r = |d: usize| &rotated[(d * p + q) * nb..(d * p + q + 1) * nb];
                let (rx, ry, rz) = (r(0), r(1), r(2));
                for c in 0..k {
                    let g = |d: usize| &grad_phi[(d * k + c) * nb..(d * k + c + 1) * nb];
                    let (gx, gy, gz) = (g(0), g(1), g(2));
                    let col = right.as_mut().col_mut(q * k + c).try_as_col_major_mut();
                    let col = match col {
                        Some(c) => c.as_slice_mut(),
                        None => unreachable!("a block column is contiguous"),
                    };
                    for i in 0..nb {
                        col[i] = rx[i] * gx[i] + ry[i] * gy[i] + rz[i] * gz[i];
                    }
                }
            }
        },
    ))
}

/// The orientation operators of functions given by their coefficients in the basis,
/// `f_q = Φ c_q` for the columns c_q of `coefficients` (k × p): the operators of
/// [`orientation_operators`] on those functions, from a tensor that does not depend on them.
/// `O_f` is linear in f, so `O_f = Σ_l c_l T_l` with `T_l = O_{φ_l}`, and
/// `T_l[i, c] = area Σ_F S[F, i] n·(∇φ_l × ∇φ_c)(F)` is antisymmetric in (l, c): k(k−1)/2 columns
/// per face instead of k·p, whatever the number of functions.
pub fn orientation_operators_of_coefficients(
    mesh: &TriMesh,
    basis: &Basis<'_>,
    coefficients: MatRef<'_, f64>,
    k: usize,
) -> Result<Vec<Mat<f64>>, MatchError> {
    basis.require(k, "the orientation operator")?;
    let n = mesh.vertex_count();
    if basis.vertex_count() != n || coefficients.nrows() != k {
        return Err(MatchError::Dimension(format!(
            "orientation operators of {} coefficients in {k} basis functions, on a mesh of {n} \
             vertices with a basis of {}",
            coefficients.nrows(),
            basis.vertex_count()
        )));
    }
    let phi = basis.leading(k);
    let tris = mesh.triangles();
    let geometry = face_geometry(mesh);
    let area = basis.area();
    let pairs = k * k.saturating_sub(1) / 2;
    let pair = |l: usize, c: usize| l * k - l * (l + 1) / 2 + (c - l - 1);
    // P[i, pair(l, c)] = T_l[i, c] for l < c.
    let p = blocked::operators(tris.len(), k, pairs, 1, |f0, mut left, mut right| {
        let nb = left.nrows();
        // ∇φ_c in each face's own orthonormal frame (e1, e2 = n × e1), face index fastest.
        let (mut u, mut w) = (vec![0.0; k * nb], vec![0.0; k * nb]);
        for i in 0..nb {
            let (normal, g, third) = &geometry[f0 + i];
            if *third == 0.0 {
                continue;
            }
            let e1 = g[0].normalize();
            let e2 = normal.cross(&e1);
            let tri = tris[f0 + i].map(|v| v as usize);
            for c in 0..k {
                let (weight, gc) = basis_on_face(&geometry[f0 + i], tri, phi, c);
                left[(i, c)] = weight;
                u[c * nb + i] = area * gc.dot(&e1);
                w[c * nb + i] = gc.dot(&e2);
            }
        }
        // n·(a × b) = a₁b₂ − a₂b₁ in the frame.
        for l in 0..k {
            let (ul, wl) = (&u[l * nb..(l + 1) * nb], &w[l * nb..(l + 1) * nb]);
            for c in l + 1..k {
                let (uc, wc) = (&u[c * nb..(c + 1) * nb], &w[c * nb..(c + 1) * nb]);
                let col = right.as_mut().col_mut(pair(l, c)).try_as_col_major_mut();
                let col = match col {
                    Some(c) => c.as_slice_mut(),
                    None => unreachable!("a block column is contiguous"),
                };
                for i in 0..nb {
                    // area·(∇φ_l)₁ (∇φ_c)₂ − area·(∇φ_c)₁ (∇φ_l)₂, the area folded into u.
                    col[i] = ul[i] * wc[i] - uc[i] * wl[i];
                }
            }
        }
    })
    .swap_remove(0);
    // T as a (k·k) × k matrix, row i + c·k and column l, then every O_q at once.
    let t = Mat::from_fn(k * k, k, |r, l| {
        let (i, c) = (r % k, r / k);
        match l.cmp(&c) {
            std::cmp::Ordering::Less => p[(i, pair(l, c))],
            std::cmp::Ordering::Greater => -p[(i, pair(c, l))],
            std::cmp::Ordering::Equal => 0.0,
        }
    });
    let o = a_b(t.as_ref(), coefficients);
    Ok((0..coefficients.ncols())
        .map(|q| Mat::from_fn(k, k, |i, c| o[(i + c * k, q)]))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmap::at_b;

    /// The definition face by face: ⟨n × ∇f, ∇g⟩ lumped to each face's corners with a third of
    /// its area, then projected, `area · Φᵀ W Φ`.
    fn lumped(mesh: &TriMesh, basis: &Basis<'_>, f: &[f64], k: usize) -> Mat<f64> {
        let phi = basis.leading(k);
        let n = mesh.vertex_count();
        let mut w_phi = Mat::<f64>::zeros(n, k);
        for (fi, tri) in mesh.triangles().iter().enumerate() {
            let [p0, p1, p2] = mesh.face_points(fi);
            let cross = mesh.face_cross(fi);
            let twice_area = cross.norm();
            let normal = cross / twice_area;
            let grads = [p2 - p1, p0 - p2, p1 - p0].map(|e| normal.cross(&e) / twice_area);
            let grad_f: Vector3<f64> = (0..3).map(|j| grads[j] * f[tri[j] as usize]).sum();
            let r = normal.cross(&grad_f);
            for &v in tri {
                for c in 0..k {
                    for j in 0..3 {
                        w_phi[(v as usize, c)] +=
                            twice_area / 6.0 * r.dot(&grads[j]) * phi[(tri[j] as usize, c)];
                    }
                }
            }
        }
        let mut o = at_b(phi, w_phi.as_ref());
        for j in 0..k {
            for i in 0..k {
                o[(i, j)] *= basis.area();
            }
        }
        o
    }

    #[test]
    fn the_batched_operators_equal_the_face_by_face_definition() {
        // A bumpy, irregular grid with an orthonormal-enough basis: the identity on the
        // operator's construction does not need true eigenvectors.
        let (w, h) = (9, 7);
        let mut pos = Vec::new();
        for y in 0..h {
            for x in 0..w {
                let (xf, yf) = (x as f64 + 0.13 * (y % 3) as f64, y as f64 * 0.9);
                pos.push([xf, yf, 0.2 * (xf * 0.7).sin() * (yf * 0.5).cos()]);
            }
        }
        let mut tris = Vec::new();
        for y in 0..h - 1 {
            for x in 0..w - 1 {
                let v = (y * w + x) as u32;
                tris.push([v, v + 1, v + w as u32]);
                tris.push([v + 1, v + 1 + w as u32, v + w as u32]);
            }
        }
        let mesh = TriMesh::new(pos.clone(), tris).unwrap();
        let n = pos.len();
        let k = 6;
        let vectors = Mat::from_fn(n, k, |v, c| ((v * (c + 2)) as f64 * 0.37).sin());
        let values: Vec<f64> = (0..k).map(|c| c as f64).collect();
        let mass = mesh.vertex_areas(asmw_mesh::VertexAreas::MixedVoronoi);
        let basis = Basis::new(&values, vectors.as_ref(), &mass).unwrap();
        let fs = Mat::from_fn(n, 3, |v, q| {
            let p = pos[v];
            [p[0] * p[1], (p[0] + 2.0 * p[2]).cos(), p[1] * p[1] - p[0]][q]
        });
        let batched = orientation_operators(&mesh, &basis, fs.as_ref(), k).unwrap();
        assert_eq!(batched.len(), 3);
        for (q, o) in batched.iter().enumerate() {
            let f: Vec<f64> = fs.col(q).iter().copied().collect();
            let reference = lumped(&mesh, &basis, &f, k);
            let scale = (0..k)
                .flat_map(|i| (0..k).map(move |j| (i, j)))
                .map(|(i, j)| reference[(i, j)].abs())
                .fold(0.0, f64::max);
            assert!(scale > 1e-6);
            for j in 0..k {
                for i in 0..k {
                    assert!(
                        (o[(i, j)] - reference[(i, j)]).abs() < 1e-12 * scale,
                        "function {q} entry ({i}, {j}): {} against {}",
                        o[(i, j)],
                        reference[(i, j)]
                    );
                }
            }
            let single = orientation_operator(&mesh, &basis, &f, k).unwrap();
            assert_eq!(&single, o);
        }
        assert!(orientation_operators(&mesh, &basis, fs.subrows(0, n - 1), k).is_err());

        // From coefficients: the operators of Φ c, through the antisymmetric tensor.
        let coef = Mat::from_fn(k, 4, |l, q| ((l * 5 + q * 3) as f64 * 0.71).cos());
        let from_coef =
            orientation_operators_of_coefficients(&mesh, &basis, coef.as_ref(), k).unwrap();
        let functions = basis.leading(k) * &coef;
        let direct = orientation_operators(&mesh, &basis, functions.as_ref(), k).unwrap();
        for (a, b) in from_coef.iter().zip(&direct) {
            let scale = b.norm_max();
            assert!(scale > 1e-6);
            assert!(
                (a - b).norm_max() < 1e-12 * scale,
                "{:e}",
                (a - b).norm_max()
            );
        }
        assert!(
            orientation_operators_of_coefficients(&mesh, &basis, coef.subrows(0, k - 1), k)
                .is_err()
        );
    }
}
