//! `pinhole bench cull`: view frustum culling on the instanced field, culled
//! against unculled frames (without and with shadows, images checked
//! identical), and optionally the ray tracer's two-level structure against
//! the flat one.
//!
//! Everything renders and builds through the render facade: each
//! configuration has its own `SceneCache`, so a frame costs what a
//! front end's repeated render of the view costs (culling, the render; the
//! draw lists, kept while the view keeps the same objects, are flattened
//! by the warm-up frame). The counts come from the frames (`Frame::cull`,
//! `Frame::casters`, the structure's report).

use std::time::Instant;

use pinhole::camera::{Camera, ProjectionKind};
use pinhole::render::{Frame, RenderOptions, Renderer, SceneCache};
use pinhole::scene::cull::SceneBounds;
use pinhole::scene::Scene;
use pinhole::trace::accel::instance::Levels;
use pinhole::trace::accel::AccelKind;
use pinhole::{Error, Result};

use super::measure::{median, round3};

/// `pinhole bench cull`: the field of `n × n` instances seen from over a
/// corner; per frame, culled (cull + render of the visible objects)
/// against unculled (render of all), after checking the two images are
/// identical; with `trace`, the ray tracer's two-level structure against
/// the flat one on the same scene and view.
pub fn run(
    n: usize,
    size: (u32, u32),
    frames: usize,
    threads: Option<usize>,
    trace: bool,
) -> Result<()> {
    if frames == 0 {
        return Err(Error::invalid("--frames must be at least 1"));
    }
    crate::args::set_threads(threads)?;
    pinhole::frame::check_size(size.0, size.1)?;
    let scene = pinhole::scene::field::instanced_field(n, 5)?;
    let camera = pinhole::scene::field::field_camera(
        ProjectionKind::Perspective,
        size.0 as f32 / size.1 as f32,
    )?;
    // The graph's bounding volumes alone, once (a render through a cache
    // computes them in its preparation).
    let t = Instant::now();
    let bounds = SceneBounds::new(&scene);
    let bounds_ms = t.elapsed().as_secs_f64() * 1e3;
    drop(bounds);
    let unshadowed = |cull_frustum| RenderOptions {
        cull_frustum,
        shadows: false,
        ..RenderOptions::default()
    };
    let c = compare(
        &scene,
        &camera,
        size,
        frames,
        &unshadowed(true),
        &unshadowed(false),
    )?;
    let s = c.first.cull.unwrap_or_default();
    let cull_ms = c.first.cull_time.map_or(0.0, |d| d.as_secs_f64() * 1e3);
    let mut line = serde_json::json!({
        "work": "cull",
        "instances": scene.objects.len(),
        "triangles": scene.triangle_count(),
        "size": format!("{}x{}", size.0, size.1),
        "threads": rayon::current_num_threads(),
        "frames": frames,
        "bounds_ms": round3(bounds_ms),
        "cull_ms": round3(cull_ms),
        "culled_frame_ms": round3(c.culled_ms),
        "unculled_frame_ms": round3(c.unculled_ms),
        "speedup": round3(c.unculled_ms / c.culled_ms),
        "nodes": {"tested": s.nodes_tested, "outside": s.nodes_outside, "inside": s.nodes_inside, "intersecting": s.nodes_intersecting},
        "objects_drawn": scene.objects.len() - s.objects_culled,
        "triangles_drawn": s.triangles_kept,
        "identical": true,
    });
    line["shadows"] = shadowed_frames(&scene, &camera, size, frames)?;
    if trace {
        line["trace"] = trace_levels(&scene, &camera, size)?;
    }
    println!("{line}");
    Ok(())
}

/// Culled against unculled frames: the culled warm-up frame, and the
/// median milliseconds of each.
struct Comparison {
    first: Frame,
    culled_ms: f64,
    unculled_ms: f64,
}

/// One warm-up frame with each of `culled` and `unculled` (each through
/// its own cache), which must be identical, then `frames` timed frames of
/// each, alternating.
fn compare(
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    frames: usize,
    culled: &RenderOptions,
    unculled: &RenderOptions,
) -> Result<Comparison> {
    let (mut a, mut b) = (SceneCache::new(), SceneCache::new());
    let first = a.render(scene, camera, size.0, size.1, culled, None)?;
    let other = b.render(scene, camera, size.0, size.1, unculled, None)?;
    if first.fb.color != other.fb.color || first.fb.depth != other.fb.depth {
        return Err(Error::invalid(format!(
            "{}the culled image differs from the unculled one",
            if culled.shadows { "with shadows, " } else { "" }
        )));
    }
    b.recycle(other);
    let (mut c, mut f) = (Vec::new(), Vec::new());
    for _ in 0..frames {
        for (cache, options, times) in [(&mut a, culled, &mut c), (&mut b, unculled, &mut f)] {
            let t = Instant::now();
            let frame = cache.render(scene, camera, size.0, size.1, options, None)?;
            times.push(t.elapsed().as_secs_f64() * 1e3);
            cache.recycle(frame);
        }
    }
    Ok(Comparison {
        first,
        culled_ms: median(&mut c),
        unculled_ms: median(&mut f),
    })
}

/// The same comparison with shadow maps on: culled, the camera's objects
/// and the casters culled per light (`raster::shadow::casters`);
/// unculled, the whole scene for both. The images must be identical.
fn shadowed_frames(
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
    frames: usize,
) -> Result<serde_json::Value> {
    let options = |cull_frustum| RenderOptions {
        cull_frustum,
        ..RenderOptions::default()
    };
    let c = compare(scene, camera, size, frames, &options(true), &options(false))?;
    let casters = c.first.casters.map(|(s, _)| s).unwrap_or_default();
    Ok(serde_json::json!({
        "culled_frame_ms": round3(c.culled_ms),
        "unculled_frame_ms": round3(c.unculled_ms),
        "speedup": round3(c.unculled_ms / c.culled_ms),
        "caster_passes": casters.passes,
        "casters_kept": casters.kept,
        "casters_culled": casters.culled,
        "identical": true,
    }))
}

/// Flat against two-level tracing of primary rays on `scene`, each
/// structure prepared by a cache of the render facade: build time, rays
/// per second, the share of identical hits, and for two levels a node
/// moved and the structure brought up to date as the cache does it (the
/// top level rebuilt, the meshes' structures kept).
fn trace_levels(scene: &Scene, camera: &Camera, size: (u32, u32)) -> Result<serde_json::Value> {
    let gen = pinhole::trace::camera::CameraRays::new(camera, size.0, size.1);
    let rays: Vec<_> = (0..size.1)
        .flat_map(|y| (0..size.0).map(move |x| (x, y)))
        .map(|(x, y)| gen.ray(x as f32 + 0.5, y as f32 + 0.5, (0.5, 0.5)))
        .collect();
    let mut out = serde_json::Map::new();
    let mut ids = Vec::new();
    for levels in [Levels::One, Levels::Two] {
        let options = RenderOptions {
            renderer: Renderer::Trace,
            accel: AccelKind::Bvh,
            levels,
            ..RenderOptions::default()
        };
        let mut cache = SceneCache::new();
        cache.prepare(scene, &options)?;
        let ts = cache.trace_scene(scene)?;
        let build = ts.report().build.as_secs_f64() * 1e3;
        let mut tv = vec![0.0; rays.len()];
        let mut id = vec![0; rays.len()];
        ts.closest_hits(&rays, true, &mut tv, &mut id);
        let mut rates = Vec::new();
        for _ in 0..3 {
            let t = Instant::now();
            ts.closest_hits(&rays, true, &mut tv, &mut id);
            rates.push(rays.len() as f64 / t.elapsed().as_secs_f64() / 1e6);
        }
        let mut entry = serde_json::json!({
            "build_ms": round3(build),
            "mrays_per_s": round3(median(&mut rates)),
        });
        if levels == Levels::Two {
            // Move one block: the cache rebuilds the top level only.
            let mut moved = scene.clone();
            let block = moved.nodes[1].children[0];
            let local = moved.nodes[block].local;
            moved.set_local(
                block,
                glam::Mat4::from_translation(glam::Vec3::new(0.5, 0.0, 0.5)) * local,
            );
            cache.prepare(&moved, &options)?;
            if cache.counts().top_rebuilds != 1 {
                return Err(Error::invalid(
                    "moving a node did not rebuild the top level alone",
                ));
            }
            let ts = cache.trace_scene(&moved)?;
            let report = ts.report();
            entry["top_rebuild_ms"] = round3(report.build.as_secs_f64() * 1e3).into();
            entry["mesh_builds"] = report.instances.map_or(0, |i| i.mesh_builds).into();
        }
        out.insert(levels.name().to_string(), entry);
        ids.push(id);
    }
    let same = ids[0].iter().zip(&ids[1]).filter(|(a, b)| a == b).count();
    out.insert(
        "same_hit_fraction".into(),
        round3(same as f64 / rays.len() as f64).into(),
    );
    Ok(serde_json::Value::Object(out))
}
