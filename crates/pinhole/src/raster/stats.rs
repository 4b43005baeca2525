//! The counters of one rasterized frame ([`RenderStats`]), gathered from
//! each stage: setup, scan conversion, shading, visibility, transparency,
//! shadow maps and the points-and-lines pass.
//!
//! Filled by the orchestrator (`raster::pipeline`) and by the wireframe
//! path (`raster::lines::wireframe`); read by the front ends' `--stats`.

use super::rasterize::RasterStats;
use super::setup::SetupStats;
use super::shadow::ShadowStats;
use super::visibility::VisibilityStats;
use crate::frame::PrimitiveStats;

/// Counters of one frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RenderStats {
    /// Front-end counters.
    pub setup: SetupStats,
    /// Back-end counters.
    pub raster: RasterStats,
    /// Pixels shaded (visible pixels).
    pub shaded: u64,
    /// Counters of the visible-surface ordering and transparency.
    pub visibility: VisibilityStats,
    /// Transparent fragments composited.
    pub composited: u64,
    /// Shadow-map passes of the frame (zero with shadows off).
    pub shadow: ShadowStats,
    /// The points-and-lines pass (`raster::lines::overlay`).
    pub primitives: PrimitiveStats,
}
