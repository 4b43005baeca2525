//! The visible-surface twins against each other (z-buffer ↔ BSP ↔ Newell
//! ↔ painter's ↔ the notes' reference methods), and interpolated
//! transparency against its formula.

mod common;

use glam::{Mat4, Quat, Vec3};
use pinhole::camera::{Camera, ProjectionKind};
use pinhole::frame::FrameBuffer;
use pinhole::geometry::procedural::cube;
use pinhole::geometry::Mesh;
use pinhole::raster::visibility::reference::{image_precision, object_precision, ReferencePixel};
use pinhole::raster::{
    BspScene, CullMode, RasterSettings, RasterView, Rasterizer, RenderStats, Visibility,
};
use pinhole::scene::{AlphaMode, DrawList, Light, Material, Scene};
use pinhole::shade::ShadingMode;

/// A small deterministic generator (xorshift64*), so scenes are the same on
/// every run.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f32 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        ((self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 40) as f32) / (1u64 << 24) as f32
    }
    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.next()
    }
}

fn camera(eye: Vec3, target: Vec3, kind: ProjectionKind, aspect: f32) -> Camera {
    Camera::from_parts(
        eye,
        target,
        Vec3::Y,
        kind,
        45f32.to_radians(),
        aspect,
        0.5,
        60.0,
    )
    .unwrap()
}

fn render_draw(
    draw: &DrawList,
    cam: &Camera,
    size: (u32, u32),
    settings: RasterSettings,
) -> (FrameBuffer, RenderStats) {
    let mut fb = FrameBuffer::new(size.0, size.1).unwrap();
    let stats = Rasterizer::new()
        .render(
            draw,
            &RasterView::from_camera(cam),
            &settings,
            &mut fb,
            None,
        )
        .unwrap();
    (fb, stats)
}

fn settings(visibility: Visibility) -> RasterSettings {
    RasterSettings {
        visibility,
        ..RasterSettings::default()
    }
}

/// Random boxes, each inside its own cell of a 3×3×3 grid (so no two
/// interpenetrate), randomly rotated and coloured, over a floor that no
/// box reaches.
fn random_boxes(seed: u64) -> Scene {
    let mut r = Rng(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1);
    let mut s = Scene::default();
    for i in 0..3 {
        for j in 0..3 {
            for k in 0..3 {
                if r.next() < 0.35 {
                    continue;
                }
                let cell = Vec3::new(i as f32 - 1.0, j as f32 - 1.0, k as f32 - 1.0) * 1.6;
                let size = r.range(0.4, 0.8);
                let axis = Vec3::new(r.range(-1.0, 1.0), r.range(-1.0, 1.0), r.range(-1.0, 1.0))
                    .normalize_or(Vec3::Y);
                let m = Mat4::from_translation(
                    cell + Vec3::new(r.range(-0.2, 0.2), r.range(-0.2, 0.2), r.range(-0.2, 0.2)),
                ) * Mat4::from_quat(Quat::from_axis_angle(axis, r.range(0.0, 6.0)))
                    * Mat4::from_scale(Vec3::new(size, r.range(0.4, 0.8), r.range(0.4, 0.8)));
                let color = Vec3::new(r.range(0.1, 1.0), r.range(0.1, 1.0), r.range(0.1, 1.0));
                s.add("box", cube(1.0).unwrap(), m, Material::plastic(color));
            }
        }
    }
    let mut floor = cube(1.0).unwrap();
    floor.validate("floor").unwrap();
    s.add(
        "floor",
        floor,
        Mat4::from_translation(Vec3::new(0.0, -2.6, 0.0))
            * Mat4::from_scale(Vec3::new(8.0, 0.2, 8.0)),
        Material::plastic(Vec3::splat(0.6)),
    );
    s.lights
        .push(Light::point(Vec3::new(3.0, 6.0, 5.0), Vec3::ONE));
    s.lights.push(Light::directional(
        Vec3::new(-1.0, -0.5, -0.2),
        Vec3::splat(0.3),
    ));
    s
}

fn assert_same(a: &FrameBuffer, b: &FrameBuffer, what: &str) {
    let color = a.color.iter().zip(&b.color).filter(|(x, y)| x != y).count();
    let depth = a
        .depth
        .iter()
        .zip(&b.depth)
        .filter(|(x, y)| x.to_bits() != y.to_bits())
        .count();
    assert_eq!(
        (color, depth),
        (0, 0),
        "{what}: colour and depth pixels differ"
    );
}

fn drawn_pixels(fb: &FrameBuffer) -> usize {
    fb.depth.iter().filter(|d| d.is_finite()).count()
}

#[test]
fn bsp_and_newell_equal_the_zbuffer_on_random_opaque_scenes() {
    let eyes = [
        Vec3::new(6.0, 4.0, 9.0),
        Vec3::new(-7.0, 2.0, -6.0),
        Vec3::new(0.5, 9.0, 1.0),
        Vec3::new(2.0, -1.0, 8.0),
    ];
    for seed in 1..=4u64 {
        let scene = random_boxes(seed);
        let draw = DrawList::from_scene(&scene);
        // One tree per scene, drawn from every eye.
        let bsp = BspScene::build(&draw).unwrap();
        assert!(bsp.opaque.nodes() > 0);
        for (e, &eye) in eyes.iter().enumerate() {
            for kind in [ProjectionKind::Perspective, ProjectionKind::Orthographic] {
                let cam = camera(eye, Vec3::ZERO, kind, 4.0 / 3.0);
                let view = RasterView::from_camera(&cam);
                let (z, _) = render_draw(&draw, &cam, (160, 120), settings(Visibility::ZBuffer));
                assert!(drawn_pixels(&z) > 2000, "seed {seed}: the scene is in view");
                let mut fb = FrameBuffer::new(160, 120).unwrap();
                let stats = Rasterizer::new()
                    .render_bsp(
                        &draw,
                        &bsp,
                        &view,
                        &settings(Visibility::Bsp),
                        &mut fb,
                        None,
                    )
                    .unwrap();
                assert!(stats.visibility.back_faces > 0, "culling is folded in");
                assert_same(&z, &fb, &format!("bsp, seed {seed}, eye {e}, {kind:?}"));
                let (n, _) = render_draw(&draw, &cam, (160, 120), settings(Visibility::Newell));
                assert_same(&z, &n, &format!("newell, seed {seed}, eye {e}, {kind:?}"));
            }
        }
    }
}

#[test]
fn bsp_equals_the_zbuffer_in_every_shading_mode_and_cull_mode() {
    let scene = random_boxes(7);
    let draw = DrawList::from_scene(&scene);
    let cam = camera(
        Vec3::new(5.0, 5.0, 8.0),
        Vec3::ZERO,
        ProjectionKind::Perspective,
        1.5,
    );
    for shading in [
        ShadingMode::Phong,
        ShadingMode::Gouraud,
        ShadingMode::Flat,
        ShadingMode::Normals,
        ShadingMode::Depth,
    ] {
        for cull in [CullMode::Back, CullMode::None] {
            let s = |visibility| RasterSettings {
                shading,
                cull,
                visibility,
                ..RasterSettings::default()
            };
            let (z, _) = render_draw(&draw, &cam, (120, 80), s(Visibility::ZBuffer));
            let (b, _) = render_draw(&draw, &cam, (120, 80), s(Visibility::Bsp));
            assert_same(&z, &b, &format!("{shading:?}, cull {cull}"));
        }
    }
}

fn assets() -> std::path::PathBuf {
    common::assets_dir()
}

/// Renders a loaded model from three eyes around its bounding sphere with
/// the z-buffer, one BSP tree, and (when `newell`) the list priority
/// algorithm, and checks the images are the same.
fn real_mesh_agrees(path: &std::path::Path, newell: bool) {
    if common::absent(path) {
        return;
    }
    let model = pinhole::scene::load::load(path).unwrap();
    let (center, radius) = model.mesh.bounds().bounding_sphere();
    let mut scene = Scene::default();
    scene.add("model", model.mesh, Mat4::IDENTITY, Material::default());
    scene.objects[0].materials = model.materials;
    scene.lights.push(Light::point(
        center + Vec3::new(1.0, 3.0, 2.0) * radius,
        Vec3::ONE,
    ));
    let draw = DrawList::from_scene(&scene);
    let bsp = BspScene::build(&draw).unwrap();
    for dir in [
        Vec3::new(0.2, 0.3, 1.0),
        Vec3::new(1.0, 0.6, -0.4),
        Vec3::new(-0.8, -0.2, 0.5),
    ] {
        let eye = center + dir.normalize() * radius * 2.6;
        let cam = Camera::from_parts(
            eye,
            center,
            Vec3::Y,
            ProjectionKind::Perspective,
            45f32.to_radians(),
            1.0,
            radius * 0.5,
            radius * 5.0,
        )
        .unwrap();
        let (z, _) = render_draw(&draw, &cam, (128, 128), settings(Visibility::ZBuffer));
        assert!(drawn_pixels(&z) > 2000, "{}", drawn_pixels(&z));
        let mut fb = FrameBuffer::new(128, 128).unwrap();
        Rasterizer::new()
            .render_bsp(
                &draw,
                &bsp,
                &RasterView::from_camera(&cam),
                &settings(Visibility::Bsp),
                &mut fb,
                None,
            )
            .unwrap();
        assert_same(&z, &fb, &format!("bsp, {} from {eye}", path.display()));
        if newell {
            let (n, _) = render_draw(&draw, &cam, (128, 128), settings(Visibility::Newell));
            assert_same(&z, &n, &format!("newell, {} from {eye}", path.display()));
        }
    }
}

#[test]
fn bsp_and_newell_equal_the_zbuffer_on_a_real_model() {
    real_mesh_agrees(
        &assets().join("obj-edge-cases/tinyobjloader/cornell_box.obj"),
        true,
    );
}

#[test]
fn bsp_equals_the_zbuffer_on_the_stanford_bunny() {
    real_mesh_agrees(
        &assets().join("stanford/bunny-obj/stanford-bunny.obj"),
        false,
    );
}

/// The notes' figure: three sticks, each lying over the next and under the
/// one before, so no order of the whole polygons is right. Seen from +z.
fn cyclic_sticks() -> Scene {
    let mut mesh = Mesh::default();
    let corner = |i: usize| {
        let a = (90.0 + 120.0 * i as f32).to_radians();
        Vec3::new(a.cos(), a.sin(), 0.0) * 1.5
    };
    for i in 0..3 {
        // Stick i runs along the side from corner i−1 to corner i, low
        // (z = −0.5) where it crosses stick i−1 and high (+0.5) where it
        // crosses stick i+1, and reaches 40 % beyond both.
        let (a, b) = (corner((i + 2) % 3), corner(i));
        let (a, b) = (a.with_z(-0.5), b.with_z(0.5));
        let d = b - a;
        let (p, q) = (a - d * 0.4, b + d * 0.4);
        let side = Vec3::new(-d.y, d.x, 0.0).normalize() * 0.3;
        let base = mesh.positions.len() as u32;
        mesh.positions
            .extend([p - side, q - side, q + side, p + side]);
        mesh.triangles.push([base, base + 1, base + 2]);
        mesh.triangles.push([base, base + 2, base + 3]);
        mesh.material_ids.extend([i as u32, i as u32]);
    }
    mesh.validate("sticks").unwrap();
    let mut s = Scene::default();
    s.add("sticks", mesh, Mat4::IDENTITY, Material::default());
    s.objects[0].materials = [Vec3::X, Vec3::Y, Vec3::Z]
        .map(|c| Material::plastic(c * 0.8 + 0.1))
        .to_vec();
    s.lights.push(Light::directional(-Vec3::Z, Vec3::ONE));
    s
}

#[test]
fn on_the_cyclic_overlap_painter_is_wrong_and_newell_and_bsp_are_right() {
    let draw = DrawList::from_scene(&cyclic_sticks());
    let cam = camera(
        Vec3::new(0.0, 0.0, 6.0),
        Vec3::ZERO,
        ProjectionKind::Perspective,
        1.0,
    );
    let unlit = |visibility| RasterSettings {
        shading: ShadingMode::Unlit,
        cull: CullMode::None,
        visibility,
        ..RasterSettings::default()
    };
    let (z, _) = render_draw(&draw, &cam, (96, 96), unlit(Visibility::ZBuffer));
    let (p, _) = render_draw(&draw, &cam, (96, 96), unlit(Visibility::Painter));
    let wrong = z.color.iter().zip(&p.color).filter(|(a, b)| a != b).count();
    // A whole crossing (tens of pixels) is painted in the wrong order.
    assert!(
        wrong > 30,
        "painter's should fail on a cycle, {wrong} pixels differ"
    );
    let (n, ns) = render_draw(&draw, &cam, (96, 96), unlit(Visibility::Newell));
    assert!(
        ns.visibility.splits >= 1,
        "the cycle needs a split: {:?}",
        ns.visibility
    );
    assert!(ns.visibility.swaps >= 1, "{:?}", ns.visibility);
    assert_eq!(ns.visibility.unresolved, 0);
    assert_same(&z, &n, "newell on the cycle");
    let (b, bs) = render_draw(&draw, &cam, (96, 96), unlit(Visibility::Bsp));
    assert!(bs.visibility.splits >= 1);
    assert_same(&z, &b, "bsp on the cycle");
}

#[test]
fn interpenetrating_polygons_are_split_by_newell_and_bsp() {
    // Two quads crossing like an X seen from the side.
    let mut mesh = Mesh::default();
    for (i, tilt) in [0.6f32, -0.6].into_iter().enumerate() {
        let base = mesh.positions.len() as u32;
        mesh.positions.extend([
            Vec3::new(-1.0, -1.0, -tilt),
            Vec3::new(1.0, -1.0, tilt),
            Vec3::new(1.0, 1.0, tilt),
            Vec3::new(-1.0, 1.0, -tilt),
        ]);
        mesh.triangles.push([base, base + 1, base + 2]);
        mesh.triangles.push([base, base + 2, base + 3]);
        mesh.material_ids.extend([i as u32, i as u32]);
    }
    mesh.validate("x").unwrap();
    let mut s = Scene::default();
    s.add("x", mesh, Mat4::IDENTITY, Material::default());
    s.objects[0].materials = vec![Material::plastic(Vec3::X), Material::plastic(Vec3::Y)];
    let draw = DrawList::from_scene(&s);
    let cam = camera(
        Vec3::new(0.3, 0.2, 5.0),
        Vec3::ZERO,
        ProjectionKind::Perspective,
        1.0,
    );
    let unlit = |visibility| RasterSettings {
        shading: ShadingMode::Unlit,
        cull: CullMode::None,
        visibility,
        ..RasterSettings::default()
    };
    let (z, _) = render_draw(&draw, &cam, (64, 64), unlit(Visibility::ZBuffer));
    let (p, _) = render_draw(&draw, &cam, (64, 64), unlit(Visibility::Painter));
    assert!(z.color.iter().zip(&p.color).filter(|(a, b)| a != b).count() > 100);
    for v in [Visibility::Newell, Visibility::Bsp] {
        let (n, stats) = render_draw(&draw, &cam, (64, 64), unlit(v));
        assert!(stats.visibility.splits >= 1, "{v}");
        assert_same(&z, &n, &format!("{v} on interpenetration"));
    }
}

/// Gives every triangle its own unlit colour encoding its index, so a
/// rendered image says which triangle is visible at each pixel.
fn id_coded(mut draw: DrawList) -> DrawList {
    draw.materials = (0..draw.triangles.len())
        .map(|t| Material::plastic(Vec3::new((t + 1) as f32 / 4096.0, 0.5, 0.5)))
        .collect();
    draw.triangle_material = (0..draw.triangles.len() as u32).collect();
    for (t, tri) in draw.triangles.iter().enumerate() {
        for &v in tri {
            draw.vertex_material[v as usize] = t as u32;
        }
    }
    draw.background = Vec3::ZERO;
    draw
}

fn visible_ids(fb: &FrameBuffer) -> Vec<Option<u32>> {
    fb.color
        .iter()
        .map(|c| (c.x > 0.0).then(|| (c.x * 4096.0).round() as u32 - 1))
        .collect()
}

fn agree(reference: &[ReferencePixel], ids: &[Option<u32>], what: &str) {
    let mut ambiguous = 0;
    for (i, (r, z)) in reference.iter().zip(ids).enumerate() {
        if r.ambiguous {
            ambiguous += 1;
            continue;
        }
        assert_eq!(r.triangle, *z, "{what}: pixel {i}");
    }
    assert!(
        ambiguous * 50 < ids.len(),
        "{what}: {ambiguous} of {} pixels ambiguous",
        ids.len()
    );
}

#[test]
fn the_reference_methods_agree_with_the_zbuffer_on_small_scenes() {
    for seed in [3u64, 11] {
        let mut scene = random_boxes(seed);
        scene.objects.pop(); // the floor reaches past the near plane
        let draw = DrawList::from_scene(&scene);
        let mut draw = id_coded(draw);
        // Split the boxes' shared vertices so every triangle owns its three.
        let mut flat = draw.clone();
        flat.positions.clear();
        flat.normals.clear();
        flat.uvs.clear();
        flat.vertex_material.clear();
        for (t, tri) in draw.triangles.iter().enumerate() {
            let base = flat.positions.len() as u32;
            for &v in tri {
                flat.positions.push(draw.positions[v as usize]);
                flat.normals.push(draw.normals[v as usize]);
                flat.uvs.push(draw.uvs[v as usize]);
                flat.vertex_material.push(t as u32);
            }
            flat.triangles[t] = [base, base + 1, base + 2];
        }
        draw = flat;
        for cull in [CullMode::Back, CullMode::None] {
            let cam = camera(
                Vec3::new(4.0, 3.0, 7.0),
                Vec3::ZERO,
                ProjectionKind::Perspective,
                1.25,
            );
            let s = RasterSettings {
                shading: ShadingMode::Unlit,
                cull,
                ..RasterSettings::default()
            };
            let (z, _) = render_draw(&draw, &cam, (80, 64), s);
            let ids = visible_ids(&z);
            let covered = ids.iter().filter(|i| i.is_some()).count();
            assert!(covered > 400, "{covered} pixels covered");
            let view = RasterView::from_camera(&cam);
            let image = image_precision(&draw, &view, 80, 64, cull).unwrap();
            agree(
                &image,
                &ids,
                &format!("image precision, seed {seed}, cull {cull}"),
            );
            let object = object_precision(&draw, &view, 80, 64, cull).unwrap();
            agree(
                &object,
                &ids,
                &format!("object precision, seed {seed}, cull {cull}"),
            );
        }
    }
}

/// An unlit, axis-aligned quad at depth z facing +z.
fn quad(s: &mut Scene, half: f32, z: f32, material: Material) {
    let mut m = Mesh {
        positions: vec![
            Vec3::new(-half, -half, z),
            Vec3::new(half, -half, z),
            Vec3::new(half, half, z),
            Vec3::new(-half, half, z),
        ],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
        ..Mesh::default()
    };
    m.validate("quad").unwrap();
    s.add("quad", m, Mat4::IDENTITY, material);
}

fn unlit_material(color: Vec3, opacity: f32) -> Material {
    Material {
        opacity,
        ..Material::plastic(color)
    }
}

fn centre(fb: &FrameBuffer) -> Vec3 {
    fb.color[(fb.height / 2 * fb.width + fb.width / 2) as usize]
}

const TRANSPARENT_SIZE: (u32, u32) = (32, 32);

fn render_unlit(s: &Scene, visibility: Visibility) -> (FrameBuffer, RenderStats) {
    let draw = DrawList::from_scene(s);
    let cam = camera(
        Vec3::new(0.0, 0.0, 5.0),
        Vec3::ZERO,
        ProjectionKind::Perspective,
        1.0,
    );
    render_draw(
        &draw,
        &cam,
        TRANSPARENT_SIZE,
        RasterSettings {
            shading: ShadingMode::Unlit,
            visibility,
            ..RasterSettings::default()
        },
    )
}

#[test]
fn a_half_transparent_quad_composites_to_the_formula() {
    let (near, far) = (Vec3::new(0.9, 0.2, 0.1), Vec3::new(0.1, 0.3, 0.8));
    for v in [
        Visibility::ZBuffer,
        Visibility::Bsp,
        Visibility::Painter,
        Visibility::Newell,
    ] {
        let mut s = Scene {
            background: Vec3::new(0.0, 0.5, 0.0),
            ..Scene::default()
        };
        quad(&mut s, 1.0, 0.0, unlit_material(far, 1.0));
        quad(&mut s, 0.5, 1.0, unlit_material(near, 0.5));
        let (fb, stats) = render_unlit(&s, v);
        // I = (1 − k_t) I_near + k_t I_far with k_t = 0.5.
        let want = near * 0.5 + far * 0.5;
        assert!(
            (centre(&fb) - want).abs().max_element() < 1e-6,
            "{v}: {}",
            centre(&fb)
        );
        assert!(stats.composited > 0);
        // Depth is the opaque surface's: the far quad at distance 5.
        assert!((fb.depth[(16 * 32 + 16) as usize] - 5.0).abs() < 1e-4);
        // Over the background alone (a transparent quad with nothing behind).
        let mut s = Scene {
            background: Vec3::new(0.0, 0.5, 0.0),
            ..Scene::default()
        };
        quad(&mut s, 0.5, 1.0, unlit_material(near, 0.25));
        let (fb, _) = render_unlit(&s, v);
        let want = near * 0.25 + s.background * 0.75;
        assert!((centre(&fb) - want).abs().max_element() < 1e-6, "{v}");
        assert!(fb.depth[(16 * 32 + 16) as usize].is_infinite());
    }
}

#[test]
fn two_transparent_layers_composite_back_to_front_in_any_draw_order() {
    let (a, b, c) = (
        Vec3::new(0.9, 0.1, 0.1),
        Vec3::new(0.1, 0.9, 0.1),
        Vec3::new(0.1, 0.1, 0.9),
    );
    let (alpha_a, alpha_b) = (0.6, 0.3);
    // Back to front: C (opaque) then B then A.
    let want = a * alpha_a + (b * alpha_b + c * (1.0 - alpha_b)) * (1.0 - alpha_a);
    for v in [Visibility::ZBuffer, Visibility::Bsp] {
        for near_first in [false, true] {
            let mut s = Scene::default();
            quad(&mut s, 1.0, -1.0, unlit_material(c, 1.0));
            let layers = [(1.0, a, alpha_a), (0.0, b, alpha_b)];
            let order: Vec<_> = if near_first {
                layers.to_vec()
            } else {
                layers.iter().rev().copied().collect()
            };
            for (z, color, alpha) in order {
                quad(&mut s, 0.6, z, unlit_material(color, alpha));
            }
            let (fb, _) = render_unlit(&s, v);
            assert!(
                (centre(&fb) - want).abs().max_element() < 1e-6,
                "{v}, near first {near_first}: {} vs {want}",
                centre(&fb)
            );
        }
    }
}

#[test]
fn blend_and_mask_modes() {
    let (near, far) = (Vec3::new(0.9, 0.2, 0.1), Vec3::new(0.1, 0.3, 0.8));
    let with = |mode, opacity| {
        let mut s = Scene::default();
        quad(&mut s, 1.0, 0.0, unlit_material(far, 1.0));
        quad(
            &mut s,
            0.5,
            1.0,
            Material {
                alpha_mode: mode,
                ..unlit_material(near, opacity)
            },
        );
        centre(&render_unlit(&s, Visibility::ZBuffer).0)
    };
    // A mask below its cutoff discards the surface; above it, it is opaque.
    assert_eq!(with(AlphaMode::Mask(0.5), 0.4), far);
    assert_eq!(with(AlphaMode::Mask(0.5), 0.6), near);
    // Blend with opacity 0.7 composites; Opaque mode with opacity 1 hides.
    let blended = with(AlphaMode::Blend, 0.7);
    assert!((blended - (near * 0.7 + far * 0.3)).abs().max_element() < 1e-6);
    assert_eq!(with(AlphaMode::Opaque, 1.0), near);
}

#[test]
fn opaque_scenes_skip_the_transparent_pass() {
    let draw = DrawList::from_scene(&random_boxes(5));
    let cam = camera(
        Vec3::new(6.0, 4.0, 9.0),
        Vec3::ZERO,
        ProjectionKind::Perspective,
        1.0,
    );
    let (_, stats) = render_draw(&draw, &cam, (64, 64), settings(Visibility::ZBuffer));
    assert_eq!(stats.composited, 0);
    assert_eq!(stats.visibility, Default::default(), "no ordering ran");
}

#[test]
fn the_glass_ball_of_the_default_scene_shows_what_lies_behind_it() {
    let scene = pinhole::scene::default::scene();
    let draw = DrawList::from_scene(&scene);
    let ball = &scene.spheres[0];
    let mut opaque = scene.clone();
    opaque.spheres[0].material.opacity = 1.0;
    let draw_opaque = DrawList::from_scene(&opaque);
    let mut none = scene.clone();
    none.spheres.clear();
    let draw_none = DrawList::from_scene(&none);
    let cam = camera(
        ball.center + Vec3::new(0.0, 0.6, 3.0),
        ball.center,
        ProjectionKind::Perspective,
        1.0,
    );
    let s = settings(Visibility::ZBuffer);
    let (glass, stats) = render_draw(&draw, &cam, (48, 48), s);
    let (solid, _) = render_draw(&draw_opaque, &cam, (48, 48), s);
    let (behind, _) = render_draw(&draw_none, &cam, (48, 48), s);
    assert!(stats.composited > 100);
    // At the ball's centre the glass image is the formula applied over what
    // lies behind, with the ball's own (opaque) shading as I_near.
    let i = 24 * 48 + 24;
    let k_t = ball.material.transmission();
    let want = solid.color[i] * (1.0 - k_t) + behind.color[i] * k_t;
    assert!(
        (glass.color[i] - want).abs().max_element() < 1e-5,
        "{} vs {want}",
        glass.color[i]
    );
    assert!(glass.color[i] != solid.color[i]);
}
