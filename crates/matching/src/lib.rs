//! Making maps between shapes: nearest neighbours in descriptor space, functional maps, ZoomOut,
//! the discrete optimisation and BCICP. Knows descriptor matrices, eigenbases and (for the
//! orientation term and BCICP's repairs) meshes; knows nothing of how descriptors or bases are
//! computed, nor of evaluation.

pub mod basis;
pub mod bcicp;
mod blocked;
pub mod coarse;
mod columns;
pub mod discrete;
pub mod error;
pub mod fit;
pub mod flips;
pub mod fmap;
pub mod nearest;
pub mod orientation;
pub mod pipeline;
pub mod sample;
pub mod score;
mod screened;
pub mod symmetry;
pub mod tears;
pub mod zoomout;

pub use basis::Basis;
pub use bcicp::{bcicp, BcicpOptions, BcicpShape};
pub use coarse::Coarse;
pub use discrete::{discrete_optimisation, DiscreteOptions, DiscreteResult};
pub use error::MatchError;
pub use fit::{fit_functional_map, FitOptions, FitProblem, FitShape};
pub use flips::{flipped_share, repair_flips, FlipOptions, Repaired};
pub use fmap::{FunctionalMap, Recovery};
pub use nearest::{mutual_nearest, nearest_and_true_ranks, nearest_neighbours, top_r, true_ranks};
pub use orientation::{
    orientation_operator, orientation_operators, orientation_operators_of_coefficients,
};
pub use pipeline::{
    dense_map, shape_symmetry, Candidate, DenseMap, MapShape, PipelineOptions, Refinement,
    SecondFit,
};
pub use sample::farthest_points;
pub use score::{map_score, maps_apart, stretch, ORIENTATION_PENALTY};
pub use symmetry::symmetry_map;
pub use tears::{repair_tears, TearOptions};
pub use zoomout::{zoomout, zoomout_from_pointwise, Refined, Subsample, ZoomOutOptions};
