//! Painter's algorithm (notes: "Pixel Culling": "back to front order
//! drawing might work, but it fails in some cases"): sort the polygons by
//! their farthest depth and draw them back to front with no depth test.
//!
//! Consumes the draw list and the view; produces a [`DrawOrder`] of whole
//! triangles. Wrong wherever a farther-starting polygon should cover a
//! nearer-starting one (cyclic or interpenetrating overlaps, long polygons
//! beside short ones): [`super::newell`] repairs exactly those cases.

use glam::Vec4;

use super::{
    clearly_culled, eye_distance, eye_point, eye_side, DrawOrder, Polygon, VisibilityStats,
};
use crate::raster::clip::outcode;
use crate::raster::settings::RasterView;
use crate::raster::CullMode;
use crate::scene::DrawList;

/// Orders triangles `set` of `draw` back to front by farthest view depth
/// (ties in draw order) into `out`. Triangles wholly outside one plane of
/// the view volume, and clear back faces, are left out.
pub fn order(
    draw: &DrawList,
    set: &[u32],
    view: &RasterView,
    clip: &[Vec4],
    cull: CullMode,
    out: &mut DrawOrder,
) -> VisibilityStats {
    let eye = eye_point(&view.clip_from_world);
    let row = view.view_from_world.row(2);
    let mut keyed: Vec<(f32, u32)> = set
        .iter()
        .filter_map(|&t| {
            let tri = draw.triangles[t as usize];
            let codes = tri.map(|v| outcode(clip[v as usize]));
            if codes[0] & codes[1] & codes[2] != 0 {
                return None;
            }
            let poly = Polygon::of_triangle(draw, t)?;
            let facing = eye_side(poly.plane, eye);
            if clearly_culled(
                cull,
                facing,
                eye_distance(eye, poly.centroid(), poly.radius()),
            ) {
                return None;
            }
            let far = poly
                .verts
                .iter()
                .map(|p| -row.dot(p.extend(1.0)))
                .fold(f32::NEG_INFINITY, f32::max);
            Some((far, t))
        })
        .collect();
    // Farthest first; equal depths keep draw order.
    keyed.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    out.clear();
    for &(_, t) in &keyed {
        out.push(t, &[]);
    }
    VisibilityStats {
        polygons: keyed.len() as u64,
        pieces: keyed.len() as u64,
        ..VisibilityStats::default()
    }
}
