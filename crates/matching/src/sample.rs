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
    for _ in 0..count {
        chosen.push(next);
        let [px, py, pz] = points[next];
        for (((d, &x), &y), &z) in dist.iter_mut().zip(&xs).zip(&ys).zip(&zs) {
            let e = (x - px) * (x - px) + (y - py) * (y - py) + (z - pz) * (z - pz);
            *d = d.min(e);
        }
        let far = dist.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        // The first vertex at that distance (chosen vertices are at 0, so never again while
        // any other remains).
        next = dist.iter().position(|&d| d == far).unwrap_or(0);
    }
    chosen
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
