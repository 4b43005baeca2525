//! Python values into the library's types: numpy array-likes into checked
//! contiguous arrays (`array2`), 3-vectors (`vec3`), 4×4 affine transforms
//! (`transform`) and H×W×3 images into sRGB bytes (`rgb8_image`). Used by
//! every other module of the bindings; raises the bindings' own argument
//! errors (`TypeError` for a wrong kind of value, `SettingsError` for a
//! wrong shape or value).

use glam::{Mat4, Vec3};
use numpy::{PyArrayDescrMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;

use crate::errors::{limits_error, settings_error};

/// `obj` as a C-contiguous numpy array of `dtype` with shape (n, cols),
/// checking the kind of its elements first (no silent float → int casts).
pub(crate) fn array2<'py, T: numpy::Element>(
    obj: &Bound<'py, PyAny>,
    what: &str,
    cols: usize,
    kinds: &str,
    dtype: &str,
) -> PyResult<PyReadonlyArray2<'py, T>> {
    let py = obj.py();
    let np = py.import("numpy")?;
    let arr = np
        .call_method1("asarray", (obj,))
        .map_err(|e| PyTypeError::new_err(format!("{what}: cannot be read as an array ({e})")))?;
    let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
    if !kinds.contains(kind.as_str()) {
        let name: String = arr.getattr("dtype")?.str()?.extract()?;
        return Err(PyTypeError::new_err(format!(
            "{what}: expected {} numbers, got dtype {name}",
            if kinds.contains('f') {
                "real"
            } else {
                "integer"
            }
        )));
    }
    let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
    if shape.len() != 2 || shape[1] != cols {
        return Err(settings_error(format!(
            "{what}: expected an array of shape (N, {cols}), got shape {shape:?}"
        )));
    }
    // Before the contiguous copy: a broadcast view may claim more rows
    // than memory holds.
    if shape[0] > pinhole::scene::load::MAX_VERTICES {
        return Err(limits_error(format!(
            "{what}: {} rows exceed the limit of {}",
            shape[0],
            pinhole::scene::load::MAX_VERTICES
        )));
    }
    let arr = np.call_method1("ascontiguousarray", (arr, dtype))?;
    Ok(arr.extract()?)
}

pub(crate) fn vec3(v: [f64; 3], what: &str) -> PyResult<Vec3> {
    let v = Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32);
    if v.is_finite() {
        Ok(v)
    } else {
        Err(settings_error(format!("{what} {v} must be finite")))
    }
}

/// A 4×4 affine transform given row by row (numpy's layout: `M @ p` with
/// column vectors, as the library).
pub(crate) fn transform(obj: Option<&Bound<'_, PyAny>>, what: &str) -> PyResult<Mat4> {
    let Some(obj) = obj else {
        return Ok(Mat4::IDENTITY);
    };
    let a: PyReadonlyArray2<f64> = array2(obj, what, 4, "fiu", "float64")?;
    let a = a.as_array();
    if a.shape()[0] != 4 {
        return Err(settings_error(format!(
            "{what}: expected a 4x4 matrix, got shape {:?}",
            a.shape()
        )));
    }
    let rows: [[f32; 4]; 4] = std::array::from_fn(|r| std::array::from_fn(|c| a[[r, c]] as f32));
    let m = Mat4::from_cols_array_2d(&rows).transpose();
    if !m.is_finite() {
        return Err(settings_error(format!("{what}: has a non-finite entry")));
    }
    if rows[3] != [0.0, 0.0, 0.0, 1.0] {
        return Err(settings_error(format!(
            "{what}: the last row must be (0, 0, 0, 1) (an affine transform), got {:?}",
            rows[3]
        )));
    }
    Ok(m)
}

/// The sRGB bytes of an H×W×3 image (uint8 sRGB, or float linear RGB
/// encoded as `render` does), with its width and height.
pub(crate) fn rgb8_image(
    py: Python<'_>,
    image: &Bound<'_, PyAny>,
) -> PyResult<(Vec<u8>, u32, u32)> {
    let np = py.import("numpy")?;
    let arr = np.call_method1("asarray", (image,))?;
    let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
    if shape.len() != 3 || shape[2] != 3 || shape[0] == 0 || shape[1] == 0 {
        return Err(settings_error(format!(
            "image: expected an array of shape (H, W, 3), got {shape:?}"
        )));
    }
    let (h, w) = (shape[0], shape[1]);
    let arr = np.call_method1("ascontiguousarray", (arr,))?;
    let untyped = arr.cast::<numpy::PyUntypedArray>()?;
    let bytes: Vec<u8> = if untyped.dtype().is_equiv_to(&numpy::dtype::<u8>(py)) {
        let a: PyReadonlyArray2<u8> = arr.call_method1("reshape", ((h, w * 3),))?.extract()?;
        a.as_slice()?.to_vec()
    } else {
        let a: PyReadonlyArray2<f32> = np
            .call_method1(
                "ascontiguousarray",
                (arr.call_method1("reshape", ((h, w * 3),))?, "float32"),
            )?
            .extract()?;
        let enc = pinhole::color::SrgbEncoder::new();
        a.as_slice()?.iter().map(|&c| enc.encode(c)).collect()
    };
    let (wu, hu) = (
        u32::try_from(w).map_err(|_| limits_error("image too wide"))?,
        u32::try_from(h).map_err(|_| limits_error("image too tall"))?,
    );
    Ok((bytes, wu, hu))
}
