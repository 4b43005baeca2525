//! The binary's exit statuses, one per group of error (the README's
//! table): each case runs the real binary and checks the status, that
//! stderr is exactly one line naming the problem, and that no output file
//! is left.

use std::path::{Path, PathBuf};

mod common;
use common::run;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pinhole-cli-exit-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs `args`, which must fail with `status` and one stderr line holding
/// every needle; `out` must not exist afterwards.
fn fails_with(args: &[&str], status: i32, needles: &[&str], out: &Path) {
    let o = run(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(status), "{args:?}: {err}");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(
        lines.len(),
        1,
        "{args:?}: want exactly one line, got {err:?}"
    );
    assert!(lines[0].starts_with("error: "), "{args:?}: {}", lines[0]);
    for n in needles {
        assert!(lines[0].contains(n), "{args:?}: '{}' lacks '{n}'", lines[0]);
    }
    assert!(!out.exists(), "{args:?} left {}", out.display());
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn usage_errors_exit_2() {
    let d = scratch("usage");
    let out = d.join("out.png");
    fails_with(
        &["render", "--no-such-flag", "-o", s(&out)],
        2,
        &["--no-such-flag"],
        &out,
    );
    fails_with(
        &["render", "--renderer", "maybe", "-o", s(&out)],
        2,
        &["--renderer", "trace"],
        &out,
    );
}

#[test]
fn a_missing_model_exits_66() {
    let d = scratch("missing");
    let out = d.join("out.png");
    let model = d.join("nowhere.obj");
    fails_with(
        &["render", s(&model), "-o", s(&out)],
        66,
        &["nowhere.obj"],
        &out,
    );
}

#[test]
fn an_unreadable_model_exits_74() {
    // A folder named like a model: it exists, but cannot be read as a file
    // (permissions would not stop a test run as root).
    let d = scratch("unreadable");
    let out = d.join("out.png");
    let model = d.join("folder.obj");
    std::fs::create_dir_all(&model).unwrap();
    fails_with(
        &["render", s(&model), "-o", s(&out)],
        74,
        &["folder.obj"],
        &out,
    );
}

#[test]
fn malformed_models_exit_65() {
    let d = scratch("malformed");
    let out = d.join("out.png");
    let obj = d.join("bad.obj");
    std::fs::write(&obj, "v 0 0 0\nv 1 0 0\nf 1 2 3\n").unwrap();
    fails_with(
        &["render", s(&obj), "-o", s(&out)],
        65,
        &["bad.obj:3"],
        &out,
    );
    let ply = d.join("bad.ply");
    std::fs::write(
        &ply,
        "ply\nformat ascii 1.0\nelement vertex many\nend_header\n",
    )
    .unwrap();
    fails_with(&["render", s(&ply), "-o", s(&out)], 65, &["bad.ply"], &out);
}

#[test]
fn a_bad_setting_exits_64() {
    let d = scratch("setting");
    let out = d.join("out.png");
    fails_with(
        &["render", "--fov", "200", "-o", s(&out)],
        64,
        &["--fov 200"],
        &out,
    );
    let svg = d.join("out.svg");
    fails_with(
        &["render", "--renderer", "trace", "-o", s(&svg)],
        64,
        &["--renderer raster"],
        &svg,
    );
}

#[test]
fn an_absurd_size_exits_69() {
    let d = scratch("limits");
    let out = d.join("out.png");
    for size in ["100000x100000", "20000x20000"] {
        fails_with(
            &["render", "--size", size, "-o", s(&out)],
            69,
            &[size, "too large"],
            &out,
        );
    }
    // A thread count outside the settings table's range is refused while
    // the flags are parsed: a usage error, as every refused flag value.
    fails_with(
        &["render", "--threads", "5000", "-o", s(&out)],
        2,
        &["--threads", "1..=1024, got 5000"],
        &out,
    );
}

#[test]
fn an_output_that_cannot_be_created_exits_73() {
    let d = scratch("output");
    let out = d.join("no-such-folder").join("out.png");
    fails_with(
        &["render", "--size", "64x36", "-o", s(&out)],
        73,
        &["out.png", "does not exist"],
        &out,
    );
    // A folder as the output: refused before any work, the folder kept.
    let folder = d.join("folder.png");
    std::fs::create_dir_all(&folder).unwrap();
    let o = run(&["render", "--size", "64x36", "-o", s(&folder)]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(73), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("is a directory"), "{err}");
    assert!(folder.is_dir());
    // The depth array's folder too, and then no image either.
    let image = d.join("image.png");
    let depth = d.join("no-such-folder").join("d.npy");
    fails_with(
        &[
            "render",
            "--size",
            "64x36",
            "-o",
            s(&image),
            "--depth-out",
            s(&depth),
        ],
        73,
        &["d.npy", "does not exist"],
        &image,
    );
}
