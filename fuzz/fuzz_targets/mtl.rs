//! The MTL parser on arbitrary bytes: an error or materials, never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = std::path::Path::new("/nonexistent-pinhole-fuzz/input.mtl");
    let mut warnings = Vec::new();
    let _ = pinhole::scene::load::obj::parse_mtl_with_warnings(path, data, &mut warnings);
});
