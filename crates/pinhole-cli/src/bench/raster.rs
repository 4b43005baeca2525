//! `pinhole bench raster`: the llvmpipe comparison. Renders the workload's
//! mesh with per-pixel Phong shading, one point light, depth test and
//! back-face culling (and `--msaa N` samples per pixel), and prints the
//! frame times as one JSON line.

use std::path::Path;
use std::time::Instant;

use glam::Vec3;
use pinhole::camera::{Camera, ProjectionKind};
use pinhole::raster::CullMode;
use pinhole::render::{PreparedRenderer, RenderOptions};
use pinhole::scene::{Light, Material, Scene};
use pinhole::shade::ShadingMode;
use pinhole::{Error, Result};

use super::measure::{median, round3};
use super::workload::read_workload;

pub fn run(
    workload: &Path,
    threads: Option<usize>,
    frames: usize,
    size: Option<(u32, u32)>,
    msaa: u32,
) -> Result<()> {
    let (threads, frames, size) = (&threads, &frames, &size);
    if *frames == 0 {
        return Err(Error::invalid("--frames must be at least 1"));
    }
    crate::args::set_threads(*threads)?;
    let mut w = read_workload(workload)?;
    if let Some((width, height)) = *size {
        pinhole::frame::check_size(width, height)?;
        (w.width, w.height) = (width, height);
    }
    let (mesh, _) = pinhole::scene::load::load_model(&w.mesh)?;
    let albedo = Vec3::from(w.material.albedo);
    // The workload's colour = ambient·albedo + max(N·L, 0)·albedo +
    // specular·max(R·V, 0)^shininess: I_a = 1, k_a O_a = ambient·albedo.
    let material = Material {
        name: "workload".into(),
        ambient: albedo * w.material.ambient,
        diffuse: albedo,
        specular: Vec3::splat(w.material.specular),
        shininess: w.material.shininess,
        ..Material::default()
    };
    let mut scene = Scene {
        ambient: Vec3::ONE,
        background: Vec3::ZERO,
        ..Scene::default()
    };
    scene.add("workload", mesh, glam::Mat4::IDENTITY, material);
    scene
        .lights
        .push(Light::point(Vec3::from(w.light.position), Vec3::ONE));
    let c = &w.camera;
    let camera = Camera::from_parts(
        c.eye.into(),
        c.target.into(),
        c.up.into(),
        ProjectionKind::Perspective,
        c.fovy_deg.to_radians(),
        w.width as f32 / w.height as f32,
        c.near,
        c.far,
    )?;
    let cull: CullMode = w.cull.parse().map_err(Error::InvalidParameter)?;
    if scene.triangle_count() != w.triangles {
        return Err(Error::parse(
            workload,
            format!(
                "the workload says {} triangles, the mesh has {}",
                w.triangles,
                scene.triangle_count()
            ),
        ));
    }
    // Through the render facade's prepared renderer, as every front end
    // renders: the scene is prepared once, each frame reuses its draw list
    // and buffers (the frame buffer given back after each frame).
    let options = RenderOptions {
        shading: ShadingMode::Phong,
        cull,
        shadows: false,
        cull_frustum: false,
        threads: *threads,
        msaa,
        ..RenderOptions::default()
    };
    let mut renderer = PreparedRenderer::new(scene, options)?;
    let mut times = Vec::with_capacity(*frames);
    for i in 0..frames + 2 {
        let t = Instant::now();
        let frame = renderer.render(&camera, w.width, w.height)?;
        if i >= 2 {
            times.push(t.elapsed().as_secs_f64() * 1e3);
        }
        renderer.recycle(frame);
    }
    let median = median(&mut times);
    let name = w
        .mesh
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let line = serde_json::json!({
        "work": "raster",
        "mesh": name,
        "triangles": w.triangles,
        "size": format!("{}x{}", w.width, w.height),
        "threads": rayon::current_num_threads(),
        "msaa": msaa,
        "frame_ms": {
            "median": round3(median),
            "min": round3(times[0]),
            "max": round3(times[times.len() - 1]),
            "n": times.len(),
        },
    });
    println!("{line}");
    Ok(())
}
