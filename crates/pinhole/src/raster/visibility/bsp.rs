//! Binary space partitioning trees (notes: "Binary Space Partitioning
//! Trees"): internal nodes are the planes of the scene's polygons, and a
//! traversal that visits, at every node, the side away from the eye first,
//! then the node's own polygons, then the eye's side, lists the polygons
//! back to front for any viewpoint.
//!
//! Consumes the draw list once per scene ([`BspTree::build`]); produces a
//! [`DrawOrder`] per viewpoint ([`BspTree::order`]) in time linear in the
//! tree's polygons, with no depth buffer. Polygons a splitting plane cuts
//! are split in two (both halves keep the source triangle and gain the cut;
//! see the module docs of `visibility`).
//!
//! Splitter choice: at each node, up to [`CANDIDATES`] polygons spread over
//! the list are scored against up to [`SAMPLE`] others, `8 · splits +
//! |front − back|` (fewer splits first, then balance), and the best is
//! taken. Back-face culling is folded into the traversal: a polygon whose
//! plane faces away from the eye by a clear margin is skipped (nearly
//! edge-on ones are left to the front end's exact test).

use glam::{Vec3, Vec4};

use super::{
    check_pieces, classify_polygon, clearly_culled, eye_distance, eye_point, eye_side, split,
    DrawOrder, HalfSpace, Polygon, Side, VisibilityStats,
};
use crate::error::Result;
use crate::raster::settings::RasterView;
use crate::raster::CullMode;
use crate::scene::DrawList;

/// Splitter candidates scored per node.
pub const CANDIDATES: usize = 8;
/// Polygons each candidate is scored against.
pub const SAMPLE: usize = 64;

const NONE: u32 = u32::MAX;

#[derive(Clone, Debug)]
struct Node {
    /// The splitting plane (the plane of the node's polygons).
    plane: Vec4,
    /// The node's polygons are `polys[first..first + count]`.
    first: u32,
    count: u32,
    front: u32,
    back: u32,
    /// A sphere around the node's polygons, for the culling margin.
    center: Vec3,
    radius: f32,
}

#[derive(Clone, Copy, Debug)]
struct NodePolygon {
    source: u32,
    /// True when the polygon faces the way the node's plane does.
    same: bool,
    cut_first: u32,
    cut_len: u32,
}

/// A BSP tree over a set of a draw list's triangles, built once and
/// traversed from any eye.
#[derive(Clone, Debug, Default)]
pub struct BspTree {
    nodes: Vec<Node>,
    polys: Vec<NodePolygon>,
    cuts: Vec<HalfSpace>,
    splits: u64,
    input: u64,
}

impl BspTree {
    /// Bytes of the tree's arrays (capacities).
    pub fn memory_bytes(&self) -> usize {
        self.nodes.capacity() * std::mem::size_of::<Node>()
            + self.polys.capacity() * std::mem::size_of::<NodePolygon>()
            + self.cuts.capacity() * std::mem::size_of::<HalfSpace>()
    }

    /// Builds the tree of triangles `set` of `draw` (degenerate triangles,
    /// which cover no pixel, are left out). Errors with `Limits` when
    /// splitting would make more pieces than the rasterizer can index.
    pub fn build(draw: &DrawList, set: &[u32]) -> Result<BspTree> {
        let mut tree = BspTree::default();
        let polys: Vec<Polygon> = set
            .iter()
            .filter_map(|&t| Polygon::of_triangle(draw, t))
            .collect();
        tree.input = polys.len() as u64;
        let mut total = polys.len();
        // Work list: (parent, is front child, polygons). Iterative, because
        // a convex mesh makes a chain as deep as it has faces.
        let mut stack: Vec<(u32, bool, Vec<Polygon>)> = vec![(NONE, false, polys)];
        while let Some((parent, is_front, polys)) = stack.pop() {
            if polys.is_empty() {
                continue;
            }
            let (splitter, plane) = match choose_splitter(&polys) {
                Splitter::Polygon(i) => (i, polys[i].plane),
                Splitter::Free(plane) => (usize::MAX, plane),
            };
            let index = tree.nodes.len() as u32;
            if parent != NONE {
                let p = &mut tree.nodes[parent as usize];
                if is_front {
                    p.front = index;
                } else {
                    p.back = index;
                }
            }
            let (mut front, mut back, mut here) = (Vec::new(), Vec::new(), Vec::new());
            for (i, poly) in polys.into_iter().enumerate() {
                let side = if i == splitter {
                    Side::Coplanar
                } else {
                    classify_polygon(&poly.verts, plane)
                };
                match side {
                    Side::Coplanar => here.push(poly),
                    Side::Front => front.push(poly),
                    Side::Back => back.push(poly),
                    Side::Spanning => {
                        let (f, b) = split(&poly, plane);
                        tree.splits += 1;
                        total += 1;
                        front.push(f);
                        back.push(b);
                    }
                }
            }
            check_pieces(total)?;
            let (center, radius) = sphere(&here);
            tree.nodes.push(Node {
                plane,
                first: tree.polys.len() as u32,
                count: here.len() as u32,
                front: NONE,
                back: NONE,
                center,
                radius,
            });
            for poly in here {
                tree.polys.push(NodePolygon {
                    source: poly.source,
                    same: poly.plane.truncate().dot(plane.truncate()) > 0.0,
                    cut_first: tree.cuts.len() as u32,
                    cut_len: poly.cuts.len() as u32,
                });
                tree.cuts.extend_from_slice(&poly.cuts);
            }
            stack.push((index, false, back));
            stack.push((index, true, front));
        }
        Ok(tree)
    }

    /// Nodes of the tree.
    pub fn nodes(&self) -> usize {
        self.nodes.len()
    }

    /// Polygons stored in the tree (split pieces counted one by one).
    pub fn polygons(&self) -> usize {
        self.polys.len()
    }

    /// Polygons split during the build.
    pub fn splits(&self) -> u64 {
        self.splits
    }

    /// Lists the tree's polygons back to front as seen by `view` into `out`
    /// (one visit per node, one test per polygon), skipping clear back
    /// faces (or front faces) as `cull` says.
    pub fn order(&self, view: &RasterView, cull: CullMode, out: &mut DrawOrder) -> VisibilityStats {
        out.clear();
        let eye = eye_point(&view.clip_from_world);
        let mut back_faces = 0;
        enum Visit {
            Node(u32),
            Draw(u32, f64),
        }
        let mut stack = Vec::new();
        if !self.nodes.is_empty() {
            stack.push(Visit::Node(0));
        }
        while let Some(visit) = stack.pop() {
            match visit {
                Visit::Node(i) => {
                    let node = &self.nodes[i as usize];
                    let e = eye_side(node.plane, eye);
                    // Far side first: pushed last onto the stack.
                    let (near, far) = if e > 0.0 {
                        (node.front, node.back)
                    } else {
                        (node.back, node.front)
                    };
                    if near != NONE {
                        stack.push(Visit::Node(near));
                    }
                    stack.push(Visit::Draw(i, e));
                    if far != NONE {
                        stack.push(Visit::Node(far));
                    }
                }
                Visit::Draw(i, e) => {
                    let node = &self.nodes[i as usize];
                    let distance = eye_distance(eye, node.center, node.radius);
                    let polys =
                        &self.polys[node.first as usize..(node.first + node.count) as usize];
                    for p in polys {
                        let facing = if p.same { e } else { -e };
                        if clearly_culled(cull, facing, distance) {
                            back_faces += 1;
                            continue;
                        }
                        let cuts =
                            &self.cuts[p.cut_first as usize..(p.cut_first + p.cut_len) as usize];
                        out.push(p.source, cuts);
                    }
                }
            }
        }
        VisibilityStats {
            polygons: self.input,
            pieces: out.len() as u64,
            splits: self.splits,
            nodes: self.nodes.len() as u64,
            tree_polygons: self.polys.len() as u64,
            back_faces,
            ..VisibilityStats::default()
        }
    }
}

/// The opaque and the transparent triangles of a draw list, each in its
/// own tree (transparent surfaces are composited after the opaque ones).
#[derive(Clone, Debug, Default)]
pub struct BspScene {
    /// The tree of the opaque triangles.
    pub opaque: BspTree,
    /// The tree of the transparent triangles.
    pub transparent: BspTree,
}

impl BspScene {
    /// Builds both trees of `draw`.
    pub fn build(draw: &DrawList) -> Result<BspScene> {
        let (opaque, transparent) = super::partition(draw);
        Ok(BspScene {
            opaque: BspTree::build(draw, &opaque)?,
            transparent: BspTree::build(draw, &transparent)?,
        })
    }
}

enum Splitter {
    /// The plane of this polygon.
    Polygon(usize),
    /// A plane of no polygon.
    Free(Vec4),
}

/// Below this many polygons a node always splits by a polygon's plane.
pub const FREE_SPLIT_MIN: usize = 256;

fn choose_splitter(polys: &[Polygon]) -> Splitter {
    if polys.len() <= 2 {
        return Splitter::Polygon(0);
    }
    let stride = |n: usize, k: usize| (n / k).max(1);
    let cand_step = stride(polys.len(), CANDIDATES);
    let sample_step = stride(polys.len(), SAMPLE);
    let mut best = (u64::MAX, 0);
    let mut one_sided = true;
    for c in (0..polys.len()).step_by(cand_step).take(CANDIDATES) {
        let plane = polys[c].plane;
        let (mut splits, mut front, mut back) = (0u64, 0i64, 0i64);
        for (i, p) in polys.iter().enumerate().step_by(sample_step).take(SAMPLE) {
            if i == c {
                continue;
            }
            match classify_polygon(&p.verts, plane) {
                Side::Spanning => splits += 1,
                Side::Front => front += 1,
                Side::Back => back += 1,
                Side::Coplanar => {}
            }
        }
        one_sided &= splits == 0 && (front == 0 || back == 0);
        let score = 8 * splits + (front - back).unsigned_abs();
        if score < best.0 {
            best = (score, c);
        }
    }
    // Every candidate leaves all the others on one side: the set is (close
    // to) convex, and polygon planes would make a chain as deep as the set
    // is large (a quadratic build). Halve it by a plane of no polygon
    // instead: across the longest extent, through the median centroid.
    if one_sided && polys.len() > FREE_SPLIT_MIN {
        if let Some(plane) = median_plane(polys) {
            return Splitter::Free(plane);
        }
    }
    Splitter::Polygon(best.1)
}

fn median_plane(polys: &[Polygon]) -> Option<Vec4> {
    let centroids: Vec<Vec3> = polys.iter().map(Polygon::centroid).collect();
    let lo = centroids.iter().copied().fold(Vec3::INFINITY, Vec3::min);
    let hi = centroids
        .iter()
        .copied()
        .fold(Vec3::NEG_INFINITY, Vec3::max);
    let extent = hi - lo;
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    if extent[axis] <= 1e-6 * (lo.abs().max_element() + hi.abs().max_element()) {
        return None;
    }
    let mut coords: Vec<f32> = centroids.iter().map(|c| c[axis]).collect();
    let mid = coords.len() / 2;
    let (_, &mut m, _) = coords.select_nth_unstable_by(mid, f32::total_cmp);
    let mut n = Vec3::ZERO;
    n[axis] = 1.0;
    Some(n.extend(-m))
}

fn sphere(polys: &[Polygon]) -> (Vec3, f32) {
    let (mut sum, mut n) = (Vec3::ZERO, 0);
    for p in polys {
        for &v in &p.verts {
            sum += v;
            n += 1;
        }
    }
    let c = sum / n.max(1) as f32;
    let r = polys
        .iter()
        .flat_map(|p| p.verts.iter())
        .map(|v| v.distance(c))
        .fold(0.0, f32::max);
    (c, r)
}
