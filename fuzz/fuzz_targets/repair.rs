//! Validation and repair of whatever a reader accepts (the first byte picks the format), then
//! the curvature frames of the result: never a panic, never a non-finite frame.
#![no_main]

use asmw_mesh::io::{parse, Format};
use asmw_mesh::{CurvatureFrames, CurvatureOptions, RepairOptions};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&first, rest)) = data.split_first() else {
        return;
    };
    let format = [Format::Off, Format::Obj, Format::Ply][first as usize % 3];
    let Ok(raw) = parse(rest, format) else { return };
    for allow_non_manifold in [false, true] {
        let opts = RepairOptions {
            allow_non_manifold,
            ..Default::default()
        };
        if let Ok(r) = raw.repair(&opts) {
            let frames = CurvatureFrames::compute(&r.mesh, &CurvatureOptions::default());
            for f in 0..frames.len() {
                assert!(frames.frame(f).iter().all(|x| x.is_finite()));
            }
        }
    }
});
