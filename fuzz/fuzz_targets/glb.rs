//! The GLB container: arbitrary bytes after the `glTF` magic (so every
//! input takes the binary path), then the glTF loader on its chunks.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = std::path::Path::new("/nonexistent-pinhole-fuzz/input.glb");
    let bytes = if data.starts_with(b"glTF") {
        data.to_vec()
    } else {
        [b"glTF".as_slice(), data].concat()
    };
    let _ = pinhole::scene::load::gltf::from_bytes(path, &bytes);
});
