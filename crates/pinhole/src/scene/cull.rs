//! World bounding volumes of the scene graph and hierarchical view frustum
//! culling (notes: "Scene Graph", "View Frustum Culling").
//!
//! Produced from a [`Scene`] ([`SceneBounds`]) and a camera's
//! `clip_from_world` ([`Frustum`]); consumed by the rasterizer's caller,
//! which builds its draw list from the visible objects only
//! ([`crate::scene::DrawList::from_objects`]).
//!
//! Every node gets the world AABB and a bounding sphere of its subtree
//! (post-order: its own objects, then its children's volumes); an object
//! also gets the OBB of its mesh's object-space box under its world
//! transform (cheap: the box is known, the transform is the object's), and
//! a node holding one object and no children inherits it. The culler walks
//! the graph from the root and classifies each node's volume against the
//! six planes of the view volume: **outside** (skip the subtree),
//! **inside** (take the subtree with no further test) or **intersecting**
//! (test its objects one by one and recurse into its children). Per plane
//! the sphere is tried first, then the AABB (the n-/p-vertex test), then
//! the OBB; a volume is outside a plane when any of them is, inside when
//! any of them is. Planes a parent lies wholly inside are not tested again
//! below it (plane masking), and the plane that rejected a node last frame
//! is tried first this frame (plane coherence).
//!
//! The notes test "points of the object against opposite planes"; a box
//! that lies outside the frustum near one of its edges but outside no
//! single plane is then kept as intersecting: the test is conservative,
//! never wrong. Outside is decided with a small tolerance (10⁻⁵ of the
//! magnitudes involved), so rounding can never cull a triangle the
//! rasterizer's own clip test would keep: the culled image is the unculled
//! one, byte for byte.
//!
//! Analytic spheres (on their nodes, `Scene::analytic`; world-space ones
//! on the root) are leaves tested on
//! their own; infinite planes have no bound and are never culled.

use std::collections::HashMap;

use glam::{Mat4, Vec3, Vec4};

use super::{NodeId, Scene};
use crate::geometry::Aabb;

/// An oriented bounding box: a centre and three half-axes (orthogonal in
/// object space; a shear in the world transform makes them oblique, which
/// the plane test below handles all the same).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Obb {
    /// The world centre.
    pub center: Vec3,
    /// The three half-axes, world vectors from the centre to the faces.
    pub half_axes: [Vec3; 3],
}

/// The world bounding volumes of a subtree (or an object): an AABB, a
/// sphere and, for a single object, its OBB. An empty AABB means nothing
/// is below.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Volume {
    /// The axis-aligned world box.
    pub aabb: Aabb,
    /// The bounding sphere's centre.
    pub center: Vec3,
    /// The bounding sphere's radius (negative when empty).
    pub radius: f32,
    /// The oriented box, where cheap (one object).
    pub obb: Option<Obb>,
}

impl Volume {
    /// Bounds nothing.
    pub const EMPTY: Volume = Volume {
        aabb: Aabb::EMPTY,
        center: Vec3::ZERO,
        radius: -1.0,
        obb: None,
    };

    /// True when nothing is inside.
    pub fn is_empty(&self) -> bool {
        self.aabb.is_empty()
    }

    /// The volumes of an object-space box under `world_from_object`.
    pub fn of_box(object_box: &Aabb, world_from_object: &Mat4) -> Volume {
        if object_box.is_empty() {
            return Volume::EMPTY;
        }
        let m = world_from_object;
        let c = m.transform_point3(object_box.center());
        let h = (object_box.max - object_box.min) * 0.5;
        let half_axes = [
            m.x_axis.truncate() * h.x,
            m.y_axis.truncate() * h.y,
            m.z_axis.truncate() * h.z,
        ];
        // The sphere through the OBB's corners: |±a ± b ± c| is at most
        // |a| + |b| + |c| and, for orthogonal axes, exactly √(|a|²+|b|²+|c|²).
        // Take the larger bound where the transform shears.
        let ortho = half_axes
            .iter()
            .map(|a| a.length_squared())
            .sum::<f32>()
            .sqrt();
        let corner_max = object_box
            .corners()
            .iter()
            .map(|p| (m.transform_point3(*p) - c).length())
            .fold(0.0f32, f32::max);
        Volume {
            aabb: object_box.transformed(m),
            center: c,
            radius: ortho.max(corner_max),
            obb: Some(Obb {
                center: c,
                half_axes,
            }),
        }
    }

    /// The volume around a world sphere.
    pub fn of_sphere(center: Vec3, radius: f32) -> Volume {
        Volume {
            aabb: Aabb {
                min: center - Vec3::splat(radius),
                max: center + Vec3::splat(radius),
            },
            center,
            radius,
            obb: None,
        }
    }

    /// The volume around several: the union of the boxes, and the smaller
    /// of the box's sphere and the sphere about the box's centre through
    /// the parts' spheres. No OBB.
    pub fn union_of<'a>(parts: impl IntoIterator<Item = &'a Volume> + Clone) -> Volume {
        let aabb = parts
            .clone()
            .into_iter()
            .fold(Aabb::EMPTY, |b, v| b.union(&v.aabb));
        if aabb.is_empty() {
            return Volume::EMPTY;
        }
        let (center, box_radius) = aabb.bounding_sphere();
        let merged = parts
            .into_iter()
            .filter(|v| !v.is_empty())
            .map(|v| (v.center - center).length() + v.radius)
            .fold(0.0f32, f32::max);
        Volume {
            aabb,
            center,
            radius: box_radius.min(merged),
            obb: None,
        }
    }
}

/// The world bounding volumes of every node (of its whole subtree) and of
/// every object and analytic sphere.
///
/// Recomputed wholesale by [`SceneBounds::new`] (one post-order pass;
/// object-space boxes of shared meshes are computed once per mesh), or
/// incrementally after [`Scene::set_local`] by [`SceneBounds::update`]:
/// the moved node's subtree and its ancestors, nothing else.
#[derive(Clone, Debug, Default)]
pub struct SceneBounds {
    /// Per node, the volume of its subtree.
    pub nodes: Vec<Volume>,
    /// Per object.
    pub objects: Vec<Volume>,
    /// Per analytic sphere.
    pub spheres: Vec<Volume>,
    /// Object-space boxes per mesh (by the `Arc`'s address; kept alive by
    /// the scene's objects).
    mesh_boxes: HashMap<usize, Aabb>,
    /// Per node, the analytic spheres that hang on it (world-space ones on
    /// the root).
    node_spheres: Vec<Vec<usize>>,
}

impl SceneBounds {
    /// Bytes of its arrays (capacities, approximately).
    pub fn memory_bytes(&self) -> usize {
        use std::mem::size_of;
        (self.nodes.capacity() + self.objects.capacity() + self.spheres.capacity())
            * size_of::<Volume>()
            + self.mesh_boxes.capacity() * (size_of::<usize>() + size_of::<Aabb>())
            + self
                .node_spheres
                .iter()
                .map(|v| v.capacity() * size_of::<usize>() + size_of::<Vec<usize>>())
                .sum::<usize>()
    }

    /// The volumes of every node of `scene`.
    pub fn new(scene: &Scene) -> SceneBounds {
        let mut b = SceneBounds {
            nodes: vec![Volume::EMPTY; scene.nodes.len()],
            objects: vec![Volume::EMPTY; scene.objects.len()],
            spheres: scene
                .spheres
                .iter()
                .map(|s| Volume::of_sphere(s.center, s.radius))
                .collect(),
            mesh_boxes: HashMap::new(),
            node_spheres: vec![Vec::new(); scene.nodes.len()],
        };
        for (s, n) in scene.sphere_nodes().into_iter().enumerate() {
            if let Some(list) = b.node_spheres.get_mut(n) {
                list.push(s);
            }
        }
        b.recompute_subtree(scene, Scene::ROOT);
        b
    }

    /// The analytic spheres that hang on `node`.
    pub fn spheres_on(&self, node: NodeId) -> &[usize] {
        self.node_spheres.get(node).map_or(&[], |v| &v[..])
    }

    /// Brings the volumes up to date after `node`'s local transform
    /// changed (and with it the world transforms below it): the subtree
    /// post-order, then each ancestor from its objects and children.
    /// Falls back to a full recomputation when the graph grew.
    pub fn update(&mut self, scene: &Scene, node: NodeId) {
        if self.nodes.len() != scene.nodes.len()
            || self.objects.len() != scene.objects.len()
            || self.spheres.len() != scene.spheres.len()
            || self.node_spheres.iter().map(Vec::len).sum::<usize>() != scene.spheres.len()
        {
            *self = SceneBounds::new(scene);
            return;
        }
        self.recompute_subtree(scene, node);
        let mut at = scene.nodes[node].parent;
        while let Some(p) = at {
            self.nodes[p] = self.combine(scene, p);
            at = scene.nodes[p].parent;
        }
    }

    /// Post-order over the subtree of `top`, with an explicit stack.
    fn recompute_subtree(&mut self, scene: &Scene, top: NodeId) {
        let mut order = Vec::new();
        let mut stack = vec![top];
        while let Some(n) = stack.pop() {
            order.push(n);
            stack.extend(scene.nodes[n].children.iter().copied());
        }
        // `order` lists parents before children: reversed, children first.
        for &n in order.iter().rev() {
            for &o in &scene.nodes[n].objects {
                let obj = &scene.objects[o];
                let key = std::sync::Arc::as_ptr(&obj.mesh) as usize;
                let object_box = *self
                    .mesh_boxes
                    .entry(key)
                    .or_insert_with(|| obj.mesh.bounds());
                self.objects[o] = Volume::of_box(&object_box, &obj.world_from_object);
            }
            for &k in &self.node_spheres[n] {
                let sp = &scene.spheres[k];
                self.spheres[k] = Volume::of_sphere(sp.center, sp.radius);
            }
            self.nodes[n] = self.combine(scene, n);
        }
    }

    /// A node's volume from its objects', its spheres' and its children's.
    fn combine(&self, scene: &Scene, n: NodeId) -> Volume {
        let node = &scene.nodes[n];
        let spheres = &self.node_spheres[n];
        if node.children.is_empty() && node.objects.len() == 1 && spheres.is_empty() {
            return self.objects[node.objects[0]];
        }
        if node.children.is_empty() && node.objects.is_empty() && spheres.len() == 1 {
            return self.spheres[spheres[0]];
        }
        let own = node.objects.iter().map(|&o| &self.objects[o]);
        let kids = node.children.iter().map(|&c| &self.nodes[c]);
        let balls = spheres.iter().map(|&k| &self.spheres[k]);
        Volume::union_of(own.chain(balls).chain(kids))
    }
}

/// Where a volume lies relative to the view volume.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Classification {
    /// Wholly outside one plane: nothing in it can be seen.
    Outside,
    /// Wholly inside all six planes.
    Inside,
    /// Neither (or not decidable by the plane tests).
    Intersecting,
}

/// The six planes of a view volume, in world coordinates, normals pointing
/// in: `n · p + d ≥ 0` inside. Order: left, right, bottom, top, near, far.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frustum {
    /// `(n, d)` with `|n| = 1`.
    pub planes: [Vec4; 6],
}

impl Frustum {
    /// The planes of the canonical view volume `−w ≤ x, y, z ≤ w` pulled
    /// back through `clip_from_world` (Gribb–Hartmann): row 4 ± row k.
    /// Any projection matrix works, perspective or parallel, oblique
    /// included. A degenerate row (zero normal) becomes a plane that holds
    /// everything.
    pub fn from_clip_from_world(clip_from_world: &Mat4) -> Frustum {
        let r = |i: usize| clip_from_world.row(i);
        let raw = [
            r(3) + r(0),
            r(3) - r(0),
            r(3) + r(1),
            r(3) - r(1),
            r(3) + r(2),
            r(3) - r(2),
        ];
        Frustum {
            planes: raw.map(|p| {
                let len = p.truncate().length();
                if len > 0.0 && len.is_finite() && p.is_finite() {
                    p / len
                } else {
                    Vec4::new(0.0, 0.0, 0.0, 1.0)
                }
            }),
        }
    }

    /// Classifies `v` against plane `k`.
    #[inline]
    pub fn classify_plane(&self, k: usize, v: &Volume) -> Classification {
        let p = self.planes[k];
        let n = p.truncate();
        // Rounding allowance: relative to what the distances are made of.
        let tol = |c: Vec3, r: f32| 1e-5 * (p.w.abs() + n.abs().dot(c.abs()) + r.abs());
        // Sphere.
        let d = n.dot(v.center) + p.w;
        let t = tol(v.center, v.radius);
        if d < -v.radius - t {
            return Classification::Outside;
        }
        if d >= v.radius + t {
            return Classification::Inside;
        }
        // AABB: the p-vertex (furthest along n) and the n-vertex.
        let b = &v.aabb;
        let pv = Vec3::select(n.cmpge(Vec3::ZERO), b.max, b.min);
        let nv = Vec3::select(n.cmpge(Vec3::ZERO), b.min, b.max);
        let t = tol(b.min.abs().max(b.max.abs()), 0.0);
        if n.dot(pv) + p.w < -t {
            return Classification::Outside;
        }
        if n.dot(nv) + p.w >= t {
            return Classification::Inside;
        }
        // OBB: the projected radius of the box on n.
        if let Some(o) = &v.obb {
            let r: f32 = o.half_axes.iter().map(|a| n.dot(*a).abs()).sum();
            let d = n.dot(o.center) + p.w;
            let t = tol(o.center, r);
            if d < -r - t {
                return Classification::Outside;
            }
            if d >= r + t {
                return Classification::Inside;
            }
        }
        Classification::Intersecting
    }

    /// Classifies `v` against the planes in `mask` (bit k for plane k),
    /// trying `first` before the others. Returns the classification, the
    /// planes still straddled (for the children) and the plane that
    /// rejected the volume, if any.
    pub fn classify(
        &self,
        v: &Volume,
        mask: u8,
        first: usize,
    ) -> (Classification, u8, Option<usize>) {
        if v.is_empty() {
            return (Classification::Outside, mask, None);
        }
        let mut straddled = 0u8;
        let first = first.min(5);
        let order = std::iter::once(first).chain((0..6).filter(|&k| k != first));
        for k in order {
            if mask >> k & 1 == 0 {
                continue;
            }
            match self.classify_plane(k, v) {
                Classification::Outside => return (Classification::Outside, mask, Some(k)),
                Classification::Inside => {}
                Classification::Intersecting => straddled |= 1 << k,
            }
        }
        if straddled == 0 {
            (Classification::Inside, 0, None)
        } else {
            (Classification::Intersecting, straddled, None)
        }
    }
}

/// What one culling pass counted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CullStats {
    /// Graph nodes whose volume was tested.
    pub nodes_tested: usize,
    /// Of those, wholly outside (their subtrees skipped).
    pub nodes_outside: usize,
    /// Wholly inside (their subtrees taken without tests).
    pub nodes_inside: usize,
    /// Straddling (their objects tested, their children visited).
    pub nodes_intersecting: usize,
    /// Objects (mesh instances) left out of the draw list.
    pub objects_culled: usize,
    /// Analytic spheres left out.
    pub spheres_culled: usize,
    /// Mesh triangles left out.
    pub triangles_culled: usize,
    /// Mesh triangles kept.
    pub triangles_kept: usize,
}

/// The result of culling: the objects and analytic spheres that may be
/// seen (indices into the scene's arrays, ascending), and the counts.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Visible {
    /// Visible objects, ascending.
    pub objects: Vec<usize>,
    /// Visible analytic spheres, ascending.
    pub spheres: Vec<usize>,
    /// The nodes found wholly outside (their subtrees were skipped), in
    /// visiting order.
    pub outside: Vec<NodeId>,
    /// The nodes found wholly inside (their subtrees taken untested).
    pub inside: Vec<NodeId>,
    /// The counts.
    pub stats: CullStats,
}

impl Visible {
    /// The draw list of the visible part of `scene`.
    pub fn draw_list(&self, scene: &Scene) -> crate::scene::DrawList {
        crate::scene::DrawList::from_objects(scene, &self.objects, &self.spheres)
    }
}

/// A hierarchical view frustum culler. It keeps, per node, the plane that
/// rejected the node last time (plane coherence: a camera moving a little
/// is rejected by the same plane again, in one test).
#[derive(Clone, Debug, Default)]
pub struct FrustumCuller {
    last_plane: Vec<u8>,
}

impl FrustumCuller {
    /// A culler with no memory yet.
    pub fn new() -> FrustumCuller {
        FrustumCuller::default()
    }

    /// Classifies every node reachable from the root against the view
    /// volume of `clip_from_world` and collects what may be seen.
    pub fn cull(&mut self, scene: &Scene, bounds: &SceneBounds, clip_from_world: &Mat4) -> Visible {
        let frustum = Frustum::from_clip_from_world(clip_from_world);
        self.last_plane.resize(scene.nodes.len(), 0);
        let mut vis = Visible::default();
        let st = &mut vis.stats;
        let mut objects = vec![false; scene.objects.len()];
        let mut spheres = vec![false; scene.spheres.len()];
        // (node, planes still straddled by the parent).
        let mut stack = vec![(Scene::ROOT, 0b11_1111u8)];
        while let Some((n, mask)) = stack.pop() {
            st.nodes_tested += 1;
            let (class, mask, rejected) =
                frustum.classify(&bounds.nodes[n], mask, self.last_plane[n] as usize);
            if let Some(k) = rejected {
                self.last_plane[n] = k as u8;
            }
            match class {
                Classification::Outside => {
                    st.nodes_outside += 1;
                    vis.outside.push(n);
                }
                Classification::Inside => {
                    st.nodes_inside += 1;
                    vis.inside.push(n);
                    mark_subtree(scene, bounds, n, &mut objects, &mut spheres);
                }
                Classification::Intersecting => {
                    st.nodes_intersecting += 1;
                    let node = &scene.nodes[n];
                    let single = node.children.is_empty()
                        && node.objects.len() == 1
                        && bounds.spheres_on(n).is_empty();
                    for &o in &node.objects {
                        // A lone object's volume is the node's: decided.
                        if single
                            || frustum.classify(&bounds.objects[o], mask, 0).0
                                != Classification::Outside
                        {
                            objects[o] = true;
                        }
                    }
                    for &k in bounds.spheres_on(n) {
                        if frustum.classify(&bounds.spheres[k], mask, 0).0
                            != Classification::Outside
                        {
                            spheres[k] = true;
                        }
                    }
                    // Children in reverse so they are visited in order.
                    stack.extend(node.children.iter().rev().map(|&c| (c, mask)));
                }
            }
        }
        for (o, &seen) in objects.iter().enumerate() {
            let tris = scene.objects[o].mesh.triangle_count();
            if seen {
                vis.objects.push(o);
                st.triangles_kept += tris;
            } else {
                st.objects_culled += 1;
                st.triangles_culled += tris;
            }
        }
        vis.spheres = (0..spheres.len()).filter(|&k| spheres[k]).collect();
        st.spheres_culled = scene.spheres.len() - vis.spheres.len();
        vis
    }
}

fn mark_subtree(
    scene: &Scene,
    bounds: &SceneBounds,
    top: NodeId,
    objects: &mut [bool],
    spheres: &mut [bool],
) {
    let mut stack = vec![top];
    while let Some(n) = stack.pop() {
        for &o in &scene.nodes[n].objects {
            objects[o] = true;
        }
        for &k in bounds.spheres_on(n) {
            spheres[k] = true;
        }
        stack.extend(scene.nodes[n].children.iter().copied());
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::camera::{Camera, ProjectionKind};
    use crate::geometry::procedural::cube;

    fn camera(kind: ProjectionKind) -> Camera {
        Camera::from_parts(
            Vec3::new(0.0, 0.0, 10.0),
            Vec3::ZERO,
            Vec3::Y,
            kind,
            60f32.to_radians(),
            1.0,
            1.0,
            100.0,
        )
        .unwrap()
    }

    #[test]
    fn frustum_planes_hold_exactly_the_canonical_volume() {
        for kind in [
            ProjectionKind::Perspective,
            ProjectionKind::Orthographic,
            ProjectionKind::Cavalier,
            ProjectionKind::Cabinet,
        ] {
            let cam = camera(kind);
            let m = cam.clip_from_world();
            let f = Frustum::from_clip_from_world(&m);
            let inv = m.inverse();
            // Points of NDC just inside and just outside each face.
            for k in 0..6 {
                let axis = k / 2;
                let sign = if k % 2 == 0 { -1.0 } else { 1.0 };
                for (s, inside) in [(0.98f32, true), (1.02, false)] {
                    let mut ndc = Vec3::splat(0.3);
                    ndc[axis] = sign * s;
                    let w = inv.project_point3(ndc);
                    let d = f.planes[k].truncate().dot(w) + f.planes[k].w;
                    assert_eq!(d >= 0.0, inside, "{kind:?} plane {k} at {ndc}");
                }
            }
        }
    }

    #[test]
    fn sphere_box_and_obb_tests_agree_with_the_corners() {
        // A rotated thin box: its OBB decides where sphere and AABB cannot.
        let object_box = Aabb {
            min: Vec3::new(-4.0, -0.1, -0.1),
            max: Vec3::new(4.0, 0.1, 0.1),
        };
        let cam = camera(ProjectionKind::Perspective);
        let f = Frustum::from_clip_from_world(&cam.clip_from_world());
        for i in 0..200 {
            let a = i as f32 * 0.37;
            let m = Mat4::from_translation(Vec3::new(
                (i as f32 * 1.3).sin() * 9.0,
                (i as f32 * 0.7).cos() * 9.0,
                -((i % 40) as f32),
            )) * Mat4::from_rotation_z(a)
                * Mat4::from_rotation_y(a * 0.5);
            let v = Volume::of_box(&object_box, &m);
            let corners = object_box.corners().map(|c| m.transform_point3(c));
            for k in 0..6 {
                let d = corners.map(|c| f.planes[k].truncate().dot(c) + f.planes[k].w);
                match f.classify_plane(k, &v) {
                    Classification::Outside => assert!(d.iter().all(|&d| d < 0.0)),
                    Classification::Inside => assert!(d.iter().all(|&d| d >= 0.0)),
                    Classification::Intersecting => {
                        // The OBB is exact for a box: only straddling boxes.
                        assert!(d.iter().any(|&d| d < 1e-3) && d.iter().any(|&d| d > -1e-3))
                    }
                }
            }
        }
    }

    #[test]
    fn bounds_follow_set_local_incrementally() {
        let mut s = Scene::default();
        let mesh = Arc::new(cube(2.0).unwrap());
        let a = s.add_node(Scene::ROOT, "a", Mat4::IDENTITY);
        let b = s.add_node(a, "b", Mat4::from_translation(Vec3::X * 5.0));
        let c = s.add_node(Scene::ROOT, "c", Mat4::from_translation(Vec3::NEG_X * 5.0));
        s.add_instance(b, "b", mesh.clone(), Vec::new());
        s.add_instance(c, "c", mesh.clone(), Vec::new());
        let mut bounds = SceneBounds::new(&s);
        assert_eq!(bounds.nodes[Scene::ROOT].aabb.max, Vec3::new(6.0, 1.0, 1.0));
        assert_eq!(
            bounds.nodes[b].obb.unwrap().center,
            Vec3::new(5.0, 0.0, 0.0)
        );
        s.set_local(a, Mat4::from_translation(Vec3::Y * 3.0));
        bounds.update(&s, a);
        let fresh = SceneBounds::new(&s);
        assert_eq!(bounds.nodes, fresh.nodes);
        assert_eq!(bounds.nodes[Scene::ROOT].aabb.max, Vec3::new(6.0, 4.0, 1.0));
        // The sphere holds every corner of the subtree.
        let v = bounds.nodes[Scene::ROOT];
        for o in &s.objects {
            for p in o.mesh.bounds().corners() {
                let w = o.world_from_object.transform_point3(p);
                assert!((w - v.center).length() <= v.radius * (1.0 + 1e-6));
            }
        }
    }
}
