//! Acceleration structures: one interface, several implementations, each
//! tested against brute force (notes: "Acceleration Techniques").
//!
//! Consumes a [`Primitives`] set (world triangles, spheres); produces
//! closest hits and occlusion answers for the ray tracer.
//!
//! The `t` interval of every query is `t_min < t ≤ t_max`: closed at the
//! far end so that a structure can pass its current closest `t` as `t_max`
//! and still find an equally close primitive of lower index, which wins
//! (the tie rule; [`closer`]). Under that rule the closest hit is a pure
//! function of the primitive set and the ray, so every structure returns
//! exactly the same hit as [`brute::BruteForce`].

pub mod brute;
pub mod bvh;

use glam::Vec3;

use crate::geometry::Aabb;
use crate::trace::intersect::PreparedRay;
use crate::trace::{Hit, Ray};

/// True when `candidate` beats `best` under the tie rule: a smaller `t`,
/// or the same `t` and a lower primitive index.
#[inline(always)]
pub fn closer(candidate: &Hit, best: &Option<Hit>) -> bool {
    match best {
        None => true,
        Some(b) => candidate.t < b.t || (candidate.t == b.t && candidate.primitive < b.primitive),
    }
}

/// The primitives an acceleration structure is built over: it needs their
/// bounds to build and their intersection test to traverse.
pub trait Primitives: Sync {
    /// How many primitives there are.
    fn len(&self) -> usize;
    /// True when there are none.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The world bounds of primitive `i` (unbounded primitives such as
    /// infinite planes are not given to an acceleration structure).
    fn bounds(&self, i: usize) -> Aabb;
    /// The intersection of `ray` with primitive `i` with
    /// `t_min < t ≤ t_max`: its parameter and surface coordinates.
    fn intersect(&self, i: usize, ray: &Ray, t_min: f32, t_max: f32) -> Option<(f32, f32, f32)>;

    /// The vertices of primitive `i` when it is a triangle whose
    /// [`Primitives::intersect`] is the watertight test
    /// ([`WatertightRay::intersect`](crate::trace::intersect::WatertightRay::intersect))
    /// on exactly these vertices; `None` (the default) for anything else.
    /// The BVH copies such triangles into its leaves and tests them four
    /// at a time; the others it tests through `intersect`.
    #[inline]
    fn triangle(&self, i: usize) -> Option<[Vec3; 3]> {
        let _ = i;
        None
    }

    /// Tests primitives `ids` (a leaf or a cell) against a prepared ray and
    /// keeps in `best` the closest hit with `t_min < t ≤ t_max` under the
    /// tie rule ([`closer`]). Override it to use the per-ray set-up in
    /// [`PreparedRay`] (one virtual call per leaf instead of per primitive);
    /// the result must equal the default's.
    #[inline]
    fn intersect_ids(
        &self,
        ids: &[u32],
        ray: &PreparedRay,
        t_min: f32,
        t_max: f32,
        best: &mut Option<Hit>,
    ) {
        for &i in ids {
            let t_max = best.map_or(t_max, |b| b.t);
            if let Some((t, u, v)) = self.intersect(i as usize, &ray.ray, t_min, t_max) {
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

    /// True when any of primitives `ids` is hit with `t_min < t ≤ t_max`
    /// (the any-hit query of shadow rays). Must agree with
    /// [`Primitives::intersect`].
    #[inline]
    fn occluded_ids(&self, ids: &[u32], ray: &PreparedRay, t_min: f32, t_max: f32) -> bool {
        ids.iter()
            .any(|&i| self.intersect(i as usize, &ray.ray, t_min, t_max).is_some())
    }
}

/// An acceleration structure: the closest hit and the any-hit query.
pub trait Accel: Sync + Send {
    /// The closest hit with `t_min < t ≤ t_max`, or `None`. Ties in `t` go
    /// to the lower primitive index, so every structure returns the same
    /// hit.
    fn intersect(&self, prims: &dyn Primitives, ray: &Ray, t_min: f32, t_max: f32) -> Option<Hit>;
    /// True when anything is hit with `t_min < t ≤ t_max` (shadow rays).
    fn occluded(&self, prims: &dyn Primitives, ray: &Ray, t_min: f32, t_max: f32) -> bool {
        self.intersect(prims, ray, t_min, t_max).is_some()
    }
}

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

crate::named_words!(
    AccelKind,
    "acceleration structure",
    [
        ("none", AccelKind::None),
        ("grid", AccelKind::Grid),
        ("hgrid", AccelKind::Hgrid),
        ("octree", AccelKind::Octree),
        ("kdtree", AccelKind::Kdtree),
        ("bvh", AccelKind::Bvh),
    ]
);

pub mod common;
pub mod grid;
pub mod hgrid;
pub mod instance;
pub mod kdtree;
pub mod octree;
