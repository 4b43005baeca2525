//! Window fitting: the region of the scene a frame can shade (the
//! receivers: the view volume cut to the scene's bounds), and the window
//! of a light's square texel grid that the receivers project onto, with the
//! margin its lookups need.
//!
//! Read by the pass frusta (`frusta`), the cascades and the planning.

use glam::{Mat4, Vec2, Vec3, Vec4};

use super::depth_map::NORMAL_OFFSET;
use crate::geometry::Aabb;

/// Texels kept around the receivers' projection in a fitted window of a
/// `size`-square grid whose half-angle has tangent `tan_half` (0 for an
/// orthographic map), so that every texel a receiver's lookup reads lies
/// in the window, never clamped at its edge.
///
/// The lookup moves its point `NORMAL_OFFSET · t` along the normal, `t`
/// two texels at the point (PCF's reach): `2 · NORMAL_OFFSET` texels
/// across the ray, up to `√(1 + r²)` times that where the ray leaves the
/// axis at tangent `r ≤ tan_half`, and `1 / (1 − s)` more when the move
/// brings the point nearer the light by a fraction `s` of its depth (at
/// most the offset over the depth, `2 · NORMAL_OFFSET · 2 tan_half / size`
/// texels' worth, times `√(1 + r²)`). PCF's taps reach 2.5 texels beyond,
/// and one more is kept: 5.5 texels for a directional map, 6.3 for a cube
/// face and 7.5 at the rim of a 60° spot map of 2048².
fn window_margin(tan_half: f32, size: u32) -> f32 {
    let r = (1.0 + tan_half * tan_half).sqrt();
    let s = (2.0 * NORMAL_OFFSET * 2.0 * tan_half / size as f32 * r).min(0.5);
    2.0 * NORMAL_OFFSET * r / (1.0 - s) + 3.5
}

/// [`fit_window`], or with `fit` false the whole grid (for tests: the
/// maps a fitted window cuts from).
pub(super) fn window(
    clip_from_world: &Mat4,
    size: u32,
    tan_half: f32,
    receivers: &[Vec3],
    fit: bool,
) -> Option<(Mat4, u32, u32)> {
    if fit {
        fit_window(
            clip_from_world,
            size,
            window_margin(tan_half, size),
            receivers,
        )
    } else {
        Some((*clip_from_world, size, size))
    }
}

/// Fits a pass of a `size`-square grid to what the receivers need: the
/// texels their projection through `clip_from_world` covers, widened by
/// `margin` texels ([`window_margin`]). Returns the window's clip matrix (the same texel grid
/// and depth, an off-centre frustum or box) and its width and height, or
/// `None` when no receiver projects onto the grid.
///
/// A caster that shadows a receiver lies between it and the light, so it
/// projects where the receiver does: texels outside the window can shadow
/// nothing the camera sees, and are neither drawn nor cleared. The
/// projection of the receivers' convex solid in front of the near plane is
/// the convex hull of the projected vertices and near-plane crossings of
/// every segment between two of its points (its edges among them).
pub(super) fn fit_window(
    clip_from_world: &Mat4,
    size: u32,
    margin: f32,
    receivers: &[Vec3],
) -> Option<(Mat4, u32, u32)> {
    let c: Vec<Vec4> = receivers
        .iter()
        .map(|p| *clip_from_world * p.extend(1.0))
        .collect();
    let n = size as f32;
    let (mut lo, mut hi) = (Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY));
    let mut grow = |v: Vec4| {
        // Grid coordinates as the depth pass's viewport map: y down. A
        // point at the eye (w = 0 on the near plane of a box-less
        // frustum) projects without bound.
        let t = if v.w > 0.0 {
            Vec2::new((v.x / v.w + 1.0) * 0.5 * n, (1.0 - v.y / v.w) * 0.5 * n)
        } else {
            Vec2::NAN
        };
        if t.is_finite() {
            lo = lo.min(t);
            hi = hi.max(t);
        } else {
            lo = Vec2::NEG_INFINITY;
            hi = Vec2::INFINITY;
        }
    };
    for (i, &a) in c.iter().enumerate() {
        for &b in &c[i..] {
            // Clipped to the near plane z ≥ −w, where w > 0.
            let (da, db) = (a.z + a.w, b.z + b.w);
            if da < 0.0 && db < 0.0 {
                continue;
            }
            let t = |d0: f32, d1: f32| d0 / (d0 - d1);
            let a1 = if da < 0.0 { a.lerp(b, t(da, db)) } else { a };
            let b1 = if db < 0.0 { b.lerp(a, t(db, da)) } else { b };
            grow(a1);
            grow(b1);
        }
    }
    let x0 = (lo.x - margin).floor().clamp(0.0, n);
    let y0 = (lo.y - margin).floor().clamp(0.0, n);
    let x1 = (hi.x + margin).ceil().clamp(0.0, n);
    let y1 = (hi.y + margin).ceil().clamp(0.0, n);
    if !(x1 > x0 && y1 > y0) {
        return None;
    }
    let (w, h) = (x1 - x0, y1 - y0);
    // Window x' = 2(x − x0)/w − 1 of grid x = (ndc + 1)·n/2, in clip
    // coordinates (times w), and likewise y' downwards from y0.
    let window = Mat4::from_cols(
        Vec4::new(n / w, 0.0, 0.0, 0.0),
        Vec4::new(0.0, n / h, 0.0, 0.0),
        Vec4::Z,
        Vec4::new((n - 2.0 * x0) / w - 1.0, 1.0 - (n - 2.0 * y0) / h, 0.0, 1.0),
    );
    Some((window * *clip_from_world, w as u32, h as u32))
}

/// Clips segment `a`–`b` to the half-spaces `plane · (p, 1) ≥ 0`
/// (Cyrus–Beck); `None` when nothing of it is inside.
fn clip_segment(a: Vec3, b: Vec3, planes: &[Vec4; 6]) -> Option<(Vec3, Vec3)> {
    let (mut t0, mut t1) = (0.0f32, 1.0f32);
    for pl in planes {
        let (da, db) = (pl.dot(a.extend(1.0)), pl.dot(b.extend(1.0)));
        if da < 0.0 && db < 0.0 {
            return None;
        }
        if da < 0.0 {
            t0 = t0.max(da / (da - db));
        } else if db < 0.0 {
            t1 = t1.min(da / (da - db));
        }
        if t0 > t1 {
            return None;
        }
    }
    Some((a.lerp(b, t0), a.lerp(b, t1)))
}

/// The twelve edges of a box-like solid whose corners are numbered by the
/// bits x = 1, y = 2, z = 4 (as [`Aabb::corners`]).
fn box_edges() -> impl Iterator<Item = (usize, usize)> {
    (0..8usize).flat_map(|i| {
        [1usize, 2, 4]
            .into_iter()
            .filter(move |b| i & b == 0)
            .map(move |b| (i, i | b))
    })
}

/// The region whose points can be shaded in a frame: the camera's view
/// volume (`clip_from_world`, OpenGL clip conventions) intersected with the
/// scene's bounds, as the vertices of that convex solid (every edge of
/// each solid clipped to the other: the clipped ends are the corners of
/// each inside the other and the crossings of edges with faces). Empty
/// when the view sees none of the bounds; the bounds' corners when the
/// view's matrix cannot be inverted.
pub fn receiver_region(clip_from_world: &Mat4, bounds: &Aabb) -> Vec<Vec3> {
    if bounds.is_empty() {
        return Vec::new();
    }
    let inv = clip_from_world.inverse();
    let frustum: [Vec3; 8] = std::array::from_fn(|i| {
        let c = Vec4::new(
            if i & 1 == 0 { -1.0 } else { 1.0 },
            if i & 2 == 0 { -1.0 } else { 1.0 },
            if i & 4 == 0 { -1.0 } else { 1.0 },
            1.0,
        );
        let p = inv * c;
        p.truncate() / p.w
    });
    if !frustum.iter().all(|p| p.is_finite()) {
        return bounds.corners().to_vec();
    }
    let r = [0, 1, 2, 3].map(|i| clip_from_world.row(i));
    let view_planes = [
        r[3] + r[0],
        r[3] - r[0],
        r[3] + r[1],
        r[3] - r[1],
        r[3] + r[2],
        r[3] - r[2],
    ];
    let (lo, hi) = (bounds.min, bounds.max);
    let box_planes = [
        Vec4::new(1.0, 0.0, 0.0, -lo.x),
        Vec4::new(-1.0, 0.0, 0.0, hi.x),
        Vec4::new(0.0, 1.0, 0.0, -lo.y),
        Vec4::new(0.0, -1.0, 0.0, hi.y),
        Vec4::new(0.0, 0.0, 1.0, -lo.z),
        Vec4::new(0.0, 0.0, -1.0, hi.z),
    ];
    let corners = bounds.corners();
    let mut points = Vec::new();
    for (i, j) in box_edges() {
        if let Some((a, b)) = clip_segment(frustum[i], frustum[j], &box_planes) {
            points.extend([a, b]);
        }
        if let Some((a, b)) = clip_segment(corners[i], corners[j], &view_planes) {
            points.extend([a, b]);
        }
    }
    points
}
