//! The marker CSV reader must return an error, never panic, on any bytes.
#![no_main]
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    if let Ok(clip) = odori::mocap::csv::parse(data, Path::new("fuzz.csv")) {
        let _ = odori::mocap::mapping::marker_landmarks(&clip, None);
    }
});
