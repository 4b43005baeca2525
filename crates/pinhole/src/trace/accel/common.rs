//! Pieces shared by the spatial-subdivision structures of the notes'
//! "Acceleration Techniques" (uniform grid, hierarchical grid, octree,
//! kd-tree): the NaN-safe ray–box slab test, the closest-hit bookkeeping with
//! the tie rule, build statistics and optional traversal counters.
//!
//! Produced here, consumed by `grid`, `hgrid`, `octree` and `kdtree`; the
//! statistics and counters are read by tests, benchmarks and the CLI.
//!
//! # Exactness
//! Every structure must return the same hit as brute force, bit for bit.
//! Three rules make that hold in floating point:
//! - primitive boxes are widened by a small spatial epsilon
//!   ([`spatial_epsilon`]) before they are inserted into cells, and the
//!   structure's own bounds are widened by the same amount, so a ray whose
//!   rounded cell walk passes a hair beside a primitive's box still visits a
//!   cell that lists the primitive (this holds for rays that start within a
//!   few scene sizes; a ray from much farther rounds more coarsely);
//! - the closest hit is kept over *every* primitive tested (not only those
//!   whose hit lies in the current cell), and traversal stops only when the
//!   next cell starts beyond that hit by a ray-dependent margin
//!   (`Query::finished_before`), so a primitive that is hit at the same `t`
//!   in a later cell, with a lower index, is still found;
//! - the tie rule (equal `t` → lower index) is applied at every test.

use std::time::Duration;

use glam::Vec3;

use crate::geometry::Aabb;
use crate::trace::accel::Primitives;
use crate::trace::{Hit, Ray};
use crate::{Error, Result};

/// What a build produced and what it cost. Every structure fills the fields
/// that apply to it; grids count cells as nodes and leaves.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AccelStats {
    /// Wall-clock time of the build.
    pub build_time: Duration,
    /// Heap bytes held by the structure (node/cell arrays and index lists).
    pub memory_bytes: usize,
    /// Nodes (tree structures) or cells (grids, over all levels).
    pub nodes: usize,
    /// Leaves (trees) or cells that hold primitives directly (grids).
    pub leaves: usize,
    /// Leaves or cells that hold no primitive.
    pub empty_leaves: usize,
    /// Primitive references stored: a primitive in k cells counts k times.
    pub references: usize,
    /// Deepest level reached (root or top-level grid = 0).
    pub max_depth: u32,
    /// Primitives left out because their bounds were empty or not finite
    /// (such a primitive cannot be hit by a sound intersection test).
    pub skipped: usize,
}

/// Per-query work counters, filled by the `*_counted` queries of each
/// structure. The normal queries do not count (they are compiled with a
/// no-op counter), so counting costs nothing when it is not asked for.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TraversalCounters {
    /// Cells (grids) or nodes (trees) visited.
    pub nodes_visited: u64,
    /// Primitive intersection tests run (a primitive listed in several
    /// visited cells may be tested more than once: there is no mailbox).
    pub primitives_tested: u64,
}

/// A sink for traversal events; `()` ignores them.
pub(crate) trait Counter {
    /// One cell or node visited.
    fn node(&mut self);
    /// One primitive test run.
    fn prim(&mut self);
}

impl Counter for () {
    #[inline(always)]
    fn node(&mut self) {}
    #[inline(always)]
    fn prim(&mut self) {}
}

impl Counter for TraversalCounters {
    #[inline(always)]
    fn node(&mut self) {
        self.nodes_visited += 1;
    }
    #[inline(always)]
    fn prim(&mut self) {
        self.primitives_tested += 1;
    }
}

/// A ray prepared for slab tests: origin, reciprocal direction, and which
/// axes it is parallel to (where the reciprocal is infinite and the slab
/// products could be `0 · ∞ = NaN`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlabRay {
    /// The ray origin.
    pub origin: Vec3,
    /// `1 / direction` per axis (infinite on parallel axes, never used there).
    pub inv_dir: Vec3,
    /// True on the axes the ray does not move along (direction zero, or so
    /// small that its reciprocal overflows).
    pub parallel: [bool; 3],
}

impl SlabRay {
    /// Prepares `ray` for slab tests.
    pub fn new(ray: &Ray) -> SlabRay {
        let inv_dir = ray.direction.recip();
        SlabRay {
            origin: ray.origin,
            inv_dir,
            parallel: [
                !inv_dir.x.is_finite(),
                !inv_dir.y.is_finite(),
                !inv_dir.z.is_finite(),
            ],
        }
    }

    /// The closed parameter interval `[t0, t1]` in which the ray is inside
    /// `bounds`, clipped to `[t_min, t_max]`, or `None` when it is empty.
    ///
    /// NaN-safe: on an axis the ray is parallel to, the slab either contains
    /// the origin (the whole line is inside it, even when the origin lies
    /// exactly on a face) or does not (no interval); no `0 · ∞` is formed.
    /// Touching a face, edge or corner counts as inside (closed box), which
    /// is what conservative traversal needs.
    #[inline]
    pub fn clip(&self, bounds: &Aabb, t_min: f32, t_max: f32) -> Option<(f32, f32)> {
        let (mut t0, mut t1) = (t_min, t_max);
        for a in 0..3 {
            let o = self.origin[a];
            if self.parallel[a] {
                if o < bounds.min[a] || o > bounds.max[a] {
                    return None;
                }
                continue;
            }
            let ta = (bounds.min[a] - o) * self.inv_dir[a];
            let tb = (bounds.max[a] - o) * self.inv_dir[a];
            let (near, far) = if ta <= tb { (ta, tb) } else { (tb, ta) };
            // Written so that a NaN (only possible from NaN bounds, which no
            // structure stores) keeps the interval rather than poisoning it.
            if near > t0 {
                t0 = near;
            }
            if far < t1 {
                t1 = far;
            }
        }
        (t0 <= t1).then_some((t0, t1))
    }
}

/// The next representable `f32` above `x` (for finite `x`); used to admit a
/// hit at exactly the current best `t` when the tie rule would prefer it.
/// (`f32::next_up` is newer than the crate's minimum Rust version.)
#[inline]
pub(crate) fn next_up(x: f32) -> f32 {
    if x.is_nan() || x == f32::INFINITY {
        x
    } else if x == 0.0 {
        f32::from_bits(1)
    } else if x > 0.0 {
        f32::from_bits(x.to_bits() + 1)
    } else {
        f32::from_bits(x.to_bits() - 1)
    }
}

/// The largest coordinate magnitude of a box (0 for an empty box): the scale
/// at which rounding happens for primitives inside it.
pub(crate) fn max_abs(b: &Aabb) -> f32 {
    if b.is_empty() {
        return 0.0;
    }
    b.min.abs().max(b.max.abs()).max_element()
}

/// The spatial epsilon by which primitive boxes and structure bounds are
/// widened: 2e-6 of the scene's coordinate magnitude (16 to 32 ulps there,
/// above the rounding of a DDA step or a ray–triangle test for rays that
/// start within a few scene sizes), at least 1e-6 of its extent, and at
/// least 1e-20 so a point-like scene still has cells of finite inverse size.
///
/// Larger is safer but coarser: in a teapot in a stadium of radius 100 the
/// epsilon is 2e-4, already a fifth of a 1e-3 teapot triangle.
pub fn spatial_epsilon(scene: &Aabb) -> f32 {
    if scene.is_empty() {
        return 1e-20;
    }
    let extent = (scene.max - scene.min).max_element();
    (2e-6 * max_abs(scene)).max(1e-6 * extent).max(1e-20)
}

/// `b` widened by `eps` on every side.
#[inline]
pub(crate) fn widen(b: &Aabb, eps: f32) -> Aabb {
    Aabb {
        min: b.min - Vec3::splat(eps),
        max: b.max + Vec3::splat(eps),
    }
}

/// The intersection of two boxes (possibly empty).
#[inline]
pub(crate) fn intersection(a: &Aabb, b: &Aabb) -> Aabb {
    Aabb {
        min: a.min.max(b.min),
        max: a.max.min(b.max),
    }
}

/// The surface area of a box (0 for an empty one).
#[inline]
pub(crate) fn surface_area(b: &Aabb) -> f32 {
    if b.is_empty() {
        return 0.0;
    }
    let e = b.max - b.min;
    2.0 * (e.x * e.y + e.y * e.z + e.z * e.x)
}

/// The primitives a structure is built over, with their widened boxes.
pub(crate) struct Prepared {
    /// (primitive index, widened bounds) of every usable primitive.
    pub items: Vec<(u32, Aabb)>,
    /// The widening applied, see [`spatial_epsilon`].
    pub eps: f32,
    /// Primitives left out (empty or non-finite bounds).
    pub skipped: usize,
}

impl Prepared {
    /// The box around every usable primitive's widened bounds: the root of
    /// each structure.
    pub fn bounds(&self) -> Aabb {
        self.items
            .iter()
            .fold(Aabb::EMPTY, |acc, (_, b)| acc.union(b))
    }
}

/// Reads every primitive's bounds, leaves out the unusable ones and widens
/// the rest. Fails only when the primitive count does not fit the `u32`
/// index of [`Hit::primitive`].
pub(crate) fn prepare(prims: &dyn Primitives) -> Result<Prepared> {
    let n = prims.len();
    if n > u32::MAX as usize {
        return Err(Error::Limits(format!(
            "{n} primitives: an acceleration structure indexes at most {} (u32)",
            u32::MAX
        )));
    }
    let mut items = Vec::with_capacity(n);
    let mut scene = Aabb::EMPTY;
    let mut skipped = 0;
    for i in 0..n {
        let b = prims.bounds(i);
        if b.is_empty() || !b.min.is_finite() || !b.max.is_finite() {
            skipped += 1;
            continue;
        }
        scene = scene.union(&b);
        items.push((i as u32, b));
    }
    let eps = spatial_epsilon(&scene);
    for (_, b) in &mut items {
        *b = widen(b, eps);
    }
    Ok(Prepared {
        items,
        eps,
        skipped,
    })
}

/// One closest-hit or any-hit query in flight: the ray, the interval, the
/// best hit so far and the stopping rule.
pub(crate) struct Query<'a> {
    /// The primitives being traversed.
    pub prims: &'a dyn Primitives,
    /// The ray as given.
    pub ray: &'a Ray,
    /// The ray prepared for slab tests.
    pub slab: SlabRay,
    /// Lower end of the open interval.
    pub t_min: f32,
    /// Upper end of the open interval, as given.
    pub t_max: f32,
    /// The closest hit so far.
    pub best: Option<Hit>,
    /// True for an any-hit (shadow) query: stop at the first hit.
    pub any: bool,
    /// Slack in `t` that covers the rounding of cell boundaries against
    /// primitive hits (see [`Query::finished_before`]).
    margin: f32,
}

impl<'a> Query<'a> {
    /// Starts a query, or `None` when the ray or interval can hit nothing:
    /// a non-finite origin, a NaN or infinite direction, a NaN bound, or an
    /// empty interval. `scale` is the structure's coordinate magnitude.
    pub fn new(
        prims: &'a dyn Primitives,
        ray: &'a Ray,
        t_min: f32,
        t_max: f32,
        any: bool,
        scale: f32,
    ) -> Option<Query<'a>> {
        if !ray.origin.is_finite()
            || !ray.direction.is_finite()
            || t_min.is_nan()
            || t_max.is_nan()
            || t_min >= t_max
        {
            return None;
        }
        // Rounding in both a cell boundary's t and a primitive's t is a few
        // ulps of the coordinates involved, divided by the ray's speed.
        let speed = ray.direction.abs().max_element();
        let margin = if speed > 0.0 {
            1e-5 * (ray.origin.abs().max_element() + scale) / speed
        } else {
            f32::INFINITY // a ray that does not move never finishes early
        };
        Some(Query {
            prims,
            ray,
            slab: SlabRay::new(ray),
            t_min,
            t_max,
            best: None,
            any,
            margin,
        })
    }

    /// The upper end of the interval still worth exploring: the best hit
    /// plus the margin, or the given `t_max`.
    #[inline]
    pub fn reach(&self) -> f32 {
        match self.best {
            Some(h) => (h.t + self.margin).min(self.t_max),
            None => self.t_max,
        }
    }

    /// True when the query has its answer once everything before `t_entry`
    /// has been tested: an any-hit query that hit, or a closest-hit query
    /// whose best hit lies before `t_entry` by more than the margin (a later
    /// primitive can then be hit neither earlier nor at a tie).
    #[inline]
    pub fn finished_before(&self, t_entry: f32) -> bool {
        match self.best {
            Some(h) => self.any || h.t + self.margin < t_entry,
            None => false,
        }
    }

    /// True when an any-hit query has its answer.
    #[inline]
    pub fn done(&self) -> bool {
        self.any && self.best.is_some()
    }

    /// Tests primitive `i` and keeps its hit when it is closer, or equally
    /// close with a lower index.
    #[inline]
    pub fn test<C: Counter>(&mut self, i: u32, counter: &mut C) {
        counter.prim();
        let hi = match self.best {
            Some(h) if i < h.primitive => next_up(h.t).min(self.t_max),
            Some(h) => h.t,
            None => self.t_max,
        };
        if let Some((t, u, v)) = self.prims.intersect(i as usize, self.ray, self.t_min, hi) {
            let better = match self.best {
                Some(h) => t < h.t || (t == h.t && i < h.primitive),
                None => true,
            };
            if better {
                self.best = Some(Hit {
                    t,
                    primitive: i,
                    u,
                    v,
                });
            }
        }
    }
}

/// Bytes held by a vector's allocation.
pub(crate) fn vec_bytes<T>(v: &Vec<T>) -> usize {
    v.capacity() * std::mem::size_of::<T>()
}

/// Reject a non-finite or non-positive tuning parameter.
pub(crate) fn check_positive(name: &str, value: f32) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(format!(
            "{name} must be a positive finite number, got {value}"
        )))
    }
}

/// The counted queries and the [`Accel`](super::Accel) implementation of a
/// spatial structure, written once over its generic
/// `query(prims, ray, t_min, t_max, any, counter)`: the normal queries pass
/// the no-op counter `()`, so counting costs nothing unless asked for.
macro_rules! spatial_queries {
    ($t:ty, $what:literal) => {
        impl $t {
            #[doc = concat!("[`Accel::intersect`](super::Accel::intersect), counting ", $what, " visited and primitives tested.")]
            pub fn intersect_counted(
                &self,
                prims: &dyn super::Primitives,
                ray: &crate::trace::Ray,
                t_min: f32,
                t_max: f32,
                counters: &mut super::common::TraversalCounters,
            ) -> Option<crate::trace::Hit> {
                self.query(prims, ray, t_min, t_max, false, counters)
            }

            #[doc = concat!("[`Accel::occluded`](super::Accel::occluded), counting ", $what, " visited and primitives tested.")]
            pub fn occluded_counted(
                &self,
                prims: &dyn super::Primitives,
                ray: &crate::trace::Ray,
                t_min: f32,
                t_max: f32,
                counters: &mut super::common::TraversalCounters,
            ) -> bool {
                self.query(prims, ray, t_min, t_max, true, counters).is_some()
            }
        }

        impl super::Accel for $t {
            fn intersect(
                &self,
                prims: &dyn super::Primitives,
                ray: &crate::trace::Ray,
                t_min: f32,
                t_max: f32,
            ) -> Option<crate::trace::Hit> {
                self.query(prims, ray, t_min, t_max, false, &mut ())
            }

            fn occluded(&self, prims: &dyn super::Primitives, ray: &crate::trace::Ray, t_min: f32, t_max: f32) -> bool {
                self.query(prims, ray, t_min, t_max, true, &mut ()).is_some()
            }
        }
    };
}
pub(crate) use spatial_queries;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slab_on_a_face_of_an_axis_parallel_ray_is_inside() {
        let b = Aabb {
            min: Vec3::ZERO,
            max: Vec3::ONE,
        };
        // Origin exactly on the x = 0 face, moving along y: 0 · ∞ would be NaN.
        let r = Ray::new(Vec3::new(0.0, -1.0, 0.5), Vec3::Y);
        assert_eq!(
            SlabRay::new(&r).clip(&b, 0.0, f32::INFINITY),
            Some((1.0, 2.0))
        );
        let miss = Ray::new(Vec3::new(-0.1, -1.0, 0.5), Vec3::Y);
        assert_eq!(SlabRay::new(&miss).clip(&b, 0.0, f32::INFINITY), None);
    }

    #[test]
    fn next_up_is_the_next_float() {
        assert!(next_up(1.0) > 1.0);
        assert_eq!(next_up(1.0).to_bits(), 1.0f32.to_bits() + 1);
        assert!(next_up(-1.0) > -1.0);
        assert!(next_up(0.0) > 0.0);
    }
}
