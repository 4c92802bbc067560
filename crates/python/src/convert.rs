//! numpy arrays in and out: checks (shape, finiteness, index range) that raise `ValueError`,
//! the repaired mesh with its numbering, and results mapped back to the caller's numbering.

use asmw_mesh::{RawMesh, RepairOptions, TriMesh};
use faer::Mat;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::error::library_error;

/// A mesh from arrays, repaired as every command repairs, with both numberings.
pub struct Prepared {
    pub mesh: TriMesh,
    /// For each caller vertex, its mesh vertex (None: removed by repair).
    pub file_to_mesh: Vec<Option<u32>>,
    /// For each mesh vertex, the caller's vertex.
    pub original: Vec<u32>,
}

fn value_error(m: String) -> PyErr {
    PyValueError::new_err(m)
}

/// `V` (n × 3 float64) and `F` (m × 3 int64), any strides.
pub fn mesh_from_arrays(
    v: &PyReadonlyArray2<'_, f64>,
    f: &PyReadonlyArray2<'_, i64>,
) -> PyResult<Prepared> {
    let (vs, fs) = (v.shape(), f.shape());
    if vs[1] != 3 || vs[0] == 0 {
        return Err(value_error(format!(
            "V must be an n × 3 array of vertex positions with n ≥ 1, got {vs:?}"
        )));
    }
    if fs[1] != 3 || fs[0] == 0 {
        return Err(value_error(format!(
            "F must be an m × 3 array of triangles with m ≥ 1, got {fs:?}"
        )));
    }
    let n = vs[0];
    if n > u32::MAX as usize {
        return Err(value_error(format!("{n} vertices: at most 2^32 − 1")));
    }
    let va = v.as_array();
    let fa = f.as_array();
    let mut positions = Vec::with_capacity(n);
    for i in 0..n {
        let p = [va[(i, 0)], va[(i, 1)], va[(i, 2)]];
        if p.iter().any(|x| !x.is_finite()) {
            return Err(value_error(format!(
                "V: vertex {i} has a non-finite coordinate {p:?}"
            )));
        }
        positions.push(p);
    }
    let mut triangles = Vec::with_capacity(fs[0]);
    for t in 0..fs[0] {
        let mut tri = [0u32; 3];
        for c in 0..3 {
            let x = fa[(t, c)];
            if x < 0 || x as usize >= n {
                return Err(value_error(format!(
                    "F: face {t} refers to vertex {x}, outside 0..{n}"
                )));
            }
            tri[c] = x as u32;
        }
        triangles.push(tri);
    }
    let raw = RawMesh::new(positions, triangles).map_err(library_error)?;
    let repaired = raw
        .repair(&RepairOptions::default())
        .map_err(library_error)?;
    Ok(Prepared {
        file_to_mesh: repaired.report.file_to_mesh(),
        original: repaired.report.original_vertex.clone(),
        mesh: repaired.mesh,
    })
}

impl Prepared {
    /// A caller-numbered per-vertex matrix (one row per caller vertex) in mesh order.
    pub fn descriptor_in_mesh_order(
        &self,
        d: &PyReadonlyArray2<'_, f64>,
        name: &str,
    ) -> PyResult<Mat<f64>> {
        let s = d.shape();
        if s[0] != self.file_to_mesh.len() || s[1] == 0 {
            return Err(value_error(format!(
                "{name} must have one row per vertex ({}) and at least one column, got {s:?}",
                self.file_to_mesh.len()
            )));
        }
        let a = d.as_array();
        let out = Mat::from_fn(self.original.len(), s[1], |m, c| {
            a[(self.original[m] as usize, c)]
        });
        for m in 0..out.nrows() {
            if (0..out.ncols()).any(|c| !out[(m, c)].is_finite()) {
                return Err(value_error(format!(
                    "{name}: row {} is not finite",
                    self.original[m]
                )));
            }
        }
        Ok(out)
    }

    /// Caller vertex ids as mesh vertices (a removed or out-of-range vertex is refused).
    pub fn mesh_vertices(&self, ids: &[i64], name: &str) -> PyResult<Vec<usize>> {
        ids.iter()
            .map(|&i| {
                let n = self.file_to_mesh.len();
                if i < 0 || i as usize >= n {
                    return Err(value_error(format!("{name}: vertex {i} outside 0..{n}")));
                }
                self.file_to_mesh[i as usize]
                    .map(|m| m as usize)
                    .ok_or_else(|| value_error(format!("{name}: vertex {i} was removed by repair")))
            })
            .collect()
    }
}

/// A finite matrix from any-strided float64 array.
pub fn to_mat(a: &PyReadonlyArray2<'_, f64>, name: &str) -> PyResult<Mat<f64>> {
    let s = a.shape();
    if s[0] == 0 || s[1] == 0 {
        return Err(value_error(format!("{name} is empty: {s:?}")));
    }
    let v = a.as_array();
    for i in 0..s[0] {
        if (0..s[1]).any(|c| !v[(i, c)].is_finite()) {
            return Err(value_error(format!("{name}: row {i} is not finite")));
        }
    }
    Ok(Mat::from_fn(s[0], s[1], |i, c| v[(i, c)]))
}

/// Rows in the caller's numbering (NaN rows for vertices removed by repair).
pub fn descriptor_rows<'py>(
    py: Python<'py>,
    p: &Prepared,
    m: &Mat<f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let cols = m.ncols();
    let rows: Vec<Vec<f64>> = p
        .file_to_mesh
        .iter()
        .map(|mv| match mv {
            Some(r) => (0..cols).map(|c| m[(*r as usize, c)]).collect(),
            None => vec![f64::NAN; cols],
        })
        .collect();
    array2(py, &rows, cols)
}

/// A per-vertex value in the caller's numbering (NaN for removed vertices).
pub fn vertex_values<'py>(
    py: Python<'py>,
    p: &Prepared,
    x: &[f64],
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let v: Vec<f64> = p
        .file_to_mesh
        .iter()
        .map(|m| m.map_or(f64::NAN, |m| x[m as usize]))
        .collect();
    Ok(PyArray1::from_vec(py, v))
}

/// A 2-D array from rows (`cols` gives the shape when there are no rows).
pub fn array2<'py, T: numpy::Element + Copy>(
    py: Python<'py>,
    rows: &[Vec<T>],
    cols: usize,
) -> PyResult<Bound<'py, PyArray2<T>>> {
    let flat: Vec<T> = rows.iter().flatten().copied().collect();
    PyArray1::from_vec(py, flat).reshape([rows.len(), cols])
}

/// A mesh-numbered map as a caller-numbered one: -1 where the source vertex was removed.
pub fn file_map(src: &Prepared, tgt: &Prepared, map: &[usize]) -> Vec<i64> {
    src.file_to_mesh
        .iter()
        .map(|m| m.map_or(-1, |m| tgt.original[map[m as usize]] as i64))
        .collect()
}
