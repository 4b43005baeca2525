//! Build once, render many: what a render derives from a scene, kept
//! between renders while the scene is unchanged.
//!
//! A [`SceneCache`] holds the scene's full draw list, the scene graph's
//! bounding volumes and the box of its positions (for frustum and caster
//! culling), the ray tracer's acceleration structure, and per view the
//! rasterizer's buffers, the last culled draw lists and a spare frame.
//! Each render compares the scene it is given with the one the cache was
//! built from ([`SceneKey`]) and rebuilds exactly what a change affects:
//!
//! | change | draw list | graph bounds | acceleration structure |
//! |---|---|---|---|
//! | camera only | kept | kept | kept |
//! | lights, ambient, background, environment | lights patched | kept | kept |
//! | a material (a texture replaced) | flattened again | kept | kept |
//! | a node moved | flattened again | again | two levels: top level rebuilt, meshes kept; one level: built again |
//! | an object added or removed, a mesh replaced | flattened again | again | two levels: only new meshes built; one level: built again |
//! | the structure's settings (`accel`, `levels`) | kept | kept | built again |
//!
//! The BSP trees of `visibility = bsp` follow the full draw list: built
//! by the first render that draws it (not a culled one), kept while it is
//! (a lighting patch keeps them), dropped when it is flattened again.
//!
//! Meshes and textures are compared by identity (their `Arc`s): the key
//! holds a clone of every mesh's `Arc` and the draw list of every
//! material's, so a mesh or texture cannot be changed in place behind the
//! cache's back — `Arc::get_mut` fails while they are held, and
//! `Arc::make_mut` makes a copy, which is a new mesh. Everything else
//! (transforms, materials, spheres, planes, lights, the graph) is compared
//! by value. A render through the cache is bit-identical to a fresh one
//! (`tests/cache.rs` checks every kind of change in both renderers).

use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, OnceLock};
use std::time::{Duration, Instant};

use glam::{Mat4, Vec3};

use crate::error::{Error, Result};
use crate::geometry::{Aabb, Mesh};
use crate::raster::probe::Probes;
use crate::raster::BspScene;
use crate::scene::cull::SceneBounds;
use crate::scene::environment::Environment;
use crate::scene::primitives::Primitives;
use crate::scene::{AnalyticLeaf, DrawList, Light, Material, NodeId, Plane, Scene, Sphere};
use crate::trace::accel::instance::{InstanceAccel, Levels};
use crate::trace::accel::AccelKind;
use crate::trace::SceneAccel;

/// Caches alive in this process (for tests that memory is released).
static LIVE: AtomicUsize = AtomicUsize::new(0);

/// How many [`SceneCache`]s exist in this process: a dropped cache (and
/// with it, what it held) is no longer counted.
pub fn live_caches() -> usize {
    LIVE.load(Ordering::Relaxed)
}

/// What a cache has done since it was made: how often each derived part
/// was built (a render that reuses everything adds only to `renders`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CacheCounts {
    /// Renders through the cache.
    pub renders: u64,
    /// Full draw lists flattened.
    pub draw_lists: u64,
    /// Culled draw lists (of a view or of the shadow casters) flattened
    /// because what culling kept changed.
    pub culled_draw_lists: u64,
    /// Draw lists whose lights, ambient or background were patched.
    pub lighting_updates: u64,
    /// Scene-graph bounds (for culling) computed.
    pub bounds: u64,
    /// Acceleration structures built from nothing.
    pub accel_builds: u64,
    /// Two-level structures rebuilt over new objects, keeping the
    /// structures of the meshes they already had.
    pub accel_rebuilds: u64,
    /// Two-level structures whose top level alone was rebuilt after nodes
    /// moved.
    pub top_rebuilds: u64,
    /// BSP trees (`visibility = bsp`) built over the full draw list.
    pub bsp_builds: u64,
    /// Sets of environment probes (the rasterizer's mirrors and glass)
    /// rendered.
    pub probe_builds: u64,
}

/// Bytes a cache holds, by part (capacities of its arrays, approximately).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CacheMemory {
    /// The full draw list.
    pub draw_list: usize,
    /// The acceleration structure.
    pub accel: usize,
    /// The scene-graph bounds.
    pub bounds: usize,
    /// The BSP trees of the full draw list.
    pub bsp: usize,
    /// Per-view buffers: culled draw lists, the rasterizer's buffers and
    /// shadow maps, spare frames.
    pub views: usize,
}

impl CacheMemory {
    /// All of it.
    pub fn total(&self) -> usize {
        self.draw_list + self.accel + self.bounds + self.bsp + self.views
    }
}

/// The parts of a scene a render depends on, as the cache last saw them.
struct SceneKey {
    meshes: Vec<Arc<Mesh>>,
    transforms: Vec<Mat4>,
    materials: Vec<Vec<Material>>,
    nodes: Vec<(Option<NodeId>, Mat4)>,
    spheres: Vec<Sphere>,
    planes: Vec<Plane>,
    primitives: Vec<Primitives>,
    analytic: Vec<AnalyticLeaf>,
    lights: Vec<Light>,
    ambient: Vec3,
    background: Vec3,
    environment: Option<Arc<Environment>>,
}

/// What differs between a scene and a key.
#[derive(Clone, Copy, Debug, Default)]
struct Change {
    /// Objects, meshes, spheres' or planes' shapes, points and lines, the
    /// graph's shape.
    geometry: bool,
    /// World transforms (a node moved).
    transforms: bool,
    /// Materials of objects, spheres or planes, colours of points and lines.
    materials: bool,
    /// Lights, ambient, background, environment (by identity).
    lighting: bool,
}

impl Change {
    fn any(&self) -> bool {
        self.geometry || self.transforms || self.materials || self.lighting
    }
}

impl SceneKey {
    fn of(scene: &Scene) -> SceneKey {
        SceneKey {
            meshes: scene.objects.iter().map(|o| Arc::clone(&o.mesh)).collect(),
            transforms: scene.objects.iter().map(|o| o.world_from_object).collect(),
            materials: scene.objects.iter().map(|o| o.materials.clone()).collect(),
            nodes: scene.nodes.iter().map(|n| (n.parent, n.local)).collect(),
            spheres: scene.spheres.clone(),
            planes: scene.planes.clone(),
            primitives: scene.primitives.clone(),
            analytic: scene.analytic.clone(),
            lights: scene.lights.clone(),
            ambient: scene.ambient,
            background: scene.background,
            environment: scene.environment.clone(),
        }
    }

    /// What changed from the key to `scene`.
    fn compare(&self, scene: &Scene) -> Change {
        let o = &scene.objects;
        let same_objects = self.meshes.len() == o.len()
            && self
                .meshes
                .iter()
                .zip(o)
                .all(|(m, o)| Arc::ptr_eq(m, &o.mesh) && o.node < scene.nodes.len());
        let shapes_same = self.spheres.len() == scene.spheres.len()
            && self.planes.len() == scene.planes.len()
            && self
                .planes
                .iter()
                .zip(&scene.planes)
                .all(|(a, b)| a.point == b.point && a.normal == b.normal)
            && self.primitives.len() == scene.primitives.len()
            && self
                .primitives
                .iter()
                .zip(&scene.primitives)
                .all(|(a, b)| Arc::ptr_eq(&a.mesh, &b.mesh) && a.node == b.node)
            && self.analytic == scene.analytic
            && self.nodes.len() == scene.nodes.len()
            && self
                .nodes
                .iter()
                .zip(&scene.nodes)
                .all(|(a, n)| a.0 == n.parent);
        let geometry = !(same_objects && shapes_same);
        let transforms = !geometry
            && (!self
                .transforms
                .iter()
                .zip(o)
                .all(|(m, o)| *m == o.world_from_object)
                || !self
                    .nodes
                    .iter()
                    .zip(&scene.nodes)
                    .all(|(a, n)| a.1 == n.local)
                || !self
                    .spheres
                    .iter()
                    .zip(&scene.spheres)
                    .all(|(a, b)| a.center == b.center && a.radius == b.radius)
                || !self
                    .primitives
                    .iter()
                    .zip(&scene.primitives)
                    .all(|(a, b)| a.world_from_object == b.world_from_object));
        let materials = self.materials.len() != o.len()
            || !self.materials.iter().zip(o).all(|(m, o)| *m == o.materials)
            || !self
                .spheres
                .iter()
                .zip(&scene.spheres)
                .all(|(a, b)| a.material == b.material)
            || !self
                .planes
                .iter()
                .zip(&scene.planes)
                .all(|(a, b)| a.material == b.material)
            || !self
                .primitives
                .iter()
                .zip(&scene.primitives)
                .all(|(a, b)| a.color == b.color && a.emissive == b.emissive);
        let lighting = self.lights != scene.lights
            || self.ambient != scene.ambient
            || self.background != scene.background
            || !same_environment(&self.environment, &scene.environment);
        Change {
            geometry,
            transforms,
            materials,
            lighting,
        }
    }
}

/// Whether two environments are the same one (by `Arc` identity, as
/// meshes are: an environment is not changed in place).
fn same_environment(a: &Option<Arc<Environment>>, b: &Option<Arc<Environment>>) -> bool {
    match (a, b) {
        (None, None) => true,
        (Some(a), Some(b)) => Arc::ptr_eq(a, b),
        _ => false,
    }
}

/// The derived state every view of one scene shares.
#[derive(Default)]
pub(super) struct Shared {
    key: Option<SceneKey>,
    /// Bumped whenever the draw list is flattened again: the views' culled
    /// draw lists of an older generation are stale.
    pub(super) generation: u64,
    draw: Option<DrawList>,
    graph: Option<SceneBounds>,
    bounds: Option<Aabb>,
    accel: Option<(AccelKind, Levels, SceneAccel)>,
    /// Whether the structure was built for the render in progress.
    accel_fresh: bool,
    /// The BSP trees of the full draw list, built by the first render
    /// that draws it with `visibility = bsp` (views share them).
    bsp: OnceLock<BspScene>,
    /// How many times `bsp` was built (views build it through `&self`).
    bsp_builds: AtomicU64,
    pub(super) counts: CacheCounts,
}

/// What the rasterizer derives from a scene without a camera, kept while
/// what it depends on is unchanged: the emitters' stand-in lights (on the
/// geometry, transforms and materials) and the environment probes (on all
/// of the scene, with those lights, and the settings they are drawn with).
#[derive(Default)]
pub(super) struct Extras {
    stand_ins: Option<(SceneKey, u32, Vec<Light>)>,
    probes: Option<(SceneKey, ProbeSettings, Option<Arc<Probes>>)>,
    pub(super) probe_builds: u64,
}

/// The settings environment probes are drawn with.
#[derive(Clone, Copy, Debug, PartialEq)]
struct ProbeSettings {
    raster: crate::raster::RasterSettings,
    shadows: bool,
    filter: crate::raster::ShadowFilter,
}

impl Extras {
    /// `scene` with the stand-ins of its emitters among its lights (for
    /// the rasterizer), `None` when it has no emitter.
    pub(super) fn with_stand_ins(&mut self, scene: &Scene, n: u32) -> Option<Scene> {
        if !crate::scene::emitters::has_emitters(scene) {
            return None;
        }
        let kept = match &self.stand_ins {
            Some((key, m, lights)) if *m == n => {
                let c = key.compare(scene);
                (!(c.geometry || c.transforms || c.materials)).then(|| lights.clone())
            }
            _ => None,
        };
        let lights = kept.unwrap_or_else(|| {
            let lights = crate::scene::emitters::emitter_stand_ins(scene, n);
            self.stand_ins = Some((SceneKey::of(scene), n, lights.clone()));
            lights
        });
        let mut lit = scene.clone();
        lit.lights.extend(lights);
        Some(lit)
    }

    /// The environment probes of `scene` for a rasterized frame with
    /// `options` (`render::probes`): the kept ones while the scene and the
    /// settings they are drawn with are unchanged.
    pub(super) fn probes(
        &mut self,
        scene: &Scene,
        options: &crate::render::RenderOptions,
    ) -> Result<Option<Arc<Probes>>> {
        let settings = ProbeSettings {
            raster: crate::raster::RasterSettings {
                viewport: None,
                scissor: None,
                msaa: 1,
                ..options.raster_settings()
            },
            shadows: options.shadows,
            filter: options.shadow_filter,
        };
        if let Some((key, s, probes)) = &self.probes {
            if *s == settings && !key.compare(scene).any() {
                return Ok(probes.clone());
            }
        }
        let probes = crate::render::probes::build_probes(scene, options)?.map(Arc::new);
        if probes.is_some() {
            self.probe_builds += 1;
        }
        self.probes = Some((SceneKey::of(scene), settings, probes.clone()));
        Ok(probes)
    }
}

/// What a view needs of the shared state.
#[derive(Clone, Copy, Debug)]
pub(super) struct Needs {
    /// The scene graph's bounds (frustum culling).
    pub graph: bool,
    /// The box of the draw list's positions (caster culling).
    pub bounds: bool,
    /// The acceleration structure and its settings (the ray tracer).
    pub accel: Option<(AccelKind, Levels)>,
}

impl Shared {
    /// Brings the state up to date with `scene` for a render that needs
    /// `needs`; returns how long it took.
    pub(super) fn sync(&mut self, scene: &Scene, needs: Needs) -> Result<Duration> {
        let start = Instant::now();
        self.counts.renders += 1;
        let change = match &self.key {
            None => Change {
                geometry: true,
                ..Change::default()
            },
            Some(k) => k.compare(scene),
        };
        let moved = change.geometry || change.transforms;
        if moved || change.materials {
            self.draw = None;
            self.bsp = OnceLock::new();
        }
        if moved {
            self.graph = None;
            self.bounds = None;
        }
        if change.any() {
            self.key = Some(SceneKey::of(scene));
        }
        if let Some(d) = self.draw.as_mut().filter(|_| change.lighting) {
            d.lights = scene.lights.clone();
            d.ambient = scene.ambient;
            d.background = scene.background;
            d.environment = scene.environment.clone();
            self.counts.lighting_updates += 1;
        } else if self.draw.is_none() {
            self.draw = Some(DrawList::from_scene(scene));
            self.generation += 1;
            self.counts.draw_lists += 1;
        }
        let draw = self.draw.as_ref().expect("flattened");
        if needs.graph && self.graph.is_none() {
            self.graph = Some(SceneBounds::new(scene));
            self.counts.bounds += 1;
        }
        if needs.bounds && self.bounds.is_none() {
            self.bounds = Some(crate::raster::shadow::draw_bounds(scene));
        }
        self.accel_fresh = false;
        if let Some((kind, levels)) = needs.accel {
            let kept = self.accel.take();
            let same_settings = kept
                .as_ref()
                .is_some_and(|(k, l, _)| *k == kind && *l == levels);
            self.accel = match kept {
                Some(entry) if same_settings && !moved => Some(entry),
                Some((k, l, mut a)) if same_settings && a.is_two_level() => {
                    self.accel_fresh = true;
                    if !levels.two_level_for(scene) {
                        self.counts.accel_builds += 1;
                        Some((k, l, SceneAccel::build(scene, draw, kind, levels)?))
                    } else if change.geometry {
                        let inst = a.into_instances().expect("two levels");
                        let inst = InstanceAccel::rebuild(inst, scene)?;
                        self.counts.accel_rebuilds += 1;
                        Some((k, l, SceneAccel::from_instances(scene, draw, inst)?))
                    } else {
                        a.move_instances(scene, draw)?;
                        self.counts.top_rebuilds += 1;
                        Some((k, l, a))
                    }
                }
                _ => {
                    self.accel_fresh = true;
                    self.counts.accel_builds += 1;
                    Some((kind, levels, SceneAccel::build(scene, draw, kind, levels)?))
                }
            };
        }
        Ok(start.elapsed())
    }

    /// The full draw list (after [`Shared::sync`]).
    pub(super) fn draw(&self) -> &DrawList {
        self.draw.as_ref().expect("synced")
    }

    /// The scene graph's bounds, when synced with `needs.graph`.
    pub(super) fn graph(&self) -> Result<&SceneBounds> {
        self.graph
            .as_ref()
            .ok_or_else(|| Error::invalid("the scene's bounds were not prepared"))
    }

    /// The box of the positions, when synced with `needs.bounds`.
    pub(super) fn bounds(&self) -> Result<&Aabb> {
        self.bounds
            .as_ref()
            .ok_or_else(|| Error::invalid("the scene's box was not prepared"))
    }

    /// The acceleration structure and whether it was built (not kept) for
    /// this render, when synced with `needs.accel`.
    pub(super) fn accel(&self) -> Result<(&SceneAccel, bool)> {
        self.accel
            .as_ref()
            .map(|(_, _, a)| (a, self.accel_fresh))
            .ok_or_else(|| Error::invalid("the acceleration structure was not prepared"))
    }

    /// The BSP trees of the full draw list (after [`Shared::sync`]): the
    /// kept ones, or built now; with how long building took now (`None`
    /// when kept). Two views asking at once may both build them (the same
    /// trees); one is kept.
    pub(super) fn bsp(&self) -> Result<(&BspScene, Option<Duration>)> {
        if let Some(b) = self.bsp.get() {
            return Ok((b, None));
        }
        let draw =
            (self.draw.as_ref()).ok_or_else(|| Error::invalid("the scene was not prepared"))?;
        let start = Instant::now();
        let built = BspScene::build(draw)?;
        let time = start.elapsed();
        if self.bsp.set(built).is_ok() {
            self.bsp_builds.fetch_add(1, Ordering::Relaxed);
        }
        Ok((self.bsp.get().expect("set"), Some(time)))
    }

    /// The counts, with the BSP builds of the views.
    pub(super) fn counts(&self) -> CacheCounts {
        CacheCounts {
            bsp_builds: self.counts.bsp_builds + self.bsp_builds.load(Ordering::Relaxed),
            ..self.counts
        }
    }

    fn memory(&self) -> (usize, usize, usize, usize) {
        let draw = self.draw.as_ref().map_or(0, draw_list_bytes);
        let accel = self.accel.as_ref().map_or(0, |(_, _, a)| a.report().memory);
        let bounds = self.graph.as_ref().map_or(0, |g| g.memory_bytes());
        let bsp = self.bsp.get().map_or(0, |b| {
            b.opaque.memory_bytes() + b.transparent.memory_bytes()
        });
        (draw, accel, bounds, bsp)
    }
}

/// Bytes of a draw list's arrays (capacities).
pub(super) fn draw_list_bytes(d: &DrawList) -> usize {
    fn cap<T>(v: &Vec<T>) -> usize {
        v.capacity() * std::mem::size_of::<T>()
    }
    cap(&d.positions)
        + cap(&d.normals)
        + cap(&d.uvs)
        + cap(&d.tangents)
        + cap(&d.vertex_material)
        + cap(&d.triangles)
        + cap(&d.triangle_material)
        + cap(&d.triangle_object)
        + cap(&d.materials)
        + cap(&d.object_spans)
}

/// A draw list flattened from part of the scene (what culling kept), and
/// what it was flattened from.
pub(super) struct Culled {
    pub generation: u64,
    pub objects: Vec<usize>,
    pub spheres: Vec<usize>,
    pub draw: DrawList,
}

impl Culled {
    /// The kept draw list for `objects` and `spheres` of `scene`: the one
    /// in `slot` when it was flattened from the same part of the same
    /// generation, else flattened now (and counted).
    pub fn get<'a>(
        slot: &'a mut Option<Culled>,
        scene: &Scene,
        generation: u64,
        objects: &[usize],
        spheres: &[usize],
        counts: &mut u64,
    ) -> &'a DrawList {
        let fresh = slot.as_ref().is_some_and(|c| {
            c.generation == generation && c.objects == objects && c.spheres == spheres
        });
        if !fresh {
            *counts += 1;
            *slot = Some(Culled {
                generation,
                objects: objects.to_vec(),
                spheres: spheres.to_vec(),
                draw: DrawList::from_objects(scene, objects, spheres),
            });
        }
        let draw = &mut slot.as_mut().expect("set").draw;
        // A lighting change patches the shared list without a new
        // generation: the kept culled list takes the same patch.
        if draw.lights != scene.lights
            || draw.ambient != scene.ambient
            || draw.background != scene.background
            || !same_environment(&draw.environment, &scene.environment)
        {
            draw.lights = scene.lights.clone();
            draw.ambient = scene.ambient;
            draw.background = scene.background;
            draw.environment = scene.environment.clone();
        }
        draw
    }
}

/// What one view keeps between renders: the rasterizer's buffers and
/// shadow maps, the last culled draw lists, a spare frame.
#[derive(Default)]
pub(super) struct ViewScratch {
    pub rasterizer: crate::raster::Rasterizer,
    pub view: Option<Culled>,
    pub casters: Option<Culled>,
    pub spare: Option<crate::frame::FrameBuffer>,
    /// Spare auxiliary buffers (`frame::AuxBuffers::reuse`).
    pub spare_aux: Option<crate::frame::AuxBuffers>,
}

impl ViewScratch {
    fn memory(&self) -> usize {
        let culled = |c: &Option<Culled>| c.as_ref().map_or(0, |c| draw_list_bytes(&c.draw));
        let spare = self.spare.as_ref().map_or(0, |f| {
            f.color.capacity() * std::mem::size_of::<Vec3>()
                + f.depth.capacity() * std::mem::size_of::<f32>()
        });
        let aux = self.spare_aux.as_ref().map_or(0, |a| a.memory_bytes());
        culled(&self.view) + culled(&self.casters) + spare + aux + self.rasterizer.memory_bytes()
    }

    /// A frame buffer of `width`×`height` made of the spare one's arrays
    /// where they have that size (`FrameBuffer::reuse`).
    pub fn frame_buffer(&mut self, width: u32, height: u32) -> Result<crate::frame::FrameBuffer> {
        crate::frame::FrameBuffer::reuse(self.spare.take(), width, height)
    }
}

/// What a render derives from a scene, kept for the next render of the
/// same scene (see the module docs). Used by
/// [`SceneCache::render`](crate::render::SceneCache::render) and by a
/// [`PreparedRenderer`](crate::render::PreparedRenderer).
pub struct SceneCache {
    pub(super) shared: Shared,
    pub(super) extras: Extras,
    pub(super) views: Vec<ViewScratch>,
    pub(super) pool: Option<(usize, rayon::ThreadPool)>,
}

impl Default for SceneCache {
    fn default() -> Self {
        LIVE.fetch_add(1, Ordering::Relaxed);
        SceneCache {
            shared: Shared::default(),
            extras: Extras::default(),
            views: vec![ViewScratch::default()],
            pool: None,
        }
    }
}

impl Drop for SceneCache {
    fn drop(&mut self) {
        LIVE.fetch_sub(1, Ordering::Relaxed);
    }
}

impl SceneCache {
    /// An empty cache: its first render builds everything.
    pub fn new() -> SceneCache {
        SceneCache::default()
    }

    /// The scene's full draw list as the last render or
    /// [`prepare`](SceneCache::prepare) flattened it (`None` before):
    /// for the benches that time one stage of a frame on the draw list the
    /// frames draw (`pinhole bench shadows`' depth-only passes).
    pub fn draw_list(&self) -> Option<&DrawList> {
        self.shared.draw.as_ref()
    }

    /// What the cache has built so far.
    pub fn counts(&self) -> CacheCounts {
        CacheCounts {
            probe_builds: self.extras.probe_builds,
            ..self.shared.counts()
        }
    }

    /// What the cache holds.
    pub fn memory(&self) -> CacheMemory {
        let (draw_list, accel, bounds, bsp) = self.shared.memory();
        CacheMemory {
            draw_list,
            accel,
            bounds,
            bsp,
            views: self.views.iter().map(ViewScratch::memory).sum(),
        }
    }

    /// Drops everything derived (the next render builds it again).
    pub fn clear(&mut self) {
        let counts = self.shared.counts();
        self.shared = Shared {
            counts,
            ..Shared::default()
        };
        self.views = vec![ViewScratch::default()];
        self.extras = Extras {
            probe_builds: self.extras.probe_builds,
            ..Extras::default()
        };
    }

    /// Gives a finished frame's buffers back for the next render of the
    /// same size (no allocation then). Arrays taken out of the frame
    /// (left empty) are simply made anew.
    pub fn recycle(&mut self, frame: crate::render::Frame) {
        self.give_back(frame.fb, frame.aux);
    }

    /// Arrays of an earlier frame handed back for the next render (a
    /// finished frame's, or a binding's whose user has freed them): each
    /// non-empty one takes its slot in the spare frame unless the slot
    /// already holds an array of that length.
    pub fn give_back(
        &mut self,
        fb: crate::frame::FrameBuffer,
        aux: Option<crate::frame::AuxBuffers>,
    ) {
        /// The array kept of `old` and `new`.
        fn keep<T>(old: &mut Vec<T>, new: Vec<T>) {
            if !new.is_empty() && old.len() != new.len() {
                *old = new;
            }
        }
        let view = &mut self.views[0];
        match &mut view.spare {
            Some(old) => {
                keep(&mut old.color, fb.color);
                keep(&mut old.depth, fb.depth);
                (old.width, old.height) = (fb.width, fb.height);
            }
            None => view.spare = Some(fb),
        }
        if let Some(aux) = aux {
            match &mut view.spare_aux {
                Some(old) => {
                    keep(&mut old.instance_id, aux.instance_id);
                    keep(&mut old.triangle_id, aux.triangle_id);
                    keep(&mut old.normal, aux.normal);
                    keep(&mut old.albedo, aux.albedo);
                    (old.width, old.height) = (aux.width, aux.height);
                }
                None => view.spare_aux = Some(aux),
            }
        }
    }

    /// The thread pool of `threads` (built once and kept), or `None` for
    /// the current pool.
    pub(super) fn pool(&mut self, threads: Option<usize>) -> Result<Option<&rayon::ThreadPool>> {
        let Some(n) = threads else {
            return Ok(None);
        };
        if !matches!(&self.pool, Some((m, _)) if *m == n) {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| Error::invalid(format!("cannot start {n} threads: {e}")))?;
            self.pool = Some((n, pool));
        }
        Ok(self.pool.as_ref().map(|(_, p)| p))
    }
}
