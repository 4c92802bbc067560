//! An RGB raster with lines, rectangles, text and PNG output.

use std::path::Path;

use crate::error::VizError;
use crate::text;

/// An sRGB colour.
pub type Rgb = [u8; 3];

/// A width × height RGB image, row-major from the top-left corner.
///
/// ```
/// use asmw_viz::Canvas;
/// let mut c = Canvas::new(40, 20, [255, 255, 255]);
/// c.line((0.0, 0.0), (39.0, 19.0), [0, 0, 0], 1.0, None);
/// c.text(2, 2, "a", [255, 0, 0], 1);
/// let png = c.encode_png().unwrap();
/// assert_eq!(&png[1..4], b"PNG");
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Canvas {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Pixels, row-major.
    pub pixels: Vec<Rgb>,
}

impl Canvas {
    /// A canvas filled with `background`.
    pub fn new(width: u32, height: u32, background: Rgb) -> Canvas {
        Canvas {
            width,
            height,
            pixels: vec![background; width as usize * height as usize],
        }
    }

    /// The pixel at (x, y).
    pub fn get(&self, x: u32, y: u32) -> Rgb {
        self.pixels[(y * self.width + x) as usize]
    }

    /// Sets a pixel; outside the canvas nothing happens.
    pub fn set(&mut self, x: i64, y: i64, c: Rgb) {
        if x >= 0 && y >= 0 && (x as u32) < self.width && (y as u32) < self.height {
            self.pixels[(y as u32 * self.width + x as u32) as usize] = c;
        }
    }

    /// Fills the rectangle [x0, x1) × [y0, y1) (clipped).
    pub fn fill_rect(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, c: Rgb) {
        for y in y0.max(0)..y1.min(self.height as i64) {
            for x in x0.max(0)..x1.min(self.width as i64) {
                self.set(x, y, c);
            }
        }
    }

    /// A line of the given width; `dash = Some((on, off))` in pixels draws it dashed.
    pub fn line(
        &mut self,
        a: (f64, f64),
        b: (f64, f64),
        c: Rgb,
        width: f64,
        dash: Option<(f64, f64)>,
    ) {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len = (dx * dx + dy * dy).sqrt();
        let steps = (len * 2.0).ceil().max(1.0) as usize;
        let r = (width / 2.0).max(0.5);
        let ri = r.ceil() as i64;
        for s in 0..=steps {
            let t = s as f64 / steps as f64;
            if let Some((on, off)) = dash {
                if (t * len) % (on + off) > on {
                    continue;
                }
            }
            let (x, y) = (a.0 + t * dx, a.1 + t * dy);
            for oy in -ri..=ri {
                for ox in -ri..=ri {
                    let (px, py) = (x.round() as i64 + ox, y.round() as i64 + oy);
                    let (ex, ey) = (px as f64 - x, py as f64 - y);
                    if ex * ex + ey * ey <= r * r + 0.25 {
                        self.set(px, py, c);
                    }
                }
            }
        }
    }

    /// Text with its top-left corner at (x, y), each glyph pixel drawn as a scale × scale block.
    pub fn text(&mut self, x: i64, y: i64, s: &str, c: Rgb, scale: u32) {
        let k = scale.max(1) as i64;
        for (i, ch) in s.chars().enumerate() {
            let g = text::glyph(ch);
            for (row, bits) in g.iter().enumerate() {
                for col in 0..8 {
                    if bits >> col & 1 == 1 {
                        let (px, py) = (x + (i as i64 * 8 + col) * k, y + row as i64 * k);
                        self.fill_rect(px, py, px + k, py + k, c);
                    }
                }
            }
        }
    }

    /// Width in pixels of `s` drawn at `scale`.
    pub fn text_width(s: &str, scale: u32) -> u32 {
        text::width(s, scale.max(1))
    }

    /// Canvases side by side (top-aligned, padded with `background`).
    pub fn hstack(parts: &[Canvas], background: Rgb) -> Canvas {
        let w = parts.iter().map(|p| p.width).sum();
        let h = parts.iter().map(|p| p.height).max().unwrap_or(0);
        let mut out = Canvas::new(w, h, background);
        let mut x0 = 0;
        for p in parts {
            for y in 0..p.height {
                for x in 0..p.width {
                    out.pixels[(y * w + x0 + x) as usize] = p.get(x, y);
                }
            }
            x0 += p.width;
        }
        out
    }

    /// Canvases one above the other (left-aligned, padded with `background`).
    pub fn vstack(parts: &[Canvas], background: Rgb) -> Canvas {
        let w = parts.iter().map(|p| p.width).max().unwrap_or(0);
        let h = parts.iter().map(|p| p.height).sum();
        let mut out = Canvas::new(w, h, background);
        let mut y0 = 0;
        for p in parts {
            for y in 0..p.height {
                for x in 0..p.width {
                    out.pixels[((y0 + y) * w + x) as usize] = p.get(x, y);
                }
            }
            y0 += p.height;
        }
        out
    }

    /// The image as PNG bytes (8-bit RGB).
    pub fn encode_png(&self) -> Result<Vec<u8>, VizError> {
        if self.width == 0 || self.height == 0 {
            return Err(VizError::Invalid("an empty canvas has no PNG".into()));
        }
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, self.width, self.height);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let mut w = enc
                .write_header()
                .map_err(|e| VizError::Png(e.to_string()))?;
            let data: Vec<u8> = self.pixels.iter().flatten().copied().collect();
            w.write_image_data(&data)
                .map_err(|e| VizError::Png(e.to_string()))?;
        }
        Ok(out)
    }

    /// Writes the image as a PNG file.
    pub fn write_png(&self, path: impl AsRef<Path>) -> Result<(), VizError> {
        let path = path.as_ref();
        std::fs::write(path, self.encode_png()?).map_err(|e| VizError::Io {
            path: path.to_path_buf(),
            message: e.to_string(),
        })
    }
}
