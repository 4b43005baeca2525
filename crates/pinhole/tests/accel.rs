//! The acceleration-structure contract, run over every implementation
//! against brute force: identical closest hits (t and primitive, ties to
//! the lower index), `occluded` equal to `intersect(..).is_some()`, exact
//! again after moving primitives and refitting; packets bit-identical to
//! single rays; watertight meshes; the notes' formulas against the
//! watertight test.

use glam::{Vec3, Vec4};
use pinhole::geometry::procedural::{cube, torus, uv_sphere};
use pinhole::geometry::{Aabb, Mesh};
use pinhole::trace::accel::brute::BruteForce;
use pinhole::trace::accel::bvh::{BuildOptions, Bvh};
use pinhole::trace::accel::{Accel, Primitives};
use pinhole::trace::intersect::{
    ray_plane, ray_sphere, ray_triangle_barycentric, ray_triangle_watertight,
};
use pinhole::trace::packet::intersect_packet;
use pinhole::trace::triangles::{TriangleMesh, TriangleSoup};
use pinhole::trace::{Hit, Ray};
use proptest::prelude::*;

const INF: f32 = f32::INFINITY;

/// Every structure under test, built over `prims`.
fn structures(prims: &dyn Primitives) -> Vec<(&'static str, Box<dyn Accel>)> {
    vec![
        ("brute", Box::new(BruteForce)),
        ("bvh", Box::new(Bvh::build(prims))),
        (
            "bvh-fast",
            Box::new(Bvh::build_with(prims, &BuildOptions::FAST)),
        ),
        (
            "bvh-leaf1",
            Box::new(Bvh::build_with(
                prims,
                &BuildOptions {
                    max_leaf: 1,
                    parallel_threshold: 16,
                    ..BuildOptions::QUALITY
                },
            )),
        ),
    ]
}

/// The contract for one scene and a set of rays.
fn check_contract(prims: &dyn Primitives, rays: &[(Ray, f32, f32)]) -> Result<(), TestCaseError> {
    for (name, accel) in structures(prims) {
        for (ray, t_min, t_max) in rays {
            let want = BruteForce::closest(prims, ray, *t_min, *t_max);
            // Brute force's closest hit is the oracle itself: only its
            // `occluded` (an any-hit loop of its own) is checked against it.
            if name != "brute" {
                let got = accel.intersect(prims, ray, *t_min, *t_max);
                prop_assert_eq!(got, want, "{} closest, ray {:?}", name, ray);
            }
            let occ = accel.occluded(prims, ray, *t_min, *t_max);
            prop_assert_eq!(occ, want.is_some(), "{} occluded, ray {:?}", name, ray);
        }
    }
    Ok(())
}

/// Spheres as a second kind of primitive (through `dyn Primitives`).
struct Spheres(Vec<(Vec3, f32)>);

impl Primitives for Spheres {
    fn len(&self) -> usize {
        self.0.len()
    }
    fn bounds(&self, i: usize) -> Aabb {
        let (c, r) = self.0[i];
        Aabb {
            min: c - Vec3::splat(r),
            max: c + Vec3::splat(r),
        }
    }
    fn intersect(&self, i: usize, ray: &Ray, t_min: f32, t_max: f32) -> Option<(f32, f32, f32)> {
        let (c, r) = self.0[i];
        ray_sphere(ray, c, r, t_min, t_max).map(|t| (t, 0.0, 0.0))
    }
}

fn v3(r: f32) -> impl Strategy<Value = Vec3> {
    (-r..r, -r..r, -r..r).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

/// Random triangles anywhere in a box.
fn uniform_tris() -> impl Strategy<Value = Vec<[Vec3; 3]>> {
    prop::collection::vec((v3(10.0), v3(1.5), v3(1.5)), 1..300)
        .prop_map(|v| v.into_iter().map(|(a, d, e)| [a, a + d, a + e]).collect())
}

/// Clusters of small triangles around a few centres, with duplicates,
/// zero-area triangles and shared vertices.
fn clustered_tris() -> impl Strategy<Value = Vec<[Vec3; 3]>> {
    (
        prop::collection::vec(v3(8.0), 1..5),
        prop::collection::vec((0usize..5, v3(0.5), v3(0.2), v3(0.2), 0u8..6), 1..300),
    )
        .prop_map(|(centres, tris)| {
            let mut out: Vec<[Vec3; 3]> = Vec::new();
            for (c, p, d, e, kind) in tris {
                let a = centres[c % centres.len()] + p;
                let t = match kind {
                    // Zero area: a point, and a segment.
                    0 => [a, a, a],
                    1 => [a, a + d, a + d * 2.0],
                    // An exact duplicate of the previous one (a tie).
                    2 if !out.is_empty() => *out.last().unwrap(),
                    // Sharing an edge with the previous one.
                    3 if !out.is_empty() => {
                        let q = *out.last().unwrap();
                        [q[1], q[0], q[0] + e]
                    }
                    // Axis-aligned (flat boxes).
                    4 => [
                        a,
                        a + Vec3::new(d.x, 0.0, 0.0),
                        a + Vec3::new(0.0, e.y, 0.0),
                    ],
                    _ => [a, a + d, a + e],
                };
                out.push(t);
            }
            out
        })
}

/// Rays from around the scene through it, some axis-parallel, some with
/// a finite t_max or a positive t_min.
fn rays(n: usize) -> impl Strategy<Value = Vec<(Ray, f32, f32)>> {
    prop::collection::vec((v3(15.0), v3(10.0), 0u8..8, 0.0f32..30.0), n).prop_map(|v| {
        v.into_iter()
            .map(|(o, target, kind, t)| {
                let mut d = target - o;
                match kind {
                    0 => d = Vec3::new(0.0, 0.0, -d.z.abs().max(0.1)),
                    1 => d = Vec3::new(d.x, 0.0, 0.0),
                    2 => d.y = 0.0,
                    _ => {}
                }
                let (t_min, t_max) = match kind {
                    3 => (0.0, t / 30.0),
                    4 => (t / 60.0, INF),
                    _ => (0.0, INF),
                };
                (Ray::new(o, d), t_min, t_max)
            })
            .collect()
    })
}

/// Rays aimed exactly at vertices of the scene (ties and edges galore).
fn vertex_rays(tris: &[[Vec3; 3]], origin: Vec3) -> Vec<(Ray, f32, f32)> {
    tris.iter()
        .take(40)
        .flat_map(|t| {
            t.iter()
                .map(move |v| (Ray::new(origin, *v - origin), 0.0, INF))
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn uniform_scenes_match_brute_force(tris in uniform_tris(), rs in rays(48)) {
        let soup = TriangleSoup::new(tris.clone()).unwrap();
        check_contract(&soup, &rs)?;
        check_contract(&soup, &vertex_rays(&tris, Vec3::new(20.0, 13.0, 17.0)))?;
    }

    #[test]
    fn clustered_degenerate_scenes_match_brute_force(tris in clustered_tris(), rs in rays(48)) {
        let soup = TriangleSoup::new(tris.clone()).unwrap();
        check_contract(&soup, &rs)?;
        check_contract(&soup, &vertex_rays(&tris, Vec3::new(-19.0, 11.0, 23.0)))?;
    }

    #[test]
    fn sphere_scenes_match_brute_force(
        spheres in prop::collection::vec((v3(10.0), 0.05f32..2.0), 1..200),
        rs in rays(48),
    ) {
        check_contract(&Spheres(spheres), &rs)?;
    }

    #[test]
    fn refit_after_motion_matches_brute_force(
        tris in uniform_tris(),
        moves in prop::collection::vec(v3(3.0), 300),
        rs in rays(48),
    ) {
        let mut soup = TriangleSoup::new(tris).unwrap();
        let mut bvh = Bvh::build(&soup);
        for (t, m) in soup.vertices.iter_mut().zip(&moves) {
            for v in t.iter_mut() {
                *v += *m;
            }
        }
        bvh.refit(&soup).unwrap();
        let mut rebuilt = bvh.clone();
        rebuilt.rebuild(&soup);
        for (ray, t_min, t_max) in &rs {
            let want = BruteForce::closest(&soup, ray, *t_min, *t_max);
            prop_assert_eq!(bvh.intersect_with(&soup, ray, *t_min, *t_max), want);
            prop_assert_eq!(bvh.occluded_with(&soup, ray, *t_min, *t_max), want.is_some());
            prop_assert_eq!(rebuilt.intersect_with(&soup, ray, *t_min, *t_max), want);
        }
    }

    #[test]
    fn packets_of_random_rays_equal_single_rays(tris in clustered_tris(), rs in rays(100)) {
        let soup = TriangleSoup::new(tris).unwrap();
        let bvh = Bvh::build(&soup);
        let rays: Vec<Ray> = rs.iter().map(|r| r.0).collect();
        let mut out = vec![None; rays.len()];
        intersect_packet(&bvh, &soup, &rays, 0.0, INF, &mut out);
        for (r, got) in rays.iter().zip(&out) {
            prop_assert_eq!(*got, bvh.intersect_with(&soup, r, 0.0, INF));
        }
    }
}

/// Camera rays in 8×8 tiles: a pinhole at `eye` looking at the origin.
fn camera_rays(eye: Vec3, w: usize, h: usize) -> Vec<Ray> {
    let fwd = (-eye).normalize();
    let right = fwd.cross(Vec3::Y).normalize();
    let up = right.cross(fwd);
    let mut out = Vec::with_capacity(w * h);
    for ty in (0..h).step_by(8) {
        for tx in (0..w).step_by(8) {
            for y in ty..(ty + 8).min(h) {
                for x in tx..(tx + 8).min(w) {
                    let sx = (x as f32 + 0.5) / w as f32 * 2.0 - 1.0;
                    let sy = 1.0 - (y as f32 + 0.5) / h as f32 * 2.0;
                    out.push(Ray::new(eye, fwd + right * sx * 0.6 + up * sy * 0.6));
                }
            }
        }
    }
    out
}

#[test]
fn packets_equal_single_rays_bit_for_bit_on_camera_rays() {
    let m = torus(1.0, 0.4, 96, 48).unwrap();
    let mesh = TriangleMesh::new(&m.positions, &m.triangles).unwrap();
    let bvh = Bvh::build(&mesh);
    for eye in [
        Vec3::new(0.3, 1.5, 3.0),
        Vec3::new(-2.0, -0.5, 0.2),
        Vec3::new(0.5, 4.0, 0.3),
    ] {
        let rays = camera_rays(eye, 96, 72);
        let mut out = vec![None; rays.len()];
        intersect_packet(&bvh, &mesh, &rays, 0.0, INF, &mut out);
        let mut hits = 0;
        for (r, got) in rays.iter().zip(&out) {
            let want = bvh.intersect_with(&mesh, r, 0.0, INF);
            assert_eq!(got.map(|h| h.t.to_bits()), want.map(|h| h.t.to_bits()));
            assert_eq!(*got, want);
            hits += usize::from(want.is_some());
        }
        // The camera sees the torus: the test compares real hits.
        assert!(hits > rays.len() / 10, "{hits}");
    }
    // Odd lengths and mismatched output buffers.
    let rays = camera_rays(Vec3::new(0.3, 1.5, 3.0), 13, 7);
    let mut out = vec![None; rays.len() - 5];
    intersect_packet(&bvh, &mesh, &rays, 0.0, INF, &mut out);
    for (r, got) in rays.iter().zip(&out) {
        assert_eq!(*got, bvh.intersect_with(&mesh, r, 0.0, INF));
    }
}

/// Rays from just outside a closed mesh aimed exactly at every vertex and
/// at points on every edge (its midpoint and quarter point), crossing the
/// surface there along minus the normal: all must hit, none may slip
/// between the triangles that share the edge or the vertex. Where an edge
/// is shared by index (the two triangles of a cube face, every edge of the
/// sphere but its seam) tilted rays cross it too. (A ray tilted at a sharp
/// convex edge or corner, or from afar at a silhouette, passes within
/// rounding of the edge and may rightly miss, so those are not asked.)
fn assert_watertight(m: &Mesh, name: &str) {
    use std::collections::HashSet;
    let mesh = TriangleMesh::new(&m.positions, &m.triangles).unwrap();
    let bvh = Bvh::build(&mesh);
    let edges: HashSet<(u32, u32)> = m
        .triangles
        .iter()
        .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
        .collect();
    let straight = [Vec3::ZERO];
    let tilted = [
        Vec3::ZERO,
        Vec3::new(0.31, -0.17, 0.23),
        Vec3::new(-0.2, 0.33, -0.11),
    ];
    let mut targets: Vec<(Vec3, Vec3, &[Vec3])> = m
        .positions
        .iter()
        .zip(&m.normals)
        .map(|(p, n)| (*p, *n, &straight[..]))
        .collect();
    for t in &m.triangles {
        for k in 0..3 {
            let (i, j) = (t[k], t[(k + 1) % 3]);
            let (a, b) = (m.positions[i as usize], m.positions[j as usize]);
            let n = (m.normals[i as usize] + m.normals[j as usize]).normalize();
            let tilts: &[Vec3] = if edges.contains(&(j, i)) {
                &tilted
            } else {
                &straight
            };
            targets.push(((a + b) * 0.5, n, tilts));
            targets.push((a + (b - a) * 0.25, n, tilts));
        }
    }
    let mut misses = Vec::new();
    let mut total = 0;
    for &(p, n, tilts) in &targets {
        for &tilt in tilts {
            let d = -(n + tilt - n * n.dot(tilt));
            let o = p - d * 0.2;
            total += 1;
            if bvh
                .intersect_with(&mesh, &Ray::new(o, d), 0.0, INF)
                .is_none()
            {
                misses.push(p);
            }
        }
    }
    assert!(
        misses.is_empty(),
        "{name}: {} of {total} rays slipped through, e.g. at {:?}",
        misses.len(),
        &misses[..misses.len().min(4)]
    );
    assert!(total > m.triangles.len() * 6, "{name}: {total} rays");
}

#[test]
fn closed_meshes_are_watertight() {
    assert_watertight(&uv_sphere(1.0, 48, 24).unwrap(), "uv sphere");
    assert_watertight(&uv_sphere(1.3, 7, 5).unwrap(), "coarse sphere");
    assert_watertight(&cube(2.0).unwrap(), "cube");
    assert_watertight(&torus(1.0, 0.35, 40, 20).unwrap(), "torus");
}

#[test]
fn notes_formulas_agree_with_the_watertight_test() {
    // A deterministic generator: no dependency on proptest's shrinking.
    let mut s = 0x9E37_79B9_7F4A_7C15u64;
    let mut rnd = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
    };
    let (mut both, mut disagree_near_edge) = (0, 0);
    for _ in 0..20_000 {
        let v = |r: &mut dyn FnMut() -> f32| Vec3::new(r(), r(), r()) * 3.0;
        let (a, b, c) = (v(&mut rnd), v(&mut rnd), v(&mut rnd));
        let o = v(&mut rnd) * 3.0;
        let target = a * 0.2 + b * 0.3 + c * 0.5 + v(&mut rnd) * 0.5;
        let ray = Ray::new(o, target - o);
        let w = ray_triangle_watertight(&ray, a, b, c, 0.0, INF);
        let n = ray_triangle_barycentric(&ray, a, b, c, 0.0, INF);
        match (w, n) {
            (Some((tw, uw, vw)), Some((tn, un, vn))) => {
                both += 1;
                assert!((tw - tn).abs() <= 1e-4 * tw.abs().max(1e-3), "{tw} {tn}");
                assert!((uw - un).abs() < 1e-3 && (vw - vn).abs() < 1e-3);
                // The plane formula alone gives the same t.
                let nrm = (b - a).cross(c - a);
                let tp = ray_plane(&ray, Vec4::from((nrm, -nrm.dot(a))), 0.0, INF).unwrap();
                assert!((tp - tn).abs() <= 1e-4 * tn.abs().max(1e-3));
            }
            (None, None) => {}
            (Some((_, u, v)), None) | (None, Some((_, u, v))) => {
                // Only allowed right at an edge, where rounding decides.
                let m = u.min(v).min(1.0 - u - v);
                assert!(m.abs() < 1e-4, "disagree away from edges: {u} {v}");
                disagree_near_edge += 1;
            }
        }
    }
    assert!(both > 5_000, "{both}");
    assert!(disagree_near_edge < 20, "{disagree_near_edge}");
}

#[test]
fn ties_go_to_the_lower_index_in_every_structure() {
    // Ten copies of one triangle; every structure returns the first.
    let t = [
        Vec3::new(-1.0, -1.0, 0.0),
        Vec3::new(1.0, -1.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
    ];
    let mut tris = vec![[Vec3::new(5.0, 5.0, 5.0); 3]; 3];
    tris.extend(std::iter::repeat_n(t, 10));
    tris.extend((0..100).map(|i| {
        let o = Vec3::new(i as f32 * 0.1, 3.0, -1.0);
        [o, o + Vec3::X * 0.05, o + Vec3::Y * 0.05]
    }));
    let soup = TriangleSoup::new(tris).unwrap();
    for (name, accel) in structures(&soup) {
        let h: Hit = accel
            .intersect(
                &soup,
                &Ray::new(Vec3::new(0.0, 0.0, 2.0), Vec3::NEG_Z),
                0.0,
                INF,
            )
            .unwrap();
        assert_eq!((h.t, h.primitive), (2.0, 3), "{name}");
    }
}
