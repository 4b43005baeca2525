//! The ray tracer against its twin, the rasterizer, and against analytic
//! answers.

mod common;

use glam::{Mat4, Vec3};
use pinhole::camera::{Camera, ProjectionKind};
use pinhole::frame::FrameBuffer;
use pinhole::geometry::procedural::{torus, uv_sphere};
use pinhole::raster::{RasterSettings, RasterView, Rasterizer};
use pinhole::scene::{DrawList, Light, Material, Scene, Sphere};
use pinhole::shade::ShadingMode;
use pinhole::trace::accel::AccelKind;
use pinhole::trace::{TraceScene, TraceSettings, Tracer};

fn raster(scene: &Scene, cam: &Camera, w: u32, h: u32, shading: ShadingMode) -> FrameBuffer {
    let draw = DrawList::from_scene(scene);
    let mut fb = FrameBuffer::new(w, h).unwrap();
    let settings = RasterSettings {
        shading,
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

fn trace(scene: &Scene, cam: &Camera, w: u32, h: u32, settings: TraceSettings) -> FrameBuffer {
    let draw = DrawList::from_scene(scene);
    let ts = TraceScene::new(scene, &draw, settings.accel).unwrap();
    let mut fb = FrameBuffer::new(w, h).unwrap();
    Tracer::new(&ts, cam, settings)
        .unwrap()
        .render(&mut fb, None);
    fb
}

/// A convex mesh (no shadows, no mirrors) seen in perspective.
fn convex_scene() -> (Scene, Camera) {
    let mut s = Scene::default();
    s.add(
        "ball",
        uv_sphere(1.0, 48, 24).unwrap(),
        Mat4::from_rotation_y(0.3),
        Material::plastic(Vec3::new(0.7, 0.3, 0.2)),
    );
    s.lights
        .push(Light::point(Vec3::new(3.0, 4.0, 5.0), Vec3::ONE));
    s.lights.push(Light::directional(
        Vec3::new(-1.0, -0.2, -0.5),
        Vec3::splat(0.3),
    ));
    let cam = Camera::frame_sphere(
        Vec3::ZERO,
        1.0,
        Vec3::new(0.3, 0.4, 1.0),
        Vec3::Y,
        ProjectionKind::Perspective,
        0.7,
        1.25,
    )
    .unwrap();
    (s, cam)
}

/// Pixels next to a change of coverage (silhouettes), where the two
/// renderers may legitimately differ by a pixel's worth of sampling.
fn silhouette(fb: &FrameBuffer, x: u32, y: u32) -> bool {
    let at = |x: i64, y: i64| {
        if x < 0 || y < 0 || x >= fb.width as i64 || y >= fb.height as i64 {
            false
        } else {
            fb.depth[(y as u32 * fb.width + x as u32) as usize].is_finite()
        }
    };
    let c = at(x as i64, y as i64);
    (-1..=1).any(|dy| (-1..=1).any(|dx| at(x as i64 + dx, y as i64 + dy) != c))
}

#[test]
fn depth_and_phong_agree_with_the_rasterizer() {
    let (scene, cam) = convex_scene();
    let (w, h) = (200, 160);
    let r = raster(&scene, &cam, w, h, ShadingMode::Phong);
    // Without shadow rays: a tessellated ball shadows itself near the
    // terminator (its facets block light its smooth normals face), which the
    // rasterizer without shadow maps cannot show.
    let t = trace(
        &scene,
        &cam,
        w,
        h,
        TraceSettings {
            shadows: false,
            ..Default::default()
        },
    );
    let mut covered = 0;
    let mut depth_ok = 0;
    let mut colour_bad = 0;
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            let (dr, dt) = (r.depth[i], t.depth[i]);
            if dr.is_finite() != dt.is_finite() {
                assert!(silhouette(&r, x, y), "coverage differs inside at ({x},{y})");
                continue;
            }
            if !dr.is_finite() {
                continue;
            }
            covered += 1;
            if ((dr - dt) / dr).abs() < 1e-4 {
                depth_ok += 1;
            } else {
                assert!(silhouette(&r, x, y), "depth {dr} vs {dt} at ({x},{y})");
            }
            if !silhouette(&r, x, y) && (r.color[i] - t.color[i]).abs().max_element() > 2e-3 {
                colour_bad += 1;
            }
        }
    }
    assert!(covered > 10_000, "{covered}");
    assert!(
        depth_ok as f64 >= 0.995 * covered as f64,
        "{depth_ok} of {covered}"
    );
    assert_eq!(colour_bad, 0, "Phong colours differ away from silhouettes");
}

#[test]
fn every_acceleration_structure_gives_the_same_image() {
    let (mut scene, cam) = convex_scene();
    scene.add(
        "ring",
        torus(1.4, 0.2, 32, 16).unwrap(),
        Mat4::from_rotation_x(1.2),
        Material::plastic(Vec3::new(0.2, 0.5, 0.8)),
    );
    scene.spheres.push(Sphere {
        name: "s".into(),
        center: Vec3::new(0.8, 0.9, 0.5),
        radius: 0.3,
        material: Material::default(),
    });
    let reference = trace(
        &scene,
        &cam,
        96,
        72,
        TraceSettings {
            accel: AccelKind::None,
            ..Default::default()
        },
    );
    for accel in AccelKind::ALL {
        let draw = DrawList::from_scene(&scene);
        if let Err(e) = TraceScene::new(&scene, &draw, accel) {
            panic!("{accel} does not build: {e}");
        }
        let img = trace(
            &scene,
            &cam,
            96,
            72,
            TraceSettings {
                accel,
                ..Default::default()
            },
        );
        // Colour and depth (ids and normals: `tests/aov.rs`).
        assert_eq!(img.color, reference.color, "{accel}");
        let bits = |fb: &FrameBuffer| fb.depth.iter().map(|d| d.to_bits()).collect::<Vec<_>>();
        assert!(bits(&img) == bits(&reference), "{accel}: depth");
    }
}

#[test]
fn the_image_does_not_depend_on_the_thread_count() {
    let (scene, cam) = convex_scene();
    let settings = TraceSettings {
        samples: 4,
        ..Default::default()
    };
    common::assert_same_bits_over_threads(|| trace(&scene, &cam, 64, 48, settings));
}

/// Glass of index 1 with no surface colour bends nothing and shows
/// nothing: I = (1 − k_t)·0 + k_t·I_behind with k_t = 1. Without shadow
/// rays (which the glass would block), the image equals the scene without
/// the glass, but along the glass's outline, where the secondary rays'
/// offset shows. With index 1.5 the shaded ball behind it is displaced.
#[test]
fn index_one_glass_is_invisible() {
    let (scene, _) = convex_scene();
    // Far enough back that the near plane is in front of the glass.
    let cam = Camera::frame_sphere(
        Vec3::ZERO,
        2.2,
        Vec3::Z,
        Vec3::Y,
        ProjectionKind::Perspective,
        0.7,
        1.25,
    )
    .unwrap();
    let mut with_glass = scene.clone();
    with_glass.spheres.push(Sphere {
        name: "clear".into(),
        center: Vec3::new(0.1, 0.05, 1.5),
        radius: 0.6,
        material: Material {
            opacity: 0.0,
            ior: 1.0,
            ambient: Vec3::ZERO,
            diffuse: Vec3::ZERO,
            specular: Vec3::ZERO,
            ..Material::default()
        },
    });
    let lit = TraceSettings {
        max_depth: 4,
        shadows: false,
        ..Default::default()
    };
    let a = trace(&scene, &cam, 160, 128, lit);
    let b = trace(&with_glass, &cam, 160, 128, lit);
    let differ = a
        .color
        .iter()
        .zip(&b.color)
        .filter(|(p, q)| (**p - **q).abs().max_element() > 1e-4)
        .count();
    assert!(differ <= a.color.len() / 400, "{differ} pixels differ");
    // And with index 1.5 the glass is visible: it bends the view.
    with_glass.spheres[0].material.ior = 1.5;
    let c = trace(&with_glass, &cam, 160, 128, lit);
    let bent = a
        .color
        .iter()
        .zip(&c.color)
        .filter(|(p, q)| (**p - **q).abs().max_element() > 1e-3)
        .count();
    assert!(
        bent > 10 * differ.max(10),
        "{bent} pixels change under refraction"
    );
}

#[test]
fn bad_settings_are_errors() {
    let (scene, cam) = convex_scene();
    let draw = DrawList::from_scene(&scene);
    let ts = TraceScene::new(&scene, &draw, AccelKind::Bvh).unwrap();
    for bad in [
        TraceSettings {
            max_depth: 0,
            ..Default::default()
        },
        TraceSettings {
            samples: 0,
            ..Default::default()
        },
        TraceSettings {
            aperture: -0.1,
            ..Default::default()
        },
        TraceSettings {
            aperture: f32::NAN,
            ..Default::default()
        },
        TraceSettings {
            focus_distance: Some(0.0),
            ..Default::default()
        },
    ] {
        assert!(Tracer::new(&ts, &cam, bad).is_err(), "{bad:?}");
    }
}

/// A checker of alpha 1 and 0 in `cells`² squares over `n`² texels.
fn alpha_checker(n: u32, cells: u32) -> std::sync::Arc<pinhole::scene::Texture> {
    let side = n / cells;
    let texels = (0..n * n)
        .map(|i| {
            let (x, y) = (i % n / side, i / n / side);
            glam::Vec4::new(1.0, 1.0, 1.0, ((x + y) % 2 == 0) as u32 as f32)
        })
        .collect();
    std::sync::Arc::new(pinhole::scene::Texture::from_linear("checker", n, n, texels).unwrap())
}

/// Alpha masks cut holes in both renderers alike: a panel masked by a
/// checker in front of a red wall, seen head-on, shows the wall exactly
/// where the texel under a pixel is clear (one texel from the squares'
/// edges), in the traced image (colour and depth) and the rasterized one;
/// and a hidden material (untextured, below its cutoff) shows nowhere.
#[test]
fn alpha_masks_cut_holes_that_rays_pass_through() {
    use pinhole::geometry::procedural::plane;
    use pinhole::math::transform::{rotation_x, translation};
    use pinhole::scene::{AlphaMode, TextureMap};
    let (n, cells) = (64u32, 4u32);
    let unlit = |c: Vec3| Material {
        ambient: Vec3::ZERO,
        diffuse: c,
        specular: Vec3::ZERO,
        ..Material::default()
    };
    let mut scene = Scene::default();
    let facing_z = rotation_x(90f32.to_radians());
    scene.add(
        "wall",
        plane(6.0, 6.0, 1).unwrap(),
        translation(Vec3::new(0.0, 0.0, -1.0)) * facing_z,
        unlit(Vec3::X),
    );
    scene.add(
        "panel",
        plane(2.0, 2.0, 1).unwrap(),
        facing_z,
        Material {
            alpha_mode: AlphaMode::Mask(0.5),
            diffuse_map: Some(TextureMap::new(alpha_checker(n, cells))),
            ..unlit(Vec3::ONE)
        },
    );
    scene.spheres.push(Sphere {
        name: "hidden".into(),
        center: Vec3::new(0.3, -0.2, 1.0),
        radius: 0.5,
        material: Material {
            alpha_mode: AlphaMode::Mask(0.5),
            opacity: 0.2,
            ..unlit(Vec3::Y)
        },
    });
    let (w, h) = (120u32, 120u32);
    let cam = Camera::from_parts(
        Vec3::new(0.0, 0.0, 5.0),
        Vec3::ZERO,
        Vec3::Y,
        ProjectionKind::Orthographic,
        2.0 * (1.2f32 / 5.0).atan(),
        1.0,
        1.0,
        10.0,
    )
    .unwrap();
    let settings = TraceSettings {
        max_depth: 1,
        shadows: false,
        shading: ShadingMode::Unlit,
        ..Default::default()
    };
    let traced = trace(&scene, &cam, w, h, settings);
    let rastered = raster(&scene, &cam, w, h, ShadingMode::Unlit);
    let rays = pinhole::trace::camera::CameraRays::new(&cam, w, h);
    let (mut holes, mut solid) = (0, 0);
    for y in 0..h {
        for x in 0..w {
            let ray = rays.ray(x as f32 + 0.5, y as f32 + 0.5, (0.5, 0.5));
            let p = ray.at(-ray.origin.z / ray.direction.z);
            if p.x.abs() >= 1.0 || p.y.abs() >= 1.0 {
                continue; // Off the panel.
            }
            // The plane's uvs: u along +x, v along +y, 0 to 1 over the panel.
            let (tx, ty) = (
                (p.x + 1.0) / 2.0 * n as f32,
                (1.0 - (p.y + 1.0) / 2.0) * n as f32,
            );
            let side = (n / cells) as f32;
            let edge = |t: f32| (t - (t / side).round() * side).abs() < 1.0;
            if edge(tx) || edge(ty) {
                continue;
            }
            let clear = ((tx / side) as u32 + (ty / side) as u32) % 2 == 1;
            let i = (y * w + x) as usize;
            let want = if clear { Vec3::X } else { Vec3::ONE };
            let depth = if clear { 6.0 } else { 5.0 };
            assert!(
                (traced.color[i] - want).abs().max_element() < 1e-3,
                "traced ({x}, {y}): {} for {want}",
                traced.color[i]
            );
            assert!(
                (traced.depth[i] - depth).abs() < 1e-3,
                "traced ({x}, {y}): depth {}",
                traced.depth[i]
            );
            assert!(
                (rastered.color[i] - want).abs().max_element() < 1e-3,
                "rasterized ({x}, {y}): {} for {want}",
                rastered.color[i]
            );
            if clear {
                holes += 1;
            } else {
                solid += 1;
            }
        }
    }
    assert!(holes > 2000 && solid > 2000, "{holes} holes, {solid} solid");
}
