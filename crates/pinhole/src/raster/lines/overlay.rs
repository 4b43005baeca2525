//! Drawing points and lines (`scene::primitives`) into a finished frame:
//! clip-space transform, homogeneous line clipping
//! ([`super::clip::clip_line_homogeneous`]), the viewport map, scan
//! conversion by the chosen line algorithm ([`super::algorithms::draw_line`]),
//! and a depth test against the frame's depth buffer.
//!
//! Consumes a [`PrimitiveList`] and a frame buffer whose colour and view
//! depth the triangles (rasterized or ray traced) have already written;
//! produces the same buffer with the points and lines drawn over it where
//! they are nearer. Lines are one pixel wide (one pixel per step of the
//! major axis); a point is the one pixel its window position falls in
//! ([`super::algorithms::point`]). Each pixel's depth is the view depth of the
//! line's world point there, found perspective-correctly: the pixel centre
//! is projected onto the window segment (parameter `s`), which becomes the
//! clip-space parameter `u = (s / w_b) / ((1 − s) / w_a + s / w_b)` (linear
//! in 1/w). A fragment passes when its depth is ≤ the stored one, so a
//! line lying on a surface shows (up to rounding).
//!
//! Drawing is serial, in list order: the result does not depend on the
//! thread count, and later sets win depth ties. They are drawn after the
//! opaque and transparent triangles alike and tested against the opaque
//! depth, so a line behind a blended surface is drawn over it unblended.

use glam::{Mat4, Vec2, Vec3, Vec4};

use super::algorithms::{draw_line, point, LineAlgorithm};
use super::clip::clip_line_homogeneous;
use crate::frame::aux::put;
use crate::frame::FrameBuffer;
use crate::raster::settings::RasterView;
use crate::raster::setup::WindowMap;
use crate::raster::triangle::PixelRect;
use crate::scene::primitives::PrimitiveList;

/// Set in an id-buffer entry when a point or line, not a triangle, is
/// visible there; the low bits index the list's segments, then its points.
pub(crate) const PRIMITIVE_ID: u32 = 1 << 30;

pub use crate::frame::PrimitiveStats;

/// Where a pass may draw: the viewport map and the writable rectangle.
#[derive(Clone, Copy, Debug)]
pub struct Window {
    /// Viewport left, top, width and height in pixels.
    pub viewport: [f32; 4],
    /// The pixels that may be written.
    pub clip: PixelRect,
}

impl Window {
    /// The whole `width`×`height` image, optionally cut to a scissor.
    pub fn full(width: u32, height: u32, scissor: Option<crate::frame::Scissor>) -> Window {
        let full = PixelRect {
            x0: 0,
            y0: 0,
            x1: width as i32,
            y1: height as i32,
        };
        Window {
            viewport: [0.0, 0.0, width as f32, height as f32],
            clip: scissor.map_or(full, |s| s.intersect(full)),
        }
    }

    pub(crate) fn from_map(map: &WindowMap) -> Window {
        Window {
            viewport: [map.x, map.y, map.width, map.height],
            clip: map.clip,
        }
    }

    /// Clip space → window (x, y), y down.
    fn window_point(&self, c: Vec4) -> Vec2 {
        let [x, y, w, h] = self.viewport;
        Vec2::new(
            x + (c.x / c.w + 1.0) * 0.5 * w,
            y + (1.0 - c.y / c.w) * 0.5 * h,
        )
    }

    fn contains(&self, x: i32, y: i32) -> bool {
        let c = self.clip;
        x >= c.x0 && y >= c.y0 && x < c.x1 && y < c.y1
    }
}

/// Draws the scene's points and lines over a finished frame (the ray
/// tracer's: no ray hits a line, which has no area), against its depth, as
/// the rasterizer draws them over its triangles. With `aux`, the pixels
/// they win take their ids (the numbering of `frame::AuxBuffers`) and a
/// zero normal and albedo.
pub fn overlay(
    list: &PrimitiveList,
    camera: &crate::camera::Camera,
    algorithm: LineAlgorithm,
    scissor: Option<crate::frame::Scissor>,
    fb: &mut FrameBuffer,
    aux: Option<&mut crate::frame::AuxBuffers>,
) -> PrimitiveStats {
    if list.is_empty() {
        return PrimitiveStats::default();
    }
    let window = Window::full(fb.width, fb.height, scissor);
    let view = RasterView::from_camera(camera);
    let Some(aux) = aux else {
        return draw(list, &view, algorithm, &window, fb, None);
    };
    let mut ids = vec![u32::MAX; fb.color.len()];
    let stats = draw(list, &view, algorithm, &window, fb, Some(&mut ids));
    for (i, &entry) in ids.iter().enumerate() {
        if entry != u32::MAX {
            let (id, tri) = list.resolve(entry & !PRIMITIVE_ID);
            put(&mut aux.instance_id, i, id);
            put(&mut aux.triangle_id, i, tri);
            put(&mut aux.normal, i, Vec3::ZERO);
            put(&mut aux.albedo, i, Vec3::ZERO);
        }
    }
    stats
}

/// Draws every segment and point of `list` into `fb` as `view` sees it.
/// With `ids` (one entry per pixel), each pixel a point or line wins gets
/// `PRIMITIVE_ID | k`, `k` numbering the segments, then the points.
pub fn draw(
    list: &PrimitiveList,
    view: &RasterView,
    algorithm: LineAlgorithm,
    window: &Window,
    fb: &mut FrameBuffer,
    mut ids: Option<&mut [u32]>,
) -> PrimitiveStats {
    let mut stats = PrimitiveStats {
        lines: list.lines.len() as u64,
        points: list.points.len() as u64,
        ..PrimitiveStats::default()
    };
    if list.is_empty() {
        return stats;
    }
    let clip_from_world: Mat4 = view.clip_from_world;
    let view_row = view.view_from_world.row(2);
    let width = fb.width as i32;
    let mut write = |x: i32, y: i32, p: Vec3, colour: Vec3, id: u32, stats: &mut PrimitiveStats| {
        if !window.contains(x, y) {
            return;
        }
        stats.fragments += 1;
        let i = (y * width + x) as usize;
        let depth = -view_row.dot(p.extend(1.0));
        if depth <= fb.depth[i] {
            fb.depth[i] = depth;
            fb.color[i] = colour;
            if let Some(ids) = ids.as_deref_mut() {
                ids[i] = PRIMITIVE_ID | id;
            }
            stats.depth_passed += 1;
        }
    };
    for (k, seg) in list.lines.iter().enumerate() {
        let [i, j] = seg.map(|v| v as usize);
        let (pa, pb) = (list.positions[i], list.positions[j]);
        let (ca, cb) = (
            clip_from_world * pa.extend(1.0),
            clip_from_world * pb.extend(1.0),
        );
        let Some((t0, t1)) = clip_line_homogeneous(ca, cb) else {
            continue;
        };
        stats.lines_drawn += 1;
        let (a, b) = (ca + (cb - ca) * t0, ca + (cb - ca) * t1);
        let (wa, wb) = (window.window_point(a), window.window_point(b));
        let (ka, kb) = (list.colors[i], list.colors[j]);
        let (x0, y0) = point(wa.x, wa.y);
        let (x1, y1) = point(wb.x, wb.y);
        let d = wb - wa;
        let len2 = d.length_squared();
        draw_line(algorithm, x0, y0, x1, y1, |x, y| {
            // The pixel centre's place along the window segment, then along
            // the clipped segment in clip space, then along the original.
            let centre = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
            let s = if len2 > 0.0 {
                ((centre - wa).dot(d) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let u = s / b.w / ((1.0 - s) / a.w + s / b.w);
            let t = t0 + (t1 - t0) * u;
            let p = pa + (pb - pa) * t;
            let colour = ka + (kb - ka) * t;
            write(x, y, p, colour, k as u32, &mut stats);
        });
    }
    let first_point = list.lines.len() as u32;
    for (k, &v) in list.points.iter().enumerate() {
        let p = list.positions[v as usize];
        let c = clip_from_world * p.extend(1.0);
        let inside = c.is_finite() && c.x.abs() <= c.w && c.y.abs() <= c.w && c.z.abs() <= c.w;
        if !inside || c.w <= 0.0 {
            continue;
        }
        stats.points_drawn += 1;
        let q = window.window_point(c);
        let (x, y) = point(q.x, q.y);
        write(
            x,
            y,
            p,
            list.colors[v as usize],
            first_point + k as u32,
            &mut stats,
        );
    }
    stats
}
