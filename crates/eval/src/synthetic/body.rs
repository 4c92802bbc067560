//! The human-like control cage: a box torso with extruded legs, arms and head, built from a
//! subject's [`Proportions`] with one fixed connectivity, mirror-symmetric about the plane x = 0.
//! Every cage vertex carries its skinning weights over the [`Bone`]s.

use super::subdivision::QuadMesh;
use super::SplitMix;

/// The skeleton's bones; the discriminant indexes weight vectors and joint arrays.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bone {
    /// The root: pelvis, belly and chest.
    Torso = 0,
    /// Neck and head.
    Head,
    /// Left upper arm (x < 0).
    UpperArmLeft,
    /// Left forearm and hand.
    ForearmLeft,
    /// Right upper arm (x > 0).
    UpperArmRight,
    /// Right forearm and hand.
    ForearmRight,
    /// Left thigh.
    ThighLeft,
    /// Left shin and foot.
    ShinLeft,
    /// Right thigh.
    ThighRight,
    /// Right shin and foot.
    ShinRight,
}

/// Number of bones.
pub const BONES: usize = 10;

/// Each bone's parent (the torso is the root).
pub(crate) const PARENT: [Option<usize>; BONES] = [
    None,
    Some(0),
    Some(0),
    Some(2),
    Some(0),
    Some(4),
    Some(0),
    Some(6),
    Some(0),
    Some(8),
];

/// A subject's body proportions; every factor is 1 on the template (belly 0.5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Proportions {
    /// Torso and head height.
    pub height: f64,
    /// Shoulder width.
    pub shoulders: f64,
    /// Hip width.
    pub hips: f64,
    /// Front-to-back depth of the torso.
    pub depth: f64,
    /// Belly bulge in [0, 1.5].
    pub belly: f64,
    /// Arm length.
    pub arm_length: f64,
    /// Leg length.
    pub leg_length: f64,
    /// Thickness of arms and legs.
    pub girth: f64,
    /// Head size.
    pub head: f64,
}

impl Proportions {
    /// The template subject (mirror-symmetric like every subject).
    pub const TEMPLATE: Proportions = Proportions {
        height: 1.0,
        shoulders: 1.0,
        hips: 1.0,
        depth: 1.0,
        belly: 0.5,
        arm_length: 1.0,
        leg_length: 1.0,
        girth: 1.0,
        head: 1.0,
    };

    /// A random subject: each factor uniform in a human-plausible range.
    pub(crate) fn random(rng: &mut SplitMix) -> Proportions {
        Proportions {
            height: rng.uniform(0.88, 1.12),
            shoulders: rng.uniform(0.8, 1.25),
            hips: rng.uniform(0.85, 1.2),
            depth: rng.uniform(0.75, 1.35),
            belly: rng.uniform(0.0, 1.5),
            arm_length: rng.uniform(0.85, 1.15),
            leg_length: rng.uniform(0.85, 1.15),
            girth: rng.uniform(0.7, 1.4),
            head: rng.uniform(0.9, 1.1),
        }
    }
}

/// The cage of one subject and its skeleton's joints (rest pose, arms stretched sideways).
pub(crate) struct Cage {
    /// Positions then the `BONES` weights, per vertex.
    pub mesh: QuadMesh,
    /// Each bone's joint (its rotation centre).
    pub joints: [[f64; 3]; BONES],
}

struct Builder {
    attrs: Vec<f64>,
    quads: Vec<[usize; 4]>,
}

const DIM: usize = 3 + BONES;

fn weights(pairs: &[(Bone, f64)]) -> [f64; BONES] {
    let mut w = [0.0; BONES];
    for &(b, x) in pairs {
        w[b as usize] += x;
    }
    w
}

impl Builder {
    fn position(&self, v: usize) -> [f64; 3] {
        [
            self.attrs[v * DIM],
            self.attrs[v * DIM + 1],
            self.attrs[v * DIM + 2],
        ]
    }

    fn add(&mut self, p: [f64; 3], w: &[f64; BONES]) -> usize {
        self.attrs.extend(p);
        self.attrs.extend(w);
        self.attrs.len() / DIM - 1
    }

    fn centroid(&self, faces: &[usize]) -> [f64; 3] {
        let mut c = [0.0; 3];
        for &f in faces {
            for &v in &self.quads[f] {
                let p = self.position(v);
                for k in 0..3 {
                    c[k] += p[k] / (4 * faces.len()) as f64;
                }
            }
        }
        c
    }

    /// The face whose centroid is nearest `p` (cage faces are far apart; no ties).
    fn face_near(&self, p: [f64; 3]) -> usize {
        (0..self.quads.len())
            .min_by(|&a, &b| {
                let d = |f: usize| {
                    let c = self.centroid(&[f]);
                    (0..3).map(|k| (c[k] - p[k]).powi(2)).sum::<f64>()
                };
                d(a).total_cmp(&d(b))
            })
            .expect("the cage has faces")
    }

    /// Extrudes a region of faces to a new ring centred at `centre` with the given half extents
    /// (an axis along which the region is flat keeps its zero extent), weighted `w`. Returns the
    /// region's new (cap) faces.
    fn extrude(
        &mut self,
        region: &[usize],
        centre: [f64; 3],
        half: [f64; 3],
        w: [f64; BONES],
    ) -> Vec<usize> {
        let c = self.centroid(region);
        let mut verts: Vec<usize> = region.iter().flat_map(|&f| self.quads[f]).collect();
        verts.sort_unstable();
        verts.dedup();
        let mut extent = [0.0f64; 3];
        for &v in &verts {
            let p = self.position(v);
            for k in 0..3 {
                extent[k] = extent[k].max((p[k] - c[k]).abs());
            }
        }
        let mut new_of = std::collections::HashMap::new();
        for &v in &verts {
            let p = self.position(v);
            let q: [f64; 3] = std::array::from_fn(|k| {
                let ratio = if extent[k] > 1e-12 {
                    half[k] / extent[k]
                } else {
                    1.0
                };
                centre[k] + ratio * (p[k] - c[k])
            });
            new_of.insert(v, self.add(q, &w));
        }
        // Directed boundary edges of the region (their reverse is not in the region).
        let directed: Vec<(usize, usize)> = region
            .iter()
            .flat_map(|&f| {
                let q = self.quads[f];
                (0..4).map(move |i| (q[i], q[(i + 1) % 4]))
            })
            .collect();
        for &(a, b) in &directed {
            if !directed.contains(&(b, a)) {
                self.quads.push([a, b, new_of[&b], new_of[&a]]);
            }
        }
        for &f in region {
            let q = self.quads[f];
            self.quads[f] = q.map(|v| new_of[&v]);
        }
        region.to_vec()
    }
}

/// Builds the cage of a subject.
pub(crate) fn cage(p: &Proportions) -> Cage {
    let mut b = Builder {
        attrs: Vec::new(),
        quads: Vec::new(),
    };
    let torso_w = weights(&[(Bone::Torso, 1.0)]);
    // Torso: a 4 × 2 × 1 box (columns in x, rows in y, one layer in z) whose x = 0 column keeps
    // cage vertices on the mirror plane, so no face is its own mirror image.
    let leg = 0.88 * p.leg_length;
    let rows = [leg, leg + 0.27 * p.height, leg + 0.55 * p.height];
    let half_w = [
        0.17 * p.hips,
        0.155 * (p.hips + p.shoulders) / 2.0,
        0.19 * p.shoulders,
    ];
    let dz = 0.11 * p.depth;
    let mut index = std::collections::HashMap::new();
    let mut vertex = |b: &mut Builder, i: usize, j: usize, k: usize| -> usize {
        *index.entry((i, j, k)).or_insert_with(|| {
            let x = half_w[j] * (i as f64 / 2.0 - 1.0);
            let mut z = if k == 0 { -dz } else { dz };
            if k == 1 && j == 1 && (1..=3).contains(&i) {
                z += 0.03 * p.belly * if i == 2 { 1.0 } else { 0.7 };
            }
            b.add([x, rows[j], z], &torso_w)
        })
    };
    // Outward counter-clockwise quads per side, from grid steps along (u, v) with u × v = n.
    for i in 0..4 {
        for j in 0..2 {
            // +z (front): u = x, v = y; −z (back): u = y, v = x.
            let q = [
                vertex(&mut b, i, j, 1),
                vertex(&mut b, i + 1, j, 1),
                vertex(&mut b, i + 1, j + 1, 1),
                vertex(&mut b, i, j + 1, 1),
            ];
            b.quads.push(q);
            let q = [
                vertex(&mut b, i, j, 0),
                vertex(&mut b, i, j + 1, 0),
                vertex(&mut b, i + 1, j + 1, 0),
                vertex(&mut b, i + 1, j, 0),
            ];
            b.quads.push(q);
        }
        // −y (bottom): u = x, v = z; +y (top): u = z, v = x.
        let q = [
            vertex(&mut b, i, 0, 0),
            vertex(&mut b, i + 1, 0, 0),
            vertex(&mut b, i + 1, 0, 1),
            vertex(&mut b, i, 0, 1),
        ];
        b.quads.push(q);
        let q = [
            vertex(&mut b, i, 2, 0),
            vertex(&mut b, i, 2, 1),
            vertex(&mut b, i + 1, 2, 1),
            vertex(&mut b, i + 1, 2, 0),
        ];
        b.quads.push(q);
    }
    for j in 0..2 {
        // −x: u = z, v = y; +x: u = y, v = z.
        let q = [
            vertex(&mut b, 0, j, 0),
            vertex(&mut b, 0, j, 1),
            vertex(&mut b, 0, j + 1, 1),
            vertex(&mut b, 0, j + 1, 0),
        ];
        b.quads.push(q);
        let q = [
            vertex(&mut b, 4, j, 0),
            vertex(&mut b, 4, j + 1, 0),
            vertex(&mut b, 4, j + 1, 1),
            vertex(&mut b, 4, j, 1),
        ];
        b.quads.push(q);
    }
    let mut joints = [[0.0; 3]; BONES];
    let g = p.girth;
    for (side, (thigh, shin, upper, fore)) in [
        (
            -1.0,
            (
                Bone::ThighLeft,
                Bone::ShinLeft,
                Bone::UpperArmLeft,
                Bone::ForearmLeft,
            ),
        ),
        (
            1.0,
            (
                Bone::ThighRight,
                Bone::ShinRight,
                Bone::UpperArmRight,
                Bone::ForearmRight,
            ),
        ),
    ] {
        // Leg: from the outer bottom face of the torso.
        let hx = side * 0.75 * half_w[0];
        let mut region = vec![b.face_near([hx, rows[0], 0.0])];
        let knee = [side * 0.1 * p.hips.sqrt(), 0.5 * leg, 0.0];
        joints[thigh as usize] = [hx, leg - 0.04, 0.0];
        joints[shin as usize] = knee;
        let rings = [
            (
                [hx, leg - 0.07, 0.0],
                [0.08 * g, 0.0, 0.085 * g],
                weights(&[(Bone::Torso, 0.5), (thigh, 0.5)]),
            ),
            (
                knee,
                [0.055 * g, 0.0, 0.055 * g],
                weights(&[(thigh, 0.5), (shin, 0.5)]),
            ),
            (
                [knee[0], 0.08 * leg, -0.01],
                [0.035 * g, 0.0, 0.04 * g],
                weights(&[(shin, 1.0)]),
            ),
            (
                [knee[0], 0.0, 0.05],
                [0.035 * g, 0.0, 0.09],
                weights(&[(shin, 1.0)]),
            ),
        ];
        for (c, h, w) in rings {
            region = b.extrude(&region, c, h, w);
        }
        // Arm: from the upper side face, stretched sideways.
        let ay = rows[2] - 0.07 * p.height;
        let mut region = vec![b.face_near([side * half_w[2], (rows[1] + rows[2]) / 2.0, 0.0])];
        let shoulder_x = side * (half_w[2] + 0.06);
        let elbow = [side * (half_w[2] + 0.06 + 0.28 * p.arm_length), ay, 0.0];
        joints[upper as usize] = [side * (half_w[2] + 0.02), ay, 0.0];
        joints[fore as usize] = elbow;
        let rings = [
            (
                [shoulder_x, ay, 0.0],
                [0.0, 0.06 * g, 0.06 * g],
                weights(&[(Bone::Torso, 0.5), (upper, 0.5)]),
            ),
            (
                elbow,
                [0.0, 0.042 * g, 0.042 * g],
                weights(&[(upper, 0.5), (fore, 0.5)]),
            ),
            (
                [elbow[0] + side * 0.36 * p.arm_length, ay, 0.0],
                [0.0, 0.02 * g, 0.05 * g],
                weights(&[(fore, 1.0)]),
            ),
        ];
        for (c, h, w) in rings {
            region = b.extrude(&region, c, h, w);
        }
    }
    // Neck and head from the two middle top faces.
    let top = rows[2];
    let mut region = vec![
        b.face_near([-0.25 * half_w[2], top, 0.0]),
        b.face_near([0.25 * half_w[2], top, 0.0]),
    ];
    let neck = [0.0, top + 0.06 * p.height, 0.0];
    joints[Bone::Head as usize] = [0.0, top + 0.03 * p.height, 0.0];
    let h = p.head;
    let rings = [
        (
            neck,
            [0.05, 0.0, 0.05],
            weights(&[(Bone::Torso, 0.5), (Bone::Head, 0.5)]),
        ),
        (
            [0.0, top + 0.14 * p.height, 0.01],
            [0.085 * h, 0.0, 0.095 * h],
            weights(&[(Bone::Head, 1.0)]),
        ),
        (
            [0.0, top + 0.14 * p.height + 0.17 * h, 0.0],
            [0.06 * h, 0.0, 0.07 * h],
            weights(&[(Bone::Head, 1.0)]),
        ),
    ];
    for (c, hh, w) in rings {
        region = b.extrude(&region, c, hh, w);
    }
    Cage {
        mesh: QuadMesh {
            attrs: b.attrs,
            dim: DIM,
            quads: b.quads,
        },
        joints,
    }
}
