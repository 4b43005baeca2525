//! Visualisations of a frame's buffers as colour: the depth buffer as grey
//! levels (the `depth` shading mode of both renderers).

use glam::Vec3;
use rayon::prelude::*;

use super::FrameBuffer;
use crate::color::srgb_to_linear;

/// Replaces colours by grey levels of view depth over the visible range:
/// near white, far black.
pub fn depth_to_grey(fb: &mut FrameBuffer) {
    let (lo, hi) = fb
        .depth
        .iter()
        .filter(|d| d.is_finite())
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &d| {
            (a.min(d), b.max(d))
        });
    let span = (hi - lo).max(f32::MIN_POSITIVE);
    fb.color
        .par_iter_mut()
        .zip(fb.depth.par_iter())
        .for_each(|(c, &d)| {
            if d.is_finite() {
                let g = 1.0 - 0.85 * (d - lo) / span;
                *c = Vec3::splat(srgb_to_linear(g));
            }
        });
}
