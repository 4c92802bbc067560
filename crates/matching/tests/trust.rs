//! `both-ways`' trusted maps (`PipelineOptions::trust`): a forward map that scores below the
//! threshold, and is not in doubt, is kept without the reverse direction; any other map goes
//! through both directions as with the threshold at 0.

mod common;
use common::{bodies, error, Side};

use asmw_match::{dense_map, map_score, PipelineOptions, Refinement, SecondFit};

fn both_ways(trust: f64) -> PipelineOptions {
    PipelineOptions {
        refinement: Refinement::BothWays,
        samples: Some(800),
        trust,
        ..Default::default()
    }
}

fn ran_reverse(m: &asmw_match::DenseMap) -> bool {
    m.stages.iter().any(|(name, _)| name.starts_with("reverse"))
}

#[test]
fn a_trusted_forward_map_is_kept_without_the_reverse_direction() {
    let (meshes, _) = bodies();
    let (a, b) = (Side::new(meshes[1].clone()), Side::new(meshes[2].clone()));
    let (sa, sb) = (a.shape(), b.shape());
    let k = PipelineOptions::default().zoomout.k_final;

    // Never trusted: both directions, as before the option existed.
    let both = dense_map(&sa, &sb, &both_ways(0.0)).unwrap();
    assert!(ran_reverse(&both));
    assert!(both.candidates.len() >= 2);
    let forward = both
        .candidates
        .iter()
        .find(|c| c.name == "oriented")
        .expect("the forward candidate")
        .clone();

    // Trusted (threshold above its score, below the doubt threshold): the forward map alone,
    // the same map as the forward candidate of both directions, and no reverse stage run.
    let opts = PipelineOptions {
        doubt: f64::INFINITY,
        second_fit: SecondFit::OFF,
        ..both_ways(2.0 * forward.score)
    };
    let trusted = dense_map(&sa, &sb, &opts).unwrap();
    assert!(!ran_reverse(&trusted), "{:?}", trusted.stages);
    assert_eq!(trusted.candidates.len(), 1);
    assert_eq!(trusted.candidates[0].name, "oriented");
    assert_eq!(trusted.map, forward.map);
    assert_eq!(trusted.candidates[0].score, forward.score);
    assert_eq!(
        map_score(&sa, &sb, &trusted.map, k).unwrap(),
        trusted.candidates[0].score
    );

    // Not trusted (threshold at or below its score): both directions, and the same kept map,
    // candidates and scores as with the threshold at 0, the directions run one after the other.
    for trust in [forward.score, 0.5 * forward.score] {
        let m = dense_map(&sa, &sb, &both_ways(trust)).unwrap();
        assert!(ran_reverse(&m));
        assert_eq!(m.map, both.map, "trust {trust}");
        let names = |m: &asmw_match::DenseMap| {
            m.candidates
                .iter()
                .map(|c| (c.name, c.score, c.map.clone()))
                .collect::<Vec<_>>()
        };
        assert_eq!(names(&m), names(&both), "trust {trust}");
    }
}

#[test]
fn a_map_in_doubt_is_never_trusted() {
    let (meshes, _) = bodies();
    let (a, b) = (Side::new(meshes[1].clone()), Side::new(meshes[2].clone()));
    let (sa, sb) = (a.shape(), b.shape());
    // Every map in doubt, any trust: both directions.
    let opts = PipelineOptions {
        doubt: -1.0,
        ..both_ways(1e300)
    };
    let m = dense_map(&sa, &sb, &opts).unwrap();
    assert!(ran_reverse(&m));
    assert!(m.candidates.len() >= 2);
}

#[test]
fn a_shape_onto_itself_is_matched_exactly_when_trusted() {
    let (meshes, _) = bodies();
    let side = Side::new(meshes[1].clone());
    let s = side.shape();
    let opts = PipelineOptions {
        doubt: f64::INFINITY,
        second_fit: SecondFit::OFF,
        ..both_ways(1e300)
    };
    let m = dense_map(&s, &s, &opts).unwrap();
    let identity: Vec<usize> = (0..side.mesh.vertex_count()).collect();
    assert_eq!(error(&side.mesh, &m.map, &identity), 0.0);
    // The identity's map score is positive (its descriptor and coupling terms vanish only to
    // rounding), so whether it is trusted depends on that rounding: either way it is exact.
    assert!(!m.candidates.is_empty());
}

#[test]
fn bad_trust_thresholds_are_refused() {
    for bad in [-0.1, f64::NAN, f64::INFINITY] {
        let err = both_ways(bad).check().unwrap_err().to_string();
        assert!(err.contains("trust"), "{bad}: {err}");
    }
    assert!(both_ways(0.0).check().is_ok());
    assert!(both_ways(0.2).check().is_ok());
}
