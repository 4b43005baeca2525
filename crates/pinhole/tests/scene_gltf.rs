//! glTF files inside scene files (`Scene::graft`): a model instanced twice
//! renders the same pixels as the same model placed by hand through the
//! API; its lights follow the instancing node (or stay out with `lights =
//! false`); its cameras are selectable (`[[camera]] from`); errors name
//! the line and column. And texture paths found ignoring letter case (MTL
//! and glTF URIs), on case-sensitive file systems.
//!
//! Tests on the sample models of `../shared/assets` skip, saying so, when
//! that folder is absent.

mod common;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::Vec3;
use pinhole::camera::{Projection, ProjectionKind};
use pinhole::math::transform;
use pinhole::render::{self as facade, CameraSpec, RenderOptions};
use pinhole::scene::file::{self, SceneFile};
use pinhole::scene::load::{gltf, obj};
use pinhole::scene::{LightKind, NodeId, Scene};
use pinhole::Error;

fn assets() -> PathBuf {
    common::assets_dir()
}

/// The Duck sample model, or `None` (saying so) when it is absent.
fn duck() -> Option<PathBuf> {
    let p = assets().join("gltf/Duck/glTF/Duck.gltf");
    (!common::absent(&p)).then_some(p)
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pinhole-scene-gltf-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Whether `dir` is on a case-insensitive file system (then there is
/// nothing to resolve; the caller says so and stops).
fn ignores_case(dir: &Path) -> bool {
    std::fs::write(dir.join("probe.txt"), b"").unwrap();
    let yes = dir.join("PROBE.TXT").exists();
    std::fs::remove_file(dir.join("probe.txt")).unwrap();
    if yes {
        println!(
            "skipped: {} is on a case-insensitive file system",
            dir.display()
        );
    }
    yes
}

/// The scene file's active camera's description.
fn spec(c: &file::FileCamera) -> CameraSpec {
    c.spec
}

/// Colour of `scene` seen by `camera` at w×h, rasterized, as f32 bits.
fn render_bits(scene: &Scene, camera: &CameraSpec, w: u32, h: u32) -> Vec<u32> {
    let cam = camera.resolve(scene, w as f32 / h as f32).unwrap();
    let frame = facade::render(scene, &cam, w, h, &RenderOptions::default(), None).unwrap();
    (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .flat_map(|(x, y)| frame.fb.pixel(x, y).to_array())
        .map(f32::to_bits)
        .collect()
}

/// Rebuilds `model`'s node graph under `at` by hand, with `add_node` and
/// `add_instance` (meshes shared), and its lights moved by `at`'s world
/// transform.
fn place_by_hand(scene: &mut Scene, model: &Scene, at: NodeId) {
    let mut ids = vec![at];
    for n in &model.nodes[1..] {
        let parent = ids[n.parent.unwrap()];
        ids.push(scene.add_node(parent, &n.name, n.local));
    }
    for o in &model.objects {
        scene.add_instance(ids[o.node], &o.name, o.mesh.clone(), o.materials.clone());
    }
    let w = scene.world_from_node(at);
    for l in &model.lights {
        let mut l = *l;
        if let LightKind::Point { position } = &mut l.kind {
            *position = w.transform_point3(*position);
        }
        scene.lights.push(l);
    }
}

const TWO_DUCKS: &str = r#"
background = [0.05, 0.06, 0.09]
[[camera]]
eye = [0.0, 1.6, 4.2]
target = [0.0, 0.7, 0.0]
fov = 40
[[light]]
type = "point"
position = [3.0, 5.0, 4.0]
[mesh.duck]
file = "DUCK"
[[node]]
name = "left duck"
mesh = "duck"
transform = [{ rotate_y = 30 }, { translate = [-1.0, 0.0, 0.0] }]
[[node]]
name = "pond"
transform = [{ translate = [1.0, 0.0, 0.3] }]
[[node.children]]
name = "right duck"
file = "DUCK"
transform = [{ scale = 0.7 }, { rotate_y = -60 }]
"#;

#[test]
fn a_gltf_instanced_twice_renders_as_the_same_model_placed_by_hand() {
    let Some(duck) = duck() else { return };
    let text = TWO_DUCKS.replace("DUCK", duck.to_str().unwrap());
    let mut f = file::parse(&text, Path::new("ducks.toml")).unwrap();
    // The glTF was loaded once: both instances share its meshes.
    let model = gltf::load(&duck).unwrap().scene;
    let n = model.objects.len();
    assert_eq!(f.scene.objects.len(), 2 * n);
    for k in 0..n {
        assert!(Arc::ptr_eq(
            &f.scene.objects[k].mesh,
            &f.scene.objects[n + k].mesh
        ));
    }
    // The same placement by hand: the nodes' matrices written in code.
    let mut hand = Scene {
        background: f.scene.background,
        ..Scene::default()
    };
    let left = hand.add_node(
        Scene::ROOT,
        "left duck",
        transform::translation(Vec3::new(-1.0, 0.0, 0.0))
            * transform::rotation_y(30f32.to_radians()),
    );
    place_by_hand(&mut hand, &model, left);
    let pond = hand.add_node(
        Scene::ROOT,
        "pond",
        transform::translation(Vec3::new(1.0, 0.0, 0.3)),
    );
    let right = hand.add_node(
        pond,
        "right duck",
        transform::rotation_y((-60f32).to_radians()) * transform::scaling(Vec3::splat(0.7)),
    );
    place_by_hand(&mut hand, &model, right);
    hand.lights.push(f.scene.lights[0]);
    assert_eq!(f.scene.lights.len(), 1, "the duck has no lights of its own");
    // The world transforms graft computed are the ones the API computes.
    assert_eq!(hand.objects.len(), f.scene.objects.len());
    for (a, b) in f.scene.objects.iter().zip(&hand.objects) {
        assert!(
            a.world_from_object.abs_diff_eq(b.world_from_object, 1e-6),
            "{}: {} vs {}",
            a.name,
            a.world_from_object,
            b.world_from_object
        );
        assert_eq!(a.materials.len(), b.materials.len());
    }
    // Both graphs composed the same way (root first), the pixels agree bit
    // for bit.
    f.scene.update_transforms();
    hand.update_transforms();
    let camera = spec(f.camera().unwrap());
    let (w, h) = (160, 90);
    let got = render_bits(&f.scene, &camera, w, h);
    assert_eq!(got, render_bits(&hand, &camera, w, h));
    // And both ducks are in the picture: yellow pixels in each half.
    let yellow = |x0: u32, x1: u32| {
        (0..h)
            .flat_map(|y| (x0..x1).map(move |x| (x, y)))
            .filter(|&(x, y)| {
                let i = 3 * (y * w + x) as usize;
                let [r, g, b] = [got[i], got[i + 1], got[i + 2]].map(f32::from_bits);
                r > 0.15 && g > 0.5 * r && b < 0.5 * g
            })
            .count()
    };
    assert!(yellow(0, w / 2) > 200, "left: {}", yellow(0, w / 2));
    assert!(yellow(w / 2, w) > 150, "right: {}", yellow(w / 2, w));
}

/// A glTF of one triangle with a point light above it, a directional light
/// pointing down, a perspective camera at z = 5 and an orthographic one.
fn write_lamp(dir: &Path) {
    let mut bin = Vec::new();
    for v in [0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
        bin.extend_from_slice(&v.to_le_bytes());
    }
    std::fs::write(dir.join("tri.bin"), bin).unwrap();
    let json = r#"{
  "asset": {"version": "2.0"},
  "extensionsUsed": ["KHR_lights_punctual"],
  "extensions": {"KHR_lights_punctual": {"lights": [
    {"type": "point", "color": [1, 0.5, 0.25], "intensity": 2},
    {"type": "directional"}
  ]}},
  "buffers": [{"uri": "tri.bin", "byteLength": 36}],
  "bufferViews": [{"buffer": 0, "byteLength": 36}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                 "min": [0, 0, 0], "max": [1, 1, 0]}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
  "cameras": [
    {"type": "perspective", "perspective": {"yfov": 0.7, "znear": 0.1, "zfar": 50}},
    {"type": "orthographic", "orthographic": {"xmag": 2, "ymag": 1.5, "znear": 0.5, "zfar": 20}}
  ],
  "nodes": [
    {"mesh": 0},
    {"translation": [0, 2, 0], "extensions": {"KHR_lights_punctual": {"light": 0}}},
    {"rotation": [-0.70710678, 0, 0, 0.70710678], "extensions": {"KHR_lights_punctual": {"light": 1}}},
    {"translation": [0, 0, 5], "camera": 0},
    {"translation": [1, 0, 3], "camera": 1}
  ],
  "scenes": [{"nodes": [0, 1, 2, 3, 4]}],
  "scene": 0
}"#;
    std::fs::write(dir.join("lamp.gltf"), json).unwrap();
}

fn parse_in(dir: &Path, text: &str) -> pinhole::Result<SceneFile> {
    file::parse(text, &dir.join("s.toml"))
}

#[test]
fn gltf_lights_follow_the_node_unless_turned_off_and_its_cameras_are_selectable() {
    let dir = temp_dir("lamp");
    write_lamp(&dir);
    let f = parse_in(
        &dir,
        r#"
active_camera = "ortho"
[[camera]]
name = "persp"
from = "lamp"
[[camera]]
name = "ortho"
from = "lamp"
index = 1
[[camera]]
from = "big"
[[node]]
name = "lamp"
file = "lamp.gltf"
transform = [{ rotate_y = 90 }, { translate = [10, 0, 0] }]
[[node]]
name = "big"
file = "lamp.gltf"
lights = false
transform = [{ scale = 2 }]
[[node]]
name = "lit again"
file = "lamp.gltf"
lights = true
transform = [{ translate = [0, -10, 0] }]
"#,
    )
    .unwrap();
    let s = &f.scene;
    assert_eq!(s.objects.len(), 3);
    // Two instances keep their lights: four, moved by their nodes.
    assert_eq!(s.lights.len(), 4);
    let w = transform::translation(Vec3::new(10.0, 0.0, 0.0))
        * transform::rotation_y(90f32.to_radians());
    let LightKind::Point { position } = s.lights[0].kind else {
        panic!("{:?}", s.lights[0])
    };
    assert!(position.abs_diff_eq(w.transform_point3(Vec3::new(0.0, 2.0, 0.0)), 1e-5));
    assert!(
        position.abs_diff_eq(Vec3::new(10.0, 2.0, 0.0), 1e-5),
        "{position}"
    );
    assert_eq!(s.lights[0].color, Vec3::new(2.0, 1.0, 0.5));
    let LightKind::Directional { direction } = s.lights[1].kind else {
        panic!("{:?}", s.lights[1])
    };
    assert!(direction.abs_diff_eq(-Vec3::Y, 1e-5), "{direction}");
    let LightKind::Point { position } = s.lights[2].kind else {
        panic!("{:?}", s.lights[2])
    };
    assert!(
        position.abs_diff_eq(Vec3::new(0.0, -8.0, 0.0), 1e-5),
        "{position}"
    );
    // The perspective camera at z = 5, looking down −z, turned and moved
    // with its node: at (15, 0, 0) looking down −x.
    assert_eq!(f.cameras.len(), 3);
    let p = &f.cameras[0];
    assert_eq!(p.name, "persp");
    assert_eq!(p.spec.projection, ProjectionKind::Perspective);
    assert!(p
        .spec
        .eye
        .unwrap()
        .abs_diff_eq(Vec3::new(15.0, 0.0, 0.0), 1e-5));
    let look = (p.spec.target.unwrap() - p.spec.eye.unwrap()).normalize();
    assert!(look.abs_diff_eq(-Vec3::X, 1e-5), "{look}");
    assert!(p.spec.up.abs_diff_eq(Vec3::Y, 1e-5));
    assert!((p.spec.fov_degrees - 0.7f32.to_degrees()).abs() < 1e-4);
    assert_eq!((p.spec.near, p.spec.far), (Some(0.1), Some(50.0)));
    // The active camera is the orthographic one; resolved, its box is the
    // file's ±ymag (the width follows the image, as --camera-index does).
    assert_eq!(f.camera().unwrap().name, "ortho");
    let o = f.camera().unwrap();
    assert_eq!(o.spec.projection, ProjectionKind::Orthographic);
    assert!(o
        .spec
        .eye
        .unwrap()
        .abs_diff_eq(w.transform_point3(Vec3::new(1.0, 0.0, 3.0)), 1e-5));
    let cam = spec(o).resolve(s, 2.0).unwrap();
    let Projection::Orthographic {
        left,
        right,
        bottom,
        top,
        near,
        far,
    } = cam.projection
    else {
        panic!("{:?}", cam.projection)
    };
    assert!(
        (top - 1.5).abs() < 1e-4 && (bottom + 1.5).abs() < 1e-4,
        "{bottom} {top}"
    );
    assert!(
        (right - 3.0).abs() < 1e-4 && (left + 3.0).abs() < 1e-4,
        "{left} {right}"
    );
    assert!((near - 0.5).abs() < 1e-6 && (far - 20.0).abs() < 1e-5);
    // Under a scale of 2 the camera's distances double; its name is the
    // model's own.
    let b = &f.cameras[2];
    assert!(b
        .spec
        .eye
        .unwrap()
        .abs_diff_eq(Vec3::new(0.0, 0.0, 10.0), 1e-5));
    assert_eq!((b.spec.near, b.spec.far), (Some(0.2), Some(100.0)));
    let model = gltf::load(&dir.join("lamp.gltf")).unwrap();
    assert_eq!(b.name, model.cameras[0].0);
    // The same model under an instance: the scene's meshes are shared.
    assert!(Arc::ptr_eq(&s.objects[0].mesh, &s.objects[1].mesh));
}

#[test]
fn a_material_on_a_gltf_node_replaces_all_of_its_materials() {
    let dir = temp_dir("material");
    write_lamp(&dir);
    let f = parse_in(
        &dir,
        "[material.red]\ncolor = [0.9, 0.1, 0.1]\n[[node]]\nfile = \"lamp.gltf\"\nmaterial = \"red\"\n",
    )
    .unwrap();
    assert!(f.scene.objects.iter().all(|o| o
        .materials
        .iter()
        .all(|m| m.diffuse == Vec3::new(0.9, 0.1, 0.1))));
}

/// The (line, column, message) of the error parsing `text` in `dir` gives.
fn error_in(dir: &Path, text: &str) -> (usize, usize, String) {
    match parse_in(dir, text) {
        Err(Error::ParseAt {
            line,
            column,
            message,
            file,
        }) => {
            assert_eq!(file, dir.join("s.toml"));
            (line, column, message)
        }
        Err(other) => panic!("expected a located parse error, got {other:?}"),
        Ok(_) => panic!("expected an error for:\n{text}"),
    }
}

#[test]
fn gltf_errors_name_the_line_and_column() {
    let dir = temp_dir("errors");
    write_lamp(&dir);
    std::fs::write(dir.join("bad.gltf"), "{ \"asset\": ").unwrap();
    let lamp = "[[node]]\nname = \"lamp\"\nfile = \"lamp.gltf\"\n";
    let cases: Vec<(String, (usize, usize), &str)> = vec![
        (
            "[[node]]\nfile = \"nope.gltf\"\n".into(),
            (2, 8),
            "mesh file 'nope.gltf': cannot read",
        ),
        (
            "[mesh.m]\nfile = \"duck.fbx\"\n".into(),
            (2, 8),
            "mesh file 'duck.fbx': the model format '.fbx' is not supported (supported: obj, ply, stl, gltf, glb)",
        ),
        (
            "[[node]]\nfile = \"noext\"\n".into(),
            (2, 8),
            "no extension tells the model format",
        ),
        (
            "\n[[node]]\n  file = \"bad.gltf\"\n".into(),
            (3, 10),
            "mesh file 'bad.gltf': ",
        ),
        (
            "[[node]]\ncube = {}\nlights = false\n".into(),
            (3, 10),
            "'lights' applies to a node whose geometry is a glTF file",
        ),
        (
            format!("{lamp}[[camera]]\nfrom = \"lump\"\n"),
            (5, 8),
            "no node named 'lump' instances a glTF file (such nodes: 'lamp')",
        ),
        (
            format!("{lamp}{lamp}[[camera]]\nfrom = \"lamp\"\n"),
            (8, 8),
            "2 nodes named 'lamp' instance a glTF file: give them different names",
        ),
        (
            format!("{lamp}[[camera]]\nfrom = \"lamp\"\nindex = 2\n"),
            (6, 9),
            "camera index 2: the glTF file of node 'lamp' has 2 cameras (index 0 to 1)",
        ),
        (
            format!("{lamp}[[camera]]\nfrom = \"lamp\"\nfov = 30\n"),
            (6, 7),
            "a camera taken from a model ('from') has no 'fov'",
        ),
        (
            "[[camera]]\nindex = 0\n".into(),
            (2, 9),
            "'index' picks a model's camera: it needs 'from'",
        ),
    ];
    for (text, at, message) in cases {
        let (line, column, got) = error_in(&dir, &text);
        assert!(got.contains(message), "{text}\n{got}");
        assert_eq!((line, column), at, "{text}\n{got}");
    }
    // A glTF load error carries the glTF loader's own message.
    let own = gltf::load(&dir.join("bad.gltf")).unwrap_err().to_string();
    let (_, _, got) = error_in(&dir, "[[node]]\nfile = \"bad.gltf\"\n");
    assert!(got.ends_with(&own), "{got}\n{own}");
}

#[test]
fn mtl_textures_are_found_ignoring_letter_case_with_a_warning() {
    let dir = temp_dir("mtl-case");
    if ignores_case(&dir) {
        return;
    }
    let img = image::RgbaImage::from_pixel(2, 2, image::Rgba([200, 100, 50, 255]));
    img.save(dir.join("wall.JPG.png")).unwrap();
    img.save(dir.join("Twin.png")).unwrap();
    img.save(dir.join("twin.PNG")).unwrap();
    let mtl =
        "newmtl a\nmap_Kd WALL.jpg.PNG\nnewmtl b\nmap_Kd WALL.jpg.PNG\nnewmtl c\nmap_Kd TWIN.png\n";
    let mut warnings = Vec::new();
    let mats =
        obj::parse_mtl_with_warnings(&dir.join("m.mtl"), mtl.as_bytes(), &mut warnings).unwrap();
    assert!(mats[0].diffuse_map.is_some());
    assert!(mats[1].diffuse_map.is_some());
    // One file, decoded once, announced once.
    assert!(Arc::ptr_eq(
        &mats[0].diffuse_map.as_ref().unwrap().texture,
        &mats[1].diffuse_map.as_ref().unwrap().texture
    ));
    assert!(
        mats[2].diffuse_map.is_none(),
        "two candidates: neither is taken"
    );
    let resolved: Vec<_> = warnings
        .iter()
        .filter(|w| w.contains("wall.JPG.png"))
        .collect();
    assert_eq!(resolved.len(), 1, "{warnings:#?}");
    assert!(resolved[0].contains("m.mtl:2") && resolved[0].contains("letter case"));
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("Twin.png") && w.contains("twin.PNG")),
        "{warnings:#?}"
    );
}

#[test]
fn gltf_image_uris_are_found_ignoring_letter_case_with_a_warning() {
    let dir = temp_dir("gltf-case");
    if ignores_case(&dir) {
        return;
    }
    let mut bin = Vec::new();
    for v in [
        0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0,
    ] {
        bin.extend_from_slice(&v.to_le_bytes());
    }
    std::fs::write(dir.join("Tri.BIN"), bin).unwrap();
    image::RgbaImage::from_pixel(2, 2, image::Rgba([10, 200, 10, 255]))
        .save(dir.join("green.png"))
        .unwrap();
    let json = r#"{
  "asset": {"version": "2.0"},
  "buffers": [{"uri": "tri.bin", "byteLength": 60}],
  "bufferViews": [{"buffer": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 24}],
  "accessors": [
    {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
    {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"}
  ],
  "images": [{"uri": "GREEN.png"}],
  "textures": [{"source": 0}],
  "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "material": 0}]}],
  "nodes": [{"mesh": 0}],
  "scenes": [{"nodes": [0]}]
}"#;
    std::fs::write(dir.join("t.gltf"), json).unwrap();
    let g = gltf::load(&dir.join("t.gltf")).unwrap();
    let m = &g.scene.objects[0].materials[0];
    assert!(m.diffuse_map.is_some(), "{:#?}", g.warnings);
    for file in ["Tri.BIN", "green.png"] {
        assert_eq!(
            g.warnings
                .iter()
                .filter(|w| w.contains(file) && w.contains("letter case"))
                .count(),
            1,
            "{file}: {:#?}",
            g.warnings
        );
    }
}

#[test]
fn sponza_finds_every_texture_its_mtl_names() {
    let path = assets().join("scenes/dabrovic-sponza/sponza.obj");
    if common::absent(&path) {
        return;
    }
    let model = pinhole::scene::load::load(&path).unwrap();
    assert!(
        !model.warnings.iter().any(|w| w.contains("not found;")),
        "{:#?}",
        model.warnings
    );
    // Every material whose MTL statement names a map_Kd has its texture.
    let mtl = std::fs::read_to_string(path.with_extension("mtl")).unwrap();
    let named = mtl
        .lines()
        .filter(|l| l.trim_start().starts_with("map_Kd"))
        .count();
    let textured: Vec<_> = model
        .materials
        .iter()
        .filter(|m| m.diffuse_map.is_some())
        .collect();
    assert_eq!(textured.len(), named, "{named} map_Kd statements");
}

#[test]
fn the_documented_ducks_example_is_the_example_file_and_builds() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let doc = std::fs::read_to_string(root.join("docs/SCENE-FORMAT.md")).unwrap();
    let marker = "<!-- example: ducks -->";
    let after = doc.split_once(marker).expect("the ducks example").1;
    let text = after
        .split_once("```toml\n")
        .unwrap()
        .1
        .split_once("```")
        .unwrap()
        .0;
    let path = root.join("docs/examples/ducks.toml");
    assert_eq!(
        std::fs::read_to_string(&path).unwrap(),
        text,
        "docs/examples/ducks.toml differs from SCENE-FORMAT.md's example"
    );
    if duck().is_none() {
        return;
    }
    let f = file::load(&path).unwrap();
    let duck_objects = gltf::load(&duck().unwrap()).unwrap().scene.objects.len();
    assert_eq!(f.scene.objects.len(), 1 + 2 * duck_objects);
    assert_eq!(f.camera().unwrap().name, "front");
    // The Duck's own camera, moved with the left duck, looks at it.
    let own = &f.cameras[1];
    let left = f.scene.objects[1].world_from_object;
    let centre = left.transform_point3(f.scene.objects[1].mesh.bounds().center());
    let look = (own.spec.target.unwrap() - own.spec.eye.unwrap()).normalize();
    let to_duck = (centre - own.spec.eye.unwrap()).normalize();
    assert!(look.dot(to_duck) > 0.97, "{look} vs {to_duck}");
}
