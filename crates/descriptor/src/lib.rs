//! Point descriptors of a mesh (spec §6): the anisotropic spectral manifold wavelet descriptor
//! ASMWD and the baselines HKS, WKS, SGWS and AHKS, computed on the same eigenbases with one
//! column normalisation. Knows meshes, operators, spectra and wavelets; nothing of matching.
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
pub mod config;
pub mod describe;
pub mod error;
pub mod heat;
pub mod normalise;

pub use angles::{AngleRange, AngleSet};
pub use basis::{albo_spectra, lbo_basis};
pub use config::{DescriptorConfig, DescriptorKind};
pub use describe::{describe, describe_all, Descriptor, Timings};
pub use error::DescriptorError;
pub use normalise::ColumnNormalisation;
