//! `pinhole bench shadows`: the cost of shadow maps against the issue's
//! yardstick, "less than one extra depth-only pass per light". Times, in
//! one run: the frame with shadows off, with shadows on, each light alone
//! (off and on), and a depth-only pass of the camera's view at the frame's
//! size and at the shadow map's size (the pipeline's own front and back
//! end, as the shadow passes use).
//!
//! The frames render through the render facade (a `SceneCache` each); the
//! depth-only passes and each light's map building are single stages of a
//! frame, timed on the draw list the facade prepared
//! (`SceneCache::draw_list`) with the pipeline's own calls.
//!
//! Times are CPU time summed over the process's threads (Linux
//! `/proc/self/task/*/schedstat`), not wall time: on a machine shared with
//! other work, wall time measures the scheduler as much as the renderer.
//! Where schedstat is missing, wall time is used and the table says so.

use std::time::Instant;

use glam::Vec3;
use pinhole::camera::{Camera, ProjectionKind};
use pinhole::raster::shadow::{depth_pass, DepthScratch, MapSize, ShadowMaps, ShadowStats};
use pinhole::raster::{RasterView, ShadowFilter};
use pinhole::render::{Frame, FrameStats, RenderOptions, SceneCache};
use pinhole::scene::Scene;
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

/// A frame of `scene` through a cache of the render facade, its frame
/// buffer given back for the next.
fn render(
    cache: &mut SceneCache,
    scene: &Scene,
    c: &Camera,
    size: (u32, u32),
    o: &RenderOptions,
) -> Result<Frame> {
    cache.render(scene, c, size.0, size.1, o, None)
}

/// Median milliseconds of `frames` frames of `scene` with `options` (after
/// one warm-up, which prepares the cache), and the last frame's shadow
/// counts.
fn frames_ms(
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    options: &RenderOptions,
    frames: usize,
) -> Result<(f64, ShadowStats)> {
    let mut cache = SceneCache::new();
    let mut shadow = ShadowStats::default();
    let ms = median_ms(frames, || {
        let frame = render(&mut cache, scene, camera, size, options)?;
        if let FrameStats::Raster(s) = &frame.stats {
            shadow = s.shadow;
        }
        cache.recycle(frame);
        Ok(())
    })?;
    Ok((ms, shadow))
}

/// Runs the shadow benchmark and prints a table (and one JSON line).
pub fn run(
    builtin: &str,
    size: (u32, u32),
    map_size: MapSize,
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
    // Every frame through the render facade; no frustum culling (the
    // camera sees the whole scene), so the maps draw every caster.
    let on = RenderOptions {
        shadows: true,
        shadow_map_size: map_size,
        shadow_filter: filter,
        cull_frustum: false,
        ..RenderOptions::default()
    };
    let off = RenderOptions {
        shadows: false,
        ..on.clone()
    };
    let shadows = on.shadow_settings(width, height)?;
    let map_size = shadows.map_size;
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
    let (off_ms, _) = frames_ms(&scene, &camera, size, &off, frames)?;
    let (on_ms, _) = frames_ms(&scene, &camera, size, &on, frames)?;
    // A depth-only pass of the camera's view, at the frame size and at the
    // shadow map's size (square, the same camera squeezed): one stage of a
    // frame, the pipeline's own (`raster::shadow::depth_pass`, as the
    // shadow passes draw), over the draw list the facade prepared.
    let mut cache = SceneCache::new();
    cache.prepare(&scene, &off)?;
    let draw = cache.draw_list().expect("prepared");
    let (mut clip, mut chunks, mut out) = (Vec::new(), Vec::new(), Vec::new());
    let mut fragments = 0;
    let mut depth = |w: u32, h: u32| {
        median_ms(frames, || {
            fragments = depth_pass(
                draw,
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
    let depth_options = RenderOptions {
        shading: pinhole::shade::ShadingMode::Depth,
        ..off.clone()
    };
    let (depth_render, _) = frames_ms(&scene, &camera, size, &depth_options, frames)?;
    println!("the camera's depth pass at {map_size}x{map_size} generates {fragments} fragments");
    println!(
        "scene: {} triangles, {} lights, {width}x{height}, shadow maps {map_size}² ({filter}), {} threads, median of {frames}, {} ms",
        draw.triangles.len(),
        scene.lights.len(),
        rayon::current_num_threads(),
        if cpu_ns().is_some() { "CPU" } else { "wall" }
    );
    let per_light = (on_ms - off_ms) / scene.lights.len().max(1) as f64;
    println!("depth-only pass of the camera's view: {depth_frame:.2} ms at {width}x{height}, {depth_map:.2} ms at {map_size}x{map_size}; the rasterizer's depth-only frame (--shading depth) {depth_render:.2} ms");
    println!(
        "all lights: shadows off {off_ms:.2} ms, on {on_ms:.2} ms: {per_light:.2} ms per light = {:.2} depth passes at the frame size, {:.2} at the map size",
        per_light / depth_frame,
        per_light / depth_map
    );
    println!("| light | passes | fragments | off ms | on ms | overhead ms | maps ms | lookups ms | ÷ depth pass (frame) | ÷ depth pass (map) | ÷ passes × depth pass (map) | ÷ depth-only frame |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    let mut rows = Vec::new();
    for (i, light) in scene.lights.iter().enumerate() {
        let mut one = scene.clone();
        one.lights = vec![*light];
        let (a, _) = frames_ms(&one, &camera, size, &off, frames)?;
        let (b, sh) = frames_ms(&one, &camera, size, &on, frames)?;
        let passes = sh.passes;
        let kind = light.kind.light_type().name();
        let over = b - a;
        // The map building alone, as the frame does it (one stage, timed
        // in CPU time as the frames are, over the facade's draw list).
        let mut light_cache = SceneCache::new();
        light_cache.prepare(&one, &on)?;
        let d = light_cache.draw_list().expect("prepared");
        let (mut maps, mut clip, mut chunks) = (ShadowMaps::new(), Vec::new(), Vec::new());
        let build = median_ms(frames, || {
            maps.build_for_view(
                d,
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
        "off_ms": round3(off_ms),
        "on_ms": round3(on_ms),
        "depth_pass_frame_ms": round3(depth_frame),
        "depth_pass_map_ms": round3(depth_map),
        "depth_frame_ms": round3(depth_render),
        "lights": rows,
    });
    println!("{line}");
    Ok(())
}
