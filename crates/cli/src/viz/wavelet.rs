//! `asmw viz wavelet`: the ASMWT wavelet Ψ_{αθ,t_j,m} (or the scaling function) centred at a
//! vertex, coloured blue (negative) – white – red (positive); `--grid` for the paper's Fig. 1.

use std::path::PathBuf;

use asmw_descriptor::{albo_spectra, DescriptorConfig, DescriptorKind};
use asmw_mesh::io::{write_ply, PlyEncoding};
use asmw_viz::{render_views, Canvas, Colormap, RenderOptions, View};
use asmw_wavelet::{Asmwt, MexicanHat, ScaleSet};
use serde_json::json;

use super::{format, up_axis, Format, Picture};
use crate::options::{describe_failure, mesh_vertex};
use crate::{Ctx, Failure};

#[derive(clap::Args, Debug)]
pub struct WaveletArgs {
    /// Mesh file.
    mesh: PathBuf,
    /// Centre vertex (file numbering, 0-based).
    #[arg(long)]
    vertex: usize,
    /// Anisotropy α.
    #[arg(long, default_value_t = 10.0)]
    alpha: f64,
    /// Direction θ (radians).
    #[arg(long, default_value_t = 0.0)]
    theta: f64,
    /// Scale j: 1 (coarsest wavelet) … --scales (finest); 0 is the scaling function.
    #[arg(long, default_value_t = 3)]
    scale: usize,
    /// Number of wavelet scales J.
    #[arg(long, default_value_t = 5)]
    scales: usize,
    /// e_low = λ_max / λ_min of the scales.
    #[arg(long, default_value_t = 20.0)]
    e_low: f64,
    /// Eigenpairs.
    #[arg(long, default_value_t = 200)]
    k: usize,
    /// The Fig. 1 layout: rows α = 1, 10, 100; columns θ = 0, π/4, π/2 each at scales 1, 3, 5.
    #[arg(long)]
    grid: bool,
    #[command(flatten)]
    picture: Picture,
}

pub fn run(a: &WaveletArgs, ctx: &Ctx) -> Result<(), Failure> {
    let fmt = format(&a.picture.out)?;
    if a.grid && matches!(fmt, Format::Ply) {
        return Err(Failure::input(
            "--grid draws a picture: --out must end in .png",
        ));
    }
    if a.scale > a.scales {
        return Err(Failure::input(format!(
            "--scale {}: expected 0 (scaling function) to --scales {}",
            a.scale, a.scales
        )));
    }
    let loaded = crate::load_mesh(&a.mesh)?;
    let v = mesh_vertex(&loaded.report, &a.mesh, a.vertex)?;
    let cfg = DescriptorConfig {
        k: a.k,
        ..DescriptorConfig::new(DescriptorKind::Asmwd)
    };
    let set = ScaleSet {
        count: a.scales,
        e_low: a.e_low,
        ..ScaleSet::default()
    };
    let pi = std::f64::consts::PI;
    let (alphas, thetas, scales): (Vec<f64>, Vec<f64>, Vec<usize>) = if a.grid {
        let s = [1, 3, 5].map(|j: usize| j.min(a.scales));
        (
            vec![1.0, 10.0, 100.0],
            vec![0.0, pi / 4.0, pi / 2.0],
            s.to_vec(),
        )
    } else {
        (vec![a.alpha], vec![a.theta], vec![a.scale])
    };
    let ops: Vec<(f64, f64)> = alphas
        .iter()
        .flat_map(|&al| thetas.iter().map(move |&th| (al, th)))
        .collect();
    let spectra =
        albo_spectra(&loaded.mesh, &ops, &cfg).map_err(|e| describe_failure(&a.mesh, e))?;
    let wavelet = |si: usize, j: usize| -> Result<Vec<f64>, Failure> {
        let t = Asmwt::new(&spectra[si], MexicanHat, &set)
            .map_err(|e| Failure::input(e.to_string()))?;
        t.wavelet_at(j.checked_sub(1), v)
            .map_err(|e| Failure::input(e.to_string()))
    };
    if !a.grid {
        let values = wavelet(0, a.scale)?;
        let colors = Colormap::Diverging.map_signed(&values);
        match fmt {
            Format::Ply => write_ply(
                &a.picture.out,
                &loaded.mesh,
                Some(&colors),
                PlyEncoding::Ascii,
            )
            .map_err(Failure::input)?,
            Format::Png => {
                let panel = super::Panel {
                    mesh: &loaded.mesh,
                    colors,
                    markers: vec![(v, [0, 0, 0])],
                };
                super::draw(&a.picture, &[panel])?
                    .write_png(&a.picture.out)
                    .map_err(|e| Failure::input(e.to_string()))?;
            }
        }
    } else {
        let cols = thetas.len() * scales.len();
        let (pw, ph) = (
            a.picture.width / cols as u32,
            a.picture.height / alphas.len() as u32,
        );
        if pw < 32 || ph < 32 || a.picture.width > 8192 || a.picture.height > 8192 {
            return Err(Failure::input(format!(
                "--width {} --height {}: the grid needs at least {}×{} pixels",
                a.picture.width,
                a.picture.height,
                32 * cols,
                32 * alphas.len()
            )));
        }
        let up = up_axis(&a.picture.up)?;
        let mut rows = Vec::new();
        for (ai, al) in alphas.iter().enumerate() {
            let mut row = Vec::new();
            for (ti, th) in thetas.iter().enumerate() {
                for &j in &scales {
                    let values = wavelet(ai * thetas.len() + ti, j)?;
                    let o = RenderOptions {
                        width: pw,
                        height: ph,
                        views: vec![View {
                            yaw: 0.0,
                            pitch: 0.15,
                        }],
                        up,
                        markers: vec![(v, [0, 0, 0])],
                        marker_radius: (ph as f64 / 60.0).max(2.0),
                        ..RenderOptions::default()
                    };
                    let mut img =
                        render_views(&loaded.mesh, &Colormap::Diverging.map_signed(&values), &o)
                            .map_err(|e| Failure::input(e.to_string()))?;
                    let label = format!("α={al} θ={:.2} j={j}", th);
                    img.text(4, 4, &label, [20, 20, 20], 1);
                    row.push(img);
                }
            }
            rows.push(Canvas::hstack(&row, [255, 255, 255]));
        }
        Canvas::vstack(&rows, [255, 255, 255])
            .write_png(&a.picture.out)
            .map_err(|e| Failure::input(e.to_string()))?;
    }
    if a.picture.json {
        println!(
            "{}",
            json!({"mesh": a.mesh.display().to_string(), "vertex": a.vertex, "grid": a.grid,
                   "operators": ops, "scales": scales, "out": a.picture.out.display().to_string()})
        );
    }
    if !ctx.quiet {
        eprintln!(
            "{}: {} wavelet{} at vertex {} ({} operators solved) -> {}",
            a.mesh.display(),
            if a.grid { "3 × 9" } else { "one" },
            if a.grid { "s" } else { "" },
            a.vertex,
            ops.len(),
            a.picture.out.display()
        );
    }
    Ok(())
}
