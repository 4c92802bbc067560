//! Heat-method geodesics against analytic distances; dataset layout.
#![allow(clippy::needless_range_loop)]

use asmw_eval::{Collection, HeatGeodesics};
use asmw_mesh::{primitives, TriMesh};

/// Mean and max relative error of distances from `source` for vertices farther than `min_dist`.
fn errors(
    mesh: &TriMesh,
    source: usize,
    truth: impl Fn([f64; 3]) -> f64,
    min_dist: f64,
    keep: impl Fn([f64; 3]) -> bool,
) -> (f64, f64) {
    let g = HeatGeodesics::new(mesh, 1.0).unwrap();
    let d = &g.distances(&[source]).unwrap()[0];
    let (mut sum, mut max, mut n) = (0.0, 0.0f64, 0);
    for (v, &p) in mesh.positions().iter().enumerate() {
        let t = truth(p);
        if t > min_dist && keep(p) {
            let e = (d[v] - t).abs() / t;
            sum += e;
            max = max.max(e);
            n += 1;
        }
    }
    (sum / n as f64, max)
}

#[test]
fn plane_geodesics_are_euclidean() {
    let mesh = primitives::grid(100, 100, 1.0, 1.0).unwrap();
    let s = 50 * 101 + 50;
    let c = mesh.positions()[s];
    let (mean, max) = errors(
        &mesh,
        s,
        |p| ((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2)).sqrt(),
        0.05,
        |p| p[0] > 0.05 && p[0] < 0.95 && p[1] > 0.05 && p[1] < 0.95,
    );
    eprintln!("plane: mean {mean:.4} max {max:.4}");
    assert!(mean < 0.02, "mean relative error {mean}");
    // The worst vertex too (measured 2026-12-17: plane 0.055, sphere 0.063, cylinder 0.084).
    assert!(max < 0.08, "max relative error {max}");
}

#[test]
fn sphere_geodesics_are_great_circles() {
    let mesh = primitives::icosphere(5, 1.0).unwrap();
    assert!(mesh.vertex_count() >= 10_000);
    let c = mesh.positions()[0];
    let (mean, max) = errors(
        &mesh,
        0,
        |p| {
            (p[0] * c[0] + p[1] * c[1] + p[2] * c[2])
                .clamp(-1.0, 1.0)
                .acos()
        },
        0.1,
        |p| {
            // Away from the antipode, where the distance is not smooth.
            (p[0] * c[0] + p[1] * c[1] + p[2] * c[2]) > -0.95
        },
    );
    eprintln!("sphere: mean {mean:.4} max {max:.4}");
    assert!(mean < 0.02, "mean relative error {mean}");
    // The worst vertex too (measured 2026-12-17: plane 0.055, sphere 0.063, cylinder 0.084).
    assert!(max < 0.09, "max relative error {max}");
}

#[test]
fn cylinder_geodesics_unroll() {
    let (r, h) = (1.0, 4.0);
    let mesh = primitives::cylinder(r, h, 160, 100).unwrap();
    assert!(mesh.vertex_count() >= 10_000);
    let s = 50 * 160; // middle row, angle 0
    let c = mesh.positions()[s];
    let (mean, max) = errors(
        &mesh,
        s,
        |p| {
            let dth = p[1].atan2(p[0]).abs();
            ((r * dth).powi(2) + (p[2] - c[2]).powi(2)).sqrt()
        },
        0.1,
        // Away from the ends and from the seam opposite the source (the cut locus).
        |p| p[2].abs() < 1.5 && p[1].atan2(p[0]).abs() < 2.8,
    );
    eprintln!("cylinder: mean {mean:.4} max {max:.4}");
    assert!(mean < 0.02, "mean relative error {mean}");
    // The worst vertex too (measured 2026-12-17: plane 0.055, sphere 0.063, cylinder 0.084).
    assert!(max < 0.12, "max relative error {max}");
}

/// ../shared/datasets/FAUST_r, if present.
fn faust_dir() -> Option<std::path::PathBuf> {
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/datasets/FAUST_r");
    dir.is_dir().then_some(dir)
}

#[test]
fn bcicp_layout_of_the_datasets() {
    let Some(dir) = faust_dir() else {
        eprintln!("skipped: no ../shared/datasets/FAUST_r");
        return;
    };
    let c = Collection::open(&dir).unwrap();
    assert_eq!(c.pairs.len(), 300);
    let p = &c.pairs[0];
    let a = c.landmarks(&p.source).unwrap();
    let b = c.landmarks(&p.target).unwrap();
    assert_eq!(a.len(), b.len());
    let sym = c.symmetric_landmarks(&p.target).unwrap().unwrap();
    assert_eq!(sym.len(), b.len());
    assert!(c.mesh_path(&p.source).is_file());
}

#[test]
fn peer_maps_are_read_from_the_archives() {
    let Some(dir) = faust_dir() else {
        eprintln!("skipped: no ../shared/datasets/FAUST_r");
        return;
    };
    let c = Collection::open(&dir).unwrap();
    assert_eq!(c.peer_methods(), vec!["WKSini_symm".to_string()]);
    let p = &c.pairs[0];
    let map = c
        .peer_map("WKSini_symm", &p.source, &p.target)
        .unwrap()
        .unwrap();
    let n_source = asmw_mesh::io::read_mesh(c.mesh_path(&p.source), &Default::default())
        .unwrap()
        .report
        .file_vertex_count;
    let n_target = asmw_mesh::io::read_mesh(c.mesh_path(&p.target), &Default::default())
        .unwrap()
        .report
        .file_vertex_count;
    assert_eq!(map.len(), n_source);
    assert!(map.iter().all(|v| v.is_some_and(|t| t < n_target)));
    assert!(c.peer_map("WKSini_symm", "nope", "none").unwrap().is_none());
}

#[test]
fn heat_geodesics_agree_with_an_independent_edge_path_bound() {
    use asmw_eval::geodesic::edge_distances;
    // Edge paths are never shorter than geodesics and, on decent triangles, not much longer:
    // the heat distances must sit at or below them, and not far below, on a sphere and a scan.
    let shapes: Vec<TriMesh> = {
        let mut v = vec![primitives::icosphere(4, 1.0).unwrap()];
        match faust_dir() {
            Some(dir) => v.push(
                asmw_mesh::io::read_mesh(dir.join("tr_reg_000.off"), &Default::default())
                    .unwrap()
                    .mesh,
            ),
            None => eprintln!("FAUST_r part skipped: no ../shared/datasets/FAUST_r"),
        }
        v
    };
    for mesh in &shapes {
        let g = HeatGeodesics::new(mesh, 1.0).unwrap();
        let h = mesh.mean_edge_length();
        for s in [0, mesh.vertex_count() / 2] {
            let heat = &g.distances(&[s]).unwrap()[0];
            let edge = &edge_distances(mesh, &[s]).unwrap()[0];
            let far: Vec<usize> = (0..heat.len()).filter(|&v| edge[v] > 10.0 * h).collect();
            let ratio: f64 = far.iter().map(|&v| heat[v] / edge[v]).sum::<f64>() / far.len() as f64;
            let above = far.iter().filter(|&&v| heat[v] > 1.02 * edge[v]).count();
            eprintln!(
                "{} vertices, source {s}: mean heat / edge path {ratio:.3}",
                heat.len()
            );
            assert!(
                (0.85..=1.0).contains(&ratio),
                "mean heat / edge path {ratio}"
            );
            assert!(
                above * 100 <= far.len(),
                "{above} of {} above the edge-path bound",
                far.len()
            );
        }
    }
}
