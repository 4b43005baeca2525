//! The `Scene` class: wraps `pinhole::scene::Scene` (nodes, mesh
//! instances, spheres, planes, lights) and the cameras of the file it was
//! loaded from. Built by Python code (or `Scene.load` / `Scene.builtin`),
//! consumed by `render`, `render_svg` and `Camera`.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use glam::{Vec2, Vec3};
use numpy::{PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;

use pinhole::geometry::Mesh;
use pinhole::render::SceneCache;
use pinhole::scene::{Light, LightType, Plane, Scene as RsScene, Sphere};

use crate::convert::{array2, vec3};
use crate::errors::{err, settings_error};
use crate::material::Material;

/// A scene: a graph of nodes with local transforms, mesh instances hanging
/// from nodes, analytic spheres and planes, lights, ambient light and a
/// background colour. A scene without lights is given two default lights
/// placed for the camera when rendered (as the command line does).
#[pyclass(module = "pinhole._pinhole", name = "Scene")]
#[derive(Clone)]
pub(crate) struct Scene {
    pub(crate) inner: RsScene,
    /// The file's cameras (glTF), by name, for `Camera.from_scene`.
    pub(crate) cameras: Vec<(String, pinhole::camera::Camera)>,
    /// What `render` derived from this scene, kept for its next render
    /// (`pinhole::render::SceneCache`: keyed by the scene's contents, so
    /// edits need no notice). Renders of one scene take turns on it.
    pub(crate) cache: Arc<Mutex<SceneCache>>,
    /// The buffers of this scene's frames that numpy has freed, for its
    /// next renders (`crate::lend`).
    pub(crate) pool: Arc<crate::lend::Pool>,
}

impl Scene {
    /// A scene object around `inner` with an empty cache.
    pub(crate) fn wrap(inner: RsScene, cameras: Vec<(String, pinhole::camera::Camera)>) -> Self {
        Scene {
            inner,
            cameras,
            cache: Arc::new(Mutex::new(SceneCache::new())),
            pool: Arc::default(),
        }
    }
}

fn check_node(scene: &RsScene, node: usize, what: &str) -> PyResult<()> {
    if node < scene.nodes.len() {
        Ok(())
    } else {
        Err(settings_error(format!(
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
        Scene::wrap(RsScene::default(), Vec::new())
    }

    /// Loads a scene file: any format the library reads (see the README).
    /// Loader warnings are issued as Python `UserWarning`s.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let (scene, cameras, warnings) = crate::errors::detach(py, || {
            pinhole::scene::load::load_scene(&path).map(|l| (l.scene, l.cameras, l.warnings))
        })?
        .map_err(err)?;
        for w in warnings {
            PyErr::warn(
                py,
                &py.get_type::<pyo3::exceptions::PyUserWarning>(),
                &std::ffi::CString::new(format!("{}: {w}", path.display())).unwrap_or_default(),
                1,
            )?;
        }
        Ok(Scene::wrap(scene, cameras))
    }

    /// A built-in scene of `pinhole render --builtin NAME`: `default`
    /// (shapes on a floor, what `pinhole render` draws without a model),
    /// `field` (2,500 instanced shapes, the culling demo), `stadium` (the
    /// teapot in a stadium) or `lights` (one light of each kind).
    #[staticmethod]
    #[pyo3(signature = (name="default"))]
    fn builtin(name: &str) -> PyResult<Self> {
        Ok(Scene::wrap(
            pinhole::scene::builtin::builtin(name).map_err(err)?,
            Vec::new(),
        ))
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
        let m = crate::convert::transform(transform, "transform")?;
        Ok(self.inner.add_node(parent, name, m))
    }

    /// Replaces a node's local transform (objects below it follow).
    fn set_transform(&mut self, node: usize, transform: &Bound<'_, PyAny>) -> PyResult<()> {
        check_node(&self.inner, node, "node")?;
        let m = crate::convert::transform(Some(transform), "transform")?;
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
            return Err(settings_error(format!(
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
                return Err(settings_error(format!(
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
                return Err(settings_error(format!(
                    "normals: row {i} has a non-finite entry"
                )));
            }
        }
        if let Some(uv) = uvs {
            let a: PyReadonlyArray2<f32> = array2(uv, "uvs", 2, "fiu", "float32")?;
            if a.shape()[0] != n {
                return Err(settings_error(format!(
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
        let m = crate::convert::transform(transform, "transform")?;
        if let Some(node) = node {
            check_node(&self.inner, node, "node")?;
            if transform.is_some() {
                return Err(PyTypeError::new_err(
                    "add_mesh: give node or transform, not both (set the node's transform instead)",
                ));
            }
        }
        let mesh =
            crate::errors::detach(py, move || mesh.validate(name).map(|()| mesh))?.map_err(err)?;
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
            return Err(settings_error(format!(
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

    /// Adds an instance of object `instance` of another scene `source` (its
    /// mesh shared, not copied) on `node` of this one, with `material`
    /// replacing its materials when given; returns the new instance id.
    /// Lets a mesh be converted once and placed in many scenes.
    #[pyo3(signature = (source, instance, node, material=None))]
    fn add_object_from(
        &mut self,
        source: &Scene,
        instance: usize,
        node: usize,
        material: Option<Material>,
    ) -> PyResult<usize> {
        let Some(o) = source.inner.objects.get(instance) else {
            return Err(settings_error(format!(
                "instance {instance} does not exist in the source scene (it has {} objects)",
                source.inner.objects.len()
            )));
        };
        check_node(&self.inner, node, "node")?;
        let materials = match material {
            Some(m) => vec![m.inner],
            None => o.materials.clone(),
        };
        Ok(self
            .inner
            .add_instance(node, &o.name, o.mesh.clone(), materials))
    }

    /// A copy of this scene (meshes and textures shared, not copied).
    fn copy(&self) -> Scene {
        self.clone()
    }

    fn __copy__(&self) -> Scene {
        self.clone()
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
                None => Err(settings_error(format!("a {kind} light needs a {what}"))),
            }
        };
        let nonzero = |v: Vec3| -> PyResult<Vec3> {
            if v.length() > 0.0 {
                Ok(v)
            } else {
                Err(settings_error("direction must not be zero"))
            }
        };
        let light = match kind.parse::<LightType>().map_err(settings_error)? {
            LightType::Point => Light::point(need(position, "position")?, color),
            LightType::Directional => {
                Light::directional(nonzero(need(direction, "direction")?)?, color)
            }
            LightType::Spot => {
                if !(cone_angle > 0.0 && cone_angle <= 180.0) {
                    return Err(settings_error(format!(
                        "cone_angle {cone_angle} must lie in (0, 180] degrees"
                    )));
                }
                if !(falloff.is_finite() && falloff >= 0.0) {
                    return Err(settings_error(format!(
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
        };
        let a = vec3(attenuation, "attenuation")?;
        if a.min_element() < 0.0 || a == Vec3::ZERO {
            return Err(settings_error(format!(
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
            return Err(settings_error(format!("radius {radius} must be positive")));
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
            return Err(settings_error("normal must not be zero"));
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
