//! The rasterizer's auxiliary outputs: its visibility buffer (the winning
//! source triangle of each pixel, recorded by the tile loop through
//! [`capture_tile`]) resolved into the frame's [`AuxBuffers`] (definitions
//! in `frame::AuxBuffers`' module).

use glam::{DMat3, DVec3, Vec3};
use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::frame::aux::{chunks_or_empty, put};
use crate::frame::{AuxBuffers, FrameBuffer};
use crate::raster::lines::overlay::PRIMITIVE_ID;
use crate::raster::pipeline::Rasterizer;
use crate::raster::rasterize::fragment;
use crate::raster::settings::{RasterSettings, RasterView};
use crate::raster::setup::Chunk;
use crate::raster::stats::RenderStats;
use crate::scene::DrawList;

/// A visibility-buffer entry: the source triangle, with [`BACK`] set when it
/// is seen from behind; [`NONE`] for background.
pub(crate) const NONE: u32 = u32::MAX;
/// The back-facing flag of a visibility entry.
const BACK: u32 = 1 << 31;

/// Hook of the rasterizer's tile loop: stores a tile's visible source
/// triangles (and whether each is back-facing) into its band `out` of the
/// full-image capture buffer, every entry of it.
pub(crate) fn capture_tile(out: &mut [u32], chunks: &[Chunk], ids: &[u32]) {
    for (dst, &packed) in out.iter_mut().zip(ids) {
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
/// returns the auxiliary outputs as well, written into every pixel of
/// `aux`'s non-empty arrays. Errors as
/// `render`, and for wireframe rendering, which has lines, not surfaces.
#[allow(clippy::too_many_arguments)]
pub fn render_raster(
    rasterizer: &mut Rasterizer,
    draw: &DrawList,
    casters: &DrawList,
    view: &RasterView,
    settings: &RasterSettings,
    fb: &mut FrameBuffer,
    aux: AuxBuffers,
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
    let n = w as usize * h as usize;
    // The last frame's capture array when it has the size (every entry is
    // written again).
    let spare = rasterizer.capture_spare.take().filter(|v| v.len() == n);
    rasterizer.capture = Some(spare.unwrap_or_else(|| vec![NONE; n]));
    let stats = rasterizer.render_with_casters(draw, casters, view, settings, fb, progress);
    let visible = rasterizer.capture.take().unwrap_or_default();
    let stats = stats?;
    let vp = settings
        .viewport
        .unwrap_or(crate::camera::Viewport::full(w, h));
    let mut aux = aux;
    let first = draw.first_triangles();
    let clip = view.clip_from_world;
    let (wu, hu) = (w as usize, h as usize);
    let rows: Vec<_> = chunks_or_empty(&mut aux.instance_id, wu, hu)
        .into_iter()
        .zip(chunks_or_empty(&mut aux.triangle_id, wu, hu))
        .zip(chunks_or_empty(&mut aux.normal, wu, hu))
        .zip(chunks_or_empty(&mut aux.albedo, wu, hu))
        .zip(visible.chunks(wu))
        .collect();
    // In parallel over rows; each pixel's result depends on its entry alone
    // (the cache below only saves work), so threads do not change it. Every
    // pixel of each buffer is written (a reused one holds an old frame).
    rows.into_par_iter().enumerate().for_each(
        |(y, ((((ids, tris), normals_out), albedo), row))| {
            // Neighbouring pixels mostly show the same triangle: its inverse
            // clip-space matrix is made once per run.
            let mut cached: Option<(u32, DMat3, [Vec3; 3], bool)> = None;
            for (x, &entry) in row.iter().enumerate() {
                if entry == NONE {
                    put(ids, x, -1);
                    put(tris, x, -1);
                    put(normals_out, x, Vec3::ZERO);
                    put(albedo, x, Vec3::ZERO);
                    continue;
                }
                if entry & (BACK | PRIMITIVE_ID) == PRIMITIVE_ID {
                    // A point or line: ids from its set; no normal.
                    let (id, tri) = draw.primitives.resolve(entry & !PRIMITIVE_ID);
                    put(ids, x, id);
                    put(tris, x, tri);
                    put(normals_out, x, Vec3::ZERO);
                    put(albedo, x, Vec3::ZERO);
                    continue;
                }
                let source = entry & !BACK;
                let t = source as usize;
                let object = draw.triangle_object[t];
                put(ids, x, object as i32);
                put(
                    tris,
                    x,
                    if t < draw.mesh_triangles {
                        (source - first[object as usize]) as i32
                    } else {
                        0
                    },
                );
                if normals_out.is_empty() && albedo.is_empty() {
                    continue;
                }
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
                if !normals_out.is_empty() {
                    let n = (normals[0] * b.x + normals[1] * b.y + normals[2] * b.z)
                        .normalize_or(Vec3::Z);
                    normals_out[x] = if back { -n } else { n };
                }
                if !albedo.is_empty() {
                    let m = &draw.materials[draw.triangle_material[t] as usize];
                    albedo[x] = match &m.diffuse_map {
                        None => m.diffuse,
                        Some(_) => {
                            let uv = draw.triangles[t].map(|v| draw.uvs[v as usize]);
                            let at = crate::scene::UvFootprint {
                                uv: uv[0] * b.x + uv[1] * b.y + uv[2] * b.z,
                                ..Default::default()
                            };
                            m.diffuse * m.diffuse_texel(&at).truncate()
                        }
                    };
                }
            }
        },
    );
    rasterizer.capture_spare = Some(visible);
    Ok((stats, aux))
}
