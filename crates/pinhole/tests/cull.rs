//! Hierarchical view frustum culling against the rasterizer's own clip
//! test: culled renders equal unculled ones bit for bit, the counts on a
//! scene built for them are exact, and what the culler calls outside the
//! rasterizer never draws (and what it calls inside it never clips).

use std::sync::Arc;

use glam::{Mat4, Vec3};
use pinhole::camera::{Camera, ProjectionKind};
use pinhole::frame::FrameBuffer;
use pinhole::geometry::procedural::cube;
use pinhole::raster::{RasterSettings, RasterView, Rasterizer};
use pinhole::scene::cull::{CullStats, FrustumCuller, SceneBounds};
use pinhole::scene::field::{field_camera, instanced_field};
use pinhole::scene::{DrawList, Material, Plane, Scene, Sphere};
use pinhole::shade::ShadingMode;

const KINDS: [ProjectionKind; 4] = [
    ProjectionKind::Perspective,
    ProjectionKind::Orthographic,
    ProjectionKind::Cabinet,
    ProjectionKind::Isometric,
];

fn render(draw: &DrawList, cam: &Camera, shading: ShadingMode) -> FrameBuffer {
    let mut fb = FrameBuffer::new(96, 64).unwrap();
    let settings = RasterSettings {
        shading,
        ..RasterSettings::default()
    };
    Rasterizer::new()
        .render(
            draw,
            &RasterView::from_camera(cam),
            &settings,
            &mut fb,
            None,
        )
        .unwrap();
    fb
}

/// A camera at `eye` looking at `target` (the field's scale).
fn cam(kind: ProjectionKind, eye: Vec3, target: Vec3, fov: f32) -> Camera {
    Camera::from_parts(eye, target, Vec3::Y, kind, fov.to_radians(), 1.5, 0.5, 60.0).unwrap()
}

#[test]
fn culled_renders_equal_unculled_renders_bit_for_bit() {
    let mut scene = instanced_field(12, 4).unwrap();
    // An analytic sphere and an infinite plane too.
    scene.spheres.push(Sphere {
        name: "ball".into(),
        center: Vec3::new(6.0, 3.0, 6.0),
        radius: 1.5,
        material: Material::default(),
    });
    scene.planes.push(Plane {
        name: "wall".into(),
        point: Vec3::new(0.0, 0.0, -3.0),
        normal: Vec3::Z,
        material: Material::default(),
    });
    let bounds = SceneBounds::new(&scene);
    let full = DrawList::from_scene(&scene);
    let views = [
        (Vec3::new(-4.0, 9.0, -4.0), Vec3::new(5.0, 0.0, 5.0), 45.0),
        (Vec3::new(18.0, 3.0, 40.0), Vec3::new(14.0, 1.0, 10.0), 30.0),
        (
            Vec3::new(20.0, 25.0, 20.0),
            Vec3::new(18.0, 0.0, 17.0),
            20.0,
        ),
        (Vec3::new(2.0, 1.5, 30.0), Vec3::new(30.0, 1.0, 2.0), 70.0),
    ];
    let mut culler = FrustumCuller::new();
    let mut some_culled = 0;
    for kind in KINDS {
        for (eye, target, fov) in views {
            let c = cam(kind, eye, target, fov);
            let v = culler.cull(&scene, &bounds, &c.clip_from_world());
            some_culled += v.stats.objects_culled;
            for shading in [ShadingMode::Phong, ShadingMode::Gouraud] {
                let a = render(&v.draw_list(&scene), &c, shading);
                let b = render(&full, &c, shading);
                assert!(
                    a.color == b.color && a.depth == b.depth,
                    "{kind:?} from {eye} ({shading:?}): culled image differs"
                );
            }
        }
    }
    assert!(some_culled > 0, "the views must cull something");
}

/// A perspective camera at the origin looking down −z, 90° both ways,
/// near 1, far 100: the planes are |x| = −z, |y| = −z, z = −1, z = −100.
fn unit_camera(kind: ProjectionKind) -> Camera {
    Camera::from_parts(
        Vec3::ZERO,
        Vec3::NEG_Z,
        Vec3::Y,
        kind,
        90f32.to_radians(),
        1.0,
        1.0,
        100.0,
    )
    .unwrap()
}

/// root (intersecting)
/// ├── A (inside): two cubes in front of the camera
/// ├── B (outside, behind the eye): three cubes
/// └── C (intersecting)
///     ├── C1 (inside)
///     ├── C2 (outside, far to the right)
///     └── C3 (intersecting: a long bar through the left plane)
/// plus an analytic sphere inside, one outside, and an infinite plane.
fn counted_scene() -> Scene {
    let mut s = Scene::default();
    let unit = Arc::new(cube(1.0).unwrap());
    let m = || vec![Material::default()];
    let t = |x: f32, y: f32, z: f32| Mat4::from_translation(Vec3::new(x, y, z));
    let a = s.add_node(Scene::ROOT, "A", t(0.0, 0.0, -20.0));
    for x in [-2.0, 2.0] {
        let n = s.add_node(a, "A child", t(x, 0.0, 0.0));
        s.add_instance(n, "a", unit.clone(), m());
    }
    let b = s.add_node(Scene::ROOT, "B", t(0.0, 0.0, 20.0));
    for x in [-2.0, 0.0, 2.0] {
        let n = s.add_node(b, "B child", t(x, 0.0, 0.0));
        s.add_instance(n, "b", unit.clone(), m());
    }
    let c = s.add_node(Scene::ROOT, "C", t(0.0, 0.0, -30.0));
    let c1 = s.add_node(c, "C1", t(0.0, 5.0, 0.0));
    s.add_instance(c1, "c1", unit.clone(), m());
    let c2 = s.add_node(c, "C2", t(500.0, 0.0, 0.0));
    s.add_instance(c2, "c2", unit.clone(), m());
    let c3 = s.add_node(
        c,
        "C3",
        t(-30.0, -5.0, 0.0) * Mat4::from_scale(Vec3::new(20.0, 1.0, 1.0)),
    );
    s.add_instance(c3, "c3", unit, m());
    s.spheres.push(Sphere {
        name: "seen".into(),
        center: Vec3::new(0.0, -3.0, -10.0),
        radius: 1.0,
        material: Material::default(),
    });
    s.spheres.push(Sphere {
        name: "unseen".into(),
        center: Vec3::new(0.0, 0.0, -300.0),
        radius: 1.0,
        material: Material::default(),
    });
    s.planes.push(Plane {
        name: "floor".into(),
        point: Vec3::new(0.0, -50.0, 0.0),
        normal: Vec3::Y,
        material: Material::default(),
    });
    s
}

#[test]
fn counts_are_exact_on_a_scene_built_for_them() {
    let s = counted_scene();
    let bounds = SceneBounds::new(&s);
    let mut culler = FrustumCuller::new();
    let c = unit_camera(ProjectionKind::Perspective);
    let want = CullStats {
        nodes_tested: 7,
        nodes_outside: 2,
        nodes_inside: 2,
        nodes_intersecting: 3,
        objects_culled: 4,
        spheres_culled: 1,
        triangles_culled: 4 * 12,
        triangles_kept: 4 * 12,
    };
    for frame in 0..2 {
        // The second frame starts each node at the plane that rejected it.
        let v = culler.cull(&s, &bounds, &c.clip_from_world());
        assert_eq!(v.stats, want, "frame {frame}");
        let names = |ids: &[usize]| {
            ids.iter()
                .map(|&n| s.nodes[n].name.clone())
                .collect::<Vec<_>>()
        };
        assert_eq!(names(&v.outside), ["B", "C2"]);
        assert_eq!(names(&v.inside), ["A", "C1"]);
        // Objects: A's two, C1, C3 (indices 0, 1, 5, 7); sphere 0.
        assert_eq!(v.objects, [0, 1, 5, 7]);
        assert_eq!(v.spheres, [0]);
        // The plane is never culled: it is in the draw list.
        let d = v.draw_list(&s);
        let plane_object = (s.objects.len() + s.spheres.len()) as u32;
        assert!(d.triangle_object.contains(&plane_object));
        assert!(d
            .triangle_object
            .iter()
            .all(|&o| o != 2 && o != 3 && o != 4 && o != 6));
    }
    // Turn the camera round: B is in front now, A and C behind.
    let back = Camera::from_parts(
        Vec3::ZERO,
        Vec3::Z,
        Vec3::Y,
        ProjectionKind::Perspective,
        90f32.to_radians(),
        1.0,
        1.0,
        100.0,
    )
    .unwrap();
    let v = culler.cull(&s, &bounds, &back.clip_from_world());
    assert_eq!(v.objects, [2, 3, 4]);
    assert_eq!(
        (
            v.stats.nodes_tested,
            v.stats.nodes_outside,
            v.stats.nodes_inside
        ),
        (4, 2, 1)
    );
}

#[test]
fn what_is_called_outside_draws_nothing_and_inside_is_never_clipped() {
    let scene = instanced_field(10, 3).unwrap();
    let bounds = SceneBounds::new(&scene);
    let subtree = |top: usize| {
        let mut objects = Vec::new();
        let mut stack = vec![top];
        while let Some(n) = stack.pop() {
            objects.extend(scene.nodes[n].objects.iter().copied());
            stack.extend(scene.nodes[n].children.iter().copied());
        }
        objects.sort();
        objects
    };
    let mut culler = FrustumCuller::new();
    let (mut outside, mut inside) = (0, 0);
    // Deterministic pseudo-random cameras over and around the field.
    let mut h = 0x2545_f491u32;
    let mut rnd = || {
        h ^= h << 13;
        h ^= h >> 17;
        h ^= h << 5;
        h as f32 / u32::MAX as f32
    };
    for k in 0..24 {
        let kind = KINDS[k % KINDS.len()];
        let eye = Vec3::new(rnd() * 40.0 - 5.0, 1.0 + rnd() * 15.0, rnd() * 40.0 - 5.0);
        let target = Vec3::new(rnd() * 30.0, 0.0, rnd() * 30.0);
        let c = cam(kind, eye, target, 20.0 + rnd() * 60.0);
        let v = culler.cull(&scene, &bounds, &c.clip_from_world());
        for &n in &v.outside {
            let d = DrawList::from_objects(&scene, &subtree(n), &[]);
            let fb = render(&d, &c, ShadingMode::Unlit);
            let bg = render(
                &DrawList::from_objects(&scene, &[], &[]),
                &c,
                ShadingMode::Unlit,
            );
            assert!(
                fb.color == bg.color,
                "view {k}: node '{}' was called outside but covers pixels",
                scene.nodes[n].name
            );
            outside += 1;
        }
        for &n in &v.inside {
            let d = DrawList::from_objects(&scene, &subtree(n), &[]);
            let mut fb = FrameBuffer::new(96, 64).unwrap();
            let st = Rasterizer::new()
                .render(
                    &d,
                    &RasterView::from_camera(&c),
                    &RasterSettings::default(),
                    &mut fb,
                    None,
                )
                .unwrap();
            assert_eq!(
                (st.setup.outside, st.setup.clipped),
                (0, 0),
                "view {k}: node '{}' was called inside but the clipper cut it",
                scene.nodes[n].name
            );
            inside += 1;
        }
    }
    assert!(
        outside > 20 && inside > 5,
        "{outside} outside, {inside} inside"
    );
}

#[test]
fn the_field_camera_sees_few_of_many_instances() {
    let scene = instanced_field(50, 5).unwrap();
    let bounds = SceneBounds::new(&scene);
    let c = field_camera(ProjectionKind::Perspective, 16.0 / 9.0).unwrap();
    let v = FrustumCuller::new().cull(&scene, &bounds, &c.clip_from_world());
    assert!(v.objects.len() * 10 < scene.objects.len(), "{:?}", v.stats);
    assert!(
        v.stats.nodes_tested * 5 < scene.nodes.len(),
        "{:?}",
        v.stats
    );
}

/// Analytic spheres and planes hung on nodes: their world forms follow
/// the nodes (a similarity's scale on the radius, the inverse transpose on
/// a plane's normal, `set_local` moving them), a sphere under an uneven
/// scale is refused, and spheres are culled with their nodes' subtrees:
///
/// root (intersecting)
/// ├── P (inside): a sphere, turned and scaled by 2
/// ├── Q (outside, behind the eye): a sphere
/// └── R (intersecting): a sphere in view
///     └── R1 (outside, far to the right): a sphere
#[test]
fn spheres_on_nodes_move_and_are_culled_with_them() {
    let ball = |name: &str, radius: f32| Sphere {
        name: name.into(),
        center: Vec3::ZERO,
        radius,
        material: Material::default(),
    };
    let t = |x: f32, y: f32, z: f32| Mat4::from_translation(Vec3::new(x, y, z));
    let mut s = Scene::default();
    let p = s.add_node(
        Scene::ROOT,
        "P",
        t(0.0, 0.0, -20.0) * Mat4::from_rotation_y(0.7) * Mat4::from_scale(Vec3::splat(2.0)),
    );
    let sp = s.add_sphere(
        p,
        Sphere {
            center: Vec3::new(0.5, 0.0, 0.0),
            ..ball("p", 1.0)
        },
    );
    let q = s.add_node(Scene::ROOT, "Q", t(0.0, 0.0, 20.0));
    let sq = s.add_sphere(q, ball("q", 1.0));
    let r = s.add_node(Scene::ROOT, "R", t(0.0, 0.0, -30.0));
    let sr = s.add_sphere(r, ball("r", 1.0));
    let r1 = s.add_node(r, "R1", t(500.0, 0.0, 0.0));
    let sr1 = s.add_sphere(r1, ball("r1", 1.0));
    let wall = s.add_plane(
        p,
        Plane {
            name: "wall".into(),
            point: Vec3::new(0.0, 0.0, -1.0),
            normal: Vec3::Z,
            material: Material::default(),
        },
    );
    // World forms: P's sphere centre turned and doubled, radius doubled.
    let want = Vec3::new(0.0, 0.0, -20.0) + Mat4::from_rotation_y(0.7).transform_vector3(Vec3::X);
    assert!(
        s.spheres[sp].center.abs_diff_eq(want, 1e-5),
        "{}",
        s.spheres[sp].center
    );
    assert!((s.spheres[sp].radius - 2.0).abs() < 1e-5);
    let n = Mat4::from_rotation_y(0.7).transform_vector3(Vec3::Z);
    assert!(s.planes[wall].normal.abs_diff_eq(n, 1e-5));
    assert!((s.planes[wall].point - Vec3::new(0.0, 0.0, -20.0)).abs_diff_eq(n * -2.0, 1e-4));
    assert_eq!(s.spheres[sr1].center, Vec3::new(500.0, 0.0, -30.0));
    s.validate().unwrap();

    let c = unit_camera(ProjectionKind::Perspective);
    let mut bounds = SceneBounds::new(&s);
    let mut culler = FrustumCuller::new();
    let v = culler.cull(&s, &bounds, &c.clip_from_world());
    let names = |ids: &[usize]| {
        ids.iter()
            .map(|&n| s.nodes[n].name.clone())
            .collect::<Vec<_>>()
    };
    assert_eq!(names(&v.outside), ["Q", "R1"]);
    assert_eq!(names(&v.inside), ["P"]);
    assert_eq!(v.spheres, [sp, sr]);
    assert_eq!(
        (
            v.stats.nodes_tested,
            v.stats.nodes_intersecting,
            v.stats.spheres_culled
        ),
        (5, 2, 2)
    );
    // The culled draw list renders as the whole scene does.
    for shading in [ShadingMode::Phong, ShadingMode::Depth] {
        let whole = render(&DrawList::from_scene(&s), &c, shading);
        let culled = render(&v.draw_list(&s), &c, shading);
        assert!(whole.color == culled.color && whole.depth == culled.depth);
        assert!(whole.depth.iter().any(|d| d.is_finite()));
    }

    // Q moved in front of the eye: its sphere follows, and is seen.
    s.set_local(q, t(3.0, 0.0, -12.0));
    assert_eq!(s.spheres[sq].center, Vec3::new(3.0, 0.0, -12.0));
    bounds.update(&s, q);
    let v = culler.cull(&s, &bounds, &c.clip_from_world());
    assert_eq!(v.spheres, [sp, sq, sr]);

    // An uneven scale would make a sphere an ellipsoid: refused.
    s.set_local(
        r,
        t(0.0, 0.0, -30.0) * Mat4::from_scale(Vec3::new(1.0, 3.0, 1.0)),
    );
    let e = s.validate().unwrap_err().to_string();
    assert!(
        e.contains("sphere 'r' on node 'R'") && e.contains("ellipsoid"),
        "{e}"
    );

    // Uniform scales far from 1 are similarities still (their squares
    // would overflow or underflow f32).
    for k in [1e10f32, 1e-14] {
        let mut far = Scene::default();
        let a = far.add_node(Scene::ROOT, "a", Mat4::from_scale(Vec3::splat(k)));
        let b = far.add_node(a, "b", Mat4::from_scale(Vec3::splat(k)));
        let i = far.add_sphere(b, ball("far", 1.0));
        far.validate().unwrap();
        assert!((far.spheres[i].radius / (k * k) - 1.0).abs() < 1e-4);
    }
}
