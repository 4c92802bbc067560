//! The renderer on a known scene: two squares facing the camera, one nearer and smaller, in
//! either triangle order — the z-buffer shows the nearer one in front, and the camera frames the
//! scene in the middle of the image.

use asmw_mesh::TriMesh;
use asmw_viz::{render_views, RenderOptions, View};

/// A big square at z = 0 (vertices 0..4) and a small one at z = 1 (4..8), both facing +z; the
/// small one's triangles first when `small_first`.
fn scene(small_first: bool) -> TriMesh {
    let p = vec![
        [-1.0, -1.0, 0.0],
        [1.0, -1.0, 0.0],
        [1.0, 1.0, 0.0],
        [-1.0, 1.0, 0.0],
        [-0.3, -0.3, 1.0],
        [0.3, -0.3, 1.0],
        [0.3, 0.3, 1.0],
        [-0.3, 0.3, 1.0],
    ];
    let big = [[0, 1, 2], [0, 2, 3]];
    let small = [[4, 5, 6], [4, 6, 7]];
    let t: Vec<[u32; 3]> = if small_first {
        small.iter().chain(&big).copied().collect()
    } else {
        big.iter().chain(&small).copied().collect()
    };
    TriMesh::new(p, t).unwrap()
}

#[test]
fn the_nearer_square_is_in_front_and_the_scene_is_framed() {
    let colors = [[250, 0, 0]; 4]
        .into_iter()
        .chain([[0, 0, 250]; 4])
        .collect::<Vec<_>>();
    let opts = RenderOptions {
        width: 200,
        height: 160,
        views: vec![View {
            yaw: 0.0,
            pitch: 0.0,
        }],
        ..Default::default()
    };
    for small_first in [false, true] {
        let img = render_views(&scene(small_first), &colors, &opts).unwrap();
        assert_eq!((img.width, img.height), (200, 160));
        let at = |x: u32, y: u32| img.pixels[(y * img.width + x) as usize];
        // Centre: the small, nearer, blue square.
        let c = at(100, 80);
        assert!(
            c[2] > 200 && c[0] < 20,
            "centre {c:?} (small first: {small_first})"
        );
        // Inside the big square, outside the small one: red.
        let r = at(100 + 35, 80);
        assert!(r[0] > 200 && r[2] < 20, "{r:?}");
        // The scene's pixels: centred, inside the image, about 0.95 / √2 of the short side wide
        // (the bounding sphere fills 95 % of it; the big square's diagonal is its diameter,
        // up to the small square's offset).
        let (mut x0, mut x1, mut y0, mut y1) = (u32::MAX, 0, u32::MAX, 0);
        for y in 0..img.height {
            for x in 0..img.width {
                if at(x, y) != [255, 255, 255] {
                    (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
                }
            }
        }
        assert!(x0 > 0 && y0 > 0 && x1 < img.width - 1 && y1 < img.height - 1);
        let (cx, cy) = ((x0 + x1) as f64 / 2.0, (y0 + y1) as f64 / 2.0);
        assert!(
            (cx - 100.0).abs() <= 1.5 && (cy - 80.0).abs() <= 1.5,
            "centre {cx}, {cy}"
        );
        let side = (x1 - x0 + 1) as f64;
        assert!(
            (side - (y1 - y0 + 1) as f64).abs() <= 1.0,
            "a square stays square"
        );
        assert!(side > 0.55 * 160.0 && side < 0.7 * 160.0, "side {side}");
    }
    // Seen from behind (yaw π), the big square hides the small one.
    let back = RenderOptions {
        views: vec![View {
            yaw: std::f64::consts::PI,
            pitch: 0.0,
        }],
        ..opts
    };
    let img = render_views(&scene(false), &colors, &back).unwrap();
    let c = img.pixels[(80 * img.width + 100) as usize];
    assert!(c[0] > 150 && c[2] < 20, "from behind {c:?}");
}
