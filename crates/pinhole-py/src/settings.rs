//! The keyword settings of `render` and `render_svg`, parsed through the
//! library's settings table (`pinhole::render::settings`): each keyword is
//! a setting's name, each Python value becomes a table value (a `bool`, an
//! `int`, a `float`, a `str`, or a sequence of numbers for a rectangle),
//! and the defaults, accepted values and messages are the table's.

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString};

use pinhole::render::settings::{self, Value};
use pinhole::render::RenderOptions;

use crate::errors::{err, settings_error};

/// The names `render` accepts as keywords: every setting of the table but
/// `renderer`, which is `render`'s own argument.
pub(crate) fn names() -> Vec<&'static str> {
    settings::SETTINGS
        .iter()
        .map(|s| s.name)
        .filter(|&n| n != "renderer")
        .collect()
}

/// A Python value as a table value; `None` for a kind of value no setting
/// takes.
fn value(v: &Bound<'_, PyAny>) -> Option<Value> {
    if v.is_instance_of::<PyBool>() {
        return v.extract().ok().map(Value::Bool);
    }
    if v.is_instance_of::<PyInt>() {
        return v.extract().ok().map(Value::Int);
    }
    if v.is_instance_of::<PyFloat>() {
        return v.extract().ok().map(Value::Real);
    }
    if v.is_instance_of::<PyString>() {
        return v.extract().ok().map(Value::Text);
    }
    v.extract::<Vec<f64>>().ok().map(Value::List)
}

/// The keyword settings of `render` (and `render_svg`) over the table's
/// defaults.
pub(crate) fn parse_settings(kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<RenderOptions> {
    let mut options = RenderOptions::default();
    let Some(d) = kwargs else {
        return Ok(options);
    };
    for (k, v) in d.iter() {
        let name: String = k.extract()?;
        let setting = settings::setting(&name)
            .filter(|s| s.name != "renderer")
            .ok_or_else(|| {
                PyTypeError::new_err(format!(
                    "render() got an unknown setting '{name}' (known: {})",
                    names().join(", ")
                ))
            })?;
        let value = value(&v).ok_or_else(|| {
            settings_error(format!(
                "setting {name}: expects {}, got {v}",
                setting.kind.describe()
            ))
        })?;
        setting.apply(&mut options, &value).map_err(|e| match e {
            pinhole::Error::Setting { name, message } => {
                settings_error(format!("setting {name}: {message}"))
            }
            other => err(other),
        })?;
    }
    Ok(options)
}

/// The settings table as Python sees it: one dict per keyword setting
/// (`name`, `accepts` in words, `words` for a choice or switch, `default`
/// in the table's words, `"none"` when unset, `used_by`: `both`, `raster`
/// or `trace`, `help`).
pub(crate) fn table(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    settings::SETTINGS
        .iter()
        .filter(|s| s.name != "renderer")
        .map(|s| {
            let d = PyDict::new(py);
            d.set_item("name", s.name)?;
            d.set_item("accepts", s.kind.describe())?;
            d.set_item("words", s.kind.words())?;
            d.set_item("default", s.default)?;
            d.set_item("used_by", s.used_by.name())?;
            d.set_item("help", s.help)?;
            Ok(d)
        })
        .collect()
}
