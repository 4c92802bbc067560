//! `both-ways`' joint choice (`PipelineOptions::joint_choice`): for a map in doubt, the pair's
//! two maps chosen together, each candidate by its own score times the score of the map it
//! implies the other way.

mod common;
use common::{bodies, both_ways_alone, error, matched_onto_itself, Side};

use asmw_eval::synthetic::{SyntheticCollection, SyntheticOptions};
use asmw_match::{dense_map, map_score, PipelineOptions};

fn both_ways(doubt: f64, joint_choice: bool) -> PipelineOptions {
    PipelineOptions {
        doubt,
        nearest_opinion: true,
        joint_choice,
        ..both_ways_alone()
    }
}

#[test]
fn a_map_in_doubt_is_chosen_with_the_map_it_implies_the_other_way() {
    let (meshes, _) = bodies();
    let (a, b) = (Side::new(meshes[1].clone()), Side::new(meshes[2].clone()));
    let (sa, sb) = (a.shape(), b.shape());
    let k = PipelineOptions::default().zoomout.k_final;
    let joint = |m: &asmw_match::DenseMap| m.stages.iter().any(|(n, _)| *n == "joint choice");
    let inverted = "inverted-reverse-nearest";

    // Off: no inverted candidate, no joint choice.
    let off = dense_map(&sa, &sb, &both_ways(-1.0, false)).unwrap();
    assert!(!joint(&off));
    assert!(!off.candidates.iter().any(|c| c.name == inverted));
    // Nothing in doubt: not asked, the same map as off.
    let sure = dense_map(&sa, &sb, &both_ways(1e300, true)).unwrap();
    assert!(!joint(&sure));
    assert_eq!(
        sure.map,
        dense_map(&sa, &sb, &both_ways(1e300, false)).unwrap().map
    );

    // Every map in doubt: the reverse nearest-neighbour map turned round joins the candidates,
    // scored by the same map score, and the joint choice runs; the kept map comes first.
    let on = dense_map(&sa, &sb, &both_ways(-1.0, true)).unwrap();
    assert!(joint(&on));
    let inv = on
        .candidates
        .iter()
        .find(|c| c.name == inverted)
        .expect("the inverted candidate");
    assert_eq!(inv.map.len(), a.mesh.vertex_count());
    assert_eq!(map_score(&sa, &sb, &inv.map, k).unwrap(), inv.score);
    assert_eq!(on.map, on.candidates[0].map);
    assert_eq!(on.candidates.len(), off.candidates.len() + 1);
    // The bodies share their vertex numbering: the kept map stays near the identity.
    let identity: Vec<usize> = (0..b.mesh.vertex_count()).collect();
    let kept = error(&b.mesh, &on.map, &identity);
    eprintln!("kept {kept:.4} ({})", on.candidates[0].name);
    assert!(kept < 0.02, "{kept}");
}

#[test]
fn with_the_joint_choice_a_shape_is_still_matched_onto_itself_exactly() {
    matched_onto_itself(&both_ways(-1.0, true), &["inverted-reverse-nearest"]);
    matched_onto_itself(
        &PipelineOptions {
            second_fit: asmw_match::SecondFit::default(),
            ..both_ways(-1.0, true)
        },
        &["inverted-reverse-nearest"],
    );
}

/// The synthetic collection's pair whose map `both-ways` turned wholly round before the joint
/// choice (s02_p01 → s04_p02: left to right and front to back, orientation kept, 0.556 in
/// `cargo xtask eval --pairs 40 --descriptors asmwd --refine both-ways`), with the pipeline's
/// defaults: with the joint choice it is found from the reverse direction's map.
#[test]
fn a_wholly_turned_map_is_found_the_right_way_round() {
    let c = SyntheticCollection::generate(&SyntheticOptions::default()).unwrap();
    let shape = |name: &str| {
        let s = c.shapes.iter().find(|s| s.name == name).expect(name);
        Side::new(s.mesh.clone())
    };
    let (a, b) = (shape("s02_p01"), shape("s04_p02"));
    let (sa, sb) = (a.shape(), b.shape());
    let identity: Vec<usize> = (0..b.mesh.vertex_count()).collect();
    let solo = dense_map(
        &sa,
        &sb,
        &PipelineOptions {
            joint_choice: false,
            ..Default::default()
        },
    )
    .unwrap();
    let joint = dense_map(&sa, &sb, &PipelineOptions::default()).unwrap();
    let (e_solo, e_joint) = (
        error(&b.mesh, &solo.map, &identity),
        error(&b.mesh, &joint.map, &identity),
    );
    eprintln!(
        "without the joint choice {e_solo:.4} ({}), with it {e_joint:.4} ({})",
        solo.candidates[0].name, joint.candidates[0].name
    );
    assert!(e_joint < 0.05, "{e_joint}");
}
