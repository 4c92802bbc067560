//! Mutated and truncated fixtures: the readers and repair return `Ok` or an error, never panic,
//! and whatever loads gives finite curvature frames.

use asmw_mesh::io::{self, Format};
use asmw_mesh::{CurvatureFrames, CurvatureOptions, RepairOptions};
use proptest::prelude::*;

const FIXTURES: [(&str, Format); 8] = [
    ("cube_quads_comments.off", Format::Off),
    ("tetra_coff.off", Format::Off),
    ("needs_repair.off", Format::Off),
    ("cube_quads.obj", Format::Obj),
    ("tetra_ascii.ply", Format::Ply),
    ("tetra_le.ply", Format::Ply),
    ("tetra_be.ply", Format::Ply),
    ("tetra_be_ushort.ply", Format::Ply),
];

fn read(name: &str) -> Vec<u8> {
    std::fs::read(
        std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../fixtures")
            .join(name),
    )
    .unwrap()
}

fn exercise(bytes: &[u8], format: Format) {
    if let Ok(raw) = io::parse(bytes, format) {
        for allow in [false, true] {
            let opts = RepairOptions {
                allow_non_manifold: allow,
                ..Default::default()
            };
            if let Ok(r) = raw.repair(&opts) {
                let frames = CurvatureFrames::compute(&r.mesh, &CurvatureOptions::default());
                for f in 0..frames.len() {
                    assert!(frames.frame(f).iter().all(|x| x.is_finite()));
                }
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn mutated_fixtures_never_panic(
        which in 0usize..FIXTURES.len(),
        edits in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 0..6),
        cut in any::<prop::sample::Index>(),
        do_cut in any::<bool>(),
    ) {
        let (name, format) = FIXTURES[which];
        let mut bytes = read(name);
        for (at, b) in edits {
            let i = at.index(bytes.len());
            bytes[i] = b;
        }
        if do_cut {
            bytes.truncate(cut.index(bytes.len() + 1));
        }
        exercise(&bytes, format);
    }

    #[test]
    fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..300), f in 0usize..3) {
        exercise(&bytes, [Format::Off, Format::Obj, Format::Ply][f]);
    }
}

/// The fuzzers' corpus (fixtures/fuzz/<target>/, see fuzz/README.md), replayed on every test
/// run exactly as the fuzz targets run it.
#[test]
fn fuzz_corpus_replays_without_panics() {
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/fuzz");
    let mut replayed = 0;
    // The corpus the repository carries (2,395 files on 2026-12-17): every target's folder
    // must be there with at least this many inputs.
    for (target, format, least) in [
        ("off", Some(Format::Off), 400),
        ("obj", Some(Format::Obj), 400),
        ("ply", Some(Format::Ply), 500),
        ("repair", None, 900),
    ] {
        let entries: Vec<_> = std::fs::read_dir(root.join(target))
            .unwrap_or_else(|e| panic!("fixtures/fuzz/{target}: {e}"))
            .flatten()
            .collect();
        assert!(
            entries.len() >= least,
            "fixtures/fuzz/{target} holds {} inputs, fewer than the {least} it carries",
            entries.len()
        );
        for e in entries {
            let bytes = std::fs::read(e.path()).unwrap();
            match format {
                Some(f) => {
                    let _ = io::parse(&bytes, f);
                }
                None => {
                    if let Some((&first, rest)) = bytes.split_first() {
                        exercise(
                            rest,
                            [Format::Off, Format::Obj, Format::Ply][first as usize % 3],
                        );
                    }
                }
            }
            replayed += 1;
        }
    }
    assert!(replayed >= 2200, "only {replayed} corpus files");
}
