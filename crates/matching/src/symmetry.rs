//! A shape's intrinsic symmetry from its mirror image. The mirror image
//! (`asmw_mesh::TriMesh::mirror_image`: x → −x, every face's winding reversed) has the shape's
//! metric, so its eigenbasis and its farthest-point samples, and descriptors that are the
//! shape's own with their columns permuted (`MapShape::mirror`); the map of the shape onto its
//! mirror image is then its intrinsic symmetry: each vertex to the vertex at its mirror
//! position. Only the permuted descriptors need making; the mesh itself is never built.

use faer::{Mat, MatRef};

use crate::error::MatchError;
use crate::nearest::nearest_neighbours;
use crate::pipeline::MapShape;
use crate::zoomout::{zoomout_from_pointwise, Subsample, ZoomOutOptions};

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

/// For every vertex of `shape`, the vertex at its mirror position: ZoomOut (`zoomout`, its
/// intermediate iterations on `samples` of the shape if given) from the descriptors' nearest
/// neighbours on the shape's mirror image (same basis, mirrored descriptors), what
/// `Refinement::ZoomOut` makes of the shape and its mirror image. The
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
    zoomout: &ZoomOutOptions,
    samples: Option<&[usize]>,
) -> Result<Vec<usize>, MatchError> {
    let mirror = shape.mirror.ok_or_else(|| {
        MatchError::Invalid(
            "the target descriptors have no mirror permutation (needed for its symmetry)".into(),
        )
    })?;
    let basis = crate::pipeline::basis(shape, "the")?;
    let descriptors = mirrored_descriptors(shape.descriptors, mirror)?;
    let start = nearest_neighbours(shape.descriptors, descriptors.as_ref())?;
    // The shape and its mirror image share their basis and their samples.
    let subsample = samples.map(|s| Subsample { from: s, to: s });
    Ok(zoomout_from_pointwise(&start, &basis, &basis, zoomout, subsample)?.map)
}
