//! Measuring correspondences: heat-method geodesics, the metrics of spec §7, the BCICP dataset
//! layout, the embedded synthetic collection and perturbed copies. Knows meshes and maps given as
//! vertex indices; knows nothing of descriptors or of how maps are made.

pub mod dataset;
pub mod error;
pub mod geodesic;
pub mod metrics;
pub mod perturb;
pub mod synthetic;

pub use dataset::{Collection, Pair};
pub use error::EvalError;
pub use geodesic::HeatGeodesics;
pub use metrics::{evaluate, Evaluation, PairErrors};
pub use synthetic::{SyntheticCollection, SyntheticOptions};
