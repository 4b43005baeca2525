//! Scene description files (`.toml`): cameras, lights, materials, meshes
//! (model files or procedural shapes) on a tree of nodes with the notes'
//! modelling transforms, analytic spheres and planes, and render settings.
//! The format is documented, key by key, in `docs/SCENE-FORMAT.md`.
//!
//! Produced from text (a file, or the built-in scene [`DEFAULT_SCENE`]
//! compiled into the library); consumed by the CLI (`pinhole render
//! scene.toml`), which takes the file's camera and settings as defaults its
//! flags override, and by `scene::default::scene`.
//!
//! Parsing is serde over the `toml` crate with every structure closed
//! (`deny_unknown_fields`): an unknown key is an error that names it and the
//! keys allowed there. Values the types cannot check (ranges, references to
//! materials and meshes, files) are checked after deserialization at the
//! value's span. Every error is [`Error::ParseAt`]: the file, the 1-based
//! line and column (in characters), and one line of text.
//!
//! A node's `transform` is a list of operations applied to the node's
//! geometry in the order written: `[A, B, C]` is the matrix `C · B · A`
//! (column vectors, so `A` acts first). Nodes nest (`children`), so the
//! world transform of a node is its ancestors' transforms times its own,
//! root first.

use std::collections::HashMap;
use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{BVec3, Mat4, Vec3, Vec4};
use serde::de::{self, Deserializer, Visitor};
use serde::Deserialize;
use toml::Spanned;

use super::{Light, Material, NodeId, Plane, Scene, Sphere, Texture, TextureMap};
use crate::camera::{ProjectionKind, View};
use crate::error::{Error, Result};
use crate::geometry::{procedural, Aabb, Mesh};
use crate::math::transform;
use crate::raster::{CullMode, LineAlgorithm, TriangleAlgorithm};
use crate::scene::texture::{Filter, Wrap};
use crate::shade::ShadingMode;
use crate::trace::accel::AccelKind;

/// The built-in scene, as a scene file (`pinhole scene --print-default`).
pub const DEFAULT_SCENE: &str = include_str!("default.toml");

/// The name the built-in scene's messages give as its file.
pub const DEFAULT_SCENE_NAME: &str = "<built-in scene>";

/// The values `[render] visibility` accepts (the rasterizer's hidden-surface
/// methods; see `docs/SCENE-FORMAT.md`).
pub const VISIBILITY_NAMES: [&str; 4] = ["zbuffer", "painter", "newell", "bsp"];

/// The most triangles all mesh instances of a file may add up to (an
/// instance counts its mesh again): the loaders' limit, since the renderers
/// flatten instances into world-space arrays.
pub const MAX_TRIANGLES: usize = crate::scene::load::MAX_TRIANGLES;

/// A parsed scene file: the scene, its cameras and its render settings.
#[derive(Clone, Debug)]
pub struct SceneFile {
    /// The scene graph, lights, ambient and background.
    pub scene: Scene,
    /// The cameras, in file order.
    pub cameras: Vec<CameraSpec>,
    /// The index in `cameras` of the active camera (`active_camera`, else
    /// the first); `None` when the file has no camera.
    pub active_camera: Option<usize>,
    /// The `[render]` settings; unset keys are `None`.
    pub settings: Settings,
    /// Problems that did not stop the load (from model files), one sentence
    /// each, for the caller to show.
    pub warnings: Vec<String>,
}

impl SceneFile {
    /// The active camera, if the file has one.
    pub fn camera(&self) -> Option<&CameraSpec> {
        self.active_camera.map(|i| &self.cameras[i])
    }
}

/// A camera as the file describes it. The eye and target may be absent:
/// the user of the file then frames the scene (the CLI frames its bounds).
#[derive(Clone, Debug, PartialEq)]
pub struct CameraSpec {
    /// Its name (`name`, else `camera N`, 1-based).
    pub name: String,
    /// The eye, if given.
    pub eye: Option<Vec3>,
    /// The look point, if given.
    pub target: Option<Vec3>,
    /// The up vector (default +y).
    pub up: Vec3,
    /// The vertical field of view, degrees (default 40).
    pub fov_degrees: f32,
    /// The near plane distance, if given.
    pub near: Option<f32>,
    /// The far plane distance, if given.
    pub far: Option<f32>,
    /// The projection (default perspective).
    pub projection: ProjectionKind,
}

/// The two renderers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RendererKind {
    /// The rasterization pipeline.
    Raster,
    /// The Whitted ray tracer.
    Trace,
}

/// The `[render]` table: defaults for a renderer's settings, each `None`
/// when the file does not set it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Settings {
    /// Which renderer.
    pub renderer: Option<RendererKind>,
    /// The ray tracer's acceleration structure.
    pub accel: Option<AccelKind>,
    /// The shading mode.
    pub shading: Option<ShadingMode>,
    /// Back-face culling.
    pub cull: Option<CullMode>,
    /// Draw triangle edges only.
    pub wireframe: Option<bool>,
    /// The rasterizer's triangle scan conversion.
    pub triangle_algorithm: Option<TriangleAlgorithm>,
    /// The wireframe's line algorithm.
    pub line_algorithm: Option<LineAlgorithm>,
    /// Image width and height in pixels.
    pub size: Option<(u32, u32)>,
    /// Ray tracer samples per pixel.
    pub samples: Option<u32>,
    /// Ray tracer recursion depth.
    pub max_depth: Option<u32>,
    /// Ray tracer lens radius.
    pub aperture: Option<f32>,
    /// Ray tracer focus distance.
    pub focus_distance: Option<f32>,
    /// Shadows on or off.
    pub shadows: Option<bool>,
    /// The hidden-surface method, one of [`VISIBILITY_NAMES`].
    pub visibility: Option<String>,
}

/// Reads and parses a scene file; relative paths inside it (model files,
/// textures) are relative to the file's folder.
pub fn load(path: &Path) -> Result<SceneFile> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse(&text, path)
}

/// Parses scene-file text; `file` names it in errors and its folder is
/// where relative paths start.
pub fn parse(text: &str, file: &Path) -> Result<SceneFile> {
    let ctx = Ctx {
        file,
        text,
        dir: file.parent().map(Path::to_path_buf).unwrap_or_default(),
    };
    let raw: RawFile = toml::from_str(text).map_err(|e| {
        let span = e.span().unwrap_or(0..0);
        ctx.err(span, e.message().trim_end().replace('\n', "; "))
    })?;
    Builder::new(&ctx).build(raw)
}

/// The built-in scene file, parsed.
pub fn default_scene_file() -> SceneFile {
    parse(DEFAULT_SCENE, Path::new(DEFAULT_SCENE_NAME))
        .expect("the built-in scene file parses (tested)")
}

/// The 1-based line and column (in characters) of byte `offset` of `text`.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[start..].chars().count() + 1)
}

struct Ctx<'a> {
    file: &'a Path,
    text: &'a str,
    dir: PathBuf,
}

impl Ctx<'_> {
    fn err(&self, span: Range<usize>, message: impl Into<String>) -> Error {
        let (line, column) = line_column(self.text, span.start);
        Error::ParseAt {
            file: self.file.to_path_buf(),
            line,
            column,
            message: message.into(),
        }
    }

    /// A library error (an invalid parameter, a bad file) as a parse error
    /// at `span`, prefixed with what was being built.
    fn wrap(&self, span: Range<usize>, what: &str, e: Error) -> Error {
        self.err(span, format!("{what}: {e}"))
    }

    fn path(&self, relative: &str) -> PathBuf {
        let p = Path::new(relative);
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.dir.join(p)
        }
    }
}

// ---------------------------------------------------------------------------
// Value types that check themselves while they are deserialized, so their
// errors carry the value's span.

/// A finite number (TOML integer or float).
#[derive(Clone, Copy, Debug)]
struct Num(f32);

fn finite<E: de::Error>(x: f64) -> std::result::Result<f32, E> {
    let y = x as f32;
    if y.is_finite() {
        Ok(y)
    } else if x.is_finite() {
        Err(E::custom(format!(
            "the number {x:e} is too large (at most {:e})",
            f32::MAX
        )))
    } else {
        Err(E::custom(format!("the number {x} is not finite")))
    }
}

impl<'de> Deserialize<'de> for Num {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        finite(f64::deserialize(d)?).map(Num)
    }
}

/// Three finite numbers `[x, y, z]`.
#[derive(Clone, Copy, Debug)]
struct V3(Vec3);

impl<'de> Deserialize<'de> for V3 {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let [x, y, z] = <[Num; 3]>::deserialize(d)?;
        Ok(V3(Vec3::new(x.0, y.0, z.0)))
    }
}

/// A colour or factor triple: one number (the same in all three channels)
/// or `[r, g, b]`.
#[derive(Clone, Copy, Debug)]
struct Triple(Vec3);

impl<'de> Deserialize<'de> for Triple {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Triple;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number or an array of three numbers")
            }
            fn visit_f64<E: de::Error>(self, x: f64) -> std::result::Result<Triple, E> {
                Ok(Triple(Vec3::splat(finite(x)?)))
            }
            fn visit_i64<E: de::Error>(self, x: i64) -> std::result::Result<Triple, E> {
                self.visit_f64(x as f64)
            }
            fn visit_u64<E: de::Error>(self, x: u64) -> std::result::Result<Triple, E> {
                self.visit_f64(x as f64)
            }
            fn visit_seq<A: de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> std::result::Result<Triple, A::Error> {
                let mut v = [0.0; 3];
                for (i, c) in v.iter_mut().enumerate() {
                    *c = seq
                        .next_element::<Num>()?
                        .ok_or_else(|| de::Error::invalid_length(i, &self))?
                        .0;
                }
                if seq.next_element::<de::IgnoredAny>()?.is_some() {
                    return Err(de::Error::invalid_length(4, &self));
                }
                Ok(Triple(Vec3::from_array(v)))
            }
        }
        d.deserialize_any(V)
    }
}

/// An image size: `"WIDTHxHEIGHT"` or `[width, height]`.
#[derive(Clone, Copy, Debug)]
struct Size(u32, u32);

impl<'de> Deserialize<'de> for Size {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Size;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a size \"WIDTHxHEIGHT\" or [width, height]")
            }
            fn visit_str<E: de::Error>(self, s: &str) -> std::result::Result<Size, E> {
                let bad = || E::custom(format!("size '{s}' is not WIDTHxHEIGHT, e.g. 1280x720"));
                let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
                let w = w.trim().parse().map_err(|_| bad())?;
                let h = h.trim().parse().map_err(|_| bad())?;
                Ok(Size(w, h))
            }
            fn visit_seq<A: de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> std::result::Result<Size, A::Error> {
                let w = seq
                    .next_element::<u32>()?
                    .ok_or_else(|| de::Error::invalid_length(0, &self))?;
                let h = seq
                    .next_element::<u32>()?
                    .ok_or_else(|| de::Error::invalid_length(1, &self))?;
                if seq.next_element::<de::IgnoredAny>()?.is_some() {
                    return Err(de::Error::invalid_length(3, &self));
                }
                Ok(Size(w, h))
            }
        }
        d.deserialize_any(V)
    }
}

/// Shadows: `true`/`false` or `"on"`/`"off"` (as the `--shadows` flag).
#[derive(Clone, Copy, Debug)]
struct OnOff(bool);

impl<'de> Deserialize<'de> for OnOff {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = OnOff;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("true, false, \"on\" or \"off\"")
            }
            fn visit_bool<E: de::Error>(self, b: bool) -> std::result::Result<OnOff, E> {
                Ok(OnOff(b))
            }
            fn visit_str<E: de::Error>(self, s: &str) -> std::result::Result<OnOff, E> {
                match s {
                    "on" => Ok(OnOff(true)),
                    "off" => Ok(OnOff(false)),
                    _ => Err(E::custom(format!(
                        "shadows '{s}' is not one of true, false, \"on\", \"off\""
                    ))),
                }
            }
        }
        d.deserialize_any(V)
    }
}

/// A texture: a file name, or a table.
#[derive(Debug)]
enum TextureSpec {
    File(String),
    Table(Box<RawTexture>),
}

impl<'de> Deserialize<'de> for TextureSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = TextureSpec;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("an image file name or a texture table")
            }
            fn visit_str<E: de::Error>(self, s: &str) -> std::result::Result<TextureSpec, E> {
                Ok(TextureSpec::File(s.to_string()))
            }
            fn visit_map<A: de::MapAccess<'de>>(
                self,
                map: A,
            ) -> std::result::Result<TextureSpec, A::Error> {
                RawTexture::deserialize(de::value::MapAccessDeserializer::new(map))
                    .map(|t| TextureSpec::Table(Box::new(t)))
            }
        }
        d.deserialize_any(V)
    }
}

// ---------------------------------------------------------------------------
// The file's structure. Every table is closed: unknown keys are errors.

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    ambient: Option<Triple>,
    background: Option<Triple>,
    focus: Option<RawBox>,
    active_camera: Option<Spanned<String>>,
    render: Option<RawRender>,
    #[serde(default)]
    camera: Vec<RawCamera>,
    #[serde(default)]
    light: Vec<Spanned<RawLight>>,
    #[serde(default)]
    material: HashMap<String, RawMaterial>,
    #[serde(default)]
    mesh: HashMap<String, Spanned<RawMesh>>,
    #[serde(default)]
    node: Vec<RawNode>,
    #[serde(default)]
    sphere: Vec<RawSphere>,
    #[serde(default)]
    plane: Vec<RawPlane>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBox {
    min: V3,
    max: V3,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRender {
    renderer: Option<RendererKind>,
    accel: Option<Spanned<String>>,
    shading: Option<Spanned<String>>,
    cull: Option<Spanned<String>>,
    wireframe: Option<bool>,
    triangle_algorithm: Option<Spanned<String>>,
    line_algorithm: Option<Spanned<String>>,
    size: Option<Spanned<Size>>,
    samples: Option<Spanned<u32>>,
    max_depth: Option<Spanned<u32>>,
    aperture: Option<Spanned<Num>>,
    focus_distance: Option<Spanned<Num>>,
    shadows: Option<OnOff>,
    visibility: Option<Spanned<String>>,
}

#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(rename_all = "lowercase")]
enum ProjectionName {
    Perspective,
    Orthographic,
    Cavalier,
    Cabinet,
    Isometric,
}

impl From<ProjectionName> for ProjectionKind {
    fn from(p: ProjectionName) -> Self {
        match p {
            ProjectionName::Perspective => ProjectionKind::Perspective,
            ProjectionName::Orthographic => ProjectionKind::Orthographic,
            ProjectionName::Cavalier => ProjectionKind::Cavalier,
            ProjectionName::Cabinet => ProjectionKind::Cabinet,
            ProjectionName::Isometric => ProjectionKind::Isometric,
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCamera {
    name: Option<Spanned<String>>,
    from: Option<Spanned<String>>,
    index: Option<Spanned<usize>>,
    eye: Option<Spanned<V3>>,
    target: Option<Spanned<V3>>,
    up: Option<Spanned<V3>>,
    fov: Option<Spanned<Num>>,
    near: Option<Spanned<Num>>,
    far: Option<Spanned<Num>>,
    projection: Option<Spanned<ProjectionName>>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
enum LightType {
    Point,
    Directional,
    Spot,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLight {
    #[serde(rename = "type")]
    kind: LightType,
    position: Option<Spanned<V3>>,
    direction: Option<Spanned<V3>>,
    color: Option<Triple>,
    intensity: Option<Spanned<Num>>,
    attenuation: Option<Spanned<[Num; 3]>>,
    cone_angle: Option<Spanned<Num>>,
    falloff: Option<Spanned<Num>>,
}

#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(rename_all = "lowercase")]
enum AlphaName {
    Opaque,
    Mask,
    Blend,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMaterial {
    color: Option<Triple>,
    ambient: Option<Triple>,
    diffuse: Option<Triple>,
    specular: Option<Triple>,
    shininess: Option<Spanned<Num>>,
    emissive: Option<Triple>,
    opacity: Option<Spanned<Num>>,
    reflectivity: Option<Triple>,
    ior: Option<Spanned<Num>>,
    alpha_mode: Option<AlphaName>,
    alpha_cutoff: Option<Spanned<Num>>,
    double_sided: Option<bool>,
    texture: Option<Spanned<TextureSpec>>,
}

#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(rename_all = "lowercase")]
enum FilterName {
    Nearest,
    Bilinear,
    Trilinear,
}

impl From<FilterName> for Filter {
    fn from(f: FilterName) -> Filter {
        match f {
            FilterName::Nearest => Filter::Nearest,
            FilterName::Bilinear => Filter::Bilinear,
            FilterName::Trilinear => Filter::Trilinear,
        }
    }
}

#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(rename_all = "lowercase")]
enum WrapName {
    Repeat,
    Clamp,
    Mirror,
}

impl From<WrapName> for Wrap {
    fn from(w: WrapName) -> Wrap {
        match w {
            WrapName::Repeat => Wrap::Repeat,
            WrapName::Clamp => Wrap::Clamp,
            WrapName::Mirror => Wrap::Mirror,
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTexture {
    file: Option<Spanned<String>>,
    checker: Option<Spanned<CheckerParams>>,
    grid: Option<Spanned<GridParams>>,
    srgb: Option<bool>,
    filter: Option<FilterName>,
    min_filter: Option<FilterName>,
    mag_filter: Option<FilterName>,
    wrap: Option<WrapName>,
    wrap_u: Option<WrapName>,
    wrap_v: Option<WrapName>,
}

/// `Texture::checker`'s parameters; the defaults are `--texture checker`'s.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CheckerParams {
    #[serde(default = "eight")]
    squares: u32,
    #[serde(default = "light_grey")]
    a: Triple,
    #[serde(default = "dark_grey")]
    b: Triple,
    #[serde(default = "texels")]
    size: u32,
}

/// `Texture::grid`'s parameters; the defaults are `--texture grid`'s.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct GridParams {
    #[serde(default = "eight")]
    cells: u32,
    #[serde(default = "line_black")]
    line: Triple,
    #[serde(default = "paper")]
    background: Triple,
    #[serde(default = "texels")]
    size: u32,
    #[serde(default = "six")]
    line_width: u32,
}

fn eight() -> u32 {
    8
}
fn six() -> u32 {
    6
}
fn texels() -> u32 {
    512
}
fn light_grey() -> Triple {
    Triple(Vec3::splat(0.9))
}
fn dark_grey() -> Triple {
    Triple(Vec3::splat(0.12))
}
fn line_black() -> Triple {
    Triple(Vec3::splat(0.04))
}
fn paper() -> Triple {
    Triple(Vec3::splat(0.85))
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PlaneShape {
    #[serde(default = "one")]
    size_x: Num,
    #[serde(default = "one")]
    size_z: Num,
    #[serde(default = "one_u")]
    subdivisions: u32,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CubeShape {
    #[serde(default = "one")]
    size: Num,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct UvSphereShape {
    #[serde(default = "one")]
    radius: Num,
    #[serde(default = "thirty_two")]
    segments: u32,
    #[serde(default = "sixteen")]
    rings: u32,
}

/// The cylinder's and the cone's parameters.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RoundShape {
    #[serde(default = "half")]
    radius: Num,
    #[serde(default = "one")]
    height: Num,
    #[serde(default = "thirty_two")]
    segments: u32,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TorusShape {
    #[serde(default = "one")]
    major: Num,
    #[serde(default = "quarter")]
    minor: Num,
    #[serde(default = "forty_eight")]
    segments: u32,
    #[serde(default = "twenty_four")]
    sides: u32,
}

fn one() -> Num {
    Num(1.0)
}
fn half() -> Num {
    Num(0.5)
}
fn quarter() -> Num {
    Num(0.25)
}
fn one_u() -> u32 {
    1
}
fn sixteen() -> u32 {
    16
}
fn twenty_four() -> u32 {
    24
}
fn thirty_two() -> u32 {
    32
}
fn forty_eight() -> u32 {
    48
}

/// What a `[mesh.NAME]` table or a node holds: a model file or one
/// procedural shape (the node also may name a `[mesh.NAME]`).
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMesh {
    file: Option<Spanned<String>>,
    plane: Option<Spanned<PlaneShape>>,
    cube: Option<Spanned<CubeShape>>,
    uv_sphere: Option<Spanned<UvSphereShape>>,
    cylinder: Option<Spanned<RoundShape>>,
    cone: Option<Spanned<RoundShape>>,
    torus: Option<Spanned<TorusShape>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawNode {
    name: Option<String>,
    #[serde(default)]
    transform: Vec<Spanned<Op>>,
    material: Option<Spanned<String>>,
    mesh: Option<Spanned<String>>,
    file: Option<Spanned<String>>,
    plane: Option<Spanned<PlaneShape>>,
    cube: Option<Spanned<CubeShape>>,
    uv_sphere: Option<Spanned<UvSphereShape>>,
    cylinder: Option<Spanned<RoundShape>>,
    cone: Option<Spanned<RoundShape>>,
    torus: Option<Spanned<TorusShape>>,
    /// An analytic sphere in the node's coordinates (exact in the tracer).
    sphere: Option<Spanned<NodeSphere>>,
    /// An infinite plane in the node's coordinates.
    infinite_plane: Option<Spanned<NodePlane>>,
    lights: Option<Spanned<bool>>,
    #[serde(default)]
    children: Vec<RawNode>,
}

/// A node's analytic sphere: radius, centre (default the node's origin).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct NodeSphere {
    radius: Spanned<Num>,
    center: Option<V3>,
}

/// A node's infinite plane: the front normal, a point (default the node's
/// origin).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct NodePlane {
    normal: Spanned<V3>,
    point: Option<V3>,
}

/// One modelling transform of the notes.
#[derive(Debug, Deserialize)]
#[serde(rename_all = "snake_case")]
enum Op {
    /// `T(t)`.
    Translate(V3),
    /// `R_x(θ)`, degrees.
    RotateX(Num),
    /// `R_y(θ)`, degrees.
    RotateY(Num),
    /// `R_z(θ)`, degrees.
    RotateZ(Num),
    /// Rotation about an axis through the origin or `center`.
    Rotate(RotateOp),
    /// Scaling, uniform (one number) or per axis.
    Scale(Triple),
    /// The six shear coefficients.
    Shear(ShearOp),
    /// Reflection negating the named axes ("x", "yz", ...).
    Reflect(String),
    /// Reflection in the plane `a x + b y + c z + d = 0`.
    ReflectPlane([Num; 4]),
    /// The frame of a camera at `eye` looking at `target`.
    LookAt(LookAtOp),
    /// A general matrix, four rows.
    Matrix([[Num; 4]; 4]),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RotateOp {
    axis: V3,
    degrees: Num,
    center: Option<V3>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct ShearOp {
    xy: Option<Num>,
    xz: Option<Num>,
    yx: Option<Num>,
    yz: Option<Num>,
    zx: Option<Num>,
    zy: Option<Num>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LookAtOp {
    eye: V3,
    target: V3,
    up: Option<V3>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSphere {
    name: Option<String>,
    center: V3,
    radius: Spanned<Num>,
    material: Option<Spanned<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPlane {
    name: Option<String>,
    point: V3,
    normal: Spanned<V3>,
    material: Option<Spanned<String>>,
}

// ---------------------------------------------------------------------------
// From the raw structure to the scene.

/// A mesh with the materials it came with (a model file's, or one default).
type Shared = (Arc<Mesh>, Vec<Material>);

/// What a geometry key gives: one mesh, or a glTF file's whole scene (its
/// node graph, lights and cameras), loaded once and grafted under every
/// node that instances it.
#[derive(Clone)]
enum Geometry {
    Mesh(Shared),
    Model(Arc<crate::scene::load::LoadedScene>),
}

/// A node that instances a glTF file: where its cameras come from.
struct ModelNode {
    name: String,
    node: NodeId,
    model: Arc<crate::scene::load::LoadedScene>,
}

struct Builder<'a> {
    ctx: &'a Ctx<'a>,
    scene: Scene,
    materials: HashMap<String, Material>,
    meshes: HashMap<String, Geometry>,
    files: HashMap<PathBuf, Geometry>,
    models: Vec<ModelNode>,
    textures: HashMap<(PathBuf, bool), Arc<Texture>>,
    warnings: Vec<String>,
    triangles: usize,
}

/// The geometry keys a node or `[mesh.NAME]` may hold, at most one.
fn geometry_keys(m: &RawMesh) -> Vec<(&'static str, Range<usize>)> {
    let mut keys = Vec::new();
    let mut put = |name, span: Option<Range<usize>>| {
        if let Some(s) = span {
            keys.push((name, s));
        }
    };
    put("file", m.file.as_ref().map(Spanned::span));
    put("plane", m.plane.as_ref().map(Spanned::span));
    put("cube", m.cube.as_ref().map(Spanned::span));
    put("uv_sphere", m.uv_sphere.as_ref().map(Spanned::span));
    put("cylinder", m.cylinder.as_ref().map(Spanned::span));
    put("cone", m.cone.as_ref().map(Spanned::span));
    put("torus", m.torus.as_ref().map(Spanned::span));
    keys
}

impl<'a> Builder<'a> {
    fn new(ctx: &'a Ctx<'a>) -> Self {
        Builder {
            ctx,
            scene: Scene::default(),
            materials: HashMap::new(),
            meshes: HashMap::new(),
            files: HashMap::new(),
            models: Vec::new(),
            textures: HashMap::new(),
            warnings: Vec::new(),
            triangles: 0,
        }
    }

    fn build(mut self, raw: RawFile) -> Result<SceneFile> {
        let ctx = self.ctx;
        if let Some(a) = raw.ambient {
            self.scene.ambient = a.0;
        }
        if let Some(b) = raw.background {
            self.scene.background = b.0;
        }
        if let Some(f) = &raw.focus {
            self.scene.focus = Some(Aabb {
                min: f.min.0,
                max: f.max.0,
            });
        }
        // Materials first (sorted by name, so textures load in a fixed order).
        let mut names: Vec<_> = raw.material.keys().cloned().collect();
        names.sort();
        for name in names {
            let m = self.material(&name, &raw.material[&name])?;
            self.materials.insert(name, m);
        }
        let mut names: Vec<_> = raw.mesh.keys().cloned().collect();
        names.sort();
        for name in names {
            let m = &raw.mesh[&name];
            let keys = geometry_keys(m.get_ref());
            match keys.len() {
                0 => {
                    return Err(ctx.err(
                        m.span(),
                        format!(
                            "mesh '{name}' has no geometry: give one of file, plane, cube, uv_sphere, cylinder, cone, torus"
                        ),
                    ))
                }
                1 => {}
                _ => return Err(two_geometries(ctx, &keys)),
            }
            let shared = self.geometry(m.get_ref())?.expect("one geometry key");
            self.meshes.insert(name, shared);
        }
        for node in &raw.node {
            self.node(node, Scene::ROOT)?;
        }
        for s in &raw.sphere {
            let radius = s.radius.get_ref().0;
            if radius <= 0.0 {
                return Err(ctx.err(
                    s.radius.span(),
                    format!("sphere radius must be positive (got {radius})"),
                ));
            }
            self.scene.spheres.push(Sphere {
                name: s.name.clone().unwrap_or_else(|| "sphere".into()),
                center: s.center.0,
                radius,
                material: self.material_ref(s.material.as_ref())?,
            });
        }
        for p in &raw.plane {
            let normal = p.normal.get_ref().0.try_normalize().ok_or_else(|| {
                ctx.err(p.normal.span(), "plane normal must not be the zero vector")
            })?;
            self.scene.planes.push(Plane {
                name: p.name.clone().unwrap_or_else(|| "plane".into()),
                point: p.point.0,
                normal,
                material: self.material_ref(p.material.as_ref())?,
            });
        }
        for l in &raw.light {
            let light = self.light(l)?;
            self.scene.lights.push(light);
        }
        let cameras = raw
            .camera
            .iter()
            .enumerate()
            .map(|(i, c)| match &c.from {
                Some(from) => self.model_camera(c, from),
                None => camera(ctx, i, c),
            })
            .collect::<Result<Vec<_>>>()?;
        let active_camera = match &raw.active_camera {
            None => (!cameras.is_empty()).then_some(0),
            Some(name) => Some(
                cameras
                    .iter()
                    .position(|c| &c.name == name.get_ref())
                    .ok_or_else(|| {
                        ctx.err(
                            name.span(),
                            format!(
                                "no camera named '{}' (cameras: {})",
                                name.get_ref(),
                                list(cameras.iter().map(|c| c.name.as_str()))
                            ),
                        )
                    })?,
            ),
        };
        let settings = match &raw.render {
            Some(r) => settings(ctx, r)?,
            None => Settings::default(),
        };
        Ok(SceneFile {
            scene: self.scene,
            cameras,
            active_camera,
            settings,
            warnings: self.warnings,
        })
    }

    fn material(&mut self, name: &str, m: &RawMaterial) -> Result<Material> {
        let ctx = self.ctx;
        let base = m.color.or(m.diffuse).map_or(Vec3::splat(0.7), |c| c.0);
        let mut out = Material::plastic(base).named(name);
        if let Some(c) = m.ambient {
            out.ambient = c.0;
        }
        if let Some(c) = m.diffuse {
            out.diffuse = c.0;
        }
        if let Some(c) = m.specular {
            out.specular = c.0;
        }
        if let Some(s) = &m.shininess {
            out.shininess = in_range(ctx, s, "shininess", 0.0, f32::MAX)?;
        }
        if let Some(c) = m.emissive {
            out.emissive = c.0;
        }
        if let Some(o) = &m.opacity {
            out.opacity = in_range(ctx, o, "opacity", 0.0, 1.0)?;
        }
        if let Some(c) = m.reflectivity {
            out.reflectivity = c.0;
        }
        if let Some(i) = &m.ior {
            let ior = i.get_ref().0;
            if ior <= 0.0 {
                return Err(ctx.err(i.span(), format!("ior must be positive (got {ior})")));
            }
            out.ior = ior;
        }
        if let Some(d) = m.double_sided {
            out.double_sided = d;
        }
        let cutoff = match &m.alpha_cutoff {
            Some(c) => {
                if !matches!(m.alpha_mode, Some(AlphaName::Mask)) {
                    return Err(ctx.err(c.span(), "alpha_cutoff needs alpha_mode = \"mask\""));
                }
                in_range(ctx, c, "alpha_cutoff", 0.0, 1.0)?
            }
            None => 0.5,
        };
        out.alpha_mode = match m.alpha_mode {
            None | Some(AlphaName::Opaque) => super::AlphaMode::Opaque,
            Some(AlphaName::Mask) => super::AlphaMode::Mask(cutoff),
            Some(AlphaName::Blend) => super::AlphaMode::Blend,
        };
        if let Some(t) = &m.texture {
            out.diffuse_map = Some(self.texture(t)?);
        }
        Ok(out)
    }

    fn texture(&mut self, t: &Spanned<TextureSpec>) -> Result<TextureMap> {
        let ctx = self.ctx;
        let (file, span, table) = match t.get_ref() {
            TextureSpec::File(f) => (Some(f.as_str()), t.span(), None),
            TextureSpec::Table(raw) => {
                let mut kinds: Vec<(&str, Range<usize>)> = Vec::new();
                if let Some(f) = &raw.file {
                    kinds.push(("file", f.span()));
                }
                if let Some(c) = &raw.checker {
                    kinds.push(("checker", c.span()));
                }
                if let Some(g) = &raw.grid {
                    kinds.push(("grid", g.span()));
                }
                kinds.sort_by_key(|k| k.1.start);
                match kinds.len() {
                    0 => {
                        return Err(ctx.err(
                            t.span(),
                            "a texture table needs one of 'file', 'checker', 'grid'",
                        ))
                    }
                    1 => {}
                    _ => {
                        return Err(ctx.err(
                            kinds[1].1.clone(),
                            format!(
                                "one image per texture: '{}' and '{}' are both given",
                                kinds[0].0, kinds[1].0
                            ),
                        ))
                    }
                }
                let span = kinds[0].1.clone();
                (
                    raw.file.as_ref().map(|f| f.get_ref().as_str()),
                    span,
                    Some(raw),
                )
            }
        };
        if file.is_none() && table.is_some_and(|r| r.srgb.is_some()) {
            return Err(ctx.err(span, "'srgb' applies to image files only"));
        }
        let texture = match (file, table) {
            (Some(file), _) => {
                let srgb = table.and_then(|r| r.srgb).unwrap_or(true);
                self.image(file, span, srgb)?
            }
            (None, Some(raw)) => {
                let made = if let Some(c) = &raw.checker {
                    let p = c.get_ref();
                    Texture::checker(p.squares, p.a.0, p.b.0, p.size)
                } else {
                    let g = raw.grid.as_ref().expect("one kind, checked above");
                    let p = g.get_ref();
                    Texture::grid(p.cells, p.line.0, p.background.0, p.size, p.line_width)
                };
                Arc::new(made.map_err(|e| ctx.err(span.clone(), e.to_string()))?)
            }
            (None, None) => unreachable!("a string texture is a file"),
        };
        let mut map = TextureMap::new(texture);
        if let Some(r) = table {
            if let Some(f) = r.filter {
                map.sampler.min_filter = f.into();
                map.sampler.mag_filter = f.into();
            }
            if let Some(f) = r.min_filter {
                map.sampler.min_filter = f.into();
            }
            if let Some(f) = r.mag_filter {
                map.sampler.mag_filter = f.into();
            }
            if let Some(w) = r.wrap {
                map.sampler.wrap_u = w.into();
                map.sampler.wrap_v = w.into();
            }
            if let Some(w) = r.wrap_u {
                map.sampler.wrap_u = w.into();
            }
            if let Some(w) = r.wrap_v {
                map.sampler.wrap_v = w.into();
            }
        }
        Ok(map)
    }

    /// An image file, decoded once however many materials use it.
    fn image(&mut self, file: &str, span: Range<usize>, srgb: bool) -> Result<Arc<Texture>> {
        let path = self.ctx.path(file);
        if let Some(t) = self.textures.get(&(path.clone(), srgb)) {
            return Ok(t.clone());
        }
        let what = format!("texture '{file}'");
        let img = image::open(&path)
            .map_err(|e| {
                self.ctx
                    .err(span.clone(), format!("{what} ({}): {e}", path.display()))
            })?
            .to_rgba8();
        let texture = Texture::from_rgba8(file, img.width(), img.height(), img.as_raw(), srgb)
            .map_err(|e| self.ctx.wrap(span.clone(), &what, e))?;
        let texture = Arc::new(texture);
        self.textures.insert((path, srgb), texture.clone());
        Ok(texture)
    }

    fn material_ref(&self, name: Option<&Spanned<String>>) -> Result<Material> {
        let Some(name) = name else {
            return Ok(Material::default());
        };
        self.materials.get(name.get_ref()).cloned().ok_or_else(|| {
            let mut known: Vec<_> = self.materials.keys().map(String::as_str).collect();
            known.sort();
            self.ctx.err(
                name.span(),
                format!(
                    "no material named '{}' (materials: {})",
                    name.get_ref(),
                    list(known.into_iter())
                ),
            )
        })
    }

    /// The mesh of the one geometry key of `m`, or `None` when it has none.
    fn geometry(&mut self, m: &RawMesh) -> Result<Option<Geometry>> {
        let ctx = self.ctx;
        let shape = |span: Range<usize>, what: &str, r: Result<Mesh>| -> Result<Geometry> {
            let mesh = r.map_err(|e| ctx.err(span, format!("{what}: {e}")))?;
            Ok(Geometry::Mesh((Arc::new(mesh), vec![Material::default()])))
        };
        let shared = if let Some(f) = &m.file {
            self.file(f)?
        } else if let Some(p) = &m.plane {
            let s = p.get_ref();
            shape(
                p.span(),
                "plane",
                procedural::plane(s.size_x.0, s.size_z.0, s.subdivisions),
            )?
        } else if let Some(c) = &m.cube {
            shape(c.span(), "cube", procedural::cube(c.get_ref().size.0))?
        } else if let Some(u) = &m.uv_sphere {
            let s = u.get_ref();
            shape(
                u.span(),
                "uv_sphere",
                procedural::uv_sphere(s.radius.0, s.segments, s.rings),
            )?
        } else if let Some(c) = &m.cylinder {
            let s = c.get_ref();
            shape(
                c.span(),
                "cylinder",
                procedural::cylinder(s.radius.0, s.height.0, s.segments),
            )?
        } else if let Some(c) = &m.cone {
            let s = c.get_ref();
            shape(
                c.span(),
                "cone",
                procedural::cone(s.radius.0, s.height.0, s.segments),
            )?
        } else if let Some(t) = &m.torus {
            let s = t.get_ref();
            shape(
                t.span(),
                "torus",
                procedural::torus(s.major.0, s.minor.0, s.segments, s.sides),
            )?
        } else {
            return Ok(None);
        };
        Ok(Some(shared))
    }

    /// A model file, loaded once however many nodes use it: a one-mesh
    /// format (OBJ, PLY, STL) as a mesh, a glTF file as a scene.
    fn file(&mut self, f: &Spanned<String>) -> Result<Geometry> {
        let path = self.ctx.path(f.get_ref());
        if let Some(s) = self.files.get(&path) {
            return Ok(s.clone());
        }
        let what = format!("mesh file '{}'", f.get_ref());
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        if !ext
            .as_deref()
            .is_some_and(|e| crate::scene::load::SCENE_EXTENSIONS.contains(&e))
        {
            let format = match &ext {
                Some(e) => format!("the model format '.{e}' is not supported"),
                None => "no extension tells the model format".to_string(),
            };
            return Err(self.ctx.err(
                f.span(),
                format!(
                    "{what}: {format} (supported: {})",
                    crate::scene::load::SCENE_EXTENSIONS.join(", ")
                ),
            ));
        }
        let failed = |e: Error| match e {
            Error::Io { path, source } => self.ctx.err(
                f.span(),
                format!("{what}: cannot read {}: {source}", path.display()),
            ),
            other => self.ctx.wrap(f.span(), &what, other),
        };
        let (geometry, warnings) = if matches!(ext.as_deref(), Some("gltf" | "glb")) {
            let mut loaded = crate::scene::load::load_scene(&path).map_err(failed)?;
            let warnings = std::mem::take(&mut loaded.warnings);
            (Geometry::Model(Arc::new(loaded)), warnings)
        } else {
            let model = crate::scene::load::load(&path).map_err(failed)?;
            let shared = (Arc::new(model.mesh), model.materials);
            (Geometry::Mesh(shared), model.warnings)
        };
        for w in warnings {
            self.warnings.push(format!("{}: {w}", path.display()));
        }
        self.files.insert(path, geometry.clone());
        Ok(geometry)
    }

    fn node(&mut self, raw: &RawNode, parent: NodeId) -> Result<()> {
        let ctx = self.ctx;
        let local = compose(ctx, &raw.transform)?;
        let inline = RawMesh {
            file: raw.file.clone(),
            plane: raw.plane.clone(),
            cube: raw.cube.clone(),
            uv_sphere: raw.uv_sphere.clone(),
            cylinder: raw.cylinder.clone(),
            cone: raw.cone.clone(),
            torus: raw.torus.clone(),
        };
        // The geometry keys and the named-mesh reference: at most one.
        let mut keys = geometry_keys(&inline);
        if let Some(m) = &raw.mesh {
            keys.insert(0, ("mesh", m.span()));
        }
        if let Some(sp) = &raw.sphere {
            keys.push(("sphere", sp.span()));
        }
        if let Some(pl) = &raw.infinite_plane {
            keys.push(("infinite_plane", pl.span()));
        }
        let analytic = raw.sphere.is_some() || raw.infinite_plane.is_some();
        if keys.len() > 1 {
            return Err(two_geometries(ctx, &keys));
        }
        let geometry: Option<(Geometry, Range<usize>)> = if analytic {
            None
        } else if let Some(name) = &raw.mesh {
            let shared = self.meshes.get(name.get_ref()).cloned().ok_or_else(|| {
                let mut known: Vec<_> = self.meshes.keys().map(String::as_str).collect();
                known.sort();
                ctx.err(
                    name.span(),
                    format!(
                        "no mesh named '{}' (meshes: {})",
                        name.get_ref(),
                        list(known.into_iter())
                    ),
                )
            })?;
            Some((shared, name.span()))
        } else {
            let span = keys.first().map(|k| k.1.clone());
            self.geometry(&inline)?.zip(span)
        };
        let name = raw.name.clone().unwrap_or_else(|| match keys.first() {
            Some((key, _)) => (*key).to_string(),
            None => "node".to_string(),
        });
        if let Some(l) = &raw.lights {
            if !matches!(geometry, Some((Geometry::Model(_), _))) {
                return Err(ctx.err(
                    l.span(),
                    "'lights' applies to a node whose geometry is a glTF file (.gltf, .glb)",
                ));
            }
        }
        let id = self.scene.add_node(parent, &name, local);
        if let Some((geometry, span)) = geometry {
            let material = match &raw.material {
                Some(m) => Some(self.material_ref(Some(m))?),
                None => None,
            };
            let triangles = match &geometry {
                Geometry::Mesh((mesh, _)) => mesh.triangle_count(),
                Geometry::Model(m) => m.scene.triangle_count(),
            };
            self.triangles += triangles;
            if self.triangles > MAX_TRIANGLES {
                return Err(ctx.err(
                    span,
                    format!(
                        "the instances add up to {} triangles, more than the limit of {MAX_TRIANGLES}",
                        self.triangles
                    ),
                ));
            }
            match geometry {
                Geometry::Mesh((mesh, mut materials)) => {
                    if let Some(m) = material {
                        materials = vec![m; materials.len()];
                    }
                    self.scene.add_instance(id, &name, mesh, materials);
                }
                Geometry::Model(model) => {
                    let mut scene = model.scene.clone();
                    if let Some(m) = material {
                        for o in &mut scene.objects {
                            o.materials = vec![m.clone(); o.materials.len()];
                        }
                    }
                    if raw.lights.as_ref().is_some_and(|l| !*l.get_ref()) {
                        scene.lights.clear();
                    }
                    self.scene
                        .graft(scene, id)
                        .map_err(|e| ctx.wrap(span, "glTF file", e))?;
                    self.models.push(ModelNode {
                        name: name.clone(),
                        node: id,
                        model,
                    });
                }
            }
        } else if let Some(sp) = &raw.sphere {
            let radius = sp.get_ref().radius.get_ref().0;
            if radius <= 0.0 {
                return Err(ctx.err(
                    sp.get_ref().radius.span(),
                    format!("sphere radius must be positive (got {radius})"),
                ));
            }
            let sphere = Sphere {
                name: name.clone(),
                center: sp.get_ref().center.map_or(Vec3::ZERO, |c| c.0),
                radius,
                material: self.material_ref(raw.material.as_ref())?,
            };
            self.scene.add_sphere(id, sphere);
            // A sphere under an uneven scale or a shear would be an
            // ellipsoid: refused here, where the node is known.
            self.scene
                .validate_leaf(self.scene.analytic.len() - 1)
                .map_err(|e| ctx.err(sp.span(), e))?;
        } else if let Some(pl) = &raw.infinite_plane {
            let normal = pl
                .get_ref()
                .normal
                .get_ref()
                .0
                .try_normalize()
                .ok_or_else(|| {
                    ctx.err(
                        pl.get_ref().normal.span(),
                        "plane normal must not be the zero vector",
                    )
                })?;
            let plane = Plane {
                name: name.clone(),
                point: pl.get_ref().point.map_or(Vec3::ZERO, |p| p.0),
                normal,
                material: self.material_ref(raw.material.as_ref())?,
            };
            let index = self.scene.add_plane(id, plane);
            if self.scene.planes[index].normal == Vec3::ZERO {
                return Err(ctx.err(
                    pl.span(),
                    format!("infinite plane '{name}': its node's transform is singular"),
                ));
            }
        } else if let Some(m) = &raw.material {
            return Err(ctx.err(
                m.span(),
                "material on a node without geometry (give mesh, file, a shape, sphere or infinite_plane)",
            ));
        }
        for child in &raw.children {
            self.node(child, id)?;
        }
        Ok(())
    }

    /// A `[[camera]]` with `from`: camera `index` of the glTF file that the
    /// node named `from` instances, placed by that node's world transform.
    fn model_camera(&self, c: &RawCamera, from: &Spanned<String>) -> Result<CameraSpec> {
        let ctx = self.ctx;
        let own: [(&str, Option<Range<usize>>); 7] = [
            ("eye", c.eye.as_ref().map(Spanned::span)),
            ("target", c.target.as_ref().map(Spanned::span)),
            ("up", c.up.as_ref().map(Spanned::span)),
            ("fov", c.fov.as_ref().map(Spanned::span)),
            ("near", c.near.as_ref().map(Spanned::span)),
            ("far", c.far.as_ref().map(Spanned::span)),
            ("projection", c.projection.as_ref().map(Spanned::span)),
        ];
        if let Some((key, Some(span))) = own.into_iter().find(|k| k.1.is_some()) {
            return Err(ctx.err(
                span,
                format!("a camera taken from a model ('from') has no '{key}': the model's camera sets it"),
            ));
        }
        let named: Vec<&ModelNode> = self
            .models
            .iter()
            .filter(|m| &m.name == from.get_ref())
            .collect();
        let m = match named.as_slice() {
            [m] => *m,
            [] => {
                let mut known: Vec<&str> = self.models.iter().map(|m| m.name.as_str()).collect();
                known.sort();
                known.dedup();
                return Err(ctx.err(
                    from.span(),
                    format!(
                        "no node named '{}' instances a glTF file (such nodes: {})",
                        from.get_ref(),
                        list(known.into_iter())
                    ),
                ));
            }
            more => {
                return Err(ctx.err(
                    from.span(),
                    format!(
                        "{} nodes named '{}' instance a glTF file: give them different names",
                        more.len(),
                        from.get_ref()
                    ),
                ))
            }
        };
        let (index, span) = match &c.index {
            Some(n) => (*n.get_ref(), n.span()),
            None => (0, from.span()),
        };
        let cameras = &m.model.cameras;
        let Some((label, cam)) = cameras.get(index) else {
            let have = match cameras.len() {
                0 => "has no cameras".to_string(),
                1 => "has 1 camera (index 0)".to_string(),
                n => format!("has {n} cameras (index 0 to {})", n - 1),
            };
            return Err(ctx.err(
                span,
                format!(
                    "camera index {index}: the glTF file of node '{}' {have}",
                    m.name
                ),
            ));
        };
        let name = c
            .name
            .as_ref()
            .map_or_else(|| label.clone(), |n| n.get_ref().clone());
        let world = self.scene.world_from_node(m.node);
        placed_camera(name, cam, world).map_err(|e| ctx.wrap(from.span(), "camera", e))
    }

    fn light(&self, l: &Spanned<RawLight>) -> Result<Light> {
        let ctx = self.ctx;
        let r = l.get_ref();
        let kind = r.kind;
        let type_name = match kind {
            LightType::Point => "point",
            LightType::Directional => "directional",
            LightType::Spot => "spot",
        };
        // Keys that do not belong to the light's type.
        let stray: [(&str, Option<Range<usize>>, bool); 5] = [
            (
                "position",
                r.position.as_ref().map(Spanned::span),
                kind != LightType::Directional,
            ),
            (
                "direction",
                r.direction.as_ref().map(Spanned::span),
                kind != LightType::Point,
            ),
            (
                "attenuation",
                r.attenuation.as_ref().map(Spanned::span),
                kind != LightType::Directional,
            ),
            (
                "cone_angle",
                r.cone_angle.as_ref().map(Spanned::span),
                kind == LightType::Spot,
            ),
            (
                "falloff",
                r.falloff.as_ref().map(Spanned::span),
                kind == LightType::Spot,
            ),
        ];
        for (key, span, allowed) in &stray {
            if let (Some(span), false) = (span, allowed) {
                return Err(ctx.err(span.clone(), format!("a {type_name} light has no '{key}'")));
            }
        }
        let need = |v: &Option<Spanned<V3>>, key: &str| {
            v.as_ref()
                .map(|s| (s.get_ref().0, s.span()))
                .ok_or_else(|| ctx.err(l.span(), format!("a {type_name} light needs '{key}'")))
        };
        let mut color = r.color.map_or(Vec3::ONE, |c| c.0);
        if let Some(i) = &r.intensity {
            color *= in_range(ctx, i, "intensity", 0.0, f32::MAX)?;
        }
        let attenuation = match &r.attenuation {
            Some(a) => {
                let v = a.get_ref().map(|n| n.0);
                if v.iter().any(|&c| c < 0.0) || v == [0.0; 3] {
                    return Err(ctx.err(
                        a.span(),
                        "attenuation coefficients [a1, a2, a3] must not be negative, nor all zero",
                    ));
                }
                v
            }
            None => [1.0, 0.0, 0.0],
        };
        let direction = |ctx: &Ctx| -> Result<Vec3> {
            let (d, span) = need(&r.direction, "direction")?;
            if d == Vec3::ZERO {
                return Err(ctx.err(span, "light direction must not be the zero vector"));
            }
            Ok(d)
        };
        Ok(match kind {
            LightType::Point => {
                Light::point(need(&r.position, "position")?.0, color).with_attenuation(attenuation)
            }
            LightType::Directional => Light::directional(direction(ctx)?, color),
            LightType::Spot => {
                let position = need(&r.position, "position")?.0;
                let cone = match &r.cone_angle {
                    Some(c) => {
                        let deg = c.get_ref().0;
                        if !(deg > 0.0 && deg <= 90.0) {
                            return Err(ctx.err(
                                c.span(),
                                format!("cone_angle {deg} must lie in (0, 90] degrees"),
                            ));
                        }
                        deg
                    }
                    None => 30.0,
                };
                let falloff = match &r.falloff {
                    Some(f) => in_range(ctx, f, "falloff", 0.0, f32::MAX)?,
                    None => 1.0,
                };
                Light::spot(position, direction(ctx)?, cone.to_radians(), falloff, color)
                    .with_attenuation(attenuation)
            }
        })
    }
}

fn two_geometries(ctx: &Ctx, keys: &[(&str, Range<usize>)]) -> Error {
    let mut keys = keys.to_vec();
    keys.sort_by_key(|k| k.1.start);
    ctx.err(
        keys[1].1.clone(),
        format!(
            "one geometry per node or mesh: '{}' and '{}' are both given (use child nodes for more)",
            keys[0].0, keys[1].0
        ),
    )
}

fn list<'s>(names: impl Iterator<Item = &'s str>) -> String {
    let v: Vec<_> = names.map(|n| format!("'{n}'")).collect();
    if v.is_empty() {
        "none".to_string()
    } else {
        v.join(", ")
    }
}

fn in_range(ctx: &Ctx, v: &Spanned<Num>, what: &str, lo: f32, hi: f32) -> Result<f32> {
    let x = v.get_ref().0;
    if x < lo || x > hi {
        let range = if hi == f32::MAX {
            format!("at least {lo}")
        } else {
            format!("in [{lo}, {hi}]")
        };
        return Err(ctx.err(v.span(), format!("{what} must be {range} (got {x})")));
    }
    Ok(x)
}

/// The matrix of a transform list: `[A, B, C]` is `C · B · A`. The product
/// starts from the first operation (not from the identity), so a list
/// gives bit for bit the matrix of the same product written in code.
fn compose(ctx: &Ctx, ops: &[Spanned<Op>]) -> Result<Mat4> {
    let mut m: Option<Mat4> = None;
    for op in ops {
        let a = op_matrix(ctx, op)?;
        let next = match m {
            None => a,
            Some(m) => a * m,
        };
        let det = next.determinant();
        if !(det.is_finite() && det != 0.0 && next.is_finite()) {
            return Err(ctx.err(
                op.span(),
                "the transform becomes singular or overflows here (a zero scale?)",
            ));
        }
        m = Some(next);
    }
    Ok(m.unwrap_or(Mat4::IDENTITY))
}

/// The matrix of one operation (degrees become radians in f32, as
/// `f32::to_radians` does in code).
fn op_matrix(ctx: &Ctx, op: &Spanned<Op>) -> Result<Mat4> {
    let bad = |what: &str, e: Error| ctx.wrap(op.span(), what, e);
    Ok(match op.get_ref() {
        Op::Translate(t) => transform::translation(t.0),
        Op::RotateX(d) => transform::rotation_x(d.0.to_radians()),
        Op::RotateY(d) => transform::rotation_y(d.0.to_radians()),
        Op::RotateZ(d) => transform::rotation_z(d.0.to_radians()),
        Op::Rotate(r) => {
            let m = transform::rotation_axis(r.axis.0, r.degrees.0.to_radians())
                .map_err(|e| bad("rotate", e))?;
            match r.center {
                Some(c) => transform::about_point(c.0, m),
                None => m,
            }
        }
        Op::Scale(s) => transform::scaling(s.0),
        Op::Shear(s) => {
            let g = |c: Option<Num>| c.map_or(0.0, |n| n.0);
            transform::shear(g(s.xy), g(s.xz), g(s.yx), g(s.yz), g(s.zx), g(s.zy))
        }
        Op::Reflect(axes) => {
            let mut negate = [false; 3];
            for ch in axes.chars() {
                let i = match ch {
                    'x' => 0,
                    'y' => 1,
                    'z' => 2,
                    _ => {
                        return Err(ctx.err(
                            op.span(),
                            format!("reflect '{axes}': name the axes to negate with x, y and z, e.g. \"x\" or \"xz\""),
                        ))
                    }
                };
                if negate[i] {
                    return Err(ctx.err(op.span(), format!("reflect '{axes}': '{ch}' twice")));
                }
                negate[i] = true;
            }
            if negate == [false; 3] {
                return Err(ctx.err(op.span(), "reflect: name at least one axis (x, y, z)"));
            }
            transform::reflection(BVec3::from_array(negate))
        }
        Op::ReflectPlane(p) => transform::reflection_plane(Vec4::from_array(p.map(|n| n.0)))
            .map_err(|e| bad("reflect_plane", e))?,
        Op::LookAt(l) => View::look_at(l.eye.0, l.target.0, l.up.map_or(Vec3::Y, |u| u.0))
            .map_err(|e| bad("look_at", e))?
            .world_from_view(),
        Op::Matrix(rows) => Mat4::from_cols_array_2d(&rows.map(|r| r.map(|n| n.0))).transpose(),
    })
}

/// A camera of a model (in the model's coordinates) as a [`CameraSpec`]
/// placed by `world`: the eye as a point, the look and up directions as
/// vectors; near, far and an orthographic camera's height scale with the
/// transform along the look and up directions (exact for a similarity).
/// The vertical field of view (or height) is kept and the image's aspect
/// used, as `--camera-index` does (`gltf::fit_aspect`).
fn placed_camera(name: String, cam: &crate::camera::Camera, world: Mat4) -> Result<CameraSpec> {
    use crate::camera::Projection;
    let v = &cam.view;
    let eye = world.transform_point3(v.eye);
    let forward = world.transform_vector3(-v.n);
    let up = world.transform_vector3(v.v);
    let along = forward.length();
    let (Some(dir), true) = (forward.try_normalize(), up.length() > 0.0) else {
        return Err(Error::invalid(
            "the node's transform flattens the camera's view",
        ));
    };
    let (projection, fov, distance, near, far) = match cam.projection {
        Projection::Perspective {
            fovy, near, far, ..
        } => (
            ProjectionKind::Perspective,
            fovy.to_degrees(),
            1.0,
            near,
            far,
        ),
        Projection::Orthographic {
            bottom,
            top,
            near,
            far,
            ..
        } => {
            // The height at the target distance is the box's when the
            // target is half the height away and the field 90°.
            let half = 0.5 * (top - bottom) * up.length();
            (ProjectionKind::Orthographic, 90.0, half, near, far)
        }
        _ => {
            return Err(Error::Unsupported(
                "only perspective and orthographic model cameras".into(),
            ))
        }
    };
    Ok(CameraSpec {
        name,
        eye: Some(eye),
        target: Some(eye + dir * distance),
        up,
        fov_degrees: fov,
        near: Some(near * along),
        far: Some(far * along),
        projection,
    })
}

fn camera(ctx: &Ctx, index: usize, c: &RawCamera) -> Result<CameraSpec> {
    let projection: ProjectionKind = c
        .projection
        .as_ref()
        .map_or(ProjectionKind::Perspective, |p| (*p.get_ref()).into());
    let fov = match &c.fov {
        Some(f) => {
            let deg = f.get_ref().0;
            if !(deg > 0.0 && deg < 180.0) {
                return Err(ctx.err(f.span(), format!("fov {deg} is outside (0, 180) degrees")));
            }
            deg
        }
        None => 40.0,
    };
    let near = c.near.as_ref().map(|n| (n.get_ref().0, n.span()));
    let far = c.far.as_ref().map(|n| (n.get_ref().0, n.span()));
    if let Some((n, span)) = &near {
        if *n <= 0.0 && projection == ProjectionKind::Perspective {
            return Err(ctx.err(
                span.clone(),
                format!("near {n} must be greater than 0 for a perspective camera"),
            ));
        }
    }
    if let (Some((n, _)), Some((f, span))) = (&near, &far) {
        if n >= f {
            return Err(ctx.err(
                span.clone(),
                format!("near plane {n} must be closer than far plane {f}"),
            ));
        }
    }
    let up = c.up.as_ref().map_or(Vec3::Y, |u| u.get_ref().0);
    if up == Vec3::ZERO {
        let span = c.up.as_ref().map(Spanned::span).unwrap_or(0..0);
        return Err(ctx.err(span, "camera up vector must not be the zero vector"));
    }
    let eye = c.eye.as_ref().map(|e| e.get_ref().0);
    let target = c.target.as_ref().map(|t| t.get_ref().0);
    if let Some(i) = &c.index {
        return Err(ctx.err(i.span(), "'index' picks a model's camera: it needs 'from'"));
    }
    if let (Some(e), Some(t), Some(span)) = (eye, target, c.eye.as_ref().map(Spanned::span)) {
        View::look_at(e, t, up).map_err(|err| ctx.wrap(span, "camera", err))?;
    }
    Ok(CameraSpec {
        name: c
            .name
            .as_ref()
            .map_or_else(|| format!("camera {}", index + 1), |n| n.get_ref().clone()),
        eye,
        target,
        up,
        fov_degrees: fov,
        near: near.map(|n| n.0),
        far: far.map(|f| f.0),
        projection,
    })
}

fn settings(ctx: &Ctx, r: &RawRender) -> Result<Settings> {
    fn choice<T: std::str::FromStr<Err = String>>(
        ctx: &Ctx,
        v: &Option<Spanned<String>>,
    ) -> Result<Option<T>> {
        v.as_ref()
            .map(|s| {
                s.get_ref()
                    .parse()
                    .map_err(|e: String| ctx.err(s.span(), e))
            })
            .transpose()
    }
    let size = match &r.size {
        Some(s) => {
            let Size(w, h) = *s.get_ref();
            crate::frame::check_size(w, h).map_err(|e| ctx.err(s.span(), e.to_string()))?;
            Some((w, h))
        }
        None => None,
    };
    let at_least_one = |v: &Option<Spanned<u32>>, what: &str| -> Result<Option<u32>> {
        match v {
            Some(s) if *s.get_ref() == 0 => {
                Err(ctx.err(s.span(), format!("{what} must be at least 1")))
            }
            Some(s) => Ok(Some(*s.get_ref())),
            None => Ok(None),
        }
    };
    let visibility = match &r.visibility {
        Some(v) if !VISIBILITY_NAMES.contains(&v.get_ref().as_str()) => {
            return Err(ctx.err(
                v.span(),
                format!(
                    "unknown visibility '{}' (expected {})",
                    v.get_ref(),
                    VISIBILITY_NAMES.join(", ")
                ),
            ))
        }
        v => v.as_ref().map(|v| v.get_ref().clone()),
    };
    Ok(Settings {
        renderer: r.renderer,
        accel: choice(ctx, &r.accel)?,
        shading: choice(ctx, &r.shading)?,
        cull: choice(ctx, &r.cull)?,
        wireframe: r.wireframe,
        triangle_algorithm: choice(ctx, &r.triangle_algorithm)?,
        line_algorithm: choice(ctx, &r.line_algorithm)?,
        size,
        samples: at_least_one(&r.samples, "samples")?,
        max_depth: at_least_one(&r.max_depth, "max_depth")?,
        aperture: r
            .aperture
            .as_ref()
            .map(|a| in_range(ctx, a, "aperture", 0.0, f32::MAX))
            .transpose()?,
        focus_distance: match &r.focus_distance {
            Some(f) if f.get_ref().0 <= 0.0 => {
                return Err(ctx.err(
                    f.span(),
                    format!("focus_distance must be positive (got {})", f.get_ref().0),
                ))
            }
            f => f.as_ref().map(|f| f.get_ref().0),
        },
        shadows: r.shadows.map(|s| s.0),
        visibility,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_and_column_count_lines_and_characters_from_one() {
        let text = "ab\né€x\n\ny";
        assert_eq!(line_column(text, 0), (1, 1));
        assert_eq!(line_column(text, 2), (1, 3));
        assert_eq!(line_column(text, 3), (2, 1));
        // 'x' follows two multi-byte characters: byte 3 + 2 + 3.
        assert_eq!(line_column(text, 8), (2, 3));
        // Inside a character: its start. Past the end: the end.
        assert_eq!(line_column(text, 4), (2, 1));
        assert_eq!(line_column(text, 99), (4, 2));
    }
}
