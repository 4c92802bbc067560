//! BCICP's pointwise refinement of a pair of maps (`refine_pMap`): coverage repairs until the
//! coverage stops rising, smoothing, and the outlier repair, in rounds.

use super::coverage::{
    accept_proposals, spread_crowds, take_from_inverse, take_inverse_from_neighbour,
    take_nearest_movable,
};
use super::graph::{coverage, Graph};
use super::outliers::fix_outliers;
use super::smooth::smooth;
use crate::error::MatchError;

/// A coverage loop stops when a pass raises the coverage by less than this relative amount.
const COVERAGE_TOLERANCE: f64 = 1e-4;

/// Passes of a coverage loop, at most.
const MAX_PASSES: usize = 100;

/// Refines `t12` (shape 1 → 2) and `t21` (2 → 1) together, in `rounds` rounds.
pub(crate) fn refine_maps(
    t12: &mut [usize],
    t21: &mut [usize],
    g1: &Graph,
    g2: &Graph,
    rounds: usize,
) -> Result<(), MatchError> {
    let (n1, n2) = (g1.len(), g2.len());
    spread_crowds(t12, g1, g2)?;
    spread_crowds(t21, g2, g1)?;
    take_from_inverse(t21, n1, t12);
    take_from_inverse(t12, n2, t21);
    take_inverse_from_neighbour(t12, g2, t21)?;
    take_inverse_from_neighbour(t21, g1, t12)?;
    smooth(t12, g1, g2);
    smooth(t21, g2, g1);
    for _ in 0..rounds {
        // The authors' order: the first repair on t21 first, the second on t12 first.
        until_covered(t12, t21, g1, g2, take_nearest_movable, true)?;
        smooth(t12, g1, g2);
        smooth(t21, g2, g1);
        until_covered(t12, t21, g1, g2, accept_proposals, false)?;
        smooth(t12, g1, g2);
        smooth(t21, g2, g1);
        if coverage(t21, n1) > 0.5 && coverage(t12, n2) > 0.5 {
            fix_outliers(t21, g2, g1)?;
            fix_outliers(t12, g1, g2)?;
        }
    }
    Ok(())
}

/// A coverage repair of a map (domain graph, range size, the map the other way).
type Repair = fn(&mut [usize], &Graph, usize, &[usize]) -> Result<(), MatchError>;

/// Passes of `repair` on both maps (on `t21` first if `t21_first`), each followed by
/// [`take_from_inverse`] on both, while a pass raises `t12`'s coverage by more than
/// [`COVERAGE_TOLERANCE`] (relative; at least once, at most [`MAX_PASSES`] times, a cap the
/// authors' loop does not have: each pass must raise the coverage, so theirs ends too, but
/// after up to one pass per vertex).
fn until_covered(
    t12: &mut [usize],
    t21: &mut [usize],
    g1: &Graph,
    g2: &Graph,
    repair: Repair,
    t21_first: bool,
) -> Result<(), MatchError> {
    let (n1, n2) = (g1.len(), g2.len());
    let mut last = COVERAGE_TOLERANCE;
    for _ in 0..MAX_PASSES {
        let now = coverage(t12, n2);
        if (now - last) / last <= COVERAGE_TOLERANCE {
            return Ok(());
        }
        last = now;
        if t21_first {
            repair(t21, g2, n1, t12)?;
            repair(t12, g1, n2, t21)?;
        } else {
            repair(t12, g1, n2, t21)?;
            repair(t21, g2, n1, t12)?;
        }
        take_from_inverse(t21, n1, t12);
        take_from_inverse(t12, n2, t21);
    }
    Ok(())
}
