//! Build once, render many (`render::SceneCache`, `PreparedRenderer`): a
//! render through a cache that has seen the scene before is bit-identical
//! to a fresh render after every kind of change, in both renderers and
//! with one and two levels; the cache rebuilds what the change affects
//! and nothing else (its counts); `render_many` equals a loop of renders;
//! what a cache holds is released when it is dropped.

use std::sync::{Arc, Weak};

use glam::{Mat4, Vec3};
use pinhole::camera::{Camera, ProjectionKind};
use pinhole::geometry::procedural::{cube, plane, torus};
use pinhole::render::{
    render, CacheCounts, Frame, FrameStats, PreparedRenderer, RenderOptions, Renderer, SceneCache,
};
use pinhole::scene::texture::{Texture, TextureMap};
use pinhole::scene::{Light, LightKind, Material, Scene};
use pinhole::trace::accel::instance::Levels;
use pinhole::trace::accel::AccelKind;

const W: u32 = 96;
const H: u32 = 64;

fn camera(angle: f32) -> Camera {
    let eye = Vec3::new(9.0 * angle.cos(), 4.0, 9.0 * angle.sin());
    look(eye, Vec3::new(0.0, 0.8, 0.0), 45.0)
}

/// A perspective camera at `eye` looking at `target`, `fov` degrees.
fn look(eye: Vec3, target: Vec3, fov: f32) -> Camera {
    Camera::from_parts(
        eye,
        target,
        Vec3::Y,
        ProjectionKind::Perspective,
        fov.to_radians(),
        W as f32 / H as f32,
        0.1,
        60.0,
    )
    .unwrap()
}

/// The built-in default scene (shapes, spheres, a floor, three lights)
/// with an instanced torus (one mesh, two objects) and a textured cube.
fn scene() -> Scene {
    let mut s = pinhole::scene::builtin::builtin("default").unwrap();
    let ring = Arc::new(torus(0.6, 0.2, 24, 12).unwrap());
    for (k, x) in [-2.5f32, 2.5].into_iter().enumerate() {
        let n = s.add_node(
            Scene::ROOT,
            &format!("ring {k}"),
            Mat4::from_translation(Vec3::new(x, 0.4, 2.0)),
        );
        s.add_instance(
            n,
            "ring",
            Arc::clone(&ring),
            vec![Material::plastic(Vec3::new(0.8, 0.4, 0.1))],
        );
    }
    let checker = Texture::checker(8, Vec3::ONE, Vec3::splat(0.1), 64).unwrap();
    let material = Material {
        diffuse_map: Some(TextureMap::new(Arc::new(checker))),
        ..Material::plastic(Vec3::ONE)
    };
    s.add(
        "crate",
        cube(1.0).unwrap(),
        Mat4::from_translation(Vec3::new(0.0, 0.5, 2.5)),
        material,
    );
    s
}

fn options(renderer: Renderer, levels: Levels, aux: bool) -> RenderOptions {
    RenderOptions {
        renderer,
        levels,
        aux,
        ..RenderOptions::default()
    }
}

/// Every output of a frame as bits: colour, depth, and (instance ids,
/// triangle ids, normals) when there are auxiliary outputs.
type Bits = (Vec<[u32; 3]>, Vec<u32>, Option<AuxBits>);
type AuxBits = (Vec<i32>, Vec<i32>, Vec<[u32; 3]>);

fn bits(f: &Frame) -> Bits {
    let color =
        f.fb.color
            .iter()
            .map(|c| c.to_array().map(f32::to_bits))
            .collect();
    let depth = f.fb.depth.iter().map(|d| d.to_bits()).collect();
    let aux = f.aux.as_ref().map(|a| {
        (
            a.instance_id.clone(),
            a.triangle_id.clone(),
            a.normal
                .iter()
                .map(|n| n.to_array().map(f32::to_bits))
                .collect(),
        )
    });
    (color, depth, aux)
}

/// A render through `cache` equals a fresh one; returns the cache's counts.
fn same_as_fresh(
    cache: &mut SceneCache,
    s: &Scene,
    cam: &Camera,
    o: &RenderOptions,
    what: &str,
) -> CacheCounts {
    let cached = cache.render(s, cam, W, H, o, None).unwrap();
    let fresh = render(s, cam, W, H, o, None).unwrap();
    assert!(
        bits(&cached) == bits(&fresh),
        "{what} ({:?}, {:?}): the cached render differs from a fresh one",
        o.renderer,
        o.levels
    );
    assert_eq!(cached.cache, cache.counts());
    cached.cache
}

/// Removes the scene's last object (the crate) from its node.
fn remove_last_object(s: &mut Scene) {
    let o = s.objects.pop().expect("an object");
    s.nodes[o.node].objects.retain(|&i| i != s.objects.len());
}

#[test]
fn cached_renders_equal_fresh_ones_after_every_kind_of_change() {
    for renderer in [Renderer::Raster, Renderer::Trace] {
        for levels in [Levels::One, Levels::Two] {
            for aux in [false, true] {
                if renderer == Renderer::Raster && levels == Levels::Two {
                    continue; // levels are the ray tracer's
                }
                let o = options(renderer, levels, aux);
                let trace = renderer == Renderer::Trace;
                let two = trace && levels == Levels::Two;
                let mut s = scene();
                let mut cache = SceneCache::new();
                let first = same_as_fresh(&mut cache, &s, &camera(0.3), &o, "first");
                assert_eq!(first.draw_lists, 1);
                assert_eq!(first.accel_builds, trace as u64);

                let c = same_as_fresh(&mut cache, &s, &camera(1.1), &o, "camera moved");
                assert_eq!(
                    (c.draw_lists, c.accel_builds, c.bounds),
                    (first.draw_lists, first.accel_builds, first.bounds),
                    "a new camera rebuilt something"
                );

                let ring = s.objects.iter().position(|o| o.name == "ring").unwrap();
                let node = s.objects[ring].node;
                s.set_local(node, Mat4::from_translation(Vec3::new(-2.0, 1.2, 1.0)));
                let m = same_as_fresh(&mut cache, &s, &camera(1.1), &o, "node moved");
                assert_eq!(m.draw_lists, c.draw_lists + 1);
                if two {
                    assert_eq!((m.top_rebuilds, m.accel_builds), (1, c.accel_builds));
                } else if trace {
                    assert_eq!(m.accel_builds, c.accel_builds + 1);
                }

                s.objects[ring].materials[0].diffuse = Vec3::new(0.1, 0.7, 0.2);
                let mat = same_as_fresh(&mut cache, &s, &camera(1.1), &o, "material changed");
                assert_eq!(mat.draw_lists, m.draw_lists + 1);
                assert_eq!(
                    (mat.accel_builds, mat.top_rebuilds, mat.accel_rebuilds),
                    (m.accel_builds, m.top_rebuilds, m.accel_rebuilds),
                    "a material rebuilt the structure"
                );

                let crate_ = s.objects.len() - 1;
                let grid = Texture::grid(8, Vec3::new(0.9, 0.2, 0.2), Vec3::ONE, 64, 2).unwrap();
                s.objects[crate_].materials[0].diffuse_map = Some(TextureMap::new(Arc::new(grid)));
                let tex = same_as_fresh(&mut cache, &s, &camera(1.1), &o, "texture replaced");
                assert_eq!(tex.accel_builds, mat.accel_builds);

                let moved = s
                    .lights
                    .iter_mut()
                    .find_map(|l| match &mut l.kind {
                        LightKind::Point { position } | LightKind::Spot { position, .. } => {
                            Some(position)
                        }
                        LightKind::Directional { .. } => None,
                    })
                    .expect("a point or spot light");
                *moved += Vec3::new(1.0, 0.5, -0.5);
                let l = same_as_fresh(&mut cache, &s, &camera(1.1), &o, "light moved");
                assert_eq!(l.lighting_updates, tex.lighting_updates + 1);
                assert_eq!(
                    (l.draw_lists, l.accel_builds),
                    (tex.draw_lists, tex.accel_builds)
                );

                remove_last_object(&mut s);
                let r = same_as_fresh(&mut cache, &s, &camera(1.1), &o, "node removed");
                assert_eq!(r.draw_lists, l.draw_lists + 1);
                if two {
                    assert_eq!(r.accel_rebuilds, l.accel_rebuilds + 1);
                }

                s.add(
                    "floor tile",
                    plane(2.0, 2.0, 2).unwrap(),
                    Mat4::from_translation(Vec3::new(3.0, 0.01, -2.0)),
                    Material::plastic(Vec3::new(0.2, 0.3, 0.9)),
                );
                let a = same_as_fresh(&mut cache, &s, &camera(2.0), &o, "node added");
                assert_eq!(a.draw_lists, r.draw_lists + 1);

                let other = if trace {
                    RenderOptions {
                        accel: AccelKind::Kdtree,
                        ..o.clone()
                    }
                } else {
                    RenderOptions {
                        shading: pinhole::shade::ShadingMode::Gouraud,
                        ..o.clone()
                    }
                };
                let st = same_as_fresh(&mut cache, &s, &camera(2.0), &other, "settings changed");
                assert_eq!(
                    st.draw_lists, a.draw_lists,
                    "settings re-flattened the scene"
                );
                if trace {
                    assert_eq!(st.accel_builds, a.accel_builds + 1);
                }
                same_as_fresh(&mut cache, &s, &camera(2.0), &o, "settings changed back");
            }
        }
    }
}

/// Frustum culling that keeps part of the scene flattens that part once
/// and reuses it while the kept part stays the same.
#[test]
fn a_culled_view_is_flattened_once_while_the_same_part_is_seen() {
    let s = pinhole::scene::builtin::builtin("field").unwrap();
    let cam = pinhole::render::CameraSpec::default()
        .resolve(&s, W as f32 / H as f32)
        .unwrap();
    let o = RenderOptions {
        cull_frustum: true,
        ..RenderOptions::default()
    };
    let mut cache = SceneCache::new();
    let first = same_as_fresh(&mut cache, &s, &cam, &o, "culled");
    let again = same_as_fresh(&mut cache, &s, &cam, &o, "culled again");
    assert!(
        first.culled_draw_lists >= 1,
        "nothing was culled: {first:?}"
    );
    assert_eq!(again.culled_draw_lists, first.culled_draw_lists);
    assert_eq!(again.draw_lists, 1);
}

/// A lighting change (a light, the environment) reaches a view whose
/// culled draw list is kept: the patch of the shared list is the culled
/// list's too.
#[test]
fn a_kept_culled_view_sees_changed_lights_and_environment() {
    let mut s = pinhole::scene::builtin::builtin("field").unwrap();
    let cam = pinhole::render::CameraSpec::default()
        .resolve(&s, W as f32 / H as f32)
        .unwrap();
    let o = RenderOptions {
        cull_frustum: true,
        ..RenderOptions::default()
    };
    let mut cache = SceneCache::new();
    let first = same_as_fresh(&mut cache, &s, &cam, &o, "culled");
    assert!(first.culled_draw_lists >= 1, "nothing was culled");
    s.lights[0].color *= 0.25;
    let lit = same_as_fresh(&mut cache, &s, &cam, &o, "a light dimmed");
    assert_eq!(lit.draw_lists, first.draw_lists);
    for spec in ["gradient:#ffffff,#000000", "#ff8000"] {
        let sky = pinhole::scene::load::environment::load_environment(spec, 1.0).unwrap();
        s.environment = Some(Arc::new(sky));
        let c = same_as_fresh(&mut cache, &s, &cam, &o, spec);
        assert_eq!(c.draw_lists, first.draw_lists, "{spec}");
    }
}

#[test]
fn the_structure_is_built_once_for_many_views_and_render_many_equals_a_loop() {
    for renderer in [Renderer::Raster, Renderer::Trace] {
        for threads in [1, 2, 3] {
            let o = RenderOptions {
                renderer,
                aux: true,
                threads: Some(threads),
                ..RenderOptions::default()
            };
            let cameras: Vec<Camera> = (0..7).map(|k| camera(k as f32 * 0.9)).collect();
            let mut looped = PreparedRenderer::new(scene(), o.clone()).unwrap();
            let one_by_one: Vec<Frame> = cameras
                .iter()
                .map(|c| looped.render(c, W, H).unwrap())
                .collect();
            let counts = looped.counts();
            assert_eq!(counts.renders, 7);
            assert_eq!(counts.draw_lists, 1);
            assert_eq!(counts.accel_builds, (renderer == Renderer::Trace) as u64);
            for (k, f) in one_by_one.iter().enumerate() {
                if let FrameStats::Trace(t) = &f.stats {
                    assert_eq!(t.accel.reused, k > 0, "view {k}");
                    assert_eq!(t.accel.build.is_zero(), k > 0, "view {k}");
                }
            }
            let mut many = PreparedRenderer::new(scene(), o.clone()).unwrap();
            let together = many.render_many(&cameras, W, H).unwrap();
            assert_eq!(together.len(), cameras.len());
            for (k, (a, b)) in one_by_one.iter().zip(&together).enumerate() {
                assert!(
                    bits(a) == bits(b),
                    "{renderer:?}, {threads} threads: view {k} of render_many differs"
                );
            }
            assert_eq!(many.counts().draw_lists, 1);
            assert_eq!(many.counts().renders, 7);
        }
    }
}

/// A frame buffer given back and reused (not cleared for the renders
/// that write every pixel) gives the image a new buffer gives, whatever
/// the last frame left in it: also with a viewport, a scissor, a
/// wireframe, and the ray tracer with a scissor (which leaves pixels
/// unwritten).
#[test]
fn a_recycled_frame_gives_the_same_image() {
    use pinhole::camera::Viewport;
    use pinhole::frame::Scissor;
    let scissor = Some(Scissor {
        x: 10,
        y: 8,
        width: 40,
        height: 30,
    });
    let viewport = Some(Viewport {
        x: 12.0,
        y: 6.0,
        width: 50.0,
        height: 40.0,
    });
    let cases = [
        RenderOptions::default(),
        RenderOptions {
            scissor,
            ..RenderOptions::default()
        },
        RenderOptions {
            viewport,
            ..RenderOptions::default()
        },
        RenderOptions {
            wireframe: true,
            ..RenderOptions::default()
        },
        RenderOptions {
            renderer: Renderer::Trace,
            ..RenderOptions::default()
        },
        RenderOptions {
            renderer: Renderer::Trace,
            scissor,
            ..RenderOptions::default()
        },
        // The auxiliary buffers are reused too.
        RenderOptions {
            aux: true,
            ..RenderOptions::default()
        },
        RenderOptions {
            aux: true,
            viewport,
            ..RenderOptions::default()
        },
        RenderOptions {
            renderer: Renderer::Trace,
            aux: true,
            ..RenderOptions::default()
        },
        RenderOptions {
            renderer: Renderer::Trace,
            aux: true,
            scissor,
            color: false,
            ..RenderOptions::default()
        },
    ];
    for o in cases {
        // Without colour the colour buffer holds no image (it is not
        // written): the rest must not show the earlier frame.
        let outputs = |f: &Frame| {
            let mut b = bits(f);
            if !o.color {
                b.0.clear();
            }
            b
        };
        let mut r = PreparedRenderer::new(scene(), o.clone()).unwrap();
        let fresh = outputs(&render(r.scene(), &camera(0.5), W, H, &o, None).unwrap());
        // Fill the buffer with another view first.
        let other = r.render(&camera(2.5), W, H).unwrap();
        r.recycle(other);
        let again = r.render(&camera(0.5), W, H).unwrap();
        assert!(fresh == outputs(&again), "{o:?}: the reused buffer shows");
    }
}

#[test]
fn what_a_cache_holds_is_released_when_it_is_dropped() {
    let mut s = scene();
    let mesh = Arc::new(torus(1.0, 0.3, 32, 16).unwrap());
    let n = s.add_node(Scene::ROOT, "extra", Mat4::IDENTITY);
    s.add_instance(n, "extra", Arc::clone(&mesh), vec![]);
    let weak: Weak<_> = Arc::downgrade(&mesh);
    drop(mesh);
    s.lights
        .push(Light::point(Vec3::new(0.0, 6.0, 0.0), Vec3::ONE));
    let mut r = PreparedRenderer::new(
        s,
        RenderOptions {
            renderer: Renderer::Trace,
            ..RenderOptions::default()
        },
    )
    .unwrap();
    r.render(&camera(0.2), W, H).unwrap();
    let held = r.memory();
    assert!(held.draw_list > 0 && held.accel > 0, "{held:?}");
    // The scene, its draw list and the structure's meshes all hold it.
    assert!(weak.strong_count() >= 2, "{}", weak.strong_count());
    drop(r);
    assert_eq!(weak.strong_count(), 0, "the mesh outlived the renderer");
}

/// Without colour (`color = false`: depth and the auxiliary outputs only)
/// the renderers skip shading, and depth, ids and normals are the same
/// bits as with it, with blended and transparent surfaces in the scene.
#[test]
fn depth_and_ids_without_colour_are_those_with_it() {
    let mut s = scene();
    s.add(
        "glass",
        cube(0.8).unwrap(),
        Mat4::from_translation(Vec3::new(1.2, 0.6, 3.0)),
        Material {
            opacity: 0.4,
            alpha_mode: pinhole::scene::AlphaMode::Blend,
            ..Material::plastic(Vec3::new(0.3, 0.6, 0.9))
        },
    );
    let several = RenderOptions {
        samples: 4,
        ..options(Renderer::Trace, Levels::Auto, true)
    };
    // Without colour the tracer casts the first sample alone: its depth and
    // outputs are the same bits as those of a frame of four samples.
    let a = render(&s, &camera(0.7), W, H, &several, None).unwrap();
    let without = RenderOptions {
        color: false,
        ..several.clone()
    };
    let b = render(&s, &camera(0.7), W, H, &without, None).unwrap();
    let (ba, bb) = (bits(&a), bits(&b));
    assert!(
        ba.1 == bb.1 && ba.2 == bb.2,
        "4 samples: depth or outputs differ without colour"
    );
    let primary = |f: &Frame| match &f.stats {
        FrameStats::Trace(t) => t.primary_rays,
        FrameStats::Raster(_) => 0,
    };
    assert_eq!(
        primary(&a),
        4 * primary(&b),
        "one sample a pixel without colour"
    );
    for renderer in [Renderer::Raster, Renderer::Trace] {
        let with = options(renderer, Levels::Auto, true);
        let without = RenderOptions {
            color: false,
            ..with.clone()
        };
        for k in 0..3 {
            let cam = camera(k as f32 * 1.3);
            let a = render(&s, &cam, W, H, &with, None).unwrap();
            let b = render(&s, &cam, W, H, &without, None).unwrap();
            let (ba, bb) = (bits(&a), bits(&b));
            let differ: Vec<(usize, f32, f32)> =
                a.fb.depth
                    .iter()
                    .zip(&b.fb.depth)
                    .enumerate()
                    .filter(|(_, (x, y))| x.to_bits() != y.to_bits())
                    .map(|(i, (x, y))| (i, *x, *y))
                    .collect();
            assert!(
                differ.is_empty(),
                "{renderer:?} view {k}: depth differs without colour at {} pixels, e.g. {:?}",
                differ.len(),
                &differ[..differ.len().min(4)]
            );
            assert!(ba.2 == bb.2, "{renderer:?} view {k}: ids or normals differ");
            let shadow_rays = |f: &Frame| match &f.stats {
                FrameStats::Trace(t) => t.shadow_rays,
                FrameStats::Raster(r) => r.shadow.passes as u64,
            };
            assert!(
                shadow_rays(&a) > 0 && shadow_rays(&b) == 0,
                "{renderer:?}: shading ran"
            );
        }
    }
}

#[test]
fn bsp_trees_are_built_once_for_many_views_and_again_only_when_the_draw_list_is() {
    let mut s = scene();
    let o = RenderOptions {
        visibility: pinhole::raster::Visibility::Bsp,
        cull_frustum: false,
        ..RenderOptions::default()
    };
    let mut cache = SceneCache::new();
    for k in 0..3 {
        let c = same_as_fresh(&mut cache, &s, &camera(k as f32), &o, "bsp view");
        assert_eq!(c.bsp_builds, 1, "view {k}: {c:?}");
    }
    // The traversal's own trees are the renders' (none built for it).
    let (tree, built) = cache.bsp_scene().unwrap();
    assert!(built.is_none() && tree.opaque.polygons() > 0);
    assert!(cache.memory().bsp > 0);
    // A light moved: the draw list is patched, the trees kept.
    if let LightKind::Point { position } = &mut s.lights[0].kind {
        *position += Vec3::X;
    }
    s.lights[0].color *= 0.5;
    let c = same_as_fresh(&mut cache, &s, &camera(0.5), &o, "bsp, light changed");
    assert_eq!((c.lighting_updates, c.bsp_builds), (1, 1), "{c:?}");
    // A material changed: flattened again, the trees built again.
    s.objects[0].materials[0].diffuse *= 0.5;
    let c = same_as_fresh(&mut cache, &s, &camera(0.5), &o, "bsp, material changed");
    assert_eq!((c.draw_lists, c.bsp_builds), (2, 2), "{c:?}");
    // A culled view draws its own list, with its own trees built in the frame.
    let culled = RenderOptions {
        cull_frustum: true,
        ..o.clone()
    };
    let narrow = look(Vec3::new(2.5, 2.0, 8.0), Vec3::new(2.5, 0.4, 2.0), 12.0);
    let mut cache = SceneCache::new();
    let c = same_as_fresh(&mut cache, &s, &narrow, &culled, "bsp, culled");
    assert!(c.culled_draw_lists >= 1 && c.bsp_builds == 0, "{c:?}");
}

/// The rasterizer's environment probes (a mirror) and the stand-in lights
/// of an emitter are made once for many views, again when what they show
/// changes, and a cached frame equals a fresh one throughout.
#[test]
fn probes_and_emitter_stand_ins_are_kept_while_the_scene_is_unchanged() {
    let mut s = scene();
    s.add(
        "mirror",
        cube(0.7).unwrap(),
        Mat4::from_translation(Vec3::new(-1.5, 0.7, 3.0)),
        Material {
            reflectivity: Vec3::splat(0.8),
            ..Material::plastic(Vec3::splat(0.1))
        },
    );
    s.add(
        "lamp",
        plane(0.6, 0.6, 1).unwrap(),
        Mat4::from_translation(Vec3::new(0.0, 3.0, 1.0))
            * Mat4::from_rotation_x(std::f32::consts::PI),
        Material {
            emissive: Vec3::splat(4.0),
            ..Material::plastic(Vec3::ONE)
        },
    );
    let o = options(Renderer::Raster, Levels::Auto, false);
    let mut cache = SceneCache::new();
    for k in 0..3 {
        same_as_fresh(&mut cache, &s, &camera(0.4 + k as f32), &o, "camera moved");
    }
    assert_eq!(
        cache.counts().probe_builds,
        1,
        "probes rebuilt for a new camera"
    );
    let mirror = s.objects.iter().position(|o| o.name == "mirror").unwrap();
    s.objects[mirror].materials[0].reflectivity = Vec3::splat(0.5);
    same_as_fresh(&mut cache, &s, &camera(0.4), &o, "mirror changed");
    assert_eq!(cache.counts().probe_builds, 2);
    let lamp = s.objects.iter().position(|o| o.name == "lamp").unwrap();
    let node = s.objects[lamp].node;
    s.set_local(
        node,
        Mat4::from_translation(Vec3::new(0.5, 2.5, 1.0))
            * Mat4::from_rotation_x(std::f32::consts::PI),
    );
    same_as_fresh(&mut cache, &s, &camera(0.4), &o, "lamp moved");
    assert_eq!(cache.counts().probe_builds, 3);
    // Without colour there are no probes to make.
    let depth = RenderOptions {
        color: false,
        aux: true,
        ..o.clone()
    };
    same_as_fresh(&mut cache, &s, &camera(1.4), &depth, "depth only");
    assert_eq!(cache.counts().probe_builds, 3);
}

/// A render asked for some of the auxiliary outputs fills those, equal to
/// a render of them all, and leaves the others empty.
#[test]
fn only_the_auxiliary_outputs_asked_for_are_filled() {
    use pinhole::frame::AuxParts;
    let s = scene();
    for renderer in [Renderer::Raster, Renderer::Trace] {
        let all = options(renderer, Levels::Auto, true);
        let full = render(&s, &camera(0.7), W, H, &all, None).unwrap();
        let full = full.aux.unwrap();
        for parts in [
            AuxParts {
                instance_id: true,
                triangle_id: false,
                normal: true,
                albedo: false,
            },
            AuxParts {
                instance_id: false,
                triangle_id: true,
                normal: false,
                albedo: true,
            },
        ] {
            let o = RenderOptions {
                aux_parts: parts,
                ..all.clone()
            };
            let mut cache = SceneCache::new();
            // Twice through one cache: the second reuses the first's arrays.
            for _ in 0..2 {
                let f = cache.render(&s, &camera(0.7), W, H, &o, None).unwrap();
                let a = f.aux.as_ref().unwrap();
                let check = |want: bool, got: usize, what: &str| {
                    assert_eq!(
                        got,
                        if want { (W * H) as usize } else { 0 },
                        "{renderer:?} {what}"
                    );
                };
                check(parts.instance_id, a.instance_id.len(), "instance_id");
                check(parts.triangle_id, a.triangle_id.len(), "triangle_id");
                check(parts.normal, a.normal.len(), "normal");
                check(parts.albedo, a.albedo.len(), "albedo");
                if parts.instance_id {
                    assert_eq!(a.instance_id, full.instance_id);
                }
                if parts.triangle_id {
                    assert_eq!(a.triangle_id, full.triangle_id);
                }
                if parts.normal {
                    assert_eq!(a.normal, full.normal);
                }
                if parts.albedo {
                    assert_eq!(a.albedo, full.albedo);
                }
                cache.recycle(f);
            }
        }
    }
}
