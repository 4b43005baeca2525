//! How to render: [`RenderOptions`], every setting of the settings table
//! (`render::settings`) held once, and the per-renderer settings the
//! facade derives from it.

use crate::camera::{ProjectionKind, Viewport};
use crate::error::{Error, Result};
use crate::frame::{AuxParts, Scissor};
use crate::raster::shadow::MapSize;
use crate::raster::{
    CullMode, LineAlgorithm, RasterSettings, ShadowFilter, ShadowSettings, TriangleAlgorithm,
    Visibility,
};
use crate::scene::retexture::TextureOverride;
use crate::scene::texture::Filter;
use crate::scene::texture::Wrap;
use crate::shade::ShadingMode;
use crate::trace::accel::instance::Levels;
use crate::trace::accel::AccelKind;
use crate::trace::TraceSettings;

/// The two renderers.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Renderer {
    /// The rasterization pipeline.
    #[default]
    Raster,
    /// The Whitted ray tracer.
    Trace,
}

crate::named_words!(
    Renderer,
    "renderer",
    [("raster", Renderer::Raster), ("trace", Renderer::Trace)]
);

/// Every render setting, each once. The fields are the settings table's
/// entries (`render::settings::SETTINGS`, which gives each one's name,
/// accepted values, default and help); the defaults are the table's.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOptions {
    /// Which renderer.
    pub renderer: Renderer,
    /// The shading mode, both renderers.
    pub shading: ShadingMode,
    /// Back-face culling (rasterizer).
    pub cull: CullMode,
    /// Draw triangle edges only (rasterizer).
    pub wireframe: bool,
    /// The line scan converter: the wireframe, and the scene's lines in
    /// both renderers.
    pub line_algorithm: LineAlgorithm,
    /// The triangle scan converter (rasterizer).
    pub triangle_algorithm: TriangleAlgorithm,
    /// The visible-surface algorithm (rasterizer).
    pub visibility: Visibility,
    /// The viewport (rasterizer; the whole image when `None`).
    pub viewport: Option<Viewport>,
    /// Only pixels inside are rendered, both renderers.
    pub scissor: Option<Scissor>,
    /// Hierarchical view-frustum culling of the scene graph (rasterizer).
    pub cull_frustum: bool,
    /// Shadows: shadow maps in the rasterizer, shadow rays in the tracer.
    pub shadows: bool,
    /// The shadow maps' filter (rasterizer).
    pub shadow_filter: ShadowFilter,
    /// The shadow maps' size (rasterizer).
    pub shadow_map_size: MapSize,
    /// The acceleration structure (ray tracer).
    pub accel: AccelKind,
    /// One structure or per-mesh structures under an instance BVH (ray
    /// tracer).
    pub levels: Levels,
    /// Recursion limit, 1 is ray casting (ray tracer).
    pub max_depth: u32,
    /// Samples per pixel (ray tracer).
    pub samples: u32,
    /// Multisample anti-aliasing: samples per pixel, 1, 2, 4 or 8
    /// (rasterizer; `raster::msaa`).
    pub msaa: u32,
    /// Area lights: shadow rays per lit point (ray tracer), spot lights
    /// standing in for the emitters (rasterizer).
    pub area_light_samples: u32,
    /// Lens radius, 0 a pinhole (ray tracer).
    pub aperture: f32,
    /// Distance of the sharp plane; the surface at the image centre when
    /// `None` (ray tracer).
    pub focus_distance: Option<f32>,
    /// A diffuse map on every material: `checker`, `grid` or an image file.
    pub texture: Option<String>,
    /// The filter of every texture; each texture's own when `None`.
    pub texture_filter: Option<Filter>,
    /// The wrap of every texture; each texture's own when `None`.
    pub texture_wrap: Option<Wrap>,
    /// The environment: an equirectangular `.hdr`, `.exr` or `.png` map,
    /// a colour `#rrggbb` or `r,g,b`, or `gradient:#top,#bottom`
    /// (`scene::environment`); the scene's background colour when `None`.
    pub environment: Option<String>,
    /// The strength of the environment's diffuse light (0: seen and
    /// reflected only).
    pub environment_light: f32,
    /// Materials' normal maps are used (else the interpolated normals).
    pub normal_maps: bool,
    /// Worker threads; all cores when `None`.
    pub threads: Option<usize>,
    /// The memory a render may hold, in MiB (`render::memory`); unbounded
    /// when `None`.
    pub max_memory: Option<u32>,
    /// The projection; the camera's own when `None`.
    pub projection: Option<ProjectionKind>,
    /// Also produce the auxiliary outputs (`frame::AuxBuffers`). Not a
    /// setting: what a front end asks for.
    pub aux: bool,
    /// Which of the auxiliary outputs `aux` fills (the others are left
    /// empty). Not a setting: what a front end asks for.
    pub aux_parts: AuxParts,
    /// The ray tracer also measures its work per primary ray (nodes or
    /// cells visited, primitives tested) on every 4th pixel of every 4th
    /// row, into the frame's `TraceStats::accel.per_ray`: one more pass of
    /// closest-hit queries, for statistics (the command line's `--stats`).
    /// Not a setting.
    pub measure_rays: bool,
    /// The colour is wanted. Off, only the depth and the auxiliary outputs
    /// are (the machine-learning outputs): the ray tracer casts primary
    /// rays only (no lighting, shadow or secondary rays), the rasterizer
    /// draws no shadow maps, and the colour buffer holds no meaningful
    /// image; depth and the auxiliary outputs are the same bits as with it
    /// on. Not a setting: what a front end asks for.
    pub color: bool,
}

impl Default for RenderOptions {
    /// The settings table's defaults.
    fn default() -> Self {
        RenderOptions {
            renderer: Renderer::Raster,
            shading: ShadingMode::Phong,
            cull: CullMode::Back,
            wireframe: false,
            line_algorithm: LineAlgorithm::Midpoint,
            triangle_algorithm: TriangleAlgorithm::Halfspace,
            visibility: Visibility::ZBuffer,
            viewport: None,
            scissor: None,
            cull_frustum: true,
            shadows: true,
            shadow_filter: ShadowFilter::Pcf,
            shadow_map_size: MapSize::Auto,
            accel: AccelKind::Bvh,
            levels: Levels::Auto,
            max_depth: 5,
            samples: 1,
            msaa: 1,
            area_light_samples: 4,
            aperture: 0.0,
            focus_distance: None,
            texture: None,
            texture_filter: None,
            texture_wrap: None,
            environment: None,
            environment_light: 1.0,
            normal_maps: true,
            threads: None,
            max_memory: None,
            projection: None,
            aux: false,
            aux_parts: AuxParts::ALL,
            measure_rays: false,
            color: true,
        }
    }
}

impl RenderOptions {
    /// The invariants a value's kind alone does not express (a viewport's
    /// positive size, its own check).
    pub(crate) fn check(&self) -> Result<()> {
        if let Some(v) = self.viewport {
            v.validate()?;
        }
        if crate::raster::msaa::samples(self.msaa).is_err() {
            // The setting's name is added by the table.
            return Err(Error::invalid(format!(
                "must be 1, 2, 4 or 8 samples, got {}",
                self.msaa
            )));
        }
        Ok(())
    }

    /// The rasterizer's settings.
    pub fn raster_settings(&self) -> RasterSettings {
        RasterSettings {
            shading: self.shading,
            cull: self.cull,
            triangle_algorithm: self.triangle_algorithm,
            wireframe: self.wireframe,
            line_algorithm: self.line_algorithm,
            viewport: self.viewport,
            visibility: self.visibility,
            scissor: self.scissor,
            msaa: self.msaa,
        }
    }

    /// The rasterizer's shadow maps for a `width`×`height` frame (`auto`
    /// resolved to the frame's longer side), checked.
    pub fn shadow_settings(&self, width: u32, height: u32) -> Result<ShadowSettings> {
        let s = ShadowSettings {
            enabled: self.shadows,
            map_size: self.shadow_map_size.resolve(width, height),
            filter: self.shadow_filter,
        };
        s.validate()?;
        Ok(s)
    }

    /// The ray tracer's settings.
    pub fn trace_settings(&self) -> TraceSettings {
        TraceSettings {
            shading: self.shading,
            max_depth: self.max_depth,
            samples: self.samples,
            area_light_samples: self.area_light_samples,
            aperture: self.aperture,
            focus_distance: self.focus_distance,
            accel: self.accel,
            shadows: self.shadows,
            scissor: self.scissor,
        }
    }

    /// The texture override the texture settings ask for.
    pub fn texture_override(&self) -> TextureOverride {
        TextureOverride {
            texture: self.texture.clone(),
            filter: self.texture_filter,
            wrap: self.texture_wrap,
        }
    }
}
