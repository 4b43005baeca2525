//! Wireframe drawing.
use super::pipeline::{RasterSettings, RasterView, RenderStats};
use super::setup::WindowMap;
use super::FrameBuffer;
use crate::scene::DrawList;
use glam::Vec4;

/// Draws the edges of the triangles as lines.
pub fn draw(
    _draw: &DrawList,
    _view: &RasterView,
    _settings: &RasterSettings,
    _clip: &[Vec4],
    _map: &WindowMap,
    _fb: &mut FrameBuffer,
) -> RenderStats {
    RenderStats::default()
}
