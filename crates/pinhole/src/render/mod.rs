//! One render, end to end: a scene and a camera description in, colour,
//! depth and (on request) the auxiliary outputs out.
//!
//! The facade every front end shares (the command line, the Python
//! package, the benches), and the only module that knows both renderers:
//! the settings table ([`settings`]) and the options it fills
//! ([`RenderOptions`]), camera framing from a partial description
//! ([`CameraSpec::resolve`]), default lights for an unlit model
//! ([`light_if_unlit`]), the scene edits some settings ask for
//! ([`prepare_scene`]), the choice of renderer with the points and lines
//! composited over a traced frame ([`render`]), and the clipped wireframe
//! as vector segments ([`wireframe`]).

pub mod cache;
pub mod memory;
mod options;
mod prepared;
pub mod probes;
pub mod settings;

use cache::ViewScratch;
pub use cache::{live_caches, CacheCounts, CacheMemory, SceneCache};
pub use options::{RenderOptions, Renderer};
pub use prepared::PreparedRenderer;

use std::time::{Duration, Instant};

use glam::Vec3;

use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::frame::AuxBuffers;
use crate::frame::FrameBuffer;
use crate::raster::lines::vector::Segment;
use crate::raster::shadow::{cull_casters, CasterStats};
use crate::raster::{BspScene, RasterView, RenderStats, Visibility};
use crate::scene::cull::{CullStats, FrustumCuller, SceneBounds};
use crate::scene::{DrawList, Scene};
use crate::shade::ShadingMode;
use crate::trace::{TraceScene, TraceStats, Tracer};

pub use crate::scene::camera::{CameraSpec, DEFAULT_VIEW_DIRECTION};

/// Gives a scene without lights (and without emissive surfaces) the two default lights of
/// [`Scene::add_default_lights`], placed for `camera`. A camera inside the
/// scene's bounds, well within them (in a room, an atrium), gets a headlight at the eye
/// instead: lights outside would be shut out by the model's walls, and with
/// shadows on everything would be dark; a headlight's shadows fall behind
/// what casts them, out of sight.
pub fn light_if_unlit(scene: &mut Scene, camera: &Camera) {
    // A scene with emissive surfaces is lit by them (area lights).
    if scene.lights.is_empty() && !crate::scene::emitters::has_emitters(scene) {
        let bounds = scene.framing_bounds();
        let eye = camera.view.eye;
        // Inside with a margin of a twentieth of the box on every side: a
        // camera just over a floor, level with the top of the scene, stands
        // outside it.
        let margin = (bounds.max - bounds.min) * 0.05;
        let inside = !bounds.is_empty()
            && eye.cmpgt(bounds.min + margin).all()
            && eye.cmplt(bounds.max - margin).all();
        if inside {
            scene
                .lights
                .push(crate::scene::Light::point(eye, Vec3::new(1.0, 0.96, 0.9)));
            return;
        }
        let (center, radius) = bounds.bounding_sphere();
        let to_eye = (camera.view.eye - center).normalize_or(Vec3::Z);
        scene.add_default_lights(center, radius, to_eye, camera.view.v);
    }
}

/// Edits `scene` as the texture, normal-map and environment settings ask
/// (a diffuse map on every material, every texture's filter and wrap,
/// normal maps off, the environment loaded); returns the warnings of the
/// texture override. Front ends call it once after loading, before
/// [`render`], which draws the scene as it is.
pub fn prepare_scene(scene: &mut Scene, options: &RenderOptions) -> Result<Vec<String>> {
    let warnings = crate::scene::retexture::apply(scene, &options.texture_override())?;
    if !options.normal_maps {
        crate::scene::normal_map::strip_normal_maps(scene);
    }
    if let Some(text) = &options.environment {
        let env =
            crate::scene::load::environment::load_environment(text, options.environment_light)?;
        scene.environment = Some(std::sync::Arc::new(env));
    }
    Ok(warnings)
}

/// A file's cameras: (name, camera) pairs.
pub type NamedCameras = Vec<(String, Camera)>;

/// Camera `index` of a file's `cameras`, refitted to an image of `aspect`
/// (width over height); an index out of range is an error, starting with
/// `what` (how the caller names the index), that says how many cameras
/// there are.
pub fn file_camera(
    cameras: &[(String, Camera)],
    index: usize,
    aspect: f32,
    what: &str,
) -> Result<Camera> {
    let Some((_, camera)) = cameras.get(index) else {
        return Err(Error::invalid(match cameras.len() {
            0 => format!("{what} {index}: the model has no cameras"),
            n => format!(
                "{what} {index}: the model has {n} camera{} (0..={})",
                if n == 1 { "" } else { "s" },
                n - 1
            ),
        }));
    };
    crate::scene::load::gltf::fit_aspect(camera, aspect)
}

/// The counters of whichever renderer ran.
#[derive(Clone, Debug)]
pub enum FrameStats {
    /// The rasterizer's.
    Raster(RenderStats),
    /// The ray tracer's.
    Trace(TraceStats),
}

/// One rendered frame.
#[derive(Clone, Debug)]
pub struct Frame {
    /// Colour (linear) and view depth.
    pub fb: FrameBuffer,
    /// Instance and triangle ids and normals, when asked for.
    pub aux: Option<AuxBuffers>,
    /// What the renderer counted.
    pub stats: FrameStats,
    /// What frustum culling counted, when it ran.
    pub cull: Option<CullStats>,
    /// How long frustum culling took, with the scene's bounds and the draw
    /// list, when it ran.
    pub cull_time: Option<Duration>,
    /// With frustum culling and shadow maps: what culling the shadow
    /// casters per light counted (`raster::shadow::casters`), and how long it took
    /// with their draw list.
    pub casters: Option<(CasterStats, Duration)>,
    /// How long bringing the cached scene state up to date took (the draw
    /// list, bounds and acceleration structure when they were built for
    /// this frame; near zero when all were kept).
    pub prepare: Duration,
    /// What the cache the frame was rendered through has built so far
    /// ([`SceneCache::counts`]; a one-off [`render`] has a new cache).
    pub cache: CacheCounts,
}

/// Renders `scene` as `camera` sees it at `width`×`height`. The scene is
/// drawn as it is (see [`light_if_unlit`] for a model without lights).
/// `progress` gets (units done, units) from worker threads. Everything
/// the render derives from the scene is built for it and dropped after:
/// to render several views of one scene, keep a [`SceneCache`] (or a
/// [`PreparedRenderer`]), whose renders are bit-identical to this one's.
pub fn render(
    scene: &Scene,
    camera: &Camera,
    width: u32,
    height: u32,
    options: &RenderOptions,
    progress: Option<&(dyn Fn(usize, usize) + Sync)>,
) -> Result<Frame> {
    SceneCache::new().render(scene, camera, width, height, options, progress)
}

impl SceneCache {
    /// [`render`](crate::render::render), reusing what earlier renders
    /// through this cache derived from the scene where it is unchanged
    /// (see [`cache`](self::cache)).
    pub fn render(
        &mut self,
        scene: &Scene,
        camera: &Camera,
        width: u32,
        height: u32,
        options: &RenderOptions,
        progress: Option<&(dyn Fn(usize, usize) + Sync)>,
    ) -> Result<Frame> {
        memory::check(scene, width, height, 1, options)?;
        let lit = self.stand_ins(scene, options);
        let scene = lit.as_ref().unwrap_or(scene);
        self.in_pool(options.threads, |cache| {
            let fb = cache.views[0].frame_buffer(width, height)?;
            let prepare = cache.sync(scene, options)?;
            let probes = cache.probes(scene, options)?;
            let (shared, view) = (&cache.shared, &mut cache.views[0]);
            let (frame, culled) =
                render_view(shared, view, scene, camera, fb, options, probes, progress)?;
            Ok(cache.finish(frame, culled, prepare))
        })
    }

    /// One frame per camera of `cameras`, each equal to
    /// [`SceneCache::render`]'s for that camera: the scene is prepared
    /// once, then the views are rendered in parallel when the images are
    /// small (several at a time, each with its own buffers), every view's
    /// own work parallel too.
    pub fn render_many(
        &mut self,
        scene: &Scene,
        cameras: &[Camera],
        width: u32,
        height: u32,
        options: &RenderOptions,
    ) -> Result<Vec<Frame>> {
        use rayon::prelude::*;
        crate::frame::check_size(width, height)?;
        if cameras.is_empty() {
            return Ok(Vec::new());
        }
        memory::check(scene, width, height, cameras.len(), options)?;
        let lit = self.stand_ins(scene, options);
        let scene = lit.as_ref().unwrap_or(scene);
        self.in_pool(options.threads, |cache| {
            let prepare = cache.sync(scene, options)?;
            let probes = cache.probes(scene, options)?;
            cache.shared.counts.renders += cameras.len() as u64 - 1;
            // Views side by side only where one image does not fill the
            // threads (its bands are its parallel work): a lane per 64 Ki
            // pixels short of a thread's share.
            let threads = rayon::current_num_threads();
            let pixels = (width as usize * height as usize).max(1);
            let lanes = (threads * 65_536 / pixels).clamp(1, threads.min(cameras.len()));
            while cache.views.len() < lanes {
                cache.views.push(ViewScratch::default());
            }
            // Views in contiguous groups, one group per lane, in order.
            let per = cameras.len().div_ceil(lanes);
            let shared = &cache.shared;
            let groups: Vec<Result<Vec<(Frame, u64)>>> = cache.views[..lanes]
                .par_iter_mut()
                .zip(cameras.par_chunks(per))
                .map(|(view, cams)| {
                    cams.iter()
                        .map(|c| {
                            let fb = view.frame_buffer(width, height)?;
                            render_view(shared, view, scene, c, fb, options, probes.clone(), None)
                        })
                        .collect()
                })
                .collect();
            let mut frames = Vec::with_capacity(cameras.len());
            for g in groups {
                for (f, culled) in g? {
                    frames.push(cache.finish(f, culled, prepare));
                }
            }
            Ok(frames)
        })
    }

    /// The BSP trees (`visibility = bsp`) of the full draw list prepared
    /// for `scene` ([`SceneCache::prepare`] first), as renders use them:
    /// the kept ones, else built now, with how long building took (`None`
    /// when kept). For timing the traversal alone (`pinhole bench bsp`).
    pub fn bsp_scene(&self) -> Result<(&BspScene, Option<Duration>)> {
        self.shared.bsp()
    }

    /// Brings the cache up to date for renders of `scene` with `options`
    /// without rendering (the benches time this); returns how long it took.
    pub fn prepare(&mut self, scene: &Scene, options: &RenderOptions) -> Result<Duration> {
        self.in_pool(options.threads, |cache| cache.sync(scene, options))
    }

    /// The ray tracer's view of `scene` through the structure prepared for
    /// it ([`SceneCache::prepare`] with the trace renderer first): for
    /// queries of rays other than a camera's (`pinhole bench trace`).
    pub fn trace_scene<'a>(&'a self, scene: &'a Scene) -> Result<TraceScene<'a>> {
        let (accel, fresh) = self.shared.accel()?;
        let mut ts = TraceScene::with_accel(scene, self.shared.draw(), accel)?;
        if !fresh {
            ts.mark_reused();
        }
        Ok(ts)
    }

    /// Runs `f` in the pool of `threads` threads (kept between renders),
    /// or in the current pool.
    fn in_pool<T: Send>(
        &mut self,
        threads: Option<usize>,
        f: impl FnOnce(&mut SceneCache) -> Result<T> + Send,
    ) -> Result<T> {
        self.pool(threads)?;
        match self.pool.take() {
            None => f(self),
            Some((n, pool)) => {
                let out = pool.install(|| f(self));
                self.pool = Some((n, pool));
                out
            }
        }
    }

    /// Brings the shared state up to date for a render with `options`.
    fn sync(&mut self, scene: &Scene, options: &RenderOptions) -> Result<Duration> {
        scene.validate()?;
        let raster = options.renderer == Renderer::Raster;
        let needs = cache::Needs {
            graph: raster && options.cull_frustum,
            bounds: raster && options.cull_frustum && options.shadows,
            accel: (!raster).then_some((options.accel, options.levels)),
        };
        self.shared.sync(scene, needs)
    }

    /// A frame's cache facts, counted.
    fn finish(&mut self, mut frame: Frame, culled: u64, prepare: Duration) -> Frame {
        self.shared.counts.culled_draw_lists += culled;
        frame.prepare = prepare;
        frame.cache = self.counts();
        frame
    }

    /// For the rasterizer, `scene` with stand-in spot lights for its
    /// emissive surfaces (`scene::emitters`), when it has any (kept while
    /// the emitters are unchanged).
    fn stand_ins(&mut self, scene: &Scene, options: &RenderOptions) -> Option<Scene> {
        (options.renderer == Renderer::Raster)
            .then(|| {
                self.extras
                    .with_stand_ins(scene, options.area_light_samples)
            })
            .flatten()
    }

    /// The environment probes of a rasterized colour frame of `scene`
    /// (`render::probes`), kept while the scene and their settings are
    /// unchanged; `None` for the ray tracer and for frames without colour.
    fn probes(
        &mut self,
        scene: &Scene,
        options: &RenderOptions,
    ) -> Result<Option<std::sync::Arc<crate::raster::probe::Probes>>> {
        if options.renderer != Renderer::Raster || !options.color {
            return Ok(None);
        }
        self.extras.probes(scene, options)
    }
}

/// One view of a prepared scene into `fb` (whose old contents every
/// pixel's write replaces), with the environment probes `probes` (the
/// rasterizer's); returns the frame and how many culled draw lists it
/// flattened.
#[allow(clippy::too_many_arguments)]
fn render_view(
    shared: &cache::Shared,
    scratch: &mut ViewScratch,
    scene: &Scene,
    camera: &Camera,
    mut fb: FrameBuffer,
    options: &RenderOptions,
    probes: Option<std::sync::Arc<crate::raster::probe::Probes>>,
    progress: Option<&(dyn Fn(usize, usize) + Sync)>,
) -> Result<(Frame, u64)> {
    let (width, height) = (fb.width, fb.height);
    let unshaded;
    let options = if options.color {
        options
    } else {
        // Depth and the auxiliary outputs only. The ray tracer's depth
        // mode casts the primary rays alone; the rasterizer keeps its mode
        // (its Phong lanes compute the view depth in their own order, an
        // ulp apart from the other modes') without shadow maps.
        unshaded = RenderOptions {
            shading: match options.renderer {
                Renderer::Trace => ShadingMode::Depth,
                Renderer::Raster => options.shading,
            },
            shadows: false,
            ..options.clone()
        };
        &unshaded
    };
    // Both renderers write every pixel of the frame buffer and of the
    // auxiliary buffers asked for: reused ones need no clearing.
    let aux_buffers = options
        .aux
        .then(|| AuxBuffers::reuse(scratch.spare_aux.take(), width, height, options.aux_parts));
    let raster = options.raster_settings();
    let shadows = options.shadow_settings(width, height)?;
    let (mut cull, mut cull_time) = (None, None);
    let mut caster_stats = None;
    let mut culled = 0u64;
    let ViewScratch {
        rasterizer: r,
        view: view_slot,
        casters: caster_slot,
        ..
    } = scratch;
    let (stats, aux) = match options.renderer {
        Renderer::Raster => {
            let clip = camera.clip_from_world();
            let draw = if options.cull_frustum {
                let start = Instant::now();
                let visible = FrustumCuller::new().cull(scene, shared.graph()?, &clip);
                let all = visible.objects.len() == scene.objects.len()
                    && visible.spheres.len() == scene.spheres.len();
                let draw = if all {
                    shared.draw()
                } else {
                    cache::Culled::get(
                        view_slot,
                        scene,
                        shared.generation,
                        &visible.objects,
                        &visible.spheres,
                        &mut culled,
                    )
                };
                (cull, cull_time) = (Some(visible.stats), Some(start.elapsed()));
                draw
            } else {
                shared.draw()
            };
            r.set_shadows(shadows)?;
            r.set_shadow_bounds(None);
            r.depth_only = !options.color;
            // Mirrors and glass: environment probes (`render::probes`).
            r.set_probes(probes);
            // Culling keeps what the camera sees, and casters outside it
            // shadow inside: the casters are culled per light instead,
            // against the volumes of the lights' depth passes, and the maps
            // fitted to the whole scene's bounds (`raster::shadow::casters`).
            let shaded = !options.wireframe
                && matches!(options.shading, ShadingMode::Phong | ShadingMode::Flat);
            let mut casters = draw;
            if shadows.enabled && options.cull_frustum && shaded {
                let start = Instant::now();
                let bounds = *shared.bounds()?;
                let set = cull_casters(scene, shared.graph()?, &bounds, &clip, shadows.map_size);
                casters = if set.is_all(scene) {
                    shared.draw()
                } else {
                    cache::Culled::get(
                        caster_slot,
                        scene,
                        shared.generation,
                        &set.objects,
                        &set.spheres,
                        &mut culled,
                    )
                };
                r.set_shadow_bounds(Some(bounds));
                let stats = CasterStats {
                    triangles: casters.triangles.len(),
                    ..set.stats
                };
                caster_stats = Some((stats, start.elapsed()));
            }
            let view = RasterView::from_camera(camera);
            let settings = &raster;
            if let Some(aux) = aux_buffers {
                let (s, a) = crate::raster::aov::render_raster(
                    r, draw, casters, &view, settings, &mut fb, aux, progress,
                )?;
                (FrameStats::Raster(s), Some(a))
            } else {
                // BSP trees of the full draw list are kept by the cache; a
                // culled list gets its own, built in the frame.
                let full = std::ptr::eq(draw, shared.draw());
                let bsp = match options.visibility {
                    Visibility::Bsp if full && !options.wireframe => Some(shared.bsp()?.0),
                    _ => None,
                };
                let s = r.render_with(draw, casters, bsp, &view, settings, &mut fb, progress)?;
                (FrameStats::Raster(s), None)
            }
        }
        Renderer::Trace => {
            let ts = options.trace_settings();
            ts.validate()?;
            if let Some(s) = &ts.scissor {
                s.validate(width, height)?;
            }
            let draw = shared.draw();
            let (accel, fresh) = shared.accel()?;
            let mut trace_scene = TraceScene::with_accel(scene, draw, accel)?;
            if !fresh {
                trace_scene.mark_reused();
            }
            if options.measure_rays {
                trace_scene.measure_queries(&measured_rays(camera, width, height), 1.0);
            }
            let trace_scene = trace_scene;
            let mut tracer = Tracer::new(&trace_scene, camera, ts)?;
            // Depth as grey comes after the points and lines are drawn.
            tracer.depth_grey = false;
            tracer.color = options.color;
            let (mut s, mut aux) = if let Some(aux) = aux_buffers {
                let (s, a) = crate::trace::aov::render_trace(
                    &tracer,
                    scene,
                    &trace_scene,
                    draw,
                    &mut fb,
                    aux,
                    progress,
                );
                (s, Some(a))
            } else {
                (tracer.render(&mut fb, progress), None)
            };
            s.primitives = crate::raster::lines::overlay::overlay(
                &draw.primitives,
                camera,
                options.line_algorithm,
                ts.scissor,
                &mut fb,
                aux.as_mut(),
            );
            if ts.shading == ShadingMode::Depth && options.color {
                crate::frame::depth_to_grey(&mut fb);
            }
            (FrameStats::Trace(s), aux)
        }
    };
    let frame = Frame {
        fb,
        aux,
        stats,
        cull,
        cull_time,
        casters: caster_stats,
        prepare: Duration::ZERO,
        cache: CacheCounts::default(),
    };
    Ok((frame, culled))
}

/// The primary rays [`RenderOptions::measure_rays`] measures: through the
/// centre of every 4th pixel of every 4th row.
fn measured_rays(camera: &Camera, width: u32, height: u32) -> Vec<crate::trace::Ray> {
    let gen = crate::trace::camera::CameraRays::new(camera, width, height);
    (0..height)
        .step_by(4)
        .flat_map(|y| (0..width).step_by(4).map(move |x| (x, y)))
        .map(|(x, y)| gen.ray(x as f32 + 0.5, y as f32 + 0.5, (0.5, 0.5)))
        .collect()
}

/// A clipped wireframe: what [`wireframe`] returns.
#[derive(Clone, Debug)]
pub struct Wireframe {
    /// The segments, in window coordinates, in draw order.
    pub segments: Vec<Segment>,
    /// The scene's background colour (linear).
    pub background: Vec3,
    /// What frustum culling counted, when it ran.
    pub cull: Option<CullStats>,
    /// How long frustum culling took, with the scene's bounds and the draw
    /// list, when it ran.
    pub cull_time: Option<Duration>,
}

/// The rasterizer's clipped wireframe of `scene` as `camera` sees it at
/// `width`×`height` (the vector output: [`crate::raster::lines::vector`]): the
/// same draw list as [`render`]'s rasterizer (`options.cull_frustum`),
/// and the options' culling, viewport and scissor. The renderer,
/// shadows and the ray tracer's options are not used.
pub fn wireframe(
    scene: &Scene,
    camera: &Camera,
    width: u32,
    height: u32,
    options: &RenderOptions,
) -> Result<Wireframe> {
    let (draw, cull, cull_time) = timed_draw_list(scene, camera, options.cull_frustum);
    let segments = crate::raster::lines::vector::wireframe_segments(
        &draw,
        &camera.clip_from_world(),
        &options.raster_settings(),
        width,
        height,
    )?;
    Ok(Wireframe {
        segments,
        background: draw.background,
        cull,
        cull_time,
    })
}

/// [`raster_draw_list`] and, when culling ran, how long it took.
fn timed_draw_list(
    scene: &Scene,
    camera: &Camera,
    cull_frustum: bool,
) -> (DrawList, Option<CullStats>, Option<Duration>) {
    let start = Instant::now();
    let (draw, cull) = raster_draw_list(scene, camera, cull_frustum);
    let time = cull.is_some().then(|| start.elapsed());
    (draw, cull, time)
}

/// The rasterizer's draw list: with `cull_frustum`, only the objects whose
/// bounding volumes meet `camera`'s view volume, and the culler's counts;
/// else every object.
pub fn raster_draw_list(
    scene: &Scene,
    camera: &Camera,
    cull_frustum: bool,
) -> (DrawList, Option<CullStats>) {
    if !cull_frustum {
        return (DrawList::from_scene(scene), None);
    }
    let bounds = SceneBounds::new(scene);
    let visible = FrustumCuller::new().cull(scene, &bounds, &camera.clip_from_world());
    (visible.draw_list(scene), Some(visible.stats))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Material;
    use glam::Mat4;

    /// An infinite floor under a framed sphere is seen from just below the
    /// eye to far off: near and far reach past the sphere's bounds (the
    /// floor showed as a band cut at both before).
    #[test]
    fn framing_reaches_an_infinite_floor_from_below_the_eye_to_far_off() {
        let mut s = Scene::default();
        s.spheres.push(crate::scene::Sphere {
            name: "ball".into(),
            center: Vec3::new(0.0, 0.5, 0.0),
            radius: 0.5,
            material: Material::default(),
        });
        let spec = CameraSpec {
            eye: Some(Vec3::new(0.0, 2.0, 5.0)),
            target: Some(Vec3::new(0.0, 0.5, 0.0)),
            ..CameraSpec::default()
        };
        // (pixel row, whether the floor there lies within near..far)
        let floor_seen = |s: &Scene| {
            let cam = spec.resolve(s, 16.0 / 9.0).unwrap();
            let rays = crate::trace::camera::CameraRays::new(&cam, 64, 36);
            [35.5f32, 12.0].map(|y| {
                let r = rays.ray(32.0, y, (0.5, 0.5));
                let t = -r.origin.y / r.direction.y;
                t > 0.0 && t <= 1.0
            })
        };
        assert_eq!(
            floor_seen(&s),
            [false, false],
            "no plane: fitted to the ball"
        );
        s.planes.push(crate::scene::Plane {
            name: "floor".into(),
            point: Vec3::ZERO,
            normal: Vec3::Y,
            material: Material::default(),
        });
        assert_eq!(floor_seen(&s), [true, true]);
    }

    /// A closed room: a cube of edge 10 turned inside out (its faces point
    /// inwards), and no lights.
    fn room() -> Scene {
        let mut mesh = crate::geometry::procedural::cube(10.0).unwrap();
        for t in &mut mesh.triangles {
            t.swap(1, 2);
        }
        for n in &mut mesh.normals {
            *n = -*n;
        }
        let mut scene = Scene::default();
        scene.add(
            "room",
            mesh,
            Mat4::IDENTITY,
            Material::plastic(Vec3::splat(0.8)),
        );
        scene
    }

    #[test]
    fn a_camera_inside_an_unlit_model_gets_a_headlight_and_sees_lit_walls() {
        for renderer in [Renderer::Raster, Renderer::Trace] {
            let mut scene = room();
            let spec = CameraSpec {
                eye: Some(Vec3::new(1.0, 0.5, 2.0)),
                target: Some(Vec3::new(0.0, 0.0, -5.0)),
                ..CameraSpec::default()
            };
            let camera = spec.resolve(&scene, 1.0).unwrap();
            light_if_unlit(&mut scene, &camera);
            assert_eq!(scene.lights.len(), 1);
            let options = RenderOptions {
                renderer,
                ..RenderOptions::default()
            };
            assert!(options.shadows);
            let frame = render(&scene, &camera, 32, 32, &options, None).unwrap();
            let centre = frame.fb.color[16 * 32 + 16];
            // The far wall faces the eye: Lambert with n·l near 1, far
            // above the ambient term alone.
            assert!(centre.x > 0.3, "{renderer:?}: the wall is dark: {centre:?}");
        }
    }

    #[test]
    fn measuring_rays_fills_the_per_ray_counts_and_leaves_the_pixels_alone() {
        let mut scene = room();
        let camera = CameraSpec::default().resolve(&scene, 1.0).unwrap();
        light_if_unlit(&mut scene, &camera);
        let options = RenderOptions {
            renderer: Renderer::Trace,
            ..RenderOptions::default()
        };
        let per_ray = |measure_rays| {
            let o = RenderOptions {
                measure_rays,
                ..options.clone()
            };
            let frame = render(&scene, &camera, 32, 32, &o, None).unwrap();
            let FrameStats::Trace(t) = frame.stats else {
                panic!("the ray tracer ran")
            };
            (frame.fb, t.accel.per_ray)
        };
        let (plain, none) = per_ray(false);
        let (measured, some) = per_ray(true);
        assert_eq!(none, None);
        // Every measured ray visits at least the root; most meet the
        // room's box and test some of its 12 triangles, none more than 12.
        let (nodes, prims) = some.expect("measured");
        let triangles = scene.triangle_count() as f64;
        assert!(nodes >= 1.0, "{nodes}");
        assert!(prims > 0.0 && prims <= triangles, "{prims} of {triangles}");
        assert_eq!(plain.color, measured.color);
        assert_eq!(plain.depth, measured.depth);
    }

    #[test]
    fn the_wireframe_is_the_same_culled_or_not_and_reports_culling_only_when_it_ran() {
        let mut scene = room();
        // A second room far behind the eye: culled away, no segment lost.
        let far = scene.objects[0].mesh.clone();
        scene.add(
            "behind",
            (*far).clone(),
            Mat4::from_translation(Vec3::new(0.0, 0.0, 500.0)),
            Material::plastic(Vec3::ONE),
        );
        let spec = CameraSpec {
            eye: Some(Vec3::new(0.0, 0.0, 30.0)),
            target: Some(Vec3::ZERO),
            ..CameraSpec::default()
        };
        let camera = spec.resolve(&scene, 1.0).unwrap();
        let wire = |cull_frustum| {
            let o = RenderOptions {
                cull_frustum,
                ..RenderOptions::default()
            };
            wireframe(&scene, &camera, 64, 64, &o).unwrap()
        };
        let (all, culled) = (wire(false), wire(true));
        assert!(all.cull.is_none() && all.cull_time.is_none());
        let stats = culled.cull.expect("culling ran");
        assert!(culled.cull_time.is_some());
        assert_eq!(stats.objects_culled, 1);
        assert!(!all.segments.is_empty());
        assert_eq!(all.segments, culled.segments);
        assert_eq!(all.background, culled.background);
    }

    #[test]
    fn a_camera_outside_gets_the_two_studio_lights() {
        let mut scene = room();
        let camera = CameraSpec::default().resolve(&scene, 1.0).unwrap();
        light_if_unlit(&mut scene, &camera);
        assert_eq!(scene.lights.len(), 2);
    }
}
