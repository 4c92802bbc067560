//! Errors of the evaluation crate.

use std::path::PathBuf;

/// What went wrong in geodesics, metrics, dataset reading or making a collection.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum EvalError {
    /// Sizes disagree.
    #[error("dimension mismatch: {0}")]
    Dimension(String),
    /// A dataset file is missing or malformed.
    #[error("{path}: {message}")]
    Dataset {
        /// The file.
        path: PathBuf,
        /// What is wrong (with the line where known).
        message: String,
    },
    /// The heat-method factorisations failed.
    #[error("geodesics: {0}")]
    Geodesic(String),
}
