//! Image outputs of H×W×3 arrays: PNG bytes (`encode_png`), CMYK inks
//! (`cmyk`), the CMYK TIFF (`write_cmyk_tiff`) and the four separations
//! (`write_cmyk_separations`), as `pinhole render` writes them.

use std::path::PathBuf;

use numpy::{IntoPyArray, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyBytes;

use crate::convert::rgb8_image;
use crate::errors::{err, PinholeError};

/// PNG bytes of an H×W×3 image: uint8 sRGB, or float32/float64 linear RGB
/// (encoded to sRGB as `render` does).
#[pyfunction]
pub(crate) fn encode_png<'py>(
    py: Python<'py>,
    image: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyBytes>> {
    let (bytes, wu, hu) = rgb8_image(py, image)?;
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image_rgb(&bytes, wu, hu)
        .map_err(|e| PinholeError::new_err(format!("PNG encoding failed: {e}")))?;
    Ok(PyBytes::new(py, &png))
}

/// The CMYK inks of an H×W×3 image (uint8 sRGB, or float linear RGB) as
/// an H×W×4 uint8 array, C, M, Y, K per pixel, 0 = no ink, 255 = full:
/// `K = min(C, M, Y)` with under-colour removal, as `pinhole render
/// --cmyk-tiff` stores them.
#[pyfunction]
pub(crate) fn cmyk<'py>(py: Python<'py>, image: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let (rgb, w, h) = rgb8_image(py, image)?;
    let inks = pinhole::color::cmyk::cmyk8_from_rgb8(&rgb);
    Ok(inks
        .into_pyarray(py)
        .reshape([h as usize, w as usize, 4])?
        .into_any())
}

/// Writes an H×W×3 image as an uncompressed CMYK8 TIFF (`pinhole render
/// --cmyk-tiff`).
#[pyfunction]
pub(crate) fn write_cmyk_tiff(
    py: Python<'_>,
    path: PathBuf,
    image: &Bound<'_, PyAny>,
) -> PyResult<()> {
    let (rgb, w, h) = rgb8_image(py, image)?;
    py.detach(|| pinhole::output::cmyk::write_cmyk_tiff_rgb8(&rgb, w, h, &path))
        .map_err(err)
}

/// Writes an H×W×3 image's four separations, `PREFIX.c.png` … `PREFIX.k.png`
/// (grey plates, ink dark), as `pinhole render --cmyk-separations`; returns
/// the paths.
#[pyfunction]
pub(crate) fn write_cmyk_separations(
    py: Python<'_>,
    prefix: PathBuf,
    image: &Bound<'_, PyAny>,
) -> PyResult<Vec<PathBuf>> {
    let (rgb, w, h) = rgb8_image(py, image)?;
    let paths = py
        .detach(|| pinhole::output::cmyk::write_separations_rgb8(&rgb, w, h, &prefix))
        .map_err(err)?;
    Ok(paths.to_vec())
}

/// PNG encoding through the `image` crate's encoder.
trait WriteRgb {
    fn write_image_rgb(self, bytes: &[u8], w: u32, h: u32) -> image::ImageResult<()>;
}

impl<W: std::io::Write> WriteRgb for image::codecs::png::PngEncoder<W> {
    fn write_image_rgb(self, bytes: &[u8], w: u32, h: u32) -> image::ImageResult<()> {
        use image::ImageEncoder;
        self.write_image(bytes, w, h, image::ExtendedColorType::Rgb8)
    }
}
