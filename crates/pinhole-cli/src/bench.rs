//! `pinhole bench`: runs the peers' workloads (`shared/peers/workload.py`
//! writes them) so that pinhole's figures can be divided by llvmpipe's.

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Subcommand;
use glam::Vec3;
use pinhole::camera::{Camera, ProjectionKind};
use pinhole::frame::FrameBuffer;
use pinhole::raster::{CullMode, RasterSettings, RasterView, Rasterizer};
use pinhole::scene::{DrawList, Light, Material, Scene};
use pinhole::shade::ShadingMode;
use pinhole::{Error, Result};
use serde::Deserialize;

#[derive(Subcommand, Debug)]
pub enum BenchCommand {
    /// The llvmpipe workload: a mesh at the workload's size with per-pixel
    /// Phong shading, one point light, depth test and back-face culling.
    Raster {
        /// A NAME.workload.json written by shared/peers/workload.py.
        #[arg(long)]
        workload: PathBuf,
        /// Worker threads (default: one per core).
        #[arg(long)]
        threads: Option<usize>,
        /// Frames to time (after two warm-up frames).
        #[arg(long, default_value_t = 20)]
        frames: usize,
        /// Render at this size instead of the workload's (same vertical
        /// field of view), to measure how time grows with pixels.
        #[arg(long, value_parser = crate::args::parse_size)]
        size: Option<(u32, u32)>,
    },
    /// The Embree workload: build the acceleration structure over the mesh,
    /// then find the closest hit (distance and triangle) of every ray.
    Trace {
        /// A NAME.workload.json written by shared/peers/workload.py.
        #[arg(long)]
        workload: PathBuf,
        /// coherent (one ray per pixel centre from the eye) or incoherent
        /// (the workload's random rays).
        #[arg(long, default_value = "coherent")]
        rays: RaySet,
        /// Worker threads (default: one per core).
        #[arg(long)]
        threads: Option<usize>,
        /// Acceleration structure.
        #[arg(long, default_value = "bvh")]
        accel: pinhole::trace::accel::AccelKind,
        /// Passes over all rays to time (after one warm-up pass).
        #[arg(long, default_value_t = 5)]
        passes: usize,
        /// One structure, or the two-level one (a per-mesh structure under
        /// an instance BVH, here over the single instance).
        #[arg(long, default_value = "one")]
        levels: pinhole::trace::accel::instance::Levels,
    },
    /// Every acceleration structure on the built-in "teapot in a stadium"
    /// scene: build time, memory, rays per second and work per ray.
    Accel {
        /// Worker threads (default: one per core).
        #[arg(long)]
        threads: Option<usize>,
        /// Include brute force (slow: every ray tests every triangle).
        #[arg(long)]
        with_brute_force: bool,
    },
    /// View frustum culling on a field of instanced shapes seen from over
    /// a corner: culled against unculled rendering, end to end (cull +
    /// draw list + render), after checking the images are identical.
    Cull {
        /// Instances per side of the field (n × n).
        #[arg(long, default_value_t = 50)]
        grid: usize,
        /// Image size.
        #[arg(long, default_value = "1280x720", value_parser = crate::args::parse_size)]
        size: (u32, u32),
        /// Frames to time of each.
        #[arg(long, default_value_t = 5)]
        frames: usize,
        /// Worker threads (default: one per core).
        #[arg(long)]
        threads: Option<usize>,
        /// Also time the ray tracer's two-level structure against the
        /// flat one on the same scene (build, refit, primary rays).
        #[arg(long)]
        trace: bool,
    },
    /// BSP redraw cost at three scene sizes: one tree per scene, then the
    /// back-to-front traversal (and a whole frame) from several eyes.
    Bsp {
        /// Worker threads (default: one per core).
        #[arg(long)]
        threads: Option<usize>,
        /// Viewpoints to time per size.
        #[arg(long, default_value_t = 16)]
        frames: usize,
        /// Cubes (12 triangles each) of the smallest scene; the others have
        /// 4× and 16× as many.
        #[arg(long, default_value_t = 1000)]
        cubes: usize,
    },
    /// Shadow maps: frame time with shadows off and on, per light, against
    /// a depth-only pass of the camera's view.
    Shadows {
        /// The built-in scene.
        #[arg(long, value_enum, default_value_t = crate::cull::Builtin::Default)]
        builtin: crate::cull::Builtin,
        /// Image size, WIDTHxHEIGHT.
        #[arg(long, default_value = "1280x720", value_parser = crate::args::parse_size)]
        size: (u32, u32),
        /// Shadow map size, texels per side, or auto (the frame's longer side).
        #[arg(long, default_value = "auto")]
        shadow_map_size: pinhole::raster::shadow::MapSize,
        /// Shadow map filter: none or pcf.
        #[arg(long, default_value = "pcf")]
        shadow_filter: pinhole::raster::ShadowFilter,
        /// Timed frames per measurement (median; after one warm-up).
        #[arg(long, default_value_t = 9)]
        frames: usize,
        /// Worker threads (default: one per core).
        #[arg(long)]
        threads: Option<usize>,
    },
}

/// The two ray sets of the peers' workload.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum RaySet {
    /// One ray per pixel centre from the eye, row 0 at the top.
    Coherent,
    /// The workload's random rays (origins and directions in .npy files).
    Incoherent,
}

#[derive(Deserialize)]
pub(crate) struct Workload {
    pub(crate) mesh: PathBuf,
    pub(crate) triangles: usize,
    pub(crate) width: u32,
    pub(crate) height: u32,
    pub(crate) camera: WorkCamera,
    light: WorkLight,
    material: WorkMaterial,
    cull: String,
    pub(crate) rays: Option<WorkRays>,
}

#[derive(Deserialize)]
pub(crate) struct WorkRays {
    pub(crate) incoherent: WorkRayFiles,
}

#[derive(Deserialize)]
pub(crate) struct WorkRayFiles {
    pub(crate) origins: PathBuf,
    pub(crate) directions: PathBuf,
    pub(crate) count: usize,
}

#[derive(Deserialize)]
pub(crate) struct WorkCamera {
    pub(crate) eye: [f32; 3],
    pub(crate) target: [f32; 3],
    pub(crate) up: [f32; 3],
    pub(crate) fovy_deg: f32,
    pub(crate) near: f32,
    pub(crate) far: f32,
}

#[derive(Deserialize)]
struct WorkLight {
    position: [f32; 3],
}

#[derive(Deserialize)]
struct WorkMaterial {
    albedo: [f32; 3],
    ambient: f32,
    specular: f32,
    shininess: f32,
}

pub(crate) fn read_workload(path: &Path) -> Result<Workload> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    serde_json::from_str(&text).map_err(|e| Error::Parse {
        file: path.to_path_buf(),
        line: Some(e.line()),
        message: e.to_string(),
    })
}

pub fn run(cmd: &BenchCommand) -> Result<()> {
    match cmd {
        BenchCommand::Raster {
            workload,
            threads,
            frames,
            size,
        } => raster(workload, *threads, *frames, *size),
        BenchCommand::Trace {
            workload,
            rays,
            threads,
            accel,
            passes,
            levels,
        } => crate::bench_trace::run(workload, *rays, *threads, *accel, *passes, *levels),
        BenchCommand::Accel {
            threads,
            with_brute_force,
        } => crate::bench_trace::accel_table(*threads, *with_brute_force),
        BenchCommand::Shadows {
            builtin,
            size,
            shadow_map_size,
            shadow_filter,
            frames,
            threads,
        } => crate::bench_shadow::run(
            *builtin,
            *size,
            *shadow_map_size,
            *shadow_filter,
            *frames,
            *threads,
        ),
        BenchCommand::Cull {
            grid,
            size,
            frames,
            threads,
            trace,
        } => crate::cull::bench(*grid, *size, *frames, *threads, *trace),
        BenchCommand::Bsp {
            threads,
            frames,
            cubes,
        } => crate::bench_bsp::run(*threads, *frames, *cubes),
    }
}

fn raster(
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
        return Err(Error::invalid(format!(
            "{}: the workload says {} triangles, the mesh has {}",
            workload.display(),
            w.triangles,
            draw.triangles.len()
        )));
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
    times.sort_by(f64::total_cmp);
    let median = if times.len() % 2 == 1 {
        times[times.len() / 2]
    } else {
        0.5 * (times[times.len() / 2 - 1] + times[times.len() / 2])
    };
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

pub(crate) fn round3(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}
