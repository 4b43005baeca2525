//! The two-level acceleration structure: one structure per unique mesh, in
//! the mesh's own coordinates (ORC), shared by all instances of it, under
//! an instance-level BVH over the instances' world boxes (and the scene's
//! analytic spheres).
//!
//! Produced from a [`Scene`]'s graph (objects sharing an `Arc<Mesh>` share
//! one bottom-level structure); consumed by `trace::TraceScene`,
//! which maps the hits back to its draw list's triangles.
//!
//! A ray reaching an instance's leaf is carried into object space by the
//! inverse world transform, `o' = M⁻¹ o`, `d' = M⁻¹ d` (not normalised: the
//! ray parameter `t` is the same in both spaces, so hits compare across
//! instances without rescaling); the hit names the triangle by its index
//! in the flattened draw list (`first triangle of the object + index in
//! the mesh`), so the tie rule (equal `t` → lower index) is the flat
//! structure's and the shading code is unchanged. Normals are taken from
//! the draw list, which carries them through the inverse transpose.
//!
//! Moving a node ([`Scene::set_local`]) changes only world transforms:
//! [`InstanceAccel::refit`] refits the top level over the new instance
//! boxes, [`InstanceAccel::rebuild_top`] rebuilds it; neither touches the
//! per-mesh structures ([`InstanceAccel::mesh_builds`] counts their builds).

use std::collections::HashMap;
use std::sync::Arc;
use std::time::{Duration, Instant};

use glam::{Mat4, Vec3};
use rayon::prelude::*;

use super::brute::BruteForce;
use super::bvh::{Bvh, TraversalCounters};
use super::grid::Grid;
use super::hgrid::HGrid;
use super::kdtree::KdTree;
use super::octree::Octree;
use super::{closer, Accel, Primitives};
use crate::error::{Error, Result};
use crate::geometry::{Aabb, Mesh};
use crate::scene::Scene;
use crate::trace::accel::AccelKind;
use crate::trace::intersect::{ray_sphere, PreparedRay};
use crate::trace::triangles::TriangleSoup;
use crate::trace::{Hit, Ray};

/// How the ray tracer organises a scene's meshes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Levels {
    /// Two levels when some mesh is instanced (one `Arc<Mesh>` in several
    /// objects), else one.
    #[default]
    Auto,
    /// One structure over all world triangles (fastest to trace; a moved
    /// node needs a full rebuild).
    One,
    /// Per-mesh structures under an instance BVH.
    Two,
}

crate::named_words!(
    Levels,
    "level choice",
    [
        ("auto", Levels::Auto),
        ("one", Levels::One),
        ("two", Levels::Two),
    ]
);

impl Levels {
    /// Whether `scene` gets two levels under this choice.
    pub fn two_level_for(self, scene: &Scene) -> bool {
        match self {
            Levels::One => false,
            Levels::Two => true,
            Levels::Auto => {
                let mut seen = std::collections::HashSet::new();
                scene
                    .objects
                    .iter()
                    .any(|o| !seen.insert(Arc::as_ptr(&o.mesh) as usize))
            }
        }
    }
}

/// A bottom-level structure of the chosen kind (the BVH kept concrete so
/// its leaf test inlines).
enum MeshAccel {
    Bvh(Bvh),
    Other(Box<dyn Accel>),
}

/// One unique mesh: its triangles in object space and their structure.
struct MeshLevel {
    soup: TriangleSoup,
    accel: MeshAccel,
    object_box: Aabb,
    memory: usize,
    nodes: usize,
}

impl MeshLevel {
    fn build(mesh: &Mesh, kind: AccelKind) -> Result<MeshLevel> {
        let soup = TriangleSoup::from_indexed(&mesh.positions, &mesh.triangles)?;
        let (accel, memory, nodes) = match kind {
            AccelKind::Bvh => {
                let b = Bvh::build(&soup);
                let s = *b.stats();
                (MeshAccel::Bvh(b), s.memory_bytes, s.nodes)
            }
            AccelKind::None => (MeshAccel::Other(Box::new(BruteForce)), 0, 0),
            AccelKind::Grid => {
                let g = Grid::build(&soup)?;
                let s = g.stats();
                (MeshAccel::Other(Box::new(g)), s.memory_bytes, s.nodes)
            }
            AccelKind::Hgrid => {
                let g = HGrid::build(&soup)?;
                let s = g.stats();
                (MeshAccel::Other(Box::new(g)), s.memory_bytes, s.nodes)
            }
            AccelKind::Octree => {
                let g = Octree::build(&soup)?;
                let s = g.stats();
                (MeshAccel::Other(Box::new(g)), s.memory_bytes, s.nodes)
            }
            AccelKind::Kdtree => {
                let g = KdTree::build(&soup)?;
                let s = g.stats();
                (MeshAccel::Other(Box::new(g)), s.memory_bytes, s.nodes)
            }
        };
        let memory = memory + soup.vertices.len() * std::mem::size_of::<[Vec3; 3]>();
        Ok(MeshLevel {
            object_box: mesh.bounds(),
            soup,
            accel,
            memory,
            nodes,
        })
    }

    #[inline]
    fn intersect(&self, ray: &Ray, t_min: f32, t_max: f32) -> Option<Hit> {
        match &self.accel {
            MeshAccel::Bvh(b) => {
                b.intersect_prepared(&self.soup, &PreparedRay::new(ray), t_min, t_max)
            }
            MeshAccel::Other(a) => a.intersect(&self.soup, ray, t_min, t_max),
        }
    }

    #[inline]
    fn occluded(&self, ray: &Ray, t_min: f32, t_max: f32) -> bool {
        match &self.accel {
            MeshAccel::Bvh(b) => b.occluded_with(&self.soup, ray, t_min, t_max),
            MeshAccel::Other(a) => a.occluded(&self.soup, ray, t_min, t_max),
        }
    }
}

/// One object of the scene: which mesh, where.
#[derive(Clone, Copy, Debug)]
struct Instance {
    mesh: u32,
    first_triangle: u32,
    object_from_world: Mat4,
    world_box: Aabb,
}

/// The top level's primitives: instances, then analytic spheres.
struct TopLevel<'a> {
    meshes: &'a [MeshLevel],
    instances: &'a [Instance],
    spheres: &'a [(Vec3, f32)],
    mesh_triangles: u32,
}

impl TopLevel<'_> {
    #[inline]
    fn object_ray(inst: &Instance, ray: &Ray) -> Ray {
        let m = &inst.object_from_world;
        Ray::new(
            m.transform_point3(ray.origin),
            m.transform_vector3(ray.direction),
        )
    }

    /// The closest hit of primitive `i`, named by its draw-list index.
    #[inline]
    fn hit(&self, i: usize, ray: &Ray, t_min: f32, t_max: f32) -> Option<Hit> {
        if let Some(inst) = self.instances.get(i) {
            let r = Self::object_ray(inst, ray);
            let h = self.meshes[inst.mesh as usize].intersect(&r, t_min, t_max)?;
            Some(Hit {
                primitive: inst.first_triangle + h.primitive,
                ..h
            })
        } else {
            let (c, r) = self.spheres[i - self.instances.len()];
            let t = ray_sphere(ray, c, r, t_min, t_max)?;
            Some(Hit {
                t,
                primitive: self.mesh_triangles + (i - self.instances.len()) as u32,
                u: 0.0,
                v: 0.0,
            })
        }
    }
}

impl Primitives for TopLevel<'_> {
    fn len(&self) -> usize {
        self.instances.len() + self.spheres.len()
    }

    fn bounds(&self, i: usize) -> Aabb {
        match self.instances.get(i) {
            Some(inst) => inst.world_box,
            None => {
                let (c, r) = self.spheres[i - self.instances.len()];
                Aabb {
                    min: c - Vec3::splat(r),
                    max: c + Vec3::splat(r),
                }
            }
        }
    }

    fn intersect(&self, i: usize, ray: &Ray, t_min: f32, t_max: f32) -> Option<(f32, f32, f32)> {
        self.hit(i, ray, t_min, t_max).map(|h| (h.t, h.u, h.v))
    }

    #[inline]
    fn intersect_ids(
        &self,
        ids: &[u32],
        ray: &PreparedRay,
        t_min: f32,
        t_max: f32,
        best: &mut Option<Hit>,
    ) {
        // The hit's `primitive` is the draw-list triangle, not the leaf id:
        // the traversal only reads `t`, and the tie rule then orders hits
        // exactly as the one-level structure does.
        for &i in ids {
            let t_max = best.map_or(t_max, |b| b.t);
            if let Some(h) = self.hit(i as usize, &ray.ray, t_min, t_max) {
                if closer(&h, best) {
                    *best = Some(h);
                }
            }
        }
    }

    fn occluded_ids(&self, ids: &[u32], ray: &PreparedRay, t_min: f32, t_max: f32) -> bool {
        ids.iter().any(|&i| match self.instances.get(i as usize) {
            Some(inst) => {
                let r = Self::object_ray(inst, &ray.ray);
                self.meshes[inst.mesh as usize].occluded(&r, t_min, t_max)
            }
            None => self.hit(i as usize, &ray.ray, t_min, t_max).is_some(),
        })
    }
}

/// Build facts of a two-level structure.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct InstanceStats {
    /// Unique meshes (bottom-level structures).
    pub meshes: usize,
    /// Instances (objects).
    pub instances: usize,
    /// Bottom-level builds since creation (one per unique mesh: refits and
    /// top-level rebuilds do not add to it).
    pub mesh_builds: usize,
    /// Top-level builds (the first, then [`InstanceAccel::rebuild_top`]).
    pub top_builds: usize,
    /// Top-level refits.
    pub top_refits: usize,
    /// Time of the bottom-level builds.
    pub mesh_build_time: Duration,
    /// Time of the last top-level build or refit.
    pub top_time: Duration,
    /// Bytes of all structures and object-space triangles.
    pub memory_bytes: usize,
    /// Nodes of all structures.
    pub nodes: usize,
}

/// Per-mesh structures under an instance BVH (see the module docs).
pub struct InstanceAccel {
    kind: AccelKind,
    meshes: Vec<MeshLevel>,
    /// The `Arc<Mesh>` of each bottom level, held: identity is checked on
    /// refit and a rebuild keeps the levels of the meshes still in the
    /// scene, and while held no other mesh can take a freed one's address.
    mesh_arcs: Vec<Arc<Mesh>>,
    instances: Vec<Instance>,
    spheres: Vec<(Vec3, f32)>,
    mesh_triangles: u32,
    top: Bvh,
    stats: InstanceStats,
}

impl InstanceAccel {
    /// Builds one structure of `kind` per unique mesh of `scene` (in
    /// parallel over meshes) and the instance BVH over them.
    pub fn build(scene: &Scene, kind: AccelKind) -> Result<InstanceAccel> {
        Self::build_keeping(scene, kind, None)
    }

    /// [`InstanceAccel::build`] after objects were added or removed: the
    /// per-mesh structures of `old` (of the same kind) whose meshes are
    /// still in `scene` are kept, only new meshes are built
    /// ([`InstanceStats::mesh_builds`] counts them on top of `old`'s).
    pub fn rebuild(self, scene: &Scene) -> Result<InstanceAccel> {
        let kind = self.kind;
        Self::build_keeping(scene, kind, Some(self))
    }

    fn build_keeping(
        scene: &Scene,
        kind: AccelKind,
        old: Option<InstanceAccel>,
    ) -> Result<InstanceAccel> {
        scene.validate()?;
        let start = Instant::now();
        let mut index: HashMap<usize, u32> = HashMap::new();
        let mut unique: Vec<&Arc<Mesh>> = Vec::new();
        for o in &scene.objects {
            let key = Arc::as_ptr(&o.mesh) as usize;
            index.entry(key).or_insert_with(|| {
                unique.push(&o.mesh);
                unique.len() as u32 - 1
            });
        }
        let (mut kept, builds_before, top_builds, top_refits) = match old {
            Some(old) => {
                let kept: HashMap<usize, MeshLevel> = old
                    .mesh_arcs
                    .iter()
                    .map(|m| Arc::as_ptr(m) as usize)
                    .zip(old.meshes)
                    .collect();
                let st = old.stats;
                (kept, st.mesh_builds, st.top_builds, st.top_refits)
            }
            None => (HashMap::new(), 0, 0, 0),
        };
        let slots: Vec<Option<MeshLevel>> = unique
            .iter()
            .map(|m| kept.remove(&(Arc::as_ptr(m) as usize)))
            .collect();
        let built = slots.iter().filter(|s| s.is_none()).count();
        let meshes = unique
            .par_iter()
            .zip(slots)
            .map(|(m, slot)| match slot {
                Some(level) => Ok(level),
                None => MeshLevel::build(m, kind),
            })
            .collect::<Result<Vec<_>>>()?;
        let mesh_build_time = start.elapsed();
        let mut a = InstanceAccel {
            kind,
            mesh_arcs: unique.iter().map(|m| Arc::clone(m)).collect(),
            instances: Vec::new(),
            spheres: Vec::new(),
            mesh_triangles: 0,
            top: Bvh::default(),
            stats: InstanceStats {
                meshes: meshes.len(),
                mesh_builds: builds_before + built,
                top_builds,
                top_refits,
                mesh_build_time,
                ..InstanceStats::default()
            },
            meshes,
        };
        let mut first = 0u64;
        for o in &scene.objects {
            let mesh = index[&(Arc::as_ptr(&o.mesh) as usize)];
            a.instances.push(Instance {
                mesh,
                first_triangle: first as u32,
                object_from_world: Mat4::IDENTITY,
                world_box: Aabb::EMPTY,
            });
            first += o.mesh.triangle_count() as u64;
        }
        if u32::try_from(first + scene.spheres.len() as u64).is_err() {
            return Err(Error::Limits(format!(
                "{first} triangles: the ray tracer indexes at most {}",
                u32::MAX
            )));
        }
        a.mesh_triangles = first as u32;
        a.place(scene)?;
        a.rebuild_top_only();
        Ok(a)
    }

    /// Takes the scene's current world transforms and spheres, keeping the
    /// bottom levels; fails when the objects are no longer the ones built.
    fn place(&mut self, scene: &Scene) -> Result<()> {
        if scene.objects.len() != self.instances.len() {
            return Err(Error::invalid(format!(
                "the scene has {} objects, the structure was built over {}: build it again",
                scene.objects.len(),
                self.instances.len()
            )));
        }
        for (k, (o, inst)) in scene.objects.iter().zip(&mut self.instances).enumerate() {
            if !Arc::ptr_eq(&o.mesh, &self.mesh_arcs[inst.mesh as usize]) {
                return Err(Error::invalid(format!(
                    "object {k} ('{}') has another mesh than when the structure was built: build it again",
                    o.name
                )));
            }
            let m = o.world_from_object;
            let inv = m.inverse();
            // A singular transform flattens the mesh: nothing to hit.
            let (inv, world_box) = if inv.is_finite() {
                (
                    inv,
                    self.meshes[inst.mesh as usize].object_box.transformed(&m),
                )
            } else {
                (Mat4::ZERO, Aabb::EMPTY)
            };
            inst.object_from_world = inv;
            inst.world_box = world_box;
        }
        scene.validate()?;
        self.spheres = scene.spheres.iter().map(|s| (s.center, s.radius)).collect();
        Ok(())
    }

    fn top_level(&self) -> TopLevel<'_> {
        TopLevel {
            meshes: &self.meshes,
            instances: &self.instances,
            spheres: &self.spheres,
            mesh_triangles: self.mesh_triangles,
        }
    }

    fn rebuild_top_only(&mut self) {
        let t = Instant::now();
        self.top = Bvh::build(&self.top_level());
        self.stats.top_builds += 1;
        self.stats.top_time = t.elapsed();
        self.update_stats();
    }

    /// After nodes moved: new world transforms, the top level refitted
    /// (same tree, new boxes). The bottom levels are kept. Fails when the
    /// scene's objects or analytic spheres changed in number or mesh.
    pub fn refit(&mut self, scene: &Scene) -> Result<()> {
        if scene.spheres.len() != self.spheres.len() {
            return Err(Error::invalid(
                "the scene's spheres changed in number: build the structure again",
            ));
        }
        self.place(scene)?;
        let t = Instant::now();
        let top = TopLevel {
            meshes: &self.meshes,
            instances: &self.instances,
            spheres: &self.spheres,
            mesh_triangles: self.mesh_triangles,
        };
        self.top.refit(&top)?;
        self.stats.top_refits += 1;
        self.stats.top_time = t.elapsed();
        self.update_stats();
        Ok(())
    }

    /// After nodes moved: new world transforms, the top level rebuilt (a
    /// better tree than a refit after large motion). The bottom levels are
    /// kept.
    pub fn rebuild_top(&mut self, scene: &Scene) -> Result<()> {
        self.place(scene)?;
        self.rebuild_top_only();
        Ok(())
    }

    /// The per-mesh structures' kind.
    pub fn kind(&self) -> AccelKind {
        self.kind
    }

    /// Build facts and counters.
    pub fn stats(&self) -> &InstanceStats {
        &self.stats
    }

    /// Bottom-level builds so far (see [`InstanceStats::mesh_builds`]).
    pub fn mesh_builds(&self) -> usize {
        self.stats.mesh_builds
    }

    /// Mesh triangles of all instances (the draw list's `mesh_triangles`
    /// for the same scene).
    pub fn mesh_triangles(&self) -> usize {
        self.mesh_triangles as usize
    }

    fn update_stats(&mut self) {
        let top = *self.top.stats();
        self.stats.instances = self.instances.len();
        self.stats.memory_bytes = top.memory_bytes
            + self.meshes.iter().map(|m| m.memory).sum::<usize>()
            + self.instances.len() * std::mem::size_of::<Instance>();
        self.stats.nodes = top.nodes + self.meshes.iter().map(|m| m.nodes).sum::<usize>();
    }

    /// The closest hit with `t_min < t ≤ t_max`, named by draw-list
    /// triangle (then spheres after the mesh triangles).
    pub fn intersect(&self, ray: &Ray, t_min: f32, t_max: f32) -> Option<Hit> {
        self.top
            .intersect_with(&self.top_level(), ray, t_min, t_max)
    }

    /// True when anything is hit with `t_min < t ≤ t_max`.
    pub fn occluded(&self, ray: &Ray, t_min: f32, t_max: f32) -> bool {
        self.top.occluded_with(&self.top_level(), ray, t_min, t_max)
    }

    /// [`InstanceAccel::intersect`] counting top-level nodes visited and
    /// instances (or spheres) entered.
    pub fn intersect_counted(
        &self,
        ray: &Ray,
        t_min: f32,
        t_max: f32,
        counters: &mut TraversalCounters,
    ) -> Option<Hit> {
        self.top
            .intersect_counted(&self.top_level(), ray, t_min, t_max, counters)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::procedural::{torus, uv_sphere};
    use crate::scene::{DrawList, Material};
    use crate::trace::accel::brute::BruteForce;
    use crate::trace::triangles::TriangleMesh;

    fn scene() -> Scene {
        let mut s = Scene::default();
        let a = Arc::new(torus(1.0, 0.3, 24, 12).unwrap());
        let b = Arc::new(uv_sphere(0.7, 16, 8).unwrap());
        let group = s.add_node(Scene::ROOT, "group", Mat4::from_rotation_y(0.3));
        for i in 0..6 {
            let m = Mat4::from_translation(Vec3::new(i as f32 * 1.7 - 4.0, (i % 2) as f32, 0.0))
                * Mat4::from_rotation_x(i as f32)
                * Mat4::from_scale(Vec3::new(1.0, 0.5 + 0.2 * i as f32, 1.0));
            let n = s.add_node(group, "n", m);
            let mesh = if i % 3 == 0 { b.clone() } else { a.clone() };
            s.add_instance(n, "o", mesh, vec![Material::default()]);
        }
        s.spheres.push(crate::scene::Sphere {
            name: "ball".into(),
            center: Vec3::new(0.0, 2.0, 0.5),
            radius: 0.6,
            material: Material::default(),
        });
        s
    }

    #[test]
    fn two_levels_find_the_flat_hits() {
        let s = scene();
        let inst = InstanceAccel::build(&s, AccelKind::Bvh).unwrap();
        assert_eq!(inst.stats().meshes, 2);
        assert_eq!(inst.stats().instances, 6);
        let d = DrawList::from_scene(&s);
        assert_eq!(inst.mesh_triangles(), d.mesh_triangles);
        let world = TriangleMesh::new(&d.positions, &d.triangles[..d.mesh_triangles]).unwrap();
        let (mut same, mut n) = (0, 0);
        for k in 0..4000 {
            let f = k as f32;
            let o = Vec3::new((f * 0.71).sin() * 8.0, (f * 0.37).cos() * 4.0, 6.0);
            let d = Vec3::new((f * 1.3).sin() * 0.6, (f * 0.9).cos() * 0.5, -1.0);
            let r = Ray::new(o, d);
            let flat = BruteForce::closest(&world, &r, 0.0, f32::INFINITY);
            let sphere = ray_sphere(&r, Vec3::new(0.0, 2.0, 0.5), 0.6, 0.0, f32::INFINITY);
            let two = inst.intersect(&r, 0.0, f32::INFINITY);
            // Spheres come after the mesh triangles.
            let flat = match (flat, sphere) {
                (Some(h), Some(t)) if t >= h.t => Some((h.t, h.primitive)),
                (_, Some(t)) => Some((t, inst.mesh_triangles)),
                (h, None) => h.map(|h| (h.t, h.primitive)),
            };
            n += 1;
            match (flat, two) {
                (None, None) => same += 1,
                (Some((t, p)), Some(h)) => {
                    // Object-space arithmetic may move a hit by an ulp or
                    // two; the triangle is the same but at shared edges.
                    assert!((t - h.t).abs() <= 1e-4 * t.max(1.0), "{t} vs {}", h.t);
                    if p == h.primitive {
                        same += 1;
                    }
                }
                (a, b) => panic!("ray {k}: flat {a:?}, two-level {b:?}"),
            }
            assert_eq!(inst.occluded(&r, 0.0, f32::INFINITY), two.is_some());
        }
        assert!(same as f64 >= 0.999 * n as f64, "{same} of {n}");
    }

    #[test]
    fn refit_keeps_the_meshes_and_equals_a_fresh_build() {
        let mut s = scene();
        let mut inst = InstanceAccel::build(&s, AccelKind::Bvh).unwrap();
        s.set_local(1, Mat4::from_translation(Vec3::new(0.5, -1.0, 0.2)));
        inst.refit(&s).unwrap();
        assert_eq!(inst.mesh_builds(), 2);
        assert_eq!(inst.stats().top_refits, 1);
        let fresh = InstanceAccel::build(&s, AccelKind::Bvh).unwrap();
        for k in 0..2000 {
            let f = k as f32;
            let r = Ray::new(
                Vec3::new((f * 0.71).sin() * 8.0, (f * 0.37).cos() * 4.0, 6.0),
                Vec3::new((f * 1.3).sin() * 0.6, (f * 0.9).cos() * 0.5, -1.0),
            );
            assert_eq!(inst.intersect(&r, 0.0, 1e9), fresh.intersect(&r, 0.0, 1e9));
        }
        // Another mesh on an object is refused.
        s.objects[0].mesh = Arc::new(uv_sphere(1.0, 4, 3).unwrap());
        assert!(inst.refit(&s).is_err());
    }
}
