//! The ray tracer's settings and counters: [`TraceSettings`] (what the
//! CLI, the scene file's `[render]` table and Python fill in, validated
//! here), the acceleration structure's build [`AccelReport`] and the
//! [`TraceStats`] a render returns.
//!
//! Read by `trace::scene` (the report), `trace::whitted` and
//! `trace::frame` (the settings), and the render facade.

use std::time::Duration;

use crate::error::{Error, Result};
use crate::shade::ShadingMode;
use crate::trace::accel::AccelKind;

/// How to ray trace.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TraceSettings {
    /// Shading mode, as the rasterizer's.
    pub shading: ShadingMode,
    /// Recursion limit: 1 is ray casting; reflection and refraction rays
    /// need at least 2. At least 1.
    pub max_depth: u32,
    /// Samples per pixel (stratified, deterministic). At least 1; with 1,
    /// the ray goes through the pixel centre.
    pub samples: u32,
    /// Shadow rays to the area lights (emissive surfaces) per lit point,
    /// stratified by area. At least 1.
    pub area_light_samples: u32,
    /// Lens radius of a thin-lens camera (0: a pinhole). Not negative.
    pub aperture: f32,
    /// Distance of the sharp plane along the view axis; defaults to the
    /// distance to the camera's target plane when `None`.
    pub focus_distance: Option<f32>,
    /// The acceleration structure.
    pub accel: AccelKind,
    /// Cast shadow rays (the notes' `S_i`); without them every light is
    /// seen from everywhere, as in the rasterizer without shadow maps.
    pub shadows: bool,
    /// The scissor rectangle: rays are cast only for pixels inside it (the
    /// rest keep the background); the whole image when `None`. A rectangle
    /// reaching outside the image is cut to it (`Scissor::validate` checks).
    pub scissor: Option<crate::frame::Scissor>,
}

impl Default for TraceSettings {
    fn default() -> Self {
        TraceSettings {
            shading: ShadingMode::Phong,
            max_depth: 5,
            samples: 1,
            area_light_samples: 4,
            aperture: 0.0,
            focus_distance: None,
            accel: AccelKind::Bvh,
            shadows: true,
            scissor: None,
        }
    }
}

impl TraceSettings {
    /// Rejects impossible settings with a message naming the setting.
    pub fn validate(&self) -> Result<()> {
        if self.max_depth == 0 {
            return Err(Error::setting(
                "max_depth",
                "must be at least 1 (1 is ray casting)",
            ));
        }
        if self.samples == 0 {
            return Err(Error::setting("samples", "must be at least 1"));
        }
        if self.area_light_samples == 0 {
            return Err(Error::setting("area_light_samples", "must be at least 1"));
        }
        if !(self.aperture >= 0.0 && self.aperture.is_finite()) {
            return Err(Error::setting(
                "aperture",
                format!("{} must be zero or positive", self.aperture),
            ));
        }
        if let Some(f) = self.focus_distance {
            if !(f > 0.0 && f.is_finite()) {
                return Err(Error::setting(
                    "focus_distance",
                    format!("{f} must be positive"),
                ));
            }
        }
        Ok(())
    }
}

/// Build statistics of the acceleration structure.
#[derive(Clone, Debug, Default)]
pub struct AccelReport {
    /// Which structure.
    pub kind: AccelKind,
    /// Time spent building it for this frame: zero when a structure kept
    /// from an earlier render was reused (`reused`).
    pub build: Duration,
    /// True when the structure was kept from an earlier render of the
    /// same geometry (`render::SceneCache`), not built for this one.
    pub reused: bool,
    /// Bytes of the structure.
    pub memory: usize,
    /// Nodes or cells.
    pub nodes: usize,
    /// Mean nodes (or cells) visited and primitives tested per primary
    /// ray, when measured (`TraceScene::measure_queries`).
    pub per_ray: Option<(f64, f64)>,
    /// The two-level structure's facts, when there are two levels (then
    /// `kind` is the per-mesh structures' kind, `nodes` and `memory` are
    /// both levels', and `per_ray` counts top-level nodes and instances).
    pub instances: Option<super::accel::instance::InstanceStats>,
}

/// What the tracer counted.
#[derive(Clone, Debug, Default)]
pub struct TraceStats {
    /// The acceleration structure.
    pub accel: AccelReport,
    /// Rays of each kind.
    pub primary_rays: u64,
    /// Shadow rays cast.
    pub shadow_rays: u64,
    /// Reflection and refraction rays cast.
    pub secondary_rays: u64,
    /// Points and lines composited over the traced image: no ray hits
    /// them, so the render facade draws them against the traced depth with
    /// the rasterizer's line pass and counts them here (zero when the
    /// tracer is used alone).
    pub primitives: crate::frame::PrimitiveStats,
}
