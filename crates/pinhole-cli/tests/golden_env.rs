//! Goldens under an environment (`--environment`), rendered by the binary
//! in both renderers: the built-in scene under a procedural sky (an
//! equirectangular Radiance `.hdr` made here: a blue sky, a bright sun, a
//! dark ground), seen behind it, in its mirror and glass spheres and
//! lighting it; the same under a two-colour gradient; and a Khronos glTF
//! sample model (`../shared/assets`) under the sky. Regenerate with
//! `PINHOLE_BLESS=1 cargo test --test golden_env`, then look at every
//! image.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

/// The sun's direction (y up), towards +x and +z, 35° high.
fn sun() -> [f32; 3] {
    let (e, a) = (35f32.to_radians(), 40f32.to_radians());
    [e.cos() * a.sin(), e.sin(), e.cos() * a.cos()]
}

/// The sky's radiance in unit direction `d`.
fn sky(d: [f32; 3]) -> [f32; 3] {
    let s = sun();
    let cos = d[0] * s[0] + d[1] * s[1] + d[2] * s[2];
    let mix = |a: [f32; 3], b: [f32; 3], t: f32| -> [f32; 3] {
        std::array::from_fn(|k| a[k] + (b[k] - a[k]) * t)
    };
    let base = if d[1] >= 0.0 {
        // Zenith blue to a pale horizon.
        mix([0.85, 0.9, 1.0], [0.18, 0.35, 0.85], d[1].powf(0.5))
    } else {
        // A dark brown ground, lighter towards the horizon.
        mix([0.55, 0.5, 0.45], [0.12, 0.1, 0.08], (-d[1]).powf(0.35))
    };
    // A sun disc of 2.5° (radiance 60) and a glow around it.
    let angle = cos.clamp(-1.0, 1.0).acos();
    let disc = if angle < 2.5f32.to_radians() {
        60.0
    } else {
        0.0
    };
    let glow = 1.5 * (-(angle / 0.15).powi(2)).exp();
    std::array::from_fn(|k| base[k] + disc * [1.0, 0.95, 0.85][k] + glow)
}

/// Writes the sky as a `w × w/2` equirectangular `.hdr` (the orientation
/// of `scene::environment`: u = atan2(x, −z)/2π, v = acos(y)/π).
pub fn write_sky(path: &Path, w: usize) {
    let h = w / 2;
    let pixels: Vec<image::Rgb<f32>> = (0..w * h)
        .map(|i| {
            let u = ((i % w) as f32 + 0.5) / w as f32;
            let v = ((i / w) as f32 + 0.5) / h as f32;
            let (phi, theta) = (u * std::f32::consts::TAU, v * std::f32::consts::PI);
            let d = [
                phi.sin() * theta.sin(),
                theta.cos(),
                -phi.cos() * theta.sin(),
            ];
            image::Rgb(sky(d))
        })
        .collect();
    image::codecs::hdr::HdrEncoder::new(std::fs::File::create(path).unwrap())
        .encode(&pixels, w, h)
        .unwrap();
}

fn render(out: &Path, args: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_pinhole"))
        .args(["render", "-o", out.to_str().unwrap()])
        .args(args)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{}: {}",
        out.display(),
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn goldens_under_an_environment() {
    let bless = common::blessing();
    let tmp = std::env::temp_dir().join(format!("pinhole-golden-env-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let map = tmp.join("sky.hdr");
    write_sky(&map, 512);
    let map = map.to_str().unwrap().to_string();
    let mut jobs: Vec<(String, Vec<String>)> = Vec::new();
    for renderer in ["raster", "trace"] {
        let base = vec![
            "--size".to_string(),
            "160x90".into(),
            "--renderer".into(),
            renderer.into(),
        ];
        let with = |extra: &[&str]| {
            let mut v = base.clone();
            v.extend(extra.iter().map(|s| s.to_string()));
            v
        };
        jobs.push((
            format!("default.{renderer}.environment.png"),
            with(&["--environment", &map]),
        ));
        jobs.push((
            format!("default.{renderer}.gradient.png"),
            with(&["--environment", "gradient:#8fb4e8,#3a3028"]),
        ));
        let model = "gltf/DamagedHelmet/glTF-Binary/DamagedHelmet.glb";
        if let Some(m) = common::asset(model) {
            let mut v = with(&[
                "--environment",
                &map,
                "--eye",
                "2.6,0.9,4.6",
                "--target",
                "0,0,0",
                "--fov",
                "35",
            ]);
            v.insert(0, m.to_str().unwrap().to_string());
            jobs.push((format!("damaged-helmet.{renderer}.environment.png"), v));
        }
    }
    let mut failures = Vec::new();
    for (name, args) in &jobs {
        let out: PathBuf = tmp.join(name);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        render(&out, &args);
        failures.extend(common::check_png(&out, name, bless));
    }
    let _ = std::fs::remove_dir_all(&tmp);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
