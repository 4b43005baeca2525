//! Argument helpers every command shares: the value parsers of sizes and
//! vectors, which flags the user gave, and the worker-thread count. Used by
//! `render`, `bench` and `scene`; imports none of the commands.

use clap::parser::ValueSource;
use clap::ArgMatches;
use glam::Vec3;
use pinhole::MAX_THREADS;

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

/// Sets the size of rayon's global pool (all cores when `None`), at most
/// the library's `MAX_THREADS`.
pub fn set_threads(threads: Option<usize>) -> Result<(), pinhole::Error> {
    if let Some(n) = threads {
        if n == 0 {
            return Err(pinhole::Error::invalid("--threads must be at least 1"));
        }
        if n > MAX_THREADS {
            return Err(pinhole::Error::Limits(format!(
                "--threads {n} is too many: at most {MAX_THREADS}"
            )));
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .map_err(|e| pinhole::Error::invalid(format!("cannot start {n} threads: {e}")))?;
    }
    Ok(())
}
