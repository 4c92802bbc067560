//! The drawing primitives a chart needs, implemented by the raster [`Canvas`] and by an SVG
//! document, so one layout serves both formats.

use crate::canvas::{Canvas, Rgb};

/// Horizontal text alignment at the anchor point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Anchor {
    Start,
    Middle,
    End,
}

impl Anchor {
    /// The left end of a text of width `w` anchored at `x`.
    pub(crate) fn left(self, x: f64, w: f64) -> f64 {
        match self {
            Anchor::Start => x,
            Anchor::Middle => x - w / 2.0,
            Anchor::End => x - w,
        }
    }
}

pub(crate) trait Surface {
    /// A straight line, solid or dashed.
    fn line(&mut self, a: (f64, f64), b: (f64, f64), c: Rgb, width: f64, dashed: bool);
    /// One line of text whose vertical centre is at `y`; `scale` 1 is the 8-pixel font.
    fn text(&mut self, x: f64, y: f64, s: &str, c: Rgb, anchor: Anchor, scale: u32);
}

const DASH: (f64, f64) = (7.0, 5.0);

impl Surface for Canvas {
    fn line(&mut self, a: (f64, f64), b: (f64, f64), c: Rgb, width: f64, dashed: bool) {
        Canvas::line(self, a, b, c, width, dashed.then_some(DASH));
    }

    fn text(&mut self, x: f64, y: f64, s: &str, c: Rgb, anchor: Anchor, scale: u32) {
        let x0 = anchor.left(x, Canvas::text_width(s, scale) as f64);
        Canvas::text(
            self,
            x0.round() as i64,
            (y - 4.0 * scale as f64).round() as i64,
            s,
            c,
            scale,
        );
    }
}

/// An SVG document being written.
pub(crate) struct Svg {
    pub body: String,
    width: u32,
    height: u32,
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn hex(c: Rgb) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

impl Svg {
    pub fn new(width: u32, height: u32, background: Rgb) -> Svg {
        Svg {
            body: format!(
                "<rect x=\"0\" y=\"0\" width=\"{width}\" height=\"{height}\" fill=\"{}\"/>\n",
                hex(background)
            ),
            width,
            height,
        }
    }

    pub fn finish(self) -> String {
        format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"monospace\">\n{}</svg>\n",
            self.body,
            w = self.width,
            h = self.height
        )
    }
}

impl Surface for Svg {
    fn line(&mut self, a: (f64, f64), b: (f64, f64), c: Rgb, width: f64, dashed: bool) {
        let dash = if dashed {
            format!(" stroke-dasharray=\"{} {}\"", DASH.0, DASH.1)
        } else {
            String::new()
        };
        self.body.push_str(&format!(
            "<line x1=\"{:.2}\" y1=\"{:.2}\" x2=\"{:.2}\" y2=\"{:.2}\" stroke=\"{}\" stroke-width=\"{width}\"{dash}/>\n",
            a.0,
            a.1,
            b.0,
            b.1,
            hex(c)
        ));
    }

    fn text(&mut self, x: f64, y: f64, s: &str, c: Rgb, anchor: Anchor, scale: u32) {
        let a = match anchor {
            Anchor::Start => "start",
            Anchor::Middle => "middle",
            Anchor::End => "end",
        };
        self.body.push_str(&format!(
            "<text x=\"{x:.1}\" y=\"{y:.1}\" fill=\"{}\" font-size=\"{}\" text-anchor=\"{a}\" dominant-baseline=\"central\">{}</text>\n",
            hex(c),
            13 * scale,
            escape(s)
        ));
    }
}
