//! Golden outputs of scissoring, the procedural cube, the CMYK separations
//! and the SVG wireframe, rendered by the binary at 160x90 and compared with
//! committed files, with each image's threshold from `common::tolerance`
//! and byte equality for the SVG text. Regenerate with
//! `PINHOLE_BLESS=1 cargo test --test golden_misc`, then look at every file.

mod common;
use common::golden_dir;

use std::path::{Path, PathBuf};
use std::process::Command;

const CUBE: &[&str] = &[
    "--shape",
    "cube",
    "--eye",
    "1.3,1.6,1.5",
    "--target",
    "0,0,0",
    "--fov",
    "60",
];

fn render(tmp: &Path, out: &str, flags: &[&str]) -> PathBuf {
    let path = tmp.join(out);
    let o = Command::new(env!("CARGO_BIN_EXE_pinhole"))
        .args(["render", "--size", "160x90", "-o", path.to_str().unwrap()])
        .args(flags)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{out}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    path
}

/// Compares (or, blessing, stores) one produced file; returns a failure.
fn check(produced: &Path, name: &str, bless: bool) -> Option<String> {
    let golden = golden_dir().join(name);
    if bless {
        std::fs::copy(produced, &golden).unwrap();
        return None;
    }
    if name.ends_with(".svg") {
        let want = std::fs::read(&golden)
            .unwrap_or_else(|e| panic!("{}: {e} (run with PINHOLE_BLESS=1)", golden.display()));
        return (std::fs::read(produced).unwrap() != want)
            .then(|| format!("{name}: differs; see {}", produced.display()));
    }
    common::check_png(produced, name, false)
}

#[test]
fn golden_outputs() {
    let bless = std::env::var_os("PINHOLE_BLESS").is_some();
    let tmp = std::env::temp_dir().join(format!("pinhole-golden-misc-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let mut produced: Vec<(PathBuf, String)> = vec![];
    for (name, flags) in [
        (
            "default.raster.scissor.png",
            &["--scissor", "40,20,80,50"][..],
        ),
        (
            "default.trace.scissor.png",
            &["--renderer", "trace", "--scissor", "40,20,80,50"][..],
        ),
        ("cube.raster.phong.png", CUBE),
    ] {
        produced.push((render(&tmp, name, flags), name.to_string()));
    }
    let prefix = tmp.join("sep");
    render(
        &tmp,
        "sep.png",
        &["--cmyk-separations", prefix.to_str().unwrap()],
    );
    for ink in ["c", "m", "y", "k"] {
        produced.push((
            tmp.join(format!("sep.{ink}.png")),
            format!("default.raster.cmyk.{ink}.png"),
        ));
    }
    produced.push((
        render(&tmp, "cube.svg", CUBE),
        "cube.raster.wireframe.svg".to_string(),
    ));
    let failures: Vec<String> = produced
        .iter()
        .filter_map(|(path, name)| check(path, name, bless))
        .collect();
    assert!(failures.is_empty(), "{failures:#?}");
}
