//! Scene files through the binary: `pinhole render scene.toml`, `pinhole
//! scene --print-default` (and the round trip of what it prints), the file's
//! settings as defaults that flags override, one-line located errors.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_pinhole"))
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pinhole-cli-scene-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("the binary runs")
}

fn ok(args: &[&str]) -> Output {
    let o = run(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Renders with `args` to `dir/name` and returns the PNG's bytes.
fn render(dir: &Path, name: &str, args: &[&str]) -> Vec<u8> {
    let out = dir.join(name);
    let mut all = vec!["render", "-o", s(&out)];
    all.extend_from_slice(args);
    ok(&all);
    std::fs::read(&out).unwrap()
}

fn size_of(png: &[u8]) -> (u32, u32) {
    let img = image::load_from_memory(png).unwrap();
    (img.width(), img.height())
}

#[test]
fn print_default_prints_the_built_in_file_and_it_parses_back_to_the_same_scene() {
    let o = ok(&["scene", "--print-default"]);
    let text = String::from_utf8(o.stdout).unwrap();
    assert_eq!(text, pinhole::scene::file::DEFAULT_SCENE);
    let d = scratch("roundtrip");
    let path = d.join("default.toml");
    std::fs::write(&path, &text).unwrap();
    let parsed = pinhole::scene::file::load(&path).unwrap();
    // Debug prints every f32 exactly, so equal text is the same scene.
    assert_eq!(
        format!("{:?}", parsed.scene),
        format!("{:?}", pinhole::scene::default::scene())
    );
    // And the binary renders the printed file as it renders the built-in one.
    let a = render(&d, "a.png", &["--size", "96x54"]);
    let b = render(&d, "b.png", &[s(&path), "--size", "96x54"]);
    assert_eq!(a, b);
    // `pinhole scene FILE` checks and summarises.
    let o = ok(&["scene", s(&path)]);
    let line = String::from_utf8(o.stdout).unwrap();
    assert!(
        line.contains("7 mesh instances")
            && line.contains("3 lights")
            && line.contains("'default'"),
        "{line}"
    );
}

const SCENE: &str = r#"
background = [0.1, 0.1, 0.2]

[[camera]]
name = "near"
eye = [0, 1.5, 4]
target = [0, 0.5, 0]
fov = 50

[[camera]]
name = "far"
eye = [0, 3, 12]
target = [0, 0.5, 0]

[render]
size = [64, 48]
shading = "normals"

[[light]]
type = "directional"
direction = [-1, -1, -1]

[material.red]
color = [0.8, 0.1, 0.1]

[mesh.tri]
file = "tri.obj"

[[node]]
cube = { size = 1 }
material = "red"
transform = [{ rotate_y = 25 }, { translate = [0, 0.5, 0] }]

[[node]]
mesh = "tri"
transform = [{ translate = [1, 0, 0] }]
"#;

fn scene_dir(name: &str) -> (PathBuf, PathBuf) {
    let d = scratch(name);
    std::fs::write(d.join("tri.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let path = d.join("scene.toml");
    std::fs::write(&path, SCENE).unwrap();
    (d, path)
}

#[test]
fn render_takes_the_file_settings_and_flags_override_them() {
    let (d, path) = scene_dir("override");
    let p = s(&path);
    // The file's size and shading.
    let file = render(&d, "file.png", &[p]);
    assert_eq!(size_of(&file), (64, 48));
    assert_eq!(file, render(&d, "same.png", &[p, "--shading", "normals"]));
    // A flag wins over the file, key by key.
    assert_eq!(
        size_of(&render(&d, "size.png", &[p, "--size", "40x30"])),
        (40, 30)
    );
    let phong = render(&d, "phong.png", &[p, "--shading", "phong"]);
    assert_ne!(file, phong);
    assert_eq!(
        phong,
        render(
            &d,
            "phong2.png",
            &[p, "--shading", "phong", "--size", "64x48"]
        )
    );
    // The active camera is the first; --eye moves it, as active_camera does.
    let far = render(&d, "eye.png", &[p, "--eye", "0,3,12"]);
    assert_ne!(file, far);
    let with_far = SCENE.replacen("background", "active_camera = \"far\"\nbackground", 1);
    let far_path = d.join("far.toml");
    std::fs::write(&far_path, with_far).unwrap();
    // The far camera has the default fov, 40.
    assert_eq!(
        render(&d, "eye50.png", &[p, "--eye", "0,3,12", "--fov", "40"]),
        render(&d, "far.png", &[s(&far_path)])
    );
    // The renderer setting: trace via the flag.
    let traced = render(
        &d,
        "trace.png",
        &[p, "--renderer", "trace", "--shading", "phong"],
    );
    assert_eq!(size_of(&traced), (64, 48));
}

/// A clean failure: non-zero exit, one stderr line containing `needle`, no
/// panic, no output file.
fn assert_fails(args: &[&str], needle: &str, out: &Path) {
    let o = run(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{args:?} succeeded: {err}");
    assert!(!err.contains("panicked"), "{err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{args:?}: want one error line, got {err:?}");
    assert!(lines[0].contains(needle), "'{}' lacks '{needle}'", lines[0]);
    assert!(!out.exists(), "{} left behind", out.display());
}

#[test]
fn malformed_scene_files_give_one_located_error_and_no_image() {
    let (d, path) = scene_dir("bad");
    let out = d.join("out.png");
    let o = s(&out);
    let cases = [
        // An unknown key, with the allowed ones.
        (
            SCENE.replace("shading = \"normals\"", "shadng = \"normals\""),
            ":17:1: unknown field `shadng`, expected one of",
        ),
        // A wrong type.
        (
            SCENE.replace("fov = 50", "fov = \"wide\""),
            ":8:7: invalid type: string \"wide\"",
        ),
        // A bad value.
        (
            SCENE.replace("fov = 50", "fov = 190"),
            ":8:7: fov 190 is outside (0, 180) degrees",
        ),
        // A missing mesh file.
        (
            SCENE.replace("tri.obj", "gone.obj"),
            ":27:8: mesh file 'gone.obj': cannot read",
        ),
        // TOML syntax.
        (SCENE.replace("[render]", "[render"), ":15:8:"),
    ];
    for (text, needle) in cases {
        std::fs::write(&path, &text).unwrap();
        let want = format!("error: {}{needle}", path.display());
        assert_fails(&["render", s(&path), "-o", o], &want, &out);
        assert_fails(&["scene", s(&path)], &want, &out);
    }
    assert_fails(&["scene"], "--print-default", &out);
}

#[test]
fn the_file_visibility_reaches_the_rasterizer_unless_the_flag_says_otherwise() {
    let d = scratch("vis");
    let path = d.join("v.toml");
    std::fs::write(
        &path,
        "[[camera]]\neye = [3, 2, 4]\ntarget = [0, 0, 0]\n[render]\nvisibility = \"painter\"\nsize = [64, 48]\n[[node]]\ncube = {}\n",
    )
    .unwrap();
    let out = d.join("v.png");
    let o = ok(&["render", s(&path), "-o", s(&out), "--stats"]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("painter"));
    let o = ok(&[
        "render",
        s(&path),
        "-o",
        s(&out),
        "--stats",
        "--visibility",
        "zbuffer",
    ]);
    assert!(!String::from_utf8_lossy(&o.stderr).contains("painter"));
}

#[test]
fn the_file_shadows_switch_reaches_the_rasterizer_unless_the_flag_says_otherwise() {
    let d = scratch("shadows");
    let path = d.join("s.toml");
    std::fs::write(
        &path,
        "[[camera]]\neye = [3, 2, 4]\ntarget = [0, 0, 0]\n[render]\nshadows = \"off\"\nsize = [64, 48]\n[[light]]\ntype = \"point\"\nposition = [2, 4, 3]\n[[node]]\ncube = {}\n",
    )
    .unwrap();
    let out = d.join("s.png");
    let stats = |extra: &[&str]| {
        let mut args = vec!["render", s(&path), "-o", s(&out), "--stats"];
        args.extend_from_slice(extra);
        String::from_utf8_lossy(&ok(&args).stderr).into_owned()
    };
    let off = stats(&[]);
    assert!(off.contains("shadows: none"), "{off}");
    let on = stats(&["--shadows", "on", "--shadow-map-size", "64"]);
    assert!(on.contains("depth passes of 64x64"), "{on}");
}

#[test]
fn gltf_files_in_scene_files_fail_with_one_located_line_and_no_image() {
    let (d, path) = scene_dir("gltf-bad");
    let out = d.join("out.png");
    std::fs::write(d.join("bad.glb"), b"glTF\x02\x00\x00\x00truncated").unwrap();
    let cases = [
        ("gone.gltf", ":27:8: mesh file 'gone.gltf': cannot read"),
        (
            "tri.fbx",
            ":27:8: mesh file 'tri.fbx': the model format '.fbx' is not supported (supported: obj, ply, stl, gltf, glb)",
        ),
        ("bad.glb", ":27:8: mesh file 'bad.glb': "),
    ];
    for (file, needle) in cases {
        std::fs::write(&path, SCENE.replace("tri.obj", file)).unwrap();
        let want = format!("error: {}{needle}", path.display());
        assert_fails(&["render", s(&path), "-o", s(&out)], &want, &out);
    }
}
