//! `pinhole._pinhole`: the Python extension of the pinhole renderer.
//!
//! A thin layer over the library: `Scene` wraps `pinhole::scene::Scene`,
//! `Camera` a `pinhole::render::CameraSpec` (framed on the scene at render
//! time where parts are left out, as the command line does), `render` calls
//! `pinhole::render::render` with the GIL released and turns the frame
//! buffer and the auxiliary outputs into numpy arrays. Library errors become
//! subclasses of `pinhole.PinholeError` (a `ValueError`) by group, with the
//! library's message.
//! The Python package `pinhole` (python/pinhole) re-exports all of it and
//! wraps the result of `render` in a displayable `Render` dict.
//!
//! This file only registers the module. The rest, lowest first:
//! `errors` (the exception classes), `convert` (Python values and numpy
//! arrays into the library's types), `material`, `scene` and `camera` (the
//! classes), `settings` (the keyword settings), `render` (`render`,
//! `render_svg`), `image` (PNG and CMYK outputs) and `scanout`.

mod camera;
mod convert;
mod errors;
mod image;
mod lend;
mod material;
mod render;
mod scanout;
mod scene;
mod settings;

use pyo3::prelude::*;

/// The Python module `pinhole._pinhole`.
#[pymodule]
fn _pinhole(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<scene::Scene>()?;
    m.add_class::<camera::Camera>()?;
    m.add_class::<material::Material>()?;
    m.add_function(wrap_pyfunction!(render::render, m)?)?;
    m.add_class::<render::Renderer>()?;
    m.add_function(wrap_pyfunction!(render::live_caches, m)?)?;
    m.add_function(wrap_pyfunction!(image::encode_png, m)?)?;
    m.add_function(wrap_pyfunction!(image::write_exr, m)?)?;
    m.add_function(wrap_pyfunction!(image::cmyk, m)?)?;
    m.add_function(wrap_pyfunction!(image::write_cmyk_tiff, m)?)?;
    m.add_function(wrap_pyfunction!(image::write_cmyk_separations, m)?)?;
    m.add_function(wrap_pyfunction!(scanout::scanout, m)?)?;
    m.add_function(wrap_pyfunction!(scanout::write_vcd, m)?)?;
    m.add_function(wrap_pyfunction!(render::render_svg, m)?)?;
    m.add("BUILTIN_SCENES", pinhole::scene::builtin::NAMES.to_vec())?;
    m.add(
        "SHAPES",
        pinhole::geometry::procedural::SHAPE_NAMES.to_vec(),
    )?;
    errors::register(m)?;
    m.add("SETTINGS", settings::names())?;
    m.add("SETTING_TABLE", settings::table(m.py())?)?;
    m.add("OUTPUTS", render::OUTPUTS.to_vec())?;
    Ok(())
}
