//! `cargo xtask perturb`: how matching degrades under perturbation (the paper's Fig. 4 study).
//! For each shape, perturbed copies (other poses, noise, spikes, holes, local and global
//! scaling) with their correspondence carried through; every descriptor matches original →
//! copy by nearest neighbours and the mean geodesic error (on the copy, normalised by √area) is
//! reported per perturbation and strength, with one plot per perturbation and a Fig. 4-style
//! rendering.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use asmw_descriptor::{describe_all, DescriptorConfig, DescriptorKind};
use asmw_eval::perturb::{perturb, Perturbation, Perturbed};
use asmw_eval::synthetic::{SyntheticCollection, SyntheticOptions};
use asmw_eval::HeatGeodesics;
use asmw_match::nearest_neighbours;
use asmw_mesh::{io, RepairOptions, TriMesh};
use asmw_viz::{render_views, Canvas, Colormap, LineChart, RenderOptions, Series, View};
use clap::Parser;
use faer::Mat;
use rayon::prelude::*;
use serde_json::json;

/// Matching under perturbation.
#[derive(Parser, Debug)]
#[command(name = "cargo xtask perturb")]
pub struct Args {
    /// `synthetic` (default; the other poses are the near-isometric copies), a BCICP collection
    /// (the shapes' test_pairs.txt partners are) or a plain folder of meshes (.off/.obj/.ply).
    #[arg(long, default_value = "synthetic")]
    dataset: String,
    /// Shapes to perturb (the first ones; synthetic: one per subject, pose 1).
    #[arg(long, default_value_t = 2)]
    shapes: usize,
    /// Descriptors, comma separated.
    #[arg(long, default_value = "asmwd,hks,wks,sgws,ahks", value_delimiter = ',')]
    descriptors: Vec<String>,
    /// Output folder.
    #[arg(long, default_value = "results-perturb")]
    out: PathBuf,
    /// Eigenpairs per operator.
    #[arg(long, default_value_t = 200)]
    k: usize,
    /// Source vertices whose matches are measured, per copy.
    #[arg(long, default_value_t = 1000)]
    landmarks: usize,
    /// Synthetic: Catmull–Clark levels (3: 6530 vertices; 2: 1634).
    #[arg(long, default_value_t = 3)]
    levels: u32,
    /// Perturbation kinds, comma separated: pose,noise,spikes,holes,local-scale,global-scale.
    #[arg(
        long,
        default_value = "pose,noise,spikes,holes,local-scale,global-scale",
        value_delimiter = ','
    )]
    kinds: Vec<String>,
}

use crate::Failure;

/// The perturbations of one kind, weakest first.
fn ladder(kind: &str) -> Option<Vec<Perturbation>> {
    Some(match kind {
        "noise" => vec![0.1, 0.2, 0.4]
            .into_iter()
            .map(Perturbation::Noise)
            .collect(),
        "spikes" => vec![0.005, 0.01, 0.02]
            .into_iter()
            .map(Perturbation::Spikes)
            .collect(),
        "holes" => vec![1, 3, 6].into_iter().map(Perturbation::Holes).collect(),
        "local-scale" => vec![1.25, 1.5, 2.0]
            .into_iter()
            .map(Perturbation::LocalScale)
            .collect(),
        "global-scale" => vec![0.5, 2.0, 10.0]
            .into_iter()
            .map(Perturbation::GlobalScale)
            .collect(),
        _ => return None,
    })
}

struct Original {
    name: String,
    mesh: TriMesh,
    /// Near-isometric copies: the subject's other poses (synthetic: identity map) or the
    /// shape's partners in a BCICP collection's test_pairs.txt (map from the landmarks).
    poses: Vec<Perturbed>,
}

/// One copy's result.
struct Row {
    shape: String,
    kind: String,
    strength: f64,
    errors: Vec<f64>,
}

/// Reads and repairs a mesh, reporting each repair on stderr.
fn read(path: &std::path::Path) -> Result<io::LoadedMesh, Failure> {
    let m = io::read_mesh(path, &RepairOptions::default()).map_err(|e| (2, e.to_string()))?;
    for message in m.report.messages() {
        eprintln!("{}: {message}", path.display());
    }
    Ok(m)
}

/// The first shapes of a BCICP collection's pairs, each with up to two partners as its
/// near-isometric copies (the correspondence known at the landmarks only).
fn bcicp_originals(a: &Args, dir: &std::path::Path) -> Result<Vec<Original>, Failure> {
    let c = asmw_eval::Collection::open(dir).map_err(|e| (2, e.to_string()))?;
    let load = |name: &str| read(&c.mesh_path(name));
    let mut out: Vec<Original> = Vec::new();
    for p in &c.pairs {
        let known = out.iter().any(|o| o.name == p.source);
        if !known {
            if out.len() >= a.shapes {
                continue;
            }
            out.push(Original {
                name: p.source.clone(),
                mesh: load(&p.source)?.mesh,
                poses: vec![],
            });
        }
        let Some(o) = out.iter_mut().find(|o| o.name == p.source) else {
            continue;
        };
        if o.poses.len() >= 2 {
            continue;
        }
        let src = load(&p.source)?;
        let tgt = load(&p.target)?;
        let (sm, tm) = (src.report.file_to_mesh(), tgt.report.file_to_mesh());
        let la = c.landmarks(&p.source).map_err(|e| (2, e.to_string()))?;
        let lb = c.landmarks(&p.target).map_err(|e| (2, e.to_string()))?;
        let mut map = vec![None; o.mesh.vertex_count()];
        for (&s, &t) in la.iter().zip(&lb) {
            if let (Some(Some(s)), Some(Some(t))) = (sm.get(s), tm.get(t)) {
                map[*s as usize] = Some(*t as usize);
            }
        }
        o.poses.push(Perturbed {
            mesh: tgt.mesh,
            map,
        });
    }
    Ok(out)
}

fn originals(a: &Args) -> Result<Vec<Original>, Failure> {
    if a.dataset == "synthetic" {
        let c = SyntheticCollection::generate(&SyntheticOptions {
            subjects: a.shapes.max(1),
            poses: 4,
            levels: a.levels,
            ..Default::default()
        })
        .map_err(|e| (2, e.to_string()))?;
        Ok((0..a.shapes)
            .map(|s| Original {
                name: c.shapes[s * 4 + 1].name.clone(),
                mesh: c.shapes[s * 4 + 1].mesh.clone(),
                poses: [2, 3]
                    .iter()
                    .map(|&p| Perturbed {
                        mesh: c.shapes[s * 4 + p].mesh.clone(),
                        map: (0..c.symmetry.len()).map(Some).collect(),
                    })
                    .collect(),
            })
            .collect())
    } else {
        let dir = PathBuf::from(&a.dataset);
        if dir.join("test_pairs.txt").is_file() {
            return bcicp_originals(a, &dir);
        }
        let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
            .map_err(|e| (2, format!("{}: {e}", dir.display())))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.extension()
                    .and_then(|e| e.to_str())
                    .is_some_and(|e| matches!(e, "off" | "obj" | "ply"))
            })
            .collect();
        files.sort();
        files
            .iter()
            .take(a.shapes)
            .map(|f| {
                let m = read(f)?;
                Ok(Original {
                    name: f
                        .file_stem()
                        .map(|s| s.to_string_lossy().to_string())
                        .unwrap_or_default(),
                    mesh: m.mesh,
                    poses: vec![],
                })
            })
            .collect()
    }
}

/// Mean geodesic error of matching `src` (landmarks) into `copy` per descriptor.
fn errors(
    src: &[Mat<f64>],
    copy: &Perturbed,
    copy_desc: &[Mat<f64>],
    marks: &[usize],
) -> Result<Vec<f64>, Failure> {
    let (from, to): (Vec<usize>, Vec<usize>) = marks
        .iter()
        .filter_map(|&v| copy.map[v].map(|u| (v, u)))
        .unzip();
    let geo = HeatGeodesics::new(&copy.mesh, 1.0).map_err(|e| (3, e.to_string()))?;
    let fields: Vec<Vec<f64>> = to
        .par_chunks(64)
        .map(|c| geo.distances(c))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| (3, e.to_string()))?
        .into_iter()
        .flatten()
        .collect();
    let scale = copy.mesh.total_area().sqrt();
    src.iter()
        .zip(copy_desc)
        .map(|(ds, dc)| {
            let rows = Mat::<f64>::from_fn(from.len(), ds.ncols(), |i, c| ds[(from[i], c)]);
            let pred =
                nearest_neighbours(rows.as_ref(), dc.as_ref()).map_err(|e| (2, e.to_string()))?;
            Ok(pred
                .iter()
                .zip(&fields)
                .map(|(&p, f)| f[p] / scale)
                .sum::<f64>()
                / from.len().max(1) as f64)
        })
        .collect()
}

pub fn run(args: &[String]) -> ExitCode {
    crate::task::<Args>("perturb", args, study)
}

fn study(a: &Args) -> Result<(), Failure> {
    let t0 = Instant::now();
    let cfgs: Vec<DescriptorConfig> = a
        .descriptors
        .iter()
        .map(|s| {
            DescriptorKind::parse(s)
                .map(|kind| DescriptorConfig {
                    k: a.k,
                    ..DescriptorConfig::new(kind)
                })
                .ok_or_else(|| (2, format!("unknown descriptor {s:?}")))
        })
        .collect::<Result<_, _>>()?;
    for k in &a.kinds {
        if k != "pose" && ladder(k).is_none() {
            return Err((2, format!("unknown perturbation {k:?} (pose, noise, spikes, holes, local-scale, global-scale)")));
        }
    }
    let shapes = originals(a)?;
    if shapes.is_empty() {
        return Err((2, "no shapes to perturb".into()));
    }
    let describe = |m: &TriMesh| -> Result<Vec<Mat<f64>>, Failure> {
        Ok(describe_all(m, &cfgs)
            .map_err(|e| (3, e.to_string()))?
            .into_iter()
            .map(|d| d.values)
            .collect())
    };
    let mut rows: Vec<Row> = Vec::new();
    let mut figure: Vec<(String, Perturbed, Vec<Mat<f64>>)> = Vec::new();
    for (si, s) in shapes.iter().enumerate() {
        let n = s.mesh.vertex_count();
        let src = describe(&s.mesh)?;
        // Landmarks: every (n / landmarks)-th vertex.
        let step = (n / a.landmarks.max(1)).max(1);
        let marks: Vec<usize> = (0..n).step_by(step).collect();
        let mut copies: Vec<(String, f64, usize, Perturbed)> = Vec::new();
        for kind in &a.kinds {
            if kind == "pose" {
                for (pi, m) in s.poses.iter().enumerate() {
                    copies.push(("pose".into(), (pi + 1) as f64, pi, m.clone()));
                }
                continue;
            }
            for (i, p) in ladder(kind).unwrap_or_default().into_iter().enumerate() {
                let c =
                    perturb(&s.mesh, p, 1000 * si as u64 + 7).map_err(|e| (3, e.to_string()))?;
                copies.push((kind.clone(), p.strength(), i, c));
            }
        }
        for (kind, strength, idx, copy) in copies {
            let t = Instant::now();
            let desc = describe(&copy.mesh)?;
            let e = errors(&src, &copy, &desc, &marks)?;
            eprintln!(
                "[{}/{} {}] {kind} {strength}: {} ({:.1} s)",
                si + 1,
                shapes.len(),
                s.name,
                cfgs.iter()
                    .zip(&e)
                    .map(|(c, x)| format!("{} {x:.3}", c.kind.name()))
                    .collect::<Vec<_>>()
                    .join(", "),
                t.elapsed().as_secs_f64()
            );
            rows.push(Row {
                shape: s.name.clone(),
                kind: kind.clone(),
                strength,
                errors: e,
            });
            // The middle strength of each kind (or the first pose) goes into the figure.
            let middle = if kind == "pose" { 0 } else { 1 };
            if si == 0 && idx == middle {
                figure.push((format!("{kind} {strength}"), copy, desc));
            }
        }
        if si == 0 {
            figure.insert(
                0,
                (
                    "original".into(),
                    Perturbed {
                        mesh: s.mesh.clone(),
                        map: (0..n).map(Some).collect(),
                    },
                    src,
                ),
            );
        }
    }
    write(a, &cfgs, &rows, &figure, t0.elapsed().as_secs_f64())
}

fn write(
    a: &Args,
    cfgs: &[DescriptorConfig],
    rows: &[Row],
    figure: &[(String, Perturbed, Vec<Mat<f64>>)],
    seconds: f64,
) -> Result<(), Failure> {
    let io = |e: std::io::Error| (1, format!("{}: {e}", a.out.display()));
    std::fs::create_dir_all(&a.out).map_err(io)?;
    // Means over shapes per (kind, strength).
    let mut keys: Vec<(String, f64)> = Vec::new();
    for r in rows {
        if !keys.iter().any(|(k, s)| *k == r.kind && *s == r.strength) {
            keys.push((r.kind.clone(), r.strength));
        }
    }
    let mean = |k: &str, s: f64, d: usize| -> f64 {
        let v: Vec<f64> = rows
            .iter()
            .filter(|r| r.kind == k && r.strength == s)
            .map(|r| r.errors[d])
            .collect();
        v.iter().sum::<f64>() / v.len().max(1) as f64
    };
    let names: Vec<&str> = cfgs.iter().map(|c| c.kind.name()).collect();
    let mut md = format!(
        "# Matching under perturbation — {} shape(s), {} descriptors, {:.0} s\n\nMean geodesic error (normalised by √area of the copy) of nearest-neighbour matching original → perturbed copy.\n\n| perturbation | strength | {} |\n|---|---|{}\n",
        rows.iter().map(|r| &r.shape).collect::<std::collections::BTreeSet<_>>().len(),
        names.len(),
        seconds,
        names.join(" | "),
        "---|".repeat(names.len())
    );
    let mut json_rows = Vec::new();
    for (k, s) in &keys {
        let e: Vec<f64> = (0..names.len()).map(|d| mean(k, *s, d)).collect();
        md.push_str(&format!(
            "| {k} | {s} | {} |\n",
            e.iter()
                .map(|x| format!("{x:.3}"))
                .collect::<Vec<_>>()
                .join(" | ")
        ));
        json_rows.push(json!({"perturbation": k, "strength": s,
            "mean_geodesic_error": names.iter().zip(&e).map(|(n, x)| (n.to_string(), json!(x))).collect::<serde_json::Map<_, _>>()}));
    }
    md.push_str("\nStrengths: pose = other poses of the subject; noise = σ per coordinate in mean edge lengths; spikes = fraction of vertices pushed 3 mean edge lengths along the normal; holes = number of holes of radius 3 mean edge lengths; local-scale = factor at the centre of a ball of 10% of the bounding-box diagonal; global-scale = factor.\n\n");
    let mut kinds: Vec<&str> = Vec::new();
    for (k, _) in &keys {
        if !kinds.contains(&k.as_str()) {
            kinds.push(k);
        }
    }
    for k in kinds {
        let strengths: Vec<f64> = keys.iter().filter(|(kk, _)| kk == k).map(|x| x.1).collect();
        let (lo, hi) = (strengths[0], *strengths.last().unwrap_or(&strengths[0]));
        let series = cfgs
            .iter()
            .enumerate()
            .map(|(d, c)| Series {
                name: c.kind.name().into(),
                points: strengths.iter().map(|&s| (s, mean(k, s, d))).collect(),
                color: crate::eval::report::color(c.kind.name(), d),
                dashed: !c.kind.is_anisotropic(),
            })
            .collect::<Vec<_>>();
        let ymax = series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.1))
            .fold(0.05f64, f64::max);
        let chart = LineChart {
            title: format!("matching under {k}"),
            x_label: "strength".into(),
            y_label: "mean geodesic error".into(),
            x_range: if hi > lo {
                (lo, hi)
            } else {
                (lo - 1.0, lo + 1.0)
            },
            y_range: (0.0, ymax * 1.1),
            series,
        };
        let file = format!("perturb-{k}");
        chart
            .png(560, 380)
            .and_then(|c| c.write_png(a.out.join(format!("{file}.png"))))
            .map_err(|e| (1, e.to_string()))?;
        std::fs::write(
            a.out.join(format!("{file}.svg")),
            chart.svg(560, 380).map_err(|e| (1, e.to_string()))?,
        )
        .map_err(io)?;
        md.push_str(&format!("![{k}]({file}.png) "));
    }
    // Fig. 4: the first descriptor's distance from a reference vertex on the original and on each
    // copy, the copy's nearest vertex marked.
    if let Some((_, orig, od)) = figure.first() {
        let d0 = &od[0];
        // A reference the front view shows: facing the camera, near the left knee.
        let bb = orig.mesh.bounding_box();
        let target = [
            bb.min[0] + 0.4 * (bb.max[0] - bb.min[0]),
            bb.min[1] + 0.28 * (bb.max[1] - bb.min[1]),
        ];
        let normals = orig.mesh.vertex_normals();
        let v = (0..orig.mesh.vertex_count())
            .filter(|&i| normals[i].z > 0.7)
            .min_by(|&i, &j| {
                let d = |k: usize| {
                    let p = orig.mesh.positions()[k];
                    (p[0] - target[0]).powi(2) + (p[1] - target[1]).powi(2)
                };
                d(i).total_cmp(&d(j))
            })
            .unwrap_or(0);
        let row: Vec<f64> = (0..d0.ncols()).map(|c| d0[(v, c)]).collect();
        let mut panels = Vec::new();
        for (label, copy, desc) in figure {
            let d = &desc[0];
            let dist: Vec<f64> = (0..d.nrows())
                .map(|i| {
                    (0..d.ncols())
                        .map(|c| (d[(i, c)] - row[c]).powi(2))
                        .sum::<f64>()
                        .sqrt()
                })
                .collect();
            let best = (0..dist.len())
                .min_by(|&i, &j| dist[i].total_cmp(&dist[j]))
                .unwrap_or(0);
            let mut markers = vec![(best, [255, 0, 255])];
            if let Some(Some(t)) = copy.map.get(v) {
                markers.insert(0, (*t, [255, 255, 255]));
            }
            let o = RenderOptions {
                width: 220,
                height: 320,
                views: vec![View {
                    yaw: 0.0,
                    pitch: 0.15,
                }],
                markers,
                marker_radius: 4.0,
                ..RenderOptions::default()
            };
            let mut img = render_views(&copy.mesh, &Colormap::Jet.map_values(&dist, 0.1), &o)
                .map_err(|e| (1, e.to_string()))?;
            img.text(4, 4, label, [20, 20, 20], 1);
            panels.push(img);
        }
        Canvas::hstack(&panels, [255, 255, 255])
            .write_png(a.out.join("fig4.png"))
            .map_err(|e| (1, e.to_string()))?;
        md.push_str(&format!("\n\n{} distance from vertex {v} (white: its true image; magenta: the nearest vertex in descriptor space), saturated at 10%:\n\n![fig4](fig4.png)\n", names[0]));
    }
    std::fs::write(a.out.join("report.md"), md).map_err(io)?;
    let results =
        json!({"dataset": a.dataset, "shapes": a.shapes, "rows": json_rows, "seconds": seconds});
    std::fs::write(
        a.out.join("results.json"),
        serde_json::to_string_pretty(&results).map_err(|e| (1, e.to_string()))?,
    )
    .map_err(io)?;
    eprintln!(
        "wrote {}/report.md, results.json, perturb-*.png/svg, fig4.png",
        a.out.display()
    );
    Ok(())
}
