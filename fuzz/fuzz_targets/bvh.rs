//! The BVH reader and the whole path to a humanoid motion must return an error, never
//! panic, on any bytes.
#![no_main]
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    if let Ok(clip) = odori::mocap::bvh::parse(data, Path::new("fuzz.bvh")) {
        // What parsed must also write and map without panicking.
        let _ = odori::mocap::bvh::write(&clip);
        let _ = odori::mocap::mapping::skeleton_landmarks(&clip, None);
    }
});
