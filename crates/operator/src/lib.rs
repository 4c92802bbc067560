//! Anisotropic Laplace–Beltrami operator (ALBO): the lumped mass matrix `A` and the stiffness
//! `B_αθ` of a triangle mesh (spec §3), as faer sparse matrices. Knows meshes and curvature
//! frames; knows nothing of eigensolvers, spectra or descriptors.
//!
//! ```
//! use asmw_mesh::{primitives, CurvatureFrames, CurvatureOptions, VertexAreas};
//! use asmw_operator::{Albo, AlboAssembler, MassMatrix};
//!
//! let mesh = primitives::torus(2.0, 0.6, 48, 24)?;
//! let frames = CurvatureFrames::compute(&mesh, &CurvatureOptions::default());
//! let mass = MassMatrix::new(&mesh, VertexAreas::MixedVoronoi);
//! let assembler = AlboAssembler::new(&mesh, &frames)?;
//! // One pattern per mesh; values refilled for each (α, θ).
//! let mut b = assembler.stiffness(&Albo::new(10.0, 0.0)?);
//! assembler.refill(&Albo::new(10.0, std::f64::consts::FRAC_PI_4)?, &mut b)?;
//! assert_eq!(b.as_faer().nrows(), mass.len());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod albo;
pub mod error;
pub mod mass;
pub mod pattern;
pub mod stiffness;

pub use albo::{Albo, AlboAssembler, DEFAULT_MIN_ANGLE_SINE};
pub use error::OperatorError;
pub use mass::MassMatrix;
pub use pattern::StiffnessPattern;
pub use stiffness::Stiffness;
