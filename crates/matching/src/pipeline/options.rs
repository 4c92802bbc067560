//! The pipelines' options: [`PipelineOptions`] with its defaults and checks, and
//! `both-ways`' [`SecondFit`].

use crate::bcicp::BcicpOptions;
use crate::coarse::Coarse;
use crate::discrete::DiscreteOptions;
use crate::error::MatchError;
use crate::fit::FitOptions;
use crate::flips::FlipOptions;
use crate::fmap::Recovery;
use crate::tears::TearOptions;
use crate::zoomout::ZoomOutOptions;

use super::Refinement;

/// The pipelines' orientation weight (relative, see [`crate::fit`]): on 12 hard FAUST_r pairs
/// both ways fmap-zoomout goes from 0.128 (no orientation term) to 0.105 at 1e-3, 0.106 at 3e-3,
/// 0.109 at 1e-2 and 0.140 at 0.1; on the first 8 pairs it stays at 0.0199.
pub const ORIENTATION_WEIGHT: f64 = 1e-3;

/// `both-ways`' second opinion: the reverse direction once more, from a functional map fitted in a
/// smaller basis, offered where the two maps' better score is in doubt ([`PipelineOptions::doubt`])
/// but the pair near-isometric. The fit's size decides the basin ZoomOut falls into: on FAUST_r a
/// 30 × 30 fit turns some maps half-way round the body's axis (left and front sent to right and
/// back) where a 20 × 20 fit does not, and the other way round; neither size is better everywhere
/// (README, "The fit's size decides the basin").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SecondFit {
    /// The second fit's basis size, k × k (default 20; 0 turns the second opinion off).
    pub k: usize,
    /// Asked only when the better map's [`map_score`](crate::map_score) is in doubt and below this
    /// (default 3: the maps of near-isometric pairs score below it, those of TOSCA_r_noniso's pairs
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
    /// The pipeline. Default `BothWays`, which needs both shapes'
    /// [`MapShape::mirror`](super::MapShape::mirror): more accurate than `Oriented` on every
    /// collection measured (FAUST_r all 300 pairs both ways 0.0214 against 0.0275, 9 directed pairs
    /// above 0.06 against 31; TOSCA_r_iso 0.0308 / 0.0321, TOSCA_r_noniso 0.2373 / 0.2435, the
    /// synthetic bodies 0.0660 / 0.0733, each on its first 40 pairs both ways), which is more
    /// accurate than `FmapZoomOut` everywhere; in 2.6 times `Oriented`'s time and 7 times
    /// `FmapZoomOut`'s (1.34 s, 0.52 s and 0.19 s per pair of 5K shapes). `Best` is more accurate
    /// still (FAUST_r 0.0191, synthetic 0.0441) in twice `BothWays`' time (README, "Both
    /// directions"). Those figures predate the area-correct reading of functional maps (README,
    /// "Shapes of different sizes"); with it `BothWays` gives FAUST_r 0.0231 (16 above 0.06),
    /// TOSCA_r_iso 0.0296, TOSCA_r_noniso 0.2355 and the synthetic bodies 0.0406; with the
    /// orientation factor in the map score (README, "The orientation in the map score") FAUST_r
    /// 0.0230 (18), TOSCA_r_iso 0.0295, TOSCA_r_noniso 0.2233 and the synthetic bodies 0.0420; with
    /// the tear repair (README, "Torn maps") FAUST_r 0.0226 (16), TOSCA_r_iso 0.0272 (0),
    /// TOSCA_r_noniso 0.2237 and the synthetic bodies 0.0338 (2); with the reversed map repaired
    /// and the second fit (README, "A second opinion") FAUST_r 0.0189 (6), TOSCA_r_iso 0.0265 (0),
    /// TOSCA_r_noniso 0.2225 and the synthetic bodies 0.0338 (2). Without mirror permutations
    /// choose `FmapZoomOut` (`Oriented` and `BothWays` refuse).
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
    /// `both-ways`: a map whose [`map_score`](crate::map_score) is above this is in doubt (default
    /// 0.27). Only where the forward map is in doubt is the reverse direction's map repaired once
    /// more as a map source → target, and only where the better map is in doubt are the second
    /// to fourth opinions and the joint choice asked. On FAUST_r (300 pairs both ways) 18 % of
    /// the forward maps were in doubt at 0.3; asking both steps of every map gave the same
    /// errors there and on the first 40 pairs of TOSCA_r and the synthetic bodies, to 1e-4, for
    /// more time on most pairs (README, "A second opinion"). 0.27 instead of 0.3: FAUST_r 0.01769
    /// → 0.0175, tr_reg_032 → tr_reg_096 (a map scoring 0.274, half the body mirrored) 0.137 →
    /// 0.022, one directed pair above 0.06 instead of two; TOSCA_r_iso 0.02635 → 0.02639, the
    /// synthetic bodies 0.02027 → 0.0203 (README, "Doubt from 0.27").
    pub doubt: f64,
    /// `both-ways`: a forward map (fitted, ZoomOut, repaired) whose [`map_score`](crate::map_score)
    /// is positive and below this, and not in doubt, is kept without the reverse direction, which
    /// then is not run (the forward direction runs first, alone, instead of side by side with the
    /// reverse one). 0: both directions on every pair, side by side. Default 0.2: on FAUST_r (300
    /// pairs both ways) 67 % of the forward maps score below it, and matching a pair takes 16 %
    /// less time for 0.0003 more mean error (0.0189 → 0.0192, the same 6 directed pairs above 0.06;
    /// README, "Trusted maps").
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
    /// `both-ways`: where the forward and reverse maps' better score is in doubt, the pair's
    /// two maps are chosen together. The reverse direction's nearest-neighbour ZoomOut (the
    /// third opinion) is also turned round by positions and ZoomOut run from it as one more
    /// candidate; then, if some candidate lies in another basin than the kept map (its images
    /// on average more than 0.05 √area away) and scores within twice the lowest, each such
    /// candidate and the kept map is turned round into a map target → source, ZoomOut run
    /// there and its map score taken, and the candidate with the lowest product of its own
    /// score and that reverse score is kept if the product is under the second fit's margin
    /// times the kept map's. Default on (measured with `doubt` at 0.3): the synthetic bodies (40 pairs both ways) 0.0268 →
    /// 0.0203 and 2.4 % → 1.2 % nearer the mirror (s02_p01 → s04_p02, turned wholly round,
    /// 0.556 → 0.036), TOSCA_r_iso 0.0265 → 0.0264, FAUST_r (300 pairs both ways) 0.01771 →
    /// 0.01769, TOSCA_r_noniso unchanged; 0.03 s more per pair on FAUST_r's first 8, 0.2–0.3 s
    /// on TOSCA_r_iso's first 10 (README, "Both maps of a pair at once").
    pub joint_choice: bool,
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
    /// `bcicp`: a map in doubt whose `both-ways` map scores below this is refined from a third
    /// start too, `both-ways`' own two maps (this direction's and the reverse one's), and the
    /// lowest score of the three BCICP maps is kept. BCICP keeps the basin it starts in, and
    /// below this the basin of `both-ways` is most often right; no TOSCA_r_noniso map (gorillas
    /// and people, where it is often wrong) scores below 1.1. 0: never (the two starts alone).
    /// Default 1.1: FAUST_r (300 pairs both ways) 0.0195 → 0.0185 and 3 → 1 directed pairs above
    /// 0.06, TOSCA_r_iso 0.0261, the synthetic bodies 0.0182 either way, TOSCA_r_noniso
    /// unchanged (README, "BCICP from `both-ways`' maps").
    pub bcicp_polish_below: f64,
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
            doubt: 0.27,
            trust: 0.2,
            second_fit: SecondFit::default(),
            nearest_opinion: true,
            discrete_opinion: true,
            joint_choice: true,
            samples: Some(2000),
            coarse: Some(Coarse::default()),
            bcicp: BcicpOptions::default(),
            bcicp_polish_below: 1.1,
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
        if self.bcicp_polish_below.is_nan() || self.bcicp_polish_below < 0.0 {
            return Err(MatchError::Invalid(format!(
                "the BCICP polish threshold is {}: give a map score >= 0 (0: never)",
                self.bcicp_polish_below
            )));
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
