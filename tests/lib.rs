//! Cross-crate integration tests live in `tests/*.rs` beside this file.

use std::path::PathBuf;

/// `../shared/datasets` beside the repository (or `ASMW_DATASETS`), if it exists: tests that
/// read real data skip with a message where it does not.
pub fn datasets_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("ASMW_DATASETS")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/datasets"));
    dir.is_dir().then_some(dir)
}
