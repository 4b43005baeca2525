//! The STL loader on arbitrary bytes: an error or a model, never a panic.
//! Through `load::from_bytes`, the entry point `load` reads a file into.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    // A folder that does not exist: MTL libraries and textures named by
    // the input are not found (a warning), nothing is read from disk.
    let path = std::path::Path::new("/nonexistent-pinhole-fuzz/input.stl");
    if let Ok(model) = pinhole::scene::load::from_bytes(path, data) {
        assert!(!model.mesh.triangles.is_empty() || !model.primitives.is_empty());
    }
});
