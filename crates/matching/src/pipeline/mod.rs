//! The dense-map pipelines from descriptors to a vertex-to-vertex map: nearest neighbours, a
//! fitted functional map, ZoomOut from either, and the discrete optimisation. One entry point,
//! [`dense_map`], used by the CLI and the evaluation alike.
//!
//! In rooms: the options (`options`); what one pair's refinements share and the single
//! refinements (`prepared`); the flip and tear repairs as the pipelines call them (`repairs`);
//! the pipelines of several candidates (`both_ways`, `best`); `bcicp`'s two starts
//! (`bcicp_map`); coarse-to-fine matching of large meshes (`coarse_to_fine`); the stage clock
//! (`stopwatch`).

mod bcicp_map;
mod best;
mod both_ways;
mod coarse_to_fine;
mod joint;
mod options;
mod prepared;
mod repairs;
mod stopwatch;

use std::time::Duration;

use asmw_mesh::TriMesh;
use faer::MatRef;

use crate::basis::Basis;
use crate::coarse::{lifted, CoarseShape};
use crate::error::MatchError;
use crate::fmap::FunctionalMap;
use crate::nearest::nearest_neighbours;
use crate::sample::farthest_points;
use crate::symmetry::symmetry_map;

pub use options::{PipelineOptions, SecondFit, ORIENTATION_WEIGHT};

use bcicp_map::bcicp_map;
use coarse_to_fine::coarse_to_fine;
use prepared::Prepared;
use stopwatch::Stopwatch;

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
    /// Six candidates, keeping the one with the lowest [`map_score`](crate::map_score) (no ground
    /// truth involved): `oriented` (`fmap-zoomout` repaired), `zoomout` and `discrete`; ZoomOut
    /// from the functional map fitted the other way (target → source), reversed; and the other
    /// direction's whole `oriented` and `zoomout`, their final functional maps reversed and made
    /// maps source → target. A pair whose one direction fails is often solved the other way. Where
    /// the target has its descriptors' mirror permutation, the kept candidate's flipped regions are
    /// then repaired as in `oriented` (unless it is `oriented` itself); without mirror permutations
    /// the `oriented` candidates are plain `fmap-zoomout`. On the 82 FAUST_r pairs `fmap-zoomout`
    /// fails, one way: 0.151 with the six candidates unrepaired, 0.070 with only the kept one
    /// repaired, 0.0315 with the repaired candidates of both directions (`both-ways` 0.0423,
    /// `oriented` 0.083).
    Best,
    /// `fmap-zoomout`, then its flipped regions repaired ([`crate::flips`]): where the map reverses
    /// orientation it is sent through the target's symmetry ([`crate::symmetry::symmetry_map`]) and
    /// ZoomOut rerun, kept where the [`map_score`](crate::map_score) falls. Needs the target
    /// descriptors' mirror permutation ([`MapShape::mirror`]); with an isotropic descriptor (the
    /// identity permutation) there is no symmetry to find, and the repair can only rerun ZoomOut
    /// from the same map. Then its torn regions are refitted ([`crate::tears`], unless
    /// [`PipelineOptions::tears`] has no rounds): a part turned half-way round the body's axis
    /// keeps its orientation and is found by the seam around it.
    Oriented,
    /// `oriented` both ways: source → target, and target → source with its functional map reversed
    /// ([`FunctionalMap::reversed`]), read off as a map source → target and repaired once more as
    /// one (the read-off can reflect a region the reverse map had right); keeps the one with the
    /// lower [`map_score`](crate::map_score). A pair one direction fails is often solved the other
    /// way: of the 31 directed FAUST_r pairs (of 600) that `oriented` leaves above 0.06, the
    /// reverse of 23 is below it. Then, where the kept map's score says it may be wrong on a
    /// near-isometric pair, a second opinion ([`SecondFit`]): the reverse direction again from a
    /// smaller fit, kept if it scores clearly lower, and a third
    /// ([`PipelineOptions::nearest_opinion`]): ZoomOut from the nearest-neighbour map, forward and
    /// then from the reverse direction's, reversed; where it is still in doubt, a fourth
    /// ([`PipelineOptions::discrete_opinion`]): the discrete optimisation; and the pair's two maps
    /// chosen together ([`PipelineOptions::joint_choice`]): a candidate in another basin is
    /// weighed with the map it implies the other way. A forward map that scores low enough
    /// ([`PipelineOptions::trust`]) is kept alone, the reverse direction not run. Needs both
    /// shapes' mirror permutations.
    BothWays,
    /// BCICP ([`crate::bcicp::bcicp`]): a pair's maps in both directions refined together for
    /// continuity, coverage and their agreement, from two starts — the fitted functional map's maps
    /// (`fmap`) and the descriptors' nearest neighbours (`none`), each made both ways — the result
    /// with the lower [`map_score`](crate::map_score) kept. Made for pairs that are not isometric:
    /// on TOSCA_r_noniso (40 pairs both ways) 0.1256 (0.1346 with the authors' 10 iterations) where
    /// `both-ways` gives 0.2187. Started from `both-ways`' maps BCICP does worse: ZoomOut's sharp
    /// maps are often in the wrong basin there (half the body mirrored), the sloppier starts less
    /// often (README, "BCICP for shapes that are not isometric"). A pair whose `both-ways` map
    /// scores below [`PipelineOptions::doubt`] keeps that map, since BCICP's starts have no sense
    /// of left and right (on a symmetric body its maps can come out mirrored): `bcicp` costs
    /// `both-ways`' time there, and needs the mirror permutations `both-ways` needs. Refuses meshes
    /// above [`BCICP_MAX_VERTICES`] (its pointwise steps compare every vertex of one shape with
    /// every vertex of the other).
    Bcicp,
}

/// The largest mesh `bcicp` accepts.
pub const BCICP_MAX_VERTICES: usize = 20_000;

impl Refinement {
    /// Every pipeline, in the order of the CLI's help.
    pub const ALL: [Refinement; 9] = [
        Refinement::None,
        Refinement::Fmap,
        Refinement::ZoomOut,
        Refinement::FmapZoomOut,
        Refinement::Discrete,
        Refinement::Best,
        Refinement::Oriented,
        Refinement::BothWays,
        Refinement::Bcicp,
    ];

    /// The CLI's name.
    pub fn name(self) -> &'static str {
        match self {
            Refinement::None => "none",
            Refinement::Fmap => "fmap",
            Refinement::ZoomOut => "zoomout",
            Refinement::FmapZoomOut => "fmap-zoomout",
            Refinement::Discrete => "discrete",
            Refinement::Best => "best",
            Refinement::Oriented => "oriented",
            Refinement::BothWays => "both-ways",
            Refinement::Bcicp => "bcicp",
        }
    }

    /// Every name, comma separated (for messages).
    pub fn names() -> String {
        Refinement::ALL.map(Refinement::name).join(", ")
    }

    /// From the CLI's name.
    pub fn parse(s: &str) -> Option<Self> {
        Refinement::ALL.into_iter().find(|r| r.name() == s)
    }

    /// Whether the pipeline needs eigenbases.
    pub fn needs_basis(self) -> bool {
        self != Refinement::None
    }

    /// Whether the pipeline's repairs may ask for the shapes' symmetries ([`shape_symmetry`]).
    pub fn needs_symmetry(self) -> bool {
        matches!(
            self,
            Refinement::Oriented | Refinement::BothWays | Refinement::Best | Refinement::Bcicp
        )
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
    /// How a reflection of the shape permutes the descriptor columns
    /// (`asmw_descriptor::mirror_columns`): the mirror image's descriptors are
    /// `descriptors[:, mirror[c]]`. Needed on the target by `oriented`, which maps the target
    /// onto its mirror image for its symmetry; `None` where unknown.
    pub mirror: Option<&'a [usize]>,
    /// Its intrinsic symmetry (for every vertex, its mirror vertex) if made already, by
    /// [`shape_symmetry`] with the same options: a shape matched to many others needs it made
    /// once, not once per pair. `None`: the pipeline makes it when a repair asks for it.
    pub symmetry: Option<&'a [usize]>,
}

/// A dense map and what it cost.
#[derive(Debug, Clone)]
pub struct DenseMap {
    /// For every source vertex, a target vertex.
    pub map: Vec<usize>,
    /// The final functional map (target → source functions, k_S × k_T), where there is one.
    pub fmap: Option<FunctionalMap>,
    /// Wall time per stage, in order. `both-ways` runs its two directions side by side: the
    /// forward direction's stages, then the reverse direction's (up to "reversal"), overlap in
    /// time, so the stages can sum to more than the wall time.
    pub stages: Vec<(&'static str, Duration)>,
    /// For `best` and `both-ways`: every candidate, the kept one first.
    pub candidates: Vec<Candidate>,
}

/// One of `best`'s candidate maps.
#[derive(Debug, Clone)]
pub struct Candidate {
    /// Which refinement made it.
    pub name: &'static str,
    /// Its [`map_score`](crate::map_score).
    pub score: f64,
    /// The map, source → target.
    pub map: Vec<usize>,
}

/// A shape's intrinsic symmetry as the pipeline's repairs make it with `opts` (its
/// [`symmetry_map`], on the shape's own farthest-point samples when `opts.samples` asks for
/// fewer than its vertices): what [`MapShape::symmetry`] takes, so that a shape matched to many
/// others has it made once. The maps are the same as when each pair makes it.
///
/// A shape that [`PipelineOptions::coarse`] decimates gets the symmetry of its coarse copy,
/// read through the regions (every vertex goes to the kept vertex its region's mirror is):
/// restricted to the coarse copy again, as the coarse pipeline does, it is that symmetry.
pub fn shape_symmetry(
    shape: &MapShape<'_>,
    opts: &PipelineOptions,
) -> Result<Vec<usize>, MatchError> {
    if let Some(c) = opts.coarse.filter(|c| c.applies(shape.mesh.vertex_count())) {
        c.check()?;
        let coarse = CoarseShape::new(shape, c.vertices, "given")?;
        let fine = PipelineOptions {
            coarse: None,
            ..*opts
        };
        let s = shape_symmetry(&coarse.shape(shape)?, &fine)?;
        let d = &coarse.decimated;
        return Ok(lifted(&s, Some(d), Some(d), shape.mesh.vertex_count()));
    }
    let samples = own_sample_count(opts.samples, shape.mesh.vertex_count())
        .map(|k| farthest_points(shape.mesh.positions(), k));
    symmetry_map(
        shape,
        &opts.flips.symmetry_zoomout(&opts.zoomout),
        samples.as_deref(),
    )
}

/// The samples a shape of `vertices` vertices is subsampled to on its own (for a map onto
/// itself or its mirror image), if `samples` asks for fewer than its vertices.
fn own_sample_count(samples: Option<usize>, vertices: usize) -> Option<usize> {
    samples.filter(|&k| k < vertices)
}

pub(crate) fn basis<'a>(s: &MapShape<'a>, side: &str) -> Result<Basis<'a>, MatchError> {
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
    opts.check()?;
    let mut watch = Stopwatch::new();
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
    if opts.refinement == Refinement::None {
        let map = nearest_neighbours(source.descriptors, target.descriptors)?;
        watch.lap("nearest neighbours");
        return Ok(DenseMap {
            map,
            fmap: None,
            stages: watch.stages,
            candidates: Vec::new(),
        });
    }
    if opts.refinement == Refinement::Bcicp {
        return bcicp_map(source, target, opts, watch);
    }
    if let Some(c) = opts.coarse {
        if c.applies(source.mesh.vertex_count()) || c.applies(target.mesh.vertex_count()) {
            return coarse_to_fine(source, target, opts, c, watch);
        }
    }
    let mut prepared = Prepared::new(source, target, opts, &mut watch)?;
    let (map, fmap, candidates) = match opts.refinement {
        Refinement::Best => prepared.best(&mut watch)?,
        Refinement::BothWays => prepared.both_ways(&mut watch)?,
        r => {
            let (map, fmap) = prepared.run(r, &mut watch)?;
            (map, fmap, Vec::new())
        }
    };
    Ok(DenseMap {
        map,
        fmap: Some(fmap),
        stages: watch.stages,
        candidates,
    })
}
