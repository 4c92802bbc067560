//! Freed memory kept for reuse. glibc's malloc returns every block above its mmap threshold to
//! the kernel when it is freed (and trims the heap's top above its trim threshold), so each
//! eigensolve's Krylov basis, each ZoomOut step's matrices, is faulted in again as fresh zeroed
//! pages. Raising both thresholds keeps such blocks in the heap for the next allocation.
//! Shared by the `asmw` binary and `xtask` (which includes this file by path).

/// Blocks up to this size come from the heap and are reused when freed: the ceiling glibc's
/// own adaptive threshold stops at on 64-bit targets (a 5K-vertex eigensolve's Krylov basis
/// is about 20 MB; larger blocks are few and long-lived).
const MMAP_THRESHOLD: i32 = 32 << 20;
/// Free memory at the heap's top kept before it is returned to the kernel.
const TRIM_THRESHOLD: i32 = 1 << 30;

/// Sets glibc's thresholds: call first in `main`, before any thread starts. Returns whether
/// they were applied (`false` on other C libraries, where nothing is done). On a 5K-vertex
/// `asmw describe` it takes the page faults from 36.9–37.6K to 15.8K (the peak resident memory
/// grows by 4 %, 65 → 68 MB; README, "Freed memory kept for reuse").
pub fn retain_freed_memory() -> bool {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        // SAFETY: mallopt only sets the allocator's parameters (under the main arena's lock;
        // it returns 0, changing nothing, for a value it refuses). `main` calls it before any
        // other thread exists.
        unsafe {
            libc::mallopt(libc::M_MMAP_THRESHOLD, MMAP_THRESHOLD) == 1
                && libc::mallopt(libc::M_TRIM_THRESHOLD, TRIM_THRESHOLD) == 1
        }
    }
    #[cfg(not(all(target_os = "linux", target_env = "gnu")))]
    {
        false
    }
}

#[cfg(test)]
mod tests {
    #[test]
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    fn glibc_accepts_both_thresholds() {
        assert!(super::retain_freed_memory());
    }
}
