//! The scene file's cameras: [`FileCamera`], a name and a [`CameraSpec`],
//! checked from a `[[camera]]` table ([`camera`]), or taken from a glTF
//! file a node instances and placed by that node's world transform
//! (`Builder::model_camera`, [`placed_camera`]).
//!
//! Read from the schema's `RawCamera`; consumed by the front ends, which
//! frame the scene when the eye or target is absent.

use std::ops::Range;

use glam::{Mat4, Vec3};
use toml::Spanned;

use super::build::{Builder, ModelNode};
use super::schema::RawCamera;
use super::{list, Ctx};
use crate::camera::{ProjectionKind, View};
use crate::error::{Error, Result};
use crate::scene::camera::CameraSpec;

/// A camera as the file describes it: its name and the description
/// (eye and target may be absent: the user of the file then frames the
/// scene).
#[derive(Clone, Debug, PartialEq)]
pub struct FileCamera {
    /// Its name (`name`, else `camera N`, 1-based).
    pub name: String,
    /// The camera.
    pub spec: CameraSpec,
}

impl Builder<'_> {
    /// A `[[camera]]` with `from`: camera `index` of the glTF file that the
    /// node named `from` instances, placed by that node's world transform.
    pub(super) fn model_camera(&self, c: &RawCamera, from: &Spanned<String>) -> Result<FileCamera> {
        let ctx = self.ctx;
        let own: [(&str, Option<Range<usize>>); 9] = [
            ("eye", c.eye.as_ref().map(Spanned::span)),
            ("target", c.target.as_ref().map(Spanned::span)),
            ("up", c.up.as_ref().map(Spanned::span)),
            ("fov", c.fov.as_ref().map(Spanned::span)),
            ("fovx", c.fovx.as_ref().map(Spanned::span)),
            ("frustum", c.frustum.as_ref().map(Spanned::span)),
            ("near", c.near.as_ref().map(Spanned::span)),
            ("far", c.far.as_ref().map(Spanned::span)),
            ("projection", c.projection.as_ref().map(Spanned::span)),
        ];
        if let Some((key, Some(span))) = own.into_iter().find(|k| k.1.is_some()) {
            return Err(ctx.err(
                span,
                format!("a camera taken from a model ('from') has no '{key}': the model's camera sets it"),
            ));
        }
        let named: Vec<&ModelNode> = self
            .models
            .iter()
            .filter(|m| &m.name == from.get_ref())
            .collect();
        let m = match named.as_slice() {
            [m] => *m,
            [] => {
                let mut known: Vec<&str> = self.models.iter().map(|m| m.name.as_str()).collect();
                known.sort();
                known.dedup();
                return Err(ctx.err(
                    from.span(),
                    format!(
                        "no node named '{}' instances a glTF file (such nodes: {})",
                        from.get_ref(),
                        list(known.into_iter())
                    ),
                ));
            }
            more => {
                return Err(ctx.err(
                    from.span(),
                    format!(
                        "{} nodes named '{}' instance a glTF file: give them different names",
                        more.len(),
                        from.get_ref()
                    ),
                ))
            }
        };
        let (index, span) = match &c.index {
            Some(n) => (*n.get_ref(), n.span()),
            None => (0, from.span()),
        };
        let cameras = &m.model.cameras;
        let Some((label, cam)) = cameras.get(index) else {
            let have = match cameras.len() {
                0 => "has no cameras".to_string(),
                1 => "has 1 camera (index 0)".to_string(),
                n => format!("has {n} cameras (index 0 to {})", n - 1),
            };
            return Err(ctx.err(
                span,
                format!(
                    "camera index {index}: the glTF file of node '{}' {have}",
                    m.name
                ),
            ));
        };
        let name = c
            .name
            .as_ref()
            .map_or_else(|| label.clone(), |n| n.get_ref().clone());
        let world = self.scene.world_from_node(m.node);
        placed_camera(name, cam, world).map_err(|e| ctx.wrap(from.span(), "camera", e))
    }
}

/// A camera of a model (in the model's coordinates) as a [`CameraSpec`]
/// placed by `world`: the eye as a point, the look and up directions as
/// vectors; near, far and an orthographic camera's height scale with the
/// transform along the look and up directions (exact for a similarity).
/// The vertical field of view (or height) is kept and the image's aspect
/// used, as `--camera-index` does (`gltf::fit_aspect`).
pub(super) fn placed_camera(
    name: String,
    cam: &crate::camera::Camera,
    world: Mat4,
) -> Result<FileCamera> {
    use crate::camera::Projection;
    let v = &cam.view;
    let eye = world.transform_point3(v.eye);
    let forward = world.transform_vector3(-v.n);
    let up = world.transform_vector3(v.v);
    let along = forward.length();
    let (Some(dir), true) = (forward.try_normalize(), up.length() > 0.0) else {
        return Err(Error::invalid(
            "the node's transform flattens the camera's view",
        ));
    };
    let (projection, fov, distance, near, far) = match cam.projection {
        Projection::Perspective {
            fovy, near, far, ..
        } => (
            ProjectionKind::Perspective,
            fovy.to_degrees(),
            1.0,
            near,
            far,
        ),
        Projection::Orthographic {
            bottom,
            top,
            near,
            far,
            ..
        } => {
            // The height at the target distance is the box's when the
            // target is half the height away and the field 90°.
            let half = 0.5 * (top - bottom) * up.length();
            (ProjectionKind::Orthographic, 90.0, half, near, far)
        }
        _ => {
            return Err(Error::Unsupported(
                "only perspective and orthographic model cameras".into(),
            ))
        }
    };
    Ok(FileCamera {
        name,
        spec: CameraSpec {
            eye: Some(eye),
            target: Some(eye + dir * distance),
            up,
            fov_degrees: fov,
            fovx_degrees: None,
            frustum: None,
            near: Some(near * along),
            far: Some(far * along),
            projection,
        },
    })
}

pub(super) fn camera(ctx: &Ctx, index: usize, c: &RawCamera) -> Result<FileCamera> {
    let projection: ProjectionKind = c
        .projection
        .as_ref()
        .map_or(ProjectionKind::Perspective, |p| p.get_ref().0);
    let fov = match &c.fov {
        Some(f) => {
            let deg = f.get_ref().0;
            if !(deg > 0.0 && deg < 180.0) {
                return Err(ctx.err(f.span(), format!("fov {deg} is outside (0, 180) degrees")));
            }
            deg
        }
        None => 40.0,
    };
    let fovx = match &c.fovx {
        Some(f) => {
            let deg = f.get_ref().0;
            if !(deg > 0.0 && deg < 180.0) {
                return Err(ctx.err(f.span(), format!("fovx {deg} is outside (0, 180) degrees")));
            }
            Some(deg)
        }
        None => None,
    };
    let frustum = c.frustum.as_ref().map(|f| f.get_ref().map(|n| n.0));
    if let Some(f) = &c.frustum {
        let [l, r, b, t] = f.get_ref().map(|n| n.0);
        if !(l < r && b < t) {
            return Err(ctx.err(
                f.span(),
                format!("frustum [{l}, {r}, {b}, {t}]: needs left < right and bottom < top"),
            ));
        }
        if c.near.is_none() {
            return Err(ctx.err(f.span(), "frustum lies on the near plane: give 'near'"));
        }
    }
    let near = c.near.as_ref().map(|n| (n.get_ref().0, n.span()));
    let far = c.far.as_ref().map(|n| (n.get_ref().0, n.span()));
    if let Some((n, span)) = &near {
        if *n <= 0.0 && projection == ProjectionKind::Perspective {
            return Err(ctx.err(
                span.clone(),
                format!("near {n} must be greater than 0 for a perspective camera"),
            ));
        }
    }
    if let (Some((n, _)), Some((f, span))) = (&near, &far) {
        if n >= f {
            return Err(ctx.err(
                span.clone(),
                format!("near plane {n} must be closer than far plane {f}"),
            ));
        }
    }
    let up = c.up.as_ref().map_or(Vec3::Y, |u| u.get_ref().0);
    if up == Vec3::ZERO {
        let span = c.up.as_ref().map(Spanned::span).unwrap_or(0..0);
        return Err(ctx.err(span, "camera up vector must not be the zero vector"));
    }
    let eye = c.eye.as_ref().map(|e| e.get_ref().0);
    let target = c.target.as_ref().map(|t| t.get_ref().0);
    if let Some(i) = &c.index {
        return Err(ctx.err(i.span(), "'index' picks a model's camera: it needs 'from'"));
    }
    if let (Some(e), Some(t), Some(span)) = (eye, target, c.eye.as_ref().map(Spanned::span)) {
        View::look_at(e, t, up).map_err(|err| ctx.wrap(span, "camera", err))?;
    }
    Ok(FileCamera {
        name: c
            .name
            .as_ref()
            .map_or_else(|| format!("camera {}", index + 1), |n| n.get_ref().clone()),
        spec: CameraSpec {
            eye,
            target,
            up,
            fov_degrees: fov,
            fovx_degrees: fovx,
            frustum,
            near: near.map(|n| n.0),
            far: far.map(|f| f.0),
            projection,
        },
    })
}
