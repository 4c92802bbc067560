//! `asmw viz`: pictures of descriptors and maps — the paper's Figure 4 (descriptor distance from
//! a reference vertex) and a correspondence shown by colour transfer — as PNG (headless
//! rendering, several views side by side) or as PLY with per-vertex colours (for MeshLab).

use std::path::{Path, PathBuf};

use asmw_mesh::io::{write_ply, LoadedMesh, PlyEncoding};
use asmw_mesh::TriMesh;
use asmw_viz::{render_views, Canvas, Colormap, RenderOptions, Rgb, View};
use faer::Mat;
use serde_json::json;

use crate::options::{load_and_describe, DescriptorOpts};
use crate::{Ctx, Failure};

mod curves;
mod wavelet;

#[derive(clap::Subcommand, Debug)]
pub enum VizCommand {
    /// Descriptor distance from a reference vertex (the paper's Figure 4): cold near, hot far,
    /// saturated at the first 10%; with --target, the same descriptor's distances on a second
    /// shape and its nearest vertex in magenta.
    #[command(
        after_help = "Examples:\n  asmw viz distance a.off --vertex 412 --out fig.png\n  asmw viz distance a.off --vertex 412 --target b.off --out fig.png --width 1600 --height 500\n  asmw viz distance a.off --vertex 412 --out fig.ply   # per-vertex colours for MeshLab"
    )]
    Distance(DistanceArgs),
    /// A map shown by colour transfer: the source coloured by position, the target by the
    /// colours of the source vertices mapped onto it.
    #[command(
        after_help = "Example:\n  asmw match a.off b.off --out map.txt\n  asmw viz map a.off b.off map.txt --out map.png"
    )]
    Map(MapArgs),
    /// A wavelet Ψ_{αθ,t_j,m} (or the scaling function) centred at a vertex (the paper's Fig. 1);
    /// --grid renders three α × three θ × three scales.
    #[command(
        after_help = "Examples:\n  asmw viz wavelet a.off --vertex 412 --alpha 10 --theta 0.785 --scale 2 --out w.png\n  asmw viz wavelet a.off --vertex 412 --grid --out fig1.png"
    )]
    Wavelet(wavelet::WaveletArgs),
    /// Descriptor curves of points (the paper's Fig. 2): solid on the first shape of each pair,
    /// dashed on the second.
    #[command(
        after_help = "Examples:\n  asmw viz curves a.off 412 b.off 398 --out curves.png\n  asmw viz curves a.off 412 b.off 398 a.off 412 b.off 1201 --out curves.svg"
    )]
    Curves(curves::CurvesArgs),
}

#[derive(clap::Args, Debug)]
pub struct Picture {
    /// Output: .png (rendered) or .ply (per-vertex colours; a second shape goes to NAME.target.ply).
    #[arg(long)]
    pub out: PathBuf,
    /// Picture width in pixels (all views together; PNG only).
    #[arg(long, default_value_t = 800)]
    pub width: u32,
    /// Picture height in pixels (PNG only).
    #[arg(long, default_value_t = 500)]
    pub height: u32,
    /// Views per shape, evenly around the up axis starting from the front.
    #[arg(long, default_value_t = 2)]
    pub views: usize,
    /// The axis drawn upwards: x, y or z (or -x, -y, -z).
    #[arg(long, default_value = "y")]
    pub up: String,
    /// Print a machine-readable summary on stdout.
    #[arg(long)]
    pub json: bool,
}

#[derive(clap::Args, Debug)]
pub struct DistanceArgs {
    /// Mesh file.
    mesh: PathBuf,
    /// Reference vertex (file numbering, 0-based).
    #[arg(long)]
    vertex: usize,
    /// A second shape: colour it by distance to the reference's descriptor, mark its nearest.
    #[arg(long)]
    target: Option<PathBuf>,
    /// Fraction of the distance range where the colours saturate.
    #[arg(long, default_value_t = 0.1)]
    saturate: f64,
    #[command(flatten)]
    picture: Picture,
    #[command(flatten)]
    opts: DescriptorOpts,
}

#[derive(clap::Args, Debug)]
pub struct MapArgs {
    /// Source mesh.
    source: PathBuf,
    /// Target mesh.
    target: PathBuf,
    /// Map file: line v is the target vertex of source vertex v (as written by asmw match;
    /// NaN or -1 for none).
    map: PathBuf,
    /// The map's vertex numbers are 1-based.
    #[arg(long)]
    one_based: bool,
    #[command(flatten)]
    picture: Picture,
}

const REFERENCE: Rgb = [255, 255, 255];
const NEAREST: Rgb = [255, 0, 255];

pub(crate) enum Format {
    Png,
    Ply,
}

pub(crate) fn format(out: &Path) -> Result<Format, Failure> {
    match out
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("png") => Ok(Format::Png),
        Some("ply") => Ok(Format::Ply),
        _ => Err(Failure::input(format!(
            "{}: --out must end in .png or .ply",
            out.display()
        ))),
    }
}

fn up_axis(s: &str) -> Result<[f64; 3], Failure> {
    let (sign, axis) = match s.strip_prefix('-') {
        Some(a) => (-1.0, a),
        None => (1.0, s.strip_prefix('+').unwrap_or(s)),
    };
    let mut up = [0.0; 3];
    let k = match axis {
        "x" => 0,
        "y" => 1,
        "z" => 2,
        _ => {
            return Err(Failure::input(format!(
                "--up {s:?}: expected x, y, z, -x, -y or -z"
            )))
        }
    };
    up[k] = sign;
    Ok(up)
}

/// One shape's part of a picture.
pub(crate) struct Panel<'a> {
    pub mesh: &'a TriMesh,
    pub colors: Vec<Rgb>,
    pub markers: Vec<(usize, Rgb)>,
}

pub(crate) fn draw(p: &Picture, panels: &[Panel]) -> Result<Canvas, Failure> {
    let views = p.views.clamp(1, 12);
    let count = views * panels.len();
    if p.width < 16 * count as u32 || p.height < 16 || p.width > 8192 || p.height > 8192 {
        return Err(Failure::input(format!(
            "--width {} --height {}: {count} views need at least {}×16 pixels (at most 8192 a side)",
            p.width,
            p.height,
            16 * count
        )));
    }
    let up = up_axis(&p.up)?;
    let mut parts = Vec::new();
    let mut used = 0;
    for (i, panel) in panels.iter().enumerate() {
        // Widths add up to the requested width exactly.
        let w = (p.width as usize * (i + 1) / panels.len() - used) as u32;
        used += w as usize;
        let o = RenderOptions {
            width: w / views as u32,
            height: p.height,
            views: (0..views)
                .map(|v| View {
                    yaw: std::f64::consts::TAU * v as f64 / views as f64,
                    pitch: 0.15,
                })
                .collect(),
            up,
            markers: panel.markers.clone(),
            marker_radius: (p.height as f64 / 80.0).max(3.0),
            ..RenderOptions::default()
        };
        let img = render_views(panel.mesh, &panel.colors, &o)
            .map_err(|e| Failure::input(e.to_string()))?;
        // Pad the remainder of an uneven division.
        let pad = Canvas::new(w - img.width, p.height, o.background);
        parts.push(Canvas::hstack(&[img, pad], o.background));
    }
    Ok(Canvas::hstack(&parts, [255, 255, 255]))
}

pub(crate) fn save(p: &Picture, panels: &[Panel]) -> Result<Vec<String>, Failure> {
    let err = |e: asmw_viz::VizError| Failure::input(e.to_string());
    match format(&p.out)? {
        Format::Png => {
            draw(p, panels)?.write_png(&p.out).map_err(err)?;
            Ok(vec![p.out.display().to_string()])
        }
        Format::Ply => {
            let mut written = Vec::new();
            for (i, panel) in panels.iter().enumerate() {
                let path = if i == 0 {
                    p.out.clone()
                } else {
                    p.out.with_extension("target.ply")
                };
                let mut colors = panel.colors.clone();
                for &(v, c) in &panel.markers {
                    colors[v] = c;
                }
                write_ply(&path, panel.mesh, Some(&colors), PlyEncoding::Ascii)
                    .map_err(Failure::input)?;
                written.push(path.display().to_string());
            }
            Ok(written)
        }
    }
}

fn distances_to(row: &[f64], m: &Mat<f64>) -> Vec<f64> {
    (0..m.nrows())
        .map(|i| {
            (0..m.ncols())
                .map(|c| (m[(i, c)] - row[c]).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .collect()
}

pub fn run(cmd: &VizCommand, ctx: &Ctx) -> Result<(), Failure> {
    match cmd {
        VizCommand::Distance(a) => distance(a, ctx),
        VizCommand::Map(a) => map(a, ctx),
        VizCommand::Wavelet(a) => wavelet::run(a, ctx),
        VizCommand::Curves(a) => curves::run(a, ctx),
    }
}

fn distance(a: &DistanceArgs, ctx: &Ctx) -> Result<(), Failure> {
    format(&a.picture.out)?;
    if !(a.saturate > 0.0 && a.saturate <= 1.0) {
        return Err(Failure::input(format!(
            "--saturate {}: expected a fraction in (0, 1]",
            a.saturate
        )));
    }
    let cfg = a.opts.config()?;
    let resources = a.opts.resources(None)?;
    let src = load_and_describe(&a.mesh, &cfg, &resources)?;
    let v = src.mesh_vertex(&a.mesh, a.vertex)?;
    let d = &src.descriptor.values;
    let row: Vec<f64> = (0..d.ncols()).map(|c| d[(v, c)]).collect();
    let own = distances_to(&row, d);
    let mut panels = vec![Panel {
        mesh: &src.loaded.mesh,
        colors: Colormap::Jet.map_values(&own, a.saturate),
        markers: vec![(v, REFERENCE)],
    }];
    let tgt = match &a.target {
        Some(t) => Some(load_and_describe(t, &cfg, &resources)?),
        None => None,
    };
    let mut nearest = None;
    if let Some(t) = &tgt {
        let dt = distances_to(&row, &t.descriptor.values);
        let best = (0..dt.len())
            .min_by(|&i, &j| dt[i].total_cmp(&dt[j]))
            .unwrap_or(0);
        nearest = Some(t.file_vertex(best));
        panels.push(Panel {
            mesh: &t.loaded.mesh,
            colors: Colormap::Jet.map_values(&dt, a.saturate),
            markers: vec![(best, NEAREST)],
        });
    }
    let written = save(&a.picture, &panels)?;
    if a.picture.json {
        println!(
            "{}",
            json!({"mesh": a.mesh.display().to_string(), "vertex": a.vertex, "descriptor": cfg.kind.name(),
                   "target": a.target.as_ref().map(|t| t.display().to_string()),
                   "nearest_target_vertex": nearest, "written": written})
        );
    }
    if !ctx.quiet {
        eprintln!(
            "{}: {} distance from vertex {}{} -> {}",
            a.mesh.display(),
            cfg.kind.name(),
            a.vertex,
            nearest.map_or(String::new(), |n| format!(
                "; nearest on the target: vertex {n}"
            )),
            written.join(", ")
        );
    }
    Ok(())
}

/// Reads a map file: one target vertex per source vertex (NaN or a negative number for none).
fn read_map(
    path: &Path,
    one_based: bool,
    n_src: usize,
    n_tgt: usize,
) -> Result<Vec<Option<usize>>, Failure> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Failure::input(format!("{}: {e}", path.display())))?;
    let mut out = Vec::with_capacity(n_src);
    for (i, line) in text.lines().enumerate() {
        let s = line.trim();
        if s.is_empty() {
            continue;
        }
        let bad =
            |what: String| Failure::input(format!("{}: line {}: {what}", path.display(), i + 1));
        if s.eq_ignore_ascii_case("nan") || s.starts_with('-') {
            out.push(None);
            continue;
        }
        let v: usize = s
            .split_whitespace()
            .next()
            .and_then(|t| t.parse().ok())
            .ok_or_else(|| bad(format!("not a vertex number: {s:?}")))?;
        let v = if one_based {
            v.checked_sub(1)
                .ok_or_else(|| bad("0 in a 1-based map".into()))?
        } else {
            v
        };
        if v >= n_tgt {
            return Err(bad(format!(
                "target vertex {v} out of range: the target has {n_tgt} vertices"
            )));
        }
        out.push(Some(v));
    }
    if out.len() != n_src {
        return Err(Failure::input(format!(
            "{}: {} lines for a source of {n_src} vertices",
            path.display(),
            out.len()
        )));
    }
    Ok(out)
}

/// Colours pulled through a map: a target vertex takes the mean colour of the source vertices
/// mapped to it; vertices nothing maps to take their coloured neighbours' mean, ring by ring.
fn transfer(
    src_colors: &[Rgb],
    src: &LoadedMesh,
    tgt: &LoadedMesh,
    map: &[Option<usize>],
) -> Vec<Rgb> {
    let n = tgt.mesh.vertex_count();
    let mut sum = vec![[0.0f64; 3]; n];
    let mut count = vec![0usize; n];
    let src_file = src.report.file_to_mesh();
    let tgt_file = tgt.report.file_to_mesh();
    for (fv, m) in map.iter().enumerate() {
        let (Some(Some(s)), Some(t)) = (src_file.get(fv), m) else {
            continue;
        };
        let Some(Some(t)) = tgt_file.get(*t) else {
            continue;
        };
        let (s, t) = (*s as usize, *t as usize);
        for k in 0..3 {
            sum[t][k] += src_colors[s][k] as f64;
        }
        count[t] += 1;
    }
    let (offsets, neighbours) = tgt.mesh.vertex_adjacency();
    let mut frontier: Vec<usize> = (0..n).filter(|&v| count[v] == 0).collect();
    while !frontier.is_empty() {
        let mut next = Vec::new();
        let mut fills = Vec::new();
        for &v in &frontier {
            let (mut s, mut c) = ([0.0; 3], 0usize);
            for &u in &neighbours[offsets[v]..offsets[v + 1]] {
                let u = u as usize;
                if count[u] > 0 {
                    for k in 0..3 {
                        s[k] += sum[u][k] / count[u] as f64;
                    }
                    c += 1;
                }
            }
            if c > 0 {
                fills.push((v, s.map(|x| x / c as f64)));
            } else {
                next.push(v);
            }
        }
        if fills.is_empty() {
            break; // components nothing maps to stay grey
        }
        for (v, s) in fills {
            sum[v] = s;
            count[v] = 1;
        }
        frontier = next;
    }
    (0..n)
        .map(|v| {
            if count[v] == 0 {
                [128, 128, 128]
            } else {
                sum[v].map(|x| (x / count[v] as f64).round().clamp(0.0, 255.0) as u8)
            }
        })
        .collect()
}

fn map(a: &MapArgs, ctx: &Ctx) -> Result<(), Failure> {
    format(&a.picture.out)?;
    let src = crate::load_mesh(&a.source)?;
    let tgt = crate::load_mesh(&a.target)?;
    let m = read_map(
        &a.map,
        a.one_based,
        src.report.file_vertex_count,
        tgt.report.file_vertex_count,
    )?;
    let src_colors = asmw_viz::position_colors(&src.mesh);
    let tgt_colors = transfer(&src_colors, &src, &tgt, &m);
    let panels = [
        Panel {
            mesh: &src.mesh,
            colors: src_colors,
            markers: vec![],
        },
        Panel {
            mesh: &tgt.mesh,
            colors: tgt_colors,
            markers: vec![],
        },
    ];
    let written = save(&a.picture, &panels)?;
    let mapped = m.iter().filter(|x| x.is_some()).count();
    if a.picture.json {
        println!(
            "{}",
            json!({"source": a.source.display().to_string(), "target": a.target.display().to_string(),
                   "map": a.map.display().to_string(), "mapped_source_vertices": mapped, "written": written})
        );
    }
    if !ctx.quiet {
        eprintln!(
            "{} -> {}: {mapped} of {} source vertices mapped -> {}",
            a.source.display(),
            a.target.display(),
            m.len(),
            written.join(", ")
        );
    }
    Ok(())
}
