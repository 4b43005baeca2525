//! `pinhole render`: load or build a scene, place the camera, render
//! through the library's facade (`pinhole::render`), write the PNG (and
//! the depth array) or the SVG, print the statistics.
//!
//! `flags` holds the command's arguments; `scene_file` fills the flags not
//! given from a scene file; `scene` builds the scene and camera; `output`
//! checks and writes the files; `stats` prints `--stats`. Only `run`, here,
//! uses them all; none of them uses another command.

mod flags;
mod output;
mod scene;
mod scene_file;
mod stats;

use std::time::{Duration, Instant};

use clap::ArgMatches;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use pinhole::frame::check_size;
use pinhole::render::{FrameStats, RenderOptions};
use pinhole::{Error, Result};

pub use flags::{setting_args, RenderArgs};

/// Renders as the flags say; `matches` (the render subcommand's) tells
/// which flags were given, so a scene file fills in the others.
pub fn run(args: &RenderArgs, matches: Option<&ArgMatches>) -> Result<()> {
    let Prepared {
        args,
        options,
        scene,
        camera,
        vector,
        start,
    } = prepare(args, matches)?;
    let args = &args;
    let (width, height) = args.size;
    if vector {
        return output::write_vector(args, &scene, &camera, &options, start);
    }
    let bar = ProgressBar::with_draw_target(Some(100), ProgressDrawTarget::hidden());
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {percent}% tiles")
            .expect("a valid template")
            .progress_chars("=> "),
    );
    let render_start = Instant::now();
    let shown = std::sync::atomic::AtomicBool::new(false);
    let progress = |done: usize, total: usize| {
        // Only renders that last longer than about a second get a bar.
        if render_start.elapsed() > Duration::from_secs(1)
            && !shown.swap(true, std::sync::atomic::Ordering::Relaxed)
        {
            bar.set_draw_target(ProgressDrawTarget::stderr());
        }
        bar.set_position((done * 100 / total.max(1)) as u64);
    };
    let frame = pinhole::render::render(&scene, &camera, width, height, &options, Some(&progress));
    bar.finish_and_clear();
    let frame = frame?;
    if args.stats {
        stats::print_cull_stats(frame.cull.as_ref(), frame.cull_time);
        if let Some((c, time)) = &frame.casters {
            eprintln!(
                "shadow casters: culled against {} depth passes: {} objects kept ({} triangles), {} culled ({:.1} ms with the bounds and the draw list)",
                c.passes,
                c.kept,
                c.triangles,
                c.culled,
                time.as_secs_f64() * 1e3
            );
        }
        match &frame.stats {
            FrameStats::Raster(s) => stats::print_raster_stats(s, options.visibility),
            FrameStats::Trace(s) => stats::print_trace_stats(s),
        }
    }
    let drawn = match &frame.stats {
        FrameStats::Raster(s) => format!("{} drawn", s.setup.binned),
        FrameStats::Trace(_) => format!("traced with {}", options.accel),
    };
    let (fb, aux) = (frame.fb, frame.aux);
    // Culling is not counted: `--stats` gives its time on its own line.
    let render_time = render_start
        .elapsed()
        .saturating_sub(frame.cull_time.unwrap_or_default());
    output::write_raster(args, &fb, aux.as_ref())?;
    eprintln!(
        "{}x{}, {} triangles ({drawn}), render {:.1} ms, total {:.1} ms -> {}",
        width,
        height,
        scene.triangle_count(),
        render_time.as_secs_f64() * 1e3,
        start.elapsed().as_secs_f64() * 1e3,
        args.output.display()
    );
    Ok(())
}

/// What `render` draws, from its flags: the scene (lit), the camera, the
/// settings, and the flags with a scene file's filled in. Every command
/// that renders a scene as `render` does (`scanout --scene`) goes through
/// it, so both show the same image.
pub struct Prepared {
    /// The flags, a scene file's camera and size filled in.
    pub args: RenderArgs,
    /// The settings: the table's defaults, a scene file's, the flags'.
    pub options: RenderOptions,
    /// The scene, lit when the model has no lights.
    pub scene: pinhole::scene::Scene,
    /// The camera.
    pub camera: pinhole::camera::Camera,
    /// Whether the output is the SVG wireframe.
    pub vector: bool,
    /// When the work began.
    pub start: Instant,
}

/// Checks the flags and builds the scene, camera and settings of a render:
/// everything before the render itself.
pub fn prepare(args: &RenderArgs, matches: Option<&ArgMatches>) -> Result<Prepared> {
    // The table's defaults, then the scene file's camera and [render]
    // table, then the flags given.
    let mut options = RenderOptions::default();
    let (args, file_scene) = scene_file::with_scene_file(args, &mut options, matches)?;
    let args = &args;
    flags::apply_settings(&mut options, matches)?;
    options.measure_rays = args.stats;
    for w in flags::ignored_flags(options.renderer, matches) {
        eprintln!("warning: {w}");
    }
    let (width, height) = args.size;
    check_size(width, height)?;
    crate::args::set_threads(options.threads)?;
    let vector = args
        .output
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("svg"));
    if let Some(ext) = args.output.extension() {
        if !ext.eq_ignore_ascii_case("png") && !ext.eq_ignore_ascii_case("exr") && !vector {
            return Err(Error::invalid(format!(
                "{}: the output must be a .png, .exr or .svg file",
                args.output.display()
            )));
        }
    }
    output::check_output(&args.output)?;
    let exr = output::is_exr(&args.output);
    if args.hdr && !exr {
        return Err(Error::invalid(
            "--hdr needs an .exr output (a PNG is 8-bit)",
        ));
    }
    for path in output::aov_paths(args) {
        output::check_output(&path)?;
    }
    // The EXR's layers and the --aov files need the auxiliary buffers.
    options.aux = exr || !args.aov.is_empty();
    if let Some(s) = &options.scissor {
        s.validate(width, height)?;
    }
    output::check_vector_and_cmyk(args, &options, vector)?;
    options.shadow_settings(width, height)?;
    if let Some(depth) = &args.depth_out {
        if !depth
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("npy"))
        {
            return Err(Error::invalid(format!(
                "{}: the depth output must be a .npy file",
                depth.display()
            )));
        }
        output::check_output(depth)?;
    }
    let start = Instant::now();
    let (mut scene, cameras) = match file_scene {
        Some(scene) => (scene, Vec::new()),
        None => scene::build_scene(args)?,
    };
    for w in pinhole::render::prepare_scene(&mut scene, &options)? {
        eprintln!("warning: {w} (--texture)");
    }
    let aspect = width as f32 / height as f32;
    let camera = match args.camera_index {
        Some(i) => pinhole::render::file_camera(&cameras, i, aspect, "--camera-index")?,
        None => scene::build_camera(args, options.projection, &scene, aspect)?,
    };
    pinhole::render::light_if_unlit(&mut scene, &camera);
    Ok(Prepared {
        args: args.clone(),
        options,
        scene,
        camera,
        vector,
        start,
    })
}
