//! The scene model: objects (a mesh placed in the world with its materials),
//! lights and the ambient term. It knows neither renderer nor file format.
//!
//! Produced by loaders (`scene::load`) and `scene::default_scene`; consumed by
//! the renderers through [`DrawList`].

pub mod default;
pub mod draw;
pub mod light;
pub mod load;
pub mod material;

use std::sync::Arc;

use glam::{Mat4, Vec3};

use crate::geometry::{Aabb, Mesh};
pub use draw::DrawList;

pub use light::{Light, LightKind};
pub use material::Material;

/// A mesh placed in the world (the notes' ORC → WC modelling transform).
#[derive(Clone, Debug)]
pub struct Object {
    /// A name for messages.
    pub name: String,
    /// The geometry, shared between instances.
    pub mesh: Arc<Mesh>,
    /// The modelling transform, `P_WC = world_from_object · P_ORC`.
    pub world_from_object: Mat4,
    /// The materials the mesh's `material_ids` index; never empty.
    pub materials: Vec<Material>,
}

/// An analytic sphere: the ray tracer intersects it exactly; the
/// rasterizer draws a fine tessellation of it.
#[derive(Clone, Debug)]
pub struct Sphere {
    /// A name for messages.
    pub name: String,
    /// World centre.
    pub center: Vec3,
    /// Radius (positive).
    pub radius: f32,
    /// Its material.
    pub material: Material,
}

/// An infinite plane through `point` facing `normal`: the ray tracer
/// intersects it by the notes' formula; the rasterizer draws a square large
/// enough to reach past the far plane of any camera framing the scene.
#[derive(Clone, Debug)]
pub struct Plane {
    /// A name for messages.
    pub name: String,
    /// A point on the plane.
    pub point: Vec3,
    /// The unit normal of the front side.
    pub normal: Vec3,
    /// Its material.
    pub material: Material,
}

impl Plane {
    /// The plane's coefficients `(a, b, c, d)` with `a x + b y + c z + d = 0`.
    pub fn coefficients(&self) -> glam::Vec4 {
        self.normal.extend(-self.normal.dot(self.point))
    }
}

/// Everything a renderer draws.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The objects.
    pub objects: Vec<Object>,
    /// Analytic spheres.
    pub spheres: Vec<Sphere>,
    /// Infinite planes.
    pub planes: Vec<Plane>,
    /// The light sources.
    pub lights: Vec<Light>,
    /// `I_a`, the ambient light intensity per channel.
    pub ambient: Vec3,
    /// The colour of pixels nothing covers (linear).
    pub background: Vec3,
    /// The region automatic framing should fit, when not the whole scene
    /// (the default scene frames its shapes, not its large floor).
    pub focus: Option<Aabb>,
}

impl Default for Scene {
    fn default() -> Self {
        Scene {
            objects: Vec::new(),
            spheres: Vec::new(),
            planes: Vec::new(),
            lights: Vec::new(),
            ambient: Vec3::splat(0.1),
            background: Vec3::new(0.02, 0.02, 0.025),
            focus: None,
        }
    }
}

impl Scene {
    /// Adds a mesh with one material under a world transform.
    pub fn add(&mut self, name: &str, mesh: Mesh, world_from_object: Mat4, material: Material) {
        self.objects.push(Object {
            name: name.to_string(),
            mesh: Arc::new(mesh),
            world_from_object,
            materials: vec![material],
        });
    }

    /// The world-space box around every object and sphere (infinite
    /// planes have none).
    pub fn bounds(&self) -> Aabb {
        let meshes = self.objects.iter().fold(Aabb::EMPTY, |b, o| {
            b.union(&o.mesh.bounds().transformed(&o.world_from_object))
        });
        self.spheres.iter().fold(meshes, |b, s| {
            b.union(&Aabb {
                min: s.center - Vec3::splat(s.radius),
                max: s.center + Vec3::splat(s.radius),
            })
        })
    }

    /// The region to frame: `focus` if set, else the whole scene.
    pub fn framing_bounds(&self) -> Aabb {
        self.focus.unwrap_or_else(|| self.bounds())
    }

    /// The total number of mesh triangles (analytic primitives not counted).
    pub fn triangle_count(&self) -> usize {
        self.objects.iter().map(|o| o.mesh.triangle_count()).sum()
    }

    /// Checks the analytic primitives: finite, positive radii, non-zero
    /// normals.
    pub fn validate(&self) -> crate::Result<()> {
        for s in &self.spheres {
            if !(s.center.is_finite() && s.radius.is_finite() && s.radius > 0.0) {
                return Err(crate::Error::invalid(format!(
                    "sphere '{}': centre {} and radius {} must be finite, the radius positive",
                    s.name, s.center, s.radius
                )));
            }
        }
        for p in &self.planes {
            if !(p.point.is_finite() && p.normal.is_finite() && p.normal.length() > 0.0) {
                return Err(crate::Error::invalid(format!(
                    "plane '{}': point {} and normal {} must be finite, the normal non-zero",
                    p.name, p.point, p.normal
                )));
            }
        }
        Ok(())
    }

    /// Two lights that show a model well from a camera looking from
    /// `eye_dir` (unit, from the model towards the eye) with up vector `up`:
    /// a warm key light above and to the left, a cool fill from the right.
    pub fn add_default_lights(&mut self, center: Vec3, radius: f32, eye_dir: Vec3, up: Vec3) {
        let right = up.cross(eye_dir).normalize_or_zero();
        let up = eye_dir.cross(right);
        let key = center + radius * 3.0 * (eye_dir + up * 0.9 - right * 0.7);
        let fill = center + radius * 3.0 * (eye_dir + right * 1.2 - up * 0.2);
        self.lights
            .push(Light::point(key, Vec3::new(0.95, 0.9, 0.8)));
        self.lights
            .push(Light::point(fill, Vec3::new(0.25, 0.3, 0.4)));
    }
}
