//! Image outputs of H×W×3 arrays: PNG bytes (`encode_png`), CMYK inks
//! (`cmyk`), the CMYK TIFF (`write_cmyk_tiff`) and the four separations
//! (`write_cmyk_separations`), as `pinhole render` writes them, and a
//! render's arrays as OpenEXR (`write_exr`).

use std::path::PathBuf;

use numpy::{IntoPyArray, PyArrayDescrMethods, PyArrayMethods, PyUntypedArrayMethods};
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
    crate::errors::detach(py, || {
        pinhole::output::cmyk::write_cmyk_tiff_rgb8(&rgb, w, h, &path)
    })?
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
    let paths = crate::errors::detach(py, || {
        pinhole::output::cmyk::write_separations_rgb8(&rgb, w, h, &prefix)
    })?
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

/// The float32 values of `arr` (any shape), C order, and its shape.
fn f32_values(py: Python<'_>, arr: &Bound<'_, PyAny>) -> PyResult<(Vec<f32>, Vec<usize>)> {
    let np = py.import("numpy")?;
    let a = np.call_method1("ascontiguousarray", (arr, "float32"))?;
    let shape: Vec<usize> = a.getattr("shape")?.extract()?;
    let flat: numpy::PyReadonlyArray1<f32> = a.call_method1("reshape", (-1,))?.extract()?;
    Ok((flat.as_slice()?.to_vec(), shape))
}

/// Writes a render's arrays as a multi-channel OpenEXR file, as `pinhole
/// render -o x.exr` does: `color` (H×W×3, float linear or uint8 sRGB,
/// decoded), `depth` (+inf when absent), and the layers N, albedo,
/// instance_id and triangle_id when all four of `normal`, `albedo`,
/// `instance_id` and `triangle_id` are given. `hdr` keeps colours above 1.
#[pyfunction]
#[pyo3(signature = (path, arrays, hdr=false))]
pub(crate) fn write_exr(
    py: Python<'_>,
    path: PathBuf,
    arrays: &Bound<'_, pyo3::types::PyDict>,
    hdr: bool,
) -> PyResult<()> {
    use glam::Vec3;
    let get = |k: &str| arrays.get_item(k);
    let Some(color) = get("color")? else {
        return Err(crate::errors::settings_error(
            "write_exr: the arrays have no 'color'",
        ));
    };
    let np = py.import("numpy")?;
    let carr = np.call_method1("asarray", (&color,))?;
    let is_u8 = carr
        .cast::<numpy::PyUntypedArray>()?
        .dtype()
        .is_equiv_to(&numpy::dtype::<u8>(py));
    let (mut values, shape) = f32_values(py, &carr)?;
    if shape.len() != 3 || shape[2] != 3 {
        return Err(crate::errors::settings_error(format!(
            "write_exr: color must be (H, W, 3), got {shape:?}"
        )));
    }
    if is_u8 {
        for v in &mut values {
            *v = pinhole::color::srgb_to_linear(*v / 255.0);
        }
    }
    let (h, w) = (shape[0], shape[1]);
    let mut fb = pinhole::frame::FrameBuffer::new(w as u32, h as u32).map_err(err)?;
    fb.color = values
        .chunks_exact(3)
        .map(|c| Vec3::new(c[0], c[1], c[2]))
        .collect();
    let sized = |name: &str, got: &[usize], per: usize| {
        let want: Vec<usize> = if per == 1 {
            vec![h, w]
        } else {
            vec![h, w, per]
        };
        if got == want.as_slice() {
            Ok(())
        } else {
            Err(crate::errors::settings_error(format!(
                "write_exr: {name} must be {want:?} like color, got {got:?}"
            )))
        }
    };
    if let Some(d) = get("depth")? {
        let (v, s) = f32_values(py, &d)?;
        sized("depth", &s, 1)?;
        fb.depth = v;
    }
    let aux = match (
        get("normal")?,
        get("albedo")?,
        get("instance_id")?,
        get("triangle_id")?,
    ) {
        (Some(n), Some(a), Some(i), Some(t)) => {
            let vec3 = |name: &str, arr: &Bound<'_, PyAny>| -> PyResult<Vec<Vec3>> {
                let (v, s) = f32_values(py, arr)?;
                sized(name, &s, 3)?;
                Ok(v.chunks_exact(3)
                    .map(|c| Vec3::new(c[0], c[1], c[2]))
                    .collect())
            };
            let ids = |name: &str, arr: &Bound<'_, PyAny>| -> PyResult<Vec<i32>> {
                let a = np.call_method1("ascontiguousarray", (arr, "int32"))?;
                let s: Vec<usize> = a.getattr("shape")?.extract()?;
                sized(name, &s, 1)?;
                let flat: numpy::PyReadonlyArray1<i32> =
                    a.call_method1("reshape", (-1,))?.extract()?;
                Ok(flat.as_slice()?.to_vec())
            };
            Some(pinhole::frame::AuxBuffers {
                width: w as u32,
                height: h as u32,
                normal: vec3("normal", &n)?,
                albedo: vec3("albedo", &a)?,
                instance_id: ids("instance_id", &i)?,
                triangle_id: ids("triangle_id", &t)?,
            })
        }
        _ => None,
    };
    crate::errors::detach(py, || {
        pinhole::output::exr::write_exr(&fb, aux.as_ref(), hdr, &path)
    })?
    .map_err(err)
}
