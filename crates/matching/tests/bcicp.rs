//! BCICP ([`asmw_match::bcicp`]) on the synthetic bodies: the identity stays the identity, a
//! scrambled map between two poses is repaired, and bad input is refused.

mod common;
use common::{bodies, error, Side};

use asmw_match::{bcicp, BcicpOptions, BcicpShape, MapShape, PipelineOptions, Refinement};
use asmw_mesh::TriMesh;

fn shape(side: &Side) -> BcicpShape<'_> {
    BcicpShape {
        mesh: &side.mesh,
        basis: side.basis(),
    }
}

/// Fewer iterations than the default keep the tests quick; the repairs run in every one.
fn quick() -> BcicpOptions {
    BcicpOptions {
        iterations: 3,
        ..Default::default()
    }
}

#[test]
fn the_identity_of_a_body_onto_itself_stays_the_identity() {
    let (meshes, _) = bodies();
    let side = Side::new(meshes[1].clone());
    let identity: Vec<usize> = (0..side.mesh.vertex_count()).collect();
    let s = shape(&side);
    let (t12, t21) = bcicp(&s, &s, &identity, &identity, &quick()).unwrap();
    assert_eq!(t12, identity);
    assert_eq!(t21, identity);
}

/// The identity between poses 1 and 2 (which share their numbering) with every vertex in a
/// band round the body sent to a vertex up to `rings` edges away, chosen by a fixed hash,
/// and the band's lower half of the legs sent to the other leg.
fn scrambled(mesh: &TriMesh, rings: usize, seed: u64) -> Vec<usize> {
    let (start, adj) = mesh.vertex_adjacency();
    let mut state = seed;
    let mut next = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 33) as usize
    };
    (0..mesh.vertex_count())
        .map(|v| {
            let mut w = v;
            if next() % 3 == 0 {
                for _ in 0..rings {
                    let deg = start[w + 1] - start[w];
                    w = adj[start[w] + next() % deg] as usize;
                }
            }
            w
        })
        .collect()
}

#[test]
fn a_scrambled_map_between_two_poses_is_repaired_both_ways() {
    let (meshes, _) = bodies();
    let (a, b) = (Side::new(meshes[1].clone()), Side::new(meshes[2].clone()));
    let identity: Vec<usize> = (0..a.mesh.vertex_count()).collect();
    let t12 = scrambled(&b.mesh, 4, 1);
    let t21 = scrambled(&a.mesh, 4, 2);
    let before = (
        error(&b.mesh, &t12, &identity),
        error(&a.mesh, &t21, &identity),
    );
    let (n12, n21) = bcicp(&shape(&a), &shape(&b), &t12, &t21, &quick()).unwrap();
    let after = (
        error(&b.mesh, &n12, &identity),
        error(&a.mesh, &n21, &identity),
    );
    eprintln!("before {before:?}, after {after:?}");
    assert!(after.0 < 0.5 * before.0 && after.1 < 0.5 * before.1);
    assert!(after.0 < 0.01 && after.1 < 0.01, "{after:?}");
}

#[test]
fn bad_maps_and_small_bases_are_refused() {
    let (meshes, _) = bodies();
    let side = Side::new(meshes[1].clone());
    let s = shape(&side);
    let n = side.mesh.vertex_count();
    let identity: Vec<usize> = (0..n).collect();
    let mut outside = identity.clone();
    outside[7] = n;
    let e = bcicp(&s, &s, &outside, &identity, &quick()).unwrap_err();
    assert!(e.to_string().contains(&n.to_string()), "{e}");
    let e = bcicp(&s, &s, &identity[1..], &identity, &quick()).unwrap_err();
    assert!(e.to_string().contains("dimension"), "{e}");
    let too_many = BcicpOptions { k: 101, ..quick() };
    let e = bcicp(&s, &s, &identity, &identity, &too_many).unwrap_err();
    assert!(e.to_string().contains("101"), "{e}");
}

#[test]
fn the_bcicp_pipeline_refuses_large_meshes_before_any_work() {
    let big = asmw_mesh::primitives::uv_sphere(160, 130, 1.0).unwrap();
    assert!(big.vertex_count() > asmw_match::pipeline::BCICP_MAX_VERTICES);
    let desc = faer::Mat::<f64>::zeros(big.vertex_count(), 1);
    let s = MapShape {
        mesh: &big,
        basis: None,
        descriptors: desc.as_ref(),
        mirror: None,
        symmetry: None,
    };
    let opts = PipelineOptions {
        refinement: Refinement::Bcicp,
        ..Default::default()
    };
    let e = asmw_match::dense_map(&s, &s, &opts).unwrap_err();
    assert!(e.to_string().contains("both-ways"), "{e}");
}

#[test]
fn the_bcicp_pipeline_keeps_a_solved_near_isometric_map_and_otherwise_the_lower_score() {
    let (meshes, _) = bodies();
    let (a, b) = (Side::new(meshes[1].clone()), Side::new(meshes[2].clone()));
    let opts = PipelineOptions {
        refinement: Refinement::Bcicp,
        bcicp: quick(),
        ..Default::default()
    };
    let identity: Vec<usize> = (0..a.mesh.vertex_count()).collect();
    let own = asmw_match::dense_map(&a.shape(), &a.shape(), &opts).unwrap();
    assert_eq!(own.map, identity);
    let m = asmw_match::dense_map(&a.shape(), &b.shape(), &opts).unwrap();
    let names: Vec<&str> = m.candidates.iter().map(|c| c.name).collect();
    assert_eq!(names, ["both-ways"]);
    let e = error(&b.mesh, &m.map, &identity);
    assert!(e < 0.02, "{e}");
    // Every map in doubt, and `both-ways`' maps not polished: BCICP from the two starts, the
    // lower score kept. On this symmetric body these starts carry no sense of left and right,
    // so the error is only reported.
    let doubting = PipelineOptions {
        doubt: f64::NEG_INFINITY,
        bcicp_polish_below: 0.0,
        ..opts
    };
    let m = asmw_match::dense_map(&a.shape(), &b.shape(), &doubting).unwrap();
    let mut names: Vec<&str> = m.candidates.iter().map(|c| c.name).collect();
    names.sort_unstable();
    assert_eq!(names, ["bcicp-from-fmap", "bcicp-from-nearest"]);
    for c in &m.candidates {
        let e = error(&b.mesh, &c.map, &identity);
        eprintln!("{} score {:.4} error {e:.4}", c.name, c.score);
    }
    check_lowest_kept(&m);
    // With the polish (the default threshold: `both-ways`' map scores far below it here), a
    // third start, `both-ways`' two maps, which BCICP refines in their own, right, basin.
    let polishing = PipelineOptions {
        bcicp_polish_below: PipelineOptions::default().bcicp_polish_below,
        ..doubting
    };
    let m = asmw_match::dense_map(&a.shape(), &b.shape(), &polishing).unwrap();
    let mut names: Vec<&str> = m.candidates.iter().map(|c| c.name).collect();
    names.sort_unstable();
    assert_eq!(
        names,
        [
            "bcicp-from-both-ways",
            "bcicp-from-fmap",
            "bcicp-from-nearest"
        ]
    );
    let polished = m
        .candidates
        .iter()
        .find(|c| c.name == "bcicp-from-both-ways")
        .unwrap();
    let e = error(&b.mesh, &polished.map, &identity);
    eprintln!(
        "bcicp-from-both-ways score {:.4} error {e:.4}",
        polished.score
    );
    assert!(e < 0.03, "BCICP from both-ways' maps: {e}");
    check_lowest_kept(&m);
}

/// The kept map is the candidate of the lowest score, and listed first.
fn check_lowest_kept(m: &asmw_match::DenseMap) {
    let lowest = m
        .candidates
        .iter()
        .map(|c| c.score)
        .fold(f64::INFINITY, f64::min);
    assert_eq!(m.candidates[0].score, lowest);
    assert_eq!(m.candidates[0].map, m.map);
}

#[test]
fn a_negative_or_nan_polish_threshold_is_refused() {
    let with = |t: f64| PipelineOptions {
        refinement: Refinement::Bcicp,
        bcicp_polish_below: t,
        ..Default::default()
    };
    for bad in [-1.0, f64::NAN] {
        let e = with(bad).check().unwrap_err().to_string();
        assert!(e.contains("polish"), "{e}");
    }
    for good in [0.0, 1.1, f64::INFINITY] {
        with(good).check().unwrap();
    }
}
