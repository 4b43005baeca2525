//! `pinhole bench trace`: the Embree comparison. Loads the workload's mesh,
//! times the acceleration-structure build, then finds the closest hit of
//! every ray (distance and triangle id into output arrays, no shading).
//! And `pinhole bench accel`: every structure on the teapot in a stadium.

use std::path::Path;
use std::time::Instant;

use glam::{Mat4, Vec3};
use pinhole::render::{RenderOptions, Renderer, SceneCache};
use pinhole::scene::{DrawList, Material, Scene};
use pinhole::trace::accel::AccelKind;
use pinhole::trace::Ray;
use pinhole::trace::TraceScene;
use pinhole::{Error, Result};
use rayon::prelude::*;

use super::measure::{median, round3};
use super::workload::{read_workload, Workload};

/// The two ray sets of the peers' workload.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum RaySet {
    /// One ray per pixel centre from the eye, row 0 at the top.
    Coherent,
    /// The workload's random rays (origins and directions in .npy files).
    Incoherent,
}

/// Reads a float32 (N, 3) `.npy` array.
fn read_npy_vec3(path: &Path) -> Result<Vec<Vec3>> {
    let bytes = std::fs::read(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let bad = |m: &str| Error::parse(path, m.to_string());
    if bytes.len() < 10 || &bytes[..6] != b"\x93NUMPY" {
        return Err(bad("not a .npy file"));
    }
    let (hlen, start) = match bytes[6] {
        1 => (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10),
        _ if bytes.len() >= 12 => (
            u32::from_le_bytes(bytes[8..12].try_into().unwrap()) as usize,
            12,
        ),
        _ => return Err(bad("truncated header")),
    };
    let header = bytes
        .get(start..start + hlen)
        .and_then(|h| std::str::from_utf8(h).ok())
        .ok_or_else(|| bad("truncated header"))?;
    if !header.contains("'<f4'") || header.contains("'fortran_order': True") {
        return Err(bad("expected a little-endian float32 C-order array"));
    }
    let body = &bytes[start + hlen..];
    if body.len() % 12 != 0 {
        return Err(bad("the data is not a whole number of 3-vectors"));
    }
    Ok(body
        .chunks_exact(12)
        .map(|c| {
            let f = |i: usize| f32::from_le_bytes(c[i * 4..i * 4 + 4].try_into().unwrap());
            Vec3::new(f(0), f(1), f(2))
        })
        .collect())
}

/// The peers' coherent rays: one per pixel centre from the eye, direction
/// normalised, listed tile by tile (8×8 pixels, tiles in raster order) as
/// a renderer traces them (Embree's native harness likewise reorders rays
/// into its trace order).
fn coherent_rays(w: &Workload) -> Result<Vec<Ray>> {
    let c = &w.camera;
    let view = pinhole::camera::View::look_at(c.eye.into(), c.target.into(), c.up.into())?;
    let tan = (c.fovy_deg.to_radians() * 0.5).tan();
    let aspect = w.width as f32 / w.height as f32;
    let mut rays = Vec::with_capacity((w.width * w.height) as usize);
    const TILE: u32 = 8;
    let tiles = (0..w.height.div_ceil(TILE))
        .flat_map(|ty| (0..w.width.div_ceil(TILE)).map(move |tx| (tx, ty)));
    let pixels = tiles.flat_map(|(tx, ty)| {
        (ty * TILE..((ty + 1) * TILE).min(w.height))
            .flat_map(move |y| (tx * TILE..((tx + 1) * TILE).min(w.width)).map(move |x| (x, y)))
    });
    {
        for (x, y) in pixels {
            let px = (2.0 * (x as f32 + 0.5) / w.width as f32 - 1.0) * tan * aspect;
            let py = (1.0 - 2.0 * (y as f32 + 0.5) / w.height as f32) * tan;
            let d = (view.u * px + view.v * py - view.n).normalize();
            rays.push(Ray::new(view.eye, d));
        }
    }
    Ok(rays)
}

pub fn run(
    workload: &Path,
    set: RaySet,
    threads: Option<usize>,
    kind: AccelKind,
    passes: usize,
    levels: pinhole::trace::accel::instance::Levels,
) -> Result<()> {
    if passes == 0 {
        return Err(Error::invalid("--passes must be at least 1"));
    }
    crate::args::set_threads(threads)?;
    let w = read_workload(workload)?;
    let (mesh, _) = pinhole::scene::load::load_model(&w.mesh)?;
    let mut scene = Scene::default();
    scene.add("workload", mesh, Mat4::IDENTITY, Material::default());
    let rays = match set {
        RaySet::Coherent => coherent_rays(&w)?,
        RaySet::Incoherent => {
            let files = w
                .rays
                .as_ref()
                .ok_or_else(|| Error::parse(workload, "no incoherent rays in the workload"))?;
            let o = read_npy_vec3(&files.incoherent.origins)?;
            let d = read_npy_vec3(&files.incoherent.directions)?;
            if o.len() != d.len() || o.len() != files.incoherent.count {
                return Err(Error::parse(
                    workload,
                    format!(
                        "{} origins, {} directions, {} rays announced",
                        o.len(),
                        d.len(),
                        files.incoherent.count
                    ),
                ));
            }
            o.into_iter().zip(d).map(|(o, d)| Ray::new(o, d)).collect()
        }
    };
    // Build: the median of three, each in a new cache of the render
    // facade (the structure alone: the report's build time), the rays then
    // traced through the last one's structure.
    let options = RenderOptions {
        renderer: Renderer::Trace,
        accel: kind,
        levels,
        threads,
        ..RenderOptions::default()
    };
    let mut builds = Vec::new();
    let mut cache = SceneCache::new();
    for _ in 0..3 {
        cache = SceneCache::new();
        cache.prepare(&scene, &options)?;
        builds.push(cache.trace_scene(&scene)?.report().build.as_secs_f64() * 1e3);
    }
    let ts = cache.trace_scene(&scene)?;
    let mut t_out = vec![f32::INFINITY; rays.len()];
    let mut id_out = vec![-1i32; rays.len()];
    let mut rates = Vec::new();
    for pass in 0..passes + 1 {
        let t = Instant::now();
        ts.closest_hits(&rays, set == RaySet::Coherent, &mut t_out, &mut id_out);
        let secs = t.elapsed().as_secs_f64();
        if pass > 0 {
            rates.push(rays.len() as f64 / secs / 1e6);
        }
    }
    let hits = id_out.par_iter().filter(|&&i| i >= 0).count();
    let name = w
        .mesh
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let (build_median, rate_median) = (median(&mut builds), median(&mut rates));
    let line = serde_json::json!({
        "work": "trace",
        "mesh": name,
        "triangles": scene.triangle_count(),
        "rays": match set { RaySet::Coherent => "coherent", RaySet::Incoherent => "incoherent" },
        "accel": kind.name(),
        "levels": levels.name(),
        "threads": rayon::current_num_threads(),
        "isa": pinhole::math::isa::active().name(),
        "memory_bytes": ts.report().memory,
        "build_ms": {"median": round3(build_median), "min": round3(builds[0]), "max": round3(builds[builds.len() - 1]), "n": builds.len()},
        "mrays_per_s": {"median": round3(rate_median), "min": round3(rates[0]), "max": round3(rates[rates.len() - 1]), "n": rates.len()},
        "hit_fraction": round3(hits as f64 / rays.len() as f64),
    });
    println!("{line}");
    Ok(())
}

/// `pinhole bench accel`: the table of all structures on the teapot in a
/// stadium, two views: the teapot close up from the stands (narrow field of
/// view: most rays hit the dense model) and the whole stadium (wide: most
/// rays hit big sparse triangles, a few the teapot).
pub fn accel_table(threads: Option<usize>, with_brute_force: bool) -> Result<()> {
    use pinhole::camera::{Camera, ProjectionKind};
    use pinhole::trace::camera::CameraRays;
    crate::args::set_threads(threads)?;
    let scene = pinhole::scene::default::teapot_in_stadium();
    let draw = DrawList::from_scene(&scene);
    // Few rays: the uniform grid tests tens of thousands of triangles for
    // each ray through the teapot, which is the point of the scene.
    let (w, h) = (160u32, 120u32);
    let views = [
        ("teapot view", Vec3::new(0.0, 12.0, 60.0), 2.5f32),
        ("stadium view", Vec3::new(0.0, 40.0, 95.0), 70.0),
    ];
    let mut ray_sets = Vec::new();
    for (name, eye, fov) in views {
        let cam = Camera::from_parts(
            eye,
            Vec3::new(0.0, 0.6, 0.0),
            Vec3::Y,
            ProjectionKind::Perspective,
            fov.to_radians(),
            w as f32 / h as f32,
            0.1,
            1000.0,
        )?;
        let gen = CameraRays::new(&cam, w, h);
        let rays: Vec<Ray> = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .map(|(x, y)| gen.ray(x as f32 + 0.5, y as f32 + 0.5, (0.5, 0.5)))
            .collect();
        ray_sets.push((name, rays));
    }
    println!(
        "teapot in a stadium: {} triangles ({} in the teapot), {}x{} rays per view, {} threads, single rays",
        draw.triangles.len(),
        scene.objects[0].mesh.triangle_count() + scene.objects[1].mesh.triangle_count(),
        w,
        h,
        rayon::current_num_threads()
    );
    println!();
    println!("| structure | build ms | memory MiB | nodes | teapot view Mrays/s | nodes / ray | triangles / ray | stadium view Mrays/s | nodes / ray | triangles / ray |");
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let mut reference: Option<Vec<Vec<i32>>> = None;
    for kind in AccelKind::ALL {
        if kind == AccelKind::None && !with_brute_force {
            continue;
        }
        let mut ts = TraceScene::new(&scene, &draw, kind)?;
        let mut cells = Vec::new();
        let mut ids_all = Vec::new();
        for (_, rays) in &ray_sets {
            let mut t = vec![0.0; rays.len()];
            let mut id = vec![0; rays.len()];
            let start = Instant::now();
            ts.closest_hits(rays, false, &mut t, &mut id);
            let rate = rays.len() as f64 / start.elapsed().as_secs_f64() / 1e6;
            let (nodes, prims) = ts.measure_queries(rays, 1.0);
            cells.push(format!("{rate:.3} | {nodes:.1} | {prims:.1}"));
            ids_all.push(id);
        }
        // Every structure must find the same closest triangles.
        match &reference {
            None => reference = Some(ids_all),
            Some(r) if *r != ids_all => {
                return Err(Error::invalid(format!(
                    "{kind} disagrees with the first structure's hits"
                )));
            }
            _ => {}
        }
        let rep = ts.report();
        println!(
            "| {} | {:.1} | {:.2} | {} | {} | {} |",
            kind,
            rep.build.as_secs_f64() * 1e3,
            rep.memory as f64 / (1 << 20) as f64,
            rep.nodes,
            cells[0],
            cells[1]
        );
    }
    Ok(())
}
