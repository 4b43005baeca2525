//! End-to-end checks of the rasterization pipeline against analytic answers
//! and against its twins (thread counts, triangle algorithms, cull modes).

mod common;

use glam::{Mat4, Vec3};
use pinhole::camera::{Camera, ProjectionKind};
use pinhole::frame::FrameBuffer;
use pinhole::geometry::Mesh;
use pinhole::raster::{CullMode, RasterSettings, RasterView, Rasterizer, TriangleAlgorithm};
use pinhole::scene::{DrawList, Light, Material, Scene};
use pinhole::shade::ShadingMode;

/// A square in the y = 0 plane, `half` wide each way, split into n×n cells,
/// facing +y.
fn floor(half: f32, n: u32) -> Mesh {
    let mut m = Mesh::default();
    for j in 0..=n {
        for i in 0..=n {
            let x = -half + 2.0 * half * i as f32 / n as f32;
            let z = -half + 2.0 * half * j as f32 / n as f32;
            m.positions.push(Vec3::new(x, 0.0, z));
        }
    }
    let w = n + 1;
    for j in 0..n {
        for i in 0..n {
            let (a, b, c, d) = (
                j * w + i,
                j * w + i + 1,
                (j + 1) * w + i + 1,
                (j + 1) * w + i,
            );
            // Counter-clockwise seen from +y.
            m.triangles.push([a, d, c]);
            m.triangles.push([a, c, b]);
        }
    }
    m.validate("floor").unwrap();
    m
}

fn scene_of(mesh: Mesh) -> Scene {
    let mut s = Scene::default();
    s.add("m", mesh, Mat4::IDENTITY, Material::default());
    s.lights
        .push(Light::point(Vec3::new(2.0, 5.0, 3.0), Vec3::ONE));
    s
}

fn render(scene: &Scene, camera: &Camera, w: u32, h: u32, settings: RasterSettings) -> FrameBuffer {
    let draw = DrawList::from_scene(scene);
    let mut fb = FrameBuffer::new(w, h).unwrap();
    Rasterizer::new()
        .render(
            &draw,
            &RasterView::from_camera(camera),
            &settings,
            &mut fb,
            None,
        )
        .unwrap();
    fb
}

/// A camera at height 1 looking horizontally along −z over a floor that
/// reaches far behind it: every floor triangle near the camera crosses the
/// near plane or the eye plane. The depth of each floor pixel is known in
/// closed form: depth = h / (−y_ndc · tan(fovy / 2)).
#[test]
fn a_floor_through_the_eye_plane_has_the_analytic_depth() {
    let scene = scene_of(floor(50.0, 10));
    let (w, h) = (160u32, 120u32);
    let fovy = 60f32.to_radians();
    let camera = Camera::from_parts(
        Vec3::new(0.3, 1.0, 0.2),
        Vec3::new(0.3, 1.0, -10.0),
        Vec3::Y,
        ProjectionKind::Perspective,
        fovy,
        w as f32 / h as f32,
        0.1,
        200.0,
    )
    .unwrap();
    for alg in [TriangleAlgorithm::Halfspace, TriangleAlgorithm::Scanline] {
        let fb = render(
            &scene,
            &camera,
            w,
            h,
            RasterSettings {
                triangle_algorithm: alg,
                ..Default::default()
            },
        );
        let mut checked = 0;
        for y in 0..h {
            let y_ndc = 1.0 - 2.0 * (y as f32 + 0.5) / h as f32;
            for x in 0..w {
                let d = fb.depth[(y * w + x) as usize];
                if y_ndc >= 0.0 {
                    assert!(d.is_infinite(), "sky pixel ({x},{y}) has depth {d}");
                    continue;
                }
                let want = 1.0 / (-y_ndc * (fovy / 2.0).tan());
                if want > 190.0 || want.abs() > 49.0 {
                    continue; // beyond the far plane or the floor's edge
                }
                assert!(d.is_finite(), "{alg}: floor pixel ({x},{y}) not drawn");
                // Vertices are snapped to 1/256 px, which shifts the plane's
                // image by up to half a step: near the horizon depth is
                // sensitive to that (d ∝ 1/y_ndc), so the bound is f32
                // rounding plus the snap's effect, 2·(0.5/256 px)/|y_ndc|.
                let snap = 2.0 * (0.5 / 256.0) * (2.0 / h as f32) / -y_ndc;
                let tol = 2e-5 + snap;
                assert!(
                    (d - want).abs() / want < tol,
                    "{alg} ({x},{y}): {d} vs {want}"
                );
                checked += 1;
            }
        }
        assert!(checked > 4000, "{checked}");
    }
}

#[test]
fn the_image_does_not_depend_on_the_thread_count() {
    let scene = scene_of(floor(2.0, 40));
    let camera = Camera::frame_sphere(
        Vec3::ZERO,
        2.0,
        Vec3::new(0.3, 1.0, 0.8),
        Vec3::Y,
        ProjectionKind::Perspective,
        0.8,
        1.5,
    )
    .unwrap();
    // Colour and depth bits, 1 against 2 and 3 threads (`tests/aov.rs`
    // runs every visibility choice the same way).
    common::assert_same_bits_over_threads(|| {
        render(&scene, &camera, 300, 200, RasterSettings::default())
    });
}

#[test]
fn cull_modes_select_the_faces() {
    // The floor faces +y: seen from above it is front-facing.
    let scene = scene_of(floor(1.0, 4));
    let above = Camera::from_parts(
        Vec3::new(0.0, 3.0, 0.01),
        Vec3::ZERO,
        Vec3::Y,
        ProjectionKind::Perspective,
        1.0,
        1.0,
        0.1,
        10.0,
    )
    .unwrap();
    let below = Camera::from_parts(
        Vec3::new(0.0, -3.0, 0.01),
        Vec3::ZERO,
        Vec3::Y,
        ProjectionKind::Perspective,
        1.0,
        1.0,
        0.1,
        10.0,
    )
    .unwrap();
    let drawn = |cam: &Camera, cull| {
        let fb = render(
            &scene,
            cam,
            64,
            64,
            RasterSettings {
                cull,
                ..Default::default()
            },
        );
        fb.depth.iter().filter(|d| d.is_finite()).count()
    };
    let full = drawn(&above, CullMode::None);
    assert!(full > 1000);
    assert_eq!(drawn(&above, CullMode::Back), full);
    assert_eq!(drawn(&above, CullMode::Front), 0);
    assert_eq!(drawn(&below, CullMode::Back), 0);
    assert_eq!(drawn(&below, CullMode::Front), full);
    assert_eq!(drawn(&below, CullMode::None), full);
}

#[test]
fn halfspace_and_scanline_images_agree() {
    let scene = scene_of(floor(2.0, 30));
    let camera = Camera::frame_sphere(
        Vec3::ZERO,
        2.0,
        Vec3::new(0.4, 0.7, 1.0),
        Vec3::Y,
        ProjectionKind::Perspective,
        0.7,
        1.3,
    )
    .unwrap();
    for shading in ShadingMode::ALL {
        let s = |alg| RasterSettings {
            shading,
            triangle_algorithm: alg,
            ..Default::default()
        };
        let a = render(&scene, &camera, 260, 200, s(TriangleAlgorithm::Halfspace));
        let b = render(&scene, &camera, 260, 200, s(TriangleAlgorithm::Scanline));
        let mask = |fb: &FrameBuffer| fb.depth.iter().map(|d| d.is_finite()).collect::<Vec<_>>();
        assert_eq!(mask(&a), mask(&b), "{shading}: coverage differs");
        // The same pixels and depths by construction, so the same bits.
        let differ = |x: &[f32], y: &[f32]| {
            x.iter()
                .zip(y)
                .filter(|(p, q)| p.to_bits() != q.to_bits())
                .count()
        };
        let flat = |fb: &FrameBuffer| {
            fb.color
                .iter()
                .flat_map(|c| c.to_array())
                .collect::<Vec<_>>()
        };
        assert_eq!(differ(&flat(&a), &flat(&b)), 0, "{shading}: colour");
        assert_eq!(differ(&a.depth, &b.depth), 0, "{shading}: depth");
    }
}

#[test]
fn parallel_projections_render_the_floor() {
    let scene = scene_of(floor(1.0, 8));
    for kind in [
        ProjectionKind::Orthographic,
        ProjectionKind::Cavalier,
        ProjectionKind::Cabinet,
        ProjectionKind::Isometric,
    ] {
        let cam = Camera::frame_sphere(
            Vec3::ZERO,
            1.5,
            Vec3::new(0.2, 1.0, 0.6),
            Vec3::Y,
            kind,
            0.7,
            1.0,
        )
        .unwrap();
        let fb = render(&scene, &cam, 64, 64, RasterSettings::default());
        let n = fb.depth.iter().filter(|d| d.is_finite()).count();
        assert!(n > 300, "{kind:?}: {n} pixels");
    }
}

/// The pipeline's window mapping is the camera module's viewport transform:
/// a triangle drawn into a sub-viewport lands where `window_from_ndc` puts
/// its vertices, and nothing is drawn outside the viewport.
#[test]
fn the_viewport_places_the_image() {
    use pinhole::camera::Viewport;
    let mut m = Mesh {
        positions: vec![
            Vec3::new(-0.8, -0.8, 0.0),
            Vec3::new(0.8, -0.8, 0.0),
            Vec3::new(0.0, 0.8, 0.0),
        ],
        triangles: vec![[0, 1, 2]],
        ..Mesh::default()
    };
    m.validate("tri").unwrap();
    let scene = scene_of(m);
    let camera = Camera::from_parts(
        Vec3::new(0.0, 0.0, 3.0),
        Vec3::ZERO,
        Vec3::Y,
        ProjectionKind::Perspective,
        0.9,
        1.0,
        0.5,
        10.0,
    )
    .unwrap();
    let vp = Viewport::new(40.0, 10.0, 64.0, 64.0).unwrap();
    let fb = render(
        &scene,
        &camera,
        128,
        96,
        RasterSettings {
            viewport: Some(vp),
            ..Default::default()
        },
    );
    let to_window = |p: Vec3| {
        let ndc = camera.clip_from_world().project_point3(p);
        vp.window_from_ndc().transform_point3(ndc)
    };
    let covered = |x: u32, y: u32| fb.depth[(y * 128 + x) as usize].is_finite();
    // Every covered pixel is inside the viewport and inside the projected triangle's box.
    let corners = [
        Vec3::new(-0.8, -0.8, 0.0),
        Vec3::new(0.8, -0.8, 0.0),
        Vec3::new(0.0, 0.8, 0.0),
    ]
    .map(to_window);
    let (lo, hi) = (
        corners.iter().fold(Vec3::INFINITY, |a, c| a.min(*c)),
        corners.iter().fold(Vec3::NEG_INFINITY, |a, c| a.max(*c)),
    );
    let mut n = 0;
    for y in 0..96 {
        for x in 0..128 {
            if covered(x, y) {
                n += 1;
                let (cx, cy) = (x as f32 + 0.5, y as f32 + 0.5);
                assert!(
                    (40.0..104.0).contains(&cx) && (10.0..74.0).contains(&cy),
                    "({x},{y}) outside the viewport"
                );
                assert!(
                    cx >= lo.x && cx <= hi.x && cy >= lo.y && cy <= hi.y,
                    "({x},{y}) outside the triangle's box"
                );
            }
        }
    }
    // The centroid's pixel is covered; the area matches the projected triangle's.
    let c = to_window(Vec3::new(0.0, -0.8 / 3.0, 0.0));
    assert!(covered(c.x as u32, c.y as u32));
    let area = 0.5
        * ((corners[1] - corners[0])
            .truncate()
            .perp_dot((corners[2] - corners[0]).truncate()))
        .abs();
    assert!(
        (n as f32 - area).abs() < 0.1 * area,
        "{n} pixels for area {area}"
    );
}
