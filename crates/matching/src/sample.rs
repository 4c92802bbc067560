//! Farthest-point sampling of vertices (Euclidean, in 3-D), for subsampled refinement of large
//! meshes.

/// `count` vertex indices spread over `points`: the first is the vertex farthest from the
/// centroid (deterministic), each next the one farthest from all chosen so far. O(n · count).
/// Returns every vertex when `count ≥ points.len()`.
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
    // Coordinates apart, and the min and the argmax as separate passes, so that both vectorise.
    let (xs, ys, zs): (Vec<f64>, Vec<f64>, Vec<f64>) =
        points.iter().map(|p| (p[0], p[1], p[2])).fold(
            (
                Vec::with_capacity(n),
                Vec::with_capacity(n),
                Vec::with_capacity(n),
            ),
            |(mut a, mut b, mut c), (x, y, z)| {
                a.push(x);
                b.push(y);
                c.push(z);
                (a, b, c)
            },
        );
    let mut chosen = Vec::with_capacity(count);
    let mut dist = vec![f64::INFINITY; n];
    let mut next = first;
    let arch = pulp::Arch::new();
    for _ in 0..count {
        chosen.push(next);
        // The first vertex at the largest distance (chosen vertices are at 0, so never again
        // while any other remains).
        next = arch.dispatch(Update {
            dist: &mut dist,
            coords: [&xs, &ys, &zs],
            point: points[next],
        });
    }
    chosen
}

/// `dist ← min(dist, |x − point|²)` over every vertex, returning the first vertex at the largest
/// new distance; one vectorised pass (each lane keeps its first maximum, the lanes' are merged
/// by value, then index).
struct Update<'a> {
    dist: &'a mut [f64],
    coords: [&'a [f64]; 3],
    point: [f64; 3],
}

impl pulp::WithSimd for Update<'_> {
    type Output = usize;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> usize {
        const LANES: usize = 8;
        let [px, py, pz] = self.point;
        let [xs, ys, zs] = self.coords;
        let mut far = [f64::NEG_INFINITY; LANES];
        let mut at = [0usize; LANES];
        let n = self.dist.len();
        let whole = n - n % LANES;
        for b in (0..whole).step_by(LANES) {
            let d = &mut self.dist[b..b + LANES];
            let (x, y, z) = (&xs[b..b + LANES], &ys[b..b + LANES], &zs[b..b + LANES]);
            for l in 0..LANES {
                let e = (x[l] - px) * (x[l] - px)
                    + (y[l] - py) * (y[l] - py)
                    + (z[l] - pz) * (z[l] - pz);
                d[l] = d[l].min(e);
                let up = d[l] > far[l];
                far[l] = if up { d[l] } else { far[l] };
                at[l] = if up { b + l } else { at[l] };
            }
        }
        let (mut best, mut index) = (f64::NEG_INFINITY, usize::MAX);
        for l in 0..LANES {
            if far[l] > best || (far[l] == best && at[l] < index) {
                best = far[l];
                index = at[l];
            }
        }
        for i in whole..n {
            let e = (xs[i] - px) * (xs[i] - px)
                + (ys[i] - py) * (ys[i] - py)
                + (zs[i] - pz) * (zs[i] - pz);
            self.dist[i] = self.dist[i].min(e);
            if self.dist[i] > best {
                best = self.dist[i];
                index = i;
            }
        }
        if index == usize::MAX {
            0
        } else {
            index
        }
    }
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

    #[test]
    fn the_vectorised_pass_picks_what_the_definition_picks() {
        // A grid, where many vertices tie at the largest distance, and scattered points; sizes
        // that are not multiples of the lane count.
        let grid: Vec<[f64; 3]> = (0..11 * 7 * 3)
            .map(|i| [(i % 11) as f64, ((i / 11) % 7) as f64, (i / 77) as f64])
            .collect();
        let mut state = 3u64;
        let scattered: Vec<[f64; 3]> = (0..1003)
            .map(|_| {
                std::array::from_fn(|_| {
                    state = state.wrapping_mul(6364136223846793005).wrapping_add(1);
                    (state >> 11) as f64 / (1u64 << 53) as f64
                })
            })
            .collect();
        for pts in [&grid, &scattered] {
            for count in [1, 7, 50, 200] {
                assert_eq!(farthest_points(pts, count), naive(pts, count), "{count}");
            }
        }
    }
}
