//! Coarse-to-fine matching (`PipelineOptions::coarse`): large shapes matched on decimated
//! copies and read off once at full resolution give maps as good as the full pipeline's, the
//! identity onto itself, symmetries made once per shape equal to those each pair makes, and
//! shapes under the threshold are matched as before.

mod common;
use common::{bodies, error, Side};

use asmw_match::{dense_map, shape_symmetry, Coarse, MapShape, PipelineOptions, Refinement};

/// The bodies have 1634 vertices: decimate above 1000, to 600.
const COARSE: Coarse = Coarse {
    above: 1000,
    vertices: 600,
};

fn options(refinement: Refinement, coarse: Option<Coarse>) -> PipelineOptions {
    PipelineOptions {
        refinement,
        samples: Some(400),
        coarse,
        ..Default::default()
    }
}

fn stage_names(d: &asmw_match::DenseMap) -> Vec<&'static str> {
    d.stages.iter().map(|(n, _)| *n).collect()
}

#[test]
fn coarse_to_fine_maps_as_well_as_the_full_pipeline() {
    let (meshes, _) = bodies();
    let sides: Vec<Side> = meshes.into_iter().map(Side::new).collect();
    // The poses share their vertex numbering: the true map is the identity.
    let truth: Vec<usize> = (0..sides[0].mesh.vertex_count()).collect();
    // (Poses 1 and 2 are a hard pair: with 400 samples both pipelines fail it, 0.11–0.18.)
    for (i, j) in [(0, 1), (2, 0)] {
        let (a, b) = (&sides[i], &sides[j]);
        for refinement in [Refinement::BothWays, Refinement::FmapZoomOut] {
            let full = dense_map(&a.shape(), &b.shape(), &options(refinement, None)).unwrap();
            let coarse =
                dense_map(&a.shape(), &b.shape(), &options(refinement, Some(COARSE))).unwrap();
            let (ef, ec) = (
                error(&b.mesh, &full.map, &truth),
                error(&b.mesh, &coarse.map, &truth),
            );
            eprintln!("{i} -> {j} {refinement:?}: full {ef:.4}, coarse to fine {ec:.4}");
            assert!(ec < 0.01, "{refinement:?}: coarse-to-fine error {ec}");
            assert!(ec < 1.5 * ef + 0.002, "{refinement:?}: {ec} against {ef}");
            let names = stage_names(&coarse);
            assert_eq!(names.first(), Some(&"decimation"), "{names:?}");
            assert_eq!(names.last(), Some(&"full-resolution read-off"), "{names:?}");
            assert!(!stage_names(&full).contains(&"decimation"));
            assert_eq!(coarse.map.len(), a.mesh.vertex_count());
            for c in &coarse.candidates {
                assert_eq!(c.map.len(), a.mesh.vertex_count(), "{}", c.name);
                assert!(c.map.iter().all(|&t| t < b.mesh.vertex_count()));
            }
            // The kept functional map is the one read off: reading it off again gives the map.
            let fmap = coarse.fmap.as_ref().unwrap();
            let recovery = PipelineOptions::default().zoomout.recovery;
            let again = fmap.pointwise(&b.basis(), &a.basis(), recovery).unwrap();
            assert_eq!(again, coarse.map);
        }
    }
}

#[test]
fn a_shape_onto_itself_is_the_identity() {
    let (meshes, _) = bodies();
    let a = Side::new(meshes[1].clone());
    let m = dense_map(
        &a.shape(),
        &a.shape(),
        &options(Refinement::FmapZoomOut, Some(COARSE)),
    )
    .unwrap();
    let fixed = m.map.iter().enumerate().filter(|(v, &t)| *v == t).count();
    let share = fixed as f64 / m.map.len() as f64;
    assert!(share > 0.99, "{share} of the vertices map to themselves");
}

#[test]
fn symmetries_made_once_per_large_shape_are_those_each_pair_makes() {
    let (meshes, _) = bodies();
    let (a, b) = (Side::new(meshes[1].clone()), Side::new(meshes[2].clone()));
    let opts = PipelineOptions {
        // Every map in doubt: every repair runs, and asks for its symmetry.
        doubt: -1.0,
        ..options(Refinement::BothWays, Some(COARSE))
    };
    let per_pair = dense_map(&a.shape(), &b.shape(), &opts).unwrap();
    assert!(
        stage_names(&per_pair)
            .iter()
            .any(|n| n.ends_with("symmetry")),
        "no symmetry was made: the comparison would prove nothing"
    );
    let (sym_a, sym_b) = (
        shape_symmetry(&a.shape(), &opts).unwrap(),
        shape_symmetry(&b.shape(), &opts).unwrap(),
    );
    assert_eq!(sym_a.len(), a.mesh.vertex_count());
    let sa = MapShape {
        symmetry: Some(&sym_a),
        ..a.shape()
    };
    let sb = MapShape {
        symmetry: Some(&sym_b),
        ..b.shape()
    };
    let once = dense_map(&sa, &sb, &opts).unwrap();
    assert_eq!(once.map, per_pair.map);
    let scores = |d: &asmw_match::DenseMap| -> Vec<(&'static str, f64)> {
        d.candidates.iter().map(|c| (c.name, c.score)).collect()
    };
    assert_eq!(scores(&once), scores(&per_pair));
    assert!(stage_names(&once).iter().all(|n| !n.ends_with("symmetry")));
    // A true symmetry of the body, read through the regions, is mostly right: the symmetric
    // pose 0 has a known one.
    let (_, truth) = bodies();
    let s0 = Side::new(meshes[0].clone());
    let made = shape_symmetry(&s0.shape(), &opts).unwrap();
    let e = error(&s0.mesh, &made, &truth);
    assert!(e < 0.05, "symmetry error {e}");
}

#[test]
fn shapes_under_the_threshold_are_matched_as_before() {
    let (meshes, _) = bodies();
    let (a, b) = (Side::new(meshes[0].clone()), Side::new(meshes[2].clone()));
    let under = Coarse {
        above: 5000,
        vertices: 600,
    };
    let before = dense_map(&a.shape(), &b.shape(), &options(Refinement::Oriented, None)).unwrap();
    let now = dense_map(
        &a.shape(),
        &b.shape(),
        &options(Refinement::Oriented, Some(under)),
    )
    .unwrap();
    assert_eq!(now.map, before.map);
    assert!(!stage_names(&now).contains(&"decimation"));
}

#[test]
fn bad_coarse_sizes_are_refused() {
    let (meshes, _) = bodies();
    let a = Side::new(meshes[0].clone());
    for bad in [
        Coarse {
            above: 1000,
            vertices: 50,
        },
        Coarse {
            above: 1000,
            vertices: 1200,
        },
    ] {
        let opts = options(Refinement::FmapZoomOut, Some(bad));
        let err = dense_map(&a.shape(), &a.shape(), &opts)
            .unwrap_err()
            .to_string();
        assert!(err.contains("coarse matching"), "{err}");
        assert!(shape_symmetry(&a.shape(), &opts).is_err());
    }
}
