//! `bcicp`: BCICP from two or three starts, the lowest map score kept.

use rayon::prelude::*;

use crate::bcicp::BcicpShape;
use crate::error::MatchError;
use crate::fmap::FunctionalMap;
use crate::score::map_score;

use super::stopwatch::Stopwatch;
use super::{
    basis, dense_map, Candidate, DenseMap, MapShape, PipelineOptions, Refinement,
    BCICP_MAX_VERTICES,
};

/// `bcicp`: [`crate::bcicp::bcicp`] from two starts, the fitted functional map's map and the
/// descriptors' nearest neighbours (each made both ways), and where `both-ways`' map scores
/// below [`PipelineOptions::bcicp_polish_below`] from `both-ways`' two maps as well; the
/// lowest map score kept.
pub(super) fn bcicp_map(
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
    let with = |refinement: Refinement| PipelineOptions {
        refinement,
        ..*opts
    };
    let kept = dense_map(source, target, &with(Refinement::BothWays))?;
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
        let o = with(r);
        Ok((
            dense_map(source, target, &o)?.map,
            dense_map(target, source, &o)?.map,
        ))
    };
    let (f12, f21) = each_way(Refinement::Fmap)?;
    let (n12, n21) = each_way(Refinement::None)?;
    // Below `bcicp_polish_below`, `both-ways`' maps (this one and the reverse direction's) are
    // a third start: the basin is most often right there, and BCICP then polishes it.
    let polish = if kept_score < opts.bcicp_polish_below {
        Some(dense_map(target, source, &with(Refinement::BothWays))?.map)
    } else {
        None
    };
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
    let mut starts = vec![
        ("bcicp-from-fmap", f12, f21),
        ("bcicp-from-nearest", n12, n21),
    ];
    if let Some(reverse) = polish {
        starts.push(("bcicp-from-both-ways", kept.map, reverse));
    }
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
