//! Symmetries made once per shape (`shape_symmetry`, `MapShape::symmetry`): the same maps as
//! when each pair makes them, and a symmetry of the wrong size refused.

mod common;
use common::{bodies, Side};

use asmw_match::{dense_map, shape_symmetry, MapShape, PipelineOptions, Refinement};

fn given<'a>(s: &'a Side, sym: &'a [usize]) -> MapShape<'a> {
    MapShape {
        symmetry: Some(sym),
        ..s.shape()
    }
}

fn options(refinement: Refinement) -> PipelineOptions {
    PipelineOptions {
        refinement,
        samples: Some(800),
        // Every map in doubt: both-ways repairs the reversed map too.
        doubt: -1.0,
        ..Default::default()
    }
}

#[test]
fn symmetries_made_once_per_shape_give_the_maps_each_pair_makes() {
    let (meshes, _) = bodies();
    let (a, b) = (Side::new(meshes[1].clone()), Side::new(meshes[2].clone()));
    for refinement in [Refinement::BothWays, Refinement::Oriented] {
        let opts = options(refinement);
        assert!(refinement.needs_symmetry());
        let made_per_pair = dense_map(&a.shape(), &b.shape(), &opts).unwrap();
        // The pair made at least one symmetry, or the comparison would prove nothing.
        let made: Vec<&str> = made_per_pair
            .stages
            .iter()
            .map(|(n, _)| *n)
            .filter(|n| n.ends_with("symmetry"))
            .collect();
        assert!(!made.is_empty(), "{refinement:?}: no symmetry was made");

        let (sym_a, sym_b) = (
            shape_symmetry(&a.shape(), &opts).unwrap(),
            shape_symmetry(&b.shape(), &opts).unwrap(),
        );
        let (sa, sb) = (given(&a, &sym_a), given(&b, &sym_b));
        let m = dense_map(&sa, &sb, &opts).unwrap();
        assert_eq!(m.map, made_per_pair.map, "{refinement:?}");
        let scores = |d: &asmw_match::DenseMap| -> Vec<(&'static str, f64)> {
            d.candidates.iter().map(|c| (c.name, c.score)).collect()
        };
        assert_eq!(scores(&m), scores(&made_per_pair));
        assert!(
            m.stages.iter().all(|(n, _)| !n.ends_with("symmetry")),
            "{refinement:?}: a given symmetry was made again: {:?}",
            m.stages
        );
    }
    assert!(!Refinement::FmapZoomOut.needs_symmetry());
}

#[test]
fn a_symmetry_of_the_wrong_size_or_range_is_refused() {
    let (meshes, _) = bodies();
    let (a, b) = (Side::new(meshes[0].clone()), Side::new(meshes[1].clone()));
    let n = b.mesh.vertex_count();
    let opts = options(Refinement::BothWays);
    let short: Vec<usize> = (0..n - 1).collect();
    let outside: Vec<usize> = (0..n).map(|v| if v == 7 { n } else { v }).collect();
    for bad in [&short, &outside] {
        let sb = MapShape {
            symmetry: Some(bad),
            ..b.shape()
        };
        let err = dense_map(&a.shape(), &sb, &opts).unwrap_err().to_string();
        assert!(err.contains("target shape's given symmetry"), "{err}");
        assert_eq!(err.matches("dimension mismatch").count(), 1, "{err}");
    }
}

/// `both-ways` runs its two directions side by side: the map, the candidates' scores and the
/// stages are those of one thread doing one direction after the other, and both directions'
/// symmetries (the forward repair's and the reverse repair's) are made and kept.
#[test]
fn both_ways_side_by_side_equals_one_thread() {
    let (meshes, _) = bodies();
    let (a, b) = (Side::new(meshes[1].clone()), Side::new(meshes[2].clone()));
    // trust 0: the two directions side by side (with a trust above 0 and every map in
    // doubt, one after the other: the same maps, compared below).
    let opts = PipelineOptions {
        trust: 0.0,
        ..options(Refinement::BothWays)
    };
    let on = |threads: usize, opts: &PipelineOptions| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| dense_map(&a.shape(), &b.shape(), opts).unwrap())
    };
    let (one, two) = (on(1, &opts), on(2, &opts));
    let in_turn = on(2, &options(Refinement::BothWays));
    assert!(in_turn.candidates.len() >= 2);
    assert_eq!(in_turn.map, two.map);
    assert_eq!(one.map, two.map);
    let scores = |d: &asmw_match::DenseMap| -> Vec<(&'static str, f64)> {
        d.candidates.iter().map(|c| (c.name, c.score)).collect()
    };
    assert_eq!(scores(&one), scores(&two));
    assert_eq!(scores(&in_turn), scores(&two));
    let names = |d: &asmw_match::DenseMap| -> Vec<&'static str> {
        d.stages.iter().map(|(n, _)| *n).collect()
    };
    assert_eq!(names(&one), names(&two));
    for stage in [
        "target symmetry",
        "source symmetry",
        "reverse zoomout",
        "reversal",
    ] {
        assert!(names(&two).contains(&stage), "{stage}: {:?}", names(&two));
    }
    // Each symmetry made once: the reverse branch's is kept for the repairs after it.
    for stage in ["target symmetry", "source symmetry"] {
        let n = names(&two).iter().filter(|&&n| n == stage).count();
        assert_eq!(n, 1, "{stage} made {n} times: {:?}", names(&two));
    }
}
