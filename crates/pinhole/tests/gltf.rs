//! The glTF 2.0 loader: the Khronos sample models in `../shared/assets/gltf`
//! (skipped, saying so, where absent), small files generated here for every
//! primitive mode, material, light and camera feature, and malformed files
//! derived from a valid one, each of which must be a clear error, never a
//! panic.

mod common;

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use base64::Engine as _;
use glam::{Mat4, Vec2, Vec3};
use pinhole::camera::Projection;
use pinhole::scene::load::gltf::{self, GltfScene};
use pinhole::scene::load::load_scene;
use pinhole::scene::{AlphaMode, Filter, LightKind, Scene, Wrap};
use pinhole::Error;
use serde_json::{json, Value};

// ---------------------------------------------------------------------------
// Helpers

fn temp_dir() -> PathBuf {
    static NEXT: AtomicUsize = AtomicUsize::new(0);
    let dir = std::env::temp_dir()
        .join(format!("pinhole-gltf-{}", std::process::id()))
        .join(NEXT.fetch_add(1, Ordering::Relaxed).to_string());
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

fn assets() -> Option<PathBuf> {
    let dir = common::assets_dir().join("gltf");
    (!common::absent(&dir)).then_some(dir)
}

#[test]
fn assets_present() {
    common::check_assets_present(common::ASSETS);
}

/// The sample model `name` in `variant` ("glTF", "glTF-Binary",
/// "glTF-Embedded"), or `None` (printing why) when it is missing.
fn sample(name: &str, variant: &str) -> Option<PathBuf> {
    let ext = if variant == "glTF-Binary" {
        "glb"
    } else {
        "gltf"
    };
    let path = assets()?
        .join(name)
        .join(variant)
        .join(format!("{name}.{ext}"));
    (!common::absent(&path)).then_some(path)
}

fn f32_bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

fn u16_bytes(v: &[u16]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// A minimal valid glTF document for one primitive: positions (and, when
/// given, uvs and u16 indices) in one buffer, which the caller places.
/// Returns the JSON (buffer 0 without a uri) and the buffer's bytes.
fn document(
    positions: &[[f32; 3]],
    uvs: Option<&[[f32; 2]]>,
    indices: Option<&[u16]>,
    mode: u32,
) -> (Value, Vec<u8>) {
    let mut bin = f32_bytes(&positions.concat());
    let (min, max) = positions.iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(a, b), p| (a.min(Vec3::from(*p)), b.max(Vec3::from(*p))),
    );
    let mut views = vec![json!({"buffer": 0, "byteOffset": 0, "byteLength": bin.len()})];
    let mut accessors = vec![json!({
        "bufferView": 0, "componentType": 5126, "count": positions.len(), "type": "VEC3",
        "min": min.to_array(), "max": max.to_array()
    })];
    let mut attributes = json!({"POSITION": 0});
    if let Some(uvs) = uvs {
        let offset = bin.len();
        bin.extend(f32_bytes(&uvs.concat()));
        views.push(json!({"buffer": 0, "byteOffset": offset, "byteLength": uvs.len() * 8}));
        accessors.push(json!({"bufferView": views.len() - 1, "componentType": 5126, "count": uvs.len(), "type": "VEC2"}));
        attributes["TEXCOORD_0"] = json!(accessors.len() - 1);
    }
    let mut primitive = json!({"attributes": attributes, "mode": mode, "material": 0});
    if let Some(ix) = indices {
        let offset = bin.len();
        bin.extend(u16_bytes(ix));
        views.push(json!({"buffer": 0, "byteOffset": offset, "byteLength": ix.len() * 2}));
        accessors.push(json!({"bufferView": views.len() - 1, "componentType": 5123, "count": ix.len(), "type": "SCALAR"}));
        primitive["indices"] = json!(accessors.len() - 1);
    }
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let doc = json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "name": "quad"}],
        "meshes": [{"primitives": [primitive]}],
        "materials": [{"name": "m", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.4, 0.2, 1.0], "metallicFactor": 0.0}}],
        "buffers": [{"byteLength": bin.len()}],
        "bufferViews": views,
        "accessors": accessors,
    });
    (doc, bin)
}

/// A unit quad in z = 0 as two indexed triangles, with uvs.
fn quad() -> (Value, Vec<u8>) {
    document(
        &[
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ],
        Some(&[[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]]),
        Some(&[0, 1, 2, 0, 2, 3]),
        4,
    )
}

/// `doc` with its buffer embedded as a base64 data URI.
fn embedded(mut doc: Value, bin: &[u8]) -> Vec<u8> {
    let b64 = base64::engine::general_purpose::STANDARD.encode(bin);
    doc["buffers"][0]["uri"] = json!(format!("data:application/octet-stream;base64,{b64}"));
    serde_json::to_vec(&doc).unwrap()
}

/// `doc` and `bin` as a GLB container.
fn glb(doc: &Value, bin: &[u8]) -> Vec<u8> {
    let mut json = serde_json::to_vec(doc).unwrap();
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::new();
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((json.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(json);
    out.extend((bin.len() as u32).to_le_bytes());
    out.extend(b"BIN\0");
    out.extend(bin);
    out
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    fs::write(&p, bytes).unwrap();
    p
}

/// Loads `doc` (buffer embedded) from a fresh folder.
fn load_doc(doc: Value, bin: &[u8]) -> pinhole::Result<GltfScene> {
    let path = write(&temp_dir(), "m.gltf", &embedded(doc, bin));
    gltf::load(&path)
}

/// The parse error for `path`, which must name it.
fn parse_message(path: &Path) -> String {
    match gltf::load(path) {
        Err(Error::Parse { file, message, .. }) => {
            assert_eq!(file, path, "the error names another file");
            message
        }
        Err(other) => panic!("{}: expected a parse error, got {other}", path.display()),
        Ok(_) => panic!("{}: expected a parse error, it loaded", path.display()),
    }
}

fn world_positions(scene: &Scene, object: usize) -> Vec<Vec3> {
    let o = &scene.objects[object];
    o.mesh
        .positions
        .iter()
        .map(|&p| o.world_from_object.transform_point3(p))
        .collect()
}

fn object_named(scene: &Scene, node_name: &str) -> usize {
    scene
        .objects
        .iter()
        .position(|o| scene.nodes[o.node].name == node_name)
        .unwrap_or_else(|| panic!("no object on node {node_name}"))
}

// ---------------------------------------------------------------------------
// The sample models

#[test]
fn every_sample_model_loads_and_its_variants_agree() {
    let Some(dir) = assets() else { return };
    let mut models: Vec<_> = fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir() && p.file_name().unwrap() != "LICENSES")
        .collect();
    models.sort();
    assert!(
        models.len() >= 15,
        "expected the sample models in {}",
        dir.display()
    );
    let mut loaded = 0;
    for model in models {
        let name = model.file_name().unwrap().to_string_lossy().to_string();
        let mut first: Option<(String, usize, pinhole::geometry::Aabb, usize)> = None;
        for variant in ["glTF", "glTF-Binary", "glTF-Embedded"] {
            let ext = if variant == "glTF-Binary" {
                "glb"
            } else {
                "gltf"
            };
            let path = model.join(variant).join(format!("{name}.{ext}"));
            if !model.join(variant).is_dir() {
                continue;
            }
            if common::absent(&path) {
                continue;
            }
            let g = match gltf::load(&path) {
                Ok(g) => g,
                Err(Error::Unsupported(m)) if m.contains("requires the glTF extension") => {
                    println!("{}: {m}", path.display());
                    continue;
                }
                Err(e) => panic!("{}: {e}", path.display()),
            };
            loaded += 1;
            let s = &g.scene;
            assert!(s.triangle_count() > 0, "{}", path.display());
            for o in &s.objects {
                assert_eq!(o.mesh.normals.len(), o.mesh.positions.len());
                assert!(o.mesh.uvs.is_empty() || o.mesh.uvs.len() == o.mesh.positions.len());
            }
            let summary = (
                variant.to_string(),
                s.triangle_count(),
                s.bounds(),
                g.cameras.len(),
            );
            match &first {
                None => first = Some(summary),
                Some(f) => {
                    // Twins: the same model stored three ways loads alike.
                    assert_eq!(f.1, summary.1, "{name}: {} vs {variant} triangles", f.0);
                    assert!(
                        (f.2.min - summary.2.min).abs().max_element() < 1e-5,
                        "{name}"
                    );
                    assert!(
                        (f.2.max - summary.2.max).abs().max_element() < 1e-5,
                        "{name}"
                    );
                    assert_eq!(f.3, summary.3, "{name} cameras");
                }
            }
        }
    }
    assert!(loaded >= 40, "only {loaded} files loaded");
}

#[test]
fn manifest_triangle_counts_count_each_instance() {
    // MANIFEST.md: counts of the default scene, each node instance counted.
    for (name, variant, want) in [
        ("Box", "glTF", 12),
        ("CesiumMilkTruck", "glTF", 3624),
        ("DamagedHelmet", "glTF-Binary", 15452),
        ("OrientationTest", "glTF", 524),
        ("MetalRoughSpheresNoTextures", "glTF", 1_040_409),
        ("TriangleWithoutIndices", "glTF", 1),
    ] {
        let Some(path) = sample(name, variant) else {
            continue;
        };
        let g = gltf::load(&path).unwrap();
        assert_eq!(g.scene.triangle_count(), want, "{name}");
    }
    // The truck's two wheel nodes share one mesh: instanced, not copied.
    if let Some(path) = sample("CesiumMilkTruck", "glTF") {
        let s = gltf::load(&path).unwrap().scene;
        let shared = s.objects.iter().enumerate().any(|(i, a)| {
            s.objects[i + 1..]
                .iter()
                .any(|b| std::sync::Arc::ptr_eq(&a.mesh, &b.mesh))
        });
        assert!(shared, "no mesh instanced twice in the milk truck");
    }
}

/// The angle in degrees at `origin` between `a` and `b`.
fn angle(origin: Vec3, a: Vec3, b: Vec3) -> f32 {
    (a - origin).angle_between(b - origin).to_degrees()
}

fn centroid(p: &[Vec3]) -> Vec3 {
    p.iter().copied().sum::<Vec3>() / p.len() as f32
}

#[test]
fn orientation_test_arrows_point_at_their_targets() {
    for variant in ["glTF", "glTF-Binary", "glTF-Embedded"] {
        let Some(path) = sample("OrientationTest", variant) else {
            continue;
        };
        let s = gltf::load(&path).unwrap().scene;
        for name in ["X1", "X2", "Y1", "Y2", "Z1", "Z2"] {
            let arrow = object_named(&s, &format!("Arrow{name}"));
            let target = centroid(&world_positions(
                &s,
                object_named(&s, &format!("Target{name}")),
            ));
            let node = s.objects[arrow].node;
            let world = s.world_from_node(node);
            let origin = world.transform_point3(Vec3::ZERO);
            // The arrow runs along its mesh's longest local axis, towards
            // the end farther from the node's origin.
            let b = s.objects[arrow].mesh.bounds();
            let ext = b.max - b.min;
            let k = if ext.x >= ext.y && ext.x >= ext.z {
                0
            } else if ext.y >= ext.z {
                1
            } else {
                2
            };
            let mut axis = Vec3::ZERO;
            axis[k] = (b.max[k] + b.min[k]).signum();
            let tip = origin + world.transform_vector3(axis);
            let a = angle(origin, tip, target);
            // 3°: the targets' centroids sit 0.1 off the arrows' axes.
            assert!(
                a < 3.0,
                "{variant} Arrow{name} misses its target by {a:.2}°"
            );
            // The test discriminates: with the rotation transposed (the
            // model's documented failure), the arrow misses clearly.
            let local = s.nodes[node].local;
            let (scale, rot, t) = local.to_scale_rotation_translation();
            let wrong = Mat4::from_scale_rotation_translation(scale, rot.inverse(), t);
            let parent = world * local.inverse();
            let wrong_tip = origin + (parent * wrong).transform_vector3(axis);
            assert!(angle(origin, wrong_tip, target) > 8.0, "Arrow{name}");
        }
    }
}

#[test]
fn texture_coordinate_test_corners_map_to_the_labelled_image_corners() {
    for variant in ["glTF", "glTF-Binary", "glTF-Embedded"] {
        let Some(path) = sample("TextureCoordinateTest", variant) else {
            continue;
        };
        let s = gltf::load(&path).unwrap().scene;
        // Each labelled quad: the texture region its label names, in
        // pinhole's v-up convention (glTF's TopLeft u, v in [0, 0.4] is
        // v in [0.6, 1] here), and which corner of the quad is that
        // image corner.
        for (name, u_range, v_range, corner) in [
            ("TopLeftObj", (0.0, 0.4), (0.6, 1.0), Vec2::new(0.0, 1.0)),
            ("TopRightObj", (0.6, 1.0), (0.6, 1.0), Vec2::new(1.0, 1.0)),
            ("BottomLeftObj", (0.0, 0.4), (0.0, 0.4), Vec2::new(0.0, 0.0)),
            (
                "BottomRightObj",
                (0.6, 1.0),
                (0.0, 0.4),
                Vec2::new(1.0, 0.0),
            ),
        ] {
            let o = object_named(&s, name);
            let mesh = &s.objects[o].mesh;
            let world = world_positions(&s, o);
            assert_eq!(mesh.uvs.len(), world.len(), "{name}");
            for uv in &mesh.uvs {
                assert!(
                    uv.x >= u_range.0 - 1e-5 && uv.x <= u_range.1 + 1e-5,
                    "{name} u {uv}"
                );
                assert!(
                    uv.y >= v_range.0 - 1e-5 && uv.y <= v_range.1 + 1e-5,
                    "{name} v {uv}"
                );
            }
            // u grows to the right (+x) and v upward (+y) across the quad,
            // as the image is seen from the front.
            for i in 0..world.len() {
                for j in 0..world.len() {
                    let (dp, duv) = (world[j] - world[i], mesh.uvs[j] - mesh.uvs[i]);
                    if dp.x.abs() > 1e-3 {
                        assert_eq!(dp.x.signum(), duv.x.signum(), "{name}");
                    }
                    if dp.y.abs() > 1e-3 {
                        assert_eq!(dp.y.signum(), duv.y.signum(), "{name}");
                    }
                }
            }
            // The quad's outer corner carries the image corner.
            let outer = (0..world.len())
                .max_by(|&a, &b| {
                    let key = |i: usize| {
                        let c = corner * 2.0 - Vec2::ONE;
                        world[i].x * c.x + world[i].y * c.y
                    };
                    key(a).total_cmp(&key(b))
                })
                .unwrap();
            assert!(
                (mesh.uvs[outer] - corner).length() < 1e-3,
                "{name}: {}",
                mesh.uvs[outer]
            );
            // Rows are addressed top-down at 1 − v: the image's top-left
            // texel for TopLeft, and so on.
            let t = &s.objects[o].materials[0]
                .diffuse_map
                .as_ref()
                .expect("a base colour texture")
                .texture;
            assert_eq!(t.width(), 512, "{name}");
        }
    }
}

#[test]
fn alpha_blend_mode_test_materials() {
    for variant in ["glTF", "glTF-Binary", "glTF-Embedded"] {
        let Some(path) = sample("AlphaBlendModeTest", variant) else {
            continue;
        };
        let s = gltf::load(&path).unwrap().scene;
        let mode = |name: &str| {
            s.objects
                .iter()
                .flat_map(|o| o.materials.iter())
                .find(|m| m.name == name)
                .unwrap_or_else(|| panic!("no material {name}"))
                .clone()
        };
        assert_eq!(mode("MatBed").alpha_mode, AlphaMode::Opaque);
        assert!(!mode("MatBed").double_sided);
        assert_eq!(mode("MatOpaque").alpha_mode, AlphaMode::Opaque);
        assert_eq!(mode("MatBlend").alpha_mode, AlphaMode::Blend);
        assert_eq!(mode("MatCutoff25").alpha_mode, AlphaMode::Mask(0.25));
        assert_eq!(mode("MatCutoff75").alpha_mode, AlphaMode::Mask(0.75));
        assert_eq!(mode("MatCutoffDefault").alpha_mode, AlphaMode::Mask(0.5));
        assert!(mode("MatBlend").double_sided);
        // Their alpha lives in the base colour texture.
        let alpha = |name: &str| {
            let m = mode(name);
            let t = m.diffuse_map.expect("texture").texture;
            (0..t.width())
                .map(|x| t.texel(x, t.height() / 2).w)
                .fold(1.0f32, f32::min)
        };
        assert!(alpha("MatBlend") < 0.5);
    }
}

#[test]
fn cameras_model_perspective_and_orthographic() {
    for variant in ["glTF", "glTF-Embedded"] {
        let Some(path) = sample("Cameras", variant) else {
            continue;
        };
        let g = gltf::load(&path).unwrap();
        assert_eq!(g.cameras.len(), 2);
        for (_, c) in &g.cameras {
            assert!((c.view.eye - Vec3::new(0.5, 0.5, 3.0)).length() < 1e-6);
            assert!((c.view.direction() - -Vec3::Z).length() < 1e-6);
            assert!((c.view.v - Vec3::Y).length() < 1e-6);
        }
        match g.cameras[0].1.projection {
            Projection::Perspective {
                fovy,
                aspect,
                near,
                far,
            } => {
                assert_eq!((fovy, aspect, near, far), (0.7, 1.0, 0.01, 100.0));
            }
            other => panic!("camera 0: {other:?}"),
        }
        match g.cameras[1].1.projection {
            Projection::Orthographic {
                left,
                right,
                bottom,
                top,
                near,
                far,
            } => {
                assert_eq!(
                    (left, right, bottom, top, near, far),
                    (-1.0, 1.0, -1.0, 1.0, 0.01, 100.0)
                );
            }
            other => panic!("camera 1: {other:?}"),
        }
        // Refitting to a 2:1 image keeps the vertical extent.
        let wide = gltf::fit_aspect(&g.cameras[1].1, 2.0).unwrap();
        assert!(
            matches!(wide.projection, Projection::Orthographic { left, top, .. } if left == -2.0 && top == 1.0)
        );
        let wide = gltf::fit_aspect(&g.cameras[0].1, 2.0).unwrap();
        assert!(
            matches!(wide.projection, Projection::Perspective { fovy, aspect, .. } if fovy == 0.7 && aspect == 2.0)
        );
    }
}

#[test]
fn damaged_helmet_materials_follow_the_mapping() {
    let Some(path) = sample("DamagedHelmet", "glTF-Binary") else {
        return;
    };
    let s = gltf::load(&path).unwrap().scene;
    let m = &s.objects[0].materials[0];
    assert!(m.diffuse_map.is_some() && m.emissive_map.is_some());
    // Factors 1 and a metallicRoughness texture: its mean metal/roughness
    // give a partly metallic, partly rough surface.
    assert!(m.diffuse.x > 0.0 && m.diffuse.x < 1.0, "{:?}", m.diffuse);
    assert!(
        m.shininess > gltf::MIN_SHININESS && m.shininess < gltf::MAX_SHININESS,
        "{}",
        m.shininess
    );
    assert_eq!(m.emissive, Vec3::ONE);
    // The external-buffer variant loads the same scene.
    if let Some(p) = sample("DamagedHelmet", "glTF") {
        let t = gltf::load(&p).unwrap().scene;
        let n = &t.objects[0].materials[0];
        assert_eq!(
            (n.diffuse, n.specular, n.shininess, n.emissive),
            (m.diffuse, m.specular, m.shininess, m.emissive)
        );
    }
}

#[test]
fn missing_textures_are_warnings_naming_the_file() {
    let Some(path) = sample("Lantern", "glTF") else {
        return;
    };
    // The model and its buffer alone, in a folder of their own: every
    // texture it names is missing there, whatever the snapshot holds.
    let dir = temp_dir();
    for f in ["Lantern.gltf", "Lantern.bin"] {
        fs::copy(path.with_file_name(f), dir.join(f)).unwrap();
    }
    let g = gltf::load(&dir.join("Lantern.gltf")).unwrap();
    assert!(
        g.warnings
            .iter()
            .any(|w| w.contains("Lantern_baseColor.png")),
        "{:?}",
        g.warnings
    );
}

// ---------------------------------------------------------------------------
// Generated files: modes, attributes, materials, lights, cameras

#[test]
fn quad_loads_from_gltf_data_uri_external_buffer_and_glb_alike() {
    let (doc, bin) = quad();
    let dir = temp_dir();
    let mut ext = doc.clone();
    ext["buffers"][0]["uri"] = json!("sub%20dir/quad.bin");
    fs::create_dir_all(dir.join("sub dir")).unwrap();
    write(&dir, "sub dir/quad.bin", &bin);
    let paths = [
        write(&dir, "a.gltf", &embedded(doc.clone(), &bin)),
        write(&dir, "b.gltf", &serde_json::to_vec(&ext).unwrap()),
        write(&dir, "c.glb", &glb(&doc, &bin)),
    ];
    for p in &paths {
        let g = gltf::load(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        let m = &g.scene.objects[0].mesh;
        // No normals in the file: flat ones, so each triangle has its own
        // three vertices.
        assert_eq!(m.triangles, vec![[0, 1, 2], [3, 4, 5]]);
        assert_eq!(m.positions[4], Vec3::new(1.0, 1.0, 0.0));
        assert!(m.normals.iter().all(|n| (*n - Vec3::Z).length() < 1e-6));
        // v flipped to pinhole's convention: the file's v = 1 is v = 0.
        assert_eq!(m.uvs[0], Vec2::new(0.0, 0.0));
        assert_eq!(m.uvs[2], Vec2::new(1.0, 1.0));
        let s = load_scene(p).unwrap();
        assert_eq!(s.scene.triangle_count(), 2);
    }
}

#[test]
fn strips_fans_and_unindexed_primitives() {
    let strip = [
        [0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [2.0, 0.0, 0.0],
    ];
    // TRIANGLE_STRIP without indices: 3 triangles, all facing one way.
    let (doc, bin) = document(&strip, None, None, 5);
    let m = load_doc(doc, &bin).unwrap().scene.objects[0].mesh.clone();
    assert_eq!(m.triangle_count(), 3);
    let first = m.normals[0];
    assert!(
        first.z.abs() > 0.99 && m.normals.iter().all(|n| *n == first),
        "{:?}",
        m.normals
    );
    // TRIANGLE_FAN with indices.
    let fan = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
    ];
    let (doc, bin) = document(&fan, None, Some(&[0, 1, 2, 3]), 6);
    let m = load_doc(doc, &bin).unwrap().scene.objects[0].mesh.clone();
    assert_eq!(m.triangle_count(), 2);
    assert!(m.normals.iter().all(|n| (*n - Vec3::Z).length() < 1e-6));
    // Lines load beside the triangles as a primitive set (drawn by the
    // line rasterizer: tests/primitives.rs); a file of lines alone loads.
    let (mut doc, bin) = document(&fan, None, Some(&[0, 1, 2, 3, 0, 2]), 4);
    let mut lines = doc["meshes"][0]["primitives"][0].clone();
    lines["mode"] = json!(1);
    doc["meshes"][0]["primitives"]
        .as_array_mut()
        .unwrap()
        .push(lines);
    let g = load_doc(doc.clone(), &bin).unwrap();
    assert_eq!(g.scene.triangle_count(), 2);
    assert_eq!(g.scene.line_count(), 3);
    assert!(g.warnings.is_empty(), "{:?}", g.warnings);
    doc["meshes"][0]["primitives"]
        .as_array_mut()
        .unwrap()
        .remove(0);
    let g = load_doc(doc.clone(), &bin).unwrap();
    assert!(g.scene.objects.is_empty());
    assert_eq!(g.scene.line_count(), 3);
    // With no primitive left there is nothing to draw.
    doc["meshes"][0]["primitives"]
        .as_array_mut()
        .unwrap()
        .clear();
    let e = load_doc(doc, &bin).unwrap_err().to_string();
    assert!(e.contains("no triangles, lines or points"), "{e}");
}

#[test]
fn given_normals_are_kept_and_nodes_compose() {
    const H: f32 = std::f32::consts::FRAC_1_SQRT_2;
    let (mut doc, mut bin) = quad();
    let offset = bin.len();
    bin.extend(f32_bytes(&[0.0, 0.0, 1.0].repeat(4)));
    doc["bufferViews"]
        .as_array_mut()
        .unwrap()
        .push(json!({"buffer": 0, "byteOffset": offset, "byteLength": 48}));
    doc["accessors"]
        .as_array_mut()
        .unwrap()
        .push(json!({"bufferView": 3, "componentType": 5126, "count": 4, "type": "VEC3"}));
    doc["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = json!(3);
    doc["buffers"][0]["byteLength"] = json!(bin.len());
    // Node 1 (TRS) holds node 0 (matrix) and node 2 reuses the mesh.
    doc["nodes"] = json!([
        {"mesh": 0, "matrix": [2,0,0,0, 0,2,0,0, 0,0,2,0, 1,0,0,1]},
        {"children": [0, 2], "translation": [0, 0, -5], "rotation": [0, H, 0, H], "scale": [1, 1, 1]},
        {"mesh": 0, "translation": [0, 3, 0]}
    ]);
    doc["scenes"] = json!([{"nodes": [1]}]);
    let s = load_doc(doc, &bin).unwrap().scene;
    assert_eq!(s.objects.len(), 2);
    assert!(std::sync::Arc::ptr_eq(
        &s.objects[0].mesh,
        &s.objects[1].mesh
    ));
    assert_eq!(
        s.objects[0].mesh.positions.len(),
        4,
        "shared vertices with file normals"
    );
    // Brute force: T(0,0,-5) · Ry(90°) · (2·p + (1,0,0)).
    let ry = Mat4::from_rotation_y(std::f32::consts::FRAC_PI_2);
    let expect = |p: Vec3| Vec3::new(0.0, 0.0, -5.0) + ry.transform_vector3(2.0 * p + Vec3::X);
    for (p, q) in s.objects[0]
        .mesh
        .positions
        .iter()
        .zip(world_positions(&s, 0))
    {
        assert!((expect(*p) - q).length() < 1e-5, "{p} -> {q}");
    }
    let p1 = world_positions(&s, 1)[2];
    assert!(
        (p1 - (Vec3::new(0.0, 0.0, -5.0) + ry.transform_vector3(Vec3::new(1.0, 4.0, 0.0))))
            .length()
            < 1e-5
    );
}

#[test]
fn materials_samplers_and_texture_transform() {
    let (mut doc, mut bin) = quad();
    // A 2x2 PNG: red, green / blue, white (top row first).
    let mut png = Vec::new();
    image::RgbaImage::from_raw(
        2,
        2,
        vec![
            255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 128, 255, 255, 255, 255,
        ],
    )
    .unwrap()
    .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
    .unwrap();
    let offset = bin.len();
    bin.extend(&png);
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    doc["bufferViews"]
        .as_array_mut()
        .unwrap()
        .push(json!({"buffer": 0, "byteOffset": offset, "byteLength": png.len()}));
    doc["buffers"][0]["byteLength"] = json!(bin.len());
    doc["images"] = json!([{"bufferView": 3, "mimeType": "image/png"}]);
    doc["samplers"] =
        json!([{"magFilter": 9728, "minFilter": 9987, "wrapS": 33071, "wrapT": 33648}]);
    doc["textures"] = json!([{"source": 0, "sampler": 0}]);
    doc["extensionsUsed"] = json!(["KHR_texture_transform", "KHR_materials_emissive_strength"]);
    doc["materials"] = json!([{
        "name": "shiny",
        "pbrMetallicRoughness": {
            "baseColorFactor": [0.5, 0.5, 1.0, 0.5], "metallicFactor": 1.0, "roughnessFactor": 0.5,
            "baseColorTexture": {"index": 0, "extensions": {"KHR_texture_transform": {"offset": [0.5, 0.0], "scale": [2.0, 2.0]}}}
        },
        "emissiveFactor": [1.0, 0.5, 0.0],
        "emissiveTexture": {"index": 0},
        "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 4.0}},
        "alphaMode": "MASK", "alphaCutoff": 0.3, "doubleSided": true
    }]);
    let g = load_doc(doc, &bin).unwrap();
    let m = &g.scene.objects[0].materials[0];
    let c = gltf::metallic_roughness(Vec3::new(0.5, 0.5, 1.0), 1.0, 0.5);
    assert_eq!(
        (m.diffuse, m.specular, m.shininess, m.ambient),
        (c.diffuse, c.specular, c.shininess, c.ambient)
    );
    assert_eq!(m.opacity, 0.5);
    assert_eq!(m.emissive, Vec3::new(4.0, 2.0, 0.0));
    assert_eq!(m.alpha_mode, AlphaMode::Mask(0.3));
    assert!(m.double_sided);
    let d = m.diffuse_map.as_ref().unwrap();
    assert_eq!(d.sampler.mag_filter, Filter::Nearest);
    assert_eq!(d.sampler.min_filter, Filter::Trilinear);
    assert_eq!(
        (d.sampler.wrap_u, d.sampler.wrap_v),
        (Wrap::Clamp, Wrap::Mirror)
    );
    assert_eq!(
        d.transform,
        gltf::texture_transform([0.5, 0.0], 0.0, [2.0, 2.0])
    );
    // sRGB decoded: the blue texel's alpha stays linear.
    let t = &d.texture;
    assert_eq!(t.texel(0, 0).truncate(), Vec3::new(1.0, 0.0, 0.0));
    assert!((t.texel(0, 1).w - 128.0 / 255.0).abs() < 1e-6);
    // Base colour and emissive share the image (both sRGB): decoded once.
    assert!(std::sync::Arc::ptr_eq(
        &d.texture,
        &m.emissive_map.as_ref().unwrap().texture
    ));
    assert!(g.warnings.is_empty(), "{:?}", g.warnings);
}

#[test]
fn punctual_lights_follow_their_nodes() {
    const H: f32 = std::f32::consts::FRAC_1_SQRT_2;
    let (mut doc, bin) = quad();
    doc["extensionsUsed"] = json!(["KHR_lights_punctual"]);
    doc["extensions"] = json!({"KHR_lights_punctual": {"lights": [
        {"type": "point", "color": [1.0, 0.5, 0.25], "intensity": 2.0},
        {"type": "directional", "intensity": 3.0},
        {"type": "spot", "intensity": 1.0, "range": 10.0, "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.6}}
    ]}});
    doc["nodes"] = json!([
        {"mesh": 0},
        {"translation": [1, 2, 3], "extensions": {"KHR_lights_punctual": {"light": 0}}},
        {"rotation": [-H, 0, 0, H], "extensions": {"KHR_lights_punctual": {"light": 1}}},
        {"translation": [0, 5, 0], "rotation": [-H, 0, 0, H], "extensions": {"KHR_lights_punctual": {"light": 2}}}
    ]);
    doc["scenes"] = json!([{"nodes": [0, 1, 2, 3]}]);
    let g = load_doc(doc, &bin).unwrap();
    let l = &g.scene.lights;
    assert_eq!(l.len(), 3);
    assert_eq!(
        l[0].kind,
        LightKind::Point {
            position: Vec3::new(1.0, 2.0, 3.0)
        }
    );
    assert_eq!(l[0].color, Vec3::new(2.0, 1.0, 0.5));
    assert_eq!(l[0].attenuation, [0.0, 0.0, 1.0]);
    // −z rotated −90° about x points down.
    match l[1].kind {
        LightKind::Directional { direction } => assert!((direction + Vec3::Y).length() < 1e-5),
        k => panic!("{k:?}"),
    }
    assert_eq!(l[1].color, Vec3::splat(3.0));
    match l[2].kind {
        LightKind::Spot {
            position,
            direction,
            cone_angle,
            falloff,
        } => {
            assert!((position - Vec3::new(0.0, 5.0, 0.0)).length() < 1e-5);
            assert!((direction + Vec3::Y).length() < 1e-5);
            assert_eq!((cone_angle, falloff), gltf::spot_cone(0.2, 0.6));
        }
        k => panic!("{k:?}"),
    }
    assert!(
        g.warnings.iter().any(|w| w.contains("range")),
        "{:?}",
        g.warnings
    );
}

#[test]
fn cameras_without_zfar_get_a_far_plane_past_the_scene() {
    let (mut doc, bin) = quad();
    doc["cameras"] = json!([{"type": "perspective", "perspective": {"yfov": 0.5, "znear": 0.1}}]);
    doc["nodes"] = json!([{"mesh": 0}, {"camera": 0, "translation": [0.5, 0.5, 4]}]);
    doc["scenes"] = json!([{"nodes": [0, 1]}]);
    let g = load_doc(doc, &bin).unwrap();
    match g.cameras[0].1.projection {
        Projection::Perspective { far, aspect, .. } => {
            assert_eq!(aspect, 1.0);
            // The quad's farthest corner is √(0.5² + 0.5² + 4²) away.
            assert!(far > 4.06 && far < 4.2, "{far}");
        }
        p => panic!("{p:?}"),
    }
}

#[test]
fn extensions_required_and_optional() {
    let (mut doc, bin) = quad();
    doc["extensionsUsed"] = json!(["KHR_draco_mesh_compression", "KHR_materials_unlit"]);
    doc["extensionsRequired"] = json!(["KHR_draco_mesh_compression"]);
    let e = load_doc(doc.clone(), &bin).unwrap_err();
    assert!(matches!(e, Error::Unsupported(_)), "{e:?}");
    let e = e.to_string();
    assert!(
        e.contains("KHR_draco_mesh_compression") && e.contains("m.gltf"),
        "{e}"
    );
    doc["extensionsRequired"] = json!(["KHR_mesh_quantization"]);
    doc["extensionsUsed"] = json!(["KHR_mesh_quantization", "KHR_materials_unlit"]);
    let g = load_doc(doc, &bin).unwrap();
    assert_eq!(
        g.warnings
            .iter()
            .filter(|w| w.contains("KHR_materials_unlit"))
            .count(),
        1,
        "{:?}",
        g.warnings
    );
}

#[test]
fn quantized_positions_are_normalised() {
    // KHR_mesh_quantization: normalised u16 positions and i8 normals.
    let (mut doc, _) = quad();
    let pos: Vec<u16> = vec![0, 0, 0, 65535, 0, 0, 65535, 65535, 0, 0, 65535, 0];
    let mut bin = u16_bytes(&pos);
    let ix_off = bin.len();
    bin.extend(u16_bytes(&[0, 1, 2, 0, 2, 3]));
    doc["bufferViews"] = json!([
        {"buffer": 0, "byteOffset": 0, "byteLength": 24},
        {"buffer": 0, "byteOffset": ix_off, "byteLength": 12}
    ]);
    doc["accessors"] = json!([
        {"bufferView": 0, "componentType": 5123, "normalized": true, "count": 4, "type": "VEC3", "min": [0,0,0], "max": [65535, 65535, 0]},
        {"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"}
    ]);
    doc["meshes"][0]["primitives"][0] = json!({"attributes": {"POSITION": 0}, "indices": 1});
    doc["buffers"][0]["byteLength"] = json!(bin.len());
    doc["extensionsUsed"] = json!(["KHR_mesh_quantization"]);
    doc["extensionsRequired"] = json!(["KHR_mesh_quantization"]);
    let s = load_doc(doc, &bin).unwrap().scene;
    let b = s.bounds();
    assert_eq!((b.min, b.max), (Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0)));
}

// ---------------------------------------------------------------------------
// Malformed files: clear errors, never a panic or an out-of-bounds read

#[test]
fn truncated_glb_at_every_length_is_an_error() {
    let (doc, bin) = quad();
    let full = glb(&doc, &bin);
    let dir = temp_dir();
    assert!(gltf::load(&write(&dir, "ok.glb", &full)).is_ok());
    for cut in 0..full.len() {
        let p = write(&dir, "cut.glb", &full[..cut]);
        match gltf::load(&p) {
            Err(Error::Parse { file, message, .. }) => {
                assert_eq!(file, p);
                assert!(!message.is_empty());
            }
            Err(e) => panic!("cut at {cut}: not a parse error: {e}"),
            Ok(_) => panic!("cut at {cut} of {} loaded", full.len()),
        }
    }
    // A header claiming fewer than 12 bytes, a bad version, chunk lengths
    // past the end.
    let mut small = full.clone();
    small[8..12].copy_from_slice(&4u32.to_le_bytes());
    let m = parse_message(&write(&dir, "s.glb", &small));
    assert!(m.contains("GLB"), "{m}");
    let mut v1 = full.clone();
    v1[4] = 1;
    assert!(parse_message(&write(&dir, "v.glb", &v1)).contains("version 1"));
    let mut chunk = full.clone();
    chunk[12..16].copy_from_slice(&u32::MAX.to_le_bytes());
    assert!(parse_message(&write(&dir, "c.glb", &chunk)).contains("past the end"));
    let truncated = parse_message(&write(&dir, "t.glb", &full[..full.len() - 10]));
    assert!(truncated.contains("truncated"), "{truncated}");
}

#[test]
fn accessor_outside_its_buffer_is_an_error() {
    let dir = temp_dir();
    // Count too large for the view.
    let (mut doc, bin) = quad();
    doc["accessors"][0]["count"] = json!(1000);
    let m = parse_message(&write(&dir, "a.gltf", &embedded(doc, &bin)));
    assert!(m.contains("accessor 0") && m.contains("overrun"), "{m}");
    // Offset past the view.
    let (mut doc, bin) = quad();
    doc["accessors"][1]["byteOffset"] = json!(1 << 30);
    let m = parse_message(&write(&dir, "b.gltf", &embedded(doc, &bin)));
    assert!(m.contains("accessor 1"), "{m}");
    // A view past its buffer (the declared byteLength is checked too).
    let (mut doc, bin) = quad();
    doc["bufferViews"][2]["byteLength"] = json!(4096);
    let m = parse_message(&write(&dir, "c.gltf", &embedded(doc, &bin)));
    assert!(m.contains("buffer view 2") || m.contains("buffer"), "{m}");
    // A buffer shorter than it says.
    let (mut doc, bin) = quad();
    doc["buffers"][0]["byteLength"] = json!(bin.len() + 100);
    let m = parse_message(&write(&dir, "d.gltf", &embedded(doc, &bin)));
    assert!(m.contains("byteLength"), "{m}");
    // A stride smaller than the element, a huge stride.
    let (mut doc, bin) = quad();
    doc["bufferViews"][0]["byteStride"] = json!(4);
    let m = parse_message(&write(&dir, "e.gltf", &embedded(doc, &bin)));
    assert!(m.contains("tride"), "{m}");
    let (mut doc, bin) = quad();
    doc["bufferViews"][0]["byteStride"] = json!(252);
    parse_message(&write(&dir, "f.gltf", &embedded(doc, &bin)));
    // A reference to an accessor that does not exist, and bad JSON.
    let (mut doc, bin) = quad();
    doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = json!(99);
    let m = parse_message(&write(&dir, "g.gltf", &embedded(doc, &bin)));
    assert!(m.contains("accessor 99"), "{m}");
    let (mut doc, bin) = quad();
    doc["meshes"][0]["primitives"][0]["indices"] = json!(99);
    let m = parse_message(&write(&dir, "g2.gltf", &embedded(doc, &bin)));
    assert!(m.contains("invalid glTF") && m.contains("indices"), "{m}");
    let m = parse_message(&write(
        &dir,
        "h.gltf",
        b"{\"asset\": {\"version\": \"2.0\"}, ",
    ));
    assert!(m.contains("JSON"), "{m}");
}

#[test]
fn out_of_range_indices_are_an_error() {
    let (doc, mut bin) = quad();
    // The last index (at the end of the buffer, before padding) becomes 7.
    let at = 48 + 32 + 10;
    bin[at..at + 2].copy_from_slice(&7u16.to_le_bytes());
    let path = write(&temp_dir(), "i.glb", &glb(&doc, &bin));
    let m = parse_message(&path);
    assert!(
        m.contains("index 7 out of range") && m.contains("4 vertices"),
        "{m}"
    );
}

#[test]
fn uris_that_leave_the_folder_are_refused() {
    let dir = temp_dir();
    let inner = dir.join("model");
    fs::create_dir_all(&inner).unwrap();
    let (doc, bin) = quad();
    // A real file outside the folder, so only the check can refuse it.
    write(&dir, "secret.bin", &bin);
    for uri in ["../secret.bin", "sub/../../secret.bin", "%2E%2E/secret.bin"] {
        let mut d = doc.clone();
        d["buffers"][0]["uri"] = json!(uri);
        let p = write(&inner, "m.gltf", &serde_json::to_vec(&d).unwrap());
        let m = parse_message(&p);
        assert!(
            m.contains("leaves the model's folder") && m.contains(uri),
            "{m}"
        );
    }
    let abs = dir.join("secret.bin").display().to_string();
    let mut d = doc.clone();
    d["buffers"][0]["uri"] = json!(abs);
    let p = write(&inner, "m.gltf", &serde_json::to_vec(&d).unwrap());
    assert!(parse_message(&p).contains("leaves the model's folder"));
    // A link inside the folder pointing out of it.
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(dir.join("secret.bin"), inner.join("link.bin")).unwrap();
        let mut d = doc.clone();
        d["buffers"][0]["uri"] = json!("link.bin");
        let p = write(&inner, "m.gltf", &serde_json::to_vec(&d).unwrap());
        assert!(parse_message(&p).contains("leaves the model's folder"));
    }
    // Images are checked the same way (refused, so the texture is dropped
    // with a warning).
    let (mut d, bin) = quad();
    d["images"] = json!([{"uri": "../secret.png"}]);
    d["textures"] = json!([{"source": 0}]);
    d["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = json!({"index": 0});
    let p = write(&inner, "t.gltf", &embedded(d, &bin));
    let g = gltf::load(&p).unwrap();
    assert!(
        g.warnings
            .iter()
            .any(|w| w.contains("leaves the model's folder")),
        "{:?}",
        g.warnings
    );
    // A missing buffer file is an I/O error naming it.
    let mut d = doc.clone();
    d["buffers"][0]["uri"] = json!("absent.bin");
    let p = write(&inner, "m.gltf", &serde_json::to_vec(&d).unwrap());
    match gltf::load(&p) {
        Err(Error::Io { path, .. }) => assert!(path.ends_with("absent.bin")),
        other => panic!("{other:?}"),
    }
}

#[test]
fn node_cycles_and_bad_transforms_are_errors() {
    let (mut doc, bin) = quad();
    doc["nodes"] = json!([{"mesh": 0, "children": [1]}, {"children": [0]}]);
    let e = load_doc(doc, &bin).unwrap_err().to_string();
    assert!(
        e.contains("node") && (e.contains("ancestor") || e.contains("invalid")),
        "{e}"
    );
    let (mut doc, bin) = quad();
    doc["nodes"] = json!([{"mesh": 0}, {"children": [0]}, {"children": [0]}]);
    doc["scenes"] = json!([{"nodes": [1, 2]}]);
    let e = load_doc(doc, &bin).unwrap_err().to_string();
    assert!(e.contains("two parents"), "{e}");
    let (mut doc, bin) = quad();
    doc["nodes"] = json!([{"mesh": 0, "rotation": [0, 0, 0, 0]}]);
    let e = load_doc(doc, &bin).unwrap_err().to_string();
    assert!(e.contains("quaternion"), "{e}");
}

#[test]
fn garbage_never_panics() {
    // Every single-byte corruption of a small GLB loads or fails cleanly.
    let (doc, bin) = quad();
    let full = glb(&doc, &bin);
    let dir = temp_dir();
    for i in (0..full.len()).step_by(3) {
        for v in [0u8, 0xFF, b'9'] {
            let mut g = full.clone();
            g[i] = v;
            let _ = gltf::from_bytes(&dir.join("g.glb"), &g);
        }
    }
}
