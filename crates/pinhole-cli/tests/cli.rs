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
        (vec![good.clone(), "--shading".into(), "toon".into()], vec!["toon"]),
        (vec![good.clone(), "--threads".into(), "100000".into()], vec!["threads"]),
        (vec![good.clone(), "--near".into(), "3".into(), "--far".into(), "3".into()], vec!["near"]),
        (
            vec![good.clone(), "--depth-out".into(), d.join("nowhere/d.npy").to_string_lossy().into()],
            vec!["nowhere"],
        ),
        (vec![good.clone(), "--depth-out".into(), {
            let dir = d.join("dir.npy");
            std::fs::create_dir_all(&dir).unwrap();
            dir.to_string_lossy().into()
        }], vec!["directory"]),
        (
            vec![write(
                &d,
                "nan.ply",
                b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n",
            )],
            vec!["nan.ply"],
        ),
        (
            vec![write(
                &d,
                "text.stl",
                b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 zero 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n",
            )],
            vec!["text.stl"],
        ),
        (vec![good.clone(), "--renderer".into(), "trace".into(), "--max-depth".into(), "0".into()], vec!["max-depth"]),
        (vec![good.clone(), "--renderer".into(), "trace".into(), "--samples".into(), "0".into()], vec!["samples"]),
        (vec![good.clone(), "--renderer".into(), "trace".into(), "--aperture".into(), "-1".into()], vec!["aperture"]),
        (vec![good.clone(), "--renderer".into(), "trace".into(), "--focus-distance".into(), "-2".into()], vec!["focus"]),
        (vec![good.clone(), "--renderer".into(), "trace".into(), "--accel".into(), "quadtree".into()], vec!["quadtree"]),
        (
            vec![good, "--renderer".into(), "trace".into(), "--projection".into(), "orthographic".into(), "--aperture".into(), "0.1".into()],
            vec!["aperture"],
        ),
    ];
    for (args, needles) in cases {
        let mut a: Vec<&str> = vec!["render"];
        a.extend(args.iter().map(String::as_str));
        a.extend(["-o", o]);
        assert_fails(&a, &needles, &out);
    }
    // A failed depth write leaves neither file.
    let depth = d.join("d.npy");
    assert!(!depth.exists());
    // No subcommand: usage, non-zero.
    assert!(!run(&[]).status.success());
}

#[test]
fn ray_tracer_flags_work() {
    let d = scratch("trace");
    let base = render_ok(&d, "trace", &["--renderer", "trace"]);
    let raster = render_ok(&d, "raster", &["--renderer", "raster"]);
    assert_ne!(
        base, raster,
        "shadows, mirror and glass differ from the rasterizer"
    );
    assert!(covered(&base) > 96 * 64 / 4);
    // Ray casting (depth 1) loses the mirror's and the glass's images.
    assert_ne!(
        render_ok(&d, "cast", &["--renderer", "trace", "--max-depth", "1"]),
        base
    );
    // Every acceleration structure: the same image.
    for a in ["none", "grid", "hgrid", "octree", "kdtree", "bvh"] {
        assert_eq!(
            render_ok(&d, a, &["--renderer", "trace", "--accel", a]),
            base,
            "{a}"
        );
    }
    // Threads: identical.
    assert_eq!(
        render_ok(&d, "t1", &["--renderer", "trace", "--threads", "1"]),
        base
    );
    // Anti-aliasing changes edges, not the whole picture.
    let aa = render_ok(&d, "aa", &["--renderer", "trace", "--samples", "4"]);
    assert_ne!(aa, base);
    assert_eq!(
        render_ok(&d, "aa2", &["--renderer", "trace", "--samples", "4"]),
        aa,
        "deterministic"
    );
    // A thin lens blurs what is off the focus plane.
    let lens = render_ok(
        &d,
        "lens",
        &[
            "--renderer",
            "trace",
            "--samples",
            "4",
            "--aperture",
            "0.3",
            "--focus-distance",
            "4",
        ],
    );
    assert_ne!(lens, aa);
    // Shading modes and projections reach the ray tracer too.
    for m in ["flat", "gouraud", "unlit", "normals", "depth"] {
        assert_ne!(
            render_ok(
                &d,
                &format!("t-{m}"),
                &["--renderer", "trace", "--shading", m]
            ),
            base,
            "{m}"
        );
    }
    // The isometric trace against its raster twin, on the cube (the
    // built-in scene's glass ball has a traced depth but none in the
    // rasterizer, which composites transparency over the opaque depth):
    // the same view depth at every pixel both cover (to 1e-3, relative),
    // coverage differing only along silhouettes, and not the perspective
    // frame.
    let iso_depth = |renderer: &str| {
        let path = d.join(format!("iso-{renderer}.npy"));
        let p = path.to_str().unwrap();
        let flags = [
            "--shape",
            "cube",
            "--renderer",
            renderer,
            "--projection",
            "isometric",
            "--depth-out",
            p,
        ];
        let img = render_ok(&d, &format!("iso-{renderer}"), &flags);
        (img, read_depth(&path))
    };
    let (iso, t_iso) = iso_depth("trace");
    let (_, r_iso) = iso_depth("raster");
    let persp = render_ok(
        &d,
        "persp-cube",
        &["--shape", "cube", "--renderer", "trace"],
    );
    assert_ne!(iso, persp, "isometric is not the perspective view");
    let (mut agree, mut edge) = (0, 0);
    for (i, (t, r)) in t_iso.iter().zip(&r_iso).enumerate() {
        if t.is_finite() && r.is_finite() {
            assert!(
                (t - r).abs() <= 1e-3 * r,
                "pixel {i}: traced {t}, rasterized {r}"
            );
            agree += 1;
        } else if t.is_finite() != r.is_finite() {
            edge += 1;
            let (x, y) = (i % 96, i / 96);
            let next_to_change = (y.max(1) - 1..=(y + 1).min(63)).any(|yy| {
                (x.max(1) - 1..=(x + 1).min(95))
                    .any(|xx| r_iso[yy * 96 + xx].is_finite() != r.is_finite())
            });
            assert!(next_to_change, "coverage differs inside at ({x}, {y})");
        }
    }
    assert!(
        agree > 96 * 64 / 4 && edge < agree / 50,
        "{agree} agree, {edge} on edges"
    );
    // --stats reports the structure.
    let out = d.join("stats.png");
    let o = run(&[
        "render",
        "--size",
        "32x24",
        "--renderer",
        "trace",
        "--stats",
        "-o",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        o.status.success() && err.contains("bvh built in") && err.contains("shadow"),
        "{err}"
    );
    let o = run(&[
        "render",
        "--size",
        "32x24",
        "--stats",
        "-o",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success() && err.contains("culled"), "{err}");
}

/// An OBJ `l` polyline is drawn as lines (issue 18: points and lines from
/// OBJ as from glTF), not triangulated: the triangle count stays one, and
/// the image differs from the file without the `l` statement.
#[test]
fn obj_polylines_are_drawn_as_lines_not_triangles() {
    let d = scratch("lines");
    let path = write(
        &d,
        "l.obj",
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 5 5 0\nf 1 2 3\nl 1 2 4\n",
    );
    let out = d.join("l.png");
    let o = run(&[
        "render",
        &path,
        "--size",
        "32x24",
        "-o",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success() && err.contains(" 1 triangles"), "{err}");
    let plain = write(
        &d,
        "p.obj",
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 5 5 0\nf 1 2 3\n",
    );
    let out2 = d.join("p.png");
    let o = run(&[
        "render",
        &plain,
        "--size",
        "32x24",
        "-o",
        out2.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    assert_ne!(png(&out), png(&out2), "the polyline is not drawn");
    // Its unlit white pixels.
    let white = png(&out)
        .pixels()
        .filter(|p| p.0 == [255, 255, 255])
        .count();
    assert!(white >= 5, "{white} white pixels");
}

/// Reads a float32 depth map written by `--depth-out` (npy).
fn read_depth(path: &Path) -> Vec<f32> {
    let bytes = std::fs::read(path).unwrap();
    let hlen = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    bytes[10 + hlen..]
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

/// Reads a PNG written by the binary.
fn png(path: &Path) -> image::RgbImage {
    image::open(path).expect("a readable PNG").to_rgb8()
}

/// Renders with extra flags into `dir/name.png`, asserting success.
fn render_ok(dir: &Path, name: &str, flags: &[&str]) -> image::RgbImage {
    let out = dir.join(format!("{name}.png"));
    let mut a = vec!["render", "--size", "96x64", "-o", out.to_str().unwrap()];
    a.extend_from_slice(flags);
    let o = run(&a);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{flags:?}: {err}");
    // The one-line summary names the size and the triangle count.
    assert!(
        err.contains("96x64") && err.contains("triangles"),
        "{flags:?}: {err}"
    );
    let img = png(&out);
    assert_eq!(img.dimensions(), (96, 64));
    img
}

/// Pixels that differ from the top-left (background) pixel.
fn covered(img: &image::RgbImage) -> usize {
    let bg = *img.get_pixel(0, 0);
    img.pixels().filter(|p| **p != bg).count()
}

#[test]
fn every_render_flag_works() {
    let d = scratch("flags");
    let base = render_ok(&d, "base", &[]);
    let n = covered(&base);
    assert!(n > 96 * 64 / 4, "the built-in scene fills the frame: {n}");

    // Threads: identical bytes.
    assert_eq!(render_ok(&d, "t1", &["--threads", "1"]), base);
    assert_eq!(render_ok(&d, "t2", &["--threads", "2"]), base);
    // The scanline twin gives the same image.
    assert_eq!(
        render_ok(&d, "scan", &["--triangle-algorithm", "scanline"]),
        base
    );
    assert_eq!(
        render_ok(&d, "half", &["--triangle-algorithm", "halfspace"]),
        base
    );

    // Every shading mode renders and differs from the others.
    let modes = ["flat", "gouraud", "phong", "unlit", "normals", "depth"];
    let imgs: Vec<_> = modes
        .iter()
        .map(|m| render_ok(&d, m, &["--shading", m]))
        .collect();
    for i in 0..modes.len() {
        for j in i + 1..modes.len() {
            assert_ne!(imgs[i], imgs[j], "{} == {}", modes[i], modes[j]);
        }
    }
    assert_eq!(imgs[2], base, "phong is the default");

    // Projections: all render something, all differ.
    let projs = [
        "perspective",
        "orthographic",
        "cavalier",
        "cabinet",
        "isometric",
    ];
    let pimgs: Vec<_> = projs
        .iter()
        .map(|p| render_ok(&d, p, &["--projection", p]))
        .collect();
    for (p, img) in projs.iter().zip(&pimgs) {
        assert!(covered(img) > 500, "{p}");
    }
    for i in 0..projs.len() {
        for j in i + 1..projs.len() {
            assert_ne!(pimgs[i], pimgs[j], "{} == {}", projs[i], projs[j]);
        }
    }

    // Culling: front culling shows the insides, none draws both.
    let front = render_ok(&d, "front", &["--cull", "front"]);
    assert_ne!(front, base);
    let none = render_ok(&d, "none", &["--cull", "none"]);
    assert!(covered(&none) >= covered(&base));
    assert_eq!(render_ok(&d, "back", &["--cull", "back"]), base);

    // Wireframe: fewer pixels than the filled image, one per line algorithm;
    // integer incremental and midpoint draw the same pixels.
    let wire: Vec<_> = ["dda", "integer", "midpoint"]
        .iter()
        .map(|a| {
            render_ok(
                &d,
                &format!("wire-{a}"),
                &["--wireframe", "--line-algorithm", a],
            )
        })
        .collect();
    for w in &wire {
        let c = covered(w);
        assert!(c > 200 && c < n, "wireframe covers {c} of {n}");
    }
    assert_eq!(wire[1], wire[2]);

    // Camera flags: an explicit camera changes the view; fov and planes apply.
    let cam = ["--eye", "4,3,6", "--target", "0,0.5,0", "--up", "0,1,0"];
    let explicit = render_ok(&d, "cam", &cam);
    assert_ne!(explicit, base);
    let mut narrow = cam.to_vec();
    narrow.extend(["--fov", "20"]);
    assert!(covered(&render_ok(&d, "narrow", &narrow)) > covered(&explicit));
    let mut planes = cam.to_vec();
    planes.extend(["--near", "6.5", "--far", "9"]);
    let cut = render_ok(&d, "planes", &planes);
    assert!(
        covered(&cut) < covered(&explicit),
        "near/far clip the scene"
    );

    // Depth output: float32 H×W, +inf for background, positive elsewhere.
    let depth = d.join("depth.npy");
    render_ok(&d, "with-depth", &["--depth-out", depth.to_str().unwrap()]);
    let bytes = std::fs::read(&depth).unwrap();
    let hlen = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let header = std::str::from_utf8(&bytes[10..10 + hlen]).unwrap();
    assert!(
        header.contains("'<f4'") && header.contains("(64, 96)"),
        "{header}"
    );
    let values: Vec<f32> = bytes[10 + hlen..]
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect();
    assert_eq!(values.len(), 96 * 64);
    let finite = values.iter().filter(|v| v.is_finite()).count();
    assert!(values.iter().all(|v| *v > 0.0));
    assert!(finite > 96 * 64 / 4 && finite < 96 * 64, "{finite}");
}

#[test]
fn models_of_each_format_render() {
    let d = scratch("formats");
    // A tetrahedron, counter-clockwise from outside, in each format.
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
    let ply = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
    let v = [
        [0.0f32, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    let faces = [[0usize, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
    let mut stl = String::from("solid t\n");
    for f in faces {
        stl.push_str("facet normal 0 0 0\nouter loop\n");
        for i in f {
            stl.push_str(&format!("vertex {} {} {}\n", v[i][0], v[i][1], v[i][2]));
        }
        stl.push_str("endloop\nendfacet\n");
    }
    stl.push_str("endsolid t\n");
    let mut images = Vec::new();
    for (name, text) in [
        ("t.obj", obj.to_string()),
        ("t.ply", ply.to_string()),
        ("t.stl", stl),
    ] {
        let path = write(&d, name, text.as_bytes());
        let img = render_ok(&d, name, &[&path, "--shading", "unlit"]);
        assert!(covered(&img) > 400, "{name}");
        images.push(img);
    }
    // Same geometry, same camera, same unlit colour: the same coverage.
    assert_eq!(images[0], images[1]);
    assert_eq!(images[0], images[2]);
}

#[test]
fn bench_rejects_bad_workloads() {
    let d = scratch("bench");
    let bad = write(&d, "bad.workload.json", b"{ \"mesh\": 3 ");
    let o = run(&["bench", "raster", "--workload", &bad]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("bad.workload.json") && !err.contains("panicked"),
        "{err}"
    );
}

/// The npy bytes of a float32 (n, 3) array.
fn npy3(v: &[[f32; 3]]) -> Vec<u8> {
    let mut header = format!(
        "{{'descr': '<f4', 'fortran_order': False, 'shape': ({}, 3), }}",
        v.len()
    );
    let pad = (10 + header.len() + 1).next_multiple_of(64) - (10 + header.len() + 1);
    header.push_str(&" ".repeat(pad));
    header.push('\n');
    let mut b = b"\x93NUMPY\x01\x00".to_vec();
    b.extend_from_slice(&(header.len() as u16).to_le_bytes());
    b.extend_from_slice(header.as_bytes());
    for p in v {
        for c in p {
            b.extend_from_slice(&c.to_le_bytes());
        }
    }
    b
}

#[test]
fn bench_commands_run_a_small_workload() {
    let d = scratch("bench-small");
    let ply = write(
        &d,
        "tet.ply",
        b"ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n",
    );
    // Two rays at the tetrahedron, one away from it.
    let o = write(
        &d,
        "o.npy",
        &npy3(&[[0.2, 0.2, 5.0], [0.2, 0.2, 5.0], [0.2, 0.2, 5.0]]),
    );
    let dir = write(
        &d,
        "d.npy",
        &npy3(&[[0.0, 0.0, -1.0], [0.01, 0.0, -1.0], [0.0, 0.0, 1.0]]),
    );
    let json = format!(
        r#"{{"mesh": "{ply}", "triangles": 4, "width": 64, "height": 48,
            "camera": {{"eye": [2, 2, 3], "target": [0.3, 0.3, 0.3], "up": [0, 1, 0], "fovy_deg": 40, "near": 1, "far": 10}},
            "light": {{"position": [3, 5, 4]}},
            "material": {{"albedo": [0.8, 0.55, 0.3], "ambient": 0.08, "specular": 0.5, "shininess": 32}},
            "cull": "back", "depth_test": "less",
            "rays": {{"incoherent": {{"origins": "{o}", "directions": "{dir}", "count": 3}}}}}}"#
    );
    let wl = write(&d, "tet.workload.json", json.as_bytes());
    let line = |args: &[&str]| {
        let o = run(args);
        assert!(
            o.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let r = line(&[
        "bench",
        "raster",
        "--workload",
        &wl,
        "--frames",
        "2",
        "--threads",
        "1",
    ]);
    assert!(
        r.contains(r#""work":"raster""#)
            && r.contains(r#""triangles":4"#)
            && r.contains(r#""n":2"#),
        "{r}"
    );
    let r = line(&[
        "bench",
        "raster",
        "--workload",
        &wl,
        "--frames",
        "1",
        "--size",
        "32x24",
    ]);
    assert!(r.contains(r#""size":"32x24""#), "{r}");
    for accel in ["bvh", "grid", "kdtree"] {
        let r = line(&[
            "bench",
            "trace",
            "--workload",
            &wl,
            "--rays",
            "incoherent",
            "--accel",
            accel,
            "--passes",
            "1",
        ]);
        // Two of the three rays hit.
        assert!(
            r.contains(r#""hit_fraction":0.667"#) && r.contains(accel),
            "{r}"
        );
    }
    let r = line(&[
        "bench",
        "trace",
        "--workload",
        &wl,
        "--rays",
        "coherent",
        "--passes",
        "1",
    ]);
    assert!(r.contains(r#""rays":"coherent""#), "{r}");
}

#[test]
fn visibility_flags_work() {
    let d = scratch("visibility");
    let z = render_ok(&d, "zbuffer", &["--visibility", "zbuffer"]);
    // BSP and list priority give the z-buffer's image; painter's draws.
    assert_eq!(render_ok(&d, "bsp", &["--visibility", "bsp"]), z);
    assert_eq!(render_ok(&d, "newell", &["--visibility", "newell"]), z);
    assert!(covered(&render_ok(&d, "painter", &["--visibility", "painter"])) > 1000);
    // --depth-out comes from the painted fragment: the same array.
    let depth = |name: &str, v: &str| {
        let out = d.join(format!("{name}.png"));
        let npy = d.join(format!("{name}.npy"));
        let o = run(&[
            "render",
            "--size",
            "64x48",
            "--visibility",
            v,
            "-o",
            out.to_str().unwrap(),
            "--depth-out",
            npy.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read(npy).unwrap()
    };
    assert_eq!(depth("dz", "zbuffer"), depth("db", "bsp"));
    // --stats names splits and the tree size, and Newell's swaps.
    let stats = |v: &str| {
        let out = d.join(format!("stats-{v}.png"));
        let o = run(&[
            "render",
            "--size",
            "64x48",
            "--visibility",
            v,
            "--stats",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success());
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let bsp = stats("bsp");
    assert!(
        bsp.contains("visibility: bsp") && bsp.contains("splits") && bsp.contains("nodes"),
        "{bsp}"
    );
    // The default scene's glass ball is composited.
    assert!(bsp.contains("transparency:"), "{bsp}");
    let newell = stats("newell");
    assert!(
        newell.contains("swaps") && newell.contains("splits"),
        "{newell}"
    );
    // A bad value: one line naming the choices, exit 2, no file.
    let out = d.join("bad.png");
    assert_fails(
        &[
            "render",
            "--visibility",
            "octree",
            "-o",
            out.to_str().unwrap(),
        ],
        &["visibility", "octree", "bsp"],
        &out,
    );
    assert_eq!(
        run(&["render", "--visibility", "Z", "-o", out.to_str().unwrap()])
            .status
            .code(),
        Some(2)
    );
}

#[test]
fn transparent_models_composite() {
    let d = scratch("transparent");
    let obj = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/transparency.obj");
    let sorted = render_ok(&d, "sorted", &[obj]);
    let bsp = render_ok(&d, "bsp", &[obj, "--visibility", "bsp"]);
    assert_eq!(
        sorted, bsp,
        "per-triangle sort and BSP order agree on panes"
    );
    // With the panes opaque (an MTL without d) the image changes.
    let dir = d.join("opaque");
    std::fs::create_dir_all(&dir).unwrap();
    let src = std::path::Path::new(obj).parent().unwrap();
    std::fs::copy(src.join("transparency.obj"), dir.join("transparency.obj")).unwrap();
    let mtl = std::fs::read_to_string(src.join("transparency.mtl")).unwrap();
    std::fs::write(
        dir.join("transparency.mtl"),
        mtl.lines()
            .filter(|l| !l.starts_with("d "))
            .collect::<Vec<_>>()
            .join("\n"),
    )
    .unwrap();
    let opaque = render_ok(
        &d,
        "opaque",
        &[dir.join("transparency.obj").to_str().unwrap()],
    );
    let differ = sorted
        .pixels()
        .zip(opaque.pixels())
        .filter(|(a, b)| a != b)
        .count();
    assert!(differ > 500, "{differ}");
}

#[test]
fn shadow_flags_work_and_bad_values_fail() {
    let d = scratch("shadows");
    // Shadows on by default in both renderers; off removes them.
    let on = render_ok(&d, "on", &["--shadow-map-size", "256"]);
    let off = render_ok(&d, "off", &["--shadows", "off"]);
    // Shadows only take light away: no pixel brighter, some darker.
    let darker = |on: &image::RgbImage, off: &image::RgbImage| {
        let no_brighter = on
            .pixels()
            .zip(off.pixels())
            .all(|(a, b)| a.0.iter().zip(b.0).all(|(x, y)| *x <= y.saturating_add(1)));
        let sum = |i: &image::RgbImage| {
            i.pixels()
                .map(|p| p.0.iter().map(|&c| c as u64).sum::<u64>())
                .sum::<u64>()
        };
        no_brighter && sum(on) < sum(off)
    };
    assert!(darker(&on, &off), "shadows darken the image");
    assert_eq!(
        render_ok(
            &d,
            "default",
            &["--shadows", "on", "--shadow-map-size", "256"]
        ),
        on
    );
    let t_on = render_ok(&d, "t-on", &["--renderer", "trace", "--max-depth", "1"]);
    let t_off = render_ok(
        &d,
        "t-off",
        &[
            "--renderer",
            "trace",
            "--max-depth",
            "1",
            "--shadows",
            "off",
        ],
    );
    assert!(darker(&t_on, &t_off), "shadow rays darken the image");
    // The filter changes the edges only; the scene of one light per kind
    // renders.
    let none = render_ok(
        &d,
        "none",
        &["--shadow-filter", "none", "--shadow-map-size", "256"],
    );
    assert_ne!(none, on);
    assert!(covered(&render_ok(&d, "lights", &["--builtin", "lights"])) > 0);
    // --stats names the passes.
    let out = d.join("stats.png");
    let o = run(&[
        "render",
        "--size",
        "64x48",
        "--stats",
        "--shadow-map-size",
        "128",
        "-o",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        o.status.success() && err.contains("depth passes of 128x128"),
        "{err}"
    );
    // The default size is auto: the frame's longer side, at least 1024.
    for (size, flags, want) in [
        ("64x48", &[][..], "depth passes of 1024x1024"),
        (
            "1500x40",
            &["--shadow-map-size", "auto"][..],
            "depth passes of 1536x1536",
        ),
    ] {
        let mut args = vec![
            "render",
            "--size",
            size,
            "--stats",
            "-o",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(flags);
        let o = run(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success() && err.contains(want), "{size}: {err}");
    }
    let out = d.join("bad.png");
    let o = out.to_str().unwrap();
    for (flags, needle) in [
        (&["--shadows", "maybe"][..], "--shadows"),
        (&["--shadow-filter", "soft"], "shadow filter"),
        (&["--shadow-map-size", "8"], "16..=4096, got 8"),
        (&["--shadow-map-size", "100000"], "16..=4096, got 100000"),
        (&["--shadow-map-size", "-4"], "--shadow-map-size"),
        (&["--shadow-map-size", "big"], "--shadow-map-size"),
        (&["--builtin", "nowhere"], "--builtin"),
    ] {
        let mut args = vec!["render", "--size", "32x24", "-o", o];
        args.extend_from_slice(flags);
        assert_fails(&args, &[needle], &out);
    }
}
