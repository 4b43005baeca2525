//! The BVH builder: top-down, binned surface-area heuristic (Wald 2007,
//! "On fast Construction of SAH-based Bounding Volume Hierarchies"), the
//! top levels in parallel with rayon.
//!
//! Consumes primitive bounds (through [`Primitives::bounds`]); produces the
//! flattened depth-first [`Node`] array and the primitive order of the
//! leaves. Knows nothing of traversal.
//!
//! Determinism: every decision depends only on the primitives (the bins,
//! the partition and the fallbacks are sequential per node and break ties
//! by axis, bin and primitive index), and rayon only decides *where* a
//! subtree is built, never *what* it is, so the tree is the same on any
//! number of threads.

#[cfg(not(target_arch = "x86_64"))]
use glam::IVec3;
use glam::{Vec3, Vec3A, Vec4};
use rayon::prelude::*;

use super::node::Node;
use crate::geometry::Aabb;
use crate::trace::accel::Primitives;

/// Most bins a build may use.
pub const MAX_BINS: usize = 32;

/// Depth from which the builder stops using the SAH and splits at the
/// object median instead: the median halves the count, so no tree is
/// deeper than `SAH_DEPTH + 32` levels for fewer than 2³² primitives
/// (traversal stacks are sized for that, see `traverse::STACK`).
pub const SAH_DEPTH: usize = 48;

/// How a BVH is built.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BuildOptions {
    /// Most SAH bins per axis (clamped to `2 ..= MAX_BINS`); a node over
    /// `n` primitives uses at most `4 + n / 20`.
    pub bins: usize,
    /// Bin all three axes (better trees) or only the longest axis of the
    /// centroid bounds (faster builds).
    pub all_axes: bool,
    /// Leaves hold at most this many primitives (clamped to `1 ..= 64`);
    /// below it the SAH decides between a leaf and a split.
    pub max_leaf: usize,
    /// The cost of one traversal step relative to one primitive test, in
    /// the SAH's termination rule.
    pub traversal_cost: f32,
    /// Subtrees over at least this many primitives are built as parallel
    /// tasks.
    pub parallel_threshold: usize,
    /// Primitives one leaf test handles at once (the traversal layout tests
    /// triangles four at a time): the SAH counts a leaf's cost in blocks of
    /// this many (Embree's "block SAH"), so a leaf of three costs what a
    /// leaf of one does. 1 counts primitives.
    pub block: usize,
}

impl BuildOptions {
    /// Good trees for rendering: 16 bins on all three axes, leaves of at
    /// most 8.
    pub const QUALITY: BuildOptions = BuildOptions {
        bins: 16,
        all_axes: true,
        max_leaf: 8,
        traversal_cost: 1.0,
        parallel_threshold: 4096,
        block: 4,
    };

    /// Fast rebuilds for moving geometry (the notes' "recreate tree every
    /// frame"): 8 bins on the longest axis only.
    pub const FAST: BuildOptions = BuildOptions {
        bins: 8,
        all_axes: false,
        max_leaf: 8,
        traversal_cost: 1.0,
        parallel_threshold: 4096,
        block: 4,
    };
}

impl Default for BuildOptions {
    fn default() -> Self {
        Self::QUALITY
    }
}

/// A primitive as the builder moves it around: its bounds and index in 32
/// bytes, so partitions stream through memory instead of chasing indices.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(16))]
struct PrimRef {
    min: Vec3,
    id: u32,
    max: Vec3,
    _pad: u32,
}

impl PrimRef {
    /// Twice the centroid (the factor ½ cancels out of every bin test).
    #[inline(always)]
    fn centroid2(&self) -> Vec3 {
        self.min + self.max
    }

    /// The smallest corner in a vector register (one aligned load; the
    /// fourth lane holds the id's bits and is never read).
    #[inline(always)]
    fn lo(&self) -> Vec3A {
        // SAFETY: `min` and `id` are the first 16 bytes of the aligned,
        // `repr(C)` struct.
        Vec3A::from_vec4(Vec4::from_array(unsafe {
            *(self as *const PrimRef as *const [f32; 4])
        }))
    }

    /// The largest corner in a vector register.
    #[inline(always)]
    fn hi(&self) -> Vec3A {
        // SAFETY: `max` and `_pad` are the second 16 bytes.
        Vec3A::from_vec4(Vec4::from_array(unsafe {
            *(self as *const PrimRef as *const [f32; 4]).add(1)
        }))
    }
}

/// References per task when a large node's bins or bounds are gathered in
/// parallel (fixed, so the work never depends on the thread count; the
/// merges are exact: minima, maxima and integer counts).
const CHUNK: usize = 1 << 14;

/// Nodes over at least this many references gather their bins and bounds
/// in parallel.
const PARALLEL_BINNING: usize = 4 * CHUNK;

/// Half the surface area of a box (the SAH only compares ratios).
#[inline(always)]
fn half_area(b: &Aabb) -> f32 {
    if b.is_empty() {
        return 0.0;
    }
    let d = b.max - b.min;
    d.x * d.y + d.y * d.z + d.z * d.x
}

/// [`half_area`] of the box `lo ..= hi` held in vector registers (the same
/// operations, so the same value).
#[inline(always)]
fn half_area_a(lo: Vec3A, hi: Vec3A) -> f32 {
    half_area(&Aabb {
        min: lo.into(),
        max: hi.into(),
    })
}

/// Bounds and (doubled) centroid bounds of a set of references.
fn bounds_of(refs: &[PrimRef]) -> (Aabb, Aabb) {
    type Four = (Vec3A, Vec3A, Vec3A, Vec3A);
    let one = |refs: &[PrimRef]| -> Four {
        let (mut lo, mut hi) = (Vec3A::INFINITY, Vec3A::NEG_INFINITY);
        let (mut clo, mut chi) = (Vec3A::INFINITY, Vec3A::NEG_INFINITY);
        for r in refs {
            let (a, b) = (r.lo(), r.hi());
            lo = lo.min(a);
            hi = hi.max(b);
            let c = a + b;
            clo = clo.min(c);
            chi = chi.max(c);
        }
        (lo, hi, clo, chi)
    };
    let (lo, hi, clo, chi) = if refs.len() >= PARALLEL_BINNING {
        refs.par_chunks(CHUNK).map(one).reduce(
            || one(&[]),
            |x, y| (x.0.min(y.0), x.1.max(y.1), x.2.min(y.2), x.3.max(y.3)),
        )
    } else {
        one(refs)
    };
    let aabb = |lo: Vec3A, hi: Vec3A| {
        if refs.is_empty() {
            Aabb::EMPTY
        } else {
            Aabb {
                min: lo.into(),
                max: hi.into(),
            }
        }
    };
    (aabb(lo, hi), aabb(clo, chi))
}

/// The bins of one node on all three axes: counts and boxes.
#[derive(Clone, Copy)]
struct Bins {
    count: [[u32; MAX_BINS]; 3],
    lo: [[Vec3A; MAX_BINS]; 3],
    hi: [[Vec3A; MAX_BINS]; 3],
}

/// A node's bin mapping on all three axes at once (scale 0 on an axis not
/// binned: everything in bin 0 there, which the sweep never reads).
#[derive(Clone, Copy)]
struct BinMap {
    origin: Vec3A,
    scale: Vec3A,
    last: i32,
}

impl BinMap {
    /// The bins of (doubled) centroid `c`: the same function as
    /// [`Binning::bin`] on each axis (`as` saturates, NaN → 0).
    #[inline(always)]
    fn bins(&self, c: Vec3A) -> [usize; 3] {
        let x = (c - self.origin) * self.scale;
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::x86_64::*;
            // Clamped in float first, then truncated, all lanes at once:
            // `maxps` returns its second operand (0) for a NaN lane, and
            // truncating a value in [0, last] is what `as` then `min`
            // give, so the bins are the same as the scalar rule's.
            let a = x.to_array();
            // SAFETY: SSE2 is part of x86-64.
            let i: [i32; 4] = unsafe {
                let v = _mm_set_ps(0.0, a[2], a[1], a[0]);
                let v = _mm_min_ps(
                    _mm_max_ps(v, _mm_setzero_ps()),
                    _mm_set1_ps(self.last as f32),
                );
                std::mem::transmute::<__m128i, [i32; 4]>(_mm_cvttps_epi32(v))
            };
            [i[0] as usize, i[1] as usize, i[2] as usize]
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            let i = x.as_ivec3().clamp(IVec3::ZERO, IVec3::splat(self.last));
            [i.x as usize, i.y as usize, i.z as usize]
        }
    }
}

impl Bins {
    fn new() -> Bins {
        Bins {
            count: [[0; MAX_BINS]; 3],
            lo: [[Vec3A::INFINITY; MAX_BINS]; 3],
            hi: [[Vec3A::NEG_INFINITY; MAX_BINS]; 3],
        }
    }

    fn fill(&mut self, refs: &[PrimRef], map: &BinMap) {
        let b = self;
        for r in refs {
            let (lo, hi) = (r.lo(), r.hi());
            let k = map.bins(lo + hi);
            for a in 0..3 {
                let k = k[a];
                b.count[a][k] += 1;
                b.lo[a][k] = b.lo[a][k].min(lo);
                b.hi[a][k] = b.hi[a][k].max(hi);
            }
        }
    }

    /// Empties the first `bins` bins of every axis (the only ones a node
    /// with that many bins fills or sweeps), so one scratch serves every
    /// node of a sequential build.
    fn reset(&mut self, bins: usize) {
        for a in 0..3 {
            self.count[a][..bins].fill(0);
            self.lo[a][..bins].fill(Vec3A::INFINITY);
            self.hi[a][..bins].fill(Vec3A::NEG_INFINITY);
        }
    }

    fn merge(mut self, o: &Bins) -> Bins {
        for a in 0..3 {
            for k in 0..MAX_BINS {
                self.count[a][k] += o.count[a][k];
                self.lo[a][k] = self.lo[a][k].min(o.lo[a][k]);
                self.hi[a][k] = self.hi[a][k].max(o.hi[a][k]);
            }
        }
        self
    }

    /// Bins `refs` into `out` (its first `map.last + 1` bins reset), in
    /// parallel over fixed chunks when there are many.
    fn of(refs: &[PrimRef], map: &BinMap, out: &mut Bins) {
        if refs.len() >= PARALLEL_BINNING {
            *out = refs
                .par_chunks(CHUNK)
                .map(|c| {
                    let mut b = Bins::new();
                    b.fill(c, map);
                    b
                })
                .reduce(Bins::new, |x, y| x.merge(&y));
        } else {
            out.reset(map.last as usize + 1);
            out.fill(refs, map);
        }
    }
}

/// A node's bin mapping along one axis: `bin = (c − origin) · scale`,
/// clamped, the same function for binning and partitioning.
#[derive(Clone, Copy)]
struct Binning {
    origin: f32,
    scale: f32,
    bins: usize,
}

impl Binning {
    #[inline(always)]
    fn bin(&self, c: f32) -> usize {
        // `as usize` saturates (NaN → 0), so any input lands in a bin.
        (((c - self.origin) * self.scale) as usize).min(self.bins - 1)
    }
}

/// What to do with a node.
enum Split {
    Leaf,
    /// Primitives with `bin ≤ last_left` along `axis` go left.
    Sah {
        axis: usize,
        binning: Binning,
        last_left: usize,
    },
    /// Halve at the object median along `axis`.
    Median {
        axis: usize,
    },
}

fn choose(
    refs: &[PrimRef],
    bounds: &Aabb,
    cb: &Aabb,
    depth: usize,
    o: &BuildOptions,
    filled: &mut Bins,
) -> Split {
    let n = refs.len();
    if n <= 1 {
        return Split::Leaf;
    }
    if n <= o.block.max(1) && n <= o.max_leaf && o.traversal_cost >= 0.0 {
        // One block: a leaf costs 1, any split at least the traversal step
        // plus 1 (the rule below, decided without binning).
        return Split::Leaf;
    }
    let ext = cb.max - cb.min;
    let longest = if ext.x >= ext.y && ext.x >= ext.z {
        0
    } else if ext.y >= ext.z {
        1
    } else {
        2
    };
    if depth >= SAH_DEPTH {
        return if n <= o.max_leaf {
            Split::Leaf
        } else {
            Split::Median { axis: longest }
        };
    }
    // Fewer bins for fewer primitives (as Embree's binner: 4 + n / 20),
    // up to the options' count: a small node's sweep would otherwise cost
    // more than binning it.
    let bins = o.bins.clamp(2, MAX_BINS).min(4 + n / 20);
    let exts = ext.to_array();
    let mins = cb.min.to_array();
    let mut binnings = [None; 3];
    for (a, bn) in binnings.iter_mut().enumerate() {
        if (o.all_axes || a == longest) && exts[a] > 0.0 && exts[a].is_finite() {
            // Slightly under bins/extent so the largest centroid maps
            // inside the last bin.
            let scale = bins as f32 / exts[a] * (1.0 - 1.0 / 1024.0);
            if scale.is_finite() && scale > 0.0 {
                *bn = Some(Binning {
                    origin: mins[a],
                    scale,
                    bins,
                });
            }
        }
    }
    if binnings.iter().all(Option::is_none) {
        // Every centroid in one point (or non-finite): no plane separates
        // them.
        return if n <= o.max_leaf {
            Split::Leaf
        } else {
            Split::Median { axis: longest }
        };
    }

    // Fill the bins of every axis in one pass.
    let pick = |f: fn(&Binning) -> f32| {
        Vec3A::from_array([0, 1, 2].map(|a| binnings[a].as_ref().map_or(0.0, f)))
    };
    let map = BinMap {
        origin: pick(|b| b.origin),
        scale: pick(|b| b.scale),
        last: bins as i32 - 1,
    };
    Bins::of(refs, &map, filled);

    // Sweep: cost of "bins 0..=i left" is A_L·B(N_L) + A_R·B(N_R), B the
    // count of blocks.
    let block = o.block.max(1) as u32;
    let blocks = |n: u32| n.div_ceil(block) as f32;
    let mut best: Option<(f32, usize, usize)> = None;
    for (a, binning) in binnings.iter().enumerate() {
        if binning.is_none() {
            continue;
        }
        let (count, lo, hi) = (&filled.count[a], &filled.lo[a], &filled.hi[a]);
        let mut right_cost = [0.0f32; MAX_BINS];
        let (mut rlo, mut rhi, mut rn) = (Vec3A::INFINITY, Vec3A::NEG_INFINITY, 0u32);
        for i in (1..bins).rev() {
            rlo = rlo.min(lo[i]);
            rhi = rhi.max(hi[i]);
            rn += count[i];
            right_cost[i] = if rn == 0 {
                0.0
            } else {
                half_area_a(rlo, rhi) * blocks(rn)
            };
        }
        let (mut llo, mut lhi, mut ln) = (Vec3A::INFINITY, Vec3A::NEG_INFINITY, 0u32);
        for i in 0..bins - 1 {
            llo = llo.min(lo[i]);
            lhi = lhi.max(hi[i]);
            ln += count[i];
            if ln == 0 || ln as usize == n {
                continue;
            }
            let cost = half_area_a(llo, lhi) * blocks(ln) + right_cost[i + 1];
            // Strictly less: ties keep the lower axis and bin.
            if best.is_none_or(|(c, _, _)| cost < c) {
                best = Some((cost, a, i));
            }
        }
    }
    let Some((cost, axis, last_left)) = best else {
        return if n <= o.max_leaf {
            Split::Leaf
        } else {
            Split::Median { axis: longest }
        };
    };
    // Termination: a leaf costs its blocks' tests; a split one traversal
    // step plus the children's tests weighted by the chance of entering
    // them.
    let area = half_area(bounds);
    let leaf_cost = blocks(n as u32);
    let split_cost = o.traversal_cost + if area > 0.0 { cost / area } else { leaf_cost };
    if n <= o.max_leaf && leaf_cost <= split_cost {
        return Split::Leaf;
    }
    Split::Sah {
        axis,
        binning: binnings[axis].expect("axis was binned"),
        last_left,
    }
}

/// The bounds and (doubled) centroid bounds of the two sides of a split.
type SideBounds = [(Aabb, Aabb); 2];

/// Splits `refs` in place; returns the size of the left part (never 0 or
/// `refs.len()`) and the bounds of both parts, gathered in the same pass
/// (a SAH split) so the children need no pass of their own.
fn partition(refs: &mut [PrimRef], split: &Split) -> (usize, SideBounds) {
    let n = refs.len();
    if let Split::Sah {
        axis,
        binning,
        last_left,
    } = *split
    {
        if n < PARALLEL_BINNING {
            let inf = (Vec3A::INFINITY, Vec3A::NEG_INFINITY);
            let (mut lb, mut lc, mut rb, mut rc) = (inf, inf, inf, inf);
            let mut l = 0;
            for k in 0..n {
                let (lo, hi) = (refs[k].lo(), refs[k].hi());
                let c = lo + hi;
                if binning.bin(c[axis]) <= last_left {
                    refs.swap(l, k);
                    l += 1;
                    lb = (lb.0.min(lo), lb.1.max(hi));
                    lc = (lc.0.min(c), lc.1.max(c));
                } else {
                    rb = (rb.0.min(lo), rb.1.max(hi));
                    rc = (rc.0.min(c), rc.1.max(c));
                }
            }
            if l > 0 && l < n {
                let b = |(lo, hi): (Vec3A, Vec3A)| Aabb {
                    min: lo.into(),
                    max: hi.into(),
                };
                return (l, [(b(lb), b(lc)), (b(rb), b(rc))]);
            }
        } else {
            // Large nodes: the partition alone, then the sides' bounds in
            // parallel.
            let mut l = 0;
            for k in 0..n {
                if binning.bin(refs[k].centroid2()[axis]) <= last_left {
                    refs.swap(l, k);
                    l += 1;
                }
            }
            if l > 0 && l < n {
                return (l, sides(refs, l));
            }
        }
    }
    // Object median (also the safety net should a SAH split come out
    // one-sided): a total order on (centroid, index), so ties and NaNs are
    // placed deterministically.
    let axis = match *split {
        Split::Median { axis } | Split::Sah { axis, .. } => axis,
        Split::Leaf => unreachable!("leaves are not partitioned"),
    };
    let mid = n / 2;
    refs.select_nth_unstable_by(mid, |p, q| {
        p.centroid2()[axis]
            .total_cmp(&q.centroid2()[axis])
            .then(p.id.cmp(&q.id))
    });
    (mid, sides(refs, mid))
}

/// [`bounds_of`] both sides of `refs` split at `mid`.
fn sides(refs: &[PrimRef], mid: usize) -> SideBounds {
    let (l, r) = refs.split_at(mid);
    if refs.len() >= PARALLEL_BINNING {
        let (a, b) = rayon::join(|| bounds_of(l), || bounds_of(r));
        [a, b]
    } else {
        [bounds_of(l), bounds_of(r)]
    }
}

/// A subtree as built: flat where it was built on one thread, forked where
/// its two halves were built in parallel.
enum Subtree {
    Flat(Vec<Node>),
    Fork {
        bounds: Aabb,
        axis: u32,
        children: Box<(Subtree, Subtree)>,
    },
}

/// Context shared by a build.
struct Ctx<'o> {
    opts: &'o BuildOptions,
}

impl Ctx<'_> {
    /// Builds the subtree over `refs`, which occupy slots `first ..` of
    /// the final primitive order.
    fn build(
        &self,
        refs: &mut [PrimRef],
        first: u32,
        bounds: Aabb,
        cb: Aabb,
        depth: usize,
    ) -> Subtree {
        if refs.len() < self.opts.parallel_threshold.max(2) {
            let mut out = Vec::with_capacity(2 * refs.len() / self.opts.max_leaf.max(1) + 1);
            let mut scratch = Box::new(Bins::new());
            self.build_flat(refs, first, bounds, cb, depth, &mut out, &mut scratch);
            return Subtree::Flat(out);
        }
        let split = choose(refs, &bounds, &cb, depth, self.opts, &mut Bins::new());
        let axis = match split {
            Split::Leaf => {
                let node = Node::leaf(bounds, first, refs.len() as u32);
                return Subtree::Flat(vec![node]);
            }
            Split::Sah { axis, .. } | Split::Median { axis } => axis,
        };
        let (mid, [(lb, lc), (rb, rc)]) = partition(refs, &split);
        let (l, r) = refs.split_at_mut(mid);
        let children = rayon::join(
            || self.build(l, first, lb, lc, depth + 1),
            || self.build(r, first + mid as u32, rb, rc, depth + 1),
        );
        Subtree::Fork {
            bounds,
            axis: axis as u32,
            children: Box::new(children),
        }
    }

    /// Builds sequentially into `out`; second-child indices are relative
    /// to the start of `out`.
    #[allow(clippy::too_many_arguments)]
    fn build_flat(
        &self,
        refs: &mut [PrimRef],
        first: u32,
        bounds: Aabb,
        cb: Aabb,
        depth: usize,
        out: &mut Vec<Node>,
        scratch: &mut Bins,
    ) {
        let split = choose(refs, &bounds, &cb, depth, self.opts, scratch);
        let axis = match split {
            Split::Leaf => {
                out.push(Node::leaf(bounds, first, refs.len() as u32));
                return;
            }
            Split::Sah { axis, .. } | Split::Median { axis } => axis,
        };
        let (mid, [(lb, lc), (rb, rc)]) = partition(refs, &split);
        let me = out.len();
        out.push(Node::leaf(bounds, 0, 1)); // placeholder
        let (l, r) = refs.split_at_mut(mid);
        self.build_flat(l, first, lb, lc, depth + 1, out, scratch);
        let second = out.len() as u32;
        self.build_flat(r, first + mid as u32, rb, rc, depth + 1, out, scratch);
        out[me] = Node::interior(bounds, second, axis as u32);
    }
}

/// Writes a subtree depth-first into `out`.
fn flatten(t: Subtree, out: &mut Vec<Node>) {
    match t {
        Subtree::Flat(nodes) => {
            let base = out.len() as u32;
            out.extend(nodes.into_iter().map(|mut n| {
                n.shift(base);
                n
            }));
        }
        Subtree::Fork {
            bounds,
            axis,
            children,
        } => {
            let me = out.len();
            out.push(Node::leaf(bounds, 0, 1)); // placeholder
            let (l, r) = *children;
            flatten(l, out);
            let second = out.len() as u32;
            flatten(r, out);
            out[me] = Node::interior(bounds, second, axis);
        }
    }
}

/// Builds the tree: the node array (root first, empty for no primitives)
/// and the primitive index of each leaf slot.
pub(super) fn build<P: Primitives + ?Sized>(
    prims: &P,
    opts: &BuildOptions,
) -> (Vec<Node>, Vec<u32>) {
    let n = prims.len().min(u32::MAX as usize);
    if n == 0 {
        return (Vec::new(), Vec::new());
    }
    let mut refs: Vec<PrimRef> = (0..n)
        .into_par_iter()
        .map(|i| {
            let b = prims.bounds(i);
            PrimRef {
                min: b.min,
                id: i as u32,
                max: b.max,
                _pad: 0,
            }
        })
        .collect();
    let (bounds, cb) = bounds_of(&refs);
    let opts = BuildOptions {
        max_leaf: opts.max_leaf.clamp(1, 64),
        ..*opts
    };
    let ctx = Ctx { opts: &opts };
    let tree = ctx.build(&mut refs, 0, bounds, cb, 0);
    let mut nodes = Vec::with_capacity(2 * n / 2 + 1);
    flatten(tree, &mut nodes);
    let order = refs.iter().map(|r| r.id).collect();
    (nodes, order)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vector_bins_equal_the_scalar_rule() {
        // The partition uses `Binning::bin`, the binning `BinMap::bins`:
        // they must agree on every input, NaN and out-of-range included.
        let specials = [
            f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            -1e30,
            -1.0,
            -0.5,
            -0.0,
            0.0,
            0.49,
            1e-30,
            7.999,
            8.0,
            15.5,
            15.999,
            16.0,
            16.5,
            1e30,
        ];
        let mut values: Vec<f32> = specials.to_vec();
        let mut x = 0x9e37_79b9u32;
        for _ in 0..2000 {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            values.push(f32::from_bits(x) % 40.0 - 10.0);
        }
        for bins in [2usize, 9, 16, 32] {
            let b = Binning {
                origin: 0.25,
                scale: bins as f32 / 16.0,
                bins,
            };
            let map = BinMap {
                origin: Vec3A::splat(b.origin),
                scale: Vec3A::splat(b.scale),
                last: bins as i32 - 1,
            };
            for w in values.windows(3) {
                let got = map.bins(Vec3A::new(w[0], w[1], w[2]));
                assert_eq!(got, [b.bin(w[0]), b.bin(w[1]), b.bin(w[2])], "{w:?} {bins}");
            }
        }
    }
}
