//! Per-face, per-corner, per-edge and per-vertex geometry of a [`TriMesh`].

use nalgebra::Vector3;

use crate::mesh::TriMesh;

/// `a − b` of two points as arrays (the arithmetic of repair and decimation, which work on the
/// position arrays directly).
pub(crate) fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `a · b`.
pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `a × b`.
pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// How a vertex's share of the surface area (the lumped mass) is defined.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum VertexAreas {
    /// Mixed Voronoi areas of Meyer et al. 2003 — libigl's `massmatrix(…, VORONOI)`: the Voronoi
    /// region within each non-obtuse triangle; in an obtuse triangle half its area to the obtuse
    /// corner and a quarter to each other corner.
    #[default]
    MixedVoronoi,
    /// One third of the area of every incident triangle.
    Barycentric,
}

/// Axis-aligned bounding box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundingBox {
    /// Smallest coordinates.
    pub min: [f64; 3],
    /// Largest coordinates.
    pub max: [f64; 3],
}

impl BoundingBox {
    /// Length of the diagonal.
    pub fn diagonal(&self) -> f64 {
        (0..3)
            .map(|i| (self.max[i] - self.min[i]).powi(2))
            .sum::<f64>()
            .sqrt()
    }
}

#[inline]
pub(crate) fn v3(p: [f64; 3]) -> Vector3<f64> {
    Vector3::new(p[0], p[1], p[2])
}

impl TriMesh {
    /// Position of vertex `v` as a vector.
    #[inline]
    pub fn point(&self, v: u32) -> Vector3<f64> {
        v3(self.positions[v as usize])
    }

    /// The three corner positions of face `f`.
    #[inline]
    pub fn face_points(&self, f: usize) -> [Vector3<f64>; 3] {
        self.triangles[f].map(|v| self.point(v))
    }

    /// Area-weighted (unnormalised) normal of face `f`: `(p1 − p0) × (p2 − p0)`, twice the area long.
    #[inline]
    pub fn face_cross(&self, f: usize) -> Vector3<f64> {
        let [p0, p1, p2] = self.face_points(f);
        (p1 - p0).cross(&(p2 - p0))
    }

    /// Area of every face.
    ///
    /// ```
    /// let grid = asmw_mesh::primitives::grid(4, 4, 2.0, 3.0).unwrap();
    /// let total: f64 = grid.face_areas().iter().sum();
    /// assert!((total - 6.0).abs() < 1e-12);
    /// ```
    pub fn face_areas(&self) -> Vec<f64> {
        (0..self.face_count())
            .map(|f| 0.5 * self.face_cross(f).norm())
            .collect()
    }

    /// Unit normal of every face (outward on closed components).
    pub fn face_normals(&self) -> Vec<Vector3<f64>> {
        (0..self.face_count())
            .map(|f| self.face_cross(f).normalize())
            .collect()
    }

    /// Total surface area.
    pub fn total_area(&self) -> f64 {
        self.face_areas().iter().sum()
    }

    /// Interior angle at each corner of each face, in radians.
    pub fn corner_angles(&self) -> Vec<[f64; 3]> {
        (0..self.face_count())
            .map(|f| {
                let p = self.face_points(f);
                std::array::from_fn(|k| {
                    let u = p[(k + 1) % 3] - p[k];
                    let w = p[(k + 2) % 3] - p[k];
                    u.cross(&w).norm().atan2(u.dot(&w))
                })
            })
            .collect()
    }

    /// Cotangent of the angle at each corner of each face.
    pub fn corner_cotangents(&self) -> Vec<[f64; 3]> {
        (0..self.face_count())
            .map(|f| {
                let p = self.face_points(f);
                let twice_area = (p[1] - p[0]).cross(&(p[2] - p[0])).norm();
                std::array::from_fn(|k| {
                    let u = p[(k + 1) % 3] - p[k];
                    let w = p[(k + 2) % 3] - p[k];
                    u.dot(&w) / twice_area
                })
            })
            .collect()
    }

    /// Length of every edge of [`Topology::edges`](crate::Topology::edges).
    pub fn edge_lengths(&self) -> Vec<f64> {
        self.topology
            .edges
            .iter()
            .map(|&[a, b]| (self.point(a) - self.point(b)).norm())
            .collect()
    }

    /// Mean edge length.
    pub fn mean_edge_length(&self) -> f64 {
        let l = self.edge_lengths();
        l.iter().sum::<f64>() / l.len().max(1) as f64
    }

    /// Axis-aligned bounding box.
    pub fn bounding_box(&self) -> BoundingBox {
        let mut min = [f64::INFINITY; 3];
        let mut max = [f64::NEG_INFINITY; 3];
        for p in &self.positions {
            for i in 0..3 {
                min[i] = min[i].min(p[i]);
                max[i] = max[i].max(p[i]);
            }
        }
        BoundingBox { min, max }
    }

    /// Unit vertex normals, the incident face normals weighted by their corner angles
    /// (Thürmer & Wüthrich 1998).
    pub fn vertex_normals(&self) -> Vec<Vector3<f64>> {
        let mut n = vec![Vector3::zeros(); self.vertex_count()];
        let angles = self.corner_angles();
        for (f, t) in self.triangles.iter().enumerate() {
            let fnorm = self.face_cross(f).normalize();
            for k in 0..3 {
                n[t[k] as usize] += angles[f][k] * fnorm;
            }
        }
        for v in &mut n {
            let len = v.norm();
            if len > 0.0 {
                *v /= len;
            }
        }
        n
    }

    /// Each corner's share of its face's area under the given rule; sums to the face area.
    pub fn corner_areas(&self, rule: VertexAreas) -> Vec<[f64; 3]> {
        (0..self.face_count())
            .map(|f| {
                let p = self.face_points(f);
                let area = 0.5 * (p[1] - p[0]).cross(&(p[2] - p[0])).norm();
                match rule {
                    VertexAreas::Barycentric => [area / 3.0; 3],
                    VertexAreas::MixedVoronoi => {
                        // Edge vectors opposite each corner and the corner dot products.
                        let d: [f64; 3] = std::array::from_fn(|k| {
                            (p[(k + 1) % 3] - p[k]).dot(&(p[(k + 2) % 3] - p[k]))
                        });
                        if let Some(obtuse) = (0..3).find(|&k| d[k] < 0.0) {
                            std::array::from_fn(
                                |k| if k == obtuse { area / 2.0 } else { area / 4.0 },
                            )
                        } else {
                            let twice = 2.0 * area;
                            let cot: [f64; 3] = std::array::from_fn(|k| d[k] / twice);
                            let len2: [f64; 3] = std::array::from_fn(|k| {
                                (p[(k + 2) % 3] - p[(k + 1) % 3]).norm_squared()
                            });
                            // Corner k: edges k→k+1 (opposite k+2) and k→k+2 (opposite k+1).
                            std::array::from_fn(|k| {
                                let (j, l) = ((k + 1) % 3, (k + 2) % 3);
                                (len2[l] * cot[l] + len2[j] * cot[j]) / 8.0
                            })
                        }
                    }
                }
            })
            .collect()
    }

    /// Lumped area of every vertex (the diagonal mass matrix); sums to [`TriMesh::total_area`].
    ///
    /// ```
    /// use asmw_mesh::{primitives, VertexAreas};
    /// let sphere = primitives::icosphere(3, 1.0).unwrap();
    /// let a = sphere.vertex_areas(VertexAreas::MixedVoronoi);
    /// assert!((a.iter().sum::<f64>() - sphere.total_area()).abs() < 1e-12);
    /// ```
    pub fn vertex_areas(&self, rule: VertexAreas) -> Vec<f64> {
        let mut a = vec![0.0; self.vertex_count()];
        for (t, c) in self.triangles.iter().zip(self.corner_areas(rule)) {
            for k in 0..3 {
                a[t[k] as usize] += c[k];
            }
        }
        a
    }
}
