//! Nearest neighbours and ranks against brute force.
#![allow(clippy::needless_range_loop)]

use asmw_match::{nearest_neighbours, true_ranks};
use faer::Mat;

#[test]
fn nearest_neighbours_and_ranks_match_brute_force() {
    let mut state = 7u64;
    let mut rnd = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let s = Mat::<f64>::from_fn(700, 12, |_, _| rnd());
    let t = Mat::<f64>::from_fn(600, 12, |_, _| rnd());
    let nn = nearest_neighbours(s.as_ref(), t.as_ref()).unwrap();
    let d = |i: usize, j: usize| {
        (0..12)
            .map(|c| (s[(i, c)] - t[(j, c)]).powi(2))
            .sum::<f64>()
    };
    for i in 0..700 {
        let best = (0..600)
            .min_by(|&a, &b| d(i, a).total_cmp(&d(i, b)))
            .unwrap();
        assert_eq!(nn[i], best);
    }
    let truth: Vec<(usize, usize)> = (0..50).map(|i| (i * 3, (i * 7) % 600)).collect();
    let ranks = true_ranks(s.as_ref(), t.as_ref(), &truth).unwrap();
    for (k, &(i, j)) in truth.iter().enumerate() {
        let want = 1 + (0..600).filter(|&x| d(i, x) < d(i, j)).count();
        assert_eq!(ranks[k], want);
    }
    assert!(nearest_neighbours(s.as_ref(), Mat::<f64>::zeros(3, 5).as_ref()).is_err());
}
