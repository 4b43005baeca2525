//! Textures and how a material samples them (the notes' "Texture Mapping").
//!
//! Produced by the loaders (MTL `map_Kd`, glTF images and samplers) and by
//! procedural constructors; consumed by the shading of both renderers,
//! which look a texel up at a surface point's interpolated `(u, v)`.
//!
//! Texels are stored linear (an sRGB image is decoded once, at load), so
//! that filtering averages light, not its encoding. Texture coordinates
//! follow OBJ and OpenGL (see `scene::load`): `v = 0` is the bottom row of
//! the image, and the sampler addresses rows top-down at `1 − v`. glTF's
//! top-left `v` is converted to this convention by its loader (`v' = 1 − v`,
//! with its KHR_texture_transform conjugated to match).

use std::sync::Arc;

use glam::{Affine2, Vec4};

use crate::error::{Error, Result};

/// The largest texture side accepted.
pub const MAX_TEXTURE_SIDE: u32 = 16384;

/// An image texture: linear RGBA texels, row by row from the top.
#[derive(Clone, Debug)]
pub struct Texture {
    name: String,
    width: u32,
    height: u32,
    texels: Vec<Vec4>,
}

impl Texture {
    /// A texture from 8-bit RGBA rows (top row first). With `srgb`, the
    /// colour channels are decoded from sRGB (alpha is always linear).
    pub fn from_rgba8(
        name: &str,
        width: u32,
        height: u32,
        rgba: &[u8],
        srgb: bool,
    ) -> Result<Self> {
        check_size(name, width, height)?;
        let n = width as usize * height as usize;
        if rgba.len() != n * 4 {
            return Err(Error::invalid(format!(
                "texture '{name}': {} bytes for {width}x{height} RGBA texels (expected {})",
                rgba.len(),
                n * 4
            )));
        }
        let decode = |c: u8| {
            if srgb {
                crate::color::srgb_to_linear(c as f32 / 255.0)
            } else {
                c as f32 / 255.0
            }
        };
        let texels = rgba
            .chunks_exact(4)
            .map(|p| {
                Vec4::new(
                    decode(p[0]),
                    decode(p[1]),
                    decode(p[2]),
                    p[3] as f32 / 255.0,
                )
            })
            .collect();
        Ok(Texture {
            name: name.to_string(),
            width,
            height,
            texels,
        })
    }

    /// A texture from linear RGBA texels (top row first).
    pub fn from_linear(name: &str, width: u32, height: u32, texels: Vec<Vec4>) -> Result<Self> {
        check_size(name, width, height)?;
        if texels.len() != width as usize * height as usize {
            return Err(Error::invalid(format!(
                "texture '{name}': {} texels for {width}x{height}",
                texels.len()
            )));
        }
        Ok(Texture {
            name: name.to_string(),
            width,
            height,
            texels,
        })
    }

    /// The name, for messages.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Width in texels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in texels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The texel at column `x`, row `y` (from the top), both in range.
    pub fn texel(&self, x: u32, y: u32) -> Vec4 {
        self.texels[y as usize * self.width as usize + x as usize]
    }
}

fn check_size(name: &str, width: u32, height: u32) -> Result<()> {
    if width == 0 || height == 0 || width > MAX_TEXTURE_SIDE || height > MAX_TEXTURE_SIDE {
        return Err(Error::invalid(format!(
            "texture '{name}': size {width}x{height} is outside 1..={MAX_TEXTURE_SIDE} per side"
        )));
    }
    Ok(())
}

/// How a texel is reconstructed between texel centres.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Filter {
    /// The nearest texel.
    Nearest,
    /// Bilinear interpolation of the four nearest texels.
    #[default]
    Bilinear,
    /// Bilinear in the two nearest mip levels, blended (minification only;
    /// as a magnification filter it means bilinear).
    Trilinear,
}

/// What happens to `(u, v)` outside [0, 1].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Wrap {
    /// The image tiles.
    #[default]
    Repeat,
    /// Coordinates clamp to the edge texels.
    Clamp,
    /// The image tiles, every other copy mirrored.
    Mirror,
}

/// Filtering and wrapping of one texture use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sampler {
    /// The filter when a pixel covers more than one texel.
    pub min_filter: Filter,
    /// The filter when a texel covers more than one pixel.
    pub mag_filter: Filter,
    /// Wrapping of `u`.
    pub wrap_u: Wrap,
    /// Wrapping of `v`.
    pub wrap_v: Wrap,
}

impl Default for Sampler {
    /// Trilinear minification, bilinear magnification, repeat.
    fn default() -> Self {
        Sampler {
            min_filter: Filter::Trilinear,
            mag_filter: Filter::Bilinear,
            wrap_u: Wrap::Repeat,
            wrap_v: Wrap::Repeat,
        }
    }
}

/// A texture as a material uses it.
#[derive(Clone, Debug)]
pub struct TextureMap {
    /// The image, shared between materials.
    pub texture: Arc<Texture>,
    /// How it is sampled.
    pub sampler: Sampler,
    /// `uv' = transform · uv` before sampling (glTF KHR_texture_transform).
    pub transform: Affine2,
}

impl TextureMap {
    /// A map of `texture` with the default sampler and no transform.
    pub fn new(texture: Arc<Texture>) -> Self {
        TextureMap {
            texture,
            sampler: Sampler::default(),
            transform: Affine2::IDENTITY,
        }
    }
}

impl PartialEq for TextureMap {
    /// Maps are equal when they share the image and sample it alike.
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.texture, &other.texture)
            && self.sampler == other.sampler
            && self.transform == other.transform
    }
}
