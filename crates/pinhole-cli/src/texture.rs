//! `--texture`, `--texture-filter`, `--texture-wrap`: a diffuse map on
//! every material of the scene, and how every map is sampled.

use std::path::Path;
use std::sync::Arc;

use clap::ValueEnum;
use glam::Vec3;
use pinhole::scene::{Filter, Sampler, Scene, Texture, TextureMap, Wrap};
use pinhole::Result;

/// `--texture-filter`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum TextureFilter {
    /// The nearest texel of the full-size image.
    Nearest,
    /// Bilinear in the full-size image (no mip-mapping).
    Bilinear,
    /// Bilinear in the two nearest mip levels, blended.
    Trilinear,
}

/// `--texture-wrap`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum TextureWrap {
    /// Tile.
    Repeat,
    /// Clamp to the edge texels.
    Clamp,
    /// Tile, every other copy mirrored.
    Mirror,
}

/// The texture `--texture` names: `checker` (8 × 8 squares, light and
/// dark grey), `grid` (8 × 8 cells, dark lines on light grey), or a PNG or
/// JPEG file (a missing or unreadable file is an error).
pub fn named_texture(spec: &str) -> Result<Texture> {
    match spec {
        "checker" => Texture::checker(8, Vec3::splat(0.9), Vec3::splat(0.12), 512),
        "grid" => Texture::grid(8, Vec3::splat(0.04), Vec3::splat(0.85), 512, 6),
        file => Texture::load(Path::new(file)),
    }
}

/// Puts `texture` as the diffuse map of every material (objects, spheres,
/// planes), then gives every map the filter and wrapping asked for.
pub fn apply(
    scene: &mut Scene,
    texture: Option<&str>,
    filter: Option<TextureFilter>,
    wrap: Option<TextureWrap>,
) -> Result<()> {
    let texture = texture.map(named_texture).transpose()?.map(Arc::new);
    if texture.is_some() {
        for o in scene.objects.iter().filter(|o| o.mesh.uvs.is_empty()) {
            eprintln!(
                "warning: {}: no texture coordinates; --texture shows as one colour on it",
                o.name
            );
        }
    }
    let materials = scene
        .objects
        .iter_mut()
        .flat_map(|o| o.materials.iter_mut())
        .chain(scene.spheres.iter_mut().map(|s| &mut s.material))
        .chain(scene.planes.iter_mut().map(|p| &mut p.material));
    for m in materials {
        if let Some(t) = &texture {
            m.diffuse_map = Some(TextureMap::new(t.clone()));
        }
        for map in [&mut m.diffuse_map, &mut m.emissive_map]
            .into_iter()
            .flatten()
        {
            set_sampler(&mut map.sampler, filter, wrap);
        }
    }
    Ok(())
}

fn set_sampler(s: &mut Sampler, filter: Option<TextureFilter>, wrap: Option<TextureWrap>) {
    if let Some(f) = filter {
        (s.min_filter, s.mag_filter) = match f {
            TextureFilter::Nearest => (Filter::Nearest, Filter::Nearest),
            TextureFilter::Bilinear => (Filter::Bilinear, Filter::Bilinear),
            TextureFilter::Trilinear => (Filter::Trilinear, Filter::Bilinear),
        };
    }
    if let Some(w) = wrap {
        let w = match w {
            TextureWrap::Repeat => Wrap::Repeat,
            TextureWrap::Clamp => Wrap::Clamp,
            TextureWrap::Mirror => Wrap::Mirror,
        };
        (s.wrap_u, s.wrap_v) = (w, w);
    }
}
