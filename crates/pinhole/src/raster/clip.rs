//! Triangle clipping in homogeneous clip space (notes: "Clipping"; the
//! canonical view volume).
//!
//! Consumes a triangle's three clip-space vertices from the vertex stage;
//! produces a convex polygon (as a triangle fan) inside the view volume,
//! each vertex carrying its barycentric weights with respect to the
//! original triangle so that attributes are always interpolated from the
//! original vertices. Clipping happens before the divide by w, so a triangle
//! that crosses the near plane or passes behind the eye is cut where it
//! leaves the volume and never wraps around through infinity.

use glam::{Vec3, Vec4};

/// The six planes of the canonical view volume, `−w ≤ x, y, z ≤ w`, as the
/// signed distances `d(v) ≥ 0` inside, in outcode bit order.
#[inline]
fn plane_distance(plane: usize, v: Vec4) -> f32 {
    match plane {
        0 => v.w + v.x, // left
        1 => v.w - v.x, // right
        2 => v.w + v.y, // bottom
        3 => v.w - v.y, // top
        4 => v.w + v.z, // near (GL convention: near maps to z = −1)
        _ => v.w - v.z, // far
    }
}

/// A bit per plane of the view volume that the vertex lies outside of
/// (Cohen–Sutherland's outcodes, in four dimensions).
#[inline]
pub fn outcode(v: Vec4) -> u8 {
    let mut code = 0;
    for p in 0..6 {
        if plane_distance(p, v) < 0.0 {
            code |= 1 << p;
        }
    }
    code
}

/// A vertex of a clipped polygon.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClipVertex {
    /// Clip-space position.
    pub position: Vec4,
    /// Barycentric weights with respect to the original triangle's vertices.
    pub bary: Vec3,
}

/// At most 3 + 6 vertices: each plane adds at most one to a convex polygon.
pub const MAX_CLIPPED_VERTICES: usize = 9;

/// A clipped convex polygon, `len` vertices in order.
#[derive(Clone, Copy, Debug)]
pub struct ClippedPolygon {
    /// The vertices; only the first `len` are meaningful.
    pub vertices: [ClipVertex; MAX_CLIPPED_VERTICES + 3],
    /// How many vertices the polygon has (0 when nothing is left).
    pub len: usize,
}

impl ClippedPolygon {
    /// The polygon's vertices.
    pub fn as_slice(&self) -> &[ClipVertex] {
        &self.vertices[..self.len]
    }
}

/// Clips the triangle `v` against the planes whose bits are set in `planes`
/// (Sutherland–Hodgman, one plane at a time). The result keeps the winding.
pub fn clip_triangle(v: [Vec4; 3], planes: u8) -> ClippedPolygon {
    let empty = ClipVertex {
        position: Vec4::ZERO,
        bary: Vec3::ZERO,
    };
    let mut cur = ClippedPolygon {
        vertices: [empty; MAX_CLIPPED_VERTICES + 3],
        len: 3,
    };
    cur.vertices[0] = ClipVertex {
        position: v[0],
        bary: Vec3::X,
    };
    cur.vertices[1] = ClipVertex {
        position: v[1],
        bary: Vec3::Y,
    };
    cur.vertices[2] = ClipVertex {
        position: v[2],
        bary: Vec3::Z,
    };
    let mut next = cur;
    for plane in 0..6 {
        if planes & (1 << plane) == 0 {
            continue;
        }
        next.len = 0;
        for i in 0..cur.len {
            let a = cur.vertices[i];
            let b = cur.vertices[(i + 1) % cur.len];
            let da = plane_distance(plane, a.position);
            let db = plane_distance(plane, b.position);
            if da >= 0.0 {
                next.vertices[next.len] = a;
                next.len += 1;
            }
            // The edge crosses the plane: add the crossing point. The
            // parameter is computed from the inside end so that both
            // triangles sharing this edge get the very same point.
            if (da >= 0.0) != (db >= 0.0) {
                let (p, q, dp, dq) = if da >= 0.0 {
                    (a, b, da, db)
                } else {
                    (b, a, db, da)
                };
                let t = dp / (dp - dq);
                next.vertices[next.len] = ClipVertex {
                    position: p.position + (q.position - p.position) * t,
                    bary: p.bary + (q.bary - p.bary) * t,
                };
                next.len += 1;
            }
        }
        std::mem::swap(&mut cur, &mut next);
        if cur.len < 3 {
            cur.len = 0;
            return cur;
        }
    }
    cur
}

#[cfg(test)]
mod tests {
    use super::*;

    fn inside(v: Vec4) -> bool {
        (0..6).all(|p| plane_distance(p, v) >= -1e-5 * v.w.abs().max(1.0))
    }

    #[test]
    fn a_triangle_inside_is_unchanged() {
        let t = [
            Vec4::new(-0.5, -0.5, 0.0, 1.0),
            Vec4::new(0.5, -0.5, 0.0, 1.0),
            Vec4::new(0.0, 0.5, 0.0, 1.0),
        ];
        assert_eq!(outcode(t[0]) | outcode(t[1]) | outcode(t[2]), 0);
        let p = clip_triangle(t, 0x3f);
        assert_eq!(p.len, 3);
        assert_eq!(p.vertices[0].position, t[0]);
    }

    #[test]
    fn clipping_against_each_plane_keeps_vertices_inside_and_bary_consistent() {
        // A triangle poking out through each plane in turn.
        for plane in 0..6 {
            let axis = plane / 2;
            let sign = if plane % 2 == 0 { -1.0 } else { 1.0 };
            let mut far = Vec4::new(0.0, 0.0, 0.0, 1.0);
            far[axis] = 3.0 * sign;
            let mut side = Vec4::new(0.2, 0.2, 0.2, 1.0);
            side[(axis + 1) % 3] = 0.5;
            let t = [Vec4::new(0.0, 0.0, 0.0, 1.0), side, far];
            assert_ne!(outcode(far) & (1 << plane), 0);
            let p = clip_triangle(t, 0x3f);
            assert_eq!(p.len, 4, "plane {plane}");
            for v in p.as_slice() {
                assert!(inside(v.position), "plane {plane}: {v:?}");
                // Barycentric weights reproduce the position.
                let q = t[0] * v.bary.x + t[1] * v.bary.y + t[2] * v.bary.z;
                assert!((q - v.position).abs().max_element() < 1e-5);
                assert!((v.bary.element_sum() - 1.0).abs() < 1e-5);
            }
            // Exactly two vertices lie on the clipping plane.
            let on = p
                .as_slice()
                .iter()
                .filter(|v| plane_distance(plane, v.position).abs() < 1e-5)
                .count();
            assert_eq!(on, 2, "plane {plane}");
        }
    }

    #[test]
    fn a_triangle_through_the_eye_is_cut_at_the_near_plane() {
        // Perspective-like clip coordinates: w = −z_view, one vertex behind the eye.
        let t = [
            Vec4::new(0.0, 0.0, 0.5, 2.0),
            Vec4::new(1.0, 0.0, 0.5, 2.0),
            Vec4::new(0.0, 1.0, -3.0, -1.0),
        ];
        let p = clip_triangle(t, 0x3f);
        assert!(p.len >= 3);
        for v in p.as_slice() {
            assert!(v.position.w > 0.0, "no vertex behind the eye survives");
            assert!(inside(v.position));
        }
    }

    #[test]
    fn a_triangle_wholly_outside_vanishes() {
        let t = [
            Vec4::new(2.0, 0.0, 0.0, 1.0),
            Vec4::new(3.0, 0.0, 0.0, 1.0),
            Vec4::new(2.0, 1.0, 0.0, 1.0),
        ];
        assert_eq!(clip_triangle(t, 0x3f).len, 0);
    }
}
