//! The exceptions the bindings raise. `PinholeError` (a `ValueError`, as it
//! always was) is the base; below it one class per `pinhole::ErrorGroup`,
//! each also a subclass of the built-in that fits:
//!
//! | group          | class               | also a                            |
//! |----------------|---------------------|-----------------------------------|
//! | `MissingInput` | `MissingInputError` | `InputError`, `FileNotFoundError` |
//! | `Unreadable`   | `InputError`        | `OSError`                         |
//! | `BadData`      | `ParseError`        | `ValueError`                      |
//! | `Settings`     | `SettingsError`     | `ValueError`                      |
//! | `Limits`       | `LimitsError`       | `ValueError`                      |
//! | `Output`       | `OutputError`       | `OSError`                         |
//!
//! `err` raises a library error as its group's class with the library's
//! message; `settings_error` and `limits_error` raise the bindings' own
//! checks of argument values. A wrong *kind* of argument (a string where a
//! number belongs, an unknown keyword) stays a plain `TypeError`.

use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};

use pinhole::ErrorGroup;

pyo3::create_exception!(
    _pinhole,
    PinholeError,
    PyValueError,
    "An error of the pinhole library (bad input, impossible camera or setting), with the library's message."
);

/// The group classes, made once per interpreter (they need two bases, which
/// `create_exception!` cannot give).
struct Classes {
    input: Py<PyType>,
    missing_input: Py<PyType>,
    parse: Py<PyType>,
    settings: Py<PyType>,
    limits: Py<PyType>,
    output: Py<PyType>,
}

static CLASSES: PyOnceLock<Classes> = PyOnceLock::new();

/// The names and docstrings of the group classes, in the order
/// `Classes` lists them (`InputError` before its subclass).
const SPECS: [(&str, &str); 6] = [
    (
        "InputError",
        "An input file exists but cannot be read (permissions, a folder). \
         Also an OSError.",
    ),
    (
        "MissingInputError",
        "An input file does not exist. Also an InputError and a FileNotFoundError.",
    ),
    (
        "ParseError",
        "An input file's content is malformed or uses what pinhole does not do; \
         the message names the file (and the line where known).",
    ),
    (
        "SettingsError",
        "A setting or parameter is impossible or out of range (a render setting's \
         value, a camera, a light, a mesh array's shape or values).",
    ),
    (
        "LimitsError",
        "A request exceeds a documented limit (image size, triangle count).",
    ),
    (
        "OutputError",
        "An output file could not be created or written. Also an OSError.",
    ),
];

/// `type(name, bases, {"__doc__": doc, "__module__": "pinhole"})`.
fn make_class(
    py: Python<'_>,
    (name, doc): (&str, &str),
    bases: &[Bound<'_, PyType>],
) -> PyResult<Py<PyType>> {
    let dict = PyDict::new(py);
    dict.set_item("__doc__", doc)?;
    // Where users import it from (and where pickle finds it).
    dict.set_item("__module__", "pinhole")?;
    let class = py
        .get_type::<PyType>()
        .call1((name, PyTuple::new(py, bases)?, dict))?;
    Ok(class.cast_into::<PyType>()?.unbind())
}

fn classes(py: Python<'_>) -> PyResult<&'static Classes> {
    CLASSES.get_or_try_init(py, || {
        let base = py.get_type::<PinholeError>();
        let (value, os) = (py.get_type::<PyValueError>(), py.get_type::<PyOSError>());
        let input = make_class(py, SPECS[0], &[base.clone(), os.clone()])?;
        let missing_input = make_class(
            py,
            SPECS[1],
            &[input.bind(py).clone(), py.get_type::<PyFileNotFoundError>()],
        )?;
        Ok(Classes {
            input,
            missing_input,
            parse: make_class(py, SPECS[2], &[base.clone(), value.clone()])?,
            settings: make_class(py, SPECS[3], &[base.clone(), value.clone()])?,
            limits: make_class(py, SPECS[4], &[base.clone(), value])?,
            output: make_class(py, SPECS[5], &[base, os])?,
        })
    })
}

/// The exception of class `class` (one of `Classes`) with `message`, and
/// `errno` set where the operating system gave one (the message is kept as
/// it is: an OSError's `str` would otherwise be rebuilt from its parts).
fn raise(pick: fn(&Classes) -> &Py<PyType>, message: String, errno: Option<i32>) -> PyErr {
    Python::attach(|py| {
        let make = || -> PyResult<PyErr> {
            let class = pick(classes(py)?).bind(py);
            let e = class.call1((message.as_str(),))?;
            if let Some(n) = errno {
                e.setattr("errno", n)?;
            }
            Ok(PyErr::from_value(e))
        };
        // Making the classes fails only if the interpreter is broken;
        // the message still reaches the user.
        make().unwrap_or_else(|_| PinholeError::new_err(message.clone()))
    })
}

/// The library's error as the Python exception of its group, with the
/// library's message.
pub(crate) fn err(e: pinhole::Error) -> PyErr {
    let errno = match &e {
        pinhole::Error::Io { source, .. } | pinhole::Error::Output { source, .. } => {
            source.raw_os_error()
        }
        _ => None,
    };
    let pick: fn(&Classes) -> &Py<PyType> = match e.group() {
        ErrorGroup::MissingInput => |c| &c.missing_input,
        ErrorGroup::Unreadable => |c| &c.input,
        ErrorGroup::BadData => |c| &c.parse,
        ErrorGroup::Settings => |c| &c.settings,
        ErrorGroup::Limits => |c| &c.limits,
        ErrorGroup::Output => |c| &c.output,
    };
    raise(pick, e.to_string(), errno)
}

/// A `SettingsError`: the bindings' own check of an argument's value (a
/// setting, a camera or light parameter, an array's shape) failed.
pub(crate) fn settings_error(msg: impl Into<String>) -> PyErr {
    raise(|c| &c.settings, msg.into(), None)
}

/// A `LimitsError`: an argument exceeds what the library can take.
pub(crate) fn limits_error(msg: impl Into<String>) -> PyErr {
    raise(|c| &c.limits, msg.into(), None)
}

/// Adds `PinholeError` and the group classes to the module `m`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("PinholeError", py.get_type::<PinholeError>())?;
    m.add("InternalError", py.get_type::<InternalError>())?;
    m.add_function(pyo3::wrap_pyfunction!(_internal_panic, m)?)?;
    let c = classes(py)?;
    let all = [
        &c.input,
        &c.missing_input,
        &c.parse,
        &c.settings,
        &c.limits,
        &c.output,
    ];
    for ((name, _), class) in SPECS.iter().zip(all) {
        m.add(*name, class.bind(py))?;
    }
    Ok(())
}

pyo3::create_exception!(
    _pinhole,
    InternalError,
    pyo3::exceptions::PyRuntimeError,
    "A bug in pinhole: the library panicked. The message says where; please report it."
);

/// The message of a caught panic's payload.
fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".into())
}

/// Runs the library's work `f` with the GIL released (`Python::detach`),
/// a panic in it (a worker thread's too, which rayon passes on) caught and
/// raised as `InternalError`: "internal error: …; this is a bug in
/// pinhole: please report it …", never an abort or a `PanicException`.
pub(crate) fn detach<T, F>(py: Python<'_>, f: F) -> PyResult<T>
where
    F: pyo3::marker::Ungil + FnOnce() -> T + Send,
    T: pyo3::marker::Ungil + Send,
{
    py.detach(|| std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)))
        .map_err(|payload| {
            let message = panic_message(payload.as_ref());
            let message = message.lines().collect::<Vec<_>>().join(" ");
            InternalError::new_err(format!(
                "internal error: {message}; this is a bug in pinhole: please report it \
                 with the script and its input files"
            ))
        })
}

/// Panics inside [`detach`], for the test of the internal-error path (not
/// part of the public API).
#[pyfunction]
pub(crate) fn _internal_panic(py: Python<'_>) -> PyResult<()> {
    detach(py, || {
        panic!("a deliberate panic (pinhole._pinhole._internal_panic)")
    })
}
