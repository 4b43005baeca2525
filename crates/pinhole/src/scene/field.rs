//! A field of instanced shapes in a hierarchy of blocks: the benchmark and
//! demo scene of view frustum culling and two-level ray tracing.
//!
//! Produced procedurally; consumed by `pinhole bench cull`, the built-in
//! scene name `field` and the culling tests. `n × n` instances of three
//! shared meshes (a torus, a sphere and a cone; instancing: one
//! `Arc<Mesh>` each) stand 3 units apart, grouped in blocks of
//! `block × block` under one node per block (with the block's floor tile,
//! a fourth shared mesh), the blocks under a `field` node: root → field →
//! block → instance node → object. Each
//! instance turns and scales a little (a hash of its position).
//! [`field_camera`] looks down on a corner and sees a handful of them.

use std::sync::Arc;

use glam::{Mat4, Vec3};

use super::{Light, Material, Scene};
use crate::camera::{Camera, ProjectionKind};
use crate::error::Result;
use crate::geometry::procedural::{cone, plane, torus, uv_sphere};

/// Spacing of the instances, in scene units.
pub const SPACING: f32 = 3.0;

/// The field: `n × n` instances in blocks of `block × block` (the last
/// block of a row may be smaller). Errors only for `n` or `block` zero or
/// `n` above 1000.
pub fn instanced_field(n: usize, block: usize) -> Result<Scene> {
    if n == 0 || block == 0 || n > 1000 {
        return Err(crate::Error::invalid(format!(
            "a field of {n}x{n} instances in blocks of {block}: both must be at least 1, n at most 1000"
        )));
    }
    let meshes = [
        Arc::new(torus(0.9, 0.35, 72, 36)?),
        Arc::new(uv_sphere(1.0, 64, 32)?),
        Arc::new(cone(0.9, 2.0, 128)?),
    ];
    let materials = [
        Material {
            name: "copper".into(),
            diffuse: Vec3::new(0.8, 0.4, 0.2),
            ambient: Vec3::new(0.8, 0.4, 0.2),
            specular: Vec3::splat(0.6),
            shininess: 60.0,
            ..Material::default()
        },
        Material {
            name: "teal".into(),
            diffuse: Vec3::new(0.15, 0.55, 0.6),
            ambient: Vec3::new(0.15, 0.55, 0.6),
            specular: Vec3::splat(0.4),
            shininess: 30.0,
            ..Material::default()
        },
        Material {
            name: "cream".into(),
            diffuse: Vec3::new(0.85, 0.8, 0.65),
            ambient: Vec3::new(0.85, 0.8, 0.65),
            specular: Vec3::splat(0.2),
            shininess: 12.0,
            ..Material::default()
        },
    ];
    let mut s = Scene {
        ambient: Vec3::splat(0.12),
        background: Vec3::new(0.55, 0.65, 0.8),
        ..Scene::default()
    };
    let field = s.add_node(Scene::ROOT, "field", Mat4::IDENTITY);
    // The floor is a tile per block (instanced too), not an infinite
    // plane: it is culled with its block, and the rasterizer's stand-in
    // for a plane (a square thousands of radii wide) would lose depth
    // precision over a scene this large.
    let side = block as f32 * SPACING;
    let tile = Arc::new(plane(side, side, 4)?);
    let floor = Material {
        name: "floor".into(),
        diffuse: Vec3::splat(0.45),
        ambient: Vec3::splat(0.45),
        specular: Vec3::ZERO,
        ..Material::default()
    };
    let blocks = n.div_ceil(block);
    for by in 0..blocks {
        for bx in 0..blocks {
            let origin = Vec3::new(bx as f32, 0.0, by as f32) * (block as f32 * SPACING);
            let b = s.add_node(
                field,
                &format!("block {bx},{by}"),
                Mat4::from_translation(origin),
            );
            let centre = Vec3::new(0.5 * side - 0.5 * SPACING, 0.0, 0.5 * side - 0.5 * SPACING);
            let t = s.add_node(b, "floor", Mat4::from_translation(centre));
            s.add_instance(t, "floor", tile.clone(), vec![floor.clone()]);
            for j in 0..block.min(n - by * block) {
                for i in 0..block.min(n - bx * block) {
                    let (gx, gy) = (bx * block + i, by * block + j);
                    let h = hash(gx as u32, gy as u32);
                    let kind = (gx + 2 * gy) % 3;
                    let scale = 0.8 + 0.4 * (h & 0xff) as f32 / 255.0;
                    let turn = (h >> 8 & 0xff) as f32 / 255.0 * std::f32::consts::TAU;
                    // Torus stands up on its rim; sphere and cone (both centred, 2 high) rest on the floor.
                    let lift = match kind {
                        0 => {
                            Mat4::from_translation(Vec3::Y * 1.25)
                                * Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2)
                        }
                        _ => Mat4::from_translation(Vec3::Y),
                    };
                    let local =
                        Mat4::from_translation(Vec3::new(i as f32, 0.0, j as f32) * SPACING)
                            * Mat4::from_rotation_y(turn)
                            * Mat4::from_scale(Vec3::splat(scale))
                            * lift;
                    let node = s.add_node(b, &format!("shape {gx},{gy}"), local);
                    s.add_instance(
                        node,
                        &format!("shape {gx},{gy}"),
                        meshes[kind].clone(),
                        vec![materials[(kind + (h >> 16) as usize) % 3].clone()],
                    );
                }
            }
        }
    }
    s.lights.push(Light::directional(
        Vec3::new(-0.4, -1.0, -0.3),
        Vec3::new(0.9, 0.85, 0.75),
    ));
    let extent = n as f32 * SPACING;
    s.lights.push(Light::point(
        Vec3::new(0.2 * extent, 0.3 * extent + 10.0, 0.1 * extent),
        Vec3::new(0.25, 0.3, 0.4),
    ));
    Ok(s)
}

/// A camera over a corner of the field (`aspect` = width / height):
/// looking down at the first few rows, so most instances lie outside the
/// view volume.
pub fn field_camera(kind: ProjectionKind, aspect: f32) -> Result<Camera> {
    Camera::from_parts(
        Vec3::new(-3.0, 12.0, -3.0),
        Vec3::new(4.5, 0.0, 4.5),
        Vec3::Y,
        kind,
        45f32.to_radians(),
        aspect,
        0.5,
        30.0,
    )
}

fn hash(x: u32, y: u32) -> u32 {
    let mut h = x.wrapping_mul(0x8da6_b343) ^ y.wrapping_mul(0xd816_3841);
    h ^= h >> 15;
    h = h.wrapping_mul(0x2c1b_3c6d);
    h ^ (h >> 12)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn field_has_the_announced_hierarchy_and_shares_three_meshes() {
        let s = instanced_field(7, 3).unwrap();
        // 49 shapes and 9 floor tiles.
        assert_eq!(s.objects.len(), 49 + 9);
        // root, field, 3×3 blocks with a floor node each, 49 shape nodes.
        assert_eq!(s.nodes.len(), 2 + 9 * 2 + 49);
        let mut ptrs: Vec<_> = s.objects.iter().map(|o| Arc::as_ptr(&o.mesh)).collect();
        ptrs.sort();
        ptrs.dedup();
        assert_eq!(ptrs.len(), 4);
        assert!(instanced_field(0, 3).is_err());
        // Everything stands on the floor (y ≥ 0) within the field.
        let b = s.bounds();
        assert!(b.min.y >= -1e-4 && b.max.x <= 9.0 * SPACING, "{b:?}");
    }
}
