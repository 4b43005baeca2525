//! The scene file's structure as serde reads it (the `Raw*` tables):
//! every table is closed (`deny_unknown_fields`), so an unknown key is an
//! error naming it and the keys allowed there. Values the types cannot
//! check are checked by the builder at the value's span.
//!
//! Produced by `toml` from the text; consumed by the builder (`build.rs`
//! and its helpers). The `[render]` table's schema is in `render.rs`, the
//! transform operations' in `transform.rs`.

use std::collections::HashMap;
use std::fmt;

use glam::Vec3;
use serde::de::{self, Deserializer, Visitor};
use serde::Deserialize;
use toml::Spanned;

use super::render::RawRender;
use super::transform::Op;
use super::values::{Num, Triple, Word, V3};
use crate::camera::ProjectionKind;
use crate::scene::texture::{Filter, Wrap};
use crate::scene::LightType;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawFile {
    pub(super) ambient: Option<Triple>,
    pub(super) background: Option<Triple>,
    pub(super) focus: Option<RawBox>,
    pub(super) active_camera: Option<Spanned<String>>,
    pub(super) render: Option<RawRender>,
    #[serde(default)]
    pub(super) camera: Vec<RawCamera>,
    #[serde(default)]
    pub(super) light: Vec<Spanned<RawLight>>,
    #[serde(default)]
    pub(super) material: HashMap<String, RawMaterial>,
    #[serde(default)]
    pub(super) mesh: HashMap<String, Spanned<RawMesh>>,
    #[serde(default)]
    pub(super) node: Vec<RawNode>,
    #[serde(default)]
    pub(super) sphere: Vec<RawSphere>,
    #[serde(default)]
    pub(super) plane: Vec<RawPlane>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawBox {
    pub(super) min: V3,
    pub(super) max: V3,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawCamera {
    pub(super) name: Option<Spanned<String>>,
    pub(super) from: Option<Spanned<String>>,
    pub(super) index: Option<Spanned<usize>>,
    pub(super) eye: Option<Spanned<V3>>,
    pub(super) target: Option<Spanned<V3>>,
    pub(super) up: Option<Spanned<V3>>,
    pub(super) fov: Option<Spanned<Num>>,
    pub(super) fovx: Option<Spanned<Num>>,
    pub(super) frustum: Option<Spanned<[Num; 4]>>,
    pub(super) near: Option<Spanned<Num>>,
    pub(super) far: Option<Spanned<Num>>,
    pub(super) projection: Option<Spanned<Word<ProjectionKind>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawLight {
    #[serde(rename = "type")]
    pub(super) kind: Word<LightType>,
    pub(super) position: Option<Spanned<V3>>,
    pub(super) direction: Option<Spanned<V3>>,
    pub(super) color: Option<Triple>,
    pub(super) intensity: Option<Spanned<Num>>,
    pub(super) attenuation: Option<Spanned<[Num; 3]>>,
    pub(super) cone_angle: Option<Spanned<Num>>,
    pub(super) falloff: Option<Spanned<Num>>,
}

#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(rename_all = "lowercase")]
pub(super) enum AlphaName {
    Opaque,
    Mask,
    Blend,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawMaterial {
    pub(super) color: Option<Triple>,
    pub(super) ambient: Option<Triple>,
    pub(super) diffuse: Option<Triple>,
    pub(super) specular: Option<Triple>,
    pub(super) shininess: Option<Spanned<Num>>,
    pub(super) emissive: Option<Triple>,
    pub(super) opacity: Option<Spanned<Num>>,
    pub(super) reflectivity: Option<Triple>,
    pub(super) ior: Option<Spanned<Num>>,
    pub(super) alpha_mode: Option<AlphaName>,
    pub(super) alpha_cutoff: Option<Spanned<Num>>,
    pub(super) double_sided: Option<bool>,
    pub(super) texture: Option<Spanned<TextureSpec>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawTexture {
    pub(super) file: Option<Spanned<String>>,
    pub(super) checker: Option<Spanned<CheckerParams>>,
    pub(super) grid: Option<Spanned<GridParams>>,
    pub(super) srgb: Option<bool>,
    pub(super) filter: Option<Word<Filter>>,
    pub(super) min_filter: Option<Word<Filter>>,
    pub(super) mag_filter: Option<Word<Filter>>,
    pub(super) wrap: Option<Word<Wrap>>,
    pub(super) wrap_u: Option<Word<Wrap>>,
    pub(super) wrap_v: Option<Word<Wrap>>,
}

/// `Texture::checker`'s parameters; the defaults are `--texture checker`'s.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct CheckerParams {
    #[serde(default = "eight")]
    pub(super) squares: u32,
    #[serde(default = "light_grey")]
    pub(super) a: Triple,
    #[serde(default = "dark_grey")]
    pub(super) b: Triple,
    #[serde(default = "texels")]
    pub(super) size: u32,
}

/// `Texture::grid`'s parameters; the defaults are `--texture grid`'s.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct GridParams {
    #[serde(default = "eight")]
    pub(super) cells: u32,
    #[serde(default = "line_black")]
    pub(super) line: Triple,
    #[serde(default = "paper")]
    pub(super) background: Triple,
    #[serde(default = "texels")]
    pub(super) size: u32,
    #[serde(default = "six")]
    pub(super) line_width: u32,
}

pub(super) fn eight() -> u32 {
    8
}
pub(super) fn six() -> u32 {
    6
}
pub(super) fn texels() -> u32 {
    512
}
pub(super) fn light_grey() -> Triple {
    Triple(Vec3::splat(0.9))
}
pub(super) fn dark_grey() -> Triple {
    Triple(Vec3::splat(0.12))
}
pub(super) fn line_black() -> Triple {
    Triple(Vec3::splat(0.04))
}
pub(super) fn paper() -> Triple {
    Triple(Vec3::splat(0.85))
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct PlaneShape {
    #[serde(default = "one")]
    pub(super) size_x: Num,
    #[serde(default = "one")]
    pub(super) size_z: Num,
    #[serde(default = "one_u")]
    pub(super) subdivisions: u32,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct CubeShape {
    #[serde(default = "one")]
    pub(super) size: Num,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct UvSphereShape {
    #[serde(default = "one")]
    pub(super) radius: Num,
    #[serde(default = "thirty_two")]
    pub(super) segments: u32,
    #[serde(default = "sixteen")]
    pub(super) rings: u32,
}

/// The cylinder's and the cone's parameters.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RoundShape {
    #[serde(default = "half")]
    pub(super) radius: Num,
    #[serde(default = "one")]
    pub(super) height: Num,
    #[serde(default = "thirty_two")]
    pub(super) segments: u32,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct TorusShape {
    #[serde(default = "one")]
    pub(super) major: Num,
    #[serde(default = "quarter")]
    pub(super) minor: Num,
    #[serde(default = "forty_eight")]
    pub(super) segments: u32,
    #[serde(default = "twenty_four")]
    pub(super) sides: u32,
}

pub(super) fn one() -> Num {
    Num(1.0)
}
pub(super) fn half() -> Num {
    Num(0.5)
}
pub(super) fn quarter() -> Num {
    Num(0.25)
}
pub(super) fn one_u() -> u32 {
    1
}
pub(super) fn sixteen() -> u32 {
    16
}
pub(super) fn twenty_four() -> u32 {
    24
}
pub(super) fn thirty_two() -> u32 {
    32
}
pub(super) fn forty_eight() -> u32 {
    48
}

/// What a `[mesh.NAME]` table or a node holds: a model file or one
/// procedural shape (the node also may name a `[mesh.NAME]`).
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawMesh {
    pub(super) file: Option<Spanned<String>>,
    pub(super) plane: Option<Spanned<PlaneShape>>,
    pub(super) cube: Option<Spanned<CubeShape>>,
    pub(super) uv_sphere: Option<Spanned<UvSphereShape>>,
    pub(super) cylinder: Option<Spanned<RoundShape>>,
    pub(super) cone: Option<Spanned<RoundShape>>,
    pub(super) torus: Option<Spanned<TorusShape>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawNode {
    pub(super) name: Option<String>,
    #[serde(default)]
    pub(super) transform: Vec<Spanned<Op>>,
    pub(super) material: Option<Spanned<String>>,
    pub(super) mesh: Option<Spanned<String>>,
    pub(super) file: Option<Spanned<String>>,
    pub(super) plane: Option<Spanned<PlaneShape>>,
    pub(super) cube: Option<Spanned<CubeShape>>,
    pub(super) uv_sphere: Option<Spanned<UvSphereShape>>,
    pub(super) cylinder: Option<Spanned<RoundShape>>,
    pub(super) cone: Option<Spanned<RoundShape>>,
    pub(super) torus: Option<Spanned<TorusShape>>,
    /// An analytic sphere in the node's coordinates (exact in the tracer).
    pub(super) sphere: Option<Spanned<NodeSphere>>,
    /// An infinite plane in the node's coordinates.
    pub(super) infinite_plane: Option<Spanned<NodePlane>>,
    pub(super) lights: Option<Spanned<bool>>,
    #[serde(default)]
    pub(super) children: Vec<RawNode>,
}

/// A node's analytic sphere: radius, centre (default the node's origin).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct NodeSphere {
    pub(super) radius: Spanned<Num>,
    pub(super) center: Option<V3>,
}

/// A node's infinite plane: the front normal, a point (default the node's
/// origin).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct NodePlane {
    pub(super) normal: Spanned<V3>,
    pub(super) point: Option<V3>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawSphere {
    pub(super) name: Option<String>,
    pub(super) center: V3,
    pub(super) radius: Spanned<Num>,
    pub(super) material: Option<Spanned<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawPlane {
    pub(super) name: Option<String>,
    pub(super) point: V3,
    pub(super) normal: Spanned<V3>,
    pub(super) material: Option<Spanned<String>>,
}

/// A texture: a file name, or a table.
#[derive(Debug)]
pub(super) enum TextureSpec {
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
