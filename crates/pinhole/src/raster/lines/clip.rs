//! Line clipping: Liang–Barsky in homogeneous clip space, and its 2D twins
//! Liang–Barsky and Cohen–Sutherland against a window rectangle.
//!
//! Reads segments from the vertex stage (clip-space `Vec4`s) or window
//! coordinates; its output goes to the perspective divide and to line scan
//! conversion in [`super::algorithms`]. The notes only say that lines can be
//! clipped to the viewport "by using line equations to find intersections"
//! after the window transform; clipping in homogeneous space *before* the
//! divide is what makes segments that cross the near plane or pass behind
//! the eye come out right (after a divide by a negative `w` such a point
//! lands on the wrong side of the screen, even inside the view volume).

use glam::{Vec2, Vec4};

/// Shrinks `[t0, t1]` to the part of the segment where the linear function
/// with values `fa` at t = 0 and `fb` at t = 1 is ≥ 0 (the inside of one
/// boundary). Returns false when nothing is left.
fn clip_to_boundary(fa: f32, fb: f32, t0: &mut f32, t1: &mut f32) -> bool {
    if fa < 0.0 && fb < 0.0 {
        return false; // Both ends outside this boundary.
    }
    if fa < 0.0 {
        // Entering: fa < 0 ≤ fb, so fa − fb < 0 and the crossing is in (0, 1].
        *t0 = t0.max(fa / (fa - fb));
    } else if fb < 0.0 {
        // Leaving: fb < 0 ≤ fa, the crossing is in [0, 1).
        *t1 = t1.min(fa / (fa - fb));
    }
    *t0 <= *t1
}

/// Liang–Barsky in homogeneous clip space: the parameter interval
/// `[t0, t1]` (0 ≤ t0 ≤ t1 ≤ 1) of the segment `a + t (b − a)` that lies
/// inside all six planes `−w ≤ x ≤ w`, `−w ≤ y ≤ w`, `−w ≤ z ≤ w`, or `None`
/// when no part does.
///
/// Each plane is a linear function of the homogeneous point (`w + x`,
/// `w − x`, …) and so linear in `t`; clipping against it is one
/// `clip_to_boundary` step, with no division by `w`. Together the six
/// inequalities imply `w ≥ |x|, |y|, |z| ≥ 0`, so a part behind the eye
/// (`w < 0`) is always cut away; `w = 0` survives only at the 4D origin,
/// which a projection with a near plane never produces. Non-finite input
/// gives `None`.
pub fn clip_line_homogeneous(a: Vec4, b: Vec4) -> Option<(f32, f32)> {
    if !a.is_finite() || !b.is_finite() {
        return None;
    }
    let (mut t0, mut t1) = (0.0f32, 1.0f32);
    // Boundary functions: w + x ≥ 0 (left), w − x ≥ 0 (right), likewise y, z.
    for axis in 0..3 {
        for sign in [1.0f32, -1.0] {
            let fa = a.w + sign * a[axis];
            let fb = b.w + sign * b[axis];
            if !clip_to_boundary(fa, fb, &mut t0, &mut t1) {
                return None;
            }
        }
    }
    Some((t0, t1))
}

/// Point `a + t (b − a)`, exact at t = 0 and t = 1 (so unclipped endpoints
/// come back bit for bit).
fn at<T>(a: T, b: T, t: f32) -> T
where
    T: Copy
        + std::ops::Add<Output = T>
        + std::ops::Sub<Output = T>
        + std::ops::Mul<f32, Output = T>,
{
    if t == 0.0 {
        a
    } else if t == 1.0 {
        b
    } else {
        a + (b - a) * t
    }
}

/// [`clip_line_homogeneous`], returning the clipped endpoints themselves
/// (still homogeneous, ready for the divide by `w`).
pub fn clip_segment_homogeneous(a: Vec4, b: Vec4) -> Option<(Vec4, Vec4)> {
    clip_line_homogeneous(a, b).map(|(t0, t1)| (at(a, b, t0), at(a, b, t1)))
}

/// An axis-aligned clip rectangle in window coordinates; the boundary
/// counts as inside (`xmin ≤ x ≤ xmax`, `ymin ≤ y ≤ ymax`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClipRect {
    /// Left edge.
    pub xmin: f32,
    /// Bottom (smaller-y) edge.
    pub ymin: f32,
    /// Right edge.
    pub xmax: f32,
    /// Top (larger-y) edge.
    pub ymax: f32,
}

impl ClipRect {
    /// A rectangle from its edges; `debug_assert`s that min ≤ max.
    pub fn new(xmin: f32, ymin: f32, xmax: f32, ymax: f32) -> Self {
        debug_assert!(xmin <= xmax && ymin <= ymax, "empty ClipRect");
        ClipRect {
            xmin,
            ymin,
            xmax,
            ymax,
        }
    }

    /// Is `p` inside or on the boundary?
    pub fn contains(&self, p: Vec2) -> bool {
        (self.xmin..=self.xmax).contains(&p.x) && (self.ymin..=self.ymax).contains(&p.y)
    }
}

/// Liang–Barsky against a rectangle: the part of the segment `p0 → p1`
/// inside `rect`, in the same direction, or `None`. Endpoints that need no
/// clipping are returned unchanged.
///
/// The four boundary functions `x − xmin`, `xmax − x`, `y − ymin`,
/// `ymax − y` are the textbook `q_k` at `p0`; their change along the segment
/// is the textbook `p_k`.
pub fn liang_barsky(rect: ClipRect, p0: Vec2, p1: Vec2) -> Option<(Vec2, Vec2)> {
    let (mut t0, mut t1) = (0.0f32, 1.0f32);
    let boundaries = [
        (p0.x - rect.xmin, p1.x - rect.xmin),
        (rect.xmax - p0.x, rect.xmax - p1.x),
        (p0.y - rect.ymin, p1.y - rect.ymin),
        (rect.ymax - p0.y, rect.ymax - p1.y),
    ];
    for (fa, fb) in boundaries {
        if !clip_to_boundary(fa, fb, &mut t0, &mut t1) {
            return None;
        }
    }
    Some((at(p0, p1, t0), at(p0, p1, t1)))
}

const LEFT: u8 = 1;
const RIGHT: u8 = 2;
const BOTTOM: u8 = 4;
const TOP: u8 = 8;

/// Cohen–Sutherland's 4-bit region code of `p`.
fn outcode(rect: &ClipRect, p: Vec2) -> u8 {
    let mut code = 0;
    if p.x < rect.xmin {
        code |= LEFT;
    } else if p.x > rect.xmax {
        code |= RIGHT;
    }
    if p.y < rect.ymin {
        code |= BOTTOM;
    } else if p.y > rect.ymax {
        code |= TOP;
    }
    code
}

/// Cohen–Sutherland (the outcode algorithm), the twin of [`liang_barsky`]:
/// the part of `p0 → p1` inside `rect`, in the same direction, or `None`.
///
/// Trivially accept when both outcodes are 0, trivially reject when they
/// share a bit; otherwise move an outside endpoint to the boundary named by
/// one of its bits and repeat. Intersections are computed from the original
/// segment (so the line does not drift as endpoints move) and clamped to the
/// current sub-segment: in exact arithmetic they lie in it, and clamping
/// stops rounding from re-setting a bit already cleared, so each endpoint is
/// moved at most twice and the loop ends.
pub fn cohen_sutherland(rect: ClipRect, p0: Vec2, p1: Vec2) -> Option<(Vec2, Vec2)> {
    let (mut a, mut b) = (p0, p1);
    let (mut code_a, mut code_b) = (outcode(&rect, a), outcode(&rect, b));
    let d = p1 - p0;
    loop {
        if code_a | code_b == 0 {
            return Some((a, b)); // Trivial accept.
        }
        if code_a & code_b != 0 {
            return None; // Trivial reject: both beyond one boundary.
        }
        // Clip the endpoint that is outside, against one of its boundaries.
        let (out, other, code) = if code_a != 0 {
            (a, b, code_a)
        } else {
            (b, a, code_b)
        };
        let (lo, hi) = (out.min(other), out.max(other));
        let moved = if code & (LEFT | RIGHT) != 0 {
            // The segment crosses a vertical boundary, so d.x ≠ 0.
            let x = if code & LEFT != 0 {
                rect.xmin
            } else {
                rect.xmax
            };
            let y = p0.y + d.y * (x - p0.x) / d.x;
            Vec2::new(x, y.clamp(lo.y, hi.y))
        } else {
            // The segment crosses a horizontal boundary, so d.y ≠ 0.
            let y = if code & BOTTOM != 0 {
                rect.ymin
            } else {
                rect.ymax
            };
            let x = p0.x + d.x * (y - p0.y) / d.y;
            Vec2::new(x.clamp(lo.x, hi.x), y)
        };
        if code_a != 0 {
            a = moved;
            code_a = outcode(&rect, a);
        } else {
            b = moved;
            code_b = outcode(&rect, b);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Mat4, Vec3};
    use proptest::prelude::*;

    fn unit10() -> ClipRect {
        ClipRect::new(0.0, 0.0, 10.0, 10.0)
    }

    fn both(rect: ClipRect, p0: Vec2, p1: Vec2) -> [Option<(Vec2, Vec2)>; 2] {
        [liang_barsky(rect, p0, p1), cohen_sutherland(rect, p0, p1)]
    }

    fn v2() -> impl Strategy<Value = Vec2> {
        (-40.0f32..40.0, -40.0f32..40.0).prop_map(|(x, y)| Vec2::new(x, y))
    }

    fn v4() -> impl Strategy<Value = Vec4> {
        (-3.0f32..3.0, -3.0f32..3.0, -3.0f32..3.0, -3.0f32..3.0)
            .prop_map(|(x, y, z, w)| Vec4::new(x, y, z, w))
    }

    fn inside_clip_volume(p: Vec4, eps: f32) -> bool {
        p.x.abs() <= p.w + eps && p.y.abs() <= p.w + eps && p.z.abs() <= p.w + eps
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2048))]

        #[test]
        fn liang_barsky_equals_cohen_sutherland(p0 in v2(), p1 in v2(),
                                                 (x0, y0, w, h) in (-20.0f32..10.0, -20.0f32..10.0, 0.0f32..25.0, 0.0f32..25.0)) {
            let rect = ClipRect::new(x0, y0, x0 + w, y0 + h);
            let lb = liang_barsky(rect, p0, p1);
            let cs = cohen_sutherland(rect, p0, p1);
            match (lb, cs) {
                (Some((a, b)), Some((c, d))) => {
                    prop_assert!(a.distance(c) < 1e-4 && b.distance(d) < 1e-4,
                                 "LB {:?} CS {:?}", (a, b), (c, d));
                    let slack = Vec2::splat(1e-4);
                    let grown = ClipRect::new(rect.xmin - slack.x, rect.ymin - slack.y,
                                              rect.xmax + slack.x, rect.ymax + slack.y);
                    prop_assert!(grown.contains(a) && grown.contains(b));
                }
                (None, None) => {}
                // A segment that only grazes the rectangle may be kept by
                // one and dropped by the other through rounding; then what
                // is kept must be (numerically) a point.
                (Some((a, b)), None) | (None, Some((a, b))) => {
                    prop_assert!(a.distance(b) < 1e-4, "one kept {:?}, the other dropped it", (a, b));
                }
            }
        }

        #[test]
        fn homogeneous_interval_matches_sampling(a in v4(), b in v4()) {
            // Oracle: sample the segment; a sample well inside the interval
            // must be in the clip volume, one well outside must not.
            let interval = clip_line_homogeneous(a, b);
            for i in 0..=64 {
                let t = i as f32 / 64.0;
                let p = a + (b - a) * t;
                let margin = 1e-3;
                if let Some((t0, t1)) = interval {
                    prop_assert!((0.0..=1.0).contains(&t0) && t0 <= t1 && t1 <= 1.0);
                    if t >= t0 + margin && t <= t1 - margin {
                        prop_assert!(inside_clip_volume(p, 1e-4), "t = {} inside [{}, {}] but {:?} is out", t, t0, t1, p);
                    }
                    if t < t0 - margin || t > t1 + margin {
                        prop_assert!(!inside_clip_volume(p, -1e-4), "t = {} outside [{}, {}] but {:?} is in", t, t0, t1, p);
                    }
                } else {
                    prop_assert!(!inside_clip_volume(p, -1e-4), "rejected, but {:?} at t = {} is inside", p, t);
                }
            }
        }
    }

    #[test]
    fn inside_is_unchanged() {
        let (p0, p1) = (Vec2::new(1.25, 2.5), Vec2::new(9.0, 0.0)); // p1 on the boundary
        for r in both(unit10(), p0, p1) {
            assert_eq!(r, Some((p0, p1)));
        }
        let (a, b) = (
            Vec4::new(0.1, -0.2, 0.3, 1.0),
            Vec4::new(-2.0, 1.0, 0.0, 3.0),
        );
        assert_eq!(clip_line_homogeneous(a, b), Some((0.0, 1.0)));
        assert_eq!(clip_segment_homogeneous(a, b), Some((a, b)));
    }

    #[test]
    fn outside_is_rejected() {
        let rect = unit10();
        let cases = [
            (Vec2::new(-5.0, 1.0), Vec2::new(-1.0, 9.0)), // left of the rectangle
            (Vec2::new(1.0, 11.0), Vec2::new(20.0, 30.0)), // above
            // Outcodes share no bit, yet the line x + y = −5 misses the
            // corner: no trivial reject for Cohen–Sutherland.
            (Vec2::new(-10.0, 5.0), Vec2::new(5.0, -10.0)),
            (Vec2::new(-1.0, -1.0), Vec2::new(-1.0, -1.0)), // a point outside
        ];
        for (p0, p1) in cases {
            assert_eq!(both(rect, p0, p1), [None, None], "{p0} {p1}");
        }
    }

    #[test]
    fn hand_clipped_segments() {
        let rect = unit10();
        let expect = |p0: Vec2, p1: Vec2, q0: Vec2, q1: Vec2| {
            for (a, b) in both(rect, p0, p1).into_iter().map(Option::unwrap) {
                assert!(a.distance(q0) < 1e-5 && b.distance(q1) < 1e-5, "{a} {b}");
            }
        };
        expect(
            Vec2::new(-5.0, 5.0),
            Vec2::new(15.0, 5.0),
            Vec2::new(0.0, 5.0),
            Vec2::new(10.0, 5.0),
        );
        expect(
            Vec2::new(5.0, 15.0),
            Vec2::new(5.0, 5.0),
            Vec2::new(5.0, 10.0),
            Vec2::new(5.0, 5.0),
        );
        // Diagonal through two corners' neighbourhoods: y = x − 5.
        expect(
            Vec2::new(0.0, -5.0),
            Vec2::new(20.0, 15.0),
            Vec2::new(5.0, 0.0),
            Vec2::new(10.0, 5.0),
        );
    }

    fn perspective() -> Mat4 {
        Mat4::perspective_rh_gl(60f32.to_radians(), 1.0, 0.5, 100.0)
    }

    #[test]
    fn homogeneous_clips_at_the_near_plane() {
        let clip_from_view = perspective();
        // From 5 in front of the eye to 5 behind it (w < 0 there), near the
        // view axis so that the near plane, not a side plane, cuts it.
        let a = clip_from_view * Vec3::new(0.02, 0.01, -5.0).extend(1.0);
        let b = clip_from_view * Vec3::new(0.04, -0.03, 5.0).extend(1.0);
        assert!(a.w > 0.0 && b.w < 0.0);
        let (t0, t1) = clip_line_homogeneous(a, b).expect("the front part is visible");
        assert_eq!(t0, 0.0);
        assert!(t1 > 0.0 && t1 < 1.0);
        let (p, q) = clip_segment_homogeneous(a, b).unwrap();
        assert_eq!(p, a);
        assert!(
            (q.z + q.w).abs() <= 1e-5 * q.w.abs().max(1.0),
            "{q} not on z = −w"
        );
        assert!(q.w > 0.0);
        // Back in view space the clipped end is on the near plane z = −0.5,
        // on the original segment (t1 in view space: (−5 → −0.5) / 10).
        let v = clip_from_view.inverse() * q;
        let v = v.truncate() / v.w;
        assert!((v.z + 0.5).abs() < 1e-4, "{v}");
        assert!((t1 - 0.45).abs() < 1e-4, "t1 = {t1}");
    }

    #[test]
    fn behind_the_eye_is_rejected() {
        let clip_from_view = perspective();
        let a = clip_from_view * Vec3::new(0.0, 0.0, 2.0).extend(1.0);
        let b = clip_from_view * Vec3::new(1.0, 1.0, 5.0).extend(1.0);
        assert!(a.w < 0.0 && b.w < 0.0);
        assert_eq!(clip_line_homogeneous(a, b), None);
        // Points with w < 0 whose divide by w lands inside [−1, 1]³: a
        // clipper after the divide would wrongly keep this segment.
        let (a, b) = (
            Vec4::new(-0.5, 0.0, -0.5, -1.0),
            Vec4::new(0.5, 0.5, -0.2, -2.0),
        );
        assert!(inside_clip_volume(a / a.w, 0.0) && inside_clip_volume(b / b.w, 0.0));
        assert_eq!(clip_line_homogeneous(a, b), None);
        assert_eq!(clip_segment_homogeneous(a, b), None);
    }

    #[test]
    fn non_finite_is_rejected() {
        let ok = Vec4::new(0.0, 0.0, 0.0, 1.0);
        assert_eq!(clip_line_homogeneous(ok, Vec4::splat(f32::NAN)), None);
    }
}
