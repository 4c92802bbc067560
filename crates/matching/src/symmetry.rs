//! A shape's mirror image and its intrinsic symmetry. The mirror image (x → −x, every face's
//! winding reversed) has the shape's metric, so its eigenbasis, and descriptors that are the
//! shape's own with their columns permuted (`MapShape::mirror`); the map of the shape onto its
//! mirror image is then its intrinsic symmetry: each vertex to the vertex at its mirror position.

use asmw_mesh::TriMesh;
use faer::{Mat, MatRef};

use crate::error::MatchError;
use crate::pipeline::{dense_map, MapShape, PipelineOptions, Refinement};

/// The mirror image of `mesh` ([`TriMesh::mirror_image`]), as a matching error.
pub fn mirror_image(mesh: &TriMesh) -> Result<TriMesh, MatchError> {
    mesh.mirror_image()
        .map_err(|e| MatchError::Invalid(format!("mirror image: {e}")))
}

/// The descriptors of the mirror image: column `c` is column `mirror[c]` of `descriptors`.
pub fn mirrored_descriptors(
    descriptors: MatRef<'_, f64>,
    mirror: &[usize],
) -> Result<Mat<f64>, MatchError> {
    check_mirror(mirror, descriptors.ncols())?;
    Ok(Mat::from_fn(
        descriptors.nrows(),
        descriptors.ncols(),
        |i, c| descriptors[(i, mirror[c])],
    ))
}

/// A mirror permutation must be a permutation of the columns.
pub(crate) fn check_mirror(mirror: &[usize], columns: usize) -> Result<(), MatchError> {
    if mirror.len() != columns {
        return Err(MatchError::Dimension(format!(
            "a mirror permutation of {} columns for descriptors of {columns}",
            mirror.len()
        )));
    }
    let mut seen = vec![false; columns];
    for (c, &m) in mirror.iter().enumerate() {
        if m >= columns || std::mem::replace(&mut seen[m], true) {
            return Err(MatchError::Invalid(format!(
                "the mirror permutation is not a permutation (column {c} → {m})"
            )));
        }
    }
    Ok(())
}

/// For every vertex of `shape`, the vertex at its mirror position: ZoomOut from the descriptors'
/// nearest neighbours on the shape's mirror image (same basis, mirrored descriptors). The
/// identity maps the shape onto its mirror image too, but reverses orientation; the anisotropic
/// descriptors single out the symmetry (an isotropic descriptor, whose permutation is the
/// identity, cannot: its map is about the identity). Measured on the 45 FAUST_r shapes of the
/// 82 pairs `fmap-zoomout` fails, against the dataset's symmetric landmarks (mean Euclidean error /
/// √area): this map 0.066 (15 shapes above 0.05), `fmap-zoomout` 0.081 (13), `best` 0.081
/// (13), `discrete` 0.087 (16), ZoomOut from the diagonal map of the descriptors' signs 0.15.
/// The flip repair on those pairs (one way) gives 0.083 with this map, 0.095 with
/// `fmap-zoomout`'s, 0.085 with `best`'s, and 0.074 with the dataset's own symmetry.
pub fn symmetry_map(
    shape: &MapShape<'_>,
    opts: &PipelineOptions,
) -> Result<Vec<usize>, MatchError> {
    let mirror = shape.mirror.ok_or_else(|| {
        MatchError::Invalid(
            "the target descriptors have no mirror permutation (needed for its symmetry)".into(),
        )
    })?;
    let mesh = mirror_image(shape.mesh)?;
    let descriptors = mirrored_descriptors(shape.descriptors, mirror)?;
    let image = MapShape {
        mesh: &mesh,
        basis: shape.basis,
        descriptors: descriptors.as_ref(),
        mirror: Some(mirror),
    };
    let opts = PipelineOptions {
        refinement: Refinement::ZoomOut,
        ..*opts
    };
    Ok(dense_map(shape, &image, &opts)?.map)
}
