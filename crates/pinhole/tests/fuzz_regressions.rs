//! Every input the fuzz targets (`fuzz/`, docs/ROBUSTNESS.md) found
//! crashing, kept in `tests/data/fuzz/TARGET/`, run through the same entry
//! point as its target: each must return (an error or a value), where it
//! once panicked, overflowed or allocated without bound.

use std::path::{Path, PathBuf};

/// Runs `data` through target `target`'s entry point.
fn run(target: &str, data: &[u8]) {
    let dir = Path::new("/nonexistent-pinhole-fuzz");
    match target {
        "obj" | "ply" | "stl" => {
            let _ = pinhole::scene::load::from_bytes(&dir.join(format!("input.{target}")), data);
        }
        "mtl" => {
            let _ = pinhole::scene::load::obj::parse_mtl_with_warnings(
                &dir.join("input.mtl"),
                data,
                &mut Vec::new(),
            );
        }
        "gltf" | "glb" => {
            let _ = pinhole::scene::load::gltf::from_bytes(&dir.join("input.gltf"), data);
        }
        "scene_file" => {
            if let Ok(text) = std::str::from_utf8(data) {
                if let Ok(f) = pinhole::scene::file::parse(text, &dir.join("input.toml")) {
                    let _ = pinhole::render::settings::file_settings(&f.render);
                }
            }
        }
        "texture" => {
            let _ = pinhole::scene::Texture::decode(&dir.join("input.png"), data);
        }
        other => panic!("no fuzz target '{other}' (a folder of tests/data/fuzz)"),
    }
}

#[test]
fn every_fuzz_finding_returns() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/fuzz");
    let mut count = 0;
    for target in std::fs::read_dir(&root).unwrap().flatten() {
        if !target.path().is_dir() {
            continue;
        }
        let name = target.file_name().to_string_lossy().to_string();
        for input in std::fs::read_dir(target.path()).unwrap().flatten() {
            let data = std::fs::read(input.path()).unwrap();
            // On a small stack, as a deep recursion would overflow it.
            let t = name.clone();
            std::thread::Builder::new()
                .stack_size(512 * 1024)
                .spawn(move || run(&t, &data))
                .unwrap()
                .join()
                .unwrap_or_else(|_| panic!("{}", input.path().display()));
            count += 1;
        }
    }
    eprintln!("{count} fuzz findings replayed");
}
