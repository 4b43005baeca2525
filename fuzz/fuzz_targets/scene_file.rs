//! The TOML scene file on arbitrary text: an error or a scene, never a
//! panic (nor a stack overflow on deep nesting).
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = std::path::Path::new("/nonexistent-pinhole-fuzz/input.toml");
    if let Ok(file) = pinhole::scene::file::parse(text, path) {
        // The [render] table through the settings table, as the CLI does.
        let _ = pinhole::render::settings::file_settings(&file.render);
    }
});
