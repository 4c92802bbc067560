//! BCICP's outlier repair: cut the domain at the torn vertices; the largest remaining part is
//! trusted, and each vertex of a small part (under 8 % of the domain) next to it takes the
//! image of its nearest trusted vertex. `fix_pMap_outliers`.

use super::graph::Graph;
use super::smooth::torn_vertices;
use crate::error::MatchError;

/// Parts smaller than this share of the domain are repaired.
const SMALL_PART: f64 = 0.08;

pub(crate) fn fix_outliers(m: &mut [usize], dom: &Graph, ran: &Graph) -> Result<(), MatchError> {
    let (torn, limit) = torn_vertices(m, dom, ran);
    let mut keep = vec![true; dom.len()];
    for &v in &torn {
        keep[v] = false;
    }
    let (label, sizes) = dom.components(&keep);
    let Some(trusted) = (0..sizes.len()).reduce(|a, b| if sizes[b] > sizes[a] { b } else { a })
    else {
        return Ok(());
    };
    let small = SMALL_PART * dom.len() as f64;
    // A torn vertex is a part of its own (one vertex).
    let part_size = |v: usize| {
        if keep[v] {
            sizes[label[v] as usize]
        } else {
            1
        }
    };
    let bad: Vec<usize> = (0..dom.len())
        .filter(|&v| (part_size(v) as f64) < small)
        .collect();
    let good: Vec<usize> = (0..dom.len())
        .filter(|&v| keep[v] && label[v] as usize == trusted)
        .collect();
    let Some(near) = dom.nearest_vertices(&bad, &good)? else {
        return Ok(());
    };
    let old = m.to_vec();
    for (&v, &i) in bad.iter().zip(&near) {
        let g = good[i];
        if dom.dist(v, g) < limit {
            m[v] = old[g];
        }
    }
    Ok(())
}
