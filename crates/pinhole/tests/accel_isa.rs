//! The BVH's dispatched kernels (`pinhole::math::isa`): on every
//! instruction set this CPU has, forced in-process through the library
//! setting, the BVH returns brute force's closest hit and any-hit answer
//! exactly, on triangles, on triangles mixed with spheres (the generic
//! lanes), on axis-parallel rays (the robust node test) and on rays
//! through shared edges and vertices (the scalar redo of a zero edge
//! function); and every path returns the same bits. One test function:
//! the setting is process-wide.

use glam::Vec3;
use pinhole::geometry::procedural::{cube, torus, uv_sphere};
use pinhole::geometry::Aabb;
use pinhole::math::isa::{self, Isa};
use pinhole::trace::accel::brute::BruteForce;
use pinhole::trace::accel::bvh::Bvh;
use pinhole::trace::accel::{closer, Accel, Primitives};
use pinhole::trace::intersect::ray_sphere;
use pinhole::trace::triangles::TriangleSoup;
use pinhole::trace::{Hit, Ray};

/// Triangles (answered through `Primitives::triangle`) followed by
/// spheres (answered through `intersect`).
struct Mixed {
    soup: TriangleSoup,
    spheres: Vec<(Vec3, f32)>,
}

impl Primitives for Mixed {
    fn len(&self) -> usize {
        self.soup.len() + self.spheres.len()
    }
    fn bounds(&self, i: usize) -> Aabb {
        match i.checked_sub(self.soup.len()) {
            None => self.soup.bounds(i),
            Some(k) => {
                let (c, r) = self.spheres[k];
                Aabb {
                    min: c - Vec3::splat(r),
                    max: c + Vec3::splat(r),
                }
            }
        }
    }
    fn intersect(&self, i: usize, ray: &Ray, t_min: f32, t_max: f32) -> Option<(f32, f32, f32)> {
        match i.checked_sub(self.soup.len()) {
            None => self.soup.intersect(i, ray, t_min, t_max),
            Some(k) => {
                let (c, r) = self.spheres[k];
                ray_sphere(ray, c, r, t_min, t_max).map(|t| (t, 0.0, 0.0))
            }
        }
    }
    fn triangle(&self, i: usize) -> Option<[Vec3; 3]> {
        (i < self.soup.len()).then(|| self.soup.vertices[i])
    }
}

fn soup_of(meshes: &[pinhole::geometry::Mesh]) -> TriangleSoup {
    let mut v = Vec::new();
    for m in meshes {
        for t in &m.triangles {
            v.push(t.map(|i| m.positions[i as usize]));
        }
    }
    TriangleSoup::new(v).unwrap()
}

/// A small deterministic generator (no dependency on the test's order).
struct Lcg(u64);

impl Lcg {
    fn f(&mut self) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
    fn v(&mut self, s: f32) -> Vec3 {
        Vec3::new(self.f() - 0.5, self.f() - 0.5, self.f() - 0.5) * 2.0 * s
    }
}

fn rays(soup: &TriangleSoup) -> Vec<(Ray, f32, f32)> {
    let mut g = Lcg(7);
    let mut out = Vec::new();
    for _ in 0..1500 {
        let o = g.v(3.0);
        out.push((Ray::new(o, g.v(1.0) - o * 0.3), 0.0, f32::INFINITY));
    }
    // Axis-parallel rays (infinite inverse components: the robust test),
    // some from inside the meshes' slab planes.
    for k in 0..300 {
        let o = Vec3::new(g.f() - 0.5, g.f() - 0.5, 3.0);
        let d = [Vec3::NEG_Z, Vec3::X, Vec3::NEG_Y][k % 3];
        let o = if k % 3 == 0 {
            o
        } else {
            o.with_z(g.f() - 0.5) - d * 3.0
        };
        out.push((Ray::new(o, d), 0.0, f32::INFINITY));
    }
    // Through vertices and edge midpoints (zero edge functions), with a
    // finite t_max now and then.
    for (k, t) in soup.vertices.iter().enumerate().step_by(37) {
        let o = g.v(4.0) + Vec3::splat(4.0);
        for p in [t[0], (t[0] + t[1]) * 0.5] {
            let t_max = if k % 2 == 0 { f32::INFINITY } else { 0.9 };
            out.push((Ray::new(o, p - o), 0.0, t_max));
        }
    }
    out
}

fn answers(
    bvh: &Bvh,
    prims: &dyn Primitives,
    rays: &[(Ray, f32, f32)],
) -> Vec<(Option<Hit>, bool)> {
    rays.iter()
        .map(|(r, a, b)| {
            (
                bvh.intersect(prims, r, *a, *b),
                bvh.occluded(prims, r, *a, *b),
            )
        })
        .collect()
}

#[test]
fn every_instruction_set_matches_brute_force_and_the_others() {
    let soup = soup_of(&[
        torus(1.0, 0.3, 60, 30).unwrap(),
        uv_sphere(0.5, 24, 12).unwrap(),
        cube(0.8).unwrap(),
    ]);
    let mixed = Mixed {
        soup: soup.clone(),
        spheres: (0..40)
            .map(|k| {
                let a = k as f32 * 0.7;
                (
                    Vec3::new(a.cos() * 1.5, (a * 0.3).sin(), a.sin() * 1.5),
                    0.1 + 0.01 * k as f32,
                )
            })
            .collect(),
    };
    let rs = rays(&soup);
    let sets: [(&str, &dyn Primitives); 2] = [("soup", &soup), ("mixed", &mixed)];
    let isas = isa::available();
    assert!(isas.contains(&Isa::Baseline));
    let mut first: Vec<Vec<(Option<Hit>, bool)>> = Vec::new();
    for (n, &i) in isas.iter().enumerate() {
        isa::force(Some(i)).unwrap();
        assert_eq!(isa::active(), i);
        for (k, (name, prims)) in sets.iter().enumerate() {
            let bvh = Bvh::build(*prims);
            assert!(
                !bvh.wide().nodes.is_empty(),
                "{name}: the wide layout is used"
            );
            let got = answers(&bvh, *prims, &rs);
            for ((r, a, b), (hit, occ)) in rs.iter().zip(&got) {
                let want = BruteForce::closest(*prims, r, *a, *b);
                assert_eq!(*hit, want, "{i} {name} closest, ray {r:?}");
                assert_eq!(*occ, want.is_some(), "{i} {name} occluded, ray {r:?}");
            }
            if n == 0 {
                first.push(got);
            } else {
                // Same bits as the first path (`Hit`'s f32 fields compare
                // equal only when they are the same number).
                let same = first[k].iter().zip(&got).all(|(x, y)| {
                    x.1 == y.1
                        && match (x.0, y.0) {
                            (Some(p), Some(q)) => {
                                p.primitive == q.primitive
                                    && p.t.to_bits() == q.t.to_bits()
                                    && p.u.to_bits() == q.u.to_bits()
                                    && p.v.to_bits() == q.v.to_bits()
                            }
                            (None, None) => true,
                            _ => false,
                        }
                });
                assert!(same, "{i} {name}: the same bits as {}", isas[0]);
            }
        }
    }
    // Ties in t go to the lower index on every path: two copies of one
    // triangle (indices 0 and 1) and a ray through it.
    let tri = [
        Vec3::new(-1.0, -1.0, 0.0),
        Vec3::new(1.0, -1.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
    ];
    let twins = TriangleSoup::new(vec![tri, tri, tri]).unwrap();
    for &i in &isas {
        isa::force(Some(i)).unwrap();
        let bvh = Bvh::build(&twins);
        let h = bvh.intersect(
            &twins,
            &Ray::new(Vec3::new(0.1, 0.0, 2.0), Vec3::NEG_Z),
            0.0,
            9.0,
        );
        assert_eq!(h.map(|h| (h.t, h.primitive)), Some((2.0, 0)), "{i}");
        assert!(closer(&h.unwrap(), &None));
    }
    isa::force(None).unwrap();
    // A level this CPU lacks is refused by name.
    if let Some(&missing) = Isa::ALL.iter().find(|i| !i.supported()) {
        let e = isa::force(Some(missing)).unwrap_err().to_string();
        assert!(e.contains(missing.name()), "{e}");
    }
}
