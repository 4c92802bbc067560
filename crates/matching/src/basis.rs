//! `Basis`: a borrowed truncated eigenbasis (values Λ, M-orthonormal vectors Φ, lumped masses M)
//! of one shape — what functional maps are written in.

use faer::MatRef;

use crate::error::MatchError;

/// A view of `B Φ = M Φ Λ`, `Φᵀ M Φ = I`, `M = diag(mass)`: n vertices, k eigenpairs, ascending.
#[derive(Debug, Clone, Copy)]
pub struct Basis<'a> {
    values: &'a [f64],
    vectors: MatRef<'a, f64>,
    mass: &'a [f64],
}

impl<'a> Basis<'a> {
    /// Checks sizes, finiteness, ascending values and positive masses (O(n k), no copy).
    pub fn new(
        values: &'a [f64],
        vectors: MatRef<'a, f64>,
        mass: &'a [f64],
    ) -> Result<Self, MatchError> {
        if vectors.ncols() != values.len() || vectors.nrows() != mass.len() {
            return Err(MatchError::Dimension(format!(
                "basis of {} values, {}x{} vectors, {} masses",
                values.len(),
                vectors.nrows(),
                vectors.ncols(),
                mass.len()
            )));
        }
        if values.is_empty() || mass.is_empty() {
            return Err(MatchError::Invalid("an empty basis".into()));
        }
        if values.iter().any(|v| !v.is_finite()) || values.windows(2).any(|w| w[1] < w[0]) {
            return Err(MatchError::Invalid(
                "basis eigenvalues must be finite and ascending".into(),
            ));
        }
        if let Some((i, m)) = mass
            .iter()
            .enumerate()
            .find(|(_, m)| !(m.is_finite() && **m > 0.0))
        {
            return Err(MatchError::Invalid(format!(
                "basis mass of vertex {i} is {m}; masses must be positive"
            )));
        }
        for c in 0..vectors.ncols() {
            if let Some(r) = (0..vectors.nrows()).find(|&r| !vectors[(r, c)].is_finite()) {
                return Err(MatchError::Invalid(format!(
                    "basis vector {c} is not finite at vertex {r}"
                )));
            }
        }
        Ok(Basis {
            values,
            vectors,
            mass,
        })
    }

    /// Eigenvalues, ascending.
    pub fn values(&self) -> &'a [f64] {
        self.values
    }

    /// Φ, n × k.
    pub fn vectors(&self) -> MatRef<'a, f64> {
        self.vectors
    }

    /// The first `k` eigenvectors, n × k.
    pub fn leading(&self, k: usize) -> MatRef<'a, f64> {
        self.vectors.subcols(0, k)
    }

    /// Vertex masses.
    pub fn mass(&self) -> &'a [f64] {
        self.mass
    }

    /// Number of vertices n.
    pub fn vertex_count(&self) -> usize {
        self.mass.len()
    }

    /// Number of eigenpairs k.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Never true for a constructed basis.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Total area Σ M.
    pub fn area(&self) -> f64 {
        self.mass.iter().sum()
    }

    /// An error unless the basis holds at least `k` eigenpairs.
    pub(crate) fn require(&self, k: usize, what: &str) -> Result<(), MatchError> {
        if k == 0 || k > self.len() {
            return Err(MatchError::Invalid(format!(
                "{what} needs {k} eigenpairs; the basis has {}",
                self.len()
            )));
        }
        Ok(())
    }
}
