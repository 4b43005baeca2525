//! `pinhole bench`: runs the peers' workloads (`shared/peers/workload.py`
//! writes them) so that pinhole's figures can be divided by llvmpipe's and
//! Embree's, and the renderer's own measurements (structures, culling,
//! BSP, shadows).
//!
//! One file per bench (`raster`, `trace`, `cull`, `bsp`, `shadow`), each
//! using `workload` (the peers' files) and `measure` (median, rounding);
//! only `run`, here, dispatches to them.

mod bsp;
mod cull;
mod measure;
mod raster;
mod shadow;
mod trace;
mod workload;

use std::path::PathBuf;

use clap::builder::PossibleValuesParser;
use clap::Subcommand;
use pinhole::scene::builtin;
use pinhole::Result;

use crate::args::parse_size;
use trace::RaySet;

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
        #[arg(long, value_parser = parse_size)]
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
        #[arg(long, default_value = "1280x720", value_parser = parse_size)]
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
        #[arg(long, default_value = "default", value_parser = PossibleValuesParser::new(builtin::NAMES))]
        builtin: String,
        /// Image size, WIDTHxHEIGHT.
        #[arg(long, default_value = "1280x720", value_parser = parse_size)]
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

pub fn run(cmd: &BenchCommand) -> Result<()> {
    match cmd {
        BenchCommand::Raster {
            workload,
            threads,
            frames,
            size,
        } => raster::run(workload, *threads, *frames, *size),
        BenchCommand::Trace {
            workload,
            rays,
            threads,
            accel,
            passes,
            levels,
        } => trace::run(workload, *rays, *threads, *accel, *passes, *levels),
        BenchCommand::Accel {
            threads,
            with_brute_force,
        } => trace::accel_table(*threads, *with_brute_force),
        BenchCommand::Shadows {
            builtin,
            size,
            shadow_map_size,
            shadow_filter,
            frames,
            threads,
        } => shadow::run(
            builtin,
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
        } => cull::run(*grid, *size, *frames, *threads, *trace),
        BenchCommand::Bsp {
            threads,
            frames,
            cubes,
        } => bsp::run(*threads, *frames, *cubes),
    }
}
