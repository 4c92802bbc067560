//! `cargo xtask bench-maps`: dense maps on the same pairs through our pipeline and pyFM's, in
//! one run. Both sides get their eigenbases and descriptors untimed; the seconds are from those
//! to the final pointwise map (our `dense_map`; pyFM's fit + ZoomOut + read-off). The errors are
//! the evaluation's: heat-method geodesics at every ground-truth landmark, over √area.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use std::time::Instant;

use asmw_descriptor::{describe, lbo_basis, DescriptorConfig, DescriptorKind};
use asmw_eval::dataset::Collection;
use asmw_eval::geodesic::HeatGeodesics;
use asmw_match::{dense_map, nearest_neighbours, Basis, MapShape, PipelineOptions, Refinement};
use asmw_mesh::{io, RepairOptions, TriMesh};
use asmw_wavelet::Spectrum;
use faer::Mat;
use serde_json::json;

struct Shape {
    mesh: TriMesh,
    descriptors: Mat<f64>,
    /// How a reflection permutes the descriptor columns.
    mirror: Vec<usize>,
    basis: Spectrum,
    /// Ground-truth landmarks in mesh numbering (None where repair removed the file vertex).
    landmarks: Vec<Option<usize>>,
}

/// One method's maps, one per directed pair, and their seconds.
#[derive(Default)]
struct Method {
    maps: Vec<Vec<usize>>,
    seconds: Vec<f64>,
    errors: Vec<f64>,
}

struct Args {
    dataset: PathBuf,
    pairs: usize,
    out: PathBuf,
    peer: bool,
    both: bool,
    /// Midpoint subdivisions of every mesh (larger meshes with the same landmarks).
    subdivide: usize,
    /// Then decimated to this many vertices ([`TriMesh::decimate`]; landmarks go to the kept
    /// vertex of their region): sizes between the subdivision levels, e.g. 50K.
    decimate: Option<usize>,
    /// Farthest-point samples for ZoomOut's intermediate iterations (None: the default; Some(0):
    /// every vertex).
    samples: Option<usize>,
    /// Our pipeline (None: the default).
    refine: Option<Refinement>,
    /// `both-ways`' second-fit size (None: the default; Some(0): off).
    second_fit: Option<usize>,
    trust: Option<f64>,
    no_nearest_opinion: bool,
    no_discrete_opinion: bool,
    no_joint_choice: bool,
    symmetry_k_final: Option<usize>,
    symmetry_step: Option<usize>,
    /// Coarse matching's vertex count (None: the default; Some(0): off).
    coarse: Option<usize>,
    /// Coarse matching's threshold (None: the default).
    coarse_above: Option<usize>,
}

fn usage(msg: &str) -> ExitCode {
    eprintln!(
        "bench-maps: {msg}\nusage: cargo xtask bench-maps [--dataset DIR] [--pairs N] [--out DIR] [--both-directions] [--subdivide N] [--decimate N] [--samples N] [--refine METHOD] [--second-fit K] [--trust SCORE] [--no-nearest-opinion] [--no-discrete-opinion] [--no-joint-choice] [--symmetry-k-final K] [--symmetry-step N] [--coarse N] [--coarse-above N] [--no-peer]"
    );
    ExitCode::from(2)
}

/// A flag's value parsed as `T` (a count or a number) that `ok` accepts, or the flag's message.
pub(crate) fn number<T: std::str::FromStr + Copy>(
    value: Option<&String>,
    ok: impl Fn(T) -> bool,
    message: &str,
) -> Result<T, String> {
    value
        .and_then(|v| v.parse().ok())
        .filter(|&n| ok(n))
        .ok_or_else(|| message.to_string())
}

fn parse(args: &[String]) -> Result<Args, String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut a = Args {
        dataset: root.join("../shared/datasets/FAUST_r"),
        pairs: 8,
        out: PathBuf::from("results-bench-maps"),
        peer: true,
        both: false,
        subdivide: 0,
        decimate: None,
        samples: None,
        refine: None,
        second_fit: None,
        trust: None,
        no_nearest_opinion: false,
        no_discrete_opinion: false,
        no_joint_choice: false,
        symmetry_k_final: None,
        symmetry_step: None,
        coarse: None,
        coarse_above: None,
    };
    let mut it = args.iter();
    while let Some(x) = it.next() {
        match x.as_str() {
            "--dataset" => a.dataset = it.next().ok_or("--dataset needs a folder")?.into(),
            "--out" => a.out = it.next().ok_or("--out needs a folder")?.into(),
            "--pairs" => {
                a.pairs = number(it.next(), |n| n > 0, "--pairs needs a positive integer")?
            }
            "--subdivide" => a.subdivide = number(it.next(), |n| n <= 4, "--subdivide needs 0..4")?,
            "--decimate" => {
                a.decimate = Some(number(
                    it.next(),
                    |n| n >= 100,
                    "--decimate needs a vertex count of at least 100",
                )?)
            }
            "--samples" => {
                a.samples = Some(number(
                    it.next(),
                    |_| true,
                    "--samples needs a count (0: every vertex)",
                )?)
            }
            "--refine" => {
                let v = it.next().ok_or("--refine needs a pipeline")?;
                a.refine = Some(
                    Refinement::parse(v)
                        .filter(|&r| r != Refinement::None)
                        .ok_or_else(|| {
                            format!("unknown pipeline {v:?}: {} (not none)", Refinement::names())
                        })?,
                );
            }
            "--no-nearest-opinion" => a.no_nearest_opinion = true,
            "--no-discrete-opinion" => a.no_discrete_opinion = true,
            "--no-joint-choice" => a.no_joint_choice = true,
            "--trust" => {
                a.trust = Some(number(
                    it.next(),
                    |t: f64| t.is_finite() && t >= 0.0,
                    "--trust needs a map score >= 0 (0: never trusted)",
                )?)
            }
            "--symmetry-k-final" => {
                a.symmetry_k_final = Some(number(
                    it.next(),
                    |k: usize| k > 0,
                    "--symmetry-k-final needs a positive basis size",
                )?)
            }
            "--symmetry-step" => {
                a.symmetry_step = Some(number(
                    it.next(),
                    |_| true,
                    "--symmetry-step needs a step (0: the pipeline's own)",
                )?)
            }
            "--second-fit" => {
                a.second_fit = Some(number(
                    it.next(),
                    |_| true,
                    "--second-fit needs a basis size (0: off)",
                )?)
            }
            "--coarse" => {
                a.coarse = Some(number(
                    it.next(),
                    |_| true,
                    "--coarse needs a vertex count (0: off)",
                )?)
            }
            "--coarse-above" => {
                a.coarse_above = Some(number(
                    it.next(),
                    |_| true,
                    "--coarse-above needs a vertex count",
                )?)
            }
            "--no-peer" => a.peer = false,
            "--both-directions" => a.both = true,
            other => return Err(format!("unknown argument {other}")),
        }
    }
    Ok(a)
}

/// Coarse matching from `--coarse N` (0: off) and `--coarse-above M`, over the defaults.
fn coarse_options(vertices: Option<usize>, above: Option<usize>) -> Option<asmw_match::Coarse> {
    let d = asmw_match::Coarse::default();
    match vertices {
        Some(0) => None,
        v => {
            let vertices = v.unwrap_or(d.vertices);
            Some(asmw_match::Coarse {
                vertices,
                above: above.unwrap_or(d.above.max(vertices)),
            })
        }
    }
}

/// The CPU's model name and widest SIMD level, from /proc/cpuinfo.
pub(crate) fn cpu() -> (String, &'static str) {
    let info = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let model = info
        .lines()
        .find_map(|l| l.strip_prefix("model name"))
        .map(|l| l.trim_start_matches([' ', '\t', ':']).to_string())
        .unwrap_or_else(|| "unknown CPU".into());
    let flags: BTreeSet<&str> = info
        .lines()
        .find_map(|l| l.strip_prefix("flags"))
        .map(|l| l.split_whitespace().collect())
        .unwrap_or_default();
    let simd = if flags.contains("avx512f") {
        "AVX-512"
    } else if flags.contains("avx2") {
        "AVX2"
    } else {
        "SSE"
    };
    (model, simd)
}

fn load(
    collection: &Collection,
    name: &str,
    k: usize,
    subdivide: usize,
    decimate: Option<usize>,
) -> Result<Shape, String> {
    let path = collection.mesh_path(name);
    let mut loaded = io::read_mesh(&path, &RepairOptions::default()).map_err(|e| e.to_string())?;
    for m in loaded.report.messages() {
        eprintln!("{}: {m}", path.display());
    }
    // Midpoint subdivision keeps every vertex's number, so the landmarks stay.
    for _ in 0..subdivide {
        loaded.mesh = loaded
            .mesh
            .subdivide_midpoint()
            .map_err(|e| e.to_string())?;
    }
    // Decimation keeps a subset of the vertices: a landmark goes to its region's kept vertex
    // (within about one coarse edge of where it was).
    let mut region: Option<Vec<u32>> = None;
    if let Some(n) = decimate.filter(|&n| n < loaded.mesh.vertex_count()) {
        let d = loaded.mesh.decimate(n).map_err(|e| e.to_string())?;
        loaded.mesh = d.mesh;
        region = Some(d.cluster);
    }
    let to_mesh = loaded.report.file_to_mesh();
    let cfg = DescriptorConfig::new(DescriptorKind::Asmwd);
    let descriptors = describe(&loaded.mesh, &cfg)
        .map_err(|e| format!("{name}: {e}"))?
        .values;
    let basis = lbo_basis(&loaded.mesh, k, &cfg).map_err(|e| format!("{name}: {e}"))?;
    let landmarks = collection
        .landmarks(name)
        .map_err(|e| e.to_string())?
        .into_iter()
        .map(|v| {
            let x = to_mesh.get(v).copied().flatten()?;
            Some(region.as_ref().map_or(x, |r| r[x as usize]) as usize)
        })
        .collect();
    Ok(Shape {
        mesh: loaded.mesh,
        descriptors,
        mirror: asmw_descriptor::mirror_columns(&cfg),
        basis,
        landmarks,
    })
}

fn map_shape(s: &Shape) -> Result<MapShape<'_>, String> {
    Ok(MapShape {
        mesh: &s.mesh,
        basis: Some(
            Basis::new(s.basis.values(), s.basis.vectors().as_ref(), s.basis.mass())
                .map_err(|e| e.to_string())?,
        ),
        descriptors: s.descriptors.as_ref(),
        mirror: Some(&s.mirror),
        symmetry: None,
    })
}

/// pyFM's maps (wks, asmwd) for every directed pair, or why not.
fn peer(
    out: &Path,
    names: &[String],
    directed: &[(String, String)],
    nn: &[Vec<usize>],
    shapes: &HashMap<String, Shape>,
) -> Result<(Method, Method), String> {
    let dir = out.join("meshes");
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut job_shapes = serde_json::Map::new();
    for n in names {
        let p = dir.join(format!("{n}.off"));
        io::write_mesh(&p, &shapes[n].mesh, None).map_err(|e| e.to_string())?;
        job_shapes.insert(n.clone(), json!({ "mesh": p }));
    }
    let pairs: Vec<_> = directed
        .iter()
        .zip(nn)
        .map(|((s, t), m)| json!({"source": s, "target": t, "nn": m}))
        .collect();
    let job = out.join("pyfm_job.json");
    let result = out.join("pyfm_maps.json");
    std::fs::write(
        &job,
        serde_json::to_vec(&json!({"shapes": job_shapes, "pairs": pairs})).unwrap_or_default(),
    )
    .map_err(|e| format!("{}: {e}", job.display()))?;
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/pyfm_maps.py");
    let status = Command::new("python3")
        .arg(&script)
        .arg(&job)
        .arg(&result)
        .env("OPENBLAS_NUM_THREADS", "2")
        .env("OMP_NUM_THREADS", "2")
        .status()
        .map_err(|e| format!("cannot run python3: {e}"))?;
    match status.code() {
        Some(0) => {}
        Some(3) => return Err("pyFM is not installed (pip install pyfmaps): peer skipped".into()),
        _ => return Err(format!("{} failed ({status})", script.display())),
    }
    let v: serde_json::Value = serde_json::from_slice(
        &std::fs::read(&result).map_err(|e| format!("{}: {e}", result.display()))?,
    )
    .map_err(|e| e.to_string())?;
    let mut wks = Method::default();
    let mut asmwd = Method::default();
    let got = v["pairs"].as_array().ok_or("pyFM wrote no pairs")?;
    if got.len() != directed.len() {
        return Err(format!(
            "pyFM wrote {} of {} pairs",
            got.len(),
            directed.len()
        ));
    }
    for (p, (_, t)) in got.iter().zip(directed) {
        for (m, key) in [(&mut wks, "wks"), (&mut asmwd, "asmwd")] {
            let map: Vec<usize> = p[key]["map"]
                .as_array()
                .ok_or("pyFM wrote no map")?
                .iter()
                .map(|x| x.as_u64().map(|x| x as usize))
                .collect::<Option<_>>()
                .ok_or("pyFM wrote a bad map")?;
            if let Some(&bad) = map.iter().find(|&&x| x >= shapes[t].mesh.vertex_count()) {
                return Err(format!("pyFM mapped to vertex {bad} of {t}"));
            }
            m.maps.push(map);
            m.seconds
                .push(p[key]["seconds"].as_f64().unwrap_or(f64::NAN));
        }
    }
    Ok((wks, asmwd))
}

/// Fills every method's mean error per directed pair: one heat-method field per distinct target
/// landmark, shared by every pair into that target.
fn errors(
    directed: &[(String, String)],
    shapes: &HashMap<String, Shape>,
    methods: &mut [&mut Method],
) -> Result<(), String> {
    for m in methods.iter_mut() {
        m.errors = vec![0.0; directed.len()];
    }
    let mut by_target: BTreeMap<&str, Vec<usize>> = BTreeMap::new();
    for (i, (_, t)) in directed.iter().enumerate() {
        by_target.entry(t).or_default().push(i);
    }
    for (t, pairs) in by_target {
        let target = &shapes[t];
        let geo = HeatGeodesics::new(&target.mesh, 1.0).map_err(|e| e.to_string())?;
        let scale = target.mesh.total_area().sqrt();
        let truth: Vec<Vec<(usize, usize)>> = pairs
            .iter()
            .map(|&i| {
                let s = &shapes[&directed[i].0];
                s.landmarks
                    .iter()
                    .zip(&target.landmarks)
                    .filter_map(|(a, b)| Some(((*a)?, (*b)?)))
                    .collect()
            })
            .collect();
        let sources: Vec<usize> = truth
            .iter()
            .flatten()
            .map(|&(_, b)| b)
            .collect::<BTreeSet<_>>()
            .into_iter()
            .collect();
        let index: HashMap<usize, usize> =
            sources.iter().enumerate().map(|(i, &v)| (v, i)).collect();
        let mut sums = vec![vec![0.0; pairs.len()]; methods.len()];
        for chunk in sources.chunks(256) {
            let fields = {
                use rayon::prelude::*;
                chunk
                    .par_chunks(64)
                    .map(|c| geo.distances(c))
                    .collect::<Result<Vec<_>, _>>()
                    .map_err(|e| e.to_string())?
            };
            let fields: Vec<&Vec<f64>> = fields.iter().flatten().collect();
            let base = index[&chunk[0]];
            for (pi, (&i, tr)) in pairs.iter().zip(&truth).enumerate() {
                for &(a, b) in tr {
                    let j = index[&b];
                    if j < base || j >= base + chunk.len() {
                        continue;
                    }
                    let field = fields[j - base];
                    for (mi, m) in methods.iter().enumerate() {
                        sums[mi][pi] += field[m.maps[i][a]] / scale;
                    }
                }
            }
        }
        for (pi, (&i, tr)) in pairs.iter().zip(&truth).enumerate() {
            for (mi, m) in methods.iter_mut().enumerate() {
                m.errors[i] = sums[mi][pi] / tr.len().max(1) as f64;
            }
        }
    }
    Ok(())
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

fn summary(m: &Method, directed: &[(String, String)]) -> serde_json::Value {
    let (worst, at) =
        m.errors
            .iter()
            .enumerate()
            .fold((0.0f64, 0), |b, (i, &e)| if e > b.0 { (e, i) } else { b });
    json!({
        "mean_geodesic_error": mean(&m.errors),
        "worst_pair_error": worst,
        "worst_pair": directed.get(at).map(|(s, t)| format!("{s} -> {t}")),
        "pairs_above_0.06": m.errors.iter().filter(|&&e| e > 0.06).count(),
        "seconds_per_pair": mean(&m.seconds),
        "errors": m.errors,
        "seconds": m.seconds,
    })
}

pub(crate) fn run(args: &[String]) -> ExitCode {
    let a = match parse(args) {
        Ok(a) => a,
        Err(e) => return usage(&e),
    };
    let collection = match Collection::open(&a.dataset) {
        Ok(c) if !c.pairs.is_empty() => c,
        Ok(_) => return usage(&format!("{}: no pairs", a.dataset.display())),
        Err(e) => {
            eprintln!("bench-maps: {e} (the datasets folder is ../shared/datasets; --dataset DIR for another)");
            return ExitCode::from(2);
        }
    };
    if let Err(e) = std::fs::create_dir_all(&a.out) {
        eprintln!("bench-maps: {}: {e}", a.out.display());
        return ExitCode::FAILURE;
    }
    let mut directed = Vec::new();
    for p in collection.pairs.iter().take(a.pairs) {
        directed.push((p.source.clone(), p.target.clone()));
        if a.both {
            directed.push((p.target.clone(), p.source.clone()));
        }
    }
    let names: Vec<String> = directed
        .iter()
        .flat_map(|(s, t)| [s.clone(), t.clone()])
        .collect::<BTreeSet<_>>()
        .into_iter()
        .collect();
    let mut opts = PipelineOptions::default();
    if let Some(n) = a.samples {
        opts.samples = (n > 0).then_some(n);
    }
    if let Some(r) = a.refine {
        opts.refinement = r;
    }
    if let Some(k) = a.second_fit {
        opts.second_fit.k = k;
    }
    if let Some(t) = a.trust {
        opts.trust = t;
    }
    opts.nearest_opinion = !a.no_nearest_opinion;
    opts.discrete_opinion = !a.no_discrete_opinion;
    opts.joint_choice = !a.no_joint_choice;
    if let Some(k) = a.symmetry_k_final {
        opts.flips.symmetry_k_final = Some(k);
    }
    if let Some(s) = a.symmetry_step {
        opts.flips.symmetry_step = (s > 0).then_some(s);
    }
    opts.coarse = coarse_options(a.coarse, a.coarse_above);
    if let Err(e) = opts.check() {
        eprintln!("bench-maps: {e}");
        return ExitCode::FAILURE;
    }
    let k = opts.zoomout.k_final.max(opts.fit.k_from);
    let mut shapes = HashMap::new();
    for (i, n) in names.iter().enumerate() {
        let t = Instant::now();
        match load(&collection, n, k, a.subdivide, a.decimate) {
            Ok(s) => {
                eprintln!(
                    "shapes [{}/{}] {n}: {} vertices, ASMWD and {k} eigenpairs ({:.1} s)",
                    i + 1,
                    names.len(),
                    s.mesh.vertex_count(),
                    t.elapsed().as_secs_f64()
                );
                shapes.insert(n.clone(), s);
            }
            Err(e) => {
                eprintln!("bench-maps: {e}");
                return ExitCode::from(2);
            }
        }
    }
    let mut ours = Method::default();
    // The like-for-like peer of pyFM's ZoomOut from our nearest-neighbour map: ours from it.
    let mut ours_zoomout = Method::default();
    let zoomout_opts = PipelineOptions {
        refinement: Refinement::ZoomOut,
        ..opts
    };
    let mut stage_sums: BTreeMap<&'static str, f64> = BTreeMap::new();
    let mut nn = Vec::new();
    for (i, (s, t)) in directed.iter().enumerate() {
        let result = map_shape(&shapes[s]).and_then(|ms| {
            let mt = map_shape(&shapes[t])?;
            let n =
                nearest_neighbours(ms.descriptors, mt.descriptors).map_err(|e| e.to_string())?;
            let clock = Instant::now();
            let d = dense_map(&ms, &mt, &opts).map_err(|e| e.to_string())?;
            let secs = clock.elapsed().as_secs_f64();
            let clock = Instant::now();
            let z = dense_map(&ms, &mt, &zoomout_opts).map_err(|e| e.to_string())?;
            Ok((n, d, secs, z.map, clock.elapsed().as_secs_f64()))
        });
        match result {
            Ok((n, d, secs, zmap, zsecs)) => {
                let stages: Vec<String> = d
                    .stages
                    .iter()
                    .map(|(name, t)| format!("{name} {:.3}", t.as_secs_f64()))
                    .collect();
                for (name, t) in &d.stages {
                    *stage_sums.entry(name).or_default() += t.as_secs_f64();
                }
                eprintln!(
                    "ours [{}/{}] {s} -> {t}: {secs:.2} s ({}); zoomout from the NN map {zsecs:.2} s",
                    i + 1,
                    directed.len(),
                    stages.join(", ")
                );
                nn.push(n);
                ours.maps.push(d.map);
                ours.seconds.push(secs);
                ours_zoomout.maps.push(zmap);
                ours_zoomout.seconds.push(zsecs);
            }
            Err(e) => {
                eprintln!("bench-maps: {s} -> {t}: {e}");
                return ExitCode::FAILURE;
            }
        }
    }
    let peers = if a.peer {
        match peer(&a.out, &names, &directed, &nn, &shapes) {
            Ok(p) => Some(p),
            Err(e) => {
                eprintln!("note: {e}");
                None
            }
        }
    } else {
        eprintln!("note: peer disabled (--no-peer)");
        None
    };
    let mut nn_method = Method {
        maps: nn,
        seconds: vec![0.0; directed.len()],
        errors: Vec::new(),
    };
    let result = match peers {
        Some((mut wks, mut asmwd)) => errors(
            &directed,
            &shapes,
            &mut [
                &mut ours,
                &mut ours_zoomout,
                &mut nn_method,
                &mut wks,
                &mut asmwd,
            ],
        )
        .map(|_| Some((wks, asmwd))),
        None => errors(
            &directed,
            &shapes,
            &mut [&mut ours, &mut ours_zoomout, &mut nn_method],
        )
        .map(|_| None),
    };
    let peers = match result {
        Ok(p) => p,
        Err(e) => {
            eprintln!("bench-maps: geodesics: {e}");
            return ExitCode::FAILURE;
        }
    };
    let (model, simd) = cpu();
    let threads = rayon::current_num_threads();
    let mut bench = json!({
        "dataset": collection.name,
        "pairs": a.pairs.min(collection.pairs.len()),
        "directed_pairs": directed.len(),
        "both_directions": a.both,
        "subdivisions": a.subdivide,
        "decimated_to": a.decimate,
        "vertices_per_shape": mean(
            &names
                .iter()
                .map(|n| shapes[n].mesh.vertex_count() as f64)
                .collect::<Vec<_>>()
        ),
        "cpu": model,
        "simd": simd,
        "threads": threads,
        "pipeline": opts.refinement.name(),
        "second_fit": opts.second_fit.k,
        "trust": opts.trust,
        "nearest_opinion": opts.nearest_opinion,
        "discrete_opinion": opts.discrete_opinion,
        "joint_choice": opts.joint_choice,
        "symmetry_k_final": opts.flips.symmetry_k_final,
        "symmetry_step": opts.flips.symmetry_step,
        "samples": opts.samples,
        "coarse": opts.coarse.map(|c| json!({"above": c.above, "vertices": c.vertices})),
        "ours": summary(&ours, &directed),
        "ours_zoomout": summary(&ours_zoomout, &directed),
        "ours_stage_seconds_per_pair": stage_sums
            .iter()
            .map(|(k, v)| (k.to_string(), json!(v / directed.len().max(1) as f64)))
            .collect::<serde_json::Map<_, _>>(),
        "nearest_neighbours": {"mean_geodesic_error": mean(&nn_method.errors)},
        "directed": directed.iter().map(|(s, t)| format!("{s} -> {t}")).collect::<Vec<_>>(),
    });
    println!(
        "{} pairs of {} ({}), {model} ({simd}), {threads} threads; seconds per pair from \
         descriptors and eigenbases to the final pointwise map",
        directed.len(),
        collection.name,
        if a.both {
            "both directions"
        } else {
            "one direction"
        }
    );
    println!(
        "{:<34} {:>10} {:>10} {:>8} {:>10} {:>12}",
        "pipeline", "mean err", "worst", ">0.06", "s / pair", "pyFM / ours"
    );
    let line = |name: &str, m: &Method, ratio: Option<f64>| {
        let worst = m.errors.iter().copied().fold(0.0, f64::max);
        println!(
            "{:<34} {:>10.4} {:>10.3} {:>8} {:>10.2} {:>12}",
            name,
            mean(&m.errors),
            worst,
            m.errors.iter().filter(|&&e| e > 0.06).count(),
            mean(&m.seconds),
            ratio.map(|r| format!("{r:.1}x")).unwrap_or_default()
        );
    };
    println!(
        "{:<34} {:>10.4}",
        "ASMWD nearest neighbours",
        mean(&nn_method.errors)
    );
    line(
        &format!("ours: ASMWD {}", opts.refinement.name()),
        &ours,
        None,
    );
    line("ours: ZoomOut from ASMWD NN map", &ours_zoomout, None);
    if let Some((wks, asmwd)) = &peers {
        let r = |m: &Method, by: &Method| mean(&m.seconds) / mean(&by.seconds).max(1e-12);
        line("pyFM: WKS fmap + ZoomOut", wks, Some(r(wks, &ours)));
        line(
            "pyFM: ZoomOut from ASMWD NN map",
            asmwd,
            Some(r(asmwd, &ours)),
        );
        println!(
            "pyFM's ZoomOut from the NN map against ours from the same map: {:.1}x",
            r(asmwd, &ours_zoomout)
        );
        bench["pyfm_wks"] = summary(wks, &directed);
        bench["pyfm_asmwd"] = summary(asmwd, &directed);
    } else {
        bench["pyfm_wks"] = serde_json::Value::Null;
        bench["pyfm_asmwd"] = serde_json::Value::Null;
    }
    let path = a.out.join("bench.json");
    match serde_json::to_string_pretty(&bench)
        .map_err(|e| e.to_string())
        .and_then(|s| std::fs::write(&path, s).map_err(|e| e.to_string()))
    {
        Ok(()) => {
            eprintln!("wrote {}", path.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("bench-maps: {}: {e}", path.display());
            ExitCode::FAILURE
        }
    }
}
