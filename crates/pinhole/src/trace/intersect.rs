//! Intersection tests of the notes (ray–plane, ray–triangle by barycentric
//! coordinates, ray–sphere) plus the watertight ray–triangle test used for
//! meshes and the ray–box slab test used by the acceleration structures.
//!
//! Produced from a [`Ray`] and world-space geometry; consumed by the
//! primitive sets of `trace::triangles`, the acceleration structures of
//! `trace::accel` and, through them, the Whitted renderer.
//!
//! Every test accepts a hit at parameter `t` when `t_min < t ≤ t_max` and
//! `t ≥ 0` (the notes' "t ≥ 0: it's a ray"): the interval is closed at the
//! far end so that an acceleration structure can pass its current closest
//! `t` as `t_max` and still see an equally close primitive of lower index
//! (the tie rule of [`crate::trace::accel::Accel`]). NaN parameters never
//! hit, and no input makes these functions panic.

use glam::{Vec2, Vec3, Vec3A, Vec4};

use crate::geometry::Aabb;
use crate::trace::Ray;

/// True when `t` lies in the accepted interval `max(t_min, 0) < t ≤ t_max`
/// (false for NaN).
#[inline(always)]
fn in_interval(t: f32, t_min: f32, t_max: f32) -> bool {
    t > t_min && t >= 0.0 && t <= t_max
}

/// The ray–plane intersection of the notes ("To find intersections, with
/// planes"): the plane `a x + b y + c z + d = 0` is given as
/// `(a, b, c, d)`, and
/// `t = −(a x + b y + c z + d) / (a Δx + b Δy + c Δz)`.
///
/// Returns `None` for a ray parallel to the plane (zero denominator, also
/// when the ray lies in it), for a hit behind the origin (`t < 0`) and for
/// a hit outside `(t_min, t_max]`.
#[inline]
pub fn ray_plane(ray: &Ray, plane: Vec4, t_min: f32, t_max: f32) -> Option<f32> {
    let n = plane.truncate();
    let denom = n.dot(ray.direction);
    if denom == 0.0 {
        return None;
    }
    let t = -(n.dot(ray.origin) + plane.w) / denom;
    in_interval(t, t_min, t_max).then_some(t)
}

/// The notes' barycentric coordinates of a 2-D point ("Barycentric
/// Coordinates"): with `T = [A − C | B − C]` (columns), `(α, β) = T⁻¹ (P − C)`
/// and `γ = 1 − α − β`, so that `P = α A + β B + γ C`. Returns `(α, β, γ)`,
/// or `None` when the triangle is degenerate (`det T = 0`).
///
/// The point is inside the triangle, or on its boundary, when all three are
/// ≥ 0. (The notes' worked example prints `T⁻¹ = 1/12 [[3, −3], [3, −1]]`
/// on one line; the inverse of `[[−1, 3], [−3, −3]]` is
/// `1/12 [[−3, −3], [3, −1]]`, which is what the next line uses.)
#[inline]
pub fn barycentric_2d(p: Vec2, a: Vec2, b: Vec2, c: Vec2) -> Option<Vec3> {
    let (ca, cb, cp) = (a - c, b - c, p - c);
    let det = ca.x * cb.y - cb.x * ca.y;
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    // T⁻¹ = 1/det · [[t11, −t01], [−t10, t00]].
    let alpha = (cb.y * cp.x - cb.x * cp.y) / det;
    let beta = (ca.x * cp.y - ca.y * cp.x) / det;
    Some(Vec3::new(alpha, beta, 1.0 - alpha - beta))
}

/// The notes' ray–triangle test: intersect the triangle's plane
/// ([`ray_plane`]), then take the barycentric coordinates of the hit point
/// ([`barycentric_2d`]) in the projection that drops the dominant axis of
/// the normal (the notes' "projections of the plane on XY, YZ and ZX": the
/// dominant one keeps the most area, so `T` is never singular for a
/// non-degenerate triangle). Returns `(t, u, v)` with `u = β` and `v = γ`
/// the weights of `b` and `c`.
///
/// This is the textbook formulation: the hit point is rounded before the
/// inside test, so a ray through a shared edge may miss both triangles.
/// Meshes use [`ray_triangle_watertight`]; this one is its independent
/// twin in the tests.
pub fn ray_triangle_barycentric(
    ray: &Ray,
    a: Vec3,
    b: Vec3,
    c: Vec3,
    t_min: f32,
    t_max: f32,
) -> Option<(f32, f32, f32)> {
    let n = (b - a).cross(c - a);
    let t = ray_plane(ray, n.extend(-n.dot(a)), t_min, t_max)?;
    let p = ray.at(t);
    // Drop the axis along which the normal is largest.
    let m = n.abs();
    let drop = |v: Vec3| {
        if m.x >= m.y && m.x >= m.z {
            Vec2::new(v.y, v.z)
        } else if m.y >= m.z {
            Vec2::new(v.z, v.x)
        } else {
            Vec2::new(v.x, v.y)
        }
    };
    let w = barycentric_2d(drop(p), drop(a), drop(b), drop(c))?;
    // Negative barycentric coordinate ⇒ the point is outside the triangle
    // (the notes write "> 0"; ≥ 0 keeps the boundary).
    (w.x >= 0.0 && w.y >= 0.0 && w.z >= 0.0).then_some((t, w.y, w.z))
}

/// The per-ray part of the watertight ray–triangle test (Woop, Benthin and
/// Wald 2013, "Watertight Ray/Triangle Intersection", JCGT 2(1)): the
/// dominant axis `kz` of the direction, the permutation `(kx, ky, kz)` and
/// the shear constants `Sx, Sy, Sz` that map the ray onto the +z axis.
/// Compute it once per ray, then call [`WatertightRay::intersect`] for each
/// triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WatertightRay {
    /// The ray origin (triangles are translated by it first).
    pub origin: Vec3,
    /// The permuted axes: `k[2]` is the dominant axis of the direction.
    pub k: [usize; 3],
    /// The shear constants `(Sx, Sy, Sz)`.
    pub shear: Vec3,
}

impl WatertightRay {
    /// Prepares `ray` for watertight triangle tests. A zero or non-finite
    /// direction gives NaN shears, with which every test misses.
    #[inline]
    pub fn new(ray: &Ray) -> WatertightRay {
        let d = ray.direction;
        let m = d.abs();
        // The dominant axis of the direction (ties go to the lower axis).
        let kz = if m.x >= m.y && m.x >= m.z {
            0
        } else if m.y >= m.z {
            1
        } else {
            2
        };
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        let da = d.to_array();
        // Swap kx and ky when the ray points down the z axis, so that the
        // winding (and the sign of the determinant) is preserved.
        if da[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        let sz = 1.0 / da[kz];
        WatertightRay {
            origin: ray.origin,
            k: [kx, ky, kz],
            shear: Vec3::new(da[kx] * sz, da[ky] * sz, sz),
        }
    }

    /// The watertight test against triangle `(a, b, c)`: `(t, u, v)` with
    /// `u`, `v` the barycentric weights of `b` and `c`, or `None`.
    ///
    /// Both windings hit (no back-face culling). A ray through an edge or
    /// a vertex shared by two triangles hits at least one of them: the
    /// vertices are transformed into the ray's sheared frame independently
    /// of the triangle, so the edge functions of a shared edge are exact
    /// negatives, and an edge function that rounds to exactly 0 is
    /// recomputed in double precision (where the 2×2 products are exact).
    /// Degenerate (zero-area) triangles and rays in the triangle's plane
    /// have a zero determinant and miss.
    #[inline]
    pub fn intersect(
        &self,
        a: Vec3,
        b: Vec3,
        c: Vec3,
        t_min: f32,
        t_max: f32,
    ) -> Option<(f32, f32, f32)> {
        let [kx, ky, kz] = self.k;
        let (sx, sy, sz) = (self.shear.x, self.shear.y, self.shear.z);
        // Translate the vertices to the ray origin, then permute.
        let a = (a - self.origin).to_array();
        let b = (b - self.origin).to_array();
        let c = (c - self.origin).to_array();
        let (a_z, b_z, c_z) = (a[kz], b[kz], c[kz]);
        // Shear so the ray runs along +z.
        let ax = a[kx] - sx * a_z;
        let ay = a[ky] - sy * a_z;
        let bx = b[kx] - sx * b_z;
        let by = b[ky] - sy * b_z;
        let cx = c[kx] - sx * c_z;
        let cy = c[ky] - sy * c_z;
        // Edge functions: U for edge BC (weight of A), V for CA, W for AB.
        let mut u = cx * by - cy * bx;
        let mut v = ax * cy - ay * cx;
        let mut w = bx * ay - by * ax;
        // Fall back to double precision when an edge function is exactly
        // 0: f32 products are exact in f64, so the sign there is exact.
        if u == 0.0 || v == 0.0 || w == 0.0 {
            let (ax, ay, bx, by, cx, cy) = (
                f64::from(ax),
                f64::from(ay),
                f64::from(bx),
                f64::from(by),
                f64::from(cx),
                f64::from(cy),
            );
            u = (cx * by - cy * bx) as f32;
            v = (ax * cy - ay * cx) as f32;
            w = (bx * ay - by * ax) as f32;
        }
        // Inside when all three have the same sign (either winding); a NaN
        // fails both comparisons and misses.
        let inside = (u >= 0.0 && v >= 0.0 && w >= 0.0) || (u <= 0.0 && v <= 0.0 && w <= 0.0);
        if !inside {
            return None;
        }
        let det = u + v + w;
        if det == 0.0 {
            return None;
        }
        // The scaled hit distance: t = T / det.
        let big_t = u * (sz * a_z) + v * (sz * b_z) + w * (sz * c_z);
        // Scaled sign test: T and det of opposite signs ⇒ t < 0, behind
        // the origin, rejected before the division.
        if (big_t < 0.0) != (det < 0.0) && big_t != 0.0 {
            return None;
        }
        let rcp = 1.0 / det;
        let t = big_t * rcp;
        // The final test is on the divided t itself, so every caller sees
        // the same accept/reject for the same t (the tie rule needs it).
        if !in_interval(t, t_min, t_max) {
            return None;
        }
        Some((t, v * rcp, w * rcp))
    }
}

/// The watertight ray–triangle test for one triangle
/// ([`WatertightRay::new`] then [`WatertightRay::intersect`]). Returns
/// `(t, u, v)` with `u`, `v` the barycentric weights of `b` and `c`.
#[inline]
pub fn ray_triangle_watertight(
    ray: &Ray,
    a: Vec3,
    b: Vec3,
    c: Vec3,
    t_min: f32,
    t_max: f32,
) -> Option<(f32, f32, f32)> {
    WatertightRay::new(ray).intersect(a, b, c, t_min, t_max)
}

/// The ray–sphere intersection of the notes ("Intersection with Sphere":
/// `(x − a)² + (y − b)² + (z − c)² − r² = 0` with the ray substituted):
/// the nearest root in `(t_min, t_max]`, so an origin inside the sphere
/// gets the far root, and a tangent ray its single root.
///
/// Numerically stable: the discriminant is taken from the distance of the
/// centre to the ray's line (no cancellation of two large squares, Haines
/// et al., Ray Tracing Gems ch. 7), and the two roots as `q / a` and
/// `c / q` with `q = −(b + sign(b) √Δ)`, never subtracting nearly equal
/// numbers.
pub fn ray_sphere(ray: &Ray, center: Vec3, radius: f32, t_min: f32, t_max: f32) -> Option<f32> {
    let d = ray.direction;
    let f = ray.origin - center;
    let a = d.dot(d);
    if a == 0.0 || !a.is_finite() {
        return None;
    }
    // The quadratic a t² + 2 b t + c with b the half coefficient.
    let b = f.dot(d);
    let c = f.dot(f) - radius * radius;
    // Δ/a = r² − |f − (b/a) d|²: the squared half chord.
    let l = f - d * (b / a);
    let disc = a * (radius * radius - l.dot(l));
    if disc.is_nan() || disc < 0.0 {
        return None;
    }
    let q = -(b + b.signum() * disc.sqrt());
    let (t0, t1) = if q == 0.0 {
        // b = 0 and Δ = 0: the ray touches the sphere at its origin.
        (0.0, 0.0)
    } else {
        let (r0, r1) = (q / a, c / q);
        if r0 <= r1 {
            (r0, r1)
        } else {
            (r1, r0)
        }
    };
    if in_interval(t0, t_min, t_max) {
        Some(t0)
    } else if in_interval(t1, t_min, t_max) {
        Some(t1)
    } else {
        None
    }
}

/// Relative widening of the slab interval that keeps box culling
/// conservative under rounding. `(min − o) · inv_dir` carries a relative
/// error of at most γ(3) ≈ 3.6e-7 (Ize 2013, "Robust BVH Ray Traversal");
/// the watertight test's `t` can be off by more on grazing triangles, and a
/// box culled against a current closest `t` must never hide a hit that
/// rounds to the same `t` (the tie rule). 2^-13 ≈ 1.2e-4 covers a
/// triangle whose sheared depth range is ~1000× its distance; it costs a
/// few extra box visits, never a wrong answer.
pub const SLAB_SLACK: f32 = 1.0 / 8192.0;

/// The entry and exit parameters of one slab `[lo, hi]` along one axis.
/// NaN-safe for axis-parallel rays: with `inv_dir = ±∞` and the origin
/// exactly on a slab plane, `0 · ∞ = NaN` means the ray runs inside the
/// (closed) slab, so the axis does not constrain `t`.
#[inline(always)]
fn slab(o: f32, inv: f32, lo: f32, hi: f32) -> (f32, f32) {
    let t1 = (lo - o) * inv;
    let t2 = (hi - o) * inv;
    if t1.is_nan() || t2.is_nan() {
        (f32::NEG_INFINITY, f32::INFINITY)
    } else {
        (t1.min(t2), t1.max(t2))
    }
}

/// The slab test of a ray against an axis-aligned box (Kay and Kajiya):
/// `(t_near, t_far)` of the part of the ray inside the box, clipped to
/// `[t_min, t_max]`, or `None` when that part is empty. `inv_dir` is
/// `1 / direction` per component; an axis-parallel ray has an infinite
/// component and is handled without NaN (a ray lying in a face plane
/// counts as inside). The interval is widened by [`SLAB_SLACK`] so that a
/// ray that grazes an edge or corner of the box is never culled by
/// rounding. An empty box ([`Aabb::EMPTY`]) always misses.
#[inline]
pub fn ray_aabb(
    origin: Vec3,
    inv_dir: Vec3,
    bounds: &Aabb,
    t_min: f32,
    t_max: f32,
) -> Option<(f32, f32)> {
    if bounds.is_empty() {
        return None;
    }
    let (x0, x1) = slab(origin.x, inv_dir.x, bounds.min.x, bounds.max.x);
    let (y0, y1) = slab(origin.y, inv_dir.y, bounds.min.y, bounds.max.y);
    let (z0, z1) = slab(origin.z, inv_dir.z, bounds.min.z, bounds.max.z);
    let lo = x0.max(y0).max(z0);
    let hi = x1.min(y1).min(z1);
    let (lo, hi) = widen(lo, hi);
    let (lo, hi) = (lo.max(t_min), hi.min(t_max));
    (lo <= hi).then_some((lo, hi))
}

/// A ray with everything traversal needs computed once: the inverse
/// direction for slab tests and the watertight triangle set-up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PreparedRay {
    /// The ray itself.
    pub ray: Ray,
    /// `1 / direction` per component (±∞ for a zero component).
    pub inv_dir: Vec3,
    /// The per-ray part of the watertight triangle test.
    pub watertight: WatertightRay,
}

impl PreparedRay {
    /// Prepares `ray`.
    #[inline]
    pub fn new(ray: &Ray) -> PreparedRay {
        PreparedRay {
            ray: *ray,
            inv_dir: ray.direction.recip(),
            watertight: WatertightRay::new(ray),
        }
    }

    /// The slab interval `(lo, hi)` of the ray in `bounds`, widened by
    /// [`SLAB_SLACK`] but not clipped to any `t` range: the ray may hit the
    /// box when `max(lo, t_min) ≤ min(hi, t_max)`. SIMD over the three
    /// axes; the same NaN rule as [`ray_aabb`].
    #[inline(always)]
    pub fn slab_interval(&self, min: Vec3, max: Vec3) -> (f32, f32) {
        slab_interval_a(
            Vec3A::from(self.ray.origin),
            Vec3A::from(self.inv_dir),
            min,
            max,
        )
    }
}

/// [`PreparedRay::slab_interval`] with the origin and inverse direction
/// already in SIMD registers (traversal loops keep them there).
#[inline(always)]
fn slab_interval_a(o: Vec3A, inv: Vec3A, min: Vec3, max: Vec3) -> (f32, f32) {
    let t1 = (Vec3A::from(min) - o) * inv;
    let t2 = (Vec3A::from(max) - o) * inv;
    let nan = t1.is_nan_mask() | t2.is_nan_mask();
    let lo = Vec3A::select(nan, Vec3A::NEG_INFINITY, t1.min(t2));
    let hi = Vec3A::select(nan, Vec3A::INFINITY, t1.max(t2));
    let lo = lo.max_element();
    let hi = hi.min_element();
    widen(lo, hi)
}

/// Widens `[lo, hi]` by [`SLAB_SLACK`] relative to each end, multiplying
/// rather than adding so that infinite ends stay infinite (∞ − ∞ = NaN).
#[inline(always)]
fn widen(lo: f32, hi: f32) -> (f32, f32) {
    (
        lo * (1.0 - SLAB_SLACK * lo.signum()),
        hi * (1.0 + SLAB_SLACK * hi.signum()),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ray(o: [f32; 3], d: [f32; 3]) -> Ray {
        Ray::new(Vec3::from(o), Vec3::from(d))
    }

    const INF: f32 = f32::INFINITY;

    #[test]
    fn plane_hit_parallel_and_behind() {
        // The plane z = 2, i.e. (0, 0, 1, −2).
        let p = Vec4::new(0.0, 0.0, 1.0, -2.0);
        assert_eq!(
            ray_plane(&ray([0.0; 3], [0.0, 0.0, 1.0]), p, 0.0, INF),
            Some(2.0)
        );
        assert_eq!(
            ray_plane(&ray([0.0; 3], [0.0, 0.0, 4.0]), p, 0.0, INF),
            Some(0.5)
        );
        // Parallel, off the plane and in it.
        assert_eq!(
            ray_plane(&ray([0.0; 3], [1.0, 0.0, 0.0]), p, 0.0, INF),
            None
        );
        assert_eq!(
            ray_plane(&ray([0.0, 0.0, 2.0], [1.0, 1.0, 0.0]), p, 0.0, INF),
            None
        );
        // Behind the origin: t = −2.
        assert_eq!(
            ray_plane(&ray([0.0; 3], [0.0, 0.0, -1.0]), p, 0.0, INF),
            None
        );
        assert_eq!(
            ray_plane(&ray([0.0; 3], [0.0, 0.0, -1.0]), p, -INF, INF),
            None
        );
        // The interval is (t_min, t_max].
        assert_eq!(
            ray_plane(&ray([0.0; 3], [0.0, 0.0, 1.0]), p, 0.0, 2.0),
            Some(2.0)
        );
        assert_eq!(
            ray_plane(&ray([0.0; 3], [0.0, 0.0, 1.0]), p, 2.0, 3.0),
            None
        );
        assert_eq!(
            ray_plane(&ray([0.0; 3], [0.0, 0.0, 1.0]), p, 0.0, 1.9),
            None
        );
    }

    #[test]
    fn notes_barycentric_example() {
        // T = [[−1, 3], [−3, −3]] = [A − C | B − C] with C at the origin;
        // P − C = (0, −2) ⇒ (α, β, γ) = (1/2, 1/6, 1/3).
        let c = Vec2::new(5.0, 7.0);
        let a = c + Vec2::new(-1.0, -3.0);
        let b = c + Vec2::new(3.0, -3.0);
        let p = c + Vec2::new(0.0, -2.0);
        let w = barycentric_2d(p, a, b, c).unwrap();
        assert!(
            (w - Vec3::new(0.5, 1.0 / 6.0, 1.0 / 3.0))
                .abs()
                .max_element()
                < 1e-6
        );
        // And P = α A + β B + γ C.
        let back = a * w.x + b * w.y + c * w.z;
        assert!((back - p).length() < 1e-5);
        // Degenerate: collinear points.
        assert_eq!(barycentric_2d(p, a, a, c), None);
    }

    #[test]
    fn notes_example_as_a_ray_hit() {
        // The same triangle in the plane z = −1, hit from the origin.
        let z = -1.0;
        let (a, b, c) = (
            Vec3::new(-1.0, -3.0, z),
            Vec3::new(3.0, -3.0, z),
            Vec3::new(0.0, 0.0, z),
        );
        let r = ray([0.0; 3], [0.0, -2.0, z]);
        for f in [ray_triangle_barycentric, ray_triangle_watertight] {
            let (t, u, v) = f(&r, a, b, c, 0.0, INF).unwrap();
            assert!((t - 1.0).abs() < 1e-6);
            assert!((u - 1.0 / 6.0).abs() < 1e-6, "β = {u}");
            assert!((v - 1.0 / 3.0).abs() < 1e-6, "γ = {v}");
        }
    }

    fn tri() -> (Vec3, Vec3, Vec3) {
        (
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::new(1.0, 0.0, -1.0),
            Vec3::new(0.0, 1.0, -1.0),
        )
    }

    #[test]
    fn triangle_edges_vertices_both_windings() {
        let (a, b, c) = tri();
        for f in [ray_triangle_barycentric, ray_triangle_watertight] {
            // Interior, both windings.
            let r = ray([0.25, 0.25, 0.0], [0.0, 0.0, -1.0]);
            assert!(f(&r, a, b, c, 0.0, INF).is_some());
            assert!(f(&r, a, c, b, 0.0, INF).is_some());
            // Exactly on the edges and the vertices.
            for p in [
                [0.5, 0.0],
                [0.0, 0.5],
                [0.5, 0.5],
                [0.0, 0.0],
                [1.0, 0.0],
                [0.0, 1.0],
            ] {
                let r = ray([p[0], p[1], 0.0], [0.0, 0.0, -1.0]);
                assert!(f(&r, a, b, c, 0.0, INF).is_some(), "{p:?}");
            }
            // Just outside.
            let r = ray([0.5001, 0.5001, 0.0], [0.0, 0.0, -1.0]);
            assert!(f(&r, a, b, c, 0.0, INF).is_none());
            let r = ray([-0.0001, 0.5, 0.0], [0.0, 0.0, -1.0]);
            assert!(f(&r, a, b, c, 0.0, INF).is_none());
            // Behind the origin, and beyond t_max.
            let r = ray([0.25, 0.25, 0.0], [0.0, 0.0, 1.0]);
            assert!(f(&r, a, b, c, 0.0, INF).is_none());
            let r = ray([0.25, 0.25, 0.0], [0.0, 0.0, -1.0]);
            assert!(f(&r, a, b, c, 0.0, 0.5).is_none());
            assert!(f(&r, a, b, c, 0.0, 1.0).is_some());
            // In the triangle's plane.
            let r = ray([-1.0, 0.25, -1.0], [1.0, 0.0, 0.0]);
            assert!(f(&r, a, b, c, 0.0, INF).is_none());
        }
    }

    #[test]
    fn watertight_barycentrics_are_weights_of_b_and_c() {
        let (a, b, c) = tri();
        let r = ray([0.2, 0.3, 1.0], [0.0, 0.0, -1.0]);
        let (t, u, v) = ray_triangle_watertight(&r, a, b, c, 0.0, INF).unwrap();
        assert!((t - 2.0).abs() < 1e-6);
        assert!((u - 0.2).abs() < 1e-6 && (v - 0.3).abs() < 1e-6);
        // Oblique ray in every dominant axis and sign.
        for d in [
            [0.1, 0.2, -1.0],
            [0.9, 0.1, -0.5],
            [-0.2, 0.7, -0.3],
            [0.0, 0.0, -1.0],
        ] {
            let d = Vec3::from(d);
            let target = a * 0.3 + b * 0.5 + c * 0.2;
            let r = Ray::new(target - d * 3.0, d);
            let (t, u, v) = ray_triangle_watertight(&r, a, b, c, 0.0, INF).unwrap();
            assert!((t - 3.0).abs() < 1e-5, "{d} {t}");
            assert!(
                (u - 0.5).abs() < 1e-5 && (v - 0.2).abs() < 1e-5,
                "{d} {u} {v}"
            );
        }
    }

    #[test]
    fn degenerate_triangles_and_rays_miss() {
        let p = Vec3::new(0.0, 0.0, -1.0);
        let q = Vec3::new(1.0, 1.0, -1.0);
        let r = ray([0.5, 0.5, 0.0], [0.0, 0.0, -1.0]);
        for f in [ray_triangle_barycentric, ray_triangle_watertight] {
            // Zero area: a point, and a segment the ray goes through.
            assert!(f(&r, p, p, p, 0.0, INF).is_none());
            assert!(f(&r, p, q, (p + q) * 0.5, 0.0, INF).is_none());
            // Zero and NaN directions, NaN vertices.
            let (a, b, c) = tri();
            assert!(f(&ray([0.2, 0.2, 0.0], [0.0; 3]), a, b, c, 0.0, INF).is_none());
            assert!(f(&ray([0.2, 0.2, 0.0], [f32::NAN; 3]), a, b, c, 0.0, INF).is_none());
            assert!(f(&r, Vec3::NAN, b, c, 0.0, INF).is_none());
        }
    }

    #[test]
    fn watertight_double_precision_fallback_on_shared_edge() {
        // Two triangles sharing the diagonal of a square; a ray exactly
        // through the diagonal at an awkward point hits at least one.
        let (a, b, c, d) = (
            Vec3::new(0.1, 0.1, -3.0),
            Vec3::new(0.7, 0.1, -3.0),
            Vec3::new(0.7, 0.7, -3.0),
            Vec3::new(0.1, 0.7, -3.0),
        );
        let mut hits = 0;
        let mut all = 0;
        for i in 0..=64 {
            let s = i as f32 / 64.0;
            let p = a + (c - a) * s;
            let r = Ray::new(Vec3::new(0.3, 0.2, 1.0), p - Vec3::new(0.3, 0.2, 1.0));
            let h1 = ray_triangle_watertight(&r, a, b, c, 0.0, INF).is_some();
            let h2 = ray_triangle_watertight(&r, a, c, d, 0.0, INF).is_some();
            all += 1;
            hits += usize::from(h1 || h2);
        }
        assert_eq!(hits, all);
    }

    #[test]
    fn sphere_cases() {
        let c = Vec3::new(0.0, 0.0, -5.0);
        // Through the centre: near root 4.
        let r = ray([0.0; 3], [0.0, 0.0, -1.0]);
        assert_eq!(ray_sphere(&r, c, 1.0, 0.0, INF), Some(4.0));
        // Non-unit direction: t in its units.
        let r2 = ray([0.0; 3], [0.0, 0.0, -2.0]);
        assert_eq!(ray_sphere(&r2, c, 1.0, 0.0, INF), Some(2.0));
        // The far root when t_min passes the near one.
        assert_eq!(ray_sphere(&r, c, 1.0, 4.5, INF), Some(6.0));
        // Origin inside: the far root.
        let r = ray([0.0, 0.0, -5.0], [0.0, 1.0, 0.0]);
        assert_eq!(ray_sphere(&r, c, 2.0, 0.0, INF), Some(2.0));
        // Behind: both roots negative.
        let r = ray([0.0; 3], [0.0, 0.0, 1.0]);
        assert_eq!(ray_sphere(&r, c, 1.0, 0.0, INF), None);
        // Tangent: one root, at the touching point.
        let r = ray([1.0, 0.0, 0.0], [0.0, 0.0, -1.0]);
        assert_eq!(ray_sphere(&r, c, 1.0, 0.0, INF), Some(5.0));
        // Just past the tangent: miss.
        let r = ray([1.0001, 0.0, 0.0], [0.0, 0.0, -1.0]);
        assert_eq!(ray_sphere(&r, c, 1.0, 0.0, INF), None);
        // Zero direction, NaN radius.
        assert_eq!(ray_sphere(&ray([0.0; 3], [0.0; 3]), c, 1.0, 0.0, INF), None);
        let r = ray([0.0; 3], [0.0, 0.0, -1.0]);
        assert_eq!(ray_sphere(&r, c, f32::NAN, 0.0, INF), None);
    }

    #[test]
    fn sphere_far_away_is_stable() {
        // A small sphere far away: the naive b² − ac cancels catastrophically.
        let c = Vec3::new(0.0, 0.0, -1.0e4);
        let r = ray([0.0; 3], [0.0, 0.0, -1.0]);
        let t = ray_sphere(&r, c, 0.01, 0.0, INF).unwrap();
        assert!((t - (1.0e4 - 0.01)).abs() < 2e-3, "{t}");
        let r = ray([0.009, 0.0, 0.0], [0.0, 0.0, -1.0]);
        assert!(ray_sphere(&r, c, 0.01, 0.0, INF).is_some());
    }

    #[test]
    fn aabb_slabs() {
        let b = Aabb {
            min: Vec3::splat(-1.0),
            max: Vec3::splat(1.0),
        };
        let hit = |o: [f32; 3], d: [f32; 3]| {
            let d = Vec3::from(d);
            ray_aabb(Vec3::from(o), d.recip(), &b, 0.0, INF)
        };
        let (n, f) = hit([0.0, 0.0, 5.0], [0.0, 0.0, -1.0]).unwrap();
        assert!((n - 4.0).abs() < 1e-3 && (f - 6.0).abs() < 1e-3);
        // Inside: t_near clipped to t_min.
        assert_eq!(hit([0.0; 3], [0.0, 0.0, -1.0]).unwrap().0, 0.0);
        // Axis-parallel, outside in x: miss.
        assert!(hit([2.0, 0.0, 5.0], [0.0, 0.0, -1.0]).is_none());
        // Axis-parallel with the origin exactly on a face plane (0 · ∞).
        assert!(hit([1.0, 0.0, 5.0], [0.0, 0.0, -1.0]).is_some());
        assert!(hit([-1.0, 1.0, 5.0], [0.0, 0.0, -1.0]).is_some());
        assert!(hit([1.0, 0.0, 5.0], [-0.0, 0.0, -1.0]).is_some());
        // Grazing a corner diagonally.
        assert!(hit([2.0, 0.0, 2.0], [-1.0, 0.0, -1.0]).is_some());
        assert!(hit([2.0, 1.0, 2.0], [-1.0, 0.0, -1.0]).is_some());
        assert!(hit([2.0, 0.0, 2.001], [-1.0, 0.0, -1.0]).is_some());
        assert!(hit([2.0, 0.0, 2.01], [-1.0, 0.0, 1.0]).is_none());
        // Along a face plane, and along an edge line.
        assert!(hit([3.0, 1.0, 0.0], [-1.0, 0.0, 0.0]).is_some());
        assert!(hit([3.0, 1.0, 1.0], [-1.0, 0.0, 0.0]).is_some());
        // Behind.
        assert!(hit([0.0, 0.0, 5.0], [0.0, 0.0, 1.0]).is_none());
        // Empty box.
        assert!(ray_aabb(Vec3::ZERO, Vec3::ONE, &Aabb::EMPTY, 0.0, INF).is_none());
        // The prepared SIMD interval agrees.
        let pr = PreparedRay::new(&ray([1.0, 0.0, 5.0], [0.0, 0.0, -1.0]));
        let (lo, hi) = pr.slab_interval(b.min, b.max);
        assert!(lo <= hi && (lo - 4.0).abs() < 1e-3 && (hi - 6.0).abs() < 1e-3);
    }
}
