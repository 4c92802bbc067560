//! Coarse-to-fine matching of large meshes: the pipeline on decimated copies, read off at
//! full resolution.

use crate::coarse::{lifted, Coarse, CoarseShape};
use crate::error::MatchError;

use super::stopwatch::Stopwatch;
use super::{basis, dense_map, Candidate, DenseMap, MapShape, PipelineOptions, Refinement};

/// [`dense_map`] of the shapes `coarse` decimates on their coarse copies ([`crate::coarse`]),
/// its functional map read off at full resolution; the candidates' maps lifted through the
/// regions ([`lifted`]).
pub(super) fn coarse_to_fine(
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
