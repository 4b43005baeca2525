//! The back end: scan conversion of each tile's bin with the z-buffer test,
//! into a tile-local visibility buffer (depth and setup-triangle id).
//!
//! Consumes the bins of `raster::setup`; produces, per tile, which setup
//! triangle is nearest at every pixel. `raster::pipeline` then shades each
//! visible pixel once (deferred shading: the result equals shading every
//! fragment that passes the depth test, since only the last one survives).

use super::setup::{tile_rect, Chunk, TILE_ROWS};
use super::triangle::{halfspace, scanline, PixelRect, TriangleAlgorithm};
use super::visibility::PieceFilter;

/// The id of a setup triangle: chunk index in the high 16 bits, index in
/// the chunk in the low 16.
pub type FragmentId = u32;

/// The packed id of "no fragment" in a [`TileBuffer`]; chunk 0xffff never
/// exists (the chunk count is limited far below it by `MAX_TRIANGLES`).
pub(crate) const NO_FRAGMENT: u32 = u32::MAX;

/// Unpacks a visibility-buffer entry.
#[inline]
pub fn fragment(packed: u32) -> Option<FragmentId> {
    (packed != NO_FRAGMENT).then_some(packed)
}

/// A tile's visibility buffer.
#[derive(Clone, Debug, Default)]
pub struct TileBuffer {
    /// Window depth of the nearest fragment, +inf where none.
    pub depth: Vec<f32>,
    /// The nearest fragment's setup triangle, packed: read it with
    /// [`fragment`] (4 bytes a pixel instead of an `Option`'s 8).
    pub id: Vec<u32>,
}

/// Counters of the back end.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RasterStats {
    /// Fragments generated (covered pixel centres).
    pub fragments: u64,
    /// Fragments that passed the depth test when drawn.
    pub depth_passed: u64,
}

impl std::ops::Add for RasterStats {
    type Output = RasterStats;
    fn add(self, o: RasterStats) -> RasterStats {
        RasterStats {
            fragments: self.fragments + o.fragments,
            depth_passed: self.depth_passed + o.depth_passed,
        }
    }
}

/// The depth test of the back end.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DepthTest {
    /// Keep the fragment when nearer than the stored one (the z-buffer).
    #[default]
    Less,
    /// Always overwrite: the list-priority algorithms draw back to front.
    Always,
}

/// Rasterizes tile `tile` (rows `tile·TILE_ROWS ..`) of a `width`-wide image
/// clipped to `clip`, drawing every chunk's bin in order with the depth
/// test `test` ("less": the first of equal-depth fragments wins, as in
/// OpenGL), and for pieces of split
/// triangles a filter that keeps only the piece's fragments (the setup
/// triangle's `source` is then the piece's index in the draw order).
#[allow(clippy::too_many_arguments)]
pub fn rasterize_tile_with(
    chunks: &[Chunk],
    tile: usize,
    width: usize,
    clip: PixelRect,
    algorithm: TriangleAlgorithm,
    test: DepthTest,
    pieces: Option<&PieceFilter>,
    buf: &mut TileBuffer,
) -> RasterStats {
    let y0 = tile as i32 * TILE_ROWS;
    let rect = tile_rect(clip, tile);
    let n = width * TILE_ROWS as usize;
    buf.depth.clear();
    buf.depth.resize(n, f32::INFINITY);
    buf.id.clear();
    buf.id.resize(n, NO_FRAGMENT);
    let mut stats = RasterStats::default();
    if rect.y0 >= rect.y1 {
        return stats;
    }
    let (depth, ids) = (&mut buf.depth, &mut buf.id);
    for (ci, chunk) in chunks.iter().enumerate() {
        let Some(bin) = chunk.bins.get(tile) else {
            continue;
        };
        for &k in bin {
            let setup = &chunk.triangles[k as usize];
            let t = &setup.fixed;
            let id = ((ci as u32) << 16) | k as u32;
            let cuts = pieces.map_or(&[][..], |p| p.of(setup.source));
            if cuts.is_empty() && test == DepthTest::Less {
                // The z-buffer: nothing else per fragment.
                scan(algorithm, t, rect, |x: i32, y: i32, z: f32| {
                    stats.fragments += 1;
                    let i = (y - y0) as usize * width + x as usize;
                    if z < depth[i] {
                        depth[i] = z;
                        ids[i] = id;
                        stats.depth_passed += 1;
                    }
                });
                continue;
            }
            scan(algorithm, t, rect, |x: i32, y: i32, z: f32| {
                if !cuts.iter().all(|c| c.keeps(x, y, z)) {
                    return; // another piece of the source triangle
                }
                stats.fragments += 1;
                let i = (y - y0) as usize * width + x as usize;
                if test == DepthTest::Always || z < depth[i] {
                    depth[i] = z;
                    ids[i] = id;
                    stats.depth_passed += 1;
                }
            });
        }
    }
    stats
}

#[inline]
fn scan(
    algorithm: TriangleAlgorithm,
    t: &super::triangle::FixedTriangle,
    rect: PixelRect,
    frag: impl FnMut(i32, i32, f32),
) {
    match algorithm {
        TriangleAlgorithm::Halfspace => halfspace(t, rect, frag),
        TriangleAlgorithm::Scanline => scanline(t, rect, frag),
    }
}
