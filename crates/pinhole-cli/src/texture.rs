//! `--texture`, `--texture-filter`, `--texture-wrap`: a diffuse map on
//! every material of the scene, and how every map is sampled, through
//! `pinhole::scene::retexture`. Called by `render::run` with the library's
//! types (the flags' enums are in `render::flags`).

use pinhole::scene::retexture::{self, FilterChoice, TextureOverride};
use pinhole::scene::{Scene, Wrap};
use pinhole::Result;

/// Puts `texture` as the diffuse map of every material (objects, spheres,
/// planes), then gives every map the filter and wrapping asked for
/// (`pinhole::scene::retexture`); its warnings go to stderr.
pub fn apply(
    scene: &mut Scene,
    texture: Option<&str>,
    filter: Option<FilterChoice>,
    wrap: Option<Wrap>,
) -> Result<()> {
    let o = TextureOverride {
        texture: texture.map(str::to_owned),
        filter,
        wrap,
    };
    for w in retexture::apply(scene, &o)? {
        eprintln!("warning: {w} (--texture)");
    }
    Ok(())
}
