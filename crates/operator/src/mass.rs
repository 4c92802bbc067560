//! `MassMatrix`: the diagonal lumped mass `A = diag(a_1, …, a_N)`.

use asmw_mesh::{TriMesh, VertexAreas};
use faer::sparse::SparseColMat;

/// Diagonal mass matrix: each vertex's share of the surface area.
///
/// ```
/// use asmw_mesh::{primitives, VertexAreas};
/// use asmw_operator::MassMatrix;
/// let sphere = primitives::icosphere(4, 1.0)?;
/// let a = MassMatrix::new(&sphere, VertexAreas::MixedVoronoi);
/// assert!((a.total() / (4.0 * std::f64::consts::PI) - 1.0).abs() < 0.01);
/// # Ok::<(), asmw_mesh::MeshError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct MassMatrix {
    diagonal: Vec<f64>,
    rule: VertexAreas,
}

impl MassMatrix {
    /// Lumped areas of `mesh` under `rule` (mixed Voronoi by default elsewhere in asmw).
    pub fn new(mesh: &TriMesh, rule: VertexAreas) -> Self {
        MassMatrix {
            diagonal: mesh.vertex_areas(rule),
            rule,
        }
    }

    /// The diagonal `a_i`.
    pub fn diagonal(&self) -> &[f64] {
        &self.diagonal
    }

    /// The rule the areas follow.
    pub fn rule(&self) -> VertexAreas {
        self.rule
    }

    /// Number of vertices.
    pub fn len(&self) -> usize {
        self.diagonal.len()
    }

    /// Whether there are no vertices.
    pub fn is_empty(&self) -> bool {
        self.diagonal.is_empty()
    }

    /// Sum of the diagonal: the total area.
    pub fn total(&self) -> f64 {
        self.diagonal.iter().sum()
    }

    /// As a faer sparse (diagonal) matrix.
    pub fn to_faer(&self) -> SparseColMat<usize, f64> {
        let n = self.diagonal.len();
        let triplets: Vec<faer::sparse::Triplet<usize, usize, f64>> = self
            .diagonal
            .iter()
            .enumerate()
            .map(|(i, &a)| faer::sparse::Triplet::new(i, i, a))
            .collect();
        // A diagonal with in-range, distinct indices cannot fail to build.
        SparseColMat::try_new_from_triplets(n, n, &triplets)
            .expect("diagonal triplets are valid by construction")
    }
}
