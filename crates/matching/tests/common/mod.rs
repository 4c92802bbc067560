//! Shapes shared by the matching tests.
#![allow(dead_code)]

use asmw_descriptor::{describe, lbo_basis, mirror_columns, DescriptorConfig, DescriptorKind};
use asmw_eval::synthetic::{SyntheticCollection, SyntheticOptions};
use asmw_match::{Basis, MapShape};
use asmw_mesh::TriMesh;
use asmw_wavelet::Spectrum;
use faer::Mat;

/// Subject 0 of the synthetic collection at 1634 vertices in poses 0..3 (pose 0 symmetric),
/// and its symmetry map.
pub fn bodies() -> (Vec<TriMesh>, Vec<usize>) {
    let c = SyntheticCollection::generate(&SyntheticOptions {
        subjects: 1,
        poses: 3,
        levels: 2,
        ..Default::default()
    })
    .unwrap();
    (c.shapes.into_iter().map(|s| s.mesh).collect(), c.symmetry)
}

/// A body with its basis and ASMWD.
pub struct Side {
    pub mesh: TriMesh,
    pub spectrum: Spectrum,
    pub descriptors: Mat<f64>,
    pub mirror: Vec<usize>,
}

impl Side {
    pub fn new(mesh: TriMesh) -> Self {
        let cfg = DescriptorConfig::new(DescriptorKind::Asmwd);
        Side {
            spectrum: lbo_basis(&mesh, 100, &cfg).unwrap(),
            descriptors: describe(&mesh, &cfg).unwrap().values,
            mirror: mirror_columns(&cfg),
            mesh,
        }
    }

    pub fn basis(&self) -> Basis<'_> {
        let s = &self.spectrum;
        Basis::new(s.values(), s.vectors().as_ref(), s.mass()).unwrap()
    }

    pub fn shape(&self) -> MapShape<'_> {
        MapShape {
            mesh: &self.mesh,
            basis: Some(self.basis()),
            descriptors: self.descriptors.as_ref(),
            mirror: Some(&self.mirror),
            symmetry: None,
        }
    }
}

/// Mean Euclidean distance between `map[v]` and `truth[v]` on `mesh`, over √area.
pub fn error(mesh: &TriMesh, map: &[usize], truth: &[usize]) -> f64 {
    asmw_match::maps_apart(mesh, map, truth)
}

/// Body 1 matched onto itself with `opts`: the kept map and each named candidate must be the
/// identity (an opinion asked must not spoil a map it cannot improve).
pub fn matched_onto_itself(opts: &asmw_match::PipelineOptions, opinions: &[&str]) {
    let (meshes, _) = bodies();
    let side = Side::new(meshes[1].clone());
    let s = side.shape();
    let m = asmw_match::dense_map(&s, &s, opts).unwrap();
    let identity: Vec<usize> = (0..side.mesh.vertex_count()).collect();
    assert_eq!(error(&side.mesh, &m.map, &identity), 0.0);
    for name in opinions {
        let opinion = m.candidates.iter().find(|c| c.name == *name).unwrap();
        assert_eq!(opinion.map, identity, "{name}");
    }
}

/// The errors of a pair of bodies' kept map and of one opinion's against the identity (the
/// bodies share their vertex numbering), printed with the kept candidate's name; the kept
/// map must be below 0.02.
pub fn kept_and_opinion_errors(
    target: &TriMesh,
    kept: &asmw_match::DenseMap,
    opinion: &[usize],
    what: &str,
) -> (f64, f64) {
    let identity: Vec<usize> = (0..kept.map.len()).collect();
    let (k, o) = (
        error(target, &kept.map, &identity),
        error(target, opinion, &identity),
    );
    eprintln!("kept {k:.4} ({}), {what} {o:.4}", kept.candidates[0].name);
    assert!(k < 0.02, "{k}");
    (k, o)
}

/// `both-ways` with both directions on every pair (no map trusted alone: tests/trust.rs), on
/// 800 samples, and none of its opinions (second fit, nearest neighbours, discrete
/// optimisation) nor the joint choice: each opinion's tests switch on the one they are about.
pub fn both_ways_alone() -> asmw_match::PipelineOptions {
    asmw_match::PipelineOptions {
        refinement: asmw_match::Refinement::BothWays,
        samples: Some(800),
        trust: 0.0,
        second_fit: asmw_match::SecondFit::OFF,
        nearest_opinion: false,
        discrete_opinion: false,
        joint_choice: false,
        ..Default::default()
    }
}
