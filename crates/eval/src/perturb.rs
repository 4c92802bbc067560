//! Perturbed copies of a mesh with their correspondence to the original carried through, for
//! robustness studies (the paper's Fig. 4): vertex noise, sparse spikes, holes, local and
//! global scaling. Every copy is a valid mesh; `map[v]` is the copy's vertex of original vertex
//! `v` (`None` where a hole removed it).

use asmw_mesh::{RawMesh, RepairOptions, TriMesh};

use crate::error::EvalError;
use crate::synthetic::SplitMix;

/// A perturbation and its strength.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Perturbation {
    /// Gaussian noise on every coordinate, σ in mean edge lengths.
    Noise(f64),
    /// This fraction of vertices pushed along their normal by ±3 mean edge lengths.
    Spikes(f64),
    /// This many holes, each the faces within 3 mean edge lengths of a random vertex.
    Holes(usize),
    /// A ball of radius 10% of the bounding-box diagonal around a random vertex blown up by this
    /// factor at its centre, smoothly back to 1 at its rim.
    LocalScale(f64),
    /// Every coordinate multiplied by this factor.
    GlobalScale(f64),
}

impl Perturbation {
    /// Short name of the kind (`noise`, `spikes`, `holes`, `local-scale`, `global-scale`).
    pub fn kind(&self) -> &'static str {
        match self {
            Perturbation::Noise(_) => "noise",
            Perturbation::Spikes(_) => "spikes",
            Perturbation::Holes(_) => "holes",
            Perturbation::LocalScale(_) => "local-scale",
            Perturbation::GlobalScale(_) => "global-scale",
        }
    }

    /// The strength as a number.
    pub fn strength(&self) -> f64 {
        match *self {
            Perturbation::Noise(x)
            | Perturbation::Spikes(x)
            | Perturbation::LocalScale(x)
            | Perturbation::GlobalScale(x) => x,
            Perturbation::Holes(n) => n as f64,
        }
    }
}

/// A perturbed copy.
#[derive(Debug, Clone)]
pub struct Perturbed {
    /// The copy.
    pub mesh: TriMesh,
    /// For each original vertex, its vertex in the copy.
    pub map: Vec<Option<usize>>,
}

fn invalid(e: impl std::fmt::Display) -> EvalError {
    EvalError::Dimension(format!("perturbation: {e}"))
}

/// Applies `p` to `mesh` with the random choices of `seed`.
///
/// ```
/// use asmw_eval::perturb::{perturb, Perturbation};
/// let m = asmw_mesh::primitives::icosphere(3, 1.0).unwrap();
/// let holed = perturb(&m, Perturbation::Holes(2), 1).unwrap();
/// assert!(holed.mesh.vertex_count() < m.vertex_count());
/// assert_eq!(holed.map.len(), m.vertex_count());
/// let big = perturb(&m, Perturbation::GlobalScale(2.0), 1).unwrap();
/// assert!((big.mesh.total_area() / m.total_area() - 4.0).abs() < 1e-12);
/// ```
pub fn perturb(mesh: &TriMesh, p: Perturbation, seed: u64) -> Result<Perturbed, EvalError> {
    let mut rng = SplitMix::new(seed ^ 0x7E57_0000);
    let n = mesh.vertex_count();
    let h = mesh.mean_edge_length();
    let identity = || (0..n).map(Some).collect::<Vec<_>>();
    let moved = |f: &mut dyn FnMut(usize, [f64; 3]) -> [f64; 3]| -> Result<Perturbed, EvalError> {
        let pos: Vec<[f64; 3]> = mesh
            .positions()
            .iter()
            .enumerate()
            .map(|(v, &q)| f(v, q))
            .collect();
        Ok(Perturbed {
            mesh: mesh.with_positions(pos).map_err(invalid)?,
            map: identity(),
        })
    };
    match p {
        Perturbation::Noise(sigma) => {
            let s = sigma * h;
            moved(&mut |_, q| q.map(|x| x + s * rng.normal()))
        }
        Perturbation::Spikes(fraction) => {
            let normals = mesh.vertex_normals();
            let mut spike = vec![0.0; n];
            let count = ((fraction * n as f64).round() as usize).min(n);
            for _ in 0..count {
                let v = (rng.next_u64() % n as u64) as usize;
                spike[v] = if rng.next_u64() & 1 == 0 {
                    3.0 * h
                } else {
                    -3.0 * h
                };
            }
            moved(&mut |v, q| {
                let d = spike[v];
                [
                    q[0] + d * normals[v].x,
                    q[1] + d * normals[v].y,
                    q[2] + d * normals[v].z,
                ]
            })
        }
        Perturbation::GlobalScale(s) => {
            if !(s.is_finite() && s > 0.0) {
                return Err(invalid(format!("global scale {s} must be positive")));
            }
            moved(&mut |_, q| q.map(|x| x * s))
        }
        Perturbation::LocalScale(s) => {
            let bb = mesh.bounding_box();
            let diag = (0..3)
                .map(|k| (bb.max[k] - bb.min[k]).powi(2))
                .sum::<f64>()
                .sqrt();
            let r = 0.1 * diag;
            let c = mesh.positions()[(rng.next_u64() % n as u64) as usize];
            moved(&mut |_, q| {
                let d = (0..3).map(|k| (q[k] - c[k]).powi(2)).sum::<f64>().sqrt() / r;
                // Smooth falloff: 1 at the centre, 0 at the rim and beyond.
                if d >= 1.0 {
                    return q;
                }
                let f = 1.0 + (s - 1.0) * (1.0 - d * d * (3.0 - 2.0 * d));
                std::array::from_fn(|k| c[k] + (q[k] - c[k]) * f)
            })
        }
        Perturbation::Holes(count) => {
            let r2 = (3.0 * h).powi(2);
            let centres: Vec<[f64; 3]> = (0..count)
                .map(|_| mesh.positions()[(rng.next_u64() % n as u64) as usize])
                .collect();
            let inside = |q: [f64; 3]| {
                centres
                    .iter()
                    .any(|c| (0..3).map(|k| (q[k] - c[k]).powi(2)).sum::<f64>() < r2)
            };
            // A face is cut when any corner lies in a hole.
            let keep: Vec<[u32; 3]> = mesh
                .triangles()
                .iter()
                .filter(|t| !t.iter().any(|&v| inside(mesh.positions()[v as usize])))
                .copied()
                .collect();
            if keep.is_empty() {
                return Err(invalid("the holes removed every face"));
            }
            let raw = RawMesh::new(mesh.positions().to_vec(), keep).map_err(invalid)?;
            let repaired = raw
                .repair(&RepairOptions {
                    allow_non_manifold: true,
                    ..Default::default()
                })
                .map_err(invalid)?;
            let map = repaired
                .report
                .file_to_mesh()
                .iter()
                .map(|m| m.map(|x| x as usize))
                .collect();
            Ok(Perturbed {
                mesh: repaired.mesh,
                map,
            })
        }
    }
}
