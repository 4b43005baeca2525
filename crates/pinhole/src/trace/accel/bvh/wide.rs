//! The BVH's traversal layout: 8-wide nodes (Embree's BVH8) collapsed
//! from the binary SAH tree, and the leaves' triangles stored in leaf
//! order, four to a block, pre-arranged for the watertight test.
//!
//! Produced from the binary [`Node`] array and the primitive order by
//! [`Wide::collapse`] (after every build and refit); consumed by
//! `bvh::kernel`, which walks it with the machine's vector width.

use glam::Vec3;
use rayon::prelude::*;

use super::node::Node;
use crate::trace::accel::Primitives;

/// The flag of a child reference that names a leaf: the rest is
/// `first_block << LEAF_SHIFT | (blocks − 1)`, so a leaf is tested without
/// reading any node of its own. Without the flag a reference is a
/// [`Node8`] index.
pub const LEAF: u32 = 1 << 31;
/// Bits of a leaf reference that hold its block count minus one.
pub const LEAF_SHIFT: u32 = 4;
/// Most blocks in one leaf (the builder's leaves hold at most 64
/// primitives, 16 blocks).
pub const MAX_LEAF_BLOCKS: usize = 1 << LEAF_SHIFT;

/// One 8-wide node, 256 bytes (four cache lines): the children's boxes in
/// structure-of-arrays form, so one ray tests all eight with one vector
/// slab test per axis, and their references.
#[repr(C, align(64))]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Node8 {
    /// The children's smallest corners: `[axis][lane]` (NaN in unused lanes).
    pub min: [[f32; 8]; 3],
    /// The children's largest corners: `[axis][lane]`.
    pub max: [[f32; 8]; 3],
    /// Per lane: a [`Node8`] index, or [`LEAF`] and the leaf's blocks.
    pub child: [u32; 8],
    /// Bit `i` set when lane `i` holds a child (the first 1 to 8 do).
    pub lanes: u32,
    _pad: [u32; 7],
}

const _: () = assert!(std::mem::size_of::<Node8>() == 256);

impl Node8 {
    /// Byte-free float offset of `max` inside the node (the kernels index
    /// the node as 48 floats: `min` then `max`, 8 per axis).
    pub const MAX_OFFSET: usize = 24;
}

/// Four triangles of one leaf, their vertices as `[vertex][axis][lane]`,
/// so a ray picks its permuted axes of the watertight test by index and
/// tests four triangles in vector lanes. Unused lanes hold NaN vertices
/// (which every test misses); lanes of primitives that are not triangles
/// (spheres, instances) are flagged in `generic` and tested through their
/// [`Primitives`] set's `intersect_ids` / `occluded_ids`. Aligned to a
/// cache line, so a block is exactly three lines (at 16-byte alignment
/// half the blocks straddled a fourth).
#[repr(C, align(64))]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tri4 {
    /// Vertices `a`, `b`, `c`: `[vertex][axis][lane]`.
    pub v: [[[f32; 4]; 3]; 3],
    /// The primitive index of each lane (`u32::MAX` when unused).
    pub id: [u32; 4],
    /// Bit `i` set when lane `i` is a primitive other than a triangle.
    pub generic: u32,
    _pad: [u32; 3],
}

const _: () = assert!(std::mem::size_of::<Tri4>() == 192);

impl Tri4 {
    const EMPTY: Tri4 = Tri4 {
        v: [[[f32::NAN; 4]; 3]; 3],
        id: [u32::MAX; 4],
        generic: 0,
        _pad: [0; 3],
    };

    /// The vertices of lane `l`.
    #[inline]
    pub fn vertices(&self, l: usize) -> [Vec3; 3] {
        let v = |k: usize| Vec3::new(self.v[k][0][l], self.v[k][1][l], self.v[k][2][l]);
        [v(0), v(1), v(2)]
    }
}

/// The wide layout of one tree: nodes (root first) and leaf blocks.
#[derive(Clone, Debug, Default)]
pub struct Wide {
    /// The 8-wide nodes, root first (empty for an empty tree).
    pub nodes: Vec<Node8>,
    /// The leaves' triangles, in leaf order.
    pub tris: Vec<Tri4>,
    /// True when some lane is [`Tri4::generic`].
    pub has_generic: bool,
}

impl Wide {
    /// Collapses the binary tree (root first, as the builder writes it)
    /// over `indices` (the primitive of each leaf slot) into 8-wide nodes:
    /// each wide node takes its binary node's two children and, while it
    /// has fewer than eight, replaces the interior child of largest
    /// surface area by that child's two children (the usual SAH collapse).
    /// A binary root that is a leaf becomes one node with one lane.
    /// Empty (traversal then walks the binary nodes) when a leaf holds
    /// more than 64 primitives or the references would not fit in 31
    /// bits.
    pub fn collapse<P: Primitives + ?Sized>(nodes: &[Node], indices: &[u32], prims: &P) -> Wide {
        let Some(root) = nodes.first() else {
            return Wide::default();
        };
        let fits = nodes
            .iter()
            .all(|n| (n.count() as usize).div_ceil(4) <= MAX_LEAF_BLOCKS);
        if !fits || indices.len() / 4 + nodes.len() >= (LEAF >> LEAF_SHIFT) as usize {
            return Wide::default();
        }
        let mut ctx = Ctx {
            nodes,
            out: Vec::with_capacity(nodes.len() / 4 + 1),
            blocks: Vec::with_capacity(indices.len() / 2 + 1),
        };
        if root.is_leaf() {
            ctx.out.push(empty_node());
            let r = ctx.leaf(root);
            set_lane(&mut ctx.out[0], 0, root, r);
            ctx.out[0].lanes = 1;
        } else {
            ctx.collapse_into(0);
        }
        // The blocks' triangles, copied in parallel (each block reads its
        // own slots).
        let tris: Vec<Tri4> = ctx
            .blocks
            .par_iter()
            .map(|&(first, n)| {
                let mut b = Tri4::EMPTY;
                for (l, &i) in indices[first as usize..][..n as usize].iter().enumerate() {
                    b.id[l] = i;
                    match prims.triangle(i as usize) {
                        Some(tri) => {
                            for (k, v) in tri.iter().enumerate() {
                                for a in 0..3 {
                                    b.v[k][a][l] = v[a];
                                }
                            }
                        }
                        None => b.generic |= 1 << l,
                    }
                }
                b
            })
            .collect();
        Wide {
            nodes: ctx.out,
            has_generic: tris.par_iter().any(|b| b.generic != 0),
            tris,
        }
    }

    /// Bytes of the node and block arrays.
    pub fn memory_bytes(&self) -> usize {
        self.nodes.len() * std::mem::size_of::<Node8>()
            + self.tris.len() * std::mem::size_of::<Tri4>()
    }
}

fn empty_node() -> Node8 {
    Node8 {
        min: [[f32::NAN; 8]; 3],
        max: [[f32::NAN; 8]; 3],
        child: [0; 8],
        lanes: 0,
        _pad: [0; 7],
    }
}

fn set_lane(w: &mut Node8, lane: usize, n: &Node, child: u32) {
    for a in 0..3 {
        w.min[a][lane] = n.min[a];
        w.max[a][lane] = n.max[a];
    }
    w.child[lane] = child;
}

fn half_area(n: &Node) -> f32 {
    let d = (n.max - n.min).max(Vec3::ZERO);
    d.x * d.y + d.y * d.z + d.z * d.x
}

struct Ctx<'a> {
    nodes: &'a [Node],
    out: Vec<Node8>,
    /// Per leaf block: its first primitive slot and its count (1 to 4).
    blocks: Vec<(u32, u32)>,
}

impl Ctx<'_> {
    /// The (up to eight) binary nodes that become the lanes of the wide
    /// node of binary interior node `k`.
    fn kids(&self, k: usize) -> ([usize; 8], usize) {
        let nodes = self.nodes;
        let mut kids = [k + 1, nodes[k].second_child() as usize, 0, 0, 0, 0, 0, 0];
        let mut len = 2;
        while len < 8 {
            // The interior child with the largest area (ties: the first).
            let mut pick: Option<(usize, f32)> = None;
            for (i, &c) in kids[..len].iter().enumerate() {
                if !nodes[c].is_leaf() {
                    let a = half_area(&nodes[c]);
                    if pick.is_none_or(|(_, b)| a > b) {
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
        (kids, len)
    }

    /// Lays out the blocks of binary leaf `n`; returns its reference.
    fn leaf(&mut self, n: &Node) -> u32 {
        let first = self.blocks.len() as u32;
        let (slot, count) = (n.first(), n.count());
        for b in (0..count).step_by(4) {
            self.blocks.push((slot + b, (count - b).min(4)));
        }
        LEAF | first << LEAF_SHIFT | (count.div_ceil(4) - 1)
    }

    /// Writes the wide node of binary interior node `k` and its subtree;
    /// returns its index.
    fn collapse_into(&mut self, k: usize) -> u32 {
        let (kids, len) = self.kids(k);
        let me = self.out.len();
        self.out.push(empty_node());
        self.out[me].lanes = (1 << len) - 1;
        for (lane, &c) in kids[..len].iter().enumerate() {
            let n = self.nodes[c];
            let r = if n.is_leaf() {
                self.leaf(&n)
            } else {
                self.collapse_into(c)
            };
            set_lane(&mut self.out[me], lane, &n, r);
        }
        me as u32
    }
}
