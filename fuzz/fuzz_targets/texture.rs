//! Texture images (PNG, JPEG) through the `image` crate with its limits:
//! an error or a texture, never a panic nor an allocation past the caps.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = std::path::Path::new("/nonexistent-pinhole-fuzz/input.png");
    let _ = pinhole::scene::Texture::decode(path, data);
});
