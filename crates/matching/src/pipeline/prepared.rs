//! What every refinement of one pair shares ([`Prepared`]: the bases, the samples, the fitted
//! functional maps and the symmetries, each made once), and the single refinements.

use crate::basis::Basis;
use crate::discrete::optimise;
use crate::error::MatchError;
use crate::fit::{fit_functional_map, FitOptions, FitShape};
use crate::flips::Repaired;
use crate::fmap::{check_map, FunctionalMap};
use crate::nearest::nearest_neighbours;
use crate::sample::farthest_points;
use crate::zoomout::{zoomout, zoomout_from_pointwise, Refined, Subsample, ZoomOutOptions};

use super::repairs::{repaired, FORWARD_REPAIR};
use super::stopwatch::Stopwatch;
use super::{basis, own_sample_count, MapShape, PipelineOptions, Refinement};

/// What every refinement of one pair shares: the bases, the samples and (computed once, when
/// first needed) the fitted functional map.
#[derive(Clone)]
pub(super) struct Prepared<'s, 'a> {
    pub(super) source: &'s MapShape<'a>,
    pub(super) target: &'s MapShape<'a>,
    pub(super) opts: &'s PipelineOptions,
    pub(super) bs: Basis<'a>,
    pub(super) bt: Basis<'a>,
    /// (source samples, target samples).
    pub(super) samples: Option<(Vec<usize>, Vec<usize>)>,
    pub(super) fitted: Option<FunctionalMap>,
    /// The functional map fitted the other way (source functions to the target).
    pub(super) reverse: Option<FunctionalMap>,
    /// The symmetry of the shape a map in each direction lands on (Forward: the target's),
    /// once a repair has made it.
    pub(super) symmetries: [Option<Vec<usize>>; 2],
}

/// Which way a functional map runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Direction {
    /// Target functions to the source: the pointwise map source → target.
    Forward,
    /// Source functions to the target: the pointwise map target → source.
    Reverse,
}

impl Direction {
    pub(super) fn index(self) -> usize {
        match self {
            Direction::Forward => 0,
            Direction::Reverse => 1,
        }
    }
}

impl<'s, 'a> Prepared<'s, 'a> {
    pub(super) fn new(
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
    pub(super) fn sides(
        &self,
        d: Direction,
    ) -> ((&MapShape<'a>, Basis<'a>), (&MapShape<'a>, Basis<'a>)) {
        let (s, t) = ((self.source, self.bs), (self.target, self.bt));
        match d {
            Direction::Forward => (t, s),
            Direction::Reverse => (s, t),
        }
    }

    /// The samples of the shape a map in direction `d` lands on (Forward: the target, Reverse:
    /// the source), where a map of it onto itself (or its mirror image) would be subsampled:
    /// when it has more vertices than the samples asked for.
    pub(super) fn own_samples(&self, d: Direction) -> Option<&[usize]> {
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
    pub(super) fn subsample(&self, d: Direction) -> Option<Subsample<'_>> {
        self.samples.as_ref().map(|(s, t)| match d {
            Direction::Forward => Subsample { from: t, to: s },
            Direction::Reverse => Subsample { from: s, to: t },
        })
    }

    /// ZoomOut in direction `d` (Forward: source → target) from the descriptors'
    /// nearest-neighbour map (`zoomout`, and both halves of `both-ways`' third opinion), the
    /// nearest neighbours timed as their own stage.
    pub(super) fn nearest_zoomout(
        &self,
        d: Direction,
        watch: &mut Stopwatch,
    ) -> Result<Refined, MatchError> {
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
    pub(super) fn fitted(
        &mut self,
        d: Direction,
        watch: &mut Stopwatch,
    ) -> Result<FunctionalMap, MatchError> {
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
    pub(super) fn fit_with(
        &self,
        d: Direction,
        fit: &FitOptions,
    ) -> Result<FunctionalMap, MatchError> {
        let ((from, bf), (to, bt)) = self.sides(d);
        let shape = |s: &MapShape<'a>, basis| FitShape {
            basis,
            descriptors: s.descriptors,
            mesh: Some(s.mesh),
        };
        fit_functional_map(&shape(from, bf), &shape(to, bt), fit)
    }

    /// ZoomOut in direction `d` from `c` (its leading k_init block).
    pub(super) fn zoomout(&self, c: &FunctionalMap, d: Direction) -> Result<Refined, MatchError> {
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
    pub(super) fn oriented(&mut self, watch: &mut Stopwatch) -> Result<Repaired, MatchError> {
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
    pub(super) fn reversed(
        &self,
        reverse: &FunctionalMap,
    ) -> Result<(Vec<usize>, FunctionalMap), MatchError> {
        let recovery = self.opts.zoomout.recovery;
        let k = self.opts.zoomout.k_final;
        let map = reverse
            .reversed(&self.bs, &self.bt)
            .pointwise(&self.bt, &self.bs, recovery)?;
        let fmap = FunctionalMap::from_pointwise(&map, &self.bt, &self.bs, k, k)?;
        let map = fmap.pointwise(&self.bt, &self.bs, recovery)?;
        Ok((map, fmap))
    }

    /// The discrete optimisation on ZoomOut's schedule from the fitted functional map's
    /// pointwise map: the map source → target and its functional map.
    pub(super) fn discrete(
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
    pub(super) fn run(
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
