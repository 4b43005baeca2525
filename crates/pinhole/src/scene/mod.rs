//! The scene model: a scene graph of nodes (a local transform and
//! children), objects (a mesh instance hanging from a node, with its
//! materials), analytic spheres and planes, lights and the ambient term. It
//! knows neither renderer nor file format.
//!
//! Produced by loaders (`scene::load`) and `scene::default_scene`; consumed by
//! the renderers through [`DrawList`].
//!
//! The graph is an arena: `Scene::nodes[0]` is the root (identity
//! transform); every other node has one parent. An object's
//! `world_from_object` is the product of the local transforms from the root
//! down to its node, kept current by [`Scene::add_instance`],
//! [`Scene::set_local`] and [`Scene::update_transforms`]. Instancing is one
//! `Arc<Mesh>` in several objects. Analytic spheres and planes are given in
//! world coordinates and belong to the root.

pub mod builtin;
pub mod cull;
pub mod default;
pub mod draw;
pub mod field;
pub mod file;
pub mod light;
pub mod light_kinds;
pub mod load;
pub mod material;
pub mod retexture;
pub mod texture;

use std::sync::Arc;

use glam::{Mat4, Vec3};

use crate::geometry::{Aabb, Mesh};
pub use draw::DrawList;

pub use light::{Light, LightKind};
pub use material::{AlphaMode, Material};
pub use texture::{Filter, Sampler, Texture, TextureMap, UvFootprint, Wrap};

/// The index of a node in [`Scene::nodes`].
pub type NodeId = usize;

/// A node of the scene graph: a local transform (the notes' modelling
/// transforms compose down the tree), children, and the objects hung on it.
#[derive(Clone, Debug)]
pub struct Node {
    /// A name for messages and statistics.
    pub name: String,
    /// The parent, `None` only for the root.
    pub parent: Option<NodeId>,
    /// Children, in insertion order.
    pub children: Vec<NodeId>,
    /// `parent_from_node`: the node's transform relative to its parent.
    pub local: Mat4,
    /// Indices into [`Scene::objects`] of the objects on this node.
    pub objects: Vec<usize>,
}

impl Node {
    fn new(name: &str, parent: Option<NodeId>, local: Mat4) -> Node {
        Node {
            name: name.to_string(),
            parent,
            children: Vec::new(),
            local,
            objects: Vec::new(),
        }
    }
}

/// A mesh placed in the world (the notes' ORC → WC modelling transform).
#[derive(Clone, Debug)]
pub struct Object {
    /// A name for messages.
    pub name: String,
    /// The geometry, shared between instances.
    pub mesh: Arc<Mesh>,
    /// The modelling transform, `P_WC = world_from_object · P_ORC`: the
    /// world transform of `node`, derived (see the module docs).
    pub world_from_object: Mat4,
    /// The materials the mesh's `material_ids` index; never empty.
    pub materials: Vec<Material>,
    /// The node this object hangs from.
    pub node: NodeId,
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
    /// The scene graph; `nodes[0]` is the root.
    pub nodes: Vec<Node>,
    /// The objects (mesh instances), each on a node.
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
            nodes: vec![Node::new("root", None, Mat4::IDENTITY)],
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
    /// The root node of the graph.
    pub const ROOT: NodeId = 0;

    /// Adds a mesh with one material on a new child of the root whose local
    /// transform is `world_from_object`; returns the object's index.
    pub fn add(
        &mut self,
        name: &str,
        mesh: Mesh,
        world_from_object: Mat4,
        material: Material,
    ) -> usize {
        let node = self.add_node(Self::ROOT, name, world_from_object);
        self.add_instance(node, name, Arc::new(mesh), vec![material])
    }

    /// Adds a node under `parent` with the transform `parent_from_node`;
    /// returns its id.
    ///
    /// # Panics
    /// If `parent` is not a node of this scene (a programming error).
    pub fn add_node(&mut self, parent: NodeId, name: &str, local: Mat4) -> NodeId {
        assert!(parent < self.nodes.len(), "add_node: no node {parent}");
        let id = self.nodes.len();
        self.nodes.push(Node::new(name, Some(parent), local));
        self.nodes[parent].children.push(id);
        id
    }

    /// Hangs an instance of `mesh` on `node`; returns the object's index.
    /// An empty `materials` gets the default material.
    ///
    /// # Panics
    /// If `node` is not a node of this scene (a programming error).
    pub fn add_instance(
        &mut self,
        node: NodeId,
        name: &str,
        mesh: Arc<Mesh>,
        mut materials: Vec<Material>,
    ) -> usize {
        assert!(node < self.nodes.len(), "add_instance: no node {node}");
        if materials.is_empty() {
            materials.push(Material::default());
        }
        let index = self.objects.len();
        self.objects.push(Object {
            name: name.to_string(),
            mesh,
            world_from_object: self.world_from_node(node),
            materials,
            node,
        });
        self.nodes[node].objects.push(index);
        index
    }

    /// The world transform of a node: the product of the local transforms
    /// from the root down to it.
    pub fn world_from_node(&self, node: NodeId) -> Mat4 {
        let mut m = self.nodes[node].local;
        let mut at = self.nodes[node].parent;
        while let Some(p) = at {
            m = self.nodes[p].local * m;
            at = self.nodes[p].parent;
        }
        m
    }

    /// Replaces a node's local transform and updates the world transforms
    /// of the objects below it.
    pub fn set_local(&mut self, node: NodeId, local: Mat4) {
        self.nodes[node].local = local;
        let parent = match self.nodes[node].parent {
            Some(p) => self.world_from_node(p),
            None => Mat4::IDENTITY,
        };
        self.propagate(node, parent);
    }

    /// Recomputes every object's `world_from_object` from the graph.
    pub fn update_transforms(&mut self) {
        self.propagate(Self::ROOT, Mat4::IDENTITY);
    }

    fn propagate(&mut self, node: NodeId, world_from_parent: Mat4) {
        // An explicit stack: glTF files may nest deeply.
        let mut stack = vec![(node, world_from_parent)];
        while let Some((n, parent)) = stack.pop() {
            let world = parent * self.nodes[n].local;
            for &o in &self.nodes[n].objects {
                self.objects[o].world_from_object = world;
            }
            stack.extend(self.nodes[n].children.iter().map(|&c| (c, world)));
        }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::procedural::cube;

    #[test]
    fn world_transforms_compose_down_the_graph_and_follow_set_local() {
        let mut s = Scene::default();
        let arm = s.add_node(Scene::ROOT, "arm", Mat4::from_translation(Vec3::X));
        let hand = s.add_node(arm, "hand", Mat4::from_scale(Vec3::splat(2.0)));
        let mesh = Arc::new(cube(1.0).unwrap());
        let a = s.add_instance(hand, "a", mesh.clone(), Vec::new());
        let b = s.add_instance(arm, "b", mesh.clone(), Vec::new());
        let p = |s: &Scene, o: usize| s.objects[o].world_from_object.transform_point3(Vec3::ONE);
        assert_eq!(p(&s, a), Vec3::new(3.0, 2.0, 2.0));
        assert_eq!(p(&s, b), Vec3::new(2.0, 1.0, 1.0));
        s.set_local(arm, Mat4::from_translation(Vec3::Y));
        assert_eq!(p(&s, a), Vec3::new(2.0, 3.0, 2.0));
        assert_eq!(p(&s, b), Vec3::new(1.0, 2.0, 1.0));
        // Instancing: both objects share one mesh.
        assert!(Arc::ptr_eq(&s.objects[a].mesh, &s.objects[b].mesh));
        assert_eq!(s.nodes[hand].parent, Some(arm));
        assert_eq!(s.nodes[Scene::ROOT].children, vec![arm]);
        assert_eq!(s.objects[a].materials.len(), 1);
    }
}
