//! Shapes shared by the descriptor tests.
#![allow(dead_code)]

use asmw_mesh::{primitives, TriMesh};

/// A smooth shape without symmetries: a sheared ellipsoid subdivided `subdivisions` times.
pub fn generic_shape(subdivisions: usize) -> TriMesh {
    primitives::ellipsoid(1.5, 1.0, 0.8, subdivisions)
        .unwrap()
        .map_positions(|p| {
            [
                p[0] + 0.3 * p[1] * p[1],
                p[1] + 0.2 * p[2] * p[0],
                p[2] + 0.1 * p[0],
            ]
        })
        .unwrap()
}
