//! `both-ways`' second opinion (`SecondFit`): when it is asked, what it offers, which map is
//! kept, and the options it refuses.

mod common;
use common::{bodies, both_ways_alone, error, Side};

use asmw_match::{dense_map, map_score, PipelineOptions, SecondFit};

/// Both directions on every pair (no map trusted alone: see tests/trust.rs), and no third
/// opinion (tests/nearest_opinion.rs) or fourth (tests/discrete_opinion.rs).
fn both_ways(second_fit: SecondFit) -> PipelineOptions {
    PipelineOptions {
        second_fit,
        ..both_ways_alone()
    }
}

/// Every map in doubt (scores are >= 0).
fn in_doubt(second_fit: SecondFit) -> PipelineOptions {
    PipelineOptions {
        doubt: -1.0,
        ..both_ways(second_fit)
    }
}

/// Asked whatever the score (with every map in doubt), kept whenever lower.
const ALWAYS: SecondFit = SecondFit {
    k: 20,
    below: f64::INFINITY,
    margin: 1.0,
};

#[test]
fn the_second_fit_is_offered_only_inside_its_band_and_kept_only_below_its_margin() {
    let (meshes, _) = bodies();
    let (a, b) = (Side::new(meshes[1].clone()), Side::new(meshes[2].clone()));
    let (sa, sb) = (a.shape(), b.shape());
    let k = PipelineOptions::default().zoomout.k_final;

    // Off, or asked below any score (between -1 and -0.5): the two maps of both-ways, no third.
    let off = dense_map(&sa, &sb, &in_doubt(SecondFit::OFF)).unwrap();
    assert_eq!(off.candidates.len(), 2);
    let out_of_band = SecondFit {
        below: -0.5,
        ..ALWAYS
    };
    let m = dense_map(&sa, &sb, &in_doubt(out_of_band)).unwrap();
    assert_eq!(m.map, off.map);
    assert_eq!(m.candidates.len(), 2);

    // Always asked: a third candidate, made the other way from a 20 × 20 fit, scored by the same
    // map score as the kept map.
    let m = dense_map(&sa, &sb, &in_doubt(ALWAYS)).unwrap();
    assert_eq!(m.candidates.len(), 3);
    let second = m
        .candidates
        .iter()
        .find(|c| c.name == "reverse-second-fit")
        .expect("the second fit's candidate");
    // Every candidate carries its own map's score (the repaired ones their repair's).
    for c in &m.candidates {
        let rescored = map_score(&sa, &sb, &c.map, k).unwrap();
        assert!(
            (rescored - c.score).abs() <= 1e-12 * rescored.max(1.0),
            "{}: {} against {rescored}",
            c.name,
            c.score
        );
    }
    // The kept map comes first: the second fit if it scores below the better of the two,
    // the better of the two otherwise.
    assert_eq!(m.map, m.candidates[0].map);
    let best_of_two = off.candidates[0].score;
    if second.score < best_of_two {
        assert_eq!(m.candidates[0].name, "reverse-second-fit");
        assert_eq!(m.map, second.map);
    } else {
        assert_eq!(m.map, off.map);
    }
    // A margin no score can meet keeps the better of the two.
    let never = SecondFit {
        margin: 1e-300,
        ..ALWAYS
    };
    let m = dense_map(&sa, &sb, &in_doubt(never)).unwrap();
    assert_eq!(m.candidates.len(), 3);
    assert_eq!(m.map, off.map);

    // A first fit too small to find the map (2 × 2) against the second opinion's 20 × 20: the
    // second map scores lower, is kept, and is the better map (the poses share their vertex
    // numbering, so the truth is the identity). The symmetry maps keep the pipeline's step:
    // with the default step of 10 the reverse direction's repair already turns the 2 × 2
    // fit's map into one of error 0.048, which the second fit's (0.095) outscores, 0.23
    // against 0.33, so the construction would no longer have a first fit that fails.
    let poor = |second_fit| {
        let mut o = in_doubt(second_fit);
        (o.fit.k_from, o.fit.k_to) = (2, 2);
        o.flips.symmetry_step = None;
        o
    };
    let alone = dense_map(&sa, &sb, &poor(SecondFit::OFF)).unwrap();
    let m = dense_map(&sa, &sb, &poor(ALWAYS)).unwrap();
    assert!(m.candidates[0].score < alone.candidates[0].score);
    assert_eq!(m.candidates[0].name, "reverse-second-fit");
    let truth: Vec<usize> = (0..b.mesh.vertex_count()).collect();
    let (before, after) = (
        error(&b.mesh, &alone.map, &truth),
        error(&b.mesh, &m.map, &truth),
    );
    assert!(after < before, "{before} -> {after}");
}

#[test]
fn with_the_second_fit_asked_a_shape_is_still_matched_onto_itself_exactly() {
    let (meshes, _) = bodies();
    let side = Side::new(meshes[1].clone());
    let s = side.shape();
    let m = dense_map(&s, &s, &in_doubt(ALWAYS)).unwrap();
    assert_eq!(m.candidates.len(), 3);
    let identity: Vec<usize> = (0..side.mesh.vertex_count()).collect();
    assert_eq!(error(&side.mesh, &m.map, &identity), 0.0);
    let second = m
        .candidates
        .iter()
        .find(|c| c.name == "reverse-second-fit")
        .unwrap();
    assert_eq!(second.map, identity);
}

#[test]
fn only_a_map_in_doubt_has_its_reversed_map_repaired_and_a_second_opinion() {
    let (meshes, _) = bodies();
    let (a, b) = (Side::new(meshes[1].clone()), Side::new(meshes[2].clone()));
    let (sa, sb) = (a.shape(), b.shape());
    let reverse = |opts: &PipelineOptions| {
        let m = dense_map(&sa, &sb, opts).unwrap();
        let r = m.candidates.iter().find(|c| c.name == "reverse-oriented");
        (m.candidates.len(), r.unwrap().score)
    };
    // Nothing in doubt: the reversed map as read off, and no second opinion however wide its
    // band.
    let (n, unrepaired) = reverse(&PipelineOptions {
        doubt: 1e300,
        ..both_ways(SecondFit {
            below: f64::INFINITY,
            ..ALWAYS
        })
    });
    assert_eq!(n, 2);
    // Everything in doubt: the reversed map repaired (kept only if it scores lower).
    let (n, repaired) = reverse(&in_doubt(ALWAYS));
    assert_eq!(n, 3);
    assert!(repaired <= unrepaired, "{unrepaired} -> {repaired}");
}

#[test]
fn bad_second_fit_options_are_refused_and_off_needs_none() {
    let nan = PipelineOptions {
        doubt: f64::NAN,
        ..both_ways(SecondFit::OFF)
    };
    assert!(nan.check().unwrap_err().to_string().contains("doubt"));
    for bad in [
        SecondFit {
            below: 0.25,
            ..SecondFit::default()
        },
        SecondFit {
            below: f64::NAN,
            ..SecondFit::default()
        },
        SecondFit {
            margin: 0.0,
            ..SecondFit::default()
        },
        SecondFit {
            margin: 1.5,
            ..SecondFit::default()
        },
    ] {
        let err = both_ways(bad).check().unwrap_err().to_string();
        assert!(err.contains("second fit"), "{err}");
        // Off, the same bounds are not looked at.
        both_ways(SecondFit { k: 0, ..bad }).check().unwrap();
    }
    both_ways(SecondFit::default()).check().unwrap();
}
