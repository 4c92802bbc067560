//! `StiffnessPattern`: the sparsity of every operator of one mesh, computed once.

use asmw_mesh::TriMesh;
use faer::sparse::SymbolicSparseColMat;

use crate::error::OperatorError;

/// Compressed-column pattern of an N×N matrix with an entry at every vertex (the diagonal) and
/// at both `(i, j)` and `(j, i)` of every edge; rows sorted within each column. Shared by the
/// stiffness of every (α, θ) of a mesh, so that a symbolic factorisation can be reused.
#[derive(Debug, Clone)]
pub struct StiffnessPattern {
    pub(crate) symbolic: SymbolicSparseColMat<usize>,
    /// Slot of each diagonal entry.
    pub(crate) diagonal_slot: Vec<usize>,
    /// Slots of `(i, j)` and `(j, i)` for every edge of the mesh topology.
    pub(crate) edge_slots: Vec<[usize; 2]>,
}

impl StiffnessPattern {
    /// The pattern of `mesh`'s operators.
    pub fn new(mesh: &TriMesh) -> Self {
        let n = mesh.vertex_count();
        let (start, adj) = mesh.vertex_adjacency();
        // Column v holds v itself and its neighbours, sorted.
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::with_capacity(n + adj.len());
        let mut diagonal_slot = Vec::with_capacity(n);
        col_ptr.push(0usize);
        let mut column: Vec<usize> = Vec::new();
        for v in 0..n {
            column.clear();
            column.push(v);
            column.extend(adj[start[v]..start[v + 1]].iter().map(|&u| u as usize));
            column.sort_unstable();
            let base = row_idx.len();
            let diag = column.binary_search(&v).unwrap_or(0);
            diagonal_slot.push(base + diag);
            row_idx.extend_from_slice(&column);
            col_ptr.push(row_idx.len());
        }
        let slot = |i: usize, j: usize, row_idx: &[usize], col_ptr: &[usize]| -> usize {
            // Entry (i, j) lives in column j.
            let col = &row_idx[col_ptr[j]..col_ptr[j + 1]];
            col_ptr[j] + col.binary_search(&i).unwrap_or(0)
        };
        let edge_slots = mesh
            .topology()
            .edges
            .iter()
            .map(|&[a, b]| {
                let (a, b) = (a as usize, b as usize);
                [
                    slot(a, b, &row_idx, &col_ptr),
                    slot(b, a, &row_idx, &col_ptr),
                ]
            })
            .collect();
        let symbolic = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
        StiffnessPattern {
            symbolic,
            diagonal_slot,
            edge_slots,
        }
    }

    /// Checks that this is the pattern of `mesh`'s operators, in O(vertices + edges) without
    /// building it again: one diagonal slot per vertex in its own column and row, and for every
    /// edge of the mesh slots in the right columns holding the right rows.
    pub fn check(&self, mesh: &TriMesh) -> Result<(), OperatorError> {
        let n = mesh.vertex_count();
        let edges = &mesh.topology().edges;
        let (col_ptr, row_idx) = (self.symbolic.col_ptr(), self.symbolic.row_idx());
        if self.dim() != n
            || self.edge_slots.len() != edges.len()
            || self.nnz() != n + 2 * edges.len()
        {
            return Err(OperatorError::PatternMismatch);
        }
        // Entry (i, j) at `slot`: in column j, on row i.
        let holds = |slot: usize, i: usize, j: usize| {
            (col_ptr[j]..col_ptr[j + 1]).contains(&slot) && row_idx[slot] == i
        };
        let diagonal = self
            .diagonal_slot
            .iter()
            .enumerate()
            .all(|(v, &s)| holds(s, v, v));
        let off = edges
            .iter()
            .zip(&self.edge_slots)
            .all(|(&[a, b], &[ab, ba])| {
                let (a, b) = (a as usize, b as usize);
                holds(ab, a, b) && holds(ba, b, a)
            });
        if diagonal && off {
            Ok(())
        } else {
            Err(OperatorError::PatternMismatch)
        }
    }

    /// Matrix size N.
    pub fn dim(&self) -> usize {
        self.diagonal_slot.len()
    }

    /// Number of stored entries (both triangles and the diagonal).
    pub fn nnz(&self) -> usize {
        self.symbolic.row_idx().len()
    }

    /// The faer symbolic matrix.
    pub fn symbolic(&self) -> &SymbolicSparseColMat<usize> {
        &self.symbolic
    }
}
