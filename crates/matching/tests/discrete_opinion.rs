//! `both-ways`' fourth opinion (`PipelineOptions::discrete_opinion`): for a map still in doubt
//! after the third opinion, the discrete optimisation (not repaired), one more candidate.

mod common;
use common::{bodies, both_ways_alone, kept_and_opinion_errors, matched_onto_itself, Side};

use asmw_match::{dense_map, map_score, PipelineOptions, Refinement, SecondFit};

fn both_ways(doubt: f64, discrete_opinion: bool) -> PipelineOptions {
    PipelineOptions {
        doubt,
        discrete_opinion,
        ..both_ways_alone()
    }
}

#[test]
fn a_map_still_in_doubt_gets_the_discrete_optimisation_as_a_candidate() {
    let (meshes, _) = bodies();
    let (a, b) = (Side::new(meshes[1].clone()), Side::new(meshes[2].clone()));
    let (sa, sb) = (a.shape(), b.shape());
    let k = PipelineOptions::default().zoomout.k_final;

    // Off: the two maps of both directions.
    let off = dense_map(&sa, &sb, &both_ways(-1.0, false)).unwrap();
    assert_eq!(off.candidates.len(), 2);
    assert!(!off.stages.iter().any(|(n, _)| n.contains("discrete")));
    // On, but nothing in doubt: not asked.
    let sure = dense_map(&sa, &sb, &both_ways(1e300, true)).unwrap();
    assert_eq!(sure.candidates.len(), 2);
    assert!(!sure.stages.iter().any(|(n, _)| n.contains("discrete")));
    // Above the second fit's upper bound (pairs far from isometric): not asked either.
    let far = PipelineOptions {
        second_fit: SecondFit {
            below: -0.5,
            ..SecondFit::OFF
        },
        ..both_ways(-1.0, true)
    };
    assert_eq!(dense_map(&sa, &sb, &far).unwrap().candidates.len(), 2);

    // Every map in doubt: one more candidate, the `discrete` pipeline's own map, scored by the
    // same map score.
    let on = dense_map(&sa, &sb, &both_ways(-1.0, true)).unwrap();
    assert_eq!(on.candidates.len(), 3);
    let fourth = on
        .candidates
        .iter()
        .find(|c| c.name == "discrete")
        .expect("the fourth opinion");
    assert_eq!(fourth.map.len(), a.mesh.vertex_count());
    assert_eq!(map_score(&sa, &sb, &fourth.map, k).unwrap(), fourth.score);
    let discrete = PipelineOptions {
        refinement: Refinement::Discrete,
        ..both_ways(-1.0, true)
    };
    let plain = dense_map(&sa, &sb, &discrete).unwrap();
    assert_eq!(fourth.map, plain.map);
    assert!(on.stages.iter().any(|(n, _)| *n == "discrete optimisation"));
    // Kept only below the margin of the best before it; the kept map comes first.
    let best = off.candidates[0].score;
    assert_eq!(on.map, on.candidates[0].map);
    if fourth.score < SecondFit::default().margin * best {
        assert_eq!(on.candidates[0].name, "discrete");
    } else {
        assert_eq!(on.candidates[0].name, off.candidates[0].name);
        assert_eq!(on.map, off.map);
    }
    // These bodies share their vertex numbering: both the kept map and the discrete
    // optimisation's land near the identity.
    let (_, fourth_error) = kept_and_opinion_errors(&b.mesh, &on, &fourth.map, "fourth opinion");
    assert!(fourth_error < 0.05, "{fourth_error}");
}

#[test]
fn with_the_fourth_opinion_a_shape_is_still_matched_onto_itself_exactly() {
    matched_onto_itself(&both_ways(-1.0, true), &["discrete"]);
}
