//! A prepared renderer: one scene and one set of options, rendered from
//! many cameras with what the renders derive from the scene kept between
//! them ([`SceneCache`]).

use super::{light_if_unlit, prepare_scene, CacheCounts, CacheMemory, Frame, RenderOptions};
use super::{Renderer, SceneCache};
use crate::camera::Camera;
use crate::error::Result;
use crate::scene::Scene;

/// A scene made ready to render with fixed options: the texture settings
/// applied once ([`prepare_scene`]), then every [`render`](Self::render)
/// reuses the draw list, bounds and acceleration structure of the last
/// while the scene is unchanged. Edit the scene through
/// [`scene_mut`](Self::scene_mut): the next render sees the change and
/// rebuilds only what it affects (see [`super::cache`]).
///
/// A scene without lights is lit per camera as [`light_if_unlit`] lights
/// it (a copy of the scene gets the lights, so the draw list's lights are
/// patched per view and views are rendered one after another).
pub struct PreparedRenderer {
    scene: Scene,
    options: RenderOptions,
    cache: SceneCache,
    warnings: Vec<String>,
}

impl PreparedRenderer {
    /// Prepares `scene` for renders with `options` (checked here).
    pub fn new(mut scene: Scene, options: RenderOptions) -> Result<PreparedRenderer> {
        options.check()?;
        scene.validate()?;
        let warnings = prepare_scene(&mut scene, &options)?;
        Ok(PreparedRenderer {
            scene,
            options,
            cache: SceneCache::new(),
            warnings,
        })
    }

    /// The warnings of preparing the scene (texture overrides).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// The scene.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The scene, to edit: the next render sees the changes.
    pub fn scene_mut(&mut self) -> &mut Scene {
        &mut self.scene
    }

    /// The options.
    pub fn options(&self) -> &RenderOptions {
        &self.options
    }

    /// Which renderer runs.
    pub fn renderer(&self) -> Renderer {
        self.options.renderer
    }

    /// Renders the scene as `camera` sees it at `width`×`height`.
    pub fn render(&mut self, camera: &Camera, width: u32, height: u32) -> Result<Frame> {
        self.render_with_progress(camera, width, height, None)
    }

    /// [`render`](Self::render) reporting (units done, units) to
    /// `progress` from worker threads.
    pub fn render_with_progress(
        &mut self,
        camera: &Camera,
        width: u32,
        height: u32,
        progress: Option<&(dyn Fn(usize, usize) + Sync)>,
    ) -> Result<Frame> {
        if self.scene.lights.is_empty() {
            let mut lit = self.scene.clone();
            light_if_unlit(&mut lit, camera);
            return self
                .cache
                .render(&lit, camera, width, height, &self.options, progress);
        }
        self.cache
            .render(&self.scene, camera, width, height, &self.options, progress)
    }

    /// One frame per camera, each equal to [`render`](Self::render)'s; the
    /// views are rendered in parallel when the scene has lights.
    pub fn render_many(
        &mut self,
        cameras: &[Camera],
        width: u32,
        height: u32,
    ) -> Result<Vec<Frame>> {
        if self.scene.lights.is_empty() {
            return cameras
                .iter()
                .map(|c| self.render(c, width, height))
                .collect();
        }
        self.cache
            .render_many(&self.scene, cameras, width, height, &self.options)
    }

    /// Gives a frame's buffers back for the next render of its size.
    pub fn recycle(&mut self, frame: Frame) {
        self.cache.recycle(frame);
    }

    /// What the cache holds.
    pub fn memory(&self) -> CacheMemory {
        self.cache.memory()
    }

    /// What the cache has built so far.
    pub fn counts(&self) -> CacheCounts {
        self.cache.counts()
    }

    /// The cache itself (for the benches, which query the ray tracer's
    /// structure directly).
    pub fn cache_mut(&mut self) -> &mut SceneCache {
        &mut self.cache
    }
}
