//! ZoomOut (Melzi et al. 2019; spec §2): grow a functional map a few basis functions at a time,
//! alternating the pointwise map it encodes with the functional map that pointwise map induces.

use faer::Mat;

use crate::basis::Basis;
use crate::error::MatchError;
use crate::fmap::{gather_rows, recover_rows, FunctionalMap, Recovery, RowFit};

/// ZoomOut's schedule: from `k_init` basis functions on each side to `k_final` in steps of
/// `step` (pyFM's notebook: 20 → 100 by 5; the authors: 4–20 → 100–200 by 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZoomOutOptions {
    /// Size of the first functional map (a pointwise start is converted at this size).
    pub k_init: usize,
    /// Basis functions added per iteration.
    pub step: usize,
    /// Size of the last functional map, from which the final pointwise map is read.
    pub k_final: usize,
    /// How each pointwise map is read off the functional map.
    pub recovery: Recovery,
}

impl Default for ZoomOutOptions {
    fn default() -> Self {
        ZoomOutOptions {
            k_init: 20,
            step: 5,
            k_final: 100,
            recovery: Recovery::Direct,
        }
    }
}

impl ZoomOutOptions {
    /// Checks the schedule alone: 0 < k_init ≤ k_final and step > 0.
    pub fn check_schedule(&self) -> Result<(), MatchError> {
        if self.step == 0 || self.k_init == 0 || self.k_init > self.k_final {
            return Err(MatchError::Invalid(format!(
                "ZoomOut schedule k_init = {}, step = {}, k_final = {}: need 0 < k_init <= k_final and step > 0",
                self.k_init, self.step, self.k_final
            )));
        }
        Ok(())
    }

    /// Checks the schedule against the bases.
    pub(crate) fn check(&self, from: &Basis<'_>, to: &Basis<'_>) -> Result<(), MatchError> {
        self.check_schedule()?;
        from.require(self.k_final, "ZoomOut's k_final (source side)")?;
        to.require(self.k_final, "ZoomOut's k_final (target side)")
    }

    /// The sizes after each iteration: k_init + step, …, k_final (the last step may be short).
    pub fn schedule(&self) -> Vec<usize> {
        let mut out = Vec::new();
        let mut k = self.k_init;
        while k < self.k_final {
            k = (k + self.step.max(1)).min(self.k_final);
            out.push(k);
        }
        out
    }
}

/// Vertex subsets on which the intermediate iterations run (e.g. farthest points); the final
/// pointwise map is always computed on every vertex.
#[derive(Debug, Clone, Copy)]
pub struct Subsample<'a> {
    /// Samples of the `from` shape.
    pub from: &'a [usize],
    /// Samples of the `to` shape.
    pub to: &'a [usize],
}

/// A refined map: the pointwise map `to → from` and the functional map it came from.
#[derive(Debug, Clone)]
pub struct Refined {
    /// For every vertex of `to`, a vertex of `from`.
    pub map: Vec<usize>,
    /// The last functional map (k_to × k_from).
    pub fmap: FunctionalMap,
    /// Nearest-neighbour queries made (iterations plus the final read-off).
    pub iterations: usize,
}

/// ZoomOut from a functional map (its leading block of size `k_init` is used when it is larger).
pub fn zoomout(
    initial: &FunctionalMap,
    from: &Basis<'_>,
    to: &Basis<'_>,
    opts: &ZoomOutOptions,
    subsample: Option<Subsample<'_>>,
) -> Result<Refined, MatchError> {
    opts.check(from, to)?;
    if initial.k_from() < opts.k_init || initial.k_to() < opts.k_init {
        return Err(MatchError::Invalid(format!(
            "ZoomOut's k_init = {} exceeds the {}x{} initial functional map",
            opts.k_init,
            initial.k_to(),
            initial.k_from()
        )));
    }
    let mut c = initial.truncated(opts.k_init, opts.k_init)?;
    let (from_rows, to_rows, to_mass) = match subsample {
        Some(s) => {
            if s.from.is_empty() || s.to.is_empty() {
                return Err(MatchError::Invalid("an empty subsample".into()));
            }
            for (idx, n, side) in [
                (s.from, from.vertex_count(), "source"),
                (s.to, to.vertex_count(), "target"),
            ] {
                if let Some(&v) = idx.iter().find(|&&v| v >= n) {
                    return Err(MatchError::Dimension(format!(
                        "{side} sample vertex {v} of a shape with {n} vertices"
                    )));
                }
            }
            (
                gather_rows(from.vectors(), s.from, opts.k_final),
                gather_rows(to.vectors(), s.to, opts.k_final),
                None,
            )
        }
        None => (
            from.leading(opts.k_final).to_owned(),
            to.leading(opts.k_final).to_owned(),
            Some(to.mass()),
        ),
    };
    let fitter = RowFit::new(to_rows.as_ref(), to_mass)?;
    let mut iterations = 0;
    for k in opts.schedule() {
        let map = recover_rows(
            c.matrix(),
            from_rows.as_ref().subcols(0, c.k_from()),
            to_rows.as_ref().subcols(0, c.k_to()),
            opts.recovery,
            from.area() / to.area(),
        )?;
        iterations += 1;
        let gathered: Mat<f64> = gather_rows(from_rows.as_ref(), &map, k);
        c = FunctionalMap::new(fitter.fit(k, gathered.as_ref())?)?;
    }
    let map = c.pointwise(from, to, opts.recovery)?;
    Ok(Refined {
        map,
        fmap: c,
        iterations: iterations + 1,
    })
}

/// ZoomOut from a pointwise map `to → from` (e.g. descriptor nearest neighbours), converted to a
/// `k_init × k_init` functional map first.
pub fn zoomout_from_pointwise(
    map: &[usize],
    from: &Basis<'_>,
    to: &Basis<'_>,
    opts: &ZoomOutOptions,
    subsample: Option<Subsample<'_>>,
) -> Result<Refined, MatchError> {
    opts.check(from, to)?;
    let c = FunctionalMap::from_pointwise(map, from, to, opts.k_init, opts.k_init)?;
    zoomout(&c, from, to, opts, subsample)
}
