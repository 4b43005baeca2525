//! The odd files real tools write, each loaded with one warning per file
//! and kind (issue 18): every file is written here. Points and lines from
//! OBJ `p`/`l` and a face-less PLY are drawn by both renderers.

use std::path::{Path, PathBuf};

use glam::Vec3;
use pinhole::render::{render, RenderOptions, Renderer};
use pinhole::scene::PrimitiveKind;
use pinhole::{CameraSpec, ErrorGroup, LoadedScene};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pinhole-liberal-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(d: &Path, file: &str, bytes: &[u8]) -> PathBuf {
    let p = d.join(file);
    std::fs::write(&p, bytes).unwrap();
    p
}

/// Loads `path`; the scene and its warnings that contain `kind` (there
/// must be exactly one).
fn loads_with_one_warning(path: &Path, kind: &str) -> LoadedScene {
    let loaded = pinhole::load(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let matching: Vec<&String> = loaded
        .warnings
        .iter()
        .filter(|w| w.contains(kind))
        .collect();
    assert_eq!(matching.len(), 1, "{kind}: {:?}", loaded.warnings);
    loaded
}

const TRIANGLE: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

#[test]
fn utf16_with_a_byte_order_mark_is_decoded() {
    let d = dir("utf16");
    for (name, little) in [("le.obj", true), ("be.obj", false)] {
        let mut bytes = if little {
            vec![0xFF, 0xFE]
        } else {
            vec![0xFE, 0xFF]
        };
        for u in format!("# Unicode\n{TRIANGLE}# é ü\n").encode_utf16() {
            bytes.extend(if little {
                u.to_le_bytes()
            } else {
                u.to_be_bytes()
            });
        }
        let loaded = loads_with_one_warning(&write(&d, name, &bytes), "UTF-16");
        assert_eq!(loaded.scene.triangle_count(), 1);
    }
}

#[test]
fn latin1_bytes_in_comments_and_material_names_are_read() {
    let d = dir("latin1");
    write(&d, "m.mtl", b"# mat\xe9riaux\nnewmtl caf\xe9\nKd 1 0 0\n");
    let obj = [
        b"# \xa9 someone\nmtllib m.mtl\n".as_slice(),
        TRIANGLE.as_bytes(),
        b"usemtl caf\xe9\nf 1 3 2\n",
    ]
    .concat();
    let loaded = pinhole::load(&write(&d, "m.obj", &obj)).unwrap();
    let latin: Vec<_> = loaded
        .warnings
        .iter()
        .filter(|w| w.contains("Latin-1"))
        .collect();
    // One for the OBJ, one for the MTL: each file once.
    assert_eq!(latin.len(), 2, "{:?}", loaded.warnings);
    let o = &loaded.scene.objects[0];
    assert!(o
        .materials
        .iter()
        .any(|m| m.name == "café" && m.diffuse == Vec3::X));
    // The second face uses "café" (the first none): the name matched.
    assert_eq!(o.materials[o.mesh.material_ids[1] as usize].name, "café");
}

#[test]
fn an_empty_material_name_and_ni_0_load_with_one_warning_each() {
    let d = dir("mtl");
    write(
        &d,
        "m.mtl",
        b"newmtl\nKd 0 1 0\nNi 0\nnewmtl\nNi 0\nnewmtl b\nNi 1.5\n",
    );
    let obj = format!("mtllib m.mtl\n{TRIANGLE}usemtl b\nf 1 2 3\n");
    let path = write(&d, "m.obj", obj.as_bytes());
    loads_with_one_warning(&path, "without a name");
    let loaded = loads_with_one_warning(&path, "Ni 0");
    let mats = &loaded.scene.objects[0].materials;
    assert_eq!(mats[0].name, "");
    assert_eq!(mats[0].ior, 1.0);
    assert_eq!(mats[1].ior, 1.0);
    assert_eq!(mats[2].ior, 1.5);
}

#[test]
fn number_spellings_of_other_tools_are_read() {
    let d = dir("numbers");
    let obj = "v .5 5. +1e+3\nv 1.5e0 -0. 1000\nv .5 6. 1e3\n\
               vn 1.#QNAN 1.#QNAN 1.#QNAN\nvn -nan 0 1\nvn 0 0 1\n\
               f 1//1 2//2 3//3\n";
    let loaded = loads_with_one_warning(&write(&d, "n.obj", obj.as_bytes()), "not finite");
    let m = &loaded.scene.objects[0].mesh;
    assert_eq!(m.positions[0], Vec3::new(0.5, 5.0, 1000.0));
    assert_eq!(m.positions[1], Vec3::new(1.5, 0.0, 1000.0));
    // The normals are computed: finite and unit.
    assert!(m.normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-5));
    // In an MTL: a nan is understood and ignored, once.
    write(
        &d,
        "m.mtl",
        b"newmtl a\nKd .5 5. +1e-1\nNs 1.#QNAN\nNi -nan\nd 1.#IND\n",
    );
    let path = write(&d, "m.obj", format!("mtllib m.mtl\n{TRIANGLE}").as_bytes());
    let loaded = loads_with_one_warning(&path, "non-finite");
    let mat = &loaded.scene.objects[0].materials[0];
    assert_eq!(mat.diffuse, Vec3::new(0.5, 5.0, 0.1));
}

#[test]
fn partial_vertex_colours_load_and_the_others_are_white() {
    let d = dir("colours");
    let obj = "v 0 0 0 1 0 0\nv 1 0 0\nv 0 1 0 0 0 1\nf 1 2 3\np 1 2 3\n";
    let loaded = loads_with_one_warning(&write(&d, "c.obj", obj.as_bytes()), "no colour");
    assert_eq!(loaded.scene.triangle_count(), 1);
    let p = &loaded.scene.primitives[0].mesh;
    assert_eq!(p.colors, vec![Vec3::X, Vec3::ONE, Vec3::Z]);
}

fn ascii_ply(header_extra: &str, face_list: &str, faces: &str) -> String {
    format!(
        "ply\nformat ascii 1.0\n{header_extra}element vertex 3\nproperty float x\n\
         property float y\nproperty float z\nelement face 1\nproperty list {face_list} vertex_indices\n\
         end_header\n0 0 0\n1 0 0\n0 1 0\n{faces}"
    )
}

#[test]
fn free_text_ply_header_lines_are_skipped() {
    let d = dir("plyheader");
    let ply = ascii_ply(
        "made with ScanTool 3.1\nanother free line\n",
        "uchar int",
        "3 0 1 2\n",
    );
    let loaded = loads_with_one_warning(&write(&d, "h.ply", ply.as_bytes()), "not PLY statements");
    assert_eq!(loaded.scene.triangle_count(), 1);
}

#[test]
fn a_face_list_that_does_not_fit_its_declared_types_is_read_wide() {
    let d = dir("plylist");
    // Indices written as floats in an int list, and counts in a char list.
    for (list, faces) in [
        ("uchar int", "3 0.0 1.0 2.0\n"),
        ("uchar uchar", "3 0 1 2\n"),
    ] {
        let ply = ascii_ply("", list, faces);
        let path = write(&d, "l.ply", ply.as_bytes());
        let loaded = pinhole::load(&path).unwrap_or_else(|e| panic!("{list}: {e}"));
        assert_eq!(loaded.scene.triangle_count(), 1);
    }
    let ply = ascii_ply("", "uchar int", "3 0.0 1.0 2.0\n");
    loads_with_one_warning(&write(&d, "w.ply", ply.as_bytes()), "wider types");
    // Float index types: whole numbers read, with a warning.
    let ply = ascii_ply("", "uchar float", "3 0 1 2\n");
    loads_with_one_warning(&write(&d, "f.ply", ply.as_bytes()), "declared as floats");
    // A fraction stays an error.
    let ply = ascii_ply("", "uchar float", "3 0 1.5 2\n");
    let e = pinhole::load(&write(&d, "g.ply", ply.as_bytes()))
        .err()
        .unwrap();
    assert_eq!(e.group(), ErrorGroup::BadData, "{e}");
}

/// Pixels near white (the points' and lines' unlit colour) in a render of
/// `loaded` by `renderer`, seen from +z.
fn white_pixels(loaded: &LoadedScene, renderer: Renderer) -> usize {
    let mut scene = loaded.scene.clone();
    let camera = CameraSpec {
        eye: Some(Vec3::new(0.5, 0.5, 4.0)),
        target: Some(Vec3::new(0.5, 0.5, 0.0)),
        ..CameraSpec::default()
    }
    .resolve(&scene, 1.0)
    .unwrap();
    pinhole::render::light_if_unlit(&mut scene, &camera);
    let options = RenderOptions {
        renderer,
        ..RenderOptions::default()
    };
    let frame = render(&scene, &camera, 48, 48, &options, None).unwrap();
    frame
        .fb
        .color
        .iter()
        .filter(|c| c.min_element() > 0.9)
        .count()
}

#[test]
fn obj_points_and_lines_and_a_faceless_ply_are_drawn_by_both_renderers() {
    let d = dir("prims");
    let points = write(
        &d,
        "p.obj",
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\np 1 2 3 4\n",
    );
    let lines = write(&d, "l.obj", b"v 0 0 0\nv 1 0 0\nv 1 1 0\nl 1 2 3 -3\n");
    let cloud = write(
        &d,
        "c.ply",
        b"ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n\
          property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n\
          end_header\n0 0 0 255 255 255\n1 0 0 255 255 255\n0 1 0 255 255 255\n1 1 0 255 255 255\n",
    );
    for (path, kind, count, least) in [
        (&points, PrimitiveKind::Points, 4, 4),
        (&lines, PrimitiveKind::Lines, 3, 30),
        (&cloud, PrimitiveKind::Points, 4, 4),
    ] {
        let loaded = pinhole::load(path).unwrap();
        assert_eq!(loaded.scene.triangle_count(), 0);
        assert_eq!(loaded.scene.primitives.len(), 1);
        let p = &loaded.scene.primitives[0].mesh;
        assert_eq!((p.kind, p.count()), (kind, count), "{}", path.display());
        let raster = white_pixels(&loaded, Renderer::Raster);
        let trace = white_pixels(&loaded, Renderer::Trace);
        assert!(raster >= least, "{}: {raster}", path.display());
        assert_eq!(raster, trace, "{}", path.display());
    }
    // Triangles and points in one file: both.
    let both = write(&d, "b.obj", format!("{TRIANGLE}p 1 2\n").as_bytes());
    let loaded = pinhole::load(&both).unwrap();
    assert_eq!(loaded.scene.triangle_count(), 1);
    assert_eq!(loaded.scene.primitives[0].mesh.count(), 2);
}

#[test]
fn nothing_to_draw_stays_an_error() {
    let d = dir("nothing");
    for (name, bytes) in [
        ("v.obj", b"v 0 0 0\nv 1 0 0\n".as_slice()),
        ("e.ply", b"ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n"),
    ] {
        let e = pinhole::load(&write(&d, name, bytes)).err().unwrap();
        assert_eq!(e.group(), ErrorGroup::BadData, "{e}");
        assert!(e.to_string().contains("nothing to draw"), "{e}");
    }
}
