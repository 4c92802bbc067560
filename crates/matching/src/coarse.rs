//! Coarse-to-fine matching of large meshes: each large shape is decimated
//! ([`asmw_mesh::TriMesh::decimate`], a subset of its vertices), its basis and descriptors
//! restricted to the kept vertices with the masses of their regions, the whole pipeline run on
//! the coarse shapes, and the kept functional map (coefficients of the same basis functions)
//! read off once at full resolution. Every repair, score and symmetry then costs what it costs
//! on the coarse shapes; only the last read-off sees every vertex.

use asmw_mesh::Decimated;
use faer::Mat;

use crate::basis::Basis;
use crate::error::MatchError;
use crate::fmap::gather_rows;
use crate::pipeline::{basis, MapShape};

/// When and how far shapes are decimated before matching ([`crate::PipelineOptions::coarse`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Coarse {
    /// A shape with more vertices than this is matched on a decimated copy (default 10 000:
    /// every shape of FAUST_r, TOSCA_r and the synthetic bodies is matched as it is).
    pub above: usize,
    /// The decimated copy's vertex count (default 5000, the size of FAUST_r's shapes).
    pub vertices: usize,
}

impl Default for Coarse {
    fn default() -> Self {
        Coarse {
            above: 10_000,
            vertices: 5_000,
        }
    }
}

impl Coarse {
    /// Coarse matching to `vertices` above `above`, or none when `vertices` is 0 (the CLI's and
    /// the Python package's "0: every shape at full resolution").
    pub fn sized(vertices: usize, above: usize) -> Option<Self> {
        (vertices > 0).then_some(Coarse { above, vertices })
    }

    /// Whether a shape of `n` vertices is decimated.
    pub fn applies(&self, n: usize) -> bool {
        n > self.above
    }

    /// Checks the sizes: at least 100 coarse vertices (a basis of ZoomOut's size needs them),
    /// and no more than `above`.
    pub fn check(&self) -> Result<(), MatchError> {
        if self.vertices < 100 || self.vertices > self.above {
            return Err(MatchError::Invalid(format!(
                "coarse matching decimates shapes above {} vertices to {}: need 100 <= vertices <= the threshold",
                self.above, self.vertices
            )));
        }
        Ok(())
    }
}

/// A shape's coarse copy: the decimated mesh, and its basis and descriptors restricted to the
/// kept vertices, each kept vertex weighted by the summed mass of its region.
pub(crate) struct CoarseShape {
    pub(crate) decimated: Decimated,
    values: Vec<f64>,
    vectors: Mat<f64>,
    mass: Vec<f64>,
    descriptors: Mat<f64>,
    symmetry: Option<Vec<usize>>,
}

impl CoarseShape {
    /// Decimates `shape` to about `vertices` vertices.
    pub(crate) fn new(
        shape: &MapShape<'_>,
        vertices: usize,
        side: &str,
    ) -> Result<Self, MatchError> {
        let b = basis(shape, side)?;
        let decimated = shape.mesh.decimate(vertices).map_err(|e| {
            MatchError::Invalid(format!(
                "decimating the {side} shape for coarse matching: {e}"
            ))
        })?;
        Ok(Self::restricted(shape, &b, decimated))
    }

    fn restricted(shape: &MapShape<'_>, b: &Basis<'_>, decimated: Decimated) -> Self {
        let kept = &decimated.kept;
        let mut mass = vec![0.0; kept.len()];
        for (&c, &m) in decimated.cluster.iter().zip(b.mass()) {
            mass[c as usize] += m;
        }
        let rows: Vec<usize> = kept.iter().map(|&v| v as usize).collect();
        let vectors = gather_rows(b.vectors(), &rows, b.len());
        let d = shape.descriptors;
        let descriptors = gather_rows(d, &rows, d.ncols());
        // A given symmetry, read through the regions: a kept vertex goes where its mirror
        // vertex's region is.
        let symmetry = shape.symmetry.map(|s| {
            kept.iter()
                .map(|&v| decimated.cluster[s[v as usize]] as usize)
                .collect()
        });
        CoarseShape {
            values: b.values().to_vec(),
            vectors,
            mass,
            descriptors,
            symmetry,
            decimated,
        }
    }

    /// The coarse shape as the pipeline takes it (with the fine shape's mirror permutation:
    /// the descriptor columns are the same).
    pub(crate) fn shape<'a>(&'a self, fine: &MapShape<'a>) -> Result<MapShape<'a>, MatchError> {
        Ok(MapShape {
            mesh: &self.decimated.mesh,
            basis: Some(Basis::new(&self.values, self.vectors.as_ref(), &self.mass)?),
            descriptors: self.descriptors.as_ref(),
            mirror: fine.mirror,
            symmetry: self.symmetry.as_deref(),
        })
    }
}

/// A map between the coarse shapes (coarse source vertex → coarse target vertex) made a map
/// between the fine ones through the regions: every fine source vertex goes where its region's
/// kept vertex goes, to that target vertex itself. `None` stands for a shape not decimated.
pub(crate) fn lifted(
    map: &[usize],
    source: Option<&Decimated>,
    target: Option<&Decimated>,
    source_vertices: usize,
) -> Vec<usize> {
    (0..source_vertices)
        .map(|v| {
            let c = source.map_or(v, |d| d.cluster[v] as usize);
            let t = map[c];
            target.map_or(t, |d| d.kept[t] as usize)
        })
        .collect()
}
