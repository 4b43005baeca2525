//! BVH traversal of the binary nodes for single rays: closest hit and any
//! hit (the counted queries, and the fallback when there is no wide
//! layout; the normal path is `bvh::kernel` on the 8-wide nodes).
//!
//! Consumes the node array of `bvh::node` and a [`Primitives`] set;
//! produces hits for the [`Accel`](crate::trace::accel::Accel) interface.
//! Knows nothing of how the tree was built.
//!
//! Both children of an interior node are tested against the ray at the
//! parent, the near one (by the split axis and the sign of the direction
//! along it) is entered first and the far one pushed with its entry
//! distance, so a popped node already beyond the closest hit is skipped
//! without touching it. Box tests are widened by
//! [`SLAB_SLACK`], so culling never
//! hides the hit brute force would return.

use glam::Vec3A;

use super::node::Node;
use crate::trace::accel::Primitives;
use crate::trace::intersect::{PreparedRay, SLAB_SLACK};
use crate::trace::Hit;

/// Traversal stack depth: the builder bounds the tree depth by
/// `build::SAH_DEPTH + 32` levels, and at most one entry is pushed per
/// level.
pub const STACK: usize = 128;

const _: () = assert!(STACK > super::build::SAH_DEPTH + 33);

/// Per-query statistics. The normal path uses `()`, whose methods are
/// empty and compile away.
pub trait Counter {
    /// A node was entered.
    fn node(&mut self);
    /// `n` primitives were tested.
    fn primitives(&mut self, n: usize);
}

impl Counter for () {
    #[inline(always)]
    fn node(&mut self) {}
    #[inline(always)]
    fn primitives(&mut self, _: usize) {}
}

/// Counts of the work queries did (the notes' pruning, made visible).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TraversalCounters {
    /// Rays traced.
    pub rays: u64,
    /// Nodes entered (leaves and interior nodes).
    pub nodes_visited: u64,
    /// Primitive intersection tests.
    pub primitives_tested: u64,
}

impl Counter for TraversalCounters {
    #[inline(always)]
    fn node(&mut self) {
        self.nodes_visited += 1;
    }
    #[inline(always)]
    fn primitives(&mut self, n: usize) {
        self.primitives_tested += n as u64;
    }
}

/// The slab interval of the ray in a box, widened by [`SLAB_SLACK`].
/// `ROBUST` handles axis-parallel rays (an infinite `inv` component, where
/// `0 · ∞ = NaN` means "in the slab plane": unconstrained); rays with a
/// finite inverse direction take the shorter path. Widening by `∓ s·|x|`
/// turns an infinite entry (+∞) or exit (−∞) into NaN, which
/// [`overlaps`] rejects: such a ray runs parallel outside the box.
#[inline(always)]
fn slab<const ROBUST: bool>(o: Vec3A, inv: Vec3A, n: &Node) -> (f32, f32) {
    let t1 = (Vec3A::from(n.min) - o) * inv;
    let t2 = (Vec3A::from(n.max) - o) * inv;
    let (lo, hi) = if ROBUST {
        let nan = t1.is_nan_mask() | t2.is_nan_mask();
        (
            Vec3A::select(nan, Vec3A::NEG_INFINITY, t1.min(t2)),
            Vec3A::select(nan, Vec3A::INFINITY, t1.max(t2)),
        )
    } else {
        (t1.min(t2), t1.max(t2))
    };
    let (lo, hi) = (lo.max_element(), hi.min_element());
    (lo - SLAB_SLACK * lo.abs(), hi + SLAB_SLACK * hi.abs())
}

/// True when the interval meets `(t_min, t_max]`: the ray may hit the box.
/// Written with comparisons that fail on NaN.
#[inline(always)]
fn overlaps((lo, hi): (f32, f32), t_min: f32, t_max: f32) -> bool {
    lo <= hi && lo <= t_max && hi >= t_min
}

/// The slots a leaf covers.
#[inline(always)]
fn leaf_ids<'a>(indices: &'a [u32], n: &Node) -> &'a [u32] {
    let first = n.first() as usize;
    &indices[first..first + n.count() as usize]
}

/// The closest hit with `t_min < t ≤ t_max` under the tie rule.
#[inline]
pub(super) fn closest<P: Primitives + ?Sized, C: Counter>(
    nodes: &[Node],
    indices: &[u32],
    prims: &P,
    ray: &PreparedRay,
    t_min: f32,
    t_max: f32,
    counter: &mut C,
) -> Option<Hit> {
    if ray.inv_dir.is_finite() {
        closest_impl::<P, C, false>(nodes, indices, prims, ray, t_min, t_max, counter)
    } else {
        closest_impl::<P, C, true>(nodes, indices, prims, ray, t_min, t_max, counter)
    }
}

#[inline(always)]
fn closest_impl<P: Primitives + ?Sized, C: Counter, const ROBUST: bool>(
    nodes: &[Node],
    indices: &[u32],
    prims: &P,
    ray: &PreparedRay,
    t_min: f32,
    t_max: f32,
    counter: &mut C,
) -> Option<Hit> {
    let root = nodes.first()?;
    let o = Vec3A::from(ray.ray.origin);
    let inv = Vec3A::from(ray.inv_dir);
    if !overlaps(slab::<ROBUST>(o, inv, root), t_min, t_max) {
        return None;
    }
    let neg = [
        ray.ray.direction.x < 0.0,
        ray.ray.direction.y < 0.0,
        ray.ray.direction.z < 0.0,
    ];
    let mut best: Option<Hit> = None;
    let mut t_best = t_max;
    let mut stack = [(0u32, 0.0f32); STACK];
    let mut sp = 0usize;
    let mut node = 0usize;
    loop {
        counter.node();
        let n = &nodes[node];
        if n.is_leaf() {
            let ids = leaf_ids(indices, n);
            counter.primitives(ids.len());
            prims.intersect_ids(ids, ray, t_min, t_best, &mut best);
            if let Some(b) = best {
                t_best = b.t;
            }
        } else {
            let (mut near, mut far) = (node + 1, n.second_child() as usize);
            if neg[n.axis()] {
                std::mem::swap(&mut near, &mut far);
            }
            let (a, b) = (&nodes[near], &nodes[far]);
            let sa = slab::<ROBUST>(o, inv, a);
            let sb = slab::<ROBUST>(o, inv, b);
            match (overlaps(sa, t_min, t_best), overlaps(sb, t_min, t_best)) {
                (true, true) => {
                    stack[sp] = (far as u32, sb.0);
                    sp += 1;
                    node = near;
                    continue;
                }
                (true, false) => {
                    node = near;
                    continue;
                }
                (false, true) => {
                    node = far;
                    continue;
                }
                (false, false) => {}
            }
        }
        // Pop the next node that may still hold a closer hit.
        loop {
            if sp == 0 {
                return best;
            }
            sp -= 1;
            let (nd, entry) = stack[sp];
            if entry <= t_best {
                node = nd as usize;
                break;
            }
        }
    }
}

/// True when anything is hit with `t_min < t ≤ t_max`: the same descent,
/// stopping at the first hit.
#[inline]
pub(super) fn occluded<P: Primitives + ?Sized, C: Counter>(
    nodes: &[Node],
    indices: &[u32],
    prims: &P,
    ray: &PreparedRay,
    t_min: f32,
    t_max: f32,
    counter: &mut C,
) -> bool {
    if ray.inv_dir.is_finite() {
        occluded_impl::<P, C, false>(nodes, indices, prims, ray, t_min, t_max, counter)
    } else {
        occluded_impl::<P, C, true>(nodes, indices, prims, ray, t_min, t_max, counter)
    }
}

#[inline(always)]
fn occluded_impl<P: Primitives + ?Sized, C: Counter, const ROBUST: bool>(
    nodes: &[Node],
    indices: &[u32],
    prims: &P,
    ray: &PreparedRay,
    t_min: f32,
    t_max: f32,
    counter: &mut C,
) -> bool {
    let Some(root) = nodes.first() else {
        return false;
    };
    let o = Vec3A::from(ray.ray.origin);
    let inv = Vec3A::from(ray.inv_dir);
    if !overlaps(slab::<ROBUST>(o, inv, root), t_min, t_max) {
        return false;
    }
    let neg = [
        ray.ray.direction.x < 0.0,
        ray.ray.direction.y < 0.0,
        ray.ray.direction.z < 0.0,
    ];
    let mut stack = [0u32; STACK];
    let mut sp = 0usize;
    let mut node = 0usize;
    loop {
        counter.node();
        let n = &nodes[node];
        if n.is_leaf() {
            let ids = leaf_ids(indices, n);
            counter.primitives(ids.len());
            if prims.occluded_ids(ids, ray, t_min, t_max) {
                return true;
            }
        } else {
            let (mut near, mut far) = (node + 1, n.second_child() as usize);
            if neg[n.axis()] {
                std::mem::swap(&mut near, &mut far);
            }
            let (a, b) = (&nodes[near], &nodes[far]);
            let ha = overlaps(slab::<ROBUST>(o, inv, a), t_min, t_max);
            let hb = overlaps(slab::<ROBUST>(o, inv, b), t_min, t_max);
            match (ha, hb) {
                (true, true) => {
                    stack[sp] = far as u32;
                    sp += 1;
                    node = near;
                    continue;
                }
                (true, false) => {
                    node = near;
                    continue;
                }
                (false, true) => {
                    node = far;
                    continue;
                }
                (false, false) => {}
            }
        }
        if sp == 0 {
            return false;
        }
        sp -= 1;
        node = stack[sp] as usize;
    }
}
