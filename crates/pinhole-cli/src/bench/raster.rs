//! `pinhole bench raster`: the llvmpipe comparison. Renders the workload's
//! mesh with per-pixel Phong shading, one point light, depth test and
//! back-face culling (and `--msaa N` samples per pixel), and prints the
//! frame times as one JSON line.

use std::path::Path;

use pinhole::render::RenderOptions;
use pinhole::shade::ShadingMode;
use pinhole::Result;

pub fn run(
    workload: &Path,
    threads: Option<usize>,
    frames: usize,
    size: Option<(u32, u32)>,
    msaa: u32,
) -> Result<()> {
    crate::args::set_threads(threads)?;
    let m = super::frame::measure(workload, size, frames, |cull| RenderOptions {
        shading: ShadingMode::Phong,
        cull,
        shadows: false,
        cull_frustum: false,
        threads,
        msaa,
        ..RenderOptions::default()
    })?;
    let line = serde_json::json!({
        "work": "raster",
        "mesh": m.mesh,
        "triangles": m.triangles,
        "size": m.size,
        "threads": rayon::current_num_threads(),
        "msaa": msaa,
        "frame_ms": m.frame_ms,
    });
    println!("{line}");
    Ok(())
}
