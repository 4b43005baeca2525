//! The files `pinhole render` writes: each output path checked before any
//! work, then the PNG with its depth array and CMYK files (all or none),
//! or the SVG wireframe. Called by `render::run`.

use std::io;
use std::path::Path;
use std::time::Instant;

use pinhole::camera::Camera;
use pinhole::frame::{AuxBuffers, FrameBuffer};
use pinhole::render::RenderOptions;
use pinhole::scene::Scene;
use pinhole::{Error, Result};

use super::flags::RenderArgs;
use pinhole::render::Renderer;

/// Fails early, before any work, when `path` cannot be an output file: a
/// directory, or in a folder that does not exist (an output error, whose
/// message names the path and the problem).
pub fn check_output(path: &Path) -> Result<()> {
    if path.is_dir() {
        return Err(Error::output(
            path,
            io::Error::other("is a directory, not an output file"),
        ));
    }
    let parent = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    if !parent.is_dir() {
        return Err(Error::output(
            path,
            io::Error::new(
                io::ErrorKind::NotFound,
                format!("the folder {} does not exist", parent.display()),
            ),
        ));
    }
    Ok(())
}

/// The vector output's and the CMYK outputs' flags, checked before any work.
pub fn check_vector_and_cmyk(
    args: &RenderArgs,
    options: &pinhole::render::RenderOptions,
    vector: bool,
) -> Result<()> {
    if vector {
        if options.renderer != Renderer::Raster {
            return Err(Error::invalid(
                "an .svg output is the rasterizer's clipped wireframe: it needs --renderer raster",
            ));
        }
        let raster_only = [
            (args.depth_out.is_some(), "--depth-out"),
            (!args.aov.is_empty(), "--aov"),
            (args.cmyk_separations.is_some(), "--cmyk-separations"),
            (args.cmyk_tiff.is_some(), "--cmyk-tiff"),
        ];
        if let Some((_, flag)) = raster_only.iter().find(|(given, _)| *given) {
            return Err(Error::invalid(format!(
                "{flag} needs a .png output, not .svg"
            )));
        }
    }
    if let Some(prefix) = &args.cmyk_separations {
        for path in pinhole::output::cmyk::separation_paths(prefix) {
            check_output(&path)?;
        }
    }
    if let Some(tiff) = &args.cmyk_tiff {
        if !tiff
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("tif") || e.eq_ignore_ascii_case("tiff"))
        {
            return Err(Error::invalid(format!(
                "{}: the CMYK output must be a .tif or .tiff file",
                tiff.display()
            )));
        }
        check_output(tiff)?;
    }
    Ok(())
}

/// Whether `path` names an OpenEXR output.
pub fn is_exr(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("exr"))
}

/// The `.npy` file of each `--aov` output: `STEM.NAME.npy` beside the
/// output.
pub fn aov_paths(args: &RenderArgs) -> Vec<std::path::PathBuf> {
    let stem = args.output.with_extension("");
    args.aov
        .iter()
        .map(|name| {
            let mut p = stem.clone().into_os_string();
            p.push(format!(".{name}.npy"));
            p.into()
        })
        .collect()
}

/// Writes the depth array and the `--aov` arrays (when asked), the PNG or
/// EXR, then the CMYK files: all or none. The arrays go first and are
/// removed again if the image cannot be written.
pub fn write_raster(args: &RenderArgs, fb: &FrameBuffer, aux: Option<&AuxBuffers>) -> Result<()> {
    let arrays: Vec<std::path::PathBuf> = args
        .depth_out
        .iter()
        .cloned()
        .chain(aov_paths(args))
        .collect();
    let remove_arrays = || {
        for p in &arrays {
            let _ = std::fs::remove_file(p);
        }
    };
    let written = (|| {
        if let Some(depth) = &args.depth_out {
            pinhole::output::write_depth_npy(fb, depth)?;
        }
        if let Some(aux) = aux {
            for (name, path) in args.aov.iter().zip(aov_paths(args)) {
                pinhole::output::write_aov_npy(fb, aux, name, &path)?;
            }
        }
        if is_exr(&args.output) {
            pinhole::output::exr::write_exr(fb, aux, args.hdr, &args.output)
        } else {
            pinhole::output::write_png(fb, &args.output)
        }
    })();
    if let Err(e) = written {
        remove_arrays();
        return Err(e);
    }
    write_cmyk(args, fb, &arrays)
}

/// Writes the clipped wireframe as SVG (`-o FILE.svg`).
pub fn write_vector(
    args: &RenderArgs,
    scene: &Scene,
    camera: &Camera,
    options: &RenderOptions,
    start: Instant,
) -> Result<()> {
    let (width, height) = args.size;
    let wire = pinhole::render::wireframe(scene, camera, width, height, options)?;
    if args.stats {
        super::stats::print_cull_stats(wire.cull.as_ref(), wire.cull_time);
    }
    pinhole::output::svg::write_svg(&wire.segments, width, height, wire.background, &args.output)?;
    eprintln!(
        "{}x{}, {} triangles, {} line segments, total {:.1} ms -> {}",
        width,
        height,
        scene.triangle_count(),
        wire.segments.len(),
        start.elapsed().as_secs_f64() * 1e3,
        args.output.display()
    );
    Ok(())
}

/// Writes the CMYK separations and TIFF that were asked for; on failure
/// removes the image written before, so no partial set is left.
fn write_cmyk(args: &RenderArgs, fb: &FrameBuffer, arrays: &[std::path::PathBuf]) -> Result<()> {
    let result = (|| {
        if let Some(prefix) = &args.cmyk_separations {
            pinhole::output::cmyk::write_separations(fb, prefix)?;
        }
        if let Some(tiff) = &args.cmyk_tiff {
            if let Err(e) = pinhole::output::cmyk::write_cmyk_tiff(fb, tiff) {
                if let Some(prefix) = &args.cmyk_separations {
                    for p in pinhole::output::cmyk::separation_paths(prefix) {
                        let _ = std::fs::remove_file(p);
                    }
                }
                return Err(e);
            }
        }
        Ok(())
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&args.output);
        for p in arrays {
            let _ = std::fs::remove_file(p);
        }
    }
    result
}
