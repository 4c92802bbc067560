//! The flip and tear repairs as the pipelines call them: one map in one direction, the
//! symmetry made once per direction, every step timed under the caller's stage names.

use std::time::{Duration, Instant};

use crate::error::MatchError;
use crate::flips::{repair_flips, Repaired};
use crate::fmap::FunctionalMap;
use crate::symmetry::symmetry_map;
use crate::tears::repair_tears;

use super::prepared::{Direction, Prepared};
use super::stopwatch::Stopwatch;

/// Stage names of one repair: the symmetry (when made), the flip repair (the rest of it) and
/// the tear repair.
pub(super) type RepairStages = [&'static str; 3];

pub(super) const FORWARD_REPAIR: RepairStages = ["target symmetry", "flip repair", "tear repair"];
pub(super) const REVERSE_REPAIR: RepairStages = [
    "source symmetry",
    "reverse flip repair",
    "reverse tear repair",
];
pub(super) const REVERSED_REPAIR: RepairStages = [
    "target symmetry",
    "reversed-map flip repair",
    "reversed-map tear repair",
];
pub(super) const NEAREST_REPAIR: RepairStages = [
    "target symmetry",
    "nearest-neighbour flip repair",
    "nearest-neighbour tear repair",
];
pub(super) const SECOND_FIT_REPAIR: RepairStages = [
    "source symmetry",
    "second-fit flip repair",
    "second-fit tear repair",
];

/// [`repair_flips`] of a map in direction `d` (Forward: source → target) with its target's
/// [`symmetry_map`], made only if the map has something to repair and then kept for the pair's
/// later repairs in that direction, then [`repair_tears`] (unless its rounds are 0), timed as
/// `stages`.
pub(super) fn repaired(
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
