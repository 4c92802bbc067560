//! BCICP (Ren, Poulenard, Wonka, Ovsjanikov, "Continuous and orientation-preserving
//! correspondences via functional maps", SIGGRAPH Asia 2018): the two maps of a pair, one each
//! way, refined together. Each iteration fits both functional maps to the pointwise maps, makes
//! them orthogonal and each other's inverse, reads both maps off one joint embedding, then off
//! the embedding of the round trips (the bijective ICP step), with the pointwise repairs of
//! `refine` (coverage, smoothness, outliers) after each reading. Read from the authors' code
//! (llorz/SGA18_orientation_BCICP_code, `bcicp_refine.m`, `refine_pMap.m`), with one change:
//! distances between vertices of one shape are Euclidean where the authors read a full geodesic
//! matrix (which has n² entries). A Python transcription of the authors' code, fed the same
//! maps and bases, gives the same errors as this one step by step (README, "BCICP for shapes
//! that are not isometric").

mod coverage;
mod graph;
pub(crate) mod kdtree;
mod outliers;
mod refine;
mod smooth;

use asmw_mesh::TriMesh;
use faer::{Mat, MatRef};

use crate::basis::Basis;
use crate::error::MatchError;
use crate::fmap::{a_b, a_bt, check_map, gather_rows, RowFit};
use crate::nearest::nearest_neighbours;
use graph::Graph;

/// BCICP's options (the authors' defaults for TOSCA's non-isometric pairs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BcicpOptions {
    /// Eigenfunctions per shape (default 50).
    pub k: usize,
    /// Plain spectral smoothing steps before the first repair (default 5).
    pub smoothing: usize,
    /// Iterations (default 20, twice the authors' example's 10: on TOSCA_r_noniso, 40 pairs
    /// both ways from `Refinement::Bcicp`'s two starts, 0.1346 with 10 and 0.1256 with 20;
    /// README, "BCICP for shapes that are not isometric").
    pub iterations: usize,
    /// Rounds of each pointwise refinement (default 4).
    pub rounds: usize,
}

impl Default for BcicpOptions {
    fn default() -> Self {
        BcicpOptions {
            k: 50,
            smoothing: 5,
            iterations: 20,
            rounds: 4,
        }
    }
}

/// One side of a BCICP pair: the mesh (positions and edges, for the repairs) and its basis.
#[derive(Debug, Clone, Copy)]
pub struct BcicpShape<'a> {
    /// The mesh: positions and edges for the pointwise repairs.
    pub mesh: &'a TriMesh,
    /// Its isotropic eigenbasis, at least [`BcicpOptions::k`] eigenpairs.
    pub basis: Basis<'a>,
}

/// The nearest orthogonal matrix (`U Vᵀ` of the SVD `U S Vᵀ`).
fn orthogonal(m: MatRef<'_, f64>) -> Result<Mat<f64>, MatchError> {
    let svd = m
        .svd()
        .map_err(|e| MatchError::Numerical(format!("BCICP: SVD failed ({e:?})")))?;
    Ok(a_bt(svd.U(), svd.V()))
}

/// `[a, b]`, side by side.
fn joined(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Mat<f64> {
    let k = a.ncols();
    Mat::from_fn(a.nrows(), k + b.ncols(), |i, c| {
        if c < k {
            a[(i, c)]
        } else {
            b[(i, c - k)]
        }
    })
}

/// Refines `t12` (shape 1 → 2) and `t21` (2 → 1) together; returns the new `(t12, t21)`.
pub fn bcicp(
    s1: &BcicpShape<'_>,
    s2: &BcicpShape<'_>,
    t12: &[usize],
    t21: &[usize],
    options: &BcicpOptions,
) -> Result<(Vec<usize>, Vec<usize>), MatchError> {
    let (n1, n2) = (s1.mesh.vertex_count(), s2.mesh.vertex_count());
    if s1.basis.vertex_count() != n1 || s2.basis.vertex_count() != n2 {
        return Err(MatchError::Dimension(format!(
            "BCICP: bases of {} and {} vertices for meshes of {n1} and {n2}",
            s1.basis.vertex_count(),
            s2.basis.vertex_count()
        )));
    }
    let k = options.k;
    s1.basis.require(k, "BCICP")?;
    s2.basis.require(k, "BCICP")?;
    check_map(t12, n2, n1)?;
    check_map(t21, n1, n2)?;
    let (b1, b2) = (s1.basis.leading(k), s2.basis.leading(k));
    // `B \ X`, unweighted as the authors solve it, each Gram matrix factored once.
    let (f1, f2) = (RowFit::new(b1, None)?, RowFit::new(b2, None)?);
    let (g1, g2) = (Graph::new(s1.mesh), Graph::new(s2.mesh));
    let (mut t12, mut t21) = (t12.to_vec(), t21.to_vec());
    for _ in 0..options.smoothing {
        let c12 = f2.fit(k, gather_rows(b1, &t21, k).as_ref())?;
        let c21 = f1.fit(k, gather_rows(b2, &t12, k).as_ref())?;
        t12 = nearest_neighbours(b1, a_bt(b2, c21.as_ref()).as_ref())?;
        t21 = nearest_neighbours(b2, a_bt(b1, c12.as_ref()).as_ref())?;
    }
    refine::refine_maps(&mut t12, &mut t21, &g1, &g2, options.rounds)?;
    for _ in 0..options.iterations {
        let c12 = f2.fit(k, gather_rows(b1, &t21, k).as_ref())?;
        let c21 = f1.fit(k, gather_rows(b2, &t12, k).as_ref())?;
        let c12 = a_b(
            c12.as_ref(),
            orthogonal(a_b(c21.as_ref(), c12.as_ref()).as_ref())?.as_ref(),
        );
        let c21 = a_b(
            c21.as_ref(),
            orthogonal(a_b(c12.as_ref(), c21.as_ref()).as_ref())?.as_ref(),
        );
        let y1 = joined(a_bt(b1, c12.as_ref()).as_ref(), b1);
        let y2 = joined(b2, a_bt(b2, c21.as_ref()).as_ref());
        t12 = nearest_neighbours(y1.as_ref(), y2.as_ref())?;
        t21 = nearest_neighbours(y2.as_ref(), y1.as_ref())?;
        refine::refine_maps(&mut t12, &mut t21, &g1, &g2, options.rounds)?;
        // The bijective step: each shape's round trip, made orthogonal.
        let trip1: Vec<usize> = t12.iter().map(|&j| t21[j]).collect();
        let trip2: Vec<usize> = t21.iter().map(|&i| t12[i]).collect();
        let c1 = orthogonal(f1.fit(k, gather_rows(b1, &trip1, k).as_ref())?.as_ref())?;
        let c2 = orthogonal(f2.fit(k, gather_rows(b2, &trip2, k).as_ref())?.as_ref())?;
        let y2 = joined(
            a_bt(gather_rows(b1, &t21, k).as_ref(), c1.as_ref()).as_ref(),
            b2,
        );
        let y1 = joined(
            b1,
            a_bt(gather_rows(b2, &t12, k).as_ref(), c2.as_ref()).as_ref(),
        );
        t21 = nearest_neighbours(y2.as_ref(), y1.as_ref())?;
        t12 = nearest_neighbours(y1.as_ref(), y2.as_ref())?;
        refine::refine_maps(&mut t12, &mut t21, &g1, &g2, options.rounds)?;
    }
    Ok((t12, t21))
}
