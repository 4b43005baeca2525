//! Scissoring in both renderers (the full image inside the rectangle, the
//! background outside) and the SVG wireframe (clipped endpoints, hidden
//! faces culled, well-formed XML).

use glam::{Mat4, Vec2, Vec3};
use pinhole::camera::{Camera, ProjectionKind};
use pinhole::frame::{FrameBuffer, Scissor};
use pinhole::geometry::procedural::cube;
use pinhole::raster::lines::vector::{svg, wireframe_segments};
use pinhole::raster::{RasterSettings, RasterView, Rasterizer};
use pinhole::scene::{DrawList, Material, Scene};
use pinhole::shade::ShadingMode;
use pinhole::trace::{TraceScene, TraceSettings, Tracer};

const W: u32 = 96;
const H: u32 = 64;

fn default_view() -> (Scene, Camera) {
    let scene = pinhole::scene::default::scene();
    let (c, r) = scene.framing_bounds().bounding_sphere();
    let cam = Camera::frame_sphere(
        c,
        r,
        Vec3::new(0.55, 0.45, 1.0),
        Vec3::Y,
        ProjectionKind::Perspective,
        40f32.to_radians(),
        W as f32 / H as f32,
    )
    .unwrap();
    (scene, cam)
}

fn raster(scene: &Scene, cam: &Camera, settings: RasterSettings) -> FrameBuffer {
    let draw = DrawList::from_scene(scene);
    let mut fb = FrameBuffer::new(W, H).unwrap();
    Rasterizer::new()
        .render(
            &draw,
            &RasterView::from_camera(cam),
            &settings,
            &mut fb,
            None,
        )
        .unwrap();
    fb
}

/// Inside the scissor bit for bit the full image; outside the background
/// at depth +inf.
fn check_scissored(
    full: &FrameBuffer,
    cut: &FrameBuffer,
    s: Scissor,
    background: Vec3,
    what: &str,
) {
    let mut inside_drawn = 0;
    for y in 0..H {
        for x in 0..W {
            let i = (y * W + x) as usize;
            if s.contains(x, y) {
                assert_eq!(cut.color[i], full.color[i], "{what}: colour at ({x}, {y})");
                assert_eq!(
                    cut.depth[i].to_bits(),
                    full.depth[i].to_bits(),
                    "{what}: depth at ({x}, {y})"
                );
                inside_drawn += full.depth[i].is_finite() as u32;
            } else {
                assert_eq!(cut.color[i], background, "{what}: background at ({x}, {y})");
                assert_eq!(cut.depth[i], f32::INFINITY, "{what}: depth at ({x}, {y})");
            }
        }
    }
    assert!(
        inside_drawn > 0,
        "{what}: the rectangle shows some of the scene"
    );
    // And the full image has drawn pixels outside, so the test could fail.
    let outside_drawn = (0..W * H)
        .filter(|&i| !s.contains(i % W, i / W) && full.depth[i as usize].is_finite())
        .count();
    assert!(outside_drawn > 0, "{what}");
}

const SCISSORS: [Scissor; 3] = [
    Scissor {
        x: 20,
        y: 10,
        width: 37,
        height: 29,
    },
    // One pixel, and a rectangle touching the right and bottom edges.
    Scissor {
        x: 50,
        y: 40,
        width: 1,
        height: 1,
    },
    Scissor {
        x: 60,
        y: 33,
        width: 36,
        height: 31,
    },
];

#[test]
fn the_rasterizer_scissors_without_changing_the_projection() {
    let (scene, cam) = default_view();
    let bg = scene.background;
    for shading in [ShadingMode::Phong, ShadingMode::Gouraud, ShadingMode::Unlit] {
        for wireframe in [false, true] {
            let base = RasterSettings {
                shading,
                wireframe,
                ..Default::default()
            };
            let full = raster(&scene, &cam, base);
            for s in SCISSORS {
                let cut = raster(
                    &scene,
                    &cam,
                    RasterSettings {
                        scissor: Some(s),
                        ..base
                    },
                );
                check_scissored(
                    &full,
                    &cut,
                    s,
                    bg,
                    &format!("raster {shading:?} wire {wireframe} {s}"),
                );
            }
        }
    }
}

/// Each scissor, one sample and four: the image inside is the full
/// image's, and the tracer counts as many primary rays as it casts (the
/// counter is incremented per ray cast, not derived from the rectangle):
/// the scissor's area times the samples.
#[test]
fn the_ray_tracer_casts_no_ray_outside_the_scissor() {
    let (scene, cam) = default_view();
    for samples in [1, 4] {
        let base = TraceSettings {
            max_depth: 3,
            samples,
            ..Default::default()
        };
        let (full, rays) = trace_counted(&scene, &cam, base);
        assert_eq!(rays, (W * H * samples) as u64, "full frame");
        for s in SCISSORS {
            let (cut, rays) = trace_counted(
                &scene,
                &cam,
                TraceSettings {
                    scissor: Some(s),
                    ..base
                },
            );
            let what = format!("trace {s}, {samples} samples");
            check_scissored(&full, &cut, s, scene.background, &what);
            assert_eq!(rays, (s.width * s.height * samples) as u64, "{what}");
        }
    }
}

/// Traces `scene`, returning the image and the number of primary rays
/// cast.
fn trace_counted(scene: &Scene, cam: &Camera, settings: TraceSettings) -> (FrameBuffer, u64) {
    let draw = DrawList::from_scene(scene);
    let ts = TraceScene::new(scene, &draw, settings.accel).unwrap();
    let mut fb = FrameBuffer::new(W, H).unwrap();
    let stats = Tracer::new(&ts, cam, settings)
        .unwrap()
        .render(&mut fb, None);
    (fb, stats.primary_rays)
}

#[test]
fn a_scissor_outside_the_image_is_an_error() {
    let (scene, cam) = default_view();
    let draw = DrawList::from_scene(&scene);
    let mut fb = FrameBuffer::new(W, H).unwrap();
    for (s, words) in [
        (
            Scissor {
                x: 90,
                y: 0,
                width: 7,
                height: 4,
            },
            ["reaches outside", "96x64"],
        ),
        (
            Scissor {
                x: 0,
                y: 0,
                width: 0,
                height: 4,
            },
            ["is empty", "at least 1"],
        ),
    ] {
        let settings = RasterSettings {
            scissor: Some(s),
            ..Default::default()
        };
        let errors = [
            Rasterizer::new()
                .render(
                    &draw,
                    &RasterView::from_camera(&cam),
                    &settings,
                    &mut fb,
                    None,
                )
                .map(|_| ())
                .expect_err("the rasterizer refuses it")
                .to_string(),
            wireframe_segments(&draw, &cam.clip_from_world(), &settings, W, H)
                .map(|_| ())
                .expect_err("the SVG refuses it")
                .to_string(),
        ];
        for e in errors {
            assert!(words.iter().all(|w| e.contains(w)), "{s}: {e}");
        }
    }
}

/// A unit cube seen head-on, orthographic: only the front face survives
/// back-face culling, so the SVG holds its 4 sides and 1 diagonal.
#[test]
fn the_svg_of_a_cube_seen_head_on_is_its_front_face() {
    let mut scene = Scene::default();
    scene.add(
        "box",
        cube(1.0).unwrap(),
        Mat4::IDENTITY,
        Material::plastic(Vec3::new(1.0, 0.0, 0.0)),
    );
    let cam = Camera::from_parts(
        Vec3::new(0.0, 0.0, 5.0),
        Vec3::ZERO,
        Vec3::Y,
        ProjectionKind::Orthographic,
        40f32.to_radians(),
        1.0,
        1.0,
        10.0,
    )
    .unwrap();
    let draw = DrawList::from_scene(&scene);
    let m = cam.clip_from_world();
    let segs = wireframe_segments(&draw, &m, &RasterSettings::default(), 100, 100).unwrap();
    assert_eq!(segs.len(), 5, "{segs:?}");
    // The expected window corners: the face's corners through the matrix.
    let win = |p: Vec3| {
        let c = m * p.extend(1.0);
        Vec2::new((c.x / c.w + 1.0) * 50.0, (1.0 - c.y / c.w) * 50.0)
    };
    let corners: Vec<Vec2> = [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)]
        .iter()
        .map(|&(x, y)| win(Vec3::new(x, y, 0.5)))
        .collect();
    // Symmetric about the centre of the image.
    assert!((corners[0] + corners[2] - Vec2::splat(100.0)).length() < 1e-3);
    let is_corner = |p: Vec2| corners.iter().any(|c| (*c - p).length() < 1e-3);
    for s in &segs {
        assert!(is_corner(s.a) && is_corner(s.b), "{s:?}");
        assert_eq!(s.color, Vec3::new(1.0, 0.0, 0.0));
    }
    // Every side of the square once; the fifth is a diagonal.
    let len = |s: &&pinhole::raster::lines::vector::Segment| (s.b - s.a).length();
    let side = (corners[1] - corners[0]).length();
    assert_eq!(
        segs.iter().filter(|s| (len(s) - side).abs() < 1e-3).count(),
        4
    );
    assert_eq!(
        segs.iter()
            .filter(|s| (len(s) - side * 2f32.sqrt()).abs() < 1e-3)
            .count(),
        1
    );
    // With culling off the back face comes too (its 4 sides and diagonal
    // project onto the front's but are other edges in space); the four side
    // faces are seen edge-on, have zero area and are dropped as degenerate.
    let all = wireframe_segments(
        &draw,
        &m,
        &RasterSettings {
            cull: pinhole::raster::CullMode::None,
            ..Default::default()
        },
        100,
        100,
    )
    .unwrap();
    assert_eq!(all.len(), 2 * 5, "front and back face, each edge once");
}

#[test]
fn the_svg_is_well_formed_clipped_and_holds_the_segments() {
    let (scene, cam) = default_view();
    let draw = DrawList::from_scene(&scene);
    let settings = RasterSettings::default();
    let segs = wireframe_segments(&draw, &cam.clip_from_world(), &settings, W, H).unwrap();
    assert!(segs.len() > 100);
    let text = svg(&segs, W, H, scene.background);
    let doc = roxmltree::Document::parse(&text).expect("well-formed XML");
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "svg");
    assert_eq!(root.attribute("width"), Some("96"));
    let lines: Vec<_> = doc
        .descendants()
        .filter(|n| n.has_tag_name("line"))
        .collect();
    assert_eq!(lines.len(), segs.len());
    for l in &lines {
        for (a, max) in [("x1", W), ("y1", H), ("x2", W), ("y2", H)] {
            let v: f32 = l.attribute(a).unwrap().parse().unwrap();
            assert!(
                (0.0..=max as f32).contains(&v),
                "{a} = {v} outside the viewport"
            );
        }
        assert!(l.attribute("stroke").unwrap().starts_with('#'));
    }
    // Some edges of the default view leave the image: they were clipped.
    let on_border = segs
        .iter()
        .flat_map(|s| [s.a, s.b])
        .filter(|p| {
            p.x.abs() < 1e-3
                || (p.x - W as f32).abs() < 1e-3
                || p.y.abs() < 1e-3
                || (p.y - H as f32).abs() < 1e-3
        })
        .count();
    assert!(on_border > 0);
    // Each <line> is its segment, in order, to the text's 3 decimals.
    for (l, seg) in lines.iter().zip(&segs) {
        let at = |a: &str| l.attribute(a).unwrap().parse::<f32>().unwrap();
        let got = [at("x1"), at("y1"), at("x2"), at("y2")];
        let want = [seg.a.x, seg.a.y, seg.b.x, seg.b.y];
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() <= 5e-4, "{got:?} vs {want:?}");
        }
    }
    // The scissor cuts the segments to its rectangle.
    let s = SCISSORS[0];
    let cut = wireframe_segments(
        &draw,
        &cam.clip_from_world(),
        &RasterSettings {
            scissor: Some(s),
            ..settings
        },
        W,
        H,
    )
    .unwrap();
    assert!(!cut.is_empty() && cut.len() < segs.len());
    for p in cut.iter().flat_map(|s| [s.a, s.b]) {
        assert!(p.x >= s.x as f32 && p.x <= (s.x + s.width) as f32, "{p}");
        assert!(p.y >= s.y as f32 && p.y <= (s.y + s.height) as f32, "{p}");
    }
}
