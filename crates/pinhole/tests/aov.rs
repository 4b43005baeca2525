//! The auxiliary outputs (instance and triangle ids, normals) of the two
//! renderers against each other and against the depth map; every frame
//! (colour, depth, ids) across thread counts; packets against single rays.

use std::sync::Arc;

use glam::{Mat4, Vec3};
use pinhole::camera::{Camera, ProjectionKind};
use pinhole::frame::AuxBuffers;
use pinhole::geometry::procedural::{cube, torus, uv_sphere};
use pinhole::raster::visibility::Visibility;
use pinhole::raster::CullMode;
use pinhole::render::{render, CameraSpec, Frame, RenderOptions, Renderer};
use pinhole::scene::{Light, Material, Scene, Sphere};
use pinhole::trace::accel::instance::Levels;
use pinhole::trace::accel::AccelKind;
use pinhole::trace::TraceSettings;

const W: u32 = 160;
const H: u32 = 120;

/// Two instances of one torus on a node hierarchy, a cube, an analytic
/// sphere and a floor plane.
fn scene() -> Scene {
    let mut s = Scene::default();
    let ring = Arc::new(torus(0.6, 0.25, 48, 24).unwrap());
    let group = s.add_node(Scene::ROOT, "group", Mat4::from_translation(Vec3::Y * 0.3));
    let left = s.add_node(group, "left", Mat4::from_translation(Vec3::X * -1.1));
    let right = s.add_node(
        group,
        "right",
        Mat4::from_translation(Vec3::X * 1.1) * Mat4::from_rotation_x(1.2),
    );
    s.add_instance(left, "ring-l", ring.clone(), vec![Material::default()]);
    s.add_instance(right, "ring-r", ring, vec![Material::default()]);
    s.add(
        "box",
        cube(0.8).unwrap(),
        Mat4::from_translation(Vec3::new(0.0, 0.2, -1.2)) * Mat4::from_rotation_y(0.5),
        Material::default(),
    );
    s.spheres.push(Sphere {
        name: "ball".into(),
        center: Vec3::new(0.0, 0.35, 0.9),
        radius: 0.45,
        material: Material::default(),
    });
    s.planes.push(pinhole::scene::Plane {
        name: "floor".into(),
        point: Vec3::new(0.0, -0.4, 0.0),
        normal: Vec3::Y,
        material: Material::default(),
    });
    s.lights
        .push(Light::point(Vec3::new(2.0, 4.0, 3.0), Vec3::ONE));
    s
}

fn camera(s: &Scene) -> Camera {
    CameraSpec {
        eye: Some(Vec3::new(0.5, 2.2, 4.5)),
        target: Some(Vec3::new(0.0, 0.1, 0.0)),
        near: Some(0.5),
        far: Some(30.0),
        ..CameraSpec::default()
    }
    .resolve(s, W as f32 / H as f32)
    .unwrap()
}

fn frame(s: &Scene, cam: &Camera, renderer: Renderer, trace: TraceSettings) -> Frame {
    let options = RenderOptions {
        renderer,
        shading: trace.shading,
        max_depth: trace.max_depth,
        samples: trace.samples,
        aperture: trace.aperture,
        focus_distance: trace.focus_distance,
        accel: trace.accel,
        shadows: trace.shadows,
        scissor: trace.scissor,
        aux: true,
        ..RenderOptions::default()
    };
    render(s, cam, W, H, &options, None).unwrap()
}

/// Pixels whose 3×3 neighbourhood shows one value in `a` and in `b`.
fn interior(a: &[i32], b: &[i32]) -> Vec<usize> {
    let (w, h) = (W as usize, H as usize);
    let mut out = Vec::new();
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            let i = y * w + x;
            let uniform = |v: &[i32]| {
                (-1i64..=1).all(|dy| {
                    (-1i64..=1).all(|dx| v[(i as i64 + dy * w as i64 + dx) as usize] == v[i])
                })
            };
            if uniform(a) && uniform(b) {
                out.push(i);
            }
        }
    }
    out
}

fn check_against_depth(f: &Frame) {
    let aux = f.aux.as_ref().unwrap();
    for (i, &d) in f.fb.depth.iter().enumerate() {
        assert_eq!(
            d.is_finite(),
            aux.instance_id[i] >= 0,
            "pixel {i}: depth {d}"
        );
        assert_eq!(aux.instance_id[i] >= 0, aux.triangle_id[i] >= 0);
        let n = aux.normal[i];
        if d.is_finite() {
            assert!((n.length() - 1.0).abs() < 1e-4, "pixel {i}: normal {n}");
        } else {
            assert_eq!(n, Vec3::ZERO);
        }
    }
}

#[test]
fn raster_and_trace_agree_on_ids_and_normals_away_from_silhouettes() {
    let s = scene();
    let cam = camera(&s);
    let r = frame(&s, &cam, Renderer::Raster, TraceSettings::default());
    let t = frame(&s, &cam, Renderer::Trace, TraceSettings::default());
    check_against_depth(&r);
    check_against_depth(&t);
    let (ra, ta) = (r.aux.as_ref().unwrap(), t.aux.as_ref().unwrap());
    let inside = interior(&ra.instance_id, &ta.instance_id);
    assert!(
        inside.len() > (W * H) as usize / 2,
        "{} interior",
        inside.len()
    );
    for &i in &inside {
        assert_eq!(ra.instance_id[i], ta.instance_id[i], "pixel {i}");
    }
    // Every object is visible, each instance of the shared mesh with its
    // own id, then the sphere (3 objects + sphere 0) and the floor (4).
    let mut seen: Vec<i32> = ra.instance_id.clone();
    seen.sort();
    seen.dedup();
    assert_eq!(seen, vec![0, 1, 2, 3, 4]);
    // Triangle ids where both show one triangle of a mesh, and normals.
    let tri = interior(&ra.triangle_id, &ta.triangle_id);
    let mut compared = 0;
    for &i in &tri {
        if ra.instance_id[i] != ta.instance_id[i] {
            continue;
        }
        if (0..3).contains(&ra.instance_id[i]) {
            assert_eq!(ra.triangle_id[i], ta.triangle_id[i], "pixel {i}");
            compared += 1;
        }
        let (a, b) = (ra.normal[i], ta.normal[i]);
        assert!(a.dot(b) > 0.995, "pixel {i}: normals {a} vs {b}");
    }
    assert!(compared > 100, "{compared} triangle pixels compared");
    // Analytic primitives are one primitive each.
    for (i, &id) in ta.instance_id.iter().enumerate() {
        if id >= 3 {
            assert_eq!(ta.triangle_id[i], 0);
        }
    }
}

/// The ids name the right triangle: a cube seen face-on shows the two
/// triangles of its front face, whose normal is +z.
#[test]
fn triangle_ids_name_the_visible_face() {
    let mut s = Scene::default();
    let mesh = cube(1.0).unwrap();
    let front: Vec<usize> = (0..mesh.triangles.len())
        .filter(|&t| {
            let [a, b, c] = mesh.triangles[t].map(|v| mesh.positions[v as usize]);
            (b - a).cross(c - a).normalize().z > 0.99
        })
        .collect();
    assert_eq!(front.len(), 2);
    s.add("cube", mesh, Mat4::IDENTITY, Material::default());
    s.lights
        .push(Light::point(Vec3::new(0.0, 0.0, 5.0), Vec3::ONE));
    let cam = Camera::from_parts(
        Vec3::new(0.0, 0.0, 3.0),
        Vec3::ZERO,
        Vec3::Y,
        ProjectionKind::Orthographic,
        0.8,
        W as f32 / H as f32,
        0.5,
        10.0,
    )
    .unwrap();
    for renderer in [Renderer::Raster, Renderer::Trace] {
        let f = frame(&s, &cam, renderer, TraceSettings::default());
        check_against_depth(&f);
        let aux = f.aux.unwrap();
        let visible: Vec<usize> = (0..aux.instance_id.len())
            .filter(|&i| aux.instance_id[i] == 0)
            .collect();
        assert!(visible.len() > 1000);
        for &i in &visible {
            assert!(
                front.contains(&(aux.triangle_id[i] as usize)),
                "{renderer:?} pixel {i}: triangle {}",
                aux.triangle_id[i]
            );
            assert!((aux.normal[i] - Vec3::Z).length() < 1e-5);
        }
    }
}

/// With culling off, a back face seen from behind reports the normal
/// turned towards the viewer, in both renderers.
#[test]
fn back_faces_report_the_normal_facing_the_viewer() {
    let mut s = Scene::default();
    let mut inside_out = uv_sphere(1.0, 32, 16).unwrap();
    // Turned inside out: winding and normals both face inwards.
    for t in &mut inside_out.triangles {
        t.swap(1, 2);
    }
    for n in &mut inside_out.normals {
        *n = -*n;
    }
    s.add("shell", inside_out, Mat4::IDENTITY, Material::default());
    let cam = camera(&s);
    let options = |renderer| RenderOptions {
        renderer,
        cull: CullMode::None,
        aux: true,
        ..RenderOptions::default()
    };
    for renderer in [Renderer::Raster, Renderer::Trace] {
        let f = render(&s, &cam, W, H, &options(renderer), None).unwrap();
        let aux = f.aux.unwrap();
        let mut seen = 0;
        for (i, n) in aux.normal.iter().enumerate() {
            if aux.instance_id[i] < 0 {
                continue;
            }
            seen += 1;
            // The nearest surface of the (unit) sphere, outwards: towards
            // the eye. (At a silhouette the interpolated normal may face
            // slightly away from the ray; radially outwards it still is.)
            let (x, y) = ((i % W as usize) as f32 + 0.5, (i / W as usize) as f32 + 0.5);
            let ray = pinhole::trace::camera::CameraRays::new(&cam, W, H).ray(x, y, (0.5, 0.5));
            let (o, d) = (ray.origin, ray.direction);
            let (b, c) = (o.dot(d), o.dot(o) - 1.0);
            let t = (-b - (b * b - d.dot(d) * c).max(0.0).sqrt()) / d.dot(d);
            let radial = (o + d * t).normalize();
            // Unflipped it would be near −1; tessellation moves it a little.
            assert!(
                n.dot(radial) > 0.9,
                "{renderer:?} pixel {i}: {n} vs {radial}"
            );
        }
        assert!(seen > 1000);
    }
}

fn with_threads<T: Send>(n: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .unwrap()
        .install(f)
}

/// Everything a frame holds, as bits: colour, depth, and the ids and
/// normals when the renderer gives them.
fn bits(f: &Frame) -> (Vec<[u32; 3]>, Vec<u32>, Option<AuxBuffers>) {
    let colour =
        f.fb.color
            .iter()
            .map(|c| c.to_array().map(f32::to_bits))
            .collect();
    let depth = f.fb.depth.iter().map(|d| d.to_bits()).collect();
    (colour, depth, f.aux.clone())
}

/// Every renderer, visibility algorithm, acceleration structure and level
/// choice gives the same bits (colour, depth, ids, normals) with 1, 2 and 3
/// threads. Ids come from the z-buffer only (the list-priority algorithms
/// draw without a visibility buffer).
#[test]
fn frames_do_not_depend_on_the_thread_count() {
    let s = scene();
    let cam = camera(&s);
    let mut choices: Vec<(String, RenderOptions)> = Vec::new();
    for visibility in [
        Visibility::ZBuffer,
        Visibility::Painter,
        Visibility::Newell,
        Visibility::Bsp,
    ] {
        choices.push((
            format!("raster {visibility}"),
            RenderOptions {
                renderer: Renderer::Raster,
                visibility,
                aux: visibility == Visibility::ZBuffer,
                ..RenderOptions::default()
            },
        ));
    }
    for accel in AccelKind::ALL {
        for levels in Levels::ALL {
            choices.push((
                format!("trace {accel} {levels:?}"),
                RenderOptions {
                    renderer: Renderer::Trace,
                    levels,
                    accel,
                    // Jittered samples once; one ray per pixel else.
                    samples: if (accel, levels) == (AccelKind::Bvh, Levels::Auto) {
                        4
                    } else {
                        1
                    },
                    aux: true,
                    ..RenderOptions::default()
                },
            ));
        }
    }
    for (what, options) in &choices {
        let run = |n| with_threads(n, || bits(&render(&s, &cam, W, H, options, None).unwrap()));
        let one = run(1);
        assert!(
            one.1.iter().any(|d| f32::from_bits(*d).is_finite()),
            "{what}"
        );
        for n in [2, 3] {
            let other = run(n);
            assert!(one.0 == other.0, "{what}: colour differs with {n} threads");
            assert!(one.1 == other.1, "{what}: depth differs with {n} threads");
            assert!(
                one.2 == other.2,
                "{what}: ids or normals differ with {n} threads"
            );
        }
    }
}

/// The one-level BVH traces pixel tiles as packets, the other structures
/// ray by ray: the frames are the same bits, ids and depth included
/// (`tests/accel.rs` checks the packets hit by hit). The two-level
/// structure is not compared: its rays run in each instance's object
/// space, which rounds differently.
#[test]
fn packets_give_the_single_ray_frame_bit_for_bit() {
    let s = scene();
    let cam = camera(&s);
    let go = |accel, levels| {
        let options = RenderOptions {
            renderer: Renderer::Trace,
            levels,
            accel,
            aux: true,
            ..RenderOptions::default()
        };
        bits(&render(&s, &cam, W, H, &options, None).unwrap())
    };
    let packets = go(AccelKind::Bvh, Levels::One);
    for (accel, levels) in [
        (AccelKind::None, Levels::One),
        (AccelKind::Kdtree, Levels::One),
    ] {
        let single = go(accel, levels);
        assert!(packets.0 == single.0, "{accel} {levels:?}: colour");
        assert!(packets.1 == single.1, "{accel} {levels:?}: depth");
        assert!(packets.2 == single.2, "{accel} {levels:?}: ids and normals");
    }
}

/// Several jittered samples: the ids follow the first sample, whose depth
/// the depth map holds, so they still agree with it pixel for pixel.
#[test]
fn trace_ids_follow_the_depth_sample_with_several_samples_and_a_lens() {
    let s = scene();
    let cam = camera(&s);
    let settings = TraceSettings {
        samples: 5,
        aperture: 0.05,
        ..TraceSettings::default()
    };
    check_against_depth(&frame(&s, &cam, Renderer::Trace, settings));
}

#[test]
fn wireframe_aux_is_a_clear_error() {
    let s = scene();
    let cam = camera(&s);
    let options = RenderOptions {
        wireframe: true,
        aux: true,
        ..RenderOptions::default()
    };
    let e = render(&s, &cam, W, H, &options, None).unwrap_err();
    assert!(e.to_string().contains("wireframe"), "{e}");
}
