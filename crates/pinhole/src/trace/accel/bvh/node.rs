//! The BVH's node layout: 32-byte nodes in one depth-first array.
//!
//! Produced by `bvh::build` (and rewritten in place by `Bvh::refit`);
//! consumed by `bvh::traverse`, `bvh::wide` (which collapses it into the
//! 8-wide traversal layout) and `trace::packet`. The builder knows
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
