//! Bounding volume hierarchy (notes, "Acceleration Techniques", 4) BVH
//! Tree: "use bounding volumes on various objects to construct tree"; "if
//! two BVs overlap, we go through both child nodes"; "creation is very
//! fast, so this is often used with movable objects").
//!
//! Consumes a [`Primitives`] set; produces closest hits and occlusion
//! answers through [`Accel`], plus build and traversal statistics.
//! Parts that know nothing of each other's insides: [`build`] (binned
//! SAH, parallel from the root) chooses the tree, [`node`] lays it out in
//! 32-byte binary nodes, [`wide`] collapses those into 8-wide nodes with
//! the leaves' triangles in leaf order, `kernel` walks the wide layout
//! with the instruction set [`isa::active`](crate::math::isa::active)
//! names, [`traverse`] walks the binary nodes (counted queries);
//! `trace::packet` walks the binary nodes with packets of rays.
//!
//! For moving geometry the notes recreate the tree every frame:
//! [`Bvh::rebuild`] does that with [`BuildOptions::FAST`], and
//! [`Bvh::refit`] keeps the topology and only recomputes the bounds
//! (cheaper still, and fine while the motion is small).

pub mod build;
mod kernel;
pub mod node;
pub mod traverse;
pub mod wide;

use std::time::{Duration, Instant};

use rayon::prelude::*;

pub use build::BuildOptions;
pub use node::Node;
pub use traverse::{Counter, TraversalCounters};
pub use wide::{Node8, Tri4, Wide};

use super::{Accel, Primitives};
use crate::error::{Error, Result};
use crate::geometry::Aabb;
use crate::trace::intersect::PreparedRay;
use crate::trace::{Hit, Ray};

/// Facts about a built BVH.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BvhStats {
    /// Wall-clock time of the last build, rebuild or refit.
    pub build_time: Duration,
    /// Primitives indexed.
    pub primitives: usize,
    /// Nodes (interior and leaves).
    pub nodes: usize,
    /// Leaves.
    pub leaves: usize,
    /// Depth of the deepest leaf (the root is depth 0).
    pub max_depth: usize,
    /// Bytes of the node arrays (binary and 8-wide), the leaf triangle
    /// blocks and the primitive order.
    pub memory_bytes: usize,
    /// The SAH cost of the tree: expected traversal steps plus primitive
    /// tests of a random ray that hits the root, with the build's costs.
    pub sah_cost: f32,
}

/// A BVH over a primitive set: the node array (root first, depth-first,
/// the first child right after its parent) and the primitive index of each
/// leaf slot ("primitives reordered into leaf order").
#[derive(Clone, Debug, Default)]
pub struct Bvh {
    nodes: Vec<Node>,
    /// The traversal layout, collapsed from `nodes` (empty only past its
    /// limits: the binary walk handles that).
    wide: Wide,
    indices: Vec<u32>,
    options: BuildOptions,
    stats: BvhStats,
}

impl Bvh {
    /// Builds over `prims` with [`BuildOptions::QUALITY`].
    pub fn build<P: Primitives + ?Sized>(prims: &P) -> Bvh {
        Self::build_with(prims, &BuildOptions::QUALITY)
    }

    /// Builds over `prims` with `options`.
    pub fn build_with<P: Primitives + ?Sized>(prims: &P, options: &BuildOptions) -> Bvh {
        let start = Instant::now();
        let (nodes, indices) = build::build(prims, options);
        let wide = Wide::collapse(&nodes, &indices, prims);
        let mut bvh = Bvh {
            nodes,
            wide,
            indices,
            options: *options,
            stats: BvhStats::default(),
        };
        bvh.update_stats(start.elapsed());
        bvh
    }

    /// Builds a new tree over (moved) `prims` with [`BuildOptions::FAST`]:
    /// the notes' "recreate tree every frame".
    pub fn rebuild<P: Primitives + ?Sized>(&mut self, prims: &P) {
        *self = Self::build_with(prims, &BuildOptions::FAST);
    }

    /// Recomputes every node's bounds bottom-up for primitives that moved,
    /// keeping the topology: leaves take the union of their primitives'
    /// bounds, interior nodes the union of their children's. Results stay
    /// exact (culling is conservative); only speed degrades as the tree
    /// fits the motion worse. Fails with [`Error::InvalidParameter`] when
    /// `prims` does not have the count the tree was built over.
    pub fn refit<P: Primitives + ?Sized>(&mut self, prims: &P) -> Result<()> {
        if prims.len() != self.indices.len() {
            return Err(Error::invalid(format!(
                "refit over {} primitives of a BVH built over {}",
                prims.len(),
                self.indices.len()
            )));
        }
        let start = Instant::now();
        // Primitive bounds in leaf order, in parallel.
        let bounds: Vec<Aabb> = self
            .indices
            .par_iter()
            .map(|&i| prims.bounds(i as usize))
            .collect();
        // Children come after their parents, so a reverse sweep sees both
        // children of a node before the node itself.
        for k in (0..self.nodes.len()).rev() {
            let n = self.nodes[k];
            let b = if n.is_leaf() {
                let first = n.first() as usize;
                bounds[first..first + n.count() as usize]
                    .iter()
                    .fold(Aabb::EMPTY, |acc, b| acc.union(b))
            } else {
                self.nodes[k + 1]
                    .bounds()
                    .union(&self.nodes[n.second_child() as usize].bounds())
            };
            self.nodes[k].set_bounds(b);
        }
        self.wide = Wide::collapse(&self.nodes, &self.indices, prims);
        self.update_stats(start.elapsed());
        Ok(())
    }

    /// Facts about the tree and its last build.
    pub fn stats(&self) -> &BvhStats {
        &self.stats
    }

    /// The options the tree was built with.
    pub fn options(&self) -> &BuildOptions {
        &self.options
    }

    /// The node array, root first (empty for no primitives).
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    /// The primitive index of each leaf slot.
    pub fn indices(&self) -> &[u32] {
        &self.indices
    }

    /// The 8-wide traversal layout.
    pub fn wide(&self) -> &Wide {
        &self.wide
    }

    /// The closest hit with `t_min < t ≤ t_max`, generic over the
    /// primitive set (the per-leaf test is inlined for concrete types).
    #[inline]
    pub fn intersect_with<P: Primitives + ?Sized>(
        &self,
        prims: &P,
        ray: &Ray,
        t_min: f32,
        t_max: f32,
    ) -> Option<Hit> {
        self.intersect_prepared(prims, &PreparedRay::new(ray), t_min, t_max)
    }

    /// [`Bvh::intersect_with`] for a ray already prepared (packets fall
    /// back to it for rays that do not travel together).
    #[inline]
    pub fn intersect_prepared<P: Primitives + ?Sized>(
        &self,
        prims: &P,
        ray: &PreparedRay,
        t_min: f32,
        t_max: f32,
    ) -> Option<Hit> {
        if self.wide.nodes.is_empty() {
            return traverse::closest(
                &self.nodes,
                &self.indices,
                prims,
                ray,
                t_min,
                t_max,
                &mut (),
            );
        }
        kernel::closest(&self.wide, prims, ray, t_min, t_max)
    }

    /// The closest hits of coherent rays (a pixel tile, say) with
    /// `t_min < t ≤ t_max`, into `out` (paired in order). With the 8-wide
    /// layout each ray walks it alone, which measured faster than the
    /// binary packets (`docs/PERFORMANCE.md`); without it the rays go
    /// through [`crate::trace::packet::intersect_packet`]. Either way the
    /// hits equal [`Bvh::intersect_with`]'s, bit for bit.
    pub fn intersect_coherent<P: Primitives + ?Sized>(
        &self,
        prims: &P,
        rays: &[Ray],
        t_min: f32,
        t_max: f32,
        out: &mut [Option<Hit>],
    ) {
        if self.wide.nodes.is_empty() {
            crate::trace::packet::intersect_packet(self, prims, rays, t_min, t_max, out);
            return;
        }
        for (r, o) in rays.iter().zip(out.iter_mut()) {
            *o = kernel::closest(&self.wide, prims, &PreparedRay::new(r), t_min, t_max);
        }
    }

    /// True when anything is hit with `t_min < t ≤ t_max`, generic over
    /// the primitive set.
    #[inline]
    pub fn occluded_with<P: Primitives + ?Sized>(
        &self,
        prims: &P,
        ray: &Ray,
        t_min: f32,
        t_max: f32,
    ) -> bool {
        let pr = PreparedRay::new(ray);
        if self.wide.nodes.is_empty() {
            return traverse::occluded(
                &self.nodes,
                &self.indices,
                prims,
                &pr,
                t_min,
                t_max,
                &mut (),
            );
        }
        kernel::occluded(&self.wide, prims, &pr, t_min, t_max)
    }

    /// [`Bvh::intersect_with`] that also adds its work to `counters`.
    pub fn intersect_counted<P: Primitives + ?Sized>(
        &self,
        prims: &P,
        ray: &Ray,
        t_min: f32,
        t_max: f32,
        counters: &mut TraversalCounters,
    ) -> Option<Hit> {
        counters.rays += 1;
        let pr = PreparedRay::new(ray);
        traverse::closest(
            &self.nodes,
            &self.indices,
            prims,
            &pr,
            t_min,
            t_max,
            counters,
        )
    }

    /// [`Bvh::occluded_with`] that also adds its work to `counters`.
    pub fn occluded_counted<P: Primitives + ?Sized>(
        &self,
        prims: &P,
        ray: &Ray,
        t_min: f32,
        t_max: f32,
        counters: &mut TraversalCounters,
    ) -> bool {
        counters.rays += 1;
        let pr = PreparedRay::new(ray);
        traverse::occluded(
            &self.nodes,
            &self.indices,
            prims,
            &pr,
            t_min,
            t_max,
            counters,
        )
    }

    fn update_stats(&mut self, build_time: Duration) {
        let mut s = BvhStats {
            build_time,
            primitives: self.indices.len(),
            nodes: self.nodes.len(),
            memory_bytes: self.nodes.len() * std::mem::size_of::<Node>()
                + self.wide.memory_bytes()
                + self.indices.len() * std::mem::size_of::<u32>(),
            ..BvhStats::default()
        };
        if let Some(root) = self.nodes.first() {
            let root_area = half_area(&root.bounds());
            let mut cost = 0.0f64;
            // (node, depth) walk; the depth is bounded, so is the stack.
            let mut stack = vec![(0usize, 0usize)];
            while let Some((k, d)) = stack.pop() {
                let n = &self.nodes[k];
                let p = if root_area > 0.0 {
                    f64::from(half_area(&n.bounds()) / root_area)
                } else {
                    1.0
                };
                s.max_depth = s.max_depth.max(d);
                if n.is_leaf() {
                    s.leaves += 1;
                    cost += p * f64::from(n.count());
                } else {
                    cost += p * f64::from(self.options.traversal_cost);
                    stack.push((k + 1, d + 1));
                    stack.push((n.second_child() as usize, d + 1));
                }
            }
            s.sah_cost = cost as f32;
        }
        self.stats = s;
    }
}

fn half_area(b: &Aabb) -> f32 {
    let d = (b.max - b.min).max(glam::Vec3::ZERO);
    d.x * d.y + d.y * d.z + d.z * d.x
}

impl Accel for Bvh {
    fn intersect(&self, prims: &dyn Primitives, ray: &Ray, t_min: f32, t_max: f32) -> Option<Hit> {
        self.intersect_with(prims, ray, t_min, t_max)
    }

    fn occluded(&self, prims: &dyn Primitives, ray: &Ray, t_min: f32, t_max: f32) -> bool {
        self.occluded_with(prims, ray, t_min, t_max)
    }
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::*;
    use crate::geometry::procedural::{torus, uv_sphere};
    use crate::trace::accel::brute::BruteForce;
    use crate::trace::triangles::TriangleMesh;

    #[test]
    fn empty_and_single() {
        let m = crate::trace::triangles::TriangleSoup::default();
        let bvh = Bvh::build(&m);
        let r = Ray::new(Vec3::ZERO, Vec3::Z);
        assert!(bvh.intersect_with(&m, &r, 0.0, f32::INFINITY).is_none());
        assert!(!bvh.occluded_with(&m, &r, 0.0, f32::INFINITY));
        let one = crate::trace::triangles::TriangleSoup::new(vec![[
            Vec3::new(-1.0, -1.0, 2.0),
            Vec3::new(1.0, -1.0, 2.0),
            Vec3::new(0.0, 1.0, 2.0),
        ]])
        .unwrap();
        let bvh = Bvh::build(&one);
        assert_eq!(bvh.stats().nodes, 1);
        let h = bvh.intersect_with(&one, &r, 0.0, f32::INFINITY).unwrap();
        assert_eq!((h.t, h.primitive), (2.0, 0));
    }

    #[test]
    fn tree_is_well_formed_and_deterministic_across_thread_counts() {
        let m = torus(1.0, 0.3, 400, 100).unwrap(); // 80k: the root bins in parallel
        let mesh = TriangleMesh::new(&m.positions, &m.triangles).unwrap();
        let bvh = Bvh::build(&mesh);
        let s = *bvh.stats();
        assert_eq!(s.primitives, mesh.len());
        assert!(s.max_depth < traverse::STACK);
        // Every primitive in exactly one leaf; children inside parents.
        let mut seen = vec![0u32; mesh.len()];
        for (k, n) in bvh.nodes().iter().enumerate() {
            if n.is_leaf() {
                assert!(n.count() as usize <= BuildOptions::QUALITY.max_leaf);
                for &i in &bvh.indices()[n.first() as usize..][..n.count() as usize] {
                    seen[i as usize] += 1;
                    let b = mesh.bounds(i as usize);
                    assert!(b.min.cmpge(n.min).all() && b.max.cmple(n.max).all());
                }
            } else {
                for c in [k + 1, n.second_child() as usize] {
                    assert!(c > k);
                    let cb = bvh.nodes()[c];
                    assert!(cb.min.cmpge(n.min).all() && cb.max.cmple(n.max).all());
                }
            }
        }
        assert!(seen.iter().all(|&c| c == 1));
        // The 8-wide layout reaches every binary leaf exactly once, with
        // the binary boxes in its lanes and the leaf's triangles in order.
        let (mut leaves, mut todo) = (0, vec![0u32]);
        let wide = bvh.wide();
        let mut slot_of = vec![0u32; mesh.len()];
        for (slot, &i) in bvh.indices().iter().enumerate() {
            slot_of[i as usize] = slot as u32;
        }
        let leaf_at: std::collections::HashMap<u32, &Node> = bvh
            .nodes()
            .iter()
            .filter(|n| n.is_leaf())
            .map(|n| (n.first(), n))
            .collect();
        while let Some(w) = todo.pop() {
            let w = &wide.nodes[w as usize];
            assert!(w.lanes.count_ones() >= 2);
            for l in (0..8).filter(|l| w.lanes >> l & 1 == 1) {
                let c = w.child[l];
                if c & wide::LEAF != 0 {
                    let first = ((c & !wide::LEAF) >> wide::LEAF_SHIFT) as usize;
                    let blocks = (c & 15) as usize + 1;
                    let ids: Vec<u32> = wide.tris[first..first + blocks]
                        .iter()
                        .flat_map(|b| b.id)
                        .filter(|&i| i != u32::MAX)
                        .collect();
                    let n = leaf_at[&slot_of[ids[0] as usize]];
                    assert_eq!(
                        bvh.indices()[n.first() as usize..][..n.count() as usize],
                        ids[..]
                    );
                    assert_eq!([w.min[0][l], w.max[2][l]], [n.min.x, n.max.z]);
                    for b in &wide.tris[first..first + blocks] {
                        for (k, &i) in b.id.iter().enumerate().filter(|(_, &i)| i != u32::MAX) {
                            assert_eq!(b.vertices(k), mesh.vertices(i as usize));
                        }
                    }
                    leaves += 1;
                } else {
                    todo.push(c);
                }
            }
        }
        assert_eq!(leaves, s.leaves);
        for threads in [1, 2, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let other = pool.install(|| Bvh::build(&mesh));
            assert_eq!(other.nodes(), bvh.nodes(), "{threads} threads");
            assert_eq!(other.indices(), bvh.indices());
        }
    }

    #[test]
    fn counters_count_and_prune() {
        let m = uv_sphere(1.0, 128, 64).unwrap();
        let mesh = TriangleMesh::new(&m.positions, &m.triangles).unwrap();
        let bvh = Bvh::build(&mesh);
        let mut c = TraversalCounters::default();
        let r = Ray::new(Vec3::new(0.1, 0.2, 5.0), Vec3::NEG_Z);
        let h = bvh.intersect_counted(&mesh, &r, 0.0, f32::INFINITY, &mut c);
        assert_eq!(h, BruteForce::closest(&mesh, &r, 0.0, f32::INFINITY));
        assert_eq!(c.rays, 1);
        assert!(c.nodes_visited > 0 && c.primitives_tested > 0);
        // Pruning: far fewer tests than brute force's 16 000.
        assert!(c.primitives_tested < 200, "{c:?}");
    }

    #[test]
    fn refit_rejects_a_different_count() {
        let m = uv_sphere(1.0, 8, 4).unwrap();
        let mesh = TriangleMesh::new(&m.positions, &m.triangles).unwrap();
        let mut bvh = Bvh::build(&mesh);
        let fewer = TriangleMesh::new(&m.positions, &m.triangles[1..]).unwrap();
        assert!(bvh.refit(&fewer).is_err());
        assert!(bvh.refit(&mesh).is_ok());
    }
}
