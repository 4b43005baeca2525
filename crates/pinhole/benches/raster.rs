//! Criterion benchmarks of the rasterizer, parameterised by triangle count
//! (a tessellated sphere at 1280x720, Phong shading, back-face culling) and
//! of the triangle scan converters on their own.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use glam::{Mat4, Vec3};
use pinhole::camera::{Camera, ProjectionKind};
use pinhole::frame::FrameBuffer;
use pinhole::geometry::procedural::uv_sphere;
use pinhole::raster::triangle::{halfspace, scanline, FixedTriangle, PixelRect};
use pinhole::raster::{RasterSettings, RasterView, Rasterizer, TriangleAlgorithm};
use pinhole::scene::{DrawList, Light, Material, Scene};

fn frame(c: &mut Criterion) {
    let mut group = c.benchmark_group("frame_1280x720_phong");
    group.sample_size(10);
    for (segments, rings) in [(32u32, 16u32), (256, 128), (1024, 512)] {
        let mut scene = Scene::default();
        scene.add(
            "sphere",
            uv_sphere(1.0, segments, rings).unwrap(),
            Mat4::IDENTITY,
            Material::default(),
        );
        scene
            .lights
            .push(Light::point(Vec3::new(2.0, 3.0, 4.0), Vec3::ONE));
        let draw = DrawList::from_scene(&scene);
        let camera = Camera::frame_sphere(
            Vec3::ZERO,
            1.0,
            Vec3::Z,
            Vec3::Y,
            ProjectionKind::Perspective,
            0.7,
            16.0 / 9.0,
        )
        .unwrap();
        let view = RasterView::from_camera(&camera);
        let mut fb = FrameBuffer::new(1280, 720).unwrap();
        let mut r = Rasterizer::new();
        let tris = draw.triangles.len() as u64;
        group.throughput(Throughput::Elements(tris));
        for alg in [TriangleAlgorithm::Halfspace, TriangleAlgorithm::Scanline] {
            let settings = RasterSettings {
                triangle_algorithm: alg,
                ..Default::default()
            };
            group.bench_with_input(BenchmarkId::new(alg.to_string(), tris), &tris, |b, _| {
                b.iter(|| r.render(&draw, &view, &settings, &mut fb, None).unwrap())
            });
        }
    }
    group.finish();
}

fn scan_convert(c: &mut Criterion) {
    // A fan of 64 triangles around the centre of a 256x256 window.
    let tris: Vec<FixedTriangle> = (0..64)
        .map(|i| {
            let a0 = i as f32 / 64.0 * std::f32::consts::TAU;
            let a1 = (i + 1) as f32 / 64.0 * std::f32::consts::TAU;
            let p = |a: f32| {
                (
                    (128.0 + 120.0 * a.cos()) * 256.0,
                    (128.0 + 120.0 * a.sin()) * 256.0,
                )
            };
            let (c, p0, p1) = ((128.0 * 256.0, 128.0 * 256.0), p(a0), p(a1));
            FixedTriangle {
                x: [c.0 as i32, p0.0 as i32, p1.0 as i32],
                y: [c.1 as i32, p0.1 as i32, p1.1 as i32],
                z: [0.5; 3],
            }
        })
        .collect();
    let clip = PixelRect {
        x0: 0,
        y0: 0,
        x1: 256,
        y1: 256,
    };
    let mut group = c.benchmark_group("scan_convert_disc_r120");
    group.bench_function("halfspace", |b| {
        b.iter(|| {
            let mut n = 0u32;
            for t in &tris {
                halfspace(t, clip, |_, _, _| n += 1);
            }
            n
        })
    });
    group.bench_function("scanline", |b| {
        b.iter(|| {
            let mut n = 0u32;
            for t in &tris {
                scanline(t, clip, |_, _, _| n += 1);
            }
            n
        })
    });
    group.finish();
}

criterion_group!(benches, frame, scan_convert);
criterion_main!(benches);
