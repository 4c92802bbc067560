//! The evaluation's outputs: `results.json`, `report.md`, and CMC / ROC / CQC plots as PNG and
//! SVG in the style of the paper's Figure 3 (anisotropic descriptors solid, isotropic dashed).

use std::path::Path;

use asmw_eval::Evaluation;
use asmw_viz::{LineChart, Rgb, Series};
use serde_json::json;

pub struct DescriptorResult {
    pub name: String,
    pub anisotropic: bool,
    pub eval: Evaluation,
    pub seconds_per_shape: f64,
}

/// One descriptor's map refined by one pipeline.
pub struct RefinedResult {
    pub descriptor: String,
    pub method: String,
    pub anisotropic: bool,
    pub eval: Evaluation,
    pub seconds_per_pair: f64,
    /// The largest mean error of one directed pair.
    pub worst_pair: f64,
}

pub struct Run {
    pub dataset: String,
    pub pairs: usize,
    /// Every N-th pair of the list was taken (1: the first `pairs`).
    pub every: usize,
    pub directed: usize,
    pub both_directions: bool,
    pub options: serde_json::Value,
    pub seconds: f64,
}

/// The CQC value at threshold `eps` (0 if the curve has no such point).
fn cqc_at(e: &Evaluation, eps: f64) -> f64 {
    e.cqc
        .iter()
        .find(|(x, _)| (*x - eps).abs() < 1e-9)
        .map_or(0.0, |x| x.1)
}

/// The colour of a descriptor's curve in every chart the evaluation and the perturbation study
/// draw (the i-th unknown name gets a spare colour).
pub(crate) fn color(name: &str, i: usize) -> Rgb {
    match name {
        "ASMWD" => [215, 25, 28],
        "AHKS" => [240, 130, 0],
        "HKS" => [40, 90, 200],
        "WKS" => [30, 150, 60],
        "SGWS" => [130, 60, 170],
        "WFT" => [0, 160, 160],
        "AWFT" => [200, 60, 160],
        "DEP" => [120, 85, 40],
        _ => [[90, 90, 90], [160, 120, 0], [0, 90, 90]][i % 3],
    }
}

fn charts(run: &Run, evals: &[DescriptorResult]) -> Vec<(&'static str, LineChart)> {
    let series = |f: &dyn Fn(&Evaluation) -> Vec<(f64, f64)>| -> Vec<Series> {
        evals
            .iter()
            .enumerate()
            .map(|(i, d)| Series {
                name: d.name.clone(),
                points: f(&d.eval),
                color: color(&d.name, i),
                dashed: !d.anisotropic,
            })
            .collect()
    };
    let max_rank = evals
        .iter()
        .flat_map(|d| d.eval.cmc.last().map(|x| x.0))
        .max()
        .unwrap_or(100) as f64;
    vec![
        (
            "cmc",
            LineChart {
                title: format!("CMC - {}", run.dataset),
                x_label: "rank".into(),
                y_label: "hit rate".into(),
                x_range: (1.0, max_rank),
                y_range: (0.0, 1.0),
                series: series(&|e| e.cmc.iter().map(|&(r, f)| (r as f64, f)).collect()),
            },
        ),
        (
            "roc",
            LineChart {
                title: format!("ROC - {}", run.dataset),
                x_label: "false positive rate".into(),
                y_label: "true positive rate".into(),
                x_range: (0.0, 1.0),
                y_range: (0.0, 1.0),
                series: series(&|e| e.roc.clone()),
            },
        ),
        (
            "cqc",
            LineChart {
                title: format!("CQC - {}", run.dataset),
                x_label: "geodesic error".into(),
                y_label: "fraction of matches".into(),
                x_range: (0.0, 0.25),
                y_range: (0.0, 1.0),
                series: series(&|e| e.cqc.clone()),
            },
        ),
    ]
}

/// `OUT/NAME.png` and `OUT/NAME.svg` of one chart.
fn write_chart(out: &Path, name: &str, chart: &LineChart) -> Result<(), String> {
    let png = out.join(format!("{name}.png"));
    chart
        .png(640, 440)
        .and_then(|c| c.write_png(&png))
        .map_err(|e| e.to_string())?;
    let svg = out.join(format!("{name}.svg"));
    let doc = chart.svg(640, 440).map_err(|e| e.to_string())?;
    std::fs::write(&svg, doc).map_err(|e| format!("{}: {e}", svg.display()))
}

pub fn write(
    out: &Path,
    run: &Run,
    evals: &[DescriptorResult],
    refined: &[RefinedResult],
    peers: &[(String, Evaluation)],
) -> Result<(), String> {
    let io = |p: &Path, e: std::io::Error| format!("{}: {e}", p.display());
    std::fs::create_dir_all(out).map_err(|e| io(out, e))?;
    let mut peer_maps = serde_json::Map::new();
    for (name, e) in peers {
        peer_maps.insert(
            name.clone(),
            json!({
                "mean_geodesic_error": e.mean_geodesic_error,
                "sym_tolerant_error": e.sym_tolerant_error,
                "flip_rate": e.flip_rate,
                "pairs": e.pairs,
                "matches": e.matches,
                "cqc": e.cqc,
            }),
        );
    }
    let mut descriptors = serde_json::Map::new();
    for d in evals {
        let e = &d.eval;
        descriptors.insert(
            d.name.clone(),
            json!({
                "mean_geodesic_error": e.mean_geodesic_error,
                "sym_tolerant_error": e.sym_tolerant_error,
                "flip_rate": e.flip_rate,
                "matches": e.matches,
                "cmc": e.cmc,
                "cqc": e.cqc,
                "roc": e.roc,
                "seconds_per_shape": d.seconds_per_shape,
            }),
        );
    }
    let mut refined_json = serde_json::Map::new();
    for r in refined {
        let e = &r.eval;
        let entry = refined_json
            .entry(r.descriptor.clone())
            .or_insert_with(|| json!({}));
        entry[r.method.as_str()] = json!({
            "mean_geodesic_error": e.mean_geodesic_error,
            "sym_tolerant_error": e.sym_tolerant_error,
            "flip_rate": e.flip_rate,
            "matches": e.matches,
            "pairs": e.pairs,
            "cqc": e.cqc,
            "worst_pair_mean_error": r.worst_pair,
            "seconds_per_pair": r.seconds_per_pair,
        });
    }
    let results = json!({
        "dataset": run.dataset,
        "pairs": run.pairs,
        "directed_pairs": run.directed,
        "direction": if run.both_directions { "both" } else { "source -> target of test_pairs.txt" },
        "options": run.options,
        "descriptors": descriptors,
        "refined": refined_json,
        "peer_maps": peer_maps,
        "seconds": run.seconds,
    });
    let path = out.join("results.json");
    let text = serde_json::to_string_pretty(&results).map_err(|e| e.to_string())?;
    std::fs::write(&path, text).map_err(|e| io(&path, e))?;
    for (name, chart) in charts(run, evals) {
        write_chart(out, name, &chart)?;
    }
    let directions = if run.both_directions {
        format!("both directions ({} directed matches)", run.directed)
    } else {
        "source → target".to_string()
    };
    let which = if run.every > 1 {
        format!("{} pairs (every {}th of the list)", run.pairs, run.every)
    } else {
        format!("first {} pairs", run.pairs)
    };
    let mut md = format!(
        "# Evaluation: {} — {which}, {directions}\n\nNearest neighbours in descriptor space, heat-method geodesic error normalised by √area, asymmetric protocol (a match to the mirror point counts as wrong). Total {:.0} s.\n\n| descriptor | mean error | symmetry-tolerant | nearer the mirror | CMC@1 | CMC@10 | CQC@0.05 | s/shape |\n|---|---|---|---|---|---|---|---|\n",
        run.dataset, run.seconds
    );
    for d in evals {
        let e = &d.eval;
        let at = |r: usize| e.cmc.get(r - 1).map_or(0.0, |x| x.1);
        md.push_str(&format!(
            "| {} | {:.3} | {:.3} | {:.2} | {:.3} | {:.3} | {:.3} | {:.1} |\n",
            d.name,
            e.mean_geodesic_error,
            e.sym_tolerant_error,
            e.flip_rate,
            at(1),
            at(10),
            cqc_at(e, 0.05),
            d.seconds_per_shape
        ));
    }
    if !refined.is_empty() {
        md.push_str("\nDense maps: each descriptor's nearest-neighbour map refined (functional maps on the isotropic eigenbasis; seconds per directed pair from descriptors and bases to the final map):\n\n| descriptor | refinement | mean error | symmetry-tolerant | nearer the mirror | CQC@0.05 | worst pair | s/pair |\n|---|---|---|---|---|---|---|---|\n");
        for r in refined {
            let e = &r.eval;
            md.push_str(&format!(
                "| {} | {} | {:.4} | {:.4} | {:.3} | {:.3} | {:.3} | {:.2} |\n",
                r.descriptor,
                r.method,
                e.mean_geodesic_error,
                e.sym_tolerant_error,
                e.flip_rate,
                cqc_at(e, 0.05),
                r.worst_pair,
                r.seconds_per_pair
            ));
        }
        md.push_str("\n![CQC of the refined maps](cqc_refined.png)\n");
        let chart = LineChart {
            title: format!("CQC refined - {}", run.dataset),
            x_label: "geodesic error".into(),
            y_label: "fraction of matches".into(),
            x_range: (0.0, 0.25),
            y_range: (0.0, 1.0),
            series: refined
                .iter()
                .enumerate()
                .map(|(i, r)| Series {
                    name: format!("{} {}", r.descriptor, r.method),
                    points: r.eval.cqc.clone(),
                    color: color(&r.descriptor, i),
                    dashed: !r.anisotropic,
                })
                .collect(),
        };
        write_chart(out, "cqc_refined", &chart)?;
    }
    if !peers.is_empty() {
        md.push_str("\nPeers' maps (`maps/*.zip`), evaluated by the same code on the pairs they cover:\n\n| method | pairs | mean error | symmetry-tolerant | nearer the mirror | CQC@0.05 |\n|---|---|---|---|---|---|\n");
        for (name, e) in peers {
            md.push_str(&format!(
                "| {name} | {} | {:.3} | {:.3} | {:.2} | {:.3} |\n",
                e.pairs,
                e.mean_geodesic_error,
                e.sym_tolerant_error,
                e.flip_rate,
                cqc_at(e, 0.05)
            ));
        }
    }
    md.push_str("\ns/shape: one descriptor's own stages (frames, operators, its share of the eigensolves, transform) per shape, when it was computed (cached descriptors keep their first time).\n\n![CMC](cmc.png) ![ROC](roc.png) ![CQC](cqc.png)\n");
    let path = out.join("report.md");
    std::fs::write(&path, md).map_err(|e| io(&path, e))?;
    eprintln!(
        "wrote {}, report.md and cmc/roc/cqc .png/.svg",
        out.join("results.json").display()
    );
    Ok(())
}
