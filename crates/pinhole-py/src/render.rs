//! The `render` and `render_svg` functions: resolve the camera, parse the
//! settings, call the library with the GIL released, and turn the frame
//! buffer, the auxiliary outputs and the counters into numpy arrays and
//! dicts (`render`) or SVG text (`render_svg`).

use numpy::{IntoPyArray, PyArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use pinhole::frame::check_size;
use pinhole::render::{CameraSpec, FrameStats, Renderer};

use crate::camera::Camera;
use crate::errors::{err, settings_error};
use crate::scene::Scene;
use crate::settings::parse_settings;

/// The output names `render` knows, in order.
pub(crate) const OUTPUTS: [&str; 6] = [
    "color",
    "depth",
    "normal",
    "albedo",
    "instance_id",
    "triangle_id",
];

/// Renders `scene` seen by `camera` (None: framed automatically) at
/// `width`×`height` with the rasterizer or the ray tracer; returns a dict
/// of numpy arrays for the requested `outputs`:
///
/// - `color`: H×W×3 uint8 sRGB, or float32 linear RGB with `linear=True`;
/// - `depth`: H×W float32 view depth (distance from the eye plane along the
///   view axis, scene units), +inf for background;
/// - `normal`: H×W×3 float32 unit world normals facing the viewer, 0 for
///   background;
/// - `albedo`: H×W×3 float32 linear diffuse colour (times its texture) of
///   the visible surface, 0 for background;
/// - `instance_id`: H×W int32, the visible object's index (mesh objects in
///   the order added, then spheres, then planes), −1 for background;
/// - `triangle_id`: H×W int32, the visible triangle's index in its mesh
///   (0 for spheres and planes), −1 for background.
///
/// Settings (keyword arguments) are the command line's flags; see
/// `pinhole.SETTINGS`. The GIL is released while rendering.
#[pyfunction]
#[pyo3(signature = (scene, camera=None, width=640, height=480, renderer="raster", outputs=None, linear=false, **settings))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn render<'py>(
    py: Python<'py>,
    scene: &Scene,
    camera: Option<Camera>,
    width: i64,
    height: i64,
    renderer: &str,
    outputs: Option<&Bound<'py, PyAny>>,
    linear: bool,
    settings: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let (width, height) = match (u32::try_from(width), u32::try_from(height)) {
        (Ok(w), Ok(h)) => (w, h),
        _ => {
            return Err(settings_error(format!(
                "image size {width}x{height}: width and height must be positive"
            )))
        }
    };
    check_size(width, height).map_err(err)?;
    let renderer: Renderer = renderer.parse().map_err(|e: String| settings_error(e))?;
    let wanted: Vec<String> = match outputs {
        None => OUTPUTS.iter().map(|s| s.to_string()).collect(),
        Some(o) if o.is_instance_of::<PyString>() => vec![o.extract()?],
        Some(o) => o.extract().map_err(|_| {
            PyTypeError::new_err(format!("outputs: expected a sequence of names, got {o}"))
        })?,
    };
    if wanted.is_empty() {
        return Err(settings_error(format!(
            "outputs is empty: ask for some of {}",
            OUTPUTS.join(", ")
        )));
    }
    for w in &wanted {
        if !OUTPUTS.contains(&w.as_str()) {
            return Err(settings_error(format!(
                "unknown output '{w}' (expected {})",
                OUTPUTS.join(", ")
            )));
        }
    }
    let mut options = parse_settings(settings)?;
    options.renderer = renderer;
    options.aux = wanted.iter().any(|w| {
        matches!(
            w.as_str(),
            "normal" | "albedo" | "instance_id" | "triangle_id"
        )
    });
    let camera = camera.unwrap_or(Camera {
        spec: CameraSpec::default(),
        fixed: None,
    });
    let projection = options.projection;
    let mut scene = scene.inner.clone();
    let srgb = !linear && wanted.iter().any(|w| w == "color");
    let start = std::time::Instant::now();
    let (frame, mut srgb_bytes, warnings) = py
        .detach(move || {
            let camera = camera.resolve(&scene, width, height, projection)?;
            let warnings = pinhole::render::prepare_scene(&mut scene, &options)?;
            pinhole::render::light_if_unlit(&mut scene, &camera);
            let frame = pinhole::render::render(&scene, &camera, width, height, &options, None)?;
            // sRGB encoding too runs without the GIL.
            let bytes = srgb.then(|| pinhole::output::to_srgb8(&frame.fb));
            Ok::<_, pinhole::Error>((frame, bytes, warnings))
        })
        .map_err(err)?;
    let library_ms = start.elapsed().as_secs_f64() * 1e3;
    for w in warnings {
        PyErr::warn(
            py,
            &py.get_type::<pyo3::exceptions::PyUserWarning>(),
            &std::ffi::CString::new(format!("setting texture: {w}")).unwrap_or_default(),
            1,
        )?;
    }
    let (h, w) = (height as usize, width as usize);
    let out = PyDict::new(py);
    let fb = frame.fb;
    let mut aux = frame.aux;
    for name in &wanted {
        match name.as_str() {
            "color" if linear => {
                let v: Vec<f32> = fb.color.iter().flat_map(|c| c.to_array()).collect();
                out.set_item("color", v.into_pyarray(py).reshape([h, w, 3])?)?;
            }
            "color" => {
                let v = srgb_bytes
                    .take()
                    .unwrap_or_else(|| pinhole::output::to_srgb8(&fb));
                out.set_item("color", v.into_pyarray(py).reshape([h, w, 3])?)?;
            }
            "depth" => out.set_item("depth", fb.depth.clone().into_pyarray(py).reshape([h, w])?)?,
            "normal" => {
                let a = aux.as_ref().expect("aux requested");
                let v: Vec<f32> = a.normal.iter().flat_map(|n| n.to_array()).collect();
                out.set_item("normal", v.into_pyarray(py).reshape([h, w, 3])?)?;
            }
            "albedo" => {
                let a = aux.as_ref().expect("aux requested");
                let v: Vec<f32> = a.albedo.iter().flat_map(|n| n.to_array()).collect();
                out.set_item("albedo", v.into_pyarray(py).reshape([h, w, 3])?)?;
            }
            "instance_id" => {
                let a = aux.as_mut().expect("aux requested");
                let v = std::mem::take(&mut a.instance_id);
                out.set_item("instance_id", v.into_pyarray(py).reshape([h, w])?)?;
            }
            "triangle_id" => {
                let a = aux.as_mut().expect("aux requested");
                let v = std::mem::take(&mut a.triangle_id);
                out.set_item("triangle_id", v.into_pyarray(py).reshape([h, w])?)?;
            }
            _ => {}
        }
    }
    let stats = PyDict::new(py);
    match &frame.stats {
        FrameStats::Raster(r) => {
            stats.set_item("triangles", r.setup.triangles)?;
            stats.set_item("culled", r.setup.culled)?;
            stats.set_item("clipped", r.setup.clipped)?;
            stats.set_item("drawn", r.setup.binned)?;
            stats.set_item("pixels_shaded", r.shaded)?;
            stats.set_item("shadow_passes", r.shadow.passes)?;
            stats.set_item("shadow_ms", r.shadow.time.as_secs_f64() * 1e3)?;
        }
        FrameStats::Trace(t) => {
            stats.set_item("accel", t.accel.kind.name())?;
            stats.set_item("build_ms", t.accel.build.as_secs_f64() * 1e3)?;
            stats.set_item("primary_rays", t.primary_rays)?;
            stats.set_item("shadow_rays", t.shadow_rays)?;
            stats.set_item("secondary_rays", t.secondary_rays)?;
        }
    }
    if let Some(c) = &frame.cull {
        stats.set_item("nodes_tested", c.nodes_tested)?;
        stats.set_item("nodes_outside", c.nodes_outside)?;
        stats.set_item("nodes_inside", c.nodes_inside)?;
        stats.set_item("objects_culled", c.objects_culled)?;
        stats.set_item("triangles_culled", c.triangles_culled)?;
    }
    if let Some((c, _)) = &frame.casters {
        stats.set_item("caster_passes", c.passes)?;
        stats.set_item("casters_kept", c.kept)?;
        stats.set_item("casters_culled", c.culled)?;
    }
    // The library call alone (camera, lights, render, sRGB encoding), for
    // overhead measurements.
    stats.set_item("library_ms", library_ms)?;
    out.set_item("_stats", stats)?;
    Ok(out)
}

/// The scene's clipped wireframe as SVG text, as `pinhole render -o
/// x.svg` writes it: back faces culled (setting `cull`), shared edges
/// once. Settings as `render` (those of the rasterizer's geometry apply).
#[pyfunction]
#[pyo3(signature = (scene, camera=None, width=640, height=480, **settings))]
pub(crate) fn render_svg(
    py: Python<'_>,
    scene: &Scene,
    camera: Option<Camera>,
    width: u32,
    height: u32,
    settings: Option<&Bound<'_, PyDict>>,
) -> PyResult<String> {
    check_size(width, height).map_err(err)?;
    let options = parse_settings(settings)?;
    let camera = camera.unwrap_or(Camera {
        spec: CameraSpec::default(),
        fixed: None,
    });
    let scene = &scene.inner;
    py.detach(|| -> pinhole::Result<String> {
        let cam = camera.resolve(scene, width, height, options.projection)?;
        let wire = pinhole::render::wireframe(scene, &cam, width, height, &options)?;
        Ok(pinhole::raster::lines::vector::svg(
            &wire.segments,
            width,
            height,
            wire.background,
        ))
    })
    .map_err(err)
}
