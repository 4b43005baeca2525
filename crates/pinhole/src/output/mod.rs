//! Image and array writers.
//!
//! Consume a frame buffer; produce files: sRGB 8-bit PNG for colour, NumPy
//! `.npy` for depth (float32, H×W) and the auxiliary outputs
//! ([`write_aov_npy`]), multi-channel OpenEXR ([`exr`]). Each writer writes to a temporary file
//! beside the target and renames it into place, so a failure never leaves a
//! partial output behind.

pub mod cmyk;
pub mod exr;
pub mod scanout;
pub mod svg;

use std::fs;
use std::io::Write;
use std::path::Path;

use crate::color::SrgbEncoder;
use crate::error::{Error, Result};
use crate::frame::FrameBuffer;

/// The frame buffer's colours as sRGB 8-bit RGB bytes, row-major.
pub fn to_srgb8(fb: &FrameBuffer) -> Vec<u8> {
    let mut out = Vec::new();
    to_srgb8_into(fb, &mut out);
    out
}

/// [`to_srgb8`] into `out`, whose allocation is reused when it holds
/// enough bytes (every byte is overwritten: nothing needs clearing).
pub fn to_srgb8_into(fb: &FrameBuffer, out: &mut Vec<u8>) {
    use rayon::prelude::*;
    static ENCODER: std::sync::OnceLock<SrgbEncoder> = std::sync::OnceLock::new();
    let enc = ENCODER.get_or_init(SrgbEncoder::new);
    out.resize(fb.color.len() * 3, 0);
    // In runs of rows' worth of pixels, in parallel: each byte depends on
    // its own channel alone.
    const RUN: usize = 4096;
    out.par_chunks_mut(RUN * 3)
        .zip(fb.color.par_chunks(RUN))
        .for_each_init(Vec::new, |flat: &mut Vec<f32>, (bytes, colors)| {
            // The run's channels in a worker's array, kept between runs.
            flat.clear();
            flat.extend(colors.iter().flat_map(|c| c.to_array()));
            enc.encode_slice(flat, bytes);
        });
}

/// The error of a failed write to `path` (an output, never an input).
pub(crate) fn io_error(path: &Path, source: std::io::Error) -> Error {
    Error::output(path, source)
}

/// Writes `bytes` to `path` through a temporary file and a rename.
pub(crate) fn write_atomically(path: &Path, write: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    let name = path
        .file_name()
        .ok_or_else(|| Error::invalid(format!("{}: not a file name", path.display())))?;
    let tmp = path.with_file_name(format!(".{}.partial", name.to_string_lossy()));
    match write(&tmp) {
        Ok(()) => fs::rename(&tmp, path).map_err(|e| {
            let _ = fs::remove_file(&tmp);
            io_error(path, e)
        }),
        Err(e) => {
            let _ = fs::remove_file(&tmp);
            Err(e)
        }
    }
}

/// Writes the colour buffer as an sRGB 8-bit PNG.
pub fn write_png(fb: &FrameBuffer, path: &Path) -> Result<()> {
    let bytes = to_srgb8(fb);
    write_atomically(path, |tmp| {
        image::save_buffer_with_format(
            tmp,
            &bytes,
            fb.width,
            fb.height,
            image::ColorType::Rgb8,
            image::ImageFormat::Png,
        )
        .map_err(|e| match e {
            image::ImageError::IoError(io) => io_error(path, io),
            other => Error::invalid(format!("{}: {other}", path.display())),
        })
    })
}

/// The bytes of a NumPy version 1.0 `.npy` file holding a little-endian
/// float32 array of shape (rows, cols).
pub fn npy_f32(data: &[f32], rows: usize, cols: usize) -> Vec<u8> {
    assert_eq!(data.len(), rows * cols, "npy shape does not match the data");
    npy(
        "<f4",
        &format!("({rows}, {cols})"),
        data.iter().flat_map(|v| v.to_le_bytes()),
        data.len() * 4,
    )
}

/// The bytes of a `.npy` file of dtype `descr` and shape `shape` (Python's
/// tuple as text) holding `body`, `len` bytes.
fn npy(descr: &str, shape: &str, body: impl Iterator<Item = u8>, len: usize) -> Vec<u8> {
    let mut header = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    // Magic (6) + version (2) + header length (2) + header + '\n' must be a
    // multiple of 64 bytes.
    let unpadded = 10 + header.len() + 1;
    header.push_str(&" ".repeat(unpadded.next_multiple_of(64) - unpadded));
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len() + len);
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out.extend(body);
    out
}

/// The auxiliary outputs a `.npy` file can hold, by name.
pub const AOV_NAMES: [&str; 5] = ["normal", "albedo", "instance_id", "triangle_id", "depth"];

/// The bytes of auxiliary output `name` (one of [`AOV_NAMES`]) as `.npy`,
/// the arrays the Python package returns: `normal` and `albedo` float32
/// H×W×3, the ids int32 H×W (−1 background), `depth` float32 H×W.
pub fn aov_npy(fb: &FrameBuffer, aux: &crate::frame::AuxBuffers, name: &str) -> Result<Vec<u8>> {
    let (h, w) = (fb.height as usize, fb.width as usize);
    let vec3 = |v: &[glam::Vec3]| {
        npy(
            "<f4",
            &format!("({h}, {w}, 3)"),
            v.iter()
                .flat_map(|c| c.to_array())
                .flat_map(f32::to_le_bytes),
            v.len() * 12,
        )
    };
    let ids = |v: &[i32]| {
        npy(
            "<i4",
            &format!("({h}, {w})"),
            v.iter().flat_map(|i| i.to_le_bytes()),
            v.len() * 4,
        )
    };
    Ok(match name {
        "normal" => vec3(&aux.normal),
        "albedo" => vec3(&aux.albedo),
        "instance_id" => ids(&aux.instance_id),
        "triangle_id" => ids(&aux.triangle_id),
        "depth" => npy_f32(&fb.depth, h, w),
        other => {
            return Err(Error::invalid(format!(
                "unknown output '{other}' (expected {})",
                AOV_NAMES.join(", ")
            )))
        }
    })
}

/// Writes auxiliary output `name` as `.npy` ([`aov_npy`]).
pub fn write_aov_npy(
    fb: &FrameBuffer,
    aux: &crate::frame::AuxBuffers,
    name: &str,
    path: &Path,
) -> Result<()> {
    let bytes = aov_npy(fb, aux, name)?;
    write_atomically(path, |tmp| {
        let mut f = fs::File::create(tmp).map_err(|e| io_error(path, e))?;
        f.write_all(&bytes).map_err(|e| io_error(path, e))
    })
}

/// Writes the depth buffer (view depth, +inf for background) as float32
/// H×W `.npy`.
pub fn write_depth_npy(fb: &FrameBuffer, path: &Path) -> Result<()> {
    let bytes = npy_f32(&fb.depth, fb.height as usize, fb.width as usize);
    write_atomically(path, |tmp| {
        let mut f = fs::File::create(tmp).map_err(|e| io_error(path, e))?;
        f.write_all(&bytes).map_err(|e| io_error(path, e))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn npy_header_is_aligned_and_describes_the_array() {
        let b = npy_f32(&[1.0, f32::INFINITY, -2.5, 0.0, 3.0, 4.0], 2, 3);
        assert_eq!(&b[..8], b"\x93NUMPY\x01\x00");
        let hlen = u16::from_le_bytes([b[8], b[9]]) as usize;
        assert_eq!((10 + hlen) % 64, 0);
        let header = std::str::from_utf8(&b[10..10 + hlen]).unwrap();
        assert!(header.contains("'shape': (2, 3)"));
        assert!(header.contains("'<f4'"));
        let body = &b[10 + hlen..];
        assert_eq!(body.len(), 24);
        assert_eq!(
            f32::from_le_bytes(body[4..8].try_into().unwrap()),
            f32::INFINITY
        );
        assert_eq!(f32::from_le_bytes(body[8..12].try_into().unwrap()), -2.5);
    }
}
