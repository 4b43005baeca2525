//! Multisample anti-aliasing (`--msaa 2|4|8`): coverage and depth per
//! sample, shading once per pixel per triangle, a box resolve in linear
//! colour.
//!
//! The back end ([`rasterize_tile_msaa`]) keeps a visibility buffer per
//! sample: the edge functions are evaluated at each sample point of the
//! standard D3D/Vulkan pattern ([`pattern`]), and each sample has its own
//! depth from the triangle's depth plane and its own z-buffer test. The
//! shading pass (`raster::pipeline`'s `shade_tile_msaa`) then shades, per
//! pixel, each distinct triangle of its samples once, at the pixel centre,
//! and adds it with the weight `covered samples / samples` (the box filter;
//! the background the same for its uncovered samples). A pixel whose
//! samples all show one triangle is shaded exactly as without MSAA.
//!
//! Outputs beside the colour: the depth output is the view depth, at the
//! pixel centre, of the triangle of the nearest sample (smallest window
//! depth; the first sample on ties); the id outputs (and the transparent
//! pass's depth test) use sample 0, a sample nearest the centre in every
//! standard pattern. One sample (`msaa = 1`) is today's pipeline, bit for
//! bit: this module is not used.

use super::rasterize::{RasterStats, TileBuffer, NO_FRAGMENT};
use super::setup::{tile_rect, Chunk, TILE_ROWS};
use super::triangle::{halfspace_samples, PixelRect, MAX_SAMPLES};
use crate::error::{Error, Result};

/// The standard sample positions (D3D11 / Vulkan standard sample
/// locations) of `samples` = 1, 2, 4 or 8 samples, in 1/16 pixel from the
/// pixel centre, x right and y down.
pub fn pattern(samples: u32) -> &'static [(i32, i32)] {
    match samples {
        2 => &[(4, 4), (-4, -4)],
        4 => &[(-2, -6), (6, -2), (-6, 2), (2, 6)],
        8 => &[
            (1, -3),
            (-1, 3),
            (5, 1),
            (-3, -5),
            (-5, 5),
            (-7, -1),
            (3, 7),
            (7, -7),
        ],
        _ => &[(0, 0)],
    }
}

/// The sample count of the setting `msaa` (0 and 1: one sample); an error
/// for any other count than 1, 2, 4 or 8.
pub fn samples(msaa: u32) -> Result<u32> {
    match msaa {
        0 | 1 => Ok(1),
        2 | 4 | 8 => Ok(msaa),
        n => Err(Error::Setting {
            name: "msaa",
            message: format!("must be 1, 2, 4 or 8 samples, got {n}"),
        }),
    }
}

/// How far `samples`' sample points reach from the pixel centre along x
/// or y, in 1/256 pixel (0 for one sample).
pub fn reach(samples: u32) -> i32 {
    let (p, n) = fixed_pattern(samples);
    p[..n]
        .iter()
        .map(|&(x, y)| x.abs().max(y.abs()))
        .max()
        .unwrap_or(0)
}

/// The pattern of [`pattern`] in the rasterizer's fixed point (1/256
/// pixel; every position is exact).
fn fixed_pattern(samples: u32) -> ([(i32, i32); MAX_SAMPLES], usize) {
    let p = pattern(samples);
    let mut out = [(0, 0); MAX_SAMPLES];
    let scale = (super::triangle::SUBPIXEL_ONE / 16) as i32;
    for (o, &(x, y)) in out.iter_mut().zip(p) {
        *o = (x * scale, y * scale);
    }
    (out, p.len())
}

/// A tile's visibility buffer per sample, and its sample-0 view per pixel.
#[derive(Clone, Debug, Default)]
pub struct MsaaBuffer {
    /// Samples per pixel.
    pub samples: usize,
    /// Window depth per sample (`[pixel][sample]`), +inf where none.
    pub depth: Vec<f32>,
    /// The nearest fragment's packed setup triangle per sample (read with
    /// `rasterize::fragment`).
    pub id: Vec<u32>,
    /// Sample 0 of each pixel: what the id outputs and the transparent pass
    /// read.
    pub pixel: TileBuffer,
}

/// Rasterizes tile `tile` of a `width`-wide image clipped to `clip` with
/// `samples` samples per pixel and the z-buffer test ("less", the first of
/// equal depths wins) per sample, drawing every chunk's bin in order.
/// `fragments` counts covered samples.
pub fn rasterize_tile_msaa(
    chunks: &[Chunk],
    tile: usize,
    width: usize,
    clip: PixelRect,
    samples: u32,
    buf: &mut MsaaBuffer,
) -> RasterStats {
    let (offsets, s) = fixed_pattern(samples);
    let offsets = &offsets[..s];
    let y0 = tile as i32 * TILE_ROWS;
    let rect = tile_rect(clip, tile);
    let n = width * TILE_ROWS as usize;
    buf.samples = s;
    buf.depth.clear();
    buf.depth.resize(n * s, f32::INFINITY);
    buf.id.clear();
    buf.id.resize(n * s, NO_FRAGMENT);
    let mut stats = RasterStats::default();
    if rect.y0 < rect.y1 {
        let (depth, ids) = (&mut buf.depth, &mut buf.id);
        for (ci, chunk) in chunks.iter().enumerate() {
            let Some(bin) = chunk.bins.get(tile) else {
                continue;
            };
            for &k in bin {
                let t = &chunk.triangles[k as usize].fixed;
                let id = ((ci as u32) << 16) | k as u32;
                halfspace_samples(t, rect, offsets, |x, y, mask, z| {
                    let base = ((y - y0) as usize * width + x as usize) * s;
                    for (j, &zj) in z[..s].iter().enumerate() {
                        if mask & (1 << j) == 0 {
                            continue;
                        }
                        stats.fragments += 1;
                        let i = base + j;
                        if zj < depth[i] {
                            depth[i] = zj;
                            ids[i] = id;
                            stats.depth_passed += 1;
                        }
                    }
                });
            }
        }
    }
    buf.pixel.depth.clear();
    buf.pixel.depth.extend(buf.depth.iter().step_by(s));
    buf.pixel.id.clear();
    buf.pixel.id.extend(buf.id.iter().step_by(s));
    stats
}

/// How the samples of one pixel split between triangles: up to
/// [`MAX_SAMPLES`] distinct packed ids (the background's included) in the
/// order of their first sample, with their sample counts, and which of
/// them holds the nearest sample.
#[derive(Clone, Copy, Debug)]
pub struct PixelSplit {
    /// Distinct packed ids.
    pub ids: [u32; MAX_SAMPLES],
    /// Samples of each.
    pub counts: [u32; MAX_SAMPLES],
    /// How many distinct ids.
    pub len: usize,
    /// The index (into `ids`) of the nearest sample's id.
    pub nearest: usize,
    /// Per id, the sum of its samples' offsets (1/16 pixel).
    sums: [(i32, i32); MAX_SAMPLES],
}

impl PixelSplit {
    /// The split of one pixel's samples `ids` with depths `depth`, at the
    /// positions of `samples`' [`pattern`].
    #[inline]
    pub fn of(ids: &[u32], depth: &[f32], samples: u32) -> PixelSplit {
        let mut split = PixelSplit {
            ids: [NO_FRAGMENT; MAX_SAMPLES],
            counts: [0; MAX_SAMPLES],
            len: 0,
            nearest: 0,
            sums: [(0, 0); MAX_SAMPLES],
        };
        let offsets = pattern(samples);
        let mut near = 0;
        for (k, &d) in depth.iter().enumerate() {
            if d < depth[near] {
                near = k;
            }
        }
        for (k, &id) in ids.iter().enumerate() {
            let at = match split.ids[..split.len].iter().position(|&v| v == id) {
                Some(at) => at,
                None => {
                    split.ids[split.len] = id;
                    split.len += 1;
                    split.len - 1
                }
            };
            split.counts[at] += 1;
            split.sums[at].0 += offsets[k].0;
            split.sums[at].1 += offsets[k].1;
            if k == near {
                split.nearest = at;
            }
        }
        split
    }

    /// The centroid of id `k`'s samples, in pixels from the centre: a
    /// point inside the triangle (its samples' hull is), where it is
    /// shaded.
    #[inline]
    pub fn centroid(&self, k: usize) -> (f32, f32) {
        let n = (16 * self.counts[k]) as f32;
        (self.sums[k].0 as f32 / n, self.sums[k].1 as f32 / n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patterns_are_centred_and_inside_the_pixel() {
        for s in [1, 2, 4, 8] {
            let p = pattern(s);
            assert_eq!(p.len(), s as usize);
            // The standard patterns are centred: the mean is the centre.
            let (sx, sy) = p.iter().fold((0, 0), |a, &(x, y)| (a.0 + x, a.1 + y));
            assert_eq!((sx, sy), (0, 0));
            assert!(p
                .iter()
                .all(|&(x, y)| (-8..8).contains(&x) && (-8..8).contains(&y)));
            // Sample 0 is a sample nearest the centre.
            let d = |&(x, y): &(i32, i32)| x * x + y * y;
            assert_eq!(p.iter().map(d).min(), Some(d(&p[0])));
        }
        assert!(samples(3).is_err() && samples(16).is_err());
        assert_eq!(samples(0).unwrap(), 1);
    }

    #[test]
    fn a_split_counts_and_finds_the_nearest() {
        let s = PixelSplit::of(&[7, 3, 7, NO_FRAGMENT], &[0.5, 0.25, 0.5, f32::INFINITY], 4);
        assert_eq!(s.len, 3);
        assert_eq!(&s.ids[..3], &[7, 3, NO_FRAGMENT]);
        assert_eq!(&s.counts[..3], &[2, 1, 1]);
        assert_eq!(s.nearest, 1);
        // Ties go to the first sample.
        let t = PixelSplit::of(&[1, 2], &[0.5, 0.5], 2);
        assert_eq!(t.nearest, 0);
        // Id 7 holds samples 0 and 2 of the 4× pattern.
        assert_eq!(s.centroid(0), (-8.0 / 32.0, -4.0 / 32.0));
    }
}
