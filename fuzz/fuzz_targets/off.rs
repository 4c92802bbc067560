//! The Off reader on arbitrary bytes: `Ok` or an error, never a panic, a hang or a huge allocation.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = asmw_mesh::io::parse(data, asmw_mesh::io::Format::Off);
});
