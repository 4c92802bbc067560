//! The eigenbases behind the descriptors: ALBO spectra of a mesh for chosen (α, θ), sharing one
//! set of curvature frames, one operator pattern and one symbolic factorisation.

use asmw_eigs::{EigenSolver, Mass, SymbolicShiftInvert};
use asmw_mesh::{CurvatureFrames, TriMesh};
use asmw_operator::{Albo, AlboAssembler, MassMatrix};
use asmw_wavelet::Spectrum;

use crate::config::DescriptorConfig;
use crate::error::DescriptorError;

/// The `cfg.k` smallest eigenpairs of `B_αθ φ = λ A φ` for each `(α, θ)`, with the mass rule,
/// curvature options and tolerance of `cfg` (what a descriptor of that configuration uses).
///
/// ```
/// use asmw_descriptor::{albo_spectra, DescriptorConfig, DescriptorKind};
/// let mesh = asmw_mesh::primitives::icosphere(2, 1.0)?;
/// let cfg = DescriptorConfig { k: 10, ..DescriptorConfig::new(DescriptorKind::Asmwd) };
/// let s = albo_spectra(&mesh, &[(0.0, 0.0), (10.0, 0.5)], &cfg)?;
/// assert_eq!(s.len(), 2);
/// assert!(s[0].values()[0].abs() < 1e-8); // the constant
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn albo_spectra(
    mesh: &TriMesh,
    operators: &[(f64, f64)],
    cfg: &DescriptorConfig,
) -> Result<Vec<Spectrum>, DescriptorError> {
    if cfg.k == 0 || cfg.k > mesh.vertex_count() {
        return Err(DescriptorError::Config(format!(
            "k = {} eigenpairs requested of a mesh with {} vertices",
            cfg.k,
            mesh.vertex_count()
        )));
    }
    let frames = CurvatureFrames::compute(mesh, &cfg.curvature);
    let mass = MassMatrix::new(mesh, cfg.vertex_areas);
    let assembler = AlboAssembler::new(mesh, &frames)?;
    let mut out = Vec::with_capacity(operators.len());
    let mut symbolic: Option<SymbolicShiftInvert> = None;
    for &(alpha, theta) in operators {
        let b = assembler.stiffness(&Albo::new(alpha, theta)?);
        let sym = match &symbolic {
            Some(s) => s.clone(),
            None => {
                let s = SymbolicShiftInvert::for_eigensolver(b.as_faer().symbolic())?;
                symbolic = Some(s.clone());
                s
            }
        };
        let pairs = EigenSolver::with_symbolic(cfg.eigs_config(), sym)
            .solve(b.as_faer(), Mass::Diagonal(mass.diagonal()))?;
        out.push(Spectrum::from_pairs(pairs, mass.diagonal().to_vec())?);
    }
    Ok(out)
}

/// The isotropic Laplace–Beltrami eigenbasis (α = 0): `k` pairs with `cfg`'s mass rule and
/// tolerance — the basis functional maps between shapes are written in.
///
/// ```
/// use asmw_descriptor::{lbo_basis, DescriptorConfig, DescriptorKind};
/// let mesh = asmw_mesh::primitives::icosphere(2, 1.0)?;
/// let s = lbo_basis(&mesh, 12, &DescriptorConfig::new(DescriptorKind::Asmwd))?;
/// assert_eq!(s.len(), 12);
/// assert!((s.values()[1] - 2.0).abs() < 0.05); // the unit sphere's l = 1: λ = l(l + 1)
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn lbo_basis(
    mesh: &TriMesh,
    k: usize,
    cfg: &DescriptorConfig,
) -> Result<Spectrum, DescriptorError> {
    let cfg = DescriptorConfig {
        k,
        vertex_areas: cfg.vertex_areas,
        tol: cfg.tol,
        ..DescriptorConfig::new(crate::DescriptorKind::Hks)
    };
    albo_spectra(mesh, &[(0.0, 0.0)], &cfg)?
        .pop()
        .ok_or_else(|| DescriptorError::Config("no eigenbasis".into()))
}
