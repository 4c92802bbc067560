//! `cargo xtask eval`: descriptors → nearest-neighbour maps (both directions of every pair) →
//! geodesic errors and curves, on the embedded synthetic collection or a BCICP-layout folder
//! (FAUST_r, TOSCA_r), written to `DIR/results.json`, `DIR/report.md` and CMC/ROC/CQC plots.

mod args;
mod cache;
mod progress;
pub(crate) mod report;

use std::collections::{BTreeMap, HashMap};
use std::process::ExitCode;
use std::time::Instant;

use asmw_descriptor::{
    describe_all, lbo_basis, ColumnNormalisation, DescriptorConfig, DescriptorKind,
    EigenvalueScaling,
};
use asmw_eval::synthetic::SyntheticCollection;
use asmw_eval::{evaluate, Collection, HeatGeodesics, Pair, PairErrors};
use asmw_match::{
    dense_map, nearest_and_true_ranks, Basis, DiscreteOptions, FitOptions, MapShape,
    PipelineOptions, Refinement, ZoomOutOptions,
};
use asmw_mesh::{io, RepairOptions, TriMesh};
use asmw_wavelet::Spectrum;
use faer::Mat;
use rayon::prelude::*;

pub use args::{Args, SyntheticArgs, SyntheticCommand};
use cache::Cache;
use progress::Progress;

/// `cargo xtask synthetic`: the collection alone, for the CLI examples and other tools.
pub fn synthetic(args: &[String]) -> ExitCode {
    crate::task::<SyntheticCommand>("synthetic", args, |a| {
        write_synthetic(&a.synthetic, &a.out).map(|_| ())
    })
}

fn write_synthetic(a: &SyntheticArgs, dir: &std::path::Path) -> Result<Collection, Failure> {
    let opts = a.options();
    let t = Instant::now();
    let c = SyntheticCollection::generate(&opts).map_err(bad_input)?;
    let col = c.write_bcicp(dir).map_err(bad_input)?;
    eprintln!(
        "synthetic collection: {} shapes of {} vertices ({} subjects × {} poses, seed {}), {} pairs, written to {} in {:.1} s",
        c.shapes.len(),
        c.symmetry.len(),
        opts.subjects,
        opts.poses,
        opts.seed,
        c.pairs.len(),
        dir.display(),
        t.elapsed().as_secs_f64()
    );
    Ok(col)
}

/// A shape loaded with its descriptors.
struct Shape {
    mesh: TriMesh,
    file_to_mesh: Vec<Option<u32>>,
    descriptors: Vec<Mat<f64>>,
    seconds: Vec<f64>,
    /// The isotropic eigenbasis the refinements work in (only when refining).
    basis: Option<Spectrum>,
    /// Per descriptor, the shape's intrinsic symmetry as the refinements' repairs make it
    /// (`asmw_match::shape_symmetry`), made once per shape where a refinement needs it.
    symmetries: Vec<Option<Vec<usize>>>,
}

impl Shape {
    /// Its symmetry with descriptor `ki`, if made.
    fn symmetry(&self, ki: usize) -> Option<&[usize]> {
        self.symmetries.get(ki).and_then(|x| x.as_deref())
    }
}

/// What the refinements need: the pipelines' options, which pipelines and which descriptors.
struct Refinements {
    methods: Vec<Refinement>,
    descriptors: Vec<usize>,
    /// Per evaluated descriptor, how a reflection permutes its columns.
    mirrors: Vec<Vec<usize>>,
    options: PipelineOptions,
    basis_k: usize,
}

impl Refinements {
    /// The (descriptor index, refinement) of refined map `j`: descriptors outer, methods inner,
    /// the order `match_pair` computes them in.
    fn slot(&self, j: usize) -> (usize, Refinement) {
        let m = self.methods.len();
        (self.descriptors[j / m], self.methods[j % m])
    }
}

/// Mean of a pair's errors (0 for none).
fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

/// A pair in one direction.
#[derive(Clone)]
struct Directed {
    source: String,
    target: String,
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

fn row_dist(a: &Mat<f64>, i: usize, b: &Mat<f64>, j: usize) -> f64 {
    (0..a.ncols())
        .map(|c| (a[(i, c)] - b[(j, c)]).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// Everything computed for one directed pair before the geodesic errors are filled in.
struct Pending {
    d: Directed,
    lb: Vec<usize>,
    sb: Option<Vec<usize>>,
    preds: Vec<Vec<usize>>,
    partial: Vec<PairErrors>,
    peers: Vec<(usize, Vec<Option<usize>>)>,
    /// Seconds of each refined map, the entries of `preds`/`partial` after the raw ones, in
    /// [`Refinements::slot`] order.
    refined_seconds: Vec<f64>,
}

pub fn run(args: &[String]) -> ExitCode {
    crate::task::<Args>("eval", args, evaluate_all)
}

use crate::Failure;

fn bad_input(e: impl std::fmt::Display) -> Failure {
    (2, e.to_string())
}

fn configs(a: &Args) -> Result<Vec<DescriptorConfig>, Failure> {
    a.descriptors
        .iter()
        .map(|s| {
            let kind = DescriptorKind::parse(s).ok_or_else(|| {
                bad_input(format!(
                    "unknown descriptor {s:?} ({})",
                    DescriptorKind::names()
                ))
            })?;
            let mut c = DescriptorConfig {
                k: a.k,
                ..DescriptorConfig::new(kind)
            };
            if kind == DescriptorKind::Asmwd {
                asmwd_overrides(a, &mut c)?;
            }
            if let Some(r) = a.smoothing_rings {
                c.curvature.smoothing_rings = r;
            }
            c.awft.scaling = EigenvalueScaling::parse(&a.awft_scaling).ok_or_else(|| {
                bad_input(format!(
                    "--awft-scaling {:?}: expected ratio or none",
                    a.awft_scaling
                ))
            })?;
            Ok(c)
        })
        .collect()
}

/// The sweep's ASMWD options (the competitors keep their authors' defaults).
fn asmwd_overrides(a: &Args, c: &mut DescriptorConfig) -> Result<(), Failure> {
    if let Some(e) = a.e_low {
        c.scales.e_low = e;
    }
    if !a.alpha.is_empty() {
        c.alphas = a.alpha.clone();
    }
    if let Some(l) = a.angles {
        c.angles = l;
    }
    if let Some(j) = a.scales {
        c.scales.count = j;
    }
    if let Some(cols) = &a.columns {
        c.columns = ColumnNormalisation::parse(cols).ok_or_else(|| {
            bad_input(format!("--columns {cols:?}: expected area-rms, l2 or none"))
        })?;
    }
    if a.area_weighted_delta {
        c.delta = asmw_wavelet::DeltaNormalisation::AreaWeighted;
    }
    Ok(())
}

fn open_collection(a: &Args) -> Result<Collection, Failure> {
    if a.dataset == "synthetic" {
        let col = write_synthetic(&a.synthetic, &a.out.join("synthetic"))?;
        Ok(Collection {
            name: "synthetic".into(),
            ..col
        })
    } else {
        Collection::open(&a.dataset).map_err(bad_input)
    }
}

fn load_shapes(
    names: &[String],
    collection: &Collection,
    cfgs: &[DescriptorConfig],
    cache: &Cache,
    basis_k: Option<usize>,
    repair: &RepairOptions,
) -> Result<HashMap<String, Shape>, Failure> {
    let mut progress = Progress::new("descriptors", names.len() as u64);
    let mut shapes = HashMap::new();
    for name in names {
        let path = collection.mesh_path(name);
        let bytes =
            std::fs::read(&path).map_err(|e| bad_input(format!("{}: {e}", path.display())))?;
        // One read: the bytes key the cache and are parsed here.
        let format = io::Format::from_path(&path).map_err(bad_input)?;
        let loaded = io::parse(&bytes, format)
            .and_then(|raw| raw.repair(repair))
            .map_err(|e| bad_input(e.in_file(&path)))?;
        for m in loaded.report.messages() {
            eprintln!("{}: {m}", path.display());
        }
        let n = loaded.mesh.vertex_count();
        let keys: Vec<String> = cfgs.iter().map(|c| cache::key(&bytes, c)).collect();
        let mut got: Vec<Option<cache::Entry>> = keys.iter().map(|k| cache.get(k, n)).collect();
        let missing: Vec<usize> = (0..cfgs.len()).filter(|&i| got[i].is_none()).collect();
        let t = Instant::now();
        if !missing.is_empty() {
            let todo: Vec<DescriptorConfig> = missing.iter().map(|&i| cfgs[i].clone()).collect();
            let computed =
                describe_all(&loaded.mesh, &todo).map_err(|e| (3, format!("{name}: {e}")))?;
            for (&i, d) in missing.iter().zip(computed) {
                let tm = &d.timings;
                let seconds =
                    (tm.frames + tm.operators + tm.eigensolver_share + tm.transform).as_secs_f64();
                let entry = cache::Entry {
                    values: d.values,
                    seconds,
                };
                cache.put(&keys[i], &entry);
                got[i] = Some(entry);
            }
        }
        let (descriptors, seconds): (Vec<_>, Vec<_>) = got
            .into_iter()
            .flatten()
            .map(|e| (e.values, e.seconds))
            .unzip();
        progress.step(&format!(
            "{name}: {} computed, {} cached ({:.1} s)",
            missing.len(),
            cfgs.len() - missing.len(),
            t.elapsed().as_secs_f64()
        ));
        let basis = basis_k
            .map(|k| lbo_basis(&loaded.mesh, k, &cfgs[0]))
            .transpose()
            .map_err(|e| (3, format!("{name}: eigenbasis: {e}")))?;
        shapes.insert(
            name.clone(),
            Shape {
                file_to_mesh: loaded.report.file_to_mesh(),
                mesh: loaded.mesh,
                descriptors,
                seconds,
                basis,
                symmetries: Vec::new(),
            },
        );
    }
    progress.finish();
    Ok(shapes)
}

/// Each shape's symmetry for every refined descriptor, where a refinement's repairs need it:
/// made once per shape instead of once per pair (the same maps either way).
fn add_symmetries(
    shapes: &mut HashMap<String, Shape>,
    refine: &Refinements,
) -> Result<(), Failure> {
    if !refine.methods.iter().any(|m| m.needs_symmetry()) {
        return Ok(());
    }
    let mut progress = Progress::new("symmetries", shapes.len() as u64);
    let mut names: Vec<String> = shapes.keys().cloned().collect();
    names.sort();
    for name in names {
        let s = &shapes[&name];
        let mut made = vec![None; s.descriptors.len()];
        for &ki in &refine.descriptors {
            let shape = map_shape(s, ki, &refine.mirrors[ki], None)
                .map_err(|e| (3, format!("{name}: {e}")))?;
            let sym = asmw_match::shape_symmetry(&shape, &refine.options)
                .map_err(|e| (3, format!("{name}: symmetry: {e}")))?;
            made[ki] = Some(sym);
        }
        if let Some(s) = shapes.get_mut(&name) {
            s.symmetries = made;
        }
        progress.step(&name);
    }
    progress.finish();
    Ok(())
}

/// A shape's side of a dense map with its `ki`-th descriptor (and its symmetry, if made).
fn map_shape<'a>(
    s: &'a Shape,
    ki: usize,
    mirror: &'a [usize],
    symmetry: Option<&'a [usize]>,
) -> Result<MapShape<'a>, String> {
    let sp = s.basis.as_ref().ok_or("no eigenbasis")?;
    Ok(MapShape {
        mesh: &s.mesh,
        basis: Some(
            Basis::new(sp.values(), sp.vectors().as_ref(), sp.mass()).map_err(|e| e.to_string())?,
        ),
        descriptors: s.descriptors[ki].as_ref(),
        mirror: Some(mirror),
        symmetry,
    })
}

/// For `ASMW_EVAL_CANDIDATES=1` (choosing `best`'s score): a candidate map's Euclidean landmark
/// error / √area (a quick stand-in for the geodesic one), the fraction of target vertices it
/// hits, and, where the target has symmetric landmarks `sym`, the share of landmarks that land
/// nearer their mirror point than their own (NaN without).
fn diagnose(
    b: &TriMesh,
    map: &[usize],
    truth: &[(usize, usize)],
    sym: Option<&[usize]>,
) -> (f64, f64, f64) {
    let pb = b.positions();
    let d2 = |p: [f64; 3], q: [f64; 3]| {
        (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)
    };
    let scale = b.total_area().sqrt();
    let n = truth.len().max(1) as f64;
    let err = truth
        .iter()
        .map(|&(s, t)| d2(pb[map[s]], pb[t]).sqrt() / scale)
        .sum::<f64>()
        / n;
    let mirror = sym.map_or(f64::NAN, |sym| {
        let near = truth
            .iter()
            .zip(sym)
            .filter(|(&(s, t), &m)| d2(pb[map[s]], pb[m]) < d2(pb[map[s]], pb[t]))
            .count();
        near as f64 / n
    });
    let mut hit = vec![false; b.vertex_count()];
    for &t in map {
        hit[t] = true;
    }
    let cover = hit.iter().filter(|&&h| h).count() as f64 / hit.len().max(1) as f64;
    (err, cover, mirror)
}

/// Predictions, ranks and descriptor distances of one directed pair.
fn match_pair(
    d: &Directed,
    collection: &Collection,
    shapes: &HashMap<String, Shape>,
    methods: &[String],
    seed: u64,
    refinements: &Refinements,
) -> Result<Pending, String> {
    let (a, b) = (&shapes[&d.source], &shapes[&d.target]);
    let la_file = collection.landmarks(&d.source).map_err(|e| e.to_string())?;
    let la = to_mesh(&la_file, &a.file_to_mesh, &d.source)?;
    let lb = to_mesh(
        &collection.landmarks(&d.target).map_err(|e| e.to_string())?,
        &b.file_to_mesh,
        &d.target,
    )?;
    if la.len() != lb.len() {
        return Err(format!(
            "{} has {} landmarks, {} has {}",
            d.source,
            la.len(),
            d.target,
            lb.len()
        ));
    }
    let sb = match collection
        .symmetric_landmarks(&d.target)
        .map_err(|e| e.to_string())?
    {
        Some(s) => Some(to_mesh(&s, &b.file_to_mesh, &d.target)?),
        None => None,
    };
    let truth: Vec<(usize, usize)> = la.iter().zip(&lb).map(|(&s, &t)| (s, t)).collect();
    let mut preds = Vec::new();
    let mut partial = Vec::new();
    for (da, db) in a.descriptors.iter().zip(&b.descriptors) {
        let (p, ranks) =
            nearest_and_true_ranks(da.as_ref(), db.as_ref(), &truth).map_err(|e| e.to_string())?;
        let mut state = seed;
        let positive = truth.iter().map(|&(s, t)| row_dist(da, s, db, t)).collect();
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
                row_dist(da, s, db, r)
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
    // Refined maps: the whole source mesh mapped, read at the landmarks.
    let mut refined_seconds = Vec::new();
    for &ki in &refinements.descriptors {
        for &r in &refinements.methods {
            let t = Instant::now();
            let opts = PipelineOptions {
                refinement: r,
                ..refinements.options
            };
            let m = &refinements.mirrors[ki];
            let (from, onto) = (
                map_shape(a, ki, m, a.symmetry(ki))?,
                map_shape(b, ki, m, b.symmetry(ki))?,
            );
            let dense = dense_map(&from, &onto, &opts).map_err(|e| e.to_string())?;
            if std::env::var_os("ASMW_EVAL_CANDIDATES").is_some() && !dense.candidates.is_empty() {
                for c in &dense.candidates {
                    let (err, cover, mirror) = diagnose(&b.mesh, &c.map, &truth, sb.as_deref());
                    let stretch =
                        asmw_match::stretch(&from, &onto, &c.map).map_err(|e| e.to_string())?;
                    let flipped = match from.basis {
                        Some(bs) => asmw_match::flipped_share(
                            &a.mesh,
                            &b.mesh,
                            &bs,
                            &c.map,
                            asmw_match::score::ORIENTATION_SMOOTHING,
                        )
                        .map_err(|e| e.to_string())?,
                        None => f64::NAN,
                    };
                    eprintln!(
                        "candidate {} -> {} {:22} score {:.4} err {:.4} stretch {:.3} cover {:.3} flipped {:.3} mirror {:.2}",
                        d.source, d.target, c.name, c.score, err, stretch, cover, flipped, mirror
                    );
                }
            }
            preds.push(la.iter().map(|&v| dense.map[v]).collect());
            partial.push(PairErrors {
                direct: vec![0.0; la.len()],
                symmetric: sb.as_ref().map(|_| vec![0.0; la.len()]),
                ..Default::default()
            });
            refined_seconds.push(t.elapsed().as_secs_f64());
        }
    }
    // Peers' maps for this direction, where the archive has one (file numbering → mesh).
    let mut peers = Vec::new();
    for (mi, m) in methods.iter().enumerate() {
        if let Some(map) = collection
            .peer_map(m, &d.source, &d.target)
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
            peers.push((mi, p));
        }
    }
    Ok(Pending {
        d: d.clone(),
        lb,
        sb,
        preds,
        partial,
        peers,
        refined_seconds,
    })
}

/// Directed pairs, grouped by target so each target's distance fields are computed once: each
/// pair `(a, b)` is matched a → b (errors measured on b) and, with `both`, b → a (on a).
fn directed_by_target(pairs: &[Pair], both: bool) -> BTreeMap<String, Vec<Directed>> {
    let mut by_target: BTreeMap<String, Vec<Directed>> = BTreeMap::new();
    for p in pairs {
        by_target
            .entry(p.target.clone())
            .or_default()
            .push(Directed {
                source: p.source.clone(),
                target: p.target.clone(),
            });
        if both {
            by_target
                .entry(p.source.clone())
                .or_default()
                .push(Directed {
                    source: p.target.clone(),
                    target: p.source.clone(),
                });
        }
    }
    by_target
}

/// Fills the geodesic errors of every pending pair of one target shape: one heat-method
/// distance field per distinct target vertex among all their true and symmetric landmarks.
fn fill_geodesics(
    target: &Shape,
    pending: &mut [Pending],
    peer_errors: &mut [Vec<(Vec<f64>, Vec<f64>)>],
) -> Result<(), String> {
    let geo = HeatGeodesics::new(&target.mesh, 1.0).map_err(|e| e.to_string())?;
    let scale = target.mesh.total_area().sqrt();
    // uses[v] = (pending index, landmark index, symmetric?)
    let mut uses: BTreeMap<usize, Vec<(usize, usize, bool)>> = BTreeMap::new();
    for (pi, p) in pending.iter().enumerate() {
        for (k, &v) in p.lb.iter().enumerate() {
            uses.entry(v).or_default().push((pi, k, false));
        }
        if let Some(s) = &p.sb {
            for (k, &v) in s.iter().enumerate() {
                uses.entry(v).or_default().push((pi, k, true));
            }
        }
    }
    let sources: Vec<usize> = uses.keys().copied().collect();
    let batch = 64 * rayon::current_num_threads().max(1);
    for group in sources.chunks(batch) {
        let fields: Vec<Vec<Vec<f64>>> = group
            .par_chunks(64)
            .map(|c| geo.distances(c))
            .collect::<Result<_, _>>()
            .map_err(|e| e.to_string())?;
        for (v, field) in group.iter().zip(fields.iter().flatten()) {
            for &(pi, k, sym) in &uses[v] {
                let p = &mut pending[pi];
                for (ki, pred) in p.preds.iter().enumerate() {
                    let e = field[pred[k]] / scale;
                    if sym {
                        if let Some(s) = p.partial[ki].symmetric.as_mut() {
                            s[k] = e;
                        }
                    } else {
                        p.partial[ki].direct[k] = e;
                    }
                }
                for (j, (_, pred)) in p.peers.iter().enumerate() {
                    if let Some(t) = pred[k] {
                        let e = field[t] / scale;
                        let slot = &mut peer_errors[pi][j];
                        if sym {
                            slot.1[k] = e;
                        } else {
                            slot.0[k] = e;
                        }
                    }
                }
            }
        }
    }
    Ok(())
}

fn refinements(a: &Args, cfgs: &[DescriptorConfig]) -> Result<Refinements, Failure> {
    let methods = a
        .refine
        .iter()
        .filter(|s| s.as_str() != "none")
        .map(|s| {
            Refinement::parse(s).ok_or_else(|| {
                bad_input(format!(
                    "unknown refinement {s:?} ({})",
                    Refinement::names()
                ))
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let descriptors = if a.refine_descriptors.is_empty() {
        (0..cfgs.len()).collect()
    } else {
        a.refine_descriptors
            .iter()
            .map(|s| {
                let kind = DescriptorKind::parse(s)
                    .ok_or_else(|| bad_input(format!("unknown descriptor {s:?}")))?;
                cfgs.iter().position(|c| c.kind == kind).ok_or_else(|| {
                    bad_input(format!("--refine-descriptors {s}: not among --descriptors"))
                })
            })
            .collect::<Result<Vec<_>, _>>()?
    };
    let mut discrete = DiscreteOptions::default();
    if let Some(w) = a.discrete_descriptor_weight {
        discrete.descriptor_weight = w;
    }
    let options = PipelineOptions {
        refinement: Refinement::ZoomOut,
        fit: FitOptions {
            k_from: a.k_fit,
            k_to: a.k_fit,
            orientation_weight: a.orientation_weight,
            ..PipelineOptions::default().fit
        },
        zoomout: ZoomOutOptions {
            k_init: a.k_init,
            step: a.step,
            k_final: a.k_final,
            ..ZoomOutOptions::default()
        },
        discrete,
        second_fit: asmw_match::SecondFit {
            k: a.second_fit,
            ..Default::default()
        },
        trust: a.trust,
        nearest_opinion: !a.no_nearest_opinion,
        discrete_opinion: !a.no_discrete_opinion,
        joint_choice: !a.no_joint_choice,
        doubt: a.doubt,
        samples: (a.samples > 0).then_some(a.samples),
        flips: asmw_match::FlipOptions {
            symmetry_k_final: a.symmetry_k_final,
            symmetry_step: (a.symmetry_step > 0).then_some(a.symmetry_step),
            ..Default::default()
        },
        bcicp: asmw_match::BcicpOptions {
            iterations: a.bcicp_iterations,
            ..Default::default()
        },
        bcicp_polish_below: a.bcicp_polish_below,
        ..PipelineOptions::default()
    };
    Ok(Refinements {
        methods,
        descriptors,
        mirrors: cfgs.iter().map(asmw_descriptor::mirror_columns).collect(),
        options,
        basis_k: a.k_final.max(a.k_fit),
    })
}

fn evaluate_all(a: &Args) -> Result<(), Failure> {
    let cfgs = configs(a)?;
    if cfgs.is_empty() {
        return Err(bad_input("no descriptors to evaluate"));
    }
    let refine = refinements(a, &cfgs)?;
    let t0 = Instant::now();
    let collection = open_collection(a)?;
    let pairs: Vec<_> = collection
        .pairs
        .iter()
        .step_by(a.every.max(1))
        .take(a.pairs)
        .cloned()
        .collect();
    if pairs.is_empty() {
        return Err(bad_input(format!(
            "{}: no pairs to evaluate",
            collection.name
        )));
    }
    let mut names: Vec<String> = pairs
        .iter()
        .flat_map(|p| [p.source.clone(), p.target.clone()])
        .collect();
    names.sort();
    names.dedup();
    let cache = Cache::new(if a.no_cache {
        None
    } else {
        Some(
            a.cache
                .clone()
                .unwrap_or_else(|| cache::default_dir(&a.out)),
        )
    });
    let mut shapes = load_shapes(
        &names,
        &collection,
        &cfgs,
        &cache,
        (!refine.methods.is_empty()).then_some(refine.basis_k),
        &if a.strict {
            RepairOptions::strict()
        } else {
            RepairOptions::default()
        },
    )?;
    add_symmetries(&mut shapes, &refine)?;
    let by_target = directed_by_target(&pairs, !a.one_direction);
    let directed_count: usize = by_target.values().map(Vec::len).sum();
    let methods = collection.peer_methods();
    let mut per_kind: Vec<Vec<PairErrors>> = vec![Vec::new(); cfgs.len()];
    let mut per_peer: Vec<Vec<PairErrors>> = vec![Vec::new(); methods.len()];
    let slots = refine.descriptors.len() * refine.methods.len();
    let mut per_refined: Vec<Vec<PairErrors>> = vec![Vec::new(); slots];
    let mut refined_seconds = vec![0.0; slots];
    let mut progress = Progress::new("matching", directed_count as u64);
    for (ti, (target, list)) in by_target.iter().enumerate() {
        let t = Instant::now();
        let mut pending: Vec<Pending> = list
            .iter()
            .enumerate()
            .map(|(i, d)| {
                match_pair(
                    d,
                    &collection,
                    &shapes,
                    &methods,
                    0x1234_5678 ^ (ti * 1000 + i) as u64,
                    &refine,
                )
            })
            .collect::<Result<_, _>>()
            .map_err(|e| bad_input(format!("{target}: {e}")))?;
        let mut peer_errors: Vec<Vec<(Vec<f64>, Vec<f64>)>> = pending
            .iter()
            .map(|p| {
                p.peers
                    .iter()
                    .map(|_| (vec![f64::NAN; p.lb.len()], vec![f64::NAN; p.lb.len()]))
                    .collect()
            })
            .collect();
        fill_geodesics(&shapes[target], &mut pending, &mut peer_errors)
            .map_err(|e| (3, format!("{target}: {e}")))?;
        let seconds = t.elapsed().as_secs_f64() / pending.len().max(1) as f64;
        for (p, errs) in pending.into_iter().zip(peer_errors) {
            let line: Vec<String> = cfgs
                .iter()
                .zip(&p.partial)
                .map(|(c, e)| format!("{} {:.3}", c.kind.name(), mean(&e.direct)))
                .collect();
            let mut peer_line = Vec::new();
            for ((mi, _), (direct, sym)) in p.peers.iter().zip(errs) {
                // A peer's missing matches (NaN in its map) are left out.
                let keep: Vec<usize> = (0..direct.len())
                    .filter(|&k| direct[k].is_finite())
                    .collect();
                let kept: Vec<f64> = keep.iter().map(|&k| direct[k]).collect();
                peer_line.push(format!("{} {:.3}", methods[*mi], mean(&kept)));
                per_peer[*mi].push(PairErrors {
                    direct: kept,
                    symmetric: p
                        .sb
                        .as_ref()
                        .map(|_| keep.iter().map(|&k| sym[k]).collect()),
                    ..Default::default()
                });
            }
            let mut line = line;
            for (j, &secs) in p.refined_seconds.iter().enumerate() {
                let (ki, r) = refine.slot(j);
                let e = &p.partial[cfgs.len() + j];
                line.push(format!(
                    "{}+{} {:.3}",
                    cfgs[ki].kind.name(),
                    r.name(),
                    mean(&e.direct)
                ));
                // Where the collection has a mirror ground truth: the share of matches that land
                // nearer the mirror point (a wholly mirrored map shows as about 1).
                if let Some(near) = e.flips() {
                    line.push(format!(
                        "{}+{}/mirror {:.2}",
                        cfgs[ki].kind.name(),
                        r.name(),
                        near as f64 / e.direct.len().max(1) as f64
                    ));
                }
                refined_seconds[j] += secs;
            }
            // The peers' maps of the same pair, after ours.
            line.extend(peer_line);
            for (ki, e) in p.partial.into_iter().enumerate() {
                if ki < cfgs.len() {
                    per_kind[ki].push(e);
                } else {
                    per_refined[ki - cfgs.len()].push(e);
                }
            }
            progress.step(&format!(
                "{} -> {}: {} ({seconds:.1} s)",
                p.d.source,
                p.d.target,
                line.join(", ")
            ));
        }
    }
    progress.finish();
    let evals: Vec<report::DescriptorResult> = cfgs
        .iter()
        .enumerate()
        .map(|(ki, c)| report::DescriptorResult {
            name: c.kind.name().to_string(),
            anisotropic: c.kind.is_anisotropic(),
            eval: evaluate(&per_kind[ki]),
            seconds_per_shape: names.iter().map(|n| shapes[n].seconds[ki]).sum::<f64>()
                / names.len() as f64,
        })
        .collect();
    let refined: Vec<report::RefinedResult> = (0..slots)
        .map(|j| {
            let (ki, r) = refine.slot(j);
            let c = &cfgs[ki];
            report::RefinedResult {
                descriptor: c.kind.name().to_string(),
                method: r.name().to_string(),
                anisotropic: c.kind.is_anisotropic(),
                eval: evaluate(&per_refined[j]),
                seconds_per_pair: refined_seconds[j] / per_refined[j].len().max(1) as f64,
                worst_pair: per_refined[j]
                    .iter()
                    .map(|e| mean(&e.direct))
                    .fold(0.0, f64::max),
            }
        })
        .collect();
    let peers: Vec<(String, asmw_eval::Evaluation)> = methods
        .iter()
        .zip(&per_peer)
        .filter(|(_, p)| !p.is_empty())
        .map(|(m, p)| (m.clone(), evaluate(p)))
        .collect();
    let run = report::Run {
        dataset: collection.name.clone(),
        pairs: pairs.len(),
        every: a.every.max(1),
        directed: directed_count,
        both_directions: !a.one_direction,
        options: serde_json::json!({
            "every": a.every, "k": a.k, "e_low": a.e_low, "alpha": a.alpha, "angles": a.angles,
            "scales": a.scales, "smoothing_rings": a.smoothing_rings, "columns": a.columns,
            "area_weighted_delta": a.area_weighted_delta, "awft_scaling": a.awft_scaling,
            "refine": refine.methods.iter().map(|m| m.name()).collect::<Vec<_>>(),
            "k_init": a.k_init, "k_final": a.k_final, "step": a.step, "k_fit": a.k_fit,
            "second_fit": a.second_fit, "trust": a.trust, "nearest_opinion": !a.no_nearest_opinion,
            "discrete_opinion": !a.no_discrete_opinion, "joint_choice": !a.no_joint_choice, "doubt": a.doubt, "symmetry_k_final": a.symmetry_k_final, "symmetry_step": a.symmetry_step, "bcicp_iterations": a.bcicp_iterations, "bcicp_polish_below": a.bcicp_polish_below,
            "orientation_weight": a.orientation_weight, "samples": a.samples,
            "discrete_descriptor_weight": refine.options.discrete.descriptor_weight,
            "synthetic": (a.dataset == "synthetic").then(|| serde_json::json!({
                "subjects": a.synthetic.subjects, "poses": a.synthetic.poses, "seed": a.synthetic.seed,
                "noise": a.synthetic.noise, "levels": a.synthetic.levels,
                "landmarks": a.synthetic.landmarks,
            })),
        }),
        seconds: t0.elapsed().as_secs_f64(),
    };
    report::write(&a.out, &run, &evals, &refined, &peers)
        .map_err(|e| (1, format!("cannot write results: {e}")))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    //! The asymmetric protocol's direction: a → b is measured on b (its geodesics, its area), a
    //! match to the mirror of the truth counts as wrong, and both directions are evaluated.

    use super::*;

    #[test]
    fn each_pair_is_matched_both_ways_and_grouped_by_the_shape_it_is_measured_on() {
        let pairs = vec![
            Pair {
                source: "a".into(),
                target: "b".into(),
            },
            Pair {
                source: "c".into(),
                target: "b".into(),
            },
        ];
        let listed = |m: &BTreeMap<String, Vec<Directed>>| -> Vec<(String, String, String)> {
            m.iter()
                .flat_map(|(t, v)| {
                    v.iter()
                        .map(move |d| (t.clone(), d.source.clone(), d.target.clone()))
                })
                .collect()
        };
        let s = |x: &str| x.to_string();
        assert_eq!(
            listed(&directed_by_target(&pairs, true)),
            vec![
                (s("a"), s("b"), s("a")),
                (s("b"), s("a"), s("b")),
                (s("b"), s("c"), s("b")),
                (s("c"), s("b"), s("c")),
            ]
        );
        assert_eq!(
            listed(&directed_by_target(&pairs, false)),
            vec![(s("b"), s("a"), s("b")), (s("b"), s("c"), s("b"))]
        );
    }

    /// A plane of 2 × 1 (scale √2) on a 40 × 20 grid, where geodesics are straight lines.
    fn plane() -> Shape {
        let mesh = asmw_mesh::primitives::grid(40, 20, 2.0, 1.0).unwrap();
        let n = mesh.vertex_count();
        Shape {
            mesh,
            file_to_mesh: (0..n as u32).map(Some).collect(),
            descriptors: Vec::new(),
            seconds: Vec::new(),
            basis: None,
            symmetries: Vec::new(),
        }
    }

    /// The vertex at (x, y) of [`plane`].
    fn at(x: f64, y: f64) -> usize {
        (y * 20.0).round() as usize * 41 + (x * 20.0).round() as usize
    }

    #[test]
    fn errors_are_measured_on_the_target_and_a_mirror_match_counts_as_wrong() {
        let target = plane();
        // Truth (0.5, 0.5), its mirror (1.5, 0.5); ours predicts (1.4, 0.5), next to the
        // mirror, a peer (0.8, 0.5), nearer the truth.
        let mut pending = vec![Pending {
            d: Directed {
                source: "a".into(),
                target: "b".into(),
            },
            lb: vec![at(0.5, 0.5)],
            sb: Some(vec![at(1.5, 0.5)]),
            preds: vec![vec![at(1.4, 0.5)]],
            partial: vec![PairErrors {
                direct: vec![0.0],
                symmetric: Some(vec![0.0]),
                ..Default::default()
            }],
            peers: vec![(0, vec![Some(at(0.8, 0.5))])],
            refined_seconds: Vec::new(),
        }];
        let mut peer_errors = vec![vec![(vec![f64::NAN], vec![f64::NAN])]];
        fill_geodesics(&target, &mut pending, &mut peer_errors).unwrap();
        let scale = 2f64.sqrt();
        // Heat-method distances on this grid are within 0.01 √area of the straight lines.
        let near = |got: f64, want: f64| (got - want).abs() <= 0.01;
        let ours = &pending[0].partial[0];
        assert!(near(ours.direct[0], 0.9 / scale), "{ours:?}");
        assert!(
            near(ours.symmetric.as_ref().unwrap()[0], 0.1 / scale),
            "{ours:?}"
        );
        let (pd, ps) = &peer_errors[0][0];
        assert!(
            near(pd[0], 0.3 / scale) && near(ps[0], 0.7 / scale),
            "{pd:?} {ps:?}"
        );
        // The asymmetric protocol: ours is scored by its distance to the truth, not the mirror.
        let e = evaluate(std::slice::from_ref(ours));
        assert!(near(e.mean_geodesic_error, 0.9 / scale));
        assert!(near(e.sym_tolerant_error, 0.1 / scale));
        assert_eq!(e.flip_rate, 1.0);
        // The same map measured on a target twice the size: the distances double, and the
        // normalisation by the target's √area takes them back (not normalised: 1.8).
        let big = Shape {
            mesh: asmw_mesh::primitives::grid(40, 20, 4.0, 2.0).unwrap(),
            ..plane()
        };
        fill_geodesics(&big, &mut pending, &mut peer_errors).unwrap();
        assert!(near(pending[0].partial[0].direct[0], 1.8 / 8f64.sqrt()));
    }
}
