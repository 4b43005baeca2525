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
//!
//! **Sampling.** Texel centres sit at half-integers: texel `(i, j)` of a
//! `w × h` level covers `u ∈ [i/w, (i+1)/w)` and rows `1 − v ∈ [j/h,
//! (j+1)/h)`. Nearest takes the texel containing the point; bilinear weighs
//! the four texels around it; trilinear blends bilinear lookups in the two
//! mip levels around the level of detail `λ = log2 ρ`, with `ρ` the larger
//! of the lengths of `∂(u w, v h)/∂x` and `∂(u w, v h)/∂y`, the screen-space
//! derivatives in texels (OpenGL's scale factor). `λ ≤ 0` is magnification
//! (`mag_filter`), `λ > 0` minification (`min_filter`); as in OpenGL, a
//! `Nearest` or `Bilinear` minification filter reads level 0 only.
//!
//! **Mip pyramid.** Built once, when the texture is made: level `k + 1`
//! has `max(1, ⌊w_k / 2⌋) × max(1, ⌊h_k / 2⌋)` texels, each the exact
//! box-filter average (in linear space) of the part of level `k` it covers,
//! so odd sizes are weighed by fractional overlap (a texel of a 3-wide
//! level straddling two destination texels gives half to each). Every level
//! keeps the mean of level 0.
//!
//! **Procedural textures** ([`Texture::checker`], [`Texture::grid`]) are
//! baked at a resolution and then sampled like images, so they are
//! filtered and mip-mapped as any other texture.

use std::path::Path;
use std::sync::Arc;

use glam::{Affine2, Vec2, Vec3, Vec4};

use crate::error::{Error, Result};

/// The largest texture side accepted.
pub const MAX_TEXTURE_SIDE: u32 = 16384;

/// The most texels a texture may have (8192², 64 Mi): its linear texels and
/// mip pyramid take about 1.4 GB. Checked from the image's header, before
/// it is decoded.
pub const MAX_TEXTURE_PIXELS: u64 = 1 << 26;

/// The most memory the image decoder may allocate for one image (the
/// decoded pixels of the largest texture at 16 bits a channel, and some).
pub const MAX_DECODE_BYTES: u64 = 640 << 20;

/// Decodes an encoded PNG or JPEG (`what` names it in messages) into 8-bit
/// RGBA, checking its size against [`MAX_TEXTURE_SIDE`] and
/// [`MAX_TEXTURE_PIXELS`] from its header before decoding, and the
/// decoder's allocations against [`MAX_DECODE_BYTES`] (`image::Limits`).
/// Errors are [`Error::Limits`] for a size beyond the caps and
/// [`Error::Parse`] for anything that is not a readable image.
pub fn decode_rgba8(what: &std::path::Path, bytes: &[u8]) -> Result<image::RgbaImage> {
    use image::ImageDecoder;
    let bad = |e: String| Error::parse(what, format!("not a readable PNG or JPEG image: {e}"));
    let reader = image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| bad(e.to_string()))?;
    let mut decoder = reader.into_decoder().map_err(|e| bad(e.to_string()))?;
    let (w, h) = decoder.dimensions();
    if w > MAX_TEXTURE_SIDE
        || h > MAX_TEXTURE_SIDE
        || u64::from(w) * u64::from(h) > MAX_TEXTURE_PIXELS
    {
        return Err(Error::Limits(format!(
            "{}: a {w}×{h} image exceeds the texture limits ({MAX_TEXTURE_SIDE} a side, \
             {MAX_TEXTURE_PIXELS} texels)",
            what.display()
        )));
    }
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_TEXTURE_SIDE);
    limits.max_image_height = Some(MAX_TEXTURE_SIDE);
    limits.max_alloc = Some(MAX_DECODE_BYTES);
    decoder.set_limits(limits).map_err(|e| match e {
        image::ImageError::Limits(e) => Error::Limits(format!("{}: {e}", what.display())),
        e => bad(e.to_string()),
    })?;
    let img = image::DynamicImage::from_decoder(decoder).map_err(|e| match e {
        image::ImageError::Limits(e) => Error::Limits(format!("{}: {e}", what.display())),
        e => bad(e.to_string()),
    })?;
    Ok(img.into_rgba8())
}

/// An image texture: linear RGBA texels, row by row from the top.
#[derive(Clone, Debug)]
pub struct Texture {
    name: String,
    width: u32,
    height: u32,
    /// The mip pyramid; `levels[0]` is the image itself.
    levels: Vec<Level>,
}

/// One level of the mip pyramid.
#[derive(Clone, Debug)]
struct Level {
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
        Ok(Texture::with_pyramid(name, width, height, texels))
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
        Ok(Texture::with_pyramid(name, width, height, texels))
    }

    fn with_pyramid(name: &str, width: u32, height: u32, texels: Vec<Vec4>) -> Texture {
        let mut levels = vec![Level {
            width,
            height,
            texels,
        }];
        while let Some(next) = levels.last().and_then(Level::half) {
            levels.push(next);
        }
        Texture {
            name: name.to_string(),
            width,
            height,
            levels,
        }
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
        self.level_texel(0, x, y)
    }

    /// The number of mip levels (1 for a 1×1 texture; `⌊log2 max(w, h)⌋ + 1`).
    pub fn level_count(&self) -> usize {
        self.levels.len()
    }

    /// The size of mip level `level` (in range).
    pub fn level_size(&self, level: usize) -> (u32, u32) {
        let l = &self.levels[level];
        (l.width, l.height)
    }

    /// The texel of mip level `level` at column `x`, row `y` (all in range).
    pub fn level_texel(&self, level: usize, x: u32, y: u32) -> Vec4 {
        let l = &self.levels[level];
        l.texels[y as usize * l.width as usize + x as usize]
    }

    /// Reads a PNG or JPEG file (colour taken as sRGB, alpha linear). A
    /// missing or unreadable file is [`Error::Io`]; a file that is not a
    /// decodable image, or larger than [`MAX_TEXTURE_SIDE`], is
    /// [`Error::Parse`] naming it.
    pub fn load(path: &Path) -> Result<Texture> {
        let bytes = crate::scene::load::read_file(path)?;
        Texture::decode(path, &bytes)
    }

    /// Decodes an encoded PNG or JPEG held in memory ([`decode_rgba8`]);
    /// `path` names it (its file name is the texture's name).
    pub fn decode(path: &Path, bytes: &[u8]) -> Result<Texture> {
        let img = decode_rgba8(path, bytes)?;
        let name = path.file_name().map_or_else(
            || path.display().to_string(),
            |n| n.to_string_lossy().into(),
        );
        Texture::from_rgba8(&name, img.width(), img.height(), img.as_raw(), true)
    }

    /// A checkerboard of `n × n` squares (`n ≥ 1`) alternating linear
    /// colours `a` (at the top-left) and `b`, baked at `size × size` texels
    /// (`size` a multiple of `n`, so each square is whole texels).
    pub fn checker(n: u32, a: Vec3, b: Vec3, size: u32) -> Result<Texture> {
        check_cells("checker", n, size)?;
        let cell = size / n;
        let texels = (0..size * size)
            .map(|i| {
                let (x, y) = (i % size / cell, i / size / cell);
                if (x + y) % 2 == 0 { a } else { b }.extend(1.0)
            })
            .collect();
        Texture::from_linear(&format!("checker {n}x{n}"), size, size, texels)
    }

    /// A grid of `n × n` cells: lines of `line_width` texels in linear
    /// colour `line`, centred on the cell borders (the texture's edges carry
    /// half a line each, so repeated copies join into whole lines), on
    /// `background`; baked at `size × size` texels (`size` a multiple of
    /// `n`, `line_width` at most a cell).
    pub fn grid(
        n: u32,
        line: Vec3,
        background: Vec3,
        size: u32,
        line_width: u32,
    ) -> Result<Texture> {
        check_cells("grid", n, size)?;
        let cell = size / n;
        if line_width == 0 || line_width > cell {
            return Err(Error::invalid(format!(
                "grid texture: line width {line_width} must be 1..={cell} texels"
            )));
        }
        let (lo, hi) = (line_width / 2, cell - (line_width - line_width / 2));
        let on = |c: u32| {
            let k = c % cell;
            k < lo || k >= hi
        };
        let texels = (0..size * size)
            .map(|i| {
                if on(i % size) || on(i / size) {
                    line
                } else {
                    background
                }
                .extend(1.0)
            })
            .collect();
        Texture::from_linear(&format!("grid {n}x{n}"), size, size, texels)
    }

    /// The level of detail `λ = log2 ρ` for screen-space derivatives of
    /// `(u, v)` along x and y (see the module docs); `−∞` for zero
    /// derivatives, and 0 when they are not finite.
    pub fn lod(&self, duv_dx: Vec2, duv_dy: Vec2) -> f32 {
        let size = Vec2::new(self.width as f32, self.height as f32);
        let rho = (duv_dx * size).length().max((duv_dy * size).length());
        if rho.is_finite() {
            rho.log2()
        } else {
            0.0
        }
    }

    /// The filtered colour at `uv` for level of detail `lod`.
    pub fn sample(&self, uv: Vec2, lod: f32, sampler: &Sampler) -> Vec4 {
        let wrap = (sampler.wrap_u, sampler.wrap_v);
        let uv = if uv.is_finite() { uv } else { Vec2::ZERO };
        // NaN compares false: a NaN level of detail is magnification.
        let filter = if lod > 0.0 {
            sampler.min_filter
        } else {
            sampler.mag_filter
        };
        match filter {
            Filter::Nearest => self.nearest(0, uv, wrap),
            Filter::Bilinear => self.bilinear(0, uv, wrap),
            Filter::Trilinear if lod <= 0.0 => self.bilinear(0, uv, wrap),
            Filter::Trilinear => {
                let top = (self.levels.len() - 1) as f32;
                let l = lod.min(top);
                let l0 = l.floor();
                let f = l - l0;
                let a = self.bilinear(l0 as usize, uv, wrap);
                if f == 0.0 {
                    return a;
                }
                let b = self.bilinear((l0 as usize + 1).min(self.levels.len() - 1), uv, wrap);
                a + (b - a) * f
            }
        }
    }

    /// The texel of `level` containing `uv` (row `1 − v`), after wrapping.
    pub fn nearest(&self, level: usize, uv: Vec2, wrap: (Wrap, Wrap)) -> Vec4 {
        let l = &self.levels[level];
        let x = wrap_index((uv.x as f64 * l.width as f64).floor(), l.width, wrap.0);
        let y = wrap_index(
            ((1.0 - uv.y as f64) * l.height as f64).floor(),
            l.height,
            wrap.1,
        );
        l.texels[y as usize * l.width as usize + x as usize]
    }

    /// Bilinear interpolation of the four texels of `level` around `uv`,
    /// each wrapped on its own (so `Repeat` blends across the seam).
    pub fn bilinear(&self, level: usize, uv: Vec2, wrap: (Wrap, Wrap)) -> Vec4 {
        let l = &self.levels[level];
        // In f64: uvs of thousands (a tiled floor) keep their fraction.
        let s = uv.x as f64 * l.width as f64 - 0.5;
        let t = (1.0 - uv.y as f64) * l.height as f64 - 0.5;
        let (x0, y0) = (s.floor(), t.floor());
        let (fx, fy) = ((s - x0) as f32, (t - y0) as f32);
        let xs = [
            wrap_index(x0, l.width, wrap.0),
            wrap_index(x0 + 1.0, l.width, wrap.0),
        ];
        let ys = [
            wrap_index(y0, l.height, wrap.1),
            wrap_index(y0 + 1.0, l.height, wrap.1),
        ];
        let at = |x: u32, y: u32| l.texels[y as usize * l.width as usize + x as usize];
        let top = at(xs[0], ys[0]) * (1.0 - fx) + at(xs[1], ys[0]) * fx;
        let bottom = at(xs[0], ys[1]) * (1.0 - fx) + at(xs[1], ys[1]) * fx;
        top * (1.0 - fy) + bottom * fy
    }
}

/// A texel index `i` (a whole number, possibly far outside) wrapped into
/// `0..n`. Mirror is OpenGL's MIRRORED_REPEAT: `…, 1, 0 | 0, 1, …, n−1 |
/// n−1, …`.
fn wrap_index(i: f64, n: u32, wrap: Wrap) -> u32 {
    let n = n as i64;
    // Beyond ±2^62 texels the clamp keeps the conversion defined.
    let i = i.clamp(-4.0e18, 4.0e18) as i64;
    let w = match wrap {
        Wrap::Repeat => i.rem_euclid(n),
        Wrap::Clamp => i.clamp(0, n - 1),
        Wrap::Mirror => {
            let m = i.rem_euclid(2 * n);
            if m >= n {
                2 * n - 1 - m
            } else {
                m
            }
        }
    };
    w as u32
}

fn check_cells(what: &str, n: u32, size: u32) -> Result<()> {
    if n == 0 || size == 0 || !size.is_multiple_of(n) || size > MAX_TEXTURE_SIDE {
        return Err(Error::invalid(format!(
            "{what} texture: {n} cells must divide the size {size} (1..={MAX_TEXTURE_SIDE})"
        )));
    }
    Ok(())
}

impl Level {
    /// The next level down: half the size (at least 1), each texel the box
    /// average of the region of `self` it covers, one axis at a time.
    fn half(&self) -> Option<Level> {
        if self.width == 1 && self.height == 1 {
            return None;
        }
        let (w, h) = (self.width as usize, self.height as usize);
        let (nw, nh) = ((w / 2).max(1), (h / 2).max(1));
        // Rows first: w → nw columns in each row.
        let mut rows = vec![Vec4::ZERO; nw * h];
        for y in 0..h {
            box_1d(
                &self.texels[y * w..(y + 1) * w],
                1,
                &mut rows[y * nw..],
                1,
                w,
                nw,
            );
        }
        let mut out = vec![Vec4::ZERO; nw * nh];
        for x in 0..nw {
            box_1d(&rows[x..], nw, &mut out[x..], nw, h, nh);
        }
        Some(Level {
            width: nw as u32,
            height: nh as u32,
            texels: out,
        })
    }
}

/// Box-filters `n` samples (stride `ss`) down to `m ≤ n` (stride `ds`):
/// output `i` averages the source interval `[i n/m, (i+1) n/m)`, a sample
/// cut by an interval end counted by the part inside.
fn box_1d(src: &[Vec4], ss: usize, dst: &mut [Vec4], ds: usize, n: usize, m: usize) {
    if n == m {
        for i in 0..n {
            dst[i * ds] = src[i * ss];
        }
        return;
    }
    for i in 0..m {
        // Interval ends in units of 1/m source samples (exact integers).
        let (a, b) = (i * n, (i + 1) * n);
        let mut acc = Vec4::ZERO;
        for k in a / m..b.div_ceil(m) {
            let lo = (k * m).max(a);
            let hi = ((k + 1) * m).min(b);
            acc += src[k * ss] * (hi - lo) as f32;
        }
        dst[i * ds] = acc / n as f32;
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

crate::named_words!(
    Filter,
    "texture filter",
    [
        ("nearest", Filter::Nearest),
        ("bilinear", Filter::Bilinear),
        ("trilinear", Filter::Trilinear),
    ]
);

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

crate::named_words!(
    Wrap,
    "texture wrap",
    [
        ("repeat", Wrap::Repeat),
        ("clamp", Wrap::Clamp),
        ("mirror", Wrap::Mirror),
    ]
);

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

    /// The filtered colour at surface coordinates `uv` whose screen-space
    /// derivatives (per pixel along x and y) are `duv_dx`, `duv_dy`: the
    /// transform applied to all three (its linear part to the
    /// derivatives), the level of detail from the derivatives.
    pub fn sample(&self, uv: Vec2, duv_dx: Vec2, duv_dy: Vec2) -> Vec4 {
        let m = self.transform.matrix2;
        let lod = self.texture.lod(m * duv_dx, m * duv_dy);
        self.texture
            .sample(self.transform.transform_point2(uv), lod, &self.sampler)
    }
}

/// A surface point's texture coordinates and their screen-space
/// derivatives, what a texture lookup needs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UvFootprint {
    /// `(u, v)` at the point.
    pub uv: Vec2,
    /// `∂(u, v)/∂x` per pixel.
    pub duv_dx: Vec2,
    /// `∂(u, v)/∂y` per pixel.
    pub duv_dy: Vec2,
}

impl super::Material {
    /// Whether the material has a diffuse, emissive or normal map.
    pub fn has_textures(&self) -> bool {
        self.diffuse_map.is_some() || self.emissive_map.is_some() || self.normal_map.is_some()
    }

    /// The diffuse map's colour at the point (white without a map).
    pub fn diffuse_texel(&self, at: &UvFootprint) -> Vec4 {
        match &self.diffuse_map {
            Some(map) => map.sample(at.uv, at.duv_dx, at.duv_dy),
            None => Vec4::ONE,
        }
    }

    /// The material at one surface point, its maps looked up: the diffuse
    /// map's colour multiplies `ambient` and `diffuse` (and its alpha
    /// `opacity`, unless the alpha mode is opaque), the emissive map's
    /// multiplies `emissive`. The copy has no name and no maps (it is made
    /// per pixel and must not allocate).
    pub fn textured(&self, at: &UvFootprint) -> super::Material {
        let mut m = super::Material {
            name: String::new(),
            diffuse_map: None,
            emissive_map: None,
            normal_map: None,
            ..*self
        };
        if let Some(map) = &self.diffuse_map {
            let c = map.sample(at.uv, at.duv_dx, at.duv_dy);
            m.ambient *= c.truncate();
            m.diffuse *= c.truncate();
            if self.alpha_mode != super::AlphaMode::Opaque {
                m.opacity *= c.w;
            }
        }
        if let Some(map) = &self.emissive_map {
            m.emissive *= map.sample(at.uv, at.duv_dx, at.duv_dy).truncate();
        }
        m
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

impl super::Sphere {
    /// The sphere's natural texture coordinates at (or in the direction of)
    /// world point `p`: longitude and latitude, as `geometry::procedural::
    /// uv_sphere` lays them out, so the ray tracer's exact sphere and the
    /// rasterizer's tessellation show a texture alike: `u = φ / 2π` with
    /// `φ` counter-clockwise about +y from +x, `v = 1 − θ / π` with `θ` from
    /// the north pole (v = 1 at the top, 0 at the bottom).
    pub fn uv_at(&self, p: Vec3) -> Vec2 {
        let d = (p - self.center).normalize_or(Vec3::Y);
        let phi = (-d.z).atan2(d.x).rem_euclid(std::f32::consts::TAU);
        let theta = d.y.clamp(-1.0, 1.0).acos();
        Vec2::new(
            phi / std::f32::consts::TAU,
            1.0 - theta / std::f32::consts::PI,
        )
    }
}

impl super::Plane {
    /// The plane's tangent frame `(origin, t_u, t_v)`: the plane's point
    /// nearest the world origin and the images of +x and −z under the
    /// shortest rotation taking +y to the normal (for a floor facing +y,
    /// `u = x`, `v = −z`, as `geometry::procedural::plane` lays them out).
    pub fn tangent_frame(&self) -> (Vec3, Vec3, Vec3) {
        let n = self.normal.normalize_or(Vec3::Y);
        let origin = n * n.dot(self.point);
        let r = glam::Quat::from_rotation_arc(Vec3::Y, n);
        (origin, r * Vec3::X, r * -Vec3::Z)
    }

    /// Texture coordinates of world point `p` in the tangent frame, one
    /// unit of `u` or `v` per world unit.
    pub fn uv_at(&self, p: Vec3) -> Vec2 {
        let (o, tu, tv) = self.tangent_frame();
        Vec2::new((p - o).dot(tu), (p - o).dot(tv))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{AlphaMode, Material, Plane, Sphere};

    fn rgba(v: &[[f32; 4]]) -> Vec<Vec4> {
        v.iter().map(|&c| Vec4::from_array(c)).collect()
    }

    /// 2×2: A B on the top row, C D below.
    fn quad() -> Texture {
        let t = rgba(&[
            [1.0, 0.0, 0.0, 1.0],
            [0.0, 1.0, 0.0, 1.0],
            [0.0, 0.0, 1.0, 1.0],
            [1.0, 1.0, 1.0, 0.0],
        ]);
        Texture::from_linear("quad", 2, 2, t).unwrap()
    }

    /// 4×1 whose red channel is the column index.
    fn ramp() -> Texture {
        let t = (0..4).map(|i| Vec4::new(i as f32, 0.0, 0.0, 1.0)).collect();
        Texture::from_linear("ramp", 4, 1, t).unwrap()
    }

    const ALL: [Wrap; 3] = [Wrap::Repeat, Wrap::Clamp, Wrap::Mirror];

    #[test]
    fn nearest_reads_the_texel_containing_the_point_with_v_up() {
        let t = quad();
        let w = (Wrap::Repeat, Wrap::Repeat);
        // v = 0.75 is the top row (row 0), v = 0.25 the bottom.
        assert_eq!(t.nearest(0, Vec2::new(0.25, 0.75), w), t.texel(0, 0));
        assert_eq!(t.nearest(0, Vec2::new(0.75, 0.75), w), t.texel(1, 0));
        assert_eq!(t.nearest(0, Vec2::new(0.25, 0.25), w), t.texel(0, 1));
        assert_eq!(t.nearest(0, Vec2::new(0.99, 0.01), w), t.texel(1, 1));
        assert_eq!(t.texel(1, 1), Vec4::new(1.0, 1.0, 1.0, 0.0));
    }

    #[test]
    fn nearest_wraps_negative_and_large_coordinates_by_hand() {
        let t = ramp();
        // (u, expected column for repeat, clamp, mirror); column = ⌊4u⌋ wrapped.
        let cases = [
            (0.6, [2, 2, 2]),
            (-0.1, [3, 0, 0]), // ⌊−0.4⌋ = −1
            (-0.6, [1, 0, 2]), // ⌊−2.4⌋ = −3: mirror reads u = 0.6
            (1.3, [1, 3, 2]),  // ⌊5.2⌋ = 5: mirror reads u = 0.7
            (-1.3, [2, 0, 2]), // ⌊−5.2⌋ = −6: mirror: −6 mod 8 = 2
            (2.1, [0, 3, 0]),  // ⌊8.4⌋ = 8: mirror period is 8 texels
            (1e6 + 0.3, [1, 3, 1]),
        ];
        for (u, want) in cases {
            for (w, col) in ALL.into_iter().zip(want) {
                let got = t.nearest(0, Vec2::new(u as f32, 0.5), (w, w)).x;
                assert_eq!(got, col as f32, "u = {u}, {w:?}");
            }
        }
    }

    #[test]
    fn bilinear_at_known_positions() {
        let t = quad();
        let [a, b, c, d] = [t.texel(0, 0), t.texel(1, 0), t.texel(0, 1), t.texel(1, 1)];
        let clamp = (Wrap::Clamp, Wrap::Clamp);
        let close = |x: Vec4, y: Vec4| (x - y).abs().max_element() < 1e-6;
        // At a texel centre: the texel.
        assert!(close(t.bilinear(0, Vec2::new(0.25, 0.75), clamp), a));
        // Between two centres: their mean; at the middle: the mean of all four.
        assert!(close(
            t.bilinear(0, Vec2::new(0.5, 0.75), clamp),
            (a + b) / 2.0
        ));
        assert!(close(
            t.bilinear(0, Vec2::new(0.5, 0.5), clamp),
            (a + b + c + d) / 4.0
        ));
        // A quarter of the way from A's centre to B's (u = 0.25 + 0.125).
        assert!(close(
            t.bilinear(0, Vec2::new(0.375, 0.75), clamp),
            a * 0.75 + b * 0.25
        ));
        // At the left edge: clamp holds A, repeat blends with B across the
        // seam, mirror reflects A onto itself.
        let edge = Vec2::new(0.0, 0.75);
        assert!(close(t.bilinear(0, edge, clamp), a));
        let rep = (Wrap::Repeat, Wrap::Repeat);
        assert!(close(t.bilinear(0, edge, rep), (a + b) / 2.0));
        let mir = (Wrap::Mirror, Wrap::Mirror);
        assert!(close(t.bilinear(0, edge, mir), a));
        // Far outside, repeat is periodic: u − 7 samples as u.
        let far = t.bilinear(0, Vec2::new(0.375 - 7.0, 0.75 + 3.0), rep);
        assert!(close(far, a * 0.75 + b * 0.25));
        // Mirror at u = −0.375 reads u = 0.375.
        assert!(close(
            t.bilinear(0, Vec2::new(-0.375, 0.75), mir),
            a * 0.75 + b * 0.25
        ));
    }

    #[test]
    fn pyramid_levels_average_blocks_and_keep_the_mean() {
        // 4×4 with texel value 16y + x in red.
        let t4 = Texture::from_linear(
            "t",
            4,
            4,
            (0..16)
                .map(|i| Vec4::new(i as f32, 0.0, 0.0, 1.0))
                .collect(),
        )
        .unwrap();
        assert_eq!(t4.level_count(), 3);
        assert_eq!(t4.level_size(1), (2, 2));
        // Level 1 texel (1, 0) averages texels 2, 3, 6, 7.
        assert_eq!(t4.level_texel(1, 1, 0).x, (2.0 + 3.0 + 6.0 + 7.0) / 4.0);
        assert_eq!(t4.level_texel(2, 0, 0).x, 7.5);
        // Odd sizes: 3×1 → 1×1 is the mean of the three texels; 5 wide → 2:
        // the middle texel counts half to each side.
        let t3 = Texture::from_linear("t", 3, 1, rgba(&[[3.0; 4], [6.0; 4], [12.0; 4]])).unwrap();
        assert_eq!(t3.level_count(), 2);
        assert_eq!(t3.level_texel(1, 0, 0).x, 7.0);
        let t5 = Texture::from_linear("t", 5, 1, (0..5).map(|i| Vec4::splat(i as f32)).collect())
            .unwrap();
        assert_eq!(t5.level_size(1), (2, 1));
        assert!((t5.level_texel(1, 0, 0).x - (0.0 + 1.0 + 0.5 * 2.0) / 2.5).abs() < 1e-6);
        assert!((t5.level_texel(1, 1, 0).x - (0.5 * 2.0 + 3.0 + 4.0) / 2.5).abs() < 1e-6);
        // A 7×5 texture of scattered values: every level has level 0's mean.
        let texels: Vec<Vec4> = (0..35u32)
            .map(|i| Vec4::splat(((i * 37 + 11) % 17) as f32))
            .collect();
        let mean0 = texels.iter().sum::<Vec4>().x / 35.0;
        let t = Texture::from_linear("t", 7, 5, texels).unwrap();
        assert_eq!(
            (0..t.level_count())
                .map(|l| t.level_size(l))
                .collect::<Vec<_>>(),
            vec![(7, 5), (3, 2), (1, 1)]
        );
        for l in 0..t.level_count() {
            let (w, h) = t.level_size(l);
            let sum: f32 = (0..h)
                .flat_map(|y| (0..w).map(move |x| (x, y)))
                .map(|(x, y)| t.level_texel(l, x, y).x)
                .sum();
            assert!((sum / (w * h) as f32 - mean0).abs() < 1e-4, "level {l}");
        }
    }

    #[test]
    fn level_of_detail_from_derivatives_picks_the_level() {
        // A one-texel checker of 0 and 1: level 0 alternates, level 1 on is 0.5.
        let t = Arc::new(Texture::checker(256, Vec3::ZERO, Vec3::ONE, 256).unwrap());
        // 4 texels per pixel along x, 1 along y: ρ = 4, λ = 2.
        assert_eq!(
            t.lod(Vec2::new(4.0 / 256.0, 0.0), Vec2::new(0.0, 1.0 / 256.0)),
            2.0
        );
        // ρ is the longer of the two derivative vectors, in texels.
        assert!((t.lod(Vec2::new(3.0, 4.0) / 256.0, Vec2::ZERO) - 5f32.log2()).abs() < 1e-6);
        assert_eq!(t.lod(Vec2::ZERO, Vec2::ZERO), f32::NEG_INFINITY);
        let map = TextureMap::new(t.clone());
        let centre = Vec2::new(0.5 / 256.0, 1.0 - 0.5 / 256.0); // texel (0, 0)
                                                                // Magnified (ρ = 1/2): level 0, bilinear, the texel itself.
        let mag = map.sample(centre, Vec2::new(0.5 / 256.0, 0.0), Vec2::ZERO);
        assert_eq!(mag.x, 0.0);
        // ρ = 2: level 1, uniform grey; ρ = 1.5 blends level 0 (λ = 0.585).
        let min = map.sample(centre, Vec2::new(2.0 / 256.0, 0.0), Vec2::ZERO);
        assert!((min.x - 0.5).abs() < 1e-6, "{min}");
        let between = map.sample(centre, Vec2::new(1.5 / 256.0, 0.0), Vec2::ZERO);
        assert!((between.x - 0.5 * 1.5f32.log2()).abs() < 1e-5, "{between}");
        // Nearest and bilinear minification read level 0 only.
        let mut near = map.clone();
        near.sampler.min_filter = Filter::Nearest;
        assert_eq!(
            near.sample(centre, Vec2::new(8.0 / 256.0, 0.0), Vec2::ZERO)
                .x,
            0.0
        );
        // The transform scales the derivatives: a 2× scale doubles ρ.
        let mut scaled = map.clone();
        scaled.transform = Affine2::from_scale(Vec2::splat(2.0));
        let s = scaled.sample(centre / 2.0, Vec2::new(1.0 / 256.0, 0.0), Vec2::ZERO);
        assert!((s.x - 0.5).abs() < 1e-6, "{s}");
        // Past the top level, the top level (the mean).
        assert_eq!(t.sample(centre, 40.0, &Sampler::default()).x, 0.5);
    }

    #[test]
    fn procedural_checker_and_grid() {
        let (a, b) = (Vec3::X, Vec3::Y);
        let c = Texture::checker(2, a, b, 4).unwrap();
        assert_eq!(c.texel(0, 0).truncate(), a);
        assert_eq!(c.texel(1, 1).truncate(), a);
        assert_eq!(c.texel(2, 0).truncate(), b);
        assert_eq!(c.texel(0, 3).truncate(), b);
        assert_eq!(c.texel(3, 3).truncate(), a);
        let g = Texture::grid(2, a, b, 8, 2).unwrap();
        // Cells of 4 texels: lines on texels 0 and 3 of each cell.
        let row: Vec<bool> = (0..8).map(|x| g.texel(x, 1).truncate() == a).collect();
        assert_eq!(row, [true, false, false, true, true, false, false, true]);
        assert_eq!(g.texel(1, 0).truncate(), a);
        assert!(Texture::checker(3, a, b, 8).is_err());
        assert!(Texture::checker(0, a, b, 8).is_err());
        assert!(Texture::grid(2, a, b, 8, 5).is_err());
    }

    #[test]
    fn textured_material_multiplies_ambient_diffuse_and_alpha_when_blending() {
        let map = TextureMap::new(Arc::new(quad()));
        let mut m = Material::plastic(Vec3::splat(0.5));
        m.opacity = 0.8;
        m.diffuse_map = Some(map);
        // Texel D: white, alpha 0.
        let at = UvFootprint {
            uv: Vec2::new(0.75, 0.25),
            ..Default::default()
        };
        let t = m.textured(&at);
        assert_eq!(t.diffuse, Vec3::splat(0.5));
        assert_eq!(t.opacity, 0.8);
        assert!(t.diffuse_map.is_none() && t.name.is_empty());
        let at_a = UvFootprint {
            uv: Vec2::new(0.25, 0.75),
            ..Default::default()
        };
        assert_eq!(m.textured(&at_a).ambient, Vec3::new(0.5, 0.0, 0.0));
        m.alpha_mode = AlphaMode::Blend;
        assert_eq!(m.textured(&at).opacity, 0.0);
        assert_eq!(m.textured(&at).specular, m.specular);
    }

    #[test]
    fn load_errors_name_the_file() {
        let dir = std::env::temp_dir().join(format!("pinhole-tex-unit-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let missing = dir.join("missing.png");
        assert!(matches!(Texture::load(&missing), Err(Error::Io { .. })));
        let bad = dir.join("bad.png");
        std::fs::write(&bad, b"not a png at all").unwrap();
        let e = Texture::load(&bad).unwrap_err();
        assert!(matches!(e, Error::Parse { .. }), "{e}");
        assert!(e.to_string().contains("bad.png"), "{e}");
        // A real 2×1 PNG: sRGB 188 decodes to linear 0.5.
        let ok = dir.join("ok.png");
        image::RgbaImage::from_raw(2, 1, vec![188, 0, 255, 255, 0, 0, 0, 128])
            .unwrap()
            .save(&ok)
            .unwrap();
        let t = Texture::load(&ok).unwrap();
        assert_eq!((t.width(), t.height(), t.name()), (2, 1, "ok.png"));
        assert!((t.texel(0, 0).x - 0.5).abs() < 3e-3);
        assert_eq!(t.texel(0, 0).z, 1.0);
        assert!((t.texel(1, 0).w - 128.0 / 255.0).abs() < 1e-6);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn sphere_uvs_match_the_tessellation() {
        let s = Sphere {
            name: "s".into(),
            center: Vec3::new(1.0, 2.0, 3.0),
            radius: 2.0,
            material: Material::default(),
        };
        let mesh = crate::geometry::procedural::uv_sphere(2.0, 16, 8).unwrap();
        for (p, uv) in mesh.positions.iter().zip(&mesh.uvs) {
            // Poles (any u) and the seam (u = 0 or 1) are excluded.
            if uv.y <= 0.0 || uv.y >= 1.0 || uv.x <= 0.0 || uv.x >= 1.0 {
                continue;
            }
            let got = s.uv_at(*p + s.center);
            assert!((got - *uv).length() < 1e-5, "{p}: {got} vs {uv}");
        }
    }

    #[test]
    fn plane_uvs_are_tangent_frame_coordinates() {
        let floor = Plane {
            name: "f".into(),
            point: Vec3::new(3.0, 0.0, 4.0),
            normal: Vec3::Y,
            material: Material::default(),
        };
        assert!((floor.uv_at(Vec3::new(2.0, 0.0, -5.0)) - Vec2::new(2.0, 5.0)).length() < 1e-6);
        let tilted = Plane {
            normal: Vec3::new(1.0, 2.0, -0.5).normalize(),
            ..floor
        };
        let (o, tu, tv) = tilted.tangent_frame();
        assert!(tu.dot(tilted.normal).abs() < 1e-6 && tv.dot(tilted.normal).abs() < 1e-6);
        assert!(tu.dot(tv).abs() < 1e-6);
        let p = o + 1.5 * tu - 2.5 * tv + 0.3 * tilted.normal;
        assert!((tilted.uv_at(p) - Vec2::new(1.5, -2.5)).length() < 1e-5);
    }
}
