//! The rasterizer's settings and view: what a frame is drawn with
//! ([`RasterSettings`], the [`Visibility`] algorithm among them) and what
//! it needs of the camera ([`RasterView`]).
//!
//! Made by the front ends (the `render` facade, the CLI, Python) and read
//! by every stage below the orchestrator (`raster::pipeline`): the
//! visible-surface algorithms, the shadow maps, the lines and the auxiliary
//! outputs. It sits below all of them and uses none of them.

use glam::{Mat4, Vec3};

use super::lines::LineAlgorithm;
use super::triangle::TriangleAlgorithm;
use super::CullMode;
use crate::camera::Viewport;
use crate::frame::{Scissor, MAX_DIMENSION};
use crate::shade::ShadingMode;

/// What the pipeline needs to know of the camera.
#[derive(Clone, Copy, Debug)]
pub struct RasterView {
    /// `clip_from_view · view_from_world`.
    pub clip_from_world: Mat4,
    /// The viewing transform (the notes' `A⁻¹`).
    pub view_from_world: Mat4,
    /// The eye in world coordinates (the centre of projection).
    pub eye: Vec3,
    /// False for parallel projections, whose view vector `V` is the same at
    /// every point: `backward`.
    pub perspective: bool,
    /// The unit vector from the scene towards the camera (the notes' `n`).
    pub backward: Vec3,
}

impl RasterView {
    /// The view of a camera.
    pub fn from_camera(camera: &crate::camera::Camera) -> RasterView {
        RasterView {
            clip_from_world: camera.clip_from_world(),
            view_from_world: camera.view.view_from_world(),
            eye: camera.view.eye,
            perspective: camera.projection.is_perspective(),
            backward: camera.view.n,
        }
    }
}

/// How to rasterize.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RasterSettings {
    /// Shading mode.
    pub shading: ShadingMode,
    /// Back-face culling.
    pub cull: CullMode,
    /// Triangle scan converter.
    pub triangle_algorithm: TriangleAlgorithm,
    /// Draw triangle edges as lines instead of filling.
    pub wireframe: bool,
    /// Line scan converter for the wireframe.
    pub line_algorithm: LineAlgorithm,
    /// The viewport (glViewport's x, y, w, h, measured from the top-left
    /// here); the whole image when `None`. Pixels outside it keep the
    /// background.
    pub viewport: Option<Viewport>,
    /// The visible-surface algorithm (`raster::visibility`).
    pub visibility: Visibility,
    /// The scissor rectangle: only pixels inside it are rasterized (the
    /// rest keep the background); the whole image when `None`.
    pub scissor: Option<Scissor>,
    /// Samples per pixel (`raster::msaa`): 1, 2, 4 or 8; 0 is 1. The
    /// wireframe draws one; the list-priority visibility algorithms refuse
    /// more.
    pub msaa: u32,
}

/// How far a viewport may reach outside the image, in pixels: snapped
/// window coordinates must stay within the rasterizer's fixed-point range.
pub const VIEWPORT_REACH: f32 = 2.0 * MAX_DIMENSION as f32;
/// The visible-surface algorithm of the rasterizer (`--visibility`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Visibility {
    /// The z-buffer (notes: "Z-Buffer | Depth Buffer").
    #[default]
    ZBuffer,
    /// Painter's algorithm: sort by farthest depth, draw back to front.
    Painter,
    /// List priority with the Newell–Newell–Sancha tests and splitting.
    Newell,
    /// A BSP tree traversed back to front from the eye.
    Bsp,
}

crate::named_words!(
    Visibility,
    "visibility",
    [
        ("zbuffer", Visibility::ZBuffer),
        ("painter", Visibility::Painter),
        ("newell", Visibility::Newell),
        ("bsp", Visibility::Bsp),
    ]
);
