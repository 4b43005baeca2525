//! Scene description files: every documented key (the documentation's
//! tables against the parser's own lists of keys, and a file using them
//! all), errors at exact lines and columns, the transform order, the
//! examples of docs/SCENE-FORMAT.md parsed and rendered.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{BVec3, Vec3, Vec4};
use pinhole::camera::{Camera, ProjectionKind};
use pinhole::frame::FrameBuffer;
use pinhole::math::transform::*;
use pinhole::raster::{CullMode, LineAlgorithm, RasterView, Rasterizer, TriangleAlgorithm};
use pinhole::render::{RenderOptions, Renderer};
use pinhole::scene::file::{self, SceneFile};
use pinhole::scene::{AlphaMode, DrawList, Filter, LightKind, Wrap};
use pinhole::shade::ShadingMode;
use pinhole::trace::accel::AccelKind;
use pinhole::Error;

fn doc() -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/SCENE-FORMAT.md");
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Parses `text` and checks its `[render]` table against the settings
/// table, as the front ends do.
fn parse(text: &str) -> pinhole::Result<SceneFile> {
    let f = file::parse(text, Path::new("test.toml"))?;
    pinhole::render::settings::file_settings(&f.render)?;
    Ok(f)
}

/// The (line, column, message) of the error parsing `text` must give.
fn error_at(text: &str) -> (usize, usize, String) {
    match parse(text) {
        Err(Error::ParseAt {
            file,
            line,
            column,
            message,
        }) => {
            assert_eq!(file, Path::new("test.toml"));
            (line, column, message)
        }
        Err(other) => panic!("expected a located parse error, got {other:?}"),
        Ok(_) => panic!("expected an error for:\n{text}"),
    }
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pinhole-scene-file-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The keys serde lists in its "unknown field" (or "unknown variant")
/// message: the parser's own list of what a table accepts.
fn allowed_keys(message: &str) -> BTreeSet<String> {
    let after = message
        .split_once("expected ")
        .unwrap_or_else(|| panic!("no list of keys in: {message}"))
        .1;
    after
        .split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect()
}

/// The keys in the first column of the first table after the heading
/// `heading` in the documentation.
fn documented_keys(doc: &str, heading: &str) -> BTreeSet<String> {
    let mut lines = doc
        .lines()
        .skip_while(|l| l.trim_start_matches('#').trim() != heading);
    assert!(
        lines.next().is_some(),
        "no heading '{heading}' in SCENE-FORMAT.md"
    );
    let keys: BTreeSet<String> = lines
        .skip_while(|l| !l.starts_with('|'))
        .take_while(|l| l.starts_with('|'))
        .skip(2)
        .map(|row| {
            let cell = row.split('|').nth(1).unwrap().trim();
            cell.trim_matches('`').to_string()
        })
        .collect();
    assert!(!keys.is_empty(), "no table under '{heading}'");
    keys
}

#[test]
fn every_table_of_the_documentation_lists_exactly_the_keys_the_parser_accepts() {
    let doc = doc();
    // A documentation heading, and a file with an unknown key (or, for the
    // transform operations, an unknown operation) in that table.
    let probes: [(&str, &str); 19] = [
        ("Top level", "zzz = 1"),
        (
            "`focus`",
            "focus = { min = [0, 0, 0], max = [1, 1, 1], zzz = 1 }",
        ),
        ("`[render]`", "[render]\nzzz = 1"),
        ("`[[camera]]`", "[[camera]]\nzzz = 1"),
        ("`[[light]]`", "[[light]]\ntype = \"point\"\nzzz = 1"),
        ("`[material.NAME]`", "[material.m]\nzzz = 1"),
        (
            "`texture`",
            "[material.m]\ntexture = { file = \"a.png\", zzz = 1 }",
        ),
        (
            "`checker`",
            "[material.m]\ntexture = { checker = { zzz = 1 } }",
        ),
        ("`grid`", "[material.m]\ntexture = { grid = { zzz = 1 } }"),
        ("`[mesh.NAME]`", "[mesh.m]\nzzz = 1"),
        ("`plane`", "[mesh.m]\nplane = { zzz = 1 }"),
        ("`cube`", "[mesh.m]\ncube = { zzz = 1 }"),
        ("`uv_sphere`", "[mesh.m]\nuv_sphere = { zzz = 1 }"),
        ("`cylinder` and `cone`", "[mesh.m]\ncone = { zzz = 1 }"),
        ("`torus`", "[mesh.m]\ntorus = { zzz = 1 }"),
        ("`[[node]]`", "[[node]]\nzzz = 1"),
        ("Transforms", "[[node]]\ntransform = [{ zzz = 1 }]"),
        ("`[[sphere]]`", "[[sphere]]\nzzz = 1"),
        ("`[[plane]]`", "[[plane]]\nzzz = 1"),
    ];
    for (heading, probe) in probes {
        let (_, _, message) = error_at(probe);
        assert!(message.contains("zzz"), "{heading}: {message}");
        assert_eq!(
            documented_keys(&doc, heading),
            allowed_keys(&message),
            "{heading}: documentation vs parser"
        );
    }
    // The operation tables.
    for (heading, probe) in [
        ("`rotate`", "[[node]]\ntransform = [{ rotate = { axis = [0, 1, 0], degrees = 1, zzz = 1 } }]"),
        ("`shear`", "[[node]]\ntransform = [{ shear = { zzz = 1 } }]"),
        ("`look_at`", "[[node]]\ntransform = [{ look_at = { eye = [0, 0, 1], target = [0, 0, 0], zzz = 1 } }]"),
    ] {
        let (_, _, message) = error_at(probe);
        assert_eq!(documented_keys(&doc, heading), allowed_keys(&message), "{heading}");
    }
    // The cylinder's table is the cone's.
    let (_, _, message) = error_at("[mesh.m]\ncylinder = { zzz = 1 }");
    assert_eq!(
        documented_keys(&doc, "`cylinder` and `cone`"),
        allowed_keys(&message)
    );
    // The node's geometry keys are the mesh table's plus `mesh`.
    let mut mesh_keys = documented_keys(&doc, "`[mesh.NAME]`");
    mesh_keys.insert("mesh".into());
    assert!(documented_keys(&doc, "`[[node]]`").is_superset(&mesh_keys));
}

/// Writes a tiny OBJ (one triangle) and a 2x2 PNG beside the scene file.
fn write_assets(dir: &Path) {
    std::fs::write(dir.join("tri.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let img = image::RgbaImage::from_raw(
        2,
        2,
        vec![
            255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 128,
        ],
    )
    .unwrap();
    img.save(dir.join("tex.png")).unwrap();
}

const ALL_KEYS: &str = r#"
ambient = [0.1, 0.2, 0.3]
background = 0.25
focus = { min = [-1, -2, -3], max = [1, 2, 3] }
active_camera = "side"

[render]
renderer = "trace"
accel = "kdtree"
shading = "gouraud"
cull = "front"
wireframe = true
triangle_algorithm = "scanline"
line_algorithm = "dda"
size = "640x360"
samples = 4
max_depth = 3
aperture = 0.05
focus_distance = 4.5
shadows = "off"
visibility = "painter"

[[camera]]
name = "front"

[[camera]]
name = "side"
eye = [5, 1, 0]
target = [0, 1, 0]
up = [0, 0, 1]
fov = 30
near = 0.5
far = 50
projection = "cabinet"

[[light]]
type = "point"
position = [1, 2, 3]
color = [1, 0.5, 0.25]
intensity = 2
attenuation = [1, 0.1, 0.01]

[[light]]
type = "directional"
direction = [0, -2, 0]
color = 0.5

[[light]]
type = "spot"
position = [0, 5, 0]
direction = [0, -1, 0]
cone_angle = 20
falloff = 4
attenuation = [0.5, 0, 0]

[material.all]
color = [0.5, 0.5, 0.5]
ambient = [0.1, 0.1, 0.1]
diffuse = [0.6, 0.5, 0.4]
specular = [0.3, 0.2, 0.1]
shininess = 12
emissive = [0.01, 0.02, 0.03]
opacity = 0.5
reflectivity = 0.25
ior = 1.33
alpha_mode = "mask"
alpha_cutoff = 0.3
double_sided = true
texture = { file = "tex.png", srgb = false, filter = "nearest", min_filter = "bilinear", mag_filter = "nearest", wrap = "clamp", wrap_u = "mirror", wrap_v = "repeat" }

[material.plain]
texture = "tex.png"

[material.checked]
texture = { checker = { squares = 2, a = [1, 0, 0], b = 0, size = 4 }, filter = "nearest" }

[material.lined]
texture = { grid = { cells = 2, line = 1, background = [0, 0, 1], size = 8, line_width = 2 } }

[material.default_checker]
texture = { checker = {} }

[mesh.tri]
file = "tri.obj"

[mesh.p]
plane = { size_x = 2, size_z = 3, subdivisions = 2 }

[mesh.c]
cube = { size = 2 }

[mesh.s]
uv_sphere = { radius = 0.5, segments = 8, rings = 4 }

[mesh.cy]
cylinder = { radius = 0.5, height = 2, segments = 6 }

[mesh.co]
cone = { radius = 0.5, height = 2, segments = 5 }

[mesh.t]
torus = { major = 1, minor = 0.2, segments = 6, sides = 4 }

[[node]]
name = "parent"
transform = [
    { translate = [1, 2, 3] },
    { rotate_x = 10 },
    { rotate_y = 20 },
    { rotate_z = 30 },
    { rotate = { axis = [1, 1, 0], degrees = 40, center = [0, 1, 0] } },
    { scale = [1, 2, 3] },
    { scale = 0.5 },
    { shear = { xy = 0.1, xz = 0.2, yx = 0.3, yz = 0.4, zx = 0.5, zy = 0.6 } },
    { reflect = "xz" },
    { reflect_plane = [0, 1, 0, -1] },
    { look_at = { eye = [0, 0, 5], target = [0, 0, 0], up = [0, 1, 0] } },
    { matrix = [[1, 0, 0, 1], [0, 1, 0, 2], [0, 0, 1, 3], [0, 0, 0, 1]] },
]
mesh = "tri"
material = "all"

[[node.children]]
name = "file child"
file = "tri.obj"

[[node.children]]
plane = { size_x = 1 }

[[node.children]]
cube = {}

[[node.children]]
uv_sphere = { segments = 6, rings = 3 }

[[node.children]]
cylinder = {}

[[node.children]]
cone = {}

[[node.children]]
torus = { sides = 3 }
children = [{ name = "grandchild", mesh = "c", material = "plain" }]

[[sphere]]
name = "ball"
center = [0, 1, 0]
radius = 0.5
material = "all"

[[plane]]
name = "ground"
point = [0, -1, 0]
normal = [0, 2, 0]
material = "plain"
"#;

#[test]
fn a_file_using_every_key_builds_the_scene_it_describes() {
    let dir = temp_dir("all");
    write_assets(&dir);
    let path = dir.join("all.toml");
    std::fs::write(&path, ALL_KEYS).unwrap();
    let f = file::load(&path).unwrap();
    let s = &f.scene;
    assert_eq!(s.ambient, Vec3::new(0.1, 0.2, 0.3));
    assert_eq!(s.background, Vec3::splat(0.25));
    let focus = s.focus.unwrap();
    assert_eq!(
        (focus.min, focus.max),
        (Vec3::new(-1.0, -2.0, -3.0), Vec3::new(1.0, 2.0, 3.0))
    );

    let mut r = RenderOptions::default();
    for (setting, value) in pinhole::render::settings::file_settings(&f.render).unwrap() {
        setting.apply(&mut r, &value).unwrap();
    }
    assert_eq!(r.renderer, Renderer::Trace);
    assert_eq!(r.accel, AccelKind::Kdtree);
    assert_eq!(r.shading, ShadingMode::Gouraud);
    assert_eq!(r.cull, CullMode::Front);
    assert!(r.wireframe);
    assert_eq!(r.triangle_algorithm, TriangleAlgorithm::Scanline);
    assert_eq!(r.line_algorithm, LineAlgorithm::Dda);
    assert_eq!(f.render.size, Some((640, 360)));
    assert_eq!((r.samples, r.max_depth), (4, 3));
    assert_eq!((r.aperture, r.focus_distance), (0.05, Some(4.5)));
    assert!(!r.shadows);
    assert_eq!(r.visibility, pinhole::raster::Visibility::Painter);

    assert_eq!(f.cameras.len(), 2);
    assert_eq!(f.active_camera, Some(1));
    let front = &f.cameras[0];
    assert_eq!(
        (
            front.spec.eye,
            front.spec.target,
            front.spec.near,
            front.spec.far
        ),
        (None, None, None, None)
    );
    assert_eq!(
        (front.spec.up, front.spec.fov_degrees, front.spec.projection),
        (Vec3::Y, 40.0, ProjectionKind::Perspective)
    );
    let c = f.camera().unwrap();
    assert_eq!(c.name, "side");
    assert_eq!(
        (c.spec.eye, c.spec.target, c.spec.up),
        (Some(Vec3::new(5.0, 1.0, 0.0)), Some(Vec3::Y), Vec3::Z)
    );
    assert_eq!(
        (
            c.spec.fov_degrees,
            c.spec.near,
            c.spec.far,
            c.spec.projection
        ),
        (30.0, Some(0.5), Some(50.0), ProjectionKind::Cabinet)
    );

    assert_eq!(s.lights.len(), 3);
    assert_eq!(
        s.lights[0].kind,
        LightKind::Point {
            position: Vec3::new(1.0, 2.0, 3.0)
        }
    );
    assert_eq!(s.lights[0].color, Vec3::new(2.0, 1.0, 0.5));
    assert_eq!(s.lights[0].attenuation, [1.0, 0.1, 0.01]);
    assert_eq!(
        s.lights[1].kind,
        LightKind::Directional {
            direction: Vec3::NEG_Y
        }
    );
    assert_eq!(s.lights[1].color, Vec3::splat(0.5));
    assert_eq!(
        s.lights[2].kind,
        LightKind::Spot {
            position: Vec3::new(0.0, 5.0, 0.0),
            direction: Vec3::NEG_Y,
            cone_angle: 20f32.to_radians(),
            falloff: 4.0
        }
    );
    assert_eq!(
        (s.lights[2].color, s.lights[2].attenuation),
        (Vec3::ONE, [0.5, 0.0, 0.0])
    );

    // The root, a parent with 7 children, a grandchild.
    assert_eq!(s.nodes.len(), 10);
    assert_eq!(s.nodes[1].name, "parent");
    assert_eq!(s.nodes[1].children.len(), 7);
    let names: Vec<_> = s.nodes[2..].iter().map(|n| n.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "file child",
            "plane",
            "cube",
            "uv_sphere",
            "cylinder",
            "cone",
            "torus",
            "grandchild"
        ]
    );
    assert_eq!(s.nodes[9].parent, Some(8));
    assert_eq!(s.objects.len(), 9);
    let tri = |o: usize| s.objects[o].mesh.triangle_count();
    assert_eq!(tri(0), 1); // tri.obj
    assert_eq!(tri(1), 1); // the same file, read once
    assert!(Arc::ptr_eq(&s.objects[0].mesh, &s.objects[1].mesh));
    assert_eq!(tri(2), 2); // plane, 1 subdivision
    assert_eq!(tri(3), 12); // cube
    assert_eq!(tri(4), 2 * 6 * 2); // uv_sphere, 6 segments, 3 rings
    assert_eq!(s.objects[8].mesh.bounds().max, Vec3::splat(1.0)); // cube size 2

    // The material with every key.
    let m = &s.objects[0].materials[0];
    assert_eq!(m.name, "all");
    assert_eq!(m.ambient, Vec3::splat(0.1));
    assert_eq!(m.diffuse, Vec3::new(0.6, 0.5, 0.4));
    assert_eq!(m.specular, Vec3::new(0.3, 0.2, 0.1));
    assert_eq!((m.shininess, m.opacity, m.ior), (12.0, 0.5, 1.33));
    assert_eq!(m.emissive, Vec3::new(0.01, 0.02, 0.03));
    assert_eq!(m.reflectivity, Vec3::splat(0.25));
    assert_eq!(m.alpha_mode, AlphaMode::Mask(0.3));
    assert!(m.double_sided);
    let map = m.diffuse_map.as_ref().unwrap();
    assert_eq!((map.texture.width(), map.texture.height()), (2, 2));
    // srgb = false: 128/255 alpha and the colour bytes taken as linear.
    assert_eq!(map.texture.texel(0, 0), Vec4::new(1.0, 0.0, 0.0, 1.0));
    assert_eq!(map.sampler.min_filter, Filter::Bilinear);
    assert_eq!(map.sampler.mag_filter, Filter::Nearest);
    assert_eq!(
        (map.sampler.wrap_u, map.sampler.wrap_v),
        (Wrap::Mirror, Wrap::Repeat)
    );
    // `texture = "tex.png"`: sRGB decoded, default sampler.
    let plain = &s.objects[8].materials[0];
    assert_eq!(plain.name, "plain");
    let pmap = plain.diffuse_map.as_ref().unwrap();
    assert_eq!(pmap.texture.texel(1, 1).w, 128.0 / 255.0);
    assert_eq!(pmap.sampler, Default::default());
    // The file child without a material keeps the OBJ's (the default).
    assert_eq!(
        s.objects[1].materials[0],
        pinhole::scene::Material::default()
    );

    // The parent's transform is the product of the twelve operations,
    // the last on the left.
    let r40 = about_point(
        Vec3::Y,
        rotation_axis(Vec3::new(1.0, 1.0, 0.0), 40f32.to_radians()).unwrap(),
    );
    let ops = [
        translation(Vec3::new(1.0, 2.0, 3.0)),
        rotation_x(10f32.to_radians()),
        rotation_y(20f32.to_radians()),
        rotation_z(30f32.to_radians()),
        r40,
        scaling(Vec3::new(1.0, 2.0, 3.0)),
        scaling(Vec3::splat(0.5)),
        shear(0.1, 0.2, 0.3, 0.4, 0.5, 0.6),
        reflection(BVec3::new(true, false, true)),
        reflection_plane(Vec4::new(0.0, 1.0, 0.0, -1.0)).unwrap(),
        pinhole::camera::View::look_at(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, Vec3::Y)
            .unwrap()
            .world_from_view(),
        translation(Vec3::new(1.0, 2.0, 3.0)),
    ];
    let want = ops[1..].iter().fold(ops[0], |m, op| *op * m);
    assert_eq!(s.nodes[1].local, want);
    assert_eq!(s.objects[0].world_from_object, want);
    // Children compose under it.
    assert_eq!(s.objects[2].world_from_object, want);
    assert_eq!(s.objects[8].world_from_object, want);

    assert_eq!(s.spheres.len(), 1);
    assert_eq!(
        (
            s.spheres[0].name.as_str(),
            s.spheres[0].center,
            s.spheres[0].radius
        ),
        ("ball", Vec3::Y, 0.5)
    );
    assert_eq!(s.spheres[0].material.name, "all");
    assert_eq!(s.planes.len(), 1);
    assert_eq!(
        (s.planes[0].point, s.planes[0].normal),
        (Vec3::NEG_Y, Vec3::Y)
    );
    assert_eq!(s.planes[0].material.name, "plain");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn transforms_apply_in_the_order_written() {
    let f = parse(
        "[[node]]\ncube = {}\ntransform = [{ scale = 2 }, { rotate_z = 90 }, { translate = [1, 0, 0] }]\n\
         [[node]]\ncube = {}\ntransform = [{ translate = [1, 0, 0] }, { rotate_z = 90 }, { scale = 2 }]\n",
    )
    .unwrap();
    let s = scaling(Vec3::splat(2.0));
    let r = rotation_z(90f32.to_radians());
    let t = translation(Vec3::X);
    assert_eq!(f.scene.objects[0].world_from_object, t * (r * s));
    assert_eq!(f.scene.objects[1].world_from_object, s * (r * t));
    // The point (1, 0, 0): scaled to (2, 0, 0), turned to (0, 2, 0), moved to (1, 2, 0).
    let p = f.scene.objects[0]
        .world_from_object
        .transform_point3(Vec3::X);
    assert!(p.abs_diff_eq(Vec3::new(1.0, 2.0, 0.0), 1e-6), "{p}");
    // The other way: moved to (2, 0, 0), turned to (0, 2, 0), scaled to (0, 4, 0).
    let q = f.scene.objects[1]
        .world_from_object
        .transform_point3(Vec3::X);
    assert!(q.abs_diff_eq(Vec3::new(0.0, 4.0, 0.0), 1e-6), "{q}");
}

#[test]
fn children_compose_after_their_parents_and_instances_share_one_mesh() {
    let f = parse(
        "[mesh.m]\ncube = {}\n\
         [[node]]\ntransform = [{ translate = [10, 0, 0] }]\n\
         [[node.children]]\nmesh = \"m\"\ntransform = [{ rotate_y = 90 }, { translate = [0, 1, 0] }]\n\
         [[node.children.children]]\nmesh = \"m\"\ntransform = [{ scale = 3 }]\n",
    )
    .unwrap();
    let s = &f.scene;
    let parent = translation(Vec3::new(10.0, 0.0, 0.0));
    let child = translation(Vec3::Y) * rotation_y(90f32.to_radians());
    assert_eq!(s.objects[0].world_from_object, parent * child);
    assert_eq!(
        s.objects[1].world_from_object,
        parent * child * scaling(Vec3::splat(3.0))
    );
    assert!(Arc::ptr_eq(&s.objects[0].mesh, &s.objects[1].mesh));
}

#[test]
fn errors_name_the_line_and_column() {
    let cases: [(&str, (usize, usize), &str); 16] = [
        // TOML syntax: an unclosed string.
        ("ambient = 0.1\nbackground = \"dark\n", (2, 19), "string"),
        // An unknown key in [render], listing the allowed ones.
        (
            "[render]\nsize = \"64x64\"\nshadng = \"phong\"\n",
            (3, 1),
            "unknown field `shadng`, expected one of `renderer`",
        ),
        // A wrong type.
        (
            "[material.m]\ncolor = \"red\"\n",
            (2, 9),
            "expected a number or an array of three numbers",
        ),
        ("[[camera]]\nfov = [40]\n", (2, 7), "invalid type"),
        // Bad values.
        (
            "[[camera]]\nname = \"c\"\n  fov = 200\n",
            (3, 9),
            "fov 200 is outside (0, 180) degrees",
        ),
        (
            "[render]\nsamples = 0\n",
            (2, 11),
            "samples: must be at least 1, got 0",
        ),
        (
            "[render]\nshading = \"shiny\"\n",
            (2, 11),
            "unknown shading mode 'shiny'",
        ),
        (
            "[render]\nvisibility = \"raycast\"\n",
            (2, 14),
            "visibility: unknown visibility 'raycast' (expected zbuffer, painter, newell or bsp)",
        ),
        (
            "[[camera]]\nprojection = \"fisheye\"\n",
            (2, 14),
            "unknown projection 'fisheye' (expected perspective, orthographic, cavalier, cabinet or isometric)",
        ),
        (
            "[[node]]\nuv_sphere = { radius = -1 }\n",
            (2, 13),
            "sphere radius",
        ),
        (
            "[[node]]\ncube = {}\ntransform = [{ translate = [1, 0, 0] }, { scale = [1, 0, 1] }]\n",
            (3, 41),
            "singular",
        ),
        (
            "[[node]]\ncube = { size = nan }\n",
            (2, 17),
            "the number NaN is not finite",
        ),
        ("[[node]]\ncube = { size = 1e40 }\n", (2, 17), "too large"),
        // References.
        (
            "[[node]]\ncube = {}\nmaterial = \"gold\"\n",
            (3, 12),
            "no material named 'gold' (materials: none)",
        ),
        (
            "[[node]]\nmesh = \"teapot\"\n",
            (2, 8),
            "no mesh named 'teapot'",
        ),
        // A missing mesh file.
        (
            "[[node]]\nname = \"bunny\"\nfile = \"no-such-bunny.obj\"\n",
            (3, 8),
            "mesh file 'no-such-bunny.obj': cannot read",
        ),
    ];
    let mut wrong = Vec::new();
    for (text, (line, column), needle) in cases {
        let (l, c, message) = error_at(text);
        if (l, c) != (line, column) || !message.contains(needle) || message.contains('\n') {
            wrong.push(format!(
                "{text:?}: got {l}:{c}: {message}; want {line}:{column}: ...{needle}..."
            ));
        }
    }
    assert!(wrong.is_empty(), "{wrong:#?}");
    // Columns count characters, not bytes.
    let (l, c, _) = error_at("[material.\"é\"]\ncolor = 1\n  zzz = 1\n");
    assert_eq!((l, c), (3, 3));
    let (l, c, _) = error_at("[material.m] # é é\ncolor = \"é\"\n");
    assert_eq!((l, c), (2, 9));
}

#[test]
fn light_types_reject_keys_that_are_not_theirs_and_need_theirs() {
    let (l, c, m) =
        error_at("[[light]]\ntype = \"point\"\nposition = [0, 1, 0]\ncone_angle = 10\n");
    assert_eq!((l, c), (4, 14));
    assert!(m.contains("a point light has no 'cone_angle'"), "{m}");
    let (_, _, m) = error_at("[[light]]\ntype = \"spot\"\nposition = [0, 1, 0]\n");
    assert!(m.contains("a spot light needs 'direction'"), "{m}");
    let (l, c, m) = error_at("[[light]]\ntype = \"directional\"\ndirection = [0, 0, 0]\n");
    assert_eq!((l, c), (3, 13));
    assert!(m.contains("zero vector"), "{m}");
    let (_, _, m) = error_at("[[light]]\ntype = \"laser\"\n");
    assert!(
        m.contains("unknown light kind 'laser' (expected point, directional or spot)"),
        "{m}"
    );
}

#[test]
fn a_node_holds_one_geometry_and_names_its_camera() {
    let (l, c, m) = error_at("[[node]]\ncube = {}\ntorus = {}\n");
    assert_eq!((l, c), (3, 9));
    assert!(m.contains("'cube' and 'torus' are both given"), "{m}");
    let (l, c, m) = error_at("active_camera = \"top\"\n[[camera]]\nname = \"front\"\n");
    assert_eq!((l, c), (1, 17));
    assert!(
        m.contains("no camera named 'top' (cameras: 'front')"),
        "{m}"
    );
}

#[test]
fn the_load_error_of_a_missing_file_is_io() {
    let e = file::load(Path::new("/no/such/scene.toml")).unwrap_err();
    assert!(matches!(e, Error::Io { .. }), "{e:?}");
}

#[test]
fn deep_nesting_is_an_error_not_a_crash() {
    let mut text = String::from("[[node]]\nchildren = ");
    for _ in 0..10_000 {
        text.push_str("[{ children = ");
    }
    assert!(parse(&text).is_err());
}

/// The ```toml block after the marker `<!-- example: NAME -->`.
fn doc_example(doc: &str, name: &str) -> String {
    let marker = format!("<!-- example: {name} -->");
    let after = doc
        .split_once(&marker)
        .unwrap_or_else(|| panic!("no {marker}"))
        .1;
    let body = after.split_once("```toml\n").unwrap().1;
    body.split_once("```").unwrap().0.to_string()
}

fn render(f: &SceneFile, w: u32, h: u32) -> FrameBuffer {
    let c = f.camera().unwrap();
    let camera = Camera::from_parts(
        c.spec.eye.unwrap(),
        c.spec.target.unwrap(),
        c.spec.up,
        c.spec.projection,
        c.spec.fov_degrees.to_radians(),
        w as f32 / h as f32,
        c.spec.near.unwrap_or(0.1),
        c.spec.far.unwrap_or(100.0),
    )
    .unwrap();
    let draw = DrawList::from_scene(&f.scene);
    let mut fb = FrameBuffer::new(w, h).unwrap();
    Rasterizer::new()
        .render(
            &draw,
            &RasterView::from_camera(&camera),
            &Default::default(),
            &mut fb,
            None,
        )
        .unwrap();
    fb
}

#[test]
fn the_documented_hierarchy_example_parses_and_renders() {
    let text = doc_example(&doc(), "hierarchy");
    let copy = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/examples/hierarchy.toml");
    assert_eq!(
        std::fs::read_to_string(copy).unwrap(),
        text,
        "docs/examples/hierarchy.toml differs from SCENE-FORMAT.md's example"
    );
    let f = parse(&text).unwrap();
    let s = &f.scene;
    assert_eq!(s.objects.len(), 7);
    let balls: Vec<_> = s
        .objects
        .iter()
        .filter(|o| o.name.contains("ball"))
        .collect();
    assert_eq!(balls.len(), 4);
    assert!(balls.iter().all(|b| Arc::ptr_eq(&b.mesh, &balls[0].mesh)));
    // The right ball hangs from the arm, turned 30° about y.
    let right = s.objects.iter().find(|o| o.name == "right ball").unwrap();
    let centre = right.world_from_object.transform_point3(Vec3::ZERO);
    let a = 30f32.to_radians();
    assert!(
        centre.abs_diff_eq(Vec3::new(1.5 * a.cos(), 1.3, -1.5 * a.sin()), 1e-5),
        "{centre}"
    );
    assert_eq!(f.render.size, Some((320, 180)));
    let fb = render(&f, 160, 90);
    let background = s.background;
    let covered = (0..90)
        .flat_map(|y| (0..160).map(move |x| (x, y)))
        .filter(|&(x, y)| fb.pixel(x, y) != background)
        .count();
    assert!(covered > 160 * 90 / 3, "only {covered} pixels drawn");
    // Red balls are visible: some pixel is clearly red.
    assert!((0..90).any(|y| (0..160).any(|x| {
        let p = fb.pixel(x, y);
        p.x > 2.0 * p.y && p.x > 0.1
    })));
}

#[test]
fn the_mirrored_ball_faces_outwards() {
    // A reflection reverses the winding; the draw list swaps it back, so the
    // mirrored ball's triangles face the way its normals do.
    let f = parse(
        "[[node]]\nuv_sphere = { segments = 8, rings = 4 }\ntransform = [{ reflect = \"z\" }, { translate = [0, 0, -3] }]\n",
    )
    .unwrap();
    let d = DrawList::from_scene(&f.scene);
    for t in &d.triangles[..d.mesh_triangles] {
        let [a, b, c] = t.map(|i| d.positions[i as usize]);
        let n = (b - a).cross(c - a);
        let centre = (a + b + c) / 3.0 - Vec3::new(0.0, 0.0, -3.0);
        assert!(n.dot(centre) > 0.0, "a triangle faces inwards");
    }
}

#[test]
fn the_documented_default_scene_is_the_built_in_file() {
    let text = doc_example(&doc(), "default");
    assert_eq!(
        text,
        file::DEFAULT_SCENE,
        "docs/SCENE-FORMAT.md's copy is stale"
    );
    let f = file::default_scene_file();
    assert_eq!(f.cameras.len(), 1);
    assert_eq!(f.camera().unwrap().spec.eye, None);
    assert_eq!(f.scene.objects.len(), 7);
    assert_eq!(f.scene.spheres.len(), 1);
    assert_eq!(f.scene.lights.len(), 3);
}

#[test]
fn procedural_textures_are_the_library_checker_and_grid() {
    use pinhole::scene::Texture;
    let f = parse(
        "[material.c]\ntexture = { checker = { squares = 2, a = [1, 0, 0], b = 0, size = 4 }, filter = \"nearest\" }\n\
         [material.g]\ntexture = { grid = { cells = 2, line = 1, background = [0, 0, 1], size = 8, line_width = 2 } }\n\
         [material.d]\ntexture = { checker = {} }\n\
         [[node]]\ncube = {}\nmaterial = \"c\"\n[[node]]\ncube = {}\nmaterial = \"g\"\n[[node]]\ncube = {}\nmaterial = \"d\"\n",
    )
    .unwrap();
    let map = |o: usize| f.scene.objects[o].materials[0].diffuse_map.clone().unwrap();
    let same = |got: &Texture, want: &Texture| {
        assert_eq!((got.width(), got.height()), (want.width(), want.height()));
        for y in 0..want.height() {
            for x in 0..want.width() {
                assert_eq!(got.texel(x, y), want.texel(x, y), "texel {x},{y}");
            }
        }
    };
    let c = map(0);
    same(
        &c.texture,
        &Texture::checker(2, Vec3::X, Vec3::ZERO, 4).unwrap(),
    );
    assert_eq!(c.texture.texel(0, 0), Vec4::new(1.0, 0.0, 0.0, 1.0));
    assert_eq!(c.texture.texel(2, 0), Vec4::new(0.0, 0.0, 0.0, 1.0));
    assert_eq!(c.sampler.mag_filter, Filter::Nearest);
    same(
        &map(1).texture,
        &Texture::grid(2, Vec3::ONE, Vec3::Z, 8, 2).unwrap(),
    );
    same(
        &map(2).texture,
        &Texture::checker(8, Vec3::splat(0.9), Vec3::splat(0.12), 512).unwrap(),
    );
    // One image per texture; srgb is for files; the library's checks at the table.
    let (l, c, m) = error_at("[material.m]\ntexture = { file = \"a.png\", checker = {} }\n");
    assert_eq!((l, c), (2, 39));
    assert!(m.contains("'file' and 'checker' are both given"), "{m}");
    let (_, _, m) = error_at("[material.m]\ntexture = { grid = {}, srgb = false }\n");
    assert!(m.contains("'srgb' applies to image files only"), "{m}");
    let (l, c, m) = error_at("[material.m]\ntexture = { checker = { squares = 3, size = 8 } }\n");
    assert_eq!((l, c), (2, 23));
    assert!(m.contains("checker"), "{m}");
    let (_, _, m) = error_at("[material.m]\ntexture = { wrap = \"clamp\" }\n");
    assert!(m.contains("needs one of 'file', 'checker', 'grid'"), "{m}");
}

/// A node's `sphere` and `infinite_plane` hang on the graph: their world
/// forms follow the node's transforms (and its parents'); a sphere under
/// an uneven scale, a sphere with a second geometry, and a zero normal
/// are errors at their places.
#[test]
fn analytic_shapes_on_nodes_follow_their_nodes() {
    let f = parse(
        r#"
[[node]]
name = "arm"
transform = [{ scale = 2 }, { translate = [1, 0, 0] }]

[[node.children]]
name = "ball"
sphere = { radius = 0.5, center = [0, 1, 0] }
transform = [{ rotate_z = 90 }]

[[node.children]]
name = "wall"
infinite_plane = { normal = [0, 0, 1], point = [0, 0, -3] }
"#,
    )
    .unwrap();
    let s = &f.scene;
    assert_eq!(s.spheres.len(), 1);
    let ball = &s.spheres[0];
    // (0, 1, 0) turned 90° about z is (−1, 0, 0), doubled, moved by +x.
    assert!(
        ball.center.abs_diff_eq(Vec3::new(-1.0, 0.0, 0.0), 1e-5),
        "{}",
        ball.center
    );
    assert!((ball.radius - 1.0).abs() < 1e-5);
    assert_eq!(ball.name, "ball");
    let wall = &s.planes[0];
    assert!(wall.normal.abs_diff_eq(Vec3::Z, 1e-6));
    assert!(wall.point.abs_diff_eq(Vec3::new(1.0, 0.0, -6.0), 1e-5));
    assert_eq!(s.analytic.len(), 2);

    let (line, _, message) = error_at(
        r#"
[[node]]
transform = [{ scale = [1, 2, 1] }]
sphere = { radius = 1 }
"#,
    );
    assert_eq!(line, 4);
    assert!(message.contains("ellipsoid"), "{message}");
    let (line, _, message) = error_at("[[node]]\ncube = { size = 1 }\nsphere = { radius = 1 }\n");
    assert!(line == 2 || line == 3, "{line}: {message}");
    assert!(
        message.contains("sphere") && message.contains("cube"),
        "{message}"
    );
    let (line, _, message) = error_at("[[node]]\ninfinite_plane = { normal = [0, 0, 0] }\n");
    assert_eq!(line, 2);
    assert!(message.contains("zero"), "{message}");
}

/// `docs/examples/spheres-on-nodes.toml` (the README's example of
/// analytic leaves) parses: two balls on the arm's children, turned with
/// it, and the floor plane on its node.
#[test]
fn the_spheres_on_nodes_example_parses() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/examples/spheres-on-nodes.toml");
    let f = file::load(&path).unwrap();
    let s = &f.scene;
    assert_eq!(
        (s.spheres.len(), s.planes.len(), s.analytic.len()),
        (2, 1, 3)
    );
    let turn = rotation_y(30f32.to_radians());
    let want = turn.transform_point3(Vec3::new(-1.2, 0.0, 0.0)) + Vec3::new(0.0, 0.6, 0.0);
    assert!(
        s.spheres[0].center.abs_diff_eq(want, 1e-5),
        "{}",
        s.spheres[0].center
    );
    assert!((s.spheres[1].radius - 0.5).abs() < 1e-6);
    s.validate().unwrap();
}
