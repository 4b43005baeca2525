//! Shadow maps (notes: "Shadows", "2-Pass Z-buffer Shadow"): the scene's
//! depth seen from each light, and the shadow term `S_i` looked up in it.
//!
//! Produced by [`ShadowMaps::build`] from the draw list, with the
//! rasterizer's own front end (`setup::setup`) and back end
//! (`rasterize::rasterize_tile_with`) run as a depth-only pass per map, in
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
//!
//! The parts, lowest first: `settings` (settings, limits, counters),
//! `depth_map` (a map's storage, bias and PCF), `fit` (the receivers and
//! the window of a light's grid they need), `frusta` (one pass's view and
//! projection), `layout` (a light's single map, cube or cascades),
//! `cascade` (the slices of a directional light's shadow), `plan` (the
//! passes of every light for a frame), `casters` (which objects and
//! triangles cast, and how), `pass` (the depth-only pass); this module
//! builds the maps and answers the lookups.

mod cascade;
mod casters;
mod depth_map;
mod fit;
mod frusta;
mod layout;
mod pass;
mod plan;
mod settings;
#[cfg(test)]
mod tests;

use std::time::Instant;

use glam::{Mat4, Vec3};
use wide::f32x8;

use crate::error::{Error, Result};
use crate::geometry::Aabb;
use crate::scene::DrawList;
use crate::shade::lanes::V3x8;
use cascade::cascade_of;
use casters::{pass_modes, solids, Masks};
use depth_map::{DepthMap, CONSTANT_BIAS, MAX_SLOPE, NORMAL_OFFSET, SLOPE_BIAS};
use frusta::PassSpec;
use layout::{cube_face, LightMap, Plan};
use pass::{depth_pass_ranged, PassTriangles};
use plan::plan;

pub use cascade::{CASCADE_RATIO, MAX_CASCADES};
pub use casters::{cull_casters, draw_bounds, shadow_casters, CasterSet, CasterStats, Casters};
pub use fit::receiver_region;
pub use pass::{depth_pass, DepthScratch};
pub(crate) use plan::positions_bounds;
pub use plan::{pass_frusta, SPOT_CUBE_ANGLE};
pub use settings::{
    auto_map_size, MapSize, ShadowFilter, ShadowSettings, ShadowStats, AUTO_MAP_SIZE,
    AUTO_MIN_MAP_SIZE, DEFAULT_MAP_SIZE, MAX_MAP_SIZE, MIN_MAP_SIZE,
};

/// The shadow maps of every light of a draw list, and how to sample them.
#[derive(Clone, Debug, Default)]
pub struct ShadowMaps {
    lights: Vec<LightMap>,
    filter: ShadowFilter,
}

impl ShadowMaps {
    /// No maps: every light unshadowed.
    pub fn new() -> Self {
        Self::default()
    }

    /// Bytes of the maps (approximately).
    pub fn memory_bytes(&self) -> usize {
        self.lights
            .iter()
            .flat_map(|l| l.all())
            .map(|m| {
                m.depth.capacity() * std::mem::size_of::<f32>()
                    + m.ranges.capacity() * std::mem::size_of::<[f32; 2]>()
            })
            .sum()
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
