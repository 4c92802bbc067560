//! Python bindings (PyO3, abi3 ≥ 3.9) of asmw on numpy arrays: meshes in and out, descriptors,
//! spectra, maps, geodesics. Knows every library crate's public API; owns no algorithm.
//!
//! Every long call runs on a worker thread while the calling thread, detached from the
//! interpreter, waits and checks for signals: other Python threads run meanwhile, and Ctrl-C
//! returns `KeyboardInterrupt` at once (the worker finishes its operator and is dropped).
//! Results are in the caller's vertex numbering: rows of vertices that repair removed are NaN
//! (descriptors) or -1 (maps).

mod convert;
mod error;
mod worker;

use asmw_descriptor::{
    albo_spectra, describe_all_with, lbo_basis, AngleRange, Cancel, ColumnNormalisation,
    DescriptorConfig, DescriptorKind, EigenvalueScaling, InputFunction, Resources,
};
use asmw_match::{
    dense_map as lib_dense_map, Basis, FitOptions, MapShape, PipelineOptions, Refinement,
    ZoomOutOptions,
};
use asmw_mesh::VertexAreas;
use numpy::{PyArray1, PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// `(V, F)` as numpy arrays.
type MeshArrays<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<i64>>);
/// `(values, vectors, mass)`.
type SpectrumArrays<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<f64>>,
);

use convert::{descriptor_rows, file_map, mesh_from_arrays, to_mat, Prepared};
use error::{library_error, AsmwError};
use worker::{run_cancellable, run_detached};

/// Reads a mesh file (.off, .obj, .ply) as it is written: `(V, F)`, float64 n × 3 and int64
/// m × 3 (polygons fanned into triangles), without repair.
#[pyfunction]
fn read_mesh<'py>(py: Python<'py>, path: std::path::PathBuf) -> PyResult<MeshArrays<'py>> {
    let (_, raw) =
        run_detached(py, move || asmw_mesh::io::read_raw(&path))?.map_err(library_error)?;
    let v: Vec<Vec<f64>> = raw.positions.iter().map(|p| p.to_vec()).collect();
    let f: Vec<Vec<i64>> = raw
        .triangles
        .iter()
        .map(|t| t.iter().map(|&x| x as i64).collect())
        .collect();
    Ok((convert::array2(py, &v, 3)?, convert::array2(py, &f, 3)?))
}

/// Writes `(V, F)` to a mesh file (.off, .obj, .ply by the extension). The mesh is checked
/// (and repaired, which is reported) as every command does.
#[pyfunction]
fn write_mesh(
    py: Python<'_>,
    path: std::path::PathBuf,
    v: PyReadonlyArray2<'_, f64>,
    f: PyReadonlyArray2<'_, i64>,
) -> PyResult<()> {
    let prepared = mesh_from_arrays(&v, &f)?;
    run_detached(py, move || {
        asmw_mesh::io::write_mesh(&path, &prepared.mesh, None)
    })?
    .map_err(library_error)
}

/// The descriptor keywords of `describe_all`, shared by every descriptor of the call.
struct Keywords<'a> {
    k: usize,
    alpha: Vec<f64>,
    angles: usize,
    scales: usize,
    e_low: Option<f64>,
    angle_range: &'a str,
    area_weighted_delta: bool,
    threads: usize,
    tol: f64,
    dimensions: usize,
    smoothing_rings: usize,
    columns: &'a str,
    vertex_areas: &'a str,
    baselines: Option<&'a Bound<'a, PyDict>>,
}

/// Input-function labels (`"geovec3"`, `"const"`, `"fiedler"`, `"si"`) parsed.
fn input_functions(key: &str, names: &[String]) -> PyResult<Vec<InputFunction>> {
    names
        .iter()
        .map(|n| {
            InputFunction::parse(n).ok_or_else(|| {
                pyo3::exceptions::PyValueError::new_err(format!(
                    "{key}: unknown input function {n:?} (expected geovecM with M >= 1, \
                     'const', 'fiedler' or 'si')"
                ))
            })
        })
        .collect()
}

/// WFT's, AWFT's and DEP's own recipe keywords (`None` values keep the library default) set
/// on `cfg`; any other keyword is a TypeError.
fn apply_recipes(cfg: &mut DescriptorConfig, kw: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
    let Some(kw) = kw else {
        return Ok(());
    };
    for (key, value) in kw.iter() {
        let key: String = key.extract()?;
        if value.is_none() {
            continue;
        }
        match key.as_str() {
            "wft_taus" => cfg.wft.taus = value.extract()?,
            "wft_functions" => {
                cfg.wft.functions = input_functions(&key, &value.extract::<Vec<String>>()?)?
            }
            "awft_taus" => cfg.awft.taus = value.extract()?,
            "awft_alphas" => cfg.awft.alphas = value.extract()?,
            "awft_angles" => cfg.awft.angles = value.extract()?,
            "awft_functions" => {
                cfg.awft.functions = input_functions(&key, &value.extract::<Vec<String>>()?)?
            }
            "awft_scaling" => {
                let s: String = value.extract()?;
                cfg.awft.scaling = EigenvalueScaling::parse(&s).ok_or_else(|| {
                    pyo3::exceptions::PyValueError::new_err(format!(
                        "awft_scaling {s:?}: expected 'none' or 'ratio'"
                    ))
                })?;
            }
            "dep_deltas" => cfg.dep.deltas = value.extract()?,
            "dep_c" => cfg.dep.c = value.extract()?,
            "dep_memory_budget" => cfg.dep.memory_budget = value.extract()?,
            other => {
                return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                    "unexpected keyword argument {other:?}"
                )))
            }
        }
    }
    Ok(())
}

/// The configuration of `descriptor` with the keywords, validated.
fn config(descriptor: &str, kw: &Keywords<'_>) -> PyResult<DescriptorConfig> {
    let kind = DescriptorKind::parse(descriptor).ok_or_else(|| {
        pyo3::exceptions::PyValueError::new_err(format!(
            "unknown descriptor {descriptor:?} ({})",
            DescriptorKind::names()
        ))
    })?;
    let mut cfg = DescriptorConfig::new(kind);
    cfg.k = kw.k;
    cfg.alphas = kw.alpha.clone();
    cfg.angles = kw.angles;
    cfg.scales.count = kw.scales;
    if let Some(e) = kw.e_low {
        cfg.scales.e_low = e;
    }
    cfg.angle_range = AngleRange::parse(kw.angle_range).ok_or_else(|| {
        pyo3::exceptions::PyValueError::new_err(format!(
            "angle_range {:?}: expected 'half' or 'full'",
            kw.angle_range
        ))
    })?;
    if kw.area_weighted_delta {
        cfg.delta = asmw_wavelet::DeltaNormalisation::AreaWeighted;
    }
    cfg.threads = kw.threads;
    cfg.tol = kw.tol;
    cfg.dimensions = kw.dimensions;
    cfg.curvature.smoothing_rings = kw.smoothing_rings;
    cfg.columns = ColumnNormalisation::parse(kw.columns).ok_or_else(|| {
        pyo3::exceptions::PyValueError::new_err(format!(
            "columns {:?}: expected 'area-rms', 'l2' or 'none'",
            kw.columns
        ))
    })?;
    cfg.vertex_areas = match kw.vertex_areas {
        "voronoi" => VertexAreas::MixedVoronoi,
        "barycentric" => VertexAreas::Barycentric,
        other => {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "vertex_areas {other:?}: expected 'voronoi' or 'barycentric'"
            )))
        }
    };
    apply_recipes(&mut cfg, kw.baselines)?;
    Ok(cfg)
}

/// One float or a sequence of floats.
fn alphas(alpha: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    if let Ok(a) = alpha.extract::<f64>() {
        return Ok(vec![a]);
    }
    alpha.extract::<Vec<f64>>().map_err(|_| {
        pyo3::exceptions::PyValueError::new_err("alpha must be a float or a list of floats")
    })
}

/// Describes a mesh with several descriptors at once, sharing their eigenbases.
#[pyfunction]
#[pyo3(signature = (v, f, descriptors=vec!["asmwd".to_string()], k=200, alpha=None, angles=8,
    scales=5, e_low=None, angle_range="half", area_weighted_delta=false, threads=0, tol=1e-10,
    dimensions=48, smoothing_rings=2, columns="area-rms", vertex_areas="voronoi",
    memory_limit=None, **baselines))]
#[allow(clippy::too_many_arguments)]
fn describe_all<'py>(
    py: Python<'py>,
    v: PyReadonlyArray2<'py, f64>,
    f: PyReadonlyArray2<'py, i64>,
    descriptors: Vec<String>,
    k: usize,
    alpha: Option<Bound<'py, PyAny>>,
    angles: usize,
    scales: usize,
    e_low: Option<f64>,
    angle_range: &str,
    area_weighted_delta: bool,
    threads: usize,
    tol: f64,
    dimensions: usize,
    smoothing_rings: usize,
    columns: &str,
    vertex_areas: &str,
    memory_limit: Option<usize>,
    baselines: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let kw = Keywords {
        k,
        alpha: match alpha {
            Some(a) => alphas(&a)?,
            None => vec![10.0],
        },
        angles,
        scales,
        e_low,
        angle_range,
        area_weighted_delta,
        threads,
        tol,
        dimensions,
        smoothing_rings,
        columns,
        vertex_areas,
        baselines,
    };
    let cfgs = descriptors
        .iter()
        .map(|d| config(d, &kw))
        .collect::<PyResult<Vec<_>>>()?;
    let prepared = mesh_from_arrays(&v, &f)?;
    let cancel = Cancel::new();
    let (prepared, out) = run_cancellable(py, cancel.clone(), move || {
        let resources = Resources {
            cancel,
            memory_limit,
            progress: None,
        };
        let r = describe_all_with(&prepared.mesh, &cfgs, &resources);
        (prepared, r)
    })?;
    let out = out.map_err(library_error)?;
    let dict = PyDict::new(py);
    for (name, d) in descriptors.iter().zip(out) {
        dict.set_item(
            name.to_ascii_lowercase(),
            descriptor_rows(py, &prepared, &d.values)?,
        )?;
    }
    Ok(dict)
}

/// How a reflection of the shape permutes the columns of `descriptor` (keywords as in
/// `describe_all`): column c of the mirror image's descriptor is column `result[c]`.
#[pyfunction]
#[pyo3(signature = (descriptor="asmwd", alpha=None, angles=8, scales=5, angle_range="half",
    dimensions=48, **baselines))]
#[allow(clippy::too_many_arguments)]
fn mirror_columns<'py>(
    py: Python<'py>,
    descriptor: &str,
    alpha: Option<Bound<'py, PyAny>>,
    angles: usize,
    scales: usize,
    angle_range: &str,
    dimensions: usize,
    baselines: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyArray1<i64>>> {
    let kw = Keywords {
        k: 200,
        alpha: match alpha {
            Some(a) => alphas(&a)?,
            None => vec![10.0],
        },
        angles,
        scales,
        e_low: None,
        angle_range,
        area_weighted_delta: false,
        threads: 0,
        tol: 1e-10,
        dimensions,
        smoothing_rings: 2,
        columns: "area-rms",
        vertex_areas: "voronoi",
        baselines,
    };
    let cfg = config(descriptor, &kw)?;
    let p = asmw_descriptor::mirror_columns(&cfg);
    Ok(PyArray1::from_vec(
        py,
        p.into_iter().map(|c| c as i64).collect(),
    ))
}

/// The generalized eigenpairs of the ALBO (α, θ) (α = 0: the cotangent Laplacian) with the
/// lumped mass: `(values (k,), vectors (n, k), mass (n,))`, vectors M-orthonormal.
#[pyfunction]
#[pyo3(signature = (v, f, k=200, alpha=0.0, theta=0.0, tol=1e-10))]
fn spectrum<'py>(
    py: Python<'py>,
    v: PyReadonlyArray2<'py, f64>,
    f: PyReadonlyArray2<'py, i64>,
    k: usize,
    alpha: f64,
    theta: f64,
    tol: f64,
) -> PyResult<SpectrumArrays<'py>> {
    let prepared = mesh_from_arrays(&v, &f)?;
    let cfg = DescriptorConfig {
        k,
        tol,
        ..DescriptorConfig::new(DescriptorKind::Asmwd)
    };
    let (prepared, r) = run_detached(py, move || {
        let r = albo_spectra(&prepared.mesh, &[(alpha, theta)], &cfg);
        (prepared, r)
    })?;
    let s = r
        .map_err(library_error)?
        .pop()
        .ok_or_else(|| AsmwError::new_err("the eigensolver returned no spectrum".to_string()))?;
    let vectors = descriptor_rows(py, &prepared, s.vectors())?;
    let mass = convert::vertex_values(py, &prepared, s.mass())?;
    Ok((PyArray1::from_slice(py, s.values()), vectors, mass))
}

/// For each row of `source`, the index of the nearest row of `target` (Euclidean).
#[pyfunction]
#[pyo3(name = "match")]
fn match_nearest<'py>(
    py: Python<'py>,
    source: PyReadonlyArray2<'py, f64>,
    target: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<i64>>> {
    let (s, t) = (to_mat(&source, "source")?, to_mat(&target, "target")?);
    if s.ncols() != t.ncols() {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "source has {} columns, target {}",
            s.ncols(),
            t.ncols()
        )));
    }
    let map = run_detached(py, move || {
        asmw_match::nearest_neighbours(s.as_ref(), t.as_ref())
    })?
    .map_err(library_error)?;
    Ok(PyArray1::from_vec(
        py,
        map.into_iter().map(|x| x as i64).collect(),
    ))
}

/// A dense vertex-to-vertex map from descriptors, as `asmw match` makes it: the functional
/// map fit, ZoomOut, the discrete optimisation or the best of several candidates. Returns
/// `{"map": int64 array, "candidates": [(name, score, int64 array), …]}` (the candidates that
/// `both-ways` and `best` chose from, the kept one first; empty for the other pipelines).
#[pyfunction]
#[pyo3(signature = (v_source, f_source, d_source, v_target, f_target, d_target,
    refine="fmap-zoomout", k_fit=30, k_init=20, k_final=100, step=5,
    orientation_weight=asmw_match::pipeline::ORIENTATION_WEIGHT, samples=2000, mirror=None,
    second_fit=20, trust=asmw_match::PipelineOptions::default().trust,
    nearest_opinion=asmw_match::PipelineOptions::default().nearest_opinion,
    discrete_opinion=asmw_match::PipelineOptions::default().discrete_opinion,
    joint_choice=asmw_match::PipelineOptions::default().joint_choice,
    doubt=asmw_match::PipelineOptions::default().doubt,
    coarse=asmw_match::Coarse::default().vertices,
    coarse_above=asmw_match::Coarse::default().above,
    bcicp_iterations=asmw_match::BcicpOptions::default().iterations,
    bcicp_polish_below=asmw_match::PipelineOptions::default().bcicp_polish_below))]
#[allow(clippy::too_many_arguments)]
fn dense_map<'py>(
    py: Python<'py>,
    v_source: PyReadonlyArray2<'py, f64>,
    f_source: PyReadonlyArray2<'py, i64>,
    d_source: PyReadonlyArray2<'py, f64>,
    v_target: PyReadonlyArray2<'py, f64>,
    f_target: PyReadonlyArray2<'py, i64>,
    d_target: PyReadonlyArray2<'py, f64>,
    refine: &str,
    k_fit: usize,
    k_init: usize,
    k_final: usize,
    step: usize,
    orientation_weight: f64,
    samples: usize,
    mirror: Option<Vec<i64>>,
    second_fit: usize,
    trust: f64,
    nearest_opinion: bool,
    discrete_opinion: bool,
    joint_choice: bool,
    doubt: f64,
    coarse: usize,
    coarse_above: usize,
    bcicp_iterations: usize,
    bcicp_polish_below: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let mirror: Option<Vec<usize>> = mirror
        .map(|m| {
            m.into_iter()
                .map(|c| {
                    usize::try_from(c).map_err(|_| {
                        pyo3::exceptions::PyValueError::new_err(format!(
                            "mirror: column {c} is negative"
                        ))
                    })
                })
                .collect::<PyResult<Vec<usize>>>()
        })
        .transpose()?;
    let refinement = Refinement::parse(refine).ok_or_else(|| {
        pyo3::exceptions::PyValueError::new_err(format!(
            "unknown refinement {refine:?}: {}",
            Refinement::names()
        ))
    })?;
    let opts = PipelineOptions {
        refinement,
        fit: FitOptions {
            k_from: k_fit,
            k_to: k_fit,
            orientation_weight,
            ..PipelineOptions::default().fit
        },
        zoomout: ZoomOutOptions {
            k_init,
            step,
            k_final,
            ..ZoomOutOptions::default()
        },
        second_fit: asmw_match::SecondFit {
            k: second_fit,
            ..Default::default()
        },
        trust,
        nearest_opinion,
        discrete_opinion,
        joint_choice,
        doubt,
        samples: (samples > 0).then_some(samples),
        coarse: asmw_match::Coarse::sized(coarse, coarse_above),
        bcicp: asmw_match::BcicpOptions {
            iterations: bcicp_iterations,
            ..Default::default()
        },
        bcicp_polish_below,
        ..PipelineOptions::default()
    };
    opts.check()
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
    let src = mesh_from_arrays(&v_source, &f_source)?;
    let tgt = mesh_from_arrays(&v_target, &f_target)?;
    let ds = src.descriptor_in_mesh_order(&d_source, "d_source")?;
    let dt = tgt.descriptor_in_mesh_order(&d_target, "d_target")?;
    let k = k_final.max(k_fit);
    let (src, tgt, r) = run_detached(py, move || {
        let r = dense_map_of(&src, &tgt, (&ds, &dt), mirror.as_deref(), &opts, k);
        (src, tgt, r)
    })?;
    let dense = r?;
    let d = PyDict::new(py);
    d.set_item(
        "map",
        PyArray1::from_vec(py, file_map(&src, &tgt, &dense.map)),
    )?;
    let candidates = dense
        .candidates
        .iter()
        .map(|c| {
            (
                c.name,
                c.score,
                PyArray1::from_vec(py, file_map(&src, &tgt, &c.map)),
            )
        })
        .collect::<Vec<_>>();
    d.set_item("candidates", candidates)?;
    Ok(d)
}

/// A borrowed basis of a computed spectrum.
fn view(s: Option<&asmw_wavelet::Spectrum>) -> PyResult<Option<Basis<'_>>> {
    s.map(|sp| Basis::new(sp.values(), sp.vectors().as_ref(), sp.mass()))
        .transpose()
        .map_err(library_error)
}

fn dense_map_of(
    src: &Prepared,
    tgt: &Prepared,
    (ds, dt): (&faer::Mat<f64>, &faer::Mat<f64>),
    mirror: Option<&[usize]>,
    opts: &PipelineOptions,
    k: usize,
) -> PyResult<asmw_match::DenseMap> {
    let cfg = DescriptorConfig::new(DescriptorKind::Asmwd);
    let bases = if opts.refinement.needs_basis() {
        for p in [src, tgt] {
            if k > p.mesh.vertex_count() {
                return Err(pyo3::exceptions::PyValueError::new_err(format!(
                    "the refinement needs {k} eigenpairs of a mesh with {} vertices; lower k_final / k_fit",
                    p.mesh.vertex_count()
                )));
            }
        }
        Some((
            lbo_basis(&src.mesh, k, &cfg).map_err(library_error)?,
            lbo_basis(&tgt.mesh, k, &cfg).map_err(library_error)?,
        ))
    } else {
        None
    };
    lib_dense_map(
        &MapShape {
            mesh: &src.mesh,
            basis: view(bases.as_ref().map(|b| &b.0))?,
            descriptors: ds.as_ref(),
            mirror,
            symmetry: None,
        },
        &MapShape {
            mesh: &tgt.mesh,
            basis: view(bases.as_ref().map(|b| &b.1))?,
            descriptors: dt.as_ref(),
            mirror,
            symmetry: None,
        },
        opts,
    )
    .map_err(library_error)
}

/// Heat-method geodesic distances from each of `sources` (vertex indices) to every vertex:
/// a (len(sources), n) array, NaN at vertices removed by repair.
#[pyfunction]
#[pyo3(signature = (v, f, sources, time_factor=1.0))]
fn geodesics<'py>(
    py: Python<'py>,
    v: PyReadonlyArray2<'py, f64>,
    f: PyReadonlyArray2<'py, i64>,
    sources: Vec<i64>,
    time_factor: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let prepared = mesh_from_arrays(&v, &f)?;
    let ids = prepared.mesh_vertices(&sources, "sources")?;
    let (prepared, r) = run_detached(py, move || {
        let r = asmw_eval::HeatGeodesics::new(&prepared.mesh, time_factor)
            .and_then(|g| g.distances(&ids));
        (prepared, r)
    })?;
    let fields = r.map_err(library_error)?;
    let n_file = prepared.file_to_mesh.len();
    let rows: Vec<Vec<f64>> = fields
        .iter()
        .map(|field| {
            prepared
                .file_to_mesh
                .iter()
                .map(|m| m.map_or(f64::NAN, |m| field[m as usize]))
                .collect()
        })
        .collect();
    convert::array2(py, &rows, n_file)
}

/// The correspondence metrics of one or more matched pairs: mean geodesic error (asymmetric:
/// against the direct truth), the symmetry-tolerant error, the flip rate, CMC and CQC.
/// `errors` are geodesic errors already normalised; `symmetric` the same to the mirror truth.
#[pyfunction]
#[pyo3(signature = (errors, symmetric=None, ranks=None))]
fn evaluate<'py>(
    py: Python<'py>,
    errors: Vec<f64>,
    symmetric: Option<Vec<f64>>,
    ranks: Option<Vec<usize>>,
) -> PyResult<Bound<'py, PyDict>> {
    if symmetric.as_ref().is_some_and(|s| s.len() != errors.len()) {
        return Err(pyo3::exceptions::PyValueError::new_err(
            "symmetric must have one entry per error",
        ));
    }
    if errors.iter().any(|e| !e.is_finite()) {
        return Err(pyo3::exceptions::PyValueError::new_err(
            "errors must be finite",
        ));
    }
    let e = asmw_eval::evaluate(&[asmw_eval::PairErrors {
        direct: errors,
        symmetric,
        ranks: ranks.unwrap_or_default(),
        ..Default::default()
    }]);
    let d = PyDict::new(py);
    d.set_item("matches", e.matches)?;
    d.set_item("mean_geodesic_error", e.mean_geodesic_error)?;
    d.set_item("sym_tolerant_error", e.sym_tolerant_error)?;
    d.set_item("flip_rate", e.flip_rate)?;
    d.set_item("cmc", e.cmc)?;
    d.set_item("cqc", e.cqc)?;
    Ok(d)
}

/// The embedded CAESAR-style collection: `subjects × poses` human-like bodies of one
/// connectivity (vertex i of every body is the same point: the ground truth is the identity),
/// as a list of `(V, F)`, subject-major.
#[pyfunction]
#[pyo3(signature = (subjects=1, poses=2, levels=2, seed=2019))]
fn synthetic_bodies<'py>(
    py: Python<'py>,
    subjects: usize,
    poses: usize,
    levels: u32,
    seed: u64,
) -> PyResult<Vec<MeshArrays<'py>>> {
    use asmw_eval::synthetic::{SyntheticCollection, SyntheticOptions};
    let opts = SyntheticOptions {
        subjects,
        poses,
        levels,
        seed,
        ..Default::default()
    };
    let c =
        run_detached(py, move || SyntheticCollection::generate(&opts))?.map_err(library_error)?;
    c.shapes
        .iter()
        .map(|s| {
            let v: Vec<Vec<f64>> = s.mesh.positions().iter().map(|p| p.to_vec()).collect();
            let f: Vec<Vec<i64>> = s
                .mesh
                .triangles()
                .iter()
                .map(|t| t.iter().map(|&x| x as i64).collect())
                .collect();
            Ok((convert::array2(py, &v, 3)?, convert::array2(py, &f, 3)?))
        })
        .collect()
}

/// The area of the mesh (the normalisation of geodesic errors is its square root).
#[pyfunction]
fn area(v: PyReadonlyArray2<'_, f64>, f: PyReadonlyArray2<'_, i64>) -> PyResult<f64> {
    Ok(mesh_from_arrays(&v, &f)?.mesh.total_area())
}

#[pymodule]
fn _asmw(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // Named pool threads (else they inherit the name of the worker that first used them).
    // Already built (another extension's rayon in this process) is fine.
    let _ = rayon::ThreadPoolBuilder::new()
        .thread_name(|i| format!("asmw-pool-{i}"))
        .build_global();
    error::register(m)?;
    m.add_function(wrap_pyfunction!(read_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(write_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(describe_all, m)?)?;
    m.add_function(wrap_pyfunction!(spectrum, m)?)?;
    m.add_function(wrap_pyfunction!(match_nearest, m)?)?;
    m.add_function(wrap_pyfunction!(dense_map, m)?)?;
    m.add_function(wrap_pyfunction!(mirror_columns, m)?)?;
    m.add_function(wrap_pyfunction!(geodesics, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(area, m)?)?;
    m.add_function(wrap_pyfunction!(synthetic_bodies, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
