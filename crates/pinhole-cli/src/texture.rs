//! `--texture`, `--texture-filter`, `--texture-wrap`: a diffuse map on
//! every material of the scene, and how every map is sampled.

use clap::ValueEnum;
use pinhole::scene::retexture::{self, FilterChoice, TextureOverride};
use pinhole::scene::{Scene, Wrap};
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

/// Puts `texture` as the diffuse map of every material (objects, spheres,
/// planes), then gives every map the filter and wrapping asked for
/// (`pinhole::scene::retexture`); its warnings go to stderr.
pub fn apply(
    scene: &mut Scene,
    texture: Option<&str>,
    filter: Option<TextureFilter>,
    wrap: Option<TextureWrap>,
) -> Result<()> {
    let o = TextureOverride {
        texture: texture.map(str::to_owned),
        filter: filter.map(|f| match f {
            TextureFilter::Nearest => FilterChoice::Nearest,
            TextureFilter::Bilinear => FilterChoice::Bilinear,
            TextureFilter::Trilinear => FilterChoice::Trilinear,
        }),
        wrap: wrap.map(|w| match w {
            TextureWrap::Repeat => Wrap::Repeat,
            TextureWrap::Clamp => Wrap::Clamp,
            TextureWrap::Mirror => Wrap::Mirror,
        }),
    };
    for w in retexture::apply(scene, &o)? {
        eprintln!("warning: {w} (--texture)");
    }
    Ok(())
}
