//! Matching and its evaluation: nearest neighbours in descriptor space, geodesic distances by
//! the heat method, the metrics of spec §7, and the BCICP dataset layout. Knows meshes and
//! descriptor matrices; knows nothing of how descriptors are computed.

pub mod dataset;
pub mod error;
pub mod geodesic;
pub mod metrics;
pub mod nearest;
pub mod perturb;
pub mod synthetic;

pub use dataset::{Collection, Pair};
pub use error::MatchError;
pub use geodesic::HeatGeodesics;
pub use metrics::{evaluate, Evaluation, PairErrors};
pub use nearest::{mutual_nearest, nearest_and_true_ranks, nearest_neighbours, top_r, true_ranks};
pub use synthetic::{SyntheticCollection, SyntheticOptions};
