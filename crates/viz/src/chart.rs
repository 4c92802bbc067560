//! Line charts (CMC, ROC, CQC curves): axes with round ticks, a grid, a legend, solid or dashed
//! series; the same layout drawn to PNG or SVG.

use crate::canvas::{Canvas, Rgb};
use crate::error::VizError;
use crate::surface::{Anchor, Surface, Svg};

/// One curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text.
    pub name: String,
    /// Points (x, y), drawn in order.
    pub points: Vec<(f64, f64)>,
    /// Line colour.
    pub color: Rgb,
    /// Dashed instead of solid.
    pub dashed: bool,
}

/// A chart with linear axes.
///
/// ```
/// use asmw_viz::{LineChart, Series};
/// let chart = LineChart {
///     title: "CQC".into(),
///     x_label: "geodesic error".into(),
///     y_label: "% correct".into(),
///     x_range: (0.0, 0.25),
///     y_range: (0.0, 1.0),
///     series: vec![Series {
///         name: "ASMWD".into(),
///         points: vec![(0.0, 0.0), (0.1, 0.7), (0.25, 0.95)],
///         color: [200, 0, 0],
///         dashed: false,
///     }],
/// };
/// let png = chart.png(480, 360).unwrap();
/// assert_eq!((png.width, png.height), (480, 360));
/// assert!(chart.svg(480, 360).unwrap().contains("ASMWD"));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct LineChart {
    /// Title above the plot.
    pub title: String,
    /// Horizontal axis label.
    pub x_label: String,
    /// Vertical axis label (written above the axis).
    pub y_label: String,
    /// Horizontal range.
    pub x_range: (f64, f64),
    /// Vertical range.
    pub y_range: (f64, f64),
    /// Curves.
    pub series: Vec<Series>,
}

const INK: Rgb = [30, 30, 30];
const GRID: Rgb = [225, 225, 225];
const WHITE: Rgb = [255, 255, 255];

/// Round tick positions covering [lo, hi]: steps of 1, 2 or 5 × 10^k, about `target` of them.
fn ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    let raw = (hi - lo) / target.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last).map(|i| i as f64 * step).collect()
}

fn label(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.to_string()
    }
}

/// The chart's regions in pixels (plot rectangle, legend from `right`) and its texts as drawn.
struct Layout {
    left: f64,
    right: f64,
    top: f64,
    bottom: f64,
    title: String,
    y_label: String,
    x_label: String,
    /// Legend names, shortened to the legend's width.
    names: Vec<String>,
    /// How many series the legend has rows for.
    shown: usize,
}

/// `s` shortened with ".." to at most `room` pixels at `scale` (empty when not even that fits).
fn fit(s: &str, room: f64, scale: u32) -> String {
    if Canvas::text_width(s, scale) as f64 <= room {
        return s.to_string();
    }
    let glyph = (8 * scale.max(1)) as f64;
    let keep = (room / glyph).floor() as usize;
    if keep < 3 {
        return String::new();
    }
    let mut out: String = s.chars().take(keep - 2).collect();
    out.push_str("..");
    out
}

impl LineChart {
    fn check(&self, width: u32, height: u32) -> Result<(), VizError> {
        let ok = |r: (f64, f64)| r.0.is_finite() && r.1.is_finite() && r.1 > r.0;
        if width < 200 || height < 150 {
            return Err(VizError::Invalid(format!(
                "chart of {width}×{height} pixels: at least 200×150 needed"
            )));
        }
        if !ok(self.x_range) || !ok(self.y_range) {
            return Err(VizError::Invalid(format!(
                "chart ranges must be finite and increasing: x {:?}, y {:?}",
                self.x_range, self.y_range
            )));
        }
        Ok(())
    }

    /// Where everything goes: the legend takes at most 35 % of the width and the rows that fit,
    /// texts are shortened to the room they have.
    fn layout(&self, width: u32, height: u32) -> Layout {
        let (w, h) = (width as f64, height as f64);
        let legend_room = (0.35 * w).floor();
        let names: Vec<String> = self
            .series
            .iter()
            .map(|x| fit(&x.name, legend_room - 44.0, 1))
            .collect();
        let legend_w = names
            .iter()
            .map(|n| Canvas::text_width(n, 1) as f64)
            .fold(0.0, f64::max)
            + 44.0;
        let (left, right, top, bottom) = (56.0, w - legend_w - 12.0, 40.0, h - 40.0);
        // Rows 18 pixels apart from top + 10; the last row says how many did not fit.
        let rows = ((bottom - top - 10.0) / 18.0).floor().max(1.0) as usize + 1;
        let shown = if names.len() <= rows {
            names.len()
        } else {
            rows - 1
        };
        Layout {
            left,
            right,
            top,
            bottom,
            title: fit(&self.title, w - 8.0, 2),
            y_label: fit(&self.y_label, w - left - 4.0, 1),
            x_label: fit(&self.x_label, right - left, 1),
            names,
            shown,
        }
    }

    fn draw(&self, s: &mut dyn Surface, width: u32, height: u32) {
        let l = self.layout(width, height);
        let (left, right, top, bottom) = (l.left, l.right, l.top, l.bottom);
        let (x0, x1) = self.x_range;
        let (y0, y1) = self.y_range;
        let px = |x: f64| left + (x.clamp(x0, x1) - x0) / (x1 - x0) * (right - left);
        let py = |y: f64| bottom - (y.clamp(y0, y1) - y0) / (y1 - y0) * (bottom - top);
        for t in ticks(x0, x1, 6) {
            s.line((px(t), top), (px(t), bottom), GRID, 1.0, false);
            s.line((px(t), bottom), (px(t), bottom + 4.0), INK, 1.0, false);
            s.text(px(t), bottom + 12.0, &label(t), INK, Anchor::Middle, 1);
        }
        for t in ticks(y0, y1, 5) {
            s.line((left, py(t)), (right, py(t)), GRID, 1.0, false);
            s.line((left - 4.0, py(t)), (left, py(t)), INK, 1.0, false);
            s.text(left - 7.0, py(t), &label(t), INK, Anchor::End, 1);
        }
        s.line((left, bottom), (right, bottom), INK, 1.0, false);
        s.line((left, top), (left, bottom), INK, 1.0, false);
        s.text(width as f64 / 2.0, 13.0, &l.title, INK, Anchor::Middle, 2);
        s.text(left, top - 10.0, &l.y_label, INK, Anchor::Start, 1);
        s.text(
            (left + right) / 2.0,
            bottom + 28.0,
            &l.x_label,
            INK,
            Anchor::Middle,
            1,
        );
        let lx = right + 14.0;
        for (i, series) in self.series.iter().enumerate() {
            for w in series.points.windows(2) {
                s.line(
                    (px(w[0].0), py(w[0].1)),
                    (px(w[1].0), py(w[1].1)),
                    series.color,
                    2.0,
                    series.dashed,
                );
            }
            if i < l.shown {
                let ly = top + 10.0 + 18.0 * i as f64;
                s.line((lx, ly), (lx + 24.0, ly), series.color, 2.0, series.dashed);
                s.text(lx + 30.0, ly, &l.names[i], INK, Anchor::Start, 1);
            }
        }
        if l.shown < self.series.len() {
            let ly = top + 10.0 + 18.0 * l.shown as f64;
            let more = fit(
                &format!("+{} more", self.series.len() - l.shown),
                width as f64 - lx - 4.0,
                1,
            );
            s.text(lx, ly, &more, INK, Anchor::Start, 1);
        }
    }

    /// The chart as a raster.
    pub fn png(&self, width: u32, height: u32) -> Result<Canvas, VizError> {
        self.check(width, height)?;
        let mut c = Canvas::new(width, height, WHITE);
        self.draw(&mut c, width, height);
        Ok(c)
    }

    /// The chart as an SVG document.
    pub fn svg(&self, width: u32, height: u32) -> Result<String, VizError> {
        self.check(width, height)?;
        let mut s = Svg::new(width, height, WHITE);
        self.draw(&mut s, width, height);
        Ok(s.finish())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_cover_the_range() {
        assert_eq!(
            ticks(0.0, 1.0, 5),
            vec![0.0, 0.2, 0.4, 0.6000000000000001, 0.8, 1.0]
        );
        let t = ticks(0.0, 0.25, 6);
        assert_eq!(t.len(), 6);
        assert!((t[1] - 0.05).abs() < 1e-12);
        assert_eq!(label(0.6000000000000001), "0.6");
        assert_eq!(ticks(1.0, 100.0, 5)[0], 20.0);
    }

    #[test]
    fn curves_land_where_their_values_say() {
        let chart = LineChart {
            title: "t".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            x_range: (0.0, 1.0),
            y_range: (0.0, 1.0),
            series: vec![Series {
                name: "a".into(),
                points: vec![(0.0, 0.5), (1.0, 0.5)],
                color: [255, 0, 0],
                dashed: false,
            }],
        };
        let c = chart.png(400, 300).unwrap();
        // y = 0.5 is halfway between top (40) and bottom (260): row 150.
        let legend_w = Canvas::text_width("a", 1) as f64 + 44.0;
        let right = 400.0 - legend_w - 12.0;
        let mid_x = ((56.0 + right) / 2.0) as u32;
        assert_eq!(c.get(mid_x, 150), [255, 0, 0]);
        assert_ne!(c.get(mid_x, 120), [255, 0, 0]);
        assert!(chart.png(10, 10).is_err());
        let bad = LineChart {
            x_range: (1.0, 1.0),
            ..chart.clone()
        };
        assert!(bad.svg(400, 300).is_err());
    }
}

#[cfg(test)]
mod layout {
    //! Layout bounds: every mark inside the picture, curves inside the plot rectangle, the legend
    //! clear of the plot, whatever the names, ranges and sizes.

    use super::*;

    type Point = (f64, f64);

    #[derive(Default)]
    struct Recorder {
        lines: Vec<(Point, Point, Rgb)>,
        /// (left, right, centre y, text)
        texts: Vec<(f64, f64, f64, String)>,
    }

    impl Surface for Recorder {
        fn line(&mut self, a: Point, b: Point, c: Rgb, _w: f64, _d: bool) {
            self.lines.push((a, b, c));
        }
        fn text(&mut self, x: f64, y: f64, s: &str, _c: Rgb, anchor: Anchor, scale: u32) {
            let w = Canvas::text_width(s, scale) as f64;
            let x0 = anchor.left(x, w);
            self.texts.push((x0, x0 + w, y, s.to_string()));
        }
    }

    fn chart(names: &[String], title: &str) -> LineChart {
        LineChart {
            title: title.into(),
            x_label: "geodesic error normalised by the square root of the area".into(),
            y_label: "fraction of correspondences within the error".into(),
            x_range: (0.0, 0.25),
            y_range: (0.0, 1.0),
            series: names
                .iter()
                .enumerate()
                .map(|(i, n)| Series {
                    name: n.clone(),
                    // Points beyond both ranges: the curve must be clipped to the plot.
                    points: vec![(-1.0, -0.5), (0.1, 0.5 + 0.01 * i as f64), (9.0, 3.0)],
                    color: [10 + i as u8, 0, 200],
                    dashed: i % 2 == 1,
                })
                .collect(),
        }
    }

    fn check(c: &LineChart, width: u32, height: u32) {
        let mut r = Recorder::default();
        c.draw(&mut r, width, height);
        let l = c.layout(width, height);
        let (w, h) = (width as f64, height as f64);
        let what = format!("{width}x{height}, {} series", c.series.len());
        let inside = |p: (f64, f64)| p.0 >= 0.0 && p.0 <= w && p.1 >= 0.0 && p.1 <= h;
        for (a, b, _) in &r.lines {
            assert!(inside(*a) && inside(*b), "{what}: line {a:?}-{b:?}");
        }
        for (x0, x1, y, s) in &r.texts {
            assert!(
                *x0 >= 0.0 && *x1 <= w && *y - 4.0 >= 0.0 && *y + 4.0 <= h,
                "{what}: text {s:?} at [{x0}, {x1}] x {y}"
            );
        }
        // The plot keeps most of the picture.
        assert!(
            l.right - l.left >= 0.3 * w && l.bottom - l.top >= 0.3 * h,
            "{what}: plot [{}, {}] x [{}, {}]",
            l.left,
            l.right,
            l.top,
            l.bottom
        );
        let in_plot =
            |p: (f64, f64)| p.0 >= l.left && p.0 <= l.right && p.1 >= l.top && p.1 <= l.bottom;
        for (i, s) in c.series.iter().enumerate() {
            let marks: Vec<_> = r.lines.iter().filter(|x| x.2 == s.color).collect();
            let curve = marks
                .iter()
                .filter(|x| in_plot(x.0) && in_plot(x.1))
                .count();
            let swatches = marks
                .iter()
                .filter(|x| x.0 .0 > l.right && x.1 .0 > l.right)
                .count();
            // Every segment is either in the plot or the legend's swatch; one swatch per row.
            assert_eq!(curve, s.points.len() - 1, "{what}: series {i} curve");
            assert_eq!(
                swatches,
                usize::from(i < l.shown),
                "{what}: series {i} swatch"
            );
            assert_eq!(marks.len(), curve + swatches, "{what}: series {i} strays");
        }
        // Legend texts are right of the plot and never overlap one another; the titles and
        // axis labels do not run into the legend or off the picture.
        let legend: Vec<_> = r
            .texts
            .iter()
            .filter(|t| l.names.contains(&t.3) || t.3.starts_with('+'))
            .collect();
        assert_eq!(
            legend.len(),
            l.shown + usize::from(l.shown < c.series.len()),
            "{what}"
        );
        for (a, b) in legend.iter().zip(legend.iter().skip(1)) {
            assert!(
                a.0 > l.right && b.2 - a.2 >= 9.0,
                "{what}: {:?} / {:?}",
                a.3,
                b.3
            );
        }
        let x_label = r.texts.iter().find(|t| t.3 == l.x_label).unwrap();
        assert!(
            x_label.1 <= l.right + 1e-9,
            "{what}: x label runs into the legend"
        );
    }

    #[test]
    fn marks_stay_inside_the_picture_and_curves_inside_the_plot() {
        let short: Vec<String> = ["ASMWD", "WKS", "HKS"].map(String::from).to_vec();
        check(&chart(&short, "CQC"), 480, 360);
        check(&chart(&short, "CQC"), 200, 150);
        let long: Vec<String> = (0..3)
            .map(|i| format!("ASMWD with every refinement and a very long legend name {i}"))
            .collect();
        check(&chart(&long, "CQC"), 400, 300);
        let title = "Cumulative quality curves on every pair of the collection, both directions";
        check(&chart(&short, title), 400, 300);
        let many: Vec<String> = (0..40).map(|i| format!("method {i}")).collect();
        check(&chart(&many, "CMC"), 480, 360);
    }
}
