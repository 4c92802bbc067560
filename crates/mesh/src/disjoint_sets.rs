//! Union–find over `0..n`, for components, fans and boundary loops (and, outside this crate,
//! the regions a map's tears cut a mesh into).

/// Disjoint sets of `0..n` with path halving; the smaller index represents its set.
///
/// ```
/// let mut sets = asmw_mesh::DisjointSets::new(4);
/// sets.union(3, 1);
/// assert_eq!((sets.find(3), sets.find(1), sets.find(2)), (1, 1, 2));
/// ```
pub struct DisjointSets {
    parent: Vec<u32>,
}

impl DisjointSets {
    /// `n` singletons.
    pub fn new(n: usize) -> Self {
        DisjointSets {
            parent: (0..n as u32).collect(),
        }
    }

    /// The representative of `x`'s set.
    pub fn find(&mut self, mut x: u32) -> u32 {
        while self.parent[x as usize] != x {
            let p = self.parent[x as usize];
            self.parent[x as usize] = self.parent[p as usize];
            x = p;
        }
        x
    }

    /// Joins the sets of `a` and `b`.
    pub fn union(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            // Smaller root wins: deterministic representatives.
            let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
            self.parent[hi as usize] = lo;
        }
    }
}
