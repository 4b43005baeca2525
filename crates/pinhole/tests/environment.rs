//! The environment (`scene::environment`) against closed forms, in both
//! renderers: a camera looking along a known direction sees the map's
//! known texel; a mirror sphere reflects the map where the reflection law
//! says; the rasterizer's background equals the ray tracer's bit for bit;
//! a white Lambertian sphere under a constant environment has the
//! environment's radiance; the background leaves depth and ids alone; bad
//! maps give one clear error. The maps are made here and written to a
//! scratch directory as `.exr`, `.hdr` and `.png` files.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{Mat4, Vec3};
use pinhole::camera::{Camera, ProjectionKind};
use pinhole::render::{prepare_scene, render, RenderOptions, Renderer};
use pinhole::scene::environment::{uv_to_direction, Environment, EquirectMap, Sky};
use pinhole::scene::load::environment::load_environment;
use pinhole::scene::{Material, Scene, Sphere};
use pinhole::{Error, ErrorGroup};

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pinhole-env-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Writes `texels` (`w × h`, linear) as a float OpenEXR file.
fn write_exr(path: &Path, w: usize, h: usize, texels: &[Vec3]) {
    exr::prelude::write_rgb_file(path, w, h, |x, y| {
        let t = texels[y * w + x];
        (t.x, t.y, t.z)
    })
    .unwrap();
}

/// A map whose every texel is different: red the column, green the row.
fn labelled(w: usize, h: usize) -> Vec<Vec3> {
    (0..w * h)
        .map(|i| Vec3::new((i % w) as f32 + 1.0, (i / w) as f32 + 1.0, 0.5))
        .collect()
}

/// A smooth map: each texel the colour `0.5 + 0.5 d` of its centre's
/// direction (plus a little hue), so lookups a little apart differ little.
fn smooth(w: usize, h: usize) -> Vec<Vec3> {
    (0..w * h)
        .map(|i| {
            let d = uv_to_direction(
                ((i % w) as f32 + 0.5) / w as f32,
                ((i / w) as f32 + 0.5) / h as f32,
            );
            Vec3::splat(0.5) + d * 0.5
        })
        .collect()
}

/// A camera at the origin looking along `dir` (up +y, or +z when `dir`
/// is vertical), a narrow perspective.
fn looking(eye: Vec3, dir: Vec3) -> Camera {
    let up = if dir.cross(Vec3::Y).length() < 1e-3 {
        Vec3::Z
    } else {
        Vec3::Y
    };
    Camera::from_parts(
        eye,
        eye + dir,
        up,
        ProjectionKind::Perspective,
        20f32.to_radians(),
        1.0,
        0.1,
        100.0,
    )
    .unwrap()
}

fn options(renderer: Renderer) -> RenderOptions {
    RenderOptions {
        renderer,
        ..RenderOptions::default()
    }
}

/// A scene with nothing in view: one small sphere far behind the origin.
fn nearly_empty() -> Scene {
    let mut s = Scene {
        ambient: Vec3::ZERO,
        ..Scene::default()
    };
    s.add_sphere(
        Scene::ROOT,
        Sphere {
            name: "far".into(),
            center: Vec3::new(0.0, -50.0, 0.0),
            radius: 0.1,
            material: Material::default(),
        },
    );
    s
}

fn with_environment(mut s: Scene, spec: &str, light: f32) -> Scene {
    let o = RenderOptions {
        environment: Some(spec.into()),
        environment_light: light,
        ..RenderOptions::default()
    };
    prepare_scene(&mut s, &o).unwrap();
    s
}

/// The centre pixel of an odd-sized image looks along the view axis: it
/// shows the texel whose centre lies in that direction, in both renderers.
#[test]
fn a_camera_looking_along_a_direction_sees_its_texel() {
    // 10 × 5: u = 1/4 and 3/4 (+x and −x), v = 1/2 and 3/10 fall on
    // texel centres (columns 2 and 7, rows 2 and 1).
    let (w, h) = (10, 5);
    let texels = labelled(w, h);
    let path = scratch("texel").join("labels.exr");
    write_exr(&path, w, h, &texels);
    let scene = with_environment(nearly_empty(), path.to_str().unwrap(), 0.0);
    let cases = [
        (uv_to_direction(0.25, 0.5), 2, 2),
        (uv_to_direction(0.75, 0.5), 7, 2),
        (uv_to_direction(0.25, 0.3), 2, 1),
        (uv_to_direction(0.65, 0.7), 6, 3),
    ];
    assert!(uv_to_direction(0.25, 0.5).abs_diff_eq(Vec3::X, 1e-6));
    for renderer in [Renderer::Raster, Renderer::Trace] {
        for (dir, col, row) in cases {
            let cam = looking(Vec3::ZERO, dir);
            let f = render(&scene, &cam, 9, 9, &options(renderer), None).unwrap();
            let got = f.fb.color[4 * 9 + 4];
            let want = texels[row * w + col];
            assert!(
                (got - want).abs().max_element() < 1e-3,
                "{renderer:?} along {dir}: {got}, texel ({col}, {row}) is {want}"
            );
            assert_eq!(f.fb.depth[4 * 9 + 4], f32::INFINITY);
        }
    }
}

/// A perfect mirror sphere: each pixel shows the environment in the
/// direction the reflection law gives at the ray's hit, exactly in the ray
/// tracer (an analytic sphere) and within the probe's resolution and the
/// tessellation in the rasterizer.
#[test]
fn a_mirror_sphere_reflects_the_map_by_the_reflection_law() {
    let (w, h) = (256, 128);
    let map = EquirectMap::new(w as u32, h as u32, smooth(w, h)).unwrap();
    let env = Arc::new(Environment::new("smooth", Sky::Map(map), 0.0));
    let mut scene = nearly_empty();
    scene.environment = Some(env.clone());
    let mirror = Material {
        diffuse: Vec3::ZERO,
        ambient: Vec3::ZERO,
        specular: Vec3::ZERO,
        reflectivity: Vec3::ONE,
        ..Material::default()
    };
    scene.add_sphere(
        Scene::ROOT,
        Sphere {
            name: "mirror".into(),
            center: Vec3::ZERO,
            radius: 1.0,
            material: mirror.named("mirror"),
        },
    );
    let eye = Vec3::new(0.3, 0.5, 6.0);
    let cam = looking(eye, -eye);
    let size = 65;
    let rays = pinhole::trace::camera::CameraRays::new(&cam, size, size);
    // The bound: the ray tracer's error is the lookup's (none); the
    // rasterizer's probe has 96² texels per face looked up at the nearest
    // (half a texel is 0.5° of direction) and the sphere is tessellated.
    for (renderer, bound, want_hits) in
        [(Renderer::Trace, 1e-4, 500), (Renderer::Raster, 0.03, 500)]
    {
        let f = render(&scene, &cam, size, size, &options(renderer), None).unwrap();
        let mut hits = 0;
        let mut worst = 0f32;
        for y in 0..size {
            for x in 0..size {
                let ray = rays.ray(x as f32 + 0.5, y as f32 + 0.5, (0.5, 0.5));
                let (o, d) = (ray.origin, ray.direction.normalize());
                // The ray against the unit sphere at the origin.
                let b = o.dot(d);
                let disc = b * b - (o.length_squared() - 1.0);
                let got = f.fb.color[(y * size + x) as usize];
                if disc <= 0.0 {
                    continue;
                }
                let p = o + d * (-b - disc.sqrt());
                let n = p.normalize();
                // Away from the silhouette, where the tessellation differs.
                if n.dot(-d) < 0.3 {
                    continue;
                }
                hits += 1;
                let r = d - 2.0 * d.dot(n) * n;
                let want = env.radiance(r);
                worst = worst.max((got - want).abs().max_element());
            }
        }
        assert!(
            hits >= want_hits,
            "{renderer:?}: {hits} pixels on the sphere"
        );
        assert!(worst < bound, "{renderer:?}: worst {worst} (bound {bound})");
    }
}

/// Twins: where nothing is hit, the rasterizer's background (the pixel
/// centre's direction through the inverse view-projection) and the ray
/// tracer's primary ray that misses see the same colour to the bit; the
/// background keeps depth +inf and ids −1 in both.
#[test]
fn the_rasterizers_background_is_the_ray_tracers() {
    let (w, h) = (128, 64);
    let map = EquirectMap::new(w as u32, h as u32, labelled(w, h)).unwrap();
    let mut scene = nearly_empty();
    scene.environment = Some(Arc::new(Environment::new("labels", Sky::Map(map), 1.0)));
    scene.add(
        "box",
        pinhole::geometry::procedural::cube(1.0).unwrap(),
        Mat4::IDENTITY,
        Material::default(),
    );
    for cam in [
        looking(Vec3::new(2.0, 1.5, 3.0), Vec3::new(-2.0, -1.5, -3.0)),
        Camera::from_parts(
            Vec3::new(0.0, 0.5, 4.0),
            Vec3::ZERO,
            Vec3::Y,
            ProjectionKind::Perspective,
            100f32.to_radians(),
            1.6,
            0.1,
            50.0,
        )
        .unwrap(),
    ] {
        let frames: Vec<_> = [Renderer::Raster, Renderer::Trace]
            .into_iter()
            .map(|r| {
                let o = RenderOptions {
                    aux: true,
                    ..options(r)
                };
                render(&scene, &cam, 80, 50, &o, None).unwrap()
            })
            .collect();
        let (a, b) = (&frames[0], &frames[1]);
        let mut background = 0;
        for i in 0..a.fb.color.len() {
            let (da, db) = (a.fb.depth[i], b.fb.depth[i]);
            if da == f32::INFINITY && db == f32::INFINITY {
                background += 1;
                assert_eq!(a.fb.color[i], b.fb.color[i], "pixel {i}");
                for f in &frames {
                    let aux = f.aux.as_ref().unwrap();
                    assert_eq!((aux.instance_id[i], aux.triangle_id[i]), (-1, -1));
                    assert_eq!(aux.normal[i], Vec3::ZERO);
                }
            }
        }
        assert!(background > 300, "{background} background pixels");
    }
}

/// A white Lambertian sphere (no lights, no ambient) under a constant
/// environment `L` reflects `k_d E / π = L` at every pixel, whether the
/// constant is spelled out or a map; a gradient gives `A + (2/3) B n.y`,
/// which is `A` where the normal faces the camera (n.y = 0).
#[test]
fn a_white_lambertian_sphere_under_a_constant_sky_has_its_radiance() {
    let l = Vec3::new(0.3, 0.5, 0.8);
    let dir = scratch("lambert");
    let map = dir.join("constant.exr");
    write_exr(&map, 32, 16, &vec![l; 32 * 16]);
    let white = Material {
        specular: Vec3::ZERO,
        ambient: Vec3::ZERO,
        ..Material::plastic(Vec3::ONE)
    };
    let sphere = || {
        let mut s = nearly_empty();
        s.add_sphere(
            Scene::ROOT,
            Sphere {
                name: "white".into(),
                center: Vec3::ZERO,
                radius: 1.0,
                material: white.clone(),
            },
        );
        s
    };
    let cam = looking(Vec3::new(0.0, 0.0, 5.0), Vec3::NEG_Z);
    let spelled = format!("{},{},{}", l.x, l.y, l.z);
    for (spec, bound) in [(spelled.as_str(), 1e-5), (map.to_str().unwrap(), 1e-5)] {
        let scene = with_environment(sphere(), spec, 1.0);
        for renderer in [Renderer::Raster, Renderer::Trace] {
            let f = render(&scene, &cam, 33, 33, &options(renderer), None).unwrap();
            let mut n = 0;
            for (c, d) in f.fb.color.iter().zip(&f.fb.depth) {
                if d.is_finite() {
                    n += 1;
                    assert!(
                        (*c - l).abs().max_element() < bound,
                        "{spec} {renderer:?}: {c}"
                    );
                }
            }
            assert!(n > 100, "{n} pixels on the sphere");
        }
        // Strength 0: the sphere is black, the sky still seen.
        let dark = with_environment(sphere(), spec, 0.0);
        let f = render(&dark, &cam, 33, 33, &options(Renderer::Trace), None).unwrap();
        assert_eq!(f.fb.color[16 * 33 + 16], Vec3::ZERO);
        assert!((f.fb.color[0] - l).abs().max_element() < bound);
    }
    let g = with_environment(sphere(), "gradient:#ffffff,#000000", 1.0);
    for renderer in [Renderer::Raster, Renderer::Trace] {
        let f = render(&g, &cam, 33, 33, &options(renderer), None).unwrap();
        let centre = f.fb.color[16 * 33 + 16];
        assert!(
            (centre - Vec3::splat(0.5)).abs().max_element() < 1e-3,
            "{renderer:?}: {centre}"
        );
    }
}

/// Bad maps give one error each, of the group the CLI's exit status and
/// Python's exception class come from, naming the file.
#[test]
fn bad_maps_give_one_clear_error() {
    let dir = scratch("bad");
    let missing = dir.join("missing.hdr");
    let e = load_environment(missing.to_str().unwrap(), 1.0).unwrap_err();
    assert_eq!(e.group(), ErrorGroup::MissingInput, "{e}");
    assert!(e.to_string().contains("missing.hdr"), "{e}");

    let square = dir.join("square.png");
    image::RgbImage::new(30, 20).save(&square).unwrap();
    let e = load_environment(square.to_str().unwrap(), 1.0).unwrap_err();
    assert_eq!(e.group(), ErrorGroup::BadData, "{e}");
    assert!(
        e.to_string()
            .contains("twice as wide as it is high, got 30x20"),
        "{e}"
    );

    let square = dir.join("square.exr");
    write_exr(&square, 8, 8, &[Vec3::ONE; 64]);
    let e = load_environment(square.to_str().unwrap(), 1.0).unwrap_err();
    assert_eq!(e.group(), ErrorGroup::BadData, "{e}");
    assert!(e.to_string().contains("got 8x8"), "{e}");

    // A Radiance header claiming 40000 × 20000 texels and no data: refused
    // from its header, before any allocation.
    let huge = dir.join("huge.hdr");
    std::fs::write(
        &huge,
        b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 20000 +X 40000\n",
    )
    .unwrap();
    let e = load_environment(huge.to_str().unwrap(), 1.0).unwrap_err();
    assert!(matches!(e, Error::Limits(_)), "{e}");
    assert!(e.to_string().contains("huge.hdr"), "{e}");

    let text = dir.join("notes.txt");
    std::fs::write(&text, "sky").unwrap();
    let e = load_environment(text.to_str().unwrap(), 1.0).unwrap_err();
    assert_eq!(e.group(), ErrorGroup::BadData, "{e}");

    let e = load_environment("#12", 1.0).unwrap_err();
    assert_eq!(e.group(), ErrorGroup::Settings, "{e}");
}

/// The three file kinds read the same map: a float EXR, a Radiance HDR
/// (8-bit mantissas with a shared exponent: within 1 %) and an 8-bit PNG
/// (sRGB: within half a code).
#[test]
fn hdr_exr_and_png_maps_read_alike() {
    let (w, h) = (64, 32);
    let texels = smooth(w, h);
    let dir = scratch("kinds");
    let exr = dir.join("m.exr");
    write_exr(&exr, w, h, &texels);
    let hdr = dir.join("m.hdr");
    let pixels: Vec<image::Rgb<f32>> = texels.iter().map(|t| image::Rgb(t.to_array())).collect();
    image::codecs::hdr::HdrEncoder::new(std::fs::File::create(&hdr).unwrap())
        .encode(&pixels, w, h)
        .unwrap();
    let png = dir.join("m.png");
    let bytes: Vec<u8> = texels
        .iter()
        .flat_map(|t| {
            t.to_array()
                .map(|c| (pinhole::color::linear_to_srgb(c) * 255.0).round() as u8)
        })
        .collect();
    image::RgbImage::from_raw(w as u32, h as u32, bytes)
        .unwrap()
        .save(&png)
        .unwrap();
    let read = |p: &Path| match load_environment(p.to_str().unwrap(), 1.0).unwrap().sky {
        Sky::Map(m) => m,
        other => panic!("{other:?}"),
    };
    assert_eq!(read(&exr).texels, texels);
    for (p, rel) in [(&hdr, 0.01), (&png, 0.01)] {
        let m = read(p);
        assert_eq!((m.width, m.height), (w as u32, h as u32));
        for (a, b) in m.texels.iter().zip(&texels) {
            assert!(
                (*a - *b).abs().max_element() <= rel * b.max_element() + 2e-3,
                "{p:?}: {a} {b}"
            );
        }
    }
}
