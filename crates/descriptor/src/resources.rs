//! `Resources`: what a call may use and how it reports, apart from what it computes — a
//! [`Cancel`] flag, a memory limit the plan must fit, and a progress callback.

use std::sync::Arc;

use crate::cancel::Cancel;

/// Operators solved so far, of the total (called after each eigensolve, from the solving thread).
pub type ProgressFn = dyn Fn(usize, usize) + Send + Sync;

/// The resources of one [`describe_all_with`](crate::describe_all_with) call.
#[derive(Clone, Default)]
pub struct Resources {
    /// Raised, the call stops with [`DescriptorError::Cancelled`](crate::DescriptorError).
    pub cancel: Cancel,
    /// Bytes the call may allocate (its plan: see [`MemoryPlan`](crate::MemoryPlan)); `None`:
    /// no limit. Fewer operators are solved at once when the threads would not fit, and a mesh
    /// whose single solve does not fit is refused before any eigensolve.
    pub memory_limit: Option<usize>,
    /// Called after each operator is solved with (solved, total).
    pub progress: Option<Arc<ProgressFn>>,
}

impl std::fmt::Debug for Resources {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Resources")
            .field("cancel", &self.cancel)
            .field("memory_limit", &self.memory_limit)
            .field("progress", &self.progress.as_ref().map(|_| "Fn"))
            .finish()
    }
}
