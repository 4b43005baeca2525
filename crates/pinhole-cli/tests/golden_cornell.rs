//! Goldens of McGuire's Cornell boxes (`../shared/assets/scenes/cornell-box`)
//! in both renderers, every variant but Glossy-Floor, whose OBJ is
//! Glossy's byte for byte and names Glossy's MTL (`mtllib
//! CornellBox-Glossy.mtl`), so its frames are Glossy's (a test says so), as `pinhole render MODEL` frames
//! them (from the open side) and lights them (their ceiling lamp, an
//! emitter, as the only light): 128x96, the ray tracer with 4 samples per
//! pixel. Regenerate with `PINHOLE_BLESS=1 cargo test --test
//! golden_cornell`, then look at every image.

mod common;

use std::process::Command;

/// The variants, by file stem after `CornellBox-`.
const VARIANTS: [&str; 9] = [
    "Original",
    "Sphere",
    "Mirror",
    "Water",
    "Glossy",
    "Empty-CO",
    "Empty-RG",
    "Empty-Squashed",
    "Empty-White",
];

#[test]
fn cornell_boxes_in_both_renderers() {
    let bless = common::blessing();
    let tmp = std::env::temp_dir().join(format!("pinhole-golden-cornell-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let mut failures = Vec::new();
    for v in VARIANTS {
        let Some(model) = common::asset(&format!("scenes/cornell-box/CornellBox-{v}.obj")) else {
            continue;
        };
        for (renderer, extra) in [("raster", &[][..]), ("trace", &["--samples", "4"][..])] {
            let name = format!("cornell-{}.{renderer}.phong.png", v.to_lowercase());
            let out = tmp.join(&name);
            let o = Command::new(env!("CARGO_BIN_EXE_pinhole"))
                .args(["render", model.to_str().unwrap(), "--size", "128x96"])
                .args(["--renderer", renderer, "-o", out.to_str().unwrap()])
                .args(extra)
                .output()
                .unwrap();
            assert!(
                o.status.success(),
                "{name}: {}",
                String::from_utf8_lossy(&o.stderr)
            );
            failures.extend(common::check_png(&out, &name, bless));
        }
    }
    let _ = std::fs::remove_dir_all(&tmp);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Glossy-Floor loads Glossy's MTL: its OBJ is the same file.
#[test]
fn glossy_floor_is_glossy() {
    let (Some(a), Some(b)) = (
        common::asset("scenes/cornell-box/CornellBox-Glossy.obj"),
        common::asset("scenes/cornell-box/CornellBox-Glossy-Floor.obj"),
    ) else {
        return;
    };
    assert_eq!(std::fs::read(a).unwrap(), std::fs::read(b).unwrap());
}
