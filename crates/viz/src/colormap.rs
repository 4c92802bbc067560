//! Colour maps from values to colours, and the position colouring used to show a
//! correspondence by colour transfer.

use asmw_mesh::TriMesh;

use crate::canvas::Rgb;

/// A map from [0, 1] to colours.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Colormap {
    /// Blue → cyan → yellow → red: cold for small values, hot for large ones.
    Jet,
    /// Black → red → yellow → white.
    Hot,
    /// Light grey → dark grey.
    Grey,
    /// Blue → white → red, for signed values centred on 0.5 (wavelets).
    Diverging,
}

fn lerp(a: Rgb, b: Rgb, t: f64) -> Rgb {
    std::array::from_fn(|k| (a[k] as f64 + (b[k] as f64 - a[k] as f64) * t).round() as u8)
}

fn piecewise(stops: &[Rgb], t: f64) -> Rgb {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let x = t * (stops.len() - 1) as f64;
    let i = (x.floor() as usize).min(stops.len() - 2);
    lerp(stops[i], stops[i + 1], x - i as f64)
}

impl Colormap {
    /// The colour of `t` (clamped to [0, 1]; NaN maps like 0).
    ///
    /// ```
    /// use asmw_viz::Colormap;
    /// assert_eq!(Colormap::Jet.map(0.0), [0, 0, 160]);
    /// assert_eq!(Colormap::Jet.map(1.0), [170, 0, 0]);
    /// assert_eq!(Colormap::Hot.map(2.0), [255, 255, 255]);
    /// ```
    pub fn map(self, t: f64) -> Rgb {
        match self {
            Colormap::Jet => piecewise(
                &[
                    [0, 0, 160],
                    [0, 90, 255],
                    [0, 220, 255],
                    [255, 230, 0],
                    [255, 60, 0],
                    [170, 0, 0],
                ],
                t,
            ),
            Colormap::Hot => {
                piecewise(&[[0, 0, 0], [230, 0, 0], [255, 210, 0], [255, 255, 255]], t)
            }
            Colormap::Grey => piecewise(&[[235, 235, 235], [60, 60, 60]], t),
            Colormap::Diverging => piecewise(
                &[
                    [30, 60, 170],
                    [120, 170, 230],
                    [245, 245, 245],
                    [235, 130, 100],
                    [170, 20, 30],
                ],
                t,
            ),
        }
    }

    /// Colours for signed values: 0 in the middle of the map, ±max|v| at its ends.
    ///
    /// ```
    /// use asmw_viz::Colormap;
    /// let c = Colormap::Diverging.map_signed(&[-2.0, 0.0, 1.0]);
    /// assert_eq!(c[1], [245, 245, 245]);
    /// assert_eq!(c[0], Colormap::Diverging.map(0.0));
    /// ```
    pub fn map_signed(self, values: &[f64]) -> Vec<Rgb> {
        let m = values
            .iter()
            .filter(|v| v.is_finite())
            .fold(0.0f64, |a, v| a.max(v.abs()))
            .max(f64::MIN_POSITIVE);
        values
            .iter()
            .map(|&v| self.map(0.5 + 0.5 * v / m))
            .collect()
    }

    /// Colours for values scaled to [0, 1] by their range, saturating at the `saturate` quantile
    /// of the range (1 = no saturation; the paper's Figure 4 uses 0.1).
    pub fn map_values(self, values: &[f64], saturate: f64) -> Vec<Rgb> {
        let finite = values.iter().copied().filter(|v| v.is_finite());
        let lo = finite.clone().fold(f64::INFINITY, f64::min);
        let hi = finite.fold(f64::NEG_INFINITY, f64::max);
        let span = ((hi - lo) * saturate.clamp(1e-6, 1.0)).max(f64::MIN_POSITIVE);
        values.iter().map(|&v| self.map((v - lo) / span)).collect()
    }
}

/// A colour per vertex from its position in the bounding box (x → red, y → green, z → blue), so
/// a map shown by colour transfer is smooth where the map is and scrambled where it is not.
pub fn position_colors(mesh: &TriMesh) -> Vec<Rgb> {
    let bb = mesh.bounding_box();
    mesh.positions()
        .iter()
        .map(|p| {
            std::array::from_fn(|k| {
                let span = (bb.max[k] - bb.min[k]).max(f64::MIN_POSITIVE);
                (40.0 + 215.0 * (p[k] - bb.min[k]) / span).round() as u8
            })
        })
        .collect()
}
