//! Errors of the picture crate.

use std::path::PathBuf;

/// What went wrong drawing or saving a picture.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum VizError {
    /// The file cannot be written.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        message: String,
    },
    /// PNG encoding failed.
    #[error("PNG encoding: {0}")]
    Png(String),
    /// The request makes no picture (zero size, no data, mismatched lengths).
    #[error("{0}")]
    Invalid(String),
}
