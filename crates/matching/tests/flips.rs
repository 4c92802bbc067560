//! The mirror image, the intrinsic symmetry and the flip repair against the synthetic bodies'
//! known symmetry and known maps (same template numbering in every pose).

mod common;
use common::{bodies, error, Side};

use asmw_descriptor::{describe, lbo_basis, DescriptorConfig, DescriptorKind};

use asmw_match::flips::{
    face_orientation, flipped_share, low_pass, repair_flips, unflipped, FlipOptions,
};
use asmw_match::symmetry::{mirrored_descriptors, symmetry_map};
use asmw_match::{
    dense_map, map_score, FunctionalMap, MapShape, PipelineOptions, Refinement, Subsample,
    TearOptions, ZoomOutOptions, ORIENTATION_PENALTY,
};

#[test]
fn the_identity_keeps_the_orientation_and_the_symmetry_reverses_it() {
    let (meshes, sym) = bodies();
    let body = &meshes[1];
    let identity: Vec<usize> = (0..body.vertex_count()).collect();
    let kept = face_orientation(body, body, &identity).unwrap();
    assert!(
        kept.iter().all(|&s| s > 0.0),
        "the identity reverses a face"
    );
    // The symmetry is a reflection: every face comes out the wrong way round, except near the
    // midline where sym[v] = v and faces collapse or straddle it.
    let flipped = face_orientation(body, body, &sym).unwrap();
    let negative = flipped.iter().filter(|&&s| s < 0.0).count() as f64 / flipped.len() as f64;
    assert!(
        negative > 0.9,
        "only {negative:.3} of the vertices reversed"
    );
    // Onto the mirror image the symmetry keeps the orientation, the identity reverses it.
    let mirror = body.mirror_image().unwrap();
    let onto = face_orientation(body, &mirror, &sym).unwrap();
    let positive = onto.iter().filter(|&&s| s > 0.0).count() as f64 / onto.len() as f64;
    assert!(
        positive > 0.9,
        "only {positive:.3} kept onto the mirror image"
    );
    let reversed = face_orientation(body, &mirror, &identity).unwrap();
    assert!(reversed.iter().all(|&s| s < 0.0));
    // A map that collapses everything to one vertex orients nothing.
    let collapsed = face_orientation(body, body, &vec![7; body.vertex_count()]).unwrap();
    assert!(collapsed.iter().all(|&s| s == 0.0));
}

#[test]
fn the_low_pass_filter_keeps_the_leading_eigenvectors_and_removes_the_others() {
    let (meshes, _) = bodies();
    let side = Side::new(meshes[0].clone());
    let b = side.basis();
    let phi = b.vectors();
    let n = b.vertex_count();
    let f: Vec<f64> = (0..n)
        .map(|i| 3.0 * phi[(i, 4)] - 2.0 * phi[(i, 40)])
        .collect();
    let smooth = low_pass(&b, &f, 20).unwrap();
    let worst = (0..n)
        .map(|i| (smooth[i] - 3.0 * phi[(i, 4)]).abs())
        .fold(0.0, f64::max);
    let scale = (0..n).map(|i| phi[(i, 4)].abs()).fold(0.0, f64::max);
    assert!(worst < 1e-8 * scale, "off by {worst:e}");
    assert!(low_pass(&b, &f[1..], 20).is_err());
    assert!(low_pass(&b, &f, 101).is_err());
}

#[test]
fn unflipped_sends_the_negative_vertices_through_the_symmetry() {
    let symmetry = vec![2, 1, 0, 3];
    let (map, moved) = unflipped(&[0, 0, 3], &[-1.0, 2.0, -0.5], &symmetry).unwrap();
    assert_eq!((map, moved), (vec![2, 0, 3], 2));
    assert!(unflipped(&[0, 4, 3], &[1.0, 1.0, 1.0], &symmetry).is_err());
    assert!(unflipped(&[0, 1], &[1.0], &symmetry).is_err());
}

#[test]
fn the_mirror_image_has_the_same_basis_and_permuted_descriptors() {
    let (meshes, _) = bodies();
    let side = Side::new(meshes[2].clone());
    let mirror = side.mesh.mirror_image().unwrap();
    let cfg = DescriptorConfig::new(DescriptorKind::Asmwd);
    let direct = describe(&mirror, &cfg).unwrap().values;
    let permuted = mirrored_descriptors(side.descriptors.as_ref(), &side.mirror).unwrap();
    let (mut diff, mut norm) = (0.0f64, 0.0f64);
    for j in 0..direct.ncols() {
        for i in 0..direct.nrows() {
            diff += (direct[(i, j)] - permuted[(i, j)]).powi(2);
            norm += direct[(i, j)].powi(2);
        }
    }
    assert!((diff / norm).sqrt() < 1e-6);
    let again = lbo_basis(&mirror, 30, &cfg).unwrap();
    for (a, b) in again.values().iter().zip(side.spectrum.values()) {
        assert!((a - b).abs() <= 1e-8 * b.abs().max(1.0), "{a} vs {b}");
    }
    // Not a permutation, or the wrong length: refused.
    let mut bad = side.mirror.clone();
    bad[1] = bad[0];
    assert!(mirrored_descriptors(side.descriptors.as_ref(), &bad).is_err());
    assert!(mirrored_descriptors(side.descriptors.as_ref(), &bad[1..]).is_err());
}

#[test]
fn the_symmetry_map_of_a_body_is_its_known_symmetry() {
    let (meshes, sym) = bodies();
    for pose in [0, 2] {
        let side = Side::new(meshes[pose].clone());
        let samples = asmw_match::farthest_points(side.mesh.positions(), 800);
        let zoomout = ZoomOutOptions::default();
        let found = symmetry_map(&side.shape(), &zoomout, Some(&samples)).unwrap();
        // The same as ZoomOut from the nearest neighbours onto the mirror image, built.
        let mirror = side.mesh.mirror_image().unwrap();
        let permuted = mirrored_descriptors(side.descriptors.as_ref(), &side.mirror).unwrap();
        let onto = dense_map(
            &side.shape(),
            &MapShape {
                mesh: &mirror,
                descriptors: permuted.as_ref(),
                ..side.shape()
            },
            &PipelineOptions {
                refinement: Refinement::ZoomOut,
                samples: Some(800),
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(found, onto.map, "pose {pose}");
        let e = error(&side.mesh, &found, &sym);
        let identity: Vec<usize> = (0..found.len()).collect();
        let trivial = error(&side.mesh, &identity, &sym);
        eprintln!("pose {pose}: symmetry off by {e:.4} (the identity: {trivial:.4})");
        // Pose 0 is itself symmetric (0.0014 measured); pose 2 is not, and its mirror image is
        // another pose to match (0.087 measured): the flip repair's weak point.
        let bound = if pose == 0 { 0.01 } else { 0.12 };
        assert!(
            e < bound && e < trivial / 2.5,
            "pose {pose}: symmetry off by {e:.4}"
        );
        // Without the mirror permutation there is no symmetry to find.
        let no_mirror = MapShape {
            mirror: None,
            ..side.shape()
        };
        let err = symmetry_map(&no_mirror, &zoomout, None)
            .unwrap_err()
            .to_string();
        assert!(err.contains("mirror permutation"), "{err}");
    }
}

/// The true map between two poses is the identity (same template numbering). One leg of it is
/// sent through the target's symmetry — the partial flip a functional map can converge to —
/// and the repair brings the map back to the identity.
#[test]
fn the_repair_undoes_a_flipped_leg() {
    let (meshes, sym) = bodies();
    let (source, target) = (Side::new(meshes[1].clone()), Side::new(meshes[2].clone()));
    let n = source.mesh.vertex_count();
    let identity: Vec<usize> = (0..n).collect();
    // The leg: the lowest fifth of the body on one side of the midline (x > 0 in pose 0).
    let rest = meshes[0].positions();
    let mut heights: Vec<f64> = rest.iter().map(|p| p[1]).collect();
    heights.sort_by(f64::total_cmp);
    let low = heights[n / 5];
    let leg: Vec<bool> = rest.iter().map(|p| p[1] < low && p[0] > 0.02).collect();
    let flipped: Vec<usize> = (0..n).map(|v| if leg[v] { sym[v] } else { v }).collect();
    let share = leg.iter().filter(|&&l| l).count() as f64 / n as f64;
    assert!(share > 0.05, "the leg is only {share:.3} of the body");
    let before = error(&target.mesh, &flipped, &identity);
    let (bs, bt) = (source.basis(), target.basis());
    let zoomout = ZoomOutOptions::default();
    let fmap = FunctionalMap::from_pointwise(&flipped, &bt, &bs, 100, 100).unwrap();
    let samples = (
        asmw_match::farthest_points(source.mesh.positions(), 800),
        asmw_match::farthest_points(target.mesh.positions(), 800),
    );
    let repaired = repair_flips(
        &source.shape(),
        &target.shape(),
        (flipped.clone(), fmap),
        || Ok(sym.clone()),
        &zoomout,
        Some(Subsample {
            from: &samples.1,
            to: &samples.0,
        }),
        &FlipOptions::default(),
    )
    .unwrap();
    let after = error(&target.mesh, &repaired.map, &identity);
    eprintln!(
        "flipped leg ({share:.3} of the body): error {before:.4} -> {after:.4}, {} of {} repairs kept",
        repaired.kept, repaired.tried
    );
    assert!(repaired.kept >= 1);
    assert!(
        after < 0.02 && after < before / 4.0,
        "{before:.4} -> {after:.4}"
    );
    // The true map has nothing to repair, and the symmetry is not even asked for.
    let fmap = FunctionalMap::from_pointwise(&identity, &bt, &bs, 100, 100).unwrap();
    let kept = repair_flips(
        &source.shape(),
        &target.shape(),
        (identity.clone(), fmap),
        || Err(asmw_match::MatchError::Invalid("not needed".into())),
        &zoomout,
        None,
        &FlipOptions::default(),
    )
    .unwrap();
    assert_eq!((kept.kept, kept.tried), (0, 0));
    assert_eq!(kept.map, identity);
    // A symmetry of the wrong size is refused when it is needed.
    let fmap = FunctionalMap::from_pointwise(&flipped, &bt, &bs, 100, 100).unwrap();
    let err = repair_flips(
        &source.shape(),
        &target.shape(),
        (flipped.clone(), fmap),
        || Ok(vec![0; 3]),
        &zoomout,
        None,
        &FlipOptions::default(),
    )
    .unwrap_err();
    assert!(err.to_string().contains("symmetry of 3 vertices"), "{err}");
}

#[test]
fn the_oriented_pipeline_keeps_a_good_map_and_needs_the_mirror_permutation() {
    let (meshes, _) = bodies();
    let (source, target) = (Side::new(meshes[2].clone()), Side::new(meshes[0].clone()));
    let identity: Vec<usize> = (0..source.mesh.vertex_count()).collect();
    let opts = PipelineOptions {
        refinement: Refinement::Oriented,
        samples: Some(800),
        ..Default::default()
    };
    let m = dense_map(&source.shape(), &target.shape(), &opts).unwrap();
    let e = error(&target.mesh, &m.map, &identity);
    let plain = PipelineOptions {
        refinement: Refinement::FmapZoomOut,
        ..opts
    };
    let m0 = dense_map(&source.shape(), &target.shape(), &plain).unwrap();
    let e0 = error(&target.mesh, &m0.map, &identity);
    let names: Vec<&str> = m.stages.iter().map(|s| s.0).collect();
    eprintln!("oriented: error {e:.4} (fmap-zoomout {e0:.4}), stages {names:?}");
    // A map with nothing flipped is left as good as it was.
    assert!(
        e < 0.01 && e <= e0 + 1e-3,
        "error {e:.4}, fmap-zoomout {e0:.4}"
    );
    assert!(names.contains(&"flip repair") && names.contains(&"tear repair"));
    // `best` repairs its kept candidate where the target has a mirror permutation.
    let best = PipelineOptions {
        refinement: Refinement::Best,
        ..opts
    };
    let m = dense_map(&source.shape(), &target.shape(), &best).unwrap();
    assert!(m.stages.iter().any(|s| s.0 == "flip repair"));
    assert!(error(&target.mesh, &m.map, &identity) < 0.01);
    let no_mirror = MapShape {
        mirror: None,
        ..target.shape()
    };
    let m = dense_map(&source.shape(), &no_mirror, &best).unwrap();
    assert!(m.stages.iter().all(|s| s.0 != "flip repair"));
    let err = dense_map(&source.shape(), &no_mirror, &opts)
        .unwrap_err()
        .to_string();
    assert!(err.contains("mirror permutation"), "{err}");
    // No smoothing, a symmetry ZoomOut up to size 0, or in steps of 0: each refused.
    let d = FlipOptions::default();
    for flips in [
        FlipOptions { smoothing: 0, ..d },
        FlipOptions {
            symmetry_k_final: Some(0),
            ..d
        },
        FlipOptions {
            symmetry_step: Some(0),
            ..d
        },
    ] {
        let bad = PipelineOptions { flips, ..opts };
        assert!(bad.check().is_err(), "{flips:?}");
    }
    for factor in [0.0, -1.0, f64::NAN] {
        let bad = PipelineOptions {
            tears: TearOptions {
                factor,
                ..TearOptions::default()
            },
            ..opts
        };
        let err = bad.check().unwrap_err().to_string();
        assert!(err.contains("tear repair's factor"), "{err}");
        let off = PipelineOptions {
            tears: TearOptions {
                rounds: 0,
                ..bad.tears
            },
            ..opts
        };
        assert!(off.check().is_ok());
    }
}

#[test]
fn both_ways_keeps_the_direction_that_explains_itself_better() {
    let (meshes, _) = bodies();
    let (source, target) = (Side::new(meshes[2].clone()), Side::new(meshes[0].clone()));
    let identity: Vec<usize> = (0..source.mesh.vertex_count()).collect();
    // Both directions on every pair (no map trusted alone: see tests/trust.rs).
    let opts = PipelineOptions {
        refinement: Refinement::BothWays,
        samples: Some(800),
        trust: 0.0,
        ..Default::default()
    };
    let m = dense_map(&source.shape(), &target.shape(), &opts).unwrap();
    let names: Vec<&str> = m.candidates.iter().map(|c| c.name).collect();
    let stages: Vec<&str> = m.stages.iter().map(|s| s.0).collect();
    eprintln!(
        "both-ways: candidates {:?}, stages {stages:?}",
        m.candidates
            .iter()
            .map(|c| (c.name, c.score, error(&target.mesh, &c.map, &identity)))
            .collect::<Vec<_>>()
    );
    let mut sorted = names.clone();
    sorted.sort();
    assert_eq!(sorted, ["oriented", "reverse-oriented"]);
    // The kept candidate comes first, has the lower score, and is the map returned.
    assert!(m.candidates[0].score <= m.candidates[1].score);
    assert_eq!(m.map, m.candidates[0].map);
    // The forward candidate is what `oriented` makes.
    let oriented = PipelineOptions {
        refinement: Refinement::Oriented,
        ..opts
    };
    let o = dense_map(&source.shape(), &target.shape(), &oriented).unwrap();
    let forward = m.candidates.iter().find(|c| c.name == "oriented").unwrap();
    assert_eq!(forward.map, o.map);
    // The reverse one, made target → source and transposed, is a map source → target as good.
    for c in &m.candidates {
        let e = error(&target.mesh, &c.map, &identity);
        assert!(e < 0.01, "{}: error {e:.4}", c.name);
    }
    assert!(stages.contains(&"reverse flip repair"), "{stages:?}");
    // Both shapes' mirror permutations are needed, and asked for before any work.
    let no_mirror = MapShape {
        mirror: None,
        ..source.shape()
    };
    let err = dense_map(&no_mirror, &target.shape(), &opts)
        .unwrap_err()
        .to_string();
    assert!(err.contains("both shapes' mirror permutations"), "{err}");
}

#[test]
fn the_flipped_share_is_zero_for_the_identity_and_about_one_for_the_symmetry() {
    let (meshes, sym) = bodies();
    let side = Side::new(meshes[1].clone());
    let b = side.basis();
    let identity: Vec<usize> = (0..side.mesh.vertex_count()).collect();
    let kept = flipped_share(&side.mesh, &side.mesh, &b, &identity, 20).unwrap();
    assert_eq!(kept, 0.0);
    let reversed = flipped_share(&side.mesh, &side.mesh, &b, &sym, 20).unwrap();
    assert!(reversed > 0.9, "the symmetry reverses only {reversed:.3}");
    // Onto the mirror image the same maps swap roles.
    let mirror = side.mesh.mirror_image().unwrap();
    let onto = flipped_share(&side.mesh, &mirror, &b, &identity, 20).unwrap();
    assert_eq!(onto, 1.0);
}

/// The same map onto a body and onto its mirror image, with the same basis and the same
/// descriptors on both: coupling, descriptor term and stretch are equal (the mirror image has
/// the body's edge lengths and area), and the orientation signal is exactly negated (a
/// reflection of positions with the faces rewound). So the two scores differ by the orientation
/// factor alone, `(1 + P s) / (1 + P (1 − s))` with s the flipped share onto the body.
#[test]
fn the_map_score_differs_between_a_body_and_its_mirror_image_by_the_orientation_factor_alone() {
    let (meshes, sym) = bodies();
    let side = Side::new(meshes[1].clone());
    let mirror = side.mesh.mirror_image().unwrap();
    let onto_mirror = MapShape {
        mesh: &mirror,
        ..side.shape()
    };
    let b = side.basis();
    // A map with flipped and kept parts: the symmetry on the upper body, the identity below.
    let p = side.mesh.positions();
    let mid = p.iter().map(|q| q[1]).sum::<f64>() / p.len() as f64;
    let map: Vec<usize> = (0..side.mesh.vertex_count())
        .map(|v| if p[v][1] > mid { sym[v] } else { v })
        .collect();
    let s = flipped_share(&side.mesh, &side.mesh, &b, &map, 20).unwrap();
    let s_mirror = flipped_share(&side.mesh, &mirror, &b, &map, 20).unwrap();
    assert!((s + s_mirror - 1.0).abs() < 1e-12, "{s} + {s_mirror}");
    assert!(s > 0.05 && s < 0.95, "the test map is flipped on {s:.3}");
    let score = map_score(&side.shape(), &side.shape(), &map, 50).unwrap();
    let score_mirror = map_score(&side.shape(), &onto_mirror, &map, 50).unwrap();
    let factor = (1.0 + ORIENTATION_PENALTY * s) / (1.0 + ORIENTATION_PENALTY * s_mirror);
    assert!(
        (score / score_mirror / factor - 1.0).abs() < 1e-9,
        "scores {score} and {score_mirror}, factor {factor}"
    );
    // And the mirrored symmetry, a map that keeps orientation onto the mirror image, scores
    // below the identity onto it, which reverses it everywhere.
    let identity: Vec<usize> = (0..side.mesh.vertex_count()).collect();
    let mirrored = mirrored_descriptors(side.descriptors.as_ref(), &side.mirror).unwrap();
    let own = MapShape {
        mesh: &mirror,
        descriptors: mirrored.as_ref(),
        ..side.shape()
    };
    let direct = map_score(&side.shape(), &own, &sym, 50).unwrap();
    let reflected = map_score(&side.shape(), &own, &identity, 50).unwrap();
    assert!(direct < reflected, "{direct} against {reflected}");
}

/// The symmetry maps' schedule: the pipeline's, up to the flip options' size, never above the
/// pipeline's k_final, with k_init lowered where the size is below it.
#[test]
fn the_symmetry_zoomout_is_capped_by_both_sizes() {
    let zoomout = ZoomOutOptions::default();
    let flips = FlipOptions::default();
    // The default is the pipeline's own schedule, whatever its size, in steps of 10.
    let tens = |z: ZoomOutOptions| ZoomOutOptions {
        step: asmw_match::flips::SYMMETRY_STEP,
        ..z
    };
    assert_eq!(asmw_match::flips::SYMMETRY_STEP, 10);
    assert_eq!(flips.symmetry_zoomout(&zoomout), tens(zoomout));
    assert_eq!(
        flips.symmetry_zoomout(&zoomout).schedule(),
        vec![30, 40, 50, 60, 70, 80, 90, 100]
    );
    let big = ZoomOutOptions {
        k_final: 150,
        ..zoomout
    };
    assert_eq!(flips.symmetry_zoomout(&big), tens(big));
    // Without a step of its own, the pipeline's schedule exactly.
    let own = FlipOptions {
        symmetry_step: None,
        ..flips
    };
    assert_eq!(own.symmetry_zoomout(&zoomout), zoomout);
    assert_eq!(own.symmetry_zoomout(&big), big);
    let half = FlipOptions {
        symmetry_k_final: Some(50),
        ..flips
    };
    let s = half.symmetry_zoomout(&zoomout);
    assert_eq!((s.k_init, s.step, s.k_final), (20, 10, 50));
    assert_eq!(s.recovery, zoomout.recovery);
    let small = ZoomOutOptions {
        k_final: 30,
        ..zoomout
    };
    assert_eq!(half.symmetry_zoomout(&small).k_final, 30);
    let tiny = FlipOptions {
        symmetry_k_final: Some(10),
        ..flips
    };
    let t = tiny.symmetry_zoomout(&zoomout);
    assert_eq!((t.k_init, t.k_final), (10, 10));
    t.check_schedule().unwrap();
}
