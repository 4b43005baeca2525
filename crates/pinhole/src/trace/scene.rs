//! The scene side of the ray tracer (notes: "To find intersections",
//! "Acceleration Techniques"): [`TraceScene`] holds the draw list's mesh
//! triangles and the scene's spheres in an acceleration structure, plus the
//! infinite planes, and answers the paired queries `intersect` (closest
//! hit, packets through the BVH) and `occluded` (shadow rays), letting rays
//! through cut-out surfaces (alpha masks, hidden materials).
//!
//! Consumes a [`Scene`] and its [`DrawList`]; consumed by the Whitted
//! recursion (`trace::whitted`), the frame loop (`trace::frame`), the
//! auxiliary outputs (`trace::aov`) and the benchmarks.

use std::time::Instant;

use glam::Vec3;
use rayon::prelude::*;

use super::accel::brute::BruteForce;
use super::accel::bvh::Bvh;
use super::accel::common::TraversalCounters;
use super::accel::grid::Grid;
use super::accel::hgrid::HGrid;
use super::accel::instance::{InstanceAccel, Levels};
use super::accel::kdtree::KdTree;
use super::accel::octree::Octree;
use super::accel::{closer, Accel, AccelKind, Primitives};
use super::intersect::{ray_plane, ray_sphere, ray_triangle_watertight, PreparedRay};
use super::settings::AccelReport;
use super::{Hit, Ray};
use crate::error::{Error, Result};
use crate::geometry::Aabb;
use crate::scene::material::fragment_alpha;
use crate::scene::{AlphaMode, DrawList, Material, Plane, Scene, Sphere, UvFootprint};

/// The bounded primitives the acceleration structure holds: the draw
/// list's mesh triangles, then the scene's spheres.
pub struct ScenePrimitives<'a> {
    positions: &'a [Vec3],
    pub(super) triangles: &'a [[u32; 3]],
    pub(super) spheres: &'a [Sphere],
}

impl<'a> ScenePrimitives<'a> {
    /// The draw list's mesh triangles, then the scene's spheres.
    fn of(scene: &'a Scene, draw: &'a DrawList) -> ScenePrimitives<'a> {
        ScenePrimitives {
            positions: &draw.positions,
            triangles: &draw.triangles[..draw.mesh_triangles],
            spheres: &scene.spheres,
        }
    }

    fn corners(&self, i: usize) -> [Vec3; 3] {
        self.triangles[i].map(|v| self.positions[v as usize])
    }
}

impl Primitives for ScenePrimitives<'_> {
    fn len(&self) -> usize {
        self.triangles.len() + self.spheres.len()
    }

    fn bounds(&self, i: usize) -> Aabb {
        if i < self.triangles.len() {
            Aabb::from_points(self.corners(i).iter())
        } else {
            let s = &self.spheres[i - self.triangles.len()];
            Aabb {
                min: s.center - Vec3::splat(s.radius),
                max: s.center + Vec3::splat(s.radius),
            }
        }
    }

    #[inline]
    fn intersect(&self, i: usize, ray: &Ray, t_min: f32, t_max: f32) -> Option<(f32, f32, f32)> {
        if i < self.triangles.len() {
            let [a, b, c] = self.corners(i);
            ray_triangle_watertight(ray, a, b, c, t_min, t_max)
        } else {
            let s = &self.spheres[i - self.triangles.len()];
            ray_sphere(ray, s.center, s.radius, t_min, t_max).map(|t| (t, 0.0, 0.0))
        }
    }

    #[inline]
    fn triangle(&self, i: usize) -> Option<[Vec3; 3]> {
        (i < self.triangles.len()).then(|| self.corners(i))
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
        // The watertight test's per-ray set-up is done once per ray, in
        // `PreparedRay`, not once per triangle as `intersect` must.
        for &i in ids {
            let t_max = best.map_or(t_max, |b| b.t);
            let found = if (i as usize) < self.triangles.len() {
                let [a, b, c] = self.corners(i as usize);
                ray.watertight.intersect(a, b, c, t_min, t_max)
            } else {
                self.intersect(i as usize, &ray.ray, t_min, t_max)
            };
            if let Some((t, u, v)) = found {
                let h = Hit {
                    t,
                    primitive: i,
                    u,
                    v,
                };
                if closer(&h, best) {
                    *best = Some(h);
                }
            }
        }
    }
}

/// The built structure, kept by type: packets traverse the BVH directly,
/// and the work counters are each structure's own.
enum Structure {
    Brute(BruteForce),
    Grid(Grid),
    Hgrid(HGrid),
    Octree(Octree),
    Kdtree(KdTree),
    Bvh(Bvh),
}

impl Structure {
    fn accel(&self) -> &dyn Accel {
        match self {
            Structure::Brute(a) => a,
            Structure::Grid(a) => a,
            Structure::Hgrid(a) => a,
            Structure::Octree(a) => a,
            Structure::Kdtree(a) => a,
            Structure::Bvh(a) => a,
        }
    }

    /// The closest hit, counting (nodes or cells visited, primitives tested).
    fn intersect_counted(
        &self,
        prims: &dyn Primitives,
        ray: &Ray,
        t_max: f32,
        count: &mut (u64, u64),
    ) -> Option<Hit> {
        let mut c = TraversalCounters::default();
        let hit = match self {
            Structure::Brute(a) => {
                count.1 += prims.len() as u64;
                return a.intersect(prims, ray, 0.0, t_max);
            }
            Structure::Grid(a) => a.intersect_counted(prims, ray, 0.0, t_max, &mut c),
            Structure::Hgrid(a) => a.intersect_counted(prims, ray, 0.0, t_max, &mut c),
            Structure::Octree(a) => a.intersect_counted(prims, ray, 0.0, t_max, &mut c),
            Structure::Kdtree(a) => a.intersect_counted(prims, ray, 0.0, t_max, &mut c),
            Structure::Bvh(a) => {
                let mut b = super::accel::bvh::TraversalCounters::default();
                let h = a.intersect_counted(prims, ray, 0.0, t_max, &mut b);
                count.0 += b.nodes_visited;
                count.1 += b.primitives_tested;
                return h;
            }
        };
        count.0 += c.nodes_visited;
        count.1 += c.primitives_tested;
        hit
    }
}

/// A scene's acceleration structure, built once and owned (it borrows
/// nothing): the structure over the draw list's mesh triangles and the
/// scene's spheres, or the two-level structure, with its build report.
/// [`TraceScene::with_accel`] traces through it while the scene and its
/// draw list are the ones it was built over — the render layer keeps one
/// between renders of an unchanged scene (`render::SceneCache`).
pub struct SceneAccel {
    accel: Structure,
    /// Per-mesh structures under an instance BVH (`trace::accel::instance`),
    /// used instead of `accel` when present.
    two_level: Option<InstanceAccel>,
    report: AccelReport,
    /// The mesh triangles and bounded primitives (triangles, then spheres)
    /// it was built over.
    mesh_triangles: usize,
    primitives: usize,
}

impl SceneAccel {
    /// Builds the structure of `kind` over `scene` and its full draw list,
    /// with one or two levels as `levels` says (two: one structure of
    /// `kind` per unique mesh under an instance BVH).
    pub fn build(
        scene: &Scene,
        draw: &DrawList,
        kind: AccelKind,
        levels: Levels,
    ) -> Result<SceneAccel> {
        if levels.two_level_for(scene) {
            Self::from_instances(scene, draw, InstanceAccel::build(scene, kind)?)
        } else {
            Self::one_level(scene, draw, kind)
        }
    }

    /// One structure of `kind` over all of `draw`'s mesh triangles and
    /// `scene`'s spheres.
    fn one_level(scene: &Scene, draw: &DrawList, kind: AccelKind) -> Result<SceneAccel> {
        scene.validate()?;
        let prims = ScenePrimitives::of(scene, draw);
        let start = Instant::now();
        let (accel, memory, nodes) = build_accel(kind, &prims)?;
        let report = AccelReport {
            kind,
            build: start.elapsed(),
            memory,
            nodes,
            per_ray: None,
            instances: None,
            reused: false,
        };
        Ok(SceneAccel {
            accel,
            two_level: None,
            report,
            mesh_triangles: draw.mesh_triangles,
            primitives: prims.len(),
        })
    }

    /// An already built (or refitted) two-level structure of `scene`;
    /// `draw` must be the scene's full draw list ([`DrawList::from_scene`]),
    /// whose triangles the hits name.
    pub fn from_instances(
        scene: &Scene,
        draw: &DrawList,
        instances: InstanceAccel,
    ) -> Result<SceneAccel> {
        scene.validate()?;
        if instances.mesh_triangles() != draw.mesh_triangles
            || draw.mesh_triangles != scene.triangle_count()
        {
            return Err(Error::invalid(format!(
                "the two-level structure holds {} mesh triangles, the draw list {} and the scene {}: use the scene's full draw list",
                instances.mesh_triangles(),
                draw.mesh_triangles,
                scene.triangle_count()
            )));
        }
        let st = *instances.stats();
        let report = AccelReport {
            kind: instances.kind(),
            build: st.mesh_build_time + st.top_time,
            memory: st.memory_bytes,
            nodes: st.nodes,
            per_ray: None,
            instances: Some(st),
            reused: false,
        };
        Ok(SceneAccel {
            accel: Structure::Brute(BruteForce),
            two_level: Some(instances),
            report,
            mesh_triangles: draw.mesh_triangles,
            primitives: draw.mesh_triangles + scene.spheres.len(),
        })
    }

    /// The build report.
    pub fn report(&self) -> &AccelReport {
        &self.report
    }

    /// Whether it has two levels.
    pub fn is_two_level(&self) -> bool {
        self.two_level.is_some()
    }

    /// After nodes moved (the same objects on the same meshes, the same
    /// spheres): a two-level structure takes the new world transforms and
    /// rebuilds only its top level — the per-mesh structures are kept —
    /// and the report says so (`build` is the top level's time). Errors
    /// for a one-level structure, which must be built again.
    pub fn move_instances(&mut self, scene: &Scene, draw: &DrawList) -> Result<()> {
        let Some(two) = self.two_level.as_mut() else {
            return Err(Error::invalid(
                "a one-level structure cannot follow moved nodes: build it again",
            ));
        };
        if scene.spheres.len() + draw.mesh_triangles != self.primitives {
            return Err(Error::invalid(
                "the scene's primitives changed in number: build the structure again",
            ));
        }
        two.rebuild_top(scene)?;
        let st = *two.stats();
        self.report = AccelReport {
            kind: two.kind(),
            build: st.top_time,
            memory: st.memory_bytes,
            nodes: st.nodes,
            per_ray: None,
            instances: Some(st),
            reused: false,
        };
        Ok(())
    }

    /// Gives back the two-level structure (to refit it after nodes moved).
    pub fn into_instances(self) -> Option<InstanceAccel> {
        self.two_level
    }
}

/// A value a [`TraceScene`] owns or borrows.
enum Held<'a, T> {
    Owned(T),
    Borrowed(&'a T),
}

impl<T> std::ops::Deref for Held<'_, T> {
    type Target = T;
    fn deref(&self) -> &T {
        match self {
            Held::Owned(t) => t,
            Held::Borrowed(t) => t,
        }
    }
}

/// A scene made ready for ray tracing: primitives and their structure
/// (built for it, or a [`SceneAccel`] kept from before).
pub struct TraceScene<'a> {
    pub(super) draw: &'a DrawList,
    pub(super) prims: ScenePrimitives<'a>,
    pub(super) planes: &'a [Plane],
    built: Held<'a, SceneAccel>,
    pub(super) report: AccelReport,
    /// Whether any surface is cut out (an alpha mask, see [`Cutout`]):
    /// only then are hits tested against their materials.
    cutouts: bool,
}

/// Whether a material's surface is there where a ray meets it, as the
/// rasterizer's `visibility::classify` and `fragment_alpha` decide: an
/// untextured alpha mask below its cutoff is nowhere, a textured one
/// where its texel passes the cutoff, everything else everywhere (a
/// transparent surface too: rays are refracted through it, and it stops
/// shadow rays, as it casts in the shadow maps).
#[derive(Clone, Copy, PartialEq, Eq)]
enum Cutout {
    Solid,
    Masked,
    Hidden,
}

impl Cutout {
    fn of(m: &Material) -> Cutout {
        use crate::scene::material::{classify, AlphaClass};
        match (classify(m), m.alpha_mode) {
            (AlphaClass::Hidden, _) => Cutout::Hidden,
            (AlphaClass::Transparent, AlphaMode::Mask(_)) => Cutout::Masked,
            _ => Cutout::Solid,
        }
    }
}

/// Whether any material the scene's primitives use is cut out.
fn any_cutouts(scene: &Scene, draw: &DrawList) -> bool {
    draw.materials
        .iter()
        .chain(scene.spheres.iter().map(|s| &s.material))
        .chain(scene.planes.iter().map(|p| &p.material))
        .any(|m| Cutout::of(m) != Cutout::Solid)
}

impl<'a> TraceScene<'a> {
    /// Builds the acceleration structure of `kind` over the scene.
    pub fn new(scene: &'a Scene, draw: &'a DrawList, kind: AccelKind) -> Result<TraceScene<'a>> {
        let built = SceneAccel::one_level(scene, draw, kind)?;
        Ok(Self::over(scene, draw, Held::Owned(built)))
    }

    /// As [`TraceScene::new`], with one or two levels as `levels` says
    /// (two: one structure of `kind` per unique mesh under an instance BVH).
    pub fn with_levels(
        scene: &'a Scene,
        draw: &'a DrawList,
        kind: AccelKind,
        levels: Levels,
    ) -> Result<TraceScene<'a>> {
        let built = SceneAccel::build(scene, draw, kind, levels)?;
        Ok(Self::over(scene, draw, Held::Owned(built)))
    }

    /// A scene traced through an already built (or refitted) two-level
    /// structure of the same scene; `draw` must be the scene's full draw
    /// list ([`DrawList::from_scene`]), whose triangles the hits name.
    pub fn from_instances(
        scene: &'a Scene,
        draw: &'a DrawList,
        instances: InstanceAccel,
    ) -> Result<TraceScene<'a>> {
        let built = SceneAccel::from_instances(scene, draw, instances)?;
        Ok(Self::over(scene, draw, Held::Owned(built)))
    }

    /// A scene traced through `built`, a structure kept from before. The
    /// caller guarantees it was built over this scene's geometry as it is
    /// now (the render layer's cache keys it by the meshes, transforms
    /// and spheres); a draw list or scene of another size is refused.
    pub fn with_accel(
        scene: &'a Scene,
        draw: &'a DrawList,
        built: &'a SceneAccel,
    ) -> Result<TraceScene<'a>> {
        scene.validate()?;
        if built.mesh_triangles != draw.mesh_triangles
            || built.primitives != draw.mesh_triangles + scene.spheres.len()
        {
            return Err(Error::invalid(format!(
                "the structure was built over {} primitives ({} mesh triangles), the scene has {} ({}): build it again",
                built.primitives,
                built.mesh_triangles,
                draw.mesh_triangles + scene.spheres.len(),
                draw.mesh_triangles
            )));
        }
        Ok(Self::over(scene, draw, Held::Borrowed(built)))
    }

    fn over(scene: &'a Scene, draw: &'a DrawList, built: Held<'a, SceneAccel>) -> TraceScene<'a> {
        TraceScene {
            draw,
            prims: ScenePrimitives::of(scene, draw),
            planes: &scene.planes,
            report: built.report.clone(),
            built,
            cutouts: any_cutouts(scene, draw),
        }
    }

    /// Gives back the two-level structure (to refit it after nodes moved),
    /// when it owns one.
    pub fn into_instances(self) -> Option<InstanceAccel> {
        match self.built {
            Held::Owned(b) => b.two_level,
            Held::Borrowed(_) => None,
        }
    }

    /// The build report.
    pub fn report(&self) -> &AccelReport {
        &self.report
    }

    /// Marks the report as a structure kept from an earlier render (no
    /// build time in this one).
    pub fn mark_reused(&mut self) {
        self.report.build = std::time::Duration::ZERO;
        self.report.reused = true;
    }

    /// Mean nodes (or cells) visited and primitives tested per ray over
    /// `rays` (closest-hit queries in `(0, t_max]`), recorded in the report.
    pub fn measure_queries(&mut self, rays: &[Ray], t_max: f32) -> (f64, f64) {
        let mut count = (0u64, 0u64);
        if let Some(two) = &self.built.two_level {
            let mut c = super::accel::bvh::TraversalCounters::default();
            for r in rays {
                two.intersect_counted(r, 0.0, t_max, &mut c);
            }
            count = (c.nodes_visited, c.primitives_tested);
        } else {
            for r in rays {
                self.built
                    .accel
                    .intersect_counted(&self.prims, r, t_max, &mut count);
            }
        }
        let n = rays.len().max(1) as f64;
        let per_ray = (count.0 as f64 / n, count.1 as f64 / n);
        self.report.per_ray = Some(per_ray);
        per_ray
    }

    /// The closest hit in `(t_min, t_max]` on a surface that is there
    /// (cut-out texels of alpha masks and hidden materials let the ray
    /// through): the structure's, then the planes (indices after the
    /// bounded primitives).
    pub fn intersect(&self, ray: &Ray, t_min: f32, t_max: f32) -> Option<Hit> {
        let hit = self.intersect_any_surface(ray, t_min, t_max);
        self.past_cutouts(ray, t_max, hit)
    }

    /// The closest hit in `(t_min, t_max]`, cut out or not.
    fn intersect_any_surface(&self, ray: &Ray, t_min: f32, t_max: f32) -> Option<Hit> {
        let best = match &self.built.two_level {
            Some(two) => two.intersect(ray, t_min, t_max),
            None => self
                .built
                .accel
                .accel()
                .intersect(&self.prims, ray, t_min, t_max),
        };
        self.with_planes(ray, t_min, t_max, best)
    }

    /// `hit`, the closest of `ray`, or when it falls where its surface is
    /// cut out, the next that does not, up to `t_max`. Each retry starts
    /// at the last hit's parameter, which the half-open interval
    /// excludes, so it ends.
    #[inline]
    fn past_cutouts(&self, ray: &Ray, t_max: f32, mut hit: Option<Hit>) -> Option<Hit> {
        if !self.cutouts {
            return hit;
        }
        while let Some(h) = hit {
            if self.is_there(ray, &h) {
                break;
            }
            hit = self.intersect_any_surface(ray, h.t, t_max);
        }
        hit
    }

    /// The material of primitive `i` (a mesh triangle, a sphere or a plane).
    pub(super) fn material_of(&self, i: usize) -> &Material {
        let ntri = self.prims.triangles.len();
        let nsph = self.prims.spheres.len();
        if i < ntri {
            &self.draw.materials[self.draw.triangle_material[i] as usize]
        } else if i < ntri + nsph {
            &self.prims.spheres[i - ntri].material
        } else {
            &self.planes[i - ntri - nsph].material
        }
    }

    /// Whether the surface is there at `hit` ([`Cutout`]): a textured mask
    /// is tested with its texel at the finest level (a point, as a ray
    /// samples it), with the rasterizer's `fragment_alpha`.
    fn is_there(&self, ray: &Ray, hit: &Hit) -> bool {
        let i = hit.primitive as usize;
        let m = self.material_of(i);
        match Cutout::of(m) {
            Cutout::Solid => true,
            Cutout::Hidden => false,
            Cutout::Masked => {
                let weights = (i < self.prims.triangles.len())
                    .then(|| Vec3::new(1.0 - hit.u - hit.v, hit.u, hit.v));
                let at = UvFootprint {
                    uv: self.uv_at(i, ray.at(hit.t), weights),
                    ..UvFootprint::default()
                };
                fragment_alpha(m, m.diffuse_texel(&at).w) > 0.0
            }
        }
    }

    /// The closest hits of a packet of rays (coherent ones, e.g. a pixel
    /// tile): through [`Bvh::intersect_coherent`], bit-identical to
    /// [`TraceScene::intersect`] ray by ray; other structures go ray by ray.
    pub fn intersect_many(&self, rays: &[Ray], t_min: f32, t_max: f32, out: &mut [Option<Hit>]) {
        match &self.built.accel {
            Structure::Bvh(b) if self.built.two_level.is_none() => {
                b.intersect_coherent(&self.prims, rays, t_min, t_max, out);
                for (r, h) in rays.iter().zip(out.iter_mut()) {
                    *h = self.past_cutouts(r, t_max, self.with_planes(r, t_min, t_max, *h));
                }
            }
            _ => {
                for (r, h) in rays.iter().zip(out.iter_mut()) {
                    *h = self.intersect(r, t_min, t_max);
                }
            }
        }
    }

    /// `best` improved by the infinite planes, which no structure holds.
    #[inline]
    fn with_planes(&self, ray: &Ray, t_min: f32, t_max: f32, mut best: Option<Hit>) -> Option<Hit> {
        let first_plane = self.prims.len() as u32;
        for (k, p) in self.planes.iter().enumerate() {
            let t_max = best.map_or(t_max, |b| b.t);
            if let Some(t) = ray_plane(ray, p.coefficients(), t_min, t_max) {
                let h = Hit {
                    t,
                    primitive: first_plane + k as u32,
                    u: 0.0,
                    v: 0.0,
                };
                if closer(&h, &best) {
                    best = Some(h);
                }
            }
        }
        best
    }

    /// The closest hit of every ray in `(0, ∞)`: its distance (+inf for a
    /// miss) and primitive (−1 for a miss), in parallel over blocks of rays.
    /// `coherent` rays (neighbours in the slice are neighbours in space,
    /// e.g. pixel tiles) are traced in packets; others one by one.
    pub fn closest_hits(&self, rays: &[Ray], coherent: bool, t: &mut [f32], id: &mut [i32]) {
        const BLOCK: usize = 1024;
        rays.par_chunks(BLOCK)
            .zip(t.par_chunks_mut(BLOCK))
            .zip(id.par_chunks_mut(BLOCK))
            .for_each(|((rays, t), id)| {
                let mut hits = [None; BLOCK];
                let hits = &mut hits[..rays.len()];
                if coherent {
                    self.intersect_many(rays, 0.0, f32::INFINITY, hits);
                } else {
                    for (r, h) in rays.iter().zip(hits.iter_mut()) {
                        *h = self.intersect(r, 0.0, f32::INFINITY);
                    }
                }
                for ((h, t), id) in hits.iter().zip(t).zip(id) {
                    match h {
                        Some(h) => {
                            *t = h.t;
                            *id = h.primitive as i32;
                        }
                        None => {
                            *t = f32::INFINITY;
                            *id = -1;
                        }
                    }
                }
            });
    }

    /// True when a surface that is there (see [`intersect`](Self::intersect))
    /// lies on the ray in `(t_min, t_max]`.
    pub fn occluded(&self, ray: &Ray, t_min: f32, t_max: f32) -> bool {
        if self.cutouts {
            return self.intersect(ray, t_min, t_max).is_some();
        }
        self.planes
            .iter()
            .any(|p| ray_plane(ray, p.coefficients(), t_min, t_max).is_some())
            || match &self.built.two_level {
                Some(two) => two.occluded(ray, t_min, t_max),
                None => self
                    .built
                    .accel
                    .accel()
                    .occluded(&self.prims, ray, t_min, t_max),
            }
    }
}

/// Builds the structure of `kind`; returns it with its memory and node count.
fn build_accel(kind: AccelKind, prims: &ScenePrimitives<'_>) -> Result<(Structure, usize, usize)> {
    Ok(match kind {
        AccelKind::None => (Structure::Brute(BruteForce), 0, 0),
        AccelKind::Grid => {
            let g = Grid::build(prims)?;
            let st = g.stats();
            (Structure::Grid(g), st.memory_bytes, st.nodes)
        }
        AccelKind::Hgrid => {
            let g = HGrid::build(prims)?;
            let st = g.stats();
            (Structure::Hgrid(g), st.memory_bytes, st.nodes)
        }
        AccelKind::Octree => {
            let g = Octree::build(prims)?;
            let st = g.stats();
            (Structure::Octree(g), st.memory_bytes, st.nodes)
        }
        AccelKind::Kdtree => {
            let g = KdTree::build(prims)?;
            let st = g.stats();
            (Structure::Kdtree(g), st.memory_bytes, st.nodes)
        }
        AccelKind::Bvh => {
            let b = Bvh::build(prims);
            let st = *b.stats();
            (Structure::Bvh(b), st.memory_bytes, st.nodes)
        }
    })
}
