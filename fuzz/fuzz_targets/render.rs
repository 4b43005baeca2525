//! Structure-aware: a small scene described by the input (meshes with any
//! coordinates, including huge and tiny ones, points, lines, spheres,
//! materials, lights, a camera and the settings that choose algorithms),
//! rendered into a tiny image by both renderers. Errors are fine; a panic
//! past the loaders is what this target is for.
#![no_main]
use std::sync::Arc;

use arbitrary::Arbitrary;
use glam::{Mat4, Vec3};
use libfuzzer_sys::fuzz_target;
use pinhole::geometry::Mesh;
use pinhole::render::settings::{Value, SETTINGS};
use pinhole::scene::{Light, PrimitiveKind, PrimitiveMesh, Sphere};
use pinhole::{CameraSpec, Material, RenderOptions, Renderer, Scene};

#[derive(Arbitrary, Debug)]
struct Input {
    meshes: Vec<MeshIn>,
    points: Vec<[i8; 3]>,
    lines: Vec<([i8; 3], [i8; 3])>,
    sphere: Option<([i8; 3], u8)>,
    lights: Vec<([i8; 3], bool)>,
    eye: Option<[i8; 3]>,
    target: Option<[i8; 3]>,
    fov: u8,
    /// (index into the settings table, a word or number as text).
    settings: Vec<(u8, u8)>,
    width: u8,
    height: u8,
}

#[derive(Arbitrary, Debug)]
struct MeshIn {
    positions: Vec<[i8; 3]>,
    scale: i8,
    triangles: Vec<[u8; 3]>,
    translate: [i8; 3],
    opacity: u8,
    reflect: u8,
    shininess: u8,
}

/// A coordinate with a wide range of magnitudes: `v · 2^scale`.
fn coord(p: [i8; 3], scale: i8) -> Vec3 {
    Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32) * 2f32.powi((scale / 8) as i32)
}

fuzz_target!(|input: Input| {
    let mut scene = Scene::default();
    for (k, m) in input.meshes.iter().take(4).enumerate() {
        let n = m.positions.len().min(64);
        if n < 3 {
            continue;
        }
        let mesh = Mesh {
            positions: m.positions[..n]
                .iter()
                .map(|&p| coord(p, m.scale))
                .collect(),
            triangles: m
                .triangles
                .iter()
                .take(128)
                .map(|t| t.map(|i| u32::from(i) % n as u32))
                .collect(),
            ..Mesh::default()
        };
        let mut mesh = mesh;
        if mesh.validate("fuzz mesh").is_err() || mesh.triangles.is_empty() {
            continue;
        }
        let node = scene.add_node(
            Scene::ROOT,
            &format!("n{k}"),
            Mat4::from_translation(coord(m.translate, 0)),
        );
        let mut material = Material::default();
        material.opacity = f32::from(m.opacity) / 255.0;
        material.reflectivity = Vec3::splat(f32::from(m.reflect) / 255.0);
        material.shininess = f32::from(m.shininess);
        scene.add_instance(node, &format!("m{k}"), Arc::new(mesh), vec![material]);
    }
    let mut positions = Vec::new();
    let mut points = Vec::new();
    for p in input.points.iter().take(64) {
        points.push(positions.len() as u32);
        positions.push(coord(*p, 0));
    }
    if !points.is_empty() {
        let mesh = PrimitiveMesh {
            kind: PrimitiveKind::Points,
            positions: positions.clone(),
            colors: Vec::new(),
            indices: points,
        };
        scene.add_primitives(Scene::ROOT, "points", Arc::new(mesh), Vec3::ONE, Vec3::ZERO);
    }
    let mut line_positions = Vec::new();
    for (a, b) in input.lines.iter().take(64) {
        line_positions.push(coord(*a, 0));
        line_positions.push(coord(*b, 0));
    }
    if !line_positions.is_empty() {
        let mesh = PrimitiveMesh {
            kind: PrimitiveKind::Lines,
            indices: (0..line_positions.len() as u32).collect(),
            positions: line_positions,
            colors: Vec::new(),
        };
        scene.add_primitives(Scene::ROOT, "lines", Arc::new(mesh), Vec3::ONE, Vec3::ZERO);
    }
    if let Some((c, r)) = input.sphere {
        scene.add_sphere(
            Scene::ROOT,
            Sphere {
                name: "sphere".into(),
                center: coord(c, 0),
                radius: f32::from(r) / 16.0,
                material: Material::default(),
            },
        );
    }
    for (p, directional) in input.lights.iter().take(3) {
        let v = coord(*p, 0);
        scene.lights.push(if *directional {
            Light::directional(v, Vec3::ONE)
        } else {
            Light::point(v, Vec3::ONE)
        });
    }
    let mut options = RenderOptions::default();
    for (i, w) in input.settings.iter().take(6) {
        let s = &SETTINGS[usize::from(*i) % SETTINGS.len()];
        // Skip what would make a tiny fuzz render slow or write files.
        if matches!(
            s.name,
            "threads" | "samples" | "area_light_samples" | "texture" | "shadow_map_size"
        ) {
            continue;
        }
        let words = s.kind.words();
        let value = if words.is_empty() {
            Value::Int(i64::from(*w % 8))
        } else {
            Value::Text(words[usize::from(*w) % words.len()].to_string())
        };
        let _ = s.apply(&mut options, &value);
    }
    options.threads = Some(1);
    let (w, h) = (
        u32::from(input.width % 24) + 1,
        u32::from(input.height % 24) + 1,
    );
    let spec = CameraSpec {
        eye: input.eye.map(|p| coord(p, 0)),
        target: input.target.map(|p| coord(p, 0)),
        fov_degrees: 10.0 + f32::from(input.fov % 160),
        ..CameraSpec::default()
    };
    let Ok(camera) = spec.resolve(&scene, w as f32 / h as f32) else {
        return;
    };
    for renderer in [Renderer::Raster, Renderer::Trace] {
        options.renderer = renderer;
        let _ = pinhole::render(&scene, &camera, w, h, &options, None);
    }
});
