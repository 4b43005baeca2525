//! The library call behind `pinhole.render` (and `pinhole render`), timed
//! on its own: load a model, then per run resolve the camera, add default
//! lights, render colour and depth through `pinhole::render::render` and
//! encode sRGB, as the Python package does minus Python. Prints JSON with
//! the median and minimum over the runs.
//!
//! `cargo bench -p pinhole --bench overhead -- MODEL.ply [WIDTH HEIGHT RUNS]`
//! (run by `crates/pinhole-py/bench/overhead.py`, which compares it with
//! the same render from numpy).

use std::path::PathBuf;
use std::time::Instant;

use glam::Vec3;
use pinhole::render::{light_if_unlit, render, CameraSpec, RenderOptions};

fn main() {
    // cargo bench passes "--bench"; everything else is ours.
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    let Some(model) = args.first() else {
        eprintln!("usage: overhead MODEL [WIDTH HEIGHT RUNS]");
        return;
    };
    let num = |i: usize, default: u32| args.get(i).and_then(|s| s.parse().ok()).unwrap_or(default);
    let (width, height, runs) = (num(1, 640), num(2, 480), num(3, 21));
    let scene = pinhole::scene::load::load_scene(&PathBuf::from(model))
        .expect("the model loads")
        .scene;
    let spec = CameraSpec {
        eye: Some(Vec3::new(0.0, 1.6, 3.0)),
        target: Some(Vec3::ZERO),
        near: Some(0.5),
        far: Some(10.0),
        ..CameraSpec::default()
    };
    let options = RenderOptions::default();
    let mut times: Vec<f64> = Vec::new();
    let mut checksum = 0u64;
    for run in 0..runs + 2 {
        let start = Instant::now();
        let mut scene = scene.clone();
        let camera = spec.resolve(&scene, width as f32 / height as f32).unwrap();
        light_if_unlit(&mut scene, &camera);
        let frame = render(&scene, &camera, width, height, &options, None).unwrap();
        let color = pinhole::output::to_srgb8(&frame.fb);
        let depth = frame.fb.depth;
        let t = start.elapsed().as_secs_f64() * 1e3;
        checksum = color.iter().map(|&b| b as u64).sum::<u64>()
            + depth.iter().filter(|d| d.is_finite()).count() as u64;
        // Two warm-up runs.
        if run >= 2 {
            times.push(t);
        }
    }
    let mut sorted = times.clone();
    let median = pinhole::math::median(&mut sorted);
    println!(
        "{{\"median_ms\": {:.3}, \"min_ms\": {:.3}, \"times_ms\": {:?}, \"runs\": {}, \"triangles\": {}, \"checksum\": {}}}",
        median,
        sorted[0],
        times,
        times.len(),
        scene.triangle_count(),
        checksum
    );
}
