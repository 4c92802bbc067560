//! `MemoryPlan`: what a descriptor call will hold, estimated before any eigensolve from the
//! vertex count, the operators and the factor's length, and how many operators may then be
//! solved at once within a limit.

use crate::error::DescriptorError;

/// The bytes a call holds: `fixed` for the whole call plus `per_solve` for each operator being
/// solved at the same time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MemoryPlan {
    /// Vertices.
    pub vertices: usize,
    /// Held for the whole call: the process itself (code, stacks, arenas), the assembled
    /// operators, the spectra kept for descriptors that read several at once, the columns of
    /// every descriptor, DEP's distances.
    pub fixed: usize,
    /// Held by one eigensolve (see `asmw_eigs::EigsConfig::memory_estimate`) and the spectrum
    /// it returns.
    pub per_solve: usize,
    /// Operators to solve.
    pub operators: usize,
}

/// Bytes for messages: GiB from 1 GiB up, MiB below.
pub fn human(b: usize) -> String {
    let gib = b as f64 / (1u64 << 30) as f64;
    if gib >= 1.0 {
        format!("{gib:.2} GiB")
    } else {
        format!("{:.1} MiB", b as f64 / (1u64 << 20) as f64)
    }
}

impl MemoryPlan {
    /// The peak with `concurrent` solves at once.
    pub fn peak(&self, concurrent: usize) -> usize {
        self.fixed
            .saturating_add(self.per_solve.saturating_mul(concurrent.max(1)))
    }

    /// How many of `threads` solves fit in `limit` at once (all of them without a limit);
    /// refuses, naming what one solve needs, when not even one fits.
    pub fn concurrency(
        &self,
        threads: usize,
        limit: Option<usize>,
    ) -> Result<usize, DescriptorError> {
        let wanted = threads.max(1).min(self.operators.max(1));
        let Some(limit) = limit else {
            return Ok(wanted);
        };
        if self.peak(1) > limit {
            return Err(DescriptorError::Memory(format!(
                "describing {} vertices needs about {} ({} for one eigensolve, {} for the \
                 operators and the descriptor columns), above the memory limit of {}: raise \
                 the limit (--memory-limit) or simplify the mesh",
                self.vertices,
                human(self.peak(1)),
                human(self.per_solve),
                human(self.fixed),
                human(limit)
            )));
        }
        let room = (limit - self.fixed) / self.per_solve.max(1);
        Ok(room.clamp(1, wanted))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn concurrency_follows_the_limit() {
        let plan = MemoryPlan {
            vertices: 1000,
            fixed: 100,
            per_solve: 1000,
            operators: 8,
        };
        assert_eq!(plan.concurrency(2, None).unwrap(), 2);
        assert_eq!(plan.concurrency(4, Some(2100)).unwrap(), 2);
        assert_eq!(plan.concurrency(4, Some(1100)).unwrap(), 1);
        assert_eq!(plan.concurrency(16, None).unwrap(), 8);
        let e = plan.concurrency(2, Some(1099)).unwrap_err().to_string();
        assert!(
            e.contains("1000 vertices") && e.contains("memory limit"),
            "{e}"
        );
    }
}
