//! A camera as a user describes it ([`CameraSpec`]): any of eye, target,
//! near and far may be left to automatic framing of a scene. The one
//! description every front end and the scene file use; resolved into a
//! complete [`Camera`] on a scene.

use glam::Vec3;

use crate::camera::{Camera, ProjectionKind};
use crate::error::{Error, Result};
use crate::scene::Scene;

/// Where the camera looks from when no eye is given: in front, a little to
/// the right and above, the classic three-quarter view.
pub const DEFAULT_VIEW_DIRECTION: Vec3 = Vec3::new(0.55, 0.45, 1.0);

/// A camera as a user describes it: any of eye, target, near and far may
/// be left to automatic framing of the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraSpec {
    /// The eye; framed from [`DEFAULT_VIEW_DIRECTION`] when `None`.
    pub eye: Option<Vec3>,
    /// The look point; the centre of the scene's framing bounds when `None`.
    pub target: Option<Vec3>,
    /// Up in the image.
    pub up: Vec3,
    /// Vertical field of view in degrees, as gluPerspective; for parallel
    /// projections the angle whose view at the target distance is the box.
    pub fov_degrees: f32,
    /// The horizontal field of view in degrees: when set, it replaces
    /// `fov_degrees` (the vertical one follows from the image's aspect).
    pub fovx_degrees: Option<f32>,
    /// An off-axis perspective frustum `[left, right, bottom, top]` on the
    /// near plane (glFrustum's), which then must be given; replaces the
    /// symmetric field of view (automatic framing still uses it).
    pub frustum: Option<[f32; 4]>,
    /// Near plane distance; fitted to the scene when `None`.
    pub near: Option<f32>,
    /// Far plane distance; fitted to the scene when `None`.
    pub far: Option<f32>,
    /// The projection.
    pub projection: ProjectionKind,
}

impl Default for CameraSpec {
    /// Everything framed automatically, perspective, 40° vertical field.
    fn default() -> Self {
        CameraSpec {
            eye: None,
            target: None,
            up: Vec3::Y,
            fov_degrees: 40.0,
            fovx_degrees: None,
            frustum: None,
            near: None,
            far: None,
            projection: ProjectionKind::Perspective,
        }
    }
}

impl CameraSpec {
    /// The camera, with what is missing framed on `scene`: the bounding
    /// sphere of its framing bounds fitted into the view, near and far
    /// around the whole scene as seen from the final eye (1 % margin).
    /// Errors name the parameter at fault.
    pub fn resolve(&self, scene: &Scene, aspect: f32) -> Result<Camera> {
        let camera = self.resolve_symmetric(scene, aspect)?;
        let Some([l, r, b, t]) = self.frustum else {
            return Ok(camera);
        };
        if self.projection != ProjectionKind::Perspective {
            return Err(Error::invalid("frustum: needs the perspective projection"));
        }
        let Some(near) = self.near else {
            return Err(Error::invalid(
                "frustum: left, right, bottom and top lie on the near plane: give near",
            ));
        };
        let projection =
            crate::camera::Projection::frustum(l, r, b, t, near, camera.projection.far())
                .map_err(|e| Error::invalid(format!("frustum: {e}")))?;
        Camera::new(camera.view, projection)
    }

    /// [`CameraSpec::resolve`] with the symmetric field of view.
    fn resolve_symmetric(&self, scene: &Scene, aspect: f32) -> Result<Camera> {
        let fovy = match self.fovx_degrees {
            Some(fx) => {
                if !(fx > 0.0 && fx < 180.0) {
                    return Err(Error::invalid(format!(
                        "fovx {fx} is outside (0, 180) degrees"
                    )));
                }
                2.0 * ((0.5 * fx.to_radians()).tan() / aspect).atan()
            }
            None => {
                if !(self.fov_degrees > 0.0 && self.fov_degrees < 180.0) {
                    return Err(Error::invalid(format!(
                        "fov {} is outside (0, 180) degrees",
                        self.fov_degrees
                    )));
                }
                self.fov_degrees.to_radians()
            }
        };
        let kind = self.projection;
        // A fully explicit camera needs nothing of the scene.
        if let (Some(eye), Some(target), Some(near), Some(far)) =
            (self.eye, self.target, self.near, self.far)
        {
            check_planes(kind, near, far, "")?;
            return Camera::from_parts(eye, target, self.up, kind, fovy, aspect, near, far);
        }
        let bounds = scene.framing_bounds();
        if bounds.is_empty() {
            return Err(Error::invalid("the scene has no geometry to frame"));
        }
        let (center, radius) = bounds.bounding_sphere();
        if !(center.is_finite() && radius.is_finite()) {
            return Err(Error::Limits(format!(
                "the scene is too large to frame in f32 (bounds {} to {}): give the eye, target, near and far",
                bounds.min, bounds.max
            )));
        }
        let radius = radius.max(1e-6 * center.length().max(1.0));
        let framed = Camera::frame_sphere(
            center,
            radius,
            DEFAULT_VIEW_DIRECTION,
            self.up,
            kind,
            fovy,
            aspect,
        )?;
        let target = self.target.unwrap_or(center);
        let room = match (self.eye, kind) {
            (None, ProjectionKind::Perspective) => super::room::open_side(scene, self.up),
            _ => None,
        };
        let eye = match room {
            // A room open on one side (the Cornell box) is seen from the
            // opening, its frame filling the view.
            Some(side) => room_eye(&scene.bounds(), side, self.up, fovy, aspect, target),
            None => self
                .eye
                .unwrap_or_else(|| target + (framed.view.eye - center)),
        };
        // Near and far around the whole scene (not only the framed part) as
        // seen from the camera's final eye (an isometric camera moves it onto
        // the diagonal), unless given.
        let placed = Camera::from_parts(eye, target, self.up, kind, fovy, aspect, 1.0, 2.0)?;
        let view = placed.view;
        let depths = scene
            .bounds()
            .corners()
            .map(|c| -view.view_from_world().transform_point3(c).z);
        let (dmin, dmax) = depths
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &d| {
                (a.min(d), b.max(d))
            });
        let margin = 0.01 * (dmax - dmin).max(radius);
        // Infinite planes have no bounds: one reaches from below the eye to
        // the horizon. Far goes out twenty times the scene's radius plus
        // the eye's height over the plane, near in to half that height
        // (still at least 1e-4 of far, for the depth buffer's precision).
        let (mut dmin, mut dmax) = (dmin, dmax);
        for p in &scene.planes {
            let n = p.normal.normalize_or_zero();
            let height = n.dot(eye - p.point).abs();
            if n != Vec3::ZERO && height.is_finite() {
                dmax = dmax.max(dmin.max(0.0) + 20.0 * (radius + height));
                dmin = dmin.min(0.5 * height);
            }
        }
        let far = self.far.unwrap_or(dmax + margin);
        let near = self.near.unwrap_or(if kind == ProjectionKind::Perspective {
            (dmin - margin).max(far * 1e-4)
        } else {
            dmin - margin
        });
        let fitted = match (self.near, self.far) {
            (Some(_), None) => " (far fitted to the scene)",
            (None, Some(_)) => " (near fitted to the scene)",
            _ => "",
        };
        check_planes(kind, near, far, fitted)?;
        Camera::from_parts(eye, target, self.up, kind, fovy, aspect, near, far)
    }
}

/// The eye that looks into a room through its open side `side` (a unit
/// axis) at `target`: on the axis through the opening's centre, as far out
/// as the opening's frame needs to fit the field of view (2 % margin).
fn room_eye(
    b: &crate::geometry::Aabb,
    side: Vec3,
    up: Vec3,
    fovy: f32,
    aspect: f32,
    target: Vec3,
) -> Vec3 {
    let ext = b.max - b.min;
    let up = up.normalize_or(Vec3::Y);
    let right = side.cross(up).normalize_or(Vec3::X);
    let half_h = 0.5 * ext.dot(up.abs());
    let half_w = 0.5 * ext.dot(right.abs());
    let tan_y = (0.5 * fovy).tan();
    let d = (half_h / tan_y).max(half_w / (tan_y * aspect)) * 1.02;
    let opening = b.center() + side * (0.5 * ext.dot(side.abs()));
    // Level with the target along up, centred across the opening.
    let along = (target - opening).dot(up);
    opening + up * along + side * d
}

/// Near must be positive for perspective and closer than far.
fn check_planes(kind: ProjectionKind, near: f32, far: f32, note: &str) -> Result<()> {
    if near <= 0.0 && kind == ProjectionKind::Perspective {
        return Err(Error::invalid(format!(
            "near {near} must be greater than 0"
        )));
    }
    if near >= far {
        return Err(Error::invalid(format!(
            "near plane {near} must be closer than far plane {far}{note}"
        )));
    }
    Ok(())
}
