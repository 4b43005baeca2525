//! `pinhole bench shadows`: the cost of shadow maps against the issue's
//! yardstick, "less than one extra depth-only pass per light". Times, in
//! one run: the frame with shadows off, with shadows on, each light alone
//! (off and on), and a depth-only pass of the camera's view at the frame's
//! size and at the shadow map's size (the pipeline's own front and back
//! end, as the shadow passes use).
//!
//! Times are CPU time summed over the process's threads (Linux
//! `/proc/self/task/*/schedstat`), not wall time: on a machine shared with
//! other work, wall time measures the scheduler as much as the renderer.
//! Where schedstat is missing, wall time is used and the table says so.

use std::time::Instant;

use glam::Vec3;
use pinhole::camera::{Camera, ProjectionKind};
use pinhole::frame::FrameBuffer;
use pinhole::raster::shadow::{depth_pass, DepthScratch, ShadowMaps};
use pinhole::raster::{RasterSettings, RasterView, Rasterizer, ShadowFilter, ShadowSettings};
use pinhole::scene::{DrawList, LightKind, Scene};
use pinhole::{Error, Result};

use super::measure::{median, round3};

/// CPU time of all the process's threads so far, nanoseconds; `None`
/// where the kernel does not report it.
fn cpu_ns() -> Option<u64> {
    let mut total = 0;
    for task in std::fs::read_dir("/proc/self/task").ok()? {
        let stat = std::fs::read_to_string(task.ok()?.path().join("schedstat")).ok()?;
        total += stat.split_whitespace().next()?.parse::<u64>().ok()?;
    }
    Some(total)
}

/// Median of `frames` timed runs of `f` (after one warm-up), milliseconds
/// of CPU time (wall time without schedstat).
fn median_ms(frames: usize, mut f: impl FnMut() -> Result<()>) -> Result<f64> {
    f()?;
    let mut t = Vec::with_capacity(frames);
    for _ in 0..frames {
        let (s, c) = (Instant::now(), cpu_ns());
        f()?;
        t.push(match (c, cpu_ns()) {
            (Some(a), Some(b)) => (b - a) as f64 * 1e-6,
            _ => s.elapsed().as_secs_f64() * 1e3,
        });
    }
    Ok(median(&mut t))
}

/// Runs the shadow benchmark and prints a table (and one JSON line).
pub fn run(
    builtin: &str,
    size: (u32, u32),
    map_size: pinhole::raster::shadow::MapSize,
    filter: ShadowFilter,
    frames: usize,
    threads: Option<usize>,
) -> Result<()> {
    if frames == 0 {
        return Err(Error::invalid("--frames must be at least 1"));
    }
    crate::args::set_threads(threads)?;
    let (width, height) = size;
    pinhole::frame::check_size(width, height)?;
    let map_size = map_size.resolve(width, height);
    let shadows = ShadowSettings {
        enabled: true,
        map_size,
        filter,
    };
    shadows.validate()?;
    let scene: Scene = pinhole::scene::builtin::builtin(builtin)?;
    let (center, radius) = scene.framing_bounds().bounding_sphere();
    let camera = Camera::frame_sphere(
        center,
        radius,
        Vec3::new(0.55, 0.45, 1.0),
        Vec3::Y,
        ProjectionKind::Perspective,
        40f32.to_radians(),
        width as f32 / height as f32,
    )?;
    let view = RasterView::from_camera(&camera);
    let settings = RasterSettings::default();
    let mut fb = FrameBuffer::new(width, height)?;
    let mut frame = |draw: &DrawList, on: bool| -> Result<f64> {
        let mut r = Rasterizer::new();
        r.set_shadows(ShadowSettings {
            enabled: on,
            ..shadows
        })?;
        median_ms(frames, || {
            r.render(draw, &view, &settings, &mut fb, None).map(|_| ())
        })
    };
    let draw = DrawList::from_scene(&scene);
    let off = frame(&draw, false)?;
    let on = frame(&draw, true)?;
    // A depth-only pass of the camera's view, at the frame size and at the
    // shadow map's size (square, the same camera squeezed).
    let (mut clip, mut chunks, mut out) = (Vec::new(), Vec::new(), Vec::new());
    let mut fragments = 0;
    let mut depth = |w: u32, h: u32| {
        median_ms(frames, || {
            fragments = depth_pass(
                &draw,
                &camera.clip_from_world(),
                w,
                h,
                DepthScratch {
                    clip: &mut clip,
                    chunks: &mut chunks,
                },
                &mut out,
            );
            Ok(())
        })
    };
    let depth_frame = depth(width, height)?;
    let depth_map = depth(map_size, map_size)?;
    // The rasterizer's own depth-only frame (`--shading depth`, shadows
    // off): what a user gets asking the pipeline for one more depth pass.
    let depth_render = {
        let mut r = Rasterizer::new();
        let depth_settings = RasterSettings {
            shading: pinhole::shade::ShadingMode::Depth,
            ..settings
        };
        let mut depth_fb = FrameBuffer::new(width, height)?;
        median_ms(frames, || {
            r.render(&draw, &view, &depth_settings, &mut depth_fb, None)
                .map(|_| ())
        })?
    };
    println!("the camera's depth pass at {map_size}x{map_size} generates {fragments} fragments");
    println!(
        "scene: {} triangles, {} lights, {width}x{height}, shadow maps {map_size}² ({filter}), {} threads, median of {frames}, {} ms",
        draw.triangles.len(),
        draw.lights.len(),
        rayon::current_num_threads(),
        if cpu_ns().is_some() { "CPU" } else { "wall" }
    );
    println!("depth-only pass of the camera's view: {depth_frame:.2} ms at {width}x{height}, {depth_map:.2} ms at {map_size}x{map_size}; the rasterizer's depth-only frame (--shading depth) {depth_render:.2} ms");
    println!(
        "all lights: shadows off {off:.2} ms, on {on:.2} ms: {:.2} ms per light = {:.2} depth passes at the frame size, {:.2} at the map size",
        (on - off) / draw.lights.len().max(1) as f64,
        (on - off) / draw.lights.len().max(1) as f64 / depth_frame,
        (on - off) / draw.lights.len().max(1) as f64 / depth_map
    );
    println!("| light | passes | fragments | off ms | on ms | overhead ms | maps ms | lookups ms | ÷ depth pass (frame) | ÷ depth pass (map) | ÷ passes × depth pass (map) | ÷ depth-only frame |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    let mut rows = Vec::new();
    for (i, light) in scene.lights.iter().enumerate() {
        let mut one = scene.clone();
        one.lights = vec![*light];
        let d = DrawList::from_scene(&one);
        let mut r = Rasterizer::new();
        r.set_shadows(shadows)?;
        let mut probe = FrameBuffer::new(width, height)?;
        let sh = r.render(&d, &view, &settings, &mut probe, None)?.shadow;
        let passes = sh.passes;
        let (a, b) = (frame(&d, false)?, frame(&d, true)?);
        let kind = match light.kind {
            LightKind::Directional { .. } => "directional",
            LightKind::Point { .. } => "point",
            LightKind::Spot { .. } => "spot",
        };
        let over = b - a;
        // The map building alone, as the frame does it.
        let (mut maps, mut clip, mut chunks) = (ShadowMaps::new(), Vec::new(), Vec::new());
        let build = median_ms(frames, || {
            maps.build_for_view(
                &d,
                &shadows,
                Some(&view.clip_from_world),
                DepthScratch {
                    clip: &mut clip,
                    chunks: &mut chunks,
                },
            )
            .map(|_| ())
        })?;
        println!(
            "| {i}: {kind} | {passes} | {:.2} M | {a:.2} | {b:.2} | {over:.2} | {build:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} |",
            sh.fragments as f64 / 1e6,
            over - build,
            over / depth_frame,
            over / depth_map,
            over / (passes.max(1) as f64 * depth_map),
            over / depth_render
        );
        rows.push(serde_json::json!({
            "light": kind, "passes": passes, "fragments": sh.fragments, "off_ms": round3(a), "on_ms": round3(b), "maps_ms": round3(build),
        }));
    }
    let line = serde_json::json!({
        "work": "shadows",
        "size": format!("{width}x{height}"),
        "map_size": map_size,
        "filter": filter.to_string(),
        "threads": rayon::current_num_threads(),
        "clock": if cpu_ns().is_some() { "cpu" } else { "wall" },
        "off_ms": round3(off),
        "on_ms": round3(on),
        "depth_pass_frame_ms": round3(depth_frame),
        "depth_pass_map_ms": round3(depth_map),
        "depth_frame_ms": round3(depth_render),
        "lights": rows,
    });
    println!("{line}");
    Ok(())
}
