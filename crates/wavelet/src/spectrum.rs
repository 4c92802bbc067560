//! `Spectrum`: eigenvalues, A-orthonormal eigenvectors and the vertex masses they live with.

use faer::Mat;

use crate::error::WaveletError;

/// A truncated eigenbasis `B Φ = A Φ Λ`, `Φᵀ A Φ = I`, with `A = diag(mass)`.
#[derive(Debug, Clone)]
pub struct Spectrum {
    values: Vec<f64>,
    vectors: Mat<f64>,
    mass: Vec<f64>,
}

impl Spectrum {
    /// Checks sizes and finiteness; values must be ascending and masses positive.
    pub fn new(values: Vec<f64>, vectors: Mat<f64>, mass: Vec<f64>) -> Result<Self, WaveletError> {
        if vectors.ncols() != values.len() || vectors.nrows() != mass.len() {
            return Err(WaveletError::Dimension(format!(
                "{} values, {}x{} vectors, {} masses",
                values.len(),
                vectors.nrows(),
                vectors.ncols(),
                mass.len()
            )));
        }
        if values.iter().any(|v| !v.is_finite()) || values.windows(2).any(|w| w[1] < w[0]) {
            return Err(WaveletError::Invalid(
                "eigenvalues must be finite and ascending".into(),
            ));
        }
        if let Some((i, m)) = mass
            .iter()
            .enumerate()
            .find(|(_, m)| !(m.is_finite() && **m > 0.0))
        {
            return Err(WaveletError::Invalid(format!(
                "mass {i} is {m}; masses must be positive"
            )));
        }
        Ok(Spectrum {
            values,
            vectors,
            mass,
        })
    }

    /// From an eigensolver result and the mass diagonal it was solved with.
    pub fn from_pairs(pairs: asmw_eigs::EigenPairs, mass: Vec<f64>) -> Result<Self, WaveletError> {
        Spectrum::new(pairs.values, pairs.vectors, mass)
    }

    /// Eigenvalues λ_k, ascending.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Eigenvectors Φ (n × K).
    pub fn vectors(&self) -> &Mat<f64> {
        &self.vectors
    }

    /// Vertex masses a_i.
    pub fn mass(&self) -> &[f64] {
        &self.mass
    }

    /// Number of vertices n.
    pub fn vertex_count(&self) -> usize {
        self.mass.len()
    }

    /// Number of eigenpairs K.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Whether there are no eigenpairs.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Spectral coefficients `f̂(k) = Σ_n a_n f(n) Φ_k(n)`.
    pub fn analyse(&self, f: &[f64]) -> Result<Vec<f64>, WaveletError> {
        if f.len() != self.vertex_count() {
            return Err(WaveletError::Dimension(format!(
                "signal of {} values on {} vertices",
                f.len(),
                self.vertex_count()
            )));
        }
        Ok((0..self.len())
            .map(|k| {
                let phi = self.vectors.col_as_slice(k);
                f.iter()
                    .zip(&self.mass)
                    .zip(phi)
                    .map(|((x, a), p)| x * a * p)
                    .sum()
            })
            .collect())
    }

    /// `Σ_k c_k Φ_k`.
    pub fn synthesise(&self, c: &[f64]) -> Vec<f64> {
        let n = self.vertex_count();
        let mut out = vec![0.0; n];
        for (k, &ck) in c.iter().enumerate().take(self.len()) {
            for (o, p) in out.iter_mut().zip(self.vectors.col_as_slice(k)) {
                *o += ck * p;
            }
        }
        out
    }
}
