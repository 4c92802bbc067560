//! Errors of the operator crate.

/// What is wrong with the operator's inputs.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum OperatorError {
    /// α must be finite and ≥ 0.
    #[error("anisotropy alpha must be finite and >= 0, got {0}")]
    InvalidAlpha(f64),
    /// θ must be finite.
    #[error("angle theta must be finite, got {0}")]
    InvalidTheta(f64),
    /// The frames were computed for another mesh.
    #[error("{frames} curvature frames for a mesh of {faces} faces")]
    FramesMismatch {
        /// Number of frames given.
        frames: usize,
        /// Number of faces of the mesh.
        faces: usize,
    },
    /// A stiffness matrix built for another mesh was passed to `refill`.
    #[error("the stiffness matrix was assembled for another mesh pattern")]
    PatternMismatch,
}
