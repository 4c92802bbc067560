//! Torn maps and the tear repair on a synthetic body mapped onto itself, with a part of the map
//! turned half-way round the body's axis (left and front onto right and back), which keeps the
//! orientation.

mod common;
use common::{bodies, error, Side};

use asmw_descriptor::{lbo_basis, DescriptorConfig, DescriptorKind};
use asmw_match::flips::flipped_share;
use asmw_match::tears::{cover, masked_fit, repair_tears, torn_edges, torn_regions, TearOptions};
use asmw_match::Basis;
use asmw_match::{map_score, FunctionalMap, ZoomOutOptions};
use asmw_mesh::TriMesh;
use proptest::prelude::*;

/// The nearest vertex of `mesh` to every point.
fn nearest(mesh: &TriMesh, points: &[[f64; 3]]) -> Vec<usize> {
    let p = mesh.positions();
    points
        .iter()
        .map(|q| {
            (0..p.len())
                .min_by(|&a, &b| {
                    let d = |v: usize| (0..3).map(|c| (p[v][c] - q[c]).powi(2)).sum::<f64>();
                    d(a).total_cmp(&d(b))
                })
                .unwrap()
        })
        .collect()
}

/// The symmetric body (pose 0), the identity map with its left leg below `height` (a share of
/// the body's height, x > 0) sent to the right leg turned round the vertical axis
/// (x, z → −x, −z), and that part.
fn turned_leg(height: f64) -> (TriMesh, Vec<usize>, Vec<bool>) {
    let (meshes, _) = bodies();
    let mesh = meshes[0].clone();
    let p = mesh.positions();
    let (lo, hi) = p.iter().fold((f64::MAX, f64::MIN), |(lo, hi), q| {
        (lo.min(q[1]), hi.max(q[1]))
    });
    let part: Vec<bool> = p
        .iter()
        .map(|q| q[0] > 0.0 && q[1] < lo + height * (hi - lo))
        .collect();
    let turned: Vec<[f64; 3]> = p.iter().map(|q| [-q[0], q[1], -q[2]]).collect();
    let turned = nearest(&mesh, &turned);
    let map = (0..p.len())
        .map(|v| if part[v] { turned[v] } else { v })
        .collect();
    (mesh, map, part)
}

/// [`turned_leg`] below the knee, with the body's basis and ASMWD.
fn turned_shin() -> (Side, Vec<usize>, Vec<bool>) {
    let (mesh, map, part) = turned_leg(0.15);
    (Side::new(mesh), map, part)
}

#[test]
fn the_identity_tears_nothing_and_a_turned_part_tears_at_its_rim() {
    let (side, map, part) = turned_shin();
    let identity: Vec<usize> = (0..side.mesh.vertex_count()).collect();
    assert!(
        torn_edges(&side.mesh, &side.mesh, &side.basis(), &identity, 4.0)
            .unwrap()
            .is_empty()
    );
    let torn = torn_edges(&side.mesh, &side.mesh, &side.basis(), &map, 4.0).unwrap();
    assert!(!torn.is_empty());
    // Inside the turned part neighbours stay neighbours: every torn edge crosses its rim.
    assert!(torn.iter().all(|&[a, b]| part[a] != part[b]));
    // The turn keeps the orientation, so the flip repair has nothing to see.
    let flipped = flipped_share(&side.mesh, &side.mesh, &side.basis(), &map, 20).unwrap();
    assert!(flipped < 0.02, "flipped share {flipped}");
}

#[test]
fn the_trusted_region_is_the_body_without_the_turned_part() {
    let (side, map, part) = turned_shin();
    let basis = side.basis();
    let (region, shares) =
        torn_regions(&side.mesh, &side.mesh, &basis, &map, basis.mass(), 4.0).unwrap();
    assert!(region.iter().zip(&part).all(|(&r, &p)| (r == 0) != p));
    let share = shares[0];
    let total: f64 = basis.mass().iter().sum();
    let outside: f64 = (0..part.len())
        .filter(|&v| part[v])
        .map(|v| basis.mass()[v])
        .sum();
    assert!((share - (1.0 - outside / total)).abs() < 1e-12);
    assert!(share < 0.99 && share > 0.8, "share {share}");
}

#[test]
fn regions_are_numbered_by_area_and_cover_counts_the_area_hit() {
    let (mesh, map, part) = turned_leg(0.15);
    let cfg = DescriptorConfig::new(DescriptorKind::Asmwd);
    let spectrum = lbo_basis(&mesh, 30, &cfg).unwrap();
    let basis = Basis::new(
        spectrum.values(),
        spectrum.vectors().as_ref(),
        spectrum.mass(),
    )
    .unwrap();
    let (region, shares) = torn_regions(&mesh, &mesh, &basis, &map, basis.mass(), 4.0).unwrap();
    assert_eq!(shares.len(), 2, "{shares:?}");
    assert!(shares[0] > shares[1] && (shares.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    assert!(region.iter().zip(&part).all(|(&r, &p)| (r == 1) == p));
    let identity: Vec<usize> = (0..mesh.vertex_count()).collect();
    assert!((cover(&identity, &basis) - 1.0).abs() < 1e-12);
    // The turned leg lands on the right leg, which the rest of the map hits already.
    assert!((cover(&map, &basis) - shares[0]).abs() < 0.01);
    let total: f64 = basis.mass().iter().sum();
    let collapsed = vec![7; mesh.vertex_count()];
    assert!((cover(&collapsed, &basis) - basis.mass()[7] / total).abs() < 1e-15);
}

#[test]
fn the_masked_fit_is_the_pullback_on_every_vertex_and_ignores_what_it_masks() {
    let (side, map, part) = turned_shin();
    let basis = side.basis();
    let k = 20;
    let everywhere = vec![true; map.len()];
    let full = masked_fit(&map, &basis, &basis, &everywhere, k).unwrap();
    let pullback = FunctionalMap::from_pointwise(&map, &basis, &basis, k, k).unwrap();
    let (a, b) = (full.matrix(), pullback.matrix());
    for i in 0..k {
        for j in 0..k {
            assert!((a[(i, j)] - b[(i, j)]).abs() < 1e-9, "({i}, {j})");
        }
    }
    // Off the turned part the map is the identity, so the fit there is C = I.
    let rest: Vec<bool> = part.iter().map(|&p| !p).collect();
    let c = masked_fit(&map, &basis, &basis, &rest, k).unwrap();
    let c = c.matrix();
    for i in 0..k {
        for j in 0..k {
            let want = if i == j { 1.0 } else { 0.0 };
            assert!((c[(i, j)] - want).abs() < 1e-8, "({i}, {j}): {}", c[(i, j)]);
        }
    }
    assert!(masked_fit(&map, &basis, &basis, &rest[1..], k).is_err());
}

#[test]
fn the_tear_repair_turns_the_part_back_and_leaves_a_good_map_alone() {
    let (side, map, _) = turned_shin();
    let shape = side.shape();
    let basis = side.basis();
    let identity: Vec<usize> = (0..side.mesh.vertex_count()).collect();
    let zoomout = ZoomOutOptions::default();
    // The test body has 1634 vertices, so fewer edges across a limb than the 5K-7K of the
    // collections the default was measured on.
    let opts = TearOptions {
        factor: 4.0,
        ..TearOptions::default()
    };
    let fmap = FunctionalMap::from_pointwise(&map, &basis, &basis, 20, 20).unwrap();
    let score = map_score(&shape, &shape, &map, zoomout.k_final).unwrap();
    let before = error(&side.mesh, &map, &identity);
    let r = repair_tears(&shape, &shape, (map, fmap, score), &zoomout, None, &opts).unwrap();
    let after = error(&side.mesh, &r.map, &identity);
    assert!(
        r.kept >= 1 && r.score < score,
        "kept {}, {} -> {}",
        r.kept,
        score,
        r.score
    );
    assert!(before > 0.01 && after < 0.002, "error {before} -> {after}");
    // A map with no tear is not touched.
    let c = FunctionalMap::identity(20);
    let s = map_score(&shape, &shape, &identity, zoomout.k_final).unwrap();
    let r = repair_tears(
        &shape,
        &shape,
        (identity.clone(), c, s),
        &zoomout,
        None,
        &opts,
    )
    .unwrap();
    assert_eq!((r.tried, r.kept), (0, 0));
    assert_eq!(r.map, identity);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(8))]

    /// Wherever the leg is cut, the torn edges are its rim, a larger factor tears a subset of
    /// them, and the trusted region is the body without the leg. Factors from 4 (what a mesh
    /// of this body's 1.6K vertices wants, `TearOptions::factor`) to 5.5: at 6 a cut at 0.26
    /// or higher, near the hip, has too few of its rim edges torn to close it, and the leg
    /// stays joined to the body (a grid of heights 0.12–0.30 by 0.01 and factors 4–6 by 0.25
    /// fails only there).
    #[test]
    fn any_turned_leg_is_cut_at_its_rim(height in 0.12f64..0.3, factor in 4.0f64..5.5) {
        let (mesh, map, part) = turned_leg(height);
        let cfg = DescriptorConfig::new(DescriptorKind::Asmwd);
        let spectrum = lbo_basis(&mesh, 30, &cfg).unwrap();
        let basis = Basis::new(spectrum.values(), spectrum.vectors().as_ref(), spectrum.mass()).unwrap();
        let torn = torn_edges(&mesh, &mesh, &basis, &map, factor).unwrap();
        prop_assert!(!torn.is_empty());
        prop_assert!(torn.iter().all(|&[a, b]| part[a] != part[b]));
        let fewer = torn_edges(&mesh, &mesh, &basis, &map, 1.5 * factor).unwrap();
        prop_assert!(fewer.iter().all(|e| torn.contains(e)));
        let (region, _) = torn_regions(&mesh, &mesh, &basis, &map, basis.mass(), factor).unwrap();
        prop_assert!(region.iter().zip(&part).all(|(&r, &p)| (r == 0) != p));
    }
}
