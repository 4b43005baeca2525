//! Texture footprints in the ray tracer: ray differentials (Igehy, "Tracing
//! Ray Differentials", 1999), simplified.
//!
//! Produced by the tracer's camera loop (a primary ray's neighbours one
//! pixel to the right and one pixel down) and carried along reflection and
//! refraction rays; consumed by shading, which turns them into the
//! screen-space uv derivatives a mip-mapped lookup needs
//! ([`crate::scene::UvFootprint`]).
//!
//! A camera ray's origin and direction are affine functions of the window
//! position for every projection (the near- and far-plane points are), so
//! a neighbour minus the ray is exactly the ray's derivative per pixel.
//! At a hit at `t` on a surface with normal `n`, Igehy's transfer moves
//! the hit by `∂p = ∂o + t ∂d + ∂t d` with `∂t = −n·(∂o + t ∂d) / n·d`
//! (the hit stays on the tangent plane); the surface's uv at `p + ∂p`
//! minus the uv at `p` is the uv derivative, exact for triangles and
//! planes (their uv is affine in the point). For primary rays this is
//! the twin of the rasterizer's analytic derivatives. Secondary rays reflect and refract
//! their neighbours about the same normal (the flat-surface case of
//! Igehy's transfer: the change of the normal across the footprint is
//! ignored, so curved mirrors keep the footprint of a flat one).

use glam::{Vec2, Vec3};

use super::Ray;
use crate::scene::UvFootprint;

/// The two neighbour rays of a ray: one pixel along x and one along y.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayDiff {
    /// The ray through the next pixel to the right.
    pub dx: Ray,
    /// The ray through the next pixel down.
    pub dy: Ray,
}

/// The hit `main.at(t)` on the plane of normal `n`, moved by the
/// derivative towards `neighbour` (the transfer in the module docs).
fn transfer(main: &Ray, t: f32, n: Vec3, neighbour: &Ray) -> Option<Vec3> {
    let denom = n.dot(main.direction);
    let d_o = neighbour.origin - main.origin;
    let d_d = neighbour.direction - main.direction;
    let d_t = -n.dot(d_o + t * d_d) / denom;
    let q = main.at(t) + d_o + t * d_d + d_t * main.direction;
    (denom != 0.0 && q.is_finite()).then_some(q)
}

/// Refraction of unit `d` through unit `n` (facing `d`'s side) with
/// `η = n1 / n2`; `None` at total internal reflection.
pub fn refract(d: Vec3, n: Vec3, eta: f32) -> Option<Vec3> {
    let cos_i = -d.dot(n);
    let k = 1.0 - eta * eta * (1.0 - cos_i * cos_i);
    (k >= 0.0).then(|| eta * d + (eta * cos_i - k.sqrt()) * n)
}

impl RayDiff {
    /// The hit `main.at(t)` (normal `n`) moved one pixel along x and
    /// along y, on its tangent plane; `None` when `main` runs parallel to
    /// the plane.
    pub fn meet(&self, main: &Ray, t: f32, n: Vec3) -> Option<(Vec3, Vec3)> {
        Some((
            transfer(main, t, n, &self.dx)?,
            transfer(main, t, n, &self.dy)?,
        ))
    }

    /// The neighbours after a mirror reflection about `n`, leaving the
    /// points `at` (from [`RayDiff::meet`]).
    pub fn reflected(&self, at: (Vec3, Vec3), n: Vec3) -> RayDiff {
        let r = |d: Vec3| {
            let d = d.normalize_or(Vec3::Z);
            d - 2.0 * d.dot(n) * n
        };
        RayDiff {
            dx: Ray::new(at.0, r(self.dx.direction)),
            dy: Ray::new(at.1, r(self.dy.direction)),
        }
    }

    /// The neighbours after refraction through `n` with `η = n1 / n2`;
    /// `None` when one of them is totally reflected.
    pub fn refracted(&self, at: (Vec3, Vec3), n: Vec3, eta: f32) -> Option<RayDiff> {
        let r = |d: Vec3| refract(d.normalize_or(Vec3::Z), n, eta);
        Some(RayDiff {
            dx: Ray::new(at.0, r(self.dx.direction)?),
            dy: Ray::new(at.1, r(self.dy.direction)?),
        })
    }
}

/// The texture coordinates at point `p` of the plane of a triangle with
/// `corners` and corner `uvs`: its barycentric weights (extended beyond
/// the triangle, so a footprint may reach past an edge) applied to the uvs.
/// A degenerate triangle gives the first corner's uv.
pub fn triangle_uv(corners: [Vec3; 3], uvs: [Vec2; 3], p: Vec3) -> Vec2 {
    let (e1, e2, w) = (
        corners[1] - corners[0],
        corners[2] - corners[0],
        p - corners[0],
    );
    let (d00, d01, d11) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
    let (d20, d21) = (w.dot(e1), w.dot(e2));
    let den = d00 * d11 - d01 * d01;
    if den.abs() <= f32::MIN_POSITIVE || !den.is_finite() {
        return uvs[0];
    }
    let b1 = (d11 * d20 - d01 * d21) / den;
    let b2 = (d00 * d21 - d01 * d20) / den;
    uvs[0] * (1.0 - b1 - b2) + uvs[1] * b1 + uvs[2] * b2
}

/// The footprint from the uv at the hit and at the neighbours' points. With
/// `seam_u`, differences of `u` are taken the short way round (the sphere's
/// longitude jumps from 1 to 0 across its seam).
pub fn footprint(uv: Vec2, at_x: Vec2, at_y: Vec2, seam_u: bool) -> UvFootprint {
    let diff = |q: Vec2| {
        let mut d = q - uv;
        if seam_u {
            d.x -= d.x.round();
        }
        if d.is_finite() {
            d
        } else {
            Vec2::ZERO
        }
    };
    UvFootprint {
        uv,
        duv_dx: diff(at_x),
        duv_dy: diff(at_y),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn triangle_uv_is_affine_and_extends_past_the_edges() {
        let c = [Vec3::ZERO, Vec3::X * 2.0, Vec3::Z * 4.0];
        let uv = [
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 1.0),
        ];
        assert!(
            (triangle_uv(c, uv, Vec3::new(1.0, 0.0, 1.0)) - Vec2::new(0.5, 0.25)).length() < 1e-6
        );
        // Outside the triangle: the same affine map.
        assert!(
            (triangle_uv(c, uv, Vec3::new(4.0, 0.0, 8.0)) - Vec2::new(2.0, 2.0)).length() < 1e-5
        );
        // Off the plane: the projection onto it.
        assert!(
            (triangle_uv(c, uv, Vec3::new(1.0, 3.0, 1.0)) - Vec2::new(0.5, 0.25)).length() < 1e-6
        );
    }

    #[test]
    fn neighbours_meet_the_tangent_plane_and_reflect() {
        // The main ray straight down onto y = 0, hitting at t = 1.
        let main = Ray::new(Vec3::Y, -Vec3::Y);
        let d = RayDiff {
            dx: Ray::new(Vec3::new(0.1, 1.0, 0.0), Vec3::new(0.0, -1.0, 0.0)),
            dy: Ray::new(Vec3::new(0.0, 1.0, 0.1), Vec3::new(1.0, -1.0, 0.0)),
        };
        let (px, py) = d.meet(&main, 1.0, Vec3::Y).unwrap();
        assert!((px - Vec3::new(0.1, 0.0, 0.0)).length() < 1e-6);
        assert!((py - Vec3::new(1.0, 0.0, 0.1)).length() < 1e-6);
        // At a slant the transfer is the linearisation, not the neighbour's
        // own hit: ray (0,1,0) + t (1,−1,0) hits at t = 1; a neighbour with
        // ∂d = (0.5, 0, 0) moves the hit by t ∂d = (0.5, 0, 0) (its own hit
        // would be at x = 1.5 too, for a plane the two agree to first order).
        let slant = Ray::new(Vec3::Y, Vec3::new(1.0, -1.0, 0.0));
        let n = RayDiff {
            dx: Ray::new(Vec3::Y, Vec3::new(1.5, -1.0, 0.0)),
            dy: Ray::new(Vec3::Y, Vec3::new(1.0, -1.0, 0.5)),
        };
        let (qx, qy) = n.meet(&slant, 1.0, Vec3::Y).unwrap();
        assert!((qx - Vec3::new(1.5, 0.0, 0.0)).length() < 1e-6);
        assert!((qy - Vec3::new(1.0, 0.0, 0.5)).length() < 1e-6);
        let r = d.reflected((px, py), Vec3::Y);
        assert!((r.dx.direction - Vec3::Y).length() < 1e-6);
        assert!((r.dy.direction - Vec3::new(1.0, 1.0, 0.0).normalize()).length() < 1e-6);
        // Parallel to the plane: no footprint.
        assert!(d.meet(&Ray::new(Vec3::Y, Vec3::X), 1.0, Vec3::Y).is_none());
        // Snell: straight through at normal incidence, none beyond the critical angle.
        assert_eq!(refract(-Vec3::Y, Vec3::Y, 1.5), Some(-Vec3::Y));
        assert!(refract(Vec3::new(0.9, -0.1, 0.0).normalize(), Vec3::Y, 1.5).is_none());
    }

    #[test]
    fn footprint_takes_the_seam_the_short_way() {
        let f = footprint(
            Vec2::new(0.99, 0.5),
            Vec2::new(0.01, 0.5),
            Vec2::new(0.99, 0.52),
            true,
        );
        assert!(
            (f.duv_dx - Vec2::new(0.02, 0.0)).length() < 1e-5,
            "{:?}",
            f.duv_dx
        );
        assert!((f.duv_dy - Vec2::new(0.0, 0.02)).length() < 1e-5);
        let g = footprint(
            Vec2::new(0.99, 0.5),
            Vec2::new(0.01, 0.5),
            Vec2::ZERO,
            false,
        );
        assert!((g.duv_dx.x + 0.98).abs() < 1e-5);
    }
}
