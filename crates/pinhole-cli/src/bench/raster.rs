//! `pinhole bench raster`: the llvmpipe comparison. Renders the workload's
//! mesh with per-pixel Phong shading, one point light, depth test and
//! back-face culling, and prints the frame times as one JSON line.

use std::path::Path;
use std::time::Instant;

use glam::Vec3;
use pinhole::camera::{Camera, ProjectionKind};
use pinhole::frame::FrameBuffer;
use pinhole::raster::{CullMode, RasterSettings, RasterView, Rasterizer};
use pinhole::scene::{DrawList, Light, Material, Scene};
use pinhole::shade::ShadingMode;
use pinhole::{Error, Result};

use super::measure::{median, round3};
use super::workload::read_workload;

pub fn run(
    workload: &Path,
    threads: Option<usize>,
    frames: usize,
    size: Option<(u32, u32)>,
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
    let draw = DrawList::from_scene(&scene);
    if draw.triangles.len() != w.triangles {
        return Err(Error::parse(
            workload,
            format!(
                "the workload says {} triangles, the mesh has {}",
                w.triangles,
                draw.triangles.len()
            ),
        ));
    }
    let settings = RasterSettings {
        shading: ShadingMode::Phong,
        cull,
        ..RasterSettings::default()
    };
    let view = RasterView::from_camera(&camera);
    let mut fb = FrameBuffer::new(w.width, w.height)?;
    let mut rasterizer = Rasterizer::new();
    let mut times = Vec::with_capacity(*frames);
    for i in 0..frames + 2 {
        let t = Instant::now();
        rasterizer.render(&draw, &view, &settings, &mut fb, None)?;
        if i >= 2 {
            times.push(t.elapsed().as_secs_f64() * 1e3);
        }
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
        "triangles": draw.triangles.len(),
        "size": format!("{}x{}", w.width, w.height),
        "threads": rayon::current_num_threads(),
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
