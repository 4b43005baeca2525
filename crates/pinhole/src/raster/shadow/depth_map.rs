//! Depth-map storage and lookup: one rendered map ([`DepthMap`]: its
//! projection, texel size and window depths), the shadow test with its
//! bias, nearest-texel and PCF filtering (scalar and eight lanes), and the
//! per-block depth ranges that let a PCF lookup skip its texels.
//!
//! Filled by the depth pass (`pass`); read by [`super::ShadowMaps`]'
//! `visibility` and `visibility8`.

use glam::{Mat4, Vec4};
use rayon::prelude::*;
use wide::{f32x4, f32x8, i32x8};

use super::settings::ShadowFilter;
use crate::raster::setup::TILE_ROWS;
use crate::shade::lanes::V3x8;

/// Normal offset of the lookup point, in texels at the point.
pub(super) const NORMAL_OFFSET: f32 = 1.0;
/// Constant depth bias, in texels at the point.
pub(super) const CONSTANT_BIAS: f32 = 1.0;
/// Slope-scaled depth bias: texels per unit of `tan θ` (θ between the
/// normal and the light), `tan θ` clamped to [`MAX_SLOPE`].
pub(super) const SLOPE_BIAS: f32 = 1.0;
/// The largest `tan θ` the slope bias follows (θ ≈ 76°).
pub(super) const MAX_SLOPE: f32 = 4.0;

/// One depth map: a light's projection and the window depth of the
/// nearest surface at each texel.
#[derive(Clone, Debug)]
pub(super) struct DepthMap {
    pub(super) clip_from_world: Mat4,
    /// How clip z and w change per unit of movement towards the light
    /// along its view axis: `clip_from_world · (−forward, 0)`'s z and w.
    pub(super) toward: (f32, f32),
    pub(super) perspective: bool,
    /// Texels per row and rows: the window of the light's full square
    /// grid that the receivers need ([`fit_window`](super::fit::fit_window)).
    pub(super) width: u32,
    pub(super) height: u32,
    /// World size of one texel: at view depth 1 for a perspective map, and
    /// everywhere for an orthographic one.
    pub(super) texel: f32,
    /// Window depth in [0, 1], row 0 at the top; +inf where no surface is
    /// seen.
    pub(super) depth: Vec<f32>,
    /// The depth range of each 8×8-texel window at a multiple of 4 texels
    /// (see [`block_ranges`]), for PCF lookups that need not read
    /// their texels; empty with the nearest-texel filter.
    pub(super) ranges: Vec<[f32; 2]>,
}

/// The side of the blocks whose depth ranges [`block_ranges`]
/// keeps, texels: a PCF footprint of four texels starting at `x` lies in
/// the two blocks from `x / BLOCK`.
pub(super) const BLOCK: usize = 4;
// A tile's rows hold whole blocks (`depth_pass_ranged` takes each tile's
// ranges from its own rows).
const _: () = assert!((TILE_ROWS as usize).is_multiple_of(BLOCK));

impl DepthMap {
    /// The fraction of light reaching the point whose clip coordinates in
    /// the map are `c`, with its depth moved `bias` towards the light.
    /// Points outside the map's frustum are lit: no surface the map saw
    /// can shadow them.
    #[inline]
    pub(super) fn lookup(&self, c: Vec4, bias: f32, filter: ShadowFilter) -> f32 {
        let w = c.w + bias * self.toward.1;
        if c.w <= 0.0 || w <= 0.0 {
            return 1.0;
        }
        let z = ((c.z + bias * self.toward.0) / w + 1.0) * 0.5;
        let inv_w = 1.0 / c.w;
        let (nx, ny) = (self.width as f32, self.height as f32);
        // Window coordinates as the depth pass's viewport map: y down.
        let fx = (c.x * inv_w + 1.0) * 0.5 * nx;
        let fy = (1.0 - c.y * inv_w) * 0.5 * ny;
        if !(fx >= 0.0 && fx < nx && fy >= 0.0 && fy < ny) {
            return 1.0;
        }
        let size = self.width as usize;
        // The notes' test: shadowed when the point is farther from the
        // light than the surface the light sees there.
        let dark = |d: f32| if d < z { 1.0 } else { 0.0 };
        match filter {
            ShadowFilter::None => 1.0 - dark(self.depth[fy as usize * size + fx as usize]),
            ShadowFilter::Pcf => {
                // Three taps per axis one texel apart, each bilinear: the
                // texel weights along an axis are (1 − a, 1, 1, a) / 3.
                // The shadowed weight is summed, so that a footprint with
                // no shadowed texel gives exactly 1 (as shadows off).
                let (ux, uy) = (fx - 0.5, fy - 0.5);
                let (x0, y0) = (ux.floor(), uy.floor());
                let (ax, ay) = (ux - x0, uy - y0);
                let (x0, y0) = (x0 as isize - 1, y0 as isize - 1);
                let wx = [1.0 - ax, 1.0, 1.0, ax];
                let wy = [1.0 - ay, 1.0, 1.0, ay];
                let (last, last_y) = (size as isize - 1, self.height as isize - 1);
                let inside = x0 >= 0 && y0 >= 0 && x0 + 3 <= last && y0 + 3 <= last_y;
                let mut s = 0.0;
                for (j, wyj) in wy.iter().enumerate() {
                    let y = (y0 + j as isize).clamp(0, last_y) as usize;
                    let row = if inside {
                        // The common case: four neighbours in one row slice.
                        let r = &self.depth[y * size + x0 as usize..][..4];
                        wx[0] * dark(r[0])
                            + wx[1] * dark(r[1])
                            + wx[2] * dark(r[2])
                            + wx[3] * dark(r[3])
                    } else {
                        (0..4)
                            .map(|i| {
                                let x = (x0 + i as isize).clamp(0, last) as usize;
                                wx[i] * dark(self.depth[y * size + x])
                            })
                            .sum()
                    };
                    s += wyj * row;
                }
                1.0 - s / 9.0
            }
        }
    }
}

/// `m · (v, w)` in eight lanes, with the same operations in the same order
/// as glam's `Mat4 * Vec4` (`((c0·x + c1·y) + c2·z) + c3·w`), so each lane
/// is bit-identical to the scalar product.
#[inline]
fn transform8(m: &Mat4, v: V3x8, w: f32) -> [f32x8; 4] {
    let c = m.to_cols_array_2d();
    std::array::from_fn(|r| {
        f32x8::splat(c[0][r]) * v.x
            + f32x8::splat(c[1][r]) * v.y
            + f32x8::splat(c[2][r]) * v.z
            + f32x8::splat(c[3][r] * w)
    })
}

/// `floor` lane by lane, exact for |x| < 2²³ (the PCF coordinates, which
/// lie inside the map): truncation, one less where that rounded up.
#[inline]
fn floor8(x: f32x8) -> f32x8 {
    let t = x.trunc_int().round_float();
    t - (t.simd_gt(x) & f32x8::ONE)
}

impl DepthMap {
    /// [`ShadowMaps::visibility`](super::ShadowMaps::visibility) for one map in eight lanes: the lanes of
    /// bitmask `active` get the scalar path's answer bit for bit, the
    /// others 1. The transform, bias, projection and filter weights are
    /// SIMD; only the texel fetches go lane by lane.
    #[inline]
    pub(super) fn visibility8(
        &self,
        filter: ShadowFilter,
        p: V3x8,
        n: V3x8,
        l: V3x8,
        active: u32,
    ) -> f32x8 {
        let (zero, one) = (f32x8::ZERO, f32x8::ONE);
        let [cx, cy, cz, cw] = transform8(&self.clip_from_world, p, 1.0);
        let reach = match filter {
            ShadowFilter::None => 1.0,
            ShadowFilter::Pcf => 2.0,
        };
        // As the scalar: t = texel · (w or 1) · reach.
        let t = if self.perspective {
            f32x8::splat(self.texel) * cw * f32x8::splat(reach)
        } else {
            f32x8::splat(self.texel * 1.0 * reach)
        };
        let cos = n.dot(l).max(f32x8::splat(1e-4)).min(one);
        let tan = ((one - cos * cos).max(zero).sqrt() / cos).min(f32x8::splat(MAX_SLOPE));
        let [ox, oy, oz, ow] = transform8(
            &self.clip_from_world,
            n.scale(f32x8::splat(NORMAL_OFFSET) * t),
            0.0,
        );
        let (qx, qy, qz, qw) = (cx + ox, cy + oy, cz + oz, cw + ow);
        let bias = t * (f32x8::splat(CONSTANT_BIAS) + f32x8::splat(SLOPE_BIAS) * tan);
        // DepthMap::lookup, lane-wise.
        let w = qw + bias * f32x8::splat(self.toward.1);
        let z = ((qz + bias * f32x8::splat(self.toward.0)) / w + one) * f32x8::splat(0.5);
        let inv_w = one / qw;
        let (nx, ny) = (
            f32x8::splat(self.width as f32),
            f32x8::splat(self.height as f32),
        );
        let half = f32x8::splat(0.5);
        let fx = (qx * inv_w + one) * half * nx;
        let fy = (one - qy * inv_w) * half * ny;
        let mut ok = qw.simd_gt(zero)
            & w.simd_gt(zero)
            & fx.simd_ge(zero)
            & fx.simd_lt(nx)
            & fy.simd_ge(zero)
            & fy.simd_lt(ny);
        if self.perspective {
            ok &= cw.simd_gt(zero);
        }
        let lanes = ok.to_bitmask() & active;
        if lanes == 0 {
            return one;
        }
        let size = self.width as usize;
        let depth = &self.depth[..];
        let lit = match filter {
            ShadowFilter::None => {
                let (fx, fy) = (fx.to_array(), fy.to_array());
                let d: [f32; 8] = std::array::from_fn(|k| {
                    if lanes & (1 << k) != 0 {
                        depth[fy[k] as usize * size + fx[k] as usize]
                    } else {
                        f32::INFINITY
                    }
                });
                f32x8::new(d).simd_lt(z).select(zero, one)
            }
            ShadowFilter::Pcf => {
                // Three taps per axis one texel apart, each bilinear: a
                // 4×4-texel tent with separable weights (1 − a, 1, 1, a),
                // one comparison per texel.
                let (ux, uy) = (fx - half, fy - half);
                let (x0, y0) = (floor8(ux), floor8(uy));
                let (ax, ay) = (ux - x0, uy - y0);
                let (x0, y0, zs) = (x0.to_array(), y0.to_array(), z.to_array());
                let (last, last_y) = (size as isize - 1, self.height as isize - 1);
                // One comparison per texel of each lane's 4×4 footprint:
                // bit 4·row + column set where the texel is nearer the
                // light than the point (shadowed). Idle lanes stay lit.
                let mut shadowed = [0i32; 8];
                let mut bits = lanes;
                while bits != 0 {
                    let k = bits.trailing_zeros() as usize;
                    bits &= bits - 1;
                    let (bx, by) = (x0[k] as isize - 1, y0[k] as isize - 1);
                    let zk = zs[k];
                    let mut m = 0i32;
                    if bx >= 0 && by >= 0 && bx + 3 <= last && by + 3 <= last_y {
                        // Inside the map: the window's depth range may
                        // settle all sixteen comparisons at once.
                        let blocks = size.div_ceil(BLOCK);
                        let [lo, hi] =
                            self.ranges[by as usize / BLOCK * blocks + bx as usize / BLOCK];
                        if lo >= zk {
                            continue;
                        }
                        if hi < zk {
                            shadowed[k] = 0xffff;
                            continue;
                        }
                    }
                    if bx >= 0 && bx + 3 <= last {
                        // Four texels of a row in one compare.
                        let zk4 = f32x4::splat(zk);
                        for j in 0..4 {
                            let y = (by + j as isize).clamp(0, last_y) as usize;
                            let r: [f32; 4] = depth[y * size + bx as usize..][..4]
                                .try_into()
                                .expect("four texels");
                            m |= (f32x4::new(r).simd_lt(zk4).to_bitmask() as i32) << (j * 4);
                        }
                    } else {
                        for j in 0..4 {
                            let y = (by + j as isize).clamp(0, last_y) as usize;
                            for i in 0..4 {
                                let x = (bx + i as isize).clamp(0, last) as usize;
                                m |= ((depth[y * size + x] < zk) as i32) << (j * 4 + i);
                            }
                        }
                    }
                    shadowed[k] = m;
                }
                if shadowed == [0; 8] {
                    // No lane sees a shadowed texel: 1 − 0/9 in every lane.
                    return one;
                }
                let shadowed = i32x8::new(shadowed);
                // 1 where the texel's bit is set, else 0 (exactly).
                let dark = |bit: usize| ((shadowed >> bit as i32) & i32x8::ONE).round_float();
                let wx = [one - ax, one, one, ax];
                let wy = [one - ay, one, one, ay];
                let mut s = zero;
                for (j, wyj) in wy.iter().enumerate() {
                    let row = wx[0] * dark(j * 4)
                        + wx[1] * dark(j * 4 + 1)
                        + wx[2] * dark(j * 4 + 2)
                        + wx[3] * dark(j * 4 + 3);
                    s += *wyj * row;
                }
                one - s / f32x8::splat(9.0)
            }
        };
        let mask = f32x8::new(std::array::from_fn(|k| {
            if lanes & (1 << k) != 0 {
                f32::from_bits(u32::MAX)
            } else {
                0.0
            }
        }));
        mask.select(lit, one)
    }
}

/// The depth range of each `BLOCK`-square block of `band` (whole rows of
/// a map `n` texels wide, starting at a multiple of `BLOCK` rows) and of
/// its right-hand neighbour (none past the map's edge) into `out`, one
/// entry per block, row of blocks by row of blocks; [`widen_down`] then
/// joins each with the entry below, so that block `(i, j)`'s entry is the
/// range of the 2×2 blocks from it, the `2·BLOCK`-square window that holds
/// any 4×4 PCF footprint starting in block `(i, j)`. Whole
/// blocks go four lanes at a time (the depths hold no NaN: window depths
/// and +inf), a ragged last column texel by texel.
pub(super) fn block_ranges(band: &[f32], n: usize, out: &mut [[f32; 2]]) {
    let blocks = n.div_ceil(BLOCK);
    let rows = band.len() / n;
    let whole = n / BLOCK;
    for (j, row) in out.chunks_mut(blocks).enumerate() {
        let ys = j * BLOCK..((j + 1) * BLOCK).min(rows);
        for (i, r) in row[..whole].iter_mut().enumerate() {
            let (mut lo, mut hi) = (f32x4::splat(f32::INFINITY), f32x4::splat(f32::NEG_INFINITY));
            for y in ys.clone() {
                let t: [f32; 4] = band[y * n + i * BLOCK..][..4]
                    .try_into()
                    .expect("four texels");
                let t = f32x4::new(t);
                lo = lo.fast_min(t);
                hi = hi.fast_max(t);
            }
            let (lo, hi) = (lo.to_array(), hi.to_array());
            *r = [
                lo[0].min(lo[1]).min(lo[2].min(lo[3])),
                hi[0].max(hi[1]).max(hi[2].max(hi[3])),
            ];
        }
        for r in row.iter_mut().skip(whole) {
            *r = [f32::INFINITY, f32::NEG_INFINITY];
            for y in ys.clone() {
                for &d in &band[y * n + whole * BLOCK..(y + 1) * n] {
                    r[0] = r[0].min(d);
                    r[1] = r[1].max(d);
                }
            }
        }
        // Each entry takes in its right neighbour (in ascending order, so
        // the neighbour is still its own block's).
        for i in 0..blocks {
            let k = (i + 1).min(blocks - 1);
            row[i] = [row[i][0].min(row[k][0]), row[i][1].max(row[k][1])];
        }
    }
}

/// Joins each entry of `ranges` (rows of `blocks` entries, as
/// [`block_ranges`] leaves them) with the one below it (none below the
/// last row), in parallel over runs of `run` entries (whole rows): each
/// run's first row below it is copied first, and inside a run the rows go
/// in ascending order, so every row is joined with one not yet joined.
pub(super) fn widen_down(ranges: &mut [[f32; 2]], blocks: usize, run: usize) {
    let below: Vec<Vec<[f32; 2]>> = (run..ranges.len())
        .step_by(run)
        .map(|k| ranges[k..k + blocks].to_vec())
        .collect();
    ranges
        .par_chunks_mut(run)
        .enumerate()
        .for_each(|(c, chunk)| {
            let rows = chunk.len() / blocks;
            for j in 0..rows {
                for i in 0..blocks {
                    let b = if j + 1 < rows {
                        chunk[(j + 1) * blocks + i]
                    } else if let Some(next) = below.get(c) {
                        next[i]
                    } else {
                        continue;
                    };
                    let a = &mut chunk[j * blocks + i];
                    *a = [a[0].min(b[0]), a[1].max(b[1])];
                }
            }
        });
}
