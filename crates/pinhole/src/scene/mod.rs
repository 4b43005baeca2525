//! The scene model: a scene graph of nodes (a local transform and
//! children), objects (a mesh instance hanging from a node, with its
//! materials), analytic spheres and planes, lights and the ambient term. It
//! knows neither renderer nor file format.
//!
//! Produced by loaders (`scene::load`) and `scene::default::scene`; consumed by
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
pub mod camera;
pub mod cull;
pub mod default;
pub mod draw;
pub mod emitters;
pub mod environment;
pub mod field;
pub mod file;
pub mod light;
pub mod light_kinds;
pub mod load;
pub mod material;
pub mod normal_map;
pub mod primitives;
pub mod retexture;
pub mod room;
pub mod texture;

use std::ops::Range;
use std::sync::Arc;

use glam::{Mat3, Mat4, Vec3};

use crate::geometry::{Aabb, Mesh};
pub use draw::DrawList;

pub use light::{Light, LightKind, LightType};
pub use material::{AlphaMode, Lighting, Material};
pub use primitives::{PrimitiveKind, PrimitiveMesh, Primitives};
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
#[derive(Clone, Debug, PartialEq)]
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
#[derive(Clone, Debug, PartialEq)]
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

/// What [`Scene::graft`] added, as ids and index ranges in the receiving
/// scene.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Grafted {
    /// `nodes[i]` is the id of the grafted scene's node `i` (its root is
    /// `parent` itself when the root's transform is the identity, else a
    /// new child of `parent`).
    pub nodes: Vec<NodeId>,
    /// The grafted objects, in their order.
    pub objects: Range<usize>,
    /// The grafted analytic spheres.
    pub spheres: Range<usize>,
    /// The grafted planes.
    pub planes: Range<usize>,
    /// The grafted lights.
    pub lights: Range<usize>,
}

/// The scale factor of a similarity's linear part (`None` when it is not
/// one: unequal scales or a shear, to 1e-4 relative).
fn uniform_scale(m: Mat3) -> Option<f32> {
    let (a, b, c) = (m.x_axis, m.y_axis, m.z_axis);
    // Lengths without squaring the components (which would overflow past
    // about 1e19 and underflow below 1e-19).
    let length = |v: Vec3| {
        let big = v.abs().max_element();
        if big > 0.0 {
            big * (v / big).length()
        } else {
            0.0
        }
    };
    let (la, lb, lc) = (length(a), length(b), length(c));
    let s = la;
    if !(s > 0.0 && s.is_finite() && lb > 0.0 && lb.is_finite() && lc > 0.0 && lc.is_finite()) {
        return None;
    }
    // Relative to the lengths (no squares: a scale of 1e20 or 1e-25 is
    // still a similarity), unit columns' dot products for the angles.
    let tol = 5e-5;
    let same = (lb / s - 1.0).abs() <= tol && (lc / s - 1.0).abs() <= tol;
    let unit = |v: Vec3| (v / v.abs().max_element()).normalize();
    let (ua, ub, uc) = (unit(a), unit(b), unit(c));
    let right = 1e-4;
    let orthogonal =
        ua.dot(ub).abs() <= right && ub.dot(uc).abs() <= right && ua.dot(uc).abs() <= right;
    (same && orthogonal).then_some(s)
}

/// An analytic sphere or plane hung on a node of the graph: its shape in
/// the node's coordinates. The world form, which both renderers read, is
/// [`Scene::spheres`]`[index]` (or [`Scene::planes`]), kept current by
/// [`Scene::set_local`] and [`Scene::update_transforms`]; spheres and
/// planes no leaf names are in world coordinates, on the root.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AnalyticLeaf {
    /// The node it hangs from.
    pub node: NodeId,
    /// Its shape, in the node's coordinates.
    pub shape: AnalyticShape,
}

/// The shape of an [`AnalyticLeaf`], in its node's coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AnalyticShape {
    /// `Scene::spheres[index]`: centre and radius. The node's world
    /// transform must be a similarity (rotation, translation, uniform
    /// scale; [`Scene::validate`] refuses others: a sphere would become an
    /// ellipsoid).
    Sphere {
        /// Index into [`Scene::spheres`].
        index: usize,
        /// Centre.
        center: Vec3,
        /// Radius.
        radius: f32,
    },
    /// `Scene::planes[index]`: a point and the front normal (moved by the
    /// inverse transpose, renormalised).
    Plane {
        /// Index into [`Scene::planes`].
        index: usize,
        /// A point on the plane.
        point: Vec3,
        /// The front side's normal.
        normal: Vec3,
    },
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
    /// The colour of pixels nothing covers (linear), when there is no
    /// environment.
    pub background: Vec3,
    /// The environment (`scene::environment`): seen where rays leave the
    /// scene, reflected, refracted, and lighting diffuse surfaces; the
    /// `background` colour when `None`.
    pub environment: Option<Arc<environment::Environment>>,
    /// The region automatic framing should fit, when not the whole scene
    /// (the default scene frames its shapes, not its large floor).
    pub focus: Option<Aabb>,
    /// Sets of points and line segments, each on a node (`scene::primitives`).
    pub primitives: Vec<Primitives>,
    /// The analytic spheres and planes that hang on nodes.
    pub analytic: Vec<AnalyticLeaf>,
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
            environment: None,
            focus: None,
            primitives: Vec::new(),
            analytic: Vec::new(),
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
        let mut moved = vec![
            false;
            if self.analytic.is_empty() {
                0
            } else {
                self.nodes.len()
            }
        ];
        while let Some((n, parent)) = stack.pop() {
            let world = parent * self.nodes[n].local;
            for &o in &self.nodes[n].objects {
                self.objects[o].world_from_object = world;
            }
            if let Some(m) = moved.get_mut(n) {
                *m = true;
            }
            stack.extend(self.nodes[n].children.iter().map(|&c| (c, world)));
        }
        self.update_primitive_transforms();
        // The analytic leaves on the moved subtree.
        for i in 0..self.analytic.len() {
            if moved.get(self.analytic[i].node) == Some(&true) {
                self.place_analytic(i);
            }
        }
    }

    /// Hangs an analytic sphere on `node`: `sphere`'s centre and radius are
    /// in the node's coordinates. Returns its index in [`Scene::spheres`],
    /// which holds its world form.
    ///
    /// # Panics
    /// If `node` is not a node of this scene (a programming error).
    pub fn add_sphere(&mut self, node: NodeId, sphere: Sphere) -> usize {
        let index = self.spheres.len();
        let shape = AnalyticShape::Sphere {
            index,
            center: sphere.center,
            radius: sphere.radius,
        };
        self.spheres.push(sphere);
        self.hang(AnalyticLeaf { node, shape });
        index
    }

    /// Hangs an infinite plane on `node` (point and normal in the node's
    /// coordinates); returns its index in [`Scene::planes`].
    ///
    /// # Panics
    /// If `node` is not a node of this scene (a programming error).
    pub fn add_plane(&mut self, node: NodeId, plane: Plane) -> usize {
        let index = self.planes.len();
        let shape = AnalyticShape::Plane {
            index,
            point: plane.point,
            normal: plane.normal,
        };
        self.planes.push(plane);
        self.hang(AnalyticLeaf { node, shape });
        index
    }

    /// Adds `leaf` (its shape already in the lists) and writes its world
    /// form.
    fn hang(&mut self, leaf: AnalyticLeaf) {
        assert!(leaf.node < self.nodes.len(), "no node {}", leaf.node);
        self.analytic.push(leaf);
        self.place_analytic(self.analytic.len() - 1);
    }

    /// The node each sphere hangs from (the root for world-space ones).
    pub fn sphere_nodes(&self) -> Vec<NodeId> {
        let mut at = vec![Self::ROOT; self.spheres.len()];
        for leaf in &self.analytic {
            if let AnalyticShape::Sphere { index, .. } = leaf.shape {
                if let Some(n) = at.get_mut(index) {
                    *n = leaf.node;
                }
            }
        }
        at
    }

    /// Checks analytic leaf `i`: it names a node and a shape, and a
    /// sphere's node has a similarity for its world transform. The message
    /// says what is wrong.
    pub fn validate_leaf(&self, i: usize) -> std::result::Result<(), String> {
        let Some(leaf) = self.analytic.get(i) else {
            return Err(format!("no analytic leaf {i}"));
        };
        let (what, index, count) = match leaf.shape {
            AnalyticShape::Sphere { index, .. } => ("sphere", index, self.spheres.len()),
            AnalyticShape::Plane { index, .. } => ("plane", index, self.planes.len()),
        };
        let Some(node) = self.nodes.get(leaf.node).filter(|_| index < count) else {
            return Err(format!(
                "analytic leaf {i} names {what} {index} on node {}, which do not both exist",
                leaf.node
            ));
        };
        if let AnalyticShape::Sphere { index, .. } = leaf.shape {
            if uniform_scale(Mat3::from_mat4(self.world_from_node(leaf.node))).is_none() {
                return Err(format!(
                    "sphere '{}' on node '{}': the node's world transform scales unevenly or shears, which would make the sphere an ellipsoid; use a mesh sphere (uv_sphere) there",
                    self.spheres[index].name, node.name
                ));
            }
        }
        Ok(())
    }

    /// Writes leaf `i`'s world form from its node's world transform `W`: a
    /// sphere's centre by `W`, its radius by `W`'s scale (a similarity's;
    /// the cube root of |det| for others, which `validate` refuses); a
    /// plane's point by `W`, its normal by the inverse transpose.
    fn place_analytic(&mut self, i: usize) {
        let leaf = self.analytic[i];
        if leaf.node >= self.nodes.len() {
            return;
        }
        let w = self.world_from_node(leaf.node);
        let linear = Mat3::from_mat4(w);
        match leaf.shape {
            AnalyticShape::Sphere {
                index,
                center,
                radius,
            } => {
                if let Some(s) = self.spheres.get_mut(index) {
                    s.center = w.transform_point3(center);
                    let scale =
                        uniform_scale(linear).unwrap_or_else(|| linear.determinant().abs().cbrt());
                    s.radius = radius * scale;
                }
            }
            AnalyticShape::Plane {
                index,
                point,
                normal,
            } => {
                if let Some(p) = self.planes.get_mut(index) {
                    p.point = w.transform_point3(point);
                    p.normal = (linear.inverse().transpose() * normal).normalize_or_zero();
                }
            }
        }
    }

    /// Moves `other` into this scene below `parent` (a scene within a
    /// scene: a glTF file instanced by a scene file's node).
    ///
    /// Every node of `other` becomes a node here, keeping its local
    /// transform and its children; `other`'s root is `parent` itself when
    /// its transform is the identity (so its objects hang on `parent`), else
    /// a new child of `parent`. Objects move with their materials and
    /// textures; meshes stay the same shared `Arc`s, so grafting one loaded
    /// scene twice (clones of it) shares its meshes. World transforms below
    /// `parent` are computed here.
    ///
    /// What `other` holds in world coordinates (its lights, analytic spheres
    /// and planes) is moved by `parent`'s world transform `W`: positions as
    /// points, directions as vectors (renormalised), plane normals by the
    /// inverse transpose. A light's intensity, attenuation and cone angle
    /// are kept (a scaled instance's lights reach as far as the model's
    /// own). `other`'s ambient, background and focus are not used.
    ///
    /// # Errors
    /// `InvalidParameter` (and this scene unchanged) when `other` has
    /// spheres and `W` is not a similarity (a sphere would become an
    /// ellipsoid), or when `W` is singular.
    ///
    /// # Panics
    /// If `parent` is not a node of this scene (a programming error).
    pub fn graft(&mut self, other: Scene, parent: NodeId) -> crate::Result<Grafted> {
        assert!(parent < self.nodes.len(), "graft: no node {parent}");
        let world = self.world_from_node(parent);
        let linear = Mat3::from_mat4(world);
        let det = linear.determinant();
        if !(det.is_finite() && det != 0.0) {
            return Err(crate::Error::invalid(format!(
                "cannot graft a scene under node '{}': its world transform is singular",
                self.nodes[parent].name
            )));
        }
        let sphere_scale = match (other.spheres.is_empty(), uniform_scale(linear)) {
            (true, _) => 1.0,
            (false, Some(s)) => s,
            (false, None) => {
                return Err(crate::Error::invalid(format!(
                    "cannot graft a scene with analytic spheres under node '{}': its world transform is not a similarity (it would make them ellipsoids)",
                    self.nodes[parent].name
                )))
            }
        };
        let normal_matrix = linear.inverse().transpose();
        let Scene {
            nodes,
            objects,
            spheres,
            planes,
            lights,
            primitives,
            analytic,
            ..
        } = other;
        // Ids first (a child may come before its parent in `other`'s
        // arena), then the nodes, linked through them.
        let root_here = nodes[Self::ROOT].local == Mat4::IDENTITY;
        let base = self.nodes.len();
        let mut ids = Vec::with_capacity(nodes.len());
        let mut next = base;
        for i in 0..nodes.len() {
            if i == Self::ROOT && root_here {
                ids.push(parent);
            } else {
                ids.push(next);
                next += 1;
            }
        }
        let first_object = self.objects.len();
        let mut tops = Vec::new();
        for (i, node) in nodes.into_iter().enumerate() {
            let children: Vec<NodeId> = node.children.iter().map(|&c| ids[c]).collect();
            let objects: Vec<usize> = node.objects.iter().map(|&o| first_object + o).collect();
            if i == Self::ROOT && root_here {
                self.nodes[parent].children.extend(&children);
                self.nodes[parent].objects.extend(&objects);
                tops.extend(children);
                continue;
            }
            let up = match node.parent {
                Some(p) => ids[p],
                None => {
                    self.nodes[parent].children.push(ids[i]);
                    tops.push(ids[i]);
                    parent
                }
            };
            self.nodes.push(Node {
                name: node.name,
                parent: Some(up),
                children,
                local: node.local,
                objects,
            });
        }
        for mut o in objects {
            o.node = ids[o.node];
            o.world_from_object = world;
            self.objects.push(o);
        }
        // Points and lines move with their nodes (their transforms are
        // recomputed by `propagate` below, or here for those on `parent`).
        for mut p in primitives {
            p.node = ids[p.node];
            p.world_from_object = self.world_from_node(p.node);
            self.primitives.push(p);
        }
        // Objects on `parent` itself (from a root mapped onto it) already
        // have `world`; the rest follow from their nodes.
        for top in tops {
            self.propagate(top, world);
        }
        let first_sphere = self.spheres.len();
        self.spheres.extend(spheres.into_iter().map(|mut s| {
            s.center = world.transform_point3(s.center);
            s.radius *= sphere_scale;
            s
        }));
        let first_plane = self.planes.len();
        self.planes.extend(planes.into_iter().map(|mut p| {
            p.point = world.transform_point3(p.point);
            p.normal = (normal_matrix * p.normal).normalize_or(p.normal);
            p
        }));
        // Leaves move with their nodes: their world forms are recomputed.
        for mut leaf in analytic {
            let Some(&node) = ids.get(leaf.node) else {
                continue; // Names no node of `other`: nothing to hang it on.
            };
            leaf.node = node;
            match &mut leaf.shape {
                AnalyticShape::Sphere { index, .. } => *index += first_sphere,
                AnalyticShape::Plane { index, .. } => *index += first_plane,
            }
            self.hang(leaf);
        }
        let first_light = self.lights.len();
        let dir = |d: Vec3| (linear * d).normalize_or(d);
        self.lights.extend(lights.into_iter().map(|mut l| {
            l.kind = match l.kind {
                LightKind::Point { position } => LightKind::Point {
                    position: world.transform_point3(position),
                },
                LightKind::Directional { direction } => LightKind::Directional {
                    direction: dir(direction),
                },
                LightKind::Spot {
                    position,
                    direction,
                    cone_angle,
                    falloff,
                } => LightKind::Spot {
                    position: world.transform_point3(position),
                    direction: dir(direction),
                    cone_angle,
                    falloff,
                },
            };
            l
        }));
        Ok(Grafted {
            nodes: ids,
            objects: first_object..self.objects.len(),
            spheres: first_sphere..self.spheres.len(),
            planes: first_plane..self.planes.len(),
            lights: first_light..self.lights.len(),
        })
    }

    /// The world-space box around every object, sphere, point and line
    /// (infinite planes have none).
    pub fn bounds(&self) -> Aabb {
        let meshes = self.objects.iter().fold(self.primitive_bounds(), |b, o| {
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
        for i in 0..self.analytic.len() {
            self.validate_leaf(i).map_err(crate::Error::invalid)?;
        }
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

    /// A small scene with a hierarchy, a light, a sphere and a plane.
    fn model() -> Scene {
        let mut m = Scene::default();
        let mesh = Arc::new(cube(1.0).unwrap());
        let body = m.add_node(Scene::ROOT, "body", Mat4::from_translation(Vec3::Y));
        let wheel = m.add_node(body, "wheel", Mat4::from_rotation_z(0.5));
        m.add_instance(body, "body", mesh.clone(), vec![Material::plastic(Vec3::X)]);
        m.add_instance(wheel, "wheel", mesh, Vec::new());
        m.lights
            .push(Light::point(Vec3::new(0.0, 2.0, 0.0), Vec3::ONE));
        m.lights
            .push(Light::directional(Vec3::new(0.0, -1.0, 0.0), Vec3::ONE));
        m.planes.push(Plane {
            name: "ground".into(),
            point: Vec3::ZERO,
            normal: Vec3::Y,
            material: Material::default(),
        });
        m
    }

    #[test]
    fn graft_keeps_the_hierarchy_shares_meshes_and_moves_world_things() {
        let model = model();
        let mut s = Scene::default();
        let w = Mat4::from_translation(Vec3::new(5.0, 0.0, 0.0)) * Mat4::from_rotation_y(1.0);
        let a = s.add_node(Scene::ROOT, "a", w);
        let b = s.add_node(Scene::ROOT, "b", Mat4::from_scale(Vec3::new(1.0, 2.0, 3.0)));
        let ga = s.graft(model.clone(), a).unwrap();
        let gb = s.graft(model.clone(), b).unwrap();
        // The identity root maps onto the parent; the rest are new nodes.
        assert_eq!(ga.nodes, vec![a, 3, 4]);
        assert_eq!(gb.nodes, vec![b, 5, 6]);
        assert_eq!(s.nodes[a].children, vec![3]);
        assert_eq!(s.nodes[3].children, vec![4]);
        assert_eq!(s.nodes[4].parent, Some(3));
        assert_eq!(s.nodes[4].local, model.nodes[2].local);
        assert_eq!((ga.objects.clone(), gb.objects.clone()), (0..2, 2..4));
        assert_eq!(s.nodes[3].objects, vec![0]);
        assert_eq!(s.nodes[6].objects, vec![3]);
        assert_eq!(s.objects[3].node, 6);
        // World transforms: the parent's times the model's own.
        for (g, parent) in [(&ga, w), (&gb, s.world_from_node(b))] {
            for (i, o) in g.objects.clone().enumerate() {
                let own = model.objects[i].world_from_object;
                assert!(s.objects[o]
                    .world_from_object
                    .abs_diff_eq(parent * own, 1e-6));
                assert_eq!(
                    s.objects[o].world_from_object,
                    s.world_from_node(s.objects[o].node)
                );
            }
        }
        // Meshes are shared, materials carried.
        assert!(Arc::ptr_eq(&s.objects[0].mesh, &s.objects[2].mesh));
        assert!(Arc::ptr_eq(&s.objects[0].mesh, &model.objects[0].mesh));
        assert_eq!(s.objects[2].materials[0].diffuse, Vec3::X);
        // Lights and planes in world coordinates moved by the parent.
        assert_eq!(ga.lights, 0..2);
        let LightKind::Point { position } = s.lights[0].kind else {
            panic!("a point light")
        };
        assert!(position.abs_diff_eq(w.transform_point3(Vec3::new(0.0, 2.0, 0.0)), 1e-6));
        let LightKind::Directional { direction } = s.lights[3].kind else {
            panic!("a directional light")
        };
        assert!(direction.abs_diff_eq(-Vec3::Y, 1e-6));
        // A plane's normal goes through the inverse transpose: y = 0 under
        // a scale stays y = 0, facing +y.
        assert!(s.planes[1].normal.abs_diff_eq(Vec3::Y, 1e-6));
        // Later edits propagate through the grafted nodes.
        s.set_local(a, Mat4::IDENTITY);
        assert!(s.objects[1]
            .world_from_object
            .abs_diff_eq(model.objects[1].world_from_object, 1e-6));
    }

    #[test]
    fn graft_refuses_spheres_under_a_non_uniform_scale_and_leaves_the_scene_alone() {
        let mut model = model();
        model.spheres.push(Sphere {
            name: "ball".into(),
            center: Vec3::X,
            radius: 1.0,
            material: Material::default(),
        });
        let mut s = Scene::default();
        let squash = s.add_node(
            Scene::ROOT,
            "squash",
            Mat4::from_scale(Vec3::new(1.0, 2.0, 1.0)),
        );
        let e = s.graft(model.clone(), squash).unwrap_err().to_string();
        assert!(e.contains("similarity") && e.contains("squash"), "{e}");
        assert_eq!((s.nodes.len(), s.objects.len(), s.lights.len()), (2, 0, 0));
        // Under a similarity the sphere scales with it.
        let grow = s.add_node(Scene::ROOT, "grow", Mat4::from_scale(Vec3::splat(2.0)));
        let g = s.graft(model, grow).unwrap();
        let ball = &s.spheres[g.spheres.start];
        assert_eq!((ball.center, ball.radius), (Vec3::new(2.0, 0.0, 0.0), 2.0));
    }

    #[test]
    fn graft_keeps_a_transformed_root_as_a_node() {
        let mut model = model();
        model.set_local(Scene::ROOT, Mat4::from_translation(Vec3::Z));
        let mut s = Scene::default();
        let g = s.graft(model.clone(), Scene::ROOT).unwrap();
        assert_eq!(g.nodes[0], 1);
        assert_eq!(s.nodes[1].parent, Some(Scene::ROOT));
        assert_eq!(s.nodes[1].local, Mat4::from_translation(Vec3::Z));
        for (i, o) in g.objects.enumerate() {
            assert!(s.objects[o]
                .world_from_object
                .abs_diff_eq(model.objects[i].world_from_object, 1e-6));
        }
    }
}
