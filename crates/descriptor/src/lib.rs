//! Point descriptors of a mesh (spec §6): the anisotropic spectral manifold wavelet descriptor
//! ASMWD and the baselines HKS, WKS, SGWS, AHKS, WFT, AWFT and DEP, computed on shared eigenbases
//! with one column normalisation. Knows meshes, operators, spectra and wavelets; nothing of
//! matching.
//!
//! WFT, AWFT and DEP follow `baselines-spec.md` (reconstructed from their authors' code); their
//! 48-dimensional recipes are ours, as the seed paper does not publish its own: WFT 8 functions ×
//! 6 windows, AWFT 2 windows × 4 angles × 2 α × 3 functions, DEP 48 thresholds.
//!
//! ```no_run
//! use asmw_descriptor::{describe, DescriptorConfig, DescriptorKind};
//! let mesh = asmw_mesh::primitives::torus(2.0, 0.7, 60, 30)?;
//! let d = describe(&mesh, &DescriptorConfig::new(DescriptorKind::Asmwd))?;
//! assert_eq!((d.values.nrows(), d.values.ncols()), (mesh.vertex_count(), 48));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod angles;
pub mod basis;
pub mod cancel;
pub mod config;
pub mod dep;
pub mod describe;
pub mod error;
pub mod functions;
pub mod heat;
pub mod memory;
pub mod mirror;
pub mod normalise;
pub mod resources;
pub mod wft;

pub use angles::{AngleRange, AngleSet};
pub use basis::{albo_spectra, lbo_basis};
pub use cancel::Cancel;
pub use config::{DescriptorConfig, DescriptorKind};
pub use dep::{DepOptions, DepProcess};
pub use describe::{describe, describe_all, describe_all_with, Descriptor, Timings};
pub use error::DescriptorError;
pub use functions::InputFunction;
pub use memory::MemoryPlan;
pub use mirror::mirror_columns;
pub use normalise::ColumnNormalisation;
pub use resources::{ProgressFn, Resources};
pub use wft::{AwftOptions, EigenvalueScaling, WftOptions};
