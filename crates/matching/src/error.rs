//! Errors of the matching crate.

/// What went wrong in making a map.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MatchError {
    /// Sizes disagree.
    #[error("dimension mismatch: {0}")]
    Dimension(String),
    /// An option or input value is outside what the method accepts.
    #[error("invalid input: {0}")]
    Invalid(String),
    /// A linear system that should be positive definite was not (the fit's normal equations).
    #[error("numerical failure: {0}")]
    Numerical(String),
}
