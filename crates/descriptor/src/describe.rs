//! `describe`: a mesh in, an N × D descriptor out, with per-stage timings.

use std::time::{Duration, Instant};

use asmw_eigs::{EigenSolver, EigsConfig, Mass, SymbolicShiftInvert};
use asmw_mesh::curvature::vertex_curvatures;
use asmw_mesh::{CurvatureFrames, TriMesh};
use asmw_operator::{Albo, AlboAssembler, MassMatrix, StiffnessPattern};
use asmw_wavelet::{Asmwt, MexicanHat, ScaleSet, Spectrum};
use faer::Mat;
use rayon::prelude::*;

use crate::angles::{AngleRange, AngleSet};
use crate::cancel::Cancel;
use crate::config::{DescriptorConfig, DescriptorKind};
use crate::dep::DepProcess;
use crate::error::DescriptorError;
use crate::functions::{evaluate, shape_index, InputFunction};
use crate::heat::hks;
use crate::memory::MemoryPlan;
use crate::normalise::normalise_columns;
use crate::resources::Resources;
use crate::wft::{windowed_fourier_power, EigenvalueScaling};

/// The values of the input functions on the vertices.
fn input_values(
    functions: &[InputFunction],
    iso: &Spectrum,
    shape_index: Option<&[f64]>,
) -> Vec<Vec<f64>> {
    functions
        .iter()
        .map(|&f| evaluate(f, iso, shape_index))
        .collect()
}

/// Column labels of a windowed transform: functions outer, windows inner.
fn window_names(prefix: &str, functions: &[InputFunction], taus: &[f64]) -> Vec<String> {
    functions
        .iter()
        .flat_map(|f| {
            taus.iter()
                .map(move |t| format!("{prefix}_{}_tau{t:.3e}", f.label()))
        })
        .collect()
}

/// Wall time of each stage.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Timings {
    /// Curvature frames.
    pub frames: Duration,
    /// Mass and stiffness assembly.
    pub operators: Duration,
    /// All eigensolves (in parallel).
    pub eigensolver: Duration,
    /// This descriptor's part of `eigensolver`: each operator's share of the time split evenly
    /// among the descriptors of the call that use it.
    pub eigensolver_share: Duration,
    /// Kernels, signatures and column scaling.
    pub transform: Duration,
    /// Everything.
    pub total: Duration,
}

/// An N × D descriptor (rows in mesh vertex order) and how it was made.
#[derive(Debug, Clone)]
pub struct Descriptor {
    /// The values.
    pub values: Mat<f64>,
    /// A label per column (`"a10_t0.3927_W2"`, `"HKS_t5"`, …).
    pub columns: Vec<String>,
    /// Distinct operators solved.
    pub operators_solved: usize,
    /// The call's memory plan (shared by every descriptor of one `describe_all`).
    pub memory: MemoryPlan,
    /// Operators solved at once under the plan and the threads.
    pub concurrent_solves: usize,
    /// Stage timings.
    pub timings: Timings,
}

/// The operators a configuration needs: (α, θ).
pub(crate) fn operators(cfg: &DescriptorConfig, angles: &AngleSet) -> Vec<(f64, f64)> {
    match cfg.kind {
        DescriptorKind::Asmwd => cfg
            .alphas
            .iter()
            .flat_map(|&a| angles.distinct.iter().map(move |&t| (a, t)))
            .collect(),
        DescriptorKind::Ahks => angles
            .distinct
            .iter()
            .map(|&t| (cfg.alphas[0], t))
            .collect(),
        // The isotropic basis for the input functions, then one ALBO per (α, θ).
        DescriptorKind::Awft => {
            let set = AngleSet::new(cfg.awft.angles.max(1), AngleRange::Half);
            std::iter::once((0.0, 0.0))
                .chain(
                    cfg.awft
                        .alphas
                        .iter()
                        .flat_map(|&a| set.distinct.clone().into_iter().map(move |t| (a, t))),
                )
                .collect()
        }
        DescriptorKind::Hks
        | DescriptorKind::Wks
        | DescriptorKind::Sgws
        | DescriptorKind::Wft
        | DescriptorKind::Dep => vec![(0.0, 0.0)],
    }
}

/// Whether a configuration's input functions include the shape index (curvatures needed).
fn needs_curvature(cfg: &DescriptorConfig) -> bool {
    let list = match cfg.kind {
        DescriptorKind::Wft => &cfg.wft.functions,
        DescriptorKind::Awft => &cfg.awft.functions,
        _ => return false,
    };
    list.iter().any(|f| f.needs_curvature())
}

fn check_windows(
    name: &str,
    taus: &[f64],
    functions: &[InputFunction],
) -> Result<(), DescriptorError> {
    if taus.is_empty() || taus.iter().any(|t| !(t.is_finite() && *t >= 0.0)) {
        return Err(DescriptorError::Config(format!(
            "{name} window scales must be finite, >= 0 and at least one: {taus:?}"
        )));
    }
    if functions.is_empty() || functions.contains(&InputFunction::Geovec(0)) {
        return Err(DescriptorError::Config(format!(
            "{name} needs at least one input function, geovec numbered from 1: {functions:?}"
        )));
    }
    Ok(())
}

fn check(cfg: &DescriptorConfig, n: usize) -> Result<(), DescriptorError> {
    let bad = |m: String| Err(DescriptorError::Config(m));
    if cfg.k < 2 || cfg.k > n {
        return bad(format!(
            "k = {} must be between 2 and the vertex count {n}",
            cfg.k
        ));
    }
    if cfg.alphas.is_empty() || cfg.alphas.iter().any(|a| !(a.is_finite() && *a >= 0.0)) {
        return bad(format!("alphas must be finite and >= 0: {:?}", cfg.alphas));
    }
    if cfg.angles == 0 {
        return bad("at least one angle".into());
    }
    if cfg.dimensions == 0 || (cfg.kind == DescriptorKind::Sgws && cfg.dimensions < 2) {
        return bad(format!("dimensions = {}", cfg.dimensions));
    }
    if cfg.kind == DescriptorKind::Ahks && cfg.dimensions < cfg.angles {
        return bad(format!(
            "AHKS needs dimensions ({}) >= angles ({})",
            cfg.dimensions, cfg.angles
        ));
    }
    match cfg.kind {
        DescriptorKind::Wft => check_windows("WFT", &cfg.wft.taus, &cfg.wft.functions)?,
        DescriptorKind::Awft => {
            check_windows("AWFT", &cfg.awft.taus, &cfg.awft.functions)?;
            if cfg.awft.angles == 0
                || cfg.awft.alphas.is_empty()
                || cfg
                    .awft
                    .alphas
                    .iter()
                    .any(|a| !(a.is_finite() && *a >= 0.0))
            {
                return bad(format!(
                    "AWFT needs at least one angle and finite alphas >= 0: {} angles, {:?}",
                    cfg.awft.angles, cfg.awft.alphas
                ));
            }
        }
        DescriptorKind::Dep => {
            // Refused before any eigensolve.
            cfg.dep.check()?;
            cfg.dep.fits(n)?;
        }
        _ => {}
    }
    Ok(())
}

/// Computes the descriptor of `mesh`.
pub fn describe(mesh: &TriMesh, cfg: &DescriptorConfig) -> Result<Descriptor, DescriptorError> {
    let mut all = describe_all(mesh, std::slice::from_ref(cfg))?;
    all.pop()
        .ok_or_else(|| DescriptorError::Config("no descriptor".into()))
}

/// Computes several descriptors of one mesh, solving every distinct operator once (ASMWD and
/// AHKS share their ALBO bases; HKS, WKS and SGWS the isotropic one). The configurations must
/// agree on `k`, `tol`, `vertex_areas` and `curvature`.
pub fn describe_all(
    mesh: &TriMesh,
    cfgs: &[DescriptorConfig],
) -> Result<Vec<Descriptor>, DescriptorError> {
    describe_all_with(mesh, cfgs, &Resources::default())
}

/// Whether two operators `(α, θ)` are the same one: their values compared exactly, bit for bit
/// (angle sets are built from integers, never compared rounded).
fn same_operator(x: (f64, f64), y: (f64, f64)) -> bool {
    x.0.to_bits() == y.0.to_bits() && x.1.to_bits() == y.1.to_bits()
}

/// Whether a descriptor's columns are made per operator as soon as that operator is solved
/// (ASMWD, AHKS: their spectra are then dropped, so at most as many are alive as solves run
/// at once); the others read their spectra together at the end.
fn streams(kind: DescriptorKind) -> bool {
    matches!(kind, DescriptorKind::Asmwd | DescriptorKind::Ahks)
}

/// The columns one operator's spectrum gives a streamed descriptor (ASMWD: the wavelet delta
/// coefficients, scaling function first; AHKS: its heat kernel signature block).
fn piece(cfg: &DescriptorConfig, s: &Spectrum) -> Result<Mat<f64>, DescriptorError> {
    Ok(match cfg.kind {
        DescriptorKind::Ahks => hks(s, cfg.dimensions / cfg.angles),
        _ => Asmwt::new(s, MexicanHat, &cfg.scales)?.delta_diagonal(cfg.delta),
    })
}

/// [`describe_all`] with `resources`: stops with [`DescriptorError::Cancelled`] soon after
/// `resources.cancel` is raised (checked between stages, before each eigensolve — a solve under
/// way finishes first —, before each descriptor's transform and between DEP's passes); plans its
/// memory before any eigensolve ([`MemoryPlan`]) and solves only as many operators at once as
/// `resources.memory_limit` allows, refusing a mesh whose one solve would not fit; reports each
/// solved operator to `resources.progress`.
pub fn describe_all_with(
    mesh: &TriMesh,
    cfgs: &[DescriptorConfig],
    resources: &Resources,
) -> Result<Vec<Descriptor>, DescriptorError> {
    let cancel = &resources.cancel;
    let t0 = Instant::now();
    let n = mesh.vertex_count();
    let Some(first) = cfgs.first() else {
        return Ok(vec![]);
    };
    for cfg in cfgs {
        check(cfg, n)?;
        if cfg.k != first.k
            || cfg.tol != first.tol
            || cfg.vertex_areas != first.vertex_areas
            || cfg.curvature != first.curvature
        {
            return Err(DescriptorError::Config(
                "descriptors computed together must share k, tol, vertex areas and curvature options".into(),
            ));
        }
    }
    let angle_sets: Vec<AngleSet> = cfgs
        .iter()
        .map(|c| AngleSet::new(c.angles, c.angle_range))
        .collect();
    let per_cfg: Vec<Vec<(f64, f64)>> = cfgs
        .iter()
        .zip(&angle_sets)
        .map(|(c, a)| operators(c, a))
        .collect();
    let mut ops: Vec<(f64, f64)> = Vec::new();
    for &op in per_cfg.iter().flatten() {
        if !ops.iter().any(|&o| same_operator(o, op)) {
            ops.push(op);
        }
    }
    let anisotropic = ops.iter().any(|&(a, _)| a > 0.0);
    cancel.check()?;

    // The factor's length from the symbolic analysis of the operators' one pattern: the memory
    // plan is checked before frames, operators or any eigensolve are allocated.
    let pattern = std::sync::Arc::new(StiffnessPattern::new(mesh));
    let symbolic = SymbolicShiftInvert::for_eigensolver(pattern.symbolic().as_ref())?;
    let nnz = pattern.nnz();
    let eig_cfg = first.eigs_config();
    let threads = cfgs.iter().map(|c| c.threads).max().unwrap_or(0);
    let threads = if threads == 0 {
        rayon::current_num_threads()
    } else {
        threads
    };
    // Per operator: the (descriptor, position) pairs that stream from it, and whether a
    // descriptor reading its spectra together needs it kept.
    let streamed: Vec<Vec<(usize, usize)>> = ops
        .iter()
        .map(|&op| {
            per_cfg
                .iter()
                .enumerate()
                .filter(|(c, _)| streams(cfgs[*c].kind))
                .flat_map(|(c, need)| {
                    need.iter()
                        .enumerate()
                        .filter(move |(_, &o)| same_operator(o, op))
                        .map(move |(pos, _)| (c, pos))
                })
                .collect()
        })
        .collect();
    let keep: Vec<bool> = ops
        .iter()
        .map(|&op| {
            per_cfg
                .iter()
                .zip(cfgs)
                .any(|(need, c)| !streams(c.kind) && need.iter().any(|&o| same_operator(o, op)))
        })
        .collect();
    let plan = memory_plan(
        n,
        cfgs,
        ops.len(),
        nnz,
        &eig_cfg,
        symbolic.factor_len(),
        &keep,
    );
    let concurrent = plan.concurrency(threads, resources.memory_limit)?;

    let t = Instant::now();
    let curvatures = (anisotropic || cfgs.iter().any(needs_curvature))
        .then(|| vertex_curvatures(mesh, &first.curvature));
    let shape_index = curvatures.as_ref().map(shape_index);
    let frames = if let (true, Some(vc)) = (anisotropic, &curvatures) {
        CurvatureFrames::from_vertex_curvatures(mesh, vc, &first.curvature)
    } else {
        // Isotropic operators ignore the frames; any valid frames do.
        CurvatureFrames::compute(
            mesh,
            &asmw_mesh::CurvatureOptions {
                smoothing_rings: 0,
                ..first.curvature
            },
        )
    };
    let t_frames = t.elapsed();
    cancel.check()?;

    let t = Instant::now();
    let mass = MassMatrix::new(mesh, first.vertex_areas);
    // The operators share the pattern the plan was made from.
    let assembler = AlboAssembler::with_pattern(mesh, &frames, pattern)?;
    let stiffness: Vec<_> = ops
        .iter()
        .map(|&(a, th)| Albo::new(a, th).map(|albo| assembler.stiffness(&albo)))
        .collect::<Result<_, _>>()?;
    let t_operators = t.elapsed();
    cancel.check()?;

    let t = Instant::now();
    let solved = std::sync::atomic::AtomicUsize::new(0);
    type Solved = (Vec<(usize, usize, Mat<f64>, Duration)>, Option<Spectrum>);
    let solve_one = |i: usize| -> Result<Solved, DescriptorError> {
        cancel.check()?;
        let pairs = EigenSolver::with_symbolic(eig_cfg.clone(), symbolic.clone())
            .solve(stiffness[i].as_faer(), Mass::Diagonal(mass.diagonal()))?;
        let s = Spectrum::from_pairs(pairs, mass.diagonal().to_vec())?;
        let mut pieces = Vec::with_capacity(streamed[i].len());
        for &(c, pos) in &streamed[i] {
            let t = Instant::now();
            let m = piece(&cfgs[c], &s)?;
            pieces.push((c, pos, m, t.elapsed()));
        }
        let done = solved.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        if let Some(report) = &resources.progress {
            report(done, ops.len());
        }
        Ok((pieces, keep[i].then_some(s)))
    };
    let results: Vec<Solved> = if concurrent <= 1 || stiffness.len() == 1 {
        (0..stiffness.len())
            .map(solve_one)
            .collect::<Result<_, _>>()?
    } else {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(concurrent)
            .thread_name(|i| format!("asmw-solve-{i}"))
            .build()
            .map_err(|e| DescriptorError::Config(format!("thread pool: {e}")))?;
        pool.install(|| {
            (0..stiffness.len())
                .into_par_iter()
                .map(solve_one)
                .collect::<Result<_, _>>()
        })?
    };
    drop(stiffness);
    // Streamed columns per descriptor, in the order of its operators; the kept spectra.
    let mut pieces: Vec<Vec<Option<Mat<f64>>>> =
        per_cfg.iter().map(|need| vec![None; need.len()]).collect();
    let mut streamed_time = vec![Duration::ZERO; cfgs.len()];
    let mut spectra: Vec<Option<Spectrum>> = Vec::with_capacity(results.len());
    for (list, kept) in results {
        for (c, pos, m, took) in list {
            pieces[c][pos] = Some(m);
            streamed_time[c] += took;
        }
        spectra.push(kept);
    }
    let t_eigs = t.elapsed();

    // How many descriptors use each operator, to split the eigensolver time fairly.
    let users: Vec<usize> = ops
        .iter()
        .map(|&op| {
            per_cfg
                .iter()
                .filter(|need| need.iter().any(|&o| same_operator(o, op)))
                .count()
        })
        .collect();
    let mut out = Vec::with_capacity(cfgs.len());
    for ((cfg, angles), needed) in cfgs.iter().zip(&angle_sets).zip(&per_cfg) {
        cancel.check()?;
        let t = Instant::now();
        let ci = out.len();
        let mine: Vec<&Spectrum> = if streams(cfg.kind) {
            Vec::new()
        } else {
            needed
                .iter()
                .map(|&op| {
                    ops.iter()
                        .position(|&o| same_operator(o, op))
                        .and_then(|i| spectra[i].as_ref())
                        .ok_or_else(|| {
                            DescriptorError::Config("internal: a spectrum was not kept".into())
                        })
                })
                .collect::<Result<_, _>>()?
        };
        let mine_pieces: Vec<Mat<f64>> = std::mem::take(&mut pieces[ci])
            .into_iter()
            .collect::<Option<_>>()
            .unwrap_or_default();
        let share: f64 = ops
            .iter()
            .zip(&users)
            .filter(|(&op, _)| needed.iter().any(|&o| same_operator(o, op)))
            .map(|(_, &n)| 1.0 / (n.max(1) * ops.len()) as f64)
            .sum();
        let (mut values, columns) = assemble(
            cfg,
            angles,
            &mine,
            mine_pieces,
            shape_index.as_deref(),
            cancel,
        )?;
        normalise_columns(&mut values, mass.diagonal(), cfg.columns);
        out.push(Descriptor {
            values,
            columns,
            operators_solved: needed.len(),
            memory: plan,
            concurrent_solves: concurrent,
            timings: Timings {
                frames: t_frames,
                operators: t_operators,
                eigensolver: t_eigs,
                eigensolver_share: t_eigs.mul_f64(share),
                transform: t.elapsed() + streamed_time[ci],
                total: t0.elapsed(),
            },
        });
    }
    Ok(out)
}

/// The descriptor columns from the spectra, in angle order (blocks repeated where an angle
/// recurs modulo π).
fn assemble(
    cfg: &DescriptorConfig,
    angles: &AngleSet,
    spectra: &[&Spectrum],
    pieces: Vec<Mat<f64>>,
    shape_index: Option<&[f64]>,
    cancel: &Cancel,
) -> Result<(Mat<f64>, Vec<String>), DescriptorError> {
    let n = spectra
        .first()
        .map(|s| s.vertex_count())
        .or_else(|| pieces.first().map(|p| p.nrows()))
        .ok_or_else(|| DescriptorError::Config("internal: no spectrum".into()))?;
    if streams(cfg.kind) && pieces.len() != operators(cfg, angles).len() {
        return Err(DescriptorError::Config(
            "internal: a streamed block is missing".into(),
        ));
    }
    let mut blocks: Vec<(Mat<f64>, Vec<String>)> = Vec::new();
    match cfg.kind {
        DescriptorKind::Asmwd => {
            let per_alpha = angles.distinct.len();
            for (ai, &alpha) in cfg.alphas.iter().enumerate() {
                let distinct = &pieces[ai * per_alpha..(ai + 1) * per_alpha];
                for (l, &theta) in angles.angles.iter().enumerate() {
                    let block = distinct[angles.operator_of[l]].clone();
                    let names = (0..block.ncols())
                        .map(|c| {
                            let what = if c == 0 {
                                "S".to_string()
                            } else {
                                format!("W{c}")
                            };
                            format!("a{alpha}_t{theta:.4}_{what}")
                        })
                        .collect();
                    blocks.push((block, names));
                }
            }
        }
        DescriptorKind::Ahks => {
            let per = cfg.dimensions / cfg.angles;
            let distinct = &pieces;
            for (l, &theta) in angles.angles.iter().enumerate() {
                let names = (0..per).map(|c| format!("AHKS_t{theta:.4}_{c}")).collect();
                blocks.push((distinct[angles.operator_of[l]].clone(), names));
            }
        }
        DescriptorKind::Hks => {
            blocks.push((
                hks(spectra[0], cfg.dimensions),
                (0..cfg.dimensions).map(|c| format!("HKS_{c}")).collect(),
            ));
        }
        DescriptorKind::Wks => {
            blocks.push((
                crate::heat::wks(spectra[0], cfg.dimensions),
                (0..cfg.dimensions).map(|c| format!("WKS_{c}")).collect(),
            ));
        }
        DescriptorKind::Sgws => {
            let set = ScaleSet {
                count: cfg.dimensions - 1,
                ..cfg.scales
            };
            let t = Asmwt::new(spectra[0], MexicanHat, &set)?;
            let names = (0..cfg.dimensions)
                .map(|c| {
                    if c == 0 {
                        "SGWS_S".into()
                    } else {
                        format!("SGWS_W{c}")
                    }
                })
                .collect();
            blocks.push((t.delta_diagonal(cfg.delta), names));
        }
        DescriptorKind::Wft => {
            let iso = spectra[0];
            let area: f64 = iso.mass().iter().sum();
            let fs = input_values(&cfg.wft.functions, iso, shape_index);
            let names = window_names("WFT", &cfg.wft.functions, &cfg.wft.taus);
            blocks.push((windowed_fourier_power(iso, &fs, &cfg.wft.taus, area), names));
        }
        DescriptorKind::Awft => {
            let iso = spectra[0];
            let area: f64 = iso.mass().iter().sum();
            let fs = input_values(&cfg.awft.functions, iso, shape_index);
            let set = AngleSet::new(cfg.awft.angles, AngleRange::Half);
            let per_alpha = set.distinct.len();
            for (ai, &alpha) in cfg.awft.alphas.iter().enumerate() {
                let scale = match cfg.awft.scaling {
                    EigenvalueScaling::ConductivityRatio => area / (1.0 + alpha),
                    EigenvalueScaling::None => area,
                };
                for (l, &theta) in set.angles.iter().enumerate() {
                    let s = spectra[1 + ai * per_alpha + set.operator_of[l]];
                    let names = window_names(
                        &format!("AWFT_a{alpha}_t{theta:.4}"),
                        &cfg.awft.functions,
                        &cfg.awft.taus,
                    );
                    blocks.push((windowed_fourier_power(s, &fs, &cfg.awft.taus, scale), names));
                }
            }
        }
        DescriptorKind::Dep => {
            let process = DepProcess::new(spectra[0], &cfg.dep)?;
            let names = cfg
                .dep
                .deltas
                .iter()
                .map(|d| format!("DEP_d{d:.4}"))
                .collect();
            let d = process.descriptor_until(cfg.dep.c, &|| cancel.is_cancelled());
            cancel.check()?;
            blocks.push((d, names));
        }
    }
    let d: usize = blocks.iter().map(|b| b.0.ncols()).sum();
    let mut values = Mat::<f64>::zeros(n, d);
    let mut columns = Vec::with_capacity(d);
    let mut c0 = 0;
    for (b, names) in blocks {
        values
            .as_mut()
            .subcols_mut(c0, b.ncols())
            .copy_from(b.as_ref());
        c0 += b.ncols();
        columns.extend(names);
    }
    Ok((values, columns))
}

/// The columns a configuration produces.
pub(crate) fn column_count(cfg: &DescriptorConfig) -> usize {
    match cfg.kind {
        DescriptorKind::Asmwd => cfg.alphas.len() * cfg.angles * (cfg.scales.count + 1),
        DescriptorKind::Wft => cfg.wft.functions.len() * cfg.wft.taus.len(),
        DescriptorKind::Awft => {
            cfg.awft.alphas.len() * cfg.awft.angles * cfg.awft.functions.len() * cfg.awft.taus.len()
        }
        DescriptorKind::Dep => cfg.dep.deltas.len(),
        _ => cfg.dimensions,
    }
}

/// The process itself, whatever the mesh: code, thread stacks, allocator arenas, the GEMM
/// scratch (measured: 41 MB peak for a 2.5K-vertex ASMWD whose data the plan puts at 34 MB).
const RUNTIME: usize = 32 << 20;

/// What `describe_all_with` will hold (see [`MemoryPlan`]): the process, the assembled
/// operators, the kept spectra, every descriptor's columns twice (blocks and the assembled
/// matrix), DEP's f32 distances and iteration vectors, and the per-face geometry; per solve, the
/// eigensolver's estimate and the spectrum.
fn memory_plan(
    n: usize,
    cfgs: &[DescriptorConfig],
    count: usize,
    nnz: usize,
    eig_cfg: &EigsConfig,
    factor_len: usize,
    keep: &[bool],
) -> MemoryPlan {
    let k = eig_cfg.k.min(n);
    let operators = count * nnz * 8 + nnz * 8 + (n + 1) * 8;
    let kept = keep.iter().filter(|&&x| x).count() * n * k * 8;
    let columns: usize = cfgs.iter().map(|c| 2 * n * column_count(c) * 8).sum();
    let dep = cfgs
        .iter()
        .filter(|c| c.kind == DescriptorKind::Dep)
        .map(|c| 4 * n * n + n * k * 8 + c.dep.workspace_bytes(n))
        .max()
        .unwrap_or(0);
    // Frames, curvatures and the assembler's per-face data: about 64 doubles per vertex.
    let geometry = 64 * 8 * n;
    MemoryPlan {
        vertices: n,
        fixed: RUNTIME + operators + kept + columns + dep + geometry,
        per_solve: eig_cfg.memory_estimate(n, factor_len) + n * 8 * 8,
        operators: count,
    }
}
