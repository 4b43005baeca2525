//! `pinhole._pinhole`: the Python extension of the pinhole renderer.
//!
//! A thin layer over the library: `Scene` wraps `pinhole::scene::Scene`,
//! `Camera` a `pinhole::render::CameraSpec` (framed on the scene at render
//! time where parts are left out, as the command line does), `render` calls
//! `pinhole::render::render` with the GIL released and turns the frame
//! buffer and the auxiliary outputs into numpy arrays. Library errors become
//! `pinhole.PinholeError` (a `ValueError`) with the library's message.
//! The Python package `pinhole` (python/pinhole) re-exports all of it and
//! wraps the result of `render` in a displayable `Render` dict.

use std::path::PathBuf;
use std::sync::Arc;

use glam::{Mat4, Vec2, Vec3};
use numpy::{
    IntoPyArray, PyArrayDescrMethods, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyString, PyTuple};

use pinhole::camera::{ProjectionKind, View};
use pinhole::frame::check_size;
use pinhole::geometry::Mesh;
use pinhole::render::{CameraSpec, FrameStats, RenderOptions, Renderer};
use pinhole::scene::{Light, Material as RsMaterial, Plane, Scene as RsScene, Sphere};

pyo3::create_exception!(
    _pinhole,
    PinholeError,
    PyValueError,
    "An error of the pinhole library (bad input, impossible camera or setting), with the library's message."
);

/// The library's error as a Python exception.
fn err(e: pinhole::Error) -> PyErr {
    PinholeError::new_err(e.to_string())
}

fn value_error(msg: impl Into<String>) -> PyErr {
    PinholeError::new_err(msg.into())
}

/// The most threads a render may ask for (as the command line).
const MAX_THREADS: usize = 1024;

/// The output names `render` knows, in order.
const OUTPUTS: [&str; 5] = ["color", "depth", "normal", "instance_id", "triangle_id"];

// ---------------------------------------------------------------- arrays

/// `obj` as a C-contiguous numpy array of `dtype` with shape (n, cols),
/// checking the kind of its elements first (no silent float → int casts).
fn array2<'py, T: numpy::Element>(
    obj: &Bound<'py, PyAny>,
    what: &str,
    cols: usize,
    kinds: &str,
    dtype: &str,
) -> PyResult<PyReadonlyArray2<'py, T>> {
    let py = obj.py();
    let np = py.import("numpy")?;
    let arr = np
        .call_method1("asarray", (obj,))
        .map_err(|e| PyTypeError::new_err(format!("{what}: cannot be read as an array ({e})")))?;
    let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
    if !kinds.contains(kind.as_str()) {
        let name: String = arr.getattr("dtype")?.str()?.extract()?;
        return Err(PyTypeError::new_err(format!(
            "{what}: expected {} numbers, got dtype {name}",
            if kinds.contains('f') {
                "real"
            } else {
                "integer"
            }
        )));
    }
    let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
    if shape.len() != 2 || shape[1] != cols {
        return Err(value_error(format!(
            "{what}: expected an array of shape (N, {cols}), got shape {shape:?}"
        )));
    }
    let arr = np.call_method1("ascontiguousarray", (arr, dtype))?;
    Ok(arr.extract()?)
}

fn vec3(v: [f64; 3], what: &str) -> PyResult<Vec3> {
    let v = Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32);
    if v.is_finite() {
        Ok(v)
    } else {
        Err(value_error(format!("{what} {v} must be finite")))
    }
}

/// A 4×4 affine transform given row by row (numpy's layout: `M @ p` with
/// column vectors, as the library).
fn transform(obj: Option<&Bound<'_, PyAny>>, what: &str) -> PyResult<Mat4> {
    let Some(obj) = obj else {
        return Ok(Mat4::IDENTITY);
    };
    let a: PyReadonlyArray2<f64> = array2(obj, what, 4, "fiu", "float64")?;
    let a = a.as_array();
    if a.shape()[0] != 4 {
        return Err(value_error(format!(
            "{what}: expected a 4x4 matrix, got shape {:?}",
            a.shape()
        )));
    }
    let rows: [[f32; 4]; 4] = std::array::from_fn(|r| std::array::from_fn(|c| a[[r, c]] as f32));
    let m = Mat4::from_cols_array_2d(&rows).transpose();
    if !m.is_finite() {
        return Err(value_error(format!("{what}: has a non-finite entry")));
    }
    if rows[3] != [0.0, 0.0, 0.0, 1.0] {
        return Err(value_error(format!(
            "{what}: the last row must be (0, 0, 0, 1) (an affine transform), got {:?}",
            rows[3]
        )));
    }
    Ok(m)
}

// ---------------------------------------------------------------- Material

/// A surface's coefficients in the illumination equation of the notes:
/// `I = I_a k_a O_a + Σ f_att I_p [k_d O_d (N·L) + k_s O_s (R·V)^n] + emission`.
///
/// `color` is the diffuse colour `k_d O_d` (linear RGB in [0, 1]);
/// `ambient` defaults to it; `specular` is `k_s O_s`, `shininess` the
/// exponent `n`; `opacity` below 1 lets the ray tracer refract with index
/// `ior`; `reflectivity` is the ray tracer's mirror weight `k_r`.
#[pyclass(module = "pinhole._pinhole", name = "Material")]
#[derive(Clone)]
struct Material {
    inner: RsMaterial,
}

#[pymethods]
impl Material {
    #[new]
    #[pyo3(signature = (color=[0.7, 0.7, 0.7], *, ambient=None, specular=[0.4, 0.4, 0.4], shininess=32.0, emissive=[0.0, 0.0, 0.0], opacity=1.0, reflectivity=[0.0, 0.0, 0.0], ior=1.0, double_sided=false, name="material"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        color: [f64; 3],
        ambient: Option<[f64; 3]>,
        specular: [f64; 3],
        shininess: f64,
        emissive: [f64; 3],
        opacity: f64,
        reflectivity: [f64; 3],
        ior: f64,
        double_sided: bool,
        name: &str,
    ) -> PyResult<Self> {
        let diffuse = vec3(color, "color")?;
        let mut m = RsMaterial::plastic(diffuse).named(name);
        m.ambient = match ambient {
            Some(a) => vec3(a, "ambient")?,
            None => diffuse,
        };
        m.specular = vec3(specular, "specular")?;
        m.emissive = vec3(emissive, "emissive")?;
        m.reflectivity = vec3(reflectivity, "reflectivity")?;
        if !(shininess.is_finite() && shininess >= 0.0) {
            return Err(value_error(format!(
                "shininess {shininess} must be zero or positive"
            )));
        }
        if !(0.0..=1.0).contains(&opacity) {
            return Err(value_error(format!("opacity {opacity} must lie in [0, 1]")));
        }
        if !(ior.is_finite() && ior > 0.0) {
            return Err(value_error(format!("ior {ior} must be positive")));
        }
        m.shininess = shininess as f32;
        m.opacity = opacity as f32;
        m.ior = ior as f32;
        m.double_sided = double_sided;
        Ok(Material { inner: m })
    }

    /// The diffuse colour `k_d O_d`.
    #[getter]
    fn color(&self) -> (f32, f32, f32) {
        self.inner.diffuse.into()
    }

    /// The name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    fn __repr__(&self) -> String {
        let m = &self.inner;
        format!(
            "Material(color={:?}, specular={:?}, shininess={}, opacity={}, name={:?})",
            m.diffuse.to_array(),
            m.specular.to_array(),
            m.shininess,
            m.opacity,
            m.name
        )
    }
}

// ---------------------------------------------------------------- Scene

/// A scene: a graph of nodes with local transforms, mesh instances hanging
/// from nodes, analytic spheres and planes, lights, ambient light and a
/// background colour. A scene without lights is given two default lights
/// placed for the camera when rendered (as the command line does).
#[pyclass(module = "pinhole._pinhole", name = "Scene")]
#[derive(Clone)]
struct Scene {
    inner: RsScene,
    /// The file's cameras (glTF), by name, for `Camera.from_scene`.
    cameras: Vec<(String, pinhole::camera::Camera)>,
}

fn check_node(scene: &RsScene, node: usize, what: &str) -> PyResult<()> {
    if node < scene.nodes.len() {
        Ok(())
    } else {
        Err(value_error(format!(
            "{what} {node} is not a node of this scene (it has {} nodes)",
            scene.nodes.len()
        )))
    }
}

#[pymethods]
impl Scene {
    /// An empty scene (root node only, no lights).
    #[new]
    fn new() -> Self {
        Scene {
            inner: RsScene::default(),
            cameras: Vec::new(),
        }
    }

    /// Loads a scene file: any format the library reads (see the README).
    /// Loader warnings are issued as Python `UserWarning`s.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let (scene, cameras, warnings) = py
            .detach(|| pinhole::render::load_model_scene_with_cameras(&path))
            .map_err(err)?;
        for w in warnings {
            PyErr::warn(
                py,
                &py.get_type::<pyo3::exceptions::PyUserWarning>(),
                &std::ffi::CString::new(format!("{}: {w}", path.display())).unwrap_or_default(),
                1,
            )?;
        }
        Ok(Scene {
            inner: scene,
            cameras,
        })
    }

    /// A built-in scene of `pinhole render --builtin NAME`: `default`
    /// (shapes on a floor, what `pinhole render` draws without a model),
    /// `field` (2,500 instanced shapes, the culling demo), `stadium` (the
    /// teapot in a stadium) or `lights` (one light of each kind).
    #[staticmethod]
    #[pyo3(signature = (name="default"))]
    fn builtin(name: &str) -> PyResult<Self> {
        Ok(Scene {
            inner: pinhole::scene::builtin::builtin(name).map_err(err)?,
            cameras: Vec::new(),
        })
    }

    /// Adds one of `pinhole render --shape`'s procedural shapes (`cube` of
    /// edge 1, `sphere` of radius 0.5, `torus` of radii 0.5 and 0.2,
    /// `cylinder` and `cone` of radius 0.5 and height 1) under `node`;
    /// returns the new object's instance index.
    #[pyo3(signature = (shape, node=0, material=None, name=None))]
    fn add_shape(
        &mut self,
        shape: &str,
        node: usize,
        material: Option<Material>,
        name: Option<String>,
    ) -> PyResult<usize> {
        check_node(&self.inner, node, "node")?;
        let mesh = pinhole::geometry::procedural::named_shape(shape).map_err(err)?;
        let material = material.map_or_else(
            || pinhole::scene::Material::plastic(Vec3::new(0.85, 0.45, 0.2)),
            |m| m.inner,
        );
        let name = name.unwrap_or_else(|| shape.to_string());
        Ok(self
            .inner
            .add_instance(node, &name, std::sync::Arc::new(mesh), vec![material]))
    }

    /// The names of the cameras the loaded file holds (glTF), in the order
    /// `Camera.from_scene` numbers them.
    fn camera_names(&self) -> Vec<String> {
        self.cameras.iter().map(|(n, _)| n.clone()).collect()
    }

    /// Adds a node under `parent` with the 4×4 transform `parent_from_node`
    /// (row-major as numpy writes it, column vectors); returns its id.
    #[pyo3(signature = (parent=0, transform=None, name="node"))]
    fn add_node(
        &mut self,
        parent: usize,
        transform: Option<&Bound<'_, PyAny>>,
        name: &str,
    ) -> PyResult<usize> {
        check_node(&self.inner, parent, "parent")?;
        let m = self::transform(transform, "transform")?;
        Ok(self.inner.add_node(parent, name, m))
    }

    /// Replaces a node's local transform (objects below it follow).
    fn set_transform(&mut self, node: usize, transform: &Bound<'_, PyAny>) -> PyResult<()> {
        check_node(&self.inner, node, "node")?;
        let m = self::transform(Some(transform), "transform")?;
        self.inner.set_local(node, m);
        Ok(())
    }

    /// Adds a triangle mesh; returns its instance id (its index among the
    /// scene's objects, the value of `instance_id` where it is visible).
    ///
    /// `vertices` (N, 3) and `faces` (M, 3) may be any array-likes of real
    /// and integer numbers, or `vertices` an object with `.vertices` and
    /// `.faces` (a `trimesh.Trimesh`) with `faces` omitted. Faces are
    /// counter-clockwise seen from the front. `normals` (N, 3) default to
    /// smooth ones; `uvs` (N, 2). The mesh hangs from `node`, or from a new
    /// child of the root with `transform` when `node` is None.
    #[pyo3(signature = (vertices, faces=None, normals=None, uvs=None, material=None, node=None, transform=None, name="mesh"))]
    #[allow(clippy::too_many_arguments)]
    fn add_mesh(
        &mut self,
        py: Python<'_>,
        vertices: &Bound<'_, PyAny>,
        faces: Option<&Bound<'_, PyAny>>,
        normals: Option<&Bound<'_, PyAny>>,
        uvs: Option<&Bound<'_, PyAny>>,
        material: Option<Material>,
        node: Option<usize>,
        transform: Option<&Bound<'_, PyAny>>,
        name: &str,
    ) -> PyResult<usize> {
        let (vertices, faces) = match faces {
            Some(f) => (vertices.clone(), f.clone()),
            None if vertices.hasattr("vertices")? && vertices.hasattr("faces")? => {
                (vertices.getattr("vertices")?, vertices.getattr("faces")?)
            }
            None => {
                return Err(PyTypeError::new_err(
                    "add_mesh: give faces, or a mesh object with .vertices and .faces (e.g. a trimesh.Trimesh)",
                ))
            }
        };
        let v: PyReadonlyArray2<f32> = array2(&vertices, "vertices", 3, "fiu", "float32")?;
        let f: PyReadonlyArray2<i64> = array2(&faces, "faces", 3, "iu", "int64")?;
        let mut mesh = Mesh {
            positions: v
                .as_slice()?
                .chunks_exact(3)
                .map(Vec3::from_slice)
                .collect(),
            ..Mesh::default()
        };
        let n = mesh.positions.len();
        let f = f.as_slice()?;
        if let Some(&bad) = f.iter().find(|&&i| i < 0 || i as u64 >= n as u64) {
            let t = f.iter().position(|&i| i == bad).unwrap_or(0) / 3;
            return Err(value_error(format!(
                "{name}: face {t} uses vertex index {bad}, but there are only {n} vertices"
            )));
        }
        mesh.triangles = f
            .chunks_exact(3)
            .map(|t| [t[0] as u32, t[1] as u32, t[2] as u32])
            .collect();
        if let Some(nr) = normals {
            let a: PyReadonlyArray2<f32> = array2(nr, "normals", 3, "fiu", "float32")?;
            if a.shape()[0] != n {
                return Err(value_error(format!(
                    "normals: {} rows for {n} vertices",
                    a.shape()[0]
                )));
            }
            mesh.normals = a
                .as_slice()?
                .chunks_exact(3)
                .map(Vec3::from_slice)
                .collect();
            if let Some(i) = mesh.normals.iter().position(|n| !n.is_finite()) {
                return Err(value_error(format!(
                    "normals: row {i} has a non-finite entry"
                )));
            }
        }
        if let Some(uv) = uvs {
            let a: PyReadonlyArray2<f32> = array2(uv, "uvs", 2, "fiu", "float32")?;
            if a.shape()[0] != n {
                return Err(value_error(format!(
                    "uvs: {} rows for {n} vertices",
                    a.shape()[0]
                )));
            }
            mesh.uvs = a
                .as_slice()?
                .chunks_exact(2)
                .map(Vec2::from_slice)
                .collect();
        }
        let m = self::transform(transform, "transform")?;
        if let Some(node) = node {
            check_node(&self.inner, node, "node")?;
            if transform.is_some() {
                return Err(PyTypeError::new_err(
                    "add_mesh: give node or transform, not both (set the node's transform instead)",
                ));
            }
        }
        let mesh = py
            .detach(move || mesh.validate(name).map(|()| mesh))
            .map_err(err)?;
        let node = match node {
            Some(node) => node,
            None => self.inner.add_node(RsScene::ROOT, name, m),
        };
        let material = material.map(|m| m.inner).unwrap_or_default();
        Ok(self
            .inner
            .add_instance(node, name, Arc::new(mesh), vec![material]))
    }

    /// Adds an instance of object `instance`'s mesh (shared, not copied) on
    /// `node`; returns the new instance id.
    #[pyo3(signature = (instance, node, material=None))]
    fn add_instance(
        &mut self,
        instance: usize,
        node: usize,
        material: Option<Material>,
    ) -> PyResult<usize> {
        let Some(o) = self.inner.objects.get(instance) else {
            return Err(value_error(format!(
                "instance {instance} does not exist (the scene has {} objects)",
                self.inner.objects.len()
            )));
        };
        check_node(&self.inner, node, "node")?;
        let (mesh, mut materials) = (o.mesh.clone(), o.materials.clone());
        let name = o.name.clone();
        if let Some(m) = material {
            materials = vec![m.inner];
        }
        Ok(self.inner.add_instance(node, &name, mesh, materials))
    }

    /// Adds a light. `kind` is "point" (needs `position`), "directional"
    /// (needs `direction`, the way the light travels) or "spot" (both, and
    /// `cone_angle` in degrees, the cone's half-angle, and `falloff`, the
    /// exponent of its cos^e falloff). `color` is `I_p` (linear RGB),
    /// `attenuation` the notes' (a1, a2, a3). Returns the light's index.
    #[pyo3(signature = (kind="point", *, position=None, direction=None, color=[1.0, 1.0, 1.0], cone_angle=30.0, falloff=1.0, attenuation=[1.0, 0.0, 0.0]))]
    #[allow(clippy::too_many_arguments)]
    fn add_light(
        &mut self,
        kind: &str,
        position: Option<[f64; 3]>,
        direction: Option<[f64; 3]>,
        color: [f64; 3],
        cone_angle: f64,
        falloff: f64,
        attenuation: [f64; 3],
    ) -> PyResult<usize> {
        let color = vec3(color, "color")?;
        let need = |v: Option<[f64; 3]>, what: &str| -> PyResult<Vec3> {
            match v {
                Some(v) => vec3(v, what),
                None => Err(value_error(format!("a {kind} light needs a {what}"))),
            }
        };
        let nonzero = |v: Vec3| -> PyResult<Vec3> {
            if v.length() > 0.0 {
                Ok(v)
            } else {
                Err(value_error("direction must not be zero"))
            }
        };
        let light = match kind {
            "point" => Light::point(need(position, "position")?, color),
            "directional" => Light::directional(nonzero(need(direction, "direction")?)?, color),
            "spot" => {
                if !(cone_angle > 0.0 && cone_angle <= 180.0) {
                    return Err(value_error(format!(
                        "cone_angle {cone_angle} must lie in (0, 180] degrees"
                    )));
                }
                if !(falloff.is_finite() && falloff >= 0.0) {
                    return Err(value_error(format!(
                        "falloff {falloff} must be zero or positive"
                    )));
                }
                Light::spot(
                    need(position, "position")?,
                    nonzero(need(direction, "direction")?)?,
                    (cone_angle as f32).to_radians(),
                    falloff as f32,
                    color,
                )
            }
            _ => {
                return Err(value_error(format!(
                    "unknown light kind '{kind}' (expected point, directional or spot)"
                )))
            }
        };
        let a = vec3(attenuation, "attenuation")?;
        if a.min_element() < 0.0 || a == Vec3::ZERO {
            return Err(value_error(format!(
                "attenuation {a} must be non-negative and not all zero"
            )));
        }
        self.inner.lights.push(light.with_attenuation(a.to_array()));
        Ok(self.inner.lights.len() - 1)
    }

    /// Adds an analytic sphere (the ray tracer intersects it exactly, the
    /// rasterizer draws a fine tessellation). Its instance id comes after
    /// every mesh object's: see `render`.
    #[pyo3(signature = (center, radius, material=None, name="sphere"))]
    fn add_sphere(
        &mut self,
        center: [f64; 3],
        radius: f64,
        material: Option<Material>,
        name: &str,
    ) -> PyResult<usize> {
        let s = Sphere {
            name: name.into(),
            center: vec3(center, "center")?,
            radius: radius as f32,
            material: material.map(|m| m.inner).unwrap_or_default(),
        };
        if !(s.radius.is_finite() && s.radius > 0.0) {
            return Err(value_error(format!("radius {radius} must be positive")));
        }
        self.inner.spheres.push(s);
        Ok(self.inner.spheres.len() - 1)
    }

    /// Adds an infinite plane through `point` facing `normal`.
    #[pyo3(signature = (point, normal, material=None, name="plane"))]
    fn add_plane(
        &mut self,
        point: [f64; 3],
        normal: [f64; 3],
        material: Option<Material>,
        name: &str,
    ) -> PyResult<usize> {
        let n = vec3(normal, "normal")?;
        let Some(n) = n.try_normalize() else {
            return Err(value_error("normal must not be zero"));
        };
        self.inner.planes.push(Plane {
            name: name.into(),
            point: vec3(point, "point")?,
            normal: n,
            material: material.map(|m| m.inner).unwrap_or_default(),
        });
        Ok(self.inner.planes.len() - 1)
    }

    /// `I_a`, the ambient light (linear RGB).
    #[getter]
    fn get_ambient(&self) -> (f32, f32, f32) {
        self.inner.ambient.into()
    }

    #[setter]
    fn set_ambient(&mut self, v: [f64; 3]) -> PyResult<()> {
        self.inner.ambient = vec3(v, "ambient")?;
        Ok(())
    }

    /// The colour of pixels nothing covers (linear RGB).
    #[getter]
    fn get_background(&self) -> (f32, f32, f32) {
        self.inner.background.into()
    }

    #[setter]
    fn set_background(&mut self, v: [f64; 3]) -> PyResult<()> {
        self.inner.background = vec3(v, "background")?;
        Ok(())
    }

    /// The number of mesh objects (instances); spheres and planes not counted.
    #[getter]
    fn object_count(&self) -> usize {
        self.inner.objects.len()
    }

    /// The names of the objects, by instance id, then spheres, then planes.
    #[getter]
    fn instance_names(&self) -> Vec<String> {
        let s = &self.inner;
        s.objects
            .iter()
            .map(|o| o.name.clone())
            .chain(s.spheres.iter().map(|o| o.name.clone()))
            .chain(s.planes.iter().map(|o| o.name.clone()))
            .collect()
    }

    /// The number of nodes, the root included.
    #[getter]
    fn node_count(&self) -> usize {
        self.inner.nodes.len()
    }

    /// The number of lights.
    #[getter]
    fn light_count(&self) -> usize {
        self.inner.lights.len()
    }

    /// Total mesh triangles.
    #[getter]
    fn triangle_count(&self) -> usize {
        self.inner.triangle_count()
    }

    /// The world-space bounding box ((min x, y, z), (max x, y, z)).
    fn bounds(&self) -> ((f32, f32, f32), (f32, f32, f32)) {
        let b = self.inner.bounds();
        (b.min.into(), b.max.into())
    }

    fn __repr__(&self) -> String {
        let s = &self.inner;
        format!(
            "Scene({} objects, {} triangles, {} spheres, {} planes, {} lights, {} nodes)",
            s.objects.len(),
            s.triangle_count(),
            s.spheres.len(),
            s.planes.len(),
            s.lights.len(),
            s.nodes.len()
        )
    }
}

// ---------------------------------------------------------------- Camera

fn projection_kind(name: &str) -> PyResult<ProjectionKind> {
    Ok(match name {
        "perspective" => ProjectionKind::Perspective,
        "orthographic" => ProjectionKind::Orthographic,
        "cavalier" => ProjectionKind::Cavalier,
        "cabinet" => ProjectionKind::Cabinet,
        "isometric" => ProjectionKind::Isometric,
        _ => {
            return Err(value_error(format!(
                "unknown projection '{name}' (expected perspective, orthographic, cavalier, cabinet or isometric)"
            )))
        }
    })
}

fn projection_name(kind: ProjectionKind) -> &'static str {
    match kind {
        ProjectionKind::Perspective => "perspective",
        ProjectionKind::Orthographic => "orthographic",
        ProjectionKind::Cavalier => "cavalier",
        ProjectionKind::Cabinet => "cabinet",
        ProjectionKind::Isometric => "isometric",
    }
}

/// A camera description. What is left out (eye, target, near, far) is
/// framed on the scene when rendering, exactly as `pinhole render` frames
/// it. Angles are in degrees.
#[pyclass(module = "pinhole._pinhole", name = "Camera")]
#[derive(Clone, Copy)]
struct Camera {
    spec: CameraSpec,
    /// A file's camera (`Camera.from_scene`): used as it is, refitted to the
    /// image's aspect; `spec` is then unused.
    fixed: Option<pinhole::camera::Camera>,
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
            return Err(value_error(format!(
                "fov {fov} is outside (0, 180) degrees"
            )));
        }
        let plane = |v: Option<f64>, what: &str| -> PyResult<Option<f32>> {
            match v {
                Some(x) if !x.is_finite() => Err(value_error(format!("{what} {x} must be finite"))),
                other => Ok(other.map(|x| x as f32)),
            }
        };
        Ok(Camera {
            fixed: None,
            spec: CameraSpec {
                eye,
                target,
                up,
                fov_degrees: fov as f32,
                near: plane(near, "near")?,
                far: plane(far, "far")?,
                projection,
            },
        })
    }

    /// The camera for `scene` at `width`×`height`, with `projection` (a
    /// render setting) replacing the described one.
    fn resolve(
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
            return Err(value_error(format!("height {h} must be positive")));
        }
        let d = (0..3)
            .map(|i| (target[i] - eye[i]).powi(2))
            .sum::<f64>()
            .sqrt();
        if d == 0.0 {
            return Err(value_error("eye and target must differ"));
        }
        Ok((2.0 * (0.5 * h / d).atan()).to_degrees())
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
        })
    }

    /// A camera at `eye` looking at `target` with `up` up; `fov` is the
    /// vertical field of view in degrees (as gluPerspective); `near` and
    /// `far` default to planes fitted to the scene. `projection` is
    /// perspective, orthographic, cavalier, cabinet or isometric (parallel
    /// ones show at the target distance what the field of view shows).
    #[staticmethod]
    #[pyo3(signature = (eye, target, up=[0.0, 1.0, 0.0], fov=40.0, near=None, far=None, projection="perspective"))]
    fn look_at(
        eye: [f64; 3],
        target: [f64; 3],
        up: [f64; 3],
        fov: f64,
        near: Option<f64>,
        far: Option<f64>,
        projection: &str,
    ) -> PyResult<Camera> {
        Camera::make(
            Some(eye),
            Some(target),
            up,
            fov,
            near,
            far,
            projection_kind(projection)?,
        )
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
            return Err(value_error(format!(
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
    #[pyo3(signature = (projection="perspective", fov=40.0, up=[0.0, 1.0, 0.0], target=None))]
    fn auto(
        projection: &str,
        fov: f64,
        up: [f64; 3],
        target: Option<[f64; 3]>,
    ) -> PyResult<Camera> {
        Camera::make(
            None,
            target,
            up,
            fov,
            None,
            None,
            projection_kind(projection)?,
        )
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
            None => projection_name(self.spec.projection),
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
                "Camera(from the file: eye={:?}, looking along {:?})",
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
            projection_name(s.projection)
        )
    }
}

// ---------------------------------------------------------------- render

/// A string setting parsed by the library's own `FromStr`.
fn parse<T: std::str::FromStr<Err = String>>(name: &str, v: &Bound<'_, PyAny>) -> PyResult<T> {
    let s: String = v
        .extract()
        .map_err(|_| value_error(format!("setting {name}: expected a string, got {v}")))?;
    s.parse()
        .map_err(|e: String| value_error(format!("setting {name}: {e}")))
}

fn int(name: &str, v: &Bound<'_, PyAny>) -> PyResult<u32> {
    if v.is_instance_of::<pyo3::types::PyBool>() {
        return Err(value_error(format!(
            "setting {name}: expected an integer, got {v}"
        )));
    }
    v.extract().map_err(|_| {
        value_error(format!(
            "setting {name}: expected a non-negative integer, got {v}"
        ))
    })
}

fn real(name: &str, v: &Bound<'_, PyAny>) -> PyResult<f32> {
    v.extract::<f64>()
        .map(|x| x as f32)
        .map_err(|_| value_error(format!("setting {name}: expected a number, got {v}")))
}

fn flag(name: &str, v: &Bound<'_, PyAny>) -> PyResult<bool> {
    v.extract()
        .map_err(|_| value_error(format!("setting {name}: expected True or False, got {v}")))
}

/// Everything a render can be told, beside scene, camera and size.
struct Settings {
    options: RenderOptions,
    threads: Option<usize>,
    projection: Option<ProjectionKind>,
    textures: pinhole::scene::retexture::TextureOverride,
    /// False: materials' normal maps are ignored (`--normal-maps off`).
    normal_maps: bool,
}

/// The settings `render` accepts, one line each: the command line's flags
/// under their names with `_` for `-`.
const SETTINGS: &[&str] = &[
    "shading",
    "cull",
    "wireframe",
    "line_algorithm",
    "triangle_algorithm",
    "viewport",
    "accel",
    "max_depth",
    "samples",
    "aperture",
    "focus_distance",
    "shadows",
    "threads",
    "projection",
    "scissor",
    "visibility",
    "shadow_filter",
    "shadow_map_size",
    "cull_frustum",
    "levels",
    "texture",
    "texture_filter",
    "texture_wrap",
    "normal_maps",
];

/// The keyword settings of `render` (and `render_svg`) over the defaults,
/// which are the command line's.
fn parse_settings(settings: Option<&Bound<'_, PyDict>>) -> PyResult<Settings> {
    let mut s = Settings {
        options: RenderOptions::default(),
        threads: None,
        projection: None,
        textures: Default::default(),
        normal_maps: true,
    };
    if let Some(d) = settings {
        for (k, v) in d.iter() {
            apply_setting(&mut s, &k.extract::<String>()?, &v)?;
        }
    }
    Ok(s)
}

fn apply_setting(s: &mut Settings, name: &str, v: &Bound<'_, PyAny>) -> PyResult<()> {
    let (r, t) = (&mut s.options.raster, &mut s.options.trace);
    match name {
        "shading" => (r.shading, t.shading) = (parse(name, v)?, parse(name, v)?),
        "cull" => r.cull = parse(name, v)?,
        "visibility" => r.visibility = parse(name, v)?,
        "wireframe" => r.wireframe = flag(name, v)?,
        "line_algorithm" => r.line_algorithm = parse(name, v)?,
        "triangle_algorithm" => r.triangle_algorithm = parse(name, v)?,
        "viewport" => {
            let [x, y, w, h]: [f32; 4] = v.extract().map_err(|_| {
                value_error(format!(
                    "setting viewport: expected (x, y, width, height), got {v}"
                ))
            })?;
            r.viewport = Some(pinhole::camera::Viewport::new(x, y, w, h).map_err(err)?);
        }
        "accel" => t.accel = parse(name, v)?,
        "max_depth" => t.max_depth = int(name, v)?,
        "samples" => t.samples = int(name, v)?,
        "aperture" => t.aperture = real(name, v)?,
        "focus_distance" => t.focus_distance = Some(real(name, v)?),
        "shadows" => (s.options.shadows.enabled, t.shadows) = (flag(name, v)?, flag(name, v)?),
        "shadow_filter" => s.options.shadows.filter = parse(name, v)?,
        "shadow_map_size" => {
            s.options.shadows.map_size = int(name, v)?;
            s.options
                .shadows
                .validate()
                .map_err(|e| value_error(format!("setting {name}: {e}")))?;
        }
        "cull_frustum" => s.options.cull_frustum = flag(name, v)?,
        "levels" => s.options.levels = parse(name, v)?,
        "texture" => {
            let t: String = v.extract().map_err(|_| {
                value_error(format!(
                    "setting texture: expected checker, grid or an image path, got {v}"
                ))
            })?;
            s.textures.texture = Some(t);
        }
        "texture_filter" => s.textures.filter = Some(parse(name, v)?),
        "texture_wrap" => {
            let w: String = v.extract().map_err(|_| {
                value_error(format!("setting texture_wrap: expected a string, got {v}"))
            })?;
            let w = pinhole::scene::retexture::parse_wrap(&w)
                .map_err(|e| value_error(format!("setting {name}: {e}")))?;
            s.textures.wrap = Some(w);
        }
        "normal_maps" => s.normal_maps = flag(name, v)?,
        "threads" => {
            let n = int(name, v)? as usize;
            if n == 0 || n > MAX_THREADS {
                return Err(value_error(format!(
                    "setting threads: {n} must lie in 1..={MAX_THREADS}"
                )));
            }
            s.threads = Some(n);
        }
        "projection" => {
            let p: String = v.extract().map_err(|_| {
                value_error(format!("setting projection: expected a string, got {v}"))
            })?;
            s.projection = Some(projection_kind(&p)?);
        }
        "scissor" => {
            let [x, y, width, height]: [u32; 4] = v.extract().map_err(|_| {
                value_error(format!(
                    "setting scissor: expected (x, y, width, height) in whole pixels, got {v}"
                ))
            })?;
            let sc = pinhole::frame::Scissor {
                x,
                y,
                width,
                height,
            };
            (r.scissor, t.scissor) = (Some(sc), Some(sc));
        }
        _ => {
            return Err(PyTypeError::new_err(format!(
                "render() got an unknown setting '{name}' (known: {})",
                SETTINGS.join(", ")
            )))
        }
    }
    Ok(())
}

/// Renders `scene` seen by `camera` (None: framed automatically) at
/// `width`×`height` with the rasterizer or the ray tracer; returns a dict
/// of numpy arrays for the requested `outputs`:
///
/// - `color`: H×W×3 uint8 sRGB, or float32 linear RGB with `linear=True`;
/// - `depth`: H×W float32 view depth (distance from the eye plane along the
///   view axis, scene units), +inf for background;
/// - `normal`: H×W×3 float32 unit world normals facing the viewer, 0 for
///   background;
/// - `instance_id`: H×W int32, the visible object's index (mesh objects in
///   the order added, then spheres, then planes), −1 for background;
/// - `triangle_id`: H×W int32, the visible triangle's index in its mesh
///   (0 for spheres and planes), −1 for background.
///
/// Settings (keyword arguments) are the command line's flags; see
/// `pinhole.SETTINGS`. The GIL is released while rendering.
#[pyfunction]
#[pyo3(signature = (scene, camera=None, width=640, height=480, renderer="raster", outputs=None, linear=false, **settings))]
#[allow(clippy::too_many_arguments)]
fn render<'py>(
    py: Python<'py>,
    scene: &Scene,
    camera: Option<Camera>,
    width: i64,
    height: i64,
    renderer: &str,
    outputs: Option<&Bound<'py, PyAny>>,
    linear: bool,
    settings: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let (width, height) = match (u32::try_from(width), u32::try_from(height)) {
        (Ok(w), Ok(h)) => (w, h),
        _ => {
            return Err(value_error(format!(
                "image size {width}x{height}: width and height must be positive"
            )))
        }
    };
    check_size(width, height).map_err(err)?;
    let renderer: Renderer = renderer.parse().map_err(|e: String| value_error(e))?;
    let wanted: Vec<String> = match outputs {
        None => OUTPUTS.iter().map(|s| s.to_string()).collect(),
        Some(o) if o.is_instance_of::<PyString>() => vec![o.extract()?],
        Some(o) => o.extract().map_err(|_| {
            PyTypeError::new_err(format!("outputs: expected a sequence of names, got {o}"))
        })?,
    };
    if wanted.is_empty() {
        return Err(value_error(format!(
            "outputs is empty: ask for some of {}",
            OUTPUTS.join(", ")
        )));
    }
    for w in &wanted {
        if !OUTPUTS.contains(&w.as_str()) {
            return Err(value_error(format!(
                "unknown output '{w}' (expected {})",
                OUTPUTS.join(", ")
            )));
        }
    }
    let mut s = parse_settings(settings)?;
    s.options.renderer = renderer;
    s.options.aux = wanted
        .iter()
        .any(|w| matches!(w.as_str(), "normal" | "instance_id" | "triangle_id"));
    let camera = camera.unwrap_or(Camera {
        spec: CameraSpec::default(),
        fixed: None,
    });
    let projection = s.projection;
    let mut scene = scene.inner.clone();
    if !s.normal_maps {
        pinhole::scene::normal_map::strip_normal_maps(&mut scene);
    }
    let (options, threads, textures) = (s.options, s.threads, s.textures);
    let srgb = !linear && wanted.iter().any(|w| w == "color");
    let start = std::time::Instant::now();
    let (frame, mut srgb_bytes, warnings) = py
        .detach(move || {
            let mut run = move || -> pinhole::Result<_> {
                let camera = camera.resolve(&scene, width, height, projection)?;
                let warnings = if textures != Default::default() {
                    pinhole::scene::retexture::apply(&mut scene, &textures)?
                } else {
                    Vec::new()
                };
                pinhole::render::light_if_unlit(&mut scene, &camera);
                let frame =
                    pinhole::render::render(&scene, &camera, width, height, &options, None)?;
                // sRGB encoding too runs without the GIL.
                let bytes = srgb.then(|| pinhole::output::to_srgb8(&frame.fb));
                Ok((frame, bytes, warnings))
            };
            match threads {
                None => run(),
                Some(n) => rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .build()
                    .map_err(|e| pinhole::Error::invalid(format!("cannot start {n} threads: {e}")))?
                    .install(run),
            }
        })
        .map_err(err)?;
    let library_ms = start.elapsed().as_secs_f64() * 1e3;
    for w in warnings {
        PyErr::warn(
            py,
            &py.get_type::<pyo3::exceptions::PyUserWarning>(),
            &std::ffi::CString::new(format!("setting texture: {w}")).unwrap_or_default(),
            1,
        )?;
    }
    let (h, w) = (height as usize, width as usize);
    let out = PyDict::new(py);
    let fb = frame.fb;
    let mut aux = frame.aux;
    for name in &wanted {
        match name.as_str() {
            "color" if linear => {
                let v: Vec<f32> = fb.color.iter().flat_map(|c| c.to_array()).collect();
                out.set_item("color", v.into_pyarray(py).reshape([h, w, 3])?)?;
            }
            "color" => {
                let v = srgb_bytes
                    .take()
                    .unwrap_or_else(|| pinhole::output::to_srgb8(&fb));
                out.set_item("color", v.into_pyarray(py).reshape([h, w, 3])?)?;
            }
            "depth" => out.set_item("depth", fb.depth.clone().into_pyarray(py).reshape([h, w])?)?,
            "normal" => {
                let a = aux.as_ref().expect("aux requested");
                let v: Vec<f32> = a.normal.iter().flat_map(|n| n.to_array()).collect();
                out.set_item("normal", v.into_pyarray(py).reshape([h, w, 3])?)?;
            }
            "instance_id" => {
                let a = aux.as_mut().expect("aux requested");
                let v = std::mem::take(&mut a.instance_id);
                out.set_item("instance_id", v.into_pyarray(py).reshape([h, w])?)?;
            }
            "triangle_id" => {
                let a = aux.as_mut().expect("aux requested");
                let v = std::mem::take(&mut a.triangle_id);
                out.set_item("triangle_id", v.into_pyarray(py).reshape([h, w])?)?;
            }
            _ => {}
        }
    }
    let stats = PyDict::new(py);
    match &frame.stats {
        FrameStats::Raster(r) => {
            stats.set_item("triangles", r.setup.triangles)?;
            stats.set_item("culled", r.setup.culled)?;
            stats.set_item("clipped", r.setup.clipped)?;
            stats.set_item("drawn", r.setup.binned)?;
            stats.set_item("pixels_shaded", r.shaded)?;
            stats.set_item("shadow_passes", r.shadow.passes)?;
            stats.set_item("shadow_ms", r.shadow.time.as_secs_f64() * 1e3)?;
        }
        FrameStats::Trace(t) => {
            stats.set_item("accel", t.accel.kind.name())?;
            stats.set_item("build_ms", t.accel.build.as_secs_f64() * 1e3)?;
            stats.set_item("primary_rays", t.primary_rays)?;
            stats.set_item("shadow_rays", t.shadow_rays)?;
            stats.set_item("secondary_rays", t.secondary_rays)?;
        }
    }
    if let Some(c) = &frame.cull {
        stats.set_item("nodes_tested", c.nodes_tested)?;
        stats.set_item("nodes_outside", c.nodes_outside)?;
        stats.set_item("nodes_inside", c.nodes_inside)?;
        stats.set_item("objects_culled", c.objects_culled)?;
        stats.set_item("triangles_culled", c.triangles_culled)?;
    }
    if let Some((c, _)) = &frame.casters {
        stats.set_item("caster_passes", c.passes)?;
        stats.set_item("casters_kept", c.kept)?;
        stats.set_item("casters_culled", c.culled)?;
    }
    // The library call alone (camera, lights, render, sRGB encoding), for
    // overhead measurements.
    stats.set_item("library_ms", library_ms)?;
    out.set_item("_stats", stats)?;
    Ok(out)
}

/// PNG bytes of an H×W×3 image: uint8 sRGB, or float32/float64 linear RGB
/// (encoded to sRGB as `render` does).
#[pyfunction]
fn encode_png<'py>(py: Python<'py>, image: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyBytes>> {
    let (bytes, wu, hu) = rgb8_image(py, image)?;
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image_rgb(&bytes, wu, hu)
        .map_err(|e| value_error(format!("PNG encoding failed: {e}")))?;
    Ok(PyBytes::new(py, &png))
}

/// The sRGB bytes of an H×W×3 image (uint8 sRGB, or float linear RGB
/// encoded as `render` does), with its width and height.
fn rgb8_image(py: Python<'_>, image: &Bound<'_, PyAny>) -> PyResult<(Vec<u8>, u32, u32)> {
    let np = py.import("numpy")?;
    let arr = np.call_method1("asarray", (image,))?;
    let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
    if shape.len() != 3 || shape[2] != 3 || shape[0] == 0 || shape[1] == 0 {
        return Err(value_error(format!(
            "image: expected an array of shape (H, W, 3), got {shape:?}"
        )));
    }
    let (h, w) = (shape[0], shape[1]);
    let arr = np.call_method1("ascontiguousarray", (arr,))?;
    let untyped = arr.cast::<numpy::PyUntypedArray>()?;
    let bytes: Vec<u8> = if untyped.dtype().is_equiv_to(&numpy::dtype::<u8>(py)) {
        let a: PyReadonlyArray2<u8> = arr.call_method1("reshape", ((h, w * 3),))?.extract()?;
        a.as_slice()?.to_vec()
    } else {
        let a: PyReadonlyArray2<f32> = np
            .call_method1(
                "ascontiguousarray",
                (arr.call_method1("reshape", ((h, w * 3),))?, "float32"),
            )?
            .extract()?;
        let enc = pinhole::color::SrgbEncoder::new();
        a.as_slice()?.iter().map(|&c| enc.encode(c)).collect()
    };
    let (wu, hu) = (
        u32::try_from(w).map_err(|_| value_error("image too wide"))?,
        u32::try_from(h).map_err(|_| value_error("image too tall"))?,
    );
    Ok((bytes, wu, hu))
}

/// The CMYK inks of an H×W×3 image (uint8 sRGB, or float linear RGB) as
/// an H×W×4 uint8 array, C, M, Y, K per pixel, 0 = no ink, 255 = full:
/// `K = min(C, M, Y)` with under-colour removal, as `pinhole render
/// --cmyk-tiff` stores them.
#[pyfunction]
fn cmyk<'py>(py: Python<'py>, image: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let (rgb, w, h) = rgb8_image(py, image)?;
    let inks = pinhole::color::cmyk::cmyk8_from_rgb8(&rgb);
    Ok(inks
        .into_pyarray(py)
        .reshape([h as usize, w as usize, 4])?
        .into_any())
}

/// Writes an H×W×3 image as an uncompressed CMYK8 TIFF (`pinhole render
/// --cmyk-tiff`).
#[pyfunction]
fn write_cmyk_tiff(py: Python<'_>, path: PathBuf, image: &Bound<'_, PyAny>) -> PyResult<()> {
    let (rgb, w, h) = rgb8_image(py, image)?;
    py.detach(|| pinhole::output::cmyk::write_cmyk_tiff_rgb8(&rgb, w, h, &path))
        .map_err(err)
}

/// Writes an H×W×3 image's four separations, `PREFIX.c.png` … `PREFIX.k.png`
/// (grey plates, ink dark), as `pinhole render --cmyk-separations`; returns
/// the paths.
#[pyfunction]
fn write_cmyk_separations(
    py: Python<'_>,
    prefix: PathBuf,
    image: &Bound<'_, PyAny>,
) -> PyResult<Vec<PathBuf>> {
    let (rgb, w, h) = rgb8_image(py, image)?;
    let paths = py
        .detach(|| pinhole::output::cmyk::write_separations_rgb8(&rgb, w, h, &prefix))
        .map_err(err)?;
    Ok(paths.to_vec())
}

/// The raster scan-out of an H×W×3 image under a video `mode` (`640x480@60`,
/// `800x600@60`, `1280x720@60`, `1920x1080@60` or `custom:…` as `pinhole
/// scanout --mode`; the image must have the mode's active size) for
/// `frames` frames: a dict of equal-length numpy arrays, one entry per
/// pixel-clock tick: `tick` (uint64), `x`, `y` (uint32, positions in the
/// total line and frame), `rgb` (N×3 uint8, black while blank), `hsync`,
/// `vsync`, `blank` (bool; sync levels on the wire, polarity applied).
#[pyfunction]
#[pyo3(signature = (image, mode="640x480@60", frames=1))]
fn scanout<'py>(
    py: Python<'py>,
    image: &Bound<'py, PyAny>,
    mode: &str,
    frames: u32,
) -> PyResult<Bound<'py, PyDict>> {
    let (rgb, w, h) = rgb8_image(py, image)?;
    let mode: pinhole::output::scanout::VideoMode =
        mode.parse().map_err(|e: String| value_error(e))?;
    let scan = pinhole::output::scanout::ScanOut::new(mode, w, h, &rgb, frames).map_err(err)?;
    let n = scan.len();
    let (mut tick, mut x, mut y) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    let (mut colour, mut hs, mut vs, mut bl) = (
        Vec::with_capacity(3 * n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    for smp in scan {
        tick.push(smp.tick);
        x.push(smp.x);
        y.push(smp.y);
        colour.extend_from_slice(&smp.rgb);
        hs.push(smp.hsync);
        vs.push(smp.vsync);
        bl.push(smp.blank);
    }
    let out = PyDict::new(py);
    out.set_item("tick", tick.into_pyarray(py))?;
    out.set_item("x", x.into_pyarray(py))?;
    out.set_item("y", y.into_pyarray(py))?;
    out.set_item("rgb", colour.into_pyarray(py).reshape([n, 3])?)?;
    out.set_item("hsync", hs.into_pyarray(py))?;
    out.set_item("vsync", vs.into_pyarray(py))?;
    out.set_item("blank", bl.into_pyarray(py))?;
    Ok(out)
}

/// Writes the scan-out of an H×W×3 image (see `scanout`) as a VCD waveform
/// that GTKWave opens (`pinhole scanout`).
#[pyfunction]
#[pyo3(signature = (path, image, mode="640x480@60", frames=1))]
fn write_vcd(
    py: Python<'_>,
    path: PathBuf,
    image: &Bound<'_, PyAny>,
    mode: &str,
    frames: u32,
) -> PyResult<()> {
    let (rgb, w, h) = rgb8_image(py, image)?;
    let mode: pinhole::output::scanout::VideoMode =
        mode.parse().map_err(|e: String| value_error(e))?;
    let scan = pinhole::output::scanout::ScanOut::new(mode, w, h, &rgb, frames).map_err(err)?;
    py.detach(|| pinhole::output::scanout::write_vcd_file(scan, &path))
        .map_err(err)
}

/// The scene's clipped wireframe as SVG text, as `pinhole render -o
/// x.svg` writes it: back faces culled (setting `cull`), shared edges
/// once. Settings as `render` (those of the rasterizer's geometry apply).
#[pyfunction]
#[pyo3(signature = (scene, camera=None, width=640, height=480, **settings))]
fn render_svg(
    py: Python<'_>,
    scene: &Scene,
    camera: Option<Camera>,
    width: u32,
    height: u32,
    settings: Option<&Bound<'_, PyDict>>,
) -> PyResult<String> {
    check_size(width, height).map_err(err)?;
    let s = parse_settings(settings)?;
    let camera = camera.unwrap_or(Camera {
        spec: CameraSpec::default(),
        fixed: None,
    });
    let scene = &scene.inner;
    py.detach(|| -> pinhole::Result<String> {
        let cam = camera.resolve(scene, width, height, s.projection)?;
        let wire = pinhole::render::wireframe(scene, &cam, width, height, &s.options)?;
        Ok(pinhole::raster::lines::vector::svg(
            &wire.segments,
            width,
            height,
            wire.background,
        ))
    })
    .map_err(err)
}

/// PNG encoding through the `image` crate's encoder.
trait WriteRgb {
    fn write_image_rgb(self, bytes: &[u8], w: u32, h: u32) -> image::ImageResult<()>;
}

impl<W: std::io::Write> WriteRgb for image::codecs::png::PngEncoder<W> {
    fn write_image_rgb(self, bytes: &[u8], w: u32, h: u32) -> image::ImageResult<()> {
        use image::ImageEncoder;
        self.write_image(bytes, w, h, image::ExtendedColorType::Rgb8)
    }
}

/// The Python module `pinhole._pinhole`.
#[pymodule]
fn _pinhole(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Scene>()?;
    m.add_class::<Camera>()?;
    m.add_class::<Material>()?;
    m.add_function(wrap_pyfunction!(render, m)?)?;
    m.add_function(wrap_pyfunction!(encode_png, m)?)?;
    m.add_function(wrap_pyfunction!(cmyk, m)?)?;
    m.add_function(wrap_pyfunction!(write_cmyk_tiff, m)?)?;
    m.add_function(wrap_pyfunction!(write_cmyk_separations, m)?)?;
    m.add_function(wrap_pyfunction!(scanout, m)?)?;
    m.add_function(wrap_pyfunction!(write_vcd, m)?)?;
    m.add_function(wrap_pyfunction!(render_svg, m)?)?;
    m.add("BUILTIN_SCENES", pinhole::scene::builtin::NAMES.to_vec())?;
    m.add(
        "SHAPES",
        pinhole::geometry::procedural::SHAPE_NAMES.to_vec(),
    )?;
    m.add("PinholeError", m.py().get_type::<PinholeError>())?;
    m.add("SETTINGS", SETTINGS.to_vec())?;
    m.add("OUTPUTS", OUTPUTS.to_vec())?;
    Ok(())
}
