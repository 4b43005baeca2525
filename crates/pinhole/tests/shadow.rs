//! Shadow maps against their twin, the ray tracer's shadow rays (ray
//! casting, `max_depth` 1), on the same scene and camera, for each kind of
//! light and for masked and blended casters; Whitted's transmitted shadow;
//! and the depth bias on lit planes.

use glam::{Mat4, Vec3};
use pinhole::camera::{Camera, ProjectionKind};
use pinhole::frame::FrameBuffer;
use pinhole::geometry::procedural::plane;
use pinhole::raster::{RasterSettings, RasterView, Rasterizer, ShadowFilter, ShadowSettings};
use pinhole::scene::{light_kinds, DrawList, Light, Material, Scene};
use pinhole::trace::{TraceScene, TraceSettings, Tracer};

const W: u32 = 320;
const H: u32 = 180;

fn camera() -> Camera {
    Camera::from_parts(
        Vec3::new(3.2, 3.6, 5.4),
        Vec3::new(0.0, 0.3, 0.0),
        Vec3::Y,
        ProjectionKind::Perspective,
        45f32.to_radians(),
        W as f32 / H as f32,
        1.0,
        20.0,
    )
    .unwrap()
}

fn raster(scene: &Scene, cam: &Camera, shadows: Option<ShadowFilter>) -> FrameBuffer {
    let draw = DrawList::from_scene(scene);
    let mut fb = FrameBuffer::new(W, H).unwrap();
    let mut r = Rasterizer::new();
    if let Some(filter) = shadows {
        r.set_shadows(ShadowSettings {
            filter,
            ..ShadowSettings::on()
        })
        .unwrap();
    }
    let stats = r
        .render(
            &draw,
            &RasterView::from_camera(cam),
            &RasterSettings::default(),
            &mut fb,
            None,
        )
        .unwrap();
    assert_eq!(
        stats.shadow.passes > 0,
        shadows.is_some() && !scene.lights.is_empty()
    );
    fb
}

fn trace(scene: &Scene, cam: &Camera, shadows: bool) -> FrameBuffer {
    let draw = DrawList::from_scene(scene);
    let ts = TraceScene::new(scene, &draw, Default::default()).unwrap();
    let mut fb = FrameBuffer::new(W, H).unwrap();
    // Ray casting; a blended surface needs one more level for the camera
    // to see through it, as the rasterizer composites it.
    let blended = draw
        .materials
        .iter()
        .any(|m| m.alpha_mode == pinhole::scene::AlphaMode::Blend);
    let settings = TraceSettings {
        max_depth: if blended { 2 } else { 1 },
        shadows,
        ..TraceSettings::default()
    };
    Tracer::new(&ts, cam, settings)
        .unwrap()
        .render(&mut fb, None);
    fb
}

/// Per pixel: 0 the light does not reach it (or no surface), 1 lit,
/// 2 shadowed; from renders without the light, with it unshadowed and with
/// it shadowed. Shadowed means less than half the light's term arrives.
fn classify(ambient: &FrameBuffer, off: &FrameBuffer, on: &FrameBuffer) -> Vec<u8> {
    (0..ambient.color.len())
        .map(|i| {
            if !off.depth[i].is_finite() {
                return 0;
            }
            let a = ambient.color[i].element_sum();
            let full = off.color[i].element_sum() - a;
            let got = on.color[i].element_sum() - a;
            if full < 0.01 {
                0
            } else if got < 0.5 * full {
                2
            } else {
                1
            }
        })
        .collect()
}

/// Compares shadow-map and shadow-ray classification of every pixel the
/// light reaches in either renderer; returns (agreeing fraction, pixels
/// compared, disagreeing pixels farther than 2 px from an edge of the ray
/// tracer's classification).
fn agreement(
    dark: &Scene,
    cam: &Camera,
    light: Light,
    filter: ShadowFilter,
) -> (f64, usize, usize) {
    let cam = *cam;
    let mut lit = dark.clone();
    lit.lights = vec![light];
    let r = classify(
        &raster(dark, &cam, None),
        &raster(&lit, &cam, None),
        &raster(&lit, &cam, Some(filter)),
    );
    let off = trace(&lit, &cam, false);
    let t = classify(&trace(dark, &cam, false), &off, &trace(&lit, &cam, true));
    let (w, h) = (W as i32, H as i32);
    // An edge: the ray tracer's class changes (a shadow's edge, the
    // terminator) or the visible surface does (a silhouette, where an
    // object's contact shadow begins) within 2 pixels.
    let near_edge = |x: i32, y: i32| {
        let i = (y * w + x) as usize;
        let (c, d) = (t[i], off.depth[i]);
        (-2..=2).any(|dy| {
            (-2..=2).any(|dx| {
                let (u, v) = (x + dx, y + dy);
                if u < 0 || v < 0 || u >= w || v >= h {
                    return false;
                }
                let j = (v * w + u) as usize;
                // NaN and infinity (background) count as another surface.
                let same_surface = (off.depth[j] - d).abs() < 0.02 * d;
                t[j] != c || !same_surface
            })
        })
    };
    let (mut compared, mut agree, mut stray) = (0, 0, 0);
    let (mut shadowed, mut lit_px) = (0, 0);
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            if r[i] == 0 && t[i] == 0 {
                continue;
            }
            compared += 1;
            shadowed += (t[i] == 2) as usize;
            lit_px += (t[i] == 1) as usize;
            if r[i] == t[i] {
                agree += 1;
            } else if !near_edge(x, y) {
                eprintln!("stray at ({x}, {y}): raster {} trace {}", r[i], t[i]);
                stray += 1;
            }
        }
    }
    // The scene must show both: otherwise agreement says nothing.
    assert!(
        shadowed > compared / 20 && lit_px > compared / 5,
        "{shadowed} shadowed, {lit_px} lit of {compared}"
    );
    (agree as f64 / compared as f64, compared, stray)
}

fn check(name: &str, light: Light) {
    check_on(&light_kinds::geometry(), name, light);
}

fn check_on(scene: &Scene, name: &str, light: Light) {
    check_seen(scene, &camera(), name, light);
}

fn check_seen(scene: &Scene, cam: &Camera, name: &str, light: Light) {
    for filter in [ShadowFilter::None, ShadowFilter::Pcf] {
        let (frac, n, stray) = agreement(scene, cam, light, filter);
        eprintln!(
            "{name} {filter}: {:.2} % of {n} pixels agree, {stray} away from edges",
            frac * 100.0
        );
        assert!(frac >= 0.97, "{name} {filter}: {frac}");
        assert_eq!(
            stray, 0,
            "{name} {filter}: disagreements away from shadow edges"
        );
    }
}

#[test]
fn directional_shadow_map_agrees_with_shadow_rays() {
    check("directional", light_kinds::sun());
}

#[test]
fn spot_shadow_map_agrees_with_shadow_rays() {
    check("spot", light_kinds::spot());
}

#[test]
fn point_cube_map_agrees_with_shadow_rays() {
    check("point", light_kinds::point());
}

#[test]
fn wide_spot_cube_map_agrees_with_shadow_rays() {
    // A cone wider than 60° half-angle is shadowed through a cube map.
    let s = light_kinds::spot();
    let wide = Light::spot(
        Vec3::new(0.3, 2.4, 1.6),
        Vec3::new(-0.2, -1.0, -0.5),
        75f32.to_radians(),
        1.0,
        s.color,
    );
    check("wide spot", wide);
}

/// The shapes behind a fence: a panel standing on the floor, alpha-masked
/// by a checker, and over the ball a hidden panel (an untextured mask
/// below its cutoff).
fn fenced() -> Scene {
    use pinhole::math::transform::{rotation_x, translation};
    use pinhole::scene::{AlphaMode, Texture, TextureMap};
    let (n, side) = (64u32, 16u32);
    let texels = (0..n * n)
        .map(|i| {
            let (x, y) = (i % n / side, i / n / side);
            glam::Vec4::new(1.0, 1.0, 1.0, ((x + y) % 2 == 0) as u32 as f32)
        })
        .collect();
    let checker = std::sync::Arc::new(Texture::from_linear("checker", n, n, texels).unwrap());
    let mut s = light_kinds::geometry();
    s.add(
        "fence",
        plane(3.2, 1.2, 1).unwrap(),
        translation(Vec3::new(0.0, 0.6, -1.9)) * rotation_x(90f32.to_radians()),
        Material {
            alpha_mode: AlphaMode::Mask(0.5),
            diffuse_map: Some(TextureMap::new(checker)),
            ..Material::default()
        },
    );
    s.add(
        "hidden",
        plane(1.4, 1.4, 1).unwrap(),
        translation(Vec3::new(0.7, 1.5, 0.6)),
        Material {
            alpha_mode: AlphaMode::Mask(0.5),
            opacity: 0.2,
            ..Material::default()
        },
    );
    s
}

/// Alpha-masked casters against shadow rays: the fence shadows the floor
/// through its clear squares in both renderers, and the hidden panel
/// shadows nothing in either (it would darken the ball and the floor
/// under it if either renderer let it cast).
#[test]
fn masked_casters_agree_with_shadow_rays() {
    let scene = fenced();
    // Lights behind the fence, so that its shadow falls forward.
    check_on(
        &scene,
        "masked, directional",
        Light::directional(Vec3::new(0.25, -0.8, 0.9), Vec3::ONE),
    );
    check_on(
        &scene,
        "masked, spot",
        Light::spot(
            Vec3::new(-0.4, 3.0, -4.0),
            Vec3::new(0.1, -0.6, 0.8),
            50f32.to_radians(),
            1.0,
            Vec3::ONE,
        ),
    );
}

/// The fence and the panel blended instead of masked: the checker's
/// texels are clear (alpha 0) or solid (1), and the panel's alpha is 0, so
/// shadow maps (which skip fully transparent texels) and shadow rays
/// (attenuated by `1 − alpha`) must agree: shadow through the solid
/// squares, none through the clear ones or from the panel.
#[test]
fn blended_casters_agree_with_shadow_rays() {
    use pinhole::scene::AlphaMode;
    let mut scene = fenced();
    for o in &mut scene.objects {
        if o.name == "fence" || o.name == "hidden" {
            for m in &mut o.materials {
                m.alpha_mode = AlphaMode::Blend;
                if o.name == "hidden" {
                    m.opacity = 0.0;
                }
            }
        }
    }
    check_on(
        &scene,
        "blended, directional",
        Light::directional(Vec3::new(0.25, -0.8, 0.9), Vec3::ONE),
    );
    check_on(
        &scene,
        "blended, spot",
        Light::spot(
            Vec3::new(-0.4, 3.0, -4.0),
            Vec3::new(0.1, -0.6, 0.8),
            50f32.to_radians(),
            1.0,
            Vec3::ONE,
        ),
    );
}

/// Whitted's transmitted shadow: under a blended panel of alpha 0.3 the
/// floor receives 0.7 of the light's diffuse term, under two such panels
/// 0.49, and through an opaque one nothing.
#[test]
fn shadow_rays_are_attenuated_by_blended_surfaces() {
    use pinhole::math::transform::translation;
    use pinhole::scene::AlphaMode;
    let floor_term = |panels: &[f32]| {
        let mut s = Scene {
            ambient: Vec3::ZERO,
            ..Scene::default()
        };
        let matte = Material {
            specular: Vec3::ZERO,
            ..Material::plastic(Vec3::ONE)
        };
        s.add(
            "floor",
            plane(4.0, 4.0, 1).unwrap(),
            Mat4::IDENTITY,
            matte.clone(),
        );
        for (k, &alpha) in panels.iter().enumerate() {
            s.add(
                "panel",
                plane(1.0, 1.0, 1).unwrap(),
                translation(Vec3::new(0.0, 1.0 + 0.5 * k as f32, 0.0)),
                Material {
                    opacity: alpha,
                    alpha_mode: AlphaMode::Blend,
                    ..matte.clone()
                },
            );
        }
        s.lights = vec![Light::directional(-Vec3::Y, Vec3::ONE)];
        // From beside the panels (the ray passes them) to the floor under
        // their centre.
        let cam = Camera::from_parts(
            Vec3::new(1.6, 3.0, 0.0),
            Vec3::ZERO,
            Vec3::Z,
            ProjectionKind::Perspective,
            1f32.to_radians(),
            1.0,
            0.5,
            10.0,
        )
        .unwrap();
        let fb = trace(&s, &cam, true);
        fb.color[(H / 2 * W + W / 2) as usize].x
    };
    assert!((floor_term(&[]) - 1.0).abs() < 1e-4);
    assert!(
        (floor_term(&[0.3]) - 0.7).abs() < 1e-4,
        "{}",
        floor_term(&[0.3])
    );
    assert!((floor_term(&[0.3, 0.3]) - 0.49).abs() < 1e-4);
    assert_eq!(floor_term(&[1.0]), 0.0);
}

/// A small box on a floor two hundred times its size, seen from just
/// above the floor: one map over all the floor the camera sees would give
/// the box a few texels and a bias taller than the box (its shadow was
/// lost); the cascades split the view's depth range so that near the
/// camera the texels are small. Directional and distant point lights (the
/// CLI's default lights for a model are two such).
#[test]
fn a_small_caster_on_a_vast_floor_keeps_its_shadow() {
    use pinhole::geometry::procedural::cube;
    use pinhole::math::transform::translation;
    let mut scene = Scene {
        ambient: Vec3::splat(0.08),
        ..Scene::default()
    };
    scene.add(
        "floor",
        plane(160.0, 204.0, 1).unwrap(),
        translation(Vec3::new(0.0, 0.0, -98.0)),
        Material::default(),
    );
    scene.add(
        "box",
        cube(1.0).unwrap(),
        translation(Vec3::new(0.0, 0.5, -3.0)),
        Material::default(),
    );
    let cam = Camera::from_parts(
        Vec3::new(1.4, 1.0, 0.5),
        Vec3::new(0.0, 0.3, -3.0),
        Vec3::Y,
        ProjectionKind::Perspective,
        50f32.to_radians(),
        W as f32 / H as f32,
        0.05,
        400.0,
    )
    .unwrap();
    let lights = [
        (
            "directional",
            Light::directional(Vec3::new(-0.6, -0.45, -0.4), Vec3::ONE),
        ),
        (
            "far point",
            Light::point(Vec3::new(-250.0, 200.0, 160.0), Vec3::ONE),
        ),
    ];
    for (name, light) in lights {
        let mut lit = scene.clone();
        lit.lights = vec![light];
        let t = classify(
            &trace(&scene, &cam, false),
            &trace(&lit, &cam, false),
            &trace(&lit, &cam, true),
        );
        let shadowed = t.iter().filter(|&&c| c == 2).count();
        assert!(shadowed > 200, "{name}: {shadowed} pixels in shadow");
        for filter in [ShadowFilter::None, ShadowFilter::Pcf] {
            let r = classify(
                &raster(&scene, &cam, None),
                &raster(&lit, &cam, None),
                &raster(&lit, &cam, Some(filter)),
            );
            // The shadow is a small part of the picture: its own pixels
            // must agree (a lost shadow agrees on all the rest).
            let both = t
                .iter()
                .zip(&r)
                .filter(|&(a, b)| *a == 2 && *b == 2)
                .count();
            let either = t
                .iter()
                .zip(&r)
                .filter(|&(a, b)| *a == 2 || *b == 2)
                .count();
            eprintln!("{name} {filter}: {both} of {either} shadowed pixels agree");
            assert!(
                both as f64 >= 0.9 * either as f64,
                "{name} {filter}: {both} of {either} shadowed pixels agree"
            );
        }
    }
}

/// A lit plane facing a light, at angles up to grazing, has no
/// self-shadowed pixel: with shadows on, every pixel is exactly as with
/// shadows off.
#[test]
fn lit_plane_is_not_self_shadowed() {
    let mut floor = Scene::default();
    floor.add(
        "floor",
        plane(8.0, 8.0, 8).unwrap(),
        Mat4::IDENTITY,
        Material::plastic(Vec3::splat(0.7)),
    );
    let cam = camera();
    let mut lights = Vec::new();
    for deg in [0.0f32, 30.0, 60.0, 75.0, 85.0] {
        let a = deg.to_radians();
        lights.push(Light::directional(
            Vec3::new(a.sin(), -a.cos(), 0.3 * a.sin()),
            Vec3::ONE,
        ));
    }
    lights.push(Light::spot(
        Vec3::new(1.0, 3.0, 1.0),
        Vec3::new(-0.2, -1.0, -0.1),
        40f32.to_radians(),
        1.0,
        Vec3::ONE,
    ));
    lights.push(Light::spot(
        Vec3::new(-4.0, 0.6, 0.0),
        Vec3::new(1.0, -0.3, 0.0),
        50f32.to_radians(),
        1.0,
        Vec3::ONE,
    ));
    lights.push(Light::point(Vec3::new(0.5, 2.0, -0.5), Vec3::ONE));
    lights.push(Light::point(Vec3::new(-3.0, 0.3, 2.0), Vec3::ONE));
    for light in lights {
        let mut s = floor.clone();
        s.lights = vec![light];
        let off = raster(&s, &cam, None);
        for filter in [ShadowFilter::None, ShadowFilter::Pcf] {
            let on = raster(&s, &cam, Some(filter));
            let bad = off
                .color
                .iter()
                .zip(&on.color)
                .filter(|(a, b)| a != b)
                .count();
            assert_eq!(bad, 0, "{light:?} {filter}: {bad} self-shadowed pixels");
        }
    }
}

/// Shadows are deterministic: same bytes for any number of threads.
#[test]
fn shadowed_render_is_the_same_for_any_thread_count() {
    let cam = camera();
    let s = light_kinds::scene();
    let render = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| raster(&s, &cam, Some(ShadowFilter::Pcf)))
    };
    let one = render(1);
    for n in [2, 3] {
        assert!(one.color == render(n).color, "{n} threads");
    }
}
