//! Auxiliary outputs (AOVs): per pixel, which object and which of its
//! triangles is visible, and the world-space normal there.
//!
//! Produced by both renderers beside the colour and depth of the frame
//! buffer: the rasterizer records its visibility buffer (the winning source
//! triangle of each pixel, [`render_raster`]), the ray tracer the first
//! sample's primary hit ([`render_trace`]); both are resolved here into
//! [`AuxBuffers`]. Consumed by the Python package (`instance_id`,
//! `triangle_id`, `normal`).
//!
//! Definitions, the same for both renderers:
//! - `instance_id` is the index of the visible object in `Scene::objects`;
//!   analytic spheres follow the objects (`objects.len() + k` for sphere
//!   `k`), then planes (`objects.len() + spheres.len() + k`); −1 where
//!   nothing is visible (exactly where the depth is +inf).
//! - `triangle_id` is the index of the visible triangle in that object's
//!   mesh (`Mesh::triangles`); 0 for a sphere or plane, which are one
//!   primitive each (the rasterizer's tessellation is not exposed); −1 for
//!   background.
//! - `normal` is the unit shading normal (interpolated vertex normals,
//!   world space) turned to the side the surface is seen from, as `normals`
//!   shading shows it; zero for background.
//!
//! Both take the pixel centre of the first sample: for the ray tracer with
//! several samples or a lens, that sample's ray, the one its depth comes
//! from, so the ids agree with the depth map pixel for pixel.

use std::sync::Mutex;

use glam::{DMat3, DVec3, Vec3};
use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::raster::pipeline::{RasterSettings, RasterView, Rasterizer, RenderStats};
use crate::raster::rasterize::fragment;
use crate::raster::setup::{Chunk, TILE_ROWS};
use crate::raster::FrameBuffer;
use crate::scene::{DrawList, Scene};
use crate::trace::whitted::{TraceScene, TraceStats, Tracer};
use crate::trace::{Hit, Ray};

/// A visibility-buffer entry: the source triangle, with [`BACK`] set when it
/// is seen from behind; [`NONE`] for background.
const NONE: u32 = u32::MAX;
/// The back-facing flag of a visibility entry.
const BACK: u32 = 1 << 31;

/// The ray tracer's record of every pixel's first-sample ray and hit.
pub(crate) type HitCapture = Mutex<Vec<Option<(Ray, Hit)>>>;

/// Per-pixel ids and normals of one frame, row-major from the top-left.
#[derive(Clone, Debug, PartialEq)]
pub struct AuxBuffers {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// The visible object (see the module docs), −1 for background.
    pub instance_id: Vec<i32>,
    /// The visible triangle of that object's mesh, −1 for background.
    pub triangle_id: Vec<i32>,
    /// The unit world normal facing the viewer, zero for background.
    pub normal: Vec<Vec3>,
}

impl AuxBuffers {
    fn new(width: u32, height: u32) -> AuxBuffers {
        let n = width as usize * height as usize;
        AuxBuffers {
            width,
            height,
            instance_id: vec![-1; n],
            triangle_id: vec![-1; n],
            normal: vec![Vec3::ZERO; n],
        }
    }
}

/// The index of each object's first triangle in the draw list, by object
/// (objects without triangles get the next one's start).
fn first_triangles(draw: &DrawList) -> Vec<u32> {
    let mut first: Vec<u32> = Vec::new();
    for (t, &o) in draw.triangle_object[..draw.mesh_triangles]
        .iter()
        .enumerate()
    {
        while first.len() <= o as usize {
            first.push(t as u32);
        }
    }
    first
}

/// Hook of the rasterizer's tile loop: stores tile `tile`'s visible source
/// triangles (and whether each is back-facing) into the full-image `out`.
pub(crate) fn capture_tile(
    out: &Mutex<Vec<u32>>,
    chunks: &[Chunk],
    tile: usize,
    width: usize,
    ids: &[u32],
) {
    let mut all = out.lock().unwrap_or_else(|e| e.into_inner());
    let start = tile * TILE_ROWS as usize * width;
    let n = ids.len().min(all.len().saturating_sub(start));
    for (dst, &packed) in all[start..start + n].iter_mut().zip(ids) {
        *dst = match fragment(packed) {
            None => NONE,
            Some(id) => {
                let t = &chunks[(id >> 16) as usize].triangles[(id & 0xffff) as usize];
                t.source | if t.back_facing { BACK } else { 0 }
            }
        };
    }
}

/// Rasterizes as [`Rasterizer::render_with_casters`] does (shadow maps
/// drawn from `casters`; pass `draw` again when nothing is culled) and
/// returns the auxiliary outputs as well. Errors as `render`, and for wireframe rendering, which
/// has lines, not surfaces.
pub fn render_raster(
    rasterizer: &mut Rasterizer,
    draw: &DrawList,
    casters: &DrawList,
    view: &RasterView,
    settings: &RasterSettings,
    fb: &mut FrameBuffer,
    progress: Option<&(dyn Fn(usize, usize) + Sync)>,
) -> Result<(RenderStats, AuxBuffers)> {
    if settings.wireframe {
        return Err(Error::Unsupported(
            "instance_id, triangle_id and normal outputs of a wireframe rendering".into(),
        ));
    }
    if settings.visibility != crate::raster::visibility::Visibility::ZBuffer {
        // The list-priority algorithms draw without the visibility buffer.
        return Err(Error::Unsupported(format!(
            "instance_id, triangle_id and normal outputs with visibility {:?} (use the z-buffer)",
            settings.visibility
        )));
    }
    let (w, h) = (fb.width, fb.height);
    rasterizer.capture = Some(Mutex::new(vec![NONE; w as usize * h as usize]));
    let stats = rasterizer.render_with_casters(draw, casters, view, settings, fb, progress);
    let visible = rasterizer
        .capture
        .take()
        .map(|m| m.into_inner().unwrap_or_else(|e| e.into_inner()))
        .unwrap_or_default();
    let stats = stats?;
    let vp = settings
        .viewport
        .unwrap_or(crate::camera::Viewport::full(w, h));
    let mut aux = AuxBuffers::new(w, h);
    let first = first_triangles(draw);
    let clip = view.clip_from_world;
    let wu = w as usize;
    // In parallel over rows; each pixel's result depends on its entry alone
    // (the cache below only saves work), so threads do not change it.
    aux.instance_id
        .par_chunks_mut(wu)
        .zip(aux.triangle_id.par_chunks_mut(wu))
        .zip(aux.normal.par_chunks_mut(wu))
        .zip(visible.par_chunks(wu))
        .enumerate()
        .for_each(|(y, (((ids, tris), normals_out), row))| {
            // Neighbouring pixels mostly show the same triangle: its inverse
            // clip-space matrix is made once per run.
            let mut cached: Option<(u32, DMat3, [Vec3; 3], bool)> = None;
            for (x, &entry) in row.iter().enumerate() {
                if entry == NONE {
                    continue;
                }
                let source = entry & !BACK;
                let t = source as usize;
                let object = draw.triangle_object[t];
                ids[x] = object as i32;
                tris[x] = if t < draw.mesh_triangles {
                    (source - first[object as usize]) as i32
                } else {
                    0
                };
                let (inv, normals, back) = match &cached {
                    Some((s, inv, n, b)) if *s == entry => (*inv, *n, *b),
                    _ => {
                        let tri = draw.triangles[t];
                        // Columns (x, y, w) of the corners in clip space: a
                        // point with weights b maps to M·b, and its NDC is
                        // (M·b).xy / (M·b).z.
                        let c = tri.map(|v| clip * draw.positions[v as usize].extend(1.0));
                        let m = DMat3::from_cols(
                            DVec3::new(c[0].x as f64, c[0].y as f64, c[0].w as f64),
                            DVec3::new(c[1].x as f64, c[1].y as f64, c[1].w as f64),
                            DVec3::new(c[2].x as f64, c[2].y as f64, c[2].w as f64),
                        );
                        let n = tri.map(|v| draw.normals[v as usize]);
                        let v = (m.inverse(), n, entry & BACK != 0);
                        cached = Some((entry, v.0, v.1, v.2));
                        v
                    }
                };
                // The pixel centre in NDC, the inverse of the front end's
                // window map.
                let ndc_x = ((x as f64 + 0.5 - vp.x as f64) / vp.width as f64) * 2.0 - 1.0;
                let ndc_y = 1.0 - ((y as f64 + 0.5 - vp.y as f64) / vp.height as f64) * 2.0;
                let q = inv * DVec3::new(ndc_x, ndc_y, 1.0);
                let b = (q / (q.x + q.y + q.z)).as_vec3();
                let n =
                    (normals[0] * b.x + normals[1] * b.y + normals[2] * b.z).normalize_or(Vec3::Z);
                normals_out[x] = if back { -n } else { n };
            }
        });
    Ok((stats, aux))
}

/// Ray traces as [`Tracer::render`] does and returns the auxiliary outputs
/// as well. `scene` and `trace_scene` must be the ones the tracer was made
/// from.
pub fn render_trace(
    tracer: &mut Tracer<'_>,
    scene: &Scene,
    trace_scene: &TraceScene<'_>,
    draw: &DrawList,
    fb: &mut FrameBuffer,
    progress: Option<&(dyn Fn(usize, usize) + Sync)>,
) -> (TraceStats, AuxBuffers) {
    let (w, h) = (fb.width, fb.height);
    tracer.capture = Some(Mutex::new(vec![None; w as usize * h as usize]));
    let stats = tracer.render(fb, progress);
    let hits: Vec<Option<(Ray, Hit)>> = tracer
        .capture
        .take()
        .map(|m| m.into_inner().unwrap_or_else(|e| e.into_inner()))
        .unwrap_or_default();
    let mut aux = AuxBuffers::new(w, h);
    let first = first_triangles(draw);
    let (objects, spheres) = (scene.objects.len(), scene.spheres.len());
    let mesh = draw.mesh_triangles;
    let wu = w as usize;
    aux.instance_id
        .par_chunks_mut(wu)
        .zip(aux.triangle_id.par_chunks_mut(wu))
        .zip(aux.normal.par_chunks_mut(wu))
        .zip(hits.par_chunks(wu))
        .for_each(|(((ids, tris), normals), row)| {
            for (x, entry) in row.iter().enumerate() {
                let Some((ray, hit)) = entry else {
                    continue;
                };
                let p = hit.primitive as usize;
                let (instance, triangle) = if p < mesh {
                    let o = draw.triangle_object[p];
                    (o as usize, p as u32 - first[o as usize])
                } else if p < mesh + spheres {
                    (objects + (p - mesh), 0)
                } else {
                    (objects + spheres + (p - mesh - spheres), 0)
                };
                ids[x] = instance as i32;
                tris[x] = triangle as i32;
                normals[x] = trace_scene.shading_normal(ray, hit);
            }
        });
    (stats, aux)
}
