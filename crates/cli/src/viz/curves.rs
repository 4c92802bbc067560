//! `asmw viz curves`: descriptor curves of chosen points (the paper's Fig. 2) — value against
//! dimension, solid on the first shape of each pair and dashed on the second, one colour a pair.

use std::collections::HashMap;
use std::path::PathBuf;

use asmw_viz::{LineChart, Series};
use serde_json::json;

use crate::options::{load_and_describe, Described, DescriptorOpts};
use crate::{Ctx, Failure};

#[derive(clap::Args, Debug)]
pub struct CurvesArgs {
    /// Pairs of points: MESH1 I1 MESH2 I2 [MESH1 I1 MESH2 I2 …] (file numbering, 0-based).
    #[arg(required = true, num_args = 4..)]
    points: Vec<String>,
    /// Output: .png or .svg.
    #[arg(long)]
    out: PathBuf,
    /// Picture width in pixels.
    #[arg(long, default_value_t = 800)]
    width: u32,
    /// Picture height in pixels.
    #[arg(long, default_value_t = 450)]
    height: u32,
    /// Print a machine-readable summary on stdout.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    opts: DescriptorOpts,
}

const COLOURS: [[u8; 3]; 6] = [
    [215, 25, 28],
    [40, 90, 200],
    [30, 150, 60],
    [240, 130, 0],
    [130, 60, 170],
    [0, 150, 150],
];

pub fn run(a: &CurvesArgs, ctx: &Ctx) -> Result<(), Failure> {
    let svg = match a
        .out
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("png") => false,
        Some("svg") => true,
        _ => {
            return Err(Failure::input(format!(
                "{}: --out must end in .png or .svg",
                a.out.display()
            )))
        }
    };
    if a.points.len() % 4 != 0 {
        return Err(Failure::input(format!(
            "{} point arguments: give MESH1 I1 MESH2 I2 groups of four",
            a.points.len()
        )));
    }
    let cfg = a.opts.config()?;
    let resources = a.opts.resources(None)?;
    let mut shapes: HashMap<String, Described> = HashMap::new();
    let mut series = Vec::new();
    let mut summary = Vec::new();
    for (g, group) in a.points.chunks(4).enumerate() {
        for (side, (mesh, vertex)) in [(&group[0], &group[1]), (&group[2], &group[3])]
            .into_iter()
            .enumerate()
        {
            let fv: usize = vertex.parse().map_err(|_| {
                Failure::input(format!("{vertex:?} after {mesh}: expected a vertex number"))
            })?;
            if !shapes.contains_key(mesh) {
                let d = load_and_describe(std::path::Path::new(mesh), &cfg, &resources)?;
                shapes.insert(mesh.clone(), d);
            }
            let d = &shapes[mesh];
            let v = d.mesh_vertex(std::path::Path::new(mesh), fv)?;
            let values = &d.descriptor.values;
            let points: Vec<(f64, f64)> = (0..values.ncols())
                .map(|c| ((c + 1) as f64, values[(v, c)]))
                .collect();
            let name = std::path::Path::new(mesh)
                .file_stem()
                .map_or(mesh.clone(), |s| s.to_string_lossy().to_string());
            summary.push(json!({"mesh": mesh, "vertex": fv, "values": points.iter().map(|p| p.1).collect::<Vec<_>>()}));
            series.push(Series {
                name: format!("{name}:{fv}"),
                points,
                color: COLOURS[g % COLOURS.len()],
                dashed: side == 1,
            });
        }
    }
    let (lo, hi) = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .filter(|y| y.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), y| {
            (l.min(y), h.max(y))
        });
    let pad = ((hi - lo) * 0.05).max(1e-12);
    let dims = series[0].points.len() as f64;
    let chart = LineChart {
        title: format!("{} curves", cfg.kind.name()),
        x_label: "dimension".into(),
        y_label: "value".into(),
        x_range: (1.0, dims.max(2.0)),
        y_range: (lo - pad, hi + pad),
        series,
    };
    let err = |e: asmw_viz::VizError| Failure::input(e.to_string());
    if svg {
        let doc = chart.svg(a.width, a.height).map_err(err)?;
        std::fs::write(&a.out, doc)
            .map_err(|e| Failure::input(format!("{}: {e}", a.out.display())))?;
    } else {
        chart
            .png(a.width, a.height)
            .map_err(err)?
            .write_png(&a.out)
            .map_err(err)?;
    }
    if a.json {
        println!(
            "{}",
            json!({"descriptor": cfg.kind.name(), "points": summary, "out": a.out.display().to_string()})
        );
    }
    if !ctx.quiet {
        eprintln!(
            "{} curves of {} points -> {}",
            cfg.kind.name(),
            a.points.len() / 2,
            a.out.display()
        );
    }
    Ok(())
}
