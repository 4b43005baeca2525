//! `pinhole scanout`: an image (a PNG, or the built-in scene rendered at
//! the mode's size exactly as `pinhole render` renders it) read out as a
//! display cable carries it, written as a VCD waveform.

use std::path::PathBuf;

use clap::{Args, FromArgMatches};
use pinhole::frame::FrameBuffer;
use pinhole::output::scanout::{write_vcd_file, ScanOut, VideoMode};
use pinhole::{Error, Result};

#[derive(Args, Debug)]
pub struct ScanoutArgs {
    /// The image to send (a PNG of exactly the mode's active size).
    #[arg(conflicts_with = "scene")]
    pub image: Option<PathBuf>,
    /// Send the built-in scene as `pinhole render --size WxH` renders it, at
    /// the mode's active size.
    #[arg(long)]
    pub scene: bool,
    /// Video mode: 640x480@60, 800x600@60, 1280x720@60, 1920x1080@60, or
    /// custom:HA,HFP,HS,HBP,VA,VFP,VS,VBP,CLOCK_HZ[,+|-][,+|-].
    #[arg(long, default_value = "640x480@60")]
    pub mode: VideoMode,
    /// Number of frames to dump.
    #[arg(long, default_value_t = 1)]
    pub frames: u32,
    /// Output VCD waveform.
    #[arg(short, long, default_value = "out.vcd")]
    pub output: PathBuf,
}

pub fn run(args: &ScanoutArgs) -> Result<()> {
    if !args
        .output
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("vcd"))
    {
        return Err(Error::invalid(format!(
            "{}: the output must be a .vcd file",
            args.output.display()
        )));
    }
    if args.image.is_none() && !args.scene {
        return Err(Error::invalid(
            "nothing to send: give an IMAGE.png or --scene",
        ));
    }
    let mode = args.mode;
    let (w, h) = (mode.h.active, mode.v.active);
    let rgb = match &args.image {
        Some(path) => {
            let img = image::open(path)
                .map_err(|e| match e {
                    image::ImageError::IoError(source) => Error::Io {
                        path: path.clone(),
                        source,
                    },
                    other => Error::parse(path, other.to_string()),
                })?
                .to_rgb8();
            if img.dimensions() != (w, h) {
                return Err(Error::invalid(format!(
                    "{}: the image is {}x{} but the video mode shows {w}x{h}",
                    path.display(),
                    img.width(),
                    img.height()
                )));
            }
            img.into_raw()
        }
        None => pinhole::output::to_srgb8(&render_scene(w, h)?),
    };
    // Checked before writing: the size, the frame count, the tick budget.
    let scan = ScanOut::new(mode, w, h, &rgb, args.frames)?;
    let ticks = scan.len();
    write_vcd_file(scan, &args.output)?;
    let bytes = std::fs::metadata(&args.output)
        .map(|m| m.len())
        .unwrap_or(0);
    eprintln!(
        "{mode}; {} frame(s), {ticks} ticks, {:.1} MB -> {}",
        args.frames,
        bytes as f64 / 1e6,
        args.output.display()
    );
    Ok(())
}

/// The built-in scene as `pinhole render --size WxH` shows it: the same
/// flags through the same preparation (the built-in scene file's camera
/// and settings, the default lights) and the same facade.
fn render_scene(w: u32, h: u32) -> Result<FrameBuffer> {
    let size = format!("{w}x{h}");
    let command = crate::render::setting_args().into_iter().fold(
        crate::render::RenderArgs::augment_args(clap::Command::new("render")),
        |c, a| c.arg(a),
    );
    // render's own output is never written here; its checks see a path
    // in the temp folder, not the current one.
    let unused = std::env::temp_dir().join("pinhole-scanout-unused.png");
    let unused = unused.to_string_lossy();
    let matches = command
        .try_get_matches_from(["render", "--size", &size, "-o", &unused])
        .map_err(|e| Error::invalid(e.to_string()))?;
    let args = crate::render::RenderArgs::from_arg_matches(&matches)
        .map_err(|e| Error::invalid(e.to_string()))?;
    let p = crate::render::prepare(&args, Some(&matches))?;
    Ok(pinhole::render::render(&p.scene, &p.camera, w, h, &p.options, None)?.fb)
}
