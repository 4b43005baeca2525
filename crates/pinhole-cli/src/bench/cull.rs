//! `pinhole bench cull`: view frustum culling on the instanced field, culled
//! against unculled frames (without and with shadows, images checked
//! identical), and optionally the ray tracer's two-level structure against
//! the flat one.

use std::time::Instant;

use pinhole::camera::{Camera, ProjectionKind};
use pinhole::frame::FrameBuffer;
use pinhole::raster::{RasterSettings, RasterView, Rasterizer};
use pinhole::scene::cull::{FrustumCuller, SceneBounds};
use pinhole::scene::{DrawList, Scene};
use pinhole::trace::accel::instance::Levels;
use pinhole::trace::accel::AccelKind;
use pinhole::trace::TraceScene;
use pinhole::{Error, Result};

use super::measure::{median, round3};

/// `pinhole bench cull`: the field of `n × n` instances seen from over a
/// corner; per frame, culled (cull + visible draw list + render) against
/// unculled (full draw list + render), end to end, after checking the two
/// images are identical; with `trace`, the ray tracer's two-level
/// structure against the flat one on the same scene and view.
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
    let view = RasterView::from_camera(&camera);
    let settings = RasterSettings::default();
    let mut rasterizer = Rasterizer::new();
    let mut fb = FrameBuffer::new(size.0, size.1)?;
    let mut other = FrameBuffer::new(size.0, size.1)?;
    let t = Instant::now();
    let bounds = SceneBounds::new(&scene);
    let bounds_ms = t.elapsed().as_secs_f64() * 1e3;
    let mut culler = FrustumCuller::new();
    // One frame of each, compared, as warm-up.
    let visible = culler.cull(&scene, &bounds, &camera.clip_from_world());
    rasterizer.render(&visible.draw_list(&scene), &view, &settings, &mut fb, None)?;
    rasterizer.render(
        &DrawList::from_scene(&scene),
        &view,
        &settings,
        &mut other,
        None,
    )?;
    if fb.color != other.color || fb.depth != other.depth {
        return Err(Error::invalid(
            "the culled image differs from the unculled one",
        ));
    }
    let (mut culled, mut full) = (Vec::new(), Vec::new());
    for _ in 0..frames {
        let t = Instant::now();
        let v = culler.cull(&scene, &bounds, &camera.clip_from_world());
        let d = v.draw_list(&scene);
        rasterizer.render(&d, &view, &settings, &mut fb, None)?;
        culled.push(t.elapsed().as_secs_f64() * 1e3);
        let t = Instant::now();
        let d = DrawList::from_scene(&scene);
        rasterizer.render(&d, &view, &settings, &mut other, None)?;
        full.push(t.elapsed().as_secs_f64() * 1e3);
    }
    let (c, f) = (median(&mut culled), median(&mut full));
    let s = &visible.stats;
    let mut line = serde_json::json!({
        "work": "cull",
        "instances": scene.objects.len(),
        "triangles": scene.triangle_count(),
        "size": format!("{}x{}", size.0, size.1),
        "threads": rayon::current_num_threads(),
        "frames": frames,
        "bounds_ms": round3(bounds_ms),
        "culled_frame_ms": round3(c),
        "unculled_frame_ms": round3(f),
        "speedup": round3(f / c),
        "nodes": {"tested": s.nodes_tested, "outside": s.nodes_outside, "inside": s.nodes_inside, "intersecting": s.nodes_intersecting},
        "objects_drawn": visible.objects.len(),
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

/// The same comparison with shadow maps on, through `pinhole::render`:
/// culled, the camera's objects and the casters culled per light
/// (`raster::shadow::casters`); unculled, the whole scene for both. The images
/// must be identical.
fn shadowed_frames(
    scene: &pinhole::scene::Scene,
    camera: &pinhole::camera::Camera,
    size: (u32, u32),
    frames: usize,
) -> Result<serde_json::Value> {
    let options = |cull_frustum| pinhole::render::RenderOptions {
        cull_frustum,
        ..pinhole::render::RenderOptions::default()
    };
    let (on, off) = (options(true), options(false));
    let render = |o: &pinhole::render::RenderOptions| {
        pinhole::render::render(scene, camera, size.0, size.1, o, None)
    };
    let (a, b) = (render(&on)?, render(&off)?);
    if a.fb.color != b.fb.color || a.fb.depth != b.fb.depth {
        return Err(Error::invalid(
            "with shadows, the culled image differs from the unculled one",
        ));
    }
    let (mut culled, mut full) = (Vec::new(), Vec::new());
    for _ in 0..frames {
        let t = Instant::now();
        render(&on)?;
        culled.push(t.elapsed().as_secs_f64() * 1e3);
        let t = Instant::now();
        render(&off)?;
        full.push(t.elapsed().as_secs_f64() * 1e3);
    }
    let (c, f) = (median(&mut culled), median(&mut full));
    let casters = a.casters.map(|(s, _)| s).unwrap_or_default();
    Ok(serde_json::json!({
        "culled_frame_ms": round3(c),
        "unculled_frame_ms": round3(f),
        "speedup": round3(f / c),
        "caster_passes": casters.passes,
        "casters_kept": casters.kept,
        "casters_culled": casters.culled,
        "identical": true,
    }))
}

/// Flat against two-level tracing of primary rays on `scene`: build time,
/// a node moved and the structure updated, rays per second, and the share
/// of identical hits.
fn trace_levels(scene: &Scene, camera: &Camera, size: (u32, u32)) -> Result<serde_json::Value> {
    let draw = DrawList::from_scene(scene);
    let gen = pinhole::trace::camera::CameraRays::new(camera, size.0, size.1);
    let rays: Vec<_> = (0..size.1)
        .flat_map(|y| (0..size.0).map(move |x| (x, y)))
        .map(|(x, y)| gen.ray(x as f32 + 0.5, y as f32 + 0.5, (0.5, 0.5)))
        .collect();
    let mut out = serde_json::Map::new();
    let mut ids = Vec::new();
    for levels in [Levels::One, Levels::Two] {
        let t = Instant::now();
        let ts = TraceScene::with_levels(scene, &draw, AccelKind::Bvh, levels)?;
        let build = t.elapsed().as_secs_f64() * 1e3;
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
        if let Some(mut inst) = ts.into_instances() {
            // Move one block and update: the top level only.
            let mut moved = scene.clone();
            let block = moved.nodes[1].children[0];
            let local = moved.nodes[block].local;
            moved.set_local(
                block,
                glam::Mat4::from_translation(glam::Vec3::new(0.5, 0.0, 0.5)) * local,
            );
            let t = Instant::now();
            inst.refit(&moved)?;
            entry["refit_ms"] = round3(t.elapsed().as_secs_f64() * 1e3).into();
            let t = Instant::now();
            inst.rebuild_top(&moved)?;
            entry["top_rebuild_ms"] = round3(t.elapsed().as_secs_f64() * 1e3).into();
            entry["mesh_builds"] = inst.mesh_builds().into();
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
