//! Functional maps, the fit, ZoomOut and the discrete optimisation against exact answers and
//! independent constructions.
#![allow(clippy::needless_range_loop)]

mod common;
use common::bodies;

use asmw_descriptor::{describe, lbo_basis, DescriptorConfig, DescriptorKind};
use asmw_match::{
    dense_map, discrete_optimisation, farthest_points, orientation_operator, zoomout, Basis,
    DiscreteOptions, FitOptions, FitProblem, FitShape, FunctionalMap, MapShape, PipelineOptions,
    Recovery, Refinement, Subsample, ZoomOutOptions,
};
use asmw_mesh::TriMesh;
use asmw_wavelet::Spectrum;
use faer::linalg::solvers::Solve;
use faer::Mat;
use proptest::prelude::*;

fn spectrum(mesh: &TriMesh, k: usize) -> Spectrum {
    lbo_basis(mesh, k, &DescriptorConfig::new(DescriptorKind::Hks)).unwrap()
}

fn basis(s: &Spectrum) -> Basis<'_> {
    Basis::new(s.values(), s.vectors().as_ref(), s.mass()).unwrap()
}

fn descriptor(mesh: &TriMesh, kind: DescriptorKind) -> Mat<f64> {
    describe(mesh, &DescriptorConfig::new(kind)).unwrap().values
}

/// The mesh mirrored through x = 0, faces rewound so that normals stay outward.
fn mirrored(mesh: &TriMesh) -> TriMesh {
    mesh.mirror_image().unwrap()
}

fn max_abs_diff(a: faer::MatRef<'_, f64>, b: faer::MatRef<'_, f64>) -> f64 {
    let mut m = 0.0f64;
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            m = m.max((a[(i, j)] - b[(i, j)]).abs());
        }
    }
    m
}

#[test]
fn identity_map_gives_c_identity_and_zoomout_keeps_it() {
    let (meshes, _) = bodies();
    let s = spectrum(&meshes[1], 40);
    let b = basis(&s);
    let n = b.vertex_count();
    let id: Vec<usize> = (0..n).collect();
    let c = FunctionalMap::from_pointwise(&id, &b, &b, 40, 40).unwrap();
    let eye = Mat::<f64>::identity(40, 40);
    assert!(max_abs_diff(c.matrix(), eye.as_ref()) < 1e-10);
    assert!(c.orthogonality_defect() < 1e-10);
    for recovery in [Recovery::Direct, Recovery::Adjoint] {
        assert_eq!(c.pointwise(&b, &b, recovery).unwrap(), id);
    }
    let opts = ZoomOutOptions {
        k_init: 10,
        step: 10,
        k_final: 40,
        ..Default::default()
    };
    let r = zoomout(&FunctionalMap::identity(10), &b, &b, &opts, None).unwrap();
    assert_eq!(r.map, id);
    assert_eq!(r.iterations, 4);
    assert!(max_abs_diff(r.fmap.matrix(), eye.as_ref()) < 1e-10);
    // Subsampled iterations keep it too.
    let samples = farthest_points(meshes[1].positions(), 400);
    let sub = Subsample {
        from: &samples,
        to: &samples,
    };
    let r = zoomout(&FunctionalMap::identity(10), &b, &b, &opts, Some(sub)).unwrap();
    assert_eq!(r.map, id);
    assert!(max_abs_diff(r.fmap.matrix(), eye.as_ref()) < 1e-8);
}

/// Between a shape and its copy scaled by 1.7 (same vertex order), the functional maps of the
/// identity either way are each other's `reversed`, and both read back the identity: the
/// areas, 2.89 apart, are accounted for.
#[test]
fn reversed_inverts_the_map_of_a_scaled_copy() {
    let (meshes, _) = bodies();
    let mesh = &meshes[1];
    let pos = mesh
        .positions()
        .iter()
        .map(|p| p.map(|c| 1.7 * c))
        .collect();
    let copy = TriMesh::new(pos, mesh.triangles().to_vec()).unwrap();
    let (s1, s2) = (spectrum(mesh, 30), spectrum(&copy, 30));
    let (b1, b2) = (basis(&s1), basis(&s2));
    assert!((b2.area() / b1.area() - 2.89).abs() < 1e-9);
    let id: Vec<usize> = (0..b1.vertex_count()).collect();
    // Functions on the copy carried to the mesh, and back.
    let forward = FunctionalMap::from_pointwise(&id, &b2, &b1, 30, 30).unwrap();
    let back = FunctionalMap::from_pointwise(&id, &b1, &b2, 30, 30).unwrap();
    let r = forward.reversed(&b2, &b1);
    assert!(max_abs_diff(r.matrix(), back.matrix()) < 1e-6);
    // The plain transpose is off by the area ratio.
    assert!(max_abs_diff(forward.transposed().matrix(), back.matrix()) > 0.1);
    for recovery in [Recovery::Direct, Recovery::Adjoint] {
        assert_eq!(forward.pointwise(&b2, &b1, recovery).unwrap(), id);
        assert_eq!(r.pointwise(&b1, &b2, recovery).unwrap(), id);
    }
}

#[test]
fn a_rigidly_moved_scaled_permuted_copy_is_matched_exactly() {
    let (meshes, _) = bodies();
    let mesh = &meshes[1];
    let n = mesh.vertex_count();
    // perm[v]: the copy's number of vertex v.
    let mut perm: Vec<usize> = (0..n).collect();
    let mut state = 99u64;
    for i in (1..n).rev() {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        perm.swap(i, (state >> 33) as usize % (i + 1));
    }
    // Rotated, moved and scaled by 1.7 (the areas differ by 2.89: every reading of a
    // functional map must account for it).
    let (ca, sa) = (0.6f64.cos(), 0.6f64.sin());
    let scale = 1.7;
    let mut pos = vec![[0.0; 3]; n];
    for (v, p) in mesh.positions().iter().enumerate() {
        pos[perm[v]] = [
            scale * (ca * p[0] - sa * p[2]) + 3.0,
            scale * p[1] - 1.0,
            scale * (sa * p[0] + ca * p[2]) + 0.5,
        ];
    }
    let tris = mesh
        .triangles()
        .iter()
        .map(|t| t.map(|v| perm[v as usize] as u32))
        .collect();
    let copy = TriMesh::new(pos, tris).unwrap();
    let (s1, s2) = (spectrum(mesh, 100), spectrum(&copy, 100));
    let (d1, d2) = (
        descriptor(mesh, DescriptorKind::Asmwd),
        descriptor(&copy, DescriptorKind::Asmwd),
    );
    let mirror = asmw_descriptor::mirror_columns(&DescriptorConfig::new(DescriptorKind::Asmwd));
    for refinement in [
        Refinement::FmapZoomOut,
        Refinement::ZoomOut,
        Refinement::Discrete,
        Refinement::Oriented,
        Refinement::BothWays,
        Refinement::Best,
    ] {
        let opts = PipelineOptions {
            refinement,
            samples: Some(800),
            ..Default::default()
        };
        let m = dense_map(
            &MapShape {
                mesh,
                basis: Some(basis(&s1)),
                descriptors: d1.as_ref(),
                mirror: Some(&mirror),
                symmetry: None,
            },
            &MapShape {
                mesh: &copy,
                basis: Some(basis(&s2)),
                descriptors: d2.as_ref(),
                mirror: Some(&mirror),
                symmetry: None,
            },
            &opts,
        )
        .unwrap();
        let wrong = (0..n).filter(|&v| m.map[v] != perm[v]).count();
        assert_eq!(
            wrong, 0,
            "{refinement:?}: {wrong} of {n} vertices mismatched"
        );
    }
}

/// E(C) as a quadratic form, recovered from energy evaluations alone (polarisation), and its
/// minimiser by a dense LU solve: an independent reference for the assembled normal equations.
fn dense_reference(p: &FitProblem, kt: usize, kf: usize) -> Mat<f64> {
    let n = kt * kf;
    let unit = |a: Option<usize>, b: Option<usize>, sa: f64| {
        let mut c = Mat::<f64>::zeros(kt, kf);
        if let Some(a) = a {
            c[(a % kt, a / kt)] += sa;
        }
        if let Some(b) = b {
            c[(b % kt, b / kt)] += 1.0;
        }
        p.energy(c.as_ref()).unwrap()
    };
    let e0 = unit(None, None, 0.0);
    let e1: Vec<f64> = (0..n).map(|a| unit(Some(a), None, 1.0)).collect();
    let mut q = Mat::<f64>::zeros(n, n);
    for a in 0..n {
        q[(a, a)] = (unit(Some(a), None, 2.0) - 2.0 * e1[a] + e0) / 2.0;
        for b in 0..a {
            let v = (unit(Some(a), Some(b), 1.0) - e1[a] - e1[b] + e0) / 2.0;
            q[(a, b)] = v;
            q[(b, a)] = v;
        }
    }
    let mut rhs = Mat::from_fn(n, 1, |a, _| (q[(a, a)] + e0 - e1[a]) / 2.0);
    q.partial_piv_lu().solve_in_place(rhs.as_mut());
    Mat::from_fn(kt, kf, |i, j| rhs[(i + j * kt, 0)])
}

#[test]
fn the_fit_equals_a_dense_reference_solve_of_the_same_energy() {
    let (meshes, _) = bodies();
    let (sa, sb) = (spectrum(&meshes[1], 8), spectrum(&meshes[2], 8));
    let (da, db) = (
        descriptor(&meshes[1], DescriptorKind::Asmwd),
        descriptor(&meshes[2], DescriptorKind::Asmwd),
    );
    let cols = [0usize, 7, 15, 23, 31, 40];
    let pick = |d: &Mat<f64>| Mat::from_fn(d.nrows(), cols.len(), |i, c| d[(i, cols[c])]);
    let (fa, fb) = (pick(&da), pick(&db));
    let (kf, kt) = (5, 4);
    let opts = FitOptions {
        k_from: kf,
        k_to: kt,
        descriptor_weight: 1.0,
        laplacian_weight: 0.05,
        commutativity_weight: 0.2,
        orientation_weight: 0.3,
    };
    let from = FitShape {
        basis: basis(&sa),
        descriptors: fa.as_ref(),
        mesh: Some(&meshes[1]),
    };
    let to = FitShape {
        basis: basis(&sb),
        descriptors: fb.as_ref(),
        mesh: Some(&meshes[2]),
    };
    let problem = FitProblem::new(&from, &to, &opts).unwrap();
    let terms = problem
        .energy_terms(Mat::<f64>::identity(kt, kf).as_ref())
        .unwrap();
    assert!(
        terms.iter().all(|&t| t > 0.0),
        "every term active: {terms:?}"
    );
    let c = problem.solve().unwrap();
    let reference = dense_reference(&problem, kt, kf);
    let scale = max_abs_diff(reference.as_ref(), Mat::<f64>::zeros(kt, kf).as_ref());
    let diff = max_abs_diff(c.matrix(), reference.as_ref());
    assert!(
        diff < 1e-7 * scale,
        "fit vs reference: {diff:.3e} (scale {scale:.3e})"
    );
    // And it is the minimum: every coordinate step raises the energy.
    let e = problem.energy(c.matrix()).unwrap();
    for a in 0..kt * kf {
        for h in [1e-3, -1e-3] {
            let mut m = c.matrix().to_owned();
            m[(a % kt, a / kt)] += h;
            assert!(problem.energy(m.as_ref()).unwrap() > e);
        }
    }
}

#[test]
fn the_orientation_term_changes_sign_under_a_reflection() {
    let (meshes, _) = bodies();
    let mesh = &meshes[1];
    let mirror = mirrored(mesh);
    // The reflection keeps the metric, so one eigenbasis serves both.
    let s = spectrum(mesh, 20);
    let b = basis(&s);
    let f: Vec<f64> = mesh
        .positions()
        .iter()
        .map(|p| p[1] + 0.3 * p[0] * p[2])
        .collect();
    let o = orientation_operator(mesh, &b, &f, 20).unwrap();
    let om = orientation_operator(&mirror, &b, &f, 20).unwrap();
    let scale = max_abs_diff(o.as_ref(), Mat::<f64>::zeros(20, 20).as_ref());
    assert!(scale > 1e-3, "the operator is not trivial");
    let neg = Mat::from_fn(20, 20, |i, j| -om[(i, j)]);
    assert!(max_abs_diff(o.as_ref(), neg.as_ref()) < 1e-9 * scale);
    // In the fit: the identity onto the shape itself costs no orientation energy, onto its
    // mirror image it does.
    let d = descriptor(mesh, DescriptorKind::Hks);
    let (own_side, mirror_side) = (
        FitShape {
            basis: b,
            descriptors: d.as_ref(),
            mesh: Some(mesh),
        },
        FitShape {
            basis: b,
            descriptors: d.as_ref(),
            mesh: Some(&mirror),
        },
    );
    let opts = FitOptions {
        k_from: 20,
        k_to: 20,
        orientation_weight: 1.0,
        ..Default::default()
    };
    let eye = Mat::<f64>::identity(20, 20);
    let own = FitProblem::new(&own_side, &own_side, &opts).unwrap();
    let flipped = FitProblem::new(&own_side, &mirror_side, &opts).unwrap();
    let e_own = own.energy_terms(eye.as_ref()).unwrap()[3];
    let e_flip = flipped.energy_terms(eye.as_ref()).unwrap()[3];
    assert!(
        e_own < 1e-20 && e_flip > 1e-3,
        "{e_own:.3e} vs {e_flip:.3e}"
    );
}

#[test]
fn the_bijectivity_term_lowers_the_composition_defect() {
    let (meshes, _) = bodies();
    let (sa, sb) = (spectrum(&meshes[1], 40), spectrum(&meshes[2], 40));
    let (da, db) = (
        descriptor(&meshes[1], DescriptorKind::Asmwd),
        descriptor(&meshes[2], DescriptorKind::Asmwd),
    );
    let init = asmw_match::nearest_neighbours(da.as_ref(), db.as_ref()).unwrap();
    let schedule = ZoomOutOptions {
        k_init: 10,
        step: 10,
        k_final: 40,
        ..Default::default()
    };
    let defect = |w: f64| {
        let r = discrete_optimisation(
            &init,
            (da.as_ref(), &basis(&sa)),
            (db.as_ref(), &basis(&sb)),
            &schedule,
            &DiscreteOptions {
                bijectivity_weight: w,
                ..Default::default()
            },
            None,
        )
        .unwrap();
        let prod = r.fmap.matrix() * r.reverse_fmap.matrix();
        let eye = Mat::<f64>::identity(prod.nrows(), prod.ncols());
        (prod - eye).norm_l2()
    };
    let (without, with) = (defect(0.0), defect(1.0));
    assert!(
        with < without,
        "||C_ST C_TS - I||: {with:.4} with the term, {without:.4} without"
    );
}

/// Fraction of source vertices whose image is nearer (in space) the direct truth than the
/// mirror one.
fn direct_fraction(map: &[usize], target: &TriMesh, direct: &[usize], mirror: &[usize]) -> f64 {
    let p = target.positions();
    let d = |a: usize, b: usize| (0..3).map(|c| (p[a][c] - p[b][c]).powi(2)).sum::<f64>();
    let hits = (0..map.len())
        .filter(|&v| d(map[v], direct[v]) < d(map[v], mirror[v]))
        .count();
    hits as f64 / map.len() as f64
}

#[test]
fn the_asmwd_pipeline_finds_the_direct_map_onto_a_mirrored_pose() {
    // The mirror-symmetric body in its symmetric pose, and the mirror image of the body in
    // another pose. Vertex v (say on the left hand) of the posed body lands on the right hand of
    // its mirror image, where the left hand is sym[v]: the direct map is v → sym[v], the mirror
    // map v → v, and from the symmetric pose both are equally isometric — only orientation
    // tells them apart.
    let (meshes, sym) = bodies();
    let body = &meshes[0];
    let n = body.vertex_count();
    let identity: Vec<usize> = (0..n).collect();
    let s1 = spectrum(body, 100);
    for pose in [1, 2] {
        let mirror = mirrored(&meshes[pose]);
        let s2 = spectrum(&mirror, 100);
        let run = |kind: DescriptorKind| {
            let (d1, d2) = (descriptor(body, kind), descriptor(&mirror, kind));
            let columns = asmw_descriptor::mirror_columns(&DescriptorConfig::new(kind));
            let m = dense_map(
                &MapShape {
                    mesh: body,
                    basis: Some(basis(&s1)),
                    descriptors: d1.as_ref(),
                    mirror: Some(&columns),
                    symmetry: None,
                },
                &MapShape {
                    mesh: &mirror,
                    basis: Some(basis(&s2)),
                    descriptors: d2.as_ref(),
                    mirror: Some(&columns),
                    symmetry: None,
                },
                &PipelineOptions {
                    samples: Some(800),
                    ..Default::default()
                },
            )
            .unwrap();
            direct_fraction(&m.map, &mirror, &sym, &identity)
        };
        let ours = run(DescriptorKind::Asmwd);
        let theirs = run(DescriptorKind::Wks);
        eprintln!(
            "pose {pose}: nearer the direct map than the mirror one for {ours:.3} of vertices with ASMWD, {theirs:.3} with WKS"
        );
        // The midline vertices (sym[v] = v or next to it) cannot be nearer either: 3 % here.
        assert!(ours > 0.95, "pose {pose}: ASMWD pipeline only {ours:.3}");
    }
}

/// The cotangent Laplacian's whole spectrum of a small mesh (dense solve): every function is in
/// the span, so a permutation goes to an orthogonal functional map and back exactly.
fn full_basis(mesh: &TriMesh) -> (Vec<f64>, Mat<f64>, Vec<f64>) {
    use asmw_mesh::{CurvatureFrames, CurvatureOptions, VertexAreas};
    use asmw_operator::{Albo, AlboAssembler, MassMatrix};
    let frames = CurvatureFrames::compute(mesh, &CurvatureOptions::default());
    let b = AlboAssembler::new(mesh, &frames)
        .unwrap()
        .stiffness(&Albo::new(0.0, 0.0).unwrap());
    let mass = MassMatrix::new(mesh, VertexAreas::MixedVoronoi);
    let (values, vectors) = asmw_eigs::dense_generalized(
        b.as_faer(),
        &asmw_eigs::Mass::Diagonal(mass.diagonal()),
        faer::Par::Seq,
    )
    .unwrap();
    (values, vectors, mass.diagonal().to_vec())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Pointwise → functional → pointwise is exact for any map in a complete basis read
    /// through the adjoint (`Φ_to C = Π Φ_from` exactly), and for a permutation the functional
    /// map carries the mass-weighted norm: `‖C x‖² = Σ M_to (Φ_from x)[perm]²`.
    #[test]
    fn a_map_survives_the_round_trip(seed in 0u64..1_000_000, collapse in 0usize..3) {
        let mesh = asmw_mesh::primitives::ellipsoid(1.0, 0.8, 0.6, 1).unwrap();
        let (values, vectors, mass) = full_basis(&mesh);
        let b = Basis::new(&values, vectors.as_ref(), &mass).unwrap();
        let n = b.vertex_count();
        let mut map: Vec<usize> = (0..n).collect();
        let mut state = seed;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 33) as usize
        };
        for i in (1..n).rev() {
            let j = next() % (i + 1);
            map.swap(i, j);
        }
        // Some maps are not bijective: a few vertices share a target.
        for _ in 0..collapse * 5 {
            let (i, j) = (next() % n, next() % n);
            map[i] = map[j];
        }
        let c = FunctionalMap::from_pointwise(&map, &b, &b, n, n).unwrap();
        prop_assert_eq!(c.pointwise(&b, &b, Recovery::Adjoint).unwrap(), map.clone());
        if collapse == 0 {
            let x: Vec<f64> = (0..n).map(|i| ((i * 7 + 3) % 11) as f64 - 5.0).collect();
            let cx: f64 = (0..n).map(|i| (0..n).map(|j| c.matrix()[(i, j)] * x[j]).sum::<f64>().powi(2)).sum();
            let fx: Vec<f64> = (0..n).map(|v| (0..n).map(|j| vectors[(v, j)] * x[j]).sum()).collect();
            let want: f64 = (0..n).map(|v| mass[v] * fx[map[v]].powi(2)).sum();
            prop_assert!((cx - want).abs() < 1e-9 * want);
        }
    }
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let (meshes, _) = bodies();
    let s = spectrum(&meshes[1], 20);
    let b = basis(&s);
    let n = b.vertex_count();
    // Bases that lie about their sizes or values.
    assert!(Basis::new(&s.values()[..19], s.vectors().as_ref(), s.mass()).is_err());
    let bad_mass: Vec<f64> = s.mass().iter().map(|_| -1.0).collect();
    assert!(Basis::new(s.values(), s.vectors().as_ref(), &bad_mass).is_err());
    let nan = Mat::from_fn(n, 20, |i, j| if i == 3 && j == 2 { f64::NAN } else { 0.0 });
    assert!(Basis::new(s.values(), nan.as_ref(), s.mass()).is_err());
    // Maps out of range or of the wrong length, sizes beyond the basis.
    let mut map: Vec<usize> = (0..n).collect();
    assert!(FunctionalMap::from_pointwise(&map[..n - 1], &b, &b, 10, 10).is_err());
    assert!(FunctionalMap::from_pointwise(&map, &b, &b, 21, 10).is_err());
    map[5] = n;
    assert!(FunctionalMap::from_pointwise(&map, &b, &b, 10, 10).is_err());
    assert!(FunctionalMap::identity(30)
        .pointwise(&b, &b, Recovery::Direct)
        .is_err());
    let bad = ZoomOutOptions {
        step: 0,
        ..Default::default()
    };
    assert!(zoomout(&FunctionalMap::identity(20), &b, &b, &bad, None).is_err());
    // Descriptors that do not fit the mesh, a fit with a negative weight.
    let d = descriptor(&meshes[1], DescriptorKind::Hks);
    let short = d.as_ref().subrows(0, n - 1);
    let shape = MapShape {
        mesh: &meshes[1],
        basis: Some(b),
        descriptors: short,
        mirror: None,
        symmetry: None,
    };
    assert!(dense_map(&shape, &shape, &PipelineOptions::default()).is_err());
    let fs = FitShape {
        basis: b,
        descriptors: d.as_ref(),
        mesh: None,
    };
    let neg = FitOptions {
        k_from: 10,
        k_to: 10,
        laplacian_weight: -1.0,
        ..Default::default()
    };
    assert!(FitProblem::new(&fs, &fs, &neg).is_err());
    let orient = FitOptions {
        k_from: 10,
        k_to: 10,
        orientation_weight: 1.0,
        ..Default::default()
    };
    assert!(
        FitProblem::new(&fs, &fs, &orient).is_err(),
        "orientation needs meshes"
    );
    // No basis for a refinement that needs one.
    let no_basis = MapShape {
        mesh: &meshes[1],
        basis: None,
        descriptors: d.as_ref(),
        mirror: None,
        symmetry: None,
    };
    assert!(dense_map(&no_basis, &no_basis, &PipelineOptions::default()).is_err());
}

/// Two poses of one body (same connectivity, so the true map is v → v, with bases computed
/// apart): the orientation term, relative to the others, costs the true map far less than the
/// map composed with the left-right symmetry, which reverses orientation.
#[test]
fn the_orientation_term_prefers_the_true_map_to_its_mirror() {
    let (meshes, sym) = bodies();
    let (sa, sb) = (spectrum(&meshes[1], 30), spectrum(&meshes[2], 30));
    let (ba, bb) = (basis(&sa), basis(&sb));
    let (da, db) = (
        descriptor(&meshes[1], DescriptorKind::Asmwd),
        descriptor(&meshes[2], DescriptorKind::Asmwd),
    );
    let id: Vec<usize> = (0..ba.vertex_count()).collect();
    // from = pose 2, to = pose 1.
    let c_true = FunctionalMap::from_pointwise(&id, &bb, &ba, 30, 30).unwrap();
    let c_sym = FunctionalMap::from_pointwise(&sym, &bb, &ba, 30, 30).unwrap();
    let problem = |w: f64| {
        FitProblem::new(
            &FitShape {
                basis: bb,
                descriptors: db.as_ref(),
                mesh: Some(&meshes[2]),
            },
            &FitShape {
                basis: ba,
                descriptors: da.as_ref(),
                mesh: Some(&meshes[1]),
            },
            &FitOptions {
                k_from: 30,
                k_to: 30,
                orientation_weight: w,
                ..Default::default()
            },
        )
        .unwrap()
    };
    let p = problem(1.0);
    let (e_true, e_sym) = (
        p.energy_terms(c_true.matrix()).unwrap()[3],
        p.energy_terms(c_sym.matrix()).unwrap()[3],
    );
    assert!(
        10.0 * e_true < e_sym,
        "true {e_true:.3e}, mirror {e_sym:.3e}"
    );
    // The weight is relative: at the identity matrix the orientation term is w times the rest.
    let eye = Mat::<f64>::identity(30, 30);
    for w in [1e-3, 1.0] {
        let e = problem(w).energy_terms(eye.as_ref()).unwrap();
        let rest: f64 = e[..3].iter().sum();
        assert!((e[3] - w * rest).abs() < 1e-9 * rest, "{e:?} at w = {w}");
    }
}

/// The map score's stretch: 1 for the identity and for a scaled copy (scale invariance), above
/// 1 for a map torn in two (half the body sent to its mirror side), and a bad map is refused.
#[test]
fn stretch_is_one_for_an_isometry_and_grows_for_a_torn_map() {
    let (meshes, sym) = bodies();
    let mesh = &meshes[1];
    let d = descriptor(mesh, DescriptorKind::Hks);
    let scaled = TriMesh::new(
        mesh.positions()
            .iter()
            .map(|p| [3.0 * p[0], 3.0 * p[1], 3.0 * p[2]])
            .collect(),
        mesh.triangles().to_vec(),
    )
    .unwrap();
    fn side<'a>(mesh: &'a TriMesh, descriptors: faer::MatRef<'a, f64>) -> MapShape<'a> {
        MapShape {
            mesh,
            basis: None,
            descriptors,
            mirror: None,
            symmetry: None,
        }
    }
    let side = |m| side(m, d.as_ref());
    let n = mesh.vertex_count();
    let id: Vec<usize> = (0..n).collect();
    let s_id = asmw_match::stretch(&side(mesh), &side(&scaled), &id).unwrap();
    assert!((s_id - 1.0).abs() < 1e-12, "{s_id}");
    // The whole mirror map is an isometry too; a map that is the identity below mid-height and
    // the mirror above tears the body there.
    let s_sym = asmw_match::stretch(&side(mesh), &side(mesh), &sym).unwrap();
    assert!((s_sym - 1.0).abs() < 0.05, "{s_sym}");
    let mid = mesh.positions().iter().map(|p| p[1]).sum::<f64>() / n as f64;
    let torn: Vec<usize> = (0..n)
        .map(|v| {
            if mesh.positions()[v][1] > mid {
                sym[v]
            } else {
                v
            }
        })
        .collect();
    let s_torn = asmw_match::stretch(&side(mesh), &side(mesh), &torn).unwrap();
    assert!(s_torn > 1.2, "{s_torn}");
    assert!(asmw_match::stretch(&side(mesh), &side(mesh), &id[1..]).is_err());
    assert!(asmw_match::stretch(&side(mesh), &side(mesh), &vec![n; n]).is_err());
}
