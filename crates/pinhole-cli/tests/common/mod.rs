//! What the golden-image tests share: where the goldens live, each
//! golden's threshold with its reason ([`tolerance`]), the twins that must
//! be identical ([`IDENTICAL`]), and the assets the tests need
//! ([`asset`]). Bless with `PINHOLE_BLESS=1`, then look at every image
//! before committing it.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

#[path = "../../../pinhole/tests/common/assets.rs"]
mod assets;

#[allow(unused_imports)]
pub use assets::*;

/// Runs the `pinhole` binary with `args`.
pub fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pinhole"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// `tests/golden`.
pub fn golden_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

/// True when `PINHOLE_BLESS` is set: goldens are stored, not compared.
pub fn blessing() -> bool {
    std::env::var_os("PINHOLE_BLESS").is_some()
}

/// How far an image may be from its golden: a pixel is bad when a channel
/// differs by more than `codes`; more than `bad` bad pixels fail.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerance {
    /// Codes a channel may differ by and the pixel still be good.
    pub codes: u8,
    /// Bad pixels allowed.
    pub bad: usize,
}

/// The threshold of each golden, with its reason. The slack is for another
/// platform's float rounding (libm's `powf`, `sin`; summation order), which
/// moves a channel by a code or two on a few edge pixels; no golden of
/// this machine differs from its render at all. Every tolerance is less
/// than half the distance from the golden to every other golden of its
/// size (`no_tolerance_admits_another_golden` in `golden.rs` checks), so a
/// variant that became another cannot pass.
pub fn tolerance(file: &str) -> Tolerance {
    let name = file.trim_end_matches(".png");
    match name {
        // The z-buffer frame and its painter's twin differ in 7 pixels (the
        // painter's ordering errors): at most 3 bad, so neither passes for
        // the other. BSP and Newell equal the z-buffer frame exactly
        // (`IDENTICAL`), so they share its threshold.
        "default.raster.phong"
        | "default.raster.painter"
        | "default.raster.bsp"
        | "default.raster.newell" => Tolerance { codes: 2, bad: 3 },
        // The traced and rasterized lines scenes differ in 74 pixels (the
        // traced shading under the same lines): at most 30 bad.
        "lines.raster.phong" | "lines.trace.phong" => Tolerance { codes: 2, bad: 30 },
        // The traced and rasterized trilinear checkers differ by at most 2
        // codes but in 520 pixels: any difference counts, at most 100.
        "checker.raster.trilinear" | "checker.trace.trilinear" => Tolerance { codes: 0, bad: 100 },
        // The rest: 2 codes on 0.2 % of the pixels (Embree's habit); the
        // nearest other golden is at least 110 bad pixels away at 160x90
        // (the depth maps of the two renderers), so 28 cannot mistake it.
        _ => {
            let (w, h) = image::image_dimensions(golden_dir().join(file)).unwrap_or((0, 0));
            Tolerance {
                codes: 2,
                bad: (w * h) as usize / 500,
            }
        }
    }
}

/// Goldens whose claim is that they are the same image as another
/// (`golden.rs` renders both and compares the pixels exactly): BSP and
/// Newell against the z-buffer, and the cyclic and transparent BSP frames
/// against their Newell and per-triangle twins.
pub const IDENTICAL: &[(&str, &str)] = &[
    ("default.raster.bsp", "default.raster.phong"),
    ("default.raster.newell", "default.raster.phong"),
    ("cyclic.raster.bsp", "cyclic.raster.newell"),
    ("transparency.raster.bsp", "transparency.raster.phong"),
];

/// Pixels of `a` and `b` (same size) with a channel more than `codes` apart.
pub fn bad_pixels(a: &image::RgbImage, b: &image::RgbImage, codes: u8) -> usize {
    assert_eq!(a.dimensions(), b.dimensions());
    a.pixels()
        .zip(b.pixels())
        .filter(|(p, q)| p.0.iter().zip(q.0).any(|(x, y)| x.abs_diff(y) > codes))
        .count()
}

/// Compares the PNG `produced` with `golden_dir()/file` under
/// [`tolerance`] (or, blessing, stores it there); returns the failure.
pub fn check_png(produced: &Path, file: &str, bless: bool) -> Option<String> {
    let golden = golden_dir().join(file);
    if bless {
        std::fs::copy(produced, &golden).unwrap();
        return None;
    }
    let want = image::open(&golden)
        .unwrap_or_else(|e| panic!("{}: {e} (run with PINHOLE_BLESS=1)", golden.display()))
        .to_rgb8();
    let got = image::open(produced).unwrap().to_rgb8();
    assert_eq!(want.dimensions(), got.dimensions(), "{file}");
    let tol = tolerance(file);
    let bad = bad_pixels(&want, &got, tol.codes);
    (bad > tol.bad).then(|| {
        format!(
            "{file}: {bad} pixels differ by more than {} codes (limit {}); see {}",
            tol.codes,
            tol.bad,
            produced.display()
        )
    })
}

/// `assets_dir()/rel`, or `None` when it is absent and the test should
/// skip (said on stderr); panics instead when assets are required.
pub fn asset(rel: &str) -> Option<PathBuf> {
    let path = assets_dir().join(rel);
    (!absent(&path)).then_some(path)
}

/// Every asset the command-line tests read, under [`assets_dir`].
pub const ASSETS: &[&str] = &[
    "gltf/OrientationTest/glTF-Binary/OrientationTest.glb",
    "gltf/Cameras/glTF/Cameras.gltf",
    "gltf/TextureCoordinateTest/glTF-Binary/TextureCoordinateTest.glb",
    "gltf/AlphaBlendModeTest/glTF-Binary/AlphaBlendModeTest.glb",
    "gltf/DamagedHelmet/glTF-Binary/DamagedHelmet.glb",
    "gltf/NormalTangentTest/glTF-Binary/NormalTangentTest.glb",
    "gltf/Duck/glTF/Duck.gltf",
    "gltf/Duck/glTF-Binary/Duck.glb",
    "gltf/BoxTextured/glTF-Embedded/BoxTextured.gltf",
    "gltf/CesiumMilkTruck/glTF/CesiumMilkTruck.gltf",
    "scenes/cornell-box/CornellBox-Original.obj",
    "scenes/cornell-box/CornellBox-Sphere.obj",
    "scenes/cornell-box/CornellBox-Mirror.obj",
    "scenes/cornell-box/CornellBox-Water.obj",
];
