//! Every mesh of ../shared/datasets loads, with the vertex and face counts of its OFF header,
//! and needs no repair by default that it did not need under `RepairOptions::strict()`.
//! Skips (with a message) where the datasets are absent. `ASMW_DATASETS` overrides the folder.

use std::path::PathBuf;

use asmw_mesh::{io, RepairOptions};
use asmw_tests::datasets_dir;

/// The counts line of an OFF file, read independently of the crate's reader.
fn header_counts(text: &str) -> (usize, usize) {
    let mut lines = text
        .lines()
        .map(|l| l.split('#').next().unwrap_or("").trim())
        .filter(|l| !l.is_empty());
    let first = lines.next().unwrap();
    let rest: Vec<&str> = first.split_whitespace().skip(1).collect();
    let counts: Vec<usize> = if rest.len() >= 2 {
        rest.iter().map(|t| t.parse().unwrap()).collect()
    } else {
        lines
            .next()
            .unwrap()
            .split_whitespace()
            .map(|t| t.parse().unwrap())
            .collect()
    };
    (counts[0], counts[1])
}

#[test]
fn every_dataset_mesh_loads_with_its_header_counts() {
    let Some(dir) = datasets_dir() else {
        eprintln!("skipped: no datasets folder (set ASMW_DATASETS or provide ../shared/datasets)");
        return;
    };
    let mut checked = 0;
    for collection in std::fs::read_dir(&dir).unwrap() {
        let collection = collection.unwrap().path();
        if !collection.is_dir() {
            continue;
        }
        let mut files: Vec<PathBuf> = std::fs::read_dir(&collection)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "off"))
            .collect();
        files.sort();
        for path in files {
            let text = std::fs::read_to_string(&path).unwrap();
            let (nv, nf) = header_counts(&text);
            let loaded =
                io::read_mesh(&path, &RepairOptions::default()).unwrap_or_else(|e| panic!("{e}"));
            // No repair it did not need before the topology repairs existed: the default and
            // the strict reading agree (the same repairs, the same mesh).
            let strict =
                io::read_mesh(&path, &RepairOptions::strict()).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(loaded.report, strict.report, "{}", path.display());
            assert_eq!(loaded.mesh, strict.mesh, "{}", path.display());
            assert_eq!(loaded.report.file_vertex_count, nv, "{}", path.display());
            assert_eq!(loaded.report.file_face_count, nf, "{}", path.display());
            assert!(loaded.mesh.vertex_count() <= nv && loaded.mesh.vertex_count() > nv / 2);
            checked += 1;
        }
    }
    eprintln!("checked {checked} meshes under {}", dir.display());
    assert!(checked > 0, "the datasets folder holds no OFF mesh");
}
