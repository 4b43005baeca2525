//! Pass frusta: the view and projection of one depth-only pass
//! ([`PassSpec`]), perspective (spot lights, cube faces, aimed maps) or
//! orthographic (directional lights), their depth range fitted to the
//! casters and receivers and their window to the receivers (`fit`).
//!
//! Made for the planning (`plan`); rendered by the depth pass (`pass`).

use glam::{Mat4, Vec3, Vec4};

use super::fit::window;
use crate::geometry::Aabb;

/// One depth-only pass to be rendered: `width`×`height` texels, a window
/// of the light's square grid ([`fit_window`](super::fit::fit_window)).
pub(super) struct PassSpec {
    pub(super) view_from_world: Mat4,
    pub(super) clip_from_world: Mat4,
    pub(super) perspective: bool,
    pub(super) texel: f32,
    pub(super) width: u32,
    pub(super) height: u32,
}

/// A unit vector not parallel to `d`, for a look-to matrix's up.
fn up_for(d: Vec3) -> Vec3 {
    if d.y.abs() < 0.99 {
        Vec3::Y
    } else {
        Vec3::Z
    }
}

/// False when the points (a convex solid's corners) lie wholly outside one
/// plane of `clip_from_world`'s view volume (conservative: true may still
/// see nothing).
pub(super) fn sees(clip_from_world: &Mat4, points: &[Vec3]) -> bool {
    if points.is_empty() {
        return false;
    }
    let c: Vec<Vec4> = points
        .iter()
        .map(|p| *clip_from_world * p.extend(1.0))
        .collect();
    let out = |f: &dyn Fn(Vec4) -> bool| c.iter().all(|&v| f(v));
    !(out(&|v| v.x < -v.w)
        || out(&|v| v.x > v.w)
        || out(&|v| v.y < -v.w)
        || out(&|v| v.y > v.w)
        || out(&|v| v.z < -v.w)
        || out(&|v| v.z > v.w))
}

/// A perspective pass from `eye` along `dir` with half-angle `half`
/// (tangent `tan_half`), near and far fitted to the bounds; `None` when the
/// bounds lie behind the eye or outside the frustum.
pub(super) fn perspective_pass(
    eye: Vec3,
    dir: Vec3,
    tan_half: f32,
    size: u32,
    bounds: &Aabb,
    receivers: &[Vec3],
    fit: bool,
) -> Option<PassSpec> {
    let view = Mat4::look_to_rh(eye, dir, up_for(dir));
    // Near from every caster (the whole scene), far from the receivers: a
    // caster beyond every receiver shadows none of them.
    let lo = bounds
        .corners()
        .iter()
        .map(|&c| -view.transform_point3(c).z)
        .fold(f32::INFINITY, f32::min);
    let hi = receivers
        .iter()
        .map(|&c| -view.transform_point3(c).z)
        .fold(f32::NEG_INFINITY, f32::max);
    if hi.is_nan() || hi <= 0.0 {
        return None;
    }
    let far = hi * 1.01 + 1e-6;
    // Window depth resolves distance to about 10⁻⁷·(far/near)·d: a ratio of
    // at most 10³ keeps that near 10⁻⁴ of far, well under a texel.
    let near = (lo * 0.99).max(far * 1e-3);
    let fovy = 2.0 * tan_half.atan();
    let clip_from_world = Mat4::perspective_rh_gl(fovy, 1.0, near, far) * view;
    if !sees(&clip_from_world, receivers) {
        return None;
    }
    let (clip_from_world, width, height) =
        window(&clip_from_world, size, tan_half, receivers, fit)?;
    Some(PassSpec {
        view_from_world: view,
        clip_from_world,
        perspective: true,
        texel: 2.0 * tan_half / size as f32,
        width,
        height,
    })
}

/// An orthographic pass along `dir`, its square window fitted around the
/// receivers' projection and its depth range from the receivers' far side
/// to the bounds' side nearest the light (every caster that can shadow a
/// receiver lies between). `None` without receivers.
pub(super) fn orthographic_pass(
    dir: Vec3,
    size: u32,
    bounds: &Aabb,
    receivers: &[Vec3],
    fit: bool,
) -> Option<PassSpec> {
    if receivers.is_empty() {
        return None;
    }
    let view = Mat4::look_to_rh(bounds.center(), dir, up_for(dir));
    let extent = |points: &mut dyn Iterator<Item = Vec3>| {
        points.fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(lo, hi), c| {
                let v = view.transform_point3(c);
                (lo.min(v), hi.max(v))
            },
        )
    };
    let (lo, hi) = extent(&mut receivers.iter().copied());
    let (blo, bhi) = extent(&mut bounds.corners().into_iter());
    let ext = hi - lo;
    // A 1 % margin plus four texels, so the biased lookups and the filter's
    // taps of a receiver at the rim stay inside.
    let side = ext.x.max(ext.y).max(1e-6) * 1.01 * (1.0 + 8.0 / size as f32);
    let (mx, my) = ((lo.x + hi.x) * 0.5, (lo.y + hi.y) * 0.5);
    let margin = 0.01 * (bhi - blo).max_element().max(1e-6);
    let clip_from_world = Mat4::orthographic_rh_gl(
        mx - side * 0.5,
        mx + side * 0.5,
        my - side * 0.5,
        my + side * 0.5,
        -bhi.z - margin,
        -lo.z + margin,
    ) * view;
    let (clip_from_world, width, height) = window(&clip_from_world, size, 0.0, receivers, fit)?;
    Some(PassSpec {
        view_from_world: view,
        clip_from_world,
        perspective: false,
        texel: side / size as f32,
        width,
        height,
    })
}
