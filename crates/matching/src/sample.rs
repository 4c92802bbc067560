//! Farthest-point sampling of vertices (Euclidean, in 3-D), for subsampled refinement of large
//! meshes.
//!
//! The points are split once into small spatial clusters (a median k-d split), each with a
//! bounding sphere and the largest distance to the chosen set among its members. A new sample
//! can only lower the distances of a cluster whose sphere comes nearer to it than that largest
//! distance, so late steps, when the distances are small, visit a few clusters instead of every
//! point. The result is the plain O(n · count) definition's, vertex for vertex.

/// Points per cluster, at most.
const LEAF: usize = 64;

/// `count` vertex indices spread over `points`: the first is the vertex farthest from the
/// centroid (deterministic), each next the one farthest from all chosen so far, ties to the
/// lower index. Returns every vertex when `count ≥ points.len()`.
pub fn farthest_points(points: &[[f64; 3]], count: usize) -> Vec<usize> {
    let n = points.len();
    if count >= n {
        return (0..n).collect();
    }
    if count == 0 || n == 0 {
        return Vec::new();
    }
    let d2 = |a: [f64; 3], b: [f64; 3]| {
        (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)
    };
    let mut centroid = [0.0; 3];
    for p in points {
        for c in 0..3 {
            centroid[c] += p[c] / n as f64;
        }
    }
    let first = (0..n)
        .max_by(|&a, &b| d2(points[a], centroid).total_cmp(&d2(points[b], centroid)))
        .unwrap_or(0);
    let mut clusters = Clusters::new(points);
    let mut chosen = Vec::with_capacity(count);
    let mut next = first;
    for _ in 0..count {
        chosen.push(next);
        next = clusters.add(points[next]);
    }
    chosen
}

/// The points in cluster order, with each cluster's sphere and largest distance.
struct Clusters {
    /// Coordinates and original index of every point, cluster by cluster.
    xyz: Vec<[f64; 3]>,
    index: Vec<usize>,
    /// Squared distance of each point (in cluster order) to the chosen set.
    dist: Vec<f64>,
    /// Cluster c holds the points `start[c] .. start[c + 1]`.
    start: Vec<usize>,
    centre: Vec<[f64; 3]>,
    /// The largest distance from the centre to a member.
    radius: Vec<f64>,
    /// The largest squared distance among the members, and the lowest original index at it.
    far: Vec<(f64, usize)>,
}

impl Clusters {
    fn new(points: &[[f64; 3]]) -> Self {
        let mut order: Vec<usize> = (0..points.len()).collect();
        let mut start = vec![0];
        split(points, &mut order, 0, &mut start);
        let xyz: Vec<[f64; 3]> = order.iter().map(|&i| points[i]).collect();
        let (mut centre, mut radius) = (Vec::new(), Vec::new());
        for w in start.windows(2) {
            let members = &xyz[w[0]..w[1]];
            let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
            for p in members {
                for c in 0..3 {
                    lo[c] = lo[c].min(p[c]);
                    hi[c] = hi[c].max(p[c]);
                }
            }
            let m: [f64; 3] = std::array::from_fn(|c| 0.5 * (lo[c] + hi[c]));
            let r = members.iter().map(|p| distance(*p, m)).fold(0.0, f64::max);
            centre.push(m);
            radius.push(r);
        }
        let clusters = start.len() - 1;
        Clusters {
            dist: vec![f64::INFINITY; xyz.len()],
            xyz,
            index: order,
            start,
            centre,
            radius,
            far: vec![(f64::INFINITY, 0); clusters],
        }
    }

    /// Adds `p` to the chosen set and returns the first vertex at the largest new distance.
    fn add(&mut self, p: [f64; 3]) -> usize {
        let mut best = (f64::NEG_INFINITY, usize::MAX);
        for c in 0..self.far.len() {
            // Every member is at least `gap` from p (less a margin far above the rounding of the
            // distance and the radius): if even that is above the cluster's largest distance
            // (with a margin far above the rounding of a squared distance), nothing changes.
            let (d, r) = (distance(self.centre[c], p), self.radius[c]);
            let gap = d - r - 1e-12 * (d + r);
            if !(gap > 0.0 && gap * gap > self.far[c].0 * (1.0 + 1e-9)) {
                let (a, b) = (self.start[c], self.start[c + 1]);
                let mut far = (f64::NEG_INFINITY, usize::MAX);
                for i in a..b {
                    let x = self.xyz[i];
                    let e = (x[0] - p[0]) * (x[0] - p[0])
                        + (x[1] - p[1]) * (x[1] - p[1])
                        + (x[2] - p[2]) * (x[2] - p[2]);
                    let d = self.dist[i].min(e);
                    self.dist[i] = d;
                    let v = self.index[i];
                    if d > far.0 || (d == far.0 && v < far.1) {
                        far = (d, v);
                    }
                }
                self.far[c] = far;
            }
            let f = self.far[c];
            if f.0 > best.0 || (f.0 == best.0 && f.1 < best.1) {
                best = f;
            }
        }
        if best.1 == usize::MAX {
            0
        } else {
            best.1
        }
    }
}

/// Euclidean distance.
fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Splits `order` (positions `offset ..` of the whole order) at the median of its longest axis
/// until each part holds at most [`LEAF`] points, pushing each part's end onto `start`.
fn split(points: &[[f64; 3]], order: &mut [usize], offset: usize, start: &mut Vec<usize>) {
    if order.len() <= LEAF {
        start.push(offset + order.len());
        return;
    }
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for &i in order.iter() {
        for c in 0..3 {
            lo[c] = lo[c].min(points[i][c]);
            hi[c] = hi[c].max(points[i][c]);
        }
    }
    let axis = (0..3)
        .max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b])))
        .unwrap_or(0);
    let half = order.len() / 2;
    order.select_nth_unstable_by(half, |&a, &b| {
        points[a][axis].total_cmp(&points[b][axis]).then(a.cmp(&b))
    });
    let (left, right) = order.split_at_mut(half);
    split(points, left, offset, start);
    split(points, right, offset + half, start);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_are_distinct_and_spread() {
        let pts: Vec<[f64; 3]> = (0..100).map(|i| [i as f64, 0.0, 0.0]).collect();
        let s = farthest_points(&pts, 3);
        // The ends of the segment first, then its middle.
        assert_eq!(s.len(), 3);
        assert!(s[..2].contains(&0) && s[..2].contains(&99));
        assert!((s[2] as i64 - 49).abs() <= 1);
        assert_eq!(farthest_points(&pts, 500).len(), 100);
        assert!(farthest_points(&pts, 0).is_empty());
    }

    /// The definition, one scalar pass per step: the first vertex at the largest distance.
    fn naive(points: &[[f64; 3]], count: usize) -> Vec<usize> {
        let n = points.len();
        let d2 = |a: [f64; 3], b: [f64; 3]| {
            (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)
        };
        let mut c = [0.0; 3];
        for p in points {
            for k in 0..3 {
                c[k] += p[k] / n as f64;
            }
        }
        let mut next = (0..n)
            .max_by(|&a, &b| d2(points[a], c).total_cmp(&d2(points[b], c)))
            .unwrap();
        let mut dist = vec![f64::INFINITY; n];
        let mut out = Vec::new();
        for _ in 0..count {
            out.push(next);
            for i in 0..n {
                dist[i] = dist[i].min(d2(points[i], points[next]));
            }
            let far = dist.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            next = dist.iter().position(|&d| d == far).unwrap();
        }
        out
    }

    /// A seeded point cloud in the unit cube.
    fn scattered(n: usize, seed: u64) -> Vec<[f64; 3]> {
        let mut state = seed;
        (0..n)
            .map(|_| {
                std::array::from_fn(|_| {
                    state = state.wrapping_mul(6364136223846793005).wrapping_add(1);
                    (state >> 11) as f64 / (1u64 << 53) as f64
                })
            })
            .collect()
    }

    #[test]
    fn the_clustered_sampling_picks_what_the_definition_picks() {
        // A grid, where many vertices tie at the largest distance (and whole clusters tie with
        // each other); scattered points; a thin shell far from the origin, where the distances
        // are small against the coordinates; duplicated points. Sizes that are not multiples of
        // the cluster size, counts up to every point.
        let grid: Vec<[f64; 3]> = (0..11 * 7 * 3)
            .map(|i| [(i % 11) as f64, ((i / 11) % 7) as f64, (i / 77) as f64])
            .collect();
        let shell: Vec<[f64; 3]> = scattered(3001, 11)
            .into_iter()
            .map(|[a, b, _]| {
                let (t, f) = (a * std::f64::consts::TAU, b * std::f64::consts::PI);
                [
                    1e4 + t.cos() * f.sin(),
                    1e4 + t.sin() * f.sin(),
                    1e4 + f.cos(),
                ]
            })
            .collect();
        let mut doubled = scattered(300, 5);
        doubled.extend(scattered(300, 5));
        for pts in [&grid, &scattered(1003, 3), &shell, &doubled] {
            for count in [1, 7, 50, 200, pts.len() - 1] {
                assert_eq!(farthest_points(pts, count), naive(pts, count), "{count}");
            }
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(48))]
        #[test]
        fn clustered_sampling_equals_the_definition(
            n in 2usize..400,
            seed in 0u64..1000,
            count in 1usize..400,
            snap in proptest::prelude::any::<bool>(),
        ) {
            // Snapped to a coarse lattice, many distances tie exactly.
            let pts: Vec<[f64; 3]> = scattered(n, seed)
                .into_iter()
                .map(|p| if snap { p.map(|x| (x * 4.0).round()) } else { p })
                .collect();
            // (All n come back in index order; fewer in the definition's.)
            let count = count.min(n - 1);
            proptest::prop_assert_eq!(farthest_points(&pts, count), naive(&pts, count));
        }
    }
}
