//! The list-priority algorithm of Newell, Newell and Sancha (notes: "List
//! Priority algorithms … when back to front ordering cannot be done, we
//! split"): sort by farthest depth, then prove each polygon P at the head
//! of the list may be drawn before every polygon Q whose depth extent
//! overlaps it, by the first of these tests that passes:
//!
//! 1. the x extents of P and Q on screen do not overlap;
//! 2. the y extents do not overlap;
//! 3. P lies wholly on the far side of Q's plane (away from the eye);
//! 4. Q lies wholly on the eye's side of P's plane;
//! 5. the projections of P and Q do not overlap (separating axes).
//!
//! When all fail and Q may be drawn before P (Q behind P's plane, or P in
//! front of Q's plane), Q moves to the head of the list and is marked; a
//! marked Q that must move again reveals a cycle, and when neither order
//! holds the polygons interpenetrate: then one polygon is split by the
//! other's plane (or, in a cycle where neither plane cuts the other, by a
//! plane of another member of the cycle, or in half) and the pieces go back
//! into the list.
//!
//! Consumes the draw list and the view; produces a [`DrawOrder`] for one
//! viewpoint. Polygons are first clipped to the near plane (so every vertex
//! has a screen position); that clip adds no cut, since the front end clips
//! there anyway.

use glam::{DMat4, DVec2, DVec4, Vec3, Vec4};

use super::{
    check_pieces, classify_polygon, clearly_culled, epsilon, eye_distance, eye_point, eye_side,
    split, window_from_world, DrawOrder, Polygon, Side, VisibilityStats,
};
use crate::error::Result;
use crate::raster::clip::outcode;
use crate::raster::settings::RasterView;
use crate::raster::setup::WindowMap;
use crate::raster::CullMode;
use crate::scene::DrawList;

/// Screen-space tolerance of the extent and overlap tests, in pixels:
/// polygons that share an edge touch without overlapping.
const SCREEN_TOLERANCE: f64 = 1e-3;

struct Item {
    poly: Polygon,
    /// Window x, y, z of the vertices.
    win: Vec<DVec4>,
    lo: DVec4,
    hi: DVec4,
    /// The sign of the eye's side of the polygon's plane (0 when edge-on).
    eye_sign: f32,
    marked: bool,
}

struct Newell {
    items: Vec<Item>,
    window_from_world: DMat4,
    eye: DVec4,
}

impl Newell {
    fn add(&mut self, poly: Polygon) -> usize {
        let win: Vec<DVec4> = poly
            .verts
            .iter()
            .map(|v| {
                let h = self.window_from_world * v.as_dvec3().extend(1.0);
                (h / h.w).truncate().extend(0.0)
            })
            .collect();
        let lo = win.iter().copied().fold(DVec4::INFINITY, DVec4::min);
        let hi = win.iter().copied().fold(DVec4::NEG_INFINITY, DVec4::max);
        let e = eye_side(poly.plane, self.eye);
        self.items.push(Item {
            poly,
            win,
            lo,
            hi,
            eye_sign: if e > 0.0 {
                1.0
            } else if e < 0.0 {
                -1.0
            } else {
                0.0
            },
            marked: false,
        });
        self.items.len() - 1
    }

    /// All of `a` on the far side of `b`'s plane.
    fn behind(&self, a: usize, b: usize) -> bool {
        let (a, b) = (&self.items[a], &self.items[b]);
        let eps = epsilon(&a.poly.verts, b.poly.plane);
        a.poly
            .verts
            .iter()
            .all(|&v| super::distance(b.poly.plane, v) * b.eye_sign <= eps)
    }

    /// All of `a` on the eye's side of `b`'s plane.
    fn in_front(&self, a: usize, b: usize) -> bool {
        let (a, b) = (&self.items[a], &self.items[b]);
        let eps = epsilon(&a.poly.verts, b.poly.plane);
        a.poly
            .verts
            .iter()
            .all(|&v| super::distance(b.poly.plane, v) * b.eye_sign >= -eps)
    }

    /// Tests 1 to 5: may `p` be drawn before `q`?
    fn may_precede(&self, p: usize, q: usize) -> bool {
        let (a, b) = (&self.items[p], &self.items[q]);
        let t = SCREEN_TOLERANCE;
        if a.hi.x <= b.lo.x + t || b.hi.x <= a.lo.x + t {
            return true;
        }
        if a.hi.y <= b.lo.y + t || b.hi.y <= a.lo.y + t {
            return true;
        }
        self.behind(p, q) || self.in_front(q, p) || !overlap(&a.win, &b.win)
    }

    /// The reversed tests 3 and 4: may `q` be drawn before `p`?
    fn may_follow(&self, p: usize, q: usize) -> bool {
        self.behind(q, p) || self.in_front(p, q)
    }
}

/// Whether two convex screen polygons overlap by more than the tolerance
/// (separating axis theorem over both polygons' edges).
fn overlap(a: &[DVec4], b: &[DVec4]) -> bool {
    let separated_by = |poly: &[DVec4]| {
        (0..poly.len()).any(|i| {
            let (p, q) = (
                poly[i].truncate().truncate(),
                poly[(i + 1) % poly.len()].truncate().truncate(),
            );
            let d = q - p;
            let len = d.length();
            if len == 0.0 {
                return false;
            }
            let axis = DVec2::new(-d.y, d.x) / len;
            let range = |s: &[DVec4]| {
                s.iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                        let x = axis.dot(v.truncate().truncate());
                        (lo.min(x), hi.max(x))
                    })
            };
            let (ra, rb) = (range(a), range(b));
            ra.1 <= rb.0 + SCREEN_TOLERANCE || rb.1 <= ra.0 + SCREEN_TOLERANCE
        })
    };
    !(separated_by(a) || separated_by(b))
}

/// Orders triangles `set` of `draw` for `view` into `out`, splitting where
/// the order is cyclic or the polygons interpenetrate. Triangles wholly
/// outside one plane of the view volume, and clear back faces, are left
/// out. Errors with `Limits` when splitting would make more pieces than
/// the rasterizer can index.
pub fn order(
    draw: &DrawList,
    set: &[u32],
    view: &RasterView,
    map: &WindowMap,
    clip: &[Vec4],
    cull: CullMode,
    out: &mut DrawOrder,
) -> Result<VisibilityStats> {
    let eye = eye_point(&view.clip_from_world);
    let mut n = Newell {
        items: Vec::new(),
        window_from_world: window_from_world(view, map),
        eye,
    };
    // The near plane in world coordinates: clip z + w ≥ 0.
    let m = view.clip_from_world;
    let near = m.row(3) + m.row(2);
    let near = near / near.truncate().length();
    let mut stats = VisibilityStats::default();
    for &t in set {
        let tri = draw.triangles[t as usize];
        let codes = tri.map(|v| outcode(clip[v as usize]));
        if codes[0] & codes[1] & codes[2] != 0 {
            continue;
        }
        let Some(mut poly) = Polygon::of_triangle(draw, t) else {
            continue;
        };
        let facing = eye_side(poly.plane, eye);
        if clearly_culled(
            cull,
            facing,
            eye_distance(eye, poly.centroid(), poly.radius()),
        ) {
            continue;
        }
        match classify_polygon(&poly.verts, near) {
            Side::Back | Side::Coplanar => continue,
            Side::Spanning => {
                // Keep the part in front of the near plane, with no cut.
                let (mut front, _) = split(&poly, near);
                front.cuts.pop();
                poly = front;
            }
            Side::Front => {}
        }
        stats.polygons += 1;
        n.add(poly);
    }
    // The list: `head` holds the polygons moved to (or reached at) the head,
    // its top is P; `tail` the rest, sorted by farthest window depth
    // ascending, so the farthest is last.
    let mut tail: Vec<usize> = (0..n.items.len()).collect();
    let far_key =
        |n: &Newell, i: usize| (n.items[i].hi.z, std::cmp::Reverse(n.items[i].poly.source));
    tail.sort_by(|&a, &b| {
        let (ka, kb) = (far_key(&n, a), far_key(&n, b));
        ka.0.total_cmp(&kb.0).then(ka.1.cmp(&kb.1))
    });
    let insert = |n: &Newell, tail: &mut Vec<usize>, i: usize| {
        let k = n.items[i].hi.z;
        let at = tail.partition_point(|&j| n.items[j].hi.z < k);
        tail.insert(at, i);
    };
    let budget = 4 * n.items.len() as u64 + 64;
    let mut head: Vec<usize> = Vec::new();
    out.clear();
    'list: loop {
        if head.is_empty() {
            match tail.pop() {
                Some(i) => head.push(i),
                None => break,
            }
        }
        let p = *head.last().expect("the head is not empty");
        let p_near = n.items[p].lo.z;
        // Every Q after P whose far end lies beyond P's near end.
        let later = head[..head.len() - 1]
            .iter()
            .rev()
            .copied()
            .chain(
                tail.iter()
                    .rev()
                    .copied()
                    .take_while(|&q| n.items[q].hi.z > p_near),
            )
            .filter(|&q| n.items[q].hi.z > p_near);
        let mut conflict = None;
        for q in later {
            if !n.may_precede(p, q) {
                conflict = Some(q);
                break;
            }
        }
        let Some(q) = conflict else {
            head.pop();
            let item = &n.items[p];
            out.push(item.poly.source, &item.poly.cuts);
            continue;
        };
        if n.may_follow(p, q) && !n.items[q].marked {
            // Q goes to the head of the list, marked.
            remove(&mut head, &mut tail, q);
            n.items[q].marked = true;
            head.push(q);
            stats.swaps += 1;
            continue;
        }
        if stats.splits >= budget {
            head.pop();
            let item = &n.items[p];
            out.push(item.poly.source, &item.poly.cuts);
            stats.unresolved += 1;
            continue;
        }
        // Interpenetration, or a cycle: split one polygon by a plane.
        let (victim, plane) = match choose_split(&n, &head, p, q) {
            Some(s) => s,
            None => {
                head.pop();
                let item = &n.items[p];
                out.push(item.poly.source, &item.poly.cuts);
                stats.unresolved += 1;
                continue 'list;
            }
        };
        remove(&mut head, &mut tail, victim);
        let (f, b) = split(&n.items[victim].poly, plane);
        stats.splits += 1;
        for piece in [f, b] {
            if piece.verts.len() >= 3 {
                let i = n.add(piece);
                insert(&n, &mut tail, i);
            }
        }
        check_pieces(n.items.len())?;
    }
    stats.pieces = out.len() as u64;
    Ok(stats)
}

fn remove(head: &mut Vec<usize>, tail: &mut Vec<usize>, i: usize) {
    if let Some(k) = head.iter().position(|&j| j == i) {
        head.remove(k);
    } else if let Some(k) = tail.iter().position(|&j| j == i) {
        tail.remove(k);
    }
}

/// Which polygon to split, and by which plane: Q by P's plane when it cuts
/// Q, P by Q's when it cuts P, else P or Q by the plane of a polygon moved
/// to the head (a member of the cycle), else P in half across its longest
/// extent. `None` when P is too small to halve.
fn choose_split(n: &Newell, head: &[usize], p: usize, q: usize) -> Option<(usize, Vec4)> {
    let spans = |a: usize, b: usize| {
        classify_polygon(&n.items[a].poly.verts, n.items[b].poly.plane) == Side::Spanning
    };
    if spans(q, p) {
        return Some((q, n.items[p].poly.plane));
    }
    if spans(p, q) {
        return Some((p, n.items[q].poly.plane));
    }
    for &r in head.iter().rev() {
        if r == p || r == q {
            continue;
        }
        if spans(p, r) {
            return Some((p, n.items[r].poly.plane));
        }
        if spans(q, r) {
            return Some((q, n.items[r].poly.plane));
        }
    }
    let poly = &n.items[p].poly;
    let c = poly.centroid();
    let (mut axis, mut len) = (Vec3::ZERO, 0.0);
    for (i, &a) in poly.verts.iter().enumerate() {
        for &b in &poly.verts[i + 1..] {
            if a.distance(b) > len {
                len = a.distance(b);
                axis = (b - a) / len;
            }
        }
    }
    if len <= 1e-4 * c.abs().max_element().max(1.0) {
        return None;
    }
    Some((p, axis.extend(-axis.dot(c))))
}
