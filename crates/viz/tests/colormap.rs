//! Colour maps: end points, monotone lightness where the map promises it, no jumps, and the
//! value scalings (signed around 0, saturation at a quantile of the range).

use asmw_viz::Colormap;

fn lightness(c: [u8; 3]) -> f64 {
    0.299 * c[0] as f64 + 0.587 * c[1] as f64 + 0.114 * c[2] as f64
}

fn samples(map: Colormap) -> Vec<[u8; 3]> {
    (0..=200).map(|i| map.map(i as f64 / 200.0)).collect()
}

#[test]
fn end_points_and_clamping() {
    let ends = [
        (Colormap::Jet, [0, 0, 160], [170, 0, 0]),
        (Colormap::Hot, [0, 0, 0], [255, 255, 255]),
        (Colormap::Grey, [235, 235, 235], [60, 60, 60]),
        (Colormap::Diverging, [30, 60, 170], [170, 20, 30]),
    ];
    for (map, lo, hi) in ends {
        assert_eq!(map.map(0.0), lo, "{map:?}");
        assert_eq!(map.map(1.0), hi, "{map:?}");
        // Outside [0, 1] clamps; NaN maps like 0.
        assert_eq!(map.map(-3.0), lo, "{map:?}");
        assert_eq!(map.map(7.0), hi, "{map:?}");
        assert_eq!(map.map(f64::NAN), lo, "{map:?}");
    }
    assert_eq!(Colormap::Diverging.map(0.5), [245, 245, 245]);
}

#[test]
fn lightness_is_monotone_where_the_map_promises_it_and_nothing_jumps() {
    let hot: Vec<f64> = samples(Colormap::Hot).into_iter().map(lightness).collect();
    assert!(
        hot.windows(2).all(|w| w[0] <= w[1] + 0.5),
        "Hot gets lighter"
    );
    let grey: Vec<f64> = samples(Colormap::Grey).into_iter().map(lightness).collect();
    assert!(
        grey.windows(2).all(|w| w[0] + 0.5 >= w[1]),
        "Grey gets darker"
    );
    let div: Vec<f64> = samples(Colormap::Diverging)
        .into_iter()
        .map(lightness)
        .collect();
    assert!(div[..=100].windows(2).all(|w| w[0] <= w[1] + 0.5));
    assert!(div[100..].windows(2).all(|w| w[0] + 0.5 >= w[1]));
    // Jet runs cold to hot: blue dominates the start, red the end.
    let (a, b) = (Colormap::Jet.map(0.0), Colormap::Jet.map(1.0));
    assert!(a[2] > a[0] && b[0] > b[2]);
    for map in [
        Colormap::Jet,
        Colormap::Hot,
        Colormap::Grey,
        Colormap::Diverging,
    ] {
        let s = samples(map);
        // 200 steps over at most 5 segments: no channel moves more than a few levels a step.
        for w in s.windows(2) {
            for k in 0..3 {
                assert!(
                    (w[0][k] as i32 - w[1][k] as i32).abs() <= 8,
                    "{map:?} jumps: {w:?}"
                );
            }
        }
    }
}

#[test]
fn signed_values_centre_on_zero_and_saturation_clips_the_range() {
    let m = Colormap::Diverging;
    let c = m.map_signed(&[-4.0, -2.0, 0.0, 2.0, 4.0, f64::NAN]);
    assert_eq!(c[0], m.map(0.0));
    assert_eq!(c[1], m.map(0.25));
    assert_eq!(c[2], m.map(0.5));
    assert_eq!(c[3], m.map(0.75));
    assert_eq!(c[4], m.map(1.0));
    // All zeros: the middle, not a division by zero.
    assert!(m.map_signed(&[0.0, 0.0]).iter().all(|&x| x == m.map(0.5)));
    // map_values: the minimum at 0, and with saturate = 0.1 everything past a tenth of the
    // range at the top.
    let v = [10.0, 11.0, 12.0, 20.0, 110.0];
    let j = Colormap::Jet;
    let c = j.map_values(&v, 0.1);
    assert_eq!(c[0], j.map(0.0));
    assert_eq!(c[1], j.map(0.1));
    assert_eq!(c[2], j.map(0.2));
    assert_eq!(c[3], j.map(1.0));
    assert_eq!(c[4], j.map(1.0));
    let c = j.map_values(&v, 1.0);
    assert_eq!(c[3], j.map(0.1));
    assert_eq!(c[4], j.map(1.0));
}
