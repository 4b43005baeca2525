//! Golden images: the built-in scene rendered by the binary at 160x90 in
//! each shading mode and a few projections, compared with committed PNGs.
//!
//! A pixel is bad when a channel differs by more than 2 codes; a golden
//! fails when more than 0.2 % of its pixels are bad (the threshold is a
//! count, as Embree's `--compare-threshold`). Regenerate with
//! `PINHOLE_BLESS=1 cargo test --test golden`, then look at every image
//! before committing it.

use std::path::PathBuf;
use std::process::Command;

mod common;

const CASES: &[(&str, &[&str])] = &[
    ("default.raster.phong", &["--shading", "phong"]),
    ("default.raster.gouraud", &["--shading", "gouraud"]),
    ("default.raster.flat", &["--shading", "flat"]),
    ("default.raster.unlit", &["--shading", "unlit"]),
    ("default.raster.normals", &["--shading", "normals"]),
    ("default.raster.depth", &["--shading", "depth"]),
    ("default.raster.wireframe", &["--wireframe"]),
    ("default.raster.cabinet", &["--projection", "cabinet"]),
    ("default.raster.isometric", &["--projection", "isometric"]),
    // Shadow maps (on by default): the nearest-texel test, and a scene of
    // one light per kind, with its ray-cast twin.
    ("default.raster.shadows-none", &["--shadow-filter", "none"]),
    ("lights.raster.phong", &["--builtin", "lights"]),
    (
        "lights.trace.cast",
        &[
            "--builtin",
            "lights",
            "--renderer",
            "trace",
            "--max-depth",
            "1",
        ],
    ),
    // Shadows, the mirror and the glass ball: reflection and refraction.
    ("default.trace.phong", &["--renderer", "trace"]),
    (
        "default.trace.cast",
        &["--renderer", "trace", "--max-depth", "1"],
    ),
    (
        "default.trace.depth",
        &["--renderer", "trace", "--shading", "depth"],
    ),
    // Visible-surface algorithms: BSP and Newell equal the z-buffer image
    // (default.raster.phong); painter's shows its ordering errors.
    ("default.raster.painter", &["--visibility", "painter"]),
    ("default.raster.newell", &["--visibility", "newell"]),
    ("default.raster.bsp", &["--visibility", "bsp"]),
    // The notes' cyclic overlap: painter's paints one crossing wrongly,
    // Newell and BSP split and get all three right.
    ("cyclic.raster.painter", &CYCLIC_PAINTER),
    ("cyclic.raster.newell", &CYCLIC_NEWELL),
    ("cyclic.raster.bsp", &CYCLIC_BSP),
    // Interpolated transparency: two tinted panes over three bars, sorted
    // per triangle and in BSP order.
    (
        "transparency.raster.phong",
        &["tests/data/transparency.obj"],
    ),
    (
        "transparency.raster.bsp",
        &["tests/data/transparency.obj", "--visibility", "bsp"],
    ),
    // The instanced field: the scene graph culled (the culled and the
    // unculled frames are the same image, `tests/cull.rs`), and traced
    // through per-mesh structures under the instance BVH.
    (
        "field.raster.culled",
        &["--builtin", "field", "--cull-frustum", "on"],
    ),
    (
        "field.trace.two-level",
        &["--builtin", "field", "--renderer", "trace"],
    ),
];

const CYCLIC: [&str; 7] = [
    "tests/data/cyclic.obj",
    "--eye",
    "0,0,8",
    "--target",
    "0,0,0",
    "--cull",
    "none",
];
const CYCLIC_PAINTER: [&str; 9] = concat_flags(CYCLIC, "painter");
const CYCLIC_NEWELL: [&str; 9] = concat_flags(CYCLIC, "newell");
const CYCLIC_BSP: [&str; 9] = concat_flags(CYCLIC, "bsp");

const fn concat_flags(base: [&'static str; 7], visibility: &'static str) -> [&'static str; 9] {
    [
        base[0],
        base[1],
        base[2],
        base[3],
        base[4],
        base[5],
        base[6],
        "--visibility",
        visibility,
    ]
}

#[test]
fn golden_images() {
    let bless = std::env::var_os("PINHOLE_BLESS").is_some();
    let tmp = std::env::temp_dir().join(format!("pinhole-golden-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let mut failures = Vec::new();
    for &(name, flags) in CASES {
        let mut args = vec!["--size", "160x90"];
        args.extend_from_slice(flags);
        failures.extend(check(name, &args, bless, &tmp));
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// glTF sample models from `../shared/assets/gltf` (each skipped, saying
/// so, when its file is absent): the model's file under that folder, the
/// flags.
const GLTF_CASES: [(&str, &str, &[&str]); 7] = [
    // Arrows rotated by quaternions and matrices point at their targets.
    (
        "gltf.orientation",
        "OrientationTest/glTF-Binary/OrientationTest.glb",
        &["--size", "240x180"],
    ),
    // The file's perspective and orthographic cameras.
    (
        "gltf.cameras.0",
        "Cameras/glTF/Cameras.gltf",
        &["--size", "160x120", "--camera-index", "0"],
    ),
    (
        "gltf.cameras.1",
        "Cameras/glTF/Cameras.gltf",
        &["--size", "160x120", "--camera-index", "1"],
    ),
    // Each labelled quad shows its corner of the texture, text upright.
    (
        "gltf.texcoord",
        "TextureCoordinateTest/glTF-Binary/TextureCoordinateTest.glb",
        &["--size", "200x200", "--eye", "0,0,5", "--target", "0,0,0"],
    ),
    // OPAQUE ignores alpha, BLEND composites, MASK cuts at 0.25, the
    // default 0.5 and 0.75, texel by texel.
    (
        "gltf.alpha-modes",
        "AlphaBlendModeTest/glTF-Binary/AlphaBlendModeTest.glb",
        &[
            "--size", "240x135", "--eye", "0,1.2,7", "--target", "0,1.2,0",
        ],
    ),
    // Base colour and emissive maps, the metallic-roughness mapping.
    (
        "gltf.damaged-helmet",
        "DamagedHelmet/glTF-Binary/DamagedHelmet.glb",
        &[
            "--size",
            "200x200",
            "--eye",
            "2.6,0.9,4.6",
            "--target",
            "0,0,0",
            "--fov",
            "35",
        ],
    ),
    // Normal maps against real geometry: in each pair the right cell is a
    // flat quad whose generated tangents and normal map must light its
    // bump from the same side as the left cell's geometric one.
    (
        "gltf.normal-tangent",
        "NormalTangentTest/glTF-Binary/NormalTangentTest.glb",
        &["--size", "240x240", "--eye", "0,0,3.3", "--target", "0,0,0"],
    ),
];

#[test]
fn gltf_golden_images() {
    let bless = std::env::var_os("PINHOLE_BLESS").is_some();
    let assets = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/assets/gltf");
    let tmp = std::env::temp_dir().join(format!("pinhole-golden-gltf-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let mut failures = Vec::new();
    for (name, file, flags) in GLTF_CASES {
        let model = assets.join(file);
        if !model.is_file() {
            println!("skipped {name}: {} is absent", model.display());
            continue;
        }
        let mut args = vec![model.to_str().unwrap()];
        args.extend_from_slice(flags);
        failures.extend(check(name, &args, bless, &tmp));
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// A scene file instancing a glTF sample model twice
/// (`docs/examples/ducks.toml`, which names `../shared/assets/gltf/Duck`);
/// skipped, saying so, when the model is absent.
#[test]
fn scene_file_gltf_golden_image() {
    let bless = std::env::var_os("PINHOLE_BLESS").is_some();
    let here = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let model = here.join("../../../shared/assets/gltf/Duck/glTF/Duck.gltf");
    if !model.is_file() {
        println!("skipped scene.ducks: {} is absent", model.display());
        return;
    }
    let scene = here.join("../../docs/examples/ducks.toml");
    let tmp = std::env::temp_dir().join(format!("pinhole-golden-ducks-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let failure = check("scene.ducks", &[scene.to_str().unwrap()], bless, &tmp);
    assert!(failure.is_none(), "{failure:?}");
}

/// Renders `pinhole render ARGS` into `tmp` and compares it with the
/// golden `name` (or blesses it); returns a failure message.
fn check(name: &str, args: &[&str], bless: bool, tmp: &std::path::Path) -> Option<String> {
    let out = tmp.join(format!("{name}.png"));
    let status = Command::new(env!("CARGO_BIN_EXE_pinhole"))
        .args(["render", "-o", out.to_str().unwrap()])
        .args(args)
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{name}: {}",
        String::from_utf8_lossy(&status.stderr)
    );
    common::check_png(&out, &format!("{name}.png"), bless)
}
