//! Perspective-correct interpolation over a setup triangle: the source
//! vertices' weights as planes over the window (`Weights`), and the
//! texture coordinates and their derivatives at a pixel.
//!
//! Made from `raster::setup`'s setup triangles; read by the shading pass
//! (`raster::pipeline`) and by the shadow maps' alpha-tested depth pass
//! (`raster::shadow::pass`).

use glam::{Vec2, Vec3};

use super::setup::{Chunk, Corners, SetupTriangle};
use super::triangle::SUBPIXEL_ONE;
use crate::scene::UvFootprint;

/// A setup triangle's source-vertex weights before the divide, as planes
/// over the window: `q = k + dx·(x − x0) + dy·(y − y0)`; the
/// perspective-correct weights are `q / Σq`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Weights {
    /// Corner 0 in window pixels.
    origin: (f32, f32),
    k: Vec3,
    dx: Vec3,
    dy: Vec3,
}

impl Weights {
    /// The planes of setup triangle `t` of `chunk`.
    pub(crate) fn of(chunk: &Chunk, t: &SetupTriangle) -> Weights {
        let f = &t.fixed;
        let s = 1.0 / SUBPIXEL_ONE as f32;
        // Screen barycentrics of corners 1 and 2 as planes over the window,
        // relative to corner 0 to keep precision at large coordinates:
        // b1 = c11·dx + c12·dy, b2 = c21·dx + c22·dy, b0 = 1 − b1 − b2.
        let (x1, y1) = ((f.x[1] - f.x[0]) as f32 * s, (f.y[1] - f.y[0]) as f32 * s);
        let (x2, y2) = ((f.x[2] - f.x[0]) as f32 * s, (f.y[2] - f.y[0]) as f32 * s);
        let inv_area = 1.0 / (x1 * y2 - x2 * y1);
        let (c11, c12) = (y2 * inv_area, -x2 * inv_area);
        let (c21, c22) = (-y1 * inv_area, x1 * inv_area);
        // Divided by w they stay linear in the window (perspective-correct
        // interpolation): q_i = b_i / w_i; the weights are q / Σq.
        let w = t.inv_w;
        let k = Vec3::new(w[0], 0.0, 0.0);
        let dx = Vec3::new(-w[0] * (c11 + c21), w[1] * c11, w[2] * c21);
        let dy = Vec3::new(-w[0] * (c12 + c22), w[1] * c12, w[2] * c22);
        // Map corner weights to source-vertex weights. Each column of the
        // map sums to one, so Σq is unchanged.
        let m = match t.corners {
            Corners::Identity => glam::Mat3::IDENTITY,
            Corners::Swapped => glam::Mat3::from_cols(Vec3::X, Vec3::Z, Vec3::Y),
            Corners::Clipped(k) => {
                let c = &chunk.clipped_bary[k as usize];
                glam::Mat3::from_cols(c[0], c[1], c[2])
            }
        };
        Weights {
            origin: (f.x[0] as f32 * s, f.y[0] as f32 * s),
            k: m * k,
            dx: m * dx,
            dy: m * dy,
        }
    }

    /// The weights before the divide at the centre of pixel (x, y) (their
    /// sum is the divisor).
    #[inline]
    pub(crate) fn q(&self, x: usize, y: usize) -> Vec3 {
        let px = x as f32 + 0.5 - self.origin.0;
        let py = y as f32 + 0.5 - self.origin.1;
        self.k + self.dx * px + self.dy * py
    }

    /// The weights before the divide at `(dx, dy)` pixels from the centre
    /// of pixel (x, y) (a multisampled pixel's shading point).
    #[inline]
    pub(crate) fn q_off(&self, x: usize, y: usize, (dx, dy): (f32, f32)) -> Vec3 {
        let px = x as f32 + 0.5 + dx - self.origin.0;
        let py = y as f32 + 0.5 + dy - self.origin.1;
        self.k + self.dx * px + self.dy * py
    }

    /// Perspective-correct texture coordinates at the centre of pixel
    /// (x, y) from the source vertices' `uv`, and their exact derivatives
    /// along x and y: with `N = Σ q_i uv_i` and `D = Σ q_i` both linear in
    /// the window, `uv = N / D` and `∂uv/∂x = (∂N/∂x − uv ∂D/∂x) / D`.
    #[inline]
    pub(crate) fn uv_footprint(&self, uv: &[Vec2; 3], x: usize, y: usize) -> UvFootprint {
        self.uv_footprint_of(uv, self.q(x, y))
    }

    /// [`uv_footprint`](Self::uv_footprint) where the weights before the
    /// divide are `q`.
    #[inline]
    pub(crate) fn uv_footprint_of(&self, uv: &[Vec2; 3], q: Vec3) -> UvFootprint {
        let d = q.element_sum();
        let mix = |w: Vec3| uv[0] * w.x + uv[1] * w.y + uv[2] * w.z;
        let at = mix(q) / d;
        let grad = |g: Vec3| (mix(g) - at * g.element_sum()) / d;
        UvFootprint {
            uv: at,
            duv_dx: grad(self.dx),
            duv_dy: grad(self.dy),
        }
    }
}
