//! `best`: six candidates, the lowest map score kept.

use crate::error::MatchError;
use crate::fmap::FunctionalMap;
use crate::nearest::nearest_neighbours;
use crate::score::map_score;
use crate::zoomout::zoomout_from_pointwise;

use super::prepared::{Direction, Prepared};
use super::repairs::{repaired, FORWARD_REPAIR, REVERSE_REPAIR};
use super::stopwatch::Stopwatch;
use super::{Candidate, Refinement};

impl Prepared<'_, '_> {
    /// `best` (see [`Refinement::Best`]): the kept map, its functional map, and every candidate
    /// (the kept one first).
    pub(super) fn best(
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
}
