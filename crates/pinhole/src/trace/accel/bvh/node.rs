//! The BVH's node layout: 32-byte nodes in one depth-first array.
//!
//! Produced by `bvh::build` (and rewritten in place by `Bvh::refit`);
//! consumed by `bvh::traverse` and `trace::packet`. The builder knows
//! nothing of this layout beyond these constructors, and traversal nothing
//! of how the tree was chosen.

use glam::Vec3;

use crate::geometry::Aabb;

/// The flag in [`Node`]'s `meta` word that marks an interior node.
const INTERIOR: u32 = 1 << 31;

/// One BVH node, 32 bytes (two per 64-byte cache line): the bounds, and
/// either the primitive range of a leaf or the second child and split axis
/// of an interior node. The first child of an interior node is the next
/// node in the array (depth-first order), so it needs no index.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Node {
    /// The smallest corner of the node's bounds.
    pub min: Vec3,
    /// Leaf: index of the first primitive slot; interior: index of the
    /// second child.
    offset: u32,
    /// The largest corner of the node's bounds.
    pub max: Vec3,
    /// Leaf: the primitive count (≥ 1); interior: `INTERIOR | axis`.
    meta: u32,
}

const _: () = assert!(std::mem::size_of::<Node>() == 32);

impl Node {
    /// A leaf over primitive slots `first .. first + count` (`count ≥ 1`,
    /// below 2³¹).
    #[inline]
    pub fn leaf(bounds: Aabb, first: u32, count: u32) -> Node {
        debug_assert!((1..INTERIOR).contains(&count));
        Node {
            min: bounds.min,
            offset: first,
            max: bounds.max,
            meta: count,
        }
    }

    /// An interior node split along `axis` (0, 1, 2) whose second child is
    /// node `second` (the first child is the node right after it).
    #[inline]
    pub fn interior(bounds: Aabb, second: u32, axis: u32) -> Node {
        debug_assert!(axis < 3);
        Node {
            min: bounds.min,
            offset: second,
            max: bounds.max,
            meta: INTERIOR | axis,
        }
    }

    /// True for a leaf.
    #[inline(always)]
    pub fn is_leaf(&self) -> bool {
        self.meta & INTERIOR == 0
    }

    /// A leaf's primitive count (0 for an interior node).
    #[inline(always)]
    pub fn count(&self) -> u32 {
        if self.is_leaf() {
            self.meta
        } else {
            0
        }
    }

    /// A leaf's first primitive slot.
    #[inline(always)]
    pub fn first(&self) -> u32 {
        self.offset
    }

    /// An interior node's second child.
    #[inline(always)]
    pub fn second_child(&self) -> u32 {
        self.offset
    }

    /// An interior node's split axis.
    #[inline(always)]
    pub fn axis(&self) -> usize {
        (self.meta & 3) as usize
    }

    /// The node's bounds.
    #[inline]
    pub fn bounds(&self) -> Aabb {
        Aabb {
            min: self.min,
            max: self.max,
        }
    }

    /// Replaces the node's bounds (refitting keeps the topology).
    #[inline]
    pub fn set_bounds(&mut self, b: Aabb) {
        self.min = b.min;
        self.max = b.max;
    }

    /// Moves an interior node's second-child index by `delta` (used when
    /// subtrees built apart are concatenated).
    #[inline]
    pub(super) fn shift(&mut self, delta: u32) {
        if !self.is_leaf() {
            self.offset += delta;
        }
    }
}

/// The traversal layout: a 4-wide node (Embree's BVH4) made by collapsing
/// the binary tree, 128 bytes (two cache lines) holding the boxes of up to
/// four children in structure-of-arrays form, so one ray tests all four
/// with one SIMD slab test per axis and reads a child's box from its
/// parent. Derived from the [`Node`] array after every build and refit;
/// read only by `bvh::traverse`.
#[repr(C, align(64))]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Node4 {
    /// The children's smallest corners: `[axis][lane]`.
    pub min: [[f32; 4]; 3],
    /// The children's largest corners: `[axis][lane]`.
    pub max: [[f32; 4]; 3],
    /// Per lane: a `Node4` index (interior child) or the first primitive
    /// slot (leaf child), so a leaf is tested without reading its node.
    pub child: [u32; 4],
    /// Per lane: 0 for an interior child, else the leaf's primitive count
    /// (leaves hold at most 64).
    pub count: [u8; 4],
    /// Bit `i` set when lane `i` holds a child (the first 2 to 4 do).
    pub lanes: u32,
    _pad: [u32; 2],
}

const _: () = assert!(std::mem::size_of::<Node4>() == 128);

/// Collapses the binary tree (root first, as the builder writes it) into
/// [`Node4`]s, root first: each wide node takes its binary node's two
/// children and, while it has fewer than four, replaces the interior child
/// of largest surface area by that child's two children (the usual SAH
/// collapse). Empty when the binary root is a leaf (nothing to collapse),
/// when a leaf holds more than 255 primitives (the builder makes at most
/// 64), or when there would be 2²⁹ `Node4`s or more (traversal names a
/// leaf by its parent and lane in 31 bits); traversal then walks the
/// binary nodes.
pub fn collapse(nodes: &[Node]) -> Vec<Node4> {
    let mut out = Vec::with_capacity(nodes.len() / 2 + 1);
    let small_leaves = nodes.iter().all(|n| n.count() <= u32::from(u8::MAX));
    if nodes.first().is_some_and(|n| !n.is_leaf()) && small_leaves {
        collapse_into(nodes, 0, &mut out);
    }
    if out.len() >= 1 << 29 {
        out.clear();
    }
    out
}

fn half_area(n: &Node) -> f32 {
    let d = (n.max - n.min).max(Vec3::ZERO);
    d.x * d.y + d.y * d.z + d.z * d.x
}

/// Writes the wide node of binary interior node `k` and its subtree;
/// returns its index.
fn collapse_into(nodes: &[Node], k: usize, out: &mut Vec<Node4>) -> u32 {
    let mut kids = [k + 1, nodes[k].second_child() as usize, 0, 0];
    let mut len = 2;
    while len < 4 {
        // The interior child with the largest area (ties: the first).
        let mut pick: Option<(usize, f32)> = None;
        for (i, &c) in kids[..len].iter().enumerate() {
            if !nodes[c].is_leaf() {
                let a = half_area(&nodes[c]);
                if pick.map_or(true, |(_, b)| a > b) {
                    pick = Some((i, a));
                }
            }
        }
        let Some((i, _)) = pick else { break };
        let c = kids[i];
        kids[i] = c + 1;
        kids.copy_within(i + 1..len, i + 2);
        kids[i + 1] = nodes[c].second_child() as usize;
        len += 1;
    }
    let me = out.len();
    out.push(Node4 {
        min: [[f32::NAN; 4]; 3],
        max: [[f32::NAN; 4]; 3],
        child: [0; 4],
        count: [0; 4],
        lanes: (1 << len) - 1,
        _pad: [0; 2],
    });
    for (lane, &c) in kids[..len].iter().enumerate() {
        let n = &nodes[c];
        let (child, count) = if n.is_leaf() {
            (n.first(), n.count() as u8)
        } else {
            (collapse_into(nodes, c, out), 0)
        };
        let w = &mut out[me];
        for a in 0..3 {
            w.min[a][lane] = n.min[a];
            w.max[a][lane] = n.max[a];
        }
        w.child[lane] = child;
        w.count[lane] = count;
    }
    me as u32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn leaf_and_interior_round_trip() {
        let b = Aabb {
            min: Vec3::ZERO,
            max: Vec3::ONE,
        };
        let l = Node::leaf(b, 7, 3);
        assert!(l.is_leaf() && l.first() == 7 && l.count() == 3 && l.bounds() == b);
        let mut n = Node::interior(b, 12, 2);
        assert!(!n.is_leaf() && n.second_child() == 12 && n.axis() == 2 && n.count() == 0);
        n.shift(5);
        assert_eq!(n.second_child(), 17);
    }
}
