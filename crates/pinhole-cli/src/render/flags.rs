//! The render command's flags: `RenderArgs` (what is not a render
//! setting: the model, the outputs, the size and the camera), and the
//! render settings' flags, generated from the library's settings table
//! (`pinhole::render::settings`): one `--NAME` for each setting, its
//! values checked, its help and default taken from the table.

use std::path::PathBuf;

use clap::builder::PossibleValuesParser;
use clap::{Arg, ArgAction, ArgMatches, Args};
use glam::Vec3;
use pinhole::geometry::procedural::SHAPE_NAMES;
use pinhole::render::settings::{Kind, Setting, Value, SETTINGS};
use pinhole::render::{RenderOptions, Renderer};
use pinhole::scene::builtin;
use pinhole::Result;

use crate::args::{parse_size, parse_vec3};

/// Four numbers `a,b,c,d` (the frustum's left, right, bottom, top).
fn parse_rect4(s: &str) -> std::result::Result<[f32; 4], String> {
    let v: Vec<f32> = s
        .split(',')
        .map(|c| c.trim().parse::<f32>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| format!("expected l,r,b,t (four numbers), got '{s}'"))?;
    let [l, r, b, t]: [f32; 4] = v
        .try_into()
        .map_err(|_| format!("expected l,r,b,t (four numbers), got '{s}'"))?;
    if !(l < r && b < t && [l, r, b, t].iter().all(|x| x.is_finite())) {
        return Err(format!(
            "l,r,b,t needs left < right and bottom < top, got '{s}'"
        ));
    }
    Ok([l, r, b, t])
}

#[derive(Args, Clone, Debug)]
pub struct RenderArgs {
    /// The model (.obj, .ply, .stl, .gltf, .glb) or scene file (.toml) to
    /// render; the built-in scene if absent. A scene file's camera and
    /// [render] settings are the defaults of the flags not given.
    pub model: Option<PathBuf>,
    /// Render through camera N of a glTF file (0-based, in node order)
    /// instead of framing automatically; the camera flags are then unused.
    #[arg(long)]
    pub camera_index: Option<usize>,
    /// Render one procedural shape (unit size, at the origin) instead of a
    /// model or the built-in scene.
    #[arg(long, value_parser = PossibleValuesParser::new(SHAPE_NAMES), conflicts_with = "model")]
    pub shape: Option<String>,
    /// Output: .png (image), .exr (multi-channel OpenEXR: linear colour,
    /// Z, N, albedo, instance and triangle ids) or .svg (the clipped
    /// wireframe as vector lines).
    #[arg(short, long, default_value = "out.png")]
    pub output: PathBuf,
    /// Also write these auxiliary outputs, comma-separated, each as
    /// OUTPUT-STEM.NAME.npy beside the output: normal, albedo,
    /// instance_id, triangle_id, depth.
    #[arg(long, value_delimiter = ',', value_parser = PossibleValuesParser::new(pinhole::output::AOV_NAMES))]
    pub aov: Vec<String>,
    /// Keep the EXR output's colour unclamped (linear HDR; default: clamped
    /// to [0, 1] like the PNG).
    #[arg(long)]
    pub hdr: bool,
    /// Image size, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720", value_parser = parse_size, allow_hyphen_values = true)]
    pub size: (u32, u32),
    /// Eye position x,y,z (default: framed automatically).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub eye: Option<Vec3>,
    /// Look point x,y,z (default: the centre of the scene).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    pub target: Option<Vec3>,
    /// Up vector x,y,z.
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true, default_value = "0,1,0")]
    pub up: Vec3,
    /// Vertical field of view in degrees, as gluPerspective.
    #[arg(long, default_value_t = 40.0, allow_hyphen_values = true)]
    pub fov: f32,
    /// Horizontal field of view in degrees; replaces --fov (the vertical
    /// one follows from the image's aspect).
    #[arg(long, allow_hyphen_values = true)]
    pub fovx: Option<f32>,
    /// An off-axis perspective frustum l,r,b,t on the near plane
    /// (glFrustum's); needs --near.
    #[arg(long, value_parser = parse_rect4, allow_hyphen_values = true)]
    pub frustum: Option<[f32; 4]>,
    /// Near plane distance (default: fitted to the scene).
    #[arg(long, allow_hyphen_values = true)]
    pub near: Option<f32>,
    /// Far plane distance (default: fitted to the scene).
    #[arg(long, allow_hyphen_values = true)]
    pub far: Option<f32>,
    /// Also write the view depth as float32 HxW .npy (+inf for background).
    #[arg(long)]
    pub depth_out: Option<PathBuf>,
    /// Print statistics of the render (culling; the ray tracer's structure).
    #[arg(long)]
    pub stats: bool,
    /// A built-in scene instead of a model file: default (shapes on a
    /// floor), field (50×50 instanced shapes, the culling demo), stadium
    /// (the teapot in a stadium), lights (one light of each kind).
    #[arg(long, value_parser = PossibleValuesParser::new(builtin::NAMES), conflicts_with_all = ["model", "shape"])]
    pub builtin: Option<String>,
    /// Also write the image's four CMYK separations PREFIX.{c,m,y,k}.png
    /// (grey, ink dark).
    #[arg(long, value_name = "PREFIX")]
    pub cmyk_separations: Option<PathBuf>,
    /// Also write the image as a CMYK8 TIFF (.tif or .tiff).
    #[arg(long, value_name = "FILE")]
    pub cmyk_tiff: Option<PathBuf>,
}

/// The flags of every render setting, from the settings table: `--NAME`
/// (with `-` for `_`) taking one value checked by the table; a switch
/// given alone (`--wireframe`) means on. No defaults are set here: a flag
/// not given leaves the setting to the scene file or the table's default.
pub fn setting_args() -> Vec<Arg> {
    SETTINGS.iter().map(setting_arg).collect()
}

fn setting_arg(s: &'static Setting) -> Arg {
    let flag = s.flag();
    let long = flag.trim_start_matches("--").to_string();
    let default = match s.default {
        "none" => String::new(),
        d => format!(" [default: {d}]"),
    };
    let help = format!("{}{default}", crate::args::setting_help(s));
    let mut arg = Arg::new(s.name)
        .long(long)
        .help(help)
        .action(ArgAction::Set)
        // A value starting with '-' (a negative number) is the flag's value
        // and is refused by the table with a message, except after a
        // switch, whose value is optional: there it is the next flag.
        .allow_hyphen_values(!matches!(s.kind, Kind::Switch))
        .value_name(s.name.to_uppercase())
        .value_parser(move |v: &str| s.check_text(v).map(|()| v.to_string()));
    if matches!(s.kind, Kind::Switch) {
        arg = arg.num_args(0..=1).default_missing_value("on");
    }
    arg
}

/// Whether setting `name` was given on the command line.
fn given(matches: Option<&ArgMatches>, name: &str) -> bool {
    crate::args::given(matches, name)
}

/// Sets, over `options`, the settings given on the command line.
pub fn apply_settings(options: &mut RenderOptions, matches: Option<&ArgMatches>) -> Result<()> {
    let Some(m) = matches else {
        return Ok(());
    };
    for s in SETTINGS {
        if given(matches, s.name) {
            if let Some(v) = m.get_one::<String>(s.name) {
                s.apply(options, &Value::Text(v.clone()))?;
            }
        }
    }
    Ok(())
}

/// One sentence for each setting the user gave on the command line (not
/// a scene file's) that `renderer` does not read.
pub fn ignored_flags(renderer: Renderer, matches: Option<&ArgMatches>) -> Vec<String> {
    let (own, other) = match renderer {
        Renderer::Raster => ("ray tracer", "rasterizer"),
        Renderer::Trace => ("rasterizer", "ray tracer"),
    };
    SETTINGS
        .iter()
        .filter(|s| !s.used_by.includes(renderer) && given(matches, s.name))
        .map(|s| format!("{} is a {own} flag: the {other} ignores it", s.flag()))
        .collect()
}
