//! Fuzz target: the MJCF loader must return `Ok` or `Err` for any UTF-8 text, never panic.
#![no_main]

use impedance_lab::mjcf::{LoadOptions, load_str};
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = load_str(text, "fuzz.xml", Path::new("."), &LoadOptions::default());
    }
});
