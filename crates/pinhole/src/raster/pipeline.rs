//! The rasterization pipeline, end to end, and its fragment shading pass.
//!
//! Consumes a draw list and a view; produces a frame buffer. The stages run
//! in order, each in parallel: vertex stage (`setup::transform_vertices`),
//! front end (`setup::setup`: clip, cull, divide, viewport, snap, bin),
//! back end per tile (`rasterize::rasterize_tile_with`: coverage and z-buffer),
//! then shading of each tile's visible pixels with the one illumination
//! module (`shade::illumination`).

use std::ops::{Add, Sub};

use glam::{Vec2, Vec3, Vec4};
use rayon::prelude::*;

use super::interpolate::Weights;
use super::msaa::{rasterize_tile_msaa, MsaaBuffer, PixelSplit};
use super::rasterize::{fragment, rasterize_tile_with, FragmentId, RasterStats, TileBuffer};
use super::settings::{RasterSettings, RasterView, VIEWPORT_REACH};
use super::setup::{setup, transform_vertices, Chunk, WindowMap, TILE_ROWS};
use super::shadow::{DepthScratch, ShadowMaps, ShadowSettings, ShadowStats};
use super::stats::RenderStats;
use super::triangle::{PixelRect, TriangleAlgorithm};
use super::visibility::{self, BspScene};
use super::CullMode;
use crate::camera::Viewport;
use crate::color::srgb_to_linear;
use crate::error::{Error, Result};
use crate::frame::FrameBuffer;
use crate::scene::{DrawList, UvFootprint};
use crate::shade::lanes::{illuminate8_shadowed, Materials8, V3x8};
use crate::shade::{illuminate, ShadingMode, SurfacePoint};

/// A rasterizer that keeps its buffers between frames.
#[derive(Default)]
pub struct Rasterizer {
    clip: Vec<Vec4>,
    chunks: Vec<Chunk>,
    vertex_color: Vec<Vec3>,
    vertex_color_back: Vec<Vec3>,
    /// When set (one entry per pixel), each tile also records its visible
    /// source triangles here (`raster::aov`, the auxiliary outputs); every
    /// entry is written, so a reused array needs no clearing.
    pub(crate) capture: Option<Vec<u32>>,
    /// The last frame's capture array, kept for the next.
    pub(crate) capture_spare: Option<Vec<u32>>,
    /// When set, frames compute the view depth (in the same lanes and
    /// order as the shading does, so the same bits) but no colour: the
    /// colour buffer then holds no meaningful image (the render facade's
    /// depth-and-AOV frames).
    pub(crate) depth_only: bool,
    transparent_chunks: Vec<Chunk>,
    shadow: ShadowSettings,
    shadow_maps: ShadowMaps,
    /// The bounds the shadow maps are fitted to, when the casters are a
    /// culled part of the scene (`raster::shadow::casters`); else their own.
    shadow_bounds: Option<crate::geometry::Aabb>,
    /// The environment probes of reflecting and refracting objects
    /// (`raster::probe`), when set.
    probes: Option<std::sync::Arc<super::probe::Probes>>,
}

impl Rasterizer {
    /// A rasterizer with empty buffers.
    pub fn new() -> Self {
        Self::default()
    }

    /// Sets the shadow settings of the frames to come (off until set).
    /// Errors for a map size out of range.
    pub fn set_shadows(&mut self, shadows: ShadowSettings) -> Result<()> {
        shadows.validate()?;
        self.shadow = shadows;
        Ok(())
    }

    /// Fits the shadow maps of the frames to come to `bounds` instead of
    /// the casters' own bounds: set it to the whole scene's bounds when the
    /// casters are only the part of it that can reach a map (see
    /// `raster::shadow::casters`), and the maps are the whole scene's. `None` (the
    /// default) fits to the casters. The maps are fitted to the union of
    /// `bounds` and both draw lists' own, so bounds that do not hold a
    /// frame's geometry (left from another scene) cost texels, not
    /// shadows.
    pub fn set_shadow_bounds(&mut self, bounds: Option<crate::geometry::Aabb>) {
        self.shadow_bounds = bounds;
    }

    /// Bytes of the buffers it keeps between frames (capacities of the
    /// vertex and bin arrays and the shadow maps, approximately).
    pub fn memory_bytes(&self) -> usize {
        use std::mem::size_of;
        self.clip.capacity() * size_of::<Vec4>()
            + (self.chunks.capacity() + self.transparent_chunks.capacity()) * size_of::<Chunk>()
            + (self.vertex_color.capacity() + self.vertex_color_back.capacity()) * size_of::<Vec3>()
            + self.shadow_maps.memory_bytes()
    }

    /// Sets the environment probes of the frames to come (`raster::probe`:
    /// mirrors and glass in Phong shading); none by default.
    pub fn set_probes(&mut self, probes: Option<std::sync::Arc<super::probe::Probes>>) {
        self.probes = probes;
    }

    /// The shadow settings.
    pub fn shadows(&self) -> ShadowSettings {
        self.shadow
    }

    /// Renders `draw` as seen by `view` into `fb` (every pixel is written;
    /// no clear is needed). `progress` is called with (tiles done, tiles) as
    /// tiles finish, from worker threads. Errors only for a viewport that is
    /// not finite, empty, or reaches beyond [`VIEWPORT_REACH`].
    pub fn render(
        &mut self,
        draw: &DrawList,
        view: &RasterView,
        settings: &RasterSettings,
        fb: &mut FrameBuffer,
        progress: Option<&(dyn Fn(usize, usize) + Sync)>,
    ) -> Result<RenderStats> {
        self.render_with(draw, draw, None, view, settings, fb, progress)
    }

    /// [`Rasterizer::render`] with BSP trees built beforehand (once per
    /// scene, by [`BspScene::build`]), used when `settings.visibility` is
    /// `Bsp`: a redraw from a new viewpoint then costs one traversal.
    pub fn render_bsp(
        &mut self,
        draw: &DrawList,
        bsp: &BspScene,
        view: &RasterView,
        settings: &RasterSettings,
        fb: &mut FrameBuffer,
        progress: Option<&(dyn Fn(usize, usize) + Sync)>,
    ) -> Result<RenderStats> {
        self.render_with(draw, draw, Some(bsp), view, settings, fb, progress)
    }

    /// [`render`](Self::render) with the shadow maps drawn from `casters`
    /// instead of `draw`: a draw list culled to the camera's view has lost
    /// the casters outside it, whose shadows still fall inside. `casters`
    /// must hold the same lights as `draw`.
    pub fn render_with_casters(
        &mut self,
        draw: &DrawList,
        casters: &DrawList,
        view: &RasterView,
        settings: &RasterSettings,
        fb: &mut FrameBuffer,
        progress: Option<&(dyn Fn(usize, usize) + Sync)>,
    ) -> Result<RenderStats> {
        self.render_with(draw, casters, None, view, settings, fb, progress)
    }

    /// [`render_with_casters`](Self::render_with_casters) with the BSP
    /// trees of `draw` built beforehand when given (as
    /// [`render_bsp`](Self::render_bsp)): the render facade's call.
    #[allow(clippy::too_many_arguments)]
    pub fn render_with(
        &mut self,
        draw: &DrawList,
        casters: &DrawList,
        bsp: Option<&BspScene>,
        view: &RasterView,
        settings: &RasterSettings,
        fb: &mut FrameBuffer,
        progress: Option<&(dyn Fn(usize, usize) + Sync)>,
    ) -> Result<RenderStats> {
        let (width, height) = (fb.width as usize, fb.height as usize);
        let tiles = height.div_ceil(TILE_ROWS as usize);
        let vp = settings
            .viewport
            .unwrap_or(Viewport::full(fb.width, fb.height));
        vp.validate()?;
        let reach = |v: f32| v.abs() <= VIEWPORT_REACH;
        if !(reach(vp.x) && reach(vp.y) && reach(vp.x + vp.width) && reach(vp.y + vp.height)) {
            return Err(Error::Limits(format!(
                "viewport ({}, {}, {}, {}) reaches beyond ±{VIEWPORT_REACH} pixels",
                vp.x, vp.y, vp.width, vp.height
            )));
        }
        if let Some(s) = &settings.scissor {
            s.validate(fb.width, fb.height)?;
        }
        let samples = super::msaa::samples(settings.msaa)?;
        if samples > 1 && settings.visibility != super::Visibility::ZBuffer && !settings.wireframe {
            return Err(Error::Setting {
                name: "msaa",
                message: format!(
                    "{samples} samples need visibility zbuffer (got {})",
                    settings.visibility
                ),
            });
        }
        // The pixels whose centres lie inside the viewport, within the image.
        let edge = |v: f32, max: usize| ((v - 0.5).ceil().max(0.0) as i32).min(max as i32);
        let mut map = WindowMap {
            x: vp.x,
            y: vp.y,
            width: vp.width,
            height: vp.height,
            clip: PixelRect {
                x0: edge(vp.x, width),
                y0: edge(vp.y, height),
                x1: edge(vp.x + vp.width, width),
                y1: edge(vp.y + vp.height, height),
            },
            tiles,
            reach: super::msaa::reach(samples),
        };
        if let Some(s) = &settings.scissor {
            // Scissoring: the rectangle every bounding box and tile is cut to.
            map.clip = s.intersect(map.clip);
        }
        // The first pass of the notes' 2-pass z-buffer shadow: a depth map
        // per light, for the modes that evaluate the equation per pixel.
        let shadowed = self.shadow.enabled
            && !settings.wireframe
            && matches!(settings.shading, ShadingMode::Phong | ShadingMode::Flat);
        let shadow_stats = if shadowed {
            let settings = self.shadow.resolved(fb.width, fb.height);
            let scratch = DepthScratch {
                clip: &mut self.clip,
                chunks: &mut self.chunks,
            };
            let view = Some(&view.clip_from_world);
            match &self.shadow_bounds {
                // With both lists inside the given bounds (as
                // `raster::shadow::casters` makes them) the union is those bounds;
                // bounds left from another scene cannot lose a caster.
                Some(b) => {
                    let b = b
                        .union(&super::shadow::positions_bounds(&casters.positions))
                        .union(&super::shadow::positions_bounds(&draw.positions));
                    self.shadow_maps
                        .build_fitted(casters, &settings, view, &b, scratch)?
                }
                None => self
                    .shadow_maps
                    .build_for_view(casters, &settings, view, scratch)?,
            }
        } else {
            ShadowStats::default()
        };
        transform_vertices(&draw.positions, &view.clip_from_world, &mut self.clip);
        if settings.wireframe {
            let mut stats =
                super::lines::wireframe::draw(draw, view, settings, &self.clip, &map, fb);
            let ids = self.capture.as_deref_mut();
            stats.primitives = draw_primitives(draw, view, settings, &map, fb, ids);
            return Ok(stats);
        }
        // Visible-surface ordering and transparency: when either is in play,
        // the opaque pass draws a list of pieces and the transparent pieces
        // are composited after it (raster::visibility, raster::transparency).
        let passes = visibility::plan(
            draw,
            view,
            settings.visibility,
            settings.cull,
            settings.shading,
            &map,
            &self.clip,
            bsp,
        )?;
        let opaque = passes.opaque.as_ref();
        let setup_stats = setup(
            opaque.map_or(&draw.triangles[..], |p| &p.triangles),
            &self.clip,
            &map,
            settings.cull,
            &mut self.chunks,
        );
        if let Some(t) = &passes.transparent {
            setup(
                &t.triangles,
                &self.clip,
                &map,
                settings.cull,
                &mut self.transparent_chunks,
            );
        }
        if settings.shading == ShadingMode::Gouraud && !self.depth_only {
            self.light_vertices(draw, view, settings.cull != CullMode::Back);
        }
        let shader = Shader {
            depth_only: self.depth_only,
            draw,
            view,
            mode: settings.shading,
            chunks: &self.chunks,
            sources: opaque.map(|p| &p.order.sources[..]),
            vertex_color: &self.vertex_color,
            vertex_color_back: &self.vertex_color_back,
            shadows: shadowed.then_some(&self.shadow_maps),
            probes: self.probes.as_deref(),
            background: super::background::BackgroundRays::new(
                &view.clip_from_world,
                vp,
                settings.scissor,
            ),
        };
        let composer = passes
            .transparent
            .as_ref()
            .filter(|_| !self.depth_only)
            .map(|t| {
                (
                    t,
                    Shader {
                        chunks: &self.transparent_chunks,
                        sources: Some(&t.order.sources[..]),
                        ..shader
                    },
                )
            });
        let done = std::sync::atomic::AtomicUsize::new(0);
        let band = width * TILE_ROWS as usize;
        let mut capture = self.capture.take();
        let capture_bands = crate::frame::aux::chunks_or_empty(
            capture.as_deref_mut().unwrap_or_default(),
            band,
            fb.color.len().div_ceil(band),
        );
        let (raster, shaded, composited) = fb
            .color
            .par_chunks_mut(band)
            .zip(fb.depth.par_chunks_mut(band))
            .zip(capture_bands.into_par_iter())
            .enumerate()
            .map_init(
                <(TileBuffer, MsaaBuffer)>::default,
                |(one, multi), (tile, ((color, depth), visible))| {
                    let (rs, shaded, buf) = if samples > 1 {
                        let rs = rasterize_tile_msaa(
                            &self.chunks,
                            tile,
                            width,
                            map.clip,
                            samples,
                            multi,
                        );
                        let shaded = shader.shade_tile_msaa(tile, width, multi, color, depth);
                        (rs, shaded, &multi.pixel)
                    } else {
                        let rs = rasterize_tile_with(
                            &self.chunks,
                            tile,
                            width,
                            map.clip,
                            settings.triangle_algorithm,
                            passes.test,
                            opaque.map(|p| &p.filter),
                            one,
                        );
                        let shaded = shader.shade_tile(tile, width, one, color, depth);
                        (rs, shaded, &*one)
                    };
                    if !visible.is_empty() {
                        super::aov::capture_tile(visible, &self.chunks, &buf.id);
                    }
                    let composited = composer.as_ref().map_or(0, |(t, s)| {
                        s.composite_tile(
                            t,
                            tile,
                            width,
                            map.clip,
                            settings.triangle_algorithm,
                            buf,
                            color,
                        )
                    });
                    if let Some(p) = progress {
                        p(
                            done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1,
                            tiles,
                        );
                    }
                    (rs, shaded, composited)
                },
            )
            .reduce(
                || (RasterStats::default(), 0, 0),
                |a, b| (a.0 + b.0, a.1 + b.1, a.2 + b.2),
            );
        self.capture = capture;
        let ids = self.capture.as_deref_mut();
        let primitives = draw_primitives(draw, view, settings, &map, fb, ids);
        if settings.shading == ShadingMode::Depth {
            crate::frame::depth_to_grey(fb);
        }
        Ok(RenderStats {
            setup: setup_stats,
            raster,
            shaded,
            visibility: passes.stats,
            composited,
            shadow: shadow_stats,
            primitives,
        })
    }

    /// Gouraud shading's per-vertex pass: the illumination equation at every
    /// vertex with its own material; with `back_too`, also with the normal
    /// reversed, for back faces drawn when culling is not `Back` (a back face
    /// is lit from its own side).
    fn light_vertices(&mut self, draw: &DrawList, view: &RasterView, back_too: bool) {
        let light = |i: usize, sign: f32| {
            let p = draw.positions[i];
            let m = &draw.materials[draw.vertex_material[i] as usize];
            let s = SurfacePoint {
                position: p,
                normal: draw.normals[i] * sign,
                to_eye: to_eye(view, p),
            };
            illuminate(m, draw.ambient, &draw.lights, &s, |_, _, _| 1.0)
                + draw.environment_diffuse(m, s.normal)
        };
        let n = draw.positions.len();
        self.vertex_color.clear();
        self.vertex_color.par_extend(
            (0..n)
                .into_par_iter()
                .with_min_len(1024)
                .map(|i| light(i, 1.0)),
        );
        self.vertex_color_back.clear();
        if back_too {
            self.vertex_color_back.par_extend(
                (0..n)
                    .into_par_iter()
                    .with_min_len(1024)
                    .map(|i| light(i, -1.0)),
            );
        }
    }
}

/// Draws the points and lines over the finished triangles, recording the
/// pixels they win in the capture buffer `ids` when there is one.
fn draw_primitives(
    draw: &DrawList,
    view: &RasterView,
    settings: &RasterSettings,
    map: &WindowMap,
    fb: &mut FrameBuffer,
    ids: Option<&mut [u32]>,
) -> super::lines::overlay::PrimitiveStats {
    let window = super::lines::overlay::Window::from_map(map);
    super::lines::overlay::draw(
        &draw.primitives,
        view,
        settings.line_algorithm,
        &window,
        fb,
        ids,
    )
}

#[inline]
fn to_eye(view: &RasterView, p: Vec3) -> Vec3 {
    if view.perspective {
        (view.eye - p).normalize_or(view.backward)
    } else {
        view.backward
    }
}

/// The fragment stage: shades the visible pixel of each tile position.
#[derive(Clone, Copy)]
struct Shader<'a> {
    draw: &'a DrawList,
    view: &'a RasterView,
    mode: ShadingMode,
    chunks: &'a [Chunk],
    /// When setup ran on a list of pieces: the source triangle of each
    /// (setup's `source` is then the piece's index).
    sources: Option<&'a [u32]>,
    vertex_color: &'a [Vec3],
    vertex_color_back: &'a [Vec3],
    /// The shadow maps, when shadows are on.
    shadows: Option<&'a ShadowMaps>,
    /// The environment probes (mirrors and glass), when set.
    probes: Option<&'a super::probe::Probes>,
    /// Depth only, no colour (`Rasterizer::depth_only`).
    depth_only: bool,
    /// The environment behind uncovered pixels (`raster::background`).
    background: super::background::BackgroundRays,
}

impl Shader<'_> {
    /// The transparent pass of one tile: composites `pass`'s fragments in
    /// front of the opaque depth over the tile's shaded colours.
    #[allow(clippy::too_many_arguments)]
    fn composite_tile(
        &self,
        pass: &visibility::ListPass,
        tile: usize,
        width: usize,
        clip: PixelRect,
        algorithm: TriangleAlgorithm,
        buf: &TileBuffer,
        color: &mut [Vec3],
    ) -> u64 {
        let mut cached: Option<(FragmentId, Interpolant)> = None;
        super::transparency::composite_tile(
            self.chunks,
            &pass.filter,
            tile,
            width,
            clip,
            algorithm,
            &buf.depth,
            color,
            |id, x, y| {
                let it = match &cached {
                    Some((cid, it)) if *cid == id => it,
                    _ => &cached.insert((id, self.interpolant(id))).1,
                };
                let b = it.at(x, y);
                let p = it.p[0] * b.x + it.p[1] * b.y + it.p[2] * b.z;
                let material = &self.draw.materials[it.material as usize];
                let uv = it.textured.then(|| it.uv_footprint(x, y));
                let texel_alpha = uv.as_ref().map_or(1.0, |at| material.diffuse_texel(at).w);
                (
                    self.shade(it, b, p, uv),
                    crate::scene::material::fragment_alpha(material, texel_alpha),
                )
            },
        )
    }

    fn shade_tile(
        &self,
        tile: usize,
        width: usize,
        buf: &TileBuffer,
        color: &mut [Vec3],
        depth: &mut [f32],
    ) -> u64 {
        let y0 = tile * TILE_ROWS as usize;
        let mut shaded = 0;
        let rows = color.len() / width;
        // Neighbouring pixels mostly show the same triangle: its interpolation
        // set-up is made once and reused while the id repeats.
        let mut cached: Option<(FragmentId, Interpolant)> = None;
        let mut batch = PhongBatch::default();
        for r in 0..rows {
            let span = r * width..(r + 1) * width;
            let (ids, colors, depths) = (
                &buf.id[span.clone()],
                &mut color[span.clone()],
                &mut depth[span],
            );
            for x in 0..width {
                let Some(id) = fragment(ids[x]) else {
                    colors[x] = self.background.colour(self.draw, x, y0 + r);
                    depths[x] = f32::INFINITY;
                    continue;
                };
                shaded += 1;
                self.shade_pixel(
                    &mut cached,
                    &mut batch,
                    x,
                    y0 + r,
                    id,
                    Share::Whole,
                    colors,
                    depths,
                );
            }
            self.flush(&mut batch, colors, depths);
        }
        shaded
    }

    /// [`shade_tile`](Self::shade_tile) over a multisampled tile: each
    /// pixel's distinct triangles shaded once at its centre and weighted
    /// by their samples, the background by its own (`raster::msaa`).
    fn shade_tile_msaa(
        &self,
        tile: usize,
        width: usize,
        buf: &MsaaBuffer,
        color: &mut [Vec3],
        depth: &mut [f32],
    ) -> u64 {
        let y0 = tile * TILE_ROWS as usize;
        let s = buf.samples;
        let mut shaded = 0;
        let rows = color.len() / width;
        let mut cached: Option<(FragmentId, Interpolant)> = None;
        let mut batch = PhongBatch::default();
        let weight = 1.0 / s as f32;
        for r in 0..rows {
            let span = r * width..(r + 1) * width;
            let (colors, depths) = (&mut color[span.clone()], &mut depth[span]);
            for x in 0..width {
                let at = ((r * width) + x) * s;
                let ids = &buf.id[at..at + s];
                let first = ids[0];
                if ids.iter().all(|&v| v == first) {
                    // One triangle (or none) under every sample: as without MSAA.
                    match fragment(first) {
                        None => {
                            colors[x] = self.background.colour(self.draw, x, y0 + r);
                            depths[x] = f32::INFINITY;
                        }
                        Some(id) => {
                            shaded += 1;
                            self.shade_pixel(
                                &mut cached,
                                &mut batch,
                                x,
                                y0 + r,
                                id,
                                Share::Whole,
                                colors,
                                depths,
                            );
                        }
                    }
                    continue;
                }
                let split = PixelSplit::of(ids, &buf.depth[at..at + s], buf.samples as u32);
                colors[x] = Vec3::ZERO;
                for k in 0..split.len {
                    let w = split.counts[k] as f32 * weight;
                    match fragment(split.ids[k]) {
                        None => {
                            colors[x] += self.background.colour(self.draw, x, y0 + r) * w;
                        }
                        Some(id) => {
                            shaded += 1;
                            let share = Share::Part {
                                weight: w,
                                depth: k == split.nearest,
                                at: split.centroid(k),
                            };
                            self.shade_pixel(
                                &mut cached,
                                &mut batch,
                                x,
                                y0 + r,
                                id,
                                share,
                                colors,
                                depths,
                            );
                        }
                    }
                }
            }
            self.flush(&mut batch, colors, depths);
        }
        shaded
    }

    /// Shades visible triangle `id` at the centre of pixel `x` of row `y`
    /// (`colors` and `depths` being that row), or queues it in `batch` for
    /// the eight Phong lanes; `share` says how it enters the pixel.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn shade_pixel(
        &self,
        cached: &mut Option<(FragmentId, Interpolant)>,
        batch: &mut PhongBatch,
        x: usize,
        y: usize,
        id: FragmentId,
        share: Share,
        colors: &mut [Vec3],
        depths: &mut [f32],
    ) {
        if self.depth_only && !share.writes_depth() {
            return;
        }
        if !matches!(cached, Some((cid, _)) if *cid == id) {
            *cached = Some((id, self.interpolant(id)));
        }
        let it = &cached.as_ref().expect("just set").1;
        if self.mode == ShadingMode::Phong && !it.textured && !it.scalar {
            // Phong shading goes eight pixels at a time, the divide and
            // the interpolation included (textured materials take the
            // scalar path below).
            let q = match share {
                Share::Whole => it.weights.q(x, y),
                Share::Part { at, .. } => it.weights.q_off(x, y, at),
            };
            batch.push(x, q, it, share);
            if batch.len == 8 {
                self.flush(batch, colors, depths);
            }
            return;
        }
        let (b, uv) = match share {
            Share::Whole => (it.at(x, y), it.textured.then(|| it.uv_footprint(x, y))),
            Share::Part { at, .. } => (
                it.at_off(x, y, at),
                it.textured.then(|| {
                    it.weights
                        .uv_footprint_of(&it.uv, it.weights.q_off(x, y, at))
                }),
            ),
        };
        let p = it.p[0] * b.x + it.p[1] * b.y + it.p[2] * b.z;
        if share.writes_depth() {
            // View depth: the distance from the eye plane along the view axis.
            depths[x] = -self.view.view_from_world.row(2).dot(p.extend(1.0));
        }
        if self.depth_only {
            return;
        }
        share.put(&mut colors[x], self.shade(it, b, p, uv));
    }

    /// The interpolated normal before normalisation, facing the viewer's
    /// side of the triangle: a back face seen with culling off is lit from
    /// its own side.
    #[inline]
    fn raw_normal_at(&self, it: &Interpolant, b: Vec3) -> Vec3 {
        it.n[0] * b.x + it.n[1] * b.y + it.n[2] * b.z
    }

    /// The interpolated unit normal (+z where it vanishes).
    #[inline]
    fn normal_at(&self, it: &Interpolant, b: Vec3) -> Vec3 {
        self.raw_normal_at(it, b).normalize_or(Vec3::Z)
    }

    /// Shades the batch's pixels with the eight-lane twin of the
    /// illumination equation and writes colour and view depth to the row;
    /// unused lanes repeat lane 0 and are not written.
    fn flush(&self, batch: &mut PhongBatch, colors: &mut [Vec3], depths: &mut [f32]) {
        let n = batch.len;
        if n == 0 {
            return;
        }
        for i in n..8 {
            batch.q[i] = batch.q[0];
            batch.p[i] = batch.p[0];
            batch.n[i] = batch.n[0];
            batch.material[i] = batch.material[0];
        }
        let draw = self.draw;
        // Perspective-correct weights b = q / Σq, then world position and
        // normal from the source vertices.
        let q = V3x8::from_lanes(&batch.q);
        let inv = wide::f32x8::ONE / (q.x + q.y + q.z);
        let b = q.scale(inv);
        let corner =
            |k: usize, of: &[[Vec3; 3]; 8]| V3x8::from_lanes(&std::array::from_fn(|i| of[i][k]));
        let p = corner(0, &batch.p)
            .scale(b.x)
            .add(corner(1, &batch.p).scale(b.y))
            .add(corner(2, &batch.p).scale(b.z));
        let row = self.view.view_from_world.row(2);
        let depth = -(V3x8::splat(row.truncate()).dot(p) + wide::f32x8::splat(row.w));
        if self.depth_only {
            let d = depth.to_array();
            for i in 0..n {
                if batch.share[i].writes_depth() {
                    depths[batch.x[i]] = d[i];
                }
            }
            batch.len = 0;
            return;
        }
        let raw_n = corner(0, &batch.n)
            .scale(b.x)
            .add(corner(1, &batch.n).scale(b.y))
            .add(corner(2, &batch.n).scale(b.z));
        let (nrm, len) = raw_n.normalize_with_length();
        // As the scalar path: a vanishing normal becomes +z.
        let nrm = V3x8::select(len.simd_gt(wide::f32x8::ZERO), nrm, V3x8::splat(Vec3::Z));
        let v = if self.view.perspective {
            V3x8::splat(self.view.eye).sub(p).normalize_with_length().0
        } else {
            V3x8::splat(self.view.backward)
        };
        let m = if batch.material.iter().all(|&k| k == batch.material[0]) {
            Materials8::splat(&draw.materials[batch.material[0] as usize])
        } else {
            Materials8::gather(batch.material.map(|k| &draw.materials[k as usize]))
        };
        let c = match self.shadows {
            None => illuminate8_shadowed(&m, draw.ambient, &draw.lights, p, nrm, v, |_, _, _| {
                wide::f32x8::ONE
            }),
            Some(maps) => {
                // S_i per lit lane, from the maps in eight lanes (only the
                // texel fetches go lane by lane); unused lanes are masked.
                let used = wide::f32x8::new(std::array::from_fn(|k| {
                    if k < n {
                        f32::from_bits(u32::MAX)
                    } else {
                        0.0
                    }
                }));
                let shadow = |i: usize, lit: wide::f32x8, l: V3x8| {
                    maps.visibility8(i, p, nrm, l, lit & used)
                };
                illuminate8_shadowed(&m, draw.ambient, &draw.lights, p, nrm, v, shadow)
            }
        };
        let d = depth.to_array();
        for i in 0..n {
            // The environment's diffuse light, lane by lane.
            let env = match &draw.environment {
                Some(_) => draw
                    .environment_diffuse(&draw.materials[batch.material[i] as usize], nrm.lane(i)),
                None => Vec3::ZERO,
            };
            batch.share[i].put(&mut colors[batch.x[i]], c.lane(i) + env);
            if batch.share[i].writes_depth() {
                depths[batch.x[i]] = d[i];
            }
        }
        batch.len = 0;
    }

    /// The per-triangle part of fragment shading for setup triangle `id`.
    /// Always inlined: built in place in its caller's cache, the large
    /// value is not copied (two callers made the compiler stop inlining it,
    /// and the copies cost 15 % of an opaque frame).
    #[inline(always)]
    fn interpolant(&self, id: FragmentId) -> Interpolant {
        let chunk = &self.chunks[(id >> 16) as usize];
        let t = &chunk.triangles[(id & 0xffff) as usize];
        let source = self.sources.map_or(t.source, |s| s[t.source as usize]) as usize;
        let tri = self.draw.triangles[source];
        Interpolant {
            weights: Weights::of(chunk, t),
            tri,
            p: tri.map(|v| self.draw.positions[v as usize]),
            n: {
                let s = if t.back_facing { -1.0 } else { 1.0 };
                tri.map(|v| self.draw.normals[v as usize] * s)
            },
            material: self.draw.triangle_material[source],
            uv: tri.map(|v| self.draw.uvs[v as usize]),
            // Tangents only where a normal map will read them.
            t: match self.draw.materials[self.draw.triangle_material[source] as usize].normal_map {
                Some(_) if !self.draw.tangents.is_empty() => {
                    tri.map(|v| self.draw.tangents[v as usize])
                }
                _ => [Vec4::ZERO; 3],
            },
            textured: self.draw.materials[self.draw.triangle_material[source] as usize]
                .has_textures(),
            scalar: {
                let m = &self.draw.materials[self.draw.triangle_material[source] as usize];
                // Depth-only frames have no probes but take the path a
                // colour frame's probes would (the two paths' depths are
                // an ulp apart).
                m.lighting != crate::scene::Lighting::Lit
                    || ((self.probes.is_some()
                        || self.depth_only
                        || self.draw.environment.is_some())
                        && m.is_specular_transport())
            },
            object: self
                .draw
                .triangle_object
                .get(source)
                .copied()
                .unwrap_or(u32::MAX),
            back_facing: t.back_facing,
            flat: std::cell::OnceCell::new(),
        }
    }

    #[inline]
    fn shade(&self, it: &Interpolant, b: Vec3, p: Vec3, uv: Option<UvFootprint>) -> Vec3 {
        let draw = self.draw;
        let material = &draw.materials[it.material as usize];
        let c = self.shade_material(it, b, p, material, uv.as_ref());
        match (uv, self.mode) {
            // Gouraud and flat colours are lit without the texture and
            // modulated by it per pixel (OpenGL's GL_MODULATE); Phong and
            // unlit read the textured coefficients themselves.
            (Some(at), ShadingMode::Gouraud | ShadingMode::Flat) => {
                c * material.diffuse_texel(&at).truncate()
            }
            _ => c,
        }
    }

    #[inline]
    fn shade_material(
        &self,
        it: &Interpolant,
        b: Vec3,
        p: Vec3,
        material: &crate::scene::Material,
        uv: Option<&UvFootprint>,
    ) -> Vec3 {
        let draw = self.draw;
        let normal = || self.normal_at(it, b);
        // Normal mapping (Phong): the equation lights the perturbed normal;
        // the shadow lookup's bias keeps the interpolated one.
        let mapped = |n: Vec3| match uv {
            Some(at) if material.normal_map.is_some() => {
                // Perspective-correct like the normal: the same weights.
                let t = it.t[0] * b.x + it.t[1] * b.y + it.t[2] * b.z;
                let s = if it.back_facing { -1.0 } else { 1.0 };
                material.mapped_normal(at, n * s, t) * s
            }
            _ => n,
        };
        let textured;
        let material = match uv {
            Some(at) if matches!(self.mode, ShadingMode::Phong | ShadingMode::Unlit) => {
                textured = material.textured(at);
                &textured
            }
            _ => material,
        };
        match self.mode {
            ShadingMode::Phong => {
                let n = normal();
                let s = SurfacePoint {
                    position: p,
                    normal: mapped(n),
                    to_eye: to_eye(self.view, p),
                };
                let shadow = |i, l, _| self.shadows.map_or(1.0, |m| m.visibility(i, p, n, l));
                let lit = illuminate(material, draw.ambient, &draw.lights, &s, shadow)
                    + draw.environment_diffuse(material, s.normal);
                if !material.is_specular_transport() {
                    return lit;
                }
                // Mirrors and glass: their probe, where the environment
                // shows where the probe sees nothing; a surface without a
                // probe sees the environment alone.
                let sky = |d: Vec3| {
                    draw.environment
                        .as_ref()
                        .map_or(Vec3::ZERO, |e| e.radiance(d))
                };
                match self.probes {
                    Some(probes) => {
                        lit + probes.transport(material, it.object, s.normal, s.to_eye, sky)
                    }
                    None if draw.environment.is_some() => {
                        lit + super::probe::Probes::default()
                            .transport(material, it.object, s.normal, s.to_eye, sky)
                    }
                    None => lit,
                }
            }
            ShadingMode::Gouraud => {
                let colors = if it.back_facing && !self.vertex_color_back.is_empty() {
                    self.vertex_color_back
                } else {
                    self.vertex_color
                };
                let c = it.tri.map(|v| colors[v as usize]);
                c[0] * b.x + c[1] * b.y + c[2] * b.z
            }
            // With shadows, flat shading keeps the triangle's one normal and
            // centroid for the equation but looks S_i up at the pixel.
            ShadingMode::Flat if self.shadows.is_some() => {
                let (s, n) = flat_point(self.view, it);
                let maps = self.shadows.expect("checked by the guard");
                illuminate(material, draw.ambient, &draw.lights, &s, |i, l, _| {
                    maps.visibility(i, p, n, l)
                }) + draw.environment_diffuse(material, n)
            }
            ShadingMode::Flat => *it.flat.get_or_init(|| {
                // Once per triangle: at the centroid, with the face normal.
                let (s, n) = flat_point(self.view, it);
                illuminate(material, draw.ambient, &draw.lights, &s, |_, _, _| 1.0)
                    + draw.environment_diffuse(material, n)
            }),
            ShadingMode::Unlit => material.diffuse,
            ShadingMode::Normals => {
                // Stored so that the written sRGB byte is n·0.5+0.5 exactly.
                (normal() * 0.5 + 0.5).map(srgb_to_linear)
            }
            // Filled in by `depth_to_grey` once the depth range is known.
            ShadingMode::Depth => Vec3::ZERO,
        }
    }
}

/// Flat shading's surface point: the triangle's centroid with its face
/// normal (turned to the viewer for a back face); the normal again.
fn flat_point(view: &RasterView, it: &Interpolant) -> (SurfacePoint, Vec3) {
    let ps = it.p;
    let centroid = (ps[0] + ps[1] + ps[2]) / 3.0;
    let mut n = (ps[1] - ps[0]).cross(ps[2] - ps[0]).normalize_or(Vec3::Z);
    if it.back_facing {
        n = -n;
    }
    let s = SurfacePoint {
        position: centroid,
        normal: n,
        to_eye: to_eye(view, centroid),
    };
    (s, n)
}

/// Up to eight visible pixels of a row waiting for Phong shading: their
/// weights before the divide and their source triangles' corners.
#[derive(Default)]
struct PhongBatch {
    len: usize,
    x: [usize; 8],
    q: [Vec3; 8],
    p: [[Vec3; 3]; 8],
    n: [[Vec3; 3]; 8],
    material: [u32; 8],
    share: [Share; 8],
}

/// How a shaded triangle enters its pixel.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
enum Share {
    /// It is the pixel: colour and depth written.
    #[default]
    Whole,
    /// It covers some of the pixel's samples (`raster::msaa`): it is
    /// shaded at `at` (pixels from the centre: its covered samples'
    /// centroid), its colour added with `weight`, and its depth written
    /// when `depth` (the nearest sample is its).
    Part {
        weight: f32,
        depth: bool,
        at: (f32, f32),
    },
}

impl Share {
    #[inline]
    fn writes_depth(self) -> bool {
        match self {
            Share::Whole => true,
            Share::Part { depth, .. } => depth,
        }
    }

    #[inline]
    fn put(self, to: &mut Vec3, c: Vec3) {
        match self {
            Share::Whole => *to = c,
            Share::Part { weight, .. } => *to += c * weight,
        }
    }
}

impl PhongBatch {
    #[inline]
    fn push(&mut self, x: usize, q: Vec3, it: &Interpolant, share: Share) {
        let i = self.len;
        self.share[i] = share;
        self.x[i] = x;
        self.q[i] = q;
        self.p[i] = it.p;
        self.n[i] = it.n;
        self.material[i] = it.material;
        self.len += 1;
    }
}

/// What shading needs of one setup triangle, made once per run of pixels.
struct Interpolant {
    /// The source vertices' weights over the window.
    weights: Weights,
    /// The source triangle's vertex indices, world positions and normals
    /// (the normals turned to the viewer's side for a back face).
    tri: [u32; 3],
    p: [Vec3; 3],
    n: [Vec3; 3],
    material: u32,
    /// The source vertices' texture coordinates, and whether the material
    /// has a map to look them up in.
    uv: [Vec2; 3],
    /// The source vertices' world tangents (zero without a normal map),
    /// front side: not turned with `n` for a back face.
    t: [Vec4; 3],
    textured: bool,
    /// Whether the material needs the scalar path (not the eight lanes):
    /// a constant colour, or a mirror or glass lit through a probe.
    scalar: bool,
    /// The scene object of the triangle (for its probe).
    object: u32,
    back_facing: bool,
    /// Flat shading's colour, computed on first use.
    flat: std::cell::OnceCell<Vec3>,
}

impl Interpolant {
    /// Perspective-correct weights of the source vertices at the centre of
    /// pixel (x, y).
    #[inline]
    fn at(&self, x: usize, y: usize) -> Vec3 {
        let q = self.weights.q(x, y);
        q / q.element_sum()
    }

    /// Perspective-correct weights of the source vertices at `off` pixels
    /// from the centre of pixel (x, y).
    #[inline]
    fn at_off(&self, x: usize, y: usize, off: (f32, f32)) -> Vec3 {
        let q = self.weights.q_off(x, y, off);
        q / q.element_sum()
    }

    /// Perspective-correct texture coordinates at the centre of pixel
    /// (x, y) and their derivatives ([`Weights::uv_footprint`]).
    #[inline]
    fn uv_footprint(&self, x: usize, y: usize) -> UvFootprint {
        self.weights.uv_footprint(&self.uv, x, y)
    }
}
