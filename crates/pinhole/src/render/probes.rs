//! The rasterizer's environment probes (`raster::probe`), rendered by the
//! rasterizer itself: for each reflecting or refracting material of an
//! object (at most [`MAX_PROBES`]), six 90° views of the scene from the
//! centre of its triangles' bounds, those triangles hidden, at
//! [`PROBE_SIZE`](crate::raster::probe::PROBE_SIZE)² texels with the
//! frame's lights and shadows (maps of [`PROBE_SHADOW_MAP`] texels).
//! Surfaces past the limit show their local shading only.

use crate::camera::{Camera, ProjectionKind};
use crate::error::Result;
use crate::frame::FrameBuffer;
use crate::raster::probe::{Probe, Probes, FACES, PROBE_SIZE};
use crate::raster::{RasterSettings, RasterView, Rasterizer, ShadowSettings};
use crate::scene::{AlphaMode, DrawList, Scene};
use crate::shade::ShadingMode;

use super::RenderOptions;

/// The most objects given a probe in one frame.
pub const MAX_PROBES: usize = 16;

/// Texels per side of the probe renders' shadow maps.
pub const PROBE_SHADOW_MAP: u32 = 512;

/// The probes of `scene` for a Phong-shaded rasterized frame; `None`
/// when no object reflects or refracts (or shading is not Phong).
pub fn build_probes(scene: &Scene, options: &RenderOptions) -> Result<Option<Probes>> {
    if options.shading != ShadingMode::Phong || options.wireframe {
        return Ok(None);
    }
    let full = DrawList::from_scene(scene);
    let wanted: Vec<usize> = (0..full.materials.len())
        .filter(|&m| full.materials[m].is_specular_transport())
        .take(MAX_PROBES)
        .collect();
    if wanted.is_empty() {
        return Ok(None);
    }
    let bounds = scene.bounds();
    let reach = (bounds.max - bounds.min).length().max(1e-6);
    let settings = RasterSettings {
        shading: ShadingMode::Phong,
        ..options.raster_settings()
    };
    let settings = RasterSettings {
        viewport: None,
        scissor: None,
        // Probe faces are small and seen blurred: one sample.
        msaa: 1,
        ..settings
    };
    let mut r = Rasterizer::new();
    r.set_shadows(ShadowSettings {
        enabled: options.shadows,
        map_size: PROBE_SHADOW_MAP,
        filter: options.shadow_filter,
    })?;
    let mut probes = Probes::default();
    for &mi in &wanted {
        let tris: Vec<usize> = (0..full.mesh_triangles)
            .filter(|&t| full.triangle_material[t] as usize == mi)
            .collect();
        let Some(&first) = tris.first() else {
            continue;
        };
        let corners = tris
            .iter()
            .flat_map(|&t| full.triangles[t].map(|v| full.positions[v as usize]));
        let centre =
            crate::geometry::Aabb::from_points(corners.collect::<Vec<_>>().iter()).center();
        // The scene without the surface (hidden: an alpha mask nothing
        // passes).
        let mut draw = full.clone();
        let m = &mut draw.materials[mi];
        m.alpha_mode = AlphaMode::Mask(1.0);
        m.opacity = 0.0;
        m.diffuse_map = None;
        let mut faces: [Vec<glam::Vec3>; 6] = Default::default();
        for (k, (forward, up)) in FACES.iter().enumerate() {
            let camera = Camera::from_parts(
                centre,
                centre + *forward,
                *up,
                ProjectionKind::Perspective,
                std::f32::consts::FRAC_PI_2,
                1.0,
                reach * 1e-4,
                reach * 2.0,
            )?;
            let mut fb = FrameBuffer::new(PROBE_SIZE, PROBE_SIZE)?;
            r.render(
                &draw,
                &RasterView::from_camera(&camera),
                &settings,
                &mut fb,
                None,
            )?;
            faces[k] = fb.color;
        }
        probes
            .owners
            .push((full.triangle_object[first], full.materials[mi].name.clone()));
        probes.probes.push(Probe {
            size: PROBE_SIZE,
            faces,
        });
    }
    Ok(Some(probes))
}
