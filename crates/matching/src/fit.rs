//! The functional map from descriptors (spec §1): the minimiser of
//!
//! ```text
//! E(C) = w_d ‖C A − B‖²                       descriptor preservation
//!      + w_l Σ_ij C_ij² μ_ij                   Laplacian commutativity, μ_ij ∝ (λ_to,i − λ_from,j)²
//!      + w_c Σ_q ‖C D_from,q − D_to,q C‖²      descriptor commutativity
//!      + w_o Σ_q ‖C O_from,q − O_to,q C‖²      orientation preservation
//! ```
//!
//! Every term is quadratic in C, so the minimiser solves one linear least-squares problem in
//! vec(C) (k_to·k_from unknowns), solved exactly here through its normal equations and a dense
//! Cholesky factorisation — no iterative optimiser, no tolerance.
//!
//! Normalisations (each makes the energy invariant to a global scaling of either shape, so the
//! weights mean the same on every collection): descriptor columns have unit L²(M) norm on their
//! shape; μ is divided by its Frobenius norm (as pyFM does); the commutativity operators use the
//! descriptor columns scaled to unit root-mean-square, `D_q = Φᵀ M diag(f_q) Φ`; the orientation
//! operators are those of [`crate::orientation::orientation_operators_of_coefficients`] on the same functions
//! projected onto the basis, scaled (as pyFM does) so that at the identity matrix the orientation
//! term is w_o times the sum of the other three: w_o is relative, whatever the operators' own
//! scale (their entries grow like area × λ_k; unscaled, w_o = 1 was 10⁵ times the descriptor term).

use asmw_mesh::TriMesh;
use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef, Side};

use crate::basis::Basis;
use crate::columns::mass_norms;
use crate::error::MatchError;
use crate::fmap::{a_b, a_bt, at_b, fit_rows, FunctionalMap};
use crate::orientation::orientation_operators_of_coefficients;

/// The relative ridge added to the normal equations (see [`FitProblem::solve`]).
pub const RIDGE: f64 = 1e-10;

/// The default size of the fit, k × k (its leading k_init × k_init block, 20 by default, then
/// starts ZoomOut). Measured with `both-ways` and the orientation factor in the map score
/// (README, "The orientation in the map score"): 20 is better on FAUST_r (all 300 pairs both
/// ways: 0.0210 with 11 directed pairs above 0.06, against 0.0230 with 18) but worse elsewhere
/// (first 40 pairs both ways: TOSCA_r_iso 0.0312 against 0.0295, TOSCA_r_noniso 0.2700 against
/// 0.2233), so 30 stays.
pub const FIT_SIZE: usize = 30;

/// The weights and sizes of the fit. Defaults measured on FAUST_r, TOSCA_r and the synthetic
/// collection (README, "Dense maps").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitOptions {
    /// Basis functions of the `from` shape (columns of C).
    pub k_from: usize,
    /// Basis functions of the `to` shape (rows of C).
    pub k_to: usize,
    /// w_d, descriptor preservation.
    pub descriptor_weight: f64,
    /// w_l, Laplacian commutativity.
    pub laplacian_weight: f64,
    /// w_c, descriptor commutativity.
    pub commutativity_weight: f64,
    /// w_o, orientation preservation (needs both meshes).
    pub orientation_weight: f64,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            k_from: FIT_SIZE,
            k_to: FIT_SIZE,
            descriptor_weight: 1.0,
            laplacian_weight: 1e-2,
            commutativity_weight: 0.1,
            orientation_weight: 0.0,
        }
    }
}

/// One side of the fit: its eigenbasis, its descriptors (n × p, the same p columns on both
/// sides) and, for the orientation term, its mesh.
#[derive(Debug, Clone, Copy)]
pub struct FitShape<'a> {
    /// The eigenbasis (isotropic LBO).
    pub basis: Basis<'a>,
    /// Descriptors, one row per vertex of the basis.
    pub descriptors: MatRef<'a, f64>,
    /// The mesh (required when `orientation_weight > 0`).
    pub mesh: Option<&'a TriMesh>,
}

/// The fit's quadratic problem, assembled: the reduced descriptors and operators of both sides.
/// [`FitProblem::energy`] evaluates E(C) term by term (what the tests check the solve against).
#[derive(Debug, Clone)]
pub struct FitProblem {
    opts: FitOptions,
    /// A = Φ_fromᵀ M F_from (k_from × p).
    a: Mat<f64>,
    /// B = Φ_toᵀ M F_to (k_to × p).
    b: Mat<f64>,
    /// μ_ij (k_to × k_from).
    mu: Mat<f64>,
    /// (D_from,q, D_to,q).
    commutators: Vec<(Mat<f64>, Mat<f64>)>,
    /// (O_from,q, O_to,q).
    orientations: Vec<(Mat<f64>, Mat<f64>)>,
}

/// An operator on each side, (X on `from`, Y on `to`), as the commutator terms pair them.
type OperatorPair = (Mat<f64>, Mat<f64>);

/// `Φᵀ M diag(r f_q) Φ` (k × k) for every column f_q of `f`. Each is symmetric, so all of them
/// come from one product: `Pᵀ W` (k(k+1)/2 × p), where row i of P holds the products
/// φ_c(i) φ_c'(i) for c ≤ c' and W = r M F, summed over cache-sized blocks of vertices (see
/// `blocked.rs`) — half the arithmetic of multiplying Φᵀ by each M diag(f_q) Φ.
fn multiplication_operators(basis: &Basis<'_>, f: &Mat<f64>, r: f64, k: usize) -> Vec<Mat<f64>> {
    let phi = basis.leading(k);
    let (n, p) = (phi.nrows(), f.ncols());
    let pairs = k * (k + 1) / 2;
    // Column of the pair (c, c') for c ≤ c'.
    let pair = |c: usize, d: usize| c * k - c * (c + 1) / 2 + d;
    let sums = crate::blocked::operators(n, pairs, p, 1, |v0, mut left, mut right| {
        let nb = left.nrows();
        for c in 0..k {
            let a = phi.col(c).subrows(v0, nb);
            for d in c..k {
                let b = phi.col(d).subrows(v0, nb);
                for (i, x) in left.as_mut().col_mut(pair(c, d)).iter_mut().enumerate() {
                    *x = a[i] * b[i];
                }
            }
        }
        let mass = &basis.mass()[v0..v0 + nb];
        for q in 0..p {
            let fq = f.col(q).subrows(v0, nb);
            for (i, x) in right.as_mut().col_mut(q).iter_mut().enumerate() {
                *x = mass[i] * r * fq[i];
            }
        }
    })
    .swap_remove(0);
    (0..p)
        .map(|q| Mat::from_fn(k, k, |c, d| sums[(pair(c.min(d), c.max(d)), q)]))
        .collect()
}

/// `‖C X − Y C‖²_F`.
fn commutator_sq(c: MatRef<'_, f64>, x: &Mat<f64>, y: &Mat<f64>) -> f64 {
    let cx = a_b(c, x.as_ref());
    let yc = a_b(y.as_ref(), c);
    let mut s = 0.0;
    for j in 0..cx.ncols() {
        for i in 0..cx.nrows() {
            s += (cx[(i, j)] - yc[(i, j)]).powi(2);
        }
    }
    s
}

impl FitProblem {
    /// Projects the descriptors and builds the operators of both sides.
    pub fn new(
        from: &FitShape<'_>,
        to: &FitShape<'_>,
        opts: &FitOptions,
    ) -> Result<Self, MatchError> {
        let (kf, kt) = (opts.k_from, opts.k_to);
        from.basis.require(kf, "the fit (source side)")?;
        to.basis.require(kt, "the fit (target side)")?;
        for (s, side) in [(from, "source"), (to, "target")] {
            if s.descriptors.nrows() != s.basis.vertex_count() {
                return Err(MatchError::Dimension(format!(
                    "{side} descriptors have {} rows for a basis of {} vertices",
                    s.descriptors.nrows(),
                    s.basis.vertex_count()
                )));
            }
        }
        let p = from.descriptors.ncols();
        if to.descriptors.ncols() != p || p == 0 {
            return Err(MatchError::Dimension(format!(
                "descriptors of {} and {} columns",
                p,
                to.descriptors.ncols()
            )));
        }
        let weights = [
            opts.descriptor_weight,
            opts.laplacian_weight,
            opts.commutativity_weight,
            opts.orientation_weight,
        ];
        if weights.iter().any(|w| !(w.is_finite() && *w >= 0.0)) {
            return Err(MatchError::Invalid(format!(
                "fit weights must be finite and non-negative: {weights:?}"
            )));
        }
        let meshes = match (from.mesh, to.mesh) {
            (Some(a), Some(b)) => Some((a, b)),
            _ if opts.orientation_weight > 0.0 => {
                return Err(MatchError::Invalid(
                    "the orientation term needs both meshes".into(),
                ))
            }
            _ => None,
        };
        // Columns that vanish on either side carry no information and are left out.
        let (na, nb) = (
            mass_norms(from.descriptors, from.basis.mass()),
            mass_norms(to.descriptors, to.basis.mass()),
        );
        let usable = |n: f64| n > 0.0 && n.is_finite();
        let mut kept = Vec::new();
        for c in 0..p {
            if usable(na[c]) && usable(nb[c]) {
                kept.push(c);
            } else if from.descriptors.col(c).iter().any(|x| !x.is_finite())
                || to.descriptors.col(c).iter().any(|x| !x.is_finite())
            {
                return Err(MatchError::Invalid(format!(
                    "descriptor column {c} is not finite"
                )));
            }
        }
        if kept.is_empty() {
            return Err(MatchError::Invalid(
                "every descriptor column vanishes".into(),
            ));
        }
        // Unit L²(M) columns on each side.
        let unit = |f: MatRef<'_, f64>, norms: &[f64]| {
            Mat::from_fn(f.nrows(), kept.len(), |i, q| {
                f[(i, kept[q])] / norms[kept[q]]
            })
        };
        let (fa, fb) = (unit(from.descriptors, &na), unit(to.descriptors, &nb));
        let a = fit_rows(from.basis.leading(kf), Some(from.basis.mass()), fa.as_ref())?;
        let b = fit_rows(to.basis.leading(kt), Some(to.basis.mass()), fb.as_ref())?;
        let (lf, lt) = (from.basis.values(), to.basis.values());
        let mut mu = Mat::from_fn(kt, kf, |i, j| (lt[i] - lf[j]).powi(2));
        let norm = mu.norm_l2();
        if norm > 0.0 {
            mu = Mat::from_fn(kt, kf, |i, j| mu[(i, j)] / norm);
        }
        // The unit-RMS column q is √area times the unit-L² one.
        let (ra, rb) = (from.basis.area().sqrt(), to.basis.area().sqrt());
        let mut commutators = Vec::new();
        if opts.commutativity_weight > 0.0 {
            let (da, db) = rayon::join(
                || multiplication_operators(&from.basis, &fa, ra, kf),
                || multiplication_operators(&to.basis, &fb, rb, kt),
            );
            commutators = da.into_iter().zip(db).collect();
        }
        let mut orientations = Vec::new();
        if let (Some((ma, mb)), true) = (meshes, opts.orientation_weight > 0.0) {
            // The unit-RMS functions projected onto the bases, √area Φ A (and Φ B), by their
            // coefficients √area A.
            let (ca, cb) = (&a * faer::Scale(ra), &b * faer::Scale(rb));
            let (oa, ob) = rayon::join(
                || orientation_operators_of_coefficients(ma, &from.basis, ca.as_ref(), kf),
                || orientation_operators_of_coefficients(mb, &to.basis, cb.as_ref(), kt),
            );
            orientations = oa?.into_iter().zip(ob?).collect();
        }
        let mut problem = FitProblem {
            opts: *opts,
            a,
            b,
            mu,
            commutators,
            orientations: Vec::new(),
        };
        if !orientations.is_empty() {
            // The orientation energy is relative (as pyFM scales it): at the identity matrix it
            // equals w_o times the other terms' energy there, so w_o means the same whatever the
            // operators' own scale (their entries grow like the eigenvalues, area × λ_k).
            let eye = Mat::<f64>::from_fn(kt, kf, |i, j| if i == j { 1.0 } else { 0.0 });
            let native: f64 = problem.energy_terms(eye.as_ref())?[..3].iter().sum();
            let own: f64 = orientations
                .iter()
                .map(|(x, y)| commutator_sq(eye.as_ref(), x, y))
                .sum();
            if own > 0.0 && native > 0.0 {
                let s = (native / own).sqrt();
                for (x, y) in &mut orientations {
                    *x = &*x * faer::Scale(s);
                    *y = &*y * faer::Scale(s);
                }
            }
            problem.orientations = orientations;
        }
        Ok(problem)
    }

    /// E(C), term by term: `[descriptor, Laplacian, commutativity, orientation]`, each already
    /// multiplied by its weight.
    pub fn energy_terms(&self, c: MatRef<'_, f64>) -> Result<[f64; 4], MatchError> {
        let (kt, kf) = (self.opts.k_to, self.opts.k_from);
        if c.nrows() != kt || c.ncols() != kf {
            return Err(MatchError::Dimension(format!(
                "a {}x{} map for a {kt}x{kf} fit",
                c.nrows(),
                c.ncols()
            )));
        }
        let ca = a_b(c, self.a.as_ref());
        let mut d = 0.0;
        for j in 0..ca.ncols() {
            for i in 0..kt {
                d += (ca[(i, j)] - self.b[(i, j)]).powi(2);
            }
        }
        let mut l = 0.0;
        for j in 0..kf {
            for i in 0..kt {
                l += c[(i, j)].powi(2) * self.mu[(i, j)];
            }
        }
        let comm: f64 = self
            .commutators
            .iter()
            .map(|(x, y)| commutator_sq(c, x, y))
            .sum();
        let orient: f64 = self
            .orientations
            .iter()
            .map(|(x, y)| commutator_sq(c, x, y))
            .sum();
        let o = &self.opts;
        Ok([
            o.descriptor_weight * d,
            o.laplacian_weight * l,
            o.commutativity_weight * comm,
            o.orientation_weight * orient,
        ])
    }

    /// E(C).
    pub fn energy(&self, c: MatRef<'_, f64>) -> Result<f64, MatchError> {
        Ok(self.energy_terms(c)?.iter().sum())
    }

    /// The orientation operators (O_from,q, O_to,q), empty unless the orientation term is on.
    pub fn orientation_operators(&self) -> &[(Mat<f64>, Mat<f64>)] {
        &self.orientations
    }

    /// Adds `Σ_groups w Σ_q L_qᵀ L_q` to `h`, `L_q vec C = vec(C X_q − Y_q C)`, for every group
    /// `(operators, w)` at once: `(Σ w X Xᵀ) ⊗ I + I ⊗ (Σ w YᵀY) − T − Tᵀ`,
    /// `T[(i,j),(i',j')] = Σ w X_q[j,j'] Y_q[i,i']` (one GEMM and one pass over h for all groups).
    fn add_commutators(&self, h: &mut Mat<f64>, groups: &[(&[OperatorPair], f64)]) {
        let used: Vec<(&OperatorPair, f64)> = groups
            .iter()
            .filter(|(_, w)| *w > 0.0)
            .flat_map(|(ops, w)| ops.iter().map(move |o| (o, *w)))
            .collect();
        if used.is_empty() {
            return;
        }
        let (kt, kf) = (self.opts.k_to, self.opts.k_from);
        let mut xx = Mat::<f64>::zeros(kf, kf);
        let mut yy = Mat::<f64>::zeros(kt, kt);
        let q = used.len();
        let mut px = Mat::<f64>::zeros(kf * kf, q);
        let mut py = Mat::<f64>::zeros(kt * kt, q);
        for (qi, ((x, y), w)) in used.iter().enumerate() {
            xx += a_bt(x.as_ref(), x.as_ref()) * faer::Scale(*w);
            yy += at_b(y.as_ref(), y.as_ref()) * faer::Scale(*w);
            for jp in 0..kf {
                for j in 0..kf {
                    px[(j + jp * kf, qi)] = w * x[(j, jp)];
                }
            }
            for ip in 0..kt {
                for i in 0..kt {
                    py[(i + ip * kt, qi)] = y[(i, ip)];
                }
            }
        }
        let cross = a_bt(px.as_ref(), py.as_ref()); // [(j,j'), (i,i')]
        for jp in 0..kf {
            for ip in 0..kt {
                let col = ip + jp * kt;
                for j in 0..kf {
                    for i in 0..kt {
                        let row = i + j * kt;
                        let mut v =
                            -cross[(j + jp * kf, i + ip * kt)] - cross[(jp + j * kf, ip + i * kt)];
                        if i == ip {
                            v += xx[(j, jp)];
                        }
                        if j == jp {
                            v += yy[(i, ip)];
                        }
                        h[(row, col)] += v;
                    }
                }
            }
        }
    }

    /// The exact minimiser of E: the normal equations `H vec C = r` solved by Cholesky, with a
    /// ridge of [`RIDGE`] times H's mean diagonal so that directions E leaves free (equal
    /// eigenvalues, dependent descriptors) get the smallest coefficients instead of a failure.
    pub fn solve(&self) -> Result<FunctionalMap, MatchError> {
        let (kt, kf) = (self.opts.k_to, self.opts.k_from);
        let n = kt * kf;
        let o = &self.opts;
        let mut h = Mat::<f64>::zeros(n, n);
        // Descriptor term: (A Aᵀ) ⊗ I and r = vec(B Aᵀ).
        let aat = a_bt(self.a.as_ref(), self.a.as_ref());
        let bat = a_bt(self.b.as_ref(), self.a.as_ref());
        for jp in 0..kf {
            for j in 0..kf {
                let v = o.descriptor_weight * aat[(j, jp)];
                for i in 0..kt {
                    h[(i + j * kt, i + jp * kt)] += v;
                }
            }
        }
        for j in 0..kf {
            for i in 0..kt {
                h[(i + j * kt, i + j * kt)] += o.laplacian_weight * self.mu[(i, j)];
            }
        }
        self.add_commutators(
            &mut h,
            &[
                (&self.commutators, o.commutativity_weight),
                (&self.orientations, o.orientation_weight),
            ],
        );
        // A ridge of 1e-10 of the mean diagonal: it changes the minimiser by ~1e-10 where the
        // energy is definite and picks the smallest C along directions it leaves free (equal
        // eigenvalues and dependent descriptors, e.g. on a symmetric shape).
        let ridge = RIDGE * (0..n).map(|i| h[(i, i)]).sum::<f64>() / n as f64;
        for i in 0..n {
            h[(i, i)] += ridge.max(f64::MIN_POSITIVE);
        }
        let mut rhs = Mat::from_fn(n, 1, |r, _| o.descriptor_weight * bat[(r % kt, r / kt)]);
        let llt = h.llt(Side::Lower).map_err(|e| {
            MatchError::Numerical(format!(
                "the fit's normal equations are singular ({e:?}): raise the Laplacian weight or lower k"
            ))
        })?;
        llt.solve_in_place(rhs.as_mut());
        FunctionalMap::new(Mat::from_fn(kt, kf, |i, j| rhs[(i + j * kt, 0)]))
    }
}

/// The functional map from `from` to `to` fitted to their descriptors (spec §1).
pub fn fit_functional_map(
    from: &FitShape<'_>,
    to: &FitShape<'_>,
    opts: &FitOptions,
) -> Result<FunctionalMap, MatchError> {
    FitProblem::new(from, to, opts)?.solve()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_multiplication_operators_are_their_definition() {
        // Φᵀ M diag(r f_q) Φ, formed entry by entry, on more vertices than one block.
        let (n, k, p) = (203, 7, 3);
        let phi = Mat::from_fn(n, k, |i, c| ((i * (c + 2)) as f64 * 0.37 + c as f64).sin());
        let mass: Vec<f64> = (0..n).map(|i| 0.5 + (i % 5) as f64 * 0.1).collect();
        let values: Vec<f64> = (0..k).map(|c| c as f64).collect();
        let basis = Basis::new(&values, phi.as_ref(), &mass).unwrap();
        let f = Mat::from_fn(n, p, |i, q| ((i + 3 * q) as f64 * 0.11).cos());
        let r = 1.7;
        let ops = multiplication_operators(&basis, &f, r, k);
        assert_eq!(ops.len(), p);
        for (q, op) in ops.iter().enumerate() {
            for c in 0..k {
                for d in 0..k {
                    let want: f64 = (0..n)
                        .map(|i| phi[(i, c)] * mass[i] * r * f[(i, q)] * phi[(i, d)])
                        .sum();
                    assert!(
                        (op[(c, d)] - want).abs() < 1e-12 * want.abs().max(1.0),
                        "{q} {c} {d}"
                    );
                }
            }
        }
    }
}
