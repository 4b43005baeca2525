//! Scene files given to `pinhole render`: the file's scene, and its camera
//! and `[render]` settings as the defaults of the flags the user did not
//! give (the built-in scene's file likewise). Called by `render::run`.

use std::path::Path;

use clap::ArgMatches;
use pinhole::render::RenderOptions;
use pinhole::scene::file;
use pinhole::scene::load::LoadedScene;
use pinhole::scene::Scene;
use pinhole::Result;

use super::flags::RenderArgs;
use crate::args::given;

/// Whether `path` names a scene file (by its extension, `.toml`).
fn is_scene_file(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("toml"))
}

/// For a `.toml` model: the scene file's scene, and the flags and
/// `options` with the file's camera and `[render]` settings filled in
/// where the user gave none (`matches` tells which; without matches,
/// every flag counts as not given). For the built-in scene, the same with
/// its file's settings, the scene left to `render` to build. Other models
/// pass through untouched.
pub fn with_scene_file(
    args: &RenderArgs,
    options: &mut RenderOptions,
    matches: Option<&ArgMatches>,
) -> Result<(RenderArgs, Option<Scene>)> {
    let file = match &args.model {
        // The built-in scene's settings (render's own selectors, such as
        // `--shape`, still choose what is built).
        None => {
            let mut args = args.clone();
            let builtin = LoadedScene::from(file::default_scene_file());
            apply(&mut args, options, &builtin, |id| given(matches, id))?;
            return Ok((args, None));
        }
        Some(path) if is_scene_file(path) => pinhole::scene::load::load_scene(path)?,
        Some(_) => return Ok((args.clone(), None)),
    };
    for w in &file.warnings {
        eprintln!("warning: {w}");
    }
    let mut args = args.clone();
    apply(&mut args, options, &file, |id| given(matches, id))?;
    Ok((args, Some(file.scene)))
}

/// Fills the flags and settings `given` says were not given from the file.
fn apply(
    args: &mut RenderArgs,
    options: &mut RenderOptions,
    file: &LoadedScene,
    given: impl Fn(&str) -> bool,
) -> Result<()> {
    macro_rules! fill {
        ($flag:ident, $value:expr) => {
            if !given(stringify!($flag)) {
                if let Some(v) = $value {
                    args.$flag = v;
                }
            }
        };
    }
    fill!(size, file.render.size);
    for (setting, value) in pinhole::render::settings::file_settings(&file.render)? {
        if !given(setting.name) {
            setting.apply(options, &value)?;
        }
    }
    if let Some(c) = file.file_camera() {
        fill!(eye, c.spec.eye.map(Some));
        fill!(target, c.spec.target.map(Some));
        fill!(up, Some(c.spec.up));
        fill!(fov, Some(c.spec.fov_degrees));
        // A --fov on the command line outranks the file's fovx.
        if !given("fov") {
            fill!(fovx, c.spec.fovx_degrees.map(Some));
        }
        fill!(frustum, c.spec.frustum.map(Some));
        fill!(near, c.spec.near.map(Some));
        fill!(far, c.spec.far.map(Some));
        if !given("projection") {
            options.projection = Some(c.spec.projection);
        }
    }
    Ok(())
}
