//! The settings table: every render setting declared once, with its name,
//! the values it accepts, its default, a one-line help and the renderer
//! that reads it.
//!
//! Every front end parses through it: the CLI's flags (`--NAME` with `-`
//! for `_`), a scene file's `[render]` keys and Python's keyword arguments
//! all call [`Setting::apply`] on a [`RenderOptions`], and every "expected
//! …" of an error comes from [`Kind::describe`]. The README's flag table
//! and `docs/SCENE-FORMAT.md`'s `[render]` section are checked against it
//! by a test. A new setting is one entry here and one field in
//! [`RenderOptions`] with its default (a test holds the two defaults equal).

use crate::camera::{ProjectionKind, Viewport};
use crate::error::{parse_named, Error, Named, Result};
use crate::frame::Scissor;
use crate::raster::shadow::{MapSize, MAX_MAP_SIZE, MIN_MAP_SIZE};
use crate::raster::{CullMode, LineAlgorithm, ShadowFilter, TriangleAlgorithm, Visibility};
use crate::scene::texture::Filter;
use crate::scene::texture::Wrap;
use crate::shade::ShadingMode;
use crate::trace::accel::instance::Levels;
use crate::trace::accel::AccelKind;

use super::options::{RenderOptions, Renderer};
use crate::scene::file::{RawValue, RenderTable};

/// The most worker threads accepted: far more than any machine's cores,
/// few enough that starting them is cheap.
pub const MAX_THREADS: usize = 1024;

/// Which renderer reads a setting.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UsedBy {
    /// Both renderers.
    Both,
    /// The rasterizer only.
    Raster,
    /// The ray tracer only.
    Trace,
}

impl UsedBy {
    /// Whether `renderer` reads the setting.
    pub fn includes(self, renderer: Renderer) -> bool {
        matches!(
            (self, renderer),
            (UsedBy::Both, _)
                | (UsedBy::Raster, Renderer::Raster)
                | (UsedBy::Trace, Renderer::Trace)
        )
    }

    /// "both", "raster" or "trace".
    pub fn name(self) -> &'static str {
        match self {
            UsedBy::Both => "both",
            UsedBy::Raster => "raster",
            UsedBy::Trace => "trace",
        }
    }
}

/// The values a setting accepts.
#[derive(Clone, Copy, Debug)]
pub enum Kind {
    /// One word of a closed list: what a value is called ("shading
    /// mode") and the words.
    Choice(fn() -> (&'static str, Vec<&'static str>)),
    /// On or off (`on`/`off`, or a boolean where the front end has them).
    Switch,
    /// A whole number in `min..=max`.
    Count {
        /// The least value.
        min: u32,
        /// The greatest value.
        max: u32,
    },
    /// A finite number, at least `min` (`strict`: greater than `min`).
    Number {
        /// The bound.
        min: f32,
        /// Whether `min` itself is refused.
        strict: bool,
    },
    /// `auto` or a whole number in `min..=max`.
    AutoCount {
        /// The least number.
        min: u32,
        /// The greatest number.
        max: u32,
    },
    /// A rectangle `x,y,w,h` (`whole`: in whole pixels).
    Rect {
        /// Whole pixels only.
        whole: bool,
    },
    /// Free text (a file name or a word).
    Text,
}

impl Kind {
    /// The accepted values in words, as help texts and errors give them.
    pub fn describe(&self) -> String {
        match self {
            Kind::Choice(words) => or_list(&words().1),
            Kind::Switch => "on or off".into(),
            Kind::Count { min, max } if *max == u32::MAX => format!("a whole number ≥ {min}"),
            Kind::Count { min, max } => format!("a whole number in {min}..={max}"),
            Kind::Number { min, strict: true } => format!("a number > {min}"),
            Kind::Number { min, strict: false } => format!("a number ≥ {min}"),
            Kind::AutoCount { min, max } => format!("auto or a whole number in {min}..={max}"),
            Kind::Rect { whole: true } => "x,y,w,h in whole pixels".into(),
            Kind::Rect { whole: false } => "x,y,w,h in pixels".into(),
            Kind::Text => "text".into(),
        }
    }

    /// The words of a choice (empty for other kinds).
    pub fn words(&self) -> Vec<&'static str> {
        match self {
            Kind::Choice(words) => words().1,
            Kind::Switch => vec!["on", "off"],
            _ => Vec::new(),
        }
    }
}

/// "a, b or c".
fn or_list(words: &[&str]) -> String {
    match words.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} or {last}", rest.join(", ")),
        Some((only, _)) => (*only).to_string(),
        None => String::new(),
    }
}

/// A setting's value as a front end has it: the CLI and `[render]` words
/// as text, scene files and Python booleans and numbers as themselves.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// Text: a word, a number, `x,y,w,h`.
    Text(String),
    /// A boolean.
    Bool(bool),
    /// A whole number.
    Int(i64),
    /// A number.
    Real(f64),
    /// A list of numbers (a rectangle).
    List(Vec<f64>),
}

impl Value {
    /// The value as a user wrote it, for messages.
    fn shown(&self) -> String {
        match self {
            Value::Text(s) => format!("'{s}'"),
            Value::Bool(b) => b.to_string(),
            Value::Int(i) => i.to_string(),
            Value::Real(x) => x.to_string(),
            Value::List(v) => format!("{v:?}"),
        }
    }
}

/// One entry of the table.
#[derive(Debug)]
pub struct Setting {
    /// The name: the scene file's key and Python's keyword; the CLI's flag
    /// is `--` and the name with `-` for `_`.
    pub name: &'static str,
    /// The values it accepts.
    pub kind: Kind,
    /// The default, as text in the table's words ("none": unset).
    pub default: &'static str,
    /// One line of help.
    pub help: &'static str,
    /// Which renderer reads it.
    pub used_by: UsedBy,
    set: fn(&mut RenderOptions, Parsed),
    show: fn(&RenderOptions) -> String,
}

/// A value checked against its setting's kind.
#[derive(Debug)]
enum Parsed {
    Word(&'static str),
    Switch(bool),
    Count(u32),
    Number(f32),
    MapSize(MapSize),
    Rect([f64; 4]),
    Text(String),
}

impl Setting {
    /// The CLI's flag: `--shadow-map-size` for `shadow_map_size`.
    pub fn flag(&self) -> String {
        format!("--{}", self.name.replace('_', "-"))
    }

    /// Sets this setting of `options` to `value`; errors name the setting
    /// and say what it accepts.
    pub fn apply(&self, options: &mut RenderOptions, value: &Value) -> Result<()> {
        let parsed = self.parse(value)?;
        // Set on a copy and keep it only when the options still hold their
        // invariants: a refused value changes nothing.
        let mut next = options.clone();
        (self.set)(&mut next, parsed);
        next.check()
            .map_err(|e| Error::setting(self.name, e.to_string()))?;
        *options = next;
        Ok(())
    }

    /// Checks `text` (as the CLI gives it) without keeping it: the message
    /// of the error, for a front end that reports parse errors itself.
    pub fn check_text(&self, text: &str) -> std::result::Result<(), String> {
        self.parse(&Value::Text(text.to_string()))
            .map(|_| ())
            .map_err(|e| match e {
                Error::Setting { message, .. } => message,
                other => other.to_string(),
            })
    }

    fn parse(&self, value: &Value) -> Result<Parsed> {
        let bad = |what: String| Error::setting(self.name, what);
        let expected = || {
            bad(format!(
                "expects {}, got {}",
                self.kind.describe(),
                value.shown()
            ))
        };
        match (&self.kind, value) {
            (Kind::Choice(words), Value::Text(s)) => {
                let (what, words) = words();
                words
                    .into_iter()
                    .find(|w| w == s)
                    .map(Parsed::Word)
                    .ok_or_else(|| {
                        bad(format!(
                            "unknown {what} '{s}' (expected {})",
                            self.kind.describe()
                        ))
                    })
            }
            (Kind::Switch, Value::Bool(b)) => Ok(Parsed::Switch(*b)),
            (Kind::Switch, Value::Text(s)) => match s.as_str() {
                "on" | "true" => Ok(Parsed::Switch(true)),
                "off" | "false" => Ok(Parsed::Switch(false)),
                _ => Err(expected()),
            },
            (Kind::Count { min, max }, v) => {
                let n = whole(v).ok_or_else(expected)?;
                if n < *min as i64 || n > *max as i64 {
                    return Err(bad(if *max == u32::MAX {
                        format!("must be at least {min}, got {n}")
                    } else {
                        format!("must lie in {min}..={max}, got {n}")
                    }));
                }
                Ok(Parsed::Count(n as u32))
            }
            (Kind::Number { min, strict }, v) => {
                let x = number(v).ok_or_else(expected)?;
                let ok = x.is_finite()
                    && if *strict {
                        x > *min as f64
                    } else {
                        x >= *min as f64
                    };
                if !ok {
                    return Err(bad(format!(
                        "must be {}, got {x}",
                        if *strict {
                            format!("greater than {min}")
                        } else {
                            format!("at least {min}")
                        }
                    )));
                }
                Ok(Parsed::Number(x as f32))
            }
            (Kind::AutoCount { min, max }, v) => {
                if *v == Value::Text("auto".into()) {
                    return Ok(Parsed::MapSize(MapSize::Auto));
                }
                let n = whole(v).ok_or_else(expected)?;
                if n < *min as i64 || n > *max as i64 {
                    return Err(bad(format!(
                        "must be auto or lie in {min}..={max}, got {n}"
                    )));
                }
                Ok(Parsed::MapSize(MapSize::Texels(n as u32)))
            }
            (Kind::Rect { whole: w }, v) => {
                let r = rect(v).ok_or_else(expected)?;
                if *w
                    && r.iter()
                        .any(|c| c.fract() != 0.0 || *c < 0.0 || *c > u32::MAX as f64)
                {
                    return Err(expected());
                }
                if !r.iter().all(|c| c.is_finite()) {
                    return Err(expected());
                }
                Ok(Parsed::Rect(r))
            }
            (Kind::Text, Value::Text(s)) => Ok(Parsed::Text(s.clone())),
            _ => Err(expected()),
        }
    }
}

/// A whole number from text or a number (not from a boolean).
fn whole(v: &Value) -> Option<i64> {
    match v {
        Value::Int(i) => Some(*i),
        Value::Text(s) => s.trim().parse().ok(),
        _ => None,
    }
}

/// A number from text or a number (not from a boolean).
fn number(v: &Value) -> Option<f64> {
    match v {
        Value::Int(i) => Some(*i as f64),
        Value::Real(x) => Some(*x),
        Value::Text(s) => s.trim().parse().ok(),
        _ => None,
    }
}

/// Four numbers from `x,y,w,h` or a list.
fn rect(v: &Value) -> Option<[f64; 4]> {
    let list: Vec<f64> = match v {
        Value::List(l) => l.clone(),
        Value::Text(s) => s
            .split(',')
            .map(|c| c.trim().parse::<f64>())
            .collect::<std::result::Result<_, _>>()
            .ok()?,
        _ => return None,
    };
    list.try_into().ok()
}

/// What a value of a [`Named`] enum is called and its words, for
/// [`Kind::Choice`].
fn words<T: Named>() -> (&'static str, Vec<&'static str>) {
    (T::WHAT, T::all().iter().map(|v| v.word()).collect())
}

/// A switch in the table's words.
fn on_off(b: bool) -> String {
    if b { "on" } else { "off" }.to_string()
}

/// An optional value in the table's words, "none" when unset.
fn opt(v: Option<String>) -> String {
    v.unwrap_or_else(|| "none".into())
}

/// The value of `T` a checked word names.
fn named<T: Named>(p: Parsed) -> T {
    match p {
        Parsed::Word(w) => parse_named(w).expect("the word was checked against T's words"),
        _ => unreachable!("a choice parses to a word"),
    }
}

fn switch(p: Parsed) -> bool {
    matches!(p, Parsed::Switch(true))
}

fn count(p: Parsed) -> u32 {
    match p {
        Parsed::Count(n) => n,
        _ => unreachable!("a count parses to a count"),
    }
}

fn real(p: Parsed) -> f32 {
    match p {
        Parsed::Number(x) => x,
        _ => unreachable!("a number parses to a number"),
    }
}

fn four(p: Parsed) -> [f64; 4] {
    match p {
        Parsed::Rect(r) => r,
        _ => unreachable!("a rectangle parses to four numbers"),
    }
}

fn text(p: Parsed) -> String {
    match p {
        Parsed::Text(s) => s,
        _ => unreachable!("text parses to text"),
    }
}

/// Every render setting.
pub static SETTINGS: &[Setting] = &[
    Setting {
        name: "renderer",
        kind: Kind::Choice(words::<Renderer>),
        default: "raster",
        help: "The renderer: raster (the pipeline) or trace (the Whitted ray tracer).",
        used_by: UsedBy::Both,
        set: |o, p| o.renderer = named(p),
        show: |o| o.renderer.to_string(),
    },
    Setting {
        name: "shading",
        kind: Kind::Choice(words::<ShadingMode>),
        default: "phong",
        help: "The shading mode.",
        used_by: UsedBy::Both,
        set: |o, p| o.shading = named(p),
        show: |o| o.shading.to_string(),
    },
    Setting {
        name: "projection",
        kind: Kind::Choice(words::<ProjectionKind>),
        default: "none",
        help: "The projection (unset: the camera's own; perspective when framed automatically).",
        used_by: UsedBy::Both,
        set: |o, p| o.projection = Some(named(p)),
        show: |o| opt(o.projection.map(|p| p.to_string())),
    },
    Setting {
        name: "cull",
        kind: Kind::Choice(words::<CullMode>),
        default: "back",
        help: "Back-face culling: which faces are removed.",
        used_by: UsedBy::Raster,
        set: |o, p| o.cull = named(p),
        show: |o| o.cull.to_string(),
    },
    Setting {
        name: "wireframe",
        kind: Kind::Switch,
        default: "off",
        help: "Draw triangle edges only.",
        used_by: UsedBy::Raster,
        set: |o, p| o.wireframe = switch(p),
        show: |o| on_off(o.wireframe),
    },
    Setting {
        name: "line_algorithm",
        kind: Kind::Choice(words::<LineAlgorithm>),
        default: "midpoint",
        help: "The line scan converter (the wireframe; the scene's lines in both renderers).",
        used_by: UsedBy::Both,
        set: |o, p| o.line_algorithm = named(p),
        show: |o| o.line_algorithm.to_string(),
    },
    Setting {
        name: "triangle_algorithm",
        kind: Kind::Choice(words::<TriangleAlgorithm>),
        default: "halfspace",
        help: "The triangle scan converter.",
        used_by: UsedBy::Raster,
        set: |o, p| o.triangle_algorithm = named(p),
        show: |o| o.triangle_algorithm.to_string(),
    },
    Setting {
        name: "visibility",
        kind: Kind::Choice(words::<Visibility>),
        default: "zbuffer",
        help: "The visible-surface algorithm (newell: list priority with splitting).",
        used_by: UsedBy::Raster,
        set: |o, p| o.visibility = named(p),
        show: |o| o.visibility.to_string(),
    },
    Setting {
        name: "viewport",
        kind: Kind::Rect { whole: false },
        default: "none",
        help: "The viewport x,y,w,h from the top-left (glViewport's); the whole image if unset.",
        used_by: UsedBy::Raster,
        set: |o, p| {
            let [x, y, w, h] = four(p).map(|c| c as f32);
            o.viewport = Some(Viewport {
                x,
                y,
                width: w,
                height: h,
            });
        },
        show: |o| opt(o.viewport.map(|v| format!("{},{},{},{}", v.x, v.y, v.width, v.height))),
    },
    Setting {
        name: "scissor",
        kind: Kind::Rect { whole: true },
        default: "none",
        help: "Render only the pixel rectangle x,y,w,h (top-left origin); the rest keeps the background.",
        used_by: UsedBy::Both,
        set: |o, p| {
            let [x, y, width, height] = four(p).map(|c| c as u32);
            o.scissor = Some(Scissor {
                x,
                y,
                width,
                height,
            });
        },
        show: |o| opt(o.scissor.map(|s| s.to_string())),
    },
    Setting {
        name: "cull_frustum",
        kind: Kind::Switch,
        default: "on",
        help: "Hierarchical view-frustum culling of the scene graph.",
        used_by: UsedBy::Raster,
        set: |o, p| o.cull_frustum = switch(p),
        show: |o| on_off(o.cull_frustum),
    },
    Setting {
        name: "shadows",
        kind: Kind::Switch,
        default: "on",
        help: "Shadows: shadow maps in the rasterizer, shadow rays in the ray tracer.",
        used_by: UsedBy::Both,
        set: |o, p| o.shadows = switch(p),
        show: |o| on_off(o.shadows),
    },
    Setting {
        name: "shadow_filter",
        kind: Kind::Choice(words::<ShadowFilter>),
        default: "pcf",
        help: "The shadow maps' filter: none, or pcf (3×3 percentage-closer).",
        used_by: UsedBy::Raster,
        set: |o, p| o.shadow_filter = named(p),
        show: |o| o.shadow_filter.to_string(),
    },
    Setting {
        name: "shadow_map_size",
        kind: Kind::AutoCount {
            min: MIN_MAP_SIZE,
            max: MAX_MAP_SIZE,
        },
        default: "auto",
        help: "Shadow map texels per side (each cube face too); auto: the frame's longer side.",
        used_by: UsedBy::Raster,
        set: |o, p| match p {
            Parsed::MapSize(m) => o.shadow_map_size = m,
            _ => unreachable!("a map size parses to a map size"),
        },
        show: |o| o.shadow_map_size.to_string(),
    },
    Setting {
        name: "accel",
        kind: Kind::Choice(words::<AccelKind>),
        default: "bvh",
        help: "The acceleration structure.",
        used_by: UsedBy::Trace,
        set: |o, p| o.accel = named(p),
        show: |o| o.accel.to_string(),
    },
    Setting {
        name: "levels",
        kind: Kind::Choice(words::<Levels>),
        default: "auto",
        help: "One structure over all triangles, or per-mesh structures under an instance BVH (auto: two when a mesh is instanced).",
        used_by: UsedBy::Trace,
        set: |o, p| o.levels = named(p),
        show: |o| o.levels.to_string(),
    },
    Setting {
        name: "max_depth",
        kind: Kind::Count {
            min: 1,
            max: u32::MAX,
        },
        default: "5",
        help: "Recursion depth (1 is ray casting).",
        used_by: UsedBy::Trace,
        set: |o, p| o.max_depth = count(p),
        show: |o| o.max_depth.to_string(),
    },
    Setting {
        name: "samples",
        kind: Kind::Count {
            min: 1,
            max: u32::MAX,
        },
        default: "1",
        help: "Samples per pixel (stratified, deterministic).",
        used_by: UsedBy::Trace,
        set: |o, p| o.samples = count(p),
        show: |o| o.samples.to_string(),
    },
    Setting {
        name: "msaa",
        kind: Kind::Count { min: 1, max: 8 },
        default: "1",
        help: "Multisample anti-aliasing: 1, 2, 4 or 8 samples per pixel (standard positions; shaded once per pixel per triangle; lines stay aliased).",
        used_by: UsedBy::Raster,
        set: |o, p| o.msaa = count(p),
        show: |o| o.msaa.to_string(),
    },
    Setting {
        name: "area_light_samples",
        kind: Kind::Count { min: 1, max: 1024 },
        default: "4",
        help: "Emissive surfaces as lights: shadow rays per lit point (ray tracer), spot lights with shadow maps per scene (rasterizer).",
        used_by: UsedBy::Both,
        set: |o, p| o.area_light_samples = count(p),
        show: |o| o.area_light_samples.to_string(),
    },
    Setting {
        name: "aperture",
        kind: Kind::Number {
            min: 0.0,
            strict: false,
        },
        default: "0",
        help: "Lens radius of a thin-lens camera (0: a pinhole).",
        used_by: UsedBy::Trace,
        set: |o, p| o.aperture = real(p),
        show: |o| o.aperture.to_string(),
    },
    Setting {
        name: "focus_distance",
        kind: Kind::Number {
            min: 0.0,
            strict: true,
        },
        default: "none",
        help: "Distance of the sharp plane (unset: the surface at the image centre).",
        used_by: UsedBy::Trace,
        set: |o, p| o.focus_distance = Some(real(p)),
        show: |o| opt(o.focus_distance.map(|f| f.to_string())),
    },
    Setting {
        name: "texture",
        kind: Kind::Text,
        default: "none",
        help: "A diffuse map on every material: checker, grid, or a PNG/JPEG file.",
        used_by: UsedBy::Both,
        set: |o, p| o.texture = Some(text(p)),
        show: |o| opt(o.texture.clone()),
    },
    Setting {
        name: "texture_filter",
        kind: Kind::Choice(words::<Filter>),
        default: "none",
        help: "How every texture is filtered (unset: trilinear, bilinear when magnified).",
        used_by: UsedBy::Both,
        set: |o, p| o.texture_filter = Some(named(p)),
        show: |o| opt(o.texture_filter.map(|f| f.to_string())),
    },
    Setting {
        name: "texture_wrap",
        kind: Kind::Choice(words::<Wrap>),
        default: "none",
        help: "How every texture wraps outside [0, 1] (unset: each texture's own, repeat).",
        used_by: UsedBy::Both,
        set: |o, p| o.texture_wrap = Some(named(p)),
        show: |o| opt(o.texture_wrap.map(|w| w.to_string())),
    },
    Setting {
        name: "environment",
        kind: Kind::Text,
        default: "none",
        help: "Light from far away, seen behind the scene and in mirrors and glass: an equirectangular .hdr, .exr or .png map (y up, its centre +z), a colour #rrggbb or r,g,b (linear), or gradient:#zenith,#nadir (unset: the background colour).",
        used_by: UsedBy::Both,
        set: |o, p| o.environment = Some(text(p)),
        show: |o| opt(o.environment.clone()),
    },
    Setting {
        name: "environment_light",
        kind: Kind::Number {
            min: 0.0,
            strict: false,
        },
        default: "1",
        help: "The environment's diffuse light on surfaces (its irradiance × k_d / π, unshadowed), this many times; 0: seen and reflected only.",
        used_by: UsedBy::Both,
        set: |o, p| o.environment_light = real(p),
        show: |o| o.environment_light.to_string(),
    },
    Setting {
        name: "normal_maps",
        kind: Kind::Switch,
        default: "on",
        help: "Normal maps (glTF normalTexture); off shades with the interpolated normals.",
        used_by: UsedBy::Both,
        set: |o, p| o.normal_maps = switch(p),
        show: |o| on_off(o.normal_maps),
    },
    Setting {
        name: "threads",
        kind: Kind::Count {
            min: 1,
            max: MAX_THREADS as u32,
        },
        default: "none",
        help: "Worker threads (unset: one per core).",
        used_by: UsedBy::Both,
        set: |o, p| o.threads = Some(count(p) as usize),
        show: |o| opt(o.threads.map(|t| t.to_string())),
    },
    Setting {
        name: "max_memory",
        kind: Kind::Count {
            min: 1,
            max: u32::MAX,
        },
        default: "none",
        help: "The memory a render may hold, in MiB (frame, scene, shadow maps; unset: no bound).",
        used_by: UsedBy::Both,
        set: |o, p| o.max_memory = Some(count(p)),
        show: |o| opt(o.max_memory.map(|m| m.to_string())),
    },
];

/// The setting called `name`.
pub fn setting(name: &str) -> Option<&'static Setting> {
    SETTINGS.iter().find(|s| s.name == name)
}

/// The names of every setting, comma-separated (for "unknown setting"
/// errors).
pub fn names() -> String {
    SETTINGS
        .iter()
        .map(|s| s.name)
        .collect::<Vec<_>>()
        .join(", ")
}

/// A scene file's `[render]` entries checked against the table: each
/// entry's setting and value, in the file's key order. An unknown key, a
/// value its setting refuses or a size beyond the frame's limits is a parse
/// error at its line and column.
pub fn file_settings(table: &RenderTable) -> Result<Vec<(&'static Setting, Value)>> {
    let path = table.file.clone();
    let at = |(line, column): (usize, usize), message: String| Error::ParseAt {
        file: path.clone(),
        line,
        column,
        message,
    };
    if let Some((w, h)) = table.size {
        crate::frame::check_size(w, h).map_err(|e| at(table.size_at, e.to_string()))?;
    }
    let mut out = Vec::new();
    for e in &table.entries {
        let s = setting(&e.key).ok_or_else(|| {
            let known: Vec<String> = SETTINGS
                .iter()
                .map(|s| format!("`{}`", s.name))
                .chain(["`size`".to_string()])
                .collect();
            at(
                e.key_at,
                format!(
                    "unknown field `{}`, expected one of {}",
                    e.key,
                    known.join(", ")
                ),
            )
        })?;
        let value = match &e.value {
            RawValue::Text(t) => Value::Text(t.clone()),
            RawValue::Bool(b) => Value::Bool(*b),
            RawValue::Int(i) => Value::Int(*i),
            RawValue::Real(x) => Value::Real(*x),
            RawValue::List(l) => Value::List(l.clone()),
            RawValue::Other(kind) => {
                return Err(at(
                    e.value_at,
                    format!("{}: expects {}, got a {kind}", s.name, s.kind.describe()),
                ))
            }
        };
        s.apply(&mut RenderOptions::default(), &value)
            .map_err(|err| at(e.value_at, err.to_string()))?;
        out.push((s, value));
    }
    Ok(out)
}

impl RenderOptions {
    /// Sets the setting `name` to `value` (the settings table's words);
    /// errors for an unknown name, listing the known ones, or a value the
    /// setting does not accept.
    pub fn set(&mut self, name: &str, value: &Value) -> Result<()> {
        let s = setting(name).ok_or_else(|| {
            Error::invalid(format!("unknown setting '{name}' (known: {})", names()))
        })?;
        s.apply(self, value)
    }

    /// The value of setting `name` in the table's words ("none" when unset).
    pub fn get(&self, name: &str) -> Option<String> {
        setting(name).map(|s| (s.show)(self))
    }
}

/// How [`markdown_table`] names a setting.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Naming {
    /// As a scene file's `[render]` key (and Python keyword): `max_depth`.
    Key,
    /// As the CLI's flag: `--max-depth`.
    Flag,
}

/// The settings table as a Markdown table (the README's and
/// `docs/SCENE-FORMAT.md`'s, which a test keeps equal to it): name,
/// accepted values, default, the renderer that reads it, help. Named as
/// keys, it ends with `size`, the one `[render]` key that is not a render
/// setting (the CLI's `--size`, Python's `width` and `height`).
pub fn markdown_table(naming: Naming) -> String {
    let mut out = String::from(match naming {
        Naming::Key => "| key | accepts | default | used by | meaning |\n",
        Naming::Flag => "| flag | accepts | default | used by | meaning |\n",
    });
    out.push_str("| --- | --- | --- | --- | --- |\n");
    for s in SETTINGS {
        let name = match naming {
            Naming::Key => s.name.to_string(),
            Naming::Flag => s.flag(),
        };
        let accepts = match &s.kind {
            Kind::Choice(_) | Kind::Switch => s
                .kind
                .words()
                .iter()
                .map(|w| format!("`{w}`"))
                .collect::<Vec<_>>()
                .join(", "),
            other => other.describe(),
        };
        let default = match s.default {
            "none" => "unset".to_string(),
            d => format!("`{d}`"),
        };
        out.push_str(&format!(
            "| `{name}` | {accepts} | {default} | {} | {} |\n",
            s.used_by.name(),
            s.help.replace('|', "\\|")
        ));
    }
    if naming == Naming::Key {
        out.push_str(
            "| `size` | `\"WIDTHxHEIGHT\"` or `[width, height]`, each side 1 to 16384 | `\"1280x720\"` | both | The image size in pixels (not a render setting: the CLI's `--size`). |\n",
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_default_is_what_the_default_options_hold() {
        let o = RenderOptions::default();
        for s in SETTINGS {
            assert_eq!(o.get(s.name).as_deref(), Some(s.default), "{}", s.name);
        }
    }

    #[test]
    fn every_default_that_is_a_value_parses_and_changes_nothing() {
        for s in SETTINGS.iter().filter(|s| s.default != "none") {
            let mut o = RenderOptions::default();
            s.apply(&mut o, &Value::Text(s.default.into())).unwrap();
            assert_eq!(o, RenderOptions::default(), "{}", s.name);
        }
    }

    #[test]
    fn every_choice_word_round_trips_through_get() {
        for s in SETTINGS {
            for w in s.kind.words() {
                let mut o = RenderOptions::default();
                s.apply(&mut o, &Value::Text(w.into())).unwrap();
                assert_eq!(o.get(s.name).as_deref(), Some(w), "{}", s.name);
            }
        }
    }

    #[test]
    fn bad_values_name_the_setting_and_what_it_accepts() {
        let mut o = RenderOptions::default();
        let e = o.set("shading", &Value::Text("glossy".into())).unwrap_err();
        assert_eq!(
            e.to_string(),
            "shading: unknown shading mode 'glossy' (expected flat, gouraud, phong, unlit, normals or depth)"
        );
        let e = o.set("max_depth", &Value::Int(0)).unwrap_err();
        assert_eq!(e.to_string(), "max_depth: must be at least 1, got 0");
        let e = o.set("threads", &Value::Int(5000)).unwrap_err();
        assert_eq!(e.to_string(), "threads: must lie in 1..=1024, got 5000");
        let e = o.set("shadows", &Value::Int(1)).unwrap_err();
        assert_eq!(e.to_string(), "shadows: expects on or off, got 1");
        let e = o.set("colour", &Value::Bool(true)).unwrap_err();
        assert!(e
            .to_string()
            .starts_with("unknown setting 'colour' (known: renderer, shading"));
        assert_eq!(
            o,
            RenderOptions::default(),
            "nothing changed by a refused value"
        );
    }

    #[test]
    fn rectangles_parse_from_text_and_lists() {
        let mut o = RenderOptions::default();
        o.set("scissor", &Value::Text("1,2,3,4".into())).unwrap();
        assert_eq!(o.get("scissor").as_deref(), Some("1,2,3,4"));
        o.set("viewport", &Value::List(vec![0.5, 0.0, 10.0, 20.0]))
            .unwrap();
        assert_eq!(o.get("viewport").as_deref(), Some("0.5,0,10,20"));
        assert!(o
            .set("scissor", &Value::List(vec![0.5, 0.0, 1.0, 1.0]))
            .is_err());
        assert!(o
            .set("viewport", &Value::List(vec![0.0, 0.0, -1.0, 1.0]))
            .is_err());
    }
}
