//! Texture mapping end to end, in both renderers: the level of detail they
//! pick, perspective-correct texture coordinates against the analytic
//! ray–plane answer, and the two renderers against each other.

use std::sync::Arc;

use glam::{Affine2, Mat4, Vec2, Vec3, Vec4};
use pinhole::camera::{Camera, ProjectionKind};
use pinhole::frame::FrameBuffer;
use pinhole::geometry::procedural::plane;
use pinhole::raster::{CullMode, RasterSettings, RasterView, Rasterizer};
use pinhole::scene::{DrawList, Filter, Light, Material, Plane, Scene, Texture, TextureMap, Wrap};
use pinhole::shade::ShadingMode;
use pinhole::trace::camera::CameraRays;
use pinhole::trace::{TraceScene, TraceSettings, Tracer};

fn raster(scene: &Scene, cam: &Camera, w: u32, h: u32, shading: ShadingMode) -> FrameBuffer {
    let draw = DrawList::from_scene(scene);
    let mut fb = FrameBuffer::new(w, h).unwrap();
    let settings = RasterSettings {
        shading,
        cull: CullMode::None,
        ..Default::default()
    };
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

fn trace(scene: &Scene, cam: &Camera, w: u32, h: u32, shading: ShadingMode) -> FrameBuffer {
    let draw = DrawList::from_scene(scene);
    let settings = TraceSettings {
        shading,
        max_depth: 1,
        shadows: false,
        ..Default::default()
    };
    let ts = TraceScene::new(scene, &draw, settings.accel).unwrap();
    let mut fb = FrameBuffer::new(w, h).unwrap();
    Tracer::new(&ts, cam, settings)
        .unwrap()
        .render(&mut fb, None);
    fb
}

fn white_with(map: TextureMap) -> Material {
    Material {
        diffuse_map: Some(map),
        ..Material::plastic(Vec3::ONE)
    }
}

fn sampled(t: Texture, min: Filter, mag: Filter, wrap: Wrap) -> TextureMap {
    let mut m = TextureMap::new(Arc::new(t));
    m.sampler.min_filter = min;
    m.sampler.mag_filter = mag;
    m.sampler.wrap_u = wrap;
    m.sampler.wrap_v = wrap;
    m
}

/// A 2 × 2 square seen straight down by an orthographic camera filling a
/// 64 × 64 image: pixel (i, j) shows uv ((i + ½)/64, 1 − (j + ½)/64), so a
/// texture of side `s` has ρ = s/64 texels per pixel.
fn square_from_above(material: Material) -> (Scene, Camera) {
    let mut s = Scene::default();
    s.add(
        "square",
        plane(2.0, 2.0, 1).unwrap(),
        Mat4::IDENTITY,
        material,
    );
    let cam = Camera::from_parts(
        Vec3::new(0.0, 2.0, 0.0),
        Vec3::ZERO,
        -Vec3::Z,
        ProjectionKind::Orthographic,
        2.0 * 0.5f32.atan(),
        1.0,
        0.5,
        4.0,
    )
    .unwrap();
    (s, cam)
}

fn both(scene: &Scene, cam: &Camera) -> [(&'static str, FrameBuffer); 2] {
    [
        ("raster", raster(scene, cam, 64, 64, ShadingMode::Unlit)),
        ("trace", trace(scene, cam, 64, 64, ShadingMode::Unlit)),
    ]
}

#[test]
fn two_texels_per_pixel_selects_mip_level_one_in_both_renderers() {
    // A checker of 2 × 2-texel squares, 128 texels wide: level 1 is a
    // one-texel checker of pure black and white, level 2 uniform grey. At
    // λ = 1 each pixel centre is a level-1 texel centre: the exact checker;
    // a coarser level would mix in grey.
    let t = Texture::checker(64, Vec3::ZERO, Vec3::ONE, 128).unwrap();
    let (scene, cam) = square_from_above(white_with(sampled(
        t,
        Filter::Trilinear,
        Filter::Bilinear,
        Wrap::Repeat,
    )));
    for (name, fb) in both(&scene, &cam) {
        for j in 0..64 {
            for i in 0..64 {
                let want = ((i + j) % 2) as f32;
                let got = fb.color[j * 64 + i].x;
                assert!(
                    (got - want).abs() < 2e-3,
                    "{name} ({i}, {j}): {got} vs {want}"
                );
            }
        }
    }

    // A one-texel checker shifted half a texel, so pixel centres fall on
    // level-0 texel centres of one colour: nearest aliases to black; the
    // trilinear blend of level 0 (black) and level 1 (grey 0.5) is 0.5
    // only at λ ≥ 1.
    let shifted = |min, mag| {
        let mut m = sampled(
            Texture::checker(128, Vec3::ZERO, Vec3::ONE, 128).unwrap(),
            min,
            mag,
            Wrap::Repeat,
        );
        m.transform = Affine2::from_translation(Vec2::new(0.5, -0.5) / 128.0);
        square_from_above(white_with(m))
    };
    let (scene, cam) = shifted(Filter::Trilinear, Filter::Bilinear);
    for (name, fb) in both(&scene, &cam) {
        let worst = fb
            .color
            .iter()
            .map(|c| (c.x - 0.5).abs())
            .fold(0.0, f32::max);
        assert!(worst < 2e-3, "{name}: trilinear off grey by {worst}");
    }
    let (scene, cam) = shifted(Filter::Nearest, Filter::Nearest);
    for (name, fb) in both(&scene, &cam) {
        assert!(
            fb.color.iter().all(|c| c.x == 0.0),
            "{name}: nearest should alias to black"
        );
    }
}

/// A floor plane y = 0 seen from 0.4 above it, looking far down −z: a
/// grazing angle, huge triangles in the rasterizer's stand-in.
fn grazing_floor(map: TextureMap) -> (Scene, Camera, Plane) {
    let floor = Plane {
        name: "floor".into(),
        point: Vec3::ZERO,
        normal: Vec3::Y,
        material: Material {
            specular: Vec3::ZERO,
            ..white_with(map)
        },
    };
    let mut s = Scene::default();
    s.planes.push(floor.clone());
    s.lights
        .push(Light::directional(Vec3::new(0.3, -1.0, -0.4), Vec3::ONE));
    s.ambient = Vec3::splat(0.1);
    let cam = Camera::from_parts(
        Vec3::new(0.0, 0.4, 0.0),
        Vec3::new(0.0, 0.0, -10.0),
        Vec3::Y,
        ProjectionKind::Perspective,
        50f32.to_radians(),
        1.5,
        0.1,
        200.0,
    )
    .unwrap();
    (s, cam, floor)
}

/// The uv each pixel centre sees: the camera ray met with the plane.
fn analytic_uv(cam: &Camera, floor: &Plane, w: u32, h: u32) -> Vec<Option<Vec2>> {
    let rays = CameraRays::new(cam, w, h);
    (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| {
            let r = rays.ray(x as f32 + 0.5, y as f32 + 0.5, (0.5, 0.5));
            let t = -r.origin.y / r.direction.y;
            (t > 0.0 && t <= 1.0).then(|| floor.uv_at(r.at(t)))
        })
        .collect()
}

#[test]
fn perspective_correct_uv_matches_the_ray_plane_answer() {
    // A texture whose colour is its own texture coordinate: red = u',
    // green = 1 − v' (bilinear reproduces a linear ramp exactly between
    // the first and last texel centres). The map squeezes x ∈ [−10, 10],
    // z ∈ [−40, 0] into [0, 1]².
    let n = 256u32;
    let texels = (0..n * n)
        .map(|i| {
            Vec4::new(
                ((i % n) as f32 + 0.5) / n as f32,
                ((i / n) as f32 + 0.5) / n as f32,
                0.0,
                1.0,
            )
        })
        .collect();
    let mut map = sampled(
        Texture::from_linear("uv", n, n, texels).unwrap(),
        Filter::Bilinear,
        Filter::Bilinear,
        Wrap::Clamp,
    );
    map.transform = Affine2::from_scale_angle_translation(
        Vec2::new(1.0 / 20.0, 1.0 / 40.0),
        0.0,
        Vec2::new(0.5, 0.0),
    );
    let transform = map.transform;
    let (scene, cam, floor) = grazing_floor(map);
    let (w, h) = (240u32, 160u32);
    let want = analytic_uv(&cam, &floor, w, h);
    let inside =
        |t: Vec2| t.min_element() > 1.0 / n as f32 && t.max_element() < 1.0 - 1.0 / n as f32;
    for (name, fb) in [
        ("raster", raster(&scene, &cam, w, h, ShadingMode::Unlit)),
        ("trace", trace(&scene, &cam, w, h, ShadingMode::Unlit)),
    ] {
        let (mut checked, mut worst) = (0, 0.0f32);
        for (k, uv) in want.iter().enumerate() {
            let Some(uv) = uv else { continue };
            let t = transform.transform_point2(*uv);
            if !inside(t) || !fb.depth[k].is_finite() {
                continue;
            }
            let got = Vec2::new(fb.color[k].x, 1.0 - fb.color[k].y);
            worst = worst.max((got - t).abs().max_element());
            checked += 1;
        }
        // Screen-affine interpolation across these triangles (hundreds of
        // units long) would be off by tenths; perspective-correct is off by
        // float rounding of the large coordinates only.
        assert!(checked > 8000, "{name}: only {checked} pixels checked");
        assert!(worst < 1e-3, "{name}: uv off by {worst}");
    }
}

#[test]
fn rasterizer_and_ray_tracer_agree_on_a_textured_plane() {
    // A checker of 8 × 8 squares per unit, trilinear, lit by a directional
    // light; compared away from the squares' edges, where a pixel's colour
    // depends on sub-pixel positions the two renderers compute differently.
    let map = TextureMap::new(Arc::new(
        Texture::checker(8, Vec3::new(0.9, 0.8, 0.3), Vec3::new(0.1, 0.2, 0.6), 256).unwrap(),
    ));
    let (scene, cam, floor) = grazing_floor(map);
    let (w, h) = (240u32, 160u32);
    let uv = analytic_uv(&cam, &floor, w, h);
    let r = raster(&scene, &cam, w, h, ShadingMode::Phong);
    let t = trace(&scene, &cam, w, h, ShadingMode::Phong);
    // A pixel is away from edges when the checker square is the same at
    // its centre and at its eight neighbours' centres.
    let square = |p: Vec2| ((p * 8.0).floor().element_sum() as i64).rem_euclid(2);
    let (mut compared, mut bad, mut worst) = (0, 0, 0.0f32);
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            let at = |dx: i32, dy: i32| {
                uv[((y as i32 + dy) as u32 * w + (x as i32 + dx) as u32) as usize]
            };
            let Some(c) = at(0, 0) else { continue };
            let interior = (-1..=1)
                .all(|dy| (-1..=1).all(|dx| at(dx, dy).is_some_and(|q| square(q) == square(c))));
            let k = (y * w + x) as usize;
            if !interior || !r.depth[k].is_finite() || !t.depth[k].is_finite() {
                continue;
            }
            compared += 1;
            let d = (r.color[k] - t.color[k]).abs().max_element();
            worst = worst.max(d);
            if d > 2.0 / 255.0 {
                bad += 1;
            }
        }
    }
    assert!(compared > 5000, "only {compared} pixels compared");
    // Every interior pixel within 2/255 (linear) of its twin.
    assert_eq!(bad, 0, "{bad} of {compared} pixels differ (worst {worst})");
}
