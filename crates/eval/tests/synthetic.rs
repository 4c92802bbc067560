//! The embedded CAESAR-style collection: connectivity, symmetry, isometry, determinism, layout.

use asmw_eval::synthetic::{SyntheticCollection, SyntheticOptions};
use asmw_mesh::TriMesh;

fn collection(subjects: usize, poses: usize) -> SyntheticCollection {
    SyntheticCollection::generate(&SyntheticOptions {
        subjects,
        poses,
        ..Default::default()
    })
    .unwrap()
}

fn edge_lengths(m: &TriMesh) -> Vec<f64> {
    let p = m.positions();
    m.topology()
        .edges
        .iter()
        .map(|e| {
            let (a, b) = (p[e[0] as usize], p[e[1] as usize]);
            (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt()
        })
        .collect()
}

/// Mean relative change of edge lengths between two meshes of one connectivity.
fn distortion(a: &TriMesh, b: &TriMesh) -> f64 {
    let (la, lb) = (edge_lengths(a), edge_lengths(b));
    la.iter()
        .zip(&lb)
        .map(|(x, y)| (x - y).abs() / x)
        .sum::<f64>()
        / la.len() as f64
}

#[test]
fn default_collection_is_caesar_sized_closed_and_of_one_connectivity() {
    let c = SyntheticCollection::generate(&SyntheticOptions::default()).unwrap();
    assert!(c.shapes.len() >= 20, "{} shapes", c.shapes.len());
    assert_eq!(c.pairs.len(), c.shapes.len() * (c.shapes.len() - 1) / 2);
    let first = &c.shapes[0].mesh;
    assert!(
        (5500..=7000).contains(&first.vertex_count()),
        "{}",
        first.vertex_count()
    );
    for s in &c.shapes {
        let m = &s.mesh;
        assert_eq!(m.triangles(), first.triangles(), "{}", s.name);
        assert_eq!(m.euler_characteristic(), 2, "{}", s.name);
        assert_eq!(m.topology().component_closed, vec![true], "{}", s.name);
        // No degenerate triangles: the smallest angle stays above 5°.
        let min = m
            .corner_angles()
            .iter()
            .flatten()
            .fold(f64::INFINITY, |a, &b| a.min(b));
        assert!(min.to_degrees() > 5.0, "{}: {}°", s.name, min.to_degrees());
        // Human-sized: 1.5–2.1 m tall, 1.2–2.2 m² of skin.
        let bb = m.bounding_box();
        let (lo, hi) = (bb.min, bb.max);
        assert!(
            (1.5..2.1).contains(&(hi[1] - lo[1])),
            "{}: height {}",
            s.name,
            hi[1] - lo[1]
        );
        assert!((1.2..2.2).contains(&m.total_area()), "{}", s.name);
    }
}

#[test]
fn symmetry_is_an_involution_and_the_standard_pose_is_exactly_mirror_symmetric() {
    let c = collection(3, 2);
    let s = &c.symmetry;
    assert!(s.iter().enumerate().all(|(v, &m)| s[m] == v));
    // Mostly off the mirror plane: only the plane's own vertices are fixed points.
    let fixed = s.iter().enumerate().filter(|(v, &m)| *v == m).count();
    assert!(fixed > 0 && fixed < s.len() / 10, "{fixed} fixed points");
    let tris = c.shapes[0].mesh.triangles();
    let mut set: Vec<[u32; 3]> = tris.iter().map(|t| sorted(*t)).collect();
    set.sort();
    let mut mirrored: Vec<[u32; 3]> = tris
        .iter()
        .map(|t| sorted(t.map(|v| s[v as usize] as u32)))
        .collect();
    mirrored.sort();
    assert_eq!(set, mirrored, "the triangulation is mirror-symmetric");
    for shape in &c.shapes {
        let p = shape.mesh.positions();
        let worst = (0..p.len())
            .map(|v| {
                let q = p[s[v]];
                (q[0] + p[v][0]).abs() + (q[1] - p[v][1]).abs() + (q[2] - p[v][2]).abs()
            })
            .fold(0.0f64, f64::max);
        if shape.pose == 0 {
            assert!(worst < 1e-9, "{}: {worst}", shape.name);
        } else {
            // Random poses differ left to right (by decimetres, not rounding).
            assert!(worst > 0.05, "{}: {worst}", shape.name);
        }
    }
}

fn sorted(mut t: [u32; 3]) -> [u32; 3] {
    t.sort_unstable();
    t
}

#[test]
fn poses_are_near_isometric_and_subjects_are_not() {
    let c = collection(3, 3);
    let shape = |s: usize, p: usize| &c.shapes[s * 3 + p].mesh;
    let mut worst_pose = 0.0f64;
    for s in 0..3 {
        for p in 1..3 {
            let d = distortion(shape(s, 0), shape(s, p));
            println!("subject {s} pose {p}: {d:.4}");
            worst_pose = worst_pose.max(d);
        }
    }
    assert!(worst_pose < 0.03, "{worst_pose}");
    for s in 1..3 {
        let d = distortion(shape(0, 0), shape(s, 0));
        println!("subject {s}: {d:.4}");
        assert!(
            d > 1.5 * worst_pose,
            "subject {s}: {d} vs poses {worst_pose}"
        );
    }
}

#[test]
fn a_seed_gives_one_collection_and_noise_moves_vertices() {
    let opts = SyntheticOptions {
        subjects: 2,
        poses: 2,
        levels: 2,
        ..Default::default()
    };
    let a = SyntheticCollection::generate(&opts).unwrap();
    let b = SyntheticCollection::generate(&opts).unwrap();
    for (x, y) in a.shapes.iter().zip(&b.shapes) {
        assert_eq!(x.mesh.positions(), y.mesh.positions());
    }
    assert_eq!(a.pairs, b.pairs);
    let other = SyntheticCollection::generate(&SyntheticOptions {
        seed: 7,
        ..opts.clone()
    })
    .unwrap();
    assert_ne!(
        a.shapes[3].mesh.positions(),
        other.shapes[3].mesh.positions()
    );
    let noisy = SyntheticCollection::generate(&SyntheticOptions {
        noise: 0.1,
        ..opts.clone()
    })
    .unwrap();
    let h = a.shapes[1].mesh.mean_edge_length();
    let moved: Vec<f64> = a.shapes[1]
        .mesh
        .positions()
        .iter()
        .zip(noisy.shapes[1].mesh.positions())
        .map(|(p, q)| (0..3).map(|k| (p[k] - q[k]).powi(2)).sum::<f64>().sqrt())
        .collect();
    let rms = (moved.iter().map(|d| d * d).sum::<f64>() / moved.len() as f64).sqrt();
    assert!(
        (rms / h - 0.1).abs() < 0.02,
        "noise rms {} edge lengths",
        rms / h
    );
    assert!(SyntheticCollection::generate(&SyntheticOptions {
        subjects: 0,
        ..opts
    })
    .is_err());
}

#[test]
fn bcicp_layout_round_trips_through_collection() {
    let c = SyntheticCollection::generate(&SyntheticOptions {
        subjects: 2,
        poses: 2,
        levels: 1,
        ..Default::default()
    })
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let col = c.write_bcicp(dir.path()).unwrap();
    assert_eq!(col.pairs, c.pairs);
    let name = &c.shapes[2].name;
    let n = c.shapes[2].mesh.vertex_count();
    assert_eq!(col.landmarks(name).unwrap(), (0..n).collect::<Vec<_>>());
    assert_eq!(col.symmetric_landmarks(name).unwrap().unwrap(), c.symmetry);
    let loaded =
        asmw_mesh::io::read_mesh(col.mesh_path(name), &asmw_mesh::RepairOptions::default())
            .unwrap();
    assert_eq!(loaded.mesh.triangles(), c.shapes[2].mesh.triangles());
    assert!(
        loaded.report.repairs.is_empty(),
        "{:?}",
        loaded.report.repairs
    );
    // A landmark subset: the same vertices on every shape, mirrored in .sym.vts.
    let sub = SyntheticCollection::generate(&SyntheticOptions {
        landmarks: Some(50),
        ..c.options.clone()
    })
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let col = sub.write_bcicp(dir.path()).unwrap();
    let marks = col.landmarks(name).unwrap();
    assert_eq!(marks.len(), 50);
    assert!(marks.windows(2).all(|w| w[0] < w[1]) && marks[49] < n);
    assert_eq!(marks, col.landmarks(&c.shapes[0].name).unwrap());
    let sym = col.symmetric_landmarks(name).unwrap().unwrap();
    assert!(marks.iter().zip(&sym).all(|(&m, &s)| c.symmetry[m] == s));
}

#[test]
fn same_connectivity_folder_is_a_collection_with_identity_truth() {
    let c = SyntheticCollection::generate(&SyntheticOptions {
        subjects: 1,
        poses: 3,
        levels: 1,
        ..Default::default()
    })
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    for s in &c.shapes {
        asmw_mesh::io::write_mesh(dir.path().join(format!("{}.ply", s.name)), &s.mesh, None)
            .unwrap();
    }
    let col = asmw_eval::Collection::open(dir.path()).unwrap();
    assert_eq!(col.pairs.len(), 3);
    assert_eq!(col.pairs[0].source, "s00_p00");
    assert!(col.mesh_path("s00_p01").ends_with("s00_p01.ply"));
    let n = c.symmetry.len();
    assert_eq!(
        col.landmarks("s00_p02").unwrap(),
        (0..n).collect::<Vec<_>>()
    );
    assert_eq!(col.symmetric_landmarks("s00_p02").unwrap(), None);
    let sym: String = c.symmetry.iter().map(|s| format!("{}\n", s + 1)).collect();
    std::fs::write(dir.path().join("symmetry.vts"), sym).unwrap();
    assert_eq!(
        col.symmetric_landmarks("s00_p02").unwrap().unwrap(),
        c.symmetry
    );
    std::fs::write(dir.path().join("symmetry.vts"), "1\n2\n").unwrap();
    assert!(col.symmetric_landmarks("s00_p02").is_err());
    let lonely = tempfile::tempdir().unwrap();
    assert!(asmw_eval::Collection::open(lonely.path()).is_err());
}
