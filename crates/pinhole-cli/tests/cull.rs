//! The binary's scene-graph flags: `--cull-frustum`, `--levels`,
//! `--builtin`, `--stats` culling counts, and `pinhole bench cull`.

use std::path::PathBuf;

mod common;
use common::run;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pinhole-cull-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn ok(args: &[&str]) -> String {
    let o = run(args);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{args:?}: {err}");
    err + &String::from_utf8_lossy(&o.stdout)
}

#[test]
fn culling_on_and_off_write_the_same_bytes() {
    let d = scratch("same");
    for (scene, projection) in [
        (&["--builtin", "field"][..], "perspective"),
        (&["--builtin", "field"][..], "orthographic"),
        (&[][..], "cabinet"),
    ] {
        let mut outs = Vec::new();
        for cull in ["on", "off"] {
            let out = d.join(format!("{cull}-{projection}.png"));
            let mut args = vec!["render", "--size", "96x54", "--projection", projection];
            args.extend_from_slice(scene);
            args.extend_from_slice(&["--cull-frustum", cull, "-o", out.to_str().unwrap()]);
            ok(&args);
            outs.push(std::fs::read(&out).unwrap());
        }
        assert!(
            outs[0] == outs[1],
            "{scene:?} {projection}: culled PNG differs"
        );
    }
}

#[test]
fn culling_on_and_off_write_the_same_svg() {
    let d = scratch("svg");
    let mut outs = Vec::new();
    for cull in ["on", "off"] {
        let out = d.join(format!("{cull}.svg"));
        ok(&[
            "render",
            "--builtin",
            "field",
            "--size",
            "64x36",
            "--cull-frustum",
            cull,
            "-o",
            out.to_str().unwrap(),
        ]);
        outs.push(std::fs::read(&out).unwrap());
    }
    assert!(outs[0] == outs[1], "culled SVG differs");
}

#[test]
fn stats_report_the_culling_counts() {
    let d = scratch("stats");
    let out = d.join("f.png");
    let err = ok(&[
        "render",
        "--builtin",
        "field",
        "--size",
        "96x54",
        "--stats",
        "-o",
        out.to_str().unwrap(),
    ]);
    let line = err.lines().find(|l| l.starts_with("cull:")).expect(&err);
    // "cull: N nodes tested: A outside, B inside, C intersecting; ..."
    let nums: Vec<usize> = line
        .split(|c: char| !c.is_ascii_digit())
        .filter_map(|w| w.parse().ok())
        .collect();
    assert_eq!(nums[0], nums[1] + nums[2] + nums[3], "{line}");
    assert!(nums[1] > 0 && line.contains("triangles culled"), "{line}");
    // Off: no culling line.
    let err = ok(&[
        "render",
        "--builtin",
        "field",
        "--size",
        "32x18",
        "--stats",
        "--cull-frustum",
        "off",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(!err.contains("cull:"), "{err}");
}

#[test]
fn two_levels_on_the_command_line() {
    let d = scratch("levels");
    let out = d.join("t.png");
    let o = out.to_str().unwrap();
    let err = ok(&[
        "render",
        "--builtin",
        "field",
        "--renderer",
        "trace",
        "--size",
        "48x27",
        "--stats",
        "--levels",
        "two",
        "--max-depth",
        "1",
        "-o",
        o,
    ]);
    assert!(
        err.contains("two levels: 4 per-mesh bvh structures"),
        "{err}"
    );
    let err = ok(&[
        "render",
        "--renderer",
        "trace",
        "--size",
        "32x18",
        "--stats",
        "--levels",
        "auto",
        "-o",
        o,
    ]);
    assert!(
        !err.contains("two levels"),
        "the default scene shares no mesh: {err}"
    );
}

#[test]
fn bad_values_fail_in_one_line() {
    let d = scratch("bad");
    let out = d.join("x.png");
    let o = out.to_str().unwrap();
    let model = d.join("m.obj");
    std::fs::write(&model, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    for (args, needle) in [
        (
            vec!["render", "--cull-frustum", "maybe", "-o", o],
            "--cull-frustum",
        ),
        (vec!["render", "--levels", "three", "-o", o], "--levels"),
        (vec!["render", "--builtin", "moon", "-o", o], "--builtin"),
        (
            vec![
                "render",
                model.to_str().unwrap(),
                "--builtin",
                "field",
                "-o",
                o,
            ],
            "--builtin",
        ),
        (vec!["bench", "cull", "--grid", "0"], "field"),
        (vec!["bench", "cull", "--frames", "0"], "--frames"),
    ] {
        let r = run(&args);
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(!r.status.success(), "{args:?} succeeded");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        let lines: Vec<_> = err.lines().filter(|l| !l.trim().is_empty()).collect();
        assert_eq!(lines.len(), 1, "{args:?}: {err}");
        assert!(lines[0].contains(needle), "{args:?}: {err}");
        assert!(!out.exists());
    }
}

#[test]
fn bench_cull_runs_and_checks_the_images() {
    let out = ok(&[
        "bench", "cull", "--grid", "16", "--size", "64x36", "--frames", "1", "--trace",
    ]);
    let line = out.lines().find(|l| l.starts_with('{')).expect(&out);
    let v: serde_json::Value = serde_json::from_str(line).unwrap();
    assert_eq!(v["identical"], true);
    assert_eq!(v["instances"], 16 * 16 + 16);
    assert!(v["nodes"]["outside"].as_u64().unwrap() > 0, "{v}");
    assert_eq!(v["trace"]["two"]["mesh_builds"], 4);
    assert!(
        v["trace"]["same_hit_fraction"].as_f64().unwrap() >= 0.999,
        "{v}"
    );
}
