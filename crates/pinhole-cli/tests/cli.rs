//! Drives the `pinhole` binary: every flag of `render`, and every bad input
//! the issue lists, each of which must give one error line, a non-zero
//! exit, no panic and no output file.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_pinhole"))
}

/// A fresh scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pinhole-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("the binary runs")
}

/// Asserts a clean failure: non-zero exit, exactly one stderr line that
/// contains every `needles` (case-insensitive), no panic, no output file.
fn assert_fails(args: &[&str], needles: &[&str], out: &Path) {
    let o = run(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{args:?} succeeded: {err}");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{args:?}: want one error line, got {err:?}");
    for n in needles {
        assert!(
            lines[0].to_lowercase().contains(&n.to_lowercase()),
            "{args:?}: '{}' does not mention '{n}'",
            lines[0]
        );
    }
    assert!(!out.exists(), "{args:?} left {} behind", out.display());
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> String {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p.to_string_lossy().into_owned()
}

const TRIANGLE_OBJ: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

#[test]
fn bad_inputs_fail_cleanly() {
    let d = scratch("bad");
    let out = d.join("out.png");
    let o = out.to_str().unwrap();
    let good = write(&d, "good.obj", TRIANGLE_OBJ.as_bytes());
    let missing = d.join("missing.obj");
    let cases: Vec<(Vec<String>, Vec<&str>)> = vec![
        (vec![missing.to_string_lossy().into()], vec!["missing.obj"]),
        (vec![d.to_string_lossy().into()], vec![d.to_str().unwrap()]),
        (vec![write(&d, "idx.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")], vec!["idx.obj"]),
        (vec![write(&d, "zero.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n")], vec!["zero.obj"]),
        (vec![write(&d, "text.obj", b"v 0 zero 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")], vec!["text.obj"]),
        (vec![write(&d, "nan.obj", b"v 0 nan 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")], vec!["nan.obj"]),
        (vec![write(&d, "inf.obj", b"v 0 inf 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")], vec!["inf.obj"]),
        (
            vec![write(
                &d,
                "text.ply",
                b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n",
            )],
            vec!["text.ply"],
        ),
        (
            vec![write(
                &d,
                "range.ply",
                b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n",
            )],
            vec!["range.ply"],
        ),
        (
            vec![write(
                &d,
                "short.ply",
                b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n\0\0\0\0\0\0",
            )],
            vec!["short.ply"],
        ),
        (vec![write(&d, "short.stl", &[0u8; 90])], vec!["short.stl"]),
        (vec![good.clone(), "--size".into(), "0x0".into()], vec!["0x0"]),
        (vec![good.clone(), "--size".into(), "100000x10".into()], vec!["100000x10"]),
        (vec![good.clone(), "--size".into(), "wide".into()], vec!["wide"]),
        (
            vec![good.clone(), "--eye".into(), "0,5,0".into(), "--target".into(), "0,0,0".into()],
            vec!["up"],
        ),
        (vec![good.clone(), "--fov".into(), "0".into()], vec!["fov"]),
        (vec![good.clone(), "--fov".into(), "180".into()], vec!["fov"]),
        (vec![good.clone(), "--fov".into(), "-20".into()], vec!["fov"]),
        (vec![good.clone(), "--near".into(), "0".into()], vec!["near"]),
        (vec![good.clone(), "--near".into(), "-1".into()], vec!["near"]),
        (vec![good.clone(), "--near".into(), "5".into(), "--far".into(), "2".into()], vec!["near"]),
        (vec![good.clone(), "--eye".into(), "1,2".into()], vec!["1,2"]),
        (vec![good.clone(), "--threads".into(), "0".into()], vec!["threads"]),
        (vec![good, "--shading".into(), "toon".into()], vec!["toon"]),
    ];
    for (args, needles) in cases {
        let mut a: Vec<&str> = vec!["render"];
        a.extend(args.iter().map(String::as_str));
        a.extend(["-o", o]);
        assert_fails(&a, &needles, &out);
    }
}
