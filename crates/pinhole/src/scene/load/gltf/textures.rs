//! glTF textures: images (from buffer views, data URIs or files in the
//! model's folder) decoded once per colour space, samplers (filters and
//! wrap modes), KHR_texture_transform ([`texture_transform`]), normal
//! maps and the mean of a metallicRoughness texture.
//!
//! Consumed by the material mapping (`material.rs`); a texture that cannot
//! be read is a warning, not an error.

use std::sync::Arc;

use glam::{Affine2, Mat2, Vec2};

use super::Loader;
use crate::error::{Error, Result};
use crate::scene::{Filter, Sampler, Texture, TextureMap, Wrap};

impl Loader {
    /// A texture use: the image (decoded once per colour space), its
    /// sampler and its KHR_texture_transform, flipped to pinhole's uv
    /// convention. A missing or undecodable image is a warning, not an
    /// error: the material keeps its factors.
    pub(super) fn texture_map(
        &mut self,
        material: &str,
        info: &gltf::texture::Info,
        srgb: bool,
    ) -> Option<TextureMap> {
        let tex = info.texture();
        let transform = info.texture_transform();
        let set = transform
            .as_ref()
            .and_then(|t| t.tex_coord())
            .unwrap_or(info.tex_coord());
        let transform = transform
            .map(|t| texture_transform(t.offset(), t.rotation(), t.scale()))
            .unwrap_or(Affine2::IDENTITY);
        self.map_of(material, tex, set, transform, srgb)
    }

    /// A material's normalTexture as a map, decoded linear. The crate
    /// offers no KHR_texture_transform accessor for it, so the extension's
    /// JSON is read here (offset, rotation, scale, texCoord, as for the
    /// other textures).
    pub(super) fn normal_texture_map(
        &mut self,
        material: &str,
        nt: &gltf::material::NormalTexture,
    ) -> Option<TextureMap> {
        let ext = nt.extension_value("KHR_texture_transform");
        let num = |key: &str, i: usize, default: f32| {
            ext.and_then(|e| e.get(key))
                .and_then(|v| if i == usize::MAX { Some(v) } else { v.get(i) })
                .and_then(|v| v.as_f64())
                .map_or(default, |v| v as f32)
        };
        let transform = match ext {
            Some(_) => texture_transform(
                [num("offset", 0, 0.0), num("offset", 1, 0.0)],
                num("rotation", usize::MAX, 0.0),
                [num("scale", 0, 1.0), num("scale", 1, 1.0)],
            ),
            None => Affine2::IDENTITY,
        };
        if !transform.is_finite() {
            self.warn(format!(
                "material '{material}': the normal map's KHR_texture_transform is not finite; ignored"
            ));
            return None;
        }
        let set = ext
            .and_then(|e| e.get("texCoord"))
            .and_then(|v| v.as_u64())
            .map_or(nt.tex_coord(), |v| v.min(u32::MAX as u64) as u32);
        self.map_of(material, nt.texture(), set, transform, false)
    }

    /// A texture use of `tex` through uv set `set` (only 0 is read) and
    /// `transform` (already in pinhole's uv convention).
    pub(super) fn map_of(
        &mut self,
        material: &str,
        tex: gltf::Texture,
        set: u32,
        transform: Affine2,
        srgb: bool,
    ) -> Option<TextureMap> {
        if set != 0 {
            self.warn(format!(
                "material '{material}': a texture uses TEXCOORD_{set}; pinhole reads TEXCOORD_0 only"
            ));
        }
        let texture = self.image(&tex.source(), srgb)?;
        let s = tex.sampler();
        use gltf::texture::{MagFilter, MinFilter, WrappingMode};
        let wrap = |w: WrappingMode| match w {
            WrappingMode::ClampToEdge => Wrap::Clamp,
            WrappingMode::MirroredRepeat => Wrap::Mirror,
            WrappingMode::Repeat => Wrap::Repeat,
        };
        let sampler = Sampler {
            min_filter: match s.min_filter() {
                Some(MinFilter::Nearest | MinFilter::NearestMipmapNearest) => Filter::Nearest,
                Some(MinFilter::Linear | MinFilter::LinearMipmapNearest) => Filter::Bilinear,
                Some(MinFilter::NearestMipmapLinear | MinFilter::LinearMipmapLinear) | None => {
                    Filter::Trilinear
                }
            },
            mag_filter: match s.mag_filter() {
                Some(MagFilter::Nearest) => Filter::Nearest,
                Some(MagFilter::Linear) | None => Filter::Bilinear,
            },
            wrap_u: wrap(s.wrap_s()),
            wrap_v: wrap(s.wrap_t()),
        };
        Some(TextureMap {
            texture,
            sampler,
            transform,
        })
    }

    /// The encoded bytes of an image (a buffer view or a URI).
    pub(super) fn image_bytes(&self, image: &gltf::Image) -> Result<Vec<u8>> {
        let what = format!("image {}", image.index());
        match image.source() {
            gltf::image::Source::View { view, .. } => Ok(self.view_bytes(&view)?.to_vec()),
            gltf::image::Source::Uri { uri, .. } => self.uri_bytes(&what, uri),
        }
    }

    pub(super) fn decode(&self, image: &gltf::Image) -> Result<image::RgbaImage> {
        let bytes = self.image_bytes(image)?;
        let what =
            std::path::PathBuf::from(format!("{}: image {}", self.path.display(), image.index()));
        crate::scene::texture::decode_rgba8(&what, &bytes).map_err(|e| match e {
            Error::Parse { message, .. } => {
                self.parse(format!("image {}: {message}", image.index()))
            }
            other => other,
        })
    }

    pub(super) fn image(&mut self, image: &gltf::Image, srgb: bool) -> Option<Arc<Texture>> {
        let key = (image.index(), srgb);
        if let Some(t) = self.textures.get(&key) {
            return t.clone();
        }
        let name = image
            .name()
            .map(str::to_string)
            .or_else(|| match image.source() {
                gltf::image::Source::Uri { uri, .. } if !uri.starts_with("data:") => {
                    Some(uri.to_string())
                }
                _ => None,
            })
            .unwrap_or_else(|| format!("image {}", image.index()));
        let texture = match self
            .decode(image)
            .and_then(|img| texture_from_rgba8(&name, &img, srgb))
        {
            Ok(t) => Some(Arc::new(t)),
            Err(e) => {
                self.warn(format!(
                    "texture '{name}' not loaded ({e}); its material keeps its factors"
                ));
                None
            }
        };
        self.textures.insert(key, texture.clone());
        texture
    }

    /// The mean metallic (blue) and roughness (green) of a
    /// metallicRoughness texture.
    pub(super) fn metal_rough_mean(&mut self, tex: &gltf::Texture) -> Option<(f32, f32)> {
        let image = tex.source();
        if let Some(v) = self.metal_rough.get(&image.index()) {
            return *v;
        }
        let mean = match self.decode(&image) {
            Ok(img) => {
                let (mut g, mut b) = (0u64, 0u64);
                for p in img.pixels() {
                    g += p.0[1] as u64;
                    b += p.0[2] as u64;
                }
                let n = (img.width() as u64 * img.height() as u64).max(1) as f64 * 255.0;
                Some(((b as f64 / n) as f32, (g as f64 / n) as f32))
            }
            Err(e) => {
                self.warn(format!(
                    "metallic-roughness image {} not loaded ({e}); the factors are used alone",
                    image.index()
                ));
                None
            }
        };
        self.metal_rough.insert(image.index(), mean);
        mean
    }
}

/// A linear texture from 8-bit RGBA, the colour channels decoded from sRGB
/// through a 256-entry table (the same curve as `Texture::from_rgba8`,
/// evaluated 256 times instead of three times a texel).
pub(super) fn texture_from_rgba8(
    name: &str,
    img: &image::RgbaImage,
    srgb: bool,
) -> Result<Texture> {
    let table: Vec<f32> = (0..=255u8)
        .map(|c| {
            let v = c as f32 / 255.0;
            if srgb {
                crate::color::srgb_to_linear(v)
            } else {
                v
            }
        })
        .collect();
    let texels = img
        .pixels()
        .map(|p| {
            let [r, g, b, a] = p.0;
            glam::Vec4::new(
                table[r as usize],
                table[g as usize],
                table[b as usize],
                a as f32 / 255.0,
            )
        })
        .collect();
    Texture::from_linear(name, img.width(), img.height(), texels)
}

/// KHR_texture_transform (`uv' = T · R · S · uv` in glTF's v-down
/// coordinates) as a transform of pinhole's v-up coordinates: conjugated
/// by the flip `F(u, v) = (u, 1 − v)`, `F · T·R·S · F`.
pub fn texture_transform(offset: [f32; 2], rotation: f32, scale: [f32; 2]) -> Affine2 {
    let (s, c) = rotation.sin_cos();
    // The extension's rotation matrix, rows (c, s) and (−s, c).
    let rot = Mat2::from_cols(Vec2::new(c, -s), Vec2::new(s, c));
    let trs = Affine2::from_mat2_translation(
        rot * Mat2::from_diagonal(Vec2::from_array(scale)),
        Vec2::from_array(offset),
    );
    let flip = Affine2::from_mat2_translation(Mat2::from_diagonal(Vec2::new(1.0, -1.0)), Vec2::Y);
    flip * trs * flip
}
