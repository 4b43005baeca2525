//! The kd-tree of the notes ("Acceleration Techniques", 3) KD Tree), with two
//! split rules: the surface-area heuristic (default) and the notes' own
//! round-robin median.
//!
//! Built from a [`Primitives`] set's bounds; consumed by the ray tracer
//! through [`Accel`](super::Accel).
//!
//! # The two split rules
//! The notes: "Adaptive dividing plane so as to minimize the amount of
//! object splits. Splits are in XY plane, then YZ, then ZX plane parallel.
//! Each split try to ensure you have equal no. of objects on each side."
//! - [`KdSplit::RoundRobinMedian`] is that rule: the axis cycles with depth
//!   in the notes' order — a plane parallel to XY (constant z) at the root,
//!   then YZ (constant x), then ZX (constant y) — and the plane sits at the
//!   median of the primitives' centres along it, so each side gets half.
//!   It builds a balanced tree of depth about log2 N, but it ignores where
//!   the rays go: a balanced cut through a sparse region wastes a level,
//!   and it never cuts empty space off a cluster (the teapot stays wrapped
//!   in stadium-sized leaves' boxes). Its axis order is fixed whatever the
//!   scene's shape, and "minimize object splits" and "equal counts" pull
//!   apart: the median plane often crosses many primitives.
//! - [`KdSplit::Sah`] (the default) chooses, over all three axes and every
//!   primitive box edge inside the node, the plane that minimises the
//!   expected cost of a ray through the node,
//!   `C_t + C_i · (A_below/A · N_below + A_above/A · N_above)`, where the
//!   area ratios are the probabilities that a random ray through the node
//!   also crosses each child (the surface-area heuristic, MacDonald & Booth
//!   1990), times `1 − bonus` when a side is empty (empty space cut off is
//!   worth extra). A node stays a leaf when no plane beats testing its list,
//!   `C_i · N`. This answers the notes' "adaptive dividing plane" with a
//!   measurable criterion, counts straddlers on both sides (so it does
//!   minimise object splits where they cost), and is the standard choice
//!   because it minimises expected work per ray rather than balancing counts.
//!
//! Both rules put a primitive straddling (or touching) a plane on both
//! sides, and stop at a depth limit of `8 + 1.3·log2 N` (Havran's rule of
//! thumb) unless told otherwise, and when a reference budget is reached.
//!
//! # Node layout
//! Eight bytes a node: an interior node stores its axis, its split plane
//! and its above child (the below child follows it in the array); a leaf
//! stores its count and offset into the index array.
//!
//! # Traversal
//! Front to back with a stack of `(node, t_near, t_far)`: at an interior
//! node the plane's `t` splits the interval; the near child (the one the ray
//! is in before the plane, by the sign of its direction) is visited first
//! and the far one pushed. A popped interval that starts beyond the best
//! hit (plus the margin of `common`) ends the walk.

use std::time::Instant;

use glam::Vec3;

use super::common::{
    check_positive, intersection, max_abs, prepare, surface_area, vec_bytes, AccelStats, Counter,
    Query,
};
use crate::geometry::Aabb;
use crate::trace::accel::Primitives;
use crate::trace::{Hit, Ray};
use crate::{Error, Result};

/// Deepest tree accepted; the traversal stack holds one entry per level.
pub const MAX_KD_DEPTH: u32 = 60;

/// How a kd-tree node chooses its dividing plane.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum KdSplit {
    /// Surface-area heuristic over all axes and primitive edges.
    #[default]
    Sah,
    /// The notes' rule: axis z, x, y, z, … by depth; plane at the median
    /// of the primitives' centres.
    RoundRobinMedian,
}

/// Tuning of the kd-tree.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KdOptions {
    /// The split rule.
    pub split: KdSplit,
    /// SAH cost of one traversal step (C_t).
    pub traversal_cost: f32,
    /// SAH cost of one primitive test (C_i).
    pub intersection_cost: f32,
    /// SAH discount, in [0, 1), for a split with an empty side.
    pub empty_bonus: f32,
    /// A node with at most this many primitives is a leaf.
    pub max_leaf: usize,
    /// Depth limit (root = 0); `None` for `8 + 1.3·log2 N`. At most
    /// [`MAX_KD_DEPTH`].
    pub max_depth: Option<u32>,
    /// Upper limit on references per primitive over the tree, on average.
    pub max_references_per_primitive: f32,
}

impl Default for KdOptions {
    /// [`KdOptions::sah`].
    fn default() -> Self {
        KdOptions::sah()
    }
}

impl KdOptions {
    /// SAH with C_t = 1, C_i = 1.5 (a step is cheaper than a triangle test
    /// but not by much on a CPU), a 20 % empty-space bonus, leaves decided by
    /// cost alone, the automatic depth limit and 64 references per primitive.
    pub fn sah() -> KdOptions {
        KdOptions {
            split: KdSplit::Sah,
            traversal_cost: 1.0,
            intersection_cost: 1.5,
            empty_bonus: 0.2,
            max_leaf: 1,
            max_depth: None,
            max_references_per_primitive: 64.0,
        }
    }

    /// The notes' round-robin median, splitting while a node holds more
    /// than 4 primitives.
    pub fn round_robin_median() -> KdOptions {
        KdOptions {
            split: KdSplit::RoundRobinMedian,
            max_leaf: 4,
            ..KdOptions::sah()
        }
    }

    fn validate(&self) -> Result<()> {
        check_positive("kd traversal_cost", self.traversal_cost)?;
        check_positive("kd intersection_cost", self.intersection_cost)?;
        check_positive(
            "kd max_references_per_primitive",
            self.max_references_per_primitive,
        )?;
        if !(0.0..1.0).contains(&self.empty_bonus) {
            return Err(Error::invalid(format!(
                "kd empty_bonus must be in [0, 1), got {}",
                self.empty_bonus
            )));
        }
        if self.max_depth.is_some_and(|d| d > MAX_KD_DEPTH) {
            return Err(Error::invalid(format!(
                "kd max_depth {:?} exceeds {MAX_KD_DEPTH}",
                self.max_depth
            )));
        }
        Ok(())
    }
}

/// The automatic depth limit for `n` primitives: `8 + 1.3·log2 n`, rounded,
/// at most [`MAX_KD_DEPTH`].
pub fn auto_depth_limit(n: usize) -> u32 {
    let d = 8.0 + 1.3 * (n.max(1) as f64).log2();
    (d.round() as u32).min(MAX_KD_DEPTH)
}

/// One node in eight bytes: `bits` low two bits are the axis (0–2) or 3 for
/// a leaf; the rest is the above child's index (interior) or the primitive
/// count (leaf). `other` is the split plane's bits or the leaf's offset.
#[derive(Clone, Copy, Debug)]
struct KdNode {
    bits: u32,
    other: u32,
}

const LEAF: u32 = 3;
/// Nodes and leaf counts must fit in 30 bits.
const MAX_FIELD: usize = (1 << 30) - 1;

impl KdNode {
    fn leaf(offset: u32, count: u32) -> KdNode {
        KdNode {
            bits: LEAF | count << 2,
            other: offset,
        }
    }
    fn interior(axis: usize, split: f32, above: u32) -> KdNode {
        KdNode {
            bits: axis as u32 | above << 2,
            other: split.to_bits(),
        }
    }
    #[inline]
    fn is_leaf(self) -> bool {
        self.bits & 3 == LEAF
    }
    #[inline]
    fn axis(self) -> usize {
        (self.bits & 3) as usize
    }
    #[inline]
    fn high(self) -> u32 {
        self.bits >> 2
    }
    #[inline]
    fn split(self) -> f32 {
        f32::from_bits(self.other)
    }
}

/// One interior node as the tree's inspection API reports it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KdSplitInfo {
    /// Depth of the node (root = 0).
    pub depth: u32,
    /// Axis of the dividing plane's normal: 0 = x (a YZ plane), 1 = y (ZX),
    /// 2 = z (XY).
    pub axis: usize,
    /// Coordinate of the plane along that axis.
    pub position: f32,
}

/// A kd-tree over a set of primitives.
#[derive(Clone, Debug)]
pub struct KdTree {
    root: Aabb,
    nodes: Vec<KdNode>,
    indices: Vec<u32>,
    scale: f32,
    primitive_count: usize,
    depth_limit: u32,
    split_rule: KdSplit,
    stats: AccelStats,
}

struct Builder<'a> {
    options: &'a KdOptions,
    depth_limit: u32,
    nodes: Vec<KdNode>,
    indices: Vec<u32>,
    references: u64,
    budget: u64,
    max_depth: u32,
    leaves: usize,
    empty_leaves: usize,
}

impl Builder<'_> {
    /// Builds the subtree for `items` in `bounds`; returns its node index.
    fn build(&mut self, items: Vec<(u32, Aabb)>, bounds: Aabb, depth: u32) -> u32 {
        let me = self.nodes.len();
        self.nodes.push(KdNode::leaf(0, 0));
        self.max_depth = self.max_depth.max(depth);
        let n = items.len();
        if n > self.options.max_leaf && depth < self.depth_limit {
            let choice = match self.options.split {
                KdSplit::Sah => self.sah_split(&items, &bounds),
                KdSplit::RoundRobinMedian => median_split(&items, &bounds, depth),
            };
            if let Some((axis, pos)) = choice {
                // Straddling or touching the plane: both sides.
                let below: Vec<_> = items
                    .iter()
                    .copied()
                    .filter(|(_, b)| b.min[axis] <= pos)
                    .collect();
                let above: Vec<_> = items
                    .iter()
                    .copied()
                    .filter(|(_, b)| b.max[axis] >= pos)
                    .collect();
                let grown = self.references + (below.len() + above.len()) as u64 - n as u64;
                let useful = below.len() < n || above.len() < n;
                if useful && grown <= self.budget {
                    self.references = grown;
                    drop(items);
                    let (mut below_box, mut above_box) = (bounds, bounds);
                    below_box.max[axis] = pos;
                    above_box.min[axis] = pos;
                    self.build(below, below_box, depth + 1);
                    let high = self.build(above, above_box, depth + 1);
                    self.nodes[me] = KdNode::interior(axis, pos, high);
                    return me as u32;
                }
            }
        }
        self.leaves += 1;
        if n == 0 {
            self.empty_leaves += 1;
        }
        // Counts fit 30 bits (n ≤ MAX_FIELD is checked before the build) and
        // offsets 32 (the reference budget is capped at u32::MAX).
        self.nodes[me] = KdNode::leaf(self.indices.len() as u32, n as u32);
        self.indices.extend(items.iter().map(|(i, _)| *i));
        me as u32
    }

    /// The SAH-best plane in `bounds`, or `None` when staying a leaf is
    /// cheaper.
    fn sah_split(&self, items: &[(u32, Aabb)], bounds: &Aabb) -> Option<(usize, f32)> {
        let o = self.options;
        let n = items.len();
        let area = surface_area(bounds);
        if area <= 0.0 {
            return None; // bounds are finite, so no NaN here
        }
        let mut best = None;
        let mut best_cost = o.intersection_cost * n as f32;
        let e = bounds.max - bounds.min;
        let mut mins = Vec::with_capacity(n);
        let mut maxs = Vec::with_capacity(n);
        let mut cands = Vec::with_capacity(2 * n);
        for axis in 0..3 {
            let (lo, hi) = (bounds.min[axis], bounds.max[axis]);
            if hi <= lo {
                continue;
            }
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let cap = e[u] * e[v];
            let rim = e[u] + e[v];
            mins.clear();
            maxs.clear();
            mins.extend(items.iter().map(|(_, b)| b.min[axis]));
            maxs.extend(items.iter().map(|(_, b)| b.max[axis]));
            mins.sort_unstable_by(f32::total_cmp);
            maxs.sort_unstable_by(f32::total_cmp);
            cands.clear();
            cands.extend(
                mins.iter()
                    .chain(maxs.iter())
                    .copied()
                    .filter(|&s| s > lo && s < hi),
            );
            cands.sort_unstable_by(f32::total_cmp);
            cands.dedup();
            // Sweep: below = boxes starting at or before s, above = boxes
            // ending at or after s (touching the plane counts on both sides).
            let (mut i, mut j) = (0, 0);
            for &s in &cands {
                while i < n && mins[i] <= s {
                    i += 1;
                }
                while j < n && maxs[j] < s {
                    j += 1;
                }
                let (nb, na) = (i as f32, (n - j) as f32);
                let pb = 2.0 * (cap + (s - lo) * rim) / area;
                let pa = 2.0 * (cap + (hi - s) * rim) / area;
                let bonus = if i == 0 || j == n {
                    1.0 - o.empty_bonus
                } else {
                    1.0
                };
                let cost = o.traversal_cost + o.intersection_cost * bonus * (pb * nb + pa * na);
                if cost < best_cost {
                    best_cost = cost;
                    best = Some((axis, s));
                }
            }
        }
        best
    }
}

/// The notes' plane for a node at `depth`: axis z, x, y by depth, at the
/// median of the centres of the primitives' boxes clipped to the node.
fn median_split(items: &[(u32, Aabb)], bounds: &Aabb, depth: u32) -> Option<(usize, f32)> {
    // "Splits are in XY plane, then YZ, then ZX": normals z, x, y.
    let axis = [2, 0, 1][depth as usize % 3];
    let (lo, hi) = (bounds.min[axis], bounds.max[axis]);
    let mut centres: Vec<f32> = items
        .iter()
        .map(|(_, b)| intersection(b, bounds).center()[axis])
        .collect();
    let mid = centres.len() / 2;
    let (_, &mut pos, _) = centres.select_nth_unstable_by(mid, f32::total_cmp);
    (pos > lo && pos < hi).then_some((axis, pos))
}

impl KdTree {
    /// Builds a kd-tree with the default options (SAH).
    ///
    /// Fails only when there are more primitives than a `u32` can number.
    pub fn build(prims: &dyn Primitives) -> Result<KdTree> {
        KdTree::build_with(prims, &KdOptions::default())
    }

    /// Builds a kd-tree with the given options; fails on invalid options or
    /// more primitives than a `u32` can number.
    pub fn build_with(prims: &dyn Primitives, options: &KdOptions) -> Result<KdTree> {
        options.validate()?;
        let start = Instant::now();
        let prep = prepare(prims)?;
        let root = prep.bounds();
        let n = prep.items.len();
        if n > MAX_FIELD {
            return Err(Error::Limits(format!(
                "{n} primitives: the kd-tree's leaves count at most {MAX_FIELD}"
            )));
        }
        let depth_limit = options.max_depth.unwrap_or_else(|| auto_depth_limit(n));
        let mut b = Builder {
            options,
            depth_limit,
            nodes: Vec::new(),
            indices: Vec::new(),
            references: n as u64,
            budget: (options.max_references_per_primitive as f64 * n as f64).min(u32::MAX as f64)
                as u64,
            max_depth: 0,
            leaves: 0,
            empty_leaves: 0,
        };
        let root = if root.is_empty() {
            Aabb {
                min: Vec3::ZERO,
                max: Vec3::ONE,
            }
        } else {
            root
        };
        b.build(prep.items, root, 0);
        if b.nodes.len() > MAX_FIELD {
            return Err(Error::Limits(format!(
                "kd-tree of {} nodes: child indices are limited to 30 bits",
                b.nodes.len()
            )));
        }
        let stats = AccelStats {
            build_time: start.elapsed(),
            memory_bytes: vec_bytes(&b.nodes) + vec_bytes(&b.indices),
            nodes: b.nodes.len(),
            leaves: b.leaves,
            empty_leaves: b.empty_leaves,
            references: b.indices.len(),
            max_depth: b.max_depth,
            skipped: prep.skipped,
        };
        Ok(KdTree {
            root,
            nodes: b.nodes,
            indices: b.indices,
            scale: max_abs(&root),
            primitive_count: prims.len(),
            depth_limit,
            split_rule: options.split,
            stats,
        })
    }

    /// Build time, memory, node counts and the depth reached.
    pub fn stats(&self) -> AccelStats {
        self.stats
    }

    /// The depth limit the build used.
    pub fn depth_limit(&self) -> u32 {
        self.depth_limit
    }

    /// The split rule the build used.
    pub fn split_rule(&self) -> KdSplit {
        self.split_rule
    }

    /// The box of the root node.
    pub fn bounds(&self) -> Aabb {
        self.root
    }

    /// Every interior node's plane, in depth-first order (root first).
    pub fn splits(&self) -> Vec<KdSplitInfo> {
        let mut out = Vec::new();
        let mut stack = vec![(0u32, 0u32)];
        while let Some((ni, depth)) = stack.pop() {
            let node = self.nodes[ni as usize];
            if node.is_leaf() {
                continue;
            }
            out.push(KdSplitInfo {
                depth,
                axis: node.axis(),
                position: node.split(),
            });
            stack.push((node.high(), depth + 1));
            stack.push((ni + 1, depth + 1));
        }
        out
    }

    fn query<C: Counter>(
        &self,
        prims: &dyn Primitives,
        ray: &Ray,
        t_min: f32,
        t_max: f32,
        any: bool,
        counter: &mut C,
    ) -> Option<Hit> {
        debug_assert_eq!(prims.len(), self.primitive_count);
        if self.indices.is_empty() || prims.len() != self.primitive_count {
            return None;
        }
        let mut q = Query::new(prims, ray, t_min, t_max, any, self.scale)?;
        let (t0, t1) = q.slab.clip(&self.root, q.t_min, q.t_max)?;
        // One pending far child per level at most.
        let mut stack = [(0u32, 0f32, 0f32); MAX_KD_DEPTH as usize + 1];
        let mut sp = 0;
        let (mut ni, mut t_near, mut t_far) = (0u32, t0, t1);
        loop {
            if q.finished_before(t_near) {
                break;
            }
            counter.node();
            let node = self.nodes[ni as usize];
            if !node.is_leaf() {
                let (a, split) = (node.axis(), node.split());
                let (below, above) = (ni + 1, node.high());
                if q.slab.parallel[a] {
                    // The ray stays on one side; on the plane either side
                    // will do, since what touches the plane is on both.
                    ni = if q.slab.origin[a] <= split {
                        below
                    } else {
                        above
                    };
                    continue;
                }
                // The child the ray is in before the plane comes first.
                let (first, second) = if q.slab.inv_dir[a] > 0.0 {
                    (below, above)
                } else {
                    (above, below)
                };
                let t_plane = (split - q.slab.origin[a]) * q.slab.inv_dir[a];
                if t_plane >= t_far {
                    ni = first;
                } else if t_plane <= t_near {
                    ni = second;
                } else {
                    stack[sp] = (second, t_plane, t_far);
                    sp += 1;
                    ni = first;
                    t_far = t_plane;
                }
                continue;
            }
            let (first, count) = (node.other as usize, node.high() as usize);
            for &i in &self.indices[first..first + count] {
                q.test(i, counter);
                if q.done() {
                    return q.best;
                }
            }
            if sp == 0 {
                break;
            }
            sp -= 1;
            (ni, t_near, t_far) = stack[sp];
        }
        q.best
    }
}

super::common::spatial_queries!(KdTree, "nodes");
