//! `pinhole render`: load or build a scene, place the camera, render
//! through the library's facade (`pinhole::render`), write the PNG (and
//! the depth array) or the SVG, print the statistics.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use clap::{ArgMatches, Args, ValueEnum};
use glam::Vec3;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use pinhole::camera::{Camera, ProjectionKind};
use pinhole::frame::{check_size, FrameBuffer, Scissor};
use pinhole::raster::{
    CullMode, LineAlgorithm, RasterSettings, RenderStats, ShadowFilter, ShadowSettings,
    TriangleAlgorithm, Visibility,
};
use pinhole::render::{FrameStats, RenderOptions};
use pinhole::scene::{Material, Scene};
use pinhole::shade::ShadingMode;
use pinhole::trace::accel::AccelKind;
use pinhole::trace::{TraceSettings, TraceStats};
use pinhole::{Error, Result};

#[derive(Args, Clone, Debug)]
pub struct RenderArgs {
    /// The model (.obj, .ply, .stl, .gltf, .glb) or scene file (.toml) to
    /// render; the built-in scene if absent. A scene file's camera and
    /// [render] settings are the defaults of the flags not given.
    pub model: Option<PathBuf>,
    /// Render through camera N of a glTF file (0-based, in node order)
    /// instead of framing automatically; the camera flags are then unused.
    #[arg(long)]
    pub camera_index: Option<usize>,
    /// Render one procedural shape (unit size, at the origin) instead of a
    /// model or the built-in scene.
    #[arg(long, value_enum, conflicts_with = "model")]
    pub shape: Option<Shape>,
    /// Output: .png (image) or .svg (the clipped wireframe as vector lines).
    #[arg(short, long, default_value = "out.png")]
    pub output: PathBuf,
    /// Image size, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720", value_parser = parse_size, allow_hyphen_values = true)]
    pub size: (u32, u32),
    /// Eye position x,y,z (default: framed automatically).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub eye: Option<Vec3>,
    /// Look point x,y,z (default: the centre of the scene).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub target: Option<Vec3>,
    /// Up vector x,y,z.
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true, default_value = "0,1,0")]
    pub up: Vec3,
    /// Vertical field of view in degrees, as gluPerspective.
    #[arg(long, default_value_t = 40.0, allow_hyphen_values = true)]
    pub fov: f32,
    /// Near plane distance (default: fitted to the scene).
    #[arg(long, allow_hyphen_values = true)]
    pub near: Option<f32>,
    /// Far plane distance (default: fitted to the scene).
    #[arg(long, allow_hyphen_values = true)]
    pub far: Option<f32>,
    /// Projection.
    #[arg(long, value_enum, default_value_t = Projection::Perspective)]
    pub projection: Projection,
    /// Shading mode: flat, gouraud, phong, unlit, normals, depth.
    #[arg(long, default_value = "phong")]
    pub shading: ShadingMode,
    /// Back-face culling: back, front, none.
    #[arg(long, default_value = "back")]
    pub cull: CullMode,
    /// Draw triangle edges only.
    #[arg(long)]
    pub wireframe: bool,
    /// Line algorithm for the wireframe: dda, integer, midpoint.
    #[arg(long, default_value = "midpoint")]
    pub line_algorithm: LineAlgorithm,
    /// Triangle algorithm: halfspace, scanline.
    #[arg(long, default_value = "halfspace")]
    pub triangle_algorithm: TriangleAlgorithm,
    /// Visible-surface algorithm of the rasterizer: zbuffer, painter,
    /// newell (list priority with splitting), bsp.
    #[arg(long, default_value = "zbuffer")]
    pub visibility: Visibility,
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Also write the view depth as float32 HxW .npy (+inf for background).
    #[arg(long)]
    pub depth_out: Option<PathBuf>,
    /// Renderer: raster (the pipeline) or trace (the Whitted ray tracer).
    #[arg(long, value_enum, default_value_t = Renderer::Raster)]
    pub renderer: Renderer,
    /// Ray tracer: acceleration structure (none, grid, hgrid, octree, kdtree, bvh).
    #[arg(long, default_value = "bvh")]
    pub accel: AccelKind,
    /// Ray tracer: recursion depth (1 is ray casting).
    #[arg(long, default_value_t = 5)]
    pub max_depth: u32,
    /// Ray tracer: samples per pixel (stratified, deterministic).
    #[arg(long, default_value_t = 1)]
    pub samples: u32,
    /// Ray tracer: lens radius of a thin-lens camera (0 = pinhole).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub aperture: f32,
    /// Ray tracer: distance of the sharp plane (default: the surface at the
    /// image centre).
    #[arg(long, allow_hyphen_values = true)]
    pub focus_distance: Option<f32>,
    /// Print statistics of the render (culling; the ray tracer's structure).
    #[arg(long)]
    pub stats: bool,
    /// Rasterizer: hierarchical view frustum culling of the scene graph.
    #[arg(long, value_enum, default_value_t = crate::cull::FrustumCulling::On)]
    pub cull_frustum: crate::cull::FrustumCulling,
    /// Ray tracer: one structure over all triangles, or per-mesh
    /// structures under an instance BVH (auto: two when a mesh is instanced).
    #[arg(long, default_value = "auto")]
    pub levels: pinhole::trace::accel::instance::Levels,
    /// A built-in scene instead of a model file (default, field, stadium).
    #[arg(long, value_enum, conflicts_with_all = ["model", "shape"])]
    pub builtin: Option<crate::cull::Builtin>,
    /// A diffuse map on every material: checker, grid, or a PNG/JPEG file
    /// (the model's uvs; spheres and planes have their own).
    #[arg(long)]
    pub texture: Option<String>,
    /// How every texture is filtered (default: trilinear, bilinear when magnified).
    #[arg(long, value_enum)]
    pub texture_filter: Option<crate::texture::TextureFilter>,
    /// How every texture wraps outside [0, 1] (default: repeat).
    #[arg(long, value_enum)]
    pub texture_wrap: Option<crate::texture::TextureWrap>,
    /// Normal maps (glTF normalTexture): on, or off to shade with the
    /// interpolated normals.
    #[arg(long, value_enum, default_value_t = OnOff::On)]
    pub normal_maps: OnOff,
    /// Restrict rendering to the pixel rectangle x,y,w,h (top-left origin);
    /// the projection is unchanged, pixels outside keep the background.
    #[arg(long, allow_hyphen_values = true)]
    pub scissor: Option<Scissor>,
    /// Also write the image's four CMYK separations PREFIX.{c,m,y,k}.png
    /// (grey, ink dark).
    #[arg(long, value_name = "PREFIX")]
    pub cmyk_separations: Option<PathBuf>,
    /// Also write the image as a CMYK8 TIFF (.tif or .tiff).
    #[arg(long, value_name = "FILE")]
    pub cmyk_tiff: Option<PathBuf>,
    /// Shadows, both renderers: shadow maps in the rasterizer, shadow rays
    /// in the ray tracer.
    #[arg(long, value_enum, default_value_t = OnOff::On)]
    pub shadows: OnOff,
    /// Rasterizer: shadow map filter, none or pcf (3×3 percentage-closer).
    #[arg(long, default_value = "pcf")]
    pub shadow_filter: ShadowFilter,
    /// Rasterizer: shadow map size, texels per side (each cube face too),
    /// or auto: the frame's longer side.
    #[arg(long, default_value = "auto", allow_hyphen_values = true)]
    pub shadow_map_size: pinhole::raster::shadow::MapSize,
}

/// The procedural shapes of `--shape`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Shape {
    /// A cube of edge 1.
    Cube,
    /// A sphere of radius 0.5.
    Sphere,
    /// A torus of radii 0.5 and 0.2, around the y axis.
    Torus,
    /// A cylinder of radius 0.5 and height 1.
    Cylinder,
    /// A cone of radius 0.5 and height 1.
    Cone,
}

/// A switch.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum OnOff {
    /// Enabled.
    On,
    /// Disabled.
    Off,
}

/// The two renderers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Renderer {
    /// The rasterization pipeline.
    Raster,
    /// The Whitted ray tracer.
    Trace,
}

impl From<Renderer> for pinhole::render::Renderer {
    fn from(r: Renderer) -> pinhole::render::Renderer {
        match r {
            Renderer::Raster => pinhole::render::Renderer::Raster,
            Renderer::Trace => pinhole::render::Renderer::Trace,
        }
    }
}

/// The projections of the notes.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Projection {
    /// Perspective (all projectors through the eye).
    Perspective,
    /// Orthographic parallel projection.
    Orthographic,
    /// Oblique, projectors at 45°, depth kept.
    Cavalier,
    /// Oblique, projectors at atan 2, depth halved.
    Cabinet,
    /// Orthographic along a (1,1,1) diagonal.
    Isometric,
}

impl From<Projection> for ProjectionKind {
    fn from(p: Projection) -> ProjectionKind {
        match p {
            Projection::Perspective => ProjectionKind::Perspective,
            Projection::Orthographic => ProjectionKind::Orthographic,
            Projection::Cavalier => ProjectionKind::Cavalier,
            Projection::Cabinet => ProjectionKind::Cabinet,
            Projection::Isometric => ProjectionKind::Isometric,
        }
    }
}

/// Fails early, before any work, when `path` cannot be an output file: a
/// directory, or in a folder that does not exist.
fn check_output(path: &std::path::Path) -> Result<()> {
    if path.is_dir() {
        return Err(Error::invalid(format!(
            "{}: is a directory, not an output file",
            path.display()
        )));
    }
    let parent = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(std::path::Path::new("."));
    if !parent.is_dir() {
        return Err(Error::invalid(format!(
            "{}: the folder {} does not exist",
            path.display(),
            parent.display()
        )));
    }
    Ok(())
}

pub(crate) fn parse_size(s: &str) -> std::result::Result<(u32, u32), String> {
    let bad = || format!("size '{s}' is not WIDTHxHEIGHT, e.g. 1280x720");
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let dim = |v: &str| -> std::result::Result<u32, String> {
        let n: u64 = v.trim().parse().map_err(|_| bad())?;
        u32::try_from(n)
            .map_err(|_| format!("size '{s}' is too large: at most 16384 pixels per side"))
    };
    Ok((dim(w)?, dim(h)?))
}

fn parse_vec3(s: &str) -> std::result::Result<Vec3, String> {
    let v: Vec<f32> = s
        .split(',')
        .map(|c| c.trim().parse::<f32>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| format!("'{s}' is not three numbers x,y,z"))?;
    match v[..] {
        [x, y, z] if x.is_finite() && y.is_finite() && z.is_finite() => Ok(Vec3::new(x, y, z)),
        [_, _, _] => Err(format!("'{s}' has a non-finite component")),
        _ => Err(format!("'{s}' is not three numbers x,y,z")),
    }
}

/// Loads the model (or builds the built-in scene) with the file's lights
/// and cameras; prints the loader's warnings.
fn build_scene(args: &RenderArgs) -> Result<(Scene, Vec<(String, Camera)>)> {
    if let Some(shape) = args.shape {
        let name = shape
            .to_possible_value()
            .expect("every shape has a name")
            .get_name()
            .to_owned();
        let mesh = pinhole::geometry::procedural::named_shape(&name)?;
        let mut scene = Scene::default();
        let colour = Vec3::new(0.85, 0.45, 0.2);
        scene.add(
            &format!("{shape:?}"),
            mesh,
            glam::Mat4::IDENTITY,
            Material::plastic(colour),
        );
        return Ok((scene, Vec::new()));
    }
    let Some(path) = &args.model else {
        let scene =
            crate::cull::builtin_scene(args.builtin.unwrap_or(crate::cull::Builtin::Default))?;
        return Ok((scene, Vec::new()));
    };
    let loaded = pinhole::scene::load::load_scene(path)?;
    for w in &loaded.warnings {
        eprintln!("warning: {}: {w}", path.display());
    }
    Ok((loaded.scene, loaded.cameras))
}

/// The camera from the flags, or framed on the scene's bounding sphere.
fn build_camera(args: &RenderArgs, scene: &Scene, aspect: f32) -> Result<Camera> {
    let spec = pinhole::render::CameraSpec {
        eye: args.eye,
        target: args.target,
        up: args.up,
        fov_degrees: args.fov,
        near: args.near,
        far: args.far,
        projection: ProjectionKind::from(args.projection),
    };
    spec.resolve(scene, aspect)
}

/// Renders as the flags say; `matches` (the render subcommand's) tells
/// which flags were given, so a scene file fills in the others.
pub fn run(args: &RenderArgs, matches: Option<&ArgMatches>) -> Result<()> {
    let (args, file_scene) = crate::scene_cmd::with_scene_file(args, matches)?;
    let args = &args;
    for w in ignored_flags(args.renderer, |id| crate::scene_cmd::given(matches, id)) {
        eprintln!("warning: {w}");
    }
    let (width, height) = args.size;
    check_size(width, height)?;
    crate::set_threads(args.threads)?;
    let vector = args
        .output
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("svg"));
    if let Some(ext) = args.output.extension() {
        if !ext.eq_ignore_ascii_case("png") && !vector {
            return Err(Error::invalid(format!(
                "{}: the output must be a .png or .svg file",
                args.output.display()
            )));
        }
    }
    check_output(&args.output)?;
    if let Some(s) = &args.scissor {
        s.validate(width, height)?;
    }
    check_vector_and_cmyk(args, vector)?;
    let shadows = ShadowSettings {
        enabled: args.shadows == OnOff::On,
        map_size: args.shadow_map_size.resolve(width, height),
        filter: args.shadow_filter,
    };
    shadows.validate()?;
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
        check_output(depth)?;
    }
    let start = Instant::now();
    let (mut scene, cameras) = match file_scene {
        Some(scene) => (scene, Vec::new()),
        None => build_scene(args)?,
    };
    crate::texture::apply(
        &mut scene,
        args.texture.as_deref(),
        args.texture_filter,
        args.texture_wrap,
    )?;
    if args.normal_maps == OnOff::Off {
        pinhole::scene::normal_map::strip_normal_maps(&mut scene);
    }
    let aspect = width as f32 / height as f32;
    let camera = match args.camera_index {
        Some(i) => pinhole::render::file_camera(&cameras, i, aspect, "--camera-index")?,
        None => build_camera(args, &scene, aspect)?,
    };
    pinhole::render::light_if_unlit(&mut scene, &camera);
    let options = RenderOptions {
        renderer: args.renderer.into(),
        raster: RasterSettings {
            shading: args.shading,
            cull: args.cull,
            triangle_algorithm: args.triangle_algorithm,
            wireframe: args.wireframe,
            line_algorithm: args.line_algorithm,
            viewport: None,
            visibility: args.visibility,
            scissor: args.scissor,
        },
        shadows,
        cull_frustum: args.cull_frustum == crate::cull::FrustumCulling::On,
        levels: args.levels,
        trace: TraceSettings {
            shading: args.shading,
            max_depth: args.max_depth,
            samples: args.samples,
            aperture: args.aperture,
            focus_distance: args.focus_distance,
            accel: args.accel,
            shadows: shadows.enabled,
            scissor: args.scissor,
        },
        aux: false,
        measure_rays: args.stats,
    };
    if vector {
        return write_vector(args, &scene, &camera, &options, start);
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
        print_cull_stats(frame.cull.as_ref(), frame.cull_time);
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
            FrameStats::Raster(s) => print_raster_stats(s, args.visibility),
            FrameStats::Trace(s) => print_trace_stats(s),
        }
    }
    let drawn = match &frame.stats {
        FrameStats::Raster(s) => format!("{} drawn", s.setup.binned),
        FrameStats::Trace(_) => format!("traced with {}", args.accel),
    };
    let fb = frame.fb;
    // Culling is not counted: `--stats` gives its time on its own line.
    let render_time = render_start
        .elapsed()
        .saturating_sub(frame.cull_time.unwrap_or_default());
    // Both files or neither: the depth array first, removed again if the
    // image cannot be written.
    if let Some(depth) = &args.depth_out {
        pinhole::output::write_depth_npy(&fb, depth)?;
    }
    if let Err(e) = pinhole::output::write_png(&fb, &args.output) {
        if let Some(depth) = &args.depth_out {
            let _ = std::fs::remove_file(depth);
        }
        return Err(e);
    }
    write_cmyk(args, &fb)?;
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

/// The flags only the rasterizer reads (clap ids): the ray tracer has no
/// visible-surface algorithm, triangle scan conversion, back-face culling,
/// wireframe, frustum culling of the scene graph or shadow maps. Not here
/// because both renderers read them: `--line-algorithm` (the tracer draws
/// the scene's lines with it), `--shadows`, `--shading`, `--scissor`,
/// the texture and camera flags.
const RASTER_ONLY: [&str; 7] = [
    "visibility",
    "triangle_algorithm",
    "cull",
    "wireframe",
    "cull_frustum",
    "shadow_filter",
    "shadow_map_size",
];

/// The flags only the ray tracer reads (clap ids).
const TRACE_ONLY: [&str; 6] = [
    "accel",
    "max_depth",
    "samples",
    "aperture",
    "focus_distance",
    "levels",
];

/// One sentence for each flag the user gave (`given`, by clap id: the
/// command line only, not defaults nor a scene file's settings) that
/// `renderer` does not read.
fn ignored_flags(renderer: Renderer, given: impl Fn(&str) -> bool) -> Vec<String> {
    let (ignored, own, other) = match renderer {
        Renderer::Raster => (&TRACE_ONLY[..], "ray tracer", "rasterizer"),
        Renderer::Trace => (&RASTER_ONLY[..], "rasterizer", "ray tracer"),
    };
    ignored
        .iter()
        .filter(|id| given(id))
        .map(|id| {
            format!(
                "--{} is a {own} flag: the {other} ignores it",
                id.replace('_', "-")
            )
        })
        .collect()
}

/// `--stats`' culling line, when culling ran.
fn print_cull_stats(cull: Option<&pinhole::scene::cull::CullStats>, time: Option<Duration>) {
    if let Some(c) = cull {
        eprintln!(
            "{} ({:.1} ms with the bounds and the draw list)",
            crate::cull::describe(c),
            time.unwrap_or_default().as_secs_f64() * 1e3
        );
    }
}

/// `--stats`' lines of the rasterizer (`visibility`: the algorithm that ran).
fn print_raster_stats(stats: &RenderStats, visibility: Visibility) {
    let s = stats.setup;
    eprintln!(
        "raster: {} triangles: {} outside the view volume, {} culled, {} clipped, {} cover no pixel centre, {} drawn; {} fragments, {} passed the depth test, {} pixels shaded",
        s.triangles, s.outside, s.culled, s.clipped, s.empty, s.binned,
        stats.raster.fragments, stats.raster.depth_passed, stats.shaded
    );
    let v = stats.visibility;
    match visibility {
        Visibility::ZBuffer => {}
        Visibility::Painter => eprintln!(
            "visibility: painter: {} polygons sorted back to front",
            v.polygons
        ),
        Visibility::Newell => eprintln!(
            "visibility: newell: {} polygons, {} swaps, {} splits, {} pieces drawn{}",
            v.polygons,
            v.swaps,
            v.splits,
            v.pieces,
            if v.unresolved > 0 {
                format!(", {} unresolved", v.unresolved)
            } else {
                String::new()
            }
        ),
        Visibility::Bsp => eprintln!(
            "visibility: bsp: {} polygons, {} splits, tree of {} nodes holding {} polygons; {} back faces skipped, {} pieces drawn",
            v.polygons, v.splits, v.nodes, v.tree_polygons, v.back_faces, v.pieces
        ),
    }
    if v.transparent > 0 {
        eprintln!(
            "transparency: {} transparent pieces, {} fragments composited",
            v.transparent, stats.composited
        );
    }
    print_primitive_stats(&stats.primitives);
    let sh = stats.shadow;
    if sh.passes > 0 {
        eprintln!(
            "shadows: {} lights, {} depth passes of {}x{} grids cut to the view ({:.1} Mtexels, {:.1} MiB, {} fragments), built in {:.1} ms",
            sh.lights,
            sh.passes,
            sh.map_size,
            sh.map_size,
            sh.texels as f64 / 1e6,
            (sh.texels * 4) as f64 / (1 << 20) as f64,
            sh.fragments,
            sh.time.as_secs_f64() * 1e3
        );
    } else {
        eprintln!("shadows: none");
    }
}

/// `--stats`' lines of the ray tracer.
fn print_trace_stats(stats: &TraceStats) {
    let a = &stats.accel;
    eprintln!(
        "trace: {} built in {:.1} ms, {} nodes/cells, {:.1} MiB; {} primary, {} shadow, {} secondary rays",
        a.kind,
        a.build.as_secs_f64() * 1e3,
        a.nodes,
        a.memory as f64 / (1 << 20) as f64,
        stats.primary_rays,
        stats.shadow_rays,
        stats.secondary_rays
    );
    if let Some(i) = &a.instances {
        eprintln!(
            "trace: two levels: {} per-mesh {} structures under an instance BVH over {} instances",
            i.meshes, a.kind, i.instances
        );
    }
    if let Some(q) = &a.per_ray {
        eprintln!(
            "trace: per ray {:.1} nodes visited, {:.1} primitives tested",
            q.0, q.1
        );
    }
    print_primitive_stats(&stats.primitives);
}

/// `--stats`' line for points and lines (none when the scene has neither).
fn print_primitive_stats(p: &pinhole::frame::PrimitiveStats) {
    if p.lines + p.points > 0 {
        eprintln!(
            "points and lines: {} lines ({} drawn, the rest clipped away), {} points ({} drawn); {} fragments, {} passed the depth test",
            p.lines, p.lines_drawn, p.points, p.points_drawn, p.fragments, p.depth_passed
        );
    }
}

/// The vector output's and the CMYK outputs' flags, checked before any work.
fn check_vector_and_cmyk(args: &RenderArgs, vector: bool) -> Result<()> {
    if vector {
        if args.renderer != Renderer::Raster {
            return Err(Error::invalid(
                "an .svg output is the rasterizer's clipped wireframe: it needs --renderer raster",
            ));
        }
        let raster_only = [
            (args.depth_out.is_some(), "--depth-out"),
            (args.cmyk_separations.is_some(), "--cmyk-separations"),
            (args.cmyk_tiff.is_some(), "--cmyk-tiff"),
        ];
        if let Some((_, flag)) = raster_only.iter().find(|(given, _)| *given) {
            return Err(Error::invalid(format!(
                "{flag} needs a .png output, not .svg"
            )));
        }
    }
    if let Some(prefix) = &args.cmyk_separations {
        for path in pinhole::output::cmyk::separation_paths(prefix) {
            check_output(&path)?;
        }
    }
    if let Some(tiff) = &args.cmyk_tiff {
        if !tiff
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("tif") || e.eq_ignore_ascii_case("tiff"))
        {
            return Err(Error::invalid(format!(
                "{}: the CMYK output must be a .tif or .tiff file",
                tiff.display()
            )));
        }
        check_output(tiff)?;
    }
    Ok(())
}

/// Writes the clipped wireframe as SVG (`-o FILE.svg`).
fn write_vector(
    args: &RenderArgs,
    scene: &Scene,
    camera: &Camera,
    options: &RenderOptions,
    start: Instant,
) -> Result<()> {
    let (width, height) = args.size;
    let wire = pinhole::render::wireframe(scene, camera, width, height, options)?;
    if args.stats {
        print_cull_stats(wire.cull.as_ref(), wire.cull_time);
    }
    pinhole::output::svg::write_svg(&wire.segments, width, height, wire.background, &args.output)?;
    eprintln!(
        "{}x{}, {} triangles, {} line segments, total {:.1} ms -> {}",
        width,
        height,
        scene.triangle_count(),
        wire.segments.len(),
        start.elapsed().as_secs_f64() * 1e3,
        args.output.display()
    );
    Ok(())
}

/// Writes the CMYK separations and TIFF that were asked for; on failure
/// removes the image written before, so no partial set is left.
fn write_cmyk(args: &RenderArgs, fb: &FrameBuffer) -> Result<()> {
    let result = (|| {
        if let Some(prefix) = &args.cmyk_separations {
            pinhole::output::cmyk::write_separations(fb, prefix)?;
        }
        if let Some(tiff) = &args.cmyk_tiff {
            if let Err(e) = pinhole::output::cmyk::write_cmyk_tiff(fb, tiff) {
                if let Some(prefix) = &args.cmyk_separations {
                    for p in pinhole::output::cmyk::separation_paths(prefix) {
                        let _ = std::fs::remove_file(p);
                    }
                }
                return Err(e);
            }
        }
        Ok(())
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&args.output);
        if let Some(depth) = &args.depth_out {
            let _ = std::fs::remove_file(depth);
        }
    }
    result
}
