//! `pinhole bench frame`: a whole frame of the workload through the render
//! facade's prepared renderer, with either renderer and the outputs asked
//! for (`color`, `depth`, `normal`, `albedo`, `instance_id`,
//! `triangle_id`), optionally with shadows: the library's own time for the
//! frames a binding or the batch runner asks for, without them. It is the
//! reference the many-views benchmark (issue 21) divides the Python
//! frame's time by: rays (or rasterization) plus the shading of those
//! outputs, nothing else.

use std::path::Path;
use std::time::Instant;

use pinhole::frame::{AuxParts, OUTPUT_NAMES};
use pinhole::raster::CullMode;
use pinhole::render::{PreparedRenderer, RenderOptions, Renderer};
use pinhole::shade::ShadingMode;
use pinhole::{Error, Result};

use super::measure::{median, round3};
use super::workload::{read_workload, scene_and_camera};

/// The frame's settings.
pub struct FrameBench<'a> {
    pub workload: &'a Path,
    pub renderer: Renderer,
    pub outputs: &'a [String],
    pub shadows: bool,
    pub threads: Option<usize>,
    pub frames: usize,
    pub size: Option<(u32, u32)>,
}

/// A workload's frames timed through the prepared renderer.
pub struct Measured {
    /// The mesh file's stem.
    pub mesh: String,
    /// Its triangles.
    pub triangles: usize,
    /// `WIDTHxHEIGHT`.
    pub size: String,
    /// Median, min, max and count of the frame times (ms), as JSON.
    pub frame_ms: serde_json::Value,
}

/// Times `frames` frames (after two warm-up frames) of the workload at
/// `path` (at `size` instead of its own when given) through the render
/// facade's prepared renderer, as every front end renders: the scene is
/// prepared once, each frame reuses its draw list and buffers (the frame
/// given back after each). `options` gets the workload's cull mode.
pub fn measure(
    path: &Path,
    size: Option<(u32, u32)>,
    frames: usize,
    options: impl FnOnce(CullMode) -> RenderOptions,
) -> Result<Measured> {
    if frames == 0 {
        return Err(Error::invalid("--frames must be at least 1"));
    }
    let mut w = read_workload(path)?;
    if let Some((width, height)) = size {
        pinhole::frame::check_size(width, height)?;
        (w.width, w.height) = (width, height);
    }
    let (scene, camera) = scene_and_camera(&w, path)?;
    let cull: CullMode = w.cull.parse().map_err(Error::InvalidParameter)?;
    let mut renderer = PreparedRenderer::new(scene, options(cull))?;
    let mut times = Vec::with_capacity(frames);
    for i in 0..frames + 2 {
        let t = Instant::now();
        let frame = renderer.render(&camera, w.width, w.height)?;
        if i >= 2 {
            times.push(t.elapsed().as_secs_f64() * 1e3);
        }
        renderer.recycle(frame);
    }
    let median = median(&mut times);
    Ok(Measured {
        mesh: w
            .mesh
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default(),
        triangles: w.triangles,
        size: format!("{}x{}", w.width, w.height),
        frame_ms: serde_json::json!({
            "median": round3(median),
            "min": round3(times[0]),
            "max": round3(times[times.len() - 1]),
            "n": times.len(),
        }),
    })
}

pub fn run(b: &FrameBench) -> Result<()> {
    if b.outputs.is_empty() {
        return Err(Error::invalid("--outputs is empty"));
    }
    for o in b.outputs {
        if !OUTPUT_NAMES.contains(&o.as_str()) {
            return Err(Error::invalid(format!(
                "--outputs: unknown output '{o}' (expected {})",
                OUTPUT_NAMES.join(", ")
            )));
        }
    }
    crate::args::set_threads(b.threads)?;
    let aux_parts = AuxParts::from_outputs(b.outputs);
    // As the Python bindings set them for these outputs.
    let m = measure(b.workload, b.size, b.frames, |cull| RenderOptions {
        renderer: b.renderer,
        shading: ShadingMode::Phong,
        cull,
        shadows: b.shadows,
        cull_frustum: false,
        threads: b.threads,
        aux: aux_parts.any(),
        aux_parts,
        color: b.outputs.iter().any(|o| o == "color"),
        ..RenderOptions::default()
    })?;
    let line = serde_json::json!({
        "work": "frame",
        "renderer": b.renderer.to_string(),
        "outputs": b.outputs,
        "shadows": b.shadows,
        "mesh": m.mesh,
        "triangles": m.triangles,
        "size": m.size,
        "threads": rayon::current_num_threads(),
        "frame_ms": m.frame_ms,
    });
    println!("{line}");
    Ok(())
}
