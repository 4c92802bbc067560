//! The embedded CAESAR-style collection: human-like shapes sharing one connectivity, generated
//! deterministically from a seed (no download), with their bilateral symmetry map.
//!
//! Each subject is a Catmull–Clark-subdivided cage ([`Proportions`]: height, widths, limb length
//! and girth, belly; non-isometric between subjects), posed by linear blend skinning ([`Pose`]:
//! near-isometric articulation), with optional vertex noise. Every subject is exactly
//! mirror-symmetric about x = 0 in the standard pose (pose 0), so isotropic descriptors cannot
//! tell left from right there; the other poses are drawn independently per side.
//!
//! ```
//! use asmw_eval::synthetic::{SyntheticCollection, SyntheticOptions};
//! let c = SyntheticCollection::generate(&SyntheticOptions { subjects: 2, poses: 1, levels: 1, ..Default::default() })
//!     .unwrap();
//! assert_eq!(c.shapes.len(), 2);
//! // One connectivity, and the symmetry map is an involution.
//! assert_eq!(c.shapes[0].mesh.triangles(), c.shapes[1].mesh.triangles());
//! assert!(c.symmetry.iter().enumerate().all(|(v, &s)| c.symmetry[s] == v));
//! ```

mod body;
mod pose;
mod subdivision;

use std::collections::HashMap;
use std::path::Path;

use asmw_mesh::{io, TriMesh};

pub use body::{Bone, Proportions, BONES};
pub use pose::Pose;

use crate::dataset::{Collection, Pair};
use crate::error::EvalError;

/// A small deterministic generator (SplitMix64), so a seed gives the same collection everywhere.
#[derive(Debug, Clone)]
pub(crate) struct SplitMix(u64);

impl SplitMix {
    pub(crate) fn new(seed: u64) -> Self {
        SplitMix(seed)
    }

    pub(crate) fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [lo, hi).
    pub(crate) fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Standard normal (Box–Muller).
    pub(crate) fn normal(&mut self) -> f64 {
        let u = self.uniform(f64::MIN_POSITIVE, 1.0);
        let v = self.uniform(0.0, 1.0);
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// What to generate.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticOptions {
    /// Subjects (body proportions); subject 0 is the template.
    pub subjects: usize,
    /// Poses per subject; pose p is the same articulation for every subject. Pose 0 is the
    /// mirror-symmetric [`Pose::standard`], the others are random and differ left to right.
    pub poses: usize,
    /// Seed of every random choice.
    pub seed: u64,
    /// Vertex noise along the normal, as a fraction of the mean edge length (0 = none).
    pub noise: f64,
    /// Catmull–Clark levels: 3 gives 6530 vertices (CAESAR's "nearly 6K"), 2 gives 1634.
    pub levels: u32,
    /// Ground-truth landmarks written by [`SyntheticCollection::write_bcicp`]: this many
    /// vertices drawn uniformly (the same ones on every shape), or every vertex if `None` or
    /// more than there are.
    pub landmarks: Option<usize>,
}

impl Default for SyntheticOptions {
    fn default() -> Self {
        SyntheticOptions {
            subjects: 5,
            poses: 4,
            seed: 2019,
            noise: 0.0,
            levels: 3,
            landmarks: None,
        }
    }
}

/// One generated shape.
#[derive(Debug, Clone)]
pub struct SyntheticShape {
    /// `s<subject>_p<pose>`.
    pub name: String,
    /// Subject index.
    pub subject: usize,
    /// Pose index.
    pub pose: usize,
    /// The mesh (same connectivity for every shape).
    pub mesh: TriMesh,
}

/// The generated collection.
#[derive(Debug, Clone)]
pub struct SyntheticCollection {
    /// The options it was generated with.
    pub options: SyntheticOptions,
    /// Shapes, subject-major.
    pub shapes: Vec<SyntheticShape>,
    /// Bilateral symmetry: `symmetry[v]` is the mirror vertex of `v` (an involution).
    pub symmetry: Vec<usize>,
    /// Every unordered pair of shapes once, in a seeded random order.
    pub pairs: Vec<Pair>,
}

/// The vertex mirror map of a mirror-symmetric point set (x ↦ −x), by exhaustive search.
fn mirror_map(points: &[[f64; 3]], scale: f64) -> Result<Vec<usize>, EvalError> {
    let tol = 1e-9 * scale;
    // Sort by y so the search is a window, not all pairs.
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| points[a][1].total_cmp(&points[b][1]));
    let ys: Vec<f64> = order.iter().map(|&i| points[i][1]).collect();
    let mut map = vec![usize::MAX; points.len()];
    for (v, p) in points.iter().enumerate() {
        let lo = ys.partition_point(|&y| y < p[1] - tol);
        let hi = ys.partition_point(|&y| y <= p[1] + tol);
        let hit = order[lo..hi].iter().copied().find(|&u| {
            let q = points[u];
            (q[0] + p[0]).abs() <= tol && (q[2] - p[2]).abs() <= tol
        });
        map[v] = hit.ok_or_else(|| {
            EvalError::Dimension(format!(
                "synthetic template: vertex {v} has no mirror image"
            ))
        })?;
    }
    Ok(map)
}

impl SyntheticCollection {
    /// Generates the collection.
    pub fn generate(opts: &SyntheticOptions) -> Result<Self, EvalError> {
        if opts.subjects == 0 || opts.poses == 0 || opts.levels > 4 {
            return Err(EvalError::Dimension(format!(
                "synthetic collection: need subjects ≥ 1, poses ≥ 1, levels ≤ 4 (got {}, {}, {})",
                opts.subjects, opts.poses, opts.levels
            )));
        }
        let mut rng = SplitMix::new(opts.seed);
        let subjects: Vec<Proportions> = (0..opts.subjects)
            .map(|s| {
                if s == 0 {
                    Proportions::TEMPLATE
                } else {
                    Proportions::random(&mut rng)
                }
            })
            .collect();
        let poses: Vec<Pose> = (0..opts.poses)
            .map(|p| {
                if p == 0 {
                    Pose::standard()
                } else {
                    Pose::random(&mut rng)
                }
            })
            .collect();
        // Subdivided cages of every subject: one connectivity, positions per subject.
        let mut rests = Vec::with_capacity(subjects.len());
        for p in &subjects {
            let cage = body::cage(p);
            let mut m = cage.mesh;
            for _ in 0..opts.levels {
                m = m.catmull_clark();
            }
            rests.push((m, cage.joints));
        }
        let template = &rests[0].0;
        let n = template.vertex_count();
        let rest: Vec<[f64; 3]> = (0..n).map(|v| template.position(v)).collect();
        let symmetry = mirror_map(&rest, 1.0)?;
        let weights: Vec<[f64; BONES]> = (0..n)
            .map(|v| std::array::from_fn(|b| template.attr(v)[3 + b]))
            .collect();
        let triangles = triangulate(template, &rest, &symmetry)?;
        let mut shapes = Vec::new();
        for (s, (m, joints)) in rests.iter().enumerate() {
            let positions: Vec<[f64; 3]> = (0..n).map(|v| m.position(v)).collect();
            for (pi, pose) in poses.iter().enumerate() {
                let posed = pose::skin(&positions, &weights, &pose.bone_motions(joints));
                let mut mesh = TriMesh::new(posed, triangles.clone()).map_err(|e| {
                    EvalError::Dimension(format!("synthetic shape s{s:02}_p{pi:02}: {e}"))
                })?;
                if opts.noise > 0.0 {
                    let h = opts.noise * mesh.mean_edge_length();
                    let normals = mesh.vertex_normals();
                    let mut noise =
                        SplitMix::new(opts.seed ^ (0x5EED << 20) ^ (s * 1000 + pi) as u64);
                    let moved: Vec<[f64; 3]> = mesh
                        .positions()
                        .iter()
                        .zip(&normals)
                        .map(|(p, nv)| {
                            let d = h * noise.normal();
                            [p[0] + d * nv.x, p[1] + d * nv.y, p[2] + d * nv.z]
                        })
                        .collect();
                    mesh = mesh.with_positions(moved).map_err(|e| {
                        EvalError::Dimension(format!("synthetic shape s{s:02}_p{pi:02}: {e}"))
                    })?;
                }
                shapes.push(SyntheticShape {
                    name: format!("s{s:02}_p{pi:02}"),
                    subject: s,
                    pose: pi,
                    mesh,
                });
            }
        }
        let mut pairs: Vec<Pair> = Vec::new();
        for i in 0..shapes.len() {
            for j in i + 1..shapes.len() {
                pairs.push(Pair {
                    source: shapes[i].name.clone(),
                    target: shapes[j].name.clone(),
                });
            }
        }
        // Fisher–Yates with the collection's seed.
        let mut order = SplitMix::new(opts.seed.wrapping_add(7));
        for i in (1..pairs.len()).rev() {
            let j = (order.next_u64() % (i as u64 + 1)) as usize;
            pairs.swap(i, j);
        }
        Ok(SyntheticCollection {
            options: opts.clone(),
            shapes,
            symmetry,
            pairs,
        })
    }

    /// The ground-truth landmark vertices (ascending): every vertex, or the
    /// [`SyntheticOptions::landmarks`] drawn with the collection's seed.
    pub fn landmarks(&self) -> Vec<usize> {
        let n = self.symmetry.len();
        match self.options.landmarks {
            Some(m) if m < n => {
                // Partial Fisher–Yates: the first m of a seeded permutation.
                let mut all: Vec<usize> = (0..n).collect();
                let mut rng = SplitMix::new(self.options.seed.wrapping_add(11));
                for i in 0..m {
                    let j = i + (rng.next_u64() % (n - i) as u64) as usize;
                    all.swap(i, j);
                }
                let mut marks = all[..m].to_vec();
                marks.sort_unstable();
                marks
            }
            _ => (0..n).collect(),
        }
    }

    /// Writes the collection in the BCICP layout (`test_pairs.txt`, `<shape>.off`,
    /// `corres/<shape>.vts` listing the landmarks, `corres/<shape>.sym.vts` their mirror
    /// images) and opens it.
    pub fn write_bcicp(&self, dir: impl AsRef<Path>) -> Result<Collection, EvalError> {
        let dir = dir.as_ref();
        let io_err = |path: &Path, e: std::io::Error| EvalError::Dataset {
            path: path.to_path_buf(),
            message: e.to_string(),
        };
        let corres = dir.join("corres");
        std::fs::create_dir_all(&corres).map_err(|e| io_err(&corres, e))?;
        let marks = self.landmarks();
        let ids: String = marks.iter().map(|v| format!("{}\n", v + 1)).collect();
        let sym: String = marks
            .iter()
            .map(|&v| format!("{}\n", self.symmetry[v] + 1))
            .collect();
        for s in &self.shapes {
            let path = dir.join(format!("{}.off", s.name));
            io::write_mesh(&path, &s.mesh, None).map_err(|e| EvalError::Dataset {
                path: path.clone(),
                message: e.to_string(),
            })?;
            for (file, text) in [
                (corres.join(format!("{}.vts", s.name)), &ids),
                (corres.join(format!("{}.sym.vts", s.name)), &sym),
            ] {
                std::fs::write(&file, text).map_err(|e| io_err(&file, e))?;
            }
        }
        let pairs: String = self
            .pairs
            .iter()
            .map(|p| format!("{}\t{}\n", p.source, p.target))
            .collect();
        let path = dir.join("test_pairs.txt");
        std::fs::write(&path, pairs).map_err(|e| io_err(&path, e))?;
        Collection::open(dir)
    }
}

/// Splits every quad along a diagonal, choosing the shorter one on the template and the mirrored
/// choice on the mirror quad, so the triangulation is itself mirror-symmetric.
fn triangulate(
    mesh: &subdivision::QuadMesh,
    rest: &[[f64; 3]],
    symmetry: &[usize],
) -> Result<Vec<[u32; 3]>, EvalError> {
    let key = |q: [usize; 4]| {
        let mut k = q;
        k.sort_unstable();
        k
    };
    let index: HashMap<[usize; 4], usize> = mesh
        .quads
        .iter()
        .enumerate()
        .map(|(f, &q)| (key(q), f))
        .collect();
    let d2 =
        |a: usize, b: usize| -> f64 { (0..3).map(|k| (rest[a][k] - rest[b][k]).powi(2)).sum() };
    // diagonal[f]: 0 splits along q[0]–q[2], 1 along q[1]–q[3].
    let mut diagonal = vec![u8::MAX; mesh.quads.len()];
    for (f, &q) in mesh.quads.iter().enumerate() {
        if diagonal[f] != u8::MAX {
            continue;
        }
        let mirrored = key(q.map(|v| symmetry[v]));
        let g = *index.get(&mirrored).ok_or_else(|| {
            EvalError::Dimension(format!("synthetic template: quad {f} has no mirror quad"))
        })?;
        if g == f {
            return Err(EvalError::Dimension(format!(
                "synthetic template: quad {f} is its own mirror image"
            )));
        }
        let d = u8::from(d2(q[1], q[3]) < d2(q[0], q[2]));
        diagonal[f] = d;
        // The mirror of diagonal (q[d], q[d+2]) in g's numbering.
        let (a, b) = (symmetry[q[d as usize]], symmetry[q[d as usize + 2]]);
        let h = mesh.quads[g];
        diagonal[g] = if (h[0] == a && h[2] == b) || (h[0] == b && h[2] == a) {
            0
        } else {
            1
        };
    }
    let mut out = Vec::with_capacity(2 * mesh.quads.len());
    for (f, q) in mesh.quads.iter().enumerate() {
        let q = q.map(|v| v as u32);
        if diagonal[f] == 0 {
            out.push([q[0], q[1], q[2]]);
            out.push([q[0], q[2], q[3]]);
        } else {
            out.push([q[0], q[1], q[3]]);
            out.push([q[1], q[2], q[3]]);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mirror_map_pairs_mirrored_points_and_rejects_asymmetric_sets() {
        let pts = [[-1.0, 0.0, 0.0], [0.0, 1.0, 2.0], [1.0, 0.0, 0.0]];
        assert_eq!(mirror_map(&pts, 1.0).unwrap(), vec![2, 1, 0]);
        assert!(mirror_map(&[[1.0, 0.0, 0.0]], 1.0).is_err());
    }
}
