//! CMYK output for print: four separation PNGs, or one CMYK8 TIFF.
//!
//! Consumes a frame buffer; converts its sRGB 8-bit bytes (the device
//! values a printer driver gets) with [`crate::color::cmyk`]. Written
//! atomically like every writer here: all four separations or none.

use std::fs;
use std::path::{Path, PathBuf};

use super::{io_error, to_srgb8, write_atomically};
use crate::color::cmyk::cmyk8_from_rgb8;
use crate::error::{Error, Result};
use crate::frame::FrameBuffer;

/// The ink letters, in the order of the separations and of a CMYK pixel.
pub const INKS: [char; 4] = ['c', 'm', 'y', 'k'];

/// The four separation files of `prefix`: `PREFIX.c.png`, `PREFIX.m.png`,
/// `PREFIX.y.png`, `PREFIX.k.png`.
pub fn separation_paths(prefix: &Path) -> [PathBuf; 4] {
    INKS.map(|ink| {
        let mut name = prefix.as_os_str().to_owned();
        name.push(format!(".{ink}.png"));
        PathBuf::from(name)
    })
}

/// One plate per ink, as grey 8-bit images in which ink is dark: byte
/// `255 − ink` (a film positive of the plate), row-major.
pub fn separations(fb: &FrameBuffer) -> [Vec<u8>; 4] {
    separations_rgb8(&to_srgb8(fb))
}

/// [`separations`] of 8-bit sRGB bytes (R, G, B per pixel).
pub fn separations_rgb8(rgb: &[u8]) -> [Vec<u8>; 4] {
    let cmyk = cmyk8_from_rgb8(rgb);
    std::array::from_fn(|i| cmyk.chunks_exact(4).map(|p| 255 - p[i]).collect())
}

/// Writes the four separations of `fb` to [`separation_paths`]`(prefix)`;
/// returns the paths. On failure none of the four is left behind.
pub fn write_separations(fb: &FrameBuffer, prefix: &Path) -> Result<[PathBuf; 4]> {
    write_separations_rgb8(&to_srgb8(fb), fb.width, fb.height, prefix)
}

/// [`write_separations`] of a `width`×`height` image of 8-bit sRGB bytes.
pub fn write_separations_rgb8(
    rgb: &[u8],
    width: u32,
    height: u32,
    prefix: &Path,
) -> Result<[PathBuf; 4]> {
    check_len(rgb, width, height)?;
    let paths = separation_paths(prefix);
    let plates = separations_rgb8(rgb);
    for (k, (path, plate)) in paths.iter().zip(&plates).enumerate() {
        let written = write_atomically(path, |tmp| {
            image::save_buffer_with_format(
                tmp,
                plate,
                width,
                height,
                image::ColorType::L8,
                image::ImageFormat::Png,
            )
            .map_err(|e| match e {
                image::ImageError::IoError(io) => io_error(path, io),
                other => Error::invalid(format!("{}: {other}", path.display())),
            })
        });
        if let Err(e) = written {
            for done in &paths[..k] {
                let _ = fs::remove_file(done);
            }
            return Err(e);
        }
    }
    Ok(paths)
}

/// Writes `fb` as an uncompressed CMYK8 TIFF (PhotometricInterpretation
/// "separated", ink 0 = none, 255 = full).
pub fn write_cmyk_tiff(fb: &FrameBuffer, path: &Path) -> Result<()> {
    write_cmyk_tiff_rgb8(&to_srgb8(fb), fb.width, fb.height, path)
}

/// [`write_cmyk_tiff`] of a `width`×`height` image of 8-bit sRGB bytes.
pub fn write_cmyk_tiff_rgb8(rgb: &[u8], width: u32, height: u32, path: &Path) -> Result<()> {
    check_len(rgb, width, height)?;
    let cmyk = cmyk8_from_rgb8(rgb);
    write_atomically(path, |tmp| {
        let file = fs::File::create(tmp).map_err(|e| io_error(path, e))?;
        let mut w = std::io::BufWriter::new(file);
        let tiff_err = |e: tiff::TiffError| match e {
            tiff::TiffError::IoError(io) => io_error(path, io),
            other => Error::invalid(format!("{}: {other}", path.display())),
        };
        tiff::encoder::TiffEncoder::new(&mut w)
            .map_err(tiff_err)?
            .write_image::<tiff::encoder::colortype::CMYK8>(width, height, &cmyk)
            .map_err(tiff_err)?;
        std::io::Write::flush(&mut w).map_err(|e| io_error(path, e))
    })
}

/// An image of `width`×`height` RGB bytes must hold exactly that many.
fn check_len(rgb: &[u8], width: u32, height: u32) -> Result<()> {
    let want = width as usize * height as usize * 3;
    if rgb.len() != want || width == 0 || height == 0 {
        return Err(Error::invalid(format!(
            "a {width}x{height} RGB image needs {want} bytes, got {}",
            rgb.len()
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn separations_of_a_known_image() {
        // Red, green, blue, black, white, and a 50 % grey (in sRGB bytes).
        let mut fb = FrameBuffer::new(6, 1).unwrap();
        let grey = crate::color::srgb_to_linear(128.0 / 255.0);
        fb.color = vec![
            Vec3::X,
            Vec3::Y,
            Vec3::Z,
            Vec3::ZERO,
            Vec3::ONE,
            Vec3::splat(grey),
        ];
        let [c, m, y, k] = separations(&fb);
        // Ink is dark: 0 is full ink, 255 none.
        assert_eq!(c, [255, 0, 0, 255, 255, 255]);
        assert_eq!(m, [0, 255, 0, 255, 255, 255]);
        assert_eq!(y, [0, 0, 255, 255, 255, 255]);
        assert_eq!(k, [255, 255, 255, 0, 255, 128]);
    }

    #[test]
    fn separation_names() {
        let p = separation_paths(Path::new("dir/out"));
        assert_eq!(p[0], PathBuf::from("dir/out.c.png"));
        assert_eq!(p[3], PathBuf::from("dir/out.k.png"));
    }
}
