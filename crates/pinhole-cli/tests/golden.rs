//! Golden images: the built-in scene rendered by the binary at 160x90 in
//! each shading mode and a few projections, compared with committed PNGs.
//!
//! Each golden has its own threshold, a count of bad pixels as Embree's
//! `--compare-threshold`, with its reason (`common::tolerance`), tight
//! enough that no golden passes for another; twins that claim to be the
//! same image are compared exactly (`common::IDENTICAL`), and pairs whose
//! difference is the point differ by a stated amount. Regenerate with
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
    // (default.raster.phong) exactly; painter's shows its ordering errors
    // (`painters_errors_show`).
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
    // The twins that claim identity: the renders, pixel for pixel.
    for &(a, b) in common::IDENTICAL {
        if rendered(&tmp, a) != rendered(&tmp, b) {
            failures.push(format!("{a} is not {b} exactly"));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The render `golden_images` left in `tmp` for `name`.
fn rendered(tmp: &std::path::Path, name: &str) -> image::RgbImage {
    image::open(tmp.join(format!("{name}.png")))
        .unwrap()
        .to_rgb8()
}

/// Renders `flags` at 160x90 into `tmp/name.png`.
fn render(tmp: &std::path::Path, name: &str, flags: &[&str]) -> image::RgbImage {
    let out = tmp.join(format!("{name}.png"));
    let o = Command::new(env!("CARGO_BIN_EXE_pinhole"))
        .args(["render", "--size", "160x90", "-o", out.to_str().unwrap()])
        .args(flags)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{name}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    image::open(&out).unwrap().to_rgb8()
}

/// Where the difference is the point: painter's draws the built-in
/// scene's crossing triangles in the wrong order in at least 5 pixels (7
/// today) and one crossing of the cyclic overlap wrongly (at least 100
/// pixels, 195 today) where the z-buffer and Newell get them right.
#[test]
fn painters_errors_show() {
    let tmp = std::env::temp_dir().join(format!("pinhole-golden-painter-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let painter = render(&tmp, "painter", &["--visibility", "painter"]);
    let zbuffer = render(&tmp, "zbuffer", &["--visibility", "zbuffer"]);
    let bad = common::bad_pixels(&painter, &zbuffer, 2);
    assert!(
        bad >= 5,
        "painter's differs from the z-buffer in {bad} pixels"
    );
    let painter = render(&tmp, "cyclic-painter", &CYCLIC_PAINTER);
    let newell = render(&tmp, "cyclic-newell", &CYCLIC_NEWELL);
    let bad = common::bad_pixels(&painter, &newell, 2);
    assert!(
        bad >= 100,
        "cyclic: painter's differs from Newell in {bad} pixels"
    );
}

/// No golden's tolerance admits another golden of its size (at twice the
/// allowance, for margin), but for the twins that must be identical,
/// whose goldens are the same pixels.
#[test]
fn no_tolerance_admits_another_golden() {
    let mut goldens: Vec<(String, image::RgbImage)> = std::fs::read_dir(common::golden_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .map(|p| {
            let name = p.file_name().unwrap().to_str().unwrap().to_string();
            (name, image::open(&p).unwrap().to_rgb8())
        })
        .collect();
    goldens.sort_by(|a, b| a.0.cmp(&b.0));
    let twins = |a: &str, b: &str| {
        let (a, b) = (a.trim_end_matches(".png"), b.trim_end_matches(".png"));
        let linked = |x: &str, y: &str| common::IDENTICAL.iter().any(|&(p, q)| (p, q) == (x, y));
        // The z-buffer frame's twins are each other's too.
        let root = |x: &str| {
            common::IDENTICAL
                .iter()
                .find(|&&(p, _)| p == x)
                .map_or(x.to_string(), |&(_, q)| q.to_string())
        };
        linked(a, b) || linked(b, a) || root(a) == root(b)
    };
    let mut failures = Vec::new();
    for (a, ia) in &goldens {
        let tol = common::tolerance(a);
        for (b, ib) in &goldens {
            if a == b || ia.dimensions() != ib.dimensions() {
                continue;
            }
            let bad = common::bad_pixels(ia, ib, tol.codes);
            if twins(a, b) {
                if ia != ib {
                    failures.push(format!("{a} and {b} should be the same pixels"));
                }
            } else if bad <= 2 * tol.bad {
                failures.push(format!(
                    "{b} is {bad} bad pixels from {a}, within 2 × {tol:?}"
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn assets_present() {
    common::check_assets_present(common::ASSETS);
}

/// glTF sample models from `../shared/assets/gltf` (each skipped, saying
/// so, when its file is absent; failing under `PINHOLE_REQUIRE_ASSETS=1`): the model's file under that folder, the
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
    let tmp = std::env::temp_dir().join(format!("pinhole-golden-gltf-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let mut failures = Vec::new();
    for (name, file, flags) in GLTF_CASES {
        let Some(model) = common::asset(&format!("gltf/{file}")) else {
            continue;
        };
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
    if common::asset("gltf/Duck/glTF/Duck.gltf").is_none() {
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
