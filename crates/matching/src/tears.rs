//! Torn regions of a map and their refit. A map between two near-symmetric shapes can send a
//! part (a shin, a forearm) onto its counterpart turned half-way round the body's axis: left and
//! front onto right and back. That keeps the orientation, so the flip repair ([`crate::flips`])
//! does not see it, and it keeps ASMWD's descriptors too (a reflection permutes their columns,
//! and the turn is two reflections). What it cannot keep is continuity: where the wrong part
//! meets the rest, neighbouring source vertices land far apart ([`torn_edges`]). Cut there, the
//! source falls into regions ([`torn_regions`]); the largest is trusted, a functional map is
//! fitted to the map on it alone ([`masked_fit`]), whose low frequencies carry the part back to
//! its own side, and ZoomOut rerun from it. [`repair_tears`] keeps the result only if its
//! [`map_score`] is lower.

use asmw_mesh::{DisjointSets, TriMesh};
use faer::Mat;

use crate::basis::Basis;
use crate::error::MatchError;
use crate::flips::Repaired;
use crate::fmap::{check_map, fit_rows, FunctionalMap};
use crate::pipeline::MapShape;
use crate::score::map_score;
use crate::zoomout::{zoomout, Subsample, ZoomOutOptions};

/// The tear repair's options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TearOptions {
    /// A source edge is torn where its image is longer than this many mean target edges, in
    /// the target's spectral embedding ([`torn_edges`]; default 8, for meshes of 5K–7K
    /// vertices: on the synthetic bodies 4 gave 0.0343 against 8's 0.0338, before the limits
    /// below; a mesh of 1.6K vertices, with fewer edges across a limb, wants about 4).
    pub factor: f64,
    /// Nothing is refitted unless the regions outside the trusted one hold at least this share
    /// of the source's area (default 0.005).
    pub min_share: f64,
    /// Refits tried at most, each from the last one kept (default 2).
    pub rounds: usize,
    /// Nothing is refitted unless the trusted region holds at least this share of the area
    /// (default 0.6): half a body does not carry the functions of the whole.
    pub min_trusted: f64,
    /// A refit is refused if it covers less than this share of what the map covered (the
    /// target's area hit; default 0.75): a map collapsed onto a few vertices has no stretch and
    /// so a deceptively low map score.
    pub min_cover: f64,
}

impl Default for TearOptions {
    fn default() -> Self {
        TearOptions {
            factor: 8.0,
            min_share: 0.005,
            min_trusted: 0.6,
            min_cover: 0.75,
            rounds: 2,
        }
    }
}

/// Target eigenvectors whose embedding measures how far apart two image vertices are.
pub const TEAR_EMBEDDING: usize = 20;

/// The source edges (`[a, b]`, a < b, each once) whose images under `map` lie far apart: more
/// than `factor` times the mean length of a target edge, both measured in the target's spectral
/// embedding (its first [`TEAR_EMBEDDING`] eigenvectors, `target_basis`). A smooth map moves
/// neighbours to within an edge or two; a tear jumps across a limb. The embedding, not the
/// space around the shape, says what is far: two legs side by side are close in space and far
/// apart on the surface, and so in its low frequencies.
pub fn torn_edges(
    source: &TriMesh,
    target: &TriMesh,
    target_basis: &Basis<'_>,
    map: &[usize],
    factor: f64,
) -> Result<Vec<[usize; 2]>, MatchError> {
    let torn = torn_flags(source, target, target_basis, map, factor)?;
    Ok(source
        .topology()
        .edges
        .iter()
        .zip(&torn)
        .filter(|(_, &t)| t)
        .map(|(&[a, b], _)| [a.min(b) as usize, a.max(b) as usize])
        .collect())
}

/// For every edge of the source's [`asmw_mesh::Topology::edges`], whether it is torn (see
/// [`torn_edges`]).
fn torn_flags(
    source: &TriMesh,
    target: &TriMesh,
    target_basis: &Basis<'_>,
    map: &[usize],
    factor: f64,
) -> Result<Vec<bool>, MatchError> {
    check_map(map, target.vertex_count(), source.vertex_count())?;
    if !(factor > 0.0 && factor.is_finite()) {
        return Err(MatchError::Invalid(format!(
            "the tear factor must be positive and finite, not {factor}"
        )));
    }
    if target_basis.vertex_count() != target.vertex_count() {
        return Err(MatchError::Dimension(format!(
            "a target basis of {} vertices for a target mesh of {}",
            target_basis.vertex_count(),
            target.vertex_count()
        )));
    }
    let k = TEAR_EMBEDDING.min(target_basis.len());
    let phi = target_basis.leading(k);
    let apart = |a: usize, b: usize| -> f64 {
        (0..k)
            .map(|c| (phi[(a, c)] - phi[(b, c)]).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let edges = &target.topology().edges;
    let typical = edges
        .iter()
        .map(|&[a, b]| apart(a as usize, b as usize))
        .sum::<f64>()
        / edges.len().max(1) as f64;
    let limit = factor * typical;
    Ok(source
        .topology()
        .edges
        .iter()
        .map(|&[a, b]| apart(map[a as usize], map[b as usize]) > limit)
        .collect())
}

/// The source cut along the [`torn_edges`] into regions: for every vertex its region, numbered
/// by decreasing area (`mass`, one weight per source vertex; 0 is the largest), and each
/// region's share of the area.
pub fn torn_regions(
    source: &TriMesh,
    target: &TriMesh,
    target_basis: &Basis<'_>,
    map: &[usize],
    mass: &[f64],
    factor: f64,
) -> Result<(Vec<usize>, Vec<f64>), MatchError> {
    let n = source.vertex_count();
    if mass.len() != n {
        return Err(MatchError::Dimension(format!(
            "{} vertex masses for a source of {n} vertices",
            mass.len()
        )));
    }
    let torn = torn_flags(source, target, target_basis, map, factor)?;
    let mut sets = DisjointSets::new(n);
    for (&[a, b], _) in source
        .topology()
        .edges
        .iter()
        .zip(&torn)
        .filter(|(_, &t)| !t)
    {
        sets.union(a, b);
    }
    let roots: Vec<usize> = (0..n).map(|v| sets.find(v as u32) as usize).collect();
    let mut area = vec![0.0; n];
    for (v, &m) in mass.iter().enumerate() {
        area[roots[v]] += m;
    }
    let mut order: Vec<usize> = (0..n).filter(|&r| roots[r] == r).collect();
    order.sort_by(|&a, &b| area[b].total_cmp(&area[a]).then(a.cmp(&b)));
    let mut number = vec![0; n];
    for (i, &r) in order.iter().enumerate() {
        number[r] = i;
    }
    let total: f64 = mass.iter().sum();
    let shares = order
        .iter()
        .map(|&r| if total > 0.0 { area[r] / total } else { 0.0 })
        .collect();
    Ok((roots.iter().map(|&r| number[r]).collect(), shares))
}

/// The `k × k` functional map (target functions to the source) fitted to `map` (source →
/// target) on the source vertices where `inside` holds: the least-squares `C` minimising
/// `Σ_{v inside} m_v ‖Φ_S(v) C − Φ_T(π v)‖²`, which equals [`FunctionalMap::from_pointwise`]
/// when every vertex is inside.
pub fn masked_fit(
    map: &[usize],
    target: &Basis<'_>,
    source: &Basis<'_>,
    inside: &[bool],
    k: usize,
) -> Result<FunctionalMap, MatchError> {
    target.require(k, "the masked fit's target side")?;
    source.require(k, "the masked fit's source side")?;
    check_map(map, target.vertex_count(), source.vertex_count())?;
    if inside.len() != source.vertex_count() {
        return Err(MatchError::Dimension(format!(
            "a mask of {} vertices for a source of {}",
            inside.len(),
            source.vertex_count()
        )));
    }
    let rows: Vec<usize> = (0..inside.len()).filter(|&v| inside[v]).collect();
    let (phi_s, phi_t, mass) = (source.vectors(), target.vectors(), source.mass());
    let weight: Vec<f64> = rows.iter().map(|&v| mass[v].max(0.0).sqrt()).collect();
    let lhs = Mat::from_fn(rows.len(), k, |i, c| weight[i] * phi_s[(rows[i], c)]);
    let rhs = Mat::from_fn(rows.len(), k, |i, c| weight[i] * phi_t[(map[rows[i]], c)]);
    FunctionalMap::new(fit_rows(lhs.as_ref(), None, rhs.as_ref())?)
}

/// The share of the target's area (its basis' masses) that `map` hits.
pub fn cover(map: &[usize], target: &Basis<'_>) -> f64 {
    let mass = target.mass();
    let mut hit = vec![false; mass.len()];
    for &t in map {
        if let Some(h) = hit.get_mut(t) {
            *h = true;
        }
    }
    let total: f64 = mass.iter().sum();
    let covered: f64 = mass
        .iter()
        .zip(&hit)
        .filter(|(_, &h)| h)
        .map(|(m, _)| m)
        .sum();
    if total > 0.0 {
        covered / total
    } else {
        0.0
    }
}

/// Refits the torn regions of `initial` (source → target with its functional map and its
/// [`map_score`] at `zoomout.k_final`): up to `opts.rounds` times, while the regions outside
/// the largest of the [`torn_regions`] hold at least `opts.min_share` of the area and the trusted one at
/// least `opts.min_trusted`, ZoomOut (`zoomout`, on `subsample` if given) is rerun from the
/// [`masked_fit`] on the trusted region at `zoomout.k_init`; the result is kept if its map score
/// is lower and it still [`cover`]s `opts.min_cover` of what the map covered. The first refit
/// not kept ends it. Measured (README, "Torn maps"): where the trusted region is half the body,
/// the fit on it collapses the map (score 0: no stretch), and where it is the wrong half the
/// refit makes a coherent wrong map that scores lower than the torn one, hence both limits.
pub fn repair_tears(
    source: &MapShape<'_>,
    target: &MapShape<'_>,
    initial: (Vec<usize>, FunctionalMap, f64),
    zoomout_opts: &ZoomOutOptions,
    subsample: Option<Subsample<'_>>,
    opts: &TearOptions,
) -> Result<Repaired, MatchError> {
    let (bs, bt) = (
        crate::pipeline::basis(source, "source")?,
        crate::pipeline::basis(target, "target")?,
    );
    let (map, fmap, score) = initial;
    check_map(&map, target.mesh.vertex_count(), source.mesh.vertex_count())?;
    let mut state = Repaired::start(map, fmap, score);
    for _ in 0..opts.rounds {
        let (region, shares) = torn_regions(
            source.mesh,
            target.mesh,
            &bt,
            &state.map,
            bs.mass(),
            opts.factor,
        )?;
        let share = shares.first().copied().unwrap_or(0.0);
        if 1.0 - share < opts.min_share || share < opts.min_trusted {
            break;
        }
        let inside: Vec<bool> = region.iter().map(|&r| r == 0).collect();
        // The trusted region is most of the body, whose Gram matrix a failed Cholesky would
        // only call singular for a degenerate basis: then there is nothing to refit from. A
        // basis too small or a map of the wrong size is the caller's error, and said so.
        let c = match masked_fit(&state.map, &bt, &bs, &inside, zoomout_opts.k_init) {
            Ok(c) => c,
            Err(MatchError::Numerical(_)) => break,
            Err(e) => return Err(e),
        };
        let r = zoomout(&c, &bt, &bs, zoomout_opts, subsample)?;
        // A collapsed refit is refused whatever its score (not computed), and counts as tried.
        let s = if cover(&r.map, &bt) < opts.min_cover * cover(&state.map, &bt) {
            f64::INFINITY
        } else {
            map_score(source, target, &r.map, zoomout_opts.k_final)?
        };
        if !state.offer(r, s) {
            break;
        }
    }
    Ok(state)
}
