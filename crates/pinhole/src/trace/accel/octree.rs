//! The octree of the notes ("Acceleration Techniques", 2) Quad-Tree (Octa-tree
//! in 3D): "We subdivide our region into 4 (or 8) if we feel the region has
//! many D'les", "Works for the Teapot in a stadium problem").
//!
//! Built from a [`Primitives`] set's bounds; consumed by the ray tracer
//! through [`Accel`](super::Accel).
//!
//! # Build
//! The root is the cube around the scene (its longest extent on every axis,
//! centred on the scene, slightly widened). Nodes are filled breadth first;
//! a node is split into its eight octants while it lists more than
//! [`OctreeOptions::max_leaf`] primitives (K = 16), is shallower than
//! [`OctreeOptions::max_depth`], and the split pays by a surface-area
//! estimate (see `Builder::split`); a primitive goes to every octant its
//! (widened) box touches. Two guards keep memory bounded whatever the input:
//! a split that leaves all eight octants with every primitive (nothing
//! separated, no empty space cut off) is not made, and once the tree holds
//! [`OctreeOptions::max_references_per_primitive`] references per primitive
//! no node is split further. Breadth first, that budget runs out at the
//! deepest level rather than wherever a depth-first walk happened to be.
//!
//! # Traversal
//! Front to back by parametric entry: at an interior node the ray's
//! parameters at the three mid-planes, sorted, cut the node's `[t0, t1]`
//! into at most four pieces, each inside one octant; the first octant comes
//! from the side of each mid-plane the ray is on at `t0`, and each crossing
//! flips one bit of the octant number (the idea of Revelles et al. 2000,
//! without their state table). Children's intervals come from the parent's
//! planes, so they tile the parent's interval exactly. The walk stops as
//! soon as the best hit lies before the next octant's entry (see `common`
//! for the margin that makes this exact).

use std::time::Instant;

use glam::Vec3;

use super::common::{check_positive, max_abs, prepare, vec_bytes, AccelStats, Counter, Query};
use crate::geometry::Aabb;
use crate::trace::accel::Primitives;
use crate::trace::{Hit, Ray};
use crate::{Error, Result};

/// Deepest tree accepted from options. At depth 32 a node is 2^-32 of the
/// scene, below `f32` resolution anywhere but at the origin.
pub const MAX_OCTREE_DEPTH: u32 = 32;

/// Tuning of the octree.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OctreeOptions {
    /// A node with more primitives than this is split (K).
    pub max_leaf: usize,
    /// No node deeper than this (root = 0) is split; at most
    /// [`MAX_OCTREE_DEPTH`].
    pub max_depth: u32,
    /// Upper limit on references per primitive over the whole tree, on
    /// average; splitting stops when it is reached.
    pub max_references_per_primitive: f32,
}

impl Default for OctreeOptions {
    /// K = 16, depth 16 (cells down to 1/65536 of the scene, enough for a
    /// teapot of 1/1000 of its stadium), 64 references per primitive.
    fn default() -> Self {
        OctreeOptions {
            max_leaf: 16,
            max_depth: 16,
            max_references_per_primitive: 64.0,
        }
    }
}

impl OctreeOptions {
    fn validate(&self) -> Result<()> {
        check_positive(
            "octree max_references_per_primitive",
            self.max_references_per_primitive,
        )?;
        if self.max_depth > MAX_OCTREE_DEPTH {
            return Err(Error::invalid(format!(
                "octree max_depth {} exceeds {MAX_OCTREE_DEPTH}",
                self.max_depth
            )));
        }
        Ok(())
    }
}

/// A node: for a leaf, `count` primitives from `first` in the index array;
/// for an interior node (`count == INTERIOR`), eight children from `first`
/// in the node array, octant `i` at `first + i` (bit 0: high x half, bit 1:
/// high y, bit 2: high z).
#[derive(Clone, Copy, Debug)]
struct Node {
    first: u32,
    count: u32,
}

const INTERIOR: u32 = u32::MAX;

/// An octree over a set of primitives.
#[derive(Clone, Debug)]
pub struct Octree {
    /// The root cube.
    root: Aabb,
    nodes: Vec<Node>,
    indices: Vec<u32>,
    scale: f32,
    primitive_count: usize,
    stats: AccelStats,
}

/// The box of octant `i` of `b`.
fn octant(b: &Aabb, i: usize) -> Aabb {
    let c = b.center();
    let mut out = *b;
    for a in 0..3 {
        if i >> a & 1 == 1 {
            out.min[a] = c[a];
        } else {
            out.max[a] = c[a];
        }
    }
    out
}

/// Cost of visiting one more node, in primitive tests, for the split rule.
const TRAVERSAL_COST: f32 = 1.0;

/// Discount on the split estimate when some octant is empty: cutting empty
/// space off is worth more than the area estimate says (a ray through it
/// ends its walk there or passes on at no cost), the kd-tree's bonus.
const EMPTY_BONUS: f32 = 0.2;

/// A node waiting to be filled: its slot, its box, its depth and the
/// primitives its box touches (positions in `Builder::boxes`).
struct Pending {
    me: usize,
    bounds: Aabb,
    depth: u32,
    items: Vec<u32>,
}

struct Builder<'a> {
    options: &'a OctreeOptions,
    /// (primitive index, widened bounds) of every usable primitive.
    boxes: Vec<(u32, Aabb)>,
    nodes: Vec<Node>,
    indices: Vec<u32>,
    /// References (primitives listed in leaves, plus those still to be
    /// placed) so far, and the most allowed.
    references: u64,
    budget: u64,
    max_depth: u32,
    leaves: usize,
    empty_leaves: usize,
}

impl Builder<'_> {
    /// Builds the whole tree from the root's box, level by level.
    ///
    /// Breadth first, so that when the reference budget runs out it does so
    /// at one depth across the whole tree: depth first, one dense corner
    /// (where many primitives meet and cannot be separated) could spend it
    /// all while the root's later octants were left as leaves of thousands.
    fn build(&mut self, root: Aabb) {
        let mut queue = std::collections::VecDeque::new();
        queue.push_back(Pending {
            me: 0,
            bounds: root,
            depth: 0,
            items: (0..self.boxes.len() as u32).collect(),
        });
        while let Some(p) = queue.pop_front() {
            self.max_depth = self.max_depth.max(p.depth);
            match self.split(&p) {
                Some(parts) => {
                    let first = self.nodes.len();
                    self.nodes[p.me] = Node {
                        first: first as u32,
                        count: INTERIOR,
                    };
                    self.nodes.extend([Node { first: 0, count: 0 }; 8]);
                    for (i, items) in parts.into_iter().enumerate() {
                        queue.push_back(Pending {
                            me: first + i,
                            bounds: octant(&p.bounds, i),
                            depth: p.depth + 1,
                            items,
                        });
                    }
                }
                None => self.leaf(p),
            }
        }
    }

    /// The eight octants' primitives when node `p` is worth splitting.
    ///
    /// Split only while the node lists more than K primitives, is above the
    /// depth limit, separates something (some octant lists fewer, possibly
    /// none), fits the reference budget, and pays by the surface area
    /// estimate: a ray that crosses the node crosses each octant with
    /// probability 1/4 (an octant of a cube has a quarter of its area), so
    /// the split is made when `TRAVERSAL_COST + (sum of octant counts) / 4`,
    /// times `1 - EMPTY_BONUS` when an octant is empty, is below the node's
    /// count: the octants may list at most about 4 (5 with empty space cut
    /// off) times the node's references. That refuses the splits that
    /// mostly copy large primitives into all eight octants (each copy
    /// multiplies the references without sparing a test), which let a few
    /// large triangles fill tens of thousands of leaves.
    fn split(&mut self, p: &Pending) -> Option<Vec<Vec<u32>>> {
        let n = p.items.len();
        if n <= self.options.max_leaf || p.depth >= self.options.max_depth {
            return None;
        }
        let mut parts: Vec<Vec<u32>> = vec![Vec::new(); 8];
        let c = p.bounds.center();
        for &k in &p.items {
            let b = &self.boxes[k as usize].1;
            // The octants the box touches on each axis: low (bit clear),
            // high (bit set) or both; the same closed-box overlap as
            // `overlaps` against `octant(&p.bounds, i)`.
            let mut lo = [false; 3];
            let mut hi = [false; 3];
            for a in 0..3 {
                lo[a] = b.min[a] <= c[a] && b.max[a] >= p.bounds.min[a];
                hi[a] = b.max[a] >= c[a] && b.min[a] <= p.bounds.max[a];
            }
            for (i, part) in parts.iter_mut().enumerate() {
                let inside = (0..3).all(|a| if i >> a & 1 == 1 { hi[a] } else { lo[a] });
                if inside {
                    part.push(k);
                }
            }
        }
        let placed: u64 = parts.iter().map(|p| p.len() as u64).sum();
        let separates = parts.iter().any(|part| part.len() < n);
        let bonus = if parts.iter().any(Vec::is_empty) {
            1.0 - EMPTY_BONUS
        } else {
            1.0
        };
        let pays = TRAVERSAL_COST + 0.25 * bonus * (placed as f32) < n as f32;
        let grown = self.references + placed - n as u64;
        if separates && pays && grown <= self.budget {
            self.references = grown;
            Some(parts)
        } else {
            None
        }
    }

    /// Makes node `p` a leaf listing its primitives.
    fn leaf(&mut self, p: Pending) {
        self.leaves += 1;
        if p.items.is_empty() {
            self.empty_leaves += 1;
        }
        self.nodes[p.me] = Node {
            first: self.indices.len() as u32,
            count: p.items.len() as u32,
        };
        let boxes = &self.boxes;
        self.indices
            .extend(p.items.iter().map(|&k| boxes[k as usize].0));
    }
}

impl Octree {
    /// Builds an octree with the default [`OctreeOptions`].
    ///
    /// Fails only when there are more primitives than a `u32` can number.
    pub fn build(prims: &dyn Primitives) -> Result<Octree> {
        Octree::build_with(prims, &OctreeOptions::default())
    }

    /// Builds an octree with the given options; fails on invalid options or
    /// more primitives than a `u32` can number.
    pub fn build_with(prims: &dyn Primitives, options: &OctreeOptions) -> Result<Octree> {
        options.validate()?;
        let start = Instant::now();
        let prep = prepare(prims)?;
        let bounds = prep.bounds();
        let root = if bounds.is_empty() {
            Aabb {
                min: Vec3::ZERO,
                max: Vec3::ONE,
            }
        } else {
            let half = Vec3::splat((bounds.max - bounds.min).max_element() * 0.5);
            Aabb {
                min: bounds.center() - half,
                max: bounds.center() + half,
            }
            // Rounding of centre ± half may shave the scene's own box.
            .union(&bounds)
        };
        let n = prep.items.len() as u64;
        let mut b = Builder {
            options,
            boxes: prep.items,
            nodes: vec![Node { first: 0, count: 0 }],
            indices: Vec::new(),
            references: n,
            budget: (options.max_references_per_primitive as f64 * n as f64) as u64,
            max_depth: 0,
            leaves: 0,
            empty_leaves: 0,
        };
        b.build(root);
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
        Ok(Octree {
            root,
            nodes: b.nodes,
            indices: b.indices,
            scale: max_abs(&root),
            primitive_count: prims.len(),
            stats,
        })
    }

    /// Build time, memory, node counts and the depth reached.
    pub fn stats(&self) -> AccelStats {
        self.stats
    }

    /// The root cube.
    pub fn bounds(&self) -> Aabb {
        self.root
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
        self.visit(0, &self.root, t0, t1, &mut q, counter);
        q.best
    }

    /// Visits node `ni` with box `b`, which the ray crosses over `[t0, t1]`.
    fn visit<C: Counter>(
        &self,
        ni: usize,
        b: &Aabb,
        t0: f32,
        t1: f32,
        q: &mut Query<'_>,
        counter: &mut C,
    ) {
        counter.node();
        let node = self.nodes[ni];
        if node.count != INTERIOR {
            let first = node.first as usize;
            for &i in &self.indices[first..first + node.count as usize] {
                q.test(i, counter);
                if q.done() {
                    return;
                }
            }
            return;
        }
        // Find the mid-plane crossings inside (t0, t1) and the octant the
        // ray is in at t0.
        let c = b.center();
        let mut octant_bits = 0usize;
        let mut crossings = [(f32::INFINITY, 0usize); 3];
        let mut n = 0;
        for a in 0..3 {
            let o = q.slab.origin[a];
            if q.slab.parallel[a] {
                // On the plane counts as the high side; primitives touching
                // the plane are listed on both sides.
                if o >= c[a] {
                    octant_bits |= 1 << a;
                }
                continue;
            }
            let t = (c[a] - o) * q.slab.inv_dir[a];
            let high_at_t0 = if q.slab.inv_dir[a] > 0.0 {
                t <= t0
            } else {
                t > t0
            };
            if high_at_t0 {
                octant_bits |= 1 << a;
            }
            if t > t0 && t < t1 {
                crossings[n] = (t, a);
                n += 1;
            }
        }
        // Sort at most three crossings.
        let crossings = &mut crossings[..n];
        crossings.sort_unstable_by(|x, y| x.0.total_cmp(&y.0));
        // The last piece runs to t1 and flips nothing.
        let last = (t1, usize::MAX);
        let mut start = t0;
        for &(end, axis) in crossings.iter().chain(std::iter::once(&last)) {
            if q.finished_before(start) {
                return;
            }
            let child = node.first as usize + octant_bits;
            self.visit(child, &octant(b, octant_bits), start, end, q, counter);
            if q.done() {
                return;
            }
            if axis < 3 {
                octant_bits ^= 1 << axis;
            }
            start = end;
        }
    }
}

super::common::spatial_queries!(Octree, "nodes");
