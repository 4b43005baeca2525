//! Rooms open on one side (the Cornell box): found from the scene's
//! triangles so that automatic framing looks in through the opening.
//!
//! Consumed by [`super::camera::CameraSpec::resolve`]. A face of the
//! scene's bounding box counts as a wall when triangles lying within 2 %
//! of the box's extent from its plane, and facing along its axis, cover at
//! least half its area; the scene is a room open on one side when five
//! faces are walls and the sixth is less than a quarter covered (the water of
//! the Water box reaches its open side), not along `up`.

use glam::Vec3;

use super::Scene;

/// The six axis directions, in the order the faces are tested.
const AXES: [Vec3; 6] = [
    Vec3::X,
    Vec3::NEG_X,
    Vec3::Y,
    Vec3::NEG_Y,
    Vec3::Z,
    Vec3::NEG_Z,
];

/// How much of each face of the scene's bounding box its triangles cover
/// (a fraction of the face's area, capped at 1), in the order of `AXES`.
pub fn face_cover(scene: &Scene) -> [f32; 6] {
    let b = scene.bounds();
    let extent = b.max - b.min;
    let eps = 0.02 * extent.max_element();
    let mut area = [0.0f32; 6];
    for o in &scene.objects {
        let m = &o.world_from_object;
        for tri in &o.mesh.triangles {
            let [p, q, r] = tri.map(|v| m.transform_point3(o.mesh.positions[v as usize]));
            let cross = (q - p).cross(r - p);
            let a = 0.5 * cross.length();
            if a.is_nan() || a <= 0.0 {
                continue;
            }
            let n = cross / (2.0 * a);
            let c = (p + q + r) / 3.0;
            for (k, axis) in AXES.iter().enumerate() {
                let plane = if axis.max_element() > 0.0 {
                    b.max
                } else {
                    b.min
                };
                let on = (c - plane).dot(*axis).abs() < eps;
                if on && n.dot(*axis).abs() > 0.9 {
                    area[k] += a;
                }
            }
        }
    }
    std::array::from_fn(|k| {
        let a = AXES[k].abs();
        // The face's area: the product of the two other extents.
        let face = (extent.x * extent.y * extent.z) / extent.dot(a).max(f32::MIN_POSITIVE);
        if face > 0.0 {
            (area[k] / face).min(1.0)
        } else {
            0.0
        }
    })
}

/// The outward direction of the one open side of a room (`None` when the
/// scene is not a room open on one side), `up` the camera's up.
pub fn open_side(scene: &Scene, up: Vec3) -> Option<Vec3> {
    if scene.objects.is_empty() {
        return None;
    }
    let cover = face_cover(scene);
    let walls = cover.iter().filter(|&&c| c >= 0.5).count();
    let open: Vec<usize> = (0..6).filter(|&k| cover[k] < 0.25).collect();
    if walls != 5 || open.len() != 1 {
        return None;
    }
    let side = AXES[open[0]];
    // Looking in along up (a box open at the top) is not the room view.
    (side.dot(up.normalize_or(Vec3::Y)).abs() < 0.9).then_some(side)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Material;
    use glam::Mat4;

    /// A unit box of quads, without the faces listed as open.
    fn boxed(open: &[usize]) -> Scene {
        let mut mesh = crate::geometry::procedural::cube(2.0).unwrap();
        let keep: Vec<[u32; 3]> = mesh
            .triangles
            .iter()
            .copied()
            .filter(|t| {
                let [a, b, c] = t.map(|v| mesh.positions[v as usize]);
                let n = (b - a).cross(c - a).normalize();
                !open.iter().any(|&k| n.dot(AXES[k]) > 0.9)
            })
            .collect();
        mesh.triangles = keep;
        let mut s = Scene::default();
        s.add("box", mesh, Mat4::IDENTITY, Material::default());
        s
    }

    #[test]
    fn a_box_open_at_the_front_is_seen_from_the_front() {
        assert_eq!(open_side(&boxed(&[4]), Vec3::Y), Some(Vec3::Z));
        assert_eq!(open_side(&boxed(&[1]), Vec3::Y), Some(Vec3::NEG_X));
    }

    #[test]
    fn closed_boxes_two_openings_and_open_tops_are_not_rooms() {
        assert_eq!(open_side(&boxed(&[]), Vec3::Y), None);
        assert_eq!(open_side(&boxed(&[4, 5]), Vec3::Y), None);
        assert_eq!(open_side(&boxed(&[2]), Vec3::Y), None);
    }
}
