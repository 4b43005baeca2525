//! The raster scan-out of an H×W×3 image under a video mode: per-tick
//! numpy arrays (`scanout`) or a VCD waveform file (`write_vcd`), as
//! `pinhole scanout` makes them.

use std::path::PathBuf;

use numpy::{IntoPyArray, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::rgb8_image;
use crate::errors::{err, settings_error};

/// The raster scan-out of an H×W×3 image under a video `mode` (`640x480@60`,
/// `800x600@60`, `1280x720@60`, `1920x1080@60` or `custom:…` as `pinhole
/// scanout --mode`; the image must have the mode's active size) for
/// `frames` frames: a dict of equal-length numpy arrays, one entry per
/// pixel-clock tick: `tick` (uint64), `x`, `y` (uint32, positions in the
/// total line and frame), `rgb` (N×3 uint8, black while blank), `hsync`,
/// `vsync`, `blank` (bool; sync levels on the wire, polarity applied).
#[pyfunction]
#[pyo3(signature = (image, mode="640x480@60", frames=1))]
pub(crate) fn scanout<'py>(
    py: Python<'py>,
    image: &Bound<'py, PyAny>,
    mode: &str,
    frames: u32,
) -> PyResult<Bound<'py, PyDict>> {
    let (rgb, w, h) = rgb8_image(py, image)?;
    let mode: pinhole::output::scanout::VideoMode =
        mode.parse().map_err(|e: String| settings_error(e))?;
    let scan = pinhole::output::scanout::ScanOut::new(mode, w, h, &rgb, frames).map_err(err)?;
    let n = scan.len();
    let (mut tick, mut x, mut y) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    let (mut colour, mut hs, mut vs, mut bl) = (
        Vec::with_capacity(3 * n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    for smp in scan {
        tick.push(smp.tick);
        x.push(smp.x);
        y.push(smp.y);
        colour.extend_from_slice(&smp.rgb);
        hs.push(smp.hsync);
        vs.push(smp.vsync);
        bl.push(smp.blank);
    }
    let out = PyDict::new(py);
    out.set_item("tick", tick.into_pyarray(py))?;
    out.set_item("x", x.into_pyarray(py))?;
    out.set_item("y", y.into_pyarray(py))?;
    out.set_item("rgb", colour.into_pyarray(py).reshape([n, 3])?)?;
    out.set_item("hsync", hs.into_pyarray(py))?;
    out.set_item("vsync", vs.into_pyarray(py))?;
    out.set_item("blank", bl.into_pyarray(py))?;
    Ok(out)
}

/// Writes the scan-out of an H×W×3 image (see `scanout`) as a VCD waveform
/// that GTKWave opens (`pinhole scanout`).
#[pyfunction]
#[pyo3(signature = (path, image, mode="640x480@60", frames=1))]
pub(crate) fn write_vcd(
    py: Python<'_>,
    path: PathBuf,
    image: &Bound<'_, PyAny>,
    mode: &str,
    frames: u32,
) -> PyResult<()> {
    let (rgb, w, h) = rgb8_image(py, image)?;
    let mode: pinhole::output::scanout::VideoMode =
        mode.parse().map_err(|e: String| settings_error(e))?;
    let scan = pinhole::output::scanout::ScanOut::new(mode, w, h, &rgb, frames).map_err(err)?;
    crate::errors::detach(py, || pinhole::output::scanout::write_vcd_file(scan, &path))?
        .map_err(err)
}
