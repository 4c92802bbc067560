//! Spectral manifold wavelets on a truncated eigenbasis (spec §5): kernels, scales, and the
//! forward and inverse transform of any signal; α = 0 bases give the SGWT, ALBO bases the ASMWT.
//! Knows spectra (eigenvalues, A-orthonormal eigenvectors, masses); knows nothing of meshes.
//!
//! ```
//! use asmw_wavelet::{Asmwt, MexicanHat, ScaleSet, Spectrum};
//! // A toy spectrum: 3 vertices of unit mass, eigenvectors the identity.
//! let spectrum = Spectrum::new(vec![0.0, 1.0, 2.0], faer::Mat::identity(3, 3), vec![1.0; 3]).unwrap();
//! let t = Asmwt::new(&spectrum, MexicanHat, &ScaleSet::default()).unwrap();
//! let c = t.forward(&[1.0, 2.0, 3.0]).unwrap();
//! let back = t.inverse(&c).unwrap();
//! assert!(back.iter().zip([1.0, 2.0, 3.0]).all(|(a, b)| (a - b).abs() < 1e-12));
//! ```

pub mod error;
pub mod kernel;
pub mod scales;
pub mod spectrum;
pub mod transform;

pub use error::WaveletError;
pub use kernel::{MexicanHat, WaveletKernel};
pub use scales::{LambdaMax, ScaleSet, Scales};
pub use spectrum::Spectrum;
pub use transform::{Asmwt, Coefficients, DeltaNormalisation};
