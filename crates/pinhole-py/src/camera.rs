//! The `Camera` class: a `pinhole::render::CameraSpec` whose left-out parts
//! are framed on the scene at render time (as the command line frames
//! them), or a camera of the loaded file. Also the projection names
//! (`projection_kind`, `projection_name`) the settings share. Consumed by
//! `render` and `render_svg` through `Camera::resolve`.

use glam::{Mat4, Vec3};
use numpy::{IntoPyArray, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use pinhole::camera::{ProjectionKind, View};
use pinhole::frame::check_size;
use pinhole::render::CameraSpec;
use pinhole::scene::Scene as RsScene;

use crate::convert::vec3;
use crate::errors::{err, settings_error};
use crate::scene::Scene;

/// The projection a word names (the library's words, `ProjectionKind`'s).
pub(crate) fn projection_kind(name: &str) -> PyResult<ProjectionKind> {
    name.parse().map_err(settings_error)
}

/// A camera description. What is left out (eye, target, near, far) is
/// framed on the scene when rendering, exactly as `pinhole render` frames
/// it. Angles are in degrees.
#[pyclass(module = "pinhole._pinhole", name = "Camera")]
#[derive(Clone, Copy)]
pub(crate) struct Camera {
    pub(crate) spec: CameraSpec,
    /// A file's camera (`Camera.from_scene`): used as it is, refitted to the
    /// image's aspect; `spec` is then unused.
    pub(crate) fixed: Option<pinhole::camera::Camera>,
    /// With `fixed`: used exactly as given, not refitted to the image's
    /// aspect (`Camera.from_pose`).
    pub(crate) exact: bool,
}

impl Camera {
    #[allow(clippy::too_many_arguments)]
    fn make(
        eye: Option<[f64; 3]>,
        target: Option<[f64; 3]>,
        up: [f64; 3],
        fov: f64,
        near: Option<f64>,
        far: Option<f64>,
        projection: ProjectionKind,
    ) -> PyResult<Camera> {
        let eye = eye.map(|e| vec3(e, "eye")).transpose()?;
        let target = target.map(|t| vec3(t, "target")).transpose()?;
        let up = vec3(up, "up")?;
        if let (Some(e), Some(t)) = (eye, target) {
            // Fails early for eye == target or up along the view.
            View::look_at(e, t, up).map_err(err)?;
        }
        if !(fov > 0.0 && fov < 180.0) {
            return Err(settings_error(format!(
                "fov {fov} is outside (0, 180) degrees"
            )));
        }
        let plane = |v: Option<f64>, what: &str| -> PyResult<Option<f32>> {
            match v {
                Some(x) if !x.is_finite() => {
                    Err(settings_error(format!("{what} {x} must be finite")))
                }
                other => Ok(other.map(|x| x as f32)),
            }
        };
        Ok(Camera {
            fixed: None,
            exact: false,
            spec: CameraSpec {
                eye,
                target,
                up,
                fov_degrees: fov as f32,
                fovx_degrees: None,
                frustum: None,
                near: plane(near, "near")?,
                far: plane(far, "far")?,
                projection,
            },
        })
    }

    /// The camera for `scene` at `width`×`height`, with `projection` (a
    /// render setting) replacing the described one.
    pub(crate) fn resolve(
        &self,
        scene: &RsScene,
        width: u32,
        height: u32,
        projection: Option<ProjectionKind>,
    ) -> pinhole::Result<pinhole::camera::Camera> {
        let aspect = width as f32 / height as f32;
        if let Some(c) = &self.fixed {
            if projection.is_some() {
                return Err(pinhole::Error::invalid(
                    "setting projection: a file's camera keeps its own projection",
                ));
            }
            if self.exact {
                return Ok(*c);
            }
            return pinhole::render::file_camera(&[(String::new(), *c)], 0, aspect, "camera");
        }
        let mut spec = self.spec;
        if let Some(p) = projection {
            spec.projection = p;
        }
        spec.resolve(scene, aspect)
    }

    /// The vertical field of view whose view at the target distance is
    /// `height` tall (parallel projections are sized that way).
    fn fov_for_height(eye: [f64; 3], target: [f64; 3], height: Option<f64>) -> PyResult<f64> {
        let Some(h) = height else {
            return Ok(40.0);
        };
        if !(h.is_finite() && h > 0.0) {
            return Err(settings_error(format!("height {h} must be positive")));
        }
        let d = (0..3)
            .map(|i| (target[i] - eye[i]).powi(2))
            .sum::<f64>()
            .sqrt();
        if d == 0.0 {
            return Err(settings_error("eye and target must differ"));
        }
        Ok((2.0 * (0.5 * h / d).atan()).to_degrees())
    }
}

impl Camera {
    /// The camera of `render(camera=None)`: framed on the scene entirely.
    pub(crate) fn framed() -> Camera {
        Camera {
            spec: CameraSpec::default(),
            fixed: None,
            exact: false,
        }
    }
}

#[pymethods]
impl Camera {
    /// Camera `index` of the file `scene` was loaded from (a glTF camera;
    /// `scene.camera_names()` lists them), as `pinhole render
    /// --camera-index` uses it: its pose and projection, refitted to the
    /// image's aspect when rendering.
    #[staticmethod]
    #[pyo3(signature = (scene, index=0))]
    fn from_scene(scene: &Scene, index: usize) -> PyResult<Camera> {
        // Checked now, so a bad index fails here, not at render time.
        pinhole::render::file_camera(&scene.cameras, index, 1.0, "camera index").map_err(err)?;
        Ok(Camera {
            spec: CameraSpec::default(),
            fixed: Some(scene.cameras[index].1),
            exact: false,
        })
    }

    /// A camera placed by `pose`, the 4×4 camera-to-world matrix (row-major
    /// as numpy writes it; columns x right, y up, z back, the camera looking
    /// down its −z axis, as OpenGL and pyrender), with the view window
    /// `[left, right] × [bottom, top]`: on the near plane for a perspective
    /// (`glFrustum`, possibly off-centre), the box's sides for
    /// `orthographic=True` (`glOrtho`). Used exactly as given, whatever the
    /// image's aspect. The pose's rotation must be orthonormal (no scale).
    #[staticmethod]
    #[pyo3(signature = (pose, left, right, bottom, top, near, far, orthographic=false))]
    #[allow(clippy::too_many_arguments)]
    fn from_pose(
        pose: &Bound<'_, PyAny>,
        left: f64,
        right: f64,
        bottom: f64,
        top: f64,
        near: f64,
        far: f64,
        orthographic: bool,
    ) -> PyResult<Camera> {
        use pinhole::camera::Projection;
        let m = crate::convert::transform(Some(pose), "pose")?;
        let (u, v, n) = (
            m.x_axis.truncate(),
            m.y_axis.truncate(),
            m.z_axis.truncate(),
        );
        let tol = 1e-3;
        let ortho = [u.length(), v.length(), n.length()]
            .iter()
            .all(|l| (l - 1.0).abs() < tol)
            && u.dot(v).abs() < tol
            && u.dot(n).abs() < tol
            && v.dot(n).abs() < tol
            && u.cross(v).dot(n) > 0.0;
        if !ortho {
            return Err(settings_error(
                "pose: its rotation part must be orthonormal and right-handed (no scale or shear)",
            ));
        }
        // Re-orthonormalised in f32, keeping the view axis.
        let n = n.normalize();
        let u = v.cross(n).normalize();
        let v = n.cross(u);
        let view = View {
            eye: m.w_axis.truncate(),
            u,
            v,
            n,
        };
        let (l, r, b, t, zn, zf) = (
            left as f32,
            right as f32,
            bottom as f32,
            top as f32,
            near as f32,
            far as f32,
        );
        let projection = if orthographic {
            Projection::orthographic(l, r, b, t, zn, zf)
        } else {
            Projection::frustum(l, r, b, t, zn, zf)
        }
        .map_err(err)?;
        let camera = pinhole::camera::Camera::new(view, projection).map_err(err)?;
        Ok(Camera {
            spec: CameraSpec::default(),
            fixed: Some(camera),
            exact: true,
        })
    }

    /// A camera at `eye` looking at `target` with `up` up; `fov` is the
    /// vertical field of view in degrees (as gluPerspective), `fovx` the
    /// horizontal one (replacing `fov`), `frustum` an off-axis perspective
    /// `(left, right, bottom, top)` on the near plane (glFrustum; needs
    /// `near`); `near` and `far` default to planes fitted to the scene. `projection` is
    /// perspective, orthographic, cavalier, cabinet or isometric (parallel
    /// ones show at the target distance what the field of view shows).
    #[staticmethod]
    #[pyo3(signature = (eye, target, up=[0.0, 1.0, 0.0], fov=40.0, near=None, far=None, projection="perspective", fovx=None, frustum=None))]
    #[allow(clippy::too_many_arguments)]
    fn look_at(
        eye: [f64; 3],
        target: [f64; 3],
        up: [f64; 3],
        fov: f64,
        near: Option<f64>,
        far: Option<f64>,
        projection: &str,
        fovx: Option<f64>,
        frustum: Option<[f64; 4]>,
    ) -> PyResult<Camera> {
        let mut c = Camera::make(
            Some(eye),
            Some(target),
            up,
            fov,
            near,
            far,
            projection_kind(projection)?,
        )?;
        c.spec.fovx_degrees = fovx.map(|f| f as f32);
        c.spec.frustum = frustum.map(|f| f.map(|x| x as f32));
        Ok(c)
    }

    /// An orthographic camera at `eye` looking at `target`, showing a view
    /// `height` tall (default: what a 40° perspective shows at the target).
    #[staticmethod]
    #[pyo3(signature = (eye, target, up=[0.0, 1.0, 0.0], height=None, near=None, far=None))]
    fn orthographic(
        eye: [f64; 3],
        target: [f64; 3],
        up: [f64; 3],
        height: Option<f64>,
        near: Option<f64>,
        far: Option<f64>,
    ) -> PyResult<Camera> {
        let fov = Camera::fov_for_height(eye, target, height)?;
        Camera::make(
            Some(eye),
            Some(target),
            up,
            fov,
            near,
            far,
            ProjectionKind::Orthographic,
        )
    }

    /// An oblique camera: `kind` "cavalier" (projectors at 45°, depth kept)
    /// or "cabinet" (depth halved); otherwise as `orthographic`.
    #[staticmethod]
    #[pyo3(signature = (eye, target, up=[0.0, 1.0, 0.0], kind="cabinet", height=None, near=None, far=None))]
    #[allow(clippy::too_many_arguments)]
    fn oblique(
        eye: [f64; 3],
        target: [f64; 3],
        up: [f64; 3],
        kind: &str,
        height: Option<f64>,
        near: Option<f64>,
        far: Option<f64>,
    ) -> PyResult<Camera> {
        let k = projection_kind(kind)?;
        if !matches!(k, ProjectionKind::Cavalier | ProjectionKind::Cabinet) {
            return Err(settings_error(format!(
                "oblique kind '{kind}' must be cavalier or cabinet"
            )));
        }
        let fov = Camera::fov_for_height(eye, target, height)?;
        Camera::make(Some(eye), Some(target), up, fov, near, far, k)
    }

    /// An isometric camera: orthographic along the (±1, ±1, ±1) diagonal in
    /// the octant of `eye − target`, at the same distance.
    #[staticmethod]
    #[pyo3(signature = (eye, target, up=[0.0, 1.0, 0.0], height=None, near=None, far=None))]
    fn isometric(
        eye: [f64; 3],
        target: [f64; 3],
        up: [f64; 3],
        height: Option<f64>,
        near: Option<f64>,
        far: Option<f64>,
    ) -> PyResult<Camera> {
        let fov = Camera::fov_for_height(eye, target, height)?;
        Camera::make(
            Some(eye),
            Some(target),
            up,
            fov,
            near,
            far,
            ProjectionKind::Isometric,
        )
    }

    /// A camera framed on the scene at render time: its bounding sphere seen
    /// from the front-right, above (as `pinhole render` without --eye).
    #[staticmethod]
    #[pyo3(signature = (projection="perspective", fov=40.0, up=[0.0, 1.0, 0.0], target=None, fovx=None))]
    fn auto(
        projection: &str,
        fov: f64,
        up: [f64; 3],
        target: Option<[f64; 3]>,
        fovx: Option<f64>,
    ) -> PyResult<Camera> {
        let mut c = Camera::make(
            None,
            target,
            up,
            fov,
            None,
            None,
            projection_kind(projection)?,
        )?;
        c.spec.fovx_degrees = fovx.map(|f| f as f32);
        Ok(c)
    }

    /// The eye, or None where framed automatically.
    #[getter]
    fn eye(&self) -> Option<(f32, f32, f32)> {
        if let Some(c) = &self.fixed {
            return Some(c.view.eye.into());
        }
        self.spec.eye.map(|v| v.into())
    }

    /// The target, or None where framed automatically.
    #[getter]
    fn target(&self) -> Option<(f32, f32, f32)> {
        if let Some(c) = &self.fixed {
            // One unit ahead: a file's camera has a direction, not a target.
            return Some((c.view.eye - c.view.n).into());
        }
        self.spec.target.map(|v| v.into())
    }

    /// The vertical field of view in degrees.
    #[getter]
    fn fov(&self) -> f32 {
        if let Some(pinhole::camera::Camera {
            projection: pinhole::camera::Projection::Perspective { fovy, .. },
            ..
        }) = &self.fixed
        {
            return fovy.to_degrees();
        }
        self.spec.fov_degrees
    }

    /// The projection's name.
    #[getter]
    fn projection(&self) -> &'static str {
        use pinhole::camera::Projection as P;
        match self.fixed.map(|c| c.projection) {
            Some(P::Perspective { .. } | P::Frustum { .. }) => "perspective",
            Some(P::Orthographic { .. }) => "orthographic",
            Some(P::Oblique { .. }) => "oblique",
            None => ProjectionKind::name(self.spec.projection),
        }
    }

    /// The 4×4 matrices (view_from_world, clip_from_view) this camera has
    /// for `scene` at `width`×`height`, numpy layout (row-major, column
    /// vectors).
    fn matrices<'py>(
        &self,
        py: Python<'py>,
        scene: &Scene,
        width: u32,
        height: u32,
    ) -> PyResult<Bound<'py, PyTuple>> {
        check_size(width, height).map_err(err)?;
        let cam = self
            .resolve(&scene.inner, width, height, None)
            .map_err(err)?;
        let rows = |m: Mat4| -> PyResult<Bound<'py, PyAny>> {
            let v: Vec<f64> = m
                .transpose()
                .to_cols_array()
                .iter()
                .map(|&x| x as f64)
                .collect();
            Ok(v.into_pyarray(py).reshape([4, 4])?.into_any())
        };
        PyTuple::new(
            py,
            [
                rows(cam.view.view_from_world())?,
                rows(cam.projection.clip_from_view())?,
            ],
        )
    }

    fn __repr__(&self) -> String {
        if let Some(c) = &self.fixed {
            return format!(
                "Camera({}: eye={:?}, looking along {:?})",
                if self.exact {
                    "from a pose"
                } else {
                    "from the file"
                },
                c.view.eye.to_array(),
                (-c.view.n).to_array()
            );
        }
        let s = &self.spec;
        let v = |v: Option<Vec3>| v.map_or("auto".to_string(), |v| format!("{:?}", v.to_array()));
        format!(
            "Camera(eye={}, target={}, up={:?}, fov={}, near={}, far={}, projection={})",
            v(s.eye),
            v(s.target),
            s.up.to_array(),
            s.fov_degrees,
            s.near.map_or("auto".into(), |x| x.to_string()),
            s.far.map_or("auto".into(), |x| x.to_string()),
            ProjectionKind::name(s.projection)
        )
    }
}
