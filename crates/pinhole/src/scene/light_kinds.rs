//! A built-in scene for shadows: a few shapes on a floor, lit by one light
//! of each kind (a warm directional sun, a cool spot light, a magenta-ish
//! point light), so each kind's shadow can be told apart by its colour.
//!
//! Consumed by the CLI (`--builtin lights`) and the shadow tests, which use
//! [`geometry`] with one light at a time.

use glam::Vec3;

use super::{Light, Material, Scene};
use crate::geometry::procedural::{cube, cylinder, plane, torus, uv_sphere};
use crate::math::transform::{rotation_x, rotation_y, translation};

fn matte(name: &str, color: Vec3) -> Material {
    Material {
        ambient: color,
        diffuse: color,
        specular: Vec3::splat(0.15),
        shininess: 24.0,
        ..Material::plastic(color)
    }
    .named(name)
}

/// The shapes and floor, without lights (ambient 0.08). Meshes only, so
/// both renderers see the same triangles. The floor is y = 0.
pub fn geometry() -> Scene {
    let ok = |m: crate::Result<crate::geometry::Mesh>| m.expect("valid procedural parameters");
    let mut s = Scene {
        ambient: Vec3::splat(0.08),
        background: Vec3::new(0.015, 0.018, 0.03),
        ..Scene::default()
    };
    s.add(
        "floor",
        ok(plane(8.0, 8.0, 8)),
        glam::Mat4::IDENTITY,
        matte("floor", Vec3::splat(0.7)),
    );
    s.add(
        "box",
        ok(cube(1.0)),
        translation(Vec3::new(-1.2, 0.5, -0.4)) * rotation_y(25f32.to_radians()),
        matte("box", Vec3::new(0.3, 0.45, 0.8)),
    );
    s.add(
        "ball",
        ok(uv_sphere(0.55, 48, 24)),
        translation(Vec3::new(0.7, 0.55, 0.6)),
        matte("ball", Vec3::new(0.8, 0.25, 0.2)),
    );
    s.add(
        "ring",
        ok(torus(0.5, 0.14, 48, 16)),
        translation(Vec3::new(0.9, 0.64, -1.3)) * rotation_x(90f32.to_radians()),
        matte("ring", Vec3::new(0.85, 0.7, 0.3)),
    );
    s.add(
        "post",
        ok(cylinder(0.18, 1.6, 32)),
        translation(Vec3::new(-0.2, 0.8, 1.3)),
        matte("post", Vec3::new(0.85, 0.85, 0.8)),
    );
    // Frame the shapes; the floor runs out of the picture.
    s.focus = Some(crate::geometry::Aabb {
        min: Vec3::new(-1.9, 0.0, -1.9),
        max: Vec3::new(1.6, 1.6, 1.7),
    });
    s
}

/// The directional light of [`scene`]: a low warm sun from the left.
pub fn sun() -> Light {
    Light::directional(Vec3::new(0.8, -0.7, -0.35), Vec3::new(0.55, 0.45, 0.3))
}

/// The spot light of [`scene`]: from above right, aimed at the shapes.
pub fn spot() -> Light {
    Light::spot(
        Vec3::new(2.6, 4.2, 2.2),
        Vec3::new(-0.6, -1.0, -0.55),
        30f32.to_radians(),
        2.0,
        Vec3::new(0.3, 0.45, 0.6),
    )
}

/// The point light of [`scene`]: low among the shapes, behind them.
pub fn point() -> Light {
    Light::point(Vec3::new(0.0, 2.0, -2.6), Vec3::new(0.6, 0.3, 0.5))
        .with_attenuation([1.0, 0.05, 0.02])
}

/// The shapes under a sun, a spot light and a point light.
pub fn scene() -> Scene {
    let mut s = geometry();
    s.lights = vec![sun(), spot(), point()];
    s
}
