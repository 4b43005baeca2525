//! Camera rays: one per pixel sample, through the same pixel centres the
//! rasterizer samples (notes: "Ray Tracing": "send out a ray for each
//! pixel"; "Finite aperture models ... real cameras").
//!
//! Consumes a [`Camera`] and an image size; produces world-space rays for the
//! ray tracer. Rays are made by unprojecting the pixel's point on the near
//! and far planes through the inverse of `clip_from_world` (in f64), so every
//! projection the rasterizer has, oblique included, gets its rays from the
//! same matrix, and a ray hit at parameter `t` lies between the near
//! (`t = 0`) and far (`t = 1`) planes exactly where the rasterizer's
//! frustum does. Perspective rays all pass through the centre of projection;
//! parallel projections give parallel rays.

use glam::{DMat4, DVec3, DVec4};

use super::Ray;
use crate::camera::Camera;

/// Generates camera rays for a `width × height` image.
#[derive(Clone, Debug)]
pub struct CameraRays {
    world_from_clip: DMat4,
    width: f64,
    height: f64,
    /// The thin lens: aperture radius and focus distance, perspective only.
    lens: Option<(f64, f64)>,
    eye: DVec3,
    u: DVec3,
    v: DVec3,
    n: DVec3,
}

impl CameraRays {
    /// The rays of `camera` for an image of the given size.
    pub fn new(camera: &Camera, width: u32, height: u32) -> CameraRays {
        let view = &camera.view;
        CameraRays {
            world_from_clip: camera.clip_from_world().as_dmat4().inverse(),
            width: width as f64,
            height: height as f64,
            lens: None,
            eye: view.eye.as_dvec3(),
            u: view.u.as_dvec3(),
            v: view.v.as_dvec3(),
            n: view.n.as_dvec3(),
        }
    }

    /// A thin-lens camera: rays leave a disc of radius `aperture` around the
    /// eye (in the u–v plane) and meet at the plane `focus_distance` in front
    /// of it, so only that plane is sharp. Ignored by parallel projections'
    /// callers (the CLI refuses the combination).
    pub fn with_lens(mut self, aperture: f32, focus_distance: f32) -> CameraRays {
        self.lens = Some((aperture as f64, focus_distance as f64));
        self
    }

    /// The world point of window position (x, y) (pixels, y down) at NDC
    /// depth `z`.
    fn unproject(&self, x: f64, y: f64, z: f64) -> DVec3 {
        let ndc = DVec4::new(
            2.0 * x / self.width - 1.0,
            1.0 - 2.0 * y / self.height,
            z,
            1.0,
        );
        let p = self.world_from_clip * ndc;
        p.truncate() / p.w
    }

    /// The ray through window position (x, y), e.g. (i + 0.5, j + 0.5) for
    /// the centre of pixel (i, j). It starts on the near plane and reaches
    /// the far plane at `t = 1`. `lens_sample` in [0, 1)² picks the point on
    /// the lens of a thin-lens camera (ignored otherwise).
    pub fn ray(&self, x: f32, y: f32, lens_sample: (f32, f32)) -> Ray {
        let near = self.unproject(x as f64, y as f64, -1.0);
        let far = self.unproject(x as f64, y as f64, 1.0);
        let Some((aperture, focus)) = self.lens.filter(|l| l.0 > 0.0) else {
            return Ray::new(near.as_vec3(), (far - near).as_vec3());
        };
        // The point this pixel sees in focus, on the plane at `focus` along −n.
        let dir = (far - self.eye).normalize();
        let focus_point = self.eye + dir * (focus / dir.dot(-self.n));
        // A point on the lens disc (concentric mapping keeps strata even).
        let (dx, dy) = concentric_disc(lens_sample.0 as f64, lens_sample.1 as f64);
        let origin = self.eye + (self.u * dx + self.v * dy) * aperture;
        // Start on the near plane as the pinhole rays do.
        let d = focus_point - origin;
        let near_dist = (near - self.eye).dot(-self.n);
        let start = origin + d * (near_dist / d.dot(-self.n));
        let far_dist = (far - self.eye).dot(-self.n);
        let end = origin + d * (far_dist / d.dot(-self.n));
        Ray::new(start.as_vec3(), (end - start).as_vec3())
    }
}

/// The rays through the pixel centres of a pinhole camera (no lens), the
/// same bits as [`CameraRays::ray`] gives for `(x + 0.5, y + 0.5)`, made
/// with the unprojection's per-column and per-row products computed once
/// per frame: `world_from_clip · (ndc_x, ndc_y, ∓1, 1)` sums its columns
/// in the order glam's `mul_vec4` does (x, y, z, w terms), and the z and w
/// terms are the matrix's columns exactly (times ∓1 and 1), so only the
/// sums and the divides are left per ray.
#[derive(Clone, Debug)]
pub(crate) struct CentreRays {
    /// `x_axis · ndc_x` of each column's centre, one more column at the end.
    cols: Vec<DVec4>,
    /// `y_axis · ndc_y` of each row's centre, one more row at the end.
    rows: Vec<DVec4>,
    z_axis: DVec4,
    w_axis: DVec4,
}

impl CentreRays {
    /// The ray through the centre of pixel (x, y), for `x ≤ width` and
    /// `y ≤ height` (one past the edge for ray differentials).
    #[inline]
    pub(crate) fn ray(&self, x: usize, y: usize) -> Ray {
        let xy = self.cols[x] + self.rows[y];
        let near = (xy + self.z_axis * -1.0) + self.w_axis * 1.0;
        let far = (xy + self.z_axis * 1.0) + self.w_axis * 1.0;
        let near = near.truncate() / near.w;
        let far = far.truncate() / far.w;
        Ray::new(near.as_vec3(), (far - near).as_vec3())
    }
}

impl CameraRays {
    /// The pixel-centre rays of this camera ([`CentreRays`]); `None` with
    /// a lens.
    pub(crate) fn centres(&self) -> Option<CentreRays> {
        if self.lens.is_some_and(|l| l.0 > 0.0) {
            return None;
        }
        let m = &self.world_from_clip;
        let centre = |i: usize| (i as f32 + 0.5) as f64;
        let (w, h) = (self.width as usize, self.height as usize);
        Some(CentreRays {
            cols: (0..=w)
                .map(|x| m.x_axis * (2.0 * centre(x) / self.width - 1.0))
                .collect(),
            rows: (0..=h)
                .map(|y| m.y_axis * (1.0 - 2.0 * centre(y) / self.height))
                .collect(),
            z_axis: m.z_axis,
            w_axis: m.w_axis,
        })
    }
}

/// Shirley and Chiu's concentric map of the unit square onto the unit disc.
fn concentric_disc(a: f64, b: f64) -> (f64, f64) {
    let (x, y) = (2.0 * a - 1.0, 2.0 * b - 1.0);
    if x == 0.0 && y == 0.0 {
        return (0.0, 0.0);
    }
    let q = std::f64::consts::FRAC_PI_4;
    let (r, theta) = if x.abs() > y.abs() {
        (x, q * (y / x))
    } else {
        (y, 2.0 * q - q * (x / y))
    };
    (r * theta.cos(), r * theta.sin())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::{ProjectionKind, Viewport};
    use glam::Vec3;

    /// The per-frame tables give the bits `ray` gives, for every
    /// projection, at pixel centres and one past the edges.
    #[test]
    fn centre_rays_are_the_rays_through_pixel_centres() {
        for cam in cameras() {
            let (w, h) = (37u32, 23u32);
            let rays = CameraRays::new(&cam, w, h);
            let centres = rays.centres().expect("a pinhole camera");
            for y in 0..=h as usize {
                for x in 0..=w as usize {
                    let a = rays.ray(x as f32 + 0.5, y as f32 + 0.5, (0.5, 0.5));
                    let b = centres.ray(x, y);
                    assert_eq!(
                        (a.origin.to_array(), a.direction.to_array()),
                        (b.origin.to_array(), b.direction.to_array()),
                        "{:?} pixel ({x}, {y})",
                        cam.projection
                    );
                }
            }
        }
        let cam = &cameras()[0];
        assert!(CameraRays::new(cam, 4, 4)
            .with_lens(0.1, 2.0)
            .centres()
            .is_none());
    }

    fn cameras() -> Vec<Camera> {
        [
            ProjectionKind::Perspective,
            ProjectionKind::Orthographic,
            ProjectionKind::Cavalier,
            ProjectionKind::Cabinet,
            ProjectionKind::Isometric,
        ]
        .into_iter()
        .map(|k| {
            Camera::frame_sphere(
                Vec3::new(0.5, 0.2, -0.3),
                2.0,
                Vec3::new(0.3, 0.5, 1.0),
                Vec3::Y,
                k,
                0.8,
                1.5,
            )
            .unwrap()
        })
        .collect()
    }

    #[test]
    fn rays_project_back_to_their_pixel() {
        for cam in cameras() {
            let rays = CameraRays::new(&cam, 150, 100);
            let to_window = |p: Vec3| {
                let ndc = cam.clip_from_world().project_point3(p);
                Viewport::full(150, 100)
                    .window_from_ndc()
                    .transform_point3(ndc)
            };
            for (x, y) in [(0.5f32, 0.5f32), (75.5, 50.5), (149.5, 3.5), (10.25, 99.75)] {
                let r = rays.ray(x, y, (0.5, 0.5));
                for t in [0.0, 0.3, 1.0] {
                    let w = to_window(r.at(t));
                    assert!(
                        (w.x - x).abs() < 1e-3 && (w.y - y).abs() < 1e-3,
                        "{:?} t={t}: {w}",
                        cam.projection
                    );
                }
                // t = 0 is the near plane, t = 1 the far plane (window z 0 and 1).
                assert!(to_window(r.at(0.0)).z.abs() < 1e-4);
                assert!((to_window(r.at(1.0)).z - 1.0).abs() < 1e-4);
            }
        }
    }

    #[test]
    fn perspective_rays_meet_at_the_eye_and_parallel_ones_are_parallel() {
        let cams = cameras();
        let persp = CameraRays::new(&cams[0], 64, 64);
        let eye = cams[0].view.eye;
        for (x, y) in [(3.5, 60.5), (32.0, 32.0), (63.5, 0.5)] {
            let r = persp.ray(x, y, (0.5, 0.5));
            // Extended backwards, the ray passes through the eye.
            let to_eye = eye - r.origin;
            let off = to_eye - r.direction.normalize() * to_eye.dot(r.direction.normalize());
            assert!(off.length() < 1e-4 * to_eye.length(), "{off}");
        }
        for cam in &cams[1..] {
            let rays = CameraRays::new(cam, 64, 64);
            let a = rays.ray(0.5, 0.5, (0.5, 0.5)).direction.normalize();
            let b = rays.ray(63.5, 40.5, (0.5, 0.5)).direction.normalize();
            assert!((a - b).length() < 1e-5, "{:?}", cam.projection);
        }
    }

    #[test]
    fn a_thin_lens_keeps_the_focus_plane_sharp() {
        let cam = &cameras()[0];
        let focus = 5.0;
        let rays = CameraRays::new(cam, 64, 64).with_lens(0.2, focus);
        let meet = |s: (f32, f32)| {
            let r = rays.ray(20.5, 30.5, s);
            // Where the ray crosses the focus plane.
            let d = -cam.view.n;
            let t = (focus - (r.origin - cam.view.eye).dot(d)) / r.direction.dot(d);
            r.at(t)
        };
        let a = meet((0.1, 0.9));
        let b = meet((0.8, 0.2));
        assert!((a - b).length() < 1e-4, "{a} vs {b}");
        // And the origins differ: the lens has an extent.
        assert!(
            (rays.ray(20.5, 30.5, (0.1, 0.9)).origin - rays.ray(20.5, 30.5, (0.8, 0.2)).origin)
                .length()
                > 0.01
        );
    }
}
