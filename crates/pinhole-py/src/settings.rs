//! The keyword settings of `render` and `render_svg`: `parse_settings`
//! turns the keyword-argument dict into a `Settings` (render options,
//! thread count, projection override, texture override, normal maps) over
//! the command line's defaults, and `SETTINGS` lists the names. Self-contained
//! so that it can be swapped for the library-wide settings table.

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use pinhole::camera::ProjectionKind;
use pinhole::render::RenderOptions;

use crate::camera::projection_kind;
use crate::errors::{err, settings_error};

/// The most threads a render may ask for (as the command line).
const MAX_THREADS: usize = 1024;

/// A string setting parsed by the library's own `FromStr`.
fn parse<T: std::str::FromStr<Err = String>>(name: &str, v: &Bound<'_, PyAny>) -> PyResult<T> {
    let s: String = v
        .extract()
        .map_err(|_| settings_error(format!("setting {name}: expected a string, got {v}")))?;
    s.parse()
        .map_err(|e: String| settings_error(format!("setting {name}: {e}")))
}

fn int(name: &str, v: &Bound<'_, PyAny>) -> PyResult<u32> {
    if v.is_instance_of::<pyo3::types::PyBool>() {
        return Err(settings_error(format!(
            "setting {name}: expected an integer, got {v}"
        )));
    }
    v.extract().map_err(|_| {
        settings_error(format!(
            "setting {name}: expected a non-negative integer, got {v}"
        ))
    })
}

fn real(name: &str, v: &Bound<'_, PyAny>) -> PyResult<f32> {
    v.extract::<f64>()
        .map(|x| x as f32)
        .map_err(|_| settings_error(format!("setting {name}: expected a number, got {v}")))
}

fn flag(name: &str, v: &Bound<'_, PyAny>) -> PyResult<bool> {
    v.extract()
        .map_err(|_| settings_error(format!("setting {name}: expected True or False, got {v}")))
}

/// Everything a render can be told, beside scene, camera and size.
pub(crate) struct Settings {
    pub(crate) options: RenderOptions,
    pub(crate) threads: Option<usize>,
    pub(crate) projection: Option<ProjectionKind>,
    pub(crate) textures: pinhole::scene::retexture::TextureOverride,
    /// False: materials' normal maps are ignored (`--normal-maps off`).
    pub(crate) normal_maps: bool,
}

/// The settings `render` accepts, one line each: the command line's flags
/// under their names with `_` for `-`.
pub(crate) const SETTINGS: &[&str] = &[
    "shading",
    "cull",
    "wireframe",
    "line_algorithm",
    "triangle_algorithm",
    "viewport",
    "accel",
    "max_depth",
    "samples",
    "aperture",
    "focus_distance",
    "shadows",
    "threads",
    "projection",
    "scissor",
    "visibility",
    "shadow_filter",
    "shadow_map_size",
    "cull_frustum",
    "levels",
    "texture",
    "texture_filter",
    "texture_wrap",
    "normal_maps",
];

/// The keyword settings of `render` (and `render_svg`) over the defaults,
/// which are the command line's.
pub(crate) fn parse_settings(settings: Option<&Bound<'_, PyDict>>) -> PyResult<Settings> {
    let mut s = Settings {
        options: RenderOptions::default(),
        threads: None,
        projection: None,
        textures: Default::default(),
        normal_maps: true,
    };
    if let Some(d) = settings {
        for (k, v) in d.iter() {
            apply_setting(&mut s, &k.extract::<String>()?, &v)?;
        }
    }
    Ok(s)
}

fn apply_setting(s: &mut Settings, name: &str, v: &Bound<'_, PyAny>) -> PyResult<()> {
    let (r, t) = (&mut s.options.raster, &mut s.options.trace);
    match name {
        "shading" => (r.shading, t.shading) = (parse(name, v)?, parse(name, v)?),
        "cull" => r.cull = parse(name, v)?,
        "visibility" => r.visibility = parse(name, v)?,
        "wireframe" => r.wireframe = flag(name, v)?,
        "line_algorithm" => r.line_algorithm = parse(name, v)?,
        "triangle_algorithm" => r.triangle_algorithm = parse(name, v)?,
        "viewport" => {
            let [x, y, w, h]: [f32; 4] = v.extract().map_err(|_| {
                settings_error(format!(
                    "setting viewport: expected (x, y, width, height), got {v}"
                ))
            })?;
            r.viewport = Some(pinhole::camera::Viewport::new(x, y, w, h).map_err(err)?);
        }
        "accel" => t.accel = parse(name, v)?,
        "max_depth" => t.max_depth = int(name, v)?,
        "samples" => t.samples = int(name, v)?,
        "aperture" => t.aperture = real(name, v)?,
        "focus_distance" => t.focus_distance = Some(real(name, v)?),
        "shadows" => (s.options.shadows.enabled, t.shadows) = (flag(name, v)?, flag(name, v)?),
        "shadow_filter" => s.options.shadows.filter = parse(name, v)?,
        "shadow_map_size" => {
            s.options.shadows.map_size = int(name, v)?;
            s.options
                .shadows
                .validate()
                .map_err(|e| settings_error(format!("setting {name}: {e}")))?;
        }
        "cull_frustum" => s.options.cull_frustum = flag(name, v)?,
        "levels" => s.options.levels = parse(name, v)?,
        "texture" => {
            let t: String = v.extract().map_err(|_| {
                settings_error(format!(
                    "setting texture: expected checker, grid or an image path, got {v}"
                ))
            })?;
            s.textures.texture = Some(t);
        }
        "texture_filter" => s.textures.filter = Some(parse(name, v)?),
        "texture_wrap" => {
            let w: String = v.extract().map_err(|_| {
                settings_error(format!("setting texture_wrap: expected a string, got {v}"))
            })?;
            let w = pinhole::scene::retexture::parse_wrap(&w)
                .map_err(|e| settings_error(format!("setting {name}: {e}")))?;
            s.textures.wrap = Some(w);
        }
        "normal_maps" => s.normal_maps = flag(name, v)?,
        "threads" => {
            let n = int(name, v)? as usize;
            if n == 0 || n > MAX_THREADS {
                return Err(settings_error(format!(
                    "setting threads: {n} must lie in 1..={MAX_THREADS}"
                )));
            }
            s.threads = Some(n);
        }
        "projection" => {
            let p: String = v.extract().map_err(|_| {
                settings_error(format!("setting projection: expected a string, got {v}"))
            })?;
            s.projection = Some(projection_kind(&p)?);
        }
        "scissor" => {
            let [x, y, width, height]: [u32; 4] = v.extract().map_err(|_| {
                settings_error(format!(
                    "setting scissor: expected (x, y, width, height) in whole pixels, got {v}"
                ))
            })?;
            let sc = pinhole::raster::Scissor {
                x,
                y,
                width,
                height,
            };
            (r.scissor, t.scissor) = (Some(sc), Some(sc));
        }
        _ => {
            return Err(PyTypeError::new_err(format!(
                "render() got an unknown setting '{name}' (known: {})",
                SETTINGS.join(", ")
            )))
        }
    }
    Ok(())
}
