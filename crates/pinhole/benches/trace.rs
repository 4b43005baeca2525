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

/// The numbers after `"key":` in a workload JSON file (a flat scan: the
/// workload files are small and regular, and serde is not a dependency).
fn json_numbers(text: &str, key: &str) -> Vec<f64> {
    let Some(at) = text.find(&format!("\"{key}\"")) else {
        return Vec::new();
    };
    let rest = &text[at + key.len() + 2..];
    let rest = rest.trim_start_matches([' ', ':', '\n']);
    let end = if rest.starts_with('[') {
        rest.find(']').map_or(rest.len(), |e| e + 1)
    } else {
        rest.find([',', '}', '\n']).unwrap_or(rest.len())
    };
    rest[..end]
        .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-' || c == 'e' || c == 'E'))
        .filter_map(|w| w.parse().ok())
        .collect()
}

/// A little-endian `f32` `.npy` array of shape `(n, 3)` as vectors.
fn read_npy_vec3(path: &str) -> Vec<Vec3> {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let header = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    bytes[10 + header..]
        .chunks_exact(12)
        .map(|c| {
            let f = |k: usize| f32::from_le_bytes([c[k], c[k + 1], c[k + 2], c[k + 3]]);
            Vec3::new(f(0), f(4), f(8))
        })
        .collect()
}

/// One ray per pixel centre of the workload's pinhole camera, in 8×8
/// tiles (the packet order; single rays trace the same order).
fn workload_camera_rays(json: &str, w: usize, h: usize) -> Vec<Ray> {
    let v = |k: &str| {
        let n = json_numbers(json, k);
        Vec3::new(n[0] as f32, n[1] as f32, n[2] as f32)
    };
    let (eye, target, up) = (v("eye"), v("target"), v("up"));
    let fovy = json_numbers(json, "fovy_deg")[0] as f32;
    let fwd = (target - eye).normalize();
    let right = fwd.cross(up).normalize();
    let up = right.cross(fwd);
    let th = (fovy.to_radians() * 0.5).tan();
    let tw = th * w as f32 / h as f32;
    let mut out = Vec::with_capacity(w * h);
    for ty in (0..h).step_by(8) {
        for tx in (0..w).step_by(8) {
            for y in ty..(ty + 8).min(h) {
                for x in tx..(tx + 8).min(w) {
                    let sx = ((x as f32 + 0.5) / w as f32 * 2.0 - 1.0) * tw;
                    let sy = (1.0 - (y as f32 + 0.5) / h as f32 * 2.0) * th;
                    out.push(Ray::new(eye, fwd + right * sx + up * sy));
                }
            }
        }
    }
    out
}

/// CPU seconds (user + system) of this process so far, from
/// `/proc/self/stat` (0 where that does not exist): on a shared machine the
/// CPU time of a phase is steadier than its wall time.
fn cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return 0.0;
    };
    let after = &stat[stat.rfind(')').map_or(0, |i| i + 2)..];
    let f: Vec<f64> = after
        .split_whitespace()
        .map(|w| w.parse().unwrap_or(0.0))
        .collect();
    // Fields 14 and 15 (utime, stime, in 1/100 s) are the 12th and 13th
    // after ')'.
    (f.get(11).copied().unwrap_or(0.0) + f.get(12).copied().unwrap_or(0.0)) / 100.0
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// A quick, criterion-free measurement of one workload file
/// (`PINHOLE_WORKLOAD=/tmp/peers-meshes/knot_1m.workload.json cargo bench
/// -p pinhole --bench trace`): median build time and Mrays/s of single rays
/// and packets, coherent and incoherent, on `PINHOLE_THREADS` threads
/// (default: all), with a checksum of the hits to compare versions.
fn workload(path: &str) {
    let json = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let mesh_path = {
        let at = json.find("\"mesh\"").expect("mesh");
        let rest = &json[at + 6..];
        let q = rest.find('"').expect("quote") + 1;
        let e = rest[q..].find('"').expect("quote");
        rest[q..q + e].to_string()
    };
    let threads: usize = std::env::var("PINHOLE_THREADS")
        .ok()
        .and_then(|t| t.parse().ok())
        .unwrap_or(0);
    let reps: usize = std::env::var("PINHOLE_REPS")
        .ok()
        .and_then(|t| t.parse().ok())
        .unwrap_or(5);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let model = pinhole::scene::load::load(std::path::Path::new(&mesh_path)).unwrap();
    let s = soup(&model.mesh);
    let w = json_numbers(&json, "width")[0] as usize;
    let h = json_numbers(&json, "height")[0] as usize;
    let coherent = workload_camera_rays(&json, w, h);
    let incoherent: Vec<Ray> = {
        let at = json.find("\"incoherent\"").expect("incoherent rays");
        let field = |k: &str| {
            let rest = &json[at..];
            let a = rest.find(&format!("\"{k}\"")).expect(k) + k.len() + 2;
            let q = rest[a..].find('"').unwrap() + a + 1;
            let e = rest[q..].find('"').unwrap();
            rest[q..q + e].to_string()
        };
        let o = read_npy_vec3(&field("origins"));
        let d = read_npy_vec3(&field("directions"));
        o.into_iter().zip(d).map(|(o, d)| Ray::new(o, d)).collect()
    };
    pool.install(|| {
        let mut times = Vec::new();
        let mut bvh = Bvh::build(&s);
        let cpu = cpu_seconds();
        for _ in 0..reps {
            let t = std::time::Instant::now();
            bvh = Bvh::build(&s);
            times.push(t.elapsed().as_secs_f64() * 1e3);
        }
        let build_cpu = (cpu_seconds() - cpu) / reps as f64 * 1e3;
        let st = bvh.stats();
        println!(
            "{mesh_path}: {} tris, {} threads, build {:.1} ms (median of {reps}; {build_cpu:.0} CPU ms), {} nodes, sah {:.2}, {} MB",
            s.vertices.len(),
            rayon::current_num_threads(),
            median(times),
            st.nodes,
            st.sah_cost,
            st.memory_bytes >> 20
        );
        let mut out = vec![None; coherent.len().max(incoherent.len())];
        for (kind, rays) in [("coherent", &coherent), ("incoherent", &incoherent)] {
            let out = &mut out[..rays.len()];
            for (mode, f) in [
                ("single", trace_single as fn(&Bvh, &TriangleSoup, &[Ray], &mut [Option<Hit>])),
                ("packet", trace_packets),
            ] {
                let mut rates = Vec::new();
                let cpu = cpu_seconds();
                for _ in 0..reps.max(3) {
                    let t = std::time::Instant::now();
                    f(&bvh, &s, rays, out);
                    rates.push(rays.len() as f64 / t.elapsed().as_secs_f64() / 1e6);
                }
                let per_core = (rays.len() * reps.max(3)) as f64 / (cpu_seconds() - cpu) / 1e6;
                let hits = out.iter().flatten().count();
                let sum: f64 = out
                    .iter()
                    .flatten()
                    .map(|h| f64::from(h.t) + f64::from(h.primitive) * 1e-3)
                    .sum();
                println!(
                    "  {kind:>10} {mode}: {:6.2} Mrays/s (median), {per_core:5.2} per CPU s, {hits} hits, checksum {sum:.6e}",
                    median(rates)
                );
            }
        }
    });
}

criterion_group!(benches, build, trace);

fn main() {
    if let Ok(path) = std::env::var("PINHOLE_WORKLOAD") {
        workload(&path);
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
