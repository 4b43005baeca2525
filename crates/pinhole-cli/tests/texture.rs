//! Texture mapping through the binary: `--texture`, `--texture-filter`,
//! `--texture-wrap`, `map_Kd` in MTL files, their bad inputs, and golden
//! images of a checker floor at a grazing angle (nearest against
//! trilinear) and a textured cube, in both renderers.
//!
//! Goldens follow `golden.rs`, each with its threshold from
//! `common::tolerance` (the traced and rasterized trilinear checkers are
//! within 2 codes of each other, so any difference counts there);
//! regenerate with `PINHOLE_BLESS=1 cargo test -p pinhole-cli --test
//! texture`, then look at every image.

mod common;
use common::run;

use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pinhole-tex-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn ok(args: &[&str]) -> String {
    let o = run(args);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{args:?}: {err}");
    err
}

/// `tests/data/checker_floor.obj`: a floor 160 × 204 units with uv =
/// (x, −z) / 2 (four squares of the 8 × 8 `checker` per unit), and a unit
/// cube on it at (0, 0, −3) with uv 0..1 on every face.
fn floor_and_cube(_: &Path) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/checker_floor.obj")
        .to_string_lossy()
        .into_owned()
}

const GRAZING: [&str; 8] = [
    "--eye",
    "0,1,3",
    "--target",
    "0,0.25,-10",
    "--fov",
    "50",
    "--size",
    "320x180",
];

/// Three-quarter view of the cube, the floor running away behind it.
const CUBE: [&str; 8] = [
    "--eye",
    "1.4,1,0.5",
    "--target",
    "0,0.3,-3",
    "--fov",
    "50",
    "--size",
    "320x180",
];

const CASES: [(&str, &[&str], &[&str]); 5] = [
    (
        "checker.raster.nearest",
        &GRAZING,
        &[
            "--texture",
            "checker",
            "--texture-filter",
            "nearest",
            "--shading",
            "unlit",
        ],
    ),
    (
        "checker.raster.trilinear",
        &GRAZING,
        &[
            "--texture",
            "checker",
            "--texture-filter",
            "trilinear",
            "--shading",
            "unlit",
        ],
    ),
    (
        "checker.trace.trilinear",
        &GRAZING,
        &[
            "--texture",
            "checker",
            "--shading",
            "unlit",
            "--renderer",
            "trace",
        ],
    ),
    ("checker.raster.phong", &CUBE, &["--texture", "checker"]),
    (
        "grid.trace.phong",
        &CUBE,
        &["--texture", "grid", "--renderer", "trace"],
    ),
];

#[test]
fn golden_textured_images() {
    let bless = common::blessing();
    let tmp = scratch("golden");
    let model = floor_and_cube(&tmp);
    let mut failures = Vec::new();
    for (name, view, flags) in CASES {
        let out = tmp.join(format!("{name}.png"));
        let mut args = vec!["render", model.as_str(), "-o", out.to_str().unwrap()];
        args.extend(view);
        args.extend(flags);
        ok(&args);
        failures.extend(common::check_png(&out, &format!("{name}.png"), bless));
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn trilinear_removes_the_aliasing_of_nearest_in_the_distance() {
    // Far down the floor every pixel covers many checker squares: their
    // average is a flat grey. Nearest picks one texel per pixel and
    // scatters black and white (aliasing); trilinear is nearly flat.
    let d = scratch("alias");
    let model = floor_and_cube(&d);
    let spread = |filter: &str| {
        let out = d.join(format!("{filter}.png"));
        let mut args = vec!["render", model.as_str(), "-o", out.to_str().unwrap()];
        args.extend(GRAZING);
        args.extend([
            "--texture",
            "checker",
            "--shading",
            "unlit",
            "--texture-filter",
            filter,
        ]);
        ok(&args);
        let img = image::open(&out).unwrap().to_luma8();
        let span = |rows: std::ops::Range<u32>| {
            let (lo, hi) = rows
                .flat_map(|y| (0..100).chain(220..320).map(move |x| (x, y)))
                .map(|(x, y)| img.get_pixel(x, y).0[0])
                .fold((255u8, 0u8), |(lo, hi), p| (lo.min(p), hi.max(p)));
            u32::from(hi - lo)
        };
        // Rows 83..87 see the floor 25 to 45 units away, where a pixel
        // spans 3 to 10 units along z (12 to 40 squares); the columns
        // beside the cube.
        // The bottom rows, close by, show the checker's full contrast.
        (span(83..88), span(170..180))
    };
    let (nearest, full) = spread("nearest");
    let (trilinear, full_t) = spread("trilinear");
    assert_eq!(full, full_t, "close by, both filters show the same squares");
    assert!(
        nearest * 10 > full * 8,
        "nearest spans {nearest} of {full} grey levels"
    );
    assert!(
        trilinear * 10 < full,
        "trilinear spans {trilinear} of {full} grey levels"
    );
}

#[test]
fn texture_flags_and_their_bad_inputs() {
    let d = scratch("flags");
    let out = d.join("out.png");
    let o = out.to_str().unwrap();
    // Every filter and wrap, both procedural textures, both renderers.
    for (tex, filter, wrap, renderer) in [
        ("checker", "nearest", "repeat", "raster"),
        ("grid", "bilinear", "clamp", "raster"),
        ("checker", "trilinear", "mirror", "trace"),
    ] {
        ok(&[
            "render",
            "--size",
            "64x36",
            "-o",
            o,
            "--texture",
            tex,
            "--texture-filter",
            filter,
            "--texture-wrap",
            wrap,
            "--renderer",
            renderer,
        ]);
        assert!(out.exists());
        std::fs::remove_file(&out).unwrap();
    }
    let fails = |args: &[&str], needle: &str, code: i32| {
        let r = run(args);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(code), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(err.to_lowercase().contains(needle), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} left an output");
    };
    let missing = d.join("missing.png");
    fails(
        &["render", "-o", o, "--texture", missing.to_str().unwrap()],
        "missing.png",
        66,
    );
    let corrupt = d.join("corrupt.png");
    std::fs::write(&corrupt, b"\x89PNG\r\n\x1a\nthen garbage").unwrap();
    fails(
        &["render", "-o", o, "--texture", corrupt.to_str().unwrap()],
        "corrupt.png",
        65,
    );
    fails(
        &["render", "-o", o, "--texture-filter", "cubic"],
        "cubic",
        2,
    );
    fails(&["render", "-o", o, "--texture-wrap", "tile"], "tile", 2);
}

/// A quad filling a 64 × 64 orthographic view, uv 0..1, with the
/// material `mat` of `scene.mtl`.
fn textured_quad(dir: &Path, mtl: &str) -> String {
    std::fs::write(dir.join("scene.mtl"), mtl).unwrap();
    let obj = "mtllib scene.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl mat\nf 1/1 2/2 3/3 4/4\n";
    let p = dir.join("quad.obj");
    std::fs::write(&p, obj).unwrap();
    p.to_string_lossy().into_owned()
}

const QUAD_VIEW: [&str; 14] = [
    "--projection",
    "orthographic",
    "--eye",
    "0,0,2",
    "--target",
    "0,0,0",
    "--fov",
    "53.130102",
    "--near",
    "1",
    "--far",
    "3",
    "--size",
    "64x64",
];

#[test]
fn mtl_map_kd_is_loaded_relative_to_the_mtl_and_drawn() {
    let d = scratch("mtl");
    let sub = d.join("textures");
    std::fs::create_dir_all(&sub).unwrap();
    // 2 × 2: red, green over blue, white (top row first).
    image::RgbaImage::from_raw(
        2,
        2,
        vec![
            255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 255,
        ],
    )
    .unwrap()
    .save(sub.join("tex.png"))
    .unwrap();
    let model = textured_quad(
        &d,
        "newmtl mat\nKd 1 1 1\nmap_Kd -s 1 1 1 textures/tex.png\n",
    );
    let out = d.join("out.png");
    let mut args = vec![
        "render",
        model.as_str(),
        "-o",
        out.to_str().unwrap(),
        "--shading",
        "unlit",
    ];
    args.extend(QUAD_VIEW);
    args.extend(["--texture-filter", "nearest"]);
    let err = ok(&args);
    assert!(!err.contains("warning"), "{err}");
    let img = image::open(&out).unwrap().to_rgb8();
    // Quadrants: v = 1 (the image's top) is the texture's top row.
    assert_eq!(img.get_pixel(10, 10).0, [255, 0, 0]);
    assert_eq!(img.get_pixel(50, 10).0, [0, 255, 0]);
    assert_eq!(img.get_pixel(10, 50).0, [0, 0, 255]);
    assert_eq!(img.get_pixel(50, 50).0, [255, 255, 255]);

    // -o shifts by half the texture: the quadrants swap diagonally.
    // (The same quad.obj, a new scene.mtl.)
    textured_quad(
        &d,
        "newmtl mat\nKd 1 1 1\nmap_Kd -o 0.5 0.5 textures/tex.png\n",
    );
    ok(&args);
    let img = image::open(&out).unwrap().to_rgb8();
    assert_eq!(img.get_pixel(10, 10).0, [255, 255, 255]);
    assert_eq!(img.get_pixel(50, 50).0, [255, 0, 0]);

    // A missing texture: a warning naming it, drawn with the plain colour.
    textured_quad(&d, "newmtl mat\nKd 0.5 0.5 0.5\nmap_Kd gone.png\n");
    let err = ok(&args);
    assert!(err.contains("warning") && err.contains("gone.png"), "{err}");
    let img = image::open(&out).unwrap().to_rgb8();
    assert_eq!(img.get_pixel(10, 10).0, [188, 188, 188]);

    // A corrupt one: an error naming it, no image.
    std::fs::write(d.join("bad.jpg"), b"\xff\xd8\xff not really").unwrap();
    textured_quad(&d, "newmtl mat\nmap_Kd bad.jpg\n");
    std::fs::remove_file(&out).unwrap();
    let r = run(&args);
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        !r.status.success() && err.contains("bad.jpg") && !err.contains("panicked"),
        "{err}"
    );
    assert!(!out.exists());
}
