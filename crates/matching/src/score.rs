//! Unsupervised map quality: how well a map explains itself without ground truth, the
//! criterion by which `best` keeps one of its candidates.

use crate::columns::unit_rms;
use crate::error::MatchError;
use crate::pipeline::MapShape;

/// The weight of the orientation factor in [`map_score`]. On the 9 FAUST_r pairs that
/// `both-ways` failed both ways or one way (18 directed pairs), its mean geodesic error goes
/// from 0.2069 (16 above 0.06) without the factor to 0.2012 (14) at 1, 0.1883 (14) at 3,
/// 0.1713 (12) at 10 and 0.1856 (12) at 30; on 40 other pairs both ways 0.0231 → 0.0229 at
/// 10. On whole collections (README, "The orientation in the map score") FAUST_r 0.0231 →
/// 0.0230, TOSCA_r_noniso 0.2355 → 0.2233, the synthetic bodies 0.0406 → 0.0420.
pub const ORIENTATION_PENALTY: f64 = 10.0;

/// Source eigenvectors the orientation signal is smoothed in, for [`map_score`] and the flip
/// repair's default ([`crate::flips::FlipOptions`]).
pub const ORIENTATION_SMOOTHING: usize = 20;

/// How well a map source → target explains itself, without ground truth (lower is better):
/// `(coupling + descriptors) × stretch × (1 + ORIENTATION_PENALTY × flipped)`, where
/// - coupling is the part of the pulled-back target basis `Π Φ_T` (k functions) that the
///   source basis cannot represent, `(‖Π Φ_T‖²_M − ‖Φ_Sᵀ M Π Φ_T‖²_F) / k` (a seam, where part
///   of a map is flipped, costs high frequencies);
/// - descriptors is the mean squared distance between mapped descriptors (unit-RMS columns)
///   relative to their mean squared norm (ASMWD changes under reflection, but too little for
///   this term alone to tell a map from its mirror image: on FAUST_r's good pairs the mirrored
///   map scores only 10–25 % higher without the orientation factor, and on some pairs lower);
/// - stretch is [`stretch`], the pulled-back target coordinates' edge energy relative to the
///   source's (1 for an isometry; a torn or folded map stretches edges across the tear);
/// - flipped is [`crate::flips::flipped_share`], the share of the source's area where the map
///   reverses orientation (smoothed in [`ORIENTATION_SMOOTHING`] eigenvectors): a geometric
///   test of left against right that needs no descriptor, only meshes oriented alike (outward
///   normals, as `asmw_mesh` makes closed meshes face).
pub fn map_score(
    source: &MapShape<'_>,
    target: &MapShape<'_>,
    map: &[usize],
    k: usize,
) -> Result<f64, MatchError> {
    let (bs, bt) = (
        crate::pipeline::basis(source, "source")?,
        crate::pipeline::basis(target, "target")?,
    );
    crate::fmap::check_map(map, bt.vertex_count(), bs.vertex_count())?;
    let k = k.min(bs.len()).min(bt.len());
    let gathered = crate::fmap::gather_rows(bt.vectors(), map, k);
    let c = crate::fmap::fit_rows(bs.leading(k), Some(bs.mass()), gathered.as_ref())?;
    let mass = bs.mass();
    let mut pulled = 0.0;
    for j in 0..k {
        for (v, m) in mass.iter().enumerate() {
            pulled += m * gathered[(v, j)].powi(2);
        }
    }
    let coupling = (pulled - c.squared_norm_l2()).max(0.0) / k as f64;
    let (fs, ft) = (
        unit_rms(source.descriptors, mass),
        unit_rms(target.descriptors, bt.mass()),
    );
    let mut dist = 0.0;
    let mut norm = 0.0;
    for q in 0..fs.ncols() {
        for (v, &t) in map.iter().enumerate() {
            let (x, y) = (fs[(v, q)], ft[(t, q)]);
            dist += mass[v] * (x - y).powi(2);
            norm += mass[v] * x * x;
        }
    }
    let descriptors = if norm > 0.0 { dist / norm } else { 0.0 };
    let flipped = crate::flips::flipped_share(
        source.mesh,
        target.mesh,
        &bs,
        map,
        ORIENTATION_SMOOTHING.min(bs.len()),
    )?;
    Ok((coupling + descriptors)
        * stretch(source, target, map)?
        * (1.0 + ORIENTATION_PENALTY * flipped))
}

/// `Σ_edges |x_T(π i) − x_T(π j)|² / Σ_edges |x_S(i) − x_S(j)|²`, times `area_S / area_T` so
/// that it is invariant to scaling either shape: the Dirichlet energy of the map's coordinate
/// functions relative to the identity's, with the edges of the source mesh (each interior edge
/// counted twice, once per face). Close to 1 for a near-isometry; a map torn at a seam pays the
/// squared length of every edge across it.
pub fn stretch(
    source: &MapShape<'_>,
    target: &MapShape<'_>,
    map: &[usize],
) -> Result<f64, MatchError> {
    crate::fmap::check_map(map, target.mesh.vertex_count(), source.mesh.vertex_count())?;
    let (ps, pt) = (source.mesh.positions(), target.mesh.positions());
    let sq = |p: [f64; 3], q: [f64; 3]| {
        (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)
    };
    let (mut mapped, mut own) = (0.0, 0.0);
    for t in source.mesh.triangles() {
        for (i, j) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            let (i, j) = (i as usize, j as usize);
            mapped += sq(pt[map[i]], pt[map[j]]);
            own += sq(ps[i], ps[j]);
        }
    }
    let (area_s, area_t) = (source.mesh.total_area(), target.mesh.total_area());
    Ok(if own > 0.0 && area_t > 0.0 {
        mapped / own * area_s / area_t
    } else {
        1.0
    })
}

/// How far apart two maps onto the same shape are: the mean distance between their images,
/// `|x(a(v)) − x(b(v))|` over the source vertices, relative to √area of the shape they land on
/// (0 for no vertices or no area). Against the true map it is the Euclidean error.
///
/// ```
/// use asmw_mesh::TriMesh;
/// // The unit square: one of three images moved along an edge (1), one across the diagonal.
/// let square = TriMesh::new(
///     vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
///     vec![[0, 1, 2], [0, 2, 3]],
/// )
/// .unwrap();
/// let d = asmw_match::maps_apart(&square, &[0, 1, 2], &[0, 0, 0]);
/// assert!((d - (1.0 + 2f64.sqrt()) / 3.0).abs() < 1e-15);
/// assert_eq!(asmw_match::maps_apart(&square, &[0, 1, 2], &[0, 1, 2]), 0.0);
/// ```
pub fn maps_apart(onto: &asmw_mesh::TriMesh, a: &[usize], b: &[usize]) -> f64 {
    let p = onto.positions();
    let sum: f64 = a
        .iter()
        .zip(b)
        .map(|(&i, &j)| {
            (0..3)
                .map(|c| (p[i][c] - p[j][c]).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .sum();
    let area = onto.total_area();
    if a.is_empty() || area <= 0.0 {
        0.0
    } else {
        sum / a.len() as f64 / area.sqrt()
    }
}
