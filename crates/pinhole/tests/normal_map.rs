//! Normal mapping end to end: tangents through the draw list, a flat map
//! against no map, a tilted map against the analytic Lambert term, the two
//! renderers against each other, and tangents of the sample glTF models.

mod common;

use std::path::PathBuf;
use std::sync::Arc;

use glam::{Mat3, Mat4, Quat, Vec2, Vec3, Vec4};
use pinhole::camera::{Camera, ProjectionKind};
use pinhole::frame::FrameBuffer;
use pinhole::geometry::procedural::plane;
use pinhole::geometry::Mesh;
use pinhole::raster::{CullMode, RasterSettings, RasterView, Rasterizer};
use pinhole::scene::{DrawList, Filter, Light, Material, Scene, Texture, TextureMap};
use pinhole::shade::ShadingMode;
use pinhole::trace::{TraceScene, TraceSettings, Tracer};

fn raster(scene: &Scene, cam: &Camera, w: u32, h: u32) -> FrameBuffer {
    let draw = DrawList::from_scene(scene);
    let mut fb = FrameBuffer::new(w, h).unwrap();
    let settings = RasterSettings {
        shading: ShadingMode::Phong,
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

fn trace(scene: &Scene, cam: &Camera, w: u32, h: u32) -> FrameBuffer {
    let draw = DrawList::from_scene(scene);
    let settings = TraceSettings {
        shading: ShadingMode::Phong,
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

/// A constant normal map of one RGB byte triple, `n × n` texels.
fn constant_map(rgb: [u8; 3], n: u32, filter: Filter) -> TextureMap {
    let bytes: Vec<u8> = (0..n * n)
        .flat_map(|_| [rgb[0], rgb[1], rgb[2], 255])
        .collect();
    let t = Texture::from_rgba8("normal", n, n, &bytes, false).unwrap();
    let mut m = TextureMap::new(Arc::new(t));
    m.sampler.min_filter = filter;
    m.sampler.mag_filter = filter;
    m
}

/// A matte white material (no specular: the image is the Lambert term).
fn matte() -> Material {
    Material {
        specular: Vec3::ZERO,
        ambient: Vec3::ZERO,
        ..Material::plastic(Vec3::ONE)
    }
}

/// The 2 × 2 square `plane` makes (facing +y, u = x, v = −z), with
/// generated tangents (T = +x, w = +1), seen straight down by an
/// orthographic camera filling a 64 × 64 image, under one directional
/// light arriving along `light_dir`.
fn lit_square(material: Material, light_dir: Vec3) -> (Scene, Camera) {
    let mut mesh = plane(2.0, 2.0, 1).unwrap();
    mesh.compute_tangents();
    let mut s = Scene::default();
    s.add("square", mesh, Mat4::IDENTITY, material);
    s.lights.push(Light::directional(light_dir, Vec3::ONE));
    s.ambient = Vec3::ZERO;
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

#[test]
fn plane_tangents_follow_u_with_positive_sign() {
    let mut mesh = plane(2.0, 2.0, 3).unwrap();
    mesh.compute_tangents();
    mesh.validate("plane").unwrap();
    for t in &mesh.tangents {
        assert!(
            (*t - Vec4::new(1.0, 0.0, 0.0, 1.0)).abs().max_element() < 1e-5,
            "{t}"
        );
    }
}

#[test]
fn draw_list_carries_tangents_by_the_linear_part_and_mirrors_the_sign() {
    // A triangle with uv axes along +x (u) and +y (v), facing +z.
    let mut mesh = Mesh {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
        uvs: vec![Vec2::ZERO, Vec2::X, Vec2::Y],
        triangles: vec![[0, 1, 2]],
        ..Mesh::default()
    };
    mesh.validate("tri").unwrap();
    mesh.compute_tangents();
    mesh.validate("tri").unwrap();
    assert_eq!(mesh.tangents[0], Vec4::new(1.0, 0.0, 0.0, 1.0));
    let rot = Quat::from_axis_angle(Vec3::new(1.0, 2.0, 3.0).normalize(), 0.8);
    for scale in [Vec3::new(2.0, 0.5, 3.0), Vec3::new(-2.0, 0.5, 3.0)] {
        let m = Mat4::from_rotation_translation(rot, Vec3::ONE) * Mat4::from_scale(scale);
        let mut s = Scene::default();
        s.add("tri", mesh.clone(), m, Material::default());
        let d = DrawList::from_scene(&s);
        let lin = Mat3::from_mat4(m);
        for (i, t) in d.tangents.iter().enumerate() {
            // T is the image of ∂p/∂u, B must stay the image of ∂p/∂v.
            let want_t = (lin * Vec3::X).normalize();
            let want_b = (lin * Vec3::Y).normalize();
            assert!((t.truncate() - want_t).length() < 1e-5, "{scale}: {t}");
            let b = d.normals[i].cross(t.truncate()) * t.w;
            assert!(
                b.dot(want_b) > 0.0,
                "{scale}: bitangent {b} against {want_b} (w {})",
                t.w
            );
        }
        assert_eq!(d.tangents[0].w, scale.x.signum());
    }
    // Without tangents anywhere, none are carried.
    let mut s = Scene::default();
    s.add(
        "plain",
        plane(1.0, 1.0, 1).unwrap(),
        Mat4::IDENTITY,
        Material::default(),
    );
    assert!(DrawList::from_scene(&s).tangents.is_empty());
}

#[test]
fn a_flat_normal_map_leaves_the_image_unchanged() {
    let light = Vec3::new(0.3, -1.0, -0.45);
    let (plain, cam) = lit_square(matte(), light);
    let with = |filter| {
        lit_square(
            Material {
                normal_map: Some(constant_map([128, 128, 255], 4, filter)),
                normal_scale: 2.0,
                ..matte()
            },
            light,
        )
        .0
    };
    let (rp, tp) = (raster(&plain, &cam, 64, 64), trace(&plain, &cam, 64, 64));
    for filter in [Filter::Nearest, Filter::Bilinear, Filter::Trilinear] {
        let mapped = with(filter);
        let (rm, tm) = (raster(&mapped, &cam, 64, 64), trace(&mapped, &cam, 64, 64));
        // Bit for bit, not only byte for byte.
        assert!(rp.color == rm.color, "raster, {filter:?}");
        assert!(tp.color == tm.color, "trace, {filter:?}");
    }
}

#[test]
fn a_tilted_map_changes_the_lambert_term_by_the_analytic_cosine() {
    // Light from −z, 50° off the normal: N·L = cos 50°. The map tilts the
    // normal in the u (red, +x) or v (green, towards −z: v = −z on this
    // square) direction; the diffuse term must be the cosine between the
    // tilted normal and L. A flipped green channel would tilt towards +z.
    let th = 50f32.to_radians();
    let to_light = Vec3::new(0.0, th.cos(), -th.sin());
    for (rgb, scale) in [
        ([128u8, 128, 255], 1.0f32),
        ([200, 128, 230], 1.0),
        ([128, 200, 230], 1.0),
        ([128, 60, 230], 1.0),
        ([128, 200, 230], 0.5),
    ] {
        let mat = Material {
            normal_map: Some(constant_map(rgb, 8, Filter::Nearest)),
            normal_scale: scale,
            ..matte()
        };
        let (s, cam) = lit_square(mat, -to_light);
        let d = |c: u8| (c as f32 - 128.0) / 127.0;
        let m = Vec3::new(d(rgb[0]) * scale, d(rgb[1]) * scale, d(rgb[2]));
        // Tangent frame of the square: T = +x, B = −z, N = +y.
        let n = (Vec3::X * m.x - Vec3::Z * m.y + Vec3::Y * m.z).normalize();
        let want = n.dot(to_light).max(0.0);
        for (name, fb) in [
            ("raster", raster(&s, &cam, 64, 64)),
            ("trace", trace(&s, &cam, 64, 64)),
        ] {
            for c in &fb.color {
                assert!(
                    (c.x - want).abs() < 1e-5,
                    "{name} {rgb:?}×{scale}: {} vs {want}",
                    c.x
                );
            }
        }
    }
}

/// A 64 × 64 normal map of a dome (a hemisphere bump of radius 0.4 texture
/// widths in the middle, flat around it), encoded in bytes.
fn dome_map() -> TextureMap {
    let n = 64u32;
    let mut bytes = Vec::new();
    for j in 0..n {
        for i in 0..n {
            // Image row j is v = 1 − (j + ½)/n: up the image is +v.
            let x = (i as f32 + 0.5) / n as f32 - 0.5;
            let y = 0.5 - (j as f32 + 0.5) / n as f32;
            let r2 = (x * x + y * y) / (0.4 * 0.4);
            let m = if r2 < 1.0 {
                Vec3::new(x / 0.4, y / 0.4, (1.0 - r2).sqrt())
            } else {
                Vec3::Z
            };
            let e = |c: f32| (128.0 + 127.0 * c).round().clamp(0.0, 255.0) as u8;
            bytes.extend([e(m.x), e(m.y), e(m.z), 255]);
        }
    }
    let t = Texture::from_rgba8("dome", n, n, &bytes, false).unwrap();
    TextureMap::new(Arc::new(t))
}

#[test]
fn raster_and_trace_agree_on_a_normal_mapped_square() {
    // A perspective view of the square, tilted, with a point light and a
    // highlight: both renderers interpolate the same tangents and sample
    // the same map with their own uv derivatives.
    let mat = Material {
        normal_map: Some(dome_map()),
        specular: Vec3::splat(0.5),
        shininess: 20.0,
        ..Material::plastic(Vec3::new(0.8, 0.6, 0.4))
    };
    let mut mesh = plane(2.0, 2.0, 4).unwrap();
    mesh.compute_tangents();
    let mut s = Scene::default();
    s.add(
        "square",
        mesh,
        Mat4::from_rotation_x(0.9) * Mat4::from_rotation_y(0.4),
        mat,
    );
    s.lights
        .push(Light::point(Vec3::new(-1.5, 2.0, 2.0), Vec3::ONE));
    let cam = Camera::from_parts(
        Vec3::new(0.0, 0.5, 3.0),
        Vec3::ZERO,
        Vec3::Y,
        ProjectionKind::Perspective,
        45f32.to_radians(),
        1.0,
        0.1,
        20.0,
    )
    .unwrap();
    let (r, t) = (raster(&s, &cam, 96, 96), trace(&s, &cam, 96, 96));
    let plain = {
        let mut p = s.clone();
        pinhole::scene::normal_map::strip_normal_maps(&mut p);
        raster(&p, &cam, 96, 96)
    };
    let byte = |c: Vec3| (c.clamp(Vec3::ZERO, Vec3::ONE) * 255.0).round();
    let (mut close, mut covered, mut changed) = (0, 0, 0);
    for i in 0..r.color.len() {
        if r.depth[i].is_finite() {
            covered += 1;
            if (byte(r.color[i]) - byte(t.color[i])).abs().max_element() <= 2.0 {
                close += 1;
            }
            if (byte(r.color[i]) - byte(plain.color[i]))
                .abs()
                .max_element()
                > 8.0
            {
                changed += 1;
            }
        }
    }
    println!("{covered} covered, {changed} changed by the map, {close} within 2/255");
    assert!(covered > 2000, "{covered}");
    // The map matters (the dome's slopes differ from the flat square) ...
    assert!(changed * 10 > covered, "{changed} of {covered} changed");
    // ... and the renderers agree: all but the pixels along the square's
    // edges, where one renderer's sample misses (ARCHITECTURE.md: 99.5 %).
    assert!(
        close * 1000 >= covered * 995,
        "{close} of {covered} within 2/255"
    );
}

fn assets() -> PathBuf {
    common::assets_dir().join("gltf")
}

#[test]
fn gltf_normal_textures_and_tangents() {
    let ntt = assets().join("NormalTangentTest/glTF-Binary/NormalTangentTest.glb");
    let lantern = assets().join("Lantern/glTF/Lantern.gltf");
    if common::absent(&ntt) || common::absent(&lantern) {
        return;
    }
    // No TANGENT in the file, a normal texture: tangents generated.
    let g = pinhole::scene::load::gltf::load(&ntt).unwrap();
    let o = &g.scene.objects[0];
    assert!(o.materials[0].normal_map.is_some());
    assert_eq!(o.mesh.tangents.len(), o.mesh.positions.len());
    assert!(
        !g.warnings.iter().any(|w| w.contains("normal")),
        "{:?}",
        g.warnings
    );
    // TANGENT in the file: kept (orthonormalised), and the generator, its
    // twin, agrees with the file's MikkTSpace tangents on most vertices.
    let l = pinhole::scene::load::gltf::load(&lantern).unwrap();
    let (mut agree, mut total) = (0, 0);
    for o in &l.scene.objects {
        let mesh = &o.mesh;
        assert_eq!(mesh.tangents.len(), mesh.positions.len());
        let mut regen = (**mesh).clone();
        regen.compute_tangents();
        for (a, b) in mesh.tangents.iter().zip(&regen.tangents) {
            assert!((a.truncate().length() - 1.0).abs() < 1e-4);
            total += 1;
            if a.w == b.w && a.truncate().dot(b.truncate()) > 0.9 {
                agree += 1;
            }
        }
    }
    println!("Lantern: {agree} of {total} generated tangents within 26° and of the file's sign");
    assert!(
        total > 1000 && agree * 10 >= total * 9,
        "{agree} of {total}"
    );
}

/// Runs of indices where `on` holds, as half-open ranges.
fn runs(on: impl Iterator<Item = bool>) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, b) in on.chain([false]).enumerate() {
        match (b, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                out.push(s..i);
                start = None;
            }
            _ => {}
        }
    }
    out
}

#[test]
fn normal_tangent_test_bumps_are_lit_from_the_side_of_their_geometric_twins() {
    let path = assets().join("NormalTangentTest/glTF-Binary/NormalTangentTest.glb");
    if common::absent(&path) {
        return;
    }
    let mut scene = pinhole::scene::load::gltf::load(&path).unwrap().scene;
    let cam = Camera::from_parts(
        Vec3::new(0.0, 0.0, 3.3),
        Vec3::ZERO,
        Vec3::Y,
        ProjectionKind::Perspective,
        40f32.to_radians(),
        1.0,
        0.5,
        10.0,
    )
    .unwrap();
    pinhole::render::light_if_unlit(&mut scene, &cam);
    let n = 480usize;
    for (name, fb) in [
        ("raster", raster(&scene, &cam, n as u32, n as u32)),
        ("trace", trace(&scene, &cam, n as u32, n as u32)),
    ] {
        // The cells, found in the image: runs of rows and columns showing
        // the model (the background is exact).
        let bg = fb.color[0];
        let hit = |x: usize, y: usize| fb.color[y * n + x] != bg;
        let rows = runs((0..n).map(|y| (0..n).any(|x| hit(x, y))));
        // Five rows of pairs (then the "Front" label, under the middle).
        assert!(rows.len() >= 5, "{name}: rows {rows:?}");
        let cols = runs((0..n).map(|x| rows[0].clone().any(|y| hit(x, y))));
        assert_eq!(cols.len(), 6, "{name}: columns {cols:?}");
        let luma = |x: usize, y: usize| fb.color[y * n + x].dot(Vec3::new(0.2126, 0.7152, 0.0722));
        // Where the light comes from in a cell: the brightness-weighted
        // offset from the cell's centre.
        let lit_side = |xs: &std::ops::Range<usize>, ys: &std::ops::Range<usize>| {
            let mean = ys
                .clone()
                .flat_map(|y| xs.clone().map(move |x| (x, y)))
                .map(|(x, y)| luma(x, y))
                .sum::<f32>()
                / (xs.len() * ys.len()) as f32;
            let c = Vec2::new(
                (xs.start + xs.end) as f32 / 2.0,
                (ys.start + ys.end) as f32 / 2.0,
            );
            let mut g = Vec2::ZERO;
            for y in ys.clone() {
                for x in xs.clone() {
                    g += (luma(x, y) - mean) * (Vec2::new(x as f32 + 0.5, y as f32 + 0.5) - c);
                }
            }
            g.normalize()
        };
        for ys in &rows[..5] {
            for pair in cols.chunks(2) {
                let (geometry, mapped) = (lit_side(&pair[0], ys), lit_side(&pair[1], ys));
                assert!(
                    geometry.dot(mapped) > 0.8,
                    "{name}: rows {ys:?}, cells {pair:?}: geometry lit towards {geometry}, normal map towards {mapped}"
                );
            }
        }
    }
}
