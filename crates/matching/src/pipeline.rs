//! The dense-map pipelines from descriptors to a vertex-to-vertex map: nearest neighbours, a
//! fitted functional map, ZoomOut from either, and the discrete optimisation. One entry point,
//! [`dense_map`], used by the CLI and the evaluation alike.

use std::time::{Duration, Instant};

use asmw_mesh::TriMesh;
use faer::MatRef;

use crate::basis::Basis;
use crate::discrete::{discrete_optimisation, DiscreteOptions};
use crate::error::MatchError;
use crate::fit::{fit_functional_map, FitOptions, FitShape};
use crate::fmap::{FunctionalMap, Recovery};
use crate::nearest::nearest_neighbours;
use crate::sample::farthest_points;
use crate::zoomout::{zoomout, zoomout_from_pointwise, Subsample, ZoomOutOptions};

/// Which pipeline turns descriptors into the map.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refinement {
    /// Nearest neighbours in descriptor space.
    None,
    /// The functional map fitted to the descriptors (spec §1), read off pointwise.
    Fmap,
    /// ZoomOut started from the nearest-neighbour map.
    ZoomOut,
    /// ZoomOut started from the fitted functional map.
    FmapZoomOut,
    /// The discrete optimisation (spec §3) started from the fitted functional map's pointwise
    /// map, with the descriptors in every pointwise step.
    Discrete,
}

impl Refinement {
    /// Every pipeline, in the order of the CLI's help.
    pub const ALL: [Refinement; 5] = [
        Refinement::None,
        Refinement::Fmap,
        Refinement::ZoomOut,
        Refinement::FmapZoomOut,
        Refinement::Discrete,
    ];

    /// The CLI's name.
    pub fn name(self) -> &'static str {
        match self {
            Refinement::None => "none",
            Refinement::Fmap => "fmap",
            Refinement::ZoomOut => "zoomout",
            Refinement::FmapZoomOut => "fmap-zoomout",
            Refinement::Discrete => "discrete",
        }
    }

    /// From the CLI's name.
    pub fn parse(s: &str) -> Option<Self> {
        Refinement::ALL.into_iter().find(|r| r.name() == s)
    }

    /// Whether the pipeline needs eigenbases.
    pub fn needs_basis(self) -> bool {
        self != Refinement::None
    }
}

/// Every option of every pipeline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PipelineOptions {
    /// The pipeline.
    pub refinement: Refinement,
    /// The functional-map fit (`fmap`, `fmap-zoomout`).
    pub fit: FitOptions,
    /// How the fitted map is read off pointwise (`fmap`).
    pub fit_recovery: Recovery,
    /// ZoomOut's schedule (`zoomout`, `fmap-zoomout`; `discrete` takes k_init, step, k_final).
    pub zoomout: ZoomOutOptions,
    /// The discrete optimisation's terms.
    pub discrete: DiscreteOptions,
    /// Farthest-point samples per shape for the intermediate iterations (None: every vertex;
    /// meshes with fewer vertices are not subsampled). Default 2000: on FAUST_r (5K vertices)
    /// the same error as every vertex (0.0199 over 8 pairs) at a sixth of the time.
    pub samples: Option<usize>,
}

impl Default for PipelineOptions {
    fn default() -> Self {
        PipelineOptions {
            refinement: Refinement::FmapZoomOut,
            fit: FitOptions::default(),
            fit_recovery: Recovery::Adjoint,
            zoomout: ZoomOutOptions::default(),
            discrete: DiscreteOptions::default(),
            samples: Some(2000),
        }
    }
}

/// One side of a dense map.
#[derive(Debug, Clone, Copy)]
pub struct MapShape<'a> {
    /// The mesh (positions for subsampling, faces for the orientation term).
    pub mesh: &'a TriMesh,
    /// Its isotropic eigenbasis (needed unless the pipeline is `None`).
    pub basis: Option<Basis<'a>>,
    /// Its descriptors, one row per vertex.
    pub descriptors: MatRef<'a, f64>,
}

/// A dense map and what it cost.
#[derive(Debug, Clone)]
pub struct DenseMap {
    /// For every source vertex, a target vertex.
    pub map: Vec<usize>,
    /// The final functional map (target → source functions, k_S × k_T), where there is one.
    pub fmap: Option<FunctionalMap>,
    /// Wall time per stage, in order.
    pub stages: Vec<(&'static str, Duration)>,
}

fn basis<'a>(s: &MapShape<'a>, side: &str) -> Result<Basis<'a>, MatchError> {
    s.basis.ok_or_else(|| {
        MatchError::Invalid(format!(
            "the {side} shape has no eigenbasis (needed by this refinement)"
        ))
    })
}

/// The map from every vertex of `source` to a vertex of `target` by `opts.refinement`.
///
/// Internally the functional maps carry functions on the target to the source (`from` =
/// target, `to` = source), so that the pointwise map read off them is source → target.
pub fn dense_map(
    source: &MapShape<'_>,
    target: &MapShape<'_>,
    opts: &PipelineOptions,
) -> Result<DenseMap, MatchError> {
    let mut stages = Vec::new();
    let mut clock = Instant::now();
    let mut lap = |name: &'static str, stages: &mut Vec<(&'static str, Duration)>| {
        stages.push((name, clock.elapsed()));
        clock = Instant::now();
    };
    for (s, side) in [(source, "source"), (target, "target")] {
        if s.descriptors.nrows() != s.mesh.vertex_count() {
            return Err(MatchError::Dimension(format!(
                "{side} descriptors have {} rows for {} vertices",
                s.descriptors.nrows(),
                s.mesh.vertex_count()
            )));
        }
        if let Some(b) = &s.basis {
            if b.vertex_count() != s.mesh.vertex_count() {
                return Err(MatchError::Dimension(format!(
                    "{side} basis has {} rows for {} vertices",
                    b.vertex_count(),
                    s.mesh.vertex_count()
                )));
            }
        }
    }
    let nearest = |stages: &mut Vec<(&'static str, Duration)>,
                   lap: &mut dyn FnMut(&'static str, &mut Vec<(&'static str, Duration)>)|
     -> Result<Vec<usize>, MatchError> {
        let m = nearest_neighbours(source.descriptors, target.descriptors)?;
        lap("nearest neighbours", stages);
        Ok(m)
    };
    if opts.refinement == Refinement::None {
        let map = nearest(&mut stages, &mut lap)?;
        return Ok(DenseMap {
            map,
            fmap: None,
            stages,
        });
    }
    let (bs, bt) = (basis(source, "source")?, basis(target, "target")?);
    let samples = match opts.samples {
        Some(s) if s < source.mesh.vertex_count() || s < target.mesh.vertex_count() => {
            let v = (
                farthest_points(target.mesh.positions(), s),
                farthest_points(source.mesh.positions(), s),
            );
            lap("subsampling", &mut stages);
            Some(v)
        }
        _ => None,
    };
    let sub = samples.as_ref().map(|(f, t)| Subsample { from: f, to: t });
    let fitted = |stages: &mut Vec<(&'static str, Duration)>,
                  lap: &mut dyn FnMut(&'static str, &mut Vec<(&'static str, Duration)>)|
     -> Result<FunctionalMap, MatchError> {
        let c = fit_functional_map(
            &FitShape {
                basis: bt,
                descriptors: target.descriptors,
                mesh: Some(target.mesh),
            },
            &FitShape {
                basis: bs,
                descriptors: source.descriptors,
                mesh: Some(source.mesh),
            },
            &opts.fit,
        )?;
        lap("functional map fit", stages);
        Ok(c)
    };
    let (map, fmap) = match opts.refinement {
        Refinement::None => unreachable!("handled above"),
        Refinement::Fmap => {
            let c = fitted(&mut stages, &mut lap)?;
            let map = c.pointwise(&bt, &bs, opts.fit_recovery)?;
            lap("pointwise map", &mut stages);
            (map, c)
        }
        Refinement::ZoomOut => {
            let init = nearest(&mut stages, &mut lap)?;
            let r = zoomout_from_pointwise(&init, &bt, &bs, &opts.zoomout, sub)?;
            lap("zoomout", &mut stages);
            (r.map, r.fmap)
        }
        Refinement::FmapZoomOut => {
            let c = fitted(&mut stages, &mut lap)?;
            let k0 = opts.zoomout.k_init.min(c.k_from()).min(c.k_to());
            let r = zoomout(
                &c,
                &bt,
                &bs,
                &ZoomOutOptions {
                    k_init: k0,
                    ..opts.zoomout
                },
                sub,
            )?;
            lap("zoomout", &mut stages);
            (r.map, r.fmap)
        }
        Refinement::Discrete => {
            let c = fitted(&mut stages, &mut lap)?;
            let init = c.pointwise(&bt, &bs, opts.fit_recovery)?;
            let r = discrete_optimisation(
                &init,
                (source.descriptors, &bs),
                (target.descriptors, &bt),
                &opts.zoomout,
                &opts.discrete,
                samples.as_ref().map(|(f, t)| (t.as_slice(), f.as_slice())),
            )?;
            lap("discrete optimisation", &mut stages);
            (r.map, r.fmap)
        }
    };
    Ok(DenseMap {
        map,
        fmap: Some(fmap),
        stages,
    })
}
