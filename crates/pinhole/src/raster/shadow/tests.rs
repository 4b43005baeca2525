//! Tests of the shadow maps that cross their parts: caster modes and
//! alpha masks in the depth pass, fitted windows against whole grids, the
//! eight-lane lookup against the scalar one, the depth pass against the
//! pipeline's back end, and the receiver region.

use super::casters::*;
use super::depth_map::*;
use super::fit::*;
use super::frusta::*;
use super::layout::*;
use super::pass::*;
use super::plan::*;
use super::settings::*;
use super::*;
use crate::raster::setup::TILE_ROWS;
use crate::raster::triangle::PixelRect;
use crate::scene::UvFootprint;
use crate::scene::{Light, LightKind};
use glam::{Vec2, Vec4};

/// A small deterministic generator (xorshift), for the twin test.
struct Rng(u64);
impl Rng {
    fn f(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// The maps `ShadowMaps::build` makes of `draw` with `settings`, with
/// fresh scratch buffers.
fn built(draw: &DrawList, settings: &ShadowSettings) -> (ShadowMaps, ShadowStats) {
    built_for(draw, settings, None)
}

/// The maps `ShadowMaps::build_for_view` makes for `view`, as `built`.
fn built_for(
    draw: &DrawList,
    settings: &ShadowSettings,
    view: Option<&Mat4>,
) -> (ShadowMaps, ShadowStats) {
    let mut maps = ShadowMaps::new();
    let (mut clip, mut chunks) = (Vec::new(), Vec::new());
    let scratch = DepthScratch {
        clip: &mut clip,
        chunks: &mut chunks,
    };
    let stats = maps.build_for_view(draw, settings, view, scratch).unwrap();
    (maps, stats)
}

/// The maps of the passes of `plans`, as `built`.
fn built_plans(
    draw: &DrawList,
    settings: &ShadowSettings,
    plans: Vec<Plan>,
    cull_solids: bool,
) -> (ShadowMaps, ShadowStats) {
    let mut maps = ShadowMaps::new();
    let (mut clip, mut chunks) = (Vec::new(), Vec::new());
    let scratch = DepthScratch {
        clip: &mut clip,
        chunks: &mut chunks,
    };
    let stats = maps.build_plans(draw, settings, plans, scratch, cull_solids);
    (maps, stats)
}

/// Every texel of every map, in order.
fn texels(maps: &ShadowMaps) -> Vec<f32> {
    let mut out = Vec::new();
    for l in &maps.lights {
        for m in l.all() {
            out.extend(&m.depth);
        }
    }
    out
}

/// Drawing closed meshes front faces only in the lights' passes gives
/// the maps of drawing everything from both sides, with fewer
/// fragments; and a closed box around a point light is still drawn
/// whole (the light is inside it, where its back faces are what it
/// sees).
#[test]
fn closed_solids_drawn_front_faces_only_give_the_same_maps() {
    use crate::geometry::procedural::cube;
    use crate::scene::{light_kinds, Light};
    let mut scene = light_kinds::scene();
    scene.lights.push(Light::spot(
        Vec3::new(-1.5, 2.5, 1.5),
        Vec3::new(0.5, -1.0, -0.4),
        70f32.to_radians(),
        1.0,
        Vec3::ONE,
    ));
    // A solid mirrored by its transform among them.
    let node = scene.add_node(
        0,
        "mirrored",
        Mat4::from_scale_rotation_translation(
            Vec3::new(-0.5, 0.5, 0.5),
            glam::Quat::from_rotation_y(0.4),
            Vec3::new(1.6, 0.4, 1.2),
        ),
    );
    scene.add_instance(
        node,
        "mirrored torus",
        std::sync::Arc::new(crate::geometry::procedural::torus(1.0, 0.35, 32, 16).unwrap()),
        Vec::new(),
    );
    scene.update_transforms();
    let mut boxed = scene.clone();
    let at = light_kinds::point();
    let LightKind::Point { position } = at.kind else {
        panic!("a point light")
    };
    let node = boxed.add_node(0, "lamp", Mat4::from_translation(position));
    boxed.add_instance(
        node,
        "lamp box",
        std::sync::Arc::new(cube(0.4).unwrap()),
        Vec::new(),
    );
    boxed.update_transforms();
    for (name, scene) in [("scene", &scene), ("boxed", &boxed)] {
        let draw = DrawList::from_scene(scene);
        let bounds = positions_bounds(&draw.positions);
        assert!(!solids(&draw, &Masks::default()).is_empty());
        for size in [128, 257] {
            let settings = ShadowSettings {
                enabled: true,
                map_size: size,
                filter: ShadowFilter::Pcf,
            };
            let build = |cull: bool| {
                let plans = plan_with(&draw.lights, size, None, &bounds, true);
                built_plans(&draw, &settings, plans, cull)
            };
            let ((culled, a), (whole, b)) = (build(true), build(false));
            assert!(a.fragments < b.fragments, "{name} {size}: {a:?} vs {b:?}");
            let (x, y) = (texels(&culled), texels(&whole));
            assert_eq!(x.len(), y.len());
            let differ = x
                .iter()
                .zip(&y)
                .filter(|(p, q)| p.to_bits() != q.to_bits())
                .count();
            assert_eq!(
                differ,
                0,
                "{name} {size}: {differ} of {} texels differ",
                x.len()
            );
        }
    }
}

/// The remembered analysis of a mesh follows the mesh: one changed
/// through `Arc::make_mut` (in place, when nothing else holds it) is
/// analysed again.
#[test]
fn solids_follow_a_mesh_changed_in_place() {
    use crate::geometry::procedural::cube;
    let mut scene = crate::scene::Scene::default();
    let node = scene.add_node(0, "box", Mat4::IDENTITY);
    let o = scene.add_instance(
        node,
        "box",
        std::sync::Arc::new(cube(1.0).unwrap()),
        Vec::new(),
    );
    scene.update_transforms();
    assert_eq!(
        solids(&DrawList::from_scene(&scene), &Masks::default()).len(),
        1
    );
    let before = std::sync::Arc::as_ptr(&scene.objects[o].mesh);
    std::sync::Arc::make_mut(&mut scene.objects[o].mesh)
        .triangles
        .pop();
    assert!(
        solids(&DrawList::from_scene(&scene), &Masks::default()).is_empty(),
        "holed box at {before:?}"
    );
    // And a box mirrored by its transform stays a solid (the draw list
    // undoes the mirroring's winding).
    let mut mirrored = crate::scene::Scene::default();
    let node = mirrored.add_node(0, "box", Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0)));
    mirrored.add_instance(
        node,
        "box",
        std::sync::Arc::new(cube(1.0).unwrap()),
        Vec::new(),
    );
    mirrored.update_transforms();
    assert_eq!(
        solids(&DrawList::from_scene(&mirrored), &Masks::default()).len(),
        1
    );
}

/// A textured alpha mask casts the shadow of the texels that pass its
/// cutoff, as the camera sees it: a checker of opaque and clear squares
/// over a floor, under a light straight above, shadows the floor under
/// its opaque squares only. The same panel opaque shadows all of it;
/// a hidden one (untextured, below its cutoff) none.
#[test]
fn alpha_masked_casters_shadow_only_where_their_texels_pass() {
    use crate::geometry::procedural::plane;
    use crate::scene::{AlphaMode, Material, Scene, Texture, TextureMap};
    use std::sync::Arc;
    // 64² texels, alpha 1 and 0 in 2×2 squares of 32².
    let texels = (0..64 * 64)
        .map(|i| {
            let (x, y) = (i % 64 / 32, i / 64 / 32);
            Vec4::new(1.0, 1.0, 1.0, ((x + y) % 2 == 0) as u32 as f32)
        })
        .collect();
    let texture = Arc::new(Texture::from_linear("checker", 64, 64, texels).unwrap());
    let masked = Material {
        alpha_mode: AlphaMode::Mask(0.5),
        diffuse_map: Some(TextureMap::new(texture)),
        ..Material::default()
    };
    let hidden = Material {
        alpha_mode: AlphaMode::Mask(0.5),
        opacity: 0.2,
        ..Material::default()
    };
    for (name, material) in [
        ("masked", masked.clone()),
        ("opaque", Material::default()),
        ("hidden", hidden),
    ] {
        let mut scene = Scene::default();
        let floor = scene.add_node(0, "floor", Mat4::IDENTITY);
        scene.add_instance(
            floor,
            "floor",
            Arc::new(plane(4.0, 4.0, 1).unwrap()),
            Vec::new(),
        );
        let up = scene.add_node(0, "panel", Mat4::from_translation(Vec3::Y));
        scene.add_instance(
            up,
            "panel",
            Arc::new(plane(2.0, 2.0, 1).unwrap()),
            vec![material],
        );
        scene.update_transforms();
        scene.lights = vec![Light::directional(Vec3::NEG_Y, Vec3::ONE)];
        let draw = DrawList::from_scene(&scene);
        let settings = ShadowSettings {
            enabled: true,
            map_size: 256,
            filter: ShadowFilter::Pcf,
        };
        let (maps, _) = built(&draw, &settings);
        // The floor under the middle of each square, and 0.25 (a
        // quarter of a square) to either side.
        let (mut dark, mut lit) = (0, 0);
        for (bx, bz) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
            for (dx, dz) in [
                (0.0, 0.0),
                (0.25, 0.25),
                (-0.25, 0.25),
                (0.25, -0.25),
                (-0.25, -0.25),
            ] {
                let (x, z) = (-0.5 + bx as f32 + dx, -0.5 + bz as f32 + dz);
                // The panel's texture coordinates above (x, z).
                let at = UvFootprint {
                    uv: Vec2::new((x + 1.0) / 2.0, 1.0 - (z + 1.0) / 2.0),
                    duv_dx: Vec2::ZERO,
                    duv_dy: Vec2::ZERO,
                };
                let opaque = masked.diffuse_texel(&at).w > 0.5;
                let s = maps.visibility(0, Vec3::new(x, 0.0, z), Vec3::Y, Vec3::Y);
                let want = match name {
                    "masked" if opaque => 0.0,
                    "masked" | "hidden" => 1.0,
                    _ => 0.0,
                };
                assert_eq!(s, want, "{name} at ({x}, {z})");
                dark += (s == 0.0) as u32;
                lit += (s == 1.0) as u32;
            }
        }
        if name == "masked" {
            assert_eq!((dark, lit), (10, 10));
        }
    }
}

/// The mask under a spot light, with perspective: a tilted panel whose
/// mask is not symmetric (a swapped or mirrored lookup would show)
/// shadows the floor exactly where the ray from the light to a floor
/// point crosses an opaque texel, found by intersecting that ray with
/// the panel (points near an edge of the mask or the panel left out).
#[test]
fn alpha_masks_under_a_spot_light_follow_the_texture() {
    use crate::geometry::procedural::plane;
    use crate::scene::{AlphaMode, Material, Scene, Texture, TextureMap};
    use std::sync::Arc;
    // Opaque: the top-left quarter and the right quarter.
    let texels = (0..64 * 64)
        .map(|i| {
            let (x, y) = (i % 64, i / 64);
            let opaque = (x < 32 && y < 32) || x >= 48;
            Vec4::new(1.0, 1.0, 1.0, opaque as u32 as f32)
        })
        .collect();
    let texture = Arc::new(Texture::from_linear("mask", 64, 64, texels).unwrap());
    let masked = Material {
        alpha_mode: AlphaMode::Mask(0.5),
        diffuse_map: Some(TextureMap::new(texture)),
        double_sided: true,
        ..Material::default()
    };
    let mut scene = Scene::default();
    let floor = scene.add_node(0, "floor", Mat4::IDENTITY);
    scene.add_instance(
        floor,
        "floor",
        Arc::new(plane(8.0, 8.0, 1).unwrap()),
        Vec::new(),
    );
    let panel_from = Mat4::from_translation(Vec3::new(0.0, 1.2, 0.0))
        * Mat4::from_rotation_x(25f32.to_radians());
    let panel = scene.add_node(0, "panel", panel_from);
    scene.add_instance(
        panel,
        "panel",
        Arc::new(plane(2.0, 2.0, 1).unwrap()),
        vec![masked.clone()],
    );
    scene.update_transforms();
    let light = Vec3::new(0.3, 4.0, 0.2);
    scene.lights = vec![Light::spot(
        light,
        Vec3::NEG_Y,
        55f32.to_radians(),
        1.0,
        Vec3::ONE,
    )];
    let draw = DrawList::from_scene(&scene);
    let settings = ShadowSettings {
        enabled: true,
        map_size: 512,
        filter: ShadowFilter::Pcf,
    };
    let (maps, _) = built(&draw, &settings);
    let to_panel = panel_from.inverse();
    let alpha = |u: f32, v: f32| {
        let at = UvFootprint {
            uv: Vec2::new(u, v),
            duv_dx: Vec2::ZERO,
            duv_dy: Vec2::ZERO,
        };
        masked.diffuse_texel(&at).w > 0.5
    };
    let (mut dark, mut lit) = (0, 0);
    for i in 0..=50 {
        for k in 0..=50 {
            let p = Vec3::new(-2.5 + 0.1 * i as f32, 0.0, -2.5 + 0.1 * k as f32);
            // Where the ray from the light to p crosses the panel's
            // plane, in the panel's coordinates (its plane is y = 0).
            let (a, b) = (
                to_panel.transform_point3(light),
                to_panel.transform_point3(p),
            );
            let t = a.y / (a.y - b.y);
            let h = a + (b - a) * t;
            let inside = h.x.abs().max(h.z.abs());
            if (0.9..1.1).contains(&inside) {
                continue;
            }
            let want = if inside < 1.0 {
                let (u, v) = ((h.x + 1.0) / 2.0, 1.0 - (h.z + 1.0) / 2.0);
                let o = alpha(u, v);
                let e = 0.04;
                if [(e, 0.0), (-e, 0.0), (0.0, e), (0.0, -e)]
                    .iter()
                    .any(|(du, dv)| alpha(u + du, v + dv) != o)
                {
                    continue;
                }
                if o {
                    0.0
                } else {
                    1.0
                }
            } else {
                1.0
            };
            let s = maps.visibility(0, p, Vec3::Y, (light - p).normalize());
            assert_eq!(s, want, "floor at {p}: panel at ({}, {})", h.x, h.z);
            dark += (s == 0.0) as u32;
            lit += (s == 1.0) as u32;
        }
    }
    assert!(dark > 100 && lit > 100, "{dark} dark, {lit} lit");
}

/// Every PCF tap of a receiver's lookup lies in its fitted window
/// where the margin is tightest: receivers at the rim of a 60° spot
/// map and of a cube face, on small and large grids, with any normal
/// facing the light (unless the whole grid clamps that tap too).
#[test]
fn lookups_at_a_windows_rim_stay_inside_it() {
    let mut rng = Rng(0x1234_5678_9abc_def1);
    let bounds =
        Aabb::from_points([Vec3::new(-40.0, -40.0, -20.0), Vec3::new(40.0, 40.0, -1.0)].iter());
    let mut checked = 0;
    for (tan, size) in [
        (SPOT_CUBE_ANGLE.tan(), 2048),
        (SPOT_CUBE_ANGLE.tan(), 64),
        (1.0, 1280),
        (1.0, 16),
    ] {
        let tan_half = tan * (1.0 + 4.0 / size as f32);
        for k in 0..20 {
            // A small box of receivers off the axis at tangent r.
            let r = tan * (0.9 + 0.005 * k as f32);
            let b = Aabb::from_points(
                [
                    Vec3::new(r * 10.0 - 0.3, r * 3.0 - 0.3, -10.0),
                    Vec3::new(r * 10.0, r * 3.0, -9.7),
                ]
                .iter(),
            );
            let receivers = b.corners().to_vec();
            let pass = |fit| {
                perspective_pass(
                    Vec3::ZERO,
                    Vec3::NEG_Z,
                    tan_half,
                    size,
                    &bounds,
                    &receivers,
                    fit,
                )
            };
            let (Some(cut), Some(whole)) = (pass(true), pass(false)) else {
                continue;
            };
            for p in &receivers {
                for _ in 0..500 {
                    let mut n = Vec3::new(rng.f() - 0.5, rng.f() - 0.5, rng.f() - 0.5)
                        .normalize_or(Vec3::Z);
                    if n.dot(-*p) < 0.0 {
                        n = -n;
                    }
                    // The texels PCF reads, as `visibility` finds them.
                    let taps = |m: &Mat4, w: u32, h: u32| {
                        let c = *m * p.extend(1.0);
                        let t = cut.texel * c.w * 2.0;
                        let q = c + *m * (n * (NORMAL_OFFSET * t)).extend(0.0);
                        let fx = (q.x / q.w + 1.0) * 0.5 * w as f32;
                        let fy = (1.0 - q.y / q.w) * 0.5 * h as f32;
                        let (x0, y0) = ((fx - 0.5).floor() - 1.0, (fy - 0.5).floor() - 1.0);
                        x0 >= 0.0
                            && y0 >= 0.0
                            && x0 + 3.0 <= (w - 1) as f32
                            && y0 + 3.0 <= (h - 1) as f32
                    };
                    if !taps(&whole.clip_from_world, size, size) {
                        continue;
                    }
                    checked += 1;
                    assert!(
                        taps(&cut.clip_from_world, cut.width, cut.height),
                        "tan {tan} size {size}: a tap of {p} (n {n}) outside the {}x{} window",
                        cut.width,
                        cut.height
                    );
                }
            }
        }
    }
    assert!(checked > 100_000, "{checked}");
}

/// Maps cut to the receivers' window answer every lookup of a point
/// the camera sees as the whole grids do, for every kind of map (the
/// directional light's box, a spot's and a point light's cube faces,
/// and a wide spot's cube), while holding far fewer texels.
#[test]
fn windows_cut_to_the_view_answer_as_the_whole_grids() {
    use crate::camera::{Camera, ProjectionKind};
    use crate::scene::{light_kinds, Light};
    let mut scene = light_kinds::scene();
    scene.lights.push(Light::spot(
        Vec3::new(-1.5, 2.5, 1.5),
        Vec3::new(0.5, -1.0, -0.4),
        70f32.to_radians(),
        1.0,
        Vec3::ONE,
    ));
    let draw = DrawList::from_scene(&scene);
    let bounds = positions_bounds(&draw.positions);
    // A close view of part of the scene, so the receivers are a part
    // of every light's grid.
    let camera = Camera::from_parts(
        bounds.center() + Vec3::new(1.0, 1.0, 2.5),
        bounds.center() + Vec3::new(0.5, -0.3, 0.0),
        Vec3::Y,
        ProjectionKind::Perspective,
        30f32.to_radians(),
        1.5,
        0.1,
        50.0,
    )
    .unwrap();
    let view = camera.clip_from_world();
    let settings = ShadowSettings {
        enabled: true,
        map_size: 256,
        filter: ShadowFilter::Pcf,
    };
    let build = |fit: bool| {
        let plans = plan_with(&draw.lights, 256, Some(&view), &bounds, fit);
        built_plans(&draw, &settings, plans, true)
    };
    let (cut, cut_stats) = build(true);
    let (whole, whole_stats) = build(false);
    assert_eq!(cut_stats.passes, whole_stats.passes);
    assert!(cut_stats.passes >= 9, "{cut_stats:?}");
    assert!(
        cut_stats.texels * 5 < whole_stats.texels * 3,
        "{cut_stats:?} vs {whole_stats:?}"
    );
    // Points of the scene's surfaces inside the camera's view volume.
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let (mut tested, mut differ, mut shadowed) = (0, 0, 0);
    let mut want_rim = false;
    while tested < 20_000 {
        let t =
            draw.triangles[(rng.f() * draw.triangles.len() as f32) as usize % draw.triangles.len()];
        let (a, b) = (rng.f(), rng.f());
        let (a, b) = if a + b > 1.0 {
            (1.0 - a, 1.0 - b)
        } else {
            (a, b)
        };
        let v = t.map(|i| draw.positions[i as usize]);
        let p = v[0] + (v[1] - v[0]) * a + (v[2] - v[0]) * b;
        let c = view * p.extend(1.0);
        if !(c.w > 0.0 && c.x.abs() <= c.w && c.y.abs() <= c.w && c.z.abs() <= c.w) {
            continue;
        }
        // Half the points within 2 % of the view's sides, whose
        // lookups reach the windows' margins.
        let rim = c.x.abs().max(c.y.abs()) > 0.98 * c.w;
        if !rim && want_rim {
            continue;
        }
        want_rim = !want_rim;
        let n0 = (v[1] - v[0]).cross(v[2] - v[0]).normalize_or(Vec3::Y);
        for (li, light) in draw.lights.iter().enumerate() {
            let l = match light.kind {
                LightKind::Directional { direction } => -direction.normalize(),
                LightKind::Point { position } | LightKind::Spot { position, .. } => {
                    (position - p).normalize_or(Vec3::Y)
                }
            };
            let n = if n0.dot(l) < 0.0 { -n0 } else { n0 };
            let (x, y) = (cut.visibility(li, p, n, l), whole.visibility(li, p, n, l));
            tested += 1;
            shadowed += (y < 1.0) as usize;
            // The windows' matrices round differently from the
            // grid's.
            // The weights round differently (by ~10⁻⁷); a comparison
            // exactly at a texel's depth may go the other way: one
            // texel of the footprint, at most 1/9 of the answer.
            if (x - y).abs() > 1e-4 {
                differ += 1;
                assert!(
                    (x - y).abs() <= 1.0 / 9.0 + 1e-6,
                    "light {li} at {p}: cut {x} vs whole {y}"
                );
            }
        }
    }
    // The receivers' extreme points (corners of the view volume within
    // the bounds), where the windows' edges are, with any normal.
    let (mut corners, mut corner_shadowed) = (0, 0);
    for p in receiver_region(&view, &bounds) {
        for _ in 0..64 {
            let n0 = Vec3::new(rng.f() - 0.5, rng.f() - 0.5, rng.f() - 0.5).normalize_or(Vec3::Y);
            for (li, light) in draw.lights.iter().enumerate() {
                let l = match light.kind {
                    LightKind::Directional { direction } => -direction.normalize(),
                    LightKind::Point { position } | LightKind::Spot { position, .. } => {
                        (position - p).normalize_or(Vec3::Y)
                    }
                };
                let n = if n0.dot(l) < 0.0 { -n0 } else { n0 };
                let (x, y) = (cut.visibility(li, p, n, l), whole.visibility(li, p, n, l));
                corners += 1;
                corner_shadowed += (y < 1.0) as usize;
                assert!(
                    (x - y).abs() <= 1e-4,
                    "light {li} at corner {p} n {n}: cut {x} vs whole {y}"
                );
            }
        }
    }
    assert!(
        corner_shadowed * 50 > corners,
        "{corner_shadowed} of {corners}"
    );
    assert!(shadowed > tested / 20, "{shadowed} of {tested} shadowed");
    assert!(differ * 1000 <= tested, "{differ} of {tested} differ");
}

/// The twin: the eight-lane lookup equals the scalar one bit for bit,
/// for every kind of map (orthographic, perspective, cube map of a
/// point light and of a wide spot, cascades), both filters and three
/// map sizes, on
/// points on the scene's surfaces (where shadow edges are) and in the
/// air around it, with random lane masks.
#[test]
fn eight_lane_visibility_is_the_scalar_visibility() {
    use crate::scene::{light_kinds, Light};
    let mut scene = light_kinds::scene();
    scene.lights.push(Light::spot(
        Vec3::new(-1.5, 2.5, 1.5),
        Vec3::new(0.5, -1.0, -0.4),
        70f32.to_radians(),
        1.0,
        Vec3::ONE,
    ));
    let draw = DrawList::from_scene(&scene);
    let bounds = draw.positions.iter().fold(Aabb::EMPTY, |mut b, p| {
        b.grow(*p);
        b
    });
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    // Fitted to the whole scene, and to a camera low over the floor
    // looking across it (a deep range of receivers: the directional
    // and narrow spot lights get cascades, and lanes fall on several).
    let low = Mat4::perspective_rh_gl(1.0, 1.6, 0.05, 50.0)
        * Mat4::look_at_rh(
            Vec3::new(0.3, 0.25, 4.0),
            Vec3::new(-0.2, 0.3, -3.0),
            Vec3::Y,
        );
    for (filter, view) in [
        (ShadowFilter::Pcf, None),
        (ShadowFilter::None, None),
        (ShadowFilter::Pcf, Some(&low)),
        (ShadowFilter::None, Some(&low)),
    ] {
        for map_size in [64, 99, 512] {
            let settings = ShadowSettings {
                enabled: true,
                map_size,
                filter,
            };
            let (maps, stats) = built_for(&draw, &settings, view);
            assert_eq!(stats.lights, 4);
            assert!(matches!(maps.lights[3], LightMap::Cube { .. }));
            let cascades = maps
                .lights
                .iter()
                .filter(|l| matches!(l, LightMap::Cascades { maps, .. } if maps.len() > 1))
                .count();
            assert_eq!(
                cascades > 0,
                view.is_some(),
                "{cascades} lights with cascades"
            );
            // Counts of lit, shadowed and partly lit answers.
            let mut seen = [0usize; 3];
            for _ in 0..4000 {
                let li = (rng.f() * draw.lights.len() as f32) as usize % draw.lights.len();
                let mut ps = [Vec3::ZERO; 8];
                let mut ns = [Vec3::ZERO; 8];
                let mut ls = [Vec3::ZERO; 8];
                for k in 0..8 {
                    ps[k] = if rng.f() < 0.8 {
                        let t = draw.triangles[(rng.f() * draw.triangles.len() as f32) as usize
                            % draw.triangles.len()];
                        let (a, b) = (rng.f(), rng.f());
                        let (a, b) = if a + b > 1.0 {
                            (1.0 - a, 1.0 - b)
                        } else {
                            (a, b)
                        };
                        let v = t.map(|i| draw.positions[i as usize]);
                        ns[k] = (v[1] - v[0]).cross(v[2] - v[0]).normalize_or(Vec3::Y);
                        v[0] + (v[1] - v[0]) * a + (v[2] - v[0]) * b
                    } else {
                        ns[k] = Vec3::new(rng.f() - 0.5, rng.f() - 0.5, rng.f() - 0.5)
                            .normalize_or(Vec3::Y);
                        bounds.min
                            + (bounds.max - bounds.min) * Vec3::new(rng.f(), rng.f(), rng.f()) * 1.2
                            - (bounds.max - bounds.min) * 0.1
                    };
                    ls[k] = match draw.lights[li].kind {
                        LightKind::Directional { direction } => -direction.normalize(),
                        LightKind::Point { position } | LightKind::Spot { position, .. } => {
                            (position - ps[k]).normalize_or(Vec3::Y)
                        }
                    };
                    if ns[k].dot(ls[k]) < 0.0 {
                        ns[k] = -ns[k];
                    }
                }
                let (p8, n8, l8) = (
                    V3x8::from_lanes(&ps),
                    V3x8::from_lanes(&ns),
                    V3x8::from_lanes(&ls),
                );
                let lit = f32x8::new(std::array::from_fn(|k| {
                    if ns[k].dot(ls[k]) > 0.0 && rng.f() < 0.9 {
                        f32::from_bits(u32::MAX)
                    } else {
                        0.0
                    }
                }));
                let got = maps.visibility8(li, p8, n8, l8, lit).to_array();
                let mask = lit.to_bitmask();
                for k in 0..8 {
                    if mask & (1 << k) == 0 {
                        assert_eq!(got[k], 1.0, "an unlit lane must answer 1");
                        continue;
                    }
                    let want = maps.visibility(li, ps[k], ns[k], ls[k]);
                    assert_eq!(
                        got[k].to_bits(),
                        want.to_bits(),
                        "light {li} {filter} {map_size}: lane {k} at {} n {}: {} vs scalar {}",
                        ps[k],
                        ns[k],
                        got[k],
                        want
                    );
                    seen[if want == 1.0 {
                        0
                    } else if want == 0.0 {
                        1
                    } else {
                        2
                    }] += 1;
                }
            }
            // Not vacuous: both lit and shadowed points, and with PCF
            // points on the penumbra.
            assert!(
                seen[0] > 1000 && seen[1] > 1000,
                "{filter} {map_size}: {seen:?}"
            );
            if filter == ShadowFilter::Pcf {
                assert!(seen[2] > 50, "{map_size}: {seen:?}");
            }
        }
    }
}

/// The lean depth pass writes what the pipeline's own back end
/// (`rasterize_tile_with`, visibility buffer and copy) would, bit for bit,
/// and counts the same fragments; at a size that is not a multiple of
/// the tile height.
#[test]
fn depth_pass_matches_the_pipelines_back_end() {
    use super::super::rasterize::{rasterize_tile_with, DepthTest, TileBuffer};
    use super::super::triangle::TriangleAlgorithm;
    let draw = DrawList::from_scene(&crate::scene::light_kinds::scene());
    let b = draw.positions.iter().fold(Aabb::EMPTY, |mut b, p| {
        b.grow(*p);
        b
    });
    let m = orthographic_pass(Vec3::new(0.8, -0.7, -0.35), 200, &b, &b.corners(), false)
        .expect("receivers")
        .clip_from_world;
    let (w, h) = (203u32, 197u32);
    let (mut clip, mut chunks, mut out) = (Vec::new(), Vec::new(), Vec::new());
    let fragments = depth_pass(
        &draw,
        &m,
        w,
        h,
        DepthScratch {
            clip: &mut clip,
            chunks: &mut chunks,
        },
        &mut out,
    );
    let rect = PixelRect {
        x0: 0,
        y0: 0,
        x1: w as i32,
        y1: h as i32,
    };
    let mut want = Vec::new();
    let mut count = 0;
    let mut buf = TileBuffer::default();
    for tile in 0..(h as usize).div_ceil(TILE_ROWS as usize) {
        count += rasterize_tile_with(
            &chunks,
            tile,
            w as usize,
            rect,
            TriangleAlgorithm::Halfspace,
            DepthTest::Less,
            None,
            &mut buf,
        )
        .fragments;
        let rows = (h as usize - tile * TILE_ROWS as usize).min(TILE_ROWS as usize);
        want.extend_from_slice(&buf.depth[..rows * w as usize]);
    }
    assert_eq!(fragments, count);
    assert!(fragments > 10_000);
    assert_eq!(out.len(), want.len());
    assert!(out
        .iter()
        .zip(&want)
        .all(|(a, b)| a.to_bits() == b.to_bits()));
    assert!(out.iter().any(|d| d.is_finite()) && out.iter().any(|d| d.is_infinite()));
}

/// The receiver region against brute force: random points inside both
/// the view volume and the box lie within the region's extent in every
/// direction tried (its support function bounds theirs), and every
/// vertex of the region lies in both; perspective and orthographic
/// views, from inside and outside the box, and a view that misses it.
#[test]
fn receiver_region_is_the_view_volume_within_the_bounds() {
    let bounds = Aabb {
        min: Vec3::new(-4.0, -0.5, -3.0),
        max: Vec3::new(5.0, 2.0, 6.0),
    };
    let views = [
        Mat4::perspective_rh_gl(0.8, 1.6, 0.5, 30.0)
            * Mat4::look_at_rh(Vec3::new(0.0, 1.0, 9.0), Vec3::ZERO, Vec3::Y),
        Mat4::perspective_rh_gl(1.2, 1.0, 0.1, 4.0)
            * Mat4::look_at_rh(Vec3::new(1.0, 0.5, 1.0), Vec3::new(3.0, 0.0, 2.0), Vec3::Y),
        Mat4::orthographic_rh_gl(-2.0, 2.0, -1.0, 1.0, 0.0, 50.0)
            * Mat4::look_at_rh(Vec3::new(10.0, 5.0, 10.0), Vec3::ZERO, Vec3::Y),
    ];
    let mut rng = Rng(12345);
    for (vi, m) in views.iter().enumerate() {
        let region = receiver_region(m, &bounds);
        assert!(region.len() >= 4, "view {vi}");
        for p in &region {
            let c = *m * p.extend(1.0);
            let e = 1e-3 * c.w.abs().max(1.0);
            assert!(c.x.abs() <= c.w + e && c.y.abs() <= c.w + e && c.z.abs() <= c.w + e);
            assert!(p.cmpge(bounds.min - 1e-3).all() && p.cmple(bounds.max + 1e-3).all());
        }
        let dirs: Vec<Vec3> = (0..64)
            .map(|_| Vec3::new(rng.f() - 0.5, rng.f() - 0.5, rng.f() - 0.5).normalize())
            .collect();
        let support = |d: Vec3| region.iter().map(|p| p.dot(d)).fold(f32::MIN, f32::max);
        let mut inside = 0;
        for _ in 0..20000 {
            let p = bounds.min + (bounds.max - bounds.min) * Vec3::new(rng.f(), rng.f(), rng.f());
            let c = *m * p.extend(1.0);
            if c.x.abs() <= c.w && c.y.abs() <= c.w && c.z.abs() <= c.w {
                inside += 1;
                for &d in &dirs {
                    assert!(p.dot(d) <= support(d) + 1e-3, "view {vi}: {p} outside");
                }
            }
        }
        assert!(inside > 20, "view {vi}: {inside}");
    }
    let away = Mat4::perspective_rh_gl(0.5, 1.0, 0.1, 10.0)
        * Mat4::look_at_rh(
            Vec3::new(0.0, 0.0, 20.0),
            Vec3::new(0.0, 0.0, 40.0),
            Vec3::Y,
        );
    assert!(receiver_region(&away, &bounds).is_empty());
}
