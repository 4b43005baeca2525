//! The glTF loader on arbitrary JSON text: an error or a scene, never a
//! panic. Buffers and images the input names by URI are not found; data
//! URIs are decoded.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = std::path::Path::new("/nonexistent-pinhole-fuzz/input.gltf");
    let _ = pinhole::scene::load::gltf::from_bytes(path, data);
});
