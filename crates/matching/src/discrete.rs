//! The discrete optimisation (Ren, Melzi, Wonka & Ovsjanikov 2021; spec §3): ZoomOut with both
//! directions at once and more terms in the pointwise step. At each size k the two functional
//! maps are fitted with the bijectivity term, then each pointwise map is one exact
//! nearest-neighbour query on concatenated, weighted embeddings:
//!
//! ```text
//! source side (query)              target side (data)                    term
//! √area_S Φ_S / √k               · √area_S (w_o Φ_T C_TS⁻¹ + w_b Φ_T C_ST)  coupling and bijectivity
//!                                   / (w_o + w_b) …, plus their spread as a per-row offset
//! w_l Φ_S Λ̃_S / √k               · w_l Φ_T Λ̃_T C_TS⁻¹ / √k               Laplacian commutativity
//! w_d F̃_S / √p                   · w_d F̃_T / √p                          descriptors
//! ```
//!
//! (`C_TS` the k × k map of functions on T to S that the map S → T induces, `C_ST` the other
//! direction's, `C_TS⁻¹ = (area_T / area_S) C_TSᵀ` its inverse for a near-isometry up to scale,
//! `Λ̃` the eigenvalues divided by the k-th, `F̃` the descriptors with unit
//! root-mean-square columns projected onto the first k eigenvectors.) Each pointwise map stays a
//! true vertex-to-vertex map. With the descriptor term the orientation that ASMWD carries is
//! kept in every step, where plain ZoomOut only sees it in its start.

use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef, Side};

use crate::basis::Basis;
use crate::columns::unit_rms;
use crate::error::MatchError;
use crate::fmap::{a_b, a_bt, at_b, check_map, fit_rows, gather_rows, FunctionalMap};
use crate::nearest::nearest_neighbours;
use crate::zoomout::ZoomOutOptions;

/// The weights of the discrete optimisation's terms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscreteOptions {
    /// w_o: the pointwise map agrees with the functional map it induces (orthogonal coupling).
    pub coupling_weight: f64,
    /// w_b: the pointwise map agrees with the other direction's functional map (bijectivity),
    /// also used in the functional maps' fit `(I + w_b QᵀMQ) C = …`.
    pub bijectivity_weight: f64,
    /// w_l: Laplacian commutativity.
    pub laplacian_weight: f64,
    /// w_d: descriptor preservation in every pointwise step.
    pub descriptor_weight: f64,
}

impl Default for DiscreteOptions {
    fn default() -> Self {
        DiscreteOptions {
            coupling_weight: 1.0,
            bijectivity_weight: 1.0,
            laplacian_weight: 0.0,
            descriptor_weight: 0.5,
        }
    }
}

/// The result: both pointwise maps and the final functional map of the source → target map.
#[derive(Debug, Clone)]
pub struct DiscreteResult {
    /// For every source vertex, a target vertex.
    pub map: Vec<usize>,
    /// For every target vertex, a source vertex (empty where the pipelines ask only for the
    /// forward map).
    pub reverse: Vec<usize>,
    /// The functional map carrying functions on the target to the source (k_final²).
    pub fmap: FunctionalMap,
    /// The other direction's (source functions to the target).
    pub reverse_fmap: FunctionalMap,
    /// Size steps taken.
    pub iterations: usize,
}

/// One shape's rows (all vertices or a sample) of what the steps need.
struct Rows<'a> {
    phi: Mat<f64>,
    mass: Option<Vec<f64>>,
    values: &'a [f64],
    desc: Mat<f64>,
    area: f64,
}

/// The bijective fit `argmin ‖Φ_a C − Φ_b[p_ab]‖²_{M_a} + w ‖Φ_a[p_ba] C − Φ_b‖²_{M_b}` (k × k):
/// C carries functions on b to a and is the pullback of `p_ab`, a → b.
fn fit_bijective(
    a: &Rows<'_>,
    b: &Rows<'_>,
    p_ab: &[usize],
    p_ba: &[usize],
    k: usize,
    w: f64,
) -> Result<Mat<f64>, MatchError> {
    let pa = a.phi.as_ref().subcols(0, k);
    let pb = b.phi.as_ref().subcols(0, k);
    let weigh = |m: MatRef<'_, f64>, mass: &Option<Vec<f64>>| match mass {
        Some(w) => Mat::from_fn(m.nrows(), m.ncols(), |i, c| w[i] * m[(i, c)]),
        None => m.to_owned(),
    };
    let wa = weigh(pa, &a.mass);
    let g = gather_rows(pb, p_ab, k);
    let mut lhs = at_b(wa.as_ref(), pa);
    let mut rhs = at_b(wa.as_ref(), g.as_ref());
    if w > 0.0 {
        // The second term integrates over b: weighted by A_a / A_b, the two terms keep their
        // balance when either shape is scaled.
        let w = w * a.area / b.area;
        let q = gather_rows(pa, p_ba, k);
        let wq = weigh(q.as_ref(), &b.mass);
        lhs += at_b(wq.as_ref(), q.as_ref()) * faer::Scale(w);
        rhs += at_b(wq.as_ref(), pb) * faer::Scale(w);
    }
    let llt = lhs.llt(Side::Lower).map_err(|e| {
        MatchError::Numerical(format!(
            "discrete optimisation: the functional-map fit at k = {k} is singular ({e:?}); use more samples"
        ))
    })?;
    llt.solve_in_place(rhs.as_mut());
    Ok(rhs)
}

/// The descriptors of one side projected onto its first k eigenvectors, `Φ_k (Φ_kᵀ M F)`, or by
/// least squares on sampled rows (the raw descriptors where the samples cannot carry k
/// functions).
fn projected(s: &Rows<'_>, k: usize) -> Mat<f64> {
    let ph = s.phi.as_ref().subcols(0, k);
    match fit_rows(ph, s.mass.as_deref(), s.desc.as_ref()) {
        Ok(coef) => a_b(ph, coef.as_ref()),
        Err(_) => s.desc.clone(),
    }
}

/// Both sides' projected descriptors at size k, when the descriptor term is on.
fn projections(
    a: &Rows<'_>,
    b: &Rows<'_>,
    k: usize,
    o: &DiscreteOptions,
) -> Option<(Mat<f64>, Mat<f64>)> {
    (o.descriptor_weight > 0.0).then(|| (projected(a, k), projected(b, k)))
}

/// The pointwise map a → b of one step: `c_ab` carries functions on b to a (pullback of a → b),
/// `c_ba` the other direction's; `descriptors` are a's and b's from [`projections`].
fn pointwise_step(
    a: &Rows<'_>,
    b: &Rows<'_>,
    c_ab: MatRef<'_, f64>,
    c_ba: MatRef<'_, f64>,
    k: usize,
    o: &DiscreteOptions,
    descriptors: Option<(&Mat<f64>, &Mat<f64>)>,
) -> Result<Vec<usize>, MatchError> {
    let pa = a.phi.as_ref().subcols(0, k);
    let pb = b.phi.as_ref().subcols(0, k);
    let (na, nb) = (pa.nrows(), pb.nrows());
    let p = descriptors.map_or(0, |(fa, _)| fa.ncols());
    let sk = (k as f64).sqrt();
    let (wo, wb) = (o.coupling_weight, o.bijectivity_weight);
    let wsum = wo * wo + wb * wb;
    let with_lap = o.laplacian_weight > 0.0;
    let with_desc = descriptors.is_some() && p > 0;
    let dims = k + usize::from(with_lap) * k + usize::from(with_desc) * p + 1;
    let mut query = Mat::<f64>::zeros(na, dims);
    let mut data = Mat::<f64>::zeros(nb, dims);
    let mut col = 0;
    if wsum > 0.0 {
        // w_o² ‖x − u‖² + w_b² ‖x − v‖² = (w_o² + w_b²) ‖x − m‖² + w_o² w_b² / (w_o² + w_b²) ‖u − v‖²
        // Both readings in a's units: C_ab⁻¹ = (A_b / A_a) C_abᵀ (see `fmap::recover_rows`),
        // and Φ_b C_ba approximates Φ_a pulled back.
        let u = a_bt(pb, c_ab) * faer::Scale(b.area / a.area); // Φ_b C_ab⁻¹: nb × k
        let v = a_b(pb, c_ba); // Φ_b C_ba: nb × k
        let sa = a.area.sqrt();
        let scale = wsum.sqrt() / sk;
        for j in 0..k {
            for i in 0..na {
                query[(i, j)] = scale * sa * pa[(i, j)];
            }
            for i in 0..nb {
                data[(i, j)] = scale * sa * (wo * wo * u[(i, j)] + wb * wb * v[(i, j)]) / wsum;
            }
        }
        for i in 0..nb {
            let spread: f64 = (0..k).map(|j| (u[(i, j)] - v[(i, j)]).powi(2)).sum();
            data[(i, dims - 1)] = (wo * wo * wb * wb / wsum * a.area * spread).sqrt() / sk;
        }
        col = k;
    }
    if with_lap {
        let (la, lb) = (a.values[k - 1].max(1e-300), b.values[k - 1].max(1e-300));
        let lam_b = Mat::from_fn(nb, k, |i, j| pb[(i, j)] * b.values[j] / lb);
        let db = a_bt(lam_b.as_ref(), c_ab);
        let s = o.laplacian_weight / sk;
        for j in 0..k {
            for i in 0..na {
                query[(i, col + j)] = s * a.area.sqrt() * pa[(i, j)] * a.values[j] / la;
            }
            for i in 0..nb {
                data[(i, col + j)] = s * b.area / a.area.sqrt() * db[(i, j)];
            }
        }
        col += k;
    }
    if let Some((fa, fb)) = descriptors {
        let s = o.descriptor_weight / (p as f64).sqrt();
        for j in 0..p {
            for i in 0..na {
                query[(i, col + j)] = s * fa[(i, j)];
            }
            for i in 0..nb {
                data[(i, col + j)] = s * fb[(i, j)];
            }
        }
    }
    nearest_neighbours(query.as_ref(), data.as_ref())
}

/// Builds one side: all rows, or the sampled ones (then without masses).
fn side<'a>(basis: &Basis<'a>, desc: &Mat<f64>, rows: Option<&[usize]>, k: usize) -> Rows<'a> {
    match rows {
        Some(r) => Rows {
            phi: gather_rows(basis.vectors(), r, k),
            mass: None,
            values: basis.values(),
            desc: gather_rows(desc.as_ref(), r, desc.ncols()),
            area: basis.area(),
        },
        None => Rows {
            phi: basis.leading(k).to_owned(),
            mass: Some(basis.mass().to_vec()),
            values: basis.values(),
            desc: desc.clone(),
            area: basis.area(),
        },
    }
}

/// The discrete optimisation from an initial pointwise map source → target (e.g. descriptor
/// nearest neighbours), over ZoomOut's schedule (`k_init`, `step`, `k_final`). `samples`, when
/// given, are (source samples, target samples) for the intermediate steps; the final maps are
/// read on every vertex.
pub fn discrete_optimisation(
    init: &[usize],
    source: (MatRef<'_, f64>, &Basis<'_>),
    target: (MatRef<'_, f64>, &Basis<'_>),
    schedule: &ZoomOutOptions,
    opts: &DiscreteOptions,
    samples: Option<(&[usize], &[usize])>,
) -> Result<DiscreteResult, MatchError> {
    optimise(init, source, target, schedule, opts, samples, true)
}

/// [`discrete_optimisation`], with the final read-off of the map target → source only if
/// `reverse` asks for it (otherwise `reverse` is empty: one full-resolution nearest-neighbour
/// query less, for the pipelines, which keep only the forward map).
pub(crate) fn optimise(
    init: &[usize],
    source: (MatRef<'_, f64>, &Basis<'_>),
    target: (MatRef<'_, f64>, &Basis<'_>),
    schedule: &ZoomOutOptions,
    opts: &DiscreteOptions,
    samples: Option<(&[usize], &[usize])>,
    reverse: bool,
) -> Result<DiscreteResult, MatchError> {
    let (fs, bs) = source;
    let (ft, bt) = target;
    schedule.check(bt, bs)?;
    check_map(init, bt.vertex_count(), bs.vertex_count())?;
    let w = [
        opts.coupling_weight,
        opts.bijectivity_weight,
        opts.laplacian_weight,
        opts.descriptor_weight,
    ];
    if w.iter().any(|x| !(x.is_finite() && *x >= 0.0)) || w.iter().all(|&x| x == 0.0) {
        return Err(MatchError::Invalid(format!(
            "discrete optimisation weights must be finite, non-negative and not all zero: {w:?}"
        )));
    }
    if fs.ncols() != ft.ncols()
        || fs.nrows() != bs.vertex_count()
        || ft.nrows() != bt.vertex_count()
    {
        return Err(MatchError::Dimension(format!(
            "descriptors {}x{} and {}x{} for shapes of {} and {} vertices",
            fs.nrows(),
            fs.ncols(),
            ft.nrows(),
            ft.ncols(),
            bs.vertex_count(),
            bt.vertex_count()
        )));
    }
    let kf = schedule.k_final;
    let (ds, dt) = (unit_rms(fs, bs.mass()), unit_rms(ft, bt.mass()));
    let (ss, st) = (
        side(bs, &ds, samples.map(|s| s.0), kf),
        side(bt, &dt, samples.map(|s| s.1), kf),
    );
    let (full_s, full_t) = (side(bs, &ds, None, kf), side(bt, &dt, None, kf));
    // Initial maps on the working rows: S → T from `init`, T → S its nearest-neighbour reverse
    // through the first functional map.
    let mut p_st: Vec<usize> = match samples {
        Some((s_rows, t_rows)) => {
            // The target samples nearest, in the first k_init eigenvectors, to init's images.
            let k0 = schedule.k_init;
            let images = gather_rows(bt.vectors(), init, k0);
            let img_rows = gather_rows(images.as_ref(), s_rows, k0);
            let t_sub = gather_rows(bt.vectors(), t_rows, k0);
            nearest_neighbours(img_rows.as_ref(), t_sub.as_ref())?
        }
        None => init.to_vec(),
    };
    let k0 = schedule.k_init;
    let c0 = fit_bijective(&ss, &st, &p_st, &[], k0, 0.0)?;
    // T → S: each target row against the source rows through the transpose (orthogonal reading).
    let mut p_ts = {
        let data = a_b(ss.phi.as_ref().subcols(0, k0), c0.as_ref());
        nearest_neighbours(st.phi.as_ref().subcols(0, k0), data.as_ref())?
    };
    let fit_both = |p_st: &[usize], p_ts: &[usize], k: usize| -> Result<_, MatchError> {
        Ok((
            fit_bijective(&ss, &st, p_st, p_ts, k, opts.bijectivity_weight)?,
            fit_bijective(&st, &ss, p_ts, p_st, k, opts.bijectivity_weight)?,
        ))
    };
    let (mut c_ts, mut c_st) = fit_both(&p_st, &p_ts, k0)?;
    let mut iterations = 1;
    let mut k_now = k0;
    for k in schedule.schedule() {
        let d = projections(&ss, &st, k_now, opts);
        let (ds, dt) = match &d {
            Some((a, b)) => (Some((a, b)), Some((b, a))),
            None => (None, None),
        };
        p_st = pointwise_step(&ss, &st, c_ts.as_ref(), c_st.as_ref(), k_now, opts, ds)?;
        p_ts = pointwise_step(&st, &ss, c_st.as_ref(), c_ts.as_ref(), k_now, opts, dt)?;
        (c_ts, c_st) = fit_both(&p_st, &p_ts, k)?;
        iterations += 1;
        k_now = k;
    }
    let d = projections(&full_s, &full_t, kf, opts);
    let (ds, dt) = match &d {
        Some((a, b)) => (Some((a, b)), Some((b, a))),
        None => (None, None),
    };
    let map = pointwise_step(&full_s, &full_t, c_ts.as_ref(), c_st.as_ref(), kf, opts, ds)?;
    let reverse = if reverse {
        pointwise_step(&full_t, &full_s, c_st.as_ref(), c_ts.as_ref(), kf, opts, dt)?
    } else {
        Vec::new()
    };
    Ok(DiscreteResult {
        map,
        reverse,
        fmap: FunctionalMap::new(c_ts)?,
        reverse_fmap: FunctionalMap::new(c_st)?,
        iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic pseudo-random matrix (no dependency needed for a fixture).
    fn fixture(rows: usize, cols: usize, seed: u64) -> Mat<f64> {
        let mut x = seed;
        Mat::from_fn(rows, cols, |_, _| {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((x >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        })
    }

    #[test]
    fn the_forward_reading_is_the_full_optimisations_forward_map() {
        let (n, m, k, p) = (60, 50, 12, 5);
        let (vs, vt) = (fixture(n, k, 1), fixture(m, k, 2));
        let values: Vec<f64> = (0..k).map(|i| i as f64).collect();
        let (ms, mt) = (vec![1.0 / n as f64; n], vec![1.0 / m as f64; m]);
        let bs = Basis::new(&values, vs.as_ref(), &ms).unwrap();
        let bt = Basis::new(&values, vt.as_ref(), &mt).unwrap();
        let (fs, ft) = (fixture(n, p, 3), fixture(m, p, 4));
        let init: Vec<usize> = (0..n).map(|i| (i * 7) % m).collect();
        let schedule = ZoomOutOptions {
            k_init: 4,
            step: 4,
            k_final: k,
            ..Default::default()
        };
        let opts = DiscreteOptions::default();
        let (ss, st): (Vec<usize>, Vec<usize>) = ((0..n).step_by(2).collect(), (0..m).collect());
        for samples in [None, Some((ss.as_slice(), st.as_slice()))] {
            let (s, t) = ((fs.as_ref(), &bs), (ft.as_ref(), &bt));
            let full = discrete_optimisation(&init, s, t, &schedule, &opts, samples).unwrap();
            let forward = optimise(&init, s, t, &schedule, &opts, samples, false).unwrap();
            assert_eq!(forward.map, full.map);
            assert_eq!(forward.fmap.matrix(), full.fmap.matrix());
            assert_eq!(full.reverse.len(), m);
            assert!(forward.reverse.is_empty());
        }
    }
}
