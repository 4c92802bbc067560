//! BCICP's coverage repairs: a map `m` from a domain onto a range, with the map the other way,
//! `inv`, is changed where a range vertex no one is sent to can take over a domain vertex from a
//! range vertex that has several preimages, so the coverage rises without losing a vertex.
//! Each reads the map as it was on entry and writes the changes in order (the authors'
//! vectorised assignments, the last write to a vertex winning).

use super::graph::{preimage_counts, uncovered, Graph};
use crate::error::MatchError;

/// Range vertices with more than four preimages spread them out: each preimage is sent to the
/// range vertex nearest itself moved by the cluster's displacement (the range vertex minus
/// the preimages' centroid). `pMapCoverage_smooth_many2one`.
pub(crate) fn spread_crowds(m: &mut [usize], dom: &Graph, ran: &Graph) -> Result<(), MatchError> {
    let counts = preimage_counts(m, ran.len());
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); ran.len()];
    for (s, &t) in m.iter().enumerate() {
        if counts[t] > 4 {
            members[t].push(s);
        }
    }
    let mut sources = Vec::new();
    let mut points = Vec::new();
    for (t, src) in members.iter().enumerate() {
        if src.is_empty() {
            continue;
        }
        let mut centroid = [0.0; 3];
        for &s in src {
            for (x, p) in centroid.iter_mut().zip(dom.positions[s]) {
                *x += p / src.len() as f64;
            }
        }
        for &s in src {
            let p = dom.positions[s];
            let q = ran.positions[t];
            sources.push(s);
            points.push([
                p[0] + q[0] - centroid[0],
                p[1] + q[1] - centroid[1],
                p[2] + q[2] - centroid[2],
            ]);
        }
    }
    if sources.is_empty() {
        return Ok(());
    }
    let all: Vec<usize> = (0..ran.len()).collect();
    if let Some(near) = ran.nearest_points(&points, &all)? {
        for (&s, &t) in sources.iter().zip(&near) {
            m[s] = t;
        }
    }
    Ok(())
}

/// An uncovered range vertex `v` takes `inv[v]` where `inv[v]`'s image has several preimages.
/// `pMapCoverage_uncoveredVtxHaveMultiPreImages_from_invMap`.
pub(crate) fn take_from_inverse(m: &mut [usize], ran_len: usize, inv: &[usize]) {
    let counts = preimage_counts(m, ran_len);
    let changes: Vec<(usize, usize)> = uncovered(m, ran_len)
        .into_iter()
        .map(|v| (inv[v], v))
        .filter(|&(s, _)| counts[m[s]] > 1)
        .collect();
    apply(m, changes);
}

/// Writes `m[s] = v` for every `(s, v)`, in order.
fn apply(m: &mut [usize], changes: impl IntoIterator<Item = (usize, usize)>) {
    for (s, v) in changes {
        m[s] = v;
    }
}

/// The uncovered range vertices, ascending, each with the movable domain vertex (one whose
/// image has several preimages, so that moving it loses no coverage) nearest its image
/// through `inv`; `None` when nothing is movable.
fn nearest_movable(
    m: &[usize],
    dom: &Graph,
    ran_len: usize,
    inv: &[usize],
) -> Result<Option<Vec<(usize, usize)>>, MatchError> {
    let counts = preimage_counts(m, ran_len);
    let free = uncovered(m, ran_len);
    let movable: Vec<usize> = (0..m.len()).filter(|&s| counts[m[s]] > 1).collect();
    let queries: Vec<usize> = free.iter().map(|&v| inv[v]).collect();
    Ok(dom.nearest_vertices(&queries, &movable)?.map(|near| {
        free.iter()
            .zip(near)
            .map(|(&v, i)| (v, movable[i]))
            .collect()
    }))
}

/// An uncovered range vertex `v` takes the movable domain vertex `w` nearest `inv[v]`, unless
/// `w`'s present image comes back (through `inv`) more than 2 % nearer `w` than `v` does.
/// `pMapCoverage_NNwithMultiPreImg_to_uncoveredVtx`.
pub(crate) fn take_nearest_movable(
    m: &mut [usize],
    dom: &Graph,
    ran_len: usize,
    inv: &[usize],
) -> Result<(), MatchError> {
    let Some(proposals) = nearest_movable(m, dom, ran_len, inv)? else {
        return Ok(());
    };
    let mut changes = Vec::new();
    for (v, w) in proposals {
        let old = dom.dist(inv[m[w]], w);
        let new = dom.dist(inv[v], w);
        // (old − new) / old > −0.02; false where old is 0 (MATLAB's −Inf and NaN).
        if old > 0.0 && (old - new) / old > -2e-2 {
            changes.push((w, v));
        }
    }
    apply(m, changes);
    Ok(())
}

/// An uncovered range vertex `v` takes `inv[v]` where `inv[v]`'s image is a neighbour of `v`
/// with several preimages. The authors search the preimages of `v`'s crowded neighbours for
/// the one nearest `inv[v]` and accept it within 1e-3 of it in geodesic distance, which on
/// their meshes is `inv[v]` itself. `pMapCoverage_NNwithMultiPreImg_to_uncoveredVtx_refined`.
pub(crate) fn take_inverse_from_neighbour(
    m: &mut [usize],
    ran: &Graph,
    inv: &[usize],
) -> Result<(), MatchError> {
    let counts = preimage_counts(m, ran.len());
    let changes: Vec<(usize, usize)> = uncovered(m, ran.len())
        .into_iter()
        .filter_map(|v| {
            let s = inv[v];
            let t = m[s];
            (counts[t] > 1 && ran.neighbours(v).any(|u| u == t)).then_some((s, v))
        })
        .collect();
    apply(m, changes);
    Ok(())
}

/// Every uncovered range vertex `u` proposes itself to the movable domain vertex `w` nearest
/// `inv[u]`; `w` accepts the proposal that brings it nearest itself through `inv`, if nearer
/// than its present image does. `pMapCoverage6`.
pub(crate) fn accept_proposals(
    m: &mut [usize],
    dom: &Graph,
    ran_len: usize,
    inv: &[usize],
) -> Result<(), MatchError> {
    let Some(proposals) = nearest_movable(m, dom, ran_len, inv)? else {
        return Ok(());
    };
    let mut pairs: Vec<(usize, usize)> = proposals.into_iter().map(|(u, w)| (w, u)).collect();
    pairs.sort_unstable();
    pairs.dedup();
    // For each w, the first (lowest u) of the proposals at the lowest new distance.
    let mut best: Vec<Option<(f64, usize)>> = vec![None; m.len()];
    for &(w, u) in &pairs {
        let new = dom.dist(inv[u], w);
        let old = dom.dist(inv[m[w]], w);
        if new < old && best[w].is_none_or(|(d, _)| new < d) {
            best[w] = Some((new, u));
        }
    }
    for (w, b) in best.into_iter().enumerate() {
        if let Some((_, u)) = b {
            m[w] = u;
        }
    }
    Ok(())
}
