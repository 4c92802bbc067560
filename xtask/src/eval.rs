//! `cargo xtask eval`: descriptors → nearest-neighbour maps → geodesic errors and curves, on a
//! BCICP-layout collection (FAUST_r, TOSCA_r), written to `DIR/results.json` and `DIR/report.md`.

use std::collections::HashMap;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use asmw_descriptor::{describe_all, Descriptor, DescriptorConfig, DescriptorKind};
use asmw_match::{
    evaluate, nearest_neighbours, true_ranks, Collection, Evaluation, HeatGeodesics, PairErrors,
};
use asmw_mesh::{io, RepairOptions, TriMesh};
use faer::Mat;
use serde_json::json;

struct Shape {
    mesh: TriMesh,
    file_to_mesh: Vec<Option<u32>>,
    descriptors: Vec<Descriptor>,
    seconds: f64,
}

struct Options {
    dataset: PathBuf,
    pairs: usize,
    kinds: Vec<DescriptorKind>,
    out: PathBuf,
    k: usize,
    e_low: Option<f64>,
    alpha: Option<f64>,
    area_weighted_delta: bool,
}

fn parse(args: &[String]) -> Result<Options, String> {
    let mut o = Options {
        dataset: crate::default_datasets().join("FAUST_r"),
        pairs: 40,
        kinds: vec![
            DescriptorKind::Asmwd,
            DescriptorKind::Hks,
            DescriptorKind::Wks,
            DescriptorKind::Sgws,
            DescriptorKind::Ahks,
        ],
        out: PathBuf::from("results"),
        k: 200,
        e_low: None,
        alpha: None,
        area_weighted_delta: false,
    };
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = || {
            it.next()
                .cloned()
                .ok_or_else(|| format!("{a} needs a value"))
        };
        match a.as_str() {
            "--dataset" => {
                let v = value()?;
                if v == "synthetic" {
                    return Err("the synthetic CAESAR-style collection is not implemented yet; pass --dataset DIR".into());
                }
                o.dataset = PathBuf::from(v);
            }
            "--pairs" => {
                o.pairs = value()?
                    .parse()
                    .map_err(|_| "--pairs takes a number".to_string())?
            }
            "--k" => {
                o.k = value()?
                    .parse()
                    .map_err(|_| "--k takes a number".to_string())?
            }
            "--out" => o.out = PathBuf::from(value()?),
            "--e-low" => {
                o.e_low = Some(
                    value()?
                        .parse()
                        .map_err(|_| "--e-low takes a number".to_string())?,
                )
            }
            "--alpha" => {
                o.alpha = Some(
                    value()?
                        .parse()
                        .map_err(|_| "--alpha takes a number".to_string())?,
                )
            }
            "--area-weighted-delta" => o.area_weighted_delta = true,
            "--descriptors" => {
                o.kinds = value()?
                    .split(',')
                    .map(|s| {
                        DescriptorKind::parse(s).ok_or_else(|| format!("unknown descriptor {s:?}"))
                    })
                    .collect::<Result<_, _>>()?
            }
            other => return Err(format!("unknown argument {other}")),
        }
    }
    Ok(o)
}

fn row(m: &Mat<f64>, i: usize) -> Vec<f64> {
    (0..m.ncols()).map(|c| m[(i, c)]).collect()
}

fn dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

fn to_mesh(ids: &[usize], map: &[Option<u32>], what: &str) -> Result<Vec<usize>, String> {
    ids.iter()
        .map(|&v| {
            map.get(v)
                .copied()
                .flatten()
                .map(|m| m as usize)
                .ok_or_else(|| format!("{what}: landmark vertex {v} is not in the repaired mesh"))
        })
        .collect()
}

pub fn run(args: &[String]) -> ExitCode {
    let o = match parse(args) {
        Ok(o) => o,
        Err(e) => {
            eprintln!("eval: {e}");
            return ExitCode::from(2);
        }
    };
    let collection = match Collection::open(&o.dataset) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("eval: {e}");
            return ExitCode::from(2);
        }
    };
    let pairs: Vec<_> = collection.pairs.iter().take(o.pairs).cloned().collect();
    let cfgs: Vec<DescriptorConfig> = o
        .kinds
        .iter()
        .map(|&kind| {
            let mut c = DescriptorConfig {
                k: o.k,
                ..DescriptorConfig::new(kind)
            };
            if let Some(e) = o.e_low {
                c.scales.e_low = e;
            }
            if let Some(a) = o.alpha {
                c.alphas = vec![a];
            }
            if o.area_weighted_delta {
                c.delta = asmw_wavelet::DeltaNormalisation::AreaWeighted;
            }
            c
        })
        .collect();
    let mut names: Vec<String> = pairs
        .iter()
        .flat_map(|p| [p.source.clone(), p.target.clone()])
        .collect();
    names.sort();
    names.dedup();
    let t0 = Instant::now();
    let mut shapes: HashMap<String, Shape> = HashMap::new();
    for (i, name) in names.iter().enumerate() {
        let t = Instant::now();
        let loaded = match io::read_mesh(collection.mesh_path(name), &RepairOptions::default()) {
            Ok(l) => l,
            Err(e) => {
                eprintln!("eval: {e}");
                return ExitCode::from(2);
            }
        };
        let descriptors = match describe_all(&loaded.mesh, &cfgs) {
            Ok(d) => d,
            Err(e) => {
                eprintln!("eval: {name}: {e}");
                return ExitCode::from(3);
            }
        };
        let seconds = t.elapsed().as_secs_f64();
        println!(
            "[{}/{}] descriptors of {name}: {seconds:.1} s (elapsed {:.0} s)",
            i + 1,
            names.len(),
            t0.elapsed().as_secs_f64()
        );
        shapes.insert(
            name.clone(),
            Shape {
                file_to_mesh: loaded.report.file_to_mesh(),
                mesh: loaded.mesh,
                descriptors,
                seconds,
            },
        );
    }
    let mut per_kind: Vec<Vec<PairErrors>> = vec![Vec::new(); cfgs.len()];
    let methods = collection.peer_methods();
    let mut per_peer: Vec<Vec<PairErrors>> = vec![Vec::new(); methods.len()];
    for (pi, pair) in pairs.iter().enumerate() {
        let t = Instant::now();
        let (a, b) = (&shapes[&pair.source], &shapes[&pair.target]);
        let result = (|| -> Result<(), String> {
            let la_file = collection
                .landmarks(&pair.source)
                .map_err(|e| e.to_string())?;
            let la = to_mesh(&la_file, &a.file_to_mesh, &pair.source)?;
            let lb = to_mesh(
                &collection
                    .landmarks(&pair.target)
                    .map_err(|e| e.to_string())?,
                &b.file_to_mesh,
                &pair.target,
            )?;
            let sb = match collection
                .symmetric_landmarks(&pair.target)
                .map_err(|e| e.to_string())?
            {
                Some(s) => Some(to_mesh(&s, &b.file_to_mesh, &pair.target)?),
                None => None,
            };
            let scale = b.mesh.total_area().sqrt();
            let geo = HeatGeodesics::new(&b.mesh, 1.0).map_err(|e| e.to_string())?;
            // Predictions, ranks and descriptor distances per descriptor.
            let mut preds = Vec::new();
            let mut partial = Vec::new();
            for (ki, _) in cfgs.iter().enumerate() {
                let (da, db) = (&a.descriptors[ki].values, &b.descriptors[ki].values);
                let src = Mat::<f64>::from_fn(la.len(), da.ncols(), |i, c| da[(la[i], c)]);
                let p = nearest_neighbours(src.as_ref(), db.as_ref()).map_err(|e| e.to_string())?;
                let truth: Vec<(usize, usize)> =
                    la.iter().zip(&lb).map(|(&s, &t)| (s, t)).collect();
                let ranks =
                    true_ranks(da.as_ref(), db.as_ref(), &truth).map_err(|e| e.to_string())?;
                let mut state = 0x1234_5678u64 ^ pi as u64;
                let positive = truth
                    .iter()
                    .map(|&(s, t)| dist(&row(da, s), &row(db, t)))
                    .collect();
                let negative = truth
                    .iter()
                    .map(|&(s, t)| {
                        state = state
                            .wrapping_mul(6364136223846793005)
                            .wrapping_add(1442695040888963407);
                        let mut r = (state >> 33) as usize % db.nrows();
                        if r == t {
                            r = (r + 1) % db.nrows();
                        }
                        dist(&row(da, s), &row(db, r))
                    })
                    .collect();
                preds.push(p);
                partial.push(PairErrors {
                    direct: vec![0.0; la.len()],
                    symmetric: sb.as_ref().map(|_| vec![0.0; la.len()]),
                    ranks,
                    positive_distances: positive,
                    negative_distances: negative,
                });
            }
            // Peers' maps: predictions for the same landmarks (file numbering → mesh).
            let mut peer_preds: Vec<(usize, Vec<Option<usize>>)> = Vec::new();
            for (mi, m) in methods.iter().enumerate() {
                if let Some(map) = collection
                    .peer_map(m, &pair.source, &pair.target)
                    .map_err(|e| e.to_string())?
                {
                    let p = la_file
                        .iter()
                        .map(|&v| {
                            map.get(v)
                                .copied()
                                .flatten()
                                .and_then(|t| b.file_to_mesh.get(t).copied().flatten())
                                .map(|x| x as usize)
                        })
                        .collect();
                    peer_preds.push((mi, p));
                }
            }
            let mut peer_direct = vec![vec![f64::NAN; la.len()]; peer_preds.len()];
            let mut peer_sym = vec![vec![f64::NAN; la.len()]; peer_preds.len()];
            // Geodesic errors: one distance field per distinct target vertex among the true and
            // symmetric landmarks (when every vertex is a landmark, the symmetric set is a
            // permutation of the direct one and costs nothing more).
            let mut uses: std::collections::BTreeMap<usize, Vec<(usize, bool)>> =
                Default::default();
            for (k, &v) in lb.iter().enumerate() {
                uses.entry(v).or_default().push((k, false));
            }
            if let Some(s) = &sb {
                for (k, &v) in s.iter().enumerate() {
                    uses.entry(v).or_default().push((k, true));
                }
            }
            let sources: Vec<usize> = uses.keys().copied().collect();
            for chunk in sources.chunks(32) {
                let fields = geo.distances(chunk).map_err(|e| e.to_string())?;
                for (v, field) in chunk.iter().zip(&fields) {
                    for &(k, sym) in &uses[v] {
                        for (ki, p) in preds.iter().enumerate() {
                            let e = field[p[k]] / scale;
                            if sym {
                                if let Some(s) = partial[ki].symmetric.as_mut() {
                                    s[k] = e;
                                }
                            } else {
                                partial[ki].direct[k] = e;
                            }
                        }
                        for (pi, (_, p)) in peer_preds.iter().enumerate() {
                            if let Some(t) = p[k] {
                                let e = field[t] / scale;
                                if sym {
                                    peer_sym[pi][k] = e;
                                } else {
                                    peer_direct[pi][k] = e;
                                }
                            }
                        }
                    }
                }
            }
            for (ki, p) in partial.into_iter().enumerate() {
                per_kind[ki].push(p);
            }
            // A peer's missing matches (NaN in its map) are left out and counted.
            for (pi, (mi, _)) in peer_preds.iter().enumerate() {
                let keep: Vec<usize> = (0..la.len())
                    .filter(|&k| peer_direct[pi][k].is_finite())
                    .collect();
                per_peer[*mi].push(PairErrors {
                    direct: keep.iter().map(|&k| peer_direct[pi][k]).collect(),
                    symmetric: sb
                        .as_ref()
                        .map(|_| keep.iter().map(|&k| peer_sym[pi][k]).collect()),
                    ..Default::default()
                });
            }
            Ok(())
        })();
        if let Err(e) = result {
            eprintln!("eval: pair {} {}: {e}", pair.source, pair.target);
            return ExitCode::from(2);
        }
        let line: Vec<String> = cfgs
            .iter()
            .enumerate()
            .map(|(ki, c)| {
                let d = &per_kind[ki]
                    .last()
                    .map(|p| p.direct.iter().sum::<f64>() / p.direct.len().max(1) as f64)
                    .unwrap_or(0.0);
                format!("{} {d:.3}", c.kind.name())
            })
            .collect();
        println!(
            "[{}/{}] {} -> {}: {} ({:.1} s)",
            pi + 1,
            pairs.len(),
            pair.source,
            pair.target,
            line.join(", "),
            t.elapsed().as_secs_f64()
        );
    }
    let evals: Vec<(String, Evaluation, f64)> = cfgs
        .iter()
        .enumerate()
        .map(|(ki, c)| {
            let secs =
                names.iter().map(|n| shapes[n].seconds).sum::<f64>() / names.len().max(1) as f64;
            (c.kind.name().to_string(), evaluate(&per_kind[ki]), secs)
        })
        .collect();
    let peers: Vec<(String, Evaluation)> = methods
        .iter()
        .zip(&per_peer)
        .filter(|(_, p)| !p.is_empty())
        .map(|(m, p)| (m.clone(), evaluate(p)))
        .collect();
    if let Err(e) = write(
        &o,
        &collection,
        pairs.len(),
        &evals,
        &peers,
        t0.elapsed().as_secs_f64(),
    ) {
        eprintln!("eval: cannot write results: {e}");
        return ExitCode::FAILURE;
    }
    ExitCode::SUCCESS
}

/// The CQC value at threshold `eps` (0 if the curve has no such point).
fn cqc_at(e: &Evaluation, eps: f64) -> f64 {
    e.cqc
        .iter()
        .find(|(x, _)| (*x - eps).abs() < 1e-9)
        .map_or(0.0, |x| x.1)
}

fn write(
    o: &Options,
    c: &Collection,
    pairs: usize,
    evals: &[(String, Evaluation, f64)],
    peers: &[(String, Evaluation)],
    seconds: f64,
) -> std::io::Result<()> {
    std::fs::create_dir_all(&o.out)?;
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
    for (name, e, secs) in evals {
        descriptors.insert(
            name.clone(),
            json!({
                "mean_geodesic_error": e.mean_geodesic_error,
                "sym_tolerant_error": e.sym_tolerant_error,
                "flip_rate": e.flip_rate,
                "matches": e.matches,
                "cmc": e.cmc,
                "cqc": e.cqc,
                "roc": e.roc,
                "seconds_per_shape": secs,
            }),
        );
    }
    let results = json!({
        "dataset": c.name,
        "pairs": pairs,
        "direction": "source -> target of test_pairs.txt",
        "options": {"k": o.k, "e_low": o.e_low, "alpha": o.alpha, "area_weighted_delta": o.area_weighted_delta},
        "descriptors": descriptors,
        "peer_maps": peer_maps,
        "seconds": seconds,
    });
    std::fs::write(
        o.out.join("results.json"),
        serde_json::to_string_pretty(&results)?,
    )?;
    let mut md = format!(
        "# Evaluation: {} — first {pairs} pairs of test_pairs.txt\n\nNearest neighbours in descriptor space, heat-method geodesic error normalised by √area, asymmetric protocol (a match to the mirror point counts as wrong). Total {seconds:.0} s.\n\n| descriptor | mean error | symmetry-tolerant | nearer the mirror | CMC@1 | CMC@10 | CQC@0.05 | s/shape (all descriptors together) |\n|---|---|---|---|---|---|---|---|\n",
        c.name
    );
    for (name, e, secs) in evals {
        let cqc05 = cqc_at(e, 0.05);
        md.push_str(&format!(
            "| {name} | {:.3} | {:.3} | {:.2} | {:.3} | {:.3} | {:.3} | {secs:.1} |\n",
            e.mean_geodesic_error, e.sym_tolerant_error, e.flip_rate, e.cmc[0].1, e.cmc[9].1, cqc05
        ));
    }
    if !peers.is_empty() {
        md.push_str("\nPeers' maps (`maps/*.zip`), evaluated by the same code on the pairs they cover:\n\n| method | pairs | mean error | symmetry-tolerant | nearer the mirror | CQC@0.05 |\n|---|---|---|---|---|---|\n");
        for (name, e) in peers {
            let cqc05 = cqc_at(e, 0.05);
            md.push_str(&format!(
                "| {name} | {} | {:.3} | {:.3} | {:.2} | {:.3} |\n",
                e.pairs, e.mean_geodesic_error, e.sym_tolerant_error, e.flip_rate, cqc05
            ));
        }
    }
    std::fs::write(o.out.join("report.md"), md)?;
    println!(
        "wrote {} and {}",
        o.out.join("results.json").display(),
        o.out.join("report.md").display()
    );
    Ok(())
}
