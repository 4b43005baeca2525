//! The transparent pass (notes: "Interpolated Transparency"): after the
//! opaque surfaces are drawn and shaded, the transparent ones are scan
//! converted back to front, depth-tested against the opaque depth (and not
//! writing it), and each fragment is composited over the colour so far:
//!
//! `I = (1 − k_t) · I_near + k_t · I_far`, with `1 − k_t` the fragment's
//! alpha (`visibility::fragment_alpha`: the material's opacity).
//!
//! Consumes the transparent pieces' bins (setup of a `DrawOrder`, sorted
//! per triangle or by the BSP tree) and the tile's opaque depth; produces
//! the tile's final colour. Each fragment is shaded by the caller's shading
//! (the same illumination module as the opaque pass).

use glam::Vec3;

use super::rasterize::FragmentId;
use super::setup::{tile_rect, Chunk, TILE_ROWS};
use super::triangle::{halfspace, scanline, PixelRect, TriangleAlgorithm};
use super::visibility::PieceFilter;

/// `I = alpha · I_near + (1 − alpha) · I_far`: the notes' interpolated
/// transparency with `alpha = 1 − k_t`.
#[inline]
pub fn composite(near: Vec3, alpha: f32, far: Vec3) -> Vec3 {
    near * alpha + far * (1.0 - alpha)
}

/// Composites tile `tile`'s transparent fragments over `color` (the
/// tile's rows of the image) in bin order, keeping those nearer than the
/// opaque window depth `depth`. `shade(id, x, y)` gives a fragment's colour
/// and alpha. Returns the fragments composited.
#[allow(clippy::too_many_arguments)]
pub fn composite_tile(
    chunks: &[Chunk],
    pieces: &PieceFilter,
    tile: usize,
    width: usize,
    clip: PixelRect,
    algorithm: TriangleAlgorithm,
    depth: &[f32],
    color: &mut [Vec3],
    mut shade: impl FnMut(FragmentId, usize, usize) -> (Vec3, f32),
) -> u64 {
    let y0 = tile as i32 * TILE_ROWS;
    let rect = tile_rect(clip, tile);
    if rect.y0 >= rect.y1 {
        return 0;
    }
    let mut count = 0;
    for (ci, chunk) in chunks.iter().enumerate() {
        let Some(bin) = chunk.bins.get(tile) else {
            continue;
        };
        for &k in bin {
            let setup = &chunk.triangles[k as usize];
            let id = ((ci as u32) << 16) | k as u32;
            let cuts = pieces.of(setup.source);
            let mut frag = |x: i32, y: i32, z: f32| {
                let i = (y - y0) as usize * width + x as usize;
                if z >= depth[i] || !cuts.iter().all(|c| c.keeps(x, y, z)) {
                    return;
                }
                let (c, alpha) = shade(id, x as usize, y as usize);
                color[i] = composite(c, alpha, color[i]);
                count += 1;
            };
            match algorithm {
                TriangleAlgorithm::Halfspace => halfspace(&setup.fixed, rect, &mut frag),
                TriangleAlgorithm::Scanline => scanline(&setup.fixed, rect, &mut frag),
            }
        }
    }
    count
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn composite_is_the_notes_formula() {
        let (near, far) = (Vec3::new(1.0, 0.5, 0.0), Vec3::new(0.0, 0.5, 1.0));
        // k_t = 0.25: a quarter of the far colour shows through.
        let c = composite(near, 0.75, far);
        assert!((c - Vec3::new(0.75, 0.5, 0.25)).length() < 1e-6);
        assert_eq!(composite(near, 1.0, far), near);
        assert_eq!(composite(near, 0.0, far), far);
    }
}
