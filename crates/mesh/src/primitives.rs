//! Analytic test shapes: spheres, torus, cylinders, ellipsoid and a planar grid, all outward
//! oriented, for tests in every crate and for users.
//!
//! ```
//! use asmw_mesh::primitives;
//! let s = primitives::icosphere(2, 1.0).unwrap();
//! assert_eq!(s.vertex_count(), 162);
//! assert_eq!(s.euler_characteristic(), 2);
//! ```

use std::collections::HashMap;
use std::f64::consts::{PI, TAU};

use crate::error::{MeshError, MeshErrorKind, Result};
use crate::mesh::TriMesh;

fn invalid(msg: String) -> MeshError {
    MeshError::new(MeshErrorKind::InvalidParameter(msg))
}

fn positive(name: &str, x: f64) -> Result<()> {
    if x > 0.0 && x.is_finite() {
        Ok(())
    } else {
        Err(invalid(format!(
            "{name} must be positive and finite, got {x}"
        )))
    }
}

fn at_least(name: &str, n: usize, min: usize) -> Result<()> {
    if n >= min {
        Ok(())
    } else {
        Err(invalid(format!("{name} must be at least {min}, got {n}")))
    }
}

/// Icosahedron subdivided `subdivisions` times (each splits a triangle in four), projected onto
/// the sphere of the given radius: `10·4^s + 2` vertices.
pub fn icosphere(subdivisions: usize, radius: f64) -> Result<TriMesh> {
    positive("radius", radius)?;
    if subdivisions > 9 {
        return Err(invalid(format!(
            "subdivisions must be at most 9, got {subdivisions}"
        )));
    }
    let (p, t) = unit_icosphere(subdivisions);
    TriMesh::new(p.into_iter().map(|v| v.map(|c| c * radius)).collect(), t)
}

fn unit_icosphere(subdivisions: usize) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let g = (1.0 + 5f64.sqrt()) / 2.0;
    let mut p: Vec<[f64; 3]> = vec![
        [-1.0, g, 0.0],
        [1.0, g, 0.0],
        [-1.0, -g, 0.0],
        [1.0, -g, 0.0],
        [0.0, -1.0, g],
        [0.0, 1.0, g],
        [0.0, -1.0, -g],
        [0.0, 1.0, -g],
        [g, 0.0, -1.0],
        [g, 0.0, 1.0],
        [-g, 0.0, -1.0],
        [-g, 0.0, 1.0],
    ];
    let mut t: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    let normalize = |v: [f64; 3]| {
        let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        v.map(|c| c / l)
    };
    for v in &mut p {
        *v = normalize(*v);
    }
    for _ in 0..subdivisions {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
        let mut next = Vec::with_capacity(t.len() * 4);
        let mut midpoint = |a: u32, b: u32, p: &mut Vec<[f64; 3]>| -> u32 {
            let key = (a.min(b), a.max(b));
            *mid.entry(key).or_insert_with(|| {
                let (pa, pb) = (p[a as usize], p[b as usize]);
                p.push(normalize([pa[0] + pb[0], pa[1] + pb[1], pa[2] + pb[2]]));
                (p.len() - 1) as u32
            })
        };
        for &[a, b, c] in &t {
            let ab = midpoint(a, b, &mut p);
            let bc = midpoint(b, c, &mut p);
            let ca = midpoint(c, a, &mut p);
            next.extend_from_slice(&[[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        t = next;
    }
    (p, t)
}

/// Latitude–longitude sphere: two poles and `rings − 1` circles of `segments` vertices.
pub fn uv_sphere(rings: usize, segments: usize, radius: f64) -> Result<TriMesh> {
    positive("radius", radius)?;
    at_least("rings", rings, 2)?;
    at_least("segments", segments, 3)?;
    let mut p = vec![[0.0, 0.0, radius]];
    for i in 1..rings {
        let phi = PI * i as f64 / rings as f64;
        for j in 0..segments {
            let th = TAU * j as f64 / segments as f64;
            p.push([
                radius * phi.sin() * th.cos(),
                radius * phi.sin() * th.sin(),
                radius * phi.cos(),
            ]);
        }
    }
    p.push([0.0, 0.0, -radius]);
    let s = segments as u32;
    let south = (p.len() - 1) as u32;
    let ring = |i: u32, j: u32| 1 + i * s + j % s;
    let mut t = Vec::new();
    for j in 0..s {
        t.push([0, ring(0, j), ring(0, j + 1)]);
    }
    for i in 0..(rings as u32 - 2) {
        for j in 0..s {
            t.push([ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)]);
            t.push([ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)]);
        }
    }
    let last = rings as u32 - 2;
    for j in 0..s {
        t.push([south, ring(last, j + 1), ring(last, j)]);
    }
    TriMesh::new(p, t)
}

/// Torus around the z axis: tube centre radius `major`, tube radius `minor`,
/// `n_major × n_minor` vertices. Vertex `i·n_minor + j` sits at major angle `2πi/n_major` and
/// minor angle `2πj/n_minor`.
pub fn torus(major: f64, minor: f64, n_major: usize, n_minor: usize) -> Result<TriMesh> {
    positive("major radius", major)?;
    positive("minor radius", minor)?;
    if minor >= major {
        return Err(invalid(format!(
            "minor radius {minor} must be smaller than major radius {major}"
        )));
    }
    at_least("n_major", n_major, 3)?;
    at_least("n_minor", n_minor, 3)?;
    let mut p = Vec::with_capacity(n_major * n_minor);
    for i in 0..n_major {
        let u = TAU * i as f64 / n_major as f64;
        for j in 0..n_minor {
            let v = TAU * j as f64 / n_minor as f64;
            let r = major + minor * v.cos();
            p.push([r * u.cos(), r * u.sin(), minor * v.sin()]);
        }
    }
    let (a, b) = (n_major as u32, n_minor as u32);
    let id = |i: u32, j: u32| (i % a) * b + j % b;
    let mut t = Vec::with_capacity(2 * n_major * n_minor);
    for i in 0..a {
        for j in 0..b {
            t.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            t.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    TriMesh::new(p, t)
}

fn cylinder_wall(
    radius: f64,
    height: f64,
    around: usize,
    rows: usize,
) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let mut p = Vec::with_capacity(around * (rows + 1));
    for i in 0..=rows {
        let z = height * (i as f64 / rows as f64 - 0.5);
        for j in 0..around {
            let th = TAU * j as f64 / around as f64;
            p.push([radius * th.cos(), radius * th.sin(), z]);
        }
    }
    let a = around as u32;
    let id = |i: u32, j: u32| i * a + j % a;
    let mut t = Vec::with_capacity(2 * around * rows);
    for i in 0..rows as u32 {
        for j in 0..a {
            t.push([id(i, j), id(i, j + 1), id(i + 1, j + 1)]);
            t.push([id(i, j), id(i + 1, j + 1), id(i + 1, j)]);
        }
    }
    (p, t)
}

/// Open cylinder around the z axis, centred at the origin: `around` vertices per circle,
/// `rows` rows of quads (two boundary loops). Normals point away from the axis.
pub fn cylinder(radius: f64, height: f64, around: usize, rows: usize) -> Result<TriMesh> {
    positive("radius", radius)?;
    positive("height", height)?;
    at_least("around", around, 3)?;
    at_least("rows", rows, 1)?;
    let (p, t) = cylinder_wall(radius, height, around, rows);
    TriMesh::new(p, t)
}

/// Closed cylinder: [`cylinder`] with each end closed by a fan around a centre vertex.
pub fn closed_cylinder(radius: f64, height: f64, around: usize, rows: usize) -> Result<TriMesh> {
    positive("radius", radius)?;
    positive("height", height)?;
    at_least("around", around, 3)?;
    at_least("rows", rows, 1)?;
    let (mut p, mut t) = cylinder_wall(radius, height, around, rows);
    let a = around as u32;
    let bottom = p.len() as u32;
    p.push([0.0, 0.0, -height / 2.0]);
    let top = p.len() as u32;
    p.push([0.0, 0.0, height / 2.0]);
    let top_row = rows as u32 * a;
    for j in 0..a {
        t.push([bottom, (j + 1) % a, j]);
        t.push([top, top_row + j, top_row + (j + 1) % a]);
    }
    TriMesh::new(p, t)
}

/// Ellipsoid `x²/a² + y²/b² + z²/c² = 1`: an [`icosphere`] scaled along the axes.
pub fn ellipsoid(a: f64, b: f64, c: f64, subdivisions: usize) -> Result<TriMesh> {
    positive("a", a)?;
    positive("b", b)?;
    positive("c", c)?;
    if subdivisions > 9 {
        return Err(invalid(format!(
            "subdivisions must be at most 9, got {subdivisions}"
        )));
    }
    let (p, t) = unit_icosphere(subdivisions);
    TriMesh::new(
        p.into_iter()
            .map(|v| [v[0] * a, v[1] * b, v[2] * c])
            .collect(),
        t,
    )
}

/// Planar grid in the z = 0 plane over `[0, width] × [0, depth]`, `nx × ny` quads, each cut
/// along its diagonal; normal +z, one boundary loop. Vertex `j·(nx+1) + i` sits at
/// `(i·width/nx, j·depth/ny, 0)`.
pub fn grid(nx: usize, ny: usize, width: f64, depth: f64) -> Result<TriMesh> {
    positive("width", width)?;
    positive("depth", depth)?;
    at_least("nx", nx, 1)?;
    at_least("ny", ny, 1)?;
    let mut p = Vec::with_capacity((nx + 1) * (ny + 1));
    for j in 0..=ny {
        for i in 0..=nx {
            p.push([
                width * i as f64 / nx as f64,
                depth * j as f64 / ny as f64,
                0.0,
            ]);
        }
    }
    let w = nx as u32 + 1;
    let id = |i: u32, j: u32| j * w + i;
    let mut t = Vec::with_capacity(2 * nx * ny);
    for j in 0..ny as u32 {
        for i in 0..nx as u32 {
            t.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            t.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    TriMesh::new(p, t)
}
