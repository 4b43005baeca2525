//! Wireframe drawing: the edges of every triangle that survives culling,
//! clipped in homogeneous space (Liang–Barsky) and scan converted by the
//! chosen line algorithm, with a depth test among the lines.
//!
//! Consumes the vertex stage's clip coordinates; produces a frame buffer
//! (colour = the material's base colour, depth = view depth of the line).
//! Lines are drawn serially in draw order: wireframes are for looking at
//! small models, and serial drawing keeps the depth ties deterministic.

use glam::{Vec3, Vec4};

use super::algorithms::draw_line;
use super::clip::clip_line_homogeneous;
use crate::frame::FrameBuffer;
use crate::raster::clip::{clip_triangle, outcode};
use crate::raster::settings::{RasterSettings, RasterView};
use crate::raster::setup::WindowMap;
use crate::raster::stats::RenderStats;
use crate::raster::CullMode;
use crate::scene::DrawList;

/// What the wireframe does with one triangle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Facing {
    /// No part is inside the view volume.
    Outside,
    /// Removed by back-face (or front-face) culling, or degenerate.
    Culled,
    /// Its edges are drawn.
    Drawn,
}

/// Classifies a triangle given in clip space: outside the view volume,
/// culled by its facing, or drawn. `to_window` divides by w and maps to the
/// window (y down).
pub(crate) fn classify(c: [Vec4; 3], cull: CullMode, to_window: impl Fn(Vec4) -> Vec3) -> Facing {
    let codes = c.map(outcode);
    if codes[0] & codes[1] & codes[2] != 0 {
        return Facing::Outside;
    }
    // Facing from the clipped polygon, so triangles through the eye plane
    // are judged by their visible part.
    let poly = clip_triangle(c, codes[0] | codes[1] | codes[2]);
    let pts: Vec<Vec3> = poly
        .as_slice()
        .iter()
        .map(|v| to_window(v.position))
        .collect();
    if pts.len() < 3 {
        return Facing::Outside;
    }
    let area: f32 = (0..pts.len())
        .map(|i| {
            let (p, q) = (pts[i], pts[(i + 1) % pts.len()]);
            p.x * q.y - q.x * p.y
        })
        .sum();
    let back = area > 0.0;
    let culled = match cull {
        CullMode::Back => back,
        CullMode::Front => !back,
        CullMode::None => false,
    };
    if culled || area == 0.0 {
        Facing::Culled
    } else {
        Facing::Drawn
    }
}

/// Draws the edges of the triangles as lines into `fb`.
pub fn draw(
    draw: &DrawList,
    view: &RasterView,
    settings: &RasterSettings,
    clip: &[Vec4],
    map: &WindowMap,
    fb: &mut FrameBuffer,
) -> RenderStats {
    fb.clear(draw.background);
    let w = fb.width as i32;
    // Window depth per pixel for the test; view depth goes to `fb.depth`.
    let mut zbuf = vec![f32::INFINITY; fb.depth.len()];
    let view_row = view.view_from_world.row(2);
    let mut stats = RenderStats::default();
    let to_window = |c: Vec4| {
        let n = c.truncate() / c.w;
        Vec3::new(
            map.x + (n.x + 1.0) * 0.5 * map.width,
            map.y + (1.0 - n.y) * 0.5 * map.height,
            (n.z + 1.0) * 0.5,
        )
    };
    for (ti, tri) in draw.triangles.iter().enumerate() {
        stats.setup.triangles += 1;
        let c = tri.map(|i| clip[i as usize]);
        match classify(c, settings.cull, to_window) {
            Facing::Outside => {
                stats.setup.outside += 1;
                continue;
            }
            Facing::Culled => {
                stats.setup.culled += 1;
                continue;
            }
            Facing::Drawn => {}
        }
        stats.setup.binned += 1;
        let colour = draw.materials[draw.triangle_material[ti] as usize].diffuse;
        for e in 0..3 {
            let (i, j) = (tri[e] as usize, tri[(e + 1) % 3] as usize);
            let Some((t0, t1)) = clip_line_homogeneous(clip[i], clip[j]) else {
                continue;
            };
            let (ca, cb) = (clip[i], clip[j]);
            let (pa, pb) = (draw.positions[i], draw.positions[j]);
            let a = ca + (cb - ca) * t0;
            let b = ca + (cb - ca) * t1;
            let (wa, wb) = (to_window(a), to_window(b));
            let (x0, y0) = super::algorithms::point(wa.x, wa.y);
            let (x1, y1) = super::algorithms::point(wb.x, wb.y);
            let steps = (x1 - x0).abs().max((y1 - y0).abs()).max(1) as f32;
            let mut k = 0.0f32;
            draw_line(settings.line_algorithm, x0, y0, x1, y1, |x, y| {
                // Screen parameter along the line, then the clip-space one
                // (perspective-correct: linear in 1/w).
                let s = k / steps;
                k += 1.0;
                let c = map.clip;
                if x < c.x0 || y < c.y0 || x >= c.x1 || y >= c.y1 {
                    return;
                }
                let u = s / b.w / ((1.0 - s) / a.w + s / b.w);
                let z = wa.z + (wb.z - wa.z) * s;
                let idx = (y * w + x) as usize;
                stats.raster.fragments += 1;
                if z <= zbuf[idx] {
                    zbuf[idx] = z;
                    let t = t0 + (t1 - t0) * u;
                    let p = pa + (pb - pa) * t;
                    fb.depth[idx] = -view_row.dot(p.extend(1.0));
                    fb.color[idx] = colour;
                    stats.raster.depth_passed += 1;
                }
            });
        }
    }
    stats.shaded = fb.depth.iter().filter(|d| d.is_finite()).count() as u64;
    stats
}
