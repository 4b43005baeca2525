//! The memory bound of a render (`max_memory`, the settings table's
//! `--max-memory`): an estimate of what a render of a scene at a size
//! holds, checked before the frame or any derived structure is allocated.
//!
//! Consumed by [`SceneCache::render`](super::SceneCache::render) and
//! `render_many` (so by every front end). The estimate is deliberately
//! simple and on the high side, from counts the scene already has:
//! - the frame: [`FRAME_BYTES_PER_PIXEL`] a pixel (colour, depth, the
//!   rasterizer's visibility buffer, the auxiliary outputs) per view;
//! - the scene: [`SCENE_BYTES_PER_TRIANGLE`] a triangle drawn (the draw
//!   list's world-space corners and the ray tracer's structure, about 110
//!   bytes a triangle: PERFORMANCE.md), [`SCENE_BYTES_PER_VERTEX`] a
//!   vertex of the meshes, 16 bytes a point or segment corner, and the
//!   texels of every texture (16 bytes each, a third more for the mip
//!   levels), each texture once;
//! - shadow maps: 4 bytes a texel, six maps a point or spot light (a
//!   cube), a directional light's cascades, at the setting's size (`auto`:
//!   the frame's longer side, at least 1024).

use std::collections::HashSet;

use super::RenderOptions;
use crate::error::{Error, Result};
use crate::raster::shadow::MapSize;

/// The most maps a directional light's cascades take.
const MAX_CASCADES: u64 = 4;
use crate::scene::Scene;

/// Frame bytes a pixel.
pub const FRAME_BYTES_PER_PIXEL: u64 = 96;
/// Scene bytes a drawn triangle (instances counted).
pub const SCENE_BYTES_PER_TRIANGLE: u64 = 256;
/// Scene bytes a mesh vertex (each shared mesh once).
pub const SCENE_BYTES_PER_VERTEX: u64 = 48;

/// What a render is estimated to hold, in bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MemoryEstimate {
    /// The frame buffers of one view.
    pub frame: u64,
    /// The scene's derived structures and textures.
    pub scene: u64,
    /// The shadow maps.
    pub shadows: u64,
}

impl MemoryEstimate {
    /// The sum.
    pub fn total(&self) -> u64 {
        self.frame + self.scene + self.shadows
    }
}

/// The estimate for rendering `scene` at `width × height` with `options`
/// (`views` frames at once).
pub fn estimate(
    scene: &Scene,
    width: u32,
    height: u32,
    views: usize,
    options: &RenderOptions,
) -> MemoryEstimate {
    let pixels = u64::from(width) * u64::from(height);
    let frame = pixels * FRAME_BYTES_PER_PIXEL * views.max(1) as u64;
    let mut meshes = HashSet::new();
    let mut textures = HashSet::new();
    let mut scene_bytes = 0u64;
    let mut texture = |t: &std::sync::Arc<crate::scene::Texture>| {
        if textures.insert(std::sync::Arc::as_ptr(t) as usize) {
            (u64::from(t.width()) * u64::from(t.height()) * 16 * 4).div_ceil(3)
        } else {
            0
        }
    };
    for o in &scene.objects {
        scene_bytes += o.mesh.triangles.len() as u64 * SCENE_BYTES_PER_TRIANGLE;
        if meshes.insert(std::sync::Arc::as_ptr(&o.mesh) as usize) {
            scene_bytes += o.mesh.positions.len() as u64 * SCENE_BYTES_PER_VERTEX;
        }
        for m in &o.materials {
            for map in [&m.diffuse_map, &m.emissive_map, &m.normal_map]
                .into_iter()
                .flatten()
            {
                scene_bytes += texture(&map.texture);
            }
        }
    }
    for p in &scene.primitives {
        scene_bytes += (p.mesh.indices.len() + p.mesh.positions.len()) as u64 * 16;
    }
    let shadows = if options.shadows && options.renderer == super::Renderer::Raster {
        let side = match options.shadow_map_size {
            MapSize::Auto => u64::from(width.max(height)).next_multiple_of(64).max(1024),
            MapSize::Texels(n) => u64::from(n),
        };
        let maps: u64 = scene
            .lights
            .iter()
            .map(|l| match l.kind {
                crate::scene::LightKind::Directional { .. } => MAX_CASCADES,
                _ => 6,
            })
            .sum();
        maps * side * side * 4
    } else {
        0
    };
    MemoryEstimate {
        frame,
        scene: scene_bytes,
        shadows,
    }
}

/// [`Error::Limits`] when `options.max_memory` is set and the estimate
/// exceeds it; called before anything of the render is allocated.
pub fn check(
    scene: &Scene,
    width: u32,
    height: u32,
    views: usize,
    options: &RenderOptions,
) -> Result<()> {
    let Some(mib) = options.max_memory else {
        return Ok(());
    };
    let e = estimate(scene, width, height, views, options);
    let limit = u64::from(mib) << 20;
    if e.total() > limit {
        let m = |b: u64| b.div_ceil(1 << 20);
        return Err(Error::Limits(format!(
            "max_memory: this render needs about {} MiB (frame {} MiB, scene {} MiB, \
             shadow maps {} MiB), more than the {mib} MiB allowed",
            m(e.total()),
            m(e.frame),
            m(e.scene),
            m(e.shadows)
        )));
    }
    Ok(())
}
