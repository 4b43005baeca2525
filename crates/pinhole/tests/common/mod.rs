//! What the library's tests share: the shared assets (`../shared/assets`
//! next to the repository) and how a test that needs one skips.
//!
//! A missing asset skips its test, saying so on stderr, unless
//! `PINHOLE_REQUIRE_ASSETS=1` (set by `scripts/test`, the README's test
//! command, and so by CI): then it fails. `assets_present` (in
//! `tests/gltf.rs`) lists what is missing either way.

#![allow(dead_code)]

mod assets;

#[allow(unused_imports)]
pub use assets::*;

/// Every asset the library's tests read, under [`assets_dir`].
pub const ASSETS: &[&str] = &[
    "gltf",
    "stanford",
    "gltf/Duck/glTF/Duck.gltf",
    "gltf/Lantern/glTF/Lantern.gltf",
    "gltf/NormalTangentTest/glTF-Binary/NormalTangentTest.glb",
    "gltf/DamagedHelmet/glTF-Binary/DamagedHelmet.glb",
    "gltf/CesiumMilkTruck/glTF/CesiumMilkTruck.gltf",
    "obj-edge-cases/tinyobjloader/cornell_box.obj",
    "stanford/bunny-obj/stanford-bunny.obj",
    "scenes/dabrovic-sponza/sponza.obj",
];

/// Renders with `render` on pools of 1, 2 and 3 threads and asserts that
/// colour and depth are the same bits every time.
pub fn assert_same_bits_over_threads(render: impl Fn() -> pinhole::FrameBuffer + Sync) {
    let bits = |fb: &pinhole::FrameBuffer| {
        let c: Vec<_> = fb
            .color
            .iter()
            .map(|c| c.to_array().map(f32::to_bits))
            .collect();
        let d: Vec<_> = fb.depth.iter().map(|d| d.to_bits()).collect();
        (c, d)
    };
    let on = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
            .install(|| bits(&render()))
    };
    let one = on(1);
    for n in [2, 3] {
        let other = on(n);
        assert!(one.0 == other.0, "colour differs with {n} threads");
        assert!(one.1 == other.1, "depth differs with {n} threads");
    }
}
