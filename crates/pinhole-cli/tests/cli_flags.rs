//! The binary's flags as a whole: a flag the chosen renderer ignores is
//! said to be ignored (one warning line each, only when given on the command
//! line), and a bad value of any enumerated flag is one error line that
//! names the accepted values.

use std::path::{Path, PathBuf};

mod common;
use common::run;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pinhole-cli-flags-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Renders a small cube with `args`, which must succeed; the stderr lines
/// that are warnings.
fn warnings(dir: &Path, args: &[&str]) -> Vec<String> {
    let out = dir.join("out.png");
    let mut all = vec!["render", "--size", "32x24", "-o", s(&out)];
    all.extend_from_slice(args);
    let o = run(&all);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{all:?}: {err}");
    err.lines()
        .filter(|l| l.contains("warning"))
        .map(str::to_owned)
        .collect()
}

/// The rasterizer's own flags, each with a valid value (none for a switch).
const RASTER_ONLY: [(&str, Option<&str>); 7] = [
    ("--visibility", Some("bsp")),
    ("--triangle-algorithm", Some("scanline")),
    ("--cull", Some("none")),
    ("--wireframe", None),
    ("--cull-frustum", Some("off")),
    ("--shadow-filter", Some("none")),
    ("--shadow-map-size", Some("64")),
];

/// The ray tracer's own flags, each with a valid value.
const TRACE_ONLY: [(&str, Option<&str>); 6] = [
    ("--accel", Some("grid")),
    ("--max-depth", Some("2")),
    ("--samples", Some("2")),
    ("--aperture", Some("0.01")),
    ("--focus-distance", Some("2")),
    ("--levels", Some("two")),
];

fn flag_args<'a>(flag: &'a str, value: Option<&'a str>) -> Vec<&'a str> {
    std::iter::once(flag).chain(value).collect()
}

#[test]
fn each_flag_the_chosen_renderer_ignores_gets_one_warning() {
    let d = scratch("ignored");
    for (renderer, flags, own, other) in [
        ("trace", &RASTER_ONLY[..], "rasterizer", "ray tracer"),
        ("raster", &TRACE_ONLY[..], "ray tracer", "rasterizer"),
    ] {
        for &(flag, value) in flags {
            let mut args = vec!["--shape", "cube", "--renderer", renderer];
            args.extend(flag_args(flag, value));
            let w = warnings(&d, &args);
            assert_eq!(
                w,
                [format!(
                    "warning: {flag} is a {own} flag: the {other} ignores it"
                )],
                "{args:?}"
            );
        }
        // All of them at once: one line each.
        let mut args = vec!["--shape", "cube", "--renderer", renderer];
        for &(flag, value) in flags {
            args.extend(flag_args(flag, value));
        }
        let w = warnings(&d, &args);
        assert_eq!(w.len(), flags.len(), "{w:#?}");
        for &(flag, _) in flags {
            assert!(
                w.iter()
                    .any(|l| l.starts_with(&format!("warning: {flag} "))),
                "{flag}: {w:#?}"
            );
        }
    }
}

#[test]
fn no_warning_when_every_flag_given_is_read() {
    let d = scratch("read");
    // Each renderer with its own flags, and flags both read.
    let shared = [
        "--shape",
        "cube",
        "--shadows",
        "off",
        "--line-algorithm",
        "dda",
        "--shading",
        "flat",
        "--texture-filter",
        "nearest",
        "--stats",
    ];
    for (renderer, flags) in [("raster", &RASTER_ONLY[..]), ("trace", &TRACE_ONLY[..])] {
        let mut args = vec!["--renderer", renderer];
        args.extend_from_slice(&shared);
        for &(flag, value) in flags {
            args.extend(flag_args(flag, value));
        }
        assert_eq!(warnings(&d, &args), Vec::<String>::new(), "{args:?}");
        // Defaults alone are not "given".
        assert_eq!(
            warnings(&d, &["--renderer", renderer, "--shape", "cube"]),
            Vec::<String>::new()
        );
    }
}

#[test]
fn a_scene_files_settings_are_not_given_flags_but_its_renderer_counts() {
    let d = scratch("scene");
    let scene = d.join("s.toml");
    std::fs::write(
        &scene,
        "[render]\nrenderer = \"trace\"\nvisibility = \"bsp\"\nwireframe = true\n\n\
         [[sphere]]\ncenter = [0, 0, 0]\nradius = 1\n",
    )
    .unwrap();
    // The file's raster settings under its own ray tracer: nothing to say.
    assert_eq!(warnings(&d, &[s(&scene)]), Vec::<String>::new());
    // A flag given under the file's renderer is.
    assert_eq!(
        warnings(&d, &[s(&scene), "--triangle-algorithm", "scanline"]),
        ["warning: --triangle-algorithm is a rasterizer flag: the ray tracer ignores it"]
    );
    // The command line's renderer overrides the file's.
    assert_eq!(
        warnings(&d, &[s(&scene), "--renderer", "raster", "--samples", "3"]),
        ["warning: --samples is a ray tracer flag: the rasterizer ignores it"]
    );
}

/// Every enumerated flag of every subcommand, with a value it refuses and
/// the values it accepts (at least one of which the error must name).
const ENUMERATED: [(&[&str], &str, &[&str]); 24] = [
    (
        &["render"],
        "--shape",
        &["cube", "sphere", "torus", "cylinder", "cone"],
    ),
    (
        &["render"],
        "--projection",
        &[
            "perspective",
            "orthographic",
            "cavalier",
            "cabinet",
            "isometric",
        ],
    ),
    (
        &["render"],
        "--shading",
        &["flat", "gouraud", "phong", "unlit", "normals", "depth"],
    ),
    (&["render"], "--cull", &["back", "front", "none"]),
    (
        &["render"],
        "--line-algorithm",
        &["dda", "integer", "midpoint"],
    ),
    (
        &["render"],
        "--triangle-algorithm",
        &["halfspace", "scanline"],
    ),
    (
        &["render"],
        "--visibility",
        &["zbuffer", "painter", "newell", "bsp"],
    ),
    (&["render"], "--renderer", &["raster", "trace"]),
    (
        &["render"],
        "--accel",
        &["none", "grid", "hgrid", "octree", "kdtree", "bvh"],
    ),
    (&["render"], "--cull-frustum", &["on", "off"]),
    (&["render"], "--levels", &["auto", "one", "two"]),
    (
        &["render"],
        "--builtin",
        &["default", "field", "stadium", "lights"],
    ),
    (
        &["render"],
        "--texture-filter",
        &["nearest", "bilinear", "trilinear"],
    ),
    (
        &["render"],
        "--texture-wrap",
        &["repeat", "clamp", "mirror"],
    ),
    (&["render"], "--normal-maps", &["on", "off"]),
    (&["render"], "--shadows", &["on", "off"]),
    (&["render"], "--shadow-filter", &["none", "pcf"]),
    (&["render"], "--shadow-map-size", &["auto"]),
    (&["bench", "trace"], "--rays", &["coherent", "incoherent"]),
    (
        &["bench", "trace"],
        "--accel",
        &["none", "grid", "hgrid", "octree", "kdtree", "bvh"],
    ),
    (&["bench", "trace"], "--levels", &["auto", "one", "two"]),
    (
        &["bench", "shadows"],
        "--builtin",
        &["default", "field", "stadium", "lights"],
    ),
    (&["bench", "shadows"], "--shadow-filter", &["none", "pcf"]),
    (&["scanout"], "--mode", &["640x480@60", "1920x1080@60"]),
];

#[test]
fn a_bad_value_of_any_enumerated_flag_is_one_line_naming_the_accepted_values() {
    let d = scratch("values");
    let out = d.join("never.png");
    for (command, flag, accepted) in ENUMERATED {
        for bad in ["maybe", "cubic", "border"] {
            let mut args = command.to_vec();
            args.extend([flag, bad]);
            if command == ["render"] {
                args.extend(["-o", s(&out)]);
            }
            let o = run(&args);
            let err = String::from_utf8_lossy(&o.stderr);
            assert!(!o.status.success(), "{args:?} succeeded: {err}");
            assert!(!err.contains("panicked"), "{args:?}: {err}");
            let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
            assert_eq!(lines.len(), 1, "{args:?}: want one line, got {err:?}");
            let line = lines[0];
            assert!(line.starts_with("error: ") && line.contains(flag), "{line}");
            let words: Vec<&str> = line
                .split(|c: char| !(c.is_alphanumeric() || c == '@'))
                .collect();
            let named: Vec<&&str> = accepted.iter().filter(|v| words.contains(v)).collect();
            assert!(
                !named.is_empty(),
                "{args:?}: '{line}' names no accepted value"
            );
            // A closed list is named whole (the scan-out modes are open: a
            // custom timing is accepted too).
            if flag != "--mode" {
                assert_eq!(named.len(), accepted.len(), "{args:?}: '{line}'");
            }
        }
    }
    assert!(!out.exists());
}
