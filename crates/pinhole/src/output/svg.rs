//! The SVG writer: the clipped wireframe of [`crate::raster::lines::vector`] as a
//! file, written atomically like every writer here.

use std::io::Write;
use std::path::Path;

use glam::Vec3;

use super::{io_error, write_atomically};
use crate::error::Result;
use crate::raster::lines::vector::{svg, Segment};

/// Writes `segments` over a `width × height` background as SVG to `path`.
pub fn write_svg(
    segments: &[Segment],
    width: u32,
    height: u32,
    background: Vec3,
    path: &Path,
) -> Result<()> {
    let text = svg(segments, width, height, background);
    write_atomically(path, |tmp| {
        let mut f = std::fs::File::create(tmp).map_err(|e| io_error(path, e))?;
        f.write_all(text.as_bytes()).map_err(|e| io_error(path, e))
    })
}
