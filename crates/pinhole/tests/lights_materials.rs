//! Area lights and the MTL illumination models against closed forms:
//! the irradiance of a square emitter (its form factor), the mirror's
//! reflection law, Snell's law through a glass sphere; the rasterizer's
//! stand-in lights against the ray tracer's area light; the noise of the
//! area light's sampling against 1/√n.

use std::path::PathBuf;

use glam::{Mat4, Vec3};
use pinhole::camera::{Camera, ProjectionKind};
use pinhole::geometry::procedural::{plane, uv_sphere};
use pinhole::render::{render, RenderOptions, Renderer};
use pinhole::scene::{Material, Scene};

/// A square emitter of side `a`, radiance `l`, facing down at height `h`
/// over a white Lambertian floor (no ambient, no other light).
fn emitter_over_floor(a: f32, h: f32, l: f32) -> Scene {
    let mut s = Scene {
        ambient: Vec3::ZERO,
        ..Scene::default()
    };
    let matte = Material {
        specular: Vec3::ZERO,
        ..Material::plastic(Vec3::ONE)
    };
    s.add(
        "floor",
        plane(40.0, 40.0, 1).unwrap(),
        Mat4::IDENTITY,
        matte,
    );
    let lamp = Material {
        emissive: Vec3::splat(l),
        diffuse: Vec3::ZERO,
        ambient: Vec3::ZERO,
        specular: Vec3::ZERO,
        ..Material::default()
    };
    // The plane faces +y: turned over, it faces the floor.
    s.add(
        "lamp",
        plane(a, a, 1).unwrap(),
        Mat4::from_translation(Vec3::new(0.0, h, 0.0))
            * Mat4::from_rotation_x(std::f32::consts::PI),
        lamp,
    );
    s
}

/// A camera beside the lamp looking straight down at the floor's centre
/// with a narrow field (the floor there is nearly uniformly lit).
fn down(h: f32, fov_deg: f32) -> Camera {
    Camera::from_parts(
        Vec3::new(0.0, h * 0.5, 0.0),
        Vec3::ZERO,
        Vec3::Z,
        ProjectionKind::Perspective,
        fov_deg.to_radians(),
        1.0,
        0.01,
        10.0 * h,
    )
    .unwrap()
}

/// The form factor from a floor point to a parallel rectangle of sides
/// `w`, `l` at height `h` with a corner straight above it.
fn corner_form_factor(w: f64, l: f64, h: f64) -> f64 {
    let (x, y) = (w / h, l / h);
    let (sx, sy) = ((1.0 + x * x).sqrt(), (1.0 + y * y).sqrt());
    (x / sx * (y / sx).atan() + y / sy * (x / sy).atan()) / (2.0 * std::f64::consts::PI)
}

fn traced(scene: &Scene, cam: &Camera, w: u32, n: u32) -> Vec<f32> {
    let o = RenderOptions {
        renderer: Renderer::Trace,
        area_light_samples: n,
        ..RenderOptions::default()
    };
    render(scene, cam, w, w, &o, None)
        .unwrap()
        .fb
        .color
        .iter()
        .map(|c| c.x)
        .collect()
}

fn mean_sd(v: &[f32]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().map(|&x| x as f64).sum::<f64>() / n;
    let var = v.iter().map(|&x| (x as f64 - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, var.sqrt())
}

/// Under the centre of a square lamp of side 1 at height 1 the floor's
/// irradiance is `E = π L F` with `F = 4 F_corner(½, ½, 1)`, so a white
/// Lambertian floor shows `L F` (the notes' `k_d I N·L` with the area
/// light's `I = L cos θ_e dA/(π d²)`). The traced mean over the centre's
/// pixels must match within four standard errors of the sampling.
#[test]
fn a_floor_under_a_square_area_light_has_the_form_factors_irradiance() {
    let (a, h, l) = (1.0, 1.0, 3.0);
    let scene = emitter_over_floor(a, h, l);
    let px = traced(&scene, &down(h, 1.0), 24, 64);
    let (mean, sd) = mean_sd(&px);
    let expected = l as f64 * 4.0 * corner_form_factor(0.5, 0.5, h as f64);
    let se = sd / (px.len() as f64).sqrt();
    eprintln!("traced {mean:.5} ± {se:.5}, form factor {expected:.5}");
    assert!(
        (mean - expected).abs() < 4.0 * se + 1e-4,
        "{mean} vs {expected} (se {se})"
    );
    // And it is not trivially near: without the lamp the floor is black.
    assert!(expected > 0.5);
}

/// The area light's noise falls as 1/√n: the pixel-to-pixel standard
/// deviation of a uniformly lit patch with 4, 16 and 64 shadow rays.
#[test]
fn area_light_noise_falls_as_one_over_the_root_of_the_samples() {
    let scene = emitter_over_floor(1.0, 1.0, 3.0);
    let sd: Vec<f64> = [4, 16, 64]
        .iter()
        .map(|&n| mean_sd(&traced(&scene, &down(1.0, 1.0), 24, n)).1)
        .collect();
    eprintln!("sd at 4, 16, 64 samples: {sd:?}");
    for w in sd.windows(2) {
        let ratio = w[0] / w[1];
        assert!((1.5..2.6).contains(&ratio), "expected 2, got {ratio}");
    }
}

/// Both renderers light a scene lit only by an emitter: the rasterizer's
/// 16 stand-in spot lights against the ray tracer's area light (256
/// shadow rays), on the floor's mean brightness seen from above, within
/// 5 %.
#[test]
fn raster_and_trace_agree_on_a_scene_lit_only_by_an_emitter() {
    let scene = emitter_over_floor(1.0, 1.5, 3.0);
    let cam = down(1.5, 60.0);
    let mean = |renderer| {
        let o = RenderOptions {
            renderer,
            area_light_samples: if renderer == Renderer::Raster {
                16
            } else {
                256
            },
            ..RenderOptions::default()
        };
        let fb = render(&scene, &cam, 48, 48, &o, None).unwrap().fb;
        fb.color.iter().map(|c| c.x as f64).sum::<f64>() / fb.color.len() as f64
    };
    let (r, t) = (mean(Renderer::Raster), mean(Renderer::Trace));
    eprintln!("raster {r:.4}, trace {t:.4}");
    assert!(t > 0.2, "the floor is lit: {t}");
    assert!((r - t).abs() < 0.05 * t, "raster {r} trace {t}");
}

/// A folder of its own under the system's temporary folder.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pinhole-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Loads an OBJ written with its MTL into a scratch folder.
fn load_obj(name: &str, obj: &str, mtl: &str) -> Scene {
    let d = scratch(name);
    std::fs::write(d.join("m.mtl"), mtl).unwrap();
    std::fs::write(d.join("m.obj"), obj).unwrap();
    let s = pinhole::load(&d.join("m.obj")).unwrap().scene;
    let _ = std::fs::remove_dir_all(&d);
    s
}

/// A mirror (MTL `illum 3`, `Ks 1`) in the plane z = 0 and a red square
/// of `illum 0` (constant colour) at z = 3, x = 1, seen from (0, 0, 5):
/// the reflection law puts the square's image at (1, 0, −3), so the
/// mirror shows red where the line from the eye to the image meets it,
/// x = 0.625, and not at x = −0.625.
#[test]
fn a_mirror_shows_the_wall_where_the_reflection_law_puts_it() {
    let obj = "mtllib m.mtl
v -3 -3 0
v 3 -3 0
v 3 3 0
v -3 3 0
v 0.8 -0.2 3
v 1.2 -0.2 3
v 1.2 0.2 3
v 0.8 0.2 3
usemtl mirror
f 1 2 3
f 1 3 4
usemtl red
f 5 6 7
f 5 7 8
f 5 7 6
f 5 8 7
";
    let mtl = "newmtl mirror\nKa 0 0 0\nKd 0 0 0\nKs 1 1 1\nNs 0\nillum 3\n\nnewmtl red\nKd 1 0 0\nillum 0\n";
    let mut scene = load_obj("mirror", obj, mtl);
    scene.ambient = Vec3::ZERO;
    scene.background = Vec3::ZERO;
    let (w, fov) = (201u32, 60f32);
    let cam = Camera::from_parts(
        Vec3::new(0.0, 0.0, 5.0),
        Vec3::ZERO,
        Vec3::Y,
        ProjectionKind::Perspective,
        fov.to_radians(),
        1.0,
        0.1,
        20.0,
    )
    .unwrap();
    let o = RenderOptions {
        renderer: Renderer::Trace,
        ..RenderOptions::default()
    };
    let fb = render(&scene, &cam, w, w, &o, None).unwrap().fb;
    // The pixel column where the eye sees world x at depth 5 (the mirror).
    let column = |x: f32, depth: f32| {
        let ndc = x / depth / (0.5 * fov.to_radians()).tan();
        ((ndc * 0.5 + 0.5) * w as f32) as usize
    };
    let row = (w / 2) as usize;
    let at = |c: usize| fb.color[row * w as usize + c];
    let reflected = at(column(0.625, 5.0));
    assert_eq!(
        reflected,
        Vec3::new(1.0, 0.0, 0.0),
        "the image in the mirror"
    );
    assert_eq!(at(column(-0.625, 5.0)), Vec3::ZERO, "the other side");
    // The square itself, seen directly at depth 2.
    assert_eq!(at(column(1.0, 2.0)), Vec3::new(1.0, 0.0, 0.0));
    // Just outside the image's predicted edge (x = 0.5 and 0.75 on the
    // mirror for the square's edges at 0.8 and 1.2): black.
    assert_eq!(at(column(0.45, 5.0)), Vec3::ZERO);
    assert_eq!(at(column(0.80, 5.0)), Vec3::ZERO);
}

/// Where a ray through a glass sphere (centre `c`, radius `r`, index `n`)
/// meets the plane z = `z`: Snell's law at both surfaces (None if it
/// misses the sphere or is totally reflected).
fn through_sphere(o: Vec3, d: Vec3, c: Vec3, r: f32, n: f32, z: f32) -> Option<Vec3> {
    let hit = |o: Vec3, d: Vec3, far: bool| {
        let oc = o - c;
        let b = oc.dot(d);
        let disc = b * b - (oc.length_squared() - r * r);
        (disc > 0.0).then(|| o + d * (-b + if far { disc.sqrt() } else { -disc.sqrt() }))
    };
    let refract = |d: Vec3, nrm: Vec3, eta: f32| {
        let cos = -d.dot(nrm);
        let k = 1.0 - eta * eta * (1.0 - cos * cos);
        (k >= 0.0).then(|| (eta * d + (eta * cos - k.sqrt()) * nrm).normalize())
    };
    let p1 = hit(o, d, false)?;
    let d1 = refract(d, (p1 - c) / r, 1.0 / n)?;
    let p2 = hit(p1, d1, true)?;
    let d2 = refract(d1, -(p2 - c) / r, n)?;
    let t = (z - p2.z) / d2.z;
    Some(p2 + d2 * t)
}

/// A glass sphere (MTL `illum 7`, `Ni 1.5`, `Tf 1`) in front of a
/// constant-colour checker (`illum 0`): rendered once with the checker
/// and once with it inverted, the sign of the difference says which
/// square each pixel's refracted ray reached; it must be the square
/// Snell's law predicts wherever the predicted point is clear of the
/// squares' edges.
#[test]
fn a_glass_sphere_refracts_a_checker_as_snell_predicts() {
    let sphere_mesh = uv_sphere(1.0, 96, 48).unwrap();
    let mtl = |flip: bool| {
        let (a, b) = if flip {
            ("0 0 0", "1 1 1")
        } else {
            ("1 1 1", "0 0 0")
        };
        format!(
            "newmtl glass\nKd 0 0 0\nKa 0 0 0\nKs 0 0 0\nNi 1.5\nTf 1 1 1\nillum 7\n\n\
             newmtl a\nKd {a}\nillum 0\n\nnewmtl b\nKd {b}\nillum 0\n"
        )
    };
    // The checker: squares of side 0.5 in the plane z = −3, as quads.
    let mut obj = String::from("mtllib m.mtl\n");
    let mut v = 0;
    for p in &sphere_mesh.positions {
        obj += &format!("v {} {} {}\n", p.x, p.y, p.z);
        v += 1;
    }
    for nrm in &sphere_mesh.normals {
        obj += &format!("vn {} {} {}\n", nrm.x, nrm.y, nrm.z);
    }
    obj += "usemtl glass\n";
    for t in &sphere_mesh.triangles {
        let [a, b, c] = t.map(|i| i + 1);
        obj += &format!("f {a}//{a} {b}//{b} {c}//{c}\n");
    }
    let side = 0.5f32;
    for j in -8i32..8 {
        for i in -8..8 {
            let (x0, y0) = (i as f32 * side, j as f32 * side);
            obj += &format!(
                "v {x0} {y0} -3\nv {} {y0} -3\nv {} {} -3\nv {x0} {} -3\n",
                x0 + side,
                x0 + side,
                y0 + side,
                y0 + side
            );
            let m = if (i + j).rem_euclid(2) == 0 { "a" } else { "b" };
            obj += &format!("usemtl {m}\nf {} {} {} {}\n", v + 1, v + 2, v + 3, v + 4);
            v += 4;
        }
    }
    let cam = Camera::from_parts(
        Vec3::new(0.0, 0.0, 4.0),
        Vec3::ZERO,
        Vec3::Y,
        ProjectionKind::Perspective,
        30f32.to_radians(),
        1.0,
        0.1,
        20.0,
    )
    .unwrap();
    let w = 96u32;
    let o = RenderOptions {
        renderer: Renderer::Trace,
        shadows: false,
        ..RenderOptions::default()
    };
    let frame = |flip| {
        let mut s = load_obj("glass", &obj, &mtl(flip));
        s.ambient = Vec3::ZERO;
        render(&s, &cam, w, w, &o, None).unwrap().fb
    };
    let (plain, flipped) = (frame(false), frame(true));
    let rays = pinhole::trace::camera::CameraRays::new(&cam, w, w);
    let (mut checked, mut wrong) = (0, 0);
    for y in 0..w {
        for x in 0..w {
            let ray = rays.ray(x as f32 + 0.5, y as f32 + 0.5, (0.5, 0.5));
            let d = ray.direction.normalize();
            // Only rays that pass through the glass (not grazing it).
            let oc = ray.origin;
            let b = oc.dot(d);
            if b * b - (oc.length_squared() - 1.0) < 0.3 {
                continue;
            }
            let Some(p) = through_sphere(ray.origin, d, Vec3::ZERO, 1.0, 1.5, -3.0) else {
                continue;
            };
            let (u, v) = (p.x / side, p.y / side);
            let margin = 0.15;
            if (u - u.round()).abs() < margin || (v - v.round()).abs() < margin {
                continue;
            }
            let square_a = (u.floor() as i32 + v.floor() as i32).rem_euclid(2) == 0;
            let k = (y * w + x) as usize;
            let diff = plain.color[k].x - flipped.color[k].x;
            checked += 1;
            if (diff > 0.0) != square_a || diff.abs() < 0.2 {
                wrong += 1;
            }
        }
    }
    eprintln!("{wrong} of {checked} refracted pixels disagree with Snell's law");
    assert!(checked > 1000, "{checked}");
    assert!(wrong * 100 <= checked, "{wrong} of {checked}");
}
