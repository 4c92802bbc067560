//! Articulation: a [`Pose`] rotates each bone about its joint (composed down the skeleton), and
//! linear blend skinning moves every vertex by its weighted bones.

use nalgebra::{Rotation3, Vector3};

use super::body::{BONES, PARENT};
use super::SplitMix;

/// Joint rotations, one axis-angle vector (radians, rest-pose axes) per bone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Rotation of each bone about its joint, relative to its parent.
    pub rotations: [[f64; 3]; BONES],
}

impl Pose {
    /// The rest pose (arms stretched sideways, legs straight).
    pub const REST: Pose = Pose {
        rotations: [[0.0; 3]; BONES],
    };

    /// The standard pose of the collection (CAESAR's subjects all stand in one): arms lowered
    /// 45° on both sides, mirror-symmetric like the rest pose.
    pub fn standard() -> Pose {
        let mut r = [[0.0; 3]; BONES];
        let a = std::f64::consts::FRAC_PI_4;
        r[2] = [0.0, 0.0, a];
        r[4] = [0.0, 0.0, -a];
        Pose { rotations: r }
    }

    /// A random everyday pose: arms lowered 15°–65° and swung, elbows (≤ 60°) and knees (≤ 50°) bent, hips
    /// flexed, head turned; left and right drawn independently.
    pub(crate) fn random(rng: &mut SplitMix) -> Pose {
        let deg = std::f64::consts::PI / 180.0;
        let mut r = [[0.0; 3]; BONES];
        // Head: turn about y, nod about x.
        r[1] = [
            rng.uniform(-10.0, 10.0) * deg,
            rng.uniform(-25.0, 25.0) * deg,
            0.0,
        ];
        for (side, upper, fore, thigh, shin) in [(-1.0, 2, 3, 6, 7), (1.0, 4, 5, 8, 9)] {
            // Shoulder: lower the arm (about z; the sign follows the side) and swing it (y).
            r[upper] = [
                0.0,
                rng.uniform(-20.0, 20.0) * deg,
                -side * rng.uniform(15.0, 65.0) * deg,
            ];
            // Elbow: bend the forearm forward.
            r[fore] = [0.0, -side * rng.uniform(0.0, 60.0) * deg, 0.0];
            // Hip: flex forward/back (x) and spread a little (z).
            r[thigh] = [
                rng.uniform(-35.0, 20.0) * deg,
                0.0,
                side * rng.uniform(0.0, 10.0) * deg,
            ];
            // Knee: bend the shin backwards.
            r[shin] = [rng.uniform(0.0, 50.0) * deg, 0.0, 0.0];
        }
        Pose { rotations: r }
    }

    /// Each bone's rigid motion in world coordinates, `p ↦ R p + t`.
    pub(crate) fn bone_motions(
        &self,
        joints: &[[f64; 3]; BONES],
    ) -> [(Rotation3<f64>, Vector3<f64>); BONES] {
        let mut out = [(Rotation3::identity(), Vector3::zeros()); BONES];
        for b in 0..BONES {
            let j = Vector3::from(joints[b]);
            let local = Rotation3::new(Vector3::from(self.rotations[b]));
            // About the joint: p ↦ R (p − j) + j.
            let (r, t) = (local, j - local * j);
            out[b] = match PARENT[b] {
                None => (r, t),
                Some(p) => {
                    let (pr, pt) = out[p];
                    (pr * r, pr * t + pt)
                }
            };
        }
        out
    }
}

/// Linear blend skinning: each vertex moved by the weighted sum of its bones' motions.
pub(crate) fn skin(
    positions: &[[f64; 3]],
    weights: &[[f64; BONES]],
    motions: &[(Rotation3<f64>, Vector3<f64>); BONES],
) -> Vec<[f64; 3]> {
    positions
        .iter()
        .zip(weights)
        .map(|(p, w)| {
            let p = Vector3::from(*p);
            let mut q = Vector3::zeros();
            for (b, &wb) in w.iter().enumerate() {
                if wb != 0.0 {
                    let (r, t) = &motions[b];
                    q += wb * (r * p + t);
                }
            }
            [q.x, q.y, q.z]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn child_rotations_compose_about_the_parents_moved_joint() {
        let mut joints = [[0.0; 3]; BONES];
        joints[2] = [-1.0, 0.0, 0.0];
        joints[3] = [-2.0, 0.0, 0.0];
        let mut pose = Pose::REST;
        let q = std::f64::consts::FRAC_PI_2;
        pose.rotations[2] = [0.0, 0.0, q]; // left arm straight down
        pose.rotations[3] = [0.0, q, 0.0]; // forearm bent forward (+z)
        let m = pose.bone_motions(&joints);
        // The elbow goes to (−1, −1, 0); the forearm's far end (−3, 0, 0) to (−1, −1, 1).
        let mut w = [0.0; BONES];
        w[3] = 1.0;
        let out = skin(&[[-2.0, 0.0, 0.0], [-3.0, 0.0, 0.0]], &[w, w], &m);
        let expect = [[-1.0, -1.0, 0.0], [-1.0, -1.0, 1.0]];
        for (o, e) in out.iter().zip(expect) {
            for k in 0..3 {
                assert!((o[k] - e[k]).abs() < 1e-12, "{out:?}");
            }
        }
    }
}
