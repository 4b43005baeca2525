//! `pinhole bench bsp`: the BSP tree's redraw cost against scene size
//! (notes: "Large preprocessing time, but redrawing is O(n)").
//!
//! Scenes of n small cubes at random orientations in a jittered grid; one
//! tree per scene, then the traversal alone and a whole 640x360 frame from
//! each of several eyes on a circle around the scene. The frames render
//! through the facade's `SceneCache`, which keeps the trees; the build and
//! the traversal are timed on those same trees (`SceneCache::bsp_scene`),
//! the tree's size and splits read from the frame's visibility counts.

use std::time::Instant;

use glam::{Mat4, Quat, Vec3};
use pinhole::camera::{Camera, ProjectionKind};
use pinhole::geometry::procedural::cube;
use pinhole::raster::visibility::DrawOrder;
use pinhole::raster::{CullMode, RasterView, Visibility};
use pinhole::render::{FrameStats, RenderOptions, SceneCache};
use pinhole::scene::{Light, Material, Scene};
use pinhole::{Error, Result};

/// n cubes in a cubic grid of spacing 2 (a cube is at most 1.4 across, so
/// none touch), each turned by a hash of its index.
fn cubes(n: usize) -> Result<Scene> {
    let side = (n as f64).cbrt().ceil() as usize;
    let mut s = Scene::default();
    let mesh = cube(1.0)?;
    let mut h: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = || {
        h ^= h << 13;
        h ^= h >> 7;
        h ^= h << 17;
        (h >> 40) as f32 / (1u64 << 24) as f32
    };
    for i in 0..n {
        let (x, y, z) = (i % side, (i / side) % side, i / (side * side));
        let c = (Vec3::new(x as f32, y as f32, z as f32) - (side as f32 - 1.0) * 0.5) * 2.0;
        let axis = Vec3::new(next() - 0.5, next() - 0.5, next() - 0.5).normalize_or(Vec3::Y);
        let m =
            Mat4::from_translation(c) * Mat4::from_quat(Quat::from_axis_angle(axis, next() * 6.0));
        let color = Vec3::new(next(), next(), next()) * 0.8 + 0.1;
        s.add("cube", mesh.clone(), m, Material::plastic(color));
    }
    s.lights
        .push(Light::directional(Vec3::new(-0.4, -1.0, -0.3), Vec3::ONE));
    Ok(s)
}

pub fn run(threads: Option<usize>, frames: usize, base: usize) -> Result<()> {
    crate::args::set_threads(threads)?;
    if frames == 0 || base == 0 {
        return Err(Error::invalid("--frames and --cubes must be at least 1"));
    }
    println!("BSP redraw cost (one tree per scene, {frames} eyes on a circle; 640x360 frames, back-face culling on)");
    println!(
        "{:>9} {:>9} {:>9} {:>9} {:>10} {:>12} {:>11} {:>11}",
        "polygons", "tree", "splits", "build ms", "order ms", "ns/polygon", "frame ms", "frames/s"
    );
    // Through the render facade, as every front end renders: the cache
    // keeps the trees of the scene's draw list between frames.
    let options = RenderOptions {
        visibility: Visibility::Bsp,
        cull_frustum: false,
        shadows: false,
        ..RenderOptions::default()
    };
    for n in [base, base * 4, base * 16] {
        let scene = cubes(n)?;
        let radius = (n as f32).cbrt() * 2.0;
        let cameras: Vec<Camera> = (0..frames)
            .map(|k| {
                let a = k as f32 / frames as f32 * std::f32::consts::TAU;
                let eye = Vec3::new(a.cos() * 2.2 * radius, 0.6 * radius, a.sin() * 2.2 * radius);
                Camera::from_parts(
                    eye,
                    Vec3::ZERO,
                    Vec3::Y,
                    ProjectionKind::Perspective,
                    50f32.to_radians(),
                    16.0 / 9.0,
                    0.2 * radius,
                    5.0 * radius,
                )
            })
            .collect::<Result<_>>()?;
        let mut cache = SceneCache::new();
        cache.prepare(&scene, &options)?;
        // The trees the renders use, built here (the build alone), then the
        // traversal alone: the redraw's ordering work.
        let (bsp, build) = cache.bsp_scene()?;
        let build = build.ok_or_else(|| Error::invalid("the BSP trees were built before"))?;
        let mut order = DrawOrder::default();
        let t = Instant::now();
        for c in &cameras {
            bsp.opaque
                .order(&RasterView::from_camera(c), CullMode::Back, &mut order);
        }
        let order_time = t.elapsed().as_secs_f64() / frames as f64;
        // Whole frames: traversal, setup, overwrite rasterization, shading.
        let first = cache.render(&scene, &cameras[0], 640, 360, &options, None)?;
        let FrameStats::Raster(stats) = first.stats else {
            return Err(Error::invalid("the rasterizer did not run"));
        };
        cache.recycle(first);
        let t = Instant::now();
        for c in &cameras {
            let frame = cache.render(&scene, c, 640, 360, &options, None)?;
            cache.recycle(frame);
        }
        let frame = t.elapsed().as_secs_f64() / frames as f64;
        if cache.counts().bsp_builds != 1 {
            return Err(Error::invalid("the frames built their own BSP trees"));
        }
        let v = stats.visibility;
        println!(
            "{:>9} {:>9} {:>9} {:>9.1} {:>10.3} {:>12.1} {:>11.2} {:>11.1}",
            scene.triangle_count(),
            v.tree_polygons,
            v.splits,
            build.as_secs_f64() * 1e3,
            order_time * 1e3,
            order_time * 1e9 / v.tree_polygons.max(1) as f64,
            frame * 1e3,
            1.0 / frame
        );
    }
    Ok(())
}
