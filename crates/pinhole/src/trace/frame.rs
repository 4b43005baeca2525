//! The ray tracer's frame loop: [`Tracer::render`] casts primary rays in
//! 8×8-pixel tiles (one packet per sample), stratified and jittered samples,
//! the thin lens, the scissor rectangle, progress reports, and the per-pixel
//! colour and view depth written into the frame buffer, with the stats.
//!
//! Consumes a [`Tracer`] (scene, camera, settings); each primary hit is
//! shaded by the Whitted recursion (`trace::whitted`); produces a
//! [`FrameBuffer`] and [`TraceStats`].

use std::sync::atomic::{AtomicUsize, Ordering};

use glam::Vec3;
use rayon::prelude::*;

use super::camera::CameraRays;
use super::differentials::RayDiff;
use super::settings::TraceStats;
use super::whitted::Tracer;
use super::{Hit, Ray};
use crate::frame::aux::{chunks_or_empty, put};
use crate::frame::FrameBuffer;
use crate::shade::ShadingMode;

/// Where the frame loop writes the auxiliary outputs of each band as it
/// finishes it (`trace::aov`): the id and normal buffers, and what each
/// pixel's first-sample primary ray and hit resolve to.
pub(crate) struct AuxOut<'a> {
    pub instance_id: &'a mut [i32],
    pub triangle_id: &'a mut [i32],
    pub normal: &'a mut [Vec3],
    pub albedo: &'a mut [Vec3],
    /// (instance id, triangle id, normal, albedo) of a primary ray and its
    /// hit.
    pub resolve: &'a Resolve<'a>,
}

/// What [`AuxOut::resolve`] is.
pub(crate) type Resolve<'a> = dyn Fn(&Ray, &Hit) -> (i32, i32, Vec3, Vec3) + Sync + 'a;

/// One band's rows of the auxiliary outputs (a buffer not asked for is
/// empty, and each of its bands too).
struct AuxBand<'a> {
    instance_id: &'a mut [i32],
    triangle_id: &'a mut [i32],
    normal: &'a mut [Vec3],
    albedo: &'a mut [Vec3],
}

impl AuxBand<'_> {
    /// Pixel `k` of the band shows what `resolved` says.
    fn set(&mut self, k: usize, (id, tri, normal, albedo): (i32, i32, Vec3, Vec3)) {
        put(self.instance_id, k, id);
        put(self.triangle_id, k, tri);
        put(self.normal, k, normal);
        put(self.albedo, k, albedo);
    }

    /// Pixel `k` of the band shows the background.
    fn background(&mut self, k: usize) {
        self.set(k, (-1, -1, Vec3::ZERO, Vec3::ZERO));
    }
}

/// A worker's arrays for one tile's rays, kept between its tiles.
#[derive(Default)]
struct Scratch {
    rays: Vec<Ray>,
    slots: Vec<usize>,
    diffs: Vec<RayDiff>,
}

impl Tracer<'_> {
    /// Renders into `fb`. `progress` gets (rows done, rows).
    pub fn render(
        &self,
        fb: &mut FrameBuffer,
        progress: Option<&(dyn Fn(usize, usize) + Sync)>,
    ) -> TraceStats {
        self.render_with_aux(fb, None, progress)
    }

    /// [`Tracer::render`], also writing the auxiliary outputs (every pixel
    /// of each buffer `aux` has; background and scissored pixels get the
    /// background's values).
    pub(crate) fn render_with_aux(
        &self,
        fb: &mut FrameBuffer,
        aux: Option<AuxOut<'_>>,
        progress: Option<&(dyn Fn(usize, usize) + Sync)>,
    ) -> TraceStats {
        let (w, h) = (fb.width as usize, fb.height as usize);
        let mut rays_gen = CameraRays::new(self.camera, fb.width, fb.height);
        if self.settings.aperture > 0.0 {
            let focus = self
                .settings
                .focus_distance
                .unwrap_or_else(|| self.default_focus());
            rays_gen = rays_gen.with_lens(self.settings.aperture, focus);
        }
        // A single sample per pixel without a lens: the pixel-centre rays
        // from per-frame tables (the same bits, less arithmetic).
        let centres = if self.settings.samples == 1 {
            rays_gen.centres()
        } else {
            None
        };
        let n = self.settings.samples;
        let grid = (n as f32).sqrt().ceil() as u32;
        let view_row = self.camera.view.view_from_world().row(2);
        let done = AtomicUsize::new(0);
        let primary = AtomicUsize::new(0); // Counted as cast, not derived.
        let scissor = self.settings.scissor;
        let inside = |x: usize, y: usize| match scissor {
            Some(s) => s.contains(x as u32, y as u32),
            None => true,
        };
        // Bands of TILE rows, cut into TILE×TILE tiles: each sample of a
        // tile's pixels is one packet of primary rays.
        const TILE: usize = 8;
        let bands = h.div_ceil(TILE);
        let resolve = aux.as_ref().map(|a| a.resolve);
        let aux_bands: Vec<Option<AuxBand<'_>>> = match aux {
            Some(a) => chunks_or_empty(a.instance_id, w * TILE, bands)
                .into_iter()
                .zip(chunks_or_empty(a.triangle_id, w * TILE, bands))
                .zip(chunks_or_empty(a.normal, w * TILE, bands))
                .zip(chunks_or_empty(a.albedo, w * TILE, bands))
                .map(|(((instance_id, triangle_id), normal), albedo)| {
                    Some(AuxBand {
                        instance_id,
                        triangle_id,
                        normal,
                        albedo,
                    })
                })
                .collect(),
            None => (0..bands).map(|_| None).collect(),
        };
        let background = self.scene.draw.background;
        fb.color
            .par_chunks_mut(w * TILE)
            .zip(fb.depth.par_chunks_mut(w * TILE))
            .zip(aux_bands.into_par_iter())
            .enumerate()
            .for_each_init(
                Scratch::default,
                |scratch, (band, ((colors, depths), mut aux))| {
                    let rows = colors.len() / w;
                    let Scratch { rays, slots, diffs } = scratch;
                    let mut hits = [None; TILE * TILE];
                    // Every pixel is written (a reused buffer holds an old
                    // frame): scissored ones get the background here.
                    for (k, (c, d)) in colors.iter_mut().zip(depths.iter_mut()).enumerate() {
                        if !inside(k % w, band * TILE + k / w) {
                            *c = background;
                            *d = f32::INFINITY;
                            if let Some(a) = aux.as_mut() {
                                a.background(k);
                            }
                        }
                    }
                    for x0 in (0..w).step_by(TILE) {
                        if let Some(sc) = scissor {
                            // A tile wholly outside the scissor casts nothing.
                            let (sx0, sx1) = (sc.x as usize, sc.x as usize + sc.width as usize);
                            let (sy0, sy1) = (sc.y as usize, sc.y as usize + sc.height as usize);
                            let y0 = band * TILE;
                            if x0 >= sx1 || x0 + TILE <= sx0 || y0 >= sy1 || y0 + rows <= sy0 {
                                continue;
                            }
                        }
                        // Without colour only the first sample is needed
                        // (depth and the auxiliary outputs are its).
                        for s in 0..if self.color { n } else { 1 } {
                            rays.clear();
                            slots.clear();
                            diffs.clear();
                            for r in 0..rows {
                                for x in x0..(x0 + TILE).min(w) {
                                    let y = band * TILE + r;
                                    if !inside(x, y) {
                                        continue; // Scissored: no ray.
                                    }
                                    // Stratified: sample s in cell (s mod g, s div g)
                                    // of a g×g grid, jittered by a hash of pixel and
                                    // sample; a single sample is the pixel centre.
                                    let (jx, jy) = if n == 1 {
                                        (0.5, 0.5)
                                    } else {
                                        let (hx, hy) = hash2(x as u32, y as u32, s);
                                        (
                                            ((s % grid) as f32 + hx) / grid as f32,
                                            ((s / grid) as f32 + hy) / grid as f32,
                                        )
                                    };
                                    let lens = if self.settings.aperture > 0.0 {
                                        hash2(y as u32, x as u32, s ^ 0x9e37_79b9)
                                    } else {
                                        (0.5, 0.5)
                                    };
                                    let (sx, sy) = (x as f32 + jx, y as f32 + jy);
                                    let diff = self.textured && self.color;
                                    match &centres {
                                        Some(c) => {
                                            rays.push(c.ray(x, y));
                                            if diff {
                                                // The neighbours one pixel right and down.
                                                diffs.push(RayDiff {
                                                    dx: c.ray(x + 1, y),
                                                    dy: c.ray(x, y + 1),
                                                });
                                            }
                                        }
                                        None => {
                                            rays.push(rays_gen.ray(sx, sy, lens));
                                            if diff {
                                                diffs.push(RayDiff {
                                                    dx: rays_gen.ray(sx + 1.0, sy, lens),
                                                    dy: rays_gen.ray(sx, sy + 1.0, lens),
                                                });
                                            }
                                        }
                                    }
                                    slots.push(r * w + x);
                                }
                            }
                            let hits = &mut hits[..rays.len()];
                            primary.fetch_add(rays.len(), Ordering::Relaxed);
                            self.scene.intersect_many(rays, 0.0, 1.0, hits);
                            for (k, ((ray, hit), &slot)) in
                                rays.iter().zip(hits.iter()).zip(slots.iter()).enumerate()
                            {
                                // The colour is the mean of the samples, summed
                                // from zero in sample order. Without colour the
                                // colour buffer is not written (it holds no
                                // meaningful image: `RenderOptions::color`).
                                if self.color {
                                    let colour = self.shade_hit(ray, *hit, 1, diffs.get(k)).0;
                                    if s == 0 {
                                        colors[slot] = Vec3::ZERO + colour;
                                    } else {
                                        colors[slot] += colour;
                                    }
                                }
                                if s == 0 {
                                    // Depth and the auxiliary outputs are the
                                    // first sample's.
                                    depths[slot] = hit.map_or(f32::INFINITY, |h| {
                                        -view_row.dot(ray.at(h.t).extend(1.0))
                                    });
                                    if let (Some(a), Some(resolve)) = (aux.as_mut(), resolve) {
                                        match hit {
                                            Some(h) => a.set(slot, resolve(ray, h)),
                                            None => a.background(slot),
                                        }
                                    }
                                }
                            }
                        }
                    }
                    if n > 1 && self.color {
                        for (k, c) in colors.iter_mut().enumerate() {
                            if inside(k % w, band * TILE + k / w) {
                                *c /= n as f32;
                            }
                        }
                    }
                    if let Some(p) = progress {
                        p(
                            ((done.fetch_add(1, Ordering::Relaxed) + 1) * TILE).min(h),
                            h,
                        );
                    }
                },
            );
        if self.depth_grey && self.settings.shading == ShadingMode::Depth {
            crate::frame::depth_to_grey(fb);
        }
        TraceStats {
            primitives: Default::default(),
            accel: self.scene.report.clone(),
            primary_rays: primary.into_inner() as u64,
            shadow_rays: self.shadow_rays.load(Ordering::Relaxed) as u64,
            secondary_rays: self.secondary_rays.load(Ordering::Relaxed) as u64,
        }
    }

    /// The focus distance when none is given: where the view axis meets the
    /// scene's nearest surface, else the middle of the near–far range.
    fn default_focus(&self) -> f32 {
        let rays = CameraRays::new(self.camera, 2, 2);
        let ray = rays.ray(1.0, 1.0, (0.5, 0.5));
        let view_row = self.camera.view.view_from_world().row(2);
        match self.scene.intersect(&ray, 0.0, 1.0) {
            Some(hit) => -view_row.dot(ray.at(hit.t).extend(1.0)),
            None => 0.5 * (self.camera.projection.near() + self.camera.projection.far()),
        }
    }
}

/// Two numbers in [0, 1) from a pixel and a sample index (a PCG-style
/// integer hash): deterministic jitter, the same whatever the thread count.
fn hash2(x: u32, y: u32, s: u32) -> (f32, f32) {
    let mut h =
        x.wrapping_mul(0x8da6_b343) ^ y.wrapping_mul(0xd816_3841) ^ s.wrapping_mul(0xcb1a_b31f);
    let mut next = || {
        h = h.wrapping_mul(747_796_405).wrapping_add(2_891_336_453);
        let w = ((h >> ((h >> 28) + 4)) ^ h).wrapping_mul(277_803_737);
        ((w >> 22) ^ w) >> 8
    };
    let a = next() as f32 / (1u32 << 24) as f32;
    let b = next() as f32 / (1u32 << 24) as f32;
    (a, b)
}
