//! Multisample anti-aliasing (`raster::msaa`) against exact coverage, its
//! own one-sample path, thread counts, and its twin the ray tracer's
//! supersampling.

use glam::{Mat4, Vec3};
use pinhole::camera::{Camera, ProjectionKind};
use pinhole::frame::FrameBuffer;
use pinhole::geometry::procedural::uv_sphere;
use pinhole::geometry::Mesh;
use pinhole::raster::msaa::pattern;
use pinhole::raster::{CullMode, RasterSettings, RasterView, Rasterizer};
use pinhole::scene::{DrawList, Light, Material, Scene};
use pinhole::shade::ShadingMode;
use pinhole::trace::{TraceScene, TraceSettings, Tracer};

const W: u32 = 64;
const H: u32 = 32;

/// A view whose world x, y are window pixels (y down): world (x, y, 0)
/// lands on window (x, y) exactly (powers of two throughout).
fn pixel_view() -> RasterView {
    let clip_from_world = Mat4::from_cols_array(&[
        2.0 / W as f32,
        0.0,
        0.0,
        0.0,
        0.0,
        -2.0 / H as f32,
        0.0,
        0.0,
        0.0,
        0.0,
        -1.0,
        0.0,
        -1.0,
        1.0,
        0.0,
        1.0,
    ]);
    RasterView {
        clip_from_world,
        view_from_world: Mat4::IDENTITY,
        eye: Vec3::new(0.0, 0.0, 10.0),
        perspective: false,
        backward: Vec3::Z,
    }
}

/// Unlit triangles (each its own colour) on black, window coordinates in
/// pixels.
fn flat_scene(tris: &[([(f32, f32); 3], Vec3)]) -> Scene {
    let mut s = Scene {
        background: Vec3::ZERO,
        ..Scene::default()
    };
    for (i, (t, colour)) in tris.iter().enumerate() {
        let mesh = Mesh {
            positions: t.iter().map(|&(x, y)| Vec3::new(x, y, 0.0)).collect(),
            normals: vec![Vec3::Z; 3],
            triangles: vec![[0, 1, 2]],
            ..Mesh::default()
        };
        let m = Material {
            diffuse: *colour,
            ..Material::default()
        };
        s.add(&format!("t{i}"), mesh, Mat4::IDENTITY, m);
    }
    s
}

fn render_view(
    scene: &Scene,
    view: &RasterView,
    settings: &RasterSettings,
    w: u32,
    h: u32,
) -> FrameBuffer {
    let draw = DrawList::from_scene(scene);
    let mut fb = FrameBuffer::new(w, h).unwrap();
    Rasterizer::new()
        .render(&draw, view, settings, &mut fb, None)
        .unwrap();
    fb
}

fn unlit(msaa: u32) -> RasterSettings {
    RasterSettings {
        shading: ShadingMode::Unlit,
        cull: CullMode::None,
        msaa,
        ..Default::default()
    }
}

#[test]
fn a_half_plane_edge_gives_the_covered_fraction_of_samples_exactly() {
    for samples in [2u32, 4, 8] {
        let p = pattern(samples);
        for k in 0..16 {
            // A vertical edge at x = 20 + k/16 with the triangle on its right
            // (a left edge: a sample exactly on it is covered), and a
            // horizontal one at y = 10 + k/16 with the triangle below it (a
            // top edge: covered too).
            let c = 20.0 + k as f32 / 16.0;
            let vertical = flat_scene(&[([(c, -100.0), (c, 200.0), (300.0, 50.0)], Vec3::ONE)]);
            let fb = render_view(&vertical, &pixel_view(), &unlit(samples), W, H);
            for x in 0..W {
                let expect = p
                    .iter()
                    .filter(|&&(ox, _)| 16 * x as i32 + 8 + ox >= 16 * 20 + k)
                    .count() as f32
                    / samples as f32;
                for y in 0..H {
                    let got = fb.color[(y * W + x) as usize];
                    assert_eq!(
                        got,
                        Vec3::splat(expect),
                        "{samples} samples, edge x = {c}, pixel ({x}, {y})"
                    );
                }
            }
            let r = 10.0 + k as f32 / 16.0;
            let horizontal = flat_scene(&[([(-100.0, r), (200.0, r), (50.0, 300.0)], Vec3::ONE)]);
            let fb = render_view(&horizontal, &pixel_view(), &unlit(samples), W, H);
            for y in 0..H {
                let expect = p
                    .iter()
                    .filter(|&&(_, oy)| 16 * y as i32 + 8 + oy >= 16 * 10 + k)
                    .count() as f32
                    / samples as f32;
                for x in 0..W {
                    assert_eq!(
                        fb.color[(y * W + x) as usize],
                        Vec3::splat(expect),
                        "{samples} samples, edge y = {r}, pixel ({x}, {y})"
                    );
                }
            }
        }
    }
}

#[test]
fn two_triangles_sharing_an_edge_sum_to_full_coverage_on_every_pixel() {
    // A quadrilateral cut along a slanted diagonal at odd sub-pixel places:
    // red on one side, green on the other. Inside the quadrilateral every
    // pixel's red and green add up to exactly one: no seam, no double blend.
    let (a, b, c, d) = ((-10.0, -10.0), (80.0, -10.0), (80.0, 50.0), (-10.0, 50.0));
    let _ = (b, d);
    let diag_a = (3.3, -10.0);
    let diag_c = (30.7, 50.0);
    for samples in [1u32, 2, 4, 8] {
        let scene = flat_scene(&[
            ([a, diag_a, diag_c], Vec3::X),
            ([a, diag_c, d], Vec3::X),
            ([diag_a, b, c], Vec3::Y),
            ([diag_a, c, diag_c], Vec3::Y),
        ]);
        let fb = render_view(&scene, &pixel_view(), &unlit(samples), W, H);
        let mut mixed = 0;
        for (i, px) in fb.color.iter().enumerate() {
            assert_eq!(px.x + px.y, 1.0, "{samples} samples, pixel {i}: {px}");
            assert_eq!(px.z, 0.0);
            if px.x != 0.0 && px.y != 0.0 {
                mixed += 1;
            }
        }
        if samples > 2 {
            // The samples span ~0.8 pixel across the edge: most rows have
            // a pixel on both sides.
            assert!(
                mixed >= H as usize / 2,
                "the diagonal is anti-aliased: {mixed} mixed pixels"
            );
        } else if samples == 2 {
            // Two samples along (1, 1) straddle the edge on some rows only.
            assert!(mixed > 0);
        } else {
            assert_eq!(mixed, 0);
        }
    }
}

/// A lit, shadowed sphere on a floor in perspective.
fn lit_scene() -> (Scene, Camera) {
    let mut s = Scene::default();
    s.add(
        "ball",
        uv_sphere(1.0, 32, 16).unwrap(),
        Mat4::from_rotation_y(0.3),
        Material::plastic(Vec3::new(0.7, 0.3, 0.2)),
    );
    s.add(
        "floor",
        pinhole::geometry::procedural::cube(1.0).unwrap(),
        Mat4::from_translation(Vec3::new(0.0, -1.6, 0.0))
            * Mat4::from_scale(Vec3::new(3.0, 0.5, 3.0)),
        Material::plastic(Vec3::new(0.3, 0.6, 0.3)),
    );
    s.lights
        .push(Light::point(Vec3::new(3.0, 4.0, 5.0), Vec3::ONE));
    let cam = Camera::frame_sphere(
        Vec3::ZERO,
        2.0,
        Vec3::new(0.3, 0.4, 1.0),
        Vec3::Y,
        ProjectionKind::Perspective,
        0.7,
        1.5,
    )
    .unwrap();
    (s, cam)
}

fn render_cam(
    scene: &Scene,
    cam: &Camera,
    msaa: u32,
    shading: ShadingMode,
    w: u32,
    h: u32,
) -> FrameBuffer {
    let settings = RasterSettings {
        shading,
        msaa,
        ..Default::default()
    };
    render_view(scene, &RasterView::from_camera(cam), &settings, w, h)
}

#[test]
fn msaa_frames_do_not_depend_on_the_thread_count() {
    let (scene, cam) = lit_scene();
    for (samples, shading) in [
        (4, ShadingMode::Phong),
        (8, ShadingMode::Gouraud),
        (2, ShadingMode::Phong),
    ] {
        let frames: Vec<FrameBuffer> = [1, 2, 3]
            .iter()
            .map(|&t| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(t)
                    .build()
                    .unwrap()
                    .install(|| render_cam(&scene, &cam, samples, shading, 150, 100))
            })
            .collect();
        for f in &frames[1..] {
            assert_eq!(f.color, frames[0].color, "{samples} samples");
            assert!(f
                .depth
                .iter()
                .zip(&frames[0].depth)
                .all(|(a, b)| a.to_bits() == b.to_bits()));
        }
    }
}

#[test]
fn msaa_changes_only_edge_pixels_and_one_sample_is_the_plain_pipeline() {
    let (scene, cam) = lit_scene();
    let plain = render_view(
        &scene,
        &RasterView::from_camera(&cam),
        &RasterSettings::default(),
        160,
        120,
    );
    let one = render_cam(&scene, &cam, 1, ShadingMode::Phong, 160, 120);
    assert_eq!(plain.color, one.color);
    let four = render_cam(&scene, &cam, 4, ShadingMode::Phong, 160, 120);
    // Most pixels are interior: shaded exactly as with one sample.
    let same = four
        .color
        .iter()
        .zip(&plain.color)
        .filter(|(a, b)| a == b)
        .count();
    let n = plain.color.len();
    assert!(
        same > n * 8 / 10 && same < n,
        "{same} of {n} pixels unchanged"
    );
    // The depth output is finite exactly where some sample is covered:
    // everywhere the plain frame is covered, and around it.
    for (a, b) in plain.depth.iter().zip(&four.depth) {
        assert!(!a.is_finite() || b.is_finite());
    }
}

#[test]
fn msaa_refuses_other_counts_and_list_priority_visibility() {
    let (scene, cam) = lit_scene();
    let draw = DrawList::from_scene(&scene);
    let mut fb = FrameBuffer::new(16, 16).unwrap();
    for settings in [
        RasterSettings {
            msaa: 3,
            ..Default::default()
        },
        RasterSettings {
            msaa: 4,
            visibility: pinhole::raster::Visibility::Painter,
            ..Default::default()
        },
    ] {
        let e = Rasterizer::new()
            .render(
                &draw,
                &RasterView::from_camera(&cam),
                &settings,
                &mut fb,
                None,
            )
            .unwrap_err();
        assert!(e.to_string().contains("msaa"), "{e}");
    }
}

/// The anti-aliased silhouettes of the two renderers agree: an unlit
/// sphere on black (pixel value = its colour × the covered fraction),
/// rasterized with 8× MSAA and traced with 64 stratified samples.
#[test]
fn msaa_edges_agree_with_the_ray_tracers_samples() {
    let mut scene = Scene {
        background: Vec3::ZERO,
        ..Scene::default()
    };
    scene.add(
        "ball",
        uv_sphere(1.0, 96, 48).unwrap(),
        Mat4::IDENTITY,
        Material {
            diffuse: Vec3::ONE,
            ..Material::default()
        },
    );
    let cam = Camera::frame_sphere(
        Vec3::ZERO,
        1.0,
        Vec3::new(0.3, 0.4, 1.0),
        Vec3::Y,
        ProjectionKind::Perspective,
        0.7,
        1.0,
    )
    .unwrap();
    let (w, h) = (96, 96);
    let draw = DrawList::from_scene(&scene);
    let ts = TraceScene::new(&scene, &draw, Default::default()).unwrap();
    let mut traced = FrameBuffer::new(w, h).unwrap();
    Tracer::new(
        &ts,
        &cam,
        TraceSettings {
            shading: ShadingMode::Unlit,
            samples: 64,
            ..Default::default()
        },
    )
    .unwrap()
    .render(&mut traced, None);
    let err = |msaa: u32| {
        let fb = render_cam(&scene, &cam, msaa, ShadingMode::Unlit, w, h);
        let (mut sum, mut max, mut n) = (0.0f32, 0.0f32, 0);
        for (a, b) in fb.color.iter().zip(&traced.color) {
            // Edge pixels: partly covered in the traced frame.
            if b.x > 0.0 && b.x < 1.0 {
                let d = (a.x - b.x).abs();
                sum += d;
                max = max.max(d);
                n += 1;
            }
        }
        (sum / n as f32, max, n)
    };
    let (one, _, n) = err(1);
    let (eight, max8, _) = err(8);
    let (four, max4, _) = err(4);
    assert!(n > 100, "{n} edge pixels");
    // Stated tolerance: mean |Δ| over the edge pixels ≤ 0.06 at 8 samples,
    // ≤ 0.10 at 4, no pixel off by more than 0.25 resp. 0.375 (two
    // samples' worth at 8, 1.5 at 4: the standard patterns are not
    // stratified like the tracer's grid); and a third of one sample's.
    assert!(
        eight <= 0.06 && max8 <= 0.25,
        "8x: mean {eight}, max {max8}"
    );
    assert!(four <= 0.10 && max4 <= 0.375, "4x: mean {four}, max {max4}");
    assert!(eight * 3.0 <= one, "8x mean {eight} against 1x {one}");
}
