//! `FunctionalMap`: a linear map between the coefficient spaces of two eigenbases, and the two
//! conversions pointwise ↔ functional (spec §1: mass-weighted projection; recovery direct or
//! adjoint, each an exact nearest-neighbour query in k dimensions).
//!
//! Convention: a functional map `C` (k_to × k_from) carries a function on shape `from`,
//! written in `from`'s basis, to one on shape `to`. It is the pullback of a pointwise map
//! `to → from` (one vertex of `from` for each vertex of `to`): `C = Φ_toᵀ M_to Π Φ_from`.
//! So the map that sends each vertex of a source S to a vertex of a target T comes from a
//! functional map with `from = T`, `to = S`.

use faer::linalg::matmul::matmul;
use faer::linalg::solvers::Solve;
use faer::{Accum, Mat, MatRef, Par, Side};

use crate::basis::Basis;
use crate::error::MatchError;
use crate::nearest::nearest_neighbours;

/// How a pointwise map is read off a functional map `C` (k_to × k_from), for every vertex `t`
/// of `to`, as the nearest vertex `f` of `from`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Recovery {
    /// Row `t` of `Φ_to` against the rows of `Φ_from Cᵀ` (k_to dimensions; pyFM's default,
    /// exact when C is orthonormal, as it is between isometric shapes).
    #[default]
    Direct,
    /// Row `t` of `Φ_to C` against the rows of `Φ_from` (k_from dimensions): the least-squares
    /// reading of `Π Φ_from ≈ Φ_to C`, right for any C (pyFM's `use_adj=True`).
    Adjoint,
}

/// A functional map: `k_to × k_from`, carrying coefficients in `from`'s first `k_from`
/// eigenvectors to coefficients in `to`'s first `k_to`.
#[derive(Debug, Clone, PartialEq)]
pub struct FunctionalMap {
    matrix: Mat<f64>,
}

/// The matrix parallelism of the products here: all of rayon's threads.
pub(crate) fn par() -> Par {
    Par::rayon(0)
}

/// Rows `rows` of the first `k` columns of `m`, as a new matrix.
pub(crate) fn gather_rows(m: MatRef<'_, f64>, rows: &[usize], k: usize) -> Mat<f64> {
    Mat::from_fn(rows.len(), k, |i, c| m[(rows[i], c)])
}

/// `aᵀ b` for tall `a` (n × p) and `b` (n × q).
pub(crate) fn at_b(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Mat<f64> {
    let mut out = Mat::<f64>::zeros(a.ncols(), b.ncols());
    matmul(out.as_mut(), Accum::Replace, a.transpose(), b, 1.0, par());
    out
}

/// `a b`.
pub(crate) fn a_b(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Mat<f64> {
    let mut out = Mat::<f64>::zeros(a.nrows(), b.ncols());
    matmul(out.as_mut(), Accum::Replace, a, b, 1.0, par());
    out
}

/// `a bᵀ`.
pub(crate) fn a_bt(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Mat<f64> {
    let mut out = Mat::<f64>::zeros(a.nrows(), b.nrows());
    matmul(out.as_mut(), Accum::Replace, a, b.transpose(), 1.0, par());
    out
}

/// The functional map whose columns best explain `gathered` (n × k_from, row t = the `from`
/// coefficients of the vertex that `t` maps to) in the rows `to_rows` (n × k_to): with masses,
/// the M-weighted projection `to_rowsᵀ M gathered` (exact when the rows are a whole
/// M-orthonormal basis); without, the least-squares solution (for subsampled rows).
pub(crate) fn fit_rows(
    to_rows: MatRef<'_, f64>,
    mass: Option<&[f64]>,
    gathered: MatRef<'_, f64>,
) -> Result<Mat<f64>, MatchError> {
    match mass {
        Some(m) => {
            let weighted = Mat::from_fn(to_rows.nrows(), to_rows.ncols(), |i, c| {
                m[i] * to_rows[(i, c)]
            });
            Ok(at_b(weighted.as_ref(), gathered))
        }
        None => {
            let llt = gram_factor(to_rows)?;
            let mut rhs = at_b(to_rows, gathered);
            llt.solve_in_place(rhs.as_mut());
            Ok(rhs)
        }
    }
}

/// The Cholesky factorisation of `rowsᵀ rows`, or why the rows cannot carry their columns.
fn gram_factor(rows: MatRef<'_, f64>) -> Result<faer::linalg::solvers::Llt<f64>, MatchError> {
    at_b(rows, rows).llt(Side::Lower).map_err(|e| {
        MatchError::Numerical(format!(
            "the {} sampled rows do not span {} basis functions ({e:?}); use more samples",
            rows.nrows(),
            rows.ncols()
        ))
    })
}

/// [`fit_rows`] prepared for one set of rows and every leading size up to theirs, as ZoomOut
/// asks it once per iteration: without masses the Gram matrix is factored once, since the
/// Cholesky factor of a leading block of a Gram matrix is the leading block of its factor.
pub(crate) struct RowFit<'a> {
    rows: MatRef<'a, f64>,
    mass: Option<&'a [f64]>,
    /// Lower Cholesky factor of rowsᵀ rows (without masses).
    factor: Option<Mat<f64>>,
}

impl<'a> RowFit<'a> {
    pub(crate) fn new(rows: MatRef<'a, f64>, mass: Option<&'a [f64]>) -> Result<Self, MatchError> {
        let factor = match mass {
            Some(_) => None,
            None => Some(gram_factor(rows)?.L().to_owned()),
        };
        Ok(RowFit { rows, mass, factor })
    }

    /// [`fit_rows`] of the first `k` columns of the rows.
    pub(crate) fn fit(&self, k: usize, gathered: MatRef<'_, f64>) -> Result<Mat<f64>, MatchError> {
        let rows = self.rows.subcols(0, k);
        match &self.factor {
            None => fit_rows(rows, self.mass, gathered),
            Some(l) => {
                let l = l.as_ref().submatrix(0, 0, k, k);
                let mut rhs = at_b(rows, gathered);
                faer::linalg::triangular_solve::solve_lower_triangular_in_place(
                    l,
                    rhs.as_mut(),
                    Par::Seq,
                );
                faer::linalg::triangular_solve::solve_upper_triangular_in_place(
                    l.transpose(),
                    rhs.as_mut(),
                    Par::Seq,
                );
                Ok(rhs)
            }
        }
    }
}

/// For every row of `to_rows` (n_to × k_to), the nearest row of `from_rows` (n_from × k_from)
/// under `c` read as `recovery` says. `area_ratio` is `area_from / area_to`: with
/// mass-orthonormal bases, a functional map between shapes of areas A_from and A_to is
/// `sqrt(A_to / A_from)` times an orthonormal one, so its inverse is `(A_from / A_to) Cᵀ`, and
/// the direct reading compares `Φ_to` with `(A_from / A_to) Φ_from Cᵀ` (without the factor,
/// a shape and its copy scaled by 1.7 are mismatched at 17 % of the vertices).
pub(crate) fn recover_rows(
    c: MatRef<'_, f64>,
    from_rows: MatRef<'_, f64>,
    to_rows: MatRef<'_, f64>,
    recovery: Recovery,
    area_ratio: f64,
) -> Result<Vec<usize>, MatchError> {
    match recovery {
        Recovery::Direct => {
            let data = a_bt(from_rows, c) * faer::Scale(area_ratio);
            nearest_neighbours(to_rows, data.as_ref())
        }
        Recovery::Adjoint => {
            let query = a_b(to_rows, c);
            nearest_neighbours(query.as_ref(), from_rows)
        }
    }
}

/// Checks that `map` is a map from `to`'s vertices into `from`'s.
pub(crate) fn check_map(map: &[usize], from: usize, to: usize) -> Result<(), MatchError> {
    if map.len() != to {
        return Err(MatchError::Dimension(format!(
            "a pointwise map of {} entries for a shape of {to} vertices",
            map.len()
        )));
    }
    if let Some((t, &f)) = map.iter().enumerate().find(|(_, &f)| f >= from) {
        return Err(MatchError::Dimension(format!(
            "vertex {t} is mapped to vertex {f}, but the other shape has {from} vertices"
        )));
    }
    Ok(())
}

impl FunctionalMap {
    /// Wraps a k_to × k_from matrix (every entry finite).
    pub fn new(matrix: Mat<f64>) -> Result<Self, MatchError> {
        for j in 0..matrix.ncols() {
            if let Some(i) = (0..matrix.nrows()).find(|&i| !matrix[(i, j)].is_finite()) {
                return Err(MatchError::Invalid(format!(
                    "functional map entry ({i}, {j}) is {}",
                    matrix[(i, j)]
                )));
            }
        }
        if matrix.nrows() == 0 || matrix.ncols() == 0 {
            return Err(MatchError::Invalid("an empty functional map".into()));
        }
        Ok(FunctionalMap { matrix })
    }

    /// The k × k identity (a shape onto itself, or onto a copy with the same basis).
    pub fn identity(k: usize) -> Self {
        FunctionalMap {
            matrix: Mat::identity(k.max(1), k.max(1)),
        }
    }

    /// The pullback of the pointwise map `map` (`map[t]` the vertex of `from` for vertex `t` of
    /// `to`): `C = Φ_to[:, :k_to]ᵀ M_to Φ_from[map, :k_from]`.
    pub fn from_pointwise(
        map: &[usize],
        from: &Basis<'_>,
        to: &Basis<'_>,
        k_from: usize,
        k_to: usize,
    ) -> Result<Self, MatchError> {
        from.require(k_from, "the functional map's source side")?;
        to.require(k_to, "the functional map's target side")?;
        check_map(map, from.vertex_count(), to.vertex_count())?;
        let gathered = gather_rows(from.vectors(), map, k_from);
        let c = fit_rows(to.leading(k_to), Some(to.mass()), gathered.as_ref())?;
        Ok(FunctionalMap { matrix: c })
    }

    /// The pointwise map `to → from` this functional map encodes: for every vertex of `to`, the
    /// nearest vertex of `from` in the spectral embedding (exact, blocked and parallel).
    pub fn pointwise(
        &self,
        from: &Basis<'_>,
        to: &Basis<'_>,
        recovery: Recovery,
    ) -> Result<Vec<usize>, MatchError> {
        from.require(self.k_from(), "recovering a pointwise map (source side)")?;
        to.require(self.k_to(), "recovering a pointwise map (target side)")?;
        recover_rows(
            self.matrix.as_ref(),
            from.leading(self.k_from()),
            to.leading(self.k_to()),
            recovery,
            from.area() / to.area(),
        )
    }

    /// The matrix, k_to × k_from.
    pub fn matrix(&self) -> MatRef<'_, f64> {
        self.matrix.as_ref()
    }

    /// Number of `from` basis functions (columns).
    pub fn k_from(&self) -> usize {
        self.matrix.ncols()
    }

    /// Number of `to` basis functions (rows).
    pub fn k_to(&self) -> usize {
        self.matrix.nrows()
    }

    /// The leading `k_to × k_from` block.
    pub fn truncated(&self, k_from: usize, k_to: usize) -> Result<Self, MatchError> {
        if k_from == 0 || k_to == 0 || k_from > self.k_from() || k_to > self.k_to() {
            return Err(MatchError::Invalid(format!(
                "cannot truncate a {}x{} functional map to {k_to}x{k_from}",
                self.k_to(),
                self.k_from()
            )));
        }
        Ok(FunctionalMap {
            matrix: self.matrix.subrows(0, k_to).subcols(0, k_from).to_owned(),
        })
    }

    /// `Cᵀ`: for an isometry between shapes of equal area (orthonormal C) the inverse map,
    /// `to` functions carried to `from`; see [`FunctionalMap::reversed`] for any areas.
    pub fn transposed(&self) -> Self {
        FunctionalMap {
            matrix: self.matrix.transpose().to_owned(),
        }
    }

    /// The inverse map for a near-isometry up to scale, `to` functions carried to `from`:
    /// `(area_from / area_to) Cᵀ`, since with mass-orthonormal bases C is
    /// `sqrt(area_to / area_from)` times an orthonormal matrix. `from` and `to` are the bases
    /// this map was made with.
    pub fn reversed(&self, from: &Basis<'_>, to: &Basis<'_>) -> Self {
        FunctionalMap {
            matrix: self.matrix.transpose() * faer::Scale(from.area() / to.area()),
        }
    }

    /// `‖C Cᵀ − I‖_F / √k_to`: zero for an orthonormal map (an isometry's).
    pub fn orthogonality_defect(&self) -> f64 {
        let cct = a_bt(self.matrix.as_ref(), self.matrix.as_ref());
        let k = cct.nrows();
        let mut s = 0.0;
        for j in 0..k {
            for i in 0..k {
                let d = cct[(i, j)] - if i == j { 1.0 } else { 0.0 };
                s += d * d;
            }
        }
        (s / k as f64).sqrt()
    }
}
