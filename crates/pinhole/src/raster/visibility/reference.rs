//! The notes' slow visible-surface methods (notes: "Pixel Culling"), kept
//! as references for tests on small scenes:
//!
//! - [`image_precision`]: "for every pixel check each object", O(pixels ·
//!   n): at each pixel centre, every triangle's projection is tested and the
//!   nearest covering one wins;
//! - [`object_precision`]: "for every object check if any other object is
//!   obstructing the selected object", O(n²): the visible part of each
//!   triangle's projection is computed exactly, as convex polygons, by
//!   subtracting the region where each other triangle lies in front (window
//!   depth is affine over the screen for every projection, so "Q in front
//!   of P" is a half-plane of the screen, and interpenetration is exact).
//!
//! Both work on unsnapped window coordinates in f64, so they agree with the
//! z-buffer except within a hair of an edge, where snapping and the fill
//! rule decide; such pixels are reported as ambiguous. Consumes a draw list
//! and a view whose triangles all lie in front of the eye and between the
//! near and far planes; produces the visible source triangle of every pixel.

use glam::{DVec2, DVec3, DVec4};

use super::window_from_world;
use crate::error::{Error, Result};
use crate::raster::settings::RasterView;
use crate::raster::setup::WindowMap;
use crate::raster::triangle::PixelRect;
use crate::raster::CullMode;
use crate::scene::DrawList;

/// How close to an edge (in pixels) a pixel centre counts as ambiguous.
pub const AMBIGUITY: f64 = 1e-2;

/// Edges shorter than this (in pixels) are ignored: clipping leaves
/// near-duplicate vertices, and the line through two of them points
/// anywhere.
const MIN_EDGE: f64 = 1e-6;

/// Pieces with less doubled area than this (in square pixels) are dropped:
/// a sliver holds a pixel centre only within a hair of its edges.
const SLIVER: f64 = 1e-6;

/// What a reference method sees at one pixel.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ReferencePixel {
    /// The visible source triangle, if any.
    pub triangle: Option<u32>,
    /// True when the pixel centre lies within [`AMBIGUITY`] of an edge that
    /// decides it (or at an exact depth tie).
    pub ambiguous: bool,
}

/// A triangle projected to the window: vertices (x, y), window depth as an
/// affine function of (x, y), oriented counter-clockwise in the window.
struct Projected {
    source: u32,
    v: [DVec2; 3],
    /// z = depth.x · x + depth.y · y + depth.z
    depth: DVec3,
}

impl Projected {
    fn z(&self, p: DVec2) -> f64 {
        self.depth.x * p.x + self.depth.y * p.y + self.depth.z
    }
}

fn project(
    draw: &DrawList,
    view: &RasterView,
    width: u32,
    height: u32,
    cull: CullMode,
) -> Result<Vec<Projected>> {
    let map = WindowMap {
        x: 0.0,
        y: 0.0,
        width: width as f32,
        height: height as f32,
        clip: PixelRect {
            x0: 0,
            y0: 0,
            x1: width as i32,
            y1: height as i32,
        },
        tiles: 1,
        reach: 0,
    };
    let m = window_from_world(view, &map);
    let mut out = Vec::new();
    for (t, tri) in draw.triangles.iter().enumerate() {
        let mut w = [DVec3::ZERO; 3];
        for k in 0..3 {
            let h: DVec4 = m * draw.positions[tri[k] as usize].as_dvec3().extend(1.0);
            if h.w <= 0.0 {
                return Err(Error::Unsupported(
                    "the reference visibility methods need every triangle in front of the eye"
                        .into(),
                ));
            }
            w[k] = (h / h.w).truncate();
            if !(0.0..=1.0).contains(&w[k].z) {
                return Err(Error::Unsupported(
                    "the reference visibility methods need every triangle between the near and far planes".into(),
                ));
            }
        }
        let area = (w[1].x - w[0].x) * (w[2].y - w[0].y) - (w[2].x - w[0].x) * (w[1].y - w[0].y);
        if area == 0.0 {
            continue;
        }
        // y down: counter-clockwise in NDC (front) is negative area here.
        let back = area > 0.0;
        let culled = match cull {
            CullMode::Back => back,
            CullMode::Front => !back,
            CullMode::None => false,
        };
        if culled {
            continue;
        }
        if area < 0.0 {
            w.swap(1, 2);
        }
        // The depth plane through the three projected vertices.
        let (a, b, c) = (w[0], w[1], w[2]);
        let n = (b - a).cross(c - a);
        let depth = DVec3::new(-n.x / n.z, -n.y / n.z, a.z + (n.x * a.x + n.y * a.y) / n.z);
        out.push(Projected {
            source: t as u32,
            v: [a.truncate(), b.truncate(), c.truncate()],
            depth,
        });
    }
    Ok(out)
}

/// Signed distance of `p` from the directed line a→b, positive on the left
/// of a counter-clockwise (in the window's y-down frame, positive-area)
/// polygon's interior.
fn edge(a: DVec2, b: DVec2, p: DVec2) -> f64 {
    let d = b - a;
    let len = d.length();
    if len < MIN_EDGE {
        // A repeated vertex bounds nothing; nor does a hair-length edge,
        // whose direction is rounding noise.
        return f64::INFINITY;
    }
    ((p.y - a.y) * d.x - (p.x - a.x) * d.y) / len
}

/// The smallest signed edge distance of `p` to a convex polygon (positive
/// inside).
fn inside(poly: &[DVec2], p: DVec2) -> f64 {
    (0..poly.len())
        .map(|i| edge(poly[i], poly[(i + 1) % poly.len()], p))
        .fold(f64::INFINITY, f64::min)
}

/// The image-precision method: the visible triangle at every pixel centre
/// of a `width × height` image, row by row from the top.
pub fn image_precision(
    draw: &DrawList,
    view: &RasterView,
    width: u32,
    height: u32,
    cull: CullMode,
) -> Result<Vec<ReferencePixel>> {
    let tris = project(draw, view, width, height, cull)?;
    let mut out = Vec::with_capacity(width as usize * height as usize);
    for y in 0..height {
        for x in 0..width {
            let p = DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
            let mut best: Option<(f64, u32)> = None;
            let mut near_edge: Vec<f64> = Vec::new();
            for t in &tris {
                let e = inside(&t.v, p);
                if e.abs() < AMBIGUITY {
                    near_edge.push(t.z(p));
                }
                if e <= 0.0 {
                    continue;
                }
                let z = t.z(p);
                if !(0.0..=1.0).contains(&z) {
                    continue;
                }
                if best.is_none_or(|(bz, _)| z < bz) {
                    best = Some((z, t.source));
                }
            }
            let best_z = best.map_or(f64::INFINITY, |b| b.0);
            let tie = tris.iter().any(|t| {
                inside(&t.v, p) > 0.0
                    && Some(t.source) != best.map(|b| b.1)
                    && (t.z(p) - best_z).abs() < 1e-9
            });
            out.push(ReferencePixel {
                triangle: best.map(|b| b.1),
                ambiguous: tie || near_edge.iter().any(|&z| z <= best_z + 1e-9),
            });
        }
    }
    Ok(out)
}

/// Clips a convex polygon to the half-plane `f(p) ≥ 0` of an affine `f`.
fn clip_half(poly: &[DVec2], f: impl Fn(DVec2) -> f64) -> Vec<DVec2> {
    let mut out = Vec::with_capacity(poly.len() + 1);
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        let (fa, fb) = (f(a), f(b));
        if fa >= 0.0 {
            out.push(a);
        }
        if (fa >= 0.0) != (fb >= 0.0) {
            out.push(a + (b - a) * (fa / (fa - fb)));
        }
    }
    // Drop slivers: a piece without area holds no pixel centre.
    let area: f64 = (0..out.len())
        .map(|i| {
            let (p, q) = (out[i], out[(i + 1) % out.len()]);
            p.x * q.y - q.x * p.y
        })
        .sum();
    if out.len() < 3 || area.abs() < SLIVER {
        out.clear();
    }
    out
}

/// `region` minus the convex `hole`, as convex pieces.
fn subtract(region: Vec<DVec2>, hole: &[DVec2], out: &mut Vec<Vec<DVec2>>) {
    let mut rest = region;
    for i in 0..hole.len() {
        if rest.is_empty() {
            return;
        }
        let (a, b) = (hole[i], hole[(i + 1) % hole.len()]);
        if a.distance(b) < MIN_EDGE {
            continue;
        }
        let outside = clip_half(&rest, |p| -edge(a, b, p));
        if !outside.is_empty() {
            out.push(outside);
        }
        rest = clip_half(&rest, |p| edge(a, b, p));
    }
}

/// The object-precision method: the exact visible region of every
/// triangle, then the region containing each pixel centre.
pub fn object_precision(
    draw: &DrawList,
    view: &RasterView,
    width: u32,
    height: u32,
    cull: CullMode,
) -> Result<Vec<ReferencePixel>> {
    let tris = project(draw, view, width, height, cull)?;
    // Visible convex pieces of each triangle.
    let mut visible: Vec<(u32, Vec<Vec<DVec2>>)> = Vec::new();
    for (i, p) in tris.iter().enumerate() {
        let mut regions = vec![p.v.to_vec()];
        for (j, q) in tris.iter().enumerate() {
            if i == j || regions.is_empty() {
                continue;
            }
            // Where Q is nearer than P: zQ − zP < 0, an affine function;
            // at an exact tie the earlier triangle stays (depth test "less").
            let d = q.depth - p.depth;
            let occluder = if d.x == 0.0 && d.y == 0.0 {
                if d.z < 0.0 || (d.z == 0.0 && j < i) {
                    q.v.to_vec()
                } else {
                    continue;
                }
            } else {
                clip_half(&q.v, |s| -(d.x * s.x + d.y * s.y + d.z))
            };
            if occluder.len() < 3 {
                continue;
            }
            let mut next = Vec::new();
            for r in regions {
                subtract(r, &occluder, &mut next);
            }
            regions = next;
        }
        visible.push((p.source, regions));
    }
    let mut out = Vec::with_capacity(width as usize * height as usize);
    for y in 0..height {
        for x in 0..width {
            let p = DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
            let mut px = ReferencePixel::default();
            for (source, regions) in &visible {
                for r in regions {
                    let e = inside(r, p);
                    if e.abs() < AMBIGUITY {
                        px.ambiguous = true;
                    }
                    if e > 0.0 {
                        px.triangle = Some(*source);
                    }
                }
            }
            out.push(px);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn subtract_keeps_what_the_hole_does_not_cover() {
        // Positive orientation in this module's sense.
        let tri = [
            DVec2::new(0.0, 0.0),
            DVec2::new(10.0, 0.0),
            DVec2::new(0.0, 10.0),
        ];
        let o = edge(tri[0], tri[1], tri[2]);
        let region: Vec<DVec2> = if o > 0.0 {
            tri.to_vec()
        } else {
            vec![tri[0], tri[2], tri[1]]
        };
        let hole: Vec<DVec2> = region
            .iter()
            .map(|p| *p * 0.2 + DVec2::new(1.0, 1.0))
            .collect();
        let mut out = Vec::new();
        subtract(region.clone(), &hole, &mut out);
        for p in [
            DVec2::new(6.0, 0.5),
            DVec2::new(0.5, 6.0),
            DVec2::new(0.5, 0.5),
            DVec2::new(3.0, 3.0),
        ] {
            assert!(out.iter().any(|r| inside(r, p) > 0.0), "{p} lost: {out:?}");
        }
        let h = DVec2::new(1.5, 1.5);
        assert!(inside(&hole, h) > 0.0);
        assert!(!out.iter().any(|r| inside(r, h) > 0.0));
    }
}
