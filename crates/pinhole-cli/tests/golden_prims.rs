//! Golden images of glTF points and lines over triangles
//! (`tests/data/lines.gltf`, written by `tests/data/lines_gltf.py`): the
//! rasterizer and the ray tracer, which composites the same lines over its
//! image. The comparison is `common::check_png`'s, and the two differ by a
//! stated amount (`the_traced_lines_scene_is_not_the_rasterized_one`); regenerate with
//! `PINHOLE_BLESS=1 cargo test -p pinhole-cli --test golden_prims` and look
//! at the images before committing them. Also `--stats`' counts.

use std::path::PathBuf;
use std::process::Command;

mod common;

const VIEW: [&str; 6] = [
    "--size",
    "240x180",
    "--eye",
    "2.2,2.0,3.4",
    "--target",
    "0,0.5,0",
];

fn data() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/lines.gltf")
}

fn run(out: &std::path::Path, flags: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_pinhole"))
        .args(["render", "-o", out.to_str().unwrap()])
        .arg(data())
        .args(VIEW)
        .args(flags)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{stderr}");
    stderr
}

#[test]
fn lines_and_points_golden_images() {
    let bless = common::blessing();
    let tmp = std::env::temp_dir().join(format!("pinhole-golden-prims-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let mut failures = Vec::new();
    for (name, flags) in [
        ("lines.raster.phong", &[][..]),
        ("lines.trace.phong", &["--renderer", "trace"][..]),
    ] {
        let out = tmp.join(format!("{name}.png"));
        run(&out, flags);
        failures.extend(common::check_png(&out, &format!("{name}.png"), bless));
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The same lines over differently shaded triangles: the traced image's
/// shadow rays and the rasterizer's shadow maps differ in at least 40
/// pixels (74 today), so a tracer that drew the rasterizer's frame, or the
/// reverse, fails here and against its golden (whose tolerance is 30).
#[test]
fn the_traced_lines_scene_is_not_the_rasterized_one() {
    let tmp = std::env::temp_dir().join(format!("pinhole-prims-differ-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let (r, t) = (tmp.join("r.png"), tmp.join("t.png"));
    run(&r, &[]);
    run(&t, &["--renderer", "trace"]);
    let open = |p: &std::path::Path| image::open(p).unwrap().to_rgb8();
    let bad = common::bad_pixels(&open(&r), &open(&t), 2);
    assert!(bad >= 40, "{bad} pixels differ");
}

#[test]
fn stats_count_the_lines_and_points() {
    let tmp = std::env::temp_dir().join(format!("pinhole-prims-stats-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    // 12 box edges + 160 helix segments + a 48-segment loop; 15×15 dots
    // and 8 corners.
    for renderer in ["raster", "trace"] {
        let stderr = run(
            &tmp.join(format!("{renderer}.png")),
            &["--stats", "--renderer", renderer],
        );
        assert!(
            stderr.contains("points and lines: 220 lines (220 drawn")
                && stderr.contains("233 points"),
            "{renderer}: {stderr}"
        );
    }
}
