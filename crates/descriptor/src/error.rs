//! Errors of the descriptor crate.

/// Why a descriptor could not be computed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DescriptorError {
    /// An option is out of range.
    #[error("invalid descriptor option: {0}")]
    Config(String),
    /// The operator could not be built.
    #[error(transparent)]
    Operator(#[from] asmw_operator::OperatorError),
    /// An eigenproblem failed (numerical failure).
    #[error("eigensolver: {0}")]
    Eigs(#[from] asmw_eigs::EigsError),
    /// The wavelet transform refused its input.
    #[error(transparent)]
    Wavelet(#[from] asmw_wavelet::WaveletError),
    /// The memory plan does not fit the limit.
    #[error("{0}")]
    Memory(String),
    /// A [`crate::Cancel`] flag was raised before the computation finished.
    #[error("cancelled")]
    Cancelled,
}
