//! `Cancel`: a flag another thread raises to stop a long computation at its next check (between
//! stages and before each eigensolve), so an interrupted caller gets its cores back.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use crate::error::DescriptorError;

/// A shared stop flag: clones see the same flag.
///
/// ```
/// let cancel = asmw_descriptor::Cancel::new();
/// let other = cancel.clone();
/// other.cancel();
/// assert!(cancel.is_cancelled());
/// ```
#[derive(Debug, Clone, Default)]
pub struct Cancel(Arc<AtomicBool>);

impl Cancel {
    /// A flag not yet raised.
    pub fn new() -> Self {
        Self::default()
    }

    /// Raises the flag: the computation stops at its next check with
    /// [`DescriptorError::Cancelled`].
    pub fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    /// Whether the flag is raised.
    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }

    /// `Err(Cancelled)` once the flag is raised.
    pub(crate) fn check(&self) -> Result<(), DescriptorError> {
        if self.is_cancelled() {
            Err(DescriptorError::Cancelled)
        } else {
            Ok(())
        }
    }
}
