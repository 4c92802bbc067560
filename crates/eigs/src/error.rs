//! Errors of the eigensolvers.

use crate::EigenPairs;

/// Why an eigenproblem could not be solved.
#[derive(Debug, Clone, thiserror::Error)]
#[non_exhaustive]
pub enum EigsError {
    /// Matrix sizes disagree.
    #[error("dimension mismatch: {0}")]
    Dimension(String),
    /// More eigenpairs asked for than the problem has.
    #[error("asked for {requested} eigenpairs of a problem of dimension {dim}")]
    TooMany {
        /// k.
        requested: usize,
        /// n.
        dim: usize,
    },
    /// A NaN or infinite entry.
    #[error("{matrix} has a non-finite entry {value} at ({row}, {col})")]
    NonFinite {
        /// `"B"`, `"M"` or `"the warm start"` ([`crate::EigenSolver::solve_from`]).
        matrix: &'static str,
        /// Row.
        row: usize,
        /// Column.
        col: usize,
        /// The value.
        value: f64,
    },
    /// The mass matrix is not positive (definite).
    #[error("the mass matrix is not positive definite: {0}")]
    MassNotPositive(String),
    /// `B − σM` could not be factored.
    #[error("cannot factor B - sigma*M with sigma = {sigma}: {reason}")]
    Factorization {
        /// The shift.
        sigma: f64,
        /// Why.
        reason: String,
    },
    /// An invalid option.
    #[error("invalid option: {0}")]
    InvalidOption(String),
    /// The iteration limit was reached first; `partial` holds the pairs that did converge.
    #[error("{converged} of {requested} eigenpairs converged after {restarts} restarts")]
    NotConverged {
        /// Pairs asked for.
        requested: usize,
        /// Pairs converged.
        converged: usize,
        /// Restarts made.
        restarts: usize,
        /// The converged pairs (ascending).
        partial: Box<EigenPairs>,
    },
}
