//! Criterion benchmarks of the ray tracer's acceleration: BVH build time
//! (Mprims/s) and trace throughput (Mrays/s, all cores through rayon) over
//! procedural meshes of 10k, 100k and 1M triangles, single rays against
//! 64-ray packets, coherent camera rays (8×8 pixel tiles) against
//! incoherent random rays. The unit is Embree's: criterion's "elements/s"
//! are rays/s for the trace groups and primitives/s for builds.

use criterion::{criterion_group, BenchmarkId, Criterion, Throughput};
use glam::Vec3;
use pinhole::geometry::procedural::{torus, uv_sphere};
use pinhole::geometry::Mesh;
use pinhole::trace::accel::bvh::{BuildOptions, Bvh};
use pinhole::trace::packet::{intersect_packet, PACKET};
use pinhole::trace::triangles::TriangleSoup;
use pinhole::trace::{Hit, Ray};
use rayon::prelude::*;

/// A sphere of about `n` triangles (2 · segments · (rings − 1)).
fn sphere(n: usize) -> Mesh {
    let segments = ((n as f64).sqrt() as u32).max(3);
    let rings = (n as u32 / (2 * segments)) + 1;
    uv_sphere(1.0, segments, rings).unwrap()
}

fn soup(m: &Mesh) -> TriangleSoup {
    TriangleSoup::from_indexed(&m.positions, &m.triangles).unwrap()
}

/// Pinhole-camera rays over a 1024×768 image in 8×8 tiles, looking at the
/// unit sphere from (0.4, 0.6, 3).
fn camera_rays() -> Vec<Ray> {
    let (w, h) = (1024usize, 768usize);
    let eye = Vec3::new(0.4, 0.6, 3.0);
    let fwd = (-eye).normalize();
    let right = fwd.cross(Vec3::Y).normalize();
    let up = right.cross(fwd);
    let mut out = Vec::with_capacity(w * h);
    for ty in (0..h).step_by(8) {
        for tx in (0..w).step_by(8) {
            for y in ty..ty + 8 {
                for x in tx..tx + 8 {
                    let sx = ((x as f32 + 0.5) / w as f32 * 2.0 - 1.0) * 0.5;
                    let sy = (1.0 - (y as f32 + 0.5) / h as f32 * 2.0) * 0.375;
                    out.push(Ray::new(eye, fwd + right * sx + up * sy));
                }
            }
        }
    }
    out
}

/// Random rays between random points of a box around the mesh.
fn random_rays(n: usize) -> Vec<Ray> {
    let mut s = 0x2545_F491_4F6C_DD1Du64;
    let mut r = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
    };
    (0..n)
        .map(|_| {
            let o = Vec3::new(r(), r(), r()) * 3.0;
            let t = Vec3::new(r(), r(), r()) * 0.9;
            Ray::new(o, t - o)
        })
        .collect()
}

fn trace_single(bvh: &Bvh, s: &TriangleSoup, rays: &[Ray], out: &mut [Option<Hit>]) {
    rays.par_chunks(PACKET)
        .zip(out.par_chunks_mut(PACKET))
        .for_each(|(rs, os)| {
            for (r, o) in rs.iter().zip(os) {
                *o = bvh.intersect_with(s, r, 0.0, f32::INFINITY);
            }
        });
}

fn trace_packets(bvh: &Bvh, s: &TriangleSoup, rays: &[Ray], out: &mut [Option<Hit>]) {
    rays.par_chunks(PACKET)
        .zip(out.par_chunks_mut(PACKET))
        .for_each(|(rs, os)| intersect_packet(bvh, s, rs, 0.0, f32::INFINITY, os));
}

fn build(c: &mut Criterion) {
    let mut group = c.benchmark_group("bvh_build");
    group.sample_size(10);
    for n in [10_000usize, 100_000, 1_000_000] {
        let s = soup(&sphere(n));
        group.throughput(Throughput::Elements(s.vertices.len() as u64));
        for (name, opts) in [
            ("quality", BuildOptions::QUALITY),
            ("fast", BuildOptions::FAST),
        ] {
            let bvh = Bvh::build_with(&s, &opts);
            eprintln!("sphere {n} {name}: {:?}", bvh.stats());
            group.bench_with_input(BenchmarkId::new(name, n), &n, |b, _| {
                b.iter(|| Bvh::build_with(&s, &opts))
            });
        }
        let mut bvh = Bvh::build(&s);
        group.bench_with_input(BenchmarkId::new("refit", n), &n, |b, _| {
            b.iter(|| bvh.refit(&s).unwrap())
        });
    }
    let t = torus(1.0, 0.3, 1000, 500).unwrap();
    let s = soup(&t);
    group.throughput(Throughput::Elements(s.vertices.len() as u64));
    group.bench_function("quality/torus-1M", |b| b.iter(|| Bvh::build(&s)));
    group.finish();
}

fn trace(c: &mut Criterion) {
    let coherent = camera_rays();
    let incoherent = random_rays(coherent.len());
    let mut out = vec![None; coherent.len()];
    for n in [10_000usize, 100_000, 1_000_000] {
        let s = soup(&sphere(n));
        let bvh = Bvh::build(&s);
        let mut group = c.benchmark_group(format!("trace_{n}"));
        group.sample_size(10);
        group.throughput(Throughput::Elements(coherent.len() as u64));
        for (kind, rays) in [("coherent", &coherent), ("incoherent", &incoherent)] {
            group.bench_function(BenchmarkId::new("single", kind), |b| {
                b.iter(|| trace_single(&bvh, &s, rays, &mut out))
            });
            group.bench_function(BenchmarkId::new("packet", kind), |b| {
                b.iter(|| trace_packets(&bvh, &s, rays, &mut out))
            });
        }
        group.finish();
    }
}

criterion_group!(benches, build, trace);

fn main() {
    // A workload file of the peers (rays from their camera, build and
    // trace timed as they time them) is `pinhole bench trace`'s job.
    benches();
    Criterion::default().configure_from_args().final_summary();
}
