//! The ray tracer's two-level structure (per-mesh structures under an
//! instance BVH) against the flat one, and moving a node: refit equals a
//! fresh build of the moved scene, and no mesh structure is built again.

use glam::{Mat4, Vec3};
use pinhole::camera::ProjectionKind;
use pinhole::frame::FrameBuffer;
use pinhole::scene::field::{field_camera, instanced_field};
use pinhole::scene::{DrawList, Material, Scene, Sphere};
use pinhole::trace::accel::instance::{InstanceAccel, Levels};
use pinhole::trace::accel::AccelKind;
use pinhole::trace::{TraceScene, TraceSettings, Tracer};

const SIZE: (u32, u32) = (120, 68);

fn scene() -> Scene {
    let mut s = instanced_field(9, 3).unwrap();
    s.spheres.push(Sphere {
        name: "mirror ball".into(),
        center: Vec3::new(7.0, 2.5, 7.0),
        radius: 1.2,
        material: Material {
            reflectivity: Vec3::splat(0.6),
            ..Material::default()
        },
    });
    s
}

fn trace(ts: &TraceScene<'_>, kind: ProjectionKind) -> FrameBuffer {
    let cam = field_camera(kind, SIZE.0 as f32 / SIZE.1 as f32).unwrap();
    let mut fb = FrameBuffer::new(SIZE.0, SIZE.1).unwrap();
    Tracer::new(ts, &cam, TraceSettings::default())
        .unwrap()
        .render(&mut fb, None);
    fb
}

/// The share of pixels whose 8-bit sRGB values are identical.
fn same_share(a: &FrameBuffer, b: &FrameBuffer) -> f64 {
    let (a, b) = (pinhole::output::to_srgb8(a), pinhole::output::to_srgb8(b));
    let same = a.chunks(3).zip(b.chunks(3)).filter(|(x, y)| x == y).count();
    same as f64 / (a.len() / 3) as f64
}

#[test]
fn two_levels_give_the_flat_image() {
    let s = scene();
    let draw = DrawList::from_scene(&s);
    for kind in [ProjectionKind::Perspective, ProjectionKind::Orthographic] {
        let flat = TraceScene::with_levels(&s, &draw, AccelKind::Bvh, Levels::One).unwrap();
        assert!(flat.report().instances.is_none());
        let two = TraceScene::with_levels(&s, &draw, AccelKind::Bvh, Levels::Two).unwrap();
        let st = two.report().instances.expect("two levels");
        assert_eq!((st.meshes, st.instances), (4, 81 + 9));
        let (a, b) = (trace(&flat, kind), trace(&two, kind));
        // Object-space hits may move by an ulp, which can flip a shadow ray
        // or a rounding of the 8-bit value here and there.
        let share = same_share(&a, &b);
        assert!(share >= 0.999, "{kind:?}: {share} of pixels identical");
    }
    // Another per-mesh kind under the instance BVH.
    let kd = TraceScene::with_levels(&s, &draw, AccelKind::Kdtree, Levels::Two).unwrap();
    let flat = TraceScene::with_levels(&s, &draw, AccelKind::Bvh, Levels::One).unwrap();
    let share = same_share(
        &trace(&kd, ProjectionKind::Perspective),
        &trace(&flat, ProjectionKind::Perspective),
    );
    assert!(share >= 0.999, "kd-tree meshes: {share}");
}

#[test]
fn auto_takes_two_levels_only_for_instanced_meshes() {
    let d = pinhole::scene::default::scene();
    let draw = DrawList::from_scene(&d);
    let ts = TraceScene::with_levels(&d, &draw, AccelKind::Bvh, Levels::Auto).unwrap();
    assert!(
        ts.report().instances.is_none(),
        "the default scene shares no mesh"
    );
    let s = scene();
    let draw = DrawList::from_scene(&s);
    let ts = TraceScene::with_levels(&s, &draw, AccelKind::Bvh, Levels::Auto).unwrap();
    assert!(ts.report().instances.is_some());
}

#[test]
fn a_moved_node_is_refitted_not_rebuilt() {
    let mut s = scene();
    let mut inst = InstanceAccel::build(&s, AccelKind::Bvh).unwrap();
    assert_eq!(inst.mesh_builds(), 4);
    // Move one block (a subtree of ten objects) and turn one shape.
    let field = s.nodes[0].children[0];
    let block = s.nodes[field].children[4];
    let moved = Mat4::from_translation(Vec3::new(1.0, 0.5, -2.0)) * s.nodes[block].local;
    s.set_local(block, moved);
    let shape = s.nodes[block].children[3];
    let turned = s.nodes[shape].local * Mat4::from_rotation_z(0.4);
    s.set_local(shape, turned);

    let draw = DrawList::from_scene(&s);
    inst.refit(&s).unwrap();
    assert_eq!(inst.mesh_builds(), 4, "refit built a mesh structure");
    assert_eq!(inst.stats().top_refits, 1);
    let refitted = TraceScene::from_instances(&s, &draw, inst).unwrap();
    let fresh = TraceScene::with_levels(&s, &draw, AccelKind::Bvh, Levels::Two).unwrap();
    let flat = TraceScene::with_levels(&s, &draw, AccelKind::Bvh, Levels::One).unwrap();
    let kind = ProjectionKind::Perspective;
    let (a, b) = (trace(&refitted, kind), trace(&fresh, kind));
    assert!(
        a.color == b.color && a.depth == b.depth,
        "refit differs from a fresh build"
    );
    assert!(same_share(&a, &trace(&flat, kind)) >= 0.999);
    // The move is visible: the image is not the unmoved one.
    let unmoved = scene();
    let draw0 = DrawList::from_scene(&unmoved);
    let before = TraceScene::with_levels(&unmoved, &draw0, AccelKind::Bvh, Levels::Two).unwrap();
    assert!(same_share(&a, &trace(&before, kind)) < 0.99);

    // A top-level rebuild also keeps the meshes and gives the same image.
    let mut inst = refitted.into_instances().unwrap();
    inst.rebuild_top(&s).unwrap();
    assert_eq!((inst.mesh_builds(), inst.stats().top_builds), (4, 2));
    let rebuilt = TraceScene::from_instances(&s, &draw, inst).unwrap();
    let c = trace(&rebuilt, kind);
    assert!(a.color == c.color, "top rebuild differs");

    // A culled draw list does not fit the structure's triangle numbering.
    let part = DrawList::from_objects(&s, &[0, 1], &[0]);
    let inst = InstanceAccel::build(&s, AccelKind::Bvh).unwrap();
    assert!(TraceScene::from_instances(&s, &part, inst).is_err());
}
