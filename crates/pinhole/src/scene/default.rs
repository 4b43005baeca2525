//! The built-in default scene: procedural shapes on a floor under three
//! lights (a warm key point light, a cool directional fill, a spot light),
//! chosen to show flat vs smooth shading, highlights, attenuation and depth.
//!
//! The scene is a scene file, `default.toml` (see [`super::file`]), compiled
//! into the library; `pinhole scene --print-default` prints it. Consumed by
//! the CLI when no model is given.

use glam::Vec3;

use super::{Light, Material, Scene};
use crate::geometry::procedural::{cylinder, plane, torus, uv_sphere};
use crate::math::transform::{rotation_x, translation};

fn material(name: &str, color: Vec3, specular: f32, shininess: f32) -> Material {
    Material {
        ambient: color,
        diffuse: color,
        specular: Vec3::splat(specular),
        shininess,
        ..Material::plastic(color)
    }
    .named(name)
}

/// Builds the default scene (the parsed [`super::file::DEFAULT_SCENE`]).
/// Units are metres; the floor is y = 0.
pub fn scene() -> Scene {
    super::file::default_scene_file().scene
}

/// The notes' "teapot in a stadium" (Acceleration Techniques, Grids): a
/// dense little model (a finely tessellated ball and ring, ~100k triangles,
/// two units across) in the middle of a huge sparse one (a stadium: a floor
/// 240 units wide and a ring wall of radius 100, a few hundred triangles).
/// A uniform grid sized to the stadium puts the whole "teapot" in a cell or
/// two; adaptive structures subdivide around it.
pub fn teapot_in_stadium() -> Scene {
    let ok = |m: crate::Result<crate::geometry::Mesh>| m.expect("valid procedural parameters");
    let mut s = Scene::default();
    s.add(
        "teapot body",
        ok(uv_sphere(0.6, 256, 128)),
        translation(Vec3::new(0.0, 0.6, 0.0)),
        material("porcelain", Vec3::new(0.85, 0.85, 0.8), 0.5, 64.0),
    );
    s.add(
        "teapot handle",
        ok(torus(0.55, 0.12, 256, 64)),
        translation(Vec3::new(0.0, 0.6, 0.0)) * rotation_x(90f32.to_radians()),
        material("porcelain", Vec3::new(0.85, 0.85, 0.8), 0.5, 64.0),
    );
    s.add(
        "pitch",
        ok(plane(240.0, 240.0, 4)),
        glam::Mat4::IDENTITY,
        material("grass", Vec3::new(0.2, 0.5, 0.2), 0.0, 1.0),
    );
    s.add(
        "stands",
        ok(cylinder(100.0, 30.0, 64)),
        translation(Vec3::new(0.0, 15.0, 0.0)),
        material("concrete", Vec3::new(0.6, 0.6, 0.6), 0.0, 1.0),
    );
    s.lights
        .push(Light::directional(Vec3::new(-0.3, -1.0, -0.2), Vec3::ONE));
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    /// The default scene as it was written in code before it became a file:
    /// the oracle of the port (the parsed file must equal it bit for bit).
    #[cfg(test)]
    pub(crate) fn scene_in_code() -> Scene {
        use crate::geometry::procedural::{cone, cube};
        use crate::math::transform::{rotation_y, scaling};
        // The procedural shapes are given valid parameters here, so they cannot fail.
        let ok = |m: crate::Result<crate::geometry::Mesh>| m.expect("valid procedural parameters");
        let mut s = Scene {
            ambient: Vec3::splat(0.12),
            background: Vec3::new(0.015, 0.018, 0.03),
            ..Scene::default()
        };
        s.add(
            "floor",
            ok(plane(7.0, 7.0, 16)),
            glam::Mat4::IDENTITY,
            material("floor", Vec3::new(0.42, 0.42, 0.4), 0.1, 8.0),
        );
        s.add(
            "sphere",
            ok(uv_sphere(0.75, 64, 32)),
            translation(Vec3::new(-1.1, 0.75, 0.2)),
            material("red plastic", Vec3::new(0.75, 0.12, 0.1), 0.6, 64.0),
        );
        s.add(
            "torus",
            ok(torus(0.55, 0.2, 64, 32)),
            translation(Vec3::new(0.9, 0.75, 0.6)) * rotation_x(70f32.to_radians()),
            material("gold", Vec3::new(0.8, 0.6, 0.2), 0.8, 96.0),
        );
        s.add(
            "cube",
            ok(cube(0.9)),
            translation(Vec3::new(0.55, 0.45, -1.1)) * rotation_y(30f32.to_radians()),
            material("blue", Vec3::new(0.15, 0.3, 0.75), 0.3, 24.0),
        );
        s.add(
            "cone",
            ok(cone(0.45, 1.2, 48)),
            translation(Vec3::new(-0.6, 0.6, -1.5)),
            material("green", Vec3::new(0.2, 0.6, 0.25), 0.4, 32.0),
        );
        s.add(
            "pillar",
            ok(cylinder(0.25, 1.6, 48)),
            translation(Vec3::new(2.0, 0.8, -0.9)) * scaling(Vec3::new(1.0, 1.0, 1.0)),
            material("ivory", Vec3::new(0.85, 0.82, 0.75), 0.5, 48.0),
        );
        // A mirror standing behind the shapes and a glass ball in front: the ray
        // tracer reflects and refracts through them; the rasterizer (until
        // transparency) shows a dark glossy slab and ball.
        s.add(
            "mirror",
            ok(cube(1.0)),
            translation(Vec3::new(-0.4, 0.85, -2.45))
                * rotation_y(12f32.to_radians())
                * scaling(Vec3::new(2.8, 1.7, 0.06)),
            Material {
                reflectivity: Vec3::splat(0.85),
                ..material("mirror", Vec3::new(0.05, 0.055, 0.06), 0.5, 200.0)
            },
        );
        s.spheres.push(crate::scene::Sphere {
            name: "glass ball".into(),
            center: Vec3::new(0.05, 0.42, 1.5),
            radius: 0.42,
            material: Material {
                opacity: 0.08,
                ior: 1.5,
                reflectivity: Vec3::splat(0.06),
                ..material("glass", Vec3::new(0.03, 0.035, 0.04), 0.9, 240.0)
            },
        });
        s.lights = vec![
            Light::point(Vec3::new(-3.0, 5.0, 4.0), Vec3::new(1.0, 0.92, 0.8))
                .with_attenuation([1.0, 0.02, 0.004]),
            Light::directional(Vec3::new(1.0, -0.6, -0.3), Vec3::new(0.18, 0.22, 0.32)),
            Light::spot(
                Vec3::new(3.0, 4.5, 2.5),
                Vec3::new(-0.55, -1.0, -0.5),
                24f32.to_radians(),
                8.0,
                Vec3::new(0.45, 0.45, 0.55),
            ),
        ];
        // Frame the shapes; the floor runs out of the picture.
        s.focus = Some(crate::geometry::Aabb {
            min: Vec3::new(-1.9, 0.0, -2.5),
            max: Vec3::new(2.3, 1.7, 1.9),
        });
        s
    }

    #[test]
    fn the_parsed_file_is_the_scene_that_was_written_in_code() {
        let parsed = super::scene();
        let code = scene_in_code();
        // Debug prints every f32 in its shortest round-trip form, so equal
        // text is equal bits (meshes, matrices, materials, lights).
        assert_eq!(format!("{parsed:?}"), format!("{code:?}"));
        assert_eq!(parsed.objects.len(), 7);
        assert_eq!(parsed.nodes.len(), 8);
        for (a, b) in parsed.objects.iter().zip(&code.objects) {
            assert_eq!(
                a.world_from_object.to_cols_array().map(f32::to_bits),
                b.world_from_object.to_cols_array().map(f32::to_bits),
                "{}",
                a.name
            );
        }
    }
}
