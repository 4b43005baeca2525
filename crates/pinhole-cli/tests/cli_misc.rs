//! The binary's scissor, procedural shapes, SVG output, CMYK outputs and
//! `scanout` subcommand: each works, and each bad input gives one error
//! line, a non-zero exit and no output file.

use std::path::{Path, PathBuf};

mod common;
use common::run;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pinhole-cli-misc-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn ok(args: &[&str]) -> String {
    let o = run(args);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{args:?}: {err}");
    err
}

/// Non-zero exit, one stderr line mentioning every needle, no panic, none
/// of `outs` left behind.
fn assert_fails(args: &[&str], needles: &[&str], outs: &[&Path]) {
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
    for out in outs {
        assert!(!out.exists(), "{args:?} left {} behind", out.display());
    }
}

fn png(path: &Path) -> image::RgbImage {
    image::open(path).expect("a readable PNG").to_rgb8()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn scissor_keeps_the_image_inside_and_the_background_outside() {
    let d = scratch("scissor");
    for renderer in ["raster", "trace"] {
        let full = d.join(format!("{renderer}.full.png"));
        let cut = d.join(format!("{renderer}.cut.png"));
        let common = ["render", "--size", "96x64", "--renderer", renderer];
        ok(&[&common[..], &["-o", s(&full)]].concat());
        ok(&[&common[..], &["-o", s(&cut), "--scissor", "20,10,40,30"]].concat());
        let (a, b) = (png(&full), png(&cut));
        let bg = *a.get_pixel(0, 0);
        let mut differs_outside = 0;
        for (x, y, p) in b.enumerate_pixels() {
            if (20..60).contains(&x) && (10..40).contains(&y) {
                assert_eq!(p, a.get_pixel(x, y), "{renderer}: ({x}, {y}) inside");
            } else {
                assert_eq!(*p, bg, "{renderer}: ({x}, {y}) outside");
                differs_outside += (a.get_pixel(x, y) != p) as u32;
            }
        }
        assert!(
            differs_outside > 0,
            "{renderer}: the scene reaches outside the rectangle"
        );
    }
    let out = d.join("bad.png");
    for (bad, needle) in [
        ("90,0,7,4", "outside"),
        ("0,0,0,4", "empty"),
        ("1,2,3", "x,y,w,h"),
        ("-1,0,4,4", "x,y,w,h"),
        ("a,b,c,d", "x,y,w,h"),
    ] {
        assert_fails(
            &["render", "--size", "96x64", "-o", s(&out), "--scissor", bad],
            &[needle],
            &[&out],
        );
    }
}

#[test]
fn procedural_shapes_render() {
    let d = scratch("shape");
    for shape in ["cube", "sphere", "torus", "cylinder", "cone"] {
        let out = d.join(format!("{shape}.png"));
        let err = ok(&["render", "--shape", shape, "--size", "64x48", "-o", s(&out)]);
        assert!(err.contains("64x48"), "{err}");
        let img = png(&out);
        let bg = *img.get_pixel(0, 0);
        let covered = img.pixels().filter(|p| **p != bg).count();
        assert!(covered > 64 * 48 / 10, "{shape}: {covered} pixels");
    }
    let out = d.join("bad.png");
    assert_fails(
        &["render", "--shape", "teapot", "-o", s(&out)],
        &["teapot"],
        &[&out],
    );
    assert_fails(
        &["render", "model.obj", "--shape", "cube", "-o", s(&out)],
        &["--shape"],
        &[&out],
    );
}

#[test]
fn svg_output_is_the_clipped_wireframe() {
    let d = scratch("svg");
    let out = d.join("cube.svg");
    let err = ok(&[
        "render",
        "--shape",
        "cube",
        "--size",
        "320x240",
        "--eye",
        "2,1.5,3",
        "--target",
        "0,0,0",
        "-o",
        s(&out),
    ]);
    // Three faces seen: 3 × (4 sides + 1 diagonal) less the 3 shared edges.
    assert!(err.contains("12 line segments"), "{err}");
    let text = std::fs::read_to_string(&out).unwrap();
    let doc = roxmltree::Document::parse(&text).expect("well-formed XML");
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    assert_eq!(
        doc.descendants().filter(|n| n.has_tag_name("line")).count(),
        12
    );
    // The same command gives the same bytes.
    let again = d.join("again.svg");
    ok(&[
        "render",
        "--shape",
        "cube",
        "--size",
        "320x240",
        "--eye",
        "2,1.5,3",
        "--target",
        "0,0,0",
        "-o",
        s(&again),
    ]);
    assert_eq!(std::fs::read(&again).unwrap(), text.as_bytes());
    // The built-in scene, clipped to the image and to a scissor.
    let scene = d.join("scene.svg");
    ok(&[
        "render",
        "--size",
        "160x90",
        "--scissor",
        "10,10,100,60",
        "-o",
        s(&scene),
    ]);
    let text = std::fs::read_to_string(&scene).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    for l in doc.descendants().filter(|n| n.has_tag_name("line")) {
        for (a, lo, hi) in [
            ("x1", 10.0, 110.0),
            ("x2", 10.0, 110.0),
            ("y1", 10.0, 70.0),
            ("y2", 10.0, 70.0),
        ] {
            let v: f32 = l.attribute(a).unwrap().parse().unwrap();
            assert!((lo..=hi).contains(&v), "{a} = {v}");
        }
    }
    let bad = d.join("bad.svg");
    assert_fails(
        &["render", "--renderer", "trace", "-o", s(&bad)],
        &["raster"],
        &[&bad],
    );
    let npy = d.join("d.npy");
    assert_fails(
        &["render", "--depth-out", s(&npy), "-o", s(&bad)],
        &["--depth-out"],
        &[&bad, &npy],
    );
    let txt = d.join("x.txt");
    assert_fails(&["render", "-o", s(&txt)], &[".png, .exr or .svg"], &[&txt]);
}

#[test]
fn cmyk_separations_and_tiff_agree() {
    let d = scratch("cmyk");
    let out = d.join("img.png");
    let prefix = d.join("sep");
    let tif = d.join("img.tif");
    ok(&[
        "render",
        "--size",
        "64x48",
        "-o",
        s(&out),
        "--cmyk-separations",
        s(&prefix),
        "--cmyk-tiff",
        s(&tif),
    ]);
    let rgb = png(&out);
    let plates: Vec<image::GrayImage> = ["c", "m", "y", "k"]
        .iter()
        .map(|ink| {
            image::open(d.join(format!("sep.{ink}.png")))
                .unwrap()
                .to_luma8()
        })
        .collect();
    // The TIFF decodes as CMYK8 and holds 255 − each plate.
    let mut dec = tiff::decoder::Decoder::new(std::fs::File::open(&tif).unwrap()).unwrap();
    assert_eq!(dec.dimensions().unwrap(), (64, 48));
    assert_eq!(dec.colortype().unwrap(), tiff::ColorType::CMYK(8));
    let tiff::decoder::DecodingResult::U8(cmyk) = dec.read_image().unwrap() else {
        panic!("8-bit samples expected");
    };
    for (i, p) in rgb.pixels().enumerate() {
        let ink: Vec<u8> = (0..4).map(|k| cmyk[4 * i + k]).collect();
        for k in 0..4 {
            assert_eq!(255 - plates[k].as_raw()[i], ink[k], "pixel {i} ink {k}");
        }
        // The formula for every channel, on the pixel's bytes in exact
        // integers: K = 1 − max(R, G, B), then C = (1 − R − K) / (1 − K) =
        // (max − R) / max, and M, Y alike (no ink on black).
        let max = p.0.iter().max().copied().unwrap() as u32;
        assert_eq!(ink[3], 255 - max as u8, "pixel {i}: {p:?} K");
        for (k, &v) in p.0.iter().enumerate() {
            let num = 255 * (max - v as u32); // C · max, in codes
            let want = if max == 0 {
                0
            } else {
                (2 * num + max) / (2 * max)
            };
            // f32 may round an exact half the other way.
            let half = max != 0 && (2 * num) % (2 * max) == max;
            assert!(
                ink[k] as u32 == want || (half && (ink[k] as u32).abs_diff(want) == 1),
                "pixel {i}: {p:?} ink {k} = {} want {want}",
                ink[k]
            );
        }
    }
    // Bad CMYK outputs: nothing written, the PNG included.
    let png2 = d.join("b.png");
    let not_tif = d.join("x.png2");
    assert_fails(
        &["render", "-o", s(&png2), "--cmyk-tiff", s(&not_tif)],
        &[".tif"],
        &[&png2, &not_tif],
    );
    let nowhere = d.join("missing/sep");
    assert_fails(
        &["render", "-o", s(&png2), "--cmyk-separations", s(&nowhere)],
        &["does not exist"],
        &[&png2],
    );
    assert_fails(
        &[
            "render",
            "-o",
            s(&d.join("w.svg")),
            "--cmyk-separations",
            s(&prefix.with_file_name("z")),
        ],
        &["--cmyk-separations"],
        &[&d.join("w.svg"), &d.join("z.c.png")],
    );
}

#[test]
fn scanout_writes_a_vcd() {
    let d = scratch("scanout");
    let img = d.join("tiny.png");
    image::RgbImage::from_fn(6, 4, |x, y| image::Rgb([(x * 40) as u8, (y * 60) as u8, 7]))
        .save(&img)
        .unwrap();
    let vcd = d.join("tiny.vcd");
    let mode = "custom:6,2,3,1,4,1,2,1,1000000,-,-";
    let err = ok(&[
        "scanout",
        s(&img),
        "--mode",
        mode,
        "--frames",
        "2",
        "-o",
        s(&vcd),
    ]);
    assert!(err.contains("192 ticks"), "{err}");
    let text = std::fs::read_to_string(&vcd).unwrap();
    assert!(text.contains("$timescale 1ps $end") && text.contains("$enddefinitions $end"));
    assert_eq!(text.matches("$var wire").count(), 6);
    let times: Vec<u64> = text
        .lines()
        .filter_map(|l| l.strip_prefix('#'))
        .map(|t| t.parse().unwrap())
        .collect();
    assert!(times.windows(2).all(|p| p[0] < p[1]));
    assert_eq!(*times.last().unwrap(), 192 * 1_000_000);
    // A red-channel value of the image appears as a vector change.
    assert!(text.contains(&format!("b{:08b} $", 5 * 40)));

    // The built-in scene at 640x480: the published frame of 800 × 525 ticks.
    let scene = d.join("scene.vcd");
    let err = ok(&["scanout", "--scene", "-o", s(&scene)]);
    assert!(
        err.contains("420000 ticks") && err.contains("800") && err.contains("525"),
        "{err}"
    );

    let bad = d.join("bad.vcd");
    for (args, needle) in [
        (vec!["scanout", s(&img), "-o", s(&bad)], "640x480"),
        (
            vec!["scanout", s(&img), "--mode", "1024x768@60", "-o", s(&bad)],
            "1024x768@60",
        ),
        (
            vec![
                "scanout",
                s(&img),
                "--mode",
                "custom:6,2,0,1,4,1,2,1,100",
                "-o",
                s(&bad),
            ],
            "sync",
        ),
        (
            vec![
                "scanout",
                s(&img),
                "--mode",
                mode,
                "--frames",
                "0",
                "-o",
                s(&bad),
            ],
            "frame",
        ),
        (
            vec![
                "scanout",
                "--scene",
                "--mode",
                "1920x1080@60",
                "--frames",
                "100",
                "-o",
                s(&bad),
            ],
            "ticks",
        ),
        (
            vec![
                "scanout",
                s(&d.join("none.png")),
                "--mode",
                mode,
                "-o",
                s(&bad),
            ],
            "none.png",
        ),
        (
            vec!["scanout", s(&img), "--scene", "-o", s(&bad)],
            "--scene",
        ),
        (vec!["scanout", "-o", s(&bad)], "--scene"),
    ] {
        assert_fails(&args, &[needle], &[&bad]);
    }
    let txt = d.join("x.txt");
    assert_fails(&["scanout", "--scene", "-o", s(&txt)], &[".vcd"], &[&txt]);
}

/// `scanout --scene` shows exactly the image `render` shows at the mode's
/// size: the VCD of the scene equals the VCD of `render`'s PNG, byte for
/// byte (a small custom mode keeps the waveform short).
#[test]
fn scanout_of_the_scene_is_the_render_commands_image() {
    let d = scratch("scanout-scene");
    let png = d.join("scene.png");
    ok(&["render", "--size", "48x32", "-o", s(&png)]);
    let mode = "custom:48,2,3,1,32,1,2,1,1000000,-,-";
    let (from_png, from_scene) = (d.join("png.vcd"), d.join("scene.vcd"));
    ok(&["scanout", s(&png), "--mode", mode, "-o", s(&from_png)]);
    ok(&["scanout", "--scene", "--mode", mode, "-o", s(&from_scene)]);
    let (a, b) = (
        std::fs::read(&from_png).unwrap(),
        std::fs::read(&from_scene).unwrap(),
    );
    assert!(a.len() > 1000, "a waveform was written");
    assert!(a == b, "scanout --scene differs from render's image");
}
