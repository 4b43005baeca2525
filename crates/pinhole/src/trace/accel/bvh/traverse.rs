//! BVH traversal for single rays: closest hit and any hit.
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

use glam::{Vec3A, Vec4};

use super::node::{Node, Node4};
use crate::trace::accel::Primitives;
use crate::trace::intersect::{PreparedRay, SLAB_SLACK};
use crate::trace::Hit;

/// Entries of the 4-wide traversal stack: at most three are pushed per
/// wide level, and there are no more wide levels than binary ones.
const STACK4: usize = 3 * STACK;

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

/// The flag of a 4-wide child reference that names a leaf lane: the rest
/// is `4 · parent + lane`, the `Node4` and lane holding the leaf's range
/// (the parent was just visited, so it is in cache). Without the flag the
/// reference is a `Node4` index.
const LEAF_LANE: u32 = 1 << 31;

/// The reference to child `lane` of `w`, whose own reference is `me`.
#[inline(always)]
fn child_ref(w: &Node4, me: u32, lane: usize) -> u32 {
    if w.count[lane] == 0 {
        w.child[lane]
    } else {
        LEAF_LANE | me << 2 | lane as u32
    }
}

/// The primitive slots of the leaf lane `r` names.
#[inline(always)]
fn lane_ids<'a>(wide: &[Node4], indices: &'a [u32], r: u32) -> &'a [u32] {
    let w = &wide[((r & !LEAF_LANE) >> 2) as usize];
    let lane = (r & 3) as usize;
    &indices[w.child[lane] as usize..][..usize::from(w.count[lane])]
}

/// The ray as the 4-wide traversal uses it: origin and inverse direction
/// splatted per axis, the interval end, computed once per ray.
struct Ray4 {
    o: [Vec4; 3],
    inv: [Vec4; 3],
    t_min: Vec4,
}

impl Ray4 {
    #[inline(always)]
    fn new(ray: &PreparedRay, t_min: f32) -> Ray4 {
        let (o, inv) = (ray.ray.origin, ray.inv_dir);
        Ray4 {
            o: [Vec4::splat(o.x), Vec4::splat(o.y), Vec4::splat(o.z)],
            inv: [Vec4::splat(inv.x), Vec4::splat(inv.y), Vec4::splat(inv.z)],
            t_min: Vec4::splat(t_min),
        }
    }

    /// The slab test of all four children of `w` at once, the same test
    /// as [`slab`] and [`overlaps`] per lane: the lanes the ray may hit in
    /// `(t_min, t_max]` as a bit mask, and their widened entry distances.
    #[inline(always)]
    fn test<const ROBUST: bool>(&self, w: &Node4, t_max: f32) -> (u32, [f32; 4]) {
        let mut lo = Vec4::NEG_INFINITY;
        let mut hi = Vec4::INFINITY;
        for a in 0..3 {
            let t1 = (Vec4::from_array(w.min[a]) - self.o[a]) * self.inv[a];
            let t2 = (Vec4::from_array(w.max[a]) - self.o[a]) * self.inv[a];
            let (l, h) = if ROBUST {
                let nan = t1.is_nan_mask() | t2.is_nan_mask();
                (
                    Vec4::select(nan, Vec4::NEG_INFINITY, t1.min(t2)),
                    Vec4::select(nan, Vec4::INFINITY, t1.max(t2)),
                )
            } else {
                (t1.min(t2), t1.max(t2))
            };
            lo = lo.max(l);
            hi = hi.min(h);
        }
        let s = Vec4::splat(SLAB_SLACK);
        let lo = lo - s * lo.abs();
        let hi = hi + s * hi.abs();
        // Comparisons that fail on NaN, as in `overlaps`.
        let hit = lo.cmple(hi) & lo.cmple(Vec4::splat(t_max)) & hi.cmpge(self.t_min);
        (hit.bitmask() & w.lanes, lo.to_array())
    }
}

/// [`closest`] over the 4-wide nodes (`wide` non-empty, from
/// `node::collapse(nodes)`): the hit lanes of a node are visited nearest
/// entry first, the others pushed with their entry distances so a popped
/// one already beyond the closest hit is skipped.
#[inline]
pub(super) fn closest4<P: Primitives + ?Sized>(
    wide: &[Node4],
    nodes: &[Node],
    indices: &[u32],
    prims: &P,
    ray: &PreparedRay,
    t_min: f32,
    t_max: f32,
) -> Option<Hit> {
    if ray.inv_dir.is_finite() {
        closest4_impl::<P, false>(wide, nodes, indices, prims, ray, t_min, t_max)
    } else {
        closest4_impl::<P, true>(wide, nodes, indices, prims, ray, t_min, t_max)
    }
}

#[inline(always)]
fn closest4_impl<P: Primitives + ?Sized, const ROBUST: bool>(
    wide: &[Node4],
    nodes: &[Node],
    indices: &[u32],
    prims: &P,
    ray: &PreparedRay,
    t_min: f32,
    t_max: f32,
) -> Option<Hit> {
    let o = Vec3A::from(ray.ray.origin);
    let inv = Vec3A::from(ray.inv_dir);
    if !overlaps(slab::<ROBUST>(o, inv, &nodes[0]), t_min, t_max) {
        return None;
    }
    let r4 = Ray4::new(ray, t_min);
    let mut best: Option<Hit> = None;
    let mut t_best = t_max;
    // (child reference, entry distance): 8 bytes, so the stack is cheap
    // to set up for every ray.
    let mut stack = [(0u32, 0.0f32); STACK4];
    let mut sp = 0usize;
    let mut cur = 0u32;
    loop {
        if cur & LEAF_LANE != 0 {
            let ids = lane_ids(wide, indices, cur);
            prims.intersect_ids(ids, ray, t_min, t_best, &mut best);
            if let Some(b) = best {
                t_best = b.t;
            }
        } else {
            let w = &wide[cur as usize];
            let (mut mask, lo) = r4.test::<ROBUST>(w, t_best);
            if mask != 0 {
                let first = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                if mask == 0 {
                    cur = child_ref(w, cur, first);
                    continue;
                }
                // Two or more: push all but the nearest, farthest first.
                let mut hits = [(0u32, 0.0f32); 4];
                hits[0] = (child_ref(w, cur, first), lo[first]);
                let mut k = 1;
                while mask != 0 {
                    let l = mask.trailing_zeros() as usize;
                    mask &= mask - 1;
                    // Insertion by descending entry distance.
                    let e = (child_ref(w, cur, l), lo[l]);
                    let mut j = k;
                    while j > 0 && hits[j - 1].1 < e.1 {
                        hits[j] = hits[j - 1];
                        j -= 1;
                    }
                    hits[j] = e;
                    k += 1;
                }
                stack[sp..sp + k - 1].copy_from_slice(&hits[..k - 1]);
                sp += k - 1;
                cur = hits[k - 1].0;
                continue;
            }
        }
        // Pop the next child that may still hold a closer hit.
        loop {
            if sp == 0 {
                return best;
            }
            sp -= 1;
            let (c, entry) = stack[sp];
            if entry <= t_best {
                cur = c;
                break;
            }
        }
    }
}

/// [`occluded`] over the 4-wide nodes (`wide` non-empty): any order, the
/// first hit ends it.
#[inline]
pub(super) fn occluded4<P: Primitives + ?Sized>(
    wide: &[Node4],
    nodes: &[Node],
    indices: &[u32],
    prims: &P,
    ray: &PreparedRay,
    t_min: f32,
    t_max: f32,
) -> bool {
    if ray.inv_dir.is_finite() {
        occluded4_impl::<P, false>(wide, nodes, indices, prims, ray, t_min, t_max)
    } else {
        occluded4_impl::<P, true>(wide, nodes, indices, prims, ray, t_min, t_max)
    }
}

#[inline(always)]
fn occluded4_impl<P: Primitives + ?Sized, const ROBUST: bool>(
    wide: &[Node4],
    nodes: &[Node],
    indices: &[u32],
    prims: &P,
    ray: &PreparedRay,
    t_min: f32,
    t_max: f32,
) -> bool {
    let o = Vec3A::from(ray.ray.origin);
    let inv = Vec3A::from(ray.inv_dir);
    if !overlaps(slab::<ROBUST>(o, inv, &nodes[0]), t_min, t_max) {
        return false;
    }
    let r4 = Ray4::new(ray, t_min);
    let mut stack = [0u32; STACK4];
    let mut sp = 0usize;
    let mut cur = 0u32;
    loop {
        if cur & LEAF_LANE != 0 {
            let ids = lane_ids(wide, indices, cur);
            if prims.occluded_ids(ids, ray, t_min, t_max) {
                return true;
            }
        } else {
            let w = &wide[cur as usize];
            let (mut mask, _) = r4.test::<ROBUST>(w, t_max);
            if mask != 0 {
                let first = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                while mask != 0 {
                    let l = mask.trailing_zeros() as usize;
                    stack[sp] = child_ref(w, cur, l);
                    sp += 1;
                    mask &= mask - 1;
                }
                cur = child_ref(w, cur, first);
                continue;
            }
        }
        if sp == 0 {
            return false;
        }
        sp -= 1;
        cur = stack[sp];
    }
}
