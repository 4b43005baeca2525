//! Robustness of the binary (issue 18): hostile inputs under a 4 GiB
//! address-space limit (`prlimit --as`) end with one error line and their
//! group's status, never an abort; the inputs the fuzzers found crashing
//! load or fail cleanly; a panic is reported as an internal error (70);
//! `--max-memory` refuses a render that would exceed it.

use std::path::{Path, PathBuf};
use std::process::Command;

mod common;
use common::run;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pinhole-cli-robust-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn gltf_json(body: &str) -> String {
    format!(r#"{{"asset":{{"version":"2.0"}},{body}}}"#)
}

/// The hostile files: (file name, bytes, the exit status they must get).
fn hostile(d: &Path) -> Vec<(PathBuf, i32)> {
    let mut out = Vec::new();
    let mut add = |name: &str, bytes: Vec<u8>, status: i32| {
        let p = d.join(name);
        std::fs::write(&p, bytes).unwrap();
        out.push((p, status));
    };
    let ply = |format: &str| {
        format!(
            "ply\nformat {format} 1.0\nelement vertex 4000000000\nproperty float x\n\
             property float y\nproperty float z\nelement face 1\n\
             property list uchar int vertex_indices\nend_header\n0 0 0\n"
        )
        .into_bytes()
    };
    add("ascii.ply", ply("ascii"), 69);
    add("le.ply", ply("binary_little_endian"), 69);
    add("be.ply", ply("binary_big_endian"), 69);
    let accessor = |acc: &str| {
        gltf_json(&format!(
            r#""buffers":[{{"byteLength":12,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAA"}}],
            "bufferViews":[{{"buffer":0,"byteLength":12}}],"accessors":[{acc}],
            "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}],
            "nodes":[{{"mesh":0}}],"scenes":[{{"nodes":[0]}}]"#
        ))
        .into_bytes()
    };
    add(
        "count.gltf",
        accessor(
            r#"{"bufferView":0,"componentType":5126,"count":1000000000,"type":"VEC3","min":[0,0,0],"max":[1,1,1]}"#,
        ),
        65,
    );
    add(
        "viewless.gltf",
        accessor(
            r#"{"componentType":5126,"count":4000000000,"type":"VEC3","min":[0,0,0],"max":[1,1,1],"sparse":{"count":1,"indices":{"bufferView":0,"componentType":5125},"values":{"bufferView":0}}}"#,
        ),
        69,
    );
    let n = 1_000_000;
    let nodes: Vec<String> = (0..n)
        .map(|i| {
            if i + 1 < n {
                format!(r#"{{"children":[{}]}}"#, i + 1)
            } else {
                "{}".into()
            }
        })
        .collect();
    add(
        "deep.gltf",
        gltf_json(&format!(
            r#""nodes":[{}],"scenes":[{{"nodes":[0]}}]"#,
            nodes.join(",")
        ))
        .into_bytes(),
        69,
    );
    add(
        "cycle.gltf",
        gltf_json(r#""nodes":[{"children":[1]},{"children":[0]}],"scenes":[{"nodes":[0]}]"#)
            .into_bytes(),
        65,
    );
    // A PNG header of 100000 × 100000 pixels, named by an MTL.
    let mut png = b"\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR".to_vec();
    png.extend(100_000u32.to_be_bytes());
    png.extend(100_000u32.to_be_bytes());
    png.extend([8, 6, 0, 0, 0]);
    png.extend(crc32(&png[12..]).to_be_bytes());
    let idat = [
        b"IDAT".as_slice(),
        &[0x78, 0x9c, 0x03, 0x00, 0x00, 0x00, 0x00, 0x01],
    ]
    .concat();
    png.extend(8u32.to_be_bytes());
    png.extend(&idat);
    png.extend(crc32(&idat).to_be_bytes());
    add("huge.png", png, 0);
    add("m.mtl", b"newmtl a\nmap_Kd huge.png\n".to_vec(), 0);
    add(
        "textured.obj",
        b"mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n".to_vec(),
        69,
    );
    let mut stl = vec![0u8; 80];
    stl.extend(u32::MAX.to_le_bytes());
    add("count.stl", stl, 65);
    add(
        "deep.toml",
        format!(
            "[[node]]\nname = {}1{}\n",
            "[".repeat(200_000),
            "]".repeat(200_000)
        )
        .into_bytes(),
        65,
    );
    out.retain(|(_, s)| *s != 0);
    out
}

fn crc32(bytes: &[u8]) -> u32 {
    let mut c = 0xFFFF_FFFFu32;
    for &b in bytes {
        c ^= u32::from(b);
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    !c
}

fn prlimit_works() -> bool {
    Command::new("prlimit")
        .args(["--as=4294967296", "true"])
        .status()
        .is_ok_and(|s| s.success())
}

#[test]
fn hostile_inputs_under_a_4_gib_address_space_end_with_one_error_line() {
    if !prlimit_works() {
        assert!(
            std::env::var_os("PINHOLE_REQUIRE_CLI").is_none(),
            "prlimit (util-linux) is needed for this test"
        );
        eprintln!("skipped: prlimit is not available");
        return;
    }
    let d = scratch("hostile");
    let out = d.join("out.png");
    for (file, status) in hostile(&d) {
        let o = Command::new("prlimit")
            .arg("--as=4294967296")
            .arg(env!("CARGO_BIN_EXE_pinhole"))
            .args(["render", "--size", "32x24", "--threads", "2", "-o"])
            .arg(&out)
            .arg(&file)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(status), "{}: {err}", file.display());
        assert_eq!(err.lines().count(), 1, "{}: {err}", file.display());
        assert!(err.starts_with("error: "), "{err}");
        assert!(!err.contains("internal error"), "{err}");
        assert!(!out.exists());
    }
}

/// The inputs the fuzz targets found crashing (docs/ROBUSTNESS.md), kept
/// in `crates/pinhole/tests/data/fuzz/TARGET/`: each loads or fails with
/// an error line through the binary, never an internal error.
#[test]
fn fuzz_findings_load_or_fail_cleanly() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../pinhole/tests/data/fuzz");
    let Ok(targets) = std::fs::read_dir(&root) else {
        return;
    };
    let d = scratch("fuzz");
    for target in targets.flatten().filter(|t| t.path().is_dir()) {
        for input in std::fs::read_dir(target.path()).unwrap().flatten() {
            let name = input.file_name().to_string_lossy().to_string();
            let ext = name.rsplit('.').next().unwrap_or_default().to_string();
            if !["obj", "ply", "stl", "gltf", "glb", "toml"].contains(&ext.as_str()) {
                continue;
            }
            let out = d.join("out.png");
            let o = run(&[
                "render",
                "--size",
                "16x12",
                "-o",
                out.to_str().unwrap(),
                input.path().to_str().unwrap(),
            ]);
            let err = String::from_utf8_lossy(&o.stderr);
            assert_ne!(o.status.code(), Some(70), "{name}: {err}");
            assert!(o.status.code().is_some(), "{name}: killed: {err}");
        }
    }
}

#[test]
fn a_panic_is_one_internal_error_line_asking_for_a_report() {
    let d = scratch("panic");
    let out = d.join("out.png");
    let o = Command::new(env!("CARGO_BIN_EXE_pinhole"))
        .env("PINHOLE_INTERNAL_PANIC", "1")
        .args(["render", "--shape", "cube", "--size", "8x8", "-o"])
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(70), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("error: internal error: PINHOLE_INTERNAL_PANIC is set"),
        "{err}"
    );
    assert!(err.contains("please report"), "{err}");
}

#[test]
fn max_memory_refuses_a_render_that_would_exceed_it() {
    let d = scratch("memory");
    let out = d.join("out.png");
    let o = run(&[
        "render",
        "--shape",
        "cube",
        "--size",
        "8000x8000",
        "--max-memory",
        "64",
        "-o",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(69), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("error: --max-memory: this render needs about"),
        "{err}"
    );
    assert!(!out.exists());
    let o = run(&[
        "render",
        "--shape",
        "cube",
        "--size",
        "64x64",
        "--max-memory",
        "64",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // The scene file's key, the same check.
    let scene = d.join("s.toml");
    std::fs::write(
        &scene,
        "[render]\nmax_memory = 1\n\n[[node]]\nplane = { size_x = 8, size_z = 8 }\n",
    )
    .unwrap();
    let o = run(&[
        "render",
        "--size",
        "2000x2000",
        "-o",
        out.to_str().unwrap(),
        scene.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(69),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}
