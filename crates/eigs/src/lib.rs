//! Sparse symmetric eigensolvers: the k smallest (or nearest σ) eigenpairs of `B x = λ M x` by
//! shift-invert block thick-restart Lanczos on a faer sparse Cholesky. Knows nothing of meshes.
//!
//! - [`solve`] / [`EigenSolver`]: the generalized symmetric-definite problem with `M` identity,
//!   diagonal or sparse SPD ([`Mass`]); values ascending, vectors M-orthonormal, per-pair
//!   residuals, iteration counts; a deterministic seeded start. [`EigsConfig::accurate`]
//!   brings the residuals to the rounding floor (as scipy's `eigsh`); [`RefineSolves`] controls
//!   the iterative refinement of the solves.
//! - [`SymbolicShiftInvert`]: the symbolic factorisation, reusable across every matrix of one
//!   pattern (all θ of a mesh); [`EigenSolver`] reuses it automatically.
//! - [`solve_operator`]: the largest-magnitude pairs of any symmetric [`LinearOperator`].
//! - [`Threads`]: parallelism per solve (`Sequential` when running one solve per thread).

// Index loops over matrix rows and columns read as the formulas do.
#![allow(clippy::needless_range_loop)]

mod dense;
pub mod error;
pub mod factor;
mod gram_schmidt;
mod lanczos;
mod nearest;
pub mod operator;
mod polish;
mod random;
mod refine;
mod repair;
mod solver;

pub use dense::dense_generalized;
pub use error::EigsError;
pub use factor::{shifted, FactorLayout, ShiftInvert, SymbolicShiftInvert};
pub use operator::{LinearOperator, Mass};
pub use solver::{
    solve, solve_operator, EigenPairs, EigenSolver, EigsConfig, RefineSolves, Target, Threads,
};
