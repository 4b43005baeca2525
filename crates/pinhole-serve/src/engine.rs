//! The render core of the server, synchronous: a loaded model with its
//! [`SceneCache`] (built once, many views rendered through it), a request
//! (camera, size, settings by the table's names, stage view) checked into
//! the library's types, and the frame turned into what the page shows.
//!
//! A request's settings go through the one settings table
//! (`pinhole::render::settings`), so its errors are the CLI's; the camera
//! goes through [`CameraSpec::resolve`] as `pinhole render --eye --target
//! --up --fov` does, so the pixels are the command line's.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Mutex;

use glam::Vec3;
use pinhole::camera::Camera;
use pinhole::frame::{AuxBuffers, AuxParts, FrameBuffer};
use pinhole::render::settings::{self, Kind, Value, SETTINGS};
use pinhole::render::{CameraSpec, FrameStats, RenderOptions, SceneCache};
use pinhole::scene::Scene;
use pinhole::{Error, Result};
use serde::{Deserialize, Serialize};
use serde_json::json;

use crate::paths::ModelDir;

/// The largest image side the server renders.
pub const MAX_SIDE: u32 = 4096;
/// The most pixels of one image (the page caps itself lower).
pub const MAX_PIXELS: u64 = 4096 * 2304;
/// The memory bound (MiB) of a render when a request gives none or more.
pub const MAX_MEMORY_MIB: u32 = 2048;

/// A loaded model and what its renders keep.
pub struct Model {
    /// What it is called in the page.
    pub name: String,
    /// The scene as loaded.
    pub scene: Scene,
    /// The loader's warnings.
    pub warnings: Vec<String>,
    /// The prepared scene (texture settings applied) and its cache.
    state: Mutex<Prepared>,
}

#[derive(Default)]
struct Prepared {
    key: Option<String>,
    scene: Option<Scene>,
    cache: SceneCache,
}

impl Model {
    /// A model from a scene.
    pub fn new(name: String, scene: Scene, warnings: Vec<String>) -> Model {
        Model {
            name,
            scene,
            warnings,
            state: Mutex::new(Prepared::default()),
        }
    }

    /// Loads `path` (any format `pinhole::load` reads), named `name`.
    pub fn load(path: &Path, name: &str) -> Result<Model> {
        let loaded = pinhole::load(path)?;
        Ok(Model::new(name.to_string(), loaded.scene, loaded.warnings))
    }

    /// The built-in scene `name`.
    pub fn builtin(name: &str) -> Result<Model> {
        let scene = pinhole::scene::builtin::builtin(name)?;
        Ok(Model::new(format!("builtin:{name}"), scene, Vec::new()))
    }

    /// The page's description: name, size, the framed default camera.
    pub fn describe(&self) -> serde_json::Value {
        let aspect = 16.0 / 9.0;
        let bounds = self.scene.framing_bounds();
        let camera = CameraSpec::default().resolve(&self.scene, aspect).ok();
        let target = (!bounds.is_empty()).then(|| bounds.bounding_sphere().0);
        json!({
            "name": self.name,
            "triangles": self.scene.triangle_count(),
            "lights": self.scene.lights.len(),
            "warnings": self.warnings,
            "camera": {
                "eye": camera.map(|c| c.view.eye.to_array()),
                "target": target.map(|t| t.to_array()),
                "up": [0.0, 1.0, 0.0],
                "fov": 40.0,
            },
        })
    }

    /// Renders `request`; a panic inside leaves the cache reset.
    pub fn render(&self, request: &Request, models: Option<&ModelDir>) -> Result<Rendered> {
        let (options, texture_key) = request.options(models)?;
        let mut state = match self.state.lock() {
            Ok(s) => s,
            Err(poisoned) => {
                // A render panicked holding it: start again from nothing.
                let mut s = poisoned.into_inner();
                *s = Prepared::default();
                s
            }
        };
        if state.key.as_deref() != Some(texture_key.as_str()) || state.scene.is_none() {
            let mut scene = self.scene.clone();
            pinhole::render::prepare_scene(&mut scene, &options)?;
            state.scene = Some(scene);
            state.key = Some(texture_key);
        }
        let Prepared { scene, cache, .. } = &mut *state;
        let scene = scene.as_ref().expect("prepared above");
        let (w, h) = (request.width, request.height);
        let camera = request.camera(scene, &options)?;
        let lit;
        let scene = if scene.lights.is_empty() {
            let mut s = scene.clone();
            pinhole::render::light_if_unlit(&mut s, &camera);
            lit = s;
            &lit
        } else {
            scene
        };
        let frame = cache.render(scene, &camera, w, h, &options, None)?;
        let stats = match &frame.stats {
            FrameStats::Raster(s) => format!("{s:#?}"),
            FrameStats::Trace(s) => format!("{s:#?}"),
        };
        let wireframe = if request.overlay {
            let wf = pinhole::render::wireframe(scene, &camera, w, h, &options)?;
            let mut flat = Vec::with_capacity(wf.segments.len() * 4);
            for s in &wf.segments {
                flat.extend([s.a.x, s.a.y, s.b.x, s.b.y]);
            }
            Some(flat)
        } else {
            None
        };
        let rgb = view_pixels(request.view, &frame.fb, frame.aux.as_ref());
        let (lo, hi) = depth_range(&frame.fb.depth);
        let out = Rendered {
            width: w,
            height: h,
            rgb,
            depth: request.depth_array.then(|| frame.fb.depth.clone()),
            stats,
            wireframe,
            depth_range: (lo, hi),
            triangles: scene.triangle_count(),
        };
        cache.recycle(frame);
        Ok(out)
    }
}

/// What a request shows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum View {
    /// The image.
    #[default]
    Color,
    /// The depth buffer, near white, far black (background black).
    Depth,
    /// The normals, `0.5 + 0.5·n` per channel.
    Normals,
    /// Instance ids, one colour each.
    Instances,
    /// Triangle ids, one colour each.
    Triangles,
}

impl View {
    /// The view called `word`.
    pub fn parse(word: &str) -> Result<View> {
        Ok(match word {
            "color" => View::Color,
            "depth" => View::Depth,
            "normals" => View::Normals,
            "instances" => View::Instances,
            "triangles" => View::Triangles,
            _ => {
                return Err(Error::invalid(format!(
                    "view: unknown view '{word}' (expected color, depth, normals, instances or triangles)"
                )))
            }
        })
    }
}

/// A camera as the page gives it.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
pub struct CameraRequest {
    /// The eye (framed when absent).
    pub eye: Option<[f32; 3]>,
    /// The point looked at (framed when absent).
    pub target: Option<[f32; 3]>,
    /// Up (default +y).
    pub up: Option<[f32; 3]>,
    /// Vertical field of view in degrees (default 40).
    pub fov: Option<f32>,
}

/// One render request.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
pub struct Request {
    /// The camera.
    #[serde(default)]
    pub camera: CameraRequest,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Settings by the table's names, as text (the CLI's words).
    #[serde(default)]
    pub settings: BTreeMap<String, String>,
    /// The stage view.
    #[serde(default)]
    pub view: View,
    /// Also the clipped wireframe's segments.
    #[serde(default)]
    pub overlay: bool,
    /// Also the depth array (for the page's checks).
    #[serde(default)]
    pub depth_array: bool,
}

impl Request {
    /// The settings checked through the table, made safe for a server,
    /// and the key of the texture settings the prepared scene depends on.
    pub fn options(&self, models: Option<&ModelDir>) -> Result<(RenderOptions, String)> {
        let (w, h) = (self.width, self.height);
        if w == 0 || h == 0 || w > MAX_SIDE || h > MAX_SIDE || w as u64 * h as u64 > MAX_PIXELS {
            return Err(Error::invalid(format!(
                "size: {w}x{h} is outside 1..={MAX_SIDE} per side or over {MAX_PIXELS} pixels"
            )));
        }
        let mut options = RenderOptions::default();
        for (name, value) in &self.settings {
            let setting = settings::setting(name).ok_or_else(|| {
                Error::invalid(format!(
                    "unknown setting '{name}' (expected one of {})",
                    settings::names()
                ))
            })?;
            let value = safe_value(setting.name, value, models)?;
            setting.apply(&mut options, &Value::Text(value))?;
        }
        // The server's own bounds: memory and worker threads.
        options.max_memory = Some(
            options
                .max_memory
                .unwrap_or(MAX_MEMORY_MIB)
                .min(MAX_MEMORY_MIB),
        );
        let cores = std::thread::available_parallelism().map_or(2, |n| n.get());
        options.threads = options.threads.map(|t| t.min(cores));
        options.aux = matches!(self.view, View::Normals | View::Instances | View::Triangles);
        options.aux_parts = AuxParts {
            instance_id: self.view == View::Instances,
            triangle_id: self.view == View::Triangles,
            normal: self.view == View::Normals,
            albedo: false,
        };
        options.color = !matches!(
            self.view,
            View::Depth | View::Normals | View::Instances | View::Triangles
        );
        options.measure_rays = true;
        if let Some(s) = &options.scissor {
            s.validate(w, h)?;
        }
        options.shadow_settings(w, h)?;
        let key = ["texture", "texture_filter", "texture_wrap", "normal_maps"]
            .iter()
            .map(|n| self.settings.get(*n).map(String::as_str).unwrap_or(""))
            .collect::<Vec<_>>()
            .join("|");
        Ok((options, key))
    }

    /// The camera, as `pinhole render --eye --target --up --fov` makes it.
    pub fn camera(&self, scene: &Scene, options: &RenderOptions) -> Result<Camera> {
        let c = &self.camera;
        let finite = |v: [f32; 3], what: &str| {
            if v.iter().all(|x| x.is_finite()) {
                Ok(Vec3::from_array(v))
            } else {
                Err(Error::invalid(format!("{what}: expects finite numbers")))
            }
        };
        let spec = CameraSpec {
            eye: c.eye.map(|v| finite(v, "eye")).transpose()?,
            target: c.target.map(|v| finite(v, "target")).transpose()?,
            up: c
                .up
                .map(|v| finite(v, "up"))
                .transpose()?
                .unwrap_or(Vec3::Y),
            fov_degrees: c.fov.unwrap_or(40.0),
            projection: options.projection.unwrap_or_default(),
            ..CameraSpec::default()
        };
        spec.resolve(scene, self.width as f32 / self.height as f32)
    }
}

/// A file-naming setting's value allowed only inside the model folder
/// (a texture or an environment map); other values pass as they are.
fn safe_value(name: &'static str, value: &str, models: Option<&ModelDir>) -> Result<String> {
    let names_file = match name {
        "texture" => !matches!(value, "checker" | "grid"),
        "environment" => !matches!(pinhole::scene::environment::parse_sky(value), Ok(Some(_))),
        _ => false,
    };
    if !names_file {
        return Ok(value.to_string());
    }
    let refused = || {
        Error::setting(
            name,
            format!("'{value}': a file must lie in the model folder (--models)"),
        )
    };
    let dir = models.ok_or_else(refused)?;
    let path = dir.resolve(value).map_err(|_| refused())?;
    Ok(path.to_string_lossy().into_owned())
}

/// The settings table as data: what the page builds its controls from.
pub fn settings_json() -> serde_json::Value {
    let rows: Vec<serde_json::Value> = SETTINGS
        .iter()
        .map(|s| {
            let (kind, min, max) = match s.kind {
                Kind::Choice(_) => ("choice", None, None),
                Kind::Switch => ("switch", None, None),
                Kind::Count { min, max } => ("count", Some(min as f64), Some(max as f64)),
                Kind::Number { min, .. } => ("number", Some(min as f64), None),
                Kind::AutoCount { min, max } => ("auto_count", Some(min as f64), Some(max as f64)),
                Kind::Rect { .. } => ("rect", None, None),
                Kind::Text => ("text", None, None),
            };
            json!({
                "name": s.name,
                "flag": s.flag(),
                "kind": kind,
                "values": s.kind.words(),
                "min": min,
                "max": max.filter(|m| *m < u32::MAX as f64),
                "accepts": s.kind.describe(),
                "default": s.default,
                "help": s.help,
                "used_by": s.used_by.name(),
            })
        })
        .collect();
    json!({ "settings": rows })
}

/// A rendered request.
pub struct Rendered {
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
    /// sRGB 8-bit RGB, row-major.
    pub rgb: Vec<u8>,
    /// The depth array, when asked for.
    pub depth: Option<Vec<f32>>,
    /// The renderer's counts (`--stats`), as text.
    pub stats: String,
    /// The clipped wireframe's segments `[ax, ay, bx, by, …]` (window
    /// pixels), when asked for.
    pub wireframe: Option<Vec<f32>>,
    /// The visible depth range.
    pub depth_range: (f32, f32),
    /// Triangles in the scene.
    pub triangles: usize,
}

impl Rendered {
    /// The frame's description (no pixels).
    pub fn meta(&self) -> serde_json::Value {
        let finite = |x: f32| x.is_finite().then_some(x);
        json!({
            "width": self.width,
            "height": self.height,
            "stats": self.stats,
            "wireframe": self.wireframe,
            "depth_range": [finite(self.depth_range.0), finite(self.depth_range.1)],
            "triangles": self.triangles,
        })
    }

    /// As a PNG (lossless).
    pub fn png(&self) -> Vec<u8> {
        let mut out = Vec::new();
        let encoder = image::codecs::png::PngEncoder::new_with_quality(
            &mut out,
            image::codecs::png::CompressionType::Fast,
            image::codecs::png::FilterType::Sub,
        );
        use image::ImageEncoder;
        encoder
            .write_image(
                &self.rgb,
                self.width,
                self.height,
                image::ExtendedColorType::Rgb8,
            )
            .expect("an in-memory PNG of a valid size");
        out
    }
}

/// The visible (finite) depth range.
fn depth_range(depth: &[f32]) -> (f32, f32) {
    depth
        .iter()
        .filter(|d| d.is_finite())
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &d| {
            (a.min(d), b.max(d))
        })
}

/// The pixels of `view`: the image (sRGB, as `pinhole render` writes it)
/// or a buffer made visible.
fn view_pixels(view: View, fb: &FrameBuffer, aux: Option<&AuxBuffers>) -> Vec<u8> {
    match view {
        View::Color => pinhole::output::to_srgb8(fb),
        View::Depth => {
            // Linear in depth over the visible range: 255 nearest, 32
            // farthest, 0 background; strictly decreasing with depth up to
            // the 8-bit rounding.
            let (lo, hi) = depth_range(&fb.depth);
            let span = (hi - lo).max(f32::MIN_POSITIVE);
            fb.depth
                .iter()
                .flat_map(|&d| {
                    let g = if d.is_finite() {
                        (255.0 - 223.0 * (d - lo) / span).round() as u8
                    } else {
                        0
                    };
                    [g, g, g]
                })
                .collect()
        }
        View::Normals => {
            let Some(aux) = aux else {
                return vec![0; fb.color.len() * 3];
            };
            aux.normal
                .iter()
                .zip(&fb.depth)
                .flat_map(|(n, d)| {
                    if !d.is_finite() {
                        return [0, 0, 0];
                    }
                    let c = (*n * 0.5 + Vec3::splat(0.5)).clamp(Vec3::ZERO, Vec3::ONE) * 255.0;
                    [c.x.round() as u8, c.y.round() as u8, c.z.round() as u8]
                })
                .collect()
        }
        View::Instances | View::Triangles => {
            let Some(aux) = aux else {
                return vec![0; fb.color.len() * 3];
            };
            let ids = if view == View::Instances {
                &aux.instance_id
            } else {
                &aux.triangle_id
            };
            ids.iter().flat_map(|&id| id_color(id)).collect()
        }
    }
}

/// A distinct colour per id (background, a negative id, black).
pub fn id_color(id: i32) -> [u8; 3] {
    if id < 0 {
        return [0, 0, 0];
    }
    // A 32-bit mix (splitmix-style), never black.
    let mut x = (id as u32).wrapping_add(0x9E37_79B9);
    x = (x ^ (x >> 16)).wrapping_mul(0x85EB_CA6B);
    x = (x ^ (x >> 13)).wrapping_mul(0xC2B2_AE35);
    x ^= x >> 16;
    [
        (x as u8) | 0x20,
        ((x >> 8) as u8) | 0x20,
        ((x >> 16) as u8) | 0x20,
    ]
}
