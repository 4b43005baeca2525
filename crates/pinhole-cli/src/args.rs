//! Argument helpers every command shares: the value parsers of sizes and
//! vectors, the help and value parser of a flag that is a render setting
//! (from the settings table), which flags the user gave, and the
//! worker-thread count. Used by `render`, `bench` and `scene`; imports
//! none of the commands.

use std::fmt::Display;
use std::str::FromStr;

use clap::parser::ValueSource;
use clap::ArgMatches;
use glam::Vec3;
use pinhole::render::settings::{setting, Setting, UsedBy, Value};
use pinhole::render::RenderOptions;

/// `WIDTHxHEIGHT` (either `x` or `X`), each side a `u32`; whether the size
/// is renderable is the library's `check_size`, later.
pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("size '{s}' is not WIDTHxHEIGHT, e.g. 1280x720");
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let dim = |v: &str| -> Result<u32, String> {
        let n: u64 = v.trim().parse().map_err(|_| bad())?;
        u32::try_from(n).map_err(|_| {
            format!(
                "size '{s}' is too large: at most {} pixels per side",
                pinhole::frame::MAX_DIMENSION
            )
        })
    };
    Ok((dim(w)?, dim(h)?))
}

/// `x,y,z`, three finite numbers.
pub fn parse_vec3(s: &str) -> Result<Vec3, String> {
    let v: Vec<f32> = s
        .split(',')
        .map(|c| c.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("'{s}' is not three numbers x,y,z"))?;
    match v[..] {
        [x, y, z] if x.is_finite() && y.is_finite() && z.is_finite() => Ok(Vec3::new(x, y, z)),
        [_, _, _] => Err(format!("'{s}' has a non-finite component")),
        _ => Err(format!("'{s}' is not three numbers x,y,z")),
    }
}

/// Whether the user gave the flag `id` (a clap id) on the command line,
/// not as a default; without matches, no flag counts as given.
pub fn given(matches: Option<&ArgMatches>, id: &str) -> bool {
    matches.is_some_and(|m| m.value_source(id) == Some(ValueSource::CommandLine))
}

/// The settings table's entry `name` (a name the CLI spells in its code:
/// unknown, it is a bug, and the flags' test finds it).
pub fn table_setting(name: &str) -> &'static Setting {
    setting(name).unwrap_or_else(|| panic!("'{name}' is not in the settings table"))
}

/// The help of a setting's flag, from the table: the renderer that reads
/// it, its line of help and the values it accepts (without the default,
/// which clap or the caller adds).
pub fn setting_help(s: &Setting) -> String {
    let used = match s.used_by {
        UsedBy::Both => "",
        UsedBy::Raster => "Rasterizer: ",
        UsedBy::Trace => "Ray tracer: ",
    };
    let text = s.help.trim_end_matches('.');
    let text = if used.is_empty() {
        text.to_string()
    } else {
        // "Rasterizer: back-face culling …"
        let mut c = text.chars();
        c.next()
            .map(|f| f.to_lowercase().collect::<String>() + c.as_str())
            .unwrap_or_default()
    };
    format!("{used}{text} ({})", s.kind.describe())
}

/// The value parser of a flag that is the render setting `name` (a bench's
/// `--threads`, `--accel`, …): the value checked by the table, as the
/// render command's flags are, then read as a `T`.
pub fn setting_parser<T>(
    name: &'static str,
) -> impl Fn(&str) -> Result<T, String> + Clone + Send + Sync + 'static
where
    T: FromStr,
    T::Err: Display,
{
    let s = table_setting(name);
    move |v: &str| {
        s.check_text(v)?;
        v.parse::<T>().map_err(|e| e.to_string())
    }
}

/// Sets the size of rayon's global pool (all cores when `None`); the count
/// is checked by the settings table's `threads` entry, as every front
/// end's is.
pub fn set_threads(threads: Option<usize>) -> Result<(), pinhole::Error> {
    if let Some(n) = threads {
        let value = Value::Int(i64::try_from(n).unwrap_or(i64::MAX));
        table_setting("threads").apply(&mut RenderOptions::default(), &value)?;
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .map_err(|e| pinhole::Error::invalid(format!("cannot start {n} threads: {e}")))?;
    }
    Ok(())
}
