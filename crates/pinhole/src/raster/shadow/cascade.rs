//! Cascades of a directional light's shadow under a perspective camera:
//! the split of the receivers' depth range into slices, each slice's clip
//! matrix, and the cascade a point falls in.
//!
//! Read by the planning (`plan`), which fits one map to each slice, and by
//! the lookups of [`super::ShadowMaps`].

use glam::{Mat4, Vec3, Vec4};

use super::fit::receiver_region;
use crate::geometry::Aabb;

/// A directional light seen by a perspective camera gets one cascade
/// (map) per factor of this in the receivers' depth range (farthest over
/// nearest), up to [`MAX_CASCADES`].
pub const CASCADE_RATIO: f32 = 8.0;
/// The most cascades a directional light's shadow is split into.
pub const MAX_CASCADES: usize = 4;
/// The weight of the logarithmic split against the uniform one in the
/// cascades' split depths (the "practical" scheme).
const CASCADE_LOG_WEIGHT: f32 = 0.75;

/// The cascade of a point at view depth `d` (see [`PerLight::Cascades`](super::layout::PerLight::Cascades)).
#[inline]
pub(super) fn cascade_of(splits: &[f32], d: f32) -> usize {
    splits.iter().take_while(|&&s| d > s).count()
}

/// The slices of the view's depth range a directional light's shadow is
/// split into, when `view` is a perspective camera's clip matrix whose
/// receivers (in `bounds`) span a depth range wider than
/// [`CASCADE_RATIO`]: the row giving a world point's view depth (the clip
/// `w`), the split depths, and each slice's clip matrix (the view's, its
/// depth range cut to the slice). `None` for one slice.
///
/// The receivers' depth range `[near, far]` is split at `d_i = λ·near·
/// (far/near)^(i/k) + (1 − λ)·(near + (far − near)·i/k)`, mostly
/// logarithmic (λ = [`CASCADE_LOG_WEIGHT`]), so that a texel covers
/// about as many pixels near the camera as far from it. A slice's clip
/// matrix keeps the view's x, y and w rows and replaces z by `A·w − B`
/// with `A = (d₁ + d₀)/(d₁ − d₀)`, `B = 2·d₀·d₁/(d₁ − d₀)`: its NDC z is
/// −1 at view depth `d₀` and +1 at `d₁`, so [`receiver_region`] cuts the
/// bounds to the slice.
pub(super) fn cascade_slices(view: &Mat4, bounds: &Aabb) -> Option<(Vec4, Vec<f32>, Vec<Mat4>)> {
    let depth = view.row(3);
    if depth.truncate() == Vec3::ZERO {
        return None; // A parallel projection: texels shrink no farther away.
    }
    let (near, far) = receiver_region(view, bounds)
        .iter()
        .map(|p| depth.dot(p.extend(1.0)))
        .fold((f32::INFINITY, 0.0f32), |(lo, hi), d| {
            (lo.min(d), hi.max(d))
        });
    if !(near > 0.0 && far > near && far.is_finite()) {
        return None;
    }
    let k = ((far / near).ln() / CASCADE_RATIO.ln()).ceil();
    let k = if k.is_finite() {
        (k as usize).clamp(1, MAX_CASCADES)
    } else {
        1
    };
    if k == 1 {
        return None;
    }
    let at = |i: usize| {
        let f = i as f32 / k as f32;
        CASCADE_LOG_WEIGHT * near * (far / near).powf(f)
            + (1.0 - CASCADE_LOG_WEIGHT) * (near + (far - near) * f)
    };
    let edges: Vec<f32> = (0..=k)
        .map(|i| match i {
            0 => near,
            i if i == k => far,
            i => at(i),
        })
        .collect();
    let slices = edges
        .windows(2)
        .map(|e| {
            let (d0, d1) = (e[0], e[1]);
            let a = (d1 + d0) / (d1 - d0);
            let b = 2.0 * d0 * d1 / (d1 - d0);
            let z = depth * a - Vec4::new(0.0, 0.0, 0.0, b);
            let rows = [view.row(0), view.row(1), z, depth];
            Mat4::from_cols_array_2d(&rows.map(|r| r.to_array())).transpose()
        })
        .collect();
    Some((depth, edges[1..k].to_vec(), slices))
}
