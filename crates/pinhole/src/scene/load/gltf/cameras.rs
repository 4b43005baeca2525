//! glTF cameras: perspective and orthographic cameras placed by their
//! node's world transform, and [`fit_aspect`], which refits one to an
//! image's aspect ratio.
//!
//! Consumed by the node walk (`nodes.rs`), after the scene's bounds are
//! known, and by the front ends (`--camera-index`).

use glam::{Mat4, Vec3};

use super::Loader;
use crate::camera::{Camera, Projection, View};
use crate::error::Result;

impl Loader {
    /// A glTF camera placed by its node's world transform (it looks down
    /// the node's −z, +y up). A perspective without `zfar` (infinite) gets a
    /// far plane just past the scene.
    pub(super) fn camera(
        &self,
        cam: &gltf::Camera,
        world: Mat4,
        bounds: &crate::geometry::Aabb,
    ) -> Result<Camera> {
        let what = format!("camera {}", cam.index());
        let eye = world.transform_point3(Vec3::ZERO);
        let look = world.transform_vector3(-Vec3::Z);
        let up = world.transform_vector3(Vec3::Y);
        let view =
            View::look_along(eye, look, up).map_err(|e| self.parse(format!("{what}: {e}")))?;
        let projection = match cam.projection() {
            gltf::camera::Projection::Perspective(p) => {
                let far = match p.zfar() {
                    Some(f) => f,
                    None => {
                        let d = bounds
                            .corners()
                            .iter()
                            .map(|c| (*c - eye).length())
                            .fold(0.0f32, f32::max);
                        (d * 1.01).max(p.znear() * 2.0)
                    }
                };
                Projection::perspective_fovy(
                    p.yfov(),
                    p.aspect_ratio().unwrap_or(1.0),
                    p.znear(),
                    far,
                )
            }
            gltf::camera::Projection::Orthographic(o) => {
                let (x, y) = (o.xmag().abs(), o.ymag().abs());
                Projection::orthographic(-x, x, -y, y, o.znear(), o.zfar())
            }
        }
        .map_err(|e| self.parse(format!("{what}: {e}")))?;
        Camera::new(view, projection).map_err(|e| self.parse(format!("{what}: {e}")))
    }
}

/// Returns `camera` with its projection refitted to an image of aspect
/// `aspect` (width over height), keeping its vertical extent: a
/// perspective keeps `yfov`, an orthographic its `ymag`.
pub fn fit_aspect(camera: &Camera, aspect: f32) -> Result<Camera> {
    let projection = match camera.projection {
        Projection::Perspective {
            fovy, near, far, ..
        } => Projection::perspective_fovy(fovy, aspect, near, far)?,
        Projection::Orthographic {
            bottom,
            top,
            near,
            far,
            ..
        } => {
            let half = 0.5 * (top - bottom) * aspect;
            Projection::orthographic(-half, half, bottom, top, near, far)?
        }
        other => other,
    };
    Camera::new(camera.view, projection)
}
