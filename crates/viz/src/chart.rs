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

    fn draw(&self, s: &mut dyn Surface, width: u32, height: u32) {
        let legend_w = self
            .series
            .iter()
            .map(|x| Canvas::text_width(&x.name, 1) as f64)
            .fold(0.0, f64::max)
            + 44.0;
        let (left, right, top, bottom) = (
            56.0,
            width as f64 - legend_w - 12.0,
            40.0,
            height as f64 - 40.0,
        );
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
        s.text(
            width as f64 / 2.0,
            13.0,
            &self.title,
            INK,
            Anchor::Middle,
            2,
        );
        s.text(left, top - 10.0, &self.y_label, INK, Anchor::Start, 1);
        s.text(
            (left + right) / 2.0,
            bottom + 28.0,
            &self.x_label,
            INK,
            Anchor::Middle,
            1,
        );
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
            let ly = top + 10.0 + 18.0 * i as f64;
            let lx = right + 14.0;
            s.line((lx, ly), (lx + 24.0, ly), series.color, 2.0, series.dashed);
            s.text(lx + 30.0, ly, &series.name, INK, Anchor::Start, 1);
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
