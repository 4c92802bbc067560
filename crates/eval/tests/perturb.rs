//! Perturbed copies: valid meshes, exact correspondences, the strengths they claim.

use asmw_eval::perturb::{perturb, Perturbation};
use asmw_mesh::TriMesh;

fn body() -> TriMesh {
    use asmw_eval::synthetic::{SyntheticCollection, SyntheticOptions};
    SyntheticCollection::generate(&SyntheticOptions {
        subjects: 1,
        poses: 2,
        levels: 2,
        ..Default::default()
    })
    .unwrap()
    .shapes
    .remove(1)
    .mesh
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt()
}

#[test]
fn holes_remove_vertices_and_keep_the_others_exactly() {
    let m = body();
    let p = perturb(&m, Perturbation::Holes(4), 3).unwrap();
    let removed = p.map.iter().filter(|x| x.is_none()).count();
    assert!(removed > 10 && removed < m.vertex_count() / 5, "{removed}");
    assert!(p.mesh.topology().boundary_loops >= 1);
    for (v, u) in p.map.iter().enumerate() {
        if let Some(u) = *u {
            assert_eq!(p.mesh.positions()[u], m.positions()[v]);
        }
    }
    // Injective.
    let mut seen: Vec<usize> = p.map.iter().flatten().copied().collect();
    seen.sort_unstable();
    seen.dedup();
    assert_eq!(seen.len(), m.vertex_count() - removed);
}

#[test]
fn noise_spikes_and_scalings_move_vertices_as_claimed() {
    let m = body();
    let h = m.mean_edge_length();
    let n = m.vertex_count();
    let noisy = perturb(&m, Perturbation::Noise(0.2), 1).unwrap();
    let rms = (m
        .positions()
        .iter()
        .zip(noisy.mesh.positions())
        .map(|(a, b)| dist(*a, *b).powi(2))
        .sum::<f64>()
        / n as f64)
        .sqrt();
    // Three coordinates of σ = 0.2 h each.
    assert!(
        (rms / (0.2 * h * 3f64.sqrt()) - 1.0).abs() < 0.05,
        "{}",
        rms / h
    );
    assert!(noisy.map.iter().enumerate().all(|(v, u)| *u == Some(v)));

    let spiky = perturb(&m, Perturbation::Spikes(0.02), 1).unwrap();
    let moved: Vec<f64> = m
        .positions()
        .iter()
        .zip(spiky.mesh.positions())
        .map(|(a, b)| dist(*a, *b))
        .filter(|&d| d > 0.0)
        .collect();
    assert!(moved.len() as f64 > 0.015 * n as f64 && moved.len() as f64 <= 0.02 * n as f64 + 1.0);
    assert!(moved.iter().all(|d| (d / (3.0 * h) - 1.0).abs() < 1e-9));

    let big = perturb(&m, Perturbation::GlobalScale(3.0), 1).unwrap();
    for (a, b) in m.positions().iter().zip(big.mesh.positions()) {
        assert!(dist(a.map(|x| 3.0 * x), *b) < 1e-12);
    }
    assert!(perturb(&m, Perturbation::GlobalScale(-1.0), 1).is_err());

    let local = perturb(&m, Perturbation::LocalScale(1.5), 2).unwrap();
    let changed = m
        .positions()
        .iter()
        .zip(local.mesh.positions())
        .filter(|(a, b)| a != b)
        .count();
    assert!(changed > 20 && changed < n * 6 / 10, "{changed}");
    assert!(local.mesh.total_area() > m.total_area());
}
