//! Environments from the `environment` setting's text (`scene::environment`):
//! a colour or gradient spelled out, or an equirectangular map file —
//! Radiance `.hdr` (through `image`), OpenEXR `.exr` (through `exr`: the
//! first layer's R, G, B, as linear radiance), or `.png`/`.jpg` (sRGB,
//! made linear). The size is checked before the texels are decoded
//! (`image`'s limits; the EXR header): a missing file is [`Error::Io`], a
//! map that is not 2:1 or does not decode [`Error::Parse`] naming the file,
//! one past [`MAX_ENVIRONMENT_WIDTH`] [`Error::Limits`].

use std::path::Path;

use glam::Vec3;

use crate::error::{Error, Result};
use crate::scene::environment::{
    check_map_size, parse_sky, Environment, EquirectMap, Sky, MAX_ENVIRONMENT_WIDTH,
};

/// The environment `text` names (a colour, `gradient:…`, or a map file),
/// lighting diffuse surfaces with strength `light`.
pub fn load_environment(text: &str, light: f32) -> Result<Environment> {
    let sky = match parse_sky(text)? {
        Some(sky) => sky,
        None => Sky::Map(load_map(Path::new(text))?),
    };
    Ok(Environment::new(text, sky, light))
}

/// Reads an equirectangular map file (by its extension).
pub fn load_map(path: &Path) -> Result<EquirectMap> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    // A missing file is reported as such before its kind is.
    std::fs::metadata(path).map_err(|e| Error::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    match ext.as_str() {
        "exr" => load_exr(path),
        "hdr" | "png" | "jpg" | "jpeg" => load_image(path, ext == "hdr"),
        _ => Err(Error::parse(
            path,
            "an environment is a .hdr, .exr, .png or .jpg map, #rrggbb, r,g,b or gradient:#rrggbb,#rrggbb",
        )),
    }
}

/// A map's size checked, the error naming the file.
fn checked(path: &Path, width: u32, height: u32) -> Result<()> {
    check_map_size(width, height).map_err(|e| match e {
        Error::Limits(m) => Error::Limits(format!("{}: {m}", path.display())),
        other => Error::parse(path, other.to_string()),
    })
}

fn load_image(path: &Path, hdr: bool) -> Result<EquirectMap> {
    let io = |e: std::io::Error| Error::Io {
        path: path.to_path_buf(),
        source: e,
    };
    let mut reader = image::ImageReader::open(path)
        .map_err(io)?
        .with_guessed_format()
        .map_err(io)?;
    let (w, h) = reader
        .into_dimensions()
        .map_err(|e| Error::parse(path, format!("not a readable image: {e}")))?;
    checked(path, w, h)?;
    reader = image::ImageReader::open(path)
        .map_err(io)?
        .with_guessed_format()
        .map_err(io)?;
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_ENVIRONMENT_WIDTH);
    limits.max_image_height = Some(MAX_ENVIRONMENT_WIDTH / 2);
    reader.limits(limits);
    let img = reader.decode().map_err(|e| match e {
        image::ImageError::IoError(e) => io(e),
        image::ImageError::Limits(e) => Error::Limits(format!("{}: {e}", path.display())),
        e => Error::parse(path, format!("not a readable image: {e}")),
    })?;
    let texels = if hdr {
        img.into_rgb32f()
            .pixels()
            .map(|p| Vec3::from_array(p.0))
            .collect()
    } else {
        img.into_rgb8()
            .pixels()
            .map(|p| Vec3::from_array(p.0.map(|c| crate::color::srgb_to_linear(c as f32 / 255.0))))
            .collect()
    };
    EquirectMap::new(w, h, texels).map_err(|e| Error::parse(path, e.to_string()))
}

fn load_exr(path: &Path) -> Result<EquirectMap> {
    let bad = |e: exr::error::Error| match e {
        exr::error::Error::Io(e) => Error::Io {
            path: path.to_path_buf(),
            source: e,
        },
        e => Error::parse(path, format!("not a readable OpenEXR image: {e}")),
    };
    let meta = exr::meta::MetaData::read_from_file(path, false).map_err(bad)?;
    let header = meta
        .headers
        .first()
        .ok_or_else(|| Error::parse(path, "an OpenEXR file without a layer"))?;
    let size = header.layer_size;
    let side = |n: usize| u32::try_from(n).unwrap_or(u32::MAX);
    checked(path, side(size.0), side(size.1))?;
    let image = exr::prelude::read_first_rgba_layer_from_file(
        path,
        |res, _| (res.0, vec![Vec3::ZERO; res.0 * res.1]),
        |(w, px): &mut (usize, Vec<Vec3>), pos, (r, g, b, _a): (f32, f32, f32, f32)| {
            px[pos.1 * *w + pos.0] = Vec3::new(r, g, b);
        },
    )
    .map_err(bad)?;
    let layer = &image.layer_data;
    let (w, h) = (side(layer.size.0), side(layer.size.1));
    checked(path, w, h)?;
    EquirectMap::new(w, h, layer.channel_data.pixels.1.clone())
        .map_err(|e| Error::parse(path, e.to_string()))
}
