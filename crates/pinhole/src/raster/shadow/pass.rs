//! The depth pass: the scene's depth seen through one pass's clip matrix,
//! drawn with the rasterizer's own front end (`raster::setup`) and a
//! depth-only back end per tile (half-space scan conversion, depth test
//! "less"), with alpha-tested casters tested per fragment and each
//! block's depth range taken while its rows are in cache.
//!
//! Reads the draw list and the casters' modes (`casters`); writes the
//! window depths of a [`super::depth_map::DepthMap`].

use glam::{Mat4, Vec4};
use rayon::prelude::*;
use wide::f32x4;

use super::casters::{Masks, BOTH_SIDES, FRONT_ONLY};
use super::depth_map::{block_ranges, widen_down, BLOCK};
use crate::raster::interpolate::Weights;
use crate::raster::setup::{
    setup, setup_each, tile_rect, transform_vertices, Chunk, WindowMap, TILE_ROWS,
};
use crate::raster::triangle::{halfspace, halfspace_spans, PixelRect, RowDepth, SUBPIXEL_BITS};
use crate::raster::CullMode;
use crate::scene::material::fragment_alpha;
use crate::scene::DrawList;

/// Scratch buffers of a depth-only pass (the rasterizer lends its own).
pub struct DepthScratch<'a> {
    /// Clip-space positions.
    pub clip: &'a mut Vec<Vec4>,
    /// Setup chunks and bins.
    pub chunks: &'a mut Vec<Chunk>,
}

/// A depth-only pass of `draw` through `clip_from_world` into a
/// `width`×`height` buffer, with the pipeline's own front end and back end
/// (no culling, half-space scan conversion, depth test "less"), in parallel
/// over tiles. `out` receives the window depth per pixel, row 0 at the
/// top, and +inf where nothing is drawn. Returns the fragments generated.
pub fn depth_pass(
    draw: &DrawList,
    clip_from_world: &Mat4,
    width: u32,
    height: u32,
    scratch: DepthScratch<'_>,
    out: &mut Vec<f32>,
) -> u64 {
    let pass = PassTriangles {
        modes: None,
        masks: &Masks::default(),
        masked_chunks: &mut Vec::new(),
    };
    depth_pass_ranged(
        draw,
        pass,
        clip_from_world,
        width,
        height,
        scratch,
        out,
        None,
    )
}

/// The triangles of one depth pass: the draw list's, each drawn from both
/// sides, front faces only or not at all as `modes` says ([`pass_modes`](super::casters::pass_modes);
/// `None`: all from both sides), and the alpha-tested ones of [`Masks`],
/// set up into `masked_chunks`.
pub(super) struct PassTriangles<'a> {
    pub(super) modes: Option<&'a [u8]>,
    pub(super) masks: &'a Masks,
    pub(super) masked_chunks: &'a mut Vec<Chunk>,
}

/// [`depth_pass`], and with `ranges` each `BLOCK`-square block's depth
/// range ([`block_ranges`]), taken per tile while its rows are in cache.
#[allow(clippy::too_many_arguments)] // one pass: its triangles, view, size, buffers
pub(super) fn depth_pass_ranged(
    draw: &DrawList,
    pass: PassTriangles<'_>,
    clip_from_world: &Mat4,
    width: u32,
    height: u32,
    scratch: DepthScratch<'_>,
    out: &mut Vec<f32>,
    ranges: Option<&mut Vec<[f32; 2]>>,
) -> u64 {
    let (w, h) = (width as usize, height as usize);
    let map = WindowMap {
        x: 0.0,
        y: 0.0,
        width: width as f32,
        height: height as f32,
        clip: PixelRect {
            x0: 0,
            y0: 0,
            x1: width as i32,
            y1: height as i32,
        },
        tiles: h.div_ceil(TILE_ROWS as usize),
        reach: 0,
    };
    transform_vertices(&draw.positions, clip_from_world, scratch.clip);
    // An open mesh (a floor) must shadow from both sides; a closed one the
    // light is outside of shows it front faces first, and its back faces
    // can go.
    let PassTriangles {
        modes,
        masks,
        masked_chunks,
    } = pass;
    match modes {
        None => setup(
            &draw.triangles,
            scratch.clip,
            &map,
            CullMode::None,
            scratch.chunks,
        ),
        Some(modes) => setup_each(
            &draw.triangles,
            scratch.clip,
            &map,
            |t| match modes[t] {
                BOTH_SIDES => Some(CullMode::None),
                FRONT_ONLY => Some(CullMode::Back),
                _ => None,
            },
            scratch.chunks,
        ),
    };
    if masks.masked.is_empty() {
        masked_chunks.clear();
    } else {
        setup(
            &masks.masked,
            scratch.clip,
            &map,
            CullMode::None,
            masked_chunks,
        );
    }
    let chunks: &[Chunk] = scratch.chunks;
    let masked = MaskedChunks {
        chunks: masked_chunks,
        draw,
        sources: &masks.sources,
    };
    out.resize(w * h, 0.0);
    // Straight into the map, tile by tile: no visibility buffer, no ids,
    // no copy.
    let band = w * TILE_ROWS as usize;
    match ranges {
        None => out
            .par_chunks_mut(band)
            .enumerate()
            .map(|(tile, dst)| depth_tile(chunks, &masked, tile, w, map.clip, dst))
            .sum(),
        Some(ranges) => {
            let blocks = w.div_ceil(BLOCK);
            ranges.resize(blocks * h.div_ceil(BLOCK), [0.0; 2]);
            // TILE_ROWS is a multiple of BLOCK: a tile's blocks are whole.
            let tile_blocks = blocks * TILE_ROWS as usize / BLOCK;
            let fragments = out
                .par_chunks_mut(band)
                .zip(ranges.par_chunks_mut(tile_blocks))
                .enumerate()
                .map(|(tile, (dst, r))| {
                    let f = depth_tile(chunks, &masked, tile, w, map.clip, dst);
                    if f == 0 {
                        // Nothing drawn: every texel is +inf.
                        r.fill([f32::INFINITY; 2]);
                    } else {
                        block_ranges(dst, w, r);
                    }
                    f
                })
                .sum();
            widen_down(ranges, blocks, tile_blocks);
            fragments
        }
    }
}

/// The back end of a depth-only pass: `rasterize::rasterize_tile_with` with
/// half-space scan conversion and the depth test "less", keeping only the
/// depth, written into `dst` (the tile's rows of the map). Returns the
/// fragments generated.
fn depth_tile(
    chunks: &[Chunk],
    masked: &MaskedChunks<'_>,
    tile: usize,
    width: usize,
    clip: PixelRect,
    dst: &mut [f32],
) -> u64 {
    dst.fill(f32::INFINITY);
    let y0 = tile as i32 * TILE_ROWS;
    let rect = tile_rect(clip, tile);
    if rect.y0 >= rect.y1 {
        return 0;
    }
    let mut fragments = 0;
    for chunk in chunks {
        let Some(bin) = chunk.bins.get(tile) else {
            continue;
        };
        for &k in bin {
            let t = &chunk.triangles[k as usize].fixed;
            let (lo, hi) = (t.x.iter().min(), t.x.iter().max());
            let wide = match (lo, hi) {
                (Some(&lo), Some(&hi)) => hi - lo >= SPAN_WIDTH << SUBPIXEL_BITS,
                _ => false,
            };
            if wide {
                // Row by row, four pixels at a time: the same pixels and
                // depths as below.
                halfspace_spans(t, rect, |y, xb, xe, z| {
                    fragments += (xe - xb) as u64;
                    let row = &mut dst[(y - y0) as usize * width..][..width];
                    depth_span(row, xb, xe, z);
                });
            } else {
                halfspace(t, rect, |x, y, z| {
                    fragments += 1;
                    let d = &mut dst[(y - y0) as usize * width + x as usize];
                    if z < *d {
                        *d = z;
                    }
                });
            }
        }
    }
    for chunk in masked.chunks {
        let Some(bin) = chunk.bins.get(tile) else {
            continue;
        };
        for &k in bin {
            let t = &chunk.triangles[k as usize];
            let source = masked.sources[t.source as usize] as usize;
            let draw = masked.draw;
            let material = &draw.materials[draw.triangle_material[source] as usize];
            let uv = draw.triangles[source].map(|v| draw.uvs[v as usize]);
            let weights = Weights::of(chunk, t);
            halfspace(&t.fixed, rect, |x, y, z| {
                fragments += 1;
                let d = &mut dst[(y - y0) as usize * width + x as usize];
                // The camera's alpha test, at the texel's footprint in the
                // map: the fragment is there (alpha 1) or not (0). A
                // blended fragment casts when it stops at least half the
                // light (a map holds one depth; shadow rays are attenuated
                // by 1 − alpha): fully transparent texels never cast.
                if z < *d {
                    let at = weights.uv_footprint(&uv, x as usize, y as usize);
                    let alpha = fragment_alpha(material, material.diffuse_texel(&at).w);
                    if alpha >= blend_cutoff(material) {
                        *d = z;
                    }
                }
            });
        }
    }
    fragments
}

/// The alpha-tested triangles of a pass, set up, and what their
/// fragments need to look up their texels.
struct MaskedChunks<'a> {
    chunks: &'a [Chunk],
    draw: &'a DrawList,
    /// The draw-list triangle of each setup source.
    sources: &'a [u32],
}

/// Triangles at least this many pixels wide are scan-converted a row at
/// a time (`halfspace_spans`); narrower ones pixel by pixel.
const SPAN_WIDTH: i32 = 12;

/// The depth test "less" along pixels `xb..xe` of one row: each pixel
/// keeps the nearer of its depth and `z.at(x)`, four pixels at a time with
/// the scalar's operations in the scalar's order.
#[inline]
fn depth_span(row: &mut [f32], xb: i32, xe: i32, z: RowDepth) {
    let (zy, dzdx, x0) = (f32x4::splat(z.zy), f32x4::splat(z.dzdx), f32x4::splat(z.x0));
    let half = f32x4::splat(0.5);
    let mut x = xb;
    while x + 4 <= xe {
        let xs = f32x4::new([x as f32, (x + 1) as f32, (x + 2) as f32, (x + 3) as f32]);
        let zs = zy + dzdx * ((xs + half) - x0);
        let d: &mut [f32; 4] = (&mut row[x as usize..x as usize + 4])
            .try_into()
            .expect("four pixels");
        let old = f32x4::new(*d);
        *d = zs.simd_lt(old).select(zs, old).to_array();
        x += 4;
    }
    for x in x..xe {
        let v = z.at(x);
        let d = &mut row[x as usize];
        if v < *d {
            *d = v;
        }
    }
}

/// The least alpha at which a fragment of the shadow pass's alpha-tested
/// triangles casts: any (above 0) for a mask, whose fragment alpha is 0 or
/// 1; half for a blend.
fn blend_cutoff(m: &crate::scene::Material) -> f32 {
    match m.alpha_mode {
        crate::scene::AlphaMode::Blend => 0.5,
        _ => f32::MIN_POSITIVE,
    }
}
