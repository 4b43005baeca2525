//! Shadow maps (notes: "Shadows", "2-Pass Z-buffer Shadow"): the scene's
//! depth seen from each light, and the shadow term `S_i` looked up in it.
//!
//! Produced by [`ShadowMaps::build`] from the draw list, with the
//! rasterizer's own front end (`setup::setup`) and back end
//! (`rasterize::rasterize_tile`) run as a depth-only pass per map, in
//! parallel over tiles; consumed by the shading pass (`pipeline`), which
//! calls [`ShadowMaps::visibility`] for each lit pixel and light.
//!
//! - Directional lights: one orthographic map along the light, fitted to
//!   the scene's bounds.
//! - Spot lights: one perspective map along the cone's axis with the cone's
//!   angle (plus a margin); a cone wider than [`SPOT_CUBE_ANGLE`] gets a
//!   cube map instead, as a point light.
//! - Point lights: a cube map, six 90° perspective faces (a little wider,
//!   so filter taps at a face's border stay on the face); faces whose
//!   frustum misses the scene's bounds are not rendered.
//!
//! The maps store the depth pass's window depth as it is (no conversion
//! pass). The bias is reckoned in scene units: a normal offset of the
//! lookup point and a constant plus slope-scaled bias, each in units of the
//! texel's size at the point (see [`ShadowMaps::visibility`]); the biased
//! point is then projected into the map, so the comparison happens in
//! window depth, which is monotonic in distance.

use std::fmt;
use std::str::FromStr;
use std::time::{Duration, Instant};

use glam::{Mat4, Vec2, Vec3, Vec4};
use rayon::prelude::*;
use wide::{f32x4, f32x8, i32x8};

use super::interpolate::Weights;
use super::setup::{setup, setup_each, tile_rect, transform_vertices, Chunk, WindowMap, TILE_ROWS};
use super::triangle::{halfspace, halfspace_spans, PixelRect, RowDepth, SUBPIXEL_BITS};
use super::CullMode;
use crate::error::{Error, Result};
use crate::geometry::Aabb;
use crate::scene::material::fragment_alpha;
use crate::scene::{DrawList, Light, LightKind};
use crate::shade::lanes::V3x8;

/// The default shadow map size, texels per side (each cube face too).
pub const DEFAULT_MAP_SIZE: u32 = 2048;
/// The smallest accepted map size.
pub const MIN_MAP_SIZE: u32 = 16;
/// The largest accepted map size: a cube map of 4096² faces holds
/// 6 × 64 MiB of f32 depth, which is as much as is sensible to allocate
/// per light.
pub const MAX_MAP_SIZE: u32 = 4096;
/// Spot lights whose cone half-angle exceeds this (60°) get a cube map: a
/// single perspective map of a wider cone wastes most texels at its rim.
pub const SPOT_CUBE_ANGLE: f32 = std::f32::consts::FRAC_PI_3;

/// Normal offset of the lookup point, in texels at the point.
const NORMAL_OFFSET: f32 = 1.0;
/// Constant depth bias, in texels at the point.
const CONSTANT_BIAS: f32 = 1.0;
/// Slope-scaled depth bias: texels per unit of `tan θ` (θ between the
/// normal and the light), `tan θ` clamped to [`MAX_SLOPE`].
const SLOPE_BIAS: f32 = 1.0;
/// The largest `tan θ` the slope bias follows (θ ≈ 76°).
const MAX_SLOPE: f32 = 4.0;
/// A directional light seen by a perspective camera gets one cascade
/// (map) per factor of this in the receivers' depth range (farthest over
/// nearest), up to [`MAX_CASCADES`].
pub const CASCADE_RATIO: f32 = 8.0;
/// The most cascades a directional light's shadow is split into.
pub const MAX_CASCADES: usize = 4;
/// The weight of the logarithmic split against the uniform one in the
/// cascades' split depths (the "practical" scheme).
const CASCADE_LOG_WEIGHT: f32 = 0.75;

/// The [`ShadowSettings::map_size`] that means "auto": the rasterizer
/// takes [`auto_map_size`] of the frame it draws (what the command line's
/// `--shadow-map-size auto` and `pinhole::render`'s default do).
pub const AUTO_MAP_SIZE: u32 = 0;

/// The smallest map [`MapSize::Auto`] picks, whatever the frame: the bias
/// is reckoned in texels, and with coarser texels it outgrows the gaps
/// between nearby surfaces (a 256² map loses the contact shadows of
/// AlphaBlendModeTest's panels on the wall behind them; 1024² keeps them).
pub const AUTO_MIN_MAP_SIZE: u32 = 1024;

/// The map size [`MapSize::Auto`] picks for a `width`×`height` frame: the
/// frame's longer side rounded up to a multiple of 64, at least
/// [`AUTO_MIN_MAP_SIZE`] and at most [`MAX_MAP_SIZE`]. A map fitted to the
/// view then has about one texel per pixel or more (1280 for 1280×720: 1.8
/// texels per pixel overall; fewer where the view sees the ground at a
/// slant).
pub fn auto_map_size(width: u32, height: u32) -> u32 {
    width
        .max(height)
        .div_ceil(64)
        .saturating_mul(64)
        .clamp(AUTO_MIN_MAP_SIZE, MAX_MAP_SIZE)
}

/// A shadow map size as given on the command line: `auto` (from the frame
/// size, [`auto_map_size`]) or texels per side.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum MapSize {
    /// [`auto_map_size`] of the frame.
    #[default]
    Auto,
    /// This many texels per side.
    Texels(u32),
}

impl MapSize {
    /// Texels per side for a `width`×`height` frame.
    pub fn resolve(self, width: u32, height: u32) -> u32 {
        match self {
            MapSize::Auto => auto_map_size(width, height),
            MapSize::Texels(n) => n,
        }
    }
}

impl fmt::Display for MapSize {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MapSize::Auto => f.write_str("auto"),
            MapSize::Texels(n) => write!(f, "{n}"),
        }
    }
}

impl FromStr for MapSize {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        if s == "auto" {
            return Ok(MapSize::Auto);
        }
        s.parse::<u32>()
            .map(MapSize::Texels)
            .map_err(|_| format!("expected auto or a whole number of texels, got '{s}'"))
    }
}

/// How the shadow map is sampled.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ShadowFilter {
    /// One depth comparison at the nearest texel: `S_i` is 0 or 1, as the
    /// notes' bitmap.
    None,
    /// Percentage-closer filtering: a 3×3 grid of comparisons one texel
    /// apart, each bilinearly weighted (a tent over 4×4 texels), so
    /// `S_i` goes smoothly from 0 to 1 across an edge. Deterministic.
    #[default]
    Pcf,
}

impl fmt::Display for ShadowFilter {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            ShadowFilter::None => "none",
            ShadowFilter::Pcf => "pcf",
        })
    }
}

impl FromStr for ShadowFilter {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "none" => Ok(ShadowFilter::None),
            "pcf" => Ok(ShadowFilter::Pcf),
            _ => Err(format!(
                "unknown shadow filter '{s}' (expected none or pcf)"
            )),
        }
    }
}

/// Shadow settings of the rasterizer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ShadowSettings {
    /// Render shadow maps and apply `S_i`. Off by default in the library
    /// (a `Rasterizer` draws without shadows unless asked); the CLI turns
    /// it on by default for both renderers.
    pub enabled: bool,
    /// Texels per side of each map (each cube face too), or
    /// [`AUTO_MAP_SIZE`] for [`auto_map_size`] of the frame.
    pub map_size: u32,
    /// How the maps are sampled.
    pub filter: ShadowFilter,
}

impl Default for ShadowSettings {
    fn default() -> Self {
        ShadowSettings {
            enabled: false,
            map_size: DEFAULT_MAP_SIZE,
            filter: ShadowFilter::Pcf,
        }
    }
}

impl ShadowSettings {
    /// Shadows on, with the default size and filter.
    pub fn on() -> Self {
        ShadowSettings {
            enabled: true,
            ..ShadowSettings::default()
        }
    }

    /// These settings with [`AUTO_MAP_SIZE`] replaced by
    /// [`auto_map_size`] of a `width`×`height` frame.
    pub fn resolved(&self, width: u32, height: u32) -> ShadowSettings {
        ShadowSettings {
            map_size: if self.map_size == AUTO_MAP_SIZE {
                auto_map_size(width, height)
            } else {
                self.map_size
            },
            ..*self
        }
    }

    /// Rejects a map size outside [`MIN_MAP_SIZE`]..=[`MAX_MAP_SIZE`]
    /// (other than [`AUTO_MAP_SIZE`]).
    pub fn validate(&self) -> Result<()> {
        if self.map_size == AUTO_MAP_SIZE {
            return Ok(());
        }
        if self.map_size < MIN_MAP_SIZE {
            return Err(Error::invalid(format!(
                "shadow map size {} is too small: at least {MIN_MAP_SIZE}",
                self.map_size
            )));
        }
        if self.map_size > MAX_MAP_SIZE {
            return Err(Error::Limits(format!(
                "shadow map size {} is too large: at most {MAX_MAP_SIZE}",
                self.map_size
            )));
        }
        Ok(())
    }
}

/// What building the shadow maps of one frame cost.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ShadowStats {
    /// Depth-only passes rendered (one per map or cube face).
    pub passes: u32,
    /// Texels per side of each light's full grid (each cube face too);
    /// a map holds the window of it that the view's receivers need.
    pub map_size: u32,
    /// Texels in all maps together.
    pub texels: u64,
    /// Lights with a map (directional, spot) or cube map (point).
    pub lights: u32,
    /// Fragments the depth passes generated (covered texel centres, every
    /// layer).
    pub fragments: u64,
    /// Wall-clock time of building the maps.
    pub time: Duration,
}

/// One depth map: a light's projection and the window depth of the
/// nearest surface at each texel.
#[derive(Clone, Debug)]
struct DepthMap {
    clip_from_world: Mat4,
    /// How clip z and w change per unit of movement towards the light
    /// along its view axis: `clip_from_world · (−forward, 0)`'s z and w.
    toward: (f32, f32),
    perspective: bool,
    /// Texels per row and rows: the window of the light's full square
    /// grid that the receivers need ([`fit_window`]).
    width: u32,
    height: u32,
    /// World size of one texel: at view depth 1 for a perspective map, and
    /// everywhere for an orthographic one.
    texel: f32,
    /// Window depth in [0, 1], row 0 at the top; +inf where no surface is
    /// seen.
    depth: Vec<f32>,
    /// The depth range of each 8×8-texel window at a multiple of 4 texels
    /// (see [`block_ranges`]), for PCF lookups that need not read
    /// their texels; empty with the nearest-texel filter.
    ranges: Vec<[f32; 2]>,
}

/// The side of the blocks whose depth ranges [`block_ranges`]
/// keeps, texels: a PCF footprint of four texels starting at `x` lies in
/// the two blocks from `x / BLOCK`.
const BLOCK: usize = 4;
// A tile's rows hold whole blocks (`depth_pass_ranged` takes each tile's
// ranges from its own rows).
const _: () = assert!(TILE_ROWS as usize % BLOCK == 0);

impl DepthMap {
    /// The fraction of light reaching the point whose clip coordinates in
    /// the map are `c`, with its depth moved `bias` towards the light.
    /// Points outside the map's frustum are lit: no surface the map saw
    /// can shadow them.
    #[inline]
    fn lookup(&self, c: Vec4, bias: f32, filter: ShadowFilter) -> f32 {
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
    /// [`ShadowMaps::visibility`] for one map in eight lanes: the lanes of
    /// bitmask `active` get the scalar path's answer bit for bit, the
    /// others 1. The transform, bias, projection and filter weights are
    /// SIMD; only the texel fetches go lane by lane.
    #[inline]
    fn visibility8(&self, filter: ShadowFilter, p: V3x8, n: V3x8, l: V3x8, active: u32) -> f32x8 {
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

/// What one light's shadow is made of: the passes planned for it
/// ([`Plan`]) or the maps they rendered ([`LightMap`]).
#[derive(Clone, Debug)]
enum PerLight<T> {
    /// Nothing: the light casts no shadow (nothing in its view).
    Unshadowed,
    /// One (directional or narrow spot, or a distant point light's aimed
    /// map).
    Single(T),
    /// Six faces +x, −x, +y, −y, +z, −z around `position`; `None` for a
    /// face that sees no part of the scene.
    Cube {
        position: Vec3,
        faces: Box<[Option<T>; 6]>,
    },
    /// Cascades ([`cascade_slices`]): `maps[k]` for the points whose view
    /// depth `depth · (p, 1)` is at most `splits[k]` (and beyond the one
    /// before); the last for the rest. `None` for a slice with no
    /// receivers.
    Cascades {
        depth: Vec4,
        splits: Vec<f32>,
        maps: Vec<Option<T>>,
    },
}

/// A light's maps.
type LightMap = PerLight<DepthMap>;
/// The passes planned for one light.
type Plan = PerLight<PassSpec>;

impl<T> PerLight<T> {
    /// Every map (or pass) of the light.
    fn all(&self) -> Vec<&T> {
        match self {
            PerLight::Unshadowed => Vec::new(),
            PerLight::Single(m) => vec![m],
            PerLight::Cube { faces, .. } => faces.iter().flatten().collect(),
            PerLight::Cascades { maps, .. } => maps.iter().flatten().collect(),
        }
    }

    /// Takes every map (or pass) out of the light.
    fn into_all(self) -> Vec<T> {
        match self {
            PerLight::Unshadowed => Vec::new(),
            PerLight::Single(m) => vec![m],
            PerLight::Cube { faces, .. } => faces.into_iter().flatten().collect(),
            PerLight::Cascades { maps, .. } => maps.into_iter().flatten().collect(),
        }
    }

    /// The same layout with each map (or pass) `f` of it, in order.
    fn map<U>(self, mut f: impl FnMut(T) -> U) -> PerLight<U> {
        match self {
            PerLight::Unshadowed => PerLight::Unshadowed,
            PerLight::Single(m) => PerLight::Single(f(m)),
            PerLight::Cube { position, faces } => PerLight::Cube {
                position,
                faces: Box::new((*faces).map(|m| m.map(&mut f))),
            },
            PerLight::Cascades {
                depth,
                splits,
                maps,
            } => PerLight::Cascades {
                depth,
                splits,
                maps: maps.into_iter().map(|m| m.map(&mut f)).collect(),
            },
        }
    }
}

/// The cascade of a point at view depth `d` (see [`LightMap::Cascades`]).
#[inline]
fn cascade_of(splits: &[f32], d: f32) -> usize {
    splits.iter().take_while(|&&s| d > s).count()
}

/// The shadow maps of every light of a draw list, and how to sample them.
#[derive(Clone, Debug, Default)]
pub struct ShadowMaps {
    lights: Vec<LightMap>,
    filter: ShadowFilter,
}

/// One depth-only pass to be rendered: `width`×`height` texels, a window
/// of the light's square grid ([`fit_window`]).
struct PassSpec {
    view_from_world: Mat4,
    clip_from_world: Mat4,
    perspective: bool,
    texel: f32,
    width: u32,
    height: u32,
}

/// Texels kept around the receivers' projection in a fitted window of a
/// `size`-square grid whose half-angle has tangent `tan_half` (0 for an
/// orthographic map), so that every texel a receiver's lookup reads lies
/// in the window, never clamped at its edge.
///
/// The lookup moves its point `NORMAL_OFFSET · t` along the normal, `t`
/// two texels at the point (PCF's reach): `2 · NORMAL_OFFSET` texels
/// across the ray, up to `√(1 + r²)` times that where the ray leaves the
/// axis at tangent `r ≤ tan_half`, and `1 / (1 − s)` more when the move
/// brings the point nearer the light by a fraction `s` of its depth (at
/// most the offset over the depth, `2 · NORMAL_OFFSET · 2 tan_half / size`
/// texels' worth, times `√(1 + r²)`). PCF's taps reach 2.5 texels beyond,
/// and one more is kept: 5.5 texels for a directional map, 6.3 for a cube
/// face and 7.5 at the rim of a 60° spot map of 2048².
fn window_margin(tan_half: f32, size: u32) -> f32 {
    let r = (1.0 + tan_half * tan_half).sqrt();
    let s = (2.0 * NORMAL_OFFSET * 2.0 * tan_half / size as f32 * r).min(0.5);
    2.0 * NORMAL_OFFSET * r / (1.0 - s) + 3.5
}

/// [`fit_window`], or with `fit` false the whole grid (for tests: the
/// maps a fitted window cuts from).
fn window(
    clip_from_world: &Mat4,
    size: u32,
    tan_half: f32,
    receivers: &[Vec3],
    fit: bool,
) -> Option<(Mat4, u32, u32)> {
    if fit {
        fit_window(
            clip_from_world,
            size,
            window_margin(tan_half, size),
            receivers,
        )
    } else {
        Some((*clip_from_world, size, size))
    }
}

/// Fits a pass of a `size`-square grid to what the receivers need: the
/// texels their projection through `clip_from_world` covers, widened by
/// `margin` texels ([`window_margin`]). Returns the window's clip matrix (the same texel grid
/// and depth, an off-centre frustum or box) and its width and height, or
/// `None` when no receiver projects onto the grid.
///
/// A caster that shadows a receiver lies between it and the light, so it
/// projects where the receiver does: texels outside the window can shadow
/// nothing the camera sees, and are neither drawn nor cleared. The
/// projection of the receivers' convex solid in front of the near plane is
/// the convex hull of the projected vertices and near-plane crossings of
/// every segment between two of its points (its edges among them).
fn fit_window(
    clip_from_world: &Mat4,
    size: u32,
    margin: f32,
    receivers: &[Vec3],
) -> Option<(Mat4, u32, u32)> {
    let c: Vec<Vec4> = receivers
        .iter()
        .map(|p| *clip_from_world * p.extend(1.0))
        .collect();
    let n = size as f32;
    let (mut lo, mut hi) = (Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY));
    let mut grow = |v: Vec4| {
        // Grid coordinates as the depth pass's viewport map: y down. A
        // point at the eye (w = 0 on the near plane of a box-less
        // frustum) projects without bound.
        let t = if v.w > 0.0 {
            Vec2::new((v.x / v.w + 1.0) * 0.5 * n, (1.0 - v.y / v.w) * 0.5 * n)
        } else {
            Vec2::NAN
        };
        if t.is_finite() {
            lo = lo.min(t);
            hi = hi.max(t);
        } else {
            lo = Vec2::NEG_INFINITY;
            hi = Vec2::INFINITY;
        }
    };
    for (i, &a) in c.iter().enumerate() {
        for &b in &c[i..] {
            // Clipped to the near plane z ≥ −w, where w > 0.
            let (da, db) = (a.z + a.w, b.z + b.w);
            if da < 0.0 && db < 0.0 {
                continue;
            }
            let t = |d0: f32, d1: f32| d0 / (d0 - d1);
            let a1 = if da < 0.0 { a.lerp(b, t(da, db)) } else { a };
            let b1 = if db < 0.0 { b.lerp(a, t(db, da)) } else { b };
            grow(a1);
            grow(b1);
        }
    }
    let x0 = (lo.x - margin).floor().clamp(0.0, n);
    let y0 = (lo.y - margin).floor().clamp(0.0, n);
    let x1 = (hi.x + margin).ceil().clamp(0.0, n);
    let y1 = (hi.y + margin).ceil().clamp(0.0, n);
    if !(x1 > x0 && y1 > y0) {
        return None;
    }
    let (w, h) = (x1 - x0, y1 - y0);
    // Window x' = 2(x − x0)/w − 1 of grid x = (ndc + 1)·n/2, in clip
    // coordinates (times w), and likewise y' downwards from y0.
    let window = Mat4::from_cols(
        Vec4::new(n / w, 0.0, 0.0, 0.0),
        Vec4::new(0.0, n / h, 0.0, 0.0),
        Vec4::Z,
        Vec4::new((n - 2.0 * x0) / w - 1.0, 1.0 - (n - 2.0 * y0) / h, 0.0, 1.0),
    );
    Some((window * *clip_from_world, w as u32, h as u32))
}

/// A unit vector not parallel to `d`, for a look-to matrix's up.
fn up_for(d: Vec3) -> Vec3 {
    if d.y.abs() < 0.99 {
        Vec3::Y
    } else {
        Vec3::Z
    }
}

/// False when the points (a convex solid's corners) lie wholly outside one
/// plane of `clip_from_world`'s view volume (conservative: true may still
/// see nothing).
fn sees(clip_from_world: &Mat4, points: &[Vec3]) -> bool {
    if points.is_empty() {
        return false;
    }
    let c: Vec<Vec4> = points
        .iter()
        .map(|p| *clip_from_world * p.extend(1.0))
        .collect();
    let out = |f: &dyn Fn(Vec4) -> bool| c.iter().all(|&v| f(v));
    !(out(&|v| v.x < -v.w)
        || out(&|v| v.x > v.w)
        || out(&|v| v.y < -v.w)
        || out(&|v| v.y > v.w)
        || out(&|v| v.z < -v.w)
        || out(&|v| v.z > v.w))
}

/// Clips segment `a`–`b` to the half-spaces `plane · (p, 1) ≥ 0`
/// (Cyrus–Beck); `None` when nothing of it is inside.
fn clip_segment(a: Vec3, b: Vec3, planes: &[Vec4; 6]) -> Option<(Vec3, Vec3)> {
    let (mut t0, mut t1) = (0.0f32, 1.0f32);
    for pl in planes {
        let (da, db) = (pl.dot(a.extend(1.0)), pl.dot(b.extend(1.0)));
        if da < 0.0 && db < 0.0 {
            return None;
        }
        if da < 0.0 {
            t0 = t0.max(da / (da - db));
        } else if db < 0.0 {
            t1 = t1.min(da / (da - db));
        }
        if t0 > t1 {
            return None;
        }
    }
    Some((a.lerp(b, t0), a.lerp(b, t1)))
}

/// The twelve edges of a box-like solid whose corners are numbered by the
/// bits x = 1, y = 2, z = 4 (as [`Aabb::corners`]).
fn box_edges() -> impl Iterator<Item = (usize, usize)> {
    (0..8usize).flat_map(|i| {
        [1usize, 2, 4]
            .into_iter()
            .filter(move |b| i & b == 0)
            .map(move |b| (i, i | b))
    })
}

/// The region whose points can be shaded in a frame: the camera's view
/// volume (`clip_from_world`, OpenGL clip conventions) intersected with the
/// scene's bounds, as the vertices of that convex solid (every edge of
/// each solid clipped to the other: the clipped ends are the corners of
/// each inside the other and the crossings of edges with faces). Empty
/// when the view sees none of the bounds; the bounds' corners when the
/// view's matrix cannot be inverted.
pub fn receiver_region(clip_from_world: &Mat4, bounds: &Aabb) -> Vec<Vec3> {
    if bounds.is_empty() {
        return Vec::new();
    }
    let inv = clip_from_world.inverse();
    let frustum: [Vec3; 8] = std::array::from_fn(|i| {
        let c = Vec4::new(
            if i & 1 == 0 { -1.0 } else { 1.0 },
            if i & 2 == 0 { -1.0 } else { 1.0 },
            if i & 4 == 0 { -1.0 } else { 1.0 },
            1.0,
        );
        let p = inv * c;
        p.truncate() / p.w
    });
    if !frustum.iter().all(|p| p.is_finite()) {
        return bounds.corners().to_vec();
    }
    let r = [0, 1, 2, 3].map(|i| clip_from_world.row(i));
    let view_planes = [
        r[3] + r[0],
        r[3] - r[0],
        r[3] + r[1],
        r[3] - r[1],
        r[3] + r[2],
        r[3] - r[2],
    ];
    let (lo, hi) = (bounds.min, bounds.max);
    let box_planes = [
        Vec4::new(1.0, 0.0, 0.0, -lo.x),
        Vec4::new(-1.0, 0.0, 0.0, hi.x),
        Vec4::new(0.0, 1.0, 0.0, -lo.y),
        Vec4::new(0.0, -1.0, 0.0, hi.y),
        Vec4::new(0.0, 0.0, 1.0, -lo.z),
        Vec4::new(0.0, 0.0, -1.0, hi.z),
    ];
    let corners = bounds.corners();
    let mut points = Vec::new();
    for (i, j) in box_edges() {
        if let Some((a, b)) = clip_segment(frustum[i], frustum[j], &box_planes) {
            points.extend([a, b]);
        }
        if let Some((a, b)) = clip_segment(corners[i], corners[j], &view_planes) {
            points.extend([a, b]);
        }
    }
    points
}

/// A perspective pass from `eye` along `dir` with half-angle `half`
/// (tangent `tan_half`), near and far fitted to the bounds; `None` when the
/// bounds lie behind the eye or outside the frustum.
fn perspective_pass(
    eye: Vec3,
    dir: Vec3,
    tan_half: f32,
    size: u32,
    bounds: &Aabb,
    receivers: &[Vec3],
    fit: bool,
) -> Option<PassSpec> {
    let view = Mat4::look_to_rh(eye, dir, up_for(dir));
    // Near from every caster (the whole scene), far from the receivers: a
    // caster beyond every receiver shadows none of them.
    let lo = bounds
        .corners()
        .iter()
        .map(|&c| -view.transform_point3(c).z)
        .fold(f32::INFINITY, f32::min);
    let hi = receivers
        .iter()
        .map(|&c| -view.transform_point3(c).z)
        .fold(f32::NEG_INFINITY, f32::max);
    if hi.is_nan() || hi <= 0.0 {
        return None;
    }
    let far = hi * 1.01 + 1e-6;
    // Window depth resolves distance to about 10⁻⁷·(far/near)·d: a ratio of
    // at most 10³ keeps that near 10⁻⁴ of far, well under a texel.
    let near = (lo * 0.99).max(far * 1e-3);
    let fovy = 2.0 * tan_half.atan();
    let clip_from_world = Mat4::perspective_rh_gl(fovy, 1.0, near, far) * view;
    if !sees(&clip_from_world, receivers) {
        return None;
    }
    let (clip_from_world, width, height) =
        window(&clip_from_world, size, tan_half, receivers, fit)?;
    Some(PassSpec {
        view_from_world: view,
        clip_from_world,
        perspective: true,
        texel: 2.0 * tan_half / size as f32,
        width,
        height,
    })
}

/// An orthographic pass along `dir`, its square window fitted around the
/// receivers' projection and its depth range from the receivers' far side
/// to the bounds' side nearest the light (every caster that can shadow a
/// receiver lies between). `None` without receivers.
fn orthographic_pass(
    dir: Vec3,
    size: u32,
    bounds: &Aabb,
    receivers: &[Vec3],
    fit: bool,
) -> Option<PassSpec> {
    if receivers.is_empty() {
        return None;
    }
    let view = Mat4::look_to_rh(bounds.center(), dir, up_for(dir));
    let extent = |points: &mut dyn Iterator<Item = Vec3>| {
        points.fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(lo, hi), c| {
                let v = view.transform_point3(c);
                (lo.min(v), hi.max(v))
            },
        )
    };
    let (lo, hi) = extent(&mut receivers.iter().copied());
    let (blo, bhi) = extent(&mut bounds.corners().into_iter());
    let ext = hi - lo;
    // A 1 % margin plus four texels, so the biased lookups and the filter's
    // taps of a receiver at the rim stay inside.
    let side = ext.x.max(ext.y).max(1e-6) * 1.01 * (1.0 + 8.0 / size as f32);
    let (mx, my) = ((lo.x + hi.x) * 0.5, (lo.y + hi.y) * 0.5);
    let margin = 0.01 * (bhi - blo).max_element().max(1e-6);
    let clip_from_world = Mat4::orthographic_rh_gl(
        mx - side * 0.5,
        mx + side * 0.5,
        my - side * 0.5,
        my + side * 0.5,
        -bhi.z - margin,
        -lo.z + margin,
    ) * view;
    let (clip_from_world, width, height) = window(&clip_from_world, size, 0.0, receivers, fit)?;
    Some(PassSpec {
        view_from_world: view,
        clip_from_world,
        perspective: false,
        texel: side / size as f32,
        width,
        height,
    })
}

/// The six cube faces' directions, in [`LightMap::Cube`] order.
const CUBE_DIRECTIONS: [Vec3; 6] = [
    Vec3::X,
    Vec3::NEG_X,
    Vec3::Y,
    Vec3::NEG_Y,
    Vec3::Z,
    Vec3::NEG_Z,
];

/// The face of a cube map that `v` (from the light) points into.
#[inline]
fn cube_face(v: Vec3) -> usize {
    let a = v.abs();
    if a.x >= a.y && a.x >= a.z {
        if v.x > 0.0 {
            0
        } else {
            1
        }
    } else if a.y >= a.z {
        if v.y > 0.0 {
            2
        } else {
            3
        }
    } else if v.z > 0.0 {
        4
    } else {
        5
    }
}

/// Scratch buffers of a depth-only pass (the rasterizer lends its own).
pub struct DepthScratch<'a> {
    /// Clip-space positions.
    pub clip: &'a mut Vec<Vec4>,
    /// Setup chunks and bins.
    pub chunks: &'a mut Vec<Chunk>,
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
fn block_ranges(band: &[f32], n: usize, out: &mut [[f32; 2]]) {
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
fn widen_down(ranges: &mut [[f32; 2]], blocks: usize, run: usize) {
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
/// sides, front faces only or not at all as `modes` says ([`pass_modes`];
/// `None`: all from both sides), and the alpha-tested ones of [`Masks`],
/// set up into `masked_chunks`.
struct PassTriangles<'a> {
    modes: Option<&'a [u8]>,
    masks: &'a Masks,
    masked_chunks: &'a mut Vec<Chunk>,
}

/// [`pass_modes`]' values: drawn from both sides, front faces only (a
/// closed mesh the light is outside of), or left out (masked or hidden).
const BOTH_SIDES: u8 = 0;
const FRONT_ONLY: u8 = 1;
const LEFT_OUT: u8 = 2;

/// How the triangles of a draw list cast shadows, by their material
/// (`visibility::classify`): as the camera sees them. A hidden material
/// (an untextured mask below its cutoff) casts none; a textured mask
/// casts where its texels pass the cutoff, tested per fragment of the
/// light's pass; everything else casts with its whole area (a transparent
/// surface too, as the ray tracer's shadow rays see it).
#[derive(Default)]
struct Masks {
    /// Per triangle, true when it casts with its whole area; empty when
    /// all do.
    plain: Vec<bool>,
    /// The alpha-tested triangles, and the index of each in the draw list.
    masked: Vec<[u32; 3]>,
    sources: Vec<u32>,
}

impl Masks {
    fn of(draw: &DrawList) -> Masks {
        use crate::scene::material::{classify, AlphaClass};
        use crate::scene::AlphaMode;
        #[derive(Clone, Copy, PartialEq)]
        enum Cast {
            Plain,
            Masked,
            None,
        }
        let casts: Vec<Cast> = draw
            .materials
            .iter()
            .map(|m| match (classify(m), m.alpha_mode) {
                (AlphaClass::Hidden, _) => Cast::None,
                (AlphaClass::Transparent, AlphaMode::Mask(_)) => Cast::Masked,
                _ => Cast::Plain,
            })
            .collect();
        // A triangle without a material (a hand-made list) casts whole.
        let cast = |t: usize| {
            draw.triangle_material
                .get(t)
                .and_then(|&m| casts.get(m as usize))
                .copied()
                .unwrap_or(Cast::Plain)
        };
        if casts.iter().all(|c| *c == Cast::Plain) {
            return Masks::default();
        }
        let mut masks = Masks {
            plain: (0..draw.triangles.len())
                .map(|t| cast(t) == Cast::Plain)
                .collect(),
            ..Masks::default()
        };
        for t in 0..draw.triangles.len() {
            if cast(t) == Cast::Masked {
                masks.masked.push(draw.triangles[t]);
                masks.sources.push(t as u32);
            }
        }
        masks
    }

    /// True when triangle `t` casts with its whole area.
    fn plain(&self, t: usize) -> bool {
        self.plain.get(t).copied().unwrap_or(true)
    }
}

/// The triangle ranges and world boxes of `draw`'s objects whose meshes
/// are closed and wound outwards ([`Mesh::is_closed_outward`], remembered
/// per mesh while it lives).
///
/// [`Mesh::is_closed_outward`]: crate::geometry::Mesh::is_closed_outward
fn solids(draw: &DrawList, masks: &Masks) -> Vec<(std::ops::Range<usize>, Aabb)> {
    use std::collections::HashMap;
    use std::sync::{Arc, Mutex, Weak};
    type Known = HashMap<usize, (Weak<crate::geometry::Mesh>, bool)>;
    // Keyed by the mesh's address; an entry holds a weak reference, so
    // while it can be upgraded the mesh is the one analysed and unchanged
    // (an `Arc` with a weak reference cannot be mutated in place:
    // `Arc::get_mut` refuses and `Arc::make_mut` moves it).
    static KNOWN: Mutex<Option<Known>> = Mutex::new(None);
    let spans: Vec<_> = draw
        .object_spans
        .iter()
        .filter(|s| {
            // A masked surface shows its back faces through its holes.
            !s.flat
                && s.triangles.end <= draw.mesh_triangles.min(draw.triangles.len())
                && s.vertices.end <= draw.positions.len()
                && s.triangles.clone().all(|t| masks.plain(t))
        })
        .collect();
    if spans.is_empty() {
        return Vec::new();
    }
    let key = |m: &Arc<crate::geometry::Mesh>| Arc::as_ptr(m) as usize;
    let lookup = |known: &Known, m: &Arc<crate::geometry::Mesh>| match known.get(&key(m)) {
        Some((w, c)) if w.as_ptr() == Arc::as_ptr(m) && w.strong_count() > 0 => Some(*c),
        _ => None,
    };
    // Meshes not seen before are analysed in parallel, outside the lock.
    let mut new: Vec<&Arc<crate::geometry::Mesh>> = {
        let mut known = KNOWN.lock().unwrap_or_else(|e| e.into_inner());
        let known = known.get_or_insert_with(HashMap::new);
        known.retain(|_, (w, _)| w.strong_count() > 0);
        spans
            .iter()
            .map(|s| &s.mesh)
            .filter(|m| lookup(known, m).is_none())
            .collect()
    };
    new.sort_by_key(|m| key(m));
    new.dedup_by_key(|m| key(m));
    let analysed: Vec<bool> = new.par_iter().map(|m| m.is_closed_outward()).collect();
    let closed: Vec<bool> = {
        let mut known = KNOWN.lock().unwrap_or_else(|e| e.into_inner());
        let known = known.get_or_insert_with(HashMap::new);
        for (m, c) in new.iter().zip(&analysed) {
            known.insert(key(m), (Arc::downgrade(m), *c));
        }
        spans
            .iter()
            .map(|s| lookup(known, &s.mesh).unwrap_or(false))
            .collect()
    };
    spans
        .iter()
        .zip(closed)
        .filter(|(_, c)| *c)
        .map(|(s, _)| {
            // The span's triangles index its own vertices.
            let b = Aabb::from_points(draw.positions[s.vertices.clone()].iter());
            (s.triangles.clone(), b)
        })
        .collect()
}

/// How each of `draw`'s triangles is drawn in a pass through
/// `clip_from_world` (see [`PassTriangles`]): a solid's back faces can be
/// culled when its whole box lies beyond the near plane, since then the
/// light is outside it and nothing of it is cut away in front; masked and
/// hidden triangles ([`Masks`]) are left out of the plain list. False (and
/// `modes` left alone) when no solid qualifies and every triangle is
/// plain: all are then drawn from both sides.
fn pass_modes(
    draw: &DrawList,
    solids: &[(std::ops::Range<usize>, Aabb)],
    masks: &Masks,
    clip_from_world: &Mat4,
    modes: &mut Vec<u8>,
) -> bool {
    let beyond = |b: &Aabb| {
        b.corners().iter().all(|c| {
            let v = *clip_from_world * c.extend(1.0);
            v.z > -v.w
        })
    };
    let mut culled: Vec<&std::ops::Range<usize>> = solids
        .iter()
        .filter(|(_, b)| beyond(b))
        .map(|(r, _)| r)
        .collect();
    if culled.is_empty() && masks.plain.is_empty() {
        return false;
    }
    modes.clear();
    if masks.plain.is_empty() {
        modes.resize(draw.triangles.len(), BOTH_SIDES);
    } else {
        modes.extend(
            masks
                .plain
                .iter()
                .map(|&p| if p { BOTH_SIDES } else { LEFT_OUT }),
        );
    }
    culled.sort_by_key(|r| r.start);
    for r in culled {
        // `solids` keeps only spans of plain triangles.
        modes[r.clone()].fill(FRONT_ONLY);
    }
    true
}

/// [`depth_pass`], and with `ranges` each `BLOCK`-square block's depth
/// range ([`block_ranges`]), taken per tile while its rows are in cache.
#[allow(clippy::too_many_arguments)] // one pass: its triangles, view, size, buffers
fn depth_pass_ranged(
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

/// The back end of a depth-only pass: `rasterize::rasterize_tile` with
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
                // map: the fragment is there (alpha 1) or not (0).
                if z < *d {
                    let at = weights.uv_footprint(&uv, x as usize, y as usize);
                    if fragment_alpha(material, material.diffuse_texel(&at).w) > 0.0 {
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

/// The slices of the view's depth range a directional light's shadow is
/// split into, when `view` is a perspective camera's clip matrix whose
/// receivers (in `bounds`) span a depth range wider than
/// [`CASCADE_RATIO`]: the row giving a world point's view depth (the clip
/// `w`), the split depths, and each slice's clip matrix (the view's, its
/// depth range cut to the slice). `None` for one slice.
///
/// The receivers' depth range `[near, far]` is split at `d_i = λ·near·
/// (far/near)^(i/k) + (1 − λ)·(near + (far − near)·i/k)`, mostly
/// logarithmic (λ = [`CASCADE_LOG_WEIGHT`]), so that a texel covers
/// about as many pixels near the camera as far from it. A slice's clip
/// matrix keeps the view's x, y and w rows and replaces z by `A·w − B`
/// with `A = (d₁ + d₀)/(d₁ − d₀)`, `B = 2·d₀·d₁/(d₁ − d₀)`: its NDC z is
/// −1 at view depth `d₀` and +1 at `d₁`, so [`receiver_region`] cuts the
/// bounds to the slice.
fn cascade_slices(view: &Mat4, bounds: &Aabb) -> Option<(Vec4, Vec<f32>, Vec<Mat4>)> {
    let depth = view.row(3);
    if depth.truncate() == Vec3::ZERO {
        return None; // A parallel projection: texels shrink no farther away.
    }
    let (near, far) = receiver_region(view, bounds)
        .iter()
        .map(|p| depth.dot(p.extend(1.0)))
        .fold((f32::INFINITY, 0.0f32), |(lo, hi), d| {
            (lo.min(d), hi.max(d))
        });
    if !(near > 0.0 && far > near && far.is_finite()) {
        return None;
    }
    let k = ((far / near).ln() / CASCADE_RATIO.ln()).ceil();
    let k = if k.is_finite() {
        (k as usize).clamp(1, MAX_CASCADES)
    } else {
        1
    };
    if k == 1 {
        return None;
    }
    let at = |i: usize| {
        let f = i as f32 / k as f32;
        CASCADE_LOG_WEIGHT * near * (far / near).powf(f)
            + (1.0 - CASCADE_LOG_WEIGHT) * (near + (far - near) * f)
    };
    let edges: Vec<f32> = (0..=k)
        .map(|i| match i {
            0 => near,
            i if i == k => far,
            i => at(i),
        })
        .collect();
    let slices = edges
        .windows(2)
        .map(|e| {
            let (d0, d1) = (e[0], e[1]);
            let a = (d1 + d0) / (d1 - d0);
            let b = 2.0 * d0 * d1 / (d1 - d0);
            let z = depth * a - Vec4::new(0.0, 0.0, 0.0, b);
            let rows = [view.row(0), view.row(1), z, depth];
            Mat4::from_cols_array_2d(&rows.map(|r| r.to_array())).transpose()
        })
        .collect();
    Some((depth, edges[1..k].to_vec(), slices))
}

/// The box around `positions` (in parallel: a draw list can hold
/// millions).
pub(crate) fn positions_bounds(positions: &[Vec3]) -> Aabb {
    positions
        .par_iter()
        .with_min_len(4096)
        .fold(
            || Aabb::EMPTY,
            |mut b, p| {
                b.grow(*p);
                b
            },
        )
        .reduce(|| Aabb::EMPTY, |a, b| a.union(&b))
}

/// The depth passes of each light of `lights` for maps of `size` texels
/// fitted to the part of `bounds` the camera of `view` sees (see
/// [`ShadowMaps::build_for_view`]).
fn plan(lights: &[Light], size: u32, view: Option<&Mat4>, bounds: &Aabb) -> Vec<Plan> {
    plan_with(lights, size, view, bounds, true)
}

/// [`plan`], with each pass cut to the receivers' window when `fit`.
fn plan_with(
    lights: &[Light],
    size: u32,
    view: Option<&Mat4>,
    bounds: &Aabb,
    fit: bool,
) -> Vec<Plan> {
    let receivers = match view {
        Some(m) => receiver_region(m, bounds),
        None if bounds.is_empty() => Vec::new(),
        None => bounds.corners().to_vec(),
    };
    // A perspective view over a deep range of receivers: the slices of
    // cascades, and the receivers in each.
    let slices = view
        .and_then(|m| cascade_slices(m, bounds))
        .map(|(depth, splits, m)| {
            let parts: Vec<Vec<Vec3>> = m.iter().map(|m| receiver_region(m, bounds)).collect();
            (depth, splits, parts)
        });
    lights
        .iter()
        .map(|light| {
            if bounds.is_empty() {
                return Plan::Unshadowed;
            }
            let whole = light_plan(light, size, bounds, &receivers, fit, false);
            // A light with one map gets one per slice, each fitted to the
            // slice's receivers (unless some slice would need a cube map).
            let Some((depth, splits, parts)) = &slices else {
                return whole;
            };
            if !matches!(whole, Plan::Single(_)) {
                return whole;
            }
            let passes: Option<Vec<Option<PassSpec>>> = parts
                .iter()
                .map(|r| match light_plan(light, size, bounds, r, fit, true) {
                    Plan::Single(spec) => Some(Some(spec)),
                    Plan::Unshadowed => Some(None),
                    _ => None,
                })
                .collect();
            match passes {
                Some(maps) if maps.iter().any(Option::is_some) => Plan::Cascades {
                    depth: *depth,
                    splits: splits.clone(),
                    maps,
                },
                _ => whole,
            }
        })
        .collect()
}

/// The passes of one light for the points `receivers` (in `bounds`). A
/// narrow spot light's map spans its cone, or with `aim_spots` (a
/// cascade's slice, a part of what the cone lights) the narrower cone
/// around the receivers when there is one.
fn light_plan(
    light: &Light,
    size: u32,
    bounds: &Aabb,
    receivers: &[Vec3],
    fit: bool,
    aim_spots: bool,
) -> Plan {
    // The receivers' bounding sphere (centre of their box).
    let sphere = {
        let b = receivers.iter().fold(Aabb::EMPTY, |mut b, p| {
            b.grow(*p);
            b
        });
        let c = b.center();
        (
            c,
            receivers.iter().map(|p| p.distance(c)).fold(0.0, f32::max),
        )
    };
    let single = |spec: Option<PassSpec>| spec.map_or(Plan::Unshadowed, Plan::Single);
    // A light outside the receivers' bounding sphere that sees it within
    // `widest` (at most SPOT_CUBE_ANGLE): one perspective map aimed at the
    // receivers (every caster that can shadow them lies in that cone, and
    // its texels are spent on what the camera sees).
    let aimed = |position: Vec3, widest: f32| -> Option<Plan> {
        let (to, d) = (sphere.0 - position, (sphere.0 - position).length());
        if !d.is_nan() && d > sphere.1 * 1.05 {
            let half = (sphere.1 / d).asin();
            if half <= widest {
                let tan_half = half.tan() * (1.0 + 4.0 / size as f32);
                return Some(single(perspective_pass(
                    position,
                    to / d,
                    tan_half,
                    size,
                    bounds,
                    receivers,
                    fit,
                )));
            }
        }
        None
    };
    let cube = |position: Vec3| -> Plan {
        if let Some(plan) = aimed(position, SPOT_CUBE_ANGLE) {
            return plan;
        }
        // A little over 90°: the major-axis face choice stays at least two
        // texels inside the face, so filter taps do too.
        let tan_half = 1.0 + 4.0 / size as f32;
        let faces: [Option<PassSpec>; 6] = std::array::from_fn(|f| {
            perspective_pass(
                position,
                CUBE_DIRECTIONS[f],
                tan_half,
                size,
                bounds,
                receivers,
                fit,
            )
        });
        if faces.iter().all(Option::is_none) {
            Plan::Unshadowed
        } else {
            Plan::Cube {
                position,
                faces: Box::new(faces),
            }
        }
    };
    match light.kind {
        LightKind::Directional { direction } if direction != Vec3::ZERO => {
            single(orthographic_pass(direction, size, bounds, receivers, fit))
        }
        LightKind::Directional { .. } => Plan::Unshadowed,
        LightKind::Point { position } => cube(position),
        LightKind::Spot {
            position,
            direction,
            cone_angle,
            ..
        } => {
            if direction == Vec3::ZERO || cone_angle <= 0.0 || receivers.is_empty() {
                Plan::Unshadowed
            } else if cone_angle > SPOT_CUBE_ANGLE {
                cube(position)
            } else if let Some(plan) = aim_spots.then(|| aimed(position, cone_angle)).flatten() {
                plan
            } else {
                // A texel of margin around the cone's edge.
                let tan_half = cone_angle.tan() * (1.0 + 4.0 / size as f32);
                single(perspective_pass(
                    position, direction, tan_half, size, bounds, receivers, fit,
                ))
            }
        }
    }
}

/// The clip matrices of every depth pass [`ShadowMaps::build_fitted`]
/// renders for `lights` with maps of `map_size` texels (resolved: not
/// [`AUTO_MAP_SIZE`]) fitted to `bounds` as `view` sees them. A caster
/// that meets none of their volumes (a culler's frustum test, e.g.
/// `scene::cull::FrustumCuller`) draws on no map, and can be left out of
/// the casters without changing a texel.
pub fn pass_frusta(
    lights: &[Light],
    map_size: u32,
    view: Option<&Mat4>,
    bounds: &Aabb,
) -> Vec<Mat4> {
    plan(lights, map_size.max(MIN_MAP_SIZE), view, bounds)
        .into_iter()
        .flat_map(|p| {
            p.all()
                .into_iter()
                .map(|spec| spec.clip_from_world)
                .collect::<Vec<_>>()
        })
        .collect()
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

impl ShadowMaps {
    /// No maps: every light unshadowed.
    pub fn new() -> Self {
        Self::default()
    }

    /// True when no light has a map.
    pub fn is_empty(&self) -> bool {
        self.lights
            .iter()
            .all(|l| matches!(l, LightMap::Unshadowed))
    }

    /// Renders a depth map per light of `draw` (a cube map for point
    /// lights), `settings.map_size` texels a side, with the rasterizer's
    /// scratch buffers. Validates the settings.
    pub fn build(
        &mut self,
        draw: &DrawList,
        settings: &ShadowSettings,
        scratch: DepthScratch<'_>,
    ) -> Result<ShadowStats> {
        self.build_for_view(draw, settings, None, scratch)
    }

    /// [`build`](Self::build) for the frame of a camera whose clip matrix
    /// is `view` (OpenGL conventions): the maps are fitted to what it can
    /// see (see [`receiver_region`]): each map is the window of its
    /// light's grid that the visible part of the scene's bounds projects
    /// onto (a directional map's square fitted to it first, a perspective
    /// map's far plane too), and cube faces that see none of it are
    /// skipped. Casters are the whole of `draw`. `None` fits to the whole
    /// scene, as `build`.
    ///
    /// Whether each mesh of `draw` is closed (its back faces are then left
    /// out of the lights' passes) is worked out once per mesh and
    /// remembered while the mesh lives, through a weak reference to its
    /// `Arc`: while one is held, `Arc::get_mut` on that mesh returns `None`
    /// and `Arc::make_mut` copies it (the copy is a new mesh, analysed
    /// afresh when next drawn).
    pub fn build_for_view(
        &mut self,
        draw: &DrawList,
        settings: &ShadowSettings,
        view: Option<&Mat4>,
        scratch: DepthScratch<'_>,
    ) -> Result<ShadowStats> {
        let bounds = positions_bounds(&draw.positions);
        self.build_fitted(draw, settings, view, &bounds, scratch)
    }

    /// [`build_for_view`](Self::build_for_view) with the maps fitted to
    /// `bounds` instead of the bounds of `draw`'s positions: `draw` may
    /// then hold only the casters that can reach a map (those that meet one
    /// of [`pass_frusta`]`(…, bounds)`), and the maps are the ones the whole
    /// scene gives, texel for texel.
    pub fn build_fitted(
        &mut self,
        draw: &DrawList,
        settings: &ShadowSettings,
        view: Option<&Mat4>,
        bounds: &Aabb,
        scratch: DepthScratch<'_>,
    ) -> Result<ShadowStats> {
        settings.validate()?;
        if settings.map_size == AUTO_MAP_SIZE {
            return Err(Error::invalid(
                "shadow map size auto must be resolved for a frame first (ShadowSettings::resolved)",
            ));
        }
        let plans = plan(&draw.lights, settings.map_size, view, bounds);
        Ok(self.build_plans(draw, settings, plans, scratch, true))
    }

    /// Renders the passes of `plans` (one per light of `draw`).
    fn build_plans(
        &mut self,
        draw: &DrawList,
        settings: &ShadowSettings,
        plans: Vec<Plan>,
        scratch: DepthScratch<'_>,
        cull_solids: bool,
    ) -> ShadowStats {
        let start = Instant::now();
        let size = settings.map_size;
        self.filter = settings.filter;
        // Reuse the previous frame's depth buffers.
        let (mut spare, mut spare_ranges) = (Vec::new(), Vec::new());
        for l in self.lights.drain(..) {
            for m in l.into_all() {
                spare.push(m.depth);
                spare_ranges.push(m.ranges);
            }
        }
        let filter = settings.filter;
        let mut stats = ShadowStats {
            map_size: size,
            ..ShadowStats::default()
        };
        let DepthScratch { clip, chunks } = scratch;
        let mut fragments = 0;
        let masks = Masks::of(draw);
        let solids = if cull_solids {
            solids(draw, &masks)
        } else {
            Vec::new()
        };
        let (mut modes, mut masked_chunks) = (Vec::new(), Vec::new());
        let mut render = |spec: PassSpec| -> DepthMap {
            let mut depth = spare.pop().unwrap_or_default();
            let mut ranges = spare_ranges.pop().unwrap_or_default();
            let pcf = filter == ShadowFilter::Pcf;
            let split = pass_modes(draw, &solids, &masks, &spec.clip_from_world, &mut modes);
            let pass = PassTriangles {
                modes: split.then_some(&modes[..]),
                masks: &masks,
                masked_chunks: &mut masked_chunks,
            };
            fragments += depth_pass_ranged(
                draw,
                pass,
                &spec.clip_from_world,
                spec.width,
                spec.height,
                DepthScratch {
                    clip: &mut *clip,
                    chunks: &mut *chunks,
                },
                &mut depth,
                pcf.then_some(&mut ranges),
            );
            // Towards the light along its view axis: +z of the view.
            let back = spec.view_from_world.inverse().z_axis;
            let toward = spec.clip_from_world * back;
            let mut map = DepthMap {
                clip_from_world: spec.clip_from_world,
                toward: (toward.z, toward.w),
                perspective: spec.perspective,
                width: spec.width,
                height: spec.height,
                texel: spec.texel,
                depth,
                ranges,
            };
            if !pcf {
                map.ranges.clear();
            }
            map
        };
        self.lights = plans.into_iter().map(|p| p.map(&mut render)).collect();
        stats.fragments = fragments;
        for l in &self.lights {
            let maps = l.all();
            stats.lights += !maps.is_empty() as u32;
            stats.passes += maps.len() as u32;
            stats.texels += maps
                .iter()
                .map(|m| m.width as u64 * m.height as u64)
                .sum::<u64>();
        }
        stats.time = start.elapsed();
        stats
    }

    /// The shadow term `S_i` in [0, 1] of light `light` at surface point
    /// `p` with unit normal `n` (facing the light's side: `n·l > 0`) and
    /// unit direction to the light `l`. 1 for a light without a map.
    ///
    /// Bias, in units of the map's texel size `t` at the point: the lookup
    /// point is moved off the surface by `NORMAL_OFFSET·t` along `n` (so a
    /// sloped surface does not fall behind its own texels), and the depth
    /// compared is reduced by `t·(CONSTANT_BIAS + SLOPE_BIAS·tan θ)` (the
    /// depth a texel spans on a surface at angle θ to the light). The
    /// filter's footprint widens both with it (PCF reaches 2 texels out).
    #[inline]
    pub fn visibility(&self, light: usize, p: Vec3, n: Vec3, l: Vec3) -> f32 {
        let map = match self.lights.get(light) {
            None | Some(LightMap::Unshadowed) => return 1.0,
            Some(LightMap::Single(m)) => m,
            Some(LightMap::Cube { position, faces }) => match &faces[cube_face(p - *position)] {
                Some(m) => m,
                None => return 1.0,
            },
            Some(LightMap::Cascades {
                depth,
                splits,
                maps,
            }) => match &maps[cascade_of(splits, depth.dot(p.extend(1.0)))] {
                Some(m) => m,
                None => return 1.0,
            },
        };
        let c = map.clip_from_world * p.extend(1.0);
        if map.perspective && (c.w.is_nan() || c.w <= 0.0) {
            return 1.0;
        }
        let reach = match self.filter {
            ShadowFilter::None => 1.0,
            ShadowFilter::Pcf => 2.0,
        };
        // A perspective map's w is the view depth.
        let t = map.texel * if map.perspective { c.w } else { 1.0 } * reach;
        let cos = n.dot(l).clamp(1e-4, 1.0);
        let tan = ((1.0 - cos * cos).max(0.0).sqrt() / cos).min(MAX_SLOPE);
        let q = c + map.clip_from_world * (n * (NORMAL_OFFSET * t)).extend(0.0);
        map.lookup(q, t * (CONSTANT_BIAS + SLOPE_BIAS * tan), self.filter)
    }

    /// [`visibility`](Self::visibility) at eight points at once: `S_i` of
    /// light `light` in each lane of `lit` (a lane mask, as
    /// `shade::lanes::illuminate8_shadowed` passes it), 1 in the other
    /// lanes. Each lit lane equals the scalar `visibility` of that lane's
    /// `p`, `n`, `l` bit for bit (same operations in the same order). A
    /// cube map's lanes are grouped by the face they fall on.
    #[inline]
    pub fn visibility8(&self, light: usize, p: V3x8, n: V3x8, l: V3x8, lit: f32x8) -> f32x8 {
        let active = lit.to_bitmask() & 0xff;
        if active == 0 {
            return f32x8::ONE;
        }
        match self.lights.get(light) {
            None | Some(LightMap::Unshadowed) => f32x8::ONE,
            Some(LightMap::Single(m)) => m.visibility8(self.filter, p, n, l, active),
            Some(LightMap::Cube { position, faces }) => {
                let d = p - V3x8::splat(*position);
                let face: [usize; 8] = std::array::from_fn(|k| cube_face(d.lane(k)));
                self.grouped8(&faces[..], face, p, n, l, active)
            }
            Some(LightMap::Cascades {
                depth,
                splits,
                maps,
            }) => {
                let which: [usize; 8] =
                    std::array::from_fn(|k| cascade_of(splits, depth.dot(p.lane(k).extend(1.0))));
                if which.iter().all(|&k| k == which[0]) {
                    return match &maps[which[0]] {
                        Some(m) => m.visibility8(self.filter, p, n, l, active),
                        None => f32x8::ONE,
                    };
                }
                self.grouped8(maps, which, p, n, l, active)
            }
        }
    }

    /// The lanes of `active` looked up in `maps[which[lane]]`, the lanes
    /// that share a map together; 1 in the others and where that map is
    /// `None`.
    #[inline]
    fn grouped8(
        &self,
        maps: &[Option<DepthMap>],
        which: [usize; 8],
        p: V3x8,
        n: V3x8,
        l: V3x8,
        mut active: u32,
    ) -> f32x8 {
        let mut out = [1.0f32; 8];
        while active != 0 {
            let f = which[active.trailing_zeros() as usize];
            let group = (0..8)
                .filter(|&k| active & (1 << k) != 0 && which[k] == f)
                .fold(0u32, |g, k| g | (1 << k));
            active &= !group;
            if let Some(m) = &maps[f] {
                let s = m.visibility8(self.filter, p, n, l, group).to_array();
                for (k, o) in out.iter_mut().enumerate() {
                    if group & (1 << k) != 0 {
                        *o = s[k];
                    }
                }
            }
        }
        f32x8::new(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::UvFootprint;
    use glam::Vec2;

    /// A small deterministic generator (xorshift), for the twin test.
    struct Rng(u64);
    impl Rng {
        fn f(&mut self) -> f32 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 40) as f32 / (1u64 << 24) as f32
        }
    }

    /// The maps `ShadowMaps::build` makes of `draw` with `settings`, with
    /// fresh scratch buffers.
    fn built(draw: &DrawList, settings: &ShadowSettings) -> (ShadowMaps, ShadowStats) {
        built_for(draw, settings, None)
    }

    /// The maps `ShadowMaps::build_for_view` makes for `view`, as `built`.
    fn built_for(
        draw: &DrawList,
        settings: &ShadowSettings,
        view: Option<&Mat4>,
    ) -> (ShadowMaps, ShadowStats) {
        let mut maps = ShadowMaps::new();
        let (mut clip, mut chunks) = (Vec::new(), Vec::new());
        let scratch = DepthScratch {
            clip: &mut clip,
            chunks: &mut chunks,
        };
        let stats = maps.build_for_view(draw, settings, view, scratch).unwrap();
        (maps, stats)
    }

    /// The maps of the passes of `plans`, as `built`.
    fn built_plans(
        draw: &DrawList,
        settings: &ShadowSettings,
        plans: Vec<Plan>,
        cull_solids: bool,
    ) -> (ShadowMaps, ShadowStats) {
        let mut maps = ShadowMaps::new();
        let (mut clip, mut chunks) = (Vec::new(), Vec::new());
        let scratch = DepthScratch {
            clip: &mut clip,
            chunks: &mut chunks,
        };
        let stats = maps.build_plans(draw, settings, plans, scratch, cull_solids);
        (maps, stats)
    }

    /// Every texel of every map, in order.
    fn texels(maps: &ShadowMaps) -> Vec<f32> {
        let mut out = Vec::new();
        for l in &maps.lights {
            for m in l.all() {
                out.extend(&m.depth);
            }
        }
        out
    }

    /// Drawing closed meshes front faces only in the lights' passes gives
    /// the maps of drawing everything from both sides, with fewer
    /// fragments; and a closed box around a point light is still drawn
    /// whole (the light is inside it, where its back faces are what it
    /// sees).
    #[test]
    fn closed_solids_drawn_front_faces_only_give_the_same_maps() {
        use crate::geometry::procedural::cube;
        use crate::scene::{light_kinds, Light};
        let mut scene = light_kinds::scene();
        scene.lights.push(Light::spot(
            Vec3::new(-1.5, 2.5, 1.5),
            Vec3::new(0.5, -1.0, -0.4),
            70f32.to_radians(),
            1.0,
            Vec3::ONE,
        ));
        // A solid mirrored by its transform among them.
        let node = scene.add_node(
            0,
            "mirrored",
            Mat4::from_scale_rotation_translation(
                Vec3::new(-0.5, 0.5, 0.5),
                glam::Quat::from_rotation_y(0.4),
                Vec3::new(1.6, 0.4, 1.2),
            ),
        );
        scene.add_instance(
            node,
            "mirrored torus",
            std::sync::Arc::new(crate::geometry::procedural::torus(1.0, 0.35, 32, 16).unwrap()),
            Vec::new(),
        );
        scene.update_transforms();
        let mut boxed = scene.clone();
        let at = light_kinds::point();
        let LightKind::Point { position } = at.kind else {
            panic!("a point light")
        };
        let node = boxed.add_node(0, "lamp", Mat4::from_translation(position));
        boxed.add_instance(
            node,
            "lamp box",
            std::sync::Arc::new(cube(0.4).unwrap()),
            Vec::new(),
        );
        boxed.update_transforms();
        for (name, scene) in [("scene", &scene), ("boxed", &boxed)] {
            let draw = DrawList::from_scene(scene);
            let bounds = positions_bounds(&draw.positions);
            assert!(!solids(&draw, &Masks::default()).is_empty());
            for size in [128, 257] {
                let settings = ShadowSettings {
                    enabled: true,
                    map_size: size,
                    filter: ShadowFilter::Pcf,
                };
                let build = |cull: bool| {
                    let plans = plan_with(&draw.lights, size, None, &bounds, true);
                    built_plans(&draw, &settings, plans, cull)
                };
                let ((culled, a), (whole, b)) = (build(true), build(false));
                assert!(a.fragments < b.fragments, "{name} {size}: {a:?} vs {b:?}");
                let (x, y) = (texels(&culled), texels(&whole));
                assert_eq!(x.len(), y.len());
                let differ = x
                    .iter()
                    .zip(&y)
                    .filter(|(p, q)| p.to_bits() != q.to_bits())
                    .count();
                assert_eq!(
                    differ,
                    0,
                    "{name} {size}: {differ} of {} texels differ",
                    x.len()
                );
            }
        }
    }

    /// The remembered analysis of a mesh follows the mesh: one changed
    /// through `Arc::make_mut` (in place, when nothing else holds it) is
    /// analysed again.
    #[test]
    fn solids_follow_a_mesh_changed_in_place() {
        use crate::geometry::procedural::cube;
        let mut scene = crate::scene::Scene::default();
        let node = scene.add_node(0, "box", Mat4::IDENTITY);
        let o = scene.add_instance(
            node,
            "box",
            std::sync::Arc::new(cube(1.0).unwrap()),
            Vec::new(),
        );
        scene.update_transforms();
        assert_eq!(
            solids(&DrawList::from_scene(&scene), &Masks::default()).len(),
            1
        );
        let before = std::sync::Arc::as_ptr(&scene.objects[o].mesh);
        std::sync::Arc::make_mut(&mut scene.objects[o].mesh)
            .triangles
            .pop();
        assert!(
            solids(&DrawList::from_scene(&scene), &Masks::default()).is_empty(),
            "holed box at {before:?}"
        );
        // And a box mirrored by its transform stays a solid (the draw list
        // undoes the mirroring's winding).
        let mut mirrored = crate::scene::Scene::default();
        let node = mirrored.add_node(0, "box", Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0)));
        mirrored.add_instance(
            node,
            "box",
            std::sync::Arc::new(cube(1.0).unwrap()),
            Vec::new(),
        );
        mirrored.update_transforms();
        assert_eq!(
            solids(&DrawList::from_scene(&mirrored), &Masks::default()).len(),
            1
        );
    }

    /// A textured alpha mask casts the shadow of the texels that pass its
    /// cutoff, as the camera sees it: a checker of opaque and clear squares
    /// over a floor, under a light straight above, shadows the floor under
    /// its opaque squares only. The same panel opaque shadows all of it;
    /// a hidden one (untextured, below its cutoff) none.
    #[test]
    fn alpha_masked_casters_shadow_only_where_their_texels_pass() {
        use crate::geometry::procedural::plane;
        use crate::scene::{AlphaMode, Material, Scene, Texture, TextureMap};
        use std::sync::Arc;
        // 64² texels, alpha 1 and 0 in 2×2 squares of 32².
        let texels = (0..64 * 64)
            .map(|i| {
                let (x, y) = (i % 64 / 32, i / 64 / 32);
                Vec4::new(1.0, 1.0, 1.0, ((x + y) % 2 == 0) as u32 as f32)
            })
            .collect();
        let texture = Arc::new(Texture::from_linear("checker", 64, 64, texels).unwrap());
        let masked = Material {
            alpha_mode: AlphaMode::Mask(0.5),
            diffuse_map: Some(TextureMap::new(texture)),
            ..Material::default()
        };
        let hidden = Material {
            alpha_mode: AlphaMode::Mask(0.5),
            opacity: 0.2,
            ..Material::default()
        };
        for (name, material) in [
            ("masked", masked.clone()),
            ("opaque", Material::default()),
            ("hidden", hidden),
        ] {
            let mut scene = Scene::default();
            let floor = scene.add_node(0, "floor", Mat4::IDENTITY);
            scene.add_instance(
                floor,
                "floor",
                Arc::new(plane(4.0, 4.0, 1).unwrap()),
                Vec::new(),
            );
            let up = scene.add_node(0, "panel", Mat4::from_translation(Vec3::Y));
            scene.add_instance(
                up,
                "panel",
                Arc::new(plane(2.0, 2.0, 1).unwrap()),
                vec![material],
            );
            scene.update_transforms();
            scene.lights = vec![Light::directional(Vec3::NEG_Y, Vec3::ONE)];
            let draw = DrawList::from_scene(&scene);
            let settings = ShadowSettings {
                enabled: true,
                map_size: 256,
                filter: ShadowFilter::Pcf,
            };
            let (maps, _) = built(&draw, &settings);
            // The floor under the middle of each square, and 0.25 (a
            // quarter of a square) to either side.
            let (mut dark, mut lit) = (0, 0);
            for (bx, bz) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                for (dx, dz) in [
                    (0.0, 0.0),
                    (0.25, 0.25),
                    (-0.25, 0.25),
                    (0.25, -0.25),
                    (-0.25, -0.25),
                ] {
                    let (x, z) = (-0.5 + bx as f32 + dx, -0.5 + bz as f32 + dz);
                    // The panel's texture coordinates above (x, z).
                    let at = UvFootprint {
                        uv: Vec2::new((x + 1.0) / 2.0, 1.0 - (z + 1.0) / 2.0),
                        duv_dx: Vec2::ZERO,
                        duv_dy: Vec2::ZERO,
                    };
                    let opaque = masked.diffuse_texel(&at).w > 0.5;
                    let s = maps.visibility(0, Vec3::new(x, 0.0, z), Vec3::Y, Vec3::Y);
                    let want = match name {
                        "masked" if opaque => 0.0,
                        "masked" | "hidden" => 1.0,
                        _ => 0.0,
                    };
                    assert_eq!(s, want, "{name} at ({x}, {z})");
                    dark += (s == 0.0) as u32;
                    lit += (s == 1.0) as u32;
                }
            }
            if name == "masked" {
                assert_eq!((dark, lit), (10, 10));
            }
        }
    }

    /// The mask under a spot light, with perspective: a tilted panel whose
    /// mask is not symmetric (a swapped or mirrored lookup would show)
    /// shadows the floor exactly where the ray from the light to a floor
    /// point crosses an opaque texel, found by intersecting that ray with
    /// the panel (points near an edge of the mask or the panel left out).
    #[test]
    fn alpha_masks_under_a_spot_light_follow_the_texture() {
        use crate::geometry::procedural::plane;
        use crate::scene::{AlphaMode, Material, Scene, Texture, TextureMap};
        use std::sync::Arc;
        // Opaque: the top-left quarter and the right quarter.
        let texels = (0..64 * 64)
            .map(|i| {
                let (x, y) = (i % 64, i / 64);
                let opaque = (x < 32 && y < 32) || x >= 48;
                Vec4::new(1.0, 1.0, 1.0, opaque as u32 as f32)
            })
            .collect();
        let texture = Arc::new(Texture::from_linear("mask", 64, 64, texels).unwrap());
        let masked = Material {
            alpha_mode: AlphaMode::Mask(0.5),
            diffuse_map: Some(TextureMap::new(texture)),
            double_sided: true,
            ..Material::default()
        };
        let mut scene = Scene::default();
        let floor = scene.add_node(0, "floor", Mat4::IDENTITY);
        scene.add_instance(
            floor,
            "floor",
            Arc::new(plane(8.0, 8.0, 1).unwrap()),
            Vec::new(),
        );
        let panel_from = Mat4::from_translation(Vec3::new(0.0, 1.2, 0.0))
            * Mat4::from_rotation_x(25f32.to_radians());
        let panel = scene.add_node(0, "panel", panel_from);
        scene.add_instance(
            panel,
            "panel",
            Arc::new(plane(2.0, 2.0, 1).unwrap()),
            vec![masked.clone()],
        );
        scene.update_transforms();
        let light = Vec3::new(0.3, 4.0, 0.2);
        scene.lights = vec![Light::spot(
            light,
            Vec3::NEG_Y,
            55f32.to_radians(),
            1.0,
            Vec3::ONE,
        )];
        let draw = DrawList::from_scene(&scene);
        let settings = ShadowSettings {
            enabled: true,
            map_size: 512,
            filter: ShadowFilter::Pcf,
        };
        let (maps, _) = built(&draw, &settings);
        let to_panel = panel_from.inverse();
        let alpha = |u: f32, v: f32| {
            let at = UvFootprint {
                uv: Vec2::new(u, v),
                duv_dx: Vec2::ZERO,
                duv_dy: Vec2::ZERO,
            };
            masked.diffuse_texel(&at).w > 0.5
        };
        let (mut dark, mut lit) = (0, 0);
        for i in 0..=50 {
            for k in 0..=50 {
                let p = Vec3::new(-2.5 + 0.1 * i as f32, 0.0, -2.5 + 0.1 * k as f32);
                // Where the ray from the light to p crosses the panel's
                // plane, in the panel's coordinates (its plane is y = 0).
                let (a, b) = (
                    to_panel.transform_point3(light),
                    to_panel.transform_point3(p),
                );
                let t = a.y / (a.y - b.y);
                let h = a + (b - a) * t;
                let inside = h.x.abs().max(h.z.abs());
                if (0.9..1.1).contains(&inside) {
                    continue;
                }
                let want = if inside < 1.0 {
                    let (u, v) = ((h.x + 1.0) / 2.0, 1.0 - (h.z + 1.0) / 2.0);
                    let o = alpha(u, v);
                    let e = 0.04;
                    if [(e, 0.0), (-e, 0.0), (0.0, e), (0.0, -e)]
                        .iter()
                        .any(|(du, dv)| alpha(u + du, v + dv) != o)
                    {
                        continue;
                    }
                    if o {
                        0.0
                    } else {
                        1.0
                    }
                } else {
                    1.0
                };
                let s = maps.visibility(0, p, Vec3::Y, (light - p).normalize());
                assert_eq!(s, want, "floor at {p}: panel at ({}, {})", h.x, h.z);
                dark += (s == 0.0) as u32;
                lit += (s == 1.0) as u32;
            }
        }
        assert!(dark > 100 && lit > 100, "{dark} dark, {lit} lit");
    }

    /// Every PCF tap of a receiver's lookup lies in its fitted window
    /// where the margin is tightest: receivers at the rim of a 60° spot
    /// map and of a cube face, on small and large grids, with any normal
    /// facing the light (unless the whole grid clamps that tap too).
    #[test]
    fn lookups_at_a_windows_rim_stay_inside_it() {
        let mut rng = Rng(0x1234_5678_9abc_def1);
        let bounds =
            Aabb::from_points([Vec3::new(-40.0, -40.0, -20.0), Vec3::new(40.0, 40.0, -1.0)].iter());
        let mut checked = 0;
        for (tan, size) in [
            (SPOT_CUBE_ANGLE.tan(), 2048),
            (SPOT_CUBE_ANGLE.tan(), 64),
            (1.0, 1280),
            (1.0, 16),
        ] {
            let tan_half = tan * (1.0 + 4.0 / size as f32);
            for k in 0..20 {
                // A small box of receivers off the axis at tangent r.
                let r = tan * (0.9 + 0.005 * k as f32);
                let b = Aabb::from_points(
                    [
                        Vec3::new(r * 10.0 - 0.3, r * 3.0 - 0.3, -10.0),
                        Vec3::new(r * 10.0, r * 3.0, -9.7),
                    ]
                    .iter(),
                );
                let receivers = b.corners().to_vec();
                let pass = |fit| {
                    perspective_pass(
                        Vec3::ZERO,
                        Vec3::NEG_Z,
                        tan_half,
                        size,
                        &bounds,
                        &receivers,
                        fit,
                    )
                };
                let (Some(cut), Some(whole)) = (pass(true), pass(false)) else {
                    continue;
                };
                for p in &receivers {
                    for _ in 0..500 {
                        let mut n = Vec3::new(rng.f() - 0.5, rng.f() - 0.5, rng.f() - 0.5)
                            .normalize_or(Vec3::Z);
                        if n.dot(-*p) < 0.0 {
                            n = -n;
                        }
                        // The texels PCF reads, as `visibility` finds them.
                        let taps = |m: &Mat4, w: u32, h: u32| {
                            let c = *m * p.extend(1.0);
                            let t = cut.texel * c.w * 2.0;
                            let q = c + *m * (n * (NORMAL_OFFSET * t)).extend(0.0);
                            let fx = (q.x / q.w + 1.0) * 0.5 * w as f32;
                            let fy = (1.0 - q.y / q.w) * 0.5 * h as f32;
                            let (x0, y0) = ((fx - 0.5).floor() - 1.0, (fy - 0.5).floor() - 1.0);
                            x0 >= 0.0
                                && y0 >= 0.0
                                && x0 + 3.0 <= (w - 1) as f32
                                && y0 + 3.0 <= (h - 1) as f32
                        };
                        if !taps(&whole.clip_from_world, size, size) {
                            continue;
                        }
                        checked += 1;
                        assert!(
                            taps(&cut.clip_from_world, cut.width, cut.height),
                            "tan {tan} size {size}: a tap of {p} (n {n}) outside the {}x{} window",
                            cut.width,
                            cut.height
                        );
                    }
                }
            }
        }
        assert!(checked > 100_000, "{checked}");
    }

    /// Maps cut to the receivers' window answer every lookup of a point
    /// the camera sees as the whole grids do, for every kind of map (the
    /// directional light's box, a spot's and a point light's cube faces,
    /// and a wide spot's cube), while holding far fewer texels.
    #[test]
    fn windows_cut_to_the_view_answer_as_the_whole_grids() {
        use crate::camera::{Camera, ProjectionKind};
        use crate::scene::{light_kinds, Light};
        let mut scene = light_kinds::scene();
        scene.lights.push(Light::spot(
            Vec3::new(-1.5, 2.5, 1.5),
            Vec3::new(0.5, -1.0, -0.4),
            70f32.to_radians(),
            1.0,
            Vec3::ONE,
        ));
        let draw = DrawList::from_scene(&scene);
        let bounds = positions_bounds(&draw.positions);
        // A close view of part of the scene, so the receivers are a part
        // of every light's grid.
        let camera = Camera::from_parts(
            bounds.center() + Vec3::new(1.0, 1.0, 2.5),
            bounds.center() + Vec3::new(0.5, -0.3, 0.0),
            Vec3::Y,
            ProjectionKind::Perspective,
            30f32.to_radians(),
            1.5,
            0.1,
            50.0,
        )
        .unwrap();
        let view = camera.clip_from_world();
        let settings = ShadowSettings {
            enabled: true,
            map_size: 256,
            filter: ShadowFilter::Pcf,
        };
        let build = |fit: bool| {
            let plans = plan_with(&draw.lights, 256, Some(&view), &bounds, fit);
            built_plans(&draw, &settings, plans, true)
        };
        let (cut, cut_stats) = build(true);
        let (whole, whole_stats) = build(false);
        assert_eq!(cut_stats.passes, whole_stats.passes);
        assert!(cut_stats.passes >= 9, "{cut_stats:?}");
        assert!(
            cut_stats.texels * 5 < whole_stats.texels * 3,
            "{cut_stats:?} vs {whole_stats:?}"
        );
        // Points of the scene's surfaces inside the camera's view volume.
        let mut rng = Rng(0x2545_f491_4f6c_dd1d);
        let (mut tested, mut differ, mut shadowed) = (0, 0, 0);
        let mut want_rim = false;
        while tested < 20_000 {
            let t = draw.triangles
                [(rng.f() * draw.triangles.len() as f32) as usize % draw.triangles.len()];
            let (a, b) = (rng.f(), rng.f());
            let (a, b) = if a + b > 1.0 {
                (1.0 - a, 1.0 - b)
            } else {
                (a, b)
            };
            let v = t.map(|i| draw.positions[i as usize]);
            let p = v[0] + (v[1] - v[0]) * a + (v[2] - v[0]) * b;
            let c = view * p.extend(1.0);
            if !(c.w > 0.0 && c.x.abs() <= c.w && c.y.abs() <= c.w && c.z.abs() <= c.w) {
                continue;
            }
            // Half the points within 2 % of the view's sides, whose
            // lookups reach the windows' margins.
            let rim = c.x.abs().max(c.y.abs()) > 0.98 * c.w;
            if !rim && want_rim {
                continue;
            }
            want_rim = !want_rim;
            let n0 = (v[1] - v[0]).cross(v[2] - v[0]).normalize_or(Vec3::Y);
            for (li, light) in draw.lights.iter().enumerate() {
                let l = match light.kind {
                    LightKind::Directional { direction } => -direction.normalize(),
                    LightKind::Point { position } | LightKind::Spot { position, .. } => {
                        (position - p).normalize_or(Vec3::Y)
                    }
                };
                let n = if n0.dot(l) < 0.0 { -n0 } else { n0 };
                let (x, y) = (cut.visibility(li, p, n, l), whole.visibility(li, p, n, l));
                tested += 1;
                shadowed += (y < 1.0) as usize;
                // The windows' matrices round differently from the
                // grid's.
                // The weights round differently (by ~10⁻⁷); a comparison
                // exactly at a texel's depth may go the other way: one
                // texel of the footprint, at most 1/9 of the answer.
                if (x - y).abs() > 1e-4 {
                    differ += 1;
                    assert!(
                        (x - y).abs() <= 1.0 / 9.0 + 1e-6,
                        "light {li} at {p}: cut {x} vs whole {y}"
                    );
                }
            }
        }
        // The receivers' extreme points (corners of the view volume within
        // the bounds), where the windows' edges are, with any normal.
        let (mut corners, mut corner_shadowed) = (0, 0);
        for p in receiver_region(&view, &bounds) {
            for _ in 0..64 {
                let n0 =
                    Vec3::new(rng.f() - 0.5, rng.f() - 0.5, rng.f() - 0.5).normalize_or(Vec3::Y);
                for (li, light) in draw.lights.iter().enumerate() {
                    let l = match light.kind {
                        LightKind::Directional { direction } => -direction.normalize(),
                        LightKind::Point { position } | LightKind::Spot { position, .. } => {
                            (position - p).normalize_or(Vec3::Y)
                        }
                    };
                    let n = if n0.dot(l) < 0.0 { -n0 } else { n0 };
                    let (x, y) = (cut.visibility(li, p, n, l), whole.visibility(li, p, n, l));
                    corners += 1;
                    corner_shadowed += (y < 1.0) as usize;
                    assert!(
                        (x - y).abs() <= 1e-4,
                        "light {li} at corner {p} n {n}: cut {x} vs whole {y}"
                    );
                }
            }
        }
        assert!(
            corner_shadowed * 50 > corners,
            "{corner_shadowed} of {corners}"
        );
        assert!(shadowed > tested / 20, "{shadowed} of {tested} shadowed");
        assert!(differ * 1000 <= tested, "{differ} of {tested} differ");
    }

    /// The twin: the eight-lane lookup equals the scalar one bit for bit,
    /// for every kind of map (orthographic, perspective, cube map of a
    /// point light and of a wide spot, cascades), both filters and three
    /// map sizes, on
    /// points on the scene's surfaces (where shadow edges are) and in the
    /// air around it, with random lane masks.
    #[test]
    fn eight_lane_visibility_is_the_scalar_visibility() {
        use crate::scene::{light_kinds, Light};
        let mut scene = light_kinds::scene();
        scene.lights.push(Light::spot(
            Vec3::new(-1.5, 2.5, 1.5),
            Vec3::new(0.5, -1.0, -0.4),
            70f32.to_radians(),
            1.0,
            Vec3::ONE,
        ));
        let draw = DrawList::from_scene(&scene);
        let bounds = draw.positions.iter().fold(Aabb::EMPTY, |mut b, p| {
            b.grow(*p);
            b
        });
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        // Fitted to the whole scene, and to a camera low over the floor
        // looking across it (a deep range of receivers: the directional
        // and narrow spot lights get cascades, and lanes fall on several).
        let low = Mat4::perspective_rh_gl(1.0, 1.6, 0.05, 50.0)
            * Mat4::look_at_rh(
                Vec3::new(0.3, 0.25, 4.0),
                Vec3::new(-0.2, 0.3, -3.0),
                Vec3::Y,
            );
        for (filter, view) in [
            (ShadowFilter::Pcf, None),
            (ShadowFilter::None, None),
            (ShadowFilter::Pcf, Some(&low)),
            (ShadowFilter::None, Some(&low)),
        ] {
            for map_size in [64, 99, 512] {
                let settings = ShadowSettings {
                    enabled: true,
                    map_size,
                    filter,
                };
                let (maps, stats) = built_for(&draw, &settings, view);
                assert_eq!(stats.lights, 4);
                assert!(matches!(maps.lights[3], LightMap::Cube { .. }));
                let cascades = maps
                    .lights
                    .iter()
                    .filter(|l| matches!(l, LightMap::Cascades { maps, .. } if maps.len() > 1))
                    .count();
                assert_eq!(
                    cascades > 0,
                    view.is_some(),
                    "{cascades} lights with cascades"
                );
                // Counts of lit, shadowed and partly lit answers.
                let mut seen = [0usize; 3];
                for _ in 0..4000 {
                    let li = (rng.f() * draw.lights.len() as f32) as usize % draw.lights.len();
                    let mut ps = [Vec3::ZERO; 8];
                    let mut ns = [Vec3::ZERO; 8];
                    let mut ls = [Vec3::ZERO; 8];
                    for k in 0..8 {
                        ps[k] = if rng.f() < 0.8 {
                            let t = draw.triangles[(rng.f() * draw.triangles.len() as f32)
                                as usize
                                % draw.triangles.len()];
                            let (a, b) = (rng.f(), rng.f());
                            let (a, b) = if a + b > 1.0 {
                                (1.0 - a, 1.0 - b)
                            } else {
                                (a, b)
                            };
                            let v = t.map(|i| draw.positions[i as usize]);
                            ns[k] = (v[1] - v[0]).cross(v[2] - v[0]).normalize_or(Vec3::Y);
                            v[0] + (v[1] - v[0]) * a + (v[2] - v[0]) * b
                        } else {
                            ns[k] = Vec3::new(rng.f() - 0.5, rng.f() - 0.5, rng.f() - 0.5)
                                .normalize_or(Vec3::Y);
                            bounds.min
                                + (bounds.max - bounds.min)
                                    * Vec3::new(rng.f(), rng.f(), rng.f())
                                    * 1.2
                                - (bounds.max - bounds.min) * 0.1
                        };
                        ls[k] = match draw.lights[li].kind {
                            LightKind::Directional { direction } => -direction.normalize(),
                            LightKind::Point { position } | LightKind::Spot { position, .. } => {
                                (position - ps[k]).normalize_or(Vec3::Y)
                            }
                        };
                        if ns[k].dot(ls[k]) < 0.0 {
                            ns[k] = -ns[k];
                        }
                    }
                    let (p8, n8, l8) = (
                        V3x8::from_lanes(&ps),
                        V3x8::from_lanes(&ns),
                        V3x8::from_lanes(&ls),
                    );
                    let lit = f32x8::new(std::array::from_fn(|k| {
                        if ns[k].dot(ls[k]) > 0.0 && rng.f() < 0.9 {
                            f32::from_bits(u32::MAX)
                        } else {
                            0.0
                        }
                    }));
                    let got = maps.visibility8(li, p8, n8, l8, lit).to_array();
                    let mask = lit.to_bitmask();
                    for k in 0..8 {
                        if mask & (1 << k) == 0 {
                            assert_eq!(got[k], 1.0, "an unlit lane must answer 1");
                            continue;
                        }
                        let want = maps.visibility(li, ps[k], ns[k], ls[k]);
                        assert_eq!(
                            got[k].to_bits(),
                            want.to_bits(),
                            "light {li} {filter} {map_size}: lane {k} at {} n {}: {} vs scalar {}",
                            ps[k],
                            ns[k],
                            got[k],
                            want
                        );
                        seen[if want == 1.0 {
                            0
                        } else if want == 0.0 {
                            1
                        } else {
                            2
                        }] += 1;
                    }
                }
                // Not vacuous: both lit and shadowed points, and with PCF
                // points on the penumbra.
                assert!(
                    seen[0] > 1000 && seen[1] > 1000,
                    "{filter} {map_size}: {seen:?}"
                );
                if filter == ShadowFilter::Pcf {
                    assert!(seen[2] > 50, "{map_size}: {seen:?}");
                }
            }
        }
    }

    /// The lean depth pass writes what the pipeline's own back end
    /// (`rasterize_tile`, visibility buffer and copy) would, bit for bit,
    /// and counts the same fragments; at a size that is not a multiple of
    /// the tile height.
    #[test]
    fn depth_pass_matches_the_pipelines_back_end() {
        use super::super::rasterize::{rasterize_tile, TileBuffer};
        use super::super::triangle::TriangleAlgorithm;
        let draw = DrawList::from_scene(&crate::scene::light_kinds::scene());
        let b = draw.positions.iter().fold(Aabb::EMPTY, |mut b, p| {
            b.grow(*p);
            b
        });
        let m = orthographic_pass(Vec3::new(0.8, -0.7, -0.35), 200, &b, &b.corners(), false)
            .expect("receivers")
            .clip_from_world;
        let (w, h) = (203u32, 197u32);
        let (mut clip, mut chunks, mut out) = (Vec::new(), Vec::new(), Vec::new());
        let fragments = depth_pass(
            &draw,
            &m,
            w,
            h,
            DepthScratch {
                clip: &mut clip,
                chunks: &mut chunks,
            },
            &mut out,
        );
        let rect = PixelRect {
            x0: 0,
            y0: 0,
            x1: w as i32,
            y1: h as i32,
        };
        let mut want = Vec::new();
        let mut count = 0;
        let mut buf = TileBuffer::default();
        for tile in 0..(h as usize).div_ceil(TILE_ROWS as usize) {
            count += rasterize_tile(
                &chunks,
                tile,
                w as usize,
                rect,
                TriangleAlgorithm::Halfspace,
                &mut buf,
            )
            .fragments;
            let rows = (h as usize - tile * TILE_ROWS as usize).min(TILE_ROWS as usize);
            want.extend_from_slice(&buf.depth[..rows * w as usize]);
        }
        assert_eq!(fragments, count);
        assert!(fragments > 10_000);
        assert_eq!(out.len(), want.len());
        assert!(out
            .iter()
            .zip(&want)
            .all(|(a, b)| a.to_bits() == b.to_bits()));
        assert!(out.iter().any(|d| d.is_finite()) && out.iter().any(|d| d.is_infinite()));
    }

    /// The receiver region against brute force: random points inside both
    /// the view volume and the box lie within the region's extent in every
    /// direction tried (its support function bounds theirs), and every
    /// vertex of the region lies in both; perspective and orthographic
    /// views, from inside and outside the box, and a view that misses it.
    #[test]
    fn receiver_region_is_the_view_volume_within_the_bounds() {
        let bounds = Aabb {
            min: Vec3::new(-4.0, -0.5, -3.0),
            max: Vec3::new(5.0, 2.0, 6.0),
        };
        let views = [
            Mat4::perspective_rh_gl(0.8, 1.6, 0.5, 30.0)
                * Mat4::look_at_rh(Vec3::new(0.0, 1.0, 9.0), Vec3::ZERO, Vec3::Y),
            Mat4::perspective_rh_gl(1.2, 1.0, 0.1, 4.0)
                * Mat4::look_at_rh(Vec3::new(1.0, 0.5, 1.0), Vec3::new(3.0, 0.0, 2.0), Vec3::Y),
            Mat4::orthographic_rh_gl(-2.0, 2.0, -1.0, 1.0, 0.0, 50.0)
                * Mat4::look_at_rh(Vec3::new(10.0, 5.0, 10.0), Vec3::ZERO, Vec3::Y),
        ];
        let mut rng = Rng(12345);
        for (vi, m) in views.iter().enumerate() {
            let region = receiver_region(m, &bounds);
            assert!(region.len() >= 4, "view {vi}");
            for p in &region {
                let c = *m * p.extend(1.0);
                let e = 1e-3 * c.w.abs().max(1.0);
                assert!(c.x.abs() <= c.w + e && c.y.abs() <= c.w + e && c.z.abs() <= c.w + e);
                assert!(p.cmpge(bounds.min - 1e-3).all() && p.cmple(bounds.max + 1e-3).all());
            }
            let dirs: Vec<Vec3> = (0..64)
                .map(|_| Vec3::new(rng.f() - 0.5, rng.f() - 0.5, rng.f() - 0.5).normalize())
                .collect();
            let support = |d: Vec3| region.iter().map(|p| p.dot(d)).fold(f32::MIN, f32::max);
            let mut inside = 0;
            for _ in 0..20000 {
                let p =
                    bounds.min + (bounds.max - bounds.min) * Vec3::new(rng.f(), rng.f(), rng.f());
                let c = *m * p.extend(1.0);
                if c.x.abs() <= c.w && c.y.abs() <= c.w && c.z.abs() <= c.w {
                    inside += 1;
                    for &d in &dirs {
                        assert!(p.dot(d) <= support(d) + 1e-3, "view {vi}: {p} outside");
                    }
                }
            }
            assert!(inside > 20, "view {vi}: {inside}");
        }
        let away = Mat4::perspective_rh_gl(0.5, 1.0, 0.1, 10.0)
            * Mat4::look_at_rh(
                Vec3::new(0.0, 0.0, 20.0),
                Vec3::new(0.0, 0.0, 40.0),
                Vec3::Y,
            );
        assert!(receiver_region(&away, &bounds).is_empty());
    }

    #[test]
    fn cube_faces_cover_every_direction_by_major_axis() {
        assert_eq!(cube_face(Vec3::new(2.0, 1.0, -1.0)), 0);
        assert_eq!(cube_face(Vec3::new(-2.0, 1.0, -1.0)), 1);
        assert_eq!(cube_face(Vec3::new(0.1, 1.0, -0.5)), 2);
        assert_eq!(cube_face(Vec3::new(0.1, -1.0, -0.5)), 3);
        assert_eq!(cube_face(Vec3::new(0.1, 0.2, 0.5)), 4);
        assert_eq!(cube_face(Vec3::new(0.1, 0.2, -0.5)), 5);
    }

    #[test]
    fn settings_validate_the_size() {
        let s = |n| ShadowSettings {
            map_size: n,
            ..ShadowSettings::on()
        };
        assert!(s(2048).validate().is_ok());
        assert!(matches!(s(8).validate(), Err(Error::InvalidParameter(_))));
        assert!(s(AUTO_MAP_SIZE).validate().is_ok());
        assert_eq!(s(AUTO_MAP_SIZE).resolved(1280, 720).map_size, 1280);
        assert_eq!(s(300).resolved(1280, 720).map_size, 300);
        assert!(matches!(s(8192).validate(), Err(Error::Limits(_))));
        assert_eq!("pcf".parse::<ShadowFilter>(), Ok(ShadowFilter::Pcf));
        assert_eq!("none".parse::<ShadowFilter>(), Ok(ShadowFilter::None));
        assert!("soft".parse::<ShadowFilter>().is_err());
        assert_eq!("auto".parse::<MapSize>(), Ok(MapSize::Auto));
        assert_eq!("300".parse::<MapSize>(), Ok(MapSize::Texels(300)));
        assert!("-4".parse::<MapSize>().is_err() && "big".parse::<MapSize>().is_err());
        assert_eq!(MapSize::Auto.resolve(1280, 720), 1280);
        assert_eq!(MapSize::Auto.resolve(1100, 1001), 1152);
        assert_eq!(MapSize::Auto.resolve(240, 135), AUTO_MIN_MAP_SIZE);
        assert_eq!(MapSize::Auto.resolve(20000, 100), MAX_MAP_SIZE);
        assert_eq!(MapSize::Texels(300).resolve(1280, 720), 300);
    }
}
