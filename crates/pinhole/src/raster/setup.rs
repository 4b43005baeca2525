//! The geometry front end: vertex stage, clipping, back-face culling, the
//! divide by w, the viewport transform, snapping, triangle setup and binning.
//!
//! Consumes the draw list and the view; produces, per chunk of triangles,
//! setup triangles and one bin (a list of setup-triangle indices) per tile.
//! `raster::rasterize` reads the bins. Chunks are processed in parallel; the
//! bins keep the draw order (chunk by chunk, triangle by triangle), so the
//! image does not depend on the number of threads.

use glam::{Mat4, Vec3, Vec4};
use rayon::prelude::*;

use super::clip::{clip_triangle, outcode};
use super::triangle::{doubled_area, sample_bounds, FixedTriangle, PixelRect, SUBPIXEL_ONE};
use super::CullMode;

/// Source triangles per setup chunk. A chunk yields at most 7 setup
/// triangles per source triangle (a triangle clipped by all six planes is a
/// 9-gon), so 8192 keeps chunk-local indices below 2^16.
pub const CHUNK_TRIANGLES: usize = 8192;
/// Rows per tile. Tiles are full-width bands: a small triangle crosses a
/// band boundary rarely (one in sixteen for a 2-pixel triangle), and a band
/// of a 1920-pixel image keeps its depth and id buffers (480 KiB) in L2.
pub const TILE_ROWS: i32 = 32;

/// The pixels of tile `tile` (rows `TILE_ROWS·tile ..` of the image) that
/// lie inside `clip`; empty (`y0 >= y1`) for a tile outside it.
pub fn tile_rect(clip: PixelRect, tile: usize) -> PixelRect {
    let y0 = tile as i32 * TILE_ROWS;
    PixelRect {
        x0: clip.x0,
        x1: clip.x1,
        y0: y0.max(clip.y0),
        y1: (y0 + TILE_ROWS).min(clip.y1),
    }
}

/// How a setup triangle's corners relate to its source triangle's vertices.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Corners {
    /// Corner i is vertex i.
    Identity,
    /// Corners 1 and 2 were swapped to make the triangle positively oriented.
    Swapped,
    /// A piece of a clipped triangle: corner weights are row k of the
    /// chunk's barycentric table.
    Clipped(u32),
}

/// A triangle ready for scan conversion.
#[derive(Clone, Copy, Debug)]
pub struct SetupTriangle {
    /// Snapped window coordinates and window depth.
    pub fixed: FixedTriangle,
    /// 1/w of each corner, for perspective-correct interpolation.
    pub inv_w: [f32; 3],
    /// The source triangle in the draw list.
    pub source: u32,
    /// Corner bookkeeping for attribute interpolation.
    pub corners: Corners,
    /// True when the source triangle is seen from behind.
    pub back_facing: bool,
}

/// One chunk's output: setup triangles, the barycentric table of clipped
/// pieces, and a bin per tile.
#[derive(Default, Debug)]
pub struct Chunk {
    /// Setup triangles, in draw order.
    pub triangles: Vec<SetupTriangle>,
    /// Per clipped piece: the source-triangle weights of its three corners.
    pub clipped_bary: Vec<[Vec3; 3]>,
    /// Indices into `triangles`, one list per tile.
    pub bins: Vec<Vec<u16>>,
}

/// What the front end counted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SetupStats {
    /// Source triangles.
    pub triangles: u64,
    /// Rejected wholly outside one plane of the view volume.
    pub outside: u64,
    /// Culled as back (or front) faces.
    pub culled: u64,
    /// Source triangles that needed clipping.
    pub clipped: u64,
    /// Zero-area or between-pixel-centres triangles that cover nothing.
    pub empty: u64,
    /// Setup triangles binned for rasterization.
    pub binned: u64,
}

impl std::ops::Add for SetupStats {
    type Output = SetupStats;
    fn add(self, o: SetupStats) -> SetupStats {
        SetupStats {
            triangles: self.triangles + o.triangles,
            outside: self.outside + o.outside,
            culled: self.culled + o.culled,
            clipped: self.clipped + o.clipped,
            empty: self.empty + o.empty,
            binned: self.binned + o.binned,
        }
    }
}

/// The vertex stage: every world position to clip space,
/// `clip = clip_from_world · p`.
pub fn transform_vertices(positions: &[Vec3], clip_from_world: &Mat4, out: &mut Vec<Vec4>) {
    out.clear();
    out.par_extend(
        positions
            .par_iter()
            .with_min_len(4096)
            .map(|p| *clip_from_world * p.extend(1.0)),
    );
}

/// Window mapping of the front end: NDC to pixels with y down, z to [0, 1].
#[derive(Clone, Copy, Debug)]
pub struct WindowMap {
    /// Viewport left, top, width, height in pixels.
    pub x: f32,
    /// See `x`.
    pub y: f32,
    /// See `x`.
    pub width: f32,
    /// See `x`.
    pub height: f32,
    /// The pixel rectangle that may be written (image ∩ viewport ∩ scissor).
    pub clip: PixelRect,
    /// Number of tiles (bands of [`TILE_ROWS`]).
    pub tiles: usize,
    /// How far a pixel's samples reach from its centre, in 1/256 pixel
    /// (0 with one sample; `raster::msaa`): triangles are binned by the
    /// pixels their samples can cover.
    pub reach: i32,
}

impl WindowMap {
    /// Divides by w and maps to the window; returns (x, y, z, 1/w).
    #[inline]
    fn window(&self, c: Vec4) -> (f32, f32, f32, f32) {
        let inv_w = 1.0 / c.w;
        let (x, y, z) = (c.x * inv_w, c.y * inv_w, c.z * inv_w);
        (
            self.x + (x + 1.0) * 0.5 * self.width,
            self.y + (1.0 - y) * 0.5 * self.height,
            (z + 1.0) * 0.5,
            inv_w,
        )
    }
}

#[inline]
fn snap(v: f32) -> i32 {
    (v * SUBPIXEL_ONE as f32).round() as i32
}

/// Runs the front end over all triangles into `chunks` (resized and reused).
pub fn setup(
    triangles: &[[u32; 3]],
    clip: &[Vec4],
    map: &WindowMap,
    cull: CullMode,
    chunks: &mut Vec<Chunk>,
) -> SetupStats {
    setup_each(triangles, clip, map, |_| Some(cull), chunks)
}

/// [`setup`] with each triangle's culling given by `cull(index)`: `None`
/// leaves the triangle out (the shadow maps' depth pass culls closed
/// meshes' back faces and leaves out alpha-tested ones, in one list).
pub fn setup_each(
    triangles: &[[u32; 3]],
    clip: &[Vec4],
    map: &WindowMap,
    cull: impl Fn(usize) -> Option<CullMode> + Sync,
    chunks: &mut Vec<Chunk>,
) -> SetupStats {
    let n_chunks = triangles.len().div_ceil(CHUNK_TRIANGLES);
    chunks.resize_with(n_chunks, Chunk::default);
    chunks
        .par_iter_mut()
        .enumerate()
        .map(|(ci, chunk)| {
            let start = ci * CHUNK_TRIANGLES;
            let end = (start + CHUNK_TRIANGLES).min(triangles.len());
            setup_chunk(
                &triangles[start..end],
                start as u32,
                clip,
                map,
                &cull,
                chunk,
            )
        })
        .reduce(SetupStats::default, |a, b| a + b)
}

fn setup_chunk(
    triangles: &[[u32; 3]],
    first: u32,
    clip: &[Vec4],
    map: &WindowMap,
    cull_of: &impl Fn(usize) -> Option<CullMode>,
    chunk: &mut Chunk,
) -> SetupStats {
    chunk.triangles.clear();
    chunk.clipped_bary.clear();
    chunk.bins.resize_with(map.tiles, Vec::new);
    for b in &mut chunk.bins {
        b.clear();
    }
    let mut stats = SetupStats {
        triangles: triangles.len() as u64,
        ..SetupStats::default()
    };
    for (k, tri) in triangles.iter().enumerate() {
        let source = first + k as u32;
        let Some(cull) = cull_of(source as usize) else {
            stats.culled += 1;
            continue;
        };
        let c = tri.map(|i| clip[i as usize]);
        let codes = [outcode(c[0]), outcode(c[1]), outcode(c[2])];
        if codes[0] & codes[1] & codes[2] != 0 {
            // Trivial reject: all three outside the same plane.
            stats.outside += 1;
            continue;
        }
        if codes[0] | codes[1] | codes[2] == 0 {
            // Trivial accept: the common case, no clipping.
            let v = c.map(|p| map.window(p));
            match emit(chunk, map, cull, source, v, None) {
                Emit::Culled => stats.culled += 1,
                Emit::Empty => stats.empty += 1,
                Emit::Binned => stats.binned += 1,
            }
            continue;
        }
        stats.clipped += 1;
        let poly = clip_triangle(c, codes[0] | codes[1] | codes[2]);
        let verts = poly.as_slice();
        if verts.len() < 3 {
            stats.outside += 1;
            continue;
        }
        // The polygon keeps the triangle's winding, so its facing is decided
        // once, from its signed area, and each fan piece follows it.
        let w: Vec<(f32, f32, f32, f32)> = verts.iter().map(|v| map.window(v.position)).collect();
        let facing = polygon_area(&w);
        if facing == 0.0 {
            stats.empty += 1;
            continue;
        }
        let back = facing > 0.0; // y down: counter-clockwise in NDC is negative here
        if culls(cull, back) {
            stats.culled += 1;
            continue;
        }
        let mut any = false;
        for i in 1..verts.len() - 1 {
            let idx = [0, i, i + 1];
            let pv = idx.map(|j| w[j]);
            let bary = idx.map(|j: usize| verts[j].bary);
            if let Emit::Binned = emit(chunk, map, cull, source, pv, Some((bary, back))) {
                any = true;
            }
        }
        if any {
            stats.binned += 1;
        } else {
            stats.empty += 1;
        }
    }
    stats
}

fn polygon_area(w: &[(f32, f32, f32, f32)]) -> f32 {
    let mut a = 0.0;
    for i in 0..w.len() {
        let (p, q) = (w[i], w[(i + 1) % w.len()]);
        a += p.0 * q.1 - q.0 * p.1;
    }
    a
}

#[inline]
fn culls(cull: CullMode, back: bool) -> bool {
    match cull {
        CullMode::Back => back,
        CullMode::Front => !back,
        CullMode::None => false,
    }
}

enum Emit {
    Culled,
    Empty,
    Binned,
}

/// Snaps, orients, culls and bins one triangle. `clipped` carries the corner
/// weights and the facing of a clipped piece (decided for the whole polygon).
#[inline]
fn emit(
    chunk: &mut Chunk,
    map: &WindowMap,
    cull: CullMode,
    source: u32,
    v: [(f32, f32, f32, f32); 3],
    clipped: Option<([Vec3; 3], bool)>,
) -> Emit {
    let mut fixed = FixedTriangle {
        x: v.map(|p| snap(p.0)),
        y: v.map(|p| snap(p.1)),
        z: v.map(|p| p.2),
    };
    let mut inv_w = v.map(|p| p.3);
    let area = doubled_area(&fixed);
    if area == 0 {
        return Emit::Empty;
    }
    // In window space y points down, so a triangle counter-clockwise in
    // NDC (front-facing) has negative area here.
    let back = match clipped {
        Some((_, back)) => back,
        None => area > 0,
    };
    if clipped.is_none() && culls(cull, back) {
        return Emit::Culled;
    }
    let swap = area < 0;
    if swap {
        fixed.x.swap(1, 2);
        fixed.y.swap(1, 2);
        fixed.z.swap(1, 2);
        inv_w.swap(1, 2);
    }
    let Some(r) = sample_bounds(&fixed, map.clip, map.reach) else {
        return Emit::Empty;
    };
    let corners = match clipped {
        None if swap => Corners::Swapped,
        None => Corners::Identity,
        Some((mut bary, _)) => {
            if swap {
                bary.swap(1, 2);
            }
            chunk.clipped_bary.push(bary);
            Corners::Clipped(chunk.clipped_bary.len() as u32 - 1)
        }
    };
    let index = chunk.triangles.len() as u16;
    chunk.triangles.push(SetupTriangle {
        fixed,
        inv_w,
        source,
        corners,
        back_facing: back,
    });
    let first = (r.y0 / TILE_ROWS) as usize;
    let last = ((r.y1 - 1) / TILE_ROWS) as usize;
    for bin in &mut chunk.bins[first..=last] {
        bin.push(index);
    }
    Emit::Binned
}
