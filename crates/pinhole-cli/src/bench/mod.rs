//! `pinhole bench`: runs the peers' workloads (`shared/peers/workload.py`
//! writes them) so that pinhole's figures can be divided by llvmpipe's and
//! Embree's, and the renderer's own measurements (structures, culling,
//! BSP, shadows).
//!
//! One file per bench (`raster`, `frame`, `trace`, `cull`, `bsp`, `shadow`), each
//! using `workload` (the peers' files) and `measure` (median, rounding);
//! only `run`, here, dispatches to them. A bench flag that is a render
//! setting (`--threads`, `--accel`, `--levels`, `--shadow-map-size`,
//! `--shadow-filter`) takes its values, help and default from the settings
//! table, as `pinhole render`'s flags do.

mod bsp;
mod cull;
mod frame;
mod measure;
mod raster;
mod shadow;
mod trace;
mod workload;

use std::path::PathBuf;

use clap::builder::PossibleValuesParser;
use clap::Subcommand;
use pinhole::raster::shadow::MapSize;
use pinhole::raster::ShadowFilter;
use pinhole::render::Renderer;
use pinhole::scene::builtin;
use pinhole::trace::accel::instance::Levels;
use pinhole::trace::accel::AccelKind;
use pinhole::Result;

use crate::args::{parse_size, setting_help, setting_parser, table_setting};
use trace::RaySet;

/// The help of a bench flag that is the render setting `name`: the
/// table's, as `pinhole render` shows it.
fn help(name: &str) -> String {
    setting_help(table_setting(name))
}

#[derive(Subcommand, Debug)]
pub enum BenchCommand {
    /// The llvmpipe workload: a mesh at the workload's size with per-pixel
    /// Phong shading, one point light, depth test and back-face culling.
    Raster {
        /// A NAME.workload.json written by shared/peers/workload.py.
        #[arg(long)]
        workload: PathBuf,
        #[arg(long, value_parser = setting_parser::<usize>("threads"), help = help("threads"))]
        threads: Option<usize>,
        /// Frames to time (after two warm-up frames).
        #[arg(long, default_value_t = 20)]
        frames: usize,
        /// Render at this size instead of the workload's (same vertical
        /// field of view), to measure how time grows with pixels.
        #[arg(long, value_parser = parse_size)]
        size: Option<(u32, u32)>,
        #[arg(long, value_parser = setting_parser::<u32>("msaa"), help = help("msaa"), default_value_t = 1)]
        msaa: u32,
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
        #[arg(long, value_parser = setting_parser::<usize>("threads"), help = help("threads"))]
        threads: Option<usize>,
        #[arg(long, value_parser = setting_parser::<AccelKind>("accel"),
              default_value = table_setting("accel").default, help = help("accel"))]
        accel: AccelKind,
        /// Passes over all rays to time (after one warm-up pass).
        #[arg(long, default_value_t = 5)]
        passes: usize,
        // The table's `levels` (here over the single instance), but one by
        // default: the bench times the flat structure unless asked.
        #[arg(long, value_parser = setting_parser::<Levels>("levels"),
              default_value = "one", help = help("levels"))]
        levels: Levels,
    },
    /// A whole frame of the workload through the prepared renderer, with
    /// either renderer and the outputs asked for: the library's time for
    /// the frames the Python bindings and the batch runner ask for.
    Frame {
        /// A NAME.workload.json written by shared/peers/workload.py.
        #[arg(long)]
        workload: PathBuf,
        #[arg(long, value_parser = setting_parser::<Renderer>("renderer"),
              default_value = table_setting("renderer").default, help = help("renderer"))]
        renderer: Renderer,
        /// The outputs, comma-separated: color, depth, normal, albedo,
        /// instance_id, triangle_id.
        #[arg(long, value_delimiter = ',', default_value = "color")]
        outputs: Vec<String>,
        /// With shadows (shadow maps in the rasterizer, shadow rays in the
        /// ray tracer).
        #[arg(long)]
        shadows: bool,
        #[arg(long, value_parser = setting_parser::<usize>("threads"), help = help("threads"))]
        threads: Option<usize>,
        /// Frames to time (after two warm-up frames).
        #[arg(long, default_value_t = 20)]
        frames: usize,
        /// Render at this size instead of the workload's.
        #[arg(long, value_parser = parse_size)]
        size: Option<(u32, u32)>,
    },
    /// Every acceleration structure on the built-in "teapot in a stadium"
    /// scene: build time, memory, rays per second and work per ray.
    Accel {
        #[arg(long, value_parser = setting_parser::<usize>("threads"), help = help("threads"))]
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
        #[arg(long, value_parser = setting_parser::<usize>("threads"), help = help("threads"))]
        threads: Option<usize>,
        /// Also time the ray tracer's two-level structure against the
        /// flat one on the same scene (build, refit, primary rays).
        #[arg(long)]
        trace: bool,
    },
    /// BSP redraw cost at three scene sizes: one tree per scene, then the
    /// back-to-front traversal (and a whole frame) from several eyes.
    Bsp {
        #[arg(long, value_parser = setting_parser::<usize>("threads"), help = help("threads"))]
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
        #[arg(long, value_parser = setting_parser::<MapSize>("shadow_map_size"),
              default_value = table_setting("shadow_map_size").default, help = help("shadow_map_size"))]
        shadow_map_size: MapSize,
        #[arg(long, value_parser = setting_parser::<ShadowFilter>("shadow_filter"),
              default_value = table_setting("shadow_filter").default, help = help("shadow_filter"))]
        shadow_filter: ShadowFilter,
        /// Timed frames per measurement (median; after one warm-up).
        #[arg(long, default_value_t = 9)]
        frames: usize,
        #[arg(long, value_parser = setting_parser::<usize>("threads"), help = help("threads"))]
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
            msaa,
        } => raster::run(workload, *threads, *frames, *size, *msaa),
        BenchCommand::Trace {
            workload,
            rays,
            threads,
            accel,
            passes,
            levels,
        } => trace::run(workload, *rays, *threads, *accel, *passes, *levels),
        BenchCommand::Frame {
            workload,
            renderer,
            outputs,
            shadows,
            threads,
            frames,
            size,
        } => frame::run(&frame::FrameBench {
            workload,
            renderer: *renderer,
            outputs,
            shadows: *shadows,
            threads: *threads,
            frames: *frames,
            size: *size,
        }),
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
