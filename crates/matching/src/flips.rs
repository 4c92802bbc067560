//! Flipped regions of a map and their repair. A map between two near-symmetric shapes can send
//! a region (a leg, an arm, half the body) onto the mirror side of the target, and no spectral
//! refinement undoes it: the isotropic basis cannot tell the two sides apart. The map's own
//! geometry can. A reflection reverses orientation, so on a flipped region the images of the
//! source's faces turn their backs to the target's outward normals ([`face_orientation`]).
//! Smoothed over the source ([`low_pass`]), the sign of that signal marks the flipped regions,
//! which the target's symmetry σ_T sends back ([`unflipped`]: π ↦ σ_T ∘ π there); ZoomOut from
//! the result makes it a smooth map again, and [`repair_flips`] keeps it if it explains itself
//! better ([`crate::score::map_score`]). The map score decides, not the orientation alone
//! (the score counts the share still flipped, [`flipped_share`], among its factors): a region
//! turned half-way round the body's axis (left and front sent to right and back) keeps its
//! orientation and is still wrong.

use asmw_mesh::TriMesh;
use faer::Mat;

use crate::basis::Basis;
use crate::error::MatchError;
use crate::fmap::{a_b, at_b, check_map, FunctionalMap};
use crate::pipeline::MapShape;
use crate::score::map_score;
use crate::zoomout::{zoomout_from_pointwise, Subsample, ZoomOutOptions};

/// The flip repair's options (`oriented`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FlipOptions {
    /// Source eigenvectors the orientation signal is smoothed in. Default 20: on the 82 FAUST_r
    /// pairs `fmap-zoomout` fails (one way), 10 gives 0.099, 20 0.083, 30 0.086, 40 0.084.
    pub smoothing: usize,
    /// Repairs tried at most, each from the last one kept (default 3; 6 changes nothing there).
    /// Every flipped region is tried, however small: ignoring those under 2 % of the area
    /// costs 0.003 on those 82 pairs (33 instead of 30 above 0.06) and saves no time on the
    /// first 8 FAUST_r pairs, whose maps all have a larger one to try.
    pub rounds: usize,
    /// The size ZoomOut goes up to for the shapes' symmetry maps ([`crate::symmetry_map`],
    /// capped by the pipeline's own k_final). Default None: the pipeline's k_final. 50, tried
    /// to make the symmetries cheaper, costs FAUST_r (300 pairs both ways) 0.0178 → 0.0180,
    /// with 2 → 4 directed pairs above 0.06 (tr_reg_043 → tr_reg_063 0.017 → 0.110; README,
    /// "Why the right maps from tr_reg_032 read as flipped").
    pub symmetry_k_final: Option<usize>,
    /// Basis functions ZoomOut adds per iteration for the symmetry maps; None: the pipeline's
    /// own step. Default [`SYMMETRY_STEP`].
    pub symmetry_step: Option<usize>,
}

/// The symmetry maps' ZoomOut step: a shape onto its own mirror image is a near-isometry, which
/// ZoomOut follows in steps of 10 as well as in steps of 5, in half the iterations (README,
/// "Symmetry maps in steps of 10").
pub const SYMMETRY_STEP: usize = 10;

impl Default for FlipOptions {
    fn default() -> Self {
        FlipOptions {
            smoothing: crate::score::ORIENTATION_SMOOTHING,
            rounds: 3,
            symmetry_k_final: None,
            symmetry_step: Some(SYMMETRY_STEP),
        }
    }
}

impl FlipOptions {
    /// ZoomOut's schedule for the symmetry maps: `zoomout` up to [`FlipOptions::symmetry_k_final`]
    /// (its k_init lowered to that where it is larger), in steps of
    /// [`FlipOptions::symmetry_step`].
    pub fn symmetry_zoomout(&self, zoomout: &ZoomOutOptions) -> ZoomOutOptions {
        let k_final = self
            .symmetry_k_final
            .map_or(zoomout.k_final, |k| k.min(zoomout.k_final));
        ZoomOutOptions {
            k_init: zoomout.k_init.min(k_final),
            k_final,
            step: self.symmetry_step.unwrap_or(zoomout.step),
            ..*zoomout
        }
    }
}

/// For every source vertex, how the map orients the faces around it: the sum over those faces
/// of `n̂(image) · (n_T(π a) + n_T(π b) + n_T(π c))`, the image face `(π a, π b, π c)` taken in
/// the source face's winding and the target's vertex normals summed at its corners. Positive
/// where the map keeps the orientation, negative where it reflects, 0 where every face around
/// the vertex collapses to an edge or a point. Needs consistently oriented meshes (outward
/// normals, as a closed mesh read and repaired by `asmw_mesh` has).
pub fn face_orientation(
    source: &TriMesh,
    target: &TriMesh,
    map: &[usize],
) -> Result<Vec<f64>, MatchError> {
    check_map(map, target.vertex_count(), source.vertex_count())?;
    let normals = target.vertex_normals();
    let p = target.positions();
    let at = |i: usize| nalgebra::Vector3::from(p[i]);
    let mut out = vec![0.0; source.vertex_count()];
    for t in source.triangles() {
        let [a, b, c] = t.map(|x| map[x as usize]);
        let cross = (at(b) - at(a)).cross(&(at(c) - at(a)));
        let norm = cross.norm();
        if norm <= 0.0 || !norm.is_finite() {
            continue;
        }
        let s = cross.dot(&(normals[a] + normals[b] + normals[c])) / norm;
        for &x in t {
            out[x as usize] += s;
        }
    }
    Ok(out)
}

/// `f` smoothed: its projection onto the first `k` eigenvectors, `Φ_k Φ_kᵀ M f`.
pub fn low_pass(basis: &Basis<'_>, f: &[f64], k: usize) -> Result<Vec<f64>, MatchError> {
    basis.require(k, "the low-pass filter")?;
    if f.len() != basis.vertex_count() {
        return Err(MatchError::Dimension(format!(
            "a function of {} values on a basis of {} vertices",
            f.len(),
            basis.vertex_count()
        )));
    }
    let weighted = Mat::from_fn(f.len(), 1, |i, _| basis.mass()[i] * f[i]);
    let phi = basis.leading(k);
    let coefficients = at_b(phi, weighted.as_ref());
    let smooth = a_b(phi, coefficients.as_ref());
    Ok((0..f.len()).map(|i| smooth[(i, 0)]).collect())
}

/// The share of the source's area where `map` reverses orientation: where its
/// [`face_orientation`], smoothed in the first `smoothing` source eigenvectors ([`low_pass`]),
/// is negative. About 0 for a map that keeps orientation, about 1 for a wholly mirrored one
/// (on FAUST_r's good pairs 0.00–0.12 and, sent through the target's symmetry, 0.88–1.00).
pub fn flipped_share(
    source: &TriMesh,
    target: &TriMesh,
    basis: &Basis<'_>,
    map: &[usize],
    smoothing: usize,
) -> Result<f64, MatchError> {
    let signal = face_orientation(source, target, map)?;
    let smooth = low_pass(basis, &signal, smoothing)?;
    let mass = basis.mass();
    let total: f64 = mass.iter().sum();
    let flipped: f64 = smooth
        .iter()
        .zip(mass)
        .filter(|(s, _)| **s < 0.0)
        .map(|(_, m)| m)
        .sum();
    Ok(if total > 0.0 { flipped / total } else { 0.0 })
}

/// The map with every source vertex where `signal` is negative sent through the target's
/// symmetry (`map[x]` becomes `symmetry[map[x]]`), and how many vertices moved.
pub fn unflipped(
    map: &[usize],
    signal: &[f64],
    symmetry: &[usize],
) -> Result<(Vec<usize>, usize), MatchError> {
    check_map(map, symmetry.len(), signal.len())?;
    check_map(symmetry, symmetry.len(), symmetry.len())?;
    let mut moved = 0;
    let out = map
        .iter()
        .zip(signal)
        .map(|(&y, &s)| {
            if s < 0.0 {
                moved += 1;
                symmetry[y]
            } else {
                y
            }
        })
        .collect();
    Ok((out, moved))
}

/// A map after [`repair_flips`].
#[derive(Debug, Clone)]
pub struct Repaired {
    /// For every source vertex, a target vertex.
    pub map: Vec<usize>,
    /// The functional map of the last ZoomOut kept (the initial one when no repair was kept).
    pub fmap: FunctionalMap,
    /// Its [`map_score`] at ZoomOut's k_final.
    pub score: f64,
    /// Repairs kept.
    pub kept: usize,
    /// Repairs tried.
    pub tried: usize,
}

impl Repaired {
    /// A map with nothing tried yet.
    pub(crate) fn start(map: Vec<usize>, fmap: FunctionalMap, score: f64) -> Self {
        Repaired {
            map,
            fmap,
            score,
            kept: 0,
            tried: 0,
        }
    }

    /// Counts a repair tried and keeps its ZoomOut result if its `score` is lower; whether kept.
    pub(crate) fn offer(&mut self, r: crate::zoomout::Refined, score: f64) -> bool {
        self.tried += 1;
        if score >= self.score {
            return false;
        }
        (self.map, self.fmap, self.score) = (r.map, r.fmap, score);
        self.kept += 1;
        true
    }
}

/// Repairs the flipped regions of `map` (source → target, with its functional map `fmap`,
/// target functions to the source): up to `opts.rounds` times, the vertices where the smoothed
/// [`face_orientation`] is negative go through the target's symmetry, ZoomOut (`zoomout`, on
/// `subsample` if given) is rerun from the result, and the new map is kept if its
/// [`map_score`] (at `zoomout.k_final`) is lower; the first repair not kept, or a map without
/// flipped vertices, ends it. `symmetry` is asked for the target's symmetry (for every target
/// vertex, its mirror vertex) only when there is something to repair, at most once: a map with
/// nothing flipped costs one orientation signal.
pub fn repair_flips(
    source: &MapShape<'_>,
    target: &MapShape<'_>,
    initial: (Vec<usize>, FunctionalMap),
    symmetry: impl FnOnce() -> Result<Vec<usize>, MatchError>,
    zoomout: &ZoomOutOptions,
    subsample: Option<Subsample<'_>>,
    opts: &FlipOptions,
) -> Result<Repaired, MatchError> {
    let (bs, bt) = (
        crate::pipeline::basis(source, "source")?,
        crate::pipeline::basis(target, "target")?,
    );
    let (map, fmap) = initial;
    check_map(&map, target.mesh.vertex_count(), source.mesh.vertex_count())?;
    let mut symmetry = Some(symmetry);
    let mut sigma: Vec<usize> = Vec::new();
    let smoothing = opts.smoothing.min(bs.len());
    if smoothing == 0 {
        return Err(MatchError::Invalid(
            "the flip repair's smoothing must be positive".into(),
        ));
    }
    let score = map_score(source, target, &map, zoomout.k_final)?;
    let mut state = Repaired::start(map, fmap, score);
    for _ in 0..opts.rounds {
        let signal = face_orientation(source.mesh, target.mesh, &state.map)?;
        let smooth = low_pass(&bs, &signal, smoothing)?;
        if smooth.iter().all(|&s| s >= 0.0) {
            break;
        }
        if let Some(make) = symmetry.take() {
            sigma = make()?;
            if sigma.len() != target.mesh.vertex_count() {
                return Err(MatchError::Dimension(format!(
                    "a symmetry of {} vertices for a target of {}",
                    sigma.len(),
                    target.mesh.vertex_count()
                )));
            }
        }
        let (start, moved) = unflipped(&state.map, &smooth, &sigma)?;
        if moved == 0 {
            break;
        }
        let r = zoomout_from_pointwise(&start, &bt, &bs, zoomout, subsample)?;
        let s = map_score(source, target, &r.map, zoomout.k_final)?;
        if !state.offer(r, s) {
            break;
        }
    }
    Ok(state)
}
