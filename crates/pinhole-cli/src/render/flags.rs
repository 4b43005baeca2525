//! The render command's flags: `RenderArgs`, the closed value lists the
//! CLI still mirrors from the library (renderer, projection, on/off, shape,
//! frustum culling, texture filter and wrap) with their conversions, and
//! which flags only one renderer reads. Read by the rest of `render/`; the
//! one place to swap for the library's settings table.

use std::path::PathBuf;

use clap::builder::PossibleValuesParser;
use clap::{Args, ValueEnum};
use glam::Vec3;
use pinhole::camera::ProjectionKind;
use pinhole::frame::Scissor;
use pinhole::raster::{CullMode, LineAlgorithm, ShadowFilter, TriangleAlgorithm, Visibility};
use pinhole::scene::builtin;
use pinhole::scene::retexture::FilterChoice;
use pinhole::scene::Wrap;
use pinhole::shade::ShadingMode;
use pinhole::trace::accel::AccelKind;

use crate::args::{parse_size, parse_vec3};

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
    #[arg(long, value_enum, default_value_t = FrustumCulling::On)]
    pub cull_frustum: FrustumCulling,
    /// Ray tracer: one structure over all triangles, or per-mesh
    /// structures under an instance BVH (auto: two when a mesh is instanced).
    #[arg(long, default_value = "auto")]
    pub levels: pinhole::trace::accel::instance::Levels,
    /// A built-in scene instead of a model file: default (shapes on a
    /// floor), field (50×50 instanced shapes, the culling demo), stadium
    /// (the teapot in a stadium), lights (one light of each kind).
    #[arg(long, value_parser = PossibleValuesParser::new(builtin::NAMES), conflicts_with_all = ["model", "shape"])]
    pub builtin: Option<String>,
    /// A diffuse map on every material: checker, grid, or a PNG/JPEG file
    /// (the model's uvs; spheres and planes have their own).
    #[arg(long)]
    pub texture: Option<String>,
    /// How every texture is filtered (default: trilinear, bilinear when magnified).
    #[arg(long, value_enum)]
    pub texture_filter: Option<TextureFilter>,
    /// How every texture wraps outside [0, 1] (default: repeat).
    #[arg(long, value_enum)]
    pub texture_wrap: Option<TextureWrap>,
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

/// `--cull-frustum on|off`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum FrustumCulling {
    /// Draw only the objects whose bounding volumes meet the view volume.
    On,
    /// Draw every object (the rasterizer's clipper still rejects what is
    /// outside, triangle by triangle).
    Off,
}

/// `--texture-filter`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum TextureFilter {
    /// The nearest texel of the full-size image.
    Nearest,
    /// Bilinear in the full-size image (no mip-mapping).
    Bilinear,
    /// Bilinear in the two nearest mip levels, blended.
    Trilinear,
}

/// `--texture-wrap`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum TextureWrap {
    /// Tile.
    Repeat,
    /// Clamp to the edge texels.
    Clamp,
    /// Tile, every other copy mirrored.
    Mirror,
}

impl From<TextureFilter> for FilterChoice {
    fn from(f: TextureFilter) -> FilterChoice {
        match f {
            TextureFilter::Nearest => FilterChoice::Nearest,
            TextureFilter::Bilinear => FilterChoice::Bilinear,
            TextureFilter::Trilinear => FilterChoice::Trilinear,
        }
    }
}

impl From<TextureWrap> for Wrap {
    fn from(w: TextureWrap) -> Wrap {
        match w {
            TextureWrap::Repeat => Wrap::Repeat,
            TextureWrap::Clamp => Wrap::Clamp,
            TextureWrap::Mirror => Wrap::Mirror,
        }
    }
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
pub fn ignored_flags(renderer: Renderer, given: impl Fn(&str) -> bool) -> Vec<String> {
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
