//! Texture overrides of a whole scene: one diffuse map on every material,
//! and one filter and wrap mode for every map. What `pinhole render
//! --texture/--texture-filter/--texture-wrap` and the Python settings
//! `texture`, `texture_filter`, `texture_wrap` do.

use std::path::Path;
use std::sync::Arc;

use glam::Vec3;

use super::{Filter, Sampler, Scene, Texture, TextureMap, Wrap};
use crate::error::Result;

/// What to override; `None` leaves the scene's own choice.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct TextureOverride {
    /// `checker`, `grid` or an image file: the diffuse map of every material.
    pub texture: Option<String>,
    /// The filter of every map.
    pub filter: Option<Filter>,
    /// The wrap mode of every map, both axes.
    pub wrap: Option<Wrap>,
}

/// The texture a name gives: `checker` (8 × 8 squares, light and dark
/// grey), `grid` (8 × 8 cells, dark lines on light grey), or a PNG or JPEG
/// file (a missing or unreadable file is an error).
pub fn named_texture(spec: &str) -> Result<Texture> {
    match spec {
        "checker" => Texture::checker(8, Vec3::splat(0.9), Vec3::splat(0.12), 512),
        "grid" => Texture::grid(8, Vec3::splat(0.04), Vec3::splat(0.85), 512, 6),
        file => Texture::load(Path::new(file)),
    }
}

/// Applies `o` to every material of `scene` (objects, spheres, planes).
/// Returns warnings: objects without texture coordinates, on which a
/// forced texture shows as one colour.
pub fn apply(scene: &mut Scene, o: &TextureOverride) -> Result<Vec<String>> {
    let texture = o.texture.as_deref().map(named_texture).transpose()?;
    let texture = texture.map(Arc::new);
    let mut warnings = Vec::new();
    if texture.is_some() {
        for obj in scene.objects.iter().filter(|o| o.mesh.uvs.is_empty()) {
            warnings.push(format!(
                "{}: no texture coordinates; the texture shows as one colour on it",
                obj.name
            ));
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
        for map in [&mut m.diffuse_map, &mut m.emissive_map, &mut m.normal_map]
            .into_iter()
            .flatten()
        {
            set_sampler(&mut map.sampler, o.filter, o.wrap);
        }
    }
    Ok(warnings)
}

fn set_sampler(s: &mut Sampler, filter: Option<Filter>, wrap: Option<Wrap>) {
    if let Some(f) = filter {
        (s.min_filter, s.mag_filter) = match f {
            Filter::Nearest => (Filter::Nearest, Filter::Nearest),
            Filter::Bilinear => (Filter::Bilinear, Filter::Bilinear),
            // Trilinear minifies through the mip levels; magnified, bilinear.
            Filter::Trilinear => (Filter::Trilinear, Filter::Bilinear),
        };
    }
    if let Some(w) = wrap {
        (s.wrap_u, s.wrap_v) = (w, w);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_forced_checker_and_sampler_reach_every_material() {
        let mut scene = crate::scene::default::scene();
        let o = TextureOverride {
            texture: Some("checker".into()),
            filter: Some(Filter::Nearest),
            wrap: Some(Wrap::Mirror),
        };
        apply(&mut scene, &o).unwrap();
        let all: Vec<_> = scene
            .objects
            .iter()
            .flat_map(|o| o.materials.iter())
            .chain(scene.spheres.iter().map(|s| &s.material))
            .chain(scene.planes.iter().map(|p| &p.material))
            .collect();
        assert!(!all.is_empty());
        for m in all {
            let map = m.diffuse_map.as_ref().expect("a diffuse map");
            assert_eq!(map.sampler.min_filter, Filter::Nearest);
            assert_eq!(map.sampler.wrap_v, Wrap::Mirror);
        }
    }

    #[test]
    fn names_parse_and_a_missing_file_is_an_error() {
        assert_eq!("trilinear".parse(), Ok(Filter::Trilinear));
        assert!("cubic".parse::<Filter>().unwrap_err().contains("'cubic'"));
        assert_eq!("clamp".parse(), Ok(Wrap::Clamp));
        assert!("tile"
            .parse::<Wrap>()
            .unwrap_err()
            .contains("(expected repeat, clamp or mirror)"));
        assert!(named_texture("/nonexistent/t.png").is_err());
    }
}
