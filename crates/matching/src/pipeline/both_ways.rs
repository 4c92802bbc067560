//! `both-ways`: `oriented` in each direction, then the opinions asked of a map in doubt.

use crate::error::MatchError;
use crate::fit::FitOptions;
use crate::fmap::FunctionalMap;
use crate::score::map_score;
use crate::zoomout::Refined;

use super::prepared::{Direction, Prepared};
use super::repairs::{
    repaired, RepairStages, NEAREST_REPAIR, REVERSED_REPAIR, REVERSE_REPAIR, SECOND_FIT_REPAIR,
};
use super::stopwatch::Stopwatch;
use super::Candidate;
use crate::flips::Repaired;

/// A map source → target, its functional map and its [`map_score`].
type Scored = (Vec<usize>, FunctionalMap, f64);

/// One more opinion of `both-ways`: `opinion` (a map, its functional map, its score) joins the
/// candidates (its functional map joins `fmaps`, in the same order), and becomes the kept map
/// (first) if it scores under `margin` times the best so far.
pub(super) fn offer(
    candidates: &mut Vec<Candidate>,
    fmaps: &mut Vec<FunctionalMap>,
    name: &'static str,
    opinion: Scored,
    margin: f64,
) {
    let (map, fmap, score) = opinion;
    let best = candidates[0].score;
    candidates.push(Candidate { name, score, map });
    fmaps.push(fmap);
    if score < margin * best {
        let last = candidates.len() - 1;
        candidates.swap(0, last);
        fmaps.swap(0, last);
    }
}

impl Prepared<'_, '_> {
    /// The reverse direction from its functional map `c` (source functions to the target):
    /// ZoomOut (timed as `zoomout`), its repairs (as `stages`), and reversed into a map source
    /// → target with its functional map (untimed: the caller's next lap).
    pub(super) fn reverse_map(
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
    pub(super) fn second_opinion(
        &mut self,
        best: f64,
        watch: &mut Stopwatch,
    ) -> Result<Option<Scored>, MatchError> {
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
    pub(super) fn asks(&self, on: bool, best: f64) -> bool {
        let opts = self.opts;
        on && best > opts.doubt && best < opts.second_fit.below
    }

    /// A map source → target with its functional map and its [`map_score`] at ZoomOut's
    /// k_final, the score timed as `stage`.
    pub(super) fn scored(
        &self,
        (map, fmap): (Vec<usize>, FunctionalMap),
        stage: &'static str,
        watch: &mut Stopwatch,
    ) -> Result<Scored, MatchError> {
        let score = map_score(self.source, self.target, &map, self.opts.zoomout.k_final)?;
        watch.lap(stage);
        Ok((map, fmap, score))
    }

    /// The third opinion's ZoomOut in direction `d` from the descriptors' nearest neighbours
    /// (timed as its direction's "nearest-neighbour zoomout"), if the best map so far, scored
    /// `best`, asks for it.
    fn asked_nearest_zoomout(
        &mut self,
        d: Direction,
        best: f64,
        watch: &mut Stopwatch,
    ) -> Result<Option<Refined>, MatchError> {
        if !self.asks(self.opts.nearest_opinion, best) {
            return Ok(None);
        }
        let r = self.nearest_zoomout(d, watch)?;
        watch.lap(match d {
            Direction::Forward => "nearest-neighbour zoomout",
            Direction::Reverse => "reverse nearest-neighbour zoomout",
        });
        Ok(Some(r))
    }

    /// [`PipelineOptions::nearest_opinion`]'s map source → target, its functional map and its
    /// score, if the best map so far, scored `best`, asks for it (in doubt, below the second
    /// fit's upper bound): ZoomOut from the descriptors' nearest-neighbour map, with no fit, and
    /// its repairs.
    pub(super) fn nearest_opinion(
        &mut self,
        best: f64,
        watch: &mut Stopwatch,
    ) -> Result<Option<Scored>, MatchError> {
        let Some(r) = self.asked_nearest_zoomout(Direction::Forward, best, watch)? else {
            return Ok(None);
        };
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
    pub(super) fn reverse_nearest_opinion(
        &mut self,
        best: f64,
        watch: &mut Stopwatch,
    ) -> Result<Option<(Scored, Vec<usize>)>, MatchError> {
        let Some(r) = self.asked_nearest_zoomout(Direction::Reverse, best, watch)? else {
            return Ok(None);
        };
        let map = self.reversed(&r.fmap)?;
        let scored = self.scored(map, "reverse nearest-neighbour reversal", watch)?;
        Ok(Some((scored, r.map)))
    }

    /// [`PipelineOptions::discrete_opinion`]'s map source → target, its functional map and its
    /// score, if the best map after the third opinion, scored `best`, still asks for it (in
    /// doubt, below the second fit's upper bound): the discrete optimisation from the fitted
    /// functional map's pointwise map (both directions at once, ASMWD in every pointwise step),
    /// scored, not repaired: on the 63 FAUST_r maps (of 600) that ask, repairing it changed no
    /// map's error, for 0.14–0.18 s more each.
    pub(super) fn discrete_opinion(
        &mut self,
        best: f64,
        watch: &mut Stopwatch,
    ) -> Result<Option<Scored>, MatchError> {
        if !self.asks(self.opts.discrete_opinion, best) {
            return Ok(None);
        }
        let map = self.discrete(watch)?;
        self.scored(map, "discrete map score", watch).map(Some)
    }

    /// `both-ways` (see [`Refinement::BothWays`]): the kept map, its functional map, and its
    /// candidates (one for a trusted forward map; otherwise two, one more for the second
    /// opinion, two more for the third, one per direction, and with the joint choice one more,
    /// the reverse one turned round by positions, and one more for the fourth; the kept one
    /// first, after the joint choice where it is asked).
    pub(super) fn both_ways(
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
        let mut fmaps = vec![forward.fmap, reverse.fmap];
        if candidates[0].score > candidates[1].score {
            candidates.swap(0, 1);
            fmaps.swap(0, 1);
        }
        let in_doubt = self.asks(true, candidates[0].score);
        let margin = self.opts.second_fit.margin;
        if let Some(o) = self.second_opinion(candidates[0].score, watch)? {
            offer(&mut candidates, &mut fmaps, "reverse-second-fit", o, margin);
        }
        if let Some(o) = self.nearest_opinion(candidates[0].score, watch)? {
            offer(&mut candidates, &mut fmaps, "nearest-zoomout", o, margin);
        }
        if let Some((o, reverse)) = self.reverse_nearest_opinion(candidates[0].score, watch)? {
            offer(
                &mut candidates,
                &mut fmaps,
                "reverse-nearest-zoomout",
                o,
                margin,
            );
            if self.opts.joint_choice {
                let o = self.forward_from_reverse(&reverse)?;
                watch.lap("reverse nearest-neighbour inversion");
                offer(
                    &mut candidates,
                    &mut fmaps,
                    "inverted-reverse-nearest",
                    o,
                    margin,
                );
            }
        }
        if let Some(o) = self.discrete_opinion(candidates[0].score, watch)? {
            offer(&mut candidates, &mut fmaps, "discrete", o, margin);
        }
        if self.opts.joint_choice && in_doubt {
            self.joint_choice(&mut candidates, &mut fmaps, margin, watch)?;
        }
        let fmap = fmaps.swap_remove(0);
        Ok((candidates[0].map.clone(), fmap, candidates))
    }
}
