//! World text through the library: parse and validate (`LoadOptions::parse` with
//! `check(false)`), then the conditions C1–C5 (`assess`), as `platoon check` does. Relative references resolve
//! against the crate's worlds/ directory, so a fuzzed world can name the shipped vessel.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../worlds/fuzz-input.ron"));
    if let Ok(world) = platoon::LoadOptions::new().check(false).parse(text, path) {
        let _ = platoon::assess(&world);
    }
});
