//! Contract suite of the spatial-subdivision acceleration structures (uniform
//! grid, hierarchical grid, octree, kd-tree with SAH and with the notes'
//! round-robin median split) against a brute-force oracle, plus checks
//! specific to each structure.
//!
//! The primitives here are the test's own (triangles by Möller–Trumbore and
//! analytic spheres), so the suite does not depend on the library's
//! intersection module.

use glam::Vec3;
use pinhole::geometry::Aabb;
use pinhole::trace::accel::common::{AccelStats, TraversalCounters};
use pinhole::trace::accel::grid::{Grid, GridOptions};
use pinhole::trace::accel::hgrid::{HGrid, HGridOptions};
use pinhole::trace::accel::kdtree::{auto_depth_limit, KdOptions, KdSplit, KdTree};
use pinhole::trace::accel::octree::{Octree, OctreeOptions};
use pinhole::trace::accel::{Accel, Primitives};
use pinhole::trace::{Hit, Ray};
use proptest::prelude::*;

// ---------------------------------------------------------------------------
// Test primitives and the oracle.

#[derive(Clone, Copy, Debug)]
enum Shape {
    Tri([Vec3; 3]),
    Sphere(Vec3, f32),
}

#[derive(Clone, Debug, Default)]
struct Shapes(Vec<Shape>);

/// Möller–Trumbore. Rays nearly in the triangle's plane (and zero-area
/// triangles) are misses: their `t` would be dominated by rounding.
fn ray_triangle(tri: &[Vec3; 3], ray: &Ray, t_min: f32, t_max: f32) -> Option<(f32, f32, f32)> {
    let [a, b, c] = *tri;
    let (e1, e2) = (b - a, c - a);
    let p = ray.direction.cross(e2);
    let det = e1.dot(p);
    let scale = e1.cross(e2).length() * ray.direction.length();
    if det.is_nan() || det.abs() <= 1e-4 * scale || scale == 0.0 {
        return None;
    }
    let inv = 1.0 / det;
    let s = ray.origin - a;
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = ray.direction.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = e2.dot(q) * inv;
    (t > t_min && t < t_max).then_some((t, u, v))
}

/// The nearest root of |o + t d − c|² = r² in (t_min, t_max).
fn ray_sphere(c: Vec3, r: f32, ray: &Ray, t_min: f32, t_max: f32) -> Option<(f32, f32, f32)> {
    let oc = ray.origin - c;
    let a = ray.direction.length_squared();
    let b = oc.dot(ray.direction);
    let cc = oc.length_squared() - r * r;
    let disc = b * b - a * cc;
    if disc.is_nan() || disc < 0.0 || a == 0.0 {
        return None;
    }
    let sq = disc.sqrt();
    [(-b - sq) / a, (-b + sq) / a]
        .into_iter()
        .find(|&t| t > t_min && t < t_max)
        .map(|t| (t, 0.0, 0.0))
}

impl Primitives for Shapes {
    fn len(&self) -> usize {
        self.0.len()
    }
    fn bounds(&self, i: usize) -> Aabb {
        match self.0[i] {
            Shape::Tri(t) => Aabb::from_points(t.iter()),
            Shape::Sphere(c, r) => Aabb {
                min: c - Vec3::splat(r),
                max: c + Vec3::splat(r),
            },
        }
    }
    /// The structures rely on a hit lying in its primitive's bounds (up to
    /// rounding). Möller–Trumbore on a sliver triangle (the scenes' nearly
    /// collinear ones) can put `t` far off the sliver; such a hit is
    /// dropped here, as a watertight test would not produce it.
    fn intersect(&self, i: usize, ray: &Ray, t_min: f32, t_max: f32) -> Option<(f32, f32, f32)> {
        let hit = match &self.0[i] {
            Shape::Tri(t) => ray_triangle(t, ray, t_min, t_max),
            Shape::Sphere(c, r) => ray_sphere(*c, *r, ray, t_min, t_max),
        }?;
        let b = self.bounds(i);
        let p = ray.at(hit.0);
        let magnitude = b
            .min
            .abs()
            .max(b.max.abs())
            .max(ray.origin.abs())
            .max_element();
        let tol = Vec3::splat(4e-7 * magnitude);
        (p.cmpge(b.min - tol).all() && p.cmple(b.max + tol).all()).then_some(hit)
    }
}

/// Brute force: every primitive, the smallest `t`, ties to the lower index.
fn brute(prims: &dyn Primitives, ray: &Ray, t_min: f32, t_max: f32) -> Option<Hit> {
    let mut best: Option<Hit> = None;
    for i in 0..prims.len() {
        if let Some((t, u, v)) = prims.intersect(i, ray, t_min, t_max) {
            let closer = match best {
                Some(b) => t < b.t,
                None => true,
            };
            if closer {
                best = Some(Hit {
                    t,
                    primitive: i as u32,
                    u,
                    v,
                });
            }
        }
    }
    best
}

// ---------------------------------------------------------------------------
// Deterministic random scenes and rays (proptest draws the seed).

/// SplitMix64: small, deterministic, good enough for test geometry.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn f(&mut self) -> f32 {
        (self.next() >> 40) as f32 / (1u64 << 24) as f32
    }
    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.f()
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn vec(&mut self, lo: f32, hi: f32) -> Vec3 {
        Vec3::new(self.range(lo, hi), self.range(lo, hi), self.range(lo, hi))
    }
    fn unit(&mut self) -> Vec3 {
        loop {
            let v = self.vec(-1.0, 1.0);
            let l = v.length_squared();
            if l > 1e-4 && l <= 1.0 {
                return v / l.sqrt();
            }
        }
    }
}

fn small_tri(rng: &mut Rng, center: Vec3, size: f32) -> Shape {
    Shape::Tri([
        center + rng.vec(-size, size),
        center + rng.vec(-size, size),
        center + rng.vec(-size, size),
    ])
}

/// A UV sphere of triangles (the stadium's hull), facing inwards or out.
fn hull(radius: f32, stacks: u32, slices: u32) -> Vec<Shape> {
    let p = |i: u32, j: u32| {
        let th = std::f32::consts::PI * i as f32 / stacks as f32;
        let ph = 2.0 * std::f32::consts::PI * j as f32 / slices as f32;
        radius * Vec3::new(th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin())
    };
    let mut out = Vec::new();
    for i in 0..stacks {
        for j in 0..slices {
            let (a, b, c, d) = (p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1));
            if i > 0 {
                out.push(Shape::Tri([a, b, d]));
            }
            if i + 1 < stacks {
                out.push(Shape::Tri([b, c, d]));
            }
        }
    }
    out
}

/// A dense cluster of `n` tiny triangles in a box of half-size `half` around
/// `center`, inside a sphere of radius 100 of large triangles.
fn teapot_in_stadium(rng: &mut Rng, n: usize, center: Vec3, half: f32) -> Shapes {
    let mut v = hull(100.0, 8, 16);
    for _ in 0..n {
        let c = center + rng.vec(-half, half);
        v.push(small_tri(rng, c, half * 0.1));
    }
    Shapes(v)
}

/// The kinds of scene of the contract suite.
const SCENE_KINDS: usize = 7;

fn scene(kind: usize, n: usize, rng: &mut Rng) -> Shapes {
    let mut v = Vec::new();
    match kind {
        // Uniform random small triangles.
        0 => {
            for _ in 0..n {
                let c = rng.vec(-10.0, 10.0);
                let size = rng.range(0.05, 1.0);
                v.push(small_tri(rng, c, size));
            }
        }
        // Clustered triangles.
        1 => {
            let centers: Vec<Vec3> = (0..3).map(|_| rng.vec(-10.0, 10.0)).collect();
            for _ in 0..n {
                let c = centers[rng.below(3)] + rng.vec(-0.3, 0.3);
                v.push(small_tri(rng, c, 0.05));
            }
        }
        // Teapot in a stadium.
        2 => {
            let center = rng.vec(-1.0, 1.0);
            return teapot_in_stadium(rng, n, center, 0.01);
        }
        // Degenerate zero-area triangles among ordinary ones.
        3 => {
            for i in 0..n {
                let a = rng.vec(-5.0, 5.0);
                let b = rng.vec(-5.0, 5.0);
                v.push(match i % 4 {
                    0 => Shape::Tri([a, a, a]),
                    1 => Shape::Tri([a, b, (a + b) * 0.5]),
                    2 => Shape::Tri([a, a, b]),
                    _ => small_tri(rng, a, 1.0),
                });
            }
        }
        // Triangles lying exactly in the planes x, y or z = integer of a
        // [0, 16]³ box (pinned by two tiny corner triangles): cell and
        // node boundaries of power-of-two subdivisions, and kd split planes.
        4 => {
            v.push(Shape::Tri([Vec3::ZERO, Vec3::X * 0.5, Vec3::Y * 0.5]));
            let far = Vec3::splat(16.0);
            v.push(Shape::Tri([far, far - Vec3::X * 0.5, far - Vec3::Z * 0.5]));
            for _ in 0..n {
                let axis = rng.below(3);
                let k = rng.below(17) as f32;
                let mut pts = [Vec3::ZERO; 3];
                for p in &mut pts {
                    // Half-integer coordinates are exact in f32.
                    *p = Vec3::new(
                        rng.below(33) as f32 * 0.5,
                        rng.below(33) as f32 * 0.5,
                        rng.below(33) as f32 * 0.5,
                    );
                    p[axis] = k;
                }
                v.push(Shape::Tri(pts));
            }
        }
        // Spheres.
        5 => {
            for _ in 0..n {
                v.push(Shape::Sphere(rng.vec(-10.0, 10.0), rng.range(0.05, 2.0)));
            }
        }
        // Spheres and triangles of very different sizes.
        _ => {
            for i in 0..n {
                let c = rng.vec(-10.0, 10.0);
                v.push(if i % 2 == 0 {
                    Shape::Sphere(c, rng.range(0.01, 3.0))
                } else {
                    let size = rng.range(0.01, 6.0);
                    small_tri(rng, c, size)
                });
            }
        }
    }
    Shapes(v)
}

fn scene_bounds(s: &Shapes) -> Aabb {
    (0..s.len()).fold(Aabb::EMPTY, |b, i| b.union(&s.bounds(i)))
}

/// A ray and its interval.
#[derive(Clone, Copy, Debug)]
struct Query {
    ray: Ray,
    t_min: f32,
    t_max: f32,
}

fn rays(s: &Shapes, rng: &mut Rng, count: usize, integer_origins: bool) -> Vec<Query> {
    let b = scene_bounds(s);
    let (c, e) = (b.center(), (b.max - b.min).max(Vec3::splat(1e-3)));
    let inside = |rng: &mut Rng| {
        let p = c + (rng.vec(-0.5, 0.5) * e);
        if integer_origins {
            p.round()
        } else {
            p
        }
    };
    let prim_center = |rng: &mut Rng| s.bounds(rng.below(s.len())).center();
    let mut out = Vec::with_capacity(count);
    for _ in 0..count {
        let (origin, direction) = match rng.below(7) {
            // Anywhere around the scene, any direction, any speed.
            0 => (
                c + rng.vec(-0.75, 0.75) * e,
                rng.unit() * 10f32.powf(rng.range(-2.0, 2.0)),
            ),
            // Aimed at a primitive, from outside the box.
            1 => {
                let o = c + rng.unit() * e.length();
                let target = prim_center(rng) + rng.vec(-0.01, 0.01) * e;
                (o, target - o)
            }
            // Axis-parallel, possibly in a boundary plane.
            2 => {
                let mut d = Vec3::ZERO;
                d[rng.below(3)] = if rng.f() < 0.5 { -1.0 } else { 1.0 } * rng.range(0.5, 2.0);
                let o = if rng.f() < 0.5 {
                    inside(rng) - d * e.max_element()
                } else {
                    inside(rng)
                };
                (o, d)
            }
            // Starting inside the box, at a primitive.
            3 => (prim_center(rng), rng.unit()),
            // Missing the box: outside, pointing away.
            4 => {
                let u = rng.unit();
                (c + u * e.length() * 2.0, u + rng.vec(-0.2, 0.2))
            }
            // Two moving axes, one zero.
            5 => {
                let mut d = rng.unit();
                d[rng.below(3)] = 0.0;
                (inside(rng), d)
            }
            // Aimed at a primitive from inside the box.
            _ => {
                let o = inside(rng);
                (o, prim_center(rng) - o)
            }
        };
        let t_min = match rng.below(3) {
            0 => 0.0,
            1 => 1e-4,
            _ => rng.range(0.0, 2.0),
        };
        let t_max = match rng.below(3) {
            0 | 1 => f32::INFINITY,
            _ => t_min + rng.range(0.0, 2.0) * e.length() / direction.length().max(1e-6),
        };
        out.push(Query {
            ray: Ray::new(origin, direction),
            t_min,
            t_max,
        });
    }
    out
}

// ---------------------------------------------------------------------------
// The structures under test, behind one table.

/// A built structure with its counted queries.
trait Counted: Accel {
    fn intersect_c(
        &self,
        p: &dyn Primitives,
        r: &Ray,
        t0: f32,
        t1: f32,
        c: &mut TraversalCounters,
    ) -> Option<Hit>;
    fn occluded_c(
        &self,
        p: &dyn Primitives,
        r: &Ray,
        t0: f32,
        t1: f32,
        c: &mut TraversalCounters,
    ) -> bool;
    fn stats_(&self) -> AccelStats;
}

macro_rules! counted {
    ($t:ty) => {
        impl Counted for $t {
            fn intersect_c(
                &self,
                p: &dyn Primitives,
                r: &Ray,
                t0: f32,
                t1: f32,
                c: &mut TraversalCounters,
            ) -> Option<Hit> {
                self.intersect_counted(p, r, t0, t1, c)
            }
            fn occluded_c(
                &self,
                p: &dyn Primitives,
                r: &Ray,
                t0: f32,
                t1: f32,
                c: &mut TraversalCounters,
            ) -> bool {
                self.occluded_counted(p, r, t0, t1, c)
            }
            fn stats_(&self) -> AccelStats {
                self.stats()
            }
        }
    };
}

counted!(Grid);
counted!(HGrid);
counted!(Octree);
counted!(KdTree);

type Builder = fn(&Shapes) -> Box<dyn Counted>;

fn structures() -> Vec<(&'static str, Builder)> {
    vec![
        ("grid", |s| Box::new(Grid::build(s).unwrap())),
        ("hgrid", |s| Box::new(HGrid::build(s).unwrap())),
        // Nesting at every chance, to exercise deep levels on small scenes.
        ("hgrid-eager", |s| {
            Box::new(
                HGrid::build_with(
                    s,
                    &HGridOptions {
                        max_leaf: 2,
                        max_depth: 4,
                        ..HGridOptions::default()
                    },
                )
                .unwrap(),
            )
        }),
        ("octree", |s| Box::new(Octree::build(s).unwrap())),
        ("octree-eager", |s| {
            Box::new(
                Octree::build_with(
                    s,
                    &OctreeOptions {
                        max_leaf: 1,
                        ..OctreeOptions::default()
                    },
                )
                .unwrap(),
            )
        }),
        ("kd-sah", |s| Box::new(KdTree::build(s).unwrap())),
        ("kd-median", |s| {
            Box::new(KdTree::build_with(s, &KdOptions::round_robin_median()).unwrap())
        }),
        ("kd-median-fine", |s| {
            Box::new(
                KdTree::build_with(
                    s,
                    &KdOptions {
                        max_leaf: 1,
                        ..KdOptions::round_robin_median()
                    },
                )
                .unwrap(),
            )
        }),
    ]
}

/// Checks one structure against the oracle on every query; returns the
/// first disagreement.
fn check(
    name: &str,
    accel: &dyn Counted,
    s: &Shapes,
    queries: &[Query],
) -> Result<(), TestCaseError> {
    for q in queries {
        let want = brute(s, &q.ray, q.t_min, q.t_max);
        let got = accel.intersect(s, &q.ray, q.t_min, q.t_max);
        prop_assert_eq!(got, want, "{}: closest hit of {:?}", name, q);
        let occ = accel.occluded(s, &q.ray, q.t_min, q.t_max);
        prop_assert_eq!(occ, want.is_some(), "{}: occluded for {:?}", name, q);
        let mut c = TraversalCounters::default();
        prop_assert_eq!(
            accel.intersect_c(s, &q.ray, q.t_min, q.t_max, &mut c),
            want,
            "{}: counted closest hit of {:?}",
            name,
            q
        );
        prop_assert_eq!(
            accel.occluded_c(s, &q.ray, q.t_min, q.t_max, &mut c),
            want.is_some(),
            "{}: counted occluded for {:?}",
            name,
            q
        );
    }
    Ok(())
}

fn contract(kind: usize, n: usize, seed: u64) -> Result<(), TestCaseError> {
    let mut rng = Rng(seed);
    let s = scene(kind, n, &mut rng);
    let queries = rays(&s, &mut rng, 48, kind == 4);
    for (name, build) in structures() {
        let accel = build(&s);
        check(name, accel.as_ref(), &s, &queries)?;
    }
    Ok(())
}

/// Cases proptest once found (the sliver-triangle hit off its box; the tie
/// rule on coplanar triangles), kept as plain tests.
#[test]
fn regressions() {
    contract(3, 158, 18178317045889451778).unwrap();
    contract(4, 122, 6602492307727181000).unwrap();
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn every_structure_matches_brute_force(
        kind in 0..SCENE_KINDS,
        n in 1usize..160,
        seed in any::<u64>(),
    ) {
        contract(kind, n, seed)?;
    }
}

/// Each scene kind at a larger size, so deep trees and fine grids are hit.
#[test]
fn every_structure_matches_brute_force_on_larger_scenes() {
    for kind in 0..SCENE_KINDS {
        for seed in 0..3u64 {
            contract(kind, 1500, seed * 7919 + kind as u64).unwrap();
        }
    }
}

/// The misses a hit test cannot see: empty scenes, broken rays, primitives
/// with unusable bounds.
#[test]
fn empty_scenes_invalid_rays_and_unusable_bounds_do_not_panic() {
    let empty = Shapes::default();
    let mut rng = Rng(5);
    let good = scene(0, 50, &mut rng);
    let mut with_nan = good.clone();
    // All-NaN vertices make an empty box, an infinite sphere an infinite
    // one: both are left out. One NaN vertex leaves a finite box (min/max
    // skip NaN) and is kept; its test never hits.
    with_nan.0.push(Shape::Tri([Vec3::NAN; 3]));
    with_nan.0.push(Shape::Sphere(Vec3::ZERO, f32::INFINITY));
    with_nan
        .0
        .push(Shape::Tri([Vec3::NAN, Vec3::ZERO, Vec3::ONE]));
    let bad_rays = [
        Ray::new(Vec3::NAN, Vec3::X),
        Ray::new(Vec3::ZERO, Vec3::NAN),
        Ray::new(Vec3::INFINITY, Vec3::X),
        Ray::new(Vec3::ZERO, Vec3::new(f32::INFINITY, 0.0, 0.0)),
        Ray::new(Vec3::ZERO, Vec3::ZERO),
    ];
    for (name, build) in structures() {
        let a = build(&empty);
        assert_eq!(
            a.intersect(&empty, &Ray::new(Vec3::ZERO, Vec3::X), 0.0, f32::INFINITY),
            None
        );
        assert!(!a.occluded(&empty, &Ray::new(Vec3::ZERO, Vec3::X), 0.0, f32::INFINITY));
        let a = build(&with_nan);
        assert_eq!(a.stats_().skipped, 2, "{name}");
        for r in &bad_rays {
            assert_eq!(
                a.intersect(&with_nan, r, 0.0, f32::INFINITY),
                None,
                "{name} {r:?}"
            );
            assert!(
                !a.occluded(&with_nan, r, 0.0, f32::INFINITY),
                "{name} {r:?}"
            );
        }
        // NaN or reversed intervals hit nothing.
        let r = Ray::new(Vec3::splat(-20.0), Vec3::ONE);
        assert_eq!(a.intersect(&with_nan, &r, f32::NAN, 1e9), None, "{name}");
        assert_eq!(a.intersect(&with_nan, &r, 5.0, 1.0), None, "{name}");
        // The usable primitives still work.
        let queries = rays(&good, &mut rng, 64, false);
        for q in &queries {
            let want = brute(&good, &q.ray, q.t_min, q.t_max);
            assert_eq!(
                a.intersect(&with_nan, &q.ray, q.t_min, q.t_max),
                want,
                "{name}"
            );
        }
    }
}

// ---------------------------------------------------------------------------
// Uniform grid.

fn cube_scene(n: usize, seed: u64) -> Shapes {
    let mut rng = Rng(seed);
    let mut v = Vec::new();
    // Pin the box to [-10, 10]³ exactly.
    v.push(Shape::Sphere(Vec3::splat(-9.5), 0.5));
    v.push(Shape::Sphere(Vec3::splat(9.5), 0.5));
    for _ in 2..n {
        let c = rng.vec(-9.0, 9.0);
        v.push(small_tri(&mut rng, c, 0.3));
    }
    Shapes(v)
}

#[test]
fn grid_resolution_follows_the_cube_root_of_the_count() {
    for n in [8usize, 1000, 8000] {
        let s = cube_scene(n, n as u64);
        let g = Grid::build(&s).unwrap();
        let want = 2.0 * (n as f32).cbrt();
        for r in g.resolution() {
            assert!(
                (r as f32 - want).abs() <= 1.0,
                "n = {n}: {:?}, want ≈ {want}",
                g.resolution()
            );
        }
        assert_eq!(
            g.stats().nodes,
            g.resolution().iter().product::<u32>() as usize
        );
    }
    // A flat scene gets one layer of cells; an elongated one, cells in
    // proportion.
    let mut rng = Rng(3);
    let flat = Shapes(
        (0..1000)
            .map(|_| {
                let c = rng.vec(-10.0, 10.0) * Vec3::new(1.0, 1.0, 0.0);
                let mut t = [
                    c + rng.vec(-0.2, 0.2),
                    c + rng.vec(-0.2, 0.2),
                    c + rng.vec(-0.2, 0.2),
                ];
                for v in &mut t {
                    v.z = 0.0;
                }
                Shape::Tri(t)
            })
            .collect(),
    );
    let g = Grid::build(&flat).unwrap();
    let [x, y, z] = g.resolution();
    assert_eq!(z, 1);
    assert!(
        (x as i32 - 20).abs() <= 1 && (y as i32 - 20).abs() <= 1,
        "{:?}",
        g.resolution()
    );
    // The cell cap holds.
    let s = cube_scene(8000, 1);
    let opts = GridOptions {
        max_cells: 1000,
        ..GridOptions::default()
    };
    let g = Grid::build_with(&s, &opts).unwrap();
    assert!(g.stats().nodes <= 1000, "{:?}", g.resolution());
    assert!(g.stats().nodes >= 500, "{:?}", g.resolution());
}

#[test]
fn grid_cells_list_exactly_the_overlapping_primitives() {
    for kind in 0..SCENE_KINDS {
        let mut rng = Rng(kind as u64 + 100);
        let s = scene(kind, 400, &mut rng);
        let g = Grid::build(&s).unwrap();
        let res = g.resolution();
        let tol = 1e-4 * (g.bounds().max - g.bounds().min).max_element();
        let mut total = 0;
        let mut cells_of = vec![0usize; s.len()];
        for z in 0..res[2] {
            for y in 0..res[1] {
                for x in 0..res[0] {
                    let cb = g.cell_bounds([x, y, z]);
                    let listed = g.cell([x, y, z]);
                    total += listed.len();
                    let mut seen = std::collections::HashSet::new();
                    for &i in listed {
                        assert!(seen.insert(i), "kind {kind}: {i} twice in a cell");
                        cells_of[i as usize] += 1;
                        let b = s.bounds(i as usize);
                        // Listed ⇒ the box comes within the widening of the cell.
                        assert!(
                            b.min.cmple(cb.max + tol).all() && b.max.cmpge(cb.min - tol).all(),
                            "kind {kind}: {i} listed in a cell it does not overlap"
                        );
                    }
                    // Overlapping ⇒ listed.
                    for i in 0..s.len() {
                        let b = s.bounds(i);
                        if b.min.cmple(cb.max).all() && b.max.cmpge(cb.min).all() {
                            assert!(seen.contains(&(i as u32)), "kind {kind}: {i} missing");
                        }
                    }
                }
            }
        }
        assert_eq!(total, g.stats().references, "kind {kind}: occupancy sum");
        assert!(
            cells_of.iter().all(|&k| k >= 1),
            "kind {kind}: a primitive in no cell"
        );
        let empty = (0..res[2])
            .flat_map(|z| (0..res[1]).flat_map(move |y| (0..res[0]).map(move |x| [x, y, z])))
            .filter(|&c| g.cell(c).is_empty())
            .count();
        assert_eq!(empty, g.stats().empty_leaves);
    }
}

#[test]
fn grid_memory_stays_bounded_with_huge_primitives() {
    let mut s = cube_scene(2000, 9);
    // Long thin diagonals: each box covers the whole grid.
    for i in 0..200 {
        let f = i as f32 * 0.01;
        s.0.push(Shape::Tri([
            Vec3::splat(-10.0 + f),
            Vec3::splat(10.0 - f),
            Vec3::new(-10.0, 10.0, f),
        ]));
    }
    let g = Grid::build(&s).unwrap();
    let n = s.len();
    assert!(g.stats().references <= 64 * n, "{:?}", g.stats());
    let mut rng = Rng(1);
    let queries = rays(&s, &mut rng, 200, false);
    check("grid", &g, &s, &queries).unwrap();
}

#[test]
fn grid_finds_triangles_lying_on_its_own_cell_boundaries() {
    // Build once to learn the cell planes, move triangles onto them (the
    // corner pins keep bounds and count, hence the planes, unchanged),
    // build again and shoot rays in and across those planes.
    let mut rng = Rng(77);
    let mut s = scene(4, 300, &mut rng);
    let g = Grid::build(&s).unwrap();
    let res = g.resolution();
    let planes = |a: usize, k: u32| {
        let mut c = [0; 3];
        if k < res[a] {
            c[a] = k;
            g.cell_bounds(c).min[a]
        } else {
            c[a] = res[a] - 1;
            g.cell_bounds(c).max[a]
        }
    };
    let mut axes = Vec::new();
    for shape in s.0.iter_mut().skip(2) {
        if let Shape::Tri(t) = shape {
            let a = rng.below(3);
            let k = 1 + rng.below(res[a].max(2) as usize - 1) as u32;
            let p = planes(a, k.min(res[a]));
            for v in t.iter_mut() {
                v[a] = p;
            }
            axes.push((a, p));
        }
    }
    let g2 = Grid::build(&s).unwrap();
    assert_eq!(g2.resolution(), res);
    assert_eq!(g2.bounds(), g.bounds());
    let mut queries = rays(&s, &mut rng, 300, false);
    // Axis-parallel rays lying in the planes.
    for &(a, p) in axes.iter().take(100) {
        let mut o = rng.vec(0.0, 16.0);
        o[a] = p;
        let mut d = Vec3::ZERO;
        d[(a + 1 + rng.below(2)) % 3] = 1.0;
        queries.push(Query {
            ray: Ray::new(o - d * 20.0, d),
            t_min: 0.0,
            t_max: f32::INFINITY,
        });
        // And crossing it at right angles.
        let mut d = Vec3::ZERO;
        d[a] = 1.0;
        queries.push(Query {
            ray: Ray::new(
                Vec3::new(
                    rng.range(0.0, 16.0),
                    rng.range(0.0, 16.0),
                    rng.range(0.0, 16.0),
                ) - d * 20.0,
                d,
            ),
            t_min: 0.0,
            t_max: f32::INFINITY,
        });
    }
    let hits = queries
        .iter()
        .filter(|q| brute(&s, &q.ray, q.t_min, q.t_max).is_some())
        .count();
    assert!(hits > 50, "the rays must hit something: {hits}");
    check("grid", &g2, &s, &queries).unwrap();
}

#[test]
fn grid_rejects_invalid_options() {
    let s = cube_scene(10, 1);
    for bad in [
        GridOptions {
            lambda: 0.0,
            ..GridOptions::default()
        },
        GridOptions {
            lambda: f32::NAN,
            ..GridOptions::default()
        },
        GridOptions {
            max_cells: 0,
            ..GridOptions::default()
        },
        GridOptions {
            max_references_per_primitive: -1.0,
            ..GridOptions::default()
        },
    ] {
        assert!(Grid::build_with(&s, &bad).is_err(), "{bad:?}");
    }
}

// ---------------------------------------------------------------------------
// Teapot in a stadium: the notes' case for non-uniform subdivision.

/// Mean primitives tested and cells/nodes visited per ray on a teapot in a
/// stadium, checking every answer against brute force on the way.
fn teapot_cost(name: &str, accel: &dyn Counted, s: &Shapes, queries: &[Query]) -> (f64, f64) {
    let mut c = TraversalCounters::default();
    for q in queries {
        let got = accel.intersect_c(s, &q.ray, q.t_min, q.t_max, &mut c);
        assert_eq!(got, brute(s, &q.ray, q.t_min, q.t_max), "{name}: {q:?}");
    }
    let n = queries.len() as f64;
    (c.primitives_tested as f64 / n, c.nodes_visited as f64 / n)
}

fn teapot_scene_and_rays() -> (Shapes, Vec<Query>) {
    let mut rng = Rng(2024);
    let s = teapot_in_stadium(&mut rng, 4000, Vec3::new(0.3, -0.2, 0.1), 0.01);
    // Rays from the stands towards the teapot, and from the teapot's
    // neighbourhood outwards: all of them pass through the teapot's cell.
    let mut queries = Vec::new();
    for i in 0..400 {
        let o = Vec3::new(0.3, -0.2, 0.1) + rng.unit() * if i % 2 == 0 { 60.0 } else { 0.05 };
        let target = Vec3::new(0.3, -0.2, 0.1) + rng.vec(-0.012, 0.012);
        queries.push(Query {
            ray: Ray::new(o, target - o),
            t_min: 0.0,
            t_max: f32::INFINITY,
        });
    }
    let hits = queries
        .iter()
        .filter(|q| brute(&s, &q.ray, q.t_min, q.t_max).is_some())
        .count();
    assert!(hits > 100, "the rays must hit the teapot: {hits}");
    (s, queries)
}

#[test]
fn teapot_in_a_stadium_nested_structures_test_far_fewer_primitives() {
    let (s, queries) = teapot_scene_and_rays();
    let grid = Grid::build(&s).unwrap();
    let (grid_prims, grid_cells) = teapot_cost("grid", &grid, &s, &queries);
    let hgrid = HGrid::build(&s).unwrap();
    let (h_prims, h_cells) = teapot_cost("hgrid", &hgrid, &s, &queries);
    let octree = Octree::build(&s).unwrap();
    let (o_prims, o_nodes) = teapot_cost("octree", &octree, &s, &queries);
    eprintln!(
        "octree {o_prims:.1} prims/{o_nodes:.1} nodes per ray ({:?})",
        octree.stats()
    );
    assert!(
        o_prims * 10.0 < grid_prims,
        "octree {o_prims} vs grid {grid_prims}"
    );
    for (name, opts) in [
        ("kd-sah", KdOptions::sah()),
        ("kd-median", KdOptions::round_robin_median()),
    ] {
        let kd = KdTree::build_with(&s, &opts).unwrap();
        let (k_prims, k_nodes) = teapot_cost(name, &kd, &s, &queries);
        eprintln!(
            "{name} {k_prims:.1} prims/{k_nodes:.1} nodes per ray ({:?})",
            kd.stats()
        );
        if opts.split == KdSplit::Sah {
            assert!(
                k_prims * 10.0 < grid_prims,
                "{name} {k_prims} vs grid {grid_prims}"
            );
        } else {
            // The notes' balanced median cannot cut the empty space around
            // the teapot: better than the uniform grid, far from SAH.
            assert!(
                k_prims < grid_prims,
                "{name} {k_prims} vs grid {grid_prims}"
            );
        }
    }
    eprintln!(
        "teapot in a stadium ({} prims): grid {grid_prims:.1} prims/{grid_cells:.1} cells per ray \
         ({:?}, {:?}); hgrid {h_prims:.1} prims/{h_cells:.1} cells ({} levels, {:?})",
        s.len(),
        grid.resolution(),
        grid.stats(),
        hgrid.level_count(),
        hgrid.stats()
    );
    // The uniform grid puts the whole teapot in a cell or a few.
    assert!(grid_prims > 500.0, "grid {grid_prims}");
    assert!(
        h_prims * 10.0 < grid_prims,
        "hgrid {h_prims} vs grid {grid_prims}"
    );
    assert!(hgrid.stats().max_depth >= 1, "{:?}", hgrid.stats());
}

#[test]
fn hgrid_nesting_respects_its_depth_limit_and_pays_its_way() {
    let (s, _) = teapot_scene_and_rays();
    for max_depth in 0..=3 {
        let h = HGrid::build_with(
            &s,
            &HGridOptions {
                max_depth,
                max_leaf: 4,
                ..HGridOptions::default()
            },
        )
        .unwrap();
        assert!(h.stats().max_depth <= max_depth, "{:?}", h.stats());
        assert_eq!(h.level_count() == 1, max_depth == 0);
    }
    // Many large overlapping triangles: subdividing their cells would not
    // separate them, so no level is added and memory stays flat.
    let mut walls = Vec::new();
    for i in 0..400 {
        let f = i as f32 * 0.001;
        walls.push(Shape::Tri([
            Vec3::new(-10.0, -10.0 + f, -10.0),
            Vec3::new(10.0, 10.0, -10.0 + f),
            Vec3::new(-10.0 + f, 10.0, 10.0),
        ]));
    }
    let walls = Shapes(walls);
    let h = HGrid::build(&walls).unwrap();
    assert_eq!(h.level_count(), 1, "{:?}", h.stats());
    assert!(HGrid::build_with(
        &walls,
        &HGridOptions {
            max_depth: 99,
            ..HGridOptions::default()
        }
    )
    .is_err());
}

// ---------------------------------------------------------------------------
// Octree.

#[test]
fn octree_depth_limit_is_respected_and_reached_when_nothing_separates() {
    // Forty coincident tiny triangles cannot be separated: the tree goes
    // exactly to its depth limit around them.
    let mut rng = Rng(8);
    let mut s = scene(0, 200, &mut rng);
    let t = [
        Vec3::splat(1.0),
        Vec3::new(1.001, 1.0, 1.0),
        Vec3::new(1.0, 1.001, 1.0),
    ];
    for _ in 0..40 {
        s.0.push(Shape::Tri(t));
    }
    for max_depth in [0, 1, 5, 12] {
        let o = Octree::build_with(
            &s,
            &OctreeOptions {
                max_depth,
                ..OctreeOptions::default()
            },
        )
        .unwrap();
        assert_eq!(o.stats().max_depth, max_depth, "{:?}", o.stats());
        let queries = rays(&s, &mut rng, 100, false);
        check("octree", &o, &s, &queries).unwrap();
    }
    let o = Octree::build(&s).unwrap();
    assert_eq!(o.stats().max_depth, OctreeOptions::default().max_depth);
    assert_eq!((o.stats().nodes - 1) % 8, 0, "children come in eights");
    assert!(Octree::build_with(
        &s,
        &OctreeOptions {
            max_depth: 99,
            ..OctreeOptions::default()
        }
    )
    .is_err());
    // A cube around the scene.
    let e = o.bounds().max - o.bounds().min;
    assert!(
        (e.x - e.y).abs() <= 1e-5 * e.x && (e.y - e.z).abs() <= 1e-5 * e.x,
        "{e}"
    );
}

#[test]
fn octree_memory_stays_bounded_with_huge_primitives() {
    let mut s = cube_scene(2000, 10);
    for i in 0..300 {
        let f = i as f32 * 0.01;
        s.0.push(Shape::Tri([
            Vec3::splat(-10.0 + f),
            Vec3::splat(10.0 - f),
            Vec3::new(-10.0, 10.0, f),
        ]));
    }
    let o = Octree::build(&s).unwrap();
    assert!(o.stats().references <= 64 * s.len(), "{:?}", o.stats());
    let mut rng = Rng(2);
    check("octree", &o, &s, &rays(&s, &mut rng, 200, false)).unwrap();
}

/// Many triangles fanned around one shared edge (a rounded box corner, a
/// cylinder's axis) can never be separated along it, so every cell along
/// the edge lists them all. Built depth first against one reference
/// budget, that edge's cells spent it all and the rest of the scene was
/// left in leaves of thousands (the built-in scene took 150 µs a ray).
#[test]
fn octree_shared_edges_do_not_starve_the_rest_of_the_scene() {
    let mut rng = Rng(77);
    let mut v = Vec::new();
    for _ in 0..4000 {
        let c = rng.vec(-3.5, 3.5);
        v.push(small_tri(&mut rng, c, 0.05));
    }
    for edge in 0..4 {
        let (x, z) = (edge as f32 - 1.6, 0.7 - edge as f32 * 0.4);
        for i in 0..32 {
            let a = std::f32::consts::FRAC_PI_2 * i as f32 / 32.0;
            let r = Vec3::new(-a.cos(), 0.0, -a.sin()) * 0.3;
            let (lo, hi) = (Vec3::new(x, 0.0, z), Vec3::new(x, 1.2, z));
            v.push(Shape::Tri([lo, hi, lo + r]));
        }
    }
    let s = Shapes(v);
    let queries = rays(&s, &mut rng, 400, false);
    let grid = Grid::build(&s).unwrap();
    let octree = Octree::build(&s).unwrap();
    let (g_prims, _) = teapot_cost("grid", &grid, &s, &queries);
    let (o_prims, o_nodes) = teapot_cost("octree", &octree, &s, &queries);
    eprintln!(
        "shared edges: grid {g_prims:.1} prims per ray, octree {o_prims:.1} prims/{o_nodes:.1} \
         nodes ({:?})",
        octree.stats()
    );
    // Measured: the depth-first build ran out of budget (264k references)
    // and tested 343 primitives a ray, 57 times the grid's 6; breadth first
    // with the area rule it tests 40 (K = 16 leaves are coarser than the
    // grid's cells) and stops at 88k references.
    assert!(
        o_prims < 10.0 * g_prims,
        "octree {o_prims} vs grid {g_prims}"
    );
    assert!(
        octree.stats().references < 32 * s.len(),
        "the budget must not run out: {:?}",
        octree.stats()
    );
}

// ---------------------------------------------------------------------------
// Kd-tree.

#[test]
fn kd_depth_limits_are_respected() {
    for n in [10usize, 1000, 3000] {
        let mut rng = Rng(n as u64);
        let mut s = scene(0, n, &mut rng);
        // Coincident triangles push the tree as deep as it may go.
        let t = [
            Vec3::splat(1.0),
            Vec3::new(1.001, 1.0, 1.0),
            Vec3::new(1.0, 1.001, 1.0),
        ];
        for _ in 0..20 {
            s.0.push(Shape::Tri(t));
        }
        let limit = auto_depth_limit(s.len());
        assert_eq!(limit, (8.0 + 1.3 * (s.len() as f64).log2()).round() as u32);
        for opts in [KdOptions::sah(), KdOptions::round_robin_median()] {
            let kd = KdTree::build_with(&s, &opts).unwrap();
            assert_eq!(kd.depth_limit(), limit);
            assert!(
                kd.stats().max_depth <= limit,
                "{:?} {:?}",
                opts.split,
                kd.stats()
            );
            assert!(kd.splits().iter().all(|x| x.depth < limit));
            for max_depth in [0, 3] {
                let kd = KdTree::build_with(
                    &s,
                    &KdOptions {
                        max_depth: Some(max_depth),
                        ..opts
                    },
                )
                .unwrap();
                assert_eq!(kd.stats().max_depth, max_depth, "{:?}", opts.split);
                let queries = rays(&s, &mut rng, 60, false);
                check("kd", &kd, &s, &queries).unwrap();
            }
        }
    }
    let s = cube_scene(100, 1);
    for bad in [
        KdOptions {
            max_depth: Some(61),
            ..KdOptions::sah()
        },
        KdOptions {
            empty_bonus: 1.0,
            ..KdOptions::sah()
        },
        KdOptions {
            intersection_cost: 0.0,
            ..KdOptions::sah()
        },
        KdOptions {
            traversal_cost: f32::INFINITY,
            ..KdOptions::sah()
        },
    ] {
        assert!(KdTree::build_with(&s, &bad).is_err(), "{bad:?}");
    }
}

#[test]
fn kd_round_robin_median_follows_the_notes() {
    let s = cube_scene(2000, 4);
    let kd = KdTree::build_with(&s, &KdOptions::round_robin_median()).unwrap();
    assert_eq!(kd.split_rule(), KdSplit::RoundRobinMedian);
    let splits = kd.splits();
    // "Splits are in XY plane, then YZ, then ZX": normals z, x, y, z, …
    assert!(!splits.is_empty());
    for x in &splits {
        assert_eq!(x.axis, [2, 0, 1][x.depth as usize % 3], "{x:?}");
    }
    // "Equal no. of objects on each side": the root plane is the median of
    // the centres.
    let root = splits[0];
    assert_eq!(root.depth, 0);
    let below = (0..s.len())
        .filter(|&i| s.bounds(i).center().z < root.position)
        .count();
    let above = (0..s.len())
        .filter(|&i| s.bounds(i).center().z > root.position)
        .count();
    assert!(below.abs_diff(above) <= 2, "{below} below, {above} above");
    // Halving the count each level, leaves of 4 need at least log2(N / 4)
    // levels; straddlers add a few more, within the limit.
    let d = kd.stats().max_depth;
    assert!(d >= 9 && d <= kd.depth_limit(), "{:?}", kd.stats());
}

#[test]
fn kd_sah_adapts_to_the_scene() {
    // A scene long in x: SAH cuts x first; the notes' rule would cut z.
    let mut rng = Rng(12);
    let s = Shapes(
        (0..1000)
            .map(|_| {
                let c = Vec3::new(
                    rng.range(-100.0, 100.0),
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                );
                small_tri(&mut rng, c, 0.1)
            })
            .collect(),
    );
    let kd = KdTree::build(&s).unwrap();
    assert_eq!(kd.split_rule(), KdSplit::Sah);
    assert_eq!(kd.splits()[0].axis, 0, "{:?}", kd.splits()[0]);
    // A single primitive is not worth splitting.
    let one = Shapes(vec![Shape::Sphere(Vec3::ZERO, 1.0)]);
    assert_eq!(KdTree::build(&one).unwrap().stats().nodes, 1);
    // SAH tests fewer primitives per ray than the median rule on clusters.
    let mut rng = Rng(13);
    let c = scene(1, 3000, &mut rng);
    let queries = rays(&c, &mut rng, 500, false);
    let cost = |kd: &KdTree| {
        let mut n = TraversalCounters::default();
        for q in &queries {
            kd.intersect_counted(&c, &q.ray, q.t_min, q.t_max, &mut n);
        }
        n.primitives_tested
    };
    let sah = cost(&KdTree::build(&c).unwrap());
    let median = cost(&KdTree::build_with(&c, &KdOptions::round_robin_median()).unwrap());
    eprintln!("clustered scene, primitives tested over 500 rays: SAH {sah}, median {median}");
    assert!(sah < median, "SAH {sah} vs median {median}");
}
