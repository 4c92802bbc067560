//! The wall time of a pipeline's stages.

use std::time::{Duration, Instant};

/// Wall time per stage.
pub(super) struct Stopwatch {
    pub(super) stages: Vec<(&'static str, Duration)>,
    pub(super) clock: Instant,
}

impl Stopwatch {
    pub(super) fn new() -> Self {
        Stopwatch {
            stages: Vec::new(),
            clock: Instant::now(),
        }
    }

    pub(super) fn lap(&mut self, name: &'static str) {
        self.stages.push((name, self.clock.elapsed()));
        self.clock = Instant::now();
    }

    /// Appends stages timed elsewhere (an inner pipeline, a branch run beside this one) and
    /// restarts the clock, so the next lap counts only what follows them.
    pub(super) fn include(&mut self, stages: Vec<(&'static str, Duration)>) {
        self.stages.extend(stages);
        self.clock = Instant::now();
    }
}
