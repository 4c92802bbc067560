//! `both-ways`' third opinion (`PipelineOptions::nearest_opinion`): for a map in doubt, ZoomOut
//! from the descriptors' nearest-neighbour map and its repairs, in each direction (the reverse
//! one reversed), two more candidates.

mod common;
use common::{bodies, both_ways_alone, kept_and_opinion_errors, matched_onto_itself, Side};

use asmw_match::{dense_map, map_score, PipelineOptions, Refinement, SecondFit};

fn both_ways(doubt: f64, nearest_opinion: bool) -> PipelineOptions {
    PipelineOptions {
        doubt,
        nearest_opinion,
        ..both_ways_alone()
    }
}

#[test]
fn a_map_in_doubt_gets_the_nearest_neighbour_zoomout_as_a_candidate() {
    let (meshes, _) = bodies();
    let (a, b) = (Side::new(meshes[1].clone()), Side::new(meshes[2].clone()));
    let (sa, sb) = (a.shape(), b.shape());
    let k = PipelineOptions::default().zoomout.k_final;

    // Off: the two maps of both directions.
    let off = dense_map(&sa, &sb, &both_ways(-1.0, false)).unwrap();
    assert_eq!(off.candidates.len(), 2);
    // Nothing in doubt: not asked.
    let sure = dense_map(&sa, &sb, &both_ways(1e300, true)).unwrap();
    assert_eq!(sure.candidates.len(), 2);
    assert!(!sure.stages.iter().any(|(n, _)| n.contains("nearest")));

    // Every map in doubt: two more candidates, scored by the same map score, the forward one's
    // repairs only lowering the score of ZoomOut's map from the nearest neighbours.
    let on = dense_map(&sa, &sb, &both_ways(-1.0, true)).unwrap();
    assert_eq!(on.candidates.len(), 4);
    let reverse = on
        .candidates
        .iter()
        .find(|c| c.name == "reverse-nearest-zoomout")
        .expect("the third opinion's reverse direction");
    assert_eq!(map_score(&sa, &sb, &reverse.map, k).unwrap(), reverse.score);
    assert_eq!(reverse.map.len(), a.mesh.vertex_count());
    assert!(on
        .stages
        .iter()
        .any(|(n, _)| *n == "reverse nearest-neighbour zoomout"));
    let third = on
        .candidates
        .iter()
        .find(|c| c.name == "nearest-zoomout")
        .expect("the third opinion");
    assert_eq!(map_score(&sa, &sb, &third.map, k).unwrap(), third.score);
    let zoomout = PipelineOptions {
        refinement: Refinement::ZoomOut,
        ..both_ways(-1.0, true)
    };
    let plain = dense_map(&sa, &sb, &zoomout).unwrap();
    assert!(third.score <= map_score(&sa, &sb, &plain.map, k).unwrap());
    assert!(on
        .stages
        .iter()
        .any(|(n, _)| *n == "nearest-neighbour zoomout"));
    // Each kept only below the margin of the best before it; the kept map comes first.
    let best = off.candidates[0].score;
    let margin = SecondFit::default().margin;
    assert_eq!(on.map, on.candidates[0].map);
    let after_forward = if third.score < margin * best {
        ("nearest-zoomout", third.score)
    } else {
        (off.candidates[0].name, best)
    };
    if reverse.score < margin * after_forward.1 {
        assert_eq!(on.candidates[0].name, "reverse-nearest-zoomout");
    } else {
        assert_eq!(on.candidates[0].name, after_forward.0);
        if after_forward.0 == off.candidates[0].name {
            assert_eq!(on.map, off.map);
        }
    }
    // On these bodies (same vertex numbering) ZoomOut from the nearest neighbours lands farther
    // from the truth than the fitted maps, and scores worse: the kept map stays near it.
    kept_and_opinion_errors(&b.mesh, &on, &third.map, "third opinion");
}

#[test]
fn with_the_third_opinion_a_shape_is_still_matched_onto_itself_exactly() {
    matched_onto_itself(
        &both_ways(-1.0, true),
        &["nearest-zoomout", "reverse-nearest-zoomout"],
    );
}
