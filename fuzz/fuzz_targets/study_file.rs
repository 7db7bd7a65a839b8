//! The study file reader: parse and expand any text (axes × rows, each run's configuration
//! validated); refused with an error or expanded, never a panic or a runaway expansion.
#![no_main]

use libfuzzer_sys::fuzz_target;
use polydem::study::Study;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let _ = Study::parse(text, Path::new("fuzz.toml"));
});
