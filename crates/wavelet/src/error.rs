//! Errors of the wavelet crate.

/// What is wrong with a spectrum, a scale choice or a signal.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum WaveletError {
    /// Sizes disagree.
    #[error("dimension mismatch: {0}")]
    Dimension(String),
    /// A value that must be finite (and positive where stated) is not.
    #[error("invalid value: {0}")]
    Invalid(String),
}
