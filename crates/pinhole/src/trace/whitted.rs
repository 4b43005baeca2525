//! The Whitted ray tracer (notes: "Shading with Ray Tracing"):
//!
//! ```text
//! colour = ambient
//! for each light: if a shadow ray reaches it unblocked, add its diffuse
//!                 and specular terms (the same illumination module as the
//!                 rasterizer)
//! recursively add the reflected ray (k_r) and the refracted ray (k_t,
//! Snell's law, total internal reflection), to a depth limit
//! ```
//!
//! Consumes the scene (through a [`DrawList`] for mesh triangles and the
//! scene's analytic spheres and planes), a camera and settings; produces a
//! frame buffer with colour and the same view depth the rasterizer writes.
//! `max_depth = 1` is ray casting: primary rays and shadow rays only.

use std::fmt;
use std::str::FromStr;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use glam::{Vec2, Vec3};
use rayon::prelude::*;

use super::accel::brute::BruteForce;
use super::accel::bvh::Bvh;
use super::accel::common::TraversalCounters;
use super::accel::grid::Grid;
use super::accel::hgrid::HGrid;
use super::accel::instance::{InstanceAccel, Levels};
use super::accel::kdtree::KdTree;
use super::accel::octree::Octree;
use super::accel::{closer, Accel, Primitives};
use super::camera::CameraRays;
use super::differentials::{footprint, triangle_uv, RayDiff};
use super::intersect::{ray_plane, ray_sphere, ray_triangle_watertight, PreparedRay};
use super::{Hit, Ray};
use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::geometry::Aabb;
use crate::raster::visibility::fragment_alpha;
use crate::raster::FrameBuffer;
use crate::scene::{AlphaMode, DrawList, Material, Plane, Scene, Sphere, UvFootprint};
use crate::shade::{illuminate, ShadingMode, SurfacePoint};

/// Which acceleration structure finds the closest hit.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum AccelKind {
    /// Test every primitive (the oracle).
    None,
    /// A uniform grid, 3D-DDA traversal.
    Grid,
    /// A hierarchical grid (nested grids in crowded cells).
    Hgrid,
    /// An octree.
    Octree,
    /// A kd-tree built with the surface-area heuristic.
    Kdtree,
    /// A bounding volume hierarchy built with a binned SAH.
    #[default]
    Bvh,
}

impl AccelKind {
    /// Every kind, in the CLI's order.
    pub const ALL: [AccelKind; 6] = [
        AccelKind::None,
        AccelKind::Grid,
        AccelKind::Hgrid,
        AccelKind::Octree,
        AccelKind::Kdtree,
        AccelKind::Bvh,
    ];

    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            AccelKind::None => "none",
            AccelKind::Grid => "grid",
            AccelKind::Hgrid => "hgrid",
            AccelKind::Octree => "octree",
            AccelKind::Kdtree => "kdtree",
            AccelKind::Bvh => "bvh",
        }
    }
}

impl fmt::Display for AccelKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for AccelKind {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        AccelKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| format!("unknown acceleration structure '{s}' (expected none, grid, hgrid, octree, kdtree or bvh)"))
    }
}

/// How to ray trace.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TraceSettings {
    /// Shading mode, as the rasterizer's.
    pub shading: ShadingMode,
    /// Recursion limit: 1 is ray casting; reflection and refraction rays
    /// need at least 2. At least 1.
    pub max_depth: u32,
    /// Samples per pixel (stratified, deterministic). At least 1; with 1,
    /// the ray goes through the pixel centre.
    pub samples: u32,
    /// Lens radius of a thin-lens camera (0: a pinhole). Not negative.
    pub aperture: f32,
    /// Distance of the sharp plane along the view axis; defaults to the
    /// distance to the camera's target plane when `None`.
    pub focus_distance: Option<f32>,
    /// The acceleration structure.
    pub accel: AccelKind,
    /// Cast shadow rays (the notes' `S_i`); without them every light is
    /// seen from everywhere, as in the rasterizer without shadow maps.
    pub shadows: bool,
    /// The scissor rectangle: rays are cast only for pixels inside it (the
    /// rest keep the background); the whole image when `None`. A rectangle
    /// reaching outside the image is cut to it (`Scissor::validate` checks).
    pub scissor: Option<crate::raster::Scissor>,
}

impl Default for TraceSettings {
    fn default() -> Self {
        TraceSettings {
            shading: ShadingMode::Phong,
            max_depth: 5,
            samples: 1,
            aperture: 0.0,
            focus_distance: None,
            accel: AccelKind::Bvh,
            shadows: true,
            scissor: None,
        }
    }
}

impl TraceSettings {
    /// Rejects impossible settings with a message naming the setting.
    pub fn validate(&self) -> Result<()> {
        if self.max_depth == 0 {
            return Err(Error::invalid(
                "--max-depth must be at least 1 (1 is ray casting)",
            ));
        }
        if self.samples == 0 {
            return Err(Error::invalid("--samples must be at least 1"));
        }
        if !(self.aperture >= 0.0 && self.aperture.is_finite()) {
            return Err(Error::invalid(format!(
                "--aperture {} must be zero or positive",
                self.aperture
            )));
        }
        if let Some(f) = self.focus_distance {
            if !(f > 0.0 && f.is_finite()) {
                return Err(Error::invalid(format!(
                    "--focus-distance {f} must be positive"
                )));
            }
        }
        Ok(())
    }
}

/// The bounded primitives the acceleration structure holds: the draw
/// list's mesh triangles, then the scene's spheres.
pub struct ScenePrimitives<'a> {
    positions: &'a [Vec3],
    triangles: &'a [[u32; 3]],
    spheres: &'a [Sphere],
}

impl ScenePrimitives<'_> {
    fn triangle(&self, i: usize) -> [Vec3; 3] {
        self.triangles[i].map(|v| self.positions[v as usize])
    }
}

impl Primitives for ScenePrimitives<'_> {
    fn len(&self) -> usize {
        self.triangles.len() + self.spheres.len()
    }

    fn bounds(&self, i: usize) -> Aabb {
        if i < self.triangles.len() {
            Aabb::from_points(self.triangle(i).iter())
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
            let [a, b, c] = self.triangle(i);
            ray_triangle_watertight(ray, a, b, c, t_min, t_max)
        } else {
            let s = &self.spheres[i - self.triangles.len()];
            ray_sphere(ray, s.center, s.radius, t_min, t_max).map(|t| (t, 0.0, 0.0))
        }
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
                let [a, b, c] = self.triangle(i as usize);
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

/// Build statistics of the acceleration structure.
#[derive(Clone, Debug, Default)]
pub struct AccelReport {
    /// Which structure.
    pub kind: AccelKind,
    /// Build time.
    pub build: Duration,
    /// Bytes of the structure.
    pub memory: usize,
    /// Nodes or cells.
    pub nodes: usize,
    /// Mean nodes (or cells) visited and primitives tested per primary
    /// ray, when measured (`TraceScene::measure_queries`).
    pub per_ray: Option<(f64, f64)>,
    /// The two-level structure's facts, when there are two levels (then
    /// `kind` is the per-mesh structures' kind, `nodes` and `memory` are
    /// both levels', and `per_ray` counts top-level nodes and instances).
    pub instances: Option<super::accel::instance::InstanceStats>,
}

/// What the tracer counted.
#[derive(Clone, Debug, Default)]
pub struct TraceStats {
    /// The acceleration structure.
    pub accel: AccelReport,
    /// Rays of each kind.
    pub primary_rays: u64,
    /// Shadow rays cast.
    pub shadow_rays: u64,
    /// Reflection and refraction rays cast.
    pub secondary_rays: u64,
    /// Points and lines composited over the traced image (no ray hits
    /// them: `raster::primitives` draws them against the traced depth).
    pub primitives: crate::raster::primitives::PrimitiveStats,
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

/// A scene made ready for ray tracing: primitives and their structure.
pub struct TraceScene<'a> {
    draw: &'a DrawList,
    prims: ScenePrimitives<'a>,
    planes: &'a [Plane],
    accel: Structure,
    report: AccelReport,
    /// Per-mesh structures under an instance BVH, used instead of `accel`
    /// when present (`trace::accel::instance`).
    two_level: Option<InstanceAccel>,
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
        use crate::raster::visibility::{classify, Class};
        match (classify(m), m.alpha_mode) {
            (Class::Hidden, _) => Cutout::Hidden,
            (Class::Transparent, AlphaMode::Mask(_)) => Cutout::Masked,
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
        scene.validate()?;
        let prims = ScenePrimitives {
            positions: &draw.positions,
            triangles: &draw.triangles[..draw.mesh_triangles],
            spheres: &scene.spheres,
        };
        let start = Instant::now();
        let (accel, memory, nodes) = build_accel(kind, &prims)?;
        let report = AccelReport {
            kind,
            build: start.elapsed(),
            memory,
            nodes,
            per_ray: None,
            instances: None,
        };
        Ok(TraceScene {
            draw,
            prims,
            planes: &scene.planes,
            accel,
            report,
            two_level: None,
            cutouts: any_cutouts(scene, draw),
        })
    }

    /// As [`TraceScene::new`], with one or two levels as `levels` says
    /// (two: one structure of `kind` per unique mesh under an instance BVH).
    pub fn with_levels(
        scene: &'a Scene,
        draw: &'a DrawList,
        kind: AccelKind,
        levels: Levels,
    ) -> Result<TraceScene<'a>> {
        if levels.two_level_for(scene) {
            Self::from_instances(scene, draw, InstanceAccel::build(scene, kind)?)
        } else {
            Self::new(scene, draw, kind)
        }
    }

    /// A scene traced through an already built (or refitted) two-level
    /// structure of the same scene; `draw` must be the scene's full draw
    /// list ([`DrawList::from_scene`]), whose triangles the hits name.
    pub fn from_instances(
        scene: &'a Scene,
        draw: &'a DrawList,
        instances: InstanceAccel,
    ) -> Result<TraceScene<'a>> {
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
        };
        Ok(TraceScene {
            draw,
            prims: ScenePrimitives {
                positions: &draw.positions,
                triangles: &draw.triangles[..draw.mesh_triangles],
                spheres: &scene.spheres,
            },
            planes: &scene.planes,
            accel: Structure::Brute(BruteForce),
            report,
            two_level: Some(instances),
            cutouts: any_cutouts(scene, draw),
        })
    }

    /// Gives back the two-level structure (to refit it after nodes moved).
    pub fn into_instances(self) -> Option<InstanceAccel> {
        self.two_level
    }

    /// The build report.
    pub fn report(&self) -> &AccelReport {
        &self.report
    }

    /// Mean nodes (or cells) visited and primitives tested per ray over
    /// `rays` (closest-hit queries in `(0, t_max]`), recorded in the report.
    pub fn measure_queries(&mut self, rays: &[Ray], t_max: f32) -> (f64, f64) {
        let mut count = (0u64, 0u64);
        if let Some(two) = &self.two_level {
            let mut c = super::accel::bvh::TraversalCounters::default();
            for r in rays {
                two.intersect_counted(r, 0.0, t_max, &mut c);
            }
            count = (c.nodes_visited, c.primitives_tested);
        } else {
            for r in rays {
                self.accel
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
        let best = match &self.two_level {
            Some(two) => two.intersect(ray, t_min, t_max),
            None => self.accel.accel().intersect(&self.prims, ray, t_min, t_max),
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
    fn material_of(&self, i: usize) -> &Material {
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
    /// tile): traced together through the BVH, bit-identical to
    /// [`TraceScene::intersect`] ray by ray; other structures go ray by ray.
    pub fn intersect_many(&self, rays: &[Ray], t_min: f32, t_max: f32, out: &mut [Option<Hit>]) {
        match &self.accel {
            Structure::Bvh(b) if self.two_level.is_none() => {
                super::packet::intersect_packet(b, &self.prims, rays, t_min, t_max, out);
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
            || match &self.two_level {
                Some(two) => two.occluded(ray, t_min, t_max),
                None => self.accel.accel().occluded(&self.prims, ray, t_min, t_max),
            }
    }

    /// The unit shading normal at a hit, turned to the side the ray comes
    /// from (what `Normals` shading shows).
    pub(crate) fn shading_normal(&self, ray: &Ray, hit: &Hit) -> Vec3 {
        self.surface(ray, hit).ns
    }

    /// The surface at a hit: position, shading and geometric normals (both
    /// facing the ray's side), material, and the triangle's source vertices
    /// with their weights when it is a mesh triangle.
    fn surface(&self, ray: &Ray, hit: &Hit) -> Surface<'_> {
        let p = ray.at(hit.t);
        let ntri = self.prims.triangles.len();
        let nsph = self.prims.spheres.len();
        let i = hit.primitive as usize;
        let (ns, ng, corners) = if i < ntri {
            let tri = self.prims.triangles[i];
            let [a, b, c] = tri.map(|v| self.draw.positions[v as usize]);
            let ng = (b - a).cross(c - a).normalize_or(Vec3::Z);
            let w = Vec3::new(1.0 - hit.u - hit.v, hit.u, hit.v);
            let n = tri.map(|v| self.draw.normals[v as usize]);
            let ns = (n[0] * w.x + n[1] * w.y + n[2] * w.z).normalize_or(ng);
            (ns, ng, Some((tri, w)))
        } else if i < ntri + nsph {
            let s = &self.prims.spheres[i - ntri];
            let n = ((p - s.center) / s.radius).normalize_or(Vec3::Z);
            (n, n, None)
        } else {
            let pl = &self.planes[i - ntri - nsph];
            let n = pl.normal.normalize_or(Vec3::Y);
            (n, n, None)
        };
        let material = self.material_of(i);
        // Two-sided: turn both normals to the side the ray comes from, and
        // remember whether the ray enters (for refraction).
        let entering = ng.dot(ray.direction) < 0.0;
        let s = if entering { 1.0 } else { -1.0 };
        Surface {
            p,
            ns: ns * s,
            ng: ng * s,
            material,
            entering,
            corners,
            primitive: i,
        }
    }

    /// The texture coordinates of primitive `i` at point `p` (on or near
    /// it): a triangle's interpolated uvs (barycentric `weights` when `p`
    /// is the hit itself), a sphere's longitude and latitude, a plane's
    /// tangent-frame coordinates.
    fn uv_at(&self, i: usize, p: Vec3, weights: Option<Vec3>) -> Vec2 {
        let ntri = self.prims.triangles.len();
        let nsph = self.prims.spheres.len();
        if i < ntri {
            let tri = self.prims.triangles[i];
            let uvs = tri.map(|v| self.draw.uvs[v as usize]);
            match weights {
                Some(w) => uvs[0] * w.x + uvs[1] * w.y + uvs[2] * w.z,
                None => triangle_uv(tri.map(|v| self.draw.positions[v as usize]), uvs, p),
            }
        } else if i < ntri + nsph {
            self.prims.spheres[i - ntri].uv_at(p)
        } else {
            self.planes[i - ntri - nsph].uv_at(p)
        }
    }

    /// The uv footprint of a surface point seen through ray differentials
    /// `diff` met at `at` (see `trace::differentials`); zero derivatives
    /// (the finest level) without them.
    fn footprint(&self, s: &Surface<'_>, at: Option<(Vec3, Vec3)>) -> UvFootprint {
        let uv = self.uv_at(s.primitive, s.p, s.corners.map(|c| c.1));
        let Some((px, py)) = at else {
            return UvFootprint {
                uv,
                ..UvFootprint::default()
            };
        };
        let sphere = (self.prims.triangles.len()
            ..self.prims.triangles.len() + self.prims.spheres.len())
            .contains(&s.primitive);
        footprint(
            uv,
            self.uv_at(s.primitive, px, None),
            self.uv_at(s.primitive, py, None),
            sphere,
        )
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

struct Surface<'a> {
    p: Vec3,
    ns: Vec3,
    ng: Vec3,
    material: &'a Material,
    entering: bool,
    corners: Option<([u32; 3], Vec3)>,
    /// The primitive hit (for its texture coordinates).
    primitive: usize,
}

/// An offset that lifts a secondary ray's origin off the surface it
/// leaves: relative to the magnitude of the coordinates, so it is no larger
/// than needed at the origin and still enough far from it (no acne, no
/// visible peter-panning).
#[inline]
fn offset(p: Vec3, n: Vec3) -> Vec3 {
    let scale = 1e-4 * (1.0 + p.abs().max_element());
    p + n * scale
}

/// The tracer: one scene, one camera, settings.
pub struct Tracer<'a> {
    scene: &'a TraceScene<'a>,
    camera: &'a Camera,
    settings: TraceSettings,
    /// Whether any material has a texture map: only then are ray
    /// differentials made and carried.
    textured: bool,
    shadow_rays: AtomicUsize,
    secondary_rays: AtomicUsize,
    /// When set, the first sample's ray and hit of every pixel are recorded
    /// here (`output::aov`, the auxiliary outputs).
    pub(crate) capture: Option<crate::output::aov::HitCapture>,
    /// The line algorithm for compositing points and lines.
    line_algorithm: crate::raster::LineAlgorithm,
    /// When set, the pixels points and lines win are recorded here
    /// (`raster::primitives`' id numbering, `u32::MAX` elsewhere).
    pub(crate) primitive_capture: Option<std::sync::Mutex<Vec<u32>>>,
}

impl<'a> Tracer<'a> {
    /// A tracer; errors for impossible settings.
    pub fn new(
        scene: &'a TraceScene<'a>,
        camera: &'a Camera,
        settings: TraceSettings,
    ) -> Result<Tracer<'a>> {
        settings.validate()?;
        if settings.aperture > 0.0 && !camera.projection.is_perspective() {
            return Err(Error::invalid(
                "--aperture needs a perspective camera (a thin lens has a centre of projection)",
            ));
        }
        Ok(Tracer {
            scene,
            camera,
            settings,
            textured: scene.draw.materials.iter().any(Material::has_textures),
            shadow_rays: AtomicUsize::new(0),
            secondary_rays: AtomicUsize::new(0),
            capture: None,
            line_algorithm: crate::raster::LineAlgorithm::default(),
            primitive_capture: None,
        })
    }

    /// Sets the line algorithm that scan-converts the scene's lines (they
    /// are composited over the traced image); midpoint unless set.
    pub fn with_line_algorithm(mut self, algorithm: crate::raster::LineAlgorithm) -> Self {
        self.line_algorithm = algorithm;
        self
    }

    /// The colour seen along `ray` in `(t_min, t_max]` at recursion `depth`
    /// (1 for primary rays), and the hit's parameter.
    fn radiance(
        &self,
        ray: &Ray,
        t_min: f32,
        t_max: f32,
        depth: u32,
        diff: Option<&RayDiff>,
    ) -> (Vec3, Option<f32>) {
        let hit = self.scene.intersect(ray, t_min, t_max);
        self.shade_hit(ray, hit, depth, diff)
    }

    /// The colour of a ray whose closest hit is known; `diff` are its ray
    /// differentials when textures need them.
    fn shade_hit(
        &self,
        ray: &Ray,
        hit: Option<Hit>,
        depth: u32,
        diff: Option<&RayDiff>,
    ) -> (Vec3, Option<f32>) {
        let draw = self.scene.draw;
        let Some(hit) = hit else {
            return (draw.background, None);
        };
        let s = self.scene.surface(ray, &hit);
        let to_eye = (-ray.direction).normalize_or(Vec3::Z);
        // Texture lookups: Phong and unlit read the textured coefficients;
        // Gouraud and flat are modulated by the texel afterwards, as in the
        // rasterizer.
        let meets = diff.and_then(|d| d.meet(ray, hit.t, s.ng));
        let uv = s
            .material
            .has_textures()
            .then(|| self.scene.footprint(&s, meets));
        let textured;
        let m = match &uv {
            Some(at)
                if matches!(
                    self.settings.shading,
                    ShadingMode::Phong | ShadingMode::Unlit
                ) =>
            {
                textured = s.material.textured(at);
                &textured
            }
            _ => s.material,
        };
        let shadow = |_: usize, l: Vec3, dist: f32| {
            if !self.settings.shadows {
                return 1.0;
            }
            self.shadow_rays.fetch_add(1, Ordering::Relaxed);
            let r = Ray::new(offset(s.p, s.ng), l);
            if self.scene.occluded(&r, 0.0, dist) {
                0.0
            } else {
                1.0
            }
        };
        let lit = |normal: Vec3| {
            let sp = SurfacePoint {
                position: s.p,
                normal,
                to_eye,
            };
            illuminate(m, draw.ambient, &draw.lights, &sp, shadow)
        };
        // Normal mapping: the equation lights the perturbed normal; shadow
        // rays, facing and secondary rays keep the geometric and
        // interpolated ones.
        let mapped = match (&uv, s.corners) {
            (Some(at), Some((tri, w)))
                if s.material.normal_map.is_some() && !draw.tangents.is_empty() =>
            {
                let t = tri.map(|v| draw.tangents[v as usize]);
                let t = t[0] * w.x + t[1] * w.y + t[2] * w.z;
                let side = if s.entering { 1.0 } else { -1.0 };
                s.material.mapped_normal(at, s.ns * side, t) * side
            }
            _ => s.ns,
        };
        let local = match self.settings.shading {
            ShadingMode::Phong => lit(mapped),
            ShadingMode::Flat => lit(s.ng),
            ShadingMode::Gouraud => match s.corners {
                // The equation at the three vertices (unshadowed, as the
                // rasterizer's vertex pass), interpolated by the hit's weights.
                Some((tri, w)) => {
                    let c = tri.map(|v| {
                        let vi = v as usize;
                        let sp = SurfacePoint {
                            position: draw.positions[vi],
                            normal: draw.normals[vi],
                            to_eye: (self.camera.view.eye - draw.positions[vi])
                                .normalize_or(Vec3::Z),
                        };
                        illuminate(m, draw.ambient, &draw.lights, &sp, |_, _, _| 1.0)
                    });
                    c[0] * w.x + c[1] * w.y + c[2] * w.z
                }
                None => lit(s.ns),
            },
            ShadingMode::Unlit => return (m.diffuse, Some(hit.t)),
            // The normal facing the viewer, as the rasterizer shows it.
            ShadingMode::Normals => {
                return (
                    (s.ns * 0.5 + 0.5).map(crate::color::srgb_to_linear),
                    Some(hit.t),
                );
            }
            ShadingMode::Depth => return (Vec3::ZERO, Some(hit.t)),
        };
        let local = match (&uv, self.settings.shading) {
            (Some(at), ShadingMode::Gouraud | ShadingMode::Flat) => {
                local * m.diffuse_texel(at).truncate()
            }
            _ => local,
        };
        if depth >= self.settings.max_depth {
            return (local, Some(hit.t));
        }
        let d = ray.direction.normalize_or(Vec3::Z);
        let n = s.ns;
        let mut colour = local;
        // The fragment's alpha as the rasterizer takes it: the material's
        // opacity, times the texel's alpha when blended (in every shading
        // mode); a mask that let the ray stop here is opaque.
        let kt = match s.material.alpha_mode {
            AlphaMode::Mask(_) => 0.0,
            AlphaMode::Opaque => 1.0 - fragment_alpha(s.material, 1.0),
            AlphaMode::Blend => {
                let texel = uv.as_ref().map_or(1.0, |at| s.material.diffuse_texel(at).w);
                1.0 - fragment_alpha(s.material, texel)
            }
        };
        let reflect = |dir: Vec3| {
            self.secondary_rays.fetch_add(1, Ordering::Relaxed);
            let r = Ray::new(offset(s.p, s.ng), dir);
            let rd = diff.zip(meets).map(|(d, at)| d.reflected(at, n));
            self.radiance(&r, 0.0, f32::INFINITY, depth + 1, rd.as_ref())
                .0
        };
        let mirror = d - 2.0 * d.dot(n) * n;
        if m.reflectivity != Vec3::ZERO {
            colour += m.reflectivity * reflect(mirror);
        }
        if kt > 0.0 {
            // Snell's law: η = n1 / n2, entering from outside (index 1).
            let eta = if s.entering { 1.0 / m.ior } else { m.ior };
            let cos_i = -d.dot(n);
            let k = 1.0 - eta * eta * (1.0 - cos_i * cos_i);
            let through = if k < 0.0 {
                // Total internal reflection: all of it is reflected.
                reflect(mirror)
            } else {
                self.secondary_rays.fetch_add(1, Ordering::Relaxed);
                let t = eta * d + (eta * cos_i - k.sqrt()) * n;
                let r = Ray::new(offset(s.p, -s.ng), t.normalize_or(d));
                let rd = diff.zip(meets).and_then(|(d, at)| d.refracted(at, n, eta));
                self.radiance(&r, 0.0, f32::INFINITY, depth + 1, rd.as_ref())
                    .0
            };
            // The notes' interpolated transparency, I = (1 − k_t) I_near + k_t I_far.
            colour = colour * (1.0 - kt) + through * kt;
        }
        (colour, Some(hit.t))
    }

    /// Renders into `fb`. `progress` gets (rows done, rows).
    pub fn render(
        &self,
        fb: &mut FrameBuffer,
        progress: Option<&(dyn Fn(usize, usize) + Sync)>,
    ) -> TraceStats {
        let (w, h) = (fb.width as usize, fb.height as usize);
        let mut rays_gen = CameraRays::new(self.camera, fb.width, fb.height);
        if self.settings.aperture > 0.0 {
            let focus = self
                .settings
                .focus_distance
                .unwrap_or_else(|| self.default_focus());
            rays_gen = rays_gen.with_lens(self.settings.aperture, focus);
        }
        let n = self.settings.samples;
        let grid = (n as f32).sqrt().ceil() as u32;
        let view_row = self.camera.view.view_from_world().row(2);
        let done = AtomicUsize::new(0);
        let primary = AtomicUsize::new(0); // Counted as cast, not derived.
        let scissor = self.settings.scissor;
        let inside = |x: usize, y: usize| match scissor {
            Some(s) => s.contains(x as u32, y as u32),
            None => true,
        };
        // Bands of TILE rows, cut into TILE×TILE tiles: each sample of a
        // tile's pixels is one packet of primary rays.
        const TILE: usize = 8;
        fb.color
            .par_chunks_mut(w * TILE)
            .zip(fb.depth.par_chunks_mut(w * TILE))
            .enumerate()
            .for_each(|(band, (colors, depths))| {
                let rows = colors.len() / w;
                let mut sum = vec![Vec3::ZERO; w * rows];
                let mut first_t: Vec<Option<(Ray, Hit)>> = vec![None; w * rows];
                let mut rays: Vec<Ray> = Vec::with_capacity(TILE * TILE);
                let mut slots: Vec<usize> = Vec::with_capacity(TILE * TILE);
                let mut diffs: Vec<RayDiff> = Vec::new();
                let mut hits = [None; TILE * TILE];
                for x0 in (0..w).step_by(TILE) {
                    if let Some(sc) = scissor {
                        // A tile wholly outside the scissor casts nothing.
                        let (sx0, sx1) = (sc.x as usize, sc.x as usize + sc.width as usize);
                        let (sy0, sy1) = (sc.y as usize, sc.y as usize + sc.height as usize);
                        let y0 = band * TILE;
                        if x0 >= sx1 || x0 + TILE <= sx0 || y0 >= sy1 || y0 + rows <= sy0 {
                            continue;
                        }
                    }
                    for s in 0..n {
                        rays.clear();
                        slots.clear();
                        diffs.clear();
                        for r in 0..rows {
                            for x in x0..(x0 + TILE).min(w) {
                                let y = band * TILE + r;
                                if !inside(x, y) {
                                    continue; // Scissored: no ray.
                                }
                                // Stratified: sample s in cell (s mod g, s div g)
                                // of a g×g grid, jittered by a hash of pixel and
                                // sample; a single sample is the pixel centre.
                                let (jx, jy) = if n == 1 {
                                    (0.5, 0.5)
                                } else {
                                    let (hx, hy) = hash2(x as u32, y as u32, s);
                                    (
                                        ((s % grid) as f32 + hx) / grid as f32,
                                        ((s / grid) as f32 + hy) / grid as f32,
                                    )
                                };
                                let lens = if self.settings.aperture > 0.0 {
                                    hash2(y as u32, x as u32, s ^ 0x9e37_79b9)
                                } else {
                                    (0.5, 0.5)
                                };
                                let (sx, sy) = (x as f32 + jx, y as f32 + jy);
                                rays.push(rays_gen.ray(sx, sy, lens));
                                if self.textured {
                                    // The neighbours one pixel right and down.
                                    diffs.push(RayDiff {
                                        dx: rays_gen.ray(sx + 1.0, sy, lens),
                                        dy: rays_gen.ray(sx, sy + 1.0, lens),
                                    });
                                }
                                slots.push(r * w + x);
                            }
                        }
                        let hits = &mut hits[..rays.len()];
                        primary.fetch_add(rays.len(), Ordering::Relaxed);
                        self.scene.intersect_many(&rays, 0.0, 1.0, hits);
                        for (k, ((ray, hit), &slot)) in
                            rays.iter().zip(hits.iter()).zip(&slots).enumerate()
                        {
                            let (colour, _) = self.shade_hit(ray, *hit, 1, diffs.get(k));
                            sum[slot] += colour;
                            if s == 0 {
                                first_t[slot] = hit.map(|h| (*ray, h));
                            }
                        }
                    }
                }
                for (k, (c, d)) in colors.iter_mut().zip(depths.iter_mut()).enumerate() {
                    if !inside(k % w, band * TILE + k / w) {
                        *c = self.scene.draw.background;
                        *d = f32::INFINITY;
                        continue;
                    }
                    *c = sum[k] / n as f32;
                    *d = first_t[k].map_or(f32::INFINITY, |(ray, h)| {
                        -view_row.dot(ray.at(h.t).extend(1.0))
                    });
                }
                if let Some(c) = &self.capture {
                    let mut all = c.lock().unwrap_or_else(|e| e.into_inner());
                    all[band * TILE * w..][..first_t.len()].copy_from_slice(&first_t);
                }
                if let Some(p) = progress {
                    p(
                        ((done.fetch_add(1, Ordering::Relaxed) + 1) * TILE).min(h),
                        h,
                    );
                }
            });
        // Points and lines have no area: no ray hits them. They are drawn
        // over the traced image against its depth, as the rasterizer does.
        let primitives = {
            let window = crate::raster::primitives::Window::full(fb.width, fb.height, scissor);
            let view = crate::raster::RasterView::from_camera(self.camera);
            let mut ids = self
                .primitive_capture
                .as_ref()
                .map(|m| m.lock().unwrap_or_else(|e| e.into_inner()));
            crate::raster::primitives::draw(
                &self.scene.draw.primitives,
                &view,
                self.line_algorithm,
                &window,
                fb,
                ids.as_mut().map(|g| g.as_mut_slice()),
            )
        };
        if self.settings.shading == ShadingMode::Depth {
            crate::raster::pipeline::depth_to_grey(fb);
        }
        TraceStats {
            primitives,
            accel: self.scene.report.clone(),
            primary_rays: primary.into_inner() as u64,
            shadow_rays: self.shadow_rays.load(Ordering::Relaxed) as u64,
            secondary_rays: self.secondary_rays.load(Ordering::Relaxed) as u64,
        }
    }

    /// The focus distance when none is given: where the view axis meets the
    /// scene's nearest surface, else the middle of the near–far range.
    fn default_focus(&self) -> f32 {
        let rays = CameraRays::new(self.camera, 2, 2);
        let ray = rays.ray(1.0, 1.0, (0.5, 0.5));
        let view_row = self.camera.view.view_from_world().row(2);
        match self.scene.intersect(&ray, 0.0, 1.0) {
            Some(hit) => -view_row.dot(ray.at(hit.t).extend(1.0)),
            None => 0.5 * (self.camera.projection.near() + self.camera.projection.far()),
        }
    }
}

/// Two numbers in [0, 1) from a pixel and a sample index (a PCG-style
/// integer hash): deterministic jitter, the same whatever the thread count.
fn hash2(x: u32, y: u32, s: u32) -> (f32, f32) {
    let mut h =
        x.wrapping_mul(0x8da6_b343) ^ y.wrapping_mul(0xd816_3841) ^ s.wrapping_mul(0xcb1a_b31f);
    let mut next = || {
        h = h.wrapping_mul(747_796_405).wrapping_add(2_891_336_453);
        let w = ((h >> ((h >> 28) + 4)) ^ h).wrapping_mul(277_803_737);
        ((w >> 22) ^ w) >> 8
    };
    let a = next() as f32 / (1u32 << 24) as f32;
    let b = next() as f32 / (1u32 << 24) as f32;
    (a, b)
}
