//! Headless mesh rendering: orthographic views with a z-buffer, per-vertex colours interpolated
//! across triangles, smooth Lambert shading, markers on chosen vertices, several views side by
//! side. The camera frames the shape's bounding sphere, so any mesh fills its view.

use asmw_mesh::TriMesh;
use nalgebra::{Rotation3, Unit, Vector3};

use crate::canvas::{Canvas, Rgb};
use crate::error::VizError;

/// A view direction: turn about the up axis, then tilt towards it (radians).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// Turn about the up axis (0 looks at the +z side).
    pub yaw: f64,
    /// Tilt (positive looks from above).
    pub pitch: f64,
}

impl View {
    /// Front (+z side), back, left and right views, slightly from above.
    pub fn around() -> Vec<View> {
        [0.0, 90.0, 180.0, 270.0]
            .iter()
            .map(|d: &f64| View {
                yaw: d.to_radians(),
                pitch: 10f64.to_radians(),
            })
            .collect()
    }
}

/// The camera of one view: an orthographic projection framing a sphere.
#[derive(Debug, Clone, Copy)]
pub struct Camera {
    rotation: Rotation3<f64>,
    centre: Vector3<f64>,
    scale: f64,
    width: u32,
    height: u32,
}

impl Camera {
    /// A camera for `view` of `mesh` with `up` as the screen's vertical.
    pub fn framing(mesh: &TriMesh, view: View, up: [f64; 3], width: u32, height: u32) -> Camera {
        let bb = mesh.bounding_box();
        let centre = Vector3::from(std::array::from_fn(|k| (bb.min[k] + bb.max[k]) / 2.0));
        let radius = mesh
            .positions()
            .iter()
            .map(|p| (Vector3::from(*p) - centre).norm())
            .fold(0.0, f64::max)
            .max(f64::MIN_POSITIVE);
        // World up → screen y, then yaw about it and pitch about screen x.
        let up = Vector3::from(up);
        let align = Rotation3::rotation_between(&up, &Vector3::y()).unwrap_or_else(|| {
            Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
        });
        let yaw = Rotation3::from_axis_angle(&Vector3::y_axis(), -view.yaw);
        let pitch = Rotation3::from_axis_angle(&Unit::new_normalize(Vector3::x()), view.pitch);
        Camera {
            rotation: pitch * yaw * align,
            centre,
            scale: 0.95 * width.min(height) as f64 / (2.0 * radius),
            width,
            height,
        }
    }

    /// Screen position (pixels, y down) and depth (larger is nearer) of a point.
    pub fn project(&self, p: [f64; 3]) -> (f64, f64, f64) {
        let q = self.rotation * (Vector3::from(p) - self.centre);
        (
            self.width as f64 / 2.0 + q.x * self.scale,
            self.height as f64 / 2.0 - q.y * self.scale,
            q.z,
        )
    }

    fn direction(&self, n: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * n
    }
}

/// What to draw.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderOptions {
    /// Size of each view in pixels.
    pub width: u32,
    /// Size of each view in pixels.
    pub height: u32,
    /// The views, drawn left to right.
    pub views: Vec<View>,
    /// The world direction drawn upwards.
    pub up: [f64; 3],
    /// Background colour.
    pub background: Rgb,
    /// Vertices marked by a disc of the given colour (drawn on top where the vertex faces the
    /// camera).
    pub markers: Vec<(usize, Rgb)>,
    /// Marker radius in pixels.
    pub marker_radius: f64,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            width: 400,
            height: 500,
            views: vec![
                View {
                    yaw: 0.0,
                    pitch: 0.15,
                },
                View {
                    yaw: std::f64::consts::PI,
                    pitch: 0.15,
                },
            ],
            up: [0.0, 1.0, 0.0],
            background: [255, 255, 255],
            markers: Vec::new(),
            marker_radius: 6.0,
        }
    }
}

/// One view of a mesh with per-vertex colours.
fn render_one(mesh: &TriMesh, colors: &[Rgb], cam: &Camera, o: &RenderOptions) -> Canvas {
    let (w, h) = (o.width, o.height);
    let mut canvas = Canvas::new(w, h, o.background);
    let mut depth = vec![f64::NEG_INFINITY; (w * h) as usize];
    let screen: Vec<(f64, f64, f64)> = mesh.positions().iter().map(|&p| cam.project(p)).collect();
    let normals: Vec<Vector3<f64>> = mesh
        .vertex_normals()
        .iter()
        .map(|n| cam.direction(n))
        .collect();
    let light = Vector3::new(-0.3, 0.4, 1.0).normalize();
    for t in mesh.triangles() {
        let [a, b, c] = t.map(|v| v as usize);
        let (pa, pb, pc) = (screen[a], screen[b], screen[c]);
        let area = (pb.0 - pa.0) * (pc.1 - pa.1) - (pb.1 - pa.1) * (pc.0 - pa.0);
        if area.abs() < 1e-12 {
            continue;
        }
        let x0 = pa.0.min(pb.0).min(pc.0).floor().max(0.0) as u32;
        let x1 = (pa.0.max(pb.0).max(pc.0).ceil() as i64).min(w as i64 - 1);
        let y0 = pa.1.min(pb.1).min(pc.1).floor().max(0.0) as u32;
        let y1 = (pa.1.max(pb.1).max(pc.1).ceil() as i64).min(h as i64 - 1);
        if x1 < 0 || y1 < 0 {
            continue;
        }
        for y in y0..=y1 as u32 {
            for x in x0..=x1 as u32 {
                let (fx, fy) = (x as f64 + 0.5, y as f64 + 0.5);
                let wa = ((pb.0 - fx) * (pc.1 - fy) - (pb.1 - fy) * (pc.0 - fx)) / area;
                let wb = ((pc.0 - fx) * (pa.1 - fy) - (pc.1 - fy) * (pa.0 - fx)) / area;
                let wc = 1.0 - wa - wb;
                if wa < -1e-9 || wb < -1e-9 || wc < -1e-9 {
                    continue;
                }
                let z = wa * pa.2 + wb * pb.2 + wc * pc.2;
                let i = (y * w + x) as usize;
                if z <= depth[i] {
                    continue;
                }
                depth[i] = z;
                let n = (wa * normals[a] + wb * normals[b] + wc * normals[c]).normalize();
                let shade = 0.35 + 0.65 * n.dot(&light).abs();
                let col: Rgb = std::array::from_fn(|k| {
                    let v = wa * colors[a][k] as f64
                        + wb * colors[b][k] as f64
                        + wc * colors[c][k] as f64;
                    (v * shade).round().clamp(0.0, 255.0) as u8
                });
                canvas.pixels[i] = col;
            }
        }
    }
    for &(v, c) in &o.markers {
        if v >= screen.len() || normals[v].z < 0.0 {
            continue;
        }
        let (x, y, _) = screen[v];
        let r = o.marker_radius;
        let ri = r.ceil() as i64 + 1;
        for dy in -ri..=ri {
            for dx in -ri..=ri {
                let d = ((dx * dx + dy * dy) as f64).sqrt();
                let (px, py) = (x.round() as i64 + dx, y.round() as i64 + dy);
                if d <= r {
                    canvas.set(px, py, c);
                } else if d <= r + 1.5 {
                    canvas.set(px, py, [0, 0, 0]);
                }
            }
        }
    }
    canvas
}

/// Renders `mesh` coloured per vertex in each of `opts.views`, side by side.
///
/// ```
/// use asmw_viz::{render_views, RenderOptions};
/// let mesh = asmw_mesh::primitives::icosphere(2, 1.0).unwrap();
/// let colors = vec![[200, 200, 200]; mesh.vertex_count()];
/// let img = render_views(&mesh, &colors, &RenderOptions::default()).unwrap();
/// assert_eq!((img.width, img.height), (800, 500));
/// ```
pub fn render_views(
    mesh: &TriMesh,
    colors: &[Rgb],
    opts: &RenderOptions,
) -> Result<Canvas, VizError> {
    if colors.len() != mesh.vertex_count() {
        return Err(VizError::Invalid(format!(
            "{} colours for {} vertices",
            colors.len(),
            mesh.vertex_count()
        )));
    }
    if opts.width < 16 || opts.height < 16 || opts.width > 8192 || opts.height > 8192 {
        return Err(VizError::Invalid(format!(
            "view size {}×{}: each side must be 16–8192 pixels",
            opts.width, opts.height
        )));
    }
    if opts.views.is_empty() {
        return Err(VizError::Invalid("no views to render".into()));
    }
    let parts: Vec<Canvas> = opts
        .views
        .iter()
        .map(|&v| {
            let cam = Camera::framing(mesh, v, opts.up, opts.width, opts.height);
            render_one(mesh, colors, &cam, opts)
        })
        .collect();
    Ok(Canvas::hstack(&parts, opts.background))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sphere_fills_the_middle_and_is_lit_from_the_front() {
        let mesh = asmw_mesh::primitives::icosphere(3, 1.0).unwrap();
        let colors = vec![[255, 255, 255]; mesh.vertex_count()];
        let o = RenderOptions {
            width: 100,
            height: 100,
            views: vec![View {
                yaw: 0.0,
                pitch: 0.0,
            }],
            ..Default::default()
        };
        let img = render_views(&mesh, &colors, &o).unwrap();
        let centre = img.get(50, 50);
        assert!(centre[0] > 180 && centre != [255, 255, 255], "{centre:?}");
        assert_eq!(img.get(1, 1), [255, 255, 255], "corner is background");
        // The silhouette: radius 0.95 · 50 px.
        assert_ne!(img.get(50, 50 - 44), [255, 255, 255]);
        assert_eq!(img.get(50, 50 - 49), [255, 255, 255]);
        assert!(render_views(&mesh, &colors[1..], &o).is_err());
    }

    #[test]
    fn the_z_buffer_keeps_the_nearer_surface() {
        // Two squares facing the camera, the red one in front of the blue one.
        let p = vec![
            [-1.0, -1.0, 0.0],
            [1.0, -1.0, 0.0],
            [1.0, 1.0, 0.0],
            [-1.0, 1.0, 0.0],
            [-0.5, -0.5, 0.5],
            [0.5, -0.5, 0.5],
            [0.5, 0.5, 0.5],
            [-0.5, 0.5, 0.5],
        ];
        let t = vec![[4, 5, 6], [4, 6, 7], [0, 1, 2], [0, 2, 3]];
        let mesh = TriMesh::new(p, t).unwrap();
        let mut colors = vec![[0, 0, 255]; 4];
        colors.extend([[255, 0, 0]; 4]);
        let o = RenderOptions {
            width: 64,
            height: 64,
            views: vec![View {
                yaw: 0.0,
                pitch: 0.0,
            }],
            ..Default::default()
        };
        let img = render_views(&mesh, &colors, &o).unwrap();
        let c = img.get(32, 32);
        assert!(c[0] > 0 && c[2] == 0, "{c:?}");
        let edge = img.get(32, 12);
        assert!(edge[2] > 0 && edge[0] == 0, "{edge:?}");
    }
}
