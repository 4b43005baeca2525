//! The viewport transformation of the notes ("Viewport Transformation"):
//! normalized device coordinates → window (pixel) coordinates.
//!
//! Produced from the output image size; consumed by the rasterizer after
//! the divide by w.

use glam::{Mat4, Vec3};

use crate::error::{Error, Result};
use crate::math::transform::{scaling, translation};

/// A rectangle of the output image, in pixels, with `(x, y)` its TOP-LEFT
/// corner: pixel (0, 0) is the top-left pixel of the image and pixel centres
/// sit at +0.5, so the pixel in column i, row j covers `[i, i+1) × [j, j+1)`.
///
/// `glViewport` measures y from the BOTTOM of the window, upward; we measure
/// it from the top, downward, as images are stored and written, so
/// [`Viewport::window_from_ndc`] flips y.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Viewport {
    /// Left edge, in pixels.
    pub x: f32,
    /// Top edge, in pixels (y grows downward).
    pub y: f32,
    /// Width in pixels.
    pub width: f32,
    /// Height in pixels.
    pub height: f32,
}

impl Viewport {
    /// A viewport, checked: errors unless `width` and `height` are positive
    /// and all four numbers are finite.
    pub fn new(x: f32, y: f32, width: f32, height: f32) -> Result<Viewport> {
        let vp = Viewport {
            x,
            y,
            width,
            height,
        };
        vp.validate()?;
        Ok(vp)
    }

    /// The whole of a `width × height` image.
    pub fn full(width: u32, height: u32) -> Viewport {
        Viewport {
            x: 0.0,
            y: 0.0,
            width: width as f32,
            height: height as f32,
        }
    }

    /// Check that the rectangle has positive, finite size and a finite
    /// corner.
    pub fn validate(&self) -> Result<()> {
        if !(self.x.is_finite() && self.y.is_finite()) {
            return Err(Error::invalid(format!(
                "viewport corner ({}, {}) is not finite",
                self.x, self.y
            )));
        }
        if !(self.width.is_finite() && self.width > 0.0) {
            return Err(Error::invalid(format!(
                "viewport width must be positive and finite (got {})",
                self.width
            )));
        }
        if !(self.height.is_finite() && self.height > 0.0) {
            return Err(Error::invalid(format!(
                "viewport height must be positive and finite (got {})",
                self.height
            )));
        }
        Ok(())
    }

    /// Width over height: the aspect ratio a projection should use.
    pub fn aspect(&self) -> f32 {
        self.width / self.height
    }

    /// The window ← NDC matrix: NDC x −1 → `x`, +1 → `x + width`; NDC y +1
    /// → `y` (top), −1 → `y + height` (bottom); NDC z −1 → 0 (near), +1 → 1
    /// (far).
    ///
    /// The notes' `M = T(w/2, h/2) · S(w/2, h/2)`, with the y scale negated
    /// for the top-left origin, the corner offset added to the translation,
    /// and z mapped by `T(1/2) · S(1/2)` to a [0, 1] depth.
    pub fn window_from_ndc(&self) -> Mat4 {
        let half_w = 0.5 * self.width;
        let half_h = 0.5 * self.height;
        translation(Vec3::new(self.x + half_w, self.y + half_h, 0.5))
            * scaling(Vec3::new(half_w, -half_h, 0.5))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corners_map_to_the_rectangle() {
        let vp = Viewport::new(10.0, 20.0, 640.0, 480.0).unwrap();
        let m = vp.window_from_ndc();
        let cases = [
            (Vec3::new(-1.0, 1.0, -1.0), Vec3::new(10.0, 20.0, 0.0)),
            (Vec3::new(1.0, 1.0, -1.0), Vec3::new(650.0, 20.0, 0.0)),
            (Vec3::new(-1.0, -1.0, 1.0), Vec3::new(10.0, 500.0, 1.0)),
            (Vec3::new(1.0, -1.0, 1.0), Vec3::new(650.0, 500.0, 1.0)),
            (Vec3::new(0.0, 0.0, 0.0), Vec3::new(330.0, 260.0, 0.5)),
        ];
        for (ndc, want) in cases {
            let got = m.transform_point3(ndc);
            assert!(got.abs_diff_eq(want, 1e-4), "{ndc} → {got}, want {want}");
        }
    }

    #[test]
    fn pixel_centres() {
        // In a 4 × 2 image the centre of the top-left pixel (0.5, 0.5) is at
        // NDC (−0.75, +0.5).
        let m = Viewport::full(4, 2).window_from_ndc();
        let got = m.transform_point3(Vec3::new(-0.75, 0.5, 0.0));
        assert!(got.abs_diff_eq(Vec3::new(0.5, 0.5, 0.5), 1e-6), "{got}");
        assert_eq!(Viewport::full(4, 2).aspect(), 2.0);
    }

    #[test]
    fn bad_viewports_are_rejected() {
        assert!(Viewport::new(0.0, 0.0, 0.0, 10.0).is_err());
        assert!(Viewport::new(0.0, 0.0, 10.0, -1.0).is_err());
        assert!(Viewport::new(f32::NAN, 0.0, 10.0, 10.0).is_err());
        assert!(Viewport::new(0.0, 0.0, f32::INFINITY, 10.0).is_err());
        assert!(Viewport::new(0.0, 0.0, 10.0, 10.0).is_ok());
    }
}
