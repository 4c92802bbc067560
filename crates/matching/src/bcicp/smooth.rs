//! BCICP's smoothing of a pointwise map: the vertices where the map tears an edge (its image
//! longer than any edge of either mesh) are moved to where their neighbours' images say they
//! belong, within the patch those images span. `get_discontinuous_vertex`, `get_smoothed_pMap`.

use super::graph::{coverage, distance, Graph};

/// The domain vertices on an edge whose image is longer than the longest edge of either mesh,
/// ascending, with that length.
pub(crate) fn torn_vertices(m: &[usize], dom: &Graph, ran: &Graph) -> (Vec<usize>, f64) {
    let limit = dom.longest_edge.max(ran.longest_edge);
    let mut torn = vec![false; dom.len()];
    for e in dom.edges {
        let (a, b) = (e[0] as usize, e[1] as usize);
        if ran.dist(m[a], m[b]) > limit {
            torn[a] = true;
            torn[b] = true;
        }
    }
    ((0..dom.len()).filter(|&v| torn[v]).collect(), limit)
}

/// One smoothing pass. A torn vertex `v` looks at its neighbours' images, takes the range
/// vertices next to them (their one rings), keeps the largest connected patch of those, and if
/// it has more than two vertices moves `v` to the patch vertex nearest `v` displaced by its
/// neighbours' mean displacement. Skipped when the map covers less than 60 % of the range.
pub(crate) fn smooth(m: &mut [usize], dom: &Graph, ran: &Graph) {
    if coverage(m, ran.len()) < 0.6 {
        return;
    }
    let (torn, _) = torn_vertices(m, dom, ran);
    if torn.is_empty() {
        return;
    }
    let old = m.to_vec();
    let shift = |s: usize| {
        let (p, q) = (dom.positions[s], ran.positions[old[s]]);
        [q[0] - p[0], q[1] - p[1], q[2] - p[2]]
    };
    let mut mark = vec![false; ran.len()];
    let mut patch = Vec::new();
    let mut images = Vec::new();
    for v in torn {
        images.clear();
        images.extend(dom.neighbours(v).map(|u| old[u]));
        images.sort_unstable();
        images.dedup();
        patch.clear();
        for &t in &images {
            patch.extend(ran.neighbours(t));
        }
        patch.sort_unstable();
        patch.dedup();
        let kept = largest_patch(&patch, ran, &mut mark);
        if kept.len() <= 2 {
            continue;
        }
        let deg = dom.degree(v).max(1) as f64;
        let mut y = dom.positions[v];
        for u in dom.neighbours(v) {
            let d = shift(u);
            for c in 0..3 {
                y[c] += d[c] / deg;
            }
        }
        let mut best = (f64::INFINITY, kept[0]);
        for &t in &kept {
            let d = distance(ran.positions[t], y);
            if d < best.0 {
                best = (d, t);
            }
        }
        m[v] = best.1;
    }
}

/// The largest connected part of `patch` (ascending vertices) in `ran`'s graph, ascending;
/// ties to the part holding the lowest vertex. `mark` is all false on entry and exit.
fn largest_patch(patch: &[usize], ran: &Graph, mark: &mut [bool]) -> Vec<usize> {
    for &t in patch {
        mark[t] = true;
    }
    let mut best: Vec<usize> = Vec::new();
    let mut stack = Vec::new();
    let mut part = Vec::new();
    // `mark` now means "in the patch, not yet visited".
    for &s in patch {
        if !mark[s] {
            continue;
        }
        part.clear();
        mark[s] = false;
        stack.push(s);
        while let Some(x) = stack.pop() {
            part.push(x);
            for y in ran.neighbours(x) {
                if mark[y] {
                    mark[y] = false;
                    stack.push(y);
                }
            }
        }
        if part.len() > best.len() {
            best.clear();
            best.extend_from_slice(&part);
        }
    }
    best.sort_unstable();
    best
}
