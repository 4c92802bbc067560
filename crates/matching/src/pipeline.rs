//! The dense-map pipelines from descriptors to a vertex-to-vertex map: nearest neighbours, a
//! fitted functional map, ZoomOut from either, and the discrete optimisation. One entry point,
//! [`dense_map`], used by the CLI and the evaluation alike.

use std::time::{Duration, Instant};

use asmw_mesh::TriMesh;
use faer::MatRef;
use rayon::prelude::*;

use crate::basis::Basis;
use crate::bcicp::{BcicpOptions, BcicpShape};
use crate::coarse::{lifted, Coarse, CoarseShape};
use crate::discrete::{optimise, DiscreteOptions};
use crate::error::MatchError;
use crate::fit::{fit_functional_map, FitOptions, FitShape};
use crate::flips::{repair_flips, FlipOptions, Repaired};
use crate::fmap::{check_map, FunctionalMap, Recovery};
use crate::nearest::nearest_neighbours;
use crate::sample::farthest_points;
use crate::score::map_score;
use crate::symmetry::symmetry_map;
use crate::tears::{repair_tears, TearOptions};
use crate::zoomout::{zoomout, zoomout_from_pointwise, Refined, Subsample, ZoomOutOptions};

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
    /// Six candidates, keeping the one with the lowest [`map_score`] (no ground truth
    /// involved): `oriented` (`fmap-zoomout` repaired), `zoomout` and `discrete`; ZoomOut from
    /// the functional map fitted the other way (target → source), reversed; and the other
    /// direction's whole `oriented` and `zoomout`, their final functional maps reversed and
    /// made maps source → target. A pair whose one direction fails is often solved the other
    /// way. Where the target has its descriptors' mirror permutation, the kept candidate's
    /// flipped regions are then repaired as in `oriented` (unless it is `oriented` itself);
    /// without mirror permutations the `oriented` candidates are plain `fmap-zoomout`. On the
    /// 82 FAUST_r pairs `fmap-zoomout` fails, one way: 0.151 with the six candidates unrepaired,
    /// 0.070 with only the kept one repaired, 0.0315 with the repaired candidates of both
    /// directions (`both-ways` 0.0423, `oriented` 0.083).
    Best,
    /// `fmap-zoomout`, then its flipped regions repaired ([`crate::flips`]): where the map
    /// reverses orientation it is sent through the target's symmetry
    /// ([`crate::symmetry::symmetry_map`]) and ZoomOut rerun, kept where the [`map_score`]
    /// falls. Needs the target descriptors' mirror permutation ([`MapShape::mirror`]); with an
    /// isotropic descriptor (the identity permutation) there is no symmetry to find, and the
    /// repair can only rerun ZoomOut from the same map. Then its torn regions are refitted
    /// ([`crate::tears`], unless [`PipelineOptions::tears`] has no rounds): a part turned
    /// half-way round the body's axis keeps its orientation and is found by the seam around it.
    Oriented,
    /// `oriented` both ways: source → target, and target → source with its functional map
    /// reversed ([`FunctionalMap::reversed`]), read off as a map source → target and repaired
    /// once more as one (the read-off can reflect a region the reverse map had right); keeps
    /// the one with the lower [`map_score`]. A pair one direction fails is often solved the
    /// other way: of the 31 directed FAUST_r pairs (of 600) that `oriented` leaves above 0.06,
    /// the reverse of 23 is below it. Then, where the kept map's score says it may be wrong on
    /// a near-isometric pair, a second opinion ([`SecondFit`]): the reverse direction again
    /// from a smaller fit, kept if it scores clearly lower, and a third
    /// ([`PipelineOptions::nearest_opinion`]): ZoomOut from the nearest-neighbour map, forward
    /// and then from the reverse direction's, reversed; where it is still in doubt, a fourth
    /// ([`PipelineOptions::discrete_opinion`]): the discrete optimisation. A forward
    /// map that scores low enough ([`PipelineOptions::trust`]) is kept alone, the reverse
    /// direction not run. Needs both shapes' mirror permutations.
    BothWays,
    /// BCICP ([`crate::bcicp`]): a pair's maps in both directions refined together for
    /// continuity, coverage and their agreement, from two starts — the fitted functional
    /// map's maps (`fmap`) and the descriptors' nearest neighbours (`none`), each made both
    /// ways — the result with the lower [`map_score`] kept. Made for pairs that are not
    /// isometric: on TOSCA_r_noniso (40 pairs both ways) 0.1346 where `both-ways` gives
    /// 0.2187. Started from `both-ways`' maps BCICP does worse: ZoomOut's sharp maps are often
    /// in the wrong basin there (half the body mirrored), the sloppier starts less often
    /// (README, "BCICP for shapes that are not isometric"). A pair whose `both-ways` map
    /// scores below [`PipelineOptions::doubt`] keeps that map, since BCICP's starts have no
    /// sense of left and right (on a symmetric body its maps can come out mirrored): `bcicp`
    /// costs `both-ways`' time there, and needs the mirror permutations `both-ways` needs.
    /// Refuses meshes above [`BCICP_MAX_VERTICES`] (its pointwise steps compare every vertex
    /// of one shape with every vertex of the other).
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

/// The pipelines' orientation weight (relative, see [`crate::fit`]): on 12 hard FAUST_r pairs
/// both ways fmap-zoomout goes from 0.128 (no orientation term) to 0.105 at 1e-3, 0.106 at 3e-3,
/// 0.109 at 1e-2 and 0.140 at 0.1; on the first 8 pairs it stays at 0.0199.
pub const ORIENTATION_WEIGHT: f64 = 1e-3;

/// `both-ways`' second opinion: the reverse direction once more, from a functional map fitted
/// in a smaller basis, offered where the two maps' better score is in doubt
/// ([`PipelineOptions::doubt`]) but the pair near-isometric. The fit's size decides the basin ZoomOut falls into: on FAUST_r a
/// 30 × 30 fit turns some maps half-way round the body's axis (left and front sent to right
/// and back) where a 20 × 20 fit does not, and the other way round; neither size is better
/// everywhere (README, "The fit's size decides the basin").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SecondFit {
    /// The second fit's basis size, k × k (default 20; 0 turns the second opinion off).
    pub k: usize,
    /// Asked only when the better map's [`map_score`] is in doubt and below this (default 3:
    /// the maps of near-isometric pairs score below it, those of TOSCA_r_noniso's pairs
    /// across classes 5–60, where a lower score was as often a worse map as a better one).
    pub below: f64,
    /// Kept only if its score is below this share of the better map's (default 0.9).
    pub margin: f64,
}

impl Default for SecondFit {
    fn default() -> Self {
        SecondFit {
            k: 20,
            below: 3.0,
            margin: 0.9,
        }
    }
}

impl SecondFit {
    /// No second opinion.
    pub const OFF: SecondFit = SecondFit {
        k: 0,
        below: 3.0,
        margin: 0.9,
    };
}

/// Every option of every pipeline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PipelineOptions {
    /// The pipeline. Default `BothWays`, which needs both shapes' [`MapShape::mirror`]: more
    /// accurate than `Oriented` on every collection measured (FAUST_r all 300 pairs both ways
    /// 0.0214 against 0.0275, 9 directed pairs above 0.06 against 31; TOSCA_r_iso 0.0308 /
    /// 0.0321, TOSCA_r_noniso 0.2373 / 0.2435, the synthetic bodies 0.0660 / 0.0733, each on
    /// its first 40 pairs both ways), which is more accurate than `FmapZoomOut` everywhere;
    /// in 2.6 times `Oriented`'s time and 7 times `FmapZoomOut`'s (1.34 s, 0.52 s and 0.19 s
    /// per pair of 5K shapes). `Best` is more accurate still (FAUST_r 0.0191, synthetic 0.0441) in twice
    /// `BothWays`' time (README, "Both directions"). Those figures predate the area-correct
    /// reading of functional maps (README, "Shapes of different sizes"); with it `BothWays`
    /// gives FAUST_r 0.0231 (16 above 0.06), TOSCA_r_iso 0.0296, TOSCA_r_noniso 0.2355 and the
    /// synthetic bodies 0.0406; with the orientation factor in the map score (README, "The
    /// orientation in the map score") FAUST_r 0.0230 (18), TOSCA_r_iso 0.0295, TOSCA_r_noniso
    /// 0.2233 and the synthetic bodies 0.0420; with the tear repair (README, "Torn maps")
    /// FAUST_r 0.0226 (16), TOSCA_r_iso 0.0272 (0), TOSCA_r_noniso 0.2237 and the synthetic
    /// bodies 0.0338 (2); with the reversed map repaired and the second fit (README, "A second
    /// opinion") FAUST_r 0.0189 (6), TOSCA_r_iso 0.0265 (0), TOSCA_r_noniso 0.2225 and the
    /// synthetic bodies 0.0338 (2).
    /// Without mirror permutations choose `FmapZoomOut` (`Oriented` and `BothWays` refuse).
    pub refinement: Refinement,
    /// The functional-map fit (`fmap`, `fmap-zoomout`, `discrete`, `best`); its orientation
    /// weight defaults to [`ORIENTATION_WEIGHT`] here (0 in [`FitOptions::default`], which may
    /// have no meshes).
    pub fit: FitOptions,
    /// How the fitted map is read off pointwise (`fmap`).
    pub fit_recovery: Recovery,
    /// ZoomOut's schedule (`zoomout`, `fmap-zoomout`; `discrete` takes k_init, step, k_final).
    pub zoomout: ZoomOutOptions,
    /// The discrete optimisation's terms.
    pub discrete: DiscreteOptions,
    /// The flip repair (`oriented`).
    pub flips: FlipOptions,
    /// The tear repair after it (`oriented`; `rounds: 0` turns it off).
    pub tears: TearOptions,
    /// `both-ways`: a map whose [`map_score`] is above this is in doubt (default 0.3). Only
    /// where the forward map is in doubt is the reverse direction's map repaired once more as
    /// a map source → target, and only where the better map is in doubt is the second opinion
    /// asked. On FAUST_r (300 pairs both ways) 18 % of the forward maps are in doubt; asking
    /// both steps of every map gave the same errors there and on the first 40 pairs of TOSCA_r
    /// and the synthetic bodies, to 1e-4, for more time on most pairs (README, "A second
    /// opinion").
    pub doubt: f64,
    /// `both-ways`: a forward map (fitted, ZoomOut, repaired) whose [`map_score`] is positive
    /// and below this, and not in doubt, is kept without the reverse direction, which then is
    /// not run (the forward direction runs first, alone, instead of side by side with the
    /// reverse one). 0: both directions on every pair, side by side. Default 0.2: on FAUST_r
    /// (300 pairs both ways) 67 % of the forward maps score below it, and matching a pair takes
    /// 16 % less time for 0.0003 more mean error (0.0189 → 0.0192, the same 6 directed pairs
    /// above 0.06; README, "Trusted maps").
    pub trust: f64,
    /// `both-ways`' second opinion ([`SecondFit::OFF`] turns it off).
    pub second_fit: SecondFit,
    /// `both-ways`: where the best map (of both directions and the second opinion) is in doubt
    /// and below [`SecondFit::below`], two more candidates, from other basins: ZoomOut from
    /// the descriptors' nearest-neighbour map (no functional-map fit) and its repairs, then
    /// ZoomOut from the reverse direction's nearest-neighbour map, reversed; each kept under
    /// the second fit's margin. Default on: FAUST_r (300 pairs both ways) 0.0192 → 0.0188 (6 →
    /// 4 directed pairs above 0.06) with the forward one, → 0.0183 (3) with both; the
    /// synthetic bodies 0.0340 → 0.0270; TOSCA_r as before; the forward half 5–29 % more time
    /// per pair, the reverse half 0.26–0.29 s on each map that asks (README, "A third opinion").
    pub nearest_opinion: bool,
    /// `both-ways`: where the best map after the third opinion is still in doubt and below
    /// [`SecondFit::below`], one more candidate, from another method: the discrete
    /// optimisation ([`Refinement::Discrete`]), not repaired, kept under the second fit's
    /// margin. Default on: FAUST_r (300 pairs both ways) 0.0183 → 0.0178, 3 → 2 directed pairs
    /// above 0.06, worst 0.325 → 0.139; TOSCA_r_iso 0.0264 → 0.0263; TOSCA_r_noniso and the
    /// synthetic bodies unchanged; 0.51–0.85 s on each map that asks (README, "A fourth
    /// opinion").
    pub discrete_opinion: bool,
    /// Farthest-point samples per shape for the intermediate iterations (None: every vertex;
    /// meshes with fewer vertices are not subsampled). Default 2000: on FAUST_r (5K vertices)
    /// the same error as every vertex (0.0199 over 8 pairs) at a third of the time.
    pub samples: Option<usize>,
    /// Coarse-to-fine matching of large shapes ([`crate::coarse`]; None: every shape at full
    /// resolution). Default: shapes above 10 000 vertices are decimated to 5000, the pipeline
    /// runs on those, and its functional map is read off once at full resolution.
    pub coarse: Option<Coarse>,
    /// BCICP's options (`bcicp`).
    pub bcicp: BcicpOptions,
}

impl Default for PipelineOptions {
    fn default() -> Self {
        PipelineOptions {
            refinement: Refinement::BothWays,
            fit: FitOptions {
                orientation_weight: ORIENTATION_WEIGHT,
                ..FitOptions::default()
            },
            fit_recovery: Recovery::Adjoint,
            zoomout: ZoomOutOptions::default(),
            discrete: DiscreteOptions::default(),
            flips: FlipOptions::default(),
            tears: TearOptions::default(),
            doubt: 0.3,
            trust: 0.2,
            second_fit: SecondFit::default(),
            nearest_opinion: true,
            discrete_opinion: true,
            samples: Some(2000),
            coarse: Some(Coarse::default()),
            bcicp: BcicpOptions::default(),
        }
    }
}

impl PipelineOptions {
    /// Checks what can be checked before any descriptor or basis exists (so that a command can
    /// refuse bad options before the expensive part): ZoomOut's schedule, the fit's sizes and
    /// weights, the number of samples.
    pub fn check(&self) -> Result<(), MatchError> {
        if self.refinement == Refinement::None {
            return Ok(());
        }
        self.zoomout.check_schedule()?;
        let f = &self.fit;
        if f.k_from == 0 || f.k_to == 0 {
            return Err(MatchError::Invalid(format!(
                "the functional-map fit's size {} x {} must be positive",
                f.k_to, f.k_from
            )));
        }
        let d = &self.discrete;
        for (name, w) in [
            ("descriptor", f.descriptor_weight),
            ("Laplacian", f.laplacian_weight),
            ("commutativity", f.commutativity_weight),
            ("orientation", f.orientation_weight),
            ("discrete descriptor", d.descriptor_weight),
        ] {
            if !(w.is_finite() && w >= 0.0) {
                return Err(MatchError::Invalid(format!(
                    "the {name} weight is {w}: weights are finite and >= 0"
                )));
            }
        }
        if matches!(
            self.refinement,
            Refinement::Oriented | Refinement::BothWays | Refinement::Bcicp
        ) && self.flips.smoothing == 0
        {
            return Err(MatchError::Invalid(
                "the flip repair's smoothing must be positive".into(),
            ));
        }
        if self.flips.symmetry_k_final == Some(0) {
            return Err(MatchError::Invalid(
                "the symmetry maps' ZoomOut size must be positive".into(),
            ));
        }
        if self.flips.symmetry_step == Some(0) {
            return Err(MatchError::Invalid(
                "the symmetry maps' ZoomOut step must be positive".into(),
            ));
        }
        let t = &self.tears;
        if t.rounds > 0 && !(t.factor > 0.0 && t.factor.is_finite()) {
            return Err(MatchError::Invalid(format!(
                "the tear repair's factor is {}: it must be positive and finite",
                t.factor
            )));
        }
        if self.doubt.is_nan() {
            return Err(MatchError::Invalid(
                "the doubt threshold is NaN: give a score (or -inf: every map is in doubt)".into(),
            ));
        }
        if !(self.trust >= 0.0 && self.trust.is_finite()) {
            return Err(MatchError::Invalid(format!(
                "the trust threshold is {}: give a finite score >= 0 (0: never trusted)",
                self.trust
            )));
        }
        let sf = &self.second_fit;
        if sf.k > 0 && !(sf.below > self.doubt && sf.margin > 0.0 && sf.margin <= 1.0) {
            return Err(MatchError::Invalid(format!(
                "the second fit asks between scores {} (the doubt threshold) and {} with margin {}: need the upper bound above the doubt threshold and a margin in (0, 1]",
                self.doubt, sf.below, sf.margin
            )));
        }
        if self.samples == Some(0) {
            return Err(MatchError::Invalid(
                "0 samples: give a positive number, or None for every vertex".into(),
            ));
        }
        if let Some(c) = &self.coarse {
            c.check()?;
        }
        Ok(())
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
    /// Its [`map_score`].
    pub score: f64,
    /// The map, source → target.
    pub map: Vec<usize>,
}

/// Wall time per stage.
struct Stopwatch {
    stages: Vec<(&'static str, Duration)>,
    clock: Instant,
}

impl Stopwatch {
    fn new() -> Self {
        Stopwatch {
            stages: Vec::new(),
            clock: Instant::now(),
        }
    }

    fn lap(&mut self, name: &'static str) {
        self.stages.push((name, self.clock.elapsed()));
        self.clock = Instant::now();
    }

    /// Appends stages timed elsewhere (an inner pipeline, a branch run beside this one) and
    /// restarts the clock, so the next lap counts only what follows them.
    fn include(&mut self, stages: Vec<(&'static str, Duration)>) {
        self.stages.extend(stages);
        self.clock = Instant::now();
    }
}

/// Stage names of one repair: the symmetry (when made), the flip repair (the rest of it) and
/// the tear repair.
type RepairStages = [&'static str; 3];

const FORWARD_REPAIR: RepairStages = ["target symmetry", "flip repair", "tear repair"];
const REVERSE_REPAIR: RepairStages = [
    "source symmetry",
    "reverse flip repair",
    "reverse tear repair",
];
const REVERSED_REPAIR: RepairStages = [
    "target symmetry",
    "reversed-map flip repair",
    "reversed-map tear repair",
];
const NEAREST_REPAIR: RepairStages = [
    "target symmetry",
    "nearest-neighbour flip repair",
    "nearest-neighbour tear repair",
];
const SECOND_FIT_REPAIR: RepairStages = [
    "source symmetry",
    "second-fit flip repair",
    "second-fit tear repair",
];

/// [`repair_flips`] of a map in direction `d` (Forward: source → target) with its target's
/// [`symmetry_map`], made only if the map has something to repair and then kept for the pair's
/// later repairs in that direction, then [`repair_tears`] (unless its rounds are 0), timed as
/// `stages`.
fn repaired(
    prepared: &mut Prepared<'_, '_>,
    initial: (Vec<usize>, FunctionalMap),
    d: Direction,
    stages: RepairStages,
    watch: &mut Stopwatch,
) -> Result<Repaired, MatchError> {
    let opts = prepared.opts;
    let cached = prepared.symmetries[d.index()].clone();
    let mut made: Option<(Vec<usize>, Duration)> = None;
    let r = {
        let p = &*prepared;
        let ((onto, _), (from, _)) = p.sides(d);
        repair_flips(
            from,
            onto,
            initial,
            || match cached {
                Some(s) => Ok(s),
                None => {
                    let t = Instant::now();
                    let s = symmetry_map(
                        onto,
                        &opts.flips.symmetry_zoomout(&opts.zoomout),
                        p.own_samples(d),
                    )?;
                    made = Some((s.clone(), t.elapsed()));
                    Ok(s)
                }
            },
            &opts.zoomout,
            p.subsample(d),
            &opts.flips,
        )?
    };
    let total = watch.clock.elapsed();
    let [symmetry, repair, tears] = stages;
    if let Some((s, t)) = made {
        prepared.symmetries[d.index()] = Some(s);
        watch.stages.push((symmetry, t));
        watch.stages.push((repair, total.saturating_sub(t)));
    } else {
        watch.stages.push((repair, total));
    }
    watch.clock = Instant::now();
    if opts.tears.rounds == 0 {
        return Ok(r);
    }
    let ((onto, _), (from, _)) = prepared.sides(d);
    let t = repair_tears(
        from,
        onto,
        (r.map, r.fmap, r.score),
        &opts.zoomout,
        prepared.subsample(d),
        &opts.tears,
    )?;
    watch.lap(tears);
    Ok(Repaired {
        kept: r.kept + t.kept,
        tried: r.tried + t.tried,
        ..t
    })
}

/// One more opinion of `both-ways`: `opinion` (a map, its functional map, its score) joins the
/// candidates, and becomes the kept map (its candidate first) if it scores under `margin` times
/// the best so far.
fn offer(
    candidates: &mut Vec<Candidate>,
    kept: &mut (Vec<usize>, FunctionalMap),
    name: &'static str,
    opinion: (Vec<usize>, FunctionalMap, f64),
    margin: f64,
) {
    let (map, fmap, score) = opinion;
    let best = candidates[0].score;
    candidates.push(Candidate {
        name,
        score,
        map: map.clone(),
    });
    if score < margin * best {
        let last = candidates.len() - 1;
        candidates.swap(0, last);
        *kept = (map, fmap);
    }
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

/// `bcicp`: [`crate::bcicp::bcicp`] from two starts, the fitted functional map's map and the
/// descriptors' nearest neighbours (each made both ways), the lower map score kept.
fn bcicp_map(
    source: &MapShape<'_>,
    target: &MapShape<'_>,
    opts: &PipelineOptions,
    mut watch: Stopwatch,
) -> Result<DenseMap, MatchError> {
    for (s, side) in [(source, "source"), (target, "target")] {
        if s.mesh.vertex_count() > BCICP_MAX_VERTICES {
            return Err(MatchError::Invalid(format!(
                "bcicp takes meshes of at most {BCICP_MAX_VERTICES} vertices; the {side} has {} \
                 (use both-ways)",
                s.mesh.vertex_count()
            )));
        }
    }
    let (bs, bt) = (basis(source, "source")?, basis(target, "target")?);
    // A near-isometric pair that `both-ways` solves keeps its map: BCICP's starts carry no
    // sense of left and right, and on a symmetric body its maps may come out mirrored.
    let kept = dense_map(
        source,
        target,
        &PipelineOptions {
            refinement: Refinement::BothWays,
            ..*opts
        },
    )?;
    let kept_score = map_score(source, target, &kept.map, opts.zoomout.k_final)?;
    watch.lap("both-ways");
    if kept_score < opts.doubt {
        return Ok(DenseMap {
            candidates: vec![Candidate {
                name: "both-ways",
                score: kept_score,
                map: kept.map.clone(),
            }],
            stages: watch.stages,
            ..kept
        });
    }
    let each_way = |r: Refinement| -> Result<(Vec<usize>, Vec<usize>), MatchError> {
        let o = PipelineOptions {
            refinement: r,
            ..*opts
        };
        Ok((
            dense_map(source, target, &o)?.map,
            dense_map(target, source, &o)?.map,
        ))
    };
    let (f12, f21) = each_way(Refinement::Fmap)?;
    let (n12, n21) = each_way(Refinement::None)?;
    watch.lap("starts");
    let (s1, s2) = (
        BcicpShape {
            mesh: source.mesh,
            basis: bs,
        },
        BcicpShape {
            mesh: target.mesh,
            basis: bt,
        },
    );
    let starts = vec![
        ("bcicp-from-fmap", f12, f21),
        ("bcicp-from-nearest", n12, n21),
    ];
    // The starts side by side: BCICP's pointwise repairs run on one thread each.
    let refined = |(name, t12, t21): (&'static str, Vec<usize>, Vec<usize>)| {
        let (map, _) = crate::bcicp::bcicp(&s1, &s2, &t12, &t21, &opts.bcicp)?;
        let score = map_score(source, target, &map, opts.zoomout.k_final)?;
        Ok::<_, MatchError>(Candidate { name, score, map })
    };
    let mut candidates = starts
        .into_par_iter()
        .map(refined)
        .collect::<Result<Vec<_>, _>>()?;
    watch.lap("bcicp");
    let best = (0..candidates.len())
        .reduce(|a, b| {
            if candidates[b].score < candidates[a].score {
                b
            } else {
                a
            }
        })
        .unwrap_or(0);
    candidates.swap(0, best);
    let map = candidates[0].map.clone();
    let k = opts.zoomout.k_final.min(bs.len()).min(bt.len());
    let fmap = FunctionalMap::from_pointwise(&map, &bt, &bs, k, k)?;
    Ok(DenseMap {
        map,
        fmap: Some(fmap),
        stages: watch.stages,
        candidates,
    })
}

/// [`dense_map`] of the shapes `coarse` decimates on their coarse copies ([`crate::coarse`]),
/// its functional map read off at full resolution; the candidates' maps lifted through the
/// regions ([`lifted`]).
fn coarse_to_fine(
    source: &MapShape<'_>,
    target: &MapShape<'_>,
    opts: &PipelineOptions,
    coarse: Coarse,
    mut watch: Stopwatch,
) -> Result<DenseMap, MatchError> {
    let decimated = |s: &MapShape<'_>, side: &str| -> Result<Option<CoarseShape>, MatchError> {
        if coarse.applies(s.mesh.vertex_count()) {
            CoarseShape::new(s, coarse.vertices, side).map(Some)
        } else {
            Ok(None)
        }
    };
    let (cs, ct) = rayon::join(
        || decimated(source, "source"),
        || decimated(target, "target"),
    );
    let (cs, ct) = (cs?, ct?);
    watch.lap("decimation");
    fn on<'a>(c: &'a Option<CoarseShape>, fine: &MapShape<'a>) -> Result<MapShape<'a>, MatchError> {
        match c {
            Some(c) => c.shape(fine),
            None => Ok(*fine),
        }
    }
    let (s, t) = (on(&cs, source)?, on(&ct, target)?);
    let inner = dense_map(
        &s,
        &t,
        &PipelineOptions {
            coarse: None,
            ..*opts
        },
    )?;
    watch.include(inner.stages);
    let fmap = inner.fmap.ok_or_else(|| {
        MatchError::Invalid("coarse matching needs a refinement with a functional map".into())
    })?;
    let (bs, bt) = (basis(source, "source")?, basis(target, "target")?);
    let recovery = match opts.refinement {
        Refinement::Fmap => opts.fit_recovery,
        _ => opts.zoomout.recovery,
    };
    let map = fmap.pointwise(&bt, &bs, recovery)?;
    watch.lap("full-resolution read-off");
    let (ds, dt) = (
        cs.as_ref().map(|c| &c.decimated),
        ct.as_ref().map(|c| &c.decimated),
    );
    let n = source.mesh.vertex_count();
    let candidates = inner
        .candidates
        .into_iter()
        .map(|c| Candidate {
            map: lifted(&c.map, ds, dt, n),
            ..c
        })
        .collect();
    Ok(DenseMap {
        map,
        fmap: Some(fmap),
        stages: watch.stages,
        candidates,
    })
}

/// What every refinement of one pair shares: the bases, the samples and (computed once, when
/// first needed) the fitted functional map.
#[derive(Clone)]
struct Prepared<'s, 'a> {
    source: &'s MapShape<'a>,
    target: &'s MapShape<'a>,
    opts: &'s PipelineOptions,
    bs: Basis<'a>,
    bt: Basis<'a>,
    /// (source samples, target samples).
    samples: Option<(Vec<usize>, Vec<usize>)>,
    fitted: Option<FunctionalMap>,
    /// The functional map fitted the other way (source functions to the target).
    reverse: Option<FunctionalMap>,
    /// The symmetry of the shape a map in each direction lands on (Forward: the target's),
    /// once a repair has made it.
    symmetries: [Option<Vec<usize>>; 2],
}

/// Which way a functional map runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Direction {
    /// Target functions to the source: the pointwise map source → target.
    Forward,
    /// Source functions to the target: the pointwise map target → source.
    Reverse,
}

impl Direction {
    fn index(self) -> usize {
        match self {
            Direction::Forward => 0,
            Direction::Reverse => 1,
        }
    }
}

impl<'s, 'a> Prepared<'s, 'a> {
    fn new(
        source: &'s MapShape<'a>,
        target: &'s MapShape<'a>,
        opts: &'s PipelineOptions,
        watch: &mut Stopwatch,
    ) -> Result<Self, MatchError> {
        let (bs, bt) = (basis(source, "source")?, basis(target, "target")?);
        let samples = match opts.samples {
            Some(s) if s < source.mesh.vertex_count() || s < target.mesh.vertex_count() => {
                let v = rayon::join(
                    || farthest_points(source.mesh.positions(), s),
                    || farthest_points(target.mesh.positions(), s),
                );
                watch.lap("subsampling");
                Some(v)
            }
            _ => None,
        };
        let known = |s: &MapShape<'_>, side: &str| -> Result<Option<Vec<usize>>, MatchError> {
            let Some(sym) = s.symmetry else {
                return Ok(None);
            };
            let n = s.mesh.vertex_count();
            check_map(sym, n, n).map_err(|e| match e {
                MatchError::Dimension(m) => {
                    MatchError::Dimension(format!("the {side} shape's given symmetry: {m}"))
                }
                other => other,
            })?;
            Ok(Some(sym.to_vec()))
        };
        Ok(Prepared {
            source,
            target,
            opts,
            bs,
            bt,
            samples,
            fitted: None,
            reverse: None,
            symmetries: [known(target, "target")?, known(source, "source")?],
        })
    }

    /// `(from, to)` of a functional map in direction `d` (Forward: target functions to the
    /// source, whose pointwise map is source → target).
    fn sides(&self, d: Direction) -> ((&MapShape<'a>, Basis<'a>), (&MapShape<'a>, Basis<'a>)) {
        let (s, t) = ((self.source, self.bs), (self.target, self.bt));
        match d {
            Direction::Forward => (t, s),
            Direction::Reverse => (s, t),
        }
    }

    /// The samples of the shape a map in direction `d` lands on (Forward: the target, Reverse:
    /// the source), where a map of it onto itself (or its mirror image) would be subsampled:
    /// when it has more vertices than the samples asked for.
    fn own_samples(&self, d: Direction) -> Option<&[usize]> {
        let (onto, _) = self.sides(d);
        let own = own_sample_count(self.opts.samples, onto.0.mesh.vertex_count());
        match (own, &self.samples) {
            (Some(_), Some((s, t))) => Some(match d {
                Direction::Forward => t.as_slice(),
                Direction::Reverse => s.as_slice(),
            }),
            _ => None,
        }
    }

    /// The samples as ZoomOut takes them in direction `d`.
    fn subsample(&self, d: Direction) -> Option<Subsample<'_>> {
        self.samples.as_ref().map(|(s, t)| match d {
            Direction::Forward => Subsample { from: t, to: s },
            Direction::Reverse => Subsample { from: s, to: t },
        })
    }

    /// ZoomOut in direction `d` (Forward: source → target) from the descriptors'
    /// nearest-neighbour map (`zoomout`, and both halves of `both-ways`' third opinion), the
    /// nearest neighbours timed as their own stage.
    fn nearest_zoomout(&self, d: Direction, watch: &mut Stopwatch) -> Result<Refined, MatchError> {
        let ((from, from_basis), (to, to_basis)) = self.sides(d);
        // For every vertex of `to`, its nearest vertex of `from` in descriptor space.
        let init = nearest_neighbours(to.descriptors, from.descriptors)?;
        watch.lap(match d {
            Direction::Forward => "nearest neighbours",
            Direction::Reverse => "reverse nearest neighbours",
        });
        let opts = &self.opts.zoomout;
        zoomout_from_pointwise(&init, &from_basis, &to_basis, opts, self.subsample(d))
    }

    /// The functional map fitted to the descriptors in direction `d` (computed once each).
    /// Fitted the other way and reversed, it is for an isometry the same map, but the other
    /// direction's least-squares problem, which succeeds on different pairs.
    fn fitted(&mut self, d: Direction, watch: &mut Stopwatch) -> Result<FunctionalMap, MatchError> {
        let slot = match d {
            Direction::Forward => &self.fitted,
            Direction::Reverse => &self.reverse,
        };
        if let Some(c) = slot {
            return Ok(c.clone());
        }
        let c = self.fit_with(d, &self.opts.fit)?;
        watch.lap(match d {
            Direction::Forward => "functional map fit",
            Direction::Reverse => "reverse functional map fit",
        });
        match d {
            Direction::Forward => self.fitted = Some(c.clone()),
            Direction::Reverse => self.reverse = Some(c.clone()),
        }
        Ok(c)
    }

    /// The functional map fitted to the descriptors in direction `d` with `fit`.
    fn fit_with(&self, d: Direction, fit: &FitOptions) -> Result<FunctionalMap, MatchError> {
        let ((from, bf), (to, bt)) = self.sides(d);
        let shape = |s: &MapShape<'a>, basis| FitShape {
            basis,
            descriptors: s.descriptors,
            mesh: Some(s.mesh),
        };
        fit_functional_map(&shape(from, bf), &shape(to, bt), fit)
    }

    /// ZoomOut in direction `d` from `c` (its leading k_init block).
    fn zoomout(&self, c: &FunctionalMap, d: Direction) -> Result<Refined, MatchError> {
        let ((_, from), (_, to)) = self.sides(d);
        let k0 = self.opts.zoomout.k_init.min(c.k_from()).min(c.k_to());
        zoomout(
            c,
            &from,
            &to,
            &ZoomOutOptions {
                k_init: k0,
                ..self.opts.zoomout
            },
            self.subsample(d),
        )
    }

    /// `oriented` (see [`Refinement::Oriented`]): the repaired map with its map score.
    fn oriented(&mut self, watch: &mut Stopwatch) -> Result<Repaired, MatchError> {
        // Refused before any work, not only when a repair needs the symmetry.
        if self.target.mirror.is_none() {
            return Err(MatchError::Invalid(
                "`oriented` needs the target descriptors' mirror permutation (for its symmetry)"
                    .into(),
            ));
        }
        let initial = self.run(Refinement::FmapZoomOut, watch)?;
        repaired(self, initial, Direction::Forward, FORWARD_REPAIR, watch)
    }

    /// A functional map of the reverse direction made a map source → target: reversed, read
    /// off, and once more refitted to that map at ZoomOut's k_final and read off again (one
    /// ZoomOut iteration in this direction, which makes the map consistent with its own
    /// functional map and its score comparable with the forward candidates': on the 82 FAUST_r
    /// pairs `fmap-zoomout` fails, one way, `both-ways` 0.0454 without it, 0.0423 with it; on
    /// 30 pairs it does not fail, 0.0200 either way).
    fn reversed(&self, reverse: &FunctionalMap) -> Result<(Vec<usize>, FunctionalMap), MatchError> {
        let recovery = self.opts.zoomout.recovery;
        let k = self.opts.zoomout.k_final;
        let map = reverse
            .reversed(&self.bs, &self.bt)
            .pointwise(&self.bt, &self.bs, recovery)?;
        let fmap = FunctionalMap::from_pointwise(&map, &self.bt, &self.bs, k, k)?;
        let map = fmap.pointwise(&self.bt, &self.bs, recovery)?;
        Ok((map, fmap))
    }

    /// `best` (see [`Refinement::Best`]): the kept map, its functional map, and every candidate
    /// (the kept one first).
    fn best(
        &mut self,
        watch: &mut Stopwatch,
    ) -> Result<(Vec<usize>, FunctionalMap, Vec<Candidate>), MatchError> {
        use Direction::{Forward, Reverse};
        let (source, target, opts) = (self.source, self.target, self.opts);
        // (name, map, functional map, its map score where the repair has computed it: the
        // candidate that is repaired already)
        let mut made: Vec<(&'static str, Vec<usize>, FunctionalMap, Option<f64>)> = Vec::new();
        made.push(match target.mirror {
            Some(_) => {
                let r = self.oriented(watch)?;
                ("oriented", r.map, r.fmap, Some(r.score))
            }
            None => {
                let (map, fmap) = self.run(Refinement::FmapZoomOut, watch)?;
                ("fmap-zoomout", map, fmap, None)
            }
        });
        for r in [Refinement::ZoomOut, Refinement::Discrete] {
            let (map, fmap) = self.run(r, watch)?;
            made.push((r.name(), map, fmap, None));
        }
        let c = self.fitted(Reverse, watch)?;
        let r = self.zoomout(&c.reversed(&self.bs, &self.bt), Forward)?;
        made.push(("reverse-fit", r.map, r.fmap, None));
        // The whole reverse direction (repaired there where the source has a mirror
        // permutation), reversed.
        let r = self.zoomout(&c, Reverse)?;
        let (name, fmap) = match source.mirror {
            Some(_) => {
                watch.lap("reverse zoomout");
                let r = repaired(self, (r.map, r.fmap), Reverse, REVERSE_REPAIR, watch)?;
                ("reverse-oriented", r.fmap)
            }
            None => ("reverse-fmap-zoomout", r.fmap),
        };
        let (map, fmap) = self.reversed(&fmap)?;
        made.push((name, map, fmap, None));
        let init = nearest_neighbours(target.descriptors, source.descriptors)?;
        let r = zoomout_from_pointwise(
            &init,
            &self.bs,
            &self.bt,
            &opts.zoomout,
            self.subsample(Reverse),
        )?;
        let (map, fmap) = self.reversed(&r.fmap)?;
        made.push(("reverse-zoomout", map, fmap, None));
        watch.lap("reverse zoomout");
        let mut candidates = Vec::new();
        let mut best: Option<(usize, f64)> = None;
        for (i, (name, map, _, known)) in made.iter().enumerate() {
            let score = match known {
                Some(s) => *s,
                None => map_score(source, target, map, opts.zoomout.k_final)?,
            };
            if best.is_none_or(|b| score < b.1) {
                best = Some((i, score));
            }
            candidates.push(Candidate {
                name,
                score,
                map: map.clone(),
            });
        }
        watch.lap("map score");
        let (i, _) = best.ok_or_else(|| MatchError::Invalid("no candidate".into()))?;
        let (_, mut map, mut fmap, known) = made.swap_remove(i);
        // The kept one first.
        candidates.swap(0, i);
        if target.mirror.is_some() && known.is_none() {
            let r = repaired(self, (map, fmap), Forward, FORWARD_REPAIR, watch)?;
            if r.kept > 0 {
                candidates.insert(
                    0,
                    Candidate {
                        name: "repaired",
                        score: r.score,
                        map: r.map.clone(),
                    },
                );
            }
            (map, fmap) = (r.map, r.fmap);
        }
        Ok((map, fmap, candidates))
    }

    /// The reverse direction from its functional map `c` (source functions to the target):
    /// ZoomOut (timed as `zoomout`), its repairs (as `stages`), and reversed into a map source
    /// → target with its functional map (untimed: the caller's next lap).
    fn reverse_map(
        &mut self,
        c: &FunctionalMap,
        zoomout: &'static str,
        stages: RepairStages,
        watch: &mut Stopwatch,
    ) -> Result<(Vec<usize>, FunctionalMap), MatchError> {
        let r = self.zoomout(c, Direction::Reverse)?;
        watch.lap(zoomout);
        let r = repaired(self, (r.map, r.fmap), Direction::Reverse, stages, watch)?;
        self.reversed(&r.fmap)
    }

    /// [`SecondFit`]'s map source → target, its functional map and its score, if a kept map
    /// scored `best` asks for it: the reverse direction fitted at the second fit's size,
    /// ZoomOut, its repairs, reversed.
    fn second_opinion(
        &mut self,
        best: f64,
        watch: &mut Stopwatch,
    ) -> Result<Option<(Vec<usize>, FunctionalMap, f64)>, MatchError> {
        let sf = self.opts.second_fit;
        if !self.asks(sf.k > 0, best) {
            return Ok(None);
        }
        let fit = FitOptions {
            k_from: sf.k,
            k_to: sf.k,
            ..self.opts.fit
        };
        let c = self.fit_with(Direction::Reverse, &fit)?;
        watch.lap("second fit");
        let map = self.reverse_map(&c, "second-fit zoomout", SECOND_FIT_REPAIR, watch)?;
        self.scored(map, "second-fit map score", watch).map(Some)
    }

    /// Whether an opinion switched `on` is asked where the best map so far scored `best`: in
    /// doubt ([`PipelineOptions::doubt`]), and below the second fit's upper bound
    /// ([`SecondFit::below`], the near-isometric pairs). The second, third and fourth opinions
    /// share this band.
    fn asks(&self, on: bool, best: f64) -> bool {
        let opts = self.opts;
        on && best > opts.doubt && best < opts.second_fit.below
    }

    /// A map source → target with its functional map and its [`map_score`] at ZoomOut's
    /// k_final, the score timed as `stage`.
    fn scored(
        &self,
        (map, fmap): (Vec<usize>, FunctionalMap),
        stage: &'static str,
        watch: &mut Stopwatch,
    ) -> Result<(Vec<usize>, FunctionalMap, f64), MatchError> {
        let score = map_score(self.source, self.target, &map, self.opts.zoomout.k_final)?;
        watch.lap(stage);
        Ok((map, fmap, score))
    }

    /// [`PipelineOptions::nearest_opinion`]'s map source → target, its functional map and its
    /// score, if the best map so far, scored `best`, asks for it (in doubt, below the second
    /// fit's upper bound): ZoomOut from the descriptors' nearest-neighbour map, with no fit, and
    /// its repairs.
    fn nearest_opinion(
        &mut self,
        best: f64,
        watch: &mut Stopwatch,
    ) -> Result<Option<(Vec<usize>, FunctionalMap, f64)>, MatchError> {
        if !self.asks(self.opts.nearest_opinion, best) {
            return Ok(None);
        }
        let r = self.nearest_zoomout(Direction::Forward, watch)?;
        watch.lap("nearest-neighbour zoomout");
        let r = repaired(
            self,
            (r.map, r.fmap),
            Direction::Forward,
            NEAREST_REPAIR,
            watch,
        )?;
        Ok(Some((r.map, r.fmap, r.score)))
    }

    /// The third opinion's other half, asked as [`Self::nearest_opinion`] is, after it: ZoomOut
    /// target → source from the descriptors' nearest neighbours, reversed ([`Self::reversed`])
    /// into a map source → target and scored; not repaired (on FAUST_r, 300 pairs both ways,
    /// repairing it in either direction changed the mean error by 2e-5 for twice the time). A
    /// pair whose forward nearest-neighbour map falls into the wrong basin is often solved from
    /// the other side: FAUST_r tr_reg_089 → tr_reg_008 went from 0.275 to 0.023.
    fn reverse_nearest_opinion(
        &mut self,
        best: f64,
        watch: &mut Stopwatch,
    ) -> Result<Option<(Vec<usize>, FunctionalMap, f64)>, MatchError> {
        if !self.asks(self.opts.nearest_opinion, best) {
            return Ok(None);
        }
        let r = self.nearest_zoomout(Direction::Reverse, watch)?;
        watch.lap("reverse nearest-neighbour zoomout");
        let map = self.reversed(&r.fmap)?;
        self.scored(map, "reverse nearest-neighbour reversal", watch)
            .map(Some)
    }

    /// [`PipelineOptions::discrete_opinion`]'s map source → target, its functional map and its
    /// score, if the best map after the third opinion, scored `best`, still asks for it (in
    /// doubt, below the second fit's upper bound): the discrete optimisation from the fitted
    /// functional map's pointwise map (both directions at once, ASMWD in every pointwise step),
    /// scored, not repaired: on the 63 FAUST_r maps (of 600) that ask, repairing it changed no
    /// map's error, for 0.14–0.18 s more each.
    fn discrete_opinion(
        &mut self,
        best: f64,
        watch: &mut Stopwatch,
    ) -> Result<Option<(Vec<usize>, FunctionalMap, f64)>, MatchError> {
        if !self.asks(self.opts.discrete_opinion, best) {
            return Ok(None);
        }
        let map = self.discrete(watch)?;
        self.scored(map, "discrete map score", watch).map(Some)
    }

    /// `both-ways` (see [`Refinement::BothWays`]): the kept map, its functional map, and its
    /// candidates (one for a trusted forward map; otherwise two, one more for the second
    /// opinion, two more for the third, one per direction, and one more for the fourth; the
    /// kept one first).
    fn both_ways(
        &mut self,
        watch: &mut Stopwatch,
    ) -> Result<(Vec<usize>, FunctionalMap, Vec<Candidate>), MatchError> {
        if self.source.mirror.is_none() || self.target.mirror.is_none() {
            return Err(MatchError::Invalid(
                "`both-ways` needs both shapes' mirror permutations (for their symmetries)".into(),
            ));
        }
        let (forward, (map, fmap)) = if self.opts.trust > 0.0 {
            // The forward direction first, alone: a map it trusts is kept as it is.
            let forward = self.oriented(watch)?;
            if forward.score > 0.0
                && forward.score < self.opts.trust
                && forward.score <= self.opts.doubt
            {
                let kept = Candidate {
                    name: "oriented",
                    score: forward.score,
                    map: forward.map.clone(),
                };
                return Ok((forward.map, forward.fmap, vec![kept]));
            }
            let c = self.fitted(Direction::Reverse, watch)?;
            let r = self.reverse_map(&c, "reverse zoomout", REVERSE_REPAIR, watch)?;
            watch.lap("reversal");
            (forward, r)
        } else {
            // The two directions share nothing until their maps are compared: they run side
            // by side (each stage timed on its own branch, so the two branches' times overlap),
            // and the reverse branch's fit and symmetry are kept for what follows.
            let mut other = self.clone();
            let mut other_watch = Stopwatch::new();
            let (forward, reversed) = rayon::join(
                || self.oriented(watch),
                || {
                    let c = other.fitted(Direction::Reverse, &mut other_watch)?;
                    let r = other.reverse_map(
                        &c,
                        "reverse zoomout",
                        REVERSE_REPAIR,
                        &mut other_watch,
                    )?;
                    other_watch.lap("reversal");
                    Ok::<_, MatchError>(r)
                },
            );
            let forward = forward?;
            let reversed = reversed?;
            self.reverse = other.reverse;
            self.symmetries[Direction::Reverse.index()] =
                other.symmetries[Direction::Reverse.index()].take();
            watch.include(other_watch.stages);
            (forward, reversed)
        };
        // Read off the other way, the reverse map can reflect a region it had right (or keep
        // one it had wrong): repaired once more as a map source → target where the forward
        // map is in doubt (elsewhere that repair moved no collection's mean error by 1e-4).
        let reverse = if forward.score > self.opts.doubt {
            repaired(
                self,
                (map, fmap),
                Direction::Forward,
                REVERSED_REPAIR,
                watch,
            )?
        } else {
            let (map, fmap, score) = self.scored((map, fmap), "map score", watch)?;
            Repaired::start(map, fmap, score)
        };
        // Each repair's own score of its map, the same map_score at k_final.
        let mut candidates = vec![
            Candidate {
                name: "oriented",
                score: forward.score,
                map: forward.map.clone(),
            },
            Candidate {
                name: "reverse-oriented",
                score: reverse.score,
                map: reverse.map.clone(),
            },
        ];
        let (map, fmap) = if candidates[0].score <= candidates[1].score {
            (forward.map, forward.fmap)
        } else {
            candidates.swap(0, 1);
            (reverse.map, reverse.fmap)
        };
        let mut kept = (map, fmap);
        let margin = self.opts.second_fit.margin;
        if let Some(o) = self.second_opinion(candidates[0].score, watch)? {
            offer(&mut candidates, &mut kept, "reverse-second-fit", o, margin);
        }
        if let Some(o) = self.nearest_opinion(candidates[0].score, watch)? {
            offer(&mut candidates, &mut kept, "nearest-zoomout", o, margin);
        }
        if let Some(o) = self.reverse_nearest_opinion(candidates[0].score, watch)? {
            offer(
                &mut candidates,
                &mut kept,
                "reverse-nearest-zoomout",
                o,
                margin,
            );
        }
        if let Some(o) = self.discrete_opinion(candidates[0].score, watch)? {
            offer(&mut candidates, &mut kept, "discrete", o, margin);
        }
        let (map, fmap) = kept;
        Ok((map, fmap, candidates))
    }

    /// The discrete optimisation on ZoomOut's schedule from the fitted functional map's
    /// pointwise map: the map source → target and its functional map.
    fn discrete(
        &mut self,
        watch: &mut Stopwatch,
    ) -> Result<(Vec<usize>, FunctionalMap), MatchError> {
        let c = self.fitted(Direction::Forward, watch)?;
        let (bs, bt) = (self.bs, self.bt);
        let init = c.pointwise(&bt, &bs, self.opts.fit_recovery)?;
        let r = optimise(
            &init,
            (self.source.descriptors, &bs),
            (self.target.descriptors, &bt),
            &self.opts.zoomout,
            &self.opts.discrete,
            self.samples
                .as_ref()
                .map(|(s, t)| (s.as_slice(), t.as_slice())),
            false,
        )?;
        watch.lap("discrete optimisation");
        Ok((r.map, r.fmap))
    }

    /// One refinement (not `None` or `Best`): the map source → target and its functional map.
    fn run(
        &mut self,
        refinement: Refinement,
        watch: &mut Stopwatch,
    ) -> Result<(Vec<usize>, FunctionalMap), MatchError> {
        let opts = self.opts;
        let (bs, bt) = (self.bs, self.bt);
        Ok(match refinement {
            Refinement::None | Refinement::Best | Refinement::BothWays | Refinement::Bcicp => {
                return Err(MatchError::Invalid(format!(
                    "{} is not a single refinement",
                    refinement.name()
                )))
            }
            Refinement::Fmap => {
                let c = self.fitted(Direction::Forward, watch)?;
                let map = c.pointwise(&bt, &bs, opts.fit_recovery)?;
                watch.lap("pointwise map");
                (map, c)
            }
            Refinement::ZoomOut => {
                let r = self.nearest_zoomout(Direction::Forward, watch)?;
                watch.lap("zoomout");
                (r.map, r.fmap)
            }
            Refinement::FmapZoomOut => {
                let c = self.fitted(Direction::Forward, watch)?;
                let r = self.zoomout(&c, Direction::Forward)?;
                watch.lap("zoomout");
                (r.map, r.fmap)
            }
            Refinement::Discrete => self.discrete(watch)?,
            Refinement::Oriented => {
                let r = self.oriented(watch)?;
                (r.map, r.fmap)
            }
        })
    }
}
