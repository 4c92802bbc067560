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
        let far = arch.dispatch(Update {
            dist: &mut dist,
            coords: [&xs, &ys, &zs],
            point: points[next],
        });
        // The first vertex at that distance (chosen vertices are at 0, so never again while
        // any other remains).
        next = dist.iter().position(|&d| d == far).unwrap_or(0);
    }
    chosen
}

/// `dist ← min(dist, |x − point|²)` over every vertex, returning the largest new distance; one
/// vectorised pass.
struct Update<'a> {
    dist: &'a mut [f64],
    coords: [&'a [f64]; 3],
    point: [f64; 3],
}

impl pulp::WithSimd for Update<'_> {
    type Output = f64;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> f64 {
        const LANES: usize = 8;
        let [px, py, pz] = self.point;
        let [xs, ys, zs] = self.coords;
        let mut far = [f64::NEG_INFINITY; LANES];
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
                far[l] = far[l].max(d[l]);
            }
        }
        let mut best = far.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        for i in whole..n {
            let e = (xs[i] - px) * (xs[i] - px)
                + (ys[i] - py) * (ys[i] - py)
                + (zs[i] - pz) * (zs[i] - pz);
            self.dist[i] = self.dist[i].min(e);
            best = best.max(self.dist[i]);
        }
        best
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
}
