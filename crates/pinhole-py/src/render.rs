//! The `render` and `render_svg` functions: resolve the camera, parse the
//! settings, call the library with the GIL released, and turn the frame
//! buffer, the auxiliary outputs and the counters into numpy arrays and
//! dicts (`render`) or SVG text (`render_svg`).

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use std::sync::{Arc, Mutex};

use pinhole::frame::check_size;
use pinhole::render::{CacheCounts, Frame, FrameStats, RenderOptions, SceneCache};

use crate::camera::Camera;
use crate::errors::{err, settings_error};
use crate::lend::{flat_vec3, lend, Buf, Pool};
use crate::scene::Scene;
use crate::settings::parse_settings;

/// The output names `render` knows, in order.
pub(crate) const OUTPUTS: [&str; 6] = pinhole::frame::OUTPUT_NAMES;

/// What a render call asks for, checked: the size, the options (with
/// the renderer and whether the auxiliary outputs are needed) and the
/// outputs.
pub(crate) struct Request {
    width: u32,
    height: u32,
    options: RenderOptions,
    wanted: Vec<String>,
    linear: bool,
}

impl Request {
    /// Checks the size and the outputs; `options` are the parsed settings.
    pub(crate) fn new(
        width: i64,
        height: i64,
        renderer: &str,
        outputs: Option<&Bound<'_, PyAny>>,
        linear: bool,
        mut options: RenderOptions,
    ) -> PyResult<Request> {
        let (width, height) = match (u32::try_from(width), u32::try_from(height)) {
            (Ok(w), Ok(h)) => (w, h),
            _ => {
                return Err(settings_error(format!(
                    "image size {width}x{height}: width and height must be positive"
                )))
            }
        };
        check_size(width, height).map_err(err)?;
        options.renderer = renderer.parse().map_err(|e: String| settings_error(e))?;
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
        options.aux_parts = pinhole::frame::AuxParts::from_outputs(&wanted);
        options.aux = options.aux_parts.any();
        // Without colour the renderers skip shading (the same depth and ids).
        options.color = wanted.iter().any(|w| w == "color");
        Ok(Request {
            width,
            height,
            options,
            wanted,
            linear,
        })
    }

    /// Whether a frame's array `name` (an output name, or `linear color`
    /// for the frame's float colour) is handed to numpy.
    fn hands(&self, name: &str) -> bool {
        match name {
            "linear color" => self.linear && self.wanted.iter().any(|w| w == "color"),
            "color" => false,
            _ => self.wanted.iter().any(|w| w == name),
        }
    }

    fn srgb(&self) -> bool {
        !self.linear && self.wanted.iter().any(|w| w == "color")
    }
}

/// A rendered frame with its sRGB bytes (encoded without the GIL).
type Rendered = (Frame, Option<Vec<u8>>);

/// Renders `scene` from each of `cameras` through `cache`, with the GIL
/// released for all of it: the texture settings applied to a snapshot of
/// the scene (a Python thread changing the scene meanwhile changes the
/// next render, not this one), lights for an unlit scene, the frames.
/// Renders sharing one cache take turns. Issues the texture warnings.
pub(crate) fn render_frames(
    py: Python<'_>,
    scene: &Scene,
    cache: &Mutex<SceneCache>,
    pool: &Pool,
    cameras: &[Camera],
    request: &Request,
) -> PyResult<(Vec<Rendered>, f64)> {
    let mut snapshot = scene.inner.clone();
    let (w, h, options) = (request.width, request.height, &request.options);
    let srgb = request.srgb();
    let start = std::time::Instant::now();
    let (frames, warnings) = crate::errors::detach(py, || {
        let projection = options.projection;
        let cams = cameras
            .iter()
            .map(|c| c.resolve(&snapshot, w, h, projection))
            .collect::<pinhole::Result<Vec<_>>>()?;
        let warnings = pinhole::render::prepare_scene(&mut snapshot, options)?;
        let mut cache = cache
            .lock()
            .map_err(|_| pinhole::Error::invalid("an earlier render of this scene failed"))?;
        if !pool.is_empty() {
            // The arrays of earlier frames that numpy has freed, for the
            // first of these frames.
            let (fb, aux) = pool.frame(w, h, |name| request.hands(name));
            cache.give_back(fb, Some(aux));
        }
        let frames = if snapshot.lights.is_empty() || cams.len() == 1 {
            // An unlit scene is lit per camera.
            let mut out = Vec::with_capacity(cams.len());
            for cam in &cams {
                let frame = if snapshot.lights.is_empty() {
                    let mut lit = snapshot.clone();
                    pinhole::render::light_if_unlit(&mut lit, cam);
                    cache.render(&lit, cam, w, h, options, None)?
                } else {
                    cache.render(&snapshot, cam, w, h, options, None)?
                };
                out.push(frame);
            }
            out
        } else {
            cache.render_many(&snapshot, &cams, w, h, options)?
        };
        // sRGB encoding too runs without the GIL.
        let frames: Vec<Rendered> = frames
            .into_iter()
            .map(|f| {
                let bytes = srgb.then(|| {
                    let mut bytes = pool.take_u8(3 * f.fb.color.len());
                    pinhole::output::to_srgb8_into(&f.fb, &mut bytes);
                    bytes
                });
                (f, bytes)
            })
            .collect();
        Ok::<_, pinhole::Error>((frames, warnings))
    })?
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
    Ok((frames, library_ms))
}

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
/// `pinhole.SETTINGS`. The GIL is released while preparing and rendering;
/// what the render derives from the scene is kept in the scene object for
/// its next render.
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
    let options = parse_settings(settings)?;
    let request = Request::new(width, height, renderer, outputs, linear, options)?;
    let camera = camera.unwrap_or_else(Camera::framed);
    let cache = Arc::clone(&scene.cache);
    let pool = &scene.pool;
    let (mut frames, library_ms) = render_frames(py, scene, &cache, pool, &[camera], &request)?;
    let (frame, srgb) = frames.pop().expect("one camera, one frame");
    let (out, rest) = frame_dict(py, frame, srgb, &request, library_ms, pool)?;
    recycle(&cache, rest);
    Ok(out)
}

/// A frame's requested outputs as numpy arrays (the buffers handed over,
/// not copied, lent from `pool`: see `crate::lend`), with its counters
/// under `_stats`; and what is left of the frame (the buffers not handed
/// over, for the cache to reuse).
pub(crate) fn frame_dict<'py>(
    py: Python<'py>,
    frame: Frame,
    mut srgb_bytes: Option<Vec<u8>>,
    request: &Request,
    library_ms: f64,
    pool: &Arc<Pool>,
) -> PyResult<(Bound<'py, PyDict>, Frame)> {
    let (h, w) = (request.height as usize, request.width as usize);
    let out = PyDict::new(py);
    let stats = stats_dict(py, &frame, library_ms)?;
    let mut frame = frame;
    let (fb, aux) = (&mut frame.fb, &mut frame.aux);
    let f32s = |v: Vec<f32>, shape: &[usize]| -> PyResult<Bound<'py, PyAny>> {
        Ok(lend(py, v, shape.to_vec(), pool, Buf::F32)?.into_any())
    };
    let i32s = |v: Vec<i32>| -> PyResult<Bound<'py, PyAny>> {
        Ok(lend(py, v, [h, w], pool, Buf::I32)?.into_any())
    };
    for name in &request.wanted {
        let array = match name.as_str() {
            "color" if request.linear => {
                f32s(flat_vec3(std::mem::take(&mut fb.color)), &[h, w, 3])?
            }
            "color" => {
                let v = srgb_bytes
                    .take()
                    .unwrap_or_else(|| pinhole::output::to_srgb8(fb));
                lend(py, v, [h, w, 3], pool, Buf::U8)?.into_any()
            }
            "depth" => f32s(std::mem::take(&mut fb.depth), &[h, w])?,
            "normal" | "albedo" | "instance_id" | "triangle_id" => {
                let a = aux.as_mut().expect("aux requested");
                match name.as_str() {
                    "normal" => f32s(flat_vec3(std::mem::take(&mut a.normal)), &[h, w, 3])?,
                    "albedo" => f32s(flat_vec3(std::mem::take(&mut a.albedo)), &[h, w, 3])?,
                    "instance_id" => i32s(std::mem::take(&mut a.instance_id))?,
                    _ => i32s(std::mem::take(&mut a.triangle_id))?,
                }
            }
            _ => continue,
        };
        out.set_item(name, array)?;
    }
    out.set_item("_stats", stats)?;
    Ok((out, frame))
}

/// Gives the buffers a frame did not hand over back to `cache`, unless
/// another thread is rendering through it (then they are dropped: this
/// thread holds the GIL and must not wait).
pub(crate) fn recycle(cache: &Mutex<SceneCache>, frame: Frame) {
    if let Ok(mut c) = cache.try_lock() {
        c.recycle(frame);
    }
}

/// A frame's counters as a dict.
fn stats_dict<'py>(
    py: Python<'py>,
    frame: &Frame,
    library_ms: f64,
) -> PyResult<Bound<'py, PyDict>> {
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
            stats.set_item("accel_reused", t.accel.reused)?;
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
    stats.set_item("prepare_ms", frame.prepare.as_secs_f64() * 1e3)?;
    stats.set_item("cache", counts_dict(py, &frame.cache)?)?;
    // The library call alone (camera, lights, render, sRGB encoding), for
    // overhead measurements.
    stats.set_item("library_ms", library_ms)?;
    Ok(stats)
}

/// A cache's counts as a dict.
pub(crate) fn counts_dict<'py>(py: Python<'py>, c: &CacheCounts) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("renders", c.renders)?;
    d.set_item("draw_lists", c.draw_lists)?;
    d.set_item("culled_draw_lists", c.culled_draw_lists)?;
    d.set_item("lighting_updates", c.lighting_updates)?;
    d.set_item("bounds", c.bounds)?;
    d.set_item("accel_builds", c.accel_builds)?;
    d.set_item("accel_rebuilds", c.accel_rebuilds)?;
    d.set_item("top_rebuilds", c.top_rebuilds)?;
    d.set_item("bsp_builds", c.bsp_builds)?;
    d.set_item("probe_builds", c.probe_builds)?;
    Ok(d)
}

/// A renderer prepared for one scene and one set of settings: what its
/// renders derive from the scene (the draw list, the ray tracer's
/// acceleration structure, bounds and buffers) is kept between them and
/// rebuilt only where the scene changed. Each render sees the scene as it
/// is then.
#[pyclass(module = "pinhole._pinhole", name = "Renderer")]
pub(crate) struct Renderer {
    scene: Py<Scene>,
    options: RenderOptions,
    renderer: String,
    cache: Arc<Mutex<SceneCache>>,
    pool: Arc<Pool>,
}

#[pymethods]
impl Renderer {
    /// A renderer of `scene` with `renderer` (`raster` or `trace`) and the
    /// keyword settings of `render`.
    #[new]
    #[pyo3(signature = (scene, renderer="raster", **settings))]
    fn new(
        scene: Py<Scene>,
        renderer: &str,
        settings: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Renderer> {
        let options = parse_settings(settings)?;
        // Checked now, so that a bad renderer name fails here.
        Request::new(1, 1, renderer, None, false, options.clone())?;
        Ok(Renderer {
            scene,
            options,
            renderer: renderer.to_string(),
            cache: Arc::new(Mutex::new(SceneCache::new())),
            pool: Arc::default(),
        })
    }

    /// One frame seen by `camera` (None: framed automatically); a dict of
    /// arrays as `render` returns.
    #[pyo3(signature = (camera=None, width=640, height=480, outputs=None, linear=false))]
    fn render<'py>(
        &self,
        py: Python<'py>,
        camera: Option<Camera>,
        width: i64,
        height: i64,
        outputs: Option<&Bound<'py, PyAny>>,
        linear: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let request = self.request(width, height, outputs, linear)?;
        let camera = camera.unwrap_or_else(Camera::framed);
        let scene = self.scene.borrow(py);
        let (mut frames, ms) =
            render_frames(py, &scene, &self.cache, &self.pool, &[camera], &request)?;
        let (frame, srgb) = frames.pop().expect("one camera, one frame");
        let (out, rest) = frame_dict(py, frame, srgb, &request, ms, &self.pool)?;
        recycle(&self.cache, rest);
        Ok(out)
    }

    /// One frame per camera of `cameras`, prepared once and rendered in
    /// parallel across views; a list of dicts (the Python class stacks
    /// them).
    #[pyo3(signature = (cameras, width=640, height=480, outputs=None, linear=false))]
    fn render_many<'py>(
        &self,
        py: Python<'py>,
        cameras: Vec<Camera>,
        width: i64,
        height: i64,
        outputs: Option<&Bound<'py, PyAny>>,
        linear: bool,
    ) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let request = self.request(width, height, outputs, linear)?;
        let scene = self.scene.borrow(py);
        let (frames, ms) = render_frames(py, &scene, &self.cache, &self.pool, &cameras, &request)?;
        let per = ms / frames.len().max(1) as f64;
        let mut out = Vec::with_capacity(frames.len());
        let mut rest = None;
        for (f, srgb) in frames {
            let (d, r) = frame_dict(py, f, srgb, &request, per, &self.pool)?;
            out.push(d);
            rest = Some(r);
        }
        if let Some(r) = rest {
            recycle(&self.cache, r);
        }
        Ok(out)
    }

    /// Bytes the renderer keeps, by part: `draw_list`, `accel`, `bounds`,
    /// `views` (per-view buffers) and `total`.
    fn memory<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let m = self.cache.lock().map(|c| c.memory()).unwrap_or_default();
        let d = PyDict::new(py);
        d.set_item("draw_list", m.draw_list)?;
        d.set_item("accel", m.accel)?;
        d.set_item("bounds", m.bounds)?;
        d.set_item("views", m.views)?;
        d.set_item("total", m.total())?;
        Ok(d)
    }

    /// What the renderer has built so far (draw lists, structures…).
    fn counts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = self.cache.lock().map(|c| c.counts()).unwrap_or_default();
        counts_dict(py, &c)
    }

    /// Drops what the renderer keeps (the next render builds it again).
    fn clear(&self) {
        if let Ok(mut c) = self.cache.lock() {
            c.clear();
        }
    }
}

impl Renderer {
    fn request(
        &self,
        width: i64,
        height: i64,
        outputs: Option<&Bound<'_, PyAny>>,
        linear: bool,
    ) -> PyResult<Request> {
        Request::new(
            width,
            height,
            &self.renderer,
            outputs,
            linear,
            self.options.clone(),
        )
    }
}

/// How many scene caches are alive in the process (`Scene` objects and
/// `Renderer`s each hold one): for tests that they are released.
#[pyfunction]
pub(crate) fn live_caches() -> usize {
    pinhole::render::live_caches()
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
    let camera = camera.unwrap_or_else(Camera::framed);
    let scene = &scene.inner;
    crate::errors::detach(py, || -> pinhole::Result<String> {
        let cam = camera.resolve(scene, width, height, options.projection)?;
        let wire = pinhole::render::wireframe(scene, &cam, width, height, &options)?;
        Ok(pinhole::raster::lines::vector::svg(
            &wire.segments,
            width,
            height,
            wire.background,
        ))
    })?
    .map_err(err)
}
