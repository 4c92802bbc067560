//! Nearest neighbours and ranks against brute force.
#![allow(clippy::needless_range_loop)]

use asmw_match::{nearest_and_true_ranks, nearest_neighbours, true_ranks};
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

/// The nearest target by direct f64 distances, ties to the lower index (the definition the
/// screened search must reproduce).
fn brute(s: &Mat<f64>, t: &Mat<f64>) -> Vec<usize> {
    (0..s.nrows())
        .map(|i| {
            let d = |j: usize| {
                (0..s.ncols())
                    .map(|c| (s[(i, c)] - t[(j, c)]).powi(2))
                    .sum::<f64>()
            };
            (0..t.nrows())
                .min_by(|&a, &b| d(a).total_cmp(&d(b)))
                .unwrap()
        })
        .collect()
}

/// The rank of each pair's true target by direct f64 distances: one more than the rows strictly
/// nearer, last when the true distance is NaN (the definition the screened ranks reproduce).
fn brute_ranks(s: &Mat<f64>, t: &Mat<f64>, truth: &[(usize, usize)]) -> Vec<usize> {
    let d = |i: usize, j: usize| {
        (0..s.ncols())
            .map(|c| (s[(i, c)] - t[(j, c)]).powi(2))
            .sum::<f64>()
    };
    truth
        .iter()
        .map(|&(i, j)| {
            let dt = d(i, j);
            if dt.is_nan() {
                t.nrows()
            } else {
                1 + (0..t.nrows()).filter(|&x| d(i, x) < dt).count()
            }
        })
        .collect()
}

/// Both answers of `nearest_and_true_ranks` against brute force, and `true_ranks` the same.
fn assert_ranks(s: &Mat<f64>, t: &Mat<f64>, truth: &[(usize, usize)], what: &str) {
    let (near, ranks) = nearest_and_true_ranks(s.as_ref(), t.as_ref(), truth).unwrap();
    let rows = Mat::from_fn(truth.len(), s.ncols(), |r, c| s[(truth[r].0, c)]);
    assert_eq!(near, brute(&rows, t), "{what}: nearest");
    assert_eq!(ranks, brute_ranks(s, t, truth), "{what}: ranks");
    assert_eq!(
        true_ranks(s.as_ref(), t.as_ref(), truth).unwrap(),
        ranks,
        "{what}"
    );
}

#[test]
fn the_single_precision_screen_never_changes_the_answer() {
    // Targets that f32 cannot tell apart: one point and copies moved by 1e-9 of its size,
    // exact duplicates (ties go to the lower index), all far from the origin, where f32 has
    // only 1e-7 of relative resolution; queries near and between them.
    let k = 40;
    let base: Vec<f64> = (0..k).map(|c| 1e3 + (c as f64 * 0.37).sin()).collect();
    let t = Mat::from_fn(300, k, |j, c| {
        let group = (j % 3) as f64; // three clusters, each of 100 near-copies
        let copy = (j / 3) as f64;
        base[c] + group * 0.5 + 1e-9 * 1e3 * ((copy * 1.7 + c as f64) * 0.91).cos() * (j % 7) as f64
    });
    let s = Mat::from_fn(120, k, |i, c| {
        t[((i * 37) % 300, c)] + 1e-10 * ((i + c) as f64).sin()
    });
    assert_eq!(
        nearest_neighbours(s.as_ref(), t.as_ref()).unwrap(),
        brute(&s, &t)
    );
    // Ranks among the near-copies: the true target is the query's own copy, one of its
    // cluster's, or an exact duplicate's lower or higher index.
    let truth: Vec<(usize, usize)> = (0..120)
        .map(|i| {
            (
                i,
                [(i * 37) % 300, (i * 37 + 3 * (i % 5)) % 300, i % 300][i % 3],
            )
        })
        .collect();
    assert_ranks(&s, &t, &truth, "near-copies");

    // Every scale: the answer depends only on the order of the distances. At 1e200 the squares
    // overflow f64, so the answer must be the one at scale 1.
    let at_one = {
        let ts = Mat::from_fn(t.nrows(), k, |j, c| t[(j, c)] - 1e3);
        let ss = Mat::from_fn(s.nrows(), k, |i, c| s[(i, c)] - 1e3);
        brute(&ss, &ts)
    };
    let ts = Mat::from_fn(t.nrows(), k, |j, c| 1e200 * (t[(j, c)] - 1e3));
    let ss = Mat::from_fn(s.nrows(), k, |i, c| 1e200 * (s[(i, c)] - 1e3));
    assert_eq!(
        nearest_neighbours(ss.as_ref(), ts.as_ref()).unwrap(),
        at_one
    );
    for scale in [1e-30, 1e-8, 1.0, 1e8, 1e30] {
        let ts = Mat::from_fn(t.nrows(), k, |j, c| scale * (t[(j, c)] - 1e3));
        let ss = Mat::from_fn(s.nrows(), k, |i, c| scale * (s[(i, c)] - 1e3));
        assert_eq!(
            nearest_neighbours(ss.as_ref(), ts.as_ref()).unwrap(),
            brute(&ss, &ts),
            "scale {scale}"
        );
        assert_ranks(&ss, &ts, &truth, &format!("scale {scale}"));
    }
    // At 1e200 the ranks, too, are those at scale 1.
    let rows_one = {
        let ts = Mat::from_fn(t.nrows(), k, |j, c| t[(j, c)] - 1e3);
        let ss = Mat::from_fn(s.nrows(), k, |i, c| s[(i, c)] - 1e3);
        brute_ranks(&ss, &ts, &truth)
    };
    assert_eq!(
        true_ranks(ss.as_ref(), ts.as_ref(), &truth).unwrap(),
        rows_one
    );
}

#[test]
fn nan_rows_never_win_and_degenerate_shapes_are_answered() {
    let t = Mat::from_fn(
        5,
        2,
        |j, c| {
            if j == 1 {
                f64::NAN
            } else {
                (j * 2 + c) as f64
            }
        },
    );
    // Query 0 sits on the NaN row's index neighbour; query 1 is NaN itself (no target wins: 0).
    let s = Mat::from_fn(2, 2, |i, c| if i == 1 { f64::NAN } else { (2 + c) as f64 });
    assert_eq!(
        nearest_neighbours(s.as_ref(), t.as_ref()).unwrap(),
        vec![0, 0]
    );
    // Ranks: a NaN query or a NaN true target ranks last; NaN rows are never nearer.
    assert_eq!(
        true_ranks(s.as_ref(), t.as_ref(), &[(0, 1), (1, 0), (0, 4), (0, 2)]).unwrap(),
        vec![5, 5, 4, 1]
    );
    assert_ranks(
        &s,
        &t,
        &[(0, 1), (1, 0), (0, 4), (0, 0), (0, 2)],
        "NaN rows",
    );
    let s = Mat::from_fn(1, 2, |_, c| (2 + c) as f64 + 0.1);
    let near = nearest_neighbours(s.as_ref(), t.as_ref()).unwrap();
    assert_eq!(near, brute(&s, &t));
    assert!(true_ranks(s.as_ref(), t.as_ref(), &[(0, 5)]).is_err());
    // Zero columns: every target is at distance 0, the first wins.
    let (s0, t0) = (Mat::<f64>::zeros(3, 0), Mat::<f64>::zeros(4, 0));
    assert_eq!(
        nearest_neighbours(s0.as_ref(), t0.as_ref()).unwrap(),
        vec![0; 3]
    );
    // No source rows: no answers; no target rows: an error, not index 0.
    assert!(
        nearest_neighbours(Mat::<f64>::zeros(0, 2).as_ref(), t.as_ref())
            .unwrap()
            .is_empty()
    );
    assert!(nearest_neighbours(s.as_ref(), Mat::<f64>::zeros(0, 2).as_ref()).is_err());
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(24))]
    #[test]
    fn screened_nearest_neighbours_equal_brute_force(
        seed in 0u64..1_000_000,
        k in 1usize..70,
        dup in 0usize..4,
        scale_exp in -20i32..20,
    ) {
        let mut state = seed.wrapping_add(1);
        let mut rnd = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let scale = 10f64.powi(scale_exp);
        let mut t = Mat::from_fn(257, k, |_, _| scale * rnd());
        // Some rows duplicated or moved by a few ulps of f32, so that the screen keeps several.
        for j in (0..257).step_by(5 + dup) {
            let src = (j * 13 + 1) % 257;
            for c in 0..k {
                t[(j, c)] = t[(src, c)] * (1.0 + dup as f64 * 1e-9);
            }
        }
        let s = Mat::from_fn(65, k, |i, c| {
            if i % 4 == 0 { t[((i * 29) % 257, c)] } else { scale * rnd() }
        });
        proptest::prop_assert_eq!(nearest_neighbours(s.as_ref(), t.as_ref()).unwrap(), brute(&s, &t));
        // Each query's true target: its own copy, a duplicated row or any row.
        let truth: Vec<(usize, usize)> = (0..65)
            .map(|i| (i, [(i * 29) % 257, (i * 5 * (5 + dup)) % 257, (i * 71) % 257][i % 3]))
            .collect();
        let ranks = true_ranks(s.as_ref(), t.as_ref(), &truth).unwrap();
        proptest::prop_assert_eq!(ranks, brute_ranks(&s, &t, &truth));
    }
}
