//! A k-d tree over a set of 3-D points, for the exact nearest point (ties to the lower index):
//! BCICP's repairs ask for the nearest of a few thousand vertices thousands of times.

/// Points per leaf, at most.
const LEAF: usize = 16;

pub(crate) struct KdTree<'a> {
    points: &'a [[f64; 3]],
    /// Point indices, leaf by leaf.
    order: Vec<usize>,
    nodes: Vec<Node>,
}

enum Node {
    /// `order[start..end]`.
    Leaf { start: usize, end: usize },
    /// Points below `value` on `axis` in `low`, the others in `high`.
    Split {
        axis: usize,
        value: f64,
        low: usize,
        high: usize,
    },
}

fn d2(a: [f64; 3], b: [f64; 3]) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)
}

impl<'a> KdTree<'a> {
    /// The tree over `points[i]` for `i` in `indices`.
    pub(crate) fn new(points: &'a [[f64; 3]], indices: Vec<usize>) -> Self {
        let mut tree = KdTree {
            points,
            order: indices,
            nodes: Vec::new(),
        };
        if !tree.order.is_empty() {
            let n = tree.order.len();
            tree.build(0, n);
        }
        tree
    }

    fn build(&mut self, start: usize, end: usize) -> usize {
        let id = self.nodes.len();
        if end - start <= LEAF {
            self.nodes.push(Node::Leaf { start, end });
            return id;
        }
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for &i in &self.order[start..end] {
            for c in 0..3 {
                lo[c] = lo[c].min(self.points[i][c]);
                hi[c] = hi[c].max(self.points[i][c]);
            }
        }
        let axis = (0..3)
            .max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b])))
            .unwrap_or(0);
        let mid = (start + end) / 2;
        let points = self.points;
        self.order[start..end].select_nth_unstable_by(mid - start, |&a, &b| {
            points[a][axis].total_cmp(&points[b][axis])
        });
        let value = points[self.order[mid]][axis];
        self.nodes.push(Node::Leaf { start, end });
        let low = self.build(start, mid);
        let high = self.build(mid, end);
        self.nodes[id] = Node::Split {
            axis,
            value,
            low,
            high,
        };
        id
    }

    /// The index (into `points`) of the point nearest `q` and its squared distance; ties to
    /// the lower index. `None` for an empty tree.
    pub(crate) fn nearest(&self, q: [f64; 3]) -> Option<(usize, f64)> {
        if self.order.is_empty() {
            return None;
        }
        let mut best = (usize::MAX, f64::INFINITY);
        self.search(0, q, &mut best);
        Some(best)
    }

    fn search(&self, node: usize, q: [f64; 3], best: &mut (usize, f64)) {
        match self.nodes[node] {
            Node::Leaf { start, end } => {
                for &i in &self.order[start..end] {
                    let d = d2(self.points[i], q);
                    if d < best.1 || (d == best.1 && i < best.0) {
                        *best = (i, d);
                    }
                }
            }
            Node::Split {
                axis,
                value,
                low,
                high,
            } => {
                let gap = q[axis] - value;
                let (near, far) = if gap < 0.0 { (low, high) } else { (high, low) };
                self.search(near, q, best);
                // `<=`: a point on the far side at the same distance may have a lower index.
                if gap * gap <= best.1 {
                    self.search(far, q, best);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn nearest_agrees_with_a_scan(
            pts in prop::collection::vec(prop::array::uniform3(-3i32..3), 1..200),
            qs in prop::collection::vec(prop::array::uniform3(-40i32..40), 1..20),
        ) {
            // Integer grid points: many exact ties, which must go to the lower index.
            let points: Vec<[f64; 3]> = pts.iter().map(|p| p.map(f64::from)).collect();
            let subset: Vec<usize> = (0..points.len()).filter(|i| i % 3 != 1).collect();
            let tree = KdTree::new(&points, subset.clone());
            for q in qs {
                let q = q.map(|x| f64::from(x) / 8.0);
                let scan = subset.iter().copied().map(|i| (i, d2(points[i], q))).fold(
                    None,
                    |b: Option<(usize, f64)>, (i, d)| match b {
                        Some((_, bd)) if bd <= d => b,
                        _ => Some((i, d)),
                    },
                );
                prop_assert_eq!(tree.nearest(q), scan);
            }
        }
    }

    #[test]
    fn an_empty_tree_has_no_nearest_point() {
        let points = [[0.0; 3]];
        assert!(KdTree::new(&points, Vec::new()).nearest([1.0; 3]).is_none());
    }
}
