//! Scene files given to `pinhole render`: the file's scene, and its camera
//! and `[render]` settings as the defaults of the flags the user did not
//! give (the built-in scene's file likewise). Called by `render::run`.

use std::path::Path;

use clap::ArgMatches;
use pinhole::camera::ProjectionKind;
use pinhole::scene::file::{self, RendererKind, SceneFile};
use pinhole::scene::Scene;
use pinhole::Result;

use super::flags::{OnOff, Projection, RenderArgs, Renderer};
use crate::args::given;

/// Whether `path` names a scene file (by its extension, `.toml`).
fn is_scene_file(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("toml"))
}

/// For a `.toml` model: the scene file's scene, and the flags with the
/// file's camera and settings filled in where the user gave none (`matches`
/// tells which; without matches, every flag counts as not given). For the
/// built-in scene, the same with its file's settings, the scene left to
/// `render` to build. Other models pass through untouched.
pub fn with_scene_file(
    args: &RenderArgs,
    matches: Option<&ArgMatches>,
) -> Result<(RenderArgs, Option<Scene>)> {
    let file = match &args.model {
        // The built-in scene's settings (render's own selectors, such as
        // `--shape`, still choose what is built).
        None => {
            let mut args = args.clone();
            apply(&mut args, &file::default_scene_file(), |id| {
                given(matches, id)
            });
            return Ok((args, None));
        }
        Some(path) if is_scene_file(path) => file::load(path)?,
        Some(_) => return Ok((args.clone(), None)),
    };
    for w in &file.warnings {
        eprintln!("warning: {w}");
    }
    let mut args = args.clone();
    apply(&mut args, &file, |id| given(matches, id));
    Ok((args, Some(file.scene)))
}

/// Fills the flags `given` says were not given from the file.
fn apply(args: &mut RenderArgs, file: &SceneFile, given: impl Fn(&str) -> bool) {
    let s = &file.settings;
    macro_rules! fill {
        ($flag:ident, $value:expr) => {
            if !given(stringify!($flag)) {
                if let Some(v) = $value {
                    args.$flag = v;
                }
            }
        };
    }
    fill!(size, s.size);
    fill!(
        renderer,
        s.renderer.map(|r| match r {
            RendererKind::Raster => Renderer::Raster,
            RendererKind::Trace => Renderer::Trace,
        })
    );
    fill!(accel, s.accel);
    fill!(shading, s.shading);
    fill!(cull, s.cull);
    fill!(wireframe, s.wireframe);
    fill!(triangle_algorithm, s.triangle_algorithm);
    fill!(line_algorithm, s.line_algorithm);
    fill!(samples, s.samples);
    fill!(max_depth, s.max_depth);
    fill!(aperture, s.aperture);
    fill!(focus_distance, s.focus_distance.map(Some));
    fill!(
        visibility,
        s.visibility.as_deref().and_then(|v| v.parse().ok())
    );
    fill!(
        shadows,
        s.shadows.map(|on| if on { OnOff::On } else { OnOff::Off })
    );
    if let Some(c) = file.camera() {
        fill!(eye, c.eye.map(Some));
        fill!(target, c.target.map(Some));
        fill!(up, Some(c.up));
        fill!(fov, Some(c.fov_degrees));
        fill!(near, c.near.map(Some));
        fill!(far, c.far.map(Some));
        fill!(
            projection,
            Some(match c.projection {
                ProjectionKind::Perspective => Projection::Perspective,
                ProjectionKind::Orthographic => Projection::Orthographic,
                ProjectionKind::Cavalier => Projection::Cavalier,
                ProjectionKind::Cabinet => Projection::Cabinet,
                ProjectionKind::Isometric => Projection::Isometric,
            })
        );
    }
}
