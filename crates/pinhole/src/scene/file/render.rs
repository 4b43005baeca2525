//! The scene file's `[render]` table: its schema ([`RawRender`], with the
//! values only it takes, [`Size`] and [`OnOff`]), the settings it gives
//! ([`Settings`], [`RendererKind`], [`VISIBILITY_NAMES`]) and their checks
//! ([`settings`]). The only part of `scene::file` that names renderer
//! settings types.
//!
//! Produced from the parsed file by the builder; consumed by the front
//! ends, which take the settings as defaults their own options override.

use std::fmt;

use serde::de::{self, Deserializer, Visitor};
use serde::Deserialize;
use toml::Spanned;

use super::values::{in_range, Num};
use super::Ctx;
use crate::error::Result;
use crate::raster::{CullMode, LineAlgorithm, TriangleAlgorithm};
use crate::shade::ShadingMode;
use crate::trace::accel::AccelKind;

/// The values `[render] visibility` accepts (the rasterizer's hidden-surface
/// methods; see `docs/SCENE-FORMAT.md`).
pub const VISIBILITY_NAMES: [&str; 4] = ["zbuffer", "painter", "newell", "bsp"];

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

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawRender {
    pub(super) renderer: Option<RendererKind>,
    pub(super) accel: Option<Spanned<String>>,
    pub(super) shading: Option<Spanned<String>>,
    pub(super) cull: Option<Spanned<String>>,
    pub(super) wireframe: Option<bool>,
    pub(super) triangle_algorithm: Option<Spanned<String>>,
    pub(super) line_algorithm: Option<Spanned<String>>,
    pub(super) size: Option<Spanned<Size>>,
    pub(super) samples: Option<Spanned<u32>>,
    pub(super) max_depth: Option<Spanned<u32>>,
    pub(super) aperture: Option<Spanned<Num>>,
    pub(super) focus_distance: Option<Spanned<Num>>,
    pub(super) shadows: Option<OnOff>,
    pub(super) visibility: Option<Spanned<String>>,
}

/// An image size: `"WIDTHxHEIGHT"` or `[width, height]`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Size(pub(super) u32, pub(super) u32);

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
pub(super) struct OnOff(pub(super) bool);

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

pub(super) fn settings(ctx: &Ctx, r: &RawRender) -> Result<Settings> {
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
