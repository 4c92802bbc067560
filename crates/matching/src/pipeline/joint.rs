//! `both-ways`' joint choice: a map in doubt is chosen with the map it implies the other way,
//! so that a pair's two maps answer the same question.

use crate::bcicp::kdtree::KdTree;
use crate::error::MatchError;
use crate::fmap::FunctionalMap;
use crate::score::{map_score, maps_apart};
use crate::zoomout::zoomout_from_pointwise;

use super::prepared::{Direction, Prepared};
use super::stopwatch::Stopwatch;
use super::Candidate;

/// A map `a → b` turned round by positions on `b`: for every vertex of `b`, the vertex of `a`
/// whose image lies nearest to it (Euclidean, exact, ties to the lower vertex of `a`; BCICP's
/// 3-D k-d tree). Every vertex of `b` gets one, covered or not, so the result is a whole map
/// `b → a` wherever `a`'s images reach (an empty `map` is refused).
pub(super) fn inverted(map: &[usize], onto: &[[f64; 3]]) -> Result<Vec<usize>, MatchError> {
    let images: Vec<[f64; 3]> = map.iter().map(|&t| onto[t]).collect();
    let tree = KdTree::new(&images, (0..images.len()).collect());
    onto.iter()
        .map(|&p| {
            tree.nearest(p).map(|(v, _)| v).ok_or_else(|| {
                MatchError::Dimension("turning round a map of 0 source vertices".into())
            })
        })
        .collect()
}

impl Prepared<'_, '_> {
    /// ZoomOut in direction `d` from a pointwise map in that direction, on the pipeline's
    /// schedule (in steps of 10 instead of 5 the reverse scores lose s02_p01 → s04_p02 of the
    /// synthetic collection), and its [`map_score`] there: the map, its functional map and the
    /// score.
    fn zoomed(
        &self,
        d: Direction,
        map: &[usize],
    ) -> Result<(Vec<usize>, FunctionalMap, f64), MatchError> {
        let ((_, from), (_, to)) = self.sides(d);
        let r = zoomout_from_pointwise(map, &from, &to, &self.opts.zoomout, self.subsample(d))?;
        let k = self.opts.zoomout.k_final;
        let score = match d {
            Direction::Forward => map_score(self.source, self.target, &r.map, k)?,
            Direction::Reverse => map_score(self.target, self.source, &r.map, k)?,
        };
        Ok((r.map, r.fmap, score))
    }

    /// A reverse map (target → source) made a map source → target by [`inverted`] and a
    /// forward ZoomOut from it, scored.
    pub(super) fn forward_from_reverse(
        &self,
        reverse: &[usize],
    ) -> Result<(Vec<usize>, FunctionalMap, f64), MatchError> {
        let inv = inverted(reverse, self.source.mesh.positions())?;
        self.zoomed(Direction::Forward, &inv)
    }

    /// The score of the map that candidate `map` (source → target) implies the other way:
    /// turned round ([`inverted`]), ZoomOut target → source, scored there.
    fn reverse_score(&self, map: &[usize]) -> Result<f64, MatchError> {
        let inv = inverted(map, self.target.mesh.positions())?;
        Ok(self.zoomed(Direction::Reverse, &inv)?.2)
    }

    /// Keeps, instead of the kept candidate (the first), the candidate whose own score times its
    /// reverse map's score is lowest, if that product is under `margin` times the kept one's;
    /// `fmaps` (one per candidate, in order) follows it to the front. Only candidates in
    /// another basin than the kept one ([`maps_apart`] above [`SAME_BASIN`]) whose own score is
    /// within [`WITHIN`] times the lowest are turned round; where there is none, nothing is.
    pub(super) fn joint_choice(
        &self,
        candidates: &mut [Candidate],
        fmaps: &mut [FunctionalMap],
        margin: f64,
        watch: &mut Stopwatch,
    ) -> Result<(), MatchError> {
        let lowest = candidates
            .iter()
            .map(|c| c.score)
            .filter(|s| s.is_finite())
            .fold(f64::INFINITY, f64::min);
        let kept_map = &candidates[0].map;
        let others: Vec<usize> = (1..candidates.len())
            .filter(|&i| {
                let c = &candidates[i];
                // A NaN score fails the comparison: never turned round.
                c.score <= WITHIN * lowest
                    && maps_apart(self.target.mesh, &c.map, kept_map) > SAME_BASIN
            })
            .collect();
        if others.is_empty() {
            watch.lap("joint choice");
            return Ok(());
        }
        let kept = candidates[0].score * self.reverse_score(kept_map)?;
        let mut best = (kept, 0);
        for i in others {
            let c = &candidates[i];
            let product = c.score * self.reverse_score(&c.map)?;
            if product < best.0 {
                best = (product, i);
            }
        }
        watch.lap("joint choice");
        if best.1 > 0 && best.0 < margin * kept {
            candidates.swap(0, best.1);
            fmaps.swap(0, best.1);
        }
        Ok(())
    }
}

/// Candidates whose own score is above this many times the lowest are not turned round.
const WITHIN: f64 = 2.0;

/// Two maps [`maps_apart`] by at most this are in the same basin, and the joint choice does not
/// weigh one against the other: the synthetic s02_p01 → s04_p02's turned candidates lie
/// 0.30–0.32 from its right one, while the candidates of one basin lie 0.008–0.045 from each
/// other (that pair's, FAUST_r tr_reg_032 → tr_reg_006's, three more synthetic pairs'). Where
/// such near candidates were weighed, the choice between them was noise (s03_p02 → s02_p02
/// 0.040 → 0.060, s04_p02 → s02_p02 0.030 → 0.038, tr_reg_032 → tr_reg_006 0.139 → 0.326).
const SAME_BASIN: f64 = 0.05;

#[cfg(test)]
mod tests {
    use super::inverted;

    /// Points on a twisted line, all distinct.
    fn points(n: usize) -> Vec<[f64; 3]> {
        (0..n)
            .map(|i| {
                let t = i as f64;
                [t, (0.7 * t).sin(), 0.1 * t * t]
            })
            .collect()
    }

    #[test]
    fn a_permutation_is_turned_round_into_its_inverse() {
        let n = 97;
        let onto = points(n);
        // v ↦ 31 v + 5 (mod 97), a bijection.
        let map: Vec<usize> = (0..n).map(|v| (31 * v + 5) % n).collect();
        let inv = inverted(&map, &onto).unwrap();
        for v in 0..n {
            assert_eq!(inv[map[v]], v);
        }
    }

    #[test]
    fn a_vertex_no_image_reaches_gets_the_nearest_image() {
        let onto = points(10);
        // Every source vertex lands on an even vertex: the odd ones get a neighbour's preimage.
        let map: Vec<usize> = (0..5).map(|v| 2 * v).collect();
        let inv = inverted(&map, &onto).unwrap();
        assert_eq!(inv.len(), 10);
        let d = |a: [f64; 3], b: [f64; 3]| (0..3).map(|c| (a[c] - b[c]).powi(2)).sum::<f64>();
        for (t, &v) in inv.iter().enumerate() {
            let best = (0..5)
                .map(|u| d(onto[map[u]], onto[t]))
                .fold(f64::INFINITY, f64::min);
            assert_eq!(d(onto[map[v]], onto[t]), best);
        }
        assert_eq!(inv[4], 2);
    }
}
