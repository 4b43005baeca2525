//! `pinhole render` on glTF files: `.glb` and `.gltf` render like the same
//! geometry in OBJ, `--camera-index` picks a file's camera, warnings are
//! printed once, and bad files fail with one clear line and no output.

use std::path::{Path, PathBuf};

use serde_json::{json, Value};

mod common;
use common::run;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pinhole-cli-gltf-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> String {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p.to_string_lossy().into_owned()
}

/// The tetrahedron of `cli.rs`'s format test, counter-clockwise from
/// outside, as glTF JSON and its buffer; `extra` edits the JSON.
fn tetrahedron(extra: impl FnOnce(&mut Value)) -> (Value, Vec<u8>) {
    let v: [f32; 12] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    let ix: [u16; 12] = [0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3];
    let mut bin: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
    bin.extend(ix.iter().flat_map(|x| x.to_le_bytes()));
    let mut doc = json!({
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "buffers": [{"byteLength": bin.len()}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 48},
            {"buffer": 0, "byteOffset": 48, "byteLength": 24}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 1]},
            {"bufferView": 1, "componentType": 5123, "count": 12, "type": "SCALAR"}
        ]
    });
    extra(&mut doc);
    (doc, bin)
}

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

/// Renders `flags` to `dir/name.png` at 96x64, asserting success; returns
/// the image and stderr.
fn render_ok(dir: &Path, name: &str, flags: &[&str]) -> (image::RgbImage, String) {
    let out = dir.join(format!("{name}.png"));
    let mut a = vec!["render", "--size", "96x64", "-o", out.to_str().unwrap()];
    a.extend_from_slice(flags);
    let o = run(&a);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{flags:?}: {err}");
    (image::open(&out).unwrap().to_rgb8(), err)
}

/// Which pixels differ from the background (top-left) pixel.
fn mask(img: &image::RgbImage) -> Vec<bool> {
    let bg = *img.get_pixel(0, 0);
    img.pixels().map(|p| *p != bg).collect()
}

/// One error line naming every needle, non-zero exit, no output file.
fn assert_fails(args: &[&str], needles: &[&str], out: &Path) {
    let o = run(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{args:?} succeeded: {err}");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{args:?}: want one error line, got {err:?}");
    for n in needles {
        assert!(
            lines[0].contains(n),
            "{args:?}: '{}' does not mention '{n}'",
            lines[0]
        );
    }
    assert!(!out.exists(), "{args:?} left {} behind", out.display());
}

#[test]
fn glb_and_gltf_render_like_the_same_obj() {
    let d = scratch("same");
    let (doc, bin) = tetrahedron(|_| {});
    let glb_path = write(&d, "t.glb", &glb(&doc, &bin));
    let mut ext = doc.clone();
    ext["buffers"][0]["uri"] = json!("t.bin");
    write(&d, "t.bin", &bin);
    let gltf_path = write(&d, "t.gltf", &serde_json::to_vec(&ext).unwrap());
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
    let obj_path = write(&d, "t.obj", obj.as_bytes());
    let (a, err) = render_ok(&d, "glb", &[&glb_path, "--shading", "unlit"]);
    assert!(err.contains("4 triangles"), "{err}");
    let (b, _) = render_ok(&d, "gltf", &[&gltf_path, "--shading", "unlit"]);
    let (c, _) = render_ok(&d, "obj", &[&obj_path, "--shading", "unlit"]);
    assert_eq!(a, b, "the two glTF containers differ");
    // Same geometry, same framing: the same pixels covered.
    assert_eq!(mask(&a), mask(&c));
    assert!(mask(&a).iter().filter(|&&m| m).count() > 400);
    // No lights in the file: the default lights light it (phong is not black).
    let (p, _) = render_ok(&d, "phong", &[&glb_path]);
    assert!(p.pixels().any(|px| px.0.iter().any(|&c| c > 60)));
}

#[test]
fn camera_index_picks_the_files_camera() {
    let d = scratch("camera");
    // A camera on +z looking at the tetrahedron, and an orthographic one
    // 50 units to the side, whose 2x2 view misses it.
    let (doc, bin) = tetrahedron(|doc| {
        doc["cameras"] = json!([
            {"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1, "zfar": 100}},
            {"type": "orthographic", "orthographic": {"xmag": 1, "ymag": 1, "znear": 0.1, "zfar": 100}}
        ]);
        doc["nodes"] = json!([
            {"mesh": 0},
            {"camera": 0, "translation": [0.3, 0.3, 4]},
            {"camera": 1, "translation": [50, 0, 0]}
        ]);
        doc["scenes"] = json!([{"nodes": [0, 1, 2]}]);
    });
    let path = write(&d, "cam.glb", &glb(&doc, &bin));
    let (framed, _) = render_ok(&d, "auto", &[&path, "--shading", "unlit"]);
    let (c0, _) = render_ok(
        &d,
        "c0",
        &[&path, "--shading", "unlit", "--camera-index", "0"],
    );
    let (c1, _) = render_ok(
        &d,
        "c1",
        &[&path, "--shading", "unlit", "--camera-index", "1"],
    );
    let count = |m: Vec<bool>| m.into_iter().filter(|&b| b).count();
    let (nf, n0) = (count(mask(&framed)), count(mask(&c0)));
    assert!(
        n0 > 100 && n0 != nf,
        "camera 0 covers {n0}, auto framing {nf}"
    );
    // Analytic: from (0.3, 0.3, 4) with yfov 0.8 at aspect 1.5, vertex
    // (0, 1, 0) projects to ndc y = 0.7 / (4 tan 0.4) = 0.414, row 18.8;
    // vertex (1, 0, 0) to ndc x = 0.7 / (4 tan 0.4 · 1.5) = 0.276, column
    // 61.2. The silhouette's top row and right column are there.
    let m0 = mask(&c0);
    let top = (0..64).find(|&y| (0..96).any(|x| m0[y * 96 + x])).unwrap();
    let right = (0..96)
        .rev()
        .find(|&x| (0..64).any(|y| m0[y * 96 + x]))
        .unwrap();
    assert!((18..=19).contains(&top), "top row {top}");
    assert!((60..=61).contains(&right), "right column {right}");
    assert_eq!(count(mask(&c1)), 0, "camera 1 sees nothing");
    let out = d.join("bad.png");
    let o = out.to_str().unwrap();
    assert_fails(
        &["render", &path, "--camera-index", "2", "-o", o],
        &["--camera-index 2", "2 cameras", "0..=1"],
        &out,
    );
    let obj = write(&d, "t.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    assert_fails(
        &["render", &obj, "--camera-index", "0", "-o", o],
        &["no cameras"],
        &out,
    );
}

#[test]
fn bad_gltf_files_fail_with_one_line() {
    let d = scratch("bad");
    let out = d.join("out.png");
    let o = out.to_str().unwrap();
    let (doc, bin) = tetrahedron(|_| {});
    let full = glb(&doc, &bin);
    let cut = write(&d, "cut.glb", &full[..full.len() - 7]);
    assert_fails(&["render", &cut, "-o", o], &["cut.glb", "truncated"], &out);
    let (doc, bin) = tetrahedron(|doc| {
        doc["buffers"][0]["uri"] = json!("../outside.bin");
    });
    let _ = bin;
    let esc = write(&d, "esc.gltf", &serde_json::to_vec(&doc).unwrap());
    assert_fails(
        &["render", &esc, "-o", o],
        &["esc.gltf", "leaves the model's folder"],
        &out,
    );
    let (doc, bin) = tetrahedron(|doc| {
        doc["extensionsUsed"] = json!(["EXT_meshopt_compression"]);
        doc["extensionsRequired"] = json!(["EXT_meshopt_compression"]);
    });
    let req = write(&d, "req.glb", &glb(&doc, &bin));
    assert_fails(
        &["render", &req, "-o", o],
        &["req.glb", "EXT_meshopt_compression"],
        &out,
    );
    let (doc, mut bin) = tetrahedron(|_| {});
    bin[48..50].copy_from_slice(&9u16.to_le_bytes());
    let ix = write(&d, "ix.glb", &glb(&doc, &bin));
    assert_fails(
        &["render", &ix, "-o", o],
        &["ix.glb", "index 9 out of range"],
        &out,
    );
    let junk = write(&d, "junk.gltf", b"not json at all");
    assert_fails(&["render", &junk, "-o", o], &["junk.gltf", "JSON"], &out);
}

#[test]
fn optional_extension_warns_once_on_stderr() {
    let d = scratch("warn");
    let (doc, bin) = tetrahedron(|doc| {
        doc["extensionsUsed"] = json!(["KHR_materials_unlit"]);
        doc["materials"] = json!([{"extensions": {"KHR_materials_unlit": {}}}]);
        doc["meshes"][0]["primitives"][0]["material"] = json!(0);
    });
    let path = write(&d, "w.glb", &glb(&doc, &bin));
    let (_, err) = render_ok(&d, "w", &[&path]);
    let warnings: Vec<&str> = err.lines().filter(|l| l.starts_with("warning:")).collect();
    assert_eq!(warnings.len(), 1, "{err}");
    assert!(
        warnings[0].contains("KHR_materials_unlit") && warnings[0].contains("w.glb"),
        "{err}"
    );
}

#[test]
fn sample_models_render() {
    let d = scratch("samples");
    for (model, file) in [
        ("Duck", "glTF-Binary/Duck.glb"),
        ("BoxTextured", "glTF-Embedded/BoxTextured.gltf"),
        ("CesiumMilkTruck", "glTF/CesiumMilkTruck.gltf"),
    ] {
        let Some(path) = common::asset(&format!("gltf/{model}/{file}")) else {
            continue;
        };
        let (img, err) = render_ok(&d, model, &[path.to_str().unwrap()]);
        assert!(
            mask(&img).iter().filter(|&&m| m).count() > 500,
            "{model}: {err}"
        );
    }
}

#[test]
fn normal_maps_flag_turns_the_helmets_maps_off() {
    let Some(path) = common::asset("gltf/DamagedHelmet/glTF-Binary/DamagedHelmet.glb") else {
        return;
    };
    let d = scratch("normal-maps");
    let p = path.to_str().unwrap();
    let (on, _) = render_ok(&d, "on", &[p]);
    let (default, _) = render_ok(&d, "default", &[p, "--normal-maps", "on"]);
    let (off, _) = render_ok(&d, "off", &[p, "--normal-maps", "off"]);
    assert_eq!(on, default, "normal maps are on by default");
    // Same silhouette, different shading.
    assert_eq!(mask(&on), mask(&off));
    let diff: Vec<u8> = on
        .pixels()
        .zip(off.pixels())
        .map(|(a, b)| (0..3).map(|k| a.0[k].abs_diff(b.0[k])).max().unwrap())
        .collect();
    let changed = diff.iter().filter(|&&d| d > 0).count();
    let covered = mask(&on).iter().filter(|&&m| m).count();
    assert!(
        changed * 10 > covered * 4,
        "{changed} of {covered} pixels changed"
    );
    assert!(diff.iter().any(|&d| d > 16), "{:?}", diff.iter().max());
    let out = d.join("bad.png");
    assert_fails(
        &[
            "render",
            p,
            "--normal-maps",
            "maybe",
            "-o",
            out.to_str().unwrap(),
        ],
        &["--normal-maps", "maybe"],
        &out,
    );
}
