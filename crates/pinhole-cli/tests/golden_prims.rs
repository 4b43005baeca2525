//! Golden images of glTF points and lines over triangles
//! (`tests/data/lines.gltf`, written by `tests/data/lines_gltf.py`): the
//! rasterizer and the ray tracer, which composites the same lines over its
//! image. Same comparison as `golden.rs` (more than 2 codes in a channel
//! is a bad pixel; more than 0.2 % bad pixels fails); regenerate with
//! `PINHOLE_BLESS=1 cargo test -p pinhole-cli --test golden_prims` and look
//! at the images before committing them. Also `--stats`' counts.

use std::path::PathBuf;
use std::process::Command;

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
    let bless = std::env::var_os("PINHOLE_BLESS").is_some();
    let tmp = std::env::temp_dir().join(format!("pinhole-golden-prims-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let mut failures = Vec::new();
    for (name, flags) in [
        ("lines.raster.phong", &[][..]),
        ("lines.trace.phong", &["--renderer", "trace"][..]),
    ] {
        let out = tmp.join(format!("{name}.png"));
        run(&out, flags);
        let golden = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("tests/golden")
            .join(format!("{name}.png"));
        if bless {
            std::fs::copy(&out, &golden).unwrap();
            continue;
        }
        let want = image::open(&golden)
            .unwrap_or_else(|e| panic!("{}: {e} (run with PINHOLE_BLESS=1)", golden.display()))
            .to_rgb8();
        let got = image::open(&out).unwrap().to_rgb8();
        assert_eq!(want.dimensions(), got.dimensions(), "{name}");
        let bad = want
            .pixels()
            .zip(got.pixels())
            .filter(|(a, b)| a.0.iter().zip(b.0).any(|(x, y)| x.abs_diff(y) > 2))
            .count();
        let limit = (want.width() * want.height()) as usize / 500;
        if bad > limit {
            failures.push(format!(
                "{name}: {bad} pixels differ (limit {limit}); see {}",
                out.display()
            ));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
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
