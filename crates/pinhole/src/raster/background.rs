//! The rasterizer's background: where no triangle covers a pixel, the
//! environment (`scene::environment`) in the direction of the pixel's
//! centre, unprojected through the inverse of `clip_from_world` and the
//! viewport in f64 as the ray tracer makes its camera rays
//! (`trace::camera`): the far point minus the near point. Without a
//! viewport the direction is the tracer's primary ray's to the bit, so
//! both renderers show the same background. Without an environment, and
//! outside the scissor rectangle, the background colour.

use glam::{DMat4, DVec4, Vec3};

use crate::camera::Viewport;
use crate::frame::Scissor;
use crate::scene::DrawList;

/// Directions through pixel centres for one view.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BackgroundRays {
    world_from_clip: DMat4,
    viewport: [f64; 4],
    scissor: Option<Scissor>,
}

impl BackgroundRays {
    /// The rays of a view of `clip_from_world` drawn into `viewport`.
    pub fn new(clip_from_world: &glam::Mat4, viewport: Viewport, scissor: Option<Scissor>) -> Self {
        BackgroundRays {
            world_from_clip: clip_from_world.as_dmat4().inverse(),
            viewport: [
                viewport.x as f64,
                viewport.y as f64,
                viewport.width as f64,
                viewport.height as f64,
            ],
            scissor,
        }
    }

    fn unproject(&self, x: f64, y: f64, z: f64) -> glam::DVec3 {
        let [vx, vy, vw, vh] = self.viewport;
        let ndc = DVec4::new(2.0 * (x - vx) / vw - 1.0, 1.0 - 2.0 * (y - vy) / vh, z, 1.0);
        let p = self.world_from_clip * ndc;
        p.truncate() / p.w
    }

    /// The (unnormalised) world direction through the centre of pixel
    /// (x, y).
    pub fn direction(&self, x: usize, y: usize) -> Vec3 {
        let (px, py) = ((x as f32 + 0.5) as f64, (y as f32 + 0.5) as f64);
        let near = self.unproject(px, py, -1.0);
        let far = self.unproject(px, py, 1.0);
        (far - near).as_vec3()
    }

    /// The background of pixel (x, y).
    #[inline]
    pub fn colour(&self, draw: &DrawList, x: usize, y: usize) -> Vec3 {
        match &draw.environment {
            Some(e) if self.scissor.is_none_or(|s| s.contains(x as u32, y as u32)) => {
                e.radiance(self.direction(x, y))
            }
            _ => draw.background,
        }
    }
}
