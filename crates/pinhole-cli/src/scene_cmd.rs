//! `pinhole scene`: print the built-in scene file, or check one (parsed,
//! built, its `[render]` table checked against the settings table, and
//! summarised). `render` reads scene files through `render::scene_file`.

use std::path::PathBuf;

use clap::Args;
use pinhole::scene::file;
use pinhole::{Error, Result};

#[derive(Args, Debug)]
pub struct SceneArgs {
    /// Print the built-in scene file (docs/SCENE-FORMAT.md describes the format).
    #[arg(long)]
    pub print_default: bool,
    /// A scene file to check: parsed and built, then summarised.
    pub file: Option<PathBuf>,
}

pub fn run(args: &SceneArgs) -> Result<()> {
    match (&args.file, args.print_default) {
        (None, true) => {
            print!("{}", file::DEFAULT_SCENE);
            Ok(())
        }
        (Some(path), false) => {
            let f = pinhole::scene::load::LoadedScene::from(file::load(path)?);
            // The [render] table is checked against the settings table.
            pinhole::render::settings::file_settings(&f.render)?;
            for w in &f.warnings {
                eprintln!("warning: {w}");
            }
            let s = &f.scene;
            println!(
                "{}: {} nodes, {} mesh instances ({} triangles), {} spheres, {} planes, {} lights, {} cameras{}",
                path.display(),
                s.nodes.len() - 1,
                s.objects.len(),
                s.triangle_count(),
                s.spheres.len(),
                s.planes.len(),
                s.lights.len(),
                f.file_cameras.len(),
                f.file_camera()
                    .map(|c| format!(" (active: '{}')", c.name))
                    .unwrap_or_default()
            );
            Ok(())
        }
        (Some(_), true) => Err(Error::invalid(
            "give either --print-default or a scene file to check, not both",
        )),
        (None, false) => Err(Error::invalid(
            "give --print-default or a scene file to check",
        )),
    }
}
