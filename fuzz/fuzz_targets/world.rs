//! World text through the library: parse and validate (`parse_unchecked`), then the
//! conditions C1–C5 (`assess`), as `platoon check` does. Relative references resolve
//! against the crate's worlds/ directory, so a fuzzed world can name the shipped vessel.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../worlds/fuzz-input.ron"));
    if let Ok(world) = platoon::parse_unchecked(text, path, None) {
        let _ = platoon::assess(&world);
    }
});
