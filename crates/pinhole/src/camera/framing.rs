//! A camera: a view and a projection, with constructors that frame a
//! bounding sphere or take the user's explicit eye and target.
//!
//! Produced by the CLI and scene loaders (from a scene's bounds or a camera
//! description); consumed by the renderers through
//! [`Camera::clip_from_world`] and, for rays, [`Camera::view`].

use glam::{Mat4, Vec3};

use super::projection::Projection;
use super::view::{View, ISOMETRIC_DIRECTION};
use crate::error::{Error, Result};

/// Margin kept around a framed sphere: it fills at most 1/1.1 of the view.
const FRAME_MARGIN: f32 = 1.1;
/// Near and far planes sit this many radii from the sphere centre, so the
/// sphere never touches them.
const DEPTH_MARGIN: f32 = 1.05;
/// The near plane is never closer than this fraction of the eye distance,
/// which bounds the depth precision lost to a tiny near/far ratio.
const MIN_NEAR_FRACTION: f32 = 1e-3;

/// Which kind of projection a camera constructor builds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ProjectionKind {
    /// Symmetric perspective with the given vertical field of view.
    #[default]
    Perspective,
    /// Orthographic along the view direction.
    Orthographic,
    /// Oblique, projectors at 45°, depth kept ([`Projection::cavalier`]).
    Cavalier,
    /// Oblique, projectors at atan 2 ≈ 63.4°, depth halved
    /// ([`Projection::cabinet`]).
    Cabinet,
    /// Orthographic along a (±1, ±1, ±1) diagonal ([`ISOMETRIC_DIRECTION`]).
    Isometric,
}

crate::named_words!(
    ProjectionKind,
    "projection",
    [
        ("perspective", ProjectionKind::Perspective),
        ("orthographic", ProjectionKind::Orthographic),
        ("cavalier", ProjectionKind::Cavalier),
        ("cabinet", ProjectionKind::Cabinet),
        ("isometric", ProjectionKind::Isometric),
    ]
);

/// A complete camera: where it is ([`View`]) and how it projects
/// ([`Projection`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// The view reference frame (eye and u, v, n axes).
    pub view: View,
    /// The projection from view to clip coordinates.
    pub projection: Projection,
}

/// Check a value is positive and finite, naming it.
fn positive(what: &str, x: f32) -> Result<()> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(format!(
            "{what} must be positive and finite (got {x})"
        )))
    }
}

/// Check a vertical field of view lies in (0, π).
fn check_fovy(fovy: f32) -> Result<()> {
    if fovy.is_finite() && fovy > 0.0 && fovy < std::f32::consts::PI {
        Ok(())
    } else {
        Err(Error::invalid(format!(
            "vertical field of view must lie strictly between 0 and 180 degrees (got {:.4}°)",
            fovy.to_degrees()
        )))
    }
}

/// The oblique shear coefficients `(a, b)` of a kind (zero for orthographic
/// kinds): a view-space point at depth d behind the projection plane moves
/// by `d·(a, b)` in the image.
fn shear_of(kind: ProjectionKind) -> (f32, f32) {
    let scale = match kind {
        ProjectionKind::Cavalier => 1.0,
        ProjectionKind::Cabinet => 0.5,
        _ => return (0.0, 0.0),
    };
    let (s, c) = super::projection::OBLIQUE_RECEDING_ANGLE.sin_cos();
    (scale * c, scale * s)
}

/// Build the parallel projection of `kind` with half extents `half_w`,
/// `half_h` around the view axis and the projection plane `z_ref` away.
fn parallel(
    kind: ProjectionKind,
    half_w: f32,
    half_h: f32,
    near: f32,
    far: f32,
    z_ref: f32,
) -> Result<Projection> {
    let (l, r, b, t) = (-half_w, half_w, -half_h, half_h);
    match kind {
        ProjectionKind::Cavalier => Projection::cavalier(l, r, b, t, near, far, z_ref),
        ProjectionKind::Cabinet => Projection::cabinet(l, r, b, t, near, far, z_ref),
        _ => Projection::orthographic(l, r, b, t, near, far),
    }
}

impl Camera {
    /// A camera from a view and a projection, validating the projection.
    pub fn new(view: View, projection: Projection) -> Result<Camera> {
        projection.validate()?;
        Ok(Camera { view, projection })
    }

    /// clip ← world: `clip_from_view · view_from_world`.
    pub fn clip_from_world(&self) -> Mat4 {
        self.projection.clip_from_view() * self.view.view_from_world()
    }

    /// A camera that frames the sphere (`center`, `radius`), seen from the
    /// direction `direction_to_eye` (from the centre toward the eye), with
    /// `up` up in the image.
    ///
    /// The eye is placed where the sphere, grown by a 10 % margin, just
    /// fits the narrower of the vertical field of view `fovy` and the
    /// horizontal one `2·atan(aspect·tan(fovy/2))`; near and far sit 1.05
    /// radii in front of and behind the centre (near at least 1/1000 of the
    /// eye distance). Parallel kinds use the same eye and planes and size
    /// the box to the sphere's image with the margin (for the oblique kinds
    /// the sheared image of the sphere, an ellipse, is larger), with the
    /// projection plane through the centre so the sphere stays centred.
    /// [`ProjectionKind::Isometric`] ignores `direction_to_eye` and looks
    /// from [`ISOMETRIC_DIRECTION`].
    ///
    /// Errors when the radius is zero, negative or not finite, the centre
    /// not finite, `fovy` outside (0, π), `aspect` not positive, or the
    /// direction or `up` unusable (see [`View::look_along`]).
    pub fn frame_sphere(
        center: Vec3,
        radius: f32,
        direction_to_eye: Vec3,
        up: Vec3,
        kind: ProjectionKind,
        fovy: f32,
        aspect: f32,
    ) -> Result<Camera> {
        if !center.is_finite() {
            return Err(Error::invalid(format!(
                "framed sphere centre {center} is not finite"
            )));
        }
        positive("framed sphere radius", radius)?;
        check_fovy(fovy)?;
        positive("aspect ratio", aspect)?;
        let to_eye = if kind == ProjectionKind::Isometric {
            ISOMETRIC_DIRECTION
        } else {
            if !direction_to_eye.is_finite() {
                return Err(Error::invalid(format!(
                    "direction to the eye {direction_to_eye} is not finite"
                )));
            }
            direction_to_eye
                .try_normalize()
                .ok_or_else(|| Error::invalid("direction to the eye is the zero vector"))?
        };

        // Fit the grown sphere to the narrower half-angle: a sphere of
        // radius R at distance d is inside a side plane at half-angle α
        // exactly when d·sin α ≥ R.
        let tan_v = (0.5 * fovy).tan();
        let half = tan_v.min(aspect * tan_v).atan();
        let distance = FRAME_MARGIN * radius / half.sin();
        let eye = center + to_eye * distance;
        let view = View::look_along(eye, -to_eye, up)?;
        let near = (distance - DEPTH_MARGIN * radius).max(distance * MIN_NEAR_FRACTION);
        let far = distance + DEPTH_MARGIN * radius;
        if !(distance.is_finite() && far > near) {
            return Err(Error::invalid(format!(
                "cannot frame a sphere of radius {radius}: the camera distance overflows"
            )));
        }

        let projection = match kind {
            ProjectionKind::Perspective => Projection::perspective_fovy(fovy, aspect, near, far)?,
            _ => {
                // The image of the sphere under the shear x' = x + a·d,
                // y' = y + b·d reaches r·√(1 + a²) across and r·√(1 + b²) up.
                let (a, b) = shear_of(kind);
                let need_w = FRAME_MARGIN * radius * (1.0 + a * a).sqrt();
                let need_h = FRAME_MARGIN * radius * (1.0 + b * b).sqrt();
                let half_h = need_h.max(need_w / aspect);
                parallel(kind, half_h * aspect, half_h, near, far, distance)?
            }
        };
        Camera { view, projection }.checked()
    }

    /// A camera the user placed explicitly: eye, target, up, and the
    /// projection's parameters.
    ///
    /// Perspective uses `fovy`, `aspect`, `near`, `far` as given. Parallel
    /// kinds size the box so that a vertical extent `2·d·tan(fovy/2)` is
    /// visible at the target distance `d` (the same framing a perspective
    /// camera has at the target), `aspect` times that across; the oblique
    /// projection plane is the one through the target (`z_ref = d`).
    /// [`ProjectionKind::Isometric`] keeps the target and the distance but
    /// moves the eye onto the (±1, ±1, ±1) diagonal in the octant of
    /// `eye − target` (a zero component counts as +), since an isometric
    /// view is defined by that direction.
    ///
    /// Errors when any input is not finite, `eye == target`, `up` is zero or
    /// parallel to the look direction, `fovy` is outside (0, π), `aspect` is
    /// not positive, or `near`/`far` are not a valid pair for the kind.
    #[allow(clippy::too_many_arguments)] // mirrors a camera description: eye, target, up, kind, lens
    pub fn from_parts(
        eye: Vec3,
        target: Vec3,
        up: Vec3,
        kind: ProjectionKind,
        fovy: f32,
        aspect: f32,
        near: f32,
        far: f32,
    ) -> Result<Camera> {
        check_fovy(fovy)?;
        positive("aspect ratio", aspect)?;
        let mut view = View::look_at(eye, target, up)?;
        let distance = (target - eye).length();
        if kind == ProjectionKind::Isometric {
            let offset = eye - target;
            let sign = |x: f32| if x < 0.0 { -1.0 } else { 1.0 };
            let diagonal = Vec3::new(sign(offset.x), sign(offset.y), sign(offset.z)).normalize();
            view = View::look_at(target + diagonal * distance, target, up)?;
        }
        let projection = match kind {
            ProjectionKind::Perspective => Projection::perspective_fovy(fovy, aspect, near, far)?,
            _ => {
                let half_h = distance * (0.5 * fovy).tan();
                parallel(kind, half_h * aspect, half_h, near, far, distance)?
            }
        };
        Camera { view, projection }.checked()
    }

    /// Reject a camera whose matrix overflows f32 (scenes near ±3·10³⁸).
    fn checked(self) -> Result<Camera> {
        if self.clip_from_world().is_finite() {
            Ok(self)
        } else {
            Err(Error::invalid(
                "camera is too large for f32: its clip-from-world matrix overflows",
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::transform::transform_point_homogeneous;
    use std::f32::consts::FRAC_PI_2;

    const KINDS: [ProjectionKind; 5] = [
        ProjectionKind::Perspective,
        ProjectionKind::Orthographic,
        ProjectionKind::Cavalier,
        ProjectionKind::Cabinet,
        ProjectionKind::Isometric,
    ];

    /// Points spread over the sphere (a latitude/longitude grid plus poles).
    fn sphere_points(center: Vec3, radius: f32) -> Vec<Vec3> {
        let mut pts = vec![center + Vec3::Y * radius, center - Vec3::Y * radius];
        for i in 1..40 {
            let theta = std::f32::consts::PI * i as f32 / 40.0;
            for j in 0..80 {
                let phi = std::f32::consts::TAU * j as f32 / 80.0;
                let d = Vec3::new(
                    theta.sin() * phi.cos(),
                    theta.cos(),
                    theta.sin() * phi.sin(),
                );
                pts.push(center + d * radius);
            }
        }
        pts
    }

    #[test]
    fn framed_sphere_fits_the_canonical_volume() {
        let center = Vec3::new(3.0, -1.0, 2.0);
        let radius = 2.5;
        for kind in KINDS {
            for (fovy, aspect) in [(0.8f32, 1.0f32), (1.0, 2.0), (1.2, 0.5)] {
                let cam = Camera::frame_sphere(
                    center,
                    radius,
                    Vec3::new(1.0, 0.5, 2.0),
                    Vec3::Y,
                    kind,
                    fovy,
                    aspect,
                )
                .unwrap();
                let m = cam.clip_from_world();
                let mut extent = Vec3::ZERO;
                for p in sphere_points(center, radius) {
                    let q = transform_point_homogeneous(&m, p).unwrap();
                    extent = extent.max(q.abs());
                }
                // Inside, with the 10 % margin, and tight on x or y.
                let fill = extent.x.max(extent.y);
                assert!(
                    extent.max_element() < 1.0,
                    "{kind:?} {fovy} {aspect}: {extent}"
                );
                assert!(
                    fill < 0.95 && fill > 0.8,
                    "{kind:?} {fovy} {aspect}: {extent}"
                );
                // The centre projects to the middle of the image.
                let c = transform_point_homogeneous(&m, center).unwrap();
                assert!(c.truncate().abs().max_element() < 1e-4, "{kind:?}: {c}");
            }
        }
    }

    #[test]
    fn isometric_framing_ignores_the_direction() {
        let cam = Camera::frame_sphere(
            Vec3::ZERO,
            1.0,
            Vec3::ZERO,
            Vec3::Y,
            ProjectionKind::Isometric,
            1.0,
            1.0,
        )
        .unwrap();
        assert!(cam.view.n.abs_diff_eq(ISOMETRIC_DIRECTION, 1e-6));
        assert!(!cam.projection.is_perspective());
    }

    #[test]
    fn framing_near_and_far_are_tight() {
        let cam = Camera::frame_sphere(
            Vec3::ZERO,
            1.0,
            Vec3::Z,
            Vec3::Y,
            ProjectionKind::Perspective,
            FRAC_PI_2,
            1.0,
        )
        .unwrap();
        let d = cam.view.eye.length();
        assert!((d - 1.1 / (FRAC_PI_2 * 0.5).sin()).abs() < 1e-5, "{d}");
        assert!((cam.projection.near() - (d - 1.05)).abs() < 1e-5);
        assert!((cam.projection.far() - (d + 1.05)).abs() < 1e-5);
    }

    #[test]
    fn clip_from_world_composes_right_to_left() {
        let cam = Camera::from_parts(
            Vec3::new(0.0, 2.0, 8.0),
            Vec3::ZERO,
            Vec3::Y,
            ProjectionKind::Perspective,
            1.0,
            1.5,
            0.1,
            50.0,
        )
        .unwrap();
        let glam_m = Mat4::perspective_rh_gl(1.0, 1.5, 0.1, 50.0)
            * Mat4::look_at_rh(Vec3::new(0.0, 2.0, 8.0), Vec3::ZERO, Vec3::Y);
        assert!(cam.clip_from_world().abs_diff_eq(glam_m, 1e-5));
    }

    #[test]
    fn parallel_parts_show_the_perspective_extent_at_the_target() {
        let (fovy, aspect) = (0.9f32, 1.5f32);
        let eye = Vec3::new(0.0, 0.0, 10.0);
        for kind in KINDS {
            let cam = Camera::from_parts(eye, Vec3::ZERO, Vec3::Y, kind, fovy, aspect, 0.5, 30.0)
                .unwrap();
            let half_h = 10.0 * (0.5 * fovy).tan();
            let m = cam.clip_from_world();
            // Points on the target plane at the top and right edges of the
            // visible extent land on NDC 1 (the oblique plane is fixed).
            let to_target = cam.view.world_from_view();
            let top = to_target.transform_point3(Vec3::new(0.0, half_h, -10.0));
            let right = to_target.transform_point3(Vec3::new(half_h * aspect, 0.0, -10.0));
            let t = transform_point_homogeneous(&m, top).unwrap();
            let r = transform_point_homogeneous(&m, right).unwrap();
            assert!(
                (t.y - 1.0).abs() < 1e-4 && (r.x - 1.0).abs() < 1e-4,
                "{kind:?}: {t} {r}"
            );
            if kind == ProjectionKind::Isometric {
                assert!((cam.view.eye.length() - 10.0).abs() < 1e-4);
                assert!(cam.view.n.abs_diff_eq(ISOMETRIC_DIRECTION, 1e-6));
            } else {
                assert_eq!(cam.view.eye, eye);
            }
        }
        // The isometric octant follows the eye.
        let cam = Camera::from_parts(
            Vec3::new(-3.0, 4.0, -5.0),
            Vec3::ZERO,
            Vec3::Y,
            ProjectionKind::Isometric,
            1.0,
            1.0,
            0.1,
            20.0,
        )
        .unwrap();
        let want = Vec3::new(-1.0, 1.0, -1.0).normalize();
        assert!(cam.view.n.abs_diff_eq(want, 1e-6), "{}", cam.view.n);
    }

    #[test]
    fn every_camera_error_case_fails() {
        let f = |c, r, d, u, k, fov, a| Camera::frame_sphere(c, r, d, u, k, fov, a);
        let p = ProjectionKind::Perspective;
        let bad_frames = [
            f(Vec3::ZERO, 0.0, Vec3::Z, Vec3::Y, p, 1.0, 1.0),
            f(Vec3::ZERO, -1.0, Vec3::Z, Vec3::Y, p, 1.0, 1.0),
            f(Vec3::ZERO, f32::NAN, Vec3::Z, Vec3::Y, p, 1.0, 1.0),
            f(Vec3::ZERO, f32::INFINITY, Vec3::Z, Vec3::Y, p, 1.0, 1.0),
            f(Vec3::NAN, 1.0, Vec3::Z, Vec3::Y, p, 1.0, 1.0),
            f(Vec3::ZERO, 1.0, Vec3::ZERO, Vec3::Y, p, 1.0, 1.0),
            f(
                Vec3::ZERO,
                1.0,
                Vec3::new(f32::NAN, 0.0, 1.0),
                Vec3::Y,
                p,
                1.0,
                1.0,
            ),
            f(Vec3::ZERO, 1.0, Vec3::Z, Vec3::ZERO, p, 1.0, 1.0),
            f(Vec3::ZERO, 1.0, Vec3::Y, Vec3::Y, p, 1.0, 1.0),
            f(Vec3::ZERO, 1.0, Vec3::Z, Vec3::Y, p, 0.0, 1.0),
            f(Vec3::ZERO, 1.0, Vec3::Z, Vec3::Y, p, 3.2, 1.0),
            f(Vec3::ZERO, 1.0, Vec3::Z, Vec3::Y, p, 1.0, 0.0),
            f(Vec3::ZERO, 1.0, Vec3::Z, Vec3::Y, p, 1.0, f32::NAN),
            f(
                Vec3::ZERO,
                1.0,
                Vec3::Z,
                Vec3::ONE,
                ProjectionKind::Isometric,
                1.0,
                1.0,
            ),
            f(Vec3::ZERO, 1.0e38, Vec3::Z, Vec3::Y, p, 1.0, 1.0),
        ];
        for (i, c) in bad_frames.iter().enumerate() {
            assert!(c.is_err(), "frame case {i} should fail: {c:?}");
        }
        let g = |e, t, u, k, fov, a, n, fa| Camera::from_parts(e, t, u, k, fov, a, n, fa);
        let o = ProjectionKind::Orthographic;
        let bad_parts = [
            g(Vec3::Z, Vec3::Z, Vec3::Y, p, 1.0, 1.0, 0.1, 10.0),
            g(Vec3::Z, Vec3::ZERO, Vec3::Z, p, 1.0, 1.0, 0.1, 10.0),
            g(Vec3::Z, Vec3::ZERO, Vec3::ZERO, p, 1.0, 1.0, 0.1, 10.0),
            g(Vec3::NAN, Vec3::ZERO, Vec3::Y, p, 1.0, 1.0, 0.1, 10.0),
            g(Vec3::Z, Vec3::ZERO, Vec3::Y, p, 0.0, 1.0, 0.1, 10.0),
            g(Vec3::Z, Vec3::ZERO, Vec3::Y, p, 1.0, -2.0, 0.1, 10.0),
            g(Vec3::Z, Vec3::ZERO, Vec3::Y, p, 1.0, 1.0, 0.0, 10.0),
            g(Vec3::Z, Vec3::ZERO, Vec3::Y, p, 1.0, 1.0, 5.0, 1.0),
            g(Vec3::Z, Vec3::ZERO, Vec3::Y, o, 1.0, 1.0, 5.0, 5.0),
            g(Vec3::Z, Vec3::ZERO, Vec3::Y, o, 1.0, 1.0, 0.1, f32::NAN),
            g(
                Vec3::Z,
                Vec3::ZERO,
                Vec3::Y,
                ProjectionKind::Cabinet,
                f32::NAN,
                1.0,
                0.1,
                9.0,
            ),
        ];
        for (i, c) in bad_parts.iter().enumerate() {
            assert!(c.is_err(), "parts case {i} should fail: {c:?}");
        }
        let bad_projection = Projection::Orthographic {
            left: 1.0,
            right: 1.0,
            bottom: 0.0,
            top: 1.0,
            near: 0.0,
            far: 1.0,
        };
        let view = View::look_at(Vec3::Z, Vec3::ZERO, Vec3::Y).unwrap();
        assert!(Camera::new(view, bad_projection).is_err());
    }
}
